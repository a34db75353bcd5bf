"""``clavel export --format bogus`` names the one format there is (it said "use  or mjcf")."""

from __future__ import annotations

import argparse

import pytest

from clavel.cli import main
from clavel.cli._common import _choice


def test_an_unknown_export_format_names_the_format(capsys):
    assert main(["export", "--format", "bogus", "--preset", "industrial"]) == 2
    err = capsys.readouterr().err
    assert "invalid export format 'bogus': use mjcf\n" in err
    assert "use  or" not in err


@pytest.mark.parametrize("allowed, listed", [(("a",), "use a"), (("a", "b"), "use a or b"),
                                             (("a", "b", "c"), "use a, b or c")])
def test_a_choice_lists_what_it_allows(allowed, listed):
    with pytest.raises(argparse.ArgumentTypeError) as e:
        _choice("thing", allowed)("z")
    assert str(e.value) == f"invalid thing 'z': {listed}"
