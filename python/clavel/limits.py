"""The limits every reader of the user's files holds to (docs/LIMITS.md): what a file may be before
clavel reads it, so that a hostile file ends in a named error at once, never in minutes of work or
gigabytes of memory.

=====================  ===========  ==========================================================
limit                  default      what it bounds
=====================  ===========  ==========================================================
``config_bytes``       4 MiB        a robot file, firmware config, dynamics or tolerance file
``data_bytes``         32 MiB       a pose CSV, calibration CSV, waypoint CSV or G-code program
``line_chars``         65,536       the characters of one line (of any file)
``digits``             1,000        a run of digits (of any file), a TOML number's characters
``nesting``            32           arrays and inline tables (TOML), collections (YAML)
``key_parts``          16           the parts of a TOML key with its tables (``legs.2.forearm``: 3)
``keys``               10,000       the keys and tables of a TOML file, the nodes of a YAML file
=====================  ===========  ==========================================================

Each is checked before the work it bounds (the file's size before it is read, the keys before the
TOML parser sees them) and reported as the reader's own error (:class:`LimitError`, or the
reader's :class:`~clavel.errors.RobotFileError` or
:class:`~clavel.firmware.FirmwareConfigError`), naming the file, the line and the limit:
``robot.toml:3: a key of more than 16 parts, with its tables' (limit key_parts = 16;
docs/LIMITS.md)``. The command
line exits with status 2.

:func:`current` gives the limits in force; :func:`override` changes some for a ``with`` block
(a test's small limit, a benchmark's large file)::

    with clavel.limits.override(config_bytes=64 * 2**20):
        robot = clavel.load_robot("huge.toml")
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import re
from dataclasses import dataclass
from typing import Callable, Iterator, Union

from .errors import InputError

__all__ = ["Limits", "LimitError", "current", "override", "read_capped", "check_text", "ErrorMaker"]

PathLike = Union[str, "os.PathLike[str]"]
#: Makes a reader's error: (detail, file name, 1-based line or None) -> the exception.
ErrorMaker = Callable[[str, str, "int | None"], Exception]


@dataclass(frozen=True)
class Limits:
    """The limits of the readers (module docs; docs/LIMITS.md): each an int > 0."""

    config_bytes: int = 4 * 2**20
    data_bytes: int = 32 * 2**20
    line_chars: int = 65536
    digits: int = 1000
    nesting: int = 32
    key_parts: int = 16
    keys: int = 10000

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InputError(f"limit {f.name} must be an integer >= 1, got {value!r}")


class LimitError(InputError):
    """A file over one of the readers' limits. The message reads ``path:line: what (limit name =
    N; docs/LIMITS.md)``; attributes ``path``, ``line`` (1-based, None for the file's size),
    ``limit`` (the name of the limit, ``"line_chars"``) and ``detail``."""

    def __init__(self, detail: str, path: str, line: int | None = None, limit: str = ""):
        where = path if line is None else f"{path}:{line}"
        super().__init__(f"{where}: {detail}")
        self.detail, self.path, self.line, self.limit = detail, path, line, limit


_current = Limits()


def current() -> Limits:
    """The limits in force."""
    return _current


@contextlib.contextmanager
def override(**changes: int) -> Iterator[Limits]:
    """Within the ``with`` block, the limits of :func:`current` with ``changes`` (names of
    :class:`Limits`); the previous limits are restored after it. Not thread-safe: the limits are
    the process's."""
    global _current
    before = _current
    _current = dataclasses.replace(before, **changes)
    try:
        yield _current
    finally:
        _current = before


def said(what: str, name: str, value: int | None = None) -> str:
    """The detail of a limit's error: ``what (limit name = N; docs/LIMITS.md)``."""
    limit = getattr(_current, name) if value is None else value
    return f"{what} (limit {name} = {limit:,}; docs/LIMITS.md)"


def _default_error(limit: str) -> ErrorMaker:
    return lambda detail, path, line: LimitError(detail, path, line, limit)


def read_capped(path: PathLike, kind: str = "config", error: ErrorMaker | None = None) -> bytes:
    """The bytes of the file at ``path``, at most the limit of ``kind`` (``"config"``:
    ``config_bytes``, ``"data"``: ``data_bytes``); a file over it is an error before it is read
    (a regular file, by its size) or once the limit is read (a device, a pipe: ``/dev/zero``),
    never read whole. ``"-"`` is the standard input. OSError as ``open`` raises it."""
    import sys

    name = f"{kind}_bytes"
    limit = getattr(_current, name)
    shown = "<stdin>" if path == "-" else os.fspath(path)
    make = error or _default_error(name)

    def too_big(size: str) -> Exception:
        return make(said(f"the file is larger than {limit:,} bytes ({size})", name), shown, None)

    if path == "-":
        stream = sys.stdin.buffer if hasattr(sys.stdin, "buffer") else None
        data = stream.read(limit + 1) if stream is not None else sys.stdin.read(limit + 1).encode()
        if len(data) > limit:
            raise too_big("the standard input goes on")
        return data
    with open(path, "rb") as f:
        try:
            size = os.fstat(f.fileno()).st_size
        except OSError:  # pragma: no cover - fstat of an open file
            size = 0
        if size > limit:
            raise too_big(f"{size:,} bytes")
        data = f.read(limit + 1)
    if len(data) > limit:
        raise too_big("it goes on past the limit")
    return data


_LINE_END = re.compile(r"\r\n?|\n")
# A digit after no digit and followed by `digits` more: found once per run, so the search is linear.
_DIGIT_RUNS: dict[int, re.Pattern[str]] = {}
_DIGITS = re.compile(r"[0-9]*")


def check_text(text: str, name: str, kind: str = "config", error: ErrorMaker | None = None) -> None:
    """Checks the text of a file against the limits every text is held to: its length (the
    limit of ``kind``, in characters, for a text given directly), each line's length
    (``line_chars``) and each run of digits (``digits``). Linear in the text; raises ``error``
    (default :class:`LimitError`) naming the file and the line."""
    lim = _current
    size_name = f"{kind}_bytes"
    size_limit = getattr(lim, size_name)
    if len(text) > size_limit:
        make = error or _default_error(size_name)
        raise make(said(f"the text is longer than {size_limit:,} characters ({len(text):,})", size_name), name, None)
    if len(text) > lim.line_chars:  # else no line can be longer
        start, line = 0, 1
        for m in _LINE_END.finditer(text):
            if m.start() - start > lim.line_chars:
                break
            start, line = m.end(), line + 1
        else:
            m = None
        length = (len(text) if m is None else m.start()) - start
        if length > lim.line_chars:
            make = error or _default_error("line_chars")
            raise make(said(f"a line of {length:,} characters", "line_chars"), name, line)
    pattern = _DIGIT_RUNS.get(lim.digits)
    if pattern is None:
        pattern = _DIGIT_RUNS[lim.digits] = re.compile(r"(?<![0-9])[0-9]{%d}" % (lim.digits + 1))
    m = pattern.search(text)
    if m is not None:
        run = _DIGITS.match(text, m.start())
        length = (m.end() if run is None else run.end()) - m.start()
        make = error or _default_error("digits")
        raise make(said(f"a number of {length:,} digits", "digits"), name, line_of(text, m.start()))


def line_of(text: str, index: int) -> int:
    """The 1-based line of ``text[index]`` (``\\n``, ``\\r\\n`` and ``\\r`` end lines)."""
    return text.count("\n", 0, index) + text.count("\r", 0, index) - text.count("\r\n", 0, index) + 1
