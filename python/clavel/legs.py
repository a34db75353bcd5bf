"""The as-built robot: one general leg model, and joint limits.

A :class:`Leg` is what a user measures or a calibration estimates (SI units; base frame for the
shoulder and the directions, platform frame for the platform joint; docs/CONVENTIONS.md, "The
general leg model"):

* ``shoulder`` A_i, the point of the actuator axis where the upper arm is attached;
* ``axis`` k_i, the actuator axis; theta1 is positive by the right-hand rule about it;
* ``zero_direction``, the upper arm's direction at theta1 = 0 (perpendicular to the axis; it
  carries the encoder zero);
* ``upper_arm`` a_i and ``forearm`` b_i (the parallelogram's long side);
* ``platform_joint`` c_i, in the platform frame: the platform translates, so C_i = p + c_i.

The paper's robot is the case :meth:`Leg.ideal`; :meth:`Leg.deviated` applies the usual build
errors (an encoder zero offset, a shoulder or platform-joint displacement, a tilted axis) in the
leg's own frame. :class:`JointLimits` holds the actuator ranges and the passive joints' cones.
"""

from __future__ import annotations

import math
import reprlib
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Iterable, Literal, Optional, Sequence, SupportsFloat, TypeVar, Union, overload

import numpy as np
import numpy.typing as npt

from . import _core
from .errors import GeometryError

Vec3 = tuple[float, float, float]
#: An actuator range (lo, hi), rad.
Range = tuple[float, float]
#: One number for every leg, or three, one per leg (an entry None: that leg is not given).
PerLegNumber = Union[float, Sequence[Optional[float]], npt.NDArray[Any]]
#: One n-vector for every leg, or three of them, one per leg (an entry None: that leg is not given).
PerLegVector = Union[Sequence[float], Sequence[Union[Sequence[float], npt.NDArray[Any], None]], npt.NDArray[Any]]

_T = TypeVar("_T")
#: :func:`per_leg`'s result: one entry per leg, None where that leg is not given.
PerLeg = tuple[Optional[_T], Optional[_T], Optional[_T]]


def _vec3(value: Iterable[SupportsFloat], name: str) -> Vec3:
    try:
        v = tuple(float(x) for x in value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int past the float range
        raise GeometryError(f"{name} must be three numbers, got {value!r}", name) from None
    if len(v) != 3:
        raise GeometryError(f"{name} must be three numbers, got {len(v)}", name)
    return v[0], v[1], v[2]


def _number(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise GeometryError(f"{name} must be a number, got {value!r}", name)
    try:
        return float(value)
    except OverflowError:  # an int such as 10**400
        raise GeometryError(f"{name} must be a number within the float range, got {reprlib.repr(value)}",
                            name) from None


def _angle(value: object, name: str) -> float:
    """A finite angle (rad), else a GeometryError naming ``name`` (cos and sin of an infinite
    angle are undefined: "math domain error" before)."""
    v = _number(value, name)
    if not math.isfinite(v):
        raise GeometryError(f"{name} must be finite (radians), got {v}", name)
    return v


@dataclass(frozen=True)
class Leg:
    """One leg as built (see the module docs). Lengths in metres; directions of any length."""

    shoulder: Vec3
    axis: Vec3
    zero_direction: Vec3
    upper_arm: float
    forearm: float
    platform_joint: Vec3

    def __post_init__(self) -> None:
        for name in ("shoulder", "axis", "zero_direction", "platform_joint"):
            object.__setattr__(self, name, _vec3(getattr(self, name), name))
        for name in ("upper_arm", "forearm"):
            object.__setattr__(self, name, _number(getattr(self, name), name))

    @classmethod
    def ideal(cls, base_radius: float, platform_radius: float, upper_arm: float, forearm: float,
              leg_angle: float) -> "Leg":
        """The paper's leg at angle phi = ``leg_angle`` (rad, counter-clockwise from +x): shoulder
        R u, zero direction u = (cos phi, sin phi, 0), axis (sin phi, -cos phi, 0) (theta1 turns
        the arm from u toward +z), platform joint r u. The core's own sine and cosine, so a
        robot of ideal legs has the paper robot's numbers."""
        values = [_number(v, n) for v, n in ((base_radius, "base_radius"), (platform_radius, "platform_radius"),
                                              (upper_arm, "upper_arm"), (forearm, "forearm"),
                                              (leg_angle, "leg_angle"))]
        shoulder, axis, zero, a, b, joint = _core.ideal_leg(*values)
        return cls(_vec3(shoulder, "shoulder"), _vec3(axis, "axis"), _vec3(zero, "zero_direction"), a, b,
                   _vec3(joint, "platform_joint"))

    def frame(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The leg frame (x_i, y_i, z_i), base frame: x_i the zero direction, y_i = -axis (the
        paper's shoulder axis), z_i = x_i x y_i. Unit vectors, shape (3,) each."""
        k = np.asarray(self.axis) / np.linalg.norm(self.axis)
        u = np.asarray(self.zero_direction) / np.linalg.norm(self.zero_direction)
        u = u - np.dot(u, k) * k
        u /= np.linalg.norm(u)
        y = -k
        return u, y, np.cross(u, y)

    def deviated(self, *, zero_offset: float = 0.0, shoulder_offset: Sequence[float] = (0.0, 0.0, 0.0),
                 platform_joint_offset: Sequence[float] = (0.0, 0.0, 0.0),
                 axis_tilt: Sequence[float] = (0.0, 0.0), upper_arm: Optional[float] = None,
                 forearm: Optional[float] = None) -> "Leg":
        """This leg with build errors, expressed in its own frame (x_i, y_i, z_i) of
        :meth:`frame`:

        * ``axis_tilt`` (alpha, beta), rad: the axis and zero direction turned by alpha about x_i
          (the axis rises out of the base plane) and then by beta about z_i;
        * ``zero_offset`` delta, rad: the arm at theta1 = 0 points at delta from the zero
          direction (toward z_i), as an encoder zeroed off by delta reports theta1 - delta;
        * ``shoulder_offset``, ``platform_joint_offset`` (dx, dy, dz), m, along x_i, y_i, z_i;
        * ``upper_arm``, ``forearm``: new lengths, m.
        """
        x, y, z = self.frame()
        try:
            alpha, beta = (_angle(t, "axis_tilt") for t in axis_tilt)
        except (TypeError, ValueError) as e:
            if isinstance(e, GeometryError):
                raise
            raise GeometryError(f"axis_tilt must be two angles (alpha, beta), got {axis_tilt!r}",
                                "axis_tilt") from None
        delta = _angle(zero_offset, "zero_offset")
        # Rotations in the leg frame's coordinates: about x_i by alpha, then about z_i by beta.
        ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
        rz = np.array([[cb, -sb, 0.0], [sb, cb, 0.0], [0.0, 0.0, 1.0]])
        rot = rz @ rx
        basis = np.stack([x, y, z], axis=1)  # leg-frame coordinates -> base frame
        # The new leg frame's axes in base coordinates.
        nx, ny, nz = (basis @ rot[:, j] for j in range(3))
        zero = math.cos(delta) * nx + math.sin(delta) * nz
        ds = _vec3(shoulder_offset, "shoulder_offset")
        dc = _vec3(platform_joint_offset, "platform_joint_offset")
        return Leg(
            shoulder=_vec3(np.asarray(self.shoulder) + basis @ np.asarray(ds), "shoulder"),
            axis=_vec3(-ny, "axis"),
            zero_direction=_vec3(zero, "zero_direction"),
            upper_arm=self.upper_arm if upper_arm is None else upper_arm,
            forearm=self.forearm if forearm is None else forearm,
            platform_joint=_vec3(np.asarray(self.platform_joint) + basis @ np.asarray(dc), "platform_joint"),
        )

    def _core_args(self) -> _core.LegTuple:
        return (self.shoulder, self.axis, self.zero_direction, self.upper_arm, self.forearm, self.platform_joint)


@overload
def per_leg(value: PerLegNumber | None, name: str, width: Literal[0] = 0) -> PerLeg[float] | None: ...


@overload
def per_leg(value: PerLegVector | None, name: str, width: Literal[2]) -> PerLeg[tuple[float, float]] | None: ...


@overload
def per_leg(value: PerLegVector | None, name: str, width: Literal[3]) -> PerLeg[Vec3] | None: ...


def per_leg(value: Any, name: str, width: int = 0) -> tuple[Union[float, tuple[float, ...], None], ...] | None:
    """One value for every leg, or three, one per leg (an entry None: that leg is not given), as
    a tuple of three; None for None. ``width`` 0: numbers; ``width`` n: n-vectors (one n-vector
    for every leg, or three of them). Raises GeometryError naming ``name``.
    ``value`` is checked here, whatever it is (the overloads above say what it may be)."""
    if value is None:
        return None
    try:
        if width == 0:
            if np.ndim(value) == 0:
                return (float(value),) * 3
            items = list(value)
            if len(items) == 3:
                return tuple(None if v is None else float(v) for v in items)
        else:
            items = list(value)
            if len(items) == width and all(v is not None and np.ndim(v) == 0 for v in items):
                return (tuple(float(v) for v in items),) * 3
            if len(items) == 3 and all(v is None or np.shape(v) == (width,) for v in items):
                return tuple(None if v is None else tuple(float(x) for x in v) for v in items)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int past the float range
        pass
    shape = "a number" if width == 0 else f"{width} numbers"
    raise GeometryError(f"{name} must be {shape} for every leg, or three of them (one per leg); got "
                        f"{reprlib.repr(value)}",
                        name)


def _filled(values: PerLeg[_T] | None, default: _T) -> tuple[_T, _T, _T]:
    """:func:`per_leg`'s tuple with ``default`` where a leg is not given."""
    a, b, c = (default if v is None else v for v in (values or (None,) * 3))
    return a, b, c


#: The limits as the core takes them (:meth:`clavel._core.Geometry.with_limits`): per leg the
#: actuator range, the elbow cone, the elbow axis, the platform cone, the platform axis.
_CoreLimits = tuple[tuple[Range, Range, Range], tuple[float, float, float], tuple[Vec3, Vec3, Vec3],
                    tuple[float, float, float], tuple[Vec3, Vec3, Vec3]]


@dataclass(frozen=True)
class JointLimits:
    """Joint limits, radians (docs/CONVENTIONS.md, "Joint limits"). Each field takes one value for
    every leg or three, one per leg; ``None`` is no limit.

    * ``actuator``: (lo, hi) of theta1. The angles are absolute (a motor at 7 rad is not at
      7 - 2 pi); the inverse kinematics returns, of theta1 and theta1 +- 2 pi, the one in range.
    * ``elbow_cone``: the largest angle between the forearm B_i C_i and the elbow joint's axis;
      ``elbow_axis`` that axis in the upper arm's frame: components along the arm, along y_i
      and along the arm's direction of motion (default (0, 0, -1), the forearm's direction at
      theta2 = -pi/2, theta3 = pi/2).
    * ``platform_cone``: the largest angle between the forearm seen from the platform, C_i B_i,
      and the platform joint's axis; ``platform_axis`` that axis in the platform frame
      (default +z).
    """

    # The fields' types are what __post_init__ makes of the arguments (those of __init__ below).
    actuator: tuple[Range, Range, Range] | None = None
    elbow_cone: tuple[float, float, float] | None = None
    platform_cone: tuple[float, float, float] | None = None
    elbow_axis: tuple[Vec3, Vec3, Vec3] = None  # type: ignore[assignment]  # always set by __post_init__
    platform_axis: tuple[Vec3, Vec3, Vec3] = None  # type: ignore[assignment]  # always set by __post_init__
    _core: _CoreLimits = field(default=(), repr=False, compare=False)  # type: ignore[assignment]  # set likewise

    if TYPE_CHECKING:
        # The arguments the dataclass's __init__ takes: one value for every leg or three, each
        # normalised by __post_init__ to the fields' types.
        def __init__(self, actuator: PerLegVector | None = None, elbow_cone: PerLegNumber | None = None,
                     platform_cone: PerLegNumber | None = None, elbow_axis: PerLegVector | None = None,
                     platform_axis: PerLegVector | None = None, _core: object = ()) -> None: ...

    def __post_init__(self) -> None:
        actuator = _filled(per_leg(self.actuator, "actuator_range", width=2), (-math.inf, math.inf))
        elbow = _filled(per_leg(self.elbow_cone, "elbow_cone"), math.pi)
        platform = _filled(per_leg(self.platform_cone, "platform_cone"), math.pi)
        eaxis = _filled(per_leg(self.elbow_axis, "elbow_axis", width=3), (0.0, 0.0, -1.0))
        paxis = _filled(per_leg(self.platform_axis, "platform_axis", width=3), (0.0, 0.0, 1.0))
        object.__setattr__(self, "actuator", None if self.actuator is None else actuator)
        object.__setattr__(self, "elbow_cone", None if self.elbow_cone is None else elbow)
        object.__setattr__(self, "platform_cone", None if self.platform_cone is None else platform)
        object.__setattr__(self, "elbow_axis", eaxis)
        object.__setattr__(self, "platform_axis", paxis)
        object.__setattr__(self, "_core", (actuator, elbow, eaxis, platform, paxis))

    @property
    def any(self) -> bool:
        """Whether any limit is set."""
        return self.actuator is not None or self.elbow_cone is not None or self.platform_cone is not None

    def replace(self, **changes: Any) -> "JointLimits":
        """A copy with some fields changed."""
        return replace(self, **changes)
