"""Whole-body vibration: ISO 2631-1 frequency weightings and weighted RMS values.

The weightings are the products of a band limit (2nd-order Butterworth
high-pass at f1 and low-pass at f2), an acceleration-velocity transition and
an upward step, with the parameters of ISO 8041 (Table of weighting
parameters) for ISO 2631-1/-4:

    H_t(s) = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²),
    H_s(s) = (ω5/ω6)² · (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²),
    W(s)   = K · H_h(s) H_l(s) H_t(s) H_s(s).

Wk (vertical, seat surface) and Wd (horizontal) weight translations in
m/s²; We weights rotations in rad/s²; Wf is the motion-sickness weighting
(vertical, 0.1–0.5 Hz). The weighted RMS of an output whose PSD is S(f) is
a_w = (∫ |W(i2πf)|² S(f) df)^½.

In the time domain (ISO 2631-1 §6), :func:`weight_signal` applies a
weighting as a frequency-domain filter: the signal's DFT times W(i2πf) at
every bin, inverse DFT. That is the analogue weighting exactly at every bin
frequency, at any sampling rate below which the signal is band-limited (no
bilinear warping to correct): for a periodic record (``padding="periodic"``)
it is the steady-state response; otherwise the record is zero-padded to
twice its length, so that it starts from rest and the filter's tail does
not wrap around. On the weighted signal: the RMS, the running RMS (linear
integration, τ = 1 s, ISO 2631-1 eq. 2), MTVV (its maximum), VDV
(∫a_w⁴dt)^¼ and the crest factor (:func:`vibration_metrics`); the point
vibration total value a_v = (Σ k_j² a_wj²)^½ with the seat-surface
multiplying factors of ISO 2631-1 §8.2 (:data:`SEAT_SURFACE`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import choice, finite_array, non_negative, positive

__all__ = ["WEIGHTINGS", "SEAT_SURFACE", "SEAT_SURFACE_HEALTH", "Weighting", "weighting_response", "weighted_rms",
           "comfort_reactions", "weight_signal", "running_rms", "VibrationMetrics", "vibration_metrics",
           "point_vibration_total_value"]

_INF = math.inf


@dataclass(frozen=True)
class Weighting:
    """Parameters of one ISO 8041 frequency weighting (frequencies in Hz).

    Parameters
    ----------
    f1 : float
        High-pass corner of the band limit, Hz.
    f2 : float
        Low-pass corner of the band limit, Hz.
    f3 : float
        Acceleration-velocity transition numerator frequency, Hz (``inf``: none).
    f4 : float
        Acceleration-velocity transition denominator frequency, Hz.
    q4 : float
        Quality factor of the transition's denominator.
    f5 : float
        Upward step numerator frequency, Hz (``inf``: no step).
    q5 : float
        Quality factor of the step's numerator.
    f6 : float
        Upward step denominator frequency, Hz.
    q6 : float
        Quality factor of the step's denominator.
    gain : float, optional
        Overall gain K.

    Examples
    --------
    >>> from fullcar.comfort import WEIGHTINGS
    >>> wk = WEIGHTINGS["Wk"]
    >>> print(wk.f1, wk.f2, wk.f5, wk.f6)
    0.4 100.0 2.37 3.35
    """

    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float
    q5: float
    f6: float
    q6: float
    gain: float = 1.0


#: ISO 8041 parameters of the whole-body weightings of ISO 2631-1 and -4.
WEIGHTINGS: dict[str, Weighting] = {
    "Wb": Weighting(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
    "Wc": Weighting(0.4, 100.0, 8.0, 8.0, 0.63, _INF, 1.0, _INF, 1.0),
    "Wd": Weighting(0.4, 100.0, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0),
    "We": Weighting(0.4, 100.0, 1.0, 1.0, 0.63, _INF, 1.0, _INF, 1.0),
    "Wj": Weighting(0.4, 100.0, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91),
    "Wk": Weighting(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wf": Weighting(0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.1, 0.80),
}

#: ISO 2631-1 §8.2 (comfort, seated, seat surface): axis → (weighting, multiplying factor k).
#: Translations in m/s²; the rotational factors are in m/rad (their products are m/s²).
SEAT_SURFACE: dict[str, tuple[str, float]] = {
    "x": ("Wd", 1.0), "y": ("Wd", 1.0), "z": ("Wk", 1.0),
    "rx": ("We", 0.63), "ry": ("We", 0.4), "rz": ("We", 0.2),
}
#: ISO 2631-1 §7.2 (health, seated): the horizontal axes count 1.4 times.
SEAT_SURFACE_HEALTH: dict[str, tuple[str, float]] = {"x": ("Wd", 1.4), "y": ("Wd", 1.4), "z": ("Wk", 1.0)}
PADDINGS = ("rest", "periodic")


def _quadratic(s: np.ndarray, f: float, q: float) -> np.ndarray:
    """1 + s/(q ω) + s²/ω², and 1 for f = ∞."""
    if math.isinf(f):
        return np.ones_like(s)
    w = 2 * math.pi * f
    return 1 + s / (q * w) + (s / w) ** 2


def weighting_response(name: str, f) -> np.ndarray:
    """Complex frequency response W(i2πf) of weighting ``name`` at ``f`` (Hz).

    Parameters
    ----------
    name : str
        One of :data:`WEIGHTINGS`: "Wb", "Wc", "Wd", "We", "Wf", "Wj", "Wk".
    f : array_like
        Frequencies, Hz.

    Returns
    -------
    ndarray, complex
        W(i2πf), dimensionless, the shape of ``f``.

    Examples
    --------
    ISO 2631-1 Table 3 gives Wk (×1000) 482 at 1 Hz, 531 at 2 Hz, 967 at 4 Hz
    and 1036 at 8 Hz:

    >>> import numpy as np
    >>> from fullcar.comfort import weighting_response
    >>> print((np.abs(weighting_response("Wk", [1.0, 2.0, 4.0, 8.0])) * 1000).round().tolist())
    [482.0, 531.0, 967.0, 1036.0]
    """
    p = WEIGHTINGS[choice("weighting", name, tuple(WEIGHTINGS))]
    f = finite_array("f", f)
    s = 2j * math.pi * f
    w1, w2 = 2 * math.pi * p.f1, 2 * math.pi * p.f2
    with np.errstate(divide="ignore", invalid="ignore"):
        high = s**2 / (s**2 + math.sqrt(2) * w1 * s + w1**2)
    low = w2**2 / (s**2 + math.sqrt(2) * w2 * s + w2**2)
    transition = (1 + (0 if math.isinf(p.f3) else s / (2 * math.pi * p.f3))) / _quadratic(s, p.f4, p.q4)
    step = _quadratic(s, p.f5, p.q5) / _quadratic(s, p.f6, p.q6)
    if not math.isinf(p.f5):
        step = step * (p.f5 / p.f6) ** 2
    return p.gain * high * low * transition * step


def weighted_rms(frequency, psd, name: str) -> float:
    """a_w = (∫|W|² S df)^½ for a one-sided PSD ``psd`` (unit²/Hz) at ``frequency`` (Hz), trapezoidal.

    Parameters
    ----------
    frequency : array_like, shape (F,)
        Frequencies, Hz, increasing.
    psd : array_like, shape (F,)
        One-sided PSD, (m/s²)²/Hz (or (rad/s²)²/Hz for We).
    name : str
        The weighting, one of :data:`WEIGHTINGS`.

    Returns
    -------
    float
        The weighted RMS, m/s² (rad/s²).

    Examples
    --------
    The quarter car's body acceleration on a class C road at 20 m/s, before
    and after the vertical weighting Wk:

    >>> import numpy as np
    >>> from fullcar.comfort import comfort_reactions, weighted_rms
    >>> from fullcar.analysis.spectral import road_response
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> f = np.linspace(0.1, 80.0, 1600)
    >>> body = road_response(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, f, ["z_s_ddot"])
    >>> a_w = weighted_rms(f, body.of("z_s_ddot"), "Wk")
    >>> print(f"{body.rms()['z_s_ddot']:.3f} {a_w:.3f} m/s^2", comfort_reactions(a_w))
    0.817 0.607 m/s^2 ['a little uncomfortable', 'fairly uncomfortable']
    """
    frequency = finite_array("frequency", frequency, ndim=1)
    psd = finite_array("psd", psd, ndim=1)
    weight = np.abs(weighting_response(name, frequency)) ** 2
    return float(np.sqrt(np.trapezoid(weight * psd, frequency)))


#: ISO 2631-1 (Annex C) likely reactions to the overall weighted RMS (m/s²); the bands overlap.
_REACTIONS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, _INF, "extremely uncomfortable"),
)


def comfort_reactions(a_w: float) -> list[str]:
    """The ISO 2631-1 comfort reactions whose band holds ``a_w`` (m/s²).

    Parameters
    ----------
    a_w : float
        Overall weighted RMS acceleration (or point vibration total value), m/s² (≥ 0).

    Returns
    -------
    list of str
        One or two labels of ISO 2631-1 Annex C; its bands overlap.

    Examples
    --------
    >>> from fullcar.comfort import comfort_reactions
    >>> print(comfort_reactions(0.2), comfort_reactions(0.9))
    ['not uncomfortable'] ['fairly uncomfortable', 'uncomfortable']
    """
    a_w = non_negative("a_w", a_w, "m/s^2")
    return [label for low, high, label in _REACTIONS if low <= a_w < high or (low <= a_w and math.isinf(high))]


def weight_signal(signal, fs: float, name: str, padding: str = "rest") -> np.ndarray:
    """The weighted signal: ``signal`` (…, N) sampled at ``fs`` (Hz) through weighting ``name``.

    ``padding``: "rest" (zero-padded to 2N: the record starts from rest) or
    "periodic" (the record is one period of a periodic signal). The last
    axis is time; units as the input (m/s² or rad/s²).

    Parameters
    ----------
    signal : array_like, shape (..., N)
        Acceleration, m/s² (rad/s² for We), time along the last axis.
    fs : float
        Sampling rate, Hz.
    name : str
        The weighting, one of :data:`WEIGHTINGS`.
    padding : {"rest", "periodic"}, optional
        How the record continues beyond its ends (see above).

    Returns
    -------
    ndarray, shape (..., N)
        The weighted signal, units of ``signal``.

    Examples
    --------
    A periodic 4 Hz sine comes out scaled by |Wk(4 Hz)| = 0.967:

    >>> import numpy as np
    >>> from fullcar.comfort import weight_signal
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs
    >>> weighted = weight_signal(np.sin(2 * np.pi * 4.0 * t), fs, "Wk", padding="periodic")
    >>> print(round(float(np.abs(weighted).max()), 3))
    0.967
    """
    x = finite_array("signal", signal)
    fs = positive("fs", fs, "Hz")
    choice("padding", padding, PADDINGS)
    if x.ndim == 0 or x.shape[-1] < 2:
        raise InputError(f"signal: expected at least 2 samples along the last axis, got shape {x.shape}")
    n = x.shape[-1]
    size = n if padding == "periodic" else 2 * n
    f = np.fft.rfftfreq(size, 1.0 / fs)
    W = weighting_response(name, f)
    W[0] = 0.0 if not np.isfinite(W[0]) else W[0]  # the high-pass blocks DC
    if size % 2 == 0:
        W[-1] = W[-1].real  # the Nyquist bin of a real signal is real
    return np.fft.irfft(np.fft.rfft(x, size, axis=-1) * W, size, axis=-1)[..., :n]


def running_rms(weighted, fs: float, tau: float = 1.0) -> np.ndarray:
    """Running RMS (linear integration over the last ``tau`` s, ISO 2631-1 eq. 2), same shape as ``weighted``.

    The first values average over the samples so far (fewer than τ·fs).

    Parameters
    ----------
    weighted : array_like, shape (..., N)
        A weighted signal, m/s², time along the last axis.
    fs : float
        Sampling rate, Hz.
    tau : float, optional
        Integration time τ, s.

    Returns
    -------
    ndarray, shape (..., N)
        The running RMS at each sample, units of ``weighted``.

    Examples
    --------
    Over whole periods, a unit sine's running RMS is 1/√2:

    >>> import numpy as np
    >>> from fullcar.comfort import running_rms
    >>> fs = 200.0
    >>> running = running_rms(np.sin(2 * np.pi * 4.0 * np.arange(2000) / fs), fs, tau=1.0)
    >>> print(running.shape, round(float(running[-1]), 4), round(1 / np.sqrt(2), 4))
    (2000,) 0.7071 0.7071
    """
    a = finite_array("weighted", weighted)
    fs, tau = positive("fs", fs, "Hz"), positive("tau", tau, "s")
    window = max(1, int(round(tau * fs)))
    csum = np.cumsum(np.concatenate([np.zeros(a.shape[:-1] + (1,)), a**2], axis=-1), axis=-1)
    k = np.arange(1, a.shape[-1] + 1)
    lag = np.maximum(k - window, 0)
    return np.sqrt(np.clip((csum[..., k] - csum[..., lag]) / (k - lag), 0.0, None))


@dataclass(frozen=True)
class VibrationMetrics:
    """ISO 2631-1 metrics of one weighted signal.

    Attributes
    ----------
    weighting : str or None
        The weighting applied, or None for a signal given already weighted.
    rms : float
        a_w, signal unit (m/s² or rad/s²).
    mtvv : float
        Maximum transient vibration value (largest running RMS, τ = 1 s), signal unit.
    vdv : float
        Vibration dose value (∫a_w⁴dt)^¼, unit·s^¼ (m/s^1.75 for accelerations).
    crest_factor : float
        max|a_w| / a_w, dimensionless.
    mtvv_ratio : float
        MTVV / a_w (ISO 2631-1 §6.3.3: the basic method suffices below 1.5).
    vdv_ratio : float
        VDV / (a_w T^¼) (§6.3.3: below 1.75).
    duration : float
        s.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.comfort import vibration_metrics
    >>> metrics = vibration_metrics(np.ones(400), fs=100.0, weighting=None)
    >>> print(metrics.rms, metrics.crest_factor, metrics.duration, sorted(metrics.to_dict())[:3])
    1.0 1.0 4.0 ['crest_factor', 'duration', 'mtvv']
    """

    weighting: str | None
    rms: float
    mtvv: float
    vdv: float
    crest_factor: float
    mtvv_ratio: float
    vdv_ratio: float
    duration: float

    def to_dict(self) -> dict:
        """The metrics as a plain dict (field name → value), as ``summary.json`` writes them.

        Returns
        -------
        dict
            Field name → value.
        """
        return asdict(self)


def vibration_metrics(signal, fs: float, weighting: str | None = "Wk", tau: float = 1.0,
                      padding: str = "rest") -> VibrationMetrics:
    """Weighted RMS, MTVV, VDV and crest factor of ``signal`` (N,) sampled at ``fs`` Hz.

    ``weighting`` None: the metrics of the signal as given (already weighted).

    Parameters
    ----------
    signal : array_like, shape (N,)
        Acceleration, m/s² (rad/s² for We).
    fs : float
        Sampling rate, Hz.
    weighting : str or None, optional
        One of :data:`WEIGHTINGS`, or None.
    tau : float, optional
        Running-RMS integration time, s.
    padding : {"rest", "periodic"}, optional
        As :func:`weight_signal`.

    Returns
    -------
    VibrationMetrics
        RMS, MTVV, VDV, crest factor and the §6.3.3 ratios.

    Examples
    --------
    For a sine of amplitude A: a_w = A/√2, crest factor √2, and
    VDV/(a_w T^¼) = (3/8)^¼·√2 = 1.107; here A = |Wk(4 Hz)| = 0.967:

    >>> import numpy as np
    >>> from fullcar.comfort import vibration_metrics
    >>> fs = 200.0
    >>> signal = np.sin(2 * np.pi * 4.0 * np.arange(2000) / fs)
    >>> m = vibration_metrics(signal, fs, "Wk", padding="periodic")
    >>> print(f"{m.rms:.3f} m/s^2, crest {m.crest_factor:.3f}, MTVV/a_w {m.mtvv_ratio:.3f}, "
    ...       f"VDV/(a_w T^1/4) {m.vdv_ratio:.3f}")
    0.684 m/s^2, crest 1.413, MTVV/a_w 1.000, VDV/(a_w T^1/4) 1.107
    """
    x = finite_array("signal", signal, ndim=1)
    fs = positive("fs", fs, "Hz")
    a = x if weighting is None else weight_signal(x, fs, weighting, padding)
    rms = float(np.sqrt(np.mean(a**2)))
    duration = a.size / fs
    window = max(1, int(round(tau * fs)))
    running = running_rms(a, fs, tau)
    # MTVV over full windows only (t0 ≥ τ), unless the record is shorter than τ.
    mtvv = float(running[window - 1:].max() if a.size >= window else running.max())
    vdv = float(np.sum(a**4) / fs) ** 0.25
    peak = float(np.abs(a).max())
    ratio = (lambda value, ref: value / ref if ref > 0 else math.nan)
    return VibrationMetrics(weighting, rms, mtvv, vdv, ratio(peak, rms), ratio(mtvv, rms),
                            ratio(vdv, rms * duration**0.25), duration)


def point_vibration_total_value(weighted_rms_values: Mapping[str, float],
                                factors: Mapping[str, tuple[str, float]] = SEAT_SURFACE) -> float:
    """a_v = (Σ k_j² a_wj²)^½ over the axes given (ISO 2631-1 eq. 11), m/s².

    ``weighted_rms_values``: axis ("x", "y", "z", "rx", "ry", "rz") → weighted RMS of that axis
    (m/s² or rad/s²); ``factors``: axis → (weighting, k), default the seat surface for comfort.

    Parameters
    ----------
    weighted_rms_values : mapping of str to float
        Axis → weighted RMS, m/s² (translations) or rad/s² (rotations).
    factors : mapping of str to (str, float), optional
        Axis → (weighting, multiplying factor k); default :data:`SEAT_SURFACE`.

    Returns
    -------
    float
        a_v, m/s².

    Examples
    --------
    With k = 1 on the translations, and k = 0.4 m/rad on pitch (ry):

    >>> from fullcar.comfort import point_vibration_total_value
    >>> print(point_vibration_total_value({"x": 0.3, "y": 0.4, "z": 0.0}),
    ...       round(point_vibration_total_value({"z": 0.3, "ry": 0.5}), 4))
    0.5 0.3606
    """
    unknown = [axis for axis in weighted_rms_values if axis not in factors]
    if unknown:
        raise InputError(f"axes: {', '.join(map(str, unknown))} have no multiplying factor; allowed: "
                         f"{', '.join(factors)}")
    total = 0.0
    for axis, value in weighted_rms_values.items():
        total += (factors[axis][1] * non_negative(f"a_w[{axis}]", value)) ** 2
    return math.sqrt(total)
