"""The conventions of poses (clavel.conventions.Convention, ``--convention``): round trips, and
each source's own kinematics, written here from its published formulas, against clavel's through
the convention: the tutorial code's delta_calcForward / delta_calcInverse, Klipper's
kin_rotary_delta.c and rotary_delta.py, RepRapFirmware's RotaryDeltaKinematics (Transform and
ForwardTransform), Williams' closed form and the paper's eq. (4).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import clavel
from clavel import conventions as cv
from clavel import firmware as fw

from test_cli_units import klipper_arm_angle, klipper_forward, tutorial_forward, tutorial_inverse
from test_conventions import paper_ik, williams_ik

NAMES = tuple(cv.CONVENTIONS)


@pytest.mark.parametrize("name", NAMES)
def test_positions_and_angles_round_trip(name):
    conv = cv.convention(name)
    rng = np.random.default_rng(5)
    p = rng.uniform(-1, 1, size=(1000, 3))
    h = 0.4129
    back = conv.position_to_p(conv.p_to_position(p, h), h)
    np.testing.assert_allclose(back, p, rtol=0, atol=4e-16)
    theta1 = rng.uniform(-np.pi, np.pi, size=(1000, 3))
    np.testing.assert_allclose(conv.angles_to_theta1(conv.theta1_to_angles(theta1)), theta1, rtol=0, atol=1e-15)
    v = rng.normal(size=(10, 3))
    np.testing.assert_allclose(conv.vector_to_clavel(conv.vector_from_clavel(v)), v, rtol=0, atol=1e-15)
    if conv.turn_deg % 90 == 0:  # turns by quarter turns are exact
        assert np.array_equal(back, p)


def test_an_unknown_convention_and_a_bed_frame_without_a_height_are_errors():
    with pytest.raises(clavel.InputError, match="unknown convention 'marlin'; the conventions are clavel, paper"):
        cv.convention("marlin")
    with pytest.raises(clavel.InputError, match="Klipper's frame is the bed's"):
        cv.convention("klipper").position_to_p([0, 0, 0])


def test_the_tutorial_codes_own_forward_and_inverse_kinematics():
    robot = cv.from_tutorial(457.3, 115, 112, 232)
    conv = cv.convention("tutorial")
    rng = np.random.default_rng(7)
    checked = 0
    for theta in rng.uniform(-20, 70, size=(400, 3)):
        E0 = tutorial_forward(457.3, 115.0, 112.0, 232.0, theta)
        if not np.allclose(tutorial_inverse(457.3, 115.0, 112.0, 232.0, *E0), theta, atol=1e-9):
            continue  # a knee the tutorial's own inverse does not take back (an elbow inboard)
        p = robot.fk(conv.angles_to_theta1(np.radians(theta)))
        np.testing.assert_allclose(conv.p_to_position(p) * 1000, E0, rtol=0, atol=1e-9)
        back = np.degrees(conv.theta1_to_angles(robot.ik(conv.position_to_p(np.array(E0) / 1000))))
        np.testing.assert_allclose(back, tutorial_inverse(457.3, 115.0, 112.0, 232.0, *E0), rtol=0, atol=1e-9)
        np.testing.assert_allclose(back, theta, rtol=0, atol=1e-9)
        checked += 1
    assert checked >= 300
    # Its published example: E0 = (30, -20, -200) mm.
    np.testing.assert_allclose(tutorial_inverse(457.3, 115.0, 112.0, 232.0, 30, -20, -200),
                               [28.4637, 30.3512, 52.2022], atol=1e-4)


def test_klippers_own_kinematics_for_any_stepper_angles():
    rng = np.random.default_rng(8)
    for angles in ((30.0, 150.0, 270.0), (31.5, 149.0, 272.25)):
        text = ("[stepper_a]\nupper_arm_length: 170\nlower_arm_length: 320\n" +
                "".join(f"[stepper_{s}]\nangle: {a}\n" for s, a in zip("abc", angles)) +
                "[printer]\nkinematics: rotary_delta\nshoulder_radius: 33.9\nshoulder_height: 412.9\n")
        robot, h = fw.klipper.from_klipper(text)
        conv = cv.convention("klipper")
        for xyz in rng.uniform([-60, -60, 40], [60, 60, 200], size=(100, 3)):
            theirs = [klipper_arm_angle(33.9, 412.9, a, 170.0, 320.0, xyz) for a in angles]
            mine = conv.theta1_to_angles(robot.ik(conv.position_to_p(xyz / 1000, h / 1000)))
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
            p = robot.fk(conv.angles_to_theta1(theirs))
            np.testing.assert_allclose(conv.p_to_position(p, h / 1000) * 1000,
                                       klipper_forward(33.9, 412.9, angles, 170.0, 320.0, theirs), rtol=0, atol=1e-9)


# -- RepRapFirmware: RotaryDeltaKinematics.cpp, from its formulas ------------------------------------------
def rrf_transform(U, L, H, R, tower_deg, xyz):
    """RRF's Transform for one tower: the head in the frame with +X along the arm, then
    a cos(theta) + b sin(theta) = c with a = 2U(R - x), b = 2U(H - z),
    c = L^2 - U^2 - (H - z)^2 - (R - x)^2 - y^2, the lower root of sin(theta); degrees."""
    c_, s_ = math.cos(math.radians(tower_deg)), math.sin(math.radians(tower_deg))
    x = xyz[0] * c_ + xyz[1] * s_
    y = xyz[1] * c_ - xyz[0] * s_
    r_minus_x, h_minus_z = R - x, H - xyz[2]
    a, b = 2 * U * r_minus_x, 2 * U * h_minus_z
    c = L * L - U * U - (h_minus_z ** 2 + r_minus_x ** 2 + y * y)
    sin_theta = (b * c - a * math.sqrt(a * a + b * b - c * c)) / (a * a + b * b)
    return math.degrees(math.asin(sin_theta))


def rrf_forward(U, L, H, R, towers_deg, angles_deg):
    """RRF's ForwardTransform: the elbows, then x = (Qz + S)/P, y = (Rz + T)/P and the lower root
    of the quadratic in z."""
    pos = []
    for t, a in zip(towers_deg, angles_deg):
        ct, st = math.cos(math.radians(t)), math.sin(math.radians(t))
        reach = R + U * math.cos(math.radians(a))
        pos.append((reach * ct, reach * st, H + U * math.sin(math.radians(a))))
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = pos
    da2, db2, dc2 = (x * x + y * y + z * z for x, y, z in pos)
    l2 = L * L
    P = (bx * cy - ax * cy - cx * by + ax * by + cx * ay - bx * ay) * 2
    Q = ((by - ay) * cz + (ay - cy) * bz + (cy - by) * az) * 2
    Rr = ((bx - ax) * cz + (ax - cx) * bz + (cx - bx) * az) * 2
    S = (db2 - da2) * cy + (da2 - dc2) * by + (dc2 - db2) * ay
    T = (db2 - da2) * cx + (da2 - dc2) * bx + (dc2 - db2) * ax
    A = P * P + Q * Q + Rr * Rr
    half_b = (P * Rr * ay) - (P * P * az) - (P * Q * ax) + (Rr * T) + (Q * S)
    C = S * S + T * T + (T * ay - S * ax) * P * 2 + (da2 - l2) * P * P
    z = (-half_b - math.sqrt(half_b * half_b - A * C)) / A
    return ((Q * z + S) / P, (Rr * z + T) / P, z)


RRF_CONFIG = """; config.g of a rotary delta
M669 K10 U170 L320 H412.9 R33.9 B150   ; the kinematics
M208 S1 Z0
"""


def test_reprapfirmwares_own_kinematics():
    robot, h = fw.rrf.from_rrf(RRF_CONFIG)
    assert h == 412.9
    conv = cv.convention("rrf")
    towers = fw.rrf.RRF_TOWER_ANGLES_DEG
    rng = np.random.default_rng(9)
    for xyz in rng.uniform([-60, -60, 40], [60, 60, 200], size=(200, 3)):
        theirs = [rrf_transform(170.0, 320.0, 412.9, 33.9, t, xyz) for t in towers]
        mine = np.degrees(conv.theta1_to_angles(robot.ik(conv.position_to_p(xyz / 1000, 0.4129))))
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-9)
        p = robot.fk(conv.angles_to_theta1(np.radians(theirs)))
        x, y, z = rrf_forward(170.0, 320.0, 412.9, 33.9, towers, theirs)
        # RRF's ForwardTransform, as published (the version read: Duet3D/RepRapFirmware 095df6b), gives
        # y with the wrong sign: its own Transform of (x, y, z) is not the angles it started from,
        # of (x, -y, z) it is; clavel agrees with the second (docs/CONVENTIONS.md).
        np.testing.assert_allclose(conv.p_to_position(p, 0.4129) * 1000, [x, -y, z], rtol=0, atol=1e-8)
        np.testing.assert_allclose([rrf_transform(170.0, 320.0, 412.9, 33.9, t, (x, -y, z)) for t in towers], theirs,
                                   rtol=0, atol=1e-8)
        if abs(y) > 1.0:
            assert not np.allclose([rrf_transform(170.0, 320.0, 412.9, 33.9, t, (x, y, z)) for t in towers], theirs,
                                   atol=1e-3)
    # The same robot as Klipper's example: the frames differ by a turn of 180 degrees.
    klipper, _ = fw.klipper.from_klipper("[stepper_a]\nupper_arm_length: 170\nlower_arm_length: 320\n[printer]\n"
                                 "kinematics: rotary_delta\nshoulder_radius: 33.9\nshoulder_height: 412.9\n")
    assert klipper == robot


def test_rrf_reads_per_tower_values_and_round_trips():
    text = "M669 K10 U170:171:170 L320:320:321.5 H412.9:413.4:412.9 R33.9 A-60:80 X0.5\n"
    cfg = fw.rrf.read_rrf(text)
    assert cfg.U == (170.0, 171.0, 170.0) and cfg.A == (-60.0, 80.0) and cfg.X == 0.5
    robot, h = fw.rrf.from_rrf(cfg, platform_radius=0.03)
    assert not robot.is_ideal and robot.legs[1].shoulder[2] == pytest.approx(0.0005, abs=1e-15)
    assert robot.limits.actuator[0] == pytest.approx((math.radians(-60), math.radians(80)))
    back, h2 = fw.rrf.from_rrf(fw.rrf.to_rrf(robot, h), platform_radius=0.03)
    assert (back, h2) == (robot, h)
    assert back.legs == robot.legs


def test_rrf_errors_name_the_line_and_the_parameter():
    with pytest.raises(fw.FirmwareConfigError) as info:
        fw.rrf.read_rrf("; x\nM669 K10 U170:171 L320\n", name="config.g")
    assert str(info.value) == "config.g:2: M669 U: takes one or three values (got 2)"
    with pytest.raises(fw.FirmwareConfigError, match=r"config.g:1: M669 L: must be positive \(got -3 mm\)"):
        fw.rrf.read_rrf("M669 K10 L-3\n", name="config.g")
    with pytest.raises(fw.FirmwareConfigError, match="no M669 K10 line"):
        fw.rrf.read_rrf("M669 K0\nM208 Z0\n", name="config.g")


def test_klipper_syntax_errors_name_the_files_line():
    # A line that is neither a section nor an option had no line (configparser's ParsingError has no
    # lineno), and one in the SAVE_CONFIG block had its line in the block (1 for its header, here 12).
    text = ("[printer]\nkinematics: rotary_delta\nshoulder_radius: 33.9\nshoulder_height: 412.9\n"
            "[stepper_a]\nupper_arm_length: 170\nlower_arm_length: 320\n")
    save = "\n#*# <---------------------- SAVE_CONFIG ---------------------->\n#*# DO NOT EDIT THIS BLOCK.\n#*#\n"
    for source, line in ((text + "garbage\n", 8), (text + save + "#*# [stepper_b]\n#*# angle = 151\n#*# junk\n", 14),
                         (text + save + "#*# [ stepper_b\n#*# angle = 151\n", 12)):
        with pytest.raises(fw.FirmwareConfigError) as info:
            fw.klipper.read_klipper(source, name="printer.cfg")
        assert info.value.line == line
        assert str(info.value).startswith(f"printer.cfg:{line}: not a Klipper config: ")
    with pytest.raises(fw.FirmwareConfigError, match=r"'printer.cfg \(SAVE_CONFIG block\)' \[line 14\]: 'junk'"):
        fw.klipper.read_klipper(text + save + "#*# [stepper_b]\n#*# angle = 151\n#*# junk\n", name="printer.cfg")


def test_williams_and_the_paper_through_their_conventions(sample_poses):
    robot = cv.from_williams(0.567, 0.076, 0.524, 1.244)
    conv = cv.convention("williams")
    P = np.array([0.3, 0.5, -1.1])
    mine = np.degrees(conv.theta1_to_angles(robot.ik(conv.position_to_p(P))))
    np.testing.assert_allclose(mine, williams_ik(0.567, 0.076, 0.524, 1.244, P)[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(mine, [47.5041, -11.5685, 21.3784], atol=1e-4)  # Williams' own example
    paper = cv.convention("paper")
    robot = cv.from_paper(0.2, 0.05, 0.3, 0.8)
    s = sample_poses(robot, 200, theta_range=(-1.0, 0.5), min_leg_measure=1e-2)
    theta1, _, _ = paper_ik(0.2, 0.05, 0.3, 0.8, s.p)
    np.testing.assert_allclose(paper.theta1_to_angles(robot.ik(paper.position_to_p(s.p))), theta1, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_jacobians_in_a_convention_map_its_own_velocities_to_its_own_rates(name):
    conv = cv.convention(name)
    robot = clavel.preset("default")
    p = np.array([0.05, -0.02, -0.7])
    j = robot.jacobians(p)
    jp, jt = conv.jacobians_from_clavel(j.direct, j.inverse)
    v_conv = np.array([0.1, -0.3, 0.2])
    rates_clavel = np.linalg.solve(j.inverse, j.direct @ conv.vector_to_clavel(v_conv))
    rates_conv = np.linalg.solve(jt, jp @ v_conv)
    # The convention's rates are its angles' rates: sign and leg order of theta1's.
    np.testing.assert_allclose(rates_conv, conv.theta1_to_angles(rates_clavel) if conv.sign > 0
                               else conv.sign * conv.legs_from_clavel(rates_clavel), rtol=1e-12, atol=1e-15)


# -- the API: Delta.in_convention ------------------------------------------------------------------------
def test_in_convention_speaks_each_firmwares_own_kinematics():
    """``robot.in_convention(name)`` against the sources' own inverse kinematics, written above and
    in test_cli_units from their formulas: Klipper's, RRF's and the tutorial code's (FluidNC's and
    grblHAL's are the tutorial's, tests/test_grbl.py)."""
    rng = np.random.default_rng(21)
    robot, h = fw.rrf.from_rrf(RRF_CONFIG)
    rrf = robot.in_convention("rrf", shoulder_height=h / 1000)
    klipper = robot.in_convention("klipper", shoulder_height=h / 1000)
    for xyz in rng.uniform([-60, -60, 40], [60, 60, 200], size=(50, 3)):
        theirs = [rrf_transform(170.0, 320.0, 412.9, 33.9, t, xyz) for t in fw.rrf.RRF_TOWER_ANGLES_DEG]
        np.testing.assert_allclose(np.degrees(rrf.ik(xyz / 1000)), theirs, rtol=0, atol=1e-9)
        theirs = [klipper_arm_angle(33.9, 412.9, a, 170.0, 320.0, xyz) for a in fw.klipper.KLIPPER_DEFAULT_ANGLES_DEG]
        np.testing.assert_allclose(klipper.ik(xyz / 1000), theirs, rtol=0, atol=1e-12)
    tut = cv.from_tutorial(457.3, 115, 112, 232).in_convention("tutorial")
    np.testing.assert_allclose(np.degrees(tut.ik(np.array([30, -20, -200]) / 1000)),
                               tutorial_inverse(457.3, 115.0, 112.0, 232.0, 30, -20, -200), rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_in_convention_rates_torques_and_round_trips(name):
    """In every convention: fk(ik(x)) = x in its frame; its joint rates are the central finite
    differences of its own ik along the velocity; platform_velocity inverts joint_rates and
    platform_force joint_torques; J_p' v' = J_theta' rates'; the power of its torques at its rates
    is the power of its force at its velocity (virtual work), and clavel's."""
    robot = clavel.preset("default")
    h = 1.2
    conv = robot.in_convention(name, shoulder_height=h if cv.convention(name).bed_frame else None)
    x = conv._position(np.array([0.05, -0.03, -0.75]))
    angles = conv.ik(x)
    np.testing.assert_allclose(conv.fk(angles), x, rtol=0, atol=1e-14)
    v = np.array([0.3, -0.2, 0.4])
    step = 1e-6
    numeric = (conv.ik(x + step * v) - conv.ik(x - step * v)) / (2 * step)
    rates = conv.joint_rates(x, v)
    np.testing.assert_allclose(rates, numeric, rtol=0, atol=1e-7)
    np.testing.assert_allclose(conv.platform_velocity(x, rates), v, rtol=0, atol=1e-12)
    jp, jt = conv.jacobians(x)
    np.testing.assert_allclose(jp @ v, jt @ rates, rtol=0, atol=1e-12)
    force = np.array([10.0, 5.0, -30.0])
    torques = conv.joint_torques(x, force)
    np.testing.assert_allclose(conv.platform_force(x, torques), force, rtol=0, atol=1e-9)
    # Virtual work in the convention's own terms (tau' . angle_dot' = F' . v'), and the same power as clavel's.
    np.testing.assert_allclose(torques @ rates, force @ v, rtol=1e-12)
    here = conv._p(x)
    to_clavel = cv.convention(name).vector_to_clavel
    np.testing.assert_allclose(torques @ rates,
                               robot.joint_torques(here, to_clavel(force)) @ robot.joint_rates(here, to_clavel(v)),
                               rtol=1e-12)


def test_in_convention_branches_statuses_and_errors_in_its_leg_order():
    robot = clavel.preset("default")
    paper = robot.in_convention("paper")  # the paper's legs 2 and 3 are clavel's 3 and 2
    p = np.array([0.05, -0.03, -0.75])
    # A knee in on the paper's leg 2 is clavel's leg 3 (index 2) knee in.
    np.testing.assert_array_equal(paper.ik(p, ("out", "in", "out")),
                                  cv.clavel_legs_to_paper(robot.ik(p, ("out", "out", "in"))))
    far = np.array([[0.05, -0.03, -0.75], [0.9, 0.0, -0.6]])  # fails on clavel's leg 2, the paper's leg 3
    _, status = paper.ik(far, return_status=True)
    _, mine = robot.ik(far, return_status=True)
    failed = int(mine[1]) >> 4  # clavel's leg + 1
    assert status[0] == 0 and int(status[1]) & 0x0F == int(mine[1]) & 0x0F
    assert (failed, int(status[1]) >> 4) == (2, 3)
    assert int(status[1]) >> 4 == cv.PAPER_LEGS.index(failed - 1) + 1
    with pytest.raises(clavel.InputError, match="Klipper's frame is the bed's"):
        robot.in_convention("klipper")
    with pytest.raises(clavel.InputError, match="unknown convention 'marlin'"):
        robot.in_convention("marlin")


def test_a_branch_per_leg_is_in_the_conventions_leg_order_on_the_command_line_too(capsys):
    from clavel import cli

    code = cli.main(["ik", "--convention", "paper", "--branch", "out,in,out", "--format", "csv", "--angles", "rad",
                     "0.05", "-0.03", "-0.75"])
    out = capsys.readouterr().out
    assert code == 0
    angles = [float(v) for v in out.splitlines()[1].split(",")[3:6]]
    api = clavel.preset("default").in_convention("paper").ik([0.05, -0.03, -0.75], ("out", "in", "out"))
    np.testing.assert_array_equal(angles, api)
    assert abs(angles[1]) > 2.5 and abs(angles[2]) < 1.0  # the paper's leg 2 has its knee in
