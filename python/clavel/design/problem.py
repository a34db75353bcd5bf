"""The design problem file (TOML, docs/DESIGN.md): the job a robot is chosen for.

A problem names the required region (an upright cylinder or box, or a printer's bed disc and
height), the bounds the region must meet (condition number, singularity measure, the certified
envelope), the design variables with their bounds (R, r, a, b; a fixed value or a range each),
the shared leg angles and joint limits, an optional motion cycle with payload and motor limits,
the objectives, and how to search. :func:`load_problem` reads a file, :func:`loads_problem` a
text; every error is a :class:`ProblemFileError` naming the file, the line and the key.

Units: the file's ``units`` table (``length`` "mm" or "m", ``angle`` "deg" or "rad"; default mm
and deg); :class:`Problem` holds SI values (metres, radians, kilograms, seconds).
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .._files import read_text
from ..errors import ClavelError
from ..robot import DEFAULT_LEG_ANGLES
from ..robotfile.scan import key_lines

__all__ = ["ProblemFileError", "Region", "Variable", "Motion", "Search", "Problem", "load_problem",
           "loads_problem", "parse_path_file", "VARIABLES", "OBJECTIVES", "SHAPES", "METHODS", "PATH_KINDS",
           "PRECISIONS"]

F64 = NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

#: The design variables, in the order of a design vector: R, r, a, b.
VARIABLES = ("base_radius", "platform_radius", "upper_arm", "forearm")
#: The objectives a problem can name, with their sense: "max" is better larger.
OBJECTIVES: dict[str, str] = {
    "gci": "max",              # Gosselin-Angeles conditioning index over the required region
    "worst_condition": "min",  # the largest condition number over the required region
    "measure_min": "max",      # the smallest singularity measure over the required region
    "size": "min",             # a + b, m
    "footprint": "min",        # R + a: the radius of the circle the arms sweep at the base, m
    "usable_volume": "max",    # certified usable volume, m^3 (design by design: clavel.design.cycle)
    "peak_torque": "min",      # peak arm torque over the motion cycle, N m (design by design)
    "rms_torque": "min",       # RMS arm torque over the motion cycle, N m (design by design)
    "cycle_time": "min",       # the cycle's time, s (design by design; time-optimal under the motor torque)
}
#: Objectives the screening kernel computes for every design (the others: design by design, for the
#: designs that pass the screening, by the optimisers; clavel.design.cycle).
SCREEN_OBJECTIVES = ("gci", "worst_condition", "measure_min", "size", "footprint")
SHAPES = ("cylinder", "box", "bed")
METHODS = ("sweep", "nsga2", "cmaes")

#: The arithmetic of the screening kernel: "double" (the default) or "single" (twice the lanes
#: per instruction; the points rounding could decide redone in double; docs/DESIGN.md).
PRECISIONS = ("double", "single")

_TOP = ("name", "units", "region", "requirements", "variables", "limits", "motion", "objectives", "search")


class ProblemFileError(ClavelError):
    """A design problem file that cannot be read. The message reads ``path:line: key: what is
    wrong``; attributes ``path``, ``line`` (1-based) and ``field`` (the dotted key, or None)."""

    def __init__(self, detail: str, path: str, line: int, field: Optional[str]):
        super().__init__(f"{path}:{line}: {field}: {detail}" if field else f"{path}:{line}: {detail}")
        self.detail, self.path, self.line, self.field = detail, path, line, field


@dataclass(frozen=True)
class Region:
    """The required region, base frame (z up, the base plane z = 0), metres.

    ``shape`` "cylinder" (``radius`` about the z axis) or "box" (``half_widths`` (hx, hy) about
    the z axis), from ``z_min`` to ``z_max``. A printer's "bed" is a cylinder standing on the
    bed (``z_min`` the bed's z)."""

    shape: str
    z_min: float
    z_max: float
    radius: float = 0.0
    half_widths: tuple[float, float] = (0.0, 0.0)

    @property
    def volume(self) -> float:
        """m^3."""
        h = self.z_max - self.z_min
        if self.shape == "box":
            return 4.0 * self.half_widths[0] * self.half_widths[1] * h
        return math.pi * self.radius ** 2 * h

    def grown(self, margin: float) -> "Region":
        """The region grown by ``margin`` (m) on every side."""
        return Region(self.shape, self.z_min - margin, self.z_max + margin, self.radius + margin if self.radius else 0.0,
                      (self.half_widths[0] + margin, self.half_widths[1] + margin) if self.shape == "box"
                      else self.half_widths)

    def contains(self, p: F64, margin: float = 0.0) -> NDArray[np.bool_]:
        """Whether points ``p`` (..., 3) lie in the region grown by ``margin`` (m)."""
        p = np.asarray(p, dtype=float)
        inz = (p[..., 2] >= self.z_min - margin) & (p[..., 2] <= self.z_max + margin)
        if self.shape == "box":
            inside: NDArray[np.bool_] = inz & (np.abs(p[..., 0]) <= self.half_widths[0] + margin) \
                & (np.abs(p[..., 1]) <= self.half_widths[1] + margin)
            return inside
        inside = inz & (np.hypot(p[..., 0], p[..., 1]) <= self.radius + margin)
        return inside


@dataclass(frozen=True)
class Variable:
    """A design variable: ``lo`` = ``hi`` for a fixed value (m)."""

    name: str
    lo: float
    hi: float

    @property
    def fixed(self) -> bool:
        return self.lo == self.hi


@dataclass(frozen=True)
class Motion:
    """The motion cycle: the pick-and-place cycle (``height`` up, ``width`` across, ``height``
    down and back; 25 / 305 / 25 mm by default) centred at the required region's centre, at
    ``rate`` cycles per minute (a pick and a place each), with ``payload`` (kg) on the platform
    of mass ``platform_mass`` (kg); arms of linear density ``arm_density`` (kg/m, upper arm
    and forearm pair alike) and drives of ``gear_ratio``; limits ``motor_peak_torque`` and
    ``motor_rms_torque`` (N m at the motor, None: no limit). The jerk-limited law's bounds:
    ``speed`` (m/s), ``acceleration`` (m/s^2), ``jerk`` (m/s^3).

    ``path``: a path file in place of the pick-and-place cycle (the file's name as the problem
    file gives it, resolved from the problem file's directory): CSV waypoints (``.csv``, the
    base frame's coordinates) or G-code (``.gcode``, ``.gco``, ``.g``, ``.nc``, ``.ngc``, whose
    (0, 0, 0) is the required region's bottom centre), the formats of
    :mod:`clavel.motion.sources`; its text is ``path_text``, read and checked when the problem
    is loaded (a worker of a remote cluster needs no copy of the file)."""

    payload: float = 0.0
    rate: Optional[float] = None
    height: float = 0.025
    width: float = 0.305
    platform_mass: float = 0.5
    arm_density: float = 1.0
    gear_ratio: float = 1.0
    motor_peak_torque: Optional[float] = None
    motor_rms_torque: Optional[float] = None
    speed: float = 2.0
    acceleration: float = 30.0
    jerk: float = 1500.0
    path: Optional[str] = None
    path_text: Optional[str] = field(default=None, repr=False)


#: The path files a [motion] table's ``path`` may name, by their ending: "waypoints" (CSV) or
#: "gcode".
PATH_KINDS = {".csv": "waypoints", ".gcode": "gcode", ".gco": "gcode", ".g": "gcode", ".nc": "gcode",
              ".ngc": "gcode"}


def _path_kind(name: str) -> Optional[str]:
    """The kind of the path file ``name`` by its ending (:data:`PATH_KINDS`), or None."""
    return PATH_KINDS.get(os.path.splitext(name)[1].lower())


def parse_path_file(name: str, text: str, region: Region) -> Any:
    """The :class:`clavel.motion.Path` (base frame, m) of the text of the path file ``name``
    (see :class:`Motion`), by its ending: CSV waypoints, or G-code whose (0, 0, 0) is the
    region's bottom centre. An :class:`~clavel.errors.InputError` names the file's line."""
    from ..motion.sources import parse_gcode, parse_waypoints
    if _path_kind(name) == "gcode":
        return parse_gcode(text, name, origin=(0.0, 0.0, float(region.z_min)))
    return parse_waypoints(text, name)


@dataclass(frozen=True)
class Search:
    """How to search: ``method`` "sweep" (a scrambled Sobol sequence of ``designs`` points over
    the bounds), "nsga2" (pymoo's NSGA-II, ``population`` x ``generations``) or "cmaes" (cma's
    CMA-ES on the first objective, ``designs`` evaluations at most); ``seed``;
    ``screen_points`` points of the region per design at screening; ``promote`` the best
    designs taken to the fine stage (``fine_points`` points) and the certified check
    (``slabs`` x ``sectors`` envelope); ``designs_per_task`` designs per Dask task;
    ``screen_precision`` the screening kernel's arithmetic (:data:`PRECISIONS`; the fine stage is
    always in double)."""

    method: str = "sweep"
    designs: int = 4096
    population: int = 64
    generations: int = 40
    seed: int = 0
    screen_points: int = 1000
    fine_points: int = 100_000
    promote: int = 8
    slabs: int = 24
    sectors: int = 24
    designs_per_task: int = 32768
    screen_precision: str = "double"


@dataclass(frozen=True)
class Problem:
    """A design problem (SI units). ``variables``: R, r, a, b in :data:`VARIABLES` order.
    ``condition_max``: the bound on the condition number of J = J_theta^-1 J_p over the region;
    ``measure_min``: the singularity margin (the singularity measure at least this over the
    region); ``certified``: the region must lie in the certified envelope (checked for promoted
    designs); ``footprint_max``: R + a at most this (m, None: no bound); ``leg_angles`` (rad);
    ``actuator`` (lo, hi) of theta1 (rad) or None, ``elbow_cone``, ``platform_cone`` (rad) or
    None; ``objectives``: names of :data:`OBJECTIVES`."""

    name: str
    region: Region
    variables: tuple[Variable, Variable, Variable, Variable]
    objectives: tuple[str, ...]
    condition_max: float = 5.0
    measure_min: float = 0.05
    certified: bool = True
    footprint_max: Optional[float] = None
    margin: float = 0.005
    leg_angles: tuple[float, float, float] = DEFAULT_LEG_ANGLES
    actuator: Optional[tuple[float, float]] = None
    elbow_cone: Optional[float] = None
    platform_cone: Optional[float] = None
    motion: Optional[Motion] = None
    search: Search = field(default_factory=Search)
    units: tuple[str, str] = ("mm", "deg")

    @property
    def lower(self) -> F64:
        """(4,) the variables' lower bounds, m."""
        return np.array([v.lo for v in self.variables])

    @property
    def upper(self) -> F64:
        """(4,) the variables' upper bounds, m."""
        return np.array([v.hi for v in self.variables])

    @property
    def free(self) -> NDArray[np.intp]:
        """The indices of the variables that are not fixed."""
        return np.flatnonzero(self.upper > self.lower)

    def senses(self) -> tuple[str, ...]:
        """"max" or "min" per objective."""
        return tuple(OBJECTIVES[o] for o in self.objectives)


# -- reading ---------------------------------------------------------------------------------------

_LENGTH = {"mm": 1e-3, "m": 1.0}
_ANGLE = {"deg": math.pi / 180.0, "rad": 1.0}


class _Reader:
    def __init__(self, text: str, path: str):
        self.text, self.path = text, path
        self._lines: dict[tuple[str, ...], int] | None = None
        self.length, self.angle = 1e-3, math.pi / 180.0

    def line_of(self, *keys: str) -> int:
        if self._lines is None:
            self._lines = key_lines(self.text)
        k = tuple(keys)
        while k:
            if k in self._lines:
                return self._lines[k]
            k = k[:-1]
        return 1

    def fail(self, detail: str, *keys: str) -> ProblemFileError:
        return ProblemFileError(detail, self.path, self.line_of(*keys), ".".join(keys) if keys else None)

    def table(self, doc: Mapping[str, Any], key: str, known: Sequence[str], required: bool = False) -> dict[str, Any]:
        if key not in doc:
            if required:
                raise ProblemFileError(f"missing table [{key}]", self.path, 1, key)
            return {}
        t = doc[key]
        if not isinstance(t, dict):
            raise self.fail(f"must be a table, got {type(t).__name__}", key)
        for k in t:
            if k not in known:
                raise self.fail(f"unknown key; the keys of [{key}] are {', '.join(known)}", key, k)
        return t

    def number(self, value: Any, *keys: str, positive: bool = False, minimum: Optional[float] = None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(f"must be a number, got {value!r}", *keys)
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(f"must be finite, got {value!r}", *keys)
        if positive and not x > 0:
            raise self.fail(f"must be > 0, got {value!r}", *keys)
        if minimum is not None and x < minimum:
            raise self.fail(f"must be >= {minimum:g}, got {value!r}", *keys)
        return x

    def integer(self, value: Any, *keys: str, minimum: int = 1) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise self.fail(f"must be an integer >= {minimum}, got {value!r}", *keys)
        return int(value)

    def choice(self, value: Any, choices: Sequence[str], *keys: str) -> str:
        if not isinstance(value, str) or value not in choices:
            raise self.fail(f"must be one of {', '.join(repr(c) for c in choices)}, got {value!r}", *keys)
        return value

    def length_of(self, value: Any, *keys: str, positive: bool = False) -> float:
        return self.number(value, *keys, positive=positive) * self.length

    def pair(self, value: Any, *keys: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(f"must be two numbers [lo, hi], got {value!r}", *keys)
        lo, hi = (self.number(v, *keys) for v in value)
        if not lo <= hi:
            raise self.fail(f"the lower bound {value[0]!r} is above the upper bound {value[1]!r}", *keys)
        return lo, hi


def loads_problem(text: str, path: str = "<string>") -> Problem:
    """The :class:`Problem` of a TOML text (docs/DESIGN.md); ``path`` names it in errors. The text
    is held to :mod:`clavel.limits` (its size, lines, digits, key depth and count) before it is
    parsed, as every reader's is."""
    from ..limits import check_text
    from ..robotfile import check_toml

    def limit_error(detail: str, name: str, line: int | None) -> ProblemFileError:
        return ProblemFileError(detail, name, line or 1, None)

    check_text(text, path, error=limit_error)
    check_toml(text, path, limit_error)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        import re
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        line = int(m.group(1)) if m else 1
        raise ProblemFileError(f"not valid TOML: {str(e).split(' (at line')[0]}", path, line, None) from None
    rd = _Reader(text, path)
    for k in doc:
        if k not in _TOP:
            raise rd.fail(f"unknown key; a problem file has {', '.join(_TOP)}", k)
    name = doc.get("name", "design")
    if not isinstance(name, str) or not name:
        raise rd.fail(f"must be a non-empty string, got {name!r}", "name")
    units = rd.table(doc, "units", ("length", "angle"))
    lu = rd.choice(units.get("length", "mm"), tuple(_LENGTH), "units", "length")
    au = rd.choice(units.get("angle", "deg"), tuple(_ANGLE), "units", "angle")
    rd.length, rd.angle = _LENGTH[lu], _ANGLE[au]

    # The region.
    reg = rd.table(doc, "region", ("shape", "radius", "size", "height", "z_top", "z_bed"), required=True)
    if "shape" not in reg:
        raise rd.fail(f"missing; one of {', '.join(SHAPES)}", "region")
    shape = rd.choice(reg["shape"], SHAPES, "region", "shape")

    def need(key: str) -> Any:
        if key not in reg:
            raise rd.fail(f"missing: a {shape} region needs {key}", "region")
        return reg[key]

    height = rd.length_of(need("height"), "region", "height", positive=True)
    if shape == "bed":
        z_min = rd.length_of(need("z_bed"), "region", "z_bed")
        z_max = z_min + height
        for bad in ("z_top", "size"):
            if bad in reg:
                raise rd.fail("not a key of a bed region (it has radius, height, z_bed)", "region", bad)
    else:
        z_max = rd.length_of(need("z_top"), "region", "z_top")
        z_min = z_max - height
        if "z_bed" in reg:
            raise rd.fail(f"not a key of a {shape} region (z_top names its top)", "region", "z_bed")
    if z_max >= 0:
        raise rd.fail("the region must lie below the base plane (z < 0, z up)",
                      "region", "z_bed" if shape == "bed" else "z_top")
    if shape == "box":
        size = need("size")
        if not isinstance(size, list) or len(size) != 2:
            raise rd.fail(f"must be two lengths [x, y], got {size!r}", "region", "size")
        sx, sy = (rd.length_of(v, "region", "size", positive=True) for v in size)
        if "radius" in reg:
            raise rd.fail("not a key of a box region (size gives its sides)", "region", "radius")
        region = Region("box", z_min, z_max, half_widths=(sx / 2, sy / 2))
    else:
        radius = rd.length_of(need("radius"), "region", "radius", positive=True)
        if "size" in reg:
            raise rd.fail(f"not a key of a {shape} region (radius gives it)", "region", "size")
        region = Region("cylinder", z_min, z_max, radius=radius)

    # Requirements.
    req = rd.table(doc, "requirements", ("condition_max", "measure_min", "certified", "footprint_max", "margin"))
    cmax = rd.number(req.get("condition_max", 5.0), "requirements", "condition_max")
    if not cmax > 1:
        raise rd.fail(f"must be > 1 (a condition number is at least 1), got {cmax:g}", "requirements", "condition_max")
    mmin = rd.number(req.get("measure_min", 0.05), "requirements", "measure_min")
    if not 0 < mmin < 1:
        raise rd.fail(f"must be in (0, 1), got {mmin:g}", "requirements", "measure_min")
    certified = req.get("certified", True)
    if not isinstance(certified, bool):
        raise rd.fail(f"must be true or false, got {certified!r}", "requirements", "certified")
    margin = 0.005 if "margin" not in req else rd.number(req["margin"], "requirements", "margin", minimum=0.0) * rd.length
    fmax = (None if "footprint_max" not in req
            else rd.length_of(req["footprint_max"], "requirements", "footprint_max", positive=True))

    # Variables.
    var = rd.table(doc, "variables", VARIABLES + ("leg_angles",), required=True)
    variables = []
    for v in VARIABLES:
        if v not in var:
            raise rd.fail(f"missing {v}: a length or a range [lo, hi]", "variables")
        raw = var[v]
        if isinstance(raw, list):
            lo, hi = rd.pair(raw, "variables", v)
        else:
            lo = hi = rd.number(raw, "variables", v)
        if not lo > 0:
            raise rd.fail(f"must be > 0, got {raw!r}", "variables", v)
        variables.append(Variable(v, lo * rd.length, hi * rd.length))
    if variables[1].lo >= variables[0].hi:
        raise rd.fail("r >= R everywhere in the bounds: every design would be architecturally singular (r = R) "
                      "or inverted", "variables", "platform_radius")
    leg_angles: tuple[float, ...] = DEFAULT_LEG_ANGLES
    if "leg_angles" in var:
        legs = var["leg_angles"]
        if not isinstance(legs, list) or len(legs) != 3:
            raise rd.fail(f"must be three angles, got {legs!r}", "variables", "leg_angles")
        leg_angles = tuple(rd.number(x, "variables", "leg_angles") * rd.angle for x in legs)

    # Joint limits.
    lim = rd.table(doc, "limits", ("actuator", "elbow_cone", "platform_cone"))
    actuator = None
    if "actuator" in lim:
        lo, hi = rd.pair(lim["actuator"], "limits", "actuator")
        if not lo < hi:
            raise rd.fail("the range is empty", "limits", "actuator")
        actuator = (lo * rd.angle, hi * rd.angle)
    cones: list[Optional[float]] = []
    for key in ("elbow_cone", "platform_cone"):
        if key in lim:
            c = rd.number(lim[key], "limits", key, positive=True) * rd.angle
            if c > math.pi:
                raise rd.fail("must be at most 180 degrees (pi)", "limits", key)
            cones.append(c)
        else:
            cones.append(None)

    # Motion.
    motion = None
    if "motion" in doc:
        mt = rd.table(doc, "motion", ("payload", "rate", "height", "width", "platform_mass", "arm_density", "gear_ratio",
                                      "motor_peak_torque", "motor_rms_torque", "speed", "acceleration", "jerk",
                                      "path"))
        kw: dict[str, Any] = {}
        for key in ("payload", "platform_mass"):
            if key in mt:
                kw[key] = rd.number(mt[key], "motion", key, minimum=0.0)
        for key in ("height", "width"):
            if key in mt:
                kw[key] = rd.length_of(mt[key], "motion", key, positive=True)
        for key in ("rate", "arm_density", "gear_ratio", "motor_peak_torque", "motor_rms_torque", "speed",
                    "acceleration", "jerk"):
            if key in mt:
                kw[key] = rd.number(mt[key], "motion", key, positive=True)
        if "path" in mt:
            kw.update(_read_path(rd, mt, region))
        motion = Motion(**kw)

    # Objectives.
    ob = rd.table(doc, "objectives", ("list",), required=True)
    names = ob.get("list")
    if not isinstance(names, list) or not names:
        raise rd.fail(f"must be a non-empty list of objectives ({', '.join(OBJECTIVES)})", "objectives", "list")
    for o in names:
        if not isinstance(o, str) or o not in OBJECTIVES:
            raise rd.fail(f"unknown objective {o!r}; the objectives are {', '.join(OBJECTIVES)}", "objectives", "list")
        if o in ("peak_torque", "rms_torque", "cycle_time") and motion is None:
            raise rd.fail(f"{o} needs a [motion] table", "objectives", "list")
    if len(set(names)) != len(names):
        raise rd.fail("an objective is named twice", "objectives", "list")

    # Search.
    se = rd.table(doc, "search", ("method", "designs", "population", "generations", "seed", "screen_points",
                                  "fine_points", "promote", "slabs", "sectors", "designs_per_task",
                                  "screen_precision"))
    skw: dict[str, Any] = {}
    if "method" in se:
        skw["method"] = rd.choice(se["method"], METHODS, "search", "method")
    if "screen_precision" in se:
        skw["screen_precision"] = rd.choice(se["screen_precision"], PRECISIONS, "search", "screen_precision")
    for key in ("designs", "population", "generations", "screen_points", "fine_points", "promote", "slabs",
                "designs_per_task"):
        if key in se:
            skw[key] = rd.integer(se[key], "search", key, minimum=1 if key != "population" else 4)
    if "seed" in se:
        skw["seed"] = rd.integer(se["seed"], "search", "seed", minimum=0)
    if "sectors" in se:
        skw["sectors"] = rd.integer(se["sectors"], "search", "sectors", minimum=4)
        if skw["sectors"] % 4:
            raise rd.fail("must be a multiple of 4", "search", "sectors")
    search = Search(**skw)
    if search.method == "cmaes" and len(names) != 1:
        raise rd.fail("cmaes optimises one objective; name one, or use nsga2", "search", "method")
    if search.method == "sweep":
        slow = [o for o in names if o not in SCREEN_OBJECTIVES]
        if slow:
            raise rd.fail(f"{', '.join(slow)} are computed design by design (NSGA-II and CMA-ES compute them for "
                          f"the designs that pass the screening); a sweep ranks by {', '.join(SCREEN_OBJECTIVES)}",
                          "objectives", "list")
    return Problem(name=name, region=region, variables=(variables[0], variables[1], variables[2], variables[3]),
                   objectives=tuple(names), condition_max=cmax, measure_min=mmin, certified=certified,
                   footprint_max=fmax, margin=margin, leg_angles=(leg_angles[0], leg_angles[1], leg_angles[2]), actuator=actuator,
                   elbow_cone=cones[0], platform_cone=cones[1], motion=motion, search=search, units=(lu, au))


def _read_path(rd: _Reader, mt: Mapping[str, Any], region: Region) -> dict[str, Any]:
    """The [motion] table's ``path`` and its text (see :class:`Motion`), parsed once here so
    that a bad file is reported with the problem file's line."""
    from ..errors import InputError
    name = mt["path"]
    if not isinstance(name, str) or not name.strip():
        raise rd.fail(f"must be the name of a path file, got {name!r}", "motion", "path")
    for key in ("height", "width"):
        if key in mt:
            raise rd.fail(f"the path file replaces the pick-and-place cycle: {key} does not apply", "motion", key)
    if _path_kind(name) is None:
        raise rd.fail(f"{name!r} is neither CSV waypoints ({', '.join(k for k, v in PATH_KINDS.items() if v == 'waypoints')}) "
                      f"nor G-code ({', '.join(k for k, v in PATH_KINDS.items() if v == 'gcode')}) by its ending",
                      "motion", "path")
    base = os.path.dirname(rd.path) if rd.path not in ("<string>", "-", "<stdin>") else ""
    full = os.path.normpath(os.path.join(base, os.path.expanduser(name)))
    try:
        text = read_text(full, kind="data")
        parse_path_file(full, text, region)
    except OSError as e:
        raise rd.fail(f"cannot read the path file {full}: {e.strerror or e}", "motion", "path") from None
    except InputError as e:
        raise rd.fail(f"the path file: {e}", "motion", "path") from None
    return {"path": full, "path_text": text}


def load_problem(path: PathLike) -> Problem:
    """The :class:`Problem` of the file at ``path`` (:func:`loads_problem`)."""
    name = os.fspath(path)
    text = read_text(path, lambda detail, n, line: ProblemFileError(detail, n, line or 1, None))
    return loads_problem(text, name)
