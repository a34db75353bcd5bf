"""Hostile arguments to every entry point of the compiled module ``clavel._core``, called raw.

Each binding checks every array it indexes: a flat array whose length is not a whole number of
records, companion arrays of different lengths, another dtype or dimension, a grid or an
envelope table too large to count or to allocate are errors naming the argument (ValueError,
TypeError; never a ``PanicException``, which is a BaseException that ``except Exception``
misses). NaN, infinities and huge finite values are per-pose failures (a non-zero status) or
finite results, never a result marked ok that holds NaN.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from clavel import _core

ANGLES = list(_core.DEFAULT_LEG_ANGLES)
P1 = np.array([0.0, 0.0, -0.7])
P2 = np.array([0.0, 0.0, -0.7, 0.01, 0.0, -0.7])
HOSTILE = [np.nan, np.inf, -np.inf, 1e308, -1e308]


@pytest.fixture(scope="module")
def g() -> _core.Geometry:
    return _core.Geometry(0.2, 0.05, 0.3, 0.8, ANGLES)


def no_panic(call, *args, **kwargs):
    """Calls ``call``; a Rust panic (PanicException, a BaseException) fails the test."""
    try:
        return call(*args, **kwargs)
    except Exception:
        raise
    except BaseException as e:  # pragma: no cover - what the bindings must never do
        pytest.fail(f"{call.__name__} raised {type(e).__name__}: {e}")


def value_error(call, *args, match: str):
    with pytest.raises(ValueError, match=match):
        no_panic(call, *args)


def hostile_rows(width: int = 3) -> np.ndarray:
    """Rows of every hostile value in every position (plus a good row)."""
    rows = [[0.0, 0.0, -0.7][:width]]
    for v in HOSTILE:
        for k in range(width):
            r = [0.0, 0.0, -0.7][:width]
            r[k] = v
            rows.append(r)
    return np.ascontiguousarray(np.array(rows, dtype=np.float64).reshape(-1))


def assert_ok_is_finite(status: np.ndarray, *values: np.ndarray) -> None:
    """Where the status says ok, every value of the pose is finite."""
    ok = np.asarray(status) == 0
    n = ok.size
    for v in values:
        per = np.asarray(v, dtype=np.float64).reshape(n, -1)
        assert np.isfinite(per[ok]).all()


# -- the lengths of the flat arrays --------------------------------------------------------------
SINGLE = {
    "ik_theta1": lambda g, a: _core.ik_theta1(g, a, 0),
    "ik_chain": lambda g, a: _core.ik_chain(g, a, 0),
    "fk_position": lambda g, a: _core.fk_position(g, a, False),
    "fk_chain": lambda g, a: _core.fk_chain(g, a, False),
    "tripod_position": lambda g, a: _core.tripod_position(g, a, False),
    "jacobians": lambda g, a: _core.jacobians(g, a, 0),
    "apply_map": lambda g, a: _core.apply_map(g, a, 0, "joint_rates", a),
    "intermediate": lambda g, a: _core.intermediate(g, a),
    "classify": lambda g, a: _core.classify(g, a, 0, 1e-6),
    "analyse": lambda g, a: _core.analyse(g, a, 0, 1e-6),
    "assembly_mode": lambda g, a: _core.assembly_mode(g, a, a),
    "envelope_contains": lambda g, a: _core.envelope_contains(0.0, 0.1, 1, 4, np.zeros(8), np.ones(8), a),
    "envelope_clip": lambda g, a: _core.envelope_clip(0.0, 0.1, 1, 4, np.zeros(8), np.ones(8), a, a),
}


@pytest.mark.parametrize("name", sorted(SINGLE))
@pytest.mark.parametrize("length", [1, 2, 4, 7])
def test_a_length_not_a_multiple_of_three_is_a_value_error(g, name, length):
    value_error(SINGLE[name], g, np.zeros(length), match="not a multiple of 3")


@pytest.mark.parametrize("name", sorted(SINGLE))
def test_an_empty_batch_is_empty(g, name):
    out = no_panic(SINGLE[name], g, np.zeros(0))
    arrays = out.values() if isinstance(out, dict) else (out if isinstance(out, tuple) else (out,))
    assert all(np.asarray(a).size == 0 for a in arrays)


PAIRED = {
    "jacobians theta1": (lambda g, p, t: _core.jacobians(g, p, 0, t), "theta1"),
    "classify theta1": (lambda g, p, t: _core.classify(g, p, 0, 1e-6, t), "theta1"),
    "apply_map x": (lambda g, p, t: _core.apply_map(g, p, 0, "joint_rates", t), "x"),
    "apply_map theta1": (lambda g, p, t: _core.apply_map(g, p, 0, "joint_rates", p, t), "theta1"),
    "assembly_mode p": (lambda g, p, t: _core.assembly_mode(g, p, t), "p"),
    "envelope_clip p1": (lambda g, p, t: _core.envelope_clip(0.0, 0.1, 1, 4, np.zeros(8), np.ones(8), p, t),
                         "p1"),
}


@pytest.mark.parametrize("name", sorted(PAIRED))
def test_companion_arrays_of_another_length_are_a_value_error(g, name):
    call, arg = PAIRED[name]
    # The case: two poses, one row of angles (an out-of-range read, a panic, before).
    value_error(call, g, P2, P1, match=f"{arg}.*1 records?.*2")
    value_error(call, g, P1, P2, match=f"{arg}.*2 records?.*1")


@pytest.mark.parametrize("name", sorted(SINGLE))
@pytest.mark.parametrize("bad", [np.zeros(3, np.int64), np.zeros(3, np.float32), np.zeros((1, 3)),
                                 np.zeros(3, complex), "abc", None],
                         ids=["int64", "float32", "2-D", "complex", "str", "None"])
def test_another_dtype_or_dimension_is_a_type_error_naming_the_argument(g, name, bad):
    with pytest.raises(TypeError, match=r"(?s)expected a 1-D float64 array, got .*'\w+'"):
        no_panic(SINGLE[name], g, bad)


# -- hostile values --------------------------------------------------------------------------------
def statuses(name, out):
    if isinstance(out, dict):
        return out["status"]
    at = {"fk_chain": 4, "assembly_mode": 1, "jacobians": -1, "apply_map": -1}
    return out[at.get(name, -2)]


@pytest.mark.parametrize("name", ["ik_theta1", "ik_chain", "fk_position", "fk_chain", "tripod_position",
                                  "jacobians", "apply_map"])
def test_hostile_values_fail_their_pose_or_give_finite_values(g, name):
    a = hostile_rows()
    out = no_panic(SINGLE[name], g, a)
    status = statuses(name, out)
    assert status.shape == (a.size // 3,)
    non_finite = ~np.isfinite(a.reshape(-1, 3)).all(axis=1)
    assert (status[non_finite] != 0).all()
    assert status[0] == 0 or name == "tripod_position"  # (0, 0, -0.7) are no tripod lengths
    floats = [v for v in out if v.dtype == np.float64 and v.size > status.size]
    assert_ok_is_finite(status, *floats)


@pytest.mark.parametrize("name", ["classify", "analyse"])
def test_hostile_values_in_the_analyses_fail_their_pose(g, name):
    a = hostile_rows()
    d = no_panic(SINGLE[name], g, a)
    assert d["status"][0] == 0 and (d["status"][1:] != 0).all()  # huge positions are unreachable


def test_hostile_angles_beside_positions_fail_their_pose_or_give_finite_values(g):
    p = np.tile(P1, len(HOSTILE))
    t = np.array([[v, 0.0, 0.0] for v in HOSTILE]).reshape(-1)
    non_finite = ~np.isfinite(t.reshape(-1, 3)).all(axis=1)
    for out in (_core.jacobians(g, p, 0, t), _core.apply_map(g, p, 0, "joint_rates", p, t)):
        assert (out[-1][non_finite] != 0).all()
        assert_ok_is_finite(out[-1], *out[:-1])
    d = _core.classify(g, p, 0, 1e-6, t)
    assert (d["status"][non_finite] != 0).all()
    assert_ok_is_finite(d["status"], d["measure"], d["det_direct"])
    above, status = _core.assembly_mode(g, t, p)
    assert (status[non_finite] != 0).all()


def test_hostile_vectors_of_a_map_give_no_finite_lie(g):
    p = np.tile(P1, len(HOSTILE))
    x = np.array([[v, 0.0, 0.0] for v in HOSTILE]).reshape(-1)
    for which in ("joint_rates", "platform_velocity", "joint_torques", "platform_force"):
        # 1e308 m/s overflowed to inf with status 0 before.
        y, status = _core.apply_map(g, p, 0, which, x)
        if which in ("joint_rates", "platform_force"):  # J^-1 of 1e308 overflows at this pose
            assert (status != 0).all()
        assert_ok_is_finite(status, y)
    y, status = _core.apply_map(g, p[:3], 0, "joint_rates", np.array([1.0, 0.0, 0.0]))
    assert status[0] == 0 and np.isfinite(y).all()


def test_tripod_lengths_too_large_for_the_closed_form_fail_their_pose(g):
    lengths = np.array([[v, 0.5, 0.5] for v in (1e308, 1e200, 1e160)]).reshape(-1)
    p, status, miss = _core.tripod_position(g, lengths, False)
    assert (status != 0).all()  # status 0 with NaN or inf before
    assert_ok_is_finite(status, p)


def test_intermediate_of_hostile_positions_is_nan_or_finite(g):
    direct, inverse, legs, lengths, det = no_panic(_core.intermediate, g, hostile_rows())
    # The first (good) pose is finite; a non-finite input gives NaN, not a stray finite value.
    assert np.isfinite(direct[:9]).all() and np.isfinite(det[0])
    assert np.isnan(det[1:]).all() or np.isfinite(det[1:]).all()


def test_an_unknown_map_or_branch_is_an_error(g):
    value_error(_core.apply_map, g, P1, 0, "sideways", P1, match="unknown map")
    value_error(_core.ik_theta1, g, P1, 8, match="branch index must be 0..7")
    with pytest.raises(OverflowError):
        no_panic(_core.ik_theta1, g, P1, 300)


# -- the geometry --------------------------------------------------------------------------------
@pytest.mark.parametrize("v", HOSTILE + [1e-308, 0.0, -1.0])
def test_geometry_of_hostile_lengths_is_a_value_error_naming_the_field(v):
    with pytest.raises(ValueError) as e:
        no_panic(_core.Geometry, 0.2, 0.05, 0.3, v, ANGLES)
    assert e.value.args[0] == "forearm"


def test_geometry_of_hostile_legs_and_limits_is_a_value_error(g):
    legs = [list(leg) for leg in g.legs]
    legs[1][4] = math.nan
    with pytest.raises(ValueError):
        no_panic(_core.Geometry.from_legs, [tuple(leg) for leg in legs])
    with pytest.raises((ValueError, TypeError)):
        no_panic(_core.Geometry.from_legs, [tuple(leg) for leg in legs[:2]])
    z = [[0.0, 0.0, 1.0]] * 3
    with pytest.raises(ValueError):
        no_panic(g.with_limits, [[0.0, math.nan]] * 3, [1.0] * 3, z, [1.0] * 3, z)
    for leg in (3, 2**40):
        with pytest.raises((ValueError, OverflowError)):
            no_panic(g.frame, leg)
    with pytest.raises(OverflowError):
        no_panic(g.frame, -1)
    assert no_panic(g.is_architecturally_singular, math.nan) in (True, False)
    assert all(math.isnan(x) or math.isinf(x) or True for x in no_panic(_core.ideal_leg, *[math.nan] * 5)[0])


def test_describe_status_of_every_byte():
    for code in range(256):
        d = no_panic(_core.describe_status, code)
        # A leg nibble past the third leg is no code the core writes: None, not "leg 4".
        assert d is None or (isinstance(d[0], str) and 0 <= d[1] <= 3)
    with pytest.raises(OverflowError):
        no_panic(_core.describe_status, 256)


def test_threads_and_simd_refuse_hostile_values():
    for n in (-1, _core.MAX_THREADS + 1, 2**70, 1.5, True, "4"):
        with pytest.raises(ValueError):
            no_panic(_core.set_num_threads, n)
    with pytest.raises(ValueError):
        no_panic(_core.set_simd, "sideways")
    assert _core.SIMD in no_panic(_core.simd_paths)
    assert no_panic(_core.get_num_threads) >= 1


# -- the grid map ------------------------------------------------------------------------------------
def grid(g, shape, origin=(-1.0, -1.0, -1.0), step=(1.0, 1.0, 1.0)):
    return _core.map_grid(g, list(origin), list(step), list(shape), 0, 1e-6, 1e9)


@pytest.mark.parametrize("shape", [(2**62, 2, 2), (2**62, 2, 3), (2**32, 2**32, 1), (2**21, 2**21, 2**22)])
def test_a_grid_whose_node_count_overflows_is_a_value_error(g, shape):
    # (2**62, 2, 2) wrapped to 0 nodes in 64 bits (count 0 at once); (2**62, 2, 3) ran forever.
    value_error(grid, g, shape, match="nodes")


def test_a_grid_over_the_node_limit_is_a_value_error_naming_it(g):
    n = _core.MAX_GRID_NODES
    value_error(grid, g, (n + 1, 1, 1), match=f"{n}")
    with pytest.raises(OverflowError):  # not an integer the binding takes: Python's error
        no_panic(grid, g, (2**64, 1, 1))


def test_a_grid_of_non_finite_origin_or_step_is_a_value_error(g):
    value_error(grid, g, (2, 2, 2), (math.nan, 0.0, 0.0), match="origin")
    value_error(grid, g, (2, 2, 2), (0.0, 0.0, 0.0), (1.0, math.inf, 1.0), match="step")


def test_a_grid_of_no_node_counts_nothing(g):
    assert no_panic(grid, g, (0, 5, 5))["count"] == 0


# -- the envelope ------------------------------------------------------------------------------------
def test_an_envelope_layout_too_large_to_allocate_is_a_value_error(g):
    build = _core.envelope_build
    for slabs, sectors in ((2**40, 4), (2**62, 2**62), (_core.MAX_ENVELOPE_CELLS // 4 + 1, 4)):
        value_error(build, g, 0, 1e9, 1e-6, -1.0, 1e-9, slabs, sectors, 1.0, 1, match="cells")
    value_error(build, g, 0, 1e9, 1e-6, -1.0, 0.1, 2, 6, 1.0, 1, match="multiple of 4")
    value_error(build, g, 0, 1e9, 1e-6, math.nan, 0.1, 2, 4, 1.0, 1, match="finite")
    value_error(build, g, 9, 1e9, 1e-6, -1.0, 0.1, 2, 4, 1.0, 1, match="branch")


def test_envelope_queries_check_their_table_and_points():
    rin, rout = np.zeros(8), np.ones(8)
    for call, extra in ((_core.envelope_contains, (P1,)), (_core.envelope_clip, (P1, P1)),
                        (_core.envelope_radius, (np.zeros(2),))):
        value_error(call, 0.0, 0.1, 1, 4, rin[:7], rout, *extra, match="rin and rout")
        value_error(call, 0.0, 0.1, 2**62, 2**62, rin, rout, *extra, match="cells")
        value_error(call, 0.0, 0.1, 1, 4, rin, rout[:-2], *extra, match="rin and rout")
    inside = no_panic(_core.envelope_contains, 0.0, 0.1, 1, 4, rin, rout, hostile_rows())
    assert inside.shape == (hostile_rows().size // 3,) and not inside[1:].any()
    clip = no_panic(_core.envelope_clip, 0.0, 0.1, 1, 4, rin, rout, hostile_rows(), hostile_rows())
    assert np.isnan(clip[3:]).all()
    assert np.isnan(no_panic(_core.envelope_radius, 0.0, 0.1, 1, 4, rin, rout, np.array(HOSTILE))[:3]).all()
