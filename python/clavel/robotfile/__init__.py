"""Robot files: a Delta robot's dimensions in TOML, with explicit units.

A robot file::

    name = "my delta"                          # optional
    units = { length = "mm", angle = "deg" }   # required: length "mm" | "m", angle "deg" | "rad"

    [geometry]
    base_radius = 200.0       # R
    platform_radius = 50.0    # r
    upper_arm = 300.0         # a
    forearm = 800.0           # b
    leg_angles = [0, 120, 240]  # optional, counter-clockwise seen from +z

A robot as built adds per-leg sections (legs 1, 2, 3; any field of :data:`LEG_FIELDS`; a leg
without a section is the nominal one) and joint limits (:data:`LIMIT_FIELDS`, for every leg in
``[limits]``, for one in ``[limits.2]``)::

    [legs.2]
    forearm = 801.2                   # this leg's b
    zero_offset = 0.35                # the encoder zero, an angle
    shoulder_offset = [0.4, -0.2, 0]  # along x_i, y_i, z_i

    [limits]
    actuator_range = [-40, 95]        # theta1, every leg
    elbow_cone = 35

The schema and every error message are in ``docs/ROBOT-FILES.md``. :func:`load_robot` returns the
:class:`~clavel.Delta` (SI units) and the name; :func:`dump_robot` writes one. A file that cannot
be read as a robot raises :class:`~clavel.errors.RobotFileError`, whose message names the file,
the line and the key: ``robot.toml:7: geometry.forearm: must be positive (got -3 mm)``.

Lengths are converted exactly: the decimal text of the file is scaled by a power of ten and
rounded once, so ``457.3`` mm is the same float as ``0.4573`` m, and a robot written in either
unit reads back bit for bit. Angles in degrees are converted with a correctly rounded pi / 180,
and written with the shortest decimal that reads back to the same radians. A robot as built is
written as the vectors of each leg that differ from the nominal leg (:func:`dumps_robot`), so
that it too reads back bit for bit.

The package, one module per concept (this ``__init__`` gathers their public names):

* :mod:`~clavel.robotfile.schema`: the tables and keys, with what each holds;
* :mod:`~clavel.robotfile.scan`: the TOML scanner that finds each key's line, and the nesting bound;
* :mod:`~clavel.robotfile.numbers`: exact lengths and degrees, the shortest text that reads back;
* :mod:`~clavel.robotfile.read`: reading (:func:`load_robot`, :func:`load_robot_file`);
* :mod:`~clavel.robotfile.formats`: the registry of the other formats a robot file may be (firmware
  configs, registered by :mod:`clavel.firmware`), told apart by their content (:func:`file_format`);
* :mod:`~clavel.robotfile.differences`: a robot as built in the file's terms (:func:`leg_differences`);
* :mod:`~clavel.robotfile.write`: writing (:func:`dumps_robot`, :func:`dump_robot`);
* :mod:`~clavel.robotfile.dynamics`: the ``[dynamics]`` table (``DynamicParams``).

The package imports nothing above the model (``clavel.robot``, ``clavel.legs``).
"""

from .differences import (DIFFERENCE_TOLERANCE, LegDifference, exact_leg_angle, leg_deviations, leg_differences,
                          quantity_text)
from .formats import FileFormat, file_format, register_format, registered_formats
from .numbers import ANGLE_UNITS, LENGTH_UNITS, deg_to_rad, decimal_text, rad_to_deg_text, shortest_decimal_text
from .read import PathLike, RobotFile, load_robot, load_robot_file, loads_robot, loads_robot_file
from .scan import MAX_NESTING, check_toml, key_lines
from .schema import FIRMWARE_FIELDS, GEOMETRY_FIELDS, LEG_FIELDS, LIMIT_FIELDS
from .write import UnitsLike, dump_robot, dumps_robot, robot_kwargs

__all__ = ["LENGTH_UNITS", "ANGLE_UNITS", "GEOMETRY_FIELDS", "LEG_FIELDS", "LIMIT_FIELDS", "MAX_NESTING",
           "DIFFERENCE_TOLERANCE", "FIRMWARE_FIELDS", "RobotFile", "LegDifference", "load_robot", "loads_robot",
           "load_robot_file", "loads_robot_file", "file_format", "dump_robot",
           "dumps_robot", "deg_to_rad", "rad_to_deg_text", "leg_deviations", "leg_differences", "exact_leg_angle",
           "key_lines", "check_toml", "robot_kwargs", "shortest_decimal_text", "decimal_text", "quantity_text", "PathLike",
           "UnitsLike", "FileFormat", "register_format", "registered_formats"]
