"""The example measurement files are what examples/make_measurements.py writes, and they
calibrate the nominal robot to the robot they were simulated from."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np

import clavel
from clavel.calibration import calibrate, read_csv, simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _writer():
    spec = importlib.util.spec_from_file_location("make_measurements", EXAMPLES / "make_measurements.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_files_are_the_writers_output():
    writer = _writer()
    assert (EXAMPLES / "tracker.csv").read_text() == writer.tracker_csv()
    assert (EXAMPLES / "probe.csv").read_text() == writer.probe_csv()


def test_tracker_file_recovers_the_as_built_robot():
    true = clavel.load_robot(EXAMPLES / "as-built.toml")
    nominal = clavel.load_robot(EXAMPLES / "default.toml")
    data = read_csv(EXAMPLES / "tracker.csv", "positions")
    res = calibrate(nominal, data, "full")
    theta = simulate.random_angles(true, 200, np.random.default_rng(3))
    nominal_err = np.abs(nominal.fk(theta) - true.fk(theta)).max()
    fitted_err = np.abs(res.robot.fk(theta) - true.fk(theta)).max()
    # 0.02 mm noise on 40 points: the fitted robot is within a few tenths of a mm of the truth
    # everywhere, where the nominal one is off by millimetres.
    assert nominal_err > 1e-3 and fitted_err < 0.1 * nominal_err
    assert math.isfinite(res.after.rms) and res.after.rms < 3 * 2e-5
