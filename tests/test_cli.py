"""The command line (clavel.cli): snapshot tests of exit status, stdout and stderr.

Each case of ``CASES`` runs ``clavel.cli.main(argv)`` in-process, in a temporary folder holding the
input files of ``FILES``, and compares what it printed with ``tests/snapshots/<case>.txt``, exactly.
The one normalisation: argparse's own usage lines (which differ between Python versions) are
replaced by ``[usage]``; the error line after them is compared as printed.

To regenerate the snapshots after an intended change of output, run

    CLAVEL_UPDATE_SNAPSHOTS=1 python -m pytest tests/test_cli.py

and review the diff of tests/snapshots/ before committing it.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel import cli

SNAPSHOTS = Path(__file__).resolve().parent / "snapshots"
UPDATE = os.environ.get("CLAVEL_UPDATE_SNAPSHOTS") == "1"

KLIPPER_CFG = """\
[stepper_a]
upper_arm_length: 170.000
lower_arm_length: 320.000

[printer]
kinematics: rotary_delta
shoulder_radius: 33.900
shoulder_height: 412.900
"""

MY_DELTA = """\
name = "my delta"
units = { length = "mm", angle = "deg" }

[geometry]
base_radius = 200
platform_radius = 50
upper_arm = 300
forearm = 800
"""

FILES = {
    "poses.csv": "x_m,y_m,z_m\n0,0,-0.7\n0.15,0,-1.1\n\n# a comment\n0.05 -0.02 -0.7\n",
    "ok.csv": "0,0,-0.7\n0.05,-0.02,-0.7\n",
    "sing.csv": "0,0,-0.7\n0,0,-1.0897247358851685\n0.5,0.5,-0.1\n",
    "bad.csv": "x,y,z\n0,0,-0.7\n0.1,abc,-0.7\n",
    "short.csv": "0,0,-0.7\n0.1,-0.7\n",
    "nan.csv": "x,y,z\n0,0,-0.7\n0.1,0.0,nan\n",
    "empty.csv": "x,y,z\n",
    "bad.toml": MY_DELTA.replace("forearm = 800", "forearm = -3"),
    "typo.toml": MY_DELTA.replace("forearm = 800", "forarm = 800"),
    "my-delta.toml": MY_DELTA,
    "printer.cfg": KLIPPER_CFG,
    "arms.cfg": KLIPPER_CFG.replace("[printer]", "[stepper_b]\nupper_arm_length: 175\n\n[printer]"),
    "as-built.toml": (Path(__file__).resolve().parent.parent / "examples" / "as-built.toml").read_text("utf-8"),
    "config.yaml": (Path(__file__).resolve().parent.parent / "examples" / "fluidnc-config.yaml").read_text("utf-8"),
    "settings.txt": (Path(__file__).resolve().parent.parent / "examples" / "grblhal-settings.txt").read_text("utf-8"),
}
NPY = {
    "poses.npy": np.array([[0.0, 0.0, -0.7], [0.05, -0.02, -0.7]]),
    "bad.npy": np.zeros((2, 2)),
    "nan.npy": np.array([[0.0, 0.0, -0.7], [0.0, np.inf, -0.7]]),
}

CASES = {
    # success, exit 0
    "demo": "demo",
    "ik-single": "ik 0.05 -0.02 -0.7",
    "ik-mm-rad": "ik --units mm --angles rad 50 -20 -700",
    "ik-branch": "ik --branch out,in,out 0 0 -0.8",
    "ik-branch-index": "ik --branch 7 0 0 -0.8",
    "ik-exponent": "ik -1e-3 0 -0.7",
    "ik-robot-file": "ik --robot my-delta.toml --units mm 50 -20 -700",
    "ik-csv-out": "ik --input ok.csv --format csv --precision 9",
    "ik-npy-json": "ik --input poses.npy --format json --precision 9",
    "fk-single": "fk -7.1 -7.1 -7.1",
    "fk-above": "fk --assembly above -- -40 -30 -35",
    "jacobian-single": "jacobian 0.05 -0.02 -0.7",
    "jacobian-json": "jacobian --format json --precision 9 0 0 -0.9",
    "singularity-none": "singularity 0.05 -0.02 -0.7",
    "convert-tutorial-toml": "convert --from tutorial --f 457.3 --e 115 --rf 112 --re 232 --to toml",
    "convert-klipper-toml": "convert --from klipper printer.cfg --to toml --units mm",
    "convert-klipper-klipper": "convert --from klipper printer.cfg --to klipper",
    "convert-williams-json": "convert --from williams --sB 0.567 --sP 0.076 --L 0.524 --l 1.244 --to json",
    "convert-preset-klipper": "convert --preset default --to klipper --shoulder-height 1200",
    "convert-preset-tutorial": "convert --preset default --to tutorial",
    "convert-robot-williams": "convert --robot my-delta.toml --to williams --units mm",
    "convert-toml-toml": "convert --from toml my-delta.toml --to toml --angles rad --name renamed",
    "convert-klipper-per-arm": "convert --from klipper arms.cfg --to toml",
    "convert-as-built-klipper": "convert --robot as-built.toml --to klipper --shoulder-height 400",
    "convert-as-built-tutorial": "convert --robot as-built.toml --to tutorial",
    "convert-as-built-toml": "convert --robot as-built.toml --to toml --units mm",
    # near a singularity: a note on stderr, exit 0
    "ik-near-singular": "ik --units mm 0 0 -1089.7",
    "singularity-near": "singularity 0 0 -1.0897",
    # the answer is no, exit 1
    "ik-unreachable": "ik 0.15 0 -1.1",
    "ik-batch-unreachable": "ik --input poses.csv",
    "fk-no-assembly": "fk --preset long-arm 0 0 0",
    "singularity-singular": "singularity 0 0 -1.0897247358851685",
    "singularity-batch": "singularity --input sing.csv",
    # usage errors, exit 2
    "usage-missing-value": "ik 0 -1.1",
    "usage-not-a-number": "ik 0 abc -0.7",
    "usage-bad-choice": "ik --format xml 0 0 -0.7",
    "usage-bad-branch": "ik --branch sideways 0 0 -0.7",
    "usage-both-inputs": "ik --input ok.csv 0 0 -0.7",
    "usage-unknown-command": "simulate",
    "usage-bad-units": "ik --units cm 0 0 -700",
    "usage-bad-target": "convert --preset default --to urdf",
    "usage-robot-and-preset": "ik --robot my-delta.toml --preset default 0 0 -0.7",
    "usage-convert-missing-option": "convert --from tutorial --f 457.3 --to toml",
    "usage-convert-klipper-height": "convert --preset default --to klipper",
    # input errors, exit 2
    "unknown-preset": "ik --preset nope 0 0 -0.7",
    "bad-robot-file": "ik --robot bad.toml 0 0 -0.7",
    "robot-file-typo": "singularity --robot typo.toml 0 0 -0.7",
    "missing-robot-file": "ik --robot absent.toml 0 0 -0.7",
    "missing-input-file": "ik --input absent.csv",
    "malformed-csv-value": "ik --input bad.csv",
    "malformed-csv-columns": "ik --input short.csv",
    "empty-csv": "ik --input empty.csv",
    "malformed-npy-shape": "ik --input bad.npy",
    "nan-on-command-line": "ik nan 0 -0.7",
    "nan-in-csv": "ik --input nan.csv",
    "inf-in-npy": "singularity --input nan.npy",
    "williams-bad-legs": "convert --from toml skewed.toml --to williams",
}
FILES["skewed.toml"] = MY_DELTA + "leg_angles = [0, 100, 240]\n"

EXPECTED_EXIT = {name: 0 for name in CASES}
EXPECTED_EXIT.update({n: 1 for n in ("ik-unreachable", "ik-batch-unreachable", "fk-no-assembly",
                                     "singularity-singular", "singularity-batch")})
EXPECTED_EXIT.update({n: 2 for n in CASES if n.startswith(("usage-", "unknown-", "bad-", "robot-file-", "missing-",
                                                           "malformed-", "empty-", "nan-", "inf-", "klipper-",
                                                           "williams-"))})


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder holding the input files, as the current directory; a fixed terminal width."""
    for name, text in FILES.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    for name, array in NPY.items():
        np.save(tmp_path / name, array)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("COLUMNS", "100")
    return tmp_path


def _without_notes(err: str) -> str:
    """stderr without its ``clavel: note:`` lines (what a source's frame is, on convert)."""
    return "".join(line for line in err.splitlines(keepends=True) if not line.startswith("clavel: note: "))


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    code = cli.main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _normalise(stderr: str) -> str:
    """argparse's usage paragraph -> "[usage]"."""
    return re.sub(r"usage: .*?(?=^clavel[^\n]*: error: )", "[usage]\n", stderr, flags=re.S | re.M)


def _render(command: str, code: int, out: str, err: str) -> str:
    return f"$ clavel {command}\nexit status: {code}\n--- stdout\n{out}--- stderr\n{_normalise(err)}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_snapshot(name, workdir, capsys):
    command = CASES[name]
    code, out, err = run(shlex.split(command), capsys)
    assert code == EXPECTED_EXIT[name], f"exit status {code}; stderr: {err}"
    assert "Traceback" not in err
    if EXPECTED_EXIT[name] == 2:
        assert err.rstrip().splitlines()[-1].startswith("clavel") and ": error: " in err
        assert out == ""
    text = _render(command, code, out, err)
    path = SNAPSHOTS / f"{name}.txt"
    if UPDATE:
        SNAPSHOTS.mkdir(exist_ok=True)
        path.write_text(text, encoding="utf-8")
    assert path.exists(), f"no snapshot {path.name}: run with CLAVEL_UPDATE_SNAPSHOTS=1 to create it"
    assert text == path.read_text(encoding="utf-8")


def test_every_snapshot_file_has_a_case():
    stale = sorted(p.stem for p in SNAPSHOTS.glob("*.txt") if p.stem not in CASES)
    assert stale == []


# -- the data themselves ---------------------------------------------------------------------------------------
def test_csv_output_is_the_api_at_full_precision(workdir, capsys):
    code, out, err = run(["ik", "--input", "ok.csv", "--format", "csv"], capsys)
    assert (code, err) == (0, "")
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0] == ["x_m", "y_m", "z_m", "theta1_1_deg", "theta1_2_deg", "theta1_3_deg", "measure", "status"]
    p = [[0, 0, -0.7], [0.05, -0.02, -0.7]]
    theta = np.degrees(clavel.preset("default").ik(p))
    got = np.array([[float(x) for x in row[3:6]] for row in rows[1:]])
    np.testing.assert_array_equal(got, theta)
    np.testing.assert_array_equal([float(row[6]) for row in rows[1:]], clavel.preset("default").singularity(p).measure)
    assert [row[7] for row in rows[1:]] == ["ok", "ok"]


def test_json_output_parses_and_failed_rows_are_null(workdir, capsys):
    code, out, _ = run(["fk", "--preset", "long-arm", "--format", "json", "--angles", "rad", "0", "0", "0"], capsys)
    assert code == 1
    rows = json.loads(out)
    assert rows == [{"theta1_1_rad": 0.0, "theta1_2_rad": 0.0, "theta1_3_rad": 0.0, "x_m": None, "y_m": None,
                     "z_m": None, "status": "the forearms cannot meet (no assembly)"}]


# -- near a singularity: the note -----------------------------------------------------------------------------
NOTE = re.compile(r"^clavel: note: p = \[(.*)\] (m|mm)(, .*'s frame)? is (near|at) a singularity "
                  r"\((.*), below 0\.05\)$")


def test_the_all_legs_stretched_pose_gets_a_note_and_exit_0(workdir, capsys):
    # The pose, 0.02 mm from every leg stretched: cond(J) = 9.97, leg measures 0.015.
    robot = clavel.preset("default")
    s = robot.singularity([0.0, 0.0, -1.0897])
    assert s.kind == "none" and s.platform_to_joint_condition < 10 and s.measure < clavel.MEASURE_MIN
    for argv in (["ik", "--units", "mm", "0", "0", "-1089.7"], ["singularity", "--units", "mm", "0", "0", "-1089.7"]):
        code, out, err = run(argv + ["--format", "json"], capsys)
        assert code == 0, err
        (line,) = err.splitlines()
        m = NOTE.match(line)
        assert m and m.group(1) == "0.0, 0.0, -1089.7" and m.group(2) == "mm" and m.group(4) == "near", line
        assert m.group(5) == f"leg 1's measure |sin theta2 sin theta3| = {float(s.measure):.3g}" == \
            "leg 1's measure |sin theta2 sin theta3| = 0.015"
        (row,) = json.loads(out)
        assert row["measure"] == float(s.measure)  # the shortest text that reads back to the API's bits
    # A regular pose far from every singularity: no note.
    code, out, err = run(["ik", "0", "0", "-0.7"], capsys)
    assert (code, err) == (0, "")
    # The singular pose itself: ik answers (exit 0) and notes it at a singularity; singularity
    # answers "no" (exit 1) with its verdict and notes nothing more.
    code, _, err = run(["ik", "0", "0", "-1.0897247358851685"], capsys)
    assert code == 0 and NOTE.match(err.strip()).group(4) == "at" and "inverse singular: leg 1's" in err
    code, _, err = run(["singularity", "0", "0", "-1.0897247358851685"], capsys)
    assert code == 1 and len(err.splitlines()) == 1 and err.startswith("clavel: no: ")


def _bisect_det(robot, branch, at, lo, hi):
    """A root of det J_p along at(s) between lo and hi (opposite signs)."""
    det = lambda s: float(robot.singularity(at(s), branch).det_direct)  # noqa: E731
    assert det(lo) * det(hi) < 0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if det(lo) * det(mid) <= 0 else (mid, hi)
    return lo


def test_the_note_names_the_direct_term_near_a_type_2_singularity(workdir, capsys):
    # The golden table's sing-type2-generic: det J_p = 0 on p = (0, s, -0.7), knees out, out, in,
    # for the default robot's dimensions. 0.1 mm off it the pose is regular, every leg far from
    # its own singularity, and sigma_min(J_p) small.
    robot = clavel.preset("default")
    s_grid = np.linspace(-0.6, 0.6, 241)
    d = robot.analyse(np.column_stack([np.zeros_like(s_grid), s_grid, np.full_like(s_grid, -0.7)]),
                      ("out", "out", "in")).det_direct
    k = int(np.flatnonzero(np.isfinite(d[:-1]) & np.isfinite(d[1:]) & (np.sign(d[:-1]) != np.sign(d[1:])))[0])
    root = _bisect_det(robot, ("out", "out", "in"), lambda t: [0.0, t, -0.7], s_grid[k], s_grid[k + 1])
    y = repr(float(root) + 1e-4)
    code, out, err = run(["singularity", "--branch", "out,out,in", "--format", "csv", "0", y, "-0.7"], capsys)
    assert code == 0, err
    row = list(csv.DictReader(io.StringIO(out)))[0]
    assert row["kind"] == "none" and min(float(row[f"leg_measure_{i}"]) for i in (1, 2, 3)) > 0.05
    sigma = np.linalg.svd(robot.jacobians([0.0, float(y), -0.7], ("out", "out", "in")).direct,
                          compute_uv=False)[-1]
    assert float(row["measure"]) == pytest.approx(sigma, abs=1e-15) and sigma < clavel.MEASURE_MIN
    m = NOTE.match(err.strip())
    assert m and m.group(5) == f"the direct measure sigma_min(J_p) = {float(row['measure']):.3g}"


def test_the_note_of_a_batch_counts_the_poses_and_names_the_first(workdir, capsys):
    (workdir / "near.csv").write_text("0,0,-0.7\n0,0,-1.0897\n0,0,-1.0897247\n0.5,0.5,-0.1\n", encoding="utf-8")
    code, out, err = run(["ik", "--input", "near.csv", "--format", "csv"], capsys)
    rows = list(csv.DictReader(io.StringIO(out)))
    measures = [float(r["measure"]) for r in rows]
    near = [m < clavel.MEASURE_MIN for m in measures]  # nan (row 4, unreachable) is not near
    assert near == [False, True, True, False]
    lines = err.splitlines()
    assert code == 1 and len(lines) == 2 and lines[1].startswith("clavel: no: 1 of 4 poses unreachable")
    assert lines[0] == ("clavel: note: 2 of 4 poses near a singularity (singularity measure below 0.05; first at "
                        f"near.csv:2: leg 1's measure |sin theta2 sin theta3| = {measures[1]:.3g})")


def test_the_note_numbers_the_leg_in_the_conventions_order(workdir, capsys):
    # Clavel's leg 2 nearly stretched (0.2 mm inside the workspace along -u_2): the paper numbers
    # the legs 1, 3, 2 (its phi is clockwise), so its note and its columns name leg 3.
    robot = clavel.preset("default")
    phi = 2 * np.pi / 3
    d = -np.array([np.cos(phi), np.sin(phi), 0.0])
    lo, hi = 0.0, 1.5
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if robot.ik([mid * d + [0, 0, -0.9]], return_status=True)[1][0] == 0 else (lo, mid)
    p = (lo - 2e-4) * d + np.array([0.0, 0.0, -0.9])
    s = robot.singularity(p)
    assert s.measure_term == "leg 2" and s.measure < clavel.MEASURE_MIN and s.kind == "none"
    paper = clavel.conventions.convention("paper")
    q = paper.p_to_position(p)
    code, out, err = run(["singularity", "--convention", "paper", "--format", "json"] + [repr(float(x)) for x in q],
                         capsys)
    assert code == 0, err
    (row,) = json.loads(out)
    legs = [row[f"leg_measure_{i}_paper"] for i in (1, 2, 3)]
    assert int(np.argmin(legs)) == 2 and row["measure"] == pytest.approx(float(s.measure), abs=1e-12)
    assert NOTE.match(err.strip()).group(5).startswith("leg 3's measure")


def test_units_scale_input_and_output(workdir, capsys):
    _, metres, _ = run(["fk", "--format", "csv", "--angles", "rad", "-0.2", "-0.3", "-0.1"], capsys)
    _, millimetres, _ = run(["fk", "--format", "csv", "--angles", "rad", "--units", "mm", "-0.2", "-0.3", "-0.1"],
                            capsys)
    m = np.array([float(x) for x in metres.splitlines()[1].split(",")[3:6]])
    mm = np.array([float(x) for x in millimetres.splitlines()[1].split(",")[3:6]])
    np.testing.assert_allclose(mm, 1000 * m, rtol=1e-15)
    assert millimetres.splitlines()[0].endswith("x_mm,y_mm,z_mm,status")


def test_output_file_and_format_from_its_extension(workdir, capsys):
    code, out, err = run(["singularity", "--input", "poses.npy", "--output", "result.json"], capsys)
    assert (code, out, err) == (0, "", "")
    rows = json.loads((workdir / "result.json").read_text(encoding="utf-8"))
    assert [r["kind"] for r in rows] == ["none", "none"]
    code, _, _ = run(["ik", "--input", "poses.npy", "--output", "angles.csv"], capsys)
    assert code == 0
    assert (workdir / "angles.csv").read_text(encoding="utf-8").startswith("x_m,y_m,z_m,theta1_1_deg,")


def test_stdin_input(workdir, capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO("0 0 -0.7\n"))
    code, out, _ = run(["ik", "--input", "-", "--format", "csv", "--precision", "3"], capsys)
    assert (code, out.splitlines()[1]) == (0, "0.000,0.000,-0.700,-7.086,-7.086,-7.086,0.685,ok")


def test_stdin_with_a_byte_order_mark_keeps_its_first_pose(workdir, capsys, monkeypatch):
    raw = io.TextIOWrapper(io.BytesIO(b"\xef\xbb\xbf0,0,-0.7\n0.05,-0.02,-0.7\n"), encoding="utf-8")
    monkeypatch.setattr(sys, "stdin", raw)
    code, out, _ = run(["ik", "--input", "-", "--format", "csv"], capsys)
    assert code == 0 and len(out.splitlines()) == 3  # header and both poses


@pytest.mark.parametrize("name, content, message", [
    ("latin.csv", b"0,0,-0.7\n0.1,0\xe9,-0.7\n", "latin.csv:2: not UTF-8 text"),
    ("typo.csv", b"0,0,-0.7x\n0.05,-0.02,-0.7\n", "typo.csv:1: z: '-0.7x' is not a number"),
    ("comment.csv", b"0,0,-0.7 # note\n", "comment.csv:1: z: '-0.7 # note' is not a number"),
    # float() reads "1_0" as 10 and other scripts' digits as numbers; a value in a file is ASCII decimal.
    ("underscore.csv", b"0,0,-0.7\n1_0,0,-0.7\n", "underscore.csv:2: x: '1_0' is not a number"),
    ("spaced.csv", b"0 0 -0.7\n0 0 -0.7_5\n", "spaced.csv:2: z: '-0.7_5' is not a number"),
    ("digits.csv", "0,0,-0.7\n0,\u0661,-0.7\n".encode(), "digits.csv:2: y: '\u0661' is not a number"),
    # A field over the csv module's limit (131072 characters) raised csv.Error: exit 3; its line is
    # now over the line limit (clavel.limits, docs/LIMITS.md) before the csv module sees it.
    ("wide.csv", b"0,0,-0.7\n0," + b"1" * 131073 + b",-0.7\n", "wide.csv:2: a line of 131,080 characters (limit "),
    ("zero.npy", b"", "zero.npy: not a numeric .npy file"),
    ("huge.npy", b"\x93NUMPY\x01\x00v\x00{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000, 3), }"
                 + b" " * 43 + b"\n", "huge.npy: "),
], ids=lambda v: v if isinstance(v, str) and "." in v and " " not in v else "")
def test_malformed_input_files_are_input_errors(workdir, capsys, name, content, message):
    (workdir / name).write_bytes(content)
    code, out, err = run(["ik", "--input", name], capsys)
    assert (code, out) == (2, ""), err
    assert err.startswith(f"clavel: error: {message}") and "Traceback" not in err, err


def test_extra_arguments_are_named_by_their_subcommand(workdir, capsys):
    code, out, err = run(["ik", "0", "0", "-0.7", "1"], capsys)
    assert (code, out) == (2, "") and err.rstrip().endswith("clavel ik: error: unrecognized arguments: 1"), err


@pytest.mark.parametrize("option", ["--robot", "--preset"])
def test_an_empty_robot_option_is_a_usage_error(workdir, capsys, option):
    code, out, err = run(["ik", option, "", "0", "0", "-0.7"], capsys)
    assert (code, out) == (2, "") and f"clavel ik: error: {option} needs a" in err, err


def test_npy_extension_in_any_case(workdir, capsys):
    (workdir / "POSES.NPY").write_bytes((workdir / "poses.npy").read_bytes())
    assert run(["ik", "--input", "POSES.NPY"], capsys)[:2] == run(["ik", "--input", "poses.npy"], capsys)[:2]


def test_workspace_output_format_from_its_extension_and_json_without_infinity(workdir, capsys):
    code, _, err = run(["workspace", "--slabs", "16", "--sectors", "16", "--cells", "8", "--condition-max", "inf", "--output", "ws.json"], capsys)
    assert code == 0, err
    text = (workdir / "ws.json").read_text(encoding="utf-8")
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert data["condition_max"] is None and data["volume_m3"] > 0


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_on_a_terminal_for_large_batches(workdir, monkeypatch):
    n = cli.PROGRESS_THRESHOLD + 1
    np.save(workdir / "many.npy", np.tile([0.05, -0.02, -0.7], (n, 1)))
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert cli.main(["ik", "--input", "many.npy", "--output", "many.csv"]) == 0
    progress = terminal.getvalue()
    # tqdm's bar (issue 11: a maintained progress library): the command, a percentage, the rate
    # and the time left, cleared when done.
    assert progress.startswith("\rclavel ik:   0%|") and " poses/s]" in progress and "<" in progress
    assert len((workdir / "many.csv").read_text(encoding="utf-8").splitlines()) == n + 1


def test_no_progress_when_not_a_terminal_or_small(workdir, monkeypatch, capsys):
    n = cli.PROGRESS_THRESHOLD + 1
    np.save(workdir / "many.npy", np.tile([0.05, -0.02, -0.7], (n, 1)))
    assert cli.main(["ik", "--input", "many.npy", "--output", "many.csv"]) == 0
    assert capsys.readouterr().err == ""  # stderr is not a terminal here
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert cli.main(["ik", "--input", "ok.csv", "--output", "few.csv"]) == 0
    assert terminal.getvalue() == ""


def test_an_internal_error_is_a_message_not_a_traceback(workdir, capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(cli.poses, "_compute", broken)
    code, out, err = run(["ik", "0", "0", "-0.7"], capsys)
    assert (code, out) == (3, "")
    assert err == ("clavel: internal error: RuntimeError: boom (this is a bug in clavel; please report it with "
                   "the command that caused it)\n")


# -- --help: every subcommand has examples, and every example runs --------------------------------------------------
SUBCOMMANDS = ("demo", "ik", "fk", "jacobian", "singularity", "convert", "workspace", "report")


def _examples(help_text: str) -> list[tuple[str, int]]:
    """(command, expected exit status) of each "  clavel ..." line of a help text."""
    found = []
    for line in help_text.splitlines():
        m = re.match(r"^  (clavel [^ ].*?)(?:\s{2,}(.*))?$", line)
        if m:
            found.append((m.group(1), 1 if m.group(2) and "exit 1" in m.group(2) else 0))
    return found


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_help_has_examples_that_run(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "poses.csv").write_text("x,y,z\n0,0,-0.7\n0.05,-0.02,-0.7\n", encoding="utf-8")
    np.save(tmp_path / "angles.npy", np.array([[-0.2, -0.3, -0.1], [-0.1, -0.1, -0.1]]))
    (tmp_path / "my-delta.toml").write_text(MY_DELTA, encoding="utf-8")
    for name in ("printer.cfg", "config.yaml", "settings.txt", "as-built.toml"):
        (tmp_path / name).write_text(FILES[name], encoding="utf-8")
    code, out, err = run([command, "--help"], capsys)
    assert (code, err) == (0, "")
    assert f"usage: clavel {command}" in out
    examples = _examples(out)
    assert examples, f"clavel {command} --help shows no example"
    for example, expected in examples:
        argv = shlex.split(example)[1:]
        code, _, err = run(argv, capsys)
        assert code == expected, f"{example}: exit {code}, stderr {err!r}"


def test_top_level_help_lists_the_subcommands(capsys):
    code, out, _ = run(["--help"], capsys)
    assert code == 0
    for command in SUBCOMMANDS:
        assert f"    {command}" in out


def test_no_subcommand_runs_the_demo(capsys):
    assert run([], capsys)[:2] == run(["demo"], capsys)[:2]
    assert run([], capsys)[1].startswith("clavel demo: preset 'default'\n")


# -- the real entry point -------------------------------------------------------------------------------------------
def test_python_dash_m_clavel_matches_in_process(workdir, capsys):
    for argv in (["ik", "0.05", "-0.02", "-0.7"], ["ik", "--robot", "bad.toml", "0", "0", "-0.7"],
                 ["singularity", "0", "0", "-1.0897247358851685"]):
        expected = run(argv, capsys)
        done = subprocess.run([sys.executable, "-m", "clavel", *argv], capture_output=True, text=True,
                              env={**os.environ, "COLUMNS": "100"})
        assert (done.returncode, done.stdout, done.stderr) == expected


def test_the_example_files_work(capsys):
    examples = Path(__file__).resolve().parent.parent / "examples"
    code, out, err = run(["ik", "--input", str(examples / "poses.csv"), "--format", "csv"], capsys)
    assert (code, err) == (0, "")
    assert len(out.splitlines()) == 1 + 5
    code, out, err = run(["convert", "--from", "klipper", str(examples / "klipper-printer.cfg"), "--to", "json",
                          "--units", "mm"], capsys)
    assert (code, _without_notes(err)) == (0, "")
    assert json.loads(out)["geometry"] == {"base_radius": 67.8, "platform_radius": 33.9, "upper_arm": 170.0,
                                           "forearm": 320.0, "leg_angles": [0.0, 120.0, 240.0]}
    for name in ("default", "desktop", "long-arm"):
        # The example files are in mm, the presets' command-line default is m.
        from_file = run(["singularity", "--robot", str(examples / f"{name}.toml"), "--units", "m", "0", "0", "-0.3"],
                        capsys)
        assert from_file == run(["singularity", "--preset", name, "0", "0", "-0.3"], capsys)
        assert from_file[0] in (0, 1) and "error" not in from_file[2]


def test_convert_warns_what_it_drops_one_line_each_and_exits_0(workdir, capsys):
    robot = clavel.load_robot("as-built.toml")
    for target, export in (("klipper", lambda: clavel.conventions.to_klipper(robot, 400)),
                           ("williams", lambda: clavel.conventions.to_williams(robot)),
                           ("tutorial", lambda: clavel.conventions.to_tutorial(robot))):
        height = ["--shoulder-height", "400"] if target == "klipper" else []
        code, out, err = run(["convert", "--robot", "as-built.toml", "--to", target] + height, capsys)
        with pytest.warns(clavel.conventions.DroppedParameterWarning) as caught:
            export()
        assert code == 0 and out
        assert err.splitlines() == [f"clavel: warning: {w.message}" for w in caught], target
        assert len(caught) >= 5
    # A target that holds everything says nothing; a robot without per-leg values neither.
    for argv in (["convert", "--robot", "as-built.toml", "--to", "toml"], ["convert", "--robot", "as-built.toml",
                 "--to", "json"], ["convert", "--preset", "default", "--to", "klipper", "--shoulder-height", "400"]):
        code, out, err = run(argv, capsys)
        assert (code, err) == (0, ""), argv


def test_convert_json_holds_the_legs_and_limits_of_the_toml(workdir, capsys):
    code, out, err = run(["convert", "--robot", "as-built.toml", "--to", "json", "--units", "mm"], capsys)
    assert (code, err) == (0, "")
    doc = json.loads(out)
    assert sorted(doc) == ["geometry", "legs", "limits", "name", "units"]
    assert doc["legs"]["1"]["forearm"] == 800.35 and doc["legs"]["2"]["upper_arm"] == 299.8
    assert doc["limits"]["actuator_range"] == [-80.0, 95.0] and doc["limits"]["2"]["actuator_range"] == [-78.5, 95.0]
    # An unbounded end of a range is null (JSON has no infinity).
    Path("open.toml").write_text(MY_DELTA + "[limits]\nactuator_range = [-inf, 95]\n", encoding="utf-8")
    code, out, err = run(["convert", "--robot", "open.toml", "--to", "json"], capsys)
    assert (code, err) == (0, "") and json.loads(out)["limits"]["actuator_range"] == [None, 95.0]


def test_the_examples_of_docs_cli_md_run(tmp_path, monkeypatch, capsys):
    doc = (Path(__file__).resolve().parent.parent / "docs" / "CLI.md").read_text(encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "poses.csv").write_text("x,y,z\n0,0,-0.7\n0.05,-0.02,-0.7\n", encoding="utf-8")
    (tmp_path / "my-delta.toml").write_text(MY_DELTA, encoding="utf-8")
    for name in ("printer.cfg", "config.yaml", "settings.txt"):
        (tmp_path / name).write_text(FILES[name], encoding="utf-8")
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", doc, flags=re.S):
        for line in block.splitlines():
            line = line.split("#")[0].strip()
            if line.startswith("clavel ") and "COMMAND" not in line:
                commands.append(line.split(" > ")[0])
    assert len(commands) >= 10
    for command in commands:
        code, out, err = run(shlex.split(command)[1:], capsys)
        assert (code, _without_notes(err)) == (0, ""), command
    # And the outputs it shows.
    shown_outputs = re.findall(r"\$ (clavel .*)\n((?:(?!```).+\n)+)", doc)
    assert len(shown_outputs) == 2
    for shown in shown_outputs:
        code, out, _ = run(shlex.split(shown[0])[1:], capsys)
        assert out == shown[1], shown[0]


# The document that holds each subcommand's options besides docs/CLI.md (which points to it).
_OPTION_DOCS = {"calibrate": "CALIBRATION.md", "tolerance": "CALIBRATION.md", "motion": "DYNAMICS.md",
                "export": "DYNAMICS.md", "view": "VIEW.md", "compare": "DESIGN.md", "design": "DESIGN.md"}


def test_every_option_is_documented():
    """Every long option of every subcommand is named in docs/CLI.md or in the page it points to for
    that subcommand (a new option without its documentation fails here)."""
    import argparse

    docs = Path(__file__).resolve().parent.parent / "docs"
    cli_md = (docs / "CLI.md").read_text(encoding="utf-8")
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = []
    for name, command in sub.choices.items():
        text = cli_md + ((docs / _OPTION_DOCS[name]).read_text(encoding="utf-8") if name in _OPTION_DOCS else "")
        for action in command._actions:
            for option in action.option_strings:
                if option.startswith("--") and option != "--help" \
                        and not re.search(re.escape(option) + r"(?![\w-])", text):
                    missing.append(f"{name} {option}")
    assert missing == []
    assert set(sub.choices) == set(cli.COMMANDS)
