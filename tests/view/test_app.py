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
    v = Viewer(clavel.preset("default"), "default", port=0, layers_wait=0.0)  # no browser to wait for
    assert v.wait_for_scene(120)  # the slice and the workspace boundary, drawn after the first readout
    yield v
    v.stop()


def _drawn_at(v: Viewer, p, theta1) -> None:
    pts = geo.robot_points(v.robot, p, theta1)
    np.testing.assert_allclose(v.drawing.platform.position, p, atol=1e-12)
    for i in range(3):
        np.testing.assert_allclose(v.drawing.elbows[i].position, pts["B"][i], atol=1e-12)
    # Each rod as drawn (its rigid mesh's pose) ends where the geometry of the pose puts it.
    for drawn, seg in zip(v.drawing.rod_segments(), geo.leg_segments(v.robot, p, theta1)):
        np.testing.assert_allclose(drawn, np.concatenate([seg["arm"], seg["bars"]]), atol=1e-9)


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
    viewer._on_drag(SimpleNamespace(client=browser.client, phase="end",
                                    target=SimpleNamespace(position=(0.05, 0.02, -0.75))))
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
    fresh = Viewer(viewer.robot, "fresh", port=0, inscribed=False, cells=16, slice_n=21, layers_wait=0.0)
    try:
        assert fresh.wait_for_scene(120)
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
    original = viewer._move

    def slow(p, *args, **kwargs):
        time.sleep(0.05)
        return original(p, *args, **kwargs)

    monkeypatch.setattr(viewer, "_move", slow)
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


def _drag(v: Viewer, p, phase: str) -> None:
    from types import SimpleNamespace

    v._on_drag(SimpleNamespace(client=_CLIENT, phase=phase, target=SimpleNamespace(position=tuple(p))))


_CLIENT = object()


def _shown(v: Viewer, name: str) -> bool:
    return all(h.visible for h in v.layers.handles[name])


def test_a_drag_draws_a_lighter_scene_and_puts_every_layer_back_at_its_end(viewer, monkeypatch):
    import clavel.view.app as app

    # The panel's refresh interval made long, so that the positions below come within one
    # whatever the machine's load.
    monkeypatch.setattr(app, "DRAG_PANEL_S", 600.0)
    home = viewer.last_pose.p.copy()
    viewer.layers.show("box", False)  # a layer switched off stays off after the drag
    try:
        _drag(viewer, home, "start")
        _drag(viewer, home + [0.01, 0.0, 0.0], "update")
        for name in viewer.layers.DRAG_HIDDEN:
            assert not any(h.visible for h in viewer.layers.handles[name]), name
        # The robot is drawn at each position at once; the panel follows every DRAG_PANEL_S.
        last = home + [0.02, 0.01, 0.0]
        _drag(viewer, last, "update")
        np.testing.assert_allclose(viewer.drawing.platform.position, last, atol=1e-12)
        assert viewer.panel_stale
        stale_html = viewer.readout_html.content
        _drag(viewer, last, "end")
        for name in set(viewer.layers.NAMES) - {"box"}:
            assert _shown(viewer, name), name
        assert not any(h.visible for h in viewer.layers.handles["box"])
        # The panel is the pose drawn: its readout, fields and sliders.
        assert not viewer.panel_stale and viewer.readout_html.content != stale_html
        expected = ik_readout(viewer.robot, last, 0, 1.0, viewer.near_condition)
        np.testing.assert_allclose([h.value for h in viewer.target], np.round(last * 1e3, 3), atol=1e-9)
        np.testing.assert_allclose([h.value for h in viewer.motors],
                                   np.round(np.degrees(expected.theta1), 1), atol=1e-9)
    finally:
        viewer.layers.show("box", True)
        viewer.move_to(home)


def test_a_drag_whose_release_never_comes_ends_by_itself(viewer):
    import time

    from clavel.view.app import DRAG_SETTLE_S

    home = viewer.last_pose.p.copy()
    _drag(viewer, home, "start")
    _drag(viewer, home + [0.0, 0.01, 0.0], "update")
    assert not _shown(viewer, "workspace")
    deadline = time.monotonic() + DRAG_SETTLE_S + 10.0  # generous: the machine may be loaded
    while not _shown(viewer, "workspace") and time.monotonic() < deadline:
        time.sleep(0.05)
    assert all(_shown(viewer, name) for name in viewer.layers.NAMES)
    assert not viewer.panel_stale
    viewer.move_to(home)


def test_without_the_light_drag_the_scene_stays_whole():
    v = Viewer(clavel.preset("default"), "default", port=0, inscribed=False, light_drag=False)
    try:
        home = v.last_pose.p.copy()
        _drag(v, home, "start")
        _drag(v, home + [0.01, 0.0, 0.0], "update")
        assert all(_shown(v, name) for name in ("workspace", "slice", "grid")) and not v.panel_stale
        _drag(v, home + [0.01, 0.0, 0.0], "end")
    finally:
        v.stop()


def test_the_first_readout_does_not_wait_for_the_slice_and_the_workspace(monkeypatch):
    # The constructor returns with the robot, its readout and the panel served; the slice and
    # the workspace boundary follow from a background thread (held back here until released).
    import threading

    import clavel.view.app as app

    release = threading.Event()
    surface = app.workspace_surface

    def held(*args, **kwargs):
        assert release.wait(60)
        return surface(*args, **kwargs)

    monkeypatch.setattr(app, "workspace_surface", held)
    v = Viewer(clavel.preset("default"), "default", port=0, inscribed=False, cells=16, slice_n=21, layers_wait=0.0)
    try:
        assert v.readout.reachable and "clavel-readout" in v.readout_html.content
        assert not v.layers.handles["workspace"] and not v.wait_for_scene(0.2)
        release.set()
        assert v.wait_for_scene(60) and v.layers.handles["workspace"] and v.layers.handles["slice"]
        assert v.wait_for_layers(60)
        assert set(v.timings) >= {"server", "first_solve", "panel", "readout", "total", "slice", "workspace"}
    finally:
        release.set()
        v.stop()


def test_the_focus_out_script_runs_through_names_viser_still_has(viewer):
    # viser has no public API to run a script in its client: the view uses its private message
    # and queue. Should a viser release drop either, this test fails (and the view falls back).
    import viser
    from viser import _messages

    assert viewer.focus_out
    assert hasattr(_messages, "RunJavascriptMessage") and "source" in _messages.RunJavascriptMessage.__annotations__
    assert callable(getattr(viewer.server.gui._websock_interface, "queue_message", None))
    assert isinstance(viewer.server, viser.ViserServer)


def test_without_viser_s_script_message_the_form_says_how_to_solve(monkeypatch):
    from viser import _messages

    monkeypatch.delattr(_messages, "RunJavascriptMessage")
    v = Viewer(clavel.preset("default"), "default", port=0, inscribed=False, cells=16, slice_n=21)
    try:
        assert not v.focus_out
        assert "Press Enter or the button" in v.focus_note.content
        r = v.move_to([0.02, 0.0, -0.7])  # the view works without it
        assert r.reachable
    finally:
        v.stop()


def test_the_layers_wait_for_a_browser_to_connect():
    # Built in the background once a browser has connected (and 1 s more), or after layers_wait
    # seconds without one: here none connects, and the layers come after the wait.
    import time

    t = time.monotonic()
    v = Viewer(clavel.preset("default"), "default", port=0, inscribed=False, cells=16, slice_n=21, layers_wait=1.5)
    try:
        assert not v.wait_for_scene(0.5) and not v.layers.handles["workspace"]
        assert v.wait_for_scene(60)
        assert time.monotonic() - t >= 1.5
    finally:
        v.stop()
