"""Tolerance analysis: what manufacturing tolerances cost in accuracy over the workspace.

The robot is commanded by its nominal model: at a target x its controller sets theta1 =
IK_nominal(x); the robot as built goes to p = FK_built(theta1). With the build errors q (the
columns of :mod:`~clavel.calibration.parameters`, each within +-t_k), to first order

    e(x) = p - x = sum_k J_k(x) q_k,   J_k = dp/dq_k at theta1 = IK(x)  (implicit differentiation)

and, per target point:

* the linearised worst case: |e| <= sum_k |J_k| t_k (|J_k| the length of the 3-vector; per axis
  sum_k |J_k,axis| t_k, which is attained);
* the RMS: sqrt(sum_k |J_k|^2 var_k), the q_k independent, each uniform on [-t_k, t_k]
  (var = t^2 / 3, the default) or normal with t_k = 3 standard deviations (var = t^2 / 9);
* the ranking: each tolerance's share of the mean square error over the points,
  mean_x |J_k|^2 var_k / mean_x sum_j |J_j|^2 var_j, and its largest contribution |J_k| t_k.

:func:`monte_carlo` checks the linearisation: it builds sampled robots and measures the errors.
A tolerance named without a leg applies to each leg independently; ``shoulder_radius`` and
``shoulder_height`` move the three legs together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

from ..errors import InputError
from ..robot import Delta
from .data import PathLike
from .parameters import SETS, ParameterSet, RobotModel, parameter_set, unit_of

DISTRIBUTIONS = ("uniform", "normal")
_VARIANCE = {"uniform": 1.0 / 3.0, "normal": 1.0 / 9.0}

ToleranceValue = Union[float, Sequence[float]]


def tolerance_columns(tolerances: Mapping[str, ToleranceValue]) -> tuple[ParameterSet, np.ndarray]:
    """The columns and their tolerances (SI) of a tolerance dict: name -> one tolerance, or one
    per component (``shoulder_offset``: 3 values x, y, z; ``axis_tilt``: alpha, beta). Names as
    in :func:`~clavel.calibration.parameters.parameter_set`; a later, more specific name
    (``leg2.forearm`` after ``forearm``) replaces the earlier value."""
    if not tolerances:
        raise InputError("no tolerances given")
    values: dict[str, float] = {}
    for name, tol in tolerances.items():
        cols = parameter_set([name]).names
        t = np.atleast_1d(np.asarray(tol, dtype=float))
        if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0):
            raise InputError(f"tolerance {name}: must be finite numbers >= 0, got {tol!r}")
        comps = sorted({c.split(".", 1)[1] if c.startswith("leg") else c for c in cols},
                       key=lambda c: [n.split(".", 1)[1] if n.startswith("leg") else n for n in cols].index(c))
        if t.size == 1:
            per = {c: float(t[0]) for c in comps}
        elif t.size == len(comps):
            per = dict(zip(comps, map(float, t)))
        else:
            raise InputError(f"tolerance {name}: give one value or {len(comps)} (one per component: "
                             f"{', '.join(comps)}), got {t.size}")
        for c in cols:
            values[c] = per[c.split(".", 1)[1] if c.startswith("leg") else c]
    names = [n for n in values if values[n] > 0]
    if not names:
        raise InputError("every tolerance is zero")
    pset = parameter_set(names)
    return pset, np.array([values[n] for n in pset.names])


@dataclass(frozen=True)
class ToleranceResult:
    """Per target point (N): ``points`` (N, 3) m; ``worst`` (N,) m, the linearised bound
    sum_k |J_k| t_k; ``worst_axis`` (N, 3) m, per axis; ``rms`` (N,) m; ``sensitivity``
    (N, 3, K) m per SI unit, the J_k. Per tolerance (K): ``names``, ``tolerances`` (SI),
    ``share`` (its share of the mean square error), ``largest`` (m, max over points of
    |J_k| t_k); ``distribution``."""

    points: np.ndarray
    worst: np.ndarray
    worst_axis: np.ndarray
    rms: np.ndarray
    sensitivity: np.ndarray
    names: tuple[str, ...]
    tolerances: np.ndarray
    share: np.ndarray
    largest: np.ndarray
    distribution: str

    def ranking(self) -> list[tuple[str, float, float]]:
        """(name, share of the mean square error, largest contribution m), largest share first."""
        order = np.argsort(-self.share)
        return [(self.names[k], float(self.share[k]), float(self.largest[k])) for k in order]

    def summary(self, top: int = 10) -> str:
        """A readable summary (mm, degrees)."""
        mm = 1e3
        lines = [f"tolerance analysis over {len(self.points)} points ({self.distribution} tolerances, "
                 f"linearised)",
                 f"  worst case |e|: max {mm * self.worst.max():.4g} mm, mean {mm * self.worst.mean():.4g} mm",
                 f"  RMS |e|:        max {mm * self.rms.max():.4g} mm, mean {mm * self.rms.mean():.4g} mm",
                 "", f"  {'tolerance':<28}{'+-':>12}  {'share of MS':>11}  {'largest':>10}"]
        for name, share, largest in self.ranking()[:top]:
            t = self.tolerances[self.names.index(name)]
            unit = unit_of(name)
            text = f"{t * mm:.4g} mm" if unit == "m" else f"{math.degrees(t):.4g} deg"
            lines.append(f"  {name:<28}{text:>12}  {100 * share:>10.1f}%  {largest * mm:>7.4g} mm")
        return "\n".join(lines) + "\n"


#: The most points :func:`tolerance_analysis` takes: 100,000 (its sensitivities hold 3 x 36
#: floats per point; a grid or a points file of more is an InputError before the work).
MAX_POINTS = 100_000
#: The most position errors :func:`monte_carlo` computes: samples x points <= 5 million (120 MB;
#: ``--monte-carlo 100000000`` asked for 498 GiB), and at most 100,000 robots.
MAX_MONTE_CARLO_ERRORS = 5_000_000
MAX_MONTE_CARLO_SAMPLES = 100_000


def _check_points(n: int) -> None:
    if n > MAX_POINTS:
        raise InputError(f"{n} points: at most {MAX_POINTS:,} (clavel.calibration.tolerance.MAX_POINTS)")


def _check(distribution: str) -> None:
    if distribution not in DISTRIBUTIONS:
        raise InputError(f"distribution must be 'uniform' or 'normal', got {distribution!r}")


def tolerance_analysis(robot: Delta, tolerances: Mapping[str, ToleranceValue], points: Optional[np.ndarray] = None,
                       *, distribution: str = "uniform", n: int = 9, condition_max: float = 5.0) -> ToleranceResult:
    """The position error over the workspace of ``robot`` (as designed) built within
    ``tolerances`` (SI units; see :func:`tolerance_columns`), at ``points`` (N, 3) m (default:
    :func:`~clavel.calibration.fit.candidate_positions`, an n^3 grid of the usable workspace
    within ``condition_max``). See the module docs for the quantities."""
    _check(distribution)
    pset, tol = tolerance_columns(tolerances)
    if points is None:
        from .fit import candidate_positions

        points = candidate_positions(robot, n=n, condition_max=condition_max)
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    _check_points(len(pts))
    theta, status = robot.ik(pts, return_status=True)
    if (status != 0).any():
        k = int(np.flatnonzero(status)[0])
        raise InputError(f"point {k + 1} ({np.round(pts[k] * 1e3, 3).tolist()} mm) is not reachable")
    model = RobotModel(robot)
    J = model.position_derivative(np.zeros(36), theta, pts) @ pset.matrix  # (N, 3, K)
    norms = np.linalg.norm(J, axis=1)  # (N, K)
    var = _VARIANCE[distribution] * tol ** 2
    ms = norms ** 2 * var
    total = ms.sum(axis=1)
    share = ms.mean(axis=0) / total.mean()
    return ToleranceResult(points=pts, worst=norms @ tol, worst_axis=np.abs(J) @ tol, rms=np.sqrt(total),
                           sensitivity=J, names=pset.names, tolerances=tol, share=share,
                           largest=(norms * tol).max(axis=0), distribution=distribution)


@dataclass(frozen=True)
class MonteCarlo:
    """The errors of ``samples`` robots built within the tolerances: ``errors`` (S, N, 3) m at
    the points; ``rms`` (N,) m, the root mean square |e| over the samples; ``max`` (N,) m."""

    errors: np.ndarray

    @property
    def rms(self) -> np.ndarray:
        rms: np.ndarray = np.sqrt((np.linalg.norm(self.errors, axis=2) ** 2).mean(axis=0))
        return rms

    @property
    def max(self) -> np.ndarray:
        largest: np.ndarray = np.linalg.norm(self.errors, axis=2).max(axis=0)
        return largest


def monte_carlo(robot: Delta, tolerances: Mapping[str, ToleranceValue], points: np.ndarray, samples: int = 200,
                *, distribution: str = "uniform", seed: int = 0) -> MonteCarlo:
    """Builds ``samples`` robots with build errors drawn within ``tolerances`` (uniform on
    [-t, t], or normal with t = 3 sigma) and returns their errors FK_built(IK(x)) - x at
    ``points`` (N, 3) m: the check of :func:`tolerance_analysis`."""
    _check(distribution)
    pset, tol = tolerance_columns(tolerances)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be an integer >= 0, got {seed!r}")  # numpy's raw ValueError before
    rng = np.random.default_rng(seed)
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    _check_points(len(pts))
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InputError(f"samples must be an integer >= 1, got {samples!r}")
    if samples > MAX_MONTE_CARLO_SAMPLES or samples * len(pts) > MAX_MONTE_CARLO_ERRORS:
        raise InputError(f"{samples:,} robots at {len(pts):,} points: at most {MAX_MONTE_CARLO_SAMPLES:,} robots and "
                         f"{MAX_MONTE_CARLO_ERRORS:,} errors in all (samples x points; "
                         f"clavel.calibration.tolerance.MAX_MONTE_CARLO_ERRORS)")
    theta = robot.ik(pts)
    model = RobotModel(robot)
    out = np.empty((samples, len(pts), 3))
    for s in range(samples):
        if distribution == "uniform":
            q = rng.uniform(-tol, tol)
        else:
            q = rng.normal(0.0, tol / 3.0)
        out[s] = model.robot(pset.matrix @ q).fk(theta) - pts
    return MonteCarlo(out)


# -- the tolerance file ---------------------------------------------------------------------------
def loads_tolerances(text: str, path: str = "<string>") -> tuple[dict[str, ToleranceValue], str]:
    """Reads a tolerance file (TOML, the layout of a robot file's per-leg sections)::

        units = { length = "mm", angle = "deg" }
        distribution = "uniform"          # or "normal" (the tolerance is 3 standard deviations)

        [tolerances]                      # every leg, each independently
        upper_arm = 0.05
        shoulder_offset = [0.1, 0.1, 0.05]
        zero_offset = 0.02

        [tolerances.legs.2]               # one leg: replaces the value above for it
        forearm = 0.2

    Returns (tolerances in SI units by column name, distribution). Raises InputError naming the
    file, the line and the key."""
    from decimal import Decimal

    from ..limits import check_text
    from ..robotfile import check_toml, key_lines
    from ..robotfile.numbers import parse_decimal

    try:  # Python >= 3.11
        import tomllib as toml
    except ModuleNotFoundError:  # pragma: no cover - Python 3.10
        import tomli as toml  # type: ignore[no-redef]
    check_text(text, path)  # the size, the lines, the digits,
    check_toml(text, path)  # and nesting and keys before the parser (docs/LIMITS.md)
    try:
        doc = toml.loads(text, parse_float=parse_decimal)
    except toml.TOMLDecodeError as e:
        raise InputError(f"{path}: TOML syntax error: {e}") from None
    try:
        lines = key_lines(text)
    except Exception:  # noqa: BLE001 - line numbers are a courtesy; the parser has accepted the text
        lines = {}

    def where(*key: str) -> str:
        line = lines.get(tuple(key))
        return f"{path}:{line}: {'.'.join(key)}" if line else f"{path}: {'.'.join(key)}"

    unknown = set(doc) - {"units", "distribution", "tolerances"}
    if unknown:
        k = sorted(unknown)[0]
        raise InputError(f"{where(k)}: unknown key; the keys are units, distribution, tolerances")
    units = doc.get("units")
    if not isinstance(units, dict) or set(units) != {"length", "angle"}:
        raise InputError(f"{where('units')}: required: units = {{ length = \"mm\", angle = \"deg\" }}")
    factors = {"length": {"mm": 1e-3, "m": 1.0}, "angle": {"deg": math.pi / 180.0, "rad": 1.0}}
    for key in ("length", "angle"):
        if units[key] not in factors[key]:
            raise InputError(f"{where('units', key)}: unknown unit {units[key]!r}; use "
                             f"{' or '.join(repr(u) for u in factors[key])}")
    distribution = doc.get("distribution", "uniform")
    if distribution not in DISTRIBUTIONS:
        raise InputError(f"{where('distribution')}: must be \"uniform\" or \"normal\", got {distribution!r}")
    table = doc.get("tolerances")
    if not isinstance(table, dict):
        raise InputError(f"{path}: no [tolerances] table")
    out: dict[str, ToleranceValue] = {}

    def take(key: str, value: Any, prefix: tuple[str, ...], name: str) -> None:  # value: a TOML value
        if name.split(".")[-1] in SETS:
            raise InputError(f"{where(*prefix, key)}: a tolerance names a parameter, not a set")
        try:
            cols = parameter_set([name]).names
        except InputError as e:
            raise InputError(f"{where(*prefix, key)}: {e}") from None
        unit = units["angle"] if unit_of(cols[0]) == "rad" else units["length"]
        f = factors["angle" if unit_of(cols[0]) == "rad" else "length"][unit]
        vals = value if isinstance(value, list) else [value]
        if not vals or not all(isinstance(v, (int, Decimal)) and not isinstance(v, bool) for v in vals):
            raise InputError(f"{where(*prefix, key)}: must be a number or an array of numbers (in {unit})")
        si = [float(Decimal(v)) * f for v in vals]  # float(Decimal): inf beyond the floats, not OverflowError
        if any(not math.isfinite(x) or x < 0 for x in si):
            raise InputError(f"{where(*prefix, key)}: tolerances are finite numbers >= 0 (in {unit})")
        out[name] = si if isinstance(value, list) else si[0]
        try:
            tolerance_columns({name: out[name]})
        except InputError as e:
            if "every tolerance is zero" not in str(e):
                raise InputError(f"{where(*prefix, key)}: {e}") from None

    for key, value in table.items():
        if key == "legs":
            if not isinstance(value, dict) or not set(value) <= {"1", "2", "3"}:
                raise InputError(f"{where('tolerances', 'legs')}: the legs are [tolerances.legs.1], .2, .3")
            continue
        take(key, value, ("tolerances",), key)
    for leg, section in table.get("legs", {}).items():
        if not isinstance(section, dict):
            raise InputError(f"{where('tolerances', 'legs', leg)}: must be a table")
        for key, value in section.items():
            if key.startswith("leg"):
                raise InputError(f"{where('tolerances', 'legs', leg, key)}: name the parameter without the leg")
            take(key, value, ("tolerances", "legs", leg), f"leg{leg}.{key}")
    if not out:
        raise InputError(f"{path}: [tolerances] is empty")
    try:
        tolerance_columns(out)
    except InputError as e:
        raise InputError(f"{path}: {e}") from None
    return out, distribution


def load_tolerances(path: PathLike) -> tuple[dict[str, ToleranceValue], str]:
    """:func:`loads_tolerances` of a file."""
    import os

    from .._files import read_text

    return loads_tolerances(read_text(path), os.fspath(path))
