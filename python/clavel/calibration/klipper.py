"""What a calibrated robot becomes in a Klipper ``rotary_delta`` printer.cfg, and what Klipper
cannot express.

Klipper's rotary delta (``klippy/kinematics/rotary_delta.py``) has, per stepper, the ``angle`` of
its arm's plane (30, 150, 270 degrees by default: clavel's leg angle + 30 degrees),
``upper_arm_length``, ``lower_arm_length`` and ``position_endstop`` (the nozzle's height at the
centre when the endstop triggers: the endstop angle), and for all three ``shoulder_radius``
(R - r) and ``shoulder_height`` (the shoulders above the bed). Its arms turn about horizontal
axes perpendicular to their planes, which pass through the z axis, all shoulders on one circle
and one height.

From each calibrated leg, with w_i = A_i - c_i (only this enters the kinematics) and the axis
k_i: the arm's plane has the horizontal direction u_i perpendicular to k_i; the leg's Klipper
angle is that of u_i; its radius w_i . u_i, its height w_i . z; its zero offset the angle of
the zero direction above u_i. Klipper takes the mean radius and height and each leg's angle,
lengths and endstop. What is left is listed: each leg's radius and height apart from the mean,
the shoulder off its arm's plane (w_i . k_i), the axis tilted out of the horizontal, and the
bed's slope (probe data) or the instrument's frame (positions in an unknown frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Protocol, Sequence

import numpy as np

from ..errors import InputError
from ..legs import Leg
from ..robot import Delta


class Fitted(Protocol):
    """What :func:`klipper_settings` reads of a :class:`~clavel.calibration.Calibration` (by what it
    has: clavel.calibration.fit builds on this module, for ``Calibration.klipper``)."""

    @property
    def robot(self) -> Delta: ...

    @property
    def start(self) -> Delta: ...

    @property
    def kind(self) -> str: ...

    def parameter(self, name: str) -> Any: ...

_STEPPERS = ("stepper_a", "stepper_b", "stepper_c")


@dataclass(frozen=True)
class KlipperLeg:
    """One leg read as Klipper's: ``angle`` (rad, clavel's leg angle, Klipper's minus 30 degrees),
    ``radius`` and ``height`` of w_i = A_i - c_i (m), ``axial`` (m, w_i along the axis),
    ``tilt`` (rad, the axis out of the horizontal), ``zero_offset`` (rad), ``upper_arm``,
    ``forearm`` (m)."""

    angle: float
    radius: float
    height: float
    axial: float
    tilt: float
    zero_offset: float
    upper_arm: float
    forearm: float


def klipper_legs(robot: Delta) -> list[KlipperLeg]:
    """The legs of ``robot`` read as Klipper's (module docs)."""
    out = []
    z = np.array([0.0, 0.0, 1.0])
    for leg in robot.legs:
        k = np.asarray(leg.axis, dtype=float)
        k /= np.linalg.norm(k)
        kh = np.array([k[0], k[1], 0.0])
        if np.linalg.norm(kh) < 1e-9:
            raise InputError("an actuator axis is vertical: Klipper's rotary delta cannot express this robot")
        kh /= np.linalg.norm(kh)
        u = np.cross(-kh, z)  # the arm's plane, horizontal outward (-k x z: u for the paper's leg)
        up = np.cross(u, -k)  # in the arm's plane, perpendicular to u (z for the paper's leg)
        w = np.asarray(leg.shoulder) - np.asarray(leg.platform_joint)
        zd = np.asarray(leg.zero_direction, dtype=float)
        out.append(KlipperLeg(angle=math.atan2(u[1], u[0]), radius=float(w @ u), height=float(w[2]),
                              axial=float(w @ kh), tilt=math.asin(max(-1.0, min(1.0, float(k[2])))),
                              zero_offset=math.atan2(float(zd @ up), float(zd @ u)), upper_arm=leg.upper_arm,
                              forearm=leg.forearm))
    return out


def klipper_robot(legs: Sequence[KlipperLeg], radius: float, height: float, nominal: Delta) -> Delta:
    """The robot Klipper's numbers describe (its base frame that of the calibrated robot)."""
    r = nominal.platform_radius
    built = []
    for kl in legs:
        u = np.array([math.cos(kl.angle), math.sin(kl.angle), 0.0])
        built.append(Leg(shoulder=tuple((radius + r) * u + np.array([0.0, 0.0, height])),
                         axis=(math.sin(kl.angle), -math.cos(kl.angle), 0.0), zero_direction=tuple(u),
                         upper_arm=kl.upper_arm, forearm=kl.forearm, platform_joint=tuple(r * u)))
    return Delta.from_legs(built, nominal=nominal)


@dataclass(frozen=True)
class KlipperSettings:
    """``settings``: option (e.g. ``"[stepper_a] angle"``) -> value (mm or degrees);
    ``text``: the printer.cfg lines (every number by :func:`klipper_number`); ``not_expressible``:
    what of the calibrated robot Klipper cannot hold (sentences with the values); ``notes``: what
    was needed and not given; ``dropped``: ``not_expressible`` as (leg or None, field, value in
    m, rad or m/m, sentence)."""

    settings: dict[str, float]
    text: str
    not_expressible: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    dropped: list[tuple[Optional[int], str, float, str]] = field(default_factory=list)


def _deg(x: float) -> float:
    return math.degrees(x)


def klipper_number(value: float) -> str:
    """A Klipper setting's text: six decimals (1 nm in mm, 1e-6 degree), trailing zeros dropped
    but one ("33.9", "150.0", "29.990339"). Far below what a printer can hold, and every decimal
    of up to six places (as an owner writes them) comes back as written."""
    text = f"{float(value):.6f}".rstrip("0")
    text = text + "0" if text.endswith(".") else text
    return "0.0" if text == "-0.0" else text


def klipper_settings(result: "Fitted | Delta", shoulder_height_mm: Optional[float] = None,
                     position_endstop_mm: Optional[Sequence[float]] = None,
                     current: Any = None) -> KlipperSettings:
    """The Klipper settings of a :class:`~clavel.calibration.Calibration` (or of a robot).

    ``shoulder_height_mm``: the shoulders' height above the bed (mm), which places the bed in the
    starting robot's frame (z = -shoulder_height); probe data give the bed themselves. For a
    calibration it is the printer.cfg's current value; for a robot, its own (the ``[firmware]``
    shoulder_height of a calibrated robot file).
    ``current``: the printer.cfg being updated (a :class:`~clavel.firmware.klipper.KlipperConfig`):
    its ``position_endstop`` (unless ``position_endstop_mm`` is given), its ``shoulder_height``
    and its robot (the model Klipper derived the endstop angles with) and its
    ``minimum_z_position`` (kept). ``position_endstop_mm``: the current ``position_endstop`` of
    stepper_a, b, c. With them (and the bed) the new endstops are computed (the endstop angle
    Klipper derives from the old model, corrected by the fitted zero offset, and put back through
    the new model); without, the zero offsets are given as endstop-angle corrections.
    The old model is ``current``'s robot, else the calibration's starting robot (a robot's
    nominal robot).
    """
    calibration = None if isinstance(result, Delta) else result
    robot = result if isinstance(result, Delta) else result.robot
    start = robot.nominal if isinstance(result, Delta) else result.start
    old_height = shoulder_height_mm
    minimum_z = None
    if current is not None:
        start = current.robot()  # the KlipperConfig's own robot (no import of the firmware's module here)
        old_height = float(current.shoulder_height_mm)
        if position_endstop_mm is None and current.position_endstop_mm is not None:
            position_endstop_mm = [float(x) for x in current.position_endstop_mm]
        if shoulder_height_mm is None:
            shoulder_height_mm = old_height
        if current.minimum_z_position_mm is not None:
            minimum_z = float(current.minimum_z_position_mm)
    legs = klipper_legs(robot)
    start_legs = klipper_legs(start)
    start_height = float(np.mean([kl.height for kl in start_legs]))
    radius = float(np.mean([kl.radius for kl in legs]))
    height = float(np.mean([kl.height for kl in legs]))
    notes: list[str] = []
    bed_z = None
    kind = None if calibration is None else calibration.kind
    if calibration is not None and kind == "probe":
        bed_z = calibration.parameter("plane.height").value
    elif shoulder_height_mm is not None:
        bed_z = (start_height if calibration is not None else 0.0) - shoulder_height_mm / 1e3
    settings: dict[str, float] = {"[printer] shoulder_radius": 1e3 * radius}
    if bed_z is not None:
        settings["[printer] shoulder_height"] = 1e3 * (height - bed_z)
    else:
        notes.append(f"shoulder_height: add {klipper_number(1e3 * (height - start_height))} mm to the current "
                     f"value (give the current shoulder_height, or probe data, for the number itself)")
    if minimum_z is not None:
        settings["[printer] minimum_z_position"] = minimum_z
    for s, kl in zip(_STEPPERS, legs):
        settings[f"[{s}] angle"] = (_deg(kl.angle) + 30.0) % 360.0
        settings[f"[{s}] upper_arm_length"] = 1e3 * kl.upper_arm
        settings[f"[{s}] lower_arm_length"] = 1e3 * kl.forearm
    corrections = [kl.zero_offset - ks.zero_offset for kl, ks in zip(legs, start_legs)]
    if position_endstop_mm is not None and bed_z is not None and old_height is not None:
        pe = [float(x) for x in position_endstop_mm]
        if len(pe) != 3:
            raise InputError(f"position_endstop_mm must be three values (stepper_a, b, c), got {len(pe)}")
        kin = klipper_robot(legs, radius, height, robot.nominal)
        for i, (s, x) in enumerate(zip(_STEPPERS, pe)):
            if all(abs(c) < 1e-15 for c in corrections) and calibration is None and current is None:
                settings[f"[{s}] position_endstop"] = x  # nothing to correct
                continue
            # The endstop angle Klipper computes from the old model, and its true value.
            p_old = np.array([0.0, 0.0, x / 1e3 - old_height / 1e3 + start_height])
            theta_old, status = start.ik(p_old[None], return_status=True)
            if status[0] != 0:
                raise InputError(f"[{s}] position_endstop = {x} mm with shoulder_height = {old_height} mm "
                                 f"is not a height the starting robot reaches at the centre")
            target = float(theta_old[0, i]) + corrections[i]
            settings[f"[{s}] position_endstop"] = 1e3 * (_endstop_height(kin, i, target, p_old[2]) - bed_z)
    else:
        for s, c in zip(_STEPPERS, corrections):
            notes.append(f"[{s}] endstop angle: {_deg(c):+.6f} deg (the arm is that much higher than Klipper thinks "
                         f"at the endstop; give the current position_endstop and shoulder_height (or the "
                         f"printer.cfg) for the new position_endstop)")
    dropped: list[tuple[Optional[int], str, float, str]] = []
    for i, kl in enumerate(legs):
        n = i + 1
        for fld, what, value in (
                ("shoulder_radius", f"leg{n}: shoulder radius {1e3 * (kl.radius - radius):+.4f} mm from the common "
                                    f"shoulder_radius", kl.radius - radius),
                ("shoulder_height", f"leg{n}: shoulder height {1e3 * (kl.height - height):+.4f} mm from the common "
                                    f"shoulder_height", kl.height - height),
                ("shoulder_axial", f"leg{n}: shoulder {1e3 * kl.axial:+.4f} mm along its axis, off the arm's plane "
                                   f"through the z axis", kl.axial),
                ("axis_tilt", f"leg{n}: actuator axis tilted {_deg(kl.tilt):+.5f} deg out of the horizontal",
                 kl.tilt)):
            if abs(value) > 1e-7:
                dropped.append((n, fld, value, what))
    if calibration is not None and kind == "probe":
        sx, sy = calibration.parameter("plane.slope.x").value, calibration.parameter("plane.slope.y").value
        if abs(sx) > 1e-7 or abs(sy) > 1e-7:
            dropped.append((None, "bed_slope", math.hypot(sx, sy),
                            f"the bed's slope: {1e3 * sx:+.4f} mm/m along x, {1e3 * sy:+.4f} mm/m along y (clavel's "
                            f"base frame; level the bed, or let bed_mesh take it)"))
    if kind == "positions" and any(p.name.startswith("frame.") for p in getattr(result, "frame", [])):
        notes.append("the instrument's frame (x_measured = R p + t) is not a robot setting")
    sections: dict[str, list[str]] = {"printer": ["kinematics: rotary_delta"]}
    for key, value in settings.items():
        section, option = key[1:].split("] ")
        sections.setdefault(section, []).append(f"{option}: {klipper_number(value)}")
    lines = ["# The Klipper settings of a rotary Delta robot, written by clavel (mm, degrees).",
             "# Merge them into printer.cfg: the other settings of these sections are not included."]
    for section, options in sections.items():
        lines += [f"[{section}]"] + options + [""]
    lines[-1:] = []
    return KlipperSettings(settings=settings, text="\n".join(lines) + "\n", not_expressible=[d[3] for d in dropped],
                           notes=notes, dropped=dropped)


def _endstop_height(robot: Delta, leg: int, theta: float, z0: float) -> float:
    """The z (m) on the robot's z axis where leg ``leg`` is at theta1 = ``theta`` (rad), the
    crossing nearest ``z0`` of a scan along the axis, refined by Brent's method."""
    from scipy.optimize import brentq

    reach = robot.reach
    zs = np.linspace(-reach, reach, 4001)
    t, status = robot.ik(np.stack([np.zeros_like(zs), np.zeros_like(zs), zs], axis=1), return_status=True)
    g = np.where(status == 0, t[:, leg] - theta, np.nan)
    cross = np.flatnonzero(np.isfinite(g[:-1]) & np.isfinite(g[1:]) & (g[:-1] * g[1:] <= 0))
    if cross.size == 0:
        raise InputError("no nozzle height on the z axis gives the corrected endstop angle of "
                         f"stepper_{'abc'[leg]}: check position_endstop and shoulder_height")
    k = int(cross[np.argmin(np.abs(zs[cross] - z0))])

    def f(z: float) -> float:
        return float(robot.ik(np.array([0.0, 0.0, z]))[leg]) - theta

    return float(brentq(f, zs[k], zs[k + 1], xtol=1e-13))
