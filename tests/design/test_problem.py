"""The design problem file: the worked examples read, and bad files end in errors naming the file,
the line and the key."""

from __future__ import annotations

import math
import pathlib

import pytest

from clavel.design import ProblemFileError, load_problem, loads_problem

ROOT = pathlib.Path(__file__).resolve().parents[2]

GOOD = """\
name = "cell"
units = { length = "mm", angle = "deg" }

[region]
shape = "cylinder"
radius = 150.0
height = 100.0
z_top = -650.0

[variables]
base_radius = [100.0, 250.0]
platform_radius = 50.0
upper_arm = [200.0, 400.0]
forearm = [500.0, 1000.0]

[limits]
actuator = [-60.0, 90.0]

[objectives]
list = ["gci", "size"]
"""


def test_examples_read() -> None:
    cell = load_problem(ROOT / "examples" / "design-pick-place.toml")
    assert cell.region.shape == "cylinder" and cell.region.radius == pytest.approx(0.15)
    assert cell.region.z_max == pytest.approx(-0.65) and cell.region.z_min == pytest.approx(-0.75)
    assert cell.motion is not None and cell.motion.payload == 2.0 and cell.motion.rate == 120
    printer = load_problem(ROOT / "examples" / "design-printer.toml")
    assert printer.region.z_min == pytest.approx(-0.45) and printer.region.z_max == pytest.approx(-0.2)
    assert printer.search.method == "cmaes" and printer.objectives == ("footprint",)


def test_units_and_fixed_values() -> None:
    p = loads_problem(GOOD)
    assert [v.fixed for v in p.variables] == [False, True, False, False]
    assert p.variables[1].lo == pytest.approx(0.05)
    assert p.actuator == pytest.approx((-math.pi / 3, math.pi / 2))
    assert list(p.free) == [0, 2, 3]
    metres = {'length = "mm"': 'length = "m"', "radius = 150.0": "radius = 0.15", "height = 100.0": "height = 0.1",
              "z_top = -650.0": "z_top = -0.65", "[100.0, 250.0]": "[0.1, 0.25]", "= 50.0": "= 0.05",
              "[200.0, 400.0]": "[0.2, 0.4]", "[500.0, 1000.0]": "[0.5, 1.0]"}
    text = GOOD
    for old, new in metres.items():
        assert old in text
        text = text.replace(old, new)
    m = loads_problem(text)
    assert m.region.radius == pytest.approx(p.region.radius) and m.region.z_min == pytest.approx(p.region.z_min)
    assert [v.lo for v in m.variables] == pytest.approx([v.lo for v in p.variables])
    assert [v.hi for v in m.variables] == pytest.approx([v.hi for v in p.variables])


@pytest.mark.parametrize("old, new, line, key, words", [
    ('shape = "cylinder"', 'shape = "sphere"', 5, "region.shape", "must be one of"),
    ("radius = 150.0", "radius = -1.0", 6, "region.radius", "> 0"),
    ("z_top = -650.0", "z_top = 10.0", 8, "region.z_top", "below the base plane"),
    ("forearm = [500.0, 1000.0]", "forearm = [1000.0, 500.0]", 14, "variables.forearm", "above the upper bound"),
    ('list = ["gci", "size"]', 'list = ["gci", "speed"]', 20, "objectives.list", "unknown objective 'speed'"),
    ("actuator = [-60.0, 90.0]", "actuator = [-60.0]", 17, "limits.actuator", "two numbers"),
    ("upper_arm = [200.0, 400.0]", "upper_arm = [200.0, 400.0]\nlength = 3", 14, "variables.length", "unknown key"),
    ('list = ["gci", "size"]', 'list = ["peak_torque"]', 20, "objectives.list", "needs a [motion] table"),
    ("radius = 150.0", "radius = 150.0\nz_bed = -3.0", 7, "region.z_bed", "not a key of a cylinder"),
])
def test_errors_name_the_line_and_key(old: str, new: str, line: int, key: str, words: str) -> None:
    assert old in GOOD
    with pytest.raises(ProblemFileError) as e:
        loads_problem(GOOD.replace(old, new), "job.toml")
    assert e.value.line == line and e.value.field == key and words in e.value.detail
    assert str(e.value).startswith(f"job.toml:{line}: {key}: ")


def test_missing_tables_and_syntax() -> None:
    with pytest.raises(ProblemFileError, match="missing table \\[objectives\\]"):
        loads_problem(GOOD.split("[objectives]")[0])
    with pytest.raises(ProblemFileError) as e:
        loads_problem(GOOD.replace("radius = 150.0", "radius = = 1"), "job.toml")
    assert e.value.line == 6 and "not valid TOML" in str(e.value)
    with pytest.raises(ProblemFileError, match="missing forearm"):
        loads_problem(GOOD.replace("forearm = [500.0, 1000.0]\n", ""))
    with pytest.raises(ProblemFileError, match="cmaes optimises one objective"):
        loads_problem(GOOD + '\n[search]\nmethod = "cmaes"\n')
