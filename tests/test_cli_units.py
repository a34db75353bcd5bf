"""Issue 11 ("Speak the user's robot"): units that travel with the data, conventions on the command
line, firmware configs as robot files, .npy output, exact numbers, forgiving CSV, named options,
``--version`` and the API's ``load_robot``. Each test below is one defect of the issue's list (it
failed before the change) or one item of what it asked to build.
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
import typing
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel import cli
from clavel import firmware as fw

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
KLIPPER_CFG = (EXAMPLES / "klipper-printer.cfg").read_text(encoding="utf-8")


def run(argv, capsys):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def csv_rows(text: str) -> list[list[str]]:
    return list(csv.reader(io.StringIO(text)))


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "printer.cfg").write_text(KLIPPER_CFG, encoding="utf-8")
    return tmp_path


# -- 1. units travel with the data ---------------------------------------------------------------------------
def test_a_robot_files_units_are_the_default_units_of_the_pose_commands(here, capsys):
    code, toml, _ = run(["convert", "--from", "klipper", "printer.cfg", "--to", "toml", "--units", "mm"], capsys)
    assert code == 0
    (here / "kl.toml").write_text(toml, encoding="utf-8")
    code, out, err = run(["ik", "--robot", "kl.toml", "--format", "csv", "0", "0", "-350"], capsys)
    assert (code, err) == (0, "")
    rows = csv_rows(out)
    assert rows[0][:4] == ["x_mm", "y_mm", "z_mm", "theta1_1_deg"]  # the output says its units
    robot = clavel.load_robot("kl.toml")
    # Degrees printed so that they read back to the same radians.
    np.testing.assert_array_equal(np.radians([float(x) for x in rows[1][3:6]]), robot.ik([0, 0, -0.35]))
    # --units still decides when given.
    code, out, _ = run(["ik", "--robot", "kl.toml", "--units", "m", "--format", "csv", "0", "0", "-0.35"], capsys)
    assert code == 0 and csv_rows(out)[1][3:6] == rows[1][3:6]


def test_a_csv_header_with_units_is_honoured(here, capsys):
    (here / "mm.csv").write_text("x_mm,y_mm,z_mm\n50,-20,-700\n", encoding="utf-8")
    (here / "m.csv").write_text("x,y,z\n0.05,-0.02,-0.7\n", encoding="utf-8")
    code, mm, err = run(["ik", "--input", "mm.csv", "--format", "csv"], capsys)
    assert (code, err) == (0, "")
    _, m, _ = run(["ik", "--input", "m.csv", "--format", "csv"], capsys)
    assert csv_rows(mm)[0][:3] == ["x_mm", "y_mm", "z_mm"]
    assert csv_rows(mm)[1][3:] == csv_rows(m)[1][3:]
    # Angles too: a header theta1_1_rad is radians although the default is degrees.
    (here / "rad.csv").write_text("theta1_1_rad,theta1_2_rad,theta1_3_rad\n-0.2,-0.3,-0.1\n", encoding="utf-8")
    code, out, _ = run(["fk", "--input", "rad.csv", "--format", "csv"], capsys)
    assert code == 0
    p = [float(x) for x in csv_rows(out)[1][3:6]]
    np.testing.assert_array_equal(p, clavel.preset("default").fk([-0.2, -0.3, -0.1]))


def test_a_conflict_between_a_header_an_option_and_a_robot_file_is_an_error_naming_both(here, capsys):
    (here / "mm.csv").write_text("x_mm,y_mm,z_mm\n50,-20,-700\n", encoding="utf-8")
    code, out, err = run(["ik", "--input", "mm.csv", "--units", "m"], capsys)
    assert (code, out) == (2, "")
    assert err == ("clavel: error: mm.csv:1: the header's column 'x_mm' is in millimetres, but --units m says "
                   "metres; make them agree (or drop the unit from one)\n")
    (here / "m.csv").write_text("x_m,y_m,z_m\n0.05,-0.02,-0.7\n", encoding="utf-8")
    code, out, err = run(["ik", "--input", "m.csv", "--robot", "printer.cfg"], capsys)
    assert (code, out) == (2, "")
    assert err == ("clavel: error: m.csv:1: the header's column 'x_m' is in metres, but the Klipper config "
                   "printer.cfg (in mm) says millimetres; make them agree (or drop the unit from one)\n")
    # Columns that disagree among themselves, and a unit of the wrong kind.
    (here / "mixed.csv").write_text("x_m,y_mm,z_m\n0,0,-0.7\n", encoding="utf-8")
    assert run(["ik", "--input", "mixed.csv"], capsys)[2] == (
        "clavel: error: mixed.csv:1: the header's columns 'x_m' and 'y_mm' give different units (m and mm)\n")
    (here / "deg.csv").write_text("x_deg,y_deg,z_deg\n0,0,-0.7\n", encoding="utf-8")
    assert run(["ik", "--input", "deg.csv"], capsys)[2] == (
        "clavel: error: deg.csv:1: column 'x_deg': the unit deg is not a length (m, mm)\n")


def test_the_output_of_a_convention_says_its_frame_and_a_header_in_another_frame_is_an_error(here, capsys):
    code, out, _ = run(["fk", "--robot", "printer.cfg", "--convention", "klipper", "--format", "csv",
                        "--output", "p.csv", "-30", "-30", "-30"], capsys)
    assert code == 0
    header = (here / "p.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header.startswith("theta1_1_klipper_deg,theta1_2_klipper_deg,theta1_3_klipper_deg,x_klipper_mm,")
    (here / "xyz.csv").write_text("\n".join(
        ",".join(row[3:6]) for row in csv_rows((here / "p.csv").read_text(encoding="utf-8"))) + "\n", encoding="utf-8")
    code, _, err = run(["ik", "--robot", "printer.cfg", "--input", "xyz.csv"], capsys)
    assert code == 2 and "is in Klipper's frame, but the default convention clavel says clavel's; give " \
                          "--convention klipper" in err
    code, out, err = run(["ik", "--robot", "printer.cfg", "--input", "xyz.csv", "--convention", "klipper",
                          "--format", "csv"], capsys)
    assert (code, err) == (0, "")
    np.testing.assert_allclose([float(x) for x in csv_rows(out)[1][3:6]], [-30.0] * 3, rtol=0, atol=1e-9)


# -- 2. conventions on the command line --------------------------------------------------------------------
def tutorial_forward(f, e, rf, re, theta_deg):
    """The tutorial code's delta_calcForward, written from its published formulas (degrees in,
    the effector centre (x0, y0, z0) out, in the lengths' unit)."""
    tan30, tan60, sin30 = 1 / math.sqrt(3), math.sqrt(3), 0.5
    t = (f - e) * tan30 / 2
    th = [math.radians(v) for v in theta_deg]
    y1, z1 = -(t + rf * math.cos(th[0])), -rf * math.sin(th[0])
    y2 = (t + rf * math.cos(th[1])) * sin30
    x2, z2 = y2 * tan60, -rf * math.sin(th[1])
    y3 = (t + rf * math.cos(th[2])) * sin30
    x3, z3 = -y3 * tan60, -rf * math.sin(th[2])
    dnm = (y2 - y1) * x3 - (y3 - y1) * x2
    w1, w2, w3 = y1 * y1 + z1 * z1, x2 * x2 + y2 * y2 + z2 * z2, x3 * x3 + y3 * y3 + z3 * z3
    a1 = (z2 - z1) * (y3 - y1) - (z3 - z1) * (y2 - y1)
    b1 = -((w2 - w1) * (y3 - y1) - (w3 - w1) * (y2 - y1)) / 2
    a2 = -(z2 - z1) * x3 + (z3 - z1) * x2
    b2 = ((w2 - w1) * x3 - (w3 - w1) * x2) / 2
    a = a1 * a1 + a2 * a2 + dnm * dnm
    b = 2 * (a1 * b1 + a2 * (b2 - y1 * dnm) - z1 * dnm * dnm)
    c = (b2 - y1 * dnm) ** 2 + b1 * b1 + dnm * dnm * (z1 * z1 - re * re)
    d = b * b - 4 * a * c
    assert d >= 0
    z0 = -0.5 * (b + math.sqrt(d)) / a
    return (a1 * z0 + b1) / dnm, (a2 * z0 + b2) / dnm, z0


def _tutorial_angle_yz(f, e, rf, re, x0, y0, z0):
    """The tutorial code's delta_calcAngleYZ (exact tan 30 where its code writes 0.57735)."""
    tan30 = 1 / math.sqrt(3)
    y1 = -0.5 * tan30 * f
    y0 -= 0.5 * tan30 * e
    a = (x0 * x0 + y0 * y0 + z0 * z0 + rf * rf - re * re - y1 * y1) / (2 * z0)
    b = (y1 - y0) / z0
    d = -(a + b * y1) ** 2 + rf * (b * b * rf + rf)
    assert d >= 0
    yj = (y1 - a * b - math.sqrt(d)) / (b * b + 1)
    zj = a + b * yj
    return 180 * math.atan(-zj / (y1 - yj)) / math.pi + (180 if yj > y1 else 0)


def tutorial_inverse(f, e, rf, re, x0, y0, z0):
    """The tutorial code's delta_calcInverse: leg 1 as given, legs 2 and 3 in the frame turned by
    +120 and -120 degrees."""
    c, s = -0.5, math.sqrt(3) / 2
    return (_tutorial_angle_yz(f, e, rf, re, x0, y0, z0),
            _tutorial_angle_yz(f, e, rf, re, x0 * c + y0 * s, y0 * c - x0 * s, z0),
            _tutorial_angle_yz(f, e, rf, re, x0 * c - y0 * s, y0 * c + x0 * s, z0))


TUTORIAL = dict(f=457.3, e=115.0, rf=112.0, re=232.0)


def test_fk_in_the_tutorial_convention_is_the_tutorial_codes_forward_kinematics(here, capsys):
    code, toml, _ = run(["convert", "--from", "tutorial", "--f", 457.3, "--e", 115, "--rf", 112, "--re", 232,
                         "--to", "toml", "--units", "mm"], capsys)
    (here / "tut.toml").write_text(toml, encoding="utf-8")
    theirs = tutorial_forward(**TUTORIAL, theta_deg=(10, 20, 30))
    code, out, err = run(["fk", "--robot", "tut.toml", "--convention", "tutorial", "--format", "csv",
                          "10", "20", "30"], capsys)
    assert (code, err) == (0, "")
    rows = csv_rows(out)
    assert rows[0][3:6] == ["x_tutorial_mm", "y_tutorial_mm", "z_tutorial_mm"]
    np.testing.assert_allclose([float(x) for x in rows[1][3:6]], theirs, rtol=0, atol=1e-9)
    # Without the convention it is clavel's frame and sense: a different pose, as the issue found.
    code, out, _ = run(["fk", "--robot", "tut.toml", "--format", "csv", "10", "20", "30"], capsys)
    assert not np.allclose([float(x) for x in csv_rows(out)[1][3:6]], theirs, atol=1.0)
    # And the way back: ik in the tutorial's convention is the tutorial code's inverse.
    x0, y0, z0 = theirs
    code, out, _ = run(["ik", "--robot", "tut.toml", "--convention", "tutorial", "--format", "csv",
                        repr(x0), repr(y0), repr(z0)], capsys)
    np.testing.assert_allclose([float(x) for x in csv_rows(out)[1][3:6]], [10, 20, 30], rtol=0, atol=1e-9)


def test_fk_help_and_convert_from_tutorial_say_the_frames_differ(capsys):
    _, out, _ = run(["fk", "--help"], capsys)
    assert "--convention" in out and "tutorial" in out
    code, _, err = run(["convert", "--from", "tutorial", "--f", 457.3, "--e", 115, "--rf", 112, "--re", 232,
                        "--to", "toml"], capsys)
    assert code == 0 and err.startswith("clavel: note: the tutorial code's positions and angles are not clavel's")


# -- 3. firmware configs as robot files ------------------------------------------------------------------------
def test_a_klipper_config_is_a_robot_file(here, capsys):
    code, out, err = run(["ik", "--robot", "printer.cfg", "--units", "m", "--format", "csv", "0", "0", "-0.3"],
                         capsys)
    # In clavel's base frame, as asked; a note says so (the firmware's is --convention klipper).
    assert code == 0 and err.startswith("clavel: note: the robot is a Klipper printer.cfg, used here in clavel's "
                                        "base frame") and err.count("\n") == 1
    robot, _ = fw.klipper.from_klipper(KLIPPER_CFG)
    np.testing.assert_array_equal([float(x) for x in csv_rows(out)[1][3:6]], np.degrees(robot.ik([0, 0, -0.3])))
    # By content, not by extension.
    (here / "printer.txt").write_text(KLIPPER_CFG, encoding="utf-8")
    assert clavel.load_robot(here / "printer.txt") == robot
    f = clavel.robotfile.load_robot_file(here / "printer.txt")
    assert (f.format, f.units, f.shoulder_height) == ("klipper", ("mm", "deg"), 0.4129)
    # A Klipper error names the file, the line and the option.
    (here / "bad.cfg").write_text(KLIPPER_CFG.replace("shoulder_radius: 33.900", "shoulder_radius: -1"), "utf-8")
    code, out, err = run(["ik", "--robot", "bad.cfg", "0", "0", "-300"], capsys)
    line = next(i for i, t in enumerate(KLIPPER_CFG.splitlines(), 1) if t.startswith("shoulder_radius"))
    assert (code, out) == (2, "")
    assert err == f"clavel: error: bad.cfg:{line}: [printer] shoulder_radius: must be " \
                  f"positive (got -1 mm)\n"


def test_a_file_that_is_neither_says_what_is_read(here, capsys):
    # A printer.cfg's fragment (sections and option: lines, no [printer]: a truncated printer.cfg)
    # is read as Klipper's, whose reader says what is missing, not as a TOML syntax error.
    (here / "fragment.cfg").write_text("[stepper_a]\nupper_arm_length: 170\n", encoding="utf-8")
    code, _, err = run(["ik", "--robot", "fragment.cfg", "0", "0", "-300"], capsys)
    assert (code, err) == (2, "clavel: error: fragment.cfg: no [printer] section\n")
    # A text that is neither TOML nor a firmware's: the TOML syntax error says what else is read.
    (here / "neither.cfg").write_text("upper_arm_length: 170\n", encoding="utf-8")
    code, _, err = run(["ik", "--robot", "neither.cfg", "0", "0", "-300"], capsys)
    assert code == 2 and "TOML syntax error" in err and "Klipper printer.cfg" in err


def klipper_arm_angle(shoulder_radius, shoulder_height, angle_deg, upper, lower, xyz):
    """Klipper's kin_rotary_delta.c, from its formulas: the toolhead turned into the shoulder joint's
    frame (x outward, y up, z across), the elbow on the circle of the upper arm with
    elbow_y = c1 - c2 elbow_x, the larger root, and its atan2."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    x, y, z = xyz
    sjz = y * c - x * s
    sjx = x * c + y * s - shoulder_radius
    sjy = z - shoulder_height
    c1 = 0.5 / sjy * (sjx * sjx + sjy * sjy + sjz * sjz + upper * upper - lower * lower)
    c2 = sjx / sjy
    scale = c2 * c2 + 1
    ex = c1 * c2 + math.sqrt(scale * upper * upper - c1 * c1)
    ey = c1 * scale - c2 * ex
    return math.atan2(ey, ex)


def klipper_forward(shoulder_radius, shoulder_height, angles_deg, upper, lower, arm):
    """Klipper's rotary_delta.py: the elbows (elbow_coord) and the trilateration of three spheres
    of radius lower_arm about them, the lower solution."""
    centres = []
    for angle_deg, spos in zip(angles_deg, arm):
        ex, ey = upper * math.cos(spos), upper * math.sin(spos)
        a = math.radians(angle_deg)
        centres.append(np.array([(ex + shoulder_radius) * math.cos(a), (ex + shoulder_radius) * math.sin(a),
                                 ey + shoulder_height]))
    p1, p2, p3 = centres
    ex = (p2 - p1) / np.linalg.norm(p2 - p1)
    i = ex @ (p3 - p1)
    ey = (p3 - p1 - i * ex) / np.linalg.norm(p3 - p1 - i * ex)
    ez = np.cross(ex, ey)
    d, j = np.linalg.norm(p2 - p1), ey @ (p3 - p1)
    x = d / 2
    y = (i * i + j * j) / (2 * j) - i / j * x
    z = math.sqrt(lower * lower - x * x - y * y)
    sol = p1 + x * ex + y * ey - z * ez
    return sol if sol[2] < (p1 + x * ex + y * ey + z * ez)[2] else p1 + x * ex + y * ey + z * ez


def test_poses_in_klippers_bed_frame_are_klippers_own(here, capsys):
    rng = np.random.default_rng(11)
    for _ in range(20):
        xyz = rng.uniform([-60, -60, 40], [60, 60, 200])
        code, out, err = run(["ik", "--robot", "printer.cfg", "--convention", "klipper", "--angles", "rad",
                              "--format", "csv", *map(repr, xyz.tolist())], capsys)
        assert (code, err) == (0, "")
        mine = [float(x) for x in csv_rows(out)[1][3:6]]
        theirs = [klipper_arm_angle(33.9, 412.9, a, 170.0, 320.0, xyz) for a in (30, 150, 270)]
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
        code, out, _ = run(["fk", "--robot", "printer.cfg", "--convention", "klipper", "--angles", "rad",
                            "--format", "csv", *map(repr, theirs)], capsys)
        back = [float(x) for x in csv_rows(out)[1][3:6]]
        np.testing.assert_allclose(back, klipper_forward(33.9, 412.9, (30, 150, 270), 170.0, 320.0, theirs),
                                   rtol=0, atol=1e-9)
        np.testing.assert_allclose(back, xyz, rtol=0, atol=1e-9)


def test_workspace_limits_as_klipper_and_rrf_settings(here, capsys):
    code, out, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--robot", "printer.cfg", "--convention",
                          "klipper", "--cells", 16, "--format", "json"], capsys)
    assert (code, err) == (0, "")
    doc = json.loads(out)
    # The limits start at the bed: the certified cylinder stands on it.
    z_min = doc["cylinder"]["klipper_z_min_mm"]
    assert z_min == pytest.approx(0.0, abs=1e-9)
    settings = doc["settings"]
    line = next(t for t in settings.splitlines() if t.startswith("minimum_z_position: "))
    value = float(line.split(": ")[1])
    assert value <= 0.0 + 1e-12 and z_min <= value <= z_min + 0.001  # at the bed, rounded inward
    # The printable radius is the largest certified disc at the bed, to 0.5 %.
    radius, disc = doc["cylinder"]["radius_mm"], doc["bed"]["disc_radius_mm"]
    assert 0 < radius <= disc and radius >= 0.995 * disc
    # That disc keeps the promise (by the analysis: reachable, condition and measure in bounds).
    robot = clavel.load_robot("printer.cfg")
    phi = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    for rr in (0.0, 0.5 * disc, 0.999 * disc):
        p = np.stack([rr * np.cos(phi) / 1000, rr * np.sin(phi) / 1000, np.full(2000, -0.4129)], -1)
        a = robot.analyse(p)
        assert np.all((a.status == 0) & (a.condition <= 5.0) & (a.measure >= clavel.MEASURE_MIN))
    assert doc["condition_max"] == 5.0 and doc["measure_min"] == clavel.MEASURE_MIN
    code, out, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--robot", "printer.cfg", "--convention",
                          "rrf", "--cells", 16], capsys)
    assert code == 0 and "M669 K10 B" in out
    lowest = next(t for t in out.splitlines() if t.startswith("M208 S1 Z"))
    assert float(lowest.split()[2][1:]) == 0.0  # RRF's lowest z at the bed
    code, _, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--convention", "klipper", "--cells", 16],
                       capsys)
    assert code == 2 and "--shoulder-height" in err


# -- 4. output formats ---------------------------------------------------------------------------------------
def test_npy_output_is_a_real_npy_file_read_back_by_the_input(here, capsys):
    code, out, err = run(["ik", "0", "0", "-0.7", "--output", "a.npy"], capsys)
    assert (code, out, err) == (0, "", "")
    a = np.load(here / "a.npy", allow_pickle=False)
    assert a.dtype.names == ("x_m", "y_m", "z_m", "theta1_1_deg", "theta1_2_deg", "theta1_3_deg", "measure", "status")
    np.testing.assert_array_equal([a[0][k] for k in a.dtype.names[3:6]],
                                  np.degrees(clavel.preset("default").ik([0, 0, -0.7])))
    assert a[0]["status"] == "ok"
    # fk reads the angles back by their field names (and their unit).
    code, out, err = run(["fk", "--input", "a.npy", "--format", "csv"], capsys)
    assert (code, err) == (0, "")
    np.testing.assert_allclose([float(x) for x in csv_rows(out)[1][3:6]], [0, 0, -0.7], rtol=0, atol=1e-12)
    assert run(["ik", "0", "0", "-0.7", "--format", "npy"], capsys)[0] == 2


def test_mm_output_reads_back_to_the_same_metres(here, capsys):
    """The shortest text that round-trips after the unit conversion: fk in mm, read back in mm."""
    rng = np.random.default_rng(3)
    theta = rng.uniform(-0.6, 0.2, size=(200, 3))
    np.save(here / "t.npy", theta)
    code, out, _ = run(["fk", "--angles", "rad", "--units", "mm", "--input", "t.npy", "--format", "csv"], capsys)
    rows = csv_rows(out)[1:]
    text = "x_mm,y_mm,z_mm\n" + "".join(",".join(r[3:6]) + "\n" for r in rows)
    (here / "p.csv").write_text(text, encoding="utf-8")
    p = clavel.preset("default").fk(theta)
    code, out, _ = run(["ik", "--input", "p.csv", "--angles", "rad", "--format", "csv"], capsys)
    # The positions read back are clavel's p, bit for bit: the mm text is p's shortest repr shifted.
    for row, want in zip(rows, p):
        assert [float(x) / 1000 for x in row[3:6]] == pytest.approx(want.tolist(), rel=1e-15)
        assert [float(x + "e-3") for x in row[3:6]] == want.tolist()


def test_convert_prints_no_float_noise(here, capsys):
    cfg = KLIPPER_CFG.replace("33.900", "33.812")
    (here / "p2.cfg").write_text(cfg, encoding="utf-8")
    for extra in ([], ["--platform-radius", "30", "--units", "mm"]):
        code, out, _ = run(["convert", "--from", "klipper", "p2.cfg", "--to", "klipper", *extra], capsys)
        assert "shoulder_radius: 33.812\n" in out, out
    code, out, _ = run(["convert", "--from", "klipper", "p2.cfg", "--to", "rrf"], capsys)
    assert "R33.812" in out and "H412.9" in out


def test_csv_with_semicolons_tabs_and_a_trailing_delimiter(here, capsys, monkeypatch):
    expected = run(["ik", "--format", "csv", "0", "0", "-0.7"], capsys)[1].splitlines()[1]
    for text in ("0;0;-0.7\n", "0,0,-0.7,\n", "0\t0\t-0.7\n", "x;y;z;\n0;0;-0.7;\n", "0 0 -0.7\n"):
        monkeypatch.setattr(sys, "stdin", io.StringIO(text))
        code, out, err = run(["ik", "--input", "-", "--format", "csv"], capsys)
        assert (code, err, out.splitlines()[1]) == (0, "", expected), text
    monkeypatch.setattr(sys, "stdin", io.StringIO("0,5;0;-0,7\n"))
    code, _, err = run(["ik", "--input", "-"], capsys)
    assert code == 2 and err == "clavel: error: <stdin>:1: x: '0,5' is not a number (a decimal comma? write 0.5)\n"


def test_a_mistyped_option_is_named_with_its_closest_match(here, capsys):
    code, out, err = run(["ik", "--inptu", "poses.csv"], capsys)
    assert (code, out) == (2, "")
    assert err.splitlines()[-1] == "clavel ik: error: unknown option --inptu; did you mean --input?"
    code, _, err = run(["ik", "--inp", "poses.csv"], capsys)  # no abbreviations
    assert code == 2 and "unknown option --inp; did you mean --input?" in err
    code, _, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--cels", "16"], capsys)
    assert code == 2 and "did you mean --cells?" in err
    assert run(["ik", "--", "0", "0", "-0.7"], capsys)[0] == 0  # negative numbers are not options


def test_version(capsys):
    code, out, _ = run(["--version"], capsys)
    assert (code, out) == (0, f"clavel {clavel.__version__}\n")


# -- 5. the Python API ---------------------------------------------------------------------------------------
def test_load_robot_returns_the_robot_with_its_name_and_units(tmp_path):
    path = tmp_path / "my.toml"
    path.write_text('name = "mine"\nunits = { length = "mm", angle = "deg" }\n[geometry]\nbase_radius = 200\n'
                    'platform_radius = 50\nupper_arm = 300\nforearm = 800\n', encoding="utf-8")
    robot = clavel.load_robot(path)
    assert isinstance(robot, clavel.Delta)
    np.testing.assert_array_equal(robot.ik([0, 0, -0.7]), clavel.preset("default").ik([0, 0, -0.7]))
    assert (robot.name, robot.units) == ("mine", ("mm", "deg"))
    f = clavel.robotfile.load_robot_file(path)
    assert (f.robot, f.name, f.units, f.format, f.shoulder_height) == (robot, "mine", ("mm", "deg"), "toml", None)
    assert clavel.Delta(0.2, 0.05, 0.3, 0.8).name is None


def test_the_annotations_say_what_is_returned():
    hints = typing.get_type_hints(clavel.Delta.ik)
    assert hints["return"] == typing.Union[np.ndarray, tuple[np.ndarray, np.ndarray]]
    assert typing.get_type_hints(clavel.Singularity)["kind"] == typing.Union[str, np.ndarray]
    assert isinstance(clavel.preset("default").singularity([0, 0, -0.7]).kind, str)


def test_a_failed_leg_is_named_in_the_conventions_leg_order(capsys):
    code, out, err = run(["ik", "0.15", "0", "-1.1"], capsys)
    assert code == 1 and "leg 2: out of reach in the x_2 z_2 plane" in out
    code, out, err = run(["ik", "--convention", "paper", "0.15", "0", "-1.1"], capsys)
    assert code == 1 and "leg 3: out of reach in the x_3 z_3 plane" in out  # clavel's leg 2 is the paper's 3
    assert err.startswith("clavel: no: p = [0.15, 0.0, -1.1] m, the paper's frame: leg 3:")
