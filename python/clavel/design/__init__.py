"""Design: choose the robot for the job (docs/DESIGN.md).

* :mod:`~clavel.design.problem`: the design problem file (:func:`load_problem`, :class:`Problem`);
* :mod:`~clavel.design.objectives`: the objectives and constraints as functions: the global
  conditioning index and worst condition of one robot (:func:`workspace_indices`), the
  screening of many designs over the required region (:func:`screen`, the core's batch kernel);
* :mod:`~clavel.design.optimise`: a Sobol sweep and a grid, pymoo's NSGA-II, cma's CMA-ES (seeded);
* :mod:`~clavel.design.engine`: sweeps on Dask (a LocalCluster or a scheduler), streamed to Parquet,
  resumable (:func:`~clavel.design.engine.run_sweep`);
* :mod:`~clavel.design.compare`: robots side by side (``clavel compare``).
"""

from .compare import compare, compare_robot
from .objectives import (WorkspaceIndices, global_conditioning_index, problem_limits, region_points, robot_of, screen,
                         spatial_order, workspace_indices, worst_condition)
from .problem import OBJECTIVES, VARIABLES, Problem, ProblemFileError, Region, Variable, load_problem, loads_problem

__all__ = ["compare", "compare_robot", "WorkspaceIndices", "global_conditioning_index", "problem_limits",
           "region_points", "robot_of", "screen", "spatial_order", "workspace_indices", "worst_condition", "OBJECTIVES",
           "VARIABLES", "Problem", "ProblemFileError", "Region", "Variable", "load_problem", "loads_problem"]
