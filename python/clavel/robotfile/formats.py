"""The registry of the formats a robot file may be besides TOML: firmware configs, told apart by
their content.

A robot file is TOML (:mod:`clavel.robotfile.read`); clavel also reads a firmware's config as
one (a Klipper printer.cfg, a RepRapFirmware config.g, ...). Each such format is a
:class:`FileFormat` registered here by the module of its firmware (:mod:`clavel.firmware`
registers its four when it is imported, which ``import clavel`` does), so that the reader asks
the registry and imports no firmware: the firmwares build on the model, not the other way round.
"""

from __future__ import annotations

from dataclasses import dataclass
from decimal import Decimal
from typing import Callable, Optional

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]  # tomllib's backport, the same API

from ..errors import GeometryError, InputError, RobotFileError
from ..robot import Delta
from ..limits import LimitError
from .scan import check_toml

__all__ = ["FileFormat", "register_format", "registered_formats", "file_format", "read_firmware"]

#: What a format's reader returns: the robot, the units the file is written in (length, angle) and
#: the shoulders' height above the bed of the firmware's frame in millimetres (None: not said).
FirmwareReading = tuple[Delta, tuple[str, str], Optional[float]]


@dataclass(frozen=True)
class FileFormat:
    """A format a robot file may be: ``name`` (:attr:`RobotFile.format <clavel.robotfile.RobotFile>`,
    ``"klipper"``), ``description`` (how messages name it: ``"a Klipper printer.cfg ([printer]
    with kinematics: rotary_delta)"``), ``detect(text)`` (is the text this format's?) and
    ``read(text, path)`` (:data:`FirmwareReading`; its errors are InputErrors naming the file and
    the setting, and become :class:`~clavel.errors.RobotFileError`).

    ``precedence``: the formats are asked in increasing order of it, TOML at 0: a format below 0
    is asked first, and takes a text even when TOML could read it; one above 0 only a text TOML
    cannot read. ``resembles(text)``: a text TOML cannot read that looks like this format's (then
    the TOML syntax error says what else clavel reads)."""

    name: str
    description: str
    detect: Callable[[str], bool]
    read: Callable[[str, str], FirmwareReading]
    precedence: int = 1
    resembles: Optional[Callable[[str], bool]] = None


_FORMATS: list[FileFormat] = []


def register_format(fmt: FileFormat) -> None:
    """Adds ``fmt`` to the formats robot files may be (one per name; registering a name again
    replaces it, in its place)."""
    if fmt.precedence == 0:
        raise ValueError(f"{fmt.name}: precedence 0 is TOML's; a format is asked before it (< 0) or after it (> 0)")
    for i, known in enumerate(_FORMATS):
        if known.name == fmt.name:
            _FORMATS[i] = fmt
            return
    _FORMATS.append(fmt)


def registered_formats() -> tuple[FileFormat, ...]:
    """The registered formats, in the order they were registered."""
    return tuple(_FORMATS)


def file_format(text: str) -> str:
    """Which kind of robot file a text is, by its content: the name of the first registered format
    (in increasing ``precedence``) whose ``detect`` takes it, where those above 0 are asked only
    when TOML cannot read the text; else ``"toml"`` (a text TOML cannot read is reported as a TOML
    syntax error). With clavel's firmwares: ``"rrf"`` (a RepRapFirmware config.g with an ``M669
    K10`` line); a text TOML reads is ``"toml"`` whatever else it holds; else ``"grblhal"`` (a
    grblHAL settings list with ``$641``-``$644``), ``"fluidnc"`` (a FluidNC config.yaml: a
    top-level ``kinematics:`` mapping of indented keys, and no ``[section]`` line), ``"klipper"``
    (a printer.cfg: ``[printer]`` or a ``kinematics:`` option), else ``"toml"``."""
    ordered = sorted(_FORMATS, key=lambda f: f.precedence)
    for fmt in ordered:
        if fmt.precedence < 0 and fmt.detect(text):
            return fmt.name
    try:
        check_toml(text, "")  # over a limit: not read as TOML (a firmware's, else the limit's error)
        _toml.loads(text)
        return "toml"
    except (_toml.TOMLDecodeError, LimitError):
        pass
    for fmt in ordered:
        if fmt.precedence > 0 and fmt.detect(text):
            return fmt.name
    return "toml"


def read_firmware(kind: str, text: str, path: str) -> tuple[Delta, tuple[str, str], float | None]:
    """The robot, units and shoulder height (metres, or None) of a firmware's config of format
    ``kind``, its errors as :class:`~clavel.errors.RobotFileError` naming the file (and the line
    and the setting, when the firmware's reader does)."""
    fmt = next(f for f in _FORMATS if f.name == kind)
    # The readers take a text or a path, and a string without a line break is a path: the text is
    # given one at its end (the formats are read line by line, so it changes nothing else).
    text = text if text.endswith(("\n", "\r")) else text + "\n"
    try:
        robot, units, height_mm = fmt.read(text, path)
    except InputError as e:
        line = getattr(e, "line", None)
        detail = str(e)
        prefix = f"{path}:{line}: " if line is not None else f"{path}: "
        if detail.startswith(prefix):
            detail = detail[len(prefix):]
        # The detail names the setting already, in the firmware's words: the field is an attribute only.
        error = RobotFileError(detail, path, line, None)
        error.field = getattr(e, "field", None)
        raise error from None
    except GeometryError as e:  # a robot the firmware's numbers cannot build: the file is named
        raise RobotFileError(str(e), path, None, e.field) from None
    height = None if height_mm is None else float(Decimal(repr(float(height_mm))).scaleb(-3))
    return robot, units, height


def resembles_firmware(text: str) -> bool:
    """Whether a text TOML cannot read looks like a registered format's."""
    return any(f.resembles is not None and f.resembles(text) for f in _FORMATS)


def not_toml_hint() -> str:
    """What a TOML syntax error adds for a text that looks like a firmware's: what clavel reads."""
    described = [f.description for f in _FORMATS]
    also = described[0] if len(described) == 1 else ", ".join(described[:-1]) + " and " + described[-1]
    return f"; a robot file is TOML (docs/ROBOT-FILES.md); clavel also reads {also}"
