"""The C library builds for a Cortex-M4F (thumbv7em-none-eabihf, no_std, panic = abort) and its
code size is what docs/FFI.md reports the script for. Skipped, saying so, where the target is
not installed (`rustup target add thumbv7em-none-eabihf`)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TARGET = "thumbv7em-none-eabihf"


def _target_installed() -> bool:
    if shutil.which("rustup") is None:
        return False
    listed = subprocess.run(["rustup", "target", "list", "--installed"], capture_output=True, text=True)
    return TARGET in listed.stdout.split()


@pytest.mark.skipif(not _target_installed(), reason=f"the Rust target {TARGET} is not installed "
                                                     f"(rustup target add {TARGET})")
def test_the_library_builds_for_a_cortex_m4f():
    run = subprocess.run(["bash", str(ROOT / "crates" / "clavel-ffi" / "embedded-size.sh")], cwd=ROOT,
                         capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    sizes = dict(re.findall(r"^(\S+)\s+text\s+(\d+)", run.stdout, re.M))
    # Every function linked, and the stepper callback's f32 path alone a small part of it.
    assert int(sizes["all"]) > 0 and 0 < int(sizes["leg_angle_f32"]) < int(sizes["all"]) / 10
