"""The colours, the colour scale and the number format that the live view and the report share.

One place, so that leg 2 is the same orange in the browser, in the report's posture figures and
in its legends, a condition number of 7 has the same colour on every slice of both, and neither
ever prints "-0.00" (:func:`sig`, :func:`fixed`).
"""

from __future__ import annotations

import math
import re
from typing import Optional

import numpy as np
from numpy.typing import NDArray

#: Leg i + 1's colour (hex), in the view, the report's figures and their legends.
LEG_COLOURS: tuple[str, str, str] = ("#1f77b4", "#ff7f0e", "#2ca02c")
#: The base and the platform.
BASE_COLOUR = "#555555"
PLATFORM_COLOUR = "#222222"
#: The workspace boundary surface.
WORKSPACE_COLOUR = "#8fa8c8"
#: Its rim in the base plane, and the scale grid.
WORKSPACE_RIM_COLOUR = "#4a6a94"
GRID_COLOUR = "#b8b8b8"
#: The singular loci: where a leg is stretched or folded (type 1, inverse) and where the platform
#: can move with the motors locked (type 2, direct).
TYPE1_COLOUR = "#d62728"
TYPE2_COLOUR = "#000000"
#: The inscribed cylinder and box.
CYLINDER_COLOUR = "#9467bd"
BOX_COLOUR = "#8c564b"
#: A target the robot cannot reach.
UNREACHABLE_COLOUR = "#e0001b"
#: The hatching of poses near a singularity (singularity measure below clavel.MEASURE_MIN) on
#: the report's conditioning maps.
NEAR_SINGULAR_COLOUR = "#e377c2"

#: The colour map of the condition number (matplotlib's name) and its range: a logarithmic scale
#: from 1 (isotropic) to 100; larger values take the colour of 100.
CONDITION_CMAP = "viridis_r"
CONDITION_RANGE: tuple[float, float] = (1.0, 100.0)
#: How the scale is stated in legends and captions.
CONDITION_SCALE_TEXT = ("one colour scale for every slice: the condition number of J = J_theta^-1 J_p "
                        "on a logarithmic scale from 1 (isotropic: the robot moves equally well in every "
                        "direction) to 100 (close to a singularity); 100 or more takes the darkest colour")


def rgb(hex_colour: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` as an (r, g, b) tuple of 0-255 integers."""
    h = hex_colour.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"expected a colour #rrggbb, got {hex_colour!r}")
    return (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))


def condition_fraction(condition: NDArray[np.float64]) -> NDArray[np.float64]:
    """Where each condition number sits on the shared scale: log10(c) / log10(100), clipped to
    [0, 1]; NaN where the condition number is NaN (unreachable) and 1 where it is infinite."""
    c = np.asarray(condition, dtype=float)
    lo, hi = CONDITION_RANGE
    with np.errstate(divide="ignore", invalid="ignore"):
        f = (np.log10(c) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
    fraction: NDArray[np.float64] = np.where(np.isnan(c), np.nan,
                                             np.clip(np.nan_to_num(f, posinf=1.0, neginf=0.0), 0.0, 1.0))
    return fraction


def condition_rgba(condition: NDArray[np.float64], alpha: float = 1.0) -> NDArray[np.uint8]:
    """The shared colour of each condition number, (..., 4) uint8 RGBA; transparent where the
    condition number is NaN (an unreachable point)."""
    from matplotlib import colormaps

    f = condition_fraction(condition)
    cmap = colormaps[CONDITION_CMAP]
    rgba = cmap(np.nan_to_num(f, nan=0.0))
    rgba[..., 3] = np.where(np.isnan(f), 0.0, float(alpha))
    return np.round(rgba * 255).astype(np.uint8)


def sig(x: Optional[float], digits: int = 4) -> str:
    """``x`` to ``digits`` significant digits; "n/a" for None or NaN, "inf" or "-inf" for
    infinities; a value that rounds to zero reads 0, never "-0"."""
    if x is None:
        return "n/a"
    x = float(x)
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    text = f"{x:.{digits}g}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def fixed(x: float, decimals: int = 2, sign: bool = False) -> str:
    """``x`` with ``decimals`` decimals (an explicit + with ``sign``); "n/a" for NaN; a value
    that rounds to zero reads 0.00, never "-0.00" or "+0.00"."""
    x = float(x)
    if math.isnan(x):
        return "n/a"
    text = f"{x:+.{decimals}f}" if sign else f"{x:.{decimals}f}"
    return text.lstrip("+-") if not re.search(r"[1-9]", text) else text
