"""Where a firmware computes this robot otherwise than clavel, and the warnings that say so
(clavel.firmware.rrf.warn_unequal_arms and warn_past_ninety, clavel.firmware.pose_warnings):

- RepRapFirmware's ForwardTransform takes tower A's arm length for every elbow's height;
- RepRapFirmware's Transform (its inverse) takes an arcsine: it cannot give an arm past +-90 deg;
- Klipper's forward transform (rotary_delta.py's elbows, then mathutil.trilateration) takes the
  sphere point on the side of -(ex x ey): the other assembly once the elbows' triangle turns over.

Each firmware's transform is written here from its source (RotaryDeltaKinematics.cpp,
Klipper's mathutil.trilateration), in double precision, in its own frame and units.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel import cli
from clavel import conventions as cv
from clavel import firmware as fw
from clavel.firmware import rrf

EXAMPLES = Path(__file__).resolve().parent.parent.parent / "examples"
UNEQUAL = "M669 K10 U100:104:97 L220 H250 R50\n"
EQUAL = "M669 K10 U100 L220 H250 R50\n"


def run(argv, capsys):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# -- RepRapFirmware, from RotaryDeltaKinematics.cpp (bed frame, mm, degrees) -----------------------
def rrf_forward(cfg, angles_deg, own_arm_heights=False):
    """ForwardTransform: the elbows (posAZ..posCZ with armLengths[A], as published), then the
    quadratic in z of its PQRST; own_arm_heights: each elbow with its own arm (corrected)."""
    towers = [-150.0 + cfg.X, -30.0 + cfg.Y, 90.0 + cfg.Z]
    pos = []
    for k in range(3):
        t = math.radians(angles_deg[k])
        c, s = math.cos(math.radians(towers[k])), math.sin(math.radians(towers[k]))
        horizontal = cfg.R + cfg.U[k] * math.cos(t)
        arm = cfg.U[k] if own_arm_heights else cfg.U[0]
        pos.append((horizontal * c, horizontal * s, cfg.H[k] + arm * math.sin(t)))
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = pos
    rod2 = [v * v for v in cfg.L]
    da2, db2, dc2 = ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz, cx * cx + cy * cy + cz * cz
    P = (bx * cy - ax * cy - cx * by + ax * by + cx * ay - bx * ay) * 2
    Q = ((by - ay) * cz + (ay - cy) * bz + (cy - by) * az) * 2
    R = ((bx - ax) * cz + (ax - cx) * bz + (cx - bx) * az) * 2
    S = (rod2[0] - rod2[1] + db2 - da2) * cy + (rod2[2] - rod2[0] + da2 - dc2) * by + (rod2[1] - rod2[2] + dc2 - db2) * ay
    T = (rod2[0] - rod2[1] + db2 - da2) * cx + (rod2[2] - rod2[0] + da2 - dc2) * bx + (rod2[1] - rod2[2] + dc2 - db2) * ax
    A = P * P + Q * Q + R * R
    half_b = P * R * ay - P * P * az - P * Q * ax + R * T + Q * S
    C = S * S + T * T + (T * ay - S * ax) * P * 2 + (da2 - rod2[0]) * P * P
    z = (-half_b - math.sqrt(half_b * half_b - A * C)) / A
    return np.array([(Q * z + S) / P, -(R * z + T) / P, z])


def rrf_transform(cfg, xyz, k):
    """Transform: tower k's arm angle (degrees) of the head at xyz (bed frame, mm)."""
    tower = math.radians([-150.0 + cfg.X, -30.0 + cfg.Y, 90.0 + cfg.Z][k])
    x = xyz[0] * math.cos(tower) + xyz[1] * math.sin(tower)
    y = xyz[1] * math.cos(tower) - xyz[0] * math.sin(tower)
    r_minus_x, h_minus_z = cfg.R - x, cfg.H[k] - xyz[2]
    a, b = 2 * cfg.U[k] * r_minus_x, 2 * cfg.U[k] * h_minus_z
    c = cfg.L[k] ** 2 - cfg.U[k] ** 2 - (h_minus_z ** 2 + r_minus_x ** 2 + y * y)
    sin_theta = (b * c - a * math.sqrt(a * a + b * b - c * c)) / (a * a + b * b)
    return math.degrees(math.asin(sin_theta))


def poses_of(robot, count, seed):
    """Reachable poses (clavel's frame, m) of the robot's workspace, knee out."""
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-0.12, 0.12, count), rng.uniform(-0.12, 0.12, count),
                         rng.uniform(-0.3, -0.12, count)])
    _, status = robot.ik(p, return_status=True)
    return p[status == 0]


def test_rrfs_forward_transform_with_equal_arms_is_clavels_and_its_y_is_right():
    cfg = rrf.read_rrf(EQUAL)
    robot, h = rrf.from_rrf(cfg)
    conv = cv.convention("rrf")
    p = poses_of(robot, 300, 1)
    assert len(p) > 100
    theta = robot.ik(p)
    for q, t in zip(p, theta):
        bed = conv.p_to_position(q, h / 1000) * 1000
        # RRF 3.3beta2 on writes y = -(R z + T) / P: its forward is its inverse's.
        np.testing.assert_allclose(rrf_forward(cfg, np.degrees(conv.theta1_to_angles(t))), bed, atol=1e-8)
    np.testing.assert_allclose(rrf.forward_transform(robot, theta), p, atol=1e-12)


def test_rrfs_forward_transform_with_unequal_arms_is_the_published_codes_and_how_far_off():
    cfg = rrf.read_rrf(UNEQUAL)
    robot, h = rrf.from_rrf(cfg)
    conv = cv.convention("rrf")
    p = poses_of(robot, 300, 2)
    theta = robot.ik(p)
    ours = rrf.forward_transform(robot, theta)
    errors = []
    for q, t, o in zip(p, theta, ours):
        angles = np.degrees(conv.theta1_to_angles(t))
        bed = conv.p_to_position(q, h / 1000) * 1000
        np.testing.assert_allclose(rrf_forward(cfg, angles, own_arm_heights=True), bed, atol=1e-8)
        np.testing.assert_allclose(conv.p_to_position(o, h / 1000) * 1000, rrf_forward(cfg, angles), atol=1e-8)
        errors.append(np.linalg.norm(rrf_forward(cfg, angles) - bed))
    assert max(errors) > 1.0  # millimetres: the defect is there
    # The worst case over the sampled workspace is what RRF's own code gives there.
    worst, at = rrf.worst_forward_error_mm(robot)
    t_at = robot.ik(at)
    bed_at = conv.p_to_position(at, h / 1000) * 1000
    assert worst == pytest.approx(np.linalg.norm(rrf_forward(cfg, np.degrees(t_at)) - bed_at), rel=1e-9)
    assert worst >= max(errors) - 1e-9 or worst > 1.0
    assert rrf.worst_forward_error_mm(rrf.from_rrf(EQUAL).robot) == (0.0, None)


def test_the_unequal_arms_warning_on_reading_writing_and_workspace(tmp_path, capsys):
    (tmp_path / "config.g").write_text(UNEQUAL, encoding="utf-8")
    worst, _ = rrf.worst_forward_error_mm(rrf.from_rrf(UNEQUAL).robot)
    code, out, err = run(["ik", "--robot", tmp_path / "config.g", "--convention", "rrf", "0", "0", "60"], capsys)
    assert code == 0
    assert f"forward transform takes tower A's arm length for every elbow: with arms U100:104:97 mm" in err
    assert f"off by up to {worst:.3g} mm over the reachable workspace" in err
    with pytest.warns(fw.FirmwareWarning, match="tower A's arm length"):
        rrf.to_rrf(rrf.from_rrf(UNEQUAL).robot, 250.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rrf.to_rrf(rrf.from_rrf(EQUAL).robot, 250.0)


def test_rrfs_inverse_past_ninety_degrees_is_another_angle_and_warned(tmp_path, capsys):
    cfg = rrf.read_rrf(EQUAL)
    robot, h = rrf.from_rrf(cfg)
    conv = cv.convention("rrf")
    rng = np.random.default_rng(5)
    found = within = 0
    for _ in range(4000):
        t = np.radians([rng.uniform(92, 140), rng.uniform(-60, 20), rng.uniform(-60, 20)])
        try:
            p = robot.fk(t)
        except clavel.ClavelError:
            continue
        back, status = robot.ik(p, return_status=True)
        if status != 0 or not np.allclose(back, t, atol=1e-9):
            continue  # not this pose's knee-out angles
        bed = conv.p_to_position(p, h / 1000) * 1000
        firmware = [rrf_transform(cfg, bed, k) for k in range(3)]
        # RRF drives arm A to the angle mirrored about 90 deg (the arcsine's).
        assert firmware[0] == pytest.approx(180 - math.degrees(t[0]), abs=1e-8)
        np.testing.assert_allclose(firmware[1:], np.degrees(t[1:]), atol=1e-8)
        found += 1
        if found == 1:
            first = bed
    assert found > 5
    # Within +-90 deg RRF's inverse is clavel's.
    for p in poses_of(robot, 100, 6):
        bed = conv.p_to_position(p, h / 1000) * 1000
        t = np.degrees(robot.ik(p))
        firmware = [rrf_transform(cfg, bed, k) for k in range(3)]
        if np.all(np.abs(t) < 90):
            np.testing.assert_allclose(firmware, t, atol=1e-8)
            within += 1
        else:  # below -90 deg too: the angle mirrored about -90 deg
            mirrored = np.where(np.abs(t) > 90, np.sign(t) * 180 - t, t)
            np.testing.assert_allclose(firmware, mirrored, atol=1e-8)
    assert within > 20
    (tmp_path / "config.g").write_text(EQUAL, encoding="utf-8")
    code, out, err = run(["ik", "--robot", tmp_path / "config.g", "--convention", "rrf",
                          *[f"{v:.6f}" for v in first]], capsys)
    assert code == 0, err
    assert "RepRapFirmware's inverse kinematics gives arm angles in -90..90 degrees only" in err
    assert "the first: tower A at" in err


# -- Klipper, from rotary_delta.py and mathutil.trilateration (clavel's frame turned, m) -----------
def klipper_position(robot, theta1):
    """calc_position: the elbows at shoulder_radius + upper_arm cos(angle) along each arm, height
    upper_arm sin(angle); trilateration with ez = ex x ey and z = -sqrt (no flip)."""
    n = robot.nominal
    spheres = []
    for i, leg in enumerate(robot.legs):
        rho = (n.base_radius - n.platform_radius) + leg.upper_arm * math.cos(theta1[i])
        spheres.append(np.array([rho * math.cos(n.leg_angles[i]), rho * math.sin(n.leg_angles[i]),
                                 leg.upper_arm * math.sin(theta1[i])]))
    s1, s2, s3 = spheres
    r2 = [leg.forearm ** 2 for leg in robot.legs]
    s21, s31 = s2 - s1, s3 - s1
    d = math.sqrt(s21 @ s21)
    ex = s21 / d
    i = ex @ s31
    vect_ey = s31 - ex * i
    ey = vect_ey / math.sqrt(vect_ey @ vect_ey)
    ez = np.cross(ex, ey)
    j = ey @ s31
    x = (r2[0] - r2[1] + d * d) / (2 * d)
    y = (r2[0] - r2[2] - x * x + (x - i) ** 2 + j * j) / (2 * j)
    z = -math.sqrt(r2[0] - x * x - y * y)
    return s1 + ex * x + ey * y + ez * z


def test_klippers_forward_transform_turns_over_where_clavel_says_and_warns(capsys):
    printer = EXAMPLES / "klipper-printer.cfg"
    robot = clavel.load_robot(printer)
    rng = np.random.default_rng(9)
    counts = {True: 0, False: 0}
    first = None
    for t in np.radians(rng.uniform([-60, -60, 60], [60, 60, 175], size=(3000, 3))):
        try:
            p = robot.fk(t)
        except clavel.ClavelError:
            continue
        with np.errstate(invalid="ignore"):
            k = klipper_position(robot, t)
        if not np.all(np.isfinite(k)):
            continue
        over = bool(fw.klipper_turned_over(robot, t))
        if over:
            assert np.linalg.norm(k - p) > 1e-3  # the other assembly
            first = t if first is None else first
        else:
            np.testing.assert_allclose(k, p, atol=1e-9)
        counts[over] += 1
    assert counts[True] > 20 and counts[False] > 20
    code, out, err = run(["fk", "--robot", printer, "--convention", "klipper", "--angles", "deg",
                          *[f"{v:.6f}" for v in np.degrees(first)]], capsys)
    assert code == 0, err
    assert "Klipper's forward transform (the position it reports, after homing and in M114) gives the other" in err
    code, out, err = run(["fk", "--robot", printer, "--convention", "klipper", "--angles", "deg", "-20", "-30", "-10"],
                         capsys)
    assert code == 0 and "warning" not in err
