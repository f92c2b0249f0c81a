"""Contract over every model: the derived matrices are those of a passive mechanical system.

Reference: a linear mechanical system with kinetic energy ½q̇ᵀMq̇, potential
½qᵀKq and dissipation ½q̇ᵀCq̇ has M, C, K symmetric, M positive definite and
C, K positive semi-definite; K is positive definite when every body hangs from
the road through springs (the spec rule), so the road holds the car up.
"""

import numpy as np
import pytest
import sympy as sp

from conftest import MODELS


def evaluate(derivation, matrix, rng):
    values = {derivation.spec.symbol(n): float(rng.uniform(0.2, 5.0)) for n in derivation.spec.parameter_names}
    return np.array(matrix.subs(values).evalf(), dtype=float)


@pytest.mark.parametrize("model", MODELS)
def test_mass_damping_stiffness_are_symmetric(derivations, model):
    d = derivations[model]
    for name in ("M", "C", "K"):
        matrix = getattr(d, name)
        assert (matrix - matrix.T).expand().is_zero_matrix, name


@pytest.mark.parametrize("model", MODELS)
def test_definiteness_at_random_positive_parameters(derivations, model):
    d = derivations[model]
    rng = np.random.default_rng(abs(hash(model)) % 2**32)
    for _ in range(5):
        values = {d.spec.symbol(n): float(rng.uniform(0.2, 5.0)) for n in d.spec.parameter_names}
        M, C, K = (np.array(m.subs(values).evalf(), dtype=float) for m in (d.M, d.C, d.K))
        assert np.linalg.eigvalsh(M).min() > 0
        assert np.linalg.eigvalsh(C).min() > -1e-12 * np.abs(C).max()
        assert np.linalg.eigvalsh(K).min() > 0


@pytest.mark.parametrize("model", MODELS)
def test_stiffness_and_damping_are_sums_of_element_rank_one_terms(derivations, model):
    """K = Σ k_e w_e w_eᵀ over the elements, w_e the extension gradient (energy per element)."""
    d = derivations[model]
    W = d.element_jacobian
    k = [e.stiffness or 0 for e in d.spec.elements]
    c = [e.damping or 0 for e in d.spec.elements]
    assert (W.T * sp.diag(*k) * W - d.K).expand().is_zero_matrix
    assert (W.T * sp.diag(*c) * W - d.C).expand().is_zero_matrix


@pytest.mark.parametrize("model", MODELS)
def test_actuators_act_along_their_element(derivations, model):
    """Virtual work: an actuator's generalized force is its element's extension gradient."""
    d = derivations[model]
    for j, u in enumerate(d.inputs):
        e = next(i for i, el in enumerate(d.spec.elements) if el.force == u)
        assert (d.F[:, j] - d.element_jacobian[e, :].T).is_zero_matrix


@pytest.mark.parametrize("model", MODELS)
def test_road_moves_no_energy_when_the_car_moves_with_it(derivations, model):
    """Lifting the road and every body by the same height stretches no element:
    K·1_heave = K_r·1 (a rigid heave of car and road is an equilibrium)."""
    d = derivations[model]
    heave = sp.Matrix([1 if c.kind == "translation" else 0 for c in d.spec.coordinates])
    ones = sp.ones(len(d.road_inputs), 1)
    assert (d.K * heave - d.K_r * ones).expand().is_zero_matrix
    assert (d.C * heave - d.C_r * ones).expand().is_zero_matrix


def test_undamped_quarter_car_frequencies_equal_the_closed_form(derivations):
    """ω² solves m_s m_u ω⁴ − (k_s m_u + (k_s + k_t) m_s) ω² + k_s k_t = 0."""
    d = derivations["quarter2"]
    rng = np.random.default_rng(2)
    for _ in range(5):
        ms, mu, ks, kt = 300 * rng.uniform(0.5, 2), 40 * rng.uniform(0.5, 2), 2e4 * rng.uniform(0.5, 2), 2e5 * rng.uniform(0.5, 2)
        values = {d.spec.symbol("m_s"): ms, d.spec.symbol("m_u"): mu, d.spec.symbol("k_s"): ks,
                  d.spec.symbol("k_t"): kt, d.spec.symbol("c_s"): 0, d.spec.symbol("c_t"): 0}
        M = np.array(d.M.subs(values), dtype=float)
        K = np.array(d.K.subs(values), dtype=float)
        omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
        a, b, c = ms * mu, -(ks * mu + (ks + kt) * ms), ks * kt
        closed = np.sort([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
        np.testing.assert_allclose(omega2, closed, rtol=1e-12)


def test_point_height_does_not_change_the_linear_model():
    """Exact kinematics: a point's height moves it horizontally under roll and
    pitch, which a vertical element does not feel to first order."""
    from fullcar.derive.lagrange import derive
    from fullcar.derive.spec import model_path, parse_spec

    text = model_path("full8").read_text()
    raised = text.replace('name = "corner1"\nx = "L1"\ny = "B/2"', 'name = "corner1"\nx = "L1"\ny = "B/2"\nz = "L3 + L4"')
    assert raised != text
    flat, high = derive(parse_spec(text)), derive(parse_spec(raised))
    for name in ("M", "C", "K", "F", "K_r", "C_r"):
        assert (getattr(flat, name) - getattr(high, name)).expand().is_zero_matrix, name
