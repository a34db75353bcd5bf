"""Importers, exporters and pose conversions (clavel.conventions).

The independent check: for each source, its own inverse kinematics is written here from its
published convention (the paper's eq. 4 with phi clockwise; Williams' E cos + F sin + G = 0;
the tutorial code's circle intersection in the YZ plane of each leg; Klipper's shoulder-joint
frame), and its angles, converted, must be clavel's ``robot.ik`` of the converted pose to 1e-9 rad,
on random reachable poses and on the worked examples of docs/CONVENTIONS.md.
"""

from __future__ import annotations

import math
import warnings

from decimal import Decimal

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import clavel
from clavel import conventions as cv
from clavel import firmware as fw
from clavel import robotfile as rf
from clavel.conventions import DroppedParameterWarning
from clavel.legs import Leg

SQRT3 = math.sqrt(3.0)
TOL = 1e-9


def _wrap(x):
    return np.mod(np.asarray(x) + np.pi, 2 * np.pi) - np.pi


def _circle_meet(c1, r1, c2, r2):
    """The two intersections (n, 2) each of circles (c1 (n, 2), r1) and (c2 (n, 2), r2)."""
    d_vec = c2 - c1
    d = np.linalg.norm(d_vec, axis=-1)
    along = (r1**2 - r2**2 + d**2) / (2 * d)
    h = np.sqrt(r1**2 - along**2)
    unit = d_vec / d[..., None]
    normal = np.stack([-unit[..., 1], unit[..., 0]], axis=-1)
    base = c1 + along[..., None] * unit
    return base + h[..., None] * normal, base - h[..., None] * normal


# -- each source's own inverse kinematics ---------------------------------------------------------------
def paper_ik(R, r, a, b, p):
    """The paper's eq. (4), phi clockwise (its legs 1, 2, 3 at phi = 0, 120, 240 deg), knee out:
    returns theta1, theta2, theta3 (n, 3) in the paper's leg order."""
    p = np.atleast_2d(p)
    out = np.empty((3,) + p.shape)
    for j, phi in enumerate(np.radians([0.0, 120.0, 240.0])):
        x = p[:, 0] * np.cos(phi) - p[:, 1] * np.sin(phi) + r - R
        y = p[:, 0] * np.sin(phi) + p[:, 1] * np.cos(phi)
        z = p[:, 2]
        theta3 = np.arccos(y / b)
        rho = b * np.sin(theta3)
        wrist = np.stack([x, z], axis=-1)
        elbow_a, elbow_b = _circle_meet(np.zeros_like(wrist), a, wrist, rho)
        best = []
        for elbow in (elbow_a, elbow_b):
            t1 = np.arctan2(elbow[:, 1], elbow[:, 0])
            t2 = _wrap(np.arctan2(z - elbow[:, 1], x - elbow[:, 0]) - t1)
            best.append((t1, t2))
        out_knee = np.sin(best[0][1]) < 0  # knee out: sin theta2 < 0
        t1 = np.where(out_knee, best[0][0], best[1][0])
        t2 = np.where(out_knee, best[0][1], best[1][1])
        out[0, :, j], out[1, :, j], out[2, :, j] = t1, t2, theta3
    return out


def williams_ik(s_B, s_P, L, l, P):  # noqa: E741 - Williams' names
    """Williams' closed form: E_i cos theta + F_i sin theta + G_i = 0 with t = tan(theta / 2),
    the base joints B_i and platform vertices P_i as his frame {B} places them; degrees."""
    w_B, u_P, w_P = SQRT3 / 6 * s_B, SQRT3 / 3 * s_P, SQRT3 / 6 * s_P
    B = np.array([[0.0, -w_B, 0.0], [SQRT3 / 2 * w_B, w_B / 2, 0.0], [-SQRT3 / 2 * w_B, w_B / 2, 0.0]])
    Pv = np.array([[0.0, -u_P, 0.0], [s_P / 2, w_P, 0.0], [-s_P / 2, w_P, 0.0]])
    P = np.atleast_2d(P)
    theta = np.empty(P.shape)
    for i in range(3):
        u = B[i] / np.linalg.norm(B[i])        # leg i's outward direction
        d = P + Pv[i] - B[i]                   # from base joint to platform joint
        E = -2 * L * (d @ u)
        F = 2 * L * d[:, 2]
        G = L**2 + np.sum(d * d, axis=-1) - l**2
        t = (-F - np.sqrt(E**2 + F**2 - G**2)) / (G - E)
        theta[:, i] = np.degrees(2 * np.arctan(t))
    return theta


def tutorial_ik(f, e, rf, re, E0):
    """The tutorial code's inverse: leg 1 in the YZ plane (shoulder at y = -f/(2 sqrt 3)), the elbow
    the outer (smaller y) intersection; legs 2, 3 in the frame turned by +-120 deg; degrees in
    (-90, 270)."""
    E0 = np.atleast_2d(E0)
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    x, y, z = E0[:, 0], E0[:, 1], E0[:, 2]
    frames = [(x, y), (x * c + y * s, y * c - x * s), (x * c - y * s, y * c + x * s)]
    theta = np.empty(E0.shape)
    y1 = -f / (2 * SQRT3)
    for i, (xi, yi) in enumerate(frames):
        joint = np.stack([yi - e / (2 * SQRT3), z], axis=-1)       # effector joint, (y, z)
        shoulder = np.tile([y1, 0.0], (len(z), 1))
        one, two = _circle_meet(shoulder, rf, joint, np.sqrt(re**2 - xi**2))
        elbow = np.where((one[:, 0] < two[:, 0])[:, None], one, two)  # the outer point
        deg = np.degrees(np.arctan2(-elbow[:, 1], -(elbow[:, 0] - y1)))
        theta[:, i] = np.where(deg <= -90.0, deg + 360.0, deg)
    return theta


def klipper_ik(shoulder_radius, shoulder_height, upper_arm, lower_arm, angles_deg, xyz):
    """Klipper's rotary delta: each stepper's shoulder-joint frame (x outward along the arm's angle,
    z up from the shoulder), the elbow the intersection with the larger outward coordinate;
    radians, atan2 of the elbow. The arm lengths: one for every stepper, or three."""
    xyz = np.atleast_2d(xyz)
    theta = np.empty(xyz.shape)
    uppers, lowers = np.broadcast_to(upper_arm, 3), np.broadcast_to(lower_arm, 3)
    for i, alpha in enumerate(np.radians(angles_deg)):
        upper_arm, lower_arm = uppers[i], lowers[i]
        sx = xyz[:, 0] * np.cos(alpha) + xyz[:, 1] * np.sin(alpha) - shoulder_radius
        sy = -xyz[:, 0] * np.sin(alpha) + xyz[:, 1] * np.cos(alpha)
        sz = xyz[:, 2] - shoulder_height
        wrist = np.stack([sx, sz], axis=-1)
        one, two = _circle_meet(np.zeros_like(wrist), upper_arm, wrist, np.sqrt(lower_arm**2 - sy**2))
        elbow = np.where((one[:, 0] > two[:, 0])[:, None], one, two)
        theta[:, i] = np.arctan2(elbow[:, 1], elbow[:, 0])
    return theta


# -- random reachable poses, below the base and away from the singularities ---------------------------
def _poses(robot, sample_poses, n=500):
    s = sample_poses(robot, 4 * n, theta_range=(-1.3, 1.0), min_leg_measure=1e-2, min_det=1e-2)
    p = s.p[s.p[:, 2] < -0.01 * robot.forearm]
    assert len(p) >= n
    return p[:n]


# -- worked examples (docs/CONVENTIONS.md) --------------------------------------------------------------
def test_paper_worked_example():
    robot = cv.from_paper(0.2, 0.05, 0.3, 0.8)
    p = np.array([0.10, 0.05, -0.70])
    theta1, theta2, theta3 = (x[0] for x in paper_ik(0.2, 0.05, 0.3, 0.8, p))
    np.testing.assert_allclose(theta1, [0.059686, -0.341237, -0.166782], atol=1e-6)
    np.testing.assert_allclose(theta2, [-2.083508, -1.949664, -2.012049], atol=1e-6)
    np.testing.assert_allclose(theta3, [1.508256, 1.493717, 1.710756], atol=1e-6)
    pose = robot.chain(cv.paper_position_to_p(p))
    np.testing.assert_allclose(pose.theta1, [0.059686, -0.166782, -0.341237], atol=1e-6)
    for mine, theirs in ((pose.theta1, theta1), (pose.theta2, theta2), (pose.theta3, theta3)):
        np.testing.assert_allclose(cv.paper_legs_to_clavel(theirs), mine, rtol=0, atol=TOL)
        np.testing.assert_allclose(cv.clavel_legs_to_paper(mine), theirs, rtol=0, atol=TOL)


def test_williams_worked_examples():
    robot = cv.from_williams(0.567, 0.076, 0.524, 1.244)
    np.testing.assert_allclose([robot.base_radius, robot.platform_radius], [0.163679, 0.043879], atol=1e-6)
    assert (robot.upper_arm, robot.forearm) == (0.524, 1.244)
    P = np.array([0.3, 0.5, -1.1])
    theirs = williams_ik(0.567, 0.076, 0.524, 1.244, P)[0]
    np.testing.assert_allclose(theirs, [47.5041, -11.5685, 21.3784], atol=1e-4)
    p = cv.williams_position_to_p(P)
    np.testing.assert_array_equal(p, [-0.5, 0.3, -1.1])
    theta1 = robot.ik(p)
    np.testing.assert_allclose(theta1, [-0.829102, 0.201909, -0.373123], atol=1e-6)
    np.testing.assert_allclose(cv.williams_angles_to_theta1(np.radians(theirs)), theta1, rtol=0, atol=TOL)
    # P = (0, 0, -0.9): -20.5473 deg on every leg; theta = 0 puts P at (0, 0, -1.0644).
    theirs = williams_ik(0.567, 0.076, 0.524, 1.244, [0.0, 0.0, -0.9])[0]
    np.testing.assert_allclose(theirs, [-20.5473] * 3, atol=1e-4)
    np.testing.assert_allclose(robot.ik(cv.williams_position_to_p([0, 0, -0.9])), [0.358618] * 3, atol=1e-6)
    P0 = cv.p_to_williams_position(robot.fk(cv.williams_angles_to_theta1(np.zeros(3))))
    np.testing.assert_allclose(P0, [0.0, 0.0, -1.0644], atol=1e-4)


def test_tutorial_worked_example():
    robot = cv.from_tutorial(457.3, 115, 112, 232)
    np.testing.assert_allclose([robot.base_radius, robot.platform_radius], [0.132011, 0.033198], atol=1e-6)
    assert (robot.upper_arm, robot.forearm) == (0.112, 0.232)
    E0 = np.array([30.0, -20.0, -200.0])
    theirs = tutorial_ik(457.3, 115, 112, 232, E0)[0]
    np.testing.assert_allclose(theirs, [28.4637, 30.3512, 52.2022], atol=1e-4)
    p = cv.tutorial_position_mm_to_p(E0)
    np.testing.assert_allclose(p, [0.020, 0.030, -0.200], rtol=0, atol=1e-15)
    theta1 = robot.ik(p)
    np.testing.assert_allclose(theta1, [-0.496785, -0.529729, -0.911101], atol=1e-6)
    np.testing.assert_allclose(cv.tutorial_angles_deg_to_theta1(theirs), theta1, rtol=0, atol=TOL)
    np.testing.assert_allclose(cv.theta1_to_tutorial_angles_deg(theta1), theirs, rtol=0, atol=1e-7)


KLIPPER_EXAMPLE = """\
# kinematic settings of a rotary delta (values of Klipper's example configuration)
[stepper_a]
step_pin: PF0
upper_arm_length: 170.000
lower_arm_length: 320.000   # mm

[stepper_b]
step_pin: PF6

[stepper_c]
step_pin: PL3

[printer]
kinematics: rotary_delta
max_velocity: 300
shoulder_radius: 33.900
shoulder_height: 412.900
"""


def test_klipper_worked_example():
    robot, height = fw.klipper.from_klipper(KLIPPER_EXAMPLE, platform_radius=0.030)
    assert height == 412.9
    assert (robot.upper_arm, robot.forearm, robot.platform_radius) == (0.17, 0.32, 0.03)
    assert robot.base_radius == pytest.approx(0.0639, abs=1e-15)
    assert robot.leg_angles == clavel.DEFAULT_LEG_ANGLES
    xyz = np.array([20.0, -30.0, 60.0])
    p = fw.klipper.klipper_position_mm_to_p(xyz, height)
    np.testing.assert_allclose(p, [0.0023205, -0.0359808, -0.3529], atol=1e-7)
    theirs = klipper_ik(33.9, 412.9, 170.0, 320.0, (30, 150, 270), xyz)[0]
    np.testing.assert_allclose(theirs, [-0.547858, -0.659081, -0.454219], atol=1e-6)
    np.testing.assert_allclose(np.degrees(theirs), [-31.3899, -37.7626, -26.0249], atol=1e-4)
    np.testing.assert_allclose(fw.klipper.klipper_angles_to_theta1(theirs), robot.ik(p), rtol=0, atol=TOL)


def test_klipper_default_platform_radius_is_the_shoulder_radius():
    robot, _ = fw.klipper.from_klipper(KLIPPER_EXAMPLE)
    assert robot.platform_radius == 0.0339
    assert robot.base_radius == 2 * 0.0339


# -- the independent check on random poses -----------------------------------------------------------------
def test_paper_ik_agrees_with_clavel_on_random_poses(robot_default_and_desktop, sample_poses):
    robot = robot_default_and_desktop
    p = _poses(robot, sample_poses)
    theirs = paper_ik(robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm,
                      cv.p_to_paper_position(p))
    pose = robot.chain(p)
    for k, mine in enumerate((pose.theta1, pose.theta2, pose.theta3)):
        np.testing.assert_allclose(cv.paper_legs_to_clavel(theirs[k]), mine, rtol=0, atol=TOL)


def test_williams_ik_agrees_with_clavel_on_random_poses(robot_default_and_desktop, sample_poses):
    robot = robot_default_and_desktop
    w = cv.to_williams(robot)
    p = _poses(robot, sample_poses)
    theirs = williams_ik(w["s_B"], w["s_P"], w["L"], w["l"], cv.p_to_williams_position(p))
    np.testing.assert_allclose(cv.williams_angles_to_theta1(np.radians(theirs)), robot.ik(p), rtol=0, atol=TOL)


def test_tutorial_ik_agrees_with_clavel_on_random_poses(robot_default_and_desktop, sample_poses):
    robot = robot_default_and_desktop
    t = cv.to_tutorial(robot)
    p = _poses(robot, sample_poses)
    theirs = tutorial_ik(t["f"], t["e"], t["rf"], t["re"], cv.p_to_tutorial_position_mm(p))
    np.testing.assert_allclose(cv.tutorial_angles_deg_to_theta1(theirs), robot.ik(p), rtol=0, atol=TOL)
    np.testing.assert_allclose(cv.theta1_to_tutorial_angles_deg(robot.ik(p)), theirs, rtol=0, atol=1e-7)


@pytest.mark.parametrize("angles_deg", [(30.0, 150.0, 270.0), (31.5, 148.0, 272.25)], ids=["default", "calibrated"])
def test_klipper_ik_agrees_with_clavel_on_random_poses(robot_default_and_desktop, sample_poses, angles_deg):
    base = robot_default_and_desktop
    height = 1234.5
    cfg = fw.klipper.KlipperConfig(shoulder_radius_mm=1000 * (base.base_radius - base.platform_radius),
                           shoulder_height_mm=height, upper_arm_length_mm=1000 * base.upper_arm,
                           lower_arm_length_mm=1000 * base.forearm, angles_deg=angles_deg)
    robot, h = fw.klipper.from_klipper(cfg, platform_radius=base.platform_radius)
    assert h == height
    np.testing.assert_allclose(np.degrees(robot.leg_angles), np.array(angles_deg) - 30.0, rtol=0, atol=1e-12)
    p = _poses(robot, sample_poses)
    xyz = fw.klipper.p_to_klipper_position_mm(p, height)
    theirs = klipper_ik(cfg.shoulder_radius_mm, height, cfg.upper_arm_length_mm, cfg.lower_arm_length_mm,
                        angles_deg, xyz)
    np.testing.assert_allclose(fw.klipper.klipper_angles_to_theta1(theirs), robot.ik(p), rtol=0, atol=TOL)


@pytest.fixture(params=["default", "desktop"])
def robot_default_and_desktop(request):
    return clavel.preset(request.param)


# -- importers and exporters round trip --------------------------------------------------------------------
def _same_robot(a, b, rel=1e-15):
    for key in ("base_radius", "platform_radius", "upper_arm", "forearm"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=rel, abs=0), key
    np.testing.assert_allclose(a.leg_angles, b.leg_angles, rtol=0, atol=1e-15)


def test_exporters_round_trip(robot_default_and_desktop):
    robot = robot_default_and_desktop
    _same_robot(cv.from_paper(**cv.to_paper(robot)), robot, rel=0)
    _same_robot(cv.from_williams(**cv.to_williams(robot)), robot)
    _same_robot(cv.from_tutorial(**cv.to_tutorial(robot)), robot)
    back, height = fw.klipper.from_klipper(fw.klipper.to_klipper(robot, 812.5), platform_radius=robot.platform_radius)
    assert height == 812.5
    _same_robot(back, robot)


def test_importers_round_trip():
    w = dict(s_B=0.567, s_P=0.076, L=0.524, l=1.244)
    assert cv.to_williams(cv.from_williams(**w)) == pytest.approx(w, rel=1e-15)
    t = dict(f=457.3, e=115.0, rf=112.0, re=232.0)
    assert cv.to_tutorial(cv.from_tutorial(**t)) == pytest.approx(t, rel=1e-15)
    assert cv.to_tutorial(cv.from_tutorial(**t))["rf"] == 112.0  # millimetres written exactly
    cfg = fw.klipper.read_klipper(KLIPPER_EXAMPLE)
    again = fw.klipper.read_klipper(fw.klipper.to_klipper(fw.klipper.from_klipper(cfg).robot, cfg.shoulder_height_mm))
    assert again == cfg


# Random robots for the bit-for-bit round trips: lengths over many decades, a platform that may
# nearly match the base, and (for Klipper, which writes its angles) any legs.
_SCALES = st.floats(min_value=1e-20, max_value=1e20)
_RATIOS = st.floats(min_value=0.01, max_value=10.0)


@st.composite
def _robots(draw, default_legs: bool = True, base_larger: bool = False) -> clavel.Delta:
    scale = draw(_SCALES)
    R, r, a, b = (scale * draw(_RATIOS) for _ in range(4))
    if draw(st.booleans()):  # r within a few ulps of R
        r = float(np.nextafter(R, 0.0 if draw(st.booleans()) else np.inf))
    if base_larger and r >= R:
        R, r = r, R
    legs = None if default_legs else tuple(draw(st.floats(min_value=-10.0, max_value=10.0)) for _ in range(3))
    try:
        return clavel.Delta(base_radius=R, platform_radius=r, upper_arm=a, forearm=b, leg_angles=legs)
    except clavel.GeometryError:
        assume(False)


def _bits(robot: clavel.Delta) -> list[str]:
    # Every bit, but the sign of a zero angle: Klipper's stepper angles are written as degrees + 30.
    return [(float(x) + 0.0).hex() for x in (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm,
                                     *robot.leg_angles)]


@given(_robots())
def test_paper_round_trip_is_exact(robot):
    assert _bits(cv.from_paper(**cv.to_paper(robot))) == _bits(robot)


@given(_robots())
def test_williams_round_trip_is_exact(robot):
    assert _bits(cv.from_williams(**cv.to_williams(robot))) == _bits(robot)


@given(_robots())
def test_tutorial_round_trip_is_exact(robot):
    assert _bits(cv.from_tutorial(**cv.to_tutorial(robot))) == _bits(robot)


@given(_robots(default_legs=False, base_larger=True), st.floats(min_value=1e-3, max_value=1e6))
def test_klipper_round_trip_is_exact(robot, height):
    assume(robot.base_radius > robot.platform_radius)
    text = fw.klipper.to_klipper(robot, height)
    for source in (text, fw.klipper.read_klipper(text)):
        back, h = fw.klipper.from_klipper(source, platform_radius=robot.platform_radius)
        assert _bits(back) == _bits(robot)
        assert h == height


def test_round_trips_that_were_one_ulp_off():
    # Found by adversarial testing: each came back one ulp away before the round trips were exact.
    robot = clavel.Delta(base_radius=0.3, platform_radius=0.075, upper_arm=0.3, forearm=0.9)
    assert cv.from_williams(**cv.to_williams(robot)).base_radius == 0.3  # was 0.29999999999999993
    assert cv.from_tutorial(**cv.to_tutorial(robot)).base_radius == 0.3  # was 0.29999999999999993


def test_to_klipper_text():
    text = fw.klipper.to_klipper(clavel.preset("default"), 1200)
    body = [line for line in text.splitlines() if line and not line.startswith("#")]
    assert body == ["[printer]", "kinematics: rotary_delta", "shoulder_radius: 150.0", "shoulder_height: 1200.0",
                    "[stepper_a]", "upper_arm_length: 300.0", "lower_arm_length: 800.0"]


def test_to_klipper_writes_the_angles_of_non_default_legs():
    robot = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8,
                         leg_angles=(clavel.robotfile.deg_to_rad(1.5), clavel.robotfile.deg_to_rad(118),
                                     clavel.robotfile.deg_to_rad(242.25)))
    text = fw.klipper.to_klipper(robot, 500)
    assert "[stepper_a]\nangle: 31.5\n" in text
    assert "[stepper_b]\nangle: 148.0\n" in text and "[stepper_c]\nangle: 272.25\n" in text
    back, _ = fw.klipper.from_klipper(text, platform_radius=0.05)
    np.testing.assert_allclose(back.leg_angles, robot.leg_angles, rtol=0, atol=1e-15)


# -- angle and position conversions, both ways ---------------------------------------------------------------
def test_angle_and_position_conversions_round_trip():
    rng = np.random.default_rng(3)
    theta1 = rng.uniform(-math.pi, math.pi, (1000, 3))
    p = rng.uniform(-1.0, 1.0, (1000, 3))
    h = 412.9
    for there, back in ((cv.theta1_to_williams_angles, cv.williams_angles_to_theta1),
                        (cv.theta1_to_tutorial_angles_deg, cv.tutorial_angles_deg_to_theta1),
                        (fw.klipper.theta1_to_klipper_angles, fw.klipper.klipper_angles_to_theta1),
                        (cv.clavel_legs_to_paper, cv.paper_legs_to_clavel)):
        np.testing.assert_allclose(back(there(theta1)), theta1, rtol=0, atol=1e-14)
    for there, back in ((cv.p_to_williams_position, cv.williams_position_to_p),
                        (cv.p_to_tutorial_position_mm, cv.tutorial_position_mm_to_p),
                        (lambda q: fw.klipper.p_to_klipper_position_mm(q, h),
                         lambda q: fw.klipper.klipper_position_mm_to_p(q, h)),
                        (cv.p_to_paper_position, cv.paper_position_to_p)):
        np.testing.assert_allclose(back(there(p)), p, rtol=0, atol=1e-15)
    # And from the other side: Williams' and Klipper's angles in (-pi, pi), the tutorial's in (-90, 270).
    theirs = rng.uniform(-math.pi + 1e-9, math.pi, (1000, 3))
    np.testing.assert_allclose(cv.theta1_to_williams_angles(cv.williams_angles_to_theta1(theirs)), theirs, atol=1e-14)
    degrees = rng.uniform(-90 + 1e-9, 270, (1000, 3))
    np.testing.assert_allclose(cv.theta1_to_tutorial_angles_deg(cv.tutorial_angles_deg_to_theta1(degrees)),
                               degrees, rtol=0, atol=1e-12)


def test_conversions_are_the_documented_formulas():
    np.testing.assert_array_equal(cv.williams_position_to_p([1.0, 2.0, 3.0]), [-2.0, 1.0, 3.0])
    np.testing.assert_array_equal(cv.p_to_williams_position([1.0, 2.0, 3.0]), [2.0, -1.0, 3.0])
    np.testing.assert_array_equal(cv.tutorial_position_mm_to_p([1000.0, 2000.0, -3000.0]), [-2.0, 1.0, -3.0])
    np.testing.assert_array_equal(cv.p_to_tutorial_position_mm([1.0, 2.0, -3.0]), [2000.0, -1000.0, -3000.0])
    np.testing.assert_allclose(fw.klipper.klipper_position_mm_to_p([0.0, 0.0, 100.0], 400.0), [0.0, 0.0, -0.3])
    # Klipper's stepper_a arm at 30 deg is clavel's leg 0 along +x.
    np.testing.assert_allclose(fw.klipper.klipper_position_mm_to_p([SQRT3 / 2, 0.5, 0.0], 0.0), [1e-3, 0.0, 0.0],
                               atol=1e-18)
    np.testing.assert_array_equal(cv.williams_angles_to_theta1([0.5, -0.25, math.pi]), [-0.5, 0.25, math.pi])
    np.testing.assert_allclose(cv.theta1_to_tutorial_angles_deg([math.pi / 2, -math.pi / 2, -math.pi / 4]),
                               [270.0, 90.0, 45.0])
    np.testing.assert_array_equal(cv.paper_legs_to_clavel([1.0, 2.0, 3.0]), [1.0, 3.0, 2.0])
    rows = np.arange(9.0).reshape(3, 3)
    np.testing.assert_array_equal(cv.paper_legs_to_clavel(rows, axis=-2), rows[[0, 2, 1]])
    assert cv.PAPER_LEGS == (0, 2, 1)


# -- errors ---------------------------------------------------------------------------------------------------
def test_fixed_leg_conventions_reject_other_leg_angles():
    robot = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8, leg_angles=(0, 2, 4))
    with pytest.raises(clavel.InputError) as info:
        cv.to_williams(robot)
    assert str(info.value).startswith("Williams' parameterisation places the legs at fixed angles, which are "
                                      "clavel's default leg angles 0, 120, 240 deg; this robot's leg_angles are 0.0, ")
    for export in (cv.to_tutorial, cv.to_paper):
        with pytest.raises(clavel.InputError, match="places the legs at fixed angles"):
            export(robot)


def test_to_klipper_needs_a_base_larger_than_the_platform():
    robot = clavel.Delta(base_radius=0.08, platform_radius=0.14, upper_arm=0.3, forearm=0.7)
    with pytest.raises(clavel.InputError, match=r"Klipper needs shoulder_radius = base_radius - platform_radius > 0; "
                                                r"this robot has R = 0.08 m, r = 0.14 m"):
        fw.klipper.to_klipper(robot, 400)
    with pytest.raises(clavel.InputError, match=r"shoulder_height_mm must be a finite number > 0 \(mm\), got -1"):
        fw.klipper.to_klipper(clavel.preset("default"), -1)


def _cfg_error(text: str) -> str:
    with pytest.raises(clavel.InputError) as info:
        fw.klipper.read_klipper(text)
    return str(info.value)


def test_klipper_errors_name_the_line_the_section_and_the_option():
    src = "printer.cfg text"
    assert _cfg_error(KLIPPER_EXAMPLE.replace("rotary_delta", "delta")) == (
        f"{src}:14: [printer] kinematics is 'delta'; clavel reads 'rotary_delta' (a linear delta is kinematics: delta)")
    assert _cfg_error(KLIPPER_EXAMPLE.replace("[printer]", "[print]")) == f"{src}: no [printer] section"
    assert _cfg_error(KLIPPER_EXAMPLE.replace("shoulder_height: 412.900\n", "")) == (
        f"{src}:13: [printer] shoulder_height is missing")
    assert _cfg_error(KLIPPER_EXAMPLE.replace("upper_arm_length: 170.000\n", "")) == (
        f"{src}:2: [stepper_a] upper_arm_length is missing")
    assert _cfg_error(KLIPPER_EXAMPLE.replace("33.900", "abc")) == f"{src}:16: [printer] shoulder_radius: 'abc' is not a number"
    assert _cfg_error(KLIPPER_EXAMPLE.replace("33.900", "-2")) == f"{src}:16: [printer] shoulder_radius: must be positive (got -2 mm)"
    assert _cfg_error(KLIPPER_EXAMPLE.replace("step_pin: PF6", "upper_arm_length: -171")) == (
        f"{src}:8: [stepper_b] upper_arm_length: must be positive (got -171 mm)")
    assert _cfg_error(KLIPPER_EXAMPLE.replace("step_pin: PL3", "lower_arm_length: x")) == (
        f"{src}:11: [stepper_c] lower_arm_length: 'x' is not a number")
    # float() took "1_0" as 10; a value in a config is an ASCII decimal, as in a robot file.
    assert _cfg_error(KLIPPER_EXAMPLE.replace("33.900", "3_3.9")) == f"{src}:16: [printer] shoulder_radius: '3_3.9' is not a number"
    assert _cfg_error("[include base.cfg]\n[printer]\nkinematics: rotary_delta\n") == (
        f"{src}:2: [printer] shoulder_radius is missing (this file includes base.cfg: merge them first)")
    assert _cfg_error("[printer\nkinematics: rotary_delta\n").startswith(f"{src}:1: not a Klipper config: ")
    with pytest.raises(fw.FirmwareConfigError) as info:
        fw.klipper.read_klipper(KLIPPER_EXAMPLE.replace("33.900", "-2"), name="printer.cfg")
    assert (info.value.path, info.value.line, info.value.field) == ("printer.cfg", 16, "printer.shoulder_radius")


def test_klipper_per_arm_lengths_that_agree_are_accepted():
    text = KLIPPER_EXAMPLE.replace("step_pin: PF6", "upper_arm_length: 170\nlower_arm_length: 320.0")
    assert fw.klipper.read_klipper(text).upper_arm_length_mm == 170.0


def test_klipper_save_config_block_overrides(tmp_path):
    text = KLIPPER_EXAMPLE + """
#*# <---------------------- SAVE_CONFIG ---------------------->
#*# DO NOT EDIT THIS BLOCK OR BELOW. The contents are auto-generated.
#*#
#*# [printer]
#*# shoulder_height = 410.5
#*#
#*# [stepper_b]
#*# angle = 151.0
"""
    path = tmp_path / "printer.cfg"
    path.write_text(text, encoding="utf-8")
    cfg = fw.klipper.read_klipper(path)
    assert cfg.shoulder_height_mm == 410.5
    assert cfg.angles_deg == (30.0, 151.0, 270.0)
    assert cfg.shoulder_radius_mm == 33.9
    # A file's messages name the file.
    other = tmp_path / "other.cfg"
    other.write_text(text.replace("rotary_delta", "corexy"), encoding="utf-8")
    with pytest.raises(clavel.InputError) as info:
        fw.klipper.read_klipper(other)
    assert str(info.value).startswith(f"{other}:14: [printer] kinematics is 'corexy'")


def test_importers_reject_non_positive_lengths():
    with pytest.raises(clavel.InputError, match=r"s_B must be a finite number > 0 \(m\), got -1"):
        cv.from_williams(-1, 0.1, 0.3, 0.8)
    with pytest.raises(clavel.InputError, match=r"re must be a finite number > 0 \(mm\), got nan"):
        cv.from_tutorial(400, 100, 100, float("nan"))


# -- robots as built and joint limits: what each exporter drops, and says so -------------------------------------
NOMINAL = clavel.preset("default")
HEAD = """units = { length = "mm", angle = "deg" }
[geometry]
base_radius = 200
platform_radius = 50
upper_arm = 300
forearm = 800
"""
# Every kind of per-leg difference, and joint limits.
EVERYTHING = HEAD + """[legs.1]
base_radius = 201
platform_radius = 49.5
[legs.2]
upper_arm = 299
zero_offset = 0.35
[legs.3]
forearm = 801.5
leg_angle = 241
shoulder_offset = [0.4, -0.2, 0.1]
platform_joint_offset = [0, 0.3, 0]
axis_tilt = [0.5, 0]
[limits]
actuator_range = [-40, 95]
elbow_cone = 35
[limits.2]
actuator_range = [-38, 95]
"""
EVERY_DIFFERENCE = [(1, "base_radius"), (1, "platform_radius"), (2, "upper_arm"), (2, "zero_offset"), (3, "forearm"),
                    (3, "leg_angle"), (3, "shoulder_offset"), (3, "platform_joint_offset"), (3, "axis_tilt")]
EVERY_LIMIT = [(1, "limits.actuator_range"), (2, "limits.actuator_range"), (3, "limits.actuator_range"),
               (None, "limits.elbow_cone")]
FIXED = [(cv.to_paper, "paper", "the paper's parameters", "m"),
         (cv.to_williams, "williams", "Williams' parameterisation", "m"),
         (cv.to_tutorial, "tutorial", "the tutorial code's parameters", "mm")]


def _exported(export, *args):
    """export(*args) and the warnings it gave, which must all be DroppedParameterWarnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = export(*args)
    assert all(issubclass(w.category, DroppedParameterWarning) for w in caught), [str(w.message) for w in caught]
    return result, [w.message for w in caught]


def test_ideal_robots_export_without_warnings(robot_default_and_desktop):
    robot = robot_default_and_desktop
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cv.to_paper(robot), cv.to_williams(robot), cv.to_tutorial(robot), fw.klipper.to_klipper(robot, 500)
        # The paper's robot written as general legs, every leg nominal: nothing to drop either.
        general = clavel.Delta.from_legs(robot.legs, nominal=robot)
        cv.to_paper(general), cv.to_williams(general), cv.to_tutorial(general)
        assert fw.klipper.to_klipper(general, 500) == fw.klipper.to_klipper(robot, 500)


@pytest.mark.parametrize("export, target, who, unit", FIXED, ids=[f[1] for f in FIXED])
def test_fixed_leg_exporters_write_the_nominal_robot_and_name_the_dropped_difference(export, target, who, unit):
    robot = NOMINAL.as_built(forearm=[None, 0.801, None])
    result, (warning,) = _exported(export, robot)
    assert result == export(NOMINAL)  # the nominal robot, not an average of the legs
    shown = "0.801 m" if unit == "m" else "801 mm"
    nominal = "0.8 m" if unit == "m" else "800 mm"
    assert str(warning) == f"{who}: leg 2 forearm {shown} differs from the nominal {nominal}: written as {nominal}"
    assert (warning.target, warning.leg, warning.field, warning.value, warning.written) == (target, 2, "forearm",
                                                                                            0.801, 0.8)


@pytest.mark.parametrize("export, target, who, unit", FIXED, ids=[f[1] for f in FIXED])
def test_fixed_leg_exporters_name_every_difference_and_every_limit(export, target, who, unit):
    robot = rf.loads_robot(EVERYTHING)
    result, warned = _exported(export, robot)
    assert result == export(robot.nominal.without_limits())
    assert [(w.leg, w.field) for w in warned] == EVERY_DIFFERENCE + EVERY_LIMIT
    assert all(str(w).startswith(f"{who}: ") for w in warned)
    text = [str(w) for w in warned]
    assert f"{who}: leg 3 leg_angle 241 deg differs from the nominal 240 deg: written as 240 deg" in text
    assert f"{who}: leg 3 axis_tilt [0.5, 0] deg differs from the nominal [0, 0] deg: written as [0, 0] deg" in text
    assert f"{who}: leg 2 limits.actuator_range [-38, 95] deg has no equivalent there: dropped" in text
    assert f"{who}: every leg's limits.elbow_cone 35 deg has no equivalent there: dropped" in text


def test_klipper_writes_per_stepper_lengths_and_angles_and_drops_the_rest():
    # A robot as built takes the calibration's path (one path to Klipper's settings): each leg
    # read as Klipper's, the common radius and height their means, what is left one warning each.
    from clavel.calibration.klipper import klipper_settings

    robot = rf.loads_robot(EVERYTHING)
    text, warned = _exported(fw.klipper.to_klipper, robot, 400)
    assert text == klipper_settings(robot, shoulder_height_mm=400).text
    fields = [(w.leg, w.field) for w in warned]
    assert fields[-len(EVERY_LIMIT):] == EVERY_LIMIT
    assert {(1, "shoulder_radius"), (2, "zero_offset"), (3, "shoulder_height"), (3, "shoulder_axial"),
            (3, "axis_tilt")} <= set(fields)
    # What Klipper holds is written: the per-stepper lengths and the angle, as the file gives them.
    assert "upper_arm_length: 299.0\n" in text.split("[stepper_b]")[1]
    assert "angle: 271.0\n" in text.split("[stepper_c]")[1] and "lower_arm_length: 801.5\n" in text
    text_of = {(w.leg, w.field): str(w) for w in warned}
    assert "give the printer.cfg being updated" in text_of[(2, "zero_offset")]


def test_klipper_takes_the_mean_shoulder_radius_of_the_legs():
    # Legs of R - r = 151, 150, 150 mm: Klipper's one shoulder_radius is their mean, 150.333333
    # (six decimals), and each leg's distance from it is named.
    robot = rf.loads_robot(HEAD + "[legs.1]\nbase_radius = 201\n")
    text, warned = _exported(fw.klipper.to_klipper, robot, 400)
    assert "shoulder_radius: 150.333333\n" in text and "shoulder_height: 400.0\n" in text
    assert [(w.leg, w.field) for w in warned] == [(1, "shoulder_radius"), (2, "shoulder_radius"),
                                                  (3, "shoulder_radius")]
    assert "+0.6667 mm from the common shoulder_radius" in str(warned[0])


def test_klipper_writes_a_printer_cfgs_endstops_and_minimum_z_back():
    cfg = fw.klipper.read_klipper(KLIPPER_EXAMPLE.replace("[stepper_b]", "position_endstop: 252.5\n[stepper_b]")
                                  .replace("[printer]", "[printer]\nminimum_z_position: -3.25"))
    assert cfg.position_endstop_mm == (252.5, 252.5, 252.5) and cfg.minimum_z_position_mm == -3.25
    robot, height = fw.klipper.from_klipper(cfg)
    text = fw.klipper.to_klipper(robot, height, cfg)
    assert fw.klipper.read_klipper(text) == cfg  # the block read back is the printer.cfg's settings


def test_klipper_round_trips_a_robot_it_can_express_bit_for_bit():
    robot = rf.loads_robot(HEAD + "[legs.2]\nupper_arm = 301.25\nleg_angle = 118.5\n[legs.3]\nforearm = 799\n")
    text, warned = _exported(fw.klipper.to_klipper, robot, 612.5)
    assert warned == []
    back, _ = fw.klipper.from_klipper(text, platform_radius=robot.platform_radius)
    assert [_leg_bits(leg) for leg in back.legs] == [_leg_bits(leg) for leg in robot.legs]
    assert back.nominal.upper_arm == 0.3 and back.nominal.forearm == 0.8  # stepper_a's


def _leg_bits(leg):
    return [float(x).hex() for k in ("shoulder", "axis", "zero_direction", "upper_arm", "forearm", "platform_joint")
            for x in np.ravel(getattr(leg, k))]


KLIPPER_ARMS = KLIPPER_EXAMPLE.replace("step_pin: PF6", "upper_arm_length: 175.5").replace(
    "step_pin: PL3", "lower_arm_length: 318.25\nangle: 271.5")


def test_klipper_per_arm_lengths_give_a_robot_as_built():
    cfg = fw.klipper.read_klipper(KLIPPER_ARMS)
    assert cfg.upper_arm_lengths_mm == (170.0, 175.5, 170.0) and cfg.lower_arm_lengths_mm == (320.0, 320.0, 318.25)
    assert cfg.upper_arm_length_mm == 170.0 and cfg.angles_deg == (30.0, 150.0, 271.5)
    robot, height = fw.klipper.from_klipper(cfg, platform_radius=0.03)
    assert not robot.is_ideal and height == 412.9
    assert [leg.upper_arm for leg in robot.legs] == [0.17, 0.1755, 0.17]
    assert [leg.forearm for leg in robot.legs] == [0.32, 0.32, 0.31825]
    assert (robot.nominal.upper_arm, robot.nominal.forearm) == (0.17, 0.32)  # stepper_a's
    assert robot.legs[2] == Leg.ideal(robot.base_radius, 0.03, 0.17, 0.31825, rf.deg_to_rad("241.5"))
    # And back: the same settings, without a warning.
    text, warned = _exported(fw.klipper.to_klipper, robot, cfg.shoulder_height_mm)
    assert warned == [] and fw.klipper.read_klipper(text) == cfg


def test_klipper_per_arm_ik_agrees_with_clavel(sample_poses):
    cfg = fw.klipper.read_klipper(KLIPPER_ARMS)
    robot, height = fw.klipper.from_klipper(cfg, platform_radius=0.03)
    s = sample_poses(robot, 2000, theta_range=(-1.3, 1.0), min_leg_measure=1e-2, min_det=1e-2)
    p = s.p[s.p[:, 2] < -0.01][:300]
    assert len(p) >= 100
    xyz = fw.klipper.p_to_klipper_position_mm(p, height)
    theirs = klipper_ik(33.9, height, cfg.upper_arm_lengths_mm, cfg.lower_arm_lengths_mm, cfg.angles_deg, xyz)
    np.testing.assert_allclose(fw.klipper.klipper_angles_to_theta1(theirs), robot.ik(p), rtol=0, atol=TOL)
    # The nominal robot (stepper_a's arms everywhere) does not: the per-arm values reached the robot.
    assert np.abs(robot.nominal.ik(p) - robot.ik(p)).max() > 1e-3


def test_klipper_config_per_stepper_lengths_are_checked():
    with pytest.raises(clavel.InputError, match=r"upper_arm_lengths_mm must be three lengths \(stepper_a, b, c\), "
                                                r"the first 170 \(stepper_a's\); got \(171, 170, 170\)"):
        fw.klipper.KlipperConfig(33.9, 412.9, 170, 320, upper_arm_lengths_mm=(171, 170, 170))




def _mm6(draw, low: float, high: float) -> str:
    """A length in mm with six decimals, as an owner writes it, in [low, high] mm."""
    return str(Decimal(draw(st.integers(min_value=int(low * 1e6), max_value=int(high * 1e6)))).scaleb(-6))


@st.composite
def _klipper_robots(draw, decimals: bool = True) -> clavel.Delta:
    """Robots as built that Klipper expresses: per leg its own lengths and angle, one R and r;
    with ``decimals``, every number a decimal of six places (mm, degrees), as a printer.cfg has them."""
    if decimals:
        r_mm, diff_mm = _mm6(draw, 5, 200), _mm6(draw, 5, 200)
        r = float(Decimal(r_mm).scaleb(-3))
        R = float(Decimal(repr(r)) + Decimal(diff_mm).scaleb(-3))
        arms = [(float(Decimal(_mm6(draw, 100, 600)).scaleb(-3)), float(Decimal(_mm6(draw, 700, 1500)).scaleb(-3)))
                for _ in range(3)]
        angles = [rf.deg_to_rad(Decimal(d) + Decimal(draw(st.integers(-400000, 400000))).scaleb(-6))
                  for d in (0, 120, 240)]
    else:
        scale = draw(st.floats(min_value=1e-1, max_value=10.0))
        R = scale * draw(st.floats(min_value=0.5, max_value=3.0))
        r = R * draw(st.floats(min_value=0.05, max_value=0.9))
        arms = [(scale * draw(st.floats(min_value=0.5, max_value=3.0)),
                 scale * draw(st.floats(min_value=1.0, max_value=6.0))) for _ in range(3)]
        angles = [phi + draw(st.floats(min_value=-0.4, max_value=0.4)) for phi in clavel.DEFAULT_LEG_ANGLES]
    nominal_at_legs = draw(st.booleans())
    try:
        nominal = clavel.Delta(R, r, *arms[0], angles if nominal_at_legs else None)
        legs = [Leg.ideal(R, r, a, b, phi) for (a, b), phi in zip(arms, angles)]
        return clavel.Delta.from_legs(legs, nominal=nominal)
    except clavel.GeometryError:
        assume(False)


@given(_klipper_robots(), st.integers(min_value=1_000_000, max_value=10_000_000_000))
def test_klipper_round_trip_of_robots_as_built_is_exact(robot, height_nm):
    # Settings of six decimals (as an owner writes them) come back bit for bit.
    height = float(Decimal(height_nm).scaleb(-6))
    text, warned = _exported(fw.klipper.to_klipper, robot, height)
    assert warned == []
    back, h = fw.klipper.from_klipper(text, platform_radius=robot.platform_radius)
    assert [_leg_bits(leg) for leg in back.legs] == [_leg_bits(leg) for leg in robot.legs] and h == height


@given(_klipper_robots(decimals=False), st.floats(min_value=1.0, max_value=1e4))
def test_klipper_settings_of_any_robot_as_built_are_within_their_last_decimal(robot, height):
    # Any lengths: written to six decimals (mm, degrees), read back within half the last one.
    text, warned = _exported(fw.klipper.to_klipper, robot, height)
    assert warned == []
    back, h = fw.klipper.from_klipper(text, platform_radius=robot.platform_radius)
    assert abs(h - height) <= 5e-7 * (1 + 1e-9)
    for got, want in zip(back.legs, robot.legs):
        assert abs(got.upper_arm - want.upper_arm) <= 5.01e-10 and abs(got.forearm - want.forearm) <= 5.01e-10
        (gx, gy, _), (wx, wy, _) = got.shoulder, want.shoulder
        turn = math.degrees(math.remainder(math.atan2(gy, gx) - math.atan2(wy, wx), 2 * math.pi))
        assert abs(turn) <= 5e-7 * 1.01  # the angle to six decimals of a degree
