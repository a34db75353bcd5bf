"""The accuracy of the C library's f32 functions against its f64 ones, over the certified envelope
of every robot of the conformance vectors (the presets, the robot as built, the example
printers) and over the rest of their reachable workspace.

    python bench/ffi/f32_accuracy.py                  # 20000 poses inside, 20000 outside, per robot
    python bench/ffi/f32_accuracy.py --n 100000 --cache /some/dir

Per robot: the certified envelope (``clavel.analysis.envelope``, default table), poses drawn
uniformly from it and from the reachable rest of the workspace's bounding box (knee out, below
the base), each rounded to float (the f32 input, also read by the f64 functions). The C program
bench/ffi/f32_accuracy.c solves each pose in f32 and f64: the inverse kinematics (angle error,
rad), the direct kinematics of the f64 angles rounded to float (position error, m) and the one-leg
angle. Reported: the largest errors inside the envelope, where the f32 functions answer
CLAVEL_NEAR_SINGULAR (in condition number and singularity measure, from the f64 analysis), and
the errors outside the envelope by decade of the condition number of J = J_theta^-1 J_p. The
target (issue 19): at most 1 um and 1 urad wherever an f32 function answers CLAVEL_OK. It never
fails on the numbers; the results go to bench/ffi/f32-results.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
from typing import Any, Optional

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "python"))

from clavel import conformance  # noqa: E402
from clavel.analysis import envelope  # noqa: E402
from clavel.analysis.workspace import bounding_box  # noqa: E402

OK, NEAR = 0, 4
LENGTH_BOUND = 1e-6
ANGLE_BOUND = 1e-6


def sample(robot: Any, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(inside, outside): float-representable poses in the envelope, and reachable ones (knee
    out) in the workspace's bounding box outside it."""
    env = envelope(robot)
    good = env.rout > env.rin
    inside: list[np.ndarray] = []
    total = 0
    if good.any():
        r_max = float(np.max(np.where(good, env.rout, 0.0)))
        z_lo, z_hi = env.z_range
        z_hi += env.dz
        while total < n:
            c = rng.uniform([-r_max, -r_max, z_lo], [r_max, r_max, z_hi], size=(4 * n, 3))
            c = c.astype(np.float32).astype(np.float64)
            keep = c[np.asarray(env.contains(c), bool)]
            inside.append(keep)
            total += len(keep)
    lo, hi = bounding_box(robot, "below")
    outside: list[np.ndarray] = []
    total = 0
    for _ in range(50):
        c = rng.uniform(lo, hi, size=(4 * n, 3)).astype(np.float32).astype(np.float64)
        _, status = robot.ik(c, 0, return_status=True)
        keep = c[(status == 0) & ~np.asarray(env.contains(c), bool)]
        outside.append(keep)
        total += len(keep)
        if total >= n:
            break
    ins = np.concatenate(inside)[:n] if inside else np.zeros((0, 3))
    return ins, np.concatenate(outside)[:n]


def run_c(exe: pathlib.Path, entry: dict[str, Any], poses: np.ndarray, tmp: pathlib.Path,
          ungated: bool = False) -> Optional[np.ndarray]:
    """The C program's rows for ``poses`` (None when the library refuses the f32 robot)."""
    path = tmp / "poses.json"
    path.write_text(json.dumps({"legs": entry["legs"], "limits": entry["limits"], "branch": 0,
                                "poses": [[float(v) for v in q] for q in poses]}), encoding="utf-8")
    done = subprocess.run([str(exe), str(path)] + (["ungated"] if ungated else []), capture_output=True, text=True)
    if done.returncode == 2 and "refused" in done.stderr:
        return None
    if done.returncode != 0:
        raise RuntimeError(f"f32_accuracy failed: {done.stderr}")
    rows: np.ndarray = np.loadtxt(done.stdout.splitlines(), ndmin=2) if done.stdout.strip() else np.zeros((0, 8))
    return rows


def thresholds(rows: np.ndarray, cond: np.ndarray, leg_measure: np.ndarray) -> dict[str, Any]:
    """From the ungated errors: the least leg measure above which every f32 inverse kinematics
    answer is within ANGLE_BOUND, and the largest condition number below which (above that
    measure) every f32 direct kinematics answer is within LENGTH_BOUND."""
    ik_ok = (rows[:, 0] == OK) & (rows[:, 1] == OK)
    fk_ok = (rows[:, 3] == OK) & (rows[:, 4] == OK)
    bad_ik = ik_ok & (rows[:, 2] > ANGLE_BOUND)
    bad_fk = fk_ok & (rows[:, 5] > LENGTH_BOUND)
    out: dict[str, Any] = {"ik_over_bound": int(bad_ik.sum()), "fk_over_bound": int(bad_fk.sum()),
                           "ik_max_error_rad": float(rows[ik_ok, 2].max()) if ik_ok.any() else 0.0,
                           "fk_max_error_m": float(rows[fk_ok, 5].max()) if fk_ok.any() else 0.0}
    # The largest leg measure among the inverse kinematics answers over the bound: a floor above it holds.
    out["ik_over_bound_leg_measure_max"] = float(leg_measure[bad_ik].max()) if bad_ik.any() else 0.0
    out["fk_over_bound_condition_min"] = float(cond[bad_fk].min()) if bad_fk.any() else math.inf
    out["fk_over_bound_leg_measure_max"] = float(leg_measure[bad_fk].max()) if bad_fk.any() else 0.0
    for name, sel in (("ik", ik_ok), ("fk", fk_ok)):
        err = rows[:, 2] if name == "ik" else rows[:, 5]
        bins = []
        for lo, hi in ((0.0, 1e-3), (1e-3, 1e-2), (1e-2, 0.05), (0.05, 0.2), (0.2, 1.01)):
            b = sel & (leg_measure >= lo) & (leg_measure < hi)
            bins.append({"leg_measure": [lo, hi], "poses": int(b.sum()), "max_error": float(err[b].max()) if b.any() else 0.0})
        out[f"{name}_by_leg_measure"] = bins
    return out


def summarise(rows: np.ndarray, cond: np.ndarray, measure: np.ndarray) -> dict[str, Any]:
    i64, i32, ik_err = rows[:, 0], rows[:, 1], rows[:, 2]
    f64, f32, fk_err = rows[:, 3], rows[:, 4], rows[:, 5]
    leg32, leg_err = rows[:, 6], rows[:, 7]
    both_ik = (i64 == OK) & (i32 == OK)
    both_fk = (f64 == OK) & (f32 == OK)
    near = (i64 == OK) & ((i32 == NEAR) | (f32 == NEAR) | (leg32 == NEAR))

    def mx(a: np.ndarray) -> float:
        return float(a.max()) if a.size else 0.0

    out: dict[str, Any] = {
        "poses": int(len(rows)),
        "ik_max_error_rad": mx(ik_err[both_ik]), "fk_max_error_m": mx(fk_err[both_fk]),
        "leg_angle_max_error_rad": mx(leg_err[leg_err >= 0]),
        "ik_answered": int(both_ik.sum()), "fk_answered": int(both_fk.sum()),
        "near_singular": int(near.sum()),
        "other_status_differences": int(((i64 != i32) & (i32 != NEAR)).sum() + ((f64 >= 0) & (f64 != f32) & (f32 != NEAR)).sum()),
        "over_bound": int((both_ik & (ik_err > ANGLE_BOUND)).sum() + (both_fk & (fk_err > LENGTH_BOUND)).sum()
                          + ((leg_err >= 0) & (leg_err > ANGLE_BOUND)).sum()),
        "condition_max": mx(cond[np.isfinite(cond)]),
        "measure_min": float(measure.min()) if measure.size else math.nan,
    }
    if near.any():
        out["near_singular_condition_min"] = float(cond[near].min())
        out["near_singular_measure_max"] = float(measure[near].max())
    answered = both_ik & both_fk
    if answered.any():
        out["answered_condition_max"] = mx(cond[answered & np.isfinite(cond)])
        out["answered_measure_min"] = float(measure[answered].min())
    # By decade of the condition number: the largest errors where f32 answered, and the share it refused.
    decades = []
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.floor(np.log10(np.where(np.isfinite(cond), cond, 1e300)))
    for k in sorted(set(d[np.isfinite(d)].astype(int).tolist())):
        sel = d == k
        decades.append({"condition_from": 10.0 ** k, "poses": int(sel.sum()),
                        "ik_max_error_rad": mx(ik_err[sel & both_ik]), "fk_max_error_m": mx(fk_err[sel & both_fk]),
                        "near_singular": int((sel & near).sum())})
    out["by_condition_decade"] = decades
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--cache", default=None, help="a folder keeping the sampled poses between runs")
    ap.add_argument("--json", default=str(HERE / "f32-results.json"))
    ap.add_argument("--sample-only", action="store_true", help="only fill the --cache (no C library needed)")
    args = ap.parse_args()
    if args.sample_only:
        if not args.cache:
            print("bench/ffi: --sample-only needs --cache", file=sys.stderr)
            return 2
        for index, (name, robot, _, _) in enumerate(conformance.robots()):
            path = pathlib.Path(args.cache) / f"{name}-{args.n}-{args.seed}.npz"
            if not path.is_file():
                inside, outside = sample(robot, args.n, np.random.default_rng([args.seed, index]))
                path.parent.mkdir(parents=True, exist_ok=True)
                np.savez(path, inside=inside, outside=outside)
                print(f"{name}: {len(inside)} inside, {len(outside)} outside", flush=True)
        return 0
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        print("bench/ffi: no C compiler (gcc or cc) found", file=sys.stderr)
        return 2
    subprocess.run(["cargo", "build", "-p", "clavel-ffi", "--release"], cwd=ROOT, check=True)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    results: dict[str, Any] = {"bounds": {"length_m": LENGTH_BOUND, "angle_rad": ANGLE_BOUND}, "robots": {}}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = pathlib.Path(tmp_name)
        exe = tmp / "f32_accuracy"
        subprocess.run([cc, "-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "crates/clavel-ffi/include"),
                        "-I", str(ROOT / "tests/c"), str(HERE / "f32_accuracy.c"), str(ROOT / "tests/c/json.c"),
                        str(target / "release" / "libclavel.a"), "-lm", "-o", str(exe)], check=True)
        for index, (name, robot, paper, firmware) in enumerate(conformance.robots()):
            cached = pathlib.Path(args.cache) / f"{name}-{args.n}-{args.seed}.npz" if args.cache else None
            if cached is not None and cached.is_file():
                data = np.load(cached)
                inside, outside = data["inside"], data["outside"]
            else:
                inside, outside = sample(robot, args.n, np.random.default_rng([args.seed, index]))
                if cached is not None:
                    cached.parent.mkdir(parents=True, exist_ok=True)
                    np.savez(cached, inside=inside, outside=outside)
            entry = conformance._robot_entry(name, robot, paper, firmware)
            res: dict[str, Any] = {}
            refused = False
            for where, poses in (("inside", inside), ("outside", outside)):
                if not len(poses):
                    continue
                an = robot.analyse(poses, 0)
                rows = run_c(exe, entry, poses, tmp)
                ungated = run_c(exe, entry, poses, tmp, ungated=True)
                if rows is None or ungated is None:
                    refused = True
                    break
                res[where] = summarise(rows, an.condition, an.measure)
                res[where]["ungated"] = thresholds(ungated, an.condition, an.leg_measure_min)
            if refused:
                results["robots"][name] = {"refused": "clavel_robot_from_legs_f32 refuses the robot rounded to float"}
                print(f"{name:16s} the f32 robot is refused", flush=True)
                continue
            results["robots"][name] = res
            i, o = res["inside"], res["outside"]
            print(f"{name:16s} inside {i['poses']:6d}: ik {i['ik_max_error_rad']:.2e} rad, fk {i['fk_max_error_m']:.2e} m, "
                  f"near-singular {i['near_singular']}, over bound {i['over_bound']} | outside {o['poses']:6d}: "
                  f"ik {o['ik_max_error_rad']:.2e}, fk {o['fk_max_error_m']:.2e}, near-singular {o['near_singular']}, "
                  f"over bound {o['over_bound']}", flush=True)
            for where in ("inside", "outside"):
                u = res[where]["ungated"]
                print(f"{'':16s} ungated {where}: ik max {u['ik_max_error_rad']:.2e} rad ({u['ik_over_bound']} over, "
                      f"leg measure <= {u['ik_over_bound_leg_measure_max']:.3g}), fk max {u['fk_max_error_m']:.2e} m "
                      f"({u['fk_over_bound']} over, condition >= {u['fk_over_bound_condition_min']:.3g}, "
                      f"leg measure <= {u['fk_over_bound_leg_measure_max']:.3g})", flush=True)
    sys.path.insert(0, str(HERE))
    from run import processor  # noqa: E402

    results["processor"] = processor()
    pathlib.Path(args.json).write_text(json.dumps(results, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
