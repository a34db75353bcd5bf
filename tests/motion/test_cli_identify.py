"""``clavel identify``: a CSV of the industrial preset's own torques (noise-free) gives back its
base parameters; bad input exits 2 with the line and column; data at rest exit 1 naming what
they cannot determine."""

from __future__ import annotations

import io
import json
from contextlib import redirect_stderr, redirect_stdout

import numpy as np

from clavel import cli
from clavel.motion import inverse_dynamics
from clavel.motion.identify import CSV_COLUMNS, PARAMETER_NAMES, base_parameters
from motion_helpers import wobble


def _run(*argv):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(list(argv))
    return code, out.getvalue(), err.getvalue()


def _csv(path, d):
    cols = np.hstack([d.theta1, d.theta1_dot, d.theta1_ddot, d.torque])
    path.write_text("t," + ",".join(CSV_COLUMNS) + "\n" + "\n".join(
        f"{k * 0.01}," + ",".join(repr(float(x)) for x in row) for k, row in enumerate(cols)) + "\n")


def test_identify_recovers_the_presets_parameters(tmp_path, industrial):
    robot, params = industrial
    t = np.linspace(0.0, 2.0, 120)
    p, v, a = wobble(t, centre=(0.0, 0.0, -0.9), amp=(0.2, 0.15, 0.1), freq=(5.0, 7.0, 11.0))
    _csv(tmp_path / "m.csv", inverse_dynamics(robot, params, p, v, a))
    code, out, err = _run("identify", "--preset", "industrial", str(tmp_path / "m.csv"), "--format", "json")
    assert code == 0, err
    rows = json.loads(out)["parameters"]
    assert [r["name"] for r in rows] == list(PARAMETER_NAMES)
    truth = base_parameters(robot, params)
    for r, want in zip(rows, truth):
        assert abs(r["value"] - want) <= 1e-8 * max(1.0, abs(want)), r
        assert r["given"] == want
    code, out, _ = _run("identify", "--preset", "industrial", str(tmp_path / "m.csv"),
                        "--known", "G_1=0,G_2=0,G_3=0")
    assert code == 0 and "held" in out and "Mk" in out
    code, out, _ = _run("identify", "--preset", "industrial", str(tmp_path / "m.csv"), "--friction",
                        "--format", "json")
    rows = {r["name"]: r for r in json.loads(out)["parameters"]}
    assert code == 0 and abs(rows["Fv_1"]["value"]) < 1e-8 and rows["Fv_1"]["given"] is None


def test_identify_errors(tmp_path, industrial):
    robot, params = industrial
    bad = tmp_path / "bad.csv"
    bad.write_text(",".join(CSV_COLUMNS[:-1]) + "\n" + ",".join(["0"] * 11) + "\n")
    code, _, err = _run("identify", "--preset", "industrial", str(bad))
    assert code == 2 and "bad.csv:1: the header lacks the column(s) tau_3" in err
    code, _, err = _run("identify", "--preset", "industrial", str(bad), "--known", "I_1")
    assert code == 2 and "--known" in err
    code, _, err = _run("identify", "--preset", "industrial", str(tmp_path / "none.csv"))
    assert code == 2 and "cannot read" in err
    pts = np.array([[x, y, -0.9] for x in (-0.2, 0.0, 0.2) for y in (-0.1, 0.2)])
    rest = inverse_dynamics(robot, params, pts)
    _csv(tmp_path / "rest.csv", rest)
    code, _, err = _run("identify", "--preset", "industrial", str(tmp_path / "rest.csv"))
    assert code == 1 and "do not determine" in err and "I_1" in err


def test_the_help_examples_run_on_the_shipped_measurements(monkeypatch):
    # From the repository's root, as the examples are written; the shipped CSV is MuJoCo's torques
    # on the rods of examples/industrial-rods-dynamics.toml (examples/motion/identify_data.py), so
    # against those parameters every estimate lies within 3 standard errors.
    import re
    import shlex
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    monkeypatch.chdir(root)
    code, out, _ = _run("identify", "--help")
    examples = [m.group(1) for m in (re.match(r"^  (clavel identify .*)$", line) for line in out.splitlines()) if m]
    assert len(examples) == 2
    code, out, err = _run(*shlex.split(examples[0])[1:], "--format", "json")
    assert code == 0, err
    rows = json.loads(out)["parameters"]
    assert max(abs(r["z"]) for r in rows) < 3
    code, out, err = _run(*shlex.split(examples[1])[1:])
    assert code == 0, err
    assert [r["value"] for r in json.loads(out)["parameters"] if r["name"].startswith("G_")] == [0.0] * 3
