"""The global conditioning index and the screening kernel against independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest

import clavel
from clavel.design import Problem, Region, Variable, region_points, screen, spatial_order, workspace_indices
from clavel.design.objectives import _workspace_nodes, workspace_offsets
from clavel.legs import JointLimits

from design_reference import numpy_condition, numpy_theta1

DIMS = (0.2, 0.05, 0.3, 0.8)


def test_gci_matches_an_independent_numpy_grid() -> None:
    """The GCI on the same nodes (one grid of cell centres) from the numpy IK, finite
    differences and numpy's SVD: the reachable nodes agree but for those within ~1e-9 m of the
    boundary, and the means agree to 1e-5 (the finite differences' error)."""
    robot = clavel.Delta(*DIMS)
    ix = workspace_indices(robot, cells=40, shifts=1, seed=0)
    p = np.concatenate([_workspace_nodes(robot, 40, off)[0] for off in workspace_offsets(1, 0)])
    t = numpy_theta1(p, *DIMS)
    reach = np.isfinite(t).all(axis=-1)
    assert abs(int(reach.sum()) - ix.nodes) <= 2
    cond = numpy_condition(p[reach], *DIMS)
    inv = np.where(np.isfinite(cond), 1.0 / cond, 0.0)
    assert ix.gci == pytest.approx(float(inv.mean()), rel=1e-5)
    assert 0.05 < ix.gci < 0.6


def test_gci_matches_a_monte_carlo_estimate() -> None:
    """A Monte-Carlo estimate from random points of the bounding box (independent of the grid):
    within 4 standard errors (the shifted grids are unbiased; their own spread is smaller)."""
    robot = clavel.Delta(*DIMS)
    ix = workspace_indices(robot, cells=64)
    lo, hi = clavel.analysis.bounding_box(robot)
    rng = np.random.default_rng(12345)
    p = lo + (hi - lo) * rng.random((200_000, 3))
    t = numpy_theta1(p, *DIMS)
    reach = np.isfinite(t).all(axis=-1)
    cond = numpy_condition(p[reach], *DIMS)
    inv = np.where(np.isfinite(cond), 1.0 / cond, 0.0)
    se = inv.std(ddof=1) / math.sqrt(len(inv))
    assert abs(ix.gci - inv.mean()) < 4 * se


def test_gci_within_joint_limits() -> None:
    """With an actuator range the GCI is over the nodes whose theta1 are all in range."""
    lim = JointLimits(actuator=(-1.4, 0.4))
    robot = clavel.Delta(*DIMS, limits=lim)
    ix = workspace_indices(robot, cells=32, shifts=1)
    p = np.concatenate([_workspace_nodes(robot, 32, off)[0] for off in workspace_offsets(1, 0)])
    t = numpy_theta1(p, *DIMS)
    with np.errstate(invalid="ignore"):
        ok = ((t >= -1.4) & (t <= 0.4)).all(axis=-1)
    assert abs(int(ok.sum()) - ix.nodes) <= 2
    assert 0 < ix.nodes < 0.9 * workspace_indices(clavel.Delta(*DIMS), cells=32, shifts=1).nodes
    cond = numpy_condition(p[ok], *DIMS)
    assert ix.gci == pytest.approx(float(np.mean(np.where(np.isfinite(cond), 1 / cond, 0.0))), rel=1e-5)


def _problem(**kw: object) -> Problem:
    region = Region("cylinder", -0.75, -0.65, radius=0.15)
    v = tuple(Variable(n, 0.01, 1.0) for n in ("base_radius", "platform_radius", "upper_arm", "forearm"))
    return Problem(name="t", region=region, variables=v, objectives=("gci",), **kw)  # type: ignore[arg-type]


def test_screen_equals_the_per_robot_analysis() -> None:
    """Each design's screening metrics are the reduction of Delta.analyse over the same points
    (the same counts; the values within the lean kernel's stated tolerance),
    for designs that reach all, part or none of the region, and an impossible one."""
    prob = _problem(actuator=(-1.0, 1.5))
    pts = region_points(prob.region, 500, seed=1)
    designs = np.array([[0.2, 0.05, 0.3, 0.8], [0.1, 0.03, 0.2, 0.55], [0.25, 0.05, 0.35, 0.9],
                        [0.2, 0.05, 0.1, 0.2], [0.2, 0.05, -0.3, 0.8]])
    s = screen(prob, designs, pts)
    for k, d in enumerate(designs[:4]):
        robot = clavel.Delta(*d, limits=JointLimits(actuator=(-1.0, 1.5)))
        a = robot.analyse(pts)
        ok = a.status == 0
        assert s["reach_fraction"][k] == ok.mean()
        if ok.any():
            # The lean kernel's stated agreement with the full analysis (docs/DESIGN.md, "The
            # screening kernel"): 1/kappa within 1e-9, kappa and the measure within 1e-6 relative.
            assert s["gci"][k] == pytest.approx(np.mean(1 / a.condition[ok]), rel=1e-9)
            assert s["worst_condition"][k] == pytest.approx(a.condition[ok].max(), rel=1e-6)
            assert s["measure_min"][k] == pytest.approx(a.measure[ok].min(), rel=1e-6)
            assert s["usable_fraction"][k] == np.mean(ok & (a.condition <= 5.0))
        else:
            assert math.isnan(s["gci"][k])
        feasible = ok.all() and (a.condition <= 5.0).all() and (a.measure >= 0.05).all()
        assert bool(s["feasible"][k]) == feasible
    assert 0 < s["reach_fraction"][1] < 1 and s["reach_fraction"][3] == 0
    assert s["geometry_ok"][4] == 0 and math.isnan(s["gci"][4]) and s["violation"][4] == math.inf
    assert s["size"][0] == pytest.approx(1.1) and s["footprint"][0] == pytest.approx(0.5)


def test_screen_is_independent_of_threads_and_batching() -> None:
    prob = _problem()
    pts = region_points(prob.region, 300, seed=2)
    rng = np.random.default_rng(3)
    d = np.column_stack([rng.uniform(0.1, 0.3, 200), rng.uniform(0.02, 0.08, 200), rng.uniform(0.2, 0.4, 200),
                         rng.uniform(0.5, 1.0, 200)])
    try:
        clavel.set_num_threads(1)
        one = screen(prob, d, pts)
        clavel.set_num_threads(2)
        two = screen(prob, d, pts)
        part = screen(prob, d[77:78], pts)
    finally:
        clavel.set_num_threads(None)
    for k in one:
        np.testing.assert_array_equal(one[k], two[k])
        np.testing.assert_array_equal(one[k][77:78], part[k])


def test_spatial_order_groups_neighbours_and_leaves_the_screen_alone() -> None:
    """spatial_order is a permutation whose runs of 64 points (the kernel's chunks) are compact
    (their bounding boxes under a tenth of those of runs in random order), and the screen's
    counts and extrema do not depend on the points' order (the sums to rounding), in both
    precisions, over designs that reach none, part or all of the region."""
    prob = _problem()
    rng = np.random.default_rng(11)
    q = rng.uniform(-1.0, 1.0, (4096, 3)) * [0.3, 0.3, 0.4] + [0.0, 0.0, -0.8]
    order = spatial_order(q)
    np.testing.assert_array_equal(np.sort(order), np.arange(len(q)))

    def mean_box(p: np.ndarray) -> float:
        runs = p[: len(p) // 64 * 64].reshape(-1, 64, 3)
        return float(np.mean(np.prod(np.ptp(runs, axis=1), axis=1)))

    assert mean_box(q[order]) < 0.1 * mean_box(q)
    assert len(spatial_order(np.zeros((0, 3)))) == 0
    with pytest.raises(clavel.InputError, match="point 3 is not finite"):
        spatial_order(np.vstack([q[:3], [[0.0, np.nan, 0.0]]]))
    pts = region_points(prob.region, 1000, seed=4)
    np.testing.assert_array_equal(spatial_order(pts), np.arange(len(pts)))
    d = np.column_stack([rng.uniform(0.1, 0.3, 300), rng.uniform(0.02, 0.08, 300), rng.uniform(0.2, 0.4, 300),
                         rng.uniform(0.5, 1.0, 300)])
    shuffled = pts[rng.permutation(len(pts))]
    for precision in ("double", "single"):
        a, b = screen(prob, d, pts, precision=precision), screen(prob, d, shuffled, precision=precision)
        reach = a["reach_fraction"][np.isfinite(a["reach_fraction"])]
        assert (reach == 0).any() and ((reach > 0) & (reach < 1)).any() and (reach == 1).any()
        for k in ("geometry_ok", "reach_fraction", "usable_fraction", "clear_fraction", "worst_condition",
                  "measure_min", "feasible"):
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{precision} {k}")
        np.testing.assert_allclose(a["gci"], b["gci"], rtol=1e-6 if precision == "single" else 1e-12)


def test_region_points_fill_the_region_uniformly() -> None:
    reg = Region("cylinder", -0.75, -0.65, radius=0.15)
    p = region_points(reg, 4096, seed=0)
    assert reg.contains(p, 1e-12).all()
    r2 = (np.hypot(p[:, 0], p[:, 1]) / 0.15) ** 2  # uniform in [0, 1] for a uniform disc
    assert abs(np.mean(r2) - 0.5) < 0.01 and abs(np.mean((p[:, 2] + 0.7) / 0.1)) < 0.01
    box = Region("box", -0.5, -0.4, half_widths=(0.1, 0.05))
    q = region_points(box, 1024, seed=0)
    assert box.contains(q, 1e-12).all() and np.isclose(np.abs(q[:, 0]).max(), 0.1)
