"""The LQ problem with weights on named outputs, solved and checked.

For outputs z = C x + D u weighted by W = diag(q) and inputs by diag(r), the
cost ∫ zᵀWz + uᵀ diag(r) u dt is ∫ xᵀQx + 2xᵀNu + uᵀRu dt with Q = CᵀWC,
N = CᵀWD and R = diag(r) + DᵀWD. The gain u = −Kx is K = R⁻¹(BᵀS + Nᵀ), S
the stabilising solution of the Riccati equation
AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0 (SciPy's ``solve_continuous_are``).
For a disturbance w entering as G w with intensity V, the same K is the
H2-optimal state feedback: the gain does not depend on G or V.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from fullcar.errors import DesignError
from fullcar.validation import RICCATI_TOLERANCE

from .riccati import care, exogenous_states, split_care

__all__ = ["weighted_cost", "solve_lqr"]


def weighted_cost(C: np.ndarray, D: np.ndarray, q: np.ndarray, r: np.ndarray):
    """(Q, N, R) of the cost ∫ zᵀ diag(q) z + uᵀ diag(r) u, z = C x + D u; symmetrised."""
    W = np.diag(q)
    Q = C.T @ W @ C
    R = np.diag(r) + D.T @ W @ D
    return (Q + Q.T) / 2, C.T @ W @ D, (R + R.T) / 2


def solve_lqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, N: np.ndarray):
    """(K, S, poles) of the LQ problem; raises :class:`DesignError` naming what is wrong.

    Checks, in order: R positive definite, Q − N R⁻¹ Nᵀ positive semi-definite,
    a stabilising solution exists, and its Riccati residual is small relative
    to the equation's terms. Trailing states that no input reaches (a
    design's road model) are split off (:func:`fullcar.design.riccati.split_care`).
    """
    if not all(np.all(np.isfinite(X)) for X in (A, B, Q, R, N)):
        raise DesignError("the design matrices are not all finite; check the model's parameters and the weights")
    try:
        chol = linalg.cholesky(R, lower=True, check_finite=False)
    except linalg.LinAlgError:
        raise DesignError(f"R: the input weight matrix must be positive definite; eigenvalues "
                          f"{np.linalg.eigvalsh(R).round(12).tolist()}") from None
    NRi = linalg.cho_solve((chol, True), N.T).T
    reduced = Q - NRi @ N.T
    lowest = float(np.linalg.eigvalsh((reduced + reduced.T) / 2).min())
    if lowest < -1e-9 * max(1.0, float(np.abs(Q).max())):
        raise DesignError(f"Q: the state weight (less its cross term) must be positive semi-definite; "
                          f"its lowest eigenvalue is {lowest:.3g}")
    k = exogenous_states(A, B)
    try:
        if k:
            S, K, poles = split_care(A, B, Q, R, N, k)
        else:
            S = care(A, B, Q, R, N)
            K = linalg.cho_solve((chol, True), B.T @ S + N.T)
            poles = None
    except (linalg.LinAlgError, ValueError) as exc:
        raise DesignError(f"the design cannot be stabilised with these weights ({exc}); check that every "
                          "unstable or undamped mode is controllable and seen by the weights") from None
    residual = A.T @ S + S @ A - (S @ B + N) @ K + Q
    scale = max(float(np.abs(A.T @ S).max()), float(np.abs(Q).max()), 1e-300)
    if not np.all(np.isfinite(S)) or float(np.abs(residual).max()) > RICCATI_TOLERANCE * scale:
        raise DesignError(f"the Riccati solution failed its check (relative residual "
                          f"{float(np.abs(residual).max()) / scale:.2g} > {RICCATI_TOLERANCE:g}); the weights span "
                          "too many orders of magnitude: bring the reference values closer together")
    if poles is None:
        poles = np.linalg.eigvals(A - B @ K)
    if poles.real.max() >= 0:
        raise DesignError(f"the design cannot be stabilised: a closed-loop pole at {poles[np.argmax(poles.real)]:.4g} rad/s")
    return K, S, poles
