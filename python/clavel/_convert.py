"""What every conversion to and from another tool's parameters shares: the paper's, Williams' and
the tutorial code's (:mod:`clavel.conventions`) and the firmwares' (:mod:`clavel.firmware`).

* exact decimals: :class:`Exact`, a float that keeps the decimal it was read as (or the clavel
  length an exporter computed it from), :func:`decimal_of`, the :data:`EXACT` context, and
  millimetres with every digit (:func:`mm_text`, :func:`mm`);
* checks of the input: :func:`positive_number`, :func:`require_default_legs`, :func:`array3`;
* what a target cannot express: :class:`DroppedParameterWarning` and :func:`warn_dropped`, one
  warning per per-leg difference and per joint limit it drops, in the terms of
  :func:`clavel.robotfile.leg_differences`. An exporter never averages.
"""

from __future__ import annotations

import math
import warnings
from decimal import MAX_EMAX, MAX_PREC, MIN_EMIN, Context, Decimal, DivisionByZero, Inexact, InvalidOperation
from typing import Callable, Mapping, Sequence, Union, cast

import numpy as np

from .errors import InputError
from .legs import JointLimits
from .robot import DEFAULT_LEG_ANGLES, ArrayLike, Delta, as_vectors
from .robotfile import LegDifference, decimal_text, leg_differences, quantity_text, rad_to_deg_text

__all__ = ["SQRT3", "COS30", "SIN30", "EXACT", "Exact", "decimal_of", "mm_text", "mm", "positive_number",
           "array3", "has_default_legs", "require_default_legs", "DroppedParameterWarning", "warn_dropped"]

SQRT3 = math.sqrt(3.0)
COS30, SIN30 = SQRT3 / 2.0, 0.5
# Tolerance (rad) for "this robot has clavel's default leg angles".
_LEG_ANGLE_TOL = 1e-12
#: Decimal arithmetic without rounding: sums, differences and powers of ten of decimals are exact
#: (and a rounding would raise Inexact).
EXACT = Context(prec=MAX_PREC, Emax=MAX_EMAX, Emin=MIN_EMIN, traps=[Inexact, InvalidOperation, DivisionByZero])


class Exact(float):
    """A float that remembers the exact value behind it, so that converting it back is exact.

    ``tag`` says what ``exact`` is: ``"decimal"``, the Decimal of the number as a file wrote it; or
    an exported parameter such as ``"williams.s_B"``, with ``exact`` the clavel length (a float)
    it was computed from. It is a float in every other respect; arithmetic gives plain floats.
    """

    __slots__ = ("tag", "exact")
    tag: str
    exact: Union[Decimal, float]

    def __new__(cls, value: float, tag: str, exact: Union[Decimal, float]) -> "Exact":
        self = super().__new__(cls, value)
        self.tag, self.exact = tag, exact
        return self

    def __reduce__(self) -> tuple[type[Exact], tuple[float, str, Union[Decimal, float]]]:
        # Copies and pickles keep what it carries.
        return Exact, (float(self), self.tag, self.exact)


def decimal_of(value: float) -> Decimal:
    """The decimal a number stands for: as written in the file it was read from, else its shortest
    decimal (``repr``)."""
    if isinstance(value, Exact) and value.tag == "decimal":
        return cast(Decimal, value.exact)
    return Decimal(repr(float(value)))


def mm_text(metres: float) -> str:
    """metres -> the decimal text of millimetres, every digit exact (0.3 -> "300.0")."""
    return decimal_text(Decimal(repr(float(metres))).scaleb(3, EXACT))


def mm(metres: float) -> float:
    """metres -> millimetres, exact in decimal (0.3 m is 300.0 mm, not 300.00000000000006)."""
    return float(Decimal(repr(float(metres))).scaleb(3))


def array3(x: ArrayLike, name: str) -> np.ndarray:
    """A copy of ``x`` as float64 (..., 3) (:func:`clavel.robot.as_vectors`)."""
    return as_vectors(x, name).copy()


def positive_number(value: float, name: str, unit: str) -> float:
    """``value`` as a float, or an InputError naming ``name`` unless it is finite and > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number ({unit}), got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} must be a finite number > 0 ({unit}), got {value!r}")
    return v


def has_default_legs(robot: Delta) -> bool:
    """Whether the robot's legs are at clavel's default angles 0, 120, 240 degrees."""
    return all(abs(a - b) <= _LEG_ANGLE_TOL for a, b in zip(robot.leg_angles, DEFAULT_LEG_ANGLES))


def require_default_legs(robot: Delta, who: str) -> None:
    """An InputError naming ``who`` (a target with its legs at fixed angles) unless the robot's
    legs are at clavel's default angles."""
    if not has_default_legs(robot):
        legs = ", ".join(rad_to_deg_text(x) for x in robot.leg_angles)
        raise InputError(f"{who} places the legs at fixed angles, which are clavel's default leg angles "
                         f"0, 120, 240 deg; this robot's leg_angles are {legs} deg")


# -- what an exporter cannot express ---------------------------------------------------------------
class DroppedParameterWarning(UserWarning):
    """An exporter's target cannot express a per-leg difference or a joint limit of the robot: it
    was written as the nominal value (or left out, for a limit).

    Attributes: ``target`` (``"paper"``, ``"williams"``, ``"tutorial"``, ``"klipper"``, ``"rrf"``,
    ``"fluidnc"``, ``"grblhal"``), ``leg`` (1-based, or None for a limit of every leg), ``field``
    (the robot-file key: ``"forearm"``, ``"zero_offset"``, ``"limits.actuator_range"``...),
    ``value`` (SI, the robot's) and ``written`` (SI, what the export holds; None for a limit left
    out).
    """

    def __init__(self, message: str, target: str, leg: int | None, field: str, value: object, written: object):
        super().__init__(message)
        self.target, self.leg, self.field, self.value, self.written = target, leg, field, value, written


def warn_dropped(robot: Delta, target: str, who: str, length_unit: str, expressible: tuple[str, ...] = (),
                 kept: Callable[[LegDifference], bool] | None = None,
                 limits_kept: Callable[[int | None, str, object], bool] | None = None,
                 hints: Mapping[str, str] | None = None) -> None:
    """One DroppedParameterWarning per leg difference (:func:`~clavel.robotfile.leg_differences`)
    outside ``expressible`` (or for which ``kept(difference)`` is false) and per joint limit of
    ``robot`` (but those for which ``limits_kept(leg, field, value)`` is true), each message
    starting with ``who`` (the target's name for people: "Klipper's rotary_delta") and, for a
    field in ``hints``, ending with its hint; lengths in ``length_unit``. The warnings point at
    the caller's caller: the user's call of the exporter."""
    for d in leg_differences(robot):
        if d.field in expressible or (kept is not None and kept(d)):
            continue
        value = quantity_text(d.value, d.unit, length_unit, against=d.nominal)
        nominal = quantity_text(d.nominal, d.unit, length_unit, against=d.value)
        hint = "" if hints is None else hints.get(d.field, "")
        message = f"{who}: leg {d.leg} {d.field} {value} differs from the nominal {nominal}: written as {nominal}{hint}"
        warnings.warn(DroppedParameterWarning(message, target, d.leg, d.field, d.value, d.nominal), stacklevel=3)
    if robot.limits is not None:
        for leg, field, limit, unit in _limit_items(robot.limits):
            if limits_kept is not None and limits_kept(leg, field, limit):
                continue
            scope = "every leg's" if leg is None else f"leg {leg}"
            shown = quantity_text(limit, unit, length_unit)
            message = f"{who}: {scope} limits.{field} {shown} has no equivalent there: dropped"
            warnings.warn(DroppedParameterWarning(message, target, leg, f"limits.{field}", limit, None), stacklevel=3)


def _limit_items(limits: JointLimits) -> list[tuple[int | None, str, object, str]]:
    """(leg or None for every leg, field, value, unit) of each limit that is set: one item when the
    legs share it, else one per leg that has it. An axis only where its cone is set."""
    defaults = JointLimits()
    items: list[tuple[int | None, str, object, str]] = []
    # (field, each leg's values or None, those of a leg without the limit, unit)
    fields: list[tuple[str, Sequence[object] | None, Sequence[object], str]] = [
        ("actuator_range", limits.actuator, ((-math.inf, math.inf),) * 3, "rad"),
        ("elbow_cone", limits.elbow_cone, (math.pi,) * 3, "rad"),
        ("platform_cone", limits.platform_cone, (math.pi,) * 3, "rad")]
    if limits.elbow_cone is not None:
        fields.append(("elbow_axis", limits.elbow_axis, defaults.elbow_axis, "-"))
    if limits.platform_cone is not None:
        fields.append(("platform_axis", limits.platform_axis, defaults.platform_axis, "-"))
    for field, values, none, unit in fields:
        if values is None or (field.endswith("_axis") and tuple(values) == tuple(none)):
            continue
        if len(set(values)) == 1:
            items.append((None, field, values[0], unit))
        else:
            items.extend((i + 1, field, v, unit) for i, v in enumerate(values) if v != none[i])
    return items
