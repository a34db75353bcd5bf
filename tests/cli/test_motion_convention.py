"""``clavel motion --convention``: the cycle and the G-code given in a firmware's frame (Klipper's
bed frame here), the samples and findings out in it; ``--origin`` in the G-code's units; notes on
unit slips of the cycle's options."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from clavel import cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PRINTER = str(EXAMPLES / "klipper-printer.cfg")
HEIGHT_MM = 412.9  # the example printer.cfg's shoulder_height


def run(argv, capsys, cwd, monkeypatch):
    monkeypatch.chdir(cwd)
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _samples(path: Path) -> dict[str, np.ndarray]:
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _klipper_to_clavel_mm(q):
    # By hand: clavel's frame is Klipper's turned by -30 degrees about z, z down by the shoulder height.
    c, s = math.cos(math.radians(-30)), math.sin(math.radians(-30))
    return np.array([c * q[0] - s * q[1], s * q[0] + c * q[1], q[2] - HEIGHT_MM])


def test_the_cycle_in_klippers_bed_frame_is_the_same_motion(tmp_path, capsys, monkeypatch):
    common = ["motion", "--robot", PRINTER, "--units", "mm", "--height", "20", "--width", "80"]
    code, out, err = run(common + ["--convention", "klipper", "--center", "10,5,60", "--direction", "15",
                                   "--samples", "bed.csv"], capsys, tmp_path, monkeypatch)
    assert code == 0, err
    centre = _klipper_to_clavel_mm([10.0, 5.0, 60.0])
    code, out, err = run(common + ["--center", ",".join(repr(float(x)) for x in centre), "--direction", "-15",
                                   "--samples", "base.csv"], capsys, tmp_path, monkeypatch)
    assert code == 0, err
    bed, base = _samples(tmp_path / "bed.csv"), _samples(tmp_path / "base.csv")
    for i in (1, 2, 3):  # the same joint motion
        np.testing.assert_allclose(bed[f"theta1_{i}_rad"], base[f"theta1_{i}_rad"], rtol=0, atol=1e-9)
    q = np.column_stack([bed["x_klipper_mm"], bed["y_klipper_mm"], bed["z_klipper_mm"]])
    p = np.column_stack([base["x_mm"], base["y_mm"], base["z_mm"]])
    np.testing.assert_allclose(np.array([_klipper_to_clavel_mm(r) for r in q]), p, rtol=0, atol=1e-8)
    # The cycle starts at its centre less half its width along its direction, in the bed frame.
    start = np.array([10.0, 5.0, 60.0]) - 40.0 * np.array([math.cos(math.radians(15)), math.sin(math.radians(15)), 0])
    np.testing.assert_allclose(q[0], start, rtol=0, atol=1e-9)


def test_gcode_in_the_bed_frame_with_its_origin_in_its_own_units(tmp_path, capsys, monkeypatch):
    (tmp_path / "part.gcode").write_text("G21\nG90\nG0 X0 Y0 Z5\nG1 X30 Y10 Z5 F3000\nG1 X30 Y10 Z1\n")
    # --origin 0,0,0 in the bed frame: the G-code's coordinates are Klipper's. With --units m, the
    # origin still reads in the file's mm.
    code, out, err = run(["motion", "--robot", PRINTER, "--convention", "klipper", "--gcode", "part.gcode",
                          "--origin", "0,0,0", "--samples", "s.csv"], capsys, tmp_path, monkeypatch)
    assert code == 0, err
    s = _samples(tmp_path / "s.csv")
    q = np.column_stack([s["x_klipper_m"], s["y_klipper_m"], s["z_klipper_m"]])
    # From the G-code's zero (on the bed's centre), through its points, in the bed frame.
    np.testing.assert_allclose(q[0], [0.0, 0.0, 0.0], rtol=0, atol=1e-12)
    assert np.min(np.linalg.norm(q - [0.0, 0.0, 0.005], axis=1)) < 1e-6  # it stops there (a corner)
    np.testing.assert_allclose(q[-1], [0.030, 0.010, 0.001], rtol=0, atol=1e-12)


def test_an_origin_given_in_metres_for_a_gcode_in_mm_gets_a_note(tmp_path, capsys, monkeypatch):
    (tmp_path / "part.gcode").write_text("G21\nG0 X0 Y0 Z0\nG1 X50 Y0 Z0 F6000\n")
    code, out, err = run(["motion", "--preset", "industrial", "--gcode", "part.gcode", "--origin", "0,0,-0.85"],
                         capsys, tmp_path, monkeypatch)
    assert "--origin is in the G-code's units (mm)" in err and "did you give it in m?" in err
    code, out, err = run(["motion", "--preset", "industrial", "--gcode", "part.gcode", "--origin", "0,0,-850"],
                         capsys, tmp_path, monkeypatch)
    assert code == 0 and "--origin is in" not in err


def test_a_cycle_height_in_the_wrong_unit_gets_a_note(tmp_path, capsys, monkeypatch):
    code, out, err = run(["motion", "--preset", "industrial", "--height", "25"], capsys, tmp_path, monkeypatch)
    assert code == 1 and "--height 25 m is 20 times the robot's reach" in err and "did you mean --units mm?" in err
    code, out, err = run(["motion", "--preset", "industrial", "--height", "25", "--units", "mm"], capsys, tmp_path,
                         monkeypatch)
    assert "did you mean" not in err


def test_a_bed_frame_needs_the_shoulder_height(tmp_path, capsys, monkeypatch):
    code, out, err = run(["motion", "--preset", "desktop", "--convention", "klipper"], capsys, tmp_path, monkeypatch)
    assert code == 2 and "--shoulder-height" in err
