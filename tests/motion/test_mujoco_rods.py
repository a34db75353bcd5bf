"""The rigid-rod model against MuJoCo, on the export of the same rods (uniform, and CAD-like: the
centre of mass off the middle, the inertia not m b^2 / 12, the arm's centre of mass off its line).

(a) Constrained inverse dynamics: MuJoCo's mass matrix, bias forces and loop-closure Jacobians
    with the closed chain's equations solved exactly (mujoco_helpers.ClosedChain) give the same
    torques as clavel within 1e-6 of their scale (measured 3e-10 to 1e-9: the central difference
    for J_dot qvel and the solves' rounding). The platform acceleration MuJoCo's kinematics find
    from the joint accelerations equals the sample's (1e-8 m/s^2).
(b) Open loop on the pick-and-place cycle (the default 25 / 305 / 25 mm, sharp corners, jerk-limited
    at 4 m/s, 40 m/s^2): clavel's torques applied to MuJoCo's forward simulation (RK4, 2e-4 s, each
    step's midpoint torque) keep the platform within 1 mm of the path (measured 3.4e-6 m); the
    two-point model's torques on uniform rods drift by centimetres (measured 39 mm).
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed")

from clavel.export import to_mjcf  # noqa: E402
from clavel.motion import inverse_dynamics  # noqa: E402
from clavel.motion.paths import pick_and_place  # noqa: E402
from clavel.motion.timelaw import JerkLimited, timed  # noqa: E402
from motion_helpers import wobble  # noqa: E402
from mujoco_helpers import ClosedChain  # noqa: E402

DT = 2e-4


def _b(robot):
    return np.array([leg.forearm for leg in robot.legs])


def _rods(robot, params, which):
    b, m = _b(robot), params.forearm_mass
    if which == "uniform":
        return params.replace(forearm_com=0.5, forearm_inertia=m * b ** 2 / 12)
    return params.replace(forearm_com=0.42, forearm_inertia=0.7 * m * b ** 2 / 12,
                          upper_arm_com=[[0.14, 0.027, 0.01]] * 3)


@pytest.mark.parametrize("which", ["uniform", "cad"])
def test_a_constrained_inverse_dynamics_equal_mujocos(industrial, which):
    robot, base = industrial
    params = _rods(robot, base, which)
    start = np.array([0.0, 0.0, -0.9])
    chain = ClosedChain(to_mjcf(robot, params, home=start))
    t = np.linspace(0.0, 1.3, 12)
    p, v, a = wobble(t, centre=start, amp=(0.15, 0.1, 0.07), freq=(5.0, 7.0, 11.0))
    d = inverse_dynamics(robot, params, p, v, a)
    scale = np.abs(d.torque).max()
    for k in range(len(t)):
        tau, acc = chain.torques(d.theta1[k], d.theta1_dot[k], d.theta1_ddot[k])
        assert np.abs(tau - d.torque[k]).max() < 1e-6 * scale
        assert np.abs(acc - a[k]).max() < 1e-8


def test_a_the_as_built_robot_with_per_leg_rods(as_built):
    robot, base = as_built
    b = _b(robot)
    params = base.replace(forearm_com=(0.45, 0.55, 0.5), forearm_inertia=base.forearm_mass * b ** 2 * (0.07, 0.09, 0.1),
                          upper_arm_com=[[0.13, 0.01, 0.0], [0.14, -0.015, 0.02], [0.12, 0.0, 0.0]])
    start = np.array([0.0, 0.0, -0.8])
    chain = ClosedChain(to_mjcf(robot, params, home=start))
    t = np.linspace(0.0, 1.3, 8)
    p, v, a = wobble(t, centre=start, amp=(0.12, 0.09, 0.06))
    d = inverse_dynamics(robot, params, p, v, a)
    scale = np.abs(d.torque).max()
    for k in range(len(t)):
        tau, _ = chain.torques(d.theta1[k], d.theta1_dot[k], d.theta1_ddot[k])
        assert np.abs(tau - d.torque[k]).max() < 1e-6 * scale


def _open_loop(robot, sim_params, torque_params, path, start):
    m = mujoco.MjModel.from_xml_string(to_mjcf(robot, sim_params, home=start, timestep=DT))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    tr = timed(path, JerkLimited(4.0, 40.0, 1500.0), DT / 2)
    tau = inverse_dynamics(robot, torque_params, tr.p, tr.v, tr.a).torque
    adr = m.joint("platform").qposadr[0]
    err = 0.0
    for k in range((len(tr.t) - 1) // 2):
        d.ctrl[:] = tau[2 * k + 1]
        mujoco.mj_step(m, d)
        err = max(err, float(np.abs(d.qpos[adr:adr + 3] - tr.p[2 * (k + 1)]).max()))
    return err


@pytest.mark.parametrize("which", ["uniform", "cad"])
def test_b_open_loop_drift_on_the_pick_cycle_is_below_a_millimetre(industrial, which):
    robot, base = industrial
    params = _rods(robot, base, which)
    path = pick_and_place((0.0, 0.0, -0.9))
    assert _open_loop(robot, params, params, path, path.start) < 1e-3


def test_b_the_two_point_model_drifts_on_uniform_rods(industrial):
    robot, base = industrial
    path = pick_and_place((0.0, 0.0, -0.9))
    assert _open_loop(robot, _rods(robot, base, "uniform"), base, path, path.start) > 1e-2


def test_the_export_writes_the_rods_mass_centre_and_inertia(industrial):
    # In MuJoCo's compiled model each rod body carries half the pair's mass, its centre of mass
    # at c b from the elbow end (the body's origin) and half the transverse inertia I_c.
    robot, base = industrial
    params = _rods(robot, base, "cad")
    m = mujoco.MjModel.from_xml_string(to_mjcf(robot, params, home=np.array([0.0, 0.0, -0.9])))
    for i in range(3):
        for j in (1, 2):
            k = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"rod_{i + 1}_{j}")
            assert m.body_mass[k] == pytest.approx(params.forearm_mass[i] / 2, rel=1e-12)
            assert np.linalg.norm(m.body_ipos[k]) == pytest.approx(params.forearm_com[i] * 0.9, rel=1e-9)
            principal = np.sort(m.body_inertia[k])
            assert principal[1:] == pytest.approx([params.forearm_inertia[i] / 2] * 2, rel=1e-9)
            assert principal[0] < 1e-5 * principal[2]
