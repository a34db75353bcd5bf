"""The objectives and constraints of a design problem, as documented functions (docs/DESIGN.md).

Two kinds:

* **indices of one robot** over its whole workspace: :func:`global_conditioning_index` (Gosselin
  and Angeles' GCI) and :func:`worst_condition`, from a grid of the workspace's bounding box;
* **screening metrics of many designs** over the required region, from the core's batch
  kernel (:func:`screen`): the reachable fraction, the region's conditioning index, the worst
  condition number, the smallest singularity measure, and the size figures; with the
  constraints as a violation (0 = met) the optimisers use.

The condition number throughout is the 2-norm condition number kappa of the inverse kinematics
Jacobian J = d theta1 / d p = J_theta^-1 J_p (docs/CONVENTIONS.md), infinite at a type-1
singularity; 1/kappa is in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..errors import InputError
from ..legs import JointLimits
from ..robot import DEFAULT_TOLERANCE, Delta, branch_index, BranchLike
from .problem import PRECISIONS, Problem, Region

__all__ = ["WorkspaceIndices", "workspace_indices", "global_conditioning_index", "worst_condition",
           "region_points", "spatial_order", "problem_limits", "robot_of", "screen", "SCREEN_COLUMNS"]

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class WorkspaceIndices:
    """Indices of one robot over the grid nodes of its workspace (below the base): ``gci``, the
    mean of 1/kappa over the reachable nodes (within the joint limits); ``worst_condition``, the
    largest kappa over the reachable nodes whose singularity measure is at least
    ``measure_min`` (the boundary of the workspace is type 1, where kappa is infinite, so the
    worst over every node would always be infinite); ``nodes`` reachable of ``total`` (over
    all the grids); ``cell`` the grids' cell size (m)."""

    gci: float
    worst_condition: float
    measure_min: float
    nodes: int
    total: int
    cell: float


def _workspace_nodes(robot: Delta, cells: int, offset: Optional[F64] = None) -> tuple[F64, float]:
    """The nodes of a grid of cubic cells covering the workspace's bounding box below the base
    (``cells`` along its longest edge; z = 0 a face of the top layer), one node per cell at
    ``offset`` (3,) in [0, 1) of the cell (default: its centre), m; and the cell size."""
    from ..analysis import bounding_box
    lo, hi = bounding_box(robot, "below")
    h = float(np.max(hi - lo)) / cells
    n = np.maximum(1, np.ceil((hi - lo) / h).astype(int))
    off = np.full(3, 0.5) if offset is None else np.asarray(offset, dtype=float)
    # x and y from the box's low corner; z down from the base plane z = 0, so that the cells tile
    # the side below it exactly (no node above the plane, where the mirror workspace lies).
    axes = [lo[0] + h * (np.arange(n[0]) + off[0]), lo[1] + h * (np.arange(n[1]) + off[1]),
            -h * (np.arange(n[2]) + off[2])]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    return np.stack([X.ravel(), Y.ravel(), Z.ravel()], -1), h


def workspace_offsets(shifts: int, seed: int = 0) -> F64:
    """The node offsets (2 shifts, 3) of :func:`workspace_indices`: u uniform random (from
    ``seed``) and their antithetic partners 1 - u."""
    u = np.random.default_rng(seed).random((shifts, 3))
    return np.concatenate([u, 1.0 - u])


def workspace_indices(robot: Delta, cells: int = 64, measure_min: float = 0.05, branch: BranchLike = "out",
                      shifts: int = 4, seed: int = 0) -> WorkspaceIndices:
    """The global conditioning index and the worst condition number of ``robot`` on
    ``branch`` (see :class:`WorkspaceIndices`) over the nodes of 2 x ``shifts`` randomly
    shifted grids of cubic cells (``cells`` along the longest edge of the bounding box below the
    base; offsets from ``seed`` in antithetic pairs, as :func:`clavel.analysis.workspace`):
    GCI = (integral of 1/kappa dV) / (integral of dV) over the reachable volume, estimated by
    (sum of 1/kappa) / (count) over the reachable nodes of all the grids. The cells tile the side
    below the base exactly (z = 0 is a face), so each grid's sums are unbiased estimates of the
    integrals; the antithetic pairs cancel the first-order error of a fixed offset. For the
    default robot the estimates at 32, 64 and 128 cells agree to 1e-4 relative, and with a
    2e5-point Monte-Carlo estimate within its standard error (2e-3 relative; tests/design)."""
    from ..errors import InputError
    for name, v, least in (("cells", cells, 4), ("shifts", shifts, 1), ("seed", seed, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
            raise InputError(f"{name} must be an integer >= {least}, got {v!r}")
    inv_sum, nodes, total, worst, h = 0.0, 0, 0, -math.inf, math.nan
    for off in workspace_offsets(int(shifts), int(seed)):
        p, h = _workspace_nodes(robot, int(cells), off)
        a = robot.analyse(p, branch)
        ok = a.status == 0
        total += len(p)
        if not ok.any():
            continue
        cond = a.condition[ok]
        inv_sum += float(np.sum(1.0 / cond))
        nodes += int(ok.sum())
        clear = a.measure[ok] >= measure_min
        if clear.any():
            worst = max(worst, float(cond[clear].max()))
    gci = inv_sum / nodes if nodes else math.nan
    return WorkspaceIndices(gci, worst if worst > -math.inf else math.nan, measure_min, nodes, total, h)


def global_conditioning_index(robot: Delta, cells: int = 64, branch: BranchLike = "out") -> float:
    """Gosselin and Angeles' global conditioning index of ``robot``: the mean of 1/kappa of
    d theta1 / d p over the reachable volume below the base, within the joint limits
    (:func:`workspace_indices`)."""
    return workspace_indices(robot, cells, branch=branch).gci


def worst_condition(robot: Delta, cells: int = 64, measure_min: float = 0.05, branch: BranchLike = "out") -> float:
    """The largest kappa over the reachable volume clear of singularities (measure >=
    ``measure_min``) (:func:`workspace_indices`)."""
    return workspace_indices(robot, cells, measure_min, branch).worst_condition


# -- the required region ---------------------------------------------------------------------------

def region_points(region: Region, n: int, seed: int = 0) -> F64:
    """``n`` points (n, 3) spread uniformly over the region's volume: a scrambled Sobol
    sequence (scipy, seeded) mapped to the region (for a cylinder, r = radius sqrt(u) so that
    equal volumes get equal shares), with the region's 8 extreme points (the rims' or corners'
    quarter points at the top and the bottom) replacing the first ones, so that the screening
    always tests where a region is most likely to leave the workspace; returned in
    :func:`spatial_order`."""
    from scipy.stats import qmc
    if n < 8:
        from ..errors import InputError
        raise InputError(f"a region needs at least 8 points, got {n}")
    m = 1 << max(3, (n - 1).bit_length())  # Sobol points come in powers of 2: the first n of them
    u = qmc.Sobol(3, scramble=True, seed=seed).random(m)[:n]
    z = region.z_min + (region.z_max - region.z_min) * u[:, 2]
    if region.shape == "box":
        hx, hy = region.half_widths
        x, y = (2 * u[:, 0] - 1) * hx, (2 * u[:, 1] - 1) * hy
        ex = np.array([[sx * hx, sy * hy] for sx in (-1, 1) for sy in (-1, 1)])
    else:
        rr = region.radius * np.sqrt(u[:, 0])
        t = 2 * math.pi * u[:, 1]
        x, y = rr * np.cos(t), rr * np.sin(t)
        ang = np.pi / 2 * np.arange(4) + np.pi / 6  # away from the legs' planes at 0/120/240 degrees
        ex = region.radius * np.stack([np.cos(ang), np.sin(ang)], -1)
    p = np.stack([x, y, z], -1)
    extremes = np.concatenate([np.column_stack([ex, np.full(4, region.z_max)]),
                               np.column_stack([ex, np.full(4, region.z_min)])])
    p[:8] = extremes
    return np.ascontiguousarray(p[spatial_order(p)])


def spatial_order(points: F64) -> np.ndarray:
    """The order of ``points`` (n, 3) along a Morton (Z-order) curve over their bounding box, 10
    bits per axis (ties kept in their order): neighbours in space become neighbours in the
    array. The screening kernel works in chunks of 64 points and skips a chunk that one leg
    cannot reach at all; in this order the unreachable part of a region fills whole chunks
    (on the pick-and-place job's designs, 4-5 % less time than in Sobol order). Returns the
    indices (n,); an error names a point that is not finite."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(p) == 0:
        return np.zeros(0, dtype=np.intp)
    bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
    if len(bad):
        raise InputError(f"point {int(bad[0])} is not finite: {p[bad[0]].tolist()}")
    lo, span = p.min(axis=0), np.ptp(p, axis=0)
    q = np.floor((p - lo) / np.where(span > 0, span, 1.0) * 1023.0).astype(np.uint64)
    code = np.zeros(len(p), dtype=np.uint64)
    for bit in range(10):
        for axis in range(3):
            code |= ((q[:, axis] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + axis)
    return np.argsort(code, kind="stable")


def problem_limits(problem: Problem) -> Optional[JointLimits]:
    """The joint limits a problem sets (shared by every design), or None."""
    if problem.actuator is None and problem.elbow_cone is None and problem.platform_cone is None:
        return None
    return JointLimits(actuator=problem.actuator, elbow_cone=problem.elbow_cone, platform_cone=problem.platform_cone)


def robot_of(problem: Problem, x: F64) -> Delta:
    """The robot of design vector ``x`` = (R, r, a, b) (m) with the problem's leg angles and
    joint limits."""
    return Delta(float(x[0]), float(x[1]), float(x[2]), float(x[3]), list(problem.leg_angles),
                 limits=problem_limits(problem))


#: The columns :func:`screen` returns, beside the design's variables.
SCREEN_COLUMNS = ("geometry_ok", "reach_fraction", "usable_fraction", "clear_fraction", "gci", "worst_condition",
                  "measure_min", "size", "footprint", "violation", "feasible")


def screen(problem: Problem, designs: F64, points: F64, branch: BranchLike = "out",
           precision: Optional[str] = None) -> dict[str, F64]:
    """The screening metrics of ``designs`` (D, 4) = (R, r, a, b) (m) over ``points`` (N, 3)
    of the required region (m), from one call of the core's batch kernel (all threads, the GIL
    released), in ``precision`` ("double" or "single"; None: the problem's
    ``search.screen_precision``). Points in :func:`spatial_order` (as :func:`region_points`
    gives them) screen faster where a design reaches only part of them. Returns arrays of D
    values:

    * ``geometry_ok``: the dimensions are a Delta robot (the other values are NaN where not);
    * ``reach_fraction``: share of the points reachable within the joint limits;
      ``usable_fraction``: with kappa <= ``problem.condition_max``; ``clear_fraction``: with the
      singularity measure >= ``problem.measure_min``;
    * ``gci``: the mean of 1/kappa over the reachable points (the region's conditioning index);
    * ``worst_condition``: the largest kappa, ``measure_min``: the smallest singularity measure,
      over the reachable points;
    * ``size`` = a + b and ``footprint`` = R + a (m);
    * ``violation`` >= 0, 0 exactly when the screening constraints hold: the largest share of
      the points that are unreachable, beyond the condition bound or within the singularity
      margin, plus the relative excess of the footprint over ``problem.footprint_max``;
      ``feasible`` (1.0 or 0.0): violation == 0.
    """
    d = np.ascontiguousarray(np.asarray(designs, dtype=float).reshape(-1, 4))
    p = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 3))
    limits = problem_limits(problem)
    precision = problem.search.screen_precision if precision is None else precision
    if precision not in PRECISIONS:
        raise InputError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    raw = _core.design_screen(d.ravel(), p.ravel(), list(problem.leg_angles), None if limits is None else limits._core,
                              branch_index(branch), DEFAULT_TOLERANCE, problem.condition_max, problem.measure_min,
                              single=precision == "single")
    n = float(len(p))
    ok = raw["geometry_ok"].astype(bool)
    nan = np.where(ok, 1.0, np.nan)
    reach = raw["reachable"] / n * nan
    usable = raw["usable"] / n * nan
    clear = raw["clear"] / n * nan
    out: dict[str, F64] = {
        "geometry_ok": ok.astype(float), "reach_fraction": reach, "usable_fraction": usable, "clear_fraction": clear,
        "gci": np.asarray(raw["gci"], dtype=float),
        "worst_condition": np.where(raw["reachable"] > 0, raw["condition_worst"], np.inf) * nan,
        "measure_min": np.where(raw["reachable"] > 0, raw["measure_min"], 0.0) * nan,
        "size": d[:, 2] + d[:, 3], "footprint": d[:, 0] + d[:, 2],
    }
    violation = np.maximum(np.maximum(1 - reach, 1 - usable), 1 - clear)
    if problem.footprint_max is not None:
        violation = violation + np.maximum(0.0, out["footprint"] / problem.footprint_max - 1.0)
    violation = np.where(ok, violation, np.inf)
    out["violation"] = violation
    out["feasible"] = (violation == 0).astype(float)
    return out
