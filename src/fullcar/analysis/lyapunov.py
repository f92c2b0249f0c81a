"""Output covariance of a system driven by a white-noise road model, one system or many at once.

The augmented system is block-triangular: the road model (ζ̇ = A_w ζ + B_w n)
drives the system (z̃̇ = A z̃ + M ζ + B_1 n), y = C_1 z̃ + C_2 ζ. With
P = [[P11, P12], [P12ᵀ, P22]] and q = ``NOISE_INTENSITY`` (½, unit one-sided PSD),
A_a P + P A_aᵀ + q B_a B_aᵀ = 0 splits into

    A_w P22 + P22 A_wᵀ + q B_w B_wᵀ = 0                (the road's own; solved once per road),
    A P12 + P12 A_wᵀ + (M P22 + q B_1 B_wᵀ) = 0         (Sylvester),
    A P11 + P11 Aᵀ + (M P12ᵀ + P12 Mᵀ + q B_1 B_1ᵀ) = 0  (Lyapunov),

and the last two are elementwise in the eigenbases A = V Λ V⁻¹, A_w = W Μ W⁻¹
(see :func:`cascade_covariance`). The whole augmented matrix is not diagonalised:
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
    """The road model's parts of the split solve: P22 (refined) and the eigenbasis of A_w (μ, W, W⁻ᵀ)."""

    def __init__(self, A_w, B_w, intensity: float = NOISE_INTENSITY):
        self.A, self.B, self.intensity = A_w, B_w, intensity
        n = A_w.shape[0]
        self.P = _refined_lyapunov(A_w, intensity * B_w @ B_w.T) if n else np.zeros((0, 0))
        self.mu, self.W = np.linalg.eig(A_w) if n else (np.zeros(0, complex), np.eye(0, dtype=complex))
        self.W_inv_T = np.linalg.inv(self.W).T if n else self.W


def _refined_lyapunov(A, Q, steps: int = 2):
    """P of A P + P Aᵀ + Q = 0 by Bartels–Stewart plus ``steps`` residual corrections (once per road model)."""
    P = linalg.solve_continuous_lyapunov(A, -Q)
    for _ in range(steps):
        P = P + linalg.solve_continuous_lyapunov(A, -(A @ P + P @ A.T + Q))
        P = 0.5 * (P + P.T)
    return P


def road_modes(A_w, B_w) -> RoadModes:
    """:class:`RoadModes` of a road model (ζ̇ = A_w ζ + B_w n)."""
    return RoadModes(np.asarray(A_w, float), np.asarray(B_w, float))


def _swap(X):
    return np.swapaxes(X, -1, -2)


def _shared_right(X, Y):
    """X (N, a, b) @ Y (b, c) as one matrix product."""
    N, a, b = X.shape
    return (X.reshape(N * a, b) @ Y).reshape(N, a, Y.shape[1])


def cascade_covariance(A, M, B1, C1, C2, road: RoadModes) -> np.ndarray:
    """Σ_y of y = C_1 z̃ + C_2 ζ (see the module doc); leading batch axis N on A, M, B1, C1, C2.

    Shapes: A (N, n, n), M (N, n, nζ), B1 (N, n, nn), C1 (N, ny, n), C2 (N, ny, nζ); returns (N, ny, ny).
    Everything is carried in the eigenbases: with M̃ = V⁻¹MW, B̃ = V⁻¹B_1,
    X = V⁻¹P12W⁻ᵀ and Y = V⁻¹P11V⁻ᵀ,

        X = −V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ ⊘ (λ_i + μ_j),
        Y = −(M̃ Xᵀ + X M̃ᵀ + q B̃ B̃ᵀ) ⊘ (λ_i + λ_j),
        Σ_y = (C_1V) Y (C_1V)ᵀ + 2 sym((C_1V) X (C_2W)ᵀ) + C_2 P22 C_2ᵀ,

    so that the road's factors are shared and P11, P12 are never formed. The
    right-hand side of X is formed before the change of basis (see the
    module doc: in the road's eigenbasis it cancels).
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
    Mt = V_inv @ _shared_right(M.astype(complex), road.W)
    Bt = V_inv @ B1
    F = _shared_right(M, road.P) + q * _shared_right(B1, road.B.T)
    X = -(V_inv @ _shared_right(F.astype(complex), road.W_inv_T)) / (lam[:, :, None] + road.mu[None, None, :])
    MXt = Mt @ _swap(X)
    Y = -(MXt + _swap(MXt) + q * Bt @ _swap(Bt)) / (lam[:, :, None] + lam[:, None, :])
    C1V = C1 @ V
    cross = (C1V @ X @ _swap(_shared_right(C2.astype(complex), road.W))).real
    cov = (C1V @ Y @ _swap(C1V)).real + cross + _swap(cross) + C2 @ road.P @ _swap(C2)
    # ‖V‖_F ‖V⁻¹‖_F ≥ κ₂(V): a cheap, conservative test.
    kappa = np.linalg.norm(V, axis=(1, 2)) * np.linalg.norm(V_inv, axis=(1, 2))
    for k in np.flatnonzero(kappa > CONDITION_LIMIT):
        nz = A.shape[1]
        A_a = np.block([[A[k], M[k]], [np.zeros((road.A.shape[0], nz)), road.A]])
        B_a = np.vstack([B1[k], road.B])
        C_a = np.hstack([C1[k], C2[k]])
        cov[k] = C_a @ linalg.solve_continuous_lyapunov(A_a, -q * B_a @ B_a.T) @ C_a.T
    return 0.5 * (cov + _swap(cov))
