"""The schema of a robot file: its tables and keys, with what each holds (docs/ROBOT-FILES.md)."""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["GEOMETRY_FIELDS", "LEG_FIELDS", "LIMIT_FIELDS", "FIRMWARE_FIELDS"]

#: The length fields of ``[geometry]``, in the order they are written, with the symbol and meaning.
GEOMETRY_FIELDS: dict[str, str] = {
    "base_radius": "R: base centre to each shoulder (actuated joint)",
    "platform_radius": "r: platform centre to each forearm's platform joint",
    "upper_arm": "a: shoulder to elbow",
    "forearm": "b: elbow to wrist, the parallelogram's long side",
}


class _Field(NamedTuple):
    """What a per-leg or limit field holds: ``kind`` of each number (``"length+"`` a positive
    length, ``"length"`` any length, ``"angle"``, ``"angle+"`` a positive angle, ``"bound"`` an
    angle or -inf / inf, ``"number"`` unitless), ``count`` of them (1: a number, else an array),
    and its meaning."""

    kind: str
    # Shadows tuple.count (a method): the field's name is the public LEG_FIELDS' and LIMIT_FIELDS'.
    count: int  # type: ignore[assignment]
    meaning: str


#: The fields of a leg section ``[legs.N]``, in the order they are applied: the nominal fields of
#: this leg (the paper's leg, ``clavel.Leg.ideal``), the build errors in the leg's own frame
#: (``clavel.Leg.deviated``), and the explicit general leg (``clavel.Leg``), which replaces what
#: the others give.
LEG_FIELDS: dict[str, _Field] = {
    "base_radius": _Field("length+", 1, "R_i: base centre to this leg's shoulder"),
    "platform_radius": _Field("length+", 1, "r_i: platform centre to this leg's platform joint"),
    "upper_arm": _Field("length+", 1, "a_i: shoulder to elbow"),
    "forearm": _Field("length+", 1, "b_i: elbow to wrist"),
    "leg_angle": _Field("angle", 1, "phi_i: direction of this leg, counter-clockwise seen from +z"),
    "zero_offset": _Field("angle", 1, "delta: the arm at theta1 = 0 points at delta from x_i, toward z_i"),
    "shoulder_offset": _Field("length", 3, "the shoulder moved along x_i, y_i, z_i"),
    "platform_joint_offset": _Field("length", 3, "the platform joint moved along x_i, y_i, z_i"),
    "axis_tilt": _Field("angle", 2, "alpha about x_i, then beta about z_i"),
    "shoulder": _Field("length", 3, "A_i, base frame"),
    "axis": _Field("number", 3, "k_i, the actuator axis, base frame"),
    "zero_direction": _Field("number", 3, "the upper arm's direction at theta1 = 0, base frame"),
    "platform_joint": _Field("length", 3, "c_i, platform frame"),
}
#: The fields of ``[limits]`` (every leg) and ``[limits.N]`` (leg N), ``clavel.JointLimits``.
LIMIT_FIELDS: dict[str, _Field] = {
    "actuator_range": _Field("bound", 2, "theta1 from lo to hi (absolute angles; -inf, inf: no bound)"),
    "elbow_cone": _Field("angle+", 1, "largest angle between the forearm and the elbow joint's axis"),
    "platform_cone": _Field("angle+", 1, "largest angle between the forearm and the platform joint's axis"),
    "elbow_axis": _Field("number", 3, "the elbow joint's axis: along the arm, along y_i, along the arm's motion"),
    "platform_axis": _Field("number", 3, "the platform joint's axis, platform frame"),
}
_LEGS = ("1", "2", "3")
_TOP_KEYS = ("name", "units", "geometry", "legs", "limits", "firmware", "dynamics")
#: The keys of ``[firmware]``: what a firmware's frame needs that the geometry does not hold.
FIRMWARE_FIELDS: dict[str, str] = {
    "shoulder_height": "the shoulders' height above the bed (Klipper's shoulder_height, RRF's H, grblHAL's $645)",
}
_UNIT_KEYS = ("length", "angle")
_GEOMETRY_KEYS = tuple(GEOMETRY_FIELDS) + ("leg_angles",)
_UNITS_EXAMPLE = 'units = { length = "mm", angle = "deg" }'
_VECTORS = ("shoulder", "axis", "zero_direction", "platform_joint")
_BUILD_ERRORS = ("zero_offset", "shoulder_offset", "platform_joint_offset", "axis_tilt")
