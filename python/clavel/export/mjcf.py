"""Export to MuJoCo's MJCF: the Delta as a closed chain, with the simplified model's inertias.

The model (built at a home pose where every loop closes exactly, by clavel's IK):

* per leg an upper-arm body on a hinge ``shoulder_i`` at A_i about the actuator axis k_i, with
  ``ref`` = theta1 at home, so the joint's value *is* clavel's theta1; its inertial is the arm
  (mass at ``upper_arm_com``, the inertia about the axis) plus the elbow point mass; the
  reflected drive inertia n^2 (motor + gearbox) is the joint's ``armature``;
* per leg two rods (the parallelogram), each on a universal joint at the elbow bar, B_i +- h y_i:
  a hinge about y_i and one about y_i x (the rod at home); each rod carries half the forearm
  mass and half its transverse inertia: with the rigid-rod parameters (``forearm_com`` c,
  ``forearm_inertia`` I_c) its centre of mass at c b from the elbow with I_c / 2 about it, the
  same rods as clavel's model; with the two-point split s a dumbbell (its centre of mass at
  (1 - s) b, its inertia s (1 - s) m b^2 about it), whose kinetic energy is that of its two end
  masses, so the two-point model is exact for it;
* the platform: a free body (six degrees of freedom) with the platform and payload masses;
* six ``connect`` equality constraints close the loops (each rod's end to the platform at
  C_i +- h y_i): the parallelograms keep the platform's orientation, as on the real robot;
* a ``motor`` actuator per shoulder (ctrl = the torque at the arm joint, N m), and per shoulder
  an inactive ``joint`` equality ``hold_i`` that holds it at ``hold`` (set ``eq_data[k, 0]`` to
  theta1 - ref and activate it to hold an angle);
* gravity from the parameters; no contacts (the geoms are for display only).

A rod with its universal joint at one end and a ball at the other carries only an axial force
when massless, like the real forearm. MuJoCo's constraints are soft: ``solref`` and ``solimp``
set how closely they hold (the defaults here are stiff, time constant 2 timesteps).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import ArrayLike, BranchLike, Delta
from ..motion.params import DynamicParams

__all__ = ["to_mjcf", "write_mjcf", "MIN_MASS"]

#: The mass (kg) and inertia scale given to a body whose parameters are zero: MuJoCo needs every
#: moving body to have some.
MIN_MASS = 1e-6


def _f(x: float) -> str:
    return repr(float(x))


def _v(x: ArrayLike) -> str:
    return " ".join(_f(c) for c in np.asarray(x, dtype=float).reshape(-1))


def _full_inertia(I: NDArray[np.float64]) -> str:
    """MuJoCo's fullinertia order: Ixx Iyy Izz Ixy Ixz Iyz."""
    return _v([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])


def _rod_inertia(direction: NDArray[np.float64], perpendicular: float, along: float) -> NDArray[np.float64]:
    d = direction / np.linalg.norm(direction)
    inertia: NDArray[np.float64] = perpendicular * (np.eye(3) - np.outer(d, d)) + along * np.outer(d, d)
    return inertia


def to_mjcf(robot: Delta, params: DynamicParams, *, home: Optional[ArrayLike] = None,
            branch: BranchLike = "out", spacing: Optional[float] = None, timestep: float = 2e-4,
            integrator: str = "RK4", solref: Sequence[float] | None = None,
            solimp: Sequence[float] = (0.9999, 0.9999, 0.001, 0.5, 2), rods: str = "model",
            name: str = "clavel-delta") -> str:
    """The MJCF text of ``robot`` with ``params`` (SI units throughout).

    ``home``: the platform position (m) at which the model is built (default halfway along the
    reachable stretch of the z axis below the base); ``branch``: its knees; ``spacing``: half the
    distance between a parallelogram's two rods, h (m; default 0.3 r, at least 0.01 b);
    ``timestep`` (s), ``integrator`` (``RK4``, ``implicitfast``, ``Euler``); ``solref`` of the
    equality constraints (default (2 timestep, 1)); ``solimp``. ``rods``: ``"model"`` (the
    default: the rods of ``params``, rigid rods with ``forearm_com`` and ``forearm_inertia`` or
    dumbbells as ``forearm_split`` says: clavel's model exactly either way), ``"dumbbell"`` (the
    forearm mass at the rods' ends, the elbow's share being ``forearm_split``, or 1 -
    ``forearm_com`` for rigid rods) or ``"uniform"`` (each rod a uniform bar, its mass at its
    middle with m L^2 / 12 about it).
    """
    if not isinstance(robot, Delta):
        raise InputError(f"robot must be a clavel.Delta, got {robot!r}")
    if not isinstance(params, DynamicParams):
        raise InputError(f"params must be a clavel.motion.DynamicParams, got {params!r}")
    if rods not in ("model", "dumbbell", "uniform"):
        raise InputError(f"rods must be 'model', 'dumbbell' or 'uniform', got {rods!r}")
    if integrator not in ("RK4", "implicitfast", "implicit", "Euler"):
        raise InputError(f"integrator must be RK4, implicitfast, implicit or Euler, got {integrator!r}")
    if not (timestep > 0 and math.isfinite(timestep)):
        raise InputError(f"timestep must be positive (s), got {timestep!r}")
    legs = robot.legs
    a = np.array([leg.upper_arm for leg in legs])
    b = np.array([leg.forearm for leg in legs])
    if home is None:  # halfway along the reachable stretch of the z axis below the base
        zs = -np.linspace(0.02, 1.0, 99) * float(robot.reach)
        axis = np.stack([np.zeros_like(zs), np.zeros_like(zs), zs], -1)
        _, st = robot.ik(axis, branch, return_status=True)
        ok = np.flatnonzero(st == 0)
        if not ok.size:
            raise InputError("no reachable home pose on the z axis: pass home=")
        home = axis[ok[len(ok) // 2]]
    home_p = np.asarray(home, dtype=np.float64)
    if home_p.shape != (3,) or not np.isfinite(home_p).all():
        raise InputError(f"home must be three finite numbers (m), got {home_p!r}")
    theta, status = robot.ik(np.array([home_p, home_p]), branch, return_status=True)
    if status[0] != 0:
        from ..status import describe
        raise InputError(f"home {home_p.tolist()} m is not reachable on branch {branch!r}: {describe(int(status[0]))}")
    theta = theta[0]
    h = float(spacing) if spacing is not None else max(0.3 * robot.platform_radius, 0.01 * float(b.min()))
    if not (h > 0 and math.isfinite(h)):
        raise InputError(f"spacing must be positive (m), got {spacing!r}")
    if h > robot.reach:  # rods 2 km apart (spacing 1e3) are no forearm: refused, not written
        raise InputError(f"spacing must be at most the robot's reach ({robot.reach:g} m), got {spacing!r}")
    ref = solref if solref is not None else (2 * timestep, 1.0)

    root = ET.Element("mujoco", model=name)
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    opt = ET.SubElement(root, "option", timestep=_f(timestep), integrator=integrator, gravity=_v(params.gravity),
                        solver="Newton", iterations="200", tolerance="1e-12")
    ET.SubElement(opt, "flag", contact="disable")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", group="1")
    ET.SubElement(default, "equality", solref=_v(ref), solimp=_v(solimp))
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 2", dir="0 0 -1")
    shoulders = np.array([leg.shoulder for leg in legs])
    ET.SubElement(world, "geom", name="base", type="cylinder", size=f"{_f(np.linalg.norm(shoulders[:, :2], axis=1).max())} 0.005",
                  rgba="0.5 0.5 0.5 0.4")
    equality = ET.SubElement(root, "equality")
    actuator = ET.SubElement(root, "actuator")
    m_elbow_rod = params.forearm_elbow_share * params.forearm_mass / 2     # per rod
    m_plat_rod = (1 - params.forearm_elbow_share) * params.forearm_mass / 2
    reflected = params.reflected_inertia
    connects = []
    for i, leg in enumerate(legs):
        x, y, z = leg.frame()
        k = -y  # the actuator axis: theta1 positive by the right-hand rule about it
        A = np.asarray(leg.shoulder, dtype=float)
        e = math.cos(theta[i]) * x + math.sin(theta[i]) * z
        B = A + a[i] * e
        C = home_p + np.asarray(leg.platform_joint, dtype=float)
        # The arm: its own mass at com along e, and the elbow point mass at a e.
        ma, me = float(params.upper_arm_mass[i]), float(params.elbow_mass[i])
        mass = ma + me
        n = -math.sin(theta[i]) * x + math.cos(theta[i]) * z
        # The arm's centre of mass in the arm frame (e_i, n_i, k_i) at home.
        rg_along, rg_across, rg_axial = (float(v) for v in params.upper_arm_com_vector[i])
        rg = rg_along * e + rg_across * n + rg_axial * k
        if mass <= 0:
            mass, com, I = MIN_MASS, 0.5 * a[i] * e, MIN_MASS * a[i] ** 2 * np.eye(3)
        else:
            com = (ma * rg + me * a[i] * e) / mass
            # about the arm's own centre of mass (and the actuator axis through it)
            ic = max(float(params.upper_arm_inertia[i]) - ma * (rg_along ** 2 + rg_across ** 2), 0.0)
            I = _rod_inertia(e, ic, 1e-6 * max(ic, MIN_MASS * a[i] ** 2))
            for m_k, r_k in ((ma, rg - com), (me, a[i] * e - com)):
                I = I + m_k * (np.dot(r_k, r_k) * np.eye(3) - np.outer(r_k, r_k))
            I = I + MIN_MASS * a[i] ** 2 * np.eye(3) * 1e-3
        arm = ET.SubElement(world, "body", name=f"arm_{i + 1}", pos=_v(A))
        ET.SubElement(arm, "joint", _shoulder_range(robot, i), name=f"shoulder_{i + 1}", type="hinge", axis=_v(k),
                      ref=_f(theta[i]), armature=_f(reflected[i]))
        ET.SubElement(arm, "inertial", pos=_v(com), mass=_f(mass), fullinertia=_full_inertia(I))
        ET.SubElement(arm, "geom", type="capsule", fromto=f"0 0 0 {_v(B - A)}", size="0.01", rgba="0.2 0.4 0.8 1")
        for j, sign in enumerate((1.0, -1.0)):
            start = B + sign * h * y
            d = C + sign * h * y - start            # the rod, from the elbow bar to the platform
            L = float(np.linalg.norm(d))
            m_rod = float(m_elbow_rod[i] + m_plat_rod[i])
            if m_rod <= 0:
                m_rod, s = MIN_MASS, 0.5
            else:
                s = float(m_elbow_rod[i] / m_rod)
            if rods == "uniform":
                s = 0.5
                perp = m_rod * L ** 2 / 12
            elif rods == "model" and params.forearm_inertia is not None and params.forearm_com is not None:
                s = 1 - float(params.forearm_com[i])   # the centre of mass at c b from the elbow
                perp = max(float(params.forearm_inertia[i]) / 2, 1e-6 * m_rod * L ** 2)
            else:
                perp = max(s * (1 - s) * m_rod * L ** 2, 1e-6 * m_rod * L ** 2)
            rod = ET.SubElement(arm, "body", name=f"rod_{i + 1}_{j + 1}", pos=_v(start - A))
            a2 = np.cross(y, d)
            a2 /= np.linalg.norm(a2)
            ET.SubElement(rod, "joint", name=f"elbow_{i + 1}_{j + 1}_a", type="hinge", axis=_v(y), limited="false")
            ET.SubElement(rod, "joint", name=f"elbow_{i + 1}_{j + 1}_b", type="hinge", axis=_v(a2), limited="false")
            ET.SubElement(rod, "inertial", pos=_v((1 - s) * d), mass=_f(m_rod),
                          fullinertia=_full_inertia(_rod_inertia(d, perp, 1e-6 * perp)))
            ET.SubElement(rod, "geom", type="capsule", fromto=f"0 0 0 {_v(d)}", size="0.004", rgba="0.3 0.3 0.3 1")
            connects.append((f"rod_{i + 1}_{j + 1}", d))
        ET.SubElement(actuator, "motor", name=f"motor_{i + 1}", joint=f"shoulder_{i + 1}", gear="1")
    m_plat = params.platform_mass + params.payload_mass
    m_plat = m_plat if m_plat > 0 else MIN_MASS
    r = max(robot.platform_radius, 0.01)
    plat = ET.SubElement(world, "body", name="platform", pos=_v(home_p))
    ET.SubElement(plat, "freejoint", name="platform")
    ET.SubElement(plat, "inertial", pos="0 0 0", mass=_f(m_plat),
                  diaginertia=_v([m_plat * r * r / 4, m_plat * r * r / 4, m_plat * r * r / 2]))
    ET.SubElement(plat, "geom", type="cylinder", size=f"{_f(r)} 0.005", rgba="0.8 0.3 0.2 1")
    ET.SubElement(plat, "site", name="centre", pos="0 0 0", size="0.005")
    for body, d in connects:
        ET.SubElement(equality, "connect", name=f"close_{body[4:]}", body1=body, body2="platform", anchor=_v(d))
    for i in range(3):
        ET.SubElement(equality, "joint", name=f"hold_{i + 1}", joint1=f"shoulder_{i + 1}", polycoef="0 0 0 0 0",
                      active="false")
    key = ET.SubElement(root, "keyframe")
    ET.SubElement(key, "key", name="home", qpos=_v(_home_qpos(theta, home_p)))
    ET.indent(root)
    header = (f"<!-- {name}: a rotary Delta exported by clavel (closed chain, the simplified model's inertias).\n"
              f"     SI units. shoulder_i = clavel's theta1 of leg i; platform = the platform centre p.\n"
              f"     Built at home p = {home_p.tolist()} m, theta1 = {theta.tolist()} rad. -->\n")
    return header + ET.tostring(root, encoding="unicode") + "\n"


#: The far side of a one-sided actuator range in MJCF, which wants both (rad from the finite one).
OPEN_RANGE = 1e3


def _shoulder_range(robot: Delta, leg: int) -> dict[str, str]:
    """The shoulder hinge's MJCF limit attributes: the robot's actuator range of ``leg`` (qpos is
    the absolute theta1: the hinge's ``ref`` is the home angle), ``OPEN_RANGE`` beyond a finite
    side where the other is open; unlimited without one. (The elbow and platform cones of
    :class:`~clavel.JointLimits` bound a direction, which the pair of elbow hinges cannot take:
    they are not written.)"""
    limits = robot.limits
    if limits is None or limits.actuator is None:
        return {"limited": "false"}
    lo, hi = (float(v) for v in limits.actuator[leg])
    if not (math.isfinite(lo) or math.isfinite(hi)):
        return {"limited": "false"}
    lo = lo if math.isfinite(lo) else hi - OPEN_RANGE
    hi = hi if math.isfinite(hi) else lo + OPEN_RANGE
    return {"limited": "true", "range": f"{_f(lo)} {_f(hi)}"}


def _home_qpos(theta: NDArray[np.float64], home: NDArray[np.float64]) -> NDArray[np.float64]:
    """qpos at home in the order MuJoCo numbers the joints: per leg its shoulder then its four
    elbow hinges (zero at home), then the platform's free joint (position, unit quaternion)."""
    q = []
    for i in range(3):
        q += [theta[i], 0.0, 0.0, 0.0, 0.0]
    return np.array(q + list(home) + [1.0, 0.0, 0.0, 0.0])


def write_mjcf(robot: Delta, params: DynamicParams, path: str, **kwargs: Any) -> None:
    """Writes :func:`to_mjcf` to ``path``."""
    text = to_mjcf(robot, params, **kwargs)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
