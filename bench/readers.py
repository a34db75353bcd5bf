"""Benchmark: each file reader on inputs of 1 KB, 1 MB and 10 MB, showing its time linear in its
input (docs/LIMITS.md), naming the processor.

    python bench/readers.py                  # 1 KB, 1 MB, 10 MB (waypoints, G-code: 1 KB, 100 KB, 1 MB)
    python bench/readers.py --sizes 1e3,1e6  # other sizes (bytes)
    python bench/readers.py --json bench/readers-results.json

Each input is what a reader meets at that size: a robot file, firmware config, dynamics or
tolerance file followed by comment lines (the hostile files of docs/LIMITS.md were such: a robot
file and 100,000 blank lines), a grblHAL settings list with more settings lines, pose,
calibration and waypoint CSVs of more rows, a G-code program of more moves. The limits in force
are raised (``clavel.limits.override``) so that the 10 MB inputs are read, not refused.

For each reader it prints the CPU time per input (the least of ``--reps``) and per MB, and the growth from one size to the
next next to the growth of the input: linear time has a ratio of time per byte near 1 (the
"per byte" column: the time per byte at this size over that at the size before). The baseline,
measured in the same run on the same text, is the text's own ``splitlines()``: the least a line
reader does. Nothing is asserted: the exit status is 0 whatever the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
import warnings
from typing import Callable

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))

import clavel  # noqa: E402
from clavel import limits  # noqa: E402
from machine import processor  # noqa: E402


def _example(*parts: str) -> str:
    with open(os.path.join(ROOT, *parts), encoding="utf-8") as f:
        return f.read()


def _padded(head: str, line: str | Callable[[int], str], size: int) -> str:
    """``head`` followed by lines (``line``, or ``line(i)`` for i = 0, 1, ...) up to about
    ``size`` characters (at least one line)."""
    make = (lambda i: line) if isinstance(line, str) else line
    parts, total, i = [head], len(head), 0
    while total < size or i == 0:
        parts.append(make(i))
        total += len(parts[-1])
        i += 1
    return "".join(parts)


def inputs(size: int) -> dict[str, tuple[str, Callable[[str], object]]]:
    """reader -> (its input of about ``size`` bytes, the call that reads a file of it)."""
    from clavel.calibration.data import read_csv
    from clavel.calibration.tolerance import load_tolerances
    from clavel.cli._common import _read_file
    from clavel.firmware import rrf
    from clavel.motion.params import load_dynamics
    from clavel.motion.sources import read_gcode, read_waypoints
    from clavel.robotfile import load_robot_file

    comment = "# a comment line, as a config's are, of sixty-four characters..\n"
    robot = _example("examples", "default.toml")
    def rows(i: int) -> str:
        return f"{i % 97}.5,{i % 89}.25,-700.{i % 10}\n"

    def moves(i: int) -> str:
        return f"G1 X{i % 97}.5 Y{i % 89}.25 Z-1{i % 10}.0 F6000\n"

    def waypoints(i: int) -> str:
        return f"{i % 97 + 1}.5,{i % 2},-700\n"  # never the same point twice in a row
    return {
        "robot (TOML)": (_padded(robot, comment, size), load_robot_file),
        "klipper printer.cfg": (_padded(_example("examples", "klipper-printer.cfg"), comment, size), load_robot_file),
        "rrf config.g": (_padded(rrf.to_rrf(clavel.preset("default"), 250.0), comment.replace("#", ";"), size),
                         load_robot_file),
        "fluidnc config.yaml": (_padded(_example("examples", "fluidnc-config.yaml"), comment, size), load_robot_file),
        "grblhal settings": (_padded(_example("examples", "grblhal-settings.txt"), "$100=3200.000\n", size),
                             load_robot_file),
        "dynamics": (_padded(_example("python", "clavel", "presets", "dynamics", "default.toml"), comment, size),
                     load_dynamics),
        "tolerances": (_padded('units = { length = "mm", angle = "deg" }\n[tolerances]\nforearm = 0.1\n', comment,
                               size), load_tolerances),
        "pose CSV": (_padded("x_mm,y_mm,z_mm\n", rows, size), lambda p: _read_file(p, ("x", "y", "z"))),
        "calibration CSV": (_padded("x_mm,y_mm,z_mm\n", rows, size), lambda p: read_csv(p, "probe")),
        "waypoint CSV": (_padded("x_mm,y_mm,z_mm\n", waypoints, size), read_waypoints),
        "G-code": (_padded("G21\nG90\n", moves, size), lambda p: read_gcode(p, feed=0.1)),
    }


#: The readers that build a motion path as they read (a segment per line): 10 MB of them is minutes
#: of CPU, so they are timed on smaller inputs (--slow-sizes).
SLOW = ("waypoint CSV", "G-code")


def time_call(call: Callable[[], object], reps: int) -> float:
    """The least CPU time of ``reps`` calls (CPU time, not wall time: the readers run on one
    thread, and the machine may be shared)."""
    best = float("inf")
    for _ in range(reps):
        start = time.process_time()
        call()
        best = min(best, time.process_time() - start)
    return best


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1e3,1e6,1e7", help="input sizes in bytes, comma-separated")
    p.add_argument("--slow-sizes", default="1e3,1e5,1e6",
                   help="the sizes of the readers that build a path (waypoints, G-code: some 30 and 12 us a byte)")
    p.add_argument("--reps", type=int, default=3, help="repetitions (best of; 1 for inputs over 2 MB)")
    p.add_argument("--json", default=None)
    p.add_argument("--readers", default=None, help="only these readers (comma-separated names as printed)")
    args = p.parse_args()
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    slow = [int(float(s)) for s in args.slow_sizes.split(",")]
    results: dict[str, list[dict[str, float]]] = {}
    scratch = tempfile.mkdtemp(prefix="clavel-bench-readers-")
    path = os.path.join(scratch, "input")
    print(f"processor: {processor()}; Python {platform.python_version()}; CPU time, the least of {args.reps} "
          f"(1 over 2 MB)")
    print(f"{'reader':<22} {'bytes':>10} {'seconds':>9} {'MB/s':>7} {'per byte':>8} {'x splitlines':>12}", flush=True)
    big = max(sizes + slow) * 2
    with limits.override(config_bytes=big, data_bytes=big), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, (text, read) in inputs(1000).items():  # the first call imports what a reader needs
            with open(path, "w", encoding="utf-8", newline="") as f:
                f.write(text)
            read(path)
        for name in inputs(1000):
            if args.readers and name not in args.readers.split(","):
                continue
            rows = results.setdefault(name, [])
            for size in (slow if name in SLOW else sizes):
                text, read = inputs(size)[name]
                with open(path, "w", encoding="utf-8", newline="") as f:
                    f.write(text)
                reps = args.reps if size <= 2_000_000 else 1
                t = time_call(lambda: read(path), reps)
                base = time_call(lambda: text.splitlines(), reps)
                rows.append({"bytes": len(text), "seconds": t, "baseline": base})
                r, i = rows[-1], len(rows) - 1
                mb_s = r["bytes"] / r["seconds"] / 1e6
                growth = "" if i == 0 else \
                    f"{(r['seconds'] / r['bytes']) / (rows[i - 1]['seconds'] / rows[i - 1]['bytes']):8.2f}"
                print(f"{name:<22} {r['bytes']:>10,} {r['seconds']:>9.4f} {mb_s:>7.2f} {growth:>8} "
                      f"{r['seconds'] / r['baseline']:>12.0f}", flush=True)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"processor": processor(), "python": platform.python_version(), "results": results}, f,
                      indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
