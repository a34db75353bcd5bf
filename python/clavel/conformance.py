"""Conformance vectors for the C library (``crates/clavel-ffi``, header ``clavel.h``): the answers
of this package for a set of robots, poses and queries, written as JSON for a program in another
language to check itself against (the C test program in ``tests/c/`` does; docs/FFI.md).

    python3 -m clavel.conformance OUT.json

What is in the file (``format`` "clavel-conformance", ``version`` 1; SI units, base frame,
docs/CONVENTIONS.md):

* ``robots``: the presets (the paper's robot, ``paper`` = R, r, a, b with the default leg angles),
  the robot as built of ``examples/as-built.toml`` (with joint limits), and the example printers
  (``examples/klipper-printer.cfg``, ``examples/fluidnc-config.yaml``,
  ``examples/grblhal-settings.txt``, and a RepRapFirmware ``M669 K10`` line with per-tower values
  and arm-angle limits), each with ``firmware`` (the parameter set as the firmware writes it) and,
  for every robot, ``legs`` (the general model: shoulder, axis, zero direction, upper arm, forearm,
  platform joint) and ``limits`` (null, or the actuator ranges and cones with their axes: the
  Python :class:`~clavel.JointLimits` with every leg filled in, inf for no limit).
* per robot, ``ik`` (each pose on all 8 branches), ``fk`` (each assembly), ``leg_angle`` (one leg,
  knee out), ``jacobians`` (J_p, the diagonal of J_theta, the inverse-kinematics Jacobian
  d theta1/dp = J_theta^-1 J_p, its 2-norm condition number and the singularity measure),
  ``segment_speed`` (the largest feed rate along moves, from :func:`segment_speed`, with the
  statuses a failing move may give), ``envelope`` (a certified table, small enough to ship, with
  ``contains`` and ``clip`` queries, and ``f32``: the table in float32 as
  ``clavel_envelope_to_f32`` writes it, :func:`table_f32`).
* ``bad_input``: inputs that every function must refuse with CLAVEL_BAD_INPUT.

Each expected answer has ``status``, the name of the C status code (:data:`STATUS_OF_REASON` maps
the core's reasons to them), and ``code``, the core's status byte (:mod:`clavel.status`: reason in
the low nibble, 1-based leg in the high one). Floats are written exactly: JSON numbers are the
shortest decimals that read back to the same double, and the non-finite values, which JSON has
not, are the strings ``"nan"``, ``"inf"`` and ``"-inf"``.
"""

from __future__ import annotations

import json
import math
import os
import sys
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .analysis.envelope import Envelope, envelope
from .errors import ClavelError
from .firmware import fluidnc, grblhal, klipper, rrf
from .legs import JointLimits
from .presets import PRESETS, preset
from .robot import DEFAULT_LEG_ANGLES, MEASURE_MIN, Delta
from .robotfile import loads_robot
from .status import Reason

__all__ = ["FORMAT", "VERSION", "STATUS_OF_REASON", "STATUS_NAMES", "status_name", "vectors", "write", "main"]

FORMAT = "clavel-conformance"
VERSION = 1
F64 = NDArray[np.float64]

#: The C status codes, in the header's order (``CLAVEL_OK`` = 0).
STATUS_NAMES: tuple[str, ...] = ("CLAVEL_OK", "CLAVEL_UNREACHABLE", "CLAVEL_JOINT_LIMIT", "CLAVEL_SINGULAR",
                                 "CLAVEL_NEAR_SINGULAR", "CLAVEL_BAD_INPUT", "CLAVEL_OUTSIDE_ENVELOPE")

#: The C status of each reason of the core (:class:`clavel.Reason`).
STATUS_OF_REASON: dict[Reason, str] = {
    Reason.FOREARM_TOO_SHORT_ACROSS_Y: "CLAVEL_UNREACHABLE",
    Reason.TOO_FAR_IN_LEG_PLANE: "CLAVEL_UNREACHABLE",
    Reason.TOO_CLOSE_IN_LEG_PLANE: "CLAVEL_UNREACHABLE",
    Reason.WRIST_ON_SHOULDER_AXIS: "CLAVEL_SINGULAR",
    Reason.FOREARMS_CANNOT_MEET: "CLAVEL_UNREACHABLE",
    Reason.COLLINEAR_SPHERE_CENTRES: "CLAVEL_SINGULAR",
    Reason.NON_FINITE_INPUT: "CLAVEL_BAD_INPUT",
    Reason.SINGULAR_JACOBIAN: "CLAVEL_SINGULAR",
    Reason.CLOSED_FORM_DEGENERATE: "CLAVEL_SINGULAR",
    Reason.INCONSISTENT_POSE: "CLAVEL_BAD_INPUT",
    Reason.NOT_IDEAL_LEGS: "CLAVEL_BAD_INPUT",
    Reason.ACTUATOR_LIMIT: "CLAVEL_JOINT_LIMIT",
    Reason.ELBOW_CONE_LIMIT: "CLAVEL_JOINT_LIMIT",
    Reason.PLATFORM_CONE_LIMIT: "CLAVEL_JOINT_LIMIT",
}

#: Poses per robot sampled inside its certified envelope, and the envelope's table.
INSIDE = 24
ENVELOPE_TABLE = {"slabs": 16, "sectors": 16, "max_level": 1}
SEED = 19

#: A RepRapFirmware rotary delta with per-tower arms, rods and bearing heights, a tower angle
#: correction and arm-angle limits (millimetres, degrees).
RRF_EXAMPLE = "M669 K10 U170:171:170 L320:320:321.5 H412.9:413.4:412.9 R33.9 A-60:80 X0.5 B150\n"


def status_name(code: int) -> str:
    """The C status name of a core status byte (0: ``CLAVEL_OK``)."""
    if code == 0:
        return "CLAVEL_OK"
    return STATUS_OF_REASON[Reason(code & 0x0F)]


# -- exact floats ------------------------------------------------------------------------------
def num(v: float) -> Union[float, str]:
    """A double as JSON: itself (Python writes the shortest round-trip decimal), or "nan",
    "inf", "-inf"."""
    x = float(v)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def nums(a: Iterable[float]) -> list[Union[float, str]]:
    return [num(v) for v in np.asarray(list(a), dtype=float).ravel()]


def _status(code: Any) -> dict[str, Any]:
    c = int(code)
    return {"status": status_name(c), "code": c}


# -- robots ------------------------------------------------------------------------------------
def _limits(lim: Optional[JointLimits]) -> Optional[dict[str, Any]]:
    if lim is None:
        return None
    actuator = lim.actuator if lim.actuator is not None else ((-math.inf, math.inf),) * 3
    elbow = lim.elbow_cone if lim.elbow_cone is not None else (math.pi,) * 3
    platform = lim.platform_cone if lim.platform_cone is not None else (math.pi,) * 3
    return {"actuator": [nums(r) for r in actuator], "elbow_cone": nums(elbow), "elbow_axis": [nums(a) for a in lim.elbow_axis],
            "platform_cone": nums(platform), "platform_axis": [nums(a) for a in lim.platform_axis]}


def _robot_entry(name: str, robot: Delta, paper: bool, firmware: Optional[dict[str, Any]]) -> dict[str, Any]:
    entry: dict[str, Any] = {"name": name}
    if paper:
        entry["paper"] = {"base_radius": num(robot.base_radius), "platform_radius": num(robot.platform_radius),
                          "upper_arm": num(robot.upper_arm), "forearm": num(robot.forearm)}
    if firmware is not None:
        entry["firmware"] = firmware
    entry["legs"] = [{"shoulder": nums(leg.shoulder), "axis": nums(leg.axis),
                      "zero_direction": nums(leg.zero_direction), "upper_arm": num(leg.upper_arm),
                      "forearm": num(leg.forearm), "platform_joint": nums(leg.platform_joint)} for leg in robot.legs]
    entry["limits"] = _limits(robot.limits)
    return entry


def _examples() -> Optional[Path]:
    """The repository's examples/ folder: beside the package when it runs from a checkout, else
    in the working directory (an installed package run from the checkout's root)."""
    here = Path(str(resources.files(__package__))).resolve()
    for folder in (here.parent.parent / "examples", Path.cwd() / "examples"):
        if (folder / "klipper-printer.cfg").is_file():
            return folder
    return None


def robots() -> list[tuple[str, Delta, bool, Optional[dict[str, Any]]]]:
    """(name, robot, is the paper's robot with the default legs, firmware parameters) of every
    robot of the vectors."""
    out: list[tuple[str, Delta, bool, Optional[dict[str, Any]]]] = []
    for name in sorted(PRESETS):
        robot = preset(name)
        out.append((name, robot, tuple(robot.leg_angles) == tuple(DEFAULT_LEG_ANGLES) and robot.is_ideal, None))
    folder = _examples()
    if folder is None:
        raise ClavelError("the conformance vectors read the repository's examples/ folder: run from a checkout")
    built = loads_robot((folder / "as-built.toml").read_text(encoding="utf-8"), "examples/as-built.toml")
    out.append(("as-built", built, False, None))
    # The paper's robot with the as-built robot's joint limits: the limits on exact legs.
    out.append(("default-limits", preset("default").with_limits(built.limits), False, None))

    cfg = klipper.read_klipper(folder / "klipper-printer.cfg")
    k_robot, height = klipper.from_klipper(cfg)
    out.append(("klipper-printer", k_robot, False, {
        "kind": "klipper", "units": "mm, deg",
        "shoulder_radius": num(cfg.shoulder_radius_mm), "shoulder_height": num(height),
        "angles": nums(cfg.angles_deg), "upper_arm": nums(cfg.upper_arm_lengths_mm or ()),
        "lower_arm": nums(cfg.lower_arm_lengths_mm or ())}))

    rcfg = rrf.read_rrf(RRF_EXAMPLE, name="config.g")
    r_robot, bearing = rrf.from_rrf(rcfg)
    out.append(("rrf-as-built", r_robot, False, {
        "kind": "rrf", "units": "mm, deg", "text": RRF_EXAMPLE.strip(),
        "U": nums(rcfg.U), "L": nums(rcfg.L), "H": nums(rcfg.H), "R": num(rcfg.R), "A": nums(rcfg.A),
        "X": num(rcfg.X), "Y": num(rcfg.Y), "Z": num(rcfg.Z), "arm_angle_limits": "A" in rcfg.given,
        "bearing_height": num(bearing)}))

    fcfg = fluidnc.read_fluidnc(folder / "fluidnc-config.yaml")
    # clavel_fluidnc_robot_* build parallel_delta's geometry: FluidNC 4's up_degrees, a joint limit
    # of the Python robot, is the caller's to add (docs/FFI.md), so the vectors' robot is without it.
    out.append(("fluidnc", fluidnc.from_fluidnc(fcfg).without_limits(), True, {
        "kind": "fluidnc", "units": "mm", "crank_mm": num(float(fcfg.crank_mm)),
        "base_triangle_mm": num(float(fcfg.base_triangle_mm)), "linkage_mm": num(float(fcfg.linkage_mm)),
        "end_effector_triangle_mm": num(float(fcfg.end_effector_triangle_mm))}))

    gcfg = grblhal.read_grblhal(folder / "grblhal-settings.txt")
    g_robot = grblhal.from_grblhal(gcfg)
    settings = {f"${k}": num(float(v)) for k, v in sorted(gcfg.settings.items()) if 640 <= k <= 648}
    out.append(("grblhal", g_robot, False, {"kind": "grblhal", "units": "mm, deg", **settings}))
    return out


# -- poses -------------------------------------------------------------------------------------
def _inside(env: Envelope, count: int, rng: np.random.Generator) -> F64:
    """``count`` points drawn uniformly from the envelope's table (rejection in its bounding box)."""
    good = env.rout > env.rin
    if not good.any():
        return np.zeros((0, 3))
    r_max = float(np.max(np.where(good, env.rout, 0.0)))
    z_lo, z_hi = env.z_range
    z_hi += env.dz
    found: list[F64] = []
    total = 0
    for _ in range(200):
        c = rng.uniform([-r_max, -r_max, z_lo], [r_max, r_max, z_hi], size=(256, 3))
        keep = c[np.asarray(env.contains(c), bool)]
        found.append(keep)
        total += len(keep)
        if total >= count:
            break
    return np.concatenate(found)[:count]


def _stretched(robot: Delta) -> F64:
    """Straight below the base with every leg stretched (an inverse singularity), for the
    paper's robot: sqrt((R - r)^2 + z^2) = a + b."""
    d = robot.base_radius - robot.platform_radius
    return np.array([0.0, 0.0, -math.sqrt((robot.upper_arm + robot.forearm) ** 2 - d * d)])


def _limit_poses(robot: Delta, rng: np.random.Generator, count: int) -> F64:
    """Reachable poses that fail the joint limits on the knee-out branch (none without limits)."""
    if robot.limits is None:
        return np.zeros((0, 3))
    reach = robot.reach
    c = rng.uniform([-reach, -reach, -reach], [reach, reach, 0.5 * reach], size=(20000, 3))
    _, status = robot.ik(c, 0, return_status=True)
    reasons = status & 0x0F
    picked: list[F64] = []
    for reason in (Reason.ACTUATOR_LIMIT, Reason.ELBOW_CONE_LIMIT, Reason.PLATFORM_CONE_LIMIT):
        picked.append(c[reasons == reason][: max(1, count // 3)])
    return np.concatenate(picked)


def poses(robot: Delta, env: Envelope, rng: np.random.Generator) -> F64:
    """The poses of one robot: inside its envelope, reachable outside it, past the joint limits,
    unreachable ones, and where the paper's robot is singular."""
    reach = robot.reach
    inside = _inside(env, INSIDE, rng)
    home = np.asarray(env.home, float)[None, :] if np.all(np.isfinite(env.home)) else np.zeros((0, 3))
    # Outside the envelope but mostly reachable: off the axis, high and low.
    wide = rng.uniform([-0.6 * reach, -0.6 * reach, -reach], [0.6 * reach, 0.6 * reach, 0.2 * reach], size=(8, 3))
    far = np.array([[0.0, 0.0, -3.0 * reach], [2.0 * reach, 0.0, -0.5 * reach], [0.0, 0.0, 0.0]])
    extra = [_limit_poses(robot, rng, 6)]
    if robot.is_ideal and robot.limits is None:
        extra.append(_stretched(robot)[None, :])
    return np.concatenate([home, inside, wide, far] + extra)


# -- the answers -------------------------------------------------------------------------------
def _ik(robot: Delta, p: F64) -> list[dict[str, Any]]:
    out = []
    for k in range(8):
        theta, status = robot.ik(p, k, return_status=True)
        for q, t, s in zip(p, theta, status):
            out.append({"p": nums(q), "branch": k, **_status(s), "theta1": nums(t) if s == 0 else None})
    return out


def _fk(robot: Delta, p: F64, rng: np.random.Generator) -> list[dict[str, Any]]:
    """FK of the IK's angles on the knee-out and knee-in branches, and of random angles (many
    with no solution)."""
    thetas = []
    for k in (0, 7):
        theta, status = robot.ik(p, k, return_status=True)
        thetas.append(theta[status == 0])
    thetas.append(rng.uniform(-math.pi, math.pi, size=(8, 3)))
    theta1 = np.concatenate(thetas)
    out = []
    for assembly, name in ((0, "below"), (1, "above")):
        q, status = robot.fk(theta1, name, return_status=True)
        for t, x, s in zip(theta1, q, status):
            out.append({"theta1": nums(t), "assembly": assembly, **_status(s), "p": nums(x) if s == 0 else None})
    return out


def _leg_angle(robot: Delta, p: F64) -> list[dict[str, Any]]:
    """One leg on the knee-out branch, from the whole IK: every leg of a pose the IK solves, and
    the leg the IK names where it fails (the legs are independent; a failure names the first
    failing leg, so the other legs of such a pose are not checked here)."""
    theta, status = robot.ik(p, 0, return_status=True)
    out = []
    for q, t, s in zip(p, theta, status):
        if s == 0:
            for leg in range(3):
                out.append({"leg": leg, "p": nums(q), **_status(0), "theta1": num(t[leg])})
        elif s >> 4:
            out.append({"leg": int(s >> 4) - 1, "p": nums(q), **_status(s), "theta1": None})
    return out


def _jacobians(robot: Delta, p: F64) -> list[dict[str, Any]]:
    out = []
    for k in (0, 7):
        jac = robot.jacobians(p, k)
        an = robot.analyse(p, k)
        rates, rate_status = robot.joint_rates(p, np.zeros_like(p), k, return_status=True)
        for i, q in enumerate(p):
            s = int(jac.status[i])
            entry: dict[str, Any] = {"p": nums(q), "branch": k, **_status(s)}
            if s == 0:
                inverse = np.diagonal(jac.inverse[i])
                entry["direct"] = nums(jac.direct[i])
                entry["inverse"] = nums(inverse)
                entry["measure"] = num(an.measure[i])
                entry["condition"] = num(an.condition[i])
                # d theta1/dp = J_theta^-1 J_p: defined where no J_theta_ii is 0 (the map's status).
                entry["ik_jacobian_status"] = status_name(int(rate_status[i]))
                entry["ik_jacobian"] = (nums(jac.direct[i] / inverse[:, None]) if rate_status[i] == 0 else None)
                entry["near_singular"] = bool(an.measure[i] < MEASURE_MIN)
            out.append(entry)
    return out


def _envelope(env: Envelope, rng: np.random.Generator) -> dict[str, Any]:
    good = env.rout > env.rin
    r_max = float(np.max(np.where(good, env.rout, 0.0))) if good.any() else 0.1
    z_lo, z_hi = env.z0, env.z0 + env.slabs * env.dz
    span = z_hi - z_lo
    q = rng.uniform([-1.2 * r_max, -1.2 * r_max, z_lo - 0.1 * span], [1.2 * r_max, 1.2 * r_max, z_hi + 0.1 * span],
                    size=(48, 3))
    q = np.concatenate([q, _inside(env, 16, rng), env.home[None, :],
                        np.array([[math.nan, 0.0, z_lo], [0.0, math.inf, z_lo]])])
    inside = np.asarray(env.contains(np.where(np.isfinite(q), q, 0.0)), bool) & np.isfinite(q).all(axis=1)
    contains = [{"p": nums(x), "status": "CLAVEL_OK" if np.isfinite(x).all() else "CLAVEL_BAD_INPUT",
                 "inside": bool(v)} for x, v in zip(q, inside)]
    starts = _inside(env, 12, rng)
    ends = rng.uniform([-1.5 * r_max, -1.5 * r_max, z_lo - 0.2 * span], [1.5 * r_max, 1.5 * r_max, z_hi + 0.2 * span],
                       size=(len(starts), 3))
    starts = np.concatenate([starts, starts[:2], q[:4]])
    ends = np.concatenate([ends, starts[2:4], ends[:4]])
    clipped = env.clip(starts, ends)
    clip = []
    for a, b, c in zip(starts, ends, clipped):
        ok = bool(np.all(np.isfinite(c)))
        clip.append({"p0": nums(a), "p1": nums(b), "status": "CLAVEL_OK" if ok else "CLAVEL_OUTSIDE_ENVELOPE",
                     "p": nums(c) if ok else None})
    rin32, rout32 = table_f32(env.rin.ravel(), env.rout.ravel())
    return {"z0": num(env.z0), "dz": num(env.dz), "slabs": env.slabs, "sectors": env.sectors,
            "pieces": int(env.rin.shape[2]), "condition_max": num(env.condition_max),
            "measure_min": num(env.measure_min), "branch": env.branch, "side": env.side,
            "rin": nums(env.rin.ravel()), "rout": nums(env.rout.ravel()),
            "f32": {"z0": num(float(np.float32(env.z0))), "dz": num(float(np.float32(env.dz))),
                    "rin": nums(rin32.astype(np.float64)), "rout": nums(rout32.astype(np.float64))},
            "contains": contains, "clip": clip}


def _round_up_f32(x: F64) -> NDArray[np.float32]:
    """``x`` rounded to the nearest float32 no smaller than it."""
    f = x.astype(np.float32)
    low = f.astype(np.float64) < x
    f[low] = np.nextafter(f[low], np.float32(np.inf))
    return f


def table_f32(rin: F64, rout: F64) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """The conservative float32 pieces of an envelope table's (flat arrays of inner and outer
    radii, m): |rin| rounded up and rout rounded down, and [inf, -inf] for a piece the double
    query cannot use (rin > rout, rout <= 0, NaN), so that each float32 piece lies inside its
    double one, as ``clavel_envelope_to_f32`` writes them (docs/FFI.md)."""
    rin = np.asarray(rin, np.float64)
    rout = np.asarray(rout, np.float64)
    with np.errstate(invalid="ignore", over="ignore"):
        used = (rin <= rout) & (rout > 0.0)
        a = _round_up_f32(np.where(used, np.abs(rin), 0.0))
        b = -_round_up_f32(np.where(used, -rout, 0.0))
    used &= a <= b
    return (np.where(used, a, np.float32(np.inf)).astype(np.float32),
            np.where(used, b, np.float32(-np.inf)).astype(np.float32))


# -- the largest feed rate along a segment -----------------------------------------------------
SEGMENT_SAMPLES = 4001


def segment_speed(robot: Delta, p0: F64, p1: F64, max_rate: F64, max_accel: F64, branch: int,
                  samples: int = SEGMENT_SAMPLES) -> tuple[list[str], float, float, float]:
    """The reference of the largest feed rate v (length/s) along the straight segment p0 -> p1 at
    which every joint keeps |theta1_i'| <= max_rate_i (rad/s) and, moving at constant v,
    |theta1_i''| = v^2 |d^2 theta1_i / ds^2| <= max_accel_i (rad/s^2): ``(statuses, v, v_rate,
    v_accel)``. d theta1/ds = J u (u the unit direction, J = J_theta^-1 J_p, the Python API's
    joint rates of the velocity u) at ``samples`` points along the segment, its derivative by
    central differences of those (second order); the suprema over the samples. Where samples
    fail, ``statuses`` are the C statuses of the failures along the segment, in order (a
    function sampling the segment more coarsely meets one of them first); else ["CLAVEL_OK"]."""
    d = p1 - p0
    length = float(np.linalg.norm(d))
    u = d / length
    s = np.linspace(0.0, length, samples)
    pts = p0[None, :] + s[:, None] * u[None, :]
    rates, status = robot.joint_rates(pts, np.broadcast_to(u, pts.shape), branch, return_status=True)
    bad = np.flatnonzero(status != 0)
    if len(bad):
        names = list(dict.fromkeys(status_name(int(c)) for c in status[bad]))
        return names, math.nan, math.nan, math.nan
    curvature = np.gradient(rates, s, axis=0, edge_order=2)
    with np.errstate(divide="ignore"):
        v_rate = float(np.min(max_rate / np.max(np.abs(rates), axis=0)))
        v_accel = float(np.min(np.sqrt(max_accel / np.max(np.abs(curvature), axis=0))))
    return ["CLAVEL_OK"], min(v_rate, v_accel), v_rate, v_accel


def _segments(robot: Delta, env: Envelope, rng: np.random.Generator) -> list[dict[str, Any]]:
    """Segments inside the envelope (short and long, rate- or acceleration-bound, one limit
    infinite), and segments that leave the reachable workspace."""
    starts = _inside(env, 8, rng)
    ends = _inside(env, 8, rng)
    reach = robot.reach
    out = []
    for i, (a, b) in enumerate(zip(starts, ends)):
        if i % 4 == 3:  # a short segment
            b = a + 0.01 * (b - a)
        rate = np.array([3.0, 2.5, 4.0]) if i % 2 == 0 else np.array([math.inf, 3.0, 3.0])
        accel = np.array([40.0, 50.0, 30.0]) if i % 3 else np.array([math.inf] * 3)
        statuses, v, vr, va = segment_speed(robot, a, b, rate, accel, 0)
        out.append({"p0": nums(a), "p1": nums(b), "max_rate": nums(rate), "max_accel": nums(accel), "branch": 0,
                    "statuses": statuses, "speed": num(v) if statuses == ["CLAVEL_OK"] else None,
                    "rate_speed": num(vr), "accel_speed": num(va)})
    if len(starts):
        a = starts[0]
        b = a + np.array([0.0, 0.0, -3.0 * reach])
        rate, accel = np.array([3.0, 3.0, 3.0]), np.array([40.0, 40.0, 40.0])
        statuses, v, vr, va = segment_speed(robot, a, b, rate, accel, 0)
        out.append({"p0": nums(a), "p1": nums(b), "max_rate": nums(rate), "max_accel": nums(accel), "branch": 0,
                    "statuses": statuses, "speed": None, "rate_speed": num(vr), "accel_speed": num(va)})
    return out


def _bad_input() -> dict[str, Any]:
    """Inputs every function must refuse (CLAVEL_BAD_INPUT) on any valid robot, and paper
    robots that cannot be built."""
    nan, inf = math.nan, math.inf
    return {
        "points": [nums(v) for v in ([nan, 0.0, -0.5], [0.0, inf, -0.5], [0.0, 0.0, -inf])],
        "angles": [nums(v) for v in ([nan, 0.0, 0.0], [0.0, 0.0, inf])],
        "branches": [8, 255, 4294967295],
        "assemblies": [-1, 2, 100],
        "legs": [-1, 3, 1000],
        "paper": [_paper_case(v) for v in ([0.0, 0.05, 0.3, 0.8], [0.2, 0.05, -0.3, 0.8], [0.2, 0.05, 0.3, nan],
                                           [0.2, -0.05, 0.3, 0.8], [inf, 0.05, 0.3, 0.8], [0.2, 0.0, 0.3, 0.8],
                                           [0.2, 0.05, 0.0, 0.8], [0.2, 0.05, 0.3, -inf])],
    }


def _paper_case(args: Sequence[float]) -> dict[str, Any]:
    """The paper's constructor on ``args`` (R, r, a, b): its status as the Python API has it."""
    try:
        Delta(base_radius=args[0], platform_radius=args[1], upper_arm=args[2], forearm=args[3])
        status = "CLAVEL_OK"
    except ClavelError:
        status = "CLAVEL_BAD_INPUT"
    return {"args": nums(args), "status": status}


def vectors(seed: int = SEED) -> dict[str, Any]:
    """All the vectors as plain data (see the module's docs)."""
    rng = np.random.default_rng(seed)
    entries = []
    for name, robot, paper, firmware in robots():
        env = envelope(robot, **ENVELOPE_TABLE)  # type: ignore[arg-type]
        p = poses(robot, env, rng)
        entry = _robot_entry(name, robot, paper, firmware)
        entry["ik"] = _ik(robot, p)
        entry["fk"] = _fk(robot, p, rng)
        entry["leg_angle"] = _leg_angle(robot, p)
        entry["jacobians"] = _jacobians(robot, p)
        entry["segment_speed"] = _segments(robot, env, rng)
        entry["envelope"] = _envelope(env, rng)
        entries.append(entry)
    return {"format": FORMAT, "version": VERSION,
            "units": {"length": "m", "angle": "rad"}, "frame": "base (z up, base plane at z = 0)",
            "floats": "shortest round-trip decimals; non-finite values as the strings nan, inf, -inf",
            "status_names": list(STATUS_NAMES), "measure_min": num(MEASURE_MIN),
            "robots": entries, "bad_input": _bad_input()}


def write(path: Union[str, "os.PathLike[str]"], seed: int = SEED) -> None:
    """Writes :func:`vectors` to ``path`` (JSON)."""
    text = json.dumps(vectors(seed), allow_nan=False, separators=(",", ":")) + "\n"
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python3 -m clavel.conformance OUT.json``: 0 on success, 2 on a usage or output error."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1 or args[0].startswith("-"):
        print("usage: python3 -m clavel.conformance OUT.json", file=sys.stderr)
        return 2
    try:
        write(args[0])
    except OSError as e:
        print(f"clavel.conformance: cannot write {args[0]}: {e.strerror}", file=sys.stderr)
        return 2
    except ClavelError as e:
        print(f"clavel.conformance: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
