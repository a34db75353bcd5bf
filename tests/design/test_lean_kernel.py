"""The lean screening kernel (design::screen_lean) against the full analysis per point
(design::screen over batch::analyse), through the binding: each point screened alone, for many
designs of the pick-and-place job (docs/DESIGN.md, "The screening kernel")."""

from __future__ import annotations

import pathlib

import numpy as np

from clavel import DEFAULT_TOLERANCE, _core
from clavel.robot import branch_index
from clavel.design import load_problem, region_points
from clavel.design.objectives import problem_limits
from clavel.design.problem import Problem

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _screen(problem: Problem, designs: np.ndarray, point: np.ndarray, full: bool) -> _core.ScreenDict:
    limits = problem_limits(problem)
    return _core.design_screen(np.ascontiguousarray(designs).ravel(), np.ascontiguousarray(point, dtype=float),
                               list(problem.leg_angles), None if limits is None else limits._core,
                               branch_index("out"), DEFAULT_TOLERANCE, problem.condition_max, problem.measure_min,
                               full=full)


def test_lean_kernel_equals_the_full_analysis_point_by_point() -> None:
    problem = load_problem(ROOT / "examples" / "design-pick-place.toml")
    rng = np.random.default_rng(20)
    designs = problem.lower + (problem.upper - problem.lower) * rng.random((64, 4))
    # The region's points and points well outside it (unreachable ones too).
    pts = np.vstack([region_points(problem.region, 150, seed=3),
                     rng.uniform([-0.6, -0.6, -1.4], [0.6, 0.6, -0.1], (150, 3)), [[0.0, 0.0, -0.7]]])
    reached = 0
    for p in pts:  # one point per call
        lean, full = _screen(problem, designs, p, False), _screen(problem, designs, p, True)
        np.testing.assert_array_equal(lean["geometry_ok"], full["geometry_ok"])
        np.testing.assert_array_equal(lean["reachable"], full["reachable"])
        ok = full["reachable"] == 1
        reached += int(ok.sum())
        np.testing.assert_array_equal(lean["usable"], full["usable"])
        np.testing.assert_array_equal(lean["clear"], full["clear"])
        np.testing.assert_allclose(lean["gci"][ok], full["gci"][ok], rtol=1e-9)
        np.testing.assert_allclose(lean["condition_worst"][ok], full["condition_worst"][ok], rtol=1e-6)
        np.testing.assert_allclose(lean["measure_min"][ok], full["measure_min"][ok], rtol=1e-6)
    assert reached > 2000


def test_lean_kernel_reduces_many_points_as_the_full_one() -> None:
    problem = load_problem(ROOT / "examples" / "design-pick-place.toml")
    rng = np.random.default_rng(21)
    designs = problem.lower + (problem.upper - problem.lower) * rng.random((200, 4))
    pts = region_points(problem.region, 1000, seed=0)
    lean = _screen(problem, designs, pts.ravel(), False)
    full = _screen(problem, designs, pts.ravel(), True)
    for key in ("geometry_ok", "reachable", "usable", "clear"):
        np.testing.assert_array_equal(lean[key], full[key])
    assert 0 < np.count_nonzero(full["reachable"] == 1000) < 200
    np.testing.assert_allclose(lean["gci"], full["gci"], rtol=1e-9, equal_nan=True)
    ok = full["reachable"] > 0
    np.testing.assert_allclose(lean["condition_worst"][ok], full["condition_worst"][ok], rtol=1e-6)
    np.testing.assert_allclose(lean["measure_min"][ok], full["measure_min"][ok], rtol=1e-6)
