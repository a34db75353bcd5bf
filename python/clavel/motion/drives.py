"""Drives: joint friction, the gearbox's ratio and efficiency, the motors' torque-speed envelopes,
and which catalogue motors fit a cycle (docs/DYNAMICS.md, "Drives").

The rigid-body torque of :mod:`clavel.motion.dynamics` is what the arm needs at its joint with an
ideal gearbox and the dynamics' own drive inertia. A drive adds, per leg i (all joint-side
quantities about the actuator axis in the sense of theta1):

* joint friction: tau_f = viscous theta1_dot + coulomb sign(theta1_dot) (N m; the Coulomb part is
  0 at rest, where static friction can hold any torque up to it);
* the gearbox output torque tau_out = tau_load + tau_f, tau_load the rigid-body torque without
  the drive's reflected inertia, and its power P_out = tau_out theta1_dot;
* the gearbox of ratio n and efficiency eta: the motor turns at omega_m = n theta1_dot and gives

      tau_m = J_d n theta1_ddot + tau_out / (n eta)    when P_out >= 0 (the motor drives the arm)
      tau_m = J_d n theta1_ddot + tau_out eta / n      when P_out < 0  (the arm drives the motor back)

  with J_d the rotor and gearbox inertia on the motor side: the gearbox loses (1 - eta) of the
  power through it in either direction, so sum tau_m omega_m = d(T + V)/dt + sum tau_f
  theta1_dot + the gearbox losses (the test's energy balance).

A :class:`Motor` is a catalogue servo motor's envelope (:meth:`Motor.peak_envelope`): its peak
torque up to the corner speed, then falling linearly to the peak torque at the maximum speed,
nothing beyond; the rated (continuous) torque bounds the RMS torque. :func:`fit_motors` sizes
every motor of a catalogue (:func:`load_motors`, ``examples/motors.toml``) at every candidate gear
ratio against a cycle: a motor fits when every (speed, torque) point of the cycle lies within its
peak envelope, its RMS torque is within its rated torque and its peak speed within its maximum;
the margin is what is left of the tightest of the three.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .._files import read_text
from ..errors import InputError
from ..robot import BranchLike, Delta
from .dynamics import InverseDynamics, inverse_dynamics
from .params import DynamicParams
from .timelaw import Trajectory

__all__ = ["RPM", "KG_CM2", "Motor", "Drive", "DriveTorques", "drive_torques", "MotorFit", "fit_motors",
           "MotorCatalogue", "load_motors", "loads_motors"]

#: One revolution per minute in rad/s, and one kg cm^2 in kg m^2: the catalogues' units.
RPM = 2.0 * math.pi / 60.0
KG_CM2 = 1e-4


def _number(value: object, name: str, unit: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(value)) or (float(value) <= 0 if positive else float(value) < 0):
        raise InputError(f"{name} must be a finite number {'> 0' if positive else '>= 0'} ({unit}), got {value!r}")
    return float(value)


def _per_leg(value: object, name: str, unit: str, *, positive: bool = False) -> NDArray[np.float64]:
    if isinstance(value, (list, tuple, np.ndarray)):
        items = list(value)
        if len(items) != 3:
            raise InputError(f"{name} must be one number or three (one per leg), {unit}; got {value!r}")
        out = np.array([_number(v, f"{name} of leg {i + 1}", unit, positive=positive) for i, v in enumerate(items)])
    else:
        out = np.full(3, _number(value, name, unit, positive=positive))
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Motor:
    """A servo motor's ratings, SI: ``rated_torque`` (continuous, N m), ``peak_torque`` (N m),
    ``rated_speed`` and ``max_speed`` (rad/s), ``rotor_inertia`` (kg m^2), ``corner_speed``
    (rad/s, up to which the peak torque is available; default the rated speed) and
    ``peak_torque_at_max_speed`` (N m; default the rated torque); ``name`` and ``source`` (the
    data sheet). The defaults of the corner stand for a data sheet that draws the curve but
    tabulates no corner: read the corner off the curve for a tighter envelope."""

    name: str
    rated_torque: float
    peak_torque: float
    rated_speed: float
    max_speed: float
    rotor_inertia: float = 0.0
    corner_speed: Optional[float] = None
    peak_torque_at_max_speed: Optional[float] = None
    source: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"a motor needs a name, got {self.name!r}")
        what = f"motor {self.name!r}: "
        rated = _number(self.rated_torque, what + "rated_torque", "N m", positive=True)
        peak = _number(self.peak_torque, what + "peak_torque", "N m", positive=True)
        w_rated = _number(self.rated_speed, what + "rated_speed", "rad/s", positive=True)
        w_max = _number(self.max_speed, what + "max_speed", "rad/s", positive=True)
        inertia = _number(self.rotor_inertia, what + "rotor_inertia", "kg m^2")
        corner = w_rated if self.corner_speed is None else _number(self.corner_speed, what + "corner_speed", "rad/s")
        at_max = rated if self.peak_torque_at_max_speed is None else \
            _number(self.peak_torque_at_max_speed, what + "peak_torque_at_max_speed", "N m")
        if peak < rated:
            raise InputError(f"{what}peak_torque {peak:g} N m is below its rated_torque {rated:g} N m")
        if w_max < w_rated:
            raise InputError(f"{what}max_speed {w_max:g} rad/s is below its rated_speed {w_rated:g} rad/s")
        if corner > w_max:
            raise InputError(f"{what}corner_speed {corner:g} rad/s is above its max_speed {w_max:g} rad/s")
        if at_max > peak:
            raise InputError(f"{what}peak_torque_at_max_speed {at_max:g} N m is above its peak_torque {peak:g} N m")
        for name, value in (("rated_torque", rated), ("peak_torque", peak), ("rated_speed", w_rated),
                            ("max_speed", w_max), ("rotor_inertia", inertia), ("corner_speed", corner),
                            ("peak_torque_at_max_speed", at_max)):
            object.__setattr__(self, name, value)

    def peak_envelope(self, speed: Union[float, NDArray[np.float64]]) -> NDArray[np.float64]:
        """The largest torque (N m) the motor gives at ``speed`` (rad/s, either sense): the peak
        torque up to the corner speed, linear to the peak torque at the maximum speed, 0 beyond."""
        w = np.abs(np.asarray(speed, dtype=float))
        corner, w_max = float(self.corner_speed or 0.0), self.max_speed
        at_max = float(self.peak_torque_at_max_speed or 0.0)
        span = max(w_max - corner, 1e-300)
        falling = self.peak_torque + (at_max - self.peak_torque) * (w - corner) / span
        out: NDArray[np.float64] = np.where(w <= corner, self.peak_torque, np.where(w <= w_max, falling, 0.0))
        return out

    def outline(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The envelope's outline for a plot, (speed rad/s, torque N m) in the first quadrant:
        the peak envelope, and the rated torque up to the rated speed."""
        corner, at_max = float(self.corner_speed or 0.0), float(self.peak_torque_at_max_speed or 0.0)
        peak = np.array([[0.0, self.peak_torque], [corner, self.peak_torque], [self.max_speed, at_max],
                         [self.max_speed, 0.0]])
        rated = np.array([[0.0, self.rated_torque], [self.rated_speed, self.rated_torque], [self.rated_speed, 0.0]])
        return peak, rated


@dataclass(frozen=True)
class Drive:
    """Per leg (each one number or three; arrays (3,)): ``gear_ratio`` n (motor turns per arm
    turn, > 0), ``efficiency`` eta of the gearbox (0 < eta <= 1), ``viscous`` (N m s/rad) and
    ``coulomb`` (N m) joint friction at the arm, ``inertia`` J_d (kg m^2, rotor and gearbox, motor
    side). :meth:`from_params` takes n and J_d from the dynamic parameters."""

    gear_ratio: NDArray[np.float64] = 1.0  # type: ignore[assignment]  # a number, made an array
    efficiency: NDArray[np.float64] = 1.0  # type: ignore[assignment]  # a number, made an array
    viscous: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    coulomb: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array
    inertia: NDArray[np.float64] = 0.0  # type: ignore[assignment]  # a number, made an array

    if TYPE_CHECKING:  # the constructor takes a number or three per field; __post_init__ makes the arrays
        def __init__(self, gear_ratio: object = 1.0, efficiency: object = 1.0, viscous: object = 0.0,
                     coulomb: object = 0.0, inertia: object = 0.0) -> None: ...

    def __post_init__(self) -> None:
        object.__setattr__(self, "gear_ratio", _per_leg(self.gear_ratio, "gear_ratio", "motor turns per arm turn",
                                                        positive=True))
        eta = _per_leg(self.efficiency, "efficiency", "a fraction", positive=True)
        if (eta > 1).any():
            raise InputError(f"efficiency must be in (0, 1], got {self.efficiency!r}")
        object.__setattr__(self, "efficiency", eta)
        object.__setattr__(self, "viscous", _per_leg(self.viscous, "viscous", "N m s/rad"))
        object.__setattr__(self, "coulomb", _per_leg(self.coulomb, "coulomb", "N m"))
        object.__setattr__(self, "inertia", _per_leg(self.inertia, "inertia", "kg m^2"))

    @classmethod
    def from_params(cls, params: DynamicParams, *, efficiency: object = 1.0, viscous: object = 0.0,
                    coulomb: object = 0.0) -> "Drive":
        """The drive of ``params`` (its gear ratio, motor and gearbox inertia) with the friction
        and efficiency given."""
        return cls(gear_ratio=params.gear_ratio, efficiency=efficiency, viscous=viscous, coulomb=coulomb,
                   inertia=params.motor_inertia + params.gearbox_inertia)

    def replace(self, **changes: Any) -> "Drive":
        from dataclasses import replace
        return replace(self, **changes)


@dataclass(frozen=True)
class DriveTorques:
    """Per sample and leg, ``(..., 3)``: ``joint_torque`` tau_out (N m, the gearbox output:
    rigid-body load and friction), ``friction_torque`` tau_f (N m), ``motor_torque`` tau_m (N m),
    ``motor_speed`` omega_m (rad/s), ``friction_loss`` tau_f theta1_dot (W, >= 0) and
    ``gear_loss`` (W, >= 0)."""

    joint_torque: NDArray[np.float64]
    friction_torque: NDArray[np.float64]
    motor_torque: NDArray[np.float64]
    motor_speed: NDArray[np.float64]
    friction_loss: NDArray[np.float64]
    gear_loss: NDArray[np.float64]

    @property
    def motor_power(self) -> NDArray[np.float64]:
        """tau_m omega_m, W, ``(..., 3)``."""
        power: NDArray[np.float64] = self.motor_torque * self.motor_speed
        return power


def drive_torques(motion: InverseDynamics, params: DynamicParams, drive: Drive) -> DriveTorques:
    """The drive's torques along ``motion`` (:func:`~clavel.motion.dynamics.inverse_dynamics` with
    ``params``): the rigid-body torque less the dynamics' own reflected drive inertia, plus joint
    friction, through ``drive``'s gearbox (module docs)."""
    if not isinstance(motion, InverseDynamics):
        raise InputError(f"motion must be an InverseDynamics (clavel.motion.inverse_dynamics), got {motion!r}")
    if not isinstance(drive, Drive):
        raise InputError(f"drive must be a clavel.motion.drives.Drive, got {drive!r}")
    thd, thdd = motion.theta1_dot, motion.theta1_ddot
    load = motion.torque - params.reflected_inertia * thdd
    friction = drive.viscous * thd + drive.coulomb * np.sign(thd)
    out = load + friction
    p_out = out * thd
    n, eta = drive.gear_ratio, drive.efficiency
    forward = p_out >= 0
    through = np.where(forward, out / (n * eta), out * eta / n)   # the gearbox's input torque, motor side
    motor = drive.inertia * n * thdd + through
    gear_loss = through * n * thd - p_out                        # power in minus power out, >= 0
    return DriveTorques(joint_torque=out, friction_torque=friction, motor_torque=motor, motor_speed=n * thd,
                        friction_loss=friction * thd, gear_loss=gear_loss)


@dataclass(frozen=True)
class MotorFit:
    """One motor at one gear ratio against a cycle. Per leg (3,): ``peak_use`` (the largest
    |tau_m| / envelope at its speed; > 1: outside the envelope), ``rms_use`` (RMS tau_m over the
    rated torque), ``speed_use`` (peak |omega_m| over the maximum speed), ``peak_torque``,
    ``rms_torque`` (N m, motor side), ``peak_speed`` (rad/s, motor side). ``fits``: every use
    <= 1 on every leg; ``margin``: 1 - the largest use (the fraction left; negative when it does
    not fit); ``limiting``: which of "peak", "rms", "speed" is tightest; ``torques`` the drive's
    torques along the cycle."""

    motor: Motor
    gear_ratio: NDArray[np.float64]
    peak_use: NDArray[np.float64]
    rms_use: NDArray[np.float64]
    speed_use: NDArray[np.float64]
    peak_torque: NDArray[np.float64]
    rms_torque: NDArray[np.float64]
    peak_speed: NDArray[np.float64]
    torques: DriveTorques = field(repr=False)

    @property
    def uses(self) -> dict[str, float]:
        return {"peak": float(self.peak_use.max()), "rms": float(self.rms_use.max()),
                "speed": float(self.speed_use.max())}

    @property
    def margin(self) -> float:
        return 1.0 - max(self.uses.values())

    @property
    def fits(self) -> bool:
        return self.margin >= 0

    @property
    def limiting(self) -> str:
        uses = self.uses
        return max(uses, key=lambda k: uses[k])

    @property
    def ratio_text(self) -> str:
        r = self.gear_ratio
        return f"{r[0]:g}" if np.all(r == r[0]) else "/".join(f"{x:g}" for x in r)

    def row(self) -> dict[str, object]:
        """A dict for tables."""
        return {"motor": self.motor.name, "gear_ratio": self.ratio_text, "fits": "yes" if self.fits else "no",
                "margin_pct": 100 * self.margin, "limiting": self.limiting,
                "peak_use_pct": 100 * self.uses["peak"], "rms_use_pct": 100 * self.uses["rms"],
                "speed_use_pct": 100 * self.uses["speed"], "motor_peak_torque_Nm": float(self.peak_torque.max()),
                "motor_rms_torque_Nm": float(self.rms_torque.max()),
                "motor_peak_rpm": float(self.peak_speed.max() / RPM)}


def _ratios(gear_ratios: Optional[Sequence[object]], params: DynamicParams) -> list[NDArray[np.float64]]:
    if gear_ratios is None:
        return [params.gear_ratio]
    out = [_per_leg(r, "gear ratio", "motor turns per arm turn", positive=True) for r in gear_ratios]
    if not out:
        raise InputError("gear_ratios must hold at least one ratio")
    return out


def fit_motors(robot: Delta, params: DynamicParams, trajectory: Trajectory, motors: Sequence[Motor], *,
               drive: Optional[Drive] = None, gear_ratios: Optional[Sequence[object]] = None,
               gearbox_inertia: Optional[object] = None, branch: BranchLike = "out") -> list[MotorFit]:
    """Every motor of ``motors`` at every ratio of ``gear_ratios`` (each one number or three;
    default the dynamics' own ratio) against ``trajectory``: the motor's rotor inertia and the
    ``gearbox_inertia`` (kg m^2, motor side; default the dynamics') replace the dynamics' drive
    inertia; ``drive`` gives the friction and efficiency (its ratio and inertia are replaced).
    Sorted: the fitting ones first, by decreasing margin. Raises InputError when a sample of the
    cycle fails (unreachable or singular)."""
    if not isinstance(trajectory, Trajectory):
        raise InputError(f"trajectory must be a clavel.motion.Trajectory, got {trajectory!r}")
    motors = list(motors)
    if not motors or not all(isinstance(m, Motor) for m in motors):
        raise InputError("motors must be a non-empty sequence of clavel.motion.drives.Motor")
    base = drive if drive is not None else Drive()
    if not isinstance(base, Drive):
        raise InputError(f"drive must be a clavel.motion.drives.Drive, got {drive!r}")
    j_gear = params.gearbox_inertia if gearbox_inertia is None else _per_leg(gearbox_inertia, "gearbox_inertia",
                                                                             "kg m^2")
    d = inverse_dynamics(robot, params, trajectory.p, trajectory.v, trajectory.a, branch)
    bad = np.flatnonzero(d.status)
    if bad.size:
        from ..status import describe
        k = int(bad[0])
        raise InputError(f"the cycle fails at t = {trajectory.t[k]:.4f} s, p = {np.round(trajectory.p[k], 6).tolist()} "
                         f"m: {describe(int(d.status[k]))}")
    t = trajectory.t
    out = []
    for ratio in _ratios(gear_ratios, params):
        for motor in motors:
            dr = base.replace(gear_ratio=ratio, inertia=motor.rotor_inertia + j_gear)
            tq = drive_torques(d, params, dr)
            tm, wm = np.abs(tq.motor_torque), np.abs(tq.motor_speed)
            env = motor.peak_envelope(wm)
            with np.errstate(divide="ignore", invalid="ignore"):
                use = np.where(env > 0, tm / np.where(env > 0, env, 1.0), np.where(tm > 0, np.inf, 0.0))
            rms = np.sqrt(np.trapezoid(tq.motor_torque ** 2, t, axis=0) / trajectory.duration)
            out.append(MotorFit(motor=motor, gear_ratio=ratio, peak_use=use.max(axis=0),
                                rms_use=rms / motor.rated_torque, speed_use=wm.max(axis=0) / motor.max_speed,
                                peak_torque=tm.max(axis=0), rms_torque=rms, peak_speed=wm.max(axis=0), torques=tq))
    out.sort(key=lambda f: (not f.fits, -f.margin))
    return out


# -- the motors file ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class MotorCatalogue:
    """A motors file: the ``motors``, the candidate ``gear_ratios`` (None: the dynamics' own), the
    ``drive`` (friction and efficiency; its ratio and inertia are placeholders) and the
    ``gearbox_inertia`` (kg m^2, motor side; None: the dynamics')."""

    motors: list[Motor]
    gear_ratios: Optional[list[NDArray[np.float64]]]
    drive: Drive
    gearbox_inertia: Optional[NDArray[np.float64]]


_DRIVE_KEYS = {"gear_ratios": "candidate gear ratios (motor turns per arm turn)",
               "efficiency": "gearbox efficiency (0, 1]", "viscous": "viscous joint friction, N m s/rad",
               "coulomb": "Coulomb joint friction, N m", "gearbox_inertia_kg_cm2": "gearbox inertia, motor side"}
_MOTOR_KEYS = {"name": "", "source": "", "rated_torque": "N m", "peak_torque": "N m", "rated_speed_rpm": "rpm",
               "max_speed_rpm": "rpm", "rotor_inertia_kg_cm2": "kg cm^2", "corner_speed_rpm": "rpm",
               "peak_torque_at_max_speed": "N m"}
_MOTOR_REQUIRED = ("name", "rated_torque", "peak_torque", "rated_speed_rpm", "max_speed_rpm")


def _motor_lines(text: str) -> list[int]:
    """The line of each ``[[motors]]`` header."""
    return [k for k, line in enumerate(text.splitlines(), start=1) if line.strip().replace(" ", "") == "[[motors]]"]


def loads_motors(text: str, path: str = "<string>") -> MotorCatalogue:
    """A :class:`MotorCatalogue` from the text of a motors file (``examples/motors.toml``;
    docs/DYNAMICS.md, "Drives"). Errors name the file, the line and the key."""
    from ..limits import check_text
    from ..robotfile import check_toml, key_lines

    try:  # Python >= 3.11
        import tomllib as toml
    except ModuleNotFoundError:  # pragma: no cover - Python 3.10
        import tomli as toml  # type: ignore[no-redef]
    check_text(text, path)
    check_toml(text, path)
    try:
        doc = toml.loads(text)
    except toml.TOMLDecodeError as e:
        raise InputError(f"{path}: TOML syntax error: {e}") from None
    try:
        lines = key_lines(text)
    except Exception:  # noqa: BLE001 - line numbers are a courtesy; the parser has accepted the text
        lines = {}
    headers = _motor_lines(text)

    def where(*key: str, motor: Optional[int] = None) -> str:
        line = headers[motor] if motor is not None and motor < len(headers) else lines.get(tuple(key))
        return f"{path}:{line}: {'.'.join(key)}" if line else f"{path}: {'.'.join(key)}"

    unknown = sorted(set(doc) - {"drives", "motors"})
    if unknown:
        raise InputError(f"{where(unknown[0])}: unknown key; a motors file holds a [drives] table and [[motors]]")
    drives = doc.get("drives", {})
    if not isinstance(drives, dict):
        raise InputError(f"{where('drives')}: must be a table")
    for k in drives:
        if k not in _DRIVE_KEYS:
            raise InputError(f"{where('drives', k)}: unknown key; the keys are {', '.join(_DRIVE_KEYS)}")
    try:
        ratios = None
        if "gear_ratios" in drives:
            value = drives["gear_ratios"]
            if not isinstance(value, list) or not value:
                raise InputError("must be a list of ratios (each a number, or three: one per leg)")
            ratios = [_per_leg(r, "gear ratio", "motor turns per arm turn", positive=True) for r in value]
    except InputError as e:
        raise InputError(f"{where('drives', 'gear_ratios')}: {e}") from None
    kw: dict[str, Any] = {}
    for key in ("efficiency", "viscous", "coulomb"):
        if key in drives:
            kw[key] = drives[key]
    try:
        drive = Drive(**kw)
    except InputError as e:
        key = next((k for k in kw if str(e).startswith(k)), "efficiency")
        raise InputError(f"{where('drives', key)}: {e}") from None
    gearbox = None
    if "gearbox_inertia_kg_cm2" in drives:
        try:
            gearbox = _per_leg(drives["gearbox_inertia_kg_cm2"], "gearbox_inertia_kg_cm2", "kg cm^2") * KG_CM2
        except InputError as e:
            raise InputError(f"{where('drives', 'gearbox_inertia_kg_cm2')}: {e}") from None
    entries = doc.get("motors")
    if not isinstance(entries, list) or not entries:
        raise InputError(f"{where('motors')}: a motors file needs at least one [[motors]] table")
    motors = []
    for k, entry in enumerate(entries):
        if not isinstance(entry, dict):
            raise InputError(f"{where('motors', motor=k)}: each motor must be a [[motors]] table")
        for key in entry:
            if key not in _MOTOR_KEYS:
                raise InputError(f"{where('motors', key, motor=k)}: unknown key (motor {k + 1}); the keys are "
                                 f"{', '.join(_MOTOR_KEYS)}")
        for key in _MOTOR_REQUIRED:
            if key not in entry:
                raise InputError(f"{where('motors', key, motor=k)}: motor {k + 1} needs {key}")
        name, source = entry["name"], entry.get("source", "")
        if not isinstance(name, str) or not isinstance(source, str):
            raise InputError(f"{where('motors', 'name', motor=k)}: name and source must be strings (motor {k + 1})")

        def scaled(key: str, factor: float) -> Optional[float]:
            if key not in entry:
                return None
            v = entry[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)) or v < 0 \
                    or (v == 0 and key in _MOTOR_REQUIRED):
                sign = "> 0" if key in _MOTOR_REQUIRED else ">= 0"
                raise InputError(f"{where('motors', key, motor=k)}: must be a finite number {sign} "
                                 f"({_MOTOR_KEYS[key]}), got {v!r} (motor {name!r})")
            return float(v) * factor

        def required(key: str, factor: float) -> float:
            value = scaled(key, factor)
            assert value is not None  # the required keys are there (checked above)
            return value
        try:
            motors.append(Motor(name=name, source=source, rated_torque=required("rated_torque", 1.0),
                                peak_torque=required("peak_torque", 1.0), rated_speed=required("rated_speed_rpm", RPM),
                                max_speed=required("max_speed_rpm", RPM),
                                rotor_inertia=scaled("rotor_inertia_kg_cm2", KG_CM2) or 0.0,
                                corner_speed=scaled("corner_speed_rpm", RPM),
                                peak_torque_at_max_speed=scaled("peak_torque_at_max_speed", 1.0)))
        except InputError as e:  # a relation between the ratings, in SI (rad/s for the speeds)
            raise InputError(f"{where('motors', motor=k)}: {e}") from None
    return MotorCatalogue(motors=motors, gear_ratios=ratios, drive=drive, gearbox_inertia=gearbox)


def load_motors(path: Union[str, "os.PathLike[str]"]) -> MotorCatalogue:
    """:func:`loads_motors` of a file."""
    return loads_motors(read_text(path), os.fspath(path))


def catalogue_fits(robot: Delta, params: DynamicParams, trajectory: Trajectory, catalogue: MotorCatalogue,
                   branch: BranchLike = "out") -> list[MotorFit]:
    """:func:`fit_motors` with a catalogue's motors, ratios, drive and gearbox inertia."""
    ratios: Optional[Sequence[object]] = catalogue.gear_ratios
    return fit_motors(robot, params, trajectory, catalogue.motors, drive=catalogue.drive, gear_ratios=ratios,
                      gearbox_inertia=catalogue.gearbox_inertia, branch=branch)

