"""Robot files (clavel.robotfile): round trips, the presets, and every validation error with its
line number and field, checked against the exact message."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import clavel
from clavel import robotfile as rf
from clavel.robotfile.read import _Reader
from clavel.errors import ClavelError, GeometryError, RobotFileError
from clavel.legs import JointLimits, Leg

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
PACKAGE_PRESETS = Path(clavel.__file__).resolve().parent / "presets"

GOOD = """\
# comments allowed
name = "my delta"            # optional
units = { length = "mm", angle = "deg" }
[geometry]
base_radius = 200.0
platform_radius = 50.0
upper_arm = 300.0
forearm = 800.0
leg_angles = [0, 120, 240]   # optional
"""


def _with(line: int, new: str | None, text: str = GOOD) -> str:
    """``text`` with its 1-based ``line`` replaced by ``new`` (removed if None)."""
    lines = text.splitlines()
    if new is None:
        del lines[line - 1]
    else:
        lines[line - 1] = new
    return "\n".join(lines) + "\n"


# -- reading -------------------------------------------------------------------------------------
def test_the_documented_example_reads_as_the_default_robot_in_metres():
    robot, name, *_ = rf.loads_robot_file(GOOD, "robot.toml")
    assert name == "my delta"
    assert robot == clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8)
    assert robot.leg_angles == clavel.DEFAULT_LEG_ANGLES


def test_units_metres_and_radians():
    text = """units = { length = "m", angle = "rad" }
[geometry]
base_radius = 0.2
platform_radius = 0.05
upper_arm = 0.3
forearm = 0.8
leg_angles = [0.5, 2.5, 4.5]
"""
    robot, name, *_ = rf.loads_robot_file(text)
    assert name is None
    assert (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm) == (0.2, 0.05, 0.3, 0.8)
    assert robot.leg_angles == (0.5, 2.5, 4.5)


def test_millimetres_convert_exactly():
    # 457.3 mm must be the float nearest 0.4573, not 457.3 / 1000 rounded twice.
    text = _with(8, "forearm = 457.3")
    assert rf.loads_robot(text).forearm == 0.4573
    assert rf.loads_robot(_with(8, "forearm = 800")).forearm == 0.8  # an integer


def test_degrees_convert_with_correct_rounding():
    assert rf.deg_to_rad(120) == clavel.DEFAULT_LEG_ANGLES[1]
    assert rf.deg_to_rad(240) == clavel.DEFAULT_LEG_ANGLES[2]
    assert rf.deg_to_rad("-90") == -math.pi / 2
    assert rf.rad_to_deg_text(clavel.DEFAULT_LEG_ANGLES[1]) == "120.0"
    assert rf.rad_to_deg_text(0.0) == "0.0"


def test_units_as_a_table_and_geometry_inline_and_dotted():
    as_table = """[units]
length = "mm"
angle = "deg"

[geometry]
base_radius = 200
platform_radius = 50
upper_arm = 300
forearm = 800
"""
    inline = """units = { length = "mm", angle = "deg" }
geometry = { base_radius = 200, platform_radius = 50, upper_arm = 300, forearm = 800 }
"""
    dotted = """units.length = "mm"
units.angle = "deg"
geometry.base_radius = 200
geometry.platform_radius = 50
geometry.upper_arm = 300
geometry.forearm = 800
"""
    expected = clavel.preset("default")
    for text in (as_table, inline, dotted):
        assert rf.loads_robot(text) == expected


# -- round trips -----------------------------------------------------------------------------------
UNITS = [("mm", "deg"), ("m", "deg"), ("mm", "rad"), ("m", "rad")]


@pytest.mark.parametrize("units", UNITS, ids=["-".join(u) for u in UNITS])
def test_round_trip_of_every_test_robot(robot, units):
    text = rf.dumps_robot(robot, units, name="round trip")
    back, name, *_ = rf.loads_robot_file(text)
    assert back == robot  # exact: every float bit for bit
    assert name == "round trip"


@pytest.mark.parametrize("units", UNITS, ids=["-".join(u) for u in UNITS])
def test_round_trip_of_random_robots_is_exact(units):
    rng = np.random.default_rng(7)
    for _ in range(200):
        R, r = rng.uniform(0.01, 1.0, 2)
        a, b = rng.uniform(0.5, 3.0, 2)
        start = rng.uniform(-math.pi, math.pi)
        legs = (start, start + rng.uniform(1.5, 2.5), start + rng.uniform(3.5, 4.5))
        robot = clavel.Delta(base_radius=R, platform_radius=r, upper_arm=a, forearm=b, leg_angles=legs)
        assert rf.loads_robot(rf.dumps_robot(robot, units)) == robot


def test_dump_and_load_a_file(tmp_path):
    path = tmp_path / "desk.toml"
    robot = clavel.preset("desktop")
    rf.dump_robot(robot, path, units={"length": "mm", "angle": "deg"}, name='desk "A"')
    text = path.read_text(encoding="utf-8")
    assert 'units = { length = "mm", angle = "deg" }' in text
    assert "base_radius = 100.0" in text and "forearm = 250.0" in text
    assert "leg_angles = [0.0, 120.0, 240.0]" in text
    assert rf.load_robot_file(path)[:2] == (robot, 'desk "A"')
    assert rf.load_robot(str(path)) == robot and rf.load_robot(path).name == 'desk "A"'


def test_dump_defaults_to_metres_and_degrees():
    text = rf.dumps_robot(clavel.preset("default"))
    assert 'units = { length = "m", angle = "deg" }' in text
    assert "base_radius = 0.2 " in text and "upper_arm = 0.3 " in text
    assert "name =" not in text


def test_dump_rejects_unknown_units():
    with pytest.raises(ValueError, match="length unit must be one of mm, m, got 'cm'"):
        rf.dumps_robot(clavel.preset("default"), ("cm", "deg"))
    with pytest.raises(ValueError, match="angle unit must be one of deg, rad, got 'grad'"):
        rf.dumps_robot(clavel.preset("default"), {"length": "m", "angle": "grad"})


# -- the presets ---------------------------------------------------------------------------------------
def test_presets_keep_their_values_in_metres():
    assert clavel.PRESETS["default"] == dict(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8)
    assert clavel.PRESETS["desktop"] == dict(base_radius=0.1, platform_radius=0.03, upper_arm=0.1, forearm=0.25)
    assert clavel.PRESETS["long-arm"] == dict(base_radius=0.15, platform_radius=0.04, upper_arm=0.4, forearm=0.35)
    assert clavel.PRESETS["industrial"] == dict(base_radius=0.2, platform_radius=0.05, upper_arm=0.35, forearm=0.9)
    assert list(clavel.PRESETS) == ["default", "desktop", "industrial", "long-arm"]
    assert clavel.default_robot() == clavel.Delta(**clavel.PRESETS["default"])


def test_presets_come_from_the_shipped_files_and_the_examples_are_copies():
    shipped = sorted(p.name for p in PACKAGE_PRESETS.glob("*.toml"))
    assert shipped == [f"{name}.toml" for name in clavel.PRESETS]
    for name in shipped:
        package_text = (PACKAGE_PRESETS / name).read_text(encoding="utf-8")
        assert (EXAMPLES / name).read_text(encoding="utf-8") == package_text
        robot, file_name, *_ = rf.load_robot_file(EXAMPLES / name)
        assert file_name == name[:-5]
        assert robot == clavel.preset(file_name)


def test_unknown_preset_names_the_presets():
    with pytest.raises(clavel.InputError, match=r"unknown preset 'nope'; the presets are default, desktop, industrial, long-arm"):
        clavel.preset("nope")


# -- where keys are --------------------------------------------------------------------------------------
def test_key_lines_follow_tables_strings_and_arrays():
    text = '''# a comment with geometry.forearm = 1
name = """a name
forearm = 3 is inside a string
"""
units = { length = "mm", "angle" = 'deg' }
colours = [
  "red", # forearm = 4
  "blue",
]
[geometry]
"base_radius" = 1
  platform_radius = 2   # indented
upper_arm.x = 3
[[list]]
forearm = 5
'''
    lines = rf.key_lines(text)
    assert lines[("name",)] == 2
    assert ("forearm",) not in lines
    assert lines[("units",)] == 5 and lines[("units", "length")] == 5 and lines[("units", "angle")] == 5
    assert lines[("colours",)] == 6
    assert lines[("geometry",)] == 10
    assert lines[("geometry", "base_radius")] == 11
    assert lines[("geometry", "platform_radius")] == 12
    assert lines[("geometry", "upper_arm", "x")] == 13
    assert lines[("list", "forearm")] == 15
    assert ("geometry", "forearm") not in lines


# -- every error: path, line, field and the exact message ------------------------------------------------------------
GEOMETRY_ONLY = """units = { length = "mm", angle = "deg" }
[geometry]
base_radius = 200.0
platform_radius = 50.0
upper_arm = 300.0
forearm = 800.0
"""

# GOOD with a leg section (lines 11-13) and a limits table (lines 15-16).
LEGGY = GOOD + """
[legs.2]
forearm = 801.2
zero_offset = 0.35

[limits]
actuator_range = [-40, 95]
"""

ERRORS = [
    # (id, text, line, field, message after "robot.toml:LINE: ")
    ("toml-syntax", _with(8, "forearm = 800.0 mm"), 8, None,
     "TOML syntax error: Expected newline or end of document after a statement (column 17)"),
    ("toml-syntax-at-end", GOOD + "leg_angles = [", 10, None,
     "TOML syntax error: Invalid value (at the end of the file)"),
    ("toml-duplicate-key", _with(8, "forearm = 800.0\nforearm = 700.0"), 9, None,
     "TOML syntax error: Cannot overwrite a value (column 16)"),
    ("unknown-top-key-close", _with(2, 'nmae = "x"'), 2, "nmae", 'unknown key; did you mean "name"?'),
    ("unknown-top-key-far", _with(2, 'colour = "red"'), 2, "colour",
     "unknown key; the known keys are name, units, geometry, legs, limits, firmware, dynamics"),
    ("name-not-a-string", _with(2, "name = 3"), 2, "name", "must be a string (got integer 3)"),
    ("units-missing", _with(3, None), 1, "units", 'missing; add units = { length = "mm", angle = "deg" }'),
    ("units-not-a-table", _with(3, 'units = "mm"'), 3, "units",
     'must be a table like units = { length = "mm", angle = "deg" } (got string "mm")'),
    ("units-unknown-key", _with(3, 'units = { length = "mm", angle = "deg", lenght = "m" }'), 3,
     "units.lenght", 'unknown key; did you mean "length"?'),
    ("length-unit-missing", _with(3, 'units = { angle = "deg" }'), 3, "units.length",
     'missing; the length unit is "mm" or "m"'),
    ("angle-unit-missing", _with(3, 'units = { length = "mm" }'), 3, "units.angle",
     'missing; the angle unit is "deg" or "rad"'),
    ("length-unit-unknown", _with(3, 'units = { length = "cm", angle = "deg" }'), 3, "units.length",
     'unknown unit "cm"; use "mm" or "m"'),
    ("angle-unit-unknown", _with(3, 'units = { length = "mm", angle = "grad" }'), 3, "units.angle",
     'unknown unit "grad"; use "deg" or "rad"'),
    ("length-unit-not-a-string", _with(3, 'units = { length = 1, angle = "deg" }'), 3, "units.length",
     'must be "mm" or "m" (got integer 1)'),
    ("geometry-missing", "\n".join(GOOD.splitlines()[:3]) + "\n", 1, "geometry",
     "missing; add a [geometry] table"),
    ("geometry-not-a-table", "\n".join(GOOD.splitlines()[:3]) + "\ngeometry = 3\n", 4, "geometry",
     "must be a table like a [geometry] table (got integer 3)"),
    ("geometry-unknown-key", _with(8, "forarm = 800.0"), 8, "geometry.forarm",
     'unknown key; did you mean "forearm"?'),
    ("geometry-unknown-key-far", _with(9, "colour = 3"), 9, "geometry.colour",
     "unknown key; the known keys are base_radius, platform_radius, upper_arm, forearm, leg_angles"),
    ("field-missing", _with(8, None), 4, "geometry.forearm",
     "missing (b: elbow to wrist, the parallelogram's long side, in mm)"),
    ("field-a-string", _with(8, 'forearm = "800"'), 8, "geometry.forearm",
     'must be a number (got string "800")'),
    ("field-a-boolean", _with(7, "upper_arm = true"), 7, "geometry.upper_arm", "must be a number (got boolean true)"),
    ("field-an-array", _with(5, "base_radius = [200]"), 5, "geometry.base_radius", "must be a number (got an array)"),
    ("field-negative", _with(8, "forearm = -3"), 8, "geometry.forearm", "must be positive (got -3 mm)"),
    ("field-zero", _with(6, "platform_radius = 0.0"), 6, "geometry.platform_radius",
     "must be positive (got 0.0 mm)"),
    ("field-nan", _with(8, "forearm = nan"), 8, "geometry.forearm", "must be finite (got nan)"),
    ("field-inf", _with(5, "base_radius = -inf"), 5, "geometry.base_radius", "must be finite (got -inf)"),
    ("field-too-large", _with(5, "base_radius = 1e400"), 5, "geometry.base_radius",
     "must be between 1E-27 and 1E+33 mm (got 1E+400 mm)"),
    ("field-out-of-range", _with(5, "base_radius = 1e300"), 5, "geometry.base_radius",
     "must be between 1E-27 and 1E+33 mm (got 1E+300 mm)"),
    ("field-too-small", _with(5, "base_radius = 1e-400"), 5, "geometry.base_radius",
     "must be between 1E-27 and 1E+33 mm (got 1E-400 mm)"),
    ("legs-not-an-array", _with(9, "leg_angles = 120"), 9, "geometry.leg_angles",
     "must be an array of three angles in deg (got integer 120)"),
    ("legs-two", _with(9, "leg_angles = [0, 120]"), 9, "geometry.leg_angles",
     "must be an array of three angles in deg (got 2)"),
    ("legs-a-string", _with(9, 'leg_angles = [0, "120", 240]'), 9, "geometry.leg_angles",
     'leg_angles[1] must be a number (got string "120")'),
    ("legs-nan", _with(9, "leg_angles = [0, 120, nan]"), 9, "geometry.leg_angles",
     "leg_angles[2] must be finite (got nan)"),
    ("multiline-array-before", _with(9, "leg_angles = [\n  0,\n  120,\n  240,\n]\n"
                                        "forearm = -1").replace("forearm = 800.0\n", ""), 13,
     "geometry.forearm", "must be positive (got -1 mm)"),
    ("inline-geometry", 'units = { length = "m", angle = "rad" }\n'
                        "geometry = { base_radius = 0.2, platform_radius = 0.05, upper_arm = 0.3, forearm = -0.8 }\n",
     2, "geometry.forearm", "must be positive (got -0.8 m)"),
    ("dotted-geometry", 'units = { length = "m", angle = "rad" }\n\ngeometry.base_radius = 0.2\n'
                        "geometry.platform_radius = 0.05\ngeometry.upper_arm = 0.3\n",
     3, "geometry.forearm", "missing (b: elbow to wrist, the parallelogram's long side, in m)"),
    # per-leg sections
    ("legs-not-a-table", _with(2, "legs = 3"), 2, "legs",
     "must be a table of the legs [legs.1], [legs.2], [legs.3] (got integer 3)"),
    ("legs-unknown-leg", _with(11, "[legs.4]", LEGGY), 11, "legs.4",
     "unknown key; the legs are 1, 2, 3 ([legs.1], [legs.2], [legs.3])"),
    ("legs-field-without-leg", _with(11, "[legs]", LEGGY), 12, "legs.forearm",
     "unknown key; the legs are 1, 2, 3: put forearm in [legs.1], [legs.2] or [legs.3]"),
    ("leg-not-a-table", _with(2, "legs = { 2 = 5 }"), 2, "legs.2", "must be a table like [legs.2] (got integer 5)"),
    ("leg-unknown-key", _with(12, "forarm = 801.2", LEGGY), 12, "legs.2.forarm",
     'unknown key; did you mean "forearm"?'),
    ("leg-limit-key", _with(12, "elbow_cone = 35", LEGGY), 12, "legs.2.elbow_cone",
     "unknown key; joint limits go in [limits] (every leg) or [limits.2]"),
    ("leg-length-a-string", _with(12, 'forearm = "801.2"', LEGGY), 12, "legs.2.forearm",
     'must be a number (got string "801.2")'),
    ("leg-length-negative", _with(12, "forearm = -801.2", LEGGY), 12, "legs.2.forearm",
     "must be positive (got -801.2 mm)"),
    ("leg-angle-nan", _with(13, "zero_offset = nan", LEGGY), 13, "legs.2.zero_offset", "must be finite (got nan)"),
    ("leg-vector-count", _with(13, "shoulder_offset = [0.4, -0.2]", LEGGY), 13, "legs.2.shoulder_offset",
     "must be an array of three lengths in mm (got 2)"),
    ("leg-angles-not-an-array", _with(13, "axis_tilt = 0.1", LEGGY), 13, "legs.2.axis_tilt",
     "must be an array of two angles in deg (got float 0.1)"),
    ("leg-vector-element", _with(13, 'shoulder = [0, "1", 0]', LEGGY), 13, "legs.2.shoulder",
     'shoulder[1] must be a number (got string "1")'),
    ("leg-vector-too-large", _with(13, "platform_joint = [0, 1e40, 0]", LEGGY), 13, "legs.2.platform_joint",
     "platform_joint[1] must be between -1E+33 and 1E+33 mm (got 1E+40 mm)"),
    ("leg-no-effect", _with(13, "shoulder_offset = [1, 0, 0]\nshoulder = [200, 0, 0]", LEGGY), 13,
     "legs.2.shoulder_offset", "has no effect with shoulder given explicitly"),
    ("leg-angle-no-effect", _with(13, "leg_angle = 121\nshoulder = [200, 0, 0]\naxis = [0, -1, 0]\n"
                                      "zero_direction = [1, 0, 0]\nplatform_joint = [50, 0, 0]", LEGGY), 13,
     "legs.2.leg_angle", "has no effect with shoulder, axis, zero_direction and platform_joint given explicitly"),
    # joint limits
    ("limits-not-a-table", _with(2, "limits = 3"), 2, "limits", "must be a table like [limits] (got integer 3)"),
    ("limits-unknown-key", _with(16, "actuator = [-40, 95]", LEGGY), 16, "limits.actuator",
     'unknown key; did you mean "actuator_range"?'),
    ("limits-unknown-key-far", _with(16, "speed = 3", LEGGY), 16, "limits.speed",
     "unknown key; the known keys are actuator_range, elbow_cone, platform_cone, elbow_axis, platform_axis, "
     "and 1, 2, 3 for one leg ([limits.2])"),
    ("limits-leg-key", _with(16, "forearm = 800", LEGGY), 16, "limits.forearm",
     "unknown key; leg geometry goes in [legs.1], [legs.2], [legs.3]"),
    ("limits-leg-geometry-key", _with(16, "[limits.2]\nzero_offset = 1", LEGGY), 17, "limits.2.zero_offset",
     "unknown key; leg geometry goes in [legs.2]"),
    ("limits-leg-not-a-table", _with(16, "2 = 5", LEGGY), 16, "limits.2",
     "must be a table like [limits.2] (got integer 5)"),
    ("limits-range-order", _with(16, "actuator_range = [95, -40]", LEGGY), 16, "limits.actuator_range",
     "the lower end must be below the upper end (got 95 to -40 deg)"),
    ("limits-range-nan", _with(16, "actuator_range = [nan, 95]", LEGGY), 16, "limits.actuator_range",
     "actuator_range[0] must be an angle, -inf or inf (got nan)"),
    ("limits-cone-negative", _with(16, "elbow_cone = -5", LEGGY), 16, "limits.elbow_cone",
     "must be positive (got -5 deg)"),
    ("limits-axis-count", _with(16, "elbow_axis = [0, 1]", LEGGY), 16, "limits.elbow_axis",
     "must be an array of three numbers (got 2)"),
    ("limits-leg-range-order", _with(16, "[limits.3]\nactuator_range = [1, 1]", LEGGY), 17, "limits.3.actuator_range",
     "the lower end must be below the upper end (got 1 to 1 deg)"),
]
# Errors of the model (GeometryError), at the key that set the field they name: (id, text, line, field).
MODEL_ERRORS = [
    ("leg-zero-direction", _with(13, "zero_direction = [0, 1, 0]", LEGGY), 13, "legs.2.zero_direction"),
    ("leg-axis-zero", _with(13, "axis = [0, 0, 0]", LEGGY), 13, "legs.2.axis"),
    ("leg-zero-from-offset", _with(12, "axis = [0, 0, 1]", LEGGY), 13, "legs.2.zero_offset"),
    ("legs-not-assembled", _with(12, "forearm = 10", LEGGY), 12, "legs.2.forearm"),
    ("limits-axis-zero", _with(16, "elbow_cone = 30\nelbow_axis = [0, 0, 0]", LEGGY), 17, "limits.elbow_axis"),
    ("limits-leg-axis-zero", _with(16, "platform_cone = 30\n[limits.3]\nplatform_axis = [0, 0, 0]", LEGGY), 18,
     "limits.3.platform_axis"),
]


@pytest.mark.parametrize("text, line, field, message", [e[1:] for e in ERRORS], ids=[e[0] for e in ERRORS])
def test_each_error_names_the_file_the_line_and_the_field(text, line, field, message):
    with pytest.raises(RobotFileError) as info:
        rf.loads_robot(text, "robot.toml")
    e = info.value
    assert str(e) == f"robot.toml:{line}: " + (f"{field}: " if field else "") + message
    assert (e.path, e.line, e.field, e.detail) == ("robot.toml", line, field, message)
    assert isinstance(e, ClavelError) and isinstance(e, ValueError)


# -- nesting: TOML arrays and inline tables deeper than a robot file can use ---------------------------------------
DEEP_ARRAY = _with(9, "leg_angles = " + "[" * 33 + "0" + "]" * 33)
DEEP = [
    # (id, text, line, column of the first bracket too deep)
    ("arrays", "x = " + "[" * 10000, 1, 4 + 33),
    ("inline-tables", "x = " + "{a = " * 10000, 1, 4 + 5 * 32 + 1),
    ("in-a-robot", DEEP_ARRAY, 9, 13 + 33),
    ("across-lines", _with(9, "leg_angles = [\n" + "[\n" * 40 + "0"), 9 + 32, 1),
    ("after-strings-and-comments", _with(9, 'leg_angles = ["[[", \'{\', """\n[{\n""", # [[[\n'
                                            + "[" * 40), 12, 32),
]


@pytest.mark.parametrize("text, line, column", [d[1:] for d in DEEP], ids=[d[0] for d in DEEP])
def test_nesting_deeper_than_the_limit_is_an_error_at_its_line(text, line, column):
    # Each inline table's key is a part more of the keys in it: the limit of a key's parts is
    # raised here, so that the nesting's is the one reached.
    with pytest.raises(RobotFileError) as info, clavel.limits.override(key_parts=10**6):
        rf.loads_robot(text, "robot.toml")
    message = (f"arrays or inline tables nested more than {rf.MAX_NESTING} deep (column {column}) "
               f"(limit nesting = {rf.MAX_NESTING}; docs/LIMITS.md)")
    assert str(info.value) == f"robot.toml:{line}: {message}"
    assert (info.value.line, info.value.field, info.value.detail) == (line, None, message)


def test_nesting_up_to_the_limit_reads_and_brackets_in_strings_and_headers_do_not_count():
    ok = "[" * rf.MAX_NESTING + "]" * rf.MAX_NESTING
    with pytest.raises(RobotFileError) as info:  # parsed: the error is the unknown key's
        rf.loads_robot(_with(9, f"colour = {ok}"), "robot.toml")
    assert str(info.value).startswith("robot.toml:9: geometry.colour: unknown key")
    brackets = "[" * 100
    text = _with(2, f'name = "{brackets}" # {brackets}', _with(4, '[ "geometry" ] # ' + brackets))
    assert rf.loads_robot(text, "robot.toml").name == brackets
    text = _with(2, f"name = \'\'\'\n{brackets}\n\'\'\'", _with(4, "[" * 50 + "geometry]"))
    with pytest.raises(RobotFileError, match="TOML syntax error"):  # a bad table header, not too deep
        rf.loads_robot(text, "robot.toml")


def test_a_deeply_nested_robot_file_on_the_command_line_is_an_input_error(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 10000 + "\n", encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "clavel", "ik", "--robot", str(path), "0", "0", "-0.7"],
                          capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert f"{path}:1: arrays or inline tables nested more than" in done.stderr
    assert "internal error" not in done.stderr and done.stdout == ""


def _geometry_error(**kwargs) -> GeometryError:
    try:
        clavel.Delta(**kwargs)
    except GeometryError as e:
        return e
    raise AssertionError(f"Delta({kwargs}) did not raise")


def test_geometry_errors_of_delta_map_to_the_line_of_their_field():
    # Legs that coincide: the message is clavel.Delta's, the line that of leg_angles.
    text = _with(9, "leg_angles = [0, 0, 240]")
    expected = _geometry_error(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8,
                               leg_angles=(0.0, 0.0, rf.deg_to_rad(240)))
    assert expected.field == "leg_angles"
    with pytest.raises(RobotFileError) as info:
        rf.loads_robot(text, "robot.toml")
    assert str(info.value) == f"robot.toml:9: geometry.leg_angles: {expected}"
    assert (info.value.line, info.value.field) == (9, "geometry.leg_angles")

    # Dimensions that cannot be assembled anywhere: Delta blames the forearm.
    text = _with(5, "base_radius = 1000.0", _with(7, "upper_arm = 10.0", _with(8, "forearm = 20.0")))
    expected = _geometry_error(base_radius=1.0, platform_radius=0.05, upper_arm=0.01, forearm=0.02)
    assert expected.field == "forearm"
    with pytest.raises(RobotFileError) as info:
        rf.loads_robot(text, "robot.toml")
    assert str(info.value) == f"robot.toml:8: geometry.forearm: {expected}"


def test_the_line_of_a_key_not_in_the_file_is_that_of_its_table():
    # The fallback behind "missing" errors and behind a GeometryError on a field the file omits.
    reader = _Reader(GEOMETRY_ONLY, "robot.toml")
    assert reader.line_of("geometry", "leg_angles") == 2
    assert reader.line_of("nothing", "here") == 1


def test_load_robot_reports_the_path_as_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("bad.toml").write_text(_with(8, "forearm = -3"), encoding="utf-8")
    with pytest.raises(RobotFileError) as info:
        rf.load_robot("bad.toml")
    assert str(info.value) == "bad.toml:8: geometry.forearm: must be positive (got -3 mm)"


def test_a_file_that_is_not_utf8(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("latin.toml").write_bytes(GOOD.replace('"my delta"', '"caf\xe9"').encode("latin-1"))
    with pytest.raises(RobotFileError) as info:
        rf.load_robot("latin.toml")
    assert str(info.value) == "latin.toml:2: not UTF-8 text (byte 0xe9)"
    assert info.value.field is None


def test_a_missing_file_is_an_oserror(tmp_path):
    with pytest.raises(FileNotFoundError):
        rf.load_robot(tmp_path / "absent.toml")


def test_the_messages_in_docs_robot_files_md_are_the_real_ones():
    doc = (Path(__file__).resolve().parent.parent / "docs" / "ROBOT-FILES.md").read_text(encoding="utf-8")
    shown = re.findall(r"^\| [^|]+ \| `(robot\.toml:[^`]*)` \|$", doc, flags=re.M)
    assert len(shown) >= 20
    real = {f"robot.toml:{line}: " + (f"{field}: " if field else "") + message
            for _, _, line, field, message in ERRORS}
    with pytest.raises(RobotFileError) as info:
        rf.loads_robot(_with(9, "leg_angles = [0, 0, 240]"), "robot.toml")
    real.add(str(info.value))
    real.add("robot.toml:2: not UTF-8 text (byte 0xe9)")
    real.update(f"robot.toml:{line}: arrays or inline tables nested more than {rf.MAX_NESTING} deep (column {column}) "
                f"(limit nesting = {rf.MAX_NESTING}; docs/LIMITS.md)" for _, _, line, column in DEEP)
    model = _assembly_messages() + [_model_error(text) for _, text, _, _ in MODEL_ERRORS]
    real.update(model)
    for message in shown:
        if message.endswith("(...)"):  # abbreviated: a message of the model's, checked above
            assert any(r.startswith(message[:-5]) for r in model), message
        else:
            assert message in real, message
    # Every error of a leg section and of the limits has its row.
    for _, _, line, field, message in ERRORS:
        if field and field.startswith(("legs", "limits")):
            assert f"robot.toml:{line}: {field}: {message}" in shown, (field, message)


def _model_error(text: str) -> str:
    with pytest.raises(RobotFileError) as info:
        rf.loads_robot(text, "robot.toml")
    return str(info.value)


def _assembly_messages() -> list[str]:
    text = _with(5, "base_radius = 1000.0", _with(7, "upper_arm = 10.0", _with(8, "forearm = 20.0")))
    return [_model_error(text)]


# -- robots as built: per-leg sections ------------------------------------------------------------------------------
NOMINAL = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8)
LEG_FIELDS = ("shoulder", "axis", "zero_direction", "upper_arm", "forearm", "platform_joint")


def _leg_bits(leg: Leg) -> list[str]:
    return [float(x).hex() for k in LEG_FIELDS for x in np.ravel(getattr(leg, k))]


def _robot_bits(robot: clavel.Delta) -> list[list[str]]:
    return [_leg_bits(leg) for leg in robot.legs]


def test_model_errors_are_at_the_key_that_set_the_field(request):
    for name, text, line, field in MODEL_ERRORS:
        with pytest.raises(RobotFileError) as info:
            rf.loads_robot(text, "robot.toml")
        e = info.value
        assert (e.path, e.line, e.field) == ("robot.toml", line, field), name
        assert str(e) == f"robot.toml:{line}: {field}: {e.detail}"
        assert e.detail.startswith(("leg ", "the legs cannot be assembled")), e.detail


def test_per_leg_values_reach_the_robot():
    robot, name, *_ = rf.loads_robot_file(LEGGY, "robot.toml")
    assert name == "my delta" and not robot.is_ideal
    assert robot.nominal == NOMINAL and robot.forearm == 0.8  # the nominal robot is the [geometry]
    assert robot.legs[1].forearm == 0.8012 and robot.legs[0].forearm == robot.legs[2].forearm == 0.8
    expected = NOMINAL.legs[1].deviated(zero_offset=rf.deg_to_rad("0.35"), forearm=0.8012)
    assert _leg_bits(robot.legs[1]) == _leg_bits(expected)
    for i in (0, 2):  # unspecified legs inherit the nominal ones, bit for bit
        assert _leg_bits(robot.legs[i]) == _leg_bits(NOMINAL.legs[i])
    assert robot.limits == JointLimits(actuator=(rf.deg_to_rad(-40), rf.deg_to_rad(95)))


def test_the_example_as_built_file_is_delta_as_built_in_python():
    robot, name, *_ = rf.load_robot_file(EXAMPLES / "as-built.toml")
    assert name == "default, as built"
    nominal = clavel.preset("default")
    deg = rf.deg_to_rad
    limits = JointLimits(actuator=[(deg(-80), deg(95)), (deg("-78.5"), deg(95)), (deg(-80), deg(95))],
                         elbow_cone=deg(60), platform_cone=deg(60))
    built = nominal.as_built(forearm=[0.80035, None, None], upper_arm=[None, 0.2998, None],
                             zero_offset=[deg("0.42"), None, None],
                             shoulder_offset=[None, (0.0003, -0.00015, 0.0002), None],
                             axis_tilt=[None, (deg("0.12"), deg("-0.05")), None], limits=limits)
    # Leg 3 turned about z: the paper's leg at 240.15 degrees, then its platform joint offset.
    leg3 = Leg.ideal(0.2, 0.05, 0.3, 0.7996, deg("240.15")).deviated(platform_joint_offset=(0.0001, 0.00025, -5e-05))
    built = clavel.Delta.from_legs([built.legs[0], built.legs[1], leg3], nominal=nominal, limits=limits)
    assert _robot_bits(robot) == _robot_bits(built)
    assert robot == built and robot.nominal == nominal and robot.limits == limits
    assert robot.legs[1].upper_arm == 0.2998 and robot.legs[2].forearm == 0.7996
    p = np.array([[0.0, 0.0, -0.7], [0.05, -0.02, -0.75], [0.1, 0.08, -0.85], [-0.12, 0.05, -0.8]])
    theta, status = robot.ik(p, return_status=True)
    assert (status == 0).all()
    np.testing.assert_array_equal(theta, built.ik(p))
    # The as-built robot is not the nominal one: its angles differ by about the build errors.
    assert 1e-4 < np.abs(theta - nominal.ik(p)).max() < 0.05
    # The limits are there: the nominal reaches a pose beyond leg 1's elbow cone.
    assert nominal.ik([0.0, 0.0, -0.5], return_status=True)[1] == 0
    with pytest.raises(clavel.JointLimitError) as info:
        robot.ik([0.0, 0.0, -0.5])
    assert info.value.leg == 1 and "elbow" in str(info.value)


def test_the_example_as_built_file_round_trips():
    robot, name, *_ = rf.load_robot_file(EXAMPLES / "as-built.toml")
    for units in UNITS:
        back, back_name, *_ = rf.loads_robot_file(rf.dumps_robot(robot, units, name))
        assert _robot_bits(back) == _robot_bits(robot) and back == robot
        assert back.nominal == robot.nominal and back.limits == robot.limits and back_name == name


def test_a_file_without_legs_is_the_ideal_robot_and_an_empty_legs_table_the_robot_as_built():
    assert rf.loads_robot(GOOD).is_ideal
    robot = rf.loads_robot(GOOD + "[legs]\n")
    assert not robot.is_ideal and robot.nominal == NOMINAL
    assert _robot_bits(robot) == _robot_bits(NOMINAL)
    text = rf.dumps_robot(robot)
    assert "\n[legs]" in text and "[legs." not in text
    assert not rf.loads_robot(text).is_ideal


@pytest.mark.parametrize("key, value, argument", [
    ("upper_arm", "301.5", dict(upper_arm=0.3015)),
    ("forearm", "799", dict(forearm=0.799)),
    ("zero_offset", "-0.25", dict(zero_offset=rf.deg_to_rad("-0.25"))),
    ("shoulder_offset", "[0.5, -1, 2]", dict(shoulder_offset=(0.0005, -0.001, 0.002))),
    ("platform_joint_offset", "[-0.3, 0, 0.125]", dict(platform_joint_offset=(-0.0003, 0.0, 0.000125))),
    ("axis_tilt", "[0.5, -0.75]", dict(axis_tilt=(rf.deg_to_rad("0.5"), rf.deg_to_rad("-0.75")))),
])
def test_each_build_error_is_delta_as_built(key, value, argument):
    text = GOOD + f"[legs.3]\n{key} = {value}\n"
    robot = rf.loads_robot(text)
    per_leg = {k: [None, None, v] for k, v in argument.items()}
    built = NOMINAL.as_built(**per_leg)
    assert robot == built
    # Bit for bit, legs 1 and 2 are the nominal ones, and leg 3 is as_built's for a build error,
    # the paper's leg of that length for a length (as_built passes every leg through
    # Leg.deviated, which may turn a 0.0 into -0.0).
    assert _robot_bits(robot)[:2] == _robot_bits(NOMINAL)[:2]
    if key in ("upper_arm", "forearm"):
        values = dict(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8) | argument
        assert _leg_bits(robot.legs[2]) == _leg_bits(Leg.ideal(*values.values(), NOMINAL.leg_angles[2]))
    else:
        assert _leg_bits(robot.legs[2]) == _leg_bits(built.legs[2])
    # ... and the robot's angles are not the nominal's (the value reached the kinematics).
    p = [0.03, 0.04, -0.8]
    np.testing.assert_array_equal(robot.ik(p), built.ik(p))
    assert abs(robot.ik(p)[2] - NOMINAL.ik(p)[2]) > 1e-6
    # leg_differences reads the file's own value back.
    (difference,) = rf.leg_differences(robot)
    assert (difference.leg, difference.field) == (3, key)
    np.testing.assert_allclose(difference.value, next(iter(argument.values())), rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("key, value, expected", [
    ("base_radius", "201", 0.201), ("platform_radius", "49.5", 0.0495), ("leg_angle", "121.5", rf.deg_to_rad("121.5")),
])
def test_per_leg_nominal_fields_are_the_papers_leg_of_those_values(key, value, expected):
    robot = rf.loads_robot(GOOD + f"[legs.2]\n{key} = {value}\n")
    values = dict(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8, leg_angle=NOMINAL.leg_angles[1])
    values[key] = expected
    assert _leg_bits(robot.legs[1]) == _leg_bits(Leg.ideal(*values.values()))
    (difference,) = rf.leg_differences(robot)
    assert (difference.leg, difference.field, difference.value) == (2, key, pytest.approx(expected, rel=1e-12))


def test_explicit_vectors_replace_the_rest():
    text = GOOD + """[legs.1]
forearm = 805
zero_offset = 1
shoulder = [201, 1.5, -0.5]
axis = [0, -2, 0]
platform_joint = [50, 0, 0.25]
"""
    leg = rf.loads_robot(text).legs[0]
    assert leg.shoulder == (0.201, 0.0015, -0.0005) and leg.axis == (0.0, -2.0, 0.0)
    assert leg.platform_joint == (0.05, 0.0, 0.00025) and leg.forearm == 0.805
    # The zero direction is the nominal leg's turned by the zero offset.
    assert leg.zero_direction == NOMINAL.legs[0].deviated(zero_offset=rf.deg_to_rad(1)).zero_direction


def test_a_leg_angle_with_build_errors_in_that_legs_frame():
    text = GOOD + "[legs.3]\nleg_angle = 241\naxis_tilt = [0, 1]\nshoulder_offset = [0, 0, 3]\n"
    robot = rf.loads_robot(text)
    expected = Leg.ideal(0.2, 0.05, 0.3, 0.8, rf.deg_to_rad(241)).deviated(
        axis_tilt=(0.0, rf.deg_to_rad(1)), shoulder_offset=(0.0, 0.0, 0.003))
    assert _leg_bits(robot.legs[2]) == _leg_bits(expected)
    read = [(d.field, rf.quantity_text(d.value, d.unit, "mm")) for d in rf.leg_differences(robot)]
    assert read == [("leg_angle", "241 deg"), ("shoulder_offset", "[0, 0, 3] mm"), ("axis_tilt", "[0, 1] deg")]


def test_per_leg_sections_in_metres_and_radians_are_the_same_robot():
    mm = GOOD + "[legs.2]\nforearm = 801.2\nshoulder_offset = [0.4, -0.2, 0.1]\naxis_tilt = [0.5, -0.25]\n"
    m = ('units = { length = "m", angle = "rad" }\n[geometry]\nbase_radius = 0.2\nplatform_radius = 0.05\n'
         "upper_arm = 0.3\nforearm = 0.8\n"
         f"[legs.2]\nforearm = 0.8012\nshoulder_offset = [0.0004, -0.0002, 0.0001]\n"
         f"axis_tilt = [{rf.deg_to_rad('0.5')!r}, {rf.deg_to_rad('-0.25')!r}]\n")
    assert _robot_bits(rf.loads_robot(mm)) == _robot_bits(rf.loads_robot(m))


def test_inline_and_dotted_leg_tables():
    sections = GOOD + "[legs.2]\nforearm = 801.2\n[limits.3]\nelbow_cone = 30\n"
    dotted = GOOD + "legs.2.forearm = 801.2\nlimits.3.elbow_cone = 30\n"  # dotted keys of [geometry]? no:
    dotted = GOOD.replace("[geometry]", "legs.2.forearm = 801.2\nlimits.3.elbow_cone = 30\n[geometry]")
    inline = GOOD.replace("[geometry]", "legs = { 2 = { forearm = 801.2 } }\nlimits = { 3 = { elbow_cone = 30 } }\n"
                                        "[geometry]")
    robots = [rf.loads_robot(t) for t in (sections, dotted, inline)]
    assert robots[0] == robots[1] == robots[2] and robots[0].legs[1].forearm == 0.8012


# -- joint limits ----------------------------------------------------------------------------------------------------
def test_limits_for_every_leg_and_per_leg():
    text = GOOD + """[limits]
actuator_range = [-40, 95]
elbow_cone = 35
elbow_axis = [0, 0.5, -1]
[limits.2]
actuator_range = [-38.5, 95]
platform_cone = 40
platform_axis = [0, 0.1, 1]
"""
    robot = rf.loads_robot(text)
    assert robot.is_ideal  # limits alone do not make a robot as built
    deg = rf.deg_to_rad
    default_platform_axis = JointLimits().platform_axis[0]
    assert robot.limits == JointLimits(
        actuator=[(deg(-40), deg(95)), (deg("-38.5"), deg(95)), (deg(-40), deg(95))],
        elbow_cone=deg(35), platform_cone=(None, deg(40), None), elbow_axis=(0.0, 0.5, -1.0),
        platform_axis=[default_platform_axis, (0.0, 0.1, 1.0), default_platform_axis])
    assert robot.limits.platform_cone == (math.pi, deg(40), math.pi)  # legs without it: no limit


def test_an_actuator_range_may_be_unbounded_and_a_leg_without_one_has_none():
    robot = rf.loads_robot(GOOD + "[limits.1]\nactuator_range = [-inf, 95]\n")
    assert robot.limits.actuator == ((-math.inf, rf.deg_to_rad(95)), (-math.inf, math.inf), (-math.inf, math.inf))
    assert rf.loads_robot(rf.dumps_robot(robot)) == robot


def test_limits_reach_the_kinematics():
    p = [0.0, 0.0, -0.9]
    theta = NOMINAL.ik(p)
    lo = rf.rad_to_deg_text(float(theta[1]) + 0.01)  # leg 2's lower stop just above its angle there
    robot = rf.loads_robot(GOOD + f"[limits.2]\nactuator_range = [{lo}, 95]\n")
    with pytest.raises(clavel.JointLimitError) as info:
        robot.ik(p)
    assert info.value.leg == 2
    np.testing.assert_array_equal(robot.ik([0.0, 0.0, -0.7]), NOMINAL.ik([0.0, 0.0, -0.7]))


def test_dump_writes_shared_limits_once_and_the_others_per_leg():
    deg = rf.deg_to_rad
    limits = JointLimits(actuator=[(deg(-40), deg(95)), (deg("-38.5"), deg(95)), (deg(-40), deg(95))],
                         elbow_cone=deg(35))
    text = rf.dumps_robot(NOMINAL.with_limits(limits), ("mm", "deg"))
    assert "[limits]\nactuator_range = [-40.0, 95.0]" in text and "elbow_cone = 35.0" in text
    assert "[limits.2]\nactuator_range = [-38.5, 95.0]\n" in text
    assert "[limits.1]" not in text and "[limits.3]" not in text
    assert rf.loads_robot(text).limits == limits


def test_dump_comments_read_a_leg_as_its_build_errors():
    text = rf.dumps_robot(rf.loads_robot(LEGGY), ("mm", "deg"))
    assert "[legs.2]\n# forearm 801.2 mm; zero_offset 0.35 deg\nforearm = 801.2\n" in text
    assert "[legs.1]" not in text and "[legs.3]" not in text


# -- leg_deviations is Leg.deviated's inverse -------------------------------------------------------------------
def test_leg_deviations_inverts_leg_deviated():
    rng = np.random.default_rng(11)
    for _ in range(200):
        reference = Leg.ideal(*rng.uniform(0.05, 0.5, 4), rng.uniform(-7, 7))
        errors = dict(zero_offset=rng.uniform(-0.5, 0.5), shoulder_offset=tuple(rng.uniform(-0.01, 0.01, 3)),
                      platform_joint_offset=tuple(rng.uniform(-0.01, 0.01, 3)),
                      axis_tilt=tuple(rng.uniform(-0.5, 0.5, 2)), upper_arm=rng.uniform(0.1, 1),
                      forearm=rng.uniform(0.1, 1))
        found = rf.leg_deviations(reference.deviated(**errors), reference)
        for key, value in errors.items():
            np.testing.assert_allclose(found[key], value, rtol=0, atol=1e-14, err_msg=key)


# -- round trips of random robots as built, with limits, bit for bit -----------------------------------------
_SMALL = st.floats(min_value=-0.05, max_value=0.05)


@st.composite
def _as_built_robots(draw) -> clavel.Delta:
    scale = draw(st.floats(min_value=1e-6, max_value=1e6))
    R, r, a, b = (scale * draw(st.floats(min_value=0.1, max_value=3.0)) for _ in range(4))
    start = draw(st.floats(min_value=-10.0, max_value=10.0))
    legs = (start, start + draw(st.floats(min_value=1.5, max_value=2.5)),
            start + draw(st.floats(min_value=3.5, max_value=4.5)))
    try:
        nominal = clavel.Delta(R, r, a, b, legs)
    except GeometryError:
        assume(False)

    def per_leg(width: int, size: float):
        if width == 0:
            return [draw(st.none() | _SMALL.map(lambda x: size * x)) for _ in range(3)]
        return [draw(st.none() | st.tuples(*[_SMALL.map(lambda x: size * x)] * width)) for _ in range(3)]

    def length(x):
        return None if x is None else x + (a if draw(st.booleans()) else b)

    limits = None
    if draw(st.booleans()):
        lo = [draw(st.floats(min_value=-3.0, max_value=0.0)) for _ in range(3)]
        hi = [draw(st.floats(min_value=0.1, max_value=3.0)) for _ in range(3)]
        same = draw(st.booleans())
        limits = JointLimits(actuator=(lo[0], hi[0]) if same else list(zip(lo, hi)),
                             elbow_cone=draw(st.none() | st.floats(min_value=0.1, max_value=3.2)),
                             platform_cone=draw(st.none() | st.lists(st.floats(min_value=0.1, max_value=3.0),
                                                                    min_size=3, max_size=3)),
                             elbow_axis=draw(st.none() | st.tuples(*[st.floats(min_value=-1, max_value=1)] * 3)))
    try:
        return nominal.as_built(upper_arm=[length(x) for x in per_leg(0, a)],
                                forearm=[None if x is None else b + x for x in per_leg(0, b)],
                                zero_offset=per_leg(0, 1.0), shoulder_offset=per_leg(3, R),
                                platform_joint_offset=per_leg(3, r),
                                axis_tilt=per_leg(2, 1.0), limits=limits)
    except GeometryError:
        assume(False)


@given(_as_built_robots(), st.sampled_from(UNITS))
def test_round_trip_of_random_robots_as_built_is_exact(robot, units):
    back = rf.loads_robot(rf.dumps_robot(robot, units))
    assert _robot_bits(back) == _robot_bits(robot)
    assert back == robot and back.nominal == robot.nominal and back.limits == robot.limits
    assert back.is_ideal == robot.is_ideal


_ERROR = st.floats(min_value=1e-4, max_value=0.05) | st.floats(min_value=-0.05, max_value=-1e-4)


@given(st.lists(st.fixed_dictionaries({}, optional={
    "upper_arm": _ERROR, "forearm": _ERROR, "zero_offset": _ERROR, "shoulder_offset": st.tuples(_ERROR, _ERROR, _ERROR),
    "platform_joint_offset": st.tuples(_ERROR, _ERROR, _ERROR), "axis_tilt": st.tuples(_ERROR, _ERROR)}),
    min_size=3, max_size=3))
def test_leg_differences_describe_the_leg(errors):
    # What leg_differences reads, applied to the paper's leg, gives the leg back.
    per_leg = {}
    for key in ("upper_arm", "forearm", "zero_offset", "shoulder_offset", "platform_joint_offset", "axis_tilt"):
        scale = {"upper_arm": 0.3, "forearm": 0.8, "shoulder_offset": 0.2, "platform_joint_offset": 0.05}.get(key, 1.0)
        base = {"upper_arm": 0.3, "forearm": 0.8}.get(key, 0.0)
        per_leg[key] = [None if key not in e else base + scale * e[key] if np.ndim(e[key]) == 0
                        else tuple(scale * x for x in e[key]) for e in errors]
    robot = NOMINAL.as_built(**per_leg)
    found = rf.leg_differences(robot)
    assert all(d.field in rf.LEG_FIELDS and 1 <= d.leg <= 3 for d in found)
    for i, leg in enumerate(robot.legs):
        values = dict(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8,
                      leg_angle=NOMINAL.leg_angles[i])
        mine = {d.field: d.value for d in found if d.leg == i + 1}
        values.update({k: v for k, v in mine.items() if k in values})
        rebuilt = Leg.ideal(*values.values()).deviated(**{k: v for k, v in mine.items() if k not in values})
        for key in LEG_FIELDS:
            np.testing.assert_allclose(getattr(rebuilt, key), getattr(leg, key), rtol=0, atol=1e-13, err_msg=key)
        # A leg given no error reads as none.
        assert bool(mine) == any(per_leg[k][i] is not None for k in per_leg)
