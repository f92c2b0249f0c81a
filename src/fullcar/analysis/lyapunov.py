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
not. The rounding error is about κ(V)²·κ(W)·ε; systems with κ(V) above
:data:`CONDITION_LIMIT` (10³, so that bound stays below 10⁻⁹) are solved
again by Bartels–Stewart on the augmented matrix
(``scipy.linalg.solve_continuous_lyapunov``).
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from fullcar.errors import InputError
from fullcar.road.filters import NOISE_INTENSITY

__all__ = ["CONDITION_LIMIT", "RoadModes", "road_modes", "cascade_covariance"]

CONDITION_LIMIT = 1e3


class RoadModes:
    """The road model's parts of the split solve: P22 and the eigenbasis of A_w (W, W⁻¹B_w, W⁻¹P22W⁻ᵀ).

    Parameters
    ----------
    A_w : ndarray (nζ, nζ)
        The road model's system matrix, 1/s (stable).
    B_w : ndarray (nζ, nn)
        Its white-noise input matrix.
    intensity : float, optional
        Noise intensity q of A P + P Aᵀ + q B Bᵀ = 0 (½ for a unit one-sided PSD).

    Attributes
    ----------
    P : ndarray (nζ, nζ)
        The road states' stationary covariance P22.
    mu : ndarray (nζ,), complex
        Eigenvalues of A_w.
    W : ndarray (nζ, nζ), complex
        Eigenvectors of A_w.

    Examples
    --------
    The first-order ISO 8608 shaping filter's variance, π G_d(n0) n0²/(2 n00):

    >>> from fullcar.analysis.lyapunov import RoadModes
    >>> from fullcar.road import RoadSpectrum, shaping_filter, shaping_filter_variance
    >>> road = RoadSpectrum.from_class("C")
    >>> block = shaping_filter(road, speed=20.0)
    >>> modes = RoadModes(block.A, block.B)
    >>> print(f"{modes.P[0, 0]:.4e} {shaping_filter_variance(road):.4e} m^2", modes.mu.real.round(3))
    3.6557e-04 3.6557e-04 m^2 [-1.382]
    """

    def __init__(self, A_w, B_w, intensity: float = NOISE_INTENSITY):
        self.A, self.B, self.intensity = A_w, B_w, intensity
        n = A_w.shape[0]
        self.P = linalg.solve_continuous_lyapunov(A_w, -intensity * B_w @ B_w.T) if n else np.zeros((0, 0))
        self.mu, self.W = np.linalg.eig(A_w) if n else (np.zeros(0, complex), np.eye(0, dtype=complex))
        W_inv = np.linalg.inv(self.W) if n else self.W
        self.B_modal = W_inv @ B_w
        self.P_modal = W_inv @ self.P @ W_inv.T


def road_modes(A_w, B_w) -> RoadModes:
    """:class:`RoadModes` of a road model (ζ̇ = A_w ζ + B_w n).

    Parameters
    ----------
    A_w : array_like (nζ, nζ)
        The road model's system matrix, 1/s.
    B_w : array_like (nζ, nn)
        Its white-noise input matrix.

    Returns
    -------
    RoadModes
        With the unit-PSD intensity ``NOISE_INTENSITY`` = ½.

    Examples
    --------
    >>> from fullcar.analysis.lyapunov import road_modes
    >>> modes = road_modes([[-2.0]], [[2.0]])
    >>> print(modes.P)  # q b²/(2a) = ½·4/4
    [[0.5]]
    """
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

        X = −(M̃ W⁻¹P22W⁻ᵀ + q B̃ (W⁻¹B_w)ᵀ) ⊘ (λ_i + μ_j),
        Y = −(M̃ Xᵀ + X M̃ᵀ + q B̃ B̃ᵀ) ⊘ (λ_i + λ_j),
        Σ_y = (C_1V) Y (C_1V)ᵀ + 2 sym((C_1V) X (C_2W)ᵀ) + C_2 P22 C_2ᵀ,

    so that the road's factors are shared and P11, P12 are never formed.

    Parameters
    ----------
    A : ndarray (N, n, n)
        The systems' matrices, all asymptotically stable.
    M : ndarray (N, n, nζ)
        How the road states drive the systems.
    B1 : ndarray (N, n, nn)
        How the white noise drives the systems directly.
    C1 : ndarray (N, ny, n)
        Outputs from the systems' states.
    C2 : ndarray (N, ny, nζ)
        Outputs from the road states.
    road : RoadModes
        The road model's covariance and eigenbasis, shared by all N systems.

    Returns
    -------
    ndarray (N, ny, ny)
        Σ_y, symmetric, in the products of the outputs' units.

    Raises
    ------
    InputError
        When a system is not asymptotically stable.

    Examples
    --------
    The full car on a class C road at 20 m/s (22 road states: coherence and
    Padé delays), against Bartels–Stewart on the whole augmented system:

    >>> import numpy as np
    >>> from scipy.linalg import solve_continuous_lyapunov
    >>> from fullcar.analysis.covariance import augmented_system
    >>> from fullcar.analysis.lyapunov import cascade_covariance
    >>> from fullcar.analysis.roadmodel import road_rate_model
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("full8")
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0)
    >>> plant = car.road_matrices(["y5_ddot", "y8_ddot"])
    >>> M, B1, C2 = augmented_system(plant.A, plant.G, plant.C, plant.D, road, plant.outputs)
    >>> cov = cascade_covariance(plant.A[None], M[None], B1[None], plant.C[None], C2[None], road.modes)[0]
    >>> A_a = np.block([[plant.A, M], [np.zeros((road.A.shape[0], plant.A.shape[0])), road.A]])
    >>> B_a, C_a = np.vstack([B1, road.B]), np.hstack([plant.C, C2])
    >>> reference = C_a @ solve_continuous_lyapunov(A_a, -0.5 * B_a @ B_a.T) @ C_a.T
    >>> print(np.sqrt(np.diag(cov)).round(4), np.allclose(cov, reference, rtol=1e-8))
    [0.6355 0.6642] True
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
    X = -(_shared_right(Mt, road.P_modal) + q * _shared_right(Bt, road.B_modal.T)) \
        / (lam[:, :, None] + road.mu[None, None, :])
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
