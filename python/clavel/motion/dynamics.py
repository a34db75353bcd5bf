"""Exact kinematics along a motion and the simplified inverse dynamics (docs/DYNAMICS.md).

Everything here is a batch: positions, velocities and accelerations of shape ``(..., 3)`` (m,
m/s, m/s^2, base frame) give joint angles, rates and accelerations (rad, rad/s, rad/s^2) and
actuator torques (N m, about each actuator axis in the sense of theta1) of the same leading
shape, with a status byte per sample (docs/CONVENTIONS.md, "Failures, statuses and NaN"): a
sample that fails is NaN with its reason, the others are computed as if alone. A single sample
(shape ``(3,)``) that fails raises the :class:`~clavel.errors.PoseError` of its status.

The formulas, leg i with the general leg model (A_i the shoulder, x_i, z_i its leg frame, a_i,
b_i, c_i the platform joint), e_i = cos theta1 x_i + sin theta1 z_i the arm's direction,
n_i = -sin theta1 x_i + cos theta1 z_i = de_i/dtheta1, d_i = C_i - B_i = p + c_i - A_i - a_i e_i
(the forearm, |d_i| = b_i):

* velocity (eq. 13): d_i . v = a_i (d_i . n_i) theta1_dot_i;
* acceleration (the loop differentiated twice; the same as J_theta theta1_ddot = J_p a +
  J_p_dot v - J_theta_dot theta1_dot with the Jacobians' time derivatives of
  :func:`jacobian_rates`): with w_i = v - a_i theta1_dot_i n_i (= d_i's rate),
  a_i (d_i . n_i) theta1_ddot_i = d_i . a + a_i theta1_dot_i^2 (d_i . e_i) + |w_i|^2;
* dynamics (virtual work; docs/DYNAMICS.md, "The dynamic model"): with F = M_k a - M_g g +
  sum_i G_i a_i (theta1_ddot_i n_i - theta1_dot_i^2 e_i) the force the forearms apply to the
  platform (M_k its inertial mass, M_g the mass whose weight it carries, G_i = gamma_i m_f,i the
  rods' coupling; M_k = M_g and G_i = 0 in the two-point model), the forearm forces
  f = J_p^-T F (compression positive) and tau_i = I_i theta1_ddot_i - K_i (g . n_i) +
  Kn_i (g . e_i) + G_i a_i (n_i . a) + J_theta_ii f_i, I_i the inertia about axis i, K_i and Kn_i
  the arm's first moments along and across its line (:class:`~clavel.motion.params.DynamicParams`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Union, cast

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..errors import InputError, error_class
from ..robot import DEFAULT_TOLERANCE, ArrayLike, BatchFailureWarning, BranchLike, Delta, as_vectors
from ..status import Reason, describe
from .params import DynamicParams

__all__ = ["JointMotion", "InverseDynamics", "Energy", "joint_motion", "jacobian_rates", "inverse_dynamics",
           "inverse_dynamics_joint", "gravity_torques", "platform_motion", "energy", "CHUNK"]

#: Samples per pass of the numpy kernel: small enough that its temporaries stay in cache.
CHUNK = 8192

#: The kernel's outputs by name: float arrays, and the status bytes (uint8) under "status".
_Out = dict[str, NDArray[np.generic]]
#: Three rows of a chunk, one per coordinate or leg, (3, n): an array or a list of them.
_Rows = Union[NDArray[np.float64], Sequence[NDArray[np.float64]]]


@dataclass(frozen=True)
class JointMotion:
    """The joint motion of a batch of samples (:func:`joint_motion`).

    ``p``, ``v``, ``a``: platform position (m), velocity (m/s), acceleration (m/s^2), ``(..., 3)``;
    ``theta1`` (rad), ``theta1_dot`` (rad/s), ``theta1_ddot`` (rad/s^2), ``(..., 3)``;
    ``leg_measure`` |sin theta2 sin theta3| ``(..., 3)``; ``det_direct`` det J_p ``(...)`` (a
    float for a single sample); ``status`` ``(...)`` uint8. Failed samples are NaN.
    """

    p: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    theta1: NDArray[np.float64]
    theta1_dot: NDArray[np.float64]
    theta1_ddot: NDArray[np.float64]
    leg_measure: NDArray[np.float64]
    det_direct: Union[NDArray[np.float64], float]
    status: NDArray[np.uint8]

    @property
    def ok(self) -> NDArray[np.bool_]:
        """True where the sample was computed."""
        ok: NDArray[np.bool_] = self.status == 0
        return ok


@dataclass(frozen=True)
class InverseDynamics(JointMotion):
    """:class:`JointMotion` with the actuator torques of the dynamic model.

    ``torque``: tau (N m) at each arm joint, ``(..., 3)`` (the gearbox output; the motor gives
    tau / gear_ratio); ``forearm_force``: f = J_p^-T F (N, compression positive) ``(..., 3)``;
    ``gravity_torque``: the part of tau that holds the robot still against gravity at the
    sample's pose (N m) ``(..., 3)``.
    """

    # Always given: the defaults only let these fields follow JointMotion's.
    torque: NDArray[np.float64] = None  # type: ignore[assignment]  # always given
    forearm_force: NDArray[np.float64] = None  # type: ignore[assignment]  # always given
    gravity_torque: NDArray[np.float64] = None  # type: ignore[assignment]  # always given

    @property
    def power(self) -> NDArray[np.float64]:
        """tau_i theta1_dot_i, W, ``(..., 3)``."""
        return self.torque * self.theta1_dot


@dataclass(frozen=True)
class Energy:
    """Kinetic and potential energy of the model (two-point or rigid rods), J, ``(...)`` each."""

    kinetic: NDArray[np.float64]
    potential: NDArray[np.float64]

    @property
    def total(self) -> NDArray[np.float64]:
        return self.kinetic + self.potential


class _Legs:
    """The legs' constants as arrays: A (3, 3), x (3, 3), z (3, 3) (row i), a (3,), b (3,),
    c (3, 3) (c_i - A_i is kept too)."""

    def __init__(self, robot: Delta) -> None:
        legs = robot.legs
        frames = [leg.frame() for leg in legs]
        self.A: NDArray[np.float64] = np.array([leg.shoulder for leg in legs], dtype=float)
        self.x: NDArray[np.float64] = np.array([f[0] for f in frames])
        self.z: NDArray[np.float64] = np.array([f[2] for f in frames])
        self.a: NDArray[np.float64] = np.array([leg.upper_arm for leg in legs], dtype=float)
        self.b: NDArray[np.float64] = np.array([leg.forearm for leg in legs], dtype=float)
        self.c: NDArray[np.float64] = np.array([leg.platform_joint for leg in legs], dtype=float)
        self.cA = self.c - self.A


def _legs(robot: Delta) -> _Legs:
    if not isinstance(robot, Delta):
        raise InputError(f"robot must be a clavel.Delta, got {robot!r}")
    return _Legs(robot)


def _vectors(x: ArrayLike, name: str,
             lead: Optional[tuple[int, ...]] = None) -> tuple[NDArray[np.float64], tuple[int, ...]]:
    """(flat (N, 3) float64, lead shape); broadcast to ``lead`` when given."""
    a = as_vectors(x, name)
    if lead is not None and a.shape[:-1] != lead:
        try:
            a = np.broadcast_to(a, lead + (3,))
        except ValueError:
            raise InputError(f"{name} of shape {a.shape} does not broadcast to the samples' shape {lead + (3,)}") \
                from None
    return np.ascontiguousarray(a.reshape(-1, 3)), a.shape[:-1]


def _raise_single(status: NDArray[np.generic], what: str, x: NDArray[np.float64]) -> None:
    code = int(status.reshape(-1)[0])
    if code == 0:
        return
    described = _core.describe_status(code)
    reason, leg = (described[0], described[1]) if described is not None else ("unknown", 0)
    shown = "[" + ", ".join(f"{float(v):.6g}" for v in x.reshape(-1)[:3]) + "]"
    raise error_class(code)(f"{what} failed at {shown}: {describe(code)}", reason, leg or None, code, 0.0)


def _kernel(L: _Legs, theta: NDArray[np.float64], p: NDArray[np.float64], v: NDArray[np.float64],
            acc: NDArray[np.float64], joint: bool, params: Optional[DynamicParams], tol: float, out: _Out) -> None:
    """One chunk, in place into ``out`` (arrays (n, 3) / (n,)). ``joint``: v and acc hold
    theta1_dot and theta1_ddot, and the platform's v and a are computed; otherwise the reverse.
    Per leg, with h = p + c_i - A_i (the wrist from the shoulder) and e_i . n_i = 0:
    d . n = h . n, d . e = h . e - a, d = h - a e."""
    th = theta.T
    P, X1, X2 = p.T, v.T, acc.T
    n_pts = th.shape[1]
    ct, st = np.cos(th), np.sin(th)
    d = np.empty((3, 3, n_pts))          # d[i, k]: component k of forearm i
    hx, hz, dn, de = (np.empty((3, n_pts)) for _ in range(4))
    for i in range(3):
        x, z, cA, a = L.x[i], L.z[i], L.cA[i], L.a[i]
        h = [P[k] + cA[k] for k in range(3)]
        hx[i] = h[0] * x[0] + h[1] * x[1] + h[2] * x[2]
        hz[i] = h[0] * z[0] + h[1] * z[1] + h[2] * z[2]
        dn[i] = ct[i] * hz[i] - st[i] * hx[i]
        de[i] = ct[i] * hx[i] + st[i] * hz[i] - a
        act, ast = a * ct[i], a * st[i]
        for k in range(3):
            d[i, k] = h[k] - (act * x[k] + ast * z[k])
    measure = np.abs(dn) / L.b[:, None]          # |sin theta2 sin theta3| = |J_theta_ii| / a_i
    # Cofactors q_i (q_i . d_j = det delta_ij): J_p^-1 = [q_1 q_2 q_3] b_i / det.
    q = np.empty((3, 3, n_pts))
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        q[i, 0] = d[j, 1] * d[k, 2] - d[j, 2] * d[k, 1]
        q[i, 1] = d[j, 2] * d[k, 0] - d[j, 0] * d[k, 2]
        q[i, 2] = d[j, 0] * d[k, 1] - d[j, 1] * d[k, 0]
    det = d[0, 0] * q[0, 0] + d[0, 1] * q[0, 1] + d[0, 2] * q[0, 2]
    det_unit = det / (L.b[0] * L.b[1] * L.b[2])   # det J_p
    ad = L.a[:, None] * dn                         # a_i d_i . n_i = b_i J_theta_ii

    def dot_d(i: int, vec: _Rows) -> NDArray[np.float64]:
        dot: NDArray[np.float64] = d[i, 0] * vec[0] + d[i, 1] * vec[1] + d[i, 2] * vec[2]
        return dot

    def combine(coef: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        """sum_i coef_i q_i / det: the vector whose d_i-components are coef_i."""
        return [(coef[0] * q[0, k] + coef[1] * q[1, k] + coef[2] * q[2, k]) / det for k in range(3)]

    vel: _Rows
    accel: _Rows
    # Overflow too: a sample whose result overflows fails as NON_FINITE_INPUT (_run), silently.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if joint:
            thd, thdd = X1, X2
            vel = combine(ad * thd)                # d_i . v = a_i (d_i . n_i) theta1_dot_i
        else:
            vel = X1
            thd = np.stack([dot_d(i, vel) for i in range(3)]) / ad
        vv = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]
        quad = np.empty((3, n_pts))
        for i in range(3):
            # |w|^2 = |v|^2 - 2 a theta_dot (n . v) + a^2 theta_dot^2, with |n| = 1
            x, z = L.x[i], L.z[i]
            nv = ct[i] * (z[0] * vel[0] + z[1] * vel[1] + z[2] * vel[2]) \
                - st[i] * (x[0] * vel[0] + x[1] * vel[1] + x[2] * vel[2])
            at = L.a[i] * thd[i]
            quad[i] = at * thd[i] * de[i] + vv - 2 * at * nv + at * at
        if joint:
            accel = combine(ad * thdd - quad)      # d_i . a
        else:
            accel = X2
            thdd = (np.stack([dot_d(i, accel) for i in range(3)]) + quad) / ad
        out["theta1_dot"][:] = np.asarray(thd).T
        out["theta1_ddot"][:] = np.asarray(thdd).T
        out["v"][:] = np.asarray(vel).T
        out["a"][:] = np.asarray(accel).T
        out["leg_measure"][:] = measure.T
        out["det_direct"][:] = det_unit
        if params is not None:
            g = params.gravity
            M = params.moving_mass
            F = [M * (accel[k] - g[k]) for k in range(3)]   # the force the forearms apply to the moving mass
            rods = params.rigid_rods
            if rods:
                # Rigid rods: the platform's inertial mass M_k (beta) differs from the weight it
                # carries (M), and the coupling G_i = gamma_i m_i adds G_i a_i (theta1_ddot_i n_i -
                # theta1_dot_i^2 e_i) to the platform's force and G_i a_i (n_i . a) to arm i's torque.
                Mk = params.moving_inertial_mass(L.b)
                G = params.forearm_coupling(L.b)
                F = [Mk * accel[k] - M * g[k] for k in range(3)]
                for i in range(3):
                    ga = G[i] * L.a[i]
                    for k in range(3):
                        n_k = ct[i] * L.z[i][k] - st[i] * L.x[i][k]
                        e_k = ct[i] * L.x[i][k] + st[i] * L.z[i][k]
                        F[k] = F[k] + ga * (thdd[i] * n_k - thd[i] * thd[i] * e_k)
            I = params.arm_inertia(L.a, L.b)
            K = params.arm_moment(L.a)
            Kn = params.arm_moment_across
            across = bool(np.any(Kn != 0))
            torque, gravity_torque, force = (np.empty((3, n_pts)) for _ in range(3))
            for i in range(3):
                gi = (F[0] * q[i, 0] + F[1] * q[i, 1] + F[2] * q[i, 2]) / det          # f_i / b_i
                gg = -M * (g[0] * q[i, 0] + g[1] * q[i, 1] + g[2] * q[i, 2]) / det
                gn = ct[i] * float(g @ L.z[i]) - st[i] * float(g @ L.x[i])            # g . n_i
                tau_g = -K[i] * gn
                if across:  # the arm's centre of mass off its line: + m_a r_n (g . e_i)
                    tau_g = tau_g + Kn[i] * (ct[i] * float(g @ L.x[i]) + st[i] * float(g @ L.z[i]))
                torque[i] = I[i] * thdd[i] + tau_g + ad[i] * gi
                if rods:
                    na = ct[i] * (L.z[i][0] * accel[0] + L.z[i][1] * accel[1] + L.z[i][2] * accel[2]) \
                        - st[i] * (L.x[i][0] * accel[0] + L.x[i][1] * accel[1] + L.x[i][2] * accel[2])
                    torque[i] = torque[i] + G[i] * L.a[i] * na
                gravity_torque[i] = tau_g + ad[i] * gg
                force[i] = gi * L.b[i]
            out["torque"][:] = torque.T
            out["gravity_torque"][:] = gravity_torque.T
            out["forearm_force"][:] = force.T
    # Singular samples: the maps divide by det J_theta or det J_p.
    bad_leg = measure.T <= tol
    status = out["status"]
    ok = status == 0
    first_leg = np.argmax(bad_leg, axis=1)
    sing_leg = bad_leg.any(axis=1) & ok
    status[sing_leg] = (Reason.SINGULAR_JACOBIAN | ((first_leg[sing_leg] + 1) << 4)).astype(np.uint8)
    sing_dir = (np.abs(det_unit) <= tol) & (status == 0)
    status[sing_dir] = Reason.SINGULAR_JACOBIAN


_FIELDS = ("theta1_dot", "theta1_ddot", "v", "a", "leg_measure")
_DYN_FIELDS = ("torque", "gravity_torque", "forearm_force")


def _run(robot: Delta, params: Optional[DynamicParams], theta: NDArray[np.float64], p: NDArray[np.float64],
         x1: NDArray[np.float64], x2: NDArray[np.float64], status: NDArray[np.uint8], joint: bool, tol: float,
         chunk: int) -> _Out:
    n = p.shape[0]
    L = _legs(robot)
    out: _Out = {name: np.empty((n, 3)) for name in _FIELDS}
    out["det_direct"] = np.empty(n)
    if params is not None:
        out.update({name: np.empty((n, 3)) for name in _DYN_FIELDS})
    # Non-finite rates or accelerations fail that sample only.
    bad = ~(np.isfinite(x1).all(axis=1) & np.isfinite(x2).all(axis=1))
    status = np.where((status == 0) & bad, np.uint8(Reason.NON_FINITE_INPUT), status).astype(np.uint8)
    if (status != 0).any():  # failed samples hold NaN: compute on zeros, then blank them
        theta, p, x1, x2 = (np.nan_to_num(x) for x in (theta, p, x1, x2))
    for start in range(0, n, chunk):
        sl = slice(start, min(n, start + chunk))
        part = {k: v[sl] for k, v in out.items()}
        part["status"] = status[sl]
        _kernel(L, theta[sl], p[sl], x1[sl], x2[sl], joint, params, tol, part)
    # A result marked ok is finite, as in the kinematics: finite inputs whose products overflow (a
    # platform speed of 1e160 m/s squared, a mass of 1e308 kg times g) fail their sample as
    # NON_FINITE_INPUT instead of status 0 with inf or NaN.
    overflow = np.zeros(n, dtype=bool)
    for k, v in out.items():
        if k != "status":
            overflow |= ~np.isfinite(v.reshape(n, -1)).all(axis=1)
    status = np.where((status == 0) & overflow, np.uint8(Reason.NON_FINITE_INPUT), status).astype(np.uint8)
    failed = status != 0
    for k, v in out.items():
        v[failed] = np.nan
    out["status"] = status
    return out


def _check_params(params: object) -> None:
    if not isinstance(params, DynamicParams):
        raise InputError(f"params must be a clavel.motion.DynamicParams, got {params!r}")


def _solve(robot: Delta, params: Optional[DynamicParams], x0: ArrayLike, x1: Optional[ArrayLike],
           x2: Optional[ArrayLike], joint: bool, mode: BranchLike, tol: float, chunk: int,
           what: str) -> tuple[_Out, NDArray[np.float64], NDArray[np.float64], tuple[int, ...]]:
    """Checks the three inputs (positions or angles, their rates and accelerations), solves the
    IK on ``mode`` (a branch) or the FK in ``mode`` (an assembly) with ``joint``, runs the
    kernel; returns (out, theta1, p, lead shape)."""
    names = ("theta1", "theta1_dot", "theta1_ddot") if joint else ("p", "v", "a")
    f0, lead = _vectors(x0, names[0])
    f1, _ = _vectors(np.zeros(3) if x1 is None else x1, names[1], lead)
    f2, _ = _vectors(np.zeros(3) if x2 is None else x2, names[2], lead)
    if joint:
        theta, (p, status) = f0, robot.fk(f0, cast(str, mode), return_status=True)  # with joint, an assembly
    else:
        p, (theta, status) = f0, robot.ik(f0, mode, return_status=True)
    out = _run(robot, params, theta, p, f1, f2, np.asarray(status, dtype=np.uint8).copy(), joint, tol, chunk)
    if lead == ():
        _raise_single(out["status"], what, f0)
    theta = np.where(out["status"][:, None] == 0, theta, np.nan)
    return out, theta, p, lead


def _shape(out: _Out, theta: NDArray[np.float64], p: NDArray[np.float64], lead: tuple[int, ...]) -> dict[str, Any]:
    """The fields of a :class:`JointMotion` (or :class:`InverseDynamics`) by name, in the samples'
    shape (``det_direct`` a float for a single sample)."""
    shaped: dict[str, Any] = {k: (v.reshape(lead + (3,)) if v.ndim == 2 else v.reshape(lead)) for k, v in out.items()}
    shaped["theta1"] = theta.reshape(lead + (3,))
    pp = p.copy()
    pp[out["status"] != 0] = np.nan
    shaped["p"] = pp.reshape(lead + (3,))
    if lead == ():
        shaped["det_direct"] = float(shaped["det_direct"])
    return shaped


def _tol(tol: float) -> float:
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (math.isfinite(tol) and tol >= 0):
        raise InputError(f"tol must be a finite number >= 0, got {tol!r}")
    return float(tol)


def joint_motion(robot: Delta, p: ArrayLike, v: ArrayLike | None = None, a: ArrayLike | None = None,
                 branch: BranchLike = "out", *, tol: float = DEFAULT_TOLERANCE,
                 chunk: int = CHUNK) -> JointMotion:
    """theta1, theta1_dot = J v and theta1_ddot = J_theta^-1 (J_p a + J_p_dot v - J_theta_dot
    theta1_dot) along samples ``p``, ``v``, ``a`` ``(..., 3)`` (m, m/s, m/s^2; v and a broadcast,
    default zero) on ``branch``. Samples within ``tol`` of a singularity (leg measure or
    |det J_p|) get the status SINGULAR_JACOBIAN with NaN rates."""
    out, theta, pf, lead = _solve(robot, None, p, v, a, False, branch, _tol(tol), chunk, "joint motion")
    s = _shape(out, theta, pf, lead)
    return JointMotion(**{k: s[k] for k in ("p", "v", "a", "theta1", "theta1_dot", "theta1_ddot", "leg_measure",
                                             "det_direct", "status")})


def inverse_dynamics(robot: Delta, params: DynamicParams, p: ArrayLike, v: ArrayLike | None = None,
                     a: ArrayLike | None = None, branch: BranchLike = "out", *, tol: float = DEFAULT_TOLERANCE,
                     chunk: int = CHUNK) -> InverseDynamics:
    """Actuator torques (N m) of the dynamic model (two-point or rigid rods) along samples ``p``, ``v``, ``a``
    ``(..., 3)`` (m, m/s, m/s^2; v and a broadcast, default zero) on ``branch``, with the joint
    motion (:class:`InverseDynamics`). 10^6 samples take a fraction of a second."""
    _check_params(params)
    out, theta, pf, lead = _solve(robot, params, p, v, a, False, branch, _tol(tol), chunk, "inverse dynamics")
    return InverseDynamics(**_shape(out, theta, pf, lead))


def gravity_torques(robot: Delta, params: DynamicParams, p: ArrayLike, branch: BranchLike = "out", *,
                    tol: float = DEFAULT_TOLERANCE) -> NDArray[np.float64]:
    """The torques (N m) ``(..., 3)`` that hold the robot still at ``p`` (m) against gravity. A
    single position that fails raises its error; in a batch, failed positions are NaN with a
    :class:`~clavel.robot.BatchFailureWarning` (:func:`inverse_dynamics` gives their status)."""
    d = inverse_dynamics(robot, params, p, None, None, branch, tol=tol)
    status = np.asarray(d.status)
    if status.any():  # a single position has raised already
        first = int(np.flatnonzero(status)[0])
        warnings.warn(f"gravity torques: {int(np.count_nonzero(status))} of {status.size} positions failed "
                      f"(values NaN), first at flat index {first}: {describe(int(status.reshape(-1)[first]))}; "
                      f"inverse_dynamics gives the per-position status", BatchFailureWarning, stacklevel=2)
    return d.torque


def platform_motion(robot: Delta, theta1: ArrayLike, theta1_dot: ArrayLike | None = None,
                    theta1_ddot: ArrayLike | None = None, assembly: str = "below", *,
                    tol: float = DEFAULT_TOLERANCE, chunk: int = CHUNK) -> JointMotion:
    """The platform's p (direct kinematics), v = J_p^-1 J_theta theta1_dot and
    a = J_p^-1 (J_theta theta1_ddot + J_theta_dot theta1_dot - J_p_dot v) from joint samples
    ``(..., 3)`` (rad, rad/s, rad/s^2) in ``assembly``."""
    out, theta, p, lead = _solve(robot, None, theta1, theta1_dot, theta1_ddot, True, assembly, _tol(tol), chunk,
                                 "platform motion")
    s = _shape(out, theta, p, lead)
    return JointMotion(**{k: s[k] for k in ("p", "v", "a", "theta1", "theta1_dot", "theta1_ddot", "leg_measure",
                                             "det_direct", "status")})


def inverse_dynamics_joint(robot: Delta, params: DynamicParams, theta1: ArrayLike,
                           theta1_dot: ArrayLike | None = None, theta1_ddot: ArrayLike | None = None,
                           assembly: str = "below", *, tol: float = DEFAULT_TOLERANCE,
                           chunk: int = CHUNK) -> InverseDynamics:
    """The torques (N m) for a joint-space motion ``(..., 3)`` (rad, rad/s, rad/s^2), the platform
    in ``assembly`` (:func:`platform_motion` gives its p, v, a)."""
    _check_params(params)
    out, theta, p, lead = _solve(robot, params, theta1, theta1_dot, theta1_ddot, True, assembly, _tol(tol), chunk,
                                 "inverse dynamics")
    return InverseDynamics(**_shape(out, theta, p, lead))


def jacobian_rates(robot: Delta, p: ArrayLike, v: ArrayLike, branch: BranchLike = "out", *,
                   tol: float = DEFAULT_TOLERANCE) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                            NDArray[np.uint8]]:
    """The time derivatives of J_p and J_theta at ``p`` moving at ``v`` (``(..., 3)``, m, m/s):
    ``(J_p_dot (..., 3, 3) 1/s, J_theta_dot (..., 3, 3) diagonal m/s, status (...))``.

    Row i of J_p_dot is w_i / b_i with w_i = v - a_i theta1_dot_i n_i (the forearm's rate), and
    J_theta_dot_ii = a_i (w_i . n_i - theta1_dot_i d_i . e_i) / b_i."""
    m = joint_motion(robot, p, v, None, branch, tol=tol)
    L = _legs(robot)
    theta = np.asarray(m.theta1)
    ct, st = np.cos(theta), np.sin(theta)
    e = ct[..., None] * L.x + st[..., None] * L.z          # (..., 3 legs, 3)
    n = ct[..., None] * L.z - st[..., None] * L.x
    pp = np.asarray(m.p)[..., None, :]
    d = pp + L.cA - L.a[:, None] * e
    w = np.asarray(m.v)[..., None, :] - (L.a * m.theta1_dot)[..., None] * n
    jp_dot = w / L.b[:, None]
    diag = L.a * (np.sum(w * n, axis=-1) - m.theta1_dot * np.sum(d * e, axis=-1)) / L.b
    jt_dot = np.zeros(diag.shape + (3,))
    idx = np.arange(3)
    jt_dot[..., idx, idx] = diag
    return jp_dot, jt_dot, m.status


def energy(robot: Delta, params: DynamicParams, theta1: ArrayLike, theta1_dot: ArrayLike, p: ArrayLike,
           v: ArrayLike) -> Energy:
    """Kinetic and potential energy (J) of the model at joint angles and rates ``(..., 3)``
    (rad, rad/s) with the platform at ``p`` moving at ``v`` (m, m/s): T = 1/2 sum I_i
    theta1_dot_i^2 + 1/2 M_k |v|^2 (+ sum G_i a_i theta1_dot_i (n_i . v) for rigid rods),
    V = -sum (m g . x) over the arms' centres of mass, the elbows' and the platform's weights (an
    independent route for the energy-balance identity)."""
    _check_params(params)
    L = _legs(robot)
    th = np.asarray(theta1, dtype=float)
    thd = np.asarray(theta1_dot, dtype=float)
    pp = np.asarray(p, dtype=float)
    vv = np.asarray(v, dtype=float)
    g = params.gravity
    e = np.cos(th)[..., None] * L.x + np.sin(th)[..., None] * L.z
    n = np.cos(th)[..., None] * L.z - np.sin(th)[..., None] * L.x
    k = np.cross(L.x, L.z)  # -y_i, the actuator axis
    com = L.A + params.upper_arm_com[:, None] * e
    if params.upper_arm_com_across.any() or params.upper_arm_com_axial.any():
        com = com + params.upper_arm_com_across[:, None] * n + params.upper_arm_com_axial[:, None] * k
    elbow = L.A + L.a[:, None] * e
    if params.rigid_rods:
        # T of the rods: 1/2 m (alpha |B'|^2 + beta |v|^2 + 2 gamma B' . v), B' = a theta1_dot n.
        kinetic = 0.5 * np.sum(params.arm_inertia(L.a, L.b) * thd ** 2, axis=-1) \
            + 0.5 * params.moving_inertial_mass(L.b) * np.sum(vv * vv, axis=-1) \
            + np.sum(params.forearm_coupling(L.b) * L.a * thd * np.sum(n * vv[..., None, :], axis=-1), axis=-1)
    else:
        kinetic = 0.5 * np.sum(params.arm_inertia(L.a) * thd ** 2, axis=-1) \
            + 0.5 * params.moving_mass * np.sum(vv * vv, axis=-1)
    potential = -(np.sum(params.upper_arm_mass * (com @ g), axis=-1)
                  + np.sum(params.elbow_point_mass * (elbow @ g), axis=-1)
                  + params.moving_mass * (pp @ g))
    # The platform shares of the forearms sit at the platform joints C_i = p + c_i, not at p.
    potential = potential - np.sum((1 - params.forearm_elbow_share) * params.forearm_mass * (L.c @ g))
    return Energy(kinetic=kinetic, potential=potential)
