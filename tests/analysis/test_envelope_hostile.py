"""An envelope table too large to allocate is an InputError naming the limit before any work (a
raw ValueError from the binding, exit 3, or gigabytes before the binding's bound)."""

from __future__ import annotations

import pytest

import clavel
from clavel import _core
from clavel.cli import main
from clavel.errors import InputError


@pytest.mark.parametrize("slabs, sectors", [(_core.MAX_ENVELOPE_CELLS // 4 + 1, 4), (2**62, 4), (2**40, 2**40)])
def test_a_table_over_the_cell_limit_is_an_input_error(slabs, sectors):
    with pytest.raises(InputError, match=f"at most {_core.MAX_ENVELOPE_CELLS}"):
        clavel.analysis.envelope(clavel.preset("default"), slabs=slabs, sectors=sectors)


def test_the_command_line_says_so_with_exit_2(capsys):
    assert main(["workspace", "--cells", "8", "--slabs", "2000000", "--sectors", "4"]) == 2
    assert "at most 1048576" in capsys.readouterr().err
