"""``clavel compare``: its numbers are the single-robot analysis's own."""

from __future__ import annotations

import io
import json
import pathlib

import clavel
from clavel import analysis as an
from clavel.cli import main
from clavel.design import workspace_indices

ROOT = pathlib.Path(__file__).resolve().parents[2]
FAST = ["--cells", "32", "--gci-cells", "16", "--slabs", "8", "--sectors", "8"]


def _run(argv: list[str]) -> tuple[int, str, str]:
    import contextlib
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_compare_json_is_the_single_robot_analysis() -> None:
    files = [str(ROOT / "examples" / "desktop.toml"), str(ROOT / "examples" / "long-arm.toml")]
    code, out, err = _run(["compare", *files, "--format", "json", "--condition-max", "4", *FAST])
    assert code == 0, err
    rows = json.loads(out)
    assert [r["name"] for r in rows] == ["desktop", "long-arm"]
    for row, path in zip(rows, files):
        robot = clavel.load_robot(path)
        for key in ("name", "volume_m3", "usable_volume_m3", "condition_max", "gci", "worst_condition"):
            assert key in row
        w = an.workspace(robot, cells=32, condition_max=4.0)
        assert row["volume_m3"] == w.volume and row["usable_volume_m3"] == w.usable_volume
        ix = workspace_indices(robot, cells=16, measure_min=0.05)
        assert row["gci"] == ix.gci and row["worst_condition"] == ix.worst_condition
        env = an.envelope(robot, condition_max=4.0, slabs=8, sectors=8)
        assert row["certified_volume_m3"] == env.volume
        assert row["cylinder"]["radius_m"] == env.cylinder().radius
        assert row["condition_max"] == 4.0 and row["cycle_time_s"] is None
    assert rows[1]["volume_m3"] > rows[0]["volume_m3"]


def test_compare_with_dynamics_and_table(tmp_path: pathlib.Path) -> None:
    """A robot file with a [dynamics] table gets the pick cycle's time and torques, the report's
    numbers (cycle_sizing on the same trajectory)."""
    from clavel.motion import JerkLimited, pick_and_place, timed
    from clavel.motion.report import default_cycle_centre
    from clavel.motion.sizing import cycle_sizing
    text = (ROOT / "python" / "clavel" / "presets" / "industrial.toml").read_text()
    dyn = (ROOT / "python" / "clavel" / "presets" / "dynamics" / "industrial.toml").read_text()
    f = tmp_path / "ind.toml"
    f.write_text(text + "\n[dynamics]" + dyn.split("[dynamics]", 1)[1])
    code, out, err = _run(["compare", str(f), *FAST])
    assert code == 0, err
    assert "cycle time (s)" in out and "GCI" in out
    robot = clavel.load_robot(str(f))
    tr = timed(pick_and_place(default_cycle_centre(robot)), JerkLimited(2.0, 30.0, 1500.0), 1e-3)
    size = cycle_sizing(robot, robot.dynamics, tr)  # type: ignore[arg-type]
    code, out, err = _run(["compare", str(f), "--format", "json", *FAST])
    row = json.loads(out)[0]
    assert row["cycle_time_s"] == size.cycle_time
    assert row["peak_torque_Nm"] == float(size.peak_torque.max())
    assert row["rms_torque_Nm"] == float(size.rms_torque.max())


def test_compare_errors_exit_2(tmp_path: pathlib.Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry]\nbase_radius = -1\n")
    code, _, err = _run(["compare", str(bad)])
    assert code == 2 and "bad.toml" in err
    code, _, err = _run(["compare", str(ROOT / "examples" / "desktop.toml"), "--sectors", "6"])
    assert code == 2 and "--sectors" in err
