"""clavel.calibration.klipper: a fit of the klipper set is Klipper's robot exactly (nothing left
over; the robot of the settings moves as the calibrated one); a full fit lists what Klipper
cannot express; the endstops round trip through Klipper's definition of position_endstop."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from clavel.calibration import calibrate, simulate
from clavel.calibration.klipper import klipper_legs, klipper_robot, klipper_settings
from clavel.firmware.klipper import from_klipper, klipper_position_mm_to_p

# The example printer.cfg: shoulder_radius 33.9, shoulder_height 412.9, arms 170 and 320 mm.
CFG = (Path(__file__).resolve().parents[2] / "examples" / "klipper-printer.cfg").read_text()


def _printer():
    robot, sh = from_klipper(CFG, platform_radius=0.03)
    return robot, sh


def test_klipper_set_is_expressible_and_moves_alike(rng):
    nominal, sh = _printer()
    true, _ = simulate.random_robot(nominal, "klipper", 1e-3, rng)
    data = simulate.positions(true, simulate.random_angles(true, 60, rng, -0.6, 0.6), 1e-5, rng)
    res = calibrate(nominal, data, "klipper")
    k = klipper_settings(res, shoulder_height_mm=sh)
    assert k.not_expressible == []
    assert set(k.settings) >= {"[printer] shoulder_radius", "[printer] shoulder_height", "[stepper_b] angle",
                               "[stepper_c] lower_arm_length"}
    # The robot of Klipper's numbers, fed the angles corrected by the endstop offsets, goes where
    # the calibrated robot goes.
    legs = klipper_legs(res.robot)
    radius = k.settings["[printer] shoulder_radius"] / 1e3
    kin = klipper_robot(legs, radius, np.mean([kl.height for kl in legs]), nominal)
    th = simulate.random_angles(res.robot, 20, rng, -0.5, 0.5)
    delta = np.array([kl.zero_offset for kl in legs])
    assert np.abs(kin.fk(th + delta) - res.robot.fk(th)).max() < 1e-12
    assert abs(k.settings["[stepper_a] angle"] - 30.0 - np.degrees(legs[0].angle)) < 1e-9


def test_endstops_round_trip(rng):
    """Klipper's position_endstop is the nozzle height at the centre when the endstop triggers;
    with the old endstops, the new ones put the same physical endstop angle (old angle plus the
    fitted offset) through the new model."""
    nominal, sh = _printer()
    true, _ = simulate.random_robot(nominal, "klipper", 1e-3, rng)
    res = calibrate(nominal, simulate.positions(true, simulate.random_angles(true, 60, rng, -0.6, 0.6), 1e-6, rng),
                    "klipper")
    pe_old = 1e3 * nominal.fk([0.5, 0.5, 0.5])[2] + sh
    k = klipper_settings(res, shoulder_height_mm=sh, position_endstop_mm=[pe_old] * 3)
    legs = klipper_legs(res.robot)
    sh_new = k.settings["[printer] shoulder_height"]
    kin = klipper_robot(legs, k.settings["[printer] shoulder_radius"] / 1e3, np.mean([kl.height for kl in legs]),
                        nominal)
    theta_old = nominal.ik(klipper_position_mm_to_p([0, 0, pe_old], sh))
    for i, s in enumerate("abc"):
        pe = k.settings[f"[stepper_{s}] position_endstop"]
        # In the calibrated frame the bed is at z = (mean shoulder height) - shoulder_height.
        z = pe / 1e3 + np.mean([kl.height for kl in legs]) - sh_new / 1e3
        theta_new = kin.ik(np.array([0.0, 0.0, z]))[i]
        assert abs(theta_new - (theta_old[i] + legs[i].zero_offset)) < 1e-9


def test_full_fit_lists_what_klipper_cannot_express(nominal, rng):
    true, _ = simulate.random_robot(nominal, "full", 1e-3, rng)
    res = calibrate(nominal, simulate.positions(true, simulate.random_angles(true, 60, rng), 2e-5, rng), "full")
    k = res.klipper()
    text = " ".join(k.not_expressible)
    for what in ("leg1: shoulder radius", "shoulder height", "along its axis", "tilted"):
        assert what in text
    assert any("shoulder_height: add" in n for n in k.notes)
    assert any("endstop angle" in n for n in k.notes)


def test_probe_fit_gives_shoulder_height_and_bed_slope(nominal, rng):
    true, _ = simulate.random_robot(nominal, "encoder", 1e-3, rng)
    data = simulate.probes(true, nominal, rng.uniform(-0.25, 0.25, (60, 2)), (-0.85, 0.003, 0.0), 1e-6, rng)
    k = calibrate(nominal, data, "encoder").klipper()
    assert abs(k.settings["[printer] shoulder_height"] - 850.0) < 0.05
    assert any("the bed's slope" in n for n in k.not_expressible)
