"""clavel.analysis.inscribed: the inscribed cylinder and box are inside (certified), by dense
sampling of the solids' surfaces and interiors with ``robot.ik`` statuses, and near the largest
reachable ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

import clavel
from analysis_checks import reachable
from clavel import analysis as A


def disc(z, radius, step=2e-3):
    """A polar grid covering the disc of ``radius`` at height z, spacing about ``step``."""
    pts = [np.array([[0.0, 0.0, z]])]
    for rr in np.arange(step, radius + step / 2, step):
        rr = min(rr, radius)
        th = np.linspace(0, 2 * math.pi, max(8, int(2 * math.pi * rr / step)), endpoint=False)
        pts.append(np.stack([rr * np.cos(th), rr * np.sin(th), np.full_like(th, z)], -1))
    return np.concatenate(pts)


def rect(z, hx, hy, step=2e-3):
    x = np.linspace(-hx, hx, int(2 * hx / step) + 1)
    y = np.linspace(-hy, hy, int(2 * hy / step) + 1)
    gx, gy = np.meshgrid(x, y)
    return np.stack([gx, gy, np.full_like(gx, z)], -1).reshape(-1, 3)


def circle(z, radius, n=20000):
    th = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.stack([radius * np.cos(th), radius * np.sin(th), np.full_like(th, z)], -1)


def perimeter(z, hx, hy, n=5000):
    s = np.linspace(-1, 1, n)
    edges = [np.stack([np.full_like(s, hx), s * hy], -1), np.stack([np.full_like(s, -hx), s * hy], -1),
             np.stack([s * hx, np.full_like(s, hy)], -1), np.stack([s * hx, np.full_like(s, -hy)], -1)]
    xy = np.concatenate(edges)
    return np.concatenate([xy, np.full((len(xy), 1), z)], -1)


@pytest.fixture(scope="module")
def cylinder(robot):
    return A.inscribed_cylinder(robot)


@pytest.fixture(scope="module")
def box(robot):
    return A.inscribed_box(robot)


def test_inscribed_cylinder_is_inside(robot, cylinder):
    c = cylinder
    assert c.verified and c.volume == pytest.approx(math.pi * c.radius ** 2 * (c.z_max - c.z_min))
    zs = np.linspace(c.z_min, c.z_max, 150)
    side = np.concatenate([circle(z, c.radius, 4000) for z in zs])
    assert reachable(robot, side).all()
    for z in (c.z_min, c.z_max, 0.5 * (c.z_min + c.z_max)):
        assert reachable(robot, disc(z, c.radius)).all()
    inner = np.concatenate([disc(z, c.radius, 0.02) for z in np.linspace(c.z_min, c.z_max, 40)])
    assert reachable(robot, inner).all()
    # Certified: within the envelope it was cut from, which holds no singular pose.
    assert c.envelope is not None and c.envelope.contains(side).all()
    an = robot.analyse(side)
    assert an.measure.min() >= clavel.MEASURE_MIN


def test_inscribed_cylinder_is_near_the_reachable_one(robot, cylinder):
    # The largest reachable disc at the cylinder's mid-height is at most a few slabs' worth larger:
    # wider by 10 % some point of the side is unreachable or near a singularity.
    c = cylinder
    zs = np.linspace(c.z_min, c.z_max, 40)
    wide = np.concatenate([circle(z, 1.1 * c.radius, 2000) for z in zs])
    an = robot.analyse(wide)
    assert not np.all((an.status == 0) & (an.measure >= clavel.MEASURE_MIN))
    # The cylinder about the axis hardly depends on the leg angles (each leg's constraint on it is
    # turned with the leg; the sectors are not): within a slab.
    skew = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8, leg_angles=(0.3, 2.2, 4.0))
    s = A.inscribed_cylinder(skew)
    assert s.radius == pytest.approx(c.radius, abs=2 * c.accuracy)


def test_inscribed_box_is_inside(robot, box):
    b = box
    hx, hy = b.half_widths
    assert b.verified and b.volume == pytest.approx(4 * hx * hy * (b.z_max - b.z_min))
    zs = np.linspace(b.z_min, b.z_max, 120)
    assert reachable(robot, np.concatenate([perimeter(z, hx, hy, 1500) for z in zs])).all()
    for z in (b.z_min, b.z_max):
        assert reachable(robot, rect(z, hx, hy)).all()
    inner = np.concatenate([rect(z, hx, hy, 0.02) for z in np.linspace(b.z_min, b.z_max, 30)])
    assert reachable(robot, inner).all()
    assert b.envelope is not None and b.envelope.contains(inner).all()
    # The box's sections fit in the envelope's discs' bounds: its volume is below the cylinder's
    # circumscribed one.
    assert b.volume < 2 * A.inscribed_cylinder(robot).volume


def test_inscribed_with_a_condition_bound(robot, cylinder):
    c = A.inscribed_cylinder(robot, condition_max=10.0)
    assert c.verified and 0 < c.radius
    assert c.volume <= cylinder.volume * (1 + 1e-12) or c.z_max - c.z_min < cylinder.z_max - cylinder.z_min
    zs = np.linspace(c.z_min, c.z_max, 40)
    pts = np.concatenate([circle(z, c.radius, 720) for z in zs] + [disc(z, c.radius, 0.01) for z in zs[::8]])
    an = robot.analyse(pts)
    assert np.all((an.status == 0) & (an.condition <= 10.0) & (an.measure >= clavel.MEASURE_MIN))
