"""The ``[dynamics]`` table of a robot file: the inertial parameters of the simplified dynamic model
(docs/DYNAMICS.md), read and written.

:class:`DynamicParams` holds, in SI units, what the classic simplified model of the rotary Delta
needs: per leg the upper arm (mass, centre of mass, inertia about the actuator axis), an elbow
point mass, the forearm pair (its mass and either the share of it lumped at the elbow, the
two-point model, or its centre of mass and transverse inertia, the rigid-rod model); the platform
and the payload; the motor rotor, the gearbox and its ratio; and the gravity vector.

A dynamics file is a TOML table ``[dynamics]`` with its own units::

    [dynamics]
    units = { length = "mm", mass = "kg" }   # inertias are in mass x length^2 (here kg mm^2)
    upper_arm_mass = 0.9                     # one value for every leg, or three (one per leg)
    upper_arm_com = 160.0                    # distance from the shoulder along the arm, or per leg a
                                             # 3-vector in the arm frame: [[160, 27, 0], [..], [..]]
    upper_arm_inertia = 32000.0              # about the actuator axis (through the shoulder)
    elbow_mass = 0.05
    forearm_mass = 0.35                      # the pair of rods of one leg
    forearm_split = 0.5                      # share of the forearm mass lumped at the elbow
    # or, instead of forearm_split, the rigid rods (here a uniform pair: com 0.5, m b^2 / 12):
    # forearm_com = 0.5                      # centre of mass, fraction of b from the elbow
    # forearm_inertia = 18900.0              # transverse inertia about that centre (kg mm^2)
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
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Sequence, Union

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
    "upper_arm_com": ("length", "distance from the shoulder to the upper arm's centre of mass, along the arm "
                                "(or per leg [along, across, axial] in the arm frame)"),
    "upper_arm_inertia": ("inertia", "upper arm inertia about the actuator axis (through the shoulder)"),
    "elbow_mass": ("mass", "point mass at the elbow (joints, bar)"),
    "forearm_mass": ("mass", "mass of the forearm pair (both rods) of one leg"),
    "forearm_split": ("ratio", "share of the forearm mass lumped at the elbow, 0..1 (the rest at the platform)"),
    "forearm_com": ("ratio", "the rigid rods' centre of mass, fraction of b from the elbow, 0..1 (with "
                             "forearm_inertia, instead of forearm_split)"),
    "forearm_inertia": ("inertia", "the rigid rods' transverse inertia about their centre of mass (both rods)"),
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
    ``upper_arm_mass`` (kg), ``upper_arm_com`` (m, from the shoulder along the arm; or, shape
    (3, 3), per leg (row) the centre of mass in the arm frame (along e_i, along n_i, along the
    actuator axis k_i), which sets ``upper_arm_com_across`` and ``upper_arm_com_axial`` too),
    ``upper_arm_inertia`` (kg m^2, about the actuator axis through the shoulder, so at least
    mass * (along^2 + across^2)), ``elbow_mass`` (kg, a point mass at the elbow),
    ``forearm_mass`` (kg, the pair of rods), ``forearm_split`` (the two-point model: the share of
    the forearm mass lumped at the elbow, 0..1), ``motor_inertia`` and ``gearbox_inertia``
    (kg m^2, motor side), ``gear_ratio`` n (motor turns per arm turn). Per robot:
    ``platform_mass``, ``payload_mass`` (kg), ``gravity`` (m/s^2, base frame, shape (3,)).

    The rigid-rod model, instead of the two-point split (then ``forearm_split`` is not used):
    ``forearm_com`` (the rods' centre of mass as a fraction c of b from the elbow, 0..1) and
    ``forearm_inertia`` (kg m^2, their transverse moment of inertia about that centre), both
    given or neither (None: the two-point model). A uniform pair is c = 1/2,
    I = forearm_mass b^2 / 12. ``upper_arm_com_across`` (m, along n_i) and
    ``upper_arm_com_axial`` (m, along k_i): the arm's centre of mass off the arm's line.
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
    forearm_com: Optional[NDArray[np.float64]] = None
    forearm_inertia: Optional[NDArray[np.float64]] = None
    upper_arm_com_across: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    upper_arm_com_axial: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    _frozen: bool = field(default=False, repr=False, compare=False)

    if TYPE_CHECKING:
        def __init__(self, upper_arm_mass: PerLeg = 0.0, upper_arm_com: PerLeg = 0.0,
                     upper_arm_inertia: PerLeg = 0.0, elbow_mass: PerLeg = 0.0, forearm_mass: PerLeg = 0.0,
                     forearm_split: PerLeg = 0.5, platform_mass: float = 0.0, payload_mass: float = 0.0,
                     motor_inertia: PerLeg = 0.0, gearbox_inertia: PerLeg = 0.0, gear_ratio: PerLeg = 1.0,
                     gravity: ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY), forearm_com: Optional[PerLeg] = None,
                     forearm_inertia: Optional[PerLeg] = None, upper_arm_com_across: PerLeg = 0.0,
                     upper_arm_com_axial: PerLeg = 0.0, _frozen: bool = False) -> None: ...

    def __post_init__(self) -> None:
        com: object = self.upper_arm_com
        vec = np.asarray(com, dtype=float) if not isinstance(com, (str, bool)) and com is not None else None
        if vec is not None and vec.shape == (3, 3):  # per leg the arm-frame vector
            object.__setattr__(self, "upper_arm_com", vec[:, 0].copy())
            object.__setattr__(self, "upper_arm_com_across", vec[:, 1].copy())
            object.__setattr__(self, "upper_arm_com_axial", vec[:, 2].copy())
        elif vec is not None and vec.ndim == 2:
            raise InputError(f"upper_arm_com must be a number, three (one per leg) or three 3-vectors (one per "
                             f"leg, in the arm frame), got shape {vec.shape}")
        given = [name for name in ("forearm_com", "forearm_inertia") if getattr(self, name) is not None]
        if len(given) == 1:
            other = "forearm_inertia" if given[0] == "forearm_com" else "forearm_com"
            raise InputError(f"{given[0]} needs {other}: the rigid-rod model takes both (a uniform pair: "
                             f"forearm_com = 0.5, forearm_inertia = forearm_mass * b^2 / 12)")
        for name in (*PER_LEG_FIELDS, "upper_arm_com_across", "upper_arm_com_axial"):
            if name in ("forearm_com", "forearm_inertia") and not given:
                continue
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
        if self.forearm_com is not None and self.forearm_inertia is not None:
            bad = np.flatnonzero((self.forearm_com < 0) | (self.forearm_com > 1))
            if bad.size:
                raise InputError(f"forearm_com of leg {bad[0] + 1} must be in [0, 1] (a fraction of b from the "
                                 f"elbow), got {float(self.forearm_com[bad[0]]):g}")
            bad = np.flatnonzero(self.forearm_inertia < 0)
            if bad.size:
                raise InputError(f"forearm_inertia of leg {bad[0] + 1} must be >= 0, "
                                 f"got {float(self.forearm_inertia[bad[0]]):g}")
            bad = np.flatnonzero((self.forearm_inertia > 0) & (self.forearm_mass <= 0))
            if bad.size:
                raise InputError(f"forearm_inertia of leg {bad[0] + 1} is {float(self.forearm_inertia[bad[0]]):g} "
                                 f"with a forearm_mass of 0: an inertia needs a mass")
        bad = np.flatnonzero(self.gear_ratio <= 0)
        if bad.size:
            raise InputError(f"gear_ratio of leg {bad[0] + 1} must be > 0, got {float(self.gear_ratio[bad[0]]):g}")
        # The parallel-axis theorem: the inertia about the axis is at least m d^2 (d the distance
        # of the centre of mass from the axis, here com along the arm).
        floor = self.upper_arm_mass * (self.upper_arm_com ** 2 + self.upper_arm_com_across ** 2)
        bad = np.flatnonzero(self.upper_arm_inertia < floor * (1 - 1e-12))
        if bad.size:
            i = bad[0]
            raise InputError(f"upper_arm_inertia of leg {i + 1} ({self.upper_arm_inertia[i]:.6g} kg m^2) is below "
                             f"upper_arm_mass * upper_arm_com^2 = {floor[i]:.6g} kg m^2: the inertia is about the "
                             f"actuator axis, not about the centre of mass")
        for name in (*PER_LEG_FIELDS, "upper_arm_com_across", "upper_arm_com_axial"):
            value = getattr(self, name)
            if value is not None:
                value.setflags(write=False)
        self.gravity.setflags(write=False)

    # -- the model ---------------------------------------------------------------------------
    @property
    def rigid_rods(self) -> bool:
        """True for the rigid-rod model (``forearm_com`` and ``forearm_inertia`` given), False for
        the two-point split."""
        return self.forearm_com is not None

    def forearm_coefficients(self, forearm: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                                NDArray[np.float64]]:
        """(alpha, beta, gamma), each (3,), for forearms of length b_i (m, (3,)): the forearm
        pair's kinetic energy is 1/2 m (alpha |B'|^2 + beta |C'|^2 + 2 gamma B' . C') with B the
        elbow and C the platform joint. Rigid rods, with k = I_c / (m b^2): alpha = (1 - c)^2 + k,
        beta = c^2 + k, gamma = c (1 - c) - k; the two-point split s: alpha = s, beta = 1 - s,
        gamma = 0."""
        if self.forearm_com is None or self.forearm_inertia is None:
            return self.forearm_split, 1 - self.forearm_split, np.zeros(3)
        b = np.asarray(forearm, dtype=np.float64)
        c = self.forearm_com
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where(self.forearm_mass > 0, self.forearm_inertia / (self.forearm_mass * b * b), 0.0)
        return (1 - c) ** 2 + k, c * c + k, c * (1 - c) - k

    @property
    def forearm_elbow_share(self) -> NDArray[np.float64]:
        """The share of each forearm's weight carried at the elbow, (3,): ``forearm_split`` in the
        two-point model, 1 - ``forearm_com`` for rigid rods."""
        return self.forearm_split if self.forearm_com is None else 1 - self.forearm_com

    @property
    def elbow_point_mass(self) -> NDArray[np.float64]:
        """The mass whose weight each elbow carries, kg, (3,): elbow_mass + the forearm's elbow
        share (:attr:`forearm_elbow_share`) times forearm_mass. In the two-point model also the
        elbow's inertial mass."""
        if self.forearm_com is None:
            return self.elbow_mass + self.forearm_split * self.forearm_mass
        return self.elbow_mass + (1 - self.forearm_com) * self.forearm_mass

    def elbow_inertial_mass(self, forearm: ArrayLike) -> NDArray[np.float64]:
        """The elbow's inertial mass, kg, (3,): elbow_mass + alpha forearm_mass (forearms of
        length b_i, m)."""
        if self.forearm_com is None:
            return self.elbow_point_mass
        return self.elbow_mass + self.forearm_coefficients(forearm)[0] * self.forearm_mass

    @property
    def moving_mass(self) -> float:
        """The translating mass M whose weight the platform carries, kg: platform + payload +
        the forearms' platform shares (1 - :attr:`forearm_elbow_share`). In the two-point model
        also its inertial mass."""
        return float(self.platform_mass + self.payload_mass + np.sum((1 - self.forearm_elbow_share) * self.forearm_mass))

    def moving_inertial_mass(self, forearm: ArrayLike) -> float:
        """The platform's inertial mass, kg: platform + payload + sum beta forearm_mass."""
        if self.forearm_com is None:
            return self.moving_mass
        beta = self.forearm_coefficients(forearm)[1]
        return float(self.platform_mass + self.payload_mass + np.sum(beta * self.forearm_mass))

    def forearm_coupling(self, forearm: ArrayLike) -> NDArray[np.float64]:
        """gamma m, kg, (3,): the coupling of each elbow with the platform in the rods' kinetic
        energy (zero in the two-point model)."""
        return self.forearm_coefficients(forearm)[2] * self.forearm_mass

    @property
    def upper_arm_com_vector(self) -> NDArray[np.float64]:
        """Each arm's centre of mass in its arm frame, m, (3 legs, 3): (along e_i, along n_i,
        along k_i), from the shoulder."""
        return np.stack([self.upper_arm_com, self.upper_arm_com_across, self.upper_arm_com_axial], axis=1)

    @property
    def reflected_inertia(self) -> NDArray[np.float64]:
        """n^2 (motor + gearbox inertia), kg m^2, (3,): the drive's inertia seen at the arm."""
        return self.gear_ratio ** 2 * (self.motor_inertia + self.gearbox_inertia)

    def arm_inertia(self, upper_arm: ArrayLike, forearm: Optional[ArrayLike] = None) -> NDArray[np.float64]:
        """The inertia about each actuator axis, kg m^2, (3,): upper arm + the elbow's inertial
        mass at a_i + the reflected drive inertia. ``upper_arm``: a_i, m, (3,); ``forearm``: b_i,
        m, (3,), needed by the rigid-rod model."""
        a = np.asarray(upper_arm, dtype=np.float64)
        if self.forearm_com is None:
            return self.upper_arm_inertia + self.elbow_point_mass * a ** 2 + self.reflected_inertia
        if forearm is None:
            raise InputError("the rigid-rod model's arm inertia needs the forearm lengths: arm_inertia(a, b)")
        return self.upper_arm_inertia + self.elbow_inertial_mass(forearm) * a ** 2 + self.reflected_inertia

    def arm_moment(self, upper_arm: ArrayLike) -> NDArray[np.float64]:
        """The first moment of each arm along its line, kg m, (3,): m_a com + m_elbow a_i (the
        elbow's weight, :attr:`elbow_point_mass`)."""
        a = np.asarray(upper_arm, dtype=np.float64)
        return self.upper_arm_mass * self.upper_arm_com + self.elbow_point_mass * a

    @property
    def arm_moment_across(self) -> NDArray[np.float64]:
        """The first moment of each arm across its line (along n_i), kg m, (3,): m_a com_across."""
        return self.upper_arm_mass * self.upper_arm_com_across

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
            if v is None:
                continue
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

    if "forearm_split" in table and ("forearm_com" in table or "forearm_inertia" in table):
        raise fail("give forearm_split (the two-point model) or forearm_com and forearm_inertia (rigid rods), "
                   "not both", "forearm_split")
    for a_key, b_key in (("forearm_com", "forearm_inertia"), ("forearm_inertia", "forearm_com")):
        if a_key in table and b_key not in table:
            raise fail(f"needs {b_key}: the rigid-rod model takes both (a uniform pair: forearm_com = 0.5, "
                       f"forearm_inertia = forearm_mass * b^2 / 12)", a_key)
    kwargs: dict[str, Any] = {}
    for key, (kind, _meaning) in {**PER_LEG_FIELDS, **ROBOT_FIELDS}.items():
        if key not in table:
            continue
        v = table[key]
        if key == "upper_arm_com" and isinstance(v, list) and any(isinstance(x, list) for x in v):
            if len(v) != 3 or not all(isinstance(x, list) and len(x) == 3 for x in v):
                raise fail("as vectors, must be three 3-vectors (one per leg: along, across, axial in the arm "
                           "frame)", key)
            kwargs[key] = tuple(tuple(number(c, key) * scale[kind] for c in x) for x in v)
            continue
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
        if key in ("forearm_com", "forearm_inertia") and not params.rigid_rods:
            continue
        if key == "forearm_split" and params.rigid_rods:
            continue
        if key == "upper_arm_com" and (np.any(params.upper_arm_com_across != 0)
                                       or np.any(params.upper_arm_com_axial != 0)):
            vec = params.upper_arm_com_vector / scale[kind]
            rows.append(f"{key} = [" + ", ".join("[" + ", ".join(_text(x) for x in row) + "]" for row in vec) + "]")
            comments.append("per leg the upper arm's centre of mass in the arm frame (along the arm, across it "
                            f"along n, along the actuator axis), {unit_of[kind]}")
            continue
        v = np.asarray(getattr(params, key), dtype=float) / scale[kind]
        if key == "gravity" or (v.ndim == 1 and not np.all(v == v[0])):
            value = "[" + ", ".join(_text(x) for x in v) + "]"
        else:
            value = _text(v.reshape(-1)[0])
        rows.append(f"{key} = {value}")
        comments.append(meaning + (f", {unit_of[kind]}" if unit_of[kind] else ""))
    width = max(len(r) for r in rows) + 2
    return "[dynamics]\n" + "\n".join(f"{r:<{width}}# {c}" for r, c in zip(rows, comments)) + "\n"
