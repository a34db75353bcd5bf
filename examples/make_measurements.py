"""Writes the example measurement files: examples/tracker.csv and examples/probe.csv.

Simulated, not measured: the robot of examples/as-built.toml (the "default" design as built)
is measured by a laser tracker at 40 random actuator angles (0.02 mm noise, clavel's base frame)
and by a bed probe at 40 points of a slightly tilted plane 850 mm below the shoulders (5 um
noise). `clavel calibrate --robot examples/default.toml --measurements examples/tracker.csv`
then recovers the as-built legs (docs/CALIBRATION.md). Run: python examples/make_measurements.py
(tests/calibration/test_example_files.py checks that the committed files are its output).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import clavel
from clavel.calibration import simulate

HERE = Path(__file__).resolve().parent


def tracker_csv(seed: int = 7) -> str:
    """The tracker file's text: recorded angles (deg) and measured positions (mm)."""
    rng = np.random.default_rng(seed)
    true = clavel.load_robot(HERE / "as-built.toml")
    data = simulate.positions(true, simulate.random_angles(true, 40, rng), 2e-5, rng)
    lines = ["# Simulated laser-tracker data of examples/as-built.toml (examples/make_measurements.py)",
             "theta1_1_deg,theta1_2_deg,theta1_3_deg,x_mm,y_mm,z_mm"]
    for th, p in zip(np.degrees(data.theta1), 1e3 * data.p):
        lines.append(",".join(f"{v:.6f}" for v in (*th, *p)))
    return "\n".join(lines) + "\n"


def probe_csv(seed: int = 8) -> str:
    """The probe file's text: the commanded positions (mm) at which the probe triggered."""
    rng = np.random.default_rng(seed)
    true = clavel.load_robot(HERE / "as-built.toml")
    nominal = clavel.load_robot(HERE / "default.toml")
    data = simulate.probes(true, nominal, rng.uniform(-0.25, 0.25, (40, 2)), (-0.85, 0.001, -0.0005), 5e-6, rng)
    lines = ["# Simulated bed-probe data of examples/as-built.toml commanded by examples/default.toml",
             "# (examples/make_measurements.py): the commanded position at each trigger",
             "x_mm,y_mm,z_mm"]
    for p in 1e3 * data.points:
        lines.append(",".join(f"{v:.6f}" for v in p))
    return "\n".join(lines) + "\n"


def main() -> None:
    (HERE / "tracker.csv").write_text(tracker_csv())
    (HERE / "probe.csv").write_text(probe_csv())
    print("wrote", HERE / "tracker.csv", "and", HERE / "probe.csv", file=sys.stderr)


if __name__ == "__main__":
    main()
