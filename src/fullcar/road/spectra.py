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

from fullcar.validation import choice, contact_positions, finite_array
from fullcar.validation import speed as check_speed

from .coherence import COHERENCE, FRONT_REAR, isotropic_coherence
from .iso8608 import RoadSpectrum, check_spectrum

__all__ = ["cross_spectral_matrix"]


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

    Parameters
    ----------
    spectrum : RoadSpectrum
        The PSD of each track.
    positions : array_like, shape (r, 2)
        (x, y) of each road contact, m, x forward, y left.
    speed : float
        Forward speed, m/s (> 0).
    f : array_like, shape (k,)
        Frequencies, Hz.
    coherence : {"isotropic", "none", "identical"}, optional
        Coherency between parallel tracks: :func:`isotropic_coherence`,
        uncorrelated tracks, or the same track under both sides.
    front_rear : {"delay", "independent", "simultaneous"}, optional
        How a wheel relates to the one in front on its track (see above).

    Returns
    -------
    ndarray, shape (k, r, r), complex
        S(f), one-sided, m²/Hz; diagonal G(f), off-diagonal the coherency
        and delay.

    Examples
    --------
    On one track, the rear wheel sees the front wheel's input with the
    wheelbase delay: |S_rf| = G(f), phase −2πf·(x_f − x_r)/v:

    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum, cross_spectral_matrix
    >>> road = RoadSpectrum.from_class("C")
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> S = cross_spectral_matrix(road, wheels, speed=20.0, f=[2.0])
    >>> G = road.temporal_psd_hz(2.0, speed=20.0)
    >>> print(S.shape, round(abs(S[0, 2, 0]) / G, 6), round(float(np.angle(S[0, 2, 0])), 4),
    ...       round(-2 * np.pi * 2.0 * 2.9 / 20.0, 4))
    (1, 4, 4) 1.0 -1.8221 -1.8221
    >>> print(np.allclose(S[0], S[0].conj().T), 0 < (S[0, 1, 0] / G).real < 1)
    True True
    """
    check_spectrum(spectrum)
    positions = contact_positions("positions", positions)
    v = check_speed("speed", speed)
    choice("coherence", coherence, COHERENCE)
    choice("front_rear", front_rear, FRONT_REAR)
    f = finite_array("f", f, ndim=1)
    g = spectrum.temporal_psd_hz(f, v)
    n = f / v
    r = positions.shape[0]
    out = np.empty((f.size, r, r), dtype=complex)
    coherencies = {}  # by lateral distance: four wheels on two tracks have two
    for i in range(r):
        for j in range(i + 1):  # S is Hermitian: the upper triangle is the lower one conjugated
            lateral = abs(positions[i, 1] - positions[j, 1])
            if lateral < 1e-9 or coherence == "identical":
                gamma = 1.0
            elif coherence == "none":
                gamma = 0.0
            else:
                if lateral not in coherencies:
                    coherencies[lateral] = isotropic_coherence(n, lateral, spectrum.waviness)
                gamma = coherencies[lateral]
            lag = (positions[i, 0] - positions[j, 0]) / v
            if front_rear == "independent" and abs(lag) > 0:
                gamma = 0.0
            if front_rear == "simultaneous":
                lag = 0.0
            out[:, i, j] = g * gamma * np.exp(2j * math.pi * f * lag) if lag else g * gamma
            out[:, j, i] = np.conj(out[:, i, j])
    return out
