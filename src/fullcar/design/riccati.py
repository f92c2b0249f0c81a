"""The continuous algebraic Riccati equation: SciPy's method, and its split for states no input reaches.

:func:`care` is the algorithm of ``scipy.linalg.solve_continuous_are`` (Arnold
and Laub's extended pencil, balanced, deflated by a QR step, ordered by QZ;
the same LAPACK calls in the same order) for real matrices, without that
function's per-call argument checks and wrappers, which on the 18-state
designs of a sweep cost as much as its QZ step: the matrices here are built by
fullcar, and :func:`fullcar.design.lqr.solve_lqr` checks the solution itself.

:func:`split_care` solves designs whose trailing states (road-model states)
no input reaches and nothing else drives: with A = [[A11, A12], [0, A22]],
B = [B1; 0], the solution's leading block S11 is the Riccati solution of
(A11, B1) alone, and S12, S22 follow from a Sylvester and a Lyapunov equation
in A22, whose Schur form is computed once per distinct A22 (a sweep's
road model). The dense pencil of a Padé-preview design has 68 rows, its
split problem 36.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import linalg
from scipy.linalg import lapack

from fullcar.analysis.sylvester import balance, schur, sylvester

__all__ = ["care", "split_care", "exogenous_states"]


_LAPACK = dict(zip(("gges", "tgsen", "gebal", "geqrf", "orgqr", "trcon"),
                   lapack.get_lapack_funcs(("gges", "tgsen", "gebal", "geqrf", "orgqr", "trcon"),
                                           (np.zeros((1, 1)),))))


@functools.lru_cache(maxsize=64)
def _lwork(name: str, *shape: int) -> int:
    """LAPACK's optimal workspace for ``name`` on this shape (the query SciPy makes on every call)."""
    f = _LAPACK[name]
    if name == "gges":
        result = f(lambda *x: None, np.eye(shape[0]), np.eye(shape[0]), lwork=-1)
    elif name == "geqrf":
        result = f(np.zeros(shape), lwork=-1)
    else:  # orgqr: of an (m, m) matrix from n reflectors
        result = f(np.zeros((shape[0], shape[0])), np.zeros(shape[1]), lwork=-1)
    return int(result[-2][0].real)


def _ordered_qz(H: np.ndarray, J: np.ndarray) -> np.ndarray:
    """Z of the real QZ form of (H, J) with the left-half-plane eigenvalues first (``scipy.linalg.ordqz``).

    Only Z is needed, so the left Schur vectors are neither formed (dgges)
    nor updated (dtgsen): the same rotations, so the same Z.
    """
    n = H.shape[0]
    AA, BB, _, alphar, alphai, beta, _, Z, _, info = _LAPACK["gges"](
        lambda *x: None, H, J, jobvsl=0, lwork=_lwork("gges", n), overwrite_a=True, overwrite_b=True, sort_t=0)
    if info != 0:
        raise linalg.LinAlgError(f"the QZ iteration failed (dgges info {info})")
    alpha = alphar + alphai * 1.0j
    select = np.zeros(n, dtype=bool)
    nonzero = beta != 0
    select[nonzero] = np.real(alpha[nonzero] / beta[nonzero]) < 0.0
    *_, Z, _, _, _, _, info = _LAPACK["tgsen"](select, AA, BB, np.empty((n, n)), Z, ijob=0, wantq=0,
                                               lwork=4 * n + 16, liwork=1, overwrite_a=True, overwrite_b=True)
    if info != 0:
        raise linalg.LinAlgError("reordering the QZ form failed: the pencil is too ill-conditioned")
    return Z


def _full_q(X: np.ndarray) -> np.ndarray:
    """The full orthogonal factor Q (m, m) of X (m, n) = QR (``scipy.linalg.qr``: dgeqrf then dorgqr)."""
    m, n = X.shape
    qr, tau, _, info = _LAPACK["geqrf"](X, lwork=_lwork("geqrf", m, n))
    Q = np.empty((m, m))
    Q[:, :n] = qr
    Q, _, info2 = _LAPACK["orgqr"](Q, tau, lwork=_lwork("orgqr", m, n), overwrite_a=1)
    if info or info2:
        raise linalg.LinAlgError("the QR factorisation of the pencil failed")
    return Q


def care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, N: np.ndarray) -> np.ndarray:
    """S of AᵀS + SA − (SB + N)R⁻¹(BᵀS + Nᵀ) + Q = 0, as ``solve_continuous_are(A, B, Q, R, s=N)``.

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
        where SciPy does: no finite solution, or eigenvalues of the pencil too
        close to the imaginary axis.

    Examples
    --------
    ẋ = u with J = ∫ q x² + r u² dt has S = √(qr):

    >>> import numpy as np
    >>> S = care(np.zeros((1, 1)), np.ones((1, 1)), 4 * np.eye(1), 0.25 * np.eye(1), np.zeros((1, 1)))
    >>> round(float(S[0, 0]), 12)
    1.0
    """
    m, n = B.shape  # SciPy's names: m states, n inputs
    H = np.zeros((2 * m + n, 2 * m + n))
    H[:m, :m] = A
    H[:m, 2 * m:] = B
    H[m:2 * m, :m] = -Q
    H[m:2 * m, m:2 * m] = -A.T
    H[m:2 * m, 2 * m:] = -N
    H[2 * m:, :m] = N.T
    H[2 * m:, m:2 * m] = B.T
    H[2 * m:, 2 * m:] = R
    J = np.zeros_like(H)
    J[:2 * m, :2 * m] = np.eye(2 * m)
    # Balancing that keeps the symplectic structure (Benner): diag(D, D⁻¹, ·), powers of two.
    M = np.abs(H) + np.abs(J)
    np.fill_diagonal(M, 0.0)
    sca = _LAPACK["gebal"](M, scale=1, permute=0)[3]
    if np.any(sca != 1.0):  # powers of two: SciPy's allclose(sca, 1) is exact equality
        sca = np.log2(sca)
        s = np.round((sca[m:2 * m] - sca[:m]) / 2)
        sca = 2 ** np.r_[s, -s, sca[2 * m:]]
        elwisescale = sca[:, None] * np.reciprocal(sca)
        H *= elwisescale
        J *= elwisescale
    # Deflate the pencil to 2m × 2m.
    q = _full_q(H[:, -n:])
    H = q[:, n:].T.dot(H[:, :2 * m])
    J = q[:2 * m, n:].T.dot(J[:2 * m, :2 * m])
    u = _ordered_qz(H, J)
    u00, u10 = u[:m, :m], u[m:, :m]
    up, ul, uu = linalg.lu(u00, check_finite=False)
    # SciPy tests 1/cond₂(U) < ε; LAPACK's estimate of 1/cond₁ of the triangle is the same test, cheaper.
    rcond, info = _LAPACK["trcon"](uu, norm="1", uplo="U", diag="N")
    if info != 0 or not rcond >= np.spacing(1.0):
        raise linalg.LinAlgError("Failed to find a finite solution.")
    x = linalg.solve_triangular(ul.T, linalg.solve_triangular(uu.T, u10.T, lower=True, check_finite=False),
                                unit_diagonal=True, check_finite=False).T.dot(up.T)
    x *= sca[:m, None] * sca[:m]
    u_sym = u00.T.dot(u10)
    n_u_sym = np.linalg.norm(u_sym, 1)
    u_sym = u_sym - u_sym.T
    if np.linalg.norm(u_sym, 1) > max(np.spacing(1000.0), 0.1 * n_u_sym):
        raise linalg.LinAlgError("The associated Hamiltonian pencil has eigenvalues too close to the imaginary axis")
    return (x + x.T) / 2


def exogenous_states(A: np.ndarray, B: np.ndarray) -> int:
    """How many trailing states no input reaches and only each other drive.

    Parameters
    ----------
    A : ndarray (n, n)
        System matrix.
    B : ndarray (n, m)
        Input matrix.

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
    d = balance(A)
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
    d1 = balance(coupled)[:n]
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
