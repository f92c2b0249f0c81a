"""Named python-control blocks of the road, for users who build interconnections.

The road models that fullcar's analyses and designs use are NumPy matrices
from :mod:`fullcar.road.statespace`, the one place where the road becomes a
linear system, with its white-noise convention
(:data:`~fullcar.road.statespace.NOISE_INTENSITY` = ½) and its Padé
diagnostics. This module is a different product: ``control.StateSpace``
blocks with named signals, driven by the same unit white noise, to connect
with ``control.interconnect`` or ``series``. They are the first-order
elevation filter (with the closed forms of its output's PSD and variance),
integrated white noise, and :func:`pade_delay`, a named view of
:func:`~fullcar.road.statespace.pade_state_space`.

The first-order filter

    ż = −2π n00 v z + 2π n0 √(G_d(n0) v) w

driven by the unit white noise w gives the one-sided PSD G(f) = G_d(n0) n0² v /
(f² + (n00 v)²) (m²/Hz), which is ISO 8608's w = 2 line G_d(n0) n0² v / f²
above the corner f = n00 v, and the stationary variance σ² = π G_d(n0) n0² /
(2 n00) (m²), for any speed.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import finite_array, positive

from .iso8608 import RoadSpectrum, check_spectrum
from .statespace import pade_state_space

if TYPE_CHECKING:  # python-control is imported only when a block is built
    import control

__all__ = [
    "shaping_filter",
    "shaping_filter_psd_hz",
    "shaping_filter_variance",
    "integrated_white_noise",
    "pade_delay",
]


def _check_w2(spectrum: RoadSpectrum) -> None:
    check_spectrum(spectrum)
    if not math.isclose(spectrum.waviness, 2.0):
        raise InputError(f"waviness: the first-order road filters model w = 2 only, got {spectrum.waviness}")


def shaping_filter(spectrum: RoadSpectrum, speed: float, n00: float | None = None,
                   noise: str = "w", output: str = "z", name: str = "road") -> "control.StateSpace":
    """First-order filter from unit white noise (see the module doc) to road elevation (m).

    ``n00`` (cycles/m) is the corner frequency; default the band's lower edge.
    Signals: input ``noise``, state and output ``output``.

    Parameters
    ----------
    spectrum : RoadSpectrum
        The track's spectrum; waviness must be 2.
    speed : float
        Forward speed v, m/s (> 0).
    n00 : float, optional
        Corner spatial frequency, cycles/m (> 0); default ``spectrum.band[0]``.
    noise : str, optional
        Name of the white-noise input.
    output : str, optional
        Name of the elevation output (m); the state is ``output + "_state"``.
    name : str, optional
        Name of the system.

    Returns
    -------
    control.StateSpace
        One state, one input (``noise``), one output (``output``, m).

    Examples
    --------
    The stationary variance from the Lyapunov equation A P + P Aᵀ + ½ B Bᵀ = 0
    equals the closed form π G_d(n0) n0² / (2 n00), at any speed:

    >>> from scipy.linalg import solve_continuous_lyapunov
    >>> from fullcar.road import NOISE_INTENSITY, RoadSpectrum, shaping_filter, shaping_filter_variance
    >>> road = RoadSpectrum.from_class("C")
    >>> block = shaping_filter(road, speed=20.0)
    >>> P = solve_continuous_lyapunov(block.A, -NOISE_INTENSITY * block.B @ block.B.T)
    >>> print(block.input_labels, block.output_labels, f"{P[0, 0]:.4e} {shaping_filter_variance(road):.4e} m^2")
    ['w'] ['z'] 3.6557e-04 3.6557e-04 m^2
    """
    _check_w2(spectrum)
    v = positive("speed", speed, "m/s")
    n00 = positive("n00", spectrum.band[0] if n00 is None else n00, "cycles/m")
    return _elevation_block(-2 * math.pi * n00 * v, spectrum, v, noise, output, name)


def _elevation_block(a: float, spectrum: RoadSpectrum, v: float, noise: str, output: str,
                     name: str) -> "control.StateSpace":
    """ż = a z + 2π n0 √(G_d(n0) v) w, y = z: both first-order road models, with their signal names."""
    import control  # lazily: `fullcar road` and `import fullcar.road` need no python-control

    b = 2 * math.pi * spectrum.n0 * math.sqrt(spectrum.gd0 * v)
    return control.ss([[a]], [[b]], [[1.0]], [[0.0]], inputs=[noise], outputs=[output],
                      states=[f"{output}_state"], name=name)


def shaping_filter_psd_hz(spectrum: RoadSpectrum, speed: float, f, n00: float | None = None) -> np.ndarray:
    """Closed-form one-sided PSD (m²/Hz) of :func:`shaping_filter`'s output at ``f`` (Hz).

    Parameters
    ----------
    spectrum : RoadSpectrum
        The track's spectrum (G_d(n0), n0; waviness 2).
    speed : float
        Forward speed v, m/s (> 0).
    f : array_like
        Frequencies, Hz.
    n00 : float, optional
        Corner spatial frequency, cycles/m; default ``spectrum.band[0]``.

    Returns
    -------
    ndarray
        G_d(n0) n0² v / (f² + (n00 v)²), m²/Hz, the shape of ``f``.

    Examples
    --------
    Well above the corner n00·v = 0.22 Hz the filter follows ISO 8608's line:

    >>> from fullcar.road import RoadSpectrum, shaping_filter_psd_hz
    >>> road = RoadSpectrum.from_class("C")
    >>> ratio = shaping_filter_psd_hz(road, 20.0, 10.0) / road.temporal_psd_hz(10.0, 20.0)
    >>> print(round(float(ratio), 4))
    0.9995
    """
    check_spectrum(spectrum)
    v = positive("speed", speed, "m/s")
    n00 = spectrum.band[0] if n00 is None else positive("n00", n00, "cycles/m")
    f = finite_array("f", f)
    return spectrum.gd0 * spectrum.n0**2 * v / (f**2 + (n00 * v) ** 2)


def shaping_filter_variance(spectrum: RoadSpectrum, n00: float | None = None) -> float:
    """Closed-form stationary variance (m²) of :func:`shaping_filter`'s output.

    Parameters
    ----------
    spectrum : RoadSpectrum
        The track's spectrum (G_d(n0), n0; waviness 2).
    n00 : float, optional
        Corner spatial frequency, cycles/m; default ``spectrum.band[0]``.

    Returns
    -------
    float
        σ² = π G_d(n0) n0² / (2 n00), m², independent of speed.

    Examples
    --------
    It is the integral of :func:`shaping_filter_psd_hz` over all frequencies:

    >>> import numpy as np
    >>> from scipy.integrate import quad
    >>> from fullcar.road import RoadSpectrum, shaping_filter_psd_hz, shaping_filter_variance
    >>> road = RoadSpectrum.from_class("C")
    >>> area, _ = quad(lambda f: shaping_filter_psd_hz(road, 20.0, f), 0, np.inf)
    >>> print(f"{shaping_filter_variance(road):.5e} {area:.5e} m^2")
    3.65567e-04 3.65567e-04 m^2
    """
    n00 = check_spectrum(spectrum).band[0] if n00 is None else positive("n00", n00, "cycles/m")
    return math.pi * spectrum.gd0 * spectrum.n0**2 / (2 * n00)


def integrated_white_noise(spectrum: RoadSpectrum, speed: float, noise: str = "w", output: str = "z",
                           name: str = "road") -> "control.StateSpace":
    """ż = 2π n0 √(G_d(n0) v) w: exactly the w = 2 PSD G_d(n0) n0² v / f² (not stationary).

    Parameters
    ----------
    spectrum, speed, noise, output, name
        As in :func:`shaping_filter`.

    Returns
    -------
    control.StateSpace
        One integrator state, input ``noise``, output ``output`` (m).

    Examples
    --------
    |H(i2πf)|² times the unit noise PSD is ISO 8608's G(f) without band limits:

    >>> import math
    >>> from fullcar.road import RoadSpectrum, integrated_white_noise
    >>> road = RoadSpectrum.from_class("C")
    >>> H = integrated_white_noise(road, speed=20.0)(2j * math.pi * 2.0)
    >>> print(f"{abs(H) ** 2:.4e} {road.temporal_psd_hz(2.0, 20.0, band_limited=False):.4e} m^2/Hz")
    1.2800e-05 1.2800e-05 m^2/Hz
    """
    _check_w2(spectrum)
    return _elevation_block(0.0, spectrum, positive("speed", speed, "m/s"), noise, output, name)


def pade_delay(delay: float, order: int, input: str = "front", output: str = "rear",
               name: str = "delay") -> "control.StateSpace":
    """[order/order] Padé approximation of e^{−s·delay} (delay in s) as a named state-space block.

    A named view of :func:`fullcar.road.statespace.pade_state_space`'s
    cascade of all-pass sections, the one every road model uses; its phase
    error is :func:`~fullcar.road.statespace.pade_phase_error`.

    Parameters
    ----------
    delay : float
        τ, s (> 0), e.g. wheelbase over speed.
    order : int
        Numerator and denominator degree, 1 to 10.
    input : str, optional
        Name of the input signal.
    output : str, optional
        Name of the delayed output signal.
    name : str, optional
        Name of the system; its states are ``name + "_x0"``, ...

    Returns
    -------
    control.StateSpace
        ``order`` states, one input, one output.

    Examples
    --------
    The approximant is all-pass: unit magnitude, phase near −2πfτ at low f:

    >>> import numpy as np
    >>> from fullcar.road import pade_delay
    >>> block = pade_delay(0.145, order=4)
    >>> H = block(2j * np.pi * 3.0)
    >>> print(block.nstates, round(abs(H), 9), round(float(np.angle(H)), 3), round(-2 * np.pi * 3.0 * 0.145, 3))
    4 1.0 -2.733 -2.733
    """
    import control  # lazily: `fullcar road` and `import fullcar.road` need no python-control

    A, B, C, D = pade_state_space(delay, order)
    return control.ss(A, B, C, D, inputs=[input], outputs=[output], states=[f"{name}_x{i}" for i in range(len(A))],
                      name=name)

