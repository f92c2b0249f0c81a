"""Transfer matrices C (sI − A)⁻¹ B + D at many frequencies: one modal product, or batched LU solves.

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
  :func:`transfer` falls back to one batched LU solve of (sI − A) X = B per
  frequency, which has no such amplification (defective and near-defective A);
* the eigendecomposition's own backward error, ε‖A‖ in a norm that mixes
  A's scales. A loop with a Kalman estimator is graded (‖A‖ ≈ 10⁷ with poles
  at 10⁻² rad/s): its slow modes' residues lose digits, 2·10⁻⁹ of the peak
  at 0.01 Hz where the LU solves, row by row, keep 6·10⁻¹¹. ``refine=True``
  removes this to first order: with P = V⁻¹(A V − V Λ), the residual of the
  computed decomposition measured in A's own coordinates,
  (sI − A)⁻¹ = V (Δ + Δ P Δ + …) V⁻¹, Δ = (sI − Λ)⁻¹, and V⁻¹B takes one
  step of refinement. The Δ P Δ term costs one (n × n) by (n × F·k) product,
  and the result is then closer to a 40-digit reference than the LU solves
  are (7·10⁻¹² against 6·10⁻¹¹ on that loop).

Measured on one thread (52 states, 4 inputs and outputs, 2000 frequencies):
the modal product takes about 4 ms, with ``refine`` about 30 ms, the batched
solves about 300 ms.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["MODAL_CONDITION_LIMIT", "METHODS", "Transfer", "transfer"]

#: κ(V) above which :func:`transfer`'s modal expansion gives way to batched solves.
MODAL_CONDITION_LIMIT = 1e6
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
    if refine and n:
        # With A V = V (Λ + P), P = V⁻¹(A V − V Λ) the computed decomposition's residual, to first
        # order (sI − A)⁻¹ = V (Δ + Δ P Δ) V⁻¹, Δ = (sI − Λ)⁻¹: the Δ P Δ term, one (n × n) by (n × F·k) product.
        P = np.linalg.solve(V, A @ V - V * lam)
        Y = (poles.T[:, :, None] * W[:, None, :]).reshape(n, s.size * k)
        Z = poles.T[:, :, None] * (P @ Y).reshape(n, s.size, k)
        H += (CV @ Z.reshape(n, s.size * k)).reshape(p, s.size, k).transpose(1, 0, 2)
    return H


def _solve(A, B, C, D, s, B_s, D_s):
    k, n = B.shape[1], A.shape[0]
    G = B if B_s is None else np.hstack([B, B_s])
    X = np.linalg.solve(s[:, None, None] * np.eye(n)[None] - A[None],
                        np.broadcast_to(G.astype(complex), (s.size,) + G.shape))
    if B_s is None:
        return C @ X + D[None]
    H = C @ X + np.hstack([D, np.zeros_like(D) if D_s is None else D_s])[None]
    return H[:, :, :k] + s[:, None, None] * H[:, :, k:]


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
        Correct the modal expansion to first order in the eigendecomposition's
        residual A V − V Λ, measured in A's own coordinates (see the module);
        not with ``B_s``.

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
    lam, V = np.linalg.eig(A)
    condition = float(np.linalg.cond(V)) if A.size else 1.0
    use = method if method != "auto" else ("modal" if condition <= MODAL_CONDITION_LIMIT else "solve")
    if use == "modal":
        H = _modal(A, lam, V, B, C, D, s, B_s, D_s, refine)
    else:
        H = _solve(A, B, C, D, s, B_s, D_s)
    return Transfer(H, use, condition)
