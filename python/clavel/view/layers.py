"""The view's switchable layers, as plain arrays (no viser here): the workspace boundary as a
triangle surface (:func:`workspace_surface`), a horizontal slice coloured by conditioning with
its singular loci (:func:`slice_layer`), and the inscribed cylinder and box as meshes and edges
(:func:`cylinder_mesh`, :func:`box_edges`).

The boundary surface is extracted from a grid of reachability tests by surface nets: every grid
edge whose ends differ in reachability is bisected to the boundary (all at once, to a
thousandth of a cell); each grid cell the boundary crosses gets one vertex, the mean of its
edges' crossings; each crossed edge gives a quad joining the four cells around it, turned so
that its normal points out of the workspace. The vertices lie within about a cell of the true
boundary (on it where the boundary is flat at the cell's scale); features thinner than a cell
can be missed. The face p_z = 0 of the side below the base closes the surface (bisection on
"reachable and p_z <= 0"); the vertices of the cells that the plane p_z = 0 crosses are put on
it, so that this face is flat and its edge, the rim (:attr:`Surface.rim`), a closed line in the
plane instead of a ragged band a cell high.

>>> import clavel
>>> s = workspace_surface(clavel.default_robot(), cells=24)
>>> s.vertices.shape[1], s.faces.shape[1], bool(s.faces.max() < len(s.vertices))
(3, 3, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
from numpy.typing import NDArray

from .. import analysis as an
from ..robot import ArrayLike, BranchLike, Delta, branch_index
from .style import condition_rgba

__all__ = ["Surface", "SliceLayer", "workspace_surface", "slice_layer", "cylinder_mesh", "box_edges"]


@dataclass(frozen=True)
class Surface:
    """A triangle mesh, m: ``vertices`` (n, 3) float32, ``faces`` (m, 3) uint32 (outward
    normals by the right-hand rule); ``cell`` the grid spacing it was extracted at (m);
    ``rim`` (k, 2, 3) float32, m: the segments where the flat face in the base plane meets the
    rest of the surface (none for ``side="both"``)."""

    vertices: NDArray[np.float32]
    faces: NDArray[np.uint32]
    cell: float
    rim: NDArray[np.float32] = field(default_factory=lambda: np.zeros((0, 2, 3), np.float32))


#: A test of points (..., 3): True where inside.
_Inside = Callable[[NDArray[np.float64]], NDArray[np.bool_]]


def _inside_fn(robot: Delta, branch: int, side: str) -> _Inside:
    def inside(q: NDArray[np.float64]) -> NDArray[np.bool_]:
        q = np.asarray(q, float)
        flat = q.reshape(-1, 3)
        if len(flat) == 0:
            return np.zeros(q.shape[:-1], bool)
        _, st = robot.ik(flat, branch, return_status=True)
        ok = st == 0
        if side == "below":
            ok &= flat[:, 2] <= 0.0
        elif side == "above":
            ok &= flat[:, 2] >= 0.0
        inside_q: NDArray[np.bool_] = ok.reshape(q.shape[:-1])
        return inside_q
    return inside


def _bisect(inside: _Inside, a: NDArray[np.float64], b: NDArray[np.float64], steps: int) -> NDArray[np.float64]:
    """Points between a (inside) and b (outside), (k, 3): ``steps`` halvings, the inside end."""
    a, b = a.copy(), b.copy()
    for _ in range(steps):
        m = 0.5 * (a + b)
        ok = inside(m)
        a[ok] = m[ok]
        b[~ok] = m[~ok]
    return a


def workspace_surface(robot: Delta, cells: int = 48, branch: BranchLike = "out", side: str = "below") -> Surface:
    """The boundary of the workspace (the positions reachable on ``branch``, on ``side`` of the
    base plane: "below", "above" or "both") as a triangle mesh, by surface nets on a grid of
    cubic cells, ``cells`` along the longest edge of :func:`clavel.analysis.bounding_box`
    (module docs: how, and how accurate)."""
    if side not in ("below", "above", "both"):
        raise ValueError(f"side must be 'below', 'above' or 'both', got {side!r}")
    k = branch_index(branch)
    lo, hi = an.bounding_box(robot, side)
    h = float(np.max(hi - lo)) / int(cells)
    # One node beyond the box on every side: the grid's outer layer is outside the workspace.
    axes = [np.arange(lo[j] - h, hi[j] + 1.5 * h, h) for j in range(3)]
    inside = _inside_fn(robot, k, side)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    occ = inside(grid)
    occ[0, :, :] = occ[-1, :, :] = occ[:, 0, :] = occ[:, -1, :] = occ[:, :, 0] = occ[:, :, -1] = False
    shape = np.array(occ.shape)
    cshape = shape - 1  # cells
    vsum = np.zeros(tuple(cshape) + (3,))
    vcount = np.zeros(tuple(cshape))
    quads = []
    for ax in range(3):
        sl0 = [slice(None)] * 3
        sl1 = [slice(None)] * 3
        sl0[ax] = slice(0, -1)
        sl1[ax] = slice(1, None)
        a, b = occ[tuple(sl0)], occ[tuple(sl1)]
        idx = np.argwhere(a != b)  # edge from node idx to idx + e_ax
        if len(idx) == 0:
            continue
        n0 = idx
        n1 = idx.copy()
        n1[:, ax] += 1
        p0 = grid[tuple(n0.T)]
        p1 = grid[tuple(n1.T)]
        first_in = occ[tuple(n0.T)]
        pin = np.where(first_in[:, None], p0, p1)
        pout = np.where(first_in[:, None], p1, p0)
        cross = _bisect(inside, pin, pout, 10)
        # The four cells around the edge: offsets 0 or -1 along the two other axes, in the order
        # that circles the edge's axis counter-clockwise.
        o1, o2 = (ax + 1) % 3, (ax + 2) % 3
        ring = [(-1, -1), (0, -1), (0, 0), (-1, 0)]
        cells_idx = []
        for d1, d2 in ring:
            c = idx.copy()
            c[:, o1] += d1
            c[:, o2] += d2
            cells_idx.append(c)
            np.add.at(vsum, tuple(c.T), cross)
            np.add.at(vcount, tuple(c.T), 1.0)
        q = np.stack([np.ravel_multi_index(tuple(c.T), tuple(cshape)) for c in cells_idx], axis=1)
        # Outward normal along +ax when the edge's lower end is inside; otherwise reverse.
        q = np.where(first_in[:, None], q, q[:, ::-1])
        quads.append(q)
    if not quads:
        return Surface(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32), h)
    all_quads = np.concatenate(quads)
    used = np.flatnonzero(vcount.ravel() > 0)
    remap = np.full(vcount.size, -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    verts = vsum.reshape(-1, 3)[used] / vcount.ravel()[used, None]
    q = remap[all_quads]
    rim = np.zeros((0, 2, 3), np.float32)
    on_plane = np.zeros(len(verts), bool)
    if side != "both":
        # The cells the base plane crosses: their vertices onto it (the flat face and its rim).
        kz = np.unravel_index(used, tuple(cshape))[2]
        z0, z1 = axes[2][kz], axes[2][kz + 1]
        on_plane = (z0 <= 0.0) & (0.0 < z1)
        verts[on_plane, 2] = 0.0
    # Each quad split along its shorter diagonal: a quad of surface nets is seldom flat, and split
    # along the longer one its two triangles can face opposite ways (one of them culled).
    d02 = np.linalg.norm(verts[q[:, 0]] - verts[q[:, 2]], axis=1)
    d13 = np.linalg.norm(verts[q[:, 1]] - verts[q[:, 3]], axis=1)
    short02 = (d02 <= d13)[:, None]
    tris = np.concatenate([np.where(short02, q[:, [0, 1, 2]], q[:, [0, 1, 3]]),
                           np.where(short02, q[:, [0, 2, 3]], q[:, [1, 2, 3]])])
    if side != "both":
        rim = _rim(verts, tris, on_plane)
    return Surface(vertices=verts.astype(np.float32), faces=tris.astype(np.uint32), cell=h, rim=rim)


def _rim(verts: NDArray[np.float64], tris: NDArray[np.int64], on_plane: NDArray[np.bool_]) -> NDArray[np.float32]:
    """The edges where the triangles with every vertex on the plane (the flat face) meet the
    other triangles: each edge of the flat face's triangles that no second of them shares."""
    flat = tris[on_plane[tris].all(axis=1)]
    if not len(flat):
        return np.zeros((0, 2, 3), np.float32)
    edges = np.sort(np.concatenate([flat[:, [0, 1]], flat[:, [1, 2]], flat[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = uniq[counts == 1]
    _smooth_loops(verts, boundary)
    segments: NDArray[np.float32] = verts[boundary].astype(np.float32)
    return segments


def _smooth_loops(verts: NDArray[np.float64], edges: NDArray[np.int64], passes: int = 4) -> None:
    """Smooths the rim in its plane, in place: each vertex with exactly two rim neighbours
    moves half way toward their mean (x and y only; ``passes`` times, by less than a cell in
    all), which takes out the grid's staircase."""
    if not len(edges):
        return
    starts = np.concatenate([edges[:, 0], edges[:, 1]])
    others = np.concatenate([edges[:, 1], edges[:, 0]])
    order = np.argsort(starts, kind="stable")
    starts, others = starts[order], others[order]
    ids, first, degree = np.unique(starts, return_index=True, return_counts=True)
    two = degree == 2
    chain, n1, n2 = ids[two], others[first[two]], others[first[two] + 1]
    for _ in range(passes):
        mean = 0.5 * (verts[n1, :2] + verts[n2, :2])
        verts[chain, :2] += 0.5 * (mean - verts[chain, :2])


@dataclass(frozen=True)
class SliceLayer:
    """A horizontal slice for the view: ``z`` (m); ``image`` (nv, nu, 4) uint8 RGBA, row 0 at the
    largest y (the shared conditioning colours, transparent where unreachable); ``centre`` (3,)
    and ``size`` (width along x, height along y), m; ``type1`` and ``type2`` (k, 3) m, the points
    of the singular loci on it (:func:`clavel.analysis.inverse_locus`, :func:`direct_locus`);
    ``slice``: the :class:`clavel.analysis.Slice` itself."""

    z: float
    image: NDArray[np.uint8]
    centre: NDArray[np.float64]
    size: tuple[float, float]
    type1: NDArray[np.float64]
    type2: NDArray[np.float64]
    slice: an.Slice


def slice_layer(robot: Delta, z: float, n: int = 121, branch: BranchLike = "out", alpha: float = 0.9,
                extent: Optional[tuple[tuple[float, float], tuple[float, float]]] = None) -> SliceLayer:
    """The horizontal slice p_z = ``z`` (m) on ``branch`` with ``n`` x ``n`` nodes over the
    workspace's x, y extent (or ``extent`` ((x0, x1), (y0, y1))), coloured by the condition
    number of J on the shared scale (:mod:`clavel.view.style`), and its singular loci."""
    if extent is None:
        lo, hi = an.bounding_box(robot, "both")
        extent = ((float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1])))
    sl = an.horizontal_slice(robot, float(z), branch=branch, extent=extent, n=n)
    rgba = condition_rgba(np.where(sl.reachable, sl.condition, np.nan), alpha=alpha)[::-1]
    du, dv = sl.step
    (x0, x1), (y0, y1) = extent
    inv = an.inverse_locus(robot, sl)
    dirl = an.direct_locus(robot, sl)
    return SliceLayer(z=float(z), image=np.ascontiguousarray(rgba),
                      centre=np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1), float(z)]),
                      size=(float(x1 - x0 + du), float(y1 - y0 + dv)), type1=inv.points, type2=dirl.points, slice=sl)


def cylinder_mesh(radius: float, z_min: float, z_max: float,
                  sides: int = 64) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """An upright closed cylinder about the z axis: (vertices, faces), m."""
    ang = 2 * np.pi * np.arange(sides) / sides
    ring = np.stack([radius * np.cos(ang), radius * np.sin(ang)], -1)
    bottom = np.column_stack([ring, np.full(sides, z_min)])
    top = np.column_stack([ring, np.full(sides, z_max)])
    verts = np.vstack([bottom, top, [[0, 0, z_min], [0, 0, z_max]]])
    k = np.arange(sides)
    k1 = (k + 1) % sides
    side = np.concatenate([np.stack([k, k1, sides + k1], -1), np.stack([k, sides + k1, sides + k], -1)])
    caps = np.concatenate([np.stack([np.full(sides, 2 * sides), k1, k], -1),
                           np.stack([np.full(sides, 2 * sides + 1), sides + k, sides + k1], -1)])
    return verts.astype(np.float32), np.concatenate([side, caps]).astype(np.uint32)


def cylinder_edges(radius: float, z_min: float, z_max: float, sides: int = 64) -> NDArray[np.float64]:
    """The cylinder's two rims and four vertical lines, as segments (k, 2, 3), m."""
    ang = 2 * np.pi * np.arange(sides + 1) / sides
    segs = []
    for z in (z_min, z_max):
        pts = np.column_stack([radius * np.cos(ang), radius * np.sin(ang), np.full(sides + 1, z)])
        segs.append(np.stack([pts[:-1], pts[1:]], 1))
    for a in np.arange(4) * math.pi / 2:
        c, s = radius * math.cos(a), radius * math.sin(a)
        segs.append(np.array([[[c, s, z_min], [c, s, z_max]]]))
    return np.concatenate(segs)


def box_edges(half_widths: ArrayLike, z_min: float, z_max: float) -> NDArray[np.float64]:
    """The 12 edges of the box |x| <= hx, |y| <= hy, z_min <= z <= z_max, (12, 2, 3), m."""
    hx, hy = (float(v) for v in np.asarray(half_widths).reshape(-1)[:2])
    c = np.array([[sx * hx, sy * hy, z] for z in (z_min, z_max) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    edges = [(i, (i + 1) % 4) for i in range(4)] + [(4 + i, 4 + (i + 1) % 4) for i in range(4)] + [(i, i + 4) for i in range(4)]
    return np.array([[c[i], c[j]] for i, j in edges])


def box_mesh(half_widths: ArrayLike, z_min: float, z_max: float) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """The box as a closed triangle mesh: (vertices (8, 3), faces (12, 3)), m."""
    hx, hy = (float(v) for v in np.asarray(half_widths).reshape(-1)[:2])
    v = np.array([[sx * hx, sy * hy, z] for z in (z_min, z_max) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    f = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7],
         [2, 7, 6], [3, 0, 4], [3, 4, 7]]
    return v.astype(np.float32), np.array(f, dtype=np.uint32)
