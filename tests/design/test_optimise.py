"""The optimisers against the ground truth of an exhaustive grid, on a 2-variable problem
(R - r and a / b vary: R and a free, r and b fixed): the grid of 100 x 100 = 1e4 designs gives
the true optimum and Pareto front; CMA-ES's and the Sobol sweep's best are within 1 % of the
optimum, NSGA-II's front covers >= 99 % of the true front's hypervolume (pymoo's HV)."""

from __future__ import annotations

import numpy as np
import pytest

from clavel.design import Problem, Region, Variable
from clavel.design.optimise import Evaluator, cmaes, grid, nsga2, objective_matrix, pareto_mask, sweep
from clavel.design.problem import Search

pytest.importorskip("pymoo")
pytest.importorskip("cma")

REGION = Region("cylinder", -0.9, -0.7, radius=0.35)
VARIABLES = (Variable("base_radius", 0.08, 0.40), Variable("platform_radius", 0.05, 0.05),
             Variable("upper_arm", 0.15, 0.60), Variable("forearm", 0.8, 0.8))


def _problem(objectives: tuple[str, ...]) -> Problem:
    return Problem(name="ground truth", region=REGION, variables=VARIABLES, objectives=objectives, condition_max=4.0,
                   search=Search(screen_points=256, seed=0))


@pytest.fixture(scope="module")
def truth() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The exhaustive grid's (points, feasible objective matrix (gci, footprint), its front)."""
    p = _problem(("gci", "footprint"))
    ev = Evaluator(p)
    g = grid(p, 100, ev)
    assert len(g) == 10_000
    feas = g.metrics["feasible"] > 0
    assert 0.2 < feas.mean() < 0.9  # the constraints bite
    F = objective_matrix(p, g.metrics)[feas]
    return ev.points, F, F[pareto_mask(F)]


def _best_gci(ev: Evaluator) -> float:
    h = ev.history
    feas = h.metrics["feasible"] > 0
    return float(h.metrics["gci"][feas].max())


def test_the_optimum_is_inside_the_bounds(truth: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    """Not a corner of the box: the constraint (the region reachable and well conditioned)
    decides it, so the check below is not about bounds."""
    p = _problem(("gci",))
    ev = Evaluator(p, truth[0])
    g = grid(p, 100, ev)
    k = int(np.argmax(np.where(g.metrics["feasible"] > 0, g.metrics["gci"], -np.inf)))
    x = g.designs[k]
    assert 0.08 < x[0] < 0.40 or 0.15 < x[2] < 0.60


def test_cmaes_finds_the_optimum(truth: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    best = -float(truth[1][:, 0].min())
    p = _problem(("gci",))
    ev = Evaluator(p, truth[0])
    cmaes(p, ev, budget=600, seed=0)
    assert _best_gci(ev) >= 0.99 * best
    assert len(ev.history) <= 600 + 20


def test_sobol_sweep_finds_the_optimum(truth: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    best = -float(truth[1][:, 0].min())
    p = _problem(("gci",))
    ev = Evaluator(p, truth[0])
    sweep(p, 2048, ev, seed=0)
    assert _best_gci(ev) >= 0.99 * best


def test_nsga2_covers_the_true_front(truth: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    from pymoo.indicators.hv import HV
    front = truth[2]
    p = _problem(("gci", "footprint"))
    ev = Evaluator(p, truth[0])
    nsga2(p, ev, population=40, generations=40, seed=0)
    h = ev.history
    F = objective_matrix(p, h.metrics)[h.metrics["feasible"] > 0]
    mine = F[pareto_mask(F)]
    ideal, nadir = front.min(0), front.max(0)
    hv = HV(ref_point=np.full(2, 1.1))  # objectives scaled by the true front's ideal and nadir points

    def scaled(X: np.ndarray) -> np.ndarray:
        return (X - ideal) / (nadir - ideal)

    assert hv(scaled(mine)) >= 0.99 * hv(scaled(front))


def test_optimisers_are_reproducible(truth: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    p = _problem(("gci", "footprint"))
    runs = []
    for _ in range(2):
        ev = Evaluator(p, truth[0])
        nsga2(p, ev, population=16, generations=5, seed=3)
        runs.append(ev.history.designs)
    np.testing.assert_array_equal(runs[0], runs[1])
    q = _problem(("gci",))
    c = [cmaes(q, Evaluator(q, truth[0]), budget=100, seed=4).designs for _ in range(2)]
    np.testing.assert_array_equal(c[0], c[1])
