"""Calibration that cannot drift off: 100 noise draws per parameter set of probe and tracker
data of a printer-size robot, none fails, and every fit ends at the noise with a sane robot.

Before the fit was globalised (docs/CALIBRATION.md, "The fit"), probe data with the full set
and deficient="fix" failed on about half of these draws: the first solve let the weak
combinations carry the robot off (zero offsets of tens of degrees) until its direct kinematics
failed, and each re-solve started from there.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel.calibration import calibrate, simulate

PRINTER = Path(__file__).resolve().parents[2] / "examples" / "klipper-printer.cfg"
NOISE = 1e-5  # 10 um
DRAWS = 100


def _draw(nominal: clavel.Delta, kind: str, seed: int):
    """A printer as built (arms +-0.3 mm, encoder zeros +-0.17 deg) and 60 points of its data."""
    rng = np.random.default_rng(seed)
    true = nominal.as_built(upper_arm=[nominal.upper_arm + rng.normal(0, 3e-4) for _ in range(3)],
                            forearm=[nominal.forearm + rng.normal(0, 3e-4) for _ in range(3)],
                            zero_offset=list(rng.normal(0, 0.003, 3)))
    if kind == "probe":
        bed = float(nominal.fk(np.array([[0.3, 0.3, 0.3]]))[0, 2])
        xy = rng.uniform(-0.07, 0.07, (60, 2))
        return true, simulate.probes(true, nominal, xy, (bed, 0.001, -0.0005), NOISE, rng)
    return true, simulate.positions(true, simulate.random_angles(true, 60, rng), NOISE, rng)


@pytest.mark.parametrize("parameters", ["encoder", "klipper", "full"])
@pytest.mark.parametrize("kind", ["probe", "positions"])
def test_no_draw_fails_and_every_fit_reaches_the_noise(kind, parameters):
    nominal = clavel.load_robot(PRINTER)
    failures, worse, worst_sigma, worst_zero = [], [], 0.0, 0.0
    for seed in range(DRAWS):
        _, data = _draw(nominal, kind, seed)
        try:
            res = calibrate(nominal, data, parameters, deficient="fix")
        except clavel.ClavelError as e:  # a named error is still a failure here
            failures.append((seed, str(e)[:120]))
            continue
        if res.after.rms > res.before.rms:
            worse.append(seed)
        worst_sigma = max(worst_sigma, abs(res.sigma / NOISE - 1.0))
        zeros = [abs(p.value) for p in res.parameters if p.name.endswith("zero_offset")]
        worst_zero = max([worst_zero, *zeros])
    assert failures == [] and worse == []
    # The robot stays a robot: no zero offset beyond 2 degrees (the draws' are within 0.5).
    assert worst_zero < math.radians(2.0)
    if parameters == "full":
        # The full set can express these printers, so the fit ends at the noise: the noise it
        # estimates from its residuals is the simulated one (to the spread of an estimate from
        # 60 points); the smaller sets leave the arms' errors over.
        assert worst_sigma < 0.3


def test_held_combinations_say_the_error_bars_are_conditional():
    nominal = clavel.load_robot(PRINTER)
    _, data = _draw(nominal, "probe", 0)
    res = calibrate(nominal, data, "full", deficient="fix")
    assert res.fixed
    text = res.summary()
    assert "conditional on the" in text and "cannot improve the robot's scale away from the bed" in text
    d = res.to_dict()
    assert d["standard_errors"] == "conditional on the held combinations" and len(d["notes"]) == 2
    res2 = calibrate(nominal, _draw(nominal, "positions", 0)[1], "encoder")
    assert res2.to_dict()["standard_errors"] == "unconditional" and res2.notes() == []


def test_unknown_frame_rotation_is_reported():
    nominal = clavel.preset("default")
    rng = np.random.default_rng(5)
    rho, t = np.array([0.3, -0.2, 1.1]), np.array([0.1, 0.2, 0.3])
    data = simulate.positions(nominal, simulate.random_angles(nominal, 40, rng), 1e-6, rng, frame=(rho, t))
    res = calibrate(nominal, data, "encoder")
    # The true rotation of the instrument frame, independently: Rodrigues' formula.
    angle = float(np.linalg.norm(rho))
    k = rho / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    assert res.frame_rotation is not None and res.frame_rotation_start is not None
    assert np.abs(res.frame_rotation - R).max() < 1e-5
    d = res.to_dict()
    assert np.allclose(d["frame_rotation"], res.frame_rotation) and np.allclose(d["frame_rotation_start"],
                                                                               res.frame_rotation_start)
    assert "starting rotation R0" in res.summary()
