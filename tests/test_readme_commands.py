"""Every command of the README's "Command line and robot files" block runs as written.

The block is read from README.md, so a command added there is run here too. Each runs in a
scratch directory that sees the repository's examples/ (the commands name files there), in
order (`convert ... > my-delta.toml` makes the file the next ones use), and must exit 0 with
no traceback; `clavel view` starts a server that runs until stopped, so for it the robot file
is checked and the server's start is left to tests/view/.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def readme_commands() -> list[str]:
    """The indented `clavel ...` lines after the heading "## Command line and robot files"."""
    text = (ROOT / "README.md").read_text()
    block = text.split("## Command line and robot files", 1)[1]
    lines = []
    for line in block.splitlines()[1:]:
        if not line.startswith("    "):
            break
        lines.append(line.strip())
    return lines


def split(line: str) -> tuple[list[str], str | None]:
    """The command's arguments (its `#` comment dropped) and the file a `>` redirects it to."""
    words = shlex.split(line, comments=True)
    out = None
    if ">" in words:
        i = words.index(">")
        words, out = words[:i], words[i + 1]
    return words, out


def test_the_readme_lists_the_commands():
    commands = readme_commands()
    assert len(commands) >= 10
    assert all(c.startswith("clavel ") for c in commands), commands


def test_every_readme_command_runs(tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    for line in readme_commands():
        words, out = split(line)
        assert words[0] == "clavel"
        args = words[1:]
        if args[0] == "view":
            # The server runs until stopped: check here that what it is given reads.
            args = ["fk", "--robot", args[args.index("--robot") + 1], "0", "0", "0"]
        run = subprocess.run([sys.executable, "-m", "clavel", *args], cwd=tmp_path,
                             capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, f"{line}\nexit {run.returncode}\n{run.stderr[-2000:]}"
        assert "Traceback" not in run.stderr, line
        if out is not None:
            (tmp_path / out).write_text(run.stdout)
    for made in ("my-delta.toml", "my-delta.html", "as-built.toml", "delta.xml"):
        assert (tmp_path / made).stat().st_size > 0, made
