"""The Jacobians (eq. 13-15), the velocity and force maps, statics, and the virtual tripod's
intermediate Jacobians and closed form (section 5, PAPER-NOTES errata 3-5).

Independent routes: central finite differences (Richardson-extrapolated) of the library's own
ik and fk, the numpy model of ``reference``, virtual work, and the forearm-force equilibrium.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import clavel
import reference as ref

EPS = np.finfo(float).eps
EYE = np.eye(3)


def richardson_jacobian(f, x, h, wrap=False):
    """d f / d x at x (..., 3) by central differences with steps h and h / 2 (h: (...)),
    Richardson-extrapolated (error O(h^4)). Returns (..., 3 out, 3 in)."""

    def central(step):
        xp = x[..., None, :] + step[..., None, None] * EYE
        xm = x[..., None, :] - step[..., None, None] * EYE
        diff = f(xp) - f(xm)
        if wrap:  # angles: the difference modulo 2 pi
            diff = ref.wrap(diff)
        return np.swapaxes(diff, -1, -2) / (2 * step[..., None, None])

    return (4 * central(h / 2) - central(h)) / 3


def fd_bound(h, scale, jac):
    """What a Richardson central difference can be trusted to: rounding of the values (scale,
    a few ulps each) amplified by 1/h and the extrapolation weights (4 + 4 + 1) / 3 per term,
    plus 1e-9 relative for the O((h / distance to singularity)^4) truncation."""
    return 32 * EPS * scale / h + 1e-9 * np.abs(jac).max((-1, -2))


def regular(robot, theta, p, leg_min=0.05, det_min=0.05):
    """Mask of poses away from singularities, by the independent model: every leg's
    |sin theta2 sin theta3| > leg_min and |det J_p| > det_min. Returns (mask, measure, det)."""
    t2, t3 = ref.passive_angles(robot, theta, p)
    measure = np.abs(np.sin(t2) * np.sin(t3)).min(-1)
    det = np.abs(np.linalg.det(ref.forearm_dirs(robot, theta, p)))
    return (measure > leg_min) & (det > det_min), measure, det


def centres_plane(robot, theta, p):
    """The plane of the sphere centres S_i = B_i - r u_i: z of its unit normal, and the distance
    of p from it (where the two assembly modes meet, it is 0)."""
    u, _ = ref.axes(robot)
    c = ref.elbows(robot, theta) - robot.platform_radius * u
    n = np.cross(c[..., 1, :] - c[..., 0, :], c[..., 2, :] - c[..., 0, :])
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return n[..., 2], np.abs(np.sum((p - c[..., 0, :]) * n, -1))


# --------------------------------------------------------------------------------------------
# J_p and J_theta
# --------------------------------------------------------------------------------------------
def test_jacobians_against_the_geometry(robot, sample_poses):
    """Row i of J_p is the unit forearm vector (C_i - B_i) / b; J_theta = diag(a sin theta2_i
    sin theta3_i) (eq. 14, 15), both from the independent model."""
    s = sample_poses(robot, 2000)
    for k in (0, 2, 7):
        theta = robot.ik(s.p, branch=k)
        jac = robot.jacobians(s.p, branch=k)
        assert np.abs(jac.direct - ref.forearm_dirs(robot, theta, s.p)).max() < 1e-12
        t2, t3 = ref.passive_angles(robot, theta, s.p)
        diag = np.diagonal(jac.inverse, axis1=-2, axis2=-1)
        assert np.abs(diag - robot.upper_arm * np.sin(t2) * np.sin(t3)).max() < 1e-12 * robot.upper_arm
        off = jac.inverse - diag[..., None] * EYE
        assert np.all(off == 0)
        assert np.abs(jac.det_direct - np.linalg.det(jac.direct)).max() < 1e-15
        assert np.abs(jac.det_inverse - np.prod(diag, -1)).max() <= 1e-15 * robot.upper_arm ** 3
        assert np.abs(np.linalg.norm(jac.direct, axis=-1) - 1).max() < 1e-12


def test_jp_by_finite_differences_of_ik(robot, sample_poses):
    """J_theta^-1 J_p = d theta1 / d p, central differences of ik on every branch."""
    s = sample_poses(robot, 1500)
    scale = robot.upper_arm + robot.forearm
    checked = 0
    for k in range(8):
        theta = robot.ik(s.p, branch=k)
        ok, measure, _ = regular(robot, theta, s.p)
        p, measure = s.p[ok], measure[ok]
        # Near a type-1 singularity the measure grows as the square root of the distance in p,
        # so that distance is about measure^2 (a + b): the step is 1e-3 of it.
        h = 1e-3 * scale * measure ** 2
        jac = robot.jacobians(p, branch=k)
        expect = jac.direct / np.diagonal(jac.inverse, axis1=-2, axis2=-1)[..., None]
        fd = richardson_jacobian(lambda q: robot.ik(q, branch=k), p, h, wrap=True)
        err = np.abs(fd - expect).max((-1, -2))
        assert np.all(err <= fd_bound(h, math.pi, expect)), err.max()
        # eq. (13) with the finite-difference joint rates: J_p = J_theta (d theta1 / d p).
        assert np.abs(jac.inverse @ fd - jac.direct).max() < 1e-7
        checked += len(p)
    assert checked > 2000


def test_jp_by_finite_differences_of_fk(robot, sample_poses):
    """J_p^-1 J_theta = d p / d theta1, central differences of fk in both assembly modes."""
    checked = 0
    scale = robot.upper_arm + robot.forearm
    for assembly in ("below", "above"):
        s = sample_poses(robot, 1500, assembly=assembly)
        ok, measure, det = regular(robot, s.theta1, s.p)
        # The assembly label is defined by the plane of the sphere centres with its normal
        # upward; where that plane is (nearly) vertical the label flips (see the report), so the
        # steps stay well inside poses where |n_z| > 0.05.
        nz, height = centres_plane(robot, s.theta1, s.p)
        ok &= np.abs(nz) > 0.05
        theta, p = s.theta1[ok], s.p[ok]
        # The step: 1e-3 of the distance (rad) to where the two assembly modes merge. The
        # platform's height H over the centres' plane obeys H^2 = b^2 - rho^2 (rho the centres'
        # circumradius, d rho / d theta1 ~ a), so H changes by a factor of order one when theta1
        # moves by H^2 / (a b); |det J_p| bounds it too.
        a, b = robot.upper_arm, robot.forearm
        h = 1e-3 * np.minimum(det[ok], height[ok] ** 2 / (a * b))
        pose = robot.fk_chain(theta, assembly)
        jac = robot.jacobians(pose)
        expect = np.linalg.solve(jac.direct, jac.inverse)
        fd = richardson_jacobian(lambda t: robot.fk(t, assembly), theta, h)
        err = np.abs(fd - expect).max((-1, -2))
        assert np.all(err <= fd_bound(h, scale, expect)), err.max()
        checked += len(p)
    assert checked > 1000


def test_eq13_and_the_maps(robot, sample_poses):
    """J_p v = J_theta theta1_dot; joint_rates and platform_velocity are inverse maps."""
    rng = np.random.default_rng(21)
    s = sample_poses(robot, 3000)
    for k in (0, 4, 7):
        theta = robot.ik(s.p, branch=k)
        ok, _, _ = regular(robot, theta, s.p, 1e-2, 1e-2)
        p = s.p[ok]
        jac = robot.jacobians(p, branch=k)
        v = rng.normal(size=p.shape)
        rates = robot.joint_rates(p, v, branch=k)
        lhs = np.einsum("nij,nj->ni", jac.direct, v)
        rhs = np.einsum("nij,nj->ni", jac.inverse, rates)
        assert np.abs(lhs - rhs).max() < 1e-13 * np.abs(v).max()
        back = robot.platform_velocity(p, rates, branch=k)
        cond = robot.singularity(p, branch=k).direct_condition
        assert np.all(np.abs(back - v).max(-1) <= 64 * EPS * cond * np.abs(v).max(-1))
        w = rng.normal(size=p.shape)
        vel = robot.platform_velocity(p, w, branch=k)
        assert np.abs(np.einsum("nij,nj->ni", jac.direct, vel) - np.einsum("nij,nj->ni", jac.inverse, w)).max() \
            < 1e-13 * robot.upper_arm * np.abs(w).max()
        assert np.abs(robot.joint_rates(p, vel, branch=k) - w).max() < 1e-9


def test_statics(robot, sample_poses):
    """tau . theta1_dot == F . v (virtual work), and the forearm forces: each forearm pushes the
    platform along b_hat_i with force f_i, sum_i f_i b_hat_i = F, tau_i = f_i J_theta_ii."""
    rng = np.random.default_rng(23)
    s = sample_poses(robot, 3000)
    theta = robot.ik(s.p)
    ok, _, _ = regular(robot, theta, s.p, 1e-2, 1e-2)
    p, theta = s.p[ok], theta[ok]
    F = rng.normal(size=p.shape) * 50.0
    v = rng.normal(size=p.shape)
    tau = robot.joint_torques(p, F)
    rates = robot.joint_rates(p, v)
    work_joints = np.sum(tau * rates, -1)
    work_platform = np.sum(F * v, -1)
    scale = np.linalg.norm(tau, axis=-1) * np.linalg.norm(rates, axis=-1)
    assert np.all(np.abs(work_joints - work_platform) <= 1e-12 * scale)
    # forearm-force equilibrium, with b_hat from the independent model
    jth = np.diagonal(robot.jacobians(p).inverse, axis1=-2, axis2=-1)
    f = tau / jth
    bhat = ref.forearm_dirs(robot, theta, p)
    resultant = np.einsum("ni,nij->nj", f, bhat)
    assert np.all(np.abs(resultant - F).max(-1) <= 1e-11 * np.abs(f).max(-1))
    # platform_force inverts joint_torques.
    assert np.all(np.abs(robot.platform_force(p, tau) - F).max(-1) <= 1e-11 * np.abs(f).max(-1))
    # A pure torque on one actuator: F = J_p^T J_theta^-1 tau from the definition.
    t1 = np.zeros_like(F)
    t1[:, 1] = 2.0
    expect = np.einsum("ni,nij->nj", t1 / jth, bhat)
    assert np.abs(robot.platform_force(p, t1) - expect).max() < 1e-10 * np.abs(expect).max()


def test_maps_fail_at_singular_jacobians():
    """joint_rates needs J_theta^-1 (fails at type 1), platform_velocity J_p^-1 (type 2)."""
    # Symmetric pose with every forearm horizontal: J_p singular (test_singularity, (20)).
    robot = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.5, forearm=0.3)
    t = -math.acos((0.3 - 0.15) / 0.5)
    # Built from the position (p = (0, 0, a sin t)), where the forearms are level to rounding;
    # fk_chain([t, t, t]) lands where the two assembly modes meet, whose height above the
    # centres' plane is the square root of a rounding error (~1e-8), not numerically singular.
    pose = robot.chain([0.0, 0.0, 0.5 * math.sin(t)])
    v = [0.0, 0.0, 1.0]
    assert np.all(np.isfinite(robot.joint_rates(pose, v)))
    for method in (robot.platform_velocity, robot.joint_torques):
        with pytest.raises(clavel.SingularPoseError) as e:
            method(pose, v)
        assert e.value.reason == "singular_jacobian"
    # Legs fully stretched (exact, dyadic): J_theta singular.
    robot = clavel.Delta(base_radius=0.5, platform_radius=0.125, upper_arm=0.25, forearm=0.375)
    p = [0.0, 0.0, -0.5]
    assert np.all(np.isfinite(robot.platform_velocity(p, v)))
    for method in (robot.joint_rates, robot.platform_force):
        with pytest.raises(clavel.SingularPoseError):
            method(p, v)
        y, st = method(np.array([p, p]), np.array([v, v]), return_status=True)
        assert np.all(np.isnan(y)) and np.all(clavel.status.reason(st) == ref.SINGULAR_JACOBIAN)


# --------------------------------------------------------------------------------------------
# the intermediate Jacobians of the virtual tripod
# --------------------------------------------------------------------------------------------
def random_positions(robot, n, seed):
    rng = np.random.default_rng(seed)
    scale = robot.upper_arm + robot.forearm
    return rng.uniform(-scale, scale, size=(n, 3))


def test_intermediate_jacobians(robot):
    """J^p = d f / d p for f_i(p) = |p + (r - R) u_i|^2 (exact central differences of a
    quadratic), J^c = diag(2 c_i), the legs c_i and their lengths; det J^p in closed form."""
    p = random_positions(robot, 3000, 31)
    R, r, a, b, phi = ref.dims(robot)
    m = robot.intermediate_jacobians(p)
    legs = ref.tripod_legs(robot, p)
    assert np.abs(m.legs - legs).max() < 1e-15 * 4
    c = np.linalg.norm(legs, axis=-1)
    assert np.abs(m.lengths - c).max() < 1e-14
    assert np.array_equal(robot.tripod_lengths(p), m.lengths)
    assert np.abs(m.inverse - 2 * c[..., None] * EYE).max() < 1e-14
    assert np.all(m.inverse - np.diagonal(m.inverse, axis1=-2, axis2=-1)[..., None] * EYE == 0)

    def f(q):
        return np.sum(ref.tripod_legs(robot, q) ** 2, -1)

    h = np.full(len(p), 1e-3)
    fd = richardson_jacobian(f, p, h)
    assert np.abs(fd - m.direct).max() < 1e-9
    # det J^p = 8 (R - r)^2 p_z (sin(phi2 - phi1) + sin(phi3 - phi2) + sin(phi1 - phi3)).
    closed = 8 * (R - r) ** 2 * p[:, 2] * (math.sin(phi[1] - phi[0]) + math.sin(phi[2] - phi[1])
                                          + math.sin(phi[0] - phi[2]))
    scale = 8 * np.abs(p).max(-1) ** 3 + 8 * (R + r) ** 3
    assert np.all(np.abs(m.det_direct - closed) <= 1e-13 * scale)
    assert np.all(np.abs(np.linalg.det(m.direct) - closed) <= 1e-13 * scale)


def test_intermediate_det_for_default_legs():
    """For legs at 0, 120, 240 degrees: det J^p = 8 (3 sqrt 3 / 2) (R - r)^2 p_z
    (PAPER-NOTES erratum 3, with the factor 2 of each row)."""
    robot = clavel.default_robot()
    p = random_positions(robot, 200, 37)
    expect = 8 * 1.5 * math.sqrt(3) * (0.2 - 0.05) ** 2 * p[:, 2]
    assert np.abs(robot.intermediate_jacobians(p).det_direct - expect).max() < 1e-14


def test_eq31_tripod_lengths_from_passive_angles(robot, sample_poses):
    """c_i^2 = a^2 + b^2 + 2 a b sin theta3_i cos theta2_i (eq. 31)."""
    s = sample_poses(robot, 3000)
    a, b = robot.upper_arm, robot.forearm
    for k in (0, 3, 6):
        chain = robot.chain(s.p, branch=k)
        c = robot.tripod_lengths(s.p)
        eq31 = a * a + b * b + 2 * a * b * np.sin(chain.theta3) * np.cos(chain.theta2)
        assert np.abs(c ** 2 - eq31).max() < 1e-14 * 8 * (a + b) ** 2


def test_tripod_closed_form(robot):
    """tripod_fk(tripod_lengths(p)) == p (eq. 29-30), and equals the independent sphere
    intersection, away from p_z = 0."""
    if robot.is_architecturally_singular():
        pytest.skip("r = R")
    scale = robot.upper_arm + robot.forearm
    p = random_positions(robot, 4000, 41)
    p = p[np.abs(p[:, 2]) > 0.05 * scale]
    below = p[:, 2] < 0
    lengths = robot.tripod_lengths(p)
    for assembly, sel in (("below", below), ("above", ~below)):
        got = robot.tripod_fk(lengths[sel], assembly)
        # The root p_z = sqrt(rad) amplifies rounding of rad ~ eps (a + b)^2 by 1 / (2 |p_z|).
        bound = 1e-13 * scale + 32 * EPS * (scale ** 2 + np.sum(p[sel] ** 2, -1)) / np.abs(p[sel, 2])
        assert np.all(np.abs(got - p[sel]).max(-1) <= bound)
        assert np.all(np.abs(got - ref.tripod_position(robot, lengths[sel], assembly)).max(-1) <= bound)
        assert np.all(np.sign(got[:, 2]) == (-1 if assembly == "below" else 1))
    # Lengths too short to meet: both routes say no.
    d = abs(robot.base_radius - robot.platform_radius)
    short = np.full((1, 3), 0.2 * d * math.sin(1.0))
    assert np.isnan(ref.tripod_position(robot, short)).all()
    with pytest.raises(clavel.AssemblyError) as e:
        robot.tripod_fk(short[0])
    assert e.value.reason == "forearms_cannot_meet" and e.value.leg is None


def test_tripod_is_not_the_delta_fk(default_robot, sample_poses):
    """PAPER-NOTES erratum 5: the closed form takes the lengths c_i, which theta1 alone does not
    determine: the two assembly modes of the same theta1 have different lengths, and the closed
    form returns each pose from its own lengths."""
    robot = default_robot
    s = sample_poses(robot, 300)
    above, st = robot.fk(s.theta1, "above", return_status=True)
    keep = (st == 0) & (np.abs(above[:, 2]) > 0.05) & (np.abs(s.p[:, 2]) > 0.05)
    c_below = robot.tripod_lengths(s.p[keep])
    c_above = robot.tripod_lengths(above[keep])
    assert np.all(np.abs(c_below - c_above).max(-1) > 1e-6)
    for p, c in ((s.p[keep], c_below), (above[keep], c_above)):
        neg = p[:, 2] < 0
        got = np.where(neg[:, None], robot.tripod_fk(c, "below"), robot.tripod_fk(c, "above"))
        assert np.abs(got - p).max() < 1e-12


def test_tripod_closed_form_degenerate_at_r_equal_R():
    robot = clavel.Delta(base_radius=0.1, platform_radius=0.1, upper_arm=0.3, forearm=0.8)
    p = np.array([0.02, -0.03, -0.7])
    c = robot.tripod_lengths(p)
    with pytest.raises(clavel.AssemblyError) as e:
        robot.tripod_fk(c)
    assert e.value.reason == "closed_form_degenerate"
    assert e.value.leg is None and e.value.code == ref.CLOSED_FORM_DEGENERATE
    with pytest.warns(clavel.BatchFailureWarning):
        out = robot.tripod_fk(np.array([c, c]))
    assert np.isnan(out).all()
    _, st = robot.tripod_fk(np.array([c, c]), return_status=True)
    assert np.all(st == ref.CLOSED_FORM_DEGENERATE)
    # The intermediate J^p is singular at every pose (rows 2 p): det exactly 0 (eq. 28).
    assert robot.intermediate_jacobians(np.random.default_rng(1).normal(size=(50, 3))).det_direct.tolist() \
        == [0.0] * 50


# --------------------------------------------------------------------------------------------
# The same checks over generated robots (hypothesis)
# --------------------------------------------------------------------------------------------
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

# The sampler fixture is a plain function (no state), so sharing it across examples is safe.
_SHARED_FIXTURE = [HealthCheck.function_scoped_fixture]


@st.composite
def generated_robots(draw):
    """Random paper robots: R, r, a, b over an order of magnitude each, legs spread by up to 20
    degrees from 0/120/240.

    The properties are about robots with a workspace to sample: the constructor's assembly check
    rejects what cannot close at all, and robots that close only near full extension (fewer than
    1 % of random actuator angles assemble, e.g. R - r = a + b to 0.1 %) are excluded too, since
    the pose sampler cannot draw their poses in reasonable time."""
    from hypothesis import assume

    R = draw(st.floats(0.05, 0.5))
    r = draw(st.floats(0.01, 0.3))
    a = draw(st.floats(0.1, 0.6))
    b = draw(st.floats(0.3, 1.5))
    spread = [draw(st.floats(-0.35, 0.35)) for _ in range(3)]
    legs = [phi + d for phi, d in zip(clavel.DEFAULT_LEG_ANGLES, spread)]
    try:
        robot = clavel.Delta(R, r, a, b, legs)
    except clavel.GeometryError:
        assume(False)
    assume(has_workspace_to_sample(robot))
    return robot


def has_workspace_to_sample(robot: clavel.Delta) -> bool:
    """Whether at least 1 % of 512 random actuator angle triples assemble (below)."""
    angles = np.random.default_rng(0).uniform(-math.pi, math.pi, size=(512, 3))
    return int((robot.fk(angles, "below", return_status=True)[1] == 0).sum()) >= 6


def test_generated_robots_exclude_robots_that_barely_assemble(sample_poses):
    # The robot hypothesis once drew (R - r = a + b to 0.1 %): it assembles, but so rarely that
    # the pose sampler gave up; the strategy now excludes it, and keeps the ordinary robots.
    barely = clavel.Delta(0.41015625, 0.01, 0.1, 0.30078125)
    assert not has_workspace_to_sample(barely)
    for name in ("default", "desktop", "long-arm"):
        robot = clavel.preset(name)
        assert has_workspace_to_sample(robot)
        assert len(sample_poses(robot, 60).p) == 60


@settings(max_examples=30, deadline=None, suppress_health_check=_SHARED_FIXTURE)
@given(generated_robots(), st.integers(0, 7), st.integers(0, 2**31))
def test_generated_robots_jacobian_by_finite_differences_of_ik(sample_poses, robot, k, seed):
    s = sample_poses(robot, 60, seed=seed)
    # The distance to a type-1 singularity is about measure^2 times the shorter link (a + b for
    # the usual proportions above; with a short upper arm the elbow's circle sets it).
    scale = min(robot.upper_arm, robot.forearm)
    theta = robot.ik(s.p, branch=k, return_status=True)[0]
    ok = np.isfinite(theta).all(-1)
    ok[ok] &= regular(robot, theta[ok], s.p[ok])[0]
    if not ok.any():
        return
    p = s.p[ok]
    _, measure, _ = regular(robot, theta[ok], p)
    h = 1e-3 * scale * measure ** 2
    jac = robot.jacobians(p, branch=k)
    expect = jac.direct / np.diagonal(jac.inverse, axis1=-2, axis2=-1)[..., None]
    fd = richardson_jacobian(lambda q: robot.ik(q, branch=k), p, h, wrap=True)
    err = np.abs(fd - expect).max((-1, -2))
    assert np.all(err <= fd_bound(h, math.pi, expect)), err.max()


@settings(max_examples=30, deadline=None, suppress_health_check=_SHARED_FIXTURE)
@given(generated_robots(), st.integers(0, 2**31))
def test_generated_robots_statics(sample_poses, robot, seed):
    rng = np.random.default_rng(seed)
    s = sample_poses(robot, 60, seed=seed)
    theta = robot.ik(s.p, return_status=True)[0]
    ok = np.isfinite(theta).all(-1)
    ok[ok] &= regular(robot, theta[ok], s.p[ok], 1e-2, 1e-2)[0]
    if not ok.any():
        return
    p, theta = s.p[ok], theta[ok]
    F = rng.normal(size=p.shape) * 50.0
    v = rng.normal(size=p.shape)
    tau = robot.joint_torques(p, F)
    rates = robot.joint_rates(p, v)
    scale = np.linalg.norm(tau, axis=-1) * np.linalg.norm(rates, axis=-1)
    assert np.all(np.abs(np.sum(tau * rates, -1) - np.sum(F * v, -1)) <= 1e-12 * scale)
    jth = np.diagonal(robot.jacobians(p).inverse, axis1=-2, axis2=-1)
    f = tau / jth
    resultant = np.einsum("ni,nij->nj", f, ref.forearm_dirs(robot, theta, p))
    assert np.all(np.abs(resultant - F).max(-1) <= 1e-11 * np.abs(f).max(-1))


# The condition number of J = J_theta^-1 J_p against a 50-digit SVD of J formed from clavel's own
# J_p and J_theta: the accuracy of the function kappa(J_p, J_theta), not of the kinematics.
# docs/CONVENTIONS.md bounds its relative error by KAPPA_BOUND eps kappa.
KAPPA_BOUND = 16


def kappa_50_digits(m, d):
    mpmath = pytest.importorskip("mpmath")
    with mpmath.workdps(50):
        j = mpmath.matrix([[mpmath.mpf(float(m[i, k])) / mpmath.mpf(float(d[i])) for k in range(3)]
                           for i in range(3)])
        s = sorted(mpmath.svd_r(j, compute_uv=False), reverse=True)
        return float(s[0] / s[2])


def assert_condition_within_bound(got, m, d, what):
    exact = kappa_50_digits(m, d)
    err = abs(got - exact) / exact
    assert err <= KAPPA_BOUND * EPS * exact, f"{what}: {got!r} vs {exact!r}, {err / (EPS * exact):.3g} eps kappa"


def test_condition_number_where_the_two_smallest_singular_values_nearly_coincide():
    # Singular values of J 8.72, 6.36e-6, 5.98e-6 (the forearms nearly parallel). The closed
    # form's Sarrus determinant gave 1457848.57 here, 8.4e-6 (2.6e4 eps kappa) off.
    robot = clavel.Delta(0.5338597979305403, 0.13927408436293073, 0.40127829554170363, 1.381786357842003)
    p = np.array([0.5909832249684679, -1.009927521448959, -0.6619400727207767])
    jac = robot.jacobians(p, "in")
    m, d = np.asarray(jac.direct), np.diag(np.asarray(jac.inverse))
    # The SVD of clavel's own J quoted where the defect was found, to its printed digits: kappa
    # moves by about kappa eps kappa (~3e-4) when J moves by an ulp, far below those digits.
    assert abs(kappa_50_digits(m, d) - 1457860.83) < 0.01
    assert_condition_within_bound(float(robot.analyse(p[None], "in").condition[0]), m, d, "analyse")
    assert_condition_within_bound(float(robot.singularity(p, "in").platform_to_joint_condition), m, d,
                                  "singularity")


def test_condition_number_where_the_forearms_are_nearly_parallel():
    # With a >= |R - r| the three forearms are parallel to any unit w at p = q + b w, where
    # q = (0, 0, +-sqrt(a^2 - (R - r)^2)) puts every elbow at r u_i + q (J_p of rank one). Near
    # there J has sigma_2, sigma_3 << sigma_1, often nearly equal: the case where the closed
    # form's determinant lost up to eps kappa^2. Random robots, directions and offsets; every
    # branch that reaches.
    rng = np.random.default_rng(8)
    checked = coincident = 0
    for _ in range(20):
        R, r, b = rng.uniform(0.05, 1.5, 3)
        a = abs(R - r) * rng.uniform(1.001, 3) + 0.01
        robot = clavel.Delta(R, r, a, b)
        q = np.array([0.0, 0.0, math.sqrt(a * a - (R - r) ** 2) * rng.choice([-1, 1])])
        w = rng.normal(size=(10, 3))
        w /= np.linalg.norm(w, axis=1)[:, None]
        p = q + b * w + b * 10.0 ** -rng.uniform(2, 7, (10, 1)) * rng.normal(size=(10, 3))
        for branch in range(8):
            jac = robot.jacobians(p, branch)
            m = np.asarray(jac.direct)
            d = np.diagonal(np.asarray(jac.inverse), axis1=-2, axis2=-1)
            ok = np.flatnonzero(np.asarray(jac.status) == 0)
            if ok.size == 0:
                continue
            s = np.linalg.svd(m[ok] / d[ok, :, None], compute_uv=False)
            ok = ok[s[:, 0] / s[:, 1] > 1e2]
            if ok.size == 0:
                continue
            got = robot.analyse(p[ok], branch).condition
            assert np.array_equal(got, robot.singularity(p[ok], branch).platform_to_joint_condition)
            for k, i in enumerate(ok):
                assert_condition_within_bound(float(got[k]), m[i], d[i],
                                              f"R, r, a, b = {R, r, a, b}, p = {p[i].tolist()}, branch {branch}")
            s = np.linalg.svd(m[ok] / d[ok, :, None], compute_uv=False)
            checked += ok.size
            coincident += int(np.sum(s[:, 1] / s[:, 2] < 2))
    assert checked >= 150 and coincident >= 15, (checked, coincident)
