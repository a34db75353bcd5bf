"""``clavel motion`` and ``clavel export``: outputs, exit statuses, and errors (exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from clavel.cli import main


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_motion_default_cycle(capsys):
    code, out, err = run(["motion", "--preset", "industrial"], capsys)
    assert code == 0, err
    assert out.startswith("cycle time ") and "motor_peak_rpm" in out and "findings: none" in out


def test_motion_json_and_samples(tmp_path, capsys):
    samples = tmp_path / "s.csv"
    plot = tmp_path / "c.png"
    code, out, err = run(["motion", "--preset", "industrial", "--units", "mm", "--center", "0,0,-900",
                          "--corner-radius", "5", "--format", "json",
                          "--samples", str(samples), "--plot", str(plot)], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert len(doc["actuators"]) == 3 and doc["findings"] == []
    rows = samples.read_text().splitlines()
    assert rows[0].startswith("t_s,x_mm,y_mm,z_mm") and len(rows) == doc["samples"] + 1
    first = np.array(rows[1].split(","), dtype=float)
    assert np.allclose(first[1:4], [-152.5, 0.0, -900.0])
    assert plot.read_bytes().startswith(b"\x89PNG")


def test_motion_findings_exit_1(capsys):
    code, out, err = run(["motion", "--preset", "industrial", "--max-torque", "30", "--max-joint-speed", "3"], capsys)
    assert code == 1
    assert "torque" in out and err.startswith("clavel: no: ") and " s, worst at (" in err


def test_motion_waypoints_and_gcode(tmp_path, capsys):
    w = tmp_path / "w.csv"
    w.write_text("x_mm,y_mm,z_mm\n0,0,-850\n100,50,-870\n-50,100,-900\n")
    code, out, err = run(["motion", "--preset", "industrial", "--waypoints", str(w), "--law", "trapezoid"], capsys)
    assert code == 0, err
    g = tmp_path / "p.gcode"
    g.write_text("G21 G90\nG1 X50 F3000\nG2 X50 Y-50 I0 J-25\nG91 G1 Z-20\n")
    code, out, err = run(["motion", "--preset", "industrial", "--gcode", str(g), "--origin", "0,0,-850",
                          "--units", "mm"], capsys)
    assert code == 0, err


@pytest.mark.parametrize("argv, message", [
    (["motion", "--law", "fast"], "invalid law 'fast'"),
    (["motion", "--gcode", "missing.gcode"], "missing.gcode"),
    (["motion", "--speed", "-1"], "--speed must be a positive number"),
    (["motion", "--law", "topp"], "--law topp needs some limit"),
    (["motion", "--center", "1,2"], "invalid point '1,2'"),
    (["motion", "--preset", "desktop", "--max-torque", "1"], "--max-torque needs the dynamic parameters"),
    (["export", "--format", "urdf"], "invalid export format 'urdf'"),
    (["export", "--format", "mjcf", "--preset", "desktop"], "needs the dynamic parameters"),
    (["export", "--format", "mjcf", "--preset", "industrial", "--home", "5,0,0"], "not reachable"),
])
def test_usage_and_input_errors_exit_2(argv, message, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2 and message in err and "Traceback" not in err


def test_gcode_error_names_the_line(tmp_path, capsys):
    g = tmp_path / "bad.gcode"
    g.write_text("G21\nG28\n")
    code, _, err = run(["motion", "--preset", "industrial", "--gcode", str(g)], capsys)
    assert code == 2 and "bad.gcode:2: G28 is not supported" in err


def test_export_mjcf_loads_in_mujoco(tmp_path, capsys):
    out_file = tmp_path / "delta.xml"
    code, _, err = run(["export", "--format", "mjcf", "--preset", "industrial", "--units", "mm",
                        "--home", "0,0,-900", "--output", str(out_file)], capsys)
    assert code == 0, err
    mujoco = pytest.importorskip("mujoco")
    m = mujoco.MjModel.from_xml_path(str(out_file))
    assert m.nu == 3 and m.neq == 9
    # Without --format: mjcf, the only format, by default; the same file.
    default_file = tmp_path / "default.xml"
    code, _, err = run(["export", "--preset", "industrial", "--units", "mm", "--home", "0,0,-900", "--output",
                        str(default_file)], capsys)
    assert code == 0, err
    assert default_file.read_text() == out_file.read_text()


@pytest.mark.parametrize("command", ["motion", "export"])
def test_help_examples_run(command, tmp_path, monkeypatch, capsys):
    import re
    import shlex

    import clavel
    from clavel.motion import dumps_dynamics
    from motion_helpers import preset_params

    monkeypatch.chdir(tmp_path)
    (tmp_path / "my.toml").write_text(clavel.dumps_robot(clavel.preset("industrial")))
    (tmp_path / "my-masses.toml").write_text(dumps_dynamics(preset_params("industrial")))
    (tmp_path / "masses.toml").write_text(dumps_dynamics(preset_params("industrial")))
    (tmp_path / "part.gcode").write_text("G21 G90\nG1 X50 F3000\nG3 X0 Y50 R50\n")
    (tmp_path / "path.csv").write_text("x_mm,y_mm,z_mm\n0,0,-800\n100,0,-800\n")
    from pathlib import Path
    (tmp_path / "examples").mkdir()
    (tmp_path / "examples" / "motors.toml").write_text(
        (Path(__file__).resolve().parents[2] / "examples" / "motors.toml").read_text())
    code, out, err = run([command, "--help"], capsys)
    assert code == 0 and f"usage: clavel {command}" in out
    examples = [m.group(1) for m in (re.match(r"^  (clavel [^ ].*?)(?:\s{2,}.*)?$", line) for line in out.splitlines())
                if m]
    assert examples
    from clavel.motion.topp import toppra_available

    for example in examples:
        if "topp" in example and not toppra_available():
            continue
        code, _, err = run(shlex.split(example)[1:], capsys)
        assert code == 0, f"{example}: exit {code}, stderr {err!r}"


def test_infeasible_time_optimal_is_a_no(capsys):
    pytest.importorskip("toppra")
    code, _, err = run(["motion", "--preset", "industrial", "--law", "topp", "--max-torque", "1"], capsys)
    assert code == 1 and err.startswith("clavel: no: TOPP-RA found no feasible scaling")


def test_motion_report_page(tmp_path, capsys):
    page = tmp_path / "m.html"
    code, _, err = run(["motion", "--preset", "industrial", "--report", str(page)], capsys)
    assert code == 0 and "wrote" in err
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") and text.count("<img") == 4 and "sharp corners" in text


def test_a_robot_file_with_its_dynamics_table(tmp_path, capsys):
    import clavel
    from clavel.motion import dumps_dynamics
    from motion_helpers import preset_params

    robot_file = tmp_path / "r.toml"
    robot_file.write_text(clavel.dumps_robot(clavel.preset("industrial"), ("mm", "deg"), "mine") + "\n"
                          + dumps_dynamics(preset_params("industrial").replace(payload_mass=2.0)))
    code, out, err = run(["motion", "--robot", str(robot_file), "--format", "csv"], capsys)
    assert code == 0, err
    heavy = [float(line.split(",")[1]) for line in out.splitlines()[1:]]
    code, out, _ = run(["motion", "--preset", "industrial", "--format", "csv"], capsys)
    light = [float(line.split(",")[1]) for line in out.splitlines()[1:]]
    assert out.startswith("actuator,peak_torque_Nm,") and all(h > l for h, l in zip(heavy, light))


def test_a_robot_file_with_a_dynamics_table_loads_everywhere(tmp_path):
    # clavel.load_robot (and so every subcommand) reads a robot file with its [dynamics] table,
    # and the robot carries the parameters, equal to those the table holds.
    import clavel
    from clavel.motion import dumps_dynamics, loads_dynamics
    from motion_helpers import preset_params

    params = preset_params("industrial").replace(payload_mass=2.0)
    text = clavel.dumps_robot(clavel.preset("industrial"), ("mm", "deg"), "mine") + "\n" + dumps_dynamics(params)
    robot = clavel.loads_robot(text)
    assert robot == clavel.preset("industrial")
    assert dumps_dynamics(robot.dynamics) == dumps_dynamics(loads_dynamics(text))
    assert robot.dynamics.payload_mass == 2.0
    assert clavel.preset("industrial").dynamics is None


def test_motion_npy_is_the_csv_table_in_binary(tmp_path, capsys):
    # It was an internal error (exit 3): the npy table is bytes and was stripped as text.
    code, csv_out, err = run(["motion", "--preset", "industrial", "--format", "csv"], capsys)
    assert code == 0, err
    code, out, err = run(["motion", "--preset", "industrial", "--output", str(tmp_path / "m.npy")], capsys)
    assert (code, out) == (0, ""), err
    table = np.load(tmp_path / "m.npy")  # a structured array, one field per column
    header = csv_out.splitlines()[0].split(",")
    assert list(table.dtype.names) == header
    for i, line in enumerate(csv_out.splitlines()[1:]):
        values = line.split(",")
        assert table[i]["actuator"] == values[0]
        assert [float(table[i][name]) for name in header[1:]] == [float(v) for v in values[1:]]
    code, out, err = run(["motion", "--preset", "industrial", "--format", "npy"], capsys)
    assert code == 2 and "--output FILE.npy" in err


def test_a_robot_file_without_dynamics_says_what_is_missing(capsys):
    # examples/industrial.toml has no [dynamics] table: the command says so and names what to
    # give; with the shipped examples/industrial-dynamics.toml it sizes the motors, the same
    # numbers as the preset (whose parameters that file holds).
    from pathlib import Path

    examples = Path(__file__).resolve().parents[2] / "examples"
    code, out, err = run(["motion", "--robot", str(examples / "industrial.toml"), "--cycle"], capsys)
    assert code == 0 and "no dynamic parameters" in err and "--dynamics" in err
    assert "peak_torque_Nm" not in out
    code, out, err = run(["motion", "--robot", str(examples / "industrial.toml"), "--dynamics",
                          str(examples / "industrial-dynamics.toml"), "--cycle", "--format", "json"], capsys)
    assert code == 0 and "no dynamic parameters" not in err
    code2, out2, _ = run(["motion", "--preset", "industrial", "--cycle", "--format", "json"], capsys)
    assert code2 == 0 and json.loads(out) == json.loads(out2)


def test_the_report_says_why_it_has_no_motion_section(tmp_path, capsys):
    from pathlib import Path

    examples = Path(__file__).resolve().parents[2] / "examples"
    page = tmp_path / "r.html"
    code, out, err = run(["report", "--robot", str(examples / "industrial.toml"), "--quick", "--output", str(page)],
                         capsys)
    assert code == 0 and "no motion and motor-sizing section" in err
    text = page.read_text()
    assert "Motion and motor sizing" in text and "Not shown: this robot has no dynamic parameters" in text


@pytest.mark.parametrize("limits", [["--max-torque", "60", "--max-joint-speed", "8"],
                                    ["--max-joint-speed", "3", "--max-joint-accel", "1000", "--max-torque", "500"]])
def test_topp_keeps_its_own_limits(capsys, limits):
    # The two commands of the motion issue: TOPP's sampled motion exceeded the limits it was
    # planned for (60.17 N m > 60, 3.003 rad/s > 3) between its grid points. Planned within the
    # limits less a margin, it keeps them; with no margin the excess is found again.
    base = ["motion", "--preset", "industrial", "--units", "mm", "--cycle", "--center", "0,0,-900",
            "--corner-radius", "10", "--law", "topp", *limits]
    code, out, err = run(base, capsys)
    assert code == 0 and "findings: none" in out, err
    code, out, err = run([*base, "--limit-margin", "0"], capsys)
    assert code == 1 and " > " in err


def test_cartesian_bounds_given_are_checked_for_every_law(capsys):
    # The trapezoid law bounds the acceleration along the path; the corners' centripetal part
    # exceeds a given --accel, and the check now says so with the numbers.
    argv = ["motion", "--preset", "industrial", "--units", "mm", "--cycle", "--center", "0,0,-900",
            "--corner-radius", "10", "--law", "trapezoid", "--speed", "2000", "--accel", "30000"]
    code, out, err = run(argv, capsys)
    assert code == 1 and "Cartesian acceleration" in err
    shown = float(err.split("Cartesian acceleration ", 1)[1].split()[0])
    assert shown > 30.0
