"""Limits exceeded between samples: the check refines the sampling where a bound is near, from the
motion itself, and finds what the samples alone miss."""

from __future__ import annotations

import numpy as np
import pytest

from clavel.errors import InputError
from clavel.motion import MotionLimits, check, inverse_dynamics, joint_motion, paths, polyline, timelaw


def _coarse_and_true(robot, params, dt, law=timelaw.Trapezoidal(1.7, 23.0)):
    """A line timed by ``law``, sampled every ``dt`` s, and the true peaks (sampled 1000 times
    finer from the same law: the reference)."""
    path = polyline([[-0.15, 0.02, -0.85], [0.16, -0.03, -0.8]])
    coarse = timelaw.timed(path, law, dt)
    dense = timelaw.timed(path, law, dt / 1000)
    d = inverse_dynamics(robot, params, dense.p, dense.v, dense.a)
    return coarse, np.abs(d.theta1_dot).max(axis=0), np.abs(d.torque).max(axis=0)


def test_a_joint_speed_excess_between_samples_is_found(industrial):
    robot, params = industrial
    coarse, true_speed, _ = _coarse_and_true(robot, params, 0.02)
    sampled = np.abs(joint_motion(robot, coarse.p, coarse.v, coarse.a).theta1_dot).max(axis=0)
    leg = int(np.argmax(true_speed - sampled))
    assert true_speed[leg] > sampled[leg] * 1.005        # the peak falls between samples
    bound = np.full(3, np.inf)
    bound[leg] = 0.5 * (sampled[leg] + true_speed[leg])  # above every sample, below the true peak
    limits = MotionLimits(joint_speed=bound)
    assert check(robot, coarse, params, limits, refine=0).of_kind("joint_speed") == []
    found = check(robot, coarse, params, limits).of_kind("joint_speed")
    assert len(found) == 1 and found[0].leg == leg + 1
    assert bound[leg] < found[0].value <= true_speed[leg] * (1 + 1e-9)
    assert coarse.t[0] < found[0].t_start <= found[0].t_end < coarse.t[-1]


def test_a_torque_excess_between_samples_is_found_and_the_motion_is_the_samples(industrial):
    robot, params = industrial
    # The jerk law: the torque peaks inside an acceleration phase, between two samples.
    coarse, _, true_torque = _coarse_and_true(robot, params, 0.013, timelaw.JerkLimited(1.7, 23.0, 400.0))
    d = inverse_dynamics(robot, params, coarse.p, coarse.v, coarse.a)
    sampled = np.abs(d.torque).max(axis=0)
    leg = int(np.argmax(true_torque / sampled))
    assert true_torque[leg] > sampled[leg] * 1.001
    bound = np.full(3, np.inf)
    bound[leg] = 0.5 * (sampled[leg] + true_torque[leg])
    limits = MotionLimits(torque=bound)
    assert check(robot, coarse, params, limits, refine=0).ok
    report = check(robot, coarse, params, limits)
    [f] = report.of_kind("torque")
    assert bound[leg] < f.value <= true_torque[leg] * (1 + 1e-9)
    # The report's motion stays the trajectory's own samples.
    assert report.motion.theta1.shape == coarse.p.shape


def test_no_refinement_without_the_motion_between_samples(industrial):
    robot, params = industrial
    coarse, true_speed, _ = _coarse_and_true(robot, params, 0.02)
    sampled_only = timelaw.Trajectory.from_samples(coarse.t, coarse.p, coarse.v, coarse.a)
    with pytest.raises(InputError, match="known at its samples only"):
        sampled_only.evaluate([0.1])
    sampled = np.abs(joint_motion(robot, coarse.p, coarse.v, coarse.a).theta1_dot).max(axis=0)
    limits = MotionLimits(joint_speed=sampled * (1 + 1e-9))
    assert check(robot, sampled_only, params, limits).ok


def test_the_evaluator_gives_the_samples_themselves():
    path = paths.pick_and_place((0.0, 0.0, -0.9), corner_radius=0.01, blend="clothoid")
    tr = timelaw.timed(path, timelaw.JerkLimited(2.0, 30.0, 1500.0), 1e-3)
    p, v, a, s = tr.evaluate(tr.t)
    assert np.array_equal(p, tr.p) and np.array_equal(v, tr.v) and np.array_equal(a, tr.a)
    assert np.array_equal(s, tr.s)


@pytest.mark.parametrize("kw, message", [({"refine": -1}, "refine must be"), ({"refine": 2.5}, "refine must be"),
                                         ({"near": 1.0}, "near must be")])
def test_bad_refinement_options_are_refused(industrial, kw, message):
    robot, params = industrial
    tr = timelaw.timed(polyline([[0, 0, -0.85], [0.1, 0, -0.85]]), timelaw.Trapezoidal(1.0, 10.0), 1e-3)
    with pytest.raises(InputError, match=message):
        check(robot, tr, params, MotionLimits(joint_speed=10.0), **kw)


def test_an_excess_far_above_coarse_samples_is_found_from_their_curvature(industrial):
    """Eight samples: the joint speed's peak (the kink where the cruise starts) lies 12 % above
    the samples' largest value; a bound 6 % above the samples is beyond the 5 % of 'near', and the
    second differences send the refinement there."""
    robot, params = industrial
    coarse, true_speed, _ = _coarse_and_true(robot, params, 0.04)
    sampled = np.abs(joint_motion(robot, coarse.p, coarse.v, coarse.a).theta1_dot).max(axis=0)
    leg = int(np.argmax(true_speed / sampled))
    assert true_speed[leg] > 1.1 * sampled[leg]
    bound = np.full(3, np.inf)
    bound[leg] = 0.5 * (sampled[leg] + true_speed[leg])
    assert sampled[leg] < 0.95 * bound[leg]
    limits = MotionLimits(joint_speed=bound)
    assert check(robot, coarse, params, limits, refine=0).ok
    [f] = check(robot, coarse, params, limits).of_kind("joint_speed")
    assert f.leg == leg + 1 and bound[leg] < f.value <= true_speed[leg] * (1 + 1e-9)
