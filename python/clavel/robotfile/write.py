"""Writing robot files: :func:`dumps_robot` and :func:`dump_robot`.

A robot as built is written as its nominal robot's ``[geometry]`` and, per leg that differs, the
lengths and vectors that differ from the nominal leg, exactly, so that it reads back bit for bit.
"""

from __future__ import annotations

import math
from decimal import Decimal
from typing import Any, Callable, Mapping, Sequence, Union

from ..legs import JointLimits, Leg
from ..robot import DEFAULT_LEG_ANGLES, Delta
from .differences import _bits, leg_differences, quantity_text
from .numbers import ANGLE_UNITS, LENGTH_UNITS, _angle_text, _length_text, decimal_text
from .read import PathLike
from .schema import _UNIT_KEYS, _VECTORS, FIRMWARE_FIELDS, GEOMETRY_FIELDS, LEG_FIELDS, LIMIT_FIELDS

__all__ = ["UnitsLike", "dumps_robot", "dump_robot", "robot_kwargs"]

UnitsLike = Union[Mapping[str, str], Sequence[str]]


def _units(units: UnitsLike) -> tuple[str, str]:
    if isinstance(units, Mapping):
        unknown = set(units) - set(_UNIT_KEYS)
        if unknown:
            raise ValueError(f"units: unknown key {sorted(unknown)[0]!r}; the keys are length, angle")
        length, angle = units.get("length", "m"), units.get("angle", "deg")
    else:
        if isinstance(units, str) or len(units) != 2:
            raise ValueError(f"units must be a mapping {{'length': ..., 'angle': ...}} or a pair, got {units!r}")
        length, angle = units
    if length not in LENGTH_UNITS:
        raise ValueError(f"length unit must be one of {', '.join(LENGTH_UNITS)}, got {length!r}")
    if angle not in ANGLE_UNITS:
        raise ValueError(f"angle unit must be one of {', '.join(ANGLE_UNITS)}, got {angle!r}")
    return length, angle


def _toml_string(s: str) -> str:
    out = ['"']
    for c in s:
        if c in '"\\':
            out.append("\\" + c)
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append({"\n": "\\n", "\t": "\\t", "\r": "\\r"}.get(c, f"\\u{ord(c):04x}"))
        else:
            out.append(c)
    out.append('"')
    return "".join(out)


def dumps_robot(robot: Delta, units: UnitsLike = ("m", "deg"), name: str | None = None, *,
                shoulder_height: float | None = None) -> str:
    """The text of a robot file for ``robot``.

    ``units``: ``{"length": "mm" | "m", "angle": "deg" | "rad"}`` or a pair such as
    ``("mm", "deg")``; default metres and degrees. ``name``: written when given.
    ``shoulder_height`` (metres): the shoulders' height above the bed of a firmware's frame,
    written as ``[firmware] shoulder_height`` when given.

    A robot as built is written as its nominal robot's ``[geometry]`` and, per leg that differs,
    the lengths and vectors that differ from the nominal leg (with a comment reading them as
    build errors, :func:`leg_differences`); joint limits as ``[limits]`` (what the legs share)
    and ``[limits.N]``. Every number is exact: :func:`loads_robot` gives back the robot, its
    nominal robot and its limits bit for bit.
    """
    length, angle = _units(units)
    lines = ["# A clavel robot file: a rotary Delta robot's dimensions (schema: docs/ROBOT-FILES.md).",
             "# Frames and angles: the base frame, z up; leg angles counter-clockwise seen from +z."]
    if name is not None:
        lines.append(f"name = {_toml_string(str(name))}")
    lines.append(f'units = {{ length = "{length}", angle = "{angle}" }}')
    lines.append("")
    lines.append("[geometry]")
    rows = [(f"{key} = {_length_text(getattr(robot, key), length)}", GEOMETRY_FIELDS[key])
            for key in GEOMETRY_FIELDS]
    legs = ", ".join(_angle_text(x, angle) for x in robot.leg_angles)
    rows.append((f"leg_angles = [{legs}]", "phi_i: direction of each leg, counter-clockwise seen from +z"))
    width = max(len(r[0]) for r in rows) + 2
    lines.extend(f"{code:<{width}}# {comment}" for code, comment in rows)
    if not robot.is_ideal:
        lines.extend(_legs_lines(robot, length, angle))
    if robot.limits is not None:
        lines.extend(_limits_lines(robot.limits, angle))
    if shoulder_height is not None:
        lines += ["", "# What a firmware's bed frame needs (--convention klipper or rrf).", "[firmware]",
                  f"shoulder_height = {_exact_text(float(shoulder_height), length)}"
                  f"  # {FIRMWARE_FIELDS['shoulder_height']}"]
    return "\n".join(lines) + "\n"


def _exact_text(x: float, unit: str | None) -> str:
    """A length (metres, written in ``unit``) or, with ``unit`` None, a unitless number: exact,
    the sign of a zero kept."""
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    return decimal_text(Decimal(repr(float(x)))) if unit is None else _length_text(x, unit)


def _angle_exact(x: float, unit: str) -> str:
    """An angle (radians) in ``unit``, exact; -inf and inf as such, the sign of a zero kept."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    return _angle_text(x, unit)


def _legs_lines(robot: Delta, length: str, angle: str) -> list[str]:
    """The ``[legs.N]`` sections of a robot as built: per leg, the lengths and vectors that
    differ from the nominal leg (exact), and in a comment the same as build errors."""
    nominal = robot.nominal
    lines = ["", "# The robot as built: each leg's lengths and vectors that differ from the nominal leg's",
             "# (base frame; the platform joint in the platform frame); the comment reads them as build errors."]
    differences = leg_differences(robot)
    written = False
    for i, leg in enumerate(robot.legs):
        reference = Leg.ideal(nominal.base_radius, nominal.platform_radius, nominal.upper_arm, nominal.forearm,
                              nominal.leg_angles[i])
        rows = []
        for key in ("upper_arm", "forearm"):
            if _bits(getattr(leg, key)) != _bits(getattr(reference, key)):
                rows.append(f"{key} = {_exact_text(getattr(leg, key), length)}")
        for key in _VECTORS:
            if _bits(getattr(leg, key)) != _bits(getattr(reference, key)):
                unit = None if LEG_FIELDS[key].kind == "number" else length
                rows.append(f"{key} = [{', '.join(_exact_text(v, unit) for v in getattr(leg, key))}]")
        if not rows:
            continue
        written = True
        lines += ["", f"[legs.{i + 1}]"]
        mine = [d for d in differences if d.leg == i + 1]
        if mine:
            lines.append("# " + "; ".join(f"{d.field} {quantity_text(d.value, d.unit, length, angle)}" for d in mine))
        lines += rows
    if not written:
        lines += ["[legs]  # every leg is the nominal one, as a general leg"]
    return lines


def _limits_lines(limits: JointLimits, angle: str) -> list[str]:
    """``[limits]`` (the limits every leg shares) and ``[limits.N]`` (those that differ)."""
    defaults = JointLimits()
    common: dict[str, str] = {}
    per: list[dict[str, str]] = [{}, {}, {}]

    def put(key: str, values: Sequence[Any], none: Sequence[Any], text: Callable[[Any], str], always: bool) -> None:
        # The value two or three legs share goes in [limits] (unless it is what a leg without
        # the key reads, and need not be written); the others in [limits.N].
        bits = [_bits(v) for v in values]
        shared = next((b for b in bits if bits.count(b) >= 2), None)
        if shared is not None and (bits.count(shared) == 3 and always or shared != _bits(none[bits.index(shared)])):
            common[key] = text(values[bits.index(shared)])
            inherited = shared
        else:
            inherited = None
        for i, v in enumerate(values):
            if bits[i] != (_bits(none[i]) if inherited is None else inherited):
                per[i][key] = text(v)

    def bounds(v: Sequence[float]) -> str:
        return f"[{_angle_exact(v[0], angle)}, {_angle_exact(v[1], angle)}]"

    def vector(v: Sequence[float]) -> str:
        return f"[{', '.join(_exact_text(x, None) for x in v)}]"

    if limits.actuator is not None:
        put("actuator_range", limits.actuator, [(-math.inf, math.inf)] * 3, bounds, True)
    for key in ("elbow_cone", "platform_cone"):
        if getattr(limits, key) is not None:
            put(key, getattr(limits, key), [math.pi] * 3, lambda v: _angle_exact(v, angle), True)
    for key in ("elbow_axis", "platform_axis"):
        put(key, getattr(limits, key), getattr(defaults, key), vector, False)
    lines = ["", "# Joint limits (angles in the file's unit): [limits] for every leg, [limits.N] for leg N."]
    if common:
        lines.append("[limits]")
        rows = [(f"{key} = {value}", LIMIT_FIELDS[key].meaning) for key, value in common.items()]
        width = max(len(r[0]) for r in rows) + 2
        lines.extend(f"{code:<{width}}# {comment}" for code, comment in rows)
    for i, values in enumerate(per):
        if values:
            lines += ["", f"[limits.{i + 1}]"] + [f"{key} = {value}" for key, value in values.items()]
    return lines


def dump_robot(robot: Delta, path: PathLike, units: UnitsLike = ("m", "deg"), name: str | None = None, *,
               shoulder_height: float | None = None) -> None:
    """Writes ``robot`` to the robot file ``path`` (see :func:`dumps_robot` for ``units``)."""
    text = dumps_robot(robot, units, name, shoulder_height=shoulder_height)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def robot_kwargs(robot: Delta) -> dict[str, Any]:
    """The keyword arguments (metres, radians) that rebuild ``robot``; leg_angles only when not default."""
    kwargs: dict[str, Any] = {key: getattr(robot, key) for key in GEOMETRY_FIELDS}
    if tuple(robot.leg_angles) != tuple(DEFAULT_LEG_ANGLES):
        kwargs["leg_angles"] = tuple(robot.leg_angles)
    return kwargs
