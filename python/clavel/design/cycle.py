"""The objectives computed design by design, for the designs that pass the screening
(docs/DESIGN.md, "Objectives and constraints"): the certified usable volume, the peak and RMS
arm torque over the motion cycle and the cycle time. The optimisers (NSGA-II, CMA-ES) call
:func:`per_design_metrics` after each batch's screening; a design that fails the screening gets
NaN (the optimisers then rank it by its violation alone).

* ``usable_volume`` (m^3): the volume of the design's certified envelope
  (:func:`clavel.analysis.envelope` with the problem's condition bound, singularity margin,
  joint limits and ``slabs`` x ``sectors``; about 1 s per design at 12 x 12 on one core).
* ``peak_torque``, ``rms_torque`` (N m at the arm, the largest over the three arms): the
  motion cycle (:func:`cycle_path`: the pick-and-place cycle centred in the region, or the
  [motion] table's path file), timed by the jerk-limited law of the problem's
  [motion] bounds, sized by the simplified dynamics (:func:`clavel.motion.sizing.cycle_sizing`;
  the masses of :func:`cycle_params`).
* ``cycle_time`` (s): with ``motor_peak_torque``, the time-optimal cycle (TOPP-RA,
  :func:`clavel.motion.topp.time_optimal`) under the motors' peak torque (times the gear ratio,
  at the arm) and the [motion] speed and acceleration bounds, rest to rest at each stop: the
  design's own fastest cycle. Without ``motor_peak_torque`` the jerk-limited law's time, which
  is the same for every design (the law bounds the platform's motion, not the robot's).
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from ..errors import ClavelError
from ..robot import Delta
from .objectives import robot_of
from .problem import Problem

__all__ = ["PER_DESIGN_OBJECTIVES", "cycle_params", "cycle_path", "per_design_metrics", "design_metrics"]

F64 = NDArray[np.float64]

#: The objectives computed design by design (the screening kernel computes the others).
PER_DESIGN_OBJECTIVES = ("usable_volume", "peak_torque", "rms_torque", "cycle_time")


def cycle_params(problem: Problem, robot: Delta) -> Any:
    """The simplified dynamics' parameters (:class:`clavel.motion.DynamicParams`) of ``robot``
    for the problem's [motion] table: upper arms of ``arm_density`` x a (centre of mass at a / 2,
    inertia m a^2 / 3 about the shoulder), forearm pairs of 2 x ``arm_density`` x b (half at each
    end), the platform, the payload and the gear ratio."""
    from ..motion import DynamicParams
    m = problem.motion
    if m is None:
        raise ValueError("the problem has no [motion] table")
    a, b = robot.upper_arm, robot.forearm
    ma = m.arm_density * a
    return DynamicParams(upper_arm_mass=ma, upper_arm_com=a / 2, upper_arm_inertia=ma * a * a / 3,
                         forearm_mass=2 * m.arm_density * b, forearm_split=0.5, platform_mass=m.platform_mass,
                         payload_mass=m.payload, gear_ratio=m.gear_ratio)


def cycle_path(problem: Problem) -> Any:
    """The problem's motion cycle (:class:`clavel.motion.Path`, base frame, m): the [motion]
    table's path file (:class:`~clavel.design.problem.Motion`), else the pick-and-place cycle of
    its ``height`` and ``width`` centred in the required region."""
    from ..motion import pick_and_place
    from .problem import parse_path_file
    m = problem.motion
    if m is None:
        raise ValueError("the problem has no [motion] table")
    reg = problem.region
    if m.path is not None:
        # (A Motion built in code may name the file alone: it is read here.)
        from .._files import read_text
        text = m.path_text if m.path_text is not None else read_text(m.path, kind="data")
        return parse_path_file(m.path, text, reg)
    return pick_and_place(np.array([0.0, 0.0, 0.5 * (reg.z_min + reg.z_max)]), height=m.height, width=m.width)


def design_metrics(problem: Problem, design: F64, names: tuple[str, ...], trajectory: Optional[Any] = None) -> dict[str, float]:
    """``names`` (of :data:`PER_DESIGN_OBJECTIVES`) for one design (4,) (m); NaN where the
    design cannot do it (the cycle leaves its workspace, no scaling meets the limits).
    ``trajectory``: the jerk-limited cycle, when the caller has it already."""
    robot = robot_of(problem, np.asarray(design, dtype=float))
    out: dict[str, float] = {}
    if "usable_volume" in names:
        from ..analysis import envelope
        try:
            env = envelope(robot, condition_max=problem.condition_max, measure_min=problem.measure_min,
                           slabs=problem.search.slabs, sectors=problem.search.sectors)
            out["usable_volume"] = float(env.volume)
        except ClavelError:
            out["usable_volume"] = math.nan
    m = problem.motion
    if m is None:
        return out
    if "peak_torque" in names or "rms_torque" in names:
        from ..motion import JerkLimited, timed
        from ..motion.sizing import cycle_sizing
        try:
            tr = trajectory if trajectory is not None else timed(
                cycle_path(problem), JerkLimited(m.speed, m.acceleration, m.jerk), 1e-3)
            size = cycle_sizing(robot, cycle_params(problem, robot), tr)
            out["peak_torque"] = float(size.peak_torque.max())
            out["rms_torque"] = float(size.rms_torque.max())
        except ClavelError:
            out["peak_torque"] = out["rms_torque"] = math.nan
    if "cycle_time" in names:
        out["cycle_time"] = cycle_time(problem, robot)
    return out


def cycle_time(problem: Problem, robot: Delta) -> float:
    """The cycle time of ``robot`` (s; module docs); NaN where no scaling meets the limits."""
    m = problem.motion
    assert m is not None
    if m.motor_peak_torque is None:
        from ..motion import JerkLimited, timed
        return float(timed(cycle_path(problem), JerkLimited(m.speed, m.acceleration, m.jerk), 1e-3).duration)
    from ..motion.limits import MotionLimits
    from ..motion.topp import time_optimal
    limits = MotionLimits(torque=m.motor_peak_torque * m.gear_ratio, speed=m.speed, acceleration=m.acceleration)
    try:
        tr, _ = time_optimal(robot, cycle_path(problem), limits, cycle_params(problem, robot), grid=5e-3)
    except ClavelError:
        return math.nan
    return float(tr.duration)


def per_design_metrics(problem: Problem, designs: F64, feasible: NDArray[np.bool_]) -> dict[str, F64]:
    """The problem's per-design objectives (those of :data:`PER_DESIGN_OBJECTIVES` it names) for
    ``designs`` (D, 4): each (D,), NaN where ``feasible`` is false or the design cannot do it."""
    names = tuple(o for o in problem.objectives if o in PER_DESIGN_OBJECTIVES)
    out = {n: np.full(len(designs), math.nan) for n in names}
    if not names:
        return out
    trajectory = None
    m = problem.motion
    if m is not None and ("peak_torque" in names or "rms_torque" in names):
        from ..motion import JerkLimited, timed
        trajectory = timed(cycle_path(problem), JerkLimited(m.speed, m.acceleration, m.jerk), 1e-3)
    for k in np.flatnonzero(feasible):
        for n, v in design_metrics(problem, designs[k], names, trajectory).items():
            if n in out:  # peak and RMS torque come together
                out[n][k] = v
    return out
