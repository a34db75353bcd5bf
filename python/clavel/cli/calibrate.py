"""``clavel calibrate``: identifies an as-built robot from measurements (``clavel.calibration``,
docs/CALIBRATION.md). The summary goes to stdout (text or JSON), the calibrated robot to
``--output`` (a robot file), the Klipper settings with ``--klipper``, an HTML page of the
residuals with ``--report``. Data that cannot determine the parameters end with exit 1 and the
combinations named."""

from __future__ import annotations

import argparse
import json
import math
from typing import TYPE_CHECKING, Any, TextIO

from ..conventions import CONVENTIONS, Convention
from ._common import (CONVENTION_NAMES, EXIT_NO, EXIT_OK, UsageError, _add_robot_options, _choice, _emit, _metavar,
                      _Parser, _robot_file, _stage)
from ._common import _json_safe

if TYPE_CHECKING:
    from ..calibration import Suggestion
    from ..calibration.data import Data

_KINDS = ("positions", "probe", "distances")
_LOSSES = ("linear", "soft_l1", "huber", "cauchy")
_FORMATS = ("text", "json")

_EPILOG = """\
examples:
  clavel calibrate --robot nominal.toml --measurements tracker.csv --frame unknown --output as-built.toml
  clavel calibrate --preset desktop --measurements probe.csv --kind probe --parameters klipper --klipper
  clavel calibrate --robot nominal.toml --measurements cube.csv --kind distances --loss soft_l1 --format json
  clavel calibrate --robot nominal.toml --measurements few.csv --parameters encoder,forearm --suggest 5
  clavel calibrate --robot printer.cfg --convention klipper --measurements probe.csv --kind probe --klipper

Measurements are CSV with the unit in each column's name, in clavel's base frame or, with
--convention, in a firmware's (positions and angles as that firmware gives them; the bed frames
of klipper and rrf need the shoulders' height: the robot file's, or --shoulder-height):
  positions: theta1_1_deg,theta1_2_deg,theta1_3_deg,x_mm,y_mm,z_mm  (recorded angles, measured position)
  probe:     x_mm,y_mm,z_mm  (the commanded position at which the probe triggered)
  distances: x1_mm,y1_mm,z1_mm,x2_mm,y2_mm,z2_mm,distance_mm  (two commanded positions, the measured distance)
Exit status: 0 calibrated, 1 the data cannot determine the parameters (named), 2 usage or input error."""


def _positive_mm(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid length {text!r}: not a number (mm)") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"invalid length {text!r}: must be a positive number of mm")
    return v


def _number_mm(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid length {text!r}: not a number (mm)") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"invalid length {text!r}: must be finite")
    return v


def _three_mm(text: str) -> list[float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"invalid {text!r}: three values A,B,C in mm (stepper_a, b, c)")
    return [_number_mm(p) for p in parts]


def add_calibrate_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``calibrate`` subcommand to ``sub``."""
    c = sub.add_parser("calibrate", help="identify the as-built robot from measurements",
                       description="Fits the parameters of the general leg model (deviations from the starting "
                                   "robot, --robot or --preset) to measurements: positions at recorded angles, "
                                   "probe heights on a plane, or distances between commanded positions. "
                                   "Gauge freedoms are removed and named; combinations the data cannot "
                                   "determine are refused (exit 1) or, with --deficient fix, held at their "
                                   "starting values. docs/CALIBRATION.md.",
                       epilog=_EPILOG)
    _add_robot_options(c)
    c.add_argument("--measurements", metavar="FILE", required=True, help="the measurements (CSV, units in the header)")
    c.add_argument("--kind", type=_choice("data kind", _KINDS), default="positions", metavar=_metavar(_KINDS),
                   help="what the file holds (default: positions)")
    c.add_argument("--convention", type=_choice("convention", CONVENTION_NAMES), default="clavel",
                   metavar=_metavar(CONVENTION_NAMES),
                   help="the frame of the measurements and of the suggestions (positions, angles and leg order; "
                        "default: clavel's base frame; docs/CONVENTIONS.md)")
    c.add_argument("--frame", type=_choice("frame", ("robot", "unknown")), default="robot", metavar="{robot,unknown}",
                   help="positions: measured in the robot's base frame, or in an instrument frame estimated too "
                        "(default: robot)")
    c.add_argument("--parameters", default="full", metavar="SET",
                   help="encoder, klipper, full (default), or a comma-separated list of names "
                        "(e.g. zero_offset,leg2.forearm,shoulder_radius)")
    c.add_argument("--loss", type=_choice("loss", _LOSSES), default="linear", metavar=_metavar(_LOSSES),
                   help="linear (least squares, default) or a robust loss for data with outliers")
    c.add_argument("--f-scale", type=_positive_mm, metavar="MM",
                   help="the robust loss's scale, mm (default: from the residuals)")
    c.add_argument("--deficient", type=_choice("choice", ("refuse", "fix")), default="refuse",
                   metavar="{refuse,fix}",
                   help="combinations the data cannot determine: refuse (exit 1, default) or fix them at their "
                        "starting values")
    c.add_argument("--resolution", type=_positive_mm, default=1.0, metavar="MM",
                   help="a combination whose standard error exceeds this is not determined (default: 1 mm)")
    c.add_argument("--sigma", type=_positive_mm, metavar="MM",
                   help="the measurement noise (one standard deviation, mm) for the error bars "
                        "(default: estimated from the residuals)")
    c.add_argument("--commanded-by", metavar="FILE",
                   help="probe and distance data: the robot file whose inverse kinematics commanded the "
                        "positions (default: the starting robot)")
    c.add_argument("--output", metavar="FILE", help="write the calibrated robot to this robot file (TOML)")
    c.add_argument("--units", type=_choice("length unit", ("mm", "m")), default="mm", metavar="{mm,m}",
                   help="length unit of the robot file written (default: mm)")
    c.add_argument("--format", type=_choice("format", _FORMATS), default="text", metavar=_metavar(_FORMATS),
                   help="the summary on stdout (default: text)")
    c.add_argument("--klipper", action="store_true", help="also give the Klipper settings and what Klipper cannot express")
    c.add_argument("--shoulder-height", type=_positive_mm, metavar="MM",
                   help="the shoulders' height above the bed (mm): places the bed frame of --convention klipper or "
                        "rrf and of --klipper's settings (default: the robot file's)")
    c.add_argument("--position-endstop", type=_three_mm, metavar="A,B,C",
                   help="--klipper: the current position_endstop of stepper_a, b, c (mm), for the new ones "
                        "(default: a printer.cfg robot's own)")
    c.add_argument("--suggest", type=int, default=0, metavar="N",
                   help="also suggest N poses where measuring would best improve the conditioning")
    c.add_argument("--report", metavar="FILE.html", help="write an HTML page of the residuals before and after")
    c.set_defaults(_parser=c)


def _suggestion_dict(s: Suggestion) -> dict[str, Any]:
    out = {"positions_m": s.positions.tolist(), "theta1_rad": s.theta1.tolist(),
           "sigma_min_after": s.sigma_min.tolist(), "sigma_min_now": s.sigma_min_now}
    if s.second is not None:
        out["second_m"] = s.second.tolist()
    return out


def _to_base_frame(data: Data, conv: Convention, height: float | None) -> Data:
    """Measurements in ``conv``'s frame (and its angle sense and leg order) -> clavel's base frame."""
    from .. import calibration as cal

    if isinstance(data, cal.Positions):
        return cal.Positions(conv.angles_to_theta1(data.theta1), conv.position_to_p(data.p, height), data.frame,
                             data.rows)
    if isinstance(data, cal.Probes):
        return cal.Probes(conv.position_to_p(data.points, height), data.rows)
    return cal.Distances(conv.position_to_p(data.first, height), conv.position_to_p(data.second, height),
                         data.distance, data.rows)


def _fitted_shoulder_height(result: Any, height: float | None) -> float | None:
    """The calibrated robot's shoulders above the bed (m, at x = y = 0) for its ``[firmware]``
    section: from the bed plane probe data fit (the bed at z = -shoulder_height of clavel's base
    frame), else the starting robot's ``height``; None without a bed."""
    if result.kind == "probe":
        plane = {p.name: p.value for p in result.frame}
        return -float(plane["plane.height"])
    return height


def _suggestion_in(s: Suggestion, conv: Convention, height: float | None) -> Suggestion:
    """The suggestion's positions and angles in ``conv``'s frame, angle sense and leg order."""
    import dataclasses

    return dataclasses.replace(
        s, positions=conv.p_to_position(s.positions, height), theta1=conv.theta1_to_angles(s.theta1),
        second=None if s.second is None else conv.p_to_position(s.second, height))


def _run_calibrate(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from .. import calibration as cal
    from ..robotfile import load_robot

    if args.suggest < 0:
        raise UsageError(f"--suggest must be >= 0, got {args.suggest}")
    conv = CONVENTIONS[args.convention]
    if args.position_endstop is not None and not args.klipper:
        raise UsageError("--position-endstop goes with --klipper")
    if args.shoulder_height is not None and not (args.klipper or conv.bed_frame):
        raise UsageError("--shoulder-height goes with --klipper or a bed frame (--convention klipper or rrf)")
    if args.frame == "unknown" and args.kind != "positions":
        raise UsageError("--frame unknown is for positions; probe and distance data fix no frame anyway")
    if args.frame == "unknown" and args.convention != "clavel":
        raise UsageError("--frame unknown estimates the instrument's frame itself: leave --convention at clavel")
    f = _robot_file(args)
    robot, name = f.robot, f.name
    height = None if args.shoulder_height is None else args.shoulder_height / 1e3
    if conv.bed_frame and height is None:
        height = f.shoulder_height
        if height is None:
            raise UsageError(f"--convention {conv.name} puts the origin on the bed: give --shoulder-height (mm) or a "
                             f"robot file that has it (a printer.cfg, config.g, or [firmware] shoulder_height)")
    say = _stage(err)
    data = cal.read_csv(args.measurements, args.kind, frame=args.frame)
    if conv.name != "clavel":
        data = _to_base_frame(data, conv, height)
    elif f.format not in ("toml", "preset") and args.frame == "robot":
        err.write(f"clavel: note: the measurements are read in clavel's base frame (z up from the shoulders); "
                  f"give --convention {f.format} if they are in the firmware's coordinates\n")
    commanded = load_robot(args.commanded_by) if args.commanded_by else None
    say("calibrating")
    try:
        result = cal.calibrate(robot, data, args.parameters, loss=args.loss,
                               f_scale=None if args.f_scale is None else args.f_scale / 1e3,
                               commanded_by=commanded, deficient=args.deficient, resolution=args.resolution / 1e3,
                               sigma=None if args.sigma is None else args.sigma / 1e3)
    except cal.IdentifiabilityError as e:
        err.write(f"clavel: no: {e}\n")
        return EXIT_NO
    klipper = None
    if args.klipper:
        from ..calibration.klipper import klipper_settings
        from ..firmware.klipper import read_klipper

        # A printer.cfg robot is the file being updated: its endstops and minimum z are kept.
        current = read_klipper(args.robot) if f.format == "klipper" and args.robot else None
        klipper = klipper_settings(result, shoulder_height_mm=None if height is None else 1e3 * height,
                                   position_endstop_mm=args.position_endstop, current=current)
    if args.output:
        _emit(result.robot_toml(units=(args.units, "deg"), name=f"{name or 'robot'} (calibrated)",
                                shoulder_height=_fitted_shoulder_height(result, height if height is not None
                                                                        else f.shoulder_height)),
              args.output, out)
    suggestion = None
    if args.suggest:
        say("choosing where to measure next")
        suggestion = result.suggest(args.suggest)
    if args.report:
        from ..report import build_calibration_report

        build_calibration_report(result, title=f"clavel calibration: {name or args.robot or 'robot'}").write(args.report)
        err.write(f"clavel: wrote {args.report}\n")
    if suggestion is not None and conv.name != "clavel":
        suggestion = _suggestion_in(suggestion, conv, height)
    if args.format == "json":
        d = result.to_dict()
        d["convention"] = conv.name
        if klipper is not None:
            d["klipper"] = {"settings": klipper.settings, "not_expressible": klipper.not_expressible,
                            "notes": klipper.notes}
        if suggestion is not None:
            d["suggestions"] = _suggestion_dict(suggestion)
        out.write(json.dumps(_json_safe(d), indent=2, allow_nan=False) + "\n")
    else:
        text = result.summary()
        if klipper is not None:
            text += "\n" + klipper.text
            if klipper.notes:
                text += "".join(f"# note: {n}\n" for n in klipper.notes)
            text += ("# Klipper cannot express: " + ("nothing (every fitted deviation is a Klipper setting)\n"
                                                   if not klipper.not_expressible else "\n"))
            text += "".join(f"#   {n}\n" for n in klipper.not_expressible)
        if suggestion is not None:
            frame = "" if conv.name == "clavel" else f", {conv.title}'s frame"
            text += f"\nwhere to measure next{frame} (smallest scaled singular value now "
            text += f"{suggestion.sigma_min_now:.4g}):\n"
            for k, (p, s) in enumerate(zip(suggestion.positions, suggestion.sigma_min)):
                pair = ""
                if suggestion.second is not None:
                    pair = " to " + ", ".join(f"{1e3 * v:.1f}" for v in suggestion.second[k])
                text += (f"  {k + 1}. ({', '.join(f'{1e3 * v:.1f}' for v in p)}){pair} mm -> {s:.4g}\n")
        out.write(text)
    if args.output:
        err.write(f"clavel: wrote {args.output}\n")
    return EXIT_OK

