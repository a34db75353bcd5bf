"""The singularity measure mu = min(min_i |sin theta2_i sin theta3_i|, sigma_min(J_p))
(docs/CONVENTIONS.md, "The singularity measure"): against the independent model of
tests/reference.py, against a 50-digit SVD of clavel's own J_p, at the all-legs-stretched pose
the condition number misses, and in every pose within 1e-6 m of the golden table's singular rows."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

import clavel
import reference as ref

EPS = float(np.finfo(float).eps)
#: docs/CONVENTIONS.md: the measure is within 16 eps sigma_1(J_p) of its exact value as a
#: function of J_p and J_theta.
BOUND = 16
TABLE = json.loads((Path(__file__).parent / "golden" / "golden.json").read_text())


def golden_robot(name: str) -> clavel.Delta:
    g = TABLE["geometries"][name]
    return clavel.Delta(g["R"], g["r"], g["a"], g["b"], leg_angles=g["leg_angles"])


def reference_measure(robot: clavel.Delta, p: np.ndarray, knees_in: tuple[bool, bool, bool]):
    """The measure by the independent model: theta1 by the elbow-circle construction, the
    passive angles from the definitions, |sin theta2 sin theta3| per leg and numpy's SVD of the
    unit forearm vectors. Returns (measure, leg measures (N, 3), sigma_min (N,))."""
    p = np.atleast_2d(np.asarray(p, dtype=float))
    with np.errstate(invalid="ignore"):
        theta1 = np.stack([ref.ik_leg(robot, i, p, knee_in=knees_in[i]) for i in range(3)], axis=-1)
        theta2, theta3 = ref.passive_angles(robot, theta1, p)
    legs = np.abs(np.sin(theta2) * np.sin(theta3))
    jp = ref.forearm_dirs(robot, theta1, p)
    ok = np.isfinite(jp).all(axis=(-2, -1))
    sigma = np.full(len(p), np.nan)
    sigma[ok] = np.linalg.svd(jp[ok], compute_uv=False)[:, -1]
    return np.minimum(legs.min(axis=-1), sigma), legs, sigma


def test_the_threshold_is_the_cores_and_documented():
    assert clavel.MEASURE_MIN == clavel.robot.MEASURE_MIN == clavel._core.MEASURE_MIN == 0.05
    text = (Path(__file__).parents[1] / "docs" / "CONVENTIONS.md").read_text()
    assert "MEASURE_MIN" in text and "0.05" in text


@pytest.mark.parametrize("branch", ["out", "in"])
def test_the_measure_equals_the_independent_model(robot, sample_poses, branch):
    s = sample_poses(robot, 3000, seed=11)
    a = robot.analyse(s.p, branch)
    ok = a.status == 0
    assert ok.mean() > 0.99
    mu, legs, sigma = reference_measure(robot, s.p, (branch == "in",) * 3)
    # The reference's arccos loses digits near a stretched or folded leg (an error of
    # eps / sin theta2 in theta2): compare where its legs are not within 1e-4 of singular.
    clear = ok & (legs.min(axis=-1) > 1e-4)
    assert clear.mean() > 0.9
    assert np.max(np.abs(a.measure[clear] - mu[clear])) < 1e-10
    assert np.all((a.measure[ok] >= 0) & (a.measure[ok] <= 1))
    # Both terms occur, so both are checked.
    direct = clear & (sigma < legs.min(axis=-1))
    assert direct.any() and (clear & ~direct).any()


def measure_50_digits(jp: np.ndarray, d: np.ndarray, a: float) -> float:
    """min(|d_i| / a, sigma_min(J_p)) at 50 digits from the same doubles."""
    mpmath = pytest.importorskip("mpmath")
    with mpmath.workdps(50):
        m = mpmath.matrix([[mpmath.mpf(float(jp[i, k])) for k in range(3)] for i in range(3)])
        sigma = min(mpmath.svd_r(m, compute_uv=False))
        legs = [abs(mpmath.mpf(float(x))) / mpmath.mpf(a) for x in d]
        return float(min(min(legs), sigma, mpmath.mpf(1)))


def test_the_measure_is_within_its_bound_of_a_50_digit_svd():
    # Random poses, and poses near the nearly parallel forearms of tests/test_jacobians.py (J_p
    # of rank nearly one, sigma_2 and sigma_3 small and often nearly equal), where the direct
    # term is the measure. The error is absolute, in units of eps sigma_1(J_p).
    rng = np.random.default_rng(21)
    checked = direct = 0
    worst = 0.0
    for _ in range(12):
        R, r, b = rng.uniform(0.05, 1.5, 3)
        a = abs(R - r) * rng.uniform(1.001, 3) + 0.01
        robot = clavel.Delta(R, r, a, b)
        q = np.array([0.0, 0.0, math.sqrt(a * a - (R - r) ** 2) * rng.choice([-1, 1])])
        w = rng.normal(size=(12, 3))
        w /= np.linalg.norm(w, axis=1)[:, None]
        near = q + b * w + b * 10.0 ** -rng.uniform(2, 9, (12, 1)) * rng.normal(size=(12, 3))
        anywhere = rng.uniform([-1.5, -1.5, -2.5], [1.5, 1.5, 0.5], (12, 3)) * (a + b)
        p = np.concatenate([near, anywhere])
        for branch in (0, 3, 7):
            jac = robot.jacobians(p, branch)
            mu = robot.analyse(p, branch).measure
            for i in np.flatnonzero(np.asarray(jac.status) == 0):
                jp = np.asarray(jac.direct)[i]
                d = np.diag(np.asarray(jac.inverse)[i])
                exact = measure_50_digits(jp, d, a)
                s1 = np.linalg.svd(jp, compute_uv=False)[0]
                err = abs(mu[i] - exact) / (EPS * s1)
                worst = max(worst, err)
                assert err <= BOUND, f"{mu[i]!r} vs {exact!r}: {err:.3g} eps sigma_1"
                checked += 1
                direct += bool(exact < np.min(np.abs(d)) / a)
    assert checked > 300 and direct > 50, (checked, direct)
    assert worst > 0.0


def test_the_all_legs_stretched_pose_is_near_a_singularity(default_robot):
    # The pose: 0.02 mm from every leg stretched, where cond(J) = cond(J_p) stays below
    # 10 (J_theta = eps I). Its leg measure by the law of cosines in the leg plane (theta3 =
    # pi/2 on the axis): d^2 = a^2 + b^2 + 2 a b cos theta2 with d^2 = (R - r)^2 + z^2.
    R, r, a, b = 0.2, 0.05, 0.3, 0.8
    z_s = -math.sqrt((a + b) ** 2 - (R - r) ** 2)
    z = -1.0897
    assert 1.5e-5 < z - z_s < 3e-5
    s = default_robot.singularity([0.0, 0.0, z])
    assert s.kind == "none" and s.platform_to_joint_condition < 10
    cos2 = ((R - r) ** 2 + z * z - a * a - b * b) / (2 * a * b)
    assert s.measure == pytest.approx(math.sqrt(1 - cos2 * cos2), abs=1e-9)
    assert s.measure < clavel.MEASURE_MIN
    assert s.measure_term == "leg 1"  # all three legs tie; a tie names the first
    assert "near a singularity" in s.summary() and "singularity measure = 0.015 (leg 1)" in s.summary()
    a_ = default_robot.analyse([0.0, 0.0, z])
    assert a_.near_singular and a_.measure == s.measure


def test_the_measure_names_the_direct_term_at_a_type_2_singularity():
    row = next(c for c in TABLE["singular"] if c["id"] == "sing-type2-generic")
    robot = golden_robot(row["geometry"])
    knees = tuple("in" if k == "in" else "out" for k in row["branch"])
    s = robot.singularity(row["p"], branch=knees)
    assert s.kind == "direct" and s.measure < 1e-12 and s.measure_term == "direct"
    assert float(np.min(s.leg_measure)) > clavel.MEASURE_MIN


def _ball(rng: np.random.Generator, centre: np.ndarray, radius: float, n: int) -> np.ndarray:
    """n points uniform in the ball, n on its sphere, 201 on its vertical diameter (the only
    reachable ones around a pose like sing-combined-flat, where every leg is folded flat: moving
    off the z axis brings some leg closer than b - a), +-radius along each axis, the centre."""
    d = rng.normal(size=(2 * n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    scale = np.concatenate([radius * rng.uniform(0, 1, n) ** (1 / 3), np.full(n, radius)])
    vertical = np.outer(np.linspace(-radius, radius, 201), [0.0, 0.0, 1.0])
    axes = np.concatenate([np.eye(3), -np.eye(3)]) * radius
    return np.concatenate([centre + d * scale[:, None], centre + vertical, centre + axes, centre[None]])


@pytest.mark.parametrize("row", TABLE["singular"], ids=lambda c: c["id"])
def test_every_pose_within_1e_6_m_of_a_golden_singular_row_is_near_a_singularity(row):
    robot = golden_robot(row["geometry"])
    centre = np.array(row["p"], dtype=float)
    p = _ball(np.random.default_rng(31), centre, 1e-6, 1500)
    # A leg the table leaves open (null: both knees coincide at the row) takes both knees.
    options = [("out", "in") if k is None else (k,) for k in row["branch"]]
    reached = 0
    for knees in itertools.product(*options):
        a = robot.analyse(p, knees)
        ok = a.status == 0
        reached += int(ok.sum())
        assert np.all(a.measure[ok] < clavel.MEASURE_MIN), (knees, float(np.max(a.measure[ok])))
        # The independent model agrees that these poses are near a singularity.
        mu, _, _ = reference_measure(robot, p[ok], tuple(k == "in" for k in knees))
        good = np.isfinite(mu)
        assert good.mean() > 0.99
        assert np.all(mu[good] < clavel.MEASURE_MIN), float(np.max(mu[good]))
    # Type-1 rows lie on the workspace's boundary: about half of the ball is out of reach, and
    # all but the vertical diameter around the folded-flat pose of sing-combined-flat.
    branches = math.prod(len(o) for o in options)
    if row["id"] == "sing-combined-flat":
        assert reached >= 150 * branches
    else:
        assert reached >= 0.3 * len(p) * branches


@pytest.mark.parametrize("case", TABLE["cases"], ids=lambda c: c["id"])
def test_the_measure_of_the_golden_regular_cases_is_the_tables(case):
    # The other side of the flag: at the table's regular poses (built at least 3 % of a + b
    # inside the workspace) the measure is min(|J_theta_ii| / a, sigma_min(J_p)) of the table's
    # own 50-digit numbers, and so above the threshold exactly where those are.
    robot = golden_robot(case["geometry"])
    a = TABLE["geometries"][case["geometry"]]["a"]
    for b in case["branches"]:
        expected = min(min(abs(x) / a for x in b["Jtheta_diag"]), b["Jp_sigma_min"])
        got = robot.analyse(case["p"], b["branch"])
        assert float(got.measure) == pytest.approx(expected, abs=1e-12)
        assert bool(got.near_singular) == (expected < clavel.MEASURE_MIN)
