"""Shared private helpers of :mod:`clavel.analysis`: the robot's dimensions and leg frames, the
argument checks, reachability and the full analysis on arrays of any shape (also 0 or 1 poses),
the predicates "inside" and "condition margin" of a region, and the vectorised root finders
(bisection of many segments at once, golden section) and grid edges the other modules share.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Callable, Concatenate, Iterable, Optional, Sequence, TypeVar, Union, cast

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..robot import DEFAULT_TOLERANCE, BranchLike, Delta, branch_index

#: The analyses' arrays: float64 values (m, rad, m^3) and boolean masks.
F64 = NDArray[np.float64]
Bool = NDArray[np.bool_]

_SIDES = ("below", "above", "both")
_EZ = np.array([0.0, 0.0, 1.0])


def _dims(robot: Delta) -> tuple[float, float, float, float, F64]:
    """(R, r, a, b, phi (3,))."""
    return (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm,
            np.asarray(robot.leg_angles, dtype=float))


def _axes(robot: Delta) -> tuple[F64, F64]:
    """u (3 legs, 3) along O A_i and v (3 legs, 3) the shoulder axes y_i."""
    phi = _dims(robot)[4]
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=-1)
    v = np.stack([-np.sin(phi), np.cos(phi), np.zeros(3)], axis=-1)
    return u, v


def _leg_frame(robot: Delta, p: F64) -> tuple[F64, F64, F64]:
    """The wrist relative to the shoulder in each leg frame: x' = p.u_i + r - R, y = p.v_i, z.
    Shapes (..., 3 legs) each."""
    R, r, *_ = _dims(robot)
    u, v = _axes(robot)
    p = np.asarray(p, dtype=float)
    x = p @ u.T + (r - R)
    y = p @ v.T
    z = np.broadcast_to(p[..., 2:3], x.shape)
    return x, y, z


def _integer(name: str, value: Union[int, np.integer[Any]], minimum: int) -> int:
    """``value`` as an int >= ``minimum``, or an InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _positive(name: str, value: float) -> float:
    """``value`` as a finite float > 0, or an InputError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number > 0, got {value!r}") from None
    if isinstance(value, bool) or not (math.isfinite(v) and v > 0):
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _interval(name: str, value: Iterable[float]) -> tuple[float, float]:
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


def _status_of(robot: Delta, p: F64) -> NDArray[np.uint8]:
    """The inverse-kinematics status of positions (..., 3) (0 = reachable); never raises."""
    p = np.asarray(p, dtype=float)
    lead = p.shape[:-1]
    flat = p.reshape(-1, 3)
    if flat.shape[0] == 0:
        return np.zeros(lead, dtype=np.uint8)
    _, st = robot.ik(flat, return_status=True)
    return st.reshape(lead)


def _reachable(robot: Delta, p: F64) -> Bool:
    """True where the positions (..., 3) are reachable (on every branch: reachability does not
    depend on the branch)."""
    ok: Bool = _status_of(robot, p) == 0
    return ok


def _analyse(robot: Delta, p: F64, branch: int, tol: float = DEFAULT_TOLERANCE) -> dict[str, NDArray[Any]]:
    """robot.analyse on (..., 3) of any size (also 0 or 1 poses), reshaped."""
    p = np.asarray(p, dtype=float)
    lead = p.shape[:-1]
    flat = p.reshape(-1, 3)
    if flat.shape[0] == 0:
        empty = np.zeros(lead)
        return dict(det_direct=empty, det_inverse=empty, condition=empty, leg_measure_min=empty, measure=empty,
                    kind=np.zeros(lead, dtype="<U12"), status=np.zeros(lead, dtype=np.uint8),
                    theta1=np.zeros(lead + (3,)), theta2=np.zeros(lead + (3,)), theta3=np.zeros(lead + (3,)))
    an = robot.analyse(flat, branch=branch, tol=tol)
    return dict(det_direct=an.det_direct.reshape(lead), det_inverse=an.det_inverse.reshape(lead),
                condition=an.condition.reshape(lead), leg_measure_min=an.leg_measure_min.reshape(lead),
                measure=an.measure.reshape(lead), kind=an.kind.reshape(lead), status=an.status.reshape(lead),
                theta1=an.theta1.reshape(lead + (3,)), theta2=an.theta2.reshape(lead + (3,)),
                theta3=an.theta3.reshape(lead + (3,)))


def _inside_fn(robot: Delta, branch: BranchLike, condition_max: Optional[float]) -> Callable[[F64], Bool]:
    """The predicate "inside" of a region: reachable, and with ``condition_max`` also the
    condition number of J = J_theta^-1 J_p on ``branch`` at most ``condition_max``."""
    if condition_max is None:
        return lambda p: _reachable(robot, p)
    cmax = float(condition_max)
    if not cmax >= 1.0:
        raise InputError(f"condition_max must be >= 1 (a condition number), got {condition_max!r}")
    k = branch_index(branch)

    def inside(p: F64) -> Bool:
        d = _analyse(robot, p, k)
        ok: Bool = (d["status"] == 0) & (d["condition"] <= cmax)
        return ok

    return inside


def _condition_margin_fn(robot: Delta, branch: BranchLike, condition_max: float) -> Callable[[F64], F64]:
    """condition_max minus the condition number of J_theta^-1 J_p on ``branch`` (-inf where
    unreachable): >= 0 inside the usable region, continuous inside the workspace."""
    cmax = float(condition_max)
    k = branch_index(branch)

    def margin(p: F64) -> F64:
        d = _analyse(robot, p, k)
        with np.errstate(invalid="ignore"):
            return np.where(d["status"] == 0, cmax - d["condition"], -np.inf)

    return margin


def _golden_max(f: Callable[[float], float], a: float, b: float,
                rounds: int) -> tuple[float, float, float, float, float, float]:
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


def _bisect(pred: Callable[[F64], Bool], good: F64, bad: F64, xtol: float,
            guard: Optional[Callable[[F64], Bool]] = None) -> tuple[F64, F64, Bool]:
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


def _grid_edges(shape: tuple[int, int]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Flat node indices (E,) of both ends of every edge of a (nv, nu) grid: along u, then along v."""
    nv, nu = shape
    idx = np.arange(nv * nu).reshape(nv, nu)
    a = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    b = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    return a, b


def _nn(n: Union[int, Sequence[int]]) -> tuple[int, int]:
    what = f"n must be an integer or a pair of integers (nodes per axis), got {n!r}"
    if isinstance(n, bool):  # an int to Python, but no number of nodes
        raise InputError(what)
    pair = (n, n) if isinstance(n, (int, np.integer)) else n
    try:
        nu, nv = pair
    except (TypeError, ValueError):
        raise InputError(what) from None
    return _integer("n (nodes per axis)", nu, 2), _integer("n (nodes per axis)", nv, 2)


_STEPS = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [0, 0, 1.0], [0, 0, -1.0]])


#: An analysis of a robot: a function whose first argument is the robot.
_Analysis = TypeVar("_Analysis", bound=Callable[Concatenate[Delta, ...], Any])


def _paper_robot_only(what: str) -> Callable[[_Analysis], _Analysis]:
    """Marks an analysis the paper defines for its robot (equal legs on a circle): on a robot with
    general legs it raises :class:`~clavel.errors.NotIdealError` naming ``what``. The marked
    function keeps its signature (``robot`` may still be passed by name)."""

    def wrap(f: _Analysis) -> _Analysis:
        @functools.wraps(f)
        def checked(robot: Delta, *args: Any, **kwargs: Any) -> Any:
            robot._require_ideal(what)
            return f(robot, *args, **kwargs)
        # checked takes f's arguments and returns f's result: it has f's type.
        return cast(_Analysis, checked)
    return wrap


def home_position(robot: Delta, branch: int = 0, side: str = "below") -> F64:
    """The home pose (3,), m: halfway down the reachable stretch of the z axis on ``branch``, on
    ``side`` of the base plane where it can be (else the other side); NaN where no point of the
    axis is reachable so."""
    reach = robot.reach
    axis = np.stack([np.zeros(801), np.zeros(801), np.linspace(-reach, reach, 801)], axis=-1)
    ok = axis[robot.chain(axis, branch=branch).ok]
    if len(ok) == 0:
        return np.array([np.nan, np.nan, np.nan])
    mine = ok[ok[:, 2] < 0] if side != "above" else ok[ok[:, 2] > 0]
    pick = mine if len(mine) else ok
    home: F64 = pick[len(pick) // 2]
    return home
