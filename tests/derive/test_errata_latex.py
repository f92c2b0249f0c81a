"""The errata's corrected equations are LaTeX that reads back as the derivation, for any symbols.

Two publications: a quarter car printed in the spec's own letter-subscripted
symbols (m_s, z_s, k_t, z_0; equation (1) the wheel's, (2) the body's, the
spec's order reversed), and the textbook half car of
test_check_any_publication in its own symbols (k_{tf}, \\theta, z_{0f}),
mapped by ``[symbols]``. Reference: the derivation's own equations; every
corrected equation of the errata is read back with the project's LaTeX reader
(the one that reads the transcriptions) and must equal the derived
``M q̈ + C q̇ + K q − F u − K_r r − C_r ṙ`` exactly, in the publication's
numbering and order.
"""

import re

import sympy as sp

from fullcar.derive import paper_check as pc
from fullcar.derive.errata import findings_table, render_errata
from fullcar.derive.latex_reader import read_equation
from test_check_any_publication import FRONT, HEAVE, PITCH_WRONG, REAR, _transcription

WHEEL = (r"m_u \ddot{z}_u + c_s(\dot{z}_u - \dot{z}_s) + k_s(z_u - z_s) + c_t \dot{z}_u + k_t z_u + u"
         r" = k_t z_0 + c_t \dot{z}_0 \quad (1)")
BODY_WRONG = r"m_s \ddot{z}_s + c_s(\dot{z}_s - \dot{z}_u) + k_s(z_s + z_u) - u = 0 \quad (2)"


def _read_back(errata: str, check) -> dict[int, sp.Expr]:
    """Each corrected equation of the errata, read by the LaTeX reader, by its \\tag number."""
    d = check.derivation
    terms = pc._term_symbols(d)
    params = [d.spec.symbol(n) for n in d.spec.parameter_names]
    table, _, _ = pc._symbol_table(check.transcription, d, params, terms)
    corrected = errata.split("## Corrected equations", 1)[1]
    blocks = re.findall(r"\$\$\n(.*?) \\tag\{(\d+)\}\n\$\$", corrected)
    return {int(number): read_equation(latex, table) for latex, number in blocks}


def test_letter_subscripted_symbols_render_and_read_back(tmp_path):
    path = tmp_path / "quarter.toml"
    path.write_text("\n".join([
        "[paper]", 'authors = "B. Author"', "year = 2001", 'model = "quarter2"', "",
        "[[equations]]", "number = 1", "coordinate = 'z_u'", f"latex = '''{WHEEL}'''", "",
        "[[equations]]", "number = 2", "coordinate = 'z_s'", f"latex = '''{BODY_WRONG}'''", ""]))
    check = pc.check_paper(pc.load_transcription(path))
    assert [(f.equation, f.term, f.kind) for f in check.findings] == [(2, "z_u", "sign")]
    errata = render_errata(check)
    assert r"m_{s} \ddot{z}_{s}" in errata and r"\dot{z}_{0}" in errata  # subscripts and dots kept
    back = _read_back(errata, check)
    assert list(back) == [1, 2]  # the publication's numbering and order
    derived = dict(zip(check.derivation.coordinates, check.derivation.equations()))
    assert sp.expand(back[1] - derived["z_u"]) == 0
    assert sp.expand(back[2] - derived["z_s"]) == 0


def test_a_publication_s_own_symbols_render_and_read_back(tmp_path):
    path = _transcription(tmp_path, [("\\theta", PITCH_WRONG), ("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE)])
    check = pc.check_paper(pc.load_transcription(path))
    errata = render_errata(check)
    assert r"I_y \ddot{\theta}" in errata and "k_{tf}" in errata and r"\dot{z}_{0f}" in errata
    assert "m5" not in errata.split("## Corrected equations", 1)[1]  # no spec symbol leaks into the LaTeX
    back = _read_back(errata, check)
    assert list(back) == [1, 2, 3, 4]
    coordinate_of = {eq.number: eq.coordinate for eq in check.transcription.equations}
    derived = dict(zip(check.derivation.coordinates, check.derivation.equations()))
    for number, expr in back.items():
        assert sp.expand(expr - derived[coordinate_of[number]]) == 0, number


def test_a_long_coefficient_shows_the_term_that_differs_not_a_cut(tmp_path):
    wrong = PITCH_WRONG.replace(r"(a^2 k_f + b^2 k_r) \theta", r"(a^2 k_f + a^2 k_r + a b k_f + a b k_r + b^2 k_f) \theta")
    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", wrong)])
    table = findings_table(pc.check_paper(pc.load_transcription(path)))
    assert "…" not in table.replace("… +", "")  # only the "shared terms left out" marker, never a cut
    row = next(line for line in table.splitlines() if line.startswith("4") and "\\theta " in line)
    assert "… + " in row and "b**2*k_r" in row


def test_the_shipped_table_hides_nothing(paper_check):
    table = findings_table(paper_check)
    # the print read one way (they agree): shown whole; a sign error over four terms: each term, signed
    assert r"- L_1(c_2 + c_4) - L_2(c_6 + c_8) - L_4 c_9] \dot{y}_5" in table
    assert "… + B*L1*k2/2 - B*L1*k4/2 - B*L2*k6/2 + B*L2*k8/2" in table
    assert "… - B*L1*k2/2 + B*L1*k4/2 + B*L2*k6/2 - B*L2*k8/2" in table
