"""``clavel compare`` (robots side by side) and ``clavel design`` (choose the robot for a job,
docs/DESIGN.md)."""

from __future__ import annotations

import argparse
import json
import os
from typing import Any, TextIO

from ._common import EXIT_OK, UsageError, _json_safe, _Parser, _stage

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


_DESIGN_EPILOG = """\
examples:
  clavel design --spec examples/design-pick-place.toml --output cell.parquet
  clavel design --spec job.toml --output job.parquet --workers 8
  clavel design --spec job.toml --output job.parquet --scheduler tcp://10.0.0.5:8786
Running the same command again on the same output resumes an interrupted run."""


def add_design_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``design`` subcommand to ``sub``."""
    d = sub.add_parser("design", help="choose the robot for a job: search, check, write the best robot files",
                       description="Reads a design problem (docs/DESIGN.md: the required region, its condition "
                                   "bound and singularity margin, the design variables and their bounds, the "
                                   "objectives, the search), screens designs (a Sobol sweep on Dask, or NSGA-II "
                                   "or CMA-ES), promotes the best to a finer check, the certified envelope and the "
                                   "motion cycle, prints them and writes their robot files. Every screened design "
                                   "is in the Parquet dataset --output. Exit status 1 when no design passes.",
                       epilog=_DESIGN_EPILOG)
    d.add_argument("--spec", required=True, metavar="JOB.toml", help="the design problem file")
    d.add_argument("--output", default="designs.parquet", metavar="DIR",
                   help="the Parquet dataset (a directory) of every screened design (default: designs.parquet)")
    d.add_argument("--robots", metavar="DIR",
                   help="where to write the feasible promoted designs' robot files (default: OUTPUT's name + -robots)")
    d.add_argument("--workers", type=int, metavar="N", help="local Dask worker processes (default: one per CPU)")
    d.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster of this scheduler instead")
    d.add_argument("--designs", type=int, metavar="N", help="designs to screen or evaluate (default: the file's)")
    d.add_argument("--seed", type=int, metavar="S", help="the search's seed (default: the file's)")
    d.add_argument("--format", choices=("table", "json"), default="table", help="how to print the designs")
    d.add_argument("--report", metavar="PAGE.html",
                   help="also write the report page: the Pareto front (SVG), the promoted designs and the first "
                        "feasible design's full report (docs/DESIGN.md, \"The report page\")")
    d.add_argument("--report-quick", action="store_true", help="the report's coarser grids (a faster page)")
    d.set_defaults(_parser=d)


def _run_design(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    import dataclasses

    from ..design.pipeline import run_design
    from ..design.problem import load_problem
    from ..robotfile import dump_robot
    from ._common import EXIT_NO, _Progress

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {args.workers}")
    if args.designs is not None and args.designs < 1:
        raise UsageError(f"--designs must be at least 1, got {args.designs}")
    if args.seed is not None and args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    if args.workers is not None and args.scheduler is not None:
        raise UsageError("--workers starts a local cluster; --scheduler names an existing one: give one of them")
    if args.report_quick and not args.report:
        raise UsageError("--report-quick needs --report PAGE.html")
    if args.report and os.path.isdir(args.report):
        raise UsageError(f"--report {args.report}: a directory; name the HTML file to write")
    problem = load_problem(args.spec)
    changes: dict[str, Any] = {}
    if args.designs is not None:
        changes["designs"] = args.designs
    if args.seed is not None:
        changes["seed"] = args.seed
    if changes:
        problem = dataclasses.replace(problem, search=dataclasses.replace(problem.search, **changes))
    say = _stage(err)
    bar = _Progress("design screening", problem.search.designs, err, unit="designs", threshold=0)
    evaluated, promoted = run_design(problem, args.output, workers=args.workers, scheduler=args.scheduler, say=say,
                                     progress=lambda done, total: bar.update(done))
    bar.close()
    robots_dir = args.robots or (args.output.rstrip("/\\").removesuffix(".parquet") + "-robots")
    rows = []
    written = 0
    for k, p in enumerate(promoted):
        row = p.row(problem)
        row["rank"] = k + 1
        if p.feasible:
            written += 1
            os.makedirs(robots_dir, exist_ok=True)
            path = os.path.join(robots_dir, f"design-{written}.toml")
            dump_robot(p.robot(problem), path, ("mm", "deg"), name=f"{problem.name} design {written}")
            row["robot_file"] = path
        rows.append(row)
    import json as _json
    with open(os.path.join(args.output, "promoted.json"), "w") as f:
        f.write(_json.dumps(_json_safe(rows), indent=2, allow_nan=False) + "\n")
    if args.format == "json":
        out.write(_json.dumps(_json_safe(rows), indent=2, allow_nan=False) + "\n")
    else:
        out.write(_design_table(problem, rows, len(evaluated)))
    if args.report:
        if written:
            from ..design.report import design_report
            say("writing the report page")
            design_report(problem, evaluated, promoted, quick=args.report_quick).write(args.report)
            err.write(f"clavel: wrote the report page {args.report}\n")
        else:
            err.write("clavel: no report page: no design passes every check\n")
    if written:
        err.write(f"clavel: wrote {written} robot file(s) to {robots_dir}\n")
        return EXIT_OK
    err.write("clavel: no design passes every check\n")
    return EXIT_NO


def _design_table(problem: Any, rows: list[dict[str, Any]], screened: int) -> str:
    head = (f"{problem.name}: {screened} designs screened, {len(rows)} promoted "
            f"(objectives: {', '.join(problem.objectives)})\n")
    cols = ["rank", "R mm", "r mm", "a mm", "b mm", "GCI", "worst cond", "measure", "a+b mm", "R+a mm", "cycle s",
            "peak N m", "feasible"]
    lines = []
    for r in rows:
        def f(x: Any, fmt: str, scale: float = 1.0) -> str:
            return "-" if x is None else format(float(x) * scale, fmt)
        lines.append([str(r["rank"]), f(r["base_radius"], ".1f", 1e3), f(r["platform_radius"], ".1f", 1e3),
                      f(r["upper_arm"], ".1f", 1e3), f(r["forearm"], ".1f", 1e3), f(r["gci"], ".4f"),
                      f(r["worst_condition"], ".3f"), f(r["measure_min"], ".3f"), f(r["size"], ".1f", 1e3),
                      f(r["footprint"], ".1f", 1e3), f(r["cycle_time"], ".3f"), f(r["peak_torque"], ".2f"),
                      "yes" if r["feasible"] else f"no: {r['reason']}"])
    widths = [max(len(c), *(len(line[i]) for line in lines)) if lines else len(c) for i, c in enumerate(cols)]
    text = head + "  ".join(c.rjust(w) for c, w in zip(cols, widths)) + "\n"
    for line in lines:
        text += "  ".join(v.rjust(w) for v, w in zip(line, widths)) + "\n"
    return text
