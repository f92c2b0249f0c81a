"""`fullcar check-paper` lists each real discrepancy of the print once, and nothing else.

Reference: the print of Li & Chen (2002) eqs. (1)-(8) checked by hand against
the corner kinematics z_i = y5 + (±B/2) y6 + (∓L1 | ±L2) y7 that the wheel
equations (1)-(4) themselves print. By hand, the print has: k9 missing from the
y5 stiffness of (5); the actuator terms of (6) and (7) with the wrong sign; L2
for L1 in the y2 stiffness of (7); the B-terms of the y6 stiffness of (7) with
the wrong sign; an unopened bracket in the y5-damping of (7); and in the text
the wheels 2 and 3 swapped and the axles of L1 and L2 swapped.
"""

import json
from pathlib import Path

import pytest
import sympy as sp

ROOT = Path(__file__).resolve().parents[2]

EXPECTED = {
    (5, "y5"): "missing-term",
    (6, "u1"): "sign", (6, "u2"): "sign", (6, "u3"): "sign", (6, "u4"): "sign",
    (7, "y5_dot"): "ambiguous-print",
    (7, "y2"): "wrong-symbol",
    (7, "y6"): "sign",
    (7, "u1"): "sign", (7, "u2"): "sign", (7, "u3"): "sign", (7, "u4"): "sign",
    (0, "y2"): "text-definition", (0, "y3"): "text-definition",
    (0, "m2"): "text-definition", (0, "m3"): "text-definition",
    (0, "L1"): "text-definition", (0, "L2"): "text-definition",
}


def test_each_real_discrepancy_is_listed_once(paper_check):
    found = [(f.equation, f.term) for f in paper_check.findings]
    assert len(found) == len(set(found))
    assert {(f.equation, f.term): f.kind for f in paper_check.findings} == EXPECTED


def test_nothing_is_listed_where_print_and_derivation_agree(paper_check):
    listed = {(f.equation, f.term) for f in paper_check.findings}
    compared = 0
    for number, printed in paper_check.printed.items():
        for term in paper_check.terms:
            p, d = printed[term], paper_check.derived[number][term]
            if (number, term) not in listed:
                assert sp.expand(p - d) == 0, (number, term)
                compared += 1
    assert compared > 8 * 30  # every term of every equation was looked at


def test_findings_carry_the_evidence(paper_check):
    notes = {(f.equation, f.term): f.note for f in paper_check.findings}
    assert "indefinite" in notes[(5, "y5")]
    assert "not symmetric" in notes[(7, "y2")]
    assert "virtual work" in notes[(6, "u1")]
    assert "L2 printed where L1 belongs" in notes[(7, "y2")]


@pytest.fixture(scope="module")
def derived_latex(paper_check):
    """errata.equation_latex of each coordinate of the derivation (seconds of SymPy), made once for
    the two tests of the errata below."""
    from fullcar.derive.errata import equation_latex

    d = paper_check.derivation
    return {c: equation_latex(d, c) for c in d.coordinates}


def test_corrected_equations_read_back_as_the_derivation(paper_check, derived_latex):
    """Round trip: the errata's LaTeX, read by the same reader, has no equation findings."""
    from fullcar.derive.paper_check import PrintedEquation, Transcription, check_paper, load_transcription

    d = paper_check.derivation
    shipped = load_transcription()
    corrected = Transcription(
        model="full8",
        equations=tuple(PrintedEquation(i + 1, c, derived_latex[c], ()) for i, c in enumerate(d.coordinates)),
        definitions=shipped.definitions,
        source="corrected",
    )
    result = check_paper(corrected, d)
    assert [f for f in result.findings if f.equation != 0] == []


def test_an_unreadable_print_without_a_reading_is_an_error(paper_check):
    from fullcar.derive.paper_check import check_paper, load_transcription
    from fullcar.errors import InputError

    shipped = load_transcription()
    eq7 = shipped.equations[6]
    bare = type(eq7)(eq7.number, eq7.coordinate, eq7.latex, ())
    broken = type(shipped)(shipped.model, shipped.equations[:6] + (bare,) + shipped.equations[7:],
                           shipped.definitions, "broken")
    with pytest.raises(InputError, match=r"equation \(7\).*never opened.*readings"):
        check_paper(broken, paper_check.derivation)


@pytest.mark.slow
def test_cli_json_has_the_contract_keys(cli, paper_check, monkeypatch):
    """`fullcar check-paper --json` prints the default check (this session's, which is the same
    computation: the shipped transcription against the full8 derivation) in the contract's form."""
    import fullcar.derive.paper_check as module
    from fullcar.derive.spec import load_spec

    assert load_spec(module.load_transcription().spec_path()).sha256 == paper_check.derivation.spec.sha256
    asked = []
    monkeypatch.setattr(module, "check_paper", lambda transcription=None: asked.append(transcription) or paper_check)
    result = cli("check-paper", "--json")
    assert result.returncode == 1, result.stderr  # findings: status 1
    assert asked == [None]
    rows = json.loads(result.stdout)
    assert {(r["equation"], r["term"]) for r in rows} == set(EXPECTED)
    for r in rows:
        assert set(r) == {"equation", "term", "printed", "derived", "kind", "note"}
        assert isinstance(r["equation"], int)


def test_checked_in_errata_is_what_the_command_renders(paper_check, derived_latex, monkeypatch):
    import fullcar.derive.errata as errata
    from fullcar.derive.errata import render_errata

    real = errata.equation_latex
    monkeypatch.setattr(errata, "equation_latex", lambda d, c, names=None: derived_latex[c]
                        if d is paper_check.derivation and not names else real(d, c, names))
    assert (ROOT / "docs" / "paper-errata.md").read_text() == render_errata(paper_check), (
        "docs/paper-errata.md is stale: run `fullcar check-paper --errata -o docs/paper-errata.md`"
    )
