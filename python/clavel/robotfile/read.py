"""Reading robot files: :func:`load_robot`, :func:`load_robot_file` and their ``loads_``
variants, the TOML schema checked key by key (errors name the file, the line and the key), and a
firmware's config read as a robot file through the registry of :mod:`clavel.robotfile.formats`.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
from decimal import Decimal
from typing import Any, Mapping, NamedTuple, Sequence, Union

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]  # tomllib's backport, the same API

from .. import _core
from .._files import read_text
from ..errors import GeometryError, RobotFileError
from ..legs import JointLimits, Leg
from ..robot import Delta
from . import formats
from .dynamics import loads_dynamics
from .numbers import ANGLE_UNITS, LENGTH_UNITS, deg_to_rad, parse_decimal
from ..limits import check_text
from .scan import check_toml, key_lines
from .schema import (_BUILD_ERRORS, _GEOMETRY_KEYS, _LEGS, _TOP_KEYS, _UNIT_KEYS, _UNITS_EXAMPLE, _VECTORS,
                     FIRMWARE_FIELDS, GEOMETRY_FIELDS, LEG_FIELDS, LIMIT_FIELDS, _Field)

__all__ = ["RobotFile", "load_robot", "loads_robot", "load_robot_file", "loads_robot_file"]

# The leg fields (clavel.Leg) each per-leg key feeds: a key whose fields are all given explicitly
# has no effect, and is an error.
_FEEDS: dict[str, tuple[str, ...]] = {
    "base_radius": ("shoulder",), "platform_radius": ("platform_joint",), "leg_angle": _VECTORS,
    "zero_offset": ("zero_direction",), "shoulder_offset": ("shoulder",),
    "platform_joint_offset": ("platform_joint",), "axis_tilt": ("axis", "zero_direction"),
}
# The per-leg keys that set each clavel.Leg field, most direct first: a GeometryError on a leg's
# field is reported at the first of them the file gives.
_SOURCES: dict[str, tuple[str, ...]] = {
    "shoulder": ("shoulder", "shoulder_offset", "base_radius", "leg_angle"),
    "axis": ("axis", "axis_tilt", "leg_angle"),
    "zero_direction": ("zero_direction", "zero_offset", "axis_tilt", "leg_angle"),
    "platform_joint": ("platform_joint", "platform_joint_offset", "platform_radius", "leg_angle"),
    "upper_arm": ("upper_arm",), "forearm": ("forearm",),
}
# The [geometry] key behind each clavel.Leg field of a leg the file does not describe.
_NOMINAL_SOURCE = {"shoulder": "base_radius", "platform_joint": "platform_radius", "axis": "leg_angles",
                   "zero_direction": "leg_angles", "upper_arm": "upper_arm", "forearm": "forearm"}

PathLike = Union[str, "os.PathLike[str]"]


class RobotFile(NamedTuple):
    """What :func:`load_robot_file` returns: the robot and what the file says besides.

    ``robot`` (SI, the same as :func:`load_robot`'s), ``name`` (the file's ``name``, or None),
    ``units`` (``(length, angle)`` the file is written in, such as ``("mm", "deg")``: the default
    units of the commands that use it), ``format`` (``"toml"``, ``"klipper"`` for a printer.cfg,
    ``"rrf"`` for a RepRapFirmware config.g, ``"fluidnc"`` for a FluidNC config.yaml, ``"grblhal"``
    for a grblHAL settings list) and ``shoulder_height`` (metres: the shoulders' height above the
    bed of a firmware's frame, from ``[firmware] shoulder_height``, Klipper's ``shoulder_height``,
    RRF's bearing height ``H`` or grblHAL's base to floor ``$645``; None when the file does not say).
    """

    robot: Delta
    name: str | None
    units: tuple[str, str] = ("m", "rad")
    format: str = "toml"
    shoulder_height: float | None = None


# -- reading -------------------------------------------------------------------------------------
def _describe(value: Any) -> str:
    """How a TOML value reads in a message: its TOML type and, when short, its text."""
    if isinstance(value, bool):
        return f"boolean {'true' if value else 'false'}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, Decimal):
        return f"float {_number_text(value)}"
    if isinstance(value, str):
        return f'string "{value}"' if len(value) <= 40 else "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"{type(value).__name__} {value}"  # dates and times


def _number_text(value: Decimal | int) -> str:
    if isinstance(value, Decimal):
        if value.is_nan():
            return "nan"
        if value.is_infinite():
            return "-inf" if value < 0 else "inf"
    return str(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, Decimal)) and not isinstance(value, bool)


class _Reader:
    def __init__(self, text: str, path: str):
        self.path = path
        self.text = text
        self.lines: dict[tuple[str, ...], int] | None = None

    def line_of(self, *path: str) -> int:
        """The line of a key, or of the nearest enclosing table that is in the file, or 1."""
        if self.lines is None:
            self.lines = key_lines(self.text)
        keys = tuple(path)
        while keys:
            if keys in self.lines:
                return self.lines[keys]
            keys = keys[:-1]
        return 1

    def fail(self, detail: str, *path: str, line: int | None = None) -> RobotFileError:
        return RobotFileError(detail, self.path, self.line_of(*path) if line is None else line,
                              ".".join(path) if path else None)

    def table(self, doc: dict[str, Any], key: str, known: Sequence[str], example: str) -> dict[str, Any]:
        if key not in doc:
            raise self.fail(f"missing; add {example}", key, line=1)
        value = doc[key]
        if not isinstance(value, dict):
            raise self.fail(f"must be a table like {example} (got {_describe(value)})", key)
        self.no_unknown(value, known, key)
        return value

    def no_unknown(self, table: Mapping[str, Any], known: Sequence[str], *prefix: str) -> None:
        for k in table:
            if k not in known:
                close = difflib.get_close_matches(k, known, n=1, cutoff=0.6)
                hint = f'did you mean "{close[0]}"?' if close else f"the known keys are {', '.join(known)}"
                raise self.fail(f"unknown key; {hint}", *prefix, k)

    def number(self, value: Any, *path: str) -> Decimal:
        if not _is_number(value):
            raise self.fail(f"must be a number (got {_describe(value)})", *path)
        d = Decimal(value)
        if not d.is_finite():
            raise self.fail(f"must be finite (got {_number_text(d)})", *path)
        return d

    # -- values with units: set once the units are read ------------------------------------------
    length_unit = "m"
    angle_unit = "rad"

    def _unit(self, kind: str) -> str | None:
        return self.length_unit if kind.startswith("length") else None if kind == "number" else self.angle_unit

    def value(self, raw: Any, field: _Field, *path: str) -> Any:
        """The value of ``field`` at ``path`` in SI units: a float, or a tuple of ``field.count``."""
        if field.count == 1:
            return self.scalar(raw, field.kind, "", *path)
        unit = self._unit(field.kind)
        what = f"{_COUNT_WORDS[field.count]} {_KIND_WORDS[field.kind]}" + (f" in {unit}" if unit else "")
        if not isinstance(raw, list):
            raise self.fail(f"must be an array of {what} (got {_describe(raw)})", *path)
        if len(raw) != field.count:
            raise self.fail(f"must be an array of {what} (got {len(raw)})", *path)
        return tuple(self.scalar(v, field.kind, f"{path[-1]}[{i}] ", *path) for i, v in enumerate(raw))

    def scalar(self, raw: Any, kind: str, label: str, *path: str) -> float:
        """One number of kind ``kind`` (see :class:`_Field`), in SI units; ``label`` starts the
        messages of an array's element (``"leg_angles[1] "``)."""
        unit = self._unit(kind)
        if not _is_number(raw):
            raise self.fail(f"{label}must be a number (got {_describe(raw)})", *path)
        d = Decimal(raw)
        if d.is_nan() and kind == "bound":
            raise self.fail(f"{label}must be an angle, -inf or inf (got nan)", *path)
        if not d.is_finite() and kind != "bound":
            raise self.fail(f"{label}must be finite (got {_number_text(d)})", *path)
        if kind in ("length+", "angle+") and d <= 0:
            raise self.fail(f"{label}must be positive (got {_number_text(d)} {unit})", *path)
        if kind.startswith("length"):
            lo, hi = (Decimal(repr(x)).scaleb(-LENGTH_UNITS[self.length_unit]) for x in _core.LENGTH_RANGE)
            if kind == "length+" and not lo <= d <= hi:
                raise self.fail(f"{label}must be between {_number_text(lo)} and {_number_text(hi)} {unit} "
                                f"(got {_number_text(d)} {unit})", *path)
            if kind == "length" and not abs(d) <= hi:
                raise self.fail(f"{label}must be between {_number_text(-hi)} and {_number_text(hi)} {unit} "
                                f"(got {_number_text(d)} {unit})", *path)
            return float(d.scaleb(LENGTH_UNITS[self.length_unit]))
        if kind == "number" or self.angle_unit == "rad":
            return float(d)
        return deg_to_rad(d)

    def section(self, raw: Any, fields: Mapping[str, _Field], other: str, *path: str) -> dict[str, Any]:
        """The values (SI) of a per-leg or limits table at ``path``; ``other`` names the table where
        the keys of the other kind belong (in the hint of an unknown key)."""
        if not isinstance(raw, dict):
            example = "[" + ".".join(path) + "]"
            raise self.fail(f"must be a table like {example} (got {_describe(raw)})", *path)
        wrong = LIMIT_FIELDS if fields is LEG_FIELDS else LEG_FIELDS
        for k in raw:
            if k not in fields and k in wrong:
                raise self.fail(f"unknown key; {other}", *path, k)
        self.no_unknown(raw, tuple(fields), *path)
        return {k: self.value(raw[k], fields[k], *path, k) for k in fields if k in raw}


_COUNT_WORDS = {2: "two", 3: "three"}
_KIND_WORDS = {"length+": "lengths", "length": "lengths", "angle": "angles", "angle+": "angles",
               "bound": "angles", "number": "numbers"}


def _names(keys: Sequence[str]) -> str:
    return keys[0] if len(keys) == 1 else ", ".join(keys[:-1]) + " and " + keys[-1]


def loads_robot(text: str, path: str = "<string>") -> Delta:
    """The robot of the text of a robot file (:func:`loads_robot_file` for what else it says);
    ``path`` is the name used in error messages. Its ``name`` and ``units`` are the robot's
    attributes of those names.

    Without ``legs`` the robot is the paper's (:class:`~clavel.Delta`); with it (even empty), the
    robot as built (:meth:`Delta.from_legs <clavel.Delta.from_legs>`), whose nominal robot is the
    ``[geometry]``. ``limits`` adds joint limits (:class:`~clavel.JointLimits`)."""
    return _named(loads_robot_file(text, path))


def _named(f: RobotFile) -> Delta:
    """The robot of ``f`` with the file's name and units as its attributes."""
    robot = f.robot
    robot.name, robot.units = f.name, f.units
    return robot


def loads_robot_file(text: str, path: str = "<string>", format: str | None = None) -> RobotFile:
    """:class:`RobotFile` (the robot, its name, units, format and shoulder height) of the text of a
    robot file, a Klipper printer.cfg or a RepRapFirmware config.g, told apart by their content
    (:func:`file_format`); ``path`` is the name used in error messages. ``format`` (``"toml"``,
    ``"klipper"``, ...: a registered format's name) reads the text as that format, whatever its
    content. The text is held to :mod:`clavel.limits` first."""
    names = ("toml",) + tuple(f.name for f in formats.registered_formats())
    if format is not None and format not in names:
        raise RobotFileError(f"unknown format {format!r}; the formats are {', '.join(names)}", path, None, None)
    check_text(text, path, "config", _robot_file_error)  # the size, the lines, the digits: every format's
    kind = formats.file_format(text) if format is None else format
    if kind != "toml":
        firmware_robot, firmware_units, height = formats.read_firmware(kind, text, path)
        return RobotFile(firmware_robot, None, firmware_units, kind, height)
    reader = _Reader(text, path)
    check_toml(text, path, _robot_file_error)  # nesting, keys and values bounded before the parser
    try:
        doc = _toml.loads(text, parse_float=parse_decimal)
    except _toml.TOMLDecodeError as e:
        raise _syntax_error(e, text, path) from None

    reader.no_unknown(doc, _TOP_KEYS)
    name = doc.get("name")
    if name is not None and not isinstance(name, str):
        raise reader.fail(f"must be a string (got {_describe(name)})", "name")

    units = reader.table(doc, "units", _UNIT_KEYS, _UNITS_EXAMPLE)
    chosen = {}
    for key, allowed in (("length", tuple(LENGTH_UNITS)), ("angle", ANGLE_UNITS)):
        choices = " or ".join(f'"{u}"' for u in allowed)
        if key not in units:
            raise reader.fail(f"missing; the {key} unit is {choices}", "units", key, line=reader.line_of("units"))
        u = units[key]
        if not isinstance(u, str):
            raise reader.fail(f"must be {choices} (got {_describe(u)})", "units", key)
        if u not in allowed:
            raise reader.fail(f'unknown unit "{u}"; use {choices}', "units", key)
        chosen[key] = u
    reader.length_unit, reader.angle_unit = chosen["length"], chosen["angle"]

    geometry = reader.table(doc, "geometry", _GEOMETRY_KEYS, "a [geometry] table")
    kwargs: dict[str, Any] = {}
    for key in GEOMETRY_FIELDS:
        if key not in geometry:
            raise reader.fail(f"missing ({GEOMETRY_FIELDS[key]}, in {reader.length_unit})", "geometry", key,
                              line=reader.line_of("geometry"))
        kwargs[key] = reader.value(geometry[key], _Field("length+", 1, ""), "geometry", key)
    if "leg_angles" in geometry:
        kwargs["leg_angles"] = reader.value(geometry["leg_angles"], _Field("angle", 3, ""), "geometry", "leg_angles")
    legs = _read_legs(reader, doc)
    limits = _read_limits(reader, doc)
    shoulder_height = None
    if "firmware" in doc:
        firmware = reader.table(doc, "firmware", tuple(FIRMWARE_FIELDS), "[firmware]")
        if "shoulder_height" in firmware:
            shoulder_height = reader.value(firmware["shoulder_height"], _Field("length", 1, ""), "firmware",
                                           "shoulder_height")
    try:
        robot = Delta(**kwargs)
    except GeometryError as e:
        raise reader.fail(str(e), "geometry", e.field) from None
    if legs is not None:
        robot = _build_legs(reader, robot, legs, doc["legs"])
    if limits is not None:
        try:
            robot = robot.with_limits(_joint_limits(*limits))
        except GeometryError as e:
            raise _limit_error(reader, e, doc["limits"]) from None
    if "dynamics" in doc:
        # The inertial parameters (docs/DYNAMICS.md), read and checked by clavel.robotfile.dynamics.
        robot.dynamics = loads_dynamics(text, path)
    return RobotFile(robot, name, (reader.length_unit, reader.angle_unit), "toml", shoulder_height)


def _read_legs(reader: _Reader, doc: dict[str, Any]) -> list[dict[str, Any]] | None:
    """The per-leg sections, SI values (an empty dict for a leg without one); None without ``legs``."""
    if "legs" not in doc:
        return None
    table = doc["legs"]
    if not isinstance(table, dict):
        raise reader.fail(f"must be a table of the legs [legs.1], [legs.2], [legs.3] (got {_describe(table)})",
                          "legs")
    for k in table:
        if k not in _LEGS:
            hint = (f"the legs are 1, 2, 3: put {k} in [legs.1], [legs.2] or [legs.3]" if k in LEG_FIELDS
                    else "the legs are 1, 2, 3 ([legs.1], [legs.2], [legs.3])")
            raise reader.fail(f"unknown key; {hint}", "legs", k)
    sections = []
    for n in _LEGS:
        raw = table.get(n, {})
        values = reader.section(raw, LEG_FIELDS, f"joint limits go in [limits] (every leg) or [limits.{n}]",
                                "legs", n)
        for key, feeds in _FEEDS.items():
            if key in values and all(f in values for f in feeds):
                raise reader.fail(f"has no effect with {_names(feeds)} given explicitly", "legs", n, key)
        sections.append(values)
    return sections


def _build_legs(reader: _Reader, nominal: Delta, sections: list[dict[str, Any]], table: dict[str, Any]) -> Delta:
    """The robot as built: each leg the paper's leg of its own R_i, r_i, a_i, b_i, phi_i
    (``Leg.ideal``), with its build errors (``Leg.deviated``), then its explicit vectors."""
    legs = []
    for i, spec in enumerate(sections):
        try:
            leg = Leg.ideal(**{k: spec.get(k, getattr(nominal, k)) for k in GEOMETRY_FIELDS},
                            leg_angle=spec.get("leg_angle", nominal.leg_angles[i]))
            errors = {k: spec[k] for k in _BUILD_ERRORS if k in spec}
            if errors:
                leg = leg.deviated(**errors)
            explicit = {k: spec[k] for k in _VECTORS if k in spec}
            if explicit:
                leg = dataclasses.replace(leg, **explicit)
        except GeometryError as e:
            raise _leg_error(reader, GeometryError(str(e), e.field, e.leg or i + 1), sections, table) from None
        legs.append(leg)
    try:
        return Delta.from_legs(legs, nominal=nominal)
    except GeometryError as e:
        raise _leg_error(reader, e, sections, table) from None


def _leg_error(reader: _Reader, e: GeometryError, sections: list[dict[str, Any]],
               table: dict[str, Any]) -> RobotFileError:
    """A GeometryError of a leg at the key of the file that set the field it names: in that leg's
    section, else (for an error of the whole robot, such as legs that cannot be assembled) in
    another leg's, else at the nominal ``[geometry]`` key."""
    leg = e.leg
    order = [leg] if leg in (1, 2, 3) else []
    order += [n for n in (1, 2, 3) if n not in order]
    for n in order:
        for key in _SOURCES.get(e.field, (e.field,)):
            if key in sections[n - 1]:
                return reader.fail(str(e), "legs", str(n), key)
    if leg in (1, 2, 3) and str(leg) in table:
        return reader.fail(str(e), "legs", str(leg), e.field)
    if e.field in _NOMINAL_SOURCE:
        return reader.fail(str(e), "geometry", _NOMINAL_SOURCE[e.field])
    return reader.fail(str(e), "legs", *((str(leg),) if leg else ()), e.field)


def _read_limits(reader: _Reader, doc: dict[str, Any]) -> tuple[dict[str, Any], list[dict[str, Any]]] | None:
    """(the values for every leg, those of each leg), SI; None without ``limits``."""
    if "limits" not in doc:
        return None
    table = doc["limits"]
    if not isinstance(table, dict):
        raise reader.fail(f"must be a table like [limits] (got {_describe(table)})", "limits")
    for k in table:
        if k not in LIMIT_FIELDS and k not in _LEGS:
            if k in LEG_FIELDS:
                hint = "leg geometry goes in [legs.1], [legs.2], [legs.3]"
            else:
                close = difflib.get_close_matches(k, tuple(LIMIT_FIELDS), n=1, cutoff=0.6)
                hint = (f'did you mean "{close[0]}"?' if close else
                        f"the known keys are {', '.join(LIMIT_FIELDS)}, and 1, 2, 3 for one leg ([limits.2])")
            raise reader.fail(f"unknown key; {hint}", "limits", k)
    common = reader.section({k: v for k, v in table.items() if k not in _LEGS}, LIMIT_FIELDS, "", "limits")
    per = [reader.section(table.get(n, {}), LIMIT_FIELDS, f"leg geometry goes in [legs.{n}]", "limits", n)
           for n in _LEGS]
    for values, where in [(common, ("limits",))] + [(per[i], ("limits", n)) for i, n in enumerate(_LEGS)]:
        lo_hi = values.get("actuator_range")
        if lo_hi is not None and not lo_hi[0] < lo_hi[1]:
            raw = table if len(where) == 1 else table[where[1]]
            lo, hi = (_number_text(Decimal(v)) for v in raw["actuator_range"])
            raise reader.fail(f"the lower end must be below the upper end (got {lo} to {hi} {reader.angle_unit})",
                              *where, "actuator_range")
    return common, per


def _joint_limits(common: dict[str, Any], per: list[dict[str, Any]]) -> JointLimits:
    """The JointLimits of the values for every leg and those of each leg (which win)."""
    defaults = JointLimits()
    kwargs: dict[str, Any] = {}
    for key, name in (("actuator_range", "actuator"), ("elbow_cone", "elbow_cone"), ("platform_cone", "platform_cone"),
                      ("elbow_axis", "elbow_axis"), ("platform_axis", "platform_axis")):
        values = [leg.get(key, common.get(key)) for leg in per]
        if all(v is None for v in values):
            continue
        if key == "actuator_range":
            values = [(-math.inf, math.inf) if v is None else v for v in values]
        elif key.endswith("_axis"):
            values = [getattr(defaults, key)[i] if v is None else v for i, v in enumerate(values)]
        kwargs[name] = tuple(values)
    return JointLimits(**kwargs)


def _limit_error(reader: _Reader, e: GeometryError, table: dict[str, Any]) -> RobotFileError:
    """A GeometryError of the joint limits at the key that set the limit."""
    key = "actuator_range" if e.field == "actuator" else e.field
    leg = str(e.leg) if e.leg in (1, 2, 3) else None
    if leg is not None and isinstance(table.get(leg), dict) and key in table[leg]:
        return reader.fail(str(e), "limits", leg, key)
    if key in table or leg is None:
        return reader.fail(str(e), "limits", key)
    return reader.fail(str(e), "limits", leg, key)


def _robot_file_error(detail: str, path: str, line: int | None) -> RobotFileError:
    return RobotFileError(detail, path, line, None)


def _syntax_error(e: Exception, text: str, path: str) -> RobotFileError:
    error = _toml_syntax_error(e, text, path)
    if formats.resembles_firmware(text):
        return RobotFileError(error.detail + formats.not_toml_hint(), path, error.line, None)
    return error


def _toml_syntax_error(e: Exception, text: str, path: str) -> RobotFileError:
    message = str(e)
    m = re.search(r"\s*\(at line (\d+), column (\d+)\)$", message)
    if m:
        return RobotFileError(f"TOML syntax error: {message[:m.start()]} (column {m.group(2)})", path,
                              int(m.group(1)), None)
    m = re.search(r"\s*\(at end of document\)$", message)
    if m:
        return RobotFileError(f"TOML syntax error: {message[:m.start()]} (at the end of the file)", path,
                              max(1, len(text.splitlines())), None)
    return RobotFileError(f"TOML syntax error: {message}", path, None, None)  # pragma: no cover


def load_robot(path: PathLike) -> Delta:
    """Reads a robot file: ``robot = load_robot("robot.toml")``, a :class:`~clavel.Delta` whose
    ``name`` and ``units`` attributes are the file's. A Klipper printer.cfg and a RepRapFirmware
    config.g are robot files too (told apart by their content). :func:`load_robot_file` returns
    the rest of what the file says (its format, a firmware's shoulder height).

    Raises :class:`~clavel.errors.RobotFileError` (path, line, field) for a file that is not a
    robot, and ``OSError`` for one that cannot be read.
    """
    return _named(load_robot_file(path))


def load_robot_file(path: PathLike, format: str | None = None) -> RobotFile:
    """Reads a robot file (TOML, a Klipper printer.cfg or an RRF config.g):
    ``robot, name, units, format, shoulder_height = load_robot_file(path)``
    (:class:`RobotFile`); ``format`` as :func:`loads_robot_file`'s. Raises as :func:`load_robot`."""
    text = read_text(path, _robot_file_error)
    return loads_robot_file(text, os.fspath(path), format)
