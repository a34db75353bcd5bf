"""The certified envelope (clavel.analysis.envelope): every promise is checked by routes that do
not use clavel's kernels: the independent interval checker of the certificate
(certificate_check.py, also shown to reject tampered certificates), and the independent numpy
model of tests/reference.py on dense random samples of the envelope, its cylinder and box, and
the moves clip returns.
"""

from __future__ import annotations

import dataclasses
import importlib
import math

import numpy as np
import pytest

import clavel
import reference as ref
from clavel.analysis.envelope import Envelope, envelope, load_certificate

import certificate_check as cc

env_mod = importlib.import_module("clavel.analysis.envelope")

KAPPA = 5.0
MU = env_mod.MEASURE_MIN


def reference_ok(robot, p, kappa=KAPPA, mu=MU):
    return ref.certified_ok(robot, p, kappa, mu)


@pytest.fixture(scope="module")
def default_env(robot):
    return envelope(robot, condition_max=KAPPA, slabs=16, sectors=16, max_level=2)


@pytest.fixture(scope="module")
def long_arm():
    return clavel.preset("long-arm")


@pytest.fixture(scope="module")
def long_env(long_arm):
    return envelope(long_arm, condition_max=KAPPA, slabs=16, sectors=16, max_level=2)


def _samples_in(env, n, rng):
    """n points inside the envelope's table (uniform over its cells' volume)."""
    rin, rout = env.rin, env.rout
    ok = rout > rin
    k, j, q = np.nonzero(ok)
    area = (rout[ok] ** 2 - rin[ok] ** 2) * env.sector_angles[j]
    pick = rng.choice(len(k), size=n, p=area / area.sum())
    r = np.sqrt(rng.uniform(rin[ok][pick] ** 2, rout[ok][pick] ** 2))
    rays = env_mod.sector_rays(env.sectors)
    ang = np.unwrap(np.arctan2(rays[:, 1], rays[:, 0]))
    jj = j[pick]
    phi = rng.uniform(ang[jj], ang[jj + 1])
    z = env.z0 + (k[pick] + rng.random(n)) * env.dz
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def test_every_leaf_is_re_proven_by_the_independent_checker(robot, default_env, long_arm, long_env):
    for rob, env in ((robot, default_env), (long_arm, long_env)):
        assert len(env.certificate) > 1000
        ok = cc.verify_leaves(rob, env)
        assert ok.all(), f"{(~ok).sum()} leaves not re-proven"
        assert cc.verify_coverage(env) == []


def test_the_checker_rejects_a_tampered_certificate(robot, default_env):
    c = default_env.certificate
    # 1. A witness moved: t raised past the box's smallest eigenvalue of J J^T.
    t = c.t.copy()
    t[::50] *= 3.0
    bad = dataclasses.replace(default_env, certificate=dataclasses.replace(c, t=t))
    assert not cc.verify_leaves(robot, bad)[::50].any()
    # 2. A leaf dropped: its column's piece is no longer covered.
    i = int(np.argmax(c.level))
    keep = np.ones(len(c.slab), bool)
    keep[i] = False
    bad = dataclasses.replace(default_env, certificate=c.take(keep))
    assert (int(c.slab[i]), int(c.sector[i])) in {(k, j) for k, j, _ in cc.verify_coverage(bad)}
    # 3. A table radius grown past what its leaves cover.
    k, j, q = np.argwhere(default_env.rout > default_env.rin)[len(c.slab) % 7]
    rout = default_env.rout.copy()
    rout[k, j, q] = default_env.rho_max * 1.01
    bad = dataclasses.replace(default_env, rout=rout)
    assert (k, j, q) in cc.verify_coverage(bad)
    # 4. A leaf moved to another place: the checker proves the box it now names, and fails.
    path = c.path.copy()
    lvl = c.level.copy()
    far = np.arange(0, len(c.slab), max(1, len(c.slab) // 200))
    slab = c.slab.copy()
    slab[far] = np.uint32(0)  # the lowest slab: the workspace's bottom, outside the region
    bad = dataclasses.replace(default_env, certificate=dataclasses.replace(c, slab=slab, path=path, level=lvl))
    assert not cc.verify_leaves(robot, bad)[far].all()


def test_the_mean_value_gradients_are_derivatives(robot):
    # The checker's gradient formulas (step 3 of its docs) against central differences of its
    # own point enclosures: the gradients hold only if they are the derivatives.
    frames = cc._legs(robot)
    for p0 in ([0.05, -0.02, -0.7], [0.2, 0.1, -0.85], [-0.3, 0.2, -0.6]):
        p0 = np.array(p0)
        h = 1e-6
        base = [cc._leg(f, [cc.I(np.array([v])) for v in p0]) for f in frames]
        g_off, g_jt2 = cc.gradients(base)
        for k in range(3):
            dp = np.zeros(3)
            dp[k] = h
            plus = [cc._leg(f, [cc.I(np.array([v])) for v in p0 + dp]) for f in frames]
            minus = [cc._leg(f, [cc.I(np.array([v])) for v in p0 - dp]) for f in frames]
            for q, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
                fd = (cc.dot(plus[i]["u"], plus[j]["u"]).mid - cc.dot(minus[i]["u"], minus[j]["u"]).mid) / (2 * h)
                assert abs(fd[0] - g_off[q][k].mid[0]) < 1e-6
            for i in range(3):
                fd = (plus[i]["jt2"].mid - minus[i]["jt2"].mid) / (2 * h)
                assert abs(fd[0] - g_jt2[i][k].mid[0]) < 1e-7


def test_points_of_the_envelope_keep_the_promise(robot, default_env, long_arm, long_env):
    rng = np.random.default_rng(2026)
    for rob, env in ((robot, default_env), (long_arm, long_env)):
        p = _samples_in(env, 200_000, rng)
        inside = env.contains(p)
        assert inside.mean() > 0.999  # the samples are in the table (up to the query margin)
        assert reference_ok(rob, p[inside]).all()


def test_cylinder_and_box_keep_the_promise_on_a_million_points(robot, default_env, long_arm, long_env):
    rng = np.random.default_rng(11)
    for rob, env in ((robot, default_env), (long_arm, long_env)):
        cyl = env.cylinder()
        box = env.box()
        assert cyl.radius > 0 and box.volume > 0
        n = 500_000
        r = cyl.radius * np.sqrt(rng.random(n))
        phi = rng.uniform(0, 2 * np.pi, n)
        pc = np.stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(cyl.z_min, cyl.z_max, n)], -1)
        hx, hy = box.half_widths
        pb = np.stack([rng.uniform(-hx, hx, n), rng.uniform(-hy, hy, n), rng.uniform(box.z_min, box.z_max, n)], -1)
        for p in (pc, pb):
            assert env.contains(p).all()
            assert reference_ok(rob, p).all()


def test_long_arm_shapes_avoid_its_direct_singularity(long_arm, long_env):
    # (0, 0, -320) mm is a direct (type 2) singularity of the long-arm robot.
    p = np.array([0.0, 0.0, -0.320])
    assert long_arm.singularity(p).kind in ("direct", "combined")
    assert not long_env.contains(p)
    cyl, box = long_env.cylinder(), long_env.box()
    assert not (cyl.z_min <= p[2] <= cyl.z_max)
    assert not (box.z_min <= p[2] <= box.z_max)


def test_contains_shapes_and_bad_input(default_env):
    home = default_env.home
    assert default_env.contains(home) is True
    out = default_env.contains(np.array([home, [0.0, 0.0, 5.0], [np.nan, 0.0, -0.5]]))
    assert out.dtype == bool and out.tolist() == [True, False, False]
    assert default_env.contains(np.zeros((2, 4, 3))).shape == (2, 4)
    with pytest.raises(clavel.InputError):
        default_env.contains([1.0, 2.0])
    with pytest.raises(clavel.InputError):
        envelope(clavel.default_robot(), sectors=10)
    with pytest.raises(clavel.InputError):
        envelope(clavel.default_robot(), condition_max=0.5)


def test_clip_stops_at_the_boundary(default_env):
    rng = np.random.default_rng(5)
    n = 20_000
    p0 = _samples_in(default_env, n, rng)
    p0 = p0[default_env.contains(p0)]
    p1 = p0 + rng.normal(size=p0.shape) * 0.4
    q = default_env.clip(p0, p1)
    assert np.isfinite(q).all()
    assert default_env.contains(q).all()
    whole = np.all(q == p1, axis=1)
    # Every point of [p0, q] is inside (sampled along each move) ...
    for s in np.linspace(0.0, 1.0, 17):
        assert default_env.contains(p0 + s * (q - p0)).all()
    # ... and the move leaves the envelope within 1e-6 m after q, where it was cut (sampled every
    # 1e-8 m: a move may graze a cell's corner and re-enter within that micrometre).
    d = (p1 - p0) / np.linalg.norm(p1 - p0, axis=1, keepdims=True)
    left = np.zeros(int((~whole).sum()), bool)
    for s in np.linspace(1e-8, 1e-6, 100):
        left |= ~default_env.contains(q[~whole] + s * d[~whole])
    assert left.all()
    # A move from outside has no certified point.
    assert np.isnan(default_env.clip([0.0, 0.0, 5.0], default_env.home)).all()
    # Through the axis and along a sector's edge ray.
    h = default_env.home
    for a, b in (([-0.2, 0.0, h[2]], [0.2, 0.0, h[2]]), ([0.0, -0.1, h[2]], [0.0, 0.1, h[2]])):
        got = default_env.clip(a, b)
        assert np.allclose(got, b) == bool(np.all([default_env.contains(np.array(a) + s * (np.array(b) - a))
                                                   for s in np.linspace(0, 1, 401)]))


def test_radius_is_the_largest_disc(default_env):
    z = default_env.z0 + (np.arange(default_env.slabs) + 0.5) * default_env.dz
    r = default_env.radius(z)
    rng = np.random.default_rng(3)
    for zk, rk in zip(z, r):
        if rk <= 0:
            continue
        phi = rng.uniform(0, 2 * np.pi, 2000)
        inner = np.stack([0.999 * rk * np.cos(phi), 0.999 * rk * np.sin(phi), np.full(2000, zk)], -1)
        assert default_env.contains(inner).all()
        ring = np.stack([1.001 * rk * np.cos(phi), 1.001 * rk * np.sin(phi), np.full(2000, zk)], -1)
        assert not default_env.contains(ring).all()
    assert math.isnan(default_env.radius(100.0))


def test_files_round_trip(default_env, tmp_path):
    default_env.write(tmp_path / "env.json")
    d = __import__("json").loads((tmp_path / "env.json").read_text())
    assert d["condition_max"] == KAPPA and d["slabs"] == default_env.slabs
    rout = np.array([[[np.nan if v is None else v for v in cell] for cell in slab] for slab in d["rout"]], dtype=float)
    ok = default_env.rout > default_env.rin
    assert np.array_equal(rout[ok], default_env.rout[ok])
    default_env.write(tmp_path / "env.csv")
    rows = [r for r in (tmp_path / "env.csv").read_text().splitlines() if not r.startswith("#")][1:]
    assert len(rows) == int(ok.sum())
    default_env.save_certificate(tmp_path / "cert.npz")
    back = load_certificate(tmp_path / "cert.npz")
    assert isinstance(back, Envelope)
    assert np.array_equal(back.rin, default_env.rin) and len(back.certificate) == len(default_env.certificate)
    assert cc.verify_coverage(back) == []
