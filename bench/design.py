"""Benchmark of design screening (docs/DESIGN.md; bench/README.md, "Design screening").

Measures, in one run on this machine:

1. point evaluations per CPU second of the screening kernel on one thread (clavel.design.screen,
   the core's lean kernel design::screen_lean: IK within the limits, the condition number of
   d theta1/d p, the singularity measure, reduced per design), in double and in single
   precision (design::screen_lean_single), against the former kernel (the full analysis per
   point, design::screen) in the same run; and on all threads;
2. the same metrics computed by numpy the way a Python user writes them (per design, the
   points vectorised: IK by the circle-sphere closed form, the rows b_i / (b_i . t_i) of
   d theta1/d p, np.linalg.cond and np.linalg.svd), on a subset of the designs; the ratio;
3. the time of a screening sweep of --sweep-designs designs (default 10^6) x --points points
   (default 10^3) on all threads;
4. with --dask, the throughput of the Dask engine (clavel.design.engine) on 1 and on 2 local
   workers (one thread each; the cluster's start not timed), and their ratio.

Rates are per CPU second of this process (time.process_time, all threads), so that they
measure the code and not the load of a shared machine; the sweep and Dask times are wall
times (bench/design_sweep.py and bench/design_dask.py run those alone). The processor is named
from /proc/cpuinfo. No assertion on times: the numbers are printed and written to --json
(default bench/design-results.json).

    python bench/design.py                      # the full run (the sweep takes minutes)
    python bench/design.py --sweep-designs 100000 --dask
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time
from typing import Any, Callable

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import clavel  # noqa: E402
from clavel import _core  # noqa: E402
from clavel.design import load_problem, region_points, screen  # noqa: E402
from clavel.design.engine import same_results as engine_same  # noqa: E402
from machine import processor  # noqa: E402


def best(f: Callable[[], Any], reps: int) -> float:
    """The best of ``reps`` runs of f, in CPU seconds of this process (all its threads): on a
    machine others share, the wall time of a run measures their load, its CPU time the code."""
    times = []
    for _ in range(reps):
        t0 = time.process_time()
        f()
        times.append(time.process_time() - t0)
    return min(times)


def old_screen(problem: Any, designs: np.ndarray, points: np.ndarray) -> dict[str, Any]:
    """The former kernel: the full analysis per point (design::screen over batch::analyse)."""
    from clavel.design.objectives import problem_limits
    from clavel.robot import branch_index
    limits = problem_limits(problem)
    return _core.design_screen(np.ascontiguousarray(designs).ravel(), np.ascontiguousarray(points).ravel(),
                               list(problem.leg_angles), None if limits is None else limits._core,
                               branch_index("out"), clavel.DEFAULT_TOLERANCE, problem.condition_max,
                               problem.measure_min, full=True)


def numpy_screen(design: np.ndarray, p: np.ndarray, phis: np.ndarray, lo: float, hi: float,
                 condition_max: float, measure_min: float) -> tuple[float, float, float, float]:
    """One design's (reach fraction, gci, worst condition, smallest measure) over points p."""
    R, r, a, b = design
    n = len(p)
    theta = np.empty((n, 3))
    rows = np.empty((n, 3, 3))
    jp = np.empty((n, 3, 3))
    legm = np.empty((n, 3))
    ok = np.ones(n, dtype=bool)
    for i, phi in enumerate(phis):
        u = np.array([np.cos(phi), np.sin(phi), 0.0])
        v = np.array([-np.sin(phi), np.cos(phi), 0.0])
        cx = p @ u + r - R
        cy = p @ v
        cz = p[:, 2]
        K = (cx ** 2 + cy ** 2 + cz ** 2 + a ** 2 - b ** 2) / (2 * a)
        rho = np.hypot(cx, cz)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.arctan2(cz, cx) + np.arccos(K / rho)
        ok &= np.isfinite(t) & (t >= lo) & (t <= hi)
        theta[:, i] = t
        elbow = (R + a * np.cos(t))[:, None] * u + (a * np.sin(t))[:, None] * np.array([0.0, 0.0, 1.0])
        wrist = p + r * u
        bvec = (wrist - elbow) / b
        tang = (-a * np.sin(t))[:, None] * u + (a * np.cos(t))[:, None] * np.array([0.0, 0.0, 1.0])
        d = np.einsum("ij,ij->i", bvec, tang)
        with np.errstate(divide="ignore", invalid="ignore"):
            rows[:, i, :] = bvec / d[:, None]
        jp[:, i, :] = bvec
        legm[:, i] = np.abs(d) / a
    if not ok.any():
        return 0.0, float("nan"), float("nan"), float("nan")
    cond = np.linalg.cond(rows[ok])
    cond = np.where(np.isfinite(cond), cond, np.inf)
    sig = np.linalg.svd(jp[ok], compute_uv=False)[:, -1]
    measure = np.minimum(legm[ok].min(axis=1), sig)
    return float(ok.mean()), float(np.mean(1 / cond)), float(cond.max()), float(measure.min())


def dask_throughput(problem_path: pathlib.Path, designs: int, workers: int, seed: int) -> tuple[float, Any]:
    """Seconds of run_sweep on an already started LocalCluster of ``workers`` processes (one
    thread each; the cluster's start is not timed), and the results."""
    import tempfile
    from distributed import LocalCluster
    from clavel.design import engine
    from clavel.design.problem import load_problem as lp
    problem = lp(problem_path)
    with engine._no_main_reimport():
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=40)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "sweep.parquet"
            t0 = time.perf_counter()
            engine.run_sweep(problem, out, designs=designs, scheduler=cluster.scheduler_address, threads_per_worker=1,
                             seed=seed, designs_per_task=max(1, designs // (8 * workers)), progress=None)
            dt = time.perf_counter() - t0
            table = engine.read_results(out)
    finally:
        cluster.close()
    return dt, table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--designs", type=int, default=2000, help="designs of the per-core measurement (default 2000)")
    ap.add_argument("--points", type=int, default=1000, help="points per design (default 1000)")
    ap.add_argument("--numpy-designs", type=int, default=20, help="designs the numpy baseline screens (default 20)")
    ap.add_argument("--sweep-designs", type=int, default=100_000,
                    help="designs of the in-process sweep (default 10^5; bench/design_sweep.py runs 10^6 on Dask)")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--dask", action="store_true", help="also 1 vs 2 Dask workers")
    ap.add_argument("--dask-designs", type=int, default=200_000)
    ap.add_argument("--json", default=str(ROOT / "bench" / "design-results.json"))
    args = ap.parse_args()
    problem_path = ROOT / "examples" / "design-pick-place.toml"
    problem = load_problem(problem_path)
    pts = region_points(problem.region, args.points, seed=0)
    from scipy.stats import qmc
    lo, hi = problem.lower, problem.upper

    def sample(n: int, seed: int) -> np.ndarray:
        m = 1 << max(1, (n - 1).bit_length())  # Sobol points come in powers of 2: the first n
        u = qmc.Sobol(4, scramble=True, seed=seed).random(m)[:n]
        return lo + (hi - lo) * u

    d = sample(args.designs, 1)
    res: dict[str, Any] = {"processor": processor(), "logical_cpus": os.cpu_count(), "simd": _core.SIMD,
                           "load_average": os.getloadavg(), "points": args.points, "designs": args.designs}
    print(f"processor: {res['processor']} ({res['logical_cpus']} logical CPUs, kernels on {_core.SIMD}); "
          f"load average {res['load_average'][0]:.1f}")
    for threads in (1, None):
        clavel.set_num_threads(threads)
        t = best(lambda: screen(problem, d, pts), args.reps)
        rate = args.designs * args.points / t
        key = "threads_1" if threads == 1 else "threads_all"
        res[key] = {"cpu_seconds": t, "points_per_cpu_second": rate, "threads": clavel.get_num_threads()}
        print(f"clavel screen (lean kernel), {clavel.get_num_threads()} thread(s): {rate:.3g} point evaluations "
              f"per CPU second ({1e9 / rate:.1f} ns per point)")
        # The single-precision kernel (screen_precision = "single"), in the same minutes.
        t_single = best(lambda: screen(problem, d, pts, precision="single"), args.reps)
        single_rate = args.designs * args.points / t_single
        res[key + "_single"] = {"cpu_seconds": t_single, "points_per_cpu_second": single_rate,
                                "threads": clavel.get_num_threads()}
        print(f"clavel screen (lean kernel, single precision), {clavel.get_num_threads()} thread(s): "
              f"{single_rate:.3g} per CPU second ({1e9 / single_rate:.1f} ns per point); "
              f"single / double = {single_rate / rate:.2f}x")
        if threads == 1:
            t_old = best(lambda: old_screen(problem, d, pts), args.reps)
            old_rate = args.designs * args.points / t_old
            res["old_kernel"] = {"cpu_seconds": t_old, "points_per_cpu_second": old_rate}
            print(f"former kernel (full analysis per point), 1 thread: {old_rate:.3g} per CPU second; "
                  f"lean / former = {rate / old_rate:.1f}x")
    clavel.set_num_threads(None)
    per_core = res["threads_1"]["points_per_cpu_second"]
    res["target_points_per_second_per_core"] = 5e7
    # numpy, same run.
    lim = problem.actuator or (-np.inf, np.inf)
    phis = np.array(problem.leg_angles)
    dn = d[: args.numpy_designs]
    t_np = best(lambda: [numpy_screen(x, pts, phis, lim[0], lim[1], problem.condition_max, problem.measure_min)
                         for x in dn], max(1, args.reps - 1))
    np_rate = len(dn) * args.points / t_np
    ref = screen(problem, dn, pts)
    mine = np.array([numpy_screen(x, pts, phis, lim[0], lim[1], problem.condition_max, problem.measure_min)
                     for x in dn])
    agree = bool(np.allclose(mine[:, 0], ref["reach_fraction"], atol=2 / args.points)
                 and np.allclose(mine[:, 1], ref["gci"], rtol=1e-6, equal_nan=True))
    res["numpy"] = {"points_per_cpu_second": np_rate, "designs": len(dn), "agrees_with_clavel": agree}
    print(f"numpy baseline: {np_rate:.3g} point evaluations per CPU second; clavel/numpy (one thread) = {per_core / np_rate:.1f}x; "
          f"results agree: {agree}")
    # The sweep, in double and in single precision.
    ds = sample(args.sweep_designs, 2)
    for precision, name in (("double", "sweep"), ("single", "sweep_single")):
        t0 = time.perf_counter()
        s = screen(problem, ds, pts, precision=precision)
        t_sweep = time.perf_counter() - t0
        res[name] = {"designs": args.sweep_designs, "points": args.points, "seconds": t_sweep,
                     "feasible": int(s["feasible"].sum()), "target_seconds_for_1e6": 60.0,
                     "threads": clavel.get_num_threads()}
        print(f"sweep ({precision}): {args.sweep_designs:.3g} designs x {args.points} points in {t_sweep:.1f} s "
              f"({args.sweep_designs * args.points / t_sweep:.3g} points/s; {int(s['feasible'].sum())} feasible)")
    if args.dask:
        t1, r1 = dask_throughput(problem_path, args.dask_designs, 1, 5)
        t2, r2 = dask_throughput(problem_path, args.dask_designs, 2, 5)
        same = engine_same(r1, r2)
        res["dask"] = {"designs": args.dask_designs, "seconds_1_worker": t1, "seconds_2_workers": t2,
                       "throughput_ratio": t1 / t2, "same_designs": same}
        print(f"dask: {args.dask_designs} designs, 1 worker {t1:.1f} s, 2 workers {t2:.1f} s: ratio {t1 / t2:.2f}x; "
              f"same designs: {same}")
    res["load_average_end"] = os.getloadavg()
    pathlib.Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
