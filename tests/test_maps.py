"""Delta.analyse and Delta.map_grid: the kernels against the per-pose calls, threads against one
thread, and the streamed summary against the nodes evaluated one by one."""

from __future__ import annotations

import numpy as np
import pytest

import clavel


@pytest.fixture
def robot():
    return clavel.default_robot()


def nodes(x, y, z):
    axes = [np.linspace(lo, hi, n) for lo, hi, n in (x, y, z)]
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.stack([xx, yy, zz], axis=-1).reshape(-1, 3)


def test_analyse_equals_chain_jacobians_and_singularity(robot):
    rng = np.random.default_rng(3)
    p = rng.uniform([-1, -1, -1.2], [1, 1, 0.3], (3000, 3))
    a = robot.analyse(p)
    pose = robot.chain(p)
    s = robot.singularity(p)
    ok = a.status == 0
    assert np.array_equal(a.status, pose.status) and 0.2 < ok.mean() < 0.9
    for name in ("theta1", "theta2", "theta3"):
        assert np.array_equal(getattr(a, name)[ok], getattr(pose, name)[ok])
    assert np.array_equal(a.det_direct[ok], s.det_direct[ok])
    assert np.array_equal(a.condition[ok], s.platform_to_joint_condition[ok])
    assert np.array_equal(a.measure, s.measure, equal_nan=True) and np.isnan(a.measure[~ok]).all()
    assert np.array_equal(a.near_singular, s.measure < clavel.MEASURE_MIN) and a.near_singular.any()
    assert np.array_equal(a.kind[ok], s.kind[ok])
    assert np.all(a.kind[~ok] == "not computed") and np.all(np.isnan(a.theta1[~ok]))
    # The codes behind the names: 0 none, 1 inverse, 2 direct, 3 combined, 255 failed.
    names = np.array(["none", "inverse", "direct", "combined"])
    assert a.kind_code.dtype == np.uint8 and np.all(a.kind_code[~ok] == 255)
    assert np.array_equal(names[a.kind_code[ok]], s.kind[ok])
    one = robot.analyse(p[np.flatnonzero(ok)[0]])
    assert isinstance(one.kind, np.ndarray) and one.kind.shape == () and one.kind == s.kind[ok][0]


def test_threads_give_the_same_bits(robot):
    rng = np.random.default_rng(4)
    p = rng.uniform([-1, -1, -1.2], [1, 1, 0.3], (50_000, 3))
    try:
        clavel.set_num_threads(1)
        one = robot.analyse(p), robot.ik(p, return_status=True)[0]
        clavel.set_num_threads(None)
        assert clavel.get_num_threads() >= 1
        many = robot.analyse(p), robot.ik(p, return_status=True)[0]
    finally:
        clavel.set_num_threads(None)
    assert np.array_equal(one[0].condition, many[0].condition, equal_nan=True)
    assert np.array_equal(one[1], many[1], equal_nan=True)
    with pytest.raises(clavel.InputError):
        clavel.set_num_threads(0)


def test_map_grid_summary_equals_the_nodes_one_by_one(robot):
    x, y, z = (-1.1, 1.1, 41), (-1.0, 1.0, 37), (-1.3, 0.5, 31)
    s = robot.map_grid(x, y, z, condition_max=4.0)
    p = nodes(x, y, z)
    a = robot.analyse(p)
    ok = a.status == 0
    assert s.count == len(p) and s.reachable == ok.sum()
    assert s.usable == np.count_nonzero(a.condition[ok] <= 4.0)
    assert np.allclose(s.reachable_box[0], p[ok].min(0)) and np.allclose(s.reachable_box[1], p[ok].max(0))
    usable = p[ok][a.condition[ok] <= 4.0]
    assert np.allclose(s.usable_box[0], usable.min(0)) and np.allclose(s.usable_box[1], usable.max(0))
    assert s.condition_range == (a.condition[ok].min(), a.condition[ok].max())
    assert s.measure_range == (a.measure[ok].min(), a.measure[ok].max())
    assert s.near_singular == np.count_nonzero(a.measure[ok] < clavel.MEASURE_MIN) > 0
    assert s.by_kind["none"] == np.count_nonzero(a.kind == "none")
    assert sum(s.by_status.values()) == s.count
    cell = (2.2 / 40) * (2.0 / 36) * (1.8 / 30)
    assert s.volume == pytest.approx(ok.sum() * cell)
    assert s.condition_histogram.sum() == s.reachable


def test_map_grid_reports_progress_and_rejects_bad_grids(robot):
    calls = []
    robot.map_grid((-1, 1, 64), (-1, 1, 64), (-1.2, 0.0, 64), progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (64 ** 3, 64 ** 3)
    assert all(a[0] < b[0] for a, b in zip(calls, calls[1:]))
    for bad in [dict(x=(-1, 1, 0)), dict(x=(1, -1, 5)), dict(x=(-1, 1)), dict(condition_max=0.5)]:
        kwargs = dict(x=(-1, 1, 5), y=(-1, 1, 5), z=(-1, 0, 5))
        kwargs.update(bad)
        with pytest.raises(clavel.InputError):
            robot.map_grid(**kwargs)


def test_a_grid_with_a_single_node_axis_has_no_volume(robot):
    s = robot.map_grid((-0.5, 0.5, 51), (0.0, 0.0, 1), (-1.2, -0.4, 41))
    assert s.reachable > 0 and np.isnan(s.cell_volume)
    with pytest.raises(clavel.InputError):
        s.volume
    with pytest.raises(clavel.InputError):
        s.usable_volume


def test_assembly_of_a_batch_marks_the_poses_without_assembly():
    robot = clavel.Delta(0.2, 0.05, 0.3, 0.35)
    theta = robot.ik([0.0, 0.0, -0.3])
    t = np.array([[0.0, 0.0, 3.0], theta])
    p = np.array([[0.0, 0.0, -0.3]] * 2)
    with pytest.raises(clavel.AssemblyError):
        robot.assembly_of(t[0], p[0])
    names, status = robot.assembly_of(t, p, return_status=True)
    assert list(names) == ["not computed", robot.assembly_of(t[1], p[1])] and status[0] != 0 and status[1] == 0
    with pytest.warns(clavel.BatchFailureWarning):
        robot.assembly_of(t, p)


def test_status_helpers_and_inputs_reject_what_is_not_theirs(robot):
    for bad in (300, -1, 2.5):
        with pytest.raises(clavel.InputError):
            clavel.status.describe(bad)
    with pytest.raises(clavel.InputError):
        clavel.status.leg([0, 256])
    assert clavel.status.leg(0x25) == 2 and clavel.status.reason(0x25) == 5
    for bad in (["0", "0", "-0.7"], [True, False, True]):
        with pytest.raises(clavel.InputError):
            robot.ik(bad)
