"""Motor sizing: the cycle figures against the samples, the worst-case maps against random
motions through each node (the closed forms must bound them and be nearly reached), and the
report section."""

from __future__ import annotations

import numpy as np
import pytest

from clavel.motion import inverse_dynamics, pick_and_place, timed, JerkLimited
from clavel.motion.report import default_cycle_centre, motion_section
from clavel.motion.sizing import cycle_sizing, workspace_sizing


def test_cycle_sizing_matches_the_samples(industrial):
    robot, params = industrial
    tr = timed(pick_and_place(default_cycle_centre(robot), dwell=0.1), JerkLimited(2.0, 30.0, 1500.0), 5e-4)
    s = cycle_sizing(robot, params, tr)
    tau = s.motion.torque
    assert np.allclose(s.peak_torque, np.abs(tau).max(0))
    # RMS over the cycle, dwell included (the motor holds the weight meanwhile).
    steps = np.diff(tr.t)[:, None]
    assert np.allclose(s.rms_torque, np.sqrt(((tau[:-1] ** 2 + tau[1:] ** 2) / 2 * steps).sum(0) / tr.duration),
                       rtol=1e-12)
    assert np.allclose(s.motor_peak_torque * params.gear_ratio, s.peak_torque)
    assert np.allclose(s.motor_peak_rpm, s.peak_speed * params.gear_ratio * 60 / (2 * np.pi))
    assert np.all(s.rms_torque < s.peak_torque) and s.cycle_time == pytest.approx(tr.duration)
    # Symmetric about the xz plane: legs 2 and 3 mirror each other on a cycle along x.
    assert s.peak_torque[1] == pytest.approx(s.peak_torque[2], rel=1e-9)


def test_worst_case_maps_bound_random_motions_and_are_reached(industrial):
    robot, params = industrial
    rng = np.random.default_rng(7)
    nodes = np.array([[0.0, 0.0, -0.8], [0.2, -0.1, -0.9], [-0.15, 0.2, -0.7]])
    V, A = 2.0, 30.0
    ws = workspace_sizing(robot, params, nodes, speed=V, acceleration=A, condition_max=None)
    assert ws.usable.all()
    n = 20000
    for k, p in enumerate(nodes):
        v = rng.normal(size=(n, 3))
        v *= (V * rng.uniform(0.0, 1.0, (n, 1)) ** 0.1) / np.linalg.norm(v, axis=1, keepdims=True)
        a = rng.normal(size=(n, 3))
        a *= A / np.linalg.norm(a, axis=1, keepdims=True)
        d = inverse_dynamics(robot, params, np.broadcast_to(p, (n, 3)), v, a)
        sampled = np.abs(d.torque).max()
        assert sampled <= ws.worst_torque[k] * (1 + 1e-9)
        assert sampled >= 0.95 * ws.worst_torque[k]
        # Joint speed per unit Cartesian speed: no direction exceeds it, some nearly reach it.
        m = np.abs(robot.joint_rates(np.broadcast_to(p, (n, 3)), v / np.linalg.norm(v, axis=1, keepdims=True)))
        assert m.max() <= ws.speed_gain[k] * (1 + 1e-12) and m.max() >= 0.99 * ws.speed_gain[k]
        # Torque per newton of payload weight: the statics of the core.
        tau_w = robot.joint_torques(p, -params.gravity / np.linalg.norm(params.gravity))
        assert np.abs(tau_w).max() == pytest.approx(ws.payload_gain[k], rel=1e-12)


def test_unusable_nodes_are_nan(industrial):
    robot, params = industrial
    ws = workspace_sizing(robot, params, np.array([[0, 0, -0.8], [3.0, 0, 0]]), speed=1.0, acceleration=1.0)
    assert ws.usable.tolist() == [True, False] and np.isnan(ws.worst_torque[1])
    value, where = ws.worst("speed_gain")
    assert np.allclose(where, [0, 0, -0.8])


def test_report_section_has_the_table_and_figures(industrial):
    robot, params = industrial
    html, figures = motion_section(robot, params, grid=25)
    assert html.startswith('<section id="motion-and-motor-sizing">') and html.count("<img") == 4
    assert "motor peak torque" in html and set(figures) == {"motion-cycle", "motion-speed-gain",
                                                            "motion-payload-gain", "motion-worst-torque"}
    assert all(png.startswith(b"\x89PNG") and len(png) > 5000 for png in figures.values())


def _map_area(png: bytes) -> np.ndarray:
    """The RGB pixels of a sizing map's plot, left of its colour bar (the band of columns that
    are coloured over most of the image's height), the bar's gap left out."""
    import io

    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(png), format="png")
    rgb = img[..., :3]
    coloured = rgb.max(-1) - rgb.min(-1) > 0.15
    bar = np.flatnonzero(coloured.mean(axis=0) > 0.8)
    assert bar.size >= 5, "no colour bar found"
    return rgb[:, : bar.min() - 5]


def test_report_sizing_maps_show_the_usable_region(industrial):
    # The section's three maps are the slice y = 0 of workspace_sizing on its grid x grid nodes:
    # their data are finite exactly where the slice is usable (which the analysis decides), and
    # each image shows them: the plot left of the colour bar has coloured cells in many shades,
    # in proportion to the usable share of the slice (a blank or one-colour map fails).
    robot, params = industrial
    grid = 25
    _, figures = motion_section(robot, params, grid=grid)
    reach = robot.reach
    X, Z = np.meshgrid(np.linspace(-reach, reach, grid), np.linspace(-reach, 0.0, grid))
    pts = np.stack([X, np.zeros_like(X), Z], -1)
    ws = workspace_sizing(robot, params, pts, speed=2.0, acceleration=30.0, condition_max=5.0)
    an = robot.analyse(pts.reshape(-1, 3))
    usable = ((an.status == 0) & (an.condition <= 5.0)).reshape(X.shape)
    assert np.array_equal(ws.usable, usable) and usable.mean() > 0.05
    for key, values in (("motion-speed-gain", ws.speed_gain), ("motion-payload-gain", ws.payload_gain),
                        ("motion-worst-torque", ws.worst_torque)):
        assert np.array_equal(np.isfinite(values), usable), key
        assert (values[usable] > 0).all() and np.ptp(np.log(values[usable])) > 0.1, key
        area = _map_area(figures[key])
        coloured = area.max(-1) - area.min(-1) > 0.15
        shades = np.unique(np.round(area[coloured] * 255).astype(int), axis=0)
        assert coloured.mean() > 0.3 * usable.mean(), (key, coloured.mean(), usable.mean())
        assert len(shades) >= 20 and area[coloured].std(axis=0).max() > 0.05, (key, len(shades))
