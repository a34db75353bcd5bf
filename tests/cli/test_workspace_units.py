"""``clavel workspace``'s table in one unit system: --units m gives m and m^3, --units mm gives mm
and mm^3, the same numbers as the JSON's metres scaled."""

from __future__ import annotations

import json
import re

import pytest

from clavel import cli

FAST = ["--preset", "desktop", "--cells", "8", "--slabs", "4", "--sectors", "8"]


def run(argv, capsys):
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def metres():
    import io
    import contextlib

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert cli.main(["workspace", *FAST, "--format", "json", "--units", "m"]) == 0
    return json.loads(buf.getvalue())


@pytest.mark.parametrize("unit, cube, scale", [("m", "m^3", 1.0), ("mm", "mm^3", 1e9)])
def test_the_table_speaks_one_unit_system(unit, cube, scale, metres, capsys):
    code, out, err = run(["workspace", *FAST, "--units", unit], capsys)
    assert code == 0, err
    volume = re.search(r"^  volume\s+(\S+) \+- \S+ (\S+)$", out, re.M)
    assert volume is not None and volume.group(2) == cube
    assert float(volume.group(1)) == pytest.approx(metres["volume_m3"] * scale, rel=1e-5)
    usable = re.search(r"^  usable volume\s+(\S+) \+- \S+ (\S+) ", out, re.M)
    assert usable is not None and usable.group(2) == cube
    assert float(usable.group(1)) == pytest.approx(metres["usable_volume_m3"] * scale, rel=1e-5)
    other = "mm" if unit == "m" else "m"
    for line in out.splitlines()[1:]:
        words = re.findall(r"\b(mm\^3|m\^3|mm|m)\b(?![/\w])", line.replace("docs/ANALYSIS.md", ""))
        assert other not in words and f"{other}^3" not in words, line
