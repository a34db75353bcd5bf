"""The live view without a browser: what its controls do (move_to, set_angles, the presets) gives
the library's readouts, draws the robot where the library puts it, keeps the last pose for an
unreachable target and marks it, keeps the controls in step, switches layers; ``clavel view``
serves it and says where."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import clavel
from clavel import cli
from clavel.view import Viewer, geometry as geo
from clavel.view.readout import fk_readout, ik_readout


@pytest.fixture(scope="module")
def viewer():
    # The inscribed cylinder and box are computed in the background while the tests run.
    v = Viewer(clavel.preset("default"), "default", port=0)
    yield v
    v.stop()


def _drawn_at(v: Viewer, p, theta1) -> None:
    pts = geo.robot_points(v.robot, p, theta1)
    np.testing.assert_allclose(v.drawing.platform.position, p, atol=1e-12)
    for i in range(3):
        np.testing.assert_allclose(v.drawing.elbows[i].position, pts["B"][i], atol=1e-12)
        verts, _ = v.drawing._leg_mesh(i, p, theta1)
        np.testing.assert_array_equal(v.drawing.legs[i].vertices, verts)


def test_it_starts_at_the_home_pose(viewer):
    home = clavel.view.home_pose(viewer.robot)
    assert viewer.readout.reachable and np.array_equal(viewer.readout.p, home)
    _drawn_at(viewer, home, viewer.robot.ik(home))
    assert viewer.url.startswith("http://127.0.0.1:") and viewer.port > 0


def test_moving_the_platform_solves_it_on_the_chosen_knees(viewer):
    p = np.array([0.1, -0.05, -0.72])
    r = viewer.move_to(p, knees=("out", "in", "out"))
    want = ik_readout(viewer.robot, p, ("out", "in", "out"))
    np.testing.assert_array_equal(r.theta1, want.theta1)
    assert r.knees == ("out", "in", "out") and r.condition == want.condition
    _drawn_at(viewer, p, want.theta1)
    # The other controls follow: the target fields, the motor sliders (0.1 deg steps), the handle.
    assert [h.value for h in viewer.target] == [round(x, 3) for x in p * 1e3]
    assert [h.value for h in viewer.motors] == [round(math.degrees(t), 1) for t in want.theta1]
    np.testing.assert_allclose(viewer.handle.position, p)
    assert 'id="clavel-readout"' in viewer.readout_html.content


def test_the_panel_does_not_call_the_all_legs_stretched_pose_regular(viewer):
    # 0.02 mm from every leg stretched: cond(J) = 9.97, below the panel's bound of 10, but the
    # singularity measure is 0.015 (docs/CONVENTIONS.md, "The singularity measure").
    r = viewer.move_to([0.0, 0.0, -1.0897], knees="out")
    assert r.reachable and r.kind == "none" and r.condition < float(viewer.near.value)
    html = viewer.readout_html.content
    assert "reachable, regular" not in html and "near a singularity: singularity measure 0.015" in html
    viewer.move_to(clavel.view.home_pose(viewer.robot))
    assert "reachable, regular" in viewer.readout_html.content


def test_setting_the_motors_solves_the_direct_kinematics(viewer):
    theta = np.radians([5.0, -30.0, -12.5])
    r = viewer.set_angles(theta, assembly="below")
    want = fk_readout(viewer.robot, theta, "below")
    np.testing.assert_array_equal(r.p, want.p)
    assert r.mode == "fk" and [h.value for h in viewer.knees] == list(want.knees)
    _drawn_at(viewer, want.p, theta)


def test_an_unreachable_target_keeps_the_last_pose_and_is_marked(viewer):
    good = viewer.move_to([0.0, 0.0, -0.7])
    bad = viewer.move_to([2.0, 0.0, -0.5])
    assert not bad.reachable and bad.message == "leg 1: out of reach in the x_1 z_1 plane (too far)"
    _drawn_at(viewer, good.p, good.theta1)
    assert viewer.drawing.target.visible and np.allclose(viewer.drawing.target.position, [2.0, 0.0, -0.5])
    assert "unreachable: leg 1" in viewer.readout_html.content
    viewer.move_to([0.0, 0.0, -0.7])
    assert not viewer.drawing.target.visible


def test_presets_are_the_papers_postures_and_the_home_pose(viewer):
    labels = [ps.label for ps in viewer.presets]
    assert labels[0].startswith("home pose") and any("Fig. 3" in x for x in labels) and any("Fig. 4" in x for x in labels)
    for k, ps in enumerate(viewer.presets):
        if not ps.reachable:
            continue
        r = viewer.go_to_preset(k)
        np.testing.assert_array_equal(r.p, ps.p)
        assert r.branch == ps.branch
    ext = [k for k, ps in enumerate(viewer.presets) if "Fig. 3" in ps.label][0]
    assert viewer.go_to_preset(ext).kind == "inverse"


def test_the_callbacks_answer_the_browser_and_ignore_the_server(viewer):
    from types import SimpleNamespace

    browser = SimpleNamespace(client=object())
    viewer.move_to([0.0, 0.0, -0.7])
    # A drag of the platform's handle: the pose follows the handle.
    viewer._on_drag(SimpleNamespace(client=browser.client, target=SimpleNamespace(position=(0.05, 0.02, -0.75))))
    np.testing.assert_array_equal(viewer.readout.target, [0.05, 0.02, -0.75])
    assert viewer.readout.reachable and viewer.readout.mode == "ik"
    # An event the server caused itself (an assignment) has no client and changes nothing.
    viewer._on_drag(SimpleNamespace(client=None, target=SimpleNamespace(position=(0.3, 0.0, -0.5))))
    np.testing.assert_array_equal(viewer.readout.target, [0.05, 0.02, -0.75])
    # Another knee on leg 2: the same target on the new branch.
    viewer.knees[1].value = "in"
    viewer._on_knee(browser)
    assert viewer.readout.knees == ("out", "in", "out")
    np.testing.assert_array_equal(viewer.readout.target, [0.05, 0.02, -0.75])
    # The motors, then the payload: the torques scale with it.
    for h, v in zip(viewer.motors, (10.0, -20.0, -5.0)):
        h.value = v
    viewer._on_motor(browser)
    assert viewer.readout.mode == "fk" and np.allclose(viewer.readout.target, np.radians([10.0, -20.0, -5.0]))
    tau1 = viewer.readout.torques
    viewer.payload.value = 3.0
    viewer._on_load(browser)
    np.testing.assert_allclose(viewer.readout.torques, 3.0 * tau1, rtol=1e-12)
    viewer.payload.value = 1.0
    # A new slice height redraws the slice there.
    viewer.slice_z.value = -650.0
    viewer._on_slice(browser)
    np.testing.assert_allclose(viewer.layers.handles["slice"][0].position[2], -0.65)


def test_layers_switch(viewer):
    for name in viewer.layers.NAMES:
        for h in viewer.layers.handles[name]:
            assert h.visible
    viewer.layers.show("workspace", False)
    assert all(not h.visible for h in viewer.layers.handles["workspace"])
    viewer.layers.show("workspace", True)
    assert viewer.layers.handles["workspace"] and viewer.layers.handles["slice"]


def test_an_as_built_robot_is_drawn_as_built():
    built = clavel.default_robot().as_built(forearm=[0.80, 0.805, 0.795], zero_offset=[0.01, 0.0, -0.01])
    v = Viewer(built, "built", port=0, inscribed=False)
    try:
        assert [ps.label for ps in v.presets] == ["home pose (on the z axis, every knee out)"]
        p = v.readout.p
        np.testing.assert_array_equal(v.readout.theta1, built.ik(p))
        _drawn_at(v, p, built.ik(p))
        assert "as built" in v.intro.content
    finally:
        v.stop()


def test_the_inscribed_shapes_appear_when_computed(viewer):
    assert viewer.wait_for_layers(120)
    cyl, box = viewer.cylinder, viewer.box
    assert isinstance(cyl, clavel.analysis.Cylinder) and cyl.radius > 0 and box.volume > 0
    body, edges = viewer.layers.handles["cylinder"]
    vertices, _ = viewer.layers.meshes["cylinder"]
    np.testing.assert_allclose(np.hypot(*vertices[:64, :2].T), cyl.radius, rtol=1e-6)
    np.testing.assert_allclose(np.abs(viewer.layers.handles["box"][1].points[..., 0]), box.half_widths[0], rtol=1e-6)
    assert f"radius {cyl.radius * 1e3:.1f} mm" in viewer.layer_status.content


def test_the_command_line_serves_it_and_says_where(capsys):
    assert cli.main(["view", "--preset", "desktop", "--no-browser", "--port", "0", "--duration", "0"]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert re.fullmatch(r"clavel: viewing desktop at http://127\.0\.0\.1:\d+/ \(for 0 s\)\n", captured.err)


@pytest.mark.parametrize("args, message", [
    (["--near-condition", "0.5"], "--near-condition must be >= 1"),
    (["--payload", "-1"], "--payload must be >= 0 kg"),
    (["--port", "70000"], "--port must be 0-65535"),
    (["--preset", "nope"], "unknown preset 'nope'"),
])
def test_bad_view_arguments_are_usage_errors(args, message, capsys):
    assert cli.main(["view", "--no-browser", "--duration", "0", *args]) == 2
    assert message in capsys.readouterr().err


def test_a_robot_with_no_reachable_pose_is_an_input_error_not_a_crash(tmp_path, capsys):
    text = (Path(__file__).resolve().parents[2] / "examples" / "default.toml").read_text(encoding="utf-8")
    (tmp_path / "tight.toml").write_text(text + "\n[limits]\nelbow_cone = 1e-6\n", encoding="utf-8")
    code = cli.main(["view", "--robot", str(tmp_path / "tight.toml"), "--no-browser", "--port", "0",
                     "--duration", "0.1"])
    err = capsys.readouterr().err
    assert code == 2 and "no reachable" in err and "Traceback" not in err


def test_the_first_slice_is_below_the_platform(viewer):
    # The conditioning slice starts below the platform (by 15 % of the reach), clear of its drag
    # handles, inside the workspace's height.
    from clavel.view.app import slice_height

    p = viewer.last_pose.p
    z = slice_height(viewer.robot, p)
    lo, hi = clavel.analysis.bounding_box(viewer.robot, "below")
    assert lo[2] < z <= p[2] - 0.1 * viewer.robot.reach or z == pytest.approx(lo[2] + 0.02 * (hi[2] - lo[2]))
    fresh = Viewer(viewer.robot, "fresh", port=0, inscribed=False, cells=16, slice_n=21)
    try:
        assert fresh.slice_z.value == pytest.approx(round(slice_height(fresh.robot, fresh.last_pose.p) * 1e3))
        assert fresh.layers.handles["slice"][0].position[2] == pytest.approx(fresh.slice_z.value * 1e-3)
        assert fresh.layers.handles["slice"][0].position[2] < fresh.last_pose.p[2] - 0.1 * fresh.robot.reach
    finally:
        fresh.stop()


def test_a_fast_drag_is_coalesced_to_its_newest_position(viewer, monkeypatch):
    # Positions that arrive while one is being solved and shown (made slow here: 50 ms) replace
    # one another: fewer are shown than sent, the view ends at one that was sent, none is left.
    import threading
    import time
    from types import SimpleNamespace

    home = viewer.last_pose.p.copy()
    targets = [home + np.array([0.002 * k, 0.0, 0.0]) for k in range(1, 21)]
    original = viewer.move_to

    def slow(p, *args, **kwargs):
        time.sleep(0.05)
        return original(p, *args, **kwargs)

    monkeypatch.setattr(viewer, "move_to", slow)
    shown0 = viewer.drags_shown
    client = object()
    threads = []
    for t in targets:
        th = threading.Thread(target=viewer._on_drag,
                              args=(SimpleNamespace(client=client, target=SimpleNamespace(position=tuple(t))),))
        th.start()
        threads.append(th)
        time.sleep(0.005)
    for th in threads:
        th.join()
    shown = viewer.drags_shown - shown0
    assert 1 <= shown < len(targets) // 2, shown
    assert viewer._drag_pending is None
    assert any(np.array_equal(viewer.readout.target, t) for t in targets)
    monkeypatch.undo()
    viewer.move_to(home)


def test_a_printer_is_viewed_with_its_bed_and_its_frame():
    # examples/klipper-printer.cfg in Klipper's frame: the grid on the bed (the shoulders'
    # height below them) and the platform also in Klipper's coordinates: on the axis, z from
    # the bed = the base frame's z + the shoulder height.
    from clavel.robotfile import load_robot_file

    f = load_robot_file(str(Path(__file__).resolve().parents[2] / "examples" / "klipper-printer.cfg"))
    v = Viewer(f.robot, "printer", port=0, inscribed=False, cells=16, slice_n=21, convention="klipper",
               shoulder_height=f.shoulder_height)
    try:
        grid = v.layers.handles["grid"][0]
        assert grid.position[2] == pytest.approx(-f.shoulder_height)
        p = v.last_pose.p
        assert abs(p[0]) < 1e-12 and abs(p[1]) < 1e-12
        expected = f"platform in Klipper's frame (mm): 0.0, 0.0, {(p[2] + f.shoulder_height) * 1e3:.1f}"
        assert expected in v.readout_html.content
        v.move_to(p + np.array([0.01, 0.0, 0.0]))
        pos = v.frame.convention.p_to_position(v.last_pose.p, f.shoulder_height)
        assert pos[2] == pytest.approx(v.last_pose.p[2] + f.shoulder_height)
        assert f"{pos[2] * 1e3:.1f} (z up from the bed)" in v.readout_html.content
        # The typed target is in Klipper's frame (its labels say so, its fields show the pose
        # drawn in it): (0, 0, z) puts the platform z above the bed, shoulder_height - z below the
        # shoulders, where the convention's own IK puts it.
        assert all("Klipper" in h.label for h in v.target)
        np.testing.assert_allclose([h.value for h in v.target], pos * 1e3, atol=1e-3)
        z = (p[2] + f.shoulder_height) + 0.02  # m above the bed: 20 mm over the home pose
        for h, value in zip(v.target, (0.0, 0.0, z * 1e3)):
            h.value = value
        v._on_target(None)  # type: ignore[arg-type]  # the form's commit (Enter or the button)
        assert v.readout.reachable and v.readout.mode == "ik"
        np.testing.assert_allclose(v.last_pose.p, [0.0, 0.0, -(f.shoulder_height - z)], atol=1e-12)
        kl = f.robot.in_convention("klipper", shoulder_height=f.shoulder_height)
        np.testing.assert_allclose(kl.convention.theta1_to_angles(v.last_pose.theta1), kl.ik([0.0, 0.0, z]),
                                   atol=1e-12)
        assert f"0.0, 0.0, {z * 1e3:.1f} (z up from the bed)" in v.readout_html.content
        # An unreachable typed target is read back in Klipper's frame too.
        for h, value in zip(v.target, (0.0, 0.0, -500.0)):
            h.value = value
        v._on_target(None)  # type: ignore[arg-type]
        assert not v.readout.reachable
        assert "target in Klipper's frame (mm): 0.0, 0.0, -500.0" in v.readout_html.content
    finally:
        v.stop()
    plain = Viewer(clavel.preset("default"), "plain", port=0, inscribed=False, cells=16, slice_n=21)
    try:
        assert "clavel-frame-position" not in plain.readout_html.content
    finally:
        plain.stop()
