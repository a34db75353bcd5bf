"""Hostile MJCF export arguments: a rod spacing beyond the robot's reach is an InputError (a
model with rods 1e308 m apart was written before)."""

from __future__ import annotations

import pytest

from clavel.cli import main
from clavel.errors import InputError
from clavel.export import to_mjcf


@pytest.mark.parametrize("factor", [1.0 + 1e-9, 1e3, 1e308])
def test_a_spacing_beyond_the_reach_is_an_input_error(industrial, factor):
    robot, params = industrial
    with pytest.raises(InputError, match="spacing must be at most the robot's reach"):
        to_mjcf(robot, params, spacing=robot.reach * factor)


def test_a_spacing_within_the_reach_is_written(industrial):
    robot, params = industrial
    text = to_mjcf(robot, params, spacing=0.5 * robot.reach)
    assert f"{0.5 * robot.reach!r}" in text and text.rstrip().endswith("</mujoco>")


def test_the_command_line_says_so_with_exit_2(capsys):
    assert main(["export", "--format", "mjcf", "--preset", "industrial", "--spacing", "1e308"]) == 2
    assert "spacing must be at most" in capsys.readouterr().err
