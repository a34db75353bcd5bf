"""The parameterisations of the paper, Williams and the tutorial code, and the conventions of poses.

Each function implements one mapping of ``docs/CONVENTIONS.md``, section "Other conventions",
and nothing else: a relabelling of the legs, a turn about z, a z offset, a unit factor and the sign
of the angle. clavel's side is always SI (metres, radians), base frame z up, legs counter-clockwise.

============  ==============================  =================================================
source        robot                           poses (arrays of shape ``(..., 3)``)
============  ==============================  =================================================
paper         :func:`from_paper`,             :func:`paper_legs_to_clavel`,
              :func:`to_paper` (R, r, a, b)   :func:`clavel_legs_to_paper` (per-leg values:
                                              theta1, theta2, theta3, Jacobian rows); positions
                                              are the same numbers
Williams      :func:`from_williams`,          :func:`williams_angles_to_theta1`,
              :func:`to_williams`             :func:`theta1_to_williams_angles` (rad),
              (s_B, s_P, L, l)                :func:`williams_position_to_p`,
                                              :func:`p_to_williams_position` (m)
tutorial      :func:`from_tutorial`,          :func:`tutorial_angles_deg_to_theta1`,
              :func:`to_tutorial`             :func:`theta1_to_tutorial_angles_deg`,
              (f, e, rf, re, mm)              :func:`tutorial_position_mm_to_p`,
                                              :func:`p_to_tutorial_position_mm`
============  ==============================  =================================================

The firmwares (Klipper, RepRapFirmware, FluidNC, grblHAL) are :mod:`clavel.firmware`, one module
each: reading and writing their configs, their conventions of poses and their workspace settings.

Williams' and the tutorial's robots have their legs at fixed angles, which clavel's default leg
angles (0, 120, 240 degrees) match after the turn of the frame; exporting a robot with other leg
angles to them raises :class:`~clavel.errors.InputError`.

Robots as built (per-leg differences, ``Delta.as_built``) and joint limits: the paper, Williams
and the tutorial have one R, r, a, b and no limits. An exporter writes the nominal values, and
says so: one :class:`DroppedParameterWarning` per dropped difference, in the terms of
:func:`clavel.robotfile.leg_differences` ("leg 2 forearm 801.2 mm differs from the nominal
800 mm: written as 800 mm"), and one per joint limit. It never averages.

Conventions of poses (``docs/CONVENTIONS.md``, "Conventions of poses"): a :class:`Convention`
says how a source writes a pose; :data:`CONVENTIONS` holds them by name (clavel's, the paper's,
Williams', the tutorial's here, and each firmware's, registered by :mod:`clavel.firmware` with
:func:`register_convention`); :class:`InConvention` is a robot spoken to in one
(:meth:`clavel.Delta.in_convention`).

Names that moved: Klipper's and RepRapFirmware's readers, writers and conventions
(``from_klipper``, ``read_rrf``, ``FirmwareConfigError``, ...) and ``workspace_settings`` were in
this module before; they are in :mod:`clavel.firmware` (``clavel.firmware.klipper``,
``clavel.firmware.rrf``). Their old names here are aliases for one release
(:data:`MOVED_TO_FIRMWARE`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from ._convert import (COS30, SIN30, SQRT3, DroppedParameterWarning, Exact, array3, mm, positive_number,
                       require_default_legs, warn_dropped)
from .errors import InputError
from .robot import ArrayLike, BranchLike, Delta, branch_index, branch_name, set_convention_view

__all__ = [
    "DroppedParameterWarning",
    "PAPER_LEGS", "from_paper", "to_paper", "paper_legs_to_clavel", "clavel_legs_to_paper",
    "paper_position_to_p", "p_to_paper_position",
    "from_williams", "to_williams", "williams_angles_to_theta1", "theta1_to_williams_angles",
    "williams_position_to_p", "p_to_williams_position",
    "from_tutorial", "to_tutorial", "tutorial_angles_deg_to_theta1", "theta1_to_tutorial_angles_deg",
    "tutorial_position_mm_to_p", "p_to_tutorial_position_mm",
    "Convention", "CONVENTIONS", "convention", "register_convention", "InConvention", "MOVED_TO_FIRMWARE",
    # Aliases for one release of the names that moved to clavel.firmware (MOVED_TO_FIRMWARE):
    "KlipperConfig", "KlipperRobot", "read_klipper", "from_klipper", "to_klipper",
    "klipper_angles_to_theta1", "theta1_to_klipper_angles", "klipper_position_mm_to_p",
    "p_to_klipper_position_mm", "KLIPPER_DEFAULT_ANGLES_DEG", "FirmwareConfigError",
    "RRFConfig", "RRF_TOWER_ANGLES_DEG", "RRF_DEFAULTS", "read_rrf", "from_rrf", "to_rrf", "workspace_settings",
]

# A pickle of an exported Williams or tutorial parameter written before the move names this class so.
_Exact = Exact


def _carried(value: object, tag: str) -> float | None:
    """The clavel length that an exporter converted into ``value`` as parameter ``tag``, else None."""
    # An exporter's tag carries a float (only "decimal" carries a Decimal).
    return cast(float, value.exact) if isinstance(value, Exact) and value.tag == tag else None


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles brought into (-pi, pi]."""
    w = np.mod(angle + np.pi, 2.0 * np.pi) - np.pi          # [-pi, pi)
    return np.where(w <= -np.pi, w + 2.0 * np.pi, w)


# -- the paper (phi clockwise, erratum 1) ------------------------------------------------------------
#: clavel's leg (0-based) of the paper's legs 1, 2, 3: paper leg j is clavel leg PAPER_LEGS[j - 1].
PAPER_LEGS: tuple[int, int, int] = (0, 2, 1)


def from_paper(R: float, r: float, a: float, b: float) -> Delta:
    """The paper's robot (same symbols and meaning, metres) with clavel's default legs.

    The paper's legs 1, 2, 3 are clavel's legs 0, 2, 1 (:data:`PAPER_LEGS`); convert per-leg
    values with :func:`paper_legs_to_clavel`.
    """
    return Delta(base_radius=R, platform_radius=r, upper_arm=a, forearm=b)


def to_paper(robot: Delta) -> dict[str, float]:
    """``{"R", "r", "a", "b"}`` in metres. The robot must have the default leg angles. A robot as
    built gives its nominal robot's, with a :class:`DroppedParameterWarning` per per-leg
    difference and per joint limit."""
    require_default_legs(robot, "the paper")
    warn_dropped(robot, "paper", "the paper's parameters", "m")
    return {"R": robot.base_radius, "r": robot.platform_radius, "a": robot.upper_arm, "b": robot.forearm}


def paper_legs_to_clavel(values: ArrayLike, axis: int = -1) -> np.ndarray:
    """Per-leg values (theta1, theta2, theta3, or the rows of J_p with ``axis=-2``) in the paper's
    leg order 1, 2, 3 -> clavel's leg order 0, 1, 2. The numbers themselves do not change."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 0 or a.shape[axis] != 3:
        raise InputError(f"values must have 3 entries along axis {axis}, got shape {a.shape}")
    order = [PAPER_LEGS.index(leg) for leg in range(3)]
    return np.take(a, order, axis=axis)


def clavel_legs_to_paper(values: ArrayLike, axis: int = -1) -> np.ndarray:
    """The inverse of :func:`paper_legs_to_clavel` (the same permutation: it is its own inverse)."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 0 or a.shape[axis] != 3:
        raise InputError(f"values must have 3 entries along axis {axis}, got shape {a.shape}")
    return np.take(a, list(PAPER_LEGS), axis=axis)


def paper_position_to_p(position: ArrayLike) -> np.ndarray:
    """The paper's platform position -> clavel's p: the same numbers (metres)."""
    return array3(position, "position")


def p_to_paper_position(p: ArrayLike) -> np.ndarray:
    """clavel's p -> the paper's platform position: the same numbers (metres)."""
    return array3(p, "p")


# -- Williams, "The Delta Parallel Robot: Kinematics Solutions" ------------------------------------
def from_williams(s_B: float, s_P: float, L: float, l: float) -> Delta:  # noqa: E741 - Williams' names
    """Williams' robot: base triangle side ``s_B``, platform triangle side ``s_P``, upper arm ``L``,
    forearm ``l``, metres. R = (sqrt 3 / 6) s_B, r = (sqrt 3 / 3) s_P, a = L, b = l.

    The values of :func:`to_williams` come back exactly: ``from_williams(**to_williams(robot))``
    is ``robot`` bit for bit (see there). Other values are converted in floating point.
    """
    R = _carried(s_B, "williams.s_B")
    r = _carried(s_P, "williams.s_P")
    if R is None:
        R = SQRT3 / 6.0 * positive_number(s_B, "s_B", "m")
    if r is None:
        r = SQRT3 / 3.0 * positive_number(s_P, "s_P", "m")
    return Delta(base_radius=R, platform_radius=r, upper_arm=positive_number(L, "L", "m"),
                 forearm=positive_number(l, "l", "m"))


def to_williams(robot: Delta) -> dict[str, float]:
    """``{"s_B", "s_P", "L", "l"}`` in metres: s_B = 2 sqrt 3 R, s_P = sqrt 3 r, L = a, l = b.

    s_B and s_P are floats that also carry the R and r they came from, so that
    :func:`from_williams` gives back this robot bit for bit. A float s_B alone cannot: the floats
    near 2 sqrt 3 R are up to 1.155 times as far apart as those near R, so some R have no s_B
    that converts back to them. Written out as text or changed by arithmetic, s_B and s_P are
    plain floats and convert back to within two ulps of R and r.

    A robot as built gives its nominal robot's, with a :class:`DroppedParameterWarning` per
    per-leg difference and per joint limit.
    """
    require_default_legs(robot, "Williams' parameterisation")
    warn_dropped(robot, "williams", "Williams' parameterisation", "m")
    R, r = robot.base_radius, robot.platform_radius
    return {"s_B": Exact(2.0 * SQRT3 * R, "williams.s_B", R), "s_P": Exact(SQRT3 * r, "williams.s_P", r),
            "L": robot.upper_arm, "l": robot.forearm}


def williams_angles_to_theta1(theta: ArrayLike) -> np.ndarray:
    """Williams' theta_i (rad, 0 horizontal, down positive; legs 1, 2, 3) -> clavel's theta1
    (legs 0, 1, 2): theta1 = wrap(-theta)."""
    return _wrap(-array3(theta, "theta"))


def theta1_to_williams_angles(theta1: ArrayLike) -> np.ndarray:
    """clavel's theta1 (rad) -> Williams' theta_i = -theta1 (rad)."""
    return -array3(theta1, "theta1")


def williams_position_to_p(position: ArrayLike) -> np.ndarray:
    """Williams' P in {B} (m) -> clavel's p = Rz(+90 deg) P = (-P_y, P_x, P_z)."""
    P = array3(position, "position")
    return np.stack([-P[..., 1], P[..., 0], P[..., 2]], axis=-1)


def p_to_williams_position(p: ArrayLike) -> np.ndarray:
    """clavel's p (m) -> Williams' P = Rz(-90 deg) p = (p_y, -p_x, p_z)."""
    q = array3(p, "p")
    return np.stack([q[..., 1], -q[..., 0], q[..., 2]], axis=-1)


# -- the tutorial code (f, e, rf, re; delta_calcForward, delta_calcInverse) ----------------------
def from_tutorial(f: float, e: float, rf: float, re: float) -> Delta:
    """The tutorial code's robot, millimetres: ``f`` side of the base triangle, ``e`` side of the
    end-effector triangle, ``rf`` upper arm, ``re`` parallelogram length.
    R = f / (2 sqrt 3) / 1000, r = e / (2 sqrt 3) / 1000, a = rf / 1000, b = re / 1000.

    The values of :func:`to_tutorial` come back exactly, as with :func:`from_williams`.
    """
    lengths = {}
    for name, value, tag, factor in (("f", f, "tutorial.f", 2.0 * SQRT3), ("e", e, "tutorial.e", 2.0 * SQRT3),
                                     ("rf", rf, "tutorial.rf", 1.0), ("re", re, "tutorial.re", 1.0)):
        carried = _carried(value, tag)
        lengths[name] = carried if carried is not None else positive_number(value, name, "mm") / factor / 1000.0
    return Delta(base_radius=lengths["f"], platform_radius=lengths["e"], upper_arm=lengths["rf"],
                 forearm=lengths["re"])


def to_tutorial(robot: Delta) -> dict[str, float]:
    """``{"f", "e", "rf", "re"}`` in millimetres: f = 2000 sqrt 3 R, e = 2000 sqrt 3 r,
    rf = 1000 a, re = 1000 b.

    The values carry the lengths they came from, so that :func:`from_tutorial` gives back this
    robot bit for bit, as with :func:`to_williams` (no float f, nor rf, can do that alone for
    every R or a). A robot as built gives its nominal robot's, with a
    :class:`DroppedParameterWarning` per per-leg difference and per joint limit.
    """
    require_default_legs(robot, "the tutorial code")
    warn_dropped(robot, "tutorial", "the tutorial code's parameters", "mm")
    R, r, a, b = robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm
    return {"f": Exact(2000.0 * SQRT3 * R, "tutorial.f", R), "e": Exact(2000.0 * SQRT3 * r, "tutorial.e", r),
            "rf": Exact(mm(a), "tutorial.rf", a), "re": Exact(mm(b), "tutorial.re", b)}


def tutorial_angles_deg_to_theta1(theta_deg: ArrayLike) -> np.ndarray:
    """The tutorial's theta (degrees, 0 horizontal, down positive; legs 1, 2, 3) -> clavel's
    theta1 (rad, legs 0, 1, 2): theta1 = wrap(-theta pi / 180)."""
    return _wrap(-np.radians(array3(theta_deg, "theta_deg")))


def theta1_to_tutorial_angles_deg(theta1: ArrayLike) -> np.ndarray:
    """clavel's theta1 (rad) -> the tutorial's theta (degrees) in its range (-90, 270]:
    -theta1 180 / pi, plus 360 where that is -90 or less."""
    t: np.ndarray = -np.degrees(array3(theta1, "theta1"))
    return np.where(t <= -90.0, t + 360.0, t)


def tutorial_position_mm_to_p(position_mm: ArrayLike) -> np.ndarray:
    """The tutorial's effector centre E0 = (x0, y0, z0) (mm) -> clavel's p = Rz(+90 deg) E0 / 1000."""
    E = array3(position_mm, "position_mm")
    return np.stack([-E[..., 1], E[..., 0], E[..., 2]], axis=-1) / 1000.0


def p_to_tutorial_position_mm(p: ArrayLike) -> np.ndarray:
    """clavel's p (m) -> the tutorial's E0 = 1000 Rz(-90 deg) p = 1000 (p_y, -p_x, p_z) (mm)."""
    q = array3(p, "p")
    return 1000.0 * np.stack([q[..., 1], -q[..., 0], q[..., 2]], axis=-1)


# -- conventions of positions, angles and leg order -------------------------------------------------
@dataclass(frozen=True)
class Convention:
    """How a source writes a pose: its frame, its actuated angles and its leg order, against
    clavel's (``docs/CONVENTIONS.md``, "Conventions of poses"). In SI units (metres, radians):

    * position: ``p = Rz(turn_deg) (position - (0, 0, height))``, where ``height`` is the
      shoulders' height above the bed for a bed frame (``bed_frame``: Klipper, RRF), else 0;
    * angles: ``theta1[legs[j]] = sign * angle[j]`` for the source's leg j (0-based);
    * the inverse of each, and for the tutorial code its angles brought into (-90, 270] degrees.
    """

    name: str
    title: str
    turn_deg: int
    sign: int
    legs: tuple[int, int, int]
    bed_frame: bool = False
    leg_names: tuple[str, str, str] = ("1", "2", "3")
    #: The source's angles are in (-pi/2, 3 pi/2] (the tutorial code's atan + pi), not (-pi, pi].
    tutorial_range: bool = False

    # -- positions ------------------------------------------------------------------------------
    def _height(self, height: float | None) -> float:
        if not self.bed_frame:
            return 0.0
        if height is None:
            raise InputError(f"{self.title}'s frame is the bed's: give the shoulders' height above the bed "
                             f"(Klipper's shoulder_height, RRF's bearing height H)")
        return float(height)

    def position_to_p(self, position: ArrayLike, height: float | None = None) -> np.ndarray:
        """The source's position (m, its frame) -> clavel's p (m). ``height``: the shoulders'
        height above the bed (m), for a bed frame."""
        q = array3(position, "position").copy()
        q[..., 2] -= self._height(height)
        return _turn(q, self.turn_deg)

    def p_to_position(self, p: ArrayLike, height: float | None = None) -> np.ndarray:
        """clavel's p (m) -> the source's position (m, its frame)."""
        q = _turn(array3(p, "p"), -self.turn_deg)
        q[..., 2] += self._height(height)
        return q

    def vector_to_clavel(self, v: ArrayLike) -> np.ndarray:
        """A free vector (velocity, force) in the source's frame -> clavel's frame."""
        return _turn(array3(v, "v"), self.turn_deg)

    def vector_from_clavel(self, v: ArrayLike) -> np.ndarray:
        """A free vector in clavel's frame -> the source's frame."""
        return _turn(array3(v, "v"), -self.turn_deg)

    # -- angles and per-leg values --------------------------------------------------------------
    def legs_to_clavel(self, values: ArrayLike, axis: int = -1) -> np.ndarray:
        """Per-leg values in the source's leg order -> clavel's (no change of the numbers)."""
        a = np.asarray(values, dtype=np.float64)
        return np.take(a, [self.legs.index(k) for k in range(3)], axis=axis)

    def legs_from_clavel(self, values: ArrayLike, axis: int = -1) -> np.ndarray:
        """Per-leg values in clavel's leg order -> the source's."""
        a = np.asarray(values)
        return np.take(a, list(self.legs), axis=axis)

    def branch_to_clavel(self, branch: BranchLike) -> tuple[str, str, str]:
        """A branch given per leg in the source's leg order (``("out", "in", "out")``, or an index
        with bit j for its leg j) -> clavel's knees per leg; ``"out"``/``"in"`` are the same."""
        knees = branch_name(branch_index(branch))
        return (knees[self.legs.index(0)], knees[self.legs.index(1)], knees[self.legs.index(2)])

    def angles_to_theta1(self, angles: ArrayLike) -> np.ndarray:
        """The source's actuated angles (rad, its legs) -> clavel's theta1 (rad, in (-pi, pi])."""
        t = self.legs_to_clavel(self.sign * array3(angles, "angles"))
        return t if self.sign > 0 else _wrap(t)

    def theta1_to_angles(self, theta1: ArrayLike) -> np.ndarray:
        """clavel's theta1 (rad) -> the source's actuated angles (rad, its legs; the tutorial's in
        (-pi/2, 3 pi/2])."""
        t = self.sign * self.legs_from_clavel(array3(theta1, "theta1"))
        if self.tutorial_range:
            t = np.where(t <= -np.pi / 2, t + 2 * np.pi, t)
        return t + 0.0

    def jacobians_from_clavel(self, direct: np.ndarray, inverse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """J_p (..., 3, 3) and J_theta (..., 3, 3) in the source's terms: J_p' v' = J_theta' angle_dot'
        with v' in its frame and its angles and legs: J_p' = P J_p Rz(turn), J_theta' = sign P J_theta P^T."""
        order = list(self.legs)
        jp = np.take(np.asarray(direct), order, axis=-2)
        jp = _turn(jp, -self.turn_deg)  # each row r -> Rz(turn)^T r
        jt = np.take(np.take(np.asarray(inverse), order, axis=-2), order, axis=-1) * self.sign
        return jp, jt


def _turn(v: np.ndarray, degrees: int) -> np.ndarray:
    """Rz(degrees) v for arrays (..., 3); exact for multiples of 90 degrees."""
    d = degrees % 360
    c: float
    s: float
    x, y = v[..., 0], v[..., 1]
    out = np.array(v, dtype=np.float64, copy=True)
    if d == 0:
        return out
    if d % 90 == 0:
        c, s = {90: (0, 1), 180: (-1, 0), 270: (0, -1)}[d]
        out[..., 0] = c * x - s * y
        out[..., 1] = s * x + c * y
        return out + 0.0
    c, s = _COS_SIN[d]
    out[..., 0] = x * c - y * s
    out[..., 1] = x * s + y * c
    return out


_COS_SIN = {d: (math.cos(math.radians(d)), math.sin(math.radians(d))) for d in range(0, 360, 30)}
_COS_SIN.update({30: (COS30, SIN30), 330: (COS30, -SIN30), 150: (-COS30, SIN30), 210: (-COS30, -SIN30),
                 60: (SIN30, COS30), 120: (-SIN30, COS30), 240: (-SIN30, -COS30), 300: (SIN30, -COS30)})

#: The conventions of poses, by name (``--convention`` on the command line): clavel's, the paper's,
#: Williams' and the tutorial code's, then each firmware's (:func:`register_convention`, which
#: :mod:`clavel.firmware` calls for Klipper, RepRapFirmware, FluidNC and grblHAL).
CONVENTIONS: dict[str, Convention] = {
    "clavel": Convention("clavel", "clavel", 0, 1, (0, 1, 2)),
    "paper": Convention("paper", "the paper", 0, 1, PAPER_LEGS),
    "williams": Convention("williams", "Williams", 90, -1, (0, 1, 2)),
    "tutorial": Convention("tutorial", "the tutorial code", 90, -1, (0, 1, 2), tutorial_range=True),
}


def register_convention(conv: Convention) -> None:
    """Adds a source's convention to :data:`CONVENTIONS` (a firmware's: :mod:`clavel.firmware`);
    registering a name again replaces it, in its place."""
    CONVENTIONS[conv.name] = conv


def convention(name: str) -> Convention:
    """The :class:`Convention` called ``name`` (:data:`CONVENTIONS`)."""
    try:
        return CONVENTIONS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown convention {name!r}; the conventions are {', '.join(CONVENTIONS)}") from None


# -- a robot spoken to in a convention --------------------------------------------------------------
class InConvention:
    """A robot spoken to in a convention (:meth:`clavel.Delta.in_convention`): its methods take and
    give positions in the convention's frame (m; a bed frame's z up from the bed), actuated angles
    in its sense and range (rad), per-leg values in its leg order, and velocities and forces in its
    frame, converted once at the boundary by :class:`Convention`. Units stay SI; a branch given per
    leg is in the convention's leg order and keeps clavel's meaning (knee out, knee in). Statuses
    name the convention's legs; an exception's message names clavel's.

    >>> import clavel
    >>> kl = clavel.preset("default").in_convention("klipper", shoulder_height=1.2)
    >>> bool(np.allclose(kl.fk(kl.ik([0.05, 0.0, 0.5])), [0.05, 0.0, 0.5]))
    True
    """

    def __init__(self, robot: Delta, conv: Convention | str, shoulder_height: float | None = None):
        self.robot = robot
        self.convention = conv if isinstance(conv, Convention) else convention(conv)
        self.shoulder_height = shoulder_height
        self.convention._height(shoulder_height)  # a bed frame without its height fails here

    def __repr__(self) -> str:
        height = "" if self.shoulder_height is None else f", shoulder_height={self.shoulder_height!r}"
        return f"{self.robot!r}.in_convention({self.convention.name!r}{height})"

    # -- conversions at the boundary ------------------------------------------------------------------
    def _p(self, position: ArrayLike) -> np.ndarray:
        return self.convention.position_to_p(position, self.shoulder_height)

    def _position(self, p: np.ndarray) -> np.ndarray:
        return self.convention.p_to_position(p, self.shoulder_height)

    def _rates_to_clavel(self, rates: ArrayLike) -> np.ndarray:
        return self.convention.legs_to_clavel(self.convention.sign * array3(rates, "rates"))

    def _rates_from_clavel(self, rates: np.ndarray) -> np.ndarray:
        return self.convention.sign * self.convention.legs_from_clavel(rates) + 0.0

    def _branch(self, branch: BranchLike) -> tuple[str, str, str]:
        return self.convention.branch_to_clavel(branch)

    def _status(self, status: np.ndarray) -> np.ndarray:
        """Statuses with the convention's leg (the high nibble, leg + 1) for clavel's."""
        status = np.asarray(status, dtype=np.uint8)
        leg = status >> 4
        mapped = np.zeros_like(leg)
        for k in range(3):
            mapped[leg == k + 1] = self.convention.legs.index(k) + 1
        return (mapped << 4 | (status & 0x0F)).astype(np.uint8)

    def _done(self, value: np.ndarray, status: np.ndarray | None) -> Any:
        return value if status is None else (value, self._status(status))

    # -- kinematics --------------------------------------------------------------------------------------
    def ik(self, position: ArrayLike, branch: BranchLike = "out", *, return_status: bool = False) -> Any:
        """The convention's actuated angles (rad, its legs) at ``position`` (m, its frame), shape
        ``(..., 3)``; with ``return_status=True`` also a status per pose."""
        if return_status:
            theta1, status = self.robot.ik(self._p(position), self._branch(branch), return_status=True)
            return self._done(self.convention.theta1_to_angles(theta1), status)
        return self.convention.theta1_to_angles(self.robot.ik(self._p(position), self._branch(branch)))

    def fk(self, angles: ArrayLike, assembly: str = "below", *, return_status: bool = False) -> Any:
        """The position (m, the convention's frame) at its actuated angles ``angles`` (rad, its legs)."""
        theta1 = self.convention.angles_to_theta1(angles)
        if return_status:
            p, status = self.robot.fk(theta1, assembly, return_status=True)
            return self._done(self._position(p), status)
        return self._position(self.robot.fk(theta1, assembly))

    def jacobians(self, position: ArrayLike, branch: BranchLike = "out") -> tuple[np.ndarray, np.ndarray]:
        """(J_p', J_theta'), each ``(..., 3, 3)``: J_p' v' = J_theta' angle_dot' with v' in the
        convention's frame and its angles (:meth:`Convention.jacobians_from_clavel`)."""
        j = self.robot.jacobians(self._p(position), self._branch(branch))
        return self.convention.jacobians_from_clavel(j.direct, j.inverse)

    def joint_rates(self, position: ArrayLike, velocity: ArrayLike, branch: BranchLike = "out") -> np.ndarray:
        """The convention's angle rates (rad/s, its legs) for a platform velocity (m/s, its frame)."""
        rates = self.robot.joint_rates(self._p(position), self.convention.vector_to_clavel(velocity),
                                       self._branch(branch))
        return self._rates_from_clavel(rates)

    def platform_velocity(self, position: ArrayLike, rates: ArrayLike, branch: BranchLike = "out") -> np.ndarray:
        """The platform velocity (m/s, the convention's frame) for its angle rates (rad/s, its legs)."""
        v = self.robot.platform_velocity(self._p(position), self._rates_to_clavel(rates), self._branch(branch))
        return self.convention.vector_from_clavel(v)

    def joint_torques(self, position: ArrayLike, force: ArrayLike, branch: BranchLike = "out") -> np.ndarray:
        """The actuator torques (N m, about the convention's angles, its legs) that hold a force on
        the platform (N, its frame)."""
        torque = self.robot.joint_torques(self._p(position), self.convention.vector_to_clavel(force),
                                          self._branch(branch))
        return self._rates_from_clavel(torque)

    def platform_force(self, position: ArrayLike, torques: ArrayLike, branch: BranchLike = "out") -> np.ndarray:
        """The force on the platform (N, the convention's frame) that the torques (N m, its angles
        and legs) hold."""
        f = self.robot.platform_force(self._p(position), self._rates_to_clavel(torques), self._branch(branch))
        return self.convention.vector_from_clavel(f)


# Delta.in_convention's view (clavel.robot cannot import this module, which builds on it).
set_convention_view(InConvention)


# -- names that moved to clavel.firmware ------------------------------------------------------------
#: The names of Klipper's and RepRapFirmware's readers, writers and conventions, and
#: ``workspace_settings``, which this module held before they moved to :mod:`clavel.firmware`:
#: name -> the object, now in ``clavel.firmware.klipper``, ``clavel.firmware.rrf`` or
#: ``clavel.firmware``. ``clavel.conventions.from_klipper`` and ``from clavel.conventions import
#: from_klipper`` keep working for one release: clavel.firmware fills this table when it is
#: imported (as ``import clavel`` does), and the module's ``__getattr__`` looks names up in it.
#: The table, not an import: clavel.firmware builds on this module, which therefore imports it
#: nowhere (tests/test_import_graph.py).
MOVED_TO_FIRMWARE: dict[str, Any] = {}


def __getattr__(name: str) -> Any:
    try:
        return MOVED_TO_FIRMWARE[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
