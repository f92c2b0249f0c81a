"""Transfer matrices C (sI − A)⁻¹ B + D at many frequencies: one modal product, or a Schur-form solve.

For ż = A z + (B + s B_s) u, y = C z + (D + s D_s) u (the s-proportional
parts are a road's rate inputs; leave them out for an ordinary system),

    H(s) = C (sI − A)⁻¹ (B + s B_s) + D + s D_s.

With A = V Λ V⁻¹ (one eigendecomposition) and s(sI − A)⁻¹ = I + A(sI − A)⁻¹,

    H(s) = Σ_k R_k / (s − λ_k) + (D + C B_s) + s D_s,
    R_k = (C V)_k ((V⁻¹B)_k + λ_k (V⁻¹B_s)_k),

so all F frequencies are one complex product of (F, n + 2) by (n + 2, p·k):
the constant and the s-proportional terms ride along as two more columns
(broadcasting them onto (F, p, k) separately costs more than the product).

Two errors bound its accuracy:

* the rounding of the sum, which grows with the condition number κ(V) of the
  eigenvector matrix (about κ·ε relative to the response's peak). Above
  :data:`MODAL_CONDITION_LIMIT` = 10⁶, where that bound passes 10⁻¹⁰,
  :func:`transfer` falls back to solving (sI − A) X = B in the balanced
  complex Schur form of A (:func:`schur_resolvent`, a unitary basis), which
  has no such amplification (defective and near-defective A), checked
  against LU solves at three frequencies (batched LU solves everywhere when
  they differ by more than :data:`CHECK_TOLERANCE` of the peak);
* the eigendecomposition's own backward error, ε‖A‖ in a norm that mixes
  A's scales. A loop with a Kalman estimator is graded (‖A‖ ≈ 10⁷ with poles
  at 10⁻² rad/s): its slow modes' residues lose digits, 2·10⁻⁹ of the peak
  at 0.01 Hz where LU solves, frequency by frequency, keep 6·10⁻¹¹.

``refine=True`` (what the loop margins use) deals with the second: A is
balanced first by an exact power-of-two diagonal similarity (κ(V) is then
the one of the coordinates the sum is taken in), V⁻¹B takes one step of
refinement, and the expansion is corrected to first order in the computed
decomposition's residual: with P = V⁻¹(A V − V Λ),
(sI − A)⁻¹ = V (Δ + Δ P Δ + …) V⁻¹, Δ = (sI − Λ)⁻¹; the Δ P Δ term costs one
(n × n) by (n × F·k) product. On that loop the result is closer to a
40-digit reference than the LU solves are (6·10⁻¹² against 6·10⁻¹¹). The
first-order term holds while the decomposition's error is small, which no
cheap bound tells: ``method="auto"`` checks the result against those solves at
both ends of the grid and where the correction is largest, and takes the
solves everywhere when they differ by more than :data:`CHECK_TOLERANCE`
(10⁻¹⁰) of the peak (the "balanced" scheme's LQG loop broken at both the
plant and the estimator, 76 states, takes them).

Measured on one thread (52 states, 4 inputs and outputs, 2000 frequencies):
the modal product takes about 4 ms, with ``refine`` about 30 ms, batched LU
solves 200–370 ms.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import linalg

__all__ = ["MODAL_CONDITION_LIMIT", "CHECK_TOLERANCE", "METHODS", "Transfer", "schur_resolvent", "transfer"]

#: κ(V) above which :func:`transfer`'s modal expansion gives way to batched solves.
MODAL_CONDITION_LIMIT = 1e6
#: Peak-relative agreement with Schur-form solves that :func:`transfer` with ``refine`` checks (see the module).
CHECK_TOLERANCE = 1e-10
#: ``method`` of :func:`transfer`: "auto" is modal unless κ(V) > :data:`MODAL_CONDITION_LIMIT`.
METHODS = ("auto", "modal", "solve")


class Transfer(NamedTuple):
    """H at each frequency, how it was computed and κ(V).

    Attributes
    ----------
    response : ndarray, shape (F, p, k), complex
        H(s) at each s, in C's unit per B's.
    method : {"modal", "solve"}
        The modal expansion or the batched solves (see the module).
    condition : float
        κ(V) of A's eigenvector matrix, 2-norm (1 for an empty A).

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.linalg.resolvent import transfer
    >>> H = transfer([[-1.0]], [[1.0]], [[1.0]], [[0.0]], [0.0, 1j])
    >>> H.response[:, 0, 0].round(3).tolist(), H.method, H.condition
    ([(1+0j), (0.5-0.5j)], 'modal', 1.0)
    """

    response: np.ndarray
    method: str
    condition: float


def _modal(A, lam, V, B, C, D, s, B_s, D_s, refine):
    k = B.shape[1]
    W = np.linalg.solve(V, B if B_s is None else np.hstack([B, B_s]))
    CV = C @ V
    if refine:
        W = W - np.linalg.solve(V, V @ W - B)
    if B_s is None:
        residue_inputs, constant = W, D.astype(complex)
    else:
        residue_inputs, constant = W[:, :k] + lam[:, None] * W[:, k:], D + C @ B_s
    residues = CV.T[:, :, None] * residue_inputs[:, None, :]  # (n, p, k)
    n, p, _ = residues.shape
    poles = 1.0 / (s[:, None] - lam[None, :])
    rows = [residues.reshape(n, p * k), constant.reshape(1, p * k)]
    basis = [poles, np.ones((s.size, 1))]
    if D_s is not None and np.any(D_s):
        rows.append(D_s.reshape(1, p * k))
        basis.append(s[:, None])
    H = (np.hstack(basis) @ np.vstack(rows).astype(complex)).reshape(s.size, p, k)
    if not (refine and n):
        return H, None
    # With A V = V (Λ + P), P = V⁻¹(A V − V Λ) the computed decomposition's residual, to first
    # order (sI − A)⁻¹ = V (Δ + Δ P Δ) V⁻¹, Δ = (sI − Λ)⁻¹: the Δ P Δ term, one (n × n) by (n × F·k) product.
    P = np.linalg.solve(V, A @ V - V * lam)
    along = 1.0 / (s[None, :] - lam[:, None])  # Δ as (n, F): the products below then run on contiguous rows
    Y = (along[:, :, None] * W[:, None, :]).reshape(n, s.size * k)
    Z = along[:, :, None] * (P @ Y).reshape(n, s.size, k)
    correction = (CV @ Z.reshape(n, s.size * k)).reshape(p, s.size, k).transpose(1, 0, 2)
    return H + correction, np.abs(correction).max(axis=(1, 2))


def _lu(A, G, C, s):
    n = A.shape[0]
    X = np.linalg.solve(s[:, None, None] * np.eye(n)[None] - A[None],
                        np.broadcast_to(G.astype(complex), (s.size,) + G.shape))
    return C @ X


def _solve(A, B, C, D, s, B_s, D_s):
    k = B.shape[1]
    G = B if B_s is None else np.hstack([B, B_s])
    CX = schur_resolvent(A, G, C, s)
    # A graded A (a Kalman loop) leaves the Schur form a backward error of ε‖A‖ that LU solves, frequency by
    # frequency, do not have: checked at the grid's ends and middle, else LU solves everywhere.
    at = np.unique([0, s.size // 2, s.size - 1]) if s.size else np.zeros(0, int)
    if at.size and np.abs(CX[at] - _lu(A, G, C, s[at])).max() > CHECK_TOLERANCE * max(np.abs(CX).max(), 1e-300):
        CX = _lu(A, G, C, s)
    if B_s is None:
        return CX + D[None]
    H = CX + np.hstack([D, np.zeros_like(D) if D_s is None else D_s])[None]
    return H[:, :, :k] + s[:, None, None] * H[:, :, k:]


def schur_resolvent(A, B, C, s) -> np.ndarray:
    """C (s_k I − A)⁻¹ B for every s_k, by back-substitution in the balanced complex Schur form of A.

    A is balanced first (a diagonal similarity by powers of two,
    ``scipy.linalg.matrix_balance``): a loop's states span ten decades of
    scale, and without it the back-substitution lost six digits against an
    LU solve on such a loop. With A = Z T Zᴴ, (sI − T) Y = Zᴴ B is solved row
    by row for all frequencies and columns at once (row i: one product of
    T's row with the rows already solved, an (n − i)-by-(F·k) matrix): n small
    BLAS calls instead of F LU factorisations of n × n (measured on one
    thread, n = 36, k = 8, F = 1500: about 20 ms against 100 ms for a batched
    ``numpy.linalg.solve``).

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix.
    B : array_like, shape (n, k)
        Input matrix.
    C : array_like, shape (p, n)
        Output matrix.
    s : array_like, shape (F,)
        Complex frequencies (i2πf with f in Hz), none an eigenvalue of A.

    Returns
    -------
    ndarray, shape (F, p, k), complex
        The transfer matrix at each s.

    Examples
    --------
    A nearly defective matrix (κ(V) ≈ 10¹⁰, no usable eigenbasis), against one LU solve per frequency:

    >>> import numpy as np
    >>> from fullcar.linalg.resolvent import schur_resolvent
    >>> A = np.array([[-1.0, 1e4], [0.0, -1.0 - 1e-6]])
    >>> B, C, s = np.eye(2), np.eye(2), 2j * np.pi * np.array([0.1, 1.0])
    >>> H = schur_resolvent(A, B, C, s)
    >>> expected = np.linalg.solve(s[:, None, None] * np.eye(2) - A, np.broadcast_to(B, (2, 2, 2)))
    >>> H.shape, bool(np.allclose(H, expected, rtol=1e-12, atol=0))
    ((2, 2, 2), True)
    """
    A, B, C = (np.asarray(M) for M in (A, B, C))
    s = np.asarray(s, dtype=complex).ravel()
    n, k = B.shape
    if n == 0:
        return np.zeros((s.size, C.shape[0], k), dtype=complex)
    balanced, (scale, _) = linalg.matrix_balance(A, permute=False, separate=True)
    T, Z = linalg.schur(balanced.astype(complex), output="complex", check_finite=False)
    rhs = Z.conj().T @ (B / scale[:, None])
    F = s.size
    Y = np.empty((n, F, k), dtype=complex)
    flat = Y.reshape(n, F * k)
    pivots = s[None, :] - np.diag(T)[:, None]  # (n, F)
    for i in range(n - 1, -1, -1):
        Y[i] = rhs[i][None, :]
        if i < n - 1:
            Y[i] += (T[i, i + 1:] @ flat[i + 1:]).reshape(F, k)
        Y[i] /= pivots[i][:, None]
    H = ((C * scale[None, :]) @ Z) @ flat  # (p, F·k)
    return np.ascontiguousarray(H.reshape(C.shape[0], F, k).transpose(1, 0, 2))


def transfer(A, B, C, D, s, *, B_s=None, D_s=None, method: str = "auto", refine: bool = False) -> Transfer:
    """H(s) = C (sI − A)⁻¹ (B + s B_s) + D + s D_s at each complex ``s`` (see the module).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix, 1/s.
    B : ndarray, shape (n, k)
        Input matrix.
    C : ndarray, shape (p, n)
        Output matrix.
    D : ndarray, shape (p, k)
        Feedthrough.
    s : ndarray, shape (F,), complex
        Laplace variable, rad/s (i2πf on the imaginary axis).
    B_s, D_s : ndarray, optional
        Input and feedthrough of the inputs' rates (shapes of B and D), e.g.
        a road's ṙ columns; default none.
    method : {"auto", "modal", "solve"}
        "auto": modal unless κ(V) > :data:`MODAL_CONDITION_LIMIT`.
    refine : bool
        Balance A, correct the modal expansion to first order in the
        eigendecomposition's residual A V − V Λ and (with ``method="auto"``)
        check it against Schur-form solves at a few frequencies (see the module); not
        with ``B_s``.

    Returns
    -------
    Transfer
        ``response`` (F, p, k), the ``method`` used and κ(V).

    Raises
    ------
    InputError
        ``refine`` with ``B_s``.

    Examples
    --------
    A mass on a spring and damper, force to position, against the closed form
    1 / (m s² + c s + k):

    >>> import numpy as np
    >>> from fullcar.linalg.resolvent import transfer
    >>> m, c, k = 2.0, 3.0, 50.0
    >>> A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    >>> s = 2j * np.pi * np.array([0.1, 1.0, 10.0])
    >>> H = transfer(A, [[0.0], [1 / m]], [[1.0, 0.0]], [[0.0]], s)
    >>> H.method, bool(np.allclose(H.response[:, 0, 0], 1 / (m * s**2 + c * s + k), rtol=1e-13, atol=0))
    ('modal', True)
    """
    if refine and B_s is not None:
        from fullcar.errors import InputError

        raise InputError("refine: the first-order correction is for B only; give B_s=None (got a B_s) or "
                         "refine=False")
    A, B, C, D = (np.asarray(x, dtype=float) for x in (A, B, C, D))
    B_s = None if B_s is None else np.asarray(B_s, dtype=float)
    D_s = None if D_s is None else np.asarray(D_s, dtype=float)
    s = np.asarray(s, dtype=complex)
    A_m, B_m, C_m = A, B, C
    if refine and A.size:
        # Powers of two: the similarity is exact, and κ(V) is the one of the coordinates the sum is taken in.
        A_m, (scale, _) = linalg.matrix_balance(A, permute=False, separate=True)
        B_m, C_m = B / scale[:, None], C * scale[None, :]
    lam, V = np.linalg.eig(A_m)
    condition = float(np.linalg.cond(V)) if A.size else 1.0
    use = method if method != "auto" else ("modal" if condition <= MODAL_CONDITION_LIMIT else "solve")
    if use == "modal":
        H, correction = _modal(A_m, lam, V, B_m, C_m, D, s, B_s, D_s, refine)
        if correction is not None and method == "auto" and s.size:
            # The first-order correction holds while the decomposition's error is small; checked against Schur-form
            # solves where it is largest and at both ends of the grid, else solves everywhere.
            at = np.unique([0, s.size - 1, int(np.argmax(correction))])
            check = _solve(A, B, C, D, s[at], None, None)
            if np.abs(H[at] - check).max() > CHECK_TOLERANCE * max(np.abs(H).max(), np.finfo(float).tiny):
                use = "solve"
    if use == "solve":
        H = _solve(A, B, C, D, s, B_s, D_s)
    return Transfer(H, use, condition)
