"""``clavel workspace``: the workspace volume of the knee-out branch below the base, its usable part
within a condition-number bound, and the certified envelope with its cylinder and box
(``clavel.analysis.envelope``): every shape it prints is proven free of singularities and within
the bound."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import warnings
from typing import Any, TextIO

import numpy as np

from .. import conventions as cv
from .. import firmware
from ..analysis.envelope import MEASURE_MIN
from ._common import (EXIT_OK, UsageError, _add_convention_options, _add_robot_options, _add_unit_options, _choice, _json_safe,
                      _emit, _format_from_extension, _metavar, _Parser, _Progress, _robot_file, _shoulder_height,
                      _units, from_si_text)

FORMATS = ("table", "csv", "json")

_EPILOG = """\
examples:
  clavel workspace                             # volume, usable volume, cylinder and box, default robot
  clavel workspace --preset desktop --condition-max 4 --format json
  clavel workspace --robot my-delta.toml --cells 192
  clavel workspace --robot printer.cfg --convention klipper   # the limits as Klipper settings (bed frame, mm)
  clavel workspace --envelope envelope.json    # the certified envelope's table, for a controller"""


def add_workspace_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``workspace`` subcommand to ``sub``."""
    w = sub.add_parser("workspace", help="workspace volume, usable volume, inscribed cylinder and box",
                       description="The workspace of the knee-out branch below the base: its volume (with a "
                                   "standard error), the part where the condition number of J = J_theta^-1 J_p "
                                   "stays within --condition-max, the certified envelope (the region around the "
                                   "home pose proven reachable, with singularity measure >= --measure-min and "
                                   "condition number <= --condition-max), and the largest upright cylinder and "
                                   "box about the z axis inside it (firmware limits). docs/ANALYSIS.md.",
                       epilog=_EPILOG)
    _add_robot_options(w)
    _add_unit_options(w, angles=False)
    _add_convention_options(w, "the limits (klipper, rrf, fluidnc, grblhal: also as the firmware's settings)")
    w.add_argument("--condition-max", type=float, default=5.0, metavar="K",
                   help="the condition-number bound of the usable workspace, the certified envelope and every "
                        "shape and firmware setting printed (default: 5)")
    w.add_argument("--measure-min", type=float, default=MEASURE_MIN, metavar="M",
                   help=f"the least singularity measure of the certified envelope (default: {MEASURE_MIN:g})")
    w.add_argument("--slabs", type=int, default=48, metavar="N",
                   help="the certified envelope's height slabs (default: 48)")
    w.add_argument("--sectors", type=int, default=48, metavar="N",
                   help="the certified envelope's direction sectors, a multiple of 4 (default: 48)")
    w.add_argument("--envelope", metavar="FILE",
                   help="write the certified envelope's table to FILE (.json, or .csv; docs/ANALYSIS.md)")
    w.add_argument("--cells", type=int, default=128, metavar="N", help="grid cells along the longest edge (default: 128)")
    w.add_argument("--format", type=_choice("format", FORMATS), default=None, metavar=_metavar(FORMATS),
                   help="output format (default: table, or the --output file's extension .csv/.json; "
                        "csv: one quantity per row)")
    w.add_argument("--output", metavar="FILE", help="write the results to FILE instead of stdout")
    w.set_defaults(_parser=w)


def _run_workspace(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from .. import analysis as an

    if not (args.condition_max > 1.0):
        raise UsageError(f"--condition-max must be > 1 (a condition number), got {args.condition_max}")
    if not (0.0 < args.measure_min < 1.0):
        raise UsageError(f"--measure-min must be in (0, 1), got {args.measure_min}")
    if args.cells < 8:
        raise UsageError(f"--cells must be at least 8, got {args.cells}")
    if args.slabs < 1:
        raise UsageError(f"--slabs must be at least 1, got {args.slabs}")
    if args.sectors < 4 or args.sectors % 4:
        raise UsageError(f"--sectors must be a positive multiple of 4, got {args.sectors}")
    f = _robot_file(args)
    robot, name = f.robot, f.name
    conv = cv.convention(args.convention)
    robot = firmware.convention_robot(robot, conv.name, f.format)  # a firmware's own joint limits
    units = _units(args, f)
    length = units.length
    height = _shoulder_height(args, f, conv, units)
    bar = _Progress("workspace volume", 1, err, unit="nodes", threshold=0)

    def progress(done: int, of: int) -> None:
        if bar.bar is not None and bar.bar.total != of:
            bar.bar.reset(total=of)
            bar.done = 0
        bar.update(done)

    w = an.workspace(robot, cells=args.cells, condition_max=args.condition_max, progress=progress)
    bar.close()
    ebar = _Progress("certified envelope", args.slabs, err, unit="slabs", threshold=0)
    bound = None if math.isinf(args.condition_max) else args.condition_max
    env = an.envelope(robot, condition_max=bound, measure_min=args.measure_min, slabs=args.slabs,
                      sectors=args.sectors, progress=lambda done, of: ebar.update(done))
    ebar.close()
    if args.envelope:
        env.write(args.envelope)
    cyl = env.cylinder()
    box = env.box()
    bed = None
    if conv.bed_frame and height is not None:
        # The printer's limits start at the bed: the cylinder standing on it and the disc at it.
        z_bed = -float(height)
        standing = env.cylinder_on(z_bed)
        bed = {"z": z_bed, "disc": float(np.nan_to_num(env.radius(z_bed), nan=0.0))}
        if standing.radius > 0:
            cyl = standing
        else:
            warnings.warn(f"nothing certified reaches {conv.title}'s bed (z = 0 in its frame): the certified "
                          f"region (condition number <= {args.condition_max:g}, singularity measure >= "
                          f"{args.measure_min:g}) ends above it; the limits below are the largest cylinder "
                          f"above the bed", stacklevel=2)
    volume = "m3" if length == "m" else "mm3"
    scale3 = 1.0 if length == "m" else 1e9

    def L(x: float) -> float:
        return float(from_si_text([x], length)[0]) if math.isfinite(x) else x

    def Lz(z: float) -> float:
        return L(float(conv.p_to_position([0.0, 0.0, z], height)[2]) if conv.bed_frame else z)

    tag = "" if conv.name == "clavel" else f"{conv.name}_"
    result: dict[str, Any] = {
        "robot": name or args.robot,
        "branch": "out",
        "convention": conv.name,
        f"volume_{volume}": w.volume * scale3,
        f"volume_error_{volume}": w.volume_error * scale3,
        "condition_max": args.condition_max,
        "measure_min": args.measure_min,
        f"usable_volume_{volume}": w.usable_volume * scale3,
        f"usable_volume_error_{volume}": w.usable_volume_error * scale3,
        f"grid_box_{length}": [[L(float(x)) for x in w.box_lo], [L(float(x)) for x in w.box_hi]],
        "envelope": {"certified": True, f"volume_{volume}": env.volume * scale3, "slabs": env.slabs,
                     "sectors": env.sectors, f"slab_height_{length}": L(env.dz), "leaves": len(env.certificate),
                     f"{tag}z_range_{length}": [Lz(z) for z in env.z_range],
                     f"radius_by_height_{length}": [[Lz(env.z0 + (k + 0.5) * env.dz), L(float(r))]
                                                    for k, r in enumerate(env.slab_radii) if r > 0]},
        "cylinder": {f"radius_{length}": L(cyl.radius), f"{tag}z_min_{length}": Lz(cyl.z_min),
                     f"{tag}z_max_{length}": Lz(cyl.z_max), f"volume_{volume}": cyl.volume * scale3,
                     "certified": True},
        "box": {f"half_widths_{length}": [L(float(x)) for x in box.half_widths], f"{tag}z_min_{length}": Lz(box.z_min),
                f"{tag}z_max_{length}": Lz(box.z_max), f"volume_{volume}": box.volume * scale3,
                "certified": True},
    }
    if bed is not None:
        result["bed"] = {f"{tag}z_{length}": Lz(bed["z"]), f"disc_radius_{length}": L(bed["disc"]),
                         f"printable_radius_{length}": L(cyl.radius) if cyl.z_min == bed["z"] else 0.0}
    if conv.turn_deg % 360:
        result["box"]["x_axis_turned_deg"] = -conv.turn_deg  # clavel's x axis in the convention's frame
    settings = None
    if conv.name in firmware.FIRMWARES:
        # grblHAL's frame is the base's; its base to floor ($645, the file's height) cuts the box.
        given = f.shoulder_height if conv.name == "grblhal" else height
        h_mm = None if given is None else float(from_si_text([given], "mm")[0])
        settings = firmware.workspace_settings(conv.name, cyl, h_mm, robot, box)
        result["settings"] = settings
    fmt = args.format or _format_from_extension(args.output) or "table"
    if fmt == "json":
        # JSON has no infinity or NaN: null, as the pose commands write them.
        text = json.dumps(_json_safe(result), indent=2, allow_nan=False) + "\n"
    elif fmt == "csv":
        rows: list[tuple[str, Any]] = [("quantity", "value")]
        for key, value in result.items():
            if isinstance(value, dict):
                rows += [(f"{key}.{k}", v) for k, v in value.items()]
            else:
                rows.append((key, value))
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        for key, value in rows:
            writer.writerow([key, json.dumps(value) if isinstance(value, list) else value])
        text = buf.getvalue()
    else:
        # One unit system: the lengths and the volumes in --units (m and m^3, or mm and mm^3).
        k, digits, cube = (1.0, 6, "m^3") if length == "m" else (1e3, 3, "mm^3")
        frame = "" if conv.name == "clavel" else f"; z in {conv.title}'s frame"

        def n(x: float) -> str:  # a length in SI -> the unit's text
            return f"{x * k:.{digits}f}"

        def nz(z: float) -> str:  # a height in clavel's frame -> the convention's, in the unit
            return f"{Lz(z):.{digits}f}"

        text = (f"workspace of {result['robot']} (knee out, below the base)\n"
                f"  volume            {w.volume * scale3:.6g} +- {w.volume_error * scale3:.2g} {cube}\n"
                f"  usable volume     {w.usable_volume * scale3:.6g} +- {w.usable_volume_error * scale3:.2g} {cube}"
                f" (condition number <= {args.condition_max:g})\n"
                f"  envelope          {env.volume * scale3:.6g} {cube} certified: reachable, singularity measure >= "
                f"{args.measure_min:g}, condition number <= {args.condition_max:g} ({len(env.certificate)} proven "
                f"cells; docs/ANALYSIS.md)\n"
                f"  cylinder          radius {n(cyl.radius)} {length}, z {nz(cyl.z_min)} to {nz(cyl.z_max)} "
                f"{length}{frame}\n"
                f"  box               {n(2 * box.half_widths[0])} x {n(2 * box.half_widths[1])} {length},"
                f" z {nz(box.z_min)} to {nz(box.z_max)} {length}{frame}\n")
        if bed is not None:
            text += (f"  bed               disc radius {n(bed['disc'])} {length} at the bed (z = 0 in "
                     f"{conv.title}'s frame)\n")
        if settings is not None:
            text += f"\nas {conv.title}'s settings:\n" + settings
    _emit(text, args.output, out)
    return EXIT_OK
