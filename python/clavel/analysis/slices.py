"""Plane grids of the full analysis and their boundaries: :func:`horizontal_slice`,
:func:`vertical_slice` (a :class:`Slice`), and :func:`slice_boundary` (a :class:`Boundary`: the
edge of the slice's reachable set, by bisection along the grid edges).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Union

import numpy as np

from .. import status as _status
from ..errors import InputError
from ..robot import DEFAULT_TOLERANCE, MEASURE_MIN, BranchLike, Delta, branch_index
from ._common import F64, _EZ, _analyse, _bisect, _grid_edges, _interval, _nn, _positive, _reachable, _status_of
from .workspace import bounding_box

__all__ = ["Slice", "Boundary", "horizontal_slice", "vertical_slice", "slice_boundary"]


@dataclass(frozen=True)
class Slice:
    """The full analysis on a plane grid (:func:`horizontal_slice`, :func:`vertical_slice`).

    Node (j, i) is ``points[j, i] = origin + u[i] axes[0] + v[j] axes[1]`` (m). Shapes:
    ``u`` (nu,), ``v`` (nv,) (m); ``points`` (nv, nu, 3); per node (nv, nu): ``status``
    (uint8, 0 = reachable), ``reachable`` (bool), ``det_direct`` (det J_p), ``det_inverse``
    (det J_theta, m^3), ``condition`` (2-norm condition number of J_theta^-1 J_p; inf at type
    1), ``leg_measure_min`` (min |sin theta2 sin theta3|), ``measure`` (the singularity measure
    min(leg_measure_min, sigma_min(J_p)), in [0, 1]; below :data:`clavel.MEASURE_MIN` near a
    singularity: :attr:`near_singular`), ``kind`` ("none", "inverse", "direct", "combined",
    "not computed"); NaN where unreachable. ``branch``: the branch index; ``tol``: the
    classification tolerance.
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
    measure: np.ndarray
    kind: np.ndarray
    branch: int
    tol: float

    @property
    def near_singular(self) -> np.ndarray:
        """(nv, nu) bool: reachable with the singularity measure below :data:`clavel.MEASURE_MIN`
        (singular nodes included)."""
        with np.errstate(invalid="ignore"):
            near: np.ndarray = self.reachable & (self.measure < MEASURE_MIN)
        return near

    @property
    def step(self) -> tuple[float, float]:
        """The node spacing (du, dv), m."""
        return (float(self.u[1] - self.u[0]) if len(self.u) > 1 else 0.0,
                float(self.v[1] - self.v[0]) if len(self.v) > 1 else 0.0)

    def uv_of(self, p: F64) -> F64:
        """Plane coordinates (..., 2) of points (..., 3) of the plane."""
        d = np.asarray(p, dtype=float) - self.origin
        return np.stack([d @ self.axes[0], d @ self.axes[1]], axis=-1)


def _extent(extent: Sequence[Sequence[float]]) -> tuple[tuple[float, float], tuple[float, float]]:
    """((u_lo, u_hi), (v_lo, v_hi)), checked."""
    try:
        eu, ev = extent
    except (TypeError, ValueError):
        raise InputError(f"extent must be ((u_lo, u_hi), (v_lo, v_hi)), got {extent!r}") from None
    return _interval("extent", eu), _interval("extent", ev)


def _make_slice(robot: Delta, origin: F64, axes: F64, u: F64, v: F64, branch: BranchLike, tol: float) -> Slice:
    k = branch_index(branch)
    uu, vv = np.meshgrid(u, v)  # (nv, nu)
    pts = origin + uu[..., None] * axes[0] + vv[..., None] * axes[1]
    d = _analyse(robot, pts, k, tol)
    return Slice(origin=np.asarray(origin, float), axes=np.asarray(axes, float), u=u, v=v, points=pts,
                 status=d["status"], reachable=d["status"] == 0, det_direct=d["det_direct"],
                 det_inverse=d["det_inverse"], condition=d["condition"], leg_measure_min=d["leg_measure_min"],
                 measure=d["measure"], kind=d["kind"], branch=k, tol=float(tol))


def horizontal_slice(robot: Delta, z: float, branch: BranchLike = "out",
                     extent: Optional[Sequence[Sequence[float]]] = None, n: Union[int, Sequence[int]] = 201,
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


def vertical_slice(robot: Delta, azimuth: float = 0.0, branch: BranchLike = "out",
                   extent: Optional[Sequence[Sequence[float]]] = None, n: Union[int, Sequence[int]] = 201,
                   offset: float = 0.0, tol: float = DEFAULT_TOLERANCE) -> Slice:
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
# the boundary of a slice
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
