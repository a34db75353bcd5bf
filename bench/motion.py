"""Benchmark: the simplified inverse dynamics along a path of 10^6 samples.

    python bench/motion.py             # 10^6 samples, best of 5
    python bench/motion.py --n 100000  # fewer

One row: clavel.motion.inverse_dynamics (IK in the Rust core, then clavel's numpy kernel in chunks
of 8192 samples) on the industrial preset along a smooth 3D motion, next to the same model written
the way a numpy user would (one vectorised pass over the whole arrays, np.linalg.solve for the
forearm forces), in the same run. Prints the processor, the times and the ratio; never fails on
the numbers. Run with clavel importable (pip install . or PYTHONPATH=python).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import clavel
from clavel.motion import inverse_dynamics
from clavel.motion.params import preset_dynamics
from machine import processor


def wobble(n: int):
    t = np.linspace(0.0, 10.0, n)[:, None]
    A, w, ph = np.array([0.12, 0.09, 0.06]), np.array([2.0, 3.0, 5.0]), np.array([0.0, 1.0, 2.0])
    p = np.array([0.0, 0.0, -0.9]) + A * np.sin(w * t + ph)
    return p, A * w * np.cos(w * t + ph), -A * w * w * np.sin(w * t + ph)


def numpy_reference(robot, params, p, v, a):
    """The same model as a numpy user writes it: whole-array passes, a 3x3 solve per sample."""
    theta = robot.ik(p)
    legs = robot.legs
    tau = np.empty_like(theta)
    d_all, n_all, thd, thdd = [], [], [], []
    for i, leg in enumerate(legs):
        x, _, z = leg.frame()
        c, s = np.cos(theta[:, i:i + 1]), np.sin(theta[:, i:i + 1])
        e, n = c * x + s * z, c * z - s * x
        d = p + np.asarray(leg.platform_joint) - np.asarray(leg.shoulder) - leg.upper_arm * e
        dn = np.sum(d * n, axis=1)
        rate = np.sum(d * v, axis=1) / (leg.upper_arm * dn)
        w = v - leg.upper_arm * rate[:, None] * n
        acc = (np.sum(d * a, axis=1) + leg.upper_arm * rate ** 2 * np.sum(d * e, axis=1) + np.sum(w * w, axis=1)) \
            / (leg.upper_arm * dn)
        d_all.append(d)
        n_all.append(n)
        thd.append(rate)
        thdd.append(acc)
    D = np.stack(d_all, axis=1)                       # (N, 3 legs, 3)
    F = params.moving_mass * (a - params.gravity)
    g = np.linalg.solve(np.transpose(D, (0, 2, 1)), F[:, :, None])[:, :, 0]   # sum_i g_i d_i = F
    upper = np.array([leg.upper_arm for leg in legs])
    I, K = params.arm_inertia(upper), params.arm_moment(upper)
    for i in range(3):
        dn = np.sum(D[:, i] * n_all[i], axis=1)
        tau[:, i] = I[i] * thdd[i] - K[i] * (n_all[i] @ params.gravity) + upper[i] * dn * g[:, i]
    return tau


def best(f, reps: int) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10 ** 6)
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    robot, params = clavel.preset("industrial"), preset_dynamics("industrial")
    p, v, a = wobble(args.n)
    ours = inverse_dynamics(robot, params, p, v, a).torque
    ref = numpy_reference(robot, params, p, v, a)
    agree = float(np.abs(ours - ref).max())
    t_clavel = best(lambda: inverse_dynamics(robot, params, p, v, a), args.reps)
    t_numpy = best(lambda: numpy_reference(robot, params, p, v, a), max(1, args.reps // 2))
    print(f"processor: {processor()}, threads: {clavel.get_num_threads()}")
    print(f"inverse dynamics along a path, {args.n} samples (industrial preset), best of {args.reps}:")
    print(f"  clavel.motion.inverse_dynamics  {t_clavel:.3f} s  ({t_clavel / args.n * 1e9:.0f} ns/sample)")
    print(f"  numpy, whole arrays             {t_numpy:.3f} s  ({t_numpy / args.n * 1e9:.0f} ns/sample)")
    print(f"  ratio numpy / clavel            {t_numpy / t_clavel:.2f}")
    print(f"  largest torque difference       {agree:.2e} N m")


if __name__ == "__main__":
    main()
