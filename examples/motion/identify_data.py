"""Writes examples/motion/identify-industrial.csv: measurements for ``clavel identify``, made with
MuJoCo (the independent simulator, not clavel's model) on the export of the industrial robot with
the rigid rods of examples/industrial-rods-dynamics.toml.

The motion: 3 s of three sine components over 0.4 x 0.3 x 0.2 m about (0, 0, -0.9) m, 300
samples; the torques: MuJoCo's rigid-body dynamics of the closed chain (mass matrix, bias forces
and loop-closure Jacobians, the loops closed exactly) plus Gaussian noise of 0.05 N m (seed
20261223). Run from the repository's root: ``python examples/motion/identify_data.py``; then
``clavel identify --robot examples/industrial.toml --dynamics examples/industrial-rods-dynamics.toml
examples/motion/identify-industrial.csv``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import clavel
from clavel.export import to_mjcf
from clavel.motion import inverse_dynamics, load_dynamics
from clavel.motion.identify import CSV_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "motion"))
from mujoco_helpers import ClosedChain  # noqa: E402


def main() -> None:
    robot = clavel.load_robot(ROOT / "examples" / "industrial.toml")
    params = load_dynamics(ROOT / "examples" / "industrial-rods-dynamics.toml")
    t = np.linspace(0.0, 3.0, 300)[:, None]
    amp, freq, phase = np.array([0.2, 0.15, 0.1]), np.array([5.0, 7.0, 11.0]), np.array([0.0, 1.0, 2.0])
    p = np.array([0.0, 0.0, -0.9]) + amp * np.sin(freq * t + phase)
    v = amp * freq * np.cos(freq * t + phase)
    a = -amp * freq ** 2 * np.sin(freq * t + phase)
    d = inverse_dynamics(robot, params, p, v, a)           # the joint motion (the torques come from MuJoCo)
    chain = ClosedChain(to_mjcf(robot, params, home=p[0]))
    tau = np.array([chain.torques(d.theta1[k], d.theta1_dot[k], d.theta1_ddot[k])[0] for k in range(len(t))])
    tau += np.random.default_rng(20261223).normal(0.0, 0.05, tau.shape)
    rows = np.hstack([t, d.theta1, d.theta1_dot, d.theta1_ddot, tau])
    out = ROOT / "examples" / "motion" / "identify-industrial.csv"
    with open(out, "w", encoding="utf-8", newline="\n") as f:
        f.write("# made by examples/motion/identify_data.py: MuJoCo's torques (+ 0.05 N m noise) on the industrial\n"
                "# robot with the rods of examples/industrial-rods-dynamics.toml; rad, rad/s, rad/s^2, N m\n")
        f.write("t," + ",".join(CSV_COLUMNS) + "\n")
        for row in rows:
            f.write(",".join(f"{x:.10g}" for x in row) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
