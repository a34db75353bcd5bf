"""The documentation's examples run and say what they claim: the docstring examples of every
clavel module (doctest), and the README's Python code blocks."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import clavel

ROOT = Path(__file__).resolve().parent.parent


def clavel_modules() -> list[str]:
    """Every pure-Python module of the package (the compiled _core has no docstring examples)."""
    names = ["clavel"]
    for info in pkgutil.walk_packages(clavel.__path__, prefix="clavel."):
        if info.name.split(".")[-1].startswith("_") and info.name != "clavel.__main__":
            continue
        names.append(info.name)
    return names


@pytest.mark.parametrize("name", clavel_modules())
def test_doctests(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(module, name)
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} docstring examples of {name} failed"


def test_the_package_has_docstring_examples():
    """The examples exist (so that test_doctests is not vacuous): the package's and Delta's."""
    finder = doctest.DocTestFinder(exclude_empty=True)
    attempted = sum(len(t.examples) for name in clavel_modules()
                    for t in finder.find(importlib.import_module(name), name))
    assert attempted >= 3
    assert doctest.DocTestFinder().find(clavel.Delta, "Delta")[0].examples


def python_blocks(path: Path) -> list[str]:
    """The fenced ```python blocks of a Markdown file."""
    if not path.exists():
        return []
    text = path.read_text(encoding="utf-8")
    return [m.group(1) for m in re.finditer(r"^```(?:python|py)[ \t]*\n(.*?)^```", text, re.M | re.S)]


README_BLOCKS = python_blocks(ROOT / "README.md")


@pytest.mark.parametrize("index", range(len(README_BLOCKS)) if README_BLOCKS else [None])
def test_readme_python_blocks(index, capsys):
    if index is None:
        pytest.skip("README.md has no python code block")
    code = README_BLOCKS[index]
    namespace: dict = {"__name__": f"readme_block_{index}"}
    exec(compile(code, f"README.md[python block {index}]", "exec"), namespace)
    # The block's own asserts ran; it printed what it meant to print without error.
    capsys.readouterr()


def test_the_docs_name_every_preset():
    # docs/CLI.md and docs/ROBOT-FILES.md list the built-in robots: all of clavel.PRESETS.
    import clavel

    for doc in ("CLI.md", "ROBOT-FILES.md"):
        text = (ROOT / "docs" / doc).read_text()
        for name in clavel.PRESETS:
            assert f"`{name}`" in text, (doc, name)


def test_help_examples_carry_their_comment_marks():
    # An example line of a command's --help is a command, then optionally "# what it does";
    # a description without its '#' would be pasted into a shell as arguments.
    import re

    import argparse

    from clavel.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        epilog = command.epilog or ""
        for line in epilog.split("examples:", 1)[-1].splitlines():
            if not line.startswith("  clavel "):
                continue
            command = line.split("#", 1)[0]
            assert not re.search(r"\s{3,}\S", command.rstrip()), (name, line)
