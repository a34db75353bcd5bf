"""Geometric paths of the platform centre: lines, circular arcs, and sequences of them.

A path is parametrised by its arc length s (m), 0 <= s <= ``length``. :meth:`Path.evaluate`
gives, for samples s of shape (N,), the position p(s) (m), the unit tangent p'(s) and the
curvature vector p''(s) (1/m), each (N, 3), base frame. A :class:`Path` is a sequence of
segments; where two meet at an angle (a corner) a motion has to stop, so the time laws time each
smooth piece (:meth:`Path.pieces`) on its own. A segment may carry a speed cap (m/s), for G-code
feeds and CSV speeds.

The standard pick-and-place test cycle (:func:`pick_and_place`): up ``height``, across
``width``, down ``height`` and back, by default 25 / 305 / 25 mm, with optional rounded corners.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import ArrayLike

__all__ = ["Line", "Arc", "Clothoid", "Path", "pick_and_place", "polyline", "corner_blend", "blend_corners",
           "BLENDS", "CORNER_TOLERANCE"]

#: Two segments meet smoothly where their tangents differ by at most this angle (rad).
CORNER_TOLERANCE = 1e-6

#: p (m), p' and p'' (1/m) at N arc lengths, (N, 3) each.
PathSamples = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def _point(x: object, name: str) -> NDArray[np.float64]:
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be three numbers (m), got {x!r}") from None
    if a.shape != (3,) or not np.isfinite(a).all():
        raise InputError(f"{name} must be three finite numbers (m), got {x!r}")
    return a


def _speed(v: Optional[float], name: str = "speed") -> Optional[float]:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not (v > 0 and math.isfinite(v)):
        raise InputError(f"{name} must be a positive finite number (m/s), got {v!r}")
    return float(v)


class Segment:
    """A smooth piece of path, parametrised by arc length. Subclasses: :class:`Line`, :class:`Arc`."""

    length: float
    speed: Optional[float]

    def evaluate(self, s: NDArray[np.float64]) -> PathSamples:
        """p, p', p'' at arc lengths ``s`` (N,) from the segment's start: (N, 3) each."""
        raise NotImplementedError

    @property
    def start(self) -> NDArray[np.float64]:
        return self.evaluate(np.zeros(1))[0][0, :]

    @property
    def end(self) -> NDArray[np.float64]:
        return self.evaluate(np.array([self.length]))[0][0, :]

    def tangent(self, at_end: bool) -> NDArray[np.float64]:
        return self.evaluate(np.array([self.length if at_end else 0.0]))[1][0, :]


@dataclass(frozen=True)
class Line(Segment):
    """A straight line from ``start`` to ``end`` (m, (3,) each); ``speed`` an optional cap (m/s)."""

    p0: NDArray[np.float64]
    p1: NDArray[np.float64]
    speed: Optional[float] = None
    length: float = field(init=False)

    if TYPE_CHECKING:  # the constructor takes any three numbers; __post_init__ makes the arrays
        def __init__(self, p0: ArrayLike, p1: ArrayLike, speed: Optional[float] = None) -> None: ...

    def __post_init__(self) -> None:
        p0, p1 = _point(self.p0, "line start"), _point(self.p1, "line end")
        object.__setattr__(self, "p0", p0)
        object.__setattr__(self, "p1", p1)
        object.__setattr__(self, "speed", _speed(self.speed))
        length = float(np.linalg.norm(p1 - p0))
        if not length > 0:
            raise InputError(f"a line needs two distinct points, got {p0.tolist()} twice")
        object.__setattr__(self, "length", length)

    def evaluate(self, s: NDArray[np.float64]) -> PathSamples:
        s = np.asarray(s, dtype=float).reshape(-1)
        u = (self.p1 - self.p0) / self.length
        p = self.p0 + s[:, None] * u
        return p, np.broadcast_to(u, p.shape).copy(), np.zeros_like(p)


@dataclass(frozen=True)
class Arc(Segment):
    """A circular arc: ``center`` (m), the ``start`` point (m), the ``normal`` of its plane (the
    arc turns counter-clockwise about it, right-hand rule) and the turned ``angle`` (rad, > 0, up
    to a few turns). ``speed``: an optional cap (m/s)."""

    center: NDArray[np.float64]
    start_point: NDArray[np.float64]
    normal: NDArray[np.float64]
    angle: float
    speed: Optional[float] = None
    length: float = field(init=False)
    radius: float = field(init=False)

    if TYPE_CHECKING:  # the constructor takes any three numbers; __post_init__ makes the arrays
        def __init__(self, center: ArrayLike, start_point: ArrayLike, normal: ArrayLike, angle: float,
                     speed: Optional[float] = None) -> None: ...

    def __post_init__(self) -> None:
        c, p0 = _point(self.center, "arc center"), _point(self.start_point, "arc start")
        n = _point(self.normal, "arc normal")
        if not np.linalg.norm(n) > 0:
            raise InputError("the arc's normal must be non-zero")
        n = n / np.linalg.norm(n)
        r_vec = p0 - c
        radius = float(np.linalg.norm(r_vec))
        if not radius > 0:
            raise InputError("the arc's start point is its centre: the radius is zero")
        if abs(np.dot(r_vec, n)) > 1e-9 * radius:
            raise InputError("the arc's start point is not in the plane through its centre normal to its normal")
        angle = float(self.angle)
        if not (angle > 0 and math.isfinite(angle)):
            raise InputError(f"the arc's angle must be positive (rad), got {self.angle!r}")
        for name, value in (("center", c), ("start_point", p0), ("normal", n), ("angle", angle),
                            ("radius", radius), ("length", radius * angle), ("speed", _speed(self.speed))):
            object.__setattr__(self, name, value)

    def evaluate(self, s: NDArray[np.float64]) -> PathSamples:
        s = np.asarray(s, dtype=float).reshape(-1)
        e1 = (self.start_point - self.center) / self.radius
        e2 = np.cross(self.normal, e1)
        phi = s / self.radius
        c, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
        p = self.center + self.radius * (c * e1 + sn * e2)
        d1 = -sn * e1 + c * e2
        d2 = -(c * e1 + sn * e2) / self.radius
        return p, d1, d2

    @classmethod
    def through(cls, start: ArrayLike, end: ArrayLike, center: ArrayLike, normal: ArrayLike, *,
                full_turn_if_closed: bool = True,
                speed: Optional[float] = None) -> "Arc":
        """The arc from ``start`` to ``end`` about ``center``, counter-clockwise about ``normal``;
        ``start`` and ``end`` must be at the same distance from the centre (to 1e-6 relative)."""
        p0, p1, c, n = (_point(x, name) for x, name in ((start, "arc start"), (end, "arc end"),
                                                         (center, "arc center"), (normal, "arc normal")))
        n = n / np.linalg.norm(n)
        r0, r1 = p0 - c, p1 - c
        r0 -= np.dot(r0, n) * n
        r1 -= np.dot(r1, n) * n
        R0, R1 = np.linalg.norm(r0), np.linalg.norm(r1)
        if not R0 > 0:
            raise InputError("the arc's start point is its centre")
        if abs(R0 - R1) > 1e-6 * max(R0, R1):
            raise InputError(f"the arc's start and end are at different distances from its centre "
                             f"({R0:.9g} and {R1:.9g} m)")
        if abs(np.dot(p1 - p0, n)) > 1e-9 * R0:
            raise InputError("an arc with a change along its normal (a helix) is not supported")
        angle = math.atan2(np.dot(np.cross(r0, r1), n), np.dot(r0, r1)) % (2 * math.pi)
        if angle < 1e-12:
            if not full_turn_if_closed:
                raise InputError("the arc's start and end coincide")
            angle = 2 * math.pi
        return cls(c + np.dot(p0 - c, n) * n, p0, n, angle, speed)


@dataclass(frozen=True)
class Clothoid(Segment):
    """A piece of an Euler spiral (clothoid): its curvature grows linearly with the arc length.
    ``origin`` (m): its point of zero curvature, ``direction`` the unit tangent there, ``side``
    the direction it turns toward (made normal to ``direction``), ``scale`` A (m: at arc length
    sigma from the origin the curvature is sigma / A^2 and the tangent has turned sigma^2 / (2 A^2)
    rad), ``spiral`` the piece's length L (m). ``inward``: traversed from sigma = L back to the
    origin (the curvature falls to zero) instead of outward from it. ``speed``: an optional cap.

    With C and S the Fresnel integrals (``scipy.special.fresnel``: C(z) = int_0^z cos(pi u^2 / 2)
    du) and k = A sqrt(pi), the point at sigma is origin + k C(sigma / k) direction + k S(sigma /
    k) side: exact, so the piece is parametrised by its arc length like a line or an arc."""

    origin: NDArray[np.float64]
    direction: NDArray[np.float64]
    side: NDArray[np.float64]
    scale: float
    spiral: float
    inward: bool = False
    speed: Optional[float] = None
    length: float = field(init=False)

    if TYPE_CHECKING:  # the constructor takes any three numbers; __post_init__ makes the arrays
        def __init__(self, origin: ArrayLike, direction: ArrayLike, side: ArrayLike, scale: float, spiral: float,
                     inward: bool = False, speed: Optional[float] = None) -> None: ...

    def __post_init__(self) -> None:
        o = _point(self.origin, "clothoid origin")
        u, w = _point(self.direction, "clothoid direction"), _point(self.side, "clothoid side")
        if not np.linalg.norm(u) > 0:
            raise InputError("the clothoid's direction must be non-zero")
        u = u / np.linalg.norm(u)
        w = w - np.dot(w, u) * u
        if not np.linalg.norm(w) > 1e-12:
            raise InputError("the clothoid's side must not be parallel to its direction")
        w = w / np.linalg.norm(w)
        for name, size in (("scale", self.scale), ("spiral", self.spiral)):
            if isinstance(size, bool) or not (float(size) > 0 and math.isfinite(float(size))):
                raise InputError(f"the clothoid's {name} must be a positive length (m), got {size!r}")
        fields_: tuple[tuple[str, object], ...] = (
            ("origin", o), ("direction", u), ("side", w), ("scale", float(self.scale)), ("spiral", float(self.spiral)),
            ("length", float(self.spiral)), ("inward", bool(self.inward)), ("speed", _speed(self.speed)))
        for name, value in fields_:
            object.__setattr__(self, name, value)

    def _local(self, sigma: NDArray[np.float64]) -> PathSamples:
        from scipy.special import fresnel

        A = self.scale
        k = A * math.sqrt(math.pi)
        S, C = fresnel(sigma / k)
        phi = sigma ** 2 / (2 * A * A)
        c, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
        u, w = self.direction, self.side
        p = self.origin + (k * C)[:, None] * u + (k * S)[:, None] * w
        d1 = c * u + sn * w
        d2 = (sigma / (A * A))[:, None] * (-sn * u + c * w)
        return p, d1, d2

    def evaluate(self, s: NDArray[np.float64]) -> PathSamples:
        s = np.asarray(s, dtype=float).reshape(-1)
        if not self.inward:
            return self._local(s)
        p, d1, d2 = self._local(self.spiral - s)
        return p, -d1, d2   # reversed: the tangent flips, the curvature vector does not


#: The corner blends of :func:`corner_blend` and :func:`pick_and_place`.
BLENDS = ("arc", "clothoid")


def _unit_clothoid_end(turn: float) -> tuple[float, float]:
    """(X, Y) of the clothoid of scale 1 at the arc length where it has turned ``turn`` rad."""
    from scipy.special import fresnel

    sigma = math.sqrt(2 * turn)
    S, C = fresnel(sigma / math.sqrt(math.pi))
    return math.sqrt(math.pi) * float(C), math.sqrt(math.pi) * float(S)


def corner_blend(vertex: ArrayLike, d_in: ArrayLike, d_out: ArrayLike, tangent_length: float,
                 blend: str = "clothoid") -> list[Segment]:
    """The segments that round the corner at ``vertex`` (m) between a line arriving along ``d_in``
    and one leaving along ``d_out`` (directions), from the point ``tangent_length`` (m) before
    the vertex to the point as far after it.

    ``blend="arc"``: the circular arc tangent to both lines (radius T / tan(delta / 2), delta the
    turn): its curvature steps from 0 to 1 / r at both ends. ``blend="clothoid"``: two mirrored
    clothoids meeting on the bisector, each turning delta / 2: tangent, curvature continuous (0 at
    both ends, rising linearly to its largest, sqrt(delta) / A, in the middle), so a motion timed
    with a continuous path acceleration has no step in its acceleration or torque at the joins."""
    V = _point(vertex, "corner vertex")
    u0, u1 = _point(d_in, "corner direction in"), _point(d_out, "corner direction out")
    u0, u1 = u0 / np.linalg.norm(u0), u1 / np.linalg.norm(u1)
    T = float(tangent_length)
    if not (T > 0 and math.isfinite(T)):
        raise InputError(f"the blend's tangent length must be positive (m), got {tangent_length!r}")
    if blend not in BLENDS:
        raise InputError(f"blend must be one of {', '.join(BLENDS)}, got {blend!r}")
    axis = np.cross(u0, u1)
    turn = math.atan2(float(np.linalg.norm(axis)), float(np.dot(u0, u1)))
    if not 1e-9 < turn < math.pi - 1e-9:
        raise InputError(f"a corner blend needs a turn strictly between 0 and 180 degrees, got "
                         f"{math.degrees(turn):.6g}")
    n = axis / np.linalg.norm(axis)
    q0, q1 = V - T * u0, V + T * u1
    if blend == "arc":
        r = T / math.tan(turn / 2)
        centre = q0 + r * np.cross(n, u0)
        return [Arc.through(q0, q1, centre, n)]
    # Each half turns delta / 2 over L = A sqrt(delta). By symmetry the halves meet on the
    # bisector, where the tangent is normal to it: T = X + Y tan(delta / 2) in units of A.
    X, Y = _unit_clothoid_end(turn / 2)
    A = T / (X + Y * math.tan(turn / 2))
    L = A * math.sqrt(turn)
    return [Clothoid(q0, u0, np.cross(n, u0), A, L), Clothoid(q1, -u1, np.cross(n, u1), A, L, inward=True)]


class Path:
    """A sequence of segments (each starting where the previous ended, to 1e-9 m).

    ``segments``: the :class:`Line` and :class:`Arc` pieces; ``length`` (m); ``breaks`` (K+1,)
    the arc length at each segment's start and the end. ``dwell`` (K+1,) optional pauses (s) at
    the breaks (for the pick and place points)."""

    def __init__(self, segments: Sequence[Segment],
                 dwell: Union[Sequence[float], NDArray[np.float64], None] = None) -> None:
        segs = list(segments)
        if not segs:
            raise InputError("a path needs at least one segment")
        for k in range(1, len(segs)):
            gap = float(np.linalg.norm(segs[k].start - segs[k - 1].end))
            if gap > 1e-9:
                raise InputError(f"segment {k + 1} starts {gap:.3g} m away from where segment {k} ends")
        self.segments = segs
        self.breaks = np.concatenate([[0.0], np.cumsum([s.length for s in segs])])
        self.length = float(self.breaks[-1])
        d = np.zeros(len(segs) + 1) if dwell is None else np.asarray(dwell, dtype=float)
        if d.shape != (len(segs) + 1,) or not (np.isfinite(d).all() and (d >= 0).all()):
            raise InputError(f"dwell must be {len(segs) + 1} times >= 0 (s), one per break")
        self.dwell = d

    def __repr__(self) -> str:
        return f"Path({len(self.segments)} segments, length {self.length:.6g} m)"

    @property
    def start(self) -> NDArray[np.float64]:
        return self.segments[0].start

    @property
    def end(self) -> NDArray[np.float64]:
        return self.segments[-1].end

    def evaluate(self, s: NDArray[np.float64], left: Optional[NDArray[np.bool_]] = None) -> PathSamples:
        """p (m), p' (unit tangent), p'' (1/m) at arc lengths ``s`` (N,), each (N, 3). At a break
        the segment that starts there is used, or the one that ends there where ``left`` (N,)
        bool is set."""
        s = np.asarray(s, dtype=float).reshape(-1)
        if not np.isfinite(s).all():
            raise InputError("arc lengths must be finite")
        s = np.clip(s, 0.0, self.length)
        k = np.clip(np.searchsorted(self.breaks, s, side="right") - 1, 0, len(self.segments) - 1)
        if left is not None:
            back = np.asarray(left, dtype=bool) & (k > 0) & (s == self.breaks[k])
            k = np.where(back, k - 1, k)
        p, d1, d2 = (np.empty((s.size, 3)) for _ in range(3))
        for j in np.unique(k):
            m = k == j
            p[m], d1[m], d2[m] = self.segments[j].evaluate(s[m] - self.breaks[j])
        return p, d1, d2

    def corners(self, tol: float = CORNER_TOLERANCE) -> list[int]:
        """The indices k (1..K-1) of the breaks where segments k-1 and k meet at an angle > tol,
        or with a dwell: the motion stops there."""
        out = []
        for k in range(1, len(self.segments)):
            t0 = self.segments[k - 1].tangent(True)
            t1 = self.segments[k].tangent(False)
            angle = math.atan2(np.linalg.norm(np.cross(t0, t1)), float(np.dot(t0, t1)))
            if angle > tol or self.dwell[k] > 0:
                out.append(k)
        return out

    def pieces(self, tol: float = CORNER_TOLERANCE) -> list[tuple[float, float, Optional[float]]]:
        """The smooth pieces between corners: (s_start, s_end, speed cap or None) each, the cap the
        smallest of its segments' caps."""
        cuts = [0] + self.corners(tol) + [len(self.segments)]
        out = []
        for a, b in zip(cuts[:-1], cuts[1:]):
            caps = [s.speed for s in self.segments[a:b] if s.speed is not None]
            out.append((float(self.breaks[a]), float(self.breaks[b]), min(caps) if caps else None))
        return out

    def dwell_at(self, s: float) -> float:
        """The dwell (s) at the break at arc length ``s`` (0 where there is none)."""
        k = np.flatnonzero(np.isclose(self.breaks, s, rtol=0, atol=1e-12))
        return float(self.dwell[k[0]]) if k.size else 0.0


def blend_corners(path: Path, radius: float, blend: str = "clothoid") -> Path:
    """``path`` with every corner between two straight lines rounded (:func:`corner_blend`) so the
    motion need not stop there: ``radius`` (m) is the radius of the circular arc that would round
    it, the blend starting r tan(delta / 2) before the corner (delta the turn) and ending as far
    after it, at most half of each adjacent line (a smaller blend where the lines are short).
    Corners with a dwell, turns within 0.1 degree of a reversal, and joins with an arc or a
    clothoid stay as they are. The lines' speed caps hold on the pieces they join into."""
    if not isinstance(path, Path):
        raise InputError(f"path must be a clavel.motion.Path, got {path!r}")
    r = float(radius)
    if not (r > 0 and math.isfinite(r)):
        raise InputError(f"the blend radius must be a positive length (m), got {radius!r}")
    if blend not in BLENDS:
        raise InputError(f"blend must be one of {', '.join(BLENDS)}, got {blend!r}")
    segs, dwell = path.segments, path.dwell
    K = len(segs)
    want = np.zeros(K + 1)                 # the tangent length at each break (0: not blended)
    for k in range(1, K):
        a, b = segs[k - 1], segs[k]
        if not (isinstance(a, Line) and isinstance(b, Line)) or dwell[k] > 0:
            continue
        u0, u1 = a.tangent(True), b.tangent(False)
        turn = math.atan2(float(np.linalg.norm(np.cross(u0, u1))), float(np.dot(u0, u1)))
        if CORNER_TOLERANCE < turn < math.pi - math.radians(0.1):
            want[k] = min(r * math.tan(turn / 2), a.length / 2, b.length / 2)
    out: list[Segment] = []
    pauses = [float(dwell[0])]
    for j, seg in enumerate(segs):
        t0, t1 = want[j], want[j + 1]
        if isinstance(seg, Line) and (t0 > 0 or t1 > 0):
            u = (seg.p1 - seg.p0) / seg.length
            if seg.length - t0 - t1 > 1e-12 * seg.length:
                out.append(Line(seg.p0 + t0 * u, seg.p1 - t1 * u, seg.speed))
                pauses.append(0.0 if t1 > 0 else float(dwell[j + 1]))
        else:
            out.append(seg)
            pauses.append(float(dwell[j + 1]))
        if t1 > 0:
            nxt = segs[j + 1]
            assert isinstance(seg, Line) and isinstance(nxt, Line)  # only lines are blended
            for piece in corner_blend(seg.p1, seg.p1 - seg.p0, nxt.p1 - nxt.p0, t1, blend):
                out.append(piece)
                pauses.append(0.0)
    return Path(out, pauses)


def polyline(points: ArrayLike, speeds: Optional[Sequence[Optional[float]]] = None,
             dwell: Union[Sequence[float], NDArray[np.float64], None] = None) -> Path:
    """Straight lines through ``points`` (K+1, 3), m; ``speeds`` optional caps per line (m/s).
    Repeated consecutive points are an error (they make no line)."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
        raise InputError(f"a polyline needs at least two points of shape (3,), got shape {pts.shape}")
    if not np.isfinite(pts).all():
        raise InputError("polyline points must be finite")
    caps = [None] * (len(pts) - 1) if speeds is None else list(speeds)
    if len(caps) != len(pts) - 1:
        raise InputError(f"need one speed per line ({len(pts) - 1}), got {len(caps)}")
    segs = []
    for k in range(len(pts) - 1):
        if not np.linalg.norm(pts[k + 1] - pts[k]) > 0:
            raise InputError(f"points {k + 1} and {k + 2} coincide: no line between them")
        segs.append(Line(pts[k], pts[k + 1], caps[k]))
    return Path(segs, dwell)


def pick_and_place(center: ArrayLike = (0.0, 0.0, -0.8), *, height: float = 0.025, width: float = 0.305,
                   direction: float = 0.0, corner_radius: float = 0.0, dwell: float = 0.0,
                   round_trip: bool = True, blend: str = "arc") -> Path:
    """The standard pick-and-place cycle: from the pick point up ``height``, across ``width``,
    down ``height`` to the place point, and (``round_trip``) back the same way. Metres.

    ``center``: the midpoint between the pick and the place point (m); ``direction``: the angle
    of the move across, rad counter-clockwise from +x in the base plane; ``corner_radius``: the
    radius of the arcs that round the four corners (0 for sharp corners, where the motion stops;
    at most ``height`` and ``width / 2``); ``blend``: how the corners are rounded, ``"arc"``
    (circular arcs of that radius: the curvature steps at their ends) or ``"clothoid"`` (clothoid
    pairs from and to the same points, :func:`corner_blend`: the curvature is continuous, its
    largest 1.87 / ``corner_radius``); ``dwell``: a pause (s) at the pick and the place point.
    The default is the 25 / 305 / 25 mm cycle.
    """
    c = _point(center, "center")
    h, w, rc = float(height), float(width), float(corner_radius)
    if not (h > 0 and w > 0 and math.isfinite(h) and math.isfinite(w)):
        raise InputError(f"height and width must be positive (m), got {height!r}, {width!r}")
    if not (0 <= rc <= min(h, w / 2)):
        raise InputError(f"corner_radius must be in [0, min(height, width / 2)] = [0, {min(h, w / 2):.6g}] m, "
                         f"got {corner_radius!r}")
    if not (dwell >= 0 and math.isfinite(dwell)):
        raise InputError(f"dwell must be >= 0 (s), got {dwell!r}")
    if blend not in BLENDS:
        raise InputError(f"blend must be one of {', '.join(BLENDS)}, got {blend!r}")
    u = np.array([math.cos(direction), math.sin(direction), 0.0])
    z = np.array([0.0, 0.0, 1.0])
    normal = np.cross(z, u)  # arcs turn in the plane of u and z
    pick, place = c - 0.5 * w * u, c + 0.5 * w * u
    segs: list[Segment] = []

    def add_line(p0: NDArray[np.float64], p1: NDArray[np.float64]) -> None:
        if np.linalg.norm(p1 - p0) > 1e-12:
            segs.append(Line(p0, p1))

    def leg(p_from: NDArray[np.float64], p_to: NDArray[np.float64]) -> None:
        """Up from p_from, across, down to p_to (sense s = +1 along u or -1)."""
        s = 1.0 if np.dot(p_to - p_from, u) > 0 else -1.0
        top0, top1 = p_from + h * z, p_to + h * z
        if rc == 0:
            add_line(p_from, top0)
            add_line(top0, top1)
            add_line(top1, p_to)
            return
        add_line(p_from, top0 - rc * z)
        if blend == "clothoid":
            segs.extend(corner_blend(top0, z, s * u, rc))
            add_line(top0 + s * rc * u, top1 - s * rc * u)
            segs.extend(corner_blend(top1, s * u, -z, rc))
            add_line(top1 - rc * z, p_to)
            return
        # Up then across: centre rc along the move, below the top.
        c0 = top0 - rc * z + s * rc * u
        segs.append(Arc.through(top0 - rc * z, top0 + s * rc * u, c0, s * normal))
        add_line(top0 + s * rc * u, top1 - s * rc * u)
        c1 = top1 - rc * z - s * rc * u
        segs.append(Arc.through(top1 - s * rc * u, top1 - rc * z, c1, s * normal))
        add_line(top1 - rc * z, p_to)

    leg(pick, place)
    n_out = len(segs)
    if round_trip:
        leg(place, pick)
    pauses = np.zeros(len(segs) + 1)
    pauses[0] = pauses[n_out] = pauses[-1] = 0.0
    if dwell > 0:
        pauses[n_out] = dwell
        if round_trip:
            pauses[-1] = dwell
    return Path(segs, pauses)
