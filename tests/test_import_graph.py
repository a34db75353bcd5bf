"""Every arrow points down: no import cycle in the Python package, nor in the Rust core.

The Python graph is read from the source with :mod:`ast`, every ``import`` and ``from ... import``
anywhere in a file: at the top, inside functions, under ``if TYPE_CHECKING:`` (an import moved into
a function, or kept for the type checker only, still says that one module needs the other). Its
nodes are the modules of ``python/clavel``, a package's ``__init__.py`` being the package's own node
(``clavel.firmware``). The edges:

* ``import a.b.c`` -> ``a.b.c``;
* ``from pkg import name`` -> ``pkg.name`` when that is a module (``from . import robot``), else
  ``pkg`` (its ``__init__`` provides ``name``: ``from .firmware import klipper_conventions`` is an
  edge to ``clavel.firmware``), relative imports resolved against the importing module's package.

and, as Python runs the ``__init__`` of each package on the way to a module, an edge to each
package above the target that does not hold the importing module (``from ..robotfile.scan import
key_lines`` in ``clavel.firmware.klipper`` is an edge to ``clavel.robotfile.scan`` and to
``clavel.robotfile``, not to ``clavel``). A module's own packages are left out: they are already
being initialised when it runs, and a package's ``__init__`` re-exports its modules, so counting
them would put every module in a circle with its own package.

The Rust graph: a node per file ``crates/clavel-core/src/X.rs``, an edge X -> Y for each ``use
crate::Y`` (also in a ``use crate::{Y, ...}`` group) and each ``crate::Y::`` path in X's code
(comments left out, so that doc links are not dependencies). ``lib.rs`` is not a node: its
re-exports are the crate's face, not a dependency of a module.
"""

from __future__ import annotations

import ast
import pathlib
import re
from typing import Iterable, Mapping

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "clavel"
CORE = ROOT / "crates" / "clavel-core" / "src"

Edge = tuple[str, str]  # (where: "file:line", target module)


# -- the cycle detector ---------------------------------------------------------------------------
def components(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node, or of one node with an edge to
    itself, each sorted (Tarjan's algorithm, iterative): the nodes that lie on a cycle."""
    nodes = sorted(set(graph) | {t for targets in graph.values() for t in targets})
    succ = {n: sorted(set(graph.get(n, ()))) for n in nodes}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(succ[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(succ[child])))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in succ[node]:
                    found.append(sorted(component))
    return sorted(found)


def cycles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """One cycle (a list of nodes, the first repeated at the end) per component of
    :func:`components`: a shortest one through its smallest node."""
    succ = {n: sorted(set(targets)) for n, targets in graph.items()}
    return [_cycle_in(c, succ) for c in components(graph)]


def _cycle_in(component: list[str], succ: Mapping[str, list[str]]) -> list[str]:
    """A shortest cycle through the component's smallest node, inside the component."""
    start, members = component[0], set(component)
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for child in succ[node]:
                if child == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [start] + path[::-1][1:] + [start] if node != start else [start, start]
                if child in members and child not in previous:
                    previous[child] = node
                    following.append(child)
        frontier = following
    raise AssertionError(f"no cycle in the component {component}")  # pragma: no cover


def _message(graph: Mapping[str, Iterable[str]], where: Mapping[tuple[str, str], str]) -> str:
    """The cycles of ``graph``: one named per component, with where each of its edges is, and the
    component's other members."""
    lines = []
    for component, cycle in zip(components(graph), cycles(graph)):
        lines.append(" -> ".join(cycle))
        lines.extend(f"    {a} -> {b}: {where.get((a, b), '?')}" for a, b in zip(cycle, cycle[1:]))
        rest = [n for n in component if n not in cycle]
        if rest:
            lines.append(f"    (and in the same circle: {', '.join(rest)})")
    return "import cycles:\n" + "\n".join(lines)


# -- the Python package ---------------------------------------------------------------------------
def python_modules(package: pathlib.Path = PACKAGE) -> dict[str, pathlib.Path]:
    """Module name -> file, for every .py file of the package (``__init__.py``: the package's name)
    and every compiled module (``_core``: its stub ``.pyi`` or the extension), which import nothing
    of the package."""
    out = {}
    for path in sorted(package.rglob("*")):
        if path.suffix not in (".py", ".pyi", ".so", ".pyd"):
            continue
        parts = list(path.relative_to(package.parent).parts)
        parts[-1] = parts[-1].split(".")[0]  # _core.abi3.so: _core
        if parts[-1] == "__init__":
            parts.pop()
        name = ".".join(parts)
        if path.suffix == ".py" or name not in out:
            out[name] = path
    return out


def python_imports(name: str, path: pathlib.Path, modules: Mapping[str, pathlib.Path]) -> list[tuple[str, int]]:
    """(target module, line) of every import of ``name`` (the file ``path``) of a module in ``modules``."""
    is_package = path.name == "__init__.py"
    package = name if is_package else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out += [(alias.name, node.lineno) for alias in node.names if alias.name in modules]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                up = node.level - 1
                if up >= len(parts):
                    raise AssertionError(f"{path}:{node.lineno}: relative import beyond the top package")
                base = ".".join(parts[:len(parts) - up] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                if sub in modules:
                    out.append((sub, node.lineno))
                elif base in modules:
                    out.append((base, node.lineno))
    return [(target, line) for target, line in out if target != name]


def python_graph(package: pathlib.Path = PACKAGE) -> tuple[dict[str, set[str]], dict[Edge, str]]:
    """The import graph of the package and, per edge, where it is (the first file:line)."""
    modules = python_modules(package)
    graph: dict[str, set[str]] = {name: set() for name in modules}
    where: dict[Edge, str] = {}
    for name, path in modules.items():
        if path.suffix != ".py":
            continue
        for target, line in python_imports(name, path, modules):
            parts = target.split(".")
            above = [".".join(parts[:k]) for k in range(1, len(parts))]
            for node in [target] + [p for p in above if p in modules and not (name + ".").startswith(p + ".")]:
                graph[name].add(node)
                where.setdefault((name, node), f"{path.relative_to(package.parent)}:{line}")
    return graph, where


# -- the Rust core --------------------------------------------------------------------------------
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_USE_GROUP = re.compile(r"\bcrate::\{([^}]*)\}")
_PATH = re.compile(r"\bcrate::([A-Za-z_]\w*)\s*(?:::|;|,|\}|\s+as\b)")


def rust_graph(src: pathlib.Path = CORE) -> tuple[dict[str, set[str]], dict[Edge, str]]:
    """The module graph of the core: X -> Y for ``use crate::Y...`` and ``crate::Y::`` in X.rs."""
    files = {p.stem: p for p in sorted(src.glob("*.rs")) if p.stem != "lib"}
    graph: dict[str, set[str]] = {name: set() for name in files}
    where: dict[Edge, str] = {}
    for name, path in files.items():
        text = path.read_text(encoding="utf-8")
        code = _COMMENT.sub(lambda m: "\n" * m.group().count("\n"), text)  # the lines keep their numbers
        found: list[tuple[str, int]] = []
        for m in _PATH.finditer(code):
            found.append((m.group(1), code.count("\n", 0, m.start()) + 1))
        for m in _USE_GROUP.finditer(code):
            line = code.count("\n", 0, m.start()) + 1
            found += [(item.strip().split("::")[0].strip(), line) for item in m.group(1).split(",") if item.strip()]
        for target, line in found:
            if target in files and target != name:
                graph[name].add(target)
                where.setdefault((name, target), f"{path.relative_to(src.parent)}:{line}")
    return graph, where


# -- the tests ------------------------------------------------------------------------------------
def test_the_python_package_has_no_import_cycle():
    graph, where = python_graph()
    assert len(graph) > 50 and "clavel.robot" in graph and "clavel.conventions" in graph["clavel.cli.poses"]
    assert not components(graph), _message(graph, where)


def test_the_rust_core_has_no_module_cycle():
    graph, where = rust_graph()
    assert len(graph) > 10 and "geometry" in graph["ik"]
    assert not components(graph), _message(graph, where)


def test_the_detector_finds_a_planted_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a"}}) == []
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"e"}}) == [["a", "b", "c", "a"],
                                                                                     ["e", "e"]]
    # Two cycles sharing a node are one component: one cycle is named, through its smallest node.
    assert cycles({"m": {"n", "x"}, "n": {"m"}, "x": {"y"}, "y": {"m"}}) == [["m", "n", "m"]]


def test_the_python_reader_counts_imports_in_functions_and_for_the_type_checker(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from . import low\nfrom .sub import high\n")
    (pkg / "low.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .sub.high import H\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "high.py").write_text("def f():\n    from .. import low\n    from ..sub import helper\n")
    (pkg / "sub" / "helper.py").write_text("import pkg.low\nfrom pkg.sub import nothing_here\nfrom ..other.x import X\n")
    (pkg / "other").mkdir()
    (pkg / "other" / "__init__.py").write_text("from .x import X\n")
    (pkg / "other" / "x.py").write_text("X = 1\n")
    graph, where = python_graph(pkg)
    # pkg.sub.helper's import of pkg.other.x runs pkg.other's __init__ too; its own packages are not edges.
    assert graph == {"pkg": {"pkg.low", "pkg.sub", "pkg.sub.high"}, "pkg.low": {"pkg.sub", "pkg.sub.high"},
                     "pkg.sub": set(), "pkg.sub.high": {"pkg.low", "pkg.sub.helper"},
                     "pkg.sub.helper": {"pkg.low", "pkg.sub", "pkg.other", "pkg.other.x"},
                     "pkg.other": {"pkg.other.x"}, "pkg.other.x": set()}
    assert cycles(graph) == [["pkg.low", "pkg.sub.high", "pkg.low"]]
    message = _message(graph, where)
    assert "pkg/low.py:3" in message and "pkg/sub/high.py:2" in message


def test_the_rust_reader_follows_uses_and_paths_but_not_comments(tmp_path):
    (tmp_path / "lib.rs").write_text("pub mod a;\npub mod b;\npub mod c;\npub use a::A;\n")
    (tmp_path / "a.rs").write_text("use crate::{b::B, math};\n/// see [`crate::c::C`]\npub struct A;\n")
    (tmp_path / "b.rs").write_text("// use crate::a;\npub fn f() -> f64 { crate::c::g() }\n")
    (tmp_path / "c.rs").write_text("use crate::a as first;\npub fn g() -> f64 { 0.0 }\n")
    graph, where = rust_graph(tmp_path)
    assert graph == {"a": {"b"}, "b": {"c"}, "c": {"a"}}
    assert cycles(graph) == [["a", "b", "c", "a"]]
    assert where[("b", "c")].endswith("b.rs:2")
