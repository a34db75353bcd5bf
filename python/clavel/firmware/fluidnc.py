"""FluidNC's rotary delta (``kinematics: parallel_delta``, Kinematics/ParallelDelta.cpp): its
config.yaml read and written (both generations of its settings), the robot it describes, its
convention of poses and its workspace settings.

============================  =================================================================
robot                         :func:`read_fluidnc` (the settings, :class:`FluidNCConfig`, and
                              the generation it found), :func:`from_fluidnc`, :func:`to_fluidnc`
                              (the ``kinematics: parallel_delta:`` section: ``crank_mm``,
                              ``base_triangle_mm``, ``linkage_mm``, ``end_effector_triangle_mm``,
                              ``up_degrees``; FluidNC 3's ``max_z_mm`` and ``soft_limits`` on
                              request)
poses                         :data:`CONVENTION` (``--convention fluidnc``: the tutorial code's),
                              :func:`with_up_degrees` (FluidNC 4's joint limit on a robot),
                              :func:`homed_offset_mm` (FluidNC 4's coordinates after homing)
workspace                     :func:`workspace_settings` (``up_degrees``; FluidNC 3: ``max_z_mm``,
                              ``soft_limits``)
robot files                   :data:`FILE_FORMAT` (a config.yaml is a robot file)
============================  =================================================================

FluidNC takes the tutorial code's parameters and formulas (delta_calcAngleYZ, the forward
three-sphere solution; docs/CONVENTIONS.md, "The tutorial code"): f, the side of the base triangle
(``base_triangle_mm``); e, the side of the end-effector triangle; rf, the upper arm (``crank_mm``);
re, the parallelogram (``linkage_mm``); millimetres. Its frame is the tutorial's (z = 0 in the
plane of the motor axes, the platform below at z < 0, x and y turned by 90 degrees from clavel's)
and so is its angle (0 with the arm horizontal, positive downward). clavel's robot is
R = f / (2 sqrt 3), r = e / (2 sqrt 3), a = rf, b = re, with clavel's default leg angles.

Two generations of FluidNC's ``parallel_delta`` (:data:`GENERATIONS`), told apart by their keys:

* ``"3"``, FluidNC 3 (up to v3.9.9, 2025-10-03): ``homing_mpos_radians``, ``soft_limits`` and
  ``max_z_mm`` (the highest z it takes); motor positions in radians; no angle limit.
* ``"4"``, FluidNC 4 (the change of 2025-10-20, released from v4.0.0-pre1 of 2025-11-21; clavel
  follows it to v4.0.5-pre2 of 2026-08-19): those three keys are gone (FluidNC 4 stops with a
  configuration alarm on them) and ``up_degrees`` is new (-90 to 0, default -30): the arms' angle
  once homed, and the highest FluidNC's inverse accepts (it refuses an arm raised above it, with 1
  degree of slack for rounding); motor positions in degrees (``steps_per_mm`` is steps per
  degree); after homing it offsets its coordinates (:func:`homed_offset_mm`).

A file with neither generation's own keys is read as FluidNC 4's (the current). What FluidNC
cannot express (per-leg differences, leg angles other than the fixed ones, joint limits but
FluidNC 4's upper arm angle) is written as the nominal value or left out, with a
:class:`~clavel.conventions.DroppedParameterWarning` each. FluidNC constrains a value outside its
range (``crank_mm`` 50..500 mm, the other lengths 20..500 mm, ``up_degrees`` -90..0) to the
nearest end: such a file is read as FluidNC runs it, with a
:class:`~clavel.firmware.FirmwareRangeWarning`, and a robot FluidNC would change is not written
(InputError). FluidNC computes in single precision (``float``).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any, Sequence, Union

import numpy as np

from .. import limits
from .._convert import DroppedParameterWarning, mm_text, require_default_legs, warn_dropped
from .._files import source_text
from ..conventions import Convention
from ..errors import InputError, PoseError
from ..legs import JointLimits
from ..robot import Delta
from ..robotfile import FileFormat, decimal_text, deg_to_rad, rad_to_deg_text
from ._shared import (promise, FirmwareConfigError, FirmwareRangeWarning, FirmwareWarning, Source, check_shape, decimal_setting, finite,
                      inward_mm, outside, radius_to_side_text, tutorial_robot)

__all__ = ["FluidNCConfig", "GENERATIONS", "FLUIDNC_DEFAULTS", "FLUIDNC_DEFAULTS_3", "FLUIDNC_RANGES",
           "UP_DEGREES_DEFAULT", "read_fluidnc", "from_fluidnc", "to_fluidnc", "with_up_degrees", "up_degrees_of",
           "homed_offset_mm", "CONVENTION", "workspace_settings", "FILE_FORMAT"]

#: FluidNC's generations of ``parallel_delta`` settings, oldest first; the last is the current.
GENERATIONS: tuple[str, str] = ("3", "4")
#: What each generation is, for messages and comments.
GENERATION_TITLES: dict[str, str] = {
    "3": "FluidNC 3 (up to v3.9.9; motor positions in radians)",
    "4": "FluidNC 4 (from the change of 2025-10-20, v4.0.0-pre1 on; motor positions in degrees)"}
#: FluidNC 4's default ``up_degrees`` (ParallelDelta.h).
UP_DEGREES_DEFAULT = Decimal("-30.0")
#: FluidNC 4's defaults (ParallelDelta.h) of the parallel_delta settings a config.yaml leaves out.
FLUIDNC_DEFAULTS: dict[str, object] = {
    "crank_mm": 70.0, "base_triangle_mm": 179.437, "linkage_mm": 133.5, "end_effector_triangle_mm": 86.603,
    "kinematic_segment_len_mm": 1.0, "use_servos": False, "up_degrees": -30.0,
}
#: FluidNC 3's defaults of the same (its ParallelDelta.h up to v3.9.9).
FLUIDNC_DEFAULTS_3: dict[str, object] = {
    "crank_mm": 70.0, "base_triangle_mm": 179.437, "linkage_mm": 133.5, "end_effector_triangle_mm": 86.603,
    "kinematic_segment_len_mm": 1.0, "homing_mpos_radians": 0.0, "soft_limits": False, "max_z_mm": 0.0,
    "use_servos": True,
}
#: The keys of one generation only, and the generation they belong to.
_OWN_KEYS = {"homing_mpos_radians": "3", "soft_limits": "3", "max_z_mm": "3", "up_degrees": "4"}
#: The ranges FluidNC's configuration handler accepts (mm; ``up_degrees`` in degrees).
FLUIDNC_RANGES: dict[str, tuple[float, float]] = {
    "crank_mm": (50.0, 500.0), "base_triangle_mm": (20.0, 500.0), "linkage_mm": (20.0, 500.0),
    "end_effector_triangle_mm": (20.0, 500.0), "kinematic_segment_len_mm": (0.05, 20.0), "max_z_mm": (-10000.0, 0.0),
    "up_degrees": (-90.0, 0.0),
}
_FLUIDNC_LENGTHS = ("crank_mm", "base_triangle_mm", "linkage_mm", "end_effector_triangle_mm")
_FLUIDNC_FLAGS = ("soft_limits", "use_servos")


_FLUIDNC_NAMES = {"upper_arm": "crank_mm", "base_radius": "base_triangle_mm", "forearm": "linkage_mm",
                  "platform_radius": "end_effector_triangle_mm"}


@dataclass(frozen=True)
class FluidNCConfig:
    """The ``kinematics: parallel_delta:`` settings of a FluidNC config.yaml (mm, degrees, radians),
    as FluidNC runs them: the tutorial's rf (``crank_mm``), f (``base_triangle_mm``), re
    (``linkage_mm``), e (``end_effector_triangle_mm``) as the decimals the file wrote (constrained
    to FluidNC's ranges, as FluidNC does); FluidNC 3's ``max_z_mm`` (it refuses targets above it),
    ``soft_limits``, ``homing_mpos_radians`` (their defaults in a FluidNC 4 file, which has none);
    ``given``: the keys the file set (the others are the generation's defaults); ``lines``: each
    given key's line; ``generation``: ``"3"`` or ``"4"`` (:data:`GENERATIONS`); ``found``: what
    told it (``"up_degrees at line 9"``; empty when the file has neither generation's own keys and
    is read as FluidNC 4's); ``up_degrees``: FluidNC 4's upper arm angle (deg; the default -30
    in a FluidNC 3 file, which does not check it)."""

    crank_mm: Decimal
    base_triangle_mm: Decimal
    linkage_mm: Decimal
    end_effector_triangle_mm: Decimal
    max_z_mm: Decimal
    homing_mpos_radians: Decimal
    soft_limits: bool
    given: frozenset[str]
    lines: dict[str, int] = field(default_factory=dict)
    name: str = "config.yaml"
    generation: str = "4"
    found: str = ""
    up_degrees: Decimal = UP_DEGREES_DEFAULT

    @property
    def said(self) -> str:
        """Which generation the file is and why, for people: "FluidNC 4 (...): up_degrees at line 9"."""
        why = self.found or "neither generation's own keys, read as the current"
        return f"{GENERATION_TITLES[self.generation]}: {why}"


def _check_yaml(text: str, shown: str) -> None:
    """The YAML text's collections nested at most ``nesting`` deep and its nodes at most ``keys``
    (:mod:`clavel.limits`), from the parser's events (which do not recurse), before the composer
    (which recurses once per level) sees them; a :class:`FirmwareConfigError` naming the line."""
    import yaml

    lim = limits.current()
    depth = nodes = 0

    def line(event: yaml.Event) -> int | None:
        return None if event.start_mark is None else event.start_mark.line + 1

    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > lim.nesting:
                raise FirmwareConfigError(limits.said(f"collections nested more than {lim.nesting} deep", "nesting"),
                                          shown, line(event))
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1
        if isinstance(event, (yaml.NodeEvent, yaml.CollectionStartEvent)):
            nodes += 1
            if nodes > lim.keys:
                raise FirmwareConfigError(limits.said(f"more than {lim.keys:,} nodes", "keys"), shown, line(event))


def read_fluidnc(source: Source, name: str | None = None) -> FluidNCConfig:
    """The ``kinematics: parallel_delta:`` settings of a FluidNC config.yaml (its text, or a path to
    it), of either generation (:data:`GENERATIONS`: FluidNC 3's ``max_z_mm``, ``soft_limits`` or
    ``homing_mpos_radians``, or FluidNC 4's ``up_degrees``; neither: FluidNC 4's), said in the
    result's ``generation``, ``found`` and ``said``. Keys match without regard to case, as
    FluidNC's parser does. Raises :class:`~clavel.firmware.FirmwareConfigError` naming the line
    and the key when the file is not YAML, has other kinematics, a key FluidNC does not know or
    keys of both generations (FluidNC stops with a configuration alarm on a key it does not
    know), or a value that is not a number (a boolean); a number outside FluidNC's range is
    constrained to it, as FluidNC does, with a :class:`FirmwareRangeWarning`."""
    import yaml

    text, shown = source_text(source, name, "config.yaml", "kinematics")
    try:
        _check_yaml(text, shown)  # nesting and nodes bounded before the composer, which recurses
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = None if mark is None else mark.line + 1
        what = getattr(e, "problem", None) or getattr(e, "context", None) or str(e)
        if isinstance(e, yaml.reader.ReaderError):  # a character YAML refuses: its message has two lines
            line = text.count("\n", 0, e.position) + 1
            what = f"the character #x{e.character:04x} is not allowed in YAML" if isinstance(e.character, int) \
                else f"the character {e.character!r} is not allowed in YAML"
        raise FirmwareConfigError(f"not YAML: {' '.join(str(what).split())}", shown, line) from None

    def mapping(node: object, where: str) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        if not isinstance(node, yaml.MappingNode):
            line = node.start_mark.line + 1 if isinstance(node, yaml.Node) else None
            raise FirmwareConfigError(f"{where} must be a mapping of settings", shown, line, where)
        items: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key, value in node.value:
            if isinstance(key, yaml.ScalarNode):
                items[key.value.lower()] = (key, value)
        return items

    if root is None:
        raise FirmwareConfigError("empty: no kinematics: parallel_delta: section", shown)
    top = mapping(root, "the file")
    if "kinematics" not in top:
        raise FirmwareConfigError("no kinematics: section: not a FluidNC parallel delta", shown, None, "kinematics")
    kinematics = mapping(top["kinematics"][1], "kinematics")
    if "parallel_delta" not in kinematics:
        other = ", ".join(k.value for k, _ in kinematics.values()) or "none"
        raise FirmwareConfigError(f"kinematics is {other}, not parallel_delta: not a FluidNC parallel delta", shown,
                                  top["kinematics"][0].start_mark.line + 1, "kinematics")
    _, settings_node = kinematics["parallel_delta"]
    settings = {} if isinstance(settings_node, yaml.ScalarNode) and settings_node.value in ("", "~", "null") \
        else mapping(settings_node, "kinematics.parallel_delta")
    own: dict[str, list[tuple[str, int]]] = {"3": [], "4": []}
    for key, (k, _) in settings.items():
        if key in _OWN_KEYS:
            own[_OWN_KEYS[key]].append((k.value, k.start_mark.line + 1))
    if own["3"] and own["4"]:
        (old, old_line), (new, new_line) = own["3"][0], own["4"][0]
        raise FirmwareConfigError(
            f"{new} (line {new_line}) is FluidNC 4's and {old} (line {old_line}) FluidNC 3's: each generation stops "
            f"with a configuration alarm on the other's key; keep one generation's", shown, max(old_line, new_line),
            f"kinematics.parallel_delta.{new.lower()}")
    generation = "3" if own["3"] else "4"
    found = ", ".join(f"{key} at line {line}" for key, line in own[generation])
    defaults = FLUIDNC_DEFAULTS_3 if generation == "3" else FLUIDNC_DEFAULTS
    values: dict[str, object] = dict(defaults)
    lines: dict[str, int] = {}
    for key, (k, v) in settings.items():
        line, field_name = k.start_mark.line + 1, f"kinematics.parallel_delta.{key}"
        if key not in FLUIDNC_DEFAULTS and key not in FLUIDNC_DEFAULTS_3:
            raise FirmwareConfigError(f"{k.value}: not a parallel_delta setting (FluidNC stops with a configuration "
                                      f"alarm); its settings are {', '.join(FLUIDNC_DEFAULTS)} (FluidNC 4) or "
                                      f"{', '.join(FLUIDNC_DEFAULTS_3)} (FluidNC 3)", shown, line, field_name)
        lines[key] = line
        raw = v.value if isinstance(v, yaml.ScalarNode) else None
        if key in _FLUIDNC_FLAGS:
            if raw is None or raw.lower() not in ("true", "false"):
                raise FirmwareConfigError(f"{key}: must be true or false (got {raw!r})", shown, line, field_name)
            values[key] = raw.lower() == "true"
            continue
        number = None if raw is None else decimal_setting(raw)
        if number is None:
            raise FirmwareConfigError(f"{key}: {raw!r} is not a finite number", shown, line, field_name)
        if key in _FLUIDNC_LENGTHS and not number > 0:
            raise FirmwareConfigError(f"{key}: must be positive (got {raw} mm)", shown, line, field_name)
        if key in FLUIDNC_RANGES:
            unit = "deg" if key == "up_degrees" else "mm"
            said = outside(key, float(number), FLUIDNC_RANGES[key], unit)
            if said is not None:
                lo, hi = FLUIDNC_RANGES[key]
                number = Decimal(repr(lo if number < lo else hi))
                warnings.warn(FirmwareRangeWarning(
                    f"{shown}:{line}: FluidNC's parallel_delta takes {said}: FluidNC constrains it to {number} {unit}, "
                    f"and so does clavel", "fluidnc", key, float(raw or 0), FLUIDNC_RANGES[key]), stacklevel=2)
        values[key] = number

    def dec(key: str) -> Decimal:
        v = values.get(key, FLUIDNC_DEFAULTS_3.get(key, FLUIDNC_DEFAULTS.get(key)))
        return v if isinstance(v, Decimal) else Decimal(repr(v))

    return FluidNCConfig(crank_mm=dec("crank_mm"), base_triangle_mm=dec("base_triangle_mm"),
                         linkage_mm=dec("linkage_mm"), end_effector_triangle_mm=dec("end_effector_triangle_mm"),
                         max_z_mm=dec("max_z_mm"), homing_mpos_radians=dec("homing_mpos_radians"),
                         soft_limits=bool(values.get("soft_limits", False)), given=frozenset(settings), lines=lines,
                         name=shown, generation=generation, found=found, up_degrees=dec("up_degrees"))


def with_up_degrees(robot: Delta, up_degrees: Union[Decimal, float, str] = UP_DEGREES_DEFAULT) -> Delta:
    """``robot`` with FluidNC 4's joint limit: every arm at most ``up_degrees`` (FluidNC's angle,
    degrees, down positive; default -30) above horizontal, i.e. -180 deg <= theta1 <= -up_degrees
    in clavel's angle (up positive; FluidNC's atan2 gives angles in -180..180, so the range's
    lower end keeps clavel's inverse from answering theta1 - 360 deg), within any actuator range
    the robot already has (the tighter ends kept). FluidNC's own test, ``theta > up_degrees - 1``, gives 1 degree of slack for
    rounding, which clavel does not use: a pose clavel accepts, FluidNC accepts."""
    up = Decimal(str(up_degrees)) if not isinstance(up_degrees, Decimal) else up_degrees
    if not math.isfinite(float(up)):
        raise InputError(f"up_degrees must be a finite number of degrees, got {up_degrees!r}")
    hi = deg_to_rad(-up)
    lim = robot.limits
    if lim is None:
        return robot.with_limits(JointLimits(actuator=(-math.pi, hi)))
    old = lim.actuator if lim.actuator is not None else ((-math.inf, math.inf),) * 3
    actuator = tuple((max(lo, -math.pi), min(top, hi)) for lo, top in old)
    if any(lo >= top for lo, top in actuator):
        raise InputError(f"the robot's actuator range {old} lies above FluidNC's up_degrees {up} deg: "
                         f"no pose is left")
    return robot.with_limits(JointLimits(actuator=actuator, elbow_cone=lim.elbow_cone, platform_cone=lim.platform_cone,
                                         elbow_axis=lim.elbow_axis, platform_axis=lim.platform_axis))


def up_degrees_of(robot: Delta) -> Decimal | None:
    """The ``up_degrees`` that writes ``robot``'s upper end of theta1 (the same on every leg,
    finite), as the shortest decimal that reads back bit for bit; None without one."""
    lim = robot.limits
    if lim is None or lim.actuator is None or len(set(hi for _, hi in lim.actuator)) != 1:
        return None
    hi = lim.actuator[0][1]
    if not math.isfinite(hi):
        return None
    return Decimal(rad_to_deg_text(-hi)) if hi != 0.0 else Decimal("0.0")


def from_fluidnc(source: Union[Source, FluidNCConfig]) -> Delta:
    """The robot of a FluidNC parallel delta (config.yaml text, path, or a :class:`FluidNCConfig`):
    for FluidNC 4, with its ``up_degrees`` as every leg's actuator range (theta1 up to
    -up_degrees, from -180 deg; :func:`with_up_degrees`); FluidNC 3 has no angle limit."""
    cfg = source if isinstance(source, FluidNCConfig) else read_fluidnc(source)
    robot = tutorial_robot(cfg.base_triangle_mm, cfg.end_effector_triangle_mm, cfg.crank_mm, cfg.linkage_mm, cfg.name,
                           _FLUIDNC_NAMES, cfg.lines)
    return with_up_degrees(robot, cfg.up_degrees) if cfg.generation == "4" else robot


def homed_offset_mm(robot: Delta, up_degrees: Union[Decimal, float] = UP_DEGREES_DEFAULT,
                    mpos_mm: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """FluidNC 4's offset of its coordinates after homing (mm, (3,)): its machine position is
    the tutorial frame's (``--convention fluidnc``) plus this offset, which puts the pose of the
    homed arms (every arm at ``up_degrees``) at the axes' homing ``mpos_mm`` (x, y, z; FluidNC's
    default 0). FluidNC computes it in ``set_homed_mpos`` from its own forward kinematics; this
    is clavel's of the same pose. InputError when the homed pose does not assemble."""
    from ..conventions import convention

    up = float(up_degrees)
    theta1 = np.full(3, math.radians(-up))
    try:
        p = robot.without_limits().fk(theta1)
    except PoseError:
        raise InputError(f"the arms at up_degrees = {up:g} deg do not assemble: no homed pose") from None
    home = convention("tutorial").p_to_position(p) * 1000.0
    return np.asarray([float(m) for m in mpos_mm], dtype=np.float64) - home


def to_fluidnc(robot: Delta, max_z_mm: float | None = None, soft_limits: bool = True, generation: str = "4") -> str:
    """The ``kinematics: parallel_delta:`` section of ``robot`` for a FluidNC config.yaml (mm),
    every number exact so that :func:`from_fluidnc` reads the robot back bit for bit.

    ``generation`` (:data:`GENERATIONS`): ``"4"`` (the current) writes ``up_degrees``, from the
    robot's upper end of theta1 when every leg has the same finite one (else FluidNC's default
    -30, said in a comment), and the homed offset in a comment (:func:`homed_offset_mm`); a
    ``max_z_mm`` given is dropped with a DroppedParameterWarning (FluidNC 4 has none). ``"3"``
    writes no angle limit and, with ``max_z_mm`` (FluidNC's frame, at most 0), ``max_z_mm`` and
    ``soft_limits``. What FluidNC cannot express is written as the nominal or left out, with a
    DroppedParameterWarning each. A length outside FluidNC's range is an
    :class:`~clavel.errors.InputError` (FluidNC would constrain it and run another robot); so is
    an ``up_degrees`` outside -90..0."""
    if generation not in GENERATIONS:
        raise InputError(f"FluidNC's generations are {', '.join(GENERATIONS)}, not {generation!r}")
    require_default_legs(robot, "FluidNC's parallel_delta")
    settings = {"crank_mm": mm_text(robot.upper_arm),
                "base_triangle_mm": radius_to_side_text(robot.base_radius),
                "linkage_mm": mm_text(robot.forearm),
                "end_effector_triangle_mm": radius_to_side_text(robot.platform_radius)}
    for key, value in settings.items():
        said = outside(key, float(value), FLUIDNC_RANGES[key], "mm")
        if said is not None:
            raise InputError(f"FluidNC's parallel_delta takes {said}: FluidNC would constrain it to its range "
                             f"and run another robot")
    up = up_degrees_of(robot) if generation == "4" else None
    if up is not None:
        said = outside("up_degrees", float(up), FLUIDNC_RANGES["up_degrees"], "deg")
        if said is not None:
            raise InputError(f"FluidNC's parallel_delta takes {said} (the robot's upper end of theta1 is "
                             f"{-up} deg): FluidNC would constrain it and refuse other poses")
    lim = robot.limits
    who = f"FluidNC {generation}'s parallel_delta"
    warn_dropped(robot, "fluidnc", who, "mm",
                 limits_kept=lambda leg, fld, value: up is not None and fld == "actuator_range")
    if up is not None and lim is not None and lim.actuator is not None:
        lows = sorted(set(lo for lo, _ in lim.actuator if lo > -math.pi))
        if lows:  # FluidNC 4 keeps the upper end (up_degrees) only
            shown_lows = ", ".join(f"{rad_to_deg_text(lo)} deg" for lo in lows)
            warnings.warn(DroppedParameterWarning(
                f"{who}: the lower end of limits.actuator_range ({shown_lows}) has no equivalent there: dropped "
                f"(the upper end is written as up_degrees {up})", "fluidnc", None, "limits.actuator_range",
                lows[0], None), stacklevel=2)
    units = "degrees (steps_per_mm: steps per degree)" if generation == "4" else "radians"
    lines = [f"# The kinematic settings of a rotary Delta robot for {GENERATION_TITLES[generation].split(' (')[0]}'s "
             "config.yaml, written by clavel",
             "# (lengths in mm; FluidNC's frame: z = 0 in the plane of the motor axes, the effector below;",
             f"# motor angles in {units}, 0 with the arm horizontal, positive downward)."]
    if generation == "4":
        shown = up if up is not None else UP_DEGREES_DEFAULT
        if up is None:
            lines.append(f"# The robot has no common upper arm angle: up_degrees is FluidNC's default, {shown}.")
        try:
            offset = homed_offset_mm(robot, shown)
            lines.append(f"# After homing (arms at up_degrees, the axes' homing mpos_mm 0) FluidNC offsets its "
                         f"coordinates by z {decimal_text(Decimal(repr(round(float(offset[2]), 6))))} mm: its MPos z "
                         f"is clavel's --convention fluidnc z plus that.")
        except InputError:
            lines.append("# The arms at up_degrees do not assemble: FluidNC cannot home this robot there.")
    lines += ["kinematics:", "  parallel_delta:"]
    lines += [f"    {key}: {value}" for key, value in settings.items()]
    if generation == "4":
        lines.append(f"    up_degrees: {decimal_text(up if up is not None else UP_DEGREES_DEFAULT)}")
        if max_z_mm is not None:
            warnings.warn(DroppedParameterWarning(
                f"FluidNC 4's parallel_delta has no max_z_mm (removed 2025-10-22): max_z_mm {max_z_mm:g} mm dropped; "
                f"write FluidNC 3's settings to keep it", "fluidnc", None, "max_z_mm", max_z_mm, None), stacklevel=2)
    elif max_z_mm is not None:
        top = finite(max_z_mm, "max_z_mm")
        said = outside("max_z_mm", top, FLUIDNC_RANGES["max_z_mm"], "mm")
        if said is not None:
            raise InputError(f"FluidNC's parallel_delta takes {said}")
        lines += [f"    soft_limits: {'true' if soft_limits else 'false'}",
                  f"    max_z_mm: {decimal_text(Decimal(repr(top)))}"]
    return "\n".join(lines) + "\n"


#: FluidNC's convention of poses: the tutorial code's, under FluidNC's name (its kinematics are the
#: tutorial's formulas). Its frame is FluidNC's before the offset it applies after homing
#: (:func:`homed_offset_mm`).
CONVENTION = Convention("fluidnc", "FluidNC", 90, -1, (0, 1, 2), tutorial_range=True)


def workspace_settings(cylinder: Any, generation: str = "4", robot: Delta | None = None) -> str:
    """The inscribed cylinder (``clavel.analysis.inscribed_cylinder``: clavel's frame, metres) as
    FluidNC's settings, rounded inward to 0.001 mm (:func:`clavel.firmware.workspace_settings`):
    FluidNC 4 has no Cartesian limits for parallel_delta, so the cylinder is in comments and
    ``up_degrees`` (of ``robot``'s limits, else FluidNC's default) is the setting; FluidNC 3:
    ``max_z_mm`` (the cylinder's top, at most 0) and ``soft_limits: true``."""
    check_shape("fluidnc", cylinder, "cylinder")
    about = (f"# cylinder of radius {inward_mm(cylinder.radius, False)} mm from z = {inward_mm(cylinder.z_min, True)} "
             f"to z = {inward_mm(cylinder.z_max, False)} mm is {promise(cylinder)}.\n")
    if generation == "4":
        up = up_degrees_of(robot) if robot is not None else None
        return ("# Workspace limits from clavel's inscribed cylinder (FluidNC's frame before its homed offset, mm):\n"
                "# every point of the\n" + about +
                "# FluidNC 4 has no Cartesian limits for parallel_delta: it refuses targets it cannot reach and\n"
                "# arms raised above up_degrees; keep jobs within the cylinder.\n"
                "kinematics:\n  parallel_delta:\n"
                f"    up_degrees: {decimal_text(up if up is not None else UP_DEGREES_DEFAULT)}\n")
    if generation != "3":
        raise InputError(f"FluidNC's generations are {', '.join(GENERATIONS)}, not {generation!r}")
    top = min(float(cylinder.z_max), 0.0)
    return ("# Workspace limits from clavel's inscribed cylinder (FluidNC 3's frame, mm): every point of the\n"
            + about +
            "# FluidNC refuses targets above max_z_mm and, with soft_limits, those it cannot reach; it has no\n"
            "# radius or lowest z for parallel_delta: keep jobs within the cylinder.\n"
            "kinematics:\n  parallel_delta:\n    soft_limits: true\n"
            f"    max_z_mm: {inward_mm(top, False)}\n")


#: A config.yaml as a robot file (:mod:`clavel.robotfile.formats`): a top-level ``kinematics:``
#: mapping of indented keys (Klipper's ``kinematics:`` option has a value on its line), and no
#: ``[section]`` line.
#: Linear: each repetition matches one line one way only (blanks or a comment, then its newline;
#: nothing but ``\n`` crosses a line), so a failed match backtracks over each line once.
_FLUIDNC_LINE = re.compile(r"^kinematics[ \t]*:[ \t]*(?:#[^\r\n]*)?\r?\n(?:[ \t]*(?:#[^\r\n]*)?\r?\n)*"
                           r"[ \t]+[A-Za-z_]\w*[ \t]*:"
                           r"|^kinematics[ \t]*:[ \t]*\{[ \t]*parallel_delta[ \t]*:", re.M | re.I)
_CFG_SECTION = re.compile(r"^[ \t]*\[[A-Za-z_][\w ]*\][ \t]*(#.*)?$", re.M)


def _robot_file(text: str, path: str) -> tuple[Delta, tuple[str, str], float | None]:
    cfg = read_fluidnc(text, name=path)
    if cfg.generation == "3":
        warnings.warn(FirmwareWarning(
            f"{path} is {cfg.said}: read as FluidNC 3's (motor angles in radians, no angle limit); FluidNC 4 "
            f"stops on those keys and counts motors in degrees (convert --to fluidnc --fluidnc-generation 4 writes "
            f"its settings)", "fluidnc", "generation"), stacklevel=2)
    return from_fluidnc(cfg), ("mm", "deg" if cfg.generation == "4" else "rad"), None


FILE_FORMAT = FileFormat("fluidnc", "a FluidNC config.yaml (kinematics: parallel_delta:)",
                         lambda text: bool(_FLUIDNC_LINE.search(text)) and not _CFG_SECTION.search(text), _robot_file)
