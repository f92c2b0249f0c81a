"""The paper's claims and conclusions, each with the signals the paper names, a rule per factor and a verdict.

Every number comes from the reproduction's ``results.csv`` rows (case,
signal, statistic, unit, value). A claim names one or more *factors* (the
seat, the coherence, the delay, ...); each factor's rule is a list of
conditions on those numbers — a ratio a/b against a threshold, or a relative
change |a/b − 1| against one — combined by "all" or "any" into the factor's
verdict, and the claim's verdict is a stated rule over its factors' verdicts
("all": supported where every named factor is; "any": where one is). A
verdict is *supported* when its rule holds, *contradicted* when it does not,
and *not testable as stated* when the claim names no quantity to test.

Each claim lists the signals the paper's own figure or sentence names
(``named``); its conditions test exactly those (:attr:`Claim.signals`), a
model without a seat standing in with the floor under the seat mount
(:data:`STAND_INS`). ``claims.csv`` holds every condition, at every operating
condition of the robustness table, with its two numbers, so that every
verdict can be re-derived from the file alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Condition", "Factor", "Claim", "CLAIM_COLUMNS", "STAND_INS", "claims", "evaluate_claims", "claim_rows",
           "number"]

#: Columns of claims.csv: one row per condition and operating condition.
CLAIM_COLUMNS = ("claim", "speed [m/s]", "road class", "factor", "factor combine", "kind", "a case", "a signal",
                 "a statistic", "a value", "b case", "b signal", "b statistic", "b value", "measured", "test",
                 "threshold", "holds", "factor verdict", "claim combine", "verdict")

#: Signals that stand in, on a model without a seat, for the one the paper names.
STAND_INS = {"floor acceleration under the seat": "seat acceleration"}

SUPPORTED, CONTRADICTED, UNTESTABLE = "supported", "contradicted", "not testable as stated"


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
    >>> from fullcar.paper.claims import number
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
    >>> from fullcar.paper.claims import Condition
    >>> condition = Condition("ratio", ("li-chen", "seat acceleration", "rms"),
    ...                       ("passive", "seat acceleration", "rms"), "<=", 0.7)
    >>> condition.text()
    'seat acceleration rms: li-chen / passive ≤ 0.7'
    >>> condition.measure({condition.a: 0.35, condition.b: 0.70})
    True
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
        >>> from fullcar.paper.claims import Condition
        >>> Condition("change", ("a", "seat acceleration", "rms"), ("b", "seat acceleration", "rms"), ">=", 0.1).text()
        'abs(seat acceleration rms: a / b − 1) ≥ 0.1'
        """
        same = self.a[1:] == self.b[1:]
        shown = f"{self.a[0]} / {self.b[0]}" if same else f"({', '.join(self.a)}) / ({', '.join(self.b)})"
        core = f"{self.a[1]} {self.a[2]}: {shown}" if same else shown
        test = "≤" if self.test == "<=" else "≥"
        return (f"abs({core} − 1)" if self.kind == "change" else core) + f" {test} {number(self.threshold)}"

    def measure(self, values: dict) -> bool:
        """Measure the condition on ``values`` (key → number); sets and returns ``holds``.

        Parameters
        ----------
        values : dict of tuple to float
            Numbers by key (case, signal, statistic).

        Returns
        -------
        bool
            Whether the test holds.

        Raises
        ------
        KeyError
            ``values`` lacks one of the two keys.

        Examples
        --------
        >>> from fullcar.paper.claims import Condition
        >>> c = Condition("change", ("x", "s", "rms"), ("y", "s", "rms"), ">=", 0.1)
        >>> c.measure({("x", "s", "rms"): 1.05, ("y", "s", "rms"): 1.0}), round(c.measured, 3)
        (False, 0.05)
        """
        self.a_value, self.b_value = values[self.a], values[self.b]
        ratio = self.a_value / self.b_value
        self.measured = abs(ratio - 1) if self.kind == "change" else ratio
        self.holds = bool(self.measured <= self.threshold if self.test == "<=" else self.measured >= self.threshold)
        return self.holds


@dataclass
class Factor:
    """One factor a claim names, with its conditions combined by ``combine`` into its verdict.

    Parameters
    ----------
    name : str
        The factor in the paper's words (``"the seat and passengers"``).
    conditions : list of Condition
        What is measured for it.
    combine : {"all", "any"}
        The factor is supported when all (any) of its conditions hold.
    verdict : str
        Set by :meth:`evaluate`.

    Examples
    --------
    >>> from fullcar.paper.claims import Condition, Factor
    >>> f = Factor("suppressed", [Condition("ratio", ("a", "s", "rms"), ("p", "s", "rms"), "<=", 0.7)])
    >>> f.evaluate({("a", "s", "rms"): 0.5, ("p", "s", "rms"): 1.0})
    'supported'
    """

    name: str
    conditions: list
    combine: str = "all"
    verdict: str = ""

    def evaluate(self, values: dict) -> str:
        """Measure every condition on ``values``; set and return the factor's verdict.

        Parameters
        ----------
        values : dict of tuple to float
            Numbers by key (case, signal, statistic).

        Returns
        -------
        str
            ``"supported"`` or ``"contradicted"``.

        Examples
        --------
        >>> from fullcar.paper.claims import Condition, Factor
        >>> c = [Condition("ratio", ("a", "s", k), ("p", "s", k), "<=", 0.7) for k in ("rms", "peak")]
        >>> values = {("a", "s", "rms"): 0.5, ("p", "s", "rms"): 1.0, ("a", "s", "peak"): 0.9, ("p", "s", "peak"): 1.0}
        >>> Factor("x", c, "all").evaluate(values), Factor("x", c, "any").evaluate(values)
        ('contradicted', 'supported')
        """
        held = [c.measure(values) for c in self.conditions]
        self.verdict = SUPPORTED if (all(held) if self.combine == "all" else any(held)) else CONTRADICTED
        return self.verdict


@dataclass
class Claim:
    """A claim of the paper: its words, the signals it names, its factors' rules and its verdict.

    Parameters
    ----------
    id : str
        The claim's label, section and letter (``"4.1"``, ``"5b"``).
    section : str
        The paper's section.
    quote : str
        The claim's words, quoted from the paper.
    named : tuple of str
        The signals the paper's figure or sentence names for it.
    source : str
        Where the paper names them (``"Fig. 4 (a) body pitch, (b) seat acceleration"``).
    rows : list of tuple of str
        Keys (case, signal, statistic) of the numbers the report shows beside the rule.
    factors : list of Factor
        The factors the claim names, each with its rule; empty when nothing is testable.
    combine : {"all", "any"}
        The claim's verdict from its factors' verdicts.
    rule : str
        The rule in words.
    reasons : dict of str to str
        Verdict → one sentence of reason.
    verdict : str
        ``"supported"``, ``"contradicted"`` or ``"not testable as stated"`` (empty until evaluated).
    notes : list of str
        Remarks shown with the claim.

    Examples
    --------
    >>> from fullcar.paper.claims import Claim, Condition, Factor
    >>> c = Condition("ratio", ("LQ", "seat acceleration", "rms"), ("passive", "seat acceleration", "rms"), "<=", 0.7)
    >>> claim = Claim("x", "4.1", "The vibration is suppressed.", ("seat acceleration",), "Fig. 4 (b)",
    ...               [], [Factor("suppressed", [c])], "all", "supported if the seat RMS falls to at most 70 %",
    ...               {"supported": "It falls by more than 30 %.", "contradicted": "It does not."})
    >>> claim.evaluate({c.a: 0.35, c.b: 0.70})
    'supported'
    >>> claim.reason, claim.signals
    ('It falls by more than 30 %.', ('seat acceleration',))
    """

    id: str
    section: str
    quote: str
    named: tuple
    source: str
    rows: list
    factors: list
    combine: str
    rule: str
    reasons: dict
    verdict: str = ""
    notes: list = field(default_factory=list)

    @property
    def reason(self) -> str:
        """The sentence of reason for the verdict (empty before evaluation).

        Examples
        --------
        >>> from fullcar.paper.claims import Claim
        >>> claim = Claim("5d", "5", "...", (), "", [], [], "all", "none", {"not testable as stated": "No reference."})
        >>> claim.reason
        ''
        """
        return self.reasons.get(self.verdict, "")

    @property
    def conditions(self) -> list:
        """Every condition of every factor, in order.

        Examples
        --------
        >>> from fullcar.paper.claims import claims
        >>> len(next(c for c in claims("li-chen") if c.id == "4.1").conditions)
        4
        """
        return [c for f in self.factors for c in f.conditions]

    @property
    def signals(self) -> tuple:
        """The signals the rule tests (stand-ins mapped to what they stand for), in first-use order.

        Examples
        --------
        >>> from fullcar.paper.claims import claims
        >>> next(c for c in claims("li-chen") if c.id == "4.1").signals
        ('body pitch acceleration', 'seat acceleration')
        """
        seen = []
        for c in self.conditions:
            for key in (c.a, c.b):
                signal = STAND_INS.get(key[1], key[1])
                if signal not in seen:
                    seen.append(signal)
        return tuple(seen)

    def evaluate(self, values: dict) -> str:
        """Measure every factor on ``values``; set and return the verdict.

        Parameters
        ----------
        values : dict of tuple to float
            Numbers by key (case, signal, statistic).

        Returns
        -------
        str
            The verdict.

        Examples
        --------
        >>> from fullcar.paper.claims import Claim
        >>> Claim("5d", "5", "...", (), "", [], [], "all", "none", {}).evaluate({})
        'not testable as stated'
        """
        if not self.factors:
            self.verdict = UNTESTABLE
            return self.verdict
        held = [f.evaluate(values) == SUPPORTED for f in self.factors]
        self.verdict = SUPPORTED if (all(held) if self.combine == "all" else any(held)) else CONTRADICTED
        return self.verdict


def claims(scheme: str) -> list[Claim]:
    """The paper's claims (sections 2.3, 4.1, 4.2) and conclusions (5 a–e), not yet evaluated.

    Thresholds put the paper's words into numbers: "greatly" suppressed or
    reduced obviously, at most 70 % of the passive value; "strongly affect",
    "not neglectable", "greatly influence", a change of at least 10 %; "no
    improvement", no gain of 5 % or more; "very important", "should be
    considered", a gain of at least 5 %; "feasible", within 5 % of the design
    that includes what the simpler one leaves out.

    Parameters
    ----------
    scheme : str
        The scheme of Figs. 4 and 5, the active case of the claims.

    Returns
    -------
    list of Claim
        In the paper's order.

    Examples
    --------
    >>> from fullcar.paper.claims import claims
    >>> [c.id for c in claims("li-chen")]
    ['2.3a', '2.3b', '4.1', '4.2a', '4.2b', '5a', '5b', '5c', '5d', '5e']
    """
    s = scheme
    f8, f7 = "fig2: 8-DOF: seat, coherence, delay", "fig2: full car (7-DOF, no seat)"
    nocoh = "fig2: 8-DOF without left/right coherence"
    uncorr = "fig2: 8-DOF without delay: front/rear uncorrelated"
    tau0 = "fig2: 8-DOF without delay: tau = 0, fully correlated"
    heave, pitch, seat = "body heave acceleration", "body pitch acceleration", "seat acceleration"
    floor = "floor acceleration under the seat"
    left, right = "left front working space", "right front working space"
    none, preview = "law: no road knowledge", "law: wheelbase preview"
    correlated = "law: preview + coherence (correlated noise)"
    filters = "law: preview + coherence (common/difference filters)"
    e8, e7 = "effect: 8-DOF car", "effect: 7-DOF design model (floor under the seat)"
    enocoh, euncorr = "effect: 8-DOF car without coherence", "effect: 8-DOF car without delay (uncorrelated)"
    ratio = "active / passive"
    eight_dof = f"{s} (8-DOF design)"

    def change(a, b, signal, statistic, at_least=0.10, b_signal=None):
        return Condition("change", (a, signal, statistic), (b, b_signal or signal, statistic), ">=", at_least)

    def at_most(a, b, signal, statistic, bound):
        return Condition("ratio", (a, signal, statistic), (b, signal, statistic), "<=", bound)

    def at_least(a, b, signal, statistic, bound):
        return Condition("ratio", (a, signal, statistic), (b, signal, statistic), ">=", bound)

    fig2 = (pitch, seat)
    fig2_source = "Fig. 2: (a) vehicle body pitch acceleration, (b) seat acceleration"
    fig4_source = "Fig. 4: (a) body pitch acceleration, (b) seat acceleration"
    return [
        Claim("2.3a", "2.3", "The seat and passengers strongly affect the vibration of the car, which is related to "
              "the ride comfort.", fig2, fig2_source,
              [(f8, pitch, "rms"), (f7, pitch, "rms"), (f8, seat, "a_w Wk"), (f7, floor, "a_w Wk"),
               (f8, seat, "psd at 4 Hz"), (f7, floor, "psd at 4 Hz"), (f8, seat, "psd at 12 Hz"),
               (f7, floor, "psd at 12 Hz")],
              [Factor("on the body (Fig. 2a)", [change(f8, f7, pitch, "rms")]),
               Factor("at the occupant (Fig. 2b)", [change(f8, f7, seat, "a_w Wk", b_signal=floor)])], "any",
              "the 8-DOF car against the 7-DOF model without the seat's own motion, on the two panels of Fig. 2: "
              "the body pitch RMS, and the comfort-weighted a_w of the seat against the floor under its mount "
              "(what an occupant on a rigid seat feels); supported if either changes by at least 10 %",
              {SUPPORTED: "The seat's own motion changes what the occupant feels; the body's own motion hardly "
                          "changes (see the factor verdicts).",
               CONTRADICTED: "Neither the body's motion nor the vibration at the occupant changes by a tenth."}),
        Claim("2.3b", "2.3", "The influence of the cross-correlation between left and right track inputs and "
              "wheelbase time delay between the front and rear inputs is not neglectable.", fig2, fig2_source,
              [(f8, pitch, "rms"), (nocoh, pitch, "rms"), (uncorr, pitch, "rms"), (tau0, pitch, "rms"),
               (f8, seat, "rms"), (nocoh, seat, "rms"), (uncorr, seat, "rms"), (tau0, seat, "rms")],
              [Factor("left/right cross-correlation", [change(nocoh, f8, pitch, "rms"), change(nocoh, f8, seat, "rms")],
                      "any"),
               Factor("wheelbase time delay", [change(uncorr, f8, pitch, "rms"), change(uncorr, f8, seat, "rms")],
                      "any")], "all",
              "each factor left out of the passive 8-DOF car's road (no coherence; front and rear uncorrelated, "
              "the reading of 'without delay' that removes the correlation the delay carries); a factor is "
              "supported if it changes the pitch or the seat RMS of Fig. 2 by at least 10 %, the claim if both "
              "are; the other reading (τ = 0, front and rear the same) is shown beside it",
              {SUPPORTED: "Both input correlations change the passive response by more than a tenth.",
               CONTRADICTED: "At least one of the two correlations changes neither panel of Fig. 2 by a tenth."}),
        Claim("4.1", "4.1", "The response of vehicle vibration is greatly suppressed and quickly damped, which "
              "verifies the effect of the active suspension.", fig2, fig4_source,
              [("passive", pitch, "rms"), (s, pitch, "rms"), ("passive", seat, "rms"), (s, seat, "rms"),
               ("passive", pitch, "step settling"), (s, pitch, "step settling"),
               ("passive", seat, "step settling"), (s, seat, "step settling")],
              [Factor("greatly suppressed", [at_most(s, "passive", pitch, "rms", 0.7),
                                             at_most(s, "passive", seat, "rms", 0.7)]),
               Factor("quickly damped", [at_most(s, "passive", pitch, "step settling", 1.0),
                                         at_most(s, "passive", seat, "step settling", 1.0)])], "all",
              "Fig. 4's signals, body pitch and seat acceleration: 'greatly suppressed' if each RMS on the random "
              "road is at most 70 % of the passive car's; 'quickly damped' if each settles (stays within 5 % of "
              "its peak) no later than the passive car's after the step; supported if both factors are",
              {SUPPORTED: "The road-relative LQ law suppresses and damps both signals of Fig. 4.",
               CONTRADICTED: "The active car misses a threshold on a signal of Fig. 4 (see the factor verdicts)."}),
        Claim("4.2a", "4.2", "Through applying the controllers designed by the 7DOF model to the 8DOF vehicle model, "
              "it is demonstrated that the seat, passengers, cross-correlation between left and right hand tracks, "
              "and wheelbase time delay between front and rear inputs greatly influence the control effect.", fig2,
              fig4_source + " (the paper names no signal for 'the control effect'; its figures of the active car "
              "are Figs. 4 and 5, whose common signals these are)",
              [(e8, pitch, ratio), (e7, pitch, ratio), (enocoh, pitch, ratio), (euncorr, pitch, ratio),
               (e8, seat, ratio), (e7, floor, ratio), (enocoh, seat, ratio), (euncorr, seat, ratio)],
              [Factor("the seat and passengers", [change(e7, e8, pitch, ratio),
                                                   change(e7, e8, floor, ratio, b_signal=seat)], "any"),
               Factor("left/right cross-correlation", [change(enocoh, e8, pitch, ratio),
                                                       change(enocoh, e8, seat, ratio)], "any"),
               Factor("wheelbase time delay", [change(euncorr, e8, pitch, ratio),
                                               change(euncorr, e8, seat, ratio)], "any")], "all",
              "the control effect is the active over the passive RMS of body pitch and of seat acceleration "
              "(floor under the seat on the 7-DOF model); a factor is supported if taking it away (the 7-DOF "
              "model for the seat, no coherence, front and rear uncorrelated) changes either effect by at least "
              "10 %; the claim names all three as great influences, so it is supported if every factor is",
              {SUPPORTED: "Each named factor changes how much the law achieves by more than a tenth.",
               CONTRADICTED: "At least one named factor changes the control effect by less than a tenth (see the "
                             "factor verdicts)."}),
        Claim("4.2b", "4.2", "The controller designed by using the 7DOF model reduces not only the vibration of the "
              "seat, but also the suspension working space. For both high precision and low cost, it is feasible "
              "to design the controller based on the 7DOF model.", (seat, left, right),
              "Fig. 5 (the step, the section's subject): (b) seat acceleration, (c) left (front) and (d) right "
              "(front) suspension working space",
              [("passive", seat, "step peak"), (s, seat, "step peak"), ("passive", left, "step peak"),
               (s, left, "step peak"), ("passive", right, "step peak"), (s, right, "step peak"),
               (eight_dof, seat, "step peak"), (eight_dof, left, "step peak"), ("passive", seat, "rms"),
               (s, seat, "rms"), ("passive", left, "rms"), (s, left, "rms")],
              [Factor("reduces the seat vibration", [at_most(s, "passive", seat, "step peak", 1.0)]),
               Factor("reduces the suspension working space", [at_most(s, "passive", left, "step peak", 1.0),
                                                               at_most(s, "passive", right, "step peak", 1.0)]),
               Factor("feasible on the 7-DOF model", [
                   Condition("change", (s, seat, "step peak"), (eight_dof, seat, "step peak"), "<=", 0.05),
                   Condition("change", (s, left, "step peak"), (eight_dof, left, "step peak"), "<=", 0.05),
                   Condition("change", (s, right, "step peak"), (eight_dof, right, "step peak"), "<=", 0.05)])],
              "all",
              "on the step of Fig. 5: the 7-DOF design's peak seat acceleration and peak left and right front "
              "working space no larger than the passive car's, and each within 5 % of the same scheme designed on "
              "the 8-DOF car ('feasible'); supported if all three factors are (the random-road RMS, below the "
              "step rows, is shown for contrast)",
              {SUPPORTED: "On the step the 7-DOF design lowers the seat's and the working space's peaks, and "
                          "designing on the 8-DOF car gains nothing.",
               CONTRADICTED: "On the step the law does not lower every peak the claim names (see the factor "
                             "verdicts): an LQ law that stiffens the body against the road uses more working "
                             "space when the wheel meets a step, although its random-road RMS is lower."}),
        Claim("5a", "5", "The results show that the acceleration of the body and seat are reduced obviously. So the "
              "8DOF vehicle model is applicable.", (heave, pitch, seat),
              "the sentence (body and seat acceleration); the body's are Fig. 5 (a) body acceleration (heave) and "
              "Fig. 4 (a) body pitch acceleration",
              [("passive", heave, "rms"), (s, heave, "rms"), ("passive", pitch, "rms"), (s, pitch, "rms"),
               ("passive", seat, "rms"), (s, seat, "rms")],
              [Factor("the body's acceleration", [at_most(s, "passive", heave, "rms", 0.7),
                                                  at_most(s, "passive", pitch, "rms", 0.7)]),
               Factor("the seat's acceleration", [at_most(s, "passive", seat, "rms", 0.7)])], "all",
              "'reduced obviously' if each RMS acceleration on the random road is at most 70 % of the passive "
              "car's: the body's heave and pitch, and the seat; supported if both factors are. The inference "
              "'so the 8DOF model is applicable' is not testable as stated (no measure of applicability is named)",
              {SUPPORTED: "The body's and the seat's accelerations fall by more than 30 %.",
               CONTRADICTED: "One of the accelerations falls by less than 30 % (see the factor verdicts)."}),
        Claim("5b", "5", "The inclusion of the effect of cross-correlation between the left and right track "
              "profiles in the derivation of the control laws does not result in any improvements in performance. "
              "Hence, it can be ignored in deducing control algorithms for the full vehicle model.", fig2,
              fig4_source + " (the paper names no measure of 'performance')",
              [(preview, seat, "a_w Wk"), (correlated, seat, "a_w Wk"), (filters, seat, "a_w Wk"),
               (preview, pitch, "rms"), (correlated, pitch, "rms"), (filters, pitch, "rms")],
              [Factor("coherence as correlated noise", [at_least(correlated, preview, pitch, "rms", 0.95),
                                                        at_least(correlated, preview, seat, "a_w Wk", 0.95)]),
               Factor("coherence as common/difference filters", [at_least(filters, preview, pitch, "rms", 0.95),
                                                                 at_least(filters, preview, seat, "a_w Wk", 0.95)])],
              "all",
              "supported if neither way of putting coherence into the preview law lowers its pitch RMS or its "
              "seat a_w by 5 % or more",
              {SUPPORTED: "As correlated noise the gain is identical (the full-state H2 gain does not depend "
                          "on the noise covariance); as filters only the feedforward changes, by little.",
               CONTRADICTED: "A coherence model in the law improves a signal of Fig. 4 by more than 5 %."}),
        Claim("5c", "5", "The inclusion of the effect of the front to rear wheel correlation due to the wheel base "
              "time delay is, however, very important to the deduction of the control algorithms.", fig2,
              fig4_source + " (the paper names no measure of performance)",
              [(none, pitch, "rms"), (preview, pitch, "rms"), (none, seat, "a_w Wk"), (preview, seat, "a_w Wk")],
              [Factor("wheelbase time delay in the law", [at_most(preview, none, pitch, "rms", 0.95),
                                                          at_most(preview, none, seat, "a_w Wk", 0.95)], "any")],
              "all",
              "supported if wheelbase preview in the law lowers the pitch RMS or the seat a_w by at least 5 %",
              {SUPPORTED: "Knowing the road the front wheels met lets the rear actuators act ahead.",
               CONTRADICTED: "Preview changes neither signal of Fig. 4 by 5 %."}),
        Claim("5d", "5", "By combining the 8DOF vehicle model and 7DOF control model, the control results are greatly "
              "improved.", (), "none", [("passive", seat, "a_w Wk"), (s, seat, "a_w Wk")], [], "all",
              "none: 'greatly improved' names no reference to improve on; every active result here already "
              "combines the two models",
              {UNTESTABLE: "The numbers show the combination against the passive car, which is conclusion 5a."}),
        Claim("5e", "5", "As seat, passengers, and wheelbase time delay between front and rear inputs have a great "
              "influence on the performance of the control system, these factors should be considered in the "
              "design of the controller.", fig2, fig4_source + " (the paper names no measure of performance)",
              [(s, pitch, "rms"), (eight_dof, pitch, "rms"), (s, seat, "a_w Wk"), (eight_dof, seat, "a_w Wk"),
               (none, pitch, "rms"), (preview, pitch, "rms"), (none, seat, "a_w Wk"), (preview, seat, "a_w Wk")],
              [Factor("the seat and passengers in the design", [at_most(eight_dof, s, pitch, "rms", 0.95),
                                                                at_most(eight_dof, s, seat, "a_w Wk", 0.95)], "any"),
               Factor("wheelbase time delay in the design", [at_most(preview, none, pitch, "rms", 0.95),
                                                             at_most(preview, none, seat, "a_w Wk", 0.95)], "any")],
              "all",
              "'should be considered in the design': a factor is supported if the design that includes it (the "
              "seat: the same scheme designed on the 8-DOF car; the delay: wheelbase preview) lowers the pitch RMS "
              "or the seat a_w by at least 5 % against the design without it; supported if both are. The premise "
              "(their influence on the control effect) is claim 4.2a",
              {SUPPORTED: "Including each factor in the design improves the ride.",
               CONTRADICTED: "Including the seat in the design gains nothing — the paper's own 4.2b says the 7-DOF "
                             "design suffices — so the conclusion holds for the delay only (see the factor "
                             "verdicts)."}),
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
    The verdicts follow from the numbers alone. A car whose every number is
    the same (an active law that changes nothing) contradicts the claims of
    improvement and influence, and supports those that something makes no
    difference:

    >>> from fullcar.paper.claims import claims, evaluate_claims
    >>> keys = {key for claim in claims("li-chen") for c in claim.conditions for key in (c.a, c.b)}
    >>> rows = [{"case": c, "signal": s, "statistic": t, "unit": "-", "value": 1.0} for c, s, t in keys]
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
    5e contradicted
    """
    values = {(r["case"], r["signal"], r["statistic"]): r["value"] for r in rows}
    out = claims(scheme)
    for claim in out:
        claim.evaluate(values)
    return out


def claim_rows(claims: list[Claim], speed: float, road_class: str):
    """Rows of claims.csv (:data:`CLAIM_COLUMNS`) at one operating condition; values with ten significant digits.

    Parameters
    ----------
    claims : list of Claim
        Claims measured by :func:`evaluate_claims`.
    speed : float
        The condition's speed, m/s.
    road_class : str
        Its ISO 8608 road class.

    Yields
    ------
    list of str
        One row per condition (one per claim without conditions), in the
        order of :data:`CLAIM_COLUMNS`.

    Examples
    --------
    >>> from fullcar.paper.claims import CLAIM_COLUMNS, Claim, Condition, Factor, claim_rows
    >>> c = Condition("ratio", ("LQ", "seat acceleration", "rms"), ("passive", "seat acceleration", "rms"), "<=", 0.7)
    >>> claim = Claim("4.1", "4.1", "...", (), "", [], [Factor("suppressed", [c])], "all", "...", {})
    >>> _ = claim.evaluate({c.a: 0.357, c.b: 0.677})
    >>> row = dict(zip(CLAIM_COLUMNS, next(claim_rows([claim], 20.0, "C"))))
    >>> row["a value"], row["b value"], row["measured"], row["holds"], row["factor verdict"], row["verdict"]
    ('0.357', '0.677', '0.5273264402', 'True', 'supported', 'supported')
    """
    for claim in claims:
        where = [claim.id, f"{speed:g}", road_class]
        for factor in claim.factors:
            for c in factor.conditions:
                yield where + [factor.name, factor.combine, c.kind, *c.a, f"{c.a_value:.10g}", *c.b,
                               f"{c.b_value:.10g}", f"{c.measured:.10g}", c.test, f"{c.threshold:g}", str(c.holds),
                               factor.verdict, claim.combine, claim.verdict]
        if not claim.factors:
            yield where + [""] * (len(CLAIM_COLUMNS) - 5) + [claim.combine, claim.verdict]
