"""The printer owner's day, as commands only: a printer.cfg, probe data in Klipper's bed
coordinates, ``calibrate --convention klipper --klipper``, the Klipper block to paste back, and
``ik --convention klipper`` with the calibrated robot file. Each command runs as the owner runs
it (``python -m clavel`` in a subprocess); the Python API is used only to simulate the printer
being measured and to check the answers by another route."""

from __future__ import annotations

import csv
import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel.calibration import calibrate, simulate
from clavel.conventions import CONVENTIONS
from clavel.firmware.klipper import from_klipper, read_klipper

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
KLIPPER = CONVENTIONS["klipper"]


def clavel_command(*argv: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """``python -m clavel ARGV`` in ``cwd``, as a shell runs it."""
    return subprocess.run([sys.executable, "-m", "clavel", *argv], cwd=cwd, capture_output=True, text=True,
                          env={**os.environ, "COLUMNS": "100"}, timeout=300)


def _printer_cfg() -> str:
    """examples/klipper-printer.cfg with what a real one has besides: the endstops (stepper_c its
    own) and a minimum z."""
    text = (EXAMPLES / "klipper-printer.cfg").read_text()
    text = text.replace("[stepper_a]\n", "[stepper_a]\nposition_endstop: 252.3\n", 1)
    text = text.replace("[stepper_c]\n", "[stepper_c]\nposition_endstop: 251.8\n", 1)
    return text.replace("shoulder_height: 412.900\n", "shoulder_height: 412.900\nminimum_z_position: -2\n", 1)


def _block(text: str) -> dict[str, str]:
    """The ``[section] option`` -> value text of a Klipper block."""
    out, section = {}, ""
    for line in text.splitlines():
        m = re.fullmatch(r"\[(\w+)\]", line.strip())
        if m:
            section = m.group(1)
        elif ":" in line and not line.startswith("#"):
            key, value = line.split(":", 1)
            out[f"[{section}] {key.strip()}"] = value.strip()
    return out


@pytest.fixture(scope="module")
def day(tmp_path_factory):
    d = tmp_path_factory.mktemp("owners-day")
    (d / "printer.cfg").write_text(_printer_cfg())
    printer, height_mm = from_klipper(read_klipper(d / "printer.cfg"))
    # The printer as built (what the owner does not know): forearms and endstop angles off, the
    # bed 0.4 mm above Klipper's z = 0 and slightly tilted. Probed at 40 points, 5 um noise.
    rng = np.random.default_rng(22)
    true = printer.as_built(forearm=[printer.forearm + e for e in (2e-4, -1e-4, 3e-4)],
                            zero_offset=[0.002, -0.001, 0.0015])
    plane = (-height_mm / 1e3 + 0.0004, 0.0005, -0.0003)
    probe = simulate.probes(true, printer, rng.uniform(-0.07, 0.07, (40, 2)), plane, 5e-6, rng)
    bed_mm = 1e3 * KLIPPER.p_to_position(probe.points, height_mm / 1e3)  # what Klipper reported
    (d / "probe.csv").write_text("x_mm,y_mm,z_mm\n" + "".join(",".join(f"{v:.6f}" for v in q) + "\n" for q in bed_mm))
    return {"dir": d, "printer": printer, "height_mm": height_mm, "true": true, "plane": plane,
            "probe_mm": bed_mm}


@pytest.fixture(scope="module")
def calibrated(day):
    d = day["dir"]
    done = clavel_command("calibrate", "--robot", "printer.cfg", "--convention", "klipper", "--measurements",
                          "probe.csv", "--kind", "probe", "--parameters", "klipper", "--deficient", "fix",
                          "--klipper", "--output", "calibrated.toml", cwd=d)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    return done.stdout


def test_the_calibration_is_the_apis(day, calibrated):
    # The same fit by the API, on the probe points converted to clavel's base frame by hand
    # (clavel's frame is Klipper's turned by -30 degrees about z, z down by the shoulder height).
    from clavel.calibration import Probes

    done = clavel_command("calibrate", "--robot", "printer.cfg", "--convention", "klipper", "--measurements",
                          "probe.csv", "--kind", "probe", "--parameters", "klipper", "--deficient", "fix",
                          "--format", "json", cwd=day["dir"])
    assert done.returncode == 0, done.stderr
    q = np.round(day["probe_mm"], 6)
    c, s, h = np.cos(np.radians(-30)), np.sin(np.radians(-30)), day["height_mm"]
    points = np.column_stack([c * q[:, 0] - s * q[:, 1], s * q[:, 0] + c * q[:, 1], q[:, 2] - h]) / 1e3
    api = calibrate(day["printer"], Probes(points), "klipper", deficient="fix")
    got = {p["name"]: p["deviation"] for p in json.loads(done.stdout)["parameters"]}
    for p in api.parameters:
        assert got[p.name] == pytest.approx(p.value, rel=1e-6, abs=1e-10), p.name


def test_the_klipper_block_is_complete_and_convert_gives_it_to_the_digit(day, calibrated):
    d = day["dir"]
    block = _block(calibrated[calibrated.index("# The Klipper settings"):calibrated.index("# Klipper cannot express")])
    for key in ("[printer] kinematics", "[printer] shoulder_radius", "[printer] shoulder_height",
                "[printer] minimum_z_position"):
        assert key in block, key
    for s in ("stepper_a", "stepper_b", "stepper_c"):
        for option in ("angle", "upper_arm_length", "lower_arm_length", "position_endstop"):
            value = block[f"[{s}] {option}"]
            assert re.fullmatch(r"-?\d+\.\d{1,6}", value), (s, option, value)  # six decimals at most
    assert block["[printer] minimum_z_position"] == "-2.0"  # the printer.cfg's, kept
    done = clavel_command("convert", "--robot", "calibrated.toml", "--to", "klipper", "--klipper-config",
                          "printer.cfg", cwd=d)
    assert done.returncode == 0, done.stderr
    assert _block(done.stdout) == block


def test_the_new_settings_put_the_nozzle_on_the_true_bed(day, calibrated):
    # Klipper with the pasted block: it homes (its angle at each endstop is its model's angle at
    # (0, 0, position_endstop)), then commands the angles of its model for a target. The true
    # printer turns each arm by the same amount from the endstop. The nozzle's height above the
    # true bed is the target's, within the probe noise near the bed; the old settings miss it
    # by the 0.4 mm of the bed and more.
    true, plane = day["true"], day["plane"]

    def nozzle_heights(cfg_text: str, targets_mm: np.ndarray) -> np.ndarray:
        cfg = read_klipper(cfg_text)
        model, h = from_klipper(cfg)
        old, h_old = day["printer"], day["height_mm"]
        old_endstops = read_klipper(day["dir"] / "printer.cfg").position_endstop_mm
        # The physical angle at each endstop, in the true robot's count (the old settings' homing).
        at_endstop = np.array([old.ik(np.array([0.0, 0.0, (e - h_old) / 1e3]))[i] for i, e in enumerate(old_endstops)])
        homed = np.array([model.ik(np.array([0.0, 0.0, (e - h) / 1e3]))[i]
                          for i, e in enumerate(cfg.position_endstop_mm)])
        theta = model.ik(KLIPPER.position_to_p(targets_mm / 1e3, h / 1e3)) - homed + at_endstop
        p = true.fk(theta)
        return 1e3 * (p[:, 2] - (plane[0] + plane[1] * p[:, 0] + plane[2] * p[:, 1]))

    block = calibrated[calibrated.index("# The Klipper settings"):calibrated.index("# Klipper cannot express")]
    rng = np.random.default_rng(3)
    targets = np.column_stack([rng.uniform(-60, 60, (30, 2)), np.full(30, 0.2)])
    new = nozzle_heights(block, targets) - 0.2
    old = nozzle_heights(_printer_cfg(), targets) - 0.2
    assert np.max(np.abs(new)) < 0.02, new  # mm
    assert np.max(np.abs(old)) > 0.3


def test_ik_in_the_bed_frame_with_the_calibrated_file_is_the_apis(day, calibrated):
    d = day["dir"]
    rng = np.random.default_rng(4)
    targets = np.column_stack([rng.uniform(-60, 60, (25, 2)), rng.uniform(0, 150, 25)])
    lines = "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in targets.tolist())
    (d / "targets.csv").write_text("x_mm,y_mm,z_mm\n" + lines)
    done = clavel_command("ik", "--robot", "calibrated.toml", "--convention", "klipper", "--input", "targets.csv",
                          "--format", "csv", cwd=d)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no --shoulder-height needed: the calibrated file keeps the bed
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    got = np.array([[float(r[f"theta1_{i}_klipper_deg"]) for i in (1, 2, 3)] for r in rows])
    robot_file = clavel.robotfile.load_robot_file(d / "calibrated.toml")
    want = np.degrees(robot_file.robot.ik(KLIPPER.position_to_p(targets / 1e3, robot_file.shoulder_height)))
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
