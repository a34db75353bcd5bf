"""The firmwares of rotary Delta robots: one module each, holding everything about that firmware.

================================  ===============================================================
module                            firmware
================================  ===============================================================
:mod:`~clavel.firmware.klipper`   Klipper's ``rotary_delta`` (printer.cfg)
:mod:`~clavel.firmware.rrf`       RepRapFirmware's rotary delta (config.g, ``M669 K10``)
:mod:`~clavel.firmware.fluidnc`   FluidNC's ``parallel_delta`` (config.yaml)
:mod:`~clavel.firmware.grblhal`   grblHAL's delta kinematics (settings ``$640``-``$648``)
================================  ===============================================================

Each module reads the firmware's config (``read_...``), gives the robot it describes
(``from_...``), writes a robot's settings (``to_...``), and has the firmware's convention of poses
(``CONVENTION``: ``--convention klipper``, ...), its workspace settings (``workspace_settings``)
and its config as a robot file (``FILE_FORMAT``). :mod:`~clavel.firmware._shared` holds what they
share (:class:`FirmwareConfigError`, :class:`FirmwareRangeWarning`, exact settings, the tutorial
code's parameters of FluidNC and grblHAL).

This ``__init__`` is the one place where the firmwares are registered: their conventions in
:data:`clavel.conventions.CONVENTIONS`, their configs in the robot-file formats
(:mod:`clavel.robotfile.formats`), their workspace settings in :func:`workspace_settings`, and the
names that lived in :mod:`clavel.conventions` before as aliases there
(:data:`clavel.conventions.MOVED_TO_FIRMWARE`). ``import clavel`` imports this package. A fifth
firmware is a module beside these four, added to :data:`FIRMWARES` and registered below (its
``--convention`` and ``workspace --convention`` then follow; ``convert --from/--to`` name each
firmware's functions in :mod:`clavel.cli.convert`).

The firmwares build on the model and on :mod:`clavel.conventions`; nothing below them imports
them (tests/test_import_graph.py).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from types import ModuleType
from typing import Any, Callable

import numpy as np

from .. import conventions
from ..errors import InputError
from ..robot import Delta
from ..robotfile import register_format
from . import fluidnc, grblhal, klipper, rrf
from ._shared import FirmwareConfigError, FirmwareRangeWarning, FirmwareWarning, bed_cylinder, check_shape

__all__ = ["FIRMWARES", "FirmwareConfigError", "FirmwareRangeWarning", "FirmwareWarning", "workspace_settings",
           "convention_robot", "pose_warnings", "klipper_turned_over",
           "klipper", "rrf", "fluidnc", "grblhal"]

#: The firmwares by name (``--convention``, ``convert --to``), in the order clavel lists them.
FIRMWARES: dict[str, ModuleType] = {"klipper": klipper, "rrf": rrf, "fluidnc": fluidnc, "grblhal": grblhal}

for _module in FIRMWARES.values():
    conventions.register_convention(_module.CONVENTION)

# Their configs as robot files, listed in this order in messages and asked in the order of their
# precedence (TOML's is 0): an M669 K10 line makes a config.g even of a text TOML reads; the others
# take only a text TOML cannot read: grblHAL's $641-$644 lines first, then FluidNC's kinematics:
# mapping (which Klipper's kinematics: option would take too), then Klipper's.
for _module, _precedence in ((klipper, 3), (rrf, -1), (fluidnc, 2), (grblhal, 1)):
    register_format(dataclasses.replace(_module.FILE_FORMAT, precedence=_precedence))

# Each firmware's workspace settings, from the inscribed cylinder, the shoulders' height (grblHAL:
# its base to floor), the robot and the inscribed box.
_WORKSPACE: dict[str, Callable[[Any, "float | None", "Delta | None", Any], str]] = {
    "klipper": lambda cylinder, height, robot, box: klipper.workspace_settings(cylinder, height, robot),
    "rrf": lambda cylinder, height, robot, box: rrf.workspace_settings(cylinder, height, robot),
    "fluidnc": lambda cylinder, height, robot, box: fluidnc.workspace_settings(cylinder, "4", robot),
    "grblhal": lambda cylinder, height, robot, box: grblhal.workspace_settings(box, height),
}


def workspace_settings(target: str, cylinder: Any, shoulder_height_mm: float | None, robot: Delta | None = None,
                       box: Any = None) -> str:
    """The inscribed cylinder (``clavel.analysis.inscribed_cylinder``: radius, z_min, z_max in
    clavel's frame, metres) as the settings ``target`` takes, in its frame and millimetres:

    * ``"klipper"`` (bed frame): ``minimum_z_position`` (its maximum height is the lowest
      ``position_endstop`` and its radius it computes itself: both said in comments);
    * ``"rrf"`` (bed frame): the bed radius ``B`` and ``M208`` Z limits;
    * ``"fluidnc"``: FluidNC 4's ``up_degrees`` (of the robot's limits, else FluidNC's default),
      the cylinder in comments (FluidNC 4 has no Cartesian limits for parallel_delta; FluidNC 3's
      ``max_z_mm`` and ``soft_limits``: :func:`clavel.firmware.fluidnc.workspace_settings`);
    * ``"grblhal"``: the inscribed box (``clavel.analysis.inscribed_box``, ``box``, needed) as
      ``$130``, ``$131`` (X, Y travel), ``$132`` (Z travel) and ``$645`` (base to floor), with
      ``$647 = 2`` (limit to the cuboid) and ``$20 = 1`` (soft limits), without which grblHAL
      accepts any reachable target.

    ``shoulder_height_mm``: the shoulders' height above the bed, for the bed frames; for grblHAL
    the machine's base to floor (``$645`` of its settings, or None), which cuts the box when it is
    above the box's bottom. Every number is rounded inward to 0.001 mm, so that the firmware's limits lie within
    the cylinder (the box). Each firmware's own ``workspace_settings`` does the same."""
    writer = _WORKSPACE.get(target)
    if writer is None:
        # Refused after the checks of a bed frame's settings, as before the firmwares had modules.
        check_shape(target, cylinder, "cylinder")
        bed_cylinder(target, cylinder, shoulder_height_mm)
        raise InputError(f"no workspace settings for {target!r}; the firmwares are {', '.join(_WORKSPACE)}")
    return writer(cylinder, shoulder_height_mm, robot, box)


# The names clavel.conventions held before the move: aliases there for one release.
conventions.MOVED_TO_FIRMWARE.update(
    {name: getattr(klipper, name) for name in (
        "KlipperConfig", "KlipperRobot", "read_klipper", "from_klipper", "to_klipper", "klipper_angles_to_theta1",
        "theta1_to_klipper_angles", "klipper_position_mm_to_p", "p_to_klipper_position_mm",
        "KLIPPER_DEFAULT_ANGLES_DEG")},
    **{name: getattr(rrf, name) for name in ("RRFConfig", "RRF_TOWER_ANGLES_DEG", "RRF_DEFAULTS", "read_rrf",
                                             "from_rrf", "to_rrf")},
    FirmwareConfigError=FirmwareConfigError, workspace_settings=workspace_settings)


# -- the firmwares' own limits and defects at the point of use (the pose commands) -----------------
def convention_robot(robot: Delta, name: str, file_format: str | None = None) -> Delta:
    """The robot as the pose commands and ``workspace`` answer for it under ``--convention
    name``: under ``fluidnc``, a robot not read from a FluidNC config gets FluidNC 4's default
    joint limit (``up_degrees`` -30: :func:`clavel.firmware.fluidnc.with_up_degrees`; a FluidNC 4
    config carries its own); any other, unchanged."""
    if name == "fluidnc" and file_format != "fluidnc":
        return fluidnc.with_up_degrees(robot)
    return robot


def klipper_turned_over(robot: Delta, theta1: Any) -> np.ndarray:
    """Where Klipper's forward transform (rotary_delta.py: the elbows, then ``trilateration``,
    which takes the sphere point on the side of ``-(ex x ey)``) gives the other assembly: where
    the triangle of the elbows, seen from above in the order of the steppers a, b, c, turns
    clockwise (an elbow has crossed the axis far enough), for clavel's theta1 (rad, (..., 3));
    bool (...). Klipper's model: shoulder_radius = R - r, each arm's length."""
    t = np.asarray(theta1, dtype=np.float64)
    n = robot.nominal
    reach = n.base_radius - n.platform_radius
    xy = []
    for i, leg in enumerate(robot.legs):
        rho = reach + leg.upper_arm * np.cos(t[..., i])
        xy.append((rho * math.cos(n.leg_angles[i]), rho * math.sin(n.leg_angles[i])))
    (x1, y1), (x2, y2), (x3, y3) = xy
    area = (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1)
    with np.errstate(invalid="ignore"):
        return np.asarray(area < 0) & np.isfinite(t).all(axis=-1)


def pose_warnings(name: str, robot: Delta, theta1: Any) -> None:
    """The warnings (:class:`FirmwareWarning`) of the poses of a pose command under
    ``--convention name`` whose actuated angles are ``theta1`` (clavel's, rad, (N, 3): ``ik``'s
    answers, ``fk``'s inputs), where that firmware computes them otherwise than clavel:
    RepRapFirmware's inverse past +-90 degrees (:func:`clavel.firmware.rrf.warn_past_ninety`);
    Klipper's forward transform giving the other assembly (:func:`klipper_turned_over`)."""
    t = np.asarray(theta1, dtype=np.float64).reshape(-1, 3)
    if name == "rrf":
        rrf.warn_past_ninety(t)
    elif name == "klipper":
        over = klipper_turned_over(robot, t)
        if over.any():
            k = int(np.flatnonzero(over)[0])
            warnings.warn(FirmwareWarning(
                f"Klipper's forward transform (the position it reports, after homing and in M114) gives the other "
                f"assembly, the platform above the elbows, at {int(over.sum())} of {len(t)} poses: the elbows' "
                f"triangle seen from above has turned over (an elbow has crossed the axis; the first: arm angles "
                f"{', '.join(f'{math.degrees(v):.2f}' for v in t[k])} deg)", "klipper", "angle"), stacklevel=2)
