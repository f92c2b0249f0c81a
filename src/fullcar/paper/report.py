"""report.md: the paper's claims with their numbers, rules and verdicts, built from a list of sections.

Every number comes from ``results.csv`` (case, signal, statistic) or
``claims.csv``; the rules are :mod:`fullcar.paper.claims`. The report is the
sections of :data:`SECTIONS` in order: each is a function of the results and
the numbers by key that returns its Markdown lines, so a new part of the
reproduction adds one function and one entry (see :func:`render`).
"""

from __future__ import annotations

from fullcar.paper.claims import number

__all__ = ["SECTIONS", "FIGURES", "render"]

#: Figures of the report: (file stem, caption); each is written as PNG (200 dpi) and SVG.
FIGURES = (
    ("fig2_model_comparison", "Fig. 2 — passive models on the same random road: PSD of (a) body pitch and (b) seat "
     "acceleration. Models without a seat show the floor under the seat mount; the quarter car (no pitch) appears "
     "in (b) only. Claims 2.3a and 2.3b."),
    ("fig4_active_passive_psd", "Fig. 4 — the paper's scheme (`li-chen`, designed on the 7-DOF model, road-relative "
     "law) solid against the passive 8-DOF car dashed: PSD of (a) body pitch and (b) seat acceleration. Claims "
     "4.1 and 5a."),
    ("fig5_step_response", "Fig. 5 — the step: (a) body heave and (b) seat acceleration, (c) left and (d) right "
     "front working space in mm (positive = extension); the dotted line marks the rear axle's arrival at the "
     "step. Claim 4.2b."),
    ("fig_control_laws", "Control laws — the paper's scheme with no road knowledge, with wheelbase preview and with "
     "preview and coherence both ways: PSD of (a) body pitch and (b) seat acceleration. Conclusions 5b, 5c, 5e."),
)

#: Every label of the report's tables a reader could not decode, explained.
GLOSSARY = (
    ("fig2: <model>", "a passive model of Fig. 2 on the headline road (`fig2.csv`)"),
    ("law: <road model>", "the paper's scheme designed with that road model and applied to the 8-DOF car "
                          "(`control_laws.csv`): *no road knowledge* (white road at each wheel), *wheelbase "
                          "preview* (the rear wheels' road is the front wheels', L/v later, by a Padé delay of order "
                          "8), *preview + coherence* (also the left/right coherence, as correlated noise or as "
                          "common and difference filters)"),
    ("effect: <car>", "the paper's scheme applied to that car or road; *active / passive* is the RMS with control "
                      "over the RMS without (the control effect, claim 4.2a)"),
    ("<scheme> (8-DOF design)", "the same scheme designed on the 8-DOF car itself instead of the 7-DOF model"),
    ("[absolute law u = -Kx, unrealisable]", "the paper's literal law, which needs absolute heights no car measures; "
                                             "shown for contrast only"),
    ("rms", "root mean square on the random road: the PSD integrated over exactly n₁v to n₂v, the road band's "
            "image at the speed (ISO 8608, n₁ = 0.011, n₂ = 2.83 cycles/m)"),
    ("a_w Wk", "the ISO 2631-1 frequency-weighted (Wk, vertical) RMS seat acceleration"),
    ("psd at 4 Hz, 12 Hz", "the PSD at the seat mode and at the wheel hop, interpolated on the grid"),
    ("step peak", "the largest absolute value after the step, over the whole window"),
    ("step settling", "the time after which the signal stays within 5 % of its peak, s"),
    ("end of step window", "the value at the window's last sample"),
    ("sigma_min(I+L)", "the smallest singular value of the return difference at the actuator commands over "
                       "frequency (1 is the ideal; its inverse bounds the tolerable multiplicative error)"),
    ("estimation: <scheme>: <case>", "the scheme as full-state LQ, as LQG with a sensor set, or as that LQG "
                                     "at a sample rate (`estimation_cost.csv`)"),
    ("covariance rms", "RMS from the closed loop's state covariance on a white-noise road model (road rates "
                       "low-passed at 50 Hz); *largest*: over the four corners; */ full-state LQ*: over the same "
                       "scheme's full-state LQ value"),
    ("wheel hop damping", "the damping ratio of the least damped wheel-hop mode"),
    ("tyre load rms / static", "the largest dynamic tyre load RMS over the static wheel load (road holding)"),
    ("equation 0", "in the errata: the text after equation (8) that defines the symbols, not an equation"),
    ("missing-term, sign, wrong-symbol, ambiguous-print, text-definition", "errata kinds: a term the print "
     "omits, a term printed with the wrong sign, with the wrong symbol, a print that reads two ways, a symbol "
     "defined in the text against the equations (`docs/paper-errata.md`)"),
)


def _header(results, values) -> list[str]:
    s = results.setup
    return [
        "# Li & Chen (2002), reproduced: the claims, the numbers and the verdicts",
        "",
        "<!-- Written by `fullcar paper`; every number is in results.csv (case, signal, statistic) "
        "or claims.csv. -->",
        "",
        f"Headline (the paper's own condition): the default passenger car; ISO 8608 class {s.road_class} road at "
        f"{s.speed:g} m/s ({s.speed * 3.6:g} km/h) with isotropic left/right coherence and the exact wheelbase "
        f"delay; a {s.step_height * 100:g} cm step under the {s.step_side} wheels, simulated for "
        f"{s.step_duration:g} s. Control: the `{s.scheme}` scheme designed on the 7-DOF model "
        f"(seat {s.seat_rule}) with no road model (the paper's law knows nothing of the road) and applied "
        "road-relative, u = −K(x − X_r r), to the 8-DOF car. RMS values integrate the PSD over exactly "
        f"n₁v to n₂v = {number(results.frequency[0])} to {number(results.frequency[-1])} Hz "
        f"({len(results.frequency)} log-spaced points). SI units.",
        "",
        "A claim names one or more factors; each factor's rule gives it a verdict, and the claim's verdict is a "
        "stated rule over its factors' (*all*: supported where every factor is; *any*: where one is). A verdict "
        "is *supported* when its rule holds on the numbers, *contradicted* when it does not, and *not testable "
        "as stated* when the claim names nothing to measure. Labels are explained at the end "
        "([How to read the tables](#how-to-read-the-tables)).",
    ]


def _verdicts(results, values) -> list[str]:
    out = ["", "| claim | verdict | rule over the factors | factors |", "|---|---|---|---|"]
    for c in results.claims:
        factors = "; ".join(f"{f.name}: {f.verdict}" for f in c.factors) or "—"
        rule = f"{c.combine} of {len(c.factors)}" if c.factors else "—"
        out.append(f"| {c.id} | {c.verdict} | {rule} | {factors} |")
    return out


def _robustness(results, values) -> list[str]:
    table = results.robustness
    conditions = list(table.claims)
    heads = [f"{v:g} m/s, class {c}" + (" (headline)" if (v, c) == table.headline else "") for v, c in conditions]
    out = ["", "## Robustness: every verdict at 10, 20 and 30 m/s and on road classes B–D", "",
           "Each claim judged again by the same rules at each operating condition (the headline is the paper's "
           "72 km/h); the numbers of every condition are in `claims.csv` (columns *speed [m/s]* and *road "
           "class*). Road classes scale the road's PSD by a constant, so on this linear car the ratios, and the "
           "verdicts, cannot differ between classes B, C and D; the columns show that they do not.", "",
           "| claim | factor | " + " | ".join(heads) + " |", "|---|---|" + "---|" * len(heads)]
    for i, claim in enumerate(table.claims[table.headline]):
        out.append(f"| {claim.id} | **claim ({claim.combine})** | "
                   + " | ".join(f"**{table.claims[k][i].verdict}**" for k in conditions) + " |")
        for j, factor in enumerate(claim.factors):
            out.append(f"| {claim.id} | {factor.name} | "
                       + " | ".join(table.claims[k][i].factors[j].verdict for k in conditions) + " |")
    changes = table.changes()
    out += ["", "Where a verdict changes: " + (" ".join(changes) if changes else "nowhere: every claim and factor "
                                                  "has the headline's verdict at every condition.")]
    return out


def _value_table(keys, values, results=None) -> list[str]:
    out = ["| case | signal | statistic | value | unit | road model in the design |", "|---|---|---|---|---|---|"]
    for key in keys:
        value, unit = values[key]
        model = results.road_model(key[0]) if results is not None else "—"
        out.append(f"| {key[0]} | {key[1]} | {key[2]} | {number(value)} | {unit} | {model} |")
    return out


def _claims(results, values) -> list[str]:
    out = []
    for claim in results.claims:
        out += ["", f"## Claim {claim.id} (section {claim.section})", "", f"> {claim.quote}", ""]
        if claim.named:
            out += [f"Signals the paper names: {', '.join(claim.named)} ({claim.source}).", ""]
        out += _value_table(claim.rows, values, results)
        out += ["", f"Rule: {claim.rule}.", ""]
        if claim.factors:
            out += ["| factor | condition | measured | holds | factor verdict |", "|---|---|---|---|---|"]
            for f in claim.factors:
                for c in f.conditions:
                    out.append(f"| {f.name} ({f.combine}) | {c.text()} | {number(c.measured)} | "
                               f"{'yes' if c.holds else 'no'} | {f.verdict} |")
            out.append("")
        out += [f"**Verdict: {claim.verdict}.** {claim.reason}"]
    return out


def _figures(results, values) -> list[str]:
    s = results.setup
    out = ["", "## Figures", "",
           f"Each at ISO 8608 class {s.road_class}, {s.speed:g} m/s; active solid, passive dashed (the paper's "
           "convention), one colour per model or law in every panel. PNG at 200 dpi and SVG.", ""]
    for stem, caption in FIGURES:
        out += [f"![{caption.split(' — ')[0]}]({stem}.png)", "", f"*{caption}* ([SVG]({stem}.svg))", ""]
    return out[:-1]


def _unstated(results, values) -> list[str]:
    from fullcar.parameters import default_car

    out = ["", "## What the paper leaves unstated, and what this reproduction assumed", "",
           "The paper prints its equations of motion but no vehicle data, no road class or roughness, no weights "
           "Q and R, no step height, no frequency band and no simulation settings; its figures have no numbered "
           "axes to compare against. Every number here therefore follows from stated assumptions:", "",
           "- the car: `passenger_car` ([M] Minaker, EoM.jl full-car example, 2017; [E] an engineering estimate "
           "where no source gives a value, docs/parameters.md), every value below;",
           f"- the road: ISO 8608 class {results.setup.road_class}, waviness 2, isotropic left/right coherence "
           "(Dodds & Robson 1973), the exact wheelbase delay L/v;",
           "- the weights: the shipped `li-chen` scheme (the paper's index as read: body heave, roll and pitch "
           "acceleration and the four working spaces, Bryson's rule with references 1 m/s² and 0.05 m), and three "
           "other shipped schemes for contrast;",
           f"- the step: {results.setup.step_height * 100:g} cm under the {results.setup.step_side} wheels (the "
           "paper plots left and right working space separately, so the step cannot be under both);",
           "- the 7-DOF design model: the seat's mass lumped rigidly into the body (the paper's Fig. 3 neglects "
           "the seat's motion, not its mass).", "",
           "| parameter | value | unit | source |", "|---|---|---|---|"]
    out += [f"| {e.name} | {e.value:g} | {e.unit} | {e.source} |" for e in default_car().entries()]
    return out


def _errata(results, values) -> list[str]:
    if results.findings is None:
        return []
    out = ["", "## Errata of the printed equations", "",
           f"The paper check finds {len(results.findings)} discrepancies between the printed equations "
           "(1)–(8) and the derivation (`fullcar check-paper`, docs/paper-errata.md). *Text* is the paragraph "
           "after equation (8) that defines the symbols (equation 0 in `fullcar check-paper --json`).", "",
           "| equation | term | kind |", "|---|---|---|"]
    out += [f"| {'text' if f['equation'] == 0 else f['equation']} | {f['term']} | {f['kind']} |"
            for f in results.findings]
    return out


def _schemes(results, values) -> list[str]:
    cases = ["passive"] + list(results.active_psd)
    models = {row["case"]: row["road model in the design"] for row in results.rms_table()}
    out = ["", "## Schemes on the random road and in the step", "",
           "Every design is on the 7-DOF model unless its name says 8-DOF; *road model in the design* says what "
           "its law knows of the road (*independent*: nothing, a white road at each wheel; *preview*: the "
           "wheelbase delay). The true road is the same for all: coherence and the exact delay.", "",
           "| case | road model in the design | seat a_w Wk [m/s^2] | seat rms [m/s^2] | working space rms [m] | "
           "tyre load rms [N] | force rms [N] | step peak working space [m] | "
           "working space at the end of the step window [m] |",
           "|---|---|---|---|---|---|---|---|---|"]
    for case in cases:
        cells = [values[(case, "seat acceleration", "a_w Wk")][0], values[(case, "seat acceleration", "rms")][0],
                 values[(case, "left front working space", "rms")][0],
                 values[(case, "left front dynamic tyre load", "rms")][0],
                 values[(case, "left front actuator force", "rms")][0],
                 values[(case, "left front working space", "step peak")][0],
                 values[(case, "left front working space", "end of step window")][0]]
        out.append(f"| {case} | {models[case]} | " + " | ".join(number(v) for v in cells) + " |")
    return out


def _comfort(results, values) -> list[str]:
    from fullcar.comfort import comfort_reactions

    models = {row["case"]: row["road model in the design"] for row in results.rms_table()}
    out = ["", "## ISO 2631-1 comfort", "",
           "| case | road model in the design | seat a_w Wk [m/s^2] | likely reaction (ISO 2631-1 Annex C) |",
           "|---|---|---|---|"]
    for case in ["passive"] + list(results.active_psd):
        a_w = values[(case, "seat acceleration", "a_w Wk")][0]
        out.append(f"| {case} | {models[case]} | {number(a_w)} | {', '.join(comfort_reactions(a_w))} |")
    return out


def _margins(results, values) -> list[str]:
    s = results.setup
    out = ["", "## Closed-loop margins and road holding", "",
           f"The `{s.scheme}` scheme under each road model (the case names it), on the 8-DOF car (margins at the "
           "actuator commands).", "",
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
    return out


def _estimation(results, values) -> list[str]:
    s = results.setup
    models = {row["case"]: row["road model in the design"] for row in results.rms_table()}
    out = ["", "## What estimation costs: full-state LQ against LQG", "",
           f"Per scheme (designed on the 7-DOF model, applied to the 8-DOF car, class {s.road_class} at "
           f"{s.speed:g} m/s): the full-state LQ law the other tables use; LQG, the same gain on a steady-state "
           "Kalman filter's estimate from the sensor set the case names (*production*: the shipped production "
           "set, with its noise); and that LQG discretised at the rate the case names with one sample of "
           "computation delay, evaluated sampled-data on the continuous car (`estimation_cost.csv`). The numbers "
           "are covariance RMS values (not ISO-weighted a_w) on a white-noise road model with the road rates "
           "low-passed at 50 Hz, so they compare within this table, not with the spectral RMS of the others. "
           "sigma_min(I+L) at the actuator commands; the sampled loop states none (not an LTI loop in continuous "
           "time).", "",
           "| scheme (road model in the design) | case | seat rms [m/s^2] | pitch rms [rad/s^2] | "
           "working space rms [m] | tyre load rms / static | seat / LQ | working space / LQ | "
           "tyre load / LQ | sigma_min(I+L) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    keys = (("seat acceleration", "covariance rms"), ("body pitch acceleration", "covariance rms"),
            ("working space", "largest covariance rms"),
            ("dynamic tyre load / static load", "largest covariance rms"),
            ("seat acceleration", "covariance rms / full-state LQ"),
            ("working space", "largest covariance rms / full-state LQ"),
            ("dynamic tyre load / static load", "largest covariance rms / full-state LQ"),
            ("loop at the actuators", "sigma_min(I+L)"))
    for row in results.estimation:
        case = f"estimation: {row['scheme']}: {row['case']}"
        cells = [number(values[(case, *key)][0]) if (case, *key) in values else "—" for key in keys]
        scheme = f"{row['scheme']} ({models.get(row['scheme'], '?')})"
        out.append(f"| {scheme} | {row['case']} | " + " | ".join(cells) + " |")
    return out


def _glossary(results, values) -> list[str]:
    out = ["", "## How to read the tables", "", "| label | meaning |", "|---|---|"]
    return out + [f"| {label} | {meaning} |" for label, meaning in GLOSSARY]


#: The report's sections in order, (name, function(results, values) → Markdown lines). A new section is one
#: function of the results (a PaperResults) and the numbers by key, (case, signal, statistic) → (value, unit),
#: plus one entry here; its numbers belong in ``PaperResults.results()`` so that they reach results.csv.
SECTIONS = (
    ("header", _header), ("verdicts", _verdicts), ("robustness", _robustness), ("claims", _claims),
    ("figures", _figures), ("unstated", _unstated), ("errata", _errata), ("schemes", _schemes),
    ("comfort", _comfort), ("margins", _margins), ("estimation", _estimation), ("glossary", _glossary),
)


def render(results, rows: list[dict], sections=SECTIONS) -> str:
    """report.md: the sections of :data:`SECTIONS` in order.

    Parameters
    ----------
    results : PaperResults
        A full run, its claims and robustness evaluated.
    rows : list of dict
        ``results.results()``: every number the report quotes.
    sections : sequence of (str, callable)
        The sections; each callable takes ``(results, values)``, with
        ``values`` mapping (case, signal, statistic) to (value, unit), and
        returns a list of Markdown lines.

    Returns
    -------
    str
        The Markdown text, ending in a newline.

    Examples
    --------
    The full run writes this as ``report.md`` (``fullcar paper``):

    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.report import render
    >>> results = reproduce()  # doctest: +SKIP
    >>> text = render(results, results.results())  # doctest: +SKIP

    A section is a function of the results and the numbers; a report of one
    section of one number:

    >>> from fullcar.paper.report import render
    >>> rows = [{"case": "passive", "signal": "seat acceleration", "statistic": "rms", "unit": "m/s^2",
    ...          "value": 0.6641}]
    >>> def seat(results, values):
    ...     value, unit = values[("passive", "seat acceleration", "rms")]
    ...     return ["## Seat", "", f"passive seat RMS {value:.3g} {unit}"]
    >>> print(render(None, rows, [("seat", seat)]), end="")
    ## Seat
    <BLANKLINE>
    passive seat RMS 0.664 m/s^2
    """
    values = {(r["case"], r["signal"], r["statistic"]): (r["value"], r["unit"]) for r in rows}
    out = []
    for _name, section in sections:
        out += section(results, values)
    return "\n".join(out) + "\n"
