"""Optimisers over a design problem's variables (docs/DESIGN.md, "Optimisers"), all seeded:

* :func:`sweep`: a scrambled Sobol sequence over the bounds (scipy's ``qmc.Sobol``), and
  :func:`grid`: the full grid (for small problems and as the ground truth);
* :func:`nsga2`: pymoo's NSGA-II for several objectives (constraints as pymoo's inequality
  ``G <= 0``: the screening violation);
* :func:`cmaes`: cma's CMA-ES for one objective, in the unit cube of the free variables with
  cma's bound handling; an infeasible design scores worse than every feasible one (its
  violation added to the worst feasible score seen, a death-penalty-with-gradient).

Every optimiser takes an ``evaluate(designs (D, 4)) -> metrics`` callable (by default
:func:`clavel.design.objectives.screen` over the problem's region points) and returns an
:class:`Evaluated`: every design it evaluated, in order, with its metrics. Objectives are
turned into minimisation by their sense (:data:`clavel.design.problem.OBJECTIVES`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from .objectives import region_points, screen
from .problem import SCREEN_OBJECTIVES, Problem

__all__ = ["Evaluated", "Evaluator", "sweep", "grid", "nsga2", "cmaes", "objective_matrix", "pareto_mask", "optimise"]

F64 = NDArray[np.float64]
Evaluate = Callable[[F64], dict[str, F64]]


@dataclass
class Evaluated:
    """Designs (D, 4) = (R, r, a, b) (m) in the order they were evaluated, and their metrics
    (each (D,))."""

    designs: F64
    metrics: dict[str, F64]

    def __len__(self) -> int:
        return len(self.designs)

    @staticmethod
    def join(parts: list["Evaluated"]) -> "Evaluated":
        if not parts:
            return Evaluated(np.empty((0, 4)), {})
        keys = parts[0].metrics.keys()
        return Evaluated(np.concatenate([p.designs for p in parts]),
                         {k: np.concatenate([p.metrics[k] for p in parts]) for k in keys})


class Evaluator:
    """The screening of a problem's designs over ``points`` (default: ``screen_points`` of the
    region grown by the problem's margin, seeded by the search seed), keeping every design
    evaluated (``history``)."""

    def __init__(self, problem: Problem, points: Optional[F64] = None) -> None:
        self.problem = problem
        self.points = (region_points(problem.region.grown(problem.margin), problem.search.screen_points,
                                     problem.search.seed)
                       if points is None else np.asarray(points, dtype=float))
        self.parts: list[Evaluated] = []

    def __call__(self, designs: F64) -> dict[str, F64]:
        d = np.asarray(designs, dtype=float).reshape(-1, 4)
        m = screen(self.problem, d, self.points)
        # The objectives computed design by design, for the designs that pass the screening.
        from .cycle import per_design_metrics
        slow = per_design_metrics(self.problem, d, m["feasible"] > 0)
        if slow:
            m.update(slow)
            # A design the screening passes but that cannot do the cycle is infeasible too.
            bad = np.zeros(len(d), dtype=bool)
            for v in slow.values():
                bad |= (m["feasible"] > 0) & ~np.isfinite(v)
            m["violation"] = np.where(bad, 1.0, m["violation"])
            m["feasible"] = np.where(bad, 0.0, m["feasible"])
        self.parts.append(Evaluated(d.copy(), m))
        return m

    @property
    def history(self) -> Evaluated:
        return Evaluated.join(self.parts)


def objective_matrix(problem: Problem, metrics: dict[str, F64]) -> F64:
    """(D, k) the objectives to minimise: each objective's metric, negated where larger is
    better; +inf where a metric is NaN (an impossible geometry)."""
    cols = []
    for name, sense in zip(problem.objectives, problem.senses()):
        if name not in metrics:
            raise InputError(f"objective {name!r} is not computed at screening; the screening objectives are "
                             f"{', '.join(SCREEN_OBJECTIVES)}")
        v = np.asarray(metrics[name], dtype=float)
        v = -v if sense == "max" else v
        cols.append(np.where(np.isfinite(v), v, np.inf))
    return np.stack(cols, -1)


def pareto_mask(F: F64) -> NDArray[np.bool_]:
    """The non-dominated rows of ``F`` (D, k) (minimisation; duplicates all kept)."""
    F = np.asarray(F, dtype=float)
    keep = np.ones(len(F), dtype=bool)
    order = np.argsort(F[:, 0], kind="stable")
    for idx in order:
        if not keep[idx]:
            continue
        dominated = np.all(F[idx] <= F, axis=1) & np.any(F[idx] < F, axis=1)
        keep &= ~dominated
    return keep


def _scale(problem: Problem, u: F64) -> F64:
    """Designs (D, 4) from points of the unit cube of the free variables (D, n_free)."""
    lo, hi, free = problem.lower, problem.upper, problem.free
    x = np.tile(lo, (len(u), 1))
    x[:, free] = lo[free] + (hi[free] - lo[free]) * u
    return x


def sweep(problem: Problem, n: int, evaluate: Evaluate, seed: int = 0) -> Evaluated:
    """``n`` designs of a scrambled Sobol sequence over the free variables' bounds (seeded),
    evaluated in one call."""
    from scipy.stats import qmc
    k = len(problem.free)
    if k == 0:
        u = np.zeros((1, 0))
    else:
        m = 1 << max(1, (n - 1).bit_length())  # Sobol points come in powers of 2: the first n of them
        u = qmc.Sobol(k, scramble=True, seed=seed).random(m)[:n]
    x = _scale(problem, u)
    return Evaluated(x, evaluate(x))


def grid(problem: Problem, per_axis: int, evaluate: Evaluate) -> Evaluated:
    """The full grid of ``per_axis`` values per free variable (bounds included)."""
    k = len(problem.free)
    axes = np.meshgrid(*[np.linspace(0.0, 1.0, per_axis)] * k, indexing="ij")
    u = np.stack([a.ravel() for a in axes], -1) if k else np.zeros((1, 0))
    x = _scale(problem, u)
    return Evaluated(x, evaluate(x))


def nsga2(problem: Problem, evaluate: Evaluate, population: int = 64, generations: int = 40,
          seed: int = 0) -> Evaluated:
    """pymoo's NSGA-II over the free variables (``population`` x ``generations``), the
    objectives of :func:`objective_matrix`, the constraint violation <= 0; seeded (pymoo's
    ``seed``). Returns every design evaluated."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.optimize import minimize

    free = problem.free
    lo, hi = problem.lower[free], problem.upper[free]
    parts: list[Evaluated] = []
    n_obj = len(problem.objectives)

    class _P(PymooProblem):  # type: ignore[misc]  # pymoo is untyped
        def __init__(self) -> None:
            super().__init__(n_var=len(free), n_obj=n_obj, n_ieq_constr=1, xl=lo, xu=hi)

        def _evaluate(self, x: F64, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
            d = np.tile(problem.lower, (len(x), 1))
            d[:, free] = x
            m = evaluate(d)
            parts.append(Evaluated(d, m))
            F = objective_matrix(problem, m)
            # pymoo needs finite values: an impossible geometry gets a large penalty.
            out["F"] = np.where(np.isfinite(F), F, 1e30)
            out["G"] = np.where(np.isfinite(m["violation"]), m["violation"], 1e30)[:, None]

    minimize(_P(), NSGA2(pop_size=population), ("n_gen", generations), seed=seed, verbose=False)
    return Evaluated.join(parts)


def cmaes(problem: Problem, evaluate: Evaluate, budget: int = 2000, seed: int = 0, sigma0: float = 0.3) -> Evaluated:
    """cma's CMA-ES on the first objective over the free variables scaled to [0, 1] (bounds
    [0, 1], start at the centre, step ``sigma0``), at most ``budget`` evaluations, seeded.
    Infeasible designs score (worst feasible score so far) + 1 + violation. Returns every design
    evaluated."""
    import cma

    if len(problem.objectives) != 1:
        raise InputError("cmaes optimises one objective; use nsga2 for several")
    free = problem.free
    k = len(free)
    if k == 0:
        x = _scale(problem, np.zeros((1, 0)))
        return Evaluated(x, evaluate(x))
    parts: list[Evaluated] = []
    worst_feasible = -math.inf
    # cma needs at least 2 dimensions; a single free variable gets a dummy second coordinate.
    dim = max(k, 2)
    es = cma.CMAEvolutionStrategy(np.full(dim, 0.5), sigma0,
                                  {"bounds": [0.0, 1.0], "seed": seed + 1, "verbose": -9, "maxfevals": budget,
                                   "tolfun": 1e-9, "tolx": 1e-7})
    used = 0
    while not es.stop() and used < budget:
        sol = np.clip(np.asarray(es.ask(), dtype=float), 0.0, 1.0)
        d = _scale(problem, sol[:, :k])
        m = evaluate(d)
        parts.append(Evaluated(d, m))
        used += len(d)
        f = objective_matrix(problem, m)[:, 0]
        feas = (m["violation"] == 0) & np.isfinite(f)
        if feas.any():
            worst_feasible = max(worst_feasible, float(f[feas].max()))
        base = worst_feasible if math.isfinite(worst_feasible) else float(np.nanmax(np.where(np.isfinite(f), f, 0.0)))
        viol = np.where(np.isfinite(m["violation"]), m["violation"], 1e6)
        score = np.where(feas, f, base + 1.0 + viol)
        es.tell(list(sol), list(score))
    return Evaluated.join(parts)


def optimise(problem: Problem, evaluate: Optional[Evaluate] = None) -> Evaluated:
    """Runs the problem's search method (``problem.search``) and returns every design
    evaluated."""
    ev = evaluate if evaluate is not None else Evaluator(problem)
    s = problem.search
    if s.method == "sweep":
        return sweep(problem, s.designs, ev, s.seed)
    if s.method == "nsga2":
        return nsga2(problem, ev, s.population, s.generations, s.seed)
    return cmaes(problem, ev, s.designs, s.seed)
