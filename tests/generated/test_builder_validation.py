"""Bad parameters reach no matrix: every generated builder, scalar and batch, refuses
a value outside its parameter's declared range with a InputError that names
the parameter, the value (or the batch rows) and the rule.

Reference: the physical rules themselves (mass and inertia > 0, stiffness and
damping >= 0 or > 0 where the spec says so), read from each spec, not from the
module under test.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fullcar.derive.spec import load_spec, model_path
from fullcar.errors import InputError
from fullcar.generated import MODELS, load
from fullcar.parameters import default_parameters

SPECS = {name: load_spec(model_path(name)) for name in MODELS}
# (model, parameter, rule) for every parameter with a rule, from the specs
RULED = [(m, p.name, p.range) for m, spec in SPECS.items() for p in spec.parameters if p.range != "any"]
SETTINGS = settings(max_examples=60, derandomize=True, deadline=None)


def _bad_value(rule: str):
    negative = st.floats(max_value=-1e-300, min_value=-1e12, allow_nan=False)
    return st.one_of(st.just(0.0), negative) if rule == "positive" else negative


@st.composite
def _case(draw):
    model, name, rule = draw(st.sampled_from(RULED))
    return model, name, rule, draw(_bad_value(rule))


def test_the_specs_declare_the_physical_rules():
    kinds = {(p.kind, p.range) for spec in SPECS.values() for p in spec.parameters}
    assert {("mass", "positive"), ("inertia", "positive"), ("stiffness", "positive"),
            ("damping", "non-negative")} <= kinds
    for model, spec in SPECS.items():
        assert load(model).PARAMETER_RANGES == {p.name: p.range for p in spec.parameters}


@SETTINGS
@given(_case())
def test_scalar_builders_refuse_a_value_outside_its_range(case):
    model, name, rule, value = case
    module = load(model)
    params = default_parameters(model).to_dict() | {name: value}
    for build in (module.state_space, module.second_order, module.output_matrices, module.element_kinematics,
                  module.road_input_positions, module.point_positions):
        with pytest.raises(InputError) as info:
            build(params)
        text = str(info.value)
        assert f"{name} = {value}" in text and ("> 0" if rule == "positive" else ">= 0") in text
        assert module.PARAMETER_KINDS[name] in text


@SETTINGS
@given(_case(), st.integers(min_value=2, max_value=40), st.data())
def test_batch_builders_name_the_bad_rows(case, size, data):
    model, name, rule, value = case
    module = load(model)
    base = default_parameters(model).to_dict()
    rows = sorted(data.draw(st.sets(st.integers(0, size - 1), min_size=1, max_size=size)))
    column = np.full(size, base[name])
    column[rows] = value
    with pytest.raises(InputError) as info:
        module.state_space_batch(base | {name: column})
    text = str(info.value)
    assert f"{name}: " in text and f"{len(rows)} bad row(s)" in text
    assert f"row {rows[0]}: {value:g}" in text


@pytest.mark.parametrize("model", MODELS)
def test_a_zero_mass_is_a_parameter_error_not_a_division_by_zero(model):
    module = load(model)
    mass = next(n for n, kind in module.PARAMETER_KINDS.items() if kind == "mass")
    params = default_parameters(model).to_dict() | {mass: 0.0}
    with pytest.raises(InputError, match=rf"{mass} = 0.0 kg: a mass must be > 0"):
        module.state_space(params)
    with pytest.raises(InputError, match=rf"{mass} = -40.0 kg: a mass must be > 0"):
        module.state_space(params | {mass: -40.0})


@pytest.mark.parametrize("model", MODELS)
def test_every_problem_is_reported_at_once(model):
    module = load(model)
    params = default_parameters(model).to_dict()
    ruled = [n for n in module.PARAMETERS if module.PARAMETER_RANGES[n] != "any"]
    bad = params | {ruled[0]: -1.0, ruled[-1]: -2.0, module.PARAMETERS[1]: float("nan")}
    bad.pop(module.PARAMETERS[2])
    with pytest.raises(InputError) as info:
        module.state_space(bad)
    problems = info.value.problems
    assert any(p.startswith(f"{module.PARAMETERS[2]}: missing") for p in problems)
    assert any(p.startswith(f"{module.PARAMETERS[1]}: not finite") for p in problems)
    for name in {ruled[0], ruled[-1]} - {module.PARAMETERS[1], module.PARAMETERS[2]}:
        assert any(p.startswith(f"{name} = ") for p in problems), problems


def test_valid_values_at_the_edge_of_a_range_build():
    """A damping of exactly 0 is allowed (>= 0); a stiffness just above 0 is allowed."""
    module = load("quarter2")
    params = default_parameters("quarter2").to_dict() | {"c_t": 0.0, "c_s": 0.0, "k_s": 1e-9}
    A, _, _ = module.state_space(params)
    assert np.isfinite(A).all()
    batch = module.state_space_batch({n: np.full(3, v) for n, v in params.items()})
    np.testing.assert_array_equal(batch.A[1], A)


@pytest.mark.parametrize("batch", [False, True])
def test_integers_beyond_the_float_range_are_a_named_parameter_error(batch):
    """10**400 cannot become a float: the builders name the parameter instead of raising OverflowError."""
    from fullcar.generated import full8
    from fullcar.parameters import default_parameters

    params = default_parameters("full8").to_dict()
    params["m1"] = 10**400
    with pytest.raises(InputError, match="m1: .*beyond the float range"):
        (full8.state_space_batch if batch else full8.state_space)(params)


@pytest.mark.parametrize("bad", [float("inf"), float("-inf"), float("nan")])
@pytest.mark.parametrize("rule", ["any", "positive", "non-negative"])
def test_batch_builders_refuse_a_non_finite_value_in_one_row_of_any_column(rule, bad):
    """The batch check reads each column's least and greatest value: +inf, -inf and NaN in one row of a
    column with no range rule (a length) or with one (a mass, a damping) are each a named parameter error."""
    from fullcar.generated import full8

    base = default_parameters("full8").to_dict()
    name = next(n for n, r in full8.PARAMETER_RANGES.items() if r == rule)
    column = np.full(7, base[name])
    column[4] = bad
    for build in (full8.state_space_batch, full8.output_matrices_batch):
        with pytest.raises(InputError) as info:
            build(base | {name: column})
        assert f"{name}: not finite ({bad} at index 4)" in str(info.value)
