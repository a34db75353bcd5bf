"""The pose subcommands ``ik``, ``fk``, ``jacobian`` and ``singularity``: a single pose from the
command line or a batch from a file, computed in chunks, written as a table, CSV or JSON, with the
answer "no" (unreachable, no assembly, singular) as exit status 1 and a line on stderr. ``ik`` and
``singularity`` also note on stderr (exit status unchanged) the poses whose singularity measure is
below MEASURE_MIN: near a singularity, which the condition number can miss."""

from __future__ import annotations

import argparse
import re
from typing import TextIO

import numpy as np
from numpy.typing import NDArray

from .. import firmware
from ..robot import DEFAULT_TOLERANCE, MEASURE_MIN, Delta, Singularity
from ..status import describe
from ..conventions import Convention, convention
from ._common import (ASSEMBLIES, CHUNK, EXIT_NO, EXIT_OK, FORMATS, Columns, ColumnValues, UsageError,
                      _add_convention_options, _add_robot_options, _add_unit_options, _branch, _choice, _emit,
                      _firmware_frame_note, _format_from_extension, _units_hint, _Inputs, _input_convention, _input_units, _metavar, _Parser, _plain,
                      _precision, _Progress, _read_inputs, _robot_file, _shoulder_height, _tolerance, _units, _Writer,
                      column_to_si)

_EPILOGS = {
    "ik": """\
examples:
  clavel ik 0.05 -0.02 -0.7                   # theta1 (deg) of the default robot at p (m)
  clavel ik --units mm --angles rad 50 -20 -700
  clavel ik --branch out,in,out --robot my-delta.toml 0 0 -800  # in the file's units (mm)
  clavel ik --input poses.csv --format csv --output angles.csv
  clavel ik --robot printer.cfg --convention klipper 0 0 60    # the nozzle at z = 60 mm above the bed
output columns: x, y, z (the input), theta1_1..theta1_3 (legs 1-3), measure (the singularity
measure min(|sin theta2 sin theta3| of every leg, sigma_min(J_p)): 0 singular, 1 best), status.
A pose whose measure is below {measure_min:g} gets a note on stderr: near a singularity (the term and
its value).
exit status: 0 every pose reachable, 1 some pose unreachable, 2 usage or input error.""",
    "fk": """\
examples:
  clavel fk -7.1 -7.1 -7.1                    # p (m) of the default robot at theta1 (deg)
  clavel fk --assembly above -- -40 -30 -35
  clavel fk --angles rad --units mm --input angles.npy --format json
  clavel fk --convention tutorial 10 20 30   # the angles as the tutorial code's (down positive)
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
  clavel singularity 0 0 -1.0897247358851685  # every leg stretched: inverse singular, exit 1
  clavel singularity 0 0 -1.0897              # 0.02 mm from it: regular, a note says near, exit 0
  clavel singularity --tol 1e-4 --input poses.csv --format csv
output columns: x, y, z (the input), kind (none, inverse, direct, combined), leg_measure_1..3
(|sin theta2 sin theta3|, 0 singular, 1 best), abs_det_jp (|det J_p|), cond_j (the condition
number of J_theta^-1 J_p), measure (the singularity measure: the smallest leg measure or
sigma_min(J_p), whichever is smaller; 0 singular, 1 best), conditions (the paper's conditions
that hold: (17), (18) per leg, (19), (20)), status.
A regular pose whose measure is below {measure_min:g} gets a note on stderr: near a singularity (the
term and its value); the condition number alone can miss it (every leg stretched together).
exit status: 0 no pose singular, 1 some pose singular or unreachable, 2 usage or input error.""",
}


def add_pose_parsers(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the subcommands ``ik``, ``fk``, ``jacobian`` and ``singularity`` to ``sub``."""
    specs = {
        "ik": ("inverse kinematics: actuated angles theta1 at platform positions", ("x", "y", "z"), "length"),
        "fk": ("direct kinematics: platform positions from actuated angles theta1",
               ("theta1_1", "theta1_2", "theta1_3"), "angle"),
        "jacobian": ("the Jacobians J_p and J_theta at platform positions", ("x", "y", "z"), "length"),
        "singularity": ("the singularity classification at platform positions", ("x", "y", "z"), "length"),
    }
    for name, (help_text, fields, kind) in specs.items():
        p = sub.add_parser(name, help=help_text, description=help_text[0].upper() + help_text[1:] + ".",
                           epilog=_EPILOGS[name].format(measure_min=MEASURE_MIN))
        for f in fields:
            p.add_argument(f, nargs="?", type=_number_text,
                           help=f"{'an actuated angle, in --angles' if kind == 'angle' else 'a coordinate, in --units'}"
                                f" (a single pose; or use --input)")
        p.add_argument("--input", metavar="FILE",
                       help="a batch: CSV (three columns, header optional; - for stdin) or .npy (N x 3)")
        _add_robot_options(p)
        _add_unit_options(p)
        _add_convention_options(p)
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
                       help="output format (default: table, or the --output file's extension .csv/.json/.npy)")
        p.add_argument("--precision", type=_precision, default=None, metavar="N",
                       help="decimals of every number (default: 6 in a table, full precision in csv and json)")
        p.add_argument("--output", metavar="FILE", help="write the results to FILE instead of stdout")
        p.set_defaults(_parser=p, _fields=fields, _kind=kind)


def _number_text(text: str) -> str:
    """A number on the command line, kept as its text (for an exact unit conversion)."""
    float(text)  # argparse reports a ValueError as "invalid float value"
    return text


_number_text.__name__ = "float"


def _compute(command: str, robot: Delta, args: argparse.Namespace, si: NDArray[np.float64], conv: Convention,
             height: float | None, length: str, angle: str
             ) -> tuple[Columns, NDArray[np.uint8], NDArray[np.bool_], NDArray[np.bool_]]:
    """Columns (without the echoed input and status; SI values with their unit), status (N,),
    the rows whose answer is no, and the rows to note as near a singularity (``ik``: a reachable
    pose whose singularity measure is below MEASURE_MIN; ``singularity``: such a pose that is not
    singular, which the answer "no" reports). ``si``: the input in SI units, in clavel's frame."""
    tag = "" if conv.name == "clavel" else f"_{conv.name}"
    branch = conv.branch_to_clavel(args.branch) if command != "fk" else "out"  # per leg in the convention's order
    none = np.zeros(len(si), dtype=bool)
    if command == "ik":
        theta, status = robot.ik(si, branch, return_status=True)
        firmware.pose_warnings(conv.name, robot, theta)  # where the firmware computes these otherwise
        # The measure by the analysis kernel (its theta1 and status are ik's, bit for bit).
        measure = robot.analyse(si, branch).measure
        t = conv.theta1_to_angles(theta)
        cols: Columns = [(f"theta1_{i + 1}{tag}_{angle}", "num", t[:, i], angle) for i in range(3)]
        cols.append(("measure", "num", measure, None))
        with np.errstate(invalid="ignore"):
            near = (status == 0) & (measure < MEASURE_MIN)
        return cols, status, status != 0, near
    if command == "fk":
        p, status = robot.fk(si, args.assembly, return_status=True)
        firmware.pose_warnings(conv.name, robot, si)
        q = conv.p_to_position(p, height) if conv.bed_frame else conv.p_to_position(p)
        cols = [(f"{axis}{tag}_{length}", "num", q[:, i], length) for i, axis in enumerate("xyz")]
        return cols, status, status != 0, none
    if command == "jacobian":
        j = robot.jacobians(si, branch)
        jp, jt = conv.jacobians_from_clavel(j.direct, j.inverse)
        cols = [(f"jp_{i + 1}{k + 1}{tag}", "num", jp[:, i, k], None) for i in range(3) for k in range(3)]
        cols += [(f"jtheta_{i + 1}{tag}_{length}", "num", jt[:, i, i], length) for i in range(3)]
        with np.errstate(invalid="ignore"):
            det = j.det_direct if conv.name == "clavel" else np.linalg.det(np.nan_to_num(jp)) * np.where(
                np.isnan(j.det_direct), np.nan, 1.0)
        cols.append((f"det_jp{tag}", "num", det, None))
        return cols, j.status, j.status != 0, none
    s = robot.singularity(si, branch, args.tol)
    conditions = _conditions(s, conv)
    kinds = [str(k) for k in s.kind]  # "not computed" where the pose failed
    measure = conv.legs_from_clavel(s.leg_measure)
    cols = [("kind", "str", kinds)]
    cols += [(f"leg_measure_{i + 1}{tag}", "num", measure[:, i], None) for i in range(3)]
    cols += [("abs_det_jp", "num", np.abs(s.det_direct), None),
             ("cond_j", "num", s.platform_to_joint_condition, None), ("measure", "num", s.measure, None),
             ("conditions", "str", conditions)]
    no = (s.status != 0) | (np.asarray(s.kind) != "none")
    with np.errstate(invalid="ignore"):
        near = ~no & (np.asarray(s.measure) < MEASURE_MIN)
    return cols, s.status, no, near


def _conditions(s: Singularity, conv: Convention | None = None) -> list[str]:
    """The paper's conditions that hold at each pose, as text: "(17) leg 1; (19)" (the legs
    numbered in the convention's order)."""
    c17, c18 = s.cond17, s.cond18
    if conv is not None:
        c17, c18 = conv.legs_from_clavel(c17), conv.legs_from_clavel(c18)
    flags = [c17[:, i] for i in range(3)] + [c18[:, i] for i in range(3)] + [s.cond19, s.cond20]
    labels = [f"(17) leg {i + 1}" for i in range(3)] + [f"(18) leg {i + 1}" for i in range(3)] + ["(19)", "(20)"]
    order = [0, 3, 1, 4, 2, 5, 6, 7]  # leg by leg, then the all-leg conditions
    code = np.zeros(len(flags[0]), dtype=np.int64)
    for bit, f in enumerate(flags):
        code += np.asarray(f, dtype=np.int64) << bit
    text = {int(c): "; ".join(labels[b] for b in order if (int(c) >> b) & 1) for c in np.unique(code)}
    return [text[int(c)] for c in code]


def _describe_all(status: np.ndarray, conv: Convention | None = None) -> list[str]:
    """describe() of every status byte (one call per distinct code), its leg numbered in the
    convention's order."""
    text = {int(c): _describe(int(c), conv) for c in np.unique(status)}
    return [text[int(c)] for c in status]


def _describe(code: int, conv: Convention | None) -> str:
    text = describe(code)
    if conv is None or conv.legs == (0, 1, 2):
        return text
    return re.sub(r"\b(leg |[xyz]_)(\d)\b", lambda m: f"{m.group(1)}{conv.legs.index(int(m.group(2)) - 1) + 1}", text)


def _run_poses(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    command = args.command
    f = _robot_file(args)
    robot = f.robot
    conv = convention(args.convention)
    robot = firmware.convention_robot(robot, conv.name, f.format)  # a firmware's own joint limits
    units = _units(args, f)
    inputs = _read_inputs(args)
    _input_convention(inputs, conv, args.convention != "clavel")
    kind = args._kind
    unit = _input_units(inputs, units, kind)
    length = unit if kind == "length" else units.length
    angle = unit if kind == "angle" else units.angle
    height = _shoulder_height(args, f, conv, units)
    note = _firmware_frame_note(f, conv)
    if note is not None:
        err.write(note + "\n")
    values = inputs.values
    n = values.shape[0]
    given = np.stack([column_to_si(values[:, i], unit, inputs.texts, i) for i in range(3)], axis=-1)
    if kind == "length":
        si_all = conv.position_to_p(given, height) if conv.bed_frame else conv.position_to_p(given)
    else:
        si_all = conv.angles_to_theta1(given)
    tag = "" if conv.name == "clavel" else f"_{conv.name}"
    echo_names = [f"{name}{tag}_{unit}" for name in args._fields]

    fmt = args.format or _format_from_extension(args.output) or "table"
    if fmt == "npy" and args.output is None:
        raise UsageError("--format npy is binary: give --output FILE.npy")
    writer = _Writer(fmt, args.precision)
    progress = _Progress(command, n, err)
    parts, statuses, nos, nears, verdicts = [], [], [], [], []
    names: list[str] = []
    kinds: list[str] = []
    for start in range(0, n, CHUNK):
        stop = min(n, start + CHUNK)
        cols, status, no, near = _compute(command, robot, args, np.ascontiguousarray(si_all[start:stop]), conv,
                                          height, length, angle)
        echo = [(name, "num", given[start:stop, i], unit) for i, name in enumerate(echo_names)]
        texts = _describe_all(status, conv)
        if inputs.passed is not None:  # failed rows of another command's output, passed through
            texts = [t if inputs.passed[k] is None else f"not computed: {inputs.passed[k]}"
                     for k, t in zip(range(start, stop), texts)]
        cols = echo + cols + [("status", "str", texts)]
        names, kinds = [c[0] for c in cols], [c[1] for c in cols]
        parts.append(writer.chunk(cols))
        statuses.append(status)
        nos.append(no)
        nears.append(near)
        if command == "singularity":
            verdicts += [f"{k}: {c}" if c else k for k, c in zip(_column(cols, "kind"), _column(cols, "conditions"))]
        progress.update(stop)
    progress.close()
    _emit(writer.finish(names, kinds, parts), args.output, out)

    status = np.concatenate(statuses)
    no = np.concatenate(nos)
    near = np.concatenate(nears)
    shown_unit = unit if conv.name == "clavel" else f"{unit}, {conv.title}'s frame"
    if near.any():
        first = int(np.flatnonzero(near)[0])
        term = _measure_term(robot, si_all[first], conv.branch_to_clavel(args.branch), conv)
        err.write(_near_message(inputs, near, first, shown_unit, term) + "\n")
    if inputs.passed is not None:
        gone = [k for k, p in enumerate(inputs.passed) if p is not None]
        err.write(f"clavel: note: {len(gone)} of {n} rows passed through, not computed: they failed in the input "
                  f"(first at {_where(inputs, gone[0])}: {inputs.passed[gone[0]]})\n")
        computed = np.array([p is None for p in inputs.passed])
        if not (no & computed).any():
            return EXIT_NO
        no = no & computed
    if not no.any():
        return EXIT_OK
    err.write(_no_message(command, inputs, status, no, shown_unit, verdicts, conv) + "\n")
    if kind == "length":
        def reachable(rows: NDArray[np.float64], other: str) -> NDArray[np.bool_]:
            q = rows * (1e-3 if other == "mm" else 1.0)
            p = conv.position_to_p(q, height) if conv.bed_frame else conv.position_to_p(q)
            return np.asarray(robot.ik(p, conv.branch_to_clavel(args.branch), return_status=True)[1] == 0)

        hint = _units_hint(values, unit, status != 0, robot.reach, reachable)
        if hint is not None:
            err.write(hint + "\n")
    return EXIT_NO


def _measure_term(robot: Delta, p: NDArray[np.float64], branch: tuple[str, str, str], conv: Convention) -> str:
    """The smallest term of the singularity measure at one reachable pose ``p`` (3,) m, in words:
    "leg 2's measure |sin theta2 sin theta3| = 0.015" (the leg numbered in the convention's
    order) or "the direct measure sigma_min(J_p) = 0.003", after the class where it is singular
    ("inverse singular: ...")."""
    s = robot.singularity(p, branch)
    mu, term = float(s.measure), str(s.measure_term)
    if term == "direct":
        text = f"the direct measure sigma_min(J_p) = {mu:.3g}"
    else:
        leg = conv.legs.index(int(term.split()[1]) - 1) + 1
        text = f"leg {leg}'s measure |sin theta2 sin theta3| = {mu:.3g}"
    return text if s.kind == "none" else f"{s.kind} singular: {text}"


def _where(inputs: _Inputs, k: int) -> str:
    """Where row ``k`` (0-based) of a batch came from: its file and line, or its number."""
    return inputs.rows[k] if inputs.rows else f"row {k + 1}"


def _near_message(inputs: _Inputs, near: np.ndarray, first: int, unit: str, term: str) -> str:
    """The stderr note on the poses near a singularity (singularity measure below MEASURE_MIN):
    which, how many, and the smallest term of the first."""
    if inputs.single:
        shown = "[" + ", ".join(_plain(float(x)) for x in inputs.values[0]) + f"] {unit}"
        where = "at" if " singular: " in term else "near"
        return f"clavel: note: p = {shown} is {where} a singularity ({term}, below {MEASURE_MIN:g})"
    return (f"clavel: note: {int(near.sum())} of {len(near)} poses near a singularity (singularity measure below "
            f"{MEASURE_MIN:g}; first at {_where(inputs, first)}: {term})")


def _column(cols: Columns, name: str) -> ColumnValues:
    return next(c[2] for c in cols if c[0] == name)


def _no_message(command: str, inputs: _Inputs, status: np.ndarray, no: np.ndarray, unit: str,
                verdicts: list[str], conv: Convention | None = None) -> str:
    """The stderr line of an answer "no": which poses, how many, and why the first one."""
    failed = status != 0
    what = "with no assembly" if command == "fk" else "unreachable"
    if inputs.single:
        shown = "[" + ", ".join(_plain(float(x)) for x in inputs.values[0]) + f"] {unit}"
        name = "theta1" if command == "fk" else "p"
        if failed[0]:
            return f"clavel: no: {name} = {shown}: {_describe(int(status[0]), conv)}"
        return f"clavel: no: {name} = {shown} is singular ({verdicts[0]})"
    n = len(status)
    parts = []

    if failed.any():
        first = int(np.flatnonzero(failed)[0])
        parts.append(f"{int(failed.sum())} of {n} poses {what} (first at {_where(inputs, first)}: "
                     f"{_describe(int(status[first]), conv)})")
    singular = no & ~failed
    if singular.any():
        first = int(np.flatnonzero(singular)[0])
        parts.append(f"{int(singular.sum())} of {n} poses singular (first at {_where(inputs, first)}: "
                     f"{verdicts[first]})")
    return "clavel: no: " + "; ".join(parts)
