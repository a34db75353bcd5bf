"""Hostile arguments to the robot's Python API: numbers past the float range, infinite angles,
malformed Poses, grids too large to count. Each is a clavel error naming the field (never an
OverflowError, "math domain error", IndexError, AttributeError or a Rust panic)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import clavel
from clavel.errors import GeometryError, InputError
from clavel.robot import MAX_GRID_NODES

HUGE = 10**400  # an int no float holds: float(HUGE) is an OverflowError


@pytest.fixture(scope="module")
def robot() -> clavel.Delta:
    return clavel.Delta(0.2, 0.05, 0.3, 0.8)


@pytest.mark.parametrize("field", ["base_radius", "platform_radius", "upper_arm", "forearm"])
def test_a_length_past_the_float_range_is_a_geometry_error_naming_it(field):
    values = {"base_radius": 0.2, "platform_radius": 0.05, "upper_arm": 0.3, "forearm": 0.8, field: HUGE}
    with pytest.raises(GeometryError, match=f"{field} must be a number within the float range") as e:
        clavel.Delta(**values)
    assert e.value.field == field
    assert len(str(e.value)) < 200  # the 400 digits are not printed


def test_leg_angles_past_the_float_range_are_a_geometry_error():
    with pytest.raises(GeometryError) as e:
        clavel.Delta(0.2, 0.05, 0.3, 0.8, [HUGE, 0.0, 1.0])
    assert e.value.field == "leg_angles"


@pytest.mark.parametrize("kw", [{"forearm": HUGE}, {"upper_arm": [0.3, HUGE, 0.3]}, {"zero_offset": HUGE},
                                {"axis_tilt": (HUGE, 0.0)}, {"shoulder_offset": (HUGE, 0.0, 0.0)}],
                         ids=["forearm", "upper_arm", "zero_offset", "axis_tilt", "shoulder_offset"])
def test_as_built_values_past_the_float_range_are_a_geometry_error_naming_the_field(robot, kw):
    (field,) = kw
    with pytest.raises(GeometryError) as e:
        robot.as_built(**kw)
    assert e.value.field == field


@pytest.mark.parametrize("field", ["zero_offset", "axis_tilt"])
@pytest.mark.parametrize("v", [-math.inf, math.inf, math.nan])
def test_as_built_of_a_non_finite_angle_is_a_geometry_error_naming_field_and_leg(robot, field, v):
    value = [0.0, v, 0.0] if field == "zero_offset" else [(0.0, 0.0), (0.0, 0.0), (0.0, v)]
    leg = 2 if field == "zero_offset" else 3
    with pytest.raises(GeometryError, match=f"leg {leg} {field} must be finite") as e:  # "math domain error"
        robot.as_built(**{field: value})
    assert (e.value.field, e.value.leg) == (field, leg)


@pytest.mark.parametrize("kw", [{"elbow_cone": HUGE}, {"platform_cone": [1.0, 1.0, HUGE]},
                                {"actuator": (HUGE, 1.0)}, {"elbow_axis": (0.0, 0.0, HUGE)}],
                         ids=["elbow_cone", "platform_cone", "actuator", "elbow_axis"])
def test_joint_limits_past_the_float_range_are_a_geometry_error(kw):
    with pytest.raises(GeometryError) as e:
        clavel.JointLimits(**kw)
    assert e.value.field in {"elbow_cone", "platform_cone", "actuator_range", "elbow_axis"}


# -- malformed Poses -----------------------------------------------------------------------------
def two_poses(robot):
    return robot.chain(np.array([[0.0, 0.0, -0.7], [0.01, 0.0, -0.7]]))


def malformed(pose, **changes):
    fields = dict(p=pose.p, theta1=pose.theta1, theta2=pose.theta2, theta3=pose.theta3, branch=pose.branch,
                  status=pose.status)
    fields.update(changes)
    return clavel.Pose(**fields)


CALLS = {
    "jacobians": lambda r, pose: r.jacobians(pose),
    "singularity": lambda r, pose: r.singularity(pose),
    "joint_rates": lambda r, pose: r.joint_rates(pose, [0.1, 0.0, 0.0]),
    "platform_force": lambda r, pose: r.platform_force(pose, [0.1, 0.0, 0.0]),
}


def cases(pose):
    return {
        # The case: a Rust panic (PanicException) at arrays.rs:39 before.
        "theta1 of one row": (malformed(pose, theta1=pose.theta1[:1]), "pose.theta1 has shape"),
        "p of one row": (malformed(pose, p=pose.p[:1]), "pose.theta1 has shape"),
        "theta3 of three rows": (malformed(pose, theta3=np.zeros((3, 3))), "pose.theta3 has shape"),
        "p ragged": (malformed(pose, p=[[0.0, 0.0, -0.7], [1.0, 2.0]]), "pose.p must be an array"),
        "p of width 2": (malformed(pose, p=pose.p[:, :2]), r"pose.p must have shape \(..., 3\)"),
        "p a list": (malformed(pose, p=pose.p.tolist()), None),  # AttributeError (.shape) before
        "p of strings": (malformed(pose, p=np.full((2, 3), "x")), "pose.p must be an array of real numbers"),
        "theta1 complex": (malformed(pose, theta1=pose.theta1 + 0j), "pose.theta1 must be an array of real"),
        "status None": (malformed(pose, status=None), "pose.status must be status bytes"),
        "status of three": (malformed(pose, status=np.zeros(3, np.uint8)), "pose.status must be status bytes"),
        "status 300": (malformed(pose, status=np.array([0, 300])), "pose.status must be status bytes"),
    }


@pytest.mark.parametrize("call", sorted(CALLS))
@pytest.mark.parametrize("case", sorted(cases(two_poses(clavel.Delta(0.2, 0.05, 0.3, 0.8)))))
def test_a_malformed_pose_is_an_input_error_naming_the_field(robot, call, case):
    bad, message = cases(two_poses(robot))[case]
    if message is None:  # a list of rows is a fine array: computed as the Pose it copies
        got = CALLS[call](robot, bad)
        want = CALLS[call](robot, two_poses(robot))
        if call == "jacobians":
            got, want = got.direct, want.direct
        elif call == "singularity":
            got, want = got.measure, want.measure
        assert np.array_equal(got, want)
        return
    with pytest.raises(InputError, match=message):
        CALLS[call](robot, bad)


# -- the grid map --------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [2**62, 2**64, MAX_GRID_NODES // 4 + 1])
def test_a_grid_over_the_node_limit_is_an_input_error_naming_it(robot, n):
    # 2**62 wrapped to 0 nodes in the core (count 0 at once); 2**64 was a raw OverflowError.
    with pytest.raises(InputError, match=f"at most {MAX_GRID_NODES} nodes"):
        robot.map_grid((-1.0, 1.0, n), (-1.0, 1.0, 2), (-1.0, 1.0, 2))


def test_a_grid_at_the_node_limit_is_accepted_by_the_check(robot):
    # The node limit is the only bound: a grid just under it passes the check and starts; the
    # progress callback stops it after the first wave (KeyboardInterrupt through the binding).
    class Stop(Exception):
        pass

    def stop(done, total):
        assert total == MAX_GRID_NODES
        raise Stop

    with pytest.raises(Stop):
        robot.map_grid((-1.0, 1.0, MAX_GRID_NODES // 4), (-1.0, 1.0, 2), (-1.0, 1.0, 2), progress=stop)


def test_a_grid_whose_spacing_overflows_is_an_input_error(robot):
    with pytest.raises(InputError, match="spacing"):
        robot.map_grid((-1e308, 1e308, 3), (-1.0, 1.0, 2), (-1.0, 1.0, 2))
