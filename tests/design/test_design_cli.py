"""``clavel design``: the whole run on a small job, and every design it reports feasible
re-checked one by one with the ordinary analysis: the robot file it wrote, read back, holds the
required region inside its certified envelope (Envelope.contains on a dense sample of the region
and its surface) and meets the condition bound and singularity margin at every point."""

from __future__ import annotations

import contextlib
import io
import json
import math
import pathlib

import numpy as np
import pytest

import clavel
from clavel import analysis as an
from clavel.cli import main
from clavel.design import load_problem, region_points

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

JOB = """\
name = "small cell"
units = { length = "mm", angle = "deg" }

[region]
shape = "cylinder"
radius = 100.0
height = 80.0
z_top = -600.0

[requirements]
condition_max = 5.0
measure_min = 0.05

[variables]
base_radius = [120.0, 220.0]
platform_radius = 40.0
upper_arm = [250.0, 400.0]
forearm = [600.0, 900.0]

[limits]
actuator = [-80.0, 90.0]

[objectives]
list = ["gci", "size"]

[search]
method = "sweep"
designs = 256
seed = 1
screen_points = 256
fine_points = 4000
promote = 2
slabs = 12
sectors = 12
designs_per_task = 64
"""


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _surface(region: clavel.design.Region, n: int) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    z = np.linspace(region.z_min, region.z_max, 9)
    T, Z = np.meshgrid(t, z)
    rim = np.stack([region.radius * np.cos(T), region.radius * np.sin(T), Z], -1).reshape(-1, 3)
    rr = np.sqrt(np.linspace(0, 1, 12))[:, None] * region.radius
    caps = [np.stack([rr * np.cos(t), rr * np.sin(t), np.full_like(rr * t, zc)], -1).reshape(-1, 3)
            for zc in (region.z_min, region.z_max)]
    return np.concatenate([rim, *caps])


def test_design_reports_only_feasible_designs(tmp_path: pathlib.Path) -> None:
    spec = tmp_path / "job.toml"
    spec.write_text(JOB)
    out_dir = tmp_path / "designs.parquet"
    code, out, err = _run(["design", "--spec", str(spec), "--output", str(out_dir), "--workers", "1",
                           "--format", "json"])
    assert code in (0, 1), err
    rows = json.loads(out)
    assert rows and all(set(r) >= {"base_radius", "gci", "feasible", "certified"} for r in rows)
    feasible = [r for r in rows if r["feasible"]]
    assert feasible, "the small job has feasible designs"
    assert code == 0
    problem = load_problem(spec)
    pts = np.concatenate([region_points(problem.region, 10_000, seed=99), _surface(problem.region, 90)])
    for r in feasible:
        robot = clavel.load_robot(r["robot_file"])
        assert robot.upper_arm == pytest.approx(r["upper_arm"], rel=1e-9)
        a = robot.analyse(pts)
        assert (a.status == 0).all()
        assert a.condition.max() <= 5.0 and a.measure.min() >= 0.05
        env = an.envelope(robot, condition_max=5.0, measure_min=0.05, slabs=12, sectors=12)
        assert np.all(env.contains(pts))
    # The dataset holds every screened design's parameters and metrics.
    from clavel.design.engine import read_results
    t = read_results(out_dir)
    assert t.num_rows == 256 and {"forearm", "gci", "violation", "feasible"} <= set(t.column_names)
    assert (out_dir / "promoted.json").exists()
    # A second run resumes: nothing is screened again, the same designs come out; it also writes
    # the report page (--report): the design section with the Pareto front, the promoted designs
    # and the chosen (first feasible) design's full report.
    page = tmp_path / "designs.html"
    code2, out2, err2 = _run(["design", "--spec", str(spec), "--output", str(out_dir), "--workers", "1",
                              "--format", "json", "--report", str(page), "--report-quick"])
    assert code2 == code and json.loads(out2) == rows, err2
    text = page.read_text()
    from clavel.design.report import SECTION_TITLE
    assert SECTION_TITLE in text and 'data-figure="design_front" src="data:image/svg+xml;base64,' in text
    k = next(i for i, r in enumerate(rows) if r["feasible"])
    assert f"clavel report: small cell, design {k + 1}" in text  # the chosen design's report
    # The chosen design's upper arm as the robot section prints it (mm, 6 significant digits).
    assert f"{rows[k]['upper_arm'] * 1e3:.6g} mm" in text


def test_design_bad_spec_exit_2(tmp_path: pathlib.Path) -> None:
    spec = tmp_path / "job.toml"
    spec.write_text(JOB.replace("radius = 100.0", "radius = -100.0"))
    code, _, err = _run(["design", "--spec", str(spec), "--output", str(tmp_path / "o")])
    assert code == 2 and "job.toml:6: region.radius" in err
    code, _, err = _run(["design", "--spec", str(spec), "--workers", "0"])
    assert code == 2 and "--workers" in err


def test_front_points_are_the_non_dominated_ones() -> None:
    """front_points against a brute-force dominance check in the plane of the two objectives."""
    from clavel.design.optimise import Evaluated
    from clavel.design.problem import loads_problem
    from clavel.design.report import front_points
    problem = loads_problem(JOB)
    rng = np.random.default_rng(4)
    n = 300
    metrics = {"gci": rng.random(n), "size": rng.random(n) + 0.5, "feasible": (rng.random(n) > 0.3).astype(float)}
    (x, y), vals, front = front_points(problem, Evaluated(rng.random((n, 4)), metrics))
    assert (x, y) == ("gci", "size")
    feas = metrics["feasible"] > 0
    np.testing.assert_array_equal(vals[:, 0], metrics["gci"][feas])
    for k, (g, s) in enumerate(vals):
        # gci larger is better, size smaller is better.
        dominated = np.any((vals[:, 0] >= g) & (vals[:, 1] <= s) & ((vals[:, 0] > g) | (vals[:, 1] < s)))
        assert front[k] == (not dominated)
    assert 2 <= front.sum() < len(vals)


def test_design_report_options_exit_2(tmp_path: pathlib.Path) -> None:
    spec = tmp_path / "job.toml"
    spec.write_text(JOB)
    code, _, err = _run(["design", "--spec", str(spec), "--output", str(tmp_path / "d.parquet"), "--report-quick"])
    assert code == 2 and "--report-quick needs --report" in err
    code, _, err = _run(["design", "--spec", str(spec), "--output", str(tmp_path / "d.parquet"), "--report",
                         str(tmp_path)])
    assert code == 2 and "a directory" in err
