"""What the view reads out for a pose, computed by clavel's own API so that the numbers in the
browser are the library's: the angles, det J_p, det J_theta, the condition numbers, the
singularity class and its measures, the motor torques that hold a payload, the joint-limit
margins, and the marks (unreachable, at a joint limit, near a singularity: a singularity measure
below :data:`clavel.MEASURE_MIN`, or a condition number above the view's bound).

:func:`ik_readout` solves a platform position on a branch (the view's drag), :func:`fk_readout`
a set of motor angles in an assembly mode (the view's sliders); both return a :class:`Readout`.
:func:`readout_html` renders one for the view's panel, with the full-precision values in a
``data-readout`` JSON attribute (what the browser tests compare with the API).

>>> import clavel
>>> robot = clavel.default_robot()
>>> r = ik_readout(robot, [0.0, 0.0, -0.7])
>>> r.reachable, r.kind, r.knees
(True, 'none', ('out', 'out', 'out'))
>>> round(r.condition, 3) == round(float(robot.singularity([0.0, 0.0, -0.7]).platform_to_joint_condition), 3)
True
>>> ik_readout(robot, [2.0, 0.0, -0.5]).message
'leg 1: out of reach in the x_1 z_1 plane (too far)'
"""

from __future__ import annotations

import html
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .. import status as _status
from ..robot import MEASURE_MIN, ArrayLike, BranchLike, Delta, Pose, branch_index, branch_name
from .style import fixed, sig as fmt

__all__ = ["Readout", "LimitMargins", "ik_readout", "fk_readout", "limit_margins", "readout_html",
           "GRAVITY", "NEAR_CONDITION", "LIMIT_MARGIN", "fmt", "fixed"]

#: Standard gravity, m/s^2: a payload of m kg weighs m * GRAVITY N.
GRAVITY = 9.80665
#: A regular pose is marked "near a singularity" above this condition number of J = J_theta^-1 J_p,
#: and, whatever its condition number, where its singularity measure is below
#: :data:`clavel.MEASURE_MIN` (the condition number misses every leg stretching together).
NEAR_CONDITION = 10.0
#: A pose is marked "at a joint limit" within this margin (rad, 1 degree) of one.
LIMIT_MARGIN = math.radians(1.0)

_PLAIN_KIND = {
    "none": "regular (no singularity)",
    "inverse": "a leg stretched or folded: the platform cannot move in some direction "
               "(type 1, inverse singularity, det J_theta = 0)",
    "direct": "the platform can move with the motors locked (type 2, direct singularity, det J_p = 0)",
    "combined": "both at once (type 3, combined singularity)",
}


#: The terms of the singularity measure in words (Singularity.measure_term -> the mark's text).
_TERM_WORDS = {"leg 1": "leg 1 nearly stretched, folded or along its axis",
               "leg 2": "leg 2 nearly stretched, folded or along its axis",
               "leg 3": "leg 3 nearly stretched, folded or along its axis",
               "direct": "the forearms nearly coplanar"}
#: The terms by what they are (the panel's row, near a singularity or not).
_TERM_NAMES = {"leg 1": "leg 1's |sin theta2 sin theta3|", "leg 2": "leg 2's |sin theta2 sin theta3|",
               "leg 3": "leg 3's |sin theta2 sin theta3|", "direct": "sigma_min(J_p)"}


@dataclass(frozen=True)
class LimitMargins:
    """How far a pose is from each joint limit, rad, per leg (3,): ``actuator`` (the smaller
    distance of theta1 to the ends of its range), ``elbow`` and ``platform`` (the cone's
    half-angle minus the joint's angle from its axis). +inf where there is no limit; negative
    beyond it."""

    actuator: NDArray[np.float64]
    elbow: NDArray[np.float64]
    platform: NDArray[np.float64]

    @property
    def smallest(self) -> tuple[float, str, int]:
        """(margin, joint name, leg 1-3) of the closest limit."""
        names = ("actuator", "elbow cone", "platform cone")
        rows = np.stack([self.actuator, self.elbow, self.platform])
        k, leg = np.unravel_index(int(np.argmin(rows)), rows.shape)
        return float(rows[k, leg]), names[k], int(leg) + 1


@dataclass(frozen=True)
class Readout:
    """The view's readout of one pose.

    ``mode``: ``"ik"`` (a platform target solved on ``knees``) or ``"fk"`` (motor angles solved
    in ``assembly``). ``reachable``: the pose exists; else ``message`` is the library's reason
    (:func:`clavel.status.describe`) and ``status`` its status byte, and only ``target`` is set.
    Where reachable: ``p`` (3,) m; ``theta1``, ``theta2``, ``theta3`` (3,) rad; ``knees`` and
    ``branch`` (index 0-7); ``assembly`` ("below" or "above", the direct kinematics' mode of
    these angles); ``det_direct`` (det J_p), ``det_inverse`` (det J_theta, m^3);
    ``condition`` (2-norm condition number of J = J_theta^-1 J_p), ``direct_condition`` (of
    J_p), ``direct_sigma_min`` (its smallest singular value); ``kind`` and ``summary``
    (:meth:`Delta.singularity`), ``leg_measure`` (3,) |sin theta2 sin theta3|; ``measure`` (the
    singularity measure min(min leg_measure, sigma_min(J_p)), in [0, 1]) and ``measure_term``
    (its smallest term: "leg 1".."leg 3" or "direct"); ``payload_kg``
    and ``torques`` (3,) N m, the motor torques that hold it against gravity (tau = J_theta
    J_p^-T F with F = (0, 0, m g)); ``margins`` (:class:`LimitMargins`, None without limits);
    ``marks``: the warnings, plain words first.
    """

    mode: str
    reachable: bool
    target: NDArray[np.float64]
    status: int = 0
    message: str = ""
    p: Optional[NDArray[np.float64]] = None
    theta1: Optional[NDArray[np.float64]] = None
    theta2: Optional[NDArray[np.float64]] = None
    theta3: Optional[NDArray[np.float64]] = None
    branch: Optional[int] = None
    knees: Optional[tuple[str, str, str]] = None
    assembly: Optional[str] = None
    det_direct: float = math.nan
    det_inverse: float = math.nan
    condition: float = math.nan
    direct_condition: float = math.nan
    direct_sigma_min: float = math.nan
    kind: str = "not computed"
    summary: str = ""
    leg_measure: Optional[NDArray[np.float64]] = None
    measure: float = math.nan
    measure_term: str = ""
    payload_kg: float = 0.0
    torques: Optional[NDArray[np.float64]] = None
    margins: Optional[LimitMargins] = None
    marks: tuple[str, ...] = field(default_factory=tuple)

    @property
    def unreachable(self) -> bool:
        """The target (IK) or the angles (FK) have no pose."""
        return not self.reachable

    @property
    def at_limit(self) -> bool:
        """Stopped by a joint limit, or within :data:`LIMIT_MARGIN` of one."""
        return any(m.startswith("at a joint limit") or m.startswith("blocked by a joint limit") for m in self.marks)

    @property
    def near_singularity(self) -> bool:
        """Singular, a singularity measure below :data:`clavel.MEASURE_MIN`, or a condition number
        above the view's bound."""
        return any(m.startswith("singular") or m.startswith("near a singularity") for m in self.marks)

    def as_dict(self) -> dict[str, Any]:
        """The values as JSON-ready numbers (angles in rad, lengths in m, torques in N m; None
        for NaN, the strings "inf" and "-inf" for infinities)."""
        def one(x: float) -> Union[float, str, None]:
            x = float(x)
            if math.isinf(x):
                return "inf" if x > 0 else "-inf"
            return x if math.isfinite(x) else None

        def num(x: Union[float, NDArray[np.float64], None]) -> Union[float, str, None, list[Union[float, str, None]]]:
            if x is None:
                return None
            if isinstance(x, np.ndarray):
                return [one(float(v)) for v in x]
            return one(x)

        return {
            "mode": self.mode, "reachable": self.reachable, "status": int(self.status), "message": self.message,
            "target": num(self.target), "p": num(self.p), "theta1": num(self.theta1), "theta2": num(self.theta2),
            "theta3": num(self.theta3), "branch": self.branch, "knees": list(self.knees) if self.knees else None,
            "assembly": self.assembly, "det_direct": num(self.det_direct), "det_inverse": num(self.det_inverse),
            "condition": num(self.condition), "direct_condition": num(self.direct_condition),
            "direct_sigma_min": num(self.direct_sigma_min), "kind": self.kind,
            "leg_measure": num(self.leg_measure), "measure": num(self.measure), "measure_term": self.measure_term,
            "payload_kg": float(self.payload_kg), "torques": num(self.torques),
            "marks": list(self.marks),
        }


def _leg_vectors(robot: Delta, theta1: NDArray[np.float64]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Per leg: the arm's unit direction and its direction of motion n_i, base frame (3, 3) each."""
    arm, motion, y = [], [], []
    for leg, t in zip(robot.legs, theta1):
        xi, yi, zi = leg.frame()
        arm.append(math.cos(t) * xi + math.sin(t) * zi)
        motion.append(-math.sin(t) * xi + math.cos(t) * zi)
        y.append(yi)
    return np.array(arm), np.array(y), np.array(motion)


def _angle(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """The angle between rows of u and v, rad (atan2 of the cross and dot products)."""
    angle: NDArray[np.float64] = np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.einsum("ij,ij->i", u, v))
    return angle


def limit_margins(robot: Delta, p: ArrayLike, theta1: ArrayLike) -> Optional[LimitMargins]:
    """The joint-limit margins (:class:`LimitMargins`) of the pose with platform ``p`` (3,) m and
    motor angles ``theta1`` (3,) rad, by the definitions of docs/CONVENTIONS.md ("Joint
    limits"); None if the robot has no limits.

    Elbow cone: the angle between the forearm B_i C_i and the elbow axis, fixed in the upper arm
    by its components along the arm (cos theta1 x_i + sin theta1 z_i), y_i and n_i = -sin theta1
    x_i + cos theta1 z_i. Platform cone: the angle between C_i B_i and the platform axis (the
    platform translates: base-frame components)."""
    lim = robot.limits
    if lim is None:
        return None
    p = np.asarray(p, float)
    t = np.asarray(theta1, float)
    inf = np.full(3, np.inf)
    actuator = inf.copy()
    if lim.actuator is not None:
        rng = np.asarray(lim.actuator, float)
        actuator = np.minimum(t - rng[:, 0], rng[:, 1] - t)
    arm, y, motion = _leg_vectors(robot, t)
    b = np.array([np.asarray(leg.shoulder) for leg in robot.legs]) + np.array(
        [leg.upper_arm for leg in robot.legs])[:, None] * arm
    c = p + np.array([np.asarray(leg.platform_joint) for leg in robot.legs])
    elbow = inf.copy()
    if lim.elbow_cone is not None:
        e = np.asarray(lim.elbow_axis, float)
        axis = e[:, :1] * arm + e[:, 1:2] * y + e[:, 2:3] * motion
        cone = np.asarray(lim.elbow_cone, float)
        elbow = np.where(cone >= math.pi, np.inf, cone - _angle(c - b, axis))
    platform = inf.copy()
    if lim.platform_cone is not None:
        axis = np.asarray(lim.platform_axis, float)
        cone = np.asarray(lim.platform_cone, float)
        platform = np.where(cone >= math.pi, np.inf, cone - _angle(b - c, axis))
    return LimitMargins(actuator=actuator, elbow=elbow, platform=platform)


_LIMIT_REASONS = {int(_status.Reason.ACTUATOR_LIMIT), int(_status.Reason.ELBOW_CONE_LIMIT),
                  int(_status.Reason.PLATFORM_CONE_LIMIT)}


def _failed(mode: str, target: NDArray[np.float64], status: int, payload_kg: float) -> Readout:
    message = _status.describe(status)
    reason = int(_status.reason(status))
    if reason in _LIMIT_REASONS:
        mark = f"blocked by a joint limit: {message}"
    elif mode == "ik":
        mark = f"unreachable: {message}"
    else:
        mark = f"no pose for these motor angles: {message}"
    return Readout(mode=mode, reachable=False, target=target, status=int(status), message=message,
                   payload_kg=float(payload_kg), marks=(mark,))


def _pose_readout(robot: Delta, mode: str, target: NDArray[np.float64], pose: Pose, payload_kg: float,
                  near_condition: float) -> Readout:
    """The readout of a single, reachable pose."""
    p = np.asarray(pose.p, float).reshape(3)
    theta1 = np.asarray(pose.theta1, float).reshape(3)
    branch = int(np.asarray(pose.branch).reshape(-1)[0])
    s = robot.singularity(pose)
    tau = np.asarray(robot.joint_torques(pose, [0.0, 0.0, payload_kg * GRAVITY]), float).reshape(3)
    assembly = robot.assembly_of(theta1, p)
    kind = str(np.asarray(s.kind).reshape(-1)[0])
    cond = float(np.asarray(s.platform_to_joint_condition).reshape(-1)[0])
    mu = float(np.asarray(s.measure).reshape(-1)[0])
    term = str(s.measure_term)
    margins = limit_margins(robot, p, theta1)
    marks = []
    if kind != "none":
        marks.append("singular: " + _PLAIN_KIND.get(kind, kind))
    else:
        # The singularity measure first: the condition number stays bounded where every leg
        # stretches (or folds) together.
        if not mu >= MEASURE_MIN:
            marks.append(f"near a singularity: singularity measure {mu:.3g} below {MEASURE_MIN:g} "
                         f"({_TERM_WORDS.get(term, term)})")
        if not cond <= near_condition:
            marks.append(f"near a singularity: condition number {cond:.3g} above {near_condition:g}")
    if margins is not None:
        m, joint, leg = margins.smallest
        if m <= LIMIT_MARGIN:
            marks.append(f"at a joint limit: leg {leg}'s {joint}, {math.degrees(max(m, 0.0)):.2f} deg from it")

    def one(x: Union[float, ArrayLike]) -> float:
        return float(np.asarray(x).reshape(-1)[0])

    return Readout(
        mode=mode, reachable=True, target=target, p=p, theta1=theta1,
        theta2=np.asarray(pose.theta2, float).reshape(3), theta3=np.asarray(pose.theta3, float).reshape(3),
        branch=branch, knees=branch_name(branch), assembly=str(assembly), det_direct=one(s.det_direct),
        det_inverse=one(s.det_inverse), condition=cond, direct_condition=one(s.direct_condition),
        direct_sigma_min=one(s.direct_sigma_min), kind=kind, summary=str(s.summary()),
        leg_measure=np.asarray(s.leg_measure, float).reshape(3), measure=mu, measure_term=term,
        payload_kg=float(payload_kg), torques=tau,
        margins=margins, marks=tuple(marks))


def ik_readout(robot: Delta, p: ArrayLike, branch: BranchLike = "out", payload_kg: float = 1.0,
               near_condition: float = NEAR_CONDITION) -> Readout:
    """The readout of the platform at ``p`` (3,) m on ``branch`` (the knees: "out", "in", one
    per leg, or an index 0-7), holding ``payload_kg``."""
    target = np.asarray(p, dtype=float).reshape(3)
    pose = robot.chain(target[None], branch_index(branch))
    st = int(np.asarray(pose.status).reshape(-1)[0])
    if st != 0:
        return _failed("ik", target, st, payload_kg)
    return _pose_readout(robot, "ik", target, robot.chain(target, branch_index(branch)), payload_kg, near_condition)


def fk_readout(robot: Delta, theta1: ArrayLike, assembly: str = "below", payload_kg: float = 1.0,
               near_condition: float = NEAR_CONDITION) -> Readout:
    """The readout of the motor angles ``theta1`` (3,) rad solved in ``assembly`` ("below" or
    "above"), holding ``payload_kg``."""
    target = np.asarray(theta1, dtype=float).reshape(3)
    pose = robot.fk_chain(target[None], assembly)
    st = int(np.asarray(pose.status).reshape(-1)[0])
    if st != 0:
        return _failed("fk", target, st, payload_kg)
    return _pose_readout(robot, "fk", target, robot.fk_chain(target, assembly), payload_kg, near_condition)


# -- the panel --------------------------------------------------------------------------------------
def _swatch(colour: str) -> str:
    return (f'<span style="display:inline-block;width:.8em;height:.8em;background:{colour};'
            'border-radius:2px;margin-right:.3em;vertical-align:middle"></span>')


#: Below this magnitude a determinant, singular value or measure (dimensionless, or m^3 for
#: det J_theta, whose scale is a^3 ~ 1e-2) is zero up to the rounding of its computation.
ROUNDING_ZERO = 1e-12


def _fmt0(x: Optional[float], digits: int = 4) -> str:
    """:func:`fmt`, with a value below :data:`ROUNDING_ZERO` in magnitude read as 0 (never
    "3.47e-17" for a determinant that is zero)."""
    if x is not None and math.isfinite(float(x)) and abs(float(x)) < ROUNDING_ZERO:
        return "0"
    return fmt(x, digits)


def readout_html(r: Readout, leg_colours: Sequence[str]) -> str:
    """The readout as an HTML fragment for the view's panel (mm and degrees; the full-precision SI
    values in the ``data-readout`` attribute of the outer element, ``id="clavel-readout"``)."""
    data = html.escape(json.dumps(r.as_dict()), quote=True)
    style = "font-size:0.85em;line-height:1.22;padding:0 0.6em"
    td = 'style="padding:0 .2em;text-align:right;font-family:monospace;white-space:nowrap"'
    if r.marks:
        colour = "#b00020" if (r.unreachable or r.at_limit or "singular:" in r.marks[0]) else "#a05a00"
        marks = "".join(f'<div class="clavel-mark" style="color:{colour};font-weight:600">{html.escape(m)}</div>'
                        for m in r.marks)
    else:
        marks = '<div class="clavel-mark" style="color:#0a7a0a;font-weight:600">reachable, regular</div>'
    if not r.reachable:
        what = ("target (mm) " + ", ".join(fixed(v * 1e3, 1) for v in r.target) if r.mode == "ik"
                else "motor angles (deg) " + ", ".join(fixed(math.degrees(v), 2) for v in r.target))
        frame = ""
        plane = re.search(r"\bx_(\d) z_\1 plane", r.message)
        if plane:  # the leg frame, which the view does not draw, in words
            i = plane.group(1)
            frame = (f'<div class="clavel-frame" style="font-size:0.9em;color:#555">The x_{i} z_{i} plane is the '
                     f"vertical plane through the robot's axis and leg {i}'s shoulder, in which its upper arm turns "
                     f"(x_{i} from the axis out through the shoulder, z_{i} up): the wrist is out of the arm's reach "
                     "there.</div>")
        return (f'<div id="clavel-readout" data-readout="{data}" style="{style}">{marks}{frame}'
                f'<div>{html.escape(what)}</div><div>The robot stays at its last pose.</div></div>')
    # A reachable readout has its pose (_pose_readout sets all of it).
    assert (r.p is not None and r.theta1 is not None and r.theta2 is not None and r.theta3 is not None
            and r.knees is not None and r.torques is not None and r.leg_measure is not None)
    deg = np.degrees
    rows = "".join(
        f'<tr><td style="white-space:nowrap">{_swatch(leg_colours[i])}leg {i + 1}</td>'
        f"<td {td}>{fixed(deg(r.theta1[i]), 2)}</td>"
        f"<td {td}>{fixed(deg(r.theta2[i]), 2)}</td><td {td}>{fixed(deg(r.theta3[i]), 2)}</td>"
        f"<td>{r.knees[i]}</td><td {td}>{fixed(r.torques[i], 3)}</td></tr>" for i in range(3))
    angles = ('<table style="border-collapse:collapse;margin:.3em 0;font-size:.92em"><tr><th></th><th>theta1</th><th>theta2</th>'
              f"<th>theta3</th><th>knee</th><th>torque</th></tr>{rows}</table>"
              f'<div style="color:#666">angles in deg; torques in N m holding {fmt(r.payload_kg)} kg</div>')
    quantities = [
        ("platform p (mm)", ", ".join(fixed(v * 1e3, 1) for v in r.p)),
        ("assembly (direct kinematics)", r.assembly),
        ("det J_p", _fmt0(r.det_direct)),
        ("det J_theta (m^3)", _fmt0(r.det_inverse)),
        ("condition number of J", fmt(r.condition)),
        ("condition number of J_p", fmt(r.direct_condition)),
        ("smallest singular value of J_p", _fmt0(r.direct_sigma_min)),
        ("leg measures |sin theta2 sin theta3|", ", ".join(_fmt0(v, 3) for v in r.leg_measure)),
        (f"singularity measure (near below {MEASURE_MIN:g})",
         f"{_fmt0(r.measure, 3)} ({html.escape(_TERM_NAMES.get(r.measure_term, r.measure_term))})"),
        ("class", html.escape(_PLAIN_KIND.get(r.kind, r.kind))),
    ]
    if r.margins is not None:
        m, joint, leg = r.margins.smallest
        quantities.append(("closest joint limit", f"leg {leg} {joint}, {fixed(math.degrees(m), 2)} deg"))
    qrows = "".join(f'<tr><td style="color:#555;padding-right:.5em;font-size:.94em">{html.escape(k)}</td><td>{v}</td></tr>'
                    for k, v in quantities)
    return (f'<div id="clavel-readout" data-readout="{data}" style="{style}">{marks}{angles}'
            f'<table style="border-collapse:collapse">{qrows}</table></div>')
