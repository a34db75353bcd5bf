"""A screening sweep of 10^6 designs x 1000 points through the Dask engine (bench/README.md,
"Design screening"; target < 60 s on a 2-core machine).

Runs ``clavel.design.engine.run_sweep`` on a ``distributed.LocalCluster`` of --workers worker
processes (default one per CPU, one thread each) for the pick-and-place job's first --designs
designs of its seeded Sobol sequence, streaming the results to a temporary Parquet dataset.
Prints the wall time of the sweep (the cluster's start apart), the workers' CPU seconds, the
point evaluations per second, the number of feasible designs and the load average (on a
machine others share the wall time measures their load; the CPU seconds measure the work).

    python3 bench/design_sweep.py
    python3 bench/design_sweep.py --designs 100000
    python3 bench/design_sweep.py --precision single   # the single-precision screening kernel
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "bench"))

import numpy as np  # noqa: E402

from clavel.design import engine  # noqa: E402
from clavel.design.problem import load_problem  # noqa: E402
from design_dask import _cpu, processor  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--spec", default=str(ROOT / "examples" / "design-pick-place.toml"))
    ap.add_argument("--designs", type=int, default=1_000_000)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--designs-per-task", type=int, default=32768)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--precision", choices=("double", "single"), default=None,
                    help="the screening kernel's arithmetic (default: the job's search.screen_precision)")
    ap.add_argument("--json", default=None, help="also write the numbers to this file")
    args = ap.parse_args()
    from distributed import Client, LocalCluster
    problem = load_problem(args.spec)
    if args.precision is not None:
        problem = dataclasses.replace(problem, search=dataclasses.replace(problem.search,
                                                                          screen_precision=args.precision))
    points = problem.search.screen_points
    load0 = os.getloadavg()
    print(f"processor: {processor()} ({os.cpu_count()} logical CPUs); load average {load0[0]:.1f}; "
          f"screening in {problem.search.screen_precision} precision")
    t_start = time.perf_counter()
    with engine._no_main_reimport():
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=40)
    try:
        with Client(cluster) as client:
            client.wait_for_workers(args.workers)
            t_cluster = time.perf_counter() - t_start
            cpu0 = sum(client.run(_cpu).values())
            with tempfile.TemporaryDirectory() as tmp:
                out = pathlib.Path(tmp) / "sweep.parquet"
                t0 = time.perf_counter()
                engine.run_sweep(problem, out, designs=args.designs, seed=args.seed,
                                 scheduler=cluster.scheduler_address, threads_per_worker=1,
                                 designs_per_task=args.designs_per_task, progress=None)
                wall = time.perf_counter() - t0
                table = engine.read_results(out)
            cpu = sum(client.run(_cpu).values()) - cpu0
    finally:
        cluster.close()
    feasible = int(np.count_nonzero(table.column("feasible").to_numpy() == 1.0))
    evals = args.designs * points
    load1 = os.getloadavg()
    print(f"sweep: {args.designs} designs x {points} points on {args.workers} workers in {wall:.1f} s wall "
          f"(target < 60 s for 10^6 designs; cluster start {t_cluster:.1f} s apart), {cpu:.1f} CPU s in the workers; "
          f"{evals / wall:.3g} point evaluations/s, {evals / cpu:.3g} per CPU second; {feasible} feasible; "
          f"{table.num_rows} rows; load average at the end {load1[0]:.1f}")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps({
            "processor": processor(), "logical_cpus": os.cpu_count(), "designs": args.designs, "points": points,
            "workers": args.workers, "precision": problem.search.screen_precision, "seconds": wall, "cluster_start_seconds": t_cluster, "cpu_seconds": cpu,
            "feasible": feasible, "load_average": [load0, load1]}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
