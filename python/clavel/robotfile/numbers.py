"""Exact numbers of robot files: lengths scaled in decimal, degrees through a 50-digit pi, and the
shortest decimal text that reads back to the same float.

Lengths are converted exactly: the decimal text of a file is scaled by a power of ten and rounded
once, so ``457.3`` mm is the same float as ``0.4573`` m. Angles in degrees are converted with a
correctly rounded pi / 180 (:func:`deg_to_rad`), and written with the shortest decimal that reads
back to the same radians (:func:`rad_to_deg_text`).
"""

from __future__ import annotations

import math
from decimal import Context, Decimal, InvalidOperation, localcontext
from typing import Callable

__all__ = ["LENGTH_UNITS", "ANGLE_UNITS", "deg_to_rad", "rad_to_deg_text", "shortest_decimal_text", "decimal_text",
           "parse_decimal"]

#: Length units a robot file may use, and the power of ten that takes each to metres.
LENGTH_UNITS: dict[str, int] = {"mm": -3, "m": 0}
#: Angle units a robot file may use.
ANGLE_UNITS: tuple[str, ...] = ("deg", "rad")

# pi to 50 digits: degrees are converted in decimal arithmetic and rounded once.
_PI = Decimal("3.14159265358979323846264338327950288419716939937510")


def parse_decimal(text: str) -> Decimal:
    """The Decimal of a number's text (a TOML float, a setting), exactly; an exponent beyond
    Decimal's range (``1e18446744073709551614``), where ``Decimal`` raises, is the infinity or
    the zero of its sign: the reader then says the number is not finite, or not positive."""
    try:
        return Decimal(text)
    except InvalidOperation:
        mantissa, _, exponent = text.replace("_", "").lower().partition("e")
        if not exponent:
            raise
        negative = mantissa.strip().startswith("-")
        if exponent.strip().startswith("-"):
            return Decimal("-0") if negative else Decimal(0)
        return Decimal("-inf") if negative else Decimal("inf")


def deg_to_rad(degrees: Decimal | int | float | str) -> float:
    """Degrees to radians, correctly rounded (``deg_to_rad(120) == DEFAULT_LEG_ANGLES[1]``)."""
    with localcontext() as ctx:
        ctx.prec = 60
        return float(Decimal(degrees) * _PI / 180)


def rad_to_deg_text(radians: float) -> str:
    """The shortest decimal text of degrees that :func:`deg_to_rad` reads back as ``radians``."""
    x = float(radians)
    if not math.isfinite(x):
        raise ValueError(f"angle must be finite, got {x!r}")
    if x == 0.0:
        return "0.0"
    with localcontext() as ctx:
        ctx.prec = 60
        exact = Decimal(x) * 180 / _PI
    return shortest_decimal_text(exact, lambda d: deg_to_rad(d) == x)


def shortest_decimal_text(exact: Decimal, reads_back: Callable[[Decimal], bool]) -> str:
    """The text of the shortest rounding of ``exact`` (to 1, 2, ... significant digits) for which
    ``reads_back`` is true: the number a conversion of a float gives, written with as few digits as
    let the inverse conversion give that float back."""
    with localcontext() as ctx:
        for digits in range(1, 40):
            ctx.prec = digits
            candidate = +exact  # rounded to `digits` significant digits
            ctx.prec = 60
            if reads_back(candidate):
                return decimal_text(candidate)
    return decimal_text(exact)  # pragma: no cover - 40 digits always suffice


def decimal_text(d: Decimal) -> str:
    """A TOML float for a finite decimal, every digit kept: plain notation when short, else scientific."""
    d = d.normalize(Context(prec=max(1, len(d.as_tuple().digits))))  # trailing zeros go, no digit is rounded
    if d.is_zero():
        return "0.0"
    exponent = d.adjusted()
    if -7 <= exponent <= 16:
        text = format(d, "f")
        return text if "." in text else text + ".0"
    digits = d.as_tuple().digits
    mantissa = str(digits[0]) + ("." + "".join(map(str, digits[1:])) if len(digits) > 1 else ".0")
    return f"{'-' if d.is_signed() else ''}{mantissa}e{exponent}"


def _length_text(metres: float, unit: str) -> str:
    return decimal_text(Decimal(repr(float(metres))).scaleb(-LENGTH_UNITS[unit]))


def _angle_text(radians: float, unit: str) -> str:
    return rad_to_deg_text(radians) if unit == "deg" else decimal_text(Decimal(repr(float(radians))))
