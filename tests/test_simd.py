"""Every instruction set the batch kernels are compiled for gives the same bits: the kernels are
dispatched at run time (baseline, AVX2, AVX-512), and each path the machine can run is run here
on the same poses, for every batch call, at one thread and at all cores."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import clavel
from clavel import _core

PATHS = _core.simd_paths()


@pytest.fixture(autouse=True)
def widest_path_after():
    yield
    _core.set_simd(None)
    clavel.set_num_threads(None)


def robots():
    ideal = clavel.default_robot()
    built = ideal.as_built(forearm=[0.8, 0.801, 0.799], zero_offset=[0.001, 0, -0.002],
                           axis_tilt=[(0.01, 0.0), None, None],
                           shoulder_offset=[(0.001, 0.002, 0.0005), None, None])
    # Limits take their own code paths in the kernels (the statuses of violated limits).
    limited = built.with_limits(clavel.JointLimits(actuator=(-0.8, 1.5), elbow_cone=1.4, platform_cone=1.1))
    return {"ideal": ideal, "as built": built, "with limits": limited}


def poses(n: int = 20_000, seed: int = 5):
    """Positions around the workspace, reachable and not, with a few special rows (NaN, the
    axis, far away) and a length that is not a multiple of any vector width."""
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.6, 0.6, n), rng.uniform(-1.2, 0.2, n)])
    special = np.array([[np.nan, 0, -0.7], [0, 0, 0], [0, 0, -0.7], [10, 0, -0.7], [np.inf, 0, 0]])
    return np.concatenate([p, special])[: n + 3]


def outputs(robot, p):
    """Every batch call's result on p, as arrays."""
    theta1, st = robot.ik(p, return_status=True)
    chain = robot.chain(p)
    q, fk_st = robot.fk(np.nan_to_num(theta1), return_status=True)
    a = robot.analyse(p)
    grid = robot.map_grid((-0.4, 0.4, 23), (-0.4, 0.4, 19), (-1.1, -0.3, 17))
    out = {"ik": theta1, "ik status": st, "fk": q, "fk status": fk_st}
    out.update({f"chain {k}": np.asarray(getattr(chain, k)) for k in ("theta1", "theta2", "theta3", "status")})
    for k in ("theta1", "theta2", "theta3", "det_direct", "det_inverse", "condition", "leg_measure_min",
              "measure", "kind_code", "status"):
        out[f"analyse {k}"] = np.asarray(getattr(a, k))
    for f in dataclasses.fields(grid):  # floats by repr, which round-trips them exactly
        v = getattr(grid, f.name)
        out[f"map {f.name}"] = v if isinstance(v, np.ndarray) else repr(v)
    return out


def same_bits(x, y) -> bool:
    if isinstance(x, str):
        return x == y
    x, y = np.asarray(x), np.asarray(y)
    return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()


def test_the_baseline_is_always_there_and_simd_reports_the_path():
    assert PATHS[0] == "baseline"
    for path in PATHS:
        _core.set_simd(path)
        assert _core.SIMD == path
    _core.set_simd(None)
    assert _core.SIMD == PATHS[-1]


def test_a_path_the_processor_lacks_is_an_error_and_changes_nothing():
    _core.set_simd("baseline")
    for path in {"baseline", "avx2", "avx512"} - set(PATHS):
        with pytest.raises(RuntimeError, match="cannot run"):
            _core.set_simd(path)
    with pytest.raises(ValueError, match="unknown"):
        _core.set_simd("sse9")
    assert _core.SIMD == "baseline"


@pytest.mark.parametrize("name", list(robots()))
def test_every_path_gives_the_same_bits(name):
    robot = robots()[name]
    p = poses()
    clavel.set_num_threads(1)
    _core.set_simd("baseline")
    reference = outputs(robot, p)
    assert np.count_nonzero(reference["ik status"] == 0) > 1000  # the poses exercise the kernels
    for threads in (1, None):
        clavel.set_num_threads(threads)
        for path in PATHS:
            _core.set_simd(path)
            got = outputs(robot, p)
            for key, value in reference.items():
                assert same_bits(got[key], value), f"{key} differs on {path}, threads {threads}"


def special_angles(base: float) -> list[float]:
    """Angles at and beyond the sine/cosine polynomial's range, non-finite ones and ordinary
    boundary values; the huge ones congruent to an assembling angle (base + 2 pi k) keep the pose
    assembled, so a lane left to the polynomial shows in the bits of p, not only the status."""
    lim = _core.SIN_COS_POLY_LIMIT
    return [lim, -lim, np.nextafter(lim, np.inf), np.nextafter(-lim, -np.inf), np.nextafter(lim, 0.0),
            2e6, -3.3e15, 1e20, 1e300, np.finfo(float).max, -np.finfo(float).max,
            base + 2 * np.pi * 2e5, base - 2 * np.pi * 1e9, base + 2 * np.pi * 1e15,
            np.inf, -np.inf, np.nan, -0.0, 5e-324, np.pi]


def huge_angle_batches(robot, seed: int = 7):
    """One special angle per chunk of the kernels, in every leg's column and at every lane
    position, the other lanes assembling poses; then rows with several special legs and a
    partial chunk."""
    chunk = _core.BATCH_CHUNK
    rng = np.random.default_rng(seed)
    candidates = rng.uniform(-0.6, 1.2, (20 * chunk, 3))
    bases = candidates[robot.fk(candidates, return_status=True)[1] == 0][:chunk]
    assert len(bases) == chunk
    n_values = len(special_angles(0.0))
    rows = np.tile(bases, (3 * n_values * chunk, 1)).reshape(3, n_values, chunk, chunk, 3)
    for leg in range(3):
        for v in range(n_values):
            for lane in range(chunk):
                rows[leg, v, lane, lane, leg] = special_angles(bases[lane, leg])[v]
    lim = _core.SIN_COS_POLY_LIMIT
    several = np.array([[2e6, 3e7, -4e8], [1e20, np.nan, 0.1], [0.1, np.inf, -1e20],
                        [np.nextafter(lim, np.inf), np.nextafter(lim, np.inf), lim]])
    return np.concatenate([rows.reshape(-1, 3), several, bases[: chunk // 2 + 3]])


def huge_angle_robots():
    """The robots of robots(), and one with cones but an actuator range wide enough for the
    huge angles (so that the handed-over poses reach the cone checks)."""
    out = robots()
    out["cones only"] = out["as built"].with_limits(
        clavel.JointLimits(actuator=(-1e30, 1e30), elbow_cone=1.4, platform_cone=1.1))
    return out


@pytest.mark.parametrize("name", list(huge_angle_robots()))
def test_every_path_hands_huge_angles_of_every_leg_in_every_lane_to_the_scalar_path(name):
    # The batch direct kinematics against the scalar one (fk_chain solves pose by pose, with no
    # batch kernel), bit for bit, on every instruction set: a kernel that ignores a leg or a lane
    # when it picks the poses for the scalar path differs there.
    robot = huge_angle_robots()[name]
    theta = huge_angle_batches(robot)
    lim = _core.SIN_COS_POLY_LIMIT
    handed_over = (np.abs(np.nan_to_num(theta, nan=0.0)) > lim).any(axis=1)
    for assembly in ("below", "above"):
        scalar = robot.fk_chain(theta, assembly)
        assembled = np.count_nonzero((scalar.status == 0) & handed_over)
        # The test must see handed-over poses succeed (their bits, not only their statuses):
        # except where the limits refuse them all (the actuator range (-0.8, 1.5) every huge
        # angle, the cones the poses above).
        if name == "ideal" or name == "as built" or assembly == "below" and name == "cones only":
            assert assembled > 3 * _core.BATCH_CHUNK, (assembly, assembled)
        for threads in (1, None):
            clavel.set_num_threads(threads)
            for path in PATHS:
                _core.set_simd(path)
                p, status = robot.fk(theta, assembly, return_status=True)
                same = (p.view(np.uint64) == scalar.p.view(np.uint64)) | (np.isnan(p) & np.isnan(scalar.p))
                bad = np.flatnonzero((status != scalar.status) | ~same.all(axis=1))
                assert bad.size == 0, (f"{path}, threads {threads}, {assembly}: first rows {bad[:5]} "
                                       f"(lane {bad[0] % _core.BATCH_CHUNK}): {theta[bad[:3]]} "
                                       f"gave {p[bad[:3]]} status {status[bad[:3]]}, scalar {scalar.p[bad[:3]]} "
                                       f"status {scalar.status[bad[:3]]}")
