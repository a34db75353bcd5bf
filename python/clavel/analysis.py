"""Workspace and singularity maps at scale: volumes, slices, boundaries, singular loci, firmware
limits, the paper's named postures and its claims checked for the robot at hand.

Every function takes a :class:`~clavel.Delta` and returns numpy arrays or small frozen
dataclasses; SI units throughout (metres, radians, m^3). The heavy lifting runs through the
batch kernels (:meth:`Delta.map_grid`, :meth:`Delta.analyse`, :meth:`Delta.ik`,
:meth:`Delta.fk_chain`): grids are evaluated in one call, and every bisection advances all of
its edges or rays at once. What each function computes and how accurately is stated in its
docstring and in ``docs/ANALYSIS.md``.

Facts the functions rely on (derived in ``docs/ANALYSIS.md``, checked in
``tests/test_analysis.py``):

* Reachability of a position does not depend on the branch; it depends on p_z only through
  p_z^2, so the reachable set is symmetric about the base plane. "The workspace" here is one side
  of it (``side="below"`` by default: p_z <= 0, the platform under the base); ``"above"`` and
  ``"both"`` are available.
* Every point of the workspace boundary is a type-1 (inverse) singularity of every branch: the
  boundary of leg i's reachable set is where its two knees merge (theta2 = 0 or pi, condition
  17) or its forearm lies along y_i (condition 18). On a fixed branch det J_theta keeps its sign
  inside the workspace.
* A type-2 (direct) singularity with every leg regular is an interior point, and in joint space
  the type-2 locus is the boundary of the set of actuated angles for which the direct kinematics
  has a solution (there the two assembly modes merge).

>>> import clavel
>>> from clavel import analysis
>>> robot = clavel.default_robot()
>>> ext = analysis.fully_extended(robot)
>>> ext.reachable, ext.satisfied, ext.kind
(True, True, 'inverse')
>>> round(float(ext.p[2]), 6)
-1.089725
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from . import status as _status
from .errors import InputError
from .robot import DEFAULT_TOLERANCE, Delta, GridSummary, Singularity, branch_index, branch_name

__all__ = [
    "Workspace", "Slice", "Boundary", "Locus", "JointSpaceMap", "JointLocus", "Cylinder",
    "InscribedBox", "Posture", "ClaimRow",
    "bounding_box", "workspace", "horizontal_slice", "vertical_slice", "slice_boundary",
    "inverse_locus", "direct_locus", "joint_space_map", "joint_space_locus",
    "inscribed_cylinder", "inscribed_box",
    "fully_extended", "fully_contracted", "forearms_in_platform_plane", "named_postures",
    "condition18_postures", "condition19_postures", "condition20_postures",
    "paper_claims", "format_claims",
]

_SIDES = ("below", "above", "both")
_EZ = np.array([0.0, 0.0, 1.0])


# ============================================================================================
# small helpers
# ============================================================================================
def _dims(robot: Delta):
    """(R, r, a, b, phi (3,))."""
    return (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm,
            np.asarray(robot.leg_angles, dtype=float))


def _axes(robot: Delta):
    """u (3 legs, 3) along O A_i and v (3 legs, 3) the shoulder axes y_i."""
    phi = _dims(robot)[4]
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=-1)
    v = np.stack([-np.sin(phi), np.cos(phi), np.zeros(3)], axis=-1)
    return u, v


def _leg_frame(robot: Delta, p: np.ndarray):
    """The wrist relative to the shoulder in each leg frame: x' = p.u_i + r - R, y = p.v_i, z.
    Shapes (..., 3 legs) each."""
    R, r, *_ = _dims(robot)
    u, v = _axes(robot)
    p = np.asarray(p, dtype=float)
    x = p @ u.T + (r - R)
    y = p @ v.T
    z = np.broadcast_to(p[..., 2:3], x.shape)
    return x, y, z


def _integer(name: str, value, minimum: int) -> int:
    """``value`` as an int >= ``minimum``, or an InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _positive(name: str, value) -> float:
    """``value`` as a finite float > 0, or an InputError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number > 0, got {value!r}") from None
    if isinstance(value, bool) or not (math.isfinite(v) and v > 0):
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _interval(name: str, value) -> tuple[float, float]:
    """``value`` as a pair (lo, hi) of finite floats with lo < hi."""
    try:
        lo, hi = (float(x) for x in value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a pair (lo, hi) of numbers, got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"{name} must be a pair (lo, hi) of finite numbers with lo < hi, got {value!r}")
    return lo, hi


def _check_side(side: str) -> str:
    if side not in _SIDES:
        raise InputError(f"side must be one of {_SIDES}, got {side!r}")
    return side


def _status_of(robot: Delta, p: np.ndarray) -> np.ndarray:
    """The inverse-kinematics status of positions (..., 3) (0 = reachable); never raises."""
    p = np.asarray(p, dtype=float)
    lead = p.shape[:-1]
    flat = p.reshape(-1, 3)
    if flat.shape[0] == 0:
        return np.zeros(lead, dtype=np.uint8)
    _, st = robot.ik(flat, return_status=True)
    return st.reshape(lead)


def _reachable(robot: Delta, p: np.ndarray) -> np.ndarray:
    """True where the positions (..., 3) are reachable (on every branch: reachability does not
    depend on the branch)."""
    return _status_of(robot, p) == 0


def _analyse(robot: Delta, p: np.ndarray, branch: int, tol: float = DEFAULT_TOLERANCE):
    """robot.analyse on (..., 3) of any size (also 0 or 1 poses), reshaped."""
    p = np.asarray(p, dtype=float)
    lead = p.shape[:-1]
    flat = p.reshape(-1, 3)
    if flat.shape[0] == 0:
        empty = np.zeros(lead)
        return dict(det_direct=empty, det_inverse=empty, condition=empty, leg_measure_min=empty,
                    kind=np.zeros(lead, dtype="<U12"), status=np.zeros(lead, dtype=np.uint8),
                    theta1=np.zeros(lead + (3,)), theta2=np.zeros(lead + (3,)), theta3=np.zeros(lead + (3,)))
    an = robot.analyse(flat, branch=branch, tol=tol)
    return dict(det_direct=an.det_direct.reshape(lead), det_inverse=an.det_inverse.reshape(lead),
                condition=an.condition.reshape(lead), leg_measure_min=an.leg_measure_min.reshape(lead),
                kind=an.kind.reshape(lead), status=an.status.reshape(lead),
                theta1=an.theta1.reshape(lead + (3,)), theta2=an.theta2.reshape(lead + (3,)),
                theta3=an.theta3.reshape(lead + (3,)))


def _inside_fn(robot: Delta, branch, condition_max: Optional[float]) -> Callable[[np.ndarray], np.ndarray]:
    """The predicate "inside" of a region: reachable, and with ``condition_max`` also the
    condition number of J = J_theta^-1 J_p on ``branch`` at most ``condition_max``."""
    if condition_max is None:
        return lambda p: _reachable(robot, p)
    cmax = float(condition_max)
    if not cmax >= 1.0:
        raise InputError(f"condition_max must be >= 1 (a condition number), got {condition_max!r}")
    k = branch_index(branch)

    def inside(p: np.ndarray) -> np.ndarray:
        d = _analyse(robot, p, k)
        return (d["status"] == 0) & (d["condition"] <= cmax)

    return inside


def _condition_margin_fn(robot: Delta, branch, condition_max: float) -> Callable[[np.ndarray], np.ndarray]:
    """condition_max minus the condition number of J_theta^-1 J_p on ``branch`` (-inf where
    unreachable): >= 0 inside the usable region, continuous inside the workspace."""
    cmax = float(condition_max)
    k = branch_index(branch)

    def margin(p: np.ndarray) -> np.ndarray:
        d = _analyse(robot, p, k)
        with np.errstate(invalid="ignore"):
            return np.where(d["status"] == 0, cmax - d["condition"], -np.inf)

    return margin


def _golden_max(f: Callable[[float], float], a: float, b: float, rounds: int):
    """Golden-section search for a maximum of ``f`` on [a, b]: ``rounds`` shrinking steps.
    Returns the final bracket (a, b), its two interior points (c, d) and f there (fc, fd)."""
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(rounds):
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return a, b, c, d, fc, fd


def _bisect(pred: Callable[[np.ndarray], np.ndarray], good: np.ndarray, bad: np.ndarray, xtol: float,
            guard: Optional[Callable[[np.ndarray], np.ndarray]] = None):
    """Bisects segments [good, bad] (m, 3) where pred(good) is True and pred(bad) False, all at
    once, until every segment is at most ``xtol`` long. Returns (good, bad, valid): valid is
    False where ``guard`` (if given) failed at a midpoint (the segment left the region the
    predicate is defined on)."""
    good = np.array(good, dtype=float, copy=True)
    bad = np.array(bad, dtype=float, copy=True)
    valid = np.ones(len(good), dtype=bool)
    if len(good) == 0:
        return good, bad, valid
    length = float(np.max(np.linalg.norm(bad - good, axis=-1)))
    xtol = max(float(xtol), 1e-300)
    iters = int(min(80, max(0, math.ceil(math.log2(max(length, xtol) / xtol))) + 1))
    for _ in range(iters):
        mid = 0.5 * (good + bad)
        ok = pred(mid)
        if guard is not None:
            g = guard(mid)
            valid &= g
            ok = ok & g
        good = np.where(ok[:, None], mid, good)
        bad = np.where(ok[:, None], bad, mid)
        if np.max(np.linalg.norm(bad - good, axis=-1)) <= xtol:
            break
    return good, bad, valid


def _grid_edges(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Flat node indices (E,) of both ends of every edge of a (nv, nu) grid: along u, then along v."""
    nv, nu = shape
    idx = np.arange(nv * nu).reshape(nv, nu)
    a = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    b = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    return a, b


# ============================================================================================
# bounding box and workspace volume
# ============================================================================================
def _outer_box(robot: Delta, side: str) -> tuple[np.ndarray, np.ndarray]:
    """A box that certainly contains the workspace side: each wrist is within a + b of its
    shoulder, so p is within a + b of (R - r) u_i."""
    R, r, a, b, _ = _dims(robot)
    reach = a + b
    xy = abs(R - r) + reach
    zlo, zhi = {"below": (-reach, 0.0), "above": (0.0, reach), "both": (-reach, reach)}[side]
    return np.array([-xy, -xy, zlo]), np.array([xy, xy, zhi])


def _centred_nodes(lo: float, hi: float, n: int) -> np.ndarray:
    h = (hi - lo) / n
    return lo + (np.arange(n) + 0.5) * h


@functools.lru_cache(maxsize=128)
def _bounding_box_cached(robot: Delta, side: str, cells: int):
    olo, ohi = _outer_box(robot, side)
    axes = [_centred_nodes(olo[k], ohi[k], cells) for k in range(3)]
    h = (ohi - olo) / cells
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    pts = [grid[_reachable(robot, grid)]]
    # Direct kinematics of random actuated angles: every solution is a reachable position, so
    # small or thin parts of the workspace the coarse grid misses still enter the box.
    rng = np.random.default_rng(12345)
    theta = rng.uniform(-math.pi, math.pi, size=(20000, 3))
    for assembly in ("below", "above"):
        p, st = robot.fk(theta, assembly, return_status=True)
        p = p[st == 0]
        if side == "below":
            p = p[p[:, 2] <= 0.0]
        elif side == "above":
            p = p[p[:, 2] >= 0.0]
        pts.append(p)
    allp = np.concatenate(pts)
    if len(allp) == 0:
        raise InputError(f"no reachable position found on side {side!r} of {robot!r}")
    lo = np.maximum(allp.min(0) - h, olo)
    hi = np.minimum(allp.max(0) + h, ohi)
    # Check every face on a finer grid; push out a face that still has reachable points.
    for _ in range(20):
        moved = False
        for k in range(3):
            for end in (0, 1):
                face = hi[k] if end else lo[k]
                if face == (ohi[k] if end else olo[k]):
                    continue  # the outer box (or the base plane for one side) bounds it
                o = [j for j in range(3) if j != k]
                s1 = np.linspace(lo[o[0]], hi[o[0]], 97)
                s2 = np.linspace(lo[o[1]], hi[o[1]], 97)
                g1, g2 = np.meshgrid(s1, s2, indexing="ij")
                q = np.empty(g1.shape + (3,))
                q[..., o[0]], q[..., o[1]], q[..., k] = g1, g2, face
                if _reachable(robot, q).any():
                    moved = True
                    if end:
                        hi[k] = min(hi[k] + h[k], ohi[k])
                    else:
                        lo[k] = max(lo[k] - h[k], olo[k])
        if not moved:
            break
    return tuple(lo), tuple(hi)


def bounding_box(robot: Delta, side: str = "below", cells: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """A box (lo (3,), hi (3,), m) containing the workspace side ``side``.

    How: a coarse cell-centred grid of ``cells`` nodes per axis over a box that certainly
    contains the workspace (each p is within a + b of (R - r) u_i), plus the direct kinematics
    of 20000 random actuated angles (points that are certainly reachable); their extremes, padded
    by one coarse cell; then each face is sampled on a 97 x 97 grid and pushed out by a cell while
    it still has reachable points. Accuracy: the box contains every reachable point that is
    connected to the sampled ones through the faces; it overshoots the true extent by at most
    about two coarse cells. The result is cached per robot.
    """
    _check_side(side)
    lo, hi = _bounding_box_cached(robot, side, _integer("cells", cells, 8))
    return np.array(lo), np.array(hi)


@dataclass(frozen=True)
class Workspace:
    """The workspace of a branch (:func:`workspace`).

    ``volume`` (m^3): the reachable volume of the side, from 2 x ``shifts`` randomly shifted grids
    in antithetic pairs, each an unbiased estimate (reachable nodes x cell volume);
    ``volume_error`` (m^3): the standard error of the mean of the pair means, a statistical error
    estimate. ``volumes`` (2 shifts,): the single grids' values. ``usable_volume``,
    ``usable_volume_error``, ``usable_volumes``: the same for the nodes whose condition number
    of J = J_theta^-1 J_p on ``branch`` is at most ``condition_max`` (inf: every reachable node
    that is not type 1). ``box_lo``, ``box_hi``
    (3,): the box the grids cover (it contains the workspace side). ``cells`` (3,): nodes per
    axis; ``cell_size`` (m, cubic cells). With ``scan=True`` also: ``boundary_cells`` (nodes of
    the first grid with a 26-neighbour of the other status), ``volume_bound`` = boundary_cells x
    cell volume (a worst-case bound on one grid's error where the boundary is flat on the scale
    of a cell), and ``extent_lo``, ``extent_hi`` (3,): the reachable nodes' extremes +- half a
    cell (the true extent to within about half a cell); otherwise None. ``summary``: the first
    grid's :class:`~clavel.GridSummary` (its ``reachable_box`` bounds that grid's reachable
    nodes: the extent to within a cell).
    """

    volume: float
    volume_error: float
    volumes: np.ndarray
    usable_volume: float
    usable_volume_error: float
    usable_volumes: np.ndarray
    condition_max: float
    box_lo: np.ndarray
    box_hi: np.ndarray
    cells: tuple[int, int, int]
    cell_size: float
    side: str
    branch: int
    summary: GridSummary
    boundary_cells: Optional[int] = None
    volume_bound: Optional[float] = None
    extent_lo: Optional[np.ndarray] = None
    extent_hi: Optional[np.ndarray] = None


def _cell_grid(lo: np.ndarray, hi: np.ndarray, cells: int, side: str):
    """Cubic cells: h = longest edge / cells; each axis gets ceil(L / h) cells, the box grown to
    fit (keeping z = 0 as a face for one side). Returns (lo, hi, n (3,), h)."""
    size = hi - lo
    h = float(size.max()) / cells
    n = np.maximum(2, np.ceil(size / h - 1e-9).astype(int))
    new_lo, new_hi = lo.copy(), hi.copy()
    for k in range(3):
        extra = n[k] * h - size[k]
        if k == 2 and side == "below":
            new_lo[k] = hi[k] - n[k] * h
        elif k == 2 and side == "above":
            new_hi[k] = lo[k] + n[k] * h
        else:
            new_lo[k] = lo[k] - extra / 2
            new_hi[k] = new_lo[k] + n[k] * h
    return new_lo, new_hi, n, h


def _map(robot: Delta, lo, n, h, shift, branch, condition_max, progress=None) -> GridSummary:
    """map_grid with node k of axis j at lo_j + (k + shift_j) h: one node in each cell."""
    spec = [(lo[j] + shift[j] * h, lo[j] + (n[j] - 1 + shift[j]) * h, int(n[j])) for j in range(3)]
    return robot.map_grid(x=spec[0], y=spec[1], z=spec[2], branch=branch, condition_max=condition_max,
                          progress=progress)


def _boundary_scan(robot: Delta, lo, n, h):
    """Per-layer reachability of the cell-centred grid: (boundary cells by the 26-neighbour test,
    reachable count, node extremes)."""
    xs = lo[0] + (np.arange(n[0]) + 0.5) * h
    ys = lo[1] + (np.arange(n[1]) + 0.5) * h
    zs = lo[2] + (np.arange(n[2]) + 0.5) * h
    gx, gy = np.meshgrid(xs, ys, indexing="ij")

    def layer(z):
        q = np.stack([gx, gy, np.full_like(gx, z)], axis=-1)
        return np.pad(_reachable(robot, q), 1, mode="edge")

    def spread(m):  # 3x3 max and min in the plane
        mx = np.zeros((m.shape[0] - 2, m.shape[1] - 2), dtype=bool)
        mn = np.ones_like(mx)
        for di in range(3):
            for dj in range(3):
                s = m[di:di + m.shape[0] - 2, dj:dj + m.shape[1] - 2]
                mx |= s
                mn &= s
        return mx, mn

    first = layer(zs[0])
    layers = [first, first]  # the edge layer replicated below the grid
    boundary, count = 0, 0
    lo_ext = np.full(3, np.inf)
    hi_ext = np.full(3, -np.inf)
    for k in range(n[2]):
        nxt = layer(zs[k + 1]) if k + 1 < n[2] else layers[-1]
        window = layers + [nxt]
        mx = np.zeros((n[0], n[1]), dtype=bool)
        mn = np.ones((n[0], n[1]), dtype=bool)
        for m in window:
            a, b = spread(m)
            mx |= a
            mn &= b
        boundary += int(np.count_nonzero(mx != mn))
        mid = window[1][1:-1, 1:-1]
        c = int(np.count_nonzero(mid))
        if c:
            count += c
            ii, jj = np.nonzero(mid)
            lo_ext = np.minimum(lo_ext, [xs[ii].min(), ys[jj].min(), zs[k]])
            hi_ext = np.maximum(hi_ext, [xs[ii].max(), ys[jj].max(), zs[k]])
        layers = [window[1], nxt]
    return boundary, count, lo_ext, hi_ext


def workspace(robot: Delta, branch="out", cells: int = 128, condition_max: Optional[float] = None,
              progress=None, side: str = "below", shifts: int = 8, scan: bool = False,
              seed: int = 0) -> Workspace:
    """The workspace volume of ``branch`` on ``side`` of the base plane, and its usable part.

    How: :func:`bounding_box`, then :meth:`Delta.map_grid` (streamed, parallel, constant memory)
    on 2 x ``shifts`` grids of cubic cells, ``cells`` along the box's longest edge, with one node
    per cell at the same offset u in every cell of a grid: u uniform random (from ``seed``) for
    grids 1..shifts and 1 - u for their antithetic partners. Since the cells tile the side
    exactly (z = 0 is a cell face), each grid's (reachable nodes x cell volume) is an unbiased
    estimate of the volume (a randomly shifted lattice rule), and so is each pair's mean; the
    pairing cancels the O(h) term a single offset leaves where the face z = 0 cuts the workspace
    (an area of ~0.6 m^2 for the default robot). ``volume`` is the mean of the ``shifts`` pair
    means and ``volume_error`` its standard error, an honest statistical error (a single grid's
    error is lattice noise, not a smooth function of the cell size); it shrinks with the cells.
    ``condition_max``: the bound on the 2-norm condition number of J = J_theta^-1 J_p on
    ``branch`` that makes a node usable (None: finite, i.e. not type 1).
    ``progress(done, total)`` is called as the grids stream. ``scan=True`` also scans the first
    grid layer by layer for its boundary cells and extent (slower: Python over layers). The
    reachable volume does not depend on the branch; the usable volume does. Typical accuracy at
    128 cells (default robot): volume_error / volume ~ 1e-4, in 1.7 s.
    """
    _check_side(side)
    cells, shifts, seed = _integer("cells", cells, 8), _integer("shifts", shifts, 1), _integer("seed", seed, 0)
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) or cells < 4:
        raise InputError(f"cells must be an integer >= 4, got {cells!r}")
    if isinstance(shifts, bool) or not isinstance(shifts, (int, np.integer)) or shifts < 1:
        raise InputError(f"shifts must be an integer >= 1, got {shifts!r}")
    k = branch_index(branch)
    blo, bhi = bounding_box(robot, side)
    lo, hi, n, h = _cell_grid(blo, bhi, int(cells), side)
    u = np.random.default_rng(seed).random((int(shifts), 3))
    offsets = np.concatenate([u, 1.0 - u])  # antithetic pairs: grid i and grid shifts + i
    vols, usable, summaries = [], [], []
    total = len(offsets)
    for i, off in enumerate(offsets):
        cb = None if progress is None else (lambda done, tot, i=i: progress(i * tot + done, total * tot))
        s = _map(robot, lo, n, h, off, k, condition_max, cb)
        summaries.append(s)
        vols.append(s.volume)
        usable.append(s.usable_volume)
    vols, usable = np.array(vols), np.array(usable)
    m = int(shifts)

    def mean_se(x):
        pairs = 0.5 * (x[:m] + x[m:])
        return float(pairs.mean()), (float(np.std(pairs, ddof=1) / math.sqrt(m)) if m > 1 else float("nan"))

    v, ve = mean_se(vols)
    uv, ue = mean_se(usable)
    extra = {}
    if scan:
        nb, _, elo, ehi = _boundary_scan(robot, lo, n, h)
        extra = dict(boundary_cells=nb, volume_bound=nb * h ** 3, extent_lo=elo - h / 2, extent_hi=ehi + h / 2)
    return Workspace(volume=v, volume_error=ve, volumes=vols, usable_volume=uv, usable_volume_error=ue,
                     usable_volumes=usable,
                     condition_max=summaries[0].condition_max, box_lo=lo, box_hi=hi, cells=tuple(int(x) for x in n),
                     cell_size=h, side=side, branch=k, summary=summaries[0], **extra)


# ============================================================================================
# slices
# ============================================================================================
@dataclass(frozen=True)
class Slice:
    """The full analysis on a plane grid (:func:`horizontal_slice`, :func:`vertical_slice`).

    Node (j, i) is ``points[j, i] = origin + u[i] axes[0] + v[j] axes[1]`` (m). Shapes:
    ``u`` (nu,), ``v`` (nv,) (m); ``points`` (nv, nu, 3); per node (nv, nu): ``status``
    (uint8, 0 = reachable), ``reachable`` (bool), ``det_direct`` (det J_p), ``det_inverse``
    (det J_theta, m^3), ``condition`` (2-norm condition number of J_theta^-1 J_p; inf at type
    1), ``leg_measure_min`` (min |sin theta2 sin theta3|), ``kind`` ("none", "inverse",
    "direct", "combined", "not computed"); NaN where unreachable. ``branch``: the branch index;
    ``tol``: the classification tolerance.
    """

    origin: np.ndarray
    axes: np.ndarray
    u: np.ndarray
    v: np.ndarray
    points: np.ndarray
    status: np.ndarray
    reachable: np.ndarray
    det_direct: np.ndarray
    det_inverse: np.ndarray
    condition: np.ndarray
    leg_measure_min: np.ndarray
    kind: np.ndarray
    branch: int
    tol: float

    @property
    def step(self) -> tuple[float, float]:
        """The node spacing (du, dv), m."""
        return (float(self.u[1] - self.u[0]) if len(self.u) > 1 else 0.0,
                float(self.v[1] - self.v[0]) if len(self.v) > 1 else 0.0)

    def uv_of(self, p: np.ndarray) -> np.ndarray:
        """Plane coordinates (..., 2) of points (..., 3) of the plane."""
        d = np.asarray(p, dtype=float) - self.origin
        return np.stack([d @ self.axes[0], d @ self.axes[1]], axis=-1)


def _nn(n) -> tuple[int, int]:
    if isinstance(n, (int, np.integer)) and not isinstance(n, bool):
        n = (n, n)
    try:
        nu, nv = n
    except (TypeError, ValueError):
        raise InputError(f"n must be an integer or a pair of integers (nodes per axis), got {n!r}") from None
    return _integer("n (nodes per axis)", nu, 2), _integer("n (nodes per axis)", nv, 2)


def _extent(extent) -> tuple[tuple[float, float], tuple[float, float]]:
    """((u_lo, u_hi), (v_lo, v_hi)), checked."""
    try:
        eu, ev = extent
    except (TypeError, ValueError):
        raise InputError(f"extent must be ((u_lo, u_hi), (v_lo, v_hi)), got {extent!r}") from None
    return _interval("extent", eu), _interval("extent", ev)


def _make_slice(robot, origin, axes, u, v, branch, tol) -> Slice:
    k = branch_index(branch)
    uu, vv = np.meshgrid(u, v)  # (nv, nu)
    pts = origin + uu[..., None] * axes[0] + vv[..., None] * axes[1]
    d = _analyse(robot, pts, k, tol)
    return Slice(origin=np.asarray(origin, float), axes=np.asarray(axes, float), u=u, v=v, points=pts,
                 status=d["status"], reachable=d["status"] == 0, det_direct=d["det_direct"],
                 det_inverse=d["det_inverse"], condition=d["condition"], leg_measure_min=d["leg_measure_min"],
                 kind=d["kind"], branch=k, tol=float(tol))


def horizontal_slice(robot: Delta, z: float, branch="out", extent=None, n=201,
                     tol: float = DEFAULT_TOLERANCE) -> Slice:
    """The full analysis (:meth:`Delta.analyse`) on the plane p_z = ``z`` (m).

    ``extent``: ((x_lo, x_hi), (y_lo, y_hi)) in m, default the x, y range of
    ``bounding_box(robot, "both")``; ``n``: nodes per axis (int or (nu, nv)), inclusive of the
    ends. Axes: u = x, v = y. Exact per node (the kernels' results); the map resolves features
    down to the node spacing.
    """
    nu, nv = _nn(n)
    if extent is None:
        lo, hi = bounding_box(robot, "both")
        extent = ((lo[0], hi[0]), (lo[1], hi[1]))
    (x0, x1), (y0, y1) = _extent(extent)
    axes = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    return _make_slice(robot, np.array([0.0, 0.0, float(z)]), axes, np.linspace(x0, x1, nu),
                       np.linspace(y0, y1, nv), branch, tol)


def vertical_slice(robot: Delta, azimuth: float = 0.0, branch="out", extent=None, n=201, offset: float = 0.0,
                   tol: float = DEFAULT_TOLERANCE) -> Slice:
    """The full analysis on the vertical plane through the z axis at ``azimuth`` (rad,
    counter-clockwise from +x), shifted by ``offset`` (m) along its normal.

    Axes: u along e = (cos azimuth, sin azimuth, 0), v = z. ``extent``: ((s_lo, s_hi),
    (z_lo, z_hi)), default +- the largest horizontal extent of ``bounding_box(robot, "both")``
    and the z range of ``bounding_box(robot, "below")``. ``n``: nodes per axis.
    """
    nu, nv = _nn(n)
    if extent is None:
        lo, hi = bounding_box(robot, "both")
        lob, hib = bounding_box(robot, "below")
        s = float(np.max(np.abs(np.concatenate([lo[:2], hi[:2]]))))
        extent = ((-s, s), (lob[2], hib[2]))
    (s0, s1), (z0, z1) = _extent(extent)
    e = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    normal = np.array([-math.sin(azimuth), math.cos(azimuth), 0.0])
    axes = np.array([e, _EZ])
    return _make_slice(robot, float(offset) * normal, axes, np.linspace(s0, s1, nu), np.linspace(z0, z1, nv),
                       branch, tol)


# ============================================================================================
# boundary and singular loci on a slice
# ============================================================================================
@dataclass(frozen=True)
class Boundary:
    """The boundary of a slice's reachable set (:func:`slice_boundary`).

    One point per grid edge whose ends differ in reachability. ``points`` (m, 3): reachable,
    within ``accuracy`` (m, along the edge) of ``outside`` (m, 3), which is not: the boundary
    crosses the edge between them. ``uv`` (m, 2): plane coordinates of ``points``. ``edges``
    (m, 2): flat node indices (reachable end, unreachable end) into the slice's (nv, nu) grid.
    ``leg`` (m,): the leg (1-based) whose constraint fails at ``outside``; ``reason`` (m,): the
    :class:`clavel.Reason` code (1 forearm across y_i: condition 18 side; 2 too far: leg
    stretched, 17; 3 too close: leg folded, 17).
    """

    points: np.ndarray
    outside: np.ndarray
    uv: np.ndarray
    edges: np.ndarray
    leg: np.ndarray
    reason: np.ndarray
    accuracy: float


def slice_boundary(robot: Delta, sl: Slice, accuracy: float = 1e-9) -> Boundary:
    """The boundary of the slice's reachable set, located by bisection along every grid edge
    between a reachable and an unreachable node (all edges at once) until each bracket is at
    most ``accuracy`` (m) long.

    Accuracy: each returned point is reachable and within ``accuracy`` of an unreachable point
    on the same edge. An edge that the boundary crosses an even number of times (a feature
    thinner than the node spacing) is not seen; with an odd number one crossing is found.
    """
    accuracy = _positive("accuracy", accuracy)
    reach = sl.reachable.ravel()
    a, b = _grid_edges(sl.reachable.shape)
    diff = reach[a] != reach[b]
    a, b = a[diff], b[diff]
    ins = np.where(reach[a], a, b)
    out = np.where(reach[a], b, a)
    pts = sl.points.reshape(-1, 3)
    good, bad, _ = _bisect(lambda q: _reachable(robot, q), pts[ins], pts[out], accuracy)
    st = _status_of(robot, bad)
    return Boundary(points=good, outside=bad, uv=sl.uv_of(good), edges=np.stack([ins, out], -1),
                    leg=_status.leg(st).astype(int), reason=_status.reason(st).astype(int), accuracy=float(accuracy))


@dataclass(frozen=True)
class Locus:
    """Points of a singular locus on a slice (:func:`inverse_locus`, :func:`direct_locus`).

    ``kind``: ``"inverse"`` (det J_theta = 0, type 1) or ``"direct"`` (det J_p = 0, type 2).
    Per point (m,): ``points`` (m, 3), ``uv`` (m, 2), ``value`` (the determinant at the point:
    det J_theta in m^3, or det J_p), ``leg_measure_min``, ``point_kind`` (the classification
    at the point with the slice's tolerance), ``on_boundary`` (found on an edge between a
    reachable and an unreachable node), ``outside`` (m, 3: the unreachable end of the final
    bracket for boundary points, NaN otherwise), ``bracket`` (m, 2, 3: the final bracket's ends,
    of opposite determinant sign for interior points), ``bracket_value`` (m, 2: the determinant
    at those ends, NaN where unreachable). ``xtol`` (m): every bracket is at most this long.
    ``interior_crossings``: interior edges (both ends reachable) with a sign change of the
    determinant; ``rejected``: of those, the ones whose root finder ended on a jump (|value| >
    ``tol``) or left the workspace.
    """

    kind: str
    points: np.ndarray
    uv: np.ndarray
    value: np.ndarray
    leg_measure_min: np.ndarray
    point_kind: np.ndarray
    on_boundary: np.ndarray
    outside: np.ndarray
    bracket: np.ndarray
    bracket_value: np.ndarray
    xtol: float
    branch: int
    tol: float
    interior_crossings: int
    rejected: int


def _interior_roots(robot: Delta, sl: Slice, which: str, xtol: float):
    """Sign changes of ``which`` ("det_direct" or "det_inverse") along interior edges, refined by
    bisection on the sign; returns (good, bad, value_good, value_bad, n_crossings, rejected)."""
    val = getattr(sl, which).ravel()
    reach = sl.reachable.ravel()
    a, b = _grid_edges(sl.reachable.shape)
    with np.errstate(invalid="ignore"):
        cross = reach[a] & reach[b] & (np.sign(val[a]) * np.sign(val[b]) < 0)
    a, b = a[cross], b[cross]
    pts = sl.points.reshape(-1, 3)
    sign_a = np.sign(val[a])

    def evaluate(q):
        d = _analyse(robot, q, sl.branch, sl.tol)
        return d[which], d["status"] == 0

    state = {}

    def pred(q):
        v, ok = evaluate(q)
        state["ok"] = ok
        return ok & (np.sign(v) == sign_a)

    def guard(q):
        return state["ok"]

    lo, hi, valid = _bisect(pred, pts[a], pts[b], xtol, guard)
    va, _ = evaluate(lo)
    vb, _ = evaluate(hi)
    return lo, hi, va, vb, valid, int(len(a))


def _finish_locus(robot, sl, kind, pts, outside, bracket, bvals, on_boundary, xtol, crossings, rejected) -> Locus:
    d = _analyse(robot, pts, sl.branch, sl.tol)
    value = d["det_inverse"] if kind == "inverse" else d["det_direct"]
    return Locus(kind=kind, points=pts, uv=sl.uv_of(pts), value=value, leg_measure_min=d["leg_measure_min"],
                 point_kind=d["kind"], on_boundary=on_boundary, outside=outside, bracket=bracket,
                 bracket_value=bvals, xtol=float(xtol), branch=sl.branch, tol=sl.tol,
                 interior_crossings=crossings, rejected=rejected)


def inverse_locus(robot: Delta, sl: Slice, xtol: float = 1e-14) -> Locus:
    """The type-1 locus det J_theta = 0 on a slice, to ``xtol`` (m).

    det J_theta = prod a sin theta2_i sin theta3_i vanishes where a leg's two knees merge, which
    is where that leg's reachable set ends: on a fixed branch det J_theta keeps its sign inside
    the workspace and reaches 0 on its boundary. So the locus is found (a) on every edge between
    a reachable and an unreachable node, by bisection on reachability (:func:`slice_boundary`;
    ``on_boundary`` True, ``outside`` the unreachable end, within ``xtol``); and (b) on interior
    edges where det J_theta changes sign, by bisection on its sign (expected: none;
    ``interior_crossings`` counts them, which checks the claim). Accuracy: near the boundary the
    leg measure grows as the square root of the distance, so with xtol = 1e-14 m the measure at
    the points is ~1e-7, below the default tolerance: they classify as type 1.
    """
    xtol = _positive("xtol", xtol)
    bd = slice_boundary(robot, sl, xtol)
    lo, hi, va, vb, valid, crossings = _interior_roots(robot, sl, "det_inverse", xtol)
    keep = valid & (np.minimum(np.abs(va), np.abs(vb)) <= sl.tol * robot.upper_arm ** 3)
    best = np.where((np.abs(va) <= np.abs(vb))[:, None], lo, hi)[keep]
    pts = np.concatenate([bd.points, best])
    nan3 = np.full((len(best), 3), np.nan)
    outside = np.concatenate([bd.outside, nan3])
    vin = _analyse(robot, bd.points, sl.branch, sl.tol)["det_inverse"]
    bracket = np.concatenate([np.stack([bd.points, bd.outside], 1), np.stack([lo[keep], hi[keep]], 1)])
    bvals = np.concatenate([np.stack([vin, np.full(len(vin), np.nan)], 1), np.stack([va[keep], vb[keep]], 1)])
    on_b = np.concatenate([np.ones(len(bd.points), bool), np.zeros(len(best), bool)])
    return _finish_locus(robot, sl, "inverse", pts, outside, bracket, bvals, on_b, xtol, crossings,
                         int(crossings - keep.sum()))


def direct_locus(robot: Delta, sl: Slice, xtol: float = 1e-12) -> Locus:
    """The type-2 locus det J_p = 0 on a slice (on the slice's branch), to ``xtol`` (m).

    How: every interior grid edge (both ends reachable) along which det J_p changes sign is
    bisected on the sign of det J_p (all edges at once) until the bracket is at most ``xtol``
    long; the end with the smaller |det J_p| is returned, with det J_p there (``value``).
    Accuracy: the zero lies within ``xtol`` of each point along its edge; |det J_p| at the point
    is at most |d det J_p / ds| xtol (~1e-11 for xtol = 1e-12 m). Brackets that left the
    workspace or converged on a jump of det J_p (|value| > ``tol``) are dropped and counted in
    ``rejected``. Zeros that touch without a sign change, and pairs of zeros within one edge,
    are not seen.
    """
    xtol = _positive("xtol", xtol)
    lo, hi, va, vb, valid, crossings = _interior_roots(robot, sl, "det_direct", xtol)
    take_lo = np.abs(va) <= np.abs(vb)
    best = np.where(take_lo[:, None], lo, hi)
    bestv = np.where(take_lo, va, vb)
    keep = valid & (np.abs(bestv) <= sl.tol)
    pts = best[keep]
    return _finish_locus(robot, sl, "direct", pts, np.full(pts.shape, np.nan),
                         np.stack([lo[keep], hi[keep]], 1), np.stack([va[keep], vb[keep]], 1),
                         np.zeros(len(pts), bool), xtol, crossings, int(crossings - keep.sum()))


# ============================================================================================
# joint space
# ============================================================================================
@dataclass(frozen=True)
class JointSpaceMap:
    """The direct kinematics over a grid of actuated angles (:func:`joint_space_map`).

    Node (j, i) has theta1 = (``theta1_1[i]``, ``theta1_2[j]``, ``theta1_3``) (rad); shapes
    (n2, n1) per node and (n2, n1, 3) for ``theta1`` and ``p`` (m). ``exists``: the direct
    kinematics has a solution (both assembly modes then exist); ``status``: its status byte;
    ``p``: the platform in ``assembly``; ``branch``: the knees of that solution (index 0-7);
    ``det_direct``, ``det_inverse`` (m^3), ``kind``: the classification there (NaN /
    "not computed" where no solution).
    """

    theta1_1: np.ndarray
    theta1_2: np.ndarray
    theta1_3: float
    assembly: str
    theta1: np.ndarray
    exists: np.ndarray
    status: np.ndarray
    p: np.ndarray
    branch: np.ndarray
    det_direct: np.ndarray
    det_inverse: np.ndarray
    kind: np.ndarray


def joint_space_map(robot: Delta, theta1_range=(-math.pi, math.pi), n=201, assembly: str = "below",
                    theta1_3: float = 0.0, tol: float = DEFAULT_TOLERANCE) -> JointSpaceMap:
    """The direct kinematics and the classification over (theta1_1, theta1_2) at fixed
    ``theta1_3`` (rad).

    ``theta1_range``: (lo, hi) for both angles, or ((lo1, hi1), (lo2, hi2)); ``n``: nodes per
    axis (int or (n1, n2)). Exact per node (:meth:`Delta.fk_chain`, :meth:`Delta.singularity`).
    The boundary of ``exists`` is the type-2 locus (:func:`joint_space_locus`).
    """
    n1, n2 = _nn(n)
    try:
        rng = np.asarray(theta1_range, dtype=float)
    except (TypeError, ValueError):
        rng = np.zeros(0)
    if rng.shape not in ((2,), (2, 2)):
        raise InputError(f"theta1_range must be (lo, hi) or ((lo1, hi1), (lo2, hi2)), got {theta1_range!r}")
    (a0, a1), (b0, b1) = (_interval("theta1_range", rng), _interval("theta1_range", rng)) if rng.ndim == 1 else (
        _interval("theta1_range", rng[0]), _interval("theta1_range", rng[1]))
    t1, t2 = np.linspace(a0, a1, n1), np.linspace(b0, b1, n2)
    g1, g2 = np.meshgrid(t1, t2)
    theta = np.stack([g1, g2, np.full_like(g1, float(theta1_3))], axis=-1)
    pose = robot.fk_chain(theta, assembly)
    s = robot.singularity(pose, tol=tol)
    return JointSpaceMap(theta1_1=t1, theta1_2=t2, theta1_3=float(theta1_3), assembly=assembly, theta1=theta,
                         exists=pose.status == 0, status=pose.status, p=pose.p, branch=pose.branch,
                         det_direct=np.asarray(s.det_direct), det_inverse=np.asarray(s.det_inverse),
                         kind=np.asarray(s.kind))


@dataclass(frozen=True)
class JointLocus:
    """Type-2 points in joint space (:func:`joint_space_locus`): per point (m,) ``theta1``
    (m, 3, rad; the direct kinematics exists there), ``outside`` (m, 3: within ``xtol`` rad, no
    solution), ``p`` (m, 3, m), ``branch`` (knees, index), ``det_direct``, ``det_inverse``
    (m^3), ``kind``; ``assembly``, ``xtol``."""

    theta1: np.ndarray
    outside: np.ndarray
    p: np.ndarray
    branch: np.ndarray
    det_direct: np.ndarray
    det_inverse: np.ndarray
    kind: np.ndarray
    assembly: str
    xtol: float


def joint_space_locus(robot: Delta, jm: JointSpaceMap, xtol: float = 1e-14,
                      tol: float = DEFAULT_TOLERANCE) -> JointLocus:
    """The type-2 locus in joint space: on every edge of the map between a node where the
    direct kinematics has a solution and one where the forearms cannot meet, bisection on
    existence (all edges at once) to ``xtol`` (rad).

    There the two assembly modes merge, the platform lies in the plane of the sphere centres and
    det J_p = 0. Accuracy: the angles are within ``xtol`` of the limit; since the modes separate
    as the square root of the distance, |det J_p| at the points is ~ sqrt(xtol) or less (the
    kinematics clamps rounding-level misses to the limit itself).
    """
    xtol = _positive("xtol", xtol)
    ex = jm.exists.ravel()
    reason = _status.reason(jm.status).ravel()
    a, b = _grid_edges(jm.exists.shape)
    pick = (ex[a] != ex[b]) & ((reason[a] == _status.Reason.FOREARMS_CANNOT_MEET)
                               | (reason[b] == _status.Reason.FOREARMS_CANNOT_MEET))
    a, b = a[pick], b[pick]
    good_i = np.where(ex[a], a, b)
    bad_i = np.where(ex[a], b, a)
    th = jm.theta1.reshape(-1, 3)

    def exists(t):
        _, st = robot.fk(t, jm.assembly, return_status=True) if len(t) else (None, np.zeros(0, np.uint8))
        return st == 0

    good, bad, _ = _bisect(exists, th[good_i], th[bad_i], xtol)
    if len(good):
        pose = robot.fk_chain(good, jm.assembly)
        s = robot.singularity(pose, tol=tol)
        ok = pose.status == 0
        return JointLocus(theta1=good[ok], outside=bad[ok], p=pose.p[ok], branch=pose.branch[ok],
                          det_direct=np.asarray(s.det_direct)[ok], det_inverse=np.asarray(s.det_inverse)[ok],
                          kind=np.asarray(s.kind)[ok], assembly=jm.assembly, xtol=float(xtol))
    z = np.zeros((0, 3))
    return JointLocus(theta1=z, outside=z, p=z, branch=np.zeros(0, np.uint8), det_direct=np.zeros(0),
                      det_inverse=np.zeros(0), kind=np.zeros(0, "<U12"), assembly=jm.assembly, xtol=float(xtol))


# ============================================================================================
# firmware limits: the inscribed cylinder and box
# ============================================================================================
def _ray_exits(inside, origins: np.ndarray, dirs: np.ndarray, smax: np.ndarray, n_samples: int, xtol: float,
               margin: Optional[Callable[[np.ndarray], np.ndarray]] = None):
    """First exit distance (m, m,) along rays origin + s dir, s in [0, smax]: sampled at
    n_samples + 1 points, then the first inside -> outside step bisected to xtol. 0 where the
    origin is outside; smax where the ray never leaves. With ``margin`` (continuous, >= 0
    inside), the smallest local minimum of the margin before the first exit is also refined
    (golden section): if it is negative, the ray leaves there, through a gap between samples."""
    m = len(origins)
    smax = np.broadcast_to(np.asarray(smax, dtype=float), (m,))
    frac = np.linspace(0.0, 1.0, n_samples + 1)
    s = smax[:, None] * frac
    pts = origins[:, None, :] + s[..., None] * dirs[:, None, :]
    if margin is None:
        ok = inside(pts)
    else:
        mv = margin(pts)
        ok = mv >= 0
    bad = ~ok
    has_bad = bad.any(axis=1)
    first = np.where(has_bad, np.argmax(bad, axis=1), n_samples + 1)
    lo_s = np.where(first > 0, s[np.arange(m), np.clip(first - 1, 0, n_samples)], 0.0)
    hi_s = np.where(has_bad, s[np.arange(m), np.clip(first, 0, n_samples)], smax)
    if margin is not None and n_samples >= 2:
        k = np.arange(1, n_samples)
        inner = (mv[:, 1:-1] <= mv[:, :-2]) & (mv[:, 1:-1] <= mv[:, 2:]) & (k[None, :] < first[:, None] - 1)
        cand = np.where(inner, mv[:, 1:-1], np.inf)
        j = np.argmin(cand, axis=1) + 1
        # Only dips below half the sampled margin's largest value are searched for gaps.
        top = np.max(np.where(np.isfinite(mv), mv, -np.inf), axis=1)
        rows = np.flatnonzero(np.isfinite(cand.min(axis=1)) & (cand.min(axis=1) < 0.5 * top))
        if len(rows):
            a_ = s[rows, j[rows] - 1]
            b_ = s[rows, j[rows] + 1]
            g = (math.sqrt(5) - 1) / 2
            c_, d_ = b_ - g * (b_ - a_), a_ + g * (b_ - a_)
            o, dd = origins[rows], dirs[rows]
            fc, fd = margin(o + c_[:, None] * dd), margin(o + d_[:, None] * dd)
            for _ in range(14):  # the bracket to 1e-3 of its width: gaps wider than that are seen
                left = fc <= fd
                b_ = np.where(left, d_, b_)
                a_ = np.where(left, a_, c_)
                d_new = np.where(left, c_, a_ + g * (b_ - a_))
                c_new = np.where(left, b_ - g * (b_ - a_), d_)
                fd_new = np.where(left, fc, np.nan)
                fc_new = np.where(left, np.nan, fd)
                need_c = left
                x_c = np.where(need_c, c_new, d_new)
                fx = margin(o + x_c[:, None] * dd)
                fc = np.where(need_c, fx, fc_new)
                fd = np.where(need_c, fd_new, fx)
                c_, d_ = c_new, d_new
            smin = np.where(fc <= fd, c_, d_)
            fmin = np.minimum(fc, fd)
            hole = fmin < 0
            r_ = rows[hole]
            lo_s[r_] = s[r_, j[r_] - 1]
            hi_s[r_] = smin[hole]
            has_bad = has_bad.copy()
            has_bad[r_] = True
            first = first.copy()
            first[r_] = j[r_]
    exit_ = np.where(has_bad, 0.0, smax).astype(float)
    act = np.flatnonzero(has_bad & (first > 0))
    if len(act):
        lo = origins[act] + lo_s[act][:, None] * dirs[act]
        hi = origins[act] + hi_s[act][:, None] * dirs[act]
        good, _, _ = _bisect(inside, lo, hi, xtol)
        exit_[act] = np.einsum("ij,ij->i", good - origins[act], dirs[act])
    return exit_


def _perimeter(theta: np.ndarray, hx: float, hy: Optional[float]) -> np.ndarray:
    """Distance from the centre to the perimeter along direction theta: the circle of radius hx
    (hy None) or the rectangle of half-widths hx, hy."""
    if hy is None:
        return np.full(np.shape(theta), float(hx))
    c, s = np.abs(np.cos(theta)), np.abs(np.sin(theta))
    with np.errstate(divide="ignore"):
        return np.minimum(np.where(c > 0, hx / c, np.inf), np.where(s > 0, hy / s, np.inf))


class _RaySections:
    """The scale profile of a centred circle or rectangle in the horizontal sections, by rays:
    lambda(z) = min over directions of exit(z, theta) / perimeter(theta) (lambda >= 1: the
    shape fits). Used for the condition bound, which has no closed form; features thinner than
    the ray sampling (or between the refined directions) are not seen."""

    def __init__(self, inside, smax: float, n_az: int, n_samples: int, xtol: float, margin=None):
        self.inside, self.smax, self.n_az, self.n_samples, self.xtol = inside, smax, n_az, n_samples, xtol
        self.margin = margin

    def exits(self, z: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Exits for z (k,) x theta (k, t) -> (k, t)."""
        z = np.asarray(z, float)
        k, t = theta.shape
        origins = np.zeros((k * t, 3))
        origins[:, 2] = np.repeat(z, t)
        th = theta.ravel()
        dirs = np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], -1)
        return _ray_exits(self.inside, origins, dirs, self.smax, self.n_samples, self.xtol,
                          self.margin).reshape(k, t)

    def scale(self, z, hx: float, hy: Optional[float], n_cand: int = 6, rounds: int = 3, width: int = 9):
        """lambda(z) (k,) and the binding direction (k,) for the shape (hx, hy), with the
        directions refined around the smallest local minima (and the rectangle's corners)."""
        z = np.atleast_1d(np.asarray(z, float))
        base = 2 * math.pi * np.arange(self.n_az) / self.n_az
        if hy is not None:
            c = math.atan2(hy, hx)
            base = np.sort(np.concatenate([base, [c, math.pi - c, math.pi + c, 2 * math.pi - c]]))
        theta = np.broadcast_to(base, (len(z), len(base)))
        e = self.exits(z, theta)
        ratio = e / _perimeter(theta, hx, hy)
        best = ratio.min(1)
        best_th = theta[np.arange(len(z)), ratio.argmin(1)]
        # local minima (circular), the n_cand smallest per z
        left, right = np.roll(ratio, 1, 1), np.roll(ratio, -1, 1)
        loc = np.where((ratio <= left) & (ratio <= right), ratio, np.inf)
        cand = np.argsort(loc, axis=1)[:, :n_cand]
        cand = np.where(np.isfinite(np.take_along_axis(loc, cand, 1)), cand, ratio.argmin(1)[:, None])
        centre = np.take_along_axis(theta, cand, 1)
        gap = np.diff(np.concatenate([base, [base[0] + 2 * math.pi]]))
        half = np.full(centre.shape, float(gap.max()))
        offs = np.linspace(-1.0, 1.0, width)
        for _ in range(rounds):
            th = centre[..., None] + half[..., None] * offs  # (k, n_cand, width)
            flat = th.reshape(len(z), -1)
            r = self.exits(z, flat) / _perimeter(flat, hx, hy)
            r = r.reshape(th.shape)
            j = r.argmin(-1)
            rmin = np.take_along_axis(r, j[..., None], -1)[..., 0]
            centre = np.take_along_axis(th, j[..., None], -1)[..., 0]
            i = rmin.argmin(1)
            rr = rmin[np.arange(len(z)), i]
            better = rr < best
            best = np.where(better, rr, best)
            best_th = np.where(better, centre[np.arange(len(z)), i], best_th)
            half = half * 2.0 / (width - 1)
        return best, best_th


class _ChordSections:
    """The exact scale of a centred circle or rectangle in the horizontal sections of the
    reachable set, from each leg's closed-form reachable set (the conditions behind the
    inverse kinematics' statuses 1-3).

    In leg i's plane coordinates (s along u_i, y along y_i, from the z axis) at height z the
    wrist is reachable iff |y| <= b and X_lo <= |s - (R - r)| <= X_hi, with rho = sqrt(b^2 - y^2),
    X_hi^2 = (a + rho)^2 - z^2 and X_lo^2 = (a - rho)^2 - z^2 (no lower bound where negative).
    A shape fits iff, for every leg and every line y = const, its chord [s1, s2] avoids the three
    bad intervals; the margin is the smallest separation (m, positive: clear). It is evaluated on
    ``ny`` values of y over [-b, b] plus the special values where it has kinks or jumps (0, +-b,
    the window edges where X_lo or X_hi vanish, the shape's extremes and corners), refined
    twice around each leg's smallest value: exact up to ~1e-9 m in the smooth parts.
    """

    def __init__(self, robot: Delta, ny: int = 1025, xtol: float = 2.5e-6):
        R, r, a, b, phi = _dims(robot)
        self.m, self.a, self.b = R - r, a, b
        self.c, self.s = np.cos(phi), np.sin(phi)
        self.base = np.linspace(-b, b, int(ny))
        self.xtol = xtol

    def _specials(self, z, hx, hy):
        a, b = self.a, self.b
        az = np.abs(z)[:, None]
        vals = [np.zeros_like(az), np.full_like(az, b), np.full_like(az, -b)]
        for rho in (a + az, a - az, az - a):  # X_lo = 0 at rho = a +- |z|; X_hi = 0 at rho = |z| - a
            y = np.sqrt(np.clip(b * b - rho * rho, 0.0, None))
            ok = (rho >= 0) & (rho <= b)
            vals += [np.where(ok, y, 0.0), np.where(ok, -y, 0.0)]
        out = np.concatenate(vals, axis=1)  # (k, 9)
        out = np.broadcast_to(out[:, None, :], (len(z), 3, out.shape[1]))
        if hy is None:
            ext = np.stack([hx, -hx], -1)[:, None, :] * np.ones((1, 3, 1))
        else:
            corners = []
            for sx in (1.0, -1.0):
                for sy in (1.0, -1.0):
                    corners.append(-sx * hx[:, None] * self.s[None, :] + sy * hy[:, None] * self.c[None, :])
            ext = np.stack(corners, -1)
        return np.concatenate([out, ext], axis=-1)

    def _sep(self, z, hx, hy, Y):
        """Separation (k, 3, n) of the shape's chords from the bad intervals at the lines Y."""
        a, b, m = self.a, self.b, self.m
        zz = z[:, None, None]
        rho = np.sqrt(np.clip(b * b - Y * Y, 0.0, None))
        xhi2 = (a + rho) ** 2 - zz * zz
        xlo2 = (a - rho) ** 2 - zz * zz
        inf = np.inf
        if hy is None:
            h = hx[:, None, None]
            half2 = h * h - Y * Y
            empty = half2 < 0
            half = np.sqrt(np.clip(half2, 0.0, None))
            s1, s2 = -half, half
        else:
            c, s = self.c[None, :, None], self.s[None, :, None]
            hxx, hyy = hx[:, None, None], hy[:, None, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                # |s_ c - Y s| <= hx and |s_ s + Y c| <= hy
                lo1 = np.where(np.abs(c) > 1e-15, np.minimum((Y * s - hxx) / c, (Y * s + hxx) / c), -inf)
                hi1 = np.where(np.abs(c) > 1e-15, np.maximum((Y * s - hxx) / c, (Y * s + hxx) / c), inf)
                lo2 = np.where(np.abs(s) > 1e-15, np.minimum((-hyy - Y * c) / s, (hyy - Y * c) / s), -inf)
                hi2 = np.where(np.abs(s) > 1e-15, np.maximum((-hyy - Y * c) / s, (hyy - Y * c) / s), inf)
            empty1 = (np.abs(c) <= 1e-15) & (np.abs(Y * s) > hxx)
            empty2 = (np.abs(s) <= 1e-15) & (np.abs(Y * c) > hyy)
            s1, s2 = np.maximum(lo1, lo2), np.minimum(hi1, hi2)
            empty = empty1 | empty2 | (s1 > s2 + 1e-15)
        slab = b - np.abs(Y)
        xhi = np.sqrt(np.clip(xhi2, 0.0, None))
        outer = np.where(xhi2 >= 0, np.minimum(s1 - (m - xhi), (m + xhi) - s2), -1.0 - np.abs(Y))
        xlo = np.sqrt(np.clip(xlo2, 0.0, None))
        inner = np.where(xlo2 > 0, np.maximum((m - xlo) - s2, s1 - (m + xlo)), inf)
        sep = np.minimum(np.minimum(slab, outer), inner)
        return np.where(empty, inf, sep)

    def margin(self, z, hx, hy=None):
        """The margin (k,) of the shapes (hx (k,), hy (k,) or None) at heights z (k,), m."""
        z = np.asarray(z, float)
        hx = np.broadcast_to(np.asarray(hx, float), z.shape)
        hy = None if hy is None else np.broadcast_to(np.asarray(hy, float), z.shape)
        Y = np.concatenate([np.broadcast_to(self.base, (len(z), 3, len(self.base))),
                            self._specials(z, hx, hy)], axis=-1)
        sep = self._sep(z, hx, hy, Y)
        best = sep.min(-1)  # (k, 3)
        y0 = np.take_along_axis(Y, sep.argmin(-1)[..., None], -1)[..., 0]
        half = np.full(y0.shape, 2.0 * (self.base[1] - self.base[0]))
        offs = np.linspace(-1.0, 1.0, 9)
        for _ in range(3):
            Yr = y0[..., None] + half[..., None] * offs
            sr = self._sep(z, hx, hy, Yr)
            j = sr.argmin(-1)
            best = np.minimum(best, np.take_along_axis(sr, j[..., None], -1)[..., 0])
            y0 = np.take_along_axis(Yr, j[..., None], -1)[..., 0]
            half = half / 4.0
        return best.min(-1)

    def scale(self, z, hx: float, hy: Optional[float], lam_max: float):
        """The largest lambda (k,) with margin(lambda shape) >= 0 at each z: bracketed root
        finding (regula falsi alternating with bisection) to xtol in metres."""
        z = np.atleast_1d(np.asarray(z, float))
        size = max(hx, hy or 0.0)

        def M(lam):
            return self.margin(z, lam * hx, None if hy is None else lam * hy)

        lo, hi = np.zeros(len(z)), np.full(len(z), float(lam_max))
        flo, fhi = M(lo), M(hi)
        dead = flo < 0
        last = np.zeros(len(z), dtype=int)  # which end moved last: -1 lo, +1 hi (Illinois)
        stale = np.zeros(len(z), dtype=int)
        for _ in range(100):
            done = ((hi - lo) * size <= self.xtol) | dead | (fhi >= 0)
            if np.all(done):
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                x = (lo * fhi - hi * flo) / (fhi - flo)
            bad = ~np.isfinite(x) | (x <= lo) | (x >= hi) | (stale >= 4)
            x = np.where(bad, 0.5 * (lo + hi), x)
            fx = M(x)
            ok = (fx >= 0) & ~done
            nok = (fx < 0) & ~done
            fhi = np.where(ok & (last == -1), 0.5 * fhi, fhi)
            flo = np.where(nok & (last == 1), 0.5 * flo, flo)
            width = hi - lo
            lo, flo = np.where(ok, x, lo), np.where(ok, fx, flo)
            hi, fhi = np.where(nok, x, hi), np.where(nok, fx, fhi)
            shrunk = (hi - lo) <= 0.5 * width
            stale = np.where(bad | shrunk, 0, stale + 1)
            last = np.where(ok, -1, np.where(nok, 1, last))
        lam = np.where(dead, 0.0, np.where(fhi >= 0, hi, lo))
        return lam


class _Sections:
    """Scale profiles of centred circles or rectangles in the horizontal sections of the region:
    exact (:class:`_ChordSections`) for reachability, and with a condition bound also by rays
    (:class:`_RaySections`); the smaller scale counts."""

    def __init__(self, robot, inside_cond, smax, n_az, n_samples, xtol, margin=None):
        self.chords = _ChordSections(robot, xtol=xtol)
        self.rays = None if inside_cond is None else _RaySections(inside_cond, smax, n_az, n_samples, xtol, margin)
        self.smax = smax

    def scale(self, z, hx: float, hy: Optional[float]):
        """(lambda (k,), binding azimuth (k,) or NaN)."""
        z = np.atleast_1d(np.asarray(z, float))
        lam_max = 1.05 * self.smax / min(hx, hx if hy is None else hy)
        lam = self.chords.scale(z, hx, hy, lam_max)
        th = np.full(len(z), np.nan)
        if self.rays is not None:
            lr, tr = self.rays.scale(z, hx, hy)
            th = np.where(lr < lam, tr, th)
            lam = np.minimum(lam, lr)
        return lam, th

    def fits(self, z, hx: float, hy: Optional[float]) -> np.ndarray:
        """Whether the shape (hx, hy) fits at each z (k,)."""
        z = np.atleast_1d(np.asarray(z, float))
        ok = self.chords.margin(z, hx, hy) >= 0
        if self.rays is not None:
            lr, _ = self.rays.scale(z, hx, hy)
            ok &= lr >= 1.0
        return ok


def _interval_at(zs: np.ndarray, lam: np.ndarray, level: float):
    """The longest run of nodes with lam >= level, its ends interpolated linearly to the
    crossing: (k_start, k_end, z_start, z_end), or None."""
    mask = lam >= level
    best, k, n = None, 0, len(zs)
    while k < n:
        if not mask[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and mask[j + 1]:
            j += 1
        z0 = zs[k] if k == 0 else zs[k - 1] + (level - lam[k - 1]) / (lam[k] - lam[k - 1]) * (zs[k] - zs[k - 1])
        z1 = zs[j] if j == n - 1 else zs[j] + (lam[j] - level) / (lam[j] - lam[j + 1]) * (zs[j + 1] - zs[j])
        if best is None or z1 - z0 > best[3] - best[2]:
            best = (k, j, float(z0), float(z1))
        k = j + 1
    return best


def _best_interval(zs: np.ndarray, lam: np.ndarray, area: Callable[[float], float]):
    """The level rho maximising area(rho) x L(rho), L the longest z interval with lam >= rho on
    the profile interpolated linearly between the sections: the node values and 256 even levels
    scanned, then a golden-section refinement between the neighbouring candidates. Returns
    (rho, k_start, k_end, volume)."""
    top = float(np.max(lam)) if len(lam) else 0.0
    if not top > 0:
        return (0.0, 0, 0, 0.0)
    levels = np.unique(np.concatenate([lam[lam > 0], np.linspace(0.0, top, 257)[1:]]))

    def vol(level):
        run = _interval_at(zs, lam, level)
        return (0.0, None) if run is None else (area(level) * (run[3] - run[2]), run)

    vals = [vol(x)[0] for x in levels]
    i = int(np.argmax(vals))
    a_, b_ = levels[max(i - 1, 0)], levels[min(i + 1, len(levels) - 1)]
    g = (math.sqrt(5) - 1) / 2
    c_, d_ = b_ - g * (b_ - a_), a_ + g * (b_ - a_)
    fc, fd = vol(c_)[0], vol(d_)[0]
    for _ in range(40):
        if fc >= fd:
            b_, d_, fd = d_, c_, fc
            c_ = b_ - g * (b_ - a_)
            fc = vol(c_)[0]
        else:
            a_, c_, fc = c_, d_, fd
            d_ = a_ + g * (b_ - a_)
            fd = vol(d_)[0]
    cands = [(vals[i], levels[i]), (fc, c_), (fd, d_)]
    v, level = max(cands)
    run = vol(level)[1]
    return (float(level), run[0], run[1], float(v))


def _z_ends(sec: _Sections, zs, lam, rho, k0, k1, hx, hy, acc):
    """The z interval around nodes k0..k1 where lam >= rho on the grid, the ends then bisected to
    acc on "the shape (hx, hy) fits". Returns (z_lo, z_hi)."""
    n = len(zs)
    while k0 > 0 and lam[k0 - 1] >= rho:
        k0 -= 1
    while k1 < n - 1 and lam[k1 + 1] >= rho:
        k1 += 1
    zin = np.array([zs[k0], zs[k1]], float)
    zout = np.array([zs[k0 - 1] if k0 > 0 else zs[k0], zs[k1 + 1] if k1 < n - 1 else zs[k1]], float)
    while np.max(np.abs(zout - zin)) > acc:
        mid = 0.5 * (zin + zout)
        ok = sec.fits(mid, hx, hy)
        zin, zout = np.where(ok, mid, zin), np.where(ok, zout, mid)
    return float(zin[0]), float(zin[1])


def _refine_level(sec: _Sections, zs, lam, rho0: float, area, shape, acc: float, span: float = 0.03,
                  rounds: int = 24) -> float:
    """Golden-section search of the level rho in [rho0 (1 - span), rho0 (1 + span)] maximising
    area(rho) x (z_hi - z_lo), the ends bisected exactly (to acc) on "shape(rho) fits"."""

    def vol(rho):
        run = _interval_at(zs, lam, rho)
        if run is None:
            return 0.0
        z0, z1 = _z_ends(sec, zs, lam, rho, run[0], run[1], *shape(rho), acc)
        return area(rho) * (z1 - z0)

    if sec.rays is not None:  # the sampled condition bound: each trial costs ray searches
        span, rounds = min(span, 0.02), min(rounds, 6)
    a_, b_, c_, d_, fc, fd = _golden_max(vol, rho0 * (1 - span), rho0 * (1 + span), rounds)
    best = c_ if fc >= fd else d_
    return best if max(fc, fd) >= vol(rho0) else rho0


def _fits(sec: _Sections, z_lo, z_hi, hx, hy, n_z: int = 33):
    """min over z in [z_lo, z_hi] (n_z sections, the ends included) of the scale lambda of the
    shape (hx, hy), with its height and binding azimuth."""
    zs = np.linspace(z_lo, z_hi, n_z)
    lam, th = sec.scale(zs, hx, hy)
    i = int(lam.argmin())
    return float(lam[i]), float(zs[i]), float(th[i])


def _grow(sec, z_lo, z_hi, x0: float, shape_of, acc, n_z: int = 33):
    """The largest x >= x0 for which the shape shape_of(x) = (hx, hy) fits on n_z sections of
    [z_lo, z_hi]: steps doubling from acc, then bisection to acc (x0 must fit)."""
    zs = np.linspace(z_lo, z_hi, n_z)

    def fit(x):
        return bool(np.all(sec.fits(zs, *shape_of(x))))

    lo, step, hi = x0, acc, None
    while hi is None and step < 10.0:
        cand = lo + step
        if fit(cand):
            lo, step = cand, step * 2
        else:
            hi = cand
    if hi is None:
        return lo
    while hi - lo > acc:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fit(mid) else (lo, mid)
    return lo


def _verify_solid(inside, z_lo, z_hi, hx, hy, n_side=48, n_perim=720, n_face=41, n_in=14):
    """Dense sampling of the solid's surfaces and interior; returns (all inside, points checked,
    the points outside (k, 3))."""
    zs = np.linspace(z_lo, z_hi, n_side)
    th = np.linspace(0, 2 * math.pi, n_perim, endpoint=False)
    rad = _perimeter(th, hx, hy)
    side = np.stack(np.broadcast_arrays((rad * np.cos(th))[None, :], (rad * np.sin(th))[None, :], zs[:, None]), -1)
    if hy is None:
        rr, tt = np.meshgrid(np.linspace(0, hx, n_face), np.linspace(0, 2 * math.pi, 4 * n_face, endpoint=False))
        fx, fy = rr * np.cos(tt), rr * np.sin(tt)
    else:
        fx, fy = np.meshgrid(np.linspace(-hx, hx, n_face), np.linspace(-hy, hy, n_face))
    faces = [np.stack([fx, fy, np.full_like(fx, z)], -1).reshape(-1, 3) for z in (z_lo, z_hi)]
    if hy is None:
        ri, ti, zi = np.meshgrid(np.linspace(0, hx, n_in), np.linspace(0, 2 * math.pi, 2 * n_in, endpoint=False),
                                 np.linspace(z_lo, z_hi, n_in))
        interior = np.stack([ri * np.cos(ti), ri * np.sin(ti), zi], -1).reshape(-1, 3)
    else:
        xi, yi, zi = np.meshgrid(np.linspace(-hx, hx, n_in), np.linspace(-hy, hy, n_in), np.linspace(z_lo, z_hi, n_in))
        interior = np.stack([xi, yi, zi], -1).reshape(-1, 3)
    pts = np.concatenate([side.reshape(-1, 3)] + faces + [interior])
    ok = inside(pts)
    return bool(np.all(ok)), int(len(pts)), pts[~ok]


@dataclass(frozen=True)
class Cylinder:
    """The largest upright cylinder about the z axis inside the workspace (:func:`inscribed_cylinder`).

    ``radius``, ``z_min``, ``z_max`` (m), ``volume`` (m^3). ``accuracy`` (m): the cylinder is
    inside, and growing ``radius`` or moving ``z_min`` down or ``z_max`` up by ``accuracy``
    makes some point of it unreachable (see the function). ``binding``: (z, azimuth) of the
    section that limits the radius (the azimuth is NaN where the exact reachability test, not
    the condition bound's rays, limits it). ``verified``: all of ``checked_points`` (dense samples of its side, both
    ends and the interior) are inside. ``condition_max``, ``branch``, ``side`` as given.
    """

    radius: float
    z_min: float
    z_max: float
    volume: float
    accuracy: float
    binding: tuple[float, float]
    verified: bool
    checked_points: int
    condition_max: Optional[float]
    branch: int
    side: str


@dataclass(frozen=True)
class InscribedBox:
    """The largest axis-aligned box centred on the z axis inside the workspace (:func:`inscribed_box`).

    ``half_widths`` (2,): (hx, hy), m; ``z_min``, ``z_max`` (m); ``volume`` = 4 hx hy (z_max -
    z_min) (m^3). ``accuracy`` (m): the box is inside, and growing hx, hy, or either end by
    ``accuracy`` makes some point of it unreachable. ``verified``/``checked_points`` as for
    :class:`Cylinder`; ``square``: hx = hy was imposed.
    """

    half_widths: np.ndarray
    z_min: float
    z_max: float
    volume: float
    accuracy: float
    verified: bool
    checked_points: int
    square: bool
    condition_max: Optional[float]
    branch: int
    side: str


def _section_setup(robot, branch, condition_max, side, accuracy, azimuths, ray_samples):
    _check_side(side)
    _positive("accuracy", accuracy)
    _integer("azimuths", azimuths, 8)
    _integer("ray_samples", ray_samples, 8)
    inside = _inside_fn(robot, branch, condition_max)
    lo, hi = bounding_box(robot, side)
    smax = 1.01 * float(np.hypot(max(abs(lo[0]), abs(hi[0])), max(abs(lo[1]), abs(hi[1]))))
    cond = None if condition_max is None else inside
    margin = None if condition_max is None else _condition_margin_fn(robot, branch, condition_max)
    sec = _Sections(robot, cond, smax, int(azimuths), int(ray_samples), accuracy / 4, margin)
    return inside, lo, hi, sec


_INSIDE_DEFINITION = """
    Definition of inside: every point of the solid is reachable (with ``condition_max``, also has
    condition number of J = J_theta^-1 J_p at most ``condition_max`` on ``branch``). Each
    horizontal section of the solid (a disc or rectangle centred on the axis) is tested exactly
    against each leg's closed-form reachable set: in leg i's plane coordinates the disc or
    rectangle is cut into chords along y_i, and every chord must avoid the leg's unreachable
    intervals (|y| > b; |s - (R - r)| beyond X_hi or within X_lo; see ``docs/ANALYSIS.md``),
    sampled on 1025 lines plus the lines where the margin has kinks or jumps, refined around the
    smallest margins: this sees the small holes that open inside the sections near the top of the
    workspace, where the legs' "too close" regions reach down. With ``condition_max`` the
    sections are also searched along ``azimuths`` rays from the axis (the first exit bracketed
    by ``ray_samples`` samples and bisected, the azimuth refined around the 6 smallest local
    minima): features of the condition bound thinner than that sampling are not seen.
"""


def _certify(sec: _Sections, inside, z_lo, z_hi, hx, hy, accuracy):
    """The final check, and a repair where it fails: the exact section test on 201 sections (the
    rays of a condition bound on 41 of them) and dense samples of the solid (its side, both ends, the interior) must all be inside. Where not,
    the cheapest of lowering the top, raising the bottom or shrinking the sections past the
    failures is applied (up to 8 times). Returns (z_lo, z_hi, hx, hy, ok, points checked)."""
    n = 0
    for _ in range(8):
        zs = np.linspace(z_lo, z_hi, 201)
        fit = sec.chords.margin(zs, hx, hy) >= 0
        if sec.rays is not None:  # the sampled condition bound on every fifth section
            lr, _ = sec.rays.scale(zs[::5], hx, hy)
            fit[::5] &= lr >= 1.0
        ok2, m, bad = _verify_solid(inside, z_lo, z_hi, hx, hy)
        n = m + len(zs)
        if fit.all() and ok2:
            return z_lo, z_hi, hx, hy, True, n
        zf = np.concatenate([zs[~fit], bad[:, 2]])
        scales = [1.0]
        if (~fit).any():
            lam, _ = sec.scale(zs[~fit], hx, hy)
            scales.append(float(lam.min()) * (1 - 1e-9))
        if len(bad):
            if hy is None:
                r = np.hypot(bad[:, 0], bad[:, 1]) / hx
            else:
                r = np.maximum(np.abs(bad[:, 0]) / hx, np.abs(bad[:, 1]) / hy)
            scales.append(float(r.min()) - accuracy / max(hx, hy or 0.0))
        area = (lambda k: k * k * (math.pi * hx * hx if hy is None else 4 * hx * hy))
        options = []
        if zf.min() - accuracy > z_lo:
            options.append((area(1.0) * (zf.min() - accuracy - z_lo), z_lo, zf.min() - accuracy, 1.0))
        if zf.max() + accuracy < z_hi:
            options.append((area(1.0) * (z_hi - zf.max() - accuracy), zf.max() + accuracy, z_hi, 1.0))
        k = max(min(scales), 0.0)
        options.append((area(k) * (z_hi - z_lo), z_lo, z_hi, k))
        _, z_lo, z_hi, k = max(options)
        hx, hy = hx * k, (None if hy is None else hy * k)
    return z_lo, z_hi, hx, hy, False, n


def inscribed_cylinder(robot: Delta, branch="out", condition_max: Optional[float] = None, side: str = "below",
                       accuracy: float = 1e-5, heights: int = 81, azimuths: int = 96,
                       ray_samples: int = 48) -> Cylinder:
    """The largest upright cylinder about the z axis inside the workspace (or its part within
    ``condition_max``), on ``side`` of the base plane: (radius, z_min, z_max, volume).
    """ + _INSIDE_DEFINITION + """
    How: the largest disc of each of ``heights`` sections, rho(z), by root finding on the exact
    margin (to accuracy / 4); over the levels rho the volume pi rho^2 L(rho) is maximised (L: the
    longest z interval with rho(z) >= rho), first on the profile interpolated between the
    sections, then by a golden-section search on the exact volume (the ends bisected on "the
    disc fits" for each trial level); the final ends are bisected to accuracy / 4, the radius lowered to the smallest rho(z) on 33 sections of
    the interval if needed, and the result certified (:class:`Cylinder` ``verified``: the exact
    test on 201 sections and ~5e4 points sampled on and in the cylinder, all inside; where that
    fails, which only the sampled condition bound can cause, the cylinder is cut back past the
    failures and checked again).
    Accuracy: the cylinder is inside, and growing the radius, or moving z_min down or z_max up, by
    ``accuracy`` makes some point of it unreachable; the volume is the largest to the resolution
    of the golden search, about 1e-4 relative (the optimum is flat in rho; a smaller
    ``accuracy`` gets closer).
    """
    inside, lo, hi, sec = _section_setup(robot, branch, condition_max, side, accuracy, azimuths, ray_samples)
    zs = np.linspace(lo[2], hi[2], _integer("heights", heights, 5))
    lam, _ = sec.scale(zs, 1.0, None)
    rho, k0, k1, _ = _best_interval(zs, lam, lambda r: math.pi * r * r)
    if rho <= 0:
        return Cylinder(0.0, float("nan"), float("nan"), 0.0, accuracy, (float("nan"), float("nan")), False, 0,
                        condition_max, branch_index(branch), side)
    acc = accuracy / 4
    rho = _refine_level(sec, zs, lam, rho, lambda r: math.pi * r * r, lambda r: (r, None), 4 * accuracy)
    k0, k1 = _interval_at(zs, lam, rho)[:2]
    z_lo, z_hi = _z_ends(sec, zs, lam, rho, k0, k1, rho, None, acc)
    lam_min, zb, thb = _fits(sec, z_lo, z_hi, rho, None)
    if lam_min < 1.0:
        rho = rho * lam_min
        z_lo, z_hi = _z_ends(sec, zs, lam, rho, k0, k1, rho, None, acc)
        lam_min, zb, thb = _fits(sec, z_lo, z_hi, rho, None)
        rho = rho * min(1.0, lam_min)
    z_lo, z_hi, rho, _, ok, n = _certify(sec, inside, z_lo, z_hi, rho, None, accuracy)
    return Cylinder(radius=float(rho), z_min=float(z_lo), z_max=float(z_hi),
                    volume=float(math.pi * rho * rho * (z_hi - z_lo)), accuracy=float(accuracy),
                    binding=(zb, thb), verified=ok, checked_points=n, condition_max=condition_max,
                    branch=branch_index(branch), side=side)


def inscribed_box(robot: Delta, branch="out", condition_max: Optional[float] = None, side: str = "below",
                  accuracy: float = 1e-5, square: bool = False, heights: int = 81, azimuths: int = 96,
                  ray_samples: int = 48) -> InscribedBox:
    """The largest axis-aligned box [-hx, hx] x [-hy, hy] x [z_min, z_max] centred on the z axis
    inside the workspace (or its part within ``condition_max``), on ``side``.
    """ + _INSIDE_DEFINITION + """
    How: the aspect ratio hy / hx is chosen first (``square``: 1) on a coarse version of the
    exact test (21 sections, 257 lines): 17 log-spaced values in [1/4, 4], then a golden-section
    refinement of the best volume; for that aspect, the rectangle's scale on ``heights`` sections
    and the best z interval as for the cylinder; then hx and hy are each grown alone while the box
    fits (bisection to accuracy / 4; twice), the ends bisected again, and the result certified as
    for the cylinder. Accuracy: the box is inside, and growing hx, hy, z_min or z_max by
    ``accuracy`` makes some point unreachable (each is maximal given the others); the volume is
    the largest to the resolution of the aspect search (~1e-4 relative, the optimum being flat
    in the aspect).
    """
    inside, lo, hi, sec = _section_setup(robot, branch, condition_max, side, accuracy, azimuths, ray_samples)
    zs = np.linspace(lo[2], hi[2], _integer("heights", heights, 5))
    if square:
        kappa = 1.0
    else:
        coarse = _Sections(robot, None, sec.smax, int(azimuths), int(ray_samples), max(accuracy, 1e-4))
        coarse.chords = _ChordSections(robot, ny=257, xtol=max(accuracy, 1e-4))
        zc = np.linspace(lo[2], hi[2], 21)

        def vol(logk):
            kap = math.exp(logk)
            lam, _ = coarse.scale(zc, 1.0, kap)
            return _best_interval(zc, lam, lambda r: 4 * kap * r * r)[3]

        ks = np.linspace(math.log(0.25), math.log(4.0), 17)
        vs = np.array([vol(k) for k in ks])
        i = int(vs.argmax())
        a_, b_ = ks[max(i - 1, 0)], ks[min(i + 1, len(ks) - 1)]
        a_, b_, c_, d_, fc, fd = _golden_max(vol, a_, b_, 12)
        kappa = math.exp(0.5 * (a_ + b_)) if max(fc, fd) >= vs[i] else math.exp(ks[i])
    lam, _ = sec.scale(zs, 1.0, kappa)
    s, k0, k1, _ = _best_interval(zs, lam, lambda r: 4 * kappa * r * r)
    if s <= 0:
        return InscribedBox(np.zeros(2), float("nan"), float("nan"), 0.0, accuracy, False, 0, square,
                            condition_max, branch_index(branch), side)
    acc = accuracy / 4
    s = _refine_level(sec, zs, lam, s, lambda r: 4 * kappa * r * r, lambda r: (r, kappa * r), 4 * accuracy)
    k0, k1 = _interval_at(zs, lam, s)[:2]
    hx, hy = s, kappa * s
    z_lo, z_hi = _z_ends(sec, zs, lam, s, k0, k1, hx, hy, acc)
    lam_min, _, _ = _fits(sec, z_lo, z_hi, hx, hy)
    if lam_min < 1.0:
        hx, hy = hx * lam_min, hy * lam_min
    if square:
        hx = hy = _grow(sec, z_lo, z_hi, hx, lambda x: (x, x), acc)
    else:
        for _ in range(2):
            hx = _grow(sec, z_lo, z_hi, hx, lambda x, hy=hy: (x, hy), acc)
            hy = _grow(sec, z_lo, z_hi, hy, lambda y, hx=hx: (hx, y), acc)
    fit_z = sec.fits(zs, hx, hy)
    kk = np.flatnonzero((zs >= z_lo) & (zs <= z_hi))
    if len(kk):
        z_lo, z_hi = _z_ends(sec, zs, fit_z.astype(float), 1.0, int(kk[0]), int(kk[-1]), hx, hy, acc)
    z_lo, z_hi, hx, hy, ok, n = _certify(sec, inside, z_lo, z_hi, hx, hy, accuracy)
    return InscribedBox(half_widths=np.array([hx, hy]), z_min=float(z_lo), z_max=float(z_hi),
                        volume=float(4 * hx * hy * (z_hi - z_lo)), accuracy=float(accuracy), verified=ok,
                        checked_points=n, square=bool(square), condition_max=condition_max,
                        branch=branch_index(branch), side=side)


# ============================================================================================
# the paper's named postures, and every pose of conditions (18), (19), (20)
# ============================================================================================
@dataclass(frozen=True)
class Posture:
    """A named posture of the paper, found for the robot at hand or reported out of reach.

    ``name``, ``figure`` (the paper's figure), ``condition`` (the paper's equation it depicts).
    ``reachable``: the pose exists for this robot. Where it does: ``p`` (3,) m; ``theta1``,
    ``theta2``, ``theta3`` (3,) rad (clavel's inverse kinematics on ``branch``, the knees that
    reproduce the posture's actuated angles); ``singularity`` (:meth:`Delta.singularity` there)
    and its ``kind``; ``satisfied``: the condition holds by the classification's flags at the
    default tolerance; ``residual``: the condition's measure (max over the legs of
    |sin theta2| for (17), |sin(theta1 + theta2)| for (20), sin theta3 for (18)/(19); 0 on
    the condition); ``on_boundary``: some step of 1e-9 m along +-x, +-y, +-z is unreachable;
    ``outward`` (3,): the first such direction. ``note``: how it was found, or why it is out of
    reach.
    """

    name: str
    figure: str
    condition: str
    reachable: bool
    p: Optional[np.ndarray] = None
    theta1: Optional[np.ndarray] = None
    theta2: Optional[np.ndarray] = None
    theta3: Optional[np.ndarray] = None
    branch: Optional[int] = None
    kind: Optional[str] = None
    singularity: Optional[Singularity] = None
    satisfied: bool = False
    residual: float = float("nan")
    on_boundary: Optional[bool] = None
    outward: Optional[np.ndarray] = None
    note: str = ""


_STEPS = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [0, 0, 1.0], [0, 0, -1.0]])


def _angle_diff(x, y):
    return np.abs(np.angle(np.exp(1j * (np.asarray(x, float) - np.asarray(y, float)))))


def _branch_for(robot: Delta, p: np.ndarray, theta1: Optional[np.ndarray]) -> int:
    """The branch whose inverse kinematics at p gives theta1 (per leg the closer knee, "out" when
    both are as close, as for a stretched or folded leg); 0 if None."""
    if theta1 is None:
        return 0
    th, _ = robot.ik_branches(p[None])
    out, inn = th[0, 0], th[0, 7]
    index = 0
    for leg in range(3):
        if _angle_diff(inn[leg], theta1[leg]) < _angle_diff(out[leg], theta1[leg]) - 1e-9:
            index |= 1 << leg
    return index


def _measure(cond: str, pose, s: Singularity, leg: Optional[int] = None):
    t1, t2, t3 = pose.theta1[0], pose.theta2[0], pose.theta3[0]
    kind = str(s.kind)
    if cond == "(17)":
        return bool(np.all(s.cond17)) and kind in ("inverse", "combined"), float(np.max(np.abs(np.sin(t2))))
    if cond == "(20)":
        return bool(s.cond20) and kind in ("direct", "combined"), float(np.max(np.abs(np.sin(t1 + t2))))
    if cond == "(19)":
        return bool(s.cond19) and kind in ("direct", "combined"), float(np.max(np.sin(t3)))
    if cond == "(18)":
        return bool(s.cond18[leg]) and kind in ("inverse", "combined"), float(np.sin(t3[leg]))
    raise InputError(cond)


def _posture(robot: Delta, name: str, figure: str, cond: str, p, theta1=None, note: str = "",
             leg: Optional[int] = None) -> Posture:
    p = np.asarray(p, dtype=float)
    st = int(_status_of(robot, p[None])[0])
    if st != 0:
        return Posture(name, figure, cond, False, p=p, note=f"{note}; not reachable: {_status.describe(st)}")
    k = _branch_for(robot, p, None if theta1 is None else np.asarray(theta1, float))
    pose = robot.chain(p[None], k)
    s = robot.singularity(p, branch=k)
    ok, res = _measure(cond, pose, s, leg)
    steps = p + 1e-9 * _STEPS
    out = ~_reachable(robot, steps)
    return Posture(name, figure, cond, True, p=p, theta1=pose.theta1[0], theta2=pose.theta2[0],
                   theta3=pose.theta3[0], branch=k, kind=str(s.kind), singularity=s, satisfied=ok, residual=res,
                   on_boundary=bool(out.any()), outward=_STEPS[int(np.argmax(out))] if out.any() else None, note=note)


def _solve_legs(robot: Delta, mode: str, side: str = "below", starts: int = 600, seed: int = 0) -> np.ndarray:
    """Positions where every leg is stretched (mode "stretched": wrist at a + b sin theta3 from the
    shoulder in the leg plane) or folded ("folded": at |a - b sin theta3|): Newton's method from
    ``starts`` random points of the bounding box, all at once (finite-difference Jacobian).
    Returns the reachable solutions (k, 3) with residual < 1e-12 m, duplicates removed."""
    R, r, a, b, _ = _dims(robot)
    lo, hi = bounding_box(robot, side)
    p = np.random.default_rng(seed).uniform(lo, hi, size=(starts, 3))

    def F(q):
        x, y, z = _leg_frame(robot, q)
        d = np.hypot(x, z)
        rho = np.sqrt(np.maximum(b * b - y * y, 0.0))
        return d - (a + rho) if mode == "stretched" else d - np.abs(a - rho)

    eps = 1e-7
    for _ in range(60):
        f = F(p)
        jac = np.stack([(F(p + eps * e) - F(p - eps * e)) / (2 * eps) for e in np.eye(3)], axis=-1)
        step = -np.einsum("nij,nj->ni", np.linalg.pinv(jac), f)
        norm = np.linalg.norm(step, axis=-1, keepdims=True)
        p = p + step * np.minimum(1.0, 0.1 / np.maximum(norm, 1e-300))
    f = np.abs(F(p)).max(-1)
    good = (f < 1e-12) & _reachable(robot, p)
    if side == "below":
        good &= p[:, 2] <= 0
    elif side == "above":
        good &= p[:, 2] >= 0
    sols = p[good]
    if len(sols) == 0:
        return sols
    keep = [sols[0]]
    for q in sols[1:]:
        if min(np.linalg.norm(q - k) for k in keep) > 1e-7:
            keep.append(q)
    return np.array(keep)


def fully_extended(robot: Delta) -> Posture:
    """The fully stretched posture of the paper's Fig. 3: every leg straight, theta2 = 0
    (condition 17 on all three legs), the platform below the base.

    Solved on the z axis, where every wrist is at (r - R, 0, p_z) in its leg frame whatever the
    leg angles: |wrist| = a + b gives p_z = -sqrt((a + b)^2 - (R - r)^2), theta1_i =
    atan2(p_z, r - R), theta3 = pi/2. It is the lowest point of the workspace on the axis (a
    step down is unreachable). If a + b <= |R - r| the axis is out of reach and the posture is
    searched off the axis (Newton's method on "every leg stretched"). Exact to rounding; the
    pose is verified with :meth:`Delta.singularity` (``satisfied``, ``residual``).
    """
    R, r, a, b, _ = _dims(robot)
    m = R - r
    if a + b > abs(m):
        z = -math.sqrt((a + b) ** 2 - m * m)
        t = math.atan2(z, -m)
        return _posture(robot, "fully extended", "Fig. 3", "(17)", [0.0, 0.0, z], [t, t, t],
                        "on the z axis: every wrist at a + b from its shoulder, p_z = -sqrt((a + b)^2 - (R - r)^2)")
    sols = _solve_legs(robot, "stretched")
    if len(sols) == 0:
        return Posture("fully extended", "Fig. 3", "(17)", False,
                       note="no position with every leg stretched was found (Newton from 600 starts)")
    p = sols[np.argmin(sols[:, 2])]
    return _posture(robot, "fully extended", "Fig. 3", "(17)", p, None,
                    "off the axis (a + b <= |R - r|): the lowest of the solutions of 'every leg stretched'")


def fully_contracted(robot: Delta) -> Posture:
    """The fully contracted posture of the paper's Fig. 4: every leg folded, theta2 = pi
    (condition 17 on all three legs), the platform below the base.

    On the z axis |wrist| = |a - b| gives p_z = -sqrt((a - b)^2 - (R - r)^2), which needs
    |a - b| >= |R - r| (and a != b); the elbow is along the wrist direction if a > b, opposite
    it if b > a. It is the highest point of the workspace below the base on the axis (a step up
    is unreachable). Otherwise the posture is searched off the axis (Newton's method on "every
    leg folded", the highest solution below the base) and reported out of reach if none exists.
    The paper notes that in practice the joints' size keeps the legs from folding completely.
    """
    R, r, a, b, _ = _dims(robot)
    m = R - r
    if abs(a - b) >= abs(m) and a != b:
        z = -math.sqrt(max((a - b) ** 2 - m * m, 0.0))
        t = math.atan2(z, -m) if a > b else math.atan2(-z, m)
        return _posture(robot, "fully contracted", "Fig. 4", "(17)", [0.0, 0.0, z], [t, t, t],
                        "on the z axis: every wrist at |a - b| from its shoulder, p_z = -sqrt((a - b)^2 - (R - r)^2)")
    try:
        sols = _solve_legs(robot, "folded")
    except InputError as e:  # the bounding box found no reachable point to start from
        return Posture("fully contracted", "Fig. 4", "(17)", False,
                       note=f"|a - b| = {abs(a - b):.6g} m < |R - r| = {abs(m):.6g} m: not on the axis, and the "
                            f"off-axis search had nowhere to start ({e})")
    if len(sols) == 0:
        return Posture("fully contracted", "Fig. 4", "(17)", False,
                       note=f"|a - b| = {abs(a - b):.6g} m < |R - r| = {abs(m):.6g} m: not on the axis, and no "
                            "position with every leg folded was found off it (Newton from 600 starts)")
    p = sols[np.argmax(sols[:, 2])]
    return _posture(robot, "fully contracted", "Fig. 4", "(17)", p, None,
                    f"off the axis (|a - b| < |R - r|): the highest of {len(sols)} solutions of 'every leg folded'")


def forearms_in_platform_plane(robot: Delta) -> Posture:
    """The posture of the paper's Fig. 5, condition (20) with theta1 + theta2 = pi: every
    forearm in the platform plane, pointing inward, all actuated angles equal.

    With theta1_i = t the elbows are at height a sin t, R + a cos t from the axis; horizontal
    forearms reach the platform at p = (0, 0, a sin t) if R - r + a cos t = b, i.e.
    cos t = (b - (R - r)) / a, which needs |b - (R - r)| <= a (t < 0: below the base). Otherwise
    the relative lengths of a and b keep it out of reach, as the paper says of its Fig. 5 (every
    other pose of (20) is found by :func:`condition20_postures`). At the pose both assembly modes
    merge (type 2).
    """
    R, r, a, b, _ = _dims(robot)
    m = R - r
    c = (b - m) / a
    if abs(c) > 1.0:
        return Posture("forearms in the platform plane", "Fig. 5", "(20)", False,
                       note=f"|b - (R - r)| = {abs(b - m):.6g} m > a = {a:.6g} m: cos t = {c:.6g} has no solution; "
                            "the relative lengths of a and b keep the posture out of reach (as for the paper's Fig. 5)")
    t = -math.acos(c)
    return _posture(robot, "forearms in the platform plane", "Fig. 5", "(20)", [0.0, 0.0, a * math.sin(t)], [t, t, t],
                    "theta1 = t on every leg with cos t = (b - (R - r)) / a, p = (0, 0, a sin t)")


def named_postures(robot: Delta) -> dict[str, Posture]:
    """The paper's three named postures: ``"fully_extended"`` (Fig. 3), ``"fully_contracted"``
    (Fig. 4), ``"forearms_in_platform_plane"`` (Fig. 5)."""
    return {"fully_extended": fully_extended(robot), "fully_contracted": fully_contracted(robot),
            "forearms_in_platform_plane": forearms_in_platform_plane(robot)}


def _circumcircle(P: np.ndarray):
    """Centres (..., 2) and radii (...) of the circles through the three points P (..., 3, 2);
    inf where they are collinear."""
    A, B, C = P[..., 0, :], P[..., 1, :], P[..., 2, :]
    d = 2 * (A[..., 0] * (B[..., 1] - C[..., 1]) + B[..., 0] * (C[..., 1] - A[..., 1])
             + C[..., 0] * (A[..., 1] - B[..., 1]))
    a2, b2, c2 = (A ** 2).sum(-1), (B ** 2).sum(-1), (C ** 2).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (a2 * (B[..., 1] - C[..., 1]) + b2 * (C[..., 1] - A[..., 1]) + c2 * (A[..., 1] - B[..., 1])) / d
        uy = (a2 * (C[..., 0] - B[..., 0]) + b2 * (A[..., 0] - C[..., 0]) + c2 * (B[..., 0] - A[..., 0])) / d
    centre = np.stack([ux, uy], -1)
    radius = np.where(np.abs(d) > 1e-300, np.linalg.norm(A - centre, axis=-1), np.inf)
    return centre, radius


def _dedupe(ps: list, tol: float = 1e-9) -> list:
    out = []
    for item in ps:
        if all(np.linalg.norm(item[0] - o[0]) > tol for o in out):
            out.append(item)
    return out


def condition20_postures(robot: Delta, side: str = "below", samples: int = 4001) -> list[Posture]:
    """Every pose of condition (20): every forearm horizontal (in the platform plane), i.e.
    theta1_i + theta2_i = 0 or pi on every leg, on ``side``.

    Derivation: a horizontal forearm puts elbow and wrist at the same height, so a sin theta1_i =
    p_z for every leg: cos theta1_i = s_i c with c = sqrt(1 - p_z^2 / a^2) in [0, 1] and a sign
    s_i per leg. The forearm then joins the horizontal points q + r u_i and (R + a s_i c) u_i,
    so q (the platform's horizontal position) is at distance b from the three points
    k_i u_i, k_i = R - r + s_i a c: q is their circumcentre and b their circumradius. For each of
    the 8 sign patterns the circumradius minus b is scanned over ``samples`` values of c and its
    sign changes bisected to ~1e-15; each root gives the pose (q, -a sqrt(1 - c^2)) (and its
    mirror above the base). Complete up to tangential roots (no sign change) and collinear
    points. Each pose is verified with :meth:`Delta.singularity` (cond20, type 2).
    """
    _check_side(side)
    samples = _integer("samples", samples, 8)
    R, r, a, b, _ = _dims(robot)
    m = R - r
    u, _ = _axes(robot)
    cs = np.linspace(0.0, 1.0, int(samples))
    found = []
    for pattern in range(8):
        s = np.array([1.0 if not (pattern >> i) & 1 else -1.0 for i in range(3)])

        def f(c):
            k = m + np.multiply.outer(np.atleast_1d(c), s) * a
            centre, radius = _circumcircle(k[..., None] * u[None, :, :2])
            return radius - b, centre

        vals, _ = f(cs)
        fin = np.isfinite(vals)
        idx = np.flatnonzero(fin[:-1] & fin[1:] & (np.sign(vals[:-1]) * np.sign(vals[1:]) <= 0)
                             & (vals[:-1] != vals[1:]))
        lo, hi = cs[idx].copy(), cs[idx + 1].copy()
        flo = vals[idx]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            fm, _ = f(mid)
            same = np.sign(fm) == np.sign(flo)
            lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
            flo = np.where(same, fm, flo)
        for c in 0.5 * (lo + hi):
            _, centre = f(c)
            zs = []
            h = a * math.sqrt(max(1.0 - c * c, 0.0))
            if side in ("below", "both"):
                zs.append(-h)
            if side in ("above", "both") and h > 0:
                zs.append(h)
            for z in zs:
                p = np.array([centre[0, 0], centre[0, 1], z])
                theta1 = np.arctan2(z / a, s * c)
                found.append((p, theta1, s))
    out = []
    for p, theta1, s in _dedupe(found):
        kind = "equal actuated angles" if np.ptp(theta1) < 1e-9 else "unequal actuated angles"
        signs = "".join("+" if x > 0 else "-" for x in s)
        q = _posture(robot, "all forearms horizontal", "Fig. 5" if kind.startswith("equal") else "-", "(20)",
                     p, theta1, f"{kind}, cos theta1 signs {signs}")
        # A root of the circumradius equation the robot cannot reach (e.g. the wrist on a shoulder
        # axis, where theta1 is indeterminate) is no pose.
        if q.reachable:
            out.append(q)
    return out


def condition19_postures(robot: Delta, side: str = "below") -> list[Posture]:
    """Every pose of condition (19): every forearm along its shoulder axis y_i (theta3 = 0 or
    pi on every leg), on ``side``.

    Derivation: theta3_i = 0 or pi puts the wrist at p . y_i = e_i b (e_i = +-1) and, in the leg
    plane, at distance a from the shoulder: p . u_i = R - r + d_i alpha with alpha =
    sqrt(a^2 - p_z^2) and d_i = +-1. For each of the 64 sign patterns the three expressions of
    the horizontal position p_h = (R - r + d_i alpha) u_i + e_i b y_i must agree: four linear
    equations in alpha, solved by least squares and kept where the residual is below 1e-12 m and
    0 <= alpha <= a. Complete (a continuum, possible only with coincident or opposite legs, is
    not listed). With three distinct legs it needs r = R (docs/CONVENTIONS.md), and for legs at
    0/120/240 degrees no alpha works even then. Each pose is verified with
    :meth:`Delta.singularity` (cond19).
    """
    _check_side(side)
    R, r, a, b, _ = _dims(robot)
    m = R - r
    u, v = _axes(robot)
    u2, v2 = u[:, :2], v[:, :2]
    found = []
    for pd in range(8):
        d = np.array([1.0 if not (pd >> i) & 1 else -1.0 for i in range(3)])
        for pe in range(8):
            e = np.array([1.0 if not (pe >> i) & 1 else -1.0 for i in range(3)])
            rows, rhs = [], []
            for i in (1, 2):
                rows.append(d[0] * u2[0] - d[i] * u2[i])
                rhs.append(m * u2[i] + e[i] * b * v2[i] - m * u2[0] - e[0] * b * v2[0])
            A_ = np.concatenate(rows)
            B_ = np.concatenate(rhs)
            if A_ @ A_ <= 1e-300:
                continue
            alpha = float(A_ @ B_ / (A_ @ A_))
            if np.max(np.abs(A_ * alpha - B_)) > 1e-12 * (a + b) or not (-1e-15 <= alpha <= a * (1 + 1e-15)):
                continue
            alpha = min(max(alpha, 0.0), a)
            ph = (m + d[0] * alpha) * u2[0] + e[0] * b * v2[0]
            h = math.sqrt(max(a * a - alpha * alpha, 0.0))
            zs = ([-h] if side in ("below", "both") else []) + ([h] if side in ("above", "both") and h > 0 else [])
            for z in zs:
                p = np.array([ph[0], ph[1], z])
                theta1 = np.arctan2(z, d * alpha)
                found.append((p, theta1, None))
    return [_posture(robot, "all forearms along y_i", "-", "(19)", p, t1, "from the 64 sign patterns")
            for p, t1, _ in _dedupe(found)]


def condition18_postures(robot: Delta, side: str = "below", samples: int = 721) -> tuple[np.ndarray, np.ndarray]:
    """Reachable poses of condition (18): the forearm of one leg along its shoulder axis y_i.

    For leg i and sign e the wrist is at p . y_i = e b and, in the leg plane, on the circle of
    radius a about the shoulder: p = (R - r + a cos t) u_i + e b y_i + a sin t z. The circle is
    sampled at ``samples`` values of t and the points where every leg is reachable (on
    ``side``) are kept. Returns (p (k, 3) m, leg (k,) 0-based). Exact per point (to rounding).
    """
    _check_side(side)
    R, r, a, b, _ = _dims(robot)
    u, v = _axes(robot)
    t = np.linspace(-math.pi, math.pi, _integer("samples", samples, 8), endpoint=False)
    ps, legs = [], []
    for i in range(3):
        for e in (1.0, -1.0):
            p = (R - r + a * np.cos(t))[:, None] * u[i] + e * b * v[i] + (a * np.sin(t))[:, None] * _EZ
            ok = _reachable(robot, p)
            if side == "below":
                ok &= p[:, 2] <= 0
            elif side == "above":
                ok &= p[:, 2] >= 0
            ps.append(p[ok])
            legs.append(np.full(int(ok.sum()), i))
    return np.concatenate(ps), np.concatenate(legs)


# ============================================================================================
# the paper's claims, measured for the robot at hand
# ============================================================================================
@dataclass(frozen=True)
class ClaimRow:
    """One row of :func:`paper_claims`.

    ``condition``: the paper's equation or claim (e.g. ``"(17)"``); ``statement``: what the
    paper (or docs/CONVENTIONS.md) says. ``occurs``: the condition is met for this robot (at
    some reachable pose found by the searches and loci; for (28), by the dimensions; True for
    the general claims). ``holds``: the statement is confirmed by the measurements for this
    robot (True), contradicted (False), or says nothing testable about it (None, e.g. an
    implication whose condition never occurs). ``where``: a sample pose p (3,) m, or None;
    ``where_text``: where it was found; ``numbers``: the measurements (dict of floats and ints);
    ``note``: the reading of them.
    """

    condition: str
    statement: str
    occurs: bool
    holds: Optional[bool]
    where: Optional[np.ndarray]
    where_text: str
    numbers: dict
    note: str


def _interior_of(sl: Slice) -> np.ndarray:
    """Reachable nodes whose four grid neighbours are reachable."""
    m = sl.reachable
    out = m.copy()
    out[1:, :] &= m[:-1, :]
    out[:-1, :] &= m[1:, :]
    out[:, 1:] &= m[:, :-1]
    out[:, :-1] &= m[:, 1:]
    out[0, :] = out[-1, :] = out[:, 0] = out[:, -1] = False
    return out


def _regular_samples(robot: Delta, n: int, seed: int):
    """Random reachable poses (direct kinematics of random actuated angles, both assemblies)
    that classify "none": a Pose batch."""
    rng = np.random.default_rng(seed)
    th = rng.uniform(-math.pi, math.pi, size=(2 * n, 3))
    pose = robot.fk_chain(th, "below")
    s = robot.singularity(pose)
    keep = np.flatnonzero((pose.status == 0) & (np.asarray(s.kind) == "none"))[:n]
    return th[keep]


def paper_claims(robot: Delta, branch="out", n: int = 121, seed: int = 0,
                 tol: float = DEFAULT_TOLERANCE) -> list[ClaimRow]:
    """The paper's claims (conditions (16)-(20), (26)-(28), and its general statements)
    checked for ``robot``, as a list of :class:`ClaimRow`.

    Measured on: 4 horizontal and 3 vertical slices (``n`` x ``n`` nodes, on ``branch``) with
    their type-1 and type-2 loci (:func:`inverse_locus`, :func:`direct_locus`); the type-2
    locus in joint space (:func:`joint_space_locus` on a ``n`` x ``n`` map at theta1_3 = 0,
    both assembly modes); random regular poses (``seed``); the named postures and the complete
    searches of conditions (18), (19), (20); the slice p_z = 0. Every verdict uses the
    classification tolerance ``tol``. The rows, in order: (16), (17), (18), (19),
    "(19) needs r = R", (20), (26), (27), (28), "intermediate = conventional",
    "type 1 on the boundary, type 2 inside". See docs/ANALYSIS.md for the hand derivations.
    """
    k = branch_index(branch)
    R, r, a, b, _ = _dims(robot)
    m = R - r
    arch = bool(robot.is_architecturally_singular(tol))
    lo, hi = bounding_box(robot, "below")
    zs = np.linspace(lo[2], hi[2], 6)[1:-1]
    n, seed = _integer("n", n, 2), _integer("seed", seed, 0)
    slices = [horizontal_slice(robot, z, k, n=n, tol=tol) for z in zs]
    slices += [vertical_slice(robot, az, k, n=n, tol=tol) for az in (0.0, math.pi / 6, math.pi / 3)]
    inv = [inverse_locus(robot, sl) for sl in slices]
    dil = [direct_locus(robot, sl) for sl in slices]
    bds = [slice_boundary(robot, sl, 1e-9) for sl in slices]

    # -- type 1 -------------------------------------------------------------------------------
    p1 = np.concatenate([L.points[L.on_boundary] for L in inv])
    out1 = np.concatenate([L.outside[L.on_boundary] for L in inv])
    kind1 = np.concatenate([L.point_kind[L.on_boundary] for L in inv])
    crossings1 = int(sum(L.interior_crossings for L in inv))
    step = out1 - p1
    step /= np.maximum(np.linalg.norm(step, axis=-1, keepdims=True), 1e-300)
    outward = ~_reachable(robot, p1 + 1e-9 * step)
    classified1 = np.isin(kind1, ("inverse", "combined"))
    inner_measure = min((float(np.nanmin(sl.leg_measure_min[_interior_of(sl)])) for sl in slices
                         if _interior_of(sl).any()), default=float("nan"))
    reasons = np.concatenate([bd.reason for bd in bds])
    n_b = max(len(reasons), 1)
    frac_stretched = float(np.mean(reasons == _status.Reason.TOO_FAR_IN_LEG_PLANE)) if len(reasons) else 0.0
    frac_folded = float(np.mean(reasons == _status.Reason.TOO_CLOSE_IN_LEG_PLANE)) if len(reasons) else 0.0
    frac_y = float(np.mean(reasons == _status.Reason.FOREARM_TOO_SHORT_ACROSS_Y)) if len(reasons) else 0.0
    folded_pts = np.concatenate([bd.points[bd.reason == _status.Reason.TOO_CLOSE_IN_LEG_PLANE] for bd in bds])

    # -- type 2 -------------------------------------------------------------------------------
    p2c = np.concatenate([L.points for L in dil])
    v2c = np.concatenate([L.value for L in dil])
    j_pts, j_th, j_det, j_kind = [], [], [], []
    for assembly in ("below", "above"):
        jm = joint_space_map(robot, n=n, assembly=assembly, tol=tol)
        jl = joint_space_locus(robot, jm, tol=tol)
        j_pts.append(jl.p)
        j_th.append(jl.theta1)
        j_det.append(jl.det_direct)
        j_kind.append(jl.kind)
    p2j, th2j = np.concatenate(j_pts), np.concatenate(j_th)
    d2j, k2j = np.concatenate(j_det), np.concatenate(j_kind)
    a2j = np.repeat(["below", "above"], [len(x) for x in j_pts])
    s2c = robot.singularity(p2c, branch=k, tol=tol) if len(p2c) else None
    s2j = [robot.singularity(robot.fk_chain(th2j[a2j == asm], asm), tol=tol) for asm in ("below", "above")
           if np.any(a2j == asm)]
    p2_all = np.concatenate([p2c, p2j])
    if len(p2_all):
        nb = np.stack([~_reachable(robot, p2_all + 1e-6 * e) for e in _STEPS], -1)
        interior2 = ~nb.any(-1)
    else:
        interior2 = np.zeros(0, bool)
    direct2 = np.concatenate([np.isin(np.asarray(s2c.kind), ("direct", "combined")) if s2c is not None else
                              np.zeros(0, bool)] + [np.isin(np.asarray(s.kind), ("direct", "combined")) for s in s2j])
    type2_only = np.concatenate([np.asarray(s2c.kind) == "direct" if s2c is not None else np.zeros(0, bool)]
                                + [np.asarray(s.kind) == "direct" for s in s2j])

    # -- regular poses and the intermediate Jacobians -------------------------------------------
    reg_theta = _regular_samples(robot, 1000, seed)
    s_reg = robot.singularity(robot.fk_chain(reg_theta, "below"), tol=tol)
    s1 = robot.singularity(p1, branch=k, tol=tol) if len(p1) else None

    def frac(x):
        x = np.asarray(x)
        return float(np.mean(x)) if x.size else float("nan")

    t1_26 = frac(np.any(s1.cond26, -1)) if s1 is not None else float("nan")
    t1_any = frac(s1.intermediate_singular) if s1 is not None else float("nan")
    inter2 = ([np.asarray(s2c.cond27) | np.asarray(s2c.cond28)] if s2c is not None else []) + \
             [np.asarray(s.cond27) | np.asarray(s.cond28) for s in s2j]
    inter2_any = ([np.asarray(s2c.intermediate_singular)] if s2c is not None else []) + \
                 [np.asarray(s.intermediate_singular) for s in s2j]
    t2_27 = frac(np.concatenate(inter2)) if inter2 else float("nan")
    t2_any = frac(np.concatenate(inter2_any)) if inter2_any else float("nan")
    reg_unflagged = frac(~np.asarray(s_reg.intermediate_singular))
    reg_lengths = np.asarray(s_reg.tripod_lengths)

    # -- postures and searches -------------------------------------------------------------------
    ext, con, fig5 = fully_extended(robot), fully_contracted(robot), forearms_in_platform_plane(robot)
    c18_p, c18_leg = condition18_postures(robot)
    c19 = condition19_postures(robot)
    c20 = condition20_postures(robot)
    z0 = horizontal_slice(robot, 0.0, k, n=n, tol=tol)

    rows = []
    # (16)
    holds16 = bool(len(p1) > 0 and outward.all() and classified1.all() and crossings1 == 0)
    rows.append(ClaimRow(
        "(16)", "det J_theta = 0 (type 1) happens at the boundary of the workspace",
        bool(len(p1) > 0), holds16, p1[0] if len(p1) else None,
        f"{len(p1)} points located on the boundaries of {len(slices)} slices (branch {k})",
        {"type1_points": int(len(p1)), "outward_step_unreachable": frac(outward),
         "classified_type1": frac(classified1), "interior_sign_changes": crossings1,
         "min_leg_measure_interior_nodes": inner_measure,
         "max_leg_measure_at_points": float(np.max(np.concatenate([L.leg_measure_min[L.on_boundary] for L in inv])))
         if len(p1) else float("nan")},
        "every located type-1 point is reachable with an unreachable point 1e-9 m further out; det J_theta "
        "keeps its sign inside (no interior sign change), and the leg measure stays away from 0 at interior nodes"))
    # (17)
    ok17 = ext.reachable and ext.satisfied and ext.outward is not None
    ok17 = ok17 and bool(not _reachable(robot, ext.p[None] - 1e-9 * _EZ)[0])
    if con.reachable:
        ok17 = ok17 and con.satisfied and bool(not _reachable(robot, con.p[None] + 1e-9 * _EZ)[0])
    rows.append(ClaimRow(
        "(17)", "theta2 = 0 or pi on some leg is type 1; the fully stretched (Fig. 3) and fully contracted (Fig. 4) "
                "postures show it, on the lower and upper boundaries of the workspace",
        bool(ext.reachable or con.reachable or frac_stretched > 0 or frac_folded > 0), bool(ok17),
        ext.p if ext.reachable else None,
        "fully extended on the z axis" + (", fully contracted on the z axis" if con.reachable else
                                          "; fully contracted out of reach"),
        {"extended_p_z": float(ext.p[2]) if ext.reachable else float("nan"),
         "extended_residual": ext.residual, "contracted_p_z": float(con.p[2]) if con.reachable else float("nan"),
         "contracted_residual": con.residual, "boundary_fraction_stretched": frac_stretched,
         "boundary_fraction_folded": frac_folded},
        f"extended: {ext.kind}, (17) on every leg: {ext.satisfied}, a step down is unreachable; contracted: "
        + (f"{con.kind}, (17) on every leg: {con.satisfied}, a step up is unreachable" if con.reachable else con.note)))
    # (18)
    if len(c18_p):
        s18 = robot.singularity(c18_p, branch=k, tol=tol)
        on18 = np.asarray(s18.cond18)[np.arange(len(c18_p)), c18_leg]
        inv18 = np.isin(np.asarray(s18.kind), ("inverse", "combined"))
        u_, v_ = _axes(robot)
        sgn = np.sign(np.einsum("ij,ij->i", c18_p, v_[c18_leg]))
        beyond = ~_reachable(robot, c18_p + 1e-9 * sgn[:, None] * v_[c18_leg])
        holds18 = bool(on18.all() and inv18.all() and beyond.all())
    else:
        on18 = inv18 = beyond = np.zeros(0, bool)
        holds18 = None
    rows.append(ClaimRow(
        "(18)", "theta3 = 0 or pi on some leg (a forearm along its shoulder axis y_i) is type 1",
        bool(len(c18_p) > 0), holds18, c18_p[0] if len(c18_p) else None,
        f"{len(c18_p)} reachable points on the (18) circles of the three legs (below the base)",
        {"points": int(len(c18_p)), "cond18_flagged": frac(on18), "classified_type1": frac(inv18),
         "step_along_y_unreachable": frac(beyond), "boundary_fraction_across_y": frac_y},
        "(18) holds on a curve (the tip of the leg's reachable set), on the workspace boundary"))
    # (19)
    ok19 = [q.satisfied and q.singularity is not None and abs(float(q.singularity.det_direct)) <= tol
            for q in c19]
    rows.append(ClaimRow(
        "(19)", "theta3 = 0 or pi on every leg: the third column of J_p vanishes, type 2",
        bool(len(c19) > 0), (bool(all(ok19)) if c19 else None), c19[0].p if c19 else None,
        f"{len(c19)} poses from the complete search (64 sign patterns)",
        {"poses": len(c19), "kinds": ",".join(sorted({q.kind for q in c19}))},
        ("every (19) pose is also type 1 (sin theta3 = 0 zeroes J_theta): type 3" if c19 else
         "(19) does not occur for this robot: " + ("r != R" if not arch else
                                                  "r = R, but no pose fits these leg angles"))))
    rows.append(ClaimRow(
        "(19) needs r = R", "with three distinct legs, (19) needs r = R (docs/CONVENTIONS.md)",
        arch, bool(arch or len(c19) == 0), None, "the complete search of (19)",
        {"r_equals_R": arch, "poses_19": len(c19)},
        "r = R is necessary, not sufficient: legs at 0/120/240 degrees admit no (19) pose even with r = R"))
    # (20)
    ok20 = [q.satisfied and q.singularity is not None and abs(float(q.singularity.det_direct)) <= tol
            for q in c20]
    eq20 = [q for q in c20 if q.figure == "Fig. 5"]
    rows.append(ClaimRow(
        "(20)", "theta1 + theta2 = 0 or pi on every leg (every forearm in the platform plane) is type 2; the "
                "relative lengths of a and b keep the paper's robot from it (Fig. 5)",
        bool(len(c20) > 0), (bool(all(ok20)) if c20 else None), c20[0].p if c20 else None,
        f"{len(c20)} poses from the complete search ({len(eq20)} with equal actuated angles, "
        f"{len(c20) - len(eq20)} with unequal ones)",
        {"poses": len(c20), "equal_angle_poses": len(eq20), "fig5_reachable": fig5.reachable,
         "abs_b_minus_R_minus_r": abs(b - m), "a": a,
         "max_abs_det_direct": max((abs(float(q.singularity.det_direct)) for q in c20 if q.singularity is not None),
                                   default=float("nan")),
         "branches": ",".join(sorted({"".join(x[0] for x in branch_name(q.branch)) for q in c20}))},
        ("Fig. 5's equal-angle posture: " + ("reachable" if fig5.reachable else "out of reach (|b - (R - r)| > a)")
         + ("; other (20) poses exist with unequal actuated angles" if len(c20) > len(eq20) else ""))))
    # (26)
    c_min = float(np.min(reg_lengths)) if reg_lengths.size else float("nan")
    occurs26 = bool(abs(a - b) <= tol * (a + b))
    folded_checks = []
    if con.reachable:
        folded_checks.append(bool(np.any(con.singularity.cond26)))
    if len(folded_pts):
        folded_checks += list(np.any(robot.singularity(folded_pts, branch=k, tol=tol).cond26, -1))
    holds26 = bool(all(folded_checks)) if folded_checks else None
    rows.append(ClaimRow(
        "(26)", "c_i = 0 on some leg makes the inverse intermediate Jacobian singular; it arises when a chain is "
                "completely folded (condition 17)",
        occurs26, holds26, con.p if con.reachable else None,
        "the fully contracted posture and the folded boundary points of the slices",
        {"c_min_theory_abs_a_minus_b": abs(a - b), "c_min_regular_samples": c_min,
         "c_at_contracted": float(np.min(con.singularity.tripod_lengths)) if con.reachable else float("nan"),
         "c_at_extended": float(np.max(ext.singularity.tripod_lengths)) if ext.reachable else float("nan"),
         "folded_points_flagged": frac(folded_checks)},
        "c_i^2 = a^2 + b^2 + 2ab sin theta3 cos theta2 >= (a - b)^2: c_i = 0 needs a = b; a folded leg has "
        "c_i = |a - b|, a stretched one c_i = a + b (erratum 6)"))
    # (27)
    reach0 = z0.reachable
    if reach0.any():
        dets0 = np.abs(z0.det_direct[reach0])
        sing0 = np.isin(z0.kind[reach0], ("direct", "combined"))
        holds27 = bool(sing0.all())
        where0 = z0.points[reach0][0]
    else:
        dets0, sing0, holds27, where0 = np.zeros(0), np.zeros(0, bool), None, None
    rows.append(ClaimRow(
        "(27)", "p_z = 0 makes the direct intermediate Jacobian singular: a direct singularity; with a = b it "
                "includes (19) and (20)",
        bool(reach0.any()), holds27, where0, f"the slice p_z = 0, {int(reach0.sum())} reachable nodes",
        {"reachable_nodes": int(reach0.sum()), "type2_fraction": frac(sing0),
         "min_abs_det_direct": float(dets0.min()) if dets0.size else float("nan"),
         "p_z_of_20_poses": ",".join(f"{float(q.p[2]):.4g}" for q in c20)},
        "det J^p = 12 sqrt(3) (R - r)^2 p_z vanishes on p_z = 0, where the Delta's J_p and J_theta stay regular "
        "(a singularity of the virtual tripod, erratum 6)" if reach0.any() else "p_z = 0 is out of reach"))
    # (28)
    if arch:
        reg_frac = frac(np.asarray(s_reg.kind) == "none")
        detp = float(np.max(np.abs(np.asarray(s_reg.det_intermediate_direct)))) if reg_theta.size else float("nan")
        try:
            robot.tripod_fk(np.asarray(s_reg.tripod_lengths)[0])
            degenerate = False
        except ValueError as e:
            degenerate = getattr(e, "reason", None) == "closed_form_degenerate"
        nums28 = {"r_equals_R": True, "max_abs_det_intermediate_direct": detp, "regular_fraction_of_samples": reg_frac,
                  "tripod_closed_form_degenerate": degenerate}
        note28 = ("det J^p = 0 at every pose and the tripod closed form (29) divides by zero, but the Delta's J_p, "
                  "J_theta and direct kinematics stay regular at generic poses: a singularity of the virtual tripod, "
                  "not of the Delta (erratum 6)")
        holds28 = False
    else:
        nums28 = {"r_equals_R": False, "abs_R_minus_r_over_max": abs(m) / max(R, r)}
        note28 = "r != R: the architectural condition does not hold"
        holds28 = None
    rows.append(ClaimRow(
        "(28)", "r = R is an (architectural) singularity of the robot, which the conventional Jacobians do not show",
        arch, holds28, None, "the dimensions", nums28, note28))
    # intermediate = conventional
    rows.append(ClaimRow(
        "intermediate = conventional",
        "the intermediate Jacobians contain the information of the conventional singularities (they flag the "
        "same singular poses)", True,
        bool(t1_any == 1.0 and t2_any == 1.0 and reg_unflagged == 1.0),
        None, "the located type-1 and type-2 points and random regular poses",
        {"type1_poses": int(len(p1)), "type1_flagged_by_26": t1_26, "type1_flagged_by_any": t1_any,
         "type2_poses": int(len(direct2)), "type2_flagged_by_27_28": t2_27, "type2_flagged_by_any": t2_any,
         "regular_poses": int(len(reg_theta)), "regular_unflagged": reg_unflagged},
        "fractions of poses on which the intermediate conditions (26)-(28) agree with det J_theta = 0 / "
        "det J_p = 0 (erratum 6: not in general)"))
    # boundary / inside
    # The type-2 half is untestable (vacuous) where no type-2 point was found.
    holds_bi = bool(len(p1) > 0 and outward.all() and crossings1 == 0 and np.all(interior2[type2_only]))
    rows.append(ClaimRow(
        "type 1 on the boundary, type 2 inside",
        "type-1 singularities lie at the boundary of the workspace, type-2 ones (well) inside it",
        True, holds_bi, p2_all[0] if len(p2_all) else None,
        f"{len(p1)} type-1 points; {len(p2c)} type-2 points on the slices (branch {k}) and {len(p2j)} in joint space",
        {"type1_outward_unreachable": frac(outward), "type2_points": int(len(p2_all)),
         "type2_classified": frac(direct2), "type2_only_points": int(np.count_nonzero(type2_only)),
         "type2_only_interior_1um": frac(interior2[type2_only]) if len(p2_all) else float("nan"),
         "type2_interior_1um": frac(interior2), "max_abs_det_cartesian": float(np.max(np.abs(v2c))) if len(v2c)
         else float("nan"), "max_abs_det_joint_space": float(np.max(np.abs(d2j))) if len(d2j) else float("nan")},
        "a type-2 point with every leg regular is interior (every leg strictly inside its reachable set); "
        "type-3 points (a leg also singular) lie on the boundary"))
    return rows


def format_claims(rows: Sequence[ClaimRow], numbers: bool = True) -> str:
    """The claims table as Markdown: condition, occurs, holds, where, and (optionally) the numbers."""
    def cell(x):
        return {True: "yes", False: "no", None: "n/a"}.get(x, str(x)) if isinstance(x, (bool, type(None))) else str(x)

    def num(v):
        if isinstance(v, (bool, np.bool_)):
            return "yes" if v else "no"
        if isinstance(v, (int, np.integer)):
            return str(int(v))
        if isinstance(v, (float, np.floating)):
            return f"{float(v):.4g}"
        return str(v)

    head = "| condition | occurs | holds | where |" + (" numbers |" if numbers else "")
    lines = [head, "|---" * (5 if numbers else 4) + "|"]
    for row in rows:
        line = f"| {row.condition} | {cell(row.occurs)} | {cell(row.holds)} | {row.where_text} |"
        if numbers:
            line += " " + "; ".join(f"{k} = {num(v)}" for k, v in row.numbers.items()) + " |"
        lines.append(line)
    return "\n".join(lines)
