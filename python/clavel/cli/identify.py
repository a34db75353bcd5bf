"""``clavel identify``: the dynamic model's base parameters from measured joint motion and torques
(``clavel.motion.identify``)."""

from __future__ import annotations

import argparse
import json
import math
from typing import TextIO

from ._common import EXIT_NO, EXIT_OK, UsageError, _add_robot_options, _choice, _emit, _metavar, _Parser
from ._dynamics import _robot_and_dynamics, _triple

IDENTIFY_FORMATS = ("table", "json")

_EPILOG = """\
examples:
  clavel identify --robot examples/industrial.toml --dynamics examples/industrial-rods-dynamics.toml examples/motion/identify-industrial.csv
  clavel identify --preset industrial examples/motion/identify-industrial.csv --known G_1=0,G_2=0,G_3=0 --format json
The CSV: a header naming theta_1..3 (rad), theta_dot_1..3 (rad/s), theta_ddot_1..3 (rad/s^2)
and tau_1..3 (N m at the arm joints); other columns (t, ...) are ignored. The base parameters:
I_i (kg m^2), K_i, Kn_i (kg m), G_i, Mk, Mg (kg), with --friction also Fv_i (N m s) and Fc_i
(N m), docs/DYNAMICS.md, "Identification". With
dynamic parameters (the preset's, the robot file's or --dynamics) their values are shown beside
the estimates, with the difference in standard errors.
exit status: 0 identified, 1 the data do not determine some combination (named), 2 usage or
input error."""


def add_identify_parser(sub: argparse._SubParsersAction[_Parser]) -> None:
    """Adds the ``identify`` subcommand to ``sub``."""
    p = sub.add_parser("identify", help="identify the dynamic parameters from measured motion and torques",
                       description="Least squares on the dynamic model's linear form tau = Y pi: the base "
                                   "parameters with their standard errors.", epilog=_EPILOG)
    p.add_argument("data", metavar="DATA.csv", help="the measured samples (see below)")
    _add_robot_options(p)
    p.add_argument("--dynamics", metavar="FILE", help="dynamic parameters to compare with (default: the robot "
                                                      "file's or the preset's)")
    p.add_argument("--gravity", type=_triple, metavar="X,Y,Z",
                   help="gravity, m/s^2, base frame (default: the dynamic parameters', else 0,0,-9.80665)")
    p.add_argument("--sigma", type=float, default=None, metavar="N_M",
                   help="the torque noise, N m (default: estimated per joint from the residuals)")
    p.add_argument("--known", default=None, metavar="NAME=VALUE,...",
                   help="base parameters held at given values (SI), e.g. G_1=0,G_2=0,G_3=0")
    p.add_argument("--friction", action="store_true",
                   help="also fit viscous (Fv_i, N m s) and Coulomb (Fc_i, N m) friction per joint")
    p.add_argument("--assembly", type=_choice("assembly", ("below", "above")), default="below",
                   metavar="{below,above}", help="the platform's assembly mode (default: below)")
    p.add_argument("--format", type=_choice("format", IDENTIFY_FORMATS), default="table",
                   metavar=_metavar(IDENTIFY_FORMATS), help="output format (default: table)")
    p.add_argument("--output", metavar="FILE", help="write to FILE instead of stdout")
    p.set_defaults(_parser=p)


def _known(text: str | None) -> dict[str, float]:
    out: dict[str, float] = {}
    if not text:
        return out
    for item in text.split(","):
        name, sep, value = item.partition("=")
        try:
            v = float(value)
        except ValueError:
            v = math.nan
        if not sep or not name.strip() or not math.isfinite(v):
            raise UsageError(f"--known: {item!r} is not NAME=VALUE with a finite number")
        out[name.strip()] = v
    return out


def _run_identify(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..calibration.identifiability import IdentifiabilityError
    from ..motion.identify import base_parameters, identify, read_identification_csv
    from ..motion.params import STANDARD_GRAVITY

    robot, params = _robot_and_dynamics(args)
    if args.sigma is not None and not (math.isfinite(args.sigma) and args.sigma > 0):
        raise UsageError(f"--sigma must be a positive number (N m), got {args.sigma}")
    gravity = args.gravity if args.gravity is not None else (
        tuple(params.gravity) if params is not None else (0.0, 0.0, -STANDARD_GRAVITY))
    known = _known(args.known)
    theta, theta_dot, theta_ddot, tau = read_identification_csv(args.data)
    try:
        result = identify(robot, theta, theta_dot, theta_ddot, tau, gravity=gravity, known=known,
                          sigma=args.sigma, assembly=args.assembly, friction=args.friction)
    except IdentifiabilityError as e:
        err.write(f"clavel: no: {e}\n")
        return EXIT_NO
    given = base_parameters(robot, params) if params is not None else None
    rows = []
    for k, (name, value, se, unit) in enumerate(result.table()):
        row: dict[str, object] = {"name": name, "value": value, "standard_error": se, "unit": unit,
                                  "fitted": bool(result.fitted[k])}
        if given is not None:
            model = float(given[k]) if k < len(given) else None     # the model has no friction
            row["given"] = model
            row["z"] = float((value - model) / se) if se > 0 and model is not None else None
        rows.append(row)
    if args.format == "json":
        text = json.dumps({"samples": result.samples, "dof": result.dof, "sigma_n_m": result.sigma.tolist(),
                           "residual_rms_n_m": result.residual_rms.tolist(), "gravity": list(gravity),
                           "parameters": rows}, indent=2) + "\n"
    else:
        head = f"{'parameter':<10} {'value':>14} {'std error':>12} {'unit':<7}"
        if given is not None:
            head += f" {'given':>14} {'(value-given)/se':>17}"
        lines = [f"identified from {result.samples} samples ({result.dof} degrees of freedom); torque noise "
                 f"{', '.join(f'{s:.4g}' for s in result.sigma)} N m, residual RMS "
                 f"{', '.join(f'{s:.4g}' for s in result.residual_rms)} N m", head]
        for r in rows:
            line = f"{r['name']:<10} {r['value']:>14.6g} {r['standard_error']:>12.3g} {r['unit']:<7}"
            if given is not None:
                z, shown_given = r["z"], r["given"]
                shown = f"{shown_given:>14.6g}" if isinstance(shown_given, float) else f"{'-':>14}"
                line += f" {shown} {('held' if not r['fitted'] else '' if z is None else f'{z:.2f}'):>17}"
            lines.append(line)
        text = "\n".join(lines) + "\n"
    _emit(text, args.output, out)
    if args.output:
        err.write(f"clavel: wrote {args.output}\n")
    return EXIT_OK
