"""The tolerance analysis counts its work before allocating it: a grid of more than MAX_GRID_N
nodes per axis, more than MAX_POINTS points, a Monte Carlo of more than its bounds are
InputErrors (``clavel tolerance --grid 100000`` asked for 7 PiB, ``--monte-carlo 100000000`` for
498 GiB: exit 3)."""

from __future__ import annotations

import numpy as np
import pytest

from clavel.calibration.fit import MAX_GRID_N, candidate_positions
from clavel.calibration.tolerance import (MAX_MONTE_CARLO_ERRORS, MAX_MONTE_CARLO_SAMPLES, MAX_POINTS, monte_carlo,
                                          tolerance_analysis)
from clavel.cli import main
from clavel.errors import InputError

TOLS = {"upper_arm": 0.1e-3, "forearm": 0.2e-3}


@pytest.mark.parametrize("n", [MAX_GRID_N + 1, 100_000, 1, 2.5, True])
def test_a_grid_out_of_range_is_an_input_error(nominal, n):
    with pytest.raises(InputError, match=f"an integer 2..{MAX_GRID_N}"):
        candidate_positions(nominal, n=n)
    with pytest.raises(InputError, match="MAX_GRID_N"):
        tolerance_analysis(nominal, TOLS, n=n)


def test_more_points_than_the_limit_is_an_input_error(nominal):
    # The count is checked before the points are solved (a view: no copy of the big array).
    pts = np.broadcast_to(np.array([0.0, 0.0, -0.8]), (MAX_POINTS + 1, 3))
    with pytest.raises(InputError, match=f"{MAX_POINTS + 1} points: at most {MAX_POINTS:,}"):
        tolerance_analysis(nominal, TOLS, pts)


@pytest.mark.parametrize("samples, n_points", [(MAX_MONTE_CARLO_SAMPLES + 1, 1), (MAX_MONTE_CARLO_ERRORS // 10 + 1, 10),
                                               (10**12, 223), (0, 1), (-5, 1)])
def test_a_monte_carlo_over_its_bounds_is_an_input_error(nominal, samples, n_points):
    pts = np.tile([0.0, 0.0, -0.8], (n_points, 1))
    with pytest.raises(InputError, match="samples must be|robots at"):
        monte_carlo(nominal, TOLS, pts, samples)


def test_a_monte_carlo_within_its_bounds_runs(nominal):
    pts = np.array([[0.0, 0.0, -0.8], [0.05, 0.0, -0.8]])
    mc = monte_carlo(nominal, TOLS, pts, 20, seed=1)
    assert mc.errors.shape == (20, 2, 3) and np.isfinite(mc.errors).all()


@pytest.mark.parametrize("args", [["--grid", "100000"], ["--monte-carlo", "100000000"]])
def test_the_command_line_says_so_with_exit_2(tmp_path, capsys, args):
    f = tmp_path / "tol.toml"
    f.write_text('units = { length = "mm", angle = "deg" }\n[tolerances]\nupper_arm = 0.05\n')
    assert main(["tolerance", "--tolerances", str(f), "--grid", "5", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("clavel: error: ") and ("MAX_GRID_N" in err or "at most 100,000 robots" in err)


@pytest.mark.parametrize("seed", [-1, 1.5, True])
def test_a_seed_not_a_natural_number_is_an_input_error(nominal, seed):
    with pytest.raises(InputError, match="seed must be an integer >= 0"):  # numpy's ValueError, exit 3, before
        monte_carlo(nominal, TOLS, np.array([[0.0, 0.0, -0.8]]), 2, seed=seed)
