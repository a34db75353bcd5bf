"""The TOML scanner of robot files: where each key is (tomllib reports no line numbers for keys),
and how deep the text nests before the TOML parser sees it."""

from __future__ import annotations

import re

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]  # tomllib's backport, the same API

__all__ = ["key_lines", "MAX_NESTING"]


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


# -- nesting: bounded before the TOML parser, which recurses once per level -----------------------
#: The deepest nesting of arrays and inline tables a robot file may have (it needs three at most:
#: ``legs = { 2 = { shoulder = [...] } }``). Deeper text is an error before it is parsed, so that the
#: parser's recursion stays small.
MAX_NESTING = 32
_NEST_TOKEN = re.compile(r"""\"\"\"|'''|["'#\[\]{}\n]""")
_STRING_END = {  # from after an opening quote to after its closing quote
    '"""': re.compile(r'(?:[^"\\]|\\.|"(?!""))*"""(?:""?)?', re.S),  # """a"""" holds a"
    "'''": re.compile(r"(?:[^']|'(?!''))*'''(?:''?)?"),
    '"': re.compile(r'(?:[^"\\\n]|\\.)*"'),
    "'": re.compile(r"[^'\n]*'"),
}


def _too_deep(text: str) -> tuple[int, int] | None:
    """The (line, column), 1-based, of the first ``[`` or ``{`` nested deeper than MAX_NESTING.

    Strings, comments and table headers are skipped; None when nothing is too deep (text that is
    not TOML is left to the parser to report).
    """
    depth, line, line_start, pos = 0, 1, 0, 0
    while True:
        m = _NEST_TOKEN.search(text, pos)
        if m is None:
            return None
        token, pos = m.group(), m.end()
        if token == "\n":
            line, line_start = line + 1, pos
        elif token in _STRING_END:
            end = _STRING_END[token].match(text, pos)
            if end is None:  # unterminated: the parser says so
                return None
            newlines = text.count("\n", pos, end.end())
            if newlines:
                line, line_start = line + newlines, text.rfind("\n", pos, end.end()) + 1
            pos = end.end()
        elif token == "#" or (token == "[" and depth == 0 and not text[line_start:m.start()].strip(" \t")):
            newline = text.find("\n", pos)  # a comment, or a table header: the rest of the line
            pos = len(text) if newline < 0 else newline
        elif token in "[{":
            depth += 1
            if depth > MAX_NESTING:
                return line, m.start() - line_start + 1
        else:
            depth = max(depth - 1, 0)
