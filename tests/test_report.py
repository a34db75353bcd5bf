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
    assert drawn == [{"title": "empty", "mesh_cells": 0, "points": 0, "lines": 0, "near_regions": 0, "ylabel": "y",
                      "levels": []}]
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
    # The desktop preset has no dynamic parameters: a note says so, then the file written.
    lines = captured.err.strip().splitlines()
    assert lines[-1] == f"clavel: wrote {path.resolve()}"
    assert lines[:-1] == [] or lines[:-1][0].startswith("clavel: note: this robot has no dynamic parameters")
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

    from clavel.report._html import maths

    robot, params = clavel.preset("default"), preset_dynamics("default")
    section, _ = motion_section(robot, params)
    # The report's copy is in the page's notation and its maps carry the inscribed shapes and
    # the envelope (their figures and captions differ): its sizing table and its cycle are these.
    full = maths(section.split("</h2>", 1)[1].rsplit("</section>", 1)[0])
    body = full[full.index("<p>Pick-and-place cycle"):full.index("</table>") + len("</table>")]
    out = tmp_path / "with.html"
    assert cli.main(["report", "--quick", "--output", str(out)]) == 0
    html = out.read_text(encoding="utf-8")
    assert "Motion and motor sizing" in html and body in html
    bare = tmp_path / "robot.toml"
    bare.write_text(clavel.dumps_robot(robot), encoding="utf-8")
    out2 = tmp_path / "without.html"
    assert cli.main(["report", "--quick", "--robot", str(bare), "--output", str(out2)]) == 0
    without = out2.read_text(encoding="utf-8")
    assert "Not shown: this robot has no dynamic parameters" in without and "motor peak torque" not in without
    dyn = tmp_path / "dyn.toml"
    dyn.write_text(dumps_dynamics(params), encoding="utf-8")
    out3 = tmp_path / "given.html"
    assert cli.main(["report", "--quick", "--robot", str(bare), "--dynamics", str(dyn), "--output", str(out3)]) == 0
    assert body in out3.read_text(encoding="utf-8")


def test_maths_is_written_in_one_notation():
    # Against hand-written HTML: subscripts, superscripts and Greek letters; tags untouched.
    from clavel.report._html import maths

    assert maths("J = J_theta^-1 J_p") == "J = J<sub>\u03b8</sub><sup>\u22121</sup> J<sub>p</sub>"
    assert maths("theta1_dot, |sin theta2 sin theta3|") == \
        "\u03b8\u0307<sub>1</sub>, |sin \u03b8<sub>2</sub> sin \u03b8<sub>3</sub>|"
    assert maths("3 +- 0.2 m^3, k &lt;= 5") == "3 \u00b1 0.2 m<sup>3</sup>, k \u2264 5"
    assert maths('<img alt="J_p^-1" src="data:x">J_p') == '<img alt="J_p^-1" src="data:x">J<sub>p</sub>'
    assert maths("profile_1, x_i") == "profile_1, x<sub>i</sub>"


_PLAIN_MATHS = re.compile(r"\bJ_(theta|p)\b|\btheta\d?\b|\btheta\d_dot\b|\^-?\w| \+- |\bphi_?\w?\b|\bsigma_min\b|"
                          r"\bJ_theta_ii\b")


def test_the_page_opens_with_its_key_numbers_in_its_units(built):
    name, robot, r = built
    text = _visible_text(r.html)
    found = _PLAIN_MATHS.findall(text)
    assert not found, found
    # The summary comes first, before the glossary (folded) and the sections.
    top = r.html.index('id="summary"')
    assert top < r.html.index('<details class="glossary">') < r.html.index("<section")
    assert "<details open" not in r.html
    summary = r.html[top:r.html.index("</div>", top)]
    # Its numbers are the workspace table's (to its 3 digits).
    workspace = r.html[r.html.index('<section id="where-the-platform-can-go-workspace">'):]
    full = re.search(r"reachable volume \(every knee out, below the base\)</td><td>([0-9.]+) ", workspace)
    short = re.search(r"reachable volume \(every knee out\)</td><td><span[^>]*>([0-9.]+) m<sup>3</sup>", summary)
    assert full and short and float(short.group(1)) == float(f"{float(full.group(1)):.3g}")
    assert "inscribed cylinder" in summary and "inscribed box" in summary
    assert "worst condition number in the inscribed cylinder" in summary
    if robot.is_ideal:
        assert "the paper&#x27;s claims for this robot" in summary or "the paper's claims for this robot" in summary
    # The robot line in mm and degrees, not the Python repr in m and rad.
    assert "Delta(" not in r.html and "base_radius=" not in r.html
    nominal = robot if robot.is_ideal else robot.nominal
    assert f"R = {nominal.base_radius * 1e3:.6g} mm" in r.html and "legs at 0, 120, 240 deg" in r.html
    # J_p as a matrix between brackets, named.
    assert re.search(r'<span class="matrix-name">J<sub>p</sub> =</span><span class="matrix"><table class="matrix">',
                     r.html) or not robot.is_ideal and "J<sub>p</sub>" in r.html


def test_the_report_with_dynamics_sums_up_its_cycle():
    from clavel.motion.params import preset_dynamics
    from clavel.motion.report import report_section
    from clavel.motion.sizing import cycle_sizing

    robot = clavel.preset("desktop")
    params = preset_dynamics("default")
    b = report.ReportBuilder(robot, "desktop", quick=True)
    report_section(params, grid=21)(b)
    (cycle,) = [v for w, v, _ in b.summary if w.startswith("pick-and-place cycle")]
    # Against the sizing computed here, on the same cycle.
    from clavel.motion.paths import pick_and_place
    from clavel.motion.report import default_cycle_centre
    from clavel.motion.timelaw import JerkLimited, timed

    tr = timed(pick_and_place(default_cycle_centre(robot)), JerkLimited(2.0, 30.0, 1500.0), 1e-3)
    size = cycle_sizing(robot, params, tr)
    assert f"cycle time {size.cycle_time:.3f} s" in cycle
    assert f"peak torque at the arm {float(np.max(size.peak_torque)):.3g} N m" in cycle


def test_in_chromium_a_result_is_above_the_fold(chromium, tmp_path):  # noqa: F811
    _, _, r = _report("default")
    path = r.write(tmp_path / "report.html")
    page, log = new_page(chromium, 1400, 900)
    page.goto(path.as_uri())
    summary = page.locator("#summary table")
    box = summary.bounding_box()
    assert box is not None and box["y"] + box["height"] <= 900, box
    assert page.locator("details.glossary").evaluate("e => !e.open")
    # The matrix has its brackets: the bracket span is as tall as the table and wider.
    m = page.locator("span.matrix").first.bounding_box()
    t = page.locator("table.matrix").first.bounding_box()
    assert m and t and m["height"] >= t["height"] and m["width"] > t["width"]
    page.screenshot(path=str(tmp_path / "report-top.png"))
    page.close()


def _rows(html: str, section_id: str) -> list[list[str]]:
    """The body rows of the first table of a section, as lists of cell HTML."""
    start = html.index(f'<section id="{section_id}">')
    body = html[html.index("<tbody>", start):html.index("</tbody>", start)]
    return [re.findall(r"<td>(.*?)</td>", row) for row in re.findall(r"<tr>(.*?)</tr>", body)]


def test_every_row_of_the_postures_table_agrees_with_itself(built):
    _, robot, r = built
    if not robot.is_ideal:
        return
    rows = _rows(r.html, "postures-where-the-robot-loses-control-singular-postures")
    assert len(rows) >= 3
    for row in rows:
        reachable = re.sub(r"<[^>]+>", "", row[1])
        if reachable == "yes":
            assert "no solution" not in row[-1] and "out of reach" not in row[-1], row
            assert row[3] != "-", row
        else:
            assert row[3] == "-" or "no solution" not in row[-1], row
    # The default robot: Fig. 5 as in the paper out of reach, another pose of (20) in reach.
    fig5 = [row for row in rows if "platform" in row[0]]
    assert [re.sub(r"<[^>]+>", "", row[1]) for row in fig5] == ["no", "yes"]


def test_a_claim_not_confirmed_says_why(built):
    _, robot, r = built
    if not robot.is_ideal:
        return
    claims = clavel.analysis.paper_claims(robot)
    rows = _rows(r.html, "the-paper-s-claims-for-this-robot")
    assert len(rows) == len(claims)
    failed = [(c, row) for c, row in zip(claims, rows) if c.holds is False]
    assert failed
    for c, row in failed:
        assert row[-1].startswith("<b>Not confirmed: "), row[-1]
    # The numbers given are the measurements'.
    by = {c.condition: row[-1] for c, row in failed}
    n26 = [c for c, _ in failed if c.condition == "(26)"][0].numbers
    assert f"|a - b| = {n26['c_at_contracted'] * 1e3:.4g} mm" in by["(26)"]
    # Occurs is a fact (neutral); confirmed is good or bad.
    for c, row in zip(claims, rows):
        assert row[2].startswith('<span class="neutral">'), row[2]
        assert row[3].startswith({True: '<span class="yes">', False: '<span class="no">',
                                  None: '<span class="neutral">'}[c.holds]), row[3]


def test_coinciding_curves_are_found_and_said():
    from clavel.motion.report import coinciding, cycle_figure

    t = np.linspace(0, 1, 50)
    a, b = np.sin(t), np.cos(t)
    assert coinciding(np.column_stack([a, b, b])) == {2: 1}
    assert coinciding(np.column_stack([a, b, b + 1e-6])) == {}
    assert coinciding(np.column_stack([a, a, a])) == {1: 0, 2: 0}
    # The cycle of the report, along x: legs 2 and 3 mirror each other, their curves coincide.
    from clavel.motion.params import preset_dynamics
    from clavel.motion.paths import pick_and_place
    from clavel.motion.report import default_cycle_centre
    from clavel.motion.sizing import cycle_sizing
    from clavel.motion.timelaw import JerkLimited, timed

    robot = clavel.preset("default")
    tr = timed(pick_and_place(default_cycle_centre(robot)), JerkLimited(2.0, 30.0, 1500.0), 2e-3)
    motion = cycle_sizing(robot, preset_dynamics("default"), tr).motion
    fig = cycle_figure(tr, motion)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    labels = [t.get_text() for leg in legends for t in leg.get_texts()]
    assert "leg 3 (the same curve as leg 2)" in labels
    assert not np.allclose(motion.torque[:, 0], motion.torque[:, 1])
    assert "leg 2 (the same curve as leg 1)" not in labels


def test_in_chromium_claim_colours_encode_good_neutral_bad(chromium, tmp_path):  # noqa: F811
    _, _, r = _report("default")
    path = r.write(tmp_path / "report.html")
    page, _ = new_page(chromium, 1400, 900)
    page.goto(path.as_uri())
    colours = page.evaluate("""() => [...document.querySelectorAll('table.claims tbody tr')].map(tr =>
        [...tr.children].slice(2, 4).map(td => [td.textContent.trim(), getComputedStyle(td.firstElementChild).color]))""")
    page.close()

    def rgb(css):
        return tuple(int(x) for x in re.findall(r"\d+", css)[:3])

    def red(c):
        return c[0] > 150 and c[1] < 80 and c[2] < 80

    def green(c):
        return c[1] > 100 and c[0] < 60 and c[2] < 60
    for (occurs, oc), (confirmed, cc) in colours:
        oc, cc = rgb(oc), rgb(cc)
        assert not red(oc) and not green(oc), (occurs, oc)  # a fact: neutral either way
        assert {"yes": green, "no": red}.get(confirmed, lambda c: not red(c) and not green(c))(cc), (confirmed, cc)


def test_the_sizing_maps_scale_is_robust_and_their_colour_bar_fits_the_map():
    from clavel.motion.report import CLIP_PERCENTILE, map_figure

    x = np.linspace(-500, 500, 81)
    z = np.linspace(-500, 0, 41)
    X, Z = np.meshgrid(x, z)
    values = np.where(np.hypot(X, Z + 250) < 240, 10 + 0.02 * np.abs(X), np.nan)
    edge = np.argwhere(np.isfinite(values))[:5]
    values[tuple(edge.T)] = 1e4  # a few edge cells where the torque soars
    fig = map_figure(x, z, values, label="N m")
    ax, cax = fig.axes
    (mesh,) = [c for c in ax.collections if type(c).__name__ == "QuadMesh"]
    finite = values[np.isfinite(values)]
    assert mesh.norm.vmax == pytest.approx(np.percentile(finite, CLIP_PERCENTILE)) and mesh.norm.vmax < 30
    assert mesh.norm.vmin == pytest.approx(finite.min())
    # The colours spread over the map (not one colour because of the five cells).
    colours = mesh.cmap(mesh.norm(finite[finite < 1e4]))
    assert len(np.unique(np.round(colours * 64), axis=0)) > 15
    # The colour bar (its arrow included) spans the map's height, beside it.
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    a, c = ax.get_window_extent(renderer), mesh.colorbar.outline.get_window_extent(renderer)
    assert c.y0 == pytest.approx(a.y0, abs=0.5) and c.y1 == pytest.approx(a.y1, abs=0.5)
    assert c.x0 > a.x1


def test_in_chromium_no_figure_is_blank_or_upscaled(chromium, tmp_path):  # noqa: F811
    # The report with its motion section, as the command line writes it.
    from clavel.motion.params import preset_dynamics
    from clavel.motion.report import report_section

    r = report.build_report(clavel.preset("desktop"), "desktop", quick=True,
                            extra_sections=[report_section(preset_dynamics("default"), grid=41)])
    path = r.write(tmp_path / "report.html")
    page, log = new_page(chromium, 1400, 900)
    page.goto(path.as_uri())
    imgs = page.locator("figure img").all()
    keys = [img.get_attribute("data-figure") for img in imgs]
    assert {"motion-cycle", "motion-worst-torque", "slices_z"} <= set(keys), keys
    for img, key in zip(imgs, keys):
        img.scroll_into_view_if_needed()
        info = img.evaluate("e => ({complete: e.complete, nw: e.naturalWidth, w: e.clientWidth, "
                            "dpr: window.devicePixelRatio, svg: e.src.startsWith('data:image/svg+xml')})")
        assert info["complete"] and info["w"] > 300, (key, info)
        assert info["svg"] or info["nw"] >= info["w"] * info["dpr"], (key, info)  # never stretched
        stats = image_stats(pixels(img.screenshot()))
        # Not blank: marks beyond the frame and text (coloured pixels, many shades).
        assert stats["drawn"] > 0.02 and stats["coloured"] > 0.005 and stats["colours"] > 20, (key, stats)
    assert log.errors == []
    page.close()


def test_a_printers_report_is_in_its_frame_with_the_bed_and_its_assumptions(tmp_path, capsys):
    # examples/klipper-printer.cfg: the bed frame read from it (shoulder_height), a section in
    # Klipper's frame whose heights are the base frame's plus the shoulder height, the grid on
    # the bed, and R and r flagged as assumed (printer.cfg gives only R - r) where they are shown.
    from pathlib import Path

    from clavel.robotfile import load_robot_file
    from clavel.view.poses import home_pose

    cfg = Path(__file__).resolve().parents[1] / "examples" / "klipper-printer.cfg"
    f = load_robot_file(str(cfg))
    out = tmp_path / "printer.html"
    assert cli.main(["report", "--robot", str(cfg), "--quick", "--output", str(out)]) == 0
    err = capsys.readouterr().err
    assert "assumed" in err and "shoulder_radius = R - r" in err
    import html

    page = out.read_text()
    text = html.unescape(_visible_text(page))
    assert "In the printer's frame" in text
    h = f.shoulder_height
    p = home_pose(f.robot)
    assert f"(0.00, 0.00, {(p[2] + h) * 1e3:.2f}) mm" in text  # on the axis, z from the bed
    assert f"{h * 1e3:.1f} mm below the shoulders' plane" in text
    robot_part = html.unescape(_visible_text(page.split("<h2>The robot</h2>")[1].split("<h2>")[0]))
    assert "Assumed:" in robot_part and f"R = {f.robot.base_radius * 1e3:.6g} mm" in robot_part
    assert "mm squares on the bed" in text
    # The 3D figure's grid lies on the bed: the grid message's position in the figure's data is
    # not checked here (viser encodes it); the builder was given the bed.
    r = report.build_report(f.robot, "printer", quick=True, bed_z=-h)
    assert "on the bed" in html.unescape(_visible_text(r.html))
    # Without a bed frame nothing of it: the same robot in clavel's base frame.
    plain = report.build_report(f.robot, "printer", quick=True)
    assert "In the printer's frame" not in plain.html and "Assumed:" not in plain.html
    # The maps from the bed up: the vertical slice and the envelope in heights above the bed
    # (labelled so, in mm) with the bed's line at 0; in the base frame z and no line.
    for key in ("slice_xz", "envelope"):
        (ax,) = r.drawn[key]
        assert ax["ylabel"] == "height above the bed (mm)" and ax["levels"] == [0.0], key
        assert plain.drawn[key][0]["ylabel"] == "z (mm)" and plain.drawn[key][0]["levels"] == [], key
    # The same slice, moved: as many cells drawn.
    assert r.drawn["slice_xz"][0]["mesh_cells"] == plain.drawn["slice_xz"][0]["mesh_cells"] > 0
    # The horizontal slices named by their height above the bed: each the base frame's slice
    # height plus the shoulder height.
    import re

    heights = [float(re.fullmatch(r"(-?\d+) mm above the bed", ax["title"]).group(1))  # type: ignore[union-attr]
               for ax in r.drawn["slices_z"]]
    zs = [float(re.fullmatch(r"z = (-?\d+) mm", ax["title"]).group(1))  # type: ignore[union-attr]
          for ax in plain.drawn["slices_z"]]
    assert len(heights) == len(zs) == 3
    assert all(abs(hb - (z + h * 1e3)) <= 1.0 for hb, z in zip(heights, zs))  # both rounded to 1 mm
    assert all(hb > 0 for hb in heights)  # the workspace's slices are above this printer's bed
    bed_text, plain_text = html.unescape(_visible_text(r.html)), html.unescape(_visible_text(plain.html))
    assert "mm above the bed (z = " in bed_text and "the bed's line at 0" in bed_text
    assert "above the bed" not in plain_text


def test_the_full_report_as_the_command_writes_it_stays_within_its_budget(tmp_path, capsys):
    # The full report (not --quick) with its motion section, for the default preset: the
    # largest the command writes for a preset (finer maps, the 3D figure, the motion figures).
    # Built once here because its figures grew (measured 2,377,549 bytes of the 2,500,000).
    out = tmp_path / "full.html"
    assert cli.main(["report", "--output", str(out)]) == 0
    capsys.readouterr()
    page = out.read_text(encoding="utf-8")
    size = len(page.encode("utf-8"))
    assert size <= report.SIZE_BUDGET, f"{size} bytes > {report.SIZE_BUDGET}"
    frame = re.search(r'<iframe [^>]*srcdoc="([^"]*)"', page)
    assert frame and len(frame.group(1)) <= report.SCENE_BUDGET
    assert "Motion and motor sizing" in page
