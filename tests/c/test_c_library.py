"""The C library (crates/clavel-ffi) seen from C: the static library built by cargo, the
conformance vectors written by :mod:`clavel.conformance`, and the C11 program ``tests/c/`` compiled
by the system C compiler with every warning an error, under AddressSanitizer and UBSan, checking
every function (f64 to 1e-12, f32 to its documented bound) and every status against the vectors;
and the C example of docs/FFI.md, compiled and run, printing what the page says it prints.

Skipped, with a message, only where gcc is missing; a failed check fails the test with the
program's output.
"""

from __future__ import annotations

import copy
import json
import os
import pathlib
import re
import shutil
import subprocess
from typing import Any

import pytest

from clavel import conformance

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
INCLUDE = ROOT / "crates" / "clavel-ffi" / "include"
SOURCES = ["conformance.c", "json.c"]
WARNINGS = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"]
SANITIZE = ["-g", "-O1", "-fno-omit-frame-pointer", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
LIBS = ["-lm", "-lpthread", "-ldl"]


def _run(cmd: list[str], what: str) -> subprocess.CompletedProcess[str]:
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        pytest.fail(f"{what} failed ({' '.join(cmd)}), exit {done.returncode}:\n{done.stdout}\n{done.stderr}")
    return done


@pytest.fixture(scope="module")
def gcc() -> str:
    found = shutil.which("gcc")
    if found is None:
        pytest.skip("gcc is not installed: the C test program cannot be compiled")
    return found


@pytest.fixture(scope="module")
def library(gcc: str) -> pathlib.Path:
    _run(["cargo", "build", "-p", "clavel-ffi", "--release"], "building the static library")
    lib = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "libclavel.a"
    assert lib.is_file(), f"cargo did not produce {lib}"
    return lib


#: The kinds of checks the program must run (its summary lines): every family of the header (a
#: missing function is a compile error of tests/c/conformance.c).
KINDS = ["status_names", "constructors_f64", "constructors_f32", "ik_f64", "ik_f32", "fk_f64", "fk_f32",
         "leg_angle_f64", "leg_angle_f32", "jacobians_f64", "jacobians_f32", "segment_speed_f64",
         "segment_speed_f32", "envelope_f64", "envelope_f32", "bad_input", "arbitrary_bytes"]


@pytest.fixture(scope="module")
def program(gcc: str, library: pathlib.Path, tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("c") / "conformance"
    _run([gcc, *WARNINGS, *SANITIZE, "-I", str(INCLUDE),
          *(str(HERE / s) for s in SOURCES), str(library), *LIBS, "-o", str(out)], "compiling tests/c")
    return out


@pytest.fixture(scope="module")
def vectors() -> dict[str, Any]:
    return conformance.vectors()


def _check(program: pathlib.Path, data: dict[str, Any], path: pathlib.Path) -> subprocess.CompletedProcess[str]:
    path.write_text(json.dumps(data, allow_nan=False), encoding="utf-8")
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="print_stacktrace=1")
    return subprocess.run([str(program), str(path)], capture_output=True, text=True, env=env, timeout=900)


def test_c_program_matches_the_vectors(program: pathlib.Path, vectors: dict[str, Any], tmp_path: pathlib.Path) -> None:
    done = _check(program, vectors, tmp_path / "vectors.json")
    assert done.returncode == 0, f"tests/c failed (exit {done.returncode}):\n{done.stdout}\n{done.stderr}"
    summary = dict(re.findall(r"^(\w+): (\d+) checks", done.stdout, re.M))
    assert summary.get("total") and "total: " in done.stdout and ", 0 failed" in done.stdout.splitlines()[-1]
    for kind in KINDS:
        assert int(summary.get(kind, 0)) > 0, f"no {kind} checks ran:\n{done.stdout}"


@pytest.mark.parametrize("change", ["ik angle", "fk position", "status"])
def test_c_program_fails_on_a_wrong_vector(program: pathlib.Path, vectors: dict[str, Any], tmp_path: pathlib.Path,
                                           change: str) -> None:
    """The program is not a rubber stamp: an expected angle or position 1e-9 off, or a status
    changed, is a failure that names the function."""
    data = copy.deepcopy(vectors)
    robot = data["robots"][0]
    if change == "ik angle":
        entry = next(e for e in robot["ik"] if e["status"] == "CLAVEL_OK")
        entry["theta1"][0] += 1e-9
        name = "ik_f64"
    elif change == "fk position":
        entry = next(e for e in robot["fk"] if e["status"] == "CLAVEL_OK")
        entry["p"][2] += 1e-9
        name = "fk_f64"
    else:
        entry = next(e for e in robot["leg_angle"] if e["status"] == "CLAVEL_UNREACHABLE")
        entry["status"], entry["theta1"] = "CLAVEL_OK", 0.0
        name = "leg_angle_f64"
    done = _check(program, data, tmp_path / "wrong.json")
    assert done.returncode == 1, f"the changed vector was not caught:\n{done.stdout}\n{done.stderr}"
    assert f"FAIL {name}" in done.stderr, done.stderr


def test_the_docs_c_example_prints_what_the_docs_say(gcc: str, library: pathlib.Path, tmp_path: pathlib.Path) -> None:
    text = (ROOT / "docs" / "FFI.md").read_text(encoding="utf-8")
    m = re.search(r"^```c\n(.*?)^```\n\nprints\n\n```text\n(.*?)^```", text, re.M | re.S)
    assert m, "docs/FFI.md has no C example followed by its output"
    source = tmp_path / "example.c"
    source.write_text(m.group(1), encoding="utf-8")
    exe = tmp_path / "example"
    _run([gcc, *WARNINGS, "-I", str(INCLUDE), str(source), str(library), *LIBS, "-o", str(exe)],
         "compiling the docs' example")
    done = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == m.group(2)
