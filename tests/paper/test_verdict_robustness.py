"""robustness.start: the forked child and the in-process fallback give the same table and the same side result."""

import sys

from fullcar.paper.claims import claims, evaluate_claims
from fullcar.paper.robustness import conditions, start
from paper_support import QUICK


class _Flat:
    """A stand-in run: every number the claims read is 1 (the verdicts then follow from the rules alone)."""

    def results(self):
        keys = {key for claim in claims(QUICK.scheme) for c in claim.conditions for key in (c.a, c.b)}
        return [{"case": c, "signal": s, "statistic": t, "unit": "-", "value": 1.0} for c, s, t in keys]


def _side(setup):
    return [{"speed": setup.speed}]


def test_start_returns_the_table_and_the_side_result_forked_and_in_process(monkeypatch):
    headline = evaluate_claims(_Flat().results(), QUICK.scheme)
    forked, side = start(QUICK, lambda s: _Flat(), _side)(headline)
    assert side == [{"speed": QUICK.speed}]
    assert list(forked.claims) == conditions(QUICK)
    monkeypatch.setattr(sys, "platform", "win32")
    here, side_here = start(QUICK, lambda s: _Flat(), _side)(headline)
    assert side_here == side
    assert {k: [c.verdict for c in v] for k, v in here.claims.items()} == \
        {k: [c.verdict for c in v] for k, v in forked.claims.items()}
    assert start(QUICK, lambda s: _Flat())(headline)[1] is None
