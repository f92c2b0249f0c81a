"""The controller file's schema (format 1): every tampered file is one InputError that says what is wrong.

A hostile-input pass found tracebacks (a broadcast error, ``tuple.index``,
``KeyError``, ``LinAlgError`` at a 1e300 gain) and silent accepts (a gain with
a closed-loop pole at +2.8e9 rad/s, renamed states, NaN or negative force
limits, a 1e300 s actuator lag, swapped inputs reported as "expected (4, 34)
... got (4, 34)"). Each case here edits one field of a file that
:meth:`Controller.save` wrote and asserts the one error, and what it names.
The reference for stability is NumPy's eigenvalues of the closed loop,
computed here independently of the loader.
"""

from __future__ import annotations

import copy
import json
import re

import numpy as np
import pytest

from fullcar.cli import main
from fullcar.design import Controller, design, load_controller, static_controller
from fullcar.design.controller import CONTROLLER_FORMAT, MAX_GAIN
from fullcar.errors import ArgumentTypeError, FullcarError, InputError
from fullcar.vehicle import Vehicle

SEVEN = Vehicle("full7", seat="lump")


@pytest.fixture(scope="module")
def document():
    """A preview design with an actuator lag: every block of the file is present (road states, actuator states)."""
    return design(SEVEN, "comfort", variant="preview").to_dict()


def load(tmp_path, document) -> Controller:
    path = tmp_path / "gain.json"
    path.write_text(json.dumps(document), encoding="utf-8")
    return load_controller(path)


def tampered(document, edit):
    copy_ = copy.deepcopy(document)
    edit(copy_)
    return copy_


def problems_of(tmp_path, document) -> list[str]:
    with pytest.raises(InputError) as info:
        load(tmp_path, document)
    return list(info.value.problems) or [str(info.value)]


def test_an_untouched_file_loads_with_its_gain_and_stable_poles(tmp_path, document):
    controller = load(tmp_path, document)
    assert np.array_equal(controller.gain, np.array(document["gain"]))
    parts = controller.close().loop_matrices(())
    reference = np.linalg.eigvals(parts.A - parts.B @ parts.K)
    assert np.sort_complex(controller.poles) == pytest.approx(np.sort_complex(reference), rel=1e-9)
    assert controller.poles.real.max() < 0


def test_the_file_states_its_format_version_and_kind(document):
    assert document["format"] == CONTROLLER_FORMAT == 1 and document["kind"] == "state-feedback"


@pytest.mark.parametrize("version, fragments", [
    (None, ("format 0 (unversioned", "reads format 1", "design it again")),
    (0, ("format 0", "reads format 1")),
    (2, ("format 2", "reads format 1", "newer fullcar")),
    ("1", ("format '1'", "reads format 1")),
    (True, ("format True", "reads format 1")),
])
def test_an_old_or_unknown_format_names_both_versions(tmp_path, document, version, fragments):
    def edit(d):
        if version is None:
            del d["format"]
        else:
            d["format"] = version
    message = problems_of(tmp_path, tampered(document, edit))[0]
    for fragment in fragments:
        assert fragment in message


def test_an_unknown_kind_is_refused_naming_the_kinds(tmp_path, document):
    message = problems_of(tmp_path, tampered(document, lambda d: d.update(kind="telepathic")))[0]
    assert "'state-feedback'" in message and "'telepathic'" in message


def _swap_inputs(d):
    d["inputs"][0], d["inputs"][1] = d["inputs"][1], d["inputs"][0]


def _rename_state(d):
    d["states"][0] = "height"


def _drop_road_columns(d):
    d["gain"] = [row[:20] for row in d["gain"]]


def _unknown_leader(d):
    d["road_model"]["leaders"] = ["y01", "nowhere"]


@pytest.mark.parametrize("edit, fragments", [
    (_swap_inputs, ("inputs: the same names as full7's in another order", "position 0 holds 'u2'")),
    (_rename_state, ("states: 'height' is not one of full7's", "missing: 'y1'")),
    (_drop_road_columns, ("gain: expected shape (4, 34), got (4, 20)",)),
    (_unknown_leader, ("road_model.leaders: 'nowhere' not among the model's road inputs",)),
    (lambda d: d["road_model"].pop("A"), ("road_model.A: missing",)),
    (lambda d: d.pop("actuator"), ("actuator: missing",)),
    (lambda d: d.update(gain="big"), ("gain: expected an array, got str",)),
    (lambda d: d["gain"][0].__setitem__(3, "x"), ("gain: expected a rectangular array of numbers",)),
    (lambda d: d["gain"][0].pop(), ("gain: expected a rectangular array of numbers",)),
    (lambda d: d["actuator"].update(force_limit_N=-3000.0), ("actuator.force_limit = -3000.0 N: must be 0 or in",)),
    (lambda d: d["actuator"].update(time_constant_s=1e300), ("actuator.time_constant = 1e+300 s",)),
    (lambda d: d["actuator"].update(time_constant_s="fast"), ("actuator.time_constant_s: expected a number",)),
    (lambda d: d["road_offset"]["X_r"][0].__setitem__(0, 0.5), ("road_offset.X_r: differs from full7's static",)),
    (lambda d: d["road_offset"].update(rows=d["road_offset"]["rows"][::-1]),
     ("road_offset.rows: the same names as full7's in another order",)),
    (lambda d: d["road_model"].update(variant="psychic"), ("road_model.variant: must be one of",)),
    (lambda d: d["road_model"].update(D=[[0.0, 0.0]] * 4), ("road_model.D: its rows of the leading road inputs are "
                                                            "singular",)),
    (lambda d: d.update(surprise=1), ("file: unknown key(s) 'surprise'",)),
    (lambda d: d.update(model=["full7"]), ("model: expected a string, got list",)),
    (lambda d: d["parameters"].update(m1=-1.0), ("model 'full7':", "m1")),
])
def test_a_tampered_field_is_one_error_naming_what_differs(tmp_path, document, edit, fragments):
    problems = problems_of(tmp_path, tampered(document, edit))
    text = "\n".join(problems)
    for fragment in fragments:
        assert fragment in text, text


def test_every_problem_of_a_file_is_listed_at_once(tmp_path, document):
    def edit(d):
        _swap_inputs(d)
        d["actuator"]["force_limit_N"] = float("nan")
        d["road_model"]["variant"] = "psychic"
    text = json.dumps(tampered(document, lambda d: None)).replace('"force_limit_N": 3000.0', '"force_limit_N": NaN')
    nan_file = json.loads(text)  # Python's json reads NaN; the loader refuses it as a non-finite number
    with pytest.raises(FullcarError):
        load(tmp_path, nan_file)
    broken = tampered(document, edit)
    broken["actuator"]["force_limit_N"] = -1.0
    problems = problems_of(tmp_path, broken)
    assert len(problems) == 3
    assert any(p.startswith("inputs:") for p in problems) and any("force_limit" in p for p in problems)


@pytest.mark.parametrize("scale", [-1e5, 1e300])
def test_a_destabilising_or_enormous_gain_is_refused_not_simulated(tmp_path, document, scale):
    """-1e5 × the gain: a pole far in the right half-plane (NumPy's eigenvalues agree that the loop is unstable);
    1e300 ×: beyond MAX_GAIN, refused before any eigenvalue is computed (once a LinAlgError)."""
    gain = np.array(document["gain"]) * scale
    broken = tampered(document, lambda d: d.update(gain=gain.tolist()))
    text = "\n".join(problems_of(tmp_path, broken))
    if scale > MAX_GAIN:
        assert f"beyond {MAX_GAIN:g}" in text
    else:
        controller = load(tmp_path, document)
        controller.gain = gain  # the same loop, built outside the loader, for the reference
        parts = controller.close().loop_matrices(())
        assert np.linalg.eigvals(parts.A - parts.B @ parts.K).real.max() > 0
        assert "does not stabilise full7" in text and "rad/s" in text


def test_simulate_with_a_tampered_gain_exits_2_with_one_line(tmp_path, document, capsys):
    path = tmp_path / "gain.json"
    path.write_text(json.dumps(tampered(document, _swap_inputs)), encoding="utf-8")
    code = main(["simulate", "full8", "--gain", str(path), "--duration", "1", "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and "in another order" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_the_controller_constructor_checks_its_fields_against_the_model():
    good = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
    fields = dict(good.__dict__)
    with pytest.raises(ArgumentTypeError, match="design_model: expected a Vehicle, got str"):
        Controller(**{**fields, "design_model": "quarter2"})
    with pytest.raises(InputError) as info:
        Controller(**{**fields, "states": ("a", "b", "c", "d"), "force_limit": float("nan"),
                      "time_constant": -1.0, "gain": np.ones((1, 3))})
    text = "\n".join(info.value.problems)
    assert len(info.value.problems) == 4
    assert "time_constant = -1.0 s" in text and "force_limit = nan N" in text
    assert "states: 'a', 'b', 'c', 'd' are not one of quarter2's" in text and "gain: expected shape (1, 4)" in text


def test_close_on_a_model_name_is_a_type_error_naming_the_fix():
    controller = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
    with pytest.raises(ArgumentTypeError, match=r"plant: expected a Vehicle \(e.g. Vehicle\('quarter2'\)\)"):
        controller.close("quarter2")


def _leaves(value, path=()):
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, path + (key,))
    elif isinstance(value, list) and value:
        for index, item in enumerate(value[:3]):  # the first rows and entries of each matrix
            yield from _leaves(item, path + (index,))
    else:
        yield path


@pytest.fixture(scope="module")
def leaves(document):
    return list(_leaves(document))


def test_a_leaf_of_the_file_replaced_by_anything_is_a_result_or_one_fullcar_error(tmp_path, document, leaves):
    """Hypothesis: one value anywhere in the document (a key's value, a matrix entry,
    a name) replaced by a value of another kind (100 derandomised cases). The loader returns a stable controller or raises a FullcarError;
    never another exception."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    values = st.one_of(st.none(), st.booleans(), st.integers(-10**400, 10**400), st.floats(allow_nan=True),
                       st.text(max_size=8), st.just([]), st.just({}), st.just([[1.0, 2.0], [3.0]]),
                       st.just(["u1", "u1"]), st.just(1e300), st.just(-1e300))
    path = tmp_path / "gain.json"

    @settings(max_examples=100, derandomize=True, deadline=None, database=None)
    @given(index=st.integers(0, len(leaves) - 1), value=values)
    def case(index, value):
        broken = copy.deepcopy(document)
        *parents, last = leaves[index]
        target = broken
        for key in parents:
            target = target[key]
        target[last] = value
        try:
            text = json.dumps(broken)
        except (ValueError, OverflowError):
            return
        path.write_text(text, encoding="utf-8")
        try:
            controller = load_controller(path)
        except FullcarError:
            return
        assert controller.poles.real.max() < 0

    case()


# -- the output-feedback kind: the same schema rules through the same loader --------------------------------

@pytest.fixture(scope="module")
def output_feedback_document(tmp_path_factory):
    from fullcar.design import lqg

    path = tmp_path_factory.mktemp("of") / "lqg.json"
    lqg(Vehicle("full7"), "li-chen", "production").save(path)
    return json.loads(path.read_text())


def _scaled_gain(document):
    document["K"] = (-1e3 * np.asarray(document["K"])).tolist()


@pytest.mark.parametrize("tamper, needle", [
    (lambda d: d.update(inputs=["u9"]), "inputs"),
    (lambda d: d.pop("L"), "L: missing"),
    (lambda d: d.update(L=[row[:-1] for row in d["L"]]), "L: expected shape"),
    (lambda d: d["sensors"]["sensor"][0].update(kind="gyro"), "kind = 'gyro'"),
    (lambda d: d["sensors"].update(sensor=[1]), "must be a table"),
    (lambda d: d["actuator"].update(force_limit_N=-1.0), "force_limit"),
    (lambda d: d["measurements"].__setitem__(0, "renamed"), "measurements"),
    (lambda d: d.update(format=2), "format 2"),
    (_scaled_gain, "does not stabilise"),
], ids=["unknown input", "missing gain", "gain shape", "sensor kind", "sensor entry", "force limit",
        "renamed measurement", "newer format", "unstable loop"])
def test_tampered_output_feedback_file_is_one_input_error_naming_the_key(output_feedback_document, tmp_path,
                                                                         tamper, needle):
    """Every tampered output-feedback file is refused by load_controller with one InputError naming what is
    wrong; the untampered document loads back to the same Kalman gain."""
    path = tmp_path / "c.json"
    path.write_text(json.dumps(output_feedback_document))
    assert np.array_equal(load_controller(path).L, np.asarray(output_feedback_document["L"]))
    document = json.loads(json.dumps(output_feedback_document))
    tamper(document)
    path.write_text(json.dumps(document))
    with pytest.raises(InputError, match=re.escape(needle)):
        load_controller(path)
