"""clavel.analysis: workspace volumes, slices and their boundaries, singular loci, the firmware
limits (inscribed cylinder and box), the paper's named postures and its claims table.

Every check is made against something computed another way: Monte-Carlo sampling with
``robot.ik`` statuses, the independent numpy model of ``reference`` (forearm directions, passive
angles, the direct kinematics), closed forms derived by hand (docs/ANALYSIS.md), or dense
sampling of the solids' surfaces and interiors.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import clavel
import reference as ref
from clavel import analysis as A

TOL = clavel.DEFAULT_TOLERANCE


def reachable(robot, p):
    """robot.ik's verdict at positions (..., 3)."""
    p = np.asarray(p, float)
    _, st = robot.ik(p.reshape(-1, 3), return_status=True)
    return (st == 0).reshape(p.shape[:-1])


@pytest.fixture(scope="module")
def robot():
    return clavel.default_robot()


@pytest.fixture(scope="module")
def r_equals_R():
    return clavel.Delta(base_radius=0.1, platform_radius=0.1, upper_arm=0.3, forearm=0.8)


@pytest.fixture(scope="module")
def fig5_robot():
    # |b - (R - r)| = 0.15 <= a = 0.5: the posture of Fig. 5 is reachable.
    return clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.5, forearm=0.3)


# --------------------------------------------------------------------------------------------
# workspace volume
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def volumes(robot):
    return {c: A.workspace(robot, cells=c) for c in (24, 48, 96)}


def test_volume_converges_as_the_grid_is_refined(volumes):
    v = {c: w.volume for c, w in volumes.items()}
    se = {c: w.volume_error for c, w in volumes.items()}
    # The standard error shrinks with the cell size (faster than linearly).
    assert se[24] > 1.5 * se[48] > 1.5 * 1.5 * se[96] > 0
    # The differences to the finest grid shrink, and each is within its error bars.
    assert abs(v[48] - v[96]) < abs(v[24] - v[96])
    for c in (24, 48):
        assert abs(v[c] - v[96]) <= 3 * math.hypot(se[c], se[96])
    assert volumes[96].volume_error / volumes[96].volume < 5e-4
    w = volumes[96]
    assert w.usable_volume <= w.volume and len(w.volumes) == 16
    assert w.summary.cell_volume == pytest.approx(w.cell_size ** 3, rel=1e-12)


def test_volume_matches_monte_carlo(robot, volumes):
    w = volumes[96]
    lo, hi = w.box_lo, w.box_hi
    rng = np.random.default_rng(2024)
    n = 2_000_000
    inside = reachable(robot, rng.uniform(lo, hi, size=(n, 3)))
    f = inside.mean()
    box = float(np.prod(hi - lo))
    v_mc, se_mc = f * box, box * math.sqrt(f * (1 - f) / n)
    assert abs(w.volume - v_mc) <= 3 * math.hypot(se_mc, w.volume_error)


def test_bounding_box_contains_the_workspace(robot):
    lo, hi = A.bounding_box(robot, "below")
    # Direct kinematics of random actuated angles gives reachable points; those below the base
    # are all in the box, and the box is not much larger than their extent.
    th = np.random.default_rng(5).uniform(-math.pi, math.pi, size=(200_000, 3))
    pts = []
    for assembly in ("below", "above"):
        p, st = robot.fk(th, assembly, return_status=True)
        pts.append(p[(st == 0) & (p[:, 2] <= 0)])
    p = np.concatenate(pts)
    assert np.all(p >= lo) and np.all(p <= hi)
    assert np.all(hi - lo < (p.max(0) - p.min(0)) + 0.15)
    # The reachable set is symmetric about the base plane; the boxes of the sides mirror.
    lo_a, hi_a = A.bounding_box(robot, "above")
    assert lo_a[2] == 0.0 and hi[2] == 0.0 and hi_a[2] == pytest.approx(-lo[2])


def test_volume_side_and_branch(robot):
    below = A.workspace(robot, cells=48)
    both = A.workspace(robot, cells=48, side="both")
    knee_in = A.workspace(robot, cells=48, branch="in")
    # z -> -z symmetry of the reachable set; reachability does not depend on the branch.
    assert abs(both.volume - 2 * below.volume) <= 3 * math.hypot(both.volume_error, 2 * below.volume_error)
    assert knee_in.volume == below.volume
    # The usable volume does depend on it, and shrinks with the condition bound.
    tight = A.workspace(robot, cells=48, condition_max=5.0)
    assert 0 < tight.usable_volume < below.usable_volume <= below.volume


def test_boundary_scan(robot):
    w = A.workspace(robot, cells=32, shifts=2, scan=True)
    assert w.boundary_cells > 0 and w.volume_bound > 0
    # The extent is the reachable set's to about a cell: the extended posture is the lowest point.
    z_ext = -math.sqrt(1.1 ** 2 - 0.15 ** 2)
    assert abs(w.extent_lo[2] - z_ext) <= w.cell_size
    assert w.extent_hi[2] <= 0.0


# --------------------------------------------------------------------------------------------
# slices and boundaries
# --------------------------------------------------------------------------------------------
def test_slices_are_the_per_pose_analysis(robot):
    sl = A.horizontal_slice(robot, -0.8, n=(41, 31))
    assert sl.points.shape == (31, 41, 3) and np.all(sl.points[..., 2] == -0.8)
    assert np.array_equal(sl.reachable, reachable(robot, sl.points))
    ok = sl.reachable
    s = robot.singularity(sl.points[ok])
    assert np.allclose(sl.det_direct[ok], s.det_direct, rtol=0, atol=1e-13)
    assert np.array_equal(sl.kind[ok], s.kind)
    assert np.all(np.isnan(sl.det_direct[~ok]))
    vs = A.vertical_slice(robot, math.pi / 3, n=(21, 11), offset=0.05)
    e = np.array([math.cos(math.pi / 3), math.sin(math.pi / 3), 0.0])
    n = np.array([-math.sin(math.pi / 3), math.cos(math.pi / 3), 0.0])
    assert np.allclose(vs.points @ n, 0.05)
    assert np.allclose(vs.points @ e, vs.u[None, :])
    assert np.allclose(vs.points[..., 2], vs.v[:, None])
    assert np.allclose(vs.uv_of(vs.points)[..., 0], vs.u[None, :])


def test_slice_boundary_is_located_to_the_stated_accuracy(robot):
    sl = A.vertical_slice(robot, 0.0, n=61)
    bd = A.slice_boundary(robot, sl, accuracy=1e-9)
    assert len(bd.points) > 50
    assert reachable(robot, bd.points).all() and not reachable(robot, bd.outside).any()
    assert np.linalg.norm(bd.outside - bd.points, axis=-1).max() <= 1e-9
    # Each point lies on its grid edge, between the reachable and the unreachable node.
    flat = sl.points.reshape(-1, 3)
    a, b = flat[bd.edges[:, 0]], flat[bd.edges[:, 1]]
    t = np.einsum("ij,ij->i", bd.points - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)
    assert np.all((t >= 0) & (t <= 1))
    assert np.allclose(a + t[:, None] * (b - a), bd.points, atol=1e-12)
    # The failing constraint outside matches the independent model's.
    leg, reason, _ = ref.ik_failure(robot, bd.outside)
    assert np.mean((leg == bd.leg) & (reason == bd.reason)) > 0.99
    assert set(np.unique(bd.reason)) <= {1, 2, 3}


# --------------------------------------------------------------------------------------------
# singular loci
# --------------------------------------------------------------------------------------------
def test_type2_points_have_small_det_and_lie_on_sign_changes(robot):
    sl = A.vertical_slice(robot, 0.0, n=101)
    loc = A.direct_locus(robot, sl, xtol=1e-12)
    assert loc.kind == "direct" and len(loc.points) > 20 and loc.rejected == 0
    theta = robot.ik(loc.points)
    det = np.linalg.det(ref.forearm_dirs(robot, theta, loc.points))  # independent model
    assert np.abs(det).max() < 1e-9 < TOL
    assert np.allclose(det, loc.value, atol=1e-12)
    assert np.all(np.isin(robot.singularity(loc.points).kind, ("direct", "combined")))
    # The final brackets are at most xtol long, with det J_p of opposite signs at their ends ...
    lo, hi = loc.bracket[:, 0], loc.bracket[:, 1]
    assert np.linalg.norm(hi - lo, axis=-1).max() <= 1e-12
    d_lo = np.linalg.det(ref.forearm_dirs(robot, robot.ik(lo), lo))
    d_hi = np.linalg.det(ref.forearm_dirs(robot, robot.ik(hi), hi))
    assert np.all(np.sign(d_lo) * np.sign(d_hi) <= 0)
    # ... on a grid edge whose two nodes have det J_p of opposite signs.
    du, dv = sl.step
    iu = (loc.uv[:, 0] - sl.u[0]) / du
    iv = (loc.uv[:, 1] - sl.v[0]) / dv
    on_u = np.abs(iu - np.round(iu)) < 1e-6  # on a line u = node: the edge runs along v
    on_v = np.abs(iv - np.round(iv)) < 1e-6
    assert np.all(on_u | on_v)
    for k in range(len(loc.points)):
        if on_v[k]:
            j, i = int(round(iv[k])), int(math.floor(iu[k]))
            ends = sl.det_direct[j, i], sl.det_direct[j, i + 1]
        else:
            j, i = int(math.floor(iv[k])), int(round(iu[k]))
            ends = sl.det_direct[j, i], sl.det_direct[j + 1, i]
        assert ends[0] * ends[1] < 0


def test_type1_points_are_on_the_workspace_boundary(robot):
    sl = A.horizontal_slice(robot, -0.7, n=81)
    loc = A.inverse_locus(robot, sl)
    assert loc.kind == "inverse" and len(loc.points) > 50
    assert loc.on_boundary.all() and loc.interior_crossings == 0
    assert reachable(robot, loc.points).all()
    # A small step outward (along the grid edge) is unreachable.
    step = loc.outside - loc.points
    step /= np.linalg.norm(step, axis=-1, keepdims=True)
    assert not reachable(robot, loc.points + 1e-9 * step).any()
    # det J_theta vanishes there: the leg measure of the independent model is ~0, and every
    # point classifies as type 1.
    theta = robot.ik(loc.points)
    t2, t3 = ref.passive_angles(robot, theta, loc.points)
    assert np.abs(np.sin(t2) * np.sin(t3)).min(-1).max() < TOL
    assert np.all(np.isin(loc.point_kind, ("inverse", "combined")))
    # Inside, det J_theta keeps one sign (knee out: sin theta2 < 0 on every leg).
    assert np.all(sl.det_inverse[sl.reachable] < 0)


def test_joint_space_locus_is_where_the_assembly_modes_merge(robot):
    jm = A.joint_space_map(robot, n=61, theta1_3=-0.3)
    assert jm.theta1.shape == (61, 61, 3) and 0.5 < jm.exists.mean() < 1.0
    p_ref = ref.fk(robot, jm.theta1[jm.exists])
    assert np.abs(jm.p[jm.exists] - p_ref).max() < 1e-9
    jl = A.joint_space_locus(robot, jm)
    assert len(jl.theta1) > 20
    assert np.all(np.linalg.norm(jl.outside - jl.theta1, axis=-1) <= 1e-14)
    _, st = robot.fk(jl.outside, return_status=True)
    assert np.all(st != 0)
    det = np.linalg.det(ref.forearm_dirs(robot, jl.theta1, jl.p))
    assert np.abs(det).max() < 1e-7 and np.all(np.isin(jl.kind, ("direct", "combined")))
    gap = np.linalg.norm(robot.fk(jl.theta1, "below") - robot.fk(jl.theta1, "above"), axis=-1)
    assert gap.max() < 1e-6


# --------------------------------------------------------------------------------------------
# named postures and the complete searches
# --------------------------------------------------------------------------------------------
def test_fully_extended_and_contracted(robot):
    R, r, a, b = 0.2, 0.05, 0.3, 0.8
    ext, con = A.fully_extended(robot), A.fully_contracted(robot)
    for posture, z in ((ext, -math.sqrt((a + b) ** 2 - (R - r) ** 2)), (con, -math.sqrt((a - b) ** 2 - (R - r) ** 2))):
        assert posture.reachable and posture.satisfied and posture.kind == "inverse"
        assert np.allclose(posture.p, [0, 0, z], atol=1e-15)
        t2, t3 = ref.passive_angles(robot, posture.theta1, posture.p)
        assert np.abs(np.sin(t2)).max() < 1e-7  # (17) on every leg
        assert np.allclose(t3, math.pi / 2)
        assert posture.singularity.cond17.all()
        assert ref.loop_residual(robot, posture.theta1, posture.p).max() < 1e-12
    assert np.allclose(np.cos(ref.passive_angles(robot, ext.theta1, ext.p)[0]), 1.0)   # stretched
    assert np.allclose(np.cos(ref.passive_angles(robot, con.theta1, con.p)[0]), -1.0)  # folded
    # Lower and upper ends of the workspace on the z axis.
    assert not reachable(robot, ext.p - [0, 0, 1e-9]) and reachable(robot, ext.p + [0, 0, 1e-6])
    assert not reachable(robot, con.p + [0, 0, 1e-9]) and reachable(robot, con.p - [0, 0, 1e-6])


def test_fig5_out_of_reach_for_the_default_robot(robot):
    fig5 = A.forearms_in_platform_plane(robot)
    assert not fig5.reachable and "relative lengths of a and b" in fig5.note
    # |b - (R - r)| = 0.65 > a = 0.3: no equal-angle pose of (20); but (20) still occurs, with
    # unequal actuated angles (two legs with cos theta1 > 0, one with cos theta1 < 0).
    poses = A.condition20_postures(robot)
    assert len(poses) == 3 and all(q.figure == "-" for q in poses)
    for q in poses:
        assert q.reachable and q.satisfied and q.kind == "direct"
        f = ref.forearm_vectors(robot, q.theta1, q.p)
        assert np.abs(f[:, 2]).max() < 1e-12  # every forearm horizontal
        assert abs(np.linalg.det(ref.forearm_dirs(robot, q.theta1, q.p))) < 1e-12
        # Type 2: the platform lies in the plane of the sphere centres, the assembly modes merge.
        assert abs(ref.fk_height2(robot, q.theta1)) < 1e-12
    # The three are one pose turned by 120 degrees.
    angles = sorted(math.atan2(q.p[1], q.p[0]) % (2 * math.pi) for q in poses)
    assert np.allclose(np.diff(angles), 2 * math.pi / 3, atol=1e-9)


def test_fig5_reachable_geometry(fig5_robot):
    R, r, a, b = 0.2, 0.05, 0.5, 0.3
    q = A.forearms_in_platform_plane(fig5_robot)
    t = -math.acos((b - (R - r)) / a)
    assert q.reachable and q.satisfied and q.kind == "direct" and q.singularity.cond20
    assert np.allclose(q.p, [0.0, 0.0, a * math.sin(t)], atol=1e-15)
    assert np.allclose(q.theta1, t, atol=1e-12)
    t2, t3 = ref.passive_angles(fig5_robot, q.theta1, q.p)
    assert np.abs(np.sin(q.theta1 + t2)).max() < 1e-12  # (20): theta1 + theta2 = pi
    assert np.allclose(np.cos(q.theta1 + t2), -1.0)
    assert abs(np.linalg.det(ref.forearm_dirs(fig5_robot, q.theta1, q.p))) < 1e-12
    # The full search finds it among the eight poses of (20) (2 equal-angle, 6 others).
    poses = A.condition20_postures(fig5_robot)
    assert len(poses) == 8 and sum(p.figure == "Fig. 5" for p in poses) == 2
    assert any(np.allclose(p.p, q.p, atol=1e-12) for p in poses)
    assert all(p.satisfied for p in poses)


def test_condition19_needs_r_equals_R_and_special_legs(robot, r_equals_R):
    assert A.condition19_postures(robot) == []
    assert A.condition19_postures(r_equals_R) == []  # legs at 0/120/240 degrees admit none
    legs = tuple(math.radians(d) for d in (30, 150, 210))
    special = clavel.Delta(base_radius=0.1, platform_radius=0.1, upper_arm=0.5, forearm=0.5, leg_angles=legs)
    poses = A.condition19_postures(special)
    assert poses and all(q.satisfied and q.kind == "combined" for q in poses)
    expect = np.array([0.0, 2 * 0.5 / math.sqrt(3), -math.sqrt(0.25 - 0.25 / 3)])
    assert any(np.allclose(q.p, expect, atol=1e-12) for q in poses)
    shifted = clavel.Delta(base_radius=0.1, platform_radius=0.09, upper_arm=0.5, forearm=0.5, leg_angles=legs)
    assert A.condition19_postures(shifted) == []


def test_condition18_poses(robot):
    p, leg = A.condition18_postures(robot, samples=181)
    assert len(p) > 100 and set(np.unique(leg)) == {0, 1, 2}
    s = robot.singularity(p)
    assert np.all(s.cond18[np.arange(len(p)), leg]) and np.all(np.isin(s.kind, ("inverse", "combined")))


# --------------------------------------------------------------------------------------------
# firmware limits
# --------------------------------------------------------------------------------------------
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


def test_inscribed_cylinder_is_maximal(robot, cylinder):
    c, acc = cylinder, cylinder.accuracy
    # Wider by the accuracy: some point of the side is unreachable.
    zs = np.concatenate([[c.z_min, c.z_max], np.linspace(c.z_min, c.z_max, 60)])
    assert not reachable(robot, np.concatenate([circle(z, c.radius + acc) for z in zs])).all()
    # Taller by the accuracy, at either end: some point of the new end is unreachable. (At the
    # top a small hole opens near each leg's shoulder direction: a fine grid finds it.)
    assert not reachable(robot, disc(c.z_max + acc, c.radius, 1e-3)).all()
    bottom = np.concatenate([disc(c.z_min - acc, c.radius, 1e-3), circle(c.z_min - acc, c.radius)])
    assert not reachable(robot, bottom).all()
    # The cylinder about the axis does not depend on the leg angles (each leg's constraint on it
    # is turned with the leg).
    skew = clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8, leg_angles=(0.3, 2.2, 4.0))
    s = A.inscribed_cylinder(skew)
    assert s.radius == pytest.approx(c.radius, abs=2 * acc)
    assert s.z_max == pytest.approx(c.z_max, abs=2 * acc)


def test_inscribed_box_is_inside_and_maximal(robot, box):
    b, acc = box, box.accuracy
    hx, hy = b.half_widths
    assert b.verified and b.volume == pytest.approx(4 * hx * hy * (b.z_max - b.z_min))
    zs = np.linspace(b.z_min, b.z_max, 120)
    assert reachable(robot, np.concatenate([perimeter(z, hx, hy, 1500) for z in zs])).all()
    for z in (b.z_min, b.z_max):
        assert reachable(robot, rect(z, hx, hy)).all()
    inner = np.concatenate([rect(z, hx, hy, 0.02) for z in np.linspace(b.z_min, b.z_max, 30)])
    assert reachable(robot, inner).all()
    zs = np.concatenate([[b.z_min, b.z_max], np.linspace(b.z_min, b.z_max, 60)])
    for wx, wy in ((hx + acc, hy), (hx, hy + acc)):
        assert not reachable(robot, np.concatenate([perimeter(z, wx, wy) for z in zs])).all()
    assert not reachable(robot, rect(b.z_max + acc, hx, hy, 1e-3)).all()
    assert not reachable(robot, np.concatenate([rect(b.z_min - acc, hx, hy, 1e-3),
                                                perimeter(b.z_min - acc, hx, hy)])).all()
    # The box fits in the cylinder's sections: its corners are at most the cylinder's radius out
    # where their z ranges overlap, and its volume is below the cylinder's.
    assert b.volume < A.inscribed_cylinder(robot).volume


def test_inscribed_with_a_condition_bound(robot, cylinder):
    c = A.inscribed_cylinder(robot, condition_max=10.0, heights=21)
    assert c.verified and 0 < c.radius < cylinder.radius
    zs = np.linspace(c.z_min, c.z_max, 40)
    pts = np.concatenate([circle(z, c.radius, 720) for z in zs] + [disc(z, c.radius, 0.01) for z in zs[::8]])
    an = robot.analyse(pts)
    assert np.all((an.status == 0) & (an.condition <= 10.0))


# --------------------------------------------------------------------------------------------
# the paper's claims
# --------------------------------------------------------------------------------------------
def by_condition(rows):
    return {row.condition: row for row in rows}


@pytest.fixture(scope="module")
def claims(robot):
    return by_condition(A.paper_claims(robot, n=81))


@pytest.fixture(scope="module")
def claims_r_equals_R(r_equals_R):
    return by_condition(A.paper_claims(r_equals_R, n=81))


EXPECTED_DEFAULT = {  # (occurs, holds), derived by hand in docs/ANALYSIS.md
    "(16)": (True, True), "(17)": (True, True), "(18)": (True, True), "(19)": (False, None),
    "(19) needs r = R": (False, True), "(20)": (True, True), "(26)": (False, False), "(27)": (True, False),
    "(28)": (False, None), "intermediate = conventional": (True, False),
    "type 1 on the boundary, type 2 inside": (True, True),
}


def test_claims_default_robot(claims):
    assert set(claims) == set(EXPECTED_DEFAULT)
    for name, (occurs, holds) in EXPECTED_DEFAULT.items():
        assert (claims[name].occurs, claims[name].holds) == (occurs, holds), name
    n = claims["(26)"].numbers
    assert n["c_min_theory_abs_a_minus_b"] == pytest.approx(0.5) and n["c_at_contracted"] == pytest.approx(0.5)
    assert n["c_min_regular_samples"] >= 0.5 - 1e-12 and n["folded_points_flagged"] == 0.0
    n = claims["(20)"].numbers
    assert not n["fig5_reachable"] and n["poses"] == 3 and n["equal_angle_poses"] == 0
    n = claims["intermediate = conventional"].numbers
    assert n["type1_flagged_by_26"] == 0.0 and n["regular_unflagged"] == 1.0
    assert n["type1_poses"] > 100 and n["type2_poses"] > 100
    n = claims["(16)"].numbers
    assert n["outward_step_unreachable"] == 1.0 and n["interior_sign_changes"] == 0
    assert n["min_leg_measure_interior_nodes"] > 0.01
    assert claims["(27)"].numbers["type2_fraction"] == 0.0
    assert claims["(17)"].numbers["extended_p_z"] == pytest.approx(-math.sqrt(1.1 ** 2 - 0.15 ** 2))
    assert "|" in A.format_claims(list(claims.values()))


def test_claims_r_equals_R_robot(claims_r_equals_R):
    c = claims_r_equals_R
    assert (c["(28)"].occurs, c["(28)"].holds) == (True, False)
    n = c["(28)"].numbers
    assert n["max_abs_det_intermediate_direct"] == 0.0 and n["tripod_closed_form_degenerate"]
    assert n["regular_fraction_of_samples"] > 0.9  # the Delta itself is regular (erratum 6)
    assert (c["(19)"].occurs, c["(19)"].holds) == (False, None)
    assert (c["(19) needs r = R"].occurs, c["(19) needs r = R"].holds) == (True, True)
    n = c["intermediate = conventional"].numbers
    assert n["regular_unflagged"] == 0.0 and n["type1_flagged_by_any"] == 1.0  # (28) flags every pose
    assert c["intermediate = conventional"].holds is False
    assert (c["(16)"].holds, c["(17)"].holds) == (True, True)
    # With r = R the extended posture has every forearm vertical: type 3.
    assert "combined" in c["(17)"].note


def test_bad_arguments_are_input_errors_not_hangs_or_tracebacks(robot):
    # accuracy <= 0 made the cylinder's bisection loop forever; these must all be InputErrors.
    calls = [
        lambda: A.inscribed_cylinder(robot, accuracy=0),
        lambda: A.inscribed_box(robot, accuracy=-1e-5, square=True),
        lambda: A.inscribed_cylinder(robot, accuracy=float("nan")),
        lambda: A.inscribed_cylinder(robot, ray_samples=0),
        lambda: A.inscribed_cylinder(robot, heights=1),
        lambda: A.inscribed_cylinder(robot, azimuths=0),
        lambda: A.workspace(robot, seed=-1),
        lambda: A.workspace(robot, cells=2),
        lambda: A.bounding_box(robot, cells=-3),
        lambda: A.horizontal_slice(robot, -0.7, n=2.5),
        lambda: A.horizontal_slice(robot, -0.7, n=(3,)),
        lambda: A.horizontal_slice(robot, -0.7, extent=(1, 2)),
        lambda: A.vertical_slice(robot, extent=((0, 1), (1, 0))),
        lambda: A.joint_space_map(robot, theta1_range=(1,)),
        lambda: A.condition18_postures(robot, samples=-1),
        lambda: A.condition20_postures(robot, samples=2),
        lambda: A.paper_claims(robot, n=1),
    ]
    sl = A.horizontal_slice(robot, -0.7, n=11)
    calls += [lambda: A.slice_boundary(robot, sl, accuracy=float("nan")),
              lambda: A.direct_locus(robot, sl, xtol=0.0),
              lambda: A.inverse_locus(robot, sl, xtol=-1.0)]
    for call in calls:
        with pytest.raises(clavel.InputError):
            call()


def test_claims_and_postures_of_awkward_but_valid_robots():
    # r = R with a = b: the (20) search met a root with the wrist on a shoulder axis (unreachable),
    # which the claims table used to read as a pose.
    rows = A.paper_claims(clavel.Delta(0.1, 0.1, 0.3, 0.3))
    assert len(rows) > 5
    for q in A.condition20_postures(clavel.Delta(0.1, 0.1, 0.3, 0.3)):
        assert q.reachable and q.singularity is not None
    # A workspace a few mm across: the postures that exist are found, the others say why not.
    tiny = clavel.Delta(1.1499, 0.05, 0.3, 0.8)
    postures = A.named_postures(tiny)
    assert postures["fully_extended"].reachable
    assert not postures["fully_contracted"].reachable and postures["fully_contracted"].note
