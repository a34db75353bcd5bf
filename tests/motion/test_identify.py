"""Identification of the dynamic parameters (clavel.motion.identify).

- The regressor: Y pi equals the inverse dynamics (1e-12 of the torques), two-point and rods.
- Recovery from MuJoCo data with known parameters (the CAD-like rods of the industrial robot,
  its arm's centre of mass off the line) and seeded Gaussian torque noise: every base
  parameter within 3 of its standard errors, and the errors' chi^2 (with the covariance)
  between the 0.1 % and 99.9 % points of chi^2(14). Two sources of data:
  (i) MuJoCo's rigid-body dynamics of the export with the loops closed exactly
      (mujoco_helpers.ClosedChain, 1e-9 of clavel's torques), noise 0.05 N m;
  (ii) MuJoCo's forward simulation (soft loop constraints: its accelerations are off the rigid
      chain's by some 1e-5 of the torques, 1.3e-3 N m RMS here, which a noise of 0.05 N m over
      3000 samples would show as a bias of 2.6 standard errors), noise 0.5 N m, the torque
      noise of a real drive's current measurement (about 1 % of the peak).
- Data that cannot tell the parameters apart (the robot at rest) name the combinations.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

import clavel
from clavel.motion import inverse_dynamics, inverse_dynamics_joint
from clavel.motion.identify import (CSV_COLUMNS, PARAMETER_NAMES, IdentifiabilityError, base_parameters, identify,
                                    parse_identification_csv, regressor)
from motion_helpers import wobble


def _cad(robot, params):
    b, m = np.array([leg.forearm for leg in robot.legs]), params.forearm_mass
    return params.replace(forearm_com=0.42, forearm_inertia=0.7 * m * b ** 2 / 12,
                          upper_arm_com=[[0.14, 0.027, 0.01], [0.14, 0.027, 0.01], [0.15, -0.02, 0.0]])


def _motion(n, duration=3.0):
    t = np.linspace(0.0, duration, n)
    return wobble(t, centre=(0.0, 0.0, -0.9), amp=(0.2, 0.15, 0.1), freq=(5.0, 7.0, 11.0))


@pytest.mark.parametrize("model", ["two-point", "rods"])
def test_the_regressor_times_the_base_parameters_is_the_inverse_dynamics(industrial, as_built, model):
    for robot, params in (industrial, as_built):
        if model == "rods":
            params = _cad(robot, params)
        p, v, a = _motion(200)
        d = inverse_dynamics(robot, params, p, v, a)
        Y, status = regressor(robot, d.theta1, d.theta1_dot, d.theta1_ddot, params.gravity)
        assert not status.any()
        tau = np.einsum("nij,j->ni", Y, base_parameters(robot, params))
        assert np.abs(tau - d.torque).max() < 1e-12 * np.abs(d.torque).max()
        # and the joint-space inverse dynamics at the same samples
        dj = inverse_dynamics_joint(robot, params, d.theta1, d.theta1_dot, d.theta1_ddot)
        assert np.abs(tau - dj.torque).max() < 1e-9 * np.abs(d.torque).max()


def _check_recovery(result, truth):
    err = result.values - truth
    z = err / result.standard_errors
    assert np.abs(z).max() < 3, dict(zip(PARAMETER_NAMES, np.round(z, 2)))
    stat = float(err @ np.linalg.solve(result.covariance, err))
    assert chi2.ppf(0.001, 14) < stat < chi2.ppf(0.999, 14), stat


def test_recovers_known_parameters_from_mujocos_rigid_chain(industrial):
    pytest.importorskip("mujoco")
    from clavel.export import to_mjcf
    from mujoco_helpers import ClosedChain

    robot, base = industrial
    params = _cad(robot, base)
    p, v, a = _motion(300)
    d = inverse_dynamics(robot, params, p, v, a)
    chain = ClosedChain(to_mjcf(robot, params, home=p[0]))
    tau = np.array([chain.torques(d.theta1[k], d.theta1_dot[k], d.theta1_ddot[k])[0] for k in range(len(p))])
    assert np.abs(tau - d.torque).max() < 1e-6 * np.abs(tau).max()
    rng = np.random.default_rng(20261223)
    noisy = tau + rng.normal(0.0, 0.05, tau.shape)
    result = identify(robot, d.theta1, d.theta1_dot, d.theta1_ddot, noisy, gravity=params.gravity)
    _check_recovery(result, base_parameters(robot, params))
    assert np.allclose(result.sigma, 0.05, rtol=0.15)          # the noise, estimated from the residuals
    # With the noise given, the same estimate within its errors.
    given = identify(robot, d.theta1, d.theta1_dot, d.theta1_ddot, noisy, gravity=params.gravity, sigma=0.05)
    _check_recovery(given, base_parameters(robot, params))


def test_recovers_known_parameters_from_mujocos_forward_simulation(industrial):
    mujoco = pytest.importorskip("mujoco")
    from clavel.export import to_mjcf
    from mujoco_helpers import ClosedChain

    robot, base = industrial
    params = _cad(robot, base)
    dt = 1e-3
    t = np.arange(0.0, 3.0 + dt / 4, dt / 2)
    p, v, a = wobble(t, centre=(0.0, 0.0, -0.9), amp=(0.2, 0.15, 0.1), freq=(5.0, 7.0, 11.0))
    tau = inverse_dynamics(robot, params, p, v, a).torque
    xml = to_mjcf(robot, params, home=p[0], timestep=dt)
    chain = ClosedChain(xml)                      # the initial state: the loops closed, moving at v(0)
    first = inverse_dynamics(robot, params, p[:1], v[:1], a[:1])
    chain.torques(first.theta1[0], first.theta1_dot[0], first.theta1_ddot[0])
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = chain.d.qpos, chain.d.qvel
    rec = []
    for k in range((len(t) - 1) // 2):
        d.ctrl[:] = tau[2 * k + 1]
        mujoco.mj_forward(m, d)
        rec.append(np.concatenate([d.qpos[chain.sh_q], d.qvel[chain.sh_v], d.qacc[chain.sh_v], d.ctrl]))
        mujoco.mj_step(m, d)
    rec = np.array(rec)
    rng = np.random.default_rng(1224)
    noisy = rec[:, 9:12] + rng.normal(0.0, 0.5, (len(rec), 3))
    result = identify(robot, rec[:, 0:3], rec[:, 3:6], rec[:, 6:9], noisy, gravity=params.gravity, sigma=0.5)
    _check_recovery(result, base_parameters(robot, params))


def test_data_at_rest_name_what_they_cannot_determine(industrial):
    robot, params = industrial
    pts = np.array([[x, y, z] for x in (-0.2, 0.0, 0.2) for y in (-0.2, 0.1, 0.25) for z in (-0.8, -1.0)])
    theta = robot.ik(pts)
    zero = np.zeros_like(theta)
    tau = inverse_dynamics(robot, params, pts).torque
    with pytest.raises(IdentifiabilityError) as info:
        identify(robot, theta, zero, zero, tau)
    words = " ".join(info.value.undetermined)
    for name in ("I_1", "I_2", "I_3", "G_1", "G_2", "G_3", "Mk"):
        assert name in words
    assert "K_1" not in words and "Mg" not in words
    # Holding what statics cannot see, the weights come out exactly (noise-free data).
    held = {k: 0.0 for k in ("I_1", "I_2", "I_3", "G_1", "G_2", "G_3", "Mk")}
    result = identify(robot, theta, zero, zero, tau, known=held)
    truth = base_parameters(robot, params)
    for k in ("K_1", "K_2", "K_3", "Kn_1", "Mg"):
        i = PARAMETER_NAMES.index(k)
        assert result.values[i] == pytest.approx(truth[i], rel=1e-9, abs=1e-12)
    assert result.standard_errors[PARAMETER_NAMES.index("I_1")] == 0.0 and not result.fitted[0]


def test_the_csv_reads_back_and_bad_input_is_named(industrial):
    robot, params = industrial
    p, v, a = _motion(50)
    d = inverse_dynamics(robot, params, p, v, a)
    cols = np.hstack([d.theta1, d.theta1_dot, d.theta1_ddot, d.torque])
    text = "t," + ",".join(CSV_COLUMNS) + "\n" + "\n".join(
        f"{k * 0.01}," + ",".join(repr(float(x)) for x in row) for k, row in enumerate(cols)) + "\n"
    back = parse_identification_csv(text, "m.csv")
    for got, want in zip(back, (d.theta1, d.theta1_dot, d.theta1_ddot, d.torque)):
        assert np.array_equal(got, want)
    with pytest.raises(clavel.InputError, match=r"m.csv:1: the header lacks the column\(s\) tau_3"):
        parse_identification_csv(",".join(CSV_COLUMNS[:-1]) + "\n1,2,3,4,5,6,7,8,9,10,11\n", "m.csv")
    bad = text.splitlines()
    bad[3] = bad[3].replace(bad[3].split(",")[5], "nan", 1)
    with pytest.raises(clavel.InputError, match=r"m.csv:4: column theta_dot_2: not finite"):
        parse_identification_csv("\n".join(bad), "m.csv")
    with pytest.raises(clavel.InputError, match="tau must have shape"):
        identify(robot, d.theta1, d.theta1_dot, d.theta1_ddot, d.torque[:-1])
    with pytest.raises(clavel.InputError, match="known: unknown parameter 'I_4'"):
        identify(robot, d.theta1, d.theta1_dot, d.theta1_ddot, d.torque, known={"I_4": 1.0})


def test_friction_is_identified_with_the_rest(industrial):
    # Viscous and Coulomb friction added to the model's torques (with noise) come back within
    # their standard errors, beside the 14 base parameters.
    from clavel.motion.identify import FRICTION_NAMES

    robot, base = industrial
    params = _cad(robot, base)
    p, v, a = _motion(400)
    d = inverse_dynamics(robot, params, p, v, a)
    fv, fc = np.array([0.8, 1.0, 1.2]), np.array([1.5, 2.0, 1.0])
    tau = d.torque + fv * d.theta1_dot + fc * np.sign(d.theta1_dot)
    rng = np.random.default_rng(7)
    noisy = tau + rng.normal(0.0, 0.05, tau.shape)
    result = identify(robot, d.theta1, d.theta1_dot, d.theta1_ddot, noisy, gravity=params.gravity, friction=True)
    assert result.names == PARAMETER_NAMES + FRICTION_NAMES
    truth = np.concatenate([base_parameters(robot, params), fv, fc])
    err = result.values - truth
    assert np.abs(err / result.standard_errors).max() < 3
    stat = float(err @ np.linalg.solve(result.covariance, err))
    assert chi2.ppf(0.001, 20) < stat < chi2.ppf(0.999, 20), stat
    assert np.allclose(result.residual_rms, 0.05, rtol=0.15)
    # Without the friction columns the residuals are the friction's, and the fit is biased.
    plain = identify(robot, d.theta1, d.theta1_dot, d.theta1_ddot, noisy, gravity=params.gravity)
    assert plain.residual_rms.min() > 10 * 0.05
    assert np.abs((plain.values - truth[:14]) / plain.standard_errors).max() > 5
