"""The TOML scanner of robot files: where each key is (tomllib reports no line numbers for keys),
and how deep the text nests before the TOML parser sees it."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from .. import limits

if TYPE_CHECKING:
    from ..limits import ErrorMaker

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]  # tomllib's backport, the same API

__all__ = ["key_lines", "check_toml", "MAX_NESTING"]


# -- where each key is: tomllib reports no line numbers for keys -----------------------------------
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


class _Scanner:
    """Reads keys (bare, quoted, dotted) out of one line of valid TOML."""

    def __init__(self, text: str, pos: int = 0):
        self.text, self.pos = text, pos

    def skip_ws(self) -> None:
        while self.pos < len(self.text) and self.text[self.pos] in " \t":
            self.pos += 1

    def peek(self) -> str:
        return self.text[self.pos] if self.pos < len(self.text) else ""

    def key(self) -> tuple[str, ...] | None:
        """A dotted key at the position, or None."""
        parts = []
        while True:
            self.skip_ws()
            c = self.peek()
            if c == '"':
                end = self.pos + 1
                while end < len(self.text) and self.text[end] != '"':
                    end += 2 if self.text[end] == "\\" else 1
                raw = self.text[self.pos:end + 1]
                try:
                    parts.append(_toml.loads(f"k = {raw}")["k"])
                except _toml.TOMLDecodeError:
                    return None
                self.pos = end + 1
            elif c == "'":
                end = self.text.find("'", self.pos + 1)
                if end < 0:
                    return None
                parts.append(self.text[self.pos + 1:end])
                self.pos = end + 1
            else:
                m = _BARE_KEY.match(self.text, self.pos)
                if not m:
                    return None
                parts.append(m.group())
                self.pos = m.end()
            self.skip_ws()
            if self.peek() != ".":
                return tuple(parts)
            self.pos += 1

    def skip_value(self, closers: str) -> None:
        """Skips a value up to one of ``closers`` at depth 0 (strings, brackets, braces nested)."""
        depth = 0
        while self.pos < len(self.text):
            c = self.text[self.pos]
            if c in "\"'":
                self.skip_string()
                continue
            if c == "#":
                self.pos = len(self.text)
                return
            if c in "[{":
                depth += 1
            elif c in "]}":
                if depth == 0:
                    return
                depth -= 1
            elif depth == 0 and c in closers:
                return
            self.pos += 1

    def skip_string(self) -> None:
        q = self.text[self.pos]
        if self.text.startswith(q * 3, self.pos):
            end = self.text.find(q * 3, self.pos + 3)
            self.pos = len(self.text) if end < 0 else end + 3
            return
        end = self.pos + 1
        while end < len(self.text) and self.text[end] != q:
            end += 2 if (q == '"' and self.text[end] == "\\") else 1
        self.pos = end + 1


def _inline_table_keys(scanner: _Scanner, prefix: tuple[str, ...], line: int, out: dict[tuple[str, ...], int]) -> None:
    """Records the keys of an inline table whose ``{`` is at the scanner's position."""
    scanner.pos += 1
    while True:
        scanner.skip_ws()
        if scanner.peek() in ("}", ""):
            scanner.pos += 1
            return
        key = scanner.key()
        if key is None:
            return
        _record(out, prefix + key, line)
        scanner.skip_ws()
        if scanner.peek() != "=":
            return
        scanner.pos += 1
        scanner.skip_ws()
        if scanner.peek() == "{":
            _inline_table_keys(scanner, prefix + key, line, out)
        else:
            scanner.skip_value(",}")
        scanner.skip_ws()
        if scanner.peek() == ",":
            scanner.pos += 1


def _record(out: dict[tuple[str, ...], int], path: tuple[str, ...], line: int) -> None:
    for k in range(1, len(path) + 1):
        out.setdefault(path[:k], line)


def key_lines(text: str) -> dict[tuple[str, ...], int]:
    """The 1-based line where each key path (and each table) of a valid TOML text first appears."""
    out: dict[tuple[str, ...], int] = {}
    table: tuple[str, ...] = ()
    lines = text.splitlines()
    in_string: str | None = None   # the delimiter of an open multi-line string
    depth = 0                       # open brackets of a multi-line array
    for number, line in enumerate(lines, start=1):
        s = _Scanner(line)
        if in_string is not None:
            end = line.find(in_string)
            if end < 0:
                continue
            s.pos = end + 3
            in_string = None
        elif depth == 0:
            s.skip_ws()
            if s.peek() == "[":
                array = line[s.pos:].startswith("[[")
                s.pos += 2 if array else 1
                key = s.key()
                if key is not None:
                    table = key
                    _record(out, table, number)
                continue
            key = s.key()
            if key is None:
                continue
            _record(out, table + key, number)
            s.skip_ws()
            if s.peek() != "=":
                continue
            s.pos += 1
            s.skip_ws()
            if s.peek() == "{":
                _inline_table_keys(s, table + key, number, out)
                continue
        # The rest of the line is (part of) a value: follow strings and brackets across lines.
        while s.pos < len(line):
            c = line[s.pos]
            if c in "\"'":
                q = c
                if line.startswith(q * 3, s.pos):
                    end = line.find(q * 3, s.pos + 3)
                    if end < 0:
                        in_string = q * 3
                        break
                    s.pos = end + 3
                    continue
                s.skip_string()
                continue
            if c == "#":
                break
            if c in "[{":
                depth += 1
            elif c in "]}":
                depth = max(depth - 1, 0)
            s.pos += 1
    return out


# -- the limits: checked before the TOML parser, which recurses once per level of nesting and is
# quadratic in the parts of a key -----------------------------------------------------------------
#: The deepest nesting of arrays and inline tables a robot file may have by default (it needs three
#: at most: ``legs = { 2 = { shoulder = [...] } }``): :attr:`clavel.limits.Limits.nesting`.
MAX_NESTING = 32
_TOKEN = re.compile(r'"""' + r"|'''" + r"""|["'#\[\]{}=,.\n]|[A-Za-z0-9_+:-]+|[^"'#\[\]{}=,.\nA-Za-z0-9_+:-]+""")
_VALUE_RUN = re.compile(r"""[^"'#\[\]{}\n,]+""")
_BARE = re.compile(r"[A-Za-z0-9_+:.-]+")
_BASIC_STOP = re.compile(r'[\\"\n]')
_MULTI_BASIC_STOP = re.compile(r'\\|"""')


class _Limit(Exception):
    """A limit of the scan exceeded: (detail, line, the limit's name)."""


def check_toml(text: str, path: str, error: "ErrorMaker | None" = None) -> None:
    """Checks a TOML text against :mod:`clavel.limits` before it is parsed: arrays and inline
    tables nested at most ``nesting`` deep, keys of at most ``key_parts`` parts with their
    tables' (``[legs.2]`` then ``forearm``: 3), at most ``keys`` keys and tables, and bare values
    (numbers, dates) of at most ``digits`` characters. One pass, linear in the text; text that is
    not TOML is left to the parser to report. Raises ``error(detail, path, line)``, by default a
    :class:`~clavel.limits.LimitError`."""
    try:
        _scan(text, limits.current())
    except _Limit as e:
        detail, line, name = e.args
        if error is None:
            raise limits.LimitError(detail, path, line, name) from None
        raise error(detail, path, line) from None


def _scan(text: str, lim: limits.Limits) -> None:  # noqa: C901 - one state machine
    n = len(text)
    pos, line, line_start = 0, 1, 0
    stack: list[tuple[str, int]] = []   # open brackets, each with the key parts of what it fills
    table_parts = 0                       # the parts of the current [table] header
    keys = 0
    # "key": a key may start; "in_key": after a part of a key; "dot": after its dot; "value"
    state = "key"
    parts = 0         # the parts of the key being read, with its table's
    header = False    # within [table] or [[table]]

    def fail(detail: str, name: str) -> None:
        raise _Limit(limits.said(detail, name), line, name)

    def key_part() -> None:
        nonlocal parts, state
        parts += 1
        state = "in_key"
        if parts > lim.key_parts:
            fail(f"a key of more than {lim.key_parts} parts, with its tables'", "key_parts")

    def key_done() -> None:
        nonlocal keys
        keys += 1
        if keys > lim.keys:
            fail(f"more than {lim.keys:,} keys and tables", "keys")

    while pos < n:
        if state == "value":  # the characters of a value up to a bracket, a string, a comma: at once
            run = _VALUE_RUN.match(text, pos)
            if run is not None:
                if run.end() - pos > lim.digits:
                    for bare in _BARE.finditer(text, pos, run.end()):
                        if bare.end() - bare.start() > lim.digits:
                            fail(f"a value of {bare.end() - bare.start():,} characters (a number, a date)", "digits")
                pos = run.end()
                continue
        m = _TOKEN.match(text, pos)
        if m is None:  # pragma: no cover - the pattern matches every character
            return
        tok, pos = m.group(), m.end()
        c = tok[0]
        if tok == "\n":
            line, line_start = line + 1, pos
            if not stack or stack[-1][0] == "{":  # a newline ends a key/value (not within an array)
                stack.clear()
                state, parts, header = "key", table_parts, False
            continue
        if c in " \t\r" and not tok.strip(" \t\r"):
            continue
        if c == "#":
            end = text.find("\n", pos)
            pos = n if end < 0 else end
            continue
        if c in "\"'":
            if tok in ('"""', "'''"):
                end = _skip_multiline(text, pos, tok)
            elif c == '"':
                end = _skip_basic(text, pos)
            else:
                end = text.find("'", pos)
                newline = text.find("\n", pos)
                end = -1 if end < 0 or 0 <= newline < end else end + 1
            if end < 0:
                return  # unterminated: the parser says so
            newlines = text.count("\n", pos, end)
            if newlines:
                line, line_start = line + newlines, text.rfind("\n", pos, end) + 1
            pos = end
            if state in ("key", "dot"):
                key_part()
            elif state == "in_key":
                state = "value"
            continue
        if state == "key" and c == "[" and not stack and not header:  # a table header [a.b] or [[a.b]]
            if text.startswith("[", pos):
                pos += 1
            header, parts = True, 0
            continue
        if state in ("key", "dot") and (c.isalnum() or c in "_-"):
            key_part()
            continue
        if state == "in_key" and tok == ".":
            state = "dot"
            continue
        if header and c == "]":
            key_done()
            table_parts, header = parts, False
            if text.startswith("]", pos):
                pos += 1
            state, parts = "value", 0  # the rest of the line: a comment, or the parser's error
            continue
        if header:  # not a header TOML reads: the rest of the line is the parser's to report
            end = text.find("\n", pos)
            pos, header, state = (n if end < 0 else end), False, "value"
            continue
        if state == "in_key" and tok == "=":
            key_done()
            state = "value"
            continue
        if state == "value":
            if c in "[{":
                stack.append((c, parts))
                if len(stack) > lim.nesting:
                    fail(f"arrays or inline tables nested more than {lim.nesting} deep (column {pos - line_start})",
                         "nesting")
                if c == "{":
                    state = "key"
                continue
            if c in "]}":
                if stack:
                    parts = stack.pop()[1]  # what follows belongs to the key the bracket filled
                continue
            if c == "," and stack and stack[-1][0] == "{":
                state, parts = "key", stack[-1][1]
                continue
            continue
        if state == "key" and c == "}" and stack:  # an empty inline table
            parts = stack.pop()[1]
            state = "value"
            continue
        state = "value"  # anything else is not TOML's: the parser says where


def _skip_basic(text: str, pos: int) -> int:
    """The end (after the closing quote) of a basic string whose text starts at ``pos``; -1."""
    while True:
        m = _BASIC_STOP.search(text, pos)
        if m is None or m.group() == "\n":
            return -1
        if m.group() == '"':
            return m.end()
        pos = m.end() + 1


def _skip_multiline(text: str, pos: int, quote: str) -> int:
    """The end (after the closing quotes, and up to two more) of a multi-line string; -1."""
    if quote == "'''":
        end = text.find(quote, pos)
    else:
        while True:
            m = _MULTI_BASIC_STOP.search(text, pos)
            if m is None:
                return -1
            if m.group() == '"""':
                end = m.start()
                break
            pos = m.end() + 1
    if end < 0:
        return -1
    end += 3
    for _ in range(2):
        if text.startswith(quote[0], end):
            end += 1
    return end
