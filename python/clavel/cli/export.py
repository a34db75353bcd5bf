"""``clavel export``: the robot in another tool's format (``clavel.export``): MuJoCo's MJCF."""

from __future__ import annotations

import argparse
from typing import TextIO

from ._common import EXIT_OK, UsageError, _add_robot_options, _branch, _choice, _emit, _metavar, _Parser
from ._dynamics import LENGTHS, _robot_and_dynamics, _triple

EXPORT_FORMATS = ("mjcf",)

_EPILOG = """\
examples:
  clavel export --preset industrial --output delta.xml   # MuJoCo MJCF, the default format
  clavel export --format mjcf --robot my.toml --dynamics masses.toml --home 0,0,-850 --units mm
The MJCF model: shoulder_i is clavel's theta1 of leg i (hinge ref = theta1 at home), motor_i
takes the torque at the arm joint (N m), two rods per leg close on the free platform through
connect equalities, hold_i (inactive) holds an actuator (docs/DYNAMICS.md).
exit status: 0 written, 2 usage or input error."""


def add_export_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``export`` subcommand to ``sub``."""
    p = sub.add_parser("export", help="the robot in another tool's format (MuJoCo MJCF)",
                       description="Writes the robot with its dynamic parameters in another tool's format: "
                                   "mjcf, MuJoCo's closed-chain model.", epilog=_EPILOG)
    p.add_argument("--format", type=_choice("export format", EXPORT_FORMATS), default=EXPORT_FORMATS[0],
                   metavar=_metavar(EXPORT_FORMATS), help=f"the format (default: {EXPORT_FORMATS[0]}, MuJoCo's MJCF)")
    _add_robot_options(p)
    p.add_argument("--dynamics", metavar="FILE", help="the dynamic parameters (default: the robot file's or the "
                                                      "preset's)")
    p.add_argument("--units", type=_choice("length unit", LENGTHS), default="m", metavar=_metavar(LENGTHS),
                   help="the unit of --home and --spacing (default: m)")
    p.add_argument("--home", type=_triple, metavar="X,Y,Z", help="the pose the model is built at (default: on "
                                                                  "the axis, halfway down the reach)")
    p.add_argument("--branch", type=_branch, default="out", help="knees at home (default: out)")
    p.add_argument("--spacing", type=float, default=None, help="half the distance between a forearm's two rods")
    p.add_argument("--timestep", type=float, default=2e-4, help="the simulation step, s (default 2e-4)")
    p.add_argument("--rods", type=_choice("rod model", ("model", "dumbbell", "uniform")), default="model",
                   metavar="{model,dumbbell,uniform}",
                   help="the rods of the dynamic parameters (rigid rods with forearm_com and forearm_inertia, "
                        "else dumbbells as forearm_split says: clavel's model, the default), dumbbells, or "
                        "uniform rods")
    p.add_argument("--output", metavar="FILE", help="write to FILE instead of stdout")
    p.set_defaults(_parser=p)


def _run_export(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..export import to_mjcf

    robot, params = _robot_and_dynamics(args)
    if params is None:
        raise UsageError("the MJCF model needs the dynamic parameters: --dynamics FILE (a [dynamics] table)")
    scale = 1e-3 if args.units == "mm" else 1.0
    home = None if args.home is None else [x * scale for x in args.home]
    spacing = None if args.spacing is None else args.spacing * scale
    if not args.timestep > 0:
        raise UsageError(f"--timestep must be positive, got {args.timestep}")
    text = to_mjcf(robot, params, home=home, branch=args.branch, spacing=spacing, timestep=args.timestep,
                   rods=args.rods)
    _emit(text, args.output, out)
    if args.output:
        err.write(f"clavel: wrote {args.output}\n")
    return EXIT_OK
