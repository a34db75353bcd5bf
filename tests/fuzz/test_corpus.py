"""The fuzzer's seed corpus replayed through every reader under the per-input watchdog
(readers.Watchdog: a clavel error or a result, within 1 s of CPU time and 256 MB of peak memory),
whole (the campaign mutates inputs of at most 1 KB), with the limits in force; and the issue's
files too large to commit (a 10 MB string, 100 MB CSVs, ``/dev/zero``), made here, refused by
the size limit before they are read."""

from __future__ import annotations

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import readers  # noqa: E402

import clavel  # noqa: E402, F401 - registers the firmwares' formats
from clavel import limits  # noqa: E402
from clavel.errors import ClavelError  # noqa: E402

SEEDS = [(name, entry) for name in readers.READERS for entry, _ in readers.seeds(name)]


@pytest.fixture(scope="module", autouse=True)
def _warm() -> None:
    for name in readers.READERS:  # first calls import what they need (yaml, ...): not the inputs' cost
        readers.warm(name)


def test_every_reader_has_a_seed_corpus_and_the_issue_s_files_are_in_it():
    assert {name for name, _ in SEEDS} == set(readers.READERS)
    issue = {f"{name}/{entry}" for name, entry in SEEDS if entry.startswith("issue-")}
    assert {"robot/issue-100000-blank-lines.toml", "robot/issue-klipper-50000-blank-lines.cfg",
            "robot/issue-kinematics-27-newlines.yaml", "robot/issue-dotted-key-50000-parts.toml",
            "robot/issue-header-50000-parts.toml", "robot/issue-5000-digits.toml",
            "robot/issue-truncated-printer.cfg", "robot/issue-arabic-indic-641.txt",
            "fluidnc/issue-600-levels.yaml", "dynamics/issue-deep-brackets.toml",
            "tolerances/issue-deep-brackets.toml", "dynamics/issue-5000-digits.toml",
            "tolerances/issue-5000-digits.toml", "grblhal/issue-5000-digits.txt",
            "gcode/issue-200000-parentheses.gcode", "calibration/issue-inf.csv"} <= issue


@pytest.mark.parametrize("name, entry", SEEDS, ids=[f"{n}/{e}" for n, e in SEEDS])
def test_each_seed_is_read_or_refused_within_the_bounds(name, entry):
    data = dict(readers.seeds(name))[entry]
    error = readers.Watchdog().run(readers.READERS[name], data)  # raises Defect over a bound
    assert error is None, f"{name}/{entry}: {type(error).__name__}: {error}"


def _over_the_size_limit(path, first: bytes, size: int) -> str:
    """A file of ``size`` bytes starting with ``first`` (the rest a hole: never written, and never
    read, since the size refuses it)."""
    with open(path, "wb") as f:
        f.write(first)
        f.truncate(size)
    return str(path)


def _big_files(tmp_path):
    from clavel.calibration.data import read_csv
    from clavel.calibration.tolerance import load_tolerances
    from clavel.cli._common import _read_file
    from clavel.motion.params import load_dynamics
    from clavel.motion.sources import read_gcode
    from clavel.robotfile import load_robot_file

    robot = (readers.seeds("robot")[0][1])
    return [
        ("robot-10-MB-string", load_robot_file, _over_the_size_limit(
            tmp_path / "r.toml", robot + b'\nx = "', 10 * 2**20), "config_bytes"),
        ("pose-csv-100-MB", lambda p: _read_file(p, ("x", "y", "z")), _over_the_size_limit(
            tmp_path / "p.csv", b"x_mm,y_mm,z_mm\n0,0,-700\n", 100 * 2**20), "data_bytes"),
        ("calibration-csv-100-MB", lambda p: read_csv(p, "probe"), _over_the_size_limit(
            tmp_path / "c.csv", b"x_mm,y_mm,z_mm\n0,0,-850\n", 100 * 2**20), "data_bytes"),
        ("robot-dev-zero", load_robot_file, "/dev/zero", "config_bytes"),
        ("dynamics-dev-zero", load_dynamics, "/dev/zero", "config_bytes"),
        ("tolerances-dev-zero", load_tolerances, "/dev/zero", "config_bytes"),
        ("gcode-dev-zero", read_gcode, "/dev/zero", "data_bytes"),
        ("calibration-dev-zero", lambda p: read_csv(p, "probe"), "/dev/zero", "data_bytes"),
        ("poses-dev-zero", lambda p: _read_file(p, ("x", "y", "z")), "/dev/zero", "data_bytes"),
    ]


BIG = ["robot-10-MB-string", "pose-csv-100-MB", "calibration-csv-100-MB", "robot-dev-zero", "dynamics-dev-zero",
       "tolerances-dev-zero", "gcode-dev-zero", "calibration-dev-zero", "poses-dev-zero"]


@pytest.mark.parametrize("which", BIG)
def test_the_issue_s_large_files_are_refused_by_their_size(which, tmp_path):
    case = next(c for c in _big_files(tmp_path) if c[0] == which)
    _, read, path, limit = case
    outcome: list[BaseException] = []

    def reader(_: bytes) -> None:
        try:
            read(path)
        except ClavelError as e:
            outcome.append(e)
            raise

    assert readers.Watchdog().run(reader, b"") is None
    assert len(outcome) == 1
    message = str(outcome[0])
    assert message.startswith(f"{path}: the file is larger than {getattr(limits.current(), limit):,} bytes")
    assert f"(limit {limit} = " in message
