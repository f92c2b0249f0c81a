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
(split into the road's and the car's parts, :func:`.lyapunov.road_covariance`).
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

import numpy as np

from fullcar.errors import InputError
from fullcar.road.iso8608 import RoadSpectrum
from fullcar.road.statespace import RoadRateModel, road_rate_model

from .lyapunov import _Content, road_covariance, road_modes
from .results import Result
from .signals import road_system

__all__ = ["CovarianceResponse", "covariance_rms", "augmented_system"]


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
    H = _road_terms(road)[0]
    return G @ H, _white_input(A, G, C, D, road, outputs), D @ H  # M = G_r C_w A_w⁻¹ + G_ṙ C_w, C_2 likewise


def _white_input(A, G, C, D, road: RoadRateModel, outputs=None):
    """B_1 = G_ṙ D_w − X_r R_w of :func:`augmented_system`, with its refusals (all :func:`road_covariance` needs)."""
    nr = G.shape[-1] // 2
    R_w = _road_terms(road)[1]
    X_r, static, direct = _static_map(A, G, C, D, road.speed_scaling[0] if road.speed_scaling else road)
    names = list(outputs) if outputs is not None else [f"output {i}" for i in range(C.shape[-2])]
    if static:
        raise InputError(f"outputs: {', '.join(names[i] for i in static)} respond statically to the road level, so "
                         "their variance on an ISO 8608 road is unbounded; use relative outputs (accelerations, "
                         "working spaces, tyre deflections)")
    if direct:
        raise InputError(f"outputs: {', '.join(names[i] for i in direct)} feel the road rate directly (tyre damping), "
                         "which is white on this road, so their variance is infinite; give rate_cutoff (Hz) to "
                         "band-limit the road")
    return G[..., nr:] @ road.D - X_r @ R_w


def _static_map(A, G, C, D, unit: RoadRateModel):
    """(X_r = −A⁻¹G_r, outputs with a static response to the road level, outputs fed a white rate).

    Both refusals are the same at every speed and gain (R_w and D_w scale by √v g, :func:`_road_terms`), so
    they are decided on the 1 m/s model ``unit``, and for one system once per car, outputs and road
    (:func:`_one_static_map`, keyed by the matrices' content).
    """
    if A.ndim == 2:
        return _one_static_map(_Content(A, G, C, D), unit)
    return _decide(A, G, C, D, unit)


@functools.lru_cache(maxsize=64)
def _one_static_map(content: _Content, unit: RoadRateModel):
    """:func:`_decide` for one system (A, G, C, D), once per content and road (X_r read-only)."""
    X_r, static, direct = _decide(*content.arrays, unit)
    X_r.flags.writeable = False
    return X_r, static, direct


def _decide(A, G, C, D, unit: RoadRateModel):
    """:func:`_static_map`, computed; the refusals as tuples of output indices (in any set of a batch)."""
    nr = G.shape[-1] // 2
    G_r, D_r, D_d = G[..., :nr], D[..., :nr], D[..., nr:]
    _, R_w, R_w_size = _road_terms(unit)
    X_r = -np.linalg.solve(A, G_r)
    static = np.abs((C @ X_r + D_r) @ R_w).max(axis=-1)
    scale = (np.abs(C).sum(axis=-1) * np.abs(X_r).max(axis=(-2, -1))[..., None]
             + np.abs(D_r).sum(axis=-1)) * R_w_size + 1e-300
    dc, direct = static > 1e-9 * scale, np.abs(D_d @ unit.D).max(axis=-1) > 0
    if dc.ndim > 1:  # in any set of a batch
        dc, direct = dc.reshape(-1, dc.shape[-1]).any(axis=0), direct.reshape(-1, direct.shape[-1]).any(axis=0)
    # The indices from the few booleans in Python: np.flatnonzero's wrappers cost more than the test.
    return X_r, tuple(i for i, bad in enumerate(dc.tolist()) if bad), \
        tuple(i for i, bad in enumerate(direct.tolist()) if bad)


@functools.lru_cache(maxsize=64)
def _road_terms(road: RoadRateModel):
    """(H = [C_w A_w⁻¹; C_w], R_w = D_w − C_w A_w⁻¹ B_w, max |R_w|) of a road model, once per model.

    A model rescaled to a speed v with a gain g (``speed_scaling``) has the 1 m/s model's C_w A_w⁻¹, v
    times its C_w and √v g times its R_w.
    """
    if road.speed_scaling is not None:
        unit, v, gain = road.speed_scaling
        H, R_w, size = _road_terms(unit)
        r = H.shape[0] // 2
        factor = np.sqrt(v) * gain
        return np.vstack([H[:r], road.C]), factor * R_w, factor * size
    A_w, B_w, C_w = road.A, road.B, road.C
    stationary = np.linalg.solve(A_w.T, C_w.T).T if A_w.size else np.zeros((C_w.shape[0], 0))
    R_w = road.D - stationary @ B_w
    return np.vstack([stationary, C_w]), R_w, float(np.abs(R_w).max())


def covariance_rms(system, spectrum: RoadSpectrum, speed: float, outputs="all", *, coherence: str = "isotropic",
                   front_rear: str = "delay", pade_order: int = 8,
                   rate_cutoff: float | None = None) -> CovarianceResponse:
    """Stationary covariance and RMS of ``outputs`` of ``system`` on the road ``spectrum`` at ``speed`` (m/s).

    Parameters
    ----------
    system : RoadSystem
        The road-driven system (:class:`fullcar.loop.RoadSystem`: a Vehicle,
        a closed loop); it must be asymptotically stable. Its ``feedback``
        chooses the numerics (:func:`.lyapunov.road_covariance`): Schur
        forms for a loop, else the road's and the system's eigenbases.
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
    rm = road_system(system, outputs, eigenbasis=True)
    road = road_rate_model(spectrum, system.road_input_positions(), speed, coherence, front_rear, pade_order,
                           rate_cutoff)
    B1 = _white_input(rm.A, rm.G, rm.C, rm.D, road, rm.outputs)
    cov = road_covariance(rm.A, rm.G, B1, rm.C, rm.D, road_modes(road), feedback=system.feedback)
    return CovarianceResponse(tuple(rm.outputs), tuple(rm.units), cov, road)
