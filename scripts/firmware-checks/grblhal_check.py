#!/usr/bin/env python3
"""clavel against grblHAL's own delta kinematics (kinematics/delta.c), run in grblHAL's Simulator.

Build the Simulator with the delta kinematics first (grblhal-build.sh), then:

    python3 scripts/firmware-checks/grblhal_check.py --sim BUILD/grblHAL_sim [--robot FILE] [--poses N]

The robot's settings ($641-$644, a grblHAL settings list, or any robot file through
``clavel convert --to grblhal``) are sent to the Simulator with $640 (segment length) large, so
that every G1 move is one block, and 10^6 steps per radian (without $646-$648: no angle range,
the Simulator not being homed); then N moves to poses drawn in the
robot's reachable workspace (knee out, singularity measure >= 0.1). The Simulator's block file
holds each block's motor targets in steps: they are compared with ``clavel ik --convention
grblhal`` (the command line, its radians) times 10^6, rounded. Prints the largest difference in
steps and exits 1 when it exceeds --max-steps (2: grblHAL computes in float). Not part of the test suite: grblHAL is not on the
package registries.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

STEPS_PER_RAD = 1_000_000


def settings_of(robot_file: Path) -> str:
    """The robot's grblHAL settings: the file itself when it is a settings list, else
    ``clavel convert --to grblhal`` of it."""
    from clavel.robotfile import load_robot_file

    if load_robot_file(robot_file).format == "grblhal":
        return robot_file.read_text(encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "clavel", "convert", "--robot", str(robot_file), "--to", "grblhal"],
                          capture_output=True, text=True, check=True)
    return done.stdout


def poses(settings: str, count: int, seed: int) -> np.ndarray:
    """Reachable poses in grblHAL's frame (mm), knee out, singularity measure >= 0.1."""
    import clavel
    from clavel.firmware import grblhal

    robot = grblhal.from_grblhal(settings).without_limits()
    conv = clavel.conventions.convention("grblhal")
    rng = np.random.default_rng(seed)
    reach = robot.upper_arm + robot.forearm
    found = []
    while sum(len(f) for f in found) < count:
        p = np.column_stack([rng.uniform(-0.5, 0.5, 4000) * reach, rng.uniform(-0.5, 0.5, 4000) * reach,
                             rng.uniform(-1.0, -0.2, 4000) * reach])
        a = robot.analyse(p, "out")
        keep = (np.asarray(a.status) == 0) & (np.asarray(a.measure) >= 0.1)
        found.append(conv.p_to_position(p[keep]) * 1000.0)
    return np.concatenate(found)[:count]


def geometry(settings: str) -> list[str]:
    """The geometry's lines of a settings list ($641-$645; no angle range, $646-$648)."""
    lines = []
    for raw in settings.splitlines():
        line = raw.split("(")[0].split(";")[0].strip()
        if line.split("=")[0] in ("$641", "$642", "$643", "$644", "$645"):
            lines.append(line)
    return lines


def run_simulator(sim: Path, settings: str, targets: np.ndarray, timeout: float) -> np.ndarray:
    """The motor targets (steps, (N, 3)) of the blocks the Simulator executes for G1 moves to
    ``targets`` (mm)."""
    lines = ["$X", *geometry(settings)]
    lines += ["$640=1000", *(f"${k}={STEPS_PER_RAD}" for k in (100, 101, 102)),
              *(f"${k}=100000" for k in (110, 111, 112)), *(f"${k}=1000" for k in (120, 121, 122)),
              "G90 G21"]
    lines += [f"G1 X{x:.6f} Y{y:.6f} Z{z:.6f} F5000" for x, y, z in targets]
    with tempfile.TemporaryDirectory() as work:
        block = Path(work) / "block.out"
        gcode = "\n".join(lines) + "\n"
        proc = subprocess.Popen([str(sim), "-t", "0", "-n", "-s", "step.out", "-b", str(block)],
                                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=work,
                                text=True)
        assert proc.stdin is not None
        proc.stdin.write(gcode)
        proc.stdin.flush()
        start = time.monotonic()
        rows: list[list[float]] = []
        while time.monotonic() - start < timeout:
            time.sleep(0.5)
            if block.exists():
                rows = [[float(v) for v in line.split(",")[:3]] for line in block.read_text().splitlines()
                        if line.strip() and not line.startswith("#")]
                if len(rows) >= len(targets):
                    break
        proc.kill()
        proc.wait()
    if len(rows) < len(targets):
        raise SystemExit(f"the Simulator executed {len(rows)} of {len(targets)} moves in {timeout:g} s")
    return np.asarray(rows[:len(targets)])


def clavel_steps(robot_file: Path, settings: str, targets: np.ndarray) -> np.ndarray:
    """``clavel ik --convention grblhal`` of the targets (its radians) times 10^6, rounded."""
    with tempfile.TemporaryDirectory() as work:
        robot = Path(work) / "settings.txt"
        robot.write_text("\n".join(geometry(settings)) + "\n", encoding="utf-8")
        poses_csv = Path(work) / "poses.csv"
        np.savetxt(poses_csv, targets, delimiter=",", header="x_grblhal_mm,y_grblhal_mm,z_grblhal_mm", comments="",
                   fmt="%.6f")
        done = subprocess.run([sys.executable, "-m", "clavel", "ik", "--robot", str(robot), "--convention", "grblhal",
                               "--angles", "rad", "--input", str(poses_csv), "--format", "csv"],
                              capture_output=True, text=True)
        if done.returncode not in (0, 1):
            raise SystemExit(done.stderr)
        rows = [line.split(",") for line in done.stdout.strip().splitlines()[1:]]
    angles = np.array([[float(v) for v in row[3:6]] for row in rows])
    return np.rint(angles * STEPS_PER_RAD)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sim", type=Path, required=True, help="the built grblHAL_sim")
    parser.add_argument("--robot", type=Path, default=Path("examples/grblhal-settings.txt"),
                        help="a grblHAL settings list or a robot file (default: examples/grblhal-settings.txt)")
    parser.add_argument("--poses", type=int, default=40)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds to wait for the Simulator")
    parser.add_argument("--max-steps", type=float, default=2.0,
                        help="the largest difference passed (default 2: grblHAL computes in single precision)")
    args = parser.parse_args()
    settings = settings_of(args.robot)
    targets = poses(settings, args.poses, args.seed)
    firmware = run_simulator(args.sim, settings, targets, args.timeout)
    ours = clavel_steps(args.robot, settings, targets)
    diff = np.abs(firmware - ours)
    worst = float(np.max(diff))
    print(f"{args.robot}: {len(targets)} moves; grblHAL's block targets vs clavel ik --convention grblhal at "
          f"{STEPS_PER_RAD:,} steps/rad: largest difference {worst:g} steps ({worst / STEPS_PER_RAD:.1e} rad), "
          f"mean {float(np.mean(diff)):.3f}")
    return 0 if worst <= args.max_steps else 1


if __name__ == "__main__":
    sys.exit(main())
