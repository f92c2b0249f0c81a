"""Cross-spectral density matrix of the road inputs under all wheels.

For wheels at (x_i, y_i) travelling at speed v over tracks with one-sided PSD
G(f) and coherency Γ_ij(n) (1 on one track), the one-sided cross-spectral
density matrix per Hz is

    S_ij(f) = G(f) · Γ_ij(f / v) · exp(i 2π f (x_i − x_j) / v),

defined so that S = E[R Rᴴ] per unit bandwidth, R the Fourier amplitudes of
the inputs; the response of outputs y = H(f) r is then S_y = H S Hᴴ. A wheel
a distance d behind another sees the same track d / v later: r_rear(t) =
r_front(t − d/v), R_rear = R_front e^{−i2πf d/v}.
"""

from __future__ import annotations

import math

import numpy as np

from fullcar.validation import check_matrix, choice, finite_array, positive

from .coherence import isotropic_coherence
from .iso8608 import RoadSpectrum
from .synthesis import COHERENCE_MODELS

__all__ = ["FRONT_REAR", "cross_spectral_matrix"]


FRONT_REAR = ("delay", "independent", "simultaneous")


def cross_spectral_matrix(spectrum: RoadSpectrum, positions, speed: float, f,
                          coherence: str = "isotropic", front_rear: str = "delay") -> np.ndarray:
    """S(f), shape (len(f), r, r), complex, m²/Hz, Hermitian at every f.

    ``positions`` (r, 2): (x, y) of each contact in m, as
    ``road_input_positions(params)`` of a generated model. ``front_rear``:
    "delay" (a wheel behind another sees its track later, the physics),
    "independent" (inputs at different x uncorrelated, as models that ignore
    the front-to-rear correlation assume) or "simultaneous" (a wheel behind
    another sees its track at the same time: τ = 0, fully correlated, the
    other reading of "without the wheelbase delay").
    """
    positions = check_matrix("positions", positions, (None, 2))
    v = positive("speed", speed, "m/s")
    choice("coherence", coherence, COHERENCE_MODELS)
    choice("front_rear", front_rear, FRONT_REAR)
    f = finite_array("f", f, ndim=1)
    g = spectrum.temporal_psd_hz(f, v)
    n = f / v
    r = positions.shape[0]
    out = np.empty((f.size, r, r), dtype=complex)
    for i in range(r):
        for j in range(r):
            lateral = abs(positions[i, 1] - positions[j, 1])
            if lateral < 1e-9 or coherence == "identical":
                gamma = np.ones_like(n)
            elif coherence == "none":
                gamma = np.zeros_like(n)
            else:
                gamma = isotropic_coherence(n, lateral, spectrum.waviness)
            lag = (positions[i, 0] - positions[j, 0]) / v
            if front_rear == "independent" and abs(lag) > 0:
                gamma = np.zeros_like(n)
            if front_rear == "simultaneous":
                lag = 0.0
            out[:, i, j] = g * gamma * np.exp(2j * math.pi * f * lag)
    return out
