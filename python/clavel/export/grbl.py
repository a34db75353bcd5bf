"""FluidNC's and grblHAL's settings: moved to :mod:`clavel.firmware.fluidnc` and
:mod:`clavel.firmware.grblhal`, one module per firmware (with their conventions of poses and their
workspace settings). The names this module held are aliases of those there for one release;
import them from :mod:`clavel.firmware` in new code.
"""

from __future__ import annotations

from ..firmware._shared import FirmwareRangeWarning, Source, radius_to_side_text, side_to_radius
from ..firmware.fluidnc import FLUIDNC_DEFAULTS, FLUIDNC_RANGES, FluidNCConfig, from_fluidnc, read_fluidnc, to_fluidnc
from ..firmware.grblhal import GRBLHAL_SETTINGS, GrblHALConfig, from_grblhal, read_grblhal, to_grblhal

__all__ = [
    "FirmwareRangeWarning",
    "FluidNCConfig", "FLUIDNC_DEFAULTS", "FLUIDNC_RANGES", "read_fluidnc", "from_fluidnc", "to_fluidnc",
    "GrblHALConfig", "GRBLHAL_SETTINGS", "read_grblhal", "from_grblhal", "to_grblhal",
    "Source", "side_to_radius", "radius_to_side_text",
]
