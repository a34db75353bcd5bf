"""Time-optimal scaling of a path with TOPP-RA (the ``toppra`` package).

TOPP-RA (Pham and Pham, reachability analysis) finds, on a grid of arc lengths s_0 .. s_N, the
fastest speeds s_dot_k such that every constraint of the form a(s) s_ddot + b(s) s_dot^2 + c(s)
in a polytope holds at the grid points, with s_ddot constant between them. Each smooth piece of
a :class:`~clavel.motion.paths.Path` is scaled from rest to rest. The constraints, from
:class:`~clavel.motion.limits.MotionLimits`:

* joint speeds |theta1_dot_i| <= w_i and accelerations |theta1_ddot_i| <= alpha_i: toppra's own
  ``JointVelocityConstraint`` and ``JointAccelerationConstraint`` on the joint path theta1(s),
  whose derivatives clavel gives exactly (theta_s = J p_s, theta_ss = the joint acceleration for
  v = p_s, a = p_ss);
* torques |tau_i| <= tau_max_i: tau = a(s) s_ddot + b(s) s_dot^2 + c(s) exactly with a = tau(p,
  0, p_s) - c, b = tau(p, p_s, p_ss) - c, c = tau(p, 0, 0) (the simplified model is linear in
  the acceleration and quadratic in the velocity), evaluated in one batch;
* the Cartesian speed |v| = s_dot <= v_max and per-axis acceleration |p_s s_ddot + p_ss s_dot^2|
  <= a_max.

The constraints hold at the grid points; between them the motion can exceed a bound by a small
amount that shrinks with the grid step (``grid``). :func:`time_optimal` returns the timed
trajectory and the profiles; check it with :func:`clavel.motion.checks.check`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import BranchLike, Delta
from ..status import describe
from .dynamics import inverse_dynamics, joint_motion
from .limits import MotionLimits
from .params import DynamicParams
from .paths import Path, PathSamples
from .timelaw import MAX_SAMPLES, Profile, ProfileSamples, SampleLimitError, Trajectory, timed

__all__ = ["time_optimal", "GridProfile", "TOPPError", "toppra_available"]


class TOPPError(InputError):
    """TOPP-RA found no feasible scaling (``reason`` "infeasible": a bound cannot be met even at
    rest), the path leaves the workspace ("unreachable"), or toppra is missing ("missing")."""

    def __init__(self, message: str, reason: str = "infeasible") -> None:
        super().__init__(message)
        self.reason = reason


def toppra_available() -> bool:
    """Whether the ``toppra`` package imports."""
    try:
        import toppra  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True)
class GridProfile(Profile):
    """A profile from grid speeds: arc lengths ``s`` (K+1,) from 0 (m), speeds ``sd`` (K+1,)
    (m/s), constant acceleration between grid points."""

    s: NDArray[np.float64]
    sd: NDArray[np.float64]
    # Made by __post_init__: the constant acceleration of each step (K,), the time at each grid point (K+1,).
    _u: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    _t: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        ds = np.diff(self.s)
        # A speed that underflows to 0 (a bound of 1e-300 m/s) gives an infinite step time: the
        # duration is then infinite, which timed() refuses by name (SampleLimitError), so no
        # RuntimeWarning is printed before that error.
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (self.sd[1:] ** 2 - self.sd[:-1] ** 2) / (2 * ds)
            dt = 2 * ds / (self.sd[1:] + self.sd[:-1])
        object.__setattr__(self, "_u", u)
        object.__setattr__(self, "_t", np.concatenate([[0.0], np.cumsum(dt)]))

    @property
    def distance(self) -> float:
        return float(self.s[-1])

    @property
    def duration(self) -> float:
        return float(self._t[-1])

    @property
    def times(self) -> NDArray[np.float64]:
        """The time at each grid point, s."""
        return self._t

    def evaluate(self, t: NDArray[np.float64]) -> ProfileSamples:
        t = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.duration)
        k = np.clip(np.searchsorted(self._t, t, side="right") - 1, 0, len(self._u) - 1)
        tau = t - self._t[k]
        u = self._u[k]
        s = self.s[k] + self.sd[k] * tau + 0.5 * u * tau ** 2
        return np.minimum(s, self.distance), self.sd[k] + u * tau, u


def _joint_path_class() -> type[Any]:
    """The class of :func:`time_optimal`'s joint paths (a toppra path type: toppra is imported here)."""
    import toppra

    class _JointPath(toppra.interpolator.AbstractGeometricPath):  # type: ignore[misc]  # toppra is untyped
        """theta1(s) of a Cartesian piece on a branch, with exact derivatives (toppra's path API)."""

        def __init__(self, robot: Delta, path: Path, s0: float, s1: float, branch: BranchLike) -> None:
            self.robot, self.cartesian, self.s0, self.s1, self.branch = robot, path, s0, s1, branch

        def cartesian_at(self, s: Union[float, NDArray[np.float64]]) -> PathSamples:
            return self.cartesian.evaluate(self.s0 + np.asarray(s, dtype=float).reshape(-1),
                                           left=np.asarray(s).reshape(-1) >= self.s1 - self.s0)

        def __call__(self, path_positions: Union[float, NDArray[np.float64]], order: int = 0) -> NDArray[np.float64]:
            scalar = np.ndim(path_positions) == 0
            p, d1, d2 = self.cartesian_at(path_positions)
            m = joint_motion(self.robot, p, d1, d2, self.branch)
            bad = np.flatnonzero(m.status)
            if bad.size:
                k = bad[0]
                raise TOPPError(f"the path leaves the usable workspace at s = {self.s0 + np.ravel(path_positions)[k]:.6g}"
                                f" m, p = {np.round(p[k], 6).tolist()} m: {describe(int(m.status[k]))}", "unreachable")
            out = (m.theta1, m.theta1_dot, m.theta1_ddot)[order]
            return out[0, :] if scalar else out

        @property
        def dof(self) -> int:
            return 3

        @property
        def path_interval(self) -> NDArray[np.float64]:
            return np.array([0.0, self.s1 - self.s0])

    return _JointPath


def _constraints(robot: Delta, params: Optional[DynamicParams], limits: MotionLimits,
                 branch: BranchLike) -> list[Any]:
    """toppra's constraints for ``limits`` (toppra's objects)."""
    import toppra
    from toppra.constraint import DiscretizationType, LinearConstraint, canlinear_colloc_to_interpolate

    out: list[Any] = []
    if limits.joint_speed is not None:
        out.append(toppra.constraint.JointVelocityConstraint(np.stack([-limits.joint_speed, limits.joint_speed], 1)))
    if limits.joint_acceleration is not None:
        out.append(toppra.constraint.JointAccelerationConstraint(
            np.stack([-limits.joint_acceleration, limits.joint_acceleration], 1),
            discretization_scheme=DiscretizationType.Interpolation))

    class _Torque(LinearConstraint):  # type: ignore[misc]  # toppra is untyped
        """|tau_i| <= tau_max_i with tau = a s_ddot + b s_dot^2 + c from clavel's inverse dynamics."""

        def __init__(self, tau_max: NDArray[np.float64], params: DynamicParams) -> None:
            super().__init__()
            self.tau_max = tau_max
            self.params = params
            self.identical = True
            self.set_discretization_type(DiscretizationType.Interpolation)

        def compute_constraint_params(self, path: Any, gridpoints: NDArray[np.float64], *args: Any,
                                      **kwargs: Any) -> Any:
            """toppra's constraint parameters on ``path`` (a joint path of :func:`_joint_path_class`)."""
            params = self.params
            p, d1, d2 = path.cartesian_at(gridpoints)
            zero = np.zeros_like(p)
            c = inverse_dynamics(robot, params, p, zero, zero, path.branch).torque
            a = inverse_dynamics(robot, params, p, zero, d1, path.branch).torque - c
            b = inverse_dynamics(robot, params, p, d1, d2, path.branch).torque - c
            F = np.vstack([np.eye(3), -np.eye(3)])
            g = np.concatenate([self.tau_max, self.tau_max])
            # Interpolation: the bound also holds at the next grid point with this step's s_ddot.
            return canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, gridpoints, identical=True)

    class _Cartesian(LinearConstraint):  # type: ignore[misc]  # toppra is untyped
        """|v| = s_dot <= v_max (x = s_dot^2 bound) and |p_s s_ddot + p_ss s_dot^2|_k <= a_max."""

        def __init__(self, speed: Optional[float], accel: Optional[float]) -> None:
            super().__init__()
            self.speed, self.accel = speed, accel
            self.identical = True

        def compute_constraint_params(self, path: Any, gridpoints: NDArray[np.float64], *args: Any,
                                      **kwargs: Any) -> tuple[Optional[NDArray[np.float64]], ...]:
            """toppra's constraint parameters on ``path`` (a joint path of :func:`_joint_path_class`)."""
            n = len(gridpoints)
            xbound = None
            if self.speed is not None:
                xbound = np.tile([0.0, self.speed ** 2], (n, 1))
            if self.accel is None:
                return None, None, None, None, None, None, xbound
            _, d1, d2 = path.cartesian_at(gridpoints)
            F = np.vstack([np.eye(3), -np.eye(3)])
            g = np.full(6, self.accel)
            return d1, d2, np.zeros_like(d1), F, g, None, xbound

    if limits.torque is not None:
        if params is None:
            raise InputError("a torque limit needs the dynamic parameters (params)")
        out.append(_Torque(limits.torque, params))
    if limits.speed is not None or limits.acceleration is not None:
        out.append(_Cartesian(limits.speed, limits.acceleration))
    return out


def time_optimal(robot: Delta, path: Path, limits: MotionLimits, params: Optional[DynamicParams] = None, *,
                 branch: BranchLike = "out", dt: float = 1e-3, grid: float = 2e-3,
                 min_points: int = 50) -> tuple[Trajectory, list[GridProfile]]:
    """The time-optimal rest-to-rest scaling of each smooth piece of ``path`` under ``limits``
    (TOPP-RA), sampled every ``dt`` s. ``grid``: the largest grid step along the path (m), at
    least ``min_points`` grid points per piece. ``params`` are needed for a torque limit.

    Returns ``(trajectory, profiles)``. Raises :class:`TOPPError` when toppra is missing, when
    the path leaves the workspace, or when no scaling meets the limits."""
    if not toppra_available():
        raise TOPPError("time-optimal scaling needs the toppra package (pip install toppra)", "missing")
    import toppra.algorithm as algo

    if not isinstance(limits, MotionLimits) or not limits.any:
        raise InputError("time_optimal needs MotionLimits with at least one bound")
    if not (grid > 0 and math.isfinite(grid)):
        raise InputError(f"grid must be a positive step (m), got {grid!r}")
    import logging
    logging.getLogger("toppra").setLevel(logging.ERROR)  # its failures come back as TOPPError
    JointPath = _joint_path_class()
    constraints = _constraints(robot, params, limits, branch)
    profiles: list[GridProfile] = []
    for s0, s1, cap in path.pieces():
        piece_limits = constraints
        if cap is not None:  # a piece's own speed cap (G-code feed, CSV speed) joins the bounds
            piece_limits = constraints + _constraints(robot, params, MotionLimits(speed=min(cap, limits.speed or cap)),
                                                      branch)
        jp = JointPath(robot, path, s0, s1, branch)
        steps = (s1 - s0) / grid
        if not steps + 1 <= MAX_SAMPLES:  # counted before the grid is allocated
            raise SampleLimitError(f"a path piece of {s1 - s0:.6g} m on a grid of {grid:.6g} m is {steps + 1:.6g} "
                                   f"grid points, more than the limit of {MAX_SAMPLES:,} (max_samples; "
                                   f"docs/DYNAMICS.md): use a larger grid", steps + 1, MAX_SAMPLES)
        n = max(int(math.ceil(steps)), min_points)
        gridpoints = np.linspace(0.0, s1 - s0, n + 1)
        # The curvature jumps where segments meet (a line into an arc): constrain both sides.
        inner = path.breaks[(path.breaks > s0 + 1e-9) & (path.breaks < s1 - 1e-9)] - s0
        eps = 1e-7 * max(s1 - s0, 1e-3)
        gridpoints = np.unique(np.concatenate([gridpoints, inner - eps, inner + eps]))
        jp(gridpoints)  # raises TOPPError where the path leaves the workspace
        instance = algo.TOPPRA(piece_limits, jp, gridpoints=gridpoints, solver_wrapper="seidel")
        sdd, sd, _ = instance.compute_parameterization(0.0, 0.0)
        if sd is None:
            raise TOPPError(f"TOPP-RA found no feasible scaling of the piece from s = {s0:.6g} to {s1:.6g} m: "
                            f"{instance.problem_data.return_code}; some bound cannot be met even at rest "
                            f"(a torque limit below the gravity torque?)")
        sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
        sd[0] = sd[-1] = 0.0
        profiles.append(GridProfile(gridpoints, sd))
    return timed(path, None, dt, profiles=profiles), profiles
