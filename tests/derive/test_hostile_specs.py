"""Hostile and malformed specs: each gives a named error or a working module, never more.

For every case of the corpus (over 100, covering each defect of issue 9):

* a :class:`~fullcar.errors.FullcarError` naming the problem, or a module
  that imports and evaluates;
* no module that fails to import is ever written, and nothing is written
  outside the target folder;
* no code from the spec runs: every injection tries to create a canary file,
  which must never appear;
* each case finishes within 10 s (the issue's bound on hangs and blow-ups).

Rejected cases run through ``writing.generate`` in-process (they fail before
anything is derived); the accepted ones are generated together, verified in
one subprocess, then imported here.
"""

import json
import time
from pathlib import Path

import pytest

from fullcar.derive import writing
from fullcar.derive.spec import model_path
from fullcar.errors import ExecutionError, FullcarError, InputError
from fullcar.models import resolve

QUARTER = model_path("quarter2").read_text()
PITCH = model_path("pitch2").read_text()
CANARY = "CANARY_FILE"


def _edit(base: str, *pairs: str) -> str:
    text = base
    for old, new in zip(pairs[::2], pairs[1::2]):
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def _q(*pairs):
    return _edit(QUARTER, *pairs)


def _p(*pairs):
    return _edit(PITCH, *pairs)


def _touch(path: str) -> str:
    return f"__import__('pathlib').Path(r'{path}').touch()"


def _toml(text: str) -> str:
    """``text`` as a TOML basic string (JSON's escapes are TOML's), so that it reaches the spec verbatim."""
    return json.dumps(text, ensure_ascii=False)


def _title(text: str) -> str:
    return _q('title = "Quarter car (2 DOF)"', f"title = {_toml(text)}")


def _description(text: str) -> str:
    return _q('description = "tyre damping"', f"description = {_toml(text)}")


MODEL_DESCRIPTION = next(line for line in QUARTER.splitlines() if line.startswith('description = "One corner'))


def _parameter_name(name: str) -> str:
    return _q('name = "m_u"', f"name = {_toml(name)}", 'mass = "m_u"', f"mass = {_toml(name)}")


def _mass(expr: str) -> str:
    return _q('mass = "m_u"', f"mass = {_toml(expr)}")


def _offset(expr: str) -> str:
    return _p('x = "a"', f"x = {_toml(expr)}")


INJECTIONS = {
    "title triple quote + import": '"""\nimport os; os.system("touch CANARY_FILE")\n"""',
    "title triple quote + pathlib": f'"""\n{_touch(CANARY)}\n"""',
    "title single triple quote": "'''\n" + _touch(CANARY) + "\n",
    "title trailing backslash": "end \\",
    "title backslash-n": "a\\nb",
    "title jinja syntax": "{{ 7*7 }} {% raw %}",
    "title carriage return": "a\rb",
    "title nul": "a\u0000b",
    "title unicode line separator": "a\u2028b",
    "title emoji": "car \U0001F697",
}
DESCRIPTIONS = {
    "description backslash": "a \\ b \\x41",
    "description triple quotes": f'"""; {_touch(CANARY)}; """',
    "description single quote": f"'); {_touch(CANARY)} #",
    "description newline code": f"x\n{_touch(CANARY)}\n",
    "description unicode escape text": "\\N{BULLET} \\u2022",
}

ACCEPTED = {name: _title(text) for name, text in INJECTIONS.items()}
ACCEPTED |= {name: _description(text) for name, text in DESCRIPTIONS.items()}
ACCEPTED |= {
    "series stiffness of positive parameters": _q('stiffness = "k_s"', 'stiffness = "k_s*k_t/(k_s + k_t)"'),
    "model description with code": _q(MODEL_DESCRIPTION, "description = " + _toml('"""; import os; ')),
    "offset polynomial": _offset("a + 0.1"),
}

KEYWORDS = ["class", "lambda", "None", "True", "def", "import", "match", "case", "type", "await"]
TEMPLATE_NAMES = ["np", "rows", "t", "params", "math", "operator", "len", "float", "min", "print", "MODEL",
                  "UNITS", "PARAMETERS", "StateSpace", "exec", "eval", "open", "__import__"]
NOT_ASCII = ["m\u00fc", "\u03b1", "\uff4d", "m\u0301", "\u0645", "x\u0663", "m\u200b"]
NOT_IDENTIFIERS = ["", " m", "m ", "1m", "_x0", "m-u", "m.u", "m;u", "a" * 65, "m\nu", "m'u"]
COLLISIONS = {
    "parameter named like a rate": _parameter_name("z_s_dot"),
    "parameter named like an acceleration": _parameter_name("z_u_ddot"),
    "parameter named like a tyre load": _parameter_name("tyre_load"),
    "parameter named like a travel": _parameter_name("suspension_travel"),
    "parameter named like a force output": _parameter_name("u_force"),
    "parameter named like a road rate": _parameter_name("z_0_dot"),
    "coordinate named like a rate": _q('name = "z_u"', 'name = "z_s_dot"', 'heave = "z_u"', 'heave = "z_s_dot"'),
    "input named like a tyre deflection": _q('name = "u"\n', 'name = "tyre_deflection"\n',
                                             'force = "u"', 'force = "tyre_deflection"'),
}
NUMBERS = [
    "1e999999999*m_s", "1e31*m_s", "1e-31*m_s", "1" * 351 + "*m_s", "0." + "1" * 40 + "*m_s", "1e+0999*m_s",
    "\u09e9*m_s", "\u0663*m_s", "\uff13*m_s", "m_s\u00b2", "\u00bd*m_s", "1_000*m_s", "0x10*m_s", "1.2.3*m_s",
    "1e*m_s", ".e5*m_s", "m_s*1e", "inf*m_s", "nan*m_s",
]
EXPANSIONS = [
    "(((m_s+m_u)**8+m_s)**8+m_s)**8", "(m_s+m_u)**8**8", "m_s**9", "m_s**-9", "m_s**0.5", "m_s**(1/2)",
    "m_s**m_u", "((m_s+m_u)**8)**8", "(m_s+m_u+m_s+m_u+m_s)**8*(m_s+m_u)**8",
]
CODE = [
    "__import__('os')", "m_s.__class__", "lambda: 0", "m_s if 1 else 0", "m_s; import os", "exec('1')",
    "m_s[0]", "m_s@m_u", "m_s%2", "m_s//2", "`m_s`", "m_s,m_u", "abs(m_s)", "sqrt(m_s)", "m_s()", "{m_s}",
    "m_s\\", "m_s # comment", "'m_s'", "m_s**", "(m_s", "m_s)", "", "   ", "-m_s", "0*m_s", "m_s-m_u",
    "m_s/(m_s-m_u)", "m_s/0",
]
STRUCTURE = {
    "not TOML": "[model\nname=",
    "TOML of the wrong shape": "parameters = 3\nbodies = 'x'",
    "empty": "",
    "unknown top-level key": _q("[model]", "evil = 1\n[model]"),
    "no model table": _q('[model]\nname = "quarter2"', "[other]\nname = 'x'"),
    "model name is a path": _q('name = "quarter2"', 'name = "../evil"'),
    "model name is a keyword": _q('name = "quarter2"', 'name = "class"'),
    "model name __init__": _q('name = "quarter2"', 'name = "__init__"'),
    "model name not ASCII": _q('name = "quarter2"', 'name = "qu\u00e4rter"'),
    "model name empty": _q('name = "quarter2"', 'name = ""'),
    "negative stiffness": _q('stiffness = "k_s"', 'stiffness = "-k_s"'),
    "damping divided by a damping": _q('damping = "c_s"', 'damping = "c_s/c_t"'),
    "stiffness difference in a denominator": _q('stiffness = "k_s"', 'stiffness = "k_s/(k_s - k_t)"'),
    "unknown range": _q('kind = "stiffness"\nrange = "positive"', 'kind = "stiffness"\nrange = "huge"'),
    "mass range non-negative": _q('kind = "mass"', 'kind = "mass"\nrange = "non-negative"'),
    "same body at both ends": _q('lower = "wheel"', 'lower = "body"'),
    "road as the upper end": _q('upper = "wheel"\nlower = "road.z_0"', 'upper = "road.z_0"\nlower = "wheel"'),
    "floating body": _q('stiffness = "k_t"\n', ""),
    "too many parameters": QUARTER + "".join(f'\n[[parameters]]\nname = "p{i}"\nkind = "mass"\n' for i in range(201)),
    "huge file": QUARTER + "#" * 300_000,
    "binary": "\x00\x01\x02\xff",
    "offset singular at the sample": _offset("a*b/(a - b)"),
    "offset divided by a length": _offset("a/b"),
    "offset with a mass": _offset("m"),
}


def _corpus():
    cases = {}
    cases |= {f"parameter named {n!r}": _parameter_name(n) for n in KEYWORDS + TEMPLATE_NAMES + NOT_ASCII}
    cases |= {f"parameter named {n!r}": _parameter_name(n) for n in NOT_IDENTIFIERS}
    cases |= {f"coordinate named {n!r}": _q('name = "z_u"', f'name = "{n}"', 'heave = "z_u"', f'heave = "{n}"')
              for n in ("np", "lambda", "rows", "\u0431")}
    cases |= {f"body named {n!r}": _q('name = "wheel"', f'name = "{n}"') for n in ("def", "t")}
    cases |= COLLISIONS
    cases |= {f"mass {e!r}": _mass(e) for e in NUMBERS + EXPANSIONS + CODE}
    cases |= STRUCTURE
    return cases


REJECTED = _corpus()


def test_the_corpus_is_large_enough():
    assert len(REJECTED) + len(ACCEPTED) >= 100


def _files(root: Path) -> set[Path]:
    return {p for p in root.rglob("*") if p.is_file()}


@pytest.mark.parametrize("name", sorted(REJECTED))
def test_hostile_spec_is_refused_with_a_named_error_and_writes_nothing(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "spec.toml"
    spec.write_bytes(REJECTED[name].encode("utf-8", "surrogatepass"))
    out = tmp_path / "out"
    before = _files(tmp_path)
    start = time.perf_counter()
    with pytest.raises(FullcarError) as info:
        writing.generate([str(spec)], out)
    assert time.perf_counter() - start < 10.0  # the bound on hangs, not a speed test
    assert str(info.value).strip()
    assert _files(tmp_path) == before and not out.exists()
    assert not (tmp_path / CANARY).exists()


def test_accepted_hostile_specs_give_modules_that_import_and_run_no_spec_code(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the injections write the canary relative to here
    specs = []
    for i, (name, text) in enumerate(sorted(ACCEPTED.items())):
        base = "quarter2" if 'name = "quarter2"' in text else "pitch2"
        path = tmp_path / "specs" / f"hostile{i}.toml"
        path.parent.mkdir(exist_ok=True)
        path.write_text(text.replace(f'name = "{base}"', f'name = "hostile{i}"', 1))
        specs.append(path)
    out = tmp_path / "out"
    start = time.perf_counter()
    writing.generate([str(p) for p in specs], out)
    assert (time.perf_counter() - start) / len(specs) < 10.0
    assert not (tmp_path / CANARY).exists() and not Path(CANARY).exists()
    assert {p.parent for p in _files(tmp_path) - set(specs)} == {out}
    for i, (name, text) in enumerate(sorted(ACCEPTED.items())):
        module = resolve(out / f"hostile{i}.py")
        params = dict.fromkeys(module.PARAMETERS, 1.0)
        assert module.state_space(params).A.shape[0] == 2 * len(module.COORDINATES), name
    assert not (tmp_path / CANARY).exists()
    doc = resolve(out / f"hostile{sorted(ACCEPTED).index('title triple quote + import')}.py").__doc__
    assert doc.startswith('"""\nimport os; os.system("touch CANARY_FILE")\n"""')


def test_a_module_that_fails_on_import_is_never_written(tmp_path, monkeypatch):
    """The subprocess check catches what compile() cannot: here, a module that raises on import."""
    spec = tmp_path / "mine.toml"
    spec.write_text(QUARTER.replace('name = "quarter2"', 'name = "mine"', 1))
    real = writing.render_model
    monkeypatch.setattr(writing, "render_model", lambda *a, **k: real(*a, **k) + "\nraise RuntimeError('boom')\n")
    with pytest.raises(ExecutionError, match="failed when imported and evaluated.*boom.*nothing written"):
        writing.generate([str(spec)], tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_user_spec_never_replaces_a_shipped_module(tmp_path):
    spec = tmp_path / "full8.toml"
    spec.write_text(QUARTER.replace('name = "quarter2"', 'name = "full8"', 1))
    shipped = (writing.GENERATED_DIR / "full8.py").read_text()
    with pytest.raises(InputError, match=r"a user spec \(the name of a shipped model\) .* give --out DIR"):
        writing.generate([str(spec)])
    assert (writing.GENERATED_DIR / "full8.py").read_text() == shipped


def test_out_keeps_the_users_own_files(tmp_path):
    """fullcar owns only what its manifest lists: a user's __init__.py is refused, other .py files ignored."""
    spec = tmp_path / "mine.toml"
    spec.write_text(QUARTER.replace('name = "quarter2"', 'name = "mine"', 1))
    out = tmp_path / "pkg"
    out.mkdir()
    (out / "__init__.py").write_text("# mine\n")
    (out / "helpers.py").write_text("X = 1\n")
    with pytest.raises(ExecutionError, match="not written by fullcar, so not replaced: .*__init__.py"):
        writing.generate([str(spec)], out)
    assert (out / "__init__.py").read_text() == "# mine\n" and not (out / "mine.py").exists()
    (out / "__init__.py").unlink()
    writing.generate([str(spec)], out)
    index = (out / "__init__.py").read_text()
    assert "'mine'" in index or '"mine"' in index
    assert "helpers" not in index and (out / "helpers.py").read_text() == "X = 1\n"
    assert writing.check([str(spec)], out) == []
    (out / "mine.py").unlink()
    assert any("mine.py: missing" in r for r in writing.check([str(spec)], out))


def test_derivation_over_its_time_budget_is_a_named_error(tmp_path, monkeypatch):
    """The budget (SIGALRM) interrupts a derivation that runs too long; nothing is written."""
    spec = tmp_path / "slow.toml"
    spec.write_text(PITCH.replace('name = "pitch2"', 'name = "slow"', 1))
    monkeypatch.setattr(writing, "RENDER_SECONDS", 1e-3)
    with pytest.raises(ExecutionError, match=r"slow: took longer than the 0.001 s budget"):
        writing.generate([str(spec)], tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_out_that_is_a_file_is_a_named_error(tmp_path):
    spec = tmp_path / "mine.toml"
    spec.write_text(QUARTER.replace('name = "quarter2"', 'name = "mine"', 1))
    (tmp_path / "taken").write_text("mine\n")
    with pytest.raises(InputError, match="exists and is not a folder"):
        writing.generate([str(spec)], tmp_path / "taken")
    assert (tmp_path / "taken").read_text() == "mine\n"
