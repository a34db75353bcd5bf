"""The view's geometry and layers: the robot is drawn to scale as built (every drawn rod has its
leg's own length), the workspace boundary surface is closed, faces outward and encloses the
workspace volume, the conditioning slice is coloured by the shared scale and transparent exactly
where the robot cannot reach, and the inscribed shapes' meshes are what they say."""

from __future__ import annotations

import numpy as np
import pytest

import clavel
from clavel import analysis as an
from clavel.view import geometry as geo, layers, style

ROBOT = clavel.default_robot()
BUILT = ROBOT.as_built(upper_arm=[0.3, 0.302, 0.299], forearm=[0.80, 0.801, 0.797], zero_offset=[0.004, -0.002, 0.0],
                       shoulder_offset=[(0.001, -0.002, 0.0015), None, (0.0, 0.0, -0.003)],
                       platform_joint_offset=[None, (0.002, 0.001, -0.001), None],
                       axis_tilt=[(0.02, -0.01), (0.0, 0.015), None])


@pytest.mark.parametrize("robot", [ROBOT, BUILT], ids=["ideal", "as-built"])
def test_the_drawing_is_to_scale_as_built(robot, sample_poses):
    s = sample_poses(robot, 20)
    for theta, p in zip(s.theta1, s.p):
        pts = geo.robot_points(robot, p, theta)
        for i, leg in enumerate(robot.legs):
            np.testing.assert_allclose(np.linalg.norm(pts["B"][i] - pts["A"][i]), leg.upper_arm, rtol=1e-12)
            np.testing.assert_allclose(np.linalg.norm(pts["C"][i] - pts["B"][i]), leg.forearm, rtol=1e-9)
            np.testing.assert_allclose(pts["A"][i], leg.shoulder)
            np.testing.assert_allclose(pts["C"][i] - p, leg.platform_joint)
        for i, seg in enumerate(geo.leg_segments(robot, p, theta)):
            bars = np.linalg.norm(seg["bars"][:2, 1] - seg["bars"][:2, 0], axis=-1)
            np.testing.assert_allclose(bars, robot.legs[i].forearm, rtol=1e-9)  # the parallelogram's sides


def test_tubes_surround_their_segments():
    seg = np.array([[[0.0, 0.0, 0.0], [0.3, 0.1, -0.2]], [[1.0, 1.0, 1.0], [1.0, 1.0, 2.0]]])
    v, f = geo.tubes(seg, 0.01, sides=12)
    assert v.shape == (2 * 2 * 12, 3) and f.shape == (2 * 2 * 12, 3) and f.max() == len(v) - 1
    for k in range(2):
        a, b = seg[k]
        d = (b - a) / np.linalg.norm(b - a)
        ring = v[k * 24:(k + 1) * 24].astype(float) - a
        radial = ring - np.outer(ring @ d, d)
        np.testing.assert_allclose(np.linalg.norm(radial, axis=1), 0.01, rtol=1e-5)


def _closed_volume(s: layers.Surface) -> tuple[float, np.ndarray]:
    v, f = s.vertices.astype(float), s.faces.astype(np.int64)
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    volume = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6
    return volume, counts


@pytest.mark.parametrize("name", ["default", "desktop", "long-arm"])
def test_the_workspace_surface_is_closed_and_encloses_the_workspace_volume(name):
    robot = clavel.preset(name)
    s = layers.workspace_surface(robot, cells=48)
    volume, counts = _closed_volume(s)
    # Closed: every edge is shared by an even number of faces (surface nets makes a few
    # non-manifold edges, shared by four, where the boundary pinches within a cell).
    assert (counts % 2 == 0).all() and (counts == 2).mean() > 0.999
    # Outward and enclosing the workspace: the divergence theorem's volume is the measured one.
    w = an.workspace(robot, cells=64)
    assert volume > 0 and abs(volume - w.volume) / w.volume < 0.02, (volume, w.volume)
    # Within the bounding box, and every vertex within a cell of the boundary (a reachable point
    # and an unreachable one within a cell of it).
    lo, hi = an.bounding_box(robot)
    assert (s.vertices >= lo - s.cell).all() and (s.vertices <= hi + s.cell).all()
    v = s.vertices[:: max(1, len(s.vertices) // 300)].astype(float)
    offsets = s.cell * np.array([[sx, sy, sz] for sx in (-1, 0, 1) for sy in (-1, 0, 1) for sz in (-1, 0, 1)])
    q = v[:, None, :] + offsets[None]
    _, st = robot.ik(q.reshape(-1, 3), return_status=True)
    inside = (st == 0).reshape(q.shape[:2]) & (q[..., 2] <= 0)
    assert inside.any(axis=1).all() and (~inside).any(axis=1).all()


def test_the_slice_layer_uses_the_shared_colours_and_is_clear_where_unreachable():
    z = -0.6
    layer = layers.slice_layer(ROBOT, z, n=61)
    sl = layer.slice
    img = layer.image[::-1]  # row 0 is the largest y in the image
    assert img.shape == (61, 61, 4) and img.dtype == np.uint8
    np.testing.assert_array_equal(img[..., 3] == 0, ~sl.reachable)
    want = style.condition_rgba(np.where(sl.reachable, sl.condition, np.nan), alpha=0.9)
    np.testing.assert_array_equal(img, want)
    np.testing.assert_array_equal(layer.type1, an.inverse_locus(ROBOT, sl).points)
    np.testing.assert_array_equal(layer.type2, an.direct_locus(ROBOT, sl).points)
    assert layer.centre[2] == z and layer.size[0] > 0


def test_the_shared_scale():
    f = style.condition_fraction(np.array([1.0, 10.0, 100.0, 1e4, np.inf, np.nan, 0.5]))
    np.testing.assert_allclose(f[:5], [0.0, 0.5, 1.0, 1.0, 1.0])
    assert np.isnan(f[5]) and f[6] == 0.0
    rgba = style.condition_rgba(np.array([1.0, 100.0, np.nan]))
    assert rgba[2, 3] == 0 and (rgba[:2, 3] == 255).all() and not np.array_equal(rgba[0], rgba[1])
    assert style.rgb(style.LEG_COLOURS[1]) == (255, 127, 14)


def test_inscribed_shapes_meshes():
    v, f = layers.cylinder_mesh(0.3, -0.8, -0.5, sides=48)
    r = np.hypot(v[:, 0], v[:, 1])
    assert np.isclose(r[:96], 0.3).all() and np.isclose(np.unique(np.round(v[:, 2].astype(float), 6)), [-0.8, -0.5]).all()
    e = layers.box_edges((0.2, 0.1), -0.8, -0.5)
    assert e.shape == (12, 2, 3) and np.isclose(np.abs(e[..., 0]), 0.2).all() and np.isclose(np.abs(e[..., 1]), 0.1).all()
    bv, bf = layers.box_mesh((0.2, 0.1), -0.8, -0.5)
    vol = np.einsum("ij,ij->i", bv[bf[:, 0]].astype(float), np.cross(bv[bf[:, 1]], bv[bf[:, 2]])).sum() / 6
    assert np.isclose(vol, 0.4 * 0.2 * 0.3)


@pytest.mark.parametrize("name", ["default", "desktop"])
def test_the_rim_is_closed_flat_and_on_the_boundary(name):
    # The edge of the flat face in the base plane: in the plane, every rim vertex met by two rim
    # segments (closed loops), and on the boundary of the section just below the plane
    # within a cell (a reachable point and an unreachable one within a cell of each vertex).
    robot = clavel.preset(name)
    s = layers.workspace_surface(robot, cells=40)
    rim = s.rim.astype(float)
    assert len(rim) > 20 and np.all(rim[..., 2] == 0.0)
    ends, counts = np.unique(rim.reshape(-1, 3), axis=0, return_counts=True)
    # Closed loops: every vertex meets an even number of rim segments (two, or four where two
    # loops touch at a pinch of the boundary).
    assert (counts % 2 == 0).all() and (counts == 2).mean() > 0.97, counts
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    ring = s.cell * np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], -1)
    q = ends[:, None, :] + ring[None] + np.array([0.0, 0.0, -1e-4])
    _, st = robot.ik(q.reshape(-1, 3), return_status=True)
    inside = (st == 0).reshape(q.shape[:2])
    assert inside.any(axis=1).mean() > 0.98 and (~inside).any(axis=1).mean() > 0.98
    # The faces that meet the rim are the surface's own: the mesh stays closed.
    volume, counts = _closed_volume(s)
    assert (counts % 2 == 0).all()


def test_the_grid_step_is_a_round_number_near_a_tenth_of_the_span():
    from clavel.view.scene import grid_step

    for span, step in ((1.6, 0.2), (0.9, 0.1), (0.35, 0.05), (0.16, 0.02), (12.0, 1.0)):
        assert grid_step(span) == pytest.approx(step), span
    assert grid_step(float("nan")) == 0.1 and grid_step(0.0) == 0.1
