"""What the firmware modules share: their config errors and range warnings, exact numbers as their
settings write them, the tutorial code's parameters (FluidNC's and grblHAL's) converted exactly,
the leg angles and R - r of Klipper's and RepRapFirmware's settings, and the rounding of workspace
limits (inward, to 0.001 mm)."""

from __future__ import annotations

import math
import os
import re
from decimal import Context, Decimal, InvalidOperation, localcontext
from typing import Any, Union

from .._convert import EXACT
from ..errors import GeometryError, InputError
from ..robot import Delta
from ..robotfile import exact_leg_angle, leg_differences, shortest_decimal_text

__all__ = ["Source", "FirmwareConfigError", "FirmwareRangeWarning", "FirmwareWarning", "DECIMAL", "decimal_setting", "outside",
           "finite", "side_to_radius", "radius_to_side_text", "tutorial_robot", "radius_difference",
           "firmware_leg_angles", "inward_mm", "check_shape", "bed_cylinder"]

#: A firmware config given by its text or its path.
Source = Union[str, "os.PathLike[str]"]
#: A plain decimal number as firmware settings write one (no inf, nan or underscores; ASCII digits
#: only: Python's float and Decimal would read other scripts' digits too).
DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


class FirmwareConfigError(InputError):
    """A firmware config (Klipper printer.cfg, RepRapFirmware config.g) that is not a rotary
    Delta clavel can read. The message reads ``path:line: [section] option: what is wrong``;
    attributes ``path``, ``line`` (1-based, None when the file does not have the line) and
    ``field`` (``"printer.shoulder_radius"``, ``"M669.U"``; None)."""

    def __init__(self, detail: str, path: str, line: int | None = None, field: str | None = None):
        where = path if line is None else f"{path}:{line}"
        super().__init__(f"{where}: {detail}")
        self.detail, self.path, self.line, self.field = detail, path, line, field


class FirmwareRangeWarning(UserWarning):
    """A setting outside the range the firmware accepts. FluidNC constrains such a value to its
    range (and logs it), so the robot read is the one FluidNC runs; grblHAL refuses to store it.
    Attributes ``target`` (``"fluidnc"``, ``"grblhal"``), ``field`` (the setting), ``value`` and
    ``allowed`` (lo, hi), in the setting's units."""

    def __init__(self, message: str, target: str, field: str, value: float, allowed: tuple[float, float]):
        super().__init__(message)
        self.target, self.field, self.value, self.allowed = target, field, value, allowed


class FirmwareWarning(FirmwareRangeWarning):
    """A firmware will run this robot or these poses otherwise than clavel computes them:
    RepRapFirmware's forward transform with unequal arms, its inverse past +-90 degrees,
    Klipper's forward transform once the elbows' triangle turns over, a FluidNC config of the
    older generation. A :class:`FirmwareRangeWarning`, so that the command line writes it as a
    ``clavel: warning:`` line. Attributes as there (``value``: the size of the effect, in the
    unit the message names; ``allowed``: (nan, nan) when no range applies)."""

    def __init__(self, message: str, target: str, field: str, value: float = math.nan,
                 allowed: tuple[float, float] = (math.nan, math.nan)):
        super().__init__(message, target, field, value, allowed)


def decimal_setting(text: str) -> Decimal | None:
    """The decimal a setting's text writes, or None when it is not a plain, finite number."""
    if not DECIMAL.fullmatch(text.strip()):
        return None
    try:
        d = Decimal(text.strip())
    except InvalidOperation:  # pragma: no cover - the pattern admits only numbers
        return None
    return d if math.isfinite(float(d)) else None


def outside(field: str, value: float, allowed: tuple[float, float], unit: str) -> str | None:
    """What to say of ``value`` outside ``allowed``, else None."""
    lo, hi = allowed
    return None if lo <= value <= hi else f"{field} from {lo:g} to {hi:g} {unit}; {value:g} {unit} is outside it"


def finite(value: float, name: str, positive: bool = False) -> float:
    v = float(value)
    if not math.isfinite(v) or (positive and not v > 0):
        raise InputError(f"{name} must be a finite number{' > 0' if positive else ''}, got {value!r}")
    return v


# -- the tutorial's parameters, exactly (FluidNC's and grblHAL's) -----------------------------------
# 2000 sqrt 3 to 60 digits: a triangle's side in mm is 2000 sqrt 3 times its inradius in metres.
_SIDE_PER_RADIUS = Decimal(3).sqrt(Context(prec=60)) * 2000


def side_to_radius(side_mm: Decimal) -> float:
    """The inradius (m) of the equilateral triangle of side ``side_mm`` (mm, the decimal as written),
    correctly rounded: side / (2000 sqrt 3)."""
    with localcontext() as ctx:
        ctx.prec = 60
        return float(side_mm / _SIDE_PER_RADIUS)


def radius_to_side_text(radius: float) -> str:
    """The shortest decimal text of a triangle's side (mm) that :func:`side_to_radius` reads back as
    ``radius`` (m), so that a robot written and read again is the same bit for bit."""
    with localcontext() as ctx:
        ctx.prec = 60
        exact = Decimal(float(radius)) * _SIDE_PER_RADIUS
    return shortest_decimal_text(exact, lambda d: side_to_radius(d) == radius)


def tutorial_robot(f: Decimal, e: Decimal, rf: Decimal, re_: Decimal, shown: str, names: dict[str, str],
                   lines: dict[str, int]) -> Delta:
    """clavel's robot of the tutorial's (f, e, rf, re) in mm, every conversion correctly rounded:
    R = f / (2000 sqrt 3), r = e / (2000 sqrt 3), a = rf / 1000, b = re / 1000 (m). A robot that
    cannot be built is a FirmwareConfigError naming the firmware's setting (``names``: clavel's
    field -> the setting; ``lines``: the setting -> its line)."""
    try:
        return Delta(base_radius=side_to_radius(f), platform_radius=side_to_radius(e),
                     upper_arm=float(rf.scaleb(-3, EXACT)), forearm=float(re_.scaleb(-3, EXACT)))
    except GeometryError as error:
        setting = names.get(error.field or "")
        detail = str(error) if setting is None else f"{setting}: {error}"
        raise FirmwareConfigError(detail, shown, lines.get(setting or ""), setting) from None


# -- Klipper's and RepRapFirmware's R - r and leg angles -------------------------------------------
def radius_difference(robot: Delta, who: str) -> Decimal:
    """R - r of the nominal robot, exact in decimal; InputError unless positive (the firmwares
    take no other)."""
    difference = EXACT.subtract(Decimal(repr(robot.base_radius)), Decimal(repr(robot.platform_radius)))
    if difference <= 0:
        raise InputError(f"{who} = base_radius - platform_radius > 0; this robot has "
                         f"R = {robot.base_radius!r} m, r = {robot.platform_radius!r} m")
    return difference


def firmware_leg_angles(robot: Delta) -> list[float]:
    """Each stepper's (tower's) leg angle: the one that makes its leg exactly the paper's leg, when
    there is one (so that the firmware's numbers give the leg back bit for bit), else the leg
    angle that leg_differences reads, else the nominal."""
    angles_rad = list(robot.leg_angles)
    for d in leg_differences(robot):
        if d.field == "leg_angle":
            angles_rad[d.leg - 1] = d.value
    if not robot.is_ideal:
        for i in range(3):
            exact = exact_leg_angle(robot, i)
            angles_rad[i] = angles_rad[i] if exact is None else exact
    return angles_rad


# -- workspace limits as settings -----------------------------------------------------------------
def inward_mm(metres: float, up: bool) -> str:
    """``metres`` in millimetres rounded inward to 0.001 mm (up: toward +inf), as decimal text."""
    d = Decimal(repr(float(metres))).scaleb(3, EXACT)
    q = d.quantize(Decimal("0.001"), rounding="ROUND_CEILING" if up else "ROUND_FLOOR")
    return format(q.normalize(), "f")


def check_shape(target: str, shape: Any, kind: str) -> None:
    """An InputError unless ``shape`` (the inscribed ``kind``, "cylinder" or "box", of
    :mod:`clavel.analysis`) is given and finite: the workspace settings of ``target`` need it."""
    if shape is None:
        raise InputError(f"{target}'s workspace settings are a box: give the inscribed box")
    sizes = [shape.z_min, shape.z_max] + (list(shape.half_widths) if kind == "box" else [shape.radius])
    if not all(math.isfinite(float(v)) for v in sizes):
        raise InputError(f"the robot has no inscribed {kind} (no reachable column about the z axis): "
                         f"no workspace settings to give")


def bed_cylinder(target: str, cylinder: Any, shoulder_height_mm: float | None) -> tuple[str, str, str]:
    """The inscribed cylinder (clavel's frame, m) in a bed frame whose shoulders are
    ``shoulder_height_mm`` above the bed: (radius, z_min, z_max) in mm, rounded inward."""
    if shoulder_height_mm is None:
        raise InputError(f"{target}'s frame is the bed's: give the shoulders' height above the bed")
    h = Decimal(repr(float(shoulder_height_mm)))
    z_lo = inward_mm(float(EXACT.add(Decimal(repr(cylinder.z_min)).scaleb(3, EXACT), h)) / 1000.0, True)
    z_hi = inward_mm(float(EXACT.add(Decimal(repr(cylinder.z_max)).scaleb(3, EXACT), h)) / 1000.0, False)
    return inward_mm(cylinder.radius, False), z_lo, z_hi


def promise(shape: Any) -> str:
    """What every point of ``shape`` is, for the settings' comments: "certified (...)" for a shape
    of the certified envelope (:mod:`clavel.analysis.envelope`), else "reachable"."""
    env = getattr(shape, "envelope", None)
    if env is None:
        return "reachable"
    bound = "" if env.condition_max >= 1e12 else f", condition number <= {env.condition_max:g}"
    return f"certified (reachable, singularity measure >= {env.measure_min:g}{bound})"
