"""Hostile transcription files against ``check_paper(path)``: every problem of the file is one InputError
(exit 2), never an internal error, and a problem is reported once, not again as each equation's.

The strict xfails are review findings: each passes once the check behaves as docs/paper-check.md states.
"""

import pytest

from fullcar.derive.paper_check import PAPER_PATH, check_paper
from fullcar.errors import InputError

from test_check_any_publication import FRONT, HEAVE, PITCH, REAR, _transcription

SHIPPED = PAPER_PATH.read_text(encoding="utf-8")


@pytest.mark.xfail(strict=True, raises=(TypeError, KeyError),
                   reason="[definitions] is never checked: a malformed one is an internal error (exit 3)")
@pytest.mark.parametrize("edit", [
    lambda text: "definitions = 3\n" + text.split("[definitions]")[0],
    lambda text: text.replace('heave = "y5"\n', "", 1),
], ids=["not-a-table", "no-heave"])
def test_a_malformed_definitions_table_is_one_input_error(tmp_path, edit):
    path = tmp_path / "paper.toml"
    path.write_text(edit(SHIPPED), encoding="utf-8")
    with pytest.raises(InputError, match="definitions"):
        check_paper(path)


@pytest.mark.xfail(strict=True, reason="a [paper] model .toml that cannot be read hides the file's other problems")
def test_a_spec_path_that_cannot_be_read_is_listed_with_the_files_other_problems(tmp_path):
    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", PITCH)],
                          model="missing.toml")
    path.write_text(path.read_text().replace("[symbols]", "[extra]\nx = 1\n\n[symbols]", 1))
    with pytest.raises(InputError) as info:
        check_paper(path)
    assert any("unknown table [extra]" in p for p in info.value.problems), info.value.problems


@pytest.mark.xfail(strict=True, reason="a [symbols] entry that names nothing is reported again as an unknown "
                                       "symbol of each equation that uses it, with advice to record a reading")
def test_a_symbols_entry_that_names_nothing_is_one_problem_not_one_per_equation(tmp_path):
    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", PITCH)])
    path.write_text(path.read_text().replace("'a' = 'L1'", "'a' = 'L9'"))
    with pytest.raises(InputError) as info:
        check_paper(path)
    assert info.value.problems == ["[symbols] a = 'L9': no such parameter, coordinate, input or road input in "
                                   "bookhalf"]
