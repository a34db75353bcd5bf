"""Checks of a trajectory: where it leaves the workspace, comes near or crosses a singularity,
needs a branch or assembly switch, breaks a joint limit or a speed, acceleration or torque bound.

Each :class:`Finding` is a run of consecutive samples (its start and end times, s) with the
position (m) and the value at its worst sample, and the leg where one is to blame:

================================  ===========================================================
kind                              when
================================  ===========================================================
``leaves_workspace``              the inverse kinematics fails (unreachable on the branch)
``joint_limit``                   an actuator range or a passive joint's cone is exceeded
``singular``                      within ``tol`` of a singularity (the rates are undefined)
``near_inverse_singularity``      leg measure |sin theta2 sin theta3| below ``inverse_margin``
``near_direct_singularity``       |det J_p| below ``direct_margin``
``assembly_switch``               det J_p changes sign between two samples: the path crosses
                                  a direct singularity, where the assembly mode changes
``branch_switch``                 a leg passes a type-1 point where the smooth continuation of
                                  its motion is the other knee (the arm would swing through)
``joint_speed``, ``joint_acceleration``, ``torque``, ``speed``, ``acceleration``
                                  |value| above its :class:`~clavel.motion.limits.MotionLimits`
================================  ===========================================================

The bounds are checked between the samples too: where a bounded quantity comes near its bound,
the sampling is refined from the motion itself (:func:`check`'s ``refine`` and ``near``), so an
excess between two samples is found.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import DEFAULT_TOLERANCE, Analysis, BranchLike, Delta, branch_index
from ..status import Reason, describe
from .dynamics import InverseDynamics, JointMotion, inverse_dynamics, joint_motion
from .limits import MotionLimits
from .params import DynamicParams
from .timelaw import Trajectory

__all__ = ["Finding", "CheckReport", "check", "KINDS", "BOUND_KINDS", "REFINE_BUDGET"]

KINDS = ("leaves_workspace", "joint_limit", "singular", "near_inverse_singularity", "near_direct_singularity",
         "assembly_switch", "branch_switch", "joint_speed", "joint_acceleration", "torque", "speed", "acceleration")
_LIMIT_REASONS = (Reason.ACTUATOR_LIMIT, Reason.ELBOW_CONE_LIMIT, Reason.PLATFORM_CONE_LIMIT)
_UNITS = {"joint_speed": "rad/s", "joint_acceleration": "rad/s^2", "torque": "N m", "speed": "m/s",
          "acceleration": "m/s^2", "near_inverse_singularity": "", "near_direct_singularity": ""}


@dataclass(frozen=True)
class Finding:
    """One finding: ``kind`` (see :data:`KINDS`), ``leg`` (1-based, or None), the run's
    ``t_start`` and ``t_end`` (s), ``position`` (m, (3,)) and ``value`` at its worst sample, the
    ``limit`` it is compared with (None where there is none), and a sentence."""

    kind: str
    leg: Optional[int]
    t_start: float
    t_end: float
    position: tuple[float, ...]
    value: float
    limit: Optional[float]
    message: str


@dataclass(frozen=True)
class CheckReport:
    """The findings, in time order, and the motion they were computed on."""

    findings: list[Finding]
    motion: JointMotion = field(repr=False)

    @property
    def ok(self) -> bool:
        """True when nothing was found."""
        return not self.findings

    def of_kind(self, kind: str) -> list[Finding]:
        return [f for f in self.findings if f.kind == kind]

    def summary(self) -> str:
        if self.ok:
            return "no findings"
        return "\n".join(f.message for f in self.findings)


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """(first, last) index of each run of True."""
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return []
    d = np.diff(np.concatenate([[0], m.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def _excess(value: float, bound: float) -> tuple[str, str]:
    """``value`` and ``bound`` with the fewest significant digits (at least 4) that show them
    apart: 3.00004 > 3 reads "3.00004 > 3", not "3 > 3"."""
    for digits in range(4, 18):
        a, b = f"{value:.{digits}g}", f"{bound:.{digits}g}"
        if a != b:
            return a, b
    return repr(float(value)), repr(float(bound))


def _fmt_p(p: NDArray[np.float64]) -> str:
    return "(" + ", ".join(f"{1e3 * float(x):.1f}" for x in p) + ") mm"


#: The findings of a bound (what the refinement between samples looks for).
BOUND_KINDS = ("joint_speed", "joint_acceleration", "torque", "speed", "acceleration")
#: The most samples the refinement between samples adds (the intervals nearest their bound first).
REFINE_BUDGET = 200_000


def check(robot: Delta, trajectory: Trajectory, params: Optional[DynamicParams] = None,
          limits: Optional[MotionLimits] = None, *, branch: BranchLike = "out", inverse_margin: float = 0.05,
          direct_margin: float = 0.05, tol: float = DEFAULT_TOLERANCE, refine: int = 16,
          near: float = 0.05) -> CheckReport:
    """Checks ``trajectory`` on ``branch`` (see the module docs). ``params`` (for the torques) and
    ``limits`` are optional; ``inverse_margin`` and ``direct_margin`` are dimensionless (the leg
    measure and |det J_p|, each 0 at a singularity and at most 1).

    Between the samples: where a bounded quantity may come within ``near`` (a fraction) of its
    bound inside a sampling interval (the larger end plus twice the interpolation error bound
    |f''| dt^2 / 8, from the second differences), the interval is sampled ``refine`` times finer
    from the motion itself (:meth:`~clavel.motion.timelaw.Trajectory.evaluate`, a trajectory of
    :func:`~clavel.motion.timelaw.timed` or :func:`~clavel.motion.topp.time_optimal`), and the
    bounds' findings are those of the refined samples: an excess between two samples is found.
    ``refine=0``, or a trajectory known at its samples only, checks the samples alone. The
    report's ``motion`` is always that of the trajectory's own samples."""
    if not isinstance(trajectory, Trajectory):
        raise InputError(f"trajectory must be a clavel.motion.Trajectory, got {trajectory!r}")
    if isinstance(refine, bool) or not isinstance(refine, int) or refine < 0:
        raise InputError(f"refine must be a whole number >= 0, got {refine!r}")
    if not 0 <= near < 1:
        raise InputError(f"near must be a fraction in [0, 1), got {near!r}")
    kw = dict(branch=branch, inverse_margin=inverse_margin, direct_margin=direct_margin, tol=tol)
    report = _check(robot, trajectory, params, limits, **kw)  # type: ignore[arg-type]
    limits = limits or MotionLimits()
    if refine < 2 or trajectory.at is None or not limits.any:
        return report
    fine = _refined(trajectory, report.motion, limits, refine, near)
    if fine is None:
        return report
    fine_report = _check(robot, fine, params, limits, **kw)  # type: ignore[arg-type]
    found = [f for f in report.findings if f.kind not in BOUND_KINDS]
    found += [f for f in fine_report.findings if f.kind in BOUND_KINDS]
    found.sort(key=lambda f: (f.t_start, KINDS.index(f.kind), f.leg or 0))
    return CheckReport(found, report.motion)


def _refined(trajectory: Trajectory, motion: JointMotion, limits: MotionLimits, refine: int,
             near: float) -> Optional[Trajectory]:
    """The trajectory with ``refine - 1`` samples more inside every sampling interval where a
    bounded quantity may come within ``near`` of its bound (None where there is none)."""
    n = trajectory.t.size
    closeness = np.zeros(n - 1)   # per interval: the largest value / bound it may reach

    def reach(ratio: NDArray[np.float64]) -> NDArray[np.float64]:
        """Per interval, the larger end plus twice the interpolation bound |f''| dt^2 / 8, f'' dt^2
        estimated by the second differences at its ends: where a peak (or a kink) may lie between
        samples well below the bound, the interval is refined too."""
        d2 = np.zeros(ratio.size)
        d2[1:-1] = np.abs(ratio[2:] - 2 * ratio[1:-1] + ratio[:-2])
        reached: NDArray[np.float64] = np.maximum(ratio[:-1], ratio[1:]) + np.maximum(d2[:-1], d2[1:]) / 4
        return reached

    quantities = [(motion.theta1_dot, limits.joint_speed), (motion.theta1_ddot, limits.joint_acceleration)]
    if isinstance(motion, InverseDynamics):
        quantities.append((motion.torque, limits.torque))
    for values, bound in quantities:
        if bound is not None:
            ratio = np.nan_to_num(np.abs(values) / bound, nan=0.0, posinf=0.0)
            for i in range(3):
                closeness = np.maximum(closeness, reach(ratio[:, i]))
    for mag, limit in ((trajectory.speed, limits.speed), (np.abs(trajectory.a).max(axis=1), limits.acceleration)):
        if limit is not None:
            closeness = np.maximum(closeness, reach(mag / limit))
    chosen = np.flatnonzero(closeness >= 1 - near)
    if chosen.size == 0:
        return None
    if chosen.size * (refine - 1) > REFINE_BUDGET:  # the intervals nearest their bound first
        keep = REFINE_BUDGET // (refine - 1)
        chosen = np.sort(chosen[np.argsort(-closeness[chosen], kind="stable")[:keep]])
    t = trajectory.t
    frac = np.arange(1, refine) / refine
    extra = (t[chosen, None] + (t[chosen + 1] - t[chosen])[:, None] * frac).reshape(-1)
    p, v, a, s = trajectory.evaluate(extra)
    order = np.argsort(np.concatenate([t, extra]), kind="stable")
    times = np.concatenate([t, extra])[order]
    keep_mask = np.concatenate([[True], np.diff(times) > 0])   # increasing times only
    stacked = [np.concatenate([x, y])[order][keep_mask] for x, y in ((trajectory.p, p), (trajectory.v, v),
                                                                    (trajectory.a, a), (trajectory.s, s))]
    return Trajectory(times[keep_mask], *stacked)


def _check(robot: Delta, trajectory: Trajectory, params: Optional[DynamicParams] = None,
           limits: Optional[MotionLimits] = None, *, branch: BranchLike = "out", inverse_margin: float = 0.05,
           direct_margin: float = 0.05, tol: float = DEFAULT_TOLERANCE) -> CheckReport:
    """The checks at the trajectory's samples (:func:`check` without the refinement)."""
    limits = limits or MotionLimits()
    for name, m in (("inverse_margin", inverse_margin), ("direct_margin", direct_margin)):
        if not 0 <= m <= 1:
            raise InputError(f"{name} must be in [0, 1], got {m!r}")
    t, p = trajectory.t, trajectory.p
    if params is not None:
        motion: JointMotion = inverse_dynamics(robot, params, p, trajectory.v, trajectory.a, branch, tol=tol)
    else:
        if limits.torque is not None:
            raise InputError("a torque limit needs the dynamic parameters (params)")
        motion = joint_motion(robot, p, trajectory.v, trajectory.a, branch, tol=tol)
    # The IK statuses (before the singular test) and the measures, also where the rates fail.
    analysis = robot.analyse(p, branch, tol)
    found: list[Finding] = []

    def add(kind: str, leg: Optional[int], run: tuple[int, int], value: float, limit: Optional[float],
            worst_index: int, text: str) -> None:
        i0, i1 = run
        found.append(Finding(kind, leg, float(t[i0]), float(t[i1]), tuple(float(x) for x in p[worst_index]),
                             float(value), None if limit is None else float(limit), text))

    status = analysis.status
    reason = status & 0x0F
    leg_of = status >> 4
    for kind, mask in (("leaves_workspace", (status != 0) & ~np.isin(reason, _LIMIT_REASONS)
                        & (reason != Reason.NON_FINITE_INPUT)),
                       ("joint_limit", np.isin(reason, _LIMIT_REASONS))):
        for run in _runs(mask):
            k = run[0]
            leg = int(leg_of[k]) or None
            add(kind, leg, run, np.nan, None, k, f"{kind.replace('_', ' ')} from t = {t[run[0]]:.4f} to "
                f"{t[run[1]]:.4f} s, first at {_fmt_p(p[k])}: {describe(int(status[k]))}")
    reached = status == 0
    singular = reached & (motion.status != 0)
    for run in _runs(singular):
        k = run[0]
        add("singular", int(motion.status[k] >> 4) or None, run, 0.0, None, k,
            f"singular from t = {t[run[0]]:.4f} to {t[run[1]]:.4f} s at {_fmt_p(p[k])}: "
            f"{describe(int(motion.status[k]))}")
    # Margins (graded measures from the analysis kernel; per leg from the motion).
    legm = np.where(reached[:, None], np.abs(np.sin(analysis.theta2) * np.sin(analysis.theta3)), np.nan)
    for i in range(3):
        mask = reached & (legm[:, i] < inverse_margin) & ~singular
        for run in _runs(mask):
            seg = legm[run[0]:run[1] + 1, i]
            k = run[0] + int(np.nanargmin(seg))
            add("near_inverse_singularity", i + 1, run, legm[k, i], inverse_margin, k,
                f"leg {i + 1} near an inverse singularity from t = {t[run[0]]:.4f} to {t[run[1]]:.4f} s: "
                f"leg measure {legm[k, i]:.3g} < {inverse_margin:g} at {_fmt_p(p[k])}")
    det = np.where(reached, analysis.det_direct, np.nan)
    for run in _runs(reached & (np.abs(det) < direct_margin) & ~singular):
        seg = np.abs(det[run[0]:run[1] + 1])
        k = run[0] + int(np.nanargmin(seg))
        add("near_direct_singularity", None, run, abs(det[k]), direct_margin, k,
            f"near a direct singularity from t = {t[run[0]]:.4f} to {t[run[1]]:.4f} s: |det J_p| {abs(det[k]):.3g} "
            f"< {direct_margin:g} at {_fmt_p(p[k])}")
    both = reached[:-1] & reached[1:]
    flips = np.flatnonzero(both & (np.sign(det[:-1]) * np.sign(det[1:]) < 0))
    for flip in flips:
        k = int(flip)
        add("assembly_switch", None, (k, k + 1), abs(det[k + 1]), None, k + 1,
            f"assembly switch between t = {t[k]:.4f} and {t[k + 1]:.4f} s at {_fmt_p(p[k + 1])}: det J_p changes "
            f"sign (the path crosses a direct singularity)")
    found += _branch_switches(robot, trajectory, motion, analysis, branch, reached)
    # Bounds.
    bounded = [("joint_speed", motion.theta1_dot, limits.joint_speed),
               ("joint_acceleration", motion.theta1_ddot, limits.joint_acceleration)]
    if isinstance(motion, InverseDynamics):
        bounded.append(("torque", motion.torque, limits.torque))
    for kind, values, bound in bounded:
        if bound is None:
            continue
        for i in range(3):
            mag = np.abs(values[:, i])
            for run in _runs(mag > bound[i]):
                k = run[0] + int(np.argmax(mag[run[0]:run[1] + 1]))
                shown, bound_shown = _excess(mag[k], bound[i])
                add(kind, i + 1, run, mag[k], bound[i], k,
                    f"leg {i + 1} {kind.replace('_', ' ')} {shown} {_UNITS[kind]} > {bound_shown} from t = "
                    f"{t[run[0]]:.4f} to {t[run[1]]:.4f} s, worst at {_fmt_p(p[k])}")
    for kind, mag, limit in (("speed", trajectory.speed, limits.speed),
                             ("acceleration", np.abs(trajectory.a).max(axis=1), limits.acceleration)):
        if limit is None:
            continue
        for run in _runs(mag > limit):
            k = run[0] + int(np.argmax(mag[run[0]:run[1] + 1]))
            shown, limit_shown = _excess(mag[k], limit)
            add(kind, None, run, mag[k], limit, k, f"Cartesian {kind} {shown} {_UNITS[kind]} > {limit_shown} "
                f"from t = {t[run[0]]:.4f} to {t[run[1]]:.4f} s, worst at {_fmt_p(p[k])}")
    found.sort(key=lambda f: (f.t_start, KINDS.index(f.kind), f.leg or 0))
    return CheckReport(found, motion)


def _branch_switches(robot: Delta, trajectory: Trajectory, motion: JointMotion, analysis: Analysis,
                     branch: BranchLike, reached: NDArray[np.bool_]) -> list[Finding]:
    """Where a leg's knee on the chosen branch is not the smooth continuation of its motion: the
    angle predicted from the last sample (theta + theta_dot dt + theta_ddot dt^2 / 2) is closer to
    the other knee's solution, by a clear factor, than to the branch's own."""
    t, p = trajectory.t, trajectory.p
    near = reached & (np.abs(np.sin(np.nan_to_num(analysis.theta2, nan=np.pi / 2))).min(axis=1) < 0.2)
    idx = np.flatnonzero(near[1:] & reached[:-1]) + 1
    if idx.size == 0:
        return []
    index = branch_index(branch)
    all_theta, _ = robot.ik_branches(p[idx])
    # Predict from the last sample before with finite rates (one exactly at the singular pose has none).
    prev = idx - 1
    bad = ~np.isfinite(motion.theta1_dot[prev]).all(axis=1) & (prev > 0)
    prev = np.where(bad, prev - 1, prev)
    dt = (t[idx] - t[prev])[:, None]
    th0 = motion.theta1[prev]
    pred = th0 + motion.theta1_dot[prev] * dt + 0.5 * motion.theta1_ddot[prev] * dt ** 2
    own = analysis.theta1[idx]
    out = []
    flagged = np.zeros((idx.size, 3), dtype=bool)
    for i in range(3):
        other = all_theta[:, index ^ (1 << i), i]
        e_own = np.abs(np.angle(np.exp(1j * (own[:, i] - pred[:, i]))))
        e_other = np.abs(np.angle(np.exp(1j * (other - pred[:, i]))))
        step = np.abs(motion.theta1_dot[prev, i]) * dt[:, 0] + 1e-9
        flagged[:, i] = np.isfinite(e_other) & (e_other < 0.25 * e_own) & (e_own > 0.5 * step)
    for j, i in zip(*np.nonzero(flagged)):
        k = int(idx[j])
        out.append(Finding("branch_switch", int(i) + 1, float(t[prev[j]]), float(t[k]), tuple(float(x) for x in p[k]),
                           float(abs(np.sin(analysis.theta2[k, i]))), None,
                           f"branch switch of leg {i + 1} between t = {t[prev[j]]:.4f} and {t[k]:.4f} s at "
                           f"{_fmt_p(p[k])}: the leg passes a stretched or folded pose and its motion continues on "
                           f"the other knee"))
    return out
