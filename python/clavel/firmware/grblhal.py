"""grblHAL's delta kinematics (kinematics/delta.c; settings ``$640``-``$648``): its settings list
read and written, the robot it describes, its convention of poses and its workspace settings.

============================  =================================================================
robot                         :func:`read_grblhal` (the settings, :class:`GrblHALConfig`),
                              :func:`from_grblhal`, :func:`to_grblhal` (``$641`` forearm,
                              ``$642`` bicep, ``$643`` base, ``$644`` end effector (triangle
                              sides: grblHAL calls them radii), ``$645`` base to floor, ``$646``
                              home angle, ``$648`` maximum angle, deg)
poses                         :data:`CONVENTION` (``--convention grblhal``: the tutorial code's)
workspace                     :func:`workspace_settings` (``$130``-``$132``, ``$645``, ``$647``, ``$20``)
robot files                   :data:`FILE_FORMAT` (a settings list is a robot file)
============================  =================================================================

grblHAL takes the tutorial code's parameters and formulas, as FluidNC does
(:mod:`clavel.firmware.fluidnc`): its frame and its angle are the tutorial's. What grblHAL cannot
express (per-leg differences, leg angles other than the fixed ones, joint cones) is written as the
nominal value or left out, with a :class:`~clavel.conventions.DroppedParameterWarning` each.
grblHAL refuses to store ``$646`` outside -90..90 and ``$648`` outside -90..135 degrees: such a
list is refused, and such a range is left out of what is written, with a
:class:`~clavel.firmware.FirmwareRangeWarning`. grblHAL computes in single precision (``float``).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from decimal import Decimal
from typing import Any, Union

from .._convert import EXACT, mm_text, require_default_legs, warn_dropped
from .._files import source_text
from ..conventions import Convention
from ..errors import InputError
from ..legs import JointLimits
from ..robot import Delta
from ..robotfile import FileFormat, decimal_text, deg_to_rad, rad_to_deg_text
from ._shared import (promise, FirmwareConfigError, FirmwareRangeWarning, Source, check_shape, decimal_setting, finite,
                      inward_mm, outside, radius_to_side_text, tutorial_robot)

__all__ = ["GrblHALConfig", "GRBLHAL_SETTINGS", "read_grblhal", "from_grblhal", "to_grblhal", "CONVENTION",
           "workspace_settings", "FILE_FORMAT"]

# -- grblHAL (kinematics/delta.c; settings $640-$648) ------------------------------------------------
#: grblHAL's delta settings: number -> (name, unit). $643 and $644 are named radii in grblHAL but
#: are the tutorial's triangle sides in its formulas (y1 = -f / (2 sqrt 3)), and clavel reads them so.
GRBLHAL_SETTINGS: dict[int, tuple[str, str]] = {
    640: ("segment length", "mm"), 641: ("forearm length", "mm"), 642: ("bicep length", "mm"),
    643: ("base radius", "mm"), 644: ("end effector radius", "mm"), 645: ("base to floor", "mm"),
    646: ("home position", "deg"), 647: ("flags", ""), 648: ("max angle", "deg"),
}
_GRBLHAL_NEEDED = (641, 642, 643, 644)
_GRBLHAL_RANGES: dict[int, tuple[float, float]] = {646: (-90.0, 90.0), 648: (-90.0, 135.0)}
# $N=value, then a ; or ( ) comment: the value is stripped after the match (no lazy quantifier
# before \s*, which is quadratic in a line of spaces); ASCII digits only ($641, not $٦٤١).
_SETTING = re.compile(r"[ \t]*\$([0-9]+)[ \t]*=([^;(]*)")
_KINEMATICS = re.compile(r"\[KINEMATICS:\s*([A-Za-z]+)")


_GRBLHAL_NAMES = {"forearm": "$641", "upper_arm": "$642", "base_radius": "$643", "platform_radius": "$644"}


@dataclass(frozen=True)
class GrblHALConfig:
    """grblHAL's delta settings (``$640``-``$648``, as its ``$$`` lists them) as the decimals the
    file wrote: ``settings`` maps each number to its value; ``lines`` to its 1-based line."""

    settings: dict[int, Decimal]
    lines: dict[int, int]
    name: str = "grblHAL settings"


def read_grblhal(source: Source, name: str | None = None) -> GrblHALConfig:
    """The delta settings of a grblHAL settings list (``$641=300.000`` lines, as ``$$`` prints them;
    the other settings, ``ok`` and ``[...]`` lines and ``;`` or ``( )`` comments are skipped): its
    text or a path to it. ``$641``-``$644`` are needed. A ``[KINEMATICS:...]`` line other than
    Delta's is refused, and so is a value grblHAL refuses to store (``$646`` outside -90 to 90
    degrees, ``$648`` outside -90 to 135). Raises :class:`~clavel.firmware.FirmwareConfigError`
    naming the line and the setting."""
    text, shown = source_text(source, name, "grblHAL settings", "$64")
    settings: dict[int, Decimal] = {}
    lines: dict[int, int] = {}
    for number, raw in enumerate(text.splitlines(), start=1):
        kind = _KINEMATICS.search(raw)
        if kind and kind.group(1).lower() != "delta":
            raise FirmwareConfigError(f"the firmware's kinematics is {kind.group(1)}, not Delta", shown, number)
        m = _SETTING.match(raw)
        if not m or int(m.group(1)) not in GRBLHAL_SETTINGS:
            continue
        setting, value = int(m.group(1)), m.group(2).strip()
        label, unit = GRBLHAL_SETTINGS[setting]
        d = decimal_setting(value)
        where = f"${setting}"
        if d is None:
            raise FirmwareConfigError(f"${setting} ({label}): {value!r} is not a finite number", shown, number, where)
        if setting in _GRBLHAL_NEEDED + (645,) and not d > 0:
            raise FirmwareConfigError(f"${setting} ({label}): must be positive (got {value} {unit})", shown, number,
                                      where)
        if setting in _GRBLHAL_RANGES:
            said = outside(f"${setting}", float(d), _GRBLHAL_RANGES[setting], "deg")
            if said is not None:
                raise FirmwareConfigError(f"${setting} ({label}): grblHAL takes {said} and refuses to store it",
                                          shown, number, where)
        settings[setting], lines[setting] = d, number
    missing = [f"${s} ({GRBLHAL_SETTINGS[s][0]})" for s in _GRBLHAL_NEEDED if s not in settings]
    if missing:
        hint = "" if settings else ": not a grblHAL delta's settings list"
        raise FirmwareConfigError(f"missing {', '.join(missing)}{hint}", shown)
    home, top = settings.get(646, Decimal(0)), settings.get(648, Decimal(0))
    if top != 0 and not home < top:
        raise FirmwareConfigError(f"$646 (home position) {home} deg must be below $648 (max angle) {top} deg",
                                  shown, lines.get(648), "$648")
    return GrblHALConfig(settings, lines, shown)


def from_grblhal(source: Union[Source, GrblHALConfig]) -> Delta:
    """The robot of a grblHAL delta (a settings list's text, path, or a :class:`GrblHALConfig`),
    with grblHAL's travel check as every leg's actuator range. In grblHAL's angle (down positive)
    the check is from ``$646`` (the home position) to ``$648`` (the max angle; 0: a maximum grblHAL
    computes from its envelope, which clavel leaves open): theta1 from -$648 (or -inf) to -$646.
    It holds once grblHAL is homed with soft limits on; with ``$647`` bit 0 (home to the cuboid's
    top) grblHAL's minimum is the angle there instead. Without ``$646`` in the list: no range."""
    cfg = source if isinstance(source, GrblHALConfig) else read_grblhal(source)
    s = cfg.settings
    lines = {f"${k}": v for k, v in cfg.lines.items()}
    robot = tutorial_robot(s[643], s[644], s[642], s[641], cfg.name, _GRBLHAL_NAMES, lines)
    if 646 in s:
        top = s.get(648, Decimal(0))
        low = -math.inf if top == 0 else deg_to_rad(-top)
        robot = robot.with_limits(JointLimits(actuator=(low, deg_to_rad(-s[646]))))
    return robot


def to_grblhal(robot: Delta, base_to_floor_mm: float | None = None) -> str:
    """grblHAL's delta settings of ``robot`` (``$641``-``$644``, mm; exact, so that
    :func:`from_grblhal` reads the robot back bit for bit), ``$645`` when ``base_to_floor_mm`` is
    given, and ``$646``/``$648`` (deg) when every leg has the same actuator range with a finite
    upper end that grblHAL can take (an open lower end is ``$648 = 0``). What grblHAL cannot
    express is written as the nominal or left out, with a DroppedParameterWarning each; a range
    grblHAL would refuse is left out with a :class:`FirmwareRangeWarning`."""
    require_default_legs(robot, "grblHAL's delta kinematics")
    floor = None if base_to_floor_mm is None else finite(base_to_floor_mm, "base_to_floor_mm", positive=True)
    angles: tuple[str, str] | None = None
    said_why = False  # the range was left out with a FirmwareRangeWarning, not a second warning
    lim = robot.limits
    if lim is not None and lim.actuator is not None and len(set(lim.actuator)) == 1:
        lo, hi = lim.actuator[0]
        if math.isfinite(hi) and lo != 0.0:  # $648 = 0 means "computed"
            angles = (rad_to_deg_text(-hi), "0.0" if lo == -math.inf else rad_to_deg_text(-lo))
            said = [outside(f"${k}", float(v), _GRBLHAL_RANGES[k], "deg") for k, v in zip((646, 648), angles)]
            if any(said):
                warnings.warn(FirmwareRangeWarning(
                    f"grblHAL's delta kinematics takes {'; '.join(x for x in said if x)}: the actuator range is "
                    f"not written", "grblhal", "limits.actuator_range", hi, _GRBLHAL_RANGES[646]), stacklevel=2)
                angles, said_why = None, True
    warn_dropped(robot, "grblhal", "grblHAL's delta kinematics", "mm",
                 limits_kept=lambda leg, field, value: (angles is not None or said_why) and field == "actuator_range")
    values = {641: mm_text(robot.forearm), 642: mm_text(robot.upper_arm),
              643: radius_to_side_text(robot.base_radius), 644: radius_to_side_text(robot.platform_radius)}
    if floor is not None:
        values[645] = decimal_text(Decimal(repr(floor)))
    if angles is not None:
        values[646], values[648] = angles
    lines = ["(The delta kinematics settings of a rotary Delta robot for grblHAL, written by clavel)",
             "(lengths in mm, angles in degrees, 0 with the arm horizontal, positive downward)",
             "($643 and $644 are the base and end-effector triangle sides of grblHAL's formulas)"]
    lines += [f"${k}={v}    ({GRBLHAL_SETTINGS[k][0]})" for k, v in sorted(values.items())]
    return "\n".join(lines) + "\n"


#: grblHAL's convention of poses: the tutorial code's, under grblHAL's name (its kinematics are the
#: tutorial's formulas).
CONVENTION = Convention("grblhal", "grblHAL", 90, -1, (0, 1, 2), tutorial_range=True)


def workspace_settings(box: Any, base_to_floor_mm: float | None = None) -> str:
    """The inscribed box (``clavel.analysis.inscribed_box``: clavel's frame, metres) as grblHAL's
    ``$130``, ``$131`` (X, Y travel), ``$132`` (Z travel) and ``$645`` (base to floor), with
    ``$647 = 2`` (limit to the cuboid) and ``$20 = 1`` (soft limits), without which grblHAL
    accepts any reachable target. ``base_to_floor_mm``: the machine's ``$645`` (of its settings,
    or None), which cuts the box when it is above the box's bottom. Rounded inward to 0.001 mm
    (:func:`clavel.firmware.workspace_settings`)."""
    check_shape("grblhal", box, "box")
    # grblHAL's frame is the tutorial's: its x is clavel's y, its y clavel's -x (p = Rz(+90 deg) q).
    hx, hy = float(box.half_widths[1]), float(box.half_widths[0])
    wx, wy = (EXACT.multiply(Decimal(inward_mm(h, False)), 2) for h in (hx, hy))
    z_lo, z_hi = inward_mm(box.z_min, True), inward_mm(box.z_max, False)
    floor = inward_mm(-float(box.z_min), False)
    note = ""
    if base_to_floor_mm is not None and Decimal(repr(float(base_to_floor_mm))) < Decimal(floor):
        # The machine's floor ($645 of its settings) is above the box's bottom: the floor bounds it.
        floor = decimal_text(Decimal(repr(float(base_to_floor_mm))))
        z_lo = decimal_text(-Decimal(floor))
        if Decimal(z_lo) >= Decimal(z_hi):
            raise InputError(f"the floor (base to floor {floor} mm) is above the reachable box (its top at z = "
                             f"{z_hi} mm): no workspace settings to give")
        note = f"(the floor, $645 = {floor}, is above the box's bottom: the box is cut there)\n"
    return ("(Workspace limits from clavel's inscribed box, grblHAL's frame, mm: every point of the box)\n"
            f"(x from -{inward_mm(hx, False)} to {inward_mm(hx, False)}, y from -{inward_mm(hy, False)} to "
            f"{inward_mm(hy, False)}, z from {z_lo} to {z_hi} is {promise(box)})\n" + note +
            f"$130={decimal_text(wx)}    (X max travel)\n"
            f"$131={decimal_text(wy)}    (Y max travel)\n"
            f"$132={decimal_text(EXACT.subtract(Decimal(z_hi), Decimal(z_lo)))}"
            "    (Z max travel, down from the top)\n"
            f"$645={floor}    (base to floor)\n"
            "$647=2    (limit to the cuboid; 3 to home to its top as well)\n"
            "$20=1    (soft limits: grblHAL checks them once homed)\n"
            f"(grblHAL computes the top of its envelope itself, from the home position: $DELTA shows it;"
            f" keep it at or below z = {z_hi})\n")


#: A grblHAL settings list as a robot file (:mod:`clavel.robotfile.formats`): a line of the
#: delta's geometry (``$641=300.000``).
_GRBLHAL_LINE = re.compile(r"^[ \t]*\$64[1-4][ \t]*=", re.M)


def _robot_file(text: str, path: str) -> tuple[Delta, tuple[str, str], float | None]:
    settings = read_grblhal(text, name=path)
    floor = settings.settings.get(645)
    return from_grblhal(settings), ("mm", "deg"), None if floor is None else float(floor)


FILE_FORMAT = FileFormat("grblhal", "a grblHAL settings list ($641-$644)",
                         lambda text: bool(_GRBLHAL_LINE.search(text)), _robot_file)
