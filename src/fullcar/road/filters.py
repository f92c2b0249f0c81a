"""State-space road models: shaping filter, integrated white noise, Padé delay.

White-noise convention: ``w`` has a one-sided PSD of 1 per Hz, i.e.
E[w(t) w(t+τ)] = ½ δ(τ) — intensity ``NOISE_INTENSITY`` = ½ in the Lyapunov
equation A P + P Aᵀ + ½ B Bᵀ = 0. With it the first-order filter

    ż = −2π n00 v z + 2π n0 √(G_d(n0) v) w

gives the one-sided PSD G(f) = G_d(n0) n0² v / (f² + (n00 v)²) (m²/Hz), which
is ISO 8608's w = 2 line G_d(n0) n0² v / f² above the corner f = n00 v, and
the stationary variance σ² = π G_d(n0) n0² / (2 n00) (m²), for any speed.
"""

from __future__ import annotations

import math

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import finite_array, positive

from .iso8608 import RoadSpectrum

__all__ = [
    "NOISE_INTENSITY",
    "shaping_filter",
    "shaping_filter_psd_hz",
    "shaping_filter_variance",
    "integrated_white_noise",
    "pade_delay",
    "pade_phase_error",
    "pade_bandwidth",
]

#: Two-sided intensity of the unit white noise the filters expect (see module doc).
NOISE_INTENSITY = 0.5


def _check_w2(spectrum: RoadSpectrum) -> None:
    if not math.isclose(spectrum.waviness, 2.0):
        raise InputError(f"waviness: the first-order road filters model w = 2 only, got {spectrum.waviness}")


def shaping_filter(spectrum: RoadSpectrum, speed: float, n00: float | None = None,
                   noise: str = "w", output: str = "z", name: str = "road") -> "control.StateSpace":
    """First-order filter from unit white noise (see module doc) to road elevation (m).

    ``n00`` (cycles/m) is the corner frequency; default the band's lower edge.
    Signals: input ``noise``, state and output ``output``.
    """
    import control  # lazily: `fullcar road` and `import fullcar.road` need no python-control

    _check_w2(spectrum)
    v = positive("speed", speed, "m/s")
    n00 = positive("n00", spectrum.band[0] if n00 is None else n00, "cycles/m")
    a = -2 * math.pi * n00 * v
    b = 2 * math.pi * spectrum.n0 * math.sqrt(spectrum.gd0 * v)
    return control.ss([[a]], [[b]], [[1.0]], [[0.0]], inputs=[noise], outputs=[output],
                      states=[f"{output}_state"], name=name)


def shaping_filter_psd_hz(spectrum: RoadSpectrum, speed: float, f, n00: float | None = None) -> np.ndarray:
    """Closed-form one-sided PSD (m²/Hz) of :func:`shaping_filter`'s output at ``f`` (Hz)."""
    v = positive("speed", speed, "m/s")
    n00 = spectrum.band[0] if n00 is None else positive("n00", n00, "cycles/m")
    f = finite_array("f", f)
    return spectrum.gd0 * spectrum.n0**2 * v / (f**2 + (n00 * v) ** 2)


def shaping_filter_variance(spectrum: RoadSpectrum, n00: float | None = None) -> float:
    """Closed-form stationary variance (m²) of :func:`shaping_filter`'s output."""
    n00 = spectrum.band[0] if n00 is None else positive("n00", n00, "cycles/m")
    return math.pi * spectrum.gd0 * spectrum.n0**2 / (2 * n00)


def integrated_white_noise(spectrum: RoadSpectrum, speed: float, noise: str = "w", output: str = "z",
                           name: str = "road") -> "control.StateSpace":
    """ż = 2π n0 √(G_d(n0) v) w: exactly the w = 2 PSD G_d(n0) n0² v / f² (not stationary)."""
    import control  # lazily: `fullcar road` and `import fullcar.road` need no python-control

    _check_w2(spectrum)
    v = positive("speed", speed, "m/s")
    b = 2 * math.pi * spectrum.n0 * math.sqrt(spectrum.gd0 * v)
    return control.ss([[0.0]], [[b]], [[1.0]], [[0.0]], inputs=[noise], outputs=[output],
                      states=[f"{output}_state"], name=name)


def pade_delay(delay: float, order: int, input: str = "front", output: str = "rear",
               name: str = "delay") -> "control.StateSpace":
    """[order/order] Padé approximation of e^{−s·delay} (delay in s) as a named state-space block."""
    import control  # lazily: `fullcar road` and `import fullcar.road` need no python-control

    delay = positive("delay", delay, "s")
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 10:
        raise InputError(f"order: must be an integer from 1 to 10 (higher orders are ill-conditioned), got {order!r}")
    num, den = control.pade(delay, order)
    system = control.ss(control.tf(num, den))
    return control.ss(system.A, system.B, system.C, system.D, inputs=[input], outputs=[output],
                      states=[f"{name}_x{i}" for i in range(system.nstates)], name=name)


def pade_phase_error(delay: float, order: int, f) -> np.ndarray:
    """|phase error| (rad) of :func:`pade_delay` against e^{−i2πf·delay} at ``f`` (Hz).

    The Padé approximant is all-pass, so its magnitude is exact and the phase
    is all the error there is.
    """
    block = pade_delay(delay, order)
    f = finite_array("f", f)
    response = np.asarray(block(2j * math.pi * f)).reshape(f.shape)
    error = np.angle(response * np.exp(2j * math.pi * f * delay))
    return np.abs(error)


def pade_bandwidth(delay: float, order: int, tolerance: float = 0.01) -> float:
    """Highest frequency (Hz) up to which :func:`pade_delay`'s phase error stays below ``tolerance`` (rad)."""
    delay = positive("delay", delay, "s")
    tolerance = positive("tolerance", tolerance, "rad")
    # The error grows monotonically until it wraps, well before ωτ = 2π(order + 2);
    # scan up to there in steps of 1/2000 of a cycle of the delay.
    f = np.arange(1, (order + 2) * 2000 + 1) / (2000 * delay)
    error = pade_phase_error(delay, order, f)
    above = np.flatnonzero(error >= tolerance)
    return float(f[above[0] - 1]) if above.size and above[0] > 0 else float("inf")
