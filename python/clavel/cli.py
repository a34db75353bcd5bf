"""The command line: ``clavel`` / ``python -m clavel``. The reference is ``docs/CLI.md``.

Subcommands: ``demo`` (the default), ``ik``, ``fk``, ``jacobian``, ``singularity``, ``convert``,
``workspace``, ``report``.
Exit codes: 0 success; 1 the answer is "no" (a pose unreachable, no assembly, a singular pose);
2 usage or input errors; 3 an internal error (a bug in clavel). Data go to stdout (or
``--output``), messages to stderr, prefixed ``clavel:``.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import re
import sys
from decimal import Decimal
from typing import Sequence

import numpy as np

from . import conventions as cv
from .errors import ClavelError, InputError
from .presets import PRESETS, preset
from .robot import DEFAULT_TOLERANCE, Delta
from .robotfile import (LENGTH_UNITS, _decimal_text, dumps_robot, load_robot, rad_to_deg_text)
from .status import describe

EXIT_OK, EXIT_NO, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3
#: Batches above this many poses show a progress line on stderr when it is a terminal.
PROGRESS_THRESHOLD = 100_000
#: Poses computed per call to the core.
CHUNK = 65_536
FORMATS = ("table", "csv", "json")
COMMANDS = ("demo", "ik", "fk", "jacobian", "singularity", "convert", "workspace", "report")
ANGLES = ("deg", "rad")
ASSEMBLIES = ("below", "above")
SOURCES = ("robot", "toml", "tutorial", "williams", "klipper")
TARGETS = ("toml", "json", "williams", "tutorial", "klipper")


# -- the demo (the README's main job) ---------------------------------------------------------------
def _vec(v, unit: str, scale: float = 1.0, digits: int = 4) -> str:
    # round() then + 0.0 turns a rounded -0.0 into 0.0.
    return "[" + ", ".join(f"{round(x * scale, digits) + 0.0:+.{digits}f}" for x in np.asarray(v).reshape(-1)) + f"] {unit}".rstrip()


def demo(name: str, out=None) -> int:
    """Prints IK, FK, the Jacobians and the classification at a few poses of preset ``name``."""
    out = sys.stdout if out is None else out
    robot = preset(name)
    w = out.write
    w(f"clavel demo: preset {name!r}\n  {robot!r}\n")
    w(f"  architectural singularity (r = R, eq. 28): {robot.is_architecturally_singular()}\n\n")
    # The centre pose: halfway down the reachable stretch of the z axis (knee-out branch).
    reach = robot.upper_arm + robot.forearm
    axis = np.stack([np.zeros(2001), np.zeros(2001), np.linspace(-reach, 0.0, 2001)], axis=-1)
    on_axis = axis[robot.chain(axis).ok]
    if len(on_axis) == 0:
        w("  no pose on the z axis is reachable with every knee out\n")
        return 1
    centre = on_axis[len(on_axis) // 2]
    poses = {
        "centre (on the z axis)": centre,
        "offset": centre + 0.1 * reach * np.array([1.0, -0.5, -0.5]),
    }
    for label, p in poses.items():
        pose = robot.chain(p)
        theta1 = pose.theta1
        w(f"pose {label}: p = {_vec(p, 'mm', 1e3, 2)}\n")
        w(f"  IK (knee out)   theta1 = {_vec(np.degrees(theta1), 'deg', digits=3)}\n")
        w(f"  passive angles  theta2 = {_vec(np.degrees(pose.theta2), 'deg', digits=3)}\n")
        w(f"                  theta3 = {_vec(np.degrees(pose.theta3), 'deg', digits=3)}\n")
        back = robot.fk(theta1)
        w(f"  FK(IK(p)) - p   = {_vec(back - p, 'nm', 1e9, 3)}\n")
        j = robot.jacobians(pose)
        w("  J_p (direct, eq. 14), rows = forearm unit vectors:\n")
        for row in j.direct:
            w(f"      {_vec(row, '', digits=5)}\n")
        w(f"  J_theta (inverse, eq. 15) diagonal = {_vec(np.diag(j.inverse), 'm', digits=5)}\n")
        s = robot.singularity(pose)
        w(f"  classification: {s.summary()}\n\n")
    # A singular pose: leg 1 fully stretched (theta2 = 0, condition 17), on the workspace
    # boundary: the wrist at distance a + b from the shoulder, as far out as the other legs allow.
    dips = np.radians(np.arange(-179.5, 0.0, 0.5))
    candidates = np.stack([robot.base_radius - robot.platform_radius + reach * np.cos(dips),
                           np.zeros_like(dips), reach * np.sin(dips)], axis=-1)
    batch = robot.chain(candidates)  # a batch: unreachable candidates get a status, not an error
    if batch.ok.any():
        k = int(np.flatnonzero(batch.ok)[-1])
        s = robot.singularity(candidates[k])
        w(f"pose leg 1 stretched out: p = {_vec(candidates[k], 'mm', 1e3, 2)}\n")
        w(f"  theta2 = {_vec(np.degrees(batch.theta2[k]), 'deg', digits=3)}\n")
        w(f"  classification: {s.summary()}\n")
    return 0


# -- argument parsing --------------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    """argparse, reading negative numbers such as ``-1e-3`` and ``-inf`` as values, not options."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class UsageError(Exception):
    """A combination of arguments that argparse cannot check; reported like argparse's errors."""


def _branch(text: str):
    t = text.strip()
    if t in ("out", "in"):
        return t
    if re.fullmatch(r"[0-7]", t):
        return int(t)
    knees = [k.strip() for k in t.split(",")]
    if len(knees) == 3 and all(k in ("out", "in") for k in knees):
        return tuple(knees)
    raise argparse.ArgumentTypeError(
        f"invalid branch {text!r}: use out, in, one knee per leg such as out,in,out, or an index 0-7")


def _choice(what: str, allowed: Sequence[str]):
    """An argparse type accepting one of ``allowed``, with a message of clavel's own."""
    def parse(text: str) -> str:
        if text in allowed:
            return text
        listed = ", ".join(allowed[:-1]) + " or " + allowed[-1]
        raise argparse.ArgumentTypeError(f"invalid {what} {text!r}: use {listed}")
    return parse


def _metavar(allowed: Sequence[str]) -> str:
    return "{" + ",".join(allowed) + "}"


def _tolerance(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid tolerance {text!r}: not a number") from None
    if not (math.isfinite(v) and v >= 0):
        raise argparse.ArgumentTypeError(f"invalid tolerance {text!r}: must be a finite number >= 0")
    return v


def _precision(text: str) -> int:
    if not re.fullmatch(r"\d{1,2}", text.strip()):
        raise argparse.ArgumentTypeError(f"invalid precision {text!r}: a number of decimals, 0-99")
    return int(text)


_EPILOGS = {
    "ik": """\
examples:
  clavel ik 0.05 -0.02 -0.7                     theta1 (deg) of the default robot at p (m)
  clavel ik --units mm --angles rad 50 -20 -700
  clavel ik --branch out,in,out --robot my-delta.toml 0 0 -0.8
  clavel ik --input poses.csv --format csv --output angles.csv
output columns: x, y, z (the input), theta1_1..theta1_3 (legs 1-3), status.
exit status: 0 every pose reachable, 1 some pose unreachable, 2 usage or input error.""",
    "fk": """\
examples:
  clavel fk -7.1 -7.1 -7.1                      p (m) of the default robot at theta1 (deg)
  clavel fk --assembly above -- -40 -30 -35
  clavel fk --angles rad --units mm --input angles.npy --format json
output columns: theta1_1..theta1_3 (the input), x, y, z, status.
exit status: 0 every pose assembled, 1 some theta1 with no assembly, 2 usage or input error.""",
    "jacobian": """\
examples:
  clavel jacobian 0.05 -0.02 -0.7
  clavel jacobian --format json --branch in 0 0 -0.9
  clavel jacobian --input poses.csv --format csv
output columns: x, y, z (the input), jp_11..jp_33 (J_p, row i the unit vector of forearm i),
jtheta_1..jtheta_3 (the diagonal of J_theta, a length), det_jp, status.
exit status: 0 every pose reachable, 1 some pose unreachable, 2 usage or input error.""",
    "singularity": """\
examples:
  clavel singularity 0.05 -0.02 -0.7
  clavel singularity 0 0 -1.0897247358851685    every leg stretched: inverse singular, exit 1
  clavel singularity --tol 1e-4 --input poses.csv --format csv
output columns: x, y, z (the input), kind (none, inverse, direct, combined), leg_measure_1..3
(|sin theta2 sin theta3|, 0 singular, 1 best), abs_det_jp (|det J_p|), cond_j (the condition
number of J_theta^-1 J_p), conditions (the paper's conditions that hold: (17), (18) per leg,
(19), (20)), status.
exit status: 0 no pose singular, 1 some pose singular or unreachable, 2 usage or input error.""",
    "convert": """\
examples:
  clavel convert --from tutorial --f 457.3 --e 115 --rf 112 --re 232 --to toml
  clavel convert --from klipper printer.cfg --to toml --units mm
  clavel convert --from williams --sB 0.567 --sP 0.076 --L 0.524 --l 1.244 --to json
  clavel convert --preset default --to klipper --shoulder-height 1200
  clavel convert --robot my-delta.toml --to tutorial
sources: robot (--robot FILE or --preset NAME, the default), toml FILE, tutorial (--f --e --rf
--re, mm), williams (--sB --sP --L --l, in --units), klipper FILE (a printer.cfg).
targets: toml, json (clavel's robot file, in --units and --angles), williams (in --units),
tutorial (mm), klipper (mm; needs --shoulder-height unless the source is a printer.cfg).""",
    "demo": """\
example:
  clavel demo --preset desktop""",
    "workspace": """\
examples:
  clavel workspace                             # volume, usable volume, cylinder and box, default robot
  clavel workspace --preset desktop --condition-max 4 --format json
  clavel workspace --robot my-delta.toml --cells 192""",
    "report": """\
examples:
  clavel report                                # clavel-report.html for the default robot
  clavel report --preset desktop --output desktop.html
  clavel report --robot my-delta.toml --quick""",
}


def _add_robot_options(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--robot", metavar="FILE", help="a robot file (TOML, docs/ROBOT-FILES.md)")
    g.add_argument("--preset", metavar="NAME",
                   help=f"a built-in robot: {', '.join(PRESETS)} (default: default)")


def _add_unit_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--units", type=_choice("length unit", tuple(LENGTH_UNITS)), default="m",
                   metavar=_metavar(tuple(LENGTH_UNITS)), help="unit of lengths, input and output (default: m)")
    p.add_argument("--angles", type=_choice("angle unit", ANGLES), default="deg", metavar=_metavar(ANGLES),
                   help="unit of angles, input and output (default: deg)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="clavel",
        description="Kinematics and singularity analysis of the rotary Delta robot.\n"
                    "Without a subcommand, runs the demo on the default robot.",
        epilog="examples:\n  clavel demo --preset desktop\n  clavel ik 0.05 -0.02 -0.7\n"
               "  clavel singularity --input poses.csv --format csv\n"
               "  clavel convert --from tutorial --f 457.3 --e 115 --rf 112 --re 232 --to toml\n"
               "Each subcommand has its own --help. Exit status: 0 success, 1 the answer is no\n"
               "(unreachable, no assembly, singular), 2 usage or input error.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    d = sub.add_parser("demo", help="IK, FK, Jacobians and classification at a few poses of a built-in robot",
                       epilog=_EPILOGS["demo"])
    d.add_argument("--preset", default="default", metavar="NAME",
                   help=f"built-in robot: {', '.join(PRESETS)} (default: default)")
    d.set_defaults(_parser=d)

    specs = {
        "ik": ("inverse kinematics: actuated angles theta1 at platform positions", ("x", "y", "z"), "length"),
        "fk": ("direct kinematics: platform positions from actuated angles theta1",
               ("theta1_1", "theta1_2", "theta1_3"), "angle"),
        "jacobian": ("the Jacobians J_p and J_theta at platform positions", ("x", "y", "z"), "length"),
        "singularity": ("the singularity classification at platform positions", ("x", "y", "z"), "length"),
    }
    for name, (help_text, fields, kind) in specs.items():
        p = sub.add_parser(name, help=help_text, description=help_text[0].upper() + help_text[1:] + ".",
                           epilog=_EPILOGS[name])
        for f in fields:
            p.add_argument(f, nargs="?", type=float,
                           help=f"{'an actuated angle, in --angles' if kind == 'angle' else 'a coordinate, in --units'}"
                                f" (a single pose; or use --input)")
        p.add_argument("--input", metavar="FILE",
                       help="a batch: CSV (three columns, header optional; - for stdin) or .npy (N x 3)")
        _add_robot_options(p)
        _add_unit_options(p)
        if name == "fk":
            p.add_argument("--assembly", type=_choice("assembly", ASSEMBLIES), default="below",
                           metavar=_metavar(ASSEMBLIES),
                           help="assembly mode (default: below)")
        else:
            p.add_argument("--branch", type=_branch, default="out",
                           help="knees: out, in, one per leg (out,in,out), or an index 0-7 (default: out)")
        if name == "singularity":
            p.add_argument("--tol", type=_tolerance, default=DEFAULT_TOLERANCE,
                           help=f"tolerance on the dimensionless measures (default: {DEFAULT_TOLERANCE:g})")
        p.add_argument("--format", type=_choice("format", FORMATS), default=None, metavar=_metavar(FORMATS),
                       help="output format (default: table, or the --output file's extension .csv/.json)")
        p.add_argument("--precision", type=_precision, default=None, metavar="N",
                       help="decimals of every number (default: 6 in a table, full precision in csv and json)")
        p.add_argument("--output", metavar="FILE", help="write the results to FILE instead of stdout")
        p.set_defaults(_parser=p, _fields=fields, _kind=kind)

    w = sub.add_parser("workspace", help="workspace volume, usable volume, inscribed cylinder and box",
                       description="The workspace of the knee-out branch below the base: its volume (with a "
                                   "standard error), the part where the condition number of J = J_theta^-1 J_p "
                                   "stays within --condition-max, and the largest upright cylinder and box about "
                                   "the z axis (firmware limits). docs/ANALYSIS.md.",
                       epilog=_EPILOGS["workspace"])
    _add_robot_options(w)
    w.add_argument("--condition-max", type=float, default=5.0, metavar="K",
                   help="the condition-number bound of the usable workspace (default: 5)")
    w.add_argument("--cells", type=int, default=128, metavar="N", help="grid cells along the longest edge (default: 128)")
    w.add_argument("--format", type=_choice("format", FORMATS), default=None, metavar=_metavar(FORMATS),
                   help="output format (default: table, or the --output file's extension .csv/.json; "
                        "csv: one quantity per row)")
    w.add_argument("--output", metavar="FILE", help="write the results to FILE instead of stdout")
    w.set_defaults(_parser=w)

    rp = sub.add_parser("report", help="a self-contained HTML report of the paper's analysis for a robot",
                        description="Writes one HTML file (figures embedded, opens offline): the robot and its "
                                    "conventions, the architectural check, the Jacobians at the home pose, the "
                                    "paper's singular postures, the workspace and its slices with the singular "
                                    "loci, the inscribed cylinder and box, and the paper's claims checked for "
                                    "this robot.",
                        epilog=_EPILOGS["report"])
    _add_robot_options(rp)
    rp.add_argument("--output", metavar="FILE", default="clavel-report.html",
                    help="the HTML file to write (default: clavel-report.html)")
    rp.add_argument("--condition-max", type=float, default=5.0, metavar="K",
                    help="the condition-number bound of the usable workspace (default: 5)")
    rp.add_argument("--quick", action="store_true", help="coarser grids: faster, less accurate")
    rp.set_defaults(_parser=rp)

    c = sub.add_parser("convert", help="convert a robot between parameterisations",
                       description="Convert a robot between clavel's robot file and the Williams, tutorial "
                                   "and Klipper parameterisations (docs/CONVENTIONS.md).",
                       epilog=_EPILOGS["convert"])
    c.add_argument("source", nargs="?", metavar="FILE", help="the source file of --from toml and --from klipper")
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
                   help="klipper source: the effector's joint radius r (in --units; default: shoulder_radius)")
    c.add_argument("--shoulder-height", type=float, metavar="MM",
                   help="klipper target: shoulder_height (mm); default: the klipper source's")
    c.add_argument("--name", help="the name written in a toml or json target")
    c.add_argument("--output", metavar="FILE", help="write to FILE instead of stdout")
    c.set_defaults(_parser=c)
    return parser


# -- the robot and the inputs --------------------------------------------------------------------------
def _robot(args) -> tuple[Delta, str | None]:
    robot_file, name = getattr(args, "robot", None), getattr(args, "preset", None)
    if robot_file == "":
        raise UsageError("--robot needs a file name")
    if name == "":
        raise UsageError(f"--preset needs a name: {', '.join(PRESETS)}")
    if robot_file is not None:
        return load_robot(robot_file)
    name = name or "default"
    return preset(name), name


class _Inputs:
    """A batch of poses in the user's units, with where each row came from (for messages)."""

    def __init__(self, values: np.ndarray, single: bool, source: str, rows: list[str] | None = None):
        self.values, self.single, self.source, self.rows = values, single, source, rows


def _read_inputs(args) -> _Inputs:
    fields = args._fields
    given = [getattr(args, f) for f in fields]
    if args.input is not None:
        if any(v is not None for v in given):
            raise UsageError(f"give either {', '.join(fields)} on the command line or --input FILE, not both")
        inputs = _read_file(args.input, fields)
    else:
        if any(v is None for v in given):
            raise UsageError(f"give {', '.join(fields)} (three numbers) or --input FILE")
        inputs = _Inputs(np.array([given], dtype=np.float64), True, "")
    bad = ~np.isfinite(inputs.values)
    if bad.any():
        row, col = (int(i) for i in np.argwhere(bad)[0])
        where = "" if inputs.single else f"{inputs.rows[row]}: " if inputs.rows else f"{inputs.source}: row {row + 1}: "
        raise InputError(f"{where}{fields[col]} = {_plain(inputs.values[row, col])}: inputs must be finite")
    return inputs


def _plain(x: float) -> str:
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf") if math.isinf(x) else repr(x)


def _is_number(cell: str) -> bool:
    try:
        float(cell)
        return True
    except ValueError:
        return False


def _read_file(path: str, fields: Sequence[str]) -> _Inputs:
    if path.lower().endswith(".npy"):
        try:
            a = np.load(path, allow_pickle=False)
        except (ValueError, EOFError) as e:
            raise InputError(f"{path}: not a numeric .npy file ({e or 'it is empty'})") from None
        except MemoryError:
            raise InputError(f"{path}: the array it declares does not fit in memory") from None
        if a.dtype.kind not in "iuf":
            raise InputError(f"{path}: expected numbers, got an array of dtype {a.dtype}")
        if a.ndim == 1 and a.shape[0] == 3:
            a = a.reshape(1, 3)
        if a.ndim != 2 or a.shape[1] != 3:
            raise InputError(f"{path}: expected an array of shape (N, 3), got shape {a.shape}")
        if a.shape[0] == 0:
            raise InputError(f"{path}: no poses")
        return _Inputs(a.astype(np.float64), False, path)
    name = "<stdin>" if path == "-" else path
    try:
        if path == "-":
            raw = sys.stdin.buffer.read() if hasattr(sys.stdin, "buffer") else sys.stdin.read().encode()
        else:
            with open(path, "rb") as f:
                raw = f.read()
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[:e.start].count(b"\n") + 1
        raise InputError(f"{name}:{line}: not UTF-8 text") from None
    values, rows = [], []
    first = True
    for number, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        cells = next(csv.reader([s])) if "," in s else s.split()
        cells = [c.strip() for c in cells]
        is_number = [_is_number(c) for c in cells]
        # A header is a first line with no number in it; a first line with numbers is data.
        if first and not any(is_number):
            first = False
            if len(cells) != 3:
                raise InputError(f"{name}:{number}: the header has {len(cells)} columns; expected 3 "
                                 f"({', '.join(fields)})")
            continue  # the header
        first = False
        if len(cells) != 3:
            raise InputError(f"{name}:{number}: expected 3 values ({', '.join(fields)}), got {len(cells)}")
        if not all(is_number):
            col = is_number.index(False)
            raise InputError(f"{name}:{number}: {fields[col]}: {cells[col]!r} is not a number")
        numbers = [float(c) for c in cells]
        values.append(numbers)
        rows.append(f"{name}:{number}")
    if not values:
        raise InputError(f"{name}: no poses")
    return _Inputs(np.array(values, dtype=np.float64), False, name, rows)


# -- computing, in chunks ---------------------------------------------------------------------------------
class _Progress:
    def __init__(self, what: str, total: int, stream):
        self.what, self.total, self.stream = what, total, stream
        self.on = total > PROGRESS_THRESHOLD and _isatty(stream)

    def update(self, done: int) -> None:
        if self.on:
            self.stream.write(f"\rclavel {self.what}: {100 * done // self.total:3d}% ({done} of {self.total} poses)")
            self.stream.flush()

    def close(self) -> None:
        if self.on:
            self.stream.write("\n")
            self.stream.flush()


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


Columns = list  # [(name, "num" | "str", array or list)]


def _compute(command: str, robot: Delta, args, si: np.ndarray) -> tuple[Columns, np.ndarray, np.ndarray]:
    """Columns (without the echoed input and status), status (N,), and the rows whose answer is no."""
    length = 1e3 if args.units == "mm" else 1.0
    to_angle = np.degrees if args.angles == "deg" else (lambda x: x)
    if command == "ik":
        theta, status = robot.ik(si, args.branch, return_status=True)
        t = to_angle(theta)
        cols = [(f"theta1_{i + 1}_{args.angles}", "num", t[:, i]) for i in range(3)]
        return cols, status, status != 0
    if command == "fk":
        p, status = robot.fk(si, args.assembly, return_status=True)
        cols = [(f"{axis}_{args.units}", "num", p[:, i] * length) for i, axis in enumerate("xyz")]
        return cols, status, status != 0
    if command == "jacobian":
        j = robot.jacobians(si, args.branch)
        cols = [(f"jp_{i + 1}{k + 1}", "num", j.direct[:, i, k]) for i in range(3) for k in range(3)]
        cols += [(f"jtheta_{i + 1}_{args.units}", "num", j.inverse[:, i, i] * length) for i in range(3)]
        cols.append(("det_jp", "num", j.det_direct))
        return cols, j.status, j.status != 0
    s = robot.singularity(si, args.branch, args.tol)
    conditions = _conditions(s)
    kinds = [str(k) for k in s.kind]  # "not computed" where the pose failed
    cols = [("kind", "str", kinds)]
    cols += [(f"leg_measure_{i + 1}", "num", s.leg_measure[:, i]) for i in range(3)]
    cols += [("abs_det_jp", "num", np.abs(s.det_direct)), ("cond_j", "num", s.platform_to_joint_condition),
             ("conditions", "str", conditions)]
    no = (s.status != 0) | (np.asarray(s.kind) != "none")
    return cols, s.status, no


def _conditions(s) -> list[str]:
    """The paper's conditions that hold at each pose, as text: "(17) leg 1; (19)"."""
    flags = [s.cond17[:, i] for i in range(3)] + [s.cond18[:, i] for i in range(3)] + [s.cond19, s.cond20]
    labels = [f"(17) leg {i + 1}" for i in range(3)] + [f"(18) leg {i + 1}" for i in range(3)] + ["(19)", "(20)"]
    order = [0, 3, 1, 4, 2, 5, 6, 7]  # leg by leg, then the all-leg conditions
    code = sum(np.asarray(f, dtype=np.int64) << bit for bit, f in enumerate(flags))
    text = {int(c): "; ".join(labels[b] for b in order if (int(c) >> b) & 1) for c in np.unique(code)}
    return [text[int(c)] for c in code]


def _describe_all(status: np.ndarray) -> list[str]:
    """describe() of every status byte (one call per distinct code)."""
    text = {int(c): describe(int(c)) for c in np.unique(status)}
    return [text[int(c)] for c in status]


def _run_poses(args, out, err) -> int:
    command = args.command
    robot, _ = _robot(args)
    inputs = _read_inputs(args)
    values = inputs.values
    n = values.shape[0]
    if args._kind == "length":
        si_all = values / 1e3 if args.units == "mm" else values
    else:
        si_all = np.radians(values) if args.angles == "deg" else values
    unit = args.units if args._kind == "length" else args.angles
    echo_names = [f"{f}_{unit}" for f in args._fields]

    fmt = args.format or _format_from_extension(args.output) or "table"
    writer = _Writer(fmt, args.precision)
    progress = _Progress(command, n, err)
    parts, statuses, nos, verdicts = [], [], [], []
    names = kinds = None
    for start in range(0, n, CHUNK):
        stop = min(n, start + CHUNK)
        cols, status, no = _compute(command, robot, args, np.ascontiguousarray(si_all[start:stop]))
        echo = [(name, "num", values[start:stop, i]) for i, name in enumerate(echo_names)]
        cols = echo + cols + [("status", "str", _describe_all(status))]
        names, kinds = [c[0] for c in cols], [c[1] for c in cols]
        parts.append(writer.chunk(cols))
        statuses.append(status)
        nos.append(no)
        if command == "singularity":
            verdicts += [f"{k}: {c}" if c else k for k, c in zip(_column(cols, "kind"), _column(cols, "conditions"))]
        progress.update(stop)
    progress.close()
    _emit(writer.finish(names, kinds, parts), args.output, out)

    status = np.concatenate(statuses)
    no = np.concatenate(nos)
    if not no.any():
        return EXIT_OK
    err.write(_no_message(command, inputs, status, no, unit, verdicts) + "\n")
    return EXIT_NO


def _column(cols: Columns, name: str):
    return next(c[2] for c in cols if c[0] == name)


def _no_message(command: str, inputs: _Inputs, status: np.ndarray, no: np.ndarray, unit: str,
                verdicts: list[str] | None) -> str:
    """The stderr line of an answer "no": which poses, how many, and why the first one."""
    failed = status != 0
    what = "with no assembly" if command == "fk" else "unreachable"
    if inputs.single:
        shown = "[" + ", ".join(_plain(float(x)) for x in inputs.values[0]) + f"] {unit}"
        name = "theta1" if command == "fk" else "p"
        if failed[0]:
            return f"clavel: no: {name} = {shown}: {describe(int(status[0]))}"
        return f"clavel: no: {name} = {shown} is singular ({verdicts[0]})"
    n = len(status)
    parts = []

    def where(k: int) -> str:
        return inputs.rows[k] if inputs.rows else f"row {k + 1}"

    if failed.any():
        first = int(np.flatnonzero(failed)[0])
        parts.append(f"{int(failed.sum())} of {n} poses {what} (first at {where(first)}: "
                     f"{describe(int(status[first]))})")
    singular = no & ~failed
    if singular.any():
        first = int(np.flatnonzero(singular)[0])
        parts.append(f"{int(singular.sum())} of {n} poses singular (first at {where(first)}: {verdicts[first]})")
    return "clavel: no: " + "; ".join(parts)


def _format_from_extension(path: str | None) -> str | None:
    if path is None:
        return None
    ext = os.path.splitext(path)[1].lower()
    return {".csv": "csv", ".json": "json"}.get(ext)


class _Writer:
    """Formats columns as a table, CSV or JSON, one chunk of rows at a time."""

    def __init__(self, fmt: str, precision: int | None):
        self.fmt, self.precision = fmt, precision

    def numbers(self, values) -> list[str]:
        """The text of a column of numbers: fixed decimals, or the shortest round-trip repr."""
        a = np.asarray(values, dtype=np.float64)
        if self.precision is None and self.fmt != "table":
            return [repr(x) for x in a.tolist()]
        digits = 6 if self.precision is None else self.precision
        with np.errstate(invalid="ignore"):
            a = np.where(np.round(a, digits) == 0.0, 0.0, a)  # no "-0.000000"
        return [f"{x:.{digits}f}" for x in a.tolist()]

    def chunk(self, cols: Columns) -> list:
        """One chunk of rows, formatted: lines for csv and json, columns of cells for a table."""
        cells = [self.numbers(c[2]) if c[1] == "num" else [str(v) for v in c[2]] for c in cols]
        if self.fmt == "json":
            names = [c[0] for c in cols]
            columns = []
            for c, text in zip(cols, cells):
                columns.append(text if c[1] == "str" else
                               [None if t in ("nan", "inf", "-inf") else float(t) for t in text])
            return ["  " + json.dumps(dict(zip(names, row))) for row in zip(*columns)]
        if self.fmt == "csv":
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerows(zip(*cells))
            return [buf.getvalue()]
        return cells

    def finish(self, names: list[str], kinds: list[str], parts: list[list]) -> str:
        """The whole output from the formatted chunks."""
        if self.fmt == "json":
            return "[\n" + ",\n".join(line for part in parts for line in part) + "\n]\n"
        if self.fmt == "csv":
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerow(names)
            return buf.getvalue() + "".join(text for part in parts for text in part)
        columns = []
        for i, (name, kind) in enumerate(zip(names, kinds)):
            cells = [name] + [cell or "-" for part in parts for cell in part[i]]
            width = max(map(len, cells))
            if kind == "num":
                columns.append([cell.rjust(width) for cell in cells])
            elif i < len(names) - 1:
                columns.append([cell.ljust(width) for cell in cells])
            else:
                columns.append(cells)
        return "".join("  ".join(row).rstrip() + "\n" for row in zip(*columns))


def _emit(text: str, path: str | None, out) -> None:
    if path is None:
        out.write(text)
    else:
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(text)


# -- convert ----------------------------------------------------------------------------------------------
def _from_length(value: float, unit: str) -> float:
    """A command-line length in ``unit`` -> metres."""
    return float(Decimal(repr(value)).scaleb(LENGTH_UNITS[unit]))


def _to_length(metres: float, unit: str) -> str:
    return _decimal_text(Decimal(repr(float(metres))).scaleb(-LENGTH_UNITS[unit]))


def _run_convert(args, out, err) -> int:
    kind = args.source_kind
    name: str | None = None
    shoulder_height = None
    if args.source is not None and kind not in ("toml", "klipper"):
        raise UsageError(f"a FILE argument is for --from toml or --from klipper, not --from {kind}")
    if (args.robot or args.preset) and kind != "robot":
        raise UsageError(f"--robot and --preset are sources themselves; drop them with --from {kind}")
    if kind == "robot":
        robot, name = _robot(args)
    elif kind == "toml":
        if args.source is None:
            raise UsageError("--from toml needs the robot file: clavel convert --from toml FILE --to ...")
        robot, name = load_robot(args.source)
    elif kind == "tutorial":
        missing = [f"--{k}" for k in ("f", "e", "rf", "re") if getattr(args, k) is None]
        if missing:
            raise UsageError(f"--from tutorial needs {', '.join(missing)} (mm)")
        robot = cv.from_tutorial(args.f, args.e, args.rf, args.re)
    elif kind == "williams":
        missing = [f"--{opt}" for opt, dest in (("sB", "s_B"), ("sP", "s_P"), ("L", "L"), ("l", "l"))
                   if getattr(args, dest) is None]
        if missing:
            raise UsageError(f"--from williams needs {', '.join(missing)} (in --units, here {args.units})")
        robot = cv.from_williams(*(_from_length(getattr(args, k), args.units) for k in ("s_B", "s_P", "L", "l")))
    else:
        if args.source is None:
            raise UsageError("--from klipper needs the printer.cfg: clavel convert --from klipper FILE --to ...")
        r = None if args.platform_radius is None else _from_length(args.platform_radius, args.units)
        robot, shoulder_height = cv.from_klipper(args.source, platform_radius=r)
    if kind != "williams" and any(getattr(args, k) is not None for k in ("s_B", "s_P", "L", "l")):
        raise UsageError("--sB, --sP, --L and --l are for --from williams")
    if kind != "tutorial" and any(getattr(args, k) is not None for k in ("f", "e", "rf", "re")):
        raise UsageError("--f, --e, --rf and --re are for --from tutorial")
    if kind != "klipper" and args.platform_radius is not None:
        raise UsageError("--platform-radius is for --from klipper")
    if args.name is not None:
        name = args.name

    target = args.target
    if target == "toml":
        text = dumps_robot(robot, (args.units, args.angles), name)
    elif target == "json":
        geometry: dict = {key: float(_to_length(getattr(robot, key), args.units))
                          for key in ("base_radius", "platform_radius", "upper_arm", "forearm")}
        geometry["leg_angles"] = [float(rad_to_deg_text(x)) if args.angles == "deg" else x for x in robot.leg_angles]
        doc = {"name": name, "units": {"length": args.units, "angle": args.angles}, "geometry": geometry}
        if name is None:
            del doc["name"]
        text = json.dumps(doc, indent=2) + "\n"
    elif target == "williams":
        w = cv.to_williams(robot)
        text = (f"# Williams' parameterisation (lengths in {args.units}): s_B base triangle side, s_P platform "
                f"triangle side, L upper arm, l forearm\n"
                + "".join(f"{k} = {_to_length(v, args.units)}\n" for k, v in w.items()))
    elif target == "tutorial":
        t = cv.to_tutorial(robot)
        text = ("# The tutorial code's parameters (mm): f base triangle side, e end-effector triangle side, "
                "rf upper arm, re parallelogram length\n"
                + "".join(f"{k} = {_decimal_text(Decimal(repr(v)))}\n" for k, v in t.items()))
    else:
        h = args.shoulder_height if args.shoulder_height is not None else shoulder_height
        if h is None:
            raise UsageError("--to klipper needs --shoulder-height MM (the shoulders' height above the bed, "
                             "minus the toolhead's height)")
        text = cv.to_klipper(robot, h)
    _emit(text, args.output, out)
    return EXIT_OK


# -- main ---------------------------------------------------------------------------------------------------
def _os_error(e: OSError) -> str:
    name = e.filename if e.filename is not None else ""
    reason = e.strerror or str(e)
    return f"{name}: {reason}" if name else reason


# -- workspace and report ------------------------------------------------------------------------------
def _stage(err):
    """A progress line per stage on stderr when it is a terminal."""
    tty = _isatty(err)

    def say(message: str) -> None:
        if tty:
            err.write(f"clavel: {message}...\n")
            err.flush()

    return say


def _json_safe(value):
    """``value`` with every non-finite float replaced by None (JSON null)."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _run_workspace(args, out, err) -> int:
    from . import analysis as an

    if not (args.condition_max >= 1.0):
        raise UsageError(f"--condition-max must be >= 1 (a condition number), got {args.condition_max}")
    if args.cells < 8:
        raise UsageError(f"--cells must be at least 8, got {args.cells}")
    robot, name = _robot(args)
    say = _stage(err)
    say("workspace volume")
    w = an.workspace(robot, cells=args.cells, condition_max=args.condition_max)
    say("inscribed cylinder and box")
    cyl = an.inscribed_cylinder(robot)
    box = an.inscribed_box(robot)
    result = {
        "robot": name or args.robot,
        "branch": "out",
        "volume_m3": w.volume,
        "volume_error_m3": w.volume_error,
        "condition_max": args.condition_max,
        "usable_volume_m3": w.usable_volume,
        "usable_volume_error_m3": w.usable_volume_error,
        "grid_box_m": [list(map(float, w.box_lo)), list(map(float, w.box_hi))],
        "cylinder": {"radius_m": cyl.radius, "z_min_m": cyl.z_min, "z_max_m": cyl.z_max,
                     "volume_m3": cyl.volume, "accuracy_m": cyl.accuracy},
        "box": {"half_widths_m": list(map(float, box.half_widths)), "z_min_m": box.z_min, "z_max_m": box.z_max,
                "volume_m3": box.volume, "accuracy_m": box.accuracy},
    }
    fmt = args.format or _format_from_extension(args.output) or "table"
    if fmt == "json":
        # JSON has no infinity or NaN: null, as the pose commands write them.
        text = json.dumps(_json_safe(result), indent=2, allow_nan=False) + "\n"
    elif fmt == "csv":
        rows = [("quantity", "value")]
        for key, value in result.items():
            if isinstance(value, dict):
                rows += [(f"{key}.{k}", v) for k, v in value.items()]
            else:
                rows.append((key, value))
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        for key, value in rows:
            writer.writerow([key, json.dumps(value) if isinstance(value, list) else value])
        text = buf.getvalue()
    else:
        mm = 1e3
        text = (f"workspace of {result['robot']} (knee out, below the base)\n"
                f"  volume            {w.volume:.6g} +- {w.volume_error:.2g} m^3\n"
                f"  usable volume     {w.usable_volume:.6g} +- {w.usable_volume_error:.2g} m^3"
                f" (condition number <= {args.condition_max:g})\n"
                f"  cylinder          radius {cyl.radius * mm:.3f} mm, z {cyl.z_min * mm:.3f} to {cyl.z_max * mm:.3f} mm\n"
                f"  box               {2 * box.half_widths[0] * mm:.3f} x {2 * box.half_widths[1] * mm:.3f} mm,"
                f" z {box.z_min * mm:.3f} to {box.z_max * mm:.3f} mm\n")
    _emit(text, args.output, out)
    return EXIT_OK


def _run_report(args, out, err) -> int:
    from .report import build_report

    if not (args.condition_max >= 1.0):
        raise UsageError(f"--condition-max must be >= 1 (a condition number), got {args.condition_max}")
    robot, name = _robot(args)
    title = name or os.path.basename(args.robot)
    report = build_report(robot, title, quick=args.quick, condition_max=args.condition_max, progress=_stage(err))
    path = report.write(args.output)
    err.write(f"clavel: wrote {path.resolve()}\n")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    out, err = sys.stdout, sys.stderr
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and not argv[0].startswith("-") and argv[0] not in COMMANDS:
        parser.print_usage(err)
        err.write(f"clavel: error: unknown command {argv[0]!r}; the commands are {', '.join(COMMANDS)}\n")
        return EXIT_USAGE
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:
            # Named by the subcommand that was given them, with its usage.
            sub = getattr(args, "_parser", parser)
            sub.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as e:  # argparse: --help (0) or a usage error (2)
        return e.code if isinstance(e.code, int) else EXIT_USAGE
    try:
        if args.command in (None, "demo"):
            return demo(getattr(args, "preset", "default"), out)
        if args.command == "convert":
            return _run_convert(args, out, err)
        if args.command == "workspace":
            return _run_workspace(args, out, err)
        if args.command == "report":
            return _run_report(args, out, err)
        return _run_poses(args, out, err)
    except UsageError as e:
        sub = getattr(args, "_parser", parser)
        sub.print_usage(err)
        err.write(f"{sub.prog}: error: {e}\n")
        return EXIT_USAGE
    except ClavelError as e:
        err.write(f"clavel: error: {e}\n")
        return EXIT_USAGE
    except OSError as e:
        if isinstance(e, BrokenPipeError):
            _quiet_stdout()
            return EXIT_OK
        err.write(f"clavel: error: {_os_error(e)}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        err.write("\nclavel: interrupted\n")
        return 130
    except Exception as e:  # noqa: BLE001 - the user gets a message, never a traceback
        err.write(f"clavel: internal error: {type(e).__name__}: {e} (this is a bug in clavel; please report it "
                  f"with the command that caused it)\n")
        return EXIT_INTERNAL


def _quiet_stdout() -> None:
    """After a closed pipe (``clavel ... | head``): no second error when Python flushes stdout."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, io.UnsupportedOperation):
        pass


def run() -> None:
    """The console entry point: ``sys.exit(main())``."""
    sys.exit(main())

