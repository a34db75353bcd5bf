"""``clavel tolerance``: what the manufacturing tolerances of a robot cost in accuracy over its
workspace, linearised (worst case and RMS), with the ranking of the tolerances, and optionally
checked by Monte Carlo (``clavel.calibration.tolerance``, docs/CALIBRATION.md)."""

from __future__ import annotations

import argparse
import csv
import io
import json
from typing import TextIO

import numpy as np

from ._common import (EXIT_OK, UsageError, _add_robot_options, _choice, _emit, _format_from_extension, _metavar,
                      _Parser, _read_file, _robot, _stage)
from ._common import _json_safe

_FORMATS = ("text", "json", "csv")
_EPILOG = """\
examples:
  clavel tolerance --robot my-delta.toml --tolerances tolerances.toml
  clavel tolerance --preset desktop --tolerances tolerances.toml --format csv --output map.csv
  clavel tolerance --robot my-delta.toml --tolerances tolerances.toml --monte-carlo 500

A tolerance file (TOML):
  units = { length = "mm", angle = "deg" }
  distribution = "uniform"      # or "normal": the tolerance is 3 standard deviations
  [tolerances]                  # every leg, independently
  upper_arm = 0.05
  forearm = 0.1
  zero_offset = 0.02
  shoulder_offset = [0.1, 0.1, 0.05]
  axis_tilt = [0.05, 0.05]
  [tolerances.legs.2]           # one leg
  forearm = 0.3"""


def add_tolerance_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``tolerance`` subcommand to ``sub``."""
    t = sub.add_parser("tolerance", help="the position error that manufacturing tolerances cause over the workspace",
                       description="The position error of the robot built within the tolerances, commanded by its "
                                   "nominal model, at each point of a grid of the usable workspace (or --points): "
                                   "the linearised worst case (sum of |J_k| t_k) and RMS, and which tolerance "
                                   "matters most. --monte-carlo N checks them with N sampled robots.",
                       epilog=_EPILOG)
    _add_robot_options(t)
    t.add_argument("--tolerances", metavar="FILE", required=True, help="the tolerance file (TOML)")
    t.add_argument("--points", metavar="FILE", help="the target points (CSV x,y,z or .npy, in --units); default a grid")
    t.add_argument("--units", type=_choice("length unit", ("mm", "m")), default="mm", metavar="{mm,m}",
                   help="unit of --points and of the output (default: mm)")
    t.add_argument("--grid", type=int, default=9, metavar="N", help="the grid's nodes per axis (default: 9)")
    t.add_argument("--condition-max", type=float, default=5.0, metavar="K",
                   help="the grid covers the workspace where the condition number stays within K (default: 5)")
    t.add_argument("--monte-carlo", type=int, default=0, metavar="N", help="also sample N robots and compare")
    t.add_argument("--seed", type=int, default=0, help="the Monte Carlo seed (default: 0)")
    t.add_argument("--format", type=_choice("format", _FORMATS), default=None, metavar=_metavar(_FORMATS),
                   help="text (default), json, or csv (the map: one row per point)")
    t.add_argument("--output", metavar="FILE", help="write to FILE instead of stdout")
    t.add_argument("--report", metavar="FILE.html", help="also write an HTML page: the error map and the ranking")
    t.set_defaults(_parser=t)


def _run_tolerance(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..calibration.tolerance import load_tolerances, monte_carlo, tolerance_analysis

    if args.grid < 2:
        raise UsageError(f"--grid must be at least 2, got {args.grid}")
    if not args.condition_max >= 1.0:
        raise UsageError(f"--condition-max must be >= 1 (a condition number), got {args.condition_max}")
    if args.monte_carlo < 0:
        raise UsageError(f"--monte-carlo must be >= 0, got {args.monte_carlo}")
    robot, _ = _robot(args)
    tolerances, distribution = load_tolerances(args.tolerances)
    scale = 1e3 if args.units == "mm" else 1.0
    points = None
    if args.points:
        points = _read_file(args.points, ("x", "y", "z")).values / scale
    say = _stage(err)
    say("tolerance analysis")
    res = tolerance_analysis(robot, tolerances, points, distribution=distribution, n=args.grid,
                             condition_max=args.condition_max)
    mc = None
    if args.monte_carlo:
        say(f"Monte Carlo, {args.monte_carlo} robots")
        mc = monte_carlo(robot, tolerances, res.points, args.monte_carlo, distribution=distribution, seed=args.seed)
    fmt = args.format or _format_from_extension(args.output) or "text"
    u = args.units
    if fmt == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        head = [f"x_{u}", f"y_{u}", f"z_{u}", f"worst_{u}", f"worst_x_{u}", f"worst_y_{u}", f"worst_z_{u}", f"rms_{u}"]
        cols = [res.points * scale, (res.worst * scale)[:, None], res.worst_axis * scale, (res.rms * scale)[:, None]]
        if mc is not None:
            head += [f"mc_rms_{u}", f"mc_max_{u}"]
            cols += [(mc.rms * scale)[:, None], (mc.max * scale)[:, None]]
        w.writerow(head)
        w.writerows(np.concatenate(cols, axis=1).tolist())
        text = buf.getvalue()
    elif fmt == "json":
        d = {"distribution": distribution, "units": u,
             "worst": {"max": res.worst.max() * scale, "mean": res.worst.mean() * scale},
             "rms": {"max": res.rms.max() * scale, "mean": res.rms.mean() * scale},
             "ranking": [{"name": n, "share": s, "largest": lg * scale} for n, s, lg in res.ranking()],
             "points": (res.points * scale).tolist(), "worst_per_point": (res.worst * scale).tolist(),
             "rms_per_point": (res.rms * scale).tolist()}
        if mc is not None:
            d["monte_carlo"] = {"samples": args.monte_carlo, "rms_per_point": (mc.rms * scale).tolist(),
                                "max_per_point": (mc.max * scale).tolist()}
        text = json.dumps(_json_safe(d), indent=2, allow_nan=False) + "\n"
    else:
        text = res.summary()
        if mc is not None:
            ratio = mc.rms / res.rms
            text += (f"\nMonte Carlo, {args.monte_carlo} robots: RMS |e| / linearised RMS from {ratio.min():.3f} to "
                     f"{ratio.max():.3f}; largest sampled |e| {mc.max.max() * 1e3:.4g} mm "
                     f"(linearised worst case {res.worst.max() * 1e3:.4g} mm)\n")
    _emit(text, args.output, out)
    if args.report:
        from ..report import build_tolerance_report

        build_tolerance_report(res, robot).write(args.report)
        err.write(f"clavel: wrote {args.report}\n")
    return EXIT_OK
