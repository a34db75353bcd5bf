"""Hostile calibrations: every parameter fixed under a robust loss, a coordinate of 1e300, values
that overflow in the fit. Each is a result or a named error (InputError naming the row), never a
TypeError or scipy's raw ValueError (exit 3 on the command line before)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from clavel.calibration import Positions, calibrate, simulate
from clavel.errors import InputError

NOISE = 2e-5


@pytest.fixture
def data(nominal, rng):
    true, _ = simulate.random_robot(nominal, "full", 1e-3, rng)
    return simulate.positions(true, simulate.random_angles(true, 40, rng), NOISE, rng)


@pytest.mark.parametrize("loss", ["soft_l1", "huber", "cauchy", "linear"])
def test_every_parameter_fixed_keeps_the_start_under_any_loss(nominal, data, loss):
    # rcond = 1 holds every combination at its start (TypeError at the robust scale, None, before).
    res = calibrate(nominal, data, "encoder", loss=loss, deficient="fix", rcond=1.0)
    assert res.nfev == 0 and res.message == "nothing to fit"
    assert res.after.rms == res.before.rms  # the robot is the start's
    assert np.array_equal(res.deviations, np.zeros_like(res.deviations))
    if loss != "linear":
        r = res._problem.evaluate(np.zeros(0))[0].r
        median = float(np.median(np.abs(r)))
        assert res.f_scale == pytest.approx(1.5 * 1.4826 * median, rel=1e-6)


@pytest.mark.parametrize("value", [1e300, -1e300, 1e150])
@pytest.mark.parametrize("loss", ["soft_l1", "linear"])
def test_a_coordinate_far_outside_the_reach_is_an_input_error_naming_the_point(nominal, data, value, loss):
    p = data.p.copy()
    p[3, 0] = value
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no numpy or scipy warning before the error
        with pytest.raises(InputError, match="point 4: a residual of") as e:
            calibrate(nominal, Positions(data.theta1, p), "full", loss=loss)
    assert "its units" in str(e.value)


@pytest.mark.parametrize("value", [math.inf, math.nan])
def test_a_non_finite_coordinate_is_refused_by_the_data(data, value):
    p = data.p.copy()
    p[3, 0] = value
    with pytest.raises(InputError, match=r"p\[3, 0\] is .*: measurements must be finite"):
        Positions(data.theta1, p)


def test_a_residual_just_inside_the_bound_is_fitted(nominal, data):
    # A gross outlier below the bound (a few reaches) is data for the robust loss, not an error.
    p = data.p.copy()
    p[3, 0] += 3.0
    res = calibrate(nominal, Positions(data.theta1, p), "full", loss="soft_l1")
    assert res.outliers[0] == "point 4"
    assert np.isfinite(res.after.rms)
