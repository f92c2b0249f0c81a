"""Every generated matrix equals the SymPy matrix evaluated at the same parameters.

Reference: the symbolic derivation (fullcar.derive.lagrange), evaluated by
sympy.lambdify, for random positive parameters drawn by hypothesis over two
decades around a typical value of each kind. Tolerance: 1e-12 relative to the
matrix's largest entry.
"""

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import MODELS
from fullcar.generated import load

NOMINAL = {"mass": 100.0, "inertia": 1000.0, "stiffness": 1e5, "damping": 1e3, "length": 1.0}


class Reference:
    """The symbolic A, B, G, second-order and output matrices of one model, lambdified."""

    def __init__(self, d):
        self.d = d
        n, m, r = len(d.coordinates), len(d.inputs), len(d.road_inputs)
        m_inv = sp.diag(*[1 / d.M[i, i] for i in range(n)])
        A = sp.zeros(2 * n, 2 * n)
        A[:n, n:] = sp.eye(n)
        A[n:, :n], A[n:, n:] = -m_inv * d.K, -m_inv * d.C
        B = sp.zeros(2 * n, m)
        B[n:, :] = m_inv * d.F
        G = sp.zeros(2 * n, 2 * r)
        G[n:, :r], G[n:, r:] = m_inv * d.K_r, m_inv * d.C_r
        W, E = d.element_jacobian, d.element_road
        rows_c, rows_d, rows_r = [], [], []
        for i in range(n):  # accelerations
            rows_c.append(A[n + i, :]); rows_d.append(B[n + i, :]); rows_r.append(G[n + i, :])
        zero_n, zero_m, zero_r = sp.zeros(1, n), sp.zeros(1, m), sp.zeros(1, r)
        for e, el in enumerate(d.spec.elements):
            if el.role == "suspension":
                rows_c.append(sp.Matrix.hstack(W[e, :], zero_n)); rows_d.append(zero_m)
                rows_r.append(sp.Matrix.hstack(E[e, :], zero_r))
        for e, el in enumerate(d.spec.elements):
            if el.role == "tyre":
                k, c = el.stiffness or 0, el.damping or 0
                rows_c.append(sp.Matrix.hstack(-W[e, :], zero_n)); rows_d.append(zero_m)
                rows_r.append(sp.Matrix.hstack(-E[e, :], zero_r))
                rows_c.append(sp.Matrix.hstack(-k * W[e, :], -c * W[e, :])); rows_d.append(zero_m)
                rows_r.append(sp.Matrix.hstack(-k * E[e, :], -c * E[e, :]))
        for j in range(m):
            rows_c.append(sp.zeros(1, 2 * n)); rows_r.append(sp.zeros(1, 2 * r))
            unit = sp.zeros(1, m)
            unit[j] = 1
            rows_d.append(unit)
        outputs = [sp.Matrix.vstack(*rows) for rows in (rows_c, rows_d, rows_r)]
        self.names = d.spec.parameter_names
        symbols = [d.spec.symbol(x) for x in self.names]
        self.matrices = {"A": A, "B": B, "G": G, "M": d.M, "C": d.C, "K": d.K, "F": d.F, "K_r": d.K_r,
                         "C_r": d.C_r, "out_C": outputs[0], "out_D": outputs[1], "out_D_road": outputs[2]}
        self.fn = sp.lambdify(symbols, list(self.matrices.values()), "numpy")

    def __call__(self, values):
        result = self.fn(*[values[x] for x in self.names])
        return {k: np.array(v, dtype=float) for k, v in zip(self.matrices, result)}


@pytest.fixture(scope="module")
def references(derivations):
    return {name: Reference(derivations[name]) for name in MODELS}


def close(actual, expected, name):
    scale = max(np.abs(expected).max(initial=0.0), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=1e-12, atol=1e-12 * scale, err_msg=name)


def parameter_sets(module, spec):
    kinds = {p.name: p.kind for p in spec.parameters}
    factor = st.floats(min_value=0.1, max_value=10.0, allow_nan=False, allow_infinity=False)
    return st.fixed_dictionaries({name: factor.map(lambda f, k=kinds[name]: f * NOMINAL[k]) for name in module.PARAMETERS})


@pytest.mark.parametrize("model", MODELS)
def test_generated_matrices_equal_the_symbolic_ones(model, references, derivations):
    module = load(model)
    ref = references[model]

    @settings(max_examples=25, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(parameter_sets(module, derivations[model].spec))
    def check(values):
        expected = ref(values)
        A, B, G = module.state_space(values)
        for name, actual in (("A", A), ("B", B), ("G", G)):
            close(actual, expected[name], name)
        second = module.second_order(values)
        for name in ("M", "C", "K", "F", "K_r", "C_r"):
            close(getattr(second, name), expected[name], name)
        out = module.output_matrices(values)
        close(out.C, expected["out_C"], "output C")
        close(out.D, expected["out_D"], "output D")
        close(out.D_road, expected["out_D_road"], "output D_road")

    check()


@pytest.mark.parametrize("model", MODELS)
def test_batch_builder_equals_the_symbolic_matrices_row_by_row(model, references, derivations):
    module = load(model)
    ref = references[model]
    rng = np.random.default_rng(5)
    kinds = {p.name: p.kind for p in derivations[model].spec.parameters}
    chunk, block = module._CHUNK, module._BLOCK
    n = 2 * chunk + 5  # more than two chunks of the arithmetic, each several blocks of the scatter
    batch = {name: NOMINAL[kinds[name]] * 10 ** rng.uniform(-1, 1, n) for name in module.PARAMETERS}
    A, B, G = module.state_space_batch(batch)
    assert A.shape == (n, len(module.STATES), len(module.STATES))
    for i in (0, block - 1, block, chunk - 1, chunk, chunk + block, 2 * chunk, n - 1):
        expected = ref({name: float(v[i]) for name, v in batch.items()})
        close(A[i], expected["A"], f"A[{i}]")
        close(B[i], expected["B"], f"B[{i}]")
        close(G[i], expected["G"], f"G[{i}]")


def test_batch_broadcasts_floats_and_accepts_length_one():
    module = load("quarter2")
    values = {"m_s": 300.0, "m_u": 40.0, "k_s": 2e4, "c_s": 1e3, "k_t": 2e5, "c_t": 100.0}
    single = module.state_space(values)
    batch = module.state_space_batch(values | {"k_s": np.array([2e4, 2e4, 2e4])})
    assert batch.A.shape == (3, 4, 4)
    for x, y in zip(batch, single):
        np.testing.assert_array_equal(x[2], y)
