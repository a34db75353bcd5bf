"""The C library's speed against Klipper's rotary-delta formula, per call, in one run.

    python bench/ffi/run.py                       # 20000 poses, best of 41 repetitions
    python bench/ffi/run.py --cache DIR --reps 101  # keep the poses between runs

What it measures, naming the processor: on the example printer (examples/klipper-printer.cfg),
poses drawn uniformly from its certified envelope, the time per leg of

* Klipper's arm angle (bench/ffi/klipper_formula.c: Klipper's formula in double, no checks),
* ``clavel_leg_angle_f64`` (one leg, Klipper's callback shape, with every check: finite input,
  reachability, joint limits, the robot struct's validity),
* ``clavel_ik_f64`` (three legs per call; its time divided by 3),
* and the f32 twins,

compiled with gcc -O2 (the C) and cargo's release profile (the library), linked statically, and
the ratios to the formula. Many short repetitions (the poses fit in the cache), each timing
every function in turn, and the best of each: on a shared machine the other loads then cost a
repetition, not the result. Before timing, it checks that the library and the formula give the
same angles (the largest difference is reported). It never fails on the numbers; the results go
to bench/ffi/results.json.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "bench"))  # machine.py

import clavel  # noqa: E402
from clavel.analysis import envelope  # noqa: E402
from clavel.firmware import klipper  # noqa: E402
from machine import processor  # noqa: E402


def inside(env: "envelope.Envelope", n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points drawn uniformly from the envelope (rejection sampling in its bounding box)."""
    good = env.rout > env.rin
    r_max = float(np.max(np.where(good, env.rout, 0.0)))
    z_lo, z_hi = env.z_range
    z_hi += env.dz
    out: list[np.ndarray] = []
    total = 0
    while total < n:
        c = rng.uniform([-r_max, -r_max, z_lo], [r_max, r_max, z_hi], size=(4 * n, 3))
        keep = c[np.asarray(env.contains(c), bool)]
        out.append(keep)
        total += len(keep)
    return np.concatenate(out)[:n]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=20_000)
    ap.add_argument("--reps", type=int, default=41)
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--json", default=str(HERE / "results.json"))
    ap.add_argument("--cache", default=None, help="a folder keeping the sampled poses between runs")
    args = ap.parse_args()
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        print("bench/ffi: no C compiler (gcc or cc) found", file=sys.stderr)
        return 2

    cfg_path = ROOT / "examples" / "klipper-printer.cfg"
    cfg = klipper.read_klipper(cfg_path)
    robot, height = klipper.from_klipper(cfg)
    cached = pathlib.Path(args.cache) / f"speed-poses-{args.n}-{args.seed}.npy" if args.cache else None
    if cached is not None and cached.is_file():
        p = np.load(cached)
    else:
        p = inside(envelope(robot), args.n, np.random.default_rng(args.seed))
        if cached is not None:
            cached.parent.mkdir(parents=True, exist_ok=True)
            np.save(cached, p)
    k = klipper.p_to_klipper_position_mm(p, height)
    # The same points in both frames: clavel's of Klipper's, so that both see one pose.
    p = klipper.klipper_position_mm_to_p(k, height)

    subprocess.run(["cargo", "build", "-p", "clavel-ffi", "--release"], cwd=ROOT, check=True)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    with tempfile.TemporaryDirectory() as tmp:
        exe = pathlib.Path(tmp) / "speed"
        subprocess.run([cc, "-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-I", str(ROOT / "crates/clavel-ffi/include"),
                        "-I", str(HERE), str(HERE / "speed.c"), str(HERE / "klipper_formula.c"),
                        str(target / "release" / "libclavel.a"), "-lm", "-o", str(exe)], check=True)
        poses = pathlib.Path(tmp) / "poses.bin"
        head = [float(cfg.shoulder_radius_mm), float(height), float(cfg.upper_arm_length_mm),
                float(cfg.lower_arm_length_mm), 0.0, *map(float, cfg.angles_deg)]
        poses.write_bytes(struct.pack("<9d", *head, float(len(p))) + p.astype("<f8").tobytes()
                          + k.astype("<f8").tobytes())
        done = subprocess.run([str(exe), str(poses), str(args.reps)], capture_output=True, text=True, check=True)
    res = json.loads(done.stdout)
    ns = res["ns_per_leg"]
    base = ns["klipper_formula"]
    res["ratio_to_klipper_formula"] = {name: v / base for name, v in ns.items()}
    res.update(processor=processor(), printer="examples/klipper-printer.cfg", cc=pathlib.Path(cc).name,
               poses_from="its certified envelope (clavel.analysis.envelope, default table)",
               clavel=clavel.__version__)
    pathlib.Path(args.json).write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    print(f"processor: {res['processor']}; {res['poses']} poses, best of {res['reps']}; "
          f"largest angle difference library - formula: {res['max_angle_difference']:.2e} rad")
    print(f"{'per leg':28s} {'ns':>8s} {'x formula':>10s}")
    for name, v in ns.items():
        print(f"{name:28s} {v:8.2f} {v / base:10.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
