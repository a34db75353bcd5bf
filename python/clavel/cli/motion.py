"""``clavel motion``: a path in (the pick-and-place cycle, CSV waypoints or G-code), timed by a
law, checked along its samples, and the motor sizing out (``clavel.motion``)."""

from __future__ import annotations

import argparse
import json
import math
import os
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np

from ..errors import InputError
from ..robot import Delta
from ._common import (CONVENTION_NAMES, EXIT_NO, EXIT_OK, FORMATS, Columns, UsageError, _add_robot_options, _branch,
                      _choice, _emit, _format_from_extension, _metavar, _Parser, _precision, _Writer)
from ._dynamics import LENGTHS, _robot_and_dynamics, _triple

if TYPE_CHECKING:
    from ..motion import CheckReport, JointMotion, Path, Trajectory
    from ..motion.drives import MotorFit
    from ..motion.sizing import CycleSizing

LAWS = ("jerk", "trapezoid", "topp")
#: The corner blends (clavel.motion.paths.BLENDS, named here so that the parser imports no motion code).
BLENDS = ("arc", "clothoid")

_EPILOG = """\
examples:
  clavel motion --preset industrial                    # the 25/305/25 mm cycle, jerk-limited
  clavel motion --preset industrial --law topp --max-torque 60 --max-joint-speed 8
  clavel motion --preset industrial --units mm --cycle --center 0,0,-900 --corner-radius 10
  clavel motion --preset industrial --units mm --corner-radius 20 --blend clothoid   # no torque steps
  clavel motion --preset industrial --motors examples/motors.toml --plot cycle.png  # which motors fit
  clavel motion --robot my.toml --dynamics my-masses.toml --gcode part.gcode --origin 0,0,-850 --units mm
  clavel motion --preset default --waypoints path.csv --samples samples.csv --plot cycle.png
  clavel motion --preset industrial --report motion.html
  clavel motion --preset desktop --convention klipper --shoulder-height 250 --units mm --center 0,0,40 --width 80
output: the cycle time, a row per actuator (peak and RMS torque at the arm, peak speed and power,
the motor's peak and RMS torque and peak speed), and the findings along the path (leaves the
workspace, near or across a singularity, branch or assembly switch, joint limit, speed,
acceleration or torque bound, also between samples), each with its time and position; with
--motors, a row per motor and gear ratio (fits, margin, the limiting figure).
exit status: 0 nothing found, 1 some finding (the motion is not feasible as asked) or no motor
of --motors fits, 2 usage or input error."""


def add_motion_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``motion`` subcommand to ``sub``."""
    p = sub.add_parser("motion", help="time a path, check it along its samples and size the motors",
                       description="Times a path (the pick-and-place cycle, CSV waypoints, or G-code) with a "
                                   "trapezoidal, jerk-limited or time-optimal (TOPP-RA) law, checks every sample "
                                   "and reports the motor sizing of the simplified dynamic model "
                                   "(docs/DYNAMICS.md).", epilog=_EPILOG)
    _add_robot_options(p)
    p.add_argument("--dynamics", metavar="FILE",
                   help="the dynamic parameters (a [dynamics] table); default: the robot file's own "
                        "[dynamics] table, or the preset's")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--cycle", action="store_true", help="the pick-and-place cycle (the default)")
    src.add_argument("--waypoints", metavar="FILE", help="CSV waypoints with units in the header (x_mm,y_mm,z_mm)")
    src.add_argument("--gcode", metavar="FILE", help="a G-code program (G0-G3, G4, G17, G20/G21, G90/G91)")
    p.add_argument("--units", type=_choice("length unit", LENGTHS), default="m", metavar=_metavar(LENGTHS),
                   help="the unit of lengths in the options and the samples (default: m); speeds per s")
    p.add_argument("--center", type=_triple, metavar="X,Y,Z",
                   help="the cycle's centre, midway between pick and place (default: on the axis, 40%% down the "
                        "reach)")
    p.add_argument("--height", type=float, default=None, help="the cycle's height, in --units (default 25 mm: 0.025 in m, 25 with --units mm)")
    p.add_argument("--width", type=float, default=None, help="the cycle's width, in --units (default 305 mm: 0.305 in m, 305 with --units mm)")
    p.add_argument("--corner-radius", type=float, default=0.0,
                   help="round the cycle's corners, or the corners between straight moves of --waypoints and "
                        "--gcode, with this radius, in --units (--blend; default 0: sharp, the motion stops at each)")
    p.add_argument("--blend", type=_choice("blend", BLENDS), default="arc", metavar=_metavar(BLENDS),
                   help="how --corner-radius rounds the corners: arc (circular: the curvature, and so the torque, "
                        "steps at each join) or clothoid (clothoid pairs between the same points: continuous "
                        "curvature, no torque step; tightest radius 0.53 times --corner-radius) (default: arc)")
    p.add_argument("--direction", type=float, default=0.0, help="the cycle's direction, degrees from +x")
    p.add_argument("--dwell", type=float, default=0.0, help="pause at pick and place, s")
    p.add_argument("--one-way", action="store_true", help="the cycle's first half only (pick to place)")
    p.add_argument("--origin", type=_triple, metavar="X,Y,Z",
                   help="the point of the G-code's zero, in the G-code's units (mm, or inches after a leading G20) "
                        "and in --convention's frame (default: clavel's base frame)")
    p.add_argument("--convention", type=_choice("convention", CONVENTION_NAMES), default="clavel",
                   metavar=_metavar(CONVENTION_NAMES),
                   help="the frame of the positions in (--center, --direction, --origin, the waypoints and the "
                        "G-code) and out (the findings, --samples): a firmware's, e.g. klipper's bed frame "
                        "(default: clavel's base frame; docs/CONVENTIONS.md)")
    p.add_argument("--shoulder-height", type=float, default=None, metavar="LENGTH",
                   help="klipper, rrf: the shoulders' height above the bed, in --units (default: the robot file's)")
    p.add_argument("--rapid", type=float, default=None, help="the G0 speed (default: --speed)")
    p.add_argument("--law", type=_choice("law", LAWS), default="jerk", metavar=_metavar(LAWS),
                   help="the time law: jerk-limited, trapezoid, or topp (time-optimal under the --max-* limits)")
    p.add_argument("--speed", type=float, default=None,
                   help="the Cartesian speed bound, in --units per s: the jerk and trapezoid laws' speed along the "
                        "path (default 2 m/s: 2 in m, 2000 with --units mm), a bound of TOPP's; when given, checked on the motion for every law")
    p.add_argument("--accel", type=float, default=None,
                   help="the Cartesian acceleration bound (per axis), in --units per s^2: the laws' acceleration "
                        "along the path (default 30 m/s^2: 30000 with --units mm), a bound of TOPP's; when given, checked on the motion "
                        "(corners add a centripetal part the jerk and trapezoid laws do not see)")
    p.add_argument("--jerk", type=float, default=None, help="the jerk bound of the jerk law, in --units per s^3 (default 1500 m/s^3: 1.5e6 with --units mm)")
    p.add_argument("--max-joint-speed", type=float, default=None, metavar="RAD_S", help="joint speed limit, rad/s")
    p.add_argument("--max-joint-accel", type=float, default=None, metavar="RAD_S2",
                   help="joint acceleration limit, rad/s^2")
    p.add_argument("--max-torque", type=float, default=None, metavar="NM", help="torque limit at the arm, N m")
    p.add_argument("--margin", type=float, default=0.05,
                   help="singularity margin on the leg measure and |det J_p| (default 0.05)")
    p.add_argument("--limit-margin", type=float, default=None, metavar="FRACTION",
                   help="--law topp plans within the limits less this fraction, so that its sampled motion "
                        "keeps the limits themselves (default: 1 %%, doubled up to 3 times while the check "
                        "still finds a limit exceeded)")
    p.add_argument("--refine", type=int, default=16, metavar="N",
                   help="between two samples where a limit is within 5 %% of being reached, check N times finer "
                        "(from the motion itself), so an excess between samples is found (default 16; 0: the "
                        "samples alone)")
    p.add_argument("--motors", metavar="FILE",
                   help="a motors file (catalogue motors, candidate gear ratios, joint friction and gearbox "
                        "efficiency; examples/motors.toml): which motors fit the cycle at which ratio, with what "
                        "margin; exit 1 when none does")
    p.add_argument("--dt", type=float, default=1e-3, help="the sampling step, s (default 0.001)")
    p.add_argument("--branch", type=_branch, default="out", help="knees: out, in, out,in,out or 0-7 (default: out)")
    p.add_argument("--format", type=_choice("format", FORMATS), default=None, metavar=_metavar(FORMATS),
                   help="output format (default: table, or the --output file's extension)")
    p.add_argument("--precision", type=_precision, default=None, metavar="N", help="decimals of every number")
    p.add_argument("--output", metavar="FILE", help="write the results to FILE instead of stdout")
    p.add_argument("--samples", metavar="FILE", help="also write every sample (t, p, v, a, theta1, rates, torques) "
                                                     "as CSV")
    p.add_argument("--plot", metavar="FILE", help="also write a PNG of the speed, joint rates and torques (with "
                                                  "--motors, and the best motor's torque-speed envelope with the "
                                                  "cycle's points)")
    p.add_argument("--report", metavar="FILE", help="also write an HTML page: the pick-and-place cycle's sizing "
                                                    "(and the fit of the --motors), and the worst-case maps over "
                                                    "the workspace (at --speed and --accel)")
    p.set_defaults(_parser=p)


def _positive(value: float | None, name: str, default: float) -> float:
    v = default if value is None else value
    if not (v > 0 and math.isfinite(v)):
        raise UsageError(f"{name} must be a positive number, got {value}")
    return float(v)


def _path(args: argparse.Namespace, robot: Delta, scale: float) -> Path:
    from ..motion import paths, sources
    from ..motion.report import default_cycle_centre

    if args.corner_radius < 0 or not math.isfinite(args.corner_radius):
        raise UsageError(f"--corner-radius must be >= 0, got {args.corner_radius}")
    conv, bed = _frame(args, scale)
    if args.waypoints or args.gcode:
        if args.waypoints:
            read = _to_clavel(sources.read_waypoints(args.waypoints), conv, bed)
        else:
            origin = np.zeros(3) if args.origin is None else np.asarray(args.origin) * _gcode_unit(args.gcode)
            rapid = _positive(args.rapid, "--rapid", (args.speed or 2.0 / scale)) * scale
            read = _to_clavel(sources.read_gcode(args.gcode, origin=origin, rapid=rapid), conv, bed)
        # Corners between straight moves rounded (the motion no longer stops there), in clavel's frame.
        return paths.blend_corners(read, args.corner_radius * scale, args.blend) if args.corner_radius > 0 else read
    centre = default_cycle_centre(robot) if args.center is None else conv.position_to_p(
        np.asarray(args.center) * scale, bed)
    height = 0.025 if args.height is None else args.height * scale
    width = 0.305 if args.width is None else args.width * scale
    turned = conv.vector_to_clavel([math.cos(math.radians(args.direction)), math.sin(math.radians(args.direction)), 0])
    return paths.pick_and_place(centre, height=height, width=width, direction=math.atan2(turned[1], turned[0]),
                                corner_radius=args.corner_radius * scale, dwell=args.dwell,
                                round_trip=not args.one_way, blend=args.blend)


def _unit_slips(args: argparse.Namespace, robot: Delta, scale: float) -> list[str]:
    """Notes on lengths orders of magnitude off the robot's reach: the cycle's options in the
    other unit than meant, an --origin in m for a G-code in mm."""
    notes = []
    reach = robot.reach
    other = "mm" if args.units == "m" else "m"
    for name in ("height", "width", "center"):
        value = getattr(args, name)
        if value is None or args.gcode or args.waypoints:
            continue
        size = float(np.linalg.norm(np.atleast_1d(value))) * scale
        if size > 10 * reach or (args.units == "mm" and 0 < size < reach / 1000):
            notes.append(f"--{name} {','.join(f'{x:g}' for x in np.atleast_1d(value))} {args.units} is "
                         f"{size / reach:.3g} times the robot's reach ({reach:g} m): did you mean --units {other}?")
    if args.gcode and args.origin is not None:
        size = float(np.linalg.norm(args.origin)) * _gcode_unit(args.gcode)
        if 0 < size < reach / 100:
            unit = "in" if _gcode_unit(args.gcode) > 1e-3 else "mm"
            notes.append(f"--origin is in the G-code's units ({unit}): {','.join(f'{x:g}' for x in args.origin)} "
                         f"{unit} is within {size * 1e3:.3g} mm of the base's centre; did you give it in m?")
    return notes


def _frame(args: argparse.Namespace, scale: float) -> tuple[Any, float | None]:
    """``--convention``'s :class:`~clavel.conventions.Convention` and, for a bed frame, the
    shoulders' height above the bed (m): ``--shoulder-height`` or the robot file's."""
    from ..conventions import convention
    from ..robotfile import load_robot_file

    conv = convention(args.convention)
    if args.shoulder_height is not None and not conv.bed_frame:
        raise UsageError(f"--shoulder-height is for the bed frames (--convention klipper or rrf), not "
                         f"--convention {conv.name}")
    if not conv.bed_frame:
        return conv, None
    if args.shoulder_height is not None:
        return conv, float(args.shoulder_height) * scale
    height = load_robot_file(args.robot).shoulder_height if args.robot else None
    if height is None:
        raise UsageError(f"--convention {conv.name} puts the origin on the bed: give --shoulder-height (in --units), "
                         f"a printer.cfg or config.g as --robot, or a robot file with [firmware] shoulder_height")
    return conv, float(height)


def _to_clavel(path: Path, conv: Any, bed: float | None) -> Path:
    """A path given in ``conv``'s frame, in clavel's base frame (a rigid motion of each segment)."""
    from ..motion import paths

    if conv.name == "clavel":
        return path
    segments: list[Any] = []
    for seg in path.segments:
        if isinstance(seg, paths.Arc):
            segments.append(paths.Arc(conv.position_to_p(seg.center, bed), conv.position_to_p(seg.start_point, bed),
                                      conv.vector_to_clavel(seg.normal), seg.angle, seg.speed))
        elif isinstance(seg, paths.Line):
            segments.append(paths.Line(conv.position_to_p(seg.p0, bed), conv.position_to_p(seg.p1, bed), seg.speed))
        else:  # pragma: no cover - the paths have lines and arcs only
            raise InputError(f"a path segment of kind {type(seg).__name__} cannot be turned into clavel's frame")
    return paths.Path(segments, path.dwell)


def _gcode_unit(path: str) -> float:
    """Metres per unit of a G-code file at its start: 0.0254 after a G20 that comes before any
    G21, else 0.001 (mm, G21, G-code's default), so that --origin is in the file's own units."""
    import re as _re

    from .._files import read_text

    for line in read_text(path, kind="data").splitlines():
        code = _re.sub(r"\(.*?\)|;.*", "", line).upper()
        m = _re.search(r"\bG0*2([01])\b", code)
        if m:
            return 0.0254 if m.group(1) == "0" else 1e-3
    return 1e-3


#: The findings that a limit was exceeded (what --limit-margin is for).
_LIMIT_KINDS = ("joint_speed", "joint_acceleration", "torque", "speed", "acceleration")


def _run_motion(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..motion import MotionLimits, check, timelaw
    from ..motion.sizing import cycle_sizing

    scale = 1e-3 if args.units == "mm" else 1.0
    robot, params = _robot_and_dynamics(args)
    if params is None:
        err.write("clavel: note: no dynamic parameters: joint speeds and accelerations only, no torques or motor "
                  "sizing; give --dynamics FILE (a [dynamics] table, e.g. examples/industrial-dynamics.toml; "
                  "docs/DYNAMICS.md) or a robot file with a [dynamics] table\n")
    path = _path(args, robot, scale)
    for note in _unit_slips(args, robot, scale):
        err.write(f"clavel: note: {note}\n")
    speed = _positive(args.speed, "--speed", 2.0 / scale) * scale
    accel = _positive(args.accel, "--accel", 30.0 / scale) * scale
    jerk = _positive(args.jerk, "--jerk", 1500.0 / scale) * scale
    dt = _positive(args.dt, "--dt", 1e-3)
    if not 0 <= args.margin <= 1:
        raise UsageError(f"--margin must be in [0, 1], got {args.margin}")
    if args.refine < 0:
        raise UsageError(f"--refine must be a whole number >= 0, got {args.refine}")
    catalogue = None
    if args.motors:
        from ..motion.drives import load_motors
        if params is None:
            raise UsageError("--motors needs the dynamic parameters (--dynamics)")
        if not os.path.exists(args.motors):
            raise UsageError(f"--motors: no file {args.motors!r}")
        catalogue = load_motors(args.motors)
    try:
        limits = MotionLimits(joint_speed=args.max_joint_speed, joint_acceleration=args.max_joint_accel,
                              torque=args.max_torque)
    except InputError as e:
        raise UsageError(str(e)) from None
    if limits.torque is not None and params is None:
        raise UsageError("--max-torque needs the dynamic parameters (--dynamics)")
    if args.law == "topp":
        from ..motion.topp import time_optimal
        topp_limits = MotionLimits(joint_speed=limits.joint_speed, joint_acceleration=limits.joint_acceleration,
                                   torque=limits.torque, speed=speed if args.speed is not None else None,
                                   acceleration=accel if args.accel is not None else None)
        if not topp_limits.any:
            raise UsageError("--law topp needs some limit: --max-joint-speed, --max-joint-accel, --max-torque, "
                             "--speed or --accel")
        from ..motion.topp import TOPPError
        if args.limit_margin is not None and not 0 <= args.limit_margin < 1:
            raise UsageError(f"--limit-margin must be a fraction in [0, 1), got {args.limit_margin}")
        margins = [args.limit_margin] if args.limit_margin is not None else [0.01, 0.02, 0.04, 0.08]
        for margin in margins:
            try:
                trajectory, _ = time_optimal(robot, path, topp_limits.scaled(1.0 - margin) if margin else topp_limits,
                                             params, branch=args.branch, dt=dt)
            except TOPPError as e:
                if e.reason == "missing":
                    raise
                err.write(f"clavel: no: {e}\n")   # the answer is no: no feasible motion
                return EXIT_NO
            report = check(robot, trajectory, params, topp_limits, branch=args.branch, inverse_margin=args.margin,
                           direct_margin=args.margin, refine=args.refine)
            if not any(f.kind in _LIMIT_KINDS for f in report.findings):
                break
        if len(margins) > 1 and margin > margins[0]:
            err.write(f"clavel: note: planned within the limits less {100 * margin:g} % (less "
                      f"{100 * margins[0]:g} % still exceeded a limit between TOPP's grid points)\n")
    else:
        law = timelaw.JerkLimited(speed, accel, jerk) if args.law == "jerk" else timelaw.Trapezoidal(speed, accel)
        trajectory = timelaw.timed(path, law, dt)
        # The Cartesian bounds given are checked too (the laws bound the speed and acceleration
        # along the path; a corner adds the centripetal part, which they do not see).
        limits = MotionLimits(joint_speed=limits.joint_speed, joint_acceleration=limits.joint_acceleration,
                              torque=limits.torque, speed=speed if args.speed is not None else None,
                              acceleration=accel if args.accel is not None else None)
        report = check(robot, trajectory, params, limits, branch=args.branch, inverse_margin=args.margin,
                       direct_margin=args.margin, refine=args.refine)
    motion = report.motion
    sizing = None
    fits: list[MotorFit] | None = None
    if params is not None and (motion.status == 0).all():
        sizing = cycle_sizing(robot, params, trajectory, args.branch)
        if catalogue is not None:
            from ..motion.drives import catalogue_fits
            fits = catalogue_fits(robot, params, trajectory, catalogue, args.branch)
    fmt = args.format or _format_from_extension(args.output) or "table"
    conv, bed = _frame(args, scale)
    shown = report
    if conv.name != "clavel":  # the findings' positions in the convention's frame
        import dataclasses

        shown = dataclasses.replace(report, findings=[dataclasses.replace(
            f, position=tuple(float(x) for x in conv.p_to_position(np.asarray(f.position), bed)))
            for f in report.findings])
    tag = "" if conv.name == "clavel" else f"_{conv.name}"
    _emit(_format(fmt, args.precision, trajectory, motion, sizing, shown, fits, tag), args.output, out)
    if args.samples:
        _emit(_samples(trajectory, motion, scale, args.units, conv, bed), args.samples, out)
    if args.plot:
        from ..figures import png_bytes
        from ..motion.dynamics import InverseDynamics
        from ..motion.report import cycle_figure
        if not isinstance(motion, InverseDynamics):
            raise UsageError("--plot needs the dynamic parameters (--dynamics)")
        with open(args.plot, "wb") as f:
            f.write(png_bytes(cycle_figure(trajectory, motion, fits[0] if fits else None)))
    if args.report:
        from ..motion.report import motion_page
        if params is None:
            raise UsageError("--report needs the dynamic parameters (--dynamics)")
        name = args.preset or (args.robot and args.robot.rsplit("/", 1)[-1]) or "default"
        with open(args.report, "w", encoding="utf-8") as page:
            page.write(motion_page(robot, params, name, speed=speed, acceleration=accel, jerk=jerk, motors=catalogue))
        err.write(f"clavel: wrote {args.report}\n")
    none_fits = fits is not None and not any(f.fits for f in fits)
    if none_fits and fits:
        best = fits[0]
        err.write(f"clavel: no: no motor of {args.motors} fits the cycle; the closest, {best.motor.name} at "
                  f"{best.ratio_text}:1, lacks {-100 * best.margin:.1f} % ({best.limiting})\n")
    elif catalogue is not None and fits is None:
        err.write("clavel: note: no motor sizing: some samples failed\n")
    if report.ok:
        return EXIT_NO if none_fits else EXIT_OK
    first = report.findings[0]
    err.write(f"clavel: no: {len(report.findings)} finding(s); first: {first.message}\n")
    return EXIT_NO


def _rows(trajectory: Trajectory, motion: JointMotion, sizing: CycleSizing | None) -> list[dict[str, Any]]:
    if sizing is not None:
        return sizing.rows()
    ok = motion.status == 0
    rate = np.where(ok[:, None], np.abs(motion.theta1_dot), np.nan)
    return [{"actuator": i + 1, "peak_speed_rad_s": float(np.nanmax(rate[:, i])) if ok.any() else math.nan}
            for i in range(3)]


def _format(fmt: str, precision: int | None, trajectory: Trajectory, motion: JointMotion, sizing: CycleSizing | None,
            report: CheckReport, fits: list[MotorFit] | None = None, tag: str = "") -> str | bytes:
    rows = _rows(trajectory, motion, sizing)
    motor_rows = [f.row() for f in fits] if fits else []
    findings = [{"kind": f.kind, "leg": f.leg, "t_start_s": f.t_start, "t_end_s": f.t_end,
                 f"x{tag}_m": f.position[0], f"y{tag}_m": f.position[1], f"z{tag}_m": f.position[2], "value": f.value,
                 "limit": f.limit, "message": f.message} for f in report.findings]
    if fmt == "json":
        def clean(x: object) -> object:
            return None if isinstance(x, float) and not math.isfinite(x) else x
        doc = {"cycle_time_s": trajectory.duration, "samples": int(trajectory.t.size),
               "actuators": [{k: clean(v) for k, v in r.items()} for r in rows],
               "findings": [{k: clean(v) for k, v in f.items()} for f in findings]}
        if fits is not None:
            doc["motors"] = [{k: clean(v) for k, v in r.items()} for r in motor_rows]
        return json.dumps(doc, indent=2) + "\n"
    writer = _Writer(fmt, precision)
    names = list(rows[0])
    cols: Columns = [(n, "num" if n != "actuator" else "str", [r[n] for r in rows]) for n in names]
    table = writer.finish(names, [c[1] for c in cols], [writer.chunk(cols)])
    if isinstance(table, bytes) or fmt == "csv":  # npy (binary), or csv: the table alone
        return table
    lines = [f"cycle time {trajectory.duration:.4f} s, {trajectory.t.size} samples", table.rstrip("\n")]
    if sizing is None and hasattr(motion, "torque"):
        lines.append("(no sizing: some samples failed)")
    if motor_rows:
        names = list(motor_rows[0])
        mcols: Columns = [(n, "num" if isinstance(motor_rows[0][n], float) else "str", [r[n] for r in motor_rows])
                          for n in names]
        lines.append("motors (motor side, with the joint friction and gearbox efficiency of the motors file):")
        mwriter = _Writer(fmt, precision)
        mtable = mwriter.finish(names, [c[1] for c in mcols], [mwriter.chunk(mcols)])
        lines.append(mtable.rstrip("\n") if isinstance(mtable, str) else "")
    lines.append("findings: none" if report.ok else "findings:")
    lines += [f"  {f.message}" for f in report.findings]
    return "\n".join(lines) + "\n"


def _samples(trajectory: Trajectory, motion: JointMotion, scale: float, unit: str, conv: Any = None,
             bed: float | None = None) -> str:
    cols = [("t_s", trajectory.t)]
    p, v, a, tag = trajectory.p, trajectory.v, trajectory.a, ""
    if conv is not None and conv.name != "clavel":  # positions, velocities, accelerations in its frame
        p, v, a, tag = conv.p_to_position(p, bed), conv.vector_from_clavel(v), conv.vector_from_clavel(a), \
            f"_{conv.name}"
    for name, data, u in (("x", p[:, 0], unit), ("y", p[:, 1], unit), ("z", p[:, 2], unit)):
        cols.append((f"{name}{tag}_{u}", data / scale))
    for k, axis in enumerate("xyz"):
        cols.append((f"v{axis}{tag}_{unit}_s", v[:, k] / scale))
    for k, axis in enumerate("xyz"):
        cols.append((f"a{axis}{tag}_{unit}_s2", a[:, k] / scale))
    for i in range(3):
        cols.append((f"theta1_{i + 1}_rad", motion.theta1[:, i]))
    for i in range(3):
        cols.append((f"theta1_dot_{i + 1}_rad_s", motion.theta1_dot[:, i]))
    for i in range(3):
        cols.append((f"theta1_ddot_{i + 1}_rad_s2", motion.theta1_ddot[:, i]))
    if hasattr(motion, "torque"):
        for i in range(3):
            cols.append((f"torque_{i + 1}_Nm", motion.torque[:, i]))
    cols.append(("status", motion.status.astype(float)))
    header = ",".join(c[0] for c in cols)
    data = np.column_stack([c[1] for c in cols])
    lines = [header] + [",".join(repr(float(x)) if np.isfinite(x) else "nan" for x in row) for row in data]
    return "\n".join(lines) + "\n"
