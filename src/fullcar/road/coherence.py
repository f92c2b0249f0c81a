"""Coherency between parallel road tracks.

For an isotropic road surface whose track PSD falls as n^(−w), the coherency
(cross-spectral density over PSD) of two tracks a distance B apart is
(Dodds & Robson 1973, J. Sound Vib. 31(2) 175-183)

    ρ(n) = 2^(1−ν) / Γ(ν) · (2πnB)^ν · K_ν(2πnB),   ν = w / 2,

which for w = 2 is ρ(n) = 2πnB · K₁(2πnB). It is real: isotropy makes the
cross-spectrum symmetric. ρ → 1 as nB → 0 and decays for nB ≳ 0.2.

Every road input model of :mod:`fullcar.road` and the analyses names its
choices from the two tuples here: :data:`COHERENCE` (between parallel
tracks) and :data:`FRONT_REAR` (between a wheel and the one ahead of it on
its track).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from fullcar.validation import finite_array, positive

__all__ = ["COHERENCE", "FRONT_REAR", "isotropic_coherence"]

#: Left/right coherence of parallel tracks: :func:`isotropic_coherence`,
#: independent tracks, or one track under both sides.
COHERENCE = ("isotropic", "none", "identical")
#: A wheel behind another on its track: sees the track later (the physics),
#: independently of it, or at the same time (τ = 0, fully correlated).
FRONT_REAR = ("delay", "independent", "simultaneous")


def isotropic_coherence(n, track_width: float, waviness: float = 2.0) -> np.ndarray:
    """Coherency ρ(n) of two tracks ``track_width`` (m) apart, at ``n`` (cycles/m).

    Parameters
    ----------
    n : array_like
        Spatial frequency, cycles/m (≥ 0).
    track_width : float
        Lateral distance between the tracks, m (> 0).
    waviness : float
        w of the track PSD n^(−w); the default 2 gives 2πnB·K₁(2πnB).

    Returns
    -------
    ndarray
        ρ(n), dimensionless, in [0, 1]; 1 at n = 0; the shape of ``n``.

    Examples
    --------
    For w = 2, ρ = x·K₁(x) with x = 2πnB; at x = 1 that is K₁(1) = 0.6019:

    >>> import math
    >>> from fullcar.road.coherence import isotropic_coherence
    >>> rho = isotropic_coherence([0.0, 1 / (2 * math.pi * 1.6), 0.5], track_width=1.6)
    >>> print([round(float(value), 4) for value in rho])
    [1.0, 0.6019, 0.0197]
    """
    n = finite_array("n", n)
    width = positive("track_width", track_width, "m")
    nu = positive("waviness", waviness) / 2.0
    x = 2.0 * math.pi * np.abs(n) * width
    out = np.ones_like(x)
    nonzero = x > 0
    xs = x[nonzero]
    if nu == 1.0:
        out[nonzero] = xs * special.k1(xs)
    else:
        out[nonzero] = 2.0 ** (1 - nu) / special.gamma(nu) * xs**nu * special.kv(nu, xs)
    return out
