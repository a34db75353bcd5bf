"""Motor sizing: per-actuator figures over a cycle, and the worst case over the usable workspace.

Over a cycle (:func:`cycle_sizing`): peak and RMS torque, peak speed and peak power per actuator,
at the arm joint and at the motor (torque / n, speed * n for gear ratio n; an ideal gearbox).
With joint friction, a gearbox efficiency and catalogue motors' torque-speed envelopes:
:func:`clavel.motion.drives.fit_motors` (which motors fit, at which ratio, with what margin).

Over the workspace (:func:`workspace_sizing`), at every node of a grid where the robot is usable
(reachable, condition number of J within ``condition_max``, within the joint limits), exactly:

* ``speed_gain``: the largest joint speed per unit Cartesian speed, max_i |row i of J|_2
  (rad/s per m/s): the worst direction of motion;
* ``force_gain``: the largest torque per newton of force at the platform in the worst direction,
  max_i |column i of J_theta J_p^-T|_2 (N m / N = m); ``payload_gain`` the same for the weight
  of a payload (the force along gravity), per newton of weight;
* ``worst_torque``: the largest |tau_i| for any motion through the node with speed <= ``speed``
  and acceleration <= ``acceleration`` (m/s, m/s^2). tau_i = c_i + l_i . a + v^T Q_i v exactly
  (the model is linear in a and quadratic in v), so the maximum over |a| <= A, |v| <= V is
  A |l_i| + max(|c_i + V^2 lambda_max(Q_i)|, |c_i + V^2 lambda_min(Q_i)|, |c_i|), found from ten
  evaluations of the inverse dynamics per node;
* ``worst_speed``: ``speed_gain * speed``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import ArrayLike, BranchLike, Delta
from .dynamics import InverseDynamics, inverse_dynamics
from .params import DynamicParams
from .timelaw import Trajectory

__all__ = ["CycleSizing", "cycle_sizing", "WorkspaceSizing", "workspace_sizing"]


@dataclass(frozen=True)
class CycleSizing:
    """Per actuator (3,): ``peak_torque``, ``rms_torque`` (N m, arm joint), ``peak_speed``
    (rad/s), ``peak_power`` (W, |tau theta1_dot|), ``motor_peak_torque``, ``motor_rms_torque``
    (N m), ``motor_peak_speed`` (rad/s, and ``motor_peak_rpm``); ``cycle_time`` (s); ``motion``
    the :class:`~clavel.motion.dynamics.InverseDynamics` along the cycle."""

    peak_torque: NDArray[np.float64]
    rms_torque: NDArray[np.float64]
    peak_speed: NDArray[np.float64]
    peak_power: NDArray[np.float64]
    motor_peak_torque: NDArray[np.float64]
    motor_rms_torque: NDArray[np.float64]
    motor_peak_speed: NDArray[np.float64]
    cycle_time: float
    motion: InverseDynamics

    @property
    def motor_peak_rpm(self) -> NDArray[np.float64]:
        return self.motor_peak_speed * 60 / (2 * np.pi)

    def rows(self) -> list[dict[str, float]]:
        """One dict per actuator, for tables."""
        return [{"actuator": i + 1, "peak_torque_Nm": float(self.peak_torque[i]),
                 "rms_torque_Nm": float(self.rms_torque[i]), "peak_speed_rad_s": float(self.peak_speed[i]),
                 "peak_power_W": float(self.peak_power[i]), "motor_peak_torque_Nm": float(self.motor_peak_torque[i]),
                 "motor_rms_torque_Nm": float(self.motor_rms_torque[i]),
                 "motor_peak_rpm": float(self.motor_peak_rpm[i])} for i in range(3)]


def cycle_sizing(robot: Delta, params: DynamicParams, trajectory: Trajectory,
                 branch: BranchLike = "out") -> CycleSizing:
    """The sizing figures of one cycle (``trajectory`` from start to end; the RMS is over its
    duration, trapezoidal rule). Raises InputError when some sample fails (unreachable or
    singular): a cycle the robot cannot make has no sizing."""
    if not isinstance(trajectory, Trajectory):
        raise InputError(f"trajectory must be a clavel.motion.Trajectory, got {trajectory!r}")
    d = inverse_dynamics(robot, params, trajectory.p, trajectory.v, trajectory.a, branch)
    bad = np.flatnonzero(d.status)
    if bad.size:
        from ..status import describe
        k = bad[0]
        raise InputError(f"the cycle fails at t = {trajectory.t[k]:.4f} s, p = {np.round(trajectory.p[k], 6).tolist()} m: "
                         f"{describe(int(d.status[k]))}")
    t = trajectory.t
    tau = d.torque
    rms = np.sqrt(np.trapezoid(tau ** 2, t, axis=0) / trajectory.duration)
    n = params.gear_ratio
    peak_t = np.abs(tau).max(axis=0)
    peak_w = np.abs(d.theta1_dot).max(axis=0)
    return CycleSizing(peak_torque=peak_t, rms_torque=rms, peak_speed=peak_w,
                       peak_power=np.abs(d.power).max(axis=0), motor_peak_torque=peak_t / n,
                       motor_rms_torque=rms / n, motor_peak_speed=peak_w * n, cycle_time=trajectory.duration,
                       motion=d)


@dataclass(frozen=True)
class WorkspaceSizing:
    """Maps over a grid (shape ``shape``; node coordinates ``points`` (..., 3), m): ``usable``
    bool, and, NaN where not usable, ``speed_gain`` (rad/s per m/s), ``force_gain`` and
    ``payload_gain`` (N m / N), ``worst_torque`` (N m, the largest over the actuators) and
    ``worst_speed`` (rad/s). ``speed`` (m/s) and ``acceleration`` (m/s^2) are the bounds used."""

    points: NDArray[np.float64]
    usable: NDArray[np.bool_]
    speed_gain: NDArray[np.float64]
    force_gain: NDArray[np.float64]
    payload_gain: NDArray[np.float64]
    worst_torque: NDArray[np.float64]
    worst_speed: NDArray[np.float64]
    speed: float
    acceleration: float

    def worst(self, name: str) -> tuple[float, NDArray[np.float64]]:
        """The largest value of map ``name`` and the node (m) where it is."""
        values = getattr(self, name)
        if not np.isfinite(values).any():
            raise InputError("no usable node in the grid")
        k = int(np.nanargmax(values))
        return float(values.reshape(-1)[k]), self.points.reshape(-1, 3)[k]


def workspace_sizing(robot: Delta, params: DynamicParams, points: ArrayLike, *, speed: float,
                     acceleration: float, condition_max: Optional[float] = 20.0,
                     branch: BranchLike = "out") -> WorkspaceSizing:
    """The worst-case maps at ``points`` (..., 3) (m) for Cartesian ``speed`` (m/s) and
    ``acceleration`` (m/s^2) bounds (see the module docs). Nodes whose condition number of
    J = J_theta^-1 J_p exceeds ``condition_max`` (None: no bound) are not usable."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim < 1 or pts.shape[-1] != 3:
        raise InputError(f"points must have shape (..., 3), got {pts.shape}")
    for name, v in (("speed", speed), ("acceleration", acceleration)):
        if not (v >= 0 and np.isfinite(v)):
            raise InputError(f"{name} must be a finite number >= 0, got {v!r}")
    lead = pts.shape[:-1]
    flat = pts.reshape(-1, 3)
    n = flat.shape[0]
    an = robot.analyse(flat, branch)
    usable = an.status == 0
    if condition_max is not None:
        usable &= an.condition <= condition_max
    J = robot.jacobians(flat, branch)
    ok = usable & (J.status == 0)
    jp, jt = J.direct, np.diagonal(J.inverse, axis1=1, axis2=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        jmat = np.linalg.solve(np.where(ok[:, None, None], np.eye(3) * jt[:, :, None], np.eye(3)),
                               np.where(ok[:, None, None], jp, np.eye(3)))    # J = J_theta^-1 J_p
        speed_gain = np.linalg.norm(jmat, axis=2).max(axis=1)
        # tau = J_theta J_p^-T F: row i of J_theta J_p^-T is the map of F to tau_i.
        jpinv_t = np.linalg.inv(np.where(ok[:, None, None], jp, np.eye(3))).transpose(0, 2, 1)
        force_map = jt[:, :, None] * jpinv_t
        force_gain = np.linalg.norm(force_map, axis=2).max(axis=1)
        g = params.gravity
        gdir = g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, -1.0])
        payload_gain = np.abs(force_map @ (-gdir)).max(axis=1)
    # tau_i = c + l . a + v^T Q v from ten evaluations.
    zero = np.zeros((n, 3))
    eye = np.eye(3)

    def tau(v: NDArray[np.float64], a: NDArray[np.float64]) -> NDArray[np.float64]:
        return inverse_dynamics(robot, params, flat, v, a, branch).torque

    c = tau(zero, zero)
    lin = np.stack([tau(zero, np.broadcast_to(eye[k], (n, 3))) - c for k in range(3)], axis=-1)   # (n, 3 legs, 3)
    diag = [tau(np.broadcast_to(eye[k], (n, 3)), zero) - c for k in range(3)]
    Q = np.empty((n, 3, 3, 3))
    for k in range(3):
        Q[:, :, k, k] = diag[k]
        for m in range(k + 1, 3):
            both = tau(np.broadcast_to(eye[k] + eye[m], (n, 3)), zero) - c
            Q[:, :, k, m] = Q[:, :, m, k] = 0.5 * (both - diag[k] - diag[m])
    with np.errstate(invalid="ignore", over="ignore"):  # an overflow is refused below, by name
        lam = np.linalg.eigvalsh(np.nan_to_num(Q))            # (n, 3 legs, 3)
        V2 = float(speed) * float(speed)  # inf, not an OverflowError (speed ** 2), when it overflows
        worst_v = np.maximum.reduce([np.abs(c + V2 * lam[..., -1]), np.abs(c + V2 * lam[..., 0]), np.abs(c)])
        worst = acceleration * np.linalg.norm(lin, axis=-1) + worst_v
        worst_torque = worst.max(axis=1)
    # A usable node's figures are finite: a speed or an acceleration bound (or a mass) so large that
    # they overflow is refused by name, rather than maps of inf marked usable.
    with np.errstate(over="ignore"):
        maps = np.stack([speed_gain, force_gain, payload_gain, worst_torque, speed_gain * speed], axis=-1)
    # The gains alone may be infinite at a singular node (condition_max=None keeps such nodes); an
    # overflow is finite gains whose worst torque or speed is not.
    overflow = ok & np.isfinite(maps[:, :3]).all(axis=-1) & ~np.isfinite(maps[:, 3:]).all(axis=-1)
    if overflow.any():
        k = int(np.flatnonzero(overflow)[0])
        raise InputError(f"the sizing of {int(overflow.sum())} usable node(s) is not finite, first at "
                         f"{np.round(flat[k], 6).tolist()} m: speed = {speed!r} m/s, acceleration = "
                         f"{acceleration!r} m/s^2 or the dynamic parameters are too large")
    nan = ~ok

    def shaped(x: NDArray[np.float64]) -> NDArray[np.float64]:
        x = np.where(nan, np.nan, x)
        return x.reshape(lead)

    return WorkspaceSizing(points=pts, usable=ok.reshape(lead), speed_gain=shaped(speed_gain),
                           force_gain=shaped(force_gain), payload_gain=shaped(payload_gain),
                           worst_torque=shaped(worst_torque), worst_speed=shaped(maps[..., 4]),
                           speed=float(speed), acceleration=float(acceleration))
