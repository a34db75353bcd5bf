"""What the subcommands of :mod:`clavel.cli` share: the exit codes and option choices, the argument
parser class and :class:`UsageError`, the argument types and the shared options (robot, units),
the robot and the input files (CSV, .npy), the output (:class:`_Writer` for table, CSV and
JSON, :func:`_emit`), the progress lines, and the text of an OSError.
"""

from __future__ import annotations

import argparse
import csv
import difflib
import io
import json
import math
import os
import re
from decimal import Decimal
from typing import Any, Callable, Sequence, TextIO, Union

import numpy as np
from numpy.typing import NDArray

from .._files import read_text
from .. import firmware as _firmware  # noqa: F401 - the firmwares' conventions, in CONVENTIONS from then on
from ..conventions import CONVENTIONS, Convention
from ..errors import InputError
from ..presets import PRESETS, preset
from ..robot import ArrayLike, Delta
from ..robotfile import LENGTH_UNITS, RobotFile, load_robot_file

EXIT_OK, EXIT_NO, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3
#: Batches above this many poses show a progress line on stderr when it is a terminal.
PROGRESS_THRESHOLD = 100_000
#: Poses computed per call to the core.
CHUNK = 65_536
FORMATS = ("table", "csv", "json", "npy")
COMMANDS = ("demo", "ik", "fk", "jacobian", "singularity", "convert", "workspace", "report", "calibrate",
            "tolerance", "motion", "export", "view", "compare", "design", "identify")
ANGLES = ("deg", "rad")
ASSEMBLIES = ("below", "above")
SOURCES = ("robot", "toml", "tutorial", "williams", "klipper", "rrf", "fluidnc", "grblhal")
TARGETS = ("toml", "json", "williams", "tutorial", "klipper", "rrf", "fluidnc", "grblhal")
#: The conventions of poses (``--convention``): docs/CONVENTIONS.md, "Conventions of poses".
CONVENTION_NAMES = tuple(CONVENTIONS)
#: The units the command line speaks when neither an option, a header nor a robot file says.
DEFAULT_UNITS = ("m", "deg")


# -- argument parsing --------------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    """argparse, reading negative numbers such as ``-1e-3`` and ``-inf`` as values, not options,
    and taking options only as spelled (no abbreviations: ``--inp`` is not ``--input``)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


def _unknown_option(parser: argparse.ArgumentParser, argv: Sequence[str]) -> str | None:
    """The message for the first option in ``argv`` that ``parser`` does not know, naming the
    closest one it does ("unknown option --inptu; did you mean --input?"), or None. Checked before
    argparse parses, which would otherwise report the value after it as a misplaced argument."""
    known = sorted(parser._option_string_actions)
    for token in argv:
        if token == "--":
            return None
        if not token.startswith("-") or token == "-" or parser._negative_number_matcher.match(token):
            continue
        option = token.split("=", 1)[0]
        if option in parser._option_string_actions:
            continue
        long_names = [k for k in known if k.startswith("--")]
        close = difflib.get_close_matches(option, long_names, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]}?" if close else f"; the options are {', '.join(long_names)}"
        return f"unknown option {option}{hint}"
    return None


class UsageError(Exception):
    """A combination of arguments that argparse cannot check; reported like argparse's errors."""


def _branch(text: str) -> str | int | tuple[str, ...]:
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


def _choice(what: str, allowed: Sequence[str]) -> Callable[[str], str]:
    """An argparse type accepting one of ``allowed``, with a message of clavel's own."""
    def parse(text: str) -> str:
        if text in allowed:
            return text
        listed = allowed[-1] if len(allowed) == 1 else ", ".join(allowed[:-1]) + " or " + allowed[-1]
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


def _json_safe(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (JSON null), through dicts, lists
    and tuples."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _add_robot_options(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--robot", metavar="FILE", help="a robot file (TOML, docs/ROBOT-FILES.md)")
    g.add_argument("--preset", metavar="NAME",
                   help=f"a built-in robot: {', '.join(PRESETS)} (default: default)")


def _add_unit_options(p: argparse.ArgumentParser, angles: bool = True) -> None:
    p.add_argument("--units", type=_choice("length unit", tuple(LENGTH_UNITS)), default=None,
                   metavar=_metavar(tuple(LENGTH_UNITS)),
                   help="unit of lengths, input and output (default: the robot file's, else m)")
    if angles:
        p.add_argument("--angles", type=_choice("angle unit", ANGLES), default=None, metavar=_metavar(ANGLES),
                       help="unit of angles, input and output (default: the robot file's, else deg)")


def _add_convention_options(p: argparse.ArgumentParser, what: str = "positions, angles and leg order") -> None:
    p.add_argument("--convention", type=_choice("convention", CONVENTION_NAMES), default="clavel",
                   metavar=_metavar(CONVENTION_NAMES),
                   help=f"the frame of {what}, in and out (default: clavel; docs/CONVENTIONS.md)")
    p.add_argument("--shoulder-height", type=_length_text, default=None, metavar="LENGTH", dest="shoulder_height",
                   help="klipper, rrf: the shoulders' height above the bed, in --units (default: the robot file's)")


def _length_text(text: str) -> str:
    if not _is_number(text.strip()) or not math.isfinite(float(text)):
        raise argparse.ArgumentTypeError(f"invalid length {text!r}: a finite number")
    return text.strip()


# -- the robot and the inputs --------------------------------------------------------------------------
def _robot(args: argparse.Namespace) -> tuple[Delta, str | None]:
    """The robot and its name (the preset's, or the robot file's ``name``)."""
    f = _robot_file(args)
    return f.robot, f.name


def _robot_file(args: argparse.Namespace) -> RobotFile:
    """The robot of ``--robot FILE`` (a robot file, a Klipper printer.cfg or an RRF config.g) or
    ``--preset NAME`` with what the file says besides (its units: the commands' default units).
    A preset has no units of its own: the defaults are metres and degrees."""
    robot_file, name = getattr(args, "robot", None), getattr(args, "preset", None)
    if robot_file == "":
        raise UsageError("--robot needs a file name")
    if name == "":
        raise UsageError(f"--preset needs a name: {', '.join(PRESETS)}")
    if robot_file is not None:
        return load_robot_file(robot_file)
    name = name or "default"
    return RobotFile(preset(name), name, ("m", "rad"), "preset", None)


class _Units:
    """The units of a command: ``length`` and ``angle``, each with the source that decided it
    (``"--units mm"``, ``"the robot file my.toml"``, ``"the default"``)."""

    def __init__(self, length: str, angle: str, length_from: str, angle_from: str) -> None:
        self.length, self.angle, self.length_from, self.angle_from = length, angle, length_from, angle_from


def _units(args: argparse.Namespace, f: RobotFile | None) -> _Units:
    """The units given by ``--units``/``--angles``, else the robot file's, else m and deg."""
    length = getattr(args, "units", None)
    angle = getattr(args, "angles", None)
    length_from = f"--units {length}" if length else None
    angle_from = f"--angles {angle}" if angle else None
    if f is not None and f.format != "preset":
        file_name = getattr(args, "robot", None) or "the robot file"
        what = {"klipper": "the Klipper config", "rrf": "the RepRapFirmware config"}.get(f.format, "the robot file")
        if length is None:
            length, length_from = f.units[0], f"{what} {file_name} (in {f.units[0]})"
        if angle is None:
            angle, angle_from = f.units[1], f"{what} {file_name} (in {f.units[1]})"
    if length is None:
        length, length_from = DEFAULT_UNITS[0], "the default (m)"
    if angle is None:
        angle, angle_from = DEFAULT_UNITS[1], "the default (deg)"
    return _Units(length, angle, length_from, angle_from)  # type: ignore[arg-type]  # each *_from set with its unit


def _shoulder_height(args: argparse.Namespace, f: RobotFile | None, conv: Convention, units: _Units) -> float | None:
    """The shoulders' height above the bed (m) for a bed frame: ``--shoulder-height`` (in the
    units), else the robot file's; a usage error when a bed frame has neither."""
    text = getattr(args, "shoulder_height", None)
    if text is not None:
        if not conv.bed_frame:
            raise UsageError(f"--shoulder-height is for the bed frames (--convention klipper or rrf), "
                             f"not --convention {conv.name}")
        return to_si(float(text), units.length, text)
    if not conv.bed_frame:
        return None
    if f is not None and f.shoulder_height is not None:
        return f.shoulder_height
    raise UsageError(f"--convention {conv.name} puts the origin on the bed: give --shoulder-height (the shoulders' "
                     f"height above the bed, in {units.length}), a printer.cfg or config.g as --robot, or a robot "
                     f"file with [firmware] shoulder_height")


#: The firmware configs a robot file may be, by format (the pose commands' note on their frame).
_FIRMWARE_FILES = {"klipper": "a Klipper printer.cfg", "rrf": "a RepRapFirmware config.g",
                   "fluidnc": "a FluidNC config.yaml", "grblhal": "a grblHAL settings list"}


def _firmware_frame_note(f: RobotFile | None, conv: Convention) -> str | None:
    """The stderr note when a firmware's config is used in clavel's base frame (the
    positions are then not the firmware's: z up from the shoulders, not from the bed), else None."""
    if f is None or conv.name != "clavel" or f.format not in _FIRMWARE_FILES:
        return None
    frame = "z up from the shoulders, not from the bed" if CONVENTIONS[f.format].bed_frame else "its x and y turned"
    return (f"clavel: note: the robot is {_FIRMWARE_FILES[f.format]}, used here in clavel's base frame ({frame}); "
            f"give --convention {f.format} for the firmware's coordinates")


def _units_hint(given: NDArray[np.float64], unit: str, failed: NDArray[np.bool_], reach: float,
                reachable: Callable[[NDArray[np.float64], str], NDArray[np.bool_]]) -> str | None:
    """A hint for lengths given in the wrong unit: the failed rows of ``given`` (N, 3), in
    ``unit``, lie orders of magnitude beyond the robot's ``reach`` (m) or within a hundredth of it,
    and the same numbers in the other unit (``reachable(values, other_unit)``, a mask) are mostly
    reachable. None when nothing suggests a slip."""
    if not failed.any():
        return None
    rows = given[failed]
    scale, other = (1.0, "mm") if unit == "m" else (1e-3, "m")
    size = float(np.median(np.linalg.norm(rows, axis=1))) * scale
    if not math.isfinite(size) or not (size > 10.0 * reach or (unit == "mm" and 0 < size < reach / 100.0)):
        return None
    ok = reachable(rows, other)
    if ok.mean() < 0.5:
        return None
    ratio = size / reach
    how = f"{ratio:.0f} times" if ratio > 1 else f"1/{1 / ratio:.0f} of"
    return (f"clavel: note: the unreachable positions are {how} the robot's reach ({_plain(reach)} m) from its "
            f"origin; read in {other}, {int(ok.sum())} of {len(ok)} are reachable: did you mean --units {other}?")


# -- units: exact conversions in and out --------------------------------------------------------------
_SCALE = {"m": 0, "mm": -3}


def to_si(value: float, unit: str, text: str | None = None) -> float:
    """A value in ``unit`` (m, mm, rad, deg) -> SI. A length given as decimal ``text`` is scaled
    in decimal and rounded once (``33.812`` mm is the float of 0.033812 m); a float is scaled by
    a correctly rounded division; degrees are ``np.radians``."""
    if unit in ("m", "rad"):
        return float(value)
    if unit == "mm":
        if text is not None and _is_number(text) and math.isfinite(float(text)):
            return _scaled(text, -3)
        return float(value) / 1000.0
    return float(np.radians(value))


def _scaled(text: str, power: int) -> float:
    """float(text x 10**power), correctly rounded: the exponent of the decimal text shifted."""
    m = re.fullmatch(r"([+-]?(?:\d+\.?\d*|\.\d+))(?:[eE]([+-]?\d+))?", text.strip())
    if m is None:
        return float(text) * 10.0 ** power
    return float(f"{m.group(1)}e{int(m.group(2) or 0) + power}")


def column_to_si(values: np.ndarray, unit: str, texts: list[list[str]] | None, col: int) -> np.ndarray:
    """A column of input values in ``unit`` -> SI: from the CSV texts when there are (exact decimal
    scaling for mm), else from the binary values."""
    v = np.asarray(values, dtype=np.float64)
    if unit in ("m", "rad"):
        return v.copy()
    if unit == "deg":
        return np.radians(v)
    if texts is not None:
        return np.array([_scaled(row[col], -3) for row in texts], dtype=np.float64)
    return v / 1000.0


def from_si_text(values: ArrayLike, unit: str) -> list[str]:
    """The shortest text of each SI value in ``unit`` that this command line reads back to the same
    SI value: the shortest repr of the metres with the decimal point moved for mm (exact); for
    degrees the shortest of 15 to 17 significant digits whose ``np.radians`` is the value (the
    repr of the degrees when none is: within one unit in the last place)."""
    a = np.asarray(values, dtype=np.float64)
    if unit in ("m", "rad"):
        return [repr(x) for x in a.tolist()]
    if unit == "mm":
        return [_shift_repr(x, 3) for x in a.tolist()]
    deg = np.degrees(a)
    out = []
    for x, d in zip(a.tolist(), deg.tolist()):
        text = repr(d)
        if math.isfinite(d):
            for digits in (15, 16, 17):
                t = float(f"{d:.{digits}g}")
                if float(np.radians(t)) == x:
                    text = repr(t)
                    break
        out.append(text)
    return out


def _shift_repr(x: float, power: int) -> str:
    """The shortest repr of ``x`` with its decimal point moved ``power`` places right, exactly
    (written as Python writes floats)."""
    if not math.isfinite(x):
        return repr(x)
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    d = Decimal(repr(x)).scaleb(power).normalize()
    sign, digits, _ = d.as_tuple()
    e = d.adjusted()
    if -5 <= e < 16:
        text = format(d, "f")
        return text if "." in text else text + ".0"
    mantissa = str(digits[0]) + ("." + "".join(map(str, digits[1:])) if len(digits) > 1 else "")
    return f"{'-' if sign else ''}{mantissa}e{e:+03d}"


class _Inputs:
    """A batch of poses as given (in the user's units: ``values``), with where each row came from
    (for messages), the text of each value (CSV, for exact unit conversions) and what the header
    or the .npy field names say: ``header_unit`` (a unit, and the column that says it) and
    ``header_convention`` (a convention, and its column)."""

    def __init__(self, values: np.ndarray, single: bool, source: str, rows: list[str] | None = None,
                 texts: list[list[str]] | None = None, header_unit: tuple[str, str] | None = None,
                 header_convention: tuple[str, str] | None = None, header_line: str | None = None,
                 passed: list[str | None] | None = None):
        self.values, self.single, self.source, self.rows = values, single, source, rows
        self.texts, self.header_unit, self.header_convention = texts, header_unit, header_convention
        self.header_line = header_line or source
        #: Per row, the status of a failed row of another command's output (its values NaN),
        #: passed through uncomputed; None for a row to compute. None: no such rows.
        self.passed = passed


def _read_inputs(args: argparse.Namespace) -> _Inputs:
    fields = args._fields
    given = [getattr(args, f) for f in fields]
    if args.input is not None:
        if any(v is not None for v in given):
            raise UsageError(f"give either {', '.join(fields)} on the command line or --input FILE, not both")
        inputs = _read_file(args.input, fields, args._kind)
    else:
        if any(v is None for v in given):
            raise UsageError(f"give {', '.join(fields)} (three numbers) or --input FILE")
        numbers = []
        for f, text in zip(fields, given):
            if not _is_number(text.strip()):
                raise UsageError(f"argument {f}: invalid number {text!r}")
            numbers.append(float(text))
        inputs = _Inputs(np.array([numbers], dtype=np.float64), True, "", texts=[[t.strip() for t in given]])
    bad = ~np.isfinite(inputs.values)
    if inputs.passed is not None:
        bad[[p is not None for p in inputs.passed]] = False
    if bad.any():
        row, col = (int(i) for i in np.argwhere(bad)[0])
        where = "" if inputs.single else f"{inputs.rows[row]}: " if inputs.rows else f"{inputs.source}: row {row + 1}: "
        raise InputError(f"{where}{fields[col]} = {_plain(inputs.values[row, col])}: inputs must be finite")
    return inputs


def _plain(x: float) -> str:
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf") if math.isinf(x) else repr(x)


#: A number in an input file: ASCII decimal digits with an optional point and exponent, or nan and
#: inf (read, then rejected as not finite). Narrower than float(), which also takes "1_0" and the
#: digits of other scripts.
_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?|inf|infinity|nan)", re.IGNORECASE | re.ASCII)
_UNIT_WORDS = {"m": "metres", "mm": "millimetres", "deg": "degrees", "rad": "radians"}


def _is_number(cell: str) -> bool:
    return _NUMBER.fullmatch(cell) is not None


def _header_cell(cell: str, kind: str) -> tuple[str | None, str | None]:
    """(unit, convention) that a header cell names: ``x_mm`` (mm), ``theta1_2_deg`` (deg),
    ``x_klipper_mm`` (mm, klipper); None for what it does not name."""
    parts = cell.strip().lower().split("_")
    unit = parts[-1] if parts[-1] in _UNIT_WORDS else None
    if unit is not None:
        parts = parts[:-1]
    conv = parts[-1] if len(parts) > 1 and parts[-1] in CONVENTIONS else None
    return unit, conv


def _header(cells: list[str], kind: str, name: str, number: int) -> tuple[tuple[str, str] | None,
                                                                              tuple[str, str] | None]:
    """The unit and the convention the header's cells name (each with the cell that names it);
    cells that disagree, or a unit of the wrong kind, are an input error naming them."""
    unit = conv = None
    lengths = ("m", "mm")
    for cell in cells:
        u, c = _header_cell(cell, kind)
        if u is not None:
            if (u in lengths) != (kind == "length"):
                want = "a length (m, mm)" if kind == "length" else "an angle (deg, rad)"
                raise InputError(f"{name}:{number}: column {cell!r}: the unit {u} is not {want}")
            if unit is not None and unit[0] != u:
                raise InputError(f"{name}:{number}: the header's columns {unit[1]!r} and {cell!r} give different units "
                                 f"({unit[0]} and {u})")
            unit = unit or (u, cell)
        if c is not None:
            if conv is not None and conv[0] != c:
                raise InputError(f"{name}:{number}: the header's columns {conv[1]!r} and {cell!r} give different "
                                 f"conventions ({conv[0]} and {c})")
            conv = conv or (c, cell)
    return unit, conv


def _delimiter(line: str) -> str | None:
    """The delimiter of a CSV line: ``;`` (then a ``,`` is a decimal comma), ``,``, a tab, else
    None (whitespace)."""
    for d in (";", ",", "\t"):
        if d in line:
            return d
    return None


def _read_npy(path: str, fields: Sequence[str], kind: str) -> _Inputs:
    try:
        a = np.load(path, allow_pickle=False)
    except (ValueError, EOFError) as e:
        raise InputError(f"{path}: not a numeric .npy file ({e or 'it is empty'})") from None
    except MemoryError:
        raise InputError(f"{path}: the array it declares does not fit in memory") from None
    unit = conv = None
    if a.dtype.names:  # a structured array, as clavel writes: its fields name the columns and units
        names = list(a.dtype.names)
        chosen = []
        for f in fields:
            match = [n for n in names if n.lower() == f or n.lower().startswith(f + "_")]
            if not match:
                raise InputError(f"{path}: no field {f!r} (the fields are {', '.join(names)})")
            chosen.append(match[0])
        unit, conv = _header(chosen, kind, path, 0)
        a = np.stack([a[n] for n in chosen], axis=-1) if a.ndim else np.stack([a[n] for n in chosen])[None]
    if a.dtype.kind not in "iuf":
        raise InputError(f"{path}: expected numbers, got an array of dtype {a.dtype}")
    if a.ndim == 1 and a.shape[0] == 3:
        a = a.reshape(1, 3)
    if a.ndim != 2 or a.shape[1] != 3:
        raise InputError(f"{path}: expected an array of shape (N, 3), got shape {a.shape}")
    if a.shape[0] == 0:
        raise InputError(f"{path}: no poses")
    return _Inputs(a.astype(np.float64), False, path, header_unit=unit, header_convention=conv)


def _read_file(path: str, fields: Sequence[str], kind: str = "length") -> _Inputs:
    if path.lower().endswith(".npy"):
        return _read_npy(path, fields, kind)
    name = "<stdin>" if path == "-" else path
    text = read_text(path, kind="data")  # held to clavel.limits: the size before it is read, the lines
    values, rows, texts = [], [], []
    first = True
    unit = conv = None
    header_line = None
    picked: list[int] | None = None
    width, status_column = 3, None
    passed: list[str | None] = []
    for number, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        delimiter = _delimiter(s)
        try:
            if delimiter is None:
                cells = s.split()
            else:
                cells = next(csv.reader([s], delimiter=delimiter))
        except csv.Error as e:  # a field over csv.field_size_limit()
            raise InputError(f"{name}:{number}: malformed CSV: {e}") from None
        cells = [c.strip() for c in cells]
        if len(cells) == 4 and cells[-1] == "":  # a trailing delimiter
            cells = cells[:3]
        is_number = [_is_number(c) for c in cells]
        # A header is a first line with no number in it; a first line with numbers is data.
        if first and not any(is_number):
            first = False
            if len(cells) != 3:
                picked = _pick_columns(cells, fields)
                if picked is None:
                    shown = {";": "semicolons", ",": "commas", "\t": "tabs", None: "spaces"}[delimiter]
                    raise InputError(f"{name}:{number}: the header has {len(cells)} columns (separated by {shown}); "
                                     f"expected 3 ({', '.join(fields)}), or columns named so (as clavel writes them)")
                width = len(cells)
                status_column = next((i for i, c in enumerate(cells) if c.lower() == "status"), None)
                cells = [cells[i] for i in picked]
            unit, conv = _header(cells, kind, name, number)
            header_line = f"{name}:{number}"
            continue  # the header
        first = False
        status_text: str | None = None
        if picked is not None:
            if len(cells) != width:
                raise InputError(f"{name}:{number}: expected {width} values, as the header has, got {len(cells)}")
            status_text = None if status_column is None else cells[status_column]
            cells = [cells[i] for i in picked]
            is_number = [_is_number(c) for c in cells]
            if status_text is not None and (status_text == "ok" or not all(is_number) or
                                            all(math.isfinite(float(c)) for c in cells)):
                status_text = None  # a row to compute
        if len(cells) != 3:
            shown = {";": "semicolons", ",": "commas", "\t": "tabs", None: "spaces"}[delimiter]
            raise InputError(f"{name}:{number}: expected 3 values ({', '.join(fields)}) separated by {shown}, "
                             f"got {len(cells)}")
        if not all(is_number):
            col = is_number.index(False)
            hint = ""
            if delimiter == ";" and re.fullmatch(r"[+-]?\d+,\d+", cells[col]):
                hint = f" (a decimal comma? write {cells[col].replace(',', '.')})"
            raise InputError(f"{name}:{number}: {fields[col]}: {cells[col]!r} is not a number{hint}")
        values.append([float(c) for c in cells])
        texts.append(cells)
        rows.append(f"{name}:{number}")
        passed.append(status_text)
    if not values:
        raise InputError(f"{name}: no poses")
    return _Inputs(np.array(values, dtype=np.float64), False, name, rows, texts, unit, conv, header_line,
                   passed if any(p is not None for p in passed) else None)


def _pick_columns(cells: Sequence[str], fields: Sequence[str]) -> list[int] | None:
    """The columns of ``fields`` in a header of more columns (another command's output, such
    as ik's CSV for fk): each the first cell named the field or the field and a suffix
    (``theta1_1_deg``, ``theta1_1_klipper_deg``); None when one is missing."""
    out = []
    for f in fields:
        match = [i for i, c in enumerate(cells) if c.lower() == f or c.lower().startswith(f + "_")]
        if not match:
            return None
        out.append(match[0])
    return out


def _input_units(inputs: _Inputs, units: _Units, kind: str) -> str:
    """The unit of the input values: the one the header (or the .npy fields) names, which must
    agree with ``--units``/``--angles`` or the robot file's; else the command's."""
    unit = units.length if kind == "length" else units.angle
    source = units.length_from if kind == "length" else units.angle_from
    if inputs.header_unit is None:
        return unit
    said, cell = inputs.header_unit
    if said != unit and not source.startswith("the default"):
        raise InputError(f"{inputs.header_line}: the header's column {cell!r} is in {_UNIT_WORDS[said]}, but "
                         f"{source} says {_UNIT_WORDS[unit]}; make them agree (or drop the unit from one)")
    return said


def _input_convention(inputs: _Inputs, conv: Convention, explicit: bool) -> None:
    if inputs.header_convention is None:
        return
    said, cell = inputs.header_convention
    if said != conv.name:
        given = f"--convention {conv.name}" if explicit else "the default convention clavel"
        raise InputError(f"{inputs.header_line}: the header's column {cell!r} is in {CONVENTIONS[said].title}'s "
                         f"frame, but {given} says {conv.title}'s; give --convention {said}")


# -- output ------------------------------------------------------------------------------------------------
class _Progress:
    """The progress of long work on ``stream`` (tqdm's bar: percentage, rate and time left),
    shown only when the stream is a terminal and ``total`` exceeds ``threshold``: piped output
    stays silent. ``update(done)`` takes the count done so far."""

    def __init__(self, what: str, total: int, stream: TextIO, unit: str = "poses",
                 threshold: int = PROGRESS_THRESHOLD) -> None:
        self.done = 0
        self.bar: Any = None  # a tqdm bar (tqdm is untyped), or None
        if total > threshold and _isatty(stream):
            from tqdm import tqdm

            # Through a plain writer: tqdm stays silent when handed sys.stderr itself on a
            # pseudo-terminal (measured), while it draws on any other stream.
            self.bar = tqdm(total=total, desc=f"clavel {what}", unit=f" {unit}", unit_scale=True,
                            file=_Writes(stream), leave=False, ncols=_columns(stream))

    def update(self, done: int) -> None:
        if self.bar is not None:
            self.bar.update(done - self.done)
            self.done = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class _Writes:
    """A stream's write and flush, and nothing else."""

    def __init__(self, stream: TextIO) -> None:
        self.write: Callable[[str], object]
        self.flush: Callable[[], object]
        self.write, self.flush = stream.write, getattr(stream, "flush", lambda: None)


def _columns(stream: TextIO) -> int:
    """The width of the terminal behind ``stream``, 80 where it does not say (a terminal of no
    size, as a fresh pseudo-terminal has, would hide the bar)."""
    try:
        cols = os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, ValueError, OSError):
        cols = 0
    return cols if cols > 0 else 80


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


#: A column's values: an array or a list (SI numbers in a "num" column; anything, shown as text, in a "str" one).
ColumnValues = Union[NDArray[Any], Sequence[Any]]
#: (name, "num" | "str", array or list[, unit]): a "num" column holds SI values and its unit
#: ("m", "mm", "deg", "rad"; None or absent for a number without one), the writer converts them.
Column = Union[tuple[str, str, ColumnValues], tuple[str, str, ColumnValues, Union[str, None]]]
#: [(name, "num" | "str", array or list, unit)]: the columns of a table (:data:`Column`).
Columns = list[Column]


def _format_from_extension(path: str | None) -> str | None:
    if path is None:
        return None
    ext = os.path.splitext(path)[1].lower()
    return {".csv": "csv", ".json": "json", ".npy": "npy"}.get(ext)


def _in_unit(values: ColumnValues, unit: str | None) -> NDArray[np.float64]:
    """SI values in ``unit`` as floats (for a table's fixed decimals)."""
    a = np.asarray(values, dtype=np.float64)
    if unit == "mm":
        return a * 1e3
    if unit == "deg":
        return np.degrees(a)
    return a


def _unit_of(column: Column) -> str | None:
    """The unit a column's SI values are shown in: its fourth entry, (name, kind, values, unit);
    None for a column of three, whose values are shown as they are."""
    return column[3] if len(column) > 3 else None


class _Writer:
    """Formats columns as a table, CSV, JSON or .npy, one chunk of rows at a time."""

    def __init__(self, fmt: str, precision: int | None) -> None:
        self.fmt, self.precision = fmt, precision

    def numbers(self, values: ColumnValues, unit: str | None = None) -> list[str]:
        """The text of a column of SI numbers in ``unit``: fixed decimals, or the shortest text that
        reads back to the same SI value (:func:`from_si_text`)."""
        if self.precision is None and self.fmt != "table":
            return from_si_text(values, unit or "m")
        a = _in_unit(values, unit)
        digits = 6 if self.precision is None else self.precision
        with np.errstate(invalid="ignore"):
            a = np.where(np.round(a, digits) == 0.0, 0.0, a)  # no "-0.000000"
        return [f"{x:.{digits}f}" for x in a.tolist()]

    def chunk(self, cols: Columns) -> list[Any]:
        """One chunk of rows, formatted: lines for csv and json, columns of cells for a table, the
        columns themselves for npy."""
        if self.fmt == "npy":
            return [[[float(t) for t in self.numbers(c[2], _unit_of(c))] if c[1] == "num" else [str(v) for v in c[2]]
                     for c in cols]]
        cells = [self.numbers(c[2], _unit_of(c)) if c[1] == "num" else [str(v) for v in c[2]] for c in cols]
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

    def finish(self, names: list[str], kinds: list[str], parts: list[list[Any]]) -> str | bytes:
        """The whole output from the formatted chunks (bytes for npy)."""
        if self.fmt == "npy":
            columns = [[v for part in parts for v in part[0][i]] for i in range(len(names))]
            dtype = [(n, np.float64) if k == "num" else (n, f"U{max([1] + [len(v) for v in col])}")
                     for n, k, col in zip(names, kinds, columns)]
            table = np.empty(len(columns[0]) if columns else 0, dtype=dtype)
            for n, col in zip(names, columns):
                table[n] = col
            data = io.BytesIO()
            np.save(data, table, allow_pickle=False)
            return data.getvalue()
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


def _emit(text: str | bytes, path: str | None, out: TextIO) -> None:
    if isinstance(text, bytes):
        if path is None:
            raise UsageError("the npy format is binary: give --output FILE.npy")
        with open(path, "wb") as f:
            f.write(text)
        return
    if path is None:
        out.write(text)
    else:
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(text)


# -- messages ----------------------------------------------------------------------------------------------
def _os_error(e: OSError) -> str:
    name = e.filename if e.filename is not None else ""
    reason = e.strerror or str(e)
    return f"{name}: {reason}" if name else reason


def _stage(err: TextIO) -> Callable[[str], None]:
    """A progress line per stage on stderr when it is a terminal."""
    tty = _isatty(err)

    def say(message: str) -> None:
        if tty:
            err.write(f"clavel: {message}...\n")
            err.flush()

    return say
