"""``clavel view``: the live 3D view in the browser (``clavel.view``; docs/VIEW.md)."""

from __future__ import annotations

import argparse
import os
import time
from typing import TextIO

from ..conventions import CONVENTIONS
from ._common import EXIT_OK, UsageError, _add_convention_options, _add_robot_options, _Parser, _robot_file, _shoulder_height, _units

_EPILOG = """\
examples:
  clavel view                                  # the default robot, opened in the browser
  clavel view --preset desktop --payload 0.5
  clavel view --robot my-delta.toml --port 8090 --no-browser
  clavel view --robot printer.cfg --convention klipper   # the bed drawn, the platform also on the bed"""


def add_view_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``view`` subcommand to ``sub``."""
    vp = sub.add_parser("view", help="a live 3D view of the robot in the browser",
                        description="Serves a live 3D view of the robot on this machine and opens it in the "
                                    "browser: drag the platform or set the motor angles, read the angles, "
                                    "Jacobians, singularity class and torques, and switch on the workspace "
                                    "boundary, a conditioning slice, the singular loci and the inscribed "
                                    "cylinder and box. Runs until Ctrl-C.",
                        epilog=_EPILOG)
    _add_robot_options(vp)
    _add_convention_options(vp, what="the platform's second readout (klipper, rrf: the bed drawn, z up from it)")
    vp.add_argument("--host", default="127.0.0.1",
                    help="the address to serve on (default: 127.0.0.1, this machine only; 0.0.0.0 for every "
                         "interface)")
    vp.add_argument("--port", type=int, default=8080,
                    help="the port (default: 8080; the next free one if taken; 0: any free port)")
    vp.add_argument("--no-browser", action="store_true", help="do not open a browser, only print the address")
    vp.add_argument("--payload", type=float, default=1.0, metavar="KG",
                    help="the payload of the torque readout, kg (default: 1)")
    vp.add_argument("--near-condition", type=float, default=10.0, metavar="K",
                    help="mark a pose near a singularity above this condition number of J (default: 10); a pose "
                         "whose singularity measure is below 0.05 (clavel.MEASURE_MIN) is marked whatever its "
                         "condition number")
    vp.add_argument("--duration", type=float, default=None, metavar="SECONDS",
                    help="stop after this long (default: run until Ctrl-C)")
    vp.set_defaults(_parser=vp)


def _run_view(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    if not (args.near_condition >= 1.0):
        raise UsageError(f"--near-condition must be >= 1 (a condition number), got {args.near_condition}")
    if not (args.payload >= 0.0):
        raise UsageError(f"--payload must be >= 0 kg, got {args.payload}")
    if not 0 <= args.port <= 65535:
        raise UsageError(f"--port must be 0-65535, got {args.port}")
    if args.duration is not None and not args.duration >= 0.0:
        raise UsageError(f"--duration must be >= 0 s, got {args.duration}")
    f = _robot_file(args)
    robot, name = f.robot, f.name
    title = name or os.path.basename(args.robot)
    conv = CONVENTIONS[args.convention]
    if args.convention == "clavel" and f.format in ("klipper", "rrf"):
        conv = CONVENTIONS[f.format]  # a printer's config: its own frame
    height = _shoulder_height(args, f, conv, _units(args, f))
    from ..view import Viewer

    viewer = Viewer(robot, title, host=args.host, port=args.port, payload_kg=args.payload,
                    near_condition=args.near_condition, convention=None if conv.name == "clavel" else conv.name,
                    shoulder_height=height)
    try:
        err.write(f"clavel: viewing {title} at {viewer.url} ({'for %g s' % args.duration if args.duration is not None else 'Ctrl-C to stop'})\n")
        err.flush()
        if not args.no_browser:
            import webbrowser

            webbrowser.open(viewer.url)
        if args.duration is not None:
            time.sleep(args.duration)
        else:
            while True:
                time.sleep(3600)
    except KeyboardInterrupt:
        err.write("\nclavel: view stopped\n")
    finally:
        viewer.stop()
    return EXIT_OK
