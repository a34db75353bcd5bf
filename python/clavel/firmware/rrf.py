"""RepRapFirmware's rotary delta (``M669 K10``): its config.g read and written, the robot it
describes, its convention of poses and its workspace settings.

============================  =================================================================
robot                         :func:`read_rrf` (the M669 K10 parameters, :class:`RRFConfig`),
                              :func:`from_rrf` (the robot and tower A's bearing height),
                              :func:`to_rrf` (the M669 K10 line of a robot)
poses                         :data:`CONVENTION` (``--convention rrf``: the bed frame, turned by
                              +150 degrees; towers A, B, C are clavel's legs 1, 2, 3)
workspace                     :func:`workspace_settings` (``M669 B`` and ``M208`` Z limits)
robot files                   :data:`FILE_FORMAT` (a config.g with ``M669 K10`` is a robot file)
============================  =================================================================

RRF's delta radius ``R`` is R - r, as Klipper's shoulder_radius; per-tower arm lengths, rod
lengths and bearing heights give a robot as built, and the arm angles ``A`` every leg's actuator
range. What RRF cannot express is written as the nominal or left out, with a
:class:`~clavel.conventions.DroppedParameterWarning` each.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import warnings
from dataclasses import dataclass
from decimal import Decimal
from typing import Any, Optional, Union

import numpy as np

from .._convert import EXACT, Exact, decimal_of, mm_text, positive_number, warn_dropped
from .._files import source_text
from ..conventions import Convention
from ..legs import JointLimits, Leg
from ..robot import Delta
from ..robotfile import FileFormat, LegDifference, decimal_text, deg_to_rad, exact_leg_angle, rad_to_deg_text
from ..robotfile.numbers import parse_decimal
from ._shared import (promise, DECIMAL, FirmwareConfigError, FirmwareWarning, bed_cylinder, check_shape, firmware_leg_angles,
                      radius_difference)
from .klipper import KlipperRobot

__all__ = ["RRFConfig", "RRF_TOWER_ANGLES_DEG", "RRF_DEFAULTS", "read_rrf", "from_rrf", "to_rrf", "CONVENTION",
           "workspace_settings", "FILE_FORMAT", "forward_transform", "worst_forward_error_mm", "warn_unequal_arms",
           "warn_past_ninety"]

#: RepRapFirmware's tower angles (degrees, bed frame) of towers A, B, C before its X, Y, Z corrections.
RRF_TOWER_ANGLES_DEG: tuple[float, float, float] = (-150.0, -30.0, 90.0)
#: RepRapFirmware's values of the M669 K10 parameters a config.g leaves out (mm, degrees).
RRF_DEFAULTS: dict[str, object] = {"U": (100.0,) * 3, "L": (200.0,) * 3, "H": (250.0,) * 3, "R": 50.0,
                                   "B": 80.0, "A": (-45.0, 45.0), "X": 0.0, "Y": 0.0, "Z": 0.0}
_RRF_TURN_DEG = 150  # p = Rz(+150 deg)(x, y, z - H) / 1000: tower A (-150 deg) is clavel's leg 0
_RRF_WORD = re.compile(r"([A-Za-z])\s*(\"[^\"]*\"|[-+0-9.eE:]*)")


@dataclass(frozen=True)
class RRFConfig:
    """The M669 K10 parameters of a RepRapFirmware config.g (mm, degrees), each per tower A, B, C
    where RRF takes three: ``U`` arm lengths, ``L`` rod lengths, ``H`` bearing heights above the
    bed, ``R`` delta radius (R - r), ``A`` (min, max) arm angles, ``B`` bed radius, ``X``, ``Y``,
    ``Z`` tower angle corrections; ``given``: the letters the file set (the others are RRF's
    defaults, :data:`RRF_DEFAULTS`). Also the M208 Z limits when the file sets them."""

    U: tuple[float, float, float]
    L: tuple[float, float, float]
    H: tuple[float, float, float]
    R: float
    A: tuple[float, float]
    B: float
    X: float = 0.0
    Y: float = 0.0
    Z: float = 0.0
    given: frozenset[str] = frozenset()
    z_min: Optional[float] = None
    z_max: Optional[float] = None


def read_rrf(source: Union[str, "os.PathLike[str]"], name: str | None = None) -> RRFConfig:
    """The rotary-delta settings of a RepRapFirmware config.g (its text, or a path to it): every
    ``M669`` line from the one with ``K10`` on (a later one changes what it gives), and ``M208``'s
    Z limits (``S1``: minimum). Comments (``;`` to the end of the line) are skipped. Raises
    :class:`FirmwareConfigError` naming the line and the parameter."""
    text, shown = source_text(source, name, "config.g")
    values: dict[str, object] = {}
    given: set[str] = set()
    z_min = z_max = None
    rotary = False
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        m = re.match(r"^([GM])([0-9]+)\b(.*)$", line, re.I)
        if not m:
            continue
        code, rest = m.group(1).upper() + m.group(2), m.group(3)
        words = [(w.group(1).upper(), w.group(2)) for w in _RRF_WORD.finditer(rest) if w.group(1)]
        if code == "M669":
            kinds = [v for k, v in words if k == "K"]
            if kinds:
                rotary = kinds[-1] == "10"
                if not rotary:
                    values.clear()
                    given.clear()
                    continue
            if not rotary:
                continue
            for letter, text_value in words:
                if letter not in RRF_DEFAULTS:
                    continue
                parts = text_value.split(":") if text_value else []
                count = 3 if letter in "ULH" else 2 if letter == "A" else 1
                field = f"M669.{letter}"

                def fail(detail: str) -> FirmwareConfigError:
                    return FirmwareConfigError(f"M669 {letter}: {detail}", shown, number, field)

                if not parts or any(not DECIMAL.fullmatch(p) for p in parts):
                    raise fail(f"{text_value!r} is not a number" + (" or a list a:b:c" if count == 3 else ""))
                if len(parts) not in ((1, count) if count == 3 else (count,)):
                    takes = ("one or three values" if count == 3 else "two values, min:max" if count == 2
                             else "one value")
                    raise fail(f"takes {takes} (got {len(parts)})")
                numbers = [Exact(float(p), "decimal", parse_decimal(p)) for p in parts]
                if not all(math.isfinite(v) for v in numbers):
                    raise fail(f"must be finite (got {text_value})")
                if letter in "ULHRB" and any(v <= 0 for v in numbers):
                    raise fail(f"must be positive (got {text_value} mm)")
                if letter == "A" and not numbers[0] < numbers[1]:
                    raise fail(f"the minimum must be below the maximum (got {text_value} deg)")
                values[letter] = tuple(numbers) * (3 if count == 3 and len(numbers) == 1 else 1) if count > 1 \
                    else numbers[0]
                given.add(letter)
        elif code == "M208":
            zs = [v for k, v in words if k == "Z"]
            if zs and zs[-1]:
                parts = zs[-1].split(":")
                if len(parts) > 2 or not all(re.fullmatch(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)", p) for p in parts):
                    raise FirmwareConfigError(f"M208 Z: {zs[-1]!r} is not a number or min:max", shown, number,
                                              "M208.Z")
                low = any(k == "S" and v == "1" for k, v in words)
                if len(parts) == 2:
                    z_min, z_max = float(parts[0]), float(parts[1])
                elif low:
                    z_min = float(parts[0])
                else:
                    z_max = float(parts[0])
    if not rotary:
        raise FirmwareConfigError("no M669 K10 line: not a RepRapFirmware rotary delta (kinematics K10)", shown)
    merged: dict[str, Any] = {k: values.get(k, v) for k, v in RRF_DEFAULTS.items()}  # numbers and tuples of them
    return RRFConfig(U=merged["U"], L=merged["L"], H=merged["H"], R=merged["R"], A=merged["A"],
                     B=merged["B"], X=merged["X"], Y=merged["Y"], Z=merged["Z"], given=frozenset(given),
                     z_min=z_min, z_max=z_max)


def from_rrf(source: Union[str, "os.PathLike[str]", RRFConfig], platform_radius: float | None = None) -> KlipperRobot:
    """The robot of a RepRapFirmware rotary delta (config.g text, path, or an :class:`RRFConfig`):
    ``robot, bearing_height_mm = from_rrf(cfg)``.

    RRF's delta radius ``R`` is R - r, as Klipper's shoulder_radius (r: ``platform_radius``, metres,
    default R/1000 as there). Tower i's leg angle is its tower angle plus 150 degrees (towers A, B,
    C at -150, -30, 90 degrees plus the corrections X, Y, Z are clavel's legs 0, 1, 2 at 0, 120,
    240 degrees in the frame turned by +150 degrees). Per-tower arm lengths, rod lengths and
    bearing heights give a robot as built (a bearing height other than tower A's is that shoulder
    moved along z); the arm angles ``A`` (min, max), when the file gives them, are every leg's
    actuator range. Returns the bearing height of tower A (mm), the frame's z offset."""
    cfg = source if isinstance(source, RRFConfig) else read_rrf(source)
    difference = decimal_of(cfg.R).scaleb(-3, EXACT)
    r = float(difference) if platform_radius is None else positive_number(platform_radius, "platform_radius", "m")
    R = float(EXACT.add(Decimal(repr(r)), difference))
    corrections = (cfg.X, cfg.Y, cfg.Z)
    legs = tuple(deg_to_rad(EXACT.add(EXACT.add(Decimal(repr(t)), decimal_of(c)), _RRF_TURN_DEG))
                 for t, c in zip(RRF_TOWER_ANGLES_DEG, corrections))
    upper = [float(decimal_of(v).scaleb(-3, EXACT)) for v in cfg.U]
    lower = [float(decimal_of(v).scaleb(-3, EXACT)) for v in cfg.L]
    rise = [float(EXACT.subtract(decimal_of(h), decimal_of(cfg.H[0])).scaleb(-3, EXACT)) for h in cfg.H]
    limits = None
    if "A" in cfg.given:
        limits = JointLimits(actuator=(deg_to_rad(decimal_of(cfg.A[0])), deg_to_rad(decimal_of(cfg.A[1]))))
    robot = Delta(base_radius=R, platform_radius=r, upper_arm=upper[0], forearm=lower[0], leg_angles=legs)
    if len(set(upper)) > 1 or len(set(lower)) > 1 or any(rise):
        built = []
        for a, b, phi, dz in zip(upper, lower, legs, rise):
            leg = Leg.ideal(R, r, a, b, phi)
            if dz:
                leg = dataclasses.replace(leg, shoulder=(leg.shoulder[0], leg.shoulder[1], dz))
            built.append(leg)
        robot = Delta.from_legs(built, nominal=robot)
    if limits is not None:
        robot = robot.with_limits(limits)
    return KlipperRobot(robot, float(cfg.H[0]))


def _shoulder_rise(robot: Delta, i: int) -> float | None:
    """The height of leg i's shoulder above the nominal's, when that is all that differs in it
    besides its arm lengths (RRF's per-tower bearing height); else None."""
    leg, nominal = robot.legs[i], robot.nominal
    phi = exact_leg_angle(robot, i) if robot.legs[i].shoulder[2] == 0.0 else None
    for angle in ([phi] if phi is not None else []) + [nominal.leg_angles[i]]:
        ideal = Leg.ideal(nominal.base_radius, nominal.platform_radius, leg.upper_arm, leg.forearm, angle)
        moved = dataclasses.replace(ideal, shoulder=(ideal.shoulder[0], ideal.shoulder[1], leg.shoulder[2]))
        if moved == leg:
            return leg.shoulder[2]
    return None


def to_rrf(robot: Delta, bearing_height_mm: float, bed_radius_mm: float | None = None) -> str:
    """The M669 K10 line of ``robot`` for a RepRapFirmware config.g (mm, degrees): U, L, H per
    tower, R = R - r, the tower angle corrections X, Y, Z (the leg angles minus 0, 120, 240
    degrees), the arm angles A when every leg has the same finite actuator range, and B (the bed
    radius) when given. Every number is written exactly, so that :func:`from_rrf` reads the robot
    back bit for bit. What RRF cannot express (per-leg radii, joint offsets other than a
    shoulder's height, axis tilts, encoder zeros, cones, per-leg actuator ranges) is written as
    the nominal or left out, with a :class:`~clavel.conventions.DroppedParameterWarning` each, as
    :func:`~clavel.firmware.klipper.to_klipper`."""
    h = positive_number(bearing_height_mm, "bearing_height_mm", "mm")
    difference = radius_difference(robot, "RepRapFirmware needs R")
    angles_rad = firmware_leg_angles(robot)
    rises = [0.0, 0.0, 0.0]
    if not robot.is_ideal:
        for i in range(3):
            rise = _shoulder_rise(robot, i)
            if rise is not None:
                rises[i] = rise
    lo_hi = None
    lim = robot.limits
    if lim is not None and lim.actuator is not None and len(set(lim.actuator)) == 1:
        lo, hi = lim.actuator[0]
        if math.isfinite(lo) and math.isfinite(hi):
            lo_hi = (lo, hi)

    def rise_kept(d: LegDifference) -> bool:
        return d.field in ("shoulder_offset", "shoulder") and rises[d.leg - 1] != 0.0

    warn_dropped(robot, "rrf", "RepRapFirmware's rotary delta (M669 K10)", "mm",
                 expressible=("upper_arm", "forearm", "leg_angle"), kept=rise_kept,
                 limits_kept=lambda leg, field, value: lo_hi is not None and field == "actuator_range")
    warn_unequal_arms(robot)

    def trim(text: str) -> str:
        return text[:-2] if text.endswith(".0") else text

    def per(values: list[str]) -> str:
        return values[0] if len(set(values)) == 1 else ":".join(values)

    heights = [trim(decimal_text(EXACT.add(Decimal(repr(float(h))), Decimal(repr(z)).scaleb(3, EXACT))))
               for z in rises]
    corrections = []
    for phi, nominal_deg in zip(angles_rad, (0, 120, 240)):
        c = EXACT.subtract(Decimal(rad_to_deg_text(phi)), nominal_deg)
        c = EXACT.subtract(c, 360) if c > 180 else EXACT.add(c, 360) if c <= -180 else c
        corrections.append(trim(decimal_text(c)))
    words = ["M669", "K10",
             "U" + per([trim(mm_text(leg.upper_arm)) for leg in robot.legs]),
             "L" + per([trim(mm_text(leg.forearm)) for leg in robot.legs]),
             "H" + per(heights),
             "R" + trim(decimal_text(difference.scaleb(3, EXACT)))]
    if lo_hi is not None:
        words.append(f"A{trim(rad_to_deg_text(lo_hi[0]))}:{trim(rad_to_deg_text(lo_hi[1]))}")
    if bed_radius_mm is not None:
        words.append("B" + trim(decimal_text(Decimal(repr(float(bed_radius_mm))))))
    if any(c != "0" for c in corrections):
        words += [f"{axis}{c}" for axis, c in zip("XYZ", corrections)]
    return ("; The kinematic settings of a rotary Delta robot for RepRapFirmware's config.g, written by clavel\n"
            "; (lengths in mm, angles in degrees; M669 K10: rotary delta kinematics).\n" + " ".join(words) + "\n")


#: RepRapFirmware's convention of poses: its bed frame (z up from the bed), turned by +150 degrees.
CONVENTION = Convention("rrf", "RepRapFirmware", _RRF_TURN_DEG, 1, (0, 1, 2), True, ("A", "B", "C"))


def workspace_settings(cylinder: Any, shoulder_height_mm: float | None, robot: Delta | None = None) -> str:
    """The inscribed cylinder (``clavel.analysis.inscribed_cylinder``: clavel's frame, metres) as
    RepRapFirmware's bed radius ``M669 K10 B`` and ``M208`` Z limits, in the bed frame of
    shoulders ``shoulder_height_mm`` above the bed; rounded inward to 0.001 mm
    (:func:`clavel.firmware.workspace_settings`). With ``robot`` of unequal arms, a comment and a
    warning say how far RRF's forward transform is off over the cylinder's certified envelope
    (:func:`warn_unequal_arms`)."""
    check_shape("rrf", cylinder, "cylinder")
    radius, z_lo, z_hi = bed_cylinder("rrf", cylinder, shoulder_height_mm)
    note = ""
    if robot is not None:
        worst = warn_unequal_arms(robot, getattr(cylinder, "envelope", None))
        if worst > 0.0:
            note = (f"; RRF's forward transform (tower A's arm length for every elbow) is off by up to {worst:.3g} mm "
                    "in this envelope\n")
    return note + ("; Workspace limits from clavel's inscribed cylinder (bed frame, mm): every point of the\n"
            f"; cylinder of radius {radius} mm from z = {z_lo} to z = {z_hi} mm is {promise(cylinder)}.\n"
            f"M669 K10 B{radius}          ; the bed radius\n"
            f"M208 S1 Z{z_lo}             ; the lowest z\n"
            f"M208 S0 Z{z_hi}             ; the highest z\n")


# -- where RepRapFirmware computes this robot otherwise than clavel ------------------------------
def forward_transform(robot: Delta, theta1: Any, arm_a_for_all: bool = True) -> np.ndarray:
    """RepRapFirmware's ``ForwardTransform`` of clavel's theta1 (rad, (..., 3), legs = towers A,
    B, C), as its source computes it (in double precision): the elbows' x and y with each tower's
    arm length, their heights with tower A's (``armLengths[DELTA_A_AXIS]`` for every elbow), the
    three rods' spheres met below; the result in clavel's frame, m (..., 3). Equal to clavel's
    direct kinematics when the arms are equal (the rest of RRF's model is clavel's: R - r, per-tower
    rods and bearing heights). NaN where the spheres do not meet. ``arm_a_for_all=False``: each
    elbow's height with its own arm (the transform corrected)."""
    t = np.asarray(theta1, dtype=np.float64)
    nominal = robot.nominal
    reach = nominal.base_radius - nominal.platform_radius
    arm_a = robot.legs[0].upper_arm
    centres = np.empty(t.shape[:-1] + (3, 3))
    for i, leg in enumerate(robot.legs):
        phi = nominal.leg_angles[i]
        horizontal = reach + leg.upper_arm * np.cos(t[..., i])
        centres[..., i, 0] = horizontal * math.cos(phi)
        centres[..., i, 1] = horizontal * math.sin(phi)
        centres[..., i, 2] = leg.shoulder[2] + (arm_a if arm_a_for_all else leg.upper_arm) * np.sin(t[..., i])
    rods = np.array([leg.forearm for leg in robot.legs])
    return _spheres_below(centres, rods)


def _spheres_below(c: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """The lower common point of three spheres (centres (..., 3, 3), radii (3,)), by the plane of
    their centres (the lower along z); NaN where they do not meet."""
    s1, s2, s3 = c[..., 0, :], c[..., 1, :], c[..., 2, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.linalg.norm(s2 - s1, axis=-1)
        ex = (s2 - s1) / d[..., None]
        i = np.sum(ex * (s3 - s1), -1)
        ey = s3 - s1 - i[..., None] * ex
        j = np.linalg.norm(ey, axis=-1)
        ey = ey / j[..., None]
        ez = np.cross(ex, ey)
        ez = ez * np.where(ez[..., 2] < 0, -1.0, 1.0)[..., None]
        x = (radii[0] ** 2 - radii[1] ** 2 + d ** 2) / (2 * d)
        y = (radii[0] ** 2 - radii[2] ** 2 + i ** 2 + j ** 2) / (2 * j) - i * x / j
        h = np.sqrt(radii[0] ** 2 - x ** 2 - y ** 2)
    point: np.ndarray = s1 + x[..., None] * ex + y[..., None] * ey - h[..., None] * ez
    return point


def _sample_points(robot: Delta, env: Any = None, count: int = 20000) -> np.ndarray:
    """Points (N, 3), m, clavel's frame: of the certified envelope ``env`` (a regular grid of its
    bounding box kept where ``env.contains``), or without one, of the robot's reachable poses with
    singularity measure >= MEASURE_MIN (a grid about the z axis over its reach)."""
    from ..analysis.envelope import MEASURE_MIN

    side = max(8, round(count ** (1 / 3)))
    if env is not None:
        good = env.rout > env.rin
        if not good.any():
            return np.zeros((0, 3))
        rho = float(np.max(np.where(good, env.rout, 0.0)))
        z_lo, z_hi = float(env.z0), float(env.z0 + env.slabs * env.dz)
    else:
        n = robot.nominal
        rho = n.base_radius + n.upper_arm + n.forearm - n.platform_radius
        z_lo, z_hi = -(n.upper_arm + n.forearm), 0.0
    g = np.linspace(-rho, rho, side)
    q = np.stack(np.meshgrid(g, g, np.linspace(z_lo, z_hi, side), indexing="ij"), -1).reshape(-1, 3)
    if env is not None:
        keep: np.ndarray = np.asarray(env.contains(q), bool)
    else:
        result = robot.analyse(q, "out")
        with np.errstate(invalid="ignore"):
            keep = (np.asarray(result.status) == 0) & (np.asarray(result.measure) >= MEASURE_MIN)
    points: np.ndarray = q[keep]
    return points


def worst_forward_error_mm(robot: Delta, env: Any = None) -> tuple[float, np.ndarray | None]:
    """How far RepRapFirmware's ``ForwardTransform`` (:func:`forward_transform`: tower A's arm
    length for every elbow's height) puts the head from where it is, at worst (mm), and where
    (clavel's frame, m; None with no point): over the certified envelope ``env``
    (:func:`clavel.analysis.envelope`), or without one over the reachable poses of singularity
    measure >= MEASURE_MIN, on a grid of about 20,000 points. 0 when the arms are equal."""
    if len({leg.upper_arm for leg in robot.legs}) == 1:
        return 0.0, None
    p = _sample_points(robot, env)
    if not len(p):
        return 0.0, None
    theta = robot.ik(p, "out")
    with np.errstate(invalid="ignore"):
        # Only where RRF's choice of the lower intersection is the pose (the working volume):
        # elsewhere its transform is off whatever the arms.
        right = np.linalg.norm(forward_transform(robot, theta, False) - p, axis=-1) < 1e-9
        p, theta = p[right], theta[right]
        error = np.linalg.norm(forward_transform(robot, theta) - p, axis=-1) * 1000.0
    if not len(p):
        return 0.0, None
    if not np.isfinite(error).any():
        return math.inf, p[0]
    k = int(np.nanargmax(error))
    return float(error[k]), p[k]


def warn_unequal_arms(robot: Delta, env: Any = None, where: str = "") -> float:
    """A :class:`~clavel.firmware.FirmwareWarning` when the robot's arms are unequal: RRF's
    forward transform (the head's position it reports, and homing's and probing's) uses tower
    A's arm length for every elbow, off by up to the returned mm (:func:`worst_forward_error_mm`).
    Returns that (0 without a warning)."""
    worst, at = worst_forward_error_mm(robot, env)
    if worst > 0.0:
        over = "the certified envelope" if env is not None else "the reachable workspace (singularity measure >= 0.1)"
        arms = ":".join(f"{leg.upper_arm * 1000:g}" for leg in robot.legs)
        q = None if at is None else CONVENTION.p_to_position(at, 0.0) * 1000.0
        place = "" if q is None else f" (at x = {q[0]:.1f}, y = {q[1]:.1f} mm, {-q[2]:.1f} mm below the shoulders)"
        warnings.warn(FirmwareWarning(
            f"{where}RepRapFirmware's forward transform takes tower A's arm length for every elbow: with arms "
            f"U{arms} mm the positions it reports (after homing, probing, M114) are off by up to {worst:.3g} mm over "
            f"{over}{place}; its inverse (the moves) is right", "rrf", "M669.U", worst), stacklevel=3)
    return worst


def warn_past_ninety(theta1: Any) -> int:
    """A :class:`~clavel.firmware.FirmwareWarning` when an arm angle (clavel's theta1 = RRF's,
    rad, (..., 3)) is past +-90 degrees: RRF's inverse (``Transform``) takes an arcsine and
    returns another angle there, without refusing. Returns the number of such poses."""
    t = np.asarray(theta1, dtype=np.float64).reshape(-1, 3)
    with np.errstate(invalid="ignore"):
        past = np.abs(t) > math.pi / 2
    rows = np.flatnonzero(past.any(axis=-1))
    if len(rows):
        k = int(rows[0])
        leg = int(np.flatnonzero(past[k])[0])
        warnings.warn(FirmwareWarning(
            f"RepRapFirmware's inverse kinematics gives arm angles in -90..90 degrees only (an arcsine) and does not "
            f"refuse past them: at {len(rows)} of {len(t)} poses an arm is past it (the first: tower "
            f"{'ABC'[leg]} at {math.degrees(t[k, leg]):.2f} deg), where RRF would drive the arm to another angle",
            "rrf", "angle", float(math.degrees(t[k, leg])), (-90.0, 90.0)), stacklevel=3)
    return len(rows)


#: A config.g as a robot file (:mod:`clavel.robotfile.formats`): a line configuring a rotary delta,
#: ``M669 ... K10``. A G-code line in a text TOML cannot read: the error says what clavel reads.
#: Anchored at a line's start, never crossing a line ([ \t], not \s: a failed search stays linear).
_RRF_LINE = re.compile(r"^[ \t]*M669\b[^;\n]*\bK10\b", re.M | re.I)
_GCODE_LINE = re.compile(r"^[ \t]*[GM][0-9]+\b", re.M | re.I)


def _robot_file(text: str, path: str) -> tuple[Delta, tuple[str, str], float | None]:
    robot, height_mm = from_rrf(read_rrf(text, name=path))
    warn_unequal_arms(robot, where=f"{path}: ")
    return robot, ("mm", "deg"), height_mm


FILE_FORMAT = FileFormat("rrf", "a RepRapFirmware config.g (M669 K10)", lambda text: bool(_RRF_LINE.search(text)),
                         _robot_file, resembles=lambda text: bool(_GCODE_LINE.search(text)))
