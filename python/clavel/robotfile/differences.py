"""A robot as built read in the robot file's terms: how each leg differs from the nominal robot's
(:func:`leg_differences`), the build errors that take one leg to another (:func:`leg_deviations`),
and a difference's value as people read it (:func:`quantity_text`)."""

from __future__ import annotations

import math
from typing import Any, Callable, Iterable, NamedTuple

import numpy as np

from ..legs import Leg, Vec3
from ..robot import Delta
from .numbers import LENGTH_UNITS, rad_to_deg_text
from .schema import _VECTORS, LEG_FIELDS

__all__ = ["DIFFERENCE_TOLERANCE", "LegDifference", "leg_deviations", "leg_differences", "exact_leg_angle",
           "quantity_text"]

#: Differences smaller than this, relative to the robot's largest dimension (lengths) or in
#: radians (angles), are rounding, not build errors: :func:`leg_differences` leaves them out.
DIFFERENCE_TOLERANCE: float = 1e-12


class LegDifference(NamedTuple):
    """One way a leg as built differs from the nominal robot's (:func:`leg_differences`)."""

    #: The leg, 1-based.
    leg: int
    #: The robot-file key (:data:`LEG_FIELDS`): ``"forearm"``, ``"leg_angle"``, ``"zero_offset"``...
    field: str
    #: The leg's value, SI (metres or radians; a tuple for a vector).
    value: Any
    #: The nominal robot's value (zeros for a build error).
    nominal: Any
    #: ``"m"`` or ``"rad"``.
    unit: str


def leg_deviations(leg: Leg, reference: Leg) -> dict[str, Any]:
    """The build errors that take ``reference`` to ``leg``, in the reference's leg frame: the
    inverse of :meth:`clavel.Leg.deviated`, so that ``reference.deviated(**leg_deviations(leg,
    reference))`` is ``leg`` to rounding (its axis and zero direction as unit vectors).

    Keys: ``axis_tilt`` (alpha, beta) rad, ``zero_offset`` rad, ``shoulder_offset`` and
    ``platform_joint_offset`` (dx, dy, dz) m along x_i, y_i, z_i, ``upper_arm`` and ``forearm`` m.
    """
    x, y, z = reference.frame()
    basis = np.stack([x, y, z], axis=1)  # leg-frame coordinates -> base frame
    k = np.asarray(leg.axis, dtype=float)
    k = k / np.linalg.norm(k)
    # The new y_i = -k in the reference frame is Rz(beta) Rx(alpha) (0, 1, 0) =
    # (-sin beta cos alpha, cos beta cos alpha, sin alpha).
    n = basis.T @ -k
    alpha = math.asin(max(-1.0, min(1.0, float(n[2]))))
    beta = math.atan2(-float(n[0]), float(n[1]))
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    nx = basis @ np.array([cb, sb, 0.0])
    nz = basis @ np.array([sb * sa, -cb * sa, ca])
    # The zero direction is cos delta x_i' + sin delta z_i' in the new frame.
    u = np.asarray(leg.zero_direction, dtype=float)
    u = u - np.dot(u, k) * k
    u = u / np.linalg.norm(u)
    return {
        "axis_tilt": (alpha, beta),
        "zero_offset": math.atan2(float(u @ nz), float(u @ nx)),
        "shoulder_offset": _in_frame(basis, leg.shoulder, reference.shoulder),
        "platform_joint_offset": _in_frame(basis, leg.platform_joint, reference.platform_joint),
        "upper_arm": leg.upper_arm,
        "forearm": leg.forearm,
    }


def _in_frame(basis: np.ndarray, point: Vec3, origin: Vec3) -> tuple[float, float, float]:
    """``point - origin`` in the leg frame whose axes are the columns of ``basis``."""
    x, y, z = basis.T @ (np.asarray(point) - np.asarray(origin))
    return float(x), float(y), float(z)


def _bits(values: Any) -> tuple[str, ...]:
    """The exact floats of a number or a (nested) tuple, -0.0 apart from 0.0."""
    return tuple(float(v).hex() for v in np.asarray(values, dtype=float).reshape(-1).tolist())


def _leg_angles_of(leg: Leg, nominal: Delta, i: int) -> list[float]:
    """The leg angles that may describe ``leg`` (leg ``i``, 0-based) better than the nominal
    phi_i: the directions seen from +z of its axis, its shoulder and its platform joint, each on
    the nominal's turn and, of the floats within a few ulps, one whose ``Leg.ideal`` axis is
    exactly this leg's if there is one, else the shortest in degrees (so that a leg angle read
    from a file comes back as it was written). Those within the tolerance of phi_i are left out."""
    phi0 = nominal.leg_angles[i]
    (kx, ky, _), (ax, ay, _), (cx, cy, _) = leg.axis, leg.shoulder, leg.platform_joint
    out: list[float] = []
    for x, y, exact in ((-ky, kx, True), (ax, ay, False), (cx, cy, False)):  # the paper's axis: (sin, -cos, 0)
        if x == 0.0 and y == 0.0:
            continue
        phi = _on_turn(math.atan2(y, x), phi0)
        if abs(phi - phi0) <= DIFFERENCE_TOLERANCE:
            continue
        near = _near(phi)
        if exact:
            target = _bits(leg.axis[:2])
            matching = [c for c in near if _bits(Leg.ideal(nominal.base_radius, nominal.platform_radius, 1.0, 1.0,
                                                           c).axis[:2]) == target]
            near = matching or near
        best = min(near, key=lambda c: len(rad_to_deg_text(c)))
        if best not in out:
            out.append(best)
    return out


def _on_turn(phi: float, phi0: float) -> float:
    """``phi`` plus the multiple of 2 pi that brings it nearest ``phi0``."""
    return phi + 2.0 * math.pi * round((phi0 - phi) / (2.0 * math.pi))


def _near(phi: float, ulps: int = 4) -> list[float]:
    """``phi`` and the floats within ``ulps`` of it."""
    near, lo, hi = [phi], phi, phi
    for _ in range(ulps):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
        near += [lo, hi]
    return near


def exact_leg_angle(robot: Delta, i: int) -> float | None:
    """The leg angle phi for which leg ``i`` (0-based) of ``robot`` is, bit for bit, the paper's
    leg of the nominal R and r, its own a_i and b_i, and phi (``Leg.ideal``): the nominal phi_i
    when it is, else the shortest in degrees of the floats near the direction of its axis; None
    when the leg is not such a leg (it has build errors, or its own radii)."""
    nominal, leg = robot.nominal, robot.legs[i]
    phi0 = nominal.leg_angles[i]
    target = _bits([getattr(leg, k) for k in _VECTORS])
    candidates = [phi0]
    if leg.axis[0] != 0.0 or leg.axis[1] != 0.0:
        phi = _on_turn(math.atan2(leg.axis[0], -leg.axis[1]), phi0)  # the paper's axis is (sin, -cos, 0)
        candidates += sorted(_near(phi), key=lambda c: len(rad_to_deg_text(c)))
    for c in candidates:
        ideal = Leg.ideal(nominal.base_radius, nominal.platform_radius, leg.upper_arm, leg.forearm, c)
        if _bits([getattr(ideal, k) for k in _VECTORS]) == target:
            return c
    return None


def leg_differences(robot: Delta) -> list[LegDifference]:
    """How each leg of ``robot`` differs from its nominal robot's, in the robot file's terms, leg
    by leg in the order of :data:`LEG_FIELDS`; empty for the paper's robot.

    ``upper_arm`` and ``forearm`` are compared as they are. The rest is read as build errors in
    the leg's frame (:func:`leg_deviations`) against the paper's leg of the nominal R and r at
    phi_i: the nominal leg angle or, when that reading takes fewer numbers, the direction seen
    from +z of the leg's axis, shoulder or platform joint (a ``leg_angle``: a leg turned about z
    is one difference, not a tilt and two offsets); a leg that is exactly the paper's leg at some
    angle reads as that ``leg_angle`` alone (:func:`exact_leg_angle`). A shoulder or platform
    joint moved along x_i only is a ``base_radius`` or ``platform_radius``, otherwise a
    ``shoulder_offset`` or ``platform_joint_offset``; then come ``axis_tilt`` and ``zero_offset``.
    Differences within :data:`DIFFERENCE_TOLERANCE` are left out.
    """
    if robot.is_ideal:
        return []
    nominal = robot.nominal
    order = list(LEG_FIELDS)
    out: list[LegDifference] = []
    for i, leg in enumerate(robot.legs):
        found = []
        for key in ("upper_arm", "forearm"):
            if getattr(leg, key) != getattr(nominal, key):
                found.append(LegDifference(i + 1, key, getattr(leg, key), getattr(nominal, key), "m"))
        phi0 = nominal.leg_angles[i]
        exact = exact_leg_angle(robot, i)
        if exact is not None:  # exactly the paper's leg at some angle: no build error
            if abs(exact - phi0) > DIFFERENCE_TOLERANCE:
                found.append(LegDifference(i + 1, "leg_angle", exact, phi0, "rad"))
            out.extend(sorted(found, key=lambda d: order.index(d.field)))
            continue
        readings = [_build_errors(leg, nominal, i, phi0)]
        for phi in _leg_angles_of(leg, nominal, i):
            readings.append([LegDifference(i + 1, "leg_angle", phi, phi0, "rad")] + _build_errors(leg, nominal, i, phi))
        found += min(readings, key=_numbers)  # the shortest reading; the nominal leg angle on a tie
        out.extend(sorted(found, key=lambda d: order.index(d.field)))
    return out


def _rounded(values: tuple[float, ...], tol: float) -> tuple[float, ...]:
    """``values`` with those within ``tol`` of zero made zero (rounding, not build errors)."""
    return tuple(0.0 if abs(v) <= tol else v for v in values)


def _numbers(reading: Iterable[LegDifference]) -> int:
    """How many numbers a reading of a leg takes: its non-zero values."""
    return sum(sum(1 for v in np.ravel(d.value) if v != 0.0) if isinstance(d.value, tuple) else 1 for d in reading)


def _build_errors(leg: Leg, nominal: Delta, i: int, phi: float) -> list[LegDifference]:
    """The build errors of ``leg`` (leg ``i``, 0-based) against the paper's leg of the nominal R
    and r at angle ``phi``, as :func:`leg_differences` reads them."""
    R, r = nominal.base_radius, nominal.platform_radius
    tol = DIFFERENCE_TOLERANCE * max(R, r, nominal.upper_arm, nominal.forearm)
    reference = Leg.ideal(R, r, leg.upper_arm, leg.forearm, phi)
    if _bits([getattr(leg, k) for k in _VECTORS]) == _bits([getattr(reference, k) for k in _VECTORS]):
        return []
    dev = leg_deviations(leg, reference)
    found = []
    for key, radius, nominal_radius in (("shoulder_offset", "base_radius", R),
                                        ("platform_joint_offset", "platform_radius", r)):
        dx, dy, dz = dev[key]
        if abs(dy) <= tol and abs(dz) <= tol:
            if abs(dx) > tol:
                found.append(LegDifference(i + 1, radius, nominal_radius + dx, nominal_radius, "m"))
        else:
            found.append(LegDifference(i + 1, key, _rounded(dev[key], tol), (0.0, 0.0, 0.0), "m"))
    if max(abs(t) for t in dev["axis_tilt"]) > DIFFERENCE_TOLERANCE:
        found.append(LegDifference(i + 1, "axis_tilt", _rounded(dev["axis_tilt"], DIFFERENCE_TOLERANCE), (0.0, 0.0),
                                   "rad"))
    if abs(dev["zero_offset"]) > DIFFERENCE_TOLERANCE:
        found.append(LegDifference(i + 1, "zero_offset", dev["zero_offset"], 0.0, "rad"))
    return found


def quantity_text(value: Any, unit: str, length: str = "m", angle: str = "deg", against: Any = None) -> str:
    """A value (SI, ``unit`` "m", "rad" or anything else for unitless) for people, in ``length`` or
    ``angle``: six significant digits, or as many as it takes to differ from ``against``."""
    scale: Callable[[float], float]
    if unit == "m":
        to, scale = length, (lambda v: v * 10.0 ** -LENGTH_UNITS[length])
    elif unit == "rad":
        to, scale = angle, ((lambda v: math.degrees(v)) if angle == "deg" else (lambda v: v))
    else:  # unitless
        to, scale = "", (lambda v: v)

    def text(v: Any, digits: int) -> str:
        if isinstance(v, (tuple, list)):
            return "[" + ", ".join(text(x, digits) for x in v) + "]"
        shown = f"{scale(float(v)) + 0.0:.{digits}g}"
        return "0" if float(shown) == 0.0 else shown

    digits = 6
    while against is not None and digits < 17 and text(value, digits) == text(against, digits):
        digits += 1
    return f"{text(value, digits)} {to}".rstrip()
