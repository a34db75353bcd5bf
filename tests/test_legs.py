"""The general leg model (as-built robots) and joint limits, through the Python API.

Independent routes: the loop closure and the passive angles recomputed here in numpy from the
legs' own data (not the core's leg frames), central finite differences for the Jacobians, virtual
work for the statics, round trips between IK and FK, the ideal robot written as general legs
against the paper's robot, and the limits re-checked from their definitions.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import clavel
from clavel.legs import JointLimits, Leg

ROBOT = clavel.default_robot()
BUILT = ROBOT.as_built(
    upper_arm=[0.3, 0.302, 0.299],
    forearm=[0.80, 0.801, 0.797],
    zero_offset=[0.004, -0.002, 0.0],
    shoulder_offset=[(0.001, -0.002, 0.0015), None, (0.0, 0.0, -0.003)],
    platform_joint_offset=[None, (0.002, 0.001, -0.001), None],
    axis_tilt=[(0.02, -0.01), (0.0, 0.015), None],
)


def _grid(robot, n=400, seed=1):
    """Reachable knee-out positions in the middle of the workspace."""
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-0.25, 0.25, n), rng.uniform(-0.25, 0.25, n), rng.uniform(-0.9, -0.55, n)])
    _, status = robot.ik(p, return_status=True)
    return p[status == 0]


def _frame(leg: Leg):
    k = np.asarray(leg.axis) / np.linalg.norm(leg.axis)
    u = np.asarray(leg.zero_direction) / np.linalg.norm(leg.zero_direction)
    y = -k
    return u, y, np.cross(u, y)


def _elbows(robot, theta1):
    """B_i = A_i + a_i (cos theta1 x_i + sin theta1 z_i), from the legs' data alone."""
    out = []
    for i, leg in enumerate(robot.legs):
        x, _, z = _frame(leg)
        t = theta1[..., i, None]
        out.append(np.asarray(leg.shoulder) + leg.upper_arm * (np.cos(t) * x + np.sin(t) * z))
    return np.stack(out, axis=-2)


def _forearms(robot, p, theta1):
    """C_i - B_i, (..., 3, 3)."""
    joints = np.array([leg.platform_joint for leg in robot.legs])
    return p[..., None, :] + joints - _elbows(robot, theta1)


def test_the_ideal_robot_written_as_general_legs_gives_the_papers_numbers():
    general = clavel.Delta.from_legs(ROBOT.legs)
    assert not general.is_ideal and ROBOT.is_ideal
    p = _grid(ROBOT)
    for branch in range(8):
        t0, s0 = ROBOT.ik(p, branch, return_status=True)
        t1, s1 = general.ik(p, branch, return_status=True)
        np.testing.assert_array_equal(s0, s1)
        ok = s0 == 0
        np.testing.assert_allclose(t1[ok], t0[ok], rtol=0, atol=1e-14 * math.pi)
    theta = ROBOT.ik(p)
    np.testing.assert_allclose(general.fk(theta), ROBOT.fk(theta), rtol=0, atol=1e-14 * ROBOT.reach)
    a0, a1 = ROBOT.analyse(p), general.analyse(p)
    np.testing.assert_allclose(a1.det_direct, a0.det_direct, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(a1.condition, a0.condition, rtol=1e-11)
    np.testing.assert_array_equal(a1.kind_code, a0.kind_code)


def test_as_built_loops_close_with_the_legs_own_lengths_on_every_branch():
    p = _grid(BUILT)
    for branch in range(8):
        theta, status = BUILT.ik(p, branch, return_status=True)
        ok = status == 0
        f = _forearms(BUILT, p[ok], theta[ok])
        lengths = np.array([leg.forearm for leg in BUILT.legs])
        np.testing.assert_allclose(np.linalg.norm(f, axis=-1), np.broadcast_to(lengths, f.shape[:-1]),
                                   rtol=0, atol=1e-14)
        # The knee of each leg is the one asked for: sign of f . n, n = -sin x + cos z.
        for i, leg in enumerate(BUILT.legs):
            x, _, z = _frame(leg)
            t = theta[ok][:, i, None]
            n = -np.sin(t) * x + np.cos(t) * z
            knee_in = np.einsum("kj,kj->k", f[:, i], n) > 0
            assert np.all(knee_in == bool(branch >> i & 1))


def test_as_built_fk_and_ik_invert_each_other():
    p = _grid(BUILT)
    for branch in range(8):
        theta, status = BUILT.ik(p, branch, return_status=True)
        ok = status == 0
        pose = BUILT.fk_chain(theta[ok])
        below = pose.status == 0
        # Both assembly modes: p is one of the two.
        q_below = BUILT.fk(theta[ok], "below")
        q_above = BUILT.fk(theta[ok], "above")
        err = np.minimum(np.linalg.norm(q_below - p[ok], axis=-1), np.linalg.norm(q_above - p[ok], axis=-1))
        assert err.max() < 1e-12
        assert below.all()
    theta = BUILT.ik(p)
    pose = BUILT.fk_chain(theta)
    np.testing.assert_allclose(BUILT.ik(pose.p, pose.branch[0]), theta, atol=1e-12)


def test_passive_angles_match_their_definition():
    p = _grid(BUILT, n=50)
    pose = BUILT.chain(p, ("out", "in", "out"))
    f = _forearms(BUILT, p, pose.theta1)
    for i, leg in enumerate(BUILT.legs):
        x, y, z = _frame(leg)
        t = pose.theta1[:, i, None]
        e, n = np.cos(t) * x + np.sin(t) * z, -np.sin(t) * x + np.cos(t) * z
        fe, fn, fy = (np.einsum("kj,kj->k", f[:, i], v) for v in (e, n, np.broadcast_to(y, e.shape)))
        np.testing.assert_allclose(pose.theta2[:, i], np.arctan2(fn, fe), atol=1e-12)
        np.testing.assert_allclose(pose.theta3[:, i], np.arctan2(np.hypot(fe, fn), fy), atol=1e-12)


def test_as_built_jacobians_against_finite_differences_and_statics():
    p = _grid(BUILT, n=40)
    j = BUILT.jacobians(p)
    jp, jt = j.direct, j.inverse
    # Rows of J_p: the forearm unit vectors.
    f = _forearms(BUILT, p, BUILT.ik(p))
    np.testing.assert_allclose(jp, f / np.linalg.norm(f, axis=-1, keepdims=True), atol=1e-13)
    h = 1e-6
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = h
        fd = (BUILT.ik(p + dp) - BUILT.ik(p - dp)) / (2 * h)  # d theta1 / d p_k
        jac = np.linalg.solve(jt, jp)  # J = J_theta^-1 J_p
        np.testing.assert_allclose(fd, jac[:, :, k], rtol=1e-6, atol=1e-6)
    # Virtual work: tau . theta1_dot = F . v for any F and v.
    rng = np.random.default_rng(3)
    v, force = rng.normal(size=(len(p), 3)), rng.normal(size=(len(p), 3))
    rates = BUILT.joint_rates(p, v)
    tau = BUILT.joint_torques(p, force)
    np.testing.assert_allclose(np.einsum("ki,ki->k", tau, rates), np.einsum("ki,ki->k", force, v),
                               rtol=1e-10, atol=1e-12)


def test_as_built_batch_equals_the_single_pose_path():
    p = _grid(BUILT, n=30)
    batch = BUILT.analyse(p)
    theta = BUILT.ik(p)
    for k in range(len(p)):
        np.testing.assert_array_equal(BUILT.ik(p[k]), theta[k])
        s = BUILT.singularity(p[k])
        assert s.det_direct == batch.det_direct[k]
        assert s.platform_to_joint_condition == batch.condition[k]
    np.testing.assert_array_equal(BUILT.fk(theta), np.stack([BUILT.fk(t) for t in theta]))


def test_what_the_paper_defines_for_its_robot_says_so_on_a_general_robot():
    p = [0.0, 0.0, -0.7]
    for call in (lambda: BUILT.intermediate_jacobians(p), lambda: BUILT.tripod_lengths(p),
                 lambda: BUILT.tripod_fk([0.7, 0.7, 0.7]), lambda: clavel.analysis.named_postures(BUILT),
                 lambda: clavel.analysis.paper_claims(BUILT)):
        with pytest.raises(clavel.NotIdealError, match="paper"):
            call()
    s = BUILT.singularity(p)
    assert s.cond26 is None and s.cond27 is None and s.det_intermediate_direct is None
    assert s.intermediate_singular is None
    assert s.kind == "none" and "intermediate" not in s.summary()
    assert not BUILT.is_architecturally_singular()


def test_general_legs_are_validated_naming_the_leg_and_field():
    legs = list(ROBOT.legs)
    bad = Leg(legs[1].shoulder, (0.0, 0.0, 0.0), legs[1].zero_direction, 0.3, 0.8, legs[1].platform_joint)
    with pytest.raises(clavel.GeometryError, match="leg 2 axis") as e:
        clavel.Delta.from_legs([legs[0], bad, legs[2]])
    assert e.value.field == "axis" and e.value.leg == 2
    tilted = Leg(legs[2].shoulder, legs[2].axis, (0.0, 0.0, 1.0 + 1e-6) + np.asarray(legs[2].axis) * 0.1,
                 0.3, 0.8, legs[2].platform_joint)
    with pytest.raises(clavel.GeometryError, match="perpendicular") as e:
        clavel.Delta.from_legs([legs[0], legs[1], tilted])
    assert e.value.leg == 3
    short = Leg(legs[0].shoulder, legs[0].axis, legs[0].zero_direction, 0.3, -0.8, legs[0].platform_joint)
    with pytest.raises(clavel.GeometryError, match="leg 1 forearm"):
        clavel.Delta.from_legs([short, legs[1], legs[2]])
    far = [Leg((10.0 * math.cos(a), 10.0 * math.sin(a), 0.0), leg.axis, leg.zero_direction, 0.3, 0.8,
               leg.platform_joint) for a, leg in zip(ROBOT.leg_angles, legs)]
    with pytest.raises(clavel.GeometryError, match="cannot be assembled"):
        clavel.Delta.from_legs(far)


# -- joint limits ------------------------------------------------------------------------------

LIMITS = JointLimits(actuator=[(-1.2, 0.4), (-1.2, 0.4), (-1.0, 0.3)], elbow_cone=math.radians(60),
                     platform_cone=math.radians(45))


def _cone_angles(robot, p, theta1):
    """Elbow and platform cone angles per leg from their definitions (default axes)."""
    f = _forearms(robot, p, theta1)
    fhat = f / np.linalg.norm(f, axis=-1, keepdims=True)
    elbow = np.empty(theta1.shape)
    for i, leg in enumerate(robot.legs):
        x, _, z = _frame(leg)
        t = theta1[..., i, None]
        axis = -(-np.sin(t) * x + np.cos(t) * z)  # (0, 0, -1) in the arm frame: -n
        elbow[..., i] = np.arccos(np.clip(np.einsum("...j,...j->...", fhat[..., i, :], axis), -1, 1))
    platform = np.arccos(np.clip(-fhat[..., 2], -1, 1))  # the axis +z
    return elbow, platform


@pytest.mark.parametrize("base", [ROBOT, BUILT], ids=["ideal", "as-built"])
def test_limits_give_their_own_status_and_match_their_definition(base):
    robot = base.with_limits(LIMITS)
    rng = np.random.default_rng(5)
    p = np.column_stack([rng.uniform(-0.5, 0.5, 4000), rng.uniform(-0.5, 0.5, 4000), rng.uniform(-1.0, -0.2, 4000)])
    free, s_free = base.ik(p, return_status=True)
    theta, status = robot.ik(p, return_status=True)
    reach = s_free == 0
    elbow, platform = _cone_angles(base, p[reach], free[reach])
    lo = np.array([r[0] for r in LIMITS.actuator])
    hi = np.array([r[1] for r in LIMITS.actuator])
    in_range = (free[reach] >= lo) & (free[reach] <= hi)
    ok = in_range.all(-1) & (elbow <= LIMITS.elbow_cone[0]).all(-1) & (platform <= LIMITS.platform_cone[0]).all(-1)
    assert np.array_equal(status[reach] == 0, ok)
    # Unreachable stays failed (legs are checked in order, each for reach then for its limits, so
    # the reason may be an earlier leg's limit).
    assert (status[~reach] != 0).all()
    codes = clavel.status.reason(status[reach][~ok])
    assert set(np.unique(codes)) <= {clavel.Reason.ACTUATOR_LIMIT, clavel.Reason.ELBOW_CONE_LIMIT,
                                     clavel.Reason.PLATFORM_CONE_LIMIT}
    assert len(np.unique(codes)) == 3, "the sample should violate every kind of limit"
    # The first violated limit in leg order, actuator first: recomputed here.
    for k in np.flatnonzero(~ok)[:200]:
        code = status[reach][k]
        leg = clavel.status.leg(code) - 1
        reason = clavel.status.reason(code)
        if reason == clavel.Reason.ACTUATOR_LIMIT:
            assert not in_range[k, leg] and in_range[k, :leg].all()
        elif reason == clavel.Reason.ELBOW_CONE_LIMIT:
            assert in_range[k].all() and elbow[k, leg] > LIMITS.elbow_cone[0]
        else:
            assert platform[k, leg] > LIMITS.platform_cone[0]
    # FK of the allowed angles passes the same limits; of the free angles, it fails alike.
    q, s_fk = robot.fk(theta[status == 0], return_status=True)
    assert (s_fk == 0).all()
    np.testing.assert_allclose(q, p[status == 0], atol=1e-12)
    _, s_fk = robot.fk(free[reach][~ok], return_status=True)
    np.testing.assert_array_equal(s_fk, status[reach][~ok])


def test_an_actuator_range_names_the_angle_as_the_range_does():
    # A range across pi: IK returns theta1 + 2 pi where that is the angle in range.
    robot = ROBOT.with_limits(JointLimits(actuator=[(-1.5, 1.0), (-1.5, 1.0), (-1.5, 1.0)]))
    p = np.array([0.05, -0.02, -0.7])
    theta = robot.ik(p)
    np.testing.assert_array_equal(theta, ROBOT.ik(p))
    shifted = ROBOT.with_limits(JointLimits(actuator=[(-1.5 - 2 * math.pi, -2 * math.pi + 1.0)] * 3))
    np.testing.assert_allclose(shifted.ik(p), ROBOT.ik(p) - 2 * math.pi, rtol=0, atol=1e-15)
    np.testing.assert_allclose(shifted.fk(shifted.ik(p)), p, atol=1e-12)
    # FK reads the angles as absolute: ROBOT's angles are outside the shifted range.
    with pytest.raises(clavel.JointLimitError, match="leg 1: .*range.*rad") as e:
        shifted.fk(ROBOT.ik(p))
    assert e.value.reason == "actuator_limit" and e.value.leg == 1
    assert e.value.miss == pytest.approx(ROBOT.ik(p)[0] - (-2 * math.pi + 1.0))


def test_a_single_pose_at_a_limit_raises_with_leg_and_angle():
    # Leg 2's platform cone at 40 deg: 33 deg on the axis at z = -0.75, 44 deg at p.
    tight = ROBOT.with_limits(JointLimits(platform_cone=[None, math.radians(40), None]))
    p = np.array([0.25, 0.1, -0.6])
    with pytest.raises(clavel.JointLimitError, match="leg 2: forearm outside the cone of its platform joint") as e:
        tight.ik(p)
    _, platform = _cone_angles(ROBOT, p, ROBOT.ik(p))
    assert e.value.miss == pytest.approx(platform[1] - math.radians(40), rel=1e-9)
    # A batch keeps the good poses and reports the bad one.
    q = np.stack([[0.0, 0.0, -0.75], p])
    theta, status = tight.ik(q, return_status=True)
    assert status[0] == 0 and np.isfinite(theta[0]).all()
    assert clavel.status.describe(status[1]).startswith("leg 2: forearm outside the cone")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert np.isnan(tight.ik(q)[1]).all()


def test_without_limits_behaviour_is_unchanged_and_limits_shrink_the_workspace():
    assert ROBOT.with_limits(JointLimits()) == ROBOT and ROBOT.with_limits(None).limits is None
    limited = ROBOT.with_limits(LIMITS)
    assert limited.without_limits() == ROBOT
    w0 = clavel.analysis.workspace(ROBOT, cells=32)
    w1 = clavel.analysis.workspace(limited, cells=32)
    assert 0 < w1.volume < 0.8 * w0.volume
    g = ROBOT.map_grid((-0.6, 0.6, 25), (-0.6, 0.6, 25), (-1.1, -0.1, 21))
    gl = limited.map_grid((-0.6, 0.6, 25), (-0.6, 0.6, 25), (-1.1, -0.1, 21))
    assert gl.reachable < g.reachable
    limit_codes = [c for c in gl.by_status if clavel.status.reason(c) >= clavel.Reason.ACTUATOR_LIMIT]
    limited_out = sum(gl.by_status[c] for c in limit_codes)
    other_out = sum(n for c, n in gl.by_status.items() if c != 0 and c not in limit_codes)
    # Every node the limits remove has a limit status (so may some unreachable ones: the legs
    # are checked in order, and an earlier leg's limit comes first).
    assert limited_out >= g.reachable - gl.reachable
    assert other_out <= g.count - g.reachable


def test_bad_limits_are_geometry_errors():
    with pytest.raises(clavel.GeometryError, match="leg 2: actuator_range"):
        ROBOT.with_limits(JointLimits(actuator=[(0, 1), (1, 0), (0, 1)]))
    with pytest.raises(clavel.GeometryError, match="leg 1 elbow_cone must be a positive angle"):
        ROBOT.with_limits(JointLimits(elbow_cone=[-0.1, 1, 1]))
    with pytest.raises(clavel.GeometryError, match="leg 3 platform_axis must be a non-zero direction"):
        ROBOT.with_limits(JointLimits(platform_cone=1.0, platform_axis=[(0, 0, 1), (0, 0, 1), (0, 0, 0)]))


# -- property tests over random as-built robots -------------------------------------------------

@st.composite
def as_built_robots(draw):
    R = draw(st.floats(0.05, 0.4))
    r = draw(st.floats(0.02, 0.15))
    a = draw(st.floats(0.15, 0.5))
    b = draw(st.floats(0.5, 1.2).filter(lambda x: x > a * 1.2))
    small = st.floats(-0.02, 0.02)
    vec = st.tuples(small, small, small)
    nominal = clavel.Delta(R, r, a, b)
    return nominal.as_built(
        upper_arm=[a * (1 + draw(small)) for _ in range(3)], forearm=[b * (1 + draw(small)) for _ in range(3)],
        zero_offset=[draw(small) for _ in range(3)], shoulder_offset=[draw(vec) for _ in range(3)],
        platform_joint_offset=[draw(vec) for _ in range(3)], axis_tilt=[(draw(small), draw(small)) for _ in range(3)])


@settings(max_examples=40, deadline=None)
@given(as_built_robots(), st.integers(0, 7), st.integers(0, 2**32 - 1))
def test_random_as_built_robots_round_trip_and_match_finite_differences(robot, branch, seed):
    rng = np.random.default_rng(seed)
    reach = robot.reach
    p = np.column_stack([rng.uniform(-0.3, 0.3, 64) * reach, rng.uniform(-0.3, 0.3, 64) * reach,
                         rng.uniform(-0.9, -0.3, 64) * reach])
    theta, status = robot.ik(p, branch, return_status=True)
    ok = status == 0
    if not ok.any():
        return
    s = robot.analyse(p[ok], branch)
    good = (s.condition < 1e3) & (s.leg_measure_min > 1e-3)
    if not good.any():
        return
    p, theta = p[ok][good], theta[ok][good]
    q_below, s_b = robot.fk(theta, "below", return_status=True)
    q_above, s_a = robot.fk(theta, "above", return_status=True)
    err = np.minimum(np.linalg.norm(q_below - p, axis=-1), np.linalg.norm(q_above - p, axis=-1))
    assert err.max() < 1e-10 * reach
    j = robot.jacobians(p, branch)
    jac = np.linalg.solve(j.inverse, j.direct)
    # The step: 1e-3 of the distance to a type-1 singularity, about measure^2 times the shorter
    # link, so the central difference's truncation stays ~1e-6 relative; rounding adds
    # ~eps pi / h.
    links = min(min(leg.upper_arm, leg.forearm) for leg in robot.legs)
    h = (1e-3 * links * s.leg_measure_min[good] ** 2)[:, None]
    scale = np.abs(jac).max(axis=(1, 2))[:, None]
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = 1.0
        diff = robot.ik(p + h * dp, branch) - robot.ik(p - h * dp, branch)
        fd = ((diff + np.pi) % (2 * np.pi) - np.pi) / (2 * h)  # angles: modulo 2 pi
        assert np.all(np.abs(fd - jac[:, :, k]) <= 1e-5 * scale + 1e-14 / h)


# -- joint limits at their exact boundaries ------------------------------------------------------
# A cone is "at most" its half-angle and the actuator's range is closed: a pose exactly on a limit
# is accepted and one just beyond it refused, by every route (scalar and batch inverse and direct
# kinematics, the analysis, the grid map, on every instruction set). The poses are built so that
# what each limit compares is known exactly, not read from the code under test: legs with
# axis-aligned frames (zero directions +y, +x, -x), shoulders on the platform joints, a = 1/4,
# b = 1/2; at P = (0, 1/4, -1/2) the leg along +y has theta1 = 0 and its forearm vertical, every
# step of its inverse kinematics exact (dyadic numbers). The platform axis 3 x_i + 4 z and the
# elbow axis (3, 0, -4) (arm frame) put the forearm at the angle whose cosine is 4/5, and the
# only rounding on the way is 1 / |(3/4, 0, 1)| = 1 / 1.25: the cosine the limit sees is the
# double nearest 0.8. The half-angle is the smallest double whose cosine, as the core computes it
# (read through Leg.ideal, whose zero direction is (cos phi, sin phi, 0) by the core's cosine), is
# that double. The actuator's range ends are theta1 of the unlimited robot, read back bit for bit.

_A, _B = 0.25, 0.5
_P = np.array([0.0, _A, -_B])


def _boundary_robot(tested: int) -> clavel.Delta:
    """Leg `tested` along +y (axis +x), the others along +x and -x."""
    def leg(x, axis):
        shoulder = tuple(0.25 * v for v in x)
        return Leg(shoulder, axis, x, _A, _B, shoulder)
    py, px, mx = leg((0.0, 1.0, 0.0), (1.0, 0.0, 0.0)), leg((1.0, 0.0, 0.0), (0.0, -1.0, 0.0)), \
        leg((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    return clavel.Delta.from_legs({0: [py, px, mx], 1: [px, py, mx], 2: [px, mx, py]}[tested])


def _core_cos(x: float) -> float:
    return Leg.ideal(1.0, 1.0, 1.0, 1.0, x).zero_direction[0]


def _angle_with_cosine(c: float) -> float:
    """The smallest double whose cosine, as the core computes it, is `c`."""
    x = math.acos(c)
    for _ in range(200):
        x = np.nextafter(x, -np.inf)
    for _ in range(400):
        if _core_cos(x) == c:
            assert _core_cos(np.nextafter(x, -np.inf)) > c
            return float(x)
        x = np.nextafter(x, np.inf)
    raise AssertionError(f"no double near acos({c}) has the core's cosine {c}")


def _statuses(robot: clavel.Delta, theta1: np.ndarray) -> dict[str, int]:
    """The status of P (and of its angles) by every route, the batch ones with P in every lane of
    a chunk and beyond, on every instruction set."""
    from clavel import _core
    n = _core.BATCH_CHUNK + 3
    ps, ts = np.tile(_P, (n, 1)), np.tile(theta1, (n, 1))
    out = {"jacobians (scalar ik)": int(robot.jacobians(ps[:1]).status[0]),
           "fk_chain (scalar fk)": int(robot.fk_chain(ts[:1]).status[0])}
    try:
        for path in _core.simd_paths():
            _core.set_simd(path)
            grid = robot.map_grid((0.0, 0.0, 1), (_A, _A, 1), (-_B, -_B, 1))
            batch = {"ik": robot.ik(ps, return_status=True)[1], "chain": robot.chain(ps).status,
                     "analyse": robot.analyse(ps).status, "fk": robot.fk(ts, return_status=True)[1],
                     "map_grid": np.array([next(c for c, k in grid.by_status.items() if k)])}
            for name, status in batch.items():
                assert (status == status[0]).all(), f"{name} on {path}: lanes differ"
                out[f"{name} ({path})"] = int(status[0])
    finally:
        _core.set_simd(None)
    return out


def _angles(robot: clavel.Delta, tested: int) -> np.ndarray:
    """theta1 at P, read back; the premises: the tested leg at exactly 0, FK returning P itself."""
    theta1 = robot.ik(_P)
    assert theta1[tested] == 0.0
    assert np.array_equal(robot.fk(theta1), _P)
    return theta1


def _assert_all(robot: clavel.Delta, theta1: np.ndarray, expected: int, what: str) -> None:
    got = _statuses(robot, theta1)
    wrong = {route: clavel.status.describe(s) if s else "accepted" for route, s in got.items() if s != expected}
    assert not wrong, f"{what}: expected {clavel.status.describe(expected) if expected else 'accepted'}, got {wrong}"


def _code(reason: int, leg: int) -> int:
    return int(reason) | ((leg + 1) << 4)


@pytest.mark.parametrize("tested", [0, 1, 2])
@pytest.mark.parametrize("cone", ["platform", "elbow"])
def test_a_cone_accepts_a_forearm_exactly_at_its_half_angle_and_refuses_one_beyond(tested, cone):
    base = _boundary_robot(tested)
    theta1 = _angles(base, tested)
    at = _angle_with_cosine(0.8)
    assert abs(at - math.acos(4 / 5)) < 1e-15
    reason = clavel.Reason.PLATFORM_CONE_LIMIT if cone == "platform" else clavel.Reason.ELBOW_CONE_LIMIT

    def limited(half_angle):
        cones = [None, None, None]
        cones[tested] = half_angle
        if cone == "platform":
            axes = [(0.0, 0.0, 1.0)] * 3
            axes[tested] = (0.0, 3.0, 4.0)  # 3 x_i + 4 z
            return base.with_limits(JointLimits(platform_cone=cones, platform_axis=axes))
        axes = [(0.0, 0.0, -1.0)] * 3
        axes[tested] = (3.0, 0.0, -4.0)
        return base.with_limits(JointLimits(elbow_cone=cones, elbow_axis=axes))

    _assert_all(limited(at), theta1, 0, "at the half-angle")
    _assert_all(limited(np.nextafter(at, np.inf)), theta1, 0, "inside")
    _assert_all(limited(np.nextafter(at, -np.inf)), theta1, _code(reason, tested), "one ulp beyond")
    _assert_all(limited(at - 1e-9), theta1, _code(reason, tested), "1e-9 rad beyond")


@pytest.mark.parametrize("tested", [0, 1, 2])
def test_an_actuator_range_is_closed_at_both_ends(tested):
    base = _boundary_robot(tested)
    theta1 = _angles(base, tested)
    for leg in range(3):  # every leg's range at its own angle (0, or about -0.52 rad)
        t = float(theta1[leg])

        def limited(lo, hi):
            ranges = [(-math.inf, math.inf)] * 3
            ranges[leg] = (lo, hi)
            return base.with_limits(JointLimits(actuator=ranges))

        refused = _code(clavel.Reason.ACTUATOR_LIMIT, leg)
        what = f"leg {leg + 1} at theta1 = {t!r}"
        _assert_all(limited(t, t + 1), theta1, 0, f"{what}, the lower end")
        _assert_all(limited(t - 1, t), theta1, 0, f"{what}, the upper end")
        _assert_all(limited(np.nextafter(t, np.inf), t + 1), theta1, refused, f"{what}, one ulp below")
        _assert_all(limited(t - 1, np.nextafter(t, -np.inf)), theta1, refused, f"{what}, one ulp above")
        _assert_all(limited(t + 1e-9, t + 1), theta1, refused, f"{what}, 1e-9 rad below")
        _assert_all(limited(t - 1, t - 1e-9), theta1, refused, f"{what}, 1e-9 rad above")
