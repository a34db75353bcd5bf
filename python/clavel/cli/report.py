"""``clavel report``: the self-contained HTML report of the paper's analysis for a robot
(``clavel.report``)."""

from __future__ import annotations

import argparse
import html
import os
from typing import TYPE_CHECKING, Callable, Optional, TextIO, cast

from ..robot import Delta
from ..conventions import CONVENTIONS
from ._common import (EXIT_OK, UsageError, _add_convention_options, _add_robot_options, _Parser,
                      _robot_file, _shoulder_height, _stage, _units)

if TYPE_CHECKING:
    from ..motion.params import DynamicParams
    from ..report import ReportBuilder

_EPILOG = """\
examples:
  clavel report                                # clavel-report.html for the default robot
  clavel report --preset desktop --output desktop.html
  clavel report --robot my-delta.toml --quick
  clavel report --robot printer.cfg --convention klipper   # the bed drawn, results on the bed too"""


def add_report_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``report`` subcommand to ``sub``."""
    rp = sub.add_parser("report", help="a self-contained HTML report of the paper's analysis for a robot",
                        description="Writes one HTML file (figures embedded, opens offline): the robot and its "
                                    "conventions, the architectural check, the Jacobians at the home pose, the "
                                    "paper's singular postures, the workspace and its slices with the singular "
                                    "loci, the inscribed cylinder and box, and the paper's claims checked for "
                                    "this robot.",
                        epilog=_EPILOG)
    _add_robot_options(rp)
    _add_convention_options(rp, what="the printer's frame section (klipper, rrf: the bed drawn, heights above it)")
    rp.add_argument("--output", metavar="FILE", default="clavel-report.html",
                    help="the HTML file to write (default: clavel-report.html)")
    rp.add_argument("--condition-max", type=float, default=5.0, metavar="K",
                    help="the condition-number bound of the usable workspace (default: 5)")
    rp.add_argument("--quick", action="store_true", help="coarser grids: faster, less accurate")
    rp.add_argument("--dynamics", metavar="FILE",
                    help="inertial parameters (a dynamics file, docs/DYNAMICS.md) for the motion and motor-sizing "
                         "section; by default the robot file's [dynamics] table, or the preset's parameters")
    rp.set_defaults(_parser=rp)


#: Why a robot file's report has no motion section, and what to give for one.
_NO_DYNAMICS = ("this robot has no dynamic parameters, so the report has no motion and motor-sizing section; give "
                "--dynamics FILE (a [dynamics] table, e.g. examples/industrial-dynamics.toml; docs/DYNAMICS.md) or "
                "put a [dynamics] table in the robot file")


def _dynamics_of(args: argparse.Namespace, robot: Delta) -> DynamicParams | None:
    """The inertial parameters for the report's motion section: --dynamics FILE, else the robot
    file's [dynamics] table, else the preset's (None when there are none: no section)."""
    from ..motion.params import load_dynamics, preset_dynamics

    if args.dynamics:
        return load_dynamics(args.dynamics)
    if robot.dynamics is not None:
        return cast("DynamicParams", robot.dynamics)  # Delta.dynamics: a robot file's DynamicParams
    if args.robot is None:
        return preset_dynamics(args.preset or "default")
    return None


def _run_report(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..report import build_report

    if not (args.condition_max >= 1.0):
        raise UsageError(f"--condition-max must be >= 1 (a condition number), got {args.condition_max}")
    f = _robot_file(args)
    robot, name = f.robot, f.name
    title = name or os.path.basename(args.robot)
    frame = None
    conv = CONVENTIONS[args.convention]
    if args.convention == "clavel" and f.format in ("klipper", "rrf"):
        conv = CONVENTIONS[f.format]  # a printer's config: its own frame
    if conv.bed_frame:
        from ..report.printer import printer_frame

        frame = printer_frame(robot, conv.name, _shoulder_height(args, f, conv, _units(args, f)), f.format)
    elif args.shoulder_height is not None:
        raise UsageError(f"--shoulder-height is for the bed frames (--convention klipper or rrf), "
                         f"not --convention {conv.name}")
    params = _dynamics_of(args, robot)
    extra: list[Callable[[ReportBuilder], Optional[tuple[str, str]]]] = []
    if params is not None:
        from ..motion.report import report_section

        extra.append(report_section(params))
    else:
        err.write(f"clavel: note: {_NO_DYNAMICS}\n")
        extra.append(lambda builder: ("Motion and motor sizing", f"<p>Not shown: {html.escape(_NO_DYNAMICS)}.</p>"))
    if frame is not None:
        from ..report.printer import printer_section

        extra.insert(0, printer_section(frame))
        for note in frame.assumed:
            err.write(f"clavel: note: {note}\n")
    report = build_report(robot, title, quick=args.quick, condition_max=args.condition_max, progress=_stage(err),
                          extra_sections=extra, bed_z=None if frame is None else frame.bed_z,
                          assumed=() if frame is None else frame.assumed)
    path = report.write(args.output)
    err.write(f"clavel: wrote {path.resolve()}\n")
    return EXIT_OK
