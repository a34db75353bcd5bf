"""The design run (``clavel design``, docs/DESIGN.md): screen, promote, check, report.

1. **Screen**: the problem's search (a Sobol sweep on the Dask engine, or NSGA-II / CMA-ES in
   process on all cores) over ``screen_points`` points of the region, every design evaluated
   written to the Parquet dataset.
   The screening and the fine check test the region grown by the problem's ``margin``.
2. **Promote**: candidates from the feasible designs (one objective: best first; several: the
   Pareto front, ``promote`` designs spread along it first; :func:`promote`), checked in turn by
   the stages below until ``promote`` of them pass every one, at most 4 x ``promote`` checked,
   each at least 2 % of the bounds' range from those checked before it (the screening's best
   designs crowd on the edge of its constraints, where a finer or certified check may reject
   them).
3. **Fine check**: each candidate screened again over ``fine_points`` points (another seed).
4. **Certified check** (``certified = true``): each promoted design's certified envelope
   (:func:`clavel.analysis.envelope`, :func:`certified_slabs` x ``sectors``, the problem's
   condition bound and singularity margin, its joint limits) must hold the region: in every slab the region's z
   range meets, the largest certified disc about the axis is at least the region's radius (a
   box: its half-diagonal). Conservative, as the envelope is.
5. **Motion** (a ``[motion]`` table): the pick-and-place cycle centred in the region (or the
   table's path file: :func:`clavel.design.cycle.cycle_path`), timed by the jerk-limited law,
   sized by the simplified dynamics (docs/DYNAMICS.md) with the problem's masses: the cycle
   time must fit the rate and the motor torques the limits.

A design is reported feasible only when it passes every stage.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass
from typing import Any, Callable, Optional, Union

import numpy as np
from numpy.typing import NDArray

from ..robot import Delta
from .objectives import region_points, robot_of, screen
from .optimise import Evaluated, Evaluator, objective_matrix, optimise, pareto_mask
from .problem import VARIABLES, Problem

__all__ = ["Promoted", "promote", "region_in_envelope", "motion_check", "check_designs", "run_design"]

F64 = NDArray[np.float64]
Say = Callable[[str], None]
#: At most this many candidates are checked per design to promote.
CANDIDATES_PER_PROMOTED = 4
#: Candidates closer than this to one checked already (max norm, variables scaled to their
#: bounds) are not checked.
SEPARATION = 0.02


@dataclass(frozen=True)
class Promoted:
    """A promoted design: ``design`` (4,) = (R, r, a, b) (m), its ``screen`` metrics, its
    ``fine`` metrics, ``certified`` (None when not asked), ``motion`` (dict, or None), and
    ``feasible``: it passed every stage; ``reason``: the first stage it failed, or ""."""

    design: F64
    screen: dict[str, float]
    fine: dict[str, float]
    certified: Optional[bool]
    motion: Optional[dict[str, Any]]
    feasible: bool
    reason: str

    def robot(self, problem: Problem) -> Delta:
        return robot_of(problem, self.design)

    def row(self, problem: Problem) -> dict[str, Any]:
        """A flat dict: variables (m), fine metrics, certified, motion figures, feasible."""
        out: dict[str, Any] = {v: float(x) for v, x in zip(VARIABLES, self.design)}
        for k in ("gci", "worst_condition", "measure_min", "size", "footprint", "reach_fraction"):
            out[k] = self.fine[k]
        out["certified"] = self.certified
        for k in ("cycle_time", "peak_torque", "rms_torque", "motor_peak_torque", "motor_rms_torque"):
            out[k] = None if self.motion is None else self.motion.get(k)
        # The per-design objectives the optimiser computed (clavel.design.cycle): the certified
        # usable volume, and the time-optimal cycle under the motors' torque as
        # "fastest_cycle_time" (the motion stage's "cycle_time" is the jerk-limited law's).
        for k, name in (("usable_volume", "usable_volume"), ("cycle_time", "fastest_cycle_time")):
            v = self.screen.get(k)
            if v is not None:
                out[name] = v if math.isfinite(v) else None
        out["feasible"] = self.feasible
        out["reason"] = self.reason
        return out


def promote(problem: Problem, evaluated: Evaluated, count: int) -> NDArray[np.intp]:
    """Indices of the candidates for promotion, in the order they are to be checked (module
    docs): one objective, the feasible designs best first; several, the Pareto front of the
    feasible designs, first ``count`` spread evenly along it by the first objective, then the
    rest of it, then the other feasible designs by the first objective. Duplicates count once;
    empty when none is feasible."""
    feas = np.flatnonzero(evaluated.metrics["feasible"] > 0)
    if not feas.size:
        return feas
    # Duplicate designs (an optimiser re-evaluating a point) count once.
    _, first = np.unique(evaluated.designs[feas], axis=0, return_index=True)
    feas = feas[np.sort(first)]
    F = objective_matrix(problem, {k: v[feas] for k, v in evaluated.metrics.items()})
    by_first = np.lexsort((np.arange(len(feas)), F[:, 0]))
    if F.shape[1] == 1:
        return feas[by_first]
    on_front = pareto_mask(F)
    front = by_first[on_front[by_first]]
    spread = np.unique(np.round(np.linspace(0, len(front) - 1, min(count, len(front)))).astype(int))
    rest = np.setdiff1d(np.arange(len(front)), spread)
    order = np.concatenate([front[spread], front[rest], by_first[~on_front[by_first]]]).astype(np.intp)
    chosen: NDArray[np.intp] = feas[order]
    return chosen


def certified_slabs(problem: Problem, robot: Delta) -> int:
    """The slab count of the certified check: of ``slabs`` .. 2 ``slabs``, the one whose slab
    holding the region's bottom reaches least below it (the envelope's slabs span the
    workspace's height, and a slab's certified disc is its narrowest; a slab that reaches far
    below the region would judge the region by a height it does not need)."""
    from ..analysis import bounding_box
    lo, hi = bounding_box(robot, "below")
    height = float(hi[2] - lo[2])
    s = problem.search.slabs
    if not height > 0:
        return s
    below = [(((problem.region.z_min - float(lo[2])) * k / height) % 1.0, k) for k in range(s, 2 * s + 1)]
    return min(below)[1]


def region_in_envelope(problem: Problem, robot: Delta) -> bool:
    """Whether the problem's region lies inside ``robot``'s certified envelope (module docs)."""
    from ..analysis import envelope
    env = envelope(robot, condition_max=problem.condition_max, measure_min=problem.measure_min,
                   slabs=certified_slabs(problem, robot), sectors=problem.search.sectors)
    reg = problem.region
    need = reg.radius if reg.shape == "cylinder" else math.hypot(*reg.half_widths)
    lo = math.floor((reg.z_min - env.z0) / env.dz)
    hi = math.floor((reg.z_max - env.z0) / env.dz)
    if lo < 0 or hi >= env.slabs:
        return False
    z = env.z0 + env.dz * (np.arange(lo, hi + 1) + 0.5)
    radii = np.asarray(env.radius(z), dtype=float)
    return bool(np.all(np.nan_to_num(radii, nan=0.0) >= need))


def motion_check(problem: Problem, robot: Delta) -> dict[str, Any]:
    """The motion stage's figures: ``cycle_time`` (s), the largest ``peak_torque`` and
    ``rms_torque`` over the arms (N m), ``motor_peak_torque``, ``motor_rms_torque`` (N m, at the
    motor), ``ok`` and ``reason``. The masses: upper arms of ``arm_density`` x a (centre of mass
    at a / 2, inertia m a^2 / 3 about the shoulder), forearm pairs of 2 x ``arm_density`` x b
    (half at each end), the platform and the payload."""
    from ..errors import ClavelError
    from ..motion import JerkLimited, timed
    from ..motion.sizing import cycle_sizing
    from .cycle import cycle_params, cycle_path
    m = problem.motion
    assert m is not None
    params = cycle_params(problem, robot)
    try:
        tr = timed(cycle_path(problem), JerkLimited(m.speed, m.acceleration, m.jerk), 1e-3)
        size = cycle_sizing(robot, params, tr)
    except ClavelError as e:
        return {"ok": False, "reason": f"the cycle does not run: {e}", "cycle_time": None, "peak_torque": None,
                "rms_torque": None, "motor_peak_torque": None, "motor_rms_torque": None}
    out: dict[str, Any] = {"cycle_time": size.cycle_time, "peak_torque": float(size.peak_torque.max()),
                           "rms_torque": float(size.rms_torque.max()),
                           "motor_peak_torque": float(size.motor_peak_torque.max()),
                           "motor_rms_torque": float(size.motor_rms_torque.max()), "ok": True, "reason": ""}
    if m.rate is not None and size.cycle_time > 60.0 / m.rate:
        out.update(ok=False, reason=f"cycle time {size.cycle_time:.3f} s > {60.0 / m.rate:.3f} s ({m.rate:g}/min)")
    elif m.motor_peak_torque is not None and out["motor_peak_torque"] > m.motor_peak_torque:
        out.update(ok=False, reason=f"motor peak torque {out['motor_peak_torque']:.3f} N m > {m.motor_peak_torque:g}")
    elif m.motor_rms_torque is not None and out["motor_rms_torque"] > m.motor_rms_torque:
        out.update(ok=False, reason=f"motor RMS torque {out['motor_rms_torque']:.3f} N m > {m.motor_rms_torque:g}")
    return out


def check_designs(problem: Problem, designs: F64, screened: dict[str, F64], say: Optional[Say] = None,
                  wanted: Optional[int] = None, budget: Optional[int] = None) -> list[Promoted]:
    """Stages 3-5 for the candidates ``designs`` (P, 4), in order, with their screening metrics
    (each (P,)), until ``wanted`` pass every stage (default: all checked) or ``budget``
    candidates have been checked (default: all); a candidate within :data:`SEPARATION` of an
    earlier one is skipped. Returns every candidate checked, in order."""
    fine_pts = region_points(problem.region.grown(problem.margin), problem.search.fine_points, problem.search.seed + 1)
    # Candidates within SEPARATION of one already checked (max norm, the free variables scaled to
    # their ranges) are skipped: an optimiser's best designs crowd at one point of the
    # constraints' edge, and checking the same design again and again tells nothing new.
    lo, span = problem.lower, np.where(problem.upper > problem.lower, problem.upper - problem.lower, 1.0)
    unit = (np.asarray(designs, dtype=float) - lo) / span
    distinct: list[int] = []
    for k in range(len(designs)):
        if budget is not None and len(distinct) >= budget:
            break
        if all(np.max(np.abs(unit[k] - unit[j])) > SEPARATION for j in distinct):
            distinct.append(k)
    designs = np.asarray(designs)[distinct]
    screened = {key: np.asarray(v)[distinct] for key, v in screened.items()}
    fine = screen(problem, designs, fine_pts, precision="double")  # the fine stage in double, always
    out: list[Promoted] = []
    passed = 0
    for k, x in enumerate(designs):
        if (wanted is not None and passed >= wanted) or (budget is not None and k >= budget):
            break
        f = {key: float(v[k]) for key, v in fine.items()}
        s = {key: float(v[k]) for key, v in screened.items()}
        reason = "" if f["feasible"] > 0 else "fails the fine check"
        certified: Optional[bool] = None
        motion = None
        robot = robot_of(problem, x)
        if problem.certified and not reason:
            if say:
                say(f"certified check of candidate {k + 1}")
            certified = region_in_envelope(problem, robot)
            if not certified:
                reason = "the region is not inside the certified envelope"
        if problem.motion is not None and not reason:
            motion = motion_check(problem, robot)
            if not motion["ok"]:
                reason = motion["reason"]
        out.append(Promoted(x.copy(), s, f, certified, motion, not reason, reason))
        passed += not reason
    return out


def _write_evaluated(path: pathlib.Path, ev: Evaluated) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq
    cols: dict[str, Any] = {"design_id": np.arange(len(ev), dtype=np.int64)}
    for k, name in enumerate(VARIABLES):
        cols[name] = ev.designs[:, k]
    cols.update(ev.metrics)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name("." + path.name + ".tmp")
    pq.write_table(pa.table(cols), tmp)
    tmp.replace(path)


def _read_evaluated(output: pathlib.Path) -> Evaluated:
    from .engine import read_results
    t = read_results(output)
    d = np.stack([t.column(n).to_numpy() for n in VARIABLES], -1)
    skip = set(VARIABLES) | {"design_id"}
    return Evaluated(d, {n: t.column(n).to_numpy().astype(float) for n in t.column_names if n not in skip})


def run_design(problem: Problem, output: Union[str, pathlib.Path], *, workers: Optional[int] = None,
               scheduler: Optional[str] = None, say: Optional[Say] = None,
               progress: Optional[Callable[[int, int], None]] = None) -> tuple[Evaluated, list[Promoted]]:
    """The whole run (module docs): every screened design in the Parquet dataset ``output``
    (a directory), the promoted designs checked. Returns (screened, promoted)."""
    out = pathlib.Path(output)
    s = problem.search
    if s.method == "sweep":
        from .engine import run_sweep
        if say:
            say(f"screening {s.designs} designs on Dask")
        run_sweep(problem, out, workers=workers, scheduler=scheduler, progress=progress)
        evaluated = _read_evaluated(out)
    else:
        import json
        from .engine import JobMismatchError, _job
        job = _job(problem, s.designs, s.seed, s.designs_per_task)
        job.update(kind=s.method, population=s.population, generations=s.generations,
                   objectives=list(problem.objectives))
        manifest = out / "job.json"
        part = out / "part-000000.parquet"
        if manifest.exists() and json.loads(manifest.read_text()) != json.loads(json.dumps(job)):
            raise JobMismatchError(f"{out} holds the results of another job; name another output")
        if manifest.exists() and part.exists():
            if say:
                say("the search is done already: its results are read back")
            evaluated = _read_evaluated(out)
        else:
            out.mkdir(parents=True, exist_ok=True)
            manifest.write_text(json.dumps(job, indent=2) + "\n")
            if say:
                say(f"searching with {s.method} (seed {s.seed})")
            evaluated = optimise(problem, Evaluator(problem))
            _write_evaluated(part, evaluated)
    idx = promote(problem, evaluated, s.promote)
    if say:
        say(f"{int((evaluated.metrics['feasible'] > 0).sum())} of {len(evaluated)} designs pass the screening; "
            f"checking up to {min(len(idx), CANDIDATES_PER_PROMOTED * s.promote)} candidates for {s.promote} designs")
    promoted = check_designs(problem, evaluated.designs[idx], {k: v[idx] for k, v in evaluated.metrics.items()}, say,
                             wanted=s.promote, budget=CANDIDATES_PER_PROMOTED * s.promote)
    return evaluated, promoted
