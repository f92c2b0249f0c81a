"""Output covariance of systems driven by a white-noise road model, one system or many at once: :func:`road_covariance`.

The road model (ζ̇ = A_w ζ + B_w n) reaches the systems through their road
inputs H ζ (G and D are the systems' road columns, H the road's output map):

    ẋ = A x + G H ζ + B_1 n,    y = C x + D H ζ.

The augmented system is block-triangular. With M = G H, C_2 = D H,
P = [[P11, P12], [P12ᵀ, P22]] and q the noise intensity (``NOISE_INTENSITY``
= ½ for a unit one-sided PSD), A_a P + P A_aᵀ + q B_a B_aᵀ = 0 splits into

    A_w P22 + P22 A_wᵀ + q B_w B_wᵀ = 0                (the road's own; solved once per road),
    A P12 + P12 A_wᵀ + (M P22 + q B_1 B_wᵀ) = 0         (Sylvester),
    A P11 + P11 Aᵀ + (M P12ᵀ + P12 Mᵀ + q B_1 B_1ᵀ) = 0  (Lyapunov),

and Σ_y = C P11 Cᵀ + 2 sym(C P12 C_2ᵀ) + C_2 P22 C_2ᵀ. :func:`road_covariance`
chooses how to solve the last two from the systems' ``feedback``
(:class:`fullcar.loop.RoadSystem`):

* passive systems, many at once: elementwise in the eigenbases A = V Λ V⁻¹,
  A_w = W Μ W⁻¹. The whole augmented matrix is not diagonalised: its
  eigenvectors are ill-conditioned where car and road poles come close
  (κ ≈ 10⁹ for full8 with Padé delays), while V (κ ≈ 10²) and W (κ ≈ 10⁴)
  are not. Systems with κ(V) above :data:`CASCADE_CONDITION_LIMIT` (10³) are solved
  again as a loop is;
* loops (A − B K, whose eigenvectors are too ill-conditioned for an
  eigenbasis: κ(V) = 10⁵–10⁸): Bartels–Stewart on the blocks, from the Schur
  forms of A and A_w (orthogonal), in a balanced basis.

The road's part (P22, the Schur form and the eigenbasis of A_w, the products
with H) is a :class:`RoadModes`, made once per road model (:func:`road_modes`
caches it for :func:`fullcar.road.road_rate_model`'s models, which are
themselves cached, so a sweep factors each road once; a model at a new speed
or of a new road class is the 1 m/s class C model rescaled, and so are its
factors, :meth:`RoadModes.at_speed`). The systems' part of the eigenbasis
route (λ, V⁻¹, V⁻¹G, CV) is cached for one system by the content of its
matrices: a car analysed again, at any speed or on any road, is not factored
again.

Accuracy. A_w is badly scaled (entries from 5·10⁻⁴ to 6·10³ for full8's
road: the Padé blocks), so P22's entries differ by orders of magnitude, and
an error small against ‖P22‖ is large against the small entries that the
outputs read. P22 is solved in the basis that LAPACK ``gebal`` balances
(powers of two, so exact) on the kept Schur form, then corrected twice by
its residual: its entries are then within a few rounding errors of a
40-digit reference, relative to √(P_ii P_jj). In the eigenbases the
Sylvester right-hand side is formed as V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ, not as
M̃ (W⁻¹P22W⁻ᵀ), whose products mix the entries through W (κ ≈ 10⁴): that cost
up to 1.3·10⁻⁹ relative in full8's rear tyre deflections and body
accelerations. Against a 34-digit reference (mpmath residual refinement of
the augmented Lyapunov equation; 16 cases on ISO roads B and C at 15–30 m/s)
full8's accelerations, working spaces and tyre deflections agreed to
7·10⁻¹² relative; with the one balanced P22 above, against the tests'
long-double-refined solution of the whole system, to 2·10⁻¹² (passive) and
10⁻¹¹ (twelve loops; docs/analysis.md). The loops' block solve is balanced
on both sides: a loop's states span metres, radians and newtons; unscaled,
the small entries of P carry the rounding error of the large ones (measured:
up to 4·10⁻⁸ relative in RMS values, against about 10⁻¹¹ balanced).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
from scipy import linalg

from fullcar.errors import InputError
from fullcar.linalg.sylvester import lyapunov, schur, sylvester
from fullcar.road.statespace import NOISE_INTENSITY, RoadRateModel

__all__ = ["CASCADE_CONDITION_LIMIT", "RoadModes", "road_modes", "road_covariance"]

#: κ(V) above which :func:`road_covariance` leaves the eigenbasis of A for the Schur-block solve.
CASCADE_CONDITION_LIMIT = 1e3


def _balance(A):
    """gebal's diagonal scaling d (powers of two) of A, no permutation: D⁻¹ A D is balanced (D = diag d)."""
    return linalg.matrix_balance(A, permute=False, separate=True)[1][0] if A.size else np.ones(A.shape[0])


class RoadModes:
    """A road model's part of :func:`road_covariance`, computed once per road model.

    Parameters
    ----------
    A_w : ndarray (nζ, nζ)
        The road model's system matrix, 1/s (stable).
    B_w : ndarray (nζ, nn)
        Its white-noise input matrix.
    intensity : float, optional
        Noise intensity q of A P + P Aᵀ + q B Bᵀ = 0 (½ for a unit one-sided PSD).
    H : ndarray (k, nζ), optional
        How the road states reach the systems: their k road inputs are H ζ
        (default the identity: the road states themselves).

    Attributes
    ----------
    A, B, intensity, H
        As given (H the identity by default).
    P : ndarray (nζ, nζ)
        The road states' stationary covariance P22 (see the module doc).
    mu : ndarray (nζ,), complex
        Eigenvalues of A_w (computed when first read, as the eigenbasis below).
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

    def __init__(self, A_w, B_w, intensity: float = NOISE_INTENSITY, H=None):
        n = A_w.shape[0]
        self.A, self.B, self.intensity = A_w, B_w, intensity
        self.H = np.eye(n) if H is None else H
        # The block solve works in the balanced basis ζ = diag(d) ζ̃ (d powers of two: every change is exact).
        self._scale = d = _balance(A_w)
        self._A = A_w * (d[None, :] / d[:, None])
        self._B = B_w / d[:, None]
        self._H = self.H * d[None, :]
        self._schur = schur(self._A)
        Q = intensity * self._B @ self._B.T
        P = lyapunov(self._schur, -Q)
        for _ in range(2):  # residual corrections: the small entries the outputs read (see the module doc)
            P = P + lyapunov(self._schur, -(self._A @ P + P @ self._A.T + Q))
        self._P = P
        self.P = P * np.outer(d, d)
        self._memo: dict = {}
        self._unit = None  # (the 1 m/s modes, v, powers of v of H's rows, gain) when made by at_speed

    def at_speed(self, v: float, displacements: int, gain: float = 1.0) -> "RoadModes":
        """These modes for the road model rescaled to the speed ``v`` (:func:`fullcar.road.road_rate_model`'s Notes).

        With A_w → v A_w and B_w → √v g B_w, P22 → g² P22 (v (A P + P Aᵀ) +
        v q B Bᵀ = 0), the eigenvalues and the Schur form's T scale by v and
        the eigenvectors, Z and the balancing stay; the rows of H on the rates
        (all but the first ``displacements``) scale by v, those on the
        stationary displacements C_w A_w⁻¹ do not. No factorisation is repeated.

        Parameters
        ----------
        v : float
            The speed factor, > 0.
        displacements : int
            How many leading rows of H are displacements (unscaled).
        gain : float, optional
            g, the factor of the noise inputs B_w (a road class's, :func:`fullcar.road.road_rate_model`).

        Returns
        -------
        RoadModes
            The rescaled modes, sharing this one's factors.

        Examples
        --------
        The road's covariance P22 at 20 m/s, from the 1 m/s modes, against SciPy's
        Lyapunov solve on the model at 20 m/s:

        >>> import numpy as np
        >>> from scipy.linalg import solve_continuous_lyapunov
        >>> from fullcar.analysis.lyapunov import road_modes
        >>> from fullcar.road import RoadSpectrum, road_rate_model
        >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
        >>> unit, fast = (road_rate_model(RoadSpectrum.from_class("C"), wheels, v) for v in (1.0, 20.0))
        >>> scaled = road_modes(unit).at_speed(20.0, 4)
        >>> P = solve_continuous_lyapunov(fast.A, -0.5 * fast.B @ fast.B.T)
        >>> H = scaled.H  # the road inputs H ζ: stationary displacements, then rates
        >>> print(bool(np.allclose(H @ scaled.P @ H.T, H @ P @ H.T, rtol=1e-8, atol=1e-10 * np.abs(H @ P @ H.T).max())))
        True
        """
        scaled = object.__new__(RoadModes)
        powers = np.zeros(self.H.shape[0], dtype=int)
        powers[displacements:] = 1
        scaled.A, scaled.B, scaled.intensity = v * self.A, (np.sqrt(v) * gain) * self.B, self.intensity
        scaled.H = self.H * (v**powers)[:, None]
        scaled._scale = self._scale
        scaled._P, scaled.P = (self._P, self.P) if gain == 1.0 else (gain**2 * self._P, gain**2 * self.P)
        scaled._memo = {}
        scaled._unit = (self, v, powers, gain)
        mu, W, W_inv_T = self._eigen
        scaled.__dict__["_eigen"] = (v * mu, W, W_inv_T)
        return scaled

    # The block solve's balanced factors of rescaled modes, made when a loop first needs them.
    @functools.cached_property
    def _A(self):
        return self._unit[1] * self._unit[0]._A

    @functools.cached_property
    def _B(self):
        unit, v, _, gain = self._unit
        return (np.sqrt(v) * gain) * unit._B

    @functools.cached_property
    def _H(self):
        return self.H * self._scale[None, :]

    @functools.cached_property
    def _schur(self):
        unit, v, _, _ = self._unit
        return type(unit._schur)(v * unit._schur.T, unit._schur.Z)

    @functools.cached_property
    def _eigen(self):
        """(μ, W, W⁻ᵀ) of A_w: the eigenbasis route's factors, made when a passive system first needs them."""
        if not self.A.shape[0]:
            return np.zeros(0, complex), np.eye(0, dtype=complex), np.eye(0, dtype=complex)
        mu, W = np.linalg.eig(self.A)
        W = W.astype(complex, copy=False)
        return mu.astype(complex, copy=False), W, np.linalg.inv(W).T

    @property
    def mu(self) -> np.ndarray:
        """Eigenvalues of A_w, 1/s (complex)."""
        return self._eigen[0]

    @property
    def W(self) -> np.ndarray:
        """Eigenvectors of A_w (complex, unit columns)."""
        return self._eigen[1]

    @functools.cached_property
    def _coupling(self) -> np.ndarray:
        """[[H W, H P22 W⁻ᵀ], [0, q B_wᵀ W⁻ᵀ]]: V⁻¹[G | B_1] times it is [M̃ | V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ]."""
        if self._unit is not None:  # rescaled: H's rows by their factors, P22 by g², B_w by √v g
            unit, v, powers, gain = self._unit
            rows = np.concatenate([v**powers, np.full(self.B.shape[1], np.sqrt(v) * gain)])
            coupling = unit._coupling * rows[:, None]
            if gain != 1.0:
                coupling[:powers.size, coupling.shape[1] // 2:] *= gain**2
            return coupling
        _, W, W_inv_T = self._eigen
        k, nw = self.H.shape
        coupling = np.zeros((k + self.B.shape[1], 2 * nw), dtype=complex)
        coupling[:k, :nw], coupling[:k, nw:] = self.H @ W, self.H @ self.P @ W_inv_T
        coupling[k:, nw:] = self.intensity * self.B.T @ W_inv_T
        return coupling

    def _rows(self, rates: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(H_y, H_y W, H_y P22 H_yᵀ) of the outputs' rows on the road inputs: H, or [H; H A_w] with the rates.

        H_y is in the balanced basis; the products are the eigenbasis route's, in the original one.
        """
        if rates not in self._memo:
            if self._unit is not None:  # rescaled: each row by its factor (H A_w's rows by v more)
                unit, v, powers, gain = self._unit
                f = v ** (np.concatenate([powers, powers + 1]) if rates else powers)
                H_y, HW, HPH = unit._rows(rates)
                self._memo[rates] = (H_y * f[:, None], HW * f[:, None], HPH * (gain**2 * np.outer(f, f)))
            else:
                H = np.vstack([self.H, self.H @ self.A]) if rates else self.H
                self._memo[rates] = (H * self._scale[None, :], H @ self.W, H @ self.P @ H.T)
        return self._memo[rates]


@functools.lru_cache(maxsize=64)
def road_modes(road: RoadRateModel) -> RoadModes:
    """:class:`RoadModes` of a road model (ζ̇ = A_w ζ + B_w n, ṙ = C_w ζ + D_w n) seen through w = [r, ṙ].

    The systems' road inputs are the stationary displacement C_w A_w⁻¹ ζ and
    the rate C_w ζ: H = [C_w A_w⁻¹; C_w] (their white parts are in the
    systems' B_1, :func:`fullcar.analysis.covariance.augmented_system`).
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
    if road.speed_scaling is not None:  # the 1 m/s model rescaled: its factors rescaled, none recomputed
        unit, v, gain = road.speed_scaling
        return road_modes(unit).at_speed(v, road.C.shape[0], gain)
    n = road.A.shape[0]
    stationary = np.linalg.solve(road.A.T, road.C.T).T if n else np.zeros((road.C.shape[0], 0))  # C_w A_w⁻¹
    return RoadModes(road.A, road.B, NOISE_INTENSITY, np.vstack([stationary, road.C]))


def _swap(X):
    return X.swapaxes(-1, -2)  # the method: np.swapaxes' dispatch costs more than the view


def _shared_right(X, Y):
    """X ([N,] a, b) @ Y (b, c) as one matrix product."""
    if X.ndim == 2:
        return X @ Y
    N, a, b = X.shape
    return (X.reshape(N * a, b) @ Y).reshape(N, a, Y.shape[1])


def road_covariance(A, G, B1, C, D, road: RoadModes, *, feedback: bool = False, rates: bool = False) -> np.ndarray:
    """Σ_y of y = C x + D H ζ for systems ẋ = A x + G H ζ + B_1 n on the road ``road`` (see the module doc).

    One system, or N at once along a leading axis of A, G, B1, C, D.
    ``feedback`` chooses the numerics (:class:`fullcar.loop.RoadSystem`):
    the eigenbasis route for passive systems, every system at once; the
    block Bartels–Stewart solve, system by system, for loops.

    Parameters
    ----------
    A : ndarray ([N,] n, n)
        The systems' matrices, all asymptotically stable.
    G : ndarray ([N,] n, k)
        Their road inputs' columns (k = ``road.H.shape[0]``; for
        :func:`road_modes`, the r displacements in m, then the r rates in m/s).
    B1 : ndarray ([N,] n, nn)
        How the white noise drives the systems directly
        (:func:`fullcar.analysis.covariance.augmented_system`).
    C : ndarray ([N,] ny, n)
        Outputs from the systems' states.
    D : ndarray ([N,] ny, k)
        Outputs from the road inputs.
    road : RoadModes
        The road model's factors, shared by all N systems.
    feedback : bool
        The systems are loops (A − B K): solve them by blocks.
    rates : bool
        Also the outputs' rates: Σ of [y; ẏ] (2 ny rows). ẏ must have no
        white part (C B_1 + D H B_w = 0), else its variance is infinite.

    Returns
    -------
    ndarray ([N,] ny, ny), or ([N,] 2 ny, 2 ny) with ``rates``
        Σ_y, symmetric, in the products of the outputs' units.

    Raises
    ------
    InputError
        When the shapes disagree, a system is not asymptotically stable, or
        (``rates``) a rate has a white part.

    Examples
    --------
    The seat's acceleration of the full car with three seat dampers (N·s/m)
    on a class C road at 20 m/s, against Bartels–Stewart on each whole
    augmented system:

    >>> import numpy as np
    >>> from scipy.linalg import solve_continuous_lyapunov
    >>> from fullcar.analysis.covariance import augmented_system
    >>> from fullcar.analysis.lyapunov import road_covariance, road_modes
    >>> from fullcar.generated import full8
    >>> from fullcar.parameters import default_parameters
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> params = dict(default_parameters("full8")) | {"c9": np.array([800.0, 1200.0, 2000.0])}
    >>> A, _, G = full8.state_space_batch(params)
    >>> C, D = A[:, [15]], G[:, [15]]  # the seat's acceleration, y8_ddot
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), full8.road_input_positions(default_parameters("full8")),
    ...                        20.0)
    >>> M, B1, C2 = augmented_system(A, G, C, D, road)
    >>> cov = road_covariance(A, G, B1, C, D, road_modes(road))
    >>> def whole(k):  # Bartels–Stewart on set k's whole augmented system
    ...     A_a = np.block([[A[k], M[k]], [np.zeros((road.A.shape[0], 16)), road.A]])
    ...     B_a, C_a = np.vstack([B1[k], road.B]), np.hstack([C[k], C2[k]])
    ...     return C_a @ solve_continuous_lyapunov(A_a, -0.5 * B_a @ B_a.T) @ C_a.T
    >>> print(np.sqrt(cov[:, 0, 0]).round(4), np.allclose(cov, [whole(k) for k in range(3)], rtol=1e-8))
    [0.6927 0.6714 0.659 ] True

    A loop takes the block solve, one system without the batch axis:

    >>> from fullcar.design import static_controller
    >>> from fullcar.vehicle import Vehicle
    >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), loop.road_input_positions(), 20.0)
    >>> rm = loop.road_matrices(["z_s_ddot", "suspension_travel"])
    >>> _, B1, _ = augmented_system(rm.A, rm.G, rm.C, rm.D, road, rm.outputs)
    >>> cov = road_covariance(rm.A, rm.G, B1, rm.C, rm.D, road_modes(road), feedback=True)
    >>> print(np.sqrt(np.diag(cov)).round(4))
    [0.6551 0.0114]
    """
    single = np.ndim(A) == 2
    if single and not (feedback or rates):  # one passive system: its 2-D products cost less than a batch of one
        A, G, B1, C, D = (np.asarray(X, dtype=float) for X in (A, G, B1, C, D))
        _check_shapes(A, G, B1, C, D, road)
        return _cascade(A, G, B1, C, D, road, rates)
    A, G, B1, C, D = (np.asarray(X, dtype=float)[None] if single else np.asarray(X, dtype=float)
                      for X in (A, G, B1, C, D))
    _check_shapes(A, G, B1, C, D, road)
    if rates:
        C2, top = D @ road.H, {"axis": (0, 2), "initial": 0.0}
        white = np.abs(C @ B1 + C2 @ road.B).max(**top)
        scale = (np.abs(C).max(**top) * np.abs(B1).max(initial=0.0)
                 + np.abs(C2).max(**top) * np.abs(road.B).max(initial=0.0) + 1e-300)
        bad = np.flatnonzero(white > 1e-9 * scale)
        if bad.size:
            raise InputError(f"rates: the rates of outputs {bad.tolist()} (rows of C) have a white part on this road, "
                             "so their variance is infinite")
        # ẏ = C ẋ + D H ζ̇ = C A x + C G H ζ + D (H A_w) ζ: rows on the road inputs and their rates, [H; H A_w].
        C, D = np.concatenate([C, C @ A], axis=1), np.concatenate(
            [np.concatenate([D, np.zeros_like(D)], axis=2), np.concatenate([C @ G, D], axis=2)], axis=1)
    if A.shape[0] == 0:  # an empty batch: no system, no covariance
        return np.zeros((0, C.shape[1], C.shape[1]))
    if not feedback:
        cov = _cascade(A, G, B1, C, D, road, rates)
        return cov[0] if single else cov
    cov = [_blocks(A[k], G[k], B1[k], C[k], D[k], road, rates) for k in range(A.shape[0])]
    return cov[0] if single else np.stack(cov)


def _check_shapes(A, G, B1, C, D, road: RoadModes) -> None:
    k, nn = road.H.shape[0], road.B.shape[1]
    arrays = (A, G, B1, C, D)
    if all(X.ndim == A.ndim for X in arrays) and A.ndim in (2, 3):
        N, n, ny = A.shape[:-2], A.shape[-1], C.shape[-2]
        if tuple(X.shape for X in arrays) == (N + (n, n), N + (n, k), N + (n, nn), N + (ny, n), N + (ny, k)):
            return
    raise InputError(f"road_covariance: expected A ([N,] n, n), G ([N,] n, k), B1 ([N,] n, nn), C ([N,] ny, n) and "
                     f"D ([N,] ny, k), with the road's k = {k} inputs and nn = {nn} noises; got "
                     + ", ".join(f"{name} {X.shape}" for name, X in zip(("A", "G", "B1", "C", "D"), arrays)))


def _eigenbasis(A):
    """λ ([N,] n), V, V⁻¹ of every system, complex, and κ ([N]), a bound on each κ₂(V); refuses unstable ones.

    One system's (λ, V) (A of shape (n, n) or (1, n, n)) is :func:`_state_eigen`'s, shared with the check
    of its time scales.
    """
    if A.ndim == 2 or A.shape[0] == 1:
        lam, V = _state_eigen(A.reshape(A.shape[-2:]))
        lam, V = lam.reshape(A.shape[:-1]), V.reshape(A.shape)
    else:
        lam, V = np.linalg.eig(A)
        lam, V = lam.astype(complex, copy=False), V.astype(complex, copy=False)  # NumPy returns real ones when it can
    each = lam if lam.ndim == 2 else lam[None]  # one row per system (n may be 0)
    unstable = each.real.max(axis=1, initial=-np.inf) >= 0
    if unstable.any():
        unstable = np.flatnonzero(unstable)
        k = int(unstable[0])
        worst = each[k][np.argmax(each[k].real)]
        worst = worst.real if worst.imag == 0 else worst  # as eigvals gives it: 1, not 1+0j
        if A.ndim == 2:  # one system: said as the Schur path says it
            raise InputError(f"system: not asymptotically stable (eigenvalue {worst:.4g}); a "
                             "stationary response needs every eigenvalue in the open left half-plane")
        raise InputError(f"system: {unstable.size} of {each.shape[0]} systems are not asymptotically stable (first: "
                         f"set {k}, eigenvalue {worst:.4g}); a stationary response needs "
                         "every eigenvalue in the open left half-plane")
    V_inv = np.linalg.inv(V)
    # ‖V‖_F ‖V⁻¹‖_F ≥ κ₂(V), a cheap and conservative test; LAPACK's eigenvectors have unit norm, so ‖V‖_F = √n.
    return lam, V, V_inv, np.sqrt(A.shape[-1] * np.square(V_inv.view(float)).sum(axis=(-2, -1)))


def _cascade(A, G, B1, C, D, road: RoadModes, rates: bool):
    """Σ_y of passive systems in the eigenbases, every system at once.

    With M̃ = V⁻¹MW, B̃ = V⁻¹B_1, X = V⁻¹P12W⁻ᵀ and Y = V⁻¹P11V⁻ᵀ,

        X = −V⁻¹(M P22 + q B_1 B_wᵀ)W⁻ᵀ ⊘ (λ_i + μ_j),
        Y = −(M̃ Xᵀ + X M̃ᵀ + q B̃ B̃ᵀ) ⊘ (λ_i + λ_j),
        Σ_y = (CV) Y (CV)ᵀ + 2 sym((CV) X (C_2W)ᵀ) + C_2 P22 C_2ᵀ,

    so that the road's factors are shared and P11, P12 are never formed:
    [V⁻¹G | V⁻¹B_1] times the road's coupling gives M̃ and X's right-hand
    side in one product of k + nn columns. What depends on the systems alone
    (λ, V⁻¹, V⁻¹G, CV, λ_i + λ_j: :func:`_factors`) is made once per system
    (:func:`_one_factors`), and the road's factors once per road and speed
    (:meth:`RoadModes.at_speed`): a system analysed before, at a new speed or
    on a new road, costs the dozen small products below. Systems whose
    eigenvectors are too ill-conditioned (κ(V) > CASCADE_CONDITION_LIMIT) are
    solved by blocks.
    """
    single = A.ndim == 2
    f = _one_factors(_Content(A, G, C, D)) if single or A.shape[0] == 1 else _factors(A, G, C, D)
    if single and f.fallback.size:
        return _blocks(A, G, B1, C, D, road, rates)
    if not single and f.fallback.size == A.shape[0] > 0:
        return np.stack([_blocks(A[j], G[j], B1[j], C[j], D[j], road, rates) for j in range(A.shape[0])])
    q, nw = road.intensity, road.A.shape[0]
    Bt = f.V_inv @ B1
    both = _shared_right(np.concatenate([f.VG, Bt], axis=-1), road._coupling)
    Mt, X = both[..., :nw], both[..., nw:]
    _, HW, HPH = road._rows(rates)
    X /= -(f.lam[..., :, None] + road.mu)
    MXt = Mt @ _swap(X)
    Y = -(MXt + _swap(MXt) + q * Bt @ _swap(Bt)) / f.lam_sum
    cross = (f.CV @ X @ _swap(_shared_right(f.D, HW))).real
    cov = (f.CV @ Y @ _swap(f.CV)).real + cross + _swap(cross) + _shared_right(D, HPH) @ _swap(D)
    for j in () if single else f.fallback:
        cov[j] = _blocks(A[j], G[j], B1[j], C[j], D[j], road, rates)
    return 0.5 * (cov + _swap(cov))


class _Factors(NamedTuple):
    """What :func:`_cascade` needs of N systems (or one, without the leading axis) that depends on them alone."""

    lam: np.ndarray       # ([N,] n) eigenvalues of A
    V_inv: np.ndarray     # ([N,] n, n) inverse eigenvectors
    fallback: np.ndarray  # indices of the systems with κ₂(V) ≤ ‖V‖_F ‖V⁻¹‖_F above CASCADE_CONDITION_LIMIT
    lam_sum: np.ndarray   # ([N,] n, n) λ_i + λ_j
    VG: np.ndarray        # ([N,] n, k) V⁻¹ G
    CV: np.ndarray        # ([N,] ny, n) C V
    D: np.ndarray         # ([N,] ny, k) D, complex


def _factors(A, G, C, D) -> _Factors:
    """:class:`_Factors` of systems (N, …)."""
    lam, V, V_inv, kappa = _eigenbasis(A)
    ill = kappa > CASCADE_CONDITION_LIMIT  # one system's: a bool, whose np.flatnonzero costs more than the test
    fallback = np.flatnonzero(ill) if np.ndim(ill) else np.arange(int(ill))
    return _Factors(lam, V_inv, fallback, lam[..., :, None] + lam[..., None, :],
                    V_inv @ G, C @ V, D.astype(complex))


class _Content:
    """Arrays as a cache key: hashed and compared by their shapes and bytes, carrying the arrays themselves.

    A car's matrices are fixed by its parameters; keyed by content, a cache of
    what is derived from them is exact (changed matrices are another key) and
    serves a Vehicle, a loop or a user's system alike. Hashing the bytes costs
    a few microseconds for a 16-state car.
    """

    __slots__ = ("arrays", "_key", "_hash")

    def __init__(self, *arrays):
        self.arrays = arrays
        self._key = tuple([X.shape for X in arrays]), b"".join([X.tobytes() for X in arrays])  # lists: no generator
        self._hash = hash(self._key)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other) -> bool:
        return isinstance(other, _Content) and self._key == other._key


def _state_eigen(A) -> tuple[np.ndarray, np.ndarray]:
    """(λ, V) of one state matrix A (n, n) by ``np.linalg.eig``, complex and read-only, once per content of A.

    The first analysis of a passive car in its eigenbasis needs both the
    eigenvalues, for the check of its time scales
    (:func:`fullcar.analysis.signals.road_system` with ``eigenbasis=True``),
    and the eigenvectors, for :func:`road_covariance`: one decomposition
    serves both (an ``eig`` of full8's 16 states costs about what a cold
    covariance's products do). Keyed by the bytes of A (:class:`_Content`):
    another matrix is another key, never served this one's decomposition.

    Parameters
    ----------
    A : ndarray (n, n)
        A finite state matrix, 1/s.

    Returns
    -------
    lam : ndarray (n,), complex
        Its eigenvalues, 1/s, in LAPACK's order.
    V : ndarray (n, n), complex
        The eigenvectors (unit columns), A V = V diag(λ).

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis.lyapunov import _state_eigen
    >>> from fullcar.vehicle import Vehicle
    >>> A = Vehicle("quarter2").state_space()[0]
    >>> lam, V = _state_eigen(A)
    >>> print(bool(np.allclose(A @ V, V * lam)), _state_eigen(A.copy())[0] is lam, lam.flags.writeable)
    True True False
    """
    return _one_eigen(_Content(np.asarray(A, dtype=float)))


@functools.lru_cache(maxsize=64)
def _one_eigen(content: _Content) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_state_eigen`, computed once per content."""
    lam, V = np.linalg.eig(content.arrays[0])
    lam, V = lam.astype(complex, copy=False), V.astype(complex, copy=False)  # NumPy returns real ones when it can
    lam.flags.writeable = V.flags.writeable = False
    return lam, V


@functools.lru_cache(maxsize=64)
def _one_factors(content: _Content) -> _Factors:
    """:func:`_factors` of one system (A, G, C, D), once per content, read-only.

    The analyses of one car at many speeds and on many roads factor it once
    per set of outputs.
    """
    f = _factors(*content.arrays)
    for array in f:
        array.flags.writeable = False
    return f


def _blocks(A, G, B1, C, D, road: RoadModes, rates: bool):
    """Σ_y of one system by Bartels–Stewart on the blocks, from the Schur forms of A and A_w, balanced.

    The road is in its balanced basis (see :class:`RoadModes`); the system's
    states are balanced by gebal on the augmented matrix [[A, M], [0, A_w]]:
    D⁻¹ A D on the state x = D s.
    """
    q = road.intensity
    M = G @ road._H
    n, nw = A.shape[0], road.A.shape[0]
    augmented = np.zeros((n + nw, n + nw))
    augmented[:n, :n], augmented[:n, n:], augmented[n:, n:] = A, M, road._A
    d = _balance(augmented)[:n]
    A = A * (d[None, :] / d[:, None])
    M, B1, C = M / d[:, None], B1 / d[:, None], C * d[None, :]
    a = schur(A)
    if a.max_real() >= 0:
        lam = np.linalg.eigvals(A)
        raise InputError(f"system: not asymptotically stable (eigenvalue {lam[np.argmax(lam.real)]:.4g}); a "
                         "stationary response needs every eigenvalue in the open left half-plane")
    P22 = road._P
    P12 = sylvester(a, road._schur, -(M @ P22 + q * B1 @ road._B.T), trans_b=True)
    MP = M @ P12.T
    P11 = lyapunov(a, -(MP + MP.T + q * B1 @ B1.T))
    C2 = D @ road._rows(rates)[0]
    cross = C @ P12 @ C2.T
    cov = C @ P11 @ C.T + cross + cross.T + C2 @ P22 @ C2.T
    return 0.5 * (cov + cov.T)
