"""FluidNC's parallel_delta and grblHAL's delta (clavel.firmware.fluidnc and clavel.firmware.grblhal,
``--convention fluidnc`` and ``grblhal``): each firmware's own kinematics, written here from its
source (FluidNC's Kinematics/ParallelDelta.cpp, grblHAL's kinematics/delta.c) in double precision,
against clavel's through the convention; its settings read and written exactly; its errors; the
command line.
"""

from __future__ import annotations

import math
import re
import warnings
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import clavel
import clavel.analysis
from clavel import cli
from clavel import conventions as cv
from clavel import firmware as fw
from clavel.firmware._shared import side_to_radius
from clavel.robotfile import deg_to_rad, file_format, load_robot_file

from test_cli_units import tutorial_forward

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FLUIDNC_YAML = (EXAMPLES / "fluidnc-config.yaml").read_text(encoding="utf-8")
GRBLHAL_TXT = (EXAMPLES / "grblhal-settings.txt").read_text(encoding="utf-8")
TAN30 = 1.0 / math.sqrt(3.0)


# -- FluidNC's transforms, from ParallelDelta.cpp (radians, mm) -------------------------------------
# Its motors_to_cartesian is the tutorial code's delta_calcForward line for line, with the angles in
# radians (test_cli_units.tutorial_forward); its delta_calcAngleYZ returns radians:
# atan(-zj / (y1 - yj)) + (pi when yj > y1), and writes tan 30 as 0.57735, as the tutorial's code.
def fluidnc_angle_yz(f, e, rf, re_, x0, y0, z0, tan30=0.57735):
    y1 = -0.5 * tan30 * f
    y0 = y0 - 0.5 * tan30 * e
    a = (x0 * x0 + y0 * y0 + z0 * z0 + rf * rf - re_ * re_ - y1 * y1) / (2 * z0)
    b = (y1 - y0) / z0
    d = -(a + b * y1) * (a + b * y1) + rf * (b * b * rf + rf)
    if d < 0:
        return None
    yj = (y1 - a * b - math.sqrt(d)) / (b * b + 1)
    zj = a + b * yj
    return math.atan(-zj / (y1 - yj)) + (math.pi if yj > y1 else 0.0)


def fluidnc_inverse(f, e, rf, re_, x, y, z, tan30=0.57735):
    c, s = -0.5, math.sqrt(3.0) / 2
    return [fluidnc_angle_yz(f, e, rf, re_, x, y, z, tan30),
            fluidnc_angle_yz(f, e, rf, re_, x * c + y * s, y * c - x * s, z, tan30),
            fluidnc_angle_yz(f, e, rf, re_, x * c - y * s, y * c + x * s, z, tan30)]


def fluidnc_forward(f, e, rf, re_, motors):
    return np.array(tutorial_forward(f, e, rf, re_, np.degrees(motors)))


# -- grblHAL's, from kinematics/delta.c: its settings and the constants it derives from them --------
class GrblHALMachine:
    def __init__(self, forearm, bicep, base, effector):
        self.rf, self.re = bicep, forearm
        self.t = (base - effector) * TAN30 / 2  # machine.t: TAN30_2 is tan 30 / 2
        self.y1 = -0.5 * TAN30 * base
        self.fe = 0.5 * TAN30 * effector

    def angle_yz(self, x0, y0, z0):
        y0 -= self.fe
        a = (x0 * x0 + y0 * y0 + z0 * z0 + self.rf ** 2 - self.re ** 2 - self.y1 ** 2) / (2.0 * z0)
        b = (self.y1 - y0) / z0
        d = -(a + b * self.y1) ** 2 + self.rf * (b * b * self.rf + self.rf)
        yj = (self.y1 - a * b - math.sqrt(d)) / (b * b + 1)
        zj = a + b * yj
        return math.atan(-zj / (self.y1 - yj)) + (math.pi if yj > self.y1 else 0.0)

    def inverse(self, x, y, z):
        cos120, sin120 = -0.5, math.sqrt(3.0) / 2
        return [self.angle_yz(x, y, z), self.angle_yz(x * cos120 + y * sin120, y * cos120 - x * sin120, z),
                self.angle_yz(x * cos120 - y * sin120, y * cos120 + x * sin120, z)]

    def forward(self, position):
        ys = [-(self.t + self.rf * math.cos(position[0]))] + [(self.t + self.rf * math.cos(q)) * 0.5
                                                              for q in position[1:]]
        xs = [0.0, ys[1] * math.sqrt(3.0), -ys[2] * math.sqrt(3.0)]
        zs = [-self.rf * math.sin(q) for q in position]
        (_, x2, x3), (y1, y2, y3), (z1, z2, z3) = xs, ys, zs
        dnm = (y2 - y1) * x3 - (y3 - y1) * x2
        w1, w2, w3 = (x * x + y * y + z * z for x, y, z in zip(xs, ys, zs))
        a1 = (z2 - z1) * (y3 - y1) - (z3 - z1) * (y2 - y1)
        b1 = -((w2 - w1) * (y3 - y1) - (w3 - w1) * (y2 - y1)) / 2.0
        a2 = -(z2 - z1) * x3 + (z3 - z1) * x2
        b2 = ((w2 - w1) * x3 - (w3 - w1) * x2) / 2.0
        a = a1 * a1 + a2 * a2 + dnm * dnm
        b = 2.0 * (a1 * b1 + a2 * (b2 - y1 * dnm) - z1 * dnm * dnm)
        c = (b2 - y1 * dnm) * (b2 - y1 * dnm) + b1 * b1 + dnm * dnm * (z1 * z1 - self.re ** 2)
        z = -0.5 * (b + math.sqrt(b * b - 4.0 * a * c)) / a
        return np.array([(a1 * z + b1) / dnm, (a2 * z + b2) / dnm, z])


def run(argv, capsys):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# -- each firmware's own kinematics -------------------------------------------------------------------
def test_fluidncs_own_kinematics_through_its_convention():
    # FluidNC 3's code (0.57735; FluidNC 4's: tests/firmware/test_fluidnc_generations.py).
    with pytest.warns(fw.FirmwareWarning):
        robot = clavel.load_robot(EXAMPLES / "fluidnc3-config.yaml")
    conv = cv.convention("fluidnc")
    f, e, rf, re_ = 179.437, 86.603, 70.0, 133.5
    rng = np.random.default_rng(11)
    checked = 0
    worst = 0.0
    for motors in rng.uniform(-0.3, 1.2, size=(400, 3)):
        E0 = fluidnc_forward(f, e, rf, re_, motors)
        exact = fluidnc_inverse(f, e, rf, re_, *E0, tan30=TAN30)
        if None in exact or not np.allclose(exact, motors, atol=1e-9):
            continue  # an elbow the firmware's own inverse does not take back
        p = robot.fk(conv.angles_to_theta1(motors))
        np.testing.assert_allclose(conv.p_to_position(p) * 1000, E0, rtol=0, atol=1e-9)
        angles = conv.theta1_to_angles(robot.ik(conv.position_to_p(E0 / 1000)))
        # With tan 30 exact, FluidNC's inverse is clavel's to rounding; with its 0.57735 (a relative
        # error of 4.6e-7 in the joints' offsets) it differs by a few 1e-7 rad (docs/CONVENTIONS.md).
        np.testing.assert_allclose(angles, exact, rtol=0, atol=1e-12)
        firmware = fluidnc_inverse(f, e, rf, re_, *E0)
        np.testing.assert_allclose(angles, firmware, rtol=0, atol=5e-7)
        worst = max(worst, float(np.max(np.abs(np.subtract(angles, firmware)))))
        checked += 1
    assert checked >= 300 and worst > 1e-8  # the constant's effect is there, and bounded


def test_grblhals_own_kinematics_through_its_convention():
    # The example's actuator range is grblHAL's own travel check ($646 -30 deg to $648 80 deg).
    robot = clavel.load_robot(EXAMPLES / "grblhal-settings.txt")
    assert robot.limits.actuator[0] == pytest.approx((math.radians(-80.0), math.radians(30.0)), rel=1e-15)
    machine = GrblHALMachine(forearm=300.0, bicep=100.0, base=75.0, effector=24.0)
    conv = cv.convention("grblhal")
    rng = np.random.default_rng(12)
    for position in np.radians(rng.uniform(-29.0, 79.0, size=(300, 3))):
        mpos = machine.forward(position)
        p = robot.fk(conv.angles_to_theta1(position))
        np.testing.assert_allclose(conv.p_to_position(p) * 1000, mpos, rtol=0, atol=1e-9)
        angles = conv.theta1_to_angles(robot.ik(conv.position_to_p(mpos / 1000)))
        np.testing.assert_allclose(angles, machine.inverse(*mpos), rtol=0, atol=1e-12)
        np.testing.assert_allclose(angles, position, rtol=0, atol=1e-9)


def test_beyond_grblhals_travel_check_clavel_says_which_leg():
    robot = clavel.load_robot(EXAMPLES / "grblhal-settings.txt")
    conv = cv.convention("grblhal")
    with pytest.raises(clavel.errors.JointLimitError, match="leg 2: actuated angle theta1_2 outside the actuator"):
        robot.fk(conv.angles_to_theta1(np.radians([10.0, 85.0, 10.0])))


# -- settings written and read exactly ---------------------------------------------------------------
def buildable(R, r, a, b):
    """The robot, or the example rejected when it cannot be assembled anywhere."""
    try:
        return clavel.Delta(base_radius=R, platform_radius=r, upper_arm=a, forearm=b)
    except clavel.GeometryError:
        assume(False)


lengths = st.floats(min_value=1e-3, max_value=2.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(lengths, lengths, lengths, lengths)
def test_a_robot_written_and_read_again_is_the_same_bit_for_bit(R, r, a, b):
    back = fw.grblhal.from_grblhal(fw.grblhal.to_grblhal(buildable(R, r, a, b)))
    assert (back.base_radius, back.platform_radius, back.upper_arm, back.forearm) == (R, r, a, b)


# The radii and lengths FluidNC's ranges take (sides 20-500 mm, crank 50-500 mm, linkage 20-500 mm).
fluidnc_radii = st.floats(min_value=20.0 / 3464.0, max_value=500.0 / 3465.0)
fluidnc_cranks = st.floats(min_value=0.05, max_value=0.5)
fluidnc_links = st.floats(min_value=0.02, max_value=0.5)


@settings(max_examples=300, deadline=None)
@given(fluidnc_radii, fluidnc_radii, fluidnc_cranks, fluidnc_links)
def test_a_robot_written_for_fluidnc_and_read_again_is_the_same_bit_for_bit(R, r, a, b):
    back = fw.fluidnc.from_fluidnc(fw.fluidnc.to_fluidnc(buildable(R, r, a, b)))
    assert (back.base_radius, back.platform_radius, back.upper_arm, back.forearm) == (R, r, a, b)


decimals = st.decimals(min_value=Decimal("20.001"), max_value=Decimal("499.999"), places=3)
cranks = st.decimals(min_value=Decimal("50.001"), max_value=Decimal("499.999"), places=3)


@settings(max_examples=200, deadline=None)
@given(decimals, decimals, cranks, decimals)
def test_a_files_decimals_come_back_as_written(f, e, rf, re_):
    buildable(float(f) / 3464.1, float(e) / 3464.1, float(rf) / 1000, float(re_) / 1000)
    text = (f"kinematics:\n  parallel_delta:\n    crank_mm: {rf}\n    base_triangle_mm: {f}\n"
            f"    linkage_mm: {re_}\n    end_effector_triangle_mm: {e}\n")
    again = fw.fluidnc.read_fluidnc(fw.fluidnc.to_fluidnc(fw.fluidnc.from_fluidnc(text)))
    assert (again.base_triangle_mm, again.end_effector_triangle_mm, again.crank_mm, again.linkage_mm) \
        == (f, e, rf, re_)
    settings_text = f"$641={re_}\n$642={rf}\n$643={f}\n$644={e}\n"
    back = fw.grblhal.read_grblhal(fw.grblhal.to_grblhal(fw.grblhal.from_grblhal(settings_text))).settings
    assert [back[k] for k in (641, 642, 643, 644)] == [re_, rf, f, e]


def test_the_examples_read_as_their_firmwares_and_keep_their_settings():
    assert file_format(FLUIDNC_YAML) == "fluidnc"
    assert file_format(GRBLHAL_TXT) == "grblhal"
    assert file_format((EXAMPLES / "klipper-printer.cfg").read_text()) == "klipper"
    assert file_format((EXAMPLES / "default.toml").read_text()) == "toml"
    fl = load_robot_file(EXAMPLES / "fluidnc-config.yaml")
    assert (fl.format, fl.units, fl.shoulder_height) == ("fluidnc", ("mm", "deg"), None)  # FluidNC 4: degrees
    cfg = fw.fluidnc.read_fluidnc(FLUIDNC_YAML)
    assert (cfg.generation, cfg.up_degrees) == ("4", Decimal("-30.0"))
    with pytest.warns(fw.FirmwareWarning, match="FluidNC 3"):
        fl3 = load_robot_file(EXAMPLES / "fluidnc3-config.yaml")
    assert (fl3.format, fl3.units, fl3.shoulder_height) == ("fluidnc", ("mm", "rad"), None)
    cfg = fw.fluidnc.read_fluidnc(EXAMPLES / "fluidnc3-config.yaml")
    assert (cfg.max_z_mm, cfg.soft_limits) == (Decimal("-110.0"), True)
    gh = load_robot_file(EXAMPLES / "grblhal-settings.txt")
    assert (gh.format, gh.units, gh.shoulder_height) == ("grblhal", ("mm", "deg"), 0.4)
    # R = f / (2 sqrt 3): the tutorial's inradius of the base triangle.
    assert gh.robot.base_radius == pytest.approx(0.075 / (2 * math.sqrt(3)), rel=1e-15)
    assert gh.robot.upper_arm == 0.1 and gh.robot.forearm == 0.3


def test_grblhal_without_a_maximum_angle_keeps_its_home_as_the_one_bound():
    # grblHAL's travel check is from $646 up (down positive) even when $648 = 0 lets it compute the
    # maximum: theta1 <= -$646 and no lower bound; without $646 in the list, no range.
    text = "$641=300\n$642=100\n$643=75\n$644=24\n$646=-20\n$648=0\n"
    robot = fw.grblhal.from_grblhal(text)
    assert robot.limits.actuator == ((-math.inf, deg_to_rad(20)),) * 3
    written = dict(re.findall(r"^\$(\d+)=(\S+)", fw.grblhal.to_grblhal(robot), re.M))
    assert (written["646"], written["648"]) == ("-20.0", "0.0")
    assert fw.grblhal.from_grblhal("$641=300\n$642=100\n$643=75\n$644=24\n").limits is None


def test_grblhal_writes_a_common_actuator_range_and_drops_what_it_cannot_take():
    robot = clavel.preset("desktop").with_limits(clavel.JointLimits(actuator=(-1.2, 0.4)))
    text = fw.grblhal.to_grblhal(robot)
    back = fw.grblhal.from_grblhal(text)
    assert back.limits.actuator == ((-1.2, 0.4),) * 3
    per_leg = robot.with_limits(clavel.JointLimits(actuator=[(-1.2, 0.4), (-1.1, 0.4), (-1.2, 0.4)],
                                                   elbow_cone=0.6))
    with pytest.warns(cv.DroppedParameterWarning) as caught:
        text = fw.grblhal.to_grblhal(per_leg)
    assert "$646" not in text and "$648" not in text
    fields = sorted(w.message.field for w in caught)
    assert fields == ["limits.actuator_range"] * 3 + ["limits.elbow_cone"]


def test_fluidnc_drops_limits_and_leg_differences_with_a_warning_each():
    desktop = clavel.preset("desktop")
    b = desktop.forearm
    robot = desktop.as_built(forearm=[b, b + 1e-3, b])
    robot = robot.with_limits(clavel.JointLimits(actuator=(-1.2, 0.4)))
    with pytest.warns(cv.DroppedParameterWarning) as caught:
        fw.fluidnc.to_fluidnc(robot)
    assert [(w.message.leg, w.message.field) for w in caught] == [(2, "forearm"), (None, "limits.actuator_range")]
    with pytest.raises(clavel.InputError, match="fixed angles"):
        fw.fluidnc.to_fluidnc(clavel.Delta(0.2, 0.05, 0.3, 0.8, leg_angles=(0.1, 2.2, 4.2)))


def test_settings_outside_the_firmwares_range_as_each_firmware_treats_them():
    # FluidNC constrains a value to its range (NutsBolts.h, constrain_with_message) and runs that robot:
    # clavel reads the same robot and says so; writing a robot FluidNC would change is an error.
    with pytest.warns(fw.FirmwareRangeWarning) as caught:
        robot = fw.fluidnc.from_fluidnc("kinematics:\n  parallel_delta:\n    crank_mm: 40\n    base_triangle_mm: 600\n")
    assert [w.message.field for w in caught] == ["crank_mm", "base_triangle_mm"]
    assert "FluidNC constrains it to 50.0 mm, and so does clavel" in str(caught[0].message)
    assert robot.upper_arm == 0.05 and robot.base_radius == side_to_radius(Decimal(500))
    with pytest.raises(clavel.InputError, match="takes base_triangle_mm from 20 to 500 mm; 692.82 mm is outside"):
        fw.fluidnc.to_fluidnc(clavel.preset("default"))
    # grblHAL refuses to store an angle outside its range: such a list is not one grblHAL holds.
    with pytest.raises(fw.FirmwareConfigError, match=r"text:5: \$648 \(max angle\): grblHAL takes \$648 from -90 "
                                                     r"to 135 deg; 150 deg is outside it and refuses to store it"):
        fw.grblhal.read_grblhal("$641=300\n$642=100\n$643=75\n$644=24\n$648=150\n")
    wide = clavel.preset("desktop").with_limits(clavel.JointLimits(actuator=(-2.6, 0.4)))  # -149 deg: beyond $648
    with pytest.warns(fw.FirmwareRangeWarning, match="the actuator range is not written"):
        assert "$648" not in fw.grblhal.to_grblhal(wide)


def test_exporters_refuse_what_their_readers_would_refuse():
    robot = clavel.preset("desktop")
    for bad in (float("nan"), float("inf"), -5.0, 0.0):
        with pytest.raises(clavel.InputError, match="base_to_floor_mm must be a finite number > 0"):
            fw.grblhal.to_grblhal(robot, bad)
    with pytest.raises(clavel.InputError, match="max_z_mm must be a finite number"):
        fw.fluidnc.to_fluidnc(robot, max_z_mm=float("nan"), generation="3")
    with pytest.raises(clavel.InputError, match="max_z_mm from -10000 to 0 mm; 5 mm is outside"):
        fw.fluidnc.to_fluidnc(robot, max_z_mm=5.0, generation="3")
    from types import SimpleNamespace
    empty = SimpleNamespace(radius=float("nan"), z_min=float("nan"), z_max=float("nan"), half_widths=[math.nan] * 2)
    for target in ("fluidnc", "grblhal", "klipper"):
        with pytest.raises(clavel.InputError, match="no inscribed"):
            fw.workspace_settings(target, empty, 400.0, robot, empty)


def test_fluidnc_keys_match_without_case_and_grblhal_files_may_carry_a_bom(tmp_path):
    robot = fw.fluidnc.from_fluidnc("Kinematics:\n  Parallel_Delta:\n    Crank_MM: 75\n")
    assert robot.upper_arm == 0.075
    path = tmp_path / "settings.txt"
    path.write_text("\ufeff$641=300\n$642=100\n$643=75\n$644=24\n", encoding="utf-8")
    assert fw.grblhal.from_grblhal(path).forearm == 0.3
    with pytest.raises(fw.FirmwareConfigError, match="missing \\$642"):
        fw.grblhal.read_grblhal("$641=300")  # one line of settings is text, not a path


@pytest.mark.parametrize("text, message", [
    ("kinematics:\n  parallel_delta:\n    crank_mm: [70\n", r"config.yaml text:\d+: not YAML"),
    ("kinematics:\n  Cartesian:\n", r"config.yaml text:1: kinematics is Cartesian, not parallel_delta"),
    ("kinematics:\n  parallel_delta:\n    crank: 70\n", r":3: crank: not a parallel_delta setting \(FluidNC stops"),
    ("kinematics:\n  parallel_delta:\n    crank_mm: seventy\n", r":3: crank_mm: 'seventy' is not a finite number"),
    ("kinematics:\n  parallel_delta:\n    crank_mm: 1e400\n", r":3: crank_mm: '1e400' is not a finite number"),
    ("kinematics:\n  parallel_delta:\n    crank_mm: 50\n    linkage_mm: 20\n    base_triangle_mm: 500\n",
     r":4: linkage_mm: forearm too short"),
    ("kinematics:\n  parallel_delta:\n    linkage_mm: -4\n", r":3: linkage_mm: must be positive"),
    ("kinematics:\n  parallel_delta:\n    soft_limits: yes\n", r":3: soft_limits: must be true or false"),
    ("name: x\n", "no kinematics: section"),
])
def test_fluidnc_errors_name_the_line_and_the_key(text, message):
    with pytest.raises(fw.FirmwareConfigError, match=message):
        fw.fluidnc.from_fluidnc(text)


@pytest.mark.parametrize("text, message", [
    ("$642=100\n$643=75\n$644=24\n", r"missing \$641 \(forearm length\)"),
    ("$641=3OO\n$642=100\n$643=75\n$644=24\n", r"text:1: \$641 \(forearm length\): '3OO' is not a finite number"),
    ("$641=300\n$642=100\n$643=75\n$644=24\n$646=20\n$648=10\n", r"text:6: \$646 \(home position\) 20 deg must be"),
    ("[KINEMATICS:Scara v0.01]\n$641=300\n", r"text:1: the firmware's kinematics is Scara, not Delta"),
    ("$641=300\n$642=0\n$643=75\n$644=24\n", r"text:2: \$642 \(bicep length\): must be positive"),
])
def test_grblhal_errors_name_the_line_and_the_setting(text, message):
    with pytest.raises(fw.FirmwareConfigError, match=message):
        fw.grblhal.read_grblhal(text)


def test_a_bad_firmware_file_is_an_input_error_on_the_command_line(tmp_path, capsys):
    bad = tmp_path / "config.yaml"
    bad.write_text("kinematics:\n  parallel_delta:\n    crank_mm: seventy\n")
    code, out, err = run(["ik", "--robot", bad, "0", "0", "-100"], capsys)
    assert code == 2 and out == ""
    assert f"{bad}:3: crank_mm: 'seventy' is not a finite number" in err and "Traceback" not in err


# -- the command line --------------------------------------------------------------------------------
def test_ik_on_a_fluidnc_config_in_its_frame_and_units(capsys):
    code, out, err = run(["ik", "--robot", EXAMPLES / "fluidnc3-config.yaml", "--convention", "fluidnc",
                          "--format", "csv", "10", "20", "-120"], capsys)
    assert code == 0, err
    header, row = out.strip().splitlines()
    assert header.startswith("x_fluidnc_mm,y_fluidnc_mm,z_fluidnc_mm,theta1_1_fluidnc_rad")
    angles = [float(v) for v in row.split(",")[3:6]]
    np.testing.assert_allclose(angles, fluidnc_inverse(179.437, 86.603, 70.0, 133.5, 10, 20, -120, tan30=TAN30),
                               rtol=0, atol=1e-12)


def test_convert_between_grblhal_toml_and_fluidnc(tmp_path, capsys):
    code, toml_text, err = run(["convert", "--from", "grblhal", EXAMPLES / "grblhal-settings.txt", "--to", "toml"],
                               capsys)
    assert code == 0 and "--convention grblhal" in err
    (tmp_path / "r.toml").write_text(toml_text)
    code, out, err = run(["convert", "--robot", tmp_path / "r.toml", "--to", "grblhal"], capsys)
    assert code == 0, err
    written = dict(re.findall(r"^\$(\d+)=(\S+)", out, re.M))
    assert written == {"641": "300.0", "642": "100.0", "643": "75.0", "644": "24.0", "645": "400.0",
                       "646": "-30.0", "648": "80.0"}
    code, out, err = run(["convert", "--robot", tmp_path / "r.toml", "--to", "fluidnc"], capsys)
    assert code == 0
    assert "clavel: warning: FluidNC 4's parallel_delta: the lower end of limits.actuator_range (-80.0 deg)" in err
    assert "up_degrees: -30.0" in out  # grblHAL's $646 home angle, FluidNC 4's up_degrees
    assert fw.fluidnc.read_fluidnc(out).base_triangle_mm == Decimal("75.0")
    code, out, err = run(["convert", "--preset", "default", "--to", "fluidnc"], capsys)
    assert (code, out) == (2, "")
    assert "clavel: error: FluidNC's parallel_delta takes base_triangle_mm from 20 to 500 mm" in err


def test_workspace_limits_as_grblhals_settings_lie_in_the_reachable_box(capsys):
    code, out, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--robot", EXAMPLES / "grblhal-settings.txt", "--convention", "grblhal",
                          "--cells", "16"], capsys)
    assert code == 0, err
    values = {int(k): float(v) for k, v in re.findall(r"^\$(\d+)=(\S+)", out, re.M)}
    top = float(re.search(r"keep it at or below z = (\S+)\)", out).group(1))
    bottom = -values[645]
    assert values[132] == pytest.approx(top - bottom, abs=1e-9)
    # The box in grblHAL's frame (its x, y are clavel's y, -x: unequal widths catch a wrong turn).
    robot = clavel.load_robot(EXAMPLES / "grblhal-settings.txt")
    assert abs(values[130] - values[131]) > 1.0
    conv = cv.convention("grblhal")
    g = np.linspace(-1, 1, 5)
    q = np.stack(np.meshgrid(g * values[130] / 2, g * values[131] / 2, np.linspace(bottom, top, 5)), -1)
    _, status = robot.ik(conv.position_to_p(q.reshape(-1, 3) / 1000), return_status=True)
    assert np.all(status == 0)


def test_workspace_limits_as_fluidncs_settings(capsys):
    # FluidNC 3's settings (FluidNC 4's: tests/firmware/test_fluidnc_generations.py).
    robot = clavel.load_robot(EXAMPLES / "fluidnc-config.yaml").without_limits()
    cylinder = clavel.analysis.inscribed_cylinder(robot, slabs=16, sectors=16)
    settings = fw.fluidnc.workspace_settings(cylinder, "3")
    top = cylinder.z_max * 1000.0
    max_z = float(re.search(r"max_z_mm: (\S+)", settings).group(1))
    assert max_z <= min(top, 0.0) and max_z > top - 1e-3
    assert fw.fluidnc.read_fluidnc(settings).soft_limits


def test_format_detection_does_not_mistake_klipper_for_fluidnc():
    continued = "[printer]\nkinematics:\n  rotary_delta\nshoulder_radius: 33.9\n"
    assert file_format(continued) == "klipper"
    assert file_format("kinematics: {parallel_delta: {crank_mm: 70}}\n") == "fluidnc"
    assert fw.fluidnc.from_fluidnc("kinematics: {parallel_delta: {crank_mm: 70}}\n").upper_arm == 0.07
    assert file_format("name: x\nkinematics:\n  # the kinematics\n  Cartesian:\n") == "fluidnc"


def test_workspace_settings_for_grblhal_are_cut_by_its_floor_and_turn_the_cuboid_check_on(tmp_path, capsys):
    high_floor = GRBLHAL_TXT.replace("$645=400.000", "$645=300.000")
    (tmp_path / "s.txt").write_text(high_floor, encoding="utf-8")
    code, out, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--robot", tmp_path / "s.txt", "--convention", "grblhal", "--cells", "16"],
                         capsys)
    assert code == 0, err
    values = dict(re.findall(r"^\$(\d+)=(\S+)", out, re.M))
    assert values["645"] == "300.0" and values["647"] == "2" and values["20"] == "1"
    top = float(re.search(r"keep it at or below z = (\S+)\)", out).group(1))
    assert float(values["132"]) == pytest.approx(top + 300.0, abs=1e-9)
    assert "the floor, $645 = 300.0, is above the box's bottom" in out


def test_convert_keeps_a_fluidnc_configs_own_limits(capsys):
    code, out, err = run(["convert", "--robot", EXAMPLES / "fluidnc3-config.yaml", "--to", "fluidnc"], capsys)
    assert code == 0, err
    cfg = fw.fluidnc.read_fluidnc(out)
    assert (cfg.max_z_mm, cfg.soft_limits, cfg.base_triangle_mm) == (Decimal("-110.0"), True, Decimal("179.437"))


def test_the_command_lines_warning_lines_end_with_the_command():
    before = warnings.showwarning
    cli.main(["convert", "--preset", "desktop", "--to", "grblhal"])
    assert warnings.showwarning is before
