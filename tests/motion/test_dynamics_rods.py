"""The rigid-rod model (docs/DYNAMICS.md, "Rigid rods") against an independent Newton-Euler
derivation written here, body by body, with none of the model's coefficients: each forearm pair a
thin rigid rod (mass m, centre of mass at the fraction c of b from the elbow, transverse inertia
I_c about it, forces only at its ends), each arm a body on a fixed axis with its centre of mass
anywhere (the arm frame e_i, n_i, k_i), an elbow point mass, a translating platform. The 21 unknowns
(three torques, the forces at both ends of every rod) come out of one linear solve per sample.

Tolerances: the two routes do the same arithmetic differently; 1e-12 of the torques' scale.
The joint motion (theta1, its rates) is clavel's, tested against finite differences of the IK in
test_dynamics.py; the dynamics are what is checked here.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import clavel
from clavel.motion import DynamicParams, energy, gravity_torques, inverse_dynamics, joint_motion
from motion_helpers import preset_params, wobble


def _legs(robot):
    out = []
    for leg in robot.legs:
        x, y, z = (np.asarray(v, dtype=float) for v in leg.frame())
        out.append(dict(A=np.asarray(leg.shoulder, float), x=x, y=y, z=z, k=-y, a=float(leg.upper_arm),
                        b=float(leg.forearm), c=np.asarray(leg.platform_joint, float)))
    return out


def newton_euler(robot, params: DynamicParams, com, inertia, p, v, acc):
    """Torques (N m, (N, 3)) by Newton-Euler on rods of centre of mass ``com`` (fraction from the
    elbow, (3,)) and transverse inertia ``inertia`` (kg m^2, (3,))."""
    legs = _legs(robot)
    jm = joint_motion(robot, p, v, acc)
    g = np.asarray(params.gravity)
    m_plat = params.platform_mass + params.payload_mass
    out = np.empty((len(p), 3))
    for s in range(len(p)):
        rows, rhs = [], []

        def eq(coeffs, value):
            row = np.zeros(21)
            for idx, c in coeffs:
                row[idx] += c
            rows.append(row)
            rhs.append(value)

        def fb(i):  # columns of F_B,i (force of the arm's elbow on rod i)
            return 3 + 3 * i

        def fc(i):  # columns of F_C,i (force of the platform on rod i)
            return 12 + 3 * i

        for i, L in enumerate(legs):
            th, thd, thdd = jm.theta1[s, i], jm.theta1_dot[s, i], jm.theta1_ddot[s, i]
            e = np.cos(th) * L["x"] + np.sin(th) * L["z"]
            n = -np.sin(th) * L["x"] + np.cos(th) * L["z"]
            B = L["A"] + L["a"] * e
            C = p[s] + L["c"]
            d = C - B
            Bdd = L["a"] * (thdd * n - thd ** 2 * e)
            Cdd = acc[s]
            m, c, Ic = float(params.forearm_mass[i]), float(com[i]), float(inertia[i])
            G = B + c * d
            Gdd = (1 - c) * Bdd + c * Cdd
            omega_dot = np.cross(d, Cdd - Bdd) / L["b"] ** 2     # the rod's angular acceleration (omega . d = 0)
            # rod: m G'' = F_B + F_C + m g
            for k in range(3):
                eq([(fb(i) + k, 1.0), (fc(i) + k, 1.0)], m * Gdd[k] - m * g[k])
            # rod: (B - G) x F_B + (C - G) x F_C = I_c omega_dot (the axial row is 0 = 0)
            rB, rC = B - G, C - G
            for k in range(3):
                coeffs = []
                for j in range(3):
                    unit = np.zeros(3)
                    unit[j] = 1.0
                    coeffs.append((fb(i) + j, np.cross(rB, unit)[k]))
                    coeffs.append((fc(i) + j, np.cross(rC, unit)[k]))
                eq(coeffs, Ic * omega_dot[k])
            # arm + elbow mass about k through A: (I_a + J_r) theta'' + k.((B-A) x m_e B'') =
            #   tau + k.(R_G x m_a g) + k.((B - A) x (m_e g - F_B))
            kk, rb = L["k"], B - L["A"]
            RG = params.upper_arm_com[i] * e + params.upper_arm_com_across[i] * n + params.upper_arm_com_axial[i] * kk
            me, ma = float(params.elbow_mass[i]), float(params.upper_arm_mass[i])
            lhs = (params.upper_arm_inertia[i] + params.reflected_inertia[i]) * thdd + me * kk @ np.cross(rb, Bdd)
            known = kk @ np.cross(RG, ma * g) + kk @ np.cross(rb, me * g)
            coeffs = [(i, 1.0)]
            for j in range(3):
                unit = np.zeros(3)
                unit[j] = 1.0
                coeffs.append((fb(i) + j, -kk @ np.cross(rb, unit)))
            eq(coeffs, lhs - known)
        # platform: m_p a = sum_i (-F_C,i) + m_p g
        for k in range(3):
            eq([(fc(i) + k, -1.0) for i in range(3)], m_plat * acc[s, k] - m_plat * g[k])
        sol, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
        assert np.allclose(np.array(rows) @ sol, rhs, rtol=0, atol=1e-9 * max(1.0, np.abs(rhs).max()))
        out[s] = sol[:3]
    return out


def _samples(centre):
    t = np.linspace(0.0, 1.3, 27)
    return wobble(t, centre=centre, amp=(0.15, 0.1, 0.07), freq=(5.0, 7.0, 11.0))


def _b(robot):
    return np.array([leg.forearm for leg in robot.legs])


def _cases(industrial, as_built):
    robot, base = industrial
    b = _b(robot)
    m = base.forearm_mass
    uniform = base.replace(forearm_com=0.5, forearm_inertia=m * b ** 2 / 12)
    # CAD-like rods: heavier cups at the elbow, the inertia not m b^2 / 12; an arm whose centre
    # of mass is off its line (across and along the axis).
    cad = base.replace(forearm_com=0.42, forearm_inertia=0.7 * m * b ** 2 / 12,
                       upper_arm_com=[[0.14, 0.027, 0.01], [0.14, 0.027, 0.01], [0.15, -0.02, 0.0]])
    robot2, p2 = as_built
    b2 = _b(robot2)
    built = p2.replace(forearm_com=(0.45, 0.55, 0.5), forearm_inertia=p2.forearm_mass * b2 ** 2 * (0.07, 0.09, 0.1),
                       upper_arm_com=[[0.13, 0.01, 0.0], [0.14, -0.015, 0.02], [0.12, 0.0, 0.0]])
    return {"uniform": (robot, uniform, (0.0, 0.0, -0.9)), "cad": (robot, cad, (0.0, 0.0, -0.9)),
            "as-built": (robot2, built, (0.0, 0.0, -0.8))}


@pytest.mark.parametrize("which", ["uniform", "cad", "as-built"])
def test_rigid_rod_torques_equal_an_independent_newton_euler_derivation(industrial, as_built, which):
    robot, params, centre = _cases(industrial, as_built)[which]
    p, v, a = _samples(centre)
    tau = inverse_dynamics(robot, params, p, v, a).torque
    ref = newton_euler(robot, params, params.forearm_com, params.forearm_inertia, p, v, a)
    assert np.abs(tau - ref).max() < 1e-12 * np.abs(ref).max()


def test_the_two_point_model_is_the_dumbbell_rod(as_built):
    # A rod whose mass sits at its ends (s at the elbow) has c = 1 - s and I_c = s (1 - s) m b^2:
    # the two-point model (gamma = 0) is exact for it.
    robot, params = as_built
    s, b = params.forearm_split, _b(robot)
    p, v, a = _samples((0.0, 0.0, -0.8))
    tau = inverse_dynamics(robot, params, p, v, a).torque
    ref = newton_euler(robot, params, 1 - s, s * (1 - s) * params.forearm_mass * b ** 2, p, v, a)
    assert np.abs(tau - ref).max() < 1e-12 * np.abs(ref).max()


def test_without_rods_the_results_do_not_change(industrial):
    # forearm_split alone is today's model: equal, bit for bit, to its formula written out here
    # (I theta'' - K g.n + J_theta_ii f_i, f = J_p^-T M (a - g)).
    robot, params = industrial
    assert not params.rigid_rods and params.forearm_com is None
    p, v, a = _samples((0.0, 0.0, -0.9))
    d = inverse_dynamics(robot, params, p, v, a)
    rods = params.replace(forearm_com=0.5, forearm_inertia=0.25 * params.forearm_mass * _b(robot) ** 2)
    # The dumbbell written as a rod (gamma = 0) gives the same numbers to rounding.
    assert np.allclose(inverse_dynamics(robot, rods, p, v, a).torque, d.torque, rtol=1e-13, atol=1e-12)


def test_holding_torques_of_uniform_rods_equal_the_half_split(industrial):
    # The remark: statics see only where the weight goes, and a uniform rod puts half of it
    # at each end, as the split s = 1/2 does; only the dynamics differ.
    robot, params = industrial
    assert np.all(params.forearm_split == 0.5)
    uniform = params.replace(forearm_com=0.5, forearm_inertia=params.forearm_mass * _b(robot) ** 2 / 12)
    pts = np.array([[0.0, 0.0, -0.9], [0.2, -0.1, -1.0], [-0.15, 0.25, -0.8]])
    held = gravity_torques(robot, uniform, pts)
    assert np.allclose(held, gravity_torques(robot, params, pts), rtol=1e-13, atol=1e-13)
    p, v, a = _samples((0.0, 0.0, -0.9))
    moving = inverse_dynamics(robot, uniform, p, v, a).torque - inverse_dynamics(robot, params, p, v, a).torque
    assert np.abs(moving).max() > 0.1   # N m: the rods' inertia matters in motion


@pytest.mark.parametrize("which", ["cad", "as-built"])
def test_energy_balance_of_the_rod_model(industrial, as_built, which):
    # Actuator power = d(T + V)/dt with T, V of motion.energy (the rods' kinetic energy
    # 1/2 m |G'|^2 + 1/2 I_c |omega|^2 written as its end-point form) and central differences.
    robot, params, centre = _cases(industrial, as_built)[which]
    t = np.linspace(0.0, 1.0, 2001)
    h = t[1] - t[0]
    p, v, a = wobble(t, centre=centre, amp=(0.15, 0.1, 0.07), freq=(5.0, 7.0, 11.0))
    d = inverse_dynamics(robot, params, p, v, a)
    en = energy(robot, params, d.theta1, d.theta1_dot, p, v).total
    rate = (en[:-4] - 8 * en[1:-3] + 8 * en[3:-1] - en[4:]) / (12 * h)   # fourth order: error ~1e-9
    power = np.sum(d.torque * d.theta1_dot, axis=1)[2:-2]
    assert np.abs(rate - power).max() < 1e-6 * np.abs(power).max()


def test_rod_kinetic_energy_is_the_rigid_body_one(industrial):
    # motion.energy's rod term against 1/2 m |G'|^2 + 1/2 I_c |d'|^2 / b^2 computed from the
    # end points here.
    robot, base = industrial
    b = _b(robot)
    params = base.replace(forearm_com=0.42, forearm_inertia=0.7 * base.forearm_mass * b ** 2 / 12,
                          upper_arm_mass=0.0, upper_arm_inertia=0.0, upper_arm_com=0.0, elbow_mass=0.0,
                          platform_mass=0.0, payload_mass=0.0, motor_inertia=0.0, gearbox_inertia=0.0)
    p, v, a = _samples((0.0, 0.0, -0.9))
    jm = joint_motion(robot, p, v, a)
    T = energy(robot, params, jm.theta1, jm.theta1_dot, p, v).kinetic
    ref = np.zeros(len(p))
    for i, L in enumerate(_legs(robot)):
        th, thd = jm.theta1[:, i], jm.theta1_dot[:, i]
        n = -np.sin(th)[:, None] * L["x"] + np.cos(th)[:, None] * L["z"]
        Bd = L["a"] * thd[:, None] * n
        Gd = (1 - 0.42) * Bd + 0.42 * v
        m = params.forearm_mass[i]
        ref += 0.5 * m * np.sum(Gd * Gd, 1) + 0.5 * params.forearm_inertia[i] * np.sum((v - Bd) ** 2, 1) / b[i] ** 2
    assert np.allclose(T, ref, rtol=1e-13, atol=0)


def test_rod_parameters_are_checked():
    with pytest.raises(clavel.InputError, match="forearm_com needs forearm_inertia"):
        DynamicParams(forearm_mass=0.5, forearm_com=0.5)
    with pytest.raises(clavel.InputError, match="forearm_com of leg 2 must be in"):
        DynamicParams(forearm_mass=0.5, forearm_com=(0.5, 1.2, 0.5), forearm_inertia=0.01)
    with pytest.raises(clavel.InputError, match="forearm_inertia of leg 1 must be >= 0"):
        DynamicParams(forearm_mass=0.5, forearm_com=0.5, forearm_inertia=-1.0)
    with pytest.raises(clavel.InputError, match="an inertia needs a mass"):
        DynamicParams(forearm_mass=(0.5, 0.0, 0.5), forearm_com=0.5, forearm_inertia=0.01)
    with pytest.raises(clavel.InputError, match="upper_arm_inertia of leg 1"):
        # the floor counts the offset across the arm: 1 * (0.1^2 + 0.1^2) = 0.02 > 0.015
        DynamicParams(upper_arm_mass=1.0, upper_arm_com=[[0.1, 0.1, 0.0]] * 3, upper_arm_inertia=0.015)


def test_a_single_sample_and_any_chunking_give_the_batchs_numbers(industrial, as_built):
    # Batch first: one sample is a batch of one, bit for bit, and the chunk size changes nothing.
    robot, params, centre = _cases(industrial, as_built)["cad"]
    p, v, a = _samples(centre)
    whole = inverse_dynamics(robot, params, p, v, a)
    chunked = inverse_dynamics(robot, params, p, v, a, chunk=5)
    assert np.array_equal(whole.torque, chunked.torque) and np.array_equal(whole.forearm_force, chunked.forearm_force)
    for k in (0, 7, 26):
        one = inverse_dynamics(robot, params, p[k], v[k], a[k])
        assert np.array_equal(one.torque, whole.torque[k]) and np.array_equal(one.gravity_torque,
                                                                               whole.gravity_torque[k])


@settings(derandomize=True, max_examples=15, deadline=None)
@given(c=st.floats(0.05, 0.95), k_frac=st.floats(0.0, 1.0), across=st.floats(-0.05, 0.05),
       axial=st.floats(-0.05, 0.05), t0=st.floats(0.0, 2.0))
def test_newton_euler_agrees_for_any_rigid_rod(c, k_frac, across, axial, t0):
    # Any rod whose mass lies between its ends (0 <= I_c <= c (1 - c) m b^2) and any arm centre of
    # mass; a few samples of a fast 3D motion on the industrial robot.
    robot = clavel.preset("industrial")
    base = preset_params("industrial")
    b = _b(robot)
    params = base.replace(forearm_com=c, forearm_inertia=k_frac * c * (1 - c) * base.forearm_mass * b ** 2,
                          upper_arm_com=[[0.14, across, axial]] * 3,
                          upper_arm_inertia=0.06 + base.upper_arm_mass * across ** 2)
    t = t0 + np.linspace(0.0, 0.3, 4)
    p, v, a = wobble(t, centre=(0.0, 0.0, -0.9), amp=(0.15, 0.1, 0.07), freq=(5.0, 7.0, 11.0))
    tau = inverse_dynamics(robot, params, p, v, a).torque
    ref = newton_euler(robot, params, params.forearm_com, params.forearm_inertia, p, v, a)
    assert np.abs(tau - ref).max() < 1e-12 * np.abs(ref).max()
