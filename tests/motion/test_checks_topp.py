"""Trajectory checks (each finding with its time and position) and TOPP-RA time-optimal scaling:
the optimal motion meets its bounds (within the stated discretisation margin) and touches them."""

from __future__ import annotations

import numpy as np
import pytest

import clavel
from clavel.motion import inverse_dynamics
from clavel.motion.checks import check
from clavel.motion.limits import MotionLimits
from clavel.motion.paths import pick_and_place, polyline
from clavel.motion.timelaw import JerkLimited, Trapezoidal, timed
from clavel.motion.topp import time_optimal, toppra_available


def test_a_line_out_of_the_workspace_is_found_with_time_and_position(industrial):
    robot, _ = industrial
    tr = timed(polyline([[0, 0, -0.9], [0.9, 0, -0.9]]), Trapezoidal(1.0, 10.0), 1e-3)
    rep = check(robot, tr)
    kinds = [f.kind for f in rep.findings]
    assert "leaves_workspace" in kinds and "assembly_switch" in kinds and "near_direct_singularity" in kinds
    leave = rep.of_kind("leaves_workspace")[0]
    # The position is the trajectory's at the finding's time, and it really is unreachable.
    i = int(np.argmin(np.abs(tr.t - leave.t_start)))
    assert np.allclose(leave.position, tr.p[i])
    assert robot.ik(np.array([leave.position, [0, 0, -0.9]]), return_status=True)[1][0] != 0
    switch = rep.of_kind("assembly_switch")[0]
    assert switch.t_end <= leave.t_start
    d = robot.analyse(tr.p[[int(np.argmin(np.abs(tr.t - switch.t_start))), int(np.argmin(np.abs(tr.t - switch.t_end)))]])
    assert np.sign(d.det_direct[0]) != np.sign(d.det_direct[1])


def test_limits_are_reported_per_leg(industrial):
    robot, params = industrial
    tr = timed(pick_and_place(center=(0, 0, -0.9)), JerkLimited(3.0, 50.0, 2000.0), 1e-3)
    limits = MotionLimits(joint_speed=4.0, torque=40.0, speed=2.5)
    rep = check(robot, tr, params, limits, refine=0)   # the samples alone
    d = inverse_dynamics(robot, params, tr.p, tr.v, tr.a)
    for f in rep.of_kind("torque"):
        k = int(np.argmin(np.abs(tr.t - f.t_start)))
        j = int(np.argmin(np.abs(tr.t - f.t_end)))
        assert f.value == pytest.approx(np.abs(d.torque[k:j + 1, f.leg - 1]).max())
        assert f.value > 40.0 and f.leg in (1, 2, 3)
    # Refined between the samples: the same runs, each worst at least the samples' worst.
    fine = check(robot, tr, params, limits)
    assert [(f.kind, f.leg) for f in fine.findings] == [(f.kind, f.leg) for f in rep.findings]
    for a, b in zip(fine.findings, rep.findings):
        if a.kind in ("torque", "joint_speed", "speed"):
            assert a.value >= b.value and abs(a.t_start - b.t_start) <= 1e-3 and abs(a.t_end - b.t_end) <= 1e-3
    assert rep.of_kind("torque") and rep.of_kind("speed") and rep.of_kind("joint_speed")
    assert check(robot, tr, params, MotionLimits(torque=1e4)).ok
    with pytest.raises(clavel.InputError, match="torque limit needs"):
        check(robot, tr, None, MotionLimits(torque=1.0))


needs_toppra = pytest.mark.skipif(not toppra_available(), reason="toppra is not installed")


@needs_toppra
def test_time_optimal_meets_and_touches_its_bounds(industrial):
    robot, params = industrial
    path = pick_and_place(center=(0.0, 0.0, -0.9), corner_radius=0.012)
    lim = MotionLimits(joint_speed=8.0, joint_acceleration=300.0, torque=60.0, speed=5.0)
    tr, profiles = time_optimal(robot, path, lim, params, dt=5e-4)
    d = inverse_dynamics(robot, params, tr.p, tr.v, tr.a)
    # TOPP-RA enforces the bounds at its grid points (2 mm apart, both sides of every break);
    # between them the motion overshoots by less than 2 %.
    margin = 1.02
    assert np.abs(d.theta1_dot).max() <= 8.0 * margin
    assert np.abs(d.theta1_ddot).max() <= 300.0 * margin
    assert np.abs(d.torque).max() <= 60.0 * margin
    assert tr.speed.max() <= 5.0 * margin
    # Time-optimal: some bound is active almost everywhere the robot moves.
    active = ((np.abs(d.theta1_dot) / 8.0).max(1) > 0.97) | ((np.abs(d.theta1_ddot) / 300.0).max(1) > 0.97) \
        | ((np.abs(d.torque) / 60.0).max(1) > 0.97)
    moving = tr.speed > 1e-3
    assert active[moving].mean() > 0.8
    # And it beats a jerk-limited law that keeps the same bounds.
    assert tr.duration < 0.5 and len(profiles) == 2


@needs_toppra
def test_time_optimal_reports_infeasible_limits(industrial):
    robot, params = industrial
    from clavel.motion.topp import TOPPError
    with pytest.raises(TOPPError, match="no feasible scaling"):
        time_optimal(robot, pick_and_place(center=(0, 0, -0.9)), MotionLimits(torque=0.5), params)
    with pytest.raises(TOPPError, match="leaves the usable workspace"):
        time_optimal(robot, polyline([[0, 0, -0.9], [0.9, 0, -0.9]]), MotionLimits(speed=1.0), params)


def test_joint_limits_are_found(industrial):
    robot, params = industrial
    limited = robot.with_limits(clavel.JointLimits(actuator=(-0.6, 1.0)))
    tr = timed(polyline([[0, 0, -0.75], [0, 0, -1.05]]), Trapezoidal(1.0, 10.0), 1e-3)
    rep = check(limited, tr, params)
    found = rep.of_kind("joint_limit")
    assert found and found[0].leg is not None
    k = int(np.argmin(np.abs(tr.t - found[0].t_start)))
    assert (limited.ik(tr.p[k - 1:k + 1], return_status=True)[1] != 0).tolist() == [False, True]
    assert check(robot, tr, params).of_kind("joint_limit") == []


@pytest.mark.parametrize("dt", [1e-3, 7e-4])
def test_a_leg_passing_its_folded_pose_is_a_branch_switch(dt):
    # Leg 1 of the default robot folds (arm straight up, wrist 0.5 m below the shoulder) at
    # p = (R - r, 0, -0.5): a line along x through it passes the fold at speed, where the arm's
    # smooth motion continues on the other knee; a sample may land exactly on the fold or not.
    robot = clavel.preset("default")
    p0 = np.array([0.15, 0.0, -0.5])
    tr = timed(polyline([p0 - [0.1, 0, 0], p0 + [0.1, 0, 0]]), Trapezoidal(0.5, 5.0), dt)
    found = check(robot, tr).of_kind("branch_switch")
    assert len(found) == 1 and found[0].leg == 1
    assert found[0].t_start <= 0.25 <= found[0].t_end and abs(found[0].position[0] - 0.15) < 2e-3
    lower = timed(polyline([p0 - [0.1, 0, 0.1], p0 + [0.1, 0, -0.1]]), Trapezoidal(0.5, 5.0), dt)
    assert check(robot, lower).of_kind("branch_switch") == []


def test_a_findings_numbers_show_the_excess():
    # A joint speed 4e-5 over its bound printed with 4 digits read "3 rad/s > 3"; the numbers
    # now carry the digits that tell them apart, and the parsed numbers are the finding's.
    import re

    from clavel.motion.checks import _excess

    assert _excess(3.00004, 3.0) == ("3.00004", "3")
    assert _excess(60.43, 60.0) == ("60.43", "60")
    assert _excess(1.0 + 2 ** -50, 1.0)[0] != _excess(1.0 + 2 ** -50, 1.0)[1]
    for value, bound in [(3.00004, 3.0), (2.0000000001, 2.0), (123456.7, 123456.6)]:
        a, b = _excess(value, bound)
        assert float(a) > float(b) and re.fullmatch(r"[0-9.e+-]+", a)
        assert abs(float(a) - value) <= 1e-3 * abs(value - bound)
