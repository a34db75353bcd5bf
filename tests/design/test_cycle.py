"""The per-design objectives (clavel.design.cycle): the certified usable volume, the peak and RMS
torque over the cycle and the cycle time, as the optimisers see them."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from clavel import analysis as an
from clavel.design.cycle import cycle_params, design_metrics, per_design_metrics
from clavel.design.objectives import robot_of
from clavel.design.optimise import Evaluator
from clavel.design.problem import load_problem, loads_problem
from clavel.design.problem import ProblemFileError
from clavel.motion import inverse_dynamics

JOB = """\
name = "torque job"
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

[motion]
payload = 1.0
platform_mass = 0.5
arm_density = 1.0
gear_ratio = 10.0
motor_peak_torque = 6.0

[objectives]
list = ["peak_torque", "cycle_time"]

[search]
method = "nsga2"
population = 8
generations = 2
seed = 1
screen_points = 256
slabs = 8
sectors = 8
"""

DESIGN = np.array([0.17, 0.04, 0.32, 0.75])


def test_torques_match_the_inverse_dynamics_of_the_cycle() -> None:
    """peak and RMS torque against the inverse dynamics of the same cycle, reduced here."""
    from clavel.design.cycle import cycle_path
    from clavel.motion import JerkLimited, timed
    problem = loads_problem(JOB)
    m = design_metrics(problem, DESIGN, ("peak_torque", "rms_torque"))
    robot = robot_of(problem, DESIGN)
    mo = problem.motion
    assert mo is not None
    tr = timed(cycle_path(problem), JerkLimited(mo.speed, mo.acceleration, mo.jerk), 1e-3)
    d = inverse_dynamics(robot, cycle_params(problem, robot), tr.p, tr.v, tr.a)
    tau = d.torque
    assert m["peak_torque"] == pytest.approx(float(np.abs(tau).max()), rel=1e-12)
    # RMS by the rectangle rule on the 1 ms samples: within 1 % of the trapezoidal one.
    rms = float(np.sqrt((tau ** 2).mean(axis=0)).max())
    assert m["rms_torque"] == pytest.approx(rms, rel=1e-2)
    # A heavier payload needs more torque.
    heavier = loads_problem(JOB.replace("payload = 1.0", "payload = 3.0"))
    assert design_metrics(heavier, DESIGN, ("peak_torque",))["peak_torque"] > m["peak_torque"]


def test_cycle_time_is_time_optimal_under_the_motor_torque() -> None:
    """More motor torque gives a shorter cycle, never longer; without a motor limit the cycle is
    the jerk-limited law's, the same for every design."""
    problem = loads_problem(JOB)
    t = design_metrics(problem, DESIGN, ("cycle_time",))["cycle_time"]
    stronger = loads_problem(JOB.replace("motor_peak_torque = 6.0", "motor_peak_torque = 12.0"))
    t2 = design_metrics(stronger, DESIGN, ("cycle_time",))["cycle_time"]
    assert 0 < t2 <= t
    free = loads_problem(JOB.replace("motor_peak_torque = 6.0\n", ""))
    other = np.array([0.15, 0.04, 0.28, 0.85])
    a = design_metrics(free, DESIGN, ("cycle_time",))["cycle_time"]
    b = design_metrics(free, other, ("cycle_time",))["cycle_time"]
    assert a == b and a >= t2


def test_usable_volume_is_the_certified_envelope_volume() -> None:
    problem = loads_problem(JOB.replace('list = ["peak_torque", "cycle_time"]', 'list = ["usable_volume"]'))
    v = design_metrics(problem, DESIGN, ("usable_volume",))["usable_volume"]
    env = an.envelope(robot_of(problem, DESIGN), condition_max=5.0, measure_min=0.05, slabs=8, sectors=8)
    assert v == env.volume and v > 0


def test_the_optimiser_sees_them_for_the_feasible_designs_only() -> None:
    problem = loads_problem(JOB)
    rng = np.random.default_rng(0)
    d = problem.lower + (problem.upper - problem.lower) * rng.random((12, 4))
    d[::3, 3] = 0.30  # forearms too short to reach the region: these fail the screening
    m = Evaluator(problem)(d)
    assert {"peak_torque", "cycle_time"} <= set(m)
    ok = m["feasible"] > 0
    assert ok.any() and (~ok).any()
    assert np.all(np.isfinite(m["peak_torque"][ok])) and np.all(np.isnan(m["peak_torque"][~ok]))
    for k in np.flatnonzero(ok)[:2]:
        assert m["peak_torque"][k] == design_metrics(problem, d[k], ("peak_torque",))["peak_torque"]
    none = per_design_metrics(problem, d, np.zeros(12, dtype=bool))
    assert all(np.isnan(v).all() for v in none.values())


def test_a_sweep_refuses_per_design_objectives() -> None:
    with pytest.raises(ProblemFileError, match="design by design"):
        loads_problem(JOB.replace('method = "nsga2"', 'method = "sweep"'))


def _with_path(tmp_path: Any, name: str, text: str) -> Any:
    """JOB with its [motion] cycle from the path file ``name`` (written beside the job file)."""
    (tmp_path / name).write_text(text)
    job = tmp_path / "job.toml"
    job.write_text(JOB.replace("[motion]\n", f'[motion]\npath = "{name}"\n'))
    return load_problem(job)


# The 25 / 305 / 25 mm cycle centred in JOB's region (z from -680 to -600 mm: centre -640).
CYCLE = [(-152.5, -640.0), (-152.5, -615.0), (152.5, -615.0), (152.5, -640.0), (152.5, -615.0), (-152.5, -615.0),
         (-152.5, -640.0)]
NAMES = ("peak_torque", "rms_torque", "cycle_time")


def test_a_path_file_replaces_the_pick_and_place_cycle(tmp_path: Any) -> None:
    """The pick-and-place cycle written as CSV waypoints gives the built-in cycle's torques and
    time (the same lines, one read from a file); so does the motion stage of a run. A G-code
    program, whose zero is the region's bottom centre, gives what the same moves as waypoints
    in the base frame give."""
    from clavel.design.pipeline import motion_check
    built_in = loads_problem(JOB)
    csv = "x_mm, y_mm, z_mm\n" + "".join(f"{x}, 0, {z}\n" for x, z in CYCLE)
    problem = _with_path(tmp_path, "cycle.csv", csv)
    assert problem.motion is not None and problem.motion.path == str(tmp_path / "cycle.csv")
    a, b = design_metrics(built_in, DESIGN, NAMES), design_metrics(problem, DESIGN, NAMES)
    assert all(np.isfinite(a[k]) for k in NAMES)
    # The waypoints' points equal the built-in cycle's to rounding (2e-16 m), and so do the
    # segments' lengths and breaks, bit for bit: TOPP-RA's grid too (see the G-code below).
    for k in NAMES:
        assert b[k] == pytest.approx(a[k], rel=1e-12), k
    robot = robot_of(problem, DESIGN)
    mine, theirs = motion_check(problem, robot), motion_check(built_in, robot)
    assert mine["ok"] and (mine["ok"], mine["reason"]) == (theirs["ok"], theirs["reason"])
    for k in ("cycle_time", "peak_torque", "rms_torque", "motor_peak_torque", "motor_rms_torque"):
        assert mine[k] == pytest.approx(theirs[k], rel=1e-12), k
    # G-code from the region's bottom centre (z = -680 mm) at 60 m/min, and the same moves as
    # waypoints in the base frame.
    gcode = "G21 G90\n" + "".join(f"G1 X{x} Y0 Z{z + 680.0} F60000\n" for x, z in CYCLE)
    waypoints = "x_mm, y_mm, z_mm, speed_mm_min\n0, 0, -680, 60000\n" + "".join(
        f"{x}, 0, {z}, 60000\n" for x, z in CYCLE)
    from_gcode = _with_path(tmp_path, "cycle.gcode", gcode)
    g = design_metrics(from_gcode, DESIGN, NAMES)
    w = design_metrics(_with_path(tmp_path, "moves.csv", waypoints), DESIGN, NAMES)
    # The two routes' points differ by rounding (1e-16 m: the G-code's zero added), which moves
    # the jerk-limited law's torques by rounding and can move a point of TOPP-RA's 5 mm grid
    # across a segment's end (a segment of 25 mm is 5 grid steps): the time within 1e-4.
    for k in ("peak_torque", "rms_torque"):
        assert np.isfinite(g[k]) and g[k] == pytest.approx(w[k], rel=1e-12), k
    assert np.isfinite(g["cycle_time"]) and g["cycle_time"] == pytest.approx(w["cycle_time"], rel=1e-4)
    assert g["cycle_time"] > a["cycle_time"]  # the move from the zero to the pick point, at 1 m/s
    # The motion stage runs the file's cycle, not the built-in one.
    staged = motion_check(from_gcode, robot)
    assert staged["cycle_time"] > theirs["cycle_time"] * 1.1 and staged["peak_torque"] != theirs["peak_torque"]
    # A Motion made in code that names the file alone: read when the cycle is built.
    import dataclasses
    assert from_gcode.motion is not None
    bare = dataclasses.replace(from_gcode, motion=dataclasses.replace(from_gcode.motion, path_text=None))
    assert design_metrics(bare, DESIGN, NAMES) == g


@pytest.mark.parametrize("name, text, extra, words", [
    ("missing.csv", None, "", "cannot read the path file"),
    ("cycle.txt", "x_mm, y_mm, z_mm\n0, 0, -640\n10, 0, -640\n", "", "neither CSV waypoints"),
    ("cycle.csv", "x_mm, y_mm, z_mm\n0, 0, -640\n0, 0, -640\n", "", "cycle.csv:3: the waypoint repeats"),
    ("cycle.csv", "x_mm, y_mm, z_mm\n0, 0, -640\n10, 0, -640\n", "height = 30.0\n", "height does not apply"),
    ("cycle.gcode", "G1 X10 Y0 Z5 F600\nG5 X0\n", "", "cycle.gcode:2"),
])
def test_a_bad_path_file_is_named_with_the_problem_file_line(tmp_path: Any, name: str, text: Any, extra: str,
                                                          words: str) -> None:
    if text is not None:
        (tmp_path / name).write_text(text)
    job = tmp_path / "job.toml"
    job.write_text(JOB.replace("[motion]\n", f'[motion]\npath = "{name}"\n{extra}'))
    with pytest.raises(ProblemFileError, match="motion") as e:
        load_problem(job)
    assert words in str(e.value)
    key = "height" if extra else "path"
    line = job.read_text().splitlines().index(f"{key} = " + (f'"{name}"' if key == "path" else "30.0")) + 1
    assert f"job.toml:{line}: motion.{key}:" in str(e.value)
