"""The poses the view offers as presets: the home pose and the paper's named postures.

The home pose is the report's ("Jacobians at the home pose"): on the z axis, halfway down the
stretch of it the robot reaches with every knee out. The named postures are the paper's (Figs.
3-5, conditions (17) and (20)) as :func:`clavel.analysis.named_postures` finds them for the
robot at hand; they are its robot's, so a robot as built (``robot.is_ideal`` False) has only the
home pose.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from ..robot import Delta

__all__ = ["PresetPose", "home_pose", "preset_poses", "PLAIN_POSTURE_NAMES"]


@dataclass(frozen=True)
class PresetPose:
    """A pose the view can jump to: ``label`` (plain words first, the paper's terms in brackets),
    ``p`` (3,) m and ``branch`` (the knees, an index 0-7) where it is reachable, else None with
    ``note`` saying why."""

    label: str
    p: Optional[NDArray[np.float64]]
    branch: Optional[int]
    note: str = ""

    @property
    def reachable(self) -> bool:
        """Whether the robot can take this pose."""
        return self.p is not None


def home_pose(robot: Delta) -> NDArray[np.float64]:
    """Halfway down the reachable stretch of the z axis on the working branch (every knee out),
    (3,) m; NaN if no point of the z axis is reachable so. Below the base where it can be
    (:func:`clavel.analysis._common.home_position`, the pose the certified envelope is connected to)."""
    from ..analysis._common import home_position

    return home_position(robot)


#: The paper's named postures in plain words, the paper's terms in brackets (the report's too).
PLAIN_POSTURE_NAMES = {
    "fully_extended": "every leg stretched (fully extended, Fig. 3, condition 17)",
    "fully_contracted": "every leg folded (fully contracted, Fig. 4, condition 17)",
    "forearms_in_platform_plane": "forearms in the platform's plane (Fig. 5, condition 20)",
}


def preset_poses(robot: Delta) -> list[PresetPose]:
    """The home pose, then (for the paper's robot) its named postures, reachable or not.

    Fig. 5's posture with equal actuated angles may be out of reach while another pose of
    condition (20) is not: that one is offered instead, as the report shows it.
    """
    from .. import analysis as an

    out = []
    home = home_pose(robot)
    out.append(PresetPose("home pose (on the z axis, every knee out)",
                          home if np.isfinite(home).all() else None, 0 if np.isfinite(home).all() else None,
                          "" if np.isfinite(home).all() else "no point of the z axis is reachable with every knee out"))
    if not robot.is_ideal:
        return out
    for key, ps in an.named_postures(robot).items():
        label = PLAIN_POSTURE_NAMES.get(key, ps.name)
        shown = ps
        if not ps.reachable and key == "forearms_in_platform_plane":
            others = an.condition20_postures(robot)
            if others:
                shown = others[0]
                label += ", unequal motor angles"
        if shown.reachable and shown.p is not None:
            out.append(PresetPose(label, np.asarray(shown.p, float), int(shown.branch or 0), shown.note))
        else:
            out.append(PresetPose(label, None, None, ps.note))
    return out
