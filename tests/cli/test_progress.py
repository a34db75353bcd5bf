"""Long work shows its progress (percentage and time left, tqdm) on a terminal and stays silent
when stderr is piped."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pty = pytest.importorskip("pty")


def _run_on_terminal(args, cwd):
    """Runs ``python -m clavel ARGS`` with stderr on a pseudo-terminal; (exit code, what the
    terminal showed)."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "clavel", *args], cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:  # the other side closed
            break
        if not chunk:
            break
        shown += chunk
    os.close(master)
    return proc.wait(timeout=120), shown.decode("utf-8", "replace")


def _poses(tmp_path, n=300_000):
    rng = np.random.default_rng(0)
    p = np.column_stack([rng.uniform(-0.2, 0.2, n), rng.uniform(-0.2, 0.2, n), rng.uniform(-0.9, -0.6, n)])
    path = tmp_path / "poses.csv"
    np.savetxt(path, p, delimiter=",", header="x_m,y_m,z_m", comments="", fmt="%.6f")
    return path


def test_a_long_batch_shows_percentage_and_time_left_on_a_terminal(tmp_path):
    path = _poses(tmp_path)
    code, shown = _run_on_terminal(["ik", "--input", str(path), "--format", "csv"], tmp_path)
    assert code == 0, shown
    assert "clavel ik" in shown and "100%" in shown
    assert "<" in shown and "poses/s" in shown  # tqdm's elapsed<remaining and rate


def test_progress_stays_silent_when_piped(tmp_path):
    path = _poses(tmp_path)
    run = subprocess.run([sys.executable, "-m", "clavel", "ik", "--input", str(path), "--format", "csv"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "%" not in run.stderr


def test_the_workspace_volume_shows_its_progress_on_a_terminal(tmp_path):
    code, shown = _run_on_terminal(["workspace", "--slabs", "16", "--sectors", "16", "--cells", "16"], tmp_path)
    assert code == 0, shown
    assert "clavel workspace volume" in shown and "%|" in shown and "nodes/s" in shown
