"""A model regenerated while Python runs is the model used next: the runtime keys its
import of a user's module by the file's content, from the API and the CLI.

Reference: the spec itself. Doubling the spring (``stiffness = "2*k_s"``)
doubles K[0, 0] and raises the body mode (by about √2 with a stiff tyre; more
than 20 % here); ``resolve`` by name, by the ``.py`` and by the spec all give
the new model.
"""

import json

import pytest

from fullcar.derive.spec import model_path
from fullcar.derive.writing import generate
from fullcar.models import load_module_file, resolve
from fullcar.parameters import default_parameters
from fullcar.vehicle import Vehicle


def _spec(tmp_path, stiffness, name):
    text = model_path("quarter2").read_text().replace('name = "quarter2"', f'name = "{name}"')
    text = text.replace('stiffness = "k_s"', f'stiffness = "{stiffness}"')
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def _lowest_hz(module):
    return min(mode.frequency_hz for mode in Vehicle(module, default_parameters("quarter2").to_dict()).modes())


@pytest.mark.slow
def test_regenerating_in_place_reloads_the_module_by_content(tmp_path):
    out = tmp_path / "out"
    generate([str(_spec(tmp_path, "k_s", "reload_api"))], out)
    first = load_module_file(out / "reload_api.py")
    before = _lowest_hz(first)
    generate([str(_spec(tmp_path, "2*k_s", "reload_api"))], out)
    second = load_module_file(out / "reload_api.py")
    assert second is not first and resolve("reload_api") is second
    assert second.second_order(default_parameters("quarter2")).K[0, 0] == 2 * default_parameters("quarter2")["k_s"]
    assert _lowest_hz(second) > before * 1.2
    assert load_module_file(out / "reload_api.py") is second  # unchanged file: the same module, not imported again


@pytest.mark.slow
def test_a_spec_edited_between_resolves_gives_the_new_model(tmp_path):
    first = resolve(str(_spec(tmp_path, "k_s", "reload_spec")))
    assert resolve(str(tmp_path / "reload_spec.toml")) is first  # same content: not regenerated
    second = resolve(str(_spec(tmp_path, "2*k_s", "reload_spec")))
    assert second is not first and resolve("reload_spec") is second
    assert _lowest_hz(second) > _lowest_hz(first) * 1.2


@pytest.mark.slow
def test_the_cli_sees_the_regenerated_model(tmp_path, cli):
    spec = _spec(tmp_path, "k_s", "reload_cli")
    values = default_parameters("quarter2")
    rows = [f'[values.{p.name}]\nvalue = {p.value!r}\nunit = "{p.unit}"\nsource = "test"\n' for p in values.entries()]
    params = tmp_path / "params.toml"
    params.write_text('[set]\nmodel = "reload_cli"\n\n' + "\n".join(rows))
    before = cli("modes", str(spec), "--params", str(params), "--json")
    assert before.returncode == 0, before.stderr
    _spec(tmp_path, "2*k_s", "reload_cli")
    after = cli("modes", str(spec), "--params", str(params), "--json")
    assert after.returncode == 0, after.stderr
    lowest = [min(m["frequency_hz"] for m in json.loads(r.stdout)["modes"]) for r in (before, after)]
    assert lowest[1] > 1.2 * lowest[0]
