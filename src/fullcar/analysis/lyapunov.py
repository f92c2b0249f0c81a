"""Output covariance of a system driven by a white-noise road model, one system or many at once.

The augmented system is block-triangular: the road model (ζ̇ = A_w ζ + B_w n)
drives the system (z̃̇ = A z̃ + M ζ + B_1 n), y = C_1 z̃ + C_2 ζ. With
P = [[P11, P12], [P12ᵀ, P22]] and q = ``NOISE_INTENSITY`` (½, unit one-sided PSD),
A_a P + P A_aᵀ + q B_a B_aᵀ = 0 splits into

    A_w P22 + P22 A_wᵀ + q B_w B_wᵀ = 0                (the road's own; solved once per road),
    A P12 + P12 A_wᵀ + (M P22 + q B_1 B_wᵀ) = 0         (Sylvester),
    A P11 + P11 Aᵀ + (M P12ᵀ + P12 Mᵀ + q B_1 B_1ᵀ) = 0  (Lyapunov),

and the last two are elementwise in the eigenbases A = V Λ V⁻¹, A_w = W Μ W⁻¹
(see :func:`cascade_covariance`). The road reaches the system only through
H = [C_w A_w⁻¹; C_w] (the stationary road displacement and the rate):
M = G H and C_2 = D H with the system's road matrices G, D, so every product
with the road's factors (H W, H P22 W⁻ᵀ, H P22 Hᵀ) is taken once per road
model and a system's share is a product with G or D (2r columns, not nζ). The whole augmented matrix is not diagonalised:
its eigenvectors are ill-conditioned where car and road poles come close
(κ ≈ 10⁹ for full8 with Padé delays), while V (κ ≈ 10²) and W (κ ≈ 10⁴) are
not. Systems with κ(V) above :data:`CONDITION_LIMIT` (10³) are solved again
by Bartels–Stewart on the augmented matrix
(``scipy.linalg.solve_continuous_lyapunov``).

Accuracy. A_w is badly scaled (entries from 5·10⁻⁴ to 6·10³ for full8's
road: the Padé blocks), so P22's entries differ by orders of magnitude, and
an error small against ‖P22‖ is large against the small entries that the
outputs read. Two such errors are avoided. Bartels–Stewart's P22 has a
rounding-level normwise residual, yet one residual correction still moves
its entries by 1.6·10⁻¹⁴ of max|P22|, worth 10⁻¹¹ in the RMS: it is refined
by two corrections (once per road model). And the Sylvester right-hand side
is formed as M P22 + q B_1 B_wᵀ in the original coordinates before it is
carried into the eigenbases, not as M̃ (W⁻¹P22W⁻ᵀ), whose products mix the
entries through W (κ ≈ 10⁴): that cost up to 1.3·10⁻⁹ relative in full8's
rear tyre deflections and body accelerations. Against a 34-digit reference
(mpmath residual refinement of the augmented Lyapunov equation; 16 cases on
ISO roads B and C at 15–30 m/s) full8's accelerations, working spaces and
tyre deflections now agree to 7·10⁻¹² relative.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from fullcar.errors import InputError
from fullcar.road.filters import NOISE_INTENSITY

__all__ = ["CONDITION_LIMIT", "RoadModes", "road_modes", "cascade_covariance"]

CONDITION_LIMIT = 1e3


class RoadModes:
    """The road model's parts of the split solve, computed once per road model.

    Attributes
    ----------
    A, B : ndarray (nζ, nζ), (nζ, nn)
        The road model's A_w and B_w.
    H : ndarray (2r, nζ)
        [C_w A_w⁻¹; C_w]: the stationary road displacements and the rates.
    intensity : float
        q, the white noise's intensity in the Lyapunov equation.
    P : ndarray (nζ, nζ)
        P22, refined by residual correction (see the module doc).
    mu : ndarray (nζ,) complex
        Eigenvalues of A_w.
    W : ndarray (nζ, nζ) complex
        Its eigenvectors.
    coupling : ndarray (2r + nn, 2nζ) complex
        [[H W, H P22 W⁻ᵀ], [0, q B_wᵀ W⁻ᵀ]]: V⁻¹[G | B_1] times it gives M̃ and
        V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ in one product.
    HW : ndarray (2r, nζ) complex
        H W, for C_2 W = D H W.
    HPH : ndarray (2r, 2r)
        H P22 Hᵀ, for C_2 P22 C_2ᵀ = D H P22 Hᵀ Dᵀ.
    """

    def __init__(self, A_w, B_w, C_w, intensity: float = NOISE_INTENSITY):
        self.A, self.B, self.intensity = A_w, B_w, intensity
        n = A_w.shape[0]
        stationary = np.linalg.solve(A_w.T, C_w.T).T if n else np.zeros((C_w.shape[0], 0))
        self.H = np.vstack([stationary, C_w])
        self.P = _refined_lyapunov(A_w, intensity * B_w @ B_w.T) if n else np.zeros((0, 0))
        self.mu, self.W = np.linalg.eig(A_w) if n else (np.zeros(0, complex), np.eye(0, dtype=complex))
        W_inv_T = np.linalg.inv(self.W).T if n else self.W
        HP = self.H @ self.P
        self.HW, self.HPH = self.H @ self.W, HP @ self.H.T
        self.coupling = np.block([[self.HW, HP @ W_inv_T],
                                  [np.zeros((B_w.shape[1], n)), intensity * B_w.T @ W_inv_T]])


def _refined_lyapunov(A, Q, steps: int = 2):
    """P of A P + P Aᵀ + Q = 0 by Bartels–Stewart plus ``steps`` residual corrections (once per road model)."""
    P = linalg.solve_continuous_lyapunov(A, -Q)
    for _ in range(steps):
        P = P + linalg.solve_continuous_lyapunov(A, -(A @ P + P @ A.T + Q))
        P = 0.5 * (P + P.T)
    return P


def road_modes(A_w, B_w, C_w) -> RoadModes:
    """:class:`RoadModes` of a road model (ζ̇ = A_w ζ + B_w n, ṙ = C_w ζ + D_w n)."""
    return RoadModes(*(np.asarray(m, float) for m in (A_w, B_w, C_w)))


def _swap(X):
    return np.swapaxes(X, -1, -2)


def _shared_right(X, Y):
    """X (N, a, b) @ Y (b, c) as one matrix product."""
    N, a, b = X.shape
    return (X.reshape(N * a, b) @ Y).reshape(N, a, Y.shape[1])


def cascade_covariance(A, G, B1, C1, D, road: RoadModes) -> np.ndarray:
    """Σ_y of y = C_1 z̃ + C_2 ζ (see the module doc); leading batch axis N on A, G, B1, C1, D.

    Shapes: A (N, n, n), G (N, n, 2r) the road inputs [r, ṙ], B1 (N, n, nn),
    C1 (N, ny, n), D (N, ny, 2r); M = G H and C_2 = D H (H = ``road.H``).
    Returns (N, ny, ny). Everything is carried in the eigenbases: with
    M̃ = V⁻¹MW, B̃ = V⁻¹B_1, X = V⁻¹P12W⁻ᵀ and Y = V⁻¹P11V⁻ᵀ,

        X = −V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ ⊘ (λ_i + μ_j),
        Y = −(M̃ Xᵀ + X M̃ᵀ + q B̃ B̃ᵀ) ⊘ (λ_i + λ_j),
        Σ_y = (C_1V) Y (C_1V)ᵀ + 2 sym((C_1V) X (C_2W)ᵀ) + C_2 P22 C_2ᵀ,

    so that P11, P12 are never formed, and M̃ and the right-hand side of X
    come from one product of V⁻¹[G | B_1] with ``road.coupling``. The
    right-hand side's P22 product is taken in the original coordinates
    (H P22), never in the road's eigenbasis (see the module doc).
    """
    q = road.intensity
    lam, V = np.linalg.eig(A)
    unstable = np.flatnonzero(lam.real.max(axis=1) >= 0)
    if unstable.size:
        k = int(unstable[0])
        raise InputError(f"system: {unstable.size} of {A.shape[0]} systems are not asymptotically stable (first: "
                         f"set {k}, eigenvalue {lam[k][np.argmax(lam[k].real)]:.4g}); a stationary response needs "
                         "every eigenvalue in the open left half-plane")
    V_inv = np.linalg.inv(V)
    nz, nw, ng = A.shape[1], road.A.shape[0], G.shape[2]
    VG = V_inv @ np.concatenate([G, B1], axis=2)
    both = _shared_right(VG, road.coupling)
    Mt, X = both[:, :, :nw], both[:, :, nw:]
    X /= -(lam[:, :, None] + road.mu[None, None, :])
    Bt = VG[:, :, ng:]
    MXt = Mt @ _swap(X)
    Y = -(MXt + _swap(MXt) + q * Bt @ _swap(Bt)) / (lam[:, :, None] + lam[:, None, :])
    C1V = C1 @ V
    cross = (C1V @ X @ _swap(_shared_right(D.astype(complex), road.HW))).real
    cov = (C1V @ Y @ _swap(C1V)).real + cross + _swap(cross) + _shared_right(D, road.HPH) @ _swap(D)
    # ‖V‖_F ‖V⁻¹‖_F ≥ κ₂(V), a cheap and conservative test; LAPACK's eigenvectors have unit norm, so ‖V‖_F = √n.
    kappa = np.sqrt(nz * np.square(V_inv.view(float)).sum(axis=(1, 2)))
    for k in np.flatnonzero(kappa > CONDITION_LIMIT):
        A_a = np.block([[A[k], G[k] @ road.H], [np.zeros((nw, nz)), road.A]])
        B_a = np.vstack([B1[k], road.B])
        C_a = np.hstack([C1[k], D[k] @ road.H])
        cov[k] = C_a @ linalg.solve_continuous_lyapunov(A_a, -q * B_a @ B_a.T) @ C_a.T
    return 0.5 * (cov + _swap(cov))
