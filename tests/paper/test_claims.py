"""Each claim's verdict follows from claims.csv alone, tests the signals the paper names, at every condition.

References: the paper's own text (Li & Chen 2002) for which signals each claim
names — the captions of Figs. 2, 4 and 5 and the claims' sentences, quoted
below — and results.csv for the headline's numbers. Each claim's rule (factors,
kinds, tests, thresholds, combines) is written here from the paper's words
(``RULES``); claims.py and claims.csv are checked against it, and every verdict
is re-derived from the CSV's numbers with this file's thresholds and combines.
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


# Each claim's rule, written here from the paper's words and not read from claims.py or claims.csv:
# claim -> (claim combine, [(factor, factor combine, kind, test, threshold, [(a signal, b signal, statistic)])]).
# kind "ratio" is a/b, "change" is |a/b - 1|. The words-to-numbers scale: "strongly affect", "not neglectable",
# "greatly influence": a change of at least 10 %; "greatly suppressed", "reduced obviously": at most 70 % of
# the passive car; "reduces": no larger than the passive car; "quickly damped": settles no later than the
# passive car; "feasible": within 5 % of the 8-DOF design; "does not result in any improvements": no gain of
# 5 % (ratio >= 0.95); "very important", "should be considered": a gain of at least 5 % (ratio <= 0.95).
PITCH, SEAT, HEAVE = "body pitch acceleration", "seat acceleration", "body heave acceleration"
FLOOR, LEFT, RIGHT = "floor acceleration under the seat", "left front working space", "right front working space"
EFFECT = "active / passive"
FIG2_RMS = [(PITCH, PITCH, "rms"), (SEAT, SEAT, "rms")]
FIG4_PERFORMANCE = [(PITCH, PITCH, "rms"), (SEAT, SEAT, "a_w Wk")]
RULES = {
    # "The seat and passengers strongly affect the vibration of the car": one effect, seen on either panel of
    # Fig. 2 ("(a) vehicle body pitch acceleration; and (b) seat acceleration"), so "any" over the panels.
    "2.3a": ("any", [("on the body (Fig. 2a)", "all", "change", ">=", 0.10, [(PITCH, PITCH, "rms")]),
                     ("at the occupant (Fig. 2b)", "all", "change", ">=", 0.10, [(SEAT, FLOOR, "a_w Wk")])]),
    # "The influence of the cross-correlation ... and wheelbase time delay ... is not neglectable": both
    # named ("all"), each seen on either panel of Fig. 2 ("any").
    "2.3b": ("all", [("left/right cross-correlation", "any", "change", ">=", 0.10, FIG2_RMS),
                     ("wheelbase time delay", "any", "change", ">=", 0.10, FIG2_RMS)]),
    # "greatly suppressed and quickly damped": both ("all"); Fig. 4 "(a) body pitch acceleration, and (b) seat
    # acceleration", each signal ("all").
    "4.1": ("all", [("greatly suppressed", "all", "ratio", "<=", 0.7, FIG2_RMS),
                    ("quickly damped", "all", "ratio", "<=", 1.0,
                     [(PITCH, PITCH, "step settling"), (SEAT, SEAT, "step settling")])]),
    # "the seat, passengers, cross-correlation ... and wheelbase time delay ... greatly influence the control
    # effect": every factor ("all"); the effect on either signal of Fig. 4 ("any").
    "4.2a": ("all", [("the seat and passengers", "any", "change", ">=", 0.10,
                      [(PITCH, PITCH, EFFECT), (FLOOR, SEAT, EFFECT)]),
                     ("left/right cross-correlation", "any", "change", ">=", 0.10,
                      [(PITCH, PITCH, EFFECT), (SEAT, SEAT, EFFECT)]),
                     ("wheelbase time delay", "any", "change", ">=", 0.10,
                      [(PITCH, PITCH, EFFECT), (SEAT, SEAT, EFFECT)])]),
    # "reduces not only the vibration of the seat, but also the suspension working space ... it is feasible to
    # design the controller based on the 7DOF model": all three, on the step of Fig. 5 "(b) seat acceleration,
    # (c) left (front) suspension working space, and (d) right(front) suspension working space".
    "4.2b": ("all", [("reduces the seat vibration", "all", "ratio", "<=", 1.0, [(SEAT, SEAT, "step peak")]),
                     ("reduces the suspension working space", "all", "ratio", "<=", 1.0,
                      [(LEFT, LEFT, "step peak"), (RIGHT, RIGHT, "step peak")]),
                     ("feasible on the 7-DOF model", "all", "change", "<=", 0.05,
                      [(SEAT, SEAT, "step peak"), (LEFT, LEFT, "step peak"), (RIGHT, RIGHT, "step peak")])]),
    # "the acceleration of the body and seat are reduced obviously": both, every acceleration ("all").
    "5a": ("all", [("the body's acceleration", "all", "ratio", "<=", 0.7,
                    [(HEAVE, HEAVE, "rms"), (PITCH, PITCH, "rms")]),
                   ("the seat's acceleration", "all", "ratio", "<=", 0.7, [(SEAT, SEAT, "rms")])]),
    # "does not result in any improvements in performance": no way of including it improves any signal.
    "5b": ("all", [("coherence as correlated noise", "all", "ratio", ">=", 0.95, FIG4_PERFORMANCE),
                   ("coherence as common/difference filters", "all", "ratio", ">=", 0.95, FIG4_PERFORMANCE)]),
    # "the wheel base time delay is, however, very important": an improvement on either signal ("any").
    "5c": ("all", [("wheelbase time delay in the law", "any", "ratio", "<=", 0.95, FIG4_PERFORMANCE)]),
    # "the control results are greatly improved": no reference named, nothing to test.
    "5d": ("all", []),
    # "seat, passengers, and wheelbase time delay ... should be considered in the design": both factors
    # ("all"), each improving either signal ("any").
    "5e": ("all", [("the seat and passengers in the design", "any", "ratio", "<=", 0.95, FIG4_PERFORMANCE),
                   ("wheelbase time delay in the design", "any", "ratio", "<=", 0.95, FIG4_PERFORMANCE)]),
}


@pytest.mark.parametrize("claim", CLAIM_IDS)
def test_claims_py_states_the_rule_the_papers_words_give(claim):
    """claims.py's factors, combines, kinds, tests, thresholds and signals equal the table above."""
    how, factors = RULES[claim]
    got = next(c for c in claims(QUICK.scheme) if c.id == claim)
    assert got.combine == how
    assert [(f.name, f.combine, [(c.kind, c.test, c.threshold, (c.a[1], c.b[1], c.a[2])) for c in f.conditions])
            for f in got.factors] == \
        [(name, combine, [(kind, test, threshold, s) for s in signals])
         for name, combine, kind, test, threshold, signals in factors]
    assert all(c.a[2] == c.b[2] for c in got.conditions)


def _holds(row, kind, test, threshold) -> bool:
    a, b = float(row["a value"]), float(row["b value"])
    x = abs(a / b - 1) if kind == "change" else a / b
    # Ten digits each: a / b to about 1e-10, so a small change |a/b - 1| only to that absolute error.
    assert math.isclose(x, float(row["measured"]), rel_tol=1e-8, abs_tol=1e-9), row
    return x <= threshold if test == "<=" else x >= threshold


def _combine(how: str, held: list[bool]) -> str:
    return "supported" if (all(held) if how == "all" else any(held)) else "contradicted"


@pytest.mark.parametrize("claim", CLAIM_IDS)
def test_the_verdict_follows_from_claims_csvs_numbers_by_the_papers_rule_at_every_condition(files, claim):
    """Per condition: claims.csv's rule columns equal the table above; each condition re-measured from its two
    numbers with the table's threshold, each factor and the claim combined by the table's rule; the headline's
    numbers are results.csv's."""
    rows, values, _ = files
    how, expected = RULES[claim]
    mine = [r for r in rows if r["claim"] == claim]
    where = sorted({(r["speed [m/s]"], r["road class"]) for r in mine})
    assert where == sorted((f"{v:g}", c) for v, c in conditions(QUICK))
    for speed, road_class in where:
        here = [r for r in mine if (r["speed [m/s]"], r["road class"]) == (speed, road_class)]
        if not expected:
            assert len(here) == 1 and not here[0]["factor"] and here[0]["verdict"] == "not testable as stated"
            continue
        assert len(here) == sum(len(f[-1]) for f in expected), (claim, speed, road_class)
        supported = []
        for name, combine, kind, test, threshold, signals in expected:
            factor = [r for r in here if r["factor"] == name]
            held = []
            for r, (a_signal, b_signal, statistic) in zip(factor, signals, strict=True):
                assert (r["factor combine"], r["kind"], r["test"], float(r["threshold"]), r["claim combine"]) == \
                    (combine, kind, test, threshold, how), r
                assert (r["a signal"], r["b signal"], r["a statistic"], r["b statistic"]) == \
                    (a_signal, b_signal, statistic, statistic), r
                held.append(_holds(r, kind, test, threshold))
                assert held[-1] == (r["holds"] == "True"), r
                if (speed, road_class) == ("20", "C"):
                    for side in ("a", "b"):
                        key = (r[f"{side} case"], r[f"{side} signal"], r[f"{side} statistic"])
                        assert math.isclose(float(r[f"{side} value"]), values[key], rel_tol=1e-9), key
            assert {r["factor verdict"] for r in factor} == {_combine(combine, held)}, (claim, speed, name)
            supported.append(_combine(combine, held) == "supported")
        overall = _combine(how, supported)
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
