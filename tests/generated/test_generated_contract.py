"""Contract over every generated module: names, physics of the outputs, passivity, errors."""

import math

import numpy as np
import pytest

from conftest import MODELS
from fullcar.errors import FullcarError, InputError
from fullcar.parameters import default_parameters
from fullcar.generated import MODELS as GENERATED, load


def test_index_lists_every_shipped_model():
    assert sorted(GENERATED) == sorted(MODELS)


@pytest.mark.parametrize("model", MODELS)
def test_names_and_units_are_complete(model):
    module = load(model)
    n = len(module.COORDINATES)
    assert module.STATES == module.COORDINATES + tuple(f"{c}_dot" for c in module.COORDINATES)
    assert len(module.ROAD_INPUTS) % 2 == 0
    for name in module.PARAMETERS + module.STATES + module.INPUTS + module.ROAD_INPUTS + module.OUTPUTS:
        assert module.UNITS[name] and name in module.DESCRIPTIONS
    A, B, G = module.state_space(default_parameters(model))
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, len(module.INPUTS))
    assert G.shape == (2 * n, len(module.ROAD_INPUTS))
    assert module.output_matrices(default_parameters(model)).C.shape == (len(module.OUTPUTS), 2 * n)


@pytest.mark.parametrize("model", MODELS)
def test_passive_model_is_asymptotically_stable(model):
    """M > 0, C ≥ 0 acting on every mode and K > 0: every eigenvalue of A has Re < 0."""
    A, _, _ = load(model).state_space(default_parameters(model))
    assert np.linalg.eigvals(A).real.max() < 0


@pytest.mark.parametrize("model", MODELS)
def test_energy_balance_of_the_passive_model(model):
    """d/dt(½q̇ᵀMq̇ + ½qᵀKq) = −q̇ᵀCq̇ with no input: the rate of change of the
    energy along ẋ = Ax equals the damper's dissipation, for any state."""
    module = load(model)
    p = default_parameters(model)
    so = module.second_order(p)
    A, _, _ = module.state_space(p)
    n = len(module.COORDINATES)
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = rng.normal(size=2 * n)
        q, qd = x[:n], x[n:]
        xdot = A @ x
        rate = qd @ so.M @ xdot[n:] + q @ so.K @ qd
        assert math.isclose(rate, -qd @ so.C @ qd, rel_tol=1e-9, abs_tol=1e-9 * abs(qd @ so.C @ qd))


def test_output_signs_follow_their_definitions():
    """Reference: the definitions in docs/models.md. Body up 1 cm: every
    suspension extends 1 cm, tyres unchanged. Road under wheel 1 up 1 mm: tyre 1
    compresses 1 mm and presses k1·1 mm harder on the road."""
    module = load("full8")
    p = default_parameters("full8")
    out = module.output_matrices(p)
    x = np.zeros(16)
    x[module.STATES.index("y5")] = 0.01
    y = out.C @ x
    for i in range(1, 5):
        assert y[module.OUTPUTS.index(f"suspension{i}_travel")] == pytest.approx(0.01)
        assert y[module.OUTPUTS.index(f"tyre{i}_deflection")] == 0
    w = np.zeros(8)
    w[module.ROAD_INPUTS.index("y01")] = 1e-3
    y = out.D_road @ w
    assert y[module.OUTPUTS.index("tyre1_deflection")] == pytest.approx(1e-3)
    assert y[module.OUTPUTS.index("tyre1_load")] == pytest.approx(p["k1"] * 1e-3)
    assert y[module.OUTPUTS.index("tyre2_load")] == 0


@pytest.mark.parametrize("model", MODELS)
def test_road_displacement_realisation_is_the_same_system(model):
    """With x = ξ + E r, both realisations give the same ẋ − E ṙ and the same y
    for any ξ, u, r, ṙ; and no body or seat output feels ṙ directly."""
    module = load(model)
    p = default_parameters(model)
    A, B, G = module.state_space(p)
    out = module.output_matrices(p)
    rd = module.road_displacement_realisation(p)
    nr = len(module.ROAD_INPUTS) // 2
    rng = np.random.default_rng(3)
    xi, u = rng.normal(size=A.shape[0]), rng.normal(size=B.shape[1])
    r, r_dot = rng.normal(size=nr), rng.normal(size=nr)
    x = xi + rd.E @ r
    w = np.concatenate([r, r_dot])
    np.testing.assert_allclose(A @ x + B @ u + G @ w - rd.E @ r_dot, rd.A @ xi + rd.B @ u + rd.G @ r, atol=1e-9)
    np.testing.assert_allclose(out.C @ x + out.D @ u + out.D_road @ w,
                               rd.C @ xi + rd.D @ u + rd.D_road @ r + rd.D_road_rate @ r_dot, atol=1e-9)
    for row, name in enumerate(module.OUTPUTS):
        if name.endswith("_travel") or name.endswith("_force"):
            assert not rd.D_road_rate[row].any(), name


def test_bad_parameters_are_named():
    module = load("quarter2")
    good = default_parameters("quarter2").to_dict()
    cases = [
        ({k: v for k, v in good.items() if k != "k_s"}, "k_s: missing"),
        (good | {"k_x": 1.0}, "'k_x': unknown parameter"),
        (good | {"m_u": float("nan")}, "m_u: not finite"),
        (good | {"c_t": float("inf")}, "c_t: not finite"),
        (good | {"k_t": "stiff"}, "k_t: expected a number"),
        (good | {"m_s": np.ones(3)}, "m_s: expected a float, got shape (3,)"),
    ]
    for params, message in cases:
        with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
            module.state_space(params)
    with pytest.raises(InputError, match="mapping"):
        module.state_space([1.0, 2.0])
    with pytest.raises(InputError, match=r"m_s: expected a float or a 1-D array, got shape \(2, 2\)"):
        module.state_space_batch(good | {"m_s": np.ones((2, 2))})
    with pytest.raises(InputError, match="different lengths"):
        module.state_space_batch(good | {"m_s": np.ones(3), "m_u": np.ones(4)})
    assert issubclass(InputError, FullcarError)


@pytest.mark.parametrize("model", MODELS)
def test_element_kinematics_assemble_the_stiffness_damping_and_road_matrices(model):
    """K = Wᵀ diag(k) W, C = Wᵀ diag(c) W, K_r = −Wᵀ diag(k) E, F = Wᵀ S_u (codegen's identities),
    with S_u read from ELEMENT_FORCES: the element metadata reproduce second_order independently."""
    module = load(model)
    params = default_parameters(model)
    W, E, k, c = module.element_kinematics(params)
    M, C, K, F, K_r, C_r = module.second_order(params)
    scale = np.abs(K).max()
    assert np.allclose(W.T @ np.diag(k) @ W, K, rtol=0, atol=1e-12 * scale)
    assert np.allclose(W.T @ np.diag(c) @ W, C, rtol=0, atol=1e-12 * np.abs(C).max())
    assert np.allclose(-W.T @ np.diag(k) @ E, K_r, rtol=0, atol=1e-12 * scale)
    S = np.zeros((len(module.ELEMENTS), len(module.INPUTS)))
    for e, name in enumerate(module.ELEMENTS):
        if module.ELEMENT_FORCES[name] is not None:
            S[e, module.INPUTS.index(module.ELEMENT_FORCES[name])] = 1.0
    assert np.allclose(W.T @ S, F, atol=1e-12)
    assert set(module.ELEMENT_ROLES) == set(module.ELEMENTS)


@pytest.mark.parametrize("model", MODELS)
def test_batched_output_rows_equal_the_scalar_builder_set_by_set(model):
    """Every output of ``output_matrices_batch`` (travels, deflections, tyre loads from the batched element
    kinematics; accelerations from ``state_space_batch``) against ``output_matrices`` of each set, with
    lengths, masses and coefficients all varying; a subset of outputs keeps its order."""
    module = load(model)
    base = default_parameters(model)
    rng = np.random.default_rng(7)
    N = 6
    params = {name: base[name] * rng.uniform(0.7, 1.3, N) for name in module.PARAMETERS}
    rows = module.output_matrices_batch(params)
    assert rows.C.shape == (N, len(module.OUTPUTS), len(module.STATES))
    for k in range(N):
        one = module.output_matrices({name: float(v[k]) for name, v in params.items()})
        for batched, single in zip(rows, one):
            np.testing.assert_allclose(batched[k], single, rtol=1e-14, atol=1e-14 * max(np.abs(single).max(), 1.0))
    chosen = list(module.OUTPUTS[::-2])
    part = module.output_matrices_batch(params, chosen, module.state_space_batch(params))
    index = [module.OUTPUTS.index(name) for name in chosen]
    for batched, whole in zip(part, rows):
        np.testing.assert_array_equal(batched, whole[:, index])
    with pytest.raises(InputError, match="outputs: nope are not outputs"):
        module.output_matrices_batch(params, ["nope"])


@pytest.mark.parametrize("model", ["quarter2", "full8"])
def test_batch_builder_into_a_given_buffer_equals_a_fresh_build(model):
    """``out=``: a buffer full of NaN from before is overwritten entry for entry as a fresh build fills it,
    across more than one chunk of sets; a buffer of the wrong shape or type is refused by name."""
    module = load(model)
    base = default_parameters(model)
    N = 2 * module._CHUNK + 3
    rng = np.random.default_rng(3)
    params = {name: base[name] * rng.uniform(0.8, 1.2, N) for name in module.PARAMETERS}
    fresh = module.state_space_batch(params)
    nx = len(module.STATES)
    buffer = np.full((N, nx, nx + len(module.INPUTS) + len(module.ROAD_INPUTS)), np.nan)
    again = module.state_space_batch(params, out=buffer)
    for a, b in zip(again, fresh):
        np.testing.assert_array_equal(a, b)
    assert np.shares_memory(again.A, buffer)
    for bad in (buffer[:-1], buffer.astype(np.float32), np.asfortranarray(buffer), [[0.0]]):
        with pytest.raises(InputError, match="out: expected a writeable C-contiguous float64 array"):
            module.state_space_batch(params, out=bad)


@pytest.mark.parametrize("model", MODELS)
def test_scalar_builders_return_fresh_writeable_arrays_equal_to_the_second_order_form(model):
    """The atoms are read from a read-only byte buffer: every returned array must still be the caller's
    own (writeable, shared with no later call), and A, B, G equal M⁻¹ applied to the second-order
    matrices (reference: ``np.linalg.solve`` on ``second_order``, a different product of the atoms)."""
    module = load(model)
    params = default_parameters(model).to_dict()
    first, second = module.state_space(params), module.state_space(params)
    for x in (*first, *module.element_kinematics(params), *module.second_order(params)):
        assert x.flags.writeable
    first.A[...] = np.nan
    for x, y in zip(second, module.state_space(params)):
        np.testing.assert_array_equal(x, y)
    n = len(module.COORDINATES)
    so = module.second_order(params)
    expected = {"K": -np.linalg.solve(so.M, so.K), "C": -np.linalg.solve(so.M, so.C), "B": np.linalg.solve(so.M, so.F),
                "G": np.linalg.solve(so.M, np.hstack([so.K_r, so.C_r]))}
    actual = {"K": second.A[n:, :n], "C": second.A[n:, n:], "B": second.B[n:], "G": second.G[n:]}
    for name, want in expected.items():
        np.testing.assert_allclose(actual[name], want, rtol=1e-12, atol=1e-12 * np.abs(want).max(), err_msg=name)
    np.testing.assert_array_equal(second.A[:n], np.hstack([np.zeros((n, n)), np.eye(n)]))
