"""FluidNC's two generations of parallel_delta (clavel.firmware.fluidnc): FluidNC 3 (up to v3.9.9:
max_z_mm, soft_limits, homing_mpos_radians; motors in radians) and FluidNC 4 (the change of
2025-10-20: up_degrees; motors in degrees; the homed offset), read, written and used as FluidNC 4
runs them.

FluidNC 4's own inverse kinematics is written here from its ParallelDelta.cpp (delta_calcAngleYZ:
tan 30 = 1/sqrt 3, the angle by atan2 in degrees, refused unless it is above up_degrees - 1), in
double precision, and its set_homed_mpos from its motors_to_cartesian (the tutorial code's
forward, tests/test_cli_units.py), independently of clavel's conventions.
"""

from __future__ import annotations

import math
import sys
import warnings
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import clavel
from clavel import cli
from clavel import firmware as fw
from clavel.firmware import fluidnc
from clavel.robotfile import deg_to_rad, load_robot_file

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from test_cli_units import tutorial_forward  # noqa: E402

EXAMPLES = Path(__file__).resolve().parent.parent.parent / "examples"
V4 = EXAMPLES / "fluidnc-config.yaml"
V3 = EXAMPLES / "fluidnc3-config.yaml"
F, E, RF, RE = 179.437, 86.603, 70.0, 133.5  # the examples' robot (FluidNC's defaults)


def run(argv, capsys):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# -- FluidNC 4's own code, from ParallelDelta.cpp -------------------------------------------------
def fluidnc4_angle_yz(f, e, rf, re_, x0, y0, z0, up_degrees):
    """delta_calcAngleYZ: (accepted, theta in degrees)."""
    tan30 = 1.0 / math.sqrt(3.0)
    y1 = -0.5 * tan30 * f
    y0 -= 0.5 * tan30 * e
    a = (x0 * x0 + y0 * y0 + z0 * z0 + rf * rf - re_ * re_ - y1 * y1) / (2 * z0)
    b = (y1 - y0) / z0
    d = -(a + b * y1) * (a + b * y1) + rf * (b * b * rf + rf)
    if d < 0:
        return False, math.nan
    yj = (y1 - a * b - math.sqrt(d)) / (b * b + 1)
    zj = a + b * yj
    theta = math.degrees(math.atan2(-zj, y1 - yj))
    return theta > up_degrees - 1, theta


def fluidnc4_inverse(x, y, z, up_degrees=-30.0, f=F, e=E, rf=RF, re_=RE):
    """transform_cartesian_to_motors (no homed offset): (accepted, [theta1, theta2, theta3] deg)."""
    c, s = -0.5, math.sqrt(3.0) / 2
    legs = [(x, y), (x * c + y * s, y * c - x * s), (x * c - y * s, y * c + x * s)]
    out = [fluidnc4_angle_yz(f, e, rf, re_, u, v, z, up_degrees) for u, v in legs]
    return all(ok for ok, _ in out), [t for _, t in out]


# -- reading ----------------------------------------------------------------------------------------
def test_the_current_example_reads_as_fluidnc_4_with_its_angle_limit_and_degrees():
    cfg = fluidnc.read_fluidnc(V4)
    assert cfg.generation == "4" and cfg.found == "up_degrees at line 15"
    assert cfg.up_degrees == Decimal("-30.0") and "FluidNC 4" in cfg.said
    f = load_robot_file(V4)
    assert (f.format, f.units) == ("fluidnc", ("mm", "deg"))
    # theta1 (up positive) at most 30 deg, from -180 deg (FluidNC's atan2 range).
    assert f.robot.limits.actuator == ((-math.pi, deg_to_rad(30)),) * 3


def test_the_older_example_reads_as_fluidnc_3_and_says_so():
    cfg = fluidnc.read_fluidnc(V3)
    assert cfg.generation == "3" and cfg.found.startswith("homing_mpos_radians at line 15")
    assert (cfg.max_z_mm, cfg.soft_limits) == (Decimal("-110.0"), True)
    with pytest.warns(fw.FirmwareWarning, match=r"FluidNC 3 .*: read as FluidNC 3's .*radians"):
        f = load_robot_file(V3)
    assert f.units == ("mm", "rad") and f.robot.limits is None
    # The same robot as the current example's, but for the limit.
    assert f.robot == load_robot_file(V4).robot.without_limits()


def test_a_file_with_both_generations_keys_is_refused_naming_them():
    text = "kinematics:\n  parallel_delta:\n    max_z_mm: -100\n    up_degrees: -20\n"
    with pytest.raises(fw.FirmwareConfigError, match=r":4: up_degrees \(line 4\) is FluidNC 4's and max_z_mm "
                                                     r"\(line 3\) FluidNC 3's"):
        fluidnc.read_fluidnc(text)


def test_a_file_of_common_keys_only_reads_as_the_current_generation():
    cfg = fluidnc.read_fluidnc("kinematics:\n  parallel_delta:\n    crank_mm: 75\n")
    assert (cfg.generation, cfg.found, cfg.up_degrees) == ("4", "", Decimal("-30.0"))
    assert "neither generation's own keys" in cfg.said


def test_up_degrees_outside_its_range_is_constrained_as_fluidnc_does():
    with pytest.warns(fw.FirmwareRangeWarning, match=r"up_degrees from -90 to 0 deg; 10 deg is outside it: "
                                                     r"FluidNC constrains it to 0.0 deg"):
        robot = fluidnc.from_fluidnc("kinematics:\n  parallel_delta:\n    up_degrees: 10\n")
    assert robot.limits.actuator[0] == (-math.pi, 0.0)


# -- writing ----------------------------------------------------------------------------------------
@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.decimals(min_value=-90, max_value=0, places=3))
def test_up_degrees_written_and_read_again_is_the_same_limit(up):
    robot = fluidnc.with_up_degrees(clavel.Delta(0.08, 0.02, 0.1, 0.25), up)
    text = fluidnc.to_fluidnc(robot)
    back = fluidnc.from_fluidnc(text)
    assert back == robot
    assert fluidnc.read_fluidnc(text).up_degrees == Decimal(fluidnc.up_degrees_of(robot))


def test_fluidnc_4_settings_have_no_max_z_and_fluidnc_3_settings_keep_it():
    robot = fluidnc.from_fluidnc(V3)
    with pytest.warns(clavel.DroppedParameterWarning, match="FluidNC 4's parallel_delta has no max_z_mm"):
        text4 = fluidnc.to_fluidnc(robot, max_z_mm=-100.0)
    assert "max_z_mm" not in text4 and "soft_limits" not in text4 and "up_degrees: -30.0" in text4
    assert "FluidNC's default, -30.0" in text4 and "degrees (steps_per_mm: steps per degree)" in text4
    text3 = fluidnc.to_fluidnc(robot, max_z_mm=-100.0, generation="3")
    cfg = fluidnc.read_fluidnc(text3)
    assert (cfg.generation, cfg.max_z_mm, cfg.soft_limits) == ("3", Decimal("-100.0"), True)
    assert "up_degrees" not in text3 and "radians" in text3
    with pytest.raises(clavel.InputError, match="FluidNC's generations are 3, 4"):
        fluidnc.to_fluidnc(robot, generation="5")


def test_an_actuator_range_above_what_fluidnc_takes_is_refused():
    robot = clavel.Delta(0.08, 0.02, 0.1, 0.25).with_limits(clavel.JointLimits(actuator=(-1.0, -0.1)))
    with pytest.raises(clavel.InputError, match="up_degrees from -90 to 0 deg"):
        fluidnc.to_fluidnc(robot)


# -- FluidNC 4's inverse against clavel's, and up_degrees as a joint limit ---------------------------------
def test_ik_on_the_current_example_is_fluidnc_4s_own_inverse_in_degrees_and_its_limit(capsys):
    rng = np.random.default_rng(22)
    points = np.column_stack([rng.uniform(-60, 60, 400), rng.uniform(-60, 60, 400), rng.uniform(-190, -40, 400)])
    robot = clavel.load_robot(V4).in_convention("fluidnc")
    theta, status = robot.ik(points / 1000.0, return_status=True)
    counts = {"both": 0, "slack": 0, "refused": 0}
    for p, t, s in zip(points, theta, status):
        accepted, firmware = fluidnc4_inverse(*p)
        if s == 0:
            # clavel accepts: so does FluidNC, with the same angles.
            assert accepted
            np.testing.assert_allclose(np.degrees(t), firmware, rtol=0, atol=1e-9)
            counts["both"] += 1
        elif all(math.isfinite(v) for v in firmware):
            # Reachable, refused by clavel: an arm above up_degrees, which FluidNC refuses too
            # unless within its 1 degree of slack.
            assert min(firmware) < -30.0
            assert accepted == (min(firmware) > -31.0)
            counts["slack" if accepted else "refused"] += 1
    assert counts["both"] > 100 and counts["refused"] > 5
    code, out, err = run(["ik", "--robot", V4, "--convention", "fluidnc", "--format", "csv", "10", "20", "-120"],
                         capsys)
    assert code == 0, err
    header, row = out.strip().splitlines()
    assert header.startswith("x_fluidnc_mm,y_fluidnc_mm,z_fluidnc_mm,theta1_1_fluidnc_deg")
    np.testing.assert_allclose([float(v) for v in row.split(",")[3:6]], fluidnc4_inverse(10, 20, -120)[1],
                               rtol=0, atol=1e-9)


def test_any_robot_under_the_fluidnc_convention_gets_fluidncs_default_up_degrees(capsys):
    # The desktop robot at 140 mm below its shoulders: its arms are raised about 37 deg.
    accepted, firmware = fluidnc4_inverse(0, 0, -140, -30, 346.4101615137755, 103.92304845413263, 100, 250)
    assert not accepted and min(firmware) < -31
    code, out, err = run(["ik", "--preset", "desktop", "--units", "mm", "--convention", "tutorial", "0", "0", "-140"],
                         capsys)
    assert code == 0, err
    code, out, err = run(["ik", "--preset", "desktop", "--units", "mm", "--convention", "fluidnc", "0", "0", "-140"],
                         capsys)
    assert code == 1 and "outside the actuator's range" in err


def test_the_homed_offset_is_fluidncs_set_homed_mpos():
    robot = clavel.load_robot(V4)
    for up in (-30.0, -10.0, 0.0):
        offset = fluidnc.homed_offset_mm(robot, up)
        homed = tutorial_forward(F, E, RF, RE, [up] * 3)  # motors_to_cartesian of the homed arms
        np.testing.assert_allclose(offset, -np.asarray(homed), rtol=0, atol=1e-9)
        # And FluidNC's inverse at the homed pose gives the arms back at up_degrees.
        np.testing.assert_allclose(fluidnc4_inverse(*homed, up_degrees=up)[1], [up] * 3, atol=1e-9)
    shifted = fluidnc.homed_offset_mm(robot, -30.0, (1.0, 2.0, -50.0))
    np.testing.assert_allclose(shifted - fluidnc.homed_offset_mm(robot, -30.0), [1.0, 2.0, -50.0], atol=1e-12)
    text = fluidnc.to_fluidnc(robot)
    assert f"offsets its coordinates by z {-tutorial_forward(F, E, RF, RE, [-30.0] * 3)[2]:.6f} mm" in text


def test_workspace_under_fluidnc_keeps_to_up_degrees_and_writes_it(capsys):
    code, out, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--robot", V4, "--convention", "fluidnc",
                          "--cells", "16", "--format", "json"], capsys)
    assert code == 0, err
    import json
    doc = json.loads(out)
    assert "up_degrees: -30.0" in doc["settings"] and "max_z_mm" not in doc["settings"]
    assert fluidnc.read_fluidnc(doc["settings"]).generation == "4"
    c = doc["cylinder"]
    radius, z_lo, z_hi = c["radius_mm"], c["fluidnc_z_min_mm"], c["fluidnc_z_max_mm"]
    # Every point of the cylinder FluidNC 4 accepts (its arms at or below up_degrees).
    for z in np.linspace(z_lo, z_hi, 7):
        for angle in np.linspace(0, 2 * math.pi, 12, endpoint=False):
            for rho in (0.0, radius * 0.5, radius):
                accepted, firmware = fluidnc4_inverse(rho * math.cos(angle), rho * math.sin(angle), z)
                assert accepted and min(firmware) >= -30.0 - 1e-9


def test_convert_keeps_a_configs_generation_and_takes_the_other_on_request(capsys):
    code, out, err = run(["convert", "--robot", V3, "--to", "fluidnc"], capsys)
    assert code == 0
    cfg = fluidnc.read_fluidnc(out)
    assert (cfg.generation, cfg.max_z_mm, cfg.soft_limits) == ("3", Decimal("-110.0"), True)
    code, out, err = run(["convert", "--robot", V3, "--to", "fluidnc", "--fluidnc-generation", "4"], capsys)
    assert code == 0 and "FluidNC 4's parallel_delta has no max_z_mm" in err
    assert fluidnc.read_fluidnc(out).generation == "4"
    code, out, err = run(["convert", "--robot", V4, "--to", "fluidnc"], capsys)
    assert code == 0 and err == ""
    assert fluidnc.from_fluidnc(out) == clavel.load_robot(V4)


def test_up_degrees_keeps_the_tighter_ends_of_a_robots_own_range():
    robot = clavel.Delta(0.08, 0.02, 0.1, 0.25).with_limits(clavel.JointLimits(actuator=(-1.0, 1.0)))
    assert fluidnc.with_up_degrees(robot, -30).limits.actuator == ((-1.0, deg_to_rad(30)),) * 3
    assert fluidnc.with_up_degrees(robot, -80).limits.actuator == ((-1.0, 1.0),) * 3
    above = robot.with_limits(clavel.JointLimits(actuator=(0.6, 1.0)))  # 34 to 57 deg up
    with pytest.raises(clavel.InputError, match="lies above FluidNC's up_degrees -30 deg"):
        fluidnc.with_up_degrees(above, -30)
    # Only a robot not read from a FluidNC config gets the default under --convention fluidnc.
    assert fw.convention_robot(robot, "fluidnc").limits.actuator[0][1] == deg_to_rad(30)
    own = fluidnc.from_fluidnc("kinematics:\n  parallel_delta:\n    up_degrees: -60\n")
    assert fw.convention_robot(own, "fluidnc", "fluidnc") is own
    assert fw.convention_robot(robot, "tutorial") is robot
