"""Other tools' formats: MuJoCo's MJCF (:mod:`clavel.export.mjcf`). The firmwares' settings are
:mod:`clavel.firmware` (:mod:`clavel.export.grbl`, FluidNC's and grblHAL's, is an alias of theirs
there for one release)."""

from .mjcf import to_mjcf, write_mjcf

__all__ = ["to_mjcf", "write_mjcf"]
