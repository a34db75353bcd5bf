"""Paths from files: CSV waypoints with units in the header, and a G-code subset.

**CSV waypoints.** A header names the columns with their units, then one waypoint per line;
straight lines join them::

    x_mm, y_mm, z_mm, speed_mm_s      # speed (optional): the cap of the line arriving here
    0, 0, -800
    100, 0, -800, 500

Lengths ``_mm``, ``_m`` or ``_in``; speeds ``_mm_s``, ``_m_s``, ``_mm_min`` or ``_in_min``.
Blank lines and lines starting with ``#`` are skipped. The coordinates are the base frame.

**G-code.** ``G0`` (rapid) and ``G1`` (linear) with X Y Z and a feed F; ``G2`` (clockwise) and
``G3`` (counter-clockwise) arcs in the XY plane (seen from +z) with the centre offset I J (from
the start) or the radius R (negative for the arc longer than half a turn), an optional Z change
is refused (no helices); ``G90``/``G91`` absolute/relative coordinates, ``G20``/``G21`` inches or
millimetres, ``G17`` (the XY plane, the only one), ``G4 P`` (dwell, seconds). Comments ``;...``
and ``(...)``, line numbers ``N``, and the printer words ``E``, ``S``, ``T`` and ``M`` codes are
ignored; any other G code is an error naming its line. F is a feed in units per minute and stays
in force; G0 moves at the ``rapid`` speed. The program's (0, 0, 0) is the base-frame point
``origin`` (m), the program's axes the base frame's. Each move stops at a corner (exact stop);
tangent moves join into one smooth piece.
"""

from __future__ import annotations

import math
import re
from typing import Any, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from .._files import read_text
from ..limits import check_text
from ..errors import InputError
from .paths import Arc, Line, Path, Segment

__all__ = ["read_waypoints", "parse_waypoints", "parse_gcode", "read_gcode"]

_LENGTH = {"mm": 1e-3, "m": 1.0, "in": 0.0254}
_SPEED = {"mm_s": 1e-3, "m_s": 1.0, "mm_min": 1e-3 / 60, "in_min": 0.0254 / 60}


def parse_waypoints(text: str, name: str = "<string>") -> Path:
    """A polyline :class:`~clavel.motion.paths.Path` from CSV waypoints (see the module docs)."""
    check_text(text, name, "data")
    header: Optional[list[str]] = None
    points, speeds, lines = [], [], []
    scale: Optional[float] = None
    speed_scale: Optional[float] = None
    for number, raw in enumerate(text.splitlines(), start=1):
        s = raw.split("#", 1)[0].strip() if not raw.strip().startswith("#") else ""
        if not s:
            continue
        cells = [c.strip() for c in (s.split(",") if "," in s else s.split())]
        if header is None:
            header = [c.lower() for c in cells]
            if len(header) not in (3, 4):
                raise InputError(f"{name}:{number}: the header must name x, y, z with their unit "
                                 f"(x_mm, y_mm, z_mm) and optionally a speed (speed_mm_s); got {', '.join(cells)}")
            units = []
            for axis, col in zip("xyz", header[:3]):
                m = re.fullmatch(rf"{axis}_(mm|m|in)", col)
                if not m:
                    raise InputError(f"{name}:{number}: column {col!r} must be {axis}_mm, {axis}_m or {axis}_in "
                                     f"(the unit is required)")
                units.append(m.group(1))
            if len(set(units)) != 1:
                raise InputError(f"{name}:{number}: x, y and z must share one unit, got {', '.join(units)}")
            scale = _LENGTH[units[0]]
            if len(header) == 4:
                m = re.fullmatch(r"speed_(mm_s|m_s|mm_min|in_min)", header[3])
                if not m:
                    raise InputError(f"{name}:{number}: column {header[3]!r} must be speed_mm_s, speed_m_s, "
                                     f"speed_mm_min or speed_in_min")
                speed_scale = _SPEED[m.group(1)]
            continue
        if len(cells) not in (3, len(header)):
            raise InputError(f"{name}:{number}: expected {len(header)} values ({', '.join(header)}), got {len(cells)}")
        try:
            values = [float(c) for c in cells]
        except ValueError:
            bad = next(c for c in cells if not _is_float(c))
            raise InputError(f"{name}:{number}: {bad!r} is not a number") from None
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{name}:{number}: values must be finite")
        points.append(np.array(values[:3]) * scale)
        # Four values only under a header of four columns, which set speed_scale.
        sp = values[3] * speed_scale if len(values) == 4 and speed_scale is not None else None
        if sp is not None and not sp > 0:
            raise InputError(f"{name}:{number}: the speed must be positive, got {cells[3]}")
        speeds.append(sp)
        lines.append(number)
    if header is None or len(points) < 2:
        raise InputError(f"{name}: needs a header and at least two waypoints")
    segs = []
    for k in range(1, len(points)):
        if not np.linalg.norm(points[k] - points[k - 1]) > 0:
            raise InputError(f"{name}:{lines[k]}: the waypoint repeats the previous one")
        segs.append(Line(points[k - 1], points[k], speeds[k]))
    return Path(segs)


def _is_float(c: str) -> bool:
    try:
        float(c)
        return True
    except ValueError:
        return False


def read_waypoints(path: str) -> Path:
    """:func:`parse_waypoints` of a file (held to :mod:`clavel.limits`, a data file's)."""
    return parse_waypoints(read_text(path, kind="data"), path)


_WORD = re.compile(r"([A-Za-z])[ \t]*([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+))")
_EXPONENT = re.compile(r"[0-9.][eE][+-]?[0-9]+")


def _strip_comments(line: str) -> str:
    """``line`` with each ``( )`` comment a space, as the pattern ``\\([^)]*\\)`` would make it, in
    one pass (the pattern is quadratic in a line of unclosed ``(``): a ``(`` without a ``)`` after
    it, and what follows it, are left for the reader to report."""
    out, pos = [], 0
    while True:
        start = line.find("(", pos)
        end = -1 if start < 0 else line.find(")", start + 1)
        if end < 0:
            out.append(line[pos:])
            return "".join(out)
        out.append(line[pos:start])
        out.append(" ")
        pos = end + 1


def parse_gcode(text: str, name: str = "<string>", *, origin: Sequence[float] = (0.0, 0.0, 0.0),
                rapid: float = 1.0, feed: Optional[float] = None, start: Optional[Sequence[float]] = None) -> Path:
    """A :class:`~clavel.motion.paths.Path` from a G-code program (see the module docs).

    ``origin``: the base-frame point (m) of the program's zero; ``rapid``: the G0 speed (m/s);
    ``feed``: the G1-G3 speed (m/s) until the program sets F; ``start``: the position before the
    first move in program coordinates and millimetres (default the program's zero).
    """
    check_text(text, name, "data")  # clavel.limits: the lines, the digits
    o = np.asarray(origin, dtype=float)
    if o.shape != (3,) or not np.isfinite(o).all():
        raise InputError(f"origin must be three finite numbers (m), got {origin!r}")
    unit = 1e-3          # G21 by default
    absolute = True
    current = np.zeros(3) if start is None else np.asarray(start, dtype=float) * unit
    f_speed = feed
    segs: list[Segment] = []
    dwell: dict[int, float] = {}
    motion = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comments(raw.split(";", 1)[0]).strip()
        if not line:
            continue
        exponent = _EXPONENT.search(line)
        if exponent:  # G-code has no exponents: P1e7 would read as P1 and an E word (ignored)
            raise InputError(f"{name}:{number}: {exponent.group()!r}: G-code numbers have no exponent; write the "
                             f"number in full (or a space before an E word)")
        words = _WORD.findall(line)
        rest = _WORD.sub("", line).strip()
        if rest:
            raise InputError(f"{name}:{number}: cannot read {rest!r}")
        values: dict[str, float] = {}
        gcodes = []
        for letter, value in words:
            L = letter.upper()
            if L == "G":
                gcodes.append(float(value))
            elif L in "MTSEN":
                continue
            elif L in values:
                raise InputError(f"{name}:{number}: {L} appears twice")
            else:
                values[L] = float(value)
        move = None
        for g in gcodes:
            if g in (0, 1, 2, 3):
                move = motion = int(g)
            elif g == 90:
                absolute = True
            elif g == 91:
                absolute = False
            elif g == 20:
                unit = 0.0254
            elif g == 21:
                unit = 1e-3
            elif g == 17:
                pass
            elif g == 4:
                pause = values.get("P", 0.0)
                if pause < 0:
                    raise InputError(f"{name}:{number}: G4 P must be >= 0 s")
                dwell[len(segs)] = dwell.get(len(segs), 0.0) + pause
                values.pop("P", None)
            else:
                raise InputError(f"{name}:{number}: G{g:g} is not supported (supported: G0 G1 G2 G3 G4 G17 G20 G21 "
                                 f"G90 G91)")
        if "F" in values:
            if not values["F"] > 0:
                raise InputError(f"{name}:{number}: F must be positive")
            f_speed = values.pop("F") * unit / 60
        axes = {k: values.pop(k) for k in "XYZ" if k in values}
        arc = {k: values.pop(k) for k in "IJKR" if k in values}
        if values:
            raise InputError(f"{name}:{number}: word {next(iter(values))} is not supported here")
        if move is None and (axes or arc):
            move = motion
        if move is None:
            if axes or arc:
                raise InputError(f"{name}:{number}: coordinates without a motion mode (G0-G3)")
            continue
        target = current.copy()
        for i, k in enumerate("XYZ"):
            if k in axes:
                target[i] = axes[k] * unit + (current[i] if not absolute else 0.0)
        if not axes and not arc:
            continue
        if np.linalg.norm(target - current) == 0 and move in (0, 1):
            continue
        speed = rapid if move == 0 else f_speed
        if speed is None:
            raise InputError(f"{name}:{number}: a G{move} move before any feed F (or pass feed=)")
        try:
            if move in (0, 1):
                if arc:
                    raise InputError(f"{name}:{number}: I, J, K or R on a straight move")
                segs.append(Line(current + o, target + o, speed))
            else:
                if abs(target[2] - current[2]) > 1e-12:
                    raise InputError(f"{name}:{number}: an arc that changes Z (a helix) is not supported")
                if "K" in arc:
                    raise InputError(f"{name}:{number}: K belongs to the XZ/YZ planes; only G17 (XY) is supported")
                normal = np.array([0.0, 0.0, 1.0 if move == 3 else -1.0])
                if "R" in arc:
                    centre = _centre_from_radius(current, target, arc["R"] * unit, move == 3, name, number)
                else:
                    if "I" not in arc and "J" not in arc:
                        raise InputError(f"{name}:{number}: an arc needs I and J (or R)")
                    centre = current + np.array([arc.get("I", 0.0), arc.get("J", 0.0), 0.0]) * unit
                segs.append(Arc.through(current + o, target + o, centre + o, normal, speed=speed))
        except InputError as e:
            message = str(e)
            raise InputError(message if message.startswith(name) else f"{name}:{number}: {message}") from None
        current = target
    if not segs:
        raise InputError(f"{name}: no motion")
    pauses = np.zeros(len(segs) + 1)
    for index, pause in dwell.items():
        pauses[index] += pause
    return Path(segs, pauses)


def _centre_from_radius(p0: NDArray[np.float64], p1: NDArray[np.float64], r: float, ccw: bool, name: str,
                        number: int) -> NDArray[np.float64]:
    chord = p1[:2] - p0[:2]
    c = float(np.linalg.norm(chord))
    if c == 0:
        raise InputError(f"{name}:{number}: an R arc needs distinct end points")
    R = abs(r)
    if c > 2 * R * (1 + 1e-9):
        raise InputError(f"{name}:{number}: R = {r * 1e3:g} mm is shorter than half the chord ({c * 500:g} mm)")
    h = math.sqrt(max(R * R - c * c / 4, 0.0))
    mid = (p0[:2] + p1[:2]) / 2
    left = np.array([-chord[1], chord[0]]) / c  # to the left of the chord
    # Counter-clockwise with R > 0 (the short arc): the centre lies to the left of the chord.
    side = 1.0 if (ccw == (r > 0)) else -1.0
    centre = mid + side * h * left
    return np.array([centre[0], centre[1], p0[2]])


def read_gcode(path: str, **kwargs: Any) -> Path:
    """:func:`parse_gcode` of a file (held to :mod:`clavel.limits`, a data file's)."""
    return parse_gcode(read_text(path, kind="data"), path, **kwargs)
