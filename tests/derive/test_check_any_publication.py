"""`fullcar check-paper TRANSCRIPTION.toml` checks any publication's printed equations.

The publication here is a textbook half car (bounce and pitch on two wheels),
transcribed in the book's own symbols (m_b, I_y, k_f, k_{tf}, a, b, z_b,
\\theta …) and mapped onto a spec written in the test with the paper's
numbered symbols (m5, m6, k2, k1, L1, L2, y5, y7 …) by a [symbols] table.

Reference: the equations of motion written out by hand from Newton's laws for
this car (front contact at z_b − aθ, rear at z_b + bθ, θ positive nose down,
actuators pushing body and wheel apart). The correct transcription must give
no finding; the one with one deliberate sign error and one wrong lever arm
must give exactly those two findings.
"""

import json

import pytest

from fullcar.derive.errata import render_errata
from fullcar.derive.paper_check import check_paper, load_transcription
from fullcar.errors import InputError

SPEC = '''
[model]
name = "bookhalf"
title = "Textbook half car"

''' + "".join(f'[[parameters]]\nname = "{n}"\nkind = "{k}"\n\n' for n, k in [
    ("m1", "mass"), ("m2", "mass"), ("m5", "mass"), ("m6", "inertia"),
    ("k1", "stiffness"), ("k2", "stiffness"), ("k3", "stiffness"), ("k4", "stiffness"),
    ("c1", "damping"), ("c2", "damping"), ("c3", "damping"), ("c4", "damping"),
    ("L1", "length"), ("L2", "length")]) + "".join(
    f'[[coordinates]]\nname = "{n}"\nkind = "{k}"\n\n' for n, k in [
        ("y1", "translation"), ("y2", "translation"), ("y5", "translation"), ("y7", "rotation")]) + '''
[[inputs]]
name = "u1"

[[inputs]]
name = "u2"

[[road_inputs]]
name = "y01"

[[road_inputs]]
name = "y02"

[[bodies]]
name = "body"
mass = "m5"
heave = "y5"
pitch = "y7"
pitch_inertia = "m6"

[[bodies.points]]
name = "front"
x = "L1"

[[bodies.points]]
name = "rear"
x = "-L2"

[[bodies]]
name = "front_wheel"
mass = "m1"
heave = "y1"

[[bodies]]
name = "rear_wheel"
mass = "m2"
heave = "y2"

[[elements]]
name = "front_tyre"
role = "tyre"
upper = "front_wheel"
lower = "road.y01"
stiffness = "k1"
damping = "c1"

[[elements]]
name = "front_suspension"
role = "suspension"
upper = "body.front"
lower = "front_wheel"
stiffness = "k2"
damping = "c2"
force = "u1"

[[elements]]
name = "rear_tyre"
role = "tyre"
upper = "rear_wheel"
lower = "road.y02"
stiffness = "k3"
damping = "c3"

[[elements]]
name = "rear_suspension"
role = "suspension"
upper = "body.rear"
lower = "rear_wheel"
stiffness = "k4"
damping = "c4"
force = "u2"
'''

SYMBOLS = {
    "m_f": "m1", "m_r": "m2", "m_b": "m5", "I_y": "m6",
    "k_{tf}": "k1", "k_f": "k2", "k_{tr}": "k3", "k_r": "k4",
    "c_{tf}": "c1", "c_f": "c2", "c_{tr}": "c3", "c_r": "c4",
    "a": "L1", "b": "L2", "z_f": "y1", "z_r": "y2", "z_b": "y5", "\\theta": "y7",
    "u_f": "u1", "u_r": "u2", "z_{0f}": "y01", "z_{0r}": "y02",
}

# The book's equations, by hand (Newton), in its own symbols.
FRONT = (r"m_f \ddot{z}_f + c_f(\dot{z}_f - \dot{z}_b + a \dot{\theta}) + k_f(z_f - z_b + a \theta)"
         r" + c_{tf} \dot{z}_f + k_{tf} z_f + u_f = k_{tf} z_{0f} + c_{tf} \dot{z}_{0f} \quad (1)")
REAR = (r"m_r \ddot{z}_r + c_r(\dot{z}_r - \dot{z}_b - b \dot{\theta}) + k_r(z_r - z_b - b \theta)"
        r" + c_{tr} \dot{z}_r + k_{tr} z_r + u_r = k_{tr} z_{0r} + c_{tr} \dot{z}_{0r} \quad (2)")
HEAVE = (r"m_b \ddot{z}_b + (c_f + c_r) \dot{z}_b - c_f \dot{z}_f - c_r \dot{z}_r + (b c_r - a c_f) \dot{\theta}"
         r" + (k_f + k_r) z_b - k_f z_f - k_r z_r + (b k_r - a k_f) \theta - u_f - u_r = 0 \quad (3)")
PITCH = (r"I_y \ddot{\theta} + (b c_r - a c_f) \dot{z}_b + a c_f \dot{z}_f - b c_r \dot{z}_r"
         r" + (a^2 c_f + b^2 c_r) \dot{\theta} + (b k_r - a k_f) z_b + a k_f z_f - b k_r z_r"
         r" + (a^2 k_f + b^2 k_r) \theta + a u_f - b u_r = 0 \quad (4)")

# One sign error (the front damper's wheel term in the heave equation) and one
# wrong lever arm (a for b on the rear spring's heave term in the pitch equation).
HEAVE_WRONG = HEAVE.replace(r"- c_f \dot{z}_f", r"+ c_f \dot{z}_f")
PITCH_WRONG = PITCH.replace(r"(b k_r - a k_f) z_b", r"(a k_r - a k_f) z_b")


def _toml_string(text: str) -> str:
    return "'''" + text + "'''"


def _transcription(tmp_path, equations, model="bookhalf.toml"):
    (tmp_path / "bookhalf.toml").write_text(SPEC)
    path = tmp_path / "book.toml"
    lines = ['[paper]', 'title = "A textbook half car"', 'authors = "A. Author"', "year = 1999",
             f'model = "{model}"', "", "[symbols]"]
    lines += [f"'{k}' = '{v}'" for k, v in SYMBOLS.items()]  # literal strings: no TOML escapes
    for number, (coordinate, latex) in enumerate(equations, start=1):
        lines += ["", "[[equations]]", f"number = {number}", f"coordinate = '{coordinate}'",
                  f"latex = {_toml_string(latex)}"]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_the_correct_transcription_has_no_findings(tmp_path):
    assert HEAVE_WRONG != HEAVE and PITCH_WRONG != PITCH
    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", PITCH)])
    assert check_paper(load_transcription(path)).findings == []


@pytest.mark.slow
def test_one_sign_error_and_one_wrong_lever_arm_are_exactly_the_findings(tmp_path, cli):
    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE_WRONG), ("\\theta", PITCH_WRONG)])
    check = check_paper(load_transcription(path))
    # In the book's symbols: its terms, its coefficients, its lever arms.
    assert [(f.equation, f.term, f.kind) for f in check.findings] == [
        (3, "\\dot{z}_f", "sign"), (4, "z_b", "wrong-symbol")]
    assert (check.findings[0].printed, check.findings[0].derived) == ("c_f", "-c_f")
    assert "a printed where b belongs" in check.findings[1].note
    errata = render_errata(check)
    assert errata.startswith("# Errata: A. Author (1999), equations (1)–(4)")
    assert "bookhalf.toml" in errata and "\\tag{4}" in errata
    assert f"Generated by `fullcar check-paper {path} --errata`" in errata
    result = cli("check-paper", str(path), "--json")
    assert result.returncode == 1, result.stderr  # findings: status 1
    assert [(r["equation"], r["term"], r["kind"]) for r in json.loads(result.stdout)] == [
        (3, "\\dot{z}_f", "sign"), (4, "z_b", "wrong-symbol")]
    assert cli("check-paper", str(path), "--exit-zero").returncode == 0
    written = cli("check-paper", str(path), "--errata", "-o", str(tmp_path / "errata.md"))
    assert written.returncode == 1
    assert f"Generated by `fullcar check-paper {path} --errata -o {tmp_path / 'errata.md'}`" in \
        (tmp_path / "errata.md").read_text()


def test_unknown_symbols_and_coordinates_are_named(tmp_path):
    path = _transcription(tmp_path, [("z_q", FRONT)])
    with pytest.raises(InputError, match="no coordinate 'z_q' in bookhalf"):
        check_paper(load_transcription(path))
    path.write_text(path.read_text().replace("'a' = 'L1'", "'a' = 'L9'"))
    with pytest.raises(InputError, match=r"\[symbols\] a = 'L9': no such parameter"):
        check_paper(load_transcription(path))
    path.write_text(path.read_text().replace('model = "bookhalf.toml"', 'model = "nosuch"'))
    with pytest.raises(InputError, match=r"\[paper\] model must be a shipped model"):
        load_transcription(path)


def test_a_files_entries_symbols_and_equations_are_one_error(tmp_path, capsys):
    """A transcription file with an unknown table, a [symbols] entry naming nothing of the model and an
    unreadable equation: check_paper on its path (as the command runs it) lists all three problems in one
    error, in that order, and the command exits 2 (bad input), where fixing one would show the next."""
    from fullcar.cli import main

    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", PITCH)])
    text = path.read_text().replace("'a' = 'L1'", "'a' = 'L1'\n'q' = 'L9'")
    text = text.replace("[symbols]", "[extra]\nx = 1\n\n[symbols]", 1)
    path.write_text(text.replace("k_f z_f", "k_f^{ z_f", 1))
    with pytest.raises(InputError) as info:
        check_paper(path)
    problems = info.value.problems
    assert info.value.source == str(path) and len(problems) == 3, problems
    assert problems[0] == "unknown table [extra] (allowed: paper, symbols, equations, definitions)"
    assert problems[1] == "[symbols] q = 'L9': no such parameter, coordinate, input or road input in bookhalf"
    assert problems[2].startswith("equation (") and "unbalanced '{'" in problems[2]
    with pytest.raises(InputError) as loaded:
        load_transcription(path)  # the file's own entries alone, without the model
    assert loaded.value.problems == problems[:1]
    assert main(["check-paper", str(path)]) == 2
    assert "3 problem(s)" in capsys.readouterr().err


def test_bad_equation_numbers_and_an_overlong_equation_are_all_one_error(tmp_path, capsys):
    """A number that is not a positive integer, a repeated number and an equation over the length
    limit are each a problem of the file, listed together, and the command exits 2 (bad input)."""
    from fullcar.cli import main
    from fullcar.derive.latex_reader import MAX_EQUATION_CHARS

    long = "k_f z_f" + " + k_f z_f" * (MAX_EQUATION_CHARS // 10) + r" = 0 \quad (4)"
    path = _transcription(tmp_path, [("z_f", FRONT), ("z_r", REAR), ("z_b", HEAVE), ("\\theta", long)])
    text = path.read_text().replace("number = 1\n", 'number = "one"\n').replace("number = 3\n", "number = 2\n")
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_transcription(path)
    assert info.value.source == str(path)
    assert info.value.problems == [
        "equations[0].number: must be a positive integer (the printed equation number), got 'one'",
        "equations[2].number: equation (2) is already equations[1]",
        f"equations[3].latex: {len(long)} characters, more than the {MAX_EQUATION_CHARS} allowed"]
    assert main(["check-paper", str(path)]) == 2
    assert "equations[0].number" in capsys.readouterr().err


def test_a_zero_denominator_and_unbounded_powers_are_named_by_file_and_equation(tmp_path):
    """Each equation's problem is collected: a division by zero (once read as zoo·z_f), an exponent
    beyond the limit, a power of a sum too large to expand and a term not linear in the states are
    one error naming the file."""
    from fullcar.derive.latex_reader import MAX_EXPONENT

    front = FRONT.replace("+ k_{tf} z_f", r"+ \frac{k_{tf}}{0} z_f")
    rear = REAR.replace("k_r(z_r", f"k_r^{{{MAX_EXPONENT + 1}}}(z_r")
    heave = HEAVE.replace("(k_f + k_r) z_b", "((k_f + k_r + a)^{8})^{8} z_b")
    pitch = PITCH.replace("a k_f z_f", "a k_f z_f^{2}")
    path = _transcription(tmp_path, [("z_f", front), ("z_r", rear), ("z_b", heave), ("\\theta", pitch)])
    with pytest.raises(InputError) as info:
        check_paper(load_transcription(path))
    assert info.value.source == str(path)
    problems = info.value.problems
    assert len(problems) == 4, problems
    assert problems[0].startswith("equation (1): division by zero at column")
    assert problems[1].startswith(f"equation (2): the exponent {MAX_EXPONENT + 1} is not an integer from "
                                  f"-{MAX_EXPONENT} to {MAX_EXPONENT} at column")
    assert problems[2].startswith("equation (3): the equation would expand to more than 10000 terms")
    assert problems[3].startswith("equation (4): terms that are not linear in the states and inputs")
