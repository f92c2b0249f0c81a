"""Deeply nested TOML and JSON get one clear InputError from every reader, never a RecursionError.

Two depths: 40 levels (parses, but past fullcar.files.MAX_NESTING = 32) and 3000 levels (about 6 kB,
past the parser's own recursion limit).
"""

from __future__ import annotations

import json

import pytest

from fullcar.derive.paper_check import load_transcription
from fullcar.derive.spec import load_spec
from fullcar.design import Scheme, design, load_controller, load_scheme
from fullcar.errors import InputError
from fullcar.files import MAX_NESTING
from fullcar.parameters import load_parameter_set
from fullcar.sweep import load_spec as load_sweep_spec
from fullcar.vehicle import Vehicle

DEPTHS = [MAX_NESTING + 8, 3000]


def _toml(depth: int) -> str:
    return "deep = " + "[" * depth + "1" + "]" * depth + "\n"


TOML_READERS = {
    "parameter set": load_parameter_set,
    "control scheme": load_scheme,
    "sweep spec": load_sweep_spec,
    "model spec": load_spec,
    "transcription": load_transcription,
}


@pytest.mark.parametrize("depth", DEPTHS)
@pytest.mark.parametrize("reader", sorted(TOML_READERS))
def test_every_toml_reader_refuses_deep_nesting_with_one_error(tmp_path, reader, depth):
    path = tmp_path / "deep.toml"
    path.write_text(_toml(depth), encoding="utf-8")
    with pytest.raises(InputError, match=f"nested more than {MAX_NESTING} tables or arrays deep"):
        TOML_READERS[reader](path)


@pytest.mark.parametrize("depth", DEPTHS)
def test_the_controller_reader_refuses_deep_nesting_with_one_error(tmp_path, depth):
    car = Vehicle("quarter2")
    path = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0)).save(tmp_path / "gain.json")
    data = json.loads(path.read_text())
    text = json.dumps(data)[:-1] + ', "extra": ' + "[" * depth + "]" * depth + "}"
    path.write_text(text)
    with pytest.raises(InputError, match=f"nested more than {MAX_NESTING} objects or arrays deep"):
        load_controller(path)


def test_shallow_files_still_read():
    """The limit is far above what the formats need: every shipped scheme reads."""
    assert load_scheme("comfort").name == "comfort"
