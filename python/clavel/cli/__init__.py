"""The command line: ``clavel`` / ``python -m clavel``. The reference is ``docs/CLI.md``.

Subcommands: ``demo`` (the default), ``ik``, ``fk``, ``jacobian``, ``singularity``, ``convert``,
``workspace``, ``report``, ``calibrate``, ``tolerance``, ``motion``, ``export``, ``view``, ``compare``, ``design``.
Exit codes: 0 success; 1 the answer is "no" (a pose unreachable, no assembly, a singular pose);
2 usage or input errors; 3 an internal error (a bug in clavel). Data go to stdout (or
``--output``), messages to stderr, prefixed ``clavel:``.

One module per subcommand group, each with its parser (``add_*_parser``) and its runner:
``demo`` (``demo``), ``poses`` (``ik``, ``fk``, ``jacobian``, ``singularity``), ``convert``,
``workspace``, ``report``, ``calibrate``, ``tolerance``, ``motion``, ``export`` (with ``_dynamics``),
``view``, ``design`` (``compare``, ``design``). ``_common`` holds what they share: exit codes, the parser class and
:class:`UsageError`, the shared options, the robot and the input files (CSV, .npy), the output
writer, progress and error messages. This module builds the parser (:func:`build_parser`) and
dispatches (:func:`main`, :func:`run`). A new subcommand gets its own module here, a line in
:func:`build_parser`, one in :func:`main` and its name in ``COMMANDS``. (``clavel.cli.demo`` is
the function; its module is ``sys.modules["clavel.cli.demo"]``.)
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import warnings
from typing import Sequence, TextIO, cast

from ..errors import ClavelError
from .. import __version__
from ._common import (ANGLES, ASSEMBLIES, CHUNK, COMMANDS, CONVENTION_NAMES, EXIT_INTERNAL, EXIT_NO, EXIT_OK,
                      EXIT_USAGE, FORMATS, PROGRESS_THRESHOLD, SOURCES, TARGETS, Columns, UsageError, _os_error,
                      _Parser, _unknown_option)
from .calibrate import _run_calibrate, add_calibrate_parser
from .convert import _run_convert, add_convert_parser
from .design import _run_compare, _run_design, add_compare_parser, add_design_parser
from .export import _run_export, add_export_parser
from .identify import _run_identify, add_identify_parser
from .motion import _run_motion, add_motion_parser
from .poses import _run_poses, add_pose_parsers
from .report import _run_report, add_report_parser
from .tolerance import _run_tolerance, add_tolerance_parser
from .view import _run_view, add_view_parser
from .workspace import _run_workspace, add_workspace_parser
# Last: the name ``demo`` is the function, not its module.
from .demo import add_demo_parser, demo

__all__ = [
    "main", "run", "build_parser", "demo", "UsageError", "COMMANDS", "FORMATS", "ANGLES", "ASSEMBLIES", "SOURCES",
    "TARGETS", "CONVENTION_NAMES", "EXIT_OK", "EXIT_NO", "EXIT_USAGE", "EXIT_INTERNAL", "PROGRESS_THRESHOLD", "CHUNK", "Columns",
]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="clavel",
        description="Kinematics and singularity analysis of the rotary Delta robot.\n"
                    "Without a subcommand, runs the demo on the default robot.",
        epilog="examples:\n  clavel demo --preset desktop\n  clavel ik 0.05 -0.02 -0.7\n"
               "  clavel singularity --input poses.csv --format csv\n"
               "  clavel convert --from tutorial --f 457.3 --e 115 --rf 112 --re 232 --to toml\n"
               "Each subcommand has its own --help. Exit status: 0 success, 1 the answer is no\n"
               "(unreachable, no assembly, singular), 2 usage or input error.",
    )
    parser.add_argument("--version", action="version", version=f"clavel {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    add_demo_parser(sub)
    add_pose_parsers(sub)
    add_workspace_parser(sub)
    add_report_parser(sub)
    add_view_parser(sub)
    add_convert_parser(sub)
    add_calibrate_parser(sub)
    add_tolerance_parser(sub)
    add_motion_parser(sub)
    add_export_parser(sub)
    add_compare_parser(sub)
    add_design_parser(sub)
    add_identify_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    out, err = sys.stdout, sys.stderr
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and not argv[0].startswith("-") and argv[0] not in COMMANDS:
        parser.print_usage(err)
        err.write(f"clavel: error: unknown command {argv[0]!r}; the commands are {', '.join(COMMANDS)}\n")
        return EXIT_USAGE
    try:
        sub = _subparser(parser, argv[0]) if argv and argv[0] in COMMANDS else parser
        unknown = _unknown_option(sub, argv[1:] if sub is not parser else argv)
        if unknown is not None:
            sub.error(unknown)
        args, extra = parser.parse_known_args(argv)
        if extra:
            # Named by the subcommand that was given them, with its usage.
            sub = getattr(args, "_parser", parser)
            sub.error(f"unrecognized arguments: {' '.join(extra)}")
    except SystemExit as e:  # argparse: --help (0) or a usage error (2)
        return e.code if isinstance(e.code, int) else EXIT_USAGE
    with warnings.catch_warnings():  # puts the filters and the hook back when the command ends
        _warnings_as_lines(err)
        return _dispatch(args, parser, out, err)


def _dispatch(args: argparse.Namespace, parser: argparse.ArgumentParser, out: TextIO, err: TextIO) -> int:
    """Runs the parsed command; every error a message on ``err`` and an exit status."""
    try:
        if args.command in (None, "demo"):
            return demo(getattr(args, "preset", "default"), out)
        if args.command == "convert":
            return _run_convert(args, out, err)
        if args.command == "workspace":
            return _run_workspace(args, out, err)
        if args.command == "report":
            return _run_report(args, out, err)
        if args.command == "calibrate":
            return _run_calibrate(args, out, err)
        if args.command == "tolerance":
            return _run_tolerance(args, out, err)
        if args.command == "motion":
            return _run_motion(args, out, err)
        if args.command == "export":
            return _run_export(args, out, err)
        if args.command == "view":
            return _run_view(args, out, err)
        if args.command == "compare":
            return _run_compare(args, out, err)
        if args.command == "design":
            return _run_design(args, out, err)
        if args.command == "identify":
            return _run_identify(args, out, err)
        return _run_poses(args, out, err)
    except UsageError as e:
        sub = getattr(args, "_parser", parser)
        sub.print_usage(err)
        err.write(f"{sub.prog}: error: {e}\n")
        return EXIT_USAGE
    except ClavelError as e:
        err.write(f"clavel: error: {e}\n")
        return EXIT_USAGE
    except OSError as e:
        if isinstance(e, BrokenPipeError):
            _quiet_stdout()
            return EXIT_OK
        err.write(f"clavel: error: {_os_error(e)}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        err.write("\nclavel: interrupted\n")
        return 130
    except Exception as e:  # noqa: BLE001 - the user gets a message, never a traceback
        err.write(f"clavel: internal error: {type(e).__name__}: {e} (this is a bug in clavel; please report it "
                  f"with the command that caused it)\n")
        return EXIT_INTERNAL


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    """The parser of subcommand ``command``."""
    for action in parser._subparsers._group_actions:  # type: ignore[union-attr]  # build_parser adds subparsers
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            return cast(argparse.ArgumentParser, action.choices[command])  # isinstance leaves _SubParsersAction[Any]
    return parser


def _quiet_stdout() -> None:
    """After a closed pipe (``clavel ... | head``): no second error when Python flushes stdout."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, io.UnsupportedOperation):
        pass


def run() -> None:
    """The console entry point: ``sys.exit(main())``."""
    sys.exit(main())



def _warnings_as_lines(err: TextIO) -> None:
    """clavel's own warnings (a firmware setting out of its range, a parameter an exporter drops)
    are written to ``err`` as ``clavel: warning: ...`` lines, every one (not once per place);
    other warnings as Python writes them. Call it within ``warnings.catch_warnings()``."""
    from ..conventions import DroppedParameterWarning
    from ..firmware import FirmwareRangeWarning

    ours = (DroppedParameterWarning, FirmwareRangeWarning)
    for category in ours:
        warnings.simplefilter("always", category)
    python_way = warnings.showwarning

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: TextIO | None = None, line: str | None = None) -> None:
        if issubclass(category, ours):
            err.write(f"clavel: warning: {message}\n")
        else:
            python_way(message, category, filename, lineno, file, line)

    warnings.showwarning = show
