"""The pose commands' help for slips: a units hint when the positions are orders of magnitude
beyond the robot's reach, a note when a firmware's config is used in clavel's base frame, and fk
reading ik's own CSV (columns by name, failed rows passed through with their status)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel import cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(argv, capsys, cwd, monkeypatch):
    monkeypatch.chdir(cwd)
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_positions_in_mm_given_as_metres_get_a_units_hint(tmp_path, capsys, monkeypatch):
    # The default robot (reach 1.1 m): 50, -20, -700 read in m is 640 times its reach; read in mm
    # it is reachable (the same command with --units mm says so, exit 0).
    code, out, err = run(["ik", "50", "-20", "-700"], capsys, tmp_path, monkeypatch)
    assert code == 1 and "did you mean --units mm?" in err
    assert run(["ik", "--units", "mm", "50", "-20", "-700"], capsys, tmp_path, monkeypatch)[0] == 0
    code, out, err = run(["ik", "--units", "mm", "0.05", "-0.02", "-0.7"], capsys, tmp_path, monkeypatch)
    assert code == 1 and "did you mean --units m?" in err
    assert run(["ik", "0.05", "-0.02", "-0.7"], capsys, tmp_path, monkeypatch)[0] == 0


def test_no_units_hint_where_the_other_unit_does_not_help(tmp_path, capsys, monkeypatch):
    # 3 m away: out of reach (1.1 m) but not by orders of magnitude; 5000 m: read in mm it is
    # 5 m away, unreachable too. Neither gets a hint.
    for pose in (["3", "0", "-1"], ["0", "0", "5000"]):
        code, out, err = run(["ik", *pose], capsys, tmp_path, monkeypatch)
        assert code == 1 and "did you mean" not in err, pose


def test_a_batch_in_the_wrong_unit_gets_the_hint_once(tmp_path, capsys, monkeypatch):
    (tmp_path / "p.csv").write_text("x,y,z\n0,0,-700\n50,-20,-700\n10,10,-800\n")
    code, out, err = run(["ik", "--input", "p.csv"], capsys, tmp_path, monkeypatch)
    assert code == 1 and err.count("did you mean --units mm?") == 1 and "3 of 3 are reachable" in err


def test_a_firmware_config_in_the_base_frame_gets_a_note(tmp_path, capsys, monkeypatch):
    cfg = str(EXAMPLES / "klipper-printer.cfg")
    code, out, err = run(["ik", "--robot", cfg, "0", "0", "200"], capsys, tmp_path, monkeypatch)
    assert "give --convention klipper for the firmware's coordinates" in err and "not from the bed" in err
    code, out, err = run(["ik", "--robot", cfg, "--convention", "klipper", "0", "0", "200"], capsys, tmp_path,
                         monkeypatch)
    assert code == 0 and err == ""
    code, out, err = run(["ik", "--preset", "default", "0", "0", "-0.7"], capsys, tmp_path, monkeypatch)
    assert err == ""


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_fk_reads_iks_csv_and_passes_its_failed_rows_through(tmp_path, capsys, monkeypatch):
    p = np.array([[0.0, 0.0, -0.7], [0.05, -0.02, -0.7], [5.0, 5.0, 5.0], [-0.1, 0.1, -0.9]])
    (tmp_path / "p.csv").write_text("x_m,y_m,z_m\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in p.tolist()))
    code, out, err = run(["ik", "--input", "p.csv", "--format", "csv", "--output", "angles.csv"], capsys, tmp_path,
                         monkeypatch)
    assert code == 1  # the third pose is unreachable
    ik_rows = _rows((tmp_path / "angles.csv").read_text())
    code, out, err = run(["fk", "--input", "angles.csv", "--format", "csv"], capsys, tmp_path, monkeypatch)
    assert code == 1 and "1 of 4 rows passed through, not computed" in err and "angles.csv:4" in err
    rows = _rows(out)
    assert len(rows) == 4
    # The reachable poses come back (the round trip ik -> fk), the failed one keeps ik's reason.
    for k in (0, 1, 3):
        got = [float(rows[k][c]) for c in ("x_m", "y_m", "z_m")]
        np.testing.assert_allclose(got, p[k], rtol=0, atol=1e-12)
    assert rows[2]["status"] == "not computed: " + ik_rows[2]["status"]
    assert rows[2]["x_m"] == "nan"


def test_fk_reads_iks_csv_in_a_firmwares_frame(tmp_path, capsys, monkeypatch):
    cfg = str(EXAMPLES / "klipper-printer.cfg")
    q = np.array([[0.0, 0.0, 60.0], [20.0, -15.0, 5.0]])
    (tmp_path / "q.csv").write_text("x_mm,y_mm,z_mm\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in q.tolist()))
    code, _, err = run(["ik", "--robot", cfg, "--convention", "klipper", "--input", "q.csv", "--format", "csv",
                        "--output", "a.csv"], capsys, tmp_path, monkeypatch)
    assert code == 0, err
    code, out, err = run(["fk", "--robot", cfg, "--convention", "klipper", "--input", "a.csv", "--format", "csv"],
                         capsys, tmp_path, monkeypatch)
    assert code == 0, err
    got = np.array([[float(r[c]) for c in ("x_klipper_mm", "y_klipper_mm", "z_klipper_mm")] for r in _rows(out)])
    np.testing.assert_allclose(got, q, rtol=0, atol=1e-9)


def test_a_wide_header_without_the_columns_is_still_an_error(tmp_path, capsys, monkeypatch):
    (tmp_path / "w.csv").write_text("a,b,c,d\n1,2,3,4\n")
    code, out, err = run(["fk", "--input", "w.csv"], capsys, tmp_path, monkeypatch)
    assert code == 2 and "the header has 4 columns" in err and "Traceback" not in err
    (tmp_path / "short.csv").write_text("theta1_1_deg,theta1_2_deg,theta1_3_deg,status\n1,2,3\n")
    code, out, err = run(["fk", "--input", "short.csv"], capsys, tmp_path, monkeypatch)
    assert code == 2 and "expected 4 values, as the header has, got 3" in err


@pytest.mark.parametrize("robot", ["default"])
def test_the_units_hint_names_the_reach(robot, tmp_path, capsys, monkeypatch):
    reach = clavel.preset(robot).reach
    code, out, err = run(["ik", "--preset", robot, "50", "-20", "-700"], capsys, tmp_path, monkeypatch)
    assert f"the robot's reach ({reach!r} m)" in err
