"""Malformed and hostile specs are refused with errors that name file, entry and rule."""

from pathlib import Path

import pytest

from fullcar.derive.spec import load_spec, model_names, model_path, parse_spec
from fullcar.errors import InputError

QUARTER = model_path("quarter2").read_text()


def refuse(text: str) -> list[str]:
    with pytest.raises(InputError) as info:
        parse_spec(text, source="test.toml")
    assert str(info.value).startswith("test.toml:")
    return info.value.problems


def test_every_shipped_spec_is_valid():
    assert model_names() == ["full7", "full8", "half4", "half5", "pitch2", "quarter2"]
    for name in model_names():
        spec = load_spec(model_path(name))
        assert spec.name == name


def test_hostile_expression_is_refused_and_runs_nothing(tmp_path):
    target = tmp_path / "pwned"
    text = QUARTER.replace('mass = "m_s"', f"mass = \"__import__('os').system('touch {target}')\"")
    problems = refuse(text)
    assert any("bodies[0] (body).mass" in p and "not allowed" in p for p in problems)
    assert not target.exists()


def test_unknown_symbol_is_named():
    problems = refuse(QUARTER.replace('stiffness = "k_s"', 'stiffness = "k_x"'))
    assert any("elements[0] (suspension).stiffness" in p and "unknown symbol 'k_x'" in p for p in problems)


def test_missing_and_negative_masses():
    missing = refuse(QUARTER.replace('mass = "m_s"\n', "", 1))
    assert any("bodies[0]" in p and "missing required key 'mass'" in p for p in missing)
    negative = refuse(QUARTER.replace('mass = "m_s"', 'mass = "-m_s"'))
    assert any("must be positive" in p and "-m_s" in p for p in negative)
    zero = refuse(QUARTER.replace('mass = "m_u"', 'mass = "0*m_u"'))
    assert any("bodies[1] (wheel).mass" in p and "must be positive" in p for p in zero)


def test_duplicate_names_are_refused():
    text = QUARTER.replace('name = "m_u"', 'name = "m_s"', 1)
    problems = refuse(text)
    assert any("duplicate name 'm_s'" in p for p in problems)


def test_wrong_types_are_refused():
    problems = refuse(QUARTER.replace('heave = "z_s"', "heave = 3"))
    assert any("'heave' must be a string, got int" in p for p in problems)
    problems = refuse(QUARTER.replace('kind = "stiffness"\nrange = "positive"\ndescription = "tyre stiffness"', 'kind = "spring"\ndescription = "x"'))
    assert any("kind 'spring' is not one of" in p for p in problems)


def test_wrong_kind_of_parameter_in_a_slot():
    problems = refuse(QUARTER.replace('stiffness = "k_s"', 'stiffness = "m_s"'))
    assert any("m_s is a mass parameter; allowed here: stiffness" in p for p in problems)


def test_all_problems_are_collected_in_one_error():
    text = (QUARTER.replace('mass = "m_s"', 'mass = "-m_s"')
            .replace('stiffness = "k_s"', 'stiffness = "k_x"')
            .replace('heave = "z_u"', 'heave = "z_q"'))
    problems = refuse(text)
    assert len(problems) >= 3
    joined = "\n".join(problems)
    assert "-m_s" in joined and "k_x" in joined and "z_q" in joined


def test_structural_rules():
    unused = refuse(QUARTER.replace('[[coordinates]]', '[[parameters]]\nname = "spare"\nkind = "length"\n\n[[coordinates]]', 1))
    assert any("parameter spare: declared but never used" in p for p in unused)
    floating = QUARTER.replace('stiffness = "k_t"\n', "")  # the tyre only damps
    assert any("body wheel" in p and "float free" in p for p in refuse(floating))
    bad_ref = refuse(QUARTER.replace('lower = "road.z_0"', 'lower = "road.z_9"'))
    assert any("road input 'z_9' is not declared" in p for p in bad_ref)
    unknown_key = refuse(QUARTER.replace('[model]', '[model]\ncolour = "red"'))
    assert any("unknown key 'colour'" in p for p in unknown_key)
    not_toml = refuse("this is = = not toml")
    assert "not valid TOML" in not_toml[0]


def test_unreadable_file_is_a_spec_error(tmp_path: Path):
    with pytest.raises(InputError, match="cannot read"):
        load_spec(tmp_path / "absent.toml")


from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.integers(min_value=0, max_value=len(QUARTER) - 1), st.integers(min_value=1, max_value=20),
       st.text(alphabet='"=[]{}.,#\n abc_-0123456789', max_size=12))
def test_corrupted_specs_raise_only_spec_errors(start, length, insert):
    """Fuzz: splice junk into a valid spec; the result is valid or a InputError, never a crash."""
    text = QUARTER[:start] + insert + QUARTER[start + length:]
    try:
        parse_spec(text, source="fuzz.toml")
    except InputError:
        pass
