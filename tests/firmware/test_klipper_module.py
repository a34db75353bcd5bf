"""The Klipper kinematics module (firmware/klipper) without Klipper: firmware/klipper/install.sh
installs it into a stand-in checkout whose klippy/chelper holds the harness's own Klipper
headers (tests/firmware/klipper_api), and the klippy parts the module imports are stubs
(tests/firmware/klippy_stub.py).

What is asserted:
- the stepper callback, called as Klipper's iterative solver calls it (a move's start position,
  axes ratios, start velocity and half acceleration, at a move time), gives the Python API's arm
  angles (``Delta.ik`` at ``klipper_position_mm_to_p`` of the move's position, knee out) bit
  for bit, on every example printer and robot file, as-built legs and joint limits included;
- the module reads a printer.cfg's stock options (and the as-built ones) into the robot
  ``from_klipper`` reads, and its calc_position is the Python API's direct kinematics;
- check_move's speed and acceleration keep every arm's rate and acceleration within the limits,
  checked against central finite differences of the Python API's inverse kinematics along the
  move, and the limits are reached (not merely respected);
- a move leaving the certified envelope is refused, one inside it accepted;
- a position a leg cannot reach holds the stepper and shuts the printer down with a message.
"""

from __future__ import annotations

import filecmp
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from clavel.analysis.envelope import envelope
from clavel.firmware.klipper import from_klipper, klipper_position_mm_to_p, p_to_klipper_position_mm, read_klipper
from clavel.robot import Delta
from clavel.robotfile import load_robot

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
FIRMWARE = REPO / "firmware" / "klipper"
API = HERE / "klipper_api"
def _is_robot_file(path: Path) -> bool:
    """Whether examples/ holds a robot there (not a design job, a dynamics or tolerance file)."""
    from clavel.errors import ClavelError
    from clavel.robotfile import load_robot_file

    try:
        load_robot_file(path)
    except ClavelError:
        return False
    return True


EXAMPLES = sorted(p for p in (REPO / "examples").iterdir()
                  if p.suffix in (".toml", ".cfg", ".yaml", ".txt") and _is_robot_file(p))
KLIPPER_CFG = REPO / "examples" / "klipper-printer.cfg"

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("CC", "gcc")) is None or shutil.which("cargo") is None,
                                reason="the Klipper module's harness needs gcc and cargo")

sys.path.insert(0, str(HERE))
import klippy_stub  # noqa: E402


def make_checkout(root: Path) -> Path:
    """A stand-in Klipper checkout: klippy/chelper with the harness's headers, klippy/kinematics."""
    chelper = root / "klippy" / "chelper"
    chelper.mkdir(parents=True)
    (root / "klippy" / "kinematics").mkdir()
    for name in ("compiler.h", "itersolve.h", "trapq.h"):
        shutil.copy(API / name, chelper / name)
    return root


def install(root: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["sh", str(FIRMWARE / "install.sh"), str(root)], capture_output=True, text=True,
                          timeout=900)


@pytest.fixture(scope="module")
def checkout(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = make_checkout(tmp_path_factory.mktemp("klipper"))
    res = install(root)
    assert res.returncode == 0, res.stdout + res.stderr
    return root


@pytest.fixture(scope="module")
def helper(checkout: Path) -> tuple[Any, Any]:
    return klippy_stub.harness(str(checkout / "klippy" / "chelper" / "clavel" / "clavel_rotary_delta.so"))


@pytest.fixture(scope="module")
def module(checkout: Path, helper: tuple[Any, Any]) -> Any:
    klippy_stub.install_modules(helper[0])
    path = checkout / "klippy" / "kinematics" / "clavel_rotary_delta.py"
    spec = importlib.util.spec_from_file_location("clavel_rotary_delta", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def legs42(robot: Delta) -> list[float]:
    out: list[float] = []
    for leg in robot.legs:
        out += [*leg.shoulder, *leg.axis, *leg.zero_direction, leg.upper_arm, leg.forearm, *leg.platform_joint]
    return [float(v) for v in out]


def limits30(robot: Delta) -> list[float] | None:
    """The robot's joint limits as the core takes them (JointLimits._core), as 30 numbers."""
    lim = robot.limits
    if lim is None:
        return None
    actuator, elbow, elbow_axis, platform, platform_axis = lim._core
    parts = [actuator, elbow, elbow_axis, platform, platform_axis]
    return [float(v) for part in parts for v in np.asarray(part, float).ravel()]


def ik1(robot: Delta, p: Any) -> tuple[np.ndarray, bool]:
    """The Python API's knee-out angles at one pose, and whether it has them (a batch of one,
    which reports a status instead of raising)."""
    theta, status = robot.ik(np.asarray(p, float)[None, :], "out", return_status=True)
    return theta[0], bool(status[0] == 0)


def reachable_poses(robot: Delta, n: int, seed: int) -> np.ndarray:
    """n poses (clavel's frame, m) the robot reaches knee out, from actuated angles."""
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    for _ in range(100):
        if len(out) == n:
            break
        p, status = robot.fk(rng.uniform(-1.5, 1.0, (64, 3)), return_status=True)
        for q in p[status == 0]:
            if len(out) < n and ik1(robot, q)[1]:
                out.append(q)
    assert len(out) == n
    return np.array(out)


def move_position(start: np.ndarray, axes_r: np.ndarray, start_v: float, half_accel: float, t: float) -> np.ndarray:
    """The move's position at t, the same operations as the callback."""
    d = (start_v + half_accel * t) * t
    return np.array([start[0] + axes_r[0] * d, start[1] + axes_r[1] * d, start[2] + axes_r[2] * d])


def height_of(path: Path) -> float:
    return from_klipper(read_klipper(path)).shoulder_height_mm if path.suffix == ".cfg" else 412.9


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_callback_is_the_python_api_bit_for_bit(helper: tuple[Any, Any], path: Path) -> None:
    ffi, lib = helper
    robot = load_robot(path)
    h = height_of(path)
    lim = limits30(robot)
    legs = ffi.new("double[42]", legs42(robot))
    limits = ffi.NULL if lim is None else ffi.new("double[30]", lim)
    sks = [ffi.gc(lib.clavel_rotary_delta_stepper_alloc(legs, limits, i, h, 1000.0), lib.free) for i in range(3)]
    assert all(sk != ffi.NULL for sk in sks)
    poses = reachable_poses(robot, 12, seed=19)
    checked = 0
    for a, b in zip(poses[:-1], poses[1:]):
        start, end = p_to_klipper_position_mm(a, h), p_to_klipper_position_mm(b, h)
        length = float(np.linalg.norm(end - start))
        axes_r = (end - start) / length
        start_v, accel = 20.0, 3000.0  # mm/s, mm/s^2: the move reaches `end` at move_t
        move_t = (-start_v + math.sqrt(start_v ** 2 + 2 * accel * length)) / accel
        for t in np.linspace(0.0, move_t, 7):
            c = move_position(start, axes_r, start_v, 0.5 * accel, float(t))
            want, ok = ik1(robot, klipper_position_mm_to_p(c, h))
            before = sum(lib.clavel_rotary_delta_stepper_failures(sk, ffi.NULL) for sk in sks)
            got = [klippy_stub.calc_position(ffi, sk, start, axes_r, start_v, 0.5 * accel, float(t), move_t)
                   for sk in sks]
            failed = sum(lib.clavel_rotary_delta_stepper_failures(sk, ffi.NULL) for sk in sks) - before
            if ok:
                assert got == [float(v) for v in want], (path.name, c)
                assert failed == 0
                checked += 1
            else:  # a joint limit on the way between two poses: some leg refuses it
                assert failed >= 1, (path.name, c)
    assert checked >= 50


def test_unreachable_position_holds_the_stepper_and_is_counted(helper: tuple[Any, Any]) -> None:
    ffi, lib = helper
    robot, h = from_klipper(KLIPPER_CFG)
    sk = ffi.gc(lib.clavel_rotary_delta_stepper_alloc(ffi.new("double[42]", legs42(robot)), ffi.NULL, 0, h, 1000.0),
                lib.free)
    sk.commanded_pos = 0.125
    far = [0.0, 0.0, -2000.0]  # 2.4 m below the shoulders: beyond every leg's reach
    assert klippy_stub.calc_position(ffi, sk, far, (0, 0, 0), 0.0, 0.0, 0.5) == 0.125
    nan = [float("nan"), 0.0, 100.0]
    assert klippy_stub.calc_position(ffi, sk, nan, (0, 0, 0), 0.0, 0.0, 0.5) == 0.125
    last = ffi.new("int *")
    assert lib.clavel_rotary_delta_stepper_failures(sk, last) == 2
    assert last[0] == 5  # CLAVEL_BAD_INPUT, the NaN's
    # A bad geometry or leg gives no kinematics.
    bad = legs42(robot)
    bad[9] = -1.0  # a negative upper arm
    assert lib.clavel_rotary_delta_stepper_alloc(ffi.new("double[42]", bad), ffi.NULL, 0, h, 1000.0) == ffi.NULL
    assert lib.clavel_rotary_delta_stepper_alloc(ffi.new("double[42]", legs42(robot)), ffi.NULL, 3, h,
                                                 1000.0) == ffi.NULL


# -- the klippy module ----------------------------------------------------------------------------------
def cfg_sections(path: Path) -> dict[str, dict[str, str]]:
    """The printer.cfg's sections as text options, plus the pins' sections' position_endstop."""
    import configparser
    parser = configparser.RawConfigParser(inline_comment_prefixes=("#", ";"))
    parser.read(path)
    sections = {s: {k: v.strip() for k, v in parser.items(s)} for s in parser.sections()}
    sections["stepper_a"].setdefault("position_endstop", "252")
    return sections


def kinematics(module: Any, sections: dict[str, dict[str, str]], max_velocity: float = 300.0,
               max_accel: float = 3000.0) -> tuple[Any, klippy_stub.Printer, klippy_stub.Toolhead]:
    printer = klippy_stub.Printer()
    toolhead = klippy_stub.Toolhead(max_velocity, max_accel)
    config = klippy_stub.Config({k: dict(v) for k, v in sections.items()}, printer)
    kin = module.ClavelRotaryDeltaKinematics(toolhead, config)
    return kin, printer, toolhead


def homed(kin: Any) -> Any:
    kin.set_position(list(kin.home_position), "xyz")
    return kin


def test_module_reads_the_stock_options_as_from_klipper(module: Any) -> None:
    kin, _, _ = kinematics(module, cfg_sections(KLIPPER_CFG))
    robot, h = from_klipper(KLIPPER_CFG)
    assert kin.shoulder_height == h
    assert kin.legs == legs42(robot)  # the default angles: the library's legs, bit for bit
    poses = reachable_poses(robot, 20, seed=7)
    for p in poses:
        c = p_to_klipper_position_mm(p, h)
        want, ok = ik1(robot, klipper_position_mm_to_p(c, h))
        assert ok
        got = [kin.leg_angle(i, c) for i in range(3)]
        assert got == [float(v) for v in want]  # the same robot and frame: bit for bit
        # calc_position: the direct kinematics, in Klipper's frame
        pos = kin.calc_position({f"stepper_{s}": v for s, v in zip("abc", want)})
        assert np.allclose(pos, c, rtol=0, atol=1e-9)


def test_module_reads_other_stepper_angles_and_arms(module: Any) -> None:
    """Stepper angles of its own and per-stepper arms: from_klipper's robot as built, to an ulp
    (the module's sine and cosine are Python's, the core's libm's)."""
    text = KLIPPER_CFG.read_text().replace("[stepper_c]", "[stepper_c]\nangle: 271.5\nlower_arm_length: 321.25")
    sections = cfg_sections(KLIPPER_CFG)
    sections["stepper_c"].update(angle="271.5", lower_arm_length="321.25")
    kin, _, _ = kinematics(module, sections)
    robot, h = from_klipper(text)
    assert not robot.is_ideal
    assert np.allclose(kin.legs, legs42(robot), rtol=1e-15, atol=1e-17)
    for p in reachable_poses(robot, 20, seed=5):
        got = [kin.leg_angle(i, p_to_klipper_position_mm(p, h)) for i in range(3)]
        assert np.allclose(got, robot.ik(p, "out"), rtol=0, atol=1e-13)


def test_module_reads_as_built_options(module: Any) -> None:
    """A robot as built written as the module's per-stepper options (Klipper's frame, mm) reads
    back as its legs, and the angles are its Python API angles."""
    robot = load_robot(REPO / "examples" / "as-built.toml").without_limits()
    h = 900.0
    sections = {"printer": {"kinematics": "clavel_rotary_delta", "shoulder_radius": "150",
                            "shoulder_height": repr(h)}}
    rot = np.array([[math.sqrt(3) / 2, -0.5, 0], [0.5, math.sqrt(3) / 2, 0], [0, 0, 1]])
    for s, leg in zip("abc", robot.legs):
        vec = lambda v: ", ".join(repr(float(x)) for x in v)  # noqa: E731
        sections[f"stepper_{s}"] = {
            "upper_arm_length": repr(leg.upper_arm * 1000), "lower_arm_length": repr(leg.forearm * 1000),
            "shoulder": vec(p_to_klipper_position_mm(leg.shoulder, h)), "axis": vec(rot @ leg.axis),
            "zero_direction": vec(rot @ leg.zero_direction),
            "platform_joint": vec(rot @ (1000 * np.asarray(leg.platform_joint))), "position_endstop": "100"}
    kin, _, _ = kinematics(module, sections)
    assert np.allclose(kin.legs, legs42(robot), rtol=1e-14, atol=1e-15)
    for p in reachable_poses(robot, 20, seed=3):
        got = [kin.leg_angle(i, p_to_klipper_position_mm(p, h)) for i in range(3)]
        assert np.allclose(got, robot.ik(p, "out"), rtol=0, atol=1e-11)


def test_arm_angle_ranges_are_joint_limits(module: Any) -> None:
    """min_angle / max_angle (degrees): a position needing an arm angle outside its range is a
    joint limit, inside it the angle of the robot without limits."""
    sections = cfg_sections(KLIPPER_CFG)
    sections["stepper_b"].update(min_angle="-30", max_angle="60")
    kin, _, _ = kinematics(module, sections)
    robot, h = from_klipper(KLIPPER_CFG)
    checked = {"inside": 0, "outside": 0}
    for p in reachable_poses(robot, 40, seed=11):
        c = p_to_klipper_position_mm(p, h)
        want = robot.ik(p, "out")[1]
        if -math.pi / 6 < want < math.pi / 3:
            assert kin.leg_angle(1, c) == pytest.approx(want, abs=1e-13)
            checked["inside"] += 1
        elif want < -math.pi / 6 - 1e-9:
            with pytest.raises(module.error, match="stepper_b.*outside a joint limit"):
                kin.leg_angle(1, c)
            checked["outside"] += 1
    assert min(checked.values()) >= 3
    sections["stepper_b"].update(min_angle="60")
    with pytest.raises(klippy_stub.ConfigError, match="min_angle must be below max_angle"):
        kinematics(module, sections)


def test_bad_options_are_config_errors(module: Any, tmp_path: Path) -> None:
    sections = cfg_sections(KLIPPER_CFG)
    sections["stepper_b"]["axis"] = "1, 0"
    with pytest.raises(klippy_stub.ConfigError, match="axis.*stepper_b.*three numbers"):
        kinematics(module, sections)
    sections = cfg_sections(KLIPPER_CFG)
    sections["stepper_b"]["zero_direction"] = "0, 0, 0"
    with pytest.raises(klippy_stub.ConfigError, match="not a robot clavel can build"):
        kinematics(module, sections)
    sections = cfg_sections(KLIPPER_CFG)
    sections["printer"]["clavel_envelope"] = str(KLIPPER_CFG)
    with pytest.raises(klippy_stub.ConfigError, match="clavel_envelope"):
        kinematics(module, sections)
    # A table whose arrays do not fit its layout (one slab more than it holds).
    robot, _ = from_klipper(KLIPPER_CFG)
    data = envelope(robot, slabs=8, sectors=8, max_level=0).to_dict()
    data["slabs"] += 1
    bad = tmp_path / "bad-envelope.json"
    bad.write_text(json.dumps(data))
    sections = cfg_sections(KLIPPER_CFG)
    sections["printer"]["clavel_envelope"] = str(bad)
    with pytest.raises(klippy_stub.ConfigError, match="does not fit its layout"):
        kinematics(module, sections)
    with pytest.raises(module.error, match="install.sh"):
        module.get_helper("/nonexistent/clavel_rotary_delta.so")


def test_without_its_options_check_move_plans_as_stock(module: Any) -> None:
    """No joint limits, no envelope: a horizontal move keeps its speed and acceleration, a move
    in z gets max_z_velocity, one past the stock radius is refused, one before homing too."""
    sections = cfg_sections(KLIPPER_CFG)
    sections["printer"]["max_z_velocity"] = "50"
    kin, printer, toolhead = kinematics(module, sections)
    with pytest.raises(klippy_stub.CommandError, match="Must home first"):
        kin.check_move(klippy_stub.Move((0, 0, 100), (10, 0, 100), 200, toolhead, printer))
    homed(kin)
    m = klippy_stub.Move((0, 0, 100), (40, 30, 100), 200, toolhead, printer)
    kin.check_move(m)
    assert (m.max_cruise_v2, m.accel) == (200.0 ** 2, 3000.0)
    m = klippy_stub.Move((0, 0, 100), (0, 0, 120), 200, toolhead, printer)
    kin.check_move(m)
    assert (m.max_cruise_v2, m.accel) == (50.0 ** 2, 3000.0)
    with pytest.raises(klippy_stub.CommandError, match="out of range"):
        kin.check_move(klippy_stub.Move((0, 0, 100), (250, 0, 100), 200, toolhead, printer))


def finite_differences(robot: Delta, h_mm: float, start: np.ndarray, end: np.ndarray, n: int,
                       step: float) -> tuple[np.ndarray, np.ndarray]:
    """d theta / ds and d2 theta / ds2 (s in mm along the move) at n points of the move, by
    central differences of the Python API's inverse kinematics."""
    u = (end - start) / np.linalg.norm(end - start)
    length = float(np.linalg.norm(end - start))
    s = np.linspace(step, length - step, n)
    pts = start[None, :] + s[:, None] * u[None, :]
    ik = lambda q: robot.ik(klipper_position_mm_to_p(q, h_mm), "out")  # noqa: E731
    t0, tp, tm = ik(pts), ik(pts + step * u), ik(pts - step * u)
    return (tp - tm) / (2 * step), (tp - 2 * t0 + tm) / step ** 2


def test_check_move_keeps_joint_rates_and_accelerations_within_limits(module: Any) -> None:
    omega, alpha = 1.5, 40.0  # rad/s, rad/s^2
    sections = cfg_sections(KLIPPER_CFG)
    sections["printer"].update(max_joint_velocity=repr(omega), max_joint_accel=repr(alpha))
    kin, printer, toolhead = kinematics(module, sections, max_velocity=2000.0, max_accel=50000.0)
    homed(kin)
    robot, h = from_klipper(KLIPPER_CFG)
    moves = [((-60.0, -40.0, 80.0), (70.0, 50.0, 120.0)), ((0.0, 80.0, 60.0), (0.0, -80.0, 60.0)),
             ((30.0, -20.0, 40.0), (-30.0, 25.0, 150.0))]
    # The way down from home is limited too; the homing move (ending at home) is not.
    home = kin.home_position
    m = klippy_stub.Move(home, (home[0], home[1], 100.0), 2000.0, toolhead, printer)
    kin.check_move(m)
    assert m.max_cruise_v2 < 2000.0 ** 2 and m.accel < 50000.0
    m = klippy_stub.Move((home[0], home[1], -1.0), home, 50.0, toolhead, printer)
    kin.check_move(m)
    assert (m.max_cruise_v2, m.accel) == (50.0 ** 2, 50000.0)
    for a, b in moves:
        m = klippy_stub.Move(a, b, 2000.0, toolhead, printer)
        kin.check_move(m)
        v, acc = math.sqrt(m.max_cruise_v2), m.accel
        assert v < 2000.0 and acc < 50000.0  # both limits bind on these moves
        d1, d2 = finite_differences(robot, h, np.array(a), np.array(b), 801, 1e-3)
        rate = np.abs(d1).max(axis=0) * v
        assert rate.max() <= omega * (1 + 1e-6)
        # Tight: the busiest arm reaches the rate limit, or the acceleration's share binds.
        joint_acc = np.abs(d1) * acc + np.abs(d2) * v * v
        assert joint_acc.max() <= alpha * (1 + 1e-6)
        assert rate.max() >= 0.98 * omega or (np.abs(d2) * v * v).max() >= 0.98 * alpha / 2
        assert (np.abs(d1) * acc).max() >= 0.98 * alpha / 2


def test_check_move_refuses_a_move_leaving_the_certified_envelope(module: Any, tmp_path: Path) -> None:
    robot, h = from_klipper(KLIPPER_CFG)
    env = envelope(robot, slabs=16, sectors=16, max_level=1)
    path = tmp_path / "envelope.json"
    env.write(path)
    sections = cfg_sections(KLIPPER_CFG)
    sections["printer"]["clavel_envelope"] = str(path)
    kin, printer, toolhead = kinematics(module, sections)
    stock, _, _ = kinematics(module, cfg_sections(KLIPPER_CFG))
    homed(kin)
    homed(stock)
    inside = p_to_klipper_position_mm(env.home, h)
    assert env.contains(env.home)
    # Outward from the envelope's home along +x until outside the envelope, within stock's bounds.
    far = None
    for r in np.arange(1.0, 400.0, 1.0):
        q = inside + np.array([r, 0.0, 0.0])
        if not env.contains(klipper_position_mm_to_p(q, h)):
            far = q + np.array([5.0, 0.0, 0.0])
            break
    assert far is not None and far[0] ** 2 + far[1] ** 2 < stock.max_xy2
    stock.check_move(klippy_stub.Move(inside, far, 100, toolhead, printer))  # stock accepts it
    with pytest.raises(klippy_stub.CommandError, match="leaves clavel's certified envelope at") as info:
        kin.check_move(klippy_stub.Move(inside, far, 100, toolhead, printer))
    x, y, z = (float(v) for v in str(info.value).split(" at ")[1].split(":")[0].split())
    # The last certified point, printed to 0.001 mm: the boundary is within that of it.
    u = (far - inside) / np.linalg.norm(far - inside)
    assert env.contains(klipper_position_mm_to_p(np.array([x, y, z]) - 0.002 * u, h))
    assert not env.contains(klipper_position_mm_to_p(np.array([x, y, z]) + 0.002 * u, h))
    kin.check_move(klippy_stub.Move(inside, inside + np.array([5.0, -3.0, 2.0]), 100, toolhead, printer))
    # From the home position down its vertical line into the envelope: the homing's path, allowed.
    home = np.array(kin.home_position)
    kin.check_move(klippy_stub.Move(home, [home[0], home[1], inside[2]], 50, toolhead, printer))
    # The homing's own move: from below the bed (Klipper's forced start) up to the home position.
    kin.check_move(klippy_stub.Move([home[0], home[1], -1.0], home, 50, toolhead, printer))
    with pytest.raises(klippy_stub.CommandError, match="starts outside"):
        kin.check_move(klippy_stub.Move(home, inside + np.array([10.0, 0.0, 0.0]), 50, toolhead, printer))


def test_unreachable_position_shuts_the_printer_down(module: Any) -> None:
    kin, printer, _ = kinematics(module, cfg_sections(KLIPPER_CFG))
    (timer,) = printer.reactor.timers
    assert timer(1.0) == 2.0 and printer.shutdown == []
    st = kin.rails[1].get_steppers()[0]
    st.set_position([0.0, 0.0, -3000.0, 0.0])
    timer(2.0)
    assert len(printer.shutdown) == 1 and "stepper_b" in printer.shutdown[0] and "unreachable" in printer.shutdown[0]


def test_install_is_idempotent_and_checks_its_argument(checkout: Path, tmp_path: Path) -> None:
    so = checkout / "klippy" / "chelper" / "clavel" / "clavel_rotary_delta.so"
    before = sorted(p.relative_to(checkout) for p in checkout.rglob("*"))
    py = (checkout / "klippy" / "kinematics" / "clavel_rotary_delta.py").read_bytes()
    res = install(checkout)
    assert res.returncode == 0, res.stderr
    assert sorted(p.relative_to(checkout) for p in checkout.rglob("*")) == before
    assert (checkout / "klippy" / "kinematics" / "clavel_rotary_delta.py").read_bytes() == py
    assert filecmp.cmp(FIRMWARE / "clavel_rotary_delta.py", checkout / "klippy" / "kinematics" /
                       "clavel_rotary_delta.py", shallow=False)
    assert so.exists()
    res = install(tmp_path)
    assert res.returncode == 2 and "not a Klipper checkout" in res.stderr


def test_step_stream_decoder(tmp_path: Path) -> None:
    """compare_steps.py expands queue_step as the MCU runs it: the first step `interval` ticks
    after the last, each next interval `add` longer; directions from set_next_step_dir."""
    sys.path.insert(0, str(FIRMWARE))
    import compare_steps
    a = tmp_path / "a.txt"
    a.write_text("config_stepper oid=2 step_pin=gpio0\nset_next_step_dir oid=2 dir=1\n"
                 "queue_step oid=2 interval=100 count=3 add=10\nset_next_step_dir oid=2 dir=0\n"
                 "queue_step oid=2 interval=50 count=1 add=0\nreset_step_clock oid=2 clock=1000\n"
                 "queue_step oid=2 interval=7 count=1 add=0\n")
    steps = compare_steps.steps(str(a))
    assert steps == {2: [(100, 1), (210, 1), (330, 1), (380, 0), (1007, 0)]}
    shifted = {2: [(t + 1250, d) for t, d in steps[2]]}
    assert compare_steps.compare(steps, shifted, 1250, 50e6)[0]  # 25 us at 50 MHz
    assert not compare_steps.compare(steps, {2: [(t + 1251, d) for t, d in steps[2]]}, 1250, 50e6)[0]
    assert not compare_steps.compare(steps, {2: steps[2][:3]}, 1250, 50e6)[0]
    assert compare_steps.compare(steps, {2: steps[2][:3]}, 1250, 50e6, prefix=True)[0]
    assert not compare_steps.compare(steps, {2: [(100, 0)] + steps[2][1:]}, 1250, 50e6)[0]
    # The rate after homing's three turns: 32 steps of 0.01 rad in 32 x 1000 ticks of a 50 kHz
    # clock = 0.5 rad/s; the faster homing before and a run of fewer than 33 steps after not counted.
    homing = [(10 * k, d) for d, n in ((1, 5), (0, 5), (1, 5)) for k in range(n)]
    moves = [(200 + 1000 * k, 0) for k in range(40)] + [(50000 + 500 * k, 1) for k in range(20)]
    assert compare_steps.largest_rate(homing + moves, 0.01, 50e3) == pytest.approx(0.5, rel=1e-12)
