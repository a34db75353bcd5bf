"""Sizing figures marked usable are finite: bounds or masses so large that they overflow are a
named error (InputError), not maps of inf and NaN."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from clavel.errors import InputError
from clavel.motion import Trapezoidal, polyline, timed
from clavel.motion.sizing import cycle_sizing, workspace_sizing

POINTS = np.array([[0.0, 0.0, -0.8], [0.05, 0.0, -0.85]])


@pytest.mark.parametrize("speed, acceleration", [(1e200, 1.0), (1.0, 1e308), (1e160, 0.0)])
def test_workspace_sizing_of_overflowing_bounds_is_an_input_error(industrial, speed, acceleration):
    robot, params = industrial
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # and no RuntimeWarning before it
        with pytest.raises(InputError, match="not finite"):  # inf marked usable before
            workspace_sizing(robot, params, POINTS, speed=speed, acceleration=acceleration)


def test_workspace_sizing_of_a_huge_mass_is_an_input_error(industrial):
    robot, params = industrial
    with pytest.raises(InputError, match="not finite"):
        workspace_sizing(robot, dataclasses.replace(params, payload_mass=1e308), POINTS, speed=1.0, acceleration=1.0)


def test_workspace_sizing_of_ordinary_bounds_is_finite_where_usable(industrial):
    robot, params = industrial
    w = workspace_sizing(robot, params, POINTS, speed=2.0, acceleration=30.0)
    assert w.usable.all() and np.isfinite(w.worst_torque).all()


def test_cycle_sizing_of_a_huge_mass_is_an_input_error(industrial):
    robot, params = industrial
    tr = timed(polyline([[0.0, 0.0, -0.8], [0.05, 0.0, -0.8]]), Trapezoidal(1.0, 10.0), 1e-2)
    with pytest.raises(InputError, match="the cycle fails at t = 0.0000 s"):  # inf torques before
        cycle_sizing(robot, dataclasses.replace(params, payload_mass=1e308), tr)
