"""``clavel convert``: a robot between clavel's robot file (TOML, JSON) and the Williams and tutorial
parameterisations and the firmwares' (Klipper, RepRapFirmware, FluidNC, grblHAL; docs/CONVENTIONS.md).

What a target cannot express of a robot as built or of its joint limits is written as the
nominal value, and said on stderr, one ``clavel: warning:`` line each (the exporters'
:class:`~clavel.conventions.DroppedParameterWarning`, written by the command line's warning hook,
``clavel.cli._warnings_as_lines``); the exit status stays 0."""

from __future__ import annotations

import argparse
import json
import math
from decimal import Decimal
from typing import Any, TextIO

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]  # tomllib's backport, the same API

from .. import conventions as cv
from ..firmware import fluidnc, grblhal, klipper, rrf
from ..robotfile import LENGTH_UNITS, RobotFile, decimal_text, dumps_robot, load_robot_file
from ._common import (EXIT_OK, SOURCES, TARGETS, UsageError, _add_robot_options, _add_unit_options, _choice,
                      _emit, _metavar, _Parser, _robot_file, _units)


#: What a note on stderr says when a source's poses are not clavel's (a robot file is in clavel's frame).
_FRAME_NOTES = {
    "tutorial": "the tutorial code's positions and angles are not clavel's (x and y turned by 90 degrees, angles "
                "positive downward): give --convention tutorial to ik, fk, jacobian and singularity to use them",
    "williams": "Williams' positions and angles are not clavel's (x and y turned by 90 degrees, angles positive "
                "downward): give --convention williams to the pose commands to use them",
    "klipper": "Klipper's positions are in the bed frame (x and y turned by 30 degrees, z up from the bed): give "
               "--convention klipper to the pose commands to use them",
    "rrf": "RepRapFirmware's positions are in the bed frame (x and y turned by 150 degrees, z up from the bed): give "
           "--convention rrf to the pose commands to use them",
    "fluidnc": "FluidNC's positions and angles are the tutorial code's, not clavel's (x and y turned by 90 degrees, "
               "angles positive downward, in radians): give --convention fluidnc to the pose commands to use them",
    "grblhal": "grblHAL's positions and angles are the tutorial code's, not clavel's (x and y turned by 90 degrees, "
               "angles positive downward): give --convention grblhal to the pose commands to use them",
}
#: The firmware files a FILE argument is, by --from.
_FILE_KINDS = {"toml": "the robot file", "klipper": "the printer.cfg", "rrf": "the config.g",
               "fluidnc": "the config.yaml", "grblhal": "the settings list ($$)"}
_FILE_TITLES = {"klipper": "Klipper printer.cfg", "rrf": "RRF config.g", "fluidnc": "FluidNC config.yaml",
                "grblhal": "grblHAL settings list"}

_EPILOG = """\
examples:
  clavel convert --from tutorial --f 457.3 --e 115 --rf 112 --re 232 --to toml
  clavel convert --from klipper printer.cfg --to toml --units mm
  clavel convert --from williams --sB 0.567 --sP 0.076 --L 0.524 --l 1.244 --to json
  clavel convert --preset default --to klipper --shoulder-height 1200
  clavel convert --robot my-delta.toml --to tutorial
  clavel convert --robot printer.cfg --to rrf
  clavel convert --robot as-built.toml --to klipper --klipper-config printer.cfg  # endstops corrected
  clavel convert --from fluidnc config.yaml --to toml
  clavel convert --preset desktop --to grblhal
sources: robot (--robot FILE or --preset NAME, the default), toml FILE, tutorial (--f --e --rf
--re, mm), williams (--sB --sP --L --l, in --units), klipper FILE (a printer.cfg), rrf FILE (a
RepRapFirmware config.g with M669 K10), fluidnc FILE (a FluidNC config.yaml with kinematics:
parallel_delta:), grblhal FILE (a grblHAL settings list, $641-$648 as $$ prints them).
targets: toml, json (clavel's robot file, in --units and --angles; default: the source file's),
williams (in --units), tutorial (mm), klipper, rrf (mm; need --shoulder-height unless the source
says it), fluidnc (mm), grblhal (mm, deg; $645 base to floor from --shoulder-height or the
source's).
A target that cannot express a per-leg difference or a joint limit writes the nominal value and
prints a warning for each on stderr."""


def add_convert_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``convert`` subcommand to ``sub``."""
    c = sub.add_parser("convert", help="convert a robot between parameterisations",
                       description="Convert a robot between clavel's robot file, the Williams and tutorial "
                                   "parameterisations and the settings of Klipper, RepRapFirmware, FluidNC and "
                                   "grblHAL (docs/CONVENTIONS.md).",
                       epilog=_EPILOG)
    c.add_argument("source", nargs="?", metavar="FILE",
                   help="the source file of --from toml, klipper, rrf, fluidnc and grblhal")
    c.add_argument("--from", dest="source_kind", default="robot", type=_choice("source", SOURCES),
                   metavar=_metavar(SOURCES), help="the source (default: robot)")
    c.add_argument("--to", dest="target", required=True, type=_choice("target", TARGETS), metavar=_metavar(TARGETS),
                   help="the target")
    _add_robot_options(c)
    _add_unit_options(c)
    for opt in ("f", "e", "rf", "re"):
        c.add_argument(f"--{opt}", type=float, metavar="MM", help=f"tutorial: {opt} (mm)")
    for opt, dest in (("sB", "s_B"), ("sP", "s_P"), ("L", "L"), ("l", "l")):
        c.add_argument(f"--{opt}", dest=dest, type=float, metavar="LENGTH", help=f"Williams: {dest} (in --units)")
    c.add_argument("--platform-radius", type=float, metavar="LENGTH",
                   help="klipper, rrf source: the effector's joint radius r (in --units; default: R - r)")
    c.add_argument("--shoulder-height", type=float, metavar="MM",
                   help="klipper, rrf target: the shoulders' height above the bed (mm); grblhal target: $645, "
                        "base to floor (mm); default: the source's, else --klipper-config's")
    c.add_argument("--klipper-config", metavar="FILE",
                   help="klipper target: the printer.cfg being updated, whose position_endstop and "
                        "minimum_z_position are written too (for a calibrated robot, the endstops corrected by "
                        "its zero offsets); default: a printer.cfg source itself")
    c.add_argument("--fluidnc-generation", choices=fluidnc.GENERATIONS, default=None,
                   help="fluidnc target: FluidNC 4's settings (up_degrees; motors in degrees) or FluidNC 3's "
                        "(max_z_mm, soft_limits; radians); default: the source config's, else 4")
    c.add_argument("--name", help="the name written in a toml or json target")
    c.add_argument("--output", metavar="FILE", help="write to FILE instead of stdout")
    c.set_defaults(_parser=c)


def _from_length(value: float, unit: str) -> float:
    """A command-line length in ``unit`` -> metres."""
    return float(Decimal(repr(value)).scaleb(LENGTH_UNITS[unit]))


def _to_length(metres: float, unit: str) -> str:
    return decimal_text(Decimal(repr(float(metres))).scaleb(-LENGTH_UNITS[unit]))


def _run_convert(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    kind = args.source_kind
    name: str | None = None
    f: RobotFile | None = None
    if args.source is not None and kind not in _FILE_KINDS:
        raise UsageError(f"a FILE argument is for --from toml, klipper, rrf, fluidnc or grblhal, not --from {kind}")
    if (args.robot or args.preset) and kind != "robot":
        raise UsageError(f"--robot and --preset are sources themselves; drop them with --from {kind}")
    length_in = args.units or "m"
    if kind == "robot":
        f = _robot_file(args)
    elif kind in _FILE_KINDS:
        if args.source is None:
            raise UsageError(f"--from {kind} needs {_FILE_KINDS[kind]}: clavel convert --from {kind} FILE --to ...")
        # A firmware named by --from is read as that firmware's file, whatever its content says.
        f = load_robot_file(args.source, None if kind == "toml" else kind)
        if kind != "toml" and f.format != kind:
            raise UsageError(f"{args.source} is not a {_FILE_TITLES[kind]} (it reads as {f.format}); "
                             f"use --from {f.format}")
        if args.platform_radius is not None and f.format in ("klipper", "rrf"):
            r = _from_length(args.platform_radius, length_in)
            f = f._replace(robot=(klipper.from_klipper(args.source, platform_radius=r) if f.format == "klipper"
                                  else rrf.from_rrf(args.source, platform_radius=r)).robot)
    elif kind == "tutorial":
        missing = [f"--{k}" for k in ("f", "e", "rf", "re") if getattr(args, k) is None]
        if missing:
            raise UsageError(f"--from tutorial needs {', '.join(missing)} (mm)")
        f = RobotFile(cv.from_tutorial(args.f, args.e, args.rf, args.re), None, ("mm", "deg"), "tutorial")
    else:
        missing = [f"--{opt}" for opt, dest in (("sB", "s_B"), ("sP", "s_P"), ("L", "L"), ("l", "l"))
                   if getattr(args, dest) is None]
        if missing:
            raise UsageError(f"--from williams needs {', '.join(missing)} (in --units, here {length_in})")
        robot = cv.from_williams(*(_from_length(getattr(args, k), length_in) for k in ("s_B", "s_P", "L", "l")))
        f = RobotFile(robot, None, (length_in, "deg"), "williams")
    robot, name = f.robot, f.name
    if f.format in ("preset", "tutorial", "williams"):
        units = _units(args, None)
    else:
        units = _units(args, f)
    shoulder_height = None if f.shoulder_height is None else float(Decimal(repr(f.shoulder_height)).scaleb(3))
    if kind != "williams" and any(getattr(args, k) is not None for k in ("s_B", "s_P", "L", "l")):
        raise UsageError("--sB, --sP, --L and --l are for --from williams")
    if kind != "tutorial" and any(getattr(args, k) is not None for k in ("f", "e", "rf", "re")):
        raise UsageError("--f, --e, --rf and --re are for --from tutorial")
    if f.format not in ("klipper", "rrf") and args.platform_radius is not None:
        raise UsageError("--platform-radius is for a Klipper or RRF source")
    if args.name is not None:
        name = args.name
    if args.klipper_config is not None and args.target != "klipper":
        raise UsageError("--klipper-config goes with --to klipper")

    target = args.target
    pair = (units.length, units.angle)
    if target in ("toml", "json") and f.format in _FRAME_NOTES:
        err.write(f"clavel: note: {_FRAME_NOTES[f.format]}\n")
    if target == "toml":
        text = dumps_robot(robot, pair, name, shoulder_height=f.shoulder_height)
    elif target == "json":
        doc = _toml.loads(dumps_robot(robot, pair, name, shoulder_height=f.shoulder_height), parse_float=float)
        text = json.dumps(_finite(doc), indent=2) + "\n"
    elif target == "williams":
        w = cv.to_williams(robot)
        text = (f"# Williams' parameterisation (lengths in {units.length}): s_B base triangle side, s_P platform "
                f"triangle side, L upper arm, l forearm\n"
                + "".join(f"{k} = {_to_length(v, units.length)}\n" for k, v in w.items()))
    elif target == "tutorial":
        t = cv.to_tutorial(robot)
        text = ("# The tutorial code's parameters (mm): f base triangle side, e end-effector triangle side, "
                "rf upper arm, re parallelogram length\n"
                + "".join(f"{k} = {decimal_text(Decimal(repr(v)))}\n" for k, v in t.items()))
    elif target == "fluidnc":
        max_z, soft, generation = None, True, args.fluidnc_generation
        if f.format == "fluidnc":  # a FluidNC config's own limits and generation are kept
            cfg = fluidnc.read_fluidnc(args.source or args.robot)
            generation = generation or cfg.generation
            if "max_z_mm" in cfg.given:
                max_z, soft = float(cfg.max_z_mm), cfg.soft_limits
        text = fluidnc.to_fluidnc(robot, max_z, soft, generation=generation or fluidnc.GENERATIONS[-1])
    elif target == "grblhal":
        h = args.shoulder_height if args.shoulder_height is not None else shoulder_height
        text = grblhal.to_grblhal(robot, h)
    else:
        h = args.shoulder_height if args.shoulder_height is not None else shoulder_height
        if h is None and target == "klipper" and args.klipper_config is not None:
            h = float(klipper.read_klipper(args.klipper_config).shoulder_height_mm)  # the printer's, as it is
        if h is None:
            raise UsageError(f"--to {target} needs --shoulder-height MM (the shoulders' height above the bed, "
                             "minus the toolhead's height)")
        if target == "klipper":
            config = args.klipper_config or (args.source or args.robot if f.format == "klipper" else None)
            text = klipper.to_klipper(robot, h, None if config is None else klipper.read_klipper(config))
        else:
            text = rrf.to_rrf(robot, h)
    _emit(text, args.output, out)
    return EXIT_OK


def _finite(value: Any) -> Any:
    """A document with JSON's null for the infinite ends of an actuator range."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return None if isinstance(value, float) and math.isinf(value) else value
