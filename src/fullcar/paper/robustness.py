"""Robustness of the verdicts: every claim judged again at other speeds and road classes.

The paper's own condition (72 km/h, the setup's road class) stays the
headline; the claims are judged again at 10, 20 and 30 m/s on the headline's
road class and on ISO 8608 classes B, C and D at the headline's speed. Each
condition is a run of :func:`fullcar.paper.reproduce.reproduce` with
``full=False`` (passed in as ``run``: this module does not import it) (spectral analysis on the same grid size, the step simulated
exactly): the claims' numbers only, computed as in the headline run. Road
classes scale the road's PSD by a constant, so on a linear car every ratio,
and so every verdict, is the same on B, C and D — the table shows it rather
than assuming it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from fullcar.paper.claims import Claim, evaluate_claims

__all__ = ["SPEEDS", "ROAD_CLASSES", "Robustness", "assemble", "conditions", "other_conditions", "robustness"]

#: Speeds of the robustness table, m/s (20 m/s = 72 km/h, the paper's).
SPEEDS = (10.0, 20.0, 30.0)
#: Road classes of the robustness table (ISO 8608).
ROAD_CLASSES = ("B", "C", "D")


def conditions(setup) -> list[tuple[float, str]]:
    """The operating conditions (speed in m/s, road class), the headline first.

    Parameters
    ----------
    setup : PaperSetup
        The headline's setup.

    Returns
    -------
    list of (float, str)
        The headline, then :data:`SPEEDS` on its road class, then
        :data:`ROAD_CLASSES` at its speed, each once.

    Examples
    --------
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> from fullcar.paper.robustness import conditions
    >>> conditions(PaperSetup())
    [(20.0, 'C'), (10.0, 'C'), (30.0, 'C'), (20.0, 'B'), (20.0, 'D')]
    """
    out = [(float(setup.speed), setup.road_class)]
    for condition in [(v, setup.road_class) for v in SPEEDS] + [(float(setup.speed), c) for c in ROAD_CLASSES]:
        if condition not in out:
            out.append(condition)
    return out


@dataclass
class Robustness:
    """The claims evaluated at each operating condition.

    Attributes
    ----------
    claims : dict of (float, str) to list of Claim
        Condition (speed in m/s, road class) → the evaluated claims, the
        headline first.

    Examples
    --------
    >>> from fullcar.paper.claims import evaluate_claims, claims
    >>> from fullcar.paper.robustness import Robustness
    >>> keys = {key for claim in claims("li-chen") for c in claim.conditions for key in (c.a, c.b)}
    >>> rows = [{"case": c, "signal": s, "statistic": t, "value": 1.0} for c, s, t in keys]
    >>> r = Robustness({(20.0, "C"): evaluate_claims(rows, "li-chen"), (10.0, "C"): evaluate_claims(rows, "li-chen")})
    >>> r.changes()
    []
    """

    claims: dict

    @property
    def headline(self) -> tuple[float, str]:
        """The headline condition (the first).

        Examples
        --------
        >>> from fullcar.paper.robustness import Robustness
        >>> Robustness({(20.0, "C"): [], (10.0, "C"): []}).headline
        (20.0, 'C')
        """
        return next(iter(self.claims))

    def changes(self) -> list[str]:
        """Each claim or factor verdict that differs from the headline's, and where, in words.

        Returns
        -------
        list of str
            One sentence per claim whose verdict, or one of whose factors'
            verdicts, changes at some condition; empty when none does.

        Examples
        --------
        >>> from fullcar.paper.robustness import Robustness
        >>> Robustness({(20.0, "C"): []}).changes()
        []
        """
        headline = self.claims[self.headline]
        out = []
        for i, claim in enumerate(headline):
            parts = []
            for condition, claims in self.claims.items():
                other = claims[i]
                if condition == self.headline:
                    continue
                where = f"{condition[0]:g} m/s, class {condition[1]}"
                if other.verdict != claim.verdict:
                    parts.append(f"{other.verdict} at {where}")
                for f, g in zip(claim.factors, other.factors):
                    if g.verdict != f.verdict:
                        parts.append(f"its factor '{g.name}' {g.verdict} at {where}")
            if parts:
                out.append(f"{claim.id} ({claim.verdict} at the headline): " + "; ".join(parts) + ".")
        return out


def robustness(setup, headline: list[Claim], run) -> Robustness:
    """Judge every claim at every condition of :func:`conditions`.

    Parameters
    ----------
    setup : PaperSetup
        The headline's setup; the other conditions change its speed or road class only.
    headline : list of Claim
        The headline run's evaluated claims (reused, not recomputed).
    run : callable
        ``run(setup)``: a claims-only run at ``setup``, whose ``results()`` rows
        the claims read (``reproduce(setup, full=False)``).

    Returns
    -------
    Robustness
        The claims at each condition, the headline first.

    Examples
    --------
    A few seconds (one claims-only run per condition):

    >>> from fullcar.paper.reproduce import PaperSetup, reproduce
    >>> from fullcar.paper.claims import evaluate_claims
    >>> from fullcar.paper.robustness import robustness
    >>> setup = PaperSetup()
    >>> results = reproduce(setup, full=False)  # doctest: +SKIP
    >>> run = lambda s: reproduce(s, full=False)
    >>> table = robustness(setup, evaluate_claims(results.results(), setup.scheme), run)  # doctest: +SKIP
    >>> sorted(table.claims)[0]  # doctest: +SKIP
    (10.0, 'C')
    """
    return assemble(setup, headline, other_conditions(setup, run))


def other_conditions(setup, run) -> dict:
    """The claims at every condition of :func:`conditions` but the headline, each from a claims-only run.

    ``fullcar paper`` computes them in a forked process beside the headline
    run (:func:`fullcar.paper.forked.beside`); :func:`assemble` joins them to
    the headline's claims.

    Parameters
    ----------
    setup : PaperSetup
        The headline's setup.
    run : callable
        ``run(setup)``: a claims-only run (as for :func:`robustness`).

    Returns
    -------
    dict of (float, str) to list of Claim
        Condition (speed in m/s, road class) → its evaluated claims.

    Examples
    --------
    With a stand-in run whose every number is 1, each condition gets the same verdicts:

    >>> from fullcar.paper.claims import claims
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> from fullcar.paper.robustness import other_conditions
    >>> setup = PaperSetup()
    >>> keys = {key for claim in claims(setup.scheme) for c in claim.conditions for key in (c.a, c.b)}
    >>> class Flat:
    ...     def results(self):
    ...         return [{"case": c, "signal": s, "statistic": t, "value": 1.0} for c, s, t in keys]
    >>> others = other_conditions(setup, lambda s: Flat())
    >>> sorted(others)
    [(10.0, 'C'), (20.0, 'B'), (20.0, 'D'), (30.0, 'C')]
    """
    out = {}
    for speed, road_class in conditions(setup)[1:]:
        results = run(replace(setup, speed=speed, road_class=road_class))
        out[(speed, road_class)] = evaluate_claims(results.results(), setup.scheme)
    return out


def assemble(setup, headline: list[Claim], others: dict) -> Robustness:
    """The :class:`Robustness` table from the headline's claims and :func:`other_conditions`' result.

    Parameters
    ----------
    setup : PaperSetup
        The headline's setup.
    headline : list of Claim
        The headline run's evaluated claims.
    others : dict
        :func:`other_conditions`' result.

    Returns
    -------
    Robustness
        The claims at each condition, in :func:`conditions`' order.

    Examples
    --------
    >>> from fullcar.paper.claims import claims, evaluate_claims
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> from fullcar.paper.robustness import assemble, conditions
    >>> setup = PaperSetup()
    >>> keys = {key for claim in claims(setup.scheme) for c in claim.conditions for key in (c.a, c.b)}
    >>> flat = evaluate_claims([{"case": c, "signal": s, "statistic": t, "value": 1.0} for c, s, t in keys],
    ...                        setup.scheme)
    >>> table = assemble(setup, flat, {condition: flat for condition in conditions(setup)[1:]})
    >>> list(table.claims) == conditions(setup), table.changes()
    (True, [])
    """
    first, *rest = conditions(setup)
    return Robustness({first: headline, **{condition: others[condition] for condition in rest}})
