"""Non-finite results never carry status 0 in the dynamics: finite inputs whose products overflow
(a platform speed of 1e160 m/s, a mass of 1e308 kg) fail their sample as NON_FINITE_INPUT, as
the kinematics do; a single failed sample raises an error whose message is a sentence."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from clavel.errors import NonFiniteInputError
from clavel.motion import gravity_torques, inverse_dynamics, joint_motion, platform_motion
from clavel.robot import BatchFailureWarning
from clavel.status import Reason

P = np.array([[0.0, 0.0, -0.8], [0.05, -0.02, -0.8]])


@pytest.mark.parametrize("speed", [1e160, 1e200, 1e308])
def test_a_huge_platform_speed_fails_its_sample_not_status_0(industrial, speed):
    robot, params = industrial
    v = np.array([[0.1, 0.0, 0.0], [speed, 0.0, 0.0]])
    for d in (joint_motion(robot, P, v), inverse_dynamics(robot, params, P, v)):
        # Before: status 0 with NaN theta1_ddot (1e160 squared overflows).
        assert d.status.tolist() == [0, Reason.NON_FINITE_INPUT]
        assert np.isfinite(d.theta1_ddot[0]).all() and np.isnan(d.theta1_ddot[1]).all()


def test_a_huge_joint_rate_fails_its_sample(industrial):
    robot, params = industrial
    theta = robot.ik(P)
    m = platform_motion(robot, theta, [[0.0, 0.0, 0.0], [1e160, 0.0, 0.0]])
    assert m.status.tolist() == [0, Reason.NON_FINITE_INPUT]


def test_results_marked_ok_are_finite_and_equal_to_the_sample_alone(industrial):
    robot, params = industrial
    v = np.array([[0.1, 0.0, 0.0], [1e160, 0.0, 0.0]])
    batch = inverse_dynamics(robot, params, P, v)
    alone = inverse_dynamics(robot, params, P[0], v[0])
    assert np.array_equal(batch.torque[0], alone.torque)


def test_gravity_torques_of_a_huge_mass_is_an_error_not_inf(industrial):
    robot, params = industrial
    heavy = dataclasses.replace(params, payload_mass=1e308)
    with pytest.raises(NonFiniteInputError) as e:  # inf, with no status, before
        gravity_torques(robot, heavy, P[0])
    assert str(e.value).startswith("inverse dynamics failed at [0, 0, -0.8]")
    with pytest.warns(BatchFailureWarning, match="2 of 2 positions failed"):
        tau = gravity_torques(robot, heavy, P)
    assert np.isnan(tau).all()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isfinite(gravity_torques(robot, params, P)).all()


def test_a_non_finite_input_error_reads_as_a_sentence(industrial):
    robot, params = industrial
    with pytest.raises(NonFiniteInputError) as e:
        joint_motion(robot, P[0], [np.nan, 0.0, 0.0])
    # Before: "('joint motion failed at ...', 'non_finite_input', None, 7, 0.0)".
    assert str(e.value) == "joint motion failed at [0, 0, -0.8]: input is NaN or infinite"


def test_no_runtime_warning_for_an_overflowing_sample(industrial):
    robot, params = industrial
    heavy = dataclasses.replace(params, payload_mass=1e308)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        d = inverse_dynamics(robot, heavy, P, [[1e160, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert (d.status == Reason.NON_FINITE_INPUT).all()
