"""``clavel motion --motors``, ``--blend`` and ``--refine``: outputs, exit statuses, errors."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

from clavel.cli import main
from clavel.motion.drives import load_motors

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MOTORS = str(EXAMPLES / "motors.toml")


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _png_size(path):
    width, height = struct.unpack(">II", path.read_bytes()[16:24])
    return width, height


def test_motors_table_lists_every_motor_at_every_ratio(tmp_path, capsys):
    plot, bare = tmp_path / "m.png", tmp_path / "b.png"
    code, out, err = run(["motion", "--preset", "industrial", "--motors", MOTORS, "--format", "json",
                          "--plot", str(plot)], capsys)
    assert code == 0, err
    rows = json.loads(out)["motors"]
    catalogue = load_motors(MOTORS)
    assert len(rows) == len(catalogue.motors) * len(catalogue.gear_ratios)
    assert {r["motor"] for r in rows} == {m.name for m in catalogue.motors}
    fits = [r["fits"] == "yes" for r in rows]
    assert any(fits) and not all(fits) and fits == sorted(fits, reverse=True)
    margins = [r["margin_pct"] for r in rows]
    assert margins == sorted(margins, reverse=True)
    for r in rows:  # the margin is what the tightest use leaves
        assert abs(r["margin_pct"] - (100 - max(r["peak_use_pct"], r["rms_use_pct"], r["speed_use_pct"]))) < 1e-9
        assert (r["fits"] == "yes") == (r["margin_pct"] >= 0)
    # The plot gains the envelope panel.
    assert run(["motion", "--preset", "industrial", "--plot", str(bare)], capsys)[0] == 0
    assert _png_size(plot)[1] > 1.3 * _png_size(bare)[1]


def test_motors_table_in_the_text_output(capsys):
    code, out, err = run(["motion", "--preset", "industrial", "--motors", MOTORS], capsys)
    assert code == 0, err
    assert "motors (motor side" in out and "Yaskawa SGM7J-04A (400 W)" in out and "findings: none" in out


def test_no_motor_fits_is_a_no(tmp_path, capsys):
    small = tmp_path / "small.toml"
    small.write_text("[[motors]]\nname = 'tiny'\nrated_torque = 0.1\npeak_torque = 0.3\nrated_speed_rpm = 3000\n"
                     "max_speed_rpm = 5000\n")
    code, out, err = run(["motion", "--preset", "industrial", "--motors", str(small)], capsys)
    assert code == 1
    assert "no motor of" in err and "tiny at 25:1" in err and "findings: none" in out


def test_motors_errors_exit_2(tmp_path, capsys):
    code, _, err = run(["motion", "--preset", "industrial", "--motors", str(tmp_path / "none.toml")], capsys)
    assert code == 2 and "--motors: no file" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("[drives]\nefficiency = 2\n[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\n"
                   "rated_speed_rpm=1\nmax_speed_rpm=2\n")
    code, _, err = run(["motion", "--preset", "industrial", "--motors", str(bad)], capsys)
    assert code == 2 and "bad.toml:2: drives.efficiency" in err
    code, _, err = run(["motion", "--robot", str(EXAMPLES / "industrial.toml"), "--motors", MOTORS], capsys)
    assert code == 2 and "--motors needs the dynamic parameters" in err
    code, _, err = run(["motion", "--preset", "industrial", "--refine", "-1"], capsys)
    assert code == 2 and "--refine" in err
    code, _, err = run(["motion", "--preset", "industrial", "--blend", "spline"], capsys)
    assert code == 2 and "blend" in err


def test_clothoid_blend_on_the_command_line(tmp_path, capsys):
    steps = {}
    for blend in ("arc", "clothoid"):
        samples = tmp_path / f"{blend}.csv"
        code, out, err = run(["motion", "--preset", "industrial", "--units", "mm", "--center", "0,0,-900",
                              "--corner-radius", "20", "--speed", "1000", "--blend", blend, "--samples", str(samples),
                              "--dt", "0.0002"], capsys)
        assert code == 0, err
        header = samples.read_text().splitlines()[0].split(",")
        data = np.loadtxt(samples, delimiter=",", skiprows=1)
        acc = data[:, [header.index(f"a{k}_mm_s2") for k in "xyz"]]
        steps[blend] = np.abs(np.diff(acc, axis=0)).max()
    # Arcs step the acceleration by v^2 / r at the joins; clothoids do not.
    assert steps["clothoid"] < 0.2 * steps["arc"]


def test_the_motion_section_carries_the_motor_fit(industrial):
    from clavel.motion.report import motion_section

    robot, params = industrial
    html, figures = motion_section(robot, params, motors=load_motors(MOTORS), grid=21)
    assert "Catalogue motors at the candidate gear ratios" in html
    assert html.count("Yaskawa SGM7J-04A (400 W)") == 3          # one row per candidate ratio
    assert "<td>25:1</td>" in html and "<td>yes</td>" in html and "<td>no</td>" in html
    assert figures["motion-cycle"].startswith(b"\x89PNG")


def test_corner_radius_rounds_waypoint_corners(tmp_path, capsys):
    path = tmp_path / "w.csv"
    path.write_text("x_mm,y_mm,z_mm\n0,0,-850\n100,0,-850\n100,100,-850\n0,100,-850\n")
    times = {}
    for radius in ("0", "20"):
        code, out, err = run(["motion", "--preset", "industrial", "--waypoints", str(path), "--units", "mm",
                              "--corner-radius", radius, "--blend", "clothoid", "--format", "json"], capsys)
        assert code == 0, err
        times[radius] = json.loads(out)["cycle_time_s"]
    assert times["20"] < 0.9 * times["0"]          # no stop at the two corners
    code, _, err = run(["motion", "--preset", "industrial", "--waypoints", str(path), "--corner-radius", "-1"], capsys)
    assert code == 2 and "--corner-radius must be >= 0" in err
