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
not. Systems with κ(V) above :data:`CASCADE_CONDITION_LIMIT` (10³) are solved again
by Bartels–Stewart on the augmented matrix
(``scipy.linalg.solve_continuous_lyapunov``).

The road reaches a car only through its road inputs: M = G H and C_2 = D H
with H = [C_w A_w⁻¹; C_w] (the stationary road displacement and the rate)
and the car's road matrices G, D (2r columns). :func:`road_input_covariance`
takes G and D, so that every product with the road's factors (H W,
H P22 W⁻ᵀ, H P22 Hᵀ) is taken once per road model; :func:`cascade_covariance`
takes any M and C_2.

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
tyre deflections now agree to 7·10⁻¹² relative, by either function.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import linalg

from fullcar.errors import InputError
from fullcar.road.statespace import NOISE_INTENSITY, RoadRateModel

__all__ = ["CASCADE_CONDITION_LIMIT", "RoadModes", "road_modes", "cascade_covariance", "road_input_covariance"]

#: κ(V) above which :func:`cascade_covariance` leaves the eigenbasis of A for Bartels–Stewart.
CASCADE_CONDITION_LIMIT = 1e3


class RoadModes:
    """The road model's parts of the split solve, computed once per road model: P22 and the eigenbasis of A_w.

    Parameters
    ----------
    A_w : ndarray (nζ, nζ)
        The road model's system matrix, 1/s (stable).
    B_w : ndarray (nζ, nn)
        Its white-noise input matrix.
    intensity : float, optional
        Noise intensity q of A P + P Aᵀ + q B Bᵀ = 0 (½ for a unit one-sided PSD).
    C_w : ndarray (r, nζ), optional
        Its output matrix (the road rates, m/s); needed by :func:`road_input_covariance`.

    Attributes
    ----------
    P : ndarray (nζ, nζ)
        The road states' stationary covariance P22, refined by residual
        correction (see the module doc).
    mu : ndarray (nζ,), complex
        Eigenvalues of A_w.
    W : ndarray (nζ, nζ), complex
        Eigenvectors of A_w.
    W_inv_T : ndarray (nζ, nζ), complex
        W⁻ᵀ.
    H : ndarray (2r, nζ) or None
        [C_w A_w⁻¹; C_w]: M = G H and C_2 = D H (None without ``C_w``).
    HW, HPH : ndarray (2r, nζ) complex, (2r, 2r)
        H W and H P22 Hᵀ (with ``C_w``).
    coupling : ndarray (2r + nn, 2nζ), complex
        [[H W, H P22 W⁻ᵀ], [0, q B_wᵀ W⁻ᵀ]]: V⁻¹[G | B_1] times it is
        [M̃ | V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ] (with ``C_w``).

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

    def __init__(self, A_w, B_w, intensity: float = NOISE_INTENSITY, C_w=None):
        self.A, self.B, self.intensity = A_w, B_w, intensity
        n = A_w.shape[0]
        self.P = _refined_lyapunov(A_w, intensity * B_w @ B_w.T) if n else np.zeros((0, 0))
        self.mu, self.W = np.linalg.eig(A_w) if n else (np.zeros(0, complex), np.eye(0, dtype=complex))
        self.W_inv_T = np.linalg.inv(self.W).T if n else self.W
        self.H = self.HW = self.HPH = self.coupling = None
        if C_w is not None:
            stationary = np.linalg.solve(A_w.T, C_w.T).T if n else np.zeros((C_w.shape[0], 0))  # C_w A_w⁻¹
            self.H = np.vstack([stationary, C_w])
            HP = self.H @ self.P
            self.HW, self.HPH = self.H @ self.W, HP @ self.H.T
            self.coupling = np.block([[self.HW, HP @ self.W_inv_T],
                                      [np.zeros((B_w.shape[1], n)), intensity * B_w.T @ self.W_inv_T]])


def _refined_lyapunov(A, Q, steps: int = 2):
    """P of A P + P Aᵀ + Q = 0 by Bartels–Stewart plus ``steps`` residual corrections."""
    P = linalg.solve_continuous_lyapunov(A, -Q)
    for _ in range(steps):
        P = P + linalg.solve_continuous_lyapunov(A, -(A @ P + P @ A.T + Q))
        P = 0.5 * (P + P.T)
    return P


@functools.lru_cache(maxsize=64)
def road_modes(road: RoadRateModel) -> RoadModes:
    """:class:`RoadModes` of a road model (ζ̇ = A_w ζ + B_w n, ṙ = C_w ζ + D_w n), with ``C_w``.

    Cached per model (road models are themselves cached, so a sweep factors
    each road once).

    Parameters
    ----------
    road : RoadRateModel
        :func:`fullcar.road.road_rate_model`'s white-noise model.

    Returns
    -------
    RoadModes
        With the unit-PSD intensity ``NOISE_INTENSITY`` = ½.

    Examples
    --------
    One track of waviness 2 is white (no state); with a rate cutoff at f_c
    it is one state of variance q b² ω_c/2 (ω_c = 2π f_c, b the white gain):

    >>> import math
    >>> from fullcar.analysis.lyapunov import road_modes
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), [[0.0, 0.0]], 20.0, rate_cutoff=10.0)
    >>> b, wc = road.B[0, 0] / road.A[0, 0] * -1, 2 * math.pi * 10.0
    >>> print(round(float(road_modes(road).P[0, 0] / (0.5 * b**2 * wc / 2)), 9))
    1.0
    """
    return RoadModes(road.A, road.B, C_w=road.C)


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

    so that the road's factors are shared and P11, P12 are never formed.
    X's right-hand side is formed before the change of basis (see the
    module doc: in the road's eigenbasis it loses digits).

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
    >>> from fullcar.analysis.lyapunov import cascade_covariance, road_modes
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("full8")
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0)
    >>> plant = car.road_matrices(["y5_ddot", "y8_ddot"])
    >>> M, B1, C2 = augmented_system(plant.A, plant.G, plant.C, plant.D, road, plant.outputs)
    >>> cov = cascade_covariance(plant.A[None], M[None], B1[None], plant.C[None], C2[None], road_modes(road))[0]
    >>> A_a = np.block([[plant.A, M], [np.zeros((road.A.shape[0], plant.A.shape[0])), road.A]])
    >>> B_a, C_a = np.vstack([B1, road.B]), np.hstack([plant.C, C2])
    >>> reference = C_a @ solve_continuous_lyapunov(A_a, -0.5 * B_a @ B_a.T) @ C_a.T
    >>> print(np.sqrt(np.diag(cov)).round(4), np.allclose(cov, reference, rtol=1e-8))
    [0.6355 0.6642] True
    """
    q = road.intensity
    lam, V, V_inv = _eigenbasis(A)
    nw = road.A.shape[0]
    F = _shared_right(M, road.P) + q * _shared_right(B1, road.B.T)
    T = V_inv @ np.concatenate([M, F, B1], axis=2)
    Mt = _shared_right(T[:, :, :nw], road.W)
    X = _shared_right(T[:, :, nw:2 * nw], road.W_inv_T)
    C2W = _shared_right(C2.astype(complex), road.W)
    return _modal_solve(A, lam, V, V_inv, Mt, X, T[:, :, 2 * nw:], C1, C2W, C2 @ road.P @ _swap(C2), road,
                        lambda k: (M[k], B1[k], C2[k]))


def road_input_covariance(A, G, B1, C1, D, road: RoadModes) -> np.ndarray:
    """Σ_y as :func:`cascade_covariance`, the road reaching the systems through their road inputs.

    M = G H and C_2 = D H with H = ``road.H`` = [C_w A_w⁻¹; C_w] (see the
    module doc), so that the products with the road's factors are taken
    once per road model: V⁻¹[G | B_1] times ``road.coupling`` gives M̃ and X's
    right-hand side in one product of 2r + nn columns, not 2nζ + nn.

    Parameters
    ----------
    A, B1, C1
        As in :func:`cascade_covariance` (B1 from :func:`fullcar.analysis.covariance.augmented_system`).
    G : ndarray (N, n, 2r)
        Their road inputs: the r displacements (m), then the r rates (m/s).
    D : ndarray (N, ny, 2r)
        Outputs from the road inputs.
    road : RoadModes
        Made with ``C_w`` (as :func:`road_modes` makes it), shared by all N systems.

    Returns
    -------
    ndarray (N, ny, ny)
        Σ_y, as :func:`cascade_covariance` returns it.

    Raises
    ------
    InputError
        As :func:`cascade_covariance`, and when ``road`` has no ``C_w``.

    Examples
    --------
    The seat's acceleration of the full car with three seat dampers (N·s/m)
    on a class C road at 20 m/s, against :func:`cascade_covariance` with M
    and C_2 formed:

    >>> import numpy as np
    >>> from fullcar.analysis.covariance import augmented_system
    >>> from fullcar.generated import full8
    >>> from fullcar.parameters import default_parameters
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> params = dict(default_parameters("full8")) | {"c9": np.array([800.0, 1200.0, 2000.0])}
    >>> A, _, G = full8.state_space_batch(params)
    >>> C, D = A[:, [15]], G[:, [15]]  # the seat's acceleration, y8_ddot
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), full8.road_input_positions(default_parameters("full8")),
    ...                        20.0)
    >>> M, B1, C2 = augmented_system(A, G, C, D, road)
    >>> cov = road_input_covariance(A, G, B1, C, D, road_modes(road))
    >>> print(np.sqrt(cov[:, 0, 0]).round(4), np.allclose(cov, cascade_covariance(A, M, B1, C, C2, road_modes(road)),
    ...                                                   rtol=1e-10))
    [0.6927 0.6714 0.659 ] True
    """
    if road.coupling is None:
        raise InputError("road: its RoadModes were made without C_w, which road_input_covariance needs "
                         "(use road_modes(road_rate_model(...)))")
    lam, V, V_inv = _eigenbasis(A)
    nw, ng = road.A.shape[0], G.shape[2]
    VG = V_inv @ np.concatenate([G, B1], axis=2)
    both = _shared_right(VG, road.coupling)
    C2W = _shared_right(D.astype(complex), road.HW)
    return _modal_solve(A, lam, V, V_inv, both[:, :, :nw], both[:, :, nw:], VG[:, :, ng:], C1, C2W,
                        _shared_right(D, road.HPH) @ _swap(D), road,
                        lambda k: (G[k] @ road.H, B1[k], D[k] @ road.H))


def _eigenbasis(A):
    """λ (N, n), V, V⁻¹ of every system, complex; refuses unstable ones."""
    lam, V = np.linalg.eig(A)
    lam, V = lam.astype(complex, copy=False), V.astype(complex, copy=False)  # NumPy returns real ones when it can
    unstable = np.flatnonzero(lam.real.max(axis=1) >= 0)
    if unstable.size:
        k = int(unstable[0])
        raise InputError(f"system: {unstable.size} of {A.shape[0]} systems are not asymptotically stable (first: "
                         f"set {k}, eigenvalue {lam[k][np.argmax(lam[k].real)]:.4g}); a stationary response needs "
                         "every eigenvalue in the open left half-plane")
    return lam, V, np.linalg.inv(V)


def _modal_solve(A, lam, V, V_inv, Mt, X, Bt, C1, C2W, C2PC2, road, parts):
    """Σ_y from M̃, X's right-hand side (overwritten by X), B̃, C_1, C_2W and C_2P22C_2ᵀ (see cascade_covariance).

    ``parts(k)`` gives (M, B_1, C_2) of system k for the Bartels–Stewart
    fallback of systems with ill-conditioned eigenvectors.
    """
    q, nz, nw = road.intensity, A.shape[1], road.A.shape[0]
    X /= -(lam[:, :, None] + road.mu[None, None, :])
    MXt = Mt @ _swap(X)
    Y = -(MXt + _swap(MXt) + q * Bt @ _swap(Bt)) / (lam[:, :, None] + lam[:, None, :])
    C1V = C1 @ V
    cross = (C1V @ X @ _swap(C2W)).real
    cov = (C1V @ Y @ _swap(C1V)).real + cross + _swap(cross) + C2PC2
    # ‖V‖_F ‖V⁻¹‖_F ≥ κ₂(V), a cheap and conservative test; LAPACK's eigenvectors have unit norm, so ‖V‖_F = √n.
    kappa = np.sqrt(nz * np.square(V_inv.view(float)).sum(axis=(1, 2)))
    for k in np.flatnonzero(kappa > CASCADE_CONDITION_LIMIT):
        M, B1, C2 = parts(k)
        A_a = np.block([[A[k], M], [np.zeros((nw, nz)), road.A]])
        B_a = np.vstack([B1, road.B])
        C_a = np.hstack([C1[k], C2])
        cov[k] = C_a @ linalg.solve_continuous_lyapunov(A_a, -q * B_a @ B_a.T) @ C_a.T
    return 0.5 * (cov + _swap(cov))
