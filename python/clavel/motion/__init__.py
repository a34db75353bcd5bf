"""Motion: paths, time laws, exact joint motion, inverse dynamics and motor sizing.

* :mod:`~clavel.motion.params`: the inertial parameters (:class:`DynamicParams`) and their files;
* :mod:`~clavel.motion.dynamics`: joint rates and accelerations along a motion, the Jacobians'
  time derivatives, the simplified inverse dynamics, energy;
* :mod:`~clavel.motion.paths`: lines, arcs, paths, the pick-and-place cycle;
  :mod:`~clavel.motion.sources`: CSV waypoints and G-code;
* :mod:`~clavel.motion.timelaw`: trapezoidal and jerk-limited laws, sampled trajectories;
  :mod:`~clavel.motion.topp`: time-optimal scaling with TOPP-RA;
* :mod:`~clavel.motion.limits` and :mod:`~clavel.motion.checks`: bounds and the findings along a
  trajectory (also between samples);
* :mod:`~clavel.motion.drives`: joint friction, gearbox efficiency, motors' torque-speed envelopes
  and which catalogue motors fit a cycle;
* :mod:`~clavel.motion.identify`: the dynamic parameters identified from measured motion and
  torques (least squares on the model's linear-in-parameters form);

The model and its assumptions: ``docs/DYNAMICS.md``. Units SI, frames as in
``docs/CONVENTIONS.md``.

>>> import clavel
>>> from clavel.motion import DynamicParams, gravity_torques
>>> robot = clavel.preset("default")
>>> tau = gravity_torques(robot, DynamicParams(platform_mass=1.0), [0.0, 0.0, -0.8])  # N m
>>> bool(abs(tau[0] - tau[1]) < 1e-12 and tau[0] > 0)   # on the axis every leg holds the same
True
"""

from .dynamics import (Energy, InverseDynamics, JointMotion, energy, gravity_torques, inverse_dynamics,
                       inverse_dynamics_joint, jacobian_rates, joint_motion, platform_motion)
from .checks import CheckReport, Finding, check
from .limits import MotionLimits
from .paths import Arc, Clothoid, Line, Path, blend_corners, corner_blend, pick_and_place, polyline
from .sources import parse_gcode, parse_waypoints, read_gcode, read_waypoints
from .timelaw import MAX_SAMPLES, JerkLimited, SampleLimitError, Trajectory, Trapezoidal, timed
from .topp import TOPPError, time_optimal
from .drives import Drive, Motor, MotorCatalogue, MotorFit, drive_torques, fit_motors, load_motors, loads_motors
from .identify import Identification, identify, read_identification_csv, regressor
from .params import (DynamicParams, dump_dynamics, dumps_dynamics, load_dynamics, load_robot_with_dynamics,
                     loads_dynamics, loads_robot_with_dynamics)

__all__ = [
    "DynamicParams", "dump_dynamics", "dumps_dynamics", "load_dynamics", "loads_dynamics", "load_robot_with_dynamics",
    "loads_robot_with_dynamics", "Energy", "InverseDynamics", "JointMotion", "energy", "gravity_torques",
    "inverse_dynamics", "inverse_dynamics_joint", "jacobian_rates", "joint_motion", "platform_motion",
    "CheckReport", "Finding", "check", "MotionLimits", "Arc", "Line", "Path", "pick_and_place", "polyline",
    "parse_gcode", "parse_waypoints", "read_gcode", "read_waypoints", "JerkLimited", "Trajectory", "Trapezoidal",
    "timed", "MAX_SAMPLES", "SampleLimitError", "TOPPError", "time_optimal", "Clothoid", "blend_corners",
    "corner_blend", "Drive", "Motor", "MotorCatalogue", "MotorFit", "drive_torques", "fit_motors", "load_motors",
    "loads_motors", "Identification", "identify", "read_identification_csv", "regressor",
]
