"""Data never runs code: no data file can make fullcar import a Python file, and no command imports one
that ``fullcar generate`` did not write as it stands.

Two planted modules write a canary file when imported: one bare, one behind a
copy of a real generated module's header (so that only the module hash can
tell). The standard library's ``this.py`` prints the Zen of Python when
imported. Every data-file field that names a model is pointed at each of
them, through the Python API and the command line; the answer is one clear
InputError (exit 2), no canary and no Zen.
"""

from __future__ import annotations

import json
import sysconfig
from pathlib import Path

import pytest

from fullcar.cli import main
from fullcar.design import Scheme, design, load_controller
from fullcar.errors import InputError
from fullcar.generated import quarter2
from fullcar.parameters import load_parameter_set
from fullcar.sweep import parse_spec
from fullcar.vehicle import Vehicle

ZEN = "Beautiful is better than ugly"


@pytest.fixture
def planted(tmp_path):
    """(paths of the three modules, the canary's path)."""
    canary = tmp_path / "canary"
    code = f"from pathlib import Path\nPath({str(canary)!r}).write_text('ran')\n"
    bare = tmp_path / "bare.py"
    bare.write_text(code)
    # The generated header and the whole generated module, with the canary added below its imports.
    text = Path(quarter2.__file__).read_text(encoding="utf-8").replace("MODEL = 'quarter2'", "MODEL = 'disguised'")
    disguised = tmp_path / "disguised.py"
    disguised.write_text(text.replace("import numpy as np\n", "import numpy as np\n" + code, 1))
    zen = Path(sysconfig.get_paths()["stdlib"]) / "this.py"
    return {"bare": bare, "disguised": disguised, "zen": zen}, canary


def _nothing_ran(canary: Path, capsys) -> None:
    out, err = capsys.readouterr()
    assert not canary.exists()
    assert ZEN not in out + err


def _parameter_file(tmp_path, model: Path) -> Path:
    path = tmp_path / "set.toml"
    rows = "\n".join(f'[values.{n}]\nvalue = {v}\nunit = "{quarter2.UNITS.get(n, "")}"\nsource = "rig"'
                     for n, v in Vehicle("quarter2").params.items())
    path.write_text(f'[set]\nmodel = "{model}"\nname = "planted"\n{rows}\n', encoding="utf-8")
    return path


def _controller_file(tmp_path, model: Path) -> Path:
    car = Vehicle("quarter2")
    path = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0)).save(tmp_path / "gain.json")
    data = json.loads(path.read_text())
    data["model"] = str(model)
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("which", ["bare", "disguised", "zen"])
def test_a_parameter_sets_model_never_imports_a_python_file(tmp_path, planted, capsys, which):
    modules, canary = planted
    with pytest.raises(InputError, match=r"\[set\] model: .* is a Python file"):
        load_parameter_set(_parameter_file(tmp_path, modules[which]))
    _nothing_ran(canary, capsys)


@pytest.mark.parametrize("which", ["bare", "disguised", "zen"])
def test_a_controller_files_model_never_imports_a_python_file(tmp_path, planted, capsys, which):
    modules, canary = planted
    path = _controller_file(tmp_path, modules[which])
    with pytest.raises(InputError, match=r'"model": .* is a Python file'):
        load_controller(path)
    _nothing_ran(canary, capsys)


@pytest.mark.parametrize("key", ["model", "design_model"])
@pytest.mark.parametrize("which", ["bare", "disguised", "zen"])
def test_a_sweep_specs_models_never_import_a_python_file(planted, capsys, key, which):
    modules, canary = planted
    data = {"model": "full8", "metrics": ["y8_ddot"], "schemes": ["comfort"], key: str(modules[which])}
    with pytest.raises(InputError) as info:
        parse_spec(data)
    assert any(p.startswith(f"{key}: ") and "is a Python file" in p for p in info.value.problems)
    _nothing_ran(canary, capsys)


@pytest.mark.parametrize("which, reason", [("bare", "lack the generated-module header"),
                                           ("disguised", "was edited after generation"),
                                           ("zen", "lack the generated-module header")])
def test_a_python_file_named_on_the_command_line_runs_only_as_generated(tmp_path, planted, capsys, which, reason):
    modules, canary = planted
    assert main(["export", str(modules[which]), "--format", "json", "-o", str(tmp_path / "out.json")]) == 2
    out, err = capsys.readouterr()
    assert reason in err and len(err.strip().splitlines()) == 1
    assert not canary.exists() and ZEN not in out + err
    with pytest.raises(InputError, match=reason):
        Vehicle(modules[which])
    _nothing_ran(canary, capsys)


@pytest.mark.slow
@pytest.mark.parametrize("which", ["bare", "disguised", "zen"])
def test_simulate_with_a_planted_controller_file_runs_nothing(tmp_path, planted, capsys, which):
    modules, canary = planted
    gain = _controller_file(tmp_path, modules[which])
    argv = ["simulate", "quarter2", "--road", "C", "--speed", "20", "--duration", "1", "--gain", str(gain),
            "-o", str(tmp_path / "ride")]
    assert main(argv) == 2
    assert "is a Python file" in capsys.readouterr().err
    assert not canary.exists()


def test_a_module_generate_wrote_still_loads_by_path(tmp_path):
    """The boundary keeps the user's own job: a generated module named in Python or on the command line."""
    from fullcar.derive.codegen import render_model
    from fullcar.derive.spec import load_spec, model_path

    spec = tmp_path / "mine.toml"
    spec.write_text(model_path("quarter2").read_text().replace('name = "quarter2"', 'name = "mine"'))
    module = spec.with_suffix(".py")
    module.write_text(render_model(load_spec(spec)))
    assert Vehicle(module).model == "mine"
    assert main(["export", str(module), "--format", "json", "-o", str(tmp_path / "out.json")]) == 0
