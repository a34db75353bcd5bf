"""The calibrated robot as a robot file: :func:`clavel.dumps_robot` (which writes a robot as built
as the nominal robot's ``[geometry]`` and a ``[legs.N]`` section per leg, exactly; see
docs/ROBOT-FILES.md), with a few comment lines on top saying where it came from."""

from __future__ import annotations

from typing import Optional, Sequence

from .. import robotfile
from ..robot import Delta


def dumps_calibrated(robot: Delta, units: Sequence[str] = ("mm", "deg"), name: Optional[str] = None,
                     comment: Sequence[str] = (), shoulder_height: Optional[float] = None) -> str:
    """The robot file text of ``robot`` (as built or not), with ``comment`` lines on top and,
    given ``shoulder_height`` (m), its ``[firmware] shoulder_height``; :func:`clavel.loads_robot`
    reads it back bit for bit."""
    return "".join(f"# {line}\n" for line in comment) + robotfile.dumps_robot(robot, tuple(units), name,
                                                                            shoulder_height=shoulder_height)
