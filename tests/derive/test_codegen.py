"""Generated code is deterministic, checked for staleness, and regenerates in a running session."""

import importlib
import re
import sys

import numpy as np
import pytest
import sympy as sp

from fullcar.derive import codegen, writing
from fullcar.derive.spec import load_spec, model_names, model_path


@pytest.fixture
def session_derivations(monkeypatch, derivations):
    """Code generation takes a shipped spec's derivation from this session's instead of deriving it
    again: derive is a function of the spec's text alone, and the sha256 says the text is the same.
    Rendering, templates and the comparison with the files stay real."""
    real = codegen.derive

    def derive(spec):
        if spec.name in model_names() and derivations[spec.name].spec.sha256 == spec.sha256:
            return derivations[spec.name]
        return real(spec)

    monkeypatch.setattr(codegen, "derive", derive)


def test_generated_package_is_up_to_date(session_derivations):
    """The same check as `fullcar generate --check`, in-process."""
    diffs = writing.check()
    assert diffs == [], "generated/ is stale; run `fullcar generate`:\n" + "".join(diffs)[:4000]


@pytest.mark.slow
def test_check_command_exits_zero_on_main(cli, session_derivations):
    result = cli("generate", "--check")
    assert result.returncode == 0, result.stdout + result.stderr


def test_rendering_is_deterministic_and_carries_no_timestamp():
    spec = load_spec(model_path("half5"))
    first, second = codegen.render_model(spec), codegen.render_model(spec)
    assert first == second
    header = "\n".join(first.splitlines()[:4])
    assert spec.sha256 in header and f"SymPy {sp.__version__}" in header and "fullcar generate half5" in header
    assert not re.search(r"\d{4}-\d{2}-\d{2}|\d{2}:\d{2}:\d{2}", first)


@pytest.mark.slow
def test_check_fails_with_a_readable_diff_after_a_spec_edit(tmp_path, cli):
    spec_file = tmp_path / "quarter2.toml"
    spec_file.write_text(model_path("quarter2").read_text())
    out = tmp_path / "gen"
    writing.generate([str(spec_file)], out)
    assert writing.check([str(spec_file)], out) == []
    spec_file.write_text(spec_file.read_text().replace('description = "tyre damping"', 'description = "tyre damper"'))
    diffs = writing.check([str(spec_file)], out)
    text = "".join(diffs)
    assert "quarter2.py (checked in)" in text and "quarter2.py (from the spec now)" in text
    assert "-    'c_t': 'tyre damping'," in text and "+    'c_t': 'tyre damper'," in text
    result = cli("generate", "--check", "--out", str(out), str(spec_file))
    assert result.returncode == 1 and "stale" in result.stderr and "+++" in result.stdout


def test_regenerate_after_a_geometry_change_and_reimport_in_the_same_session(tmp_path, monkeypatch):
    spec_file = tmp_path / "pitch2.toml"
    original = model_path("pitch2").read_text()
    spec_file.write_text(original)
    package = tmp_path / "mymodels"
    writing.generate([str(spec_file)], package)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("mymodels.pitch2")
    params = {"m": 1500.0, "I_p": 2500.0, "k_f": 3e4, "k_r": 3e4, "c_f": 2e3, "c_r": 2e3, "a": 1.2, "b": 1.6}
    before = module.state_space(params).A.copy()
    # Move the rear element 0.4 m further back: a geometry change in the spec.
    spec_file.write_text(original.replace('x = "-b"', 'x = "-b - 0.4"'))
    writing.generate([str(spec_file)], package)
    module = importlib.reload(module)
    after = module.state_space(params).A
    assert not np.allclose(before, after)
    k_pitch = params["k_f"] * 1.2**2 + params["k_r"] * 2.0**2  # rear arm now b + 0.4 = 2.0 m
    assert after[3, 1] == pytest.approx(-k_pitch / params["I_p"], rel=1e-12)
    sys.modules.pop("mymodels.pitch2", None)
    sys.modules.pop("mymodels", None)


def test_check_under_another_sympy_compares_numerically(tmp_path, monkeypatch):
    """Under another SymPy version --check compares names, metadata and the matrices at
    random parameters instead of bytes: an unchanged spec passes, a changed stiffness does not."""
    spec_file = tmp_path / "mine.toml"
    original = model_path("quarter2").read_text().replace('name = "quarter2"', 'name = "mine"', 1)
    spec_file.write_text(original)
    out = tmp_path / "gen"
    writing.generate([str(spec_file)], out)
    real = sp.__version__
    monkeypatch.setattr(sp, "__version__", "0.0.test")
    assert writing.check([str(spec_file)], out) == []
    assert "compared numerically" in writing.numeric_check_note(out)
    spec_file.write_text(original.replace('stiffness = "k_s"', 'stiffness = "2*k_s"'))
    reports = writing.check([str(spec_file)], out)
    assert len(reports) == 1 and f"made with SymPy {real}, this is SymPy 0.0.test" in reports[0]
    assert "differs" in reports[0]
    spec_file.write_text(original.replace('description = "tyre damping"', 'description = "tyre damper"'))
    assert "DESCRIPTIONS differs" in writing.check([str(spec_file)], out)[0]


def test_check_reports_a_module_of_another_generation_even_when_its_numbers_agree(tmp_path, monkeypatch):
    """A module made by another codegen is stale for --check (the runtime refuses it: its builders take other
    arguments), also under another SymPy version, where the check would otherwise compare numbers only."""
    spec_file = tmp_path / "mine.toml"
    spec_file.write_text(model_path("quarter2").read_text().replace('name = "quarter2"', 'name = "mine"', 1))
    out = tmp_path / "gen"
    writing.generate([str(spec_file)], out)
    module = out / "mine.py"
    text = module.read_text(encoding="utf-8")
    older = f"(codegen {int(codegen.GENERATOR_VERSION) - 1})"
    module.write_text(text.replace(f"(codegen {codegen.GENERATOR_VERSION})", older, 1), encoding="utf-8")
    monkeypatch.setattr(sp, "__version__", "0.0.test")
    reports = writing.check([str(spec_file)], out)
    assert len(reports) == 1 and f"made by codegen {int(codegen.GENERATOR_VERSION) - 1}" in reports[0]
    module.write_text(text, encoding="utf-8")
    assert writing.check([str(spec_file)], out) == []


def test_parameters_named_like_the_batch_builders_arguments_build_the_same_rows_batched(tmp_path):
    """A spec whose parameters are named W, k and c (the element kinematics' own names): the batched output rows
    equal the scalar ones set by set, to rounding (the batch builder's arguments once took those names and its writes went
    into the read-only parameter columns)."""
    from fullcar.models import load_module_file

    text = model_path("quarter2").read_text().replace('name = "quarter2"', 'name = "letters"', 1)
    for old, new in (('"m_s"', '"W"'), ('"k_s"', '"k"'), ('"c_s"', '"c"')):
        text = text.replace(old, new)
    spec_file = tmp_path / "letters.toml"
    spec_file.write_text(text)
    out = tmp_path / "gen"
    writing.generate([str(spec_file)], out)
    module = load_module_file(out / "letters.py")
    assert {"W", "k", "c"} <= set(module.PARAMETERS)
    rng = np.random.default_rng(7)
    base = {"W": 300.0, "m_u": 40.0, "k": 2e4, "c": 1500.0, "k_t": 2e5, "c_t": 100.0}
    sets = {n: v * rng.uniform(0.5, 2.0, 4) for n, v in base.items()}
    batch = module.output_matrices_batch(sets)
    for i in range(4):
        one = module.output_matrices({n: float(v[i]) for n, v in sets.items()})
        for x, y in zip(batch, one):  # the batch's arithmetic is ordered differently: equal to rounding
            np.testing.assert_allclose(x[i], y, rtol=1e-14, atol=1e-14 * np.abs(y).max())


def test_batch_schedule_makes_each_temporary_just_before_its_first_use_and_deletes_it_after_its_last():
    """The batch arithmetic's statements reordered: the same statements, each temporary made before the
    first write that reads it and deleted after the last; run, it writes what the plain order writes."""
    assignments = [("a", "a = x + 1.0", {"x"}), ("b", "b = a * 2.0", {"a"}), ("c", "c = x * 3.0", {"x"})]
    writes = [("w[0] = b", {"b"}), ("w[1] = c + a", {"c", "a"}), ("w[2] = x", {"x"})]
    lines = codegen._schedule(assignments, writes)
    assert lines == ["a = x + 1.0", "b = a * 2.0", "w[0] = b", "del b", "c = x * 3.0", "w[1] = c + a", "del a, c",
                     "w[2] = x"]
    plain, scheduled = {"x": 0.5, "w": [None] * 3}, {"x": 0.5, "w": [None] * 3}
    exec("\n".join([s for _, s, _ in assignments] + [s for s, _ in writes]), plain)
    exec("\n".join(lines), scheduled)
    assert scheduled["w"] == plain["w"] and not {"a", "b", "c"} & scheduled.keys()


def test_no_generated_call_passes_more_arguments_than_cpython_passes_on_its_stack():
    """More than PACK_ARGUMENTS arguments and CPython builds a list item by item for the call (its
    STACK_USE_GUIDELINE): the atoms are packed in calls of at most that many, in every generated module."""
    import ast

    for name in model_names():
        tree = ast.parse((codegen.GENERATED_DIR / f"{name}.py").read_text(encoding="utf-8"))
        widest = max(len(node.args) for node in ast.walk(tree) if isinstance(node, ast.Call))
        assert widest <= codegen.PACK_ARGUMENTS, (name, widest)
