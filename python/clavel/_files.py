"""Reading the user's files as text: one rule for every reader (robot files, firmware configs, CSV
inputs, dynamics and tolerance files, paths). UTF-8, with or without a byte-order mark; a byte
that is not UTF-8 is an error naming the file, the line and the byte. Every text is held to the
limits of :mod:`clavel.limits` (its size before it is read, its lines, its runs of digits)."""

from __future__ import annotations

import os
from typing import Callable, Optional, Union

from .errors import InputError
from .limits import check_text, read_capped

PathLike = Union[str, "os.PathLike[str]"]
#: Makes the error of a file that is not UTF-8: (detail, file name, 1-based line) -> the exception.
ErrorMaker = Callable[[str, str, Optional[int]], Exception]


def _input_error(detail: str, name: str, line: int | None) -> Exception:
    return InputError(f"{name}: {detail}" if line is None else f"{name}:{line}: {detail}")


def decode_text(data: bytes, name: str, error: ErrorMaker = _input_error) -> str:
    """``data`` as text (UTF-8, a leading byte-order mark dropped); else ``error("not UTF-8 text
    (byte 0x..)", name, line)`` is raised, by default an InputError ``name:line: not UTF-8 ...``."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise error(f"not UTF-8 text (byte 0x{data[e.start]:02x})", name, line) from None


def read_text(path: PathLike, error: ErrorMaker | None = None, kind: str = "config") -> str:
    """The text of the file at ``path`` (:func:`decode_text`; ``"-"``: the standard input),
    held to the limits of ``kind`` (``"config"`` or ``"data"``, :func:`clavel.limits.read_capped`
    and :func:`~clavel.limits.check_text`); OSError as open raises it. ``error`` makes the
    errors (default: an InputError, a :class:`~clavel.limits.LimitError` for a limit)."""
    name = "<stdin>" if path == "-" else os.fspath(path)
    text = decode_text(read_capped(path, kind, error), name, error or _input_error)
    check_text(text, name, kind, error)
    return text


def source_text(source: PathLike, name: str | None, what: str, marker: str | None = None) -> tuple[str, str]:
    """(text, name for messages) of a reader's ``source``: the text itself when it is a string
    with a line break (or, with ``marker``, one that holds it and names no file), else the file at
    that path (:func:`read_text`). ``what`` names text given directly ("printer.cfg text")."""
    if isinstance(source, str) and ("\n" in source or "\r" in source
                                    or (marker is not None and marker in source and not os.path.exists(source))):
        text, shown = source.lstrip("\ufeff"), name or f"{what} text"
        check_text(text, shown, "config")
        return text, shown
    shown = name or os.fspath(source)
    return read_text(source), shown
