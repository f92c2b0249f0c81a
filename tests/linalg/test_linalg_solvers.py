"""The Riccati and covariance solvers behind fast designs, against SciPy and against a refined reference.

References: ``scipy.linalg.solve_continuous_are`` on the whole design problem
(the extended-pencil QZ method, independent of the Hamiltonian Schur method of
:func:`fullcar.linalg.riccati.care`, and the dense solve that the split solve
replaces); ``scipy.linalg.solve_continuous_lyapunov`` on the
whole augmented closed loop [[A, M], [0, A_w]], in the basis that scales
every state to unit variance (from a first solve), refined by a Newton step
whose residual is computed in long double: an independent formulation of
what :func:`fullcar.analysis.lyapunov.road_covariance` solves by blocks for a loop.
"""


import numpy as np
import pytest
from scipy import linalg

from fullcar.analysis import covariance as cv
from fullcar.analysis.covariance import covariance_rms
from fullcar.design import design, design_problem, load_scheme
from fullcar.design.lqr import solve_lqr
from fullcar.linalg.riccati import care, exogenous_states, riccati_residual, split_care
from fullcar.errors import InputError, NumericalError
from fullcar.parameters import derive_set
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle

PLANT = Vehicle("full8").with_parameters(m5=1500.0)
MODEL = Vehicle("full7", derive_set(PLANT.params, "full7", "lump"))


@pytest.mark.parametrize("scheme, variant", [("comfort", "independent"), ("road-holding", "preview"),
                                             ("li-chen", "preview+coherence")])
def test_care_agrees_with_scipys_extended_pencil_and_has_no_larger_residual(scheme, variant):
    """care (Hamiltonian Schur and a Newton step) against SciPy's
    solve_continuous_are (the extended-pencil QZ method, an independent
    formulation): the solutions agree to 1e-10 relative, and care's residual,
    relative to the equation's largest term, is no larger than SciPy's. The
    residual is written here, apart from the runtime's riccati_residual, so that
    a fault there cannot hide one in care."""
    p = design_problem(MODEL, load_scheme(scheme), variant=variant)
    S, S0 = care(p.A, p.B, p.Q, p.R, p.N), linalg.solve_continuous_are(p.A, p.B, p.Q, p.R, s=p.N)
    assert np.abs(S - S0).max() <= 1e-10 * np.abs(S0).max()

    def residual(X):
        SA = X @ p.A
        terms = [SA.T, SA, (X @ p.B + p.N) @ np.linalg.solve(p.R, p.B.T @ X + p.N.T), p.Q]
        return np.abs(terms[0] + terms[1] - terms[2] + terms[3]).max() / max(np.abs(t).max() for t in terms)

    assert residual(S) <= max(residual(S0), 1e-14)
    # The runtime's residual is the same measure.
    assert riccati_residual(p.A, p.B, p.Q, p.R, p.N, S) == pytest.approx(residual(S), rel=1e-6, abs=1e-17)


@pytest.mark.parametrize("scheme, variant, speed", [("comfort", "preview", 20.0), ("road-holding", "preview", 8.0),
                                                    ("balanced", "preview+coherence", 30.0)])
def test_split_riccati_equals_the_dense_solution_of_the_whole_design(scheme, variant, speed):
    """The road states no input reaches are split off; gain and solution agree with SciPy's dense solve."""
    p = design_problem(MODEL, load_scheme(scheme), variant=variant, speed=speed)
    k = exogenous_states(p.A, p.B)
    assert k == p.road_model.A.shape[0] > 0
    S, K, poles = split_care(p.A, p.B, p.Q, p.R, p.N, k)
    S0 = linalg.solve_continuous_are(p.A, p.B, p.Q, p.R, s=p.N)
    K0 = np.linalg.solve(p.R, p.B.T @ S0 + p.N.T)
    assert np.abs(K - K0).max() <= 1e-10 * np.abs(K0).max()
    assert np.abs(K[:, -k:] - K0[:, -k:]).max() <= 1e-10 * np.abs(K0[:, -k:]).max()  # the preview gain itself
    assert np.abs(S - S0).max() <= 1e-10 * np.abs(S0).max()
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(p.A - p.B @ K0)),
                               rtol=1e-8, atol=1e-8)


def test_unstable_state_no_input_reaches_is_a_design_error():
    """ẋ₂ = x₂ with B = [1; 0]: no gain stabilises it, whether solved dense or split."""
    A = np.array([[-1.0, 1.0], [0.0, 1.0]])
    assert exogenous_states(A, np.array([[1.0], [0.0]])) == 1
    with pytest.raises(InputError, match="cannot be stabilised"):
        solve_lqr(A, np.array([[1.0], [0.0]]), np.eye(2), np.eye(1), np.zeros((2, 1)))
    with pytest.raises(NumericalError, match="not all finite"):
        solve_lqr(np.full((1, 1), np.nan), np.ones((1, 1)), np.eye(1), np.eye(1), np.zeros((1, 1)))


def _refined_rms(loop, spectrum, speed, outputs):
    """RMS from the whole augmented Lyapunov equation, variance-scaled, with one long-double Newton step."""
    rm = loop.road_matrices(outputs)
    road = covariance_rms(loop, spectrum, speed, outputs).road
    M, B1, C2 = cv.augmented_system(rm.A, rm.G, rm.C, rm.D, road, rm.outputs)
    n, nw = rm.A.shape[0], road.A.shape[0]
    A = np.block([[rm.A, M], [np.zeros((nw, n)), road.A]])
    B = np.vstack([B1, road.B])
    C = np.hstack([rm.C, C2])
    d = np.sqrt(np.diag(linalg.solve_continuous_lyapunov(A, -0.5 * B @ B.T)))
    As = A / d[:, None] * d[None, :]
    P = d[:, None] * linalg.solve_continuous_lyapunov(As, -0.5 * (B / d[:, None]) @ (B / d[:, None]).T) * d[None, :]
    Al, Bl, Pl = A.astype(np.longdouble), B.astype(np.longdouble), P.astype(np.longdouble)
    residual = np.asarray(Al @ Pl + Pl @ Al.T + 0.5 * Bl @ Bl.T, dtype=float)
    P = Pl + (d[:, None] * linalg.solve_continuous_lyapunov(As, -residual / np.outer(d, d)) * d[None, :])
    return np.sqrt(np.diag(np.asarray(C.astype(np.longdouble) @ P @ C.T.astype(np.longdouble), dtype=float)))


@pytest.mark.parametrize("scheme, variant", [("comfort", "independent"), ("road-holding", "preview")])
def test_closed_loop_rms_equals_the_refined_whole_loop_solution(scheme, variant):
    """Every relative output of the plant under the loop to 1e-9 (unscaled solves lose up to 6e-6 here)."""
    loop = design(MODEL, scheme, variant=variant).close(PLANT)
    outputs = [o for o in loop.outputs if o.endswith(("_ddot", "_travel", "_deflection")) and o[:2] not in
               ("y1", "y2", "y3", "y4")]  # the wheels feel the white road rate: infinite variance without a cutoff
    spectrum = RoadSpectrum.from_class("C")
    ours = covariance_rms(loop, spectrum, 20.0, outputs).values
    np.testing.assert_allclose(ours, _refined_rms(loop, spectrum, 20.0, outputs), rtol=1e-9, atol=0)


def test_unstable_loop_has_no_stationary_covariance():
    controller = design(MODEL, "comfort", variant="independent")
    controller.gain = -50 * controller.gain  # positive feedback: the loop diverges
    with pytest.raises(InputError, match="not asymptotically stable"):
        covariance_rms(controller.close(PLANT), RoadSpectrum.from_class("C"), 20.0, ["y8_ddot"])


def test_design_rms_is_the_design_loops_lyapunov_solution():
    """Solved when first read; equal to SciPy's Lyapunov solution on the closed design model."""
    c = design(MODEL, "comfort", variant="preview")
    p = design_problem(MODEL, load_scheme("comfort"), variant="preview")
    A_cl = p.A - p.B @ c.gain
    d = np.sqrt(np.abs(np.diag(linalg.solve_continuous_lyapunov(A_cl, -p.G @ p.noise @ p.G.T))))
    P = linalg.solve_continuous_lyapunov(A_cl / d[:, None] * d[None, :], -p.G @ p.noise @ p.G.T / np.outer(d, d))
    P = P * np.outer(d, d)
    rows = np.vstack([p.C - p.D @ c.gain, -c.gain])
    expected = np.sqrt(np.einsum("ij,jk,ik->i", rows, P, rows))
    assert list(c.design_rms) == p.outputs + [f"{u}_command" for u in MODEL.inputs]
    np.testing.assert_allclose([c.design_rms[k] for k in c.design_rms], expected, rtol=1e-8)
    assert c.to_dict()["design_rms"] == dict(c.design_rms)


@pytest.mark.parametrize("q, r", [(1e10, 1.0), (1e12, 1.0), (1e14, 1.0)])
def test_weights_spanning_many_decades_still_give_scipys_solution(q, r):
    """Badly scaled but well-posed weights (the reviewer's cases): where the
    Hamiltonian Schur form loses the solution, the extended pencil of
    scipy.linalg.solve_continuous_are still decides, so solve_lqr returns
    SciPy's gain (reference: that function on the same matrices)."""
    A, B = np.array([[0.0, 1.0], [-4.0, -0.4]]), np.array([[0.0], [1.0]])
    Q, R, N = q * np.eye(2), np.array([[r]]), np.zeros((2, 1))
    K, S, poles = solve_lqr(A, B, Q, R, N)
    S0 = linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(S, S0, rtol=1e-8)
    assert poles.real.max() < 0


def test_bad_lqr_matrices_are_one_named_error():
    """Wrong shapes are an InputError naming the matrix and both shapes; so
    is a non-symmetric weight (SciPy refuses it too; taking one triangle
    would give a wrong gain silently)."""
    A, B = np.array([[0.0, 1.0], [-4.0, -0.4]]), np.eye(2)
    Q, R, N = np.eye(2), np.eye(2), np.zeros((2, 2))
    with pytest.raises(InputError, match=r"A: expected a non-empty square"):
        solve_lqr(np.ones((2, 3)), B, Q, R, N)
    with pytest.raises(InputError, match=r"Q: expected \(2, 2\), got \(3, 3\)"):
        solve_lqr(A, B, np.eye(3), R, N)
    with pytest.raises(InputError, match=r"R: expected \(2, 2\), got \(1, 2\)"):
        solve_lqr(A, B, Q, np.ones((1, 2)), N)
    with pytest.raises(InputError, match="dtype"):
        solve_lqr(A.astype(complex), B, Q, R, N)
    with pytest.raises(InputError, match="R: the weight matrix must be symmetric"):
        solve_lqr(A, B, Q, np.array([[1.0, 0.0], [5.0, 30.0]]), N)
    with pytest.raises(InputError, match="Q: the weight matrix must be symmetric"):
        solve_lqr(A, B, np.array([[1.0, 2.0], [0.0, 1.0]]), R, N)


def test_no_input_reaching_a_stable_plant_gives_the_zero_gain():
    """B = 0 on a stable plant is a real problem (nothing to control): K = 0
    and S solves AᵀS + SA + Q = 0 (reference: scipy's Lyapunov solver), where
    it used to fail with a zero-size array error."""
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    K, S, poles = solve_lqr(A, np.zeros((2, 1)), np.eye(2), np.eye(1), np.zeros((2, 1)))
    np.testing.assert_array_equal(K, 0.0)
    np.testing.assert_allclose(S, linalg.solve_continuous_lyapunov(A.T, -np.eye(2)), rtol=1e-12)
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(A)))
