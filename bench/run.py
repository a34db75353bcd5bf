"""Benchmark of the issue "Workspace and singularity maps at scale".

One command from the repository root:

    python bench/run.py [--n N | --quick] [--json PATH] [--map] [--skip-c] [--skip-floor]
                        [--old PATH] [--reps K]

For N reachable poses of the default robot it measures the nanoseconds per pose of
(a) IK theta1, (b) the full chain theta1/2/3, (c) FK and (d) the full per-pose analysis, on
clavel (one thread and all cores), on a vectorised numpy reference (bench/numpy_ref.py), on
numba-jitted scalar loops (bench/numba_ref.py, skipped with a note when numba is missing) and,
for (a) and (c), on a scalar C reference (bench/c/delta_ref.c), each as the best (and the
median) of K repetitions in the same run. It runs the kernel_costs example for the machine's
floor of each kernel (its unavoidable square roots, divisions and polynomials) and prints
clavel's time over it; it times clavel on the ideal robot, on the same robot given as general
legs and on an as-built robot; and with ``--old`` it times another build's kernels (an earlier
commit's package) back to back with this tree's on the same poses. It checks that the
references agree with clavel, prints tables with the ratios and the targets (PASS/FAIL as a
report: the exit status is 0 whatever the ratios), and writes everything, with the machine's
description, to a JSON file. With ``--map`` it also streams a ~10^8-node ``map_grid`` in a
subprocess and reports its peak resident memory and its time per node. See bench/README.md.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import clavel
from numpy_ref import NumpyDelta
from machine import processor

try:
    from numba_ref import NumbaDelta

    NUMBA_MISSING = None
except ImportError as _e:  # numba is the optional `bench` extra
    NumbaDelta = None
    NUMBA_MISSING = f"not available ({_e}; pip install .[bench])"

HERE = Path(__file__).resolve().parent

SEED = 20240601
TOL = clavel.DEFAULT_TOLERANCE

#: The poses keep this margin from every singularity: |det J_p| and every leg measure
#: |sin theta2 sin theta3| at least MARGIN (about 0.6 % of the reachable poses are closer).
#: Timing does not depend on it (every kernel here is branch-free); the agreement checks do: near
#: a singularity two correct implementations differ by about eps times the condition number of
#: the problem, e.g. theta2 of a nearly stretched leg (|sin theta2| ~ 1e-3) moves by ~1e-12 rad
#: when the pose moves by one ulp.
MARGIN = 1e-2

#: Agreement required of the references with clavel.
ABS_TOL = 1e-12  # angles (rad), positions (m), determinants, leg measures
REL_TOL = 1e-9  # condition numbers

#: The operations, in table order: key, label.
OPS = (("ik", "(a) IK theta1"), ("chain", "(b) IK chain"), ("fk", "(c) FK"), ("analyse", "(d) analysis"))

#: The targets (issue 8, part 2) for numpy / clavel-1-thread and numba / clavel-1-thread (none
#: for the chain), and for clavel-1-thread / the floor.
NUMPY_TARGETS = {"ik": 10.0, "fk": 10.0, "analyse": 20.0}
NUMBA_TARGETS = {"ik": 3.0, "fk": 3.0}
FLOOR_TARGET = 1.25

#: The as-built robot of the slowdown check (issue 9): per-leg forearms, encoder zeros, one
#: tilted axis and one offset shoulder, applied to the default robot.
AS_BUILT = dict(forearm=[0.8, 0.801, 0.799], zero_offset=[0.001, 0, -0.002], axis_tilt=[(0.01, 0.0), None, None],
                shoulder_offset=[(0.001, 0.002, 0.0005), None, None])
#: The slowdown targets: the general model on the ideal robot within 10 % of the kernels before
#: it, an as-built robot within 15 % of the ideal one.
OLD_TARGET = 1.10
AS_BUILT_TARGET = 1.15

#: All-core speed-up target: 1.7 on 2 cores, i.e. 85 % parallel efficiency.
SPEEDUP_EFFICIENCY = 0.85

#: Nodes per axis of the streamed map (464^3 = 99.9 million) and its memory budget.
MAP_NODES = 464
MAP_RSS_LIMIT = 1 << 30


# -- command line and machine -------------------------------------------------------------------
def parse_args(argv=None) -> argparse.Namespace:
    """The options of the benchmark."""
    ap = argparse.ArgumentParser(description="clavel benchmark: kinematics and singularity maps at scale")
    ap.add_argument("--n", type=int, default=1_000_000, help="number of poses (default 1,000,000)")
    ap.add_argument("--quick", action="store_true", help="10^5 poses")
    ap.add_argument("--reps", type=int, default=5, help="repetitions of every measurement (default 5)")
    ap.add_argument("--json", default=str(HERE / "results.json"), help="output file (default bench/results.json)")
    ap.add_argument("--map", action="store_true", help="also run the 10^8-node streamed map memory check")
    ap.add_argument("--map-nodes", type=int, default=MAP_NODES, help=f"nodes per axis of the map (default {MAP_NODES})")
    ap.add_argument("--skip-c", action="store_true", help="skip the C reference")
    ap.add_argument("--skip-floor", action="store_true", help="skip the kernel_costs floor (needs cargo)")
    ap.add_argument("--old", metavar="PATH", help="a directory holding another build's clavel package "
                    "(with its extension) to time back to back with this one")
    ap.add_argument("--seed", type=int, default=SEED, help="seed of the pose sampler")
    args = ap.parse_args(argv)
    if args.quick:
        args.n = 100_000
    if args.n < 1 or args.reps < 1:
        ap.error("--n and --reps must be positive")
    return args


def blas_info() -> dict:
    """numpy's BLAS/LAPACK and SIMD, from show_config (no paths), and threadpoolctl if installed."""
    info: dict = {}
    try:
        config = np.show_config(mode="dicts")
        deps = config.get("Build Dependencies", {})
        for lib in ("blas", "lapack"):
            d = deps.get(lib, {})
            info[lib] = {k: d[k] for k in ("name", "version", "openblas configuration") if k in d}
        info["simd"] = config.get("SIMD Extensions", {})
    except Exception as e:  # older numpy: no dict mode
        info["show_config"] = f"unavailable ({type(e).__name__})"
    try:
        from threadpoolctl import threadpool_info

        info["threadpoolctl"] = [{k: v for k, v in d.items() if k not in ("filepath",)} for d in threadpool_info()]
    except ImportError:
        info["threadpoolctl"] = "not installed"
    return info


def compiler_version(cc: str | None) -> str | None:
    """The first line of ``cc --version``."""
    if cc is None:
        return None
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30).stdout
        return out.splitlines()[0] if out else None
    except (OSError, subprocess.SubprocessError):
        return None


def machine_info(cc: str | None) -> dict:
    """What the numbers were measured on."""
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    env = {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                          "MKL_NUM_THREADS", "RAYON_NUM_THREADS")}
    return {
        "cpu_model": processor(),
        "logical_cpus": os.cpu_count(),
        "usable_cpus": usable,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "clavel": getattr(clavel, "__version__", "?"),
        "clavel_simd": getattr(getattr(clavel, "_core", None), "SIMD", None),
        "blas": blas_info(),
        "environment": env,
        "c_compiler": compiler_version(cc),
    }


# -- poses ----------------------------------------------------------------------------------------
def usable_mask(robot, ref: NumpyDelta, p: np.ndarray):
    """Which positions are benchmark poses, and their theta1 (from clavel's IK).

    A benchmark pose is reachable knee out, its FK (assembly below) gives it back to 1e-9 m,
    and it keeps MARGIN from every singularity.
    """
    theta1, status = robot.ik(p, return_status=True)
    ok = status == 0
    back, fk_status = robot.fk(np.nan_to_num(theta1), return_status=True)
    ok &= (fk_status == 0) & (np.abs(back - p).max(axis=1) < 1e-9)
    a = ref.analyse(p)
    ok &= (np.abs(a.det_direct) >= MARGIN) & (a.leg_measure_min >= MARGIN)
    return ok, status == 0, theta1


def workspace_boxes(robot, ref: NumpyDelta, nodes: int = 101):
    """Bounding boxes, from a coarse grid: of the reachable set (knee out) and of the poses.

    Both are padded by one grid step. Returns (reach_box, pose_box), each (lo (3,), hi (3,)).
    """
    reach = robot.upper_arm + robot.forearm + abs(robot.base_radius - robot.platform_radius)
    axis = np.linspace(-reach, reach, nodes)
    step = axis[1] - axis[0]
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    usable, reachable, _ = usable_mask(robot, ref, grid)

    def box(mask):
        pts = grid[mask]
        return np.maximum(pts.min(axis=0) - step, -reach), np.minimum(pts.max(axis=0) + step, reach)

    return box(reachable), box(usable)


def make_poses(robot, ref: NumpyDelta, n: int, seed: int, box):
    """N benchmark poses drawn uniformly in ``box`` (reproducible), and their theta1."""
    rng = np.random.default_rng(seed)
    lo, hi = box
    found_p, found_t, count = [], [], 0
    while count < n:
        p = rng.uniform(lo, hi, size=(max(2 * (n - count), 10_000), 3))
        ok, _, theta1 = usable_mask(robot, ref, p)
        found_p.append(p[ok])
        found_t.append(theta1[ok])
        count += int(ok.sum())
    p = np.ascontiguousarray(np.concatenate(found_p)[:n])
    return p, np.ascontiguousarray(np.concatenate(found_t)[:n])


# -- timing ---------------------------------------------------------------------------------------
def time_call(fn, arg, reps: int, n: int):
    """Runs ``fn(arg)`` once to warm up, then ``reps`` times; returns (ns per pose of each, last result)."""
    gc.collect()
    gc.disable()
    try:
        out = fn(arg)
        times = []
        for _ in range(reps):
            out = None
            t0 = time.perf_counter_ns()
            out = fn(arg)
            times.append((time.perf_counter_ns() - t0) / n)
    finally:
        gc.enable()
    return times, out


def summary(times) -> dict:
    """min, median and every repetition, ns per pose."""
    return {"min": float(np.min(times)), "median": float(np.median(times)), "reps": [float(t) for t in times]}


def available(fn, arg) -> str | None:
    """None if ``fn`` runs on a few poses, else why not (a function not built yet)."""
    try:
        fn(arg[:4])
        return None
    except (AttributeError, NotImplementedError, TypeError) as e:
        return f"{type(e).__name__}: {e}"


def clavel_ops(robot):
    """The four operations of clavel's public API: key -> (function, which input)."""
    return {
        "ik": (lambda p: robot.ik(p), "p"),
        "chain": (lambda p: robot.chain(p), "p"),
        "fk": (lambda t: robot.fk(t), "theta1"),
        "analyse": (lambda p: robot.analyse(p, tol=TOL), "p"),
    }


def set_threads(n) -> str | None:
    """clavel.set_num_threads(n); None on success, else why not."""
    try:
        clavel.set_num_threads(n)
        return None
    except AttributeError as e:
        return f"set_num_threads not available ({e})"


def threads_in_use() -> int | None:
    """The threads clavel's batch calls use now (None if it cannot say)."""
    try:
        return int(clavel.get_num_threads())
    except AttributeError:
        return None


def bench_clavel(robot, inputs: dict, reps: int):
    """clavel on one thread and on all cores: (timings, last outputs, notes).

    timings[mode][op] is a summary dict or {"error": ...}, mode "1" or "all"; timings[mode]
    ["threads"] is the number of threads clavel reported.
    """
    n = len(inputs["p"])
    ops = clavel_ops(robot)
    timings, outputs, notes = {"1": {}, "all": {}}, {"1": {}, "all": {}}, {}
    for mode, threads in (("1", 1), ("all", None)):
        why = set_threads(threads)
        if why is not None:
            notes["threads"] = why
            if mode == "all":
                timings["all"] = {op: {"error": why} for op in ops}
                break
            notes["1 thread"] = "clavel ran with the threads it was built with"
        timings[mode]["threads"] = threads_in_use()
        for op, (fn, src) in ops.items():
            why = available(fn, inputs[src])
            if why is not None:
                timings[mode][op] = {"error": f"not available ({why})"}
                continue
            times, out = time_call(fn, inputs[src], reps, n)
            timings[mode][op] = summary(times)
            outputs[mode][op] = out
    set_threads(None)
    return timings, outputs, notes


def bench_numpy(ref: NumpyDelta, inputs: dict, reps: int):
    """The numpy reference: (timings, last outputs)."""
    n = len(inputs["p"])
    ops = {"ik": (ref.ik, "p"), "chain": (ref.chain, "p"), "fk": (ref.fk, "theta1"),
           "analyse": (lambda p: ref.analyse(p, tol=TOL), "p")}
    timings, outputs = {}, {}
    with np.errstate(all="ignore"):
        for op, (fn, src) in ops.items():
            times, out = time_call(fn, inputs[src], reps, n)
            timings[op], outputs[op] = summary(times), out
    return timings, outputs


def bench_numba(robot, inputs: dict, reps: int):
    """The numba reference: (timings, last outputs, note). The warm-up call compiles."""
    if NumbaDelta is None:
        return {}, {}, NUMBA_MISSING
    ref = NumbaDelta.like(robot)
    n = len(inputs["p"])
    ops = {"ik": (ref.ik, "p"), "chain": (ref.chain, "p"), "fk": (ref.fk, "theta1"),
           "analyse": (lambda p: ref.analyse(p, tol=TOL), "p")}
    timings, outputs = {}, {}
    for op, (fn, src) in ops.items():
        times, out = time_call(fn, inputs[src], reps, n)
        timings[op], outputs[op] = summary(times), out
    return timings, outputs, None


def repo_root() -> Path:
    """The repository root (bench/ is one of its folders)."""
    return HERE.parent


def run_floor(rounds: int = 3) -> dict:
    """The kernel_costs example's JSON (elementary costs, kernel times and floors per
    instruction set), built and run with cargo from the repository root ``rounds`` times, each
    number the best of the rounds (each floor recomputed from the best elementary costs), or
    {"error": ...}."""
    cargo = shutil.which("cargo")
    if cargo is None:
        return {"error": "not available (no cargo on PATH)"}
    cmd = [cargo, "run", "--quiet", "--release", "-p", "clavel-core", "--features", "std", "--example",
           "kernel_costs", "--", "--json"]
    runs = []
    for _ in range(rounds):
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=repo_root())
        if proc.returncode != 0 or not proc.stdout.strip():
            return {"error": f"kernel_costs exited with {proc.returncode}: {proc.stderr.strip()[-300:]}"}
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    out = runs[0]
    out["rounds"] = rounds
    out["memory_ns"] = {k: min(r["memory_ns"][k] for r in runs) for k in out["memory_ns"]}
    for path, d in out["paths"].items():
        for part in ("elementary_ns", "kernel_ns"):
            d[part] = {k: min(r["paths"][path][part][k] for r in runs) for k in d[part]}
        d["floor_ns"] = {op: sum(n * d["elementary_ns"][e] for e, n in counts.items())
                         for op, counts in out["counts"].items()}
    return out


def floor_path(floor: dict) -> str | None:
    """The instruction set whose floor applies: the one clavel's kernels run with."""
    simd = getattr(getattr(clavel, "_core", None), "SIMD", None)
    paths = floor.get("paths", {})
    return simd if simd in paths else floor.get("widest")


def floor_ratios(floor: dict, timings: dict) -> dict:
    """Per operation: the floor (ns per pose), clavel-1-thread / floor (through Python) and the
    Rust kernel alone / floor, on the instruction set clavel runs."""
    if "error" in floor:
        return {}
    path = floor_path(floor)
    f = floor["paths"][path]
    out = {}
    for op, _ in OPS:
        one = timings["clavel_1"].get(op, {})
        fl = f["floor_ns"].get(op)
        if not fl or "min" not in one:
            continue
        out[op] = {"path": path, "floor_ns": fl, "rust_ns": f["kernel_ns"][op],
                   "memory_ns": floor.get("memory_ns", {}).get(op),
                   "python": {"ratio": one["min"] / fl, "target": FLOOR_TARGET,
                              "pass": bool(one["min"] / fl <= FLOOR_TARGET)},
                   "rust": {"ratio": f["kernel_ns"][op] / fl, "target": FLOOR_TARGET,
                            "pass": bool(f["kernel_ns"][op] / fl <= FLOOR_TARGET)}}
    return out


def variant_robots(robot) -> dict:
    """The slowdown check's robots: the ideal one, the same as general legs, an as-built one."""
    return {"ideal": robot, "legs": clavel.Delta.from_legs(robot.legs), "as_built": robot.as_built(**AS_BUILT)}


def bench_variants(robot, p: np.ndarray, reps: int, rounds: int = 3):
    """clavel on one thread on each of :func:`variant_robots`, on the poses every one of them
    reaches (FK fed each robot's own IK of them), best of ``rounds`` x ``reps`` taken in turns so
    that a change of the machine's load falls on all of them. Returns (timings, number of poses)."""
    robots = variant_robots(robot)
    ok = np.ones(len(p), dtype=bool)
    for r in robots.values():
        t, st = r.ik(p, return_status=True)
        back, fst = r.fk(np.nan_to_num(t), return_status=True)
        ok &= (st == 0) & (fst == 0) & (np.abs(back - p).max(axis=1) < 1e-9)
    q = np.ascontiguousarray(p[ok])
    theta = {name: r.ik(q) for name, r in robots.items()}
    set_threads(1)
    times: dict = {name: {op: [] for op, _ in OPS} for name in robots}
    try:
        for _ in range(rounds):
            for name, r in robots.items():
                for op, (fn, src) in clavel_ops(r).items():
                    arg = q if src == "p" else theta[name]
                    t, _ = time_call(fn, arg, reps, len(q))
                    times[name][op] += t
    finally:
        set_threads(None)
    return {name: {op: summary(t) for op, t in d.items()} for name, d in times.items()}, int(ok.sum())


def bench_old(old: str, inputs: dict, reps: int, rounds: int = 3) -> dict:
    """Another build's kernels (the clavel package under ``old``) and this tree's, each timed by
    bench/timing_worker.py in a subprocess on the same poses, in turns (old, this tree on the old
    build's instruction set, this tree on its own), best of ``rounds`` x ``reps``."""
    here = str(Path(clavel.__file__).resolve().parent.parent)
    old_simd = None
    with tempfile.TemporaryDirectory(prefix="clavel-bench-") as tmp:
        files = [str(Path(tmp) / "p.npy"), str(Path(tmp) / "theta1.npy")]
        np.save(files[0], inputs["p"])
        np.save(files[1], inputs["theta1"])

        def worker(path, simd=None):
            env = {**os.environ, "PYTHONPATH": path}
            cmd = [sys.executable, str(HERE / "timing_worker.py"), *files, str(reps)] + ([simd] if simd else [])
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
            if proc.returncode != 0:
                raise RuntimeError(proc.stderr.strip()[-300:])
            return json.loads(proc.stdout.strip().splitlines()[-1])

        runs: dict = {"old": {}, "new_same_simd": {}, "new": {}}
        try:
            for _ in range(rounds):
                got = worker(old)
                old_simd = got["simd"]
                both = {"old": got, "new_same_simd": worker(here, old_simd), "new": worker(here)}
                for key, g in both.items():
                    runs[key]["simd"] = g["simd"]
                    for op, t in g["ns_per_pose"].items():
                        runs[key].setdefault(op, []).extend(t)
        except (RuntimeError, OSError, ValueError, KeyError) as e:
            return {"error": f"{type(e).__name__}: {e}"}
    return {key: {"simd": d.pop("simd"), **{op: summary(t) for op, t in d.items()}} for key, d in runs.items()}


def find_compiler() -> str | None:
    """gcc, else cc, from the PATH."""
    return shutil.which("gcc") or shutil.which("cc")


def bench_c(robot, inputs: dict, reps: int, cc: str | None):
    """The C reference, built with ``cc -O2`` in a temporary directory: (timings, outputs, note)."""
    if cc is None:
        return {}, {}, "not available (no gcc or cc on PATH)"
    n = len(inputs["p"])
    source = HERE / "c" / "delta_ref.c"
    with tempfile.TemporaryDirectory(prefix="clavel-bench-") as tmp:
        tmp = Path(tmp)
        exe = tmp / "delta_ref"
        build = subprocess.run([cc, "-O2", "-o", str(exe), str(source), "-lm"], capture_output=True, text=True)
        if build.returncode != 0:
            return {}, {}, f"not available (compilation failed: {build.stderr.strip()[:300]})"
        files = {name: tmp / f"{name}.bin" for name in ("poses", "theta", "ik", "fk")}
        inputs["p"].astype(np.float64).tofile(files["poses"])
        inputs["theta1"].astype(np.float64).tofile(files["theta"])
        geometry = [robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm, *robot.leg_angles]
        cmd = [str(exe), *map(repr, map(float, geometry)), str(n), str(reps),
               *(str(files[k]) for k in ("poses", "theta", "ik", "fk"))]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            return {}, {}, f"failed (exit {run.returncode}: {run.stderr.strip()[:300]})"
        report = json.loads(run.stdout)
        outputs = {"ik": np.fromfile(files["ik"]).reshape(n, 3), "fk": np.fromfile(files["fk"]).reshape(n, 3),
                   "failed": {"ik": report["ik_failed"], "fk": report["fk_failed"]}}
    timings = {op: summary([t / n for t in report[f"{op}_ns"]]) for op in ("ik", "fk")}
    return timings, outputs, None


# -- agreement ------------------------------------------------------------------------------------
def max_abs(x, y) -> float:
    """Largest |x - y|; NaN in both counts as equal, in one as infinite."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    both = np.isnan(x) & np.isnan(y)
    d = np.where(both, 0.0, np.abs(x - y))
    return float(np.nanmax(np.where(np.isnan(d), np.inf, d))) if d.size else 0.0


def max_rel(x, y) -> float:
    """Largest |x - y| / |y| over finite y; an infinity must match exactly."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    finite = np.isfinite(y)
    mismatch = np.any(np.isfinite(x) != finite) or np.any(x[~finite] != y[~finite])
    if mismatch:
        return float("inf")
    return float(np.max(np.abs(x[finite] - y[finite]) / np.abs(y[finite]))) if finite.any() else 0.0


def check(checks: list, name: str, value: float, limit: float, kind: str, note: str | None = None) -> None:
    """Appends one agreement check: ``value`` (a max difference or a count) against ``limit``."""
    entry = {"check": name, "value": value, "limit": limit, "kind": kind, "ok": bool(value <= limit)}
    if note:
        entry["note"] = note
    checks.append(entry)


def analysis_reference(robot, p: np.ndarray, clavel_out: dict):
    """What numpy's analysis is checked against: clavel's analyse, else (older build) its
    singularity classification on the first 10^5 poses. Returns (fields, number of poses, source)."""
    if "analyse" in clavel_out:
        a = clavel_out["analyse"]
        fields = {k: getattr(a, k) for k in ("theta1", "theta2", "theta3", "det_direct", "det_inverse",
                                             "condition", "leg_measure_min", "kind", "status")}
        return fields, len(p), "robot.analyse"
    m = min(len(p), 100_000)
    pose, s = robot.chain(p[:m]), robot.singularity(p[:m], tol=TOL)
    fields = {"theta1": pose.theta1, "theta2": pose.theta2, "theta3": pose.theta3, "det_direct": s.det_direct,
              "det_inverse": s.det_inverse, "condition": s.platform_to_joint_condition,
              "leg_measure_min": s.leg_measure.min(axis=-1), "kind": s.kind, "status": s.status}
    return fields, m, "robot.chain + robot.singularity (analyse not available)"


def agreement(robot, inputs: dict, clavel_out: dict, clavel_all: dict, numpy_out: dict, c_out: dict,
              numba_out: dict) -> list:
    """Every agreement check of the references (and of clavel's threads) against clavel."""
    checks: list = []
    if "ik" in clavel_out:
        check(checks, "numpy (a) theta1", max_abs(numpy_out["ik"][0], clavel_out["ik"]), ABS_TOL, "abs")
    if "chain" in clavel_out:
        pose = clavel_out["chain"]
        for k, name in enumerate(("theta1", "theta2", "theta3")):
            check(checks, f"numpy (b) {name}", max_abs(numpy_out["chain"][k], getattr(pose, name)), ABS_TOL, "abs")
    if "fk" in clavel_out:
        check(checks, "numpy (c) p", max_abs(numpy_out["fk"][0], clavel_out["fk"]), ABS_TOL, "abs")
    ref, m, source = analysis_reference(robot, inputs["p"], clavel_out)
    note = None if m == len(inputs["p"]) else f"on {m} poses, against {source}"
    mine = numpy_out["analyse"]
    for name in ("theta1", "theta2", "theta3", "det_direct", "det_inverse", "leg_measure_min"):
        check(checks, f"numpy (d) {name}", max_abs(getattr(mine, name)[:m], ref[name]), ABS_TOL, "abs", note)
    check(checks, "numpy (d) condition", max_rel(mine.condition[:m], ref["condition"]), REL_TOL, "rel", note)
    kinds = np.count_nonzero(mine.kind[:m] != np.asarray(ref["kind"]))
    check(checks, "numpy (d) kind mismatches", float(kinds), 0, "count", note)
    statuses = np.count_nonzero(mine.status[:m] != np.asarray(ref["status"]))
    check(checks, "numpy (d) status mismatches", float(statuses), 0, "count", note)
    if numba_out:
        check(checks, "numba (a) theta1", max_abs(numba_out["ik"][0], clavel_out["ik"]), ABS_TOL, "abs")
        pose = clavel_out["chain"]
        for k, name in enumerate(("theta1", "theta2", "theta3")):
            check(checks, f"numba (b) {name}", max_abs(numba_out["chain"][k], getattr(pose, name)), ABS_TOL, "abs")
        check(checks, "numba (c) p", max_abs(numba_out["fk"][0], clavel_out["fk"]), ABS_TOL, "abs")
        nb = numba_out["analyse"]
        for name in ("theta1", "theta2", "theta3", "det_direct", "det_inverse", "leg_measure_min"):
            check(checks, f"numba (d) {name}", max_abs(getattr(nb, name), ref[name]), ABS_TOL, "abs")
        check(checks, "numba (d) condition", max_rel(nb.condition, ref["condition"]), REL_TOL, "rel")
        kinds = np.count_nonzero(nb.kind_code != np.asarray(clavel_out["analyse"].kind_code))
        check(checks, "numba (d) kind mismatches", float(kinds), 0, "count")
        statuses = np.count_nonzero(nb.status != np.asarray(ref["status"]))
        check(checks, "numba (d) status mismatches", float(statuses), 0, "count")
        for op in ("ik", "chain", "fk"):
            failed = np.count_nonzero(numba_out[op][-1])
            check(checks, f"numba ({op}) failed poses", float(failed), 0, "count")
    if c_out:
        if "ik" in clavel_out:
            check(checks, "C (a) theta1", max_abs(c_out["ik"], clavel_out["ik"]), ABS_TOL, "abs")
        if "fk" in clavel_out:
            check(checks, "C (c) p", max_abs(c_out["fk"], clavel_out["fk"]), ABS_TOL, "abs")
        check(checks, "C failed poses", float(sum(c_out["failed"].values())), 0, "count")
    for op, out in clavel_all.items():
        if op in clavel_out:
            check(checks, f"clavel all cores == 1 thread, {op}", float(not same_bits(out, clavel_out[op])), 0, "count")
    return checks


def same_bits(x, y) -> bool:
    """Whether two results (arrays, tuples or result objects) are bit for bit identical."""
    if hasattr(x, "__dataclass_fields__"):
        return all(same_bits(getattr(x, f), getattr(y, f)) for f in x.__dataclass_fields__)
    if isinstance(x, tuple):
        return all(same_bits(a, b) for a, b in zip(x, y))
    x, y = np.asarray(x), np.asarray(y)
    return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()


# -- the streamed map -----------------------------------------------------------------------------
def run_map(box, nodes: int) -> dict:
    """bench/map_check.py over ``box`` with ``nodes`` per axis; its JSON result."""
    lo, hi = box
    cmd = [sys.executable, str(HERE / "map_check.py")]
    for k, name in enumerate("xyz"):
        cmd += [f"--{name}", repr(float(lo[k])), repr(float(hi[k])), str(nodes)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 or not proc.stdout.strip():
        return {"error": f"map_check exited with {proc.returncode}: {proc.stderr.strip()[-300:]}"}
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    result["rss_limit_bytes"] = MAP_RSS_LIMIT
    if "error" not in result:
        result["rss_ok"] = result["max_rss_bytes"] < MAP_RSS_LIMIT
    return result


# -- report ---------------------------------------------------------------------------------------
def ratios(timings: dict, cores: int) -> dict:
    """numpy / clavel-1, C / clavel-1 and the all-core speed-up per operation, with targets."""
    out = {}
    speedup_target = SPEEDUP_EFFICIENCY * cores if cores > 1 else None

    def best(d):
        return d["min"] if isinstance(d, dict) and "min" in d else None

    for op, _ in OPS:
        one = best(timings["clavel_1"].get(op))
        row = {}
        for name, other, target in (("numpy", best(timings["numpy"].get(op)), NUMPY_TARGETS.get(op)),
                                    ("numba", best(timings["numba"].get(op)), NUMBA_TARGETS.get(op)),
                                    ("c", best(timings["c"].get(op)), None),
                                    ("speedup", best(timings["clavel_all"].get(op)), speedup_target)):
            if one is None or other is None:
                row[name] = None
                continue
            value = one / other if name == "speedup" else other / one
            row[name] = {"ratio": value, "target": target, "pass": None if target is None else bool(value >= target)}
        # For information: numpy (one thread, as it runs) against clavel on all cores. The targets
        # are read one thread against one thread, above.
        numpy_t, all_t = best(timings["numpy"].get(op)), best(timings["clavel_all"].get(op))
        row["numpy_all"] = None if numpy_t is None or all_t is None else {
            "ratio": numpy_t / all_t, "target": None, "pass": None}
        out[op] = row
    return out


def fmt_ns(d) -> str:
    """A table cell: the best ns per pose, or n/a."""
    if not isinstance(d, dict) or "min" not in d:
        return "n/a"
    return f"{d['min']:.1f}"


def fmt_ratio(r, digits=1, suffix="x") -> str:
    """A table cell: a ratio with PASS/FAIL against its target, or n/a."""
    if r is None:
        return "n/a"
    text = f"{r['ratio']:.{digits}f}{suffix}"
    if r["target"] is not None:
        bound = "<=" if r.get("upper") else ">="
        text += f" {'PASS' if r['pass'] else 'FAIL'} ({bound}{r['target']:g})"
    return text


def print_table(timings: dict, table_ratios: dict, n: int, reps: int, cores: int) -> None:
    """The results table (best of the repetitions), the ratios, then the medians."""
    all_label = f"clavel {cores} cores" if cores > 1 else "clavel all"
    head = f"{'ns per pose':<16}{'clavel 1 thr':>13}{all_label:>16}{'numpy':>10}{'numba':>9}{'C':>9}"
    print(f"\nN = {n:,} poses, default robot; best of {reps} repetitions (ns per pose)")
    print(head)
    print("-" * len(head))
    for op, label in OPS:
        print(f"{label:<16}{fmt_ns(timings['clavel_1'].get(op)):>13}{fmt_ns(timings['clavel_all'].get(op)):>16}"
              f"{fmt_ns(timings['numpy'].get(op)):>10}{fmt_ns(timings['numba'].get(op)):>9}"
              f"{fmt_ns(timings['c'].get(op)):>9}")
    head = f"{'ratios':<16}{'numpy/clavel1':<24}{'numba/clavel1':<23}{'C/clavel1':<11}{'speed-up':<18}{'numpy/clavel-all':<16}"
    print(f"\n{head}")
    print("-" * len(head))
    for op, label in OPS:
        r = table_ratios[op]
        print(f"{label:<16}{fmt_ratio(r['numpy']):<24}{fmt_ratio(r['numba']):<23}{fmt_ratio(r['c']):<11}"
              f"{fmt_ratio(r['speedup'], 2, ''):<18}{fmt_ratio(r.get('numpy_all')):<16}")
    print(f"\nmedian of {reps} (ns per pose)")
    for op, label in OPS:
        cells = []
        for key in ("clavel_1", "clavel_all", "numpy", "numba", "c"):
            d = timings[key].get(op)
            cells.append(f"{d['median']:.1f}" if isinstance(d, dict) and "median" in d else "n/a")
        print(f"{label:<16}{cells[0]:>13}{cells[1]:>16}{cells[2]:>10}{cells[3]:>9}{cells[4]:>9}")
    for key, label in (("clavel_1", "clavel 1 thread"), ("clavel_all", "clavel all cores")):
        errors: dict = {}
        for op, d in timings[key].items():
            if isinstance(d, dict) and "error" in d:
                errors.setdefault(d["error"], []).append(op)
        for message, ops in errors.items():
            print(f"  {label}, {', '.join(ops)}: {message}")


def print_floor(floor: dict, ratios_: dict) -> None:
    """The floor of each kernel and clavel's time over it, with the cost of moving the kernel's
    data alone (``memory``: its input copied into its outputs), which the floor leaves out."""
    print("\nthe floor: each kernel's square roots, divisions and polynomials (kernel_costs, this run, "
          f"best of {floor.get('rounds', 1)} runs)")
    if "error" in floor:
        print(f"  {floor['error']}")
        return
    path = floor_path(floor)
    costs = floor["paths"][path]["elementary_ns"]
    print(f"  {path}, ns per value: " + ", ".join(f"{k} {v:.2f}" for k, v in costs.items()))
    print(f"  {'':<16}{'counts per pose':<40}{'floor':>7}{'memory':>8}{'Rust':>8}{'clavel 1 thr':>14}   "
          f"{'Rust/floor':<12}{'clavel1/floor'}")
    for op, label in OPS:
        r = ratios_.get(op)
        if r is None:
            continue
        counts = ", ".join(f"{v:g} {k}" for k, v in floor["counts"][op].items() if v)
        memory = f"{r['memory_ns']:.1f}" if r.get("memory_ns") is not None else "n/a"
        print(f"  {label:<16}{counts:<40}{r['floor_ns']:>7.1f}{memory:>8}{r['rust_ns']:>8.1f}"
              f"{r['python']['ratio'] * r['floor_ns']:>14.1f}   {r['rust']['ratio']:.2f}x{'':<7}"
              f"{r['python']['ratio']:.2f}x {'PASS' if r['python']['pass'] else 'FAIL'} (<={FLOOR_TARGET:g})")


def variant_ratios(variants: dict) -> dict:
    """legs / ideal and as-built / ideal per operation (best times), the latter with its target."""
    out = {}
    for op, _ in OPS:
        ideal = variants["ideal"][op]["min"]
        built = variants["as_built"][op]["min"] / ideal
        out[op] = {"legs": {"ratio": variants["legs"][op]["min"] / ideal, "target": None},
                   "as_built": {"ratio": built, "target": AS_BUILT_TARGET, "upper": True,
                                "pass": bool(built <= AS_BUILT_TARGET)}}
    return out


def old_ratios(old: dict) -> dict:
    """This tree's kernels over the old build's, per operation: on the old build's instruction
    set and on this tree's own, with the target."""
    if "error" in old:
        return {}
    out = {}
    for op, _ in OPS:
        base = old["old"][op]["min"]
        out[op] = {key: {"ratio": old[key][op]["min"] / base, "target": OLD_TARGET, "upper": True,
                         "pass": bool(old[key][op]["min"] / base <= OLD_TARGET)} for key in ("new_same_simd", "new")}
    return out


def print_comparison(title: str, columns: dict, ratios_: dict, ratio_labels: dict) -> None:
    """A table of best ns per pose, one column per ``columns`` entry (label -> per-operation
    summaries), then the ratios ``ratios_[op][key]`` under ``ratio_labels`` (key -> label)."""
    print(f"\n{title}")
    print(f"  {'':<16}" + "".join(f"{label:>13}" for label in columns) + "   "
          + "".join(f"{label:<24}" for label in ratio_labels.values()))
    for op, label in OPS:
        cells = "".join(f"{d[op]['min']:>13.1f}" for d in columns.values())
        rs = "".join(f"{fmt_ratio(ratios_[op][key], 3, ''):<24}" for key in ratio_labels)
        print(f"  {label:<16}{cells}   {rs}")


def print_variants(variants: dict, ratios_: dict, n: int) -> None:
    """The as-built slowdown check."""
    print_comparison(f"the general model (issue 9): clavel on one thread, {n:,} poses all three robots reach "
                     "(ns per pose)", {"ideal": variants["ideal"], "as legs": variants["legs"],
                                       "as built": variants["as_built"]},
                     ratios_, {"legs": "legs/ideal", "as_built": "as-built/ideal"})


def print_old(old: dict, ratios_: dict) -> None:
    """The comparison with another build's kernels."""
    title = "against the kernels before the general model (--old), ideal robot, one thread (ns per pose)"
    if "error" in old:
        print(f"\n{title}\n  not available: {old['error']}")
        return
    same, own = f"new {old['new_same_simd']['simd']}", f"new {old['new']['simd']}"
    print_comparison(title, {f"old {old['old']['simd']}": old["old"], same: old["new_same_simd"], own: old["new"]},
                     ratios_, {"new_same_simd": f"{same}/old", "new": f"{own}/old"})


def print_checks(checks: list) -> None:
    """The agreement checks, one a line."""
    print("\nagreement with clavel (max difference over the poses)")
    for c in checks:
        if c["kind"] == "count":
            value = f"{c['value']:.0f}"
        else:
            value = f"{c['value']:.3g}"
        limit = f"{'<=' if c['kind'] != 'count' else '=='} {c['limit']:g}{' rel' if c['kind'] == 'rel' else ''}"
        note = f"   {c['note']}" if "note" in c else ""
        print(f"  {c['check']:<40}{value:>10}  {limit:<14}{'OK' if c['ok'] else 'FAIL'}{note}")


def print_map(result: dict) -> None:
    """The streamed map's result."""
    print("\nstreamed map (map_grid in a subprocess)")
    if "error" in result:
        print(f"  not available: {result['error']}")
        return
    grid = " x ".join(str(a[2]) for a in result["grid"])
    rss = result["max_rss_bytes"] / 2**20
    print(f"  grid {grid} = {result['count']:,} nodes over the reachable set's bounding box, "
          f"{result['threads']} threads")
    print(f"  {result['ns_per_pose']:.1f} ns per node ({result['elapsed_s']:.1f} s); reachable {result['reachable']:,}, "
          f"volume {result['volume_m3']:.4f} m^3 (coarse-grid estimate {result['coarse_volume_m3']:.4f})")
    print(f"  peak RSS {rss:.0f} MiB: {'PASS' if result['rss_ok'] else 'FAIL'} (< 1024 MiB)")


def coarse_volume(robot, box, nodes: int = 161) -> float:
    """The reachable volume by counting reachable cell centres of a coarse grid over ``box``."""
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    step = (hi - lo) / nodes
    axes = [lo[k] + step[k] * (np.arange(nodes) + 0.5) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    _, status = robot.ik(grid, return_status=True)
    return float(np.count_nonzero(status == 0) * np.prod(step))


def display_path(path: Path) -> str:
    """``path`` relative to the working directory when it lies below it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def main(argv=None) -> int:
    """Runs the whole benchmark; 0 whatever the ratios."""
    args = parse_args(argv)
    robot = clavel.default_robot()
    ref = NumpyDelta.like(robot)
    cc = None if args.skip_c else find_compiler()
    machine = machine_info(cc)
    cores = machine["usable_cpus"] or 1
    print(f"clavel {machine['clavel']} (kernels: {machine['clavel_simd'] or '?'}), numpy {machine['numpy']}, "
          f"{machine['cpu_model']}, {cores} cores")
    if machine["environment"]["OPENBLAS_CORETYPE"]:
        print(f"OPENBLAS_CORETYPE={machine['environment']['OPENBLAS_CORETYPE']} (left as set)")

    t0 = time.perf_counter()
    with np.errstate(all="ignore"):
        reach_box, pose_box = workspace_boxes(robot, ref)
        p, theta1 = make_poses(robot, ref, args.n, args.seed, pose_box)
    inputs = {"p": p, "theta1": theta1}
    print(f"{args.n:,} poses in {time.perf_counter() - t0:.1f} s "
          f"(uniform in [{', '.join(f'{a:.3f}' for a in pose_box[0])}] .. [{', '.join(f'{a:.3f}' for a in pose_box[1])}] m, "
          f"knee out, assembly below, margin {MARGIN:g} from singularities)")

    clavel_t, clavel_out, notes = bench_clavel(robot, inputs, args.reps)
    numpy_t, numpy_out = bench_numpy(ref, inputs, args.reps)
    numba_t, numba_out, numba_note = bench_numba(robot, inputs, args.reps)
    if numba_note:
        print(f"numba reference: {numba_note}")
    if args.skip_c:
        c_t, c_out, c_note = {}, {}, "skipped (--skip-c)"
    else:
        c_t, c_out, c_note = bench_c(robot, inputs, args.reps, cc)
    if c_note:
        print(f"C reference: {c_note}")
    for key, note in notes.items():
        print(f"clavel: {note}")

    timings = {"clavel_1": clavel_t["1"], "clavel_all": clavel_t["all"], "numpy": numpy_t, "numba": numba_t,
               "c": c_t}
    table_ratios = ratios(timings, cores)
    print_table(timings, table_ratios, args.n, args.reps, cores)
    floor = {"error": "skipped (--skip-floor)"} if args.skip_floor else run_floor()
    table_floor = floor_ratios(floor, timings)
    print_floor(floor, table_floor)
    variants, variant_n = bench_variants(robot, p, args.reps)
    table_variants = variant_ratios(variants)
    print_variants(variants, table_variants, variant_n)
    old = bench_old(args.old, inputs, args.reps) if args.old else None
    table_old = old_ratios(old) if old else None
    if old:
        print_old(old, table_old)
    checks = agreement(robot, inputs, clavel_out["1"], clavel_out["all"], numpy_out, c_out, numba_out)
    print_checks(checks)

    map_result = None
    if args.map:
        map_result = run_map(reach_box, args.map_nodes)
        if "error" not in map_result:
            map_result["coarse_volume_m3"] = coarse_volume(robot, reach_box)
        print_map(map_result)

    results = {
        "issue": "The speed, re-anchored (issue 8, part 2) and the general model's slowdown check (issue 9)",
        "config": {"n": args.n, "reps": args.reps, "seed": args.seed, "tol": TOL, "margin": MARGIN,
                   "robot": {"base_radius": robot.base_radius, "platform_radius": robot.platform_radius,
                             "upper_arm": robot.upper_arm, "forearm": robot.forearm,
                             "leg_angles": list(robot.leg_angles)},
                   "pose_box_m": [list(map(float, b)) for b in pose_box],
                   "reach_box_m": [list(map(float, b)) for b in reach_box]},
        "machine": machine,
        "ns_per_pose": timings,
        "ratios": table_ratios,
        "floor": {"kernel_costs": floor, "ratios": table_floor},
        "general_model": {"as_built": AS_BUILT, "poses": variant_n, "ns_per_pose": variants,
                          "ratios": table_variants},
        "old_kernels": None if old is None else {"ns_per_pose": old, "ratios": table_old},
        "agreement": checks,
        "notes": {**notes, **({"c": c_note} if c_note else {}), **({"numba": numba_note} if numba_note else {})},
        "map": map_result,
    }
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2, default=float) + "\n", encoding="utf-8")
    print(f"\nwrote {display_path(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
