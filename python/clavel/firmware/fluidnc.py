"""FluidNC's rotary delta (``kinematics: parallel_delta``, Kinematics/ParallelDelta.cpp): its
config.yaml read and written, the robot it describes, its convention of poses and its workspace
settings.

============================  =================================================================
robot                         :func:`read_fluidnc` (the settings, :class:`FluidNCConfig`),
                              :func:`from_fluidnc`, :func:`to_fluidnc` (the ``kinematics:
                              parallel_delta:`` section: ``crank_mm``, ``base_triangle_mm``,
                              ``linkage_mm``, ``end_effector_triangle_mm``, ``max_z_mm``)
poses                         :data:`CONVENTION` (``--convention fluidnc``: the tutorial code's)
workspace                     :func:`workspace_settings` (``max_z_mm``, ``soft_limits``)
robot files                   :data:`FILE_FORMAT` (a config.yaml is a robot file)
============================  =================================================================

FluidNC takes the tutorial code's parameters and formulas (delta_calcAngleYZ, the forward
three-sphere solution; docs/CONVENTIONS.md, "The tutorial code"): f, the side of the base triangle
(``base_triangle_mm``); e, the side of the end-effector triangle; rf, the upper arm (``crank_mm``);
re, the parallelogram (``linkage_mm``); millimetres. Its frame is the tutorial's (z = 0 in the
plane of the motor axes, the platform below at z < 0, x and y turned by 90 degrees from clavel's)
and so is its angle (0 with the arm horizontal, positive downward, in radians for the motors).
clavel's robot is R = f / (2 sqrt 3), r = e / (2 sqrt 3), a = rf, b = re, with clavel's default
leg angles.

What FluidNC cannot express (per-leg differences, leg angles other than the fixed ones, joint
limits) is written as the nominal value or left out, with a
:class:`~clavel.conventions.DroppedParameterWarning` each. FluidNC constrains a value outside its
range (``crank_mm`` 50..500 mm, the other lengths 20..500 mm) to the nearest end: such a file is
read as FluidNC runs it, with a :class:`~clavel.firmware.FirmwareRangeWarning`, and a robot FluidNC
would change is not written (InputError). FluidNC computes in single precision (``float``).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any, Union

from .. import limits
from .._convert import mm_text, require_default_legs, warn_dropped
from .._files import source_text
from ..conventions import Convention
from ..errors import InputError
from ..robot import Delta
from ..robotfile import FileFormat, decimal_text
from ._shared import (promise, FirmwareConfigError, FirmwareRangeWarning, Source, check_shape, decimal_setting, finite,
                      inward_mm, outside, radius_to_side_text, tutorial_robot)

__all__ = ["FluidNCConfig", "FLUIDNC_DEFAULTS", "FLUIDNC_RANGES", "read_fluidnc", "from_fluidnc", "to_fluidnc",
           "CONVENTION", "workspace_settings", "FILE_FORMAT"]

#: FluidNC's defaults (ParallelDelta.h) of the parallel_delta settings a config.yaml leaves out.
FLUIDNC_DEFAULTS: dict[str, object] = {
    "crank_mm": 70.0, "base_triangle_mm": 179.437, "linkage_mm": 133.5, "end_effector_triangle_mm": 86.603,
    "kinematic_segment_len_mm": 1.0, "homing_mpos_radians": 0.0, "soft_limits": False, "max_z_mm": 0.0,
    "use_servos": True,
}
#: The ranges FluidNC's configuration handler accepts (mm).
FLUIDNC_RANGES: dict[str, tuple[float, float]] = {
    "crank_mm": (50.0, 500.0), "base_triangle_mm": (20.0, 500.0), "linkage_mm": (20.0, 500.0),
    "end_effector_triangle_mm": (20.0, 500.0), "kinematic_segment_len_mm": (0.05, 20.0), "max_z_mm": (-10000.0, 0.0),
}
_FLUIDNC_LENGTHS = ("crank_mm", "base_triangle_mm", "linkage_mm", "end_effector_triangle_mm")
_FLUIDNC_NUMBERS = _FLUIDNC_LENGTHS + ("kinematic_segment_len_mm", "homing_mpos_radians", "max_z_mm")
_FLUIDNC_FLAGS = ("soft_limits", "use_servos")


_FLUIDNC_NAMES = {"upper_arm": "crank_mm", "base_radius": "base_triangle_mm", "forearm": "linkage_mm",
                  "platform_radius": "end_effector_triangle_mm"}


@dataclass(frozen=True)
class FluidNCConfig:
    """The ``kinematics: parallel_delta:`` settings of a FluidNC config.yaml (mm, radians), as
    FluidNC runs them: the tutorial's rf (``crank_mm``), f (``base_triangle_mm``), re
    (``linkage_mm``), e (``end_effector_triangle_mm``) as the decimals the file wrote (constrained
    to FluidNC's ranges, as FluidNC does), ``max_z_mm`` (FluidNC refuses targets above it),
    ``soft_limits``, ``homing_mpos_radians``; ``given``: the keys the file set (the others are
    FluidNC's defaults, :data:`FLUIDNC_DEFAULTS`); ``lines``: each given key's line."""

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
    it). Keys match without regard to case, as FluidNC's parser does. Raises
    :class:`~clavel.firmware.FirmwareConfigError` naming the line and the key when the file is
    not YAML, has other kinematics, or a key FluidNC does not know (its configuration alarm) or a
    value that is not a number (a boolean); a number outside FluidNC's range is constrained to it,
    as FluidNC does, with a :class:`FirmwareRangeWarning`."""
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
    values: dict[str, object] = dict(FLUIDNC_DEFAULTS)
    lines: dict[str, int] = {}
    for key, (k, v) in settings.items():
        line, field_name = k.start_mark.line + 1, f"kinematics.parallel_delta.{key}"
        if key not in FLUIDNC_DEFAULTS:
            raise FirmwareConfigError(f"{k.value}: not a parallel_delta setting (FluidNC stops with a configuration "
                                      f"alarm); its settings are {', '.join(FLUIDNC_DEFAULTS)}", shown, line,
                                      field_name)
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
            said = outside(key, float(number), FLUIDNC_RANGES[key], "mm")
            if said is not None:
                lo, hi = FLUIDNC_RANGES[key]
                number = Decimal(repr(lo if number < lo else hi))
                warnings.warn(FirmwareRangeWarning(
                    f"{shown}:{line}: FluidNC's parallel_delta takes {said}: FluidNC constrains it to {number} mm, "
                    f"and so does clavel", "fluidnc", key, float(raw or 0), FLUIDNC_RANGES[key]), stacklevel=2)
        values[key] = number

    def dec(key: str) -> Decimal:
        v = values[key]
        return v if isinstance(v, Decimal) else Decimal(repr(v))

    return FluidNCConfig(crank_mm=dec("crank_mm"), base_triangle_mm=dec("base_triangle_mm"),
                         linkage_mm=dec("linkage_mm"), end_effector_triangle_mm=dec("end_effector_triangle_mm"),
                         max_z_mm=dec("max_z_mm"), homing_mpos_radians=dec("homing_mpos_radians"),
                         soft_limits=bool(values["soft_limits"]), given=frozenset(settings), lines=lines,
                         name=shown)


def from_fluidnc(source: Union[Source, FluidNCConfig]) -> Delta:
    """The robot of a FluidNC parallel delta (config.yaml text, path, or a :class:`FluidNCConfig`)."""
    cfg = source if isinstance(source, FluidNCConfig) else read_fluidnc(source)
    return tutorial_robot(cfg.base_triangle_mm, cfg.end_effector_triangle_mm, cfg.crank_mm, cfg.linkage_mm, cfg.name,
                  _FLUIDNC_NAMES, cfg.lines)


def to_fluidnc(robot: Delta, max_z_mm: float | None = None, soft_limits: bool = True) -> str:
    """The ``kinematics: parallel_delta:`` section of ``robot`` for a FluidNC config.yaml (mm),
    every number exact so that :func:`from_fluidnc` reads the robot back bit for bit; with
    ``max_z_mm`` (FluidNC's frame, at most 0) also ``max_z_mm`` and ``soft_limits``. What FluidNC
    cannot express is written as the nominal or left out, with a DroppedParameterWarning each
    (FluidNC has no joint limits but its reach and max_z_mm). A length outside FluidNC's range is an
    :class:`~clavel.errors.InputError`: FluidNC would constrain it and run another robot."""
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
    warn_dropped(robot, "fluidnc", "FluidNC's parallel_delta", "mm")
    lines = ["# The kinematic settings of a rotary Delta robot for FluidNC's config.yaml, written by clavel",
             "# (lengths in mm; FluidNC's frame: z = 0 in the plane of the motor axes, the effector below;",
             "# motor angles in radians, 0 with the arm horizontal, positive downward).",
             "kinematics:", "  parallel_delta:"]
    lines += [f"    {key}: {value}" for key, value in settings.items()]
    if max_z_mm is not None:
        top = finite(max_z_mm, "max_z_mm")
        said = outside("max_z_mm", top, FLUIDNC_RANGES["max_z_mm"], "mm")
        if said is not None:
            raise InputError(f"FluidNC's parallel_delta takes {said}")
        lines += [f"    soft_limits: {'true' if soft_limits else 'false'}",
                  f"    max_z_mm: {decimal_text(Decimal(repr(top)))}"]
    return "\n".join(lines) + "\n"


#: FluidNC's convention of poses: the tutorial code's, under FluidNC's name (its kinematics are the
#: tutorial's formulas).
CONVENTION = Convention("fluidnc", "FluidNC", 90, -1, (0, 1, 2), tutorial_range=True)


def workspace_settings(cylinder: Any) -> str:
    """The inscribed cylinder (``clavel.analysis.inscribed_cylinder``: clavel's frame, metres) as
    FluidNC's ``max_z_mm`` (the cylinder's top, at most 0) and ``soft_limits: true``; rounded
    inward to 0.001 mm (:func:`clavel.firmware.workspace_settings`)."""
    check_shape("fluidnc", cylinder, "cylinder")
    top = min(float(cylinder.z_max), 0.0)
    return ("# Workspace limits from clavel's inscribed cylinder (FluidNC's frame, mm): every point of the\n"
            f"# cylinder of radius {inward_mm(cylinder.radius, False)} mm from z = {inward_mm(cylinder.z_min, True)} "
            f"to z = {inward_mm(cylinder.z_max, False)} mm is {promise(cylinder)}.\n"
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
    return from_fluidnc(read_fluidnc(text, name=path)), ("mm", "rad"), None


FILE_FORMAT = FileFormat("fluidnc", "a FluidNC config.yaml (kinematics: parallel_delta:)",
                         lambda text: bool(_FLUIDNC_LINE.search(text)) and not _CFG_SECTION.search(text), _robot_file)
