"""The Dask engine: a small job on a LocalCluster of 2 workers gives the same designs as on 1
(seeded), results stream to Parquet, an interrupted run resumes, another job is refused, and a
script without a __main__ guard runs."""

from __future__ import annotations

import dataclasses
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from clavel.design import load_problem
from clavel.design.engine import JobMismatchError, read_results, run_sweep, same_results, sweep_designs
from clavel.design.objectives import region_points, screen

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "design-pick-place.toml"


@pytest.fixture(scope="module")
def problem():  # type: ignore[no-untyped-def]
    return load_problem(SPEC)


def test_one_and_two_workers_give_the_same_designs(problem, tmp_path: pathlib.Path) -> None:  # type: ignore[no-untyped-def]
    seen: list[tuple[int, int]] = []
    one = run_sweep(problem, tmp_path / "one", designs=600, seed=11, workers=1, designs_per_task=100)
    two = run_sweep(problem, tmp_path / "two", designs=600, seed=11, workers=2, designs_per_task=100,
                    progress=lambda d, n: seen.append((d, n)))
    a, b = read_results(one), read_results(two)
    assert a.num_rows == 600 and same_results(a, b)
    assert len(list(two.glob("part-*.parquet"))) == 6
    assert seen[0] == (0, 600) and seen[-1] == (600, 600) and len(seen) == 7
    # Every design's parameters and metrics, as the in-process screening computes them.
    x = sweep_designs(problem, 600, 11)
    m = screen(problem, x, region_points(problem.region.grown(problem.margin), problem.search.screen_points,
                                         problem.search.seed))
    np.testing.assert_array_equal(a.column("design_id").to_numpy(), np.arange(600))
    np.testing.assert_array_equal(a.column("forearm").to_numpy(), x[:, 3])
    for k in ("gci", "worst_condition", "reach_fraction", "feasible", "violation"):
        np.testing.assert_array_equal(a.column(k).to_numpy(), m[k])


def test_resume_skips_what_is_done(problem, tmp_path: pathlib.Path) -> None:  # type: ignore[no-untyped-def]
    out = run_sweep(problem, tmp_path / "r", designs=300, seed=2, workers=1, designs_per_task=100)
    full = read_results(out)
    (out / "part-000001.parquet").unlink()  # as if the run had been interrupted before task 1 was written
    kept = (out / "part-000000.parquet").stat().st_mtime_ns
    seen: list[tuple[int, int]] = []
    run_sweep(problem, out, designs=300, seed=2, workers=1, designs_per_task=100,
              progress=lambda d, n: seen.append((d, n)))
    assert seen[0] == (200, 300) and seen[-1] == (300, 300)
    assert (out / "part-000000.parquet").stat().st_mtime_ns == kept
    assert same_results(read_results(out), full)
    with pytest.raises(JobMismatchError, match="seed"):
        run_sweep(problem, out, designs=300, seed=3, workers=1, designs_per_task=100)
    # The other screening precision is another job; a manifest from before the option is double.
    single = dataclasses.replace(problem, search=dataclasses.replace(problem.search, screen_precision="single"))
    with pytest.raises(JobMismatchError, match="screen_precision"):
        run_sweep(single, out, designs=300, seed=2, workers=1, designs_per_task=100)
    manifest = json.loads((out / "job.json").read_text())
    del manifest["screen_precision"]
    (out / "job.json").write_text(json.dumps(manifest))
    run_sweep(problem, out, designs=300, seed=2, workers=1, designs_per_task=100)
    assert same_results(read_results(out), full)


def test_a_script_without_main_guard_runs(tmp_path: pathlib.Path) -> None:
    script = tmp_path / "job.py"
    script.write_text(
        "from clavel.design import load_problem\n"
        "from clavel.design.engine import run_sweep, read_results\n"
        f"p = load_problem({str(SPEC)!r})\n"
        f"out = run_sweep(p, {str(tmp_path / 'g')!r}, designs=64, workers=2, designs_per_task=32)\n"
        "print('rows', read_results(out).num_rows)\n")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip().splitlines()[-1] == "rows 64"
