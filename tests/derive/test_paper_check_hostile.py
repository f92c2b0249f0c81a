"""Hostile transcription files against ``check_paper(path)``: every problem of the file is one InputError
(exit 2), never an internal error, and a problem is reported once, not again as each equation's."""

import pytest

from fullcar.derive.paper_check import PAPER_PATH, check_paper
from fullcar.errors import InputError

from test_check_any_publication import FRONT, HEAVE, PITCH, REAR, _transcription

SHIPPED = PAPER_PATH.read_text(encoding="utf-8")
BOOK = [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", PITCH)]


@pytest.mark.parametrize("edit, problem", [
    (lambda text: "definitions = 3\n" + text.split("[definitions]")[0], "[definitions] must be a table, got int"),
    (lambda text: text.replace('heave = "y5"\n', "", 1), "[definitions] heave: required"),
    (lambda text: text.replace('heave = "y5"', 'heave = "y9"', 1), "[definitions] heave: 'y9' is not a coordinate"),
    (lambda text: text.replace('side = "left"', 'side = "up"', 1), "definitions.wheels[0].side: required, 'left' or"),
    (lambda text: text.replace('anchor = "y1"', 'anchor = "y5"', 1), "[definitions] anchor: 'y5' is not the symbol"),
], ids=["not-a-table", "no-heave", "no-such-coordinate", "bad-side", "anchor-not-a-wheel"])
def test_a_malformed_definitions_table_is_one_input_error(tmp_path, edit, problem):
    path = tmp_path / "paper.toml"
    path.write_text(edit(SHIPPED), encoding="utf-8")
    with pytest.raises(InputError) as info:
        check_paper(path)
    assert len(info.value.problems) == 1 and info.value.problems[0].startswith(problem), info.value.problems


def test_claims_that_are_not_an_array_of_tables_are_reported_and_not_read(tmp_path):
    """wheels = 3: its problems (and the anchor it leaves without a wheel) are the error; the malformed claims
    are never read as claims (they were a TypeError, exit 3)."""
    path = tmp_path / "paper.toml"
    text = SHIPPED.split("[[definitions.wheels]]")[0].replace("anchor_note", "wheels = 3\nanchor_note", 1)
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        check_paper(path)
    assert info.value.problems == ["[[definitions.wheels]] must be an array of tables",
                                   "[definitions] anchor: 'y1' is not the symbol of a [[definitions.wheels]] entry"]


def test_a_spec_path_that_cannot_be_read_is_listed_with_the_files_other_problems(tmp_path):
    path = _transcription(tmp_path, BOOK, model="missing.toml")
    path.write_text(path.read_text().replace("[symbols]", "[extra]\nx = 1\n\n[symbols]", 1))
    with pytest.raises(InputError) as info:
        check_paper(path)
    problems = info.value.problems
    assert problems[0].startswith("unknown table [extra]") and len(problems) == 2, problems
    assert problems[1].startswith("[paper] model 'missing.toml': ") and "missing.toml" in problems[1][28:]


def test_a_symbols_entry_that_names_nothing_is_one_problem_not_one_per_equation(tmp_path):
    """A parameter mapped onto nothing (used in three equations), a coordinate mapped onto nothing (the
    equation of z_b and every rate of it), and a value that is not a string: three problems, one each."""
    path = _transcription(tmp_path, BOOK)
    text = path.read_text().replace("'a' = 'L1'", "'a' = 'L9'").replace("'z_b' = 'y5'", "'z_b' = 'y9'")
    path.write_text(text.replace("[symbols]", "[symbols]\n'q' = 5", 1))
    with pytest.raises(InputError) as info:
        check_paper(path)
    assert info.value.problems == [
        "[symbols] 'q' = 5: must map the publication symbol to a spec name (a string)",
        "[symbols] a = 'L9': no such parameter, coordinate, input or road input in bookhalf",
        "[symbols] z_b = 'y9': no such parameter, coordinate, input or road input in bookhalf"]


def test_an_unknown_key_of_an_equation_is_named(tmp_path):
    path = _transcription(tmp_path, BOOK)
    path.write_text(path.read_text().replace("number = 2\n", "number = 2\nreading = 'x'\n", 1))
    with pytest.raises(InputError) as info:
        check_paper(path)
    assert info.value.problems == [
        "equations[1]: unknown key(s) reading (allowed: number, coordinate, latex, readings)"]
