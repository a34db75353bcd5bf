"""The Delta robot model: a validated, immutable geometry and pure, batched functions of it.

Every method takes arrays of shape ``(..., 3)`` (one or many poses; SI units: metres, radians,
m/s, rad/s, N, N m) and returns arrays of the same leading shape. A single pose (shape ``(3,)``)
that fails raises a :class:`~clavel.errors.PoseError`; a batch never raises for failed poses:
their values are NaN and their ``status`` byte says why (see :mod:`clavel.status`). No reachable
pose ever gives NaN. Non-finite input in a single pose raises
:class:`~clavel.errors.NonFiniteInputError`; in a batch that pose gets the status
NON_FINITE_INPUT and the others are computed (only ``intermediate_jacobians`` and
``tripod_lengths``, which have no status, raise for a batch too).
Conventions (frames, angle senses, branches): ``docs/CONVENTIONS.md``.
"""

from __future__ import annotations

import math
import reprlib
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Literal, Optional, Protocol, Sequence, Union, cast, overload

import numpy as np

from . import _core
from .errors import GeometryError, InputError, NonFiniteInputError, NotIdealError, error_class
from .legs import JointLimits, Leg, PerLegVector, Vec3, _vec3, per_leg
from .status import Reason, describe

DEFAULT_TOLERANCE: float = _core.DEFAULT_TOLERANCE
#: The singularity measure's threshold, 0.05 (the core's value): a pose whose measure
#: min(min_i |sin theta2_i sin theta3_i|, sigma_min(J_p)) is below it is near a singularity
#: (docs/CONVENTIONS.md, "The singularity measure").
MEASURE_MIN: float = _core.MEASURE_MIN


#: The most threads :func:`set_num_threads` takes: 1024.
MAX_THREADS: int = _core.MAX_THREADS
#: The most nodes :meth:`Delta.map_grid` takes (10^10; the map streams in constant memory, so
#: this bounds its time). A larger grid is an :class:`~clavel.errors.InputError` before any work.
MAX_GRID_NODES: int = _core.MAX_GRID_NODES


def set_num_threads(n: int | None = None) -> None:
    """Sets the threads the batch calls use; None (the default) means every core.

    ``n`` is an integer from 1 to ``MAX_THREADS`` (1024); anything else raises
    :class:`~clavel.errors.InputError` and leaves the count as it was. The bound has a reason:
    batch calls are CPU-bound, so threads beyond the processors only add overhead, and starting a
    pool takes time growing faster than its size (on a 2-core machine 1024 threads take about a
    second, 4096 most of a minute); 1024 is more than the hardware threads of common machines,
    and None uses every core however many there are. The threads start at the next batch call
    that runs in parallel; if the system cannot start that many, that call raises RuntimeError
    naming the count, and a smaller ``n`` (or more memory) makes the next one work.
    """
    if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer))
                          or not 1 <= n <= MAX_THREADS):
        raise InputError(f"the number of threads must be an integer 1..{MAX_THREADS} or None, got {n!r}")
    _core.set_num_threads(None if n is None else int(n))


def get_num_threads() -> int:
    """The threads the batch calls use."""
    return _core.get_num_threads()
#: 0, 120 and 240 degrees in radians, the core's values (2 pi / 3 correctly rounded).
DEFAULT_LEG_ANGLES: tuple[float, float, float] = _vec3(_core.DEFAULT_LEG_ANGLES, "leg_angles")

BranchLike = Union[str, int, Sequence[str]]
ArrayLike = Union[np.ndarray, Sequence[float], Sequence[Sequence[float]]]

_KNEES = ("out", "in")
_KINDS = ("none", "inverse", "direct", "combined")
#: The names of the kind codes, and "not computed" for a failed pose (code 255).
_KIND_NAMES = np.array(_KINDS + ("not computed",))


def branch_index(branch: BranchLike) -> int:
    """The index 0-7 of a branch (bit i set: leg i knee in).

    Accepts ``"out"`` (every knee out, index 0, the default working mode), ``"in"`` (index 7),
    a sequence of three ``"out"``/``"in"`` (one per leg), or the index itself.
    """
    if isinstance(branch, str):
        if branch in _KNEES:
            return 0 if branch == "out" else 7
        raise InputError(f"branch must be 'out', 'in', three of them, or 0-7; got {branch!r}")
    if isinstance(branch, bool):  # an int to Python, not a branch
        raise InputError(f"branch must be 'out', 'in', three of them, or 0-7; got {branch!r}")
    if isinstance(branch, (int, np.integer)):
        if 0 <= int(branch) <= 7:
            return int(branch)
        raise InputError(f"branch index must be 0-7, got {branch}")
    try:
        knees = list(branch)
    except TypeError:
        raise InputError(f"branch must be 'out', 'in', three of them, or 0-7; got {branch!r}") from None
    if len(knees) != 3 or any(k not in _KNEES for k in knees):
        raise InputError(f"a per-leg branch is three of 'out'/'in', got {branch!r}")
    return sum(1 << i for i, k in enumerate(knees) if k == "in")


def branch_name(index: int) -> tuple[str, str, str]:
    """The per-leg knees of a branch index, e.g. ``branch_name(2) == ("out", "in", "out")``."""
    i = int(index)
    if not 0 <= i <= 7:
        raise InputError(f"branch index must be 0-7, got {index}")
    first, second, third = (_KNEES[(i >> leg) & 1] for leg in range(3))
    return first, second, third


def _above(assembly: str) -> bool:
    if assembly not in ("below", "above"):
        raise InputError(f"assembly must be 'below' or 'above', got {assembly!r}")
    return assembly == "above"


def as_vectors(x: ArrayLike, name: str) -> np.ndarray:
    """``x`` as float64 of shape (..., 3), without a copy when it is one already; otherwise an
    :class:`~clavel.errors.InputError` naming ``name``. Non-finite values pass (see :func:`_prepare`)."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers with shape (..., 3)") from None
    if a.ndim == 0 or a.shape[-1] != 3:
        raise InputError(f"{name} must have shape (..., 3), got shape {a.shape}")
    return a


def _prepare(x: ArrayLike, name: str, rows_may_fail: bool = False) -> tuple[np.ndarray, tuple[int, ...]]:
    """Checks an input of shape (..., 3); returns it flat (float64, contiguous) and its lead shape.

    Non-finite values raise :class:`NonFiniteInputError` naming the index, except in a batch
    (more than one dimension) when ``rows_may_fail``: the caller's kernels then give those poses
    the status NON_FINITE_INPUT and keep the others."""
    try:
        raw = np.asarray(x)
        if np.iscomplexobj(raw):
            raise InputError(f"{name} must be real, got complex values")
        if raw.dtype.kind not in "iuf":
            raise InputError(f"{name} must be numbers, got an array of {raw.dtype}")
        a = raw.astype(np.float64, copy=False)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers with shape (..., 3)") from None
    if a.ndim == 0 or a.shape[-1] != 3:
        raise InputError(f"{name} must have shape (..., 3), got shape {a.shape}")
    if rows_may_fail and a.ndim > 1:
        return np.ascontiguousarray(a.reshape(-1)), a.shape[:-1]
    finite = np.isfinite(a)
    if not finite.all():
        bad = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise NonFiniteInputError(f"{name}{list(bad)} is {a[bad]}: inputs must be finite")
    return np.ascontiguousarray(a.reshape(-1)), a.shape[:-1]


def _fmt(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{float(x):.6g}" for x in np.asarray(v).reshape(-1)) + "]"


_LIMIT_REASONS = (Reason.ACTUATOR_LIMIT, Reason.ELBOW_CONE_LIMIT, Reason.PLATFORM_CONE_LIMIT)


def _raise_for(status: np.ndarray, miss: np.ndarray | None, what: str, name: str, value: np.ndarray) -> None:
    """Raises the exception of a single pose's status byte."""
    code = int(status.reshape(-1)[0])
    if code == 0:
        return
    described = _core.describe_status(code)
    reason, leg, sentence = described if described is not None else ("unknown", 0, f"status {code}")
    m = 0.0 if miss is None else float(miss.reshape(-1)[0])
    message = f"{what} failed at {name} = {_fmt(value)}: {sentence}"
    if m > 0.0:
        unit = "rad" if (code & 0x0F) in _LIMIT_REASONS else "m"
        message += f", missed by {m:.3g} {unit}"
    raise error_class(code)(message, reason, leg or None, code, m)


def _finish(values: list[np.ndarray], status: np.ndarray, miss: np.ndarray | None, lead: tuple[int, ...],
            what: str, name: str, raw: np.ndarray, return_status: bool,
            warn: bool = True) -> tuple[list[np.ndarray], np.ndarray]:
    """Reshapes flat results, raises for a failed single pose, warns for failed batch poses."""
    status = status.reshape(lead)
    if lead == ():
        _raise_for(status, miss, what, name, raw)
    elif warn and not return_status and status.any():
        n_bad = int(np.count_nonzero(status))
        first = int(np.flatnonzero(status)[0])
        warnings.warn(
            f"{what}: {n_bad} of {status.size} poses failed (values NaN), first at flat index "
            f"{first}: {describe(status.reshape(-1)[first])}; pass return_status=True for the "
            f"per-pose status",
            BatchFailureWarning,
            stacklevel=3,
        )
    return values, status


class _PoseBranch:
    """The default ``branch`` of the methods that take a :class:`Pose` or positions: knee out for
    positions; a Pose keeps its own (passing a branch with a Pose is an error)."""

    def __repr__(self) -> str:
        return "'out'"


_POSE_BRANCH = _PoseBranch()


class BatchFailureWarning(UserWarning):
    """Some poses of a batch failed; their values are NaN (see ``return_status=True``)."""


@dataclass(frozen=True)
class Pose:
    """A batch of poses: every angle of every leg and the platform position.

    Shapes: ``p``, ``theta1``, ``theta2``, ``theta3`` are ``(..., 3)`` (m, rad); ``branch`` is the
    branch index ``(...)`` (bit i set: leg i knee in; see :func:`branch_name`); ``status``
    ``(...)`` uint8 (0 = ok). theta2 is 0 where undefined (theta3 = 0 or pi).
    """

    p: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    branch: np.ndarray
    status: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        """True where the pose was computed."""
        ok: np.ndarray = self.status == 0
        return ok


def _pose_fields(pose: Pose) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """A Pose's p, theta1, theta2, theta3 as float64 arrays of one shape ``(..., 3)`` and its
    status (uint8, shape ``(...)``); an :class:`InputError` naming the field otherwise (a Pose is
    a plain dataclass: anyone can build one with rows of different lengths)."""
    fields: dict[str, np.ndarray] = {}
    for name in ("p", "theta1", "theta2", "theta3"):
        try:
            raw = np.asarray(getattr(pose, name))
        except (TypeError, ValueError, AttributeError):
            raise InputError(f"pose.{name} must be an array of numbers with shape (..., 3)") from None
        if raw.dtype.kind not in "iuf":
            raise InputError(f"pose.{name} must be an array of real numbers, got {raw.dtype}")
        a = raw.astype(np.float64, copy=False)
        if a.ndim == 0 or a.shape[-1] != 3:
            raise InputError(f"pose.{name} must have shape (..., 3), got shape {a.shape}")
        if name != "p" and a.shape != fields["p"].shape:
            raise InputError(f"pose.{name} has shape {a.shape} but pose.p has shape {fields['p'].shape}: "
                             f"every field of a Pose holds the same poses")
        fields[name] = a
    lead = fields["p"].shape[:-1]
    try:
        status = np.asarray(pose.status)
    except (TypeError, ValueError, AttributeError):
        raise InputError(f"pose.status must be status bytes of shape {lead}") from None
    if status.dtype.kind not in "iu" or status.shape != lead or (status.size and not
                                                                    (0 <= status.min() and status.max() <= 255)):
        raise InputError(f"pose.status must be status bytes of shape {lead}, got {status.dtype} of shape "
                         f"{status.shape}")
    return fields, status.astype(np.uint8, copy=False)


def _pose_status(pose: Pose) -> np.ndarray:
    """A Pose's status, with NON_FINITE_INPUT where a pose marked ok holds NaN or infinity in p or
    an angle; a single such pose raises :class:`NonFiniteInputError` naming the value. A malformed
    Pose (fields of other shapes or types) raises :class:`InputError` naming the field."""
    fields, status = _pose_fields(pose)
    for name, values in fields.items():
        finite = np.isfinite(values)
        bad = (status == 0) & ~finite.all(axis=-1)
        if not bad.any():
            continue
        if status.ndim == 0:
            i = int(np.flatnonzero(~finite)[0])
            raise NonFiniteInputError(f"pose.{name}[{i}] is {values[i]}: inputs must be finite")
        status = np.where(bad, np.uint8(Reason.NON_FINITE_INPUT), status).astype(np.uint8)
    return status


@dataclass(frozen=True)
class Jacobians:
    """The Jacobians of eq. (13)-(15) at a batch of poses: J_p v = J_theta theta1_dot.

    ``direct``: J_p, ``(..., 3, 3)``, dimensionless, base frame, row i the unit vector of
    forearm i. ``inverse``: J_theta, ``(..., 3, 3)`` diagonal, metres, a sin theta2_i sin theta3_i.
    ``status``: ``(...)``.
    """

    direct: np.ndarray
    inverse: np.ndarray
    status: np.ndarray

    @property
    def det_direct(self) -> np.ndarray:
        """det J_p, ``(...)`` (NaN where the pose failed)."""
        with np.errstate(invalid="ignore"):
            det: np.ndarray = np.linalg.det(self.direct)
        return det

    @property
    def det_inverse(self) -> np.ndarray:
        """det J_theta, m^3, ``(...)``."""
        det: np.ndarray = np.prod(np.diagonal(self.inverse, axis1=-2, axis2=-1), axis=-1)
        return det


@dataclass(frozen=True)
class IntermediateJacobians:
    """The virtual tripod's intermediate Jacobians (section 5, erratum 3):
    J^p p_dot = J^c c_dot from f_i = |p + (r - R) u_i|^2 - c_i^2.

    ``direct``: J^p = df/dp, ``(..., 3, 3)``, m, row i = 2 (p + (r - R) u_i).
    ``inverse``: J^c = -df/dc = diag(2 c_i), ``(..., 3, 3)``, m.
    ``legs``: the vectors c_i = p + (r - R) u_i, ``(..., 3, 3)`` (row i), m.
    ``lengths``: c_i, ``(..., 3)``, m. ``det_direct``: det J^p, ``(...)``, m^3.
    """

    direct: np.ndarray
    inverse: np.ndarray
    legs: np.ndarray
    lengths: np.ndarray
    det_direct: np.ndarray


@dataclass(frozen=True)
class Singularity:
    """The singularity verdict at a batch of poses and the measures behind it.

    ``kind``: ``"none"``, ``"inverse"`` (type 1), ``"direct"`` (type 2) or ``"combined"``
    (type 3), shape ``(...)`` (a str for a single pose). Per leg ``(..., 3)``: ``leg_measure``
    = |sin theta2 sin theta3| (0 singular, 1 best), ``leg_inverse``, ``cond17``, ``cond18``,
    ``cond26``, ``tripod_lengths`` (m). Per pose ``(...)``: ``cond19``, ``cond20``, ``cond27``,
    ``cond28``, ``det_direct`` (its absolute value is the direct measure), ``det_inverse``
    (m^3), ``direct_sigma_min``, ``direct_condition`` (2-norm, of J_p),
    ``platform_to_joint_condition`` (2-norm, of J_theta^-1 J_p, 1/m units cancel; inf at type
    1), ``measure`` (the singularity measure min(min_i leg_measure_i, sigma_min(J_p)),
    dimensionless in [0, 1]: 0 exactly at a singularity of either type, below
    :data:`MEASURE_MIN` near one, which the condition numbers can miss), ``det_intermediate_direct``
    (m^3), ``status``. ``tol``: the tolerance used.
    The intermediate conditions (26)-(28) are reported as the paper states them; they are not
    the Delta's singularities in general (erratum 6). The paper defines them for its robot only:
    for a robot with general legs ``cond26``, ``cond27``, ``cond28`` and
    ``det_intermediate_direct`` are None (``tripod_lengths`` = |C_i - A_i| stays defined).
    """

    kind: Union[str, np.ndarray]
    leg_measure: np.ndarray
    leg_inverse: np.ndarray
    cond17: np.ndarray
    cond18: np.ndarray
    cond19: np.ndarray
    cond20: np.ndarray
    cond26: Optional[np.ndarray]
    cond27: Optional[np.ndarray]
    cond28: Optional[np.ndarray]
    det_direct: np.ndarray
    det_inverse: np.ndarray
    direct_sigma_min: np.ndarray
    direct_condition: np.ndarray
    platform_to_joint_condition: np.ndarray
    measure: np.ndarray
    det_intermediate_direct: Optional[np.ndarray]
    tripod_lengths: np.ndarray
    status: np.ndarray
    tol: float

    @property
    def intermediate_singular(self) -> Optional[np.ndarray]:
        """Whether the intermediate Jacobians flag the pose: (26) on some leg, (27) or (28); None
        for a robot with general legs (the paper defines them for its robot only)."""
        if self.cond26 is None:
            return None
        flagged: np.ndarray = np.any(self.cond26, axis=-1) | self.cond27 | self.cond28
        return flagged

    @property
    def measure_term(self) -> Union[str, np.ndarray]:
        """Which term of ``measure`` is the smallest, shape ``(...)`` (a str for a single pose):
        ``"leg 1"`` .. ``"leg 3"`` (that leg's |sin theta2 sin theta3|) or ``"direct"``
        (sigma_min(J_p)); ``""`` where the pose was not computed. A tie names the leg."""
        legs = np.asarray(self.leg_measure, dtype=float)
        mu = np.asarray(self.measure, dtype=float)
        leg = np.argmin(np.where(np.isnan(legs), np.inf, legs), axis=-1)
        names = np.array(["leg 1", "leg 2", "leg 3"])[leg]
        term = np.where(np.take_along_axis(legs, leg[..., None], axis=-1)[..., 0] <= mu, names, "direct")
        term = np.where(np.isnan(mu), "", term)
        return str(term) if term.ndim == 0 else term

    def summary(self) -> str:
        """A one-line reading of a single pose's verdict."""
        if np.ndim(self.kind) != 0:
            raise InputError("summary() is for a single pose; index the batch first")
        if int(self.status) != 0:
            return f"not computed: {describe(int(self.status))}"
        mu = float(self.measure)
        near = self.kind == "none" and mu < MEASURE_MIN
        parts = [f"{self.kind}, near a singularity" if near else f"{self.kind}"]
        legs = [str(i + 1) for i in range(3) if self.leg_inverse[i]]
        if legs:
            conds = []
            for i in range(3):
                if self.cond17[i]:
                    conds.append(f"(17) on leg {i + 1}")
                if self.cond18[i]:
                    conds.append(f"(18) on leg {i + 1}")
            parts.append(f"inverse-singular legs {', '.join(legs)}" + (f" [{'; '.join(conds)}]" if conds else ""))
        if self.cond19:
            parts.append("(19) all forearms along y_i")
        if self.cond20:
            parts.append("(20) all forearms in the platform plane")
        tripod = [f"(26) c_{i + 1} = 0" for i in range(3) if self.cond26 is not None and self.cond26[i]]
        tripod += ["(27) p_z = 0"] if self.cond27 else []
        tripod += ["(28) r = R, architectural"] if self.cond28 else []
        if tripod:
            parts.append("intermediate Jacobians singular: " + ", ".join(tripod))
        parts.append(f"|det J_p| = {abs(float(self.det_direct)):.3g}")
        parts.append(f"min leg measure = {float(np.min(self.leg_measure)):.3g}")
        parts.append(f"cond(J) = {float(self.platform_to_joint_condition):.3g}")
        parts.append(f"singularity measure = {mu:.3g} ({self.measure_term})")
        return "; ".join(parts)


@dataclass(frozen=True)
class Analysis:
    """The full per-pose analysis of a batch of positions on one branch (:meth:`Delta.analyse`).

    ``theta1``, ``theta2``, ``theta3``: ``(..., 3)`` rad. Per pose ``(...)``: ``det_direct``
    (det J_p), ``det_inverse`` (det J_theta, m^3), ``condition`` (2-norm condition number of
    J = J_theta^-1 J_p, infinite at type 1), ``leg_measure_min`` (the smallest |sin theta2
    sin theta3|), ``measure`` (the singularity measure min(leg_measure_min, sigma_min(J_p)),
    dimensionless in [0, 1]: 0 exactly at a singularity of either type, below
    :data:`MEASURE_MIN` near one; equal bit for bit to :attr:`Singularity.measure`),
    ``kind_code`` (uint8: 0 none, 1 inverse, 2 direct, 3 combined, 255 where the pose failed),
    ``status`` (uint8). Failed poses are NaN. ``kind`` gives the class names;
    ``near_singular`` flags the measure below :data:`MEASURE_MIN`.
    """

    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    det_direct: np.ndarray
    det_inverse: np.ndarray
    condition: np.ndarray
    leg_measure_min: np.ndarray
    measure: np.ndarray
    kind_code: np.ndarray
    status: np.ndarray

    @property
    def near_singular(self) -> np.ndarray:
        """``(...)`` bool: the singularity measure is below :data:`MEASURE_MIN` (singular poses
        included; False where the pose failed)."""
        with np.errstate(invalid="ignore"):
            near: np.ndarray = np.asarray(self.measure) < MEASURE_MIN
        return near

    @property
    def kind(self) -> np.ndarray:
        """The class of each pose by name: ``"none"``, ``"inverse"``, ``"direct"``,
        ``"combined"``, or ``"not computed"`` where the pose failed (built from ``kind_code`` on
        each access)."""
        code = np.asarray(self.kind_code)
        return np.asarray(_KIND_NAMES[np.minimum(code, len(_KINDS))]).reshape(code.shape)

    @property
    def ok(self) -> np.ndarray:
        """True where the pose was computed."""
        ok: np.ndarray = self.status == 0
        return ok


@dataclass(frozen=True)
class GridSummary:
    """What :meth:`Delta.map_grid` reduces a grid to. Counts are exact; ranges and boxes are over
    reachable (or usable) nodes, (inf, -inf) while empty.

    ``volume`` and ``usable_volume`` (m^3) count each node as one grid cell (``cell_volume``,
    NaN when some axis has a single node: then the grid is a slice and has no volume), the
    midpoint rule: they converge to the true volumes as the grid is refined.
    ``condition_histogram[k]`` counts reachable nodes with 10^(k/b) <= condition < 10^((k+1)/b),
    b = ``condition_bins_per_decade``; the last bin holds everything larger (and infinite).
    ``measure_range``: the extrema of the singularity measure; ``near_singular``: the reachable
    nodes whose measure is below :data:`MEASURE_MIN` (singular ones included), counted whatever
    ``condition_max`` is (``usable`` bounds the condition number only).
    """

    shape: tuple[int, int, int]
    step: tuple[float, float, float]
    cell_volume: float
    count: int
    reachable: int
    usable: int
    by_status: dict[int, int]
    by_kind: dict[str, int]
    reachable_box: tuple[Vec3, Vec3]
    usable_box: tuple[Vec3, Vec3]
    det_direct_range: tuple[float, float]
    det_inverse_range: tuple[float, float]
    condition_range: tuple[float, float]
    leg_measure_range: tuple[float, float]
    measure_range: tuple[float, float]
    near_singular: int
    condition_histogram: np.ndarray
    condition_bins_per_decade: int
    condition_max: float

    @property
    def volume(self) -> float:
        """Reachable volume, m^3 (reachable nodes times the cell volume). Needs at least two
        nodes along every axis (InputError otherwise: a one-node axis makes a slice)."""
        return self.reachable * self._cell()

    @property
    def usable_volume(self) -> float:
        """Volume where the condition number stays within ``condition_max``, m^3."""
        return self.usable * self._cell()

    def _cell(self) -> float:
        if math.isnan(self.cell_volume):
            raise InputError(f"a grid of shape {self.shape} has an axis of one node: it has no volume")
        return self.cell_volume


PoseLike = Union[Pose, ArrayLike]
PerLegValue = Union[float, Sequence[float], None]


def _geometry(build: Callable[[], _core.Geometry]) -> _core.Geometry:
    """Builds a core geometry, turning the core's ValueError into a GeometryError."""
    try:
        return build()
    except ValueError as e:
        field, message, leg = (tuple(e.args) + (None,))[:3]
        raise GeometryError(message, field, None if leg is None else int(leg) + 1) from None


def _nearest_ideal(legs: Sequence[Leg]) -> "Delta":
    """The paper's robot nearest to general legs: mean lengths, R and r the mean horizontal
    distances of the shoulders and platform joints from the z axis (at least the smallest length
    a geometry takes), phi_i the azimuths of the upper arms' zero directions; the default leg
    angles where those coincide."""
    a = float(np.mean([leg.upper_arm for leg in legs]))
    b = float(np.mean([leg.forearm for leg in legs]))
    shortest = float(_core.LENGTH_RANGE[0])
    R = max(float(np.mean([math.hypot(leg.shoulder[0], leg.shoulder[1]) for leg in legs])), shortest)
    r = max(float(np.mean([math.hypot(leg.platform_joint[0], leg.platform_joint[1]) for leg in legs])), shortest)
    phi = [math.atan2(leg.zero_direction[1], leg.zero_direction[0]) % (2 * math.pi) for leg in legs]
    try:
        return Delta(R, r, a, b, phi)
    except GeometryError:
        return Delta(R, r, a, b)


class Delta:
    """A rotary Delta robot (Clavel's Delta), SI units.

    Parameters
    ----------
    base_radius : float
        R, metres from the base centre O to each actuated joint A_i.
    platform_radius : float
        r, metres from the platform centre P to each forearm's platform joint C_i.
    upper_arm : float
        a = |A_i B_i|, metres.
    forearm : float
        b = |B_i C_i|, metres (the parallelogram's long side).
    leg_angles : three floats, optional
        phi_i, radians counter-clockwise from +x seen from +z; default (0, 2 pi/3, 4 pi/3).
    limits : JointLimits, optional
        actuator ranges and the passive joints' cones (:class:`~clavel.legs.JointLimits`);
        without, every angle is allowed.

    This builds the paper's robot (every leg the same, on a circle). A robot as built, with
    per-leg differences, comes from :meth:`as_built` (the build errors of each leg, in its own
    frame) or :meth:`from_legs` (three general :class:`~clavel.legs.Leg`); both run the same
    kinematics: the paper's robot is one case of the general leg model.

    Raises
    ------
    GeometryError
        a non-finite or non-positive length, coincident legs, or dimensions that cannot be
        assembled anywhere; ``.field`` names the field (``.leg`` the leg, 1-based, for a
        per-leg field). r = R is accepted and flagged by
        :meth:`is_architecturally_singular` (the paper's eq. 28).

    Examples
    --------
    >>> import clavel
    >>> robot = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8)
    >>> theta1 = robot.ik([0.05, -0.02, -0.7])
    >>> bool(abs(robot.fk(theta1) - [0.05, -0.02, -0.7]).max() < 1e-12)
    True
    """

    #: The robot file's ``name`` when the robot was read from one (:func:`clavel.load_robot`), else None.
    name: Optional[str] = None
    #: The units of the robot file it was read from, ``(length, angle)`` such as ``("mm", "deg")``
    #: (the command line's default units for it); None when it was not read from a file. The
    #: robot's own values are SI whatever this says. Robots derived from it (``with_limits``,
    #: ``as_built``) do not carry either.
    units: Optional[tuple[str, str]] = None
    #: The inertial parameters of the robot file's ``[dynamics]`` table
    #: (:class:`clavel.motion.params.DynamicParams`, docs/DYNAMICS.md), when it has one.
    dynamics: Optional[object] = None

    _g: _core.Geometry
    _nominal: "Delta | None"
    _limits: JointLimits | None
    #: (R, r, a, b, leg angles) of the paper's robot: this one's, or its nominal robot's.
    _dims: tuple[float, float, float, float, list[float]]

    def __init__(self, base_radius: float, platform_radius: float, upper_arm: float, forearm: float,
                 leg_angles: Sequence[float] | None = None, *, limits: JointLimits | None = None) -> None:
        legs = DEFAULT_LEG_ANGLES if leg_angles is None else leg_angles
        try:
            legs3 = [float(x) for x in legs]
        except (TypeError, ValueError, OverflowError):
            raise GeometryError("leg_angles must be three numbers (radians)", "leg_angles") from None
        if len(legs3) != 3:
            raise GeometryError(f"leg_angles must be three numbers, got {len(legs3)}", "leg_angles")
        values = {}
        for name, v in (("base_radius", base_radius), ("platform_radius", platform_radius),
                        ("upper_arm", upper_arm), ("forearm", forearm)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise GeometryError(f"{name} must be a number (metres), got {v!r}", name)
            try:
                values[name] = float(v)
            except OverflowError:  # an int such as 10**400
                raise GeometryError(f"{name} must be a number within the float range, got {reprlib.repr(v)}",
                                    name) from None
        g = _geometry(lambda: _core.Geometry(values["base_radius"], values["platform_radius"],
                                             values["upper_arm"], values["forearm"], legs3))
        self._init(g, None, limits)

    def _init(self, g: _core.Geometry, nominal: "Delta | None", limits: JointLimits | None) -> None:
        if limits is not None:
            if not isinstance(limits, JointLimits):
                raise GeometryError(f"limits must be a clavel.JointLimits, got {limits!r}", "limits")
            if limits.any:
                unlimited, given = g, limits  # as the lambda sees them (g is rebound, limits narrowed)
                g = _geometry(lambda: unlimited.with_limits(*given._core))
            else:
                limits = None
        self._g = g
        self._nominal = nominal
        self._limits = limits
        ideal = g.ideal
        # A robot of general legs always has its nominal robot (from_legs).
        self._dims = ideal if ideal is not None else cast("Delta", nominal)._dims

    @classmethod
    def from_legs(cls, legs: Sequence[Leg], *, limits: JointLimits | None = None,
                  nominal: "Delta | None" = None) -> "Delta":
        """A robot of three general legs (:class:`~clavel.legs.Leg`, SI units).

        ``nominal``: the paper's robot these legs were built to (its R, r, a, b and leg angles are
        what :attr:`base_radius` and the others report, and what exporters that cannot express
        per-leg values write); by default the ideal robot nearest to the legs: mean lengths, R_i
        and r_i the horizontal distances of A_i and c_i from the axis, phi_i the shoulders'
        directions. Raises GeometryError naming the leg and the field."""
        legs = tuple(legs)
        if len(legs) != 3 or not all(isinstance(leg, Leg) for leg in legs):
            raise GeometryError(f"legs must be three clavel.Leg, got {legs!r}", "legs")
        g = _geometry(lambda: _core.Geometry.from_legs([leg._core_args() for leg in legs]))
        if nominal is None:
            nominal = _nearest_ideal(legs)
        elif not isinstance(nominal, Delta) or not nominal.is_ideal:
            raise GeometryError("nominal must be an ideal clavel.Delta (the paper's robot)", "nominal")
        robot = cls.__new__(cls)
        robot._init(g, nominal.without_limits(), limits)
        return robot

    def as_built(self, *, upper_arm: PerLegValue = None, forearm: PerLegValue = None,
                 zero_offset: PerLegValue = None, shoulder_offset: PerLegVector | None = None,
                 platform_joint_offset: PerLegVector | None = None, axis_tilt: PerLegVector | None = None,
                 limits: JointLimits | None | Literal["keep"] = "keep") -> "Delta":
        """This robot as built: each argument one value for every leg or three, one per leg
        (``None`` leaves it as it is), applied to this robot's legs in their own frames by
        :meth:`clavel.legs.Leg.deviated`: ``upper_arm``, ``forearm`` (m), ``zero_offset`` (rad, the
        encoder zero), ``shoulder_offset`` and ``platform_joint_offset`` ((dx, dy, dz) m along
        x_i, y_i, z_i), ``axis_tilt`` ((alpha, beta) rad). The nominal robot stays this one's.
        ``limits``: kept by default."""
        per = {
            "upper_arm": per_leg(upper_arm, "upper_arm"),
            "forearm": per_leg(forearm, "forearm"),
            "zero_offset": per_leg(zero_offset, "zero_offset"),
            "shoulder_offset": per_leg(shoulder_offset, "shoulder_offset", width=3),
            "platform_joint_offset": per_leg(platform_joint_offset, "platform_joint_offset", width=3),
            "axis_tilt": per_leg(axis_tilt, "axis_tilt", width=2),
        }
        legs = []
        for i, leg in enumerate(self.legs):
            kw: dict[str, Any] = {k: v[i] for k, v in per.items() if v is not None and v[i] is not None}
            try:
                legs.append(leg.deviated(**kw) if kw else leg)  # a leg without errors keeps its bits
            except GeometryError as e:
                raise GeometryError(f"leg {i + 1} {e}", e.field, i + 1) from None
        return Delta.from_legs(legs, nominal=self.nominal,
                               limits=self._limits if limits == "keep" else limits)

    def in_convention(self, name: Any, shoulder_height: float | None = None) -> "ConventionView":
        """This robot spoken to in another tool's convention (``"klipper"``, ``"tutorial"``, ...,
        or a :class:`~clavel.conventions.Convention`; docs/CONVENTIONS.md, "Conventions of
        poses"): an :class:`~clavel.conventions.InConvention` whose ``ik``, ``fk``, ``jacobians``,
        ``joint_rates``, ``platform_velocity``, ``joint_torques`` and ``platform_force`` take and
        give that convention's positions, angles, leg order, velocities and forces (SI units).
        ``shoulder_height`` (m): the shoulders' height above the bed, for a bed frame (Klipper, RRF)."""
        if _convention_view is None:  # pragma: no cover - ``import clavel`` imports clavel.conventions
            raise RuntimeError("Delta.in_convention needs clavel.conventions: import clavel")
        return _convention_view(self, name, shoulder_height)

    def with_limits(self, limits: JointLimits | None) -> "Delta":
        """This robot with joint limits (``None``: without any)."""
        robot = Delta.__new__(Delta)
        base = self._g if self._limits is None else self.without_limits()._g
        robot._init(base, self._nominal, limits)
        return robot

    def without_limits(self) -> "Delta":
        """This robot without joint limits."""
        if self._limits is None:
            return self
        if self.is_ideal:
            return Delta(*self._dims[:4], self._dims[4])
        return Delta.from_legs(self.legs, nominal=self._nominal)

    # -- the geometry -------------------------------------------------------------------------
    @property
    def is_ideal(self) -> bool:
        """Whether this is the paper's robot (built from R, r, a, b and the leg angles), rather
        than one with general legs."""
        return self._g.ideal is not None

    @property
    def nominal(self) -> "Delta":
        """The paper's robot this one was built to (itself, without limits, when ideal)."""
        return self.without_limits() if self._nominal is None else self._nominal

    @property
    def legs(self) -> tuple[Leg, Leg, Leg]:
        """The three legs in the general model (:class:`~clavel.legs.Leg`, SI units)."""
        first, second, third = (Leg(_vec3(s, "shoulder"), _vec3(k, "axis"), _vec3(u, "zero_direction"), a, b,
                                    _vec3(c, "platform_joint"))
                                for s, k, u, a, b, c in self._g.legs)
        return first, second, third

    @property
    def limits(self) -> JointLimits | None:
        """The joint limits, or None."""
        return self._limits

    @property
    def reach(self) -> float:
        """The largest a_i + b_i, metres."""
        return self._g.reach

    @property
    def base_radius(self) -> float:
        """R, metres (of the nominal robot for general legs)."""
        return self._dims[0]

    @property
    def platform_radius(self) -> float:
        """r, metres (of the nominal robot for general legs)."""
        return self._dims[1]

    @property
    def upper_arm(self) -> float:
        """a, metres (of the nominal robot for general legs)."""
        return self._dims[2]

    @property
    def forearm(self) -> float:
        """b, metres (of the nominal robot for general legs)."""
        return self._dims[3]

    @property
    def leg_angles(self) -> tuple[float, float, float]:
        """phi_i, radians counter-clockwise from +x (of the nominal robot for general legs)."""
        return _vec3(self._dims[4], "leg_angles")

    def is_architecturally_singular(self, tol: float = DEFAULT_TOLERANCE) -> bool:
        """The architectural check of eq. (28): |R - r| <= tol max(R, r); False for general legs
        (the paper's statement is about its robot)."""
        return self._g.is_architecturally_singular(_tolerance(tol))

    def _require_ideal(self, what: str) -> None:
        if not self.is_ideal:
            raise NotIdealError(f"{what} is defined by the paper for its robot (equal legs on a circle); "
                                f"this robot has general (as-built) legs")

    def __repr__(self) -> str:
        lim = "" if self._limits is None else f", limits={self._limits!r}"
        if self.is_ideal:
            legs = ", ".join(f"{x:.6g}" for x in self.leg_angles)
            return (f"Delta(base_radius={self.base_radius!r}, platform_radius={self.platform_radius!r}, "
                    f"upper_arm={self.upper_arm!r}, forearm={self.forearm!r}, leg_angles=({legs}){lim})")
        return f"Delta.from_legs({list(self.legs)!r}, nominal={self._nominal!r}{lim})"

    def _key(self) -> tuple[tuple[float, float, float, float, list[float]] | None, list[_core.LegOut] | None,
                            JointLimits | None]:
        return (self._g.ideal, self._g.legs if self._g.ideal is None else None, self._limits)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Delta) and self._key() == other._key()

    def __hash__(self) -> int:
        ideal, legs, limits = self._key()
        return hash((repr(ideal), repr(legs), repr(limits)))

    # -- inverse kinematics -------------------------------------------------------------------
    @overload
    def ik(self, p: ArrayLike, branch: BranchLike = ..., *, return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def ik(self, p: ArrayLike, branch: BranchLike = ..., *,
           return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def ik(self, p: ArrayLike, branch: BranchLike = "out", *,
           return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """Actuated angles theta1 (rad, in (-pi, pi]) placing the platform centre at ``p`` (m).

        ``p``: ``(..., 3)``; returns theta1 ``(..., 3)``, and with ``return_status=True`` also the
        status ``(...)``. ``branch``: see :func:`branch_index` (default every knee out).
        """
        flat, lead = _prepare(p, "p", rows_may_fail=True)
        theta, status, miss = _core.ik_theta1(self._g, flat, branch_index(branch))
        (theta,), status = _finish([theta.reshape(lead + (3,))], status, miss, lead,
                                   "inverse kinematics", "p", flat, return_status)
        return (theta, status) if return_status else theta

    def ik_branches(self, p: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """theta1 on all 8 branches: ``(theta1 (..., 8, 3), status (..., 8))``, branch k at index k.

        Never raises for unreachable poses (an unreachable branch is NaN with its status).
        """
        flat, lead = _prepare(p, "p", rows_may_fail=True)
        thetas, statuses = [], []
        for k in range(8):
            theta, status, _ = _core.ik_theta1(self._g, flat, k)
            thetas.append(theta.reshape(lead + (3,)))
            statuses.append(status.reshape(lead))
        return np.stack(thetas, axis=-2), np.stack(statuses, axis=-1)

    def chain(self, p: ArrayLike, branch: BranchLike = "out") -> Pose:
        """The full chain at platform position ``p`` (m): theta1, theta2, theta3 of every leg."""
        flat, lead = _prepare(p, "p", rows_may_fail=True)
        index = branch_index(branch)
        t1, t2, t3, status, miss = _core.ik_chain(self._g, flat, index)
        shape = lead + (3,)
        _, status = _finish([], status, miss, lead, "inverse kinematics", "p", flat, True)
        return Pose(p=flat.reshape(shape).copy(), theta1=t1.reshape(shape), theta2=t2.reshape(shape),
                    theta3=t3.reshape(shape), branch=np.full(lead, index, dtype=np.uint8), status=status)

    # -- direct kinematics --------------------------------------------------------------------
    @overload
    def fk(self, theta1: ArrayLike, assembly: str = ..., *, return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def fk(self, theta1: ArrayLike, assembly: str = ..., *,
           return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def fk(self, theta1: ArrayLike, assembly: str = "below", *,
           return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """Platform position p (m) from the actuated angles ``theta1`` (rad), ``(..., 3)``.

        ``assembly``: ``"below"`` (default) or ``"above"`` the plane of the three sphere
        centres S_i = B_i - r u_i (erratum 5).
        """
        flat, lead = _prepare(theta1, "theta1", rows_may_fail=True)
        p, status, miss = _core.fk_position(self._g, flat, _above(assembly))
        (p,), status = _finish([p.reshape(lead + (3,))], status, miss, lead, "direct kinematics",
                               "theta1", flat, return_status)
        return (p, status) if return_status else p

    def fk_chain(self, theta1: ArrayLike, assembly: str = "below") -> Pose:
        """The full chain from the actuated angles: p, and theta2, theta3 with each leg's knee."""
        flat, lead = _prepare(theta1, "theta1", rows_may_fail=True)
        p, t2, t3, branch, status, miss = _core.fk_chain(self._g, flat, _above(assembly))
        shape = lead + (3,)
        _, status = _finish([], status, miss, lead, "direct kinematics", "theta1", flat, True)
        theta = flat.reshape(shape).copy()
        theta[status != 0] = np.nan
        return Pose(p=p.reshape(shape), theta1=theta, theta2=t2.reshape(shape), theta3=t3.reshape(shape),
                    branch=branch.reshape(lead), status=status)

    @overload
    def assembly_of(self, theta1: ArrayLike, p: ArrayLike, *,
                    return_status: Literal[False] = ...) -> Union[str, np.ndarray]: ...

    @overload
    def assembly_of(self, theta1: ArrayLike, p: ArrayLike, *,
                    return_status: Literal[True]) -> tuple[Union[str, np.ndarray], np.ndarray]: ...

    def assembly_of(self, theta1: ArrayLike, p: ArrayLike, *,
                    return_status: bool = False) -> Union[str, np.ndarray, tuple[Union[str, np.ndarray], np.ndarray]]:
        """``"below"`` or ``"above"``: in which assembly mode ``p`` lies for ``theta1``.

        A batch gives ``"not computed"`` where the direct kinematics has no solution for
        ``theta1`` (with its status; ``return_status=True`` returns ``(names, status)``).
        """
        t, lead = _prepare(theta1, "theta1", rows_may_fail=True)
        q, lead_p = _prepare(p, "p", rows_may_fail=True)
        if lead != lead_p:
            raise InputError(f"theta1 and p must have the same shape, got {lead} and {lead_p}")
        above, status = _core.assembly_mode(self._g, t, q)
        names = np.where(above.reshape(lead) == 1, "above", "below").astype("<U12")
        (names,), status = _finish([names], status, None, lead, "assembly mode", "theta1", t, return_status)
        names[status != 0] = "not computed"
        named: Union[str, np.ndarray] = str(names) if lead == () else names
        return (named, status) if return_status else named

    # -- the virtual tripod (section 5) --------------------------------------------------------
    def tripod_lengths(self, p: ArrayLike) -> np.ndarray:
        """The lengths c_i = |A_i C_i| (m) of the virtual tripod at ``p``, ``(..., 3)``."""
        self._require_ideal("the virtual tripod")
        return self.intermediate_jacobians(p).lengths

    @overload
    def tripod_fk(self, lengths: ArrayLike, assembly: str = ..., *,
                  return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def tripod_fk(self, lengths: ArrayLike, assembly: str = ..., *,
                  return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def tripod_fk(self, lengths: ArrayLike, assembly: str = "below", *,
                  return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """The virtual tripod's direct kinematics, the paper's closed form (29)-(30).

        NOT the Delta's direct kinematics from theta1 (use :meth:`fk`): the lengths c_i depend
        on the passive angles (eq. 31). ``assembly`` chooses the sign of p_z. The closed form
        divides by e2 = 2 (k1 - k3) and e3 e5 - e2 e6 (eq. 32): it is degenerate at r = R, and
        also for leg layouts with cos phi_1 = cos phi_3 (e.g. 60/180/300 degrees), where the
        tripod itself is regular; :class:`AssemblyError` with reason
        ``"closed_form_degenerate"`` says so.
        """
        self._require_ideal("the virtual tripod's closed form (29)")
        flat, lead = _prepare(lengths, "lengths", rows_may_fail=True)
        p, status, miss = _core.tripod_position(self._g, flat, _above(assembly))
        (p,), status = _finish([p.reshape(lead + (3,))], status, miss, lead, "tripod closed form",
                               "lengths", flat, return_status)
        return (p, status) if return_status else p

    def intermediate_jacobians(self, p: ArrayLike) -> IntermediateJacobians:
        """The intermediate Jacobians J^p, J^c at platform position ``p`` (any p: no IK needed).
        The paper's robot only (:class:`~clavel.errors.NotIdealError` for general legs)."""
        self._require_ideal("the intermediate Jacobians")
        flat, lead = _prepare(p, "p")
        direct, inverse, legs, lengths, det = _core.intermediate(self._g, flat)
        return IntermediateJacobians(direct=direct.reshape(lead + (3, 3)),
                                     inverse=_diag(inverse.reshape(lead + (3,))),
                                     legs=legs.reshape(lead + (3, 3)), lengths=lengths.reshape(lead + (3,)),
                                     det_direct=_scalar(det.reshape(lead)))

    # -- Jacobians and the maps ------------------------------------------------------------------
    def _pose_args(self, pose: PoseLike, branch: BranchLike | _PoseBranch) -> tuple[
            np.ndarray, tuple[int, ...], int, np.ndarray | None, np.ndarray | None, np.ndarray]:
        """(flat p, lead shape, branch index, flat theta1 or None, prior status or None, the p to
        show in a message)."""
        if isinstance(pose, Pose):
            if branch is not _POSE_BRANCH:
                raise InputError(f"branch={branch!r} applies to positions: a Pose keeps the branch it "
                                 f"was solved on (its theta1), so pass the Pose alone")
            prior = _pose_status(pose)  # NaN in a failed pose is expected; in an ok one, an input error
            fields = _pose_fields(pose)[0]
            flat, lead = np.ascontiguousarray(np.nan_to_num(fields["p"]).reshape(-1)), fields["p"].shape[:-1]
            theta = np.ascontiguousarray(np.nan_to_num(fields["theta1"]).reshape(-1))
            return flat, lead, 0, theta, prior, fields["p"]
        flat, lead = _prepare(pose, "p", rows_may_fail=True)
        index = branch_index("out" if isinstance(branch, _PoseBranch) else branch)
        return flat, lead, index, None, None, flat

    @staticmethod
    def _merge(status: np.ndarray, prior: np.ndarray | None, lead: tuple[int, ...]) -> np.ndarray:
        status = status.reshape(lead)
        if prior is None:
            return status
        return np.where(prior != 0, prior, status).astype(np.uint8)

    def jacobians(self, pose: PoseLike, branch: BranchLike | _PoseBranch = _POSE_BRANCH) -> Jacobians:
        """J_p (eq. 14) and J_theta (eq. 15) at ``pose``: a :class:`Pose` (from :meth:`chain` or
        :meth:`fk_chain`, which keeps its own branch: ``branch`` is then an error) or platform
        positions ``(..., 3)`` solved on ``branch`` (default knee out)."""
        flat, lead, index, theta, prior, shown = self._pose_args(pose, branch)
        direct, inverse, status = _core.jacobians(self._g, flat, index, theta)
        status = self._merge(status, prior, lead)
        if lead == ():
            _raise_for(status, None, "Jacobians", "p", shown)
        direct = direct.reshape(lead + (3, 3))
        inverse = _diag(inverse.reshape(lead + (3,)))
        direct[status != 0] = np.nan
        inverse[status != 0] = np.nan
        return Jacobians(direct=direct, inverse=inverse, status=status)

    def _map(self, which: str, pose: PoseLike, x: ArrayLike, name: str, branch: BranchLike | _PoseBranch,
             return_status: bool) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        flat, lead, index, theta, prior, shown = self._pose_args(pose, branch)
        xs, lead_x = _prepare(x, name, rows_may_fail=True)
        if lead_x != lead:
            try:
                xs = np.ascontiguousarray(np.broadcast_to(xs.reshape(lead_x + (3,)), lead + (3,)).reshape(-1))
            except ValueError:
                raise InputError(f"{name} of shape {lead_x + (3,)} does not broadcast to the poses' shape "
                                 f"{lead + (3,)}") from None
        y, status = _core.apply_map(self._g, flat, index, which, xs, theta)
        status = self._merge(status, prior, lead)
        # A pose whose vector is not finite fails as NON_FINITE_INPUT (the core maps it as given).
        bad_x = ~np.isfinite(xs.reshape(lead + (3,))).all(axis=-1)
        status = np.where((status == 0) & bad_x, np.uint8(Reason.NON_FINITE_INPUT), status).astype(np.uint8)
        y = y.reshape(lead + (3,))
        y[status != 0] = np.nan
        (y,), status = _finish([y], status, None, lead, which.replace("_", " "), "p", shown, return_status)
        return (y, status) if return_status else y

    @overload
    def joint_rates(self, pose: PoseLike, velocity: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                    return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def joint_rates(self, pose: PoseLike, velocity: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                    return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def joint_rates(self, pose: PoseLike, velocity: ArrayLike, branch: BranchLike | _PoseBranch = _POSE_BRANCH, *,
                    return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """theta1_dot = J_theta^-1 J_p v (rad/s) for platform velocity ``velocity`` (m/s)."""
        return self._map("joint_rates", pose, velocity, "velocity", branch, return_status)

    @overload
    def platform_velocity(self, pose: PoseLike, theta1_dot: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                          return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def platform_velocity(self, pose: PoseLike, theta1_dot: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                          return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def platform_velocity(self, pose: PoseLike, theta1_dot: ArrayLike,
                          branch: BranchLike | _PoseBranch = _POSE_BRANCH, *,
                          return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """v = J_p^-1 J_theta theta1_dot (m/s) for joint rates ``theta1_dot`` (rad/s)."""
        return self._map("platform_velocity", pose, theta1_dot, "theta1_dot", branch, return_status)

    @overload
    def joint_torques(self, pose: PoseLike, force: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                      return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def joint_torques(self, pose: PoseLike, force: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                      return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def joint_torques(self, pose: PoseLike, force: ArrayLike, branch: BranchLike | _PoseBranch = _POSE_BRANCH, *,
                      return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """tau = J_theta J_p^-T F (N m): actuator torques for which the platform applies ``force`` (N)
        (virtual work tau . theta1_dot = F . v). To hold a load W acting on the platform, use F = -W."""
        return self._map("joint_torques", pose, force, "force", branch, return_status)

    @overload
    def platform_force(self, pose: PoseLike, torque: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                       return_status: Literal[False] = ...) -> np.ndarray: ...

    @overload
    def platform_force(self, pose: PoseLike, torque: ArrayLike, branch: BranchLike | _PoseBranch = ..., *,
                       return_status: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...

    def platform_force(self, pose: PoseLike, torque: ArrayLike, branch: BranchLike | _PoseBranch = _POSE_BRANCH, *,
                       return_status: bool = False) -> Union[np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """F = J_p^T J_theta^-1 tau (N): the force the platform applies for actuator torques (N m)."""
        return self._map("platform_force", pose, torque, "torque", branch, return_status)

    # -- batch analysis -----------------------------------------------------------------------
    def analyse(self, p: ArrayLike, branch: BranchLike = "out", tol: float = DEFAULT_TOLERANCE) -> Analysis:
        """The full analysis at every position of ``p`` ``(..., 3)``: angles, both determinants,
        the condition number, the smallest leg measure, the singularity measure (``measure``,
        shape ``(...)``, dimensionless in [0, 1], 0 at a singularity of either type, below
        :data:`MEASURE_MIN` near one) and the class, from the core's batch kernel on all
        threads (:func:`clavel.set_num_threads`); see :class:`Analysis`. Never raises for
        failed poses, also for one pose: read ``status``. Equal, pose by pose, to :meth:`chain`,
        :meth:`jacobians` and :meth:`singularity`."""
        flat, lead = _prepare(p, "p", rows_may_fail=True)
        d = _core.analyse(self._g, flat, branch_index(branch), _tolerance(tol))
        return Analysis(
            theta1=d["theta1"].reshape(lead + (3,)), theta2=d["theta2"].reshape(lead + (3,)),
            theta3=d["theta3"].reshape(lead + (3,)), det_direct=d["det_direct"].reshape(lead),
            det_inverse=d["det_inverse"].reshape(lead), condition=d["condition"].reshape(lead),
            leg_measure_min=d["leg_measure_min"].reshape(lead), measure=d["measure"].reshape(lead),
            kind_code=d["kind"].reshape(lead),
            status=d["status"].reshape(lead))

    def map_grid(self, x: tuple[float, float, int], y: tuple[float, float, int], z: tuple[float, float, int],
                 branch: BranchLike = "out", tol: float = DEFAULT_TOLERANCE, condition_max: float | None = None,
                 progress: Callable[[int, int], object] | None = None) -> "GridSummary":
        """The full analysis at every node of a regular grid, reduced as it streams.

        ``x``, ``y``, ``z``: ``(lo, hi, n)`` each (m; n nodes from lo to hi inclusive, n >= 1;
        at most :data:`MAX_GRID_NODES` nodes in all, else :class:`~clavel.errors.InputError`).
        Memory stays constant whatever the number of nodes (the core reduces each chunk into
        counts, extrema and a histogram). ``condition_max``: the bound on the condition number
        of J = J_theta^-1 J_p that makes a node "usable" (the singularity measure is summarised
        apart: ``measure_range``, ``near_singular``). ``progress(done, total)`` is called
        after each wave of nodes; Ctrl-C interrupts. Returns a :class:`GridSummary`.
        """
        axes = []
        for name, spec in (("x", x), ("y", y), ("z", z)):
            try:
                lo, hi, n = spec
            except (TypeError, ValueError):
                raise InputError(f"{name} must be (lo, hi, n), got {spec!r}") from None
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
                raise InputError(f"{name}: the node count must be an integer >= 1, got {n!r}")
            lo, hi = float(lo), float(hi)
            if not (math.isfinite(lo) and math.isfinite(hi)) or (n > 1 and not hi > lo):
                raise InputError(f"{name}: need finite lo < hi, got ({lo}, {hi})")
            axes.append((lo, (hi - lo) / (n - 1) if n > 1 else 0.0, int(n)))
        nodes = math.prod(a[2] for a in axes)
        if nodes > MAX_GRID_NODES:
            raise InputError(f"a grid of {' x '.join(str(a[2]) for a in axes)} = {nodes} nodes: at most "
                             f"{MAX_GRID_NODES} nodes (clavel.robot.MAX_GRID_NODES)")
        if not all(math.isfinite(a[1]) for a in axes):
            raise InputError("the grid's spacing (hi - lo) / (n - 1) overflows: use a smaller range")
        cmax = math.inf if condition_max is None else float(condition_max)
        if not cmax >= 1.0:
            raise InputError(f"condition_max must be >= 1 (a condition number), got {condition_max!r}")
        d = _core.map_grid(self._g, [a[0] for a in axes], [a[1] for a in axes], [a[2] for a in axes],
                           branch_index(branch), _tolerance(tol), cmax, progress)
        # A volume needs cells: with one node along some axis the grid is a slice, not a volume.
        cell = math.prod(step for _, step, _n in axes) if all(n > 1 for _, _, n in axes) else math.nan
        (x0, dx, nx), (y0, dy, ny), (z0, dz, nz) = axes
        return GridSummary(
            shape=(nx, ny, nz), step=(dx, dy, dz), cell_volume=cell,
            count=d["count"], reachable=d["reachable"], usable=d["usable"],
            by_status=dict(d["by_status"]), by_kind=dict(zip(_KINDS, d["by_kind"])),
            reachable_box=(_vec3(d["reachable_min"], "reachable_min"), _vec3(d["reachable_max"], "reachable_max")),
            usable_box=(_vec3(d["usable_min"], "usable_min"), _vec3(d["usable_max"], "usable_max")),
            det_direct_range=_pair(d["det_direct_range"]), det_inverse_range=_pair(d["det_inverse_range"]),
            condition_range=_pair(d["condition_range"]), leg_measure_range=_pair(d["leg_measure_range"]),
            measure_range=_pair(d["measure_range"]), near_singular=d["near_singular"],
            condition_histogram=np.asarray(d["condition_histogram"], dtype=np.int64),
            condition_bins_per_decade=d["condition_bins_per_decade"], condition_max=cmax,
        )

    # -- singularities -----------------------------------------------------------------------
    def singularity(self, pose: PoseLike, branch: BranchLike | _PoseBranch = _POSE_BRANCH,
                    tol: float = DEFAULT_TOLERANCE) -> Singularity:
        """Classifies ``pose`` (a :class:`Pose`, which keeps its own branch, or positions
        ``(..., 3)`` on ``branch``, default knee out).

        ``tol`` (default 1e-6) applies to the dimensionless measures listed in
        ``docs/CONVENTIONS.md``; the measures themselves are returned for a graded answer.
        """
        flat, lead, index, theta, prior, shown = self._pose_args(pose, branch)
        d = _core.classify(self._g, flat, index, _tolerance(tol), theta)
        status = self._merge(d["status"], prior, lead)
        if lead == ():
            _raise_for(status, None, "singularity classification", "p", shown)
        ok = status == 0
        leg = lead + (3,)

        def per_pose(name: str, boolean: bool = False) -> Any:
            """A per-pose column, a Python scalar for a single pose (:func:`_scalar`)."""
            v = d[name].reshape(lead)
            v = v.astype(bool) if boolean else np.where(ok, v, np.nan)
            return _scalar(v)

        def per_leg(name: str, boolean: bool = False) -> np.ndarray:
            v = d[name].reshape(leg)
            return v.astype(bool) if boolean else np.where(ok[..., None], v, np.nan)

        ideal = self.is_ideal
        kind = np.asarray(_KINDS, dtype=object)[d["kind"].reshape(lead)]
        kind = np.where(ok, kind, "not computed")
        return Singularity(
            kind=str(kind) if lead == () else kind.astype(str),
            leg_measure=per_leg("leg_measure"), leg_inverse=per_leg("leg_inverse", True),
            cond17=per_leg("cond17", True), cond18=per_leg("cond18", True), cond19=per_pose("cond19", True),
            cond20=per_pose("cond20", True), cond26=per_leg("cond26", True) if ideal else None,
            cond27=per_pose("cond27", True) if ideal else None,
            cond28=per_pose("cond28", True) if ideal else None, det_direct=per_pose("det_direct"),
            det_inverse=per_pose("det_inverse"), direct_sigma_min=per_pose("direct_sigma_min"),
            direct_condition=per_pose("direct_condition"),
            platform_to_joint_condition=per_pose("platform_to_joint_condition"),
            measure=per_pose("measure"),
            det_intermediate_direct=per_pose("det_intermediate_direct") if ideal else None,
            tripod_lengths=per_leg("tripod_lengths"), status=status, tol=float(tol),
        )


def _tolerance(tol: float) -> float:
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.integer, np.floating)):
        raise InputError(f"tol must be a finite number >= 0, got {tol!r}")
    t = float(tol)
    if not (math.isfinite(t) and t >= 0.0):
        raise InputError(f"tol must be a finite number >= 0, got {tol!r}")
    return t


def _pair(v: Sequence[float]) -> tuple[float, float]:
    """The core's (lo, hi) list as a tuple."""
    lo, hi = v
    return lo, hi


def _diag(d: np.ndarray) -> np.ndarray:
    out = np.zeros(d.shape + (3,))
    idx = np.arange(3)
    out[..., idx, idx] = d
    return out


def _scalar(v: np.ndarray) -> Any:
    """A 0-d array as a Python scalar; other arrays unchanged (Any: an array or a Python scalar)."""
    return v.item() if isinstance(v, np.ndarray) and v.ndim == 0 else v


# -- a robot spoken to in a convention: clavel.conventions.InConvention ----------------------------
class ConventionView(Protocol):
    """What :meth:`Delta.in_convention` returns (:class:`clavel.conventions.InConvention`), by what
    it does: clavel.conventions builds on this module, which therefore does not import it."""

    robot: Delta
    #: The :class:`~clavel.conventions.Convention` (a name given to in_convention is looked up).
    convention: Any
    shoulder_height: float | None

    def ik(self, position: ArrayLike, branch: BranchLike = "out", *, return_status: bool = False) -> Any: ...

    def fk(self, angles: ArrayLike, assembly: str = "below", *, return_status: bool = False) -> Any: ...

    def jacobians(self, position: ArrayLike, branch: BranchLike = "out") -> tuple[np.ndarray, np.ndarray]: ...

    def joint_rates(self, position: ArrayLike, velocity: ArrayLike, branch: BranchLike = "out") -> np.ndarray: ...

    def platform_velocity(self, position: ArrayLike, rates: ArrayLike, branch: BranchLike = "out") -> np.ndarray: ...

    def joint_torques(self, position: ArrayLike, force: ArrayLike, branch: BranchLike = "out") -> np.ndarray: ...

    def platform_force(self, position: ArrayLike, torques: ArrayLike, branch: BranchLike = "out") -> np.ndarray: ...


#: How :meth:`Delta.in_convention` builds its view: set by clavel.conventions when it is imported
#: (:func:`set_convention_view`), as ``import clavel`` does.
_convention_view: Callable[[Delta, Any, Optional[float]], ConventionView] | None = None


def set_convention_view(factory: Callable[[Delta, Any, Optional[float]], ConventionView]) -> None:
    """Sets what :meth:`Delta.in_convention` returns: ``factory(robot, convention, shoulder_height)``
    (clavel.conventions sets :class:`~clavel.conventions.InConvention`)."""
    global _convention_view
    _convention_view = factory
