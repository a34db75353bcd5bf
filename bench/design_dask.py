"""Dask throughput of a design sweep: the same seeded job on 1 and on 2 local workers
(bench/README.md, "Design screening").

Each run starts a ``distributed.LocalCluster`` of worker processes with one thread each (and one
core thread each: the kernel releases the GIL and runs on the calling worker's pool of one),
waits for the workers, and then times ``clavel.design.engine.run_sweep`` alone, which ships to
each task only its slice of the design array (designs_per_task x 4 floats) and, once per
worker, the region's points and the problem. The tasks are whole numbers per worker
(--designs / --designs-per-task tasks, default 8 of 32768 designs x 1000 points, about a
second of work each on this machine's cores). Prints the two wall times, the throughput ratio
(target >= 1.8x), whether the two runs gave the same designs bit for bit, the workers' CPU
seconds (their sum is the work, the same in both runs; a 2-worker wall time far above half the
1-worker one with equal CPU seconds is the load of other processes) and the load average.

    python3 bench/design_dask.py
    python3 bench/design_dask.py --designs 524288 --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import tempfile
import time
from typing import Any

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

from clavel.design import engine  # noqa: E402
from clavel.design.problem import load_problem  # noqa: E402
from machine import processor  # noqa: E402


def _cpu() -> float:
    return time.process_time()


def run(problem: Any, workers: int, designs: int, per: int, seed: int) -> tuple[float, float, Any]:
    """(wall seconds of run_sweep, the workers' CPU seconds in it, the results)."""
    from distributed import Client, LocalCluster
    with engine._no_main_reimport():
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=40)
    try:
        with Client(cluster) as client:
            client.wait_for_workers(workers)
            cpu0 = sum(client.run(_cpu).values())
            with tempfile.TemporaryDirectory() as tmp:
                out = pathlib.Path(tmp) / "sweep.parquet"
                t0 = time.perf_counter()
                engine.run_sweep(problem, out, designs=designs, seed=seed, scheduler=cluster.scheduler_address,
                                 threads_per_worker=1, designs_per_task=per, progress=None)
                wall = time.perf_counter() - t0
                table = engine.read_results(out)
            cpu = sum(client.run(_cpu).values()) - cpu0
    finally:
        cluster.close()
    return wall, cpu, table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", default=str(ROOT / "examples" / "design-pick-place.toml"))
    ap.add_argument("--designs", type=int, default=8 * 32768)
    ap.add_argument("--designs-per-task", type=int, default=32768)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--json", default=None, help="also write the numbers to this file")
    args = ap.parse_args()
    problem = load_problem(args.spec)
    load0 = os.getloadavg()
    print(f"processor: {processor()} ({os.cpu_count()} logical CPUs); load average {load0[0]:.1f}")
    print(f"job: {args.designs} designs x {problem.search.screen_points} points, "
          f"{-(-args.designs // args.designs_per_task)} tasks of {args.designs_per_task}")
    t1, c1, r1 = run(problem, 1, args.designs, args.designs_per_task, args.seed)
    print(f"1 worker:  {t1:.2f} s wall, {c1:.2f} CPU s in the worker")
    t2, c2, r2 = run(problem, 2, args.designs, args.designs_per_task, args.seed)
    print(f"2 workers: {t2:.2f} s wall, {c2:.2f} CPU s in the workers")
    same = engine.same_results(r1, r2)
    load1 = os.getloadavg()
    print(f"throughput ratio (2 vs 1 workers): {t1 / t2:.2f}x (target >= 1.8x); same designs: {same}; "
          f"load average at the end {load1[0]:.1f}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps({
            "processor": processor(), "logical_cpus": os.cpu_count(), "designs": args.designs,
            "designs_per_task": args.designs_per_task, "points": problem.search.screen_points,
            "seconds_1_worker": t1, "seconds_2_workers": t2, "cpu_seconds_1_worker": c1, "cpu_seconds_2_workers": c2,
            "throughput_ratio": t1 / t2, "same_designs": same, "load_average": [load0, load1]}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
