"""The trapezoidal time law around its switch distance v^2 / a, where the triangle (peak speed
sqrt(d a) < v) becomes the trapezoid with a cruise at v: the duration against the closed form of
the time-optimal rest-to-rest motion under |s_dot| <= v, |s_ddot| <= a (written here, not taken
from the law), the speed against min(a t, v_peak, a (T - t)), and the profile's continuity,
monotonicity and bounds, on a grid of distances tight around the switch on both sides; then the
same through :func:`timed` and the command line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from clavel.cli import main
from clavel.motion.paths import polyline
from clavel.motion.timelaw import Trapezoidal, timed

#: (v_max m/s, a_max m/s^2): the command line's defaults, slow and gentle, fast and hard, and
#: numbers that are not round in binary.
LAWS = [(2.0, 30.0), (0.25, 0.5), (5.0, 200.0), (0.3, 7.0)]

#: Relative offsets of the distance from the switch v^2 / a: both sides, from far to the last ulp.
_SIDE = [0.5, 0.1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
OFFSETS = [-k for k in _SIDE] + [0.0] + _SIDE[::-1]


def distances(v: float, a: float) -> list[float]:
    switch = v * v / a
    near = [switch * (1 + k) for k in OFFSETS]
    return near + [float(np.nextafter(switch, 0.0)), float(np.nextafter(switch, np.inf))]


def optimal_duration(d: float, v: float, a: float) -> float:
    """The shortest rest-to-rest time over d: accelerate at a and brake at a; if the peak speed
    sqrt(d a) would exceed v, cruise at v over what is left, d - v^2 / a."""
    if math.sqrt(d * a) <= v:
        return 2 * math.sqrt(d / a)
    return d / v + v / a


def reference_speed(t: np.ndarray, d: float, v: float, a: float) -> np.ndarray:
    """The optimal profile's speed: min(a t, peak, a (T - t)), peak = min(v, sqrt(d a))."""
    T = optimal_duration(d, v, a)
    return np.minimum(np.minimum(a * t, min(v, math.sqrt(d * a))), a * (T - t))


@pytest.mark.parametrize("v, a", LAWS)
def test_the_trapezoid_switches_from_triangle_to_cruise_at_v2_over_a(v, a):
    law = Trapezoidal(v, a)
    for d in distances(v, a):
        prof = law.profile(d)
        T = optimal_duration(d, v, a)
        what = f"d = {d!r} (switch {v * v / a!r})"
        # The two closed forms agree to second order at the switch: a switch at the wrong distance
        # changes T by (sqrt(d a) / v - 1)^2 v / a, which shows at 1e-12 from about 1e-5 off the
        # switch; closer, the bounds and the shape below show it.
        assert prof.duration == pytest.approx(T, rel=1e-12), what
        assert prof.distance == d
        n = 20001
        t = np.linspace(0.0, prof.duration, n)
        # The phase boundaries themselves and times just around them.
        ta = min(v / a, math.sqrt(d / a))
        edges = np.array([ta, prof.duration - ta])
        t = np.unique(np.clip(np.concatenate([t, edges, edges * (1 - 1e-9), edges * (1 + 1e-9)]), 0, prof.duration))
        s, sd, sdd = prof.evaluate(t)
        assert s[0] == 0 and s[-1] == pytest.approx(d, rel=1e-12) and sd[0] == 0 and sd[-1] == 0, what
        # Bounds: the speed never above v, the acceleration within +-a.
        assert sd.max() <= v * (1 + 1e-12) and np.abs(sdd).max() <= a * (1 + 1e-12), what
        # The shape of the optimum: the speed is min(a t, peak, a (T - t)).
        assert np.abs(sd - reference_speed(t, d, v, a)).max() <= 1e-9 * v, what
        # Monotonic and continuous: s never goes back; between neighbouring times s moves by at
        # most v dt and s_dot changes by at most a dt (a jump in either is a discontinuity).
        dt = np.diff(t)
        ds, dsd = np.diff(s), np.diff(sd)
        assert (ds >= -1e-15 * d).all(), what
        assert (np.abs(ds) <= v * dt * (1 + 1e-9) + 1e-15 * d).all(), what
        assert (np.abs(dsd) <= a * dt * (1 + 1e-9) + 1e-12 * v).all(), what
        # s is the integral of s_dot (trapezoid rule: exact on the linear pieces, a dt^2 at the kinks).
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (sd[1:] + sd[:-1]) * dt)])
        assert np.abs(integral - s).max() <= a * dt.max() ** 2 + 1e-12 * d, what


@pytest.mark.parametrize("v, a", LAWS[:2])
def test_a_timed_straight_line_near_the_switch_takes_the_optimal_time(v, a):
    for d in distances(v, a)[::2]:
        tr = timed(polyline([[0.0, 0.0, -0.8], [d, 0.0, -0.8]]), Trapezoidal(v, a), dt=1e-4)
        assert tr.duration == pytest.approx(optimal_duration(d, v, a), rel=1e-12), d
        assert np.allclose(tr.p[-1], [d, 0.0, -0.8], rtol=0, atol=1e-12 * max(d, 1.0))
        assert tr.speed.max() <= v * (1 + 1e-12)
        assert (np.diff(tr.p[:, 0]) >= -1e-15).all()


@pytest.mark.parametrize("offset", [-1e-3, 0.0, 1e-3])
def test_the_command_line_times_a_segment_near_the_switch_optimally(tmp_path, capsys, offset):
    # The command line's defaults are 2 m/s and 30 m/s^2: the switch is at 2^2 / 30 m.
    v, a = 2.0, 30.0
    d = v * v / a * (1 + offset)
    w = tmp_path / "w.csv"
    w.write_text(f"x_m,y_m,z_m\n0,0,-0.85\n{d!r},0,-0.85\n")
    code = main(["motion", "--preset", "industrial", "--waypoints", str(w), "--law", "trapezoid",
                 "--format", "json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert json.loads(out)["cycle_time_s"] == pytest.approx(optimal_duration(d, v, a), rel=1e-12)
