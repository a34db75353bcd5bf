"""The HTML report: builds on two presets (one as built), holds every section, embeds figures that
are checked for what they plot (not only for a frame), reads numbers as the library gives them
(never "-0.00"), stays within its size budget, and opens offline in headless Chromium with no
console error, its interactive 3D figure rendering and turning with the mouse."""

from __future__ import annotations

import base64
import functools
import io
import re
import time
import xml.etree.ElementTree as ET

import matplotlib.image as mpimg
import matplotlib.path as mpath
import numpy as np
import pytest

import clavel
from browser import chromium, difference, image_stats, new_page, pixels  # noqa: F401 (fixture)
from clavel import cli, report
from clavel.report import figures

BUILT = clavel.preset("default").as_built(forearm=[0.80, 0.803, 0.798], zero_offset=[0.003, 0.0, -0.002])


@functools.lru_cache(maxsize=None)
def _report(name: str):
    robot = clavel.preset("default") if name == "default" else BUILT
    return name, robot, report.build_report(robot, name, quick=True)


@pytest.fixture(scope="module", params=["default", "as-built"])
def built(request):
    return _report(request.param)


def _visible_text(html: str) -> str:
    """The page's text: tags (with their attributes: the embedded figures, the 3D figure's page)
    and styles removed."""
    html = re.sub(r"<style>.*?</style>", " ", html, flags=re.S)
    return re.sub(r"<[^>]+>", " ", html)


def test_every_section_is_there(built):
    name, _, r = built
    for title in report.SECTIONS:
        assert f"<h2>{title.replace(chr(39), '&#x27;')}</h2>" in r.html, title
    assert f"clavel report: {name}" in r.html
    assert "How to read this report" in r.html


def test_the_numbers_in_it_are_the_libraries(built):
    name, robot, r = built
    assert f"{robot.forearm * 1e3:.6g} mm" in r.html
    if robot.is_ideal:
        assert ("does not hold" in r.html) == (not robot.is_architecturally_singular())
    else:
        for leg in robot.legs:  # the per-leg table of a robot as built
            assert f"{leg.forearm * 1e3:.6g}" in r.html
    home = clavel.view.home_pose(robot)
    pose = robot.chain(home)
    for t in pose.theta1:
        assert f"{np.degrees(t):+.4f}" in r.html


def test_no_number_reads_minus_zero(built):
    _, _, r = built
    text = _visible_text(r.html)
    for m in re.finditer(r"-\d+(?:\.\d+)?(?:[eE][-+]?\d+)?", text):
        assert float(m.group(0)) != 0.0, text[max(0, m.start() - 60):m.end() + 20]
    assert "branch 0" not in text


def _svg_panels(svg: bytes) -> list[list[np.ndarray]]:
    """The rasterised images of each axes of an SVG figure (matplotlib's ``axes_k`` groups, in
    drawing order), each an RGBA array."""
    root = ET.fromstring(svg)
    ns = "{http://www.w3.org/2000/svg}"
    out = []
    for g in root.iter(f"{ns}g"):
        if not re.fullmatch(r"axes_\d+", g.get("id", "")):
            continue
        images = []
        for el in g.iter(f"{ns}image"):
            href = el.get("{http://www.w3.org/1999/xlink}href") or el.get("href") or ""
            if href.startswith("data:image/png;base64,"):
                images.append(mpimg.imread(io.BytesIO(base64.b64decode(href.split(",", 1)[1])), format="png"))
        out.append(images)
    return out


def _panel_share(images: list[np.ndarray]) -> float:
    return max((_coloured_share(m) for m in images), default=0.0)


def _coloured_share(img: np.ndarray) -> float:
    """The share of opaque, saturated (not white or grey) pixels."""
    rgb, alpha = img[..., :3], img[..., 3] if img.shape[-1] == 4 else np.ones(img.shape[:2])
    return float(((alpha > 0.5) & (rgb.max(-1) - rgb.min(-1) > 0.15)).mean())


def test_figures_are_embedded_svg_and_show_data(built):
    _, robot, r = built
    assert set(r.figures) >= {"slices_z", "slice_xz"} | ({"postures"} if robot.is_ideal else set())
    images = re.findall(r'<img [^>]*data-figure="([^"]+)" src="data:image/svg\+xml;base64,([^"]+)"', r.html)
    assert {k for k, _ in images} == set(r.figures)
    for key, b64 in images:
        assert base64.b64decode(b64) == r.figures[key]
        ET.fromstring(r.figures[key])  # well-formed SVG
    # What the axes draw: every slice panel has most of its cells coloured and its loci; every
    # posture panel has its robot (base, platform, 3 arms, 6 parallelogram bars).
    for key in ("slices_z", "slice_xz"):
        assert r.drawn[key], key
        for ax in r.drawn[key]:
            assert ax["mesh_cells"] > 500 and ax["points"] > 50, (key, ax)
        # ...and in the SVG itself: each panel's rasterised colour map has coloured pixels (the
        # last axes is the colour bar).
        panels = _svg_panels(r.figures[key])
        assert len(panels) == len(r.drawn[key]) + 1
        assert all(_panel_share(p) > 0.1 for p in panels[:-1]), key
    for ax in r.drawn.get("postures", []):
        assert ax["lines"] >= 11, ax


def test_the_figure_check_fails_on_an_empty_plot():
    u = np.linspace(-500, 500, 41)
    empty = {"u": u, "v": u, "condition": np.full((41, 41), np.nan), "xlabel": "x", "ylabel": "y", "title": "empty"}
    fig = figures.slices_figure([empty])
    drawn = figures.drawn(fig)
    svg = figures.svg_bytes(fig)
    # The old check (enough non-white pixels and shades in a PNG) passes such a plot: it has a
    # frame, ticks, labels and a colour bar. What is inside the plot area is empty.
    assert drawn == [{"title": "empty", "mesh_cells": 0, "points": 0, "lines": 0, "near_regions": 0}]
    assert _panel_share(_svg_panels(svg)[0]) == 0.0
    full = dict(empty, condition=np.where(np.hypot(*np.meshgrid(u, u)) < 400, 3.0, np.nan))
    fig = figures.slices_figure([full])
    assert figures.drawn(fig)[0]["mesh_cells"] > 500
    assert _panel_share(_svg_panels(figures.svg_bytes(fig))[0]) > 0.3


def test_the_maps_hatch_the_poses_near_a_singularity(built):
    # The report's own slices: the vertical slice of the default robot crosses its type-2 sphere,
    # where the singularity measure falls below MEASURE_MIN; the captions say what the hatching is.
    _, robot, r = built
    assert any(ax["near_regions"] >= 1 for ax in r.drawn["slice_xz"] + r.drawn["slices_z"])
    text = _visible_text(r.html)
    assert "hatched: near a singularity (singularity measure below 0.05)" in text
    assert "Hatched: the poses near a singularity, whose singularity measure is below 0.05" in text
    assert "singularity measure" in text and b"near a singularity (singularity measure below 0.05)" in \
        r.figures["slice_xz"]
    # A synthetic panel: the hatched region holds exactly the nodes below the threshold.
    u = np.linspace(-500, 500, 61)
    uu, vv = np.meshgrid(u, u)
    rad = np.hypot(uu, vv)
    condition = np.where(rad < 450, 3.0, np.nan)
    measure = np.where(rad < 450, np.clip(np.abs(rad - 250) / 400, 0, 1), np.nan)  # below 0.05 within 20 of 250
    panel = {"u": u, "v": u, "condition": condition, "measure": measure, "xlabel": "x", "ylabel": "y", "title": "ring"}
    fig = figures.slices_figure([panel])
    assert figures.drawn(fig)[0]["near_regions"] == 1
    (coll,) = [c for c in fig.axes[0].collections if c.get_gid() == figures.NEAR_SINGULAR_GID]
    nodes = np.column_stack([uu.ravel(), vv.ravel()])
    inside = np.zeros(len(nodes), dtype=bool)
    for path in coll.get_paths():
        for poly in path.to_polygons():
            inside ^= mpath.Path(poly).contains_points(nodes)  # even-odd: holes toggle back
    near = (measure < clavel.MEASURE_MIN).ravel()
    assert near.sum() > 50 and np.array_equal(inside, near)
    assert b"<pattern" in figures.svg_bytes(fig)
    # Nothing hatched where every measure is above the threshold, or where it is unknown.
    for m in (np.where(rad < 450, 0.5, np.nan), None):
        quiet = dict(panel, measure=m) if m is not None else {k: v for k, v in panel.items() if k != "measure"}
        fig = figures.slices_figure([quiet])
        assert figures.drawn(fig)[0]["near_regions"] == 0 and b"<pattern" not in figures.svg_bytes(fig)


def test_it_stays_within_its_size_budget(built):
    _, _, r = built
    size = len(r.html.encode("utf-8"))
    assert size <= report.SIZE_BUDGET, f"{size} bytes > {report.SIZE_BUDGET}"
    frame = re.search(r'<iframe [^>]*srcdoc="([^"]*)"', r.html)
    assert frame and len(frame.group(1)) <= report.SCENE_BUDGET
    assert r.scene_html is not None and "__VISER_EMBED_DATA__" in r.scene_html


def test_opens_offline(built):
    _, _, r = built
    # No external resource: no http(s) URL in any src or href, no script or stylesheet link in
    # the page itself (the 3D figure's page, in the iframe's srcdoc, carries its own script).
    page = re.sub(r'srcdoc="[^"]*"', 'srcdoc=""', r.html)
    assert not re.search(r'(src|href)="(https?:)?//', page)
    assert "<script" not in page and "<link" not in page
    assert not re.search(r'(src|href)=\\?"https?:', r.scene_html)


def test_in_chromium_it_opens_offline_and_its_3d_figure_renders_and_turns(chromium, tmp_path):  # noqa: F811
    _, _, r = _report("default")
    path = r.write(tmp_path / "report.html")
    page, log = new_page(chromium, 1280, 900)
    blocked = []

    def route(rt):
        if rt.request.url.startswith(("file:", "data:", "blob:", "about:")):
            rt.continue_()
        else:
            blocked.append(rt.request.url)
            rt.abort()

    page.route("**/*", route)
    page.goto(path.as_uri())
    frame = page.locator("#clavel-scene")
    frame.scroll_into_view_if_needed()
    # The figure's canvas (polled from the page: the frame is same-origin).
    page.wait_for_function("() => { const d = document.getElementById('clavel-scene').contentDocument;"
                           " return d && [...d.querySelectorAll('canvas')].some(c => c.width > 100); }",
                           timeout=30000)
    end = time.time() + 20
    while True:
        shot = pixels(frame.screenshot())
        stats = image_stats(shot)
        if stats["drawn"] > 0.05 or time.time() > end:
            break
        page.wait_for_timeout(200)
    assert stats["drawn"] > 0.05 and stats["coloured"] > 0.01 and stats["colours"] > 100, stats
    # Dragging turns the view.
    box = frame.bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 160, cy + 30, steps=8)
    page.mouse.up()
    end = time.time() + 10
    while True:
        turned = pixels(frame.screenshot())
        if difference(shot, turned) > 0.01 or time.time() > end:
            break
        page.wait_for_timeout(200)
    assert difference(shot, turned) > 0.01
    # The SVG figures decode and show.
    for img in page.locator("figure img").all():
        assert img.evaluate("e => e.complete && e.naturalWidth > 100"), img.get_attribute("data-figure")
    assert blocked == [] and all(u.startswith(("file:", "data:", "blob:", "about:")) for u in log.requests)
    assert log.errors == []
    page.close()


def test_a_section_from_elsewhere_can_be_added():
    def calibration(b: report.ReportBuilder):
        return "Calibration", f"<p>{b.name}: {len(b.sections)} sections before this one.</p>"

    r = report.build_report(clavel.preset("desktop"), "desktop", quick=True, extra_sections=[calibration, lambda b: None])
    assert "<h2>Calibration</h2><p>desktop: 7 sections before this one.</p>" in r.html


def test_the_command_line_writes_it(tmp_path, capsys):
    path = tmp_path / "r.html"
    code = cli.main(["report", "--preset", "desktop", "--quick", "--output", str(path)])
    captured = capsys.readouterr()
    assert code == 0
    assert captured.out == ""
    assert captured.err.strip() == f"clavel: wrote {path.resolve()}"
    assert "<h2>Where the platform can go (workspace)</h2>" in path.read_text()


def test_workspace_command_reports_json(capsys):
    import json

    code = cli.main(["workspace", "--slabs", "16", "--sectors", "16", "--preset", "desktop", "--cells", "32", "--format", "json"])
    out = capsys.readouterr().out
    assert code == 0
    data = json.loads(out)
    assert data["volume_m3"] > data["usable_volume_m3"] > 0
    assert data["cylinder"]["radius_m"] > 0 and data["box"]["volume_m3"] < data["volume_m3"]


def test_bad_report_arguments_are_usage_errors(capsys):
    assert cli.main(["report", "--condition-max", "0.5"]) == 2
    assert "--condition-max must be >= 1" in capsys.readouterr().err
    assert cli.main(["report", "--preset", "nope"]) == 2


def test_workspace_command_csv_matches_json(capsys):
    import csv as _csv
    import json

    assert cli.main(["workspace", "--slabs", "16", "--sectors", "16", "--preset", "desktop", "--cells", "32", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert cli.main(["workspace", "--slabs", "16", "--sectors", "16", "--preset", "desktop", "--cells", "32", "--format", "csv"]) == 0
    rows = dict(_csv.reader(capsys.readouterr().out.splitlines()))
    assert rows.pop("quantity") == "value"
    assert float(rows["volume_m3"]) == data["volume_m3"]
    assert float(rows["cylinder.radius_m"]) == data["cylinder"]["radius_m"]


def test_the_report_carries_the_motion_section_where_the_dynamics_are_known(tmp_path):
    # The preset ships its inertial parameters: its report has the motion and motor-sizing
    # section, the very one clavel.motion.report renders; a robot file without a [dynamics]
    # table gets none, and --dynamics FILE gives it one.
    from clavel.motion.params import dumps_dynamics, preset_dynamics
    from clavel.motion.report import motion_section

    robot, params = clavel.preset("default"), preset_dynamics("default")
    section, _ = motion_section(robot, params)
    body = section.split("</h2>", 1)[1].rsplit("</section>", 1)[0]
    out = tmp_path / "with.html"
    assert cli.main(["report", "--quick", "--output", str(out)]) == 0
    html = out.read_text(encoding="utf-8")
    assert "Motion and motor sizing" in html and body in html
    bare = tmp_path / "robot.toml"
    bare.write_text(clavel.dumps_robot(robot), encoding="utf-8")
    out2 = tmp_path / "without.html"
    assert cli.main(["report", "--quick", "--robot", str(bare), "--output", str(out2)]) == 0
    assert "Motion and motor sizing" not in out2.read_text(encoding="utf-8")
    dyn = tmp_path / "dyn.toml"
    dyn.write_text(dumps_dynamics(params), encoding="utf-8")
    out3 = tmp_path / "given.html"
    assert cli.main(["report", "--quick", "--robot", str(bare), "--dynamics", str(dyn), "--output", str(out3)]) == 0
    assert body in out3.read_text(encoding="utf-8")
