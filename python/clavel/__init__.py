"""clavel: exact, fast kinematics, Jacobians and singularity analysis of the rotary Delta robot.

>>> import clavel
>>> robot = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8)
>>> robot.singularity([0.0, 0.0, -0.7]).kind
'none'

Robot files (TOML with explicit units): ``clavel.load_robot`` / ``clavel.dump_robot``
(``docs/ROBOT-FILES.md``). Other parameterisations (the paper, Williams, the tutorial code):
``clavel.conventions``; the firmwares (Klipper, RepRapFirmware, FluidNC, grblHAL):
``clavel.firmware``. The command line: ``clavel.cli`` (``docs/CLI.md``).

Calibration and tolerance analysis: ``clavel.calibration`` (``clavel.calibrate``,
``docs/CALIBRATION.md``).

Conventions: ``docs/CONVENTIONS.md`` (base frame z up, base plane z = 0, leg angles
counter-clockwise, theta1 from x_i toward z, SI units).
"""

from . import analysis, calibration, conventions, firmware, legs, status
from .calibration import calibrate
from .errors import (
    AssemblyError,
    ClavelError,
    GeometryError,
    InconsistentPoseError,
    InputError,
    JointLimitError,
    NonFiniteInputError,
    NotIdealError,
    PoseError,
    RobotFileError,
    SingularPoseError,
    UnreachableError,
)
from .conventions import DroppedParameterWarning
from .legs import JointLimits, Leg
from .presets import PRESETS, default_robot, preset
from .robot import (
    Analysis,
    GridSummary,
    get_num_threads,
    set_num_threads,
    DEFAULT_LEG_ANGLES,
    DEFAULT_TOLERANCE,
    MEASURE_MIN,
    BatchFailureWarning,
    Delta,
    IntermediateJacobians,
    Jacobians,
    Pose,
    Singularity,
    branch_index,
    branch_name,
)
from .robotfile import dump_robot, dumps_robot, load_robot, loads_robot
from .status import Reason

__version__ = "0.1.0"

__all__ = [
    "Analysis", "GridSummary", "get_num_threads", "set_num_threads",
    "AssemblyError", "BatchFailureWarning", "ClavelError", "DEFAULT_LEG_ANGLES", "DEFAULT_TOLERANCE",
    "MEASURE_MIN", "Delta", "GeometryError", "InconsistentPoseError", "InputError", "IntermediateJacobians", "Jacobians",
    "NonFiniteInputError", "PRESETS", "Pose", "PoseError", "Reason", "RobotFileError", "Singularity",
    "SingularPoseError", "UnreachableError", "DroppedParameterWarning", "JointLimitError", "JointLimits", "Leg", "NotIdealError", "legs", "branch_index", "branch_name", "default_robot", "dump_robot",
    "dumps_robot", "load_robot", "loads_robot", "preset", "status", "calibration", "calibrate", "firmware",
]
