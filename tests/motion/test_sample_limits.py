"""The samples of a trajectory are counted before anything is allocated: a step, a speed, a dwell
or a G-code feed that makes a motion of more than ``max_samples`` samples is a named error
(SampleLimitError, exit 2 on the command line), never terabytes asked of the allocator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from clavel.cli import main
from clavel.motion import MAX_SAMPLES, JerkLimited, SampleLimitError, Trapezoidal, parse_gcode, polyline, timed
from clavel.motion.timelaw import sample_count, sample_times


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("duration, dt", [(1.0, 0.1), (1.0, 0.3), (0.5, 1.0), (2.0, 1e-3), (0.0, 1e-3)])
def test_the_count_is_the_samples_sample_times_makes(duration, dt):
    t = sample_times(duration, dt)
    assert t[0] == 0.0 and t[-1] == pytest.approx(duration) and np.all(np.diff(t) <= dt * (1 + 1e-12))
    # sample_count counts the grid of steps; sample_times adds ``duration`` itself after a short last step.
    assert len(t) - sample_count(duration, dt) in (0, 1)


def test_the_limit_is_the_count_of_samples_both_sides_of_it():
    # 1 s at 0.1 s: 11 samples (0, 0.1, ..., 1.0); the check reserves one for a short last step.
    assert len(sample_times(1.0, 0.1, max_samples=12)) == 11
    with pytest.raises(SampleLimitError, match="more than the limit of 11") as e:
        sample_times(1.0, 0.1, max_samples=11)
    assert e.value.limit == 11 and e.value.samples == pytest.approx(11)


@pytest.mark.parametrize("duration, dt", [(1.0, 1e-300), (1e300, 1e-3), (math.inf, 1e-3), (1e308, 1e-308)])
def test_counts_past_any_array_are_refused_by_name(duration, dt):
    with pytest.raises(SampleLimitError, match=f"more than the limit of {MAX_SAMPLES:,}"):
        sample_times(duration, dt)  # OverflowError, MemoryError, or a 5.8 TiB request before


LINE = polyline([[0.0, 0.0, -0.8], [0.1, 0.0, -0.8]])


@pytest.mark.parametrize("law", [Trapezoidal(1.0, 10.0), JerkLimited(1.0, 10.0, 500.0)], ids=["trapezoid", "jerk"])
def test_timed_checks_the_count_before_sampling(law):
    whole = timed(LINE, law, 1e-3)
    n = whole.t.size
    assert timed(LINE, law, 1e-3, max_samples=n + 1).t.size == n
    with pytest.raises(SampleLimitError):
        timed(LINE, law, 1e-3, max_samples=n - 2)
    with pytest.raises(SampleLimitError):
        timed(LINE, law, 1e-12)


def test_a_tiny_feed_and_a_long_dwell_of_g_code_are_refused():
    law = Trapezoidal(1.0, 10.0)
    slow = parse_gcode("G21\nG1 X0 Y0 Z-800 F0.0001\nG1 X10 Y0 Z-800\n")
    with pytest.raises(SampleLimitError):
        timed(slow, law, 1e-3)
    dwell = parse_gcode("G21\nG1 X0 Y0 Z-800 F1000\nG4 P10000000\nG1 X10 Y0 Z-800\n")
    with pytest.raises(SampleLimitError, match="lasts 1e\\+07 s"):
        timed(dwell, law, 1e-3)


@pytest.mark.parametrize("args", [["--dt", "1e-12"], ["--dt", "1e-7"], ["--speed", "1e-300"], ["--dwell", "1e300"],
                                  ["--speed", "1e-300", "--law", "topp"]],
                         ids=["dt 1e-12", "dt 1e-7", "speed 1e-300", "dwell 1e300", "topp speed 1e-300"])
def test_the_command_line_says_so_with_exit_2(args, capsys):
    # Before: exit 3 after trying to allocate up to 5.8 TiB (--dt 1e-7: 79 s at 5.3 GB).
    code, out, err = run(["motion", "--preset", "industrial", *args], capsys)
    assert code == 2, err
    assert f"more than the limit of {MAX_SAMPLES:,} (max_samples" in err
    assert "Warning" not in err  # no numpy RuntimeWarning before the error


@pytest.mark.parametrize("program", ["G21\nG1 X0 Y0 Z-800 F0.0001\nG1 X10 Y0 Z-800\n",
                                     "G21\nG1 X0 Y0 Z-800 F1000\nG4 P10000000\nG1 X10 Y0 Z-800\n"],
                         ids=["F0.0001", "G4 P1e7"])
def test_g_code_on_the_command_line(tmp_path, capsys, program):
    f = tmp_path / "job.gcode"
    f.write_text(program)
    code, out, err = run(["motion", "--preset", "industrial", "--gcode", str(f)], capsys)
    assert code == 2 and "(max_samples" in err, err
