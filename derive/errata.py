"""Render the paper check as text, JSON and the errata document (Markdown + LaTeX).

Everything in ``docs/paper-errata.md`` comes from :func:`render_errata`: the
findings, their evidence, the geometry the print implies and the corrected
equations, which are printed from the derived matrices, not typed.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import sympy as sp

from .lagrange import Derivation
from .paper_check import PAPER_PATH, PaperCheck, _monomials, dotted, load_transcription
from .spec import MODELS_DIR

__all__ = ["findings_table", "findings_json", "equation_latex", "render_errata"]

_COLUMNS = ("equation", "term", "printed", "derived", "kind")


#: Widest column of the findings table; a longer coefficient shows the terms that differ instead.
_WIDTH = 44


def _differing(check: PaperCheck, equation: int, term: str) -> tuple[str, str] | None:
    """The printed and derived coefficients' differing terms, "… + term" (shared terms left out)."""
    spec_term = check.spec_term(term)
    try:
        p, d = check.printed[equation][spec_term], check.derived[equation][spec_term]
    except KeyError:
        return None
    pm, dm = _monomials(p), _monomials(d)
    only_p = sum((c * m for m, c in pm.items() if dm.get(m) != c), sp.Integer(0))
    only_d = sum((c * m for m, c in dm.items() if pm.get(m) != c), sp.Integer(0))
    if only_p == 0 and only_d == 0:
        return None  # they agree (a print read one way): nothing differs to show, so the whole text stays

    def shown(x: sp.Expr) -> str:
        text = str(x)
        return "… (none)" if x == 0 else f"… - {text[1:]}" if text.startswith("-") else f"… + {text}"

    return shown(only_p), shown(only_d)


def findings_table(check: PaperCheck) -> str:
    """A plain-text table: equation, term, printed and derived coefficient, kind.

    A coefficient wider than the column shows only its terms that differ from
    the other's ("… + …": the terms both share left out), never a cut text.
    """
    rows = []
    for f in check.findings:
        row = [str(getattr(f, c)) for c in _COLUMNS]
        if max(len(row[2]), len(row[3])) > _WIDTH and (parts := _differing(check, f.equation, f.term)):
            row[2], row[3] = parts
        rows.append(row)
    header = [c for c in _COLUMNS]
    widths = [min(max(len(r[i]) for r in rows + [header]), _WIDTH) for i in range(len(header))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip() for r in rows]
    lines.append("")
    lines.append(
        f"{len(check.findings)} discrepancies between the printed equations {_span(check, '-')} and the derivation "
        "(coefficients of lhs - rhs = 0; equation 0 = the text's definitions)."
    )
    return "\n".join(lines)


def _span(check: PaperCheck, dash: str) -> str:
    """The printed equations' numbers, "(1)-(8)"."""
    numbers = [eq.number for eq in (check.transcription or load_transcription()).equations]
    return f"({min(numbers)}){dash}({max(numbers)})" if len(numbers) > 1 else f"({numbers[0]})"


def findings_json(check: PaperCheck) -> str:
    """JSON list of ``{equation, term, printed, derived, kind, note}`` objects."""
    return json.dumps([f.to_dict() for f in check.findings], indent=2, ensure_ascii=False)


def _grouped(coefficient: sp.Expr, lengths: list[sp.Symbol]) -> sp.Expr:
    """Group a coefficient by its geometry factors, as the paper prints them."""
    monomials = [a * b for a, b in itertools.combinations_with_replacement(lengths, 2)] + lengths
    return sp.factor_terms(sp.collect(sp.expand(coefficient), monomials))


def _signed(coefficient: sp.Expr, symbol_latex: str, lengths: list[sp.Symbol], first: bool,
            names: dict | None = None) -> str:
    c = _grouped(coefficient, lengths)
    negative = c.could_extract_minus_sign()
    magnitude = -c if negative else c
    body = "" if magnitude == 1 else sp.latex(magnitude, symbol_names=names or {})
    if isinstance(magnitude, sp.Add):
        body = rf"\left({body}\right)"
    text = f"{body} {symbol_latex}".strip()
    if first:
        return f"- {text}" if negative else text
    return f"- {text}" if negative else f"+ {text}"


_GREEK = {"alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu",
          "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega"}


def _name_latex(name: str) -> str:
    """A spec name in LaTeX: ``y1`` → ``y_{1}``, ``z_s`` → ``z_{s}``, ``k_tf`` → ``k_{tf}``, ``theta`` → ``\\theta``."""
    head, _, sub = name.partition("_")
    if not sub:
        stem = head.rstrip("0123456789")
        head, sub = (stem, head[len(stem):]) if stem else (head, "")
    head = rf"\{head}" if head in _GREEK else head
    return f"{head}_{{{sub}}}" if sub else head


def _symbol_latex(name: str, names: dict | None = None) -> str:
    """A term (``z_s_ddot``, ``y01_dot``) in LaTeX, the publication's symbol where ``names`` has one."""
    names = names or {}
    for suffix in ("_ddot", "_dot"):
        if name.endswith(suffix):
            base = name[: -len(suffix)]
            return dotted(names.get(base) or _name_latex(base), suffix[1:])
    return names.get(name) or _name_latex(name)


def equation_latex(derivation: Derivation, coordinate: str, names: dict | None = None) -> str:
    """The derived equation of ``coordinate`` in the paper's layout.

    Inertia, damping, stiffness and actuator terms on the left, road terms on
    the right. ``names`` maps spec names to the publication's LaTeX symbols
    (the transcription's ``[symbols]`` keys); the rest are written from the
    spec's names (``z_s`` as ``z_{s}``, ``theta`` as ``\\theta``).
    """
    names = names or {}
    symbol_names = {derivation.spec.symbol(p): latex for p, latex in names.items()
                    if p in derivation.spec.parameter_names}
    i = derivation.coordinates.index(coordinate)
    lengths = [derivation.spec.symbol(p.name) for p in derivation.spec.parameters if p.kind == "length"]
    left: list[tuple[sp.Expr, str]] = []
    coords = derivation.coordinates
    left += [(derivation.M[i, j], f"{c}_ddot") for j, c in enumerate(coords)]
    left += [(derivation.C[i, j], f"{c}_dot") for j, c in enumerate(coords)]
    left += [(derivation.K[i, j], c) for j, c in enumerate(coords)]
    left += [(-derivation.F[i, j], u) for j, u in enumerate(derivation.inputs)]
    right = [(derivation.K_r[i, j], r) for j, r in enumerate(derivation.road_inputs)]
    right += [(derivation.C_r[i, j], f"{r}_dot") for j, r in enumerate(derivation.road_inputs)]

    def side(terms):
        parts = []
        for coefficient, name in terms:
            if coefficient != 0:
                parts.append(_signed(coefficient, _symbol_latex(name, names), lengths, not parts, symbol_names))
        return " ".join(parts) or "0"

    return f"{side(left)} = {side(right)}"


def _where(path: Path, folder: Path, shown: str) -> str:
    """``shown/<file>`` for a shipped file, else the path as given."""
    return f"{shown}/{path.name}" if path.resolve().parent == folder.resolve() else str(path)


def render_errata(check: PaperCheck, command: str | None = None) -> str:
    """The whole errata document, Markdown with LaTeX math.

    ``command`` is the command line the header names (default: the command
    that writes the shipped errata, or ``fullcar check-paper FILE --errata``).
    """
    d = check.derivation
    t = check.transcription or load_transcription()
    if command is None:
        shipped = Path(t.source).resolve() == PAPER_PATH.resolve()
        command = "fullcar check-paper --errata -o docs/paper-errata.md" if shipped else \
            f"fullcar check-paper {t.source} --errata"
    span = _span(check, "–")
    cite = t.paper.get("cite") or f"{t.paper.get('authors', 'the publication')} ({t.paper.get('year', 'n.d.')})"
    system = t.paper.get("system") or f"model `{d.spec.name}`"
    source = _where(Path(t.source), PAPER_PATH.parent, "derive/paper")
    spec = _where(t.spec_path(), MODELS_DIR, "derive/models")
    out = [
        f"# Errata: {cite}, equations {span}",
        "",
        f"<!-- Generated by `{command}`; do not edit. -->",
        "",
        f"The printed equations of motion of {system} were transcribed verbatim into",
        f"`{source}` and compared, coefficient by coefficient, with the Lagrangian",
        f"derivation of `{spec}` (`fullcar check-paper`). Coefficients are those of",
        "*lhs − rhs = 0*. Where print and derivation agree nothing is listed.",
        "",
        "## Findings",
        "",
        "| eq. | term | printed | derived | kind |",
        "|---|---|---|---|---|",
    ]
    for f in check.findings:
        printed = f.printed.replace("|", "\\|")
        out.append(f"| {f.equation} | `{f.term}` | `{printed}` | `{f.derived}` | {f.kind} |")
    out += ["", "## Evidence", ""]
    for f in check.findings:
        out.append(f"- **({f.equation}) `{f.term}`, {f.kind}.** {f.note}")
    g = check.geometry
    if g:
        out += [
            "",
            "## The geometry the printed equations imply",
            "",
            "Each wheel equation (1)–(4) couples its wheel to the body through the vertical",
            "displacement of its corner, *y5 + (roll arm)·y6 + (pitch arm)·y7*; the seat equation (8)",
            "does the same for the seat mount. The arms, read from the print:",
            "",
            "| coordinate | roll arm | pitch arm | side | axle |",
            "|---|---|---|---|---|",
        ]
        for name, (roll, pitch) in g["arms"].items():
            side = g["side"].get(name, "—")
            axle = g["axle"].get(name, "—")
            out.append(f"| `{name}` | `{roll}` | `{pitch}` | {side} | {axle} |")
        out += [
            "",
            "Wheels that share a pitch arm share an axle; wheels whose roll arms have the same sign",
            "share a side. With the text's *y1 = left front* as the one anchor the equations need:",
            "1 = left front, 2 = right front, 3 = left rear, 4 = right rear; L1 is the front and L2",
            f"the rear axle's distance from the centre of mass; the seat mount lies {g['seat']}.",
            "Roll *y6* is then positive with the left side up and pitch *y7* positive nose down",
            "(right-handed about x forward and y left). `full8` uses exactly this geometry.",
            "Keeping the text's *L1 = rear* instead would make 1 = right rear, 2 = left rear,",
            "3 = right front, 4 = left front and put the errors in the definitions of y1 and y4:",
            "the equations cannot tell the two apart, the text contradicts itself either way.",
        ]
    out += [
        "",
        "## Corrected equations",
        "",
        "Rendered from the derived M, C, K, F, K_r and C_r by `fullcar check-paper --errata`.",
        "",
    ]
    # The publication's equations in its order, then any coordinate it prints no equation for.
    printed = sorted(t.equations, key=lambda eq: eq.number)
    names = check.publication_names
    for eq in printed:
        out += ["$$", f"{equation_latex(d, eq.coordinate, names)} \\tag{{{eq.number}}}", "$$", ""]
    for coordinate in (c for c in d.coordinates if c not in {eq.coordinate for eq in printed}):
        out += ["$$", equation_latex(d, coordinate, names), "$$", ""]
    return "\n".join(out).rstrip() + "\n"
