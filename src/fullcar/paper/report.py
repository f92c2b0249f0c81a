"""The paper's claims, each with the numbers that bear on it, a stated rule and a computed verdict.

Every number comes from the reproduction's ``results.csv`` rows (case, signal,
statistic, unit, value). A claim's rule is a list of conditions on those
numbers — a ratio against a threshold, or a relative change |a/b − 1| against
one — combined by "all" or "any"; the verdict is *supported* when the rule
holds, *contradicted* when it does not, and *not testable as stated* when the
claim names no quantity to test. ``claims.csv`` holds every condition with its
measured value, so that the verdicts can be checked from the files alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Condition", "Claim", "CLAIM_COLUMNS", "evaluate_claims", "claim_rows", "render", "number"]

#: Columns of claims.csv.
CLAIM_COLUMNS = ("claim", "combine", "condition", "a case", "a signal", "a statistic", "a value", "b case", "b signal",
                 "b statistic", "b value", "measured", "test", "threshold", "holds", "verdict")


def number(value: float) -> str:
    """How the report prints a number: four significant digits.

    Parameters
    ----------
    value : float
        The number, in its SI unit.

    Returns
    -------
    str
        ``f"{value:.4g}"``; the paper test compares the report's numbers with
        the CSVs to this precision.

    Examples
    --------
    >>> from fullcar.paper.report import number
    >>> number(0.677150907), number(0.000123456), number(3000.0)
    ('0.6772', '0.0001235', '3000')
    """
    return f"{value:.4g}"


Key = tuple  # (case, signal, statistic)


@dataclass
class Condition:
    """``kind`` "ratio": a/b; "change": |a/b − 1|; tested with ``test`` ("<=" or ">=") against ``threshold``.

    A number is named by its key (case, signal, statistic), as in ``results.csv``.
    :func:`evaluate_claims` fills in the measured fields.

    Parameters
    ----------
    kind : {"ratio", "change"}
        What is measured: a/b, or the relative change |a/b − 1|.
    a, b : tuple of str
        Keys (case, signal, statistic) of the two numbers.
    test : {"<=", ">="}
        How ``measured`` is compared with ``threshold``.
    threshold : float
        The bound (dimensionless).
    measured : float
        The measured ratio or change (NaN until evaluated).
    holds : bool
        Whether the test holds.
    a_value, b_value : float
        The two numbers, SI units (NaN until evaluated).

    Examples
    --------
    >>> from fullcar.paper.report import Condition
    >>> condition = Condition("ratio", ("li-chen", "seat acceleration", "rms"),
    ...                       ("passive", "seat acceleration", "rms"), "<=", 0.7)
    >>> condition.text()
    'seat acceleration rms: li-chen / passive ≤ 0.7'
    """

    kind: str
    a: Key
    b: Key
    test: str
    threshold: float
    measured: float = math.nan
    holds: bool = False
    a_value: float = math.nan
    b_value: float = math.nan

    def text(self) -> str:
        """The condition in words, as the report prints it.

        Returns
        -------
        str
            E.g. ``"abs(seat acceleration rms: a / b − 1) ≥ 0.1"``.

        Examples
        --------
        >>> from fullcar.paper.report import Condition
        >>> Condition("change", ("a", "seat acceleration", "rms"), ("b", "seat acceleration", "rms"), ">=", 0.1).text()
        'abs(seat acceleration rms: a / b − 1) ≥ 0.1'
        """
        shown = f"{self.a[0]} / {self.b[0]}" if self.a[1:] == self.b[1:] else f"({', '.join(self.a)}) / ({', '.join(self.b)})"
        what = f"{self.a[1]} {self.a[2]}" if self.a[1:] == self.b[1:] else ""
        core = f"{what}: {shown}" if what else shown
        test = "≤" if self.test == "<=" else "≥"
        return (f"abs({core} − 1)" if self.kind == "change" else core) + f" {test} {number(self.threshold)}"


@dataclass
class Claim:
    """A claim of the paper: its words, the numbers that bear on it, its rule and its verdict.

    The report's claims are defined in this module and measured by
    :func:`evaluate_claims`.

    Parameters
    ----------
    id : str
        The claim's label, section and letter (``"4.1"``, ``"5b"``).
    section : str
        The paper's section.
    quote : str
        The claim's words, quoted from the paper.
    rows : list of tuple of str
        Keys (case, signal, statistic) of the numbers the report shows for it.
    conditions : list of Condition
        The rule's conditions; empty when the claim names nothing to test.
    combine : {"all", "any"}
        How the conditions combine into the verdict.
    rule : str
        The rule in words.
    reasons : dict of str to str
        Verdict → one sentence of reason.
    verdict : str
        ``"supported"``, ``"contradicted"`` or ``"not testable as stated"``
        (empty until evaluated).
    notes : list of str
        Remarks shown with the claim.

    Examples
    --------
    >>> from fullcar.paper.report import Claim, Condition
    >>> claim = Claim("x", "4.1", "The vibration is suppressed.",
    ...               [("passive", "seat acceleration", "rms"), ("LQ", "seat acceleration", "rms")],
    ...               [Condition("ratio", ("LQ", "seat acceleration", "rms"),
    ...                          ("passive", "seat acceleration", "rms"), "<=", 0.7)],
    ...               "all", "supported if the seat RMS falls to at most 70 %",
    ...               {"supported": "It falls by more than 30 %.", "contradicted": "It does not."})
    >>> claim.verdict = "supported"
    >>> claim.reason
    'It falls by more than 30 %.'
    """

    id: str
    section: str
    quote: str
    rows: list
    conditions: list
    combine: str
    rule: str
    reasons: dict
    verdict: str = ""
    notes: list = field(default_factory=list)

    @property
    def reason(self) -> str:
        """The sentence of reason for the verdict (empty before evaluation).

        Returns
        -------
        str
            ``reasons[verdict]``, or ``""``.

        Examples
        --------
        >>> from fullcar.paper.report import Claim
        >>> claim = Claim("5d", "5", "...", [], [], "all", "none", {"not testable as stated": "Names no reference."})
        >>> claim.reason
        ''
        >>> claim.verdict = "not testable as stated"
        >>> claim.reason
        'Names no reference.'
        """
        return self.reasons.get(self.verdict, "")


def _claims(scheme: str) -> list[Claim]:
    s = scheme
    f8, f7 = "fig2: 8-DOF: seat, coherence, delay", "fig2: full car (7-DOF, no seat)"
    floor = "floor acceleration under the seat"
    nocoh = "fig2: 8-DOF without left/right coherence"
    uncorr = "fig2: 8-DOF without delay: front/rear uncorrelated"
    tau0 = "fig2: 8-DOF without delay: tau = 0, fully correlated"
    heave, pitch, seat = "body heave acceleration", "body pitch acceleration", "seat acceleration"
    travel = "left front working space"
    none, preview = "law: no road knowledge", "law: wheelbase preview"
    correlated = "law: preview + coherence (correlated noise)"
    filters = "law: preview + coherence (common/difference filters)"
    aw = ("seat acceleration", "a_w Wk")
    effect = ("seat acceleration", "active / passive")
    eight_dof = f"{s} (8-DOF design)"
    return [
        Claim("2.3a", "2.3", "The seat and passengers strongly affect the vibration of the car, which is related to "
              "the ride comfort.",
              [(f8, heave, "rms"), (f7, heave, "rms"), (f8, pitch, "rms"), (f7, pitch, "rms"), (f8, seat, "rms"),
               (f7, floor, "rms")],
              [Condition("change", (f8, heave, "rms"), (f7, heave, "rms"), ">=", 0.10),
               Condition("change", (f8, pitch, "rms"), (f7, pitch, "rms"), ">=", 0.10)], "any",
              "supported if the body's heave or pitch RMS acceleration on the 8-DOF car differs from the 7-DOF "
              "model's by at least 10 %",
              {"supported": "The seat's own motion changes how the body moves.",
               "contradicted": "The body moves alike with and without the seat's own degree of freedom; what "
                               "differs is the seat itself, whose acceleration differs from the floor's under it "
                               "(the last two rows)."}),
        Claim("2.3b", "2.3", "The influence of the cross-correlation between left and right track inputs and "
              "wheelbase time delay between the front and rear inputs is not neglectable.",
              [(f8, seat, "rms"), (nocoh, seat, "rms"), (f8, pitch, "rms"), (uncorr, pitch, "rms"),
               (tau0, pitch, "rms")],
              [Condition("change", (nocoh, seat, "rms"), (f8, seat, "rms"), ">=", 0.10),
               Condition("change", (uncorr, pitch, "rms"), (f8, pitch, "rms"), ">=", 0.10)], "all",
              "supported if leaving out the left/right coherence changes the seat RMS by at least 10 % and "
              "leaving out the delay (front and rear uncorrelated) changes the pitch RMS by at least 10 %; the "
              "other reading of 'without delay' (τ = 0, front and rear the same) is shown beside it",
              {"supported": "Both input correlations change the passive response by more than a tenth.",
               "contradicted": "At least one of the two correlations changes the response by less than a tenth."}),
        Claim("4.1", "4.1", "The response of vehicle vibration is greatly suppressed and quickly damped, which "
              "verifies the effect of the active suspension.",
              [("passive", heave, "rms"), (s, heave, "rms"), ("passive", seat, "rms"), (s, seat, "rms"),
               ("passive", heave, "step settling"), (s, heave, "step settling")],
              [Condition("ratio", (s, heave, "rms"), ("passive", heave, "rms"), "<=", 0.7),
               Condition("ratio", (s, seat, "rms"), ("passive", seat, "rms"), "<=", 0.7),
               Condition("ratio", (s, heave, "step settling"), ("passive", heave, "step settling"), "<=", 1.0)],
              "all",
              "supported if the active car's body and seat RMS accelerations are at most 70 % of the passive car's "
              "('greatly suppressed') and its body acceleration settles no later after the step ('quickly damped')",
              {"supported": "The road-relative LQ law suppresses and damps the vibration.",
               "contradicted": "The active car misses one of the thresholds."}),
        Claim("4.2a", "4.2", "Through applying the controllers designed by the 7DOF model to the 8DOF vehicle model, "
              "it is demonstrated that the seat, passengers, cross-correlation between left and right hand tracks, "
              "and wheelbase time delay between front and rear inputs greatly influence the control effect.",
              [("effect: 8-DOF car", *effect), ("effect: 7-DOF design model (floor under the seat)", *effect),
               ("effect: 8-DOF car without coherence", *effect),
               ("effect: 8-DOF car without delay (uncorrelated)", *effect)],
              [Condition("change", ("effect: 7-DOF design model (floor under the seat)", *effect),
                         ("effect: 8-DOF car", *effect), ">=", 0.10),
               Condition("change", ("effect: 8-DOF car without coherence", *effect), ("effect: 8-DOF car", *effect),
                         ">=", 0.10),
               Condition("change", ("effect: 8-DOF car without delay (uncorrelated)", *effect),
                         ("effect: 8-DOF car", *effect), ">=", 0.10)], "any",
              "the control effect is the active over the passive seat RMS (floor under the seat on the 7-DOF "
              "model); supported if the seat, the coherence or the delay changes it by at least 10 %",
              {"supported": "Which car and which road the law meets changes how much it achieves.",
               "contradicted": "The control effect is nearly the same on every model and road."}),
        Claim("4.2b", "4.2", "The controller designed by using the 7DOF model reduces not only the vibration of the "
              "seat, but also the suspension working space. For both high precision and low cost, it is feasible "
              "to design the controller based on the 7DOF model.",
              [("passive", seat, "rms"), (s, seat, "rms"), ("passive", travel, "rms"), (s, travel, "rms"),
               (s, *aw), (eight_dof, *aw)],
              [Condition("ratio", (s, seat, "rms"), ("passive", seat, "rms"), "<=", 1.0),
               Condition("ratio", (s, travel, "rms"), ("passive", travel, "rms"), "<=", 1.0),
               Condition("change", (s, *aw), (eight_dof, *aw), "<=", 0.05)], "all",
              "supported if the 7-DOF design lowers the seat and working-space RMS below the passive car's and "
              "its seat a_w is within 5 % of the same scheme designed on the 8-DOF car",
              {"supported": "The 7-DOF design does both, and designing on the 8-DOF car gains nothing.",
               "contradicted": "One of the three conditions fails."}),
        Claim("5a", "5", "The results show that the acceleration of the body and seat are reduced obviously. So the "
              "8DOF vehicle model is applicable.",
              [("passive", heave, "rms"), (s, heave, "rms"), ("passive", seat, "rms"), (s, seat, "rms")],
              [Condition("ratio", (s, heave, "rms"), ("passive", heave, "rms"), "<=", 0.7),
               Condition("ratio", (s, seat, "rms"), ("passive", seat, "rms"), "<=", 0.7)], "all",
              "supported if the body and seat RMS accelerations fall to at most 70 % of the passive car's",
              {"supported": "Both fall by more than 30 %.", "contradicted": "One falls by less than 30 %."}),
        Claim("5b", "5", "The inclusion of the effect of cross-correlation between the left and right track "
              "profiles in the derivation of the control laws does not result in any improvements in performance.",
              [(preview, *aw), (correlated, *aw), (filters, *aw), (preview, pitch, "rms"), (filters, pitch, "rms")],
              [Condition("ratio", (correlated, *aw), (preview, *aw), ">=", 0.95),
               Condition("ratio", (filters, *aw), (preview, *aw), ">=", 0.95)], "all",
              "supported if neither way of putting coherence into the law (correlated noise; common and "
              "difference filters) lowers the seat a_w of the preview law by more than 5 %",
              {"supported": "As correlated noise the gain is identical (the full-state H2 gain does not depend "
                            "on the noise covariance); as filters only the feedforward changes, by little.",
               "contradicted": "A coherence model in the law improves comfort by more than 5 %."}),
        Claim("5c", "5", "The inclusion of the effect of the front to rear wheel correlation due to the wheel base "
              "time delay is, however, very important to the deduction of the control algorithms.",
              [(none, *aw), (preview, *aw), (none, pitch, "rms"), (preview, pitch, "rms")],
              [Condition("ratio", (preview, *aw), (none, *aw), "<=", 0.95),
               Condition("ratio", (preview, pitch, "rms"), (none, pitch, "rms"), "<=", 0.95)], "any",
              "supported if wheelbase preview in the law lowers the seat a_w or the pitch RMS by at least 5 %",
              {"supported": "Knowing the road the front wheels met lets the rear actuators act ahead.",
               "contradicted": "Preview changes the result by less than 5 %."}),
        Claim("5d", "5", "By combining the 8DOF vehicle model and 7DOF control model, the control results are greatly "
              "improved.",
              [("passive", *aw), (s, *aw)], [], "all",
              "none: 'greatly improved' names no reference to improve on; every active result here already "
              "combines the two models",
              {"not testable as stated": "The numbers show the combination against the passive car, which is "
                                         "claim 5a."}),
    ]


def evaluate_claims(rows: list[dict], scheme: str) -> list[Claim]:
    """The claims with their conditions measured on ``rows`` (``PaperResults.results()``) and their verdicts.

    Parameters
    ----------
    rows : list of dict
        The numbers, with keys ``case``, ``signal``, ``statistic``, ``unit``
        and ``value`` (SI units), as ``PaperResults.results()`` gives them
        and ``results.csv`` holds them.
    scheme : str
        The scheme of Figs. 4 and 5, the active case of the claims.

    Returns
    -------
    list of Claim
        Every claim, its conditions measured and its verdict set.

    Raises
    ------
    KeyError
        ``rows`` lacks a number a claim's rule needs.

    Examples
    --------
    The full run (``reproduce`` takes a few seconds):

    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.report import evaluate_claims
    >>> results = reproduce()  # doctest: +SKIP
    >>> claims = evaluate_claims(results.results(), results.setup.scheme)  # doctest: +SKIP

    The verdicts follow from the numbers alone. A car whose every number is
    the same (an active law that changes nothing) contradicts the claims of
    improvement and supports the claims that something makes no difference:

    >>> from fullcar.paper.reproduce import FIG2_MODELS, LAW_VARIANTS
    >>> effects = ["8-DOF car", "7-DOF design model (floor under the seat)", "8-DOF car without coherence",
    ...            "8-DOF car without delay (uncorrelated)"]
    >>> cases = (["passive", "li-chen", "li-chen (8-DOF design)"] + [f"fig2: {label}" for label, *_ in FIG2_MODELS]
    ...          + [f"law: {label}" for label, *_ in LAW_VARIANTS] + [f"effect: {e}" for e in effects])
    >>> signals = ["body heave acceleration", "body pitch acceleration", "seat acceleration",
    ...            "floor acceleration under the seat", "left front working space"]
    >>> statistics = ["rms", "a_w Wk", "step settling", "active / passive"]
    >>> rows = [{"case": c, "signal": s, "statistic": t, "unit": "-", "value": 1.0}
    ...         for c in cases for s in signals for t in statistics]
    >>> from fullcar.paper.report import evaluate_claims
    >>> for claim in evaluate_claims(rows, "li-chen"):
    ...     print(claim.id, claim.verdict)
    2.3a contradicted
    2.3b contradicted
    4.1 contradicted
    4.2a contradicted
    4.2b supported
    5a contradicted
    5b supported
    5c contradicted
    5d not testable as stated
    """
    values = {(r["case"], r["signal"], r["statistic"]): r["value"] for r in rows}
    claims = _claims(scheme)
    for claim in claims:
        for c in claim.conditions:
            c.a_value, c.b_value = values[c.a], values[c.b]
            ratio = c.a_value / c.b_value
            c.measured = abs(ratio - 1) if c.kind == "change" else ratio
            c.holds = c.measured <= c.threshold if c.test == "<=" else c.measured >= c.threshold
        if not claim.conditions:
            claim.verdict = "not testable as stated"
        else:
            held = [c.holds for c in claim.conditions]
            claim.verdict = "supported" if (all(held) if claim.combine == "all" else any(held)) else "contradicted"
    return claims


def claim_rows(claims: list[Claim]):
    """Rows of claims.csv (:data:`CLAIM_COLUMNS`); values with ten significant digits.

    Parameters
    ----------
    claims : list of Claim
        Claims measured by :func:`evaluate_claims`.

    Yields
    ------
    list of str
        One row per condition (one per claim without conditions), in the
        order of :data:`CLAIM_COLUMNS`.

    Examples
    --------
    >>> from fullcar.paper.report import CLAIM_COLUMNS, Claim, Condition, claim_rows
    >>> condition = Condition("ratio", ("LQ", "seat acceleration", "rms"), ("passive", "seat acceleration", "rms"),
    ...                       "<=", 0.7, measured=0.5273, holds=True, a_value=0.357, b_value=0.677)
    >>> claim = Claim("4.1", "4.1", "...", [], [condition], "all", "...", {}, verdict="supported")
    >>> row = dict(zip(CLAIM_COLUMNS, next(claim_rows([claim]))))
    >>> row["a value"], row["b value"], row["measured"], row["holds"], row["verdict"]
    ('0.357', '0.677', '0.5273', 'True', 'supported')
    """
    for claim in claims:
        for c in claim.conditions:
            yield [claim.id, claim.combine, c.kind, *c.a, f"{c.a_value:.10g}", *c.b, f"{c.b_value:.10g}", f"{c.measured:.10g}",
                   c.test, f"{c.threshold:g}", str(c.holds), claim.verdict]
        if not claim.conditions:
            yield [claim.id, claim.combine] + [""] * (len(CLAIM_COLUMNS) - 3) + [claim.verdict]


def _value_table(rows, values) -> list[str]:
    out = ["| case | signal | statistic | value | unit |", "|---|---|---|---|---|"]
    for key in rows:
        value, unit = values[key]
        out.append(f"| {key[0]} | {key[1]} | {key[2]} | {number(value)} | {unit} |")
    return out


def render(results, claims: list[Claim], rows: list[dict]) -> str:
    """report.md: setup, every claim with its numbers, rule and verdict, then errata, schemes, comfort, margins.

    Parameters
    ----------
    results : PaperResults
        The reproduction (its ``setup``, ``findings``, ``active_psd`` and
        ``control_laws`` are read).
    claims : list of Claim
        From :func:`evaluate_claims` on ``rows``.
    rows : list of dict
        ``results.results()``: every number the report quotes.

    Returns
    -------
    str
        The Markdown text, ending in a newline.

    Examples
    --------
    The full run writes this as ``report.md`` (``fullcar paper``):

    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.report import evaluate_claims, render
    >>> results = reproduce()  # doctest: +SKIP
    >>> rows = results.results()  # doctest: +SKIP
    >>> text = render(results, evaluate_claims(rows, results.setup.scheme), rows)  # doctest: +SKIP

    A stand-in for the results with the passive car's numbers only and no
    claims still gets its tables; its comfort table:

    >>> from types import SimpleNamespace
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> from fullcar.paper.report import render
    >>> statistics = {"seat acceleration": ["a_w Wk", "rms"], "left front dynamic tyre load": ["rms"],
    ...               "left front working space": ["rms", "step peak", "end of step window"],
    ...               "left front actuator force": ["rms"]}
    >>> rows = [{"case": "passive", "signal": signal, "statistic": t, "unit": "-", "value": 0.5}
    ...         for signal, names in statistics.items() for t in names]
    >>> stand_in = SimpleNamespace(setup=PaperSetup(), findings=None, active_psd={},
    ...                            control_laws=SimpleNamespace(rows=[]))
    >>> print(*render(stand_in, [], rows).splitlines()[19:22], sep="\\n")
    | case | seat a_w Wk [m/s^2] | likely reaction (ISO 2631-1 Annex C) |
    |---|---|---|
    | passive | 0.5 | a little uncomfortable, fairly uncomfortable |
    """
    from fullcar.comfort import comfort_reactions

    values = {(r["case"], r["signal"], r["statistic"]): (r["value"], r["unit"]) for r in rows}
    s = results.setup
    out = [
        "# Li & Chen (2002), reproduced: the claims, the numbers and the verdicts",
        "",
        "<!-- Written by `fullcar paper`; every number is in results.csv (case, signal, statistic) "
        "or claims.csv. -->",
        "",
        f"Setup: the default passenger car; ISO 8608 class {s.road_class} road at {s.speed:g} m/s with isotropic "
        f"left/right coherence and the exact wheelbase delay; a {s.step_height * 100:g} cm step under the "
        f"{s.step_side} wheels. Control: the `{s.scheme}` scheme designed on the 7-DOF model (seat {s.seat_rule}) "
        "and applied road-relative, u = −K(x − X_r r), to the 8-DOF car. SI units.",
        "",
        "A verdict is *supported* when the claim's rule holds on the numbers, *contradicted* when it does not, and "
        "*not testable as stated* when the claim names nothing to measure.",
        "",
        "| claim | verdict |",
        "|---|---|",
    ]
    out += [f"| {c.id} | {c.verdict} |" for c in claims]
    for claim in claims:
        out += ["", f"## Claim {claim.id} (section {claim.section})", "", f"> {claim.quote}", ""]
        out += _value_table(claim.rows, values)
        out += ["", f"Rule: {claim.rule}" + (f" ({claim.combine} of the conditions below)." if claim.conditions
                                            else "."), ""]
        if claim.conditions:
            out += ["| condition | measured | holds |", "|---|---|---|"]
            out += [f"| {c.text()} | {number(c.measured)} | {'yes' if c.holds else 'no'} |" for c in claim.conditions]
            out.append("")
        out += [f"**Verdict: {claim.verdict}.** {claim.reason}"]
    if results.findings is not None:
        out += ["", "## Errata of the printed equations", "",
                f"The paper check finds {len(results.findings)} discrepancies between the printed equations "
                "(1)–(8) and the derivation (`fullcar check-paper`, docs/paper-errata.md).", "",
                "| equation | term | kind |", "|---|---|---|"]
        out += [f"| {f['equation']} | {f['term']} | {f['kind']} |" for f in results.findings]
    cases = ["passive"] + list(results.active_psd)
    out += ["", "## Schemes on the random road and in the step", "",
            "| case | seat a_w Wk [m/s^2] | seat rms [m/s^2] | working space rms [m] | tyre load rms [N] | "
            "force rms [N] | step peak working space [m] | working space at the end of the step window [m] |",
            "|---|---|---|---|---|---|---|---|"]
    for case in cases:
        cells = [values[(case, "seat acceleration", "a_w Wk")][0], values[(case, "seat acceleration", "rms")][0],
                 values[(case, "left front working space", "rms")][0],
                 values[(case, "left front dynamic tyre load", "rms")][0],
                 values[(case, "left front actuator force", "rms")][0],
                 values[(case, "left front working space", "step peak")][0],
                 values[(case, "left front working space", "end of step window")][0]]
        out.append(f"| {case} | " + " | ".join(number(v) for v in cells) + " |")
    out += ["", "## ISO 2631-1 comfort", "", "| case | seat a_w Wk [m/s^2] | likely reaction (ISO 2631-1 Annex C) |",
            "|---|---|---|"]
    for case in cases:
        a_w = values[(case, "seat acceleration", "a_w Wk")][0]
        out.append(f"| {case} | {number(a_w)} | {', '.join(comfort_reactions(a_w))} |")
    out += ["", "## Closed-loop margins and road holding", "",
            f"The `{s.scheme}` scheme under each road model, on the 8-DOF car (margins at the actuator commands).", "",
            "| case | sigma_min(I+L) | phase margin [deg] | wheel hop damping | tyre load rms / static |",
            "|---|---|---|---|---|"]
    for row in results.control_laws.rows:
        case = f"law: {row['case']}"
        cells = []
        for signal, statistic in (("loop at the actuators", "sigma_min(I+L)"),
                                  ("loop at the actuators", "phase margin"),
                                  ("wheel hop", "damping ratio"),
                                  ("dynamic tyre load / static load", "largest rms")):
            cells.append(number(values[(case, signal, statistic)][0]) if (case, signal, statistic) in values else "—")
        out.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"
