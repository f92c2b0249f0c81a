"""Each claim's verdict follows from claims.csv alone, tests the signals the paper names, at every condition.

References: the paper's own text (Li & Chen 2002) for which signals each claim
names — the captions of Figs. 2, 4 and 5 and the claims' sentences, quoted
below — and results.csv for the headline's numbers. Every verdict is
re-derived here from the CSV by its stated rule, independently of
fullcar.paper.claims.
"""

import math
import re

import pytest

from fullcar.paper.claims import STAND_INS, claims
from fullcar.paper.robustness import conditions
from paper_support import QUICK, read_csv

CLAIM_IDS = ["2.3a", "2.3b", "4.1", "4.2a", "4.2b", "5a", "5b", "5c", "5d", "5e"]

# The signals each claim names, read from the paper:
#   Fig. 2 "(a) vehicle body pitch acceleration; and (b) seat acceleration" (2.3 a, b);
#   Fig. 4 "(a) body pitch acceleration, and (b) seat acceleration" (4.1; and, as the paper names no measure
#   of "control effect" or "performance", 4.2a and 5b, 5c, 5e);
#   4.2b "reduces not only the vibration of the seat, but also the suspension working space", judged on the
#   step of its section, Fig. 5 "(b) seat acceleration, (c) left (front) suspension working space, and
#   (d) right(front) suspension working space";
#   5a "the acceleration of the body and seat": Fig. 5 (a) body acceleration (heave) and Fig. 4 (a) pitch.
FIG2 = {"body pitch acceleration", "seat acceleration"}
PAPER_SIGNALS = {
    "2.3a": FIG2, "2.3b": FIG2, "4.1": FIG2, "4.2a": FIG2,
    "4.2b": {"seat acceleration", "left front working space", "right front working space"},
    "5a": {"body heave acceleration", "body pitch acceleration", "seat acceleration"},
    "5b": FIG2, "5c": FIG2, "5d": set(), "5e": FIG2,
}
# Claims about the step response are judged on the step only.
STEP_CLAIMS = {"4.2b"}


@pytest.fixture(scope="module")
def files(paper_run):
    _, out = paper_run
    rows = read_csv(out / "claims.csv")
    values = {(r["case"], r["signal"], r["statistic"]): float(r["value"]) for r in read_csv(out / "results.csv")}
    return rows, values, (out / "report.md").read_text(encoding="utf-8")


def _holds(row) -> bool:
    a, b = float(row["a value"]), float(row["b value"])
    x = abs(a / b - 1) if row["kind"] == "change" else a / b
    # Ten digits each: a / b to about 1e-10, so a small change |a/b - 1| only to that absolute error.
    assert math.isclose(x, float(row["measured"]), rel_tol=1e-8, abs_tol=1e-9), row
    return x <= float(row["threshold"]) if row["test"] == "<=" else x >= float(row["threshold"])


def _combine(how: str, held: list[bool]) -> str:
    return "supported" if (all(held) if how == "all" else any(held)) else "contradicted"


@pytest.mark.parametrize("claim", CLAIM_IDS)
def test_the_verdict_follows_from_claims_csv_by_its_rule_at_every_condition(files, claim):
    """Per condition: each condition from its two numbers, each factor by its combine, the claim over its
    factors; the headline's numbers are results.csv's."""
    rows, values, _ = files
    mine = [r for r in rows if r["claim"] == claim]
    where = sorted({(r["speed [m/s]"], r["road class"]) for r in mine})
    assert where == sorted((f"{v:g}", c) for v, c in conditions(QUICK))
    for speed, road_class in where:
        here = [r for r in mine if (r["speed [m/s]"], r["road class"]) == (speed, road_class)]
        if not here[0]["factor"]:
            assert len(here) == 1 and here[0]["verdict"] == "not testable as stated"
            continue
        factors = {}
        for r in here:
            held = _holds(r)
            assert held == (r["holds"] == "True"), r
            factors.setdefault(r["factor"], (r["factor combine"], r["factor verdict"], []))[2].append(held)
            if (speed, road_class) == ("20", "C"):
                for side in ("a", "b"):
                    key = (r[f"{side} case"], r[f"{side} signal"], r[f"{side} statistic"])
                    assert math.isclose(float(r[f"{side} value"]), values[key], rel_tol=1e-9), key
        for name, (how, verdict, held) in factors.items():
            assert verdict == _combine(how, held), (claim, speed, road_class, name)
        overall = _combine(here[0]["claim combine"], [v == "supported" for _, v, _ in factors.values()])
        assert {r["verdict"] for r in here} == {overall}, (claim, speed, road_class)


@pytest.mark.parametrize("claim", CLAIM_IDS)
def test_the_rule_tests_the_signals_the_paper_names(files, claim):
    """The signals in the rule's conditions (claims.csv, stand-ins mapped) are the paper's, and the claim says so."""
    rows, _, _ = files
    used = {STAND_INS.get(r[f"{side} signal"], r[f"{side} signal"]) for r in rows if r["claim"] == claim and
            r["factor"] for side in ("a", "b")}
    assert used == PAPER_SIGNALS[claim]
    named = next(c for c in claims(QUICK.scheme) if c.id == claim)
    assert set(named.named) == PAPER_SIGNALS[claim] or not named.factors
    if claim in STEP_CLAIMS:
        assert {r["a statistic"] for r in rows if r["claim"] == claim} == {"step peak"}


def test_a_claim_naming_several_factors_has_a_verdict_per_factor(files):
    rows, _, report = files
    factors = {c: {r["factor"] for r in rows if r["claim"] == c} for c in ("2.3b", "4.2a", "5e")}
    assert factors["2.3b"] == {"left/right cross-correlation", "wheelbase time delay"}
    assert factors["4.2a"] == {"the seat and passengers", "left/right cross-correlation", "wheelbase time delay"}
    assert factors["5e"] == {"the seat and passengers in the design", "wheelbase time delay in the design"}
    for claim in ("2.3b", "4.2a"):
        assert {r["claim combine"] for r in rows if r["claim"] == claim} == {"all"}


def test_the_robustness_table_is_in_the_report_with_claims_csvs_verdicts(files):
    """One row per claim and factor, one column per condition, each cell claims.csv's verdict there."""
    rows, _, report = files
    section = report.split("## Robustness", 1)[1].split("\n## ", 1)[0]
    heads = re.search(r"^\| claim \| factor \| (.+) \|$", section, flags=re.M).group(1).split(" | ")
    where = [(f"{v:g}", c) for v, c in conditions(QUICK)]
    assert [h.replace(" (headline)", "") for h in heads] == [f"{v} m/s, class {c}" for v, c in where]
    cells = {}
    for claim, factor, rest in re.findall(r"^\| (\S+) \| (.+?) \| (.+) \|$", section, flags=re.M):
        if claim in CLAIM_IDS:
            cells[(claim, factor)] = [c.strip("*") for c in rest.split(" | ")]
    for claim in CLAIM_IDS:
        for i, (speed, road_class) in enumerate(where):
            here = [r for r in rows if r["claim"] == claim and (r["speed [m/s]"], r["road class"]) == (speed,
                                                                                                        road_class)]
            assert cells[(claim, next(k for c, k in cells if c == claim and k.startswith("**claim")))][i] == \
                here[0]["verdict"]
            for r in here:
                if r["factor"]:
                    assert cells[(claim, r["factor"])][i] == r["factor verdict"]
    assert "Where a verdict changes:" in section


def test_a_changed_verdict_names_its_condition(paper_run):
    res, _ = paper_run
    table = res.robustness
    text = " ".join(table.changes())
    for (speed, road_class), claims_here in table.claims.items():
        for claim, headline in zip(claims_here, table.claims[table.headline]):
            if claim.verdict != headline.verdict:
                assert f"{claim.id} ({headline.verdict} at the headline): " in text
                assert f"{claim.verdict} at {speed:g} m/s, class {road_class}" in text


def test_road_classes_do_not_change_a_linear_cars_verdicts(paper_run):
    """The road class scales every PSD by one constant: every ratio, and so every verdict, is the same."""
    res, _ = paper_run
    by_class = {c: res.robustness.claims[(20.0, c)] for c in ("B", "C", "D")}
    for b, c, d in zip(*by_class.values()):
        assert b.verdict == c.verdict == d.verdict
        for x, y in zip(b.conditions, c.conditions):
            assert x.measured == pytest.approx(y.measured, rel=1e-9)


def test_a_claims_only_run_gives_the_headline_runs_claim_numbers(paper_run):
    """The robustness conditions use reproduce(full=False); at the headline it gives the full run's numbers."""
    from fullcar.paper.claims import evaluate_claims
    from fullcar.paper.reproduce import reproduce

    res, _ = paper_run
    light = evaluate_claims(reproduce(QUICK, full=False).results(), QUICK.scheme)
    for a, b in zip(light, res.claims):
        assert a.verdict == b.verdict
        assert [c.measured for c in a.conditions] == pytest.approx([c.measured for c in b.conditions], rel=1e-12)


def test_every_conclusion_a_to_e_is_quoted_with_a_verdict(files):
    _, _, report = files
    seed = {"5a": "The results show that the acceleration of the body and seat are reduced obviously.",
            "5b": "does not result in any improvements in performance",
            "5c": "is, however, very important to the deduction of the control algorithms",
            "5d": "the control results are greatly improved",
            "5e": "these factors should be considered in the design of the controller"}
    for claim, words in seed.items():
        block = report.split(f"## Claim {claim} ", 1)[1].split("\n## ", 1)[0]
        assert words in block and "**Verdict: " in block
