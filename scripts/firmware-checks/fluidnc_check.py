#!/usr/bin/env python3
"""clavel against FluidNC's own parallel_delta kinematics (FluidNC/src/Kinematics/ParallelDelta.cpp),
compiled alone with g++ (FluidNC's host build needs downloads).

    python3 scripts/firmware-checks/fluidnc_check.py --fluidnc-src CHECKOUT [--robot CONFIG] [--poses N]

The harness takes from ParallelDelta.cpp, as they are, its constants (sqrt3, tan30, ...) and the
bodies of delta_calcAngleYZ, transform_cartesian_to_motors and motors_to_cartesian, and puts them
in a stand-in class holding the config's rf, f, re, e and up_degrees (FluidNC 4) with the homed
offset at 0; logging is dropped. It answers, for each pose (FluidNC's frame, mm), whether FluidNC
accepts it and its motor positions (degrees), and the forward transform of those.

Compared, on N poses drawn about the robot's reach: ``clavel ik --robot CONFIG --convention
fluidnc`` (the command line, degrees) with FluidNC's motors where both accept (largest difference
in degrees; FluidNC computes in float), which poses each accepts (FluidNC's test is theta >
up_degrees - 1: the 1 degree of slack clavel does not take is counted apart), and FluidNC's
forward transform of its motors with the pose (mm). Exits 1 on a pose clavel accepts and FluidNC
refuses, or a difference beyond --max-deg / --max-mm. Not part of the test suite: FluidNC is not
on the package registries.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

SOURCE = Path("FluidNC/src/Kinematics/ParallelDelta.cpp")

PRELUDE = r"""
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define log_warn(x) do {} while (0)
#define log_debug(x) do {} while (0)
#define log_info(x) do {} while (0)
#define log_error(x) do {} while (0)
typedef uint8_t axis_t;
enum { X_AXIS = 0, Y_AXIS = 1, Z_AXIS = 2, A_AXIS = 3, MAX_N_AXIS = 6 };
struct Axes { static axis_t _numberAxis; };
axis_t Axes::_numberAxis = 3;
static void copyArray(float* d, const float* s, int n) { for (int i = 0; i < n; i++) d[i] = s[i]; }
static void subtractArray(float* d, const float* s, int n) { for (int i = 0; i < n; i++) d[i] -= s[i]; }
static void multiplyArray(float* d, float m, int n) { for (int i = 0; i < n; i++) d[i] *= m; }
namespace Kinematics {
class ParallelDelta {
public:
    float rf, f, re, e, _up_degrees;
    float _mpos_offset[3] = { 0 };
    bool delta_calcAngleYZ(float x0, float y0, float z0, float& theta);
    bool transform_cartesian_to_motors(float* motors, float* cartesian);
    void motors_to_cartesian(float* cartesian, float* motors, axis_t n_axis);
    inline float pos_to_radians(float pos) { return pos * (M_PI / 180.0); }
    inline float radians_to_pos(float radians) { return radians * (180.0 / M_PI); }
};
"""

MAIN = r"""
}  // namespace Kinematics
int main(int argc, char** argv) {
    Kinematics::ParallelDelta k;
    k.rf = atof(argv[1]); k.f = atof(argv[2]); k.re = atof(argv[3]); k.e = atof(argv[4]); k._up_degrees = atof(argv[5]);
    float p[3];
    while (scanf("%f %f %f", &p[0], &p[1], &p[2]) == 3) {
        float motors[MAX_N_AXIS] = { 0 }, back[MAX_N_AXIS] = { 0 };
        bool ok = k.transform_cartesian_to_motors(motors, p);
        k.motors_to_cartesian(back, motors, 3);
        printf("%d %.9g %.9g %.9g %.9g %.9g %.9g\n", ok ? 1 : 0, motors[0], motors[1], motors[2], back[0], back[1], back[2]);
    }
    return 0;
}
"""


def function_body(text: str, name: str) -> str:
    """``... ParallelDelta::name(...) { ... }`` of the source, braces matched."""
    m = re.search(r"^[ \t]*[\w:&*<> ]+ParallelDelta::" + name + r"\s*\([^)]*\)\s*\{", text, re.M)
    if m is None:
        raise SystemExit(f"{SOURCE}: no ParallelDelta::{name}")
    depth, i = 0, m.end() - 1
    while True:
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
        if depth == 0:
            return text[m.start():i]


def harness(src: Path, work: Path) -> Path:
    text = (src / SOURCE).read_text(encoding="utf-8")
    constants = re.search(r"^[ \t]*// trigonometric constants.*?(?=^\s*$)", text, re.M | re.S)
    if constants is None:
        raise SystemExit(f"{SOURCE}: no trigonometric constants")
    body = "\n".join(function_body(text, n) for n in ("delta_calcAngleYZ", "transform_cartesian_to_motors",
                                                       "motors_to_cartesian"))
    body = re.sub(r"\n\s*// Non-transformed axes\n\s*for \(; axis < n_axis; axis\+\+\) \{[^}]*\}", "\n", body)
    code = PRELUDE + constants.group(0) + "\n" + body + MAIN
    (work / "harness.cpp").write_text(code, encoding="utf-8")
    exe = work / "harness"
    subprocess.run(["g++", "-O2", "-std=c++17", "-o", str(exe), str(work / "harness.cpp")], check=True)
    return exe


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fluidnc-src", type=Path, required=True, help="a checkout of FluidNC")
    parser.add_argument("--robot", type=Path, default=Path("examples/fluidnc-config.yaml"),
                        help="a FluidNC 4 config.yaml (default: examples/fluidnc-config.yaml)")
    parser.add_argument("--poses", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--max-deg", type=float, default=1e-3, help="the largest angle difference passed")
    parser.add_argument("--max-mm", type=float, default=1e-2, help="the largest forward difference passed (mm)")
    args = parser.parse_args()

    from clavel.firmware import fluidnc

    cfg = fluidnc.read_fluidnc(args.robot)
    if cfg.generation != "4":
        raise SystemExit(f"{args.robot} is {cfg.said}: the check follows FluidNC 4's code")
    rng = np.random.default_rng(args.seed)
    reach = float(cfg.crank_mm + cfg.linkage_mm)
    poses = np.column_stack([rng.uniform(-0.6, 0.6, args.poses) * reach, rng.uniform(-0.6, 0.6, args.poses) * reach,
                             rng.uniform(-1.0, -0.15, args.poses) * reach])
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        exe = harness(args.fluidnc_src, work)
        out = subprocess.run([str(exe), *(str(v) for v in (cfg.crank_mm, cfg.base_triangle_mm, cfg.linkage_mm,
                                                            cfg.end_effector_triangle_mm, cfg.up_degrees))],
                             input="".join(f"{x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in poses), capture_output=True,
                             text=True, check=True).stdout
        firmware = np.array([[float(v) for v in line.split()] for line in out.splitlines()])
        csv = work / "poses.csv"
        np.savetxt(csv, poses, delimiter=",", header="x_fluidnc_mm,y_fluidnc_mm,z_fluidnc_mm", comments="",
                   fmt="%.6f")
        done = subprocess.run([sys.executable, "-m", "clavel", "ik", "--robot", str(args.robot), "--convention",
                               "fluidnc", "--input", str(csv), "--format", "csv"], capture_output=True, text=True)
        if done.returncode not in (0, 1):
            raise SystemExit(done.stderr)
    rows = [line.split(",") for line in done.stdout.strip().splitlines()[1:]]
    ours = np.array([[float(v) for v in row[3:6]] for row in rows])
    ours_ok = np.array([row[-1] == "ok" for row in rows])
    fw_ok = firmware[:, 0] == 1
    motors, back = firmware[:, 1:4], firmware[:, 4:7]
    up = float(cfg.up_degrees)
    both = ours_ok & fw_ok
    lowest = np.min(motors, axis=1)
    slack = ~ours_ok & fw_ok & (lowest > up - 1) & (lowest < up)
    wrong = ours_ok & ~fw_ok
    other = ~ours_ok & fw_ok & ~slack
    deg = float(np.max(np.abs(motors[both] - ours[both]))) if both.any() else float("nan")
    mm = float(np.max(np.linalg.norm(back[both] - poses[both], axis=1))) if both.any() else float("nan")
    print(f"{args.robot} ({cfg.said}): {len(poses)} poses; both accept {int(both.sum())}, both refuse "
          f"{int((~ours_ok & ~fw_ok).sum())}, FluidNC alone accepts {int(slack.sum())} within its 1 deg of slack "
          f"above up_degrees {up:g} and {int(other.sum())} otherwise, clavel alone accepts {int(wrong.sum())}")
    print(f"  motors: largest difference {deg:.3g} deg; FluidNC's forward of its motors: {mm:.3g} mm from the pose")
    return 0 if not wrong.any() and not other.any() and deg <= args.max_deg and mm <= args.max_mm else 1


if __name__ == "__main__":
    sys.exit(main())
