"""MuJoCo as an independent check of clavel's statics and dynamics, on the exported closed chain
(clavel.export.mjcf: hinges at the shoulders, universal joints at the elbows, six connect
equalities closing the parallelograms on a free platform).

Tolerances, and why:
(a) actuators held at IK angles (joint equalities), damped: the platform settles at clavel's FK
    within 1e-7 m. MuJoCo's constraints are soft (impedance at most 0.9999, time constant two
    steps), so a loaded constraint is violated in proportion to its force; measured ~1e-9 m.
(b) clavel's gravity torques applied: the platform stays within 1e-8 m over 0.5 s (measured
    ~1e-10 m; an error of 1e-4 in a torque would move it by millimetres: the robot falls freely
    without torques, 4 cm in 0.1 s).
(c) clavel's inverse-dynamics torques applied open loop (RK4, 2e-4 s steps, torque at each
    step's midpoint) along smooth rest-to-rest motions (jerk-limited, continuous acceleration):
    the platform follows within 1e-5 m (measured ~1e-7 m on a 0.25-0.32 m move), while torques
    for a 5 % heavier payload miss by more than 1e-3 m. A path whose curvature jumps (a line
    into an arc) makes the acceleration, and the torque, jump: there a step that straddles the
    jump integrates it late, and the open-loop error grows to a few 1e-4 m, so (c) uses paths
    with continuous acceleration.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed")

from clavel.export import to_mjcf  # noqa: E402
from clavel.motion import gravity_torques, inverse_dynamics  # noqa: E402
from clavel.motion.paths import Arc, Path, polyline  # noqa: E402
from clavel.motion.timelaw import JerkLimited, timed  # noqa: E402

DT = 2e-4


@pytest.fixture(params=["industrial", "as-built"])
def case(request, industrial, as_built):
    robot, params = industrial if request.param == "industrial" else as_built
    start = np.array([-0.1525, 0.0, -0.9]) if request.param == "industrial" else np.array([-0.1, 0.03, -0.8])
    return robot, params, start


def _model(robot, params, home):
    m = mujoco.MjModel.from_xml_string(to_mjcf(robot, params, home=home, timestep=DT))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    return m, d


def _platform(m, d) -> np.ndarray:
    a = m.joint("platform").qposadr[0]
    return d.qpos[a:a + 3].copy()


def test_model_compiles_and_closes_at_home(case):
    robot, params, start = case
    m, d = _model(robot, params, start)
    mujoco.mj_forward(m, d)
    assert m.nq == 22 and m.nv == 21 and m.nu == 3 and d.nefc == 18
    assert np.abs(d.efc_pos[:d.nefc]).max() < 1e-12
    shoulders = [m.joint(f"shoulder_{i + 1}").qposadr[0] for i in range(3)]
    assert np.allclose(d.qpos[shoulders], robot.ik(start), atol=1e-15)
    # The masses: arms, rods and platform add up to the model's.
    total = params.upper_arm_mass.sum() + params.elbow_mass.sum() + params.forearm_mass.sum() \
        + params.platform_mass + params.payload_mass
    assert m.body_mass.sum() == pytest.approx(total, rel=1e-9)


def test_a_held_actuators_settle_the_platform_at_clavels_fk(case):
    robot, params, start = case
    m, d = _model(robot, params, start)
    shoulders = [m.joint(f"shoulder_{i + 1}").qposadr[0] for i in range(3)]
    target = start + np.array([0.23, 0.05, -0.06])
    theta = robot.ik(target)
    for i in range(3):
        k = m.equality(f"hold_{i + 1}").id
        m.eq_data[k, 0] = theta[i] - m.qpos0[shoulders[i]]
        d.eq_active[k] = 1
    m.dof_damping[:] = 2.0  # to settle
    for _ in range(10000):
        mujoco.mj_step(m, d)
    assert np.abs(d.qvel).max() < 1e-8
    assert np.abs(d.qpos[shoulders] - theta).max() < 1e-7
    assert np.abs(_platform(m, d) - robot.fk(theta)).max() < 1e-7


def test_b_gravity_torques_hold_the_robot_still(case):
    robot, params, start = case
    m, d = _model(robot, params, start)
    d.ctrl[:] = gravity_torques(robot, params, start)
    for _ in range(2500):
        mujoco.mj_step(m, d)
    assert np.abs(_platform(m, d) - start).max() < 1e-8
    # Without them it falls.
    m, d = _model(robot, params, start)
    for _ in range(500):
        mujoco.mj_step(m, d)
    assert np.abs(_platform(m, d) - start).max() > 1e-2


def _follow(robot, sim_params, torque_params, start, path):
    m, d = _model(robot, sim_params, start)
    tr = timed(path, JerkLimited(2.0, 20.0, 500.0), DT / 2)
    tau = inverse_dynamics(robot, torque_params, tr.p, tr.v, tr.a).torque
    n = (len(tr.t) - 1) // 2
    err = 0.0
    for k in range(n):
        d.ctrl[:] = tau[2 * k + 1]   # the torque at the step's midpoint
        mujoco.mj_step(m, d)
        err = max(err, float(np.abs(_platform(m, d) - tr.p[2 * (k + 1)]).max()))
    return err


def _paths(start):
    line = polyline([start, start + np.array([0.3, 0.1, -0.05])])
    arc = Path([Arc(start + np.array([0.1, 0.0, 0.0]), start, [0.0, 0.3, 1.0], 2.5)])
    return {"line": line, "arc": arc}


@pytest.mark.parametrize("which", ["line", "arc"])
def test_c_inverse_dynamics_torques_make_mujoco_follow_the_trajectory(case, which):
    robot, params, start = case
    path = _paths(start)[which]
    assert _follow(robot, params, params, start, path) < 1e-5


def test_c_a_wrong_model_does_not_follow(industrial):
    robot, params = industrial
    start = np.array([-0.1525, 0.0, -0.9])
    heavier = params.replace(payload_mass=params.payload_mass * 1.05)
    assert _follow(robot, params, heavier, start, _paths(start)["arc"]) > 1e-3


def _follow_rods(robot, params, torque_params, start, path, rods):
    m = mujoco.MjModel.from_xml_string(to_mjcf(robot, params, home=start, timestep=DT, rods=rods))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    tr = timed(path, JerkLimited(2.0, 20.0, 500.0), DT / 2)
    tau = inverse_dynamics(robot, torque_params, tr.p, tr.v, tr.a).torque
    err = 0.0
    for k in range((len(tr.t) - 1) // 2):
        d.ctrl[:] = tau[2 * k + 1]
        mujoco.mj_step(m, d)
        err = max(err, float(np.abs(_platform(m, d) - tr.p[2 * (k + 1)]).max()))
    return err


def test_the_lumped_model_against_uniform_rods_is_an_approximation(industrial):
    """Measured, not a bound on clavel: with uniform rods in MuJoCo the two-point split misses
    (14 mm on this arc at s = 1/2, 5 mm near s = 2/3; a 5 % payload error is 2.5 mm)."""
    robot, params = industrial
    start = np.array([-0.1525, 0.0, -0.9])
    arc = _paths(start)["arc"]
    half = _follow_rods(robot, params, params, start, arc, "uniform")
    two_thirds = _follow_rods(robot, params, params.replace(forearm_split=2 / 3), start, arc, "uniform")
    assert half > two_thirds > 1e-3


def test_the_export_writes_the_actuator_ranges():
    # examples/as-built.toml has actuator ranges: MuJoCo's compiled model limits each shoulder
    # hinge to the robot's range (qpos is the absolute theta1), and a robot without limits
    # exports unlimited hinges.
    from pathlib import Path as FilePath

    import clavel
    from clavel.motion.params import preset_dynamics

    robot = clavel.load_robot(FilePath(__file__).resolve().parents[2] / "examples" / "as-built.toml")
    assert robot.limits is not None and robot.limits.actuator is not None
    model = mujoco.MjModel.from_xml_string(to_mjcf(robot, preset_dynamics("default")))
    for i in range(3):
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"shoulder_{i + 1}")
        lo, hi = robot.limits.actuator[i]
        assert model.jnt_limited[j] == 1
        assert np.allclose(model.jnt_range[j], [lo, hi], rtol=0, atol=1e-12)
        # The home pose lies inside the range: qpos0 is the home angle.
        assert lo <= model.qpos0[model.jnt_qposadr[j]] <= hi
    plain = mujoco.MjModel.from_xml_string(to_mjcf(clavel.preset("default"), preset_dynamics("default")))
    assert not plain.jnt_limited.any()
