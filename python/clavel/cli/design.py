"""``clavel compare`` (robots side by side) and ``clavel design`` (choose the robot for a job,
docs/DESIGN.md)."""

from __future__ import annotations

import argparse
import json
import math
import os
from typing import Any, TextIO

from ._common import EXIT_OK, UsageError, _Parser, _stage

_COMPARE_EPILOG = """\
examples:
  clavel compare examples/desktop.toml examples/long-arm.toml
  clavel compare examples/*.toml --format json --condition-max 4"""


def add_compare_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``compare`` subcommand to ``sub``."""
    c = sub.add_parser("compare", help="robots side by side: volumes, usable volume, inscribed shapes, GCI, "
                                       "worst condition, torques, cycle time",
                       description="Analyses each robot file as `clavel workspace` does (the workspace volume, "
                                   "its usable part, the certified envelope and its largest cylinder and box) and "
                                   "adds Gosselin and Angeles' global conditioning index (the mean of 1/kappa of "
                                   "d theta1/d p over the reachable volume), the worst condition number over the "
                                   "volume clear of singularities and, for a file with a [dynamics] table, the "
                                   "25/305/25 mm pick-and-place cycle's time and torques.",
                       epilog=_COMPARE_EPILOG)
    c.add_argument("robots", nargs="+", metavar="ROBOT.toml", help="robot files (docs/ROBOT-FILES.md)")
    c.add_argument("--format", choices=("table", "json"), default="table",
                   help="table (default): one column per robot; json: a list with one object per robot")
    c.add_argument("--condition-max", type=float, default=5.0, metavar="K",
                   help="the condition-number bound of the usable volume and the certified envelope (default: 5)")
    c.add_argument("--measure-min", type=float, default=0.05, metavar="M",
                   help="the singularity margin of the envelope and of the worst condition (default: 0.05)")
    c.add_argument("--cells", type=int, default=128, metavar="N",
                   help="grid cells along the workspace's longest edge for the volumes (default: 128)")
    c.add_argument("--gci-cells", type=int, default=64, metavar="N",
                   help="grid cells along the longest edge for the GCI and the worst condition (default: 64)")
    c.add_argument("--slabs", type=int, default=24, metavar="N", help="the certified envelope's slabs (default: 24)")
    c.add_argument("--sectors", type=int, default=24, metavar="N",
                   help="the certified envelope's sectors, a multiple of 4 (default: 24)")
    c.set_defaults(_parser=c)


def _json_safe(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _run_compare(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..design.compare import compare_robot, format_table
    from ..robotfile import load_robot

    if not args.condition_max > 1.0:
        raise UsageError(f"--condition-max must be > 1 (a condition number), got {args.condition_max}")
    if not 0.0 < args.measure_min < 1.0:
        raise UsageError(f"--measure-min must be in (0, 1), got {args.measure_min}")
    for opt, v, least in (("--cells", args.cells, 8), ("--gci-cells", args.gci_cells, 4), ("--slabs", args.slabs, 1)):
        if v < least:
            raise UsageError(f"{opt} must be at least {least}, got {v}")
    if args.sectors < 4 or args.sectors % 4:
        raise UsageError(f"--sectors must be a positive multiple of 4, got {args.sectors}")
    say = _stage(err)
    robots = [(load_robot(path), path) for path in args.robots]  # every file read before the long work
    rows = []
    for robot, path in robots:
        name = robot.name or os.path.splitext(os.path.basename(path))[0]
        say(f"analysing {name}")
        rows.append(compare_robot(robot, name, condition_max=args.condition_max, measure_min=args.measure_min,
                                  cells=args.cells, gci_cells=args.gci_cells, slabs=args.slabs,
                                  sectors=args.sectors, dynamics=robot.dynamics))
    if args.format == "json":
        out.write(json.dumps(_json_safe(rows), indent=2, allow_nan=False) + "\n")
    else:
        out.write(format_table(rows))
    return EXIT_OK
