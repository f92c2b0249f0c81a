"""The LQ problem with weights on named outputs, solved and checked.

For outputs z = C x + D u weighted by W = diag(q) and inputs by diag(r), the
cost ∫ zᵀWz + uᵀ diag(r) u dt is ∫ xᵀQx + 2xᵀNu + uᵀRu dt with Q = CᵀWC,
N = CᵀWD and R = diag(r) + DᵀWD. The gain u = −Kx is K = R⁻¹(BᵀS + Nᵀ), S
the stabilising solution of the Riccati equation
AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0 (:func:`fullcar.linalg.riccati.care`).
For a disturbance w entering as G w with intensity V, the same K is the
H2-optimal state feedback: the gain does not depend on G or V.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from fullcar.errors import InputError, NumericalError
from fullcar.linalg.riccati import RICCATI_TOLERANCE, care, exogenous_states, riccati_residual, split_care

__all__ = ["weighted_cost", "solve_lqr"]


def weighted_cost(C: np.ndarray, D: np.ndarray, q: np.ndarray, r: np.ndarray):
    """(Q, N, R) of the cost ∫ zᵀ diag(q) z + uᵀ diag(r) u dt, z = C x + D u; symmetrised.

    Parameters
    ----------
    C : ndarray, shape (p, n)
        Weighted outputs' rows on the state x.
    D : ndarray, shape (p, m)
        Weighted outputs' direct feedthrough of the inputs u.
    q : ndarray, shape (p,)
        Output weights, 1/(output unit)², >= 0.
    r : ndarray, shape (m,)
        Input weights, 1/(input unit)² (1/N² for forces), > 0.

    Returns
    -------
    Q : ndarray, shape (n, n)
        State weight CᵀWC, W = diag(q).
    N : ndarray, shape (n, m)
        Cross weight CᵀWD.
    R : ndarray, shape (m, m)
        Input weight diag(r) + DᵀWD.

    Examples
    --------
    An output z = x + u weighted by 2 and the input by 1: Q = 2, N = 2, R = 1 + 2.

    >>> import numpy as np
    >>> from fullcar.design.lqr import weighted_cost
    >>> Q, N, R = weighted_cost(np.array([[1.0]]), np.array([[1.0]]), np.array([2.0]), np.array([1.0]))
    >>> float(Q[0, 0]), float(N[0, 0]), float(R[0, 0])
    (2.0, 2.0, 3.0)
    """
    W = np.diag(q)
    Q = C.T @ W @ C
    R = np.diag(r) + D.T @ W @ D
    return (Q + Q.T) / 2, C.T @ W @ D, (R + R.T) / 2


def _matrices(A, B, Q, R, N) -> tuple[np.ndarray, ...]:
    """The five matrices as real float arrays, their shapes checked against A (n, n) and B (n, m)."""
    arrays = []
    for name, X in zip("ABQRN", (A, B, Q, R, N)):
        X = np.asarray(X)
        if X.dtype.kind not in "biuf":
            raise InputError(f"{name}: expected real numbers, got an array of dtype {X.dtype}")
        arrays.append(X.astype(float))
    A, B, Q, R, N = arrays
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise InputError(f"A: expected a non-empty square (n, n) matrix, got shape {A.shape}")
    n = A.shape[0]
    if B.ndim != 2 or B.shape[0] != n or B.shape[1] == 0:
        raise InputError(f"B: expected ({n}, m) with m >= 1, got {B.shape}")
    m = B.shape[1]
    for name, X, shape in (("Q", Q, (n, n)), ("R", R, (m, m)), ("N", N, (n, m))):
        if X.shape != shape:
            raise InputError(f"{name}: expected {shape}, got {X.shape}")
    return A, B, Q, R, N


def solve_lqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, N: np.ndarray):
    """(K, S, poles) of the LQ problem; raises an error naming what is wrong.

    Checks, in order: R positive definite, Q − N R⁻¹ Nᵀ positive semi-definite,
    a stabilising solution exists, and its Riccati residual is small relative
    to the equation's terms. Trailing states that no input reaches (a
    design's road model) are split off (:func:`fullcar.linalg.riccati.split_care`).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Dynamics ẋ = A x + B u, SI units (1/s).
    B : ndarray, shape (n, m)
        Input matrix (state units per input unit and s).
    Q : ndarray, shape (n, n)
        State weight, symmetric.
    R : ndarray, shape (m, m)
        Input weight, symmetric positive definite.
    N : ndarray, shape (n, m)
        Cross weight of the cost ∫ xᵀQx + 2xᵀNu + uᵀRu dt.

    Returns
    -------
    K : ndarray, shape (m, n)
        The optimal gain, u = −K x.
    S : ndarray, shape (n, n)
        The stabilising solution of the Riccati equation.
    poles : ndarray, shape (n,)
        Eigenvalues of A − B K, rad/s (all with negative real part).

    Raises
    ------
    InputError
        Wrong shapes, R not symmetric positive definite, Q not symmetric or
        Q − N R⁻¹ Nᵀ not positive semi-definite, or no stabilising solution.
    NumericalError
        Matrices that are not finite, or a solution that fails its residual
        check (:func:`fullcar.linalg.riccati.riccati_residual`).

    Examples
    --------
    The scalar problem ẋ = a x + b u has the closed form
    S = r (a + √(a² + b² q/r)) / b², K = S b / r and the pole −√(a² + b² q/r):
    with a = 1, b = 1, q = 3, r = 1, S = K = 3 and the pole is −2.

    >>> import numpy as np
    >>> from fullcar.design.lqr import solve_lqr
    >>> K, S, poles = solve_lqr(np.array([[1.0]]), np.array([[1.0]]), np.array([[3.0]]),
    ...                         np.array([[1.0]]), np.zeros((1, 1)))
    >>> round(float(K[0, 0]), 9), round(float(S[0, 0]), 9), round(float(poles[0].real), 9)
    (3.0, 3.0, -2.0)
    """
    A, B, Q, R, N = _matrices(A, B, Q, R, N)
    if not all(np.all(np.isfinite(X)) for X in (A, B, Q, R, N)):
        raise NumericalError("the design matrices are not all finite; check the model's parameters and the weights")
    for name, X in (("Q", Q), ("R", R)):
        if np.abs(X - X.T).max() > 1e-12 * max(float(np.abs(X).max()), 1e-300):
            raise InputError(f"{name}: the weight matrix must be symmetric; largest asymmetry "
                             f"{float(np.abs(X - X.T).max()):.3g}")
    try:
        chol = linalg.cholesky(R, lower=True, check_finite=False)
    except linalg.LinAlgError:
        raise InputError(f"R: the input weight matrix must be positive definite; eigenvalues "
                         f"{np.linalg.eigvalsh(R).round(12).tolist()}") from None
    NRi = linalg.cho_solve((chol, True), N.T).T
    reduced = Q - NRi @ N.T
    lowest = float(np.linalg.eigvalsh((reduced + reduced.T) / 2).min())
    if lowest < -1e-9 * max(1.0, float(np.abs(Q).max())):
        raise InputError(f"Q: the state weight (less its cross term) must be positive semi-definite; "
                         f"its lowest eigenvalue is {lowest:.3g}")
    k = exogenous_states(A, B)
    try:
        if 0 < k < A.shape[0]:  # every state exogenous (B = 0): the dense solve, K = 0
            S, K, poles = split_care(A, B, Q, R, N, k)
        else:
            S = care(A, B, Q, R, N)
            K = linalg.cho_solve((chol, True), B.T @ S + N.T)
            poles = None
    except (linalg.LinAlgError, ValueError) as exc:
        raise InputError(f"the design cannot be stabilised with these weights ({exc}); check that every "
                         "unstable or undamped mode is controllable and seen by the weights") from None
    residual = riccati_residual(A, B, Q, R, N, S, K)
    if not residual <= RICCATI_TOLERANCE:
        raise NumericalError(f"the Riccati solution failed its check (relative residual {residual:.2g} > "
                             f"{RICCATI_TOLERANCE:g}); the weights span too many orders of magnitude: bring the "
                             "reference values closer together")
    if poles is None:
        poles = np.linalg.eigvals(A - B @ K)
    if poles.real.max() >= 0:
        raise InputError(f"the design cannot be stabilised: a closed-loop pole at {poles[np.argmax(poles.real)]:.4g} rad/s")
    return K, S, poles
