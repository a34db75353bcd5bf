"""``clavel calibrate`` and ``clavel tolerance`` (clavel.cli.calibrate, clavel.cli.tolerance): exit
status, what goes to stdout, stderr and the files, in-process as tests/test_cli.py runs them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel import cli
from clavel.calibration import simulate, write_csv

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

TOLERANCES = """\
units = { length = "mm", angle = "deg" }
[tolerances]
upper_arm = 0.05
forearm = 0.1
zero_offset = 0.02
[tolerances.legs.2]
forearm = 0.3
"""


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("calibrate")
    rng = np.random.default_rng(5)
    nominal = clavel.preset("default")
    true, _ = simulate.random_robot(nominal, "full", 1e-3, rng)
    write_csv(simulate.positions(true, simulate.random_angles(true, 60, rng), 2e-5, rng), d / "tracker.csv")
    rho, t = np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 0.5])
    write_csv(simulate.positions(true, simulate.random_angles(true, 60, rng), 2e-5, rng, frame=(rho, t)),
              d / "tracker-frame.csv")
    xy = rng.uniform(-0.25, 0.25, (40, 2))
    write_csv(simulate.positions(true, nominal.ik(np.column_stack([xy, np.full(40, -0.8)])), 2e-5, rng),
              d / "plane.csv")
    write_csv(simulate.probes(true, nominal, xy, (-0.85, 0.001, 0.0), 1e-5, rng), d / "probe.csv")
    (d / "tol.toml").write_text(TOLERANCES)
    (d / "bad.csv").write_text("theta1_1_deg,theta1_2_deg,theta1_3_deg,x_mm,y_mm,z_mm\n1,2,3,4,5\n")
    return d


def run(argv, capsys, cwd, monkeypatch):
    monkeypatch.chdir(cwd)
    code = cli.main(argv)
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.out, captured.err


def test_calibrate_writes_the_robot_and_a_summary(workdir, capsys, monkeypatch):
    code, out, err = run(["calibrate", "--measurements", "tracker.csv", "--output", "cal.toml", "--klipper",
                          "--report", "cal.html", "--suggest", "2"], capsys, workdir, monkeypatch)
    assert code == 0, err
    assert "residual RMS" in out and "leg2.forearm" in out and "Klipper cannot express" in out
    assert "where to measure next" in out and "wrote cal.toml" in err
    text = (workdir / "cal.toml").read_text()
    robot = clavel.loads_robot(text)
    assert not robot.is_ideal and robot.nominal == clavel.preset("default")
    html = (workdir / "cal.html").read_text()
    assert "Residuals before and after" in html and html.count("data:image/png;base64,") == 2


def test_calibrate_json(workdir, capsys, monkeypatch):
    code, out, _ = run(["calibrate", "--measurements", "tracker-frame.csv", "--frame", "unknown", "--parameters",
                        "klipper", "--format", "json", "--klipper"], capsys, workdir, monkeypatch)
    assert code == 0
    d = json.loads(out)
    assert d["kind"] == "positions" and len(d["parameters"]) == 14 and len(d["frame"]) == 6
    assert d["residuals_m"]["after"]["rms"] < 1e-3 * d["residuals_m"]["before"]["rms"] or \
        d["residuals_m"]["after"]["rms"] < 1e-4
    assert len(d["gauges"]) == 2 and "klipper" in d


def test_probe_with_deficient_fix(workdir, capsys, monkeypatch):
    code, out, err = run(["calibrate", "--measurements", "probe.csv", "--kind", "probe", "--parameters", "klipper"],
                         capsys, workdir, monkeypatch)
    assert code == 1 and err.startswith("clavel: no: ") and "plane.height" in err and out == ""
    code, out, err = run(["calibrate", "--measurements", "probe.csv", "--kind", "probe", "--parameters", "klipper",
                          "--deficient", "fix", "--klipper"], capsys, workdir, monkeypatch)
    assert code == 0 and "held at their starting values" in out and "shoulder_height:" in out


def test_one_plane_is_refused(workdir, capsys, monkeypatch):
    code, out, err = run(["calibrate", "--measurements", "plane.csv"], capsys, workdir, monkeypatch)
    assert code == 1 and "no better than 1 mm" in err


@pytest.mark.parametrize("argv, message", [
    (["calibrate", "--measurements", "bad.csv"], "bad.csv:2: expected 6 values, got 5"),
    (["calibrate", "--measurements", "missing.csv"], "missing.csv"),
    (["calibrate", "--measurements", "tracker.csv", "--parameters", "forarm"], "unknown parameter 'forarm'"),
    (["calibrate", "--measurements", "tracker.csv", "--loss", "l2"], "invalid loss 'l2'"),
    (["calibrate", "--measurements", "probe.csv", "--kind", "probe", "--frame", "unknown"], "--frame unknown is for"),
    (["calibrate", "--measurements", "tracker.csv", "--shoulder-height", "400"], "goes with --klipper or a bed frame"),
    (["calibrate", "--measurements", "probe.csv", "--kind", "probe", "--convention", "klipper"], "give --shoulder-height"),
    (["tolerance", "--tolerances", "tracker.csv"], "TOML syntax error"),
    (["tolerance", "--tolerances", "tol.toml", "--grid", "1"], "--grid must be at least 2"),
])
def test_usage_and_input_errors_exit_2(workdir, capsys, monkeypatch, argv, message):
    code, out, err = run(argv, capsys, workdir, monkeypatch)
    assert code == 2 and message in err and out == ""


def test_tolerance(workdir, capsys, monkeypatch):
    code, out, err = run(["tolerance", "--tolerances", "tol.toml", "--grid", "4", "--monte-carlo", "50"], capsys,
                         workdir, monkeypatch)
    assert code == 0, err
    assert "worst case |e|" in out and out.index("leg2.forearm") < out.index("leg1.forearm")
    assert "Monte Carlo, 50 robots" in out
    code, out, _ = run(["tolerance", "--tolerances", "tol.toml", "--grid", "4", "--format", "csv"], capsys, workdir,
                       monkeypatch)
    rows = out.splitlines()
    assert rows[0].startswith("x_mm,y_mm,z_mm,worst_mm") and len(rows) > 10
    code, out, err = run(["tolerance", "--tolerances", "tol.toml", "--grid", "4", "--format", "json", "--report",
                          "tol.html"], capsys, workdir, monkeypatch)
    assert json.loads(out)["ranking"][0]["name"] == "leg2.forearm"
    assert "wrote tol.html" in err and "Which tolerance matters most" in (workdir / "tol.html").read_text()


def test_probe_data_in_klippers_bed_frame(tmp_path, capsys, monkeypatch):
    # A printer owner's probe file, in Klipper's bed coordinates (mm): the calibration equals
    # the one of the same points converted to clavel's base frame by the API, and the
    # suggestions come back in the bed frame.
    from clavel.calibration import calibrate
    from clavel.firmware.klipper import klipper_position_mm_to_p

    printer = clavel.load_robot(EXAMPLES / "klipper-printer.cfg")
    height_mm = float(clavel.robotfile.load_robot_file(EXAMPLES / "klipper-printer.cfg").shoulder_height) * 1e3
    rng = np.random.default_rng(11)
    true = printer.as_built(forearm=[printer.forearm + d for d in (2e-4, -1e-4, 3e-4)],
                            zero_offset=[0.002, -0.001, 0.0015])
    bed = -height_mm / 1e3 + 0.0004  # the bed 0.4 mm above Klipper's z = 0
    probe = simulate.probes(true, printer, rng.uniform(-0.07, 0.07, (40, 2)), (bed, 0.0005, -0.0003), 5e-6, rng)
    # The same points as Klipper reports them: its frame is clavel's turned by -90 degrees about z
    # (the tower A in front), shifted up by the shoulder height.
    turn = clavel.conventions.CONVENTIONS["klipper"]
    bed_mm = 1e3 * turn.p_to_position(probe.points, height_mm / 1e3)
    assert np.allclose(klipper_position_mm_to_p(bed_mm, height_mm), probe.points, atol=1e-12)
    lines = ["x_mm,y_mm,z_mm"] + [",".join(repr(float(v)) for v in q) for q in bed_mm]
    (tmp_path / "probe-bed.csv").write_text("\n".join(lines) + "\n")
    code, out, err = run(["calibrate", "--robot", str(EXAMPLES / "klipper-printer.cfg"), "--convention", "klipper",
                          "--measurements", "probe-bed.csv", "--kind", "probe", "--parameters", "klipper",
                          "--deficient", "fix", "--format", "json", "--suggest", "3"], capsys, tmp_path, monkeypatch)
    assert code == 0, err
    d = json.loads(out)
    api = calibrate(printer, probe, "klipper", deficient="fix")
    got = {p["name"]: p["deviation"] for p in d["parameters"]}
    for p in api.parameters:
        assert abs(got[p.name] - p.value) <= 1e-9 * max(1.0, abs(p.value)), p.name
    assert d["convention"] == "klipper"
    # Suggestions in the bed frame: z near Klipper's bed (0), not near the base frame's -height.
    z = np.array(d["suggestions"]["positions_m"])[:, 2]
    assert np.all(np.abs(z) < 0.01)
    # Without --convention, a firmware config says which frame the file is read in.
    code, out, err = run(["calibrate", "--robot", str(EXAMPLES / "klipper-printer.cfg"), "--measurements",
                          "probe-bed.csv", "--kind", "probe", "--parameters", "klipper", "--deficient", "fix"],
                         capsys, tmp_path, monkeypatch)
    assert "give --convention klipper" in err


def test_the_calibrated_file_keeps_the_printers_bed(tmp_path, capsys, monkeypatch):
    # Probe data of a printer: the calibrated robot file keeps [firmware] shoulder_height, at
    # the fitted bed, so the next bed-frame command needs no --shoulder-height; tracker data
    # keep the starting file's value.
    printer = clavel.load_robot(EXAMPLES / "klipper-printer.cfg")
    height = clavel.robotfile.load_robot_file(EXAMPLES / "klipper-printer.cfg").shoulder_height
    rng = np.random.default_rng(12)
    bed = -height - 0.0007
    write_csv(simulate.probes(printer, printer, rng.uniform(-0.07, 0.07, (40, 2)), (bed, 0.0, 0.0), 2e-6, rng),
              tmp_path / "probe.csv")
    code, out, err = run(["calibrate", "--robot", str(EXAMPLES / "klipper-printer.cfg"), "--measurements", "probe.csv",
                          "--kind", "probe", "--parameters", "klipper", "--deficient", "fix", "--output", "cal.toml"],
                         capsys, tmp_path, monkeypatch)
    assert code == 0, err
    f = clavel.robotfile.load_robot_file(tmp_path / "cal.toml")
    assert f.shoulder_height is not None
    # Klipper's z = 0 at the bed's centre through the calibrated file is the true bed: the
    # angles it commands there put the true robot on the bed (to the noise). (Away from the
    # centre the fitted bed may tilt where the robot's parameters cannot: Klipper cannot
    # express a tilt, and the calibration says so.)
    for x, y in [(0.0, 0.0)]:
        code, out, err = run(["ik", "--robot", "cal.toml", "--convention", "klipper", "--format", "json",
                              str(x), str(y), "0"], capsys, tmp_path, monkeypatch)
        assert code == 0, err
        record = json.loads(out)
        record = record[0] if isinstance(record, list) else record
        angles = [v for k, v in sorted(record.items()) if k.startswith("theta1_") or k.startswith("angle")]
        conv = clavel.conventions.CONVENTIONS["klipper"]
        theta1 = conv.angles_to_theta1(np.radians(np.array(angles[:3], dtype=float)))
        p_true = printer.fk(theta1)
        assert abs(p_true[2] - bed) < 1e-5, (x, y, p_true[2] - bed)
    write_csv(simulate.positions(printer, simulate.random_angles(printer, 40, rng), 1e-5, rng), tmp_path / "t.csv")
    code, out, err = run(["calibrate", "--robot", str(EXAMPLES / "klipper-printer.cfg"), "--measurements", "t.csv",
                          "--parameters", "klipper", "--output", "cal2.toml"], capsys, tmp_path, monkeypatch)
    assert code == 0, err
    assert clavel.robotfile.load_robot_file(tmp_path / "cal2.toml").shoulder_height == height
