"""Checks the tests apply to solver outputs: is this the solution, and the right one?

A Riccati solution is measured by :func:`fullcar.linalg.riccati.riccati_residual`,
the measure :func:`fullcar.design.lqr.solve_lqr` applies to every solution it returns.
"""

from __future__ import annotations

import math

import numpy as np

from fullcar.linalg.riccati import RICCATI_TOLERANCE, riccati_residual


def assert_riccati_solution(A, B, Q, R, S, N=None) -> None:
    """S solves AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0 to :data:`RICCATI_TOLERANCE`,
    is symmetric, and is the stabilising solution (A − BK stable, K = R⁻¹(BᵀS + Nᵀ))."""
    A, B, Q, R, S = (np.asarray(x, dtype=float) for x in (A, B, Q, R, S))
    N = np.zeros(B.shape) if N is None else np.asarray(N, dtype=float)
    assert np.isfinite(S).all(), "the Riccati solution is not finite"
    K = np.linalg.solve(R, B.T @ S + N.T)
    relative = riccati_residual(A, B, Q, R, N, S, K)
    asymmetry = float(np.linalg.norm(S - S.T) / (np.linalg.norm(S) or 1.0))
    assert relative <= RICCATI_TOLERANCE and asymmetry <= RICCATI_TOLERANCE, (
        f"the Riccati solution has relative residual {relative:.2g} and asymmetry {asymmetry:.2g} "
        f"(allowed: {RICCATI_TOLERANCE:g})")
    poles = np.linalg.eigvals(A - B @ K)
    assert np.isfinite(poles).all() and poles.real.max() < 0, (
        f"the closed loop is not stable (largest real part of a pole {poles.real.max():.3g} 1/s): "
        "not the stabilising solution")


def assert_lyapunov_solution(A, Q, P) -> None:
    """P solves A P + P Aᵀ + Q = 0: relative residual ‖A P + P Aᵀ + Q‖ / (2‖A P‖ + ‖Q‖),
    asymmetry and negative variances all within :data:`RICCATI_TOLERANCE`."""
    A, Q, P = (np.asarray(x, dtype=float) for x in (A, Q, P))
    assert np.isfinite(P).all(), "the Lyapunov solution is not finite"
    residual = A @ P + P @ A.T + Q
    scale = 2 * np.linalg.norm(A @ P) + np.linalg.norm(Q) or 1.0
    relative = float(np.linalg.norm(residual) / scale)
    asymmetry = float(np.linalg.norm(P - P.T) / (np.linalg.norm(P) or 1.0))
    negative = float(-min(0.0, np.diag(P).min()) / (np.abs(np.diag(P)).max() or 1.0))
    assert math.isfinite(relative) and max(relative, asymmetry, negative) <= RICCATI_TOLERANCE, (
        f"the Lyapunov solution has relative residual {relative:.2g}, asymmetry {asymmetry:.2g} and negative "
        f"variance {negative:.2g} (allowed: {RICCATI_TOLERANCE:g})")
