"""Hostile files: every reader held to clavel.limits (docs/LIMITS.md), each defect of the review of
the readers as a regression test. The bounds are asserted by the limit being hit (a named error at
its file and line) or by what the code does (a pattern that cannot cross a line, a count), never
by timing: the inputs are small, or the limit is lowered through clavel.limits.override."""

from __future__ import annotations

import re
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import clavel
from clavel import limits
from clavel.calibration.data import read_csv
from clavel.calibration.tolerance import loads_tolerances
from clavel.errors import ClavelError, InputError, RobotFileError
from clavel.firmware import FirmwareConfigError, fluidnc, grblhal, klipper, rrf
from clavel.limits import LimitError
from clavel.motion.sources import _strip_comments, parse_gcode
from clavel.robotfile import check_toml, file_format, load_robot_file, loads_robot_file
from clavel.robotfile.dynamics import loads_dynamics

ROOT = Path(__file__).resolve().parent.parent
ROBOT = (ROOT / "examples" / "default.toml").read_text(encoding="utf-8")
KLIPPER = (ROOT / "examples" / "klipper-printer.cfg").read_text(encoding="utf-8")
FLUIDNC = (ROOT / "examples" / "fluidnc-config.yaml").read_text(encoding="utf-8")
GRBLHAL = (ROOT / "examples" / "grblhal-settings.txt").read_text(encoding="utf-8")
DYNAMICS = (ROOT / "python" / "clavel" / "presets" / "dynamics" / "default.toml").read_text(encoding="utf-8")
TOLERANCES = 'units = { length = "mm", angle = "deg" }\n[tolerances]\nforearm = 0.1\n'


def _limit(info: pytest.ExceptionInfo[BaseException], name: str) -> str:
    message = str(info.value)
    assert f"(limit {name} = " in message and "docs/LIMITS.md" in message, message
    return message


# -- the limits themselves -------------------------------------------------------------------------
def test_override_changes_the_limits_within_the_block_only():
    before = limits.current()
    with limits.override(keys=5, digits=7) as inside:
        assert limits.current() is inside and (inside.keys, inside.digits) == (5, 7)
        assert inside.line_chars == before.line_chars
    assert limits.current() is before
    with pytest.raises(InputError, match="limit keys must be an integer >= 1"):
        limits.Limits(keys=0)


def test_check_text_names_the_line_of_a_long_line_and_of_a_long_run_of_digits():
    with limits.override(line_chars=10, digits=5):
        limits.check_text("short\r\nshort\rshort\nshort\n" + "x" * 10 + "\n", "f")  # at the limits: fine
        with pytest.raises(LimitError) as info:
            limits.check_text("a\r\nb\rc\n" + "x" * 11 + "\nd", "f")
        assert str(info.value).startswith("f:4: a line of 11 characters (limit line_chars = 10;")
        assert (info.value.line, info.value.limit) == (4, "line_chars")
    with limits.override(digits=5):
        limits.check_text("12345 1.2345e12345\n", "f")
        with pytest.raises(LimitError) as info:
            limits.check_text("1\n2\n x = 123456\n", "f")
        assert str(info.value).startswith("f:3: a number of 6 digits (limit digits = 5;")


def test_dev_zero_is_refused_once_the_limit_is_read(tmp_path):
    with limits.override(config_bytes=1000):
        with pytest.raises(RobotFileError) as info:
            load_robot_file("/dev/zero")
    assert _limit(info, "config_bytes").startswith("/dev/zero: the file is larger than 1,000 bytes")


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    path = tmp_path / "big.toml"
    path.write_text(ROBOT + "#" * 2000, encoding="utf-8")
    read = []
    real_open = open

    def spying_open(*args, **kwargs):
        f = real_open(*args, **kwargs)
        real_read = f.read
        f.read = lambda *a: read.append(a) or real_read(*a)  # type: ignore[method-assign]
        return f

    import builtins
    monkeypatch.setattr(builtins, "open", spying_open)
    with limits.override(config_bytes=len(ROBOT) + 1000), pytest.raises(RobotFileError) as info:
        load_robot_file(path)
    monkeypatch.undo()
    assert read == []  # refused by its size: not a byte read
    assert f"{path}: the file is larger than" in _limit(info, "config_bytes")


def test_the_command_line_refuses_dev_zero_with_exit_2():
    done = subprocess.run([sys.executable, "-m", "clavel", "ik", "--robot", "/dev/zero", "0", "0", "-0.7"],
                          capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert "/dev/zero: the file is larger than 4,194,304 bytes" in done.stderr and "Traceback" not in done.stderr


# -- format detection: patterns that cannot cross a line -------------------------------------------
DETECTION = {"klipper._KLIPPER_LINE": klipper._KLIPPER_LINE, "klipper._PRINTER": klipper._PRINTER,
             "klipper._SECTION": klipper._SECTION, "klipper._OPTION": klipper._OPTION,
             "rrf._RRF_LINE": rrf._RRF_LINE, "rrf._GCODE_LINE": rrf._GCODE_LINE,
             "grblhal._GRBLHAL_LINE": grblhal._GRBLHAL_LINE, "fluidnc._FLUIDNC_LINE": fluidnc._FLUIDNC_LINE,
             "fluidnc._CFG_SECTION": fluidnc._CFG_SECTION}


@pytest.mark.parametrize("name", DETECTION)
def test_no_detection_pattern_has_a_repeat_that_takes_newlines(name):
    # \s (and [^...] classes without \n) under re.M let a repeat run over every later line: a failed
    # search from each line then costs the rest of the text (quadratic; FluidNC's nested
    # (\s*(#.*)?\n)* exponential). Only a literal \n may cross a line, once per repetition.
    pattern = DETECTION[name].pattern
    assert "\\s" not in pattern and "\\S" not in pattern.replace("[ \\t]*\\S", "")
    for m in re.finditer(r"\[\^([^\]]*)\][*+]", pattern):
        assert "\\n" in m.group(1), f"{name}: [^{m.group(1)}] repeated crosses lines"


def test_the_issues_texts_are_told_apart_as_before():
    assert file_format(ROBOT + "\n" * 1000) == "toml"
    assert file_format(KLIPPER + "\n" * 1000) == "klipper"
    assert file_format(FLUIDNC) == "fluidnc" and file_format(GRBLHAL) == "grblhal"
    assert file_format("kinematics:" + "\n" * 27 + "x: 1") == "klipper"  # not a FluidNC mapping: x is not indented
    assert file_format("kinematics:\r\n# c\r\n\r\n  parallel_delta:\r\n    crank_mm: 70\r\n") == "fluidnc"
    assert file_format(rrf.to_rrf(clavel.preset("default"), 250.0) + "\n" * 1000) == "rrf"


def test_a_truncated_printer_cfg_is_read_as_klipper_s_not_reported_as_toml():
    truncated = KLIPPER[:KLIPPER.index("[printer]")]
    assert file_format(truncated) == "klipper"
    with pytest.raises(RobotFileError) as info:
        loads_robot_file(truncated, "printer.cfg")
    assert "no [printer] section" in str(info.value) and "TOML" not in str(info.value)


def test_grblhal_reads_ascii_digits_only():
    arabic = GRBLHAL.replace("$641=300.000", "$\u0666\u0664\u0661=300.000")
    with pytest.raises(FirmwareConfigError, match=r"missing \$641 \(forearm length\)"):
        grblhal.read_grblhal(arabic, name="settings.txt")
    with pytest.raises(FirmwareConfigError, match=r"\$641 \(forearm length\): '\u0663\u0660\u0660' is not a finite"):
        grblhal.read_grblhal(GRBLHAL.replace("$641=300.000", "$641=\u0663\u0660\u0660"), name="settings.txt")
    spaced = grblhal.read_grblhal(GRBLHAL.replace("$641=300.000", "$641 =   300.000   ; forearm"), name="s")
    assert str(spaced.settings[641]) == "300.000"


def test_a_firmware_text_without_a_line_break_is_read_as_text_not_as_a_path():
    with pytest.raises(RobotFileError, match="not a Klipper config|no \\[printer\\]|missing"):
        loads_robot_file("[printer]", "printer.cfg", format="klipper")
    with pytest.raises(RobotFileError) as info:
        loads_robot_file("", "settings.txt", format="grblhal")
    assert "missing $641" in str(info.value)


def test_from_fluidnc_forces_the_fluidnc_reader(tmp_path, capsys):
    # A config.yaml with a line like a [section]: its content reads as a printer.cfg.
    text = FLUIDNC + "macros:\n  [startup]\n"
    assert file_format(text) == "klipper"
    assert load_robot_file(_write(tmp_path, "config.yaml", text), "fluidnc").format == "fluidnc"
    assert load_robot_file(_write(tmp_path, "config.yaml", text), "fluidnc").robot == \
        load_robot_file(_write(tmp_path, "plain.yaml", FLUIDNC)).robot
    from clavel.cli import main

    assert main(["convert", "--from", "fluidnc", str(tmp_path / "config.yaml"), "--to", "toml"]) == 0
    assert "base_radius" in capsys.readouterr().out
    with pytest.raises(RobotFileError, match="unknown format 'yaml'"):
        loads_robot_file(text, "config.yaml", format="yaml")


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# -- TOML: keys, nesting and numbers bounded before tomllib ----------------------------------------
def test_a_dotted_key_of_too_many_parts_is_refused_before_the_parser():
    with pytest.raises(RobotFileError) as info:
        loads_robot_file(ROBOT + "\n" + "a." * 16 + "a = 1\n", "robot.toml")
    message = _limit(info, "key_parts")
    line = ROBOT.count("\n") + 2
    assert message.startswith(f"robot.toml:{line}: a key of more than 16 parts")
    # The table's parts count: legs.2 and a key of 15 parts is 17.
    with pytest.raises(RobotFileError, match="limit key_parts"):
        loads_robot_file(ROBOT + "\n[legs.2]\n" + "a." * 14 + "a = 1\n", "robot.toml")
    with pytest.raises(RobotFileError, match="limit key_parts"):
        loads_robot_file(ROBOT + "\nx = { " + "a." * 16 + "a = 1 }\n", "robot.toml")


def test_a_table_header_of_too_many_parts_is_refused_before_the_parser():
    for header in ("[" + "a." * 16 + "a]", "[[" + "a." * 16 + "a]]", '["a".' + "'a'." * 16 + "a]"):
        with pytest.raises(RobotFileError) as info:
            loads_robot_file(ROBOT + "\n" + header + "\n", "robot.toml")
        assert _limit(info, "key_parts").startswith(f"robot.toml:{ROBOT.count(chr(10)) + 2}: a key of more than 16")


def test_the_issue_s_50000_part_key_and_header_are_refused():
    for text in (ROBOT + "\n" + "a." * 49_999 + "a = 1\n", ROBOT + "\n[" + "a." * 49_999 + "a]\n"):
        with pytest.raises(RobotFileError, match="limit (key_parts|line_chars)"), limits.override(line_chars=10**6):
            loads_robot_file(text, "robot.toml")


def test_the_keys_of_a_file_are_counted_before_the_parser():
    many = ROBOT + "".join(f"\n[extra{i}]\nk = 1" for i in range(20))
    with limits.override(keys=30), pytest.raises(RobotFileError) as info:
        loads_robot_file(many, "robot.toml")
    assert "more than 30 keys and tables" in _limit(info, "keys")
    with limits.override(keys=30):
        check_toml(ROBOT, "robot.toml")  # the example has fewer


def test_keys_in_strings_comments_and_arrays_of_tables_are_counted_right():
    text = ('a = "x.y.z = 1" # b.c.d.e = 2\nt = [ {k = 1}, {k = 2}, {k = 3}, {k = 4} ]\n'
            'm = """\n[a.b.c.d]\n"""\n[legs.2]\nforearm = 1\n')
    with limits.override(key_parts=3, keys=9):
        check_toml(text, "t.toml")
    with limits.override(key_parts=2), pytest.raises(LimitError, match="t.toml:7: a key of more than 2"):
        check_toml(text, "t.toml")
    with limits.override(keys=8), pytest.raises(LimitError, match="more than 8 keys"):
        check_toml(text, "t.toml")


@pytest.mark.parametrize("reader", ["robot", "dynamics", "tolerances"])
def test_numbers_of_more_than_python_s_4300_digits_are_a_limit_error(reader):
    digits = "9" * 5000
    if reader == "robot":
        text, read, error = ROBOT.replace("forearm = 800.0", f"forearm = {digits}"), loads_robot_file, RobotFileError
    elif reader == "dynamics":
        text, read, error = DYNAMICS.replace("platform_mass = 0.6", f"platform_mass = {digits}"), loads_dynamics, \
            RobotFileError
    else:
        text, read, error = TOLERANCES.replace("0.1", digits), loads_tolerances, InputError
    with pytest.raises(error) as info:
        read(text, "f.toml")
    assert "a number of 5,000 digits" in _limit(info, "digits")


def test_an_integer_beyond_the_floats_is_not_finite_in_dynamics_and_tolerance_files():
    big = "9" * 400  # under the digits limit, beyond the floats
    with pytest.raises(RobotFileError, match="dynamics.platform_mass: must be finite"):
        loads_dynamics(DYNAMICS.replace("platform_mass = 0.6", f"platform_mass = {big}"), "d.toml")
    with pytest.raises(InputError, match="t.toml:3: tolerances.forearm: tolerances are finite numbers"):
        loads_tolerances(TOLERANCES.replace("0.1", big), "t.toml")


@pytest.mark.parametrize("reader", ["robot", "dynamics", "tolerances"])
def test_deep_nesting_is_a_limit_error_not_a_recursion_error(reader):
    deep = "x = " + "[\n" * 1000  # across lines, under the line limit
    read = {"robot": loads_robot_file, "dynamics": loads_dynamics, "tolerances": loads_tolerances}[reader]
    with pytest.raises(ClavelError) as info:
        read(deep, "f.toml")
    assert str(info.value).startswith("f.toml:33: arrays or inline tables nested more than 32 deep")
    _limit(info, "nesting")


def test_fluidnc_nesting_is_a_limit_error_not_a_recursion_error():
    block = "kinematics:\n  parallel_delta:\n" + "".join("  " * (i + 2) + "a:\n" for i in range(600))
    with pytest.raises(FirmwareConfigError) as info:
        fluidnc.read_fluidnc(block, name="config.yaml")
    assert str(info.value).startswith("config.yaml:33: collections nested more than 32 deep")
    with pytest.raises(FirmwareConfigError, match="config.yaml:1: collections nested"):
        fluidnc.read_fluidnc("kinematics: " + "[" * 600 + "\n", name="config.yaml")
    with limits.override(keys=10), pytest.raises(FirmwareConfigError, match="more than 10 nodes"):
        fluidnc.read_fluidnc(FLUIDNC, name="config.yaml")


def test_a_yaml_error_is_one_line_at_its_line():
    with pytest.raises(FirmwareConfigError) as info:
        fluidnc.read_fluidnc("kinematics:\n  parallel_delta:\n    crank_mm: 7\x000\n", name="config.yaml")
    assert str(info.value) == "config.yaml:3: not YAML: the character #x0000 is not allowed in YAML"


def test_a_long_string_costs_memory_linear_in_its_length():
    # The issue: 115 bytes per character (the string patterns' backtracking stack). A multi-line
    # string of 1 MB is read with the text and the parser's copies only.
    text = ROBOT.replace('name = "', 'name = """' + ("x" * 63 + "\n") * 16384 + '"""\nold = "', 1)
    tracemalloc.start()
    try:
        check_toml(text, "robot.toml")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2 * len(text)


# -- G-code and CSV readers --------------------------------------------------------------------------
@settings(derandomize=True, max_examples=300)
@given(st.text(alphabet="(x) ", max_size=40))
def test_comment_stripping_is_the_pattern_s(line):
    assert _strip_comments(line) == re.sub(r"\([^)]*\)", " ", line)


def test_a_line_of_200000_open_parentheses_is_an_error_at_its_line():
    with pytest.raises(InputError) as info:
        parse_gcode("G21\nG1 X1 F600 " + "(" * 200_000 + "\n", "job.gcode")
    assert str(info.value).startswith("job.gcode:2: a line of 200,011 characters")
    with pytest.raises(InputError, match=r"job.gcode:2: cannot read '\(\(\("):
        parse_gcode("G21\nG1 X1 F600 " + "(" * 60_000 + "\n", "job.gcode")


def test_gcode_reads_ascii_digits_only():
    with pytest.raises(InputError, match="job.gcode:1: cannot read"):
        parse_gcode("G1 X\u0661 F600\n", "job.gcode")


def test_a_calibration_csv_over_the_data_limit_is_refused_before_it_is_read(tmp_path):
    path = _write(tmp_path, "m.csv", "x_mm,y_mm,z_mm\n" + "0,0,-850\n" * 200)
    with limits.override(data_bytes=1000), pytest.raises(LimitError) as info:
        read_csv(path, "probe")
    assert f"{path}: the file is larger than 1,000 bytes" in _limit(info, "data_bytes")
    assert len(read_csv(path, "probe")) == 200


def test_a_pose_csv_over_the_data_limit_is_refused_before_it_is_read(tmp_path):
    from clavel.cli._common import _read_file

    path = _write(tmp_path, "poses.csv", "x_mm,y_mm,z_mm\n" + "0,0,-700\n" * 200)
    with limits.override(data_bytes=1000), pytest.raises(LimitError) as info:
        _read_file(str(path), ("x", "y", "z"))
    assert "the file is larger than 1,000 bytes" in _limit(info, "data_bytes")
    assert _read_file(str(path), ("x", "y", "z")).values.shape == (200, 3)


def test_an_inf_in_a_calibration_csv_is_named_at_its_line(tmp_path):
    path = _write(tmp_path, "m.csv", "x_mm,y_mm,z_mm\n0,0,-850\n1e999,0,-850\n")
    with pytest.raises(InputError) as info:
        read_csv(path, "probe")
    assert str(info.value) == f"{path}:3: x: '1e999' is not a finite number (beyond the floats)"


def test_a_zero_distance_is_named_at_its_line_with_its_text(tmp_path):
    path = _write(tmp_path, "d.csv", "x1_mm,y1_mm,z1_mm,x2_mm,y2_mm,z2_mm,distance_mm\n0,0,-800,50,0,-800,0.0\n")
    with pytest.raises(InputError) as info:
        read_csv(path, "distances")
    assert str(info.value) == f"{path}:2: distance: '0.0': a measured distance must be positive"


def test_an_exponent_beyond_decimal_s_range_is_not_finite_not_an_invalid_operation():
    huge = "1e18446744073709551614"  # found by the fuzzer: decimal.InvalidOperation (exit 3)
    with pytest.raises(RobotFileError, match=r"robot.toml:12: geometry.forearm: must be finite \(got inf\)"):
        loads_robot_file(ROBOT.replace("forearm = 800.0", f"forearm = {huge}"), "robot.toml")
    with pytest.raises(RobotFileError, match="geometry.forearm: must be positive"):
        loads_robot_file(ROBOT.replace("forearm = 800.0", "forearm = 1e-18446744073709551614"), "robot.toml")
    with pytest.raises(InputError, match="t.toml:3: tolerances.forearm: tolerances are finite"):
        loads_tolerances(TOLERANCES.replace("0.1", huge), "t.toml")
    config = re.sub(r" R[0-9.]+", f" R{huge}", rrf.to_rrf(clavel.preset("default"), 250.0))
    with pytest.raises(FirmwareConfigError, match=f"config.g:3: M669 R: must be finite \\(got {huge}\\)"):
        rrf.read_rrf(config, name="config.g")


def test_docs_limits_md_lists_every_limit_with_its_default():
    doc = (ROOT / "docs" / "LIMITS.md").read_text(encoding="utf-8")
    rows = dict(re.findall(r"^\| `(\w+)` \| (\d+) \|", doc, flags=re.M))
    defaults = limits.Limits()
    assert rows == {f: str(getattr(defaults, f)) for f in defaults.__dataclass_fields__}
    module = limits.__doc__ or ""
    for name in rows:
        assert f"``{name}``" in module


@pytest.mark.parametrize("z", ["1:", ":1", "1:2:3", "1e5"])
def test_a_malformed_m208_z_is_an_error_at_its_line_not_a_raw_value_error(z):
    config = rrf.to_rrf(clavel.preset("default"), 250.0) + f"M208 S1 Z{z}\n"  # found by the fuzzer: "1:"
    with pytest.raises(FirmwareConfigError, match=f"config.g:4: M208 Z: '{re.escape(z)}' is not a number or min:max"):
        rrf.read_rrf(config, name="config.g")
    assert rrf.read_rrf(config.replace(f"Z{z}", "Z0:300"), name="config.g").z_max == 300.0


def test_a_gcode_number_with_an_exponent_is_an_error_not_a_dwell_of_one_second():
    # G4 P1e7 read as P1 (a dwell of 1 s) and E7 (the extruder's word, ignored): a silent misreading.
    with pytest.raises(InputError, match=r"job.gcode:1: '1e7': G-code numbers have no exponent"):
        parse_gcode("G4 P1e7\nG1 X1 F600\n", "job.gcode")
    path = parse_gcode("G4 P2\nG1 X1 E5 F600\n", "job.gcode")  # an E word after a space: ignored, as before
    assert path.dwell[0] == 2.0
