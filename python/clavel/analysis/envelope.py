"""The certified envelope (:func:`envelope`, an :class:`Envelope`): the region around the home
pose that is *proven* reachable, within the joint limits, away from singularities of both types
(singularity measure >= ``measure_min``) and within a condition bound, as a table a controller
queries in O(1): per height slab and direction sector, at most two radial pieces
[rin, rout]. :meth:`Envelope.contains`, :meth:`Envelope.clip` (the last certified point of a
straight move) and :meth:`Envelope.radius` (the largest disc about the axis at a height) read the
table only; :meth:`Envelope.cylinder` and :meth:`Envelope.box` are the largest upright cylinder
and centred box inside it (the certified firmware limits).

How it is proven (docs/ANALYSIS.md, "Certified regions"): each cell's column is covered by
blocks, each refined as an octree whose leaves are proven by interval arithmetic with outward
rounding (the core's ``certify`` and ``envelope`` modules); a leaf's bounds (the leg measure, the
condition bound and its two witnesses) form :class:`Certificate`, which a second, independent
checker re-verifies (tests/analysis/certificate_check.py). Conservative by construction: what
cannot be decided is outside.
"""

from __future__ import annotations

import collections
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Union

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..errors import InputError
from ..robot import BranchLike, Delta, branch_index, branch_name
from ._common import F64, _check_side, _integer, _positive, home_position
from .workspace import bounding_box

__all__ = ["Envelope", "Certificate", "envelope", "MEASURE_MIN", "CONDITION_MAX", "diamond", "sector_rays"]

#: The default least singularity measure of a certified pose (docs/ANALYSIS.md).
MEASURE_MIN: float = float(_core.DEFAULT_MEASURE_MIN)
#: The default condition bound of the certified regions and firmware limits.
CONDITION_MAX: float = 5.0
#: A condition bound that binds nowhere useful: ``condition_max=None`` certifies the
#: singularity measure alone, with this bound.
_NO_CONDITION_BOUND = 1e12
PIECES: int = int(_core.ENVELOPE_PIECES)
_U8 = NDArray[np.uint8]


def diamond(x: F64, y: F64) -> F64:
    """The diamond angle of directions (x, y) (any shape), in [0, 4): 0 along +x, 1 along +y, 2
    along -x, 3 along -y, y / (x + y) in the first quadrant; a monotone stand-in for the polar
    angle that the table's sectors are uniform in."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(y >= 0,
                     np.where(x > 0, y / (x + y), np.where(y > 0, 1 + (-x) / (y - x), np.where(x < 0, 2.0, 0.0))),
                     np.where(x < 0, 2 + (-y) / (-x - y), 3 + x / (x - y)))
    out: F64 = d
    return out


def sector_rays(sectors: int) -> F64:
    """The unit directions (sectors + 1, 2) of the sectors' edge rays, in the base frame: the
    point (1 - f, f) of the unit diamond's first side, turned by q quarter turns, for the diamond
    angle q + f."""
    d = (4.0 * np.arange(sectors + 1) / sectors) % 4.0
    q = np.floor(d)
    f = d - q
    first = np.stack([1 - f, f], -1)
    turn = np.array([[[1, 0], [0, 1]], [[0, -1], [1, 0]], [[-1, 0], [0, -1]], [[0, 1], [-1, 0]]], float)
    v = np.einsum("nij,nj->ni", turn[q.astype(int)], first)
    rays: F64 = v / np.hypot(v[:, 0], v[:, 1])[:, None]
    return rays


@dataclass(frozen=True)
class Certificate:
    """The proof of an :class:`Envelope`: its leaves, one row each (N leaves).

    ``slab``, ``sector`` (N,): the leaf's column; ``blocks`` (N, 3): the column's blocks (radius
    over [0, ``rho_max``], diamond angle, height); ``block`` (N, 3): the leaf's block; ``level``
    (N,), ``path`` (N,): its octree level and path in the block (3 bits per level, level 1
    lowest; child bit 0 radius, bit 1 angle, bit 2 height: the upper half when set). What was
    proven over the leaf's padded bounding box: every leg's measure >= ``leg_measure`` (N,)
    (and sigma_min(J_p) >= ``measure_min``), and the condition number <= ``condition`` (N,) =
    sqrt(``t_upper`` / ``t``), with N - t D^2 and t_upper D^2 - N positive definite.
    """

    slab: NDArray[np.uint32]
    sector: NDArray[np.uint32]
    blocks: NDArray[np.uint16]
    block: NDArray[np.uint16]
    level: NDArray[np.uint8]
    path: NDArray[np.uint64]
    leg_measure: F64
    condition: F64
    t: F64
    t_upper: F64

    def __len__(self) -> int:
        return len(self.slab)

    def take(self, keep: NDArray[np.bool_]) -> "Certificate":
        """The leaves where ``keep`` (N,) is true."""
        return Certificate(**{k: getattr(self, k)[keep] for k in self.__dataclass_fields__})

    def volume(self, env: "Envelope") -> float:
        """The leaves' total volume, m^3 (their cells, before padding; they do not overlap)."""
        rho, d, z = self.cells(env)

        def angle(dd: F64) -> F64:
            q = np.floor(dd)
            f = dd - q
            out: F64 = q * (math.pi / 2) + np.arctan2(f, 1 - f)
            return out

        return float(((rho[:, 1] ** 2 - rho[:, 0] ** 2) / 2 * (angle(d[:, 1]) - angle(d[:, 0]))
                      * (z[:, 1] - z[:, 0])).sum())

    def cells(self, env: "Envelope") -> tuple[F64, F64, F64]:
        """Each leaf's radius, diamond-angle and height ranges (N, 2) each, before padding."""
        z0 = env.z0 + env.dz * self.slab.astype(float)
        d0 = 4.0 * self.sector.astype(float) / env.sectors
        col = [np.stack([np.zeros(len(self)), np.full(len(self), env.rho_max)], -1),
               np.stack([d0, d0 + 4.0 / env.sectors], -1), np.stack([z0, z0 + env.dz], -1)]
        out = []
        for k in range(3):
            n = self.blocks[:, k].astype(float)
            i = self.block[:, k].astype(float)
            lo, hi = col[k][:, 0], col[k][:, 1]
            w = (hi - lo) / n
            a = np.where(i == 0, lo, lo + w * i)
            b = np.where(i + 1 == n, hi, lo + w * (i + 1))
            for lvl in range(int(self.level.max(initial=0))):
                active = self.level > lvl
                bit = ((self.path >> np.uint64(3 * lvl)) >> np.uint64(k)) & np.uint64(1)
                m = 0.5 * a + 0.5 * b
                upper = active & (bit == 1)
                lower = active & (bit == 0)
                a = np.where(upper, m, a)
                b = np.where(lower, m, b)
            out.append(np.stack([a, b], -1))
        return out[0], out[1], out[2]


@dataclass(frozen=True)
class Envelope:
    """The certified envelope of a robot (:func:`envelope`).

    The table: ``slabs`` slabs of height ``dz`` from ``z0`` (m, base frame), ``sectors``
    sectors of the diamond angle (:func:`diamond`); ``rin``, ``rout`` (slabs, sectors, 2): the
    radial pieces of each cell, m (an unused piece has rin > rout). A point is inside when its
    slab and sector's cell has a piece holding its polar radius (with a relative margin of
    1e-12). ``condition_max``, ``measure_min``, ``branch``, ``side``: what was certified;
    ``home`` (3,): the pose the region is connected to; ``rho_max``: the columns' radial reach;
    ``max_level``: the octrees' depth; ``certificate``: the proof.
    """

    z0: float
    dz: float
    slabs: int
    sectors: int
    rin: F64
    rout: F64
    condition_max: float
    measure_min: float
    branch: int
    side: str
    home: F64
    rho_max: float
    max_level: int
    certificate: Certificate = field(repr=False)
    #: The volume of every cell proven (m^3), kept in the table or not (NaN when unknown): what
    #: the table keeps of the certified region is ``volume / certified_volume``.
    certified_volume: float = math.nan

    # -- queries -------------------------------------------------------------------------------
    def _args(self) -> tuple[float, float, int, int, F64, F64]:
        return (self.z0, self.dz, self.slabs, self.sectors, np.ascontiguousarray(self.rin.ravel()),
                np.ascontiguousarray(self.rout.ravel()))

    def contains(self, p: Any) -> Union[bool, NDArray[np.bool_]]:
        """Whether ``p`` (3,) or (..., 3), m, base frame, is in the envelope: a bool, or a bool
        array of shape (...). Non-finite points are outside."""
        a = _points("p", p)
        flat = np.ascontiguousarray(a.reshape(-1, 3).ravel())
        inside = _core.envelope_contains(*self._args(), flat).astype(bool)
        if a.ndim == 1:
            return bool(inside[0])
        out: NDArray[np.bool_] = inside.reshape(a.shape[:-1])
        return out

    def clip(self, p0: Any, p1: Any) -> F64:
        """The last certified point of each straight move from ``p0`` to ``p1`` ((3,) or (..., 3),
        m): ``p1`` where the whole move is in the envelope, else the point where it first leaves
        it (backed off by ~1e-10 of the move so that :meth:`contains` holds for it); NaN where
        ``p0`` is not in the envelope. Exact: the move is intersected with each cell's circles
        and edges it crosses."""
        a, b = _points("p0", p0), _points("p1", p1)
        a, b = np.broadcast_arrays(a, b)
        out = _core.envelope_clip(*self._args(), np.ascontiguousarray(a.reshape(-1, 3).ravel()),
                                  np.ascontiguousarray(b.reshape(-1, 3).ravel()))
        res: F64 = out.reshape(a.shape)
        return res

    def radius(self, z: Any) -> Union[float, F64]:
        """The largest radius (m) of a disc about the z axis at height ``z`` (m) inside the
        envelope: 0 where the axis is not inside, NaN outside the slabs. A float for a float."""
        zz = np.asarray(z, dtype=float)
        out = _core.envelope_radius(*self._args(), np.ascontiguousarray(zz.ravel()))
        return float(out[0]) if zz.ndim == 0 else out.reshape(zz.shape)

    @property
    def slab_radii(self) -> F64:
        """The largest disc radius of each slab (slabs,), m (:meth:`radius` per slab)."""
        z = self.z0 + (np.arange(self.slabs) + 0.5) * self.dz
        r: F64 = np.asarray(self.radius(z), float)
        return r

    @property
    def sector_angles(self) -> F64:
        """The polar angle (rad) each sector spans (sectors,)."""
        rays = sector_rays(self.sectors)
        ang = np.unwrap(np.arctan2(rays[:, 1], rays[:, 0]))
        out: F64 = np.diff(ang)
        return out

    @property
    def volume(self) -> float:
        """The envelope's volume, m^3 (exact for its table)."""
        ok = self.rout > self.rin
        area = (np.where(ok, self.rout, 0.0) ** 2 - np.where(ok, self.rin, 0.0) ** 2).sum(axis=2)
        area = area * 0.5 * self.sector_angles[None, :]
        return float(area.sum() * self.dz)

    @property
    def z_range(self) -> tuple[float, float]:
        """The heights (m) of the lowest and highest slab holding any cell."""
        used = np.flatnonzero((self.rout > self.rin).any(axis=(1, 2)))
        if len(used) == 0:
            return (math.nan, math.nan)
        return (self.z0 + used[0] * self.dz, self.z0 + (used[-1] + 1) * self.dz)

    # -- the firmware shapes ------------------------------------------------------------------
    def cylinder(self, z_min: Optional[float] = None) -> "CertifiedCylinder":
        """The largest upright cylinder about the z axis inside the envelope (by volume), its
        bottom at or above ``z_min`` (m) if given: a run of whole slabs, the radius the smallest
        slab radius of the run, shrunk by 1e-9 relative inside the slabs' ends."""
        r = self.slab_radii
        best = (0.0, 0, -1, 0.0)
        first = 0
        if z_min is not None:
            first = max(0, int(math.ceil((z_min - self.z0) / self.dz - 1e-9)))
        for a in range(first, self.slabs):
            m = math.inf
            for b in range(a, self.slabs):
                m = min(m, float(r[b]))
                if m <= 0:
                    break
                vol = math.pi * m * m * (b - a + 1) * self.dz
                if vol > best[0]:
                    best = (vol, a, b, m)
        vol, a, b, m = best
        if b < a:
            return CertifiedCylinder(0.0, math.nan, math.nan, 0.0, self)
        shrink = 1e-9 * self.dz
        z_lo, z_hi = self.z0 + a * self.dz + shrink, self.z0 + (b + 1) * self.dz - shrink
        m *= 1 - 1e-9  # inside the table's radii by more than rounding
        return CertifiedCylinder(m, z_lo, z_hi, math.pi * m * m * (z_hi - z_lo), self)

    def cylinder_on(self, z_bed: float) -> "CertifiedCylinder":
        """The largest upright cylinder about the z axis inside the envelope standing on the plane
        z = ``z_bed`` (m, base frame; a printer's bed): its bottom at ``z_bed``, its top at a slab's
        end (shrunk by 1e-9 of a slab), its radius the smallest disc radius from the bed up to the
        top. Empty (radius 0, NaN ends) when the bed's slab holds no disc about the axis."""
        k = int(math.floor((z_bed - self.z0) / self.dz))
        if not (0 <= k < self.slabs):
            return CertifiedCylinder(0.0, math.nan, math.nan, 0.0, self)
        r = self.slab_radii
        best = (0.0, -1, 0.0)
        m = math.inf
        for b in range(k, self.slabs):
            m = min(m, float(r[b]))
            if m <= 0:
                break
            vol = math.pi * m * m * (self.z0 + (b + 1) * self.dz - z_bed)
            if vol > best[0]:
                best = (vol, b, m)
        vol, b, m = best
        if b < k:
            return CertifiedCylinder(0.0, math.nan, math.nan, 0.0, self)
        z_hi = self.z0 + (b + 1) * self.dz - 1e-9 * self.dz
        m *= 1 - 1e-9  # inside the table's radii by more than rounding
        return CertifiedCylinder(m, float(z_bed), z_hi, math.pi * m * m * (z_hi - z_bed), self)

    def box(self, square: bool = False, aspects: int = 49) -> "CertifiedBox":
        """The largest axis-aligned box [-hx, hx] x [-hy, hy] x [z_min, z_max] centred on the z
        axis inside the envelope (by volume): for each of ``aspects`` ratios hy / hx in [1/4, 4]
        (1 with ``square``) the rectangle's largest scale in each slab (the smallest over the
        sectors of rout over the rectangle's largest radius in the sector's wedge), then the best
        run of slabs as for :meth:`cylinder`."""
        rays = sector_rays(self.sectors)
        ang = np.unwrap(np.arctan2(rays[:, 1], rays[:, 0]))
        axis_ok = (self.rin <= 0) & (self.rout > self.rin)
        rout0 = np.where(axis_ok, self.rout, 0.0).max(axis=2) * (1 - 1e-9)  # (slabs, sectors)
        ratios = [1.0] if square else list(np.exp(np.linspace(math.log(0.25), math.log(4.0), aspects)))
        best: tuple[float, float, float, int, int] = (0.0, 0.0, 0.0, 0, -1)
        for alpha in ratios:
            # The unit rectangle (1, alpha): its largest radius over each wedge [ang_j, ang_j+1].
            corner = math.atan2(alpha, 1.0)
            cands = [ang[:-1], ang[1:]]
            reach = np.maximum(_rect_radius(ang[:-1], alpha), _rect_radius(ang[1:], alpha))
            for c in (corner, math.pi - corner, math.pi + corner, 2 * math.pi - corner):
                for shift in (-2 * math.pi, 0.0, 2 * math.pi):
                    cc = c + shift
                    inside = (cc >= cands[0]) & (cc <= cands[1])
                    reach = np.where(inside, np.maximum(reach, math.hypot(1.0, alpha)), reach)
            scale = (rout0 / reach[None, :]).min(axis=1)  # (slabs,)
            for a in range(self.slabs):
                m = math.inf
                for b in range(a, self.slabs):
                    m = min(m, float(scale[b]))
                    if m <= 0:
                        break
                    vol = 4 * alpha * m * m * (b - a + 1) * self.dz
                    if vol > best[0]:
                        best = (vol, m, m * alpha, a, b)
        vol, hx, hy, a, b = best
        hx, hy = hx * (1 - 1e-9), hy * (1 - 1e-9)
        if b < a:
            return CertifiedBox(np.array([0.0, 0.0]), math.nan, math.nan, 0.0, square, self)
        shrink = 1e-9 * self.dz
        z_lo, z_hi = self.z0 + a * self.dz + shrink, self.z0 + (b + 1) * self.dz - shrink
        return CertifiedBox(np.array([hx, hy]), z_lo, z_hi, 4 * hx * hy * (z_hi - z_lo), square, self)

    # -- files ----------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The table as plain data (the ``--envelope`` JSON file; docs/ANALYSIS.md)."""
        def clean(a: F64) -> list[Any]:
            return [[None if not np.isfinite(v) else float(v) for v in cell] for cell in a]
        return {
            "format": "clavel-envelope", "version": 1, "units": "m",
            "frame": "base (z up, base plane at z = 0)",
            "condition_max": self.condition_max, "measure_min": self.measure_min,
            "branch": branch_name(self.branch), "side": self.side,
            "z0": self.z0, "dz": self.dz, "slabs": self.slabs, "sectors": self.sectors,
            "sector_angle": "diamond", "pieces": PIECES,
            "home": [float(v) for v in self.home], "volume": self.volume,
            "slab_radius": [float(v) for v in self.slab_radii],
            "rin": [clean(self.rin[k]) for k in range(self.slabs)],
            "rout": [clean(self.rout[k]) for k in range(self.slabs)],
        }

    def write(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the table: ``.json`` (:meth:`to_dict`) or ``.csv`` (one row per cell and piece:
        slab, sector, z_lo, z_hi, d_lo, d_hi, rin, rout, m; empty pieces left out)."""
        p = os.fspath(path)
        if p.lower().endswith(".csv"):
            rows = ["# clavel certified envelope: base frame, m; sectors by diamond angle d in [0, 4) "
                    f"(docs/ANALYSIS.md); condition_max {self.condition_max:g}, measure_min {self.measure_min:g}",
                    "slab,sector,z_lo,z_hi,d_lo,d_hi,rin,rout"]
            for k in range(self.slabs):
                for j in range(self.sectors):
                    for q in range(PIECES):
                        if self.rout[k, j, q] > self.rin[k, j, q]:
                            rows.append(f"{k},{j},{self.z0 + k * self.dz!r},{self.z0 + (k + 1) * self.dz!r},"
                                        f"{4 * j / self.sectors!r},{4 * (j + 1) / self.sectors!r},"
                                        f"{float(self.rin[k, j, q])!r},{float(self.rout[k, j, q])!r}")
            text = "\n".join(rows) + "\n"
        else:
            text = json.dumps(self.to_dict(), indent=1) + "\n"
        with open(p, "w", encoding="utf-8") as f:
            f.write(text)

    def save_certificate(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the table and its certificate as a NumPy ``.npz`` file (:func:`load_certificate`)."""
        c = self.certificate
        np.savez_compressed(os.fspath(path), z0=self.z0, dz=self.dz, slabs=self.slabs, sectors=self.sectors,
                            rin=self.rin, rout=self.rout, condition_max=self.condition_max,
                            measure_min=self.measure_min, branch=self.branch, side=self.side, home=self.home,
                            rho_max=self.rho_max, max_level=self.max_level,
                            **{f"leaf_{k}": getattr(c, k) for k in c.__dataclass_fields__})


def load_certificate(path: Union[str, "os.PathLike[str]"]) -> Envelope:
    """The envelope :meth:`Envelope.save_certificate` wrote."""
    with np.load(os.fspath(path)) as z:
        cert = Certificate(**{k: z[f"leaf_{k}"] for k in Certificate.__dataclass_fields__})
        return Envelope(float(z["z0"]), float(z["dz"]), int(z["slabs"]), int(z["sectors"]), z["rin"], z["rout"],
                        float(z["condition_max"]), float(z["measure_min"]), int(z["branch"]), str(z["side"]),
                        z["home"], float(z["rho_max"]), int(z["max_level"]), cert)


@dataclass(frozen=True)
class CertifiedCylinder:
    """An upright cylinder about the z axis inside an :class:`Envelope` (:meth:`Envelope.cylinder`):
    ``radius``, ``z_min``, ``z_max`` (m), ``volume`` (m^3); empty (radius 0, NaN ends) when the
    envelope holds no disc about the axis."""

    radius: float
    z_min: float
    z_max: float
    volume: float
    envelope: Envelope = field(repr=False)


@dataclass(frozen=True)
class CertifiedBox:
    """An axis-aligned box centred on the z axis inside an :class:`Envelope` (:meth:`Envelope.box`):
    ``half_widths`` (2,) (hx, hy), ``z_min``, ``z_max`` (m), ``volume`` (m^3)."""

    half_widths: F64
    z_min: float
    z_max: float
    volume: float
    square: bool
    envelope: Envelope = field(repr=False)


def _rect_radius(theta: F64, alpha: float) -> F64:
    """Distance from the centre to the unit rectangle (1, alpha)'s boundary along theta."""
    c, s = np.abs(np.cos(theta)), np.abs(np.sin(theta))
    with np.errstate(divide="ignore"):
        out: F64 = np.minimum(np.where(c > 0, 1.0 / c, np.inf), np.where(s > 0, alpha / s, np.inf))
    return out


def _points(name: str, p: Any) -> F64:
    try:
        a = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected numbers, shape (3,) or (..., 3)") from None
    if a.ndim == 0 or a.shape[-1] != 3:
        raise InputError(f"{name}: expected shape (3,) or (..., 3), got {a.shape}")
    return a


def _connected(rin: F64, rout: F64, start: Optional[tuple[int, int, int]]) -> NDArray[np.bool_]:
    """The pieces (slabs, sectors, 2) connected to ``start`` through shared faces: neighbouring
    sectors and slabs whose radial ranges overlap, and pieces holding the axis in one slab."""
    slabs, sectors, _ = rin.shape
    ok = rout > rin
    keep = np.zeros(rin.shape, bool)
    if start is None or not ok[start]:
        return keep
    seen = {start}
    queue = collections.deque([start])
    while queue:
        k, j, q = queue.popleft()
        lo, hi = rin[k, j, q], rout[k, j, q]
        nbrs = [(k, (j + 1) % sectors), (k, (j - 1) % sectors)]
        if k + 1 < slabs:
            nbrs.append((k + 1, j))
        if k > 0:
            nbrs.append((k - 1, j))
        cand = [(kk, jj, qq) for kk, jj in nbrs for qq in range(rin.shape[2])]
        if lo <= 0:
            cand += [(k, jj, qq) for jj in range(sectors) for qq in range(rin.shape[2])]
        for c in cand:
            if c in seen or not ok[c]:
                continue
            through_axis = lo <= 0 and c[0] == k and rin[c] <= 0
            if through_axis or max(rin[c], lo) <= min(rout[c], hi):
                seen.add(c)
                queue.append(c)
    for c in seen:
        keep[c] = True
    return keep


def envelope(robot: Delta, condition_max: Optional[float] = CONDITION_MAX, measure_min: float = MEASURE_MIN,
             branch: BranchLike = "out", side: str = "below", slabs: int = 48, sectors: int = 48,
             max_level: int = 2, progress: Optional[Callable[[int, int], None]] = None) -> Envelope:
    """The certified envelope of ``robot`` on ``branch``: the region connected to the home pose
    (halfway down the reachable stretch of the z axis) where every point is proven reachable,
    within the joint limits, with singularity measure >= ``measure_min`` and condition number of
    J = J_theta^-1 J_p <= ``condition_max`` (None: the measure alone). ``side``: "below" (the
    platform under the base) or "above".

    The table has ``slabs`` slabs over the workspace's height and ``sectors`` (a multiple of 4)
    direction sectors; each column is certified out to the workspace's radius with blocks about
    one slab high, each refined ``max_level`` times (octrees). Finer tables keep more of the
    region and cost more (docs/ANALYSIS.md gives the numbers). ``progress(done, total)`` is
    called after each wave of slabs.
    """
    _check_side(side)
    if side == "both":
        raise InputError('side: the envelope is of one side of the base plane: "below" or "above"')
    kappa = _NO_CONDITION_BOUND if condition_max is None else _positive("condition_max", condition_max)
    if kappa <= 1.0:
        raise InputError(f"condition_max: must be > 1 (the condition number is at least 1), got {kappa:g}")
    if not (0.0 < measure_min < 1.0):
        raise InputError(f"measure_min: must be in (0, 1), got {measure_min!r}")
    slabs = _integer("slabs", slabs, 1)
    sectors = _integer("sectors", sectors, 4)
    if sectors % 4:
        raise InputError(f"sectors: must be a multiple of 4, got {sectors}")
    if slabs * sectors > _core.MAX_ENVELOPE_CELLS:  # checked before anything is allocated
        raise InputError(f"slabs x sectors: {slabs} x {sectors} = {slabs * sectors} cells, at most "
                         f"{_core.MAX_ENVELOPE_CELLS} (clavel._core.MAX_ENVELOPE_CELLS)")
    max_level = _integer("max_level", max_level, 0)
    if max_level > 8:
        raise InputError(f"max_level: at most 8, got {max_level}")
    b = branch_index(branch)
    lo, hi = bounding_box(robot, side)
    z0, z1 = float(lo[2]), float(hi[2])
    rho_max = float(np.max(np.hypot([lo[0], hi[0], lo[0], hi[0]], [lo[1], lo[1], hi[1], hi[1]])))
    dz = (z1 - z0) / slabs
    raw = _core.envelope_build(robot._g, b, kappa, float(measure_min), z0, dz, slabs, sectors, rho_max, max_level,
                               progress)
    rin = raw["rin"].reshape(slabs, sectors, PIECES)
    rout = raw["rout"].reshape(slabs, sectors, PIECES)
    home = home_position(robot, b, side)
    start = None
    if np.all(np.isfinite(home)):
        k = int(math.floor((home[2] - z0) / dz))
        if 0 <= k < slabs:
            j = min(int(float(diamond(home[0], home[1])) * sectors / 4), sectors - 1)
            r = math.hypot(home[0], home[1])
            for q in range(PIECES):
                if rin[k, j, q] <= r <= rout[k, j, q]:
                    start = (k, j, q)
    if start is None:
        # The home pose is not certified: the largest piece's component instead.
        good = rout > rin
        size = np.where(good, np.where(good, rout, 0.0) ** 2 - np.where(good, rin, 0.0) ** 2, -1.0)
        if size.max() > 0:
            idx = np.unravel_index(int(np.argmax(size)), size.shape)
            start = (int(idx[0]), int(idx[1]), int(idx[2]))
    keep = _connected(rin, rout, start)
    rin = np.where(keep, rin, math.inf)
    rout = np.where(keep, rout, -math.inf)
    cert = Certificate(slab=raw["slab"], sector=raw["sector"], blocks=raw["blocks"].reshape(-1, 3),
                       block=raw["block"].reshape(-1, 3), level=raw["level"], path=raw["path"],
                       leg_measure=raw["leg_measure"], condition=raw["condition"], t=raw["t"],
                       t_upper=raw["t_upper"])
    env = Envelope(z0, dz, slabs, sectors, rin, rout, float(kappa), float(measure_min), b, side, home, rho_max,
                   max_level, cert)
    # Keep the leaves that meet a kept piece of their column.
    rho, _, _ = cert.cells(env)
    lo_p = rin[cert.slab, cert.sector]  # (N, 2)
    hi_p = rout[cert.slab, cert.sector]
    meets: NDArray[np.bool_] = np.asarray(((rho[:, 0:1] < hi_p) & (rho[:, 1:2] > lo_p)).any(axis=1))
    return Envelope(z0, dz, slabs, sectors, rin, rout, float(kappa), float(measure_min), b, side, home, rho_max,
                    max_level, cert.take(meets), cert.volume(env))
