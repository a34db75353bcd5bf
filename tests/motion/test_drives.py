"""clavel.motion.drives: friction, gearbox efficiency, motor envelopes and the fit of catalogue
motors. The energy balance with friction and losses uses an energy computed here from the bodies'
point positions alone (no torque formula, no clavel energy function)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from clavel.errors import InputError
from clavel.motion import DynamicParams, inverse_dynamics, joint_motion, paths, timelaw
from clavel.motion.drives import (KG_CM2, RPM, Drive, Motor, drive_torques, fit_motors, load_motors,
                                  loads_motors)
from motion_helpers import wobble

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
T = np.linspace(0.05, 1.95, 381)
H = 1e-5       # the rates inside the energy: central differences of the IK
STEP = 1e-3    # the energy's rate: the five-point stencil, truncation ~ STEP^4 |E^(5)| / 30


def _points(robot, t):
    """Per leg the shoulder A, the elbow B, the platform joint C, and the arm direction e (N, 3, 3)
    from the IK at the wobble's positions; and p (N, 3)."""
    p = wobble(t)[0]
    theta = robot.ik(p)
    A = np.array([leg.shoulder for leg in robot.legs])
    x = np.array([leg.frame()[0] for leg in robot.legs])
    z = np.array([leg.frame()[2] for leg in robot.legs])
    a = np.array([leg.upper_arm for leg in robot.legs])
    c = np.array([leg.platform_joint for leg in robot.legs])
    e = np.cos(theta)[..., None] * x + np.sin(theta)[..., None] * z
    B = A + a[:, None] * e
    C = p[:, None, :] + c
    return theta, A, B, C, e, p


def _energy(robot, params, drive, t):
    """(mechanical T + V, the rotors' kinetic energy per leg (N, 3)) of the lumped model, from
    point positions and their central-difference velocities."""
    th, A, B, C, e, p = _points(robot, t)
    thp, _, Bp, Cp, _, pp = _points(robot, t + H)
    thm, _, Bm, Cm, _, pm = _points(robot, t - H)
    thd = (thp - thm) / (2 * H)
    Bd, Cd, v = (Bp - Bm) / (2 * H), (Cp - Cm) / (2 * H), (pp - pm) / (2 * H)
    m_b = params.elbow_mass + params.forearm_split * params.forearm_mass        # at each elbow
    m_c = (1 - params.forearm_split) * params.forearm_mass                       # at each platform joint
    m_p = params.platform_mass + params.payload_mass
    g = params.gravity
    kinetic = (0.5 * np.sum(params.upper_arm_inertia * thd ** 2, axis=-1)
               + 0.5 * np.sum(m_b * np.sum(Bd ** 2, axis=-1), axis=-1)
               + 0.5 * np.sum(m_c * np.sum(Cd ** 2, axis=-1), axis=-1)
               + 0.5 * m_p * np.sum(v ** 2, axis=-1))
    com = A + params.upper_arm_com[:, None] * e
    potential = -(np.sum(params.upper_arm_mass * (com @ g), axis=-1) + np.sum(m_b * (B @ g), axis=-1)
                  + np.sum(m_c * (C @ g), axis=-1) + m_p * (p @ g))
    rotor = 0.5 * drive.inertia * drive.gear_ratio ** 2 * thd ** 2
    return kinetic + potential, rotor


def _rate(f, t):
    """d/dt by the five-point stencil."""
    return (f(t - 2 * STEP) - 8 * f(t - STEP) + 8 * f(t + STEP) - f(t + 2 * STEP)) / (12 * STEP)


# The two-point forearm model written out (the energy below is that model's), on the industrial
# robot and on an as-built one with per-leg parameters and tilted gravity.
TWO_POINT = DynamicParams(upper_arm_mass=1.8, upper_arm_com=0.14, upper_arm_inertia=0.06, elbow_mass=0.15,
                          forearm_mass=0.6, forearm_split=0.5, platform_mass=0.9, payload_mass=1.0,
                          motor_inertia=1.6e-4, gearbox_inertia=4e-5, gear_ratio=25.0)
AS_BUILT = DynamicParams(upper_arm_mass=(1.0, 1.1, 0.95), upper_arm_com=(0.13, 0.14, 0.12),
                         upper_arm_inertia=(0.03, 0.035, 0.028), elbow_mass=0.08, forearm_mass=(0.3, 0.32, 0.31),
                         forearm_split=(0.5, 0.6, 0.4), platform_mass=0.5, payload_mass=0.7, motor_inertia=1e-4,
                         gearbox_inertia=2e-5, gear_ratio=(20, 25, 20), gravity=(0.3, -0.2, -9.8))


@pytest.fixture(params=["industrial", "as-built"])
def case(request, industrial, as_built):
    return (industrial[0], TWO_POINT) if request.param == "industrial" else (as_built[0], AS_BUILT)


def test_energy_balance_with_friction_and_gearbox_losses(case):
    """Motor power in = d(kinetic + potential)/dt + friction + gearbox losses, the losses from the
    definition of efficiency: the gearbox passes eta of the power it takes in, either way."""
    robot, params = case
    drive = Drive(gear_ratio=(20.0, 25.0, 30.0), efficiency=(0.9, 0.85, 0.95), viscous=(0.05, 0.08, 0.02),
                  coulomb=(0.3, 0.2, 0.5), inertia=(2e-4, 1e-4, 3e-4))
    p, v, a = wobble(T)
    tq = drive_torques(inverse_dynamics(robot, params, p, v, a), params, drive)
    m = joint_motion(robot, p, v, a)
    motor_power = tq.motor_torque * tq.motor_speed                          # (N, 3), W
    mech_rate = _rate(lambda t: _energy(robot, params, drive, t)[0], T)
    rotor_rate = _rate(lambda t: _energy(robot, params, drive, t)[1], T)
    friction = drive.viscous * m.theta1_dot ** 2 + drive.coulomb * np.abs(m.theta1_dot)
    into_gear = motor_power - rotor_rate
    out_of_gear = np.where(into_gear >= 0, drive.efficiency * into_gear, into_gear / drive.efficiency)
    loss = into_gear - out_of_gear
    peak = np.abs(motor_power.sum(axis=-1)).max()
    assert peak > 10.0 and (loss > 0).any() and (into_gear < 0).any()   # both directions, real power
    balance = motor_power.sum(-1) - mech_rate - rotor_rate.sum(-1) - friction.sum(-1) - loss.sum(-1)
    assert np.abs(balance).max() < 1e-6 * peak
    # The module's own bookkeeping agrees with the definitions.
    assert np.allclose(tq.friction_loss, friction, rtol=0, atol=1e-12 * peak)
    assert np.abs(tq.gear_loss - loss).max() < 1e-6 * peak


def test_an_ideal_drive_is_the_dynamics_gearbox(case):
    robot, params = case
    p, v, a = wobble(T)
    d = inverse_dynamics(robot, params, p, v, a)
    tq = drive_torques(d, params, Drive.from_params(params))
    scale = np.abs(d.torque).max()
    assert np.abs(tq.motor_torque * params.gear_ratio - d.torque).max() < 1e-12 * scale
    assert np.abs(tq.motor_speed - params.gear_ratio * d.theta1_dot).max() < 1e-12 * np.abs(tq.motor_speed).max()
    assert np.abs(tq.gear_loss).max() < 1e-9 * scale and not tq.friction_torque.any()


def test_friction_at_rest_is_zero_and_opposes_motion(industrial):
    robot, params = industrial
    p = np.array([[0.0, 0.0, -0.9], [0.05, 0.0, -0.9]])
    v = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    d = inverse_dynamics(robot, params, p, v, np.zeros_like(p))
    tq = drive_torques(d, params, Drive.from_params(params, viscous=0.1, coulomb=0.4))
    assert not tq.friction_torque[0].any()
    moving = d.theta1_dot[1]
    assert np.all(np.sign(tq.friction_torque[1]) == np.sign(moving))
    assert np.allclose(tq.friction_torque[1], 0.1 * moving + 0.4 * np.sign(moving), rtol=1e-14, atol=0)


def test_peak_envelope_corner_and_maximum_speed():
    m = Motor("m", rated_torque=1.0, peak_torque=3.0, rated_speed=300.0, max_speed=600.0, corner_speed=400.0,
              peak_torque_at_max_speed=1.5)
    w = np.array([0.0, -399.0, 400.0, 500.0, 600.0, 600.1, -700.0])
    # The outline's points, read as a piecewise-linear curve.
    expected = np.interp(np.abs(w), [0, 400, 600], [3.0, 3.0, 1.5])
    expected[np.abs(w) > 600] = 0.0
    assert np.allclose(m.peak_envelope(w), expected, rtol=1e-14, atol=0)
    default = Motor("d", rated_torque=1.0, peak_torque=3.0, rated_speed=300.0, max_speed=600.0)
    assert default.corner_speed == 300.0 and default.peak_torque_at_max_speed == 1.0
    assert math.isclose(float(default.peak_envelope(450.0)), 2.0, rel_tol=1e-14)


def _cycle(robot):
    path = paths.pick_and_place((0.0, 0.0, -0.9), corner_radius=0.01)
    return timelaw.timed(path, timelaw.JerkLimited(2.0, 30.0, 1500.0), 1e-3)


def test_a_motor_fits_just_above_the_cycles_needs_and_not_just_below(industrial):
    robot, params = industrial
    tr = _cycle(robot)
    drive = Drive(efficiency=0.9, viscous=0.05, coulomb=0.3)
    probe = Motor("probe", rated_torque=100.0, peak_torque=100.0, rated_speed=1e4, max_speed=1e4, corner_speed=1e4,
                  peak_torque_at_max_speed=100.0, rotor_inertia=1e-4)
    [fit] = fit_motors(robot, params, tr, [probe], drive=drive, gear_ratios=[20.0])
    # The cycle's needs, from the drive's torques directly.
    tm = np.abs(fit.torques.motor_torque)
    peak, wpeak = tm.max(), np.abs(fit.torques.motor_speed).max()
    rms = np.sqrt(np.trapezoid(fit.torques.motor_torque ** 2, tr.t, axis=0) / tr.duration).max()
    assert math.isclose(fit.peak_torque.max(), peak, rel_tol=1e-14)
    assert peak > rms > 0 and wpeak > 10
    for factor, fits in ((1.001, True), (0.999, False)):
        peak_m = Motor("p", rated_torque=peak * 0.9, peak_torque=peak * factor, rated_speed=2 * wpeak,
                       max_speed=4 * wpeak, rotor_inertia=1e-4)
        rms_m = Motor("r", rated_torque=rms * factor, peak_torque=peak * 2, rated_speed=2 * wpeak, max_speed=4 * wpeak,
                      rotor_inertia=1e-4)
        speed_m = Motor("s", rated_torque=rms * 2, peak_torque=peak * 2, rated_speed=wpeak * factor * 0.5,
                        max_speed=wpeak * factor, corner_speed=0.0, peak_torque_at_max_speed=peak * 2,
                        rotor_inertia=1e-4)
        fits_ = {f.motor.name: f for f in fit_motors(robot, params, tr, [peak_m, rms_m, speed_m], drive=drive,
                                                     gear_ratios=[20.0])}
        for name, limiting in (("p", "peak"), ("r", "rms"), ("s", "speed")):
            assert fits_[name].fits is fits, (name, factor)
            assert fits_[name].uses[limiting] > 1 if not fits else fits_[name].limiting == limiting
        # Beyond the maximum speed the envelope gives nothing: no torque is within it there.
        assert fits_["s"].uses["peak"] == (math.inf if not fits else fits_["s"].uses["peak"])
    # Sorted: those that fit first, by decreasing margin.
    many = fit_motors(robot, params, tr, [peak_m, rms_m, speed_m, probe], drive=drive, gear_ratios=[10.0, 20.0])
    margins = [f.margin for f in many]
    assert margins == sorted(margins, reverse=True)


def test_the_example_motors_file_reads_in_si_units():
    cat = load_motors(EXAMPLES / "motors.toml")
    names = [m.name for m in cat.motors]
    assert len(names) == 4 and all(n.startswith("Yaskawa") for n in names)
    m = cat.motors[1]
    assert m.rated_torque == 1.27 and m.peak_torque == 4.46
    assert math.isclose(m.max_speed, 6000 * 2 * math.pi / 60, rel_tol=1e-15)
    assert math.isclose(m.rotor_inertia, 0.486e-4, rel_tol=1e-12) and KG_CM2 == 1e-4 and RPM == 2 * math.pi / 60
    assert [float(r[0]) for r in cat.gear_ratios] == [10.0, 16.0, 25.0]
    assert cat.drive.efficiency[0] == 0.9 and math.isclose(float(cat.gearbox_inertia[0]), 0.4e-4, rel_tol=1e-12)


@pytest.mark.parametrize("text, message", [
    ("[drives]\nefficiency = 1.2\n[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\nrated_speed_rpm=1\n"
     "max_speed_rpm=2\n", "<t>:2: drives.efficiency: efficiency must be in (0, 1]"),
    ("[drives]\nviscous = -1\n[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\nrated_speed_rpm=1\n"
     "max_speed_rpm=2\n", "<t>:2: drives.viscous"),
    ("[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\nrated_speed_rpm=1\nmax_speed_rpm=2\n[[motors]]\n"
     "name='b'\nrated_torque=1\n", "<t>:7: motors.peak_torque: motor 2 needs peak_torque"),
    ("[[motors]]\nname='a'\nrated_torque=3\npeak_torque=2\nrated_speed_rpm=1\nmax_speed_rpm=2\n",
     "peak_torque 2 N m is below its rated_torque 3 N m"),
    ("[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\nrated_speed_rpm=1\nmax_speed_rpm=2\ncolour='red'\n",
     "<t>:1: motors.colour: unknown key"),
    ("[drives]\ngear_ratios = []\n[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\nrated_speed_rpm=1\n"
     "max_speed_rpm=2\n", "<t>:2: drives.gear_ratios"),
    ("[drives]\nefficiency = 0.9\n", "a motors file needs at least one [[motors]] table"),
    ("[[motors]]\nname='a'\nrated_torque='1'\npeak_torque=2\nrated_speed_rpm=1\nmax_speed_rpm=2\n",
     "<t>:1: motors.rated_torque: must be a finite number > 0 (N m)"),
    ("[[motors]]\nname='a'\nrated_torque=1\npeak_torque=2\nrated_speed_rpm=1\nmax_speed_rpm=2\ncorner_speed_rpm=-1\n",
     "motors.corner_speed_rpm: must be a finite number >= 0 (rpm), got -1"),
])
def test_a_bad_motors_file_names_the_line_and_the_key(text, message):
    with pytest.raises(InputError) as e:
        loads_motors(text, "<t>")
    assert message in str(e.value)


@pytest.mark.parametrize("kw", [{"efficiency": 0.0}, {"efficiency": 1.01}, {"viscous": -0.1},
                                {"coulomb": math.nan}, {"gear_ratio": 0.0}, {"inertia": (1.0, 2.0)}])
def test_a_bad_drive_is_refused_by_name(kw):
    with pytest.raises(InputError, match=next(iter(kw))):
        Drive(**kw)
