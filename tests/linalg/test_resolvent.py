"""The modal transfer matrix behind margins and frequency responses (fullcar.linalg.resolvent).

References: one batched ``numpy.linalg.solve`` of (sI − A) X = B per frequency,
written out here (what a user would write, and what ``return_difference``
computed before); that solve refined twice with its residual computed in long
double (an independent, more accurate reference at two frequencies); the
closed-form resolvent of a near-defective 2×2 matrix and of a Jordan block (for the Schur-form solve,
which a defective matrix leaves exact).
"""

import math

import numpy as np
import pytest

from fullcar.design import design, lqg
from fullcar.design.estimation import _InputBreak
from fullcar.errors import InputError
from fullcar.linalg.resolvent import MODAL_CONDITION_LIMIT, schur_resolvent, transfer
from fullcar.loop import LoopMatrices
from fullcar.vehicle import Vehicle

F = np.logspace(-2, 3, 2000)[::4]  # every fourth point of margins' default grid, Hz


def _solved_return_difference(parts, f):
    """I + K (sI − A)⁻¹ B by one batched LU solve per frequency."""
    s = 2j * np.pi * np.asarray(f)
    n, m = parts.B.shape
    X = np.linalg.solve(s[:, None, None] * np.eye(n) - parts.A, np.broadcast_to(parts.B, (s.size, n, m)))
    return np.eye(m) + np.einsum("mz,fzk->fmk", parts.K, X)


def _peak_relative(T, R):
    return np.abs(T - R).max() / np.abs(R).max()


@pytest.fixture(scope="module")
def loops():
    model, car = Vehicle("full7"), Vehicle("full8")
    lq = design(model, "li-chen")
    output_feedback = lqg(model, "li-chen", "production").close(car)
    return {"LQ": lq.close(car).loop_matrices(()), "absolute law": lq.close(car, law="absolute").loop_matrices(()),
            "LQG, both paths broken": output_feedback.loop_matrices(()),
            "LQG, plant input broken": _InputBreak(output_feedback).loop_matrices(())}


@pytest.mark.parametrize("case", ["LQ", "absolute law", "LQG, both paths broken", "LQG, plant input broken"])
def test_return_difference_equals_the_batched_solve_within_1e10_of_its_peak(loops, case):
    parts = loops[case]
    assert transfer(parts.A, parts.B, parts.K, np.eye(4), [1j]).method == "modal"
    assert _peak_relative(parts.return_difference(F), _solved_return_difference(parts, F)) < 1e-10


def _long_double_reference(parts, f):
    """I + K X with (sI − A) X = B solved by LU and refined twice, each residual in long double."""
    s = 2j * np.pi * np.asarray(f)
    n, m = parts.B.shape
    M = s[:, None, None] * np.eye(n) - parts.A
    X = np.linalg.solve(M, np.broadcast_to(parts.B.astype(complex), (s.size, n, m)))
    wide = M.astype(np.clongdouble)
    for _ in range(2):
        residual = parts.B.astype(np.clongdouble) - wide @ X.astype(np.clongdouble)
        X = (X.astype(np.clongdouble) + np.linalg.solve(M, residual.astype(complex))).astype(complex)
    return np.eye(m) + np.einsum("mz,fzk->fmk", parts.K, X)


def test_refinement_is_what_brings_the_graded_lqg_loop_within_1e10_and_closer_to_the_reference_than_lu(loops):
    """The estimator's loop is graded (‖A‖ ≈ 10⁷, poles at 10⁻² rad/s): the plain expansion misses 1e-10 at
    0.01 Hz; the refined one is closer to a long-double-refined solve than the plain LU solves are."""
    parts = loops["LQG, both paths broken"]
    f = np.array([0.01, 10.0])
    s = 2j * np.pi * f
    plain = transfer(parts.A, parts.B, parts.K, np.eye(4), s).response
    refined = transfer(parts.A, parts.B, parts.K, np.eye(4), s, refine=True).response
    solved, reference = _solved_return_difference(parts, f), _long_double_reference(parts, f)
    assert _peak_relative(plain, solved) > 1e-10
    assert _peak_relative(refined, reference) < _peak_relative(solved, reference) < 1e-10


def test_where_the_first_order_correction_fails_the_check_takes_the_solves():
    """The "balanced" scheme's LQG loop broken at plant and estimator (the paper's design model: seat lumped,
    20 m/s): balanced, κ(V) is below the limit, but the refined expansion is off by about 1e-8 at 0.01 Hz;
    the check against LU solves catches it."""
    controller = lqg(Vehicle("full7", seat="lump"), "balanced", "production", speed=20.0)
    parts = controller.close(Vehicle("full8")).loop_matrices(())
    s = 2j * np.pi * F
    auto = transfer(parts.A, parts.B, parts.K, np.eye(4), s, refine=True)
    forced = transfer(parts.A, parts.B, parts.K, np.eye(4), s, method="modal", refine=True)
    solved = _solved_return_difference(parts, F)
    assert forced.condition <= MODAL_CONDITION_LIMIT and _peak_relative(forced.response, solved) > 1e-9
    assert auto.method == "solve" and _peak_relative(auto.response, solved) < 1e-13


def test_near_defective_loop_falls_back_to_solves_and_matches_the_closed_form():
    delta = 1e-11
    A = np.array([[-1.0, 1.0], [0.0, -1.0 - delta]])
    parts = LoopMatrices(A, np.array([[0.0], [1.0]]), np.zeros((2, 0)), np.array([[2.0, 3.0]]), np.zeros((1, 0)),
                         np.zeros((0, 2)), np.zeros((0, 1)), np.zeros((0, 0)), None)
    f = np.geomspace(0.01, 10.0, 50)
    s = 2j * math.pi * f
    info = transfer(parts.A, parts.B, parts.K, np.eye(1), s, refine=True)
    assert info.condition > MODAL_CONDITION_LIMIT and info.method == "solve"
    # K (sI − A)⁻¹ B with (sI − A)⁻¹ B = [1/((s+1)(s+1+δ)), 1/(s+1+δ)].
    exact = 1 + 2.0 / ((s + 1) * (s + 1 + delta)) + 3.0 / (s + 1 + delta)
    np.testing.assert_allclose(parts.return_difference(f)[:, 0, 0], exact, rtol=1e-12)
    forced = transfer(parts.A, parts.B, parts.K, np.eye(1), s, method="modal", refine=True).response[:, 0, 0]
    assert np.abs(forced - exact).max() / np.abs(exact).max() > 1e-9  # why the fallback stays


def test_rate_inputs_match_the_solve_and_refinement_refuses_them():
    car = Vehicle("full8")
    rm = car.road_matrices(["y8_ddot", "suspension1_travel"])
    nr = rm.G.shape[1] // 2
    s = 2j * np.pi * np.geomspace(0.1, 50.0, 40)
    args = (rm.A, rm.G[:, :nr], rm.C, rm.D[:, :nr], s)
    kw = {"B_s": rm.G[:, nr:], "D_s": rm.D[:, nr:]}
    modal, solved = transfer(*args, **kw).response, transfer(*args, **kw, method="solve").response
    assert _peak_relative(modal, solved) < 1e-12
    with pytest.raises(InputError, match="refine"):
        transfer(*args, **kw, refine=True)


def test_jordan_block_resolvent_equals_its_closed_form():
    a, n = -2.0 + 0.5j, 4
    A = a * np.eye(n) + np.diag(np.ones(n - 1), 1)  # one Jordan block: defective
    s = 2j * np.pi * np.geomspace(0.01, 100.0, 40)
    H = schur_resolvent(A, np.eye(n), np.eye(n), s)
    # (sI − A)⁻¹ of a Jordan block: entry (i, j) = (s − a)^−(j − i + 1) for j ≥ i.
    expected = np.zeros((s.size, n, n), dtype=complex)
    for i in range(n):
        for j in range(i, n):
            expected[:, i, j] = (s - a) ** -(j - i + 1)
    np.testing.assert_allclose(H, expected, rtol=1e-12, atol=1e-15)


def test_ill_conditioned_preview_loop_equals_one_lu_solve_per_frequency():
    car = Vehicle("full8")
    loop = design(Vehicle("full7"), "balanced", variant="preview", speed=20.0).close(car)  # with actuator lag
    rm = loop.road_matrices(["y8_ddot", "suspension1_travel"])
    assert np.linalg.cond(np.linalg.eig(rm.A)[1]) > 1e6  # the case the modal expansion would lose digits on
    s = 2j * np.pi * np.geomspace(0.05, 60.0, 300)
    n = rm.A.shape[0]
    X = np.linalg.solve(s[:, None, None] * np.eye(n) - rm.A, np.broadcast_to(rm.G.astype(complex), (s.size,) + rm.G.shape))
    expected = rm.C @ X
    H = schur_resolvent(rm.A, rm.G, rm.C, s)
    scale = np.abs(expected).max(axis=0)
    assert np.all(np.abs(H - expected) <= 1e-10 * scale + 1e-300)
