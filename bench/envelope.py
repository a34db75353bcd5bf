"""The certified envelope: its cost and what it keeps, and the campaign that checks its promise.

    python bench/envelope.py                 # default robot, 48 x 48 table, 10^7 points
    python bench/envelope.py --points 1e8    # the 10^8-point campaign (docs/ANALYSIS.md)
    python bench/envelope.py --preset long-arm --slabs 32 --sectors 32

It reports, naming the processor, in one run:
* the certificate's time on one core (clavel.set_num_threads(1)) and its number of proven cells;
* Table::contains and Table::clip per call in Rust (crates/clavel-core/examples/envelope_bench.rs),
  next to the scalar inverse kinematics ik::theta1 of the same points measured in the same run;
* the volume the envelope keeps: against a dense Monte Carlo of the region the promise describes
  (reachable, singularity measure >= 0.05, condition <= the bound), judged by the independent
  model of tests/reference.py (every such point, connected to the home pose or not: an upper
  bound of the connected region), and the share of it the cylinder and the box keep;
* the campaign: --points random points, every one the envelope contains checked by the
  reference model (false-inside must be 0), and --moves random moves from inside, each clip
  point inside and 1e-6 m further along outside.
It never fails on the numbers; results go to bench/envelope-results.json.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import clavel  # noqa: E402
import reference as ref  # noqa: E402
from clavel.analysis import envelope  # noqa: E402
from machine import processor  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default="default")
    ap.add_argument("--condition-max", type=float, default=5.0)
    ap.add_argument("--slabs", type=int, default=48)
    ap.add_argument("--sectors", type=int, default=48)
    ap.add_argument("--max-level", type=int, default=2)
    ap.add_argument("--points", type=float, default=1e7)
    ap.add_argument("--moves", type=float, default=1e6)
    ap.add_argument("--mc", type=float, default=4e6, help="Monte-Carlo points for the volume")
    ap.add_argument("--json", default=str(ROOT / "bench" / "envelope-results.json"))
    ap.add_argument("--skip-rust", action="store_true")
    args = ap.parse_args()
    robot = clavel.preset(args.preset)
    kappa, mu = args.condition_max, clavel.MEASURE_MIN
    out: dict = {"processor": processor(), "preset": args.preset, "condition_max": kappa, "measure_min": mu,
                 "slabs": args.slabs, "sectors": args.sectors, "max_level": args.max_level}
    print(f"processor: {out['processor']}; robot {args.preset}; condition <= {kappa:g}, measure >= {mu:g}")

    clavel.set_num_threads(1)
    t = time.perf_counter()
    env = envelope(robot, condition_max=kappa, slabs=args.slabs, sectors=args.sectors, max_level=args.max_level)
    out["certificate_s_one_core"] = time.perf_counter() - t
    clavel.set_num_threads(None)
    out["leaves"] = len(env.certificate)
    out["envelope_volume_m3"] = env.volume
    out["certified_volume_m3"] = env.certified_volume
    out["kept_of_certified"] = env.volume / env.certified_volume
    print(f"certificate: {out['certificate_s_one_core']:.1f} s on one core, {out['leaves']} proven cells, "
          f"envelope {env.volume:.5f} m^3 = {out['kept_of_certified']:.1%} of the {env.certified_volume:.5f} m^3 "
          f"proven")

    if not args.skip_rust and robot.is_ideal:
        rust = subprocess.run(
            ["cargo", "run", "--quiet", "--release", "-p", "clavel-core", "--example", "envelope_bench", "--",
             *(repr(float(v)) for v in (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm)),
             str(min(args.slabs, 16)), str(min(args.sectors, 16)), repr(kappa), repr(env.z0),
             repr(env.z0 + env.dz * env.slabs), repr(env.rho_max), "1"],
            cwd=ROOT, capture_output=True, text=True)
        if rust.returncode == 0:
            r = json.loads(rust.stdout.strip().splitlines()[-1])
            out["rust"] = r
            print(f"Rust, per call: contains {r['contains_ns']:.1f} ns, clip {r['clip_ns']:.0f} ns; "
                  f"ik::theta1 of the same points {r['ik_theta1_ns']:.1f} ns "
                  f"(contains / ik = {r['contains_ns'] / r['ik_theta1_ns']:.2f})")
        else:
            print("Rust timing skipped:", rust.stderr.strip().splitlines()[-1:] or rust.returncode)

    # The volume kept, against a dense Monte Carlo of the promised region (reference model).
    rng = np.random.default_rng(2026)
    z_lo, z_hi = env.z0, env.z0 + env.dz * env.slabs
    rmax = env.rho_max
    n_mc = int(args.mc)
    good = 0
    inside_mc = 0
    for start in range(0, n_mc, 500_000):
        m = min(500_000, n_mc - start)
        rr = rmax * np.sqrt(rng.random(m))
        ph = rng.uniform(0, 2 * math.pi, m)
        p = np.stack([rr * np.cos(ph), rr * np.sin(ph), rng.uniform(z_lo, z_hi, m)], -1)
        good += int(ref.certified_ok(robot, p, kappa, mu).sum())
        inside_mc += int(env.contains(p).sum())
    cyl_volume = math.pi * rmax * rmax * (z_hi - z_lo)
    region = good / n_mc * cyl_volume
    out["region_volume_m3"] = region
    out["kept"] = env.volume / region if region > 0 else math.nan
    out["cylinder_share"] = env.cylinder().volume / region
    out["box_share"] = env.box().volume / region
    print(f"region (reference, {n_mc:.0e} points): {region:.5f} m^3; the envelope keeps {out['kept']:.1%}, "
          f"its cylinder {out['cylinder_share']:.1%}, its box {out['box_share']:.1%}")

    # The campaign: every point the envelope contains keeps the promise.
    n = int(args.points)
    false_inside = 0
    inside = 0
    t = time.perf_counter()
    for start in range(0, n, 1_000_000):
        m = min(1_000_000, n - start)
        rr = rmax * np.sqrt(rng.random(m))
        ph = rng.uniform(0, 2 * math.pi, m)
        p = np.stack([rr * np.cos(ph), rr * np.sin(ph), rng.uniform(z_lo, z_hi, m)], -1)
        c = env.contains(p)
        inside += int(c.sum())
        false_inside += int((~ref.certified_ok(robot, p[c], kappa, mu)).sum())
    out["points"] = n
    out["points_inside"] = inside
    out["false_inside"] = false_inside
    print(f"campaign: {n:.0e} points, {inside} inside, false-inside {false_inside} "
          f"({time.perf_counter() - t:.0f} s)")

    # clip on random moves from inside.
    k = int(args.moves)
    bad_clip = 0
    for start in range(0, k, 200_000):
        m = min(200_000, k - start)
        rr = rmax * np.sqrt(rng.random(4 * m))
        ph = rng.uniform(0, 2 * math.pi, 4 * m)
        p = np.stack([rr * np.cos(ph), rr * np.sin(ph), rng.uniform(z_lo, z_hi, 4 * m)], -1)
        p0 = p[env.contains(p)][:m]
        p1 = p0 + rng.normal(size=p0.shape) * 0.3
        q = env.clip(p0, p1)
        whole = np.all(q == p1, axis=1)
        d = (p1 - p0) / np.linalg.norm(p1 - p0, axis=1, keepdims=True)
        # Cut moves leave the envelope within 1e-6 m after q (sampled every 1e-8 m: a move may
        # graze a cell's corner and re-enter within that micrometre).
        cut_q, cut_d = q[~whole], d[~whole]
        left = np.zeros(len(cut_q), bool)
        for s in np.linspace(1e-8, 1e-6, 100):
            left |= ~env.contains(cut_q + s * cut_d)
        bad_clip += int((~env.contains(q)).sum()) + int((~left).sum())
        bad_clip += int((~ref.certified_ok(robot, q, kappa, mu)).sum())
    out["moves"] = k
    out["clip_failures"] = bad_clip
    print(f"clip: {k:.0e} moves, failures {bad_clip}")
    pathlib.Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
