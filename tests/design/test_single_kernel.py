"""The single-precision screening kernel (design::screen_lean_single, ``[search]
screen_precision = "single"``) against the double one (design::screen_lean), through the
binding, on the instruction set the machine runs (fused multiply-adds on AVX2 and AVX-512):
the same counts, kappa, 1/kappa and the measure within the bound docs/DESIGN.md states
(1e-3 + 2e-6 kappa relative); the option in the problem file."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import clavel
from clavel.design import load_problem, loads_problem, region_points, screen
from clavel.design.problem import ProblemFileError
from clavel.errors import InputError

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("job", ["design-pick-place.toml", "design-printer.toml"])
def test_single_precision_screen_equals_double_within_its_bound(job: str) -> None:
    problem = load_problem(ROOT / "examples" / job)
    rng = np.random.default_rng(4)
    designs = problem.lower + (problem.upper - problem.lower) * rng.random((400, 4))
    pts = region_points(problem.region, 1000, seed=2)
    double = screen(problem, designs, pts, precision="double")
    single = screen(problem, designs, pts, precision="single")
    for key in ("geometry_ok", "reach_fraction", "usable_fraction", "clear_fraction", "feasible"):
        np.testing.assert_array_equal(single[key], double[key], err_msg=key)
    ok = np.isfinite(double["worst_condition"])
    assert ok.sum() > 50 and (double["reach_fraction"][ok] > 0).all()
    kappa = double["worst_condition"][ok]
    bound = 1e-3 + 2e-6 * kappa
    near = kappa <= 1e4
    assert near.sum() > 50
    for key in ("worst_condition", "measure_min"):
        rel = np.abs(single[key][ok] - double[key][ok]) / np.abs(double[key][ok])
        assert (rel[near] <= bound[near]).all(), (key, rel.max())
    # The region's conditioning index: a mean of 1/kappa, each within its bound.
    rel = np.abs(single["gci"][ok] - double["gci"][ok]) / double["gci"][ok]
    assert (rel <= 1e-3 + 2e-6 * kappa).all(), rel.max()
    # Not the same numbers: single precision did compute them.
    assert not np.array_equal(single["gci"][ok], double["gci"][ok])


def test_single_precision_results_do_not_depend_on_threads() -> None:
    problem = load_problem(ROOT / "examples" / "design-pick-place.toml")
    rng = np.random.default_rng(5)
    designs = problem.lower + (problem.upper - problem.lower) * rng.random((300, 4))
    pts = region_points(problem.region, 500, seed=1)
    try:
        clavel.set_num_threads(1)
        one = screen(problem, designs, pts, precision="single")
        clavel.set_num_threads(None)
        many = screen(problem, designs, pts, precision="single")
    finally:
        clavel.set_num_threads(None)
    for key, v in one.items():
        np.testing.assert_array_equal(v, many[key], err_msg=key)


def test_the_problem_file_names_the_screening_precision() -> None:
    text = (ROOT / "examples" / "design-pick-place.toml").read_text()
    assert load_problem(ROOT / "examples" / "design-pick-place.toml").search.screen_precision == "double"
    single = loads_problem(text.replace("[search]", '[search]\nscreen_precision = "single"'))
    assert single.search.screen_precision == "single"
    with pytest.raises(ProblemFileError, match="screen_precision"):
        loads_problem(text.replace("[search]", '[search]\nscreen_precision = "half"'))
    with pytest.raises(InputError, match="precision"):
        screen(single, single.lower[None, :], np.zeros((1, 3)), precision="quad")
