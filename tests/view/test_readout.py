"""The view's readouts are the library's numbers: every field of ik_readout and fk_readout equals
what the public API gives for the same pose (ideal and as-built robots, every branch); an
unreachable target carries the library's own message; the joint-limit margins agree with the
limits' statuses; the marks say what the pose is."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import clavel
from clavel.legs import JointLimits
from clavel.view import readout as ro

ROBOT = clavel.default_robot()
BUILT = ROBOT.as_built(upper_arm=[0.3, 0.302, 0.299], forearm=[0.80, 0.801, 0.797], zero_offset=[0.004, -0.002, 0.0],
                       shoulder_offset=[(0.001, -0.002, 0.0015), None, (0.0, 0.0, -0.003)],
                       axis_tilt=[(0.02, -0.01), (0.0, 0.015), None])


def _api(robot, pose, payload):
    s = robot.singularity(pose)
    return {
        "p": np.asarray(pose.p), "theta1": np.asarray(pose.theta1), "theta2": np.asarray(pose.theta2),
        "theta3": np.asarray(pose.theta3), "branch": int(pose.branch), "det_direct": float(s.det_direct),
        "det_inverse": float(s.det_inverse), "condition": float(s.platform_to_joint_condition),
        "direct_condition": float(s.direct_condition), "direct_sigma_min": float(s.direct_sigma_min),
        "kind": str(s.kind), "leg_measure": np.asarray(s.leg_measure), "measure": float(s.measure),
        "measure_term": str(s.measure_term),
        "torques": np.asarray(robot.joint_torques(pose, [0.0, 0.0, payload * ro.GRAVITY])),
    }


def _same(r: ro.Readout, api: dict) -> None:
    for key, want in api.items():
        got = getattr(r, key)
        if isinstance(want, np.ndarray):
            np.testing.assert_array_equal(got, want, err_msg=key)
        else:
            assert got == want, key


@pytest.mark.parametrize("robot", [ROBOT, BUILT], ids=["ideal", "as-built"])
def test_ik_readouts_are_the_apis_on_every_branch(robot, sample_poses):
    s = sample_poses(robot, 12, min_leg_measure=1e-3)
    for k, p in enumerate(s.p):
        branch = k % 8
        r = ro.ik_readout(robot, p, branch, payload_kg=2.5)
        pose = robot.chain(p, branch)
        assert r.reachable and r.mode == "ik" and r.knees == clavel.branch_name(branch)
        _same(r, _api(robot, pose, 2.5))
        assert r.assembly == robot.assembly_of(pose.theta1, pose.p)
        # The JSON the browser gets carries the same bits.
        d = r.as_dict()
        assert d["theta1"] == [float(x) for x in pose.theta1] and d["condition"] == r.condition


@pytest.mark.parametrize("robot", [ROBOT, BUILT], ids=["ideal", "as-built"])
@pytest.mark.parametrize("assembly", ["below", "above"])
def test_fk_readouts_are_the_apis(robot, assembly, sample_poses):
    s = sample_poses(robot, 8, assembly=assembly)
    for theta in s.theta1:
        r = ro.fk_readout(robot, theta, assembly, payload_kg=1.0)
        pose = robot.fk_chain(theta, assembly)
        assert r.reachable and r.mode == "fk" and r.assembly == assembly
        _same(r, _api(robot, pose, 1.0))


def test_an_unreachable_target_has_the_librarys_message():
    p = [2.0, 0.0, -0.5]
    r = ro.ik_readout(ROBOT, p)
    _, status = ROBOT.ik([p], return_status=True)
    assert not r.reachable and r.status == int(status[0])
    assert r.message == clavel.status.describe(status[0]) == "leg 1: out of reach in the x_1 z_1 plane (too far)"
    assert r.marks == (f"unreachable: {r.message}",) and r.unreachable
    assert r.p is None and r.torques is None
    html = ro.readout_html(r, ("#000000",) * 3)
    assert "unreachable: leg 1: out of reach" in html and "stays at its last pose" in html
    # Motor angles with no assembly: the library's reason too.
    bad = ro.fk_readout(ROBOT, [0.0, 0.0, 3.1])
    _, st = ROBOT.fk([[0.0, 0.0, 3.1]], return_status=True)
    assert not bad.reachable and bad.message == clavel.status.describe(st[0]) and bad.marks[0].startswith("no pose")


def test_singular_and_near_singular_poses_are_marked():
    ext = clavel.analysis.fully_extended(ROBOT)
    r = ro.ik_readout(ROBOT, ext.p, ext.branch)
    assert r.kind == "inverse" and r.near_singularity and r.marks[0].startswith("singular: a leg stretched or folded")
    # Just inside the lower boundary the pose is regular but ill-conditioned.
    near = ro.ik_readout(ROBOT, ext.p + np.array([0, 0, 0.002]), near_condition=5.0)
    assert near.kind == "none" and near.condition > 5.0
    assert near.marks == (f"near a singularity: condition number {near.condition:.3g} above 5",)
    home = ro.ik_readout(ROBOT, clavel.view.home_pose(ROBOT))
    assert home.marks == () and not home.near_singularity and "reachable, regular" in ro.readout_html(home, ("#000",) * 3)


GREEN = "#0a7a0a"  # the colour of the mark "reachable, regular"


def _mark_colours(html: str) -> list[str]:
    return re.findall(r'class="clavel-mark" style="color:(#[0-9a-f]{6})', html)


def test_the_all_legs_stretched_pose_is_not_regular():
    # The pose: 0.02 mm from every leg stretched, cond(J) = 9.97 below the view's bound of
    # 10 (J_theta = eps I), leg measures 0.015. Its measure by the law of cosines in the leg plane
    # (theta3 = pi/2 on the axis): d^2 = a^2 + b^2 + 2 a b cos theta2, d^2 = (R - r)^2 + z^2.
    z = -1.0897
    r = ro.ik_readout(ROBOT, [0.0, 0.0, z])
    assert r.reachable and r.kind == "none" and r.condition < ro.NEAR_CONDITION
    cos2 = (0.15 ** 2 + z * z - 0.3 ** 2 - 0.8 ** 2) / (2 * 0.3 * 0.8)
    assert r.measure == pytest.approx(math.sqrt(1 - cos2 * cos2), abs=1e-9) and r.measure < clavel.MEASURE_MIN
    assert r.near_singularity and len(r.marks) == 1
    assert r.marks[0].startswith("near a singularity: singularity measure 0.015 below 0.05 (leg 1 nearly stretched")
    html = ro.readout_html(r, ("#000",) * 3)
    assert "reachable, regular" not in html and GREEN not in _mark_colours(html) and _mark_colours(html)
    assert "singularity measure (near below 0.05)" in html
    # The motor angles of that pose give the same verdict through the direct kinematics.
    f = ro.fk_readout(ROBOT, r.theta1)
    assert f.kind == "none" and f.near_singularity and f.marks[0].startswith("near a singularity: singularity measure")
    assert f.measure == pytest.approx(r.measure, abs=1e-9)
    # 1 mm higher the pose is regular again: the mark is not "everything near the edge".
    up = ro.ik_readout(ROBOT, [0.0, 0.0, z + 0.001])
    assert up.measure > clavel.MEASURE_MIN and up.marks == ()
    assert GREEN in _mark_colours(ro.readout_html(up, ("#000",) * 3))


def test_forearms_nearly_coplanar_are_marked_by_the_direct_term():
    # Bisect det J_p = 0 on the line p = (0, s, -0.7), knees out, out, in (the golden table's
    # sing-type2-generic for these dimensions), then step 0.1 mm off it: regular, and near a
    # singularity by sigma_min(J_p) while every leg is far from its own.
    knees = ("out", "out", "in")

    def det(s):
        return float(ROBOT.singularity([0.0, s, -0.7], knees).det_direct)

    s_grid = np.linspace(-0.6, 0.6, 241)
    d = np.array([ROBOT.analyse([[0.0, s, -0.7]], knees).det_direct[0] for s in s_grid])
    k = int(np.flatnonzero(np.isfinite(d[:-1]) & np.isfinite(d[1:]) & (np.sign(d[:-1]) != np.sign(d[1:])))[0])
    lo, hi = s_grid[k], s_grid[k + 1]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if det(lo) * det(mid) <= 0 else (mid, hi)
    r = ro.ik_readout(ROBOT, [0.0, lo + 1e-4, -0.7], knees)
    assert r.kind == "none" and r.measure_term == "direct" and r.measure < clavel.MEASURE_MIN
    assert min(r.leg_measure) > clavel.MEASURE_MIN
    assert any(m.startswith("near a singularity: singularity measure") and "forearms nearly coplanar" in m
               for m in r.marks)
    assert "reachable, regular" not in ro.readout_html(r, ("#000",) * 3)


LIMITS = JointLimits(actuator=[(-1.2, 0.4), (-1.2, 0.4), (-1.0, 0.3)], elbow_cone=math.radians(60),
                     platform_cone=math.radians(45))


@pytest.mark.parametrize("base", [ROBOT, BUILT], ids=["ideal", "as-built"])
def test_limit_margins_agree_with_the_limits_statuses(base):
    robot = base.with_limits(LIMITS)
    rng = np.random.default_rng(7)
    p = np.column_stack([rng.uniform(-0.5, 0.5, 3000), rng.uniform(-0.5, 0.5, 3000), rng.uniform(-1.0, -0.2, 3000)])
    free, s_free = base.ik(p, return_status=True)
    _, status = robot.ik(p, return_status=True)
    checked = {True: 0, False: 0}
    for k in np.flatnonzero(s_free == 0):
        m = ro.limit_margins(robot, p[k], free[k])
        smallest = min(m.actuator.min(), m.elbow.min(), m.platform.min())
        if abs(smallest) < 1e-9:
            continue
        assert (smallest > 0) == (status[k] == 0), (p[k], smallest, status[k])
        checked[bool(smallest > 0)] += 1
    assert checked[True] > 100 and checked[False] > 100
    assert ro.limit_margins(base, p[0], free[0]) is None


def test_a_pose_at_a_limit_is_marked_and_a_blocked_target_says_which_limit():
    robot = ROBOT.with_limits(JointLimits(actuator=(-1.2, 0.4)))
    # theta1 of leg 1 within a degree of its upper end: the pose is allowed and marked.
    theta = np.array([0.4 - math.radians(0.5), -0.3, -0.3])
    r = ro.fk_readout(robot, theta)
    assert r.reachable and r.at_limit
    assert any(m.startswith("at a joint limit: leg 1's actuator, 0.50 deg") for m in r.marks)
    beyond = ro.fk_readout(robot, np.array([0.45, -0.3, -0.3]))
    assert not beyond.reachable and beyond.at_limit and beyond.marks[0].startswith("blocked by a joint limit: leg 1")


def test_numbers_in_the_panel_never_read_minus_zero():
    assert ro.fixed(-1e-9, 2) == "0.00" and ro.fmt(-1e-30, 4) == "-1e-30" and ro.fixed(-0.004, 2) == "0.00"
    assert ro.fixed(-0.006, 2) == "-0.01" and ro.fmt(-0.0) == "0"
    html = ro.readout_html(ro.ik_readout(ROBOT, [0.0, 0.0, -0.7]), ("#000",) * 3)
    import re

    text = re.sub(r"<[^>]+>", " ", html)
    assert not re.search(r"-0(\.0+)?(?![\d.]*[1-9])\b", text)


# -- the panel a person reads -------------------------------------------------------------------
# The tests above compare the Readout object (and its JSON) with the API; these read the panel's
# own HTML, as rendered text cell by cell, and compare each leg's row with that leg's values from
# the API, at poses where the legs differ by more than the panel's rounding (so a row showing
# another leg's number fails).

from html.parser import HTMLParser  # noqa: E402


class _Tables(HTMLParser):
    """The text of every cell of every table: tables[k][row][cell]."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[list[list[str]]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _panel_tables(r: ro.Readout) -> tuple[dict[str, list[str]], dict[str, str]]:
    """The angle table as {"leg i": [theta1, theta2, theta3, knee, torque]} (with its header
    checked) and the quantities as {name: text}."""
    parser = _Tables()
    parser.feed(ro.readout_html(r, ("#101010", "#202020", "#303030")))
    angles, quantities = parser.tables
    assert angles[0] == ["", "theta1", "theta2", "theta3", "knee", "torque"]
    legs = {row[0]: row[1:] for row in angles[1:]}
    assert list(legs) == ["leg 1", "leg 2", "leg 3"]
    return legs, {row[0]: row[1] for row in quantities}


def _distinct(values, resolution: float) -> bool:
    v = np.asarray(values, float)
    gaps = np.abs(v[:, None] - v[None, :])[~np.eye(3, dtype=bool)]
    return bool((gaps > 2 * resolution).all())


def _assert_panel_is_the_apis(robot, r: ro.Readout, pose, payload: float) -> int:
    """Every cell of every leg's row against the API's value of that leg; returns how many of
    the columns had three distinguishable legs (rows that a swap would change)."""
    legs, quantities = _panel_tables(r)
    s = robot.singularity(pose)
    tau = np.asarray(robot.joint_torques(pose, [0.0, 0.0, payload * ro.GRAVITY]))
    knees = clavel.branch_name(int(pose.branch))
    columns = [(np.degrees(pose.theta1), 0.005), (np.degrees(pose.theta2), 0.005), (np.degrees(pose.theta3), 0.005),
               (tau, 0.0005)]
    distinct = 0
    for k, (want, half) in enumerate(columns):
        got = np.array([float(legs[f"leg {i + 1}"][k if k < 3 else 4]) for i in range(3)])
        assert np.all(np.abs(got - want) <= half * (1 + 1e-9)), (k, got, want)
        distinct += _distinct(want, half)
    assert [legs[f"leg {i + 1}"][3] for i in range(3)] == list(knees)
    p = np.array([float(x) for x in quantities["platform p (mm)"].split(",")])
    assert np.all(np.abs(p - np.asarray(pose.p) * 1e3) <= 0.05 * (1 + 1e-9))
    measures = np.array([float(x) for x in quantities["leg measures |sin theta2 sin theta3|"].split(",")])
    np.testing.assert_allclose(measures, np.asarray(s.leg_measure), rtol=5e-3)
    np.testing.assert_allclose(float(quantities["det J_p"]), float(s.det_direct), rtol=5e-4)
    np.testing.assert_allclose(float(quantities["det J_theta (m^3)"]), float(s.det_inverse), rtol=5e-4)
    np.testing.assert_allclose(float(quantities["condition number of J"]), float(s.platform_to_joint_condition),
                               rtol=5e-4)
    return distinct


@pytest.mark.parametrize("robot", [ROBOT, BUILT], ids=["ideal", "as-built"])
def test_the_panels_table_shows_each_legs_own_angles_and_torques(robot, sample_poses):
    s = sample_poses(robot, 16, min_leg_measure=1e-2)
    columns_with_distinct_legs = 0
    for k, p in enumerate(s.p):
        branch = (3 * k) % 8  # mixed knees too
        r = ro.ik_readout(robot, p, branch, payload_kg=2.0)
        columns_with_distinct_legs += _assert_panel_is_the_apis(robot, r, robot.chain(p, branch), 2.0)
        r = ro.fk_readout(robot, s.theta1[k], "below", payload_kg=2.0)
        columns_with_distinct_legs += _assert_panel_is_the_apis(robot, r, robot.fk_chain(s.theta1[k]), 2.0)
    # The poses tell the legs apart: in most columns all three legs read differently.
    assert columns_with_distinct_legs >= 0.8 * 4 * 2 * len(s.p)


def test_the_panel_names_the_closest_joint_limit_of_the_right_leg():
    robot = ROBOT.with_limits(JointLimits(actuator=[(-1.2, 0.4), (-1.2, 0.4), (-1.0, 0.3)]))
    for leg in range(3):
        theta = np.array([-0.3, -0.3, -0.3])
        theta[leg] = robot.limits.actuator[leg][1] - math.radians(0.5)
        r = ro.fk_readout(robot, theta)
        _, quantities = _panel_tables(r)
        assert quantities["closest joint limit"] == f"leg {leg + 1} actuator, 0.50 deg"
