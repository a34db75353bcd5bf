"""The ``[dynamics]`` table of a robot file: the inertial parameters of the simplified dynamic model
(docs/DYNAMICS.md), read and written.

:class:`DynamicParams` holds, in SI units, what the classic simplified model of the rotary Delta
needs: per leg the upper arm (mass, centre of mass, inertia about the actuator axis), an elbow
point mass, the forearm pair's mass and the share of it lumped at the elbow; the platform and the
payload; the motor rotor, the gearbox and its ratio; and the gravity vector.

A dynamics file is a TOML table ``[dynamics]`` with its own units::

    [dynamics]
    units = { length = "mm", mass = "kg" }   # inertias are in mass x length^2 (here kg mm^2)
    upper_arm_mass = 0.9                     # one value for every leg, or three (one per leg)
    upper_arm_com = 160.0                    # distance from the shoulder along the arm
    upper_arm_inertia = 32000.0              # about the actuator axis (through the shoulder)
    elbow_mass = 0.05
    forearm_mass = 0.35                      # the pair of rods of one leg
    forearm_split = 0.5                      # share of the forearm mass lumped at the elbow
    platform_mass = 0.6
    payload_mass = 1.0
    motor_inertia = 1500.0                   # rotor, motor side
    gearbox_inertia = 300.0                  # gearbox, motor side
    gear_ratio = 25.0                        # motor turns per arm turn
    gravity = [0.0, 0.0, -9.80665]           # m/s^2, base frame (always SI)

The same table may stand in a robot file beside ``[geometry]``: the robot file reader
(:func:`clavel.robotfile.loads_robot_file`) reads it as the robot's ``dynamics``, with
:func:`loads_dynamics`. :mod:`clavel.motion.params` reads and writes dynamics files and the
presets' parameters. Errors are :class:`~clavel.errors.RobotFileError` naming the file, the line
and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence, Union

import numpy as np
from numpy.typing import NDArray

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]

from ..errors import InputError, RobotFileError
from ..robot import ArrayLike
from ..limits import check_text
from .scan import check_toml, key_lines

__all__ = ["DynamicParams", "STANDARD_GRAVITY", "PER_LEG_FIELDS", "ROBOT_FIELDS", "dynamics_from_table",
           "loads_dynamics", "dynamics_table_text"]

#: Standard gravity, m/s^2.
STANDARD_GRAVITY = 9.80665

#: What a per-leg field takes: one number for every leg, or three (one per leg).
PerLeg = Union[float, Sequence[float], NDArray[np.float64]]

#: The per-leg fields, their kind (how they scale with the units) and their meaning.
PER_LEG_FIELDS: dict[str, tuple[str, str]] = {
    "upper_arm_mass": ("mass", "upper arm mass"),
    "upper_arm_com": ("length", "distance from the shoulder to the upper arm's centre of mass, along the arm"),
    "upper_arm_inertia": ("inertia", "upper arm inertia about the actuator axis (through the shoulder)"),
    "elbow_mass": ("mass", "point mass at the elbow (joints, bar)"),
    "forearm_mass": ("mass", "mass of the forearm pair (both rods) of one leg"),
    "forearm_split": ("ratio", "share of the forearm mass lumped at the elbow, 0..1 (the rest at the platform)"),
    "motor_inertia": ("inertia", "motor rotor inertia, motor side"),
    "gearbox_inertia": ("inertia", "gearbox inertia, motor side"),
    "gear_ratio": ("ratio", "gear ratio n: motor turns per arm turn (> 0)"),
}
#: The per-robot fields.
ROBOT_FIELDS: dict[str, tuple[str, str]] = {
    "platform_mass": ("mass", "platform mass (with the tool)"),
    "payload_mass": ("mass", "payload mass, carried at the platform centre"),
    "gravity": ("acceleration", "gravity, m/s^2, base frame"),
}
_MASS_UNITS = {"kg": 1.0, "g": 1e-3}
_LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}


def _three(value: object, name: str) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=float) if not isinstance(value, (str, bool)) else None
    if a is None or a.shape not in ((), (3,)):
        raise InputError(f"{name} must be a number or three (one per leg), got {value!r}")
    a = np.broadcast_to(a, (3,)).astype(float)
    if not np.isfinite(a).all():
        raise InputError(f"{name} must be finite, got {value!r}")
    return a


@dataclass(frozen=True)
class DynamicParams:
    """The simplified model's parameters, SI units (docs/DYNAMICS.md).

    Per leg (each a number for every leg, or three; stored as arrays of shape (3,)):
    ``upper_arm_mass`` (kg), ``upper_arm_com`` (m, from the shoulder along the arm),
    ``upper_arm_inertia`` (kg m^2, about the actuator axis through the shoulder, so at least
    mass * com^2), ``elbow_mass`` (kg, a point mass at the elbow), ``forearm_mass`` (kg, the
    pair of rods), ``forearm_split`` (the share of the forearm mass lumped at the elbow, 0..1),
    ``motor_inertia`` and ``gearbox_inertia`` (kg m^2, motor side), ``gear_ratio`` n (motor turns
    per arm turn). Per robot: ``platform_mass``, ``payload_mass`` (kg), ``gravity`` (m/s^2, base
    frame, shape (3,)).
    """

    # The fields' types are what they hold: __post_init__ makes the per-leg fields and gravity arrays
    # (3,); the defaults are what the constructor takes (its types: __init__ below, for the type
    # checker only; the dataclass makes the real one).
    upper_arm_mass: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    upper_arm_com: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    upper_arm_inertia: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    elbow_mass: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    forearm_mass: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    forearm_split: NDArray[np.float64] = 0.5  # type: ignore[assignment]  # a number, made an array
    platform_mass: float = 0.0
    payload_mass: float = 0.0
    motor_inertia: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    gearbox_inertia: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    gear_ratio: NDArray[np.float64] = 1.0  # type: ignore[assignment]  # a number, made an array
    gravity: NDArray[np.float64] = (0.0, 0.0, -STANDARD_GRAVITY)  # type: ignore[assignment]  # a tuple, made an array
    _frozen: bool = field(default=False, repr=False, compare=False)

    if TYPE_CHECKING:
        def __init__(self, upper_arm_mass: PerLeg = 0.0, upper_arm_com: PerLeg = 0.0,
                     upper_arm_inertia: PerLeg = 0.0, elbow_mass: PerLeg = 0.0, forearm_mass: PerLeg = 0.0,
                     forearm_split: PerLeg = 0.5, platform_mass: float = 0.0, payload_mass: float = 0.0,
                     motor_inertia: PerLeg = 0.0, gearbox_inertia: PerLeg = 0.0, gear_ratio: PerLeg = 1.0,
                     gravity: ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY), _frozen: bool = False) -> None: ...

    def __post_init__(self) -> None:
        for name in PER_LEG_FIELDS:
            object.__setattr__(self, name, _three(getattr(self, name), name))
        for name in ("platform_mass", "payload_mass"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
                raise InputError(f"{name} must be a finite number (kg), got {v!r}")
            object.__setattr__(self, name, float(v))
        gravity: object = self.gravity  # as given: checked here
        g = np.asarray(gravity, dtype=float) if not isinstance(gravity, str) else None
        if g is None or g.shape != (3,) or not np.isfinite(g).all():
            raise InputError(f"gravity must be three finite numbers (m/s^2), got {gravity!r}")
        object.__setattr__(self, "gravity", g)
        for name in ("upper_arm_mass", "elbow_mass", "forearm_mass", "motor_inertia", "gearbox_inertia",
                     "upper_arm_inertia"):
            bad = np.flatnonzero(getattr(self, name) < 0)
            if bad.size:
                raise InputError(f"{name} of leg {bad[0] + 1} must be >= 0, got {float(getattr(self, name)[bad[0]]):g}")
        for name in ("platform_mass", "payload_mass"):
            if getattr(self, name) < 0:
                raise InputError(f"{name} must be >= 0 kg, got {getattr(self, name)!r}")
        bad = np.flatnonzero((self.forearm_split < 0) | (self.forearm_split > 1))
        if bad.size:
            raise InputError(f"forearm_split of leg {bad[0] + 1} must be in [0, 1], got {float(self.forearm_split[bad[0]]):g}")
        bad = np.flatnonzero(self.gear_ratio <= 0)
        if bad.size:
            raise InputError(f"gear_ratio of leg {bad[0] + 1} must be > 0, got {float(self.gear_ratio[bad[0]]):g}")
        # The parallel-axis theorem: the inertia about the axis is at least m d^2 (d the distance
        # of the centre of mass from the axis, here com along the arm).
        floor = self.upper_arm_mass * self.upper_arm_com ** 2
        bad = np.flatnonzero(self.upper_arm_inertia < floor * (1 - 1e-12))
        if bad.size:
            i = bad[0]
            raise InputError(f"upper_arm_inertia of leg {i + 1} ({self.upper_arm_inertia[i]:.6g} kg m^2) is below "
                             f"upper_arm_mass * upper_arm_com^2 = {floor[i]:.6g} kg m^2: the inertia is about the "
                             f"actuator axis, not about the centre of mass")
        for name in PER_LEG_FIELDS:
            getattr(self, name).setflags(write=False)
        self.gravity.setflags(write=False)

    # -- the lumped model ----------------------------------------------------------------------
    @property
    def elbow_point_mass(self) -> NDArray[np.float64]:
        """The point mass at each elbow, kg, (3,): elbow_mass + forearm_split * forearm_mass."""
        return self.elbow_mass + self.forearm_split * self.forearm_mass

    @property
    def moving_mass(self) -> float:
        """The translating mass M, kg: platform + payload + the forearms' platform shares."""
        return float(self.platform_mass + self.payload_mass + np.sum((1 - self.forearm_split) * self.forearm_mass))

    @property
    def reflected_inertia(self) -> NDArray[np.float64]:
        """n^2 (motor + gearbox inertia), kg m^2, (3,): the drive's inertia seen at the arm."""
        return self.gear_ratio ** 2 * (self.motor_inertia + self.gearbox_inertia)

    def arm_inertia(self, upper_arm: ArrayLike) -> NDArray[np.float64]:
        """The inertia about each actuator axis, kg m^2, (3,): upper arm + elbow point mass at
        a_i + the reflected drive inertia. ``upper_arm``: a_i, m, (3,)."""
        a = np.asarray(upper_arm, dtype=np.float64)
        return self.upper_arm_inertia + self.elbow_point_mass * a ** 2 + self.reflected_inertia

    def arm_moment(self, upper_arm: ArrayLike) -> NDArray[np.float64]:
        """The first moment of each arm about its axis, kg m, (3,): m_a com + m_elbow a_i."""
        a = np.asarray(upper_arm, dtype=np.float64)
        return self.upper_arm_mass * self.upper_arm_com + self.elbow_point_mass * a

    def replace(self, **changes: Any) -> "DynamicParams":
        """A copy with some fields changed (e.g. ``params.replace(payload_mass=2.0)``)."""
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """The fields as plain floats and lists (SI)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            if f.name.startswith("_"):
                continue
            v = getattr(self, f.name)
            out[f.name] = v.tolist() if isinstance(v, np.ndarray) else v
        return out


# -- reading -----------------------------------------------------------------------------------------
def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"boolean {'true' if value else 'false'}"
    if isinstance(value, (int, float)):
        return f"number {value}"
    if isinstance(value, str):
        return f'string "{value}"'
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def dynamics_from_table(table: Mapping[str, Any], path: str = "<string>",
                        line_of: Callable[..., int] | None = None, prefix: str = "dynamics") -> DynamicParams:
    """:class:`DynamicParams` from a parsed ``[dynamics]`` table (numbers as TOML gives them).

    ``line_of(*keys)`` gives the line of a key path (for messages; e.g. from
    :func:`clavel.robotfile.key_lines`); ``prefix`` is the table's name. Raises
    :class:`~clavel.errors.RobotFileError` naming the key.
    """
    def fail(detail: str, *keys: str) -> RobotFileError:
        line = line_of(prefix, *keys) if line_of is not None else None
        return RobotFileError(detail, path, line, ".".join((prefix,) + keys))

    if not isinstance(table, Mapping):
        raise fail(f"must be a table (got {_describe(table)})")
    known = ("units",) + tuple(PER_LEG_FIELDS) + tuple(ROBOT_FIELDS)
    for k in table:
        if k not in known:
            import difflib
            close = difflib.get_close_matches(k, known, n=1, cutoff=0.6)
            hint = f'did you mean "{close[0]}"?' if close else f"the known keys are {', '.join(known)}"
            raise fail(f"unknown key; {hint}", k)
    units = table.get("units")
    if not isinstance(units, Mapping):
        raise fail('missing or not a table; add units = { length = "mm", mass = "kg" }', "units")
    for k in units:
        if k not in ("length", "mass"):
            raise fail("unknown key; the keys are length, mass", "units", k)
    length_unit, mass_unit = units.get("length"), units.get("mass")
    if length_unit not in _LENGTH_UNITS:
        raise fail(f'the length unit must be "mm" or "m" (got {_describe(length_unit)})', "units", "length")
    if mass_unit not in _MASS_UNITS:
        raise fail(f'the mass unit must be "kg" or "g" (got {_describe(mass_unit)})', "units", "mass")
    scale = {"mass": _MASS_UNITS[mass_unit], "length": _LENGTH_UNITS[length_unit],
             "inertia": _MASS_UNITS[mass_unit] * _LENGTH_UNITS[length_unit] ** 2, "ratio": 1.0,
             "acceleration": 1.0}

    def number(v: Any, *keys: str) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise fail(f"must be a number (got {_describe(v)})", *keys)
        try:
            x = float(v)
        except OverflowError:  # an integer beyond the floats (with the digits limit raised)
            x = math.inf
        if not math.isfinite(x):
            shown = v if isinstance(v, float) else f"an integer of {v.bit_length()} bits"
            raise fail(f"must be finite (got {shown})", *keys)
        return x

    kwargs: dict[str, Any] = {}
    for key, (kind, _meaning) in {**PER_LEG_FIELDS, **ROBOT_FIELDS}.items():
        if key not in table:
            continue
        v = table[key]
        if key == "gravity":
            if not isinstance(v, list) or len(v) != 3:
                raise fail(f"must be an array of three numbers in m/s^2 (got {_describe(v)})", key)
            kwargs[key] = tuple(number(x, key) for x in v)
        elif key in ROBOT_FIELDS:
            kwargs[key] = number(v, key) * scale[kind]
        elif isinstance(v, list):
            if len(v) != 3:
                raise fail(f"must be one number for every leg or three (got {len(v)})", key)
            kwargs[key] = tuple(number(x, key) * scale[kind] for x in v)
        else:
            kwargs[key] = number(v, key) * scale[kind]
    try:
        return DynamicParams(**kwargs)
    except InputError as e:
        message = str(e)
        named = next((k for k in kwargs if message.startswith(k)), None)
        raise (fail(message, named) if named else fail(message)) from None


def _error(detail: str, path: str, line: int | None) -> RobotFileError:
    return RobotFileError(detail, path, line, None)


def _parse(text: str, path: str) -> dict[str, Any]:
    check_text(text, path, "config", _error)
    check_toml(text, path, _error)  # nesting, keys and values bounded before the parser
    try:
        return _toml.loads(text)
    except _toml.TOMLDecodeError as e:
        raise RobotFileError(f"TOML syntax error: {e}", path, None, None) from None


def loads_dynamics(text: str, path: str = "<string>") -> DynamicParams:
    """:class:`DynamicParams` from the text of a dynamics file or of a robot file holding a
    ``[dynamics]`` table."""
    doc = _parse(text, path)
    if "dynamics" not in doc:
        raise RobotFileError("no [dynamics] table", path, 1, "dynamics")
    lines = key_lines(text)

    def line_of(*keys: str) -> int:
        k = tuple(keys)
        while k:
            if k in lines:
                return lines[k]
            k = k[:-1]
        return 1

    return dynamics_from_table(doc["dynamics"], path, line_of)


# -- writing -----------------------------------------------------------------------------------------
def _text(x: float) -> str:
    r = repr(float(x))
    return r if ("." in r or "e" in r or "n" in r) else r + ".0"


def dynamics_table_text(params: DynamicParams, length: str = "mm", mass: str = "kg") -> str:
    """The ``[dynamics]`` table for ``params`` in the given units (numbers scaled from SI and
    written with repr, so they read back to within one rounding of the unit scale)."""
    if length not in _LENGTH_UNITS or mass not in _MASS_UNITS:
        raise InputError(f'units must be length "mm" or "m" and mass "kg" or "g", got {length!r}, {mass!r}')
    scale = {"mass": _MASS_UNITS[mass], "length": _LENGTH_UNITS[length],
             "inertia": _MASS_UNITS[mass] * _LENGTH_UNITS[length] ** 2, "ratio": 1.0, "acceleration": 1.0}
    inertia_unit = f"{mass} {length}^2"
    unit_of = {"mass": mass, "length": length, "inertia": inertia_unit, "ratio": "", "acceleration": "m/s^2"}
    rows = [f'units = {{ length = "{length}", mass = "{mass}" }}', ]
    comments = [f"inertias in {inertia_unit}"]
    for key, (kind, meaning) in {**PER_LEG_FIELDS, **ROBOT_FIELDS}.items():
        v = np.asarray(getattr(params, key), dtype=float) / scale[kind]
        if key == "gravity" or (v.ndim == 1 and not np.all(v == v[0])):
            value = "[" + ", ".join(_text(x) for x in v) + "]"
        else:
            value = _text(v.reshape(-1)[0])
        rows.append(f"{key} = {value}")
        comments.append(meaning + (f", {unit_of[kind]}" if unit_of[kind] else ""))
    width = max(len(r) for r in rows) + 2
    return "[dynamics]\n" + "\n".join(f"{r:<{width}}# {c}" for r, c in zip(rows, comments)) + "\n"
