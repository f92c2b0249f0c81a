"""Compare a publication's printed equations of motion with the derivation, term by term.

A transcription (``derive/paper/li_chen_2002.toml`` for Li & Chen's
eqs. (1)-(8), or any user's file in the same format, see
``docs/paper-check.md``) holds the print verbatim and names the model it
prints: a shipped model or a spec path. Each equation is read as
``lhs - rhs = 0`` and split into the coefficient of every term (``y1_ddot`` …,
``y1_dot`` …, ``y1`` …, ``u1`` …, ``y01`` …, ``y01_dot`` …); the derivation of
the model gives the same form (``M q̈ + C q̇ + K q − F u − K_r r − C_r ṙ``).
Every coefficient that differs is a finding, classified by :func:`classify`.
An optional ``[symbols]`` table maps the publication's symbols onto the spec's
(a textbook's ``m_b`` onto ``m5``); symbols not mapped are matched by name
(``k_1`` is ``k1``, ``z_s`` is ``z_s``). Findings name terms and
coefficients in the publication's symbols: a mapped symbol as the
transcription writes it (``l_f c_1``, ``\\dot{z}_f``), any other by the spec's
name (which the print writes the same way). Where the transcription has
``[definitions]``, the text's definitions of the symbols are checked against
the geometry that the printed wheel equations imply.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from importlib import resources
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from fullcar.errors import FullcarError, InputError, one_line
from fullcar.files import read_toml

from .lagrange import Derivation, derive
from .latex_reader import MAX_EQUATION_CHARS, read_equation
from .spec import load_spec, model_names, model_path

__all__ = [
    "PAPER_PATH",
    "Finding",
    "PrintedEquation",
    "Transcription",
    "PaperCheck",
    "load_transcription",
    "check_paper",
    "classify",
]

PAPER_PATH = Path(str(resources.files(__package__) / "paper" / "li_chen_2002.toml"))
_PROBLEMS = "problem(s) in the transcription of the printed equations"
#: At most this many printed equations (a spec has at most 40 coordinates).
MAX_EQUATIONS = 40


def _error(source: str, problems: list[str]) -> InputError:
    return InputError.from_problems(source, problems, _PROBLEMS)


@dataclass(frozen=True)
class Finding:
    """One discrepancy between print and derivation.

    ``equation`` is the printed equation's number, or 0 for a finding in the
    text; coefficients are those of ``lhs - rhs = 0``.
    """

    equation: int
    term: str
    printed: str
    derived: str
    kind: str
    note: str

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Reading:
    term: str
    printed: str
    read_as: str
    note: str


@dataclass(frozen=True)
class PrintedEquation:
    number: int
    coordinate: str
    latex: str
    readings: tuple[Reading, ...]


@dataclass(frozen=True)
class Transcription:
    """A read transcription. ``model`` is a shipped name or a spec path
    (relative paths are taken from the transcription's folder); ``symbols``
    maps publication symbols to spec names; ``paper`` is the ``[paper]`` table."""

    model: str
    equations: tuple[PrintedEquation, ...]
    definitions: dict
    source: str
    symbols: dict = field(default_factory=dict)
    paper: dict = field(default_factory=dict)

    def spec_path(self) -> Path:
        """The spec file of the transcription's model."""
        if self.model.endswith(".toml"):
            path = Path(self.model)
            return path if path.is_absolute() else Path(self.source).parent / path
        return model_path(self.model)


@dataclass
class PaperCheck:
    """Result of :func:`check_paper`.

    Attributes
    ----------
    findings : list of Finding
        Each real discrepancy once, in equation then term order.
    terms : list of str
        The term names, in the order used for every equation.
    printed, derived : dict of int to dict of str to sympy.Expr
        Coefficients per equation number and term.
    geometry : dict
        What the printed equations imply about the wheels and the seat.
    derivation : Derivation
    """

    findings: list[Finding]
    terms: list[str]
    printed: dict[int, dict[str, sp.Expr]]
    derived: dict[int, dict[str, sp.Expr]]
    geometry: dict = field(default_factory=dict)
    derivation: Derivation | None = None
    transcription: Transcription | None = None
    #: How the publication writes each spec name (a parameter, coordinate, input or road input):
    #: its ``[symbols]`` key (LaTeX) where it maps one, else absent.
    publication_names: dict = field(default_factory=dict)

    def shown_term(self, term: str) -> str:
        """A term (``y1_dot``) as the publication writes it (``\\dot{z}_f``), or as it is."""
        return _shown_term(term, self.publication_names)

    def spec_term(self, shown: str) -> str:
        """The term name of the derivation that ``shown`` (a finding's term) stands for."""
        return next((t for t in self.terms if self.shown_term(t) == shown), shown)


def load_transcription(path: str | Path = PAPER_PATH) -> Transcription:
    """Read the transcription file; raise one :class:`~fullcar.errors.InputError` listing every malformed entry.

    :func:`check_paper` given the path reports these together with the problems of the
    ``[symbols]`` and of reading the equations.
    """
    transcription, problems = _read_transcription(path)
    if problems:
        raise _error(str(path), problems)
    return transcription


def _read_transcription(path: str | Path) -> tuple[Transcription | None, list[str]]:
    """The transcription of its well-formed entries and every malformed entry's problem; None instead of the
    transcription when its model is not one (nothing can be read without the model)."""
    path = Path(path)
    data = read_toml(path, _PROBLEMS)
    problems = []
    equations = []
    entries = data.get("equations", [])
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        problems.append("[[equations]] must be an array of tables")
        entries = []
    if len(entries) > MAX_EQUATIONS:
        problems.append(f"{len(entries)} [[equations]], more than the {MAX_EQUATIONS} allowed")
        entries = entries[:MAX_EQUATIONS]
    numbers: dict[int, str] = {}
    for i, entry in enumerate(entries):
        where = f"equations[{i}]"
        missing = {"number", "coordinate", "latex"} - entry.keys()
        unknown = sorted(set(entry) - {"number", "coordinate", "latex", "readings"})
        if unknown:
            problems.append(f"{where}: unknown key(s) {', '.join(unknown)} (allowed: number, coordinate, latex, "
                            "readings)")
        if missing:
            problems.append(f"{where}: missing {', '.join(sorted(missing))}")
            continue
        number = entry["number"]
        bad = len(problems)
        if not isinstance(number, int) or isinstance(number, bool) or number < 1:
            problems.append(f"{where}.number: must be a positive integer (the printed equation number), "
                            f"got {number!r}")
        elif number in numbers:
            problems.append(f"{where}.number: equation ({number}) is already {numbers[number]}")
        else:
            numbers[number] = where
        for key in ("coordinate", "latex"):
            if not isinstance(entry[key], str):
                problems.append(f"{where}.{key}: must be a string, got {type(entry[key]).__name__}")
        if isinstance(entry["latex"], str) and len(entry["latex"]) > MAX_EQUATION_CHARS:
            problems.append(f"{where}.latex: {len(entry['latex'])} characters, more than the "
                            f"{MAX_EQUATION_CHARS} allowed")
        if len(problems) > bad:
            continue
        readings = []
        listed = entry.get("readings", [])
        for j, r in enumerate(listed if isinstance(listed, list) else [listed]):
            keys = ("term", "printed", "read_as", "note")
            if not isinstance(r, dict) or set(keys) - r.keys() or not all(isinstance(r[k], str) for k in keys):
                problems.append(f"{where}.readings[{j}]: needs term, printed, read_as and note (strings)")
                continue
            if entry["latex"].count(r["printed"]) != 1:
                problems.append(
                    f"{where}.readings[{j}]: 'printed' must occur exactly once in the equation"
                )
                continue
            readings.append(Reading(r["term"], r["printed"], r["read_as"], r["note"]))
        equations.append(PrintedEquation(number, entry["coordinate"], entry["latex"], tuple(readings)))
    if not entries:
        problems.append("no [[equations]]")
    paper = data.get("paper", {})
    model = paper.get("model", "full8") if isinstance(paper, dict) else None
    known_model = isinstance(model, str) and (model.endswith(".toml") or model in model_names())
    if not known_model:
        problems.append(f"[paper] model must be a shipped model ({', '.join(model_names())}) or a spec .toml "
                        f"path, got {model!r}")
    symbols = data.get("symbols", {})
    if not isinstance(symbols, dict):
        problems.append("[symbols] must map each publication symbol to a spec name (strings)")
        symbols = {}
    for key, value in list(symbols.items()):
        if not isinstance(value, str):
            problems.append(f"[symbols] {key!r} = {value!r}: must map the publication symbol to a spec name "
                            "(a string)"[:300])
            del symbols[key]
    definitions = data.get("definitions", {})
    malformed = _definition_problems(definitions)
    problems += malformed
    for key in sorted(set(data) - {"paper", "equations", "definitions", "symbols"}):
        problems.append(f"unknown table [{key}] (allowed: paper, symbols, equations, definitions)")
    if not known_model:
        return None, problems
    # Malformed definitions are reported, not read: the text's claims are checked only when well formed.
    return Transcription(model=model, equations=tuple(equations), definitions={} if malformed else definitions,
                         source=str(path), symbols=dict(symbols), paper=dict(paper)), problems


#: The ``[definitions]`` keys: the coordinates that anchor the text's claims, and the claims' tables.
_DEFINITION_COORDINATES = ("heave", "roll", "pitch", "seat", "anchor")
_CLAIM_KEYS = {"wheels": {"symbol": None, "text": None, "side": ("left", "right"), "axle": ("front", "rear")},
               "lengths": {"symbol": None, "text": None, "meaning": None}}


def _definition_problems(definitions) -> list[str]:
    """What is wrong with a ``[definitions]`` table (the text's definitions of the symbols), every problem."""
    if not isinstance(definitions, dict):
        return [f"[definitions] must be a table, got {type(definitions).__name__}"]
    if not definitions:
        return []
    problems = [f"[definitions] {key}: required, the coordinate (a string) of the body's {key}"
                if key != "anchor" else "[definitions] anchor: required, the wheel coordinate (a string) whose "
                "corner the text states"
                for key in _DEFINITION_COORDINATES if not isinstance(definitions.get(key), str)]
    if not isinstance(definitions.get("anchor_note", ""), str):
        problems.append("[definitions] anchor_note: must be a string")
    allowed = set(_DEFINITION_COORDINATES) | {"anchor_note"} | set(_CLAIM_KEYS)
    problems += [f"[definitions] {key}: unknown key (allowed: {', '.join(sorted(allowed))})"
                 for key in sorted(set(definitions) - allowed)]
    for table, keys in _CLAIM_KEYS.items():
        claims = definitions.get(table, [])
        if not isinstance(claims, list) or not all(isinstance(c, dict) for c in claims):
            problems.append(f"[[definitions.{table}]] must be an array of tables")
            continue
        for i, claim in enumerate(claims):
            where = f"definitions.{table}[{i}]"
            for key, values in keys.items():
                value = claim.get(key)
                if not isinstance(value, str) or (values is not None and value not in values):
                    shown = "a string" if values is None else " or ".join(repr(v) for v in values)
                    problems.append(f"{where}.{key}: required, {shown}; got {value!r}"[:300])
            if "of" in claim and not isinstance(claim["of"], str):
                problems.append(f"{where}.of: must be a string (the coordinate the claim is about)")
            extra = sorted(set(claim) - set(keys) - {"of"})
            if extra:
                problems.append(f"{where}: unknown key(s) {', '.join(extra)}")
    wheels = definitions.get("wheels", [])
    anchored = isinstance(wheels, list) and any(isinstance(w, dict) and w.get("symbol") == definitions.get("anchor")
                                                and "of" not in w for w in wheels)
    if isinstance(definitions.get("anchor"), str) and not anchored:
        problems.append(f"[definitions] anchor: {definitions['anchor']!r} is not the symbol of a "
                        "[[definitions.wheels]] entry")
    return problems


def _compact(name: str) -> str:
    """A symbol as the LaTeX reader names it: ``k_{1}`` and ``k_1`` are ``k1``, ``\\dot`` aside."""
    return name.replace("\\", "").replace("_", "").replace("{", "").replace("}", "")


#: The name prefix of a stand-in for a ``[symbols]`` entry that names nothing of the model.
UNMAPPED = "unmapped:"


def _symbol_table(transcription: Transcription, derivation: Derivation, params: list[sp.Symbol],
                  terms: list[sp.Symbol]) -> tuple[dict[str, sp.Symbol], dict[str, str], list[str]]:
    """Reader name → SymPy symbol, publication coordinate → spec coordinate, and the problem of each
    ``[symbols]`` entry that names nothing of the model (in the table as a stand-in, :data:`UNMAPPED`).

    Every spec name is known as itself and in the reader's compact form (``m_s``
    as ``ms``); ``[symbols]`` entries come on top and win.
    """
    by_name = {str(t): t for t in terms}
    table: dict[str, sp.Symbol] = {}
    groups: dict[str, tuple[str, ...]] = {str(p): ("",) for p in params}
    groups |= {c: ("", "_dot", "_ddot") for c in derivation.coordinates}
    groups |= {u: ("",) for u in derivation.inputs} | {r: ("", "_dot") for r in derivation.road_inputs}
    symbol_of = {str(p): p for p in params}

    def add(key: str, name: str, override: bool) -> None:
        for suffix in groups[name]:
            target = symbol_of.get(name) if not suffix and name in symbol_of else by_name[name + suffix]
            if override or key + suffix not in table:
                table[key + suffix] = target

    for name in groups:
        add(name, name, False)
    for name in groups:
        add(_compact(name), name, False)
    coordinates = {c: c for c in derivation.coordinates}
    problems = [f"[symbols] {pub} = {name!r}: no such parameter, coordinate, input or road input in "
                f"{derivation.spec.name}" for pub, name in transcription.symbols.items() if name not in groups]
    for pub, name in transcription.symbols.items():
        if name not in groups:
            # A stand-in, so that the equations that use it still read; their problem is this entry's.
            for suffix in ("", "_dot", "_ddot"):
                table.setdefault(_compact(pub) + suffix, sp.Symbol(f"{UNMAPPED}{pub}{suffix}"))
            coordinates.setdefault(pub, UNMAPPED + pub)
            coordinates.setdefault(_compact(pub), UNMAPPED + pub)
            continue
        add(_compact(pub), name, True)
        if name in coordinates:
            coordinates[pub] = name
            coordinates[_compact(pub)] = name
    return table, coordinates, problems


def _publication_names(transcription: Transcription) -> dict[str, str]:
    """Spec name → the publication's symbol for it (the ``[symbols]`` key), the first where several map one."""
    names: dict[str, str] = {}
    for pub, name in transcription.symbols.items():
        names.setdefault(name, pub)
    return names


def dotted(latex: str, dots: str) -> str:
    """``\\dot{z}_f`` from ``z_f`` (``dots``: "dot" or "ddot"): the dots over the head, not the subscript."""
    head, rest = re.match(r"(\\[A-Za-z]+|[A-Za-z]+?)(_.*)?$", latex).groups()
    return rf"\{dots}{{{head}}}{rest or ''}"


def _shown_term(term: str, names: dict[str, str]) -> str:
    for suffix in ("_ddot", "_dot", ""):
        base = term[: len(term) - len(suffix)] if suffix else term
        if term.endswith(suffix) and base in names:
            return dotted(names[base], suffix[1:]) if suffix else names[base]
    return term


def _term_symbols(derivation: Derivation) -> list[sp.Symbol]:
    coords = derivation.coordinates
    names = [f"{c}_ddot" for c in coords] + [f"{c}_dot" for c in coords] + list(coords)
    names += derivation.inputs + derivation.road_inputs + [f"{r}_dot" for r in derivation.road_inputs]
    return [sp.Symbol(n, real=True) for n in names]


def _coefficients(expr: sp.Expr, terms: list[sp.Symbol], where: str, source: str) -> dict[str, sp.Expr]:
    """The coefficient of each term in ``expr``; an error naming ``source`` and ``where`` if it is not linear."""
    coeffs = {str(t): sp.expand(expr.coeff(t)) for t in terms}
    rest = sp.expand(expr - sum(c * t for c, t in zip(coeffs.values(), terms)))
    if rest != 0:
        raise _error(source, [f"{where}: terms that are not linear in the states and inputs: {rest}"])
    for name, c in coeffs.items():
        if any(t in c.free_symbols for t in terms):
            raise _error(source, [f"{where}: the coefficient of {name} contains a state or input: {c}"])
    return coeffs


def _monomials(expr: sp.Expr) -> dict[sp.Expr, sp.Expr]:
    """Split a polynomial in the parameters into {monomial: numeric coefficient}."""
    out: dict[sp.Expr, sp.Expr] = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        if term == 0:
            continue
        number, rest = term.as_coeff_Mul()
        out[rest] = out.get(rest, 0) + number
    return {m: c for m, c in out.items() if c != 0}


def classify(printed: sp.Expr, derived: sp.Expr, parameters: list[sp.Symbol]) -> tuple[str, str]:
    """Name the kind of difference between a printed and a derived coefficient.

    Returns ``(kind, note)`` with kind one of ``missing-term`` (absent from the
    print, or part of it missing), ``extra-term``, ``sign``, ``wrong-symbol``
    (one symbol printed for another, throughout or in one term) and ``wrong-coefficient``.
    """
    if printed == 0:
        return "missing-term", "the print has no such term"
    if derived == 0:
        return "extra-term", "the derivation has no such term"
    if sp.expand(printed + derived) == 0:
        return "sign", "printed with the opposite sign"
    for a, b in itertools.permutations(parameters, 2):
        if a in printed.free_symbols and sp.expand(printed.subs(a, b) - derived) == 0:
            return "wrong-symbol", f"{a} printed where {b} belongs"
    p, d = _monomials(printed), _monomials(derived)
    flipped = [m for m in p if m in d and p[m] == -d[m]]
    missing = [m for m in d if m not in p]
    extra = [m for m in p if m not in d]
    other = [m for m in p if m in d and p[m] not in (d[m], -d[m])]

    def show(ms):
        return ", ".join(str(d.get(m, p.get(m)) * m) for m in ms)

    if flipped and not (missing or extra or other):
        return "sign", f"the terms {show(flipped)} are printed with the opposite sign ({', '.join(str(p[m] * m) for m in flipped)})"
    if missing and not (flipped or extra or other):
        return "missing-term", f"the print lacks {show(missing)}"
    if extra and not (flipped or missing or other):
        return "extra-term", f"the print adds {' + '.join(str(p[m] * m) for m in extra)}"
    # One symbol wrong in one term only, e.g. a lever arm L1 printed for L2 beside a correct L1 term.
    for term in sp.Add.make_args(sp.expand(printed)):
        for a, b in itertools.permutations(parameters, 2):
            if a in term.free_symbols and sp.expand(printed - term + term.subs(a, b) - derived) == 0:
                return "wrong-symbol", f"{a} printed where {b} belongs (in the term {term})"
    return "wrong-coefficient", f"printed minus derived is {sp.expand(printed - derived)}"


def _rank_one_evidence(printed_rows: dict[str, dict[str, sp.Expr]], coords: list[str],
                       suffix: str, coefficients: list[sp.Symbol], lengths: list[sp.Symbol]) -> dict[str, str]:
    """For each stiffness (or damping) symbol, test the printed matrix with only
    that element present: an element stores energy ½k(wᵀq)², so its matrix
    must be symmetric and positive semi-definite (k·w·wᵀ). The lengths take
    trial values 3/2, 2, 5/2, … (the message's "B, L" are the lengths, in order)."""
    out = {}
    used = {s for row in printed_rows.values() for c in row.values() for s in c.free_symbols}
    trial = {s: sp.Rational(3 + i, 2) for i, s in enumerate(sorted(set(lengths) & used, key=str))}
    for coef in coefficients:
        rest = {s: 0 for s in coefficients if s != coef} | {coef: 1} | trial
        matrix = sp.Matrix([[printed_rows[r][f"{c}{suffix}"].subs(rest) for c in coords] for r in coords])
        if matrix.is_zero_matrix:
            continue
        if matrix != matrix.T:
            out[str(coef)] = f"with only {coef} present the printed matrix is not symmetric"
            continue
        low = float(np.linalg.eigvalsh(np.array(matrix.evalf(), dtype=float)).min())
        if low < -1e-12:
            out[str(coef)] = (
                f"with only {coef} present the printed matrix is indefinite "
                f"(eigenvalue {low:.3g}·{coef} at B, L = {', '.join(str(v) for v in trial.values())}): "
                "it would let the element release energy it never stored"
            )
    return out


def _implied_geometry(printed: dict[str, dict[str, sp.Expr]], defs: dict) -> dict:
    """Where the printed equations put each wheel and the seat, relative to the anchor."""
    heave, roll, pitch = defs["heave"], defs["roll"], defs["pitch"]
    wheels = [w["symbol"] for w in defs.get("wheels", []) if "of" not in w]
    arms = {}
    for name in wheels + [defs["seat"]]:
        row = printed[name]
        arms[name] = (sp.simplify(row[roll] / row[heave]), sp.simplify(row[pitch] / row[heave]))
    claims = {w["symbol"]: w for w in defs.get("wheels", [])}
    anchor = defs["anchor"]
    a_roll, a_pitch = arms[anchor]
    opposite = {"left": "right", "right": "left", "front": "rear", "rear": "front"}
    side_of, axle_of = {}, {}
    for name in wheels:
        r, p = arms[name]
        side_of[name] = claims[anchor]["side"] if sp.sign(r) == sp.sign(a_roll) else opposite[claims[anchor]["side"]]
        axle_of[name] = claims[anchor]["axle"] if p == a_pitch else opposite[claims[anchor]["axle"]]
    meanings = {}
    for name in wheels:
        r, p = arms[name]
        for s in r.free_symbols:
            if sp.Abs(r) == s / 2:
                meanings[str(s)] = "track width"
        for s in p.free_symbols:
            meanings[str(s)] = f"{axle_of[name]} axle to centre of mass"
    seat_roll, seat_pitch = arms[defs["seat"]]
    for s in seat_roll.free_symbols:
        meanings[str(s)] = "seat lateral offset"
    for s in seat_pitch.free_symbols:
        meanings[str(s)] = "seat longitudinal offset"
    seat_side = side_of[anchor] if sp.sign(seat_roll) == sp.sign(a_roll) else opposite[side_of[anchor]]
    seat_end = axle_of[anchor] if sp.sign(seat_pitch) == sp.sign(a_pitch) else opposite[axle_of[anchor]]
    return {
        "arms": {k: (str(v[0]), str(v[1])) for k, v in arms.items()},
        "side": side_of,
        "axle": axle_of,
        "meaning": meanings,
        "seat": f"{seat_side} of and towards the {seat_end} axle from the centre of mass",
    }


def _text_findings(geometry: dict, defs: dict) -> list[Finding]:
    findings = []
    note_anchor = defs.get("anchor_note", "")
    for claim in defs.get("wheels", []):
        coordinate = claim.get("of", claim["symbol"])
        side, axle = geometry["side"][coordinate], geometry["axle"][coordinate]
        if (side, axle) != (claim["side"], claim["axle"]):
            roll_arm, pitch_arm = geometry["arms"][coordinate]
            findings.append(Finding(
                0, claim["symbol"], f"{claim['side']} {claim['axle']}", f"{side} {axle}", "text-definition",
                f"text: '{claim['text']}'. Eq. of {coordinate} puts its corner at roll arm {roll_arm} "
                f"and pitch arm {pitch_arm}, i.e. on the {axle} axle and the {side} side. {note_anchor}",
            ))
    for claim in defs.get("lengths", []):
        implied = geometry["meaning"].get(claim["symbol"], "not used as a lever arm")
        if implied != claim["meaning"]:
            findings.append(Finding(
                0, claim["symbol"], claim["meaning"], implied, "text-definition",
                f"text: '{claim['text']}'. In the printed equations {claim['symbol']} is the pitch arm "
                f"of the wheels on the {implied.split()[0]} axle.",
            ))
    return findings


def check_paper(transcription: Transcription | str | Path | None = None,
                derivation: Derivation | None = None) -> PaperCheck:
    """Compare the printed equations with the derivation.

    Parameters
    ----------
    transcription : Transcription or path, optional
        A read transcription, or the path of a transcription file. Default:
        the shipped transcription of Li & Chen (2002).
    derivation : Derivation, optional
        Default: the derivation of the transcription's model (``full8``).

    Returns
    -------
    PaperCheck

    Raises
    ------
    InputError
        Every problem at once: of a file's entries (:func:`load_transcription`),
        of its ``[symbols]`` and of reading its equations. Only a model that is
        not one stops the check before the equations are read.
    """
    problems = []  # every problem of the file, its symbols and its equations, raised once after all are read
    if transcription is None:
        transcription = load_transcription()
    elif isinstance(transcription, (str, Path)):
        path = transcription
        transcription, problems = _read_transcription(path)
        if transcription is None:
            raise _error(str(path), problems)
    if derivation is None:
        try:
            derivation = derive(load_spec(transcription.spec_path()))
        except FullcarError as exc:
            if not problems:
                raise
            raise _error(transcription.source, problems + [f"[paper] model {transcription.model!r}: "
                                                           f"{one_line(exc)}"[:600]]) from None
    terms = _term_symbols(derivation)
    term_names = [str(t) for t in terms]
    params = [derivation.spec.symbol(n) for n in derivation.spec.parameter_names]
    # The transcription is read with the derivation's symbols so that printed
    # and derived coefficients compare as the same SymPy objects.
    table, coordinate_of, unknown = _symbol_table(transcription, derivation, params, terms)
    problems += unknown
    # Parameters the publication writes its own way are compared as symbols of its names, so that every
    # coefficient and note comes out in the publication's symbols.
    names = _publication_names(transcription)
    display = {p: sp.Symbol(names[str(p)], positive=True) for p in params if str(p) in names}
    table = {k: display.get(v, v) for k, v in table.items()}
    params = [display.get(p, p) for p in params]
    lhs = {c: e.xreplace(display) for c, e in zip(derivation.coordinates, derivation.equations())}
    printed, derived, findings = {}, {}, []
    exprs: list[tuple[sp.Expr, sp.Expr]] = []  # (printed, derived) of each finding
    equations = []
    readable = []
    defined = transcription.definitions
    problems += [f"[definitions] {key}: {defined[key]!r} is not a coordinate of {derivation.spec.name} "
                 f"(coordinates: {', '.join(derivation.coordinates)})"
                 for key in _DEFINITION_COORDINATES if key in defined and defined[key] not in derivation.coordinates]
    for i, claim in enumerate(defined.get("wheels", [])):
        key = "of" if "of" in claim else "symbol"  # a claim of a mass symbol says which coordinate it is "of"
        if claim[key] not in derivation.coordinates:
            problems.append(f"definitions.wheels[{i}].{key}: {claim[key]!r} is not a coordinate of "
                            f"{derivation.spec.name}")
    for eq in transcription.equations:
        coordinate = coordinate_of.get(eq.coordinate)
        if coordinate is not None and coordinate.startswith(UNMAPPED):
            continue  # its [symbols] entry is the problem, reported once
        if coordinate is None:
            problems.append(f"equation ({eq.number}): no coordinate {eq.coordinate!r} in {derivation.spec.name} "
                            f"(coordinates: {', '.join(derivation.coordinates)}; or map it in [symbols])")
            continue
        eq = PrintedEquation(eq.number, coordinate, eq.latex, eq.readings)
        latex = eq.latex
        for reading in eq.readings:
            latex = latex.replace(reading.printed, reading.read_as)
        try:
            expr = read_equation(latex, table)
        except InputError as exc:
            problems.append(f"equation ({eq.number}): {exc}. If the print is at fault, record how to read it in "
                            "[[equations.readings]].")
            continue
        if any(str(x).startswith(UNMAPPED) for x in expr.free_symbols):
            continue  # as above: what it says of a symbol that names nothing cannot be compared
        try:
            readable.append((eq, _coefficients(expr, terms, f"equation ({eq.number})", transcription.source)))
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise _error(transcription.source, problems)
    for eq, p in readable:
        equations.append(eq)
        d = _coefficients(lhs[eq.coordinate], terms, f"derived equation of {eq.coordinate}", derivation.spec.name)
        printed[eq.number], derived[eq.number] = p, d
        readings = {r.term: r for r in eq.readings}
        for name in term_names:
            if sp.expand(p[name] - d[name]) == 0:
                if name in readings:
                    r = readings[name]
                    findings.append(Finding(eq.number, name, r.printed, str(d[name]), "ambiguous-print",
                                            f"read as '{r.read_as}'; so read the coefficient agrees. {r.note}"))
                    exprs.append((p[name], d[name]))
                continue
            kind, note = classify(p[name], d[name], params)
            if name in readings:
                note += f" (read as '{readings[name].read_as}')"
            findings.append(Finding(eq.number, name, str(p[name]), str(d[name]), kind, note))
            exprs.append((p[name], d[name]))
    by_coordinate = {eq.coordinate: printed[eq.number] for eq in equations}
    geometry = {}
    if set(derivation.coordinates) <= by_coordinate.keys():
        _annotate(findings, exprs, by_coordinate, derivation, equations, display, names)
    # The publication's order: by equation number (the text's findings, equation 0, last).
    order = sorted(range(len(findings)), key=lambda i: findings[i].equation)
    findings = [dataclasses.replace(findings[i], term=_shown_term(findings[i].term, names)) for i in order]
    if transcription.definitions and set(derivation.coordinates) <= by_coordinate.keys():
        geometry = _implied_geometry(by_coordinate, transcription.definitions)
        findings += _text_findings(geometry, transcription.definitions)
    read = dataclasses.replace(transcription, equations=tuple(equations))  # coordinates as the spec names them
    return PaperCheck(findings, term_names, printed, derived, geometry, derivation, read, names)


def _annotate(findings: list[Finding], exprs: list[tuple[sp.Expr, sp.Expr]],
              printed: dict[str, dict[str, sp.Expr]], derivation: Derivation,
              equations: list[PrintedEquation], display: dict | None = None, names: dict | None = None) -> None:
    """Add to each finding the evidence that the derivation, not the print, is right.

    ``display`` maps spec parameter symbols to the publication's, ``names`` spec names to its symbols.
    """
    display, names = display or {}, names or {}
    coords = derivation.coordinates
    number_of = {eq.coordinate: eq.number for eq in equations}
    coordinate_of = {v: k for k, v in number_of.items()}
    spec = derivation.spec

    def symbol(name: str) -> sp.Symbol:
        return display.get(spec.symbol(name), spec.symbol(name))

    def shown(name: str) -> str:
        return names.get(name, name)

    stiff = [symbol(e.stiffness.name) for e in spec.elements if isinstance(e.stiffness, sp.Symbol)]
    damp = [symbol(e.damping.name) for e in spec.elements if isinstance(e.damping, sp.Symbol)]
    lengths = [symbol(p.name) for p in spec.parameters if p.kind == "length"]
    energy = (_rank_one_evidence(printed, coords, "", stiff, lengths)
              | _rank_one_evidence(printed, coords, "_dot", damp, lengths))
    swap = {**{k: d for k, d in zip(stiff, damp)}, **{d: k for k, d in zip(stiff, damp)}}
    for i, (f, (printed_here, derived_here)) in enumerate(zip(findings, exprs)):
        own = coordinate_of[f.equation]
        extra = []
        base, dot = (f.term[:-4], "_dot") if f.term.endswith("_dot") else (f.term, "")
        if base in coords and not f.term.endswith("_ddot"):
            partner = printed[base][f"{own}{dot}"]
            matrix = "C" if dot else "K"
            if sp.expand(partner - printed_here) != 0:
                extra.append(f"its transpose partner {matrix}[{shown(base)},{shown(own)}] is printed as {partner}, "
                             f"so the printed {matrix} is not symmetric")
            counterpart = printed[own][base if dot else f"{base}_dot"]
            if sp.expand(counterpart.subs(swap, simultaneous=True) - derived_here) == 0:
                other = "stiffness" if dot else "damping"
                extra.append(f"the {other} term of the same element layout is printed correctly ({counterpart})")
            involved = sorted((str(x) for x in sp.expand(printed_here - derived_here).free_symbols), key=_natural)
            extra += [energy[name] for name in involved if name in energy]
        if f.term in derivation.inputs:
            j = derivation.inputs.index(f.term)
            column = [str(printed[c][f.term]) for c in coords]
            element = next(e for e in spec.elements if e.force == f.term)
            extra.append(
                f"by virtual work δW = {shown(f.term)}·δΔ the coefficient is −∂Δ/∂{shown(own)} for the extension Δ "
                f"of element {element.name}, whose lever arms the print itself gives in its spring terms; "
                f"the printed column of {shown(f.term)} over ({', '.join(shown(c) for c in coords)}) is "
                f"({', '.join(column)}), which is not "
                f"−∂Δ/∂q = ({', '.join(str((-x).xreplace(display)) for x in derivation.F[:, j])})"
            )
        if extra:
            findings[i] = Finding(f.equation, f.term, f.printed, f.derived, f.kind, f.note + "; " + "; ".join(extra))



def _natural(name: str) -> tuple[str, int]:
    """Sort key putting k2 before k10."""
    head = name.rstrip("0123456789")
    return head, int(name[len(head):] or 0)
