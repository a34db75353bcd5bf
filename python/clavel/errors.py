"""clavel's exceptions. Every one is a ValueError, so ``except ValueError`` still works.

``ClavelError``
    the base class.
``GeometryError``
    the dimensions are not a Delta robot; ``.field`` names the field to change.
``InputError``
    a malformed argument: a wrong shape, an unknown branch or assembly name, a non-finite
    number (``NonFiniteInputError``).
``PoseError``
    one pose could not be computed; ``.reason``, ``.leg`` (1-based, or None), ``.code`` (the
    status byte a batch would hold) and ``.miss`` (metres by which a constraint is missed).
    Subclasses: ``UnreachableError`` (inverse kinematics), ``AssemblyError`` (direct
    kinematics), ``SingularPoseError`` (a map that inverts a singular Jacobian),
    ``InconsistentPoseError`` (theta1 and p that do not close the loops), ``JointLimitError``
    (a joint limit violated; ``.miss`` in radians).
``NotIdealError``
    a quantity the paper defines for its robot only (the virtual tripod, the intermediate
    Jacobians) asked of a robot with general (as-built) legs.
``RobotFileError``
    a robot file (TOML, ``clavel.robotfile``) that cannot be read as a robot; ``.path``,
    ``.line`` (1-based, or None) and ``.field`` (the dotted key such as ``"geometry.forearm"``,
    or None) say where.
"""

from __future__ import annotations


class ClavelError(ValueError):
    """Base class of clavel's errors."""


class GeometryError(ClavelError):
    """The dimensions given are not a Delta robot that can be assembled.

    Attributes: ``field``, the name of the field to change (``"forearm"``, ``"leg_angles"``,
    ``"zero_direction"``...); ``leg``, the leg (1-based) of a per-leg field, else None.
    """

    def __init__(self, message: str, field: str, leg: int | None = None):
        super().__init__(message)
        self.field = field
        self.leg = leg


class RobotFileError(ClavelError):
    """A robot file that is not valid TOML or does not describe a robot.

    The message reads ``path:line: field: what is wrong``. Attributes: ``path`` (as given),
    ``line`` (1-based line number, None when not known), ``field`` (the dotted key, for instance
    ``"geometry.forearm"``; None for a TOML syntax error), ``detail`` (the message without the
    location).
    """

    def __init__(self, detail: str, path: str, line: int | None, field: str | None):
        where = path if line is None else f"{path}:{line}"
        super().__init__(f"{where}: {field}: {detail}" if field else f"{where}: {detail}")
        self.detail = detail
        self.path = path
        self.line = line
        self.field = field


class InputError(ClavelError):
    """A malformed argument (shape, option name, value range)."""


class NonFiniteInputError(InputError):
    """An input array holds NaN or infinity (or values so large that a result overflows). Raised
    for a pose's status like a :class:`PoseError`, with the same arguments (message, reason, leg,
    code, miss); its message is the message alone."""

    def __init__(self, message: str, *_status: object) -> None:
        super().__init__(message)


class PoseError(ClavelError):
    """A pose that could not be computed.

    Attributes: ``reason`` (a stable name such as ``"forearm_too_short_across_y"``), ``leg``
    (1-based leg number, None when no single leg is to blame), ``code`` (the status byte),
    ``miss`` (by how much the violated constraint is missed, metres; 0 if not applicable).
    """

    def __init__(self, message: str, reason: str, leg: int | None, code: int, miss: float):
        super().__init__(message)
        self.reason = reason
        self.leg = leg
        self.code = code
        self.miss = miss


class UnreachableError(PoseError):
    """The platform position cannot be reached on the requested branch."""


class AssemblyError(PoseError):
    """No platform position closes the loops for these actuated angles (or tripod lengths)."""


class SingularPoseError(PoseError):
    """A velocity or force map asked for at a pose where the Jacobian it inverts is singular."""


class InconsistentPoseError(PoseError):
    """Actuated angles and platform position given together do not close the legs' loops."""


class JointLimitError(PoseError):
    """A joint limit is violated: an actuator's range, or the cone of an elbow or platform joint
    (``.reason`` says which, ``.leg`` whose; ``.miss`` is in radians)."""


class NotIdealError(ClavelError):
    """Defined by the paper for its robot only (equal legs on a circle), asked of a robot with
    general legs."""

    def __init__(self, message: str, *_status: object) -> None:
        super().__init__(message)


# Status reason (low nibble of a status byte) -> exception class.
_BY_REASON = {
    1: UnreachableError,
    2: UnreachableError,
    3: UnreachableError,
    4: UnreachableError,
    5: AssemblyError,
    6: AssemblyError,
    7: NonFiniteInputError,
    8: SingularPoseError,
    9: AssemblyError,
    10: InconsistentPoseError,
    11: NotIdealError,
    12: JointLimitError,
    13: JointLimitError,
    14: JointLimitError,
}


def error_class(code: int) -> type[ClavelError]:
    """The exception class for a non-zero status byte."""
    return _BY_REASON.get(code & 0x0F, PoseError)
