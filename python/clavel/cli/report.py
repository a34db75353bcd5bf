"""``clavel report``: the self-contained HTML report of the paper's analysis for a robot
(``clavel.report``)."""

from __future__ import annotations

import argparse
import html
import os
from typing import TYPE_CHECKING, TextIO, cast

from ..robot import Delta
from ._common import EXIT_OK, UsageError, _add_robot_options, _Parser, _robot, _stage

if TYPE_CHECKING:
    from ..motion.params import DynamicParams

_EPILOG = """\
examples:
  clavel report                                # clavel-report.html for the default robot
  clavel report --preset desktop --output desktop.html
  clavel report --robot my-delta.toml --quick"""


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
    robot, name = _robot(args)
    title = name or os.path.basename(args.robot)
    params = _dynamics_of(args, robot)
    extra = []
    if params is not None:
        from ..motion.report import report_section

        extra.append(report_section(params))
    else:
        err.write(f"clavel: note: {_NO_DYNAMICS}\n")
        extra.append(lambda builder: ("Motion and motor sizing", f"<p>Not shown: {html.escape(_NO_DYNAMICS)}.</p>"))
    report = build_report(robot, title, quick=args.quick, condition_max=args.condition_max, progress=_stage(err),
                          extra_sections=extra)
    path = report.write(args.output)
    err.write(f"clavel: wrote {path.resolve()}\n")
    return EXIT_OK
