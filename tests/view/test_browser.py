"""``clavel view`` in headless Chromium: the page loads without console errors, the 3D canvas is
not blank, the controls move the picture and the readouts in the page are the Python API's for
the same pose, an unreachable target shows the library's message, a layer switched off leaves
the picture."""

from __future__ import annotations

import json
import re
import time

import numpy as np
import pytest

import clavel
from browser import chromium, difference, image_stats, new_page, pixels  # noqa: F401 (fixture)
from clavel.view import Viewer
from clavel.view.readout import GRAVITY

ROBOT = clavel.preset("default")
PANEL = 380  # px at the right taken by the control panel
WIDTH, HEIGHT = 1400, 900  # the window the panel must fit


@pytest.fixture(scope="module")
def served():
    v = Viewer(ROBOT, "default", port=0, inscribed=False, layers_wait=0.0)  # the layers at once, before the page
    assert v.wait_for_scene(120)
    yield v
    v.stop()


@pytest.fixture(scope="module")
def view(chromium, served):  # noqa: F811
    page, log = new_page(chromium, WIDTH, HEIGHT)
    page.goto(served.url)
    page.wait_for_selector("#clavel-readout", timeout=90000)  # a wait (a loaded machine), not a speed check
    _wait_for_picture(page)
    yield page, log, served
    page.close()


def _scene(page) -> np.ndarray:
    """The 3D view without the panel (and with the top left corner, where viser would show its
    notice "Software WebGL rendering detected": hidden, it does not change the picture)."""
    return pixels(page.screenshot(clip={"x": 0, "y": 0, "width": WIDTH - PANEL, "height": HEIGHT}))


#: A control inside each folded folder, by the folder's title: visible when the folder is open.
_PROBES = {"Presets": "button:has-text('every leg stretched')",
           "Set the motors (direct kinematics)": "label:has-text('theta1, leg 1 (deg)')",
           "Load, marks and layers": "label:has-text('workspace boundary')",
           "Knees (the inverse kinematics' branch)": "label:has-text('knee, leg 1')"}


def _open(page, title: str) -> None:
    """Opens the panel's folder ``title`` if it is folded (a click on its title)."""
    probe = page.locator(_PROBES[title]).first
    if not probe.is_visible():
        page.get_by_text(title, exact=True).first.click()
        probe.wait_for(state="visible", timeout=10000)


def _wait_for_picture(page, timeout: float = 20.0) -> np.ndarray:
    end = time.time() + timeout
    while True:
        img = _scene(page)
        if image_stats(img)["drawn"] > 0.03 or time.time() > end:
            return img
        page.wait_for_timeout(200)


def _changed(page, before: np.ndarray, timeout: float = 10.0) -> np.ndarray:
    end = time.time() + timeout
    while True:
        img = _scene(page)
        if difference(before, img) > 0.005 or time.time() > end:
            return img
        page.wait_for_timeout(150)


def _readout(page) -> dict:
    return json.loads(page.get_attribute("#clavel-readout", "data-readout"))


def _wait_readout(page, old: str, timeout: float = 10000) -> dict:
    page.wait_for_function("old => document.querySelector('#clavel-readout').dataset.readout !== old", arg=old,
                           timeout=timeout)
    return _readout(page)


def _number_input(page, label: str):
    """The number box of a slider or a number field, by its label."""
    target = page.locator("label", has_text=label).first.get_attribute("for")
    loc = page.locator(f'[id="{target}"]')
    return loc if loc.evaluate("e => e.tagName") == "INPUT" else page.locator(f'[id="{target}"] ~ div input')


def test_the_page_loads_without_console_errors(view):
    page, log, _ = view
    assert log.errors == []
    assert page.locator("#clavel-legend").inner_text().count("leg ") >= 3


def test_the_3d_canvas_is_not_blank(view):
    page, _, _ = view
    stats = image_stats(_scene(page))
    # The robot, the workspace and the slice: a real share of drawn, coloured pixels.
    assert stats["drawn"] > 0.05 and stats["coloured"] > 0.02 and stats["colours"] > 100, stats


def _api(robot, p, branch, payload):
    pose = robot.chain(np.asarray(p), branch)
    s = robot.singularity(pose)
    tau = robot.joint_torques(pose, [0.0, 0.0, payload * GRAVITY])
    return pose, s, tau


def test_a_preset_moves_the_picture_and_the_readouts_are_the_apis(view):
    page, log, served = view
    before = _scene(page)
    old = page.get_attribute("#clavel-readout", "data-readout")
    label = "every leg folded (fully contracted, Fig. 4, condition 17)"
    _open(page, "Presets")
    page.get_by_role("button", name=label).click()
    r = _wait_readout(page, old)
    after = _changed(page, before)
    assert difference(before, after) > 0.005
    preset = [ps for ps in served.presets if ps.label == label][0]
    assert r["p"] == [float(x) for x in preset.p]
    pose, s, tau = _api(ROBOT, r["p"], r["branch"], r["payload_kg"])
    assert r["theta1"] == [float(x) for x in pose.theta1] and r["theta2"] == [float(x) for x in pose.theta2]
    assert r["det_direct"] == float(s.det_direct) and r["det_inverse"] == float(s.det_inverse)
    assert r["condition"] == "inf" and float(s.platform_to_joint_condition) == np.inf  # a stretched or folded leg
    assert r["kind"] == str(s.kind) == "inverse"
    assert r["torques"] == [float(x) for x in tau]
    # What the page shows is those numbers, rounded: the motor angles (deg, 2 decimals).
    text = page.locator("#clavel-readout").inner_text()
    for t in pose.theta1:
        assert f"{np.degrees(t):.2f}" in text
    assert "singular: a leg stretched or folded" in text
    assert log.errors == []


def test_the_motor_sliders_drive_the_direct_kinematics(view):
    page, _, _ = view
    before = _scene(page)
    old = page.get_attribute("#clavel-readout", "data-readout")
    _open(page, "Set the motors (direct kinematics)")
    box = _number_input(page, "theta1, leg 1 (deg)")
    box.fill("25")
    box.press("Enter")
    r = _wait_readout(page, old)
    assert r["mode"] == "fk" and r["reachable"]
    assert r["target"][0] == np.radians(25.0)
    pose = ROBOT.fk_chain(np.array(r["target"]), r["assembly"])
    assert r["p"] == [float(x) for x in pose.p] and r["branch"] == int(pose.branch)
    assert difference(before, _changed(page, before)) > 0.005


def test_an_unreachable_target_shows_its_message(view):
    page, _, served = view
    old = page.get_attribute("#clavel-readout", "data-readout")
    box = _number_input(page, "target x (mm)")
    box.fill("2000")
    box.press("Enter")
    r = _wait_readout(page, old)
    target = np.array(r["target"])
    assert not r["reachable"] and target[0] == 2.0
    _, status = ROBOT.ik(target[None], return_status=True)
    assert r["message"] == clavel.status.describe(status[0])
    assert f"unreachable: {r['message']}" in page.locator("#clavel-readout").inner_text()


def test_the_all_legs_stretched_pose_is_not_shown_regular(view):
    # The pose: 0.02 mm from every leg stretched, condition number 9.97 (below the
    # view's bound of 10), singularity measure 0.015. What the page shows for it.
    page, log, served = view
    old = page.get_attribute("#clavel-readout", "data-readout")
    served.move_to([0.0, 0.0, -1.0897], knees="out")
    r = _wait_readout(page, old)
    assert r["reachable"] and r["target"] == [0.0, 0.0, -1.0897]
    # The view classifies its pose's chain: the same route here.
    s = ROBOT.singularity(ROBOT.chain(np.array(r["target"]), branch=r["branch"]))
    assert r["kind"] == "none" and r["measure"] == float(s.measure) < clavel.MEASURE_MIN
    assert r["condition"] < 10
    mark = page.locator("#clavel-readout .clavel-mark").first
    assert mark.inner_text().startswith("near a singularity: singularity measure 0.015")
    assert "reachable, regular" not in page.locator("#clavel-readout").inner_text()
    assert mark.evaluate("e => getComputedStyle(e).color") != "rgb(10, 122, 10)"  # not the green of "regular"
    assert log.errors == []


def test_switching_a_layer_off_changes_the_picture(view):
    page, log, served = view
    served.move_to(clavel.view.home_pose(ROBOT))
    page.wait_for_function("JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable")
    before = _changed(page, _scene(page), timeout=1.0)
    _open(page, "Load, marks and layers")
    page.get_by_label("workspace boundary").uncheck()
    after = _changed(page, before)
    assert difference(before, after) > 0.01
    page.get_by_label("workspace boundary").check()
    assert log.errors == []


def _slider_degrees(page) -> list[float]:
    _open(page, "Set the motors (direct kinematics)")
    return [float(_number_input(page, f"theta1, leg {i + 1} (deg)").input_value()) for i in range(3)]


def test_a_typed_target_is_solved_once_and_the_sliders_stay_the_drawn_pose(view):
    # Typing 900 in target x, key by key: the view solves 900 (not 9, then 90), and after the
    # unreachable target the motor sliders and the readout are the pose still drawn.
    page, log, served = view
    served.move_to(clavel.view.home_pose(ROBOT))
    page.wait_for_function("JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable")
    drawn = served.last_pose
    solved: list = []
    original = served.move_to

    def counting(p, *args, **kwargs):
        solved.append(np.asarray(p, float).copy())
        return original(p, *args, **kwargs)

    served.move_to = counting
    try:
        box = _number_input(page, "target x (mm)")
        box.click()
        box.press("Control+a")
        box.press_sequentially("900", delay=120)
        box.press("Enter")
        page.wait_for_function("!JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable",
                               timeout=10000)
        page.wait_for_timeout(1500)
    finally:
        served.move_to = original
    assert [round(float(p[0]) * 1e3, 3) for p in solved] == [900.0], solved
    r = _readout(page)
    assert not r["reachable"] and served.last_pose is drawn
    expected = [round(float(np.degrees(t)), 1) for t in drawn.theta1]
    page.wait_for_timeout(500)
    assert _slider_degrees(page) == pytest.approx(expected, abs=0.051)
    assert log.errors == []


def test_the_readout_rounds_to_what_is_meaningful(view):
    # At the fully stretched posture det J_theta is zero up to rounding: the page says 0, not
    # 1e-17; and no cell of the readout wraps (leg 1 on one line).
    page, log, served = view
    old = page.get_attribute("#clavel-readout", "data-readout")
    _open(page, "Presets")
    page.get_by_role("button", name="every leg stretched (fully extended, Fig. 3, condition 17)").click()
    r = _wait_readout(page, old)
    assert abs(r["det_inverse"]) < 1e-12  # the API's value: zero up to rounding
    text = page.locator("#clavel-readout").inner_text()
    assert not re.search(r"\de-\d", text), text
    # Each cell of the angles table on one line: no taller than 1.5 lines of its text.
    lines = page.locator("#clavel-readout table").first.locator("td").evaluate_all(
        "cells => cells.map(c => c.getBoundingClientRect().height / parseFloat(getComputedStyle(c).lineHeight))")
    assert max(lines) < 1.5, lines
    assert log.errors == []


def _fold_all(page) -> None:
    for folder in _PROBES:  # fold every group that a test opened
        if page.locator(_PROBES[folder]).first.is_visible():
            page.get_by_text(folder, exact=True).first.click()
            page.locator(_PROBES[folder]).first.wait_for(state="hidden", timeout=10000)


def _panel_fits(page) -> tuple[bool, list]:
    """Whether the panel as it stands needs no scrolling in the window (and ends inside it), and
    the presets' buttons with a label longer than 20 characters: (label, how far its label and
    its button overflow, px), the Presets group opened for it."""
    sizes = page.evaluate("() => { const v = document.querySelector('.mantine-ScrollArea-viewport');"
                          " return [v.scrollHeight, v.clientHeight, v.getBoundingClientRect().bottom]; }")
    _open(page, "Presets")
    cut = page.locator("button").evaluate_all(
        "bs => bs.filter(b => b.offsetParent && b.textContent.trim().length > 20)"
        ".map(b => { const l = b.querySelector('.mantine-Button-label') || b;"
        " return [b.textContent.trim(), l.scrollWidth - l.clientWidth, b.scrollWidth - b.clientWidth]; })")
    page.get_by_text("Presets", exact=True).first.click()
    page.locator(_PROBES["Presets"]).first.wait_for(state="hidden", timeout=10000)
    return sizes[0] <= sizes[1] and sizes[2] <= HEIGHT, cut


def _whole(cut: list) -> bool:
    return len(cut) >= 3 and all(a <= 1 and b <= 1 for _, a, b in cut)


def test_the_panel_fits_a_1400_by_900_window_and_no_preset_is_cut_off(view):
    # With the readout and the target open (the other groups folded), the panel needs no
    # scrolling in a 1400 x 900 window; opened, the presets' labels are whole (wrapped, not
    # cut off at the button's edge). The checks are first run on the panel as it was before
    # (every group open, the buttons without the panel's style) and must find both defects.
    from clavel.view.app import _PANEL_CSS

    page, log, served = view
    served.move_to(clavel.view.home_pose(ROBOT))
    page.wait_for_function("JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable")
    page.wait_for_timeout(500)
    _fold_all(page)
    intro = served.intro.content
    assert _PANEL_CSS in intro
    try:
        served.intro.content = intro.replace(_PANEL_CSS, "")  # type: ignore[misc]
        page.wait_for_function("css => ![...document.querySelectorAll('style')].some(s => s.textContent.includes(css))",
                               arg=_PANEL_CSS[:40], timeout=10000)
        for folder in _PROBES:
            if folder != "Presets":
                _open(page, folder)
        fits, cut = _panel_fits(page)
        assert not fits  # the check finds the old panel too tall
        assert not _whole(cut), cut  # and its presets' labels cut off
    finally:
        served.intro.content = intro  # type: ignore[misc]
        _fold_all(page)
    page.wait_for_function("css => [...document.querySelectorAll('style')].some(s => s.textContent.includes(css))",
                           arg=_PANEL_CSS[:40], timeout=10000)
    page.wait_for_timeout(300)
    fits, cut = _panel_fits(page)
    assert fits and _whole(cut), cut
    assert log.errors == []


def test_the_software_rendering_notice_is_not_over_the_view(view):
    # viser shows it here (WebGL in software); the view's style hides that notice, and only it.
    page, log, _ = view
    notice = page.locator("#webgl-software-rendering")
    assert notice.count() == 1 and not notice.is_visible()
    assert page.get_by_text("Software WebGL rendering detected").count() <= 1
    assert not page.get_by_text("Software WebGL rendering detected").first.is_visible()


def _red(img: np.ndarray) -> np.ndarray:
    """The pixels of the out-of-reach mark's red (#e0001b, lit or not): red high, green and blue low."""
    return (img[..., 0] > 0.45) & (img[..., 1] < 0.2) & (img[..., 2] < 0.3)


def _mark(page, served, x_mm: float) -> tuple[int, int]:
    """The out-of-reach mark of a target at x = ``x_mm``, y = 0, z = -700 mm, in the 3D view:
    how many of its red pixels appeared, and how far they reach across (px)."""
    served.move_to(clavel.view.home_pose(ROBOT))
    page.wait_for_function("JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable")
    before = _changed(page, _scene(page), timeout=1.5)
    served.move_to([x_mm * 1e-3, 0.0, -0.7])
    page.wait_for_function("!JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable")
    # Until the mark's red pixels are there and the same in two screenshots in a row (a wait: 10 s
    # at most, the whole of it only where no red pixel ever comes).
    end, last = time.time() + 10.0, -1
    while True:
        after = _scene(page)
        mark = (np.abs(after - before).max(axis=-1) > 0.08) & _red(after)
        count = int(mark.sum())
        if (count > 0 and count == last) or time.time() > end:
            break
        last = count
        page.wait_for_timeout(250)
    if not mark.any():
        return 0, 0
    xs = np.nonzero(mark)[1]
    return count, int(xs.max() - xs.min())


@pytest.mark.parametrize("x_mm", [900.0, 1500.0])
def test_the_old_mark_of_a_target_out_of_reach_fails_the_check(view, x_mm):
    # The check below, run on the mark as it was drawn before (a ball 1.6 joints across, no
    # line, no label, the robot framed in the middle, under the panel's edge): it finds the
    # sliver at 900 mm and nothing at 1500 mm.
    from clavel.view import geometry as geo
    from clavel.view.scene import set_camera

    page, log, served = view
    d = served.drawing
    radius = d.target.radius
    clients = list(served.server.get_clients().values())
    assert clients
    show = d.show_target

    def old_show(p):
        show(p)
        d.target_line.visible = False  # type: ignore[misc]
        d.target_label.visible = False  # type: ignore[misc]

    try:
        d.target.radius = 1.6 * geo.sizes(ROBOT)["joint"]  # type: ignore[misc]
        d.target.opacity = 0.8  # type: ignore[misc]
        d.show_target = old_show  # type: ignore[method-assign]
        for c in clients:
            set_camera(c.camera, ROBOT, shift=False)
        count, span = _mark(page, served, x_mm)
        assert not (count > 400 and span > 60), (count, span)
    finally:
        d.show_target = show  # type: ignore[method-assign]
        d.target.radius = radius  # type: ignore[misc]
        d.target.opacity = None  # type: ignore[misc]
        for c in clients:
            set_camera(c.camera, ROBOT)
        served.move_to(clavel.view.home_pose(ROBOT))
    assert log.errors == []


@pytest.mark.parametrize("x_mm", [900.0, 1500.0])
def test_a_target_out_of_reach_is_marked_visibly_with_a_line_to_the_platform(view, x_mm):
    # The sphere (scaled to the robot) and the line: hundreds of pixels in the 3D view, left of
    # the panel, and the line reaching from the mark toward the platform.
    page, log, served = view
    count, span = _mark(page, served, x_mm)
    assert count > 400, count
    assert span > 60, span
    assert log.errors == []


def test_a_typed_target_is_solved_when_its_box_loses_focus(view):
    page, log, served = view
    served.move_to(clavel.view.home_pose(ROBOT))
    page.wait_for_function("JSON.parse(document.querySelector('#clavel-readout').dataset.readout).reachable")
    old = page.get_attribute("#clavel-readout", "data-readout")
    box = _number_input(page, "target x (mm)")
    box.click()
    box.press("Control+a")
    box.press_sequentially("40", delay=60)
    page.wait_for_timeout(800)
    assert page.get_attribute("#clavel-readout", "data-readout") == old  # typing alone solves nothing
    _number_input(page, "target y (mm)").click()  # focus out of target x
    r = _wait_readout(page, old)
    assert r["mode"] == "ik" and r["target"][0] == pytest.approx(0.040)
    # Leaving a box whose value did not change solves nothing again.
    old = page.get_attribute("#clavel-readout", "data-readout")
    _number_input(page, "target z (mm)").click()
    page.wait_for_timeout(1000)
    assert page.get_attribute("#clavel-readout", "data-readout") == old
    assert log.errors == []
