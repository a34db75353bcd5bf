"""Dynamic parameter files: round trips, units, per-leg values, a [dynamics] table in a robot file,
and errors with the file, the line and the key."""

from __future__ import annotations

import numpy as np
import pytest

import clavel
from clavel.motion import DynamicParams, dumps_dynamics, loads_dynamics, loads_robot_with_dynamics
from motion_helpers import preset_params


def test_presets_read_in_si():
    p = preset_params("industrial")
    assert p.upper_arm_com.tolist() == [0.14] * 3
    assert np.allclose(p.upper_arm_inertia, 0.06) and np.allclose(p.motor_inertia, 1.6e-4)
    assert p.moving_mass == pytest.approx(0.9 + 1.0 + 3 * 0.3)
    assert np.allclose(p.reflected_inertia, 625 * 2e-4)


@pytest.mark.parametrize("units", [("mm", "kg"), ("m", "g"), ("m", "kg")])
def test_round_trip(units, as_built):
    _, params = as_built
    back = loads_dynamics(dumps_dynamics(params, *units))
    for k, v in params.as_dict().items():
        assert np.allclose(getattr(back, k), v, rtol=1e-13, atol=0), k


def test_dynamics_in_a_robot_file():
    text = clavel.dumps_robot(clavel.preset("industrial"), ("mm", "deg"), "x") + "\n" + \
        dumps_dynamics(preset_params("industrial"))
    robot, name, params = loads_robot_with_dynamics(text, "robot.toml")
    assert robot == clavel.preset("industrial") and name == "x" and params == params  # noqa: PLR0124
    assert params.gear_ratio.tolist() == [25.0] * 3
    robot, _, none = loads_robot_with_dynamics(clavel.dumps_robot(robot))
    assert none is None


@pytest.mark.parametrize("body, message", [
    ('units = { length = "mm", mass = "kg" }\nupper_arm_mas = 1', r"d.toml:3: dynamics.upper_arm_mas: unknown key; did you mean \"upper_arm_mass\""),
    ('units = { length = "in", mass = "kg" }', r"d.toml:2: dynamics.units.length: the length unit"),
    ('units = { length = "mm", mass = "kg" }\nforearm_split = 1.5', r"d.toml:3: dynamics.forearm_split: forearm_split of leg 1 must be in \[0, 1\]"),
    ('units = { length = "mm", mass = "kg" }\nupper_arm_mass = 2\nupper_arm_com = 100\nupper_arm_inertia = 100',
     r"upper_arm_inertia of leg 1 .* is below upper_arm_mass \* upper_arm_com\^2"),
    ('units = { length = "mm", mass = "kg" }\ngear_ratio = [1, 2]', r"d.toml:3: dynamics.gear_ratio: must be one number for every leg or three"),
    ('units = { length = "mm", mass = "kg" }\nplatform_mass = "heavy"', r"d.toml:3: dynamics.platform_mass: must be a number"),
])
def test_errors_name_the_line_and_the_key(body, message):
    with pytest.raises(clavel.RobotFileError, match=message):
        loads_dynamics("[dynamics]\n" + body + "\n", "d.toml")


def test_constructor_errors():
    with pytest.raises(clavel.InputError, match="gear_ratio of leg 2 must be > 0"):
        DynamicParams(gear_ratio=(1, 0, 1))
    with pytest.raises(clavel.InputError, match="gravity"):
        DynamicParams(gravity=(0, 0))


def test_rigid_rods_and_the_arm_com_vector_in_a_file():
    text = ('[dynamics]\nunits = { length = "mm", mass = "kg" }\nupper_arm_mass = 2.0\n'
            'upper_arm_com = [[140.0, 27.0, 5.0], [140.0, 27.0, 5.0], [150.0, -20.0, 0.0]]\n'
            'upper_arm_inertia = 60000.0\nforearm_mass = 0.6\nforearm_com = 0.5\nforearm_inertia = 40500.0\n')
    p = loads_dynamics(text, "d.toml")
    assert p.rigid_rods and p.forearm_com.tolist() == [0.5] * 3
    assert np.allclose(p.forearm_inertia, 0.6 * 0.9 ** 2 / 12)          # a uniform 900 mm pair, kg m^2
    assert np.allclose(p.upper_arm_com_vector, [[0.14, 0.027, 0.005]] * 2 + [[0.15, -0.02, 0.0]])
    for units in (("mm", "kg"), ("m", "g")):
        back = loads_dynamics(dumps_dynamics(p, *units))
        for k, v in p.as_dict().items():
            assert np.allclose(getattr(back, k), v, rtol=1e-13, atol=0), k
        assert back.rigid_rods
    # Without the rod keys, the two-point model, and a written file has no rod keys.
    assert "forearm_com" not in dumps_dynamics(preset_params("industrial"))
    assert "forearm_split =" not in dumps_dynamics(p)


@pytest.mark.parametrize("body, message", [
    ("forearm_split = 0.5\nforearm_com = 0.5\nforearm_inertia = 1000", r"d.toml:3: dynamics.forearm_split: give "
                                                                      r"forearm_split .* not both"),
    ("forearm_com = 0.5", r"d.toml:3: dynamics.forearm_com: needs forearm_inertia"),
    ("forearm_inertia = 10", r"dynamics.forearm_inertia: needs forearm_com"),
    ("forearm_com = 1.5\nforearm_inertia = 10", r"dynamics.forearm_com: forearm_com of leg 1 must be in \[0, 1\]"),
    ("upper_arm_com = [[1, 2, 3], [1, 2]]", r"dynamics.upper_arm_com: as vectors, must be three 3-vectors"),
])
def test_rod_errors_name_the_line_and_the_key(body, message):
    with pytest.raises(clavel.RobotFileError, match=message):
        loads_dynamics('[dynamics]\nunits = { length = "mm", mass = "kg" }\n' + body + "\n", "d.toml")


def test_the_rods_example_file():
    from pathlib import Path

    from clavel.motion import load_dynamics

    path = Path(__file__).resolve().parents[2] / "examples" / "industrial-rods-dynamics.toml"
    p = load_dynamics(path)
    base = preset_params("industrial")
    b = np.array([leg.forearm for leg in clavel.preset("industrial").legs])
    assert b.tolist() == [0.9] * 3
    assert p.rigid_rods and np.allclose(p.forearm_com, 0.5)
    # as its comments say: 1.5 times a uniform pair's inertia, the arm 27 mm off its line
    assert np.allclose(p.forearm_inertia, 1.5 * p.forearm_mass * b ** 2 / 12, rtol=1e-12)
    assert np.allclose(p.upper_arm_com_vector, [[0.14, 0.027, 0.0]] * 3)
    for k in ("upper_arm_mass", "upper_arm_inertia", "elbow_mass", "forearm_mass", "platform_mass", "payload_mass",
              "motor_inertia", "gearbox_inertia", "gear_ratio", "gravity"):
        assert np.allclose(getattr(p, k), getattr(base, k)), k
