"""Klipper's rotary delta (``kinematics: rotary_delta``): its printer.cfg read and written, the
robot it describes, its convention of poses and its workspace settings.

============================  =================================================================
robot                         :func:`read_klipper` (the settings, :class:`KlipperConfig`),
                              :func:`from_klipper` (the robot and the shoulder height),
                              :func:`to_klipper` (the printer.cfg settings of a robot)
poses                         :data:`CONVENTION` (``--convention klipper``: the bed frame),
                              :func:`klipper_angles_to_theta1`, :func:`theta1_to_klipper_angles`
                              (rad), :func:`klipper_position_mm_to_p`,
                              :func:`p_to_klipper_position_mm`
workspace                     :func:`workspace_settings` (``minimum_z_position``)
robot files                   :data:`FILE_FORMAT` (a printer.cfg is a robot file)
============================  =================================================================

Klipper's stepper angles are configurable: stepper angle alpha (degrees, bed frame) is clavel leg
angle alpha - 30 degrees in the frame turned by -30 degrees, which gives clavel's default legs for
Klipper's default angles 30, 150, 270 and keeps the position mapping the same for every
configuration.

Robots as built and joint limits: Klipper has per-stepper arm lengths and angles but one shoulder
radius and height, no encoder zero (it homes to ``position_endstop``), no axis tilt or joint
offsets, and no joint limits. :func:`to_klipper` writes what Klipper can express and the nominal
values for the rest, with one :class:`~clavel.conventions.DroppedParameterWarning` each.
What a calibration gives Klipper is :mod:`clavel.calibration.klipper`.
"""

from __future__ import annotations

import configparser
import math
import os
import re
from dataclasses import dataclass
from decimal import Decimal
from typing import Any, NamedTuple, Optional, Union

import numpy as np

from .._convert import COS30, EXACT, SIN30, Exact, array3, decimal_of, mm_text, positive_number, warn_dropped
from .._files import source_text
from ..conventions import Convention
from ..errors import InputError
from ..legs import Leg
from ..robot import DEFAULT_LEG_ANGLES, ArrayLike, Delta
from ..robotfile import FileFormat, decimal_text, deg_to_rad, leg_differences, rad_to_deg_text
from ..robotfile.differences import quantity_text
from ._shared import promise, FirmwareConfigError, bed_cylinder, check_shape, firmware_leg_angles, radius_difference

__all__ = ["KlipperConfig", "KlipperRobot", "read_klipper", "from_klipper", "to_klipper",
           "klipper_angles_to_theta1", "theta1_to_klipper_angles", "klipper_position_mm_to_p",
           "p_to_klipper_position_mm", "KLIPPER_DEFAULT_ANGLES_DEG", "CONVENTION", "workspace_settings",
           "FILE_FORMAT"]

#: Klipper's default stepper angles (degrees) of stepper_a, stepper_b, stepper_c.
KLIPPER_DEFAULT_ANGLES_DEG: tuple[float, float, float] = (30.0, 150.0, 270.0)
_STEPPERS = ("stepper_a", "stepper_b", "stepper_c")
_SAVE_CONFIG = re.compile(r"^#\*# <-+ SAVE_CONFIG -+>\s*$")


@dataclass(frozen=True)
class KlipperConfig:
    """The kinematic settings of a rotary-delta printer.cfg (millimetres, degrees).

    The numbers that :func:`read_klipper` returns are floats that also keep their decimal text,
    which :func:`from_klipper` converts exactly; plain floats are taken as their shortest decimal.
    """

    shoulder_radius_mm: float
    shoulder_height_mm: float
    #: stepper_a's arm lengths, the default of the other steppers (as in Klipper).
    upper_arm_length_mm: float
    lower_arm_length_mm: float
    #: The ``angle`` of stepper_a, stepper_b, stepper_c (default 30, 150, 270).
    angles_deg: tuple[float, float, float] = KLIPPER_DEFAULT_ANGLES_DEG
    #: The arm lengths of stepper_a, stepper_b, stepper_c; by default stepper_a's for each. The
    #: first must be stepper_a's.
    upper_arm_lengths_mm: Optional[tuple[float, float, float]] = None
    lower_arm_lengths_mm: Optional[tuple[float, float, float]] = None
    #: The ``position_endstop`` of stepper_a, stepper_b, stepper_c (mm, the nozzle's height at the
    #: centre when the endstop triggers; b and c default to a's, as in Klipper); None when stepper_a
    #: has none.
    position_endstop_mm: Optional[tuple[float, float, float]] = None
    #: ``[printer] minimum_z_position`` (mm; Klipper's default 0 when None).
    minimum_z_position_mm: Optional[float] = None

    def robot(self) -> Delta:
        """The robot these settings describe (:func:`from_klipper`'s)."""
        return from_klipper(self).robot

    def __post_init__(self) -> None:
        for name, first in (("upper_arm_lengths_mm", self.upper_arm_length_mm),
                            ("lower_arm_lengths_mm", self.lower_arm_length_mm)):
            values = getattr(self, name)
            if values is None:
                values = (first,) * 3
            values = tuple(values)
            if len(values) != 3 or values[0] != first:
                raise InputError(f"{name} must be three lengths (stepper_a, b, c), the first {first!r} (stepper_a's); "
                                 f"got {values!r}")
            object.__setattr__(self, name, values)


class KlipperRobot(NamedTuple):
    """What :func:`from_klipper` returns: ``robot, shoulder_height_mm = from_klipper(cfg)``."""

    robot: Delta
    #: Klipper's shoulder_height (mm): the z offset of the positions (:func:`klipper_position_mm_to_p`).
    shoulder_height_mm: float


def _cfg_lines(text: str) -> dict[tuple[str, str | None], int]:
    """The 1-based line of each ``[section]`` (option None) and of each option in it, the last
    one that counts (a SAVE_CONFIG block's settings after the rest), as Klipper reads them."""
    out: dict[tuple[str, str | None], int] = {}
    section = ""
    saved = False
    for number, line in enumerate(text.splitlines(), start=1):
        if _SAVE_CONFIG.match(line):
            saved = True
            continue
        if saved:
            if not line.startswith("#*#"):
                continue
            line = line[3:]
        stripped = line.strip()
        if not stripped or stripped[0] in "#;":
            continue
        m = re.match(r"^\[([^\]]+)\]", stripped)
        if m:
            section = m.group(1).strip()
            out.setdefault((section, None), number)
            continue
        if line[:1] in " \t":  # a continuation line
            continue
        m = re.match(r"^([^:=\s]+)\s*[:=]", stripped)
        if m and section:
            out[(section, m.group(1).strip().lower())] = number
    return out


def _parse_cfg(text: str, name: str) -> configparser.RawConfigParser:  # noqa: C901
    """Parses a Klipper config the way Klipper does: ``:`` or ``=``, ``#``/``;`` comments, and the
    SAVE_CONFIG block at the end (lines prefixed ``#*#``) overriding the settings above it. Errors
    name the file's line."""
    lines = text.splitlines()
    main, saved, before = lines, [], 0
    for i, line in enumerate(lines):
        if _SAVE_CONFIG.match(line):
            main = lines[:i]
            saved = [s[4:] if s.startswith("#*# ") else s[3:] if s.startswith("#*#") else s for s in lines[i + 1:]]
            # The block opens with a "DO NOT EDIT" line; its settings start at the first section. The
            # lines before them are read as blank lines, so that the parser's line numbers are the file's.
            first = next((k for k, s in enumerate(saved) if s.lstrip().startswith("[")), len(saved))
            saved, before = saved[first:], i + 1 + first
            break
    parser = configparser.RawConfigParser(strict=False, inline_comment_prefixes=("#", ";"),
                                          comment_prefixes=("#", ";"), interpolation=None)
    try:
        parser.read_string("\n".join(main), source=name)
        if saved:
            parser.read_string("\n" * before + "\n".join(saved), source=f"{name} (SAVE_CONFIG block)")
    except configparser.Error as e:
        # A ParsingError (a line that is neither a section nor an option) has the lines in ``errors``.
        number: int | None = getattr(e, "lineno", None)
        if number is None and isinstance(e, configparser.ParsingError) and e.errors:
            number = e.errors[0][0]
        detail = " ".join(str(e).split())
        raise FirmwareConfigError(f"not a Klipper config: {detail}", name, number) from None
    return parser


def _cfg_float(parser: configparser.RawConfigParser, section: str, option: str, name: str, *, positive: bool = True,
               lines: dict[tuple[str, str | None], int] | None = None) -> float:
    text = parser.get(section, option).strip()
    line = None if lines is None else lines.get((section, option), lines.get((section, None)))

    def fail(detail: str) -> FirmwareConfigError:
        return FirmwareConfigError(f"[{section}] {option}: {detail}", name, line, f"{section}.{option}")

    if not re.fullmatch(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(inf|infinity|nan)", text, re.I):
        raise fail(f"{text!r} is not a number")
    v = float(text)
    if not math.isfinite(v):
        raise fail(f"must be finite (got {text})")
    if positive and v <= 0.0:
        raise fail(f"must be positive (got {text} mm)")
    return Exact(v, "decimal", Decimal(text))  # the decimal as written, for an exact conversion


def read_klipper(source: Union[str, "os.PathLike[str]"], name: str | None = None) -> KlipperConfig:
    """The kinematic settings of a Klipper printer.cfg (its text, or a path to it).

    Reads ``[printer]`` (``kinematics: rotary_delta``, ``shoulder_radius``, ``shoulder_height``)
    and ``[stepper_a]`` (``upper_arm_length``, ``lower_arm_length``), where Klipper reads them;
    ``[stepper_b]`` and ``[stepper_c]`` may give their own arm lengths (a robot as built: each
    defaults to stepper_a's) and each stepper its ``angle``; and, for the workspace limits,
    ``[printer] minimum_z_position`` and each stepper's ``position_endstop`` when given.
    ``name``: the file's name in messages (default: the path, or "printer.cfg text"). Raises
    :class:`FirmwareConfigError` (an :class:`~clavel.errors.InputError`) naming the line, the
    section and the option.
    """
    text, name = source_text(source, name, "printer.cfg")
    parser = _parse_cfg(text, name)
    lines = _cfg_lines(text)
    includes = [s for s in parser.sections() if s.startswith("include ")]
    hint = f" (this file includes {', '.join(s[8:].strip() for s in includes)}: merge them first)" if includes else ""

    def need(section: str, option: str) -> None:
        if not parser.has_section(section):
            raise FirmwareConfigError(f"no [{section}] section{hint}", name, None, section)
        if not parser.has_option(section, option):
            raise FirmwareConfigError(f"[{section}] {option} is missing{hint}", name, lines.get((section, None)),
                                      f"{section}.{option}")

    def number(section: str, option: str, positive: bool = True) -> float:
        return _cfg_float(parser, section, option, name, positive=positive, lines=lines)

    need("printer", "kinematics")
    kinematics = parser.get("printer", "kinematics").strip()
    if kinematics != "rotary_delta":
        raise FirmwareConfigError(f"[printer] kinematics is {kinematics!r}; clavel reads 'rotary_delta' "
                                  f"(a linear delta is kinematics: delta)", name,
                                  lines.get(("printer", "kinematics")), "printer.kinematics")
    for option in ("shoulder_radius", "shoulder_height"):
        need("printer", option)
    for option in ("upper_arm_length", "lower_arm_length"):
        need("stepper_a", option)
    shoulder_radius = number("printer", "shoulder_radius")
    shoulder_height = number("printer", "shoulder_height")
    arms: dict[str, tuple[float, float, float]] = {}
    for option in ("upper_arm_length", "lower_arm_length"):
        first = number("stepper_a", option)
        second, third = (
            number(stepper, option) if parser.has_section(stepper) and parser.has_option(stepper, option) else first
            for stepper in _STEPPERS[1:])
        arms[option] = (first, second, third)
    angles: list[float] = []
    for stepper, default in zip(_STEPPERS, KLIPPER_DEFAULT_ANGLES_DEG):
        if parser.has_section(stepper) and parser.has_option(stepper, "angle"):
            angles.append(number(stepper, "angle", positive=False))
        else:
            angles.append(default)
    endstops: tuple[float, float, float] | None = None
    if parser.has_section("stepper_a") and parser.has_option("stepper_a", "position_endstop"):
        first = number("stepper_a", "position_endstop", positive=False)
        second, third = (
            number(stepper, "position_endstop", positive=False)
            if parser.has_section(stepper) and parser.has_option(stepper, "position_endstop") else first
            for stepper in _STEPPERS[1:])
        endstops = (first, second, third)
    minimum_z = (number("printer", "minimum_z_position", positive=False)
                 if parser.has_option("printer", "minimum_z_position") else None)
    return KlipperConfig(shoulder_radius_mm=shoulder_radius, shoulder_height_mm=shoulder_height,
                         upper_arm_length_mm=arms["upper_arm_length"][0],
                         lower_arm_length_mm=arms["lower_arm_length"][0],
                         angles_deg=(angles[0], angles[1], angles[2]),
                         upper_arm_lengths_mm=arms["upper_arm_length"],
                         lower_arm_lengths_mm=arms["lower_arm_length"],
                         position_endstop_mm=endstops, minimum_z_position_mm=minimum_z)


def from_klipper(source: Union[str, "os.PathLike[str]", KlipperConfig],
                 platform_radius: float | None = None) -> KlipperRobot:
    """The robot of a Klipper printer.cfg (text, path, or a :class:`KlipperConfig`).

    Klipper gives only R - r (``shoulder_radius``); ``platform_radius`` (r, metres) defaults to
    shoulder_radius / 1000, so R = 2 r. Only R - r enters the kinematics and the Jacobians (see
    ``docs/CONVENTIONS.md``); give the effector's real joint radius when it is known.
    Returns ``(robot, shoulder_height_mm)``.

    Steppers with arm lengths of their own give a robot as built (``Delta.from_legs``): each leg
    the paper's leg of R, r, its stepper's lengths and angle; its nominal robot has stepper_a's
    lengths (the other steppers' default in Klipper) at the steppers' angles. Otherwise the
    robot is the paper's.

    The numbers are converted in decimal and rounded once, as in robot files: the lengths are the
    file's decimals scaled by 1/1000, R is r (as its shortest decimal) plus that of
    shoulder_radius, and leg angle i is stepper angle i - 30 degrees. So the text of
    :func:`to_klipper` with the robot's own r gives back the robot bit for bit.
    """
    cfg = source if isinstance(source, KlipperConfig) else read_klipper(source)
    difference = decimal_of(cfg.shoulder_radius_mm).scaleb(-3, EXACT)
    r = float(difference) if platform_radius is None else positive_number(platform_radius, "platform_radius", "m")
    R = float(EXACT.add(Decimal(repr(r)), difference))
    legs = tuple(deg_to_rad(EXACT.subtract(decimal_of(a), 30)) for a in cfg.angles_deg)
    # The per-stepper lengths: never None once KlipperConfig.__post_init__ has run (hence the ignores).
    upper = [float(decimal_of(v).scaleb(-3, EXACT)) for v in cfg.upper_arm_lengths_mm]  # type: ignore[union-attr]
    lower = [float(decimal_of(v).scaleb(-3, EXACT)) for v in cfg.lower_arm_lengths_mm]  # type: ignore[union-attr]
    robot = Delta(base_radius=R, platform_radius=r, upper_arm=upper[0], forearm=lower[0], leg_angles=legs)
    if len(set(upper)) > 1 or len(set(lower)) > 1:
        robot = Delta.from_legs([Leg.ideal(R, r, a, b, phi) for a, b, phi in zip(upper, lower, legs)], nominal=robot)
    return KlipperRobot(robot, float(cfg.shoulder_height_mm))


def to_klipper(robot: Delta, shoulder_height_mm: float, current: Optional[KlipperConfig] = None) -> str:
    """The kinematic settings of ``robot`` for a Klipper printer.cfg: the ``[printer]`` section
    (``kinematics``, ``shoulder_radius``, ``shoulder_height``) and the ``[stepper_a]`` arm lengths
    (where Klipper reads them), with each stepper's ``angle`` when the legs are not exactly at the
    default angles. Klipper requires shoulder_radius = R - r > 0: robots with r >= R raise
    InputError.

    ``current``: the printer.cfg being updated (:func:`read_klipper`): its ``position_endstop``
    and ``minimum_z_position`` are written too, so that the block is complete (for a robot as
    built, the endstops corrected by its zero offsets, below).

    The paper's robot: every number is written exactly (R - r in decimal, the lengths in mm, the
    angles as the shortest degrees plus 30), so that :func:`from_klipper` reads the robot back
    bit for bit; ``current``'s endstops and minimum z as they were written.

    A robot as built (a calibrated robot): the numbers of
    :func:`clavel.calibration.klipper.klipper_settings`, the one path to Klipper's settings that
    ``clavel calibrate --klipper`` takes too (so both give the same text to the digit): each
    leg read as Klipper's (its arm's plane, the radius and height of its shoulder), the common
    shoulder_radius and shoulder_height their means, each stepper's angle and arm lengths, and,
    given ``current``, each position_endstop corrected by the leg's zero offset; numbers to six
    decimals (:func:`~clavel.calibration.klipper.klipper_number`). What Klipper cannot hold (each
    leg's radius and height apart from the mean, a shoulder off its arm's plane, a tilted axis;
    the zero offsets without ``current``'s endstops) gives one
    :class:`~clavel.conventions.DroppedParameterWarning` each, and so do joint limits (Klipper's
    rotary_delta has none).
    """
    h = positive_number(shoulder_height_mm, "shoulder_height_mm", "mm")
    difference = radius_difference(robot, "Klipper needs shoulder_radius")
    if leg_differences(robot):
        return _as_built_settings(robot, h, current)
    angles_rad = firmware_leg_angles(robot)
    warn_dropped(robot, "klipper", "Klipper's rotary_delta", "mm", expressible=("upper_arm", "forearm", "leg_angle"))

    steppers: list[list[str]] = [[], [], []]
    if tuple(angles_rad) != tuple(DEFAULT_LEG_ANGLES):
        for lines, phi in zip(steppers, angles_rad):
            lines.append(f"angle: {decimal_text(EXACT.add(Decimal(rad_to_deg_text(phi)), 30))}")
    steppers[0].append(f"upper_arm_length: {mm_text(robot.upper_arm)}")
    steppers[0].append(f"lower_arm_length: {mm_text(robot.forearm)}")
    if current is not None and current.position_endstop_mm is not None:
        for lines, x in zip(steppers, current.position_endstop_mm):
            lines.append(f"position_endstop: {decimal_text(decimal_of(x))}")
    out = ["# The kinematic settings of a rotary Delta robot, written by clavel (lengths in mm).",
           "# Merge them into printer.cfg: the other settings of these sections are not included.",
           "[printer]",
           "kinematics: rotary_delta",
           f"shoulder_radius: {decimal_text(difference.scaleb(3, EXACT))}",
           f"shoulder_height: {decimal_text(Decimal(repr(h)))}"]
    if current is not None and current.minimum_z_position_mm is not None:
        out.append(f"minimum_z_position: {decimal_text(decimal_of(current.minimum_z_position_mm))}")
    for stepper, lines in zip(_STEPPERS, steppers):
        if lines:
            out += ["", f"[{stepper}]"] + lines
    return "\n".join(out) + "\n"


def _as_built_settings(robot: Delta, shoulder_height_mm: float, current: Optional[KlipperConfig]) -> str:
    """:func:`to_klipper` of a robot as built: the calibration's path, and a warning per dropped part."""
    import warnings

    from ..calibration.klipper import klipper_settings
    from ..conventions import DroppedParameterWarning

    s = klipper_settings(robot, shoulder_height_mm=shoulder_height_mm, current=current)
    who = "Klipper's rotary_delta"
    for leg, field, value, what in s.dropped:
        warnings.warn(DroppedParameterWarning(f"{who}: {what}: Klipper cannot hold it, dropped", "klipper", leg, field, value,
                                              0.0), stacklevel=3)
    if "[stepper_a] position_endstop" not in s.settings:
        for d in leg_differences(robot):
            if d.field == "zero_offset":
                shown = quantity_text(d.value, d.unit, "mm", against=d.nominal)
                warnings.warn(DroppedParameterWarning(
                    f"{who}: leg {d.leg} zero_offset {shown} is Klipper's position_endstop: give the printer.cfg "
                    f"being updated (its position_endstop and shoulder_height) for the corrected ones", "klipper",
                    d.leg, d.field, d.value, d.nominal), stacklevel=3)
    warn_dropped(robot, "klipper", who, "mm", kept=lambda d: True)  # the joint limits
    return s.text


def klipper_angles_to_theta1(angles: ArrayLike) -> np.ndarray:
    """Klipper's arm angles (rad, stepper_a, b, c) -> clavel's theta1 (legs 0, 1, 2): the same."""
    return array3(angles, "angles")


def theta1_to_klipper_angles(theta1: ArrayLike) -> np.ndarray:
    """clavel's theta1 -> Klipper's arm angles (rad): the same numbers."""
    return array3(theta1, "theta1")


def klipper_position_mm_to_p(position_mm: ArrayLike, shoulder_height_mm: float) -> np.ndarray:
    """Klipper's toolhead (x, y, z) (mm, bed frame) -> clavel's
    p = Rz(-30 deg)(x, y, z - shoulder_height) / 1000 (m)."""
    q = array3(position_mm, "position_mm")
    q[..., 2] -= float(shoulder_height_mm)
    return _rotate_z(q, COS30, -SIN30) / 1000.0


def p_to_klipper_position_mm(p: ArrayLike, shoulder_height_mm: float) -> np.ndarray:
    """clavel's p (m) -> Klipper's toolhead (x, y, z) = 1000 Rz(+30 deg) p + (0, 0, shoulder_height) (mm)."""
    q = _rotate_z(1000.0 * array3(p, "p"), COS30, SIN30)
    q[..., 2] += float(shoulder_height_mm)
    return q


def _rotate_z(v: np.ndarray, cos_a: float, sin_a: float) -> np.ndarray:
    """Rz(alpha) v for arrays (..., 3)."""
    out = np.empty_like(v)
    out[..., 0] = v[..., 0] * cos_a - v[..., 1] * sin_a
    out[..., 1] = v[..., 0] * sin_a + v[..., 1] * cos_a
    out[..., 2] = v[..., 2]
    return out


#: Klipper's convention of poses: its bed frame (z up from the bed), turned by -30 degrees; its
#: arm angles are clavel's theta1, its steppers a, b, c clavel's legs 1, 2, 3.
CONVENTION = Convention("klipper", "Klipper", -30, 1, (0, 1, 2), True, ("a", "b", "c"))


def workspace_settings(cylinder: Any, shoulder_height_mm: float | None, robot: Delta | None = None) -> str:
    """The inscribed cylinder (``clavel.analysis.inscribed_cylinder``: clavel's frame, metres) as
    Klipper's ``minimum_z_position`` in the bed frame of shoulders ``shoulder_height_mm`` above the
    bed; its maximum height (the lowest ``position_endstop``) and the radius Klipper computes
    itself (for ``robot``, when given) are said in comments. Rounded inward to 0.001 mm
    (:func:`clavel.firmware.workspace_settings`)."""
    check_shape("klipper", cylinder, "cylinder")
    radius, z_lo, z_hi = bed_cylinder("klipper", cylinder, shoulder_height_mm)
    lines = ["# Workspace limits from clavel's inscribed cylinder (bed frame, mm): every point of the",
             f"# cylinder of radius {radius} mm from z = {z_lo} to z = {z_hi} mm is {promise(cylinder)}.",
             "[printer]",
             f"minimum_z_position: {z_lo}",
             f"# Klipper's maximum z is the lowest position_endstop of the steppers: keep it at or below {z_hi}.",
             "# Klipper limits the radius itself (min(shoulder_radius + upper_arm_length, lower_arm_length -",
             f"# shoulder_radius)); the slicer's bed: a circle of radius {radius} mm, height {z_hi} mm."]
    if robot is not None:
        diff = (robot.base_radius - robot.platform_radius) * 1000.0
        own = min(diff + min(leg.upper_arm for leg in robot.legs) * 1000.0,
                  min(leg.forearm for leg in robot.legs) * 1000.0 - diff)
        lines.append(f"# (Klipper's own radius limit for this robot: {own:.3f} mm.)")
        if own < float(radius):
            lines.append(f"# Klipper's own limit is the smaller: the slicer's bed radius is at most {own:.3f} mm.")
    return "\n".join(lines) + "\n"


#: A printer.cfg as a robot file (:mod:`clavel.robotfile.formats`): ``[printer]`` or a
#: ``kinematics:`` option. A line of a Klipper config (``option: value``, which TOML does not
#: have, or its ``[printer]`` section) in a text TOML cannot read: the error says what clavel reads.
#: The patterns are anchored at a line's start and never cross a line ([ \t], not \s, which would
#: take every newline after it and make a failed search quadratic).
_KLIPPER_LINE = re.compile(r"^[ \t]*(\[printer\]|kinematics[ \t]*[:=][ \t]*\w|[A-Za-z_]\w*[ \t]*:[ \t]*\S)", re.M)
_PRINTER = re.compile(r"^[ \t]*(\[printer\]|kinematics[ \t]*[:=])", re.M)
# A config's section and a Klipper option (name: value, which TOML does not have): a truncated
# printer.cfg (no [printer] yet) is still Klipper's, and its reader says what is missing.
_SECTION = re.compile(r"^[ \t]*\[[A-Za-z_][\w ]*\][ \t]*([#;].*)?$", re.M)
_OPTION = re.compile(r"^[A-Za-z_]\w*[ \t]*:", re.M)


def _is_printer_cfg(text: str) -> bool:
    return bool(_PRINTER.search(text) or (_SECTION.search(text) and _OPTION.search(text)))


def _robot_file(text: str, path: str) -> tuple[Delta, tuple[str, str], float | None]:
    robot, height_mm = from_klipper(read_klipper(text, name=path))
    return robot, ("mm", "deg"), height_mm


FILE_FORMAT = FileFormat("klipper", "a Klipper printer.cfg ([printer] with kinematics: rotary_delta)",
                         _is_printer_cfg, _robot_file, resembles=lambda text: bool(_KLIPPER_LINE.search(text)))
