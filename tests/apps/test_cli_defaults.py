"""Small CLI contracts: margins printed rounded with "none" for an unbounded one, and one
``--seat`` default (lump) across the commands that take a seatless model.

Reference: the LQ guarantee itself: a full-state LQ loop keeps its gain margin
interval [1/2, ∞) (Safonov & Athans 1977), so the printed interval is "[0.5, none]".
"""

import pytest

from fullcar.cli import _parser


@pytest.mark.slow
def test_design_prints_the_lq_gain_margin_rounded_and_none_for_unbounded(cli):
    result = cli("design", "full7", "--scheme", "comfort", "--no-preview")
    assert result.returncode == 0, result.stderr
    assert "gain margin [0.5, none]" in result.stderr


def test_seat_defaults_agree_across_commands():
    sub = next(a for a in _parser()._actions if a.dest == "command").choices
    defaults = {name: next(a.default for a in sub[name]._actions if a.dest == "seat")
                for name in ("modes", "design", "compare", "params")}
    assert set(defaults.values()) == {"lump"}, defaults
