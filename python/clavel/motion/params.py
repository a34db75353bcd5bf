"""Inertial parameters of the simplified dynamic model (docs/DYNAMICS.md), and their files.

:class:`DynamicParams` holds, in SI units, what the classic simplified model of the rotary Delta
needs (per leg the upper arm, an elbow point mass, the forearm pair; the platform and the payload;
the drive; gravity). A dynamics file is a TOML table ``[dynamics]`` with its own units; the same
table may stand in a robot file beside ``[geometry]``: :func:`load_robot_with_dynamics` reads both
(the robot file reader reads it too, as the robot's ``dynamics``). The table, its fields and
:class:`DynamicParams` are the model's, in :mod:`clavel.robotfile.dynamics` (re-exported here);
this module holds the files and the presets' parameters. Errors are
:class:`~clavel.errors.RobotFileError` naming the file, the line and the key.
"""

from __future__ import annotations

import os
from typing import Union

from .._files import read_text
from ..errors import RobotFileError
from ..robot import Delta
from ..robotfile import loads_robot
from ..robotfile.dynamics import (PER_LEG_FIELDS, STANDARD_GRAVITY, DynamicParams, dynamics_from_table,
                                  dynamics_table_text, loads_dynamics)

__all__ = ["DynamicParams", "STANDARD_GRAVITY", "load_dynamics", "loads_dynamics", "dumps_dynamics",
           "dump_dynamics", "dynamics_from_table", "dynamics_table_text", "load_robot_with_dynamics",
           "loads_robot_with_dynamics", "PER_LEG_FIELDS", "preset_dynamics"]


def _read_text(path: Union[str, "os.PathLike[str]"]) -> str:
    return read_text(path, lambda detail, name, line: RobotFileError(detail, name, line, None))


def load_dynamics(path: Union[str, "os.PathLike[str]"]) -> DynamicParams:
    """Reads a dynamics file (or the ``[dynamics]`` table of a robot file)."""
    return loads_dynamics(_read_text(path), os.fspath(path))


def _without_dynamics(text: str) -> tuple[str, bool]:
    """The text with the lines of the ``[dynamics]`` table (and its sub-tables) blanked, so the
    robot file reader sees the rest with its line numbers unchanged."""
    out, inside, found = [], False, False
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("[") and not s.startswith("[["):
            name = s[1:].split("]")[0].strip()
            inside = name == "dynamics" or name.startswith("dynamics.")
            found = found or inside
        out.append("" if inside else line)
    return "\n".join(out) + "\n", found


def loads_robot_with_dynamics(text: str, path: str = "<string>") -> tuple[Delta, str | None, DynamicParams | None]:
    """``(robot, name, params)`` from the text of a robot file; ``params`` is None when the file
    has no ``[dynamics]`` table. The table must be written as a table (``[dynamics]``), not inline."""
    rest, found = _without_dynamics(text)
    robot = loads_robot(rest, path)
    return robot, robot.name, (loads_dynamics(text, path) if found else None)


def load_robot_with_dynamics(path: Union[str, "os.PathLike[str]"]) -> tuple[Delta, str | None, DynamicParams | None]:
    """``(robot, name, params)`` read from a robot file that may hold a ``[dynamics]`` table."""
    return loads_robot_with_dynamics(_read_text(path), os.fspath(path))


def dumps_dynamics(params: DynamicParams, length: str = "mm", mass: str = "kg") -> str:
    """The text of a dynamics file."""
    return ("# clavel dynamics parameters: the simplified model of docs/DYNAMICS.md.\n"
            + dynamics_table_text(params, length, mass))


def dump_dynamics(params: DynamicParams, path: Union[str, "os.PathLike[str]"], length: str = "mm",
                  mass: str = "kg") -> None:
    """Writes a dynamics file."""
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(dumps_dynamics(params, length, mass))


def preset_dynamics(name: str) -> DynamicParams | None:
    """The dynamic parameters shipped for the built-in robot ``name``
    (``presets/dynamics/<name>.toml``), or None when there are none."""
    from importlib import resources

    entry = resources.files("clavel").joinpath("presets", "dynamics", f"{name}.toml")
    if not entry.is_file():
        return None
    return loads_dynamics(entry.read_text(encoding="utf-8"), f"presets/dynamics/{name}.toml")
