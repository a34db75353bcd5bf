"""Corner blends: clothoid pairs keep the curvature continuous at every join (circular arcs step
it), so the torque of a jerk-limited motion has no step there."""

from __future__ import annotations

import math

import numpy as np
import pytest

from clavel.errors import InputError
from clavel.motion import inverse_dynamics, timelaw
from clavel.motion.paths import Clothoid, corner_blend, pick_and_place

R = 0.01  # the corner radius, m


def _joins(path):
    br = path.breaks[1:-1]
    return br, path.evaluate(br, np.ones(br.size, dtype=bool)), path.evaluate(br)


@pytest.mark.parametrize("turn_deg", [30.0, 90.0, 150.0])
def test_a_clothoid_blend_joins_its_lines_with_continuous_tangent_and_curvature(turn_deg):
    d_in = np.array([1.0, 0.0, 0.0])
    d_out = np.array([math.cos(math.radians(turn_deg)), math.sin(math.radians(turn_deg)), 0.0])
    V = np.array([0.1, -0.2, -0.8])
    first, second = corner_blend(V, d_in, d_out, R)
    # Ends on the lines at the tangent length, tangents the lines', curvature zero there.
    p0, t0, k0 = (x[0] for x in first.evaluate(np.zeros(1)))
    p1, t1, k1 = (x[0] for x in second.evaluate(np.array([second.length])))
    assert np.abs(p0 - (V - R * d_in)).max() < 1e-15 and np.abs(p1 - (V + R * d_out)).max() < 1e-15
    assert np.abs(t0 - d_in).max() < 1e-15 and np.abs(t1 - d_out).max() < 1e-15
    assert np.abs(k0).max() == 0 and np.abs(k1).max() < 1e-12
    # The halves meet with the same point, tangent and curvature.
    a = [x[0] for x in first.evaluate(np.array([first.length]))]
    b = [x[0] for x in second.evaluate(np.zeros(1))]
    for x, y in zip(a, b):
        assert np.abs(x - y).max() < 1e-12 / R


def test_a_clothoid_is_parametrised_by_arc_length_with_curvature_linear_in_it():
    c = Clothoid((0.0, 0.0, -0.8), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.02, 0.03)
    s = np.linspace(0.0, c.length, 20001)
    p, d1, d2 = c.evaluate(s)
    assert np.abs(np.linalg.norm(d1, axis=1) - 1).max() < 1e-14
    # p' integrates to p: the trapezoid rule's error is at most ds^2 / 12 times the integral of
    # the third derivative's magnitude (~ (kappa^2 + 1 / A^2) L ~ 240 / m), ~ 5e-11 m.
    steps = 0.5 * (d1[1:] + d1[:-1]) * np.diff(s)[:, None]
    integral = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
    assert np.abs(p - p[0] - integral).max() < 5e-11
    # p'' is the derivative of p' (central differences) and |p''| = s / A^2.
    ds = s[1] - s[0]
    assert np.abs((d1[2:] - d1[:-2]) / (2 * ds) - d2[1:-1]).max() < 1e-6
    assert np.abs(np.linalg.norm(d2, axis=1) - s / 0.02 ** 2).max() < 1e-9


def test_the_cycle_with_clothoids_has_continuous_curvature_where_arcs_step_it():
    for blend, step in (("clothoid", 0.0), ("arc", 1 / R)):
        path = pick_and_place((0.0, 0.0, -0.9), corner_radius=R, blend=blend)
        br, left, right = _joins(path)
        smooth = np.abs(left[1] - right[1]).max(axis=1) < 1e-12      # not the stops at pick and place
        assert smooth.sum() == (12 if blend == "clothoid" else 8)
        jump = np.linalg.norm(left[2] - right[2], axis=1)[smooth]
        if step:
            assert np.all(np.abs(jump - step) < 1e-9 * step)
        else:
            assert jump.max() < 1e-9 / R


def _largest_torque_step(robot, params, blend, dt):
    path = pick_and_place((0.0, 0.0, -0.9), corner_radius=R, blend=blend)
    tr = timelaw.timed(path, timelaw.JerkLimited(1.0, 20.0, 1000.0), dt)
    tau = inverse_dynamics(robot, params, tr.p, tr.v, tr.a).torque
    return float(np.abs(np.diff(tau, axis=0)).max())


def test_the_torque_step_at_the_joins_vanishes_as_the_sampling_refines_with_clothoids(industrial):
    robot, params = industrial
    coarse, fine = (_largest_torque_step(robot, params, "clothoid", dt) for dt in (1e-4, 1e-5))
    # Continuous torque: the largest change between samples shrinks with the step (about tenfold).
    assert fine < 0.2 * coarse
    arc_coarse, arc_fine = (_largest_torque_step(robot, params, "arc", dt) for dt in (1e-4, 1e-5))
    # Circular arcs: a finite step at the joins, whatever the sampling (at 1 m/s into 10 mm, 100 m/s^2).
    assert arc_fine > 0.8 * arc_coarse and arc_fine > 20 * fine


def test_bad_blends_are_refused_by_name():
    with pytest.raises(InputError, match="blend must be one of arc, clothoid"):
        pick_and_place(corner_radius=0.01, blend="spline")
    with pytest.raises(InputError, match="strictly between 0 and 180"):
        corner_blend((0, 0, 0), (1, 0, 0), (1, 0, 0), 0.01)
    with pytest.raises(InputError, match="tangent length must be positive"):
        corner_blend((0, 0, 0), (1, 0, 0), (0, 1, 0), 0.0)
    with pytest.raises(InputError, match="scale must be a positive length"):
        Clothoid((0, 0, 0), (1, 0, 0), (0, 1, 0), -1.0, 0.01)
    with pytest.raises(InputError, match="side must not be parallel"):
        Clothoid((0, 0, 0), (1, 0, 0), (2, 0, 0), 1.0, 0.01)


def _zigzag(dwell=None):
    from clavel.motion.paths import polyline
    return polyline([[0.0, 0.0, -0.8], [0.1, 0.0, -0.8], [0.1, 0.1, -0.75], [0.0, 0.1, -0.8], [0.012, 0.1, -0.8]],
                    speeds=[1.0, 0.5, None, 0.8], dwell=dwell)


@pytest.mark.parametrize("blend", ["clothoid", "arc"])
def test_blend_corners_rounds_every_corner_between_lines(blend):
    from clavel.motion.paths import blend_corners

    path = _zigzag()
    out = blend_corners(path, 0.02, blend)
    assert len(path.pieces()) == 4 and len(out.pieces()) == 1          # no stop left
    assert out.pieces()[0][2] == 0.5                                   # the lines' caps still hold
    assert np.abs(out.start - path.start).max() == 0 and np.abs(out.end - path.end).max() < 1e-15
    br, left, right = _joins(out)
    assert np.abs(left[0] - right[0]).max() < 1e-12 and np.abs(left[1] - right[1]).max() < 1e-9
    jump = np.linalg.norm(left[2] - right[2], axis=1)
    if blend == "clothoid":
        assert jump.max() < 1e-6
    else:
        assert jump.max() > 1.0
    # The blended path stays near the polyline: within the arc's distance r (1 / cos(delta/2) - 1)
    # of the corner, at most r here, and it is shorter.
    s = np.linspace(0, out.length, 4001)
    p = out.evaluate(s)[0]
    pts = np.array([seg.p0 for seg in path.segments] + [path.end])
    dist = np.min([_segment_distance(p, a, b) for a, b in zip(pts[:-1], pts[1:])], axis=0)
    assert dist.max() < 0.02 and out.length < path.length


def _segment_distance(p, a, b):
    u = b - a
    t = np.clip(((p - a) @ u) / (u @ u), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * u), axis=1)


def test_blend_corners_keeps_dwells_and_shrinks_on_short_lines():
    from clavel.motion.paths import blend_corners

    out = blend_corners(_zigzag(dwell=[0, 0, 0.5, 0, 0]), 0.05)
    assert len(out.pieces()) == 2                                      # the stop at the dwell stays
    assert sorted(out.dwell.tolist())[-1] == 0.5 and np.count_nonzero(out.dwell) == 1
    # The last line is 12 mm: its corner's blend takes at most 6 mm of it.
    assert np.abs(out.end - _zigzag().end).max() < 1e-15
    last = out.segments[-1]
    assert last.length >= 0.006 - 1e-12
    with pytest.raises(InputError, match="blend radius must be a positive"):
        blend_corners(_zigzag(), 0.0)
