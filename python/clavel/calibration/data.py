"""Measurements: the three data kinds, as arrays (SI units) and from CSV files with units in the
header (docs/CALIBRATION.md, "Data").

* :class:`Positions` (kind ``"positions"``): the platform's tool point measured (laser tracker,
  camera, CMM) at recorded actuator angles; in the robot's base frame (``frame="robot"``) or in
  a frame of the instrument's that the fit estimates too (``frame="unknown"``). CSV columns
  ``theta1_1_deg,theta1_2_deg,theta1_3_deg,x_mm,y_mm,z_mm``.
* :class:`Probes` (kind ``"probe"``): a bed probe's triggers: the commanded position x, y, z at
  which the probe touched a plane of unknown height and tilt. CSV ``x_mm,y_mm,z_mm``.
* :class:`Distances` (kind ``"distances"``): the distance measured between two commanded
  positions (a printed test object, a gauge block). CSV
  ``x1_mm,y1_mm,z1_mm,x2_mm,y2_mm,z2_mm,distance_mm``.

Commanded positions are in the base frame of the robot that commanded them (by its inverse
kinematics, knee out). Each column's unit is the suffix of its name: ``_mm`` or ``_m`` for
lengths, ``_deg`` or ``_rad`` for angles. A file that does not read raises
:class:`~clavel.errors.InputError` naming the file and the line.
"""

from __future__ import annotations

import csv
import math
import os
import re
from dataclasses import dataclass, field
from typing import Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from .._files import read_text
from ..errors import InputError

PathLike = Union[str, "os.PathLike[str]"]

#: The columns of each kind, without their unit suffix, and the kind of unit of each.
COLUMNS: dict[str, tuple[tuple[str, str], ...]] = {
    "positions": (("theta1_1", "angle"), ("theta1_2", "angle"), ("theta1_3", "angle"),
                  ("x", "length"), ("y", "length"), ("z", "length")),
    "probe": (("x", "length"), ("y", "length"), ("z", "length")),
    "distances": (("x1", "length"), ("y1", "length"), ("z1", "length"), ("x2", "length"), ("y2", "length"),
                  ("z2", "length"), ("distance", "length")),
}
KINDS: tuple[str, ...] = tuple(COLUMNS)
_UNITS = {"length": {"mm": 1e-3, "m": 1.0}, "angle": {"deg": math.pi / 180.0, "rad": 1.0}}
FRAMES = ("robot", "unknown")
# An ASCII decimal number (as the command line reads them): no "1_0", no other scripts' digits.
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)


def _array(values: npt.ArrayLike, name: str, width: int) -> np.ndarray:
    try:
        a = np.array(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an array of numbers of shape (N, {width})") from None
    if width == 1:
        if a.ndim != 1:
            raise InputError(f"{name} must have shape (N,), got {a.shape}")
    elif a.ndim != 2 or a.shape[1] != width:
        raise InputError(f"{name} must have shape (N, {width}), got {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise InputError(f"{name}{list(idx)} is {a[idx]}: measurements must be finite")
    return a


def _rows(rows: Optional[Sequence[str]], n: int, source: str) -> tuple[str, ...]:
    if rows is not None:
        if len(rows) != n:
            raise InputError(f"rows: {len(rows)} labels for {n} points")
        return tuple(rows)
    return tuple(f"{source}point {k + 1}" for k in range(n))


@dataclass(frozen=True)
class Positions:
    """Measured tool-point positions at recorded actuator angles.

    ``theta1``: (N, 3) rad, the recorded angles (the encoders' readings: an encoder zeroed off by
    delta_i reads theta1 - delta_i). ``p``: (N, 3) m, the measured positions. ``frame``:
    ``"robot"`` (measured in the robot's base frame) or ``"unknown"`` (an instrument frame, which
    the fit estimates: x_measured = R p + t). ``rows``: a label per point for messages (default
    "point k"; the CSV reader gives "file:line").
    """

    theta1: np.ndarray
    p: np.ndarray
    frame: str = "robot"
    rows: tuple[str, ...] = field(default=(), compare=False)
    kind = "positions"

    def __post_init__(self) -> None:
        t = _array(self.theta1, "theta1", 3)
        p = _array(self.p, "p", 3)
        if t.shape != p.shape:
            raise InputError(f"theta1 and p must have the same number of points, got {t.shape[0]} and {p.shape[0]}")
        if self.frame not in FRAMES:
            raise InputError(f"frame must be 'robot' or 'unknown', got {self.frame!r}")
        object.__setattr__(self, "theta1", t)
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "rows", _rows(self.rows or None, len(t), ""))

    def __len__(self) -> int:
        return len(self.p)

    @property
    def residuals_per_point(self) -> int:
        """Residuals each point gives: 3 (x, y, z)."""
        return 3


@dataclass(frozen=True)
class Probes:
    """Bed-probe triggers: ``points`` (N, 3) m, the commanded x, y and the commanded z at which the
    probe touched the bed, a plane of unknown height and tilt. ``rows`` as for :class:`Positions`."""

    points: np.ndarray
    rows: tuple[str, ...] = field(default=(), compare=False)
    kind = "probe"

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", _array(self.points, "points", 3))
        object.__setattr__(self, "rows", _rows(self.rows or None, len(self.points), ""))

    def __len__(self) -> int:
        return len(self.points)

    @property
    def residuals_per_point(self) -> int:
        return 1


@dataclass(frozen=True)
class Distances:
    """Measured distances between pairs of commanded positions: ``first``, ``second`` (N, 3) m and
    ``distance`` (N,) m. ``rows`` as for :class:`Positions`."""

    first: np.ndarray
    second: np.ndarray
    distance: np.ndarray
    rows: tuple[str, ...] = field(default=(), compare=False)
    kind = "distances"

    def __post_init__(self) -> None:
        a, b = _array(self.first, "first", 3), _array(self.second, "second", 3)
        d = _array(self.distance, "distance", 1)
        if not (len(a) == len(b) == len(d)):
            raise InputError(f"first, second and distance must have the same length, got {len(a)}, {len(b)}, {len(d)}")
        if (d <= 0).any():
            k = int(np.flatnonzero(d <= 0)[0])
            raise InputError(f"distance[{k}] is {d[k]!r}: a measured distance must be positive")
        object.__setattr__(self, "first", a)
        object.__setattr__(self, "second", b)
        object.__setattr__(self, "distance", d)
        object.__setattr__(self, "rows", _rows(self.rows or None, len(d), ""))

    def __len__(self) -> int:
        return len(self.distance)

    @property
    def residuals_per_point(self) -> int:
        return 1


Data = Union[Positions, Probes, Distances]


def _header(cells: list[str], kind: str, where: str) -> list[float]:
    """The SI factor of each column of a header, checked against the kind's columns."""
    expected = COLUMNS[kind]
    example = ",".join(f"{n}_{'deg' if u == 'angle' else 'mm'}" for n, u in expected)
    if len(cells) != len(expected):
        raise InputError(f"{where}: the header has {len(cells)} columns; {kind} data have {len(expected)}: {example}")
    factors = []
    for cell, (name, unit_kind) in zip(cells, expected):
        base, _, unit = cell.strip().rpartition("_")
        if base != name:
            raise InputError(f"{where}: column {cell.strip()!r} should be {name}_<unit>; {kind} data have the "
                             f"columns {example}")
        if unit not in _UNITS[unit_kind]:
            allowed = " or ".join(f"_{u}" for u in _UNITS[unit_kind])
            raise InputError(f"{where}: column {cell.strip()!r}: unknown unit {unit!r}; an {unit_kind} is {allowed}")
        factors.append(_UNITS[unit_kind][unit])
    return factors


def read_csv(path: PathLike, kind: str, frame: str = "robot") -> Data:
    """Reads measurements of ``kind`` (``"positions"``, ``"probe"``, ``"distances"``) from a CSV
    file whose first line (after ``#`` comments and blank lines) is the header naming each column
    with its unit (module docs). ``frame``: for positions, ``"robot"`` or ``"unknown"``.
    Returns :class:`Positions`, :class:`Probes` or :class:`Distances` in SI units, each point
    labelled with its file and line. Raises InputError (file:line: what is wrong)."""
    if kind not in COLUMNS:
        raise InputError(f"unknown data kind {kind!r}: use {', '.join(KINDS)}")
    name = os.fspath(path)
    text = read_text(path, kind="data")  # held to clavel.limits: the size before it is read, the lines
    factors: list[float] | None = None
    values, rows = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        where = f"{name}:{number}"
        try:
            cells = [c.strip() for c in next(csv.reader([s]))]
        except csv.Error as e:
            raise InputError(f"{where}: malformed CSV: {e}") from None
        if factors is None:
            if any(_NUMBER.fullmatch(c) for c in cells):
                raise InputError(f"{where}: the first line must be a header with units, e.g. "
                                 + ",".join(f"{n}_{'deg' if u == 'angle' else 'mm'}" for n, u in COLUMNS[kind]))
            factors = _header(cells, kind, where)
            continue
        if len(cells) != len(factors):
            raise InputError(f"{where}: expected {len(factors)} values, got {len(cells)}")
        row = []
        for cell, (col, _), factor in zip(cells, COLUMNS[kind], factors):
            if not _NUMBER.fullmatch(cell):
                raise InputError(f"{where}: {col}: {cell!r} is not a finite number")
            value = float(cell) * factor
            if not math.isfinite(value):  # 1e999: a finite text beyond the floats
                raise InputError(f"{where}: {col}: {cell!r} is not a finite number (beyond the floats)")
            row.append(value)
        if kind == "distances" and not row[6] > 0:
            raise InputError(f"{where}: distance: {cells[6]!r}: a measured distance must be positive")
        values.append(row)
        rows.append(where)
    if factors is None:
        raise InputError(f"{name}: empty: no header and no points")
    if not values:
        raise InputError(f"{name}: no points after the header")
    a = np.array(values)
    if kind == "positions":
        return Positions(a[:, :3], a[:, 3:], frame=frame, rows=tuple(rows))
    if kind == "probe":
        return Probes(a, rows=tuple(rows))
    return Distances(a[:, :3], a[:, 3:6], a[:, 6], rows=tuple(rows))


def write_csv(data: Data, path: PathLike) -> None:
    """Writes ``data`` as the CSV that :func:`read_csv` reads (mm and degrees)."""
    kind = data.kind
    header = [f"{n}_{'deg' if u == 'angle' else 'mm'}" for n, u in COLUMNS[kind]]
    if isinstance(data, Positions):
        a = np.concatenate([np.degrees(data.theta1), 1e3 * data.p], axis=1)
    elif isinstance(data, Probes):
        a = 1e3 * data.points
    else:
        a = np.concatenate([1e3 * data.first, 1e3 * data.second, 1e3 * data.distance[:, None]], axis=1)
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for row in a:
            w.writerow([repr(float(x)) for x in row])
