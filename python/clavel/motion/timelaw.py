"""Time laws: how the arc length s(t) advances along a path, and the sampled trajectory.

A time law turns a distance L (m) into a rest-to-rest profile s(t), 0 <= t <= T, with its speed
s_dot (m/s) and acceleration s_ddot (m/s^2), closed form:

* :class:`Trapezoidal` (speed ``v_max``, acceleration ``a_max``): accelerate at a_max, cruise,
  decelerate; a triangle when L < v_max^2 / a_max.
* :class:`JerkLimited` (also ``j_max``, m/s^3): the seven-phase double-S profile: the
  acceleration ramps at +-j_max, so it is continuous; phases shrink when the distance is too short
  to reach a_max or v_max.

:func:`timed` applies a law to each smooth piece of a :class:`~clavel.motion.paths.Path` (the
motion stops at corners and dwells) and samples the whole at a fixed step: a :class:`Trajectory`
of t, p, v, a (v = p' s_dot, a = p' s_ddot + p'' s_dot^2, exact at the samples).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Optional, Protocol, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import ArrayLike
from .paths import Path

__all__ = ["Profile", "Trapezoidal", "JerkLimited", "Trajectory", "timed", "sample_times", "sample_count",
           "MAX_SAMPLES", "SampleLimitError"]


#: s (m), s_dot (m/s), s_ddot (m/s^2) at N times, (N,) each.
ProfileSamples = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
#: A motion between its samples: times (M,) -> p, v, a (M, 3) and s (M,).
Evaluator = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                                  NDArray[np.float64]]]


def _positive(value: object, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} must be a positive finite number ({unit}), got {value!r}")
    return float(value)


class Profile:
    """A rest-to-rest profile over ``distance`` (m) lasting ``duration`` (s)."""

    # Read-only, for the type checker only: real properties here would become the defaults of the
    # subclasses' dataclass fields of the same names (_DoubleS.distance).
    if TYPE_CHECKING:
        @property
        def distance(self) -> float: ...

        @property
        def duration(self) -> float: ...

    def evaluate(self, t: NDArray[np.float64]) -> ProfileSamples:
        """s (m), s_dot (m/s), s_ddot (m/s^2) at times ``t`` (N,) (clipped to [0, duration])."""
        raise NotImplementedError


@dataclass(frozen=True)
class _DoubleS(Profile):
    """The double-S profile with jerk phases tj, acceleration phase ta (including its jerk
    phases) and cruise tv; jerk j (j = inf: the trapezoid)."""

    distance: float
    tj: float
    ta: float
    tv: float
    j: float
    a_lim: float
    v_lim: float

    @property
    def duration(self) -> float:
        return 2 * self.ta + self.tv

    def _accel_phase(self, t: NDArray[np.float64]) -> ProfileSamples:
        """s, v, a during the acceleration phase, 0 <= t <= ta."""
        tj, ta, j, al, vl = self.tj, self.ta, self.j, self.a_lim, self.v_lim
        s, v, a = np.empty_like(t), np.empty_like(t), np.empty_like(t)
        m1 = t < tj
        m3 = t > ta - tj
        m2 = ~(m1 | m3)
        if tj > 0:
            t1 = t[m1]
            s[m1], v[m1], a[m1] = j * t1 ** 3 / 6, j * t1 ** 2 / 2, j * t1
            u = ta - t[m3]
            s_a = vl * ta / 2  # the velocity is point-symmetric about ta / 2: mean speed vl / 2
            s[m3], v[m3], a[m3] = s_a - (vl * u - j * u ** 3 / 6), vl - j * u ** 2 / 2, j * u
        else:
            m2 = np.ones_like(t, dtype=bool)
        t2 = t[m2] - tj
        s1, v1 = j * tj ** 3 / 6 if tj > 0 else 0.0, al * tj / 2
        s[m2], v[m2], a[m2] = s1 + v1 * t2 + al * t2 ** 2 / 2, v1 + al * t2, al
        return s, v, a

    def evaluate(self, t: NDArray[np.float64]) -> ProfileSamples:
        t = np.clip(np.asarray(t, dtype=float).reshape(-1), 0.0, self.duration)
        T, ta, tv = self.duration, self.ta, self.tv
        s, v, a = np.empty_like(t), np.empty_like(t), np.empty_like(t)
        acc = t <= ta
        dec = t >= ta + tv
        cru = ~(acc | dec)
        s[acc], v[acc], a[acc] = self._accel_phase(t[acc])
        s_a = self.v_lim * ta / 2
        s[cru], v[cru], a[cru] = s_a + self.v_lim * (t[cru] - ta), self.v_lim, 0.0
        sd, vd, ad = self._accel_phase(T - t[dec])
        s[dec], v[dec], a[dec] = self.distance - sd, vd, -ad
        return s, v, a


@dataclass(frozen=True)
class Trapezoidal:
    """The trapezoidal speed law: speed at most ``v_max`` (m/s), acceleration +-``a_max`` (m/s^2)."""

    v_max: float
    a_max: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "v_max", _positive(self.v_max, "v_max", "m/s"))
        object.__setattr__(self, "a_max", _positive(self.a_max, "a_max", "m/s^2"))

    def profile(self, distance: float, v_max: Optional[float] = None) -> Profile:
        """The profile over ``distance`` (m > 0); ``v_max`` a lower speed cap for this piece."""
        L = _positive(distance, "distance", "m")
        v, a = min(self.v_max, v_max or math.inf), self.a_max
        if L >= v * v / a:           # cruise reached: ta = v / a, tv = (L - v^2 / a) / v
            return _DoubleS(L, 0.0, v / a, (L - v * v / a) / v, math.inf, a, v)
        vp = math.sqrt(L * a)        # a triangle: peak speed sqrt(L a)
        return _DoubleS(L, 0.0, vp / a, 0.0, math.inf, a, vp)


@dataclass(frozen=True)
class JerkLimited:
    """The jerk-limited (double-S) law: speed <= ``v_max`` (m/s), acceleration <= ``a_max``
    (m/s^2), jerk <= ``j_max`` (m/s^3)."""

    v_max: float
    a_max: float
    j_max: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "v_max", _positive(self.v_max, "v_max", "m/s"))
        object.__setattr__(self, "a_max", _positive(self.a_max, "a_max", "m/s^2"))
        object.__setattr__(self, "j_max", _positive(self.j_max, "j_max", "m/s^3"))

    def profile(self, distance: float, v_max: Optional[float] = None) -> Profile:
        L = _positive(distance, "distance", "m")
        v, a, j = min(self.v_max, v_max or math.inf), self.a_max, self.j_max
        # The acceleration phase reaching speed v: with a reached (v j >= a^2) tj = a / j and
        # ta = tj + v / a; otherwise tj = sqrt(v / j), ta = 2 tj. It covers v ta / 2.
        if v * j >= a * a:
            tj, ta = a / j, a / j + v / a
        else:
            tj = math.sqrt(v / j)
            ta = 2 * tj
        if v * ta <= L:              # the cruise at v is reached
            return _DoubleS(L, tj, ta, L / v - ta, j, j * tj, v)
        # No cruise. With a reached: L = a (ta - tj) ta, so ta = tj / 2 + sqrt(tj^2 / 4 + L / a).
        tj = a / j
        ta = tj / 2 + math.sqrt(tj * tj / 4 + L / a)
        if ta >= 2 * tj:
            return _DoubleS(L, tj, ta, 0.0, j, a, a * (ta - tj))
        # Neither a nor v reached: L = 2 j tj^3.
        tj = (L / (2 * j)) ** (1 / 3)
        return _DoubleS(L, tj, 2 * tj, 0.0, j, j * tj, j * tj * tj)


@dataclass(frozen=True)
class Trajectory:
    """A sampled motion of the platform centre.

    ``t`` (N,) s, increasing; ``p`` (m), ``v`` (m/s), ``a`` (m/s^2) (N, 3), base frame;
    ``s`` (N,) the arc length (m) along the path when there is one (else NaN).
    """

    t: NDArray[np.float64]
    p: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    s: NDArray[np.float64]
    #: The motion between the samples: times (M,) -> (p, v, a (M, 3), s (M,)), or None for a
    #: sampled motion only (:meth:`evaluate`).
    at: Optional[Evaluator] = field(default=None, repr=False, compare=False)

    if TYPE_CHECKING:  # the constructor takes arrays or sequences; __post_init__ makes float arrays
        def __init__(self, t: ArrayLike, p: ArrayLike, v: ArrayLike, a: ArrayLike, s: ArrayLike,
                     at: Optional[Evaluator] = None) -> None: ...

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.isfinite(t).all() or not (np.diff(t) > 0).all():
            raise InputError("a trajectory needs at least two increasing, finite times")
        for name in ("p", "v", "a"):
            x = np.asarray(getattr(self, name), dtype=float)
            if x.shape != (t.size, 3):
                raise InputError(f"{name} must have shape ({t.size}, 3), got {x.shape}")
            object.__setattr__(self, name, x)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "s", np.asarray(self.s, dtype=float).reshape(t.size))

    def evaluate(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                              NDArray[np.float64]]:
        """(p, v, a (M, 3), s (M,)) at any times ``t`` (M,) (s) of a motion that knows what happens
        between its samples (one of :func:`timed`); an InputError for a sampled motion only."""
        if self.at is None:
            raise InputError("this trajectory is known at its samples only (no motion between them)")
        times = np.asarray(t, dtype=float).reshape(-1)
        if not np.isfinite(times).all():
            raise InputError("times must be finite")
        return self.at(np.clip(times, self.t[0], self.t[-1]))

    @property
    def duration(self) -> float:
        """The last time minus the first, s."""
        return float(self.t[-1] - self.t[0])

    @property
    def speed(self) -> NDArray[np.float64]:
        """|v|, m/s, (N,)."""
        speed: NDArray[np.float64] = np.linalg.norm(self.v, axis=1)
        return speed

    @classmethod
    def from_samples(cls, t: ArrayLike, p: ArrayLike, v: Optional[ArrayLike] = None,
                     a: Optional[ArrayLike] = None) -> "Trajectory":
        """A trajectory from sampled positions (and optionally velocities and accelerations;
        missing ones are taken by second-order finite differences)."""
        t = np.asarray(t, dtype=float)
        p = np.asarray(p, dtype=float)
        v = np.gradient(p, t, axis=0, edge_order=2) if v is None else v
        a = np.gradient(np.asarray(v, dtype=float), t, axis=0, edge_order=2) if a is None else a
        return cls(t, p, v, a, np.full(t.shape, np.nan))


#: The most samples a trajectory may have (:func:`sample_times`, :func:`timed`): a million, 1000 s
#: at the default step of 1 ms (a trajectory of a million samples holds some 90 MB, and its
#: inverse kinematics and dynamics several times that). Counted before anything is allocated: a
#: step of 1e-12 s, a speed of 1e-300 m/s, a dwell of 1e300 s, a G-code feed of F0.0001 or a
#: dwell of G4 P1e7 is a :class:`SampleLimitError` at once (it tried to allocate terabytes before).
MAX_SAMPLES = 1_000_000


class SampleLimitError(InputError):
    """A trajectory of more samples than the limit (:data:`MAX_SAMPLES`, or the ``max_samples``
    given). Attributes ``samples`` (the count it would have, a float: it may exceed any integer
    array), ``limit``."""

    def __init__(self, message: str, samples: float, limit: int) -> None:
        super().__init__(message)
        self.samples, self.limit = samples, limit


def sample_count(duration: float, dt: float, max_samples: Optional[int] = None) -> int:
    """The samples of :func:`sample_times` (``duration``, ``dt`` in s), checked against
    ``max_samples`` (default :data:`MAX_SAMPLES`) before anything is allocated."""
    limit = MAX_SAMPLES if max_samples is None else int(max_samples)
    steps = duration / dt if dt > 0 else math.inf
    if not (math.isfinite(steps) and steps + 2 <= limit):
        raise SampleLimitError(
            f"the motion lasts {duration:.6g} s: sampled every dt = {dt:.6g} s that is {steps + 1:.6g} samples, "
            f"more than the limit of {limit:,} (max_samples; docs/DYNAMICS.md); use a larger dt, or check the "
            f"speeds, feeds and dwells that make the motion this long", steps + 1, limit)
    return int(math.floor(steps + 1e-9)) + 1


def sample_times(duration: float, dt: float, max_samples: Optional[int] = None) -> NDArray[np.float64]:
    """0, dt, 2 dt, ... and ``duration`` itself (the last step may be shorter). At most
    ``max_samples`` samples (default :data:`MAX_SAMPLES`): a :class:`SampleLimitError` otherwise."""
    n = sample_count(duration, dt, max_samples) - 1
    t = np.arange(n + 1, dtype=np.float64) * dt
    if duration - t[-1] > 1e-9 * dt:
        t = np.append(t, duration)
    return t


class TimeLaw(Protocol):
    """What :func:`timed` takes as a law: :class:`Trapezoidal`, :class:`JerkLimited`."""

    def profile(self, distance: float, v_max: Optional[float] = None) -> Profile: ...


def timed(path: Path, law: Optional[TimeLaw], dt: float = 1e-3, *,
          profiles: Optional[Sequence[Profile]] = None, max_samples: Optional[int] = None) -> Trajectory:
    """Samples ``path`` timed by ``law`` (:class:`Trapezoidal`, :class:`JerkLimited`) every ``dt``
    seconds: each smooth piece of the path (:meth:`~clavel.motion.paths.Path.pieces`) is a
    rest-to-rest profile (capped by its segments' speeds), with the path's dwells between them.
    ``profiles``: the pieces' profiles already made (e.g. by :func:`clavel.motion.topp.time_optimal`).
    ``max_samples`` (default :data:`MAX_SAMPLES`): the most samples; a longer motion (its duration
    over ``dt``) is a :class:`SampleLimitError` before anything is sampled."""
    if not isinstance(path, Path):
        raise InputError(f"path must be a clavel.motion.Path, got {path!r}")
    dt = _positive(dt, "dt", "s")
    pieces = path.pieces()
    if profiles is None:
        if law is None or not hasattr(law, "profile"):
            raise InputError(f"law must be a Trapezoidal or JerkLimited time law, got {law!r}")
        profiles = [law.profile(b - a, cap) for a, b, cap in pieces]
    elif len(profiles) != len(pieces):
        raise InputError(f"need one profile per smooth piece ({len(pieces)}), got {len(profiles)}")
    # The timeline: dwell at the start, piece, dwell, piece, ...
    starts: list[float] = []
    t0 = path.dwell_at(0.0)
    for (a, b, _), prof in zip(pieces, profiles):
        starts.append(t0)
        t0 += prof.duration + path.dwell_at(b)
    total = t0
    t = sample_times(total, dt, max_samples)
    pieces_ = list(zip(pieces, profiles))

    def at(times: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                                NDArray[np.float64]]:
        """The motion at any ``times`` (M,): the same formulas as at the samples."""
        s = np.zeros_like(times)
        sd = np.zeros_like(times)
        sdd = np.zeros_like(times)
        left = np.zeros(times.shape, dtype=bool)
        for k, ((a, b, _), prof) in enumerate(pieces_):
            t_start = starts[k]
            t_end = t_start + prof.duration
            after = times >= t_start
            s[after] = a  # until the piece starts the arc length stays at its start
            m = after & (times <= t_end)
            sk, vk, ak = prof.evaluate(times[m] - t_start)
            s[m], sd[m], sdd[m] = a + sk, vk, ak
            left[m] = sk >= b - a  # the piece's last sample: its own segment's tangent
            done = times > t_end
            left[done] = False
            s[done] = b
            sd[done] = 0.0
            sdd[done] = 0.0
        p, d1, d2 = path.evaluate(s, left)
        v = d1 * sd[:, None]
        acc = d1 * sdd[:, None] + d2 * (sd ** 2)[:, None]
        return p, v, acc, s

    p, v, acc, s = at(t)
    return Trajectory(t, p, v, acc, s, at=at)
