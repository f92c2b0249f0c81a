"""The continuous algebraic Riccati equation, and its split for states no input reaches.

:func:`care` solves it by Laub's Hamiltonian Schur method in a balanced basis,
then takes one Newton (Kleinman) step: a Lyapunov equation in the closed loop
that corrects the Schur solution's rounding. On the 18-state designs of a
sweep this is about twice as fast as ``scipy.linalg.solve_continuous_are``
(whose extended-pencil QZ is built for ill-conditioned weights), and its
residual is smaller; the two agree to about 10⁻¹² relative
(tests/linalg/test_linalg_solvers.py). Weights spanning ten or more decades can
defeat the Hamiltonian's Schur form: then SciPy's solver is tried too.
:func:`fullcar.design.lqr.solve_lqr` checks every solution it returns by
:func:`riccati_residual`, the one measure of how well S solves the equation.

:func:`split_care` solves designs whose trailing states (road-model states)
no input reaches and nothing else drives: with A = [[A11, A12], [0, A22]],
B = [B1; 0], the solution's leading block S11 is the Riccati solution of
(A11, B1) alone, and S12, S22 follow from a Sylvester and a Lyapunov equation
in A22, whose Schur form is computed once per distinct A22 (a sweep's
road model). The Hamiltonian of a Padé-preview design has 68 rows, its
split problem 36.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
from scipy import linalg

from fullcar.linalg.sylvester import lyapunov, schur, sylvester

__all__ = ["care", "split_care", "exogenous_states", "riccati_residual", "RICCATI_TOLERANCE"]

#: Largest :func:`riccati_residual` accepted from a Riccati solver.
RICCATI_TOLERANCE = 1e-6


def care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, N: np.ndarray) -> np.ndarray:
    """S of AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0, the stabilising solution.

    With Ā = A − BR⁻¹Nᵀ, G = BR⁻¹Bᵀ and Q̄ = Q − NR⁻¹Nᵀ, the stable invariant
    subspace [U₁; U₂] of the Hamiltonian [[Ā, −G], [−Q̄, −Āᵀ]] gives
    S = U₂U₁⁻¹ (Laub, 1979). The states are first scaled by a diagonal of
    powers of two (LAPACK ``gebal`` on |Ā| + |G| + |Q̄|), a similarity that
    keeps the Hamiltonian structure; a design's states span metres, radians
    and newtons. One Newton step, (A − BK)ᵀΔS + ΔS(A − BK) = −Res(S), then
    removes the Schur solution's rounding (measured: residuals from 10⁻⁸ to
    10⁻¹⁶ of the equation's terms). When that fails, or leaves a residual
    above 10⁻¹² of max(|SA|, |Q|) (weights spanning ten or more decades),
    ``scipy.linalg.solve_continuous_are``'s extended pencil is tried too and
    the solution with the smaller residual is kept.

    Parameters
    ----------
    A : ndarray (n, n)
        System matrix.
    B : ndarray (n, m)
        Input matrix.
    Q : ndarray (n, n)
        Symmetric.
    R : ndarray (m, m)
        Symmetric positive definite.
    N : ndarray (n, m)
        Cross weight.

    Returns
    -------
    ndarray (n, n)
        The stabilising solution, symmetric. Raises ``scipy.linalg.LinAlgError``
        when neither method finds one (eigenvalues on the imaginary axis: the
        problem is not stabilisable or not detectable).

    Examples
    --------
    ẋ = u with J = ∫ q x² + r u² dt has S = √(qr):

    >>> import numpy as np
    >>> S = care(np.zeros((1, 1)), np.ones((1, 1)), 4 * np.eye(1), 0.25 * np.eye(1), np.zeros((1, 1)))
    >>> round(float(S[0, 0]), 12)
    1.0
    """
    try:
        S = _hamiltonian_care(A, B, Q, R, N)
    except linalg.LinAlgError:
        S = None
    ours = np.inf if S is None else riccati_residual(A, B, Q, R, N, S)
    if ours > 1e-12:
        # Weights spanning many decades can defeat the Hamiltonian's Schur form before they defeat
        # the extended pencil: then the solution with the smaller residual is kept.
        try:
            S0 = linalg.solve_continuous_are(A, B, Q, R, s=N)
        except (linalg.LinAlgError, ValueError):
            if S is None:
                raise
        else:
            if riccati_residual(A, B, Q, R, N, S0) < ours:
                S = S0
    return S


def _residual(A, B, Q, N, S, K) -> tuple[np.ndarray, np.ndarray]:
    """(AᵀS + SA − (SB + N)K + Q, SA), with K = R⁻¹(BᵀS + Nᵀ)."""
    SA = S @ A
    return SA.T + SA - (S @ B + N) @ K + Q, SA


def riccati_residual(A, B, Q, R, N, S, K=None) -> float:
    """How far S is from solving AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0, relative to the equation's terms.

    The largest entry of the residual AᵀS + SA − (SB + N)K + Q, with
    K = R⁻¹(BᵀS + Nᵀ), over the largest entry of SA or Q.

    Parameters
    ----------
    A, B, Q, R, N : ndarray
        As :func:`care`.
    S : ndarray (n, n)
        A solution to be measured.
    K : ndarray (m, n), optional
        The gain R⁻¹(BᵀS + Nᵀ) if the caller has it; computed otherwise.

    Returns
    -------
    float
        The relative residual; infinite when the residual is not finite.
        Solutions are accepted up to :data:`RICCATI_TOLERANCE`.

    Examples
    --------
    ẋ = x + u with q = 3, r = 1: S = 3 solves 2S − S² + 3 = 0; S = 3.03 leaves
    −0.1209 against SA = 3.03:

    >>> import numpy as np
    >>> A = B = R = np.ones((1, 1)); Q, N = 3 * np.ones((1, 1)), np.zeros((1, 1))
    >>> float(riccati_residual(A, B, Q, R, N, 3 * np.ones((1, 1))))
    0.0
    >>> round(float(riccati_residual(A, B, Q, R, N, 3.03 * np.ones((1, 1)))), 4)
    0.0399
    """
    K = np.linalg.solve(R, B.T @ S + N.T) if K is None else K
    residual, SA = _residual(A, B, Q, N, S, K)
    scale = max(float(np.abs(SA).max()), float(np.abs(Q).max()), 1e-300)
    return float(np.abs(residual).max()) / scale if np.all(np.isfinite(residual)) else np.inf


def _hamiltonian_care(A, B, Q, R, N) -> np.ndarray:
    """Laub's method in a balanced basis and one Newton step (see :func:`care`)."""
    n = A.shape[0]
    chol = linalg.cho_factor(R, lower=True, check_finite=False)
    solved = linalg.cho_solve(chol, np.hstack([B.T, N.T]), check_finite=False)
    RiBt, RiNt = solved[:, :n], solved[:, n:]
    Ab, G, Qb = A - B @ RiNt, B @ RiBt, Q - N @ RiNt
    d = linalg.matrix_balance(np.abs(Ab) + np.abs(G) + np.abs(Qb), permute=False, separate=True)[1][0]
    outer = d[:, None] * d[None, :]
    # x = D x̃: Ã = D⁻¹ĀD, G̃ = D⁻¹GD⁻¹, Q̃ = DQ̄D, and S = D⁻¹S̃D⁻¹.
    At, Gt, Qt = Ab * (d[None, :] / d[:, None]), G / outer, Qb * outer
    H = np.block([[At, -(Gt + Gt.T) / 2], [-(Qt + Qt.T) / 2, -At.T]])
    _, Z, stable = linalg.schur(H, output="real", sort="lhp", check_finite=False)
    if stable != n:
        raise linalg.LinAlgError(f"the Hamiltonian has {stable} stable eigenvalues, not {n}: eigenvalues on the "
                                 "imaginary axis (not stabilisable or not detectable)")
    U1, U2 = Z[:n, :n], Z[n:, :n]
    with warnings.catch_warnings():  # a singular U₁ is reported below, as one error
        warnings.simplefilter("ignore", linalg.LinAlgWarning)
        lu = linalg.lu_factor(U1.T, check_finite=False)
    if not np.all(np.isfinite(lu[0])) or np.abs(np.diag(lu[0])).min() <= np.spacing(1.0) * np.abs(lu[0]).max():
        raise linalg.LinAlgError("the stable invariant subspace has a singular first block: no finite solution")
    S = linalg.lu_solve(lu, U2.T, check_finite=False).T / outer
    S = (S + S.T) / 2
    K = linalg.cho_solve(chol, B.T @ S + N.T, check_finite=False)
    residual, _ = _residual(A, B, Q, N, S, K)
    S = S + lyapunov(schur((A - B @ K).T), -(residual + residual.T) / 2)
    return (S + S.T) / 2


def exogenous_states(A: np.ndarray, B: np.ndarray) -> int:
    """How many trailing states no input reaches and only each other drive.

    Parameters
    ----------
    A, B : ndarray
        As :func:`care`.

    Returns
    -------
    int
        The largest k with B = [B1; 0] and A = [[A11, A12], [0, A22]], A22 (k, k)
        (exact zeros, as the design matrices are assembled).

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[-1.0, 1.0, 0.5], [0.0, -2.0, 1.0], [0.0, 0.0, -3.0]])
    >>> exogenous_states(A, np.array([[1.0], [0.0], [0.0]]))
    2
    """
    n = A.shape[0]
    reached = np.flatnonzero(np.any(B != 0, axis=1))
    k = n - (int(reached[-1]) + 1 if reached.size else 0)
    while k > 0 and np.any(A[n - k:, :n - k]):
        driven = np.flatnonzero(np.any(A[n - k:, :n - k] != 0, axis=1))
        k -= int(driven[-1]) + 1
    return max(k, 0)


@functools.lru_cache(maxsize=32)
def _exogenous_factors(shape: tuple, data: bytes):
    """(d, Schur form of D⁻¹A22D, eigenvalues) of the exogenous block A22, given by its bytes.

    A sweep's designs share their road model, so this runs once per road model.
    """
    A = np.frombuffer(data).reshape(shape)
    d = linalg.matrix_balance(A, permute=False, separate=True)[1][0]
    return d, schur(A * (d[None, :] / d[:, None])), np.linalg.eigvals(A)


def split_care(A, B, Q, R, N, k: int):
    """The Riccati solution, gain and closed-loop poles of a problem whose last ``k`` states are exogenous.

    The Sylvester and Lyapunov steps are solved in a balanced basis (LAPACK
    ``gebal``, powers of two): the closed loop's states span metres, radians
    and newtons, and unbalanced, S12 loses up to six digits to the rounding
    of the large entries of A11 − B1K1.

    Parameters
    ----------
    A, B, Q, R, N : ndarray
        As :func:`care`, with :func:`exogenous_states` (A, B) ≥ ``k``.
    k : int
        The exogenous states, the last ``k``.

    Returns
    -------
    S : ndarray (n, n)
        The stabilising solution.
    K : ndarray (m, n)
        R⁻¹(BᵀS + Nᵀ).
    poles : ndarray (n,)
        Eigenvalues of A − BK: those of A11 − B1K1, then those of A22 (rad/s).
        Raises ``scipy.linalg.LinAlgError`` when A22 is not asymptotically
        stable (then no stabilising solution exists), or as :func:`care`.

    Examples
    --------
    Against SciPy's dense solution, for a state x driven by a stable road state z:

    >>> import numpy as np
    >>> from scipy import linalg
    >>> A = np.array([[0.0, 1.0], [0.0, -2.0]]); B = np.array([[1.0], [0.0]])
    >>> Q, R, N = np.diag([1.0, 0.0]), np.eye(1), np.zeros((2, 1))
    >>> S, K, poles = split_care(A, B, Q, R, N, 1)
    >>> bool(np.allclose(S, linalg.solve_continuous_are(A, B, Q, R)))
    True
    """
    n = A.shape[0] - k
    A11, A12, A22 = A[:n, :n], A[:n, n:], np.ascontiguousarray(A[n:, n:])
    B1 = B[:n]
    d2, a22, lam22 = _exogenous_factors(A22.shape, A22.tobytes())
    if lam22.real.max() >= 0:
        raise linalg.LinAlgError(f"an eigenvalue {lam22[np.argmax(lam22.real)]:.4g} of the states no input reaches "
                                 "is not in the open left half-plane")
    chol = linalg.cho_factor(R, lower=True)
    S11 = care(A11, B1, Q[:n, :n], R, N[:n])
    K1 = linalg.cho_solve(chol, B1.T @ S11 + N[:n].T)
    A_cl = A11 - B1 @ K1
    # The basis x = D x̃: Ã = D⁻¹AD, S̃ = DSD; D1 from the loop with its coupling to the (balanced) road block.
    coupled = np.zeros((n + k, n + k))
    coupled[:n, :n], coupled[:n, n:], coupled[n:, n:] = A_cl, A12 * d2[None, :], a22.Z @ a22.T @ a22.Z.T
    d1 = linalg.matrix_balance(coupled, permute=False, separate=True)[1][0][:n]
    a11 = schur(A_cl * (d1[None, :] / d1[:, None]))
    outer = d1[:, None] * d2[None, :]
    # (A11 − B1K1)ᵀ S12 + S12 A22 + (S11 A12 + Q12 − K1ᵀ N2ᵀ) = 0, for S̃12 = D1 S12 D2
    S12 = sylvester(a11, a22, -(S11 @ A12 + Q[:n, n:] - K1.T @ N[n:].T) * outer, trans_a=True) / outer
    K2 = linalg.cho_solve(chol, B1.T @ S12 + N[n:].T)
    # A22ᵀ S22 + S22 A22 + (A12ᵀ S12 + S12ᵀ A12 − K2ᵀ R K2 + Q22) = 0, for S̃22 = D2 S22 D2
    C22 = A12.T @ S12
    outer = d2[:, None] * d2[None, :]
    S22 = sylvester(a22, a22, -(C22 + C22.T - K2.T @ R @ K2 + Q[n:, n:]) * outer, trans_a=True) / outer
    S = np.block([[S11, S12], [S12.T, (S22 + S22.T) / 2]])
    poles = np.concatenate([np.linalg.eigvals(A_cl), lam22])
    return S, np.hstack([K1, K2]), poles
