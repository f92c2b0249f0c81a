"""Stationary RMS of any outputs on a random road, exactly, by the Lyapunov equation.

The system (ż = A z + G w, y = C z + D w, w = [r, ṙ]) is driven by the road
model of :func:`fullcar.road.road_rate_model`: ζ̇ = A_w ζ + B_w n, ṙ = C_w ζ + D_w n. Integrating,
the road displacement splits into a random walk along the model's static
gain R_w = D_w − C_w A_w⁻¹ B_w and a stationary part,

    r = R_w ∫n dt + r_s,   r_s = C_w A_w⁻¹ ζ,

(an ISO 8608 road's level wanders without bound; only its common, in-phase
part does, since the left/right difference and the front/rear lag have no
static gain). With the system's static map X_r = −A⁻¹ G_r, the state
z̃ = z − X_r R_w ∫n is stationary:

    z̃̇ = A z̃ + G_r r_s + G_ṙ ṙ − X_r R_w n,
    y  = C z̃ + (C X_r + D_r) R_w ∫n + D_r r_s + D_ṙ ṙ.

Outputs with a static response to the wandering level ((C X_r + D_r) R_w ≠ 0,
e.g. the absolute heave) have no stationary variance and are refused; the
rest (accelerations, working spaces, tyre deflections and loads, …) follow
from the augmented system [z̃, ζ] and one Lyapunov solve,
A_a P + P A_aᵀ + ½ B_a B_aᵀ = 0 (``NOISE_INTENSITY`` = ½), Σ_y = C_a P C_aᵀ
(split into the road's and the car's parts, :mod:`.lyapunov`).
Outputs that feel the white rate directly (D_ṙ D_w ≠ 0: tyre damping in
wheel accelerations and tyre loads, on a road whose rate is white) have
infinite variance; give ``rate_cutoff`` to band-limit the road.

Accuracy against the spectral RMS (:func:`fullcar.analysis.road_response`
on an unlimited band): the coherence fit's error (≤ 0.3 % of the track PSD)
and the Padé delay's phase error; docs/analysis.md lists the measured
agreement.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import linalg

from fullcar.errors import InputError
from fullcar.road.iso8608 import RoadSpectrum
from fullcar.road.statespace import RoadRateModel, road_rate_model

from .lyapunov import RoadModes, cascade_covariance, road_modes
from .results import Result
from .signals import road_system
from fullcar.linalg.sylvester import Schur, lyapunov, schur, sylvester

__all__ = ["CovarianceResponse", "covariance_rms", "augmented_system", "triangular_covariance"]


@dataclass
class CovarianceResponse(Result):
    """Stationary output covariance on a random road.

    Attributes
    ----------
    outputs : tuple of str (ny,)
        Output names.
    units : tuple of str (ny,)
        SI unit of each output.
    covariance : ndarray (ny, ny)
        E[y yᵀ], in the product of the outputs' units.
    road : RoadRateModel
        The road model used (its ``fit_error`` and ``pade_order``).

    Examples
    --------
    >>> from fullcar.analysis.covariance import covariance_rms
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> result = covariance_rms(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0,
    ...                         ["z_s_ddot", "suspension_travel"])
    >>> print(result.covariance.shape, result.units, f"{result.of('suspension_travel') * 1e3:.2f} mm")
    (2, 2) ('m/s^2', 'm') 16.08 mm
    """

    outputs: tuple[str, ...]
    units: tuple[str, ...]
    covariance: np.ndarray
    road: RoadRateModel

    axis = None
    quantity = "rms"

    @property
    def values(self) -> np.ndarray:
        """RMS of each output (ny,), output units."""
        return np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))

    def _data(self) -> np.ndarray:
        return self.values

    def rms(self) -> dict[str, float]:
        """RMS of each output, output units (as :meth:`fullcar.analysis.SpectralResponse.rms`).

        Returns
        -------
        dict of str to float
            Output name → RMS.
        """
        return dict(zip(self.outputs, self.values.tolist()))


def augmented_system(A, G, C, D, road: RoadRateModel, outputs=None):
    """(M, B_1, C_2) of [z̃, ζ] driven by the road model's white noise (see the module doc).

    A_a = [[A, M], [0, A_w]], B_a = [B_1; B_w], C_a = [C, C_2]. A, G, C, D may
    carry a leading batch axis (N, …); so do the results. Raises InputError
    naming the outputs whose variance is infinite (in any set of a batch).

    Parameters
    ----------
    A : ndarray ([N,] nz, nz)
        The system matrix.
    G : ndarray ([N,] nz, 2r)
        Road input matrix, columns r (m) then ṙ (m/s).
    C : ndarray ([N,] ny, nz)
        Output matrix.
    D : ndarray ([N,] ny, 2r)
        Road feedthrough.
    road : RoadRateModel
        The road rates' white-noise model.
    outputs : sequence of str, optional
        Output names, for the error message.

    Returns
    -------
    M : ndarray ([N,] nz, nζ)
        Road states into the stationary system state z̃.
    B_1 : ndarray ([N,] nz, nn)
        White noise into z̃.
    C_2 : ndarray ([N,] ny, nζ)
        Road states into the outputs.

    Raises
    ------
    InputError
        Naming outputs with a static response to the road level, or with a
        direct feed of a white road rate.

    Examples
    --------
    The quarter car's absolute heave wanders with the road's level, and is refused:

    >>> from fullcar.analysis.covariance import augmented_system
    >>> from fullcar.errors import InputError
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0)
    >>> plant = car.road_matrices(["z_s_ddot"])
    >>> M, B1, C2 = augmented_system(plant.A, plant.G, plant.C, plant.D, road, plant.outputs)
    >>> print(M.shape, B1.shape, C2.shape)
    (4, 0) (4, 1) (1, 0)
    >>> plant = car.road_matrices(["z_s"])
    >>> try:
    ...     augmented_system(plant.A, plant.G, plant.C, plant.D, road, plant.outputs)
    ... except InputError as exc:
    ...     print(str(exc).split(",")[0])
    outputs: z_s respond statically to the road level
    """
    nr = G.shape[-1] // 2
    G_r, G_d = G[..., :nr], G[..., nr:]
    D_r, D_d = D[..., :nr], D[..., nr:]
    A_w, B_w, C_w, D_w = road.A, road.B, road.C, road.D
    stationary = np.linalg.solve(A_w.T, C_w.T).T if A_w.size else np.zeros((nr, 0))  # C_w A_w⁻¹
    R_w = D_w - stationary @ B_w
    X_r = -np.linalg.solve(A, G_r)
    static = np.abs((C @ X_r + D_r) @ R_w).max(axis=-1)
    scale = (np.abs(C).sum(axis=-1) * np.abs(X_r).max(axis=(-2, -1))[..., None]
             + np.abs(D_r).sum(axis=-1)) * np.abs(R_w).max() + 1e-300
    names = list(outputs) if outputs is not None else [f"output {i}" for i in range(C.shape[-2])]
    dc = np.flatnonzero((static > 1e-9 * scale).reshape(-1, len(names)).any(axis=0))
    if dc.size:
        raise InputError(f"outputs: {', '.join(names[i] for i in dc)} respond statically to the road level, so their "
                         "variance on an ISO 8608 road is unbounded; use relative outputs (accelerations, working "
                         "spaces, tyre deflections)")
    direct = np.flatnonzero((np.abs(D_d @ D_w).max(axis=-1) > 0).reshape(-1, len(names)).any(axis=0))
    if direct.size:
        raise InputError(f"outputs: {', '.join(names[i] for i in direct)} feel the road rate directly (tyre damping), "
                         "which is white on this road, so their variance is infinite; give rate_cutoff (Hz) to "
                         "band-limit the road")
    M = G_r @ stationary + G_d @ C_w
    B1 = G_d @ D_w - X_r @ R_w
    C2 = D_r @ stationary + D_d @ C_w
    return M, B1, C2


def covariance_rms(system, spectrum: RoadSpectrum, speed: float, outputs="all", *, coherence: str = "isotropic",
                   front_rear: str = "delay", pade_order: int = 8,
                   rate_cutoff: float | None = None) -> CovarianceResponse:
    """Stationary covariance and RMS of ``outputs`` of ``system`` on the road ``spectrum`` at ``speed`` (m/s).

    Parameters
    ----------
    system : RoadSystem
        The road-driven system (:class:`fullcar.loop.RoadSystem`: a Vehicle,
        a closed loop); it must be asymptotically stable. With ``feedback``
        the covariance is solved on Schur forms (:func:`triangular_covariance`),
        else in the road's and the system's eigenbases.
    spectrum : RoadSpectrum
        The track spectrum; w = 2 is modelled exactly (no band limit), other
        waviness by a rational fit over the band (see :mod:`fullcar.road.statespace`).
    speed : float
        m/s.
    outputs : str or list of str
        Output and/or state names, or "all"; each must have a finite
        stationary variance (no absolute heave; see the module doc).
    coherence, front_rear, pade_order, rate_cutoff
        The road model, see :func:`fullcar.road.road_rate_model`.

    Returns
    -------
    CovarianceResponse
        The (ny, ny) covariance and each output's RMS, in its unit.

    Examples
    --------
    The quarter car on a class C road at 20 m/s: the covariance RMS equals the
    spectral RMS of :func:`fullcar.analysis.road_response` over a band wide
    enough to stand for the unlimited road (0.01-200 Hz):

    >>> import numpy as np
    >>> from fullcar.analysis.covariance import covariance_rms
    >>> from fullcar.analysis import road_response
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> car, road = Vehicle("quarter2"), RoadSpectrum.from_class("C")
    >>> exact = covariance_rms(car, road, 20.0, ["z_s_ddot", "suspension_travel"])
    >>> wide = RoadSpectrum(road.gd0, band=(1e-4, 1e3))
    >>> spectral = road_response(car, wide, 20.0, np.geomspace(0.01, 200.0, 4000), ["z_s_ddot", "suspension_travel"])
    >>> print({k: round(v, 4) for k, v in exact.rms().items()})
    {'z_s_ddot': 0.817, 'suspension_travel': 0.0161}
    >>> print({k: round(v, 4) for k, v in spectral.rms().items()})
    {'z_s_ddot': 0.817, 'suspension_travel': 0.0161}
    """
    rm = road_system(system, outputs)
    road = road_rate_model(spectrum, system.road_input_positions(), speed, coherence, front_rear, pade_order,
                           rate_cutoff)
    M, B1, C2 = augmented_system(rm.A, rm.G, rm.C, rm.D, road, rm.outputs)
    if system.feedback:  # a loop's eigenvectors are too ill-conditioned for the eigenbasis cascade
        cov = triangular_covariance(rm.A, M, B1, rm.C, C2, road_modes(road))
    else:
        cov = cascade_covariance(rm.A[None], M[None], B1[None], rm.C[None], C2[None], road_modes(road))[0]
    return CovarianceResponse(tuple(rm.outputs), tuple(rm.units), cov, road)


class _RoadFactors(NamedTuple):
    """A road model in its balanced basis ζ = D_w ζ̃: D_w, the Schur form of D_w⁻¹A_wD_w, D_w⁻¹B_w, P̃22."""

    scale: np.ndarray
    A: np.ndarray
    schur: Schur
    B: np.ndarray
    P: np.ndarray


@functools.lru_cache(maxsize=64)
def _road_factors(road: RoadModes) -> _RoadFactors:
    """The road's part of :func:`triangular_covariance`; road models are cached, so each is factored once."""
    if road.A.shape[0] == 0:
        return _RoadFactors(np.ones(0), road.A, schur(road.A), road.B, road.P)
    # Each road state scaled to unit standard deviation (from a first, balanced solve), then solved again.
    d = linalg.matrix_balance(road.A, permute=False, separate=True)[1][0]
    for _ in range(2):
        A = road.A * (d[None, :] / d[:, None])
        B = road.B / d[:, None]
        w = schur(A)
        P = lyapunov(w, -road.intensity * B @ B.T)
        d = d * np.sqrt(np.diag(P))
    return _RoadFactors(d / np.sqrt(np.diag(P)), A, w, B, P)


def triangular_covariance(A, M, B1, C1, C2, road: RoadModes) -> np.ndarray:
    """Σ_y of y = C_1 z̃ + C_2 ζ for one system (see :mod:`.lyapunov`), by Bartels–Stewart on its blocks.

    The augmented matrix [[A, M], [0, A_w]] is block-triangular, so its
    Lyapunov equation splits into the road's (P22, solved once per road), a
    Sylvester equation for P12 and a Lyapunov equation for P11, all from the
    Schur forms of A and A_w. A closed loop's eigenvectors are too
    ill-conditioned for the eigenbasis route of :func:`.cascade_covariance`
    (κ(V) above its limit, so it would be solved twice); Schur vectors are
    orthogonal. Shapes as there, without the batch axis: returns (ny, ny).

    Both parts are solved in a balanced basis (LAPACK ``gebal``, powers of
    two, so exact): the road's own, and the system's from the augmented
    matrix. A loop's states span metres, radians and newtons; unscaled, the
    small entries of P carry the rounding error of the large ones (measured:
    up to 4·10⁻⁸ relative in RMS values, against about 10⁻¹² balanced).

    Parameters
    ----------
    A, M, B1, C1, C2, road
        As in :func:`.cascade_covariance`, for one system: no batch axis.

    Returns
    -------
    ndarray (ny, ny)
        Σ_y, as :func:`.cascade_covariance` returns it for each system.

    Raises
    ------
    InputError
        When an eigenvalue of A has a real part ≥ 0: no stationary response.

    Examples
    --------
    A skyhook loop on the quarter car (the route :func:`covariance_rms` takes
    for a loop), class C road at 20 m/s, against the eigenbasis cascade:

    >>> import numpy as np
    >>> from fullcar.analysis.covariance import augmented_system, triangular_covariance
    >>> from fullcar.analysis.lyapunov import cascade_covariance, road_modes
    >>> from fullcar.design import static_controller
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> from fullcar.vehicle import Vehicle
    >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
    >>> road = road_rate_model(RoadSpectrum.from_class("C"), loop.road_input_positions(), 20.0)
    >>> rm = loop.road_matrices(["z_s_ddot", "suspension_travel"])
    >>> M, B1, C2 = augmented_system(rm.A, rm.G, rm.C, rm.D, road, rm.outputs)
    >>> cov = triangular_covariance(rm.A, M, B1, rm.C, C2, road_modes(road))
    >>> batch = cascade_covariance(rm.A[None], M[None], B1[None], rm.C[None], C2[None], road_modes(road))
    >>> print(np.sqrt(np.diag(cov)).round(4), np.allclose(cov, batch[0], rtol=1e-10))
    [0.6551 0.0114] True
    """
    q = road.intensity
    rf = _road_factors(road)
    M = M * rf.scale[None, :]
    C2 = C2 * rf.scale[None, :]
    n, nw = A.shape[0], rf.A.shape[0]
    augmented = np.zeros((n + nw, n + nw))
    augmented[:n, :n], augmented[:n, n:], augmented[n:, n:] = A, M, rf.A
    d = linalg.matrix_balance(augmented, permute=False, separate=True)[1][0][:n]
    A = A * (d[None, :] / d[:, None])  # D⁻¹ A D on the state z̃ = D s
    M, B1, C1 = M / d[:, None], B1 / d[:, None], C1 * d[None, :]
    a = schur(A)
    if a.max_real() >= 0:
        lam = np.linalg.eigvals(A)
        raise InputError(f"system: not asymptotically stable (eigenvalue {lam[np.argmax(lam.real)]:.4g}); a "
                         "stationary response needs every eigenvalue in the open left half-plane")
    P22 = rf.P
    P12 = sylvester(a, rf.schur, -(M @ P22 + q * B1 @ rf.B.T), trans_b=True)
    MP = M @ P12.T
    P11 = lyapunov(a, -(MP + MP.T + q * B1 @ B1.T))
    cross = C1 @ P12 @ C2.T
    cov = C1 @ P11 @ C1.T + cross + cross.T + C2 @ P22 @ C2.T
    return 0.5 * (cov + cov.T)
