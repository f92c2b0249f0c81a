"""ISO 8608 road roughness: classes, the displacement PSD and its forms.

ISO 8608 describes a road track by its one-sided displacement PSD in the
spatial frequency n (cycles/m):

    G_d(n) = G_d(n0) · (n / n0)^(−w),   n0 = 0.1 cycles/m,

with the class geometric means G_d(n0) = 16 · 4^k × 10⁻⁶ m³ for classes
A..H (k = 0..7) and waviness w = 2. At speed v a track is the time signal
z(t) = z(x = v t) whose one-sided PSD per Hz is G(f) = G_d(f / v) / v (m²/Hz),
and per rad/s G(ω) = G(f) / (2π) (m²/(rad/s)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fullcar.errors import ArgumentTypeError, InputError
from fullcar.validation import finite_array, in_range, positive

__all__ = ["ROAD_CLASSES", "N0", "DEFAULT_BAND", "WAVINESS_RANGE", "MAX_GD0", "SPATIAL_RANGE", "class_gd0",
           "class_letter", "RoadSpectrum", "check_spectrum"]

#: ISO 8608 class → geometric-mean G_d(n0) (m³), n0 = 0.1 cycles/m.
ROAD_CLASSES: dict[str, float] = {c: 16.0 * 4.0**k * 1e-6 for k, c in enumerate("ABCDEFGH")}
#: Reference spatial frequency of ISO 8608 (cycles/m).
N0 = 0.1
#: Default spatial band (cycles/m): wavelengths from 91 m down to 0.35 m.
DEFAULT_BAND = (0.011, 2.83)
#: Accepted waviness w: measured roads lie in about 1.5-3.5 (ISO 8608: 2); the
#: bounds keep n^(−w) and the coherency's Γ(w/2) within double precision.
WAVINESS_RANGE = (0.5, 5.0)
#: Largest G_d(n0) accepted, m³: twice class H's upper limit; larger values are
#: usually a unit slip (G_d(n0) in 10⁻⁶ m³ given as m³).
MAX_GD0 = 1.0
#: Spatial frequencies accepted for the band and n0, cycles/m: wavelengths from 10 km to 1 mm.
SPATIAL_RANGE = (1e-4, 1e3)


def class_gd0(road_class: str) -> float:
    """G_d(n0) in m³ of ISO 8608 class ``road_class`` ('A'..'H', geometric mean).

    Parameters
    ----------
    road_class : str
        The ISO 8608 class letter, 'A' (very good) to 'H' (very poor); case
        and surrounding spaces are ignored.

    Returns
    -------
    float
        The class's geometric-mean G_d(n0), m³ (m² per cycle/m), at
        n0 = 0.1 cycles/m.

    Raises
    ------
    InputError
        For anything but 'A'..'H'.

    Examples
    --------
    ISO 8608's table gives 16, 64 and 256 × 10⁻⁶ m³ for classes A, B and C:

    >>> from fullcar.road.iso8608 import class_gd0
    >>> print([round(class_gd0(c) * 1e6) for c in "ABC"], round(class_gd0(" c ") * 1e6))
    [16, 64, 256] 256
    """
    return ROAD_CLASSES[class_letter(road_class)]


def class_letter(value: str) -> str:
    """The ISO 8608 class letter ``value`` names, as one upper-case letter: "c" and " C " are the road "C".

    Every place that keeps a class (a sweep's cases, the paper's setup) keeps
    this spelling, so one road is one road however it was typed.

    Parameters
    ----------
    value : str
        'A'..'H'; case and surrounding spaces are ignored.

    Returns
    -------
    str
        The upper-case letter.

    Raises
    ------
    InputError
        For anything but 'A'..'H'.

    Examples
    --------
    >>> from fullcar.road.iso8608 import class_letter
    >>> class_letter("c"), class_letter(" C ")
    ('C', 'C')
    """
    key = value.strip().upper() if isinstance(value, str) else None
    if key not in ROAD_CLASSES:
        raise InputError(f"road_class: must be one of {', '.join(ROAD_CLASSES)}, got {value!r}")
    return key


@dataclass(frozen=True)
class RoadSpectrum:
    """A road track's one-sided displacement PSD, ISO 8608 form, band-limited.

    Parameters
    ----------
    gd0 : float
        G_d(n0), m³ (m² per cycle/m), 0 < gd0 <= :data:`MAX_GD0`.
    waviness : float
        w, dimensionless (ISO 8608: 2), within :data:`WAVINESS_RANGE`.
    band : (float, float)
        Spatial band [n1, n2] in cycles/m, n1 < n2, both within
        :data:`SPATIAL_RANGE`; outside it the PSD is 0.
    n0 : float
        Reference spatial frequency, cycles/m, within :data:`SPATIAL_RANGE`.

    Examples
    --------
    A class C road: G_d(n0) = 256 × 10⁻⁶ m³ at n0 = 0.1 cycles/m, at 20 m/s
    G(f) = G_d(f/v)/v per Hz, and the variance over the band in closed form
    G_d(n0)·n0²·(1/n1 − 1/n2) for w = 2:

    >>> from fullcar.road.iso8608 import RoadSpectrum
    >>> road = RoadSpectrum.from_class("C")
    >>> print(road.gd0 * 1e6, road.band, road.spatial_psd(0.1) * 1e6)
    256.0 (0.011, 2.83) 256.0
    >>> print(f"{road.temporal_psd_hz(2.0, speed=20.0):.3e} m^2/Hz")
    1.280e-05 m^2/Hz
    >>> n1, n2 = road.band
    >>> print(f"{road.variance():.4e} {road.gd0 * 0.1**2 * (1/n1 - 1/n2):.4e} m^2")
    2.3182e-04 2.3182e-04 m^2
    """

    gd0: float
    waviness: float = 2.0
    band: tuple[float, float] = DEFAULT_BAND
    n0: float = N0

    def __post_init__(self):
        if positive("gd0", self.gd0, "m^3") > MAX_GD0:
            raise InputError(f"gd0: must be <= {MAX_GD0:g} m^3 (class H is {ROAD_CLASSES['H']:.3g} m^3; "
                             f"is it in 1e-6 m^3?), got {self.gd0:g}")
        in_range("waviness", self.waviness, *WAVINESS_RANGE)
        in_range("n0", self.n0, *SPATIAL_RANGE, "cycles/m")
        if not (isinstance(self.band, (tuple, list)) and len(self.band) == 2):
            raise InputError(f"band: expected (n1, n2) in cycles/m, got {self.band!r}"[:200])
        n1 = in_range("band n1", self.band[0], *SPATIAL_RANGE, "cycles/m")
        n2 = in_range("band n2", self.band[1], *SPATIAL_RANGE, "cycles/m")
        if n1 >= n2:
            raise InputError(f"band: need n1 < n2 (cycles/m), got n1 = {n1}, n2 = {n2}")
        object.__setattr__(self, "band", (n1, n2))

    @classmethod
    def from_class(cls, road_class: str, waviness: float = 2.0,
                   band: tuple[float, float] = DEFAULT_BAND) -> "RoadSpectrum":
        """The spectrum of ISO 8608 class ``road_class`` ('A'..'H').

        Parameters
        ----------
        road_class : str
            'A'..'H'.
        waviness : float, optional
            w (ISO 8608: 2).
        band : (float, float), optional
            Spatial band, cycles/m.

        Returns
        -------
        RoadSpectrum
            With the class's geometric-mean G_d(n0).
        """
        return cls(class_gd0(road_class), waviness, band)

    def spatial_psd(self, n, band_limited: bool = True) -> np.ndarray:
        """G_d(n), one-sided, m³ (m² per cycle/m), at spatial frequencies ``n`` (cycles/m).

        Parameters
        ----------
        n : array_like
            Spatial frequencies, cycles/m.
        band_limited : bool, optional
            Zero outside the band.

        Returns
        -------
        ndarray
            G_d(n), m³, the shape of ``n``.
        """
        n = finite_array("n", n)
        with np.errstate(divide="ignore"):
            value = self.gd0 * (np.abs(n) / self.n0) ** (-self.waviness)
        if band_limited:
            value = np.where((n >= self.band[0]) & (n <= self.band[1]), value, 0.0)
        return value

    def temporal_psd_hz(self, f, speed: float, band_limited: bool = True) -> np.ndarray:
        """G(f) = G_d(f / v) / v, one-sided, m²/Hz, at ``f`` (Hz) for speed ``speed`` (m/s).

        Parameters
        ----------
        f : array_like
            Frequencies, Hz.
        speed : float
            v, m/s.
        band_limited : bool, optional
            As in :meth:`spatial_psd`.

        Returns
        -------
        ndarray
            G(f), m²/Hz, the shape of ``f``.
        """
        v = positive("speed", speed, "m/s")
        return self.spatial_psd(finite_array("f", f) / v, band_limited) / v

    def temporal_psd_rad(self, omega, speed: float, band_limited: bool = True) -> np.ndarray:
        """G(ω) = G(f) / (2π), one-sided, m²/(rad/s), at ``omega`` (rad/s) for ``speed`` (m/s).

        Parameters
        ----------
        omega : array_like
            Angular frequencies, rad/s.
        speed, band_limited
            As in :meth:`temporal_psd_hz`.

        Returns
        -------
        ndarray
            G(ω), m²/(rad/s), the shape of ``omega``.
        """
        omega = finite_array("omega", omega)
        return self.temporal_psd_hz(omega / (2 * math.pi), speed, band_limited) / (2 * math.pi)

    def variance(self) -> float:
        """σ² = ∫ G_d(n) dn over the band, m² (closed form).

        For w = 2 this is G_d(n0) · n0² · (1/n1 − 1/n2).

        Returns
        -------
        float
            σ², m².
        """
        n1, n2 = self.band
        w = self.waviness
        if math.isclose(w, 1.0):
            return self.gd0 * self.n0 * math.log(n2 / n1)
        return self.gd0 * self.n0**w * (n2 ** (1 - w) - n1 ** (1 - w)) / (1 - w)


def check_spectrum(spectrum: object, name: str = "spectrum") -> RoadSpectrum:
    """``spectrum`` itself, which must be a :class:`RoadSpectrum`: the check of every function that takes one.

    Parameters
    ----------
    spectrum : object
        The value given.
    name : str, optional
        The argument's name, first in the message.

    Returns
    -------
    RoadSpectrum
        ``spectrum``.

    Raises
    ------
    ArgumentTypeError
        Anything else, a class letter included.

    Examples
    --------
    >>> from fullcar.road import RoadSpectrum, check_spectrum
    >>> check_spectrum(RoadSpectrum.from_class("C")).gd0
    0.000256
    >>> check_spectrum("C")
    Traceback (most recent call last):
    ...
    fullcar.errors.ArgumentTypeError: spectrum: expected a RoadSpectrum, e.g. RoadSpectrum.from_class('C'), got str 'C'
    """
    if not isinstance(spectrum, RoadSpectrum):
        raise ArgumentTypeError(f"{name}: expected a RoadSpectrum, e.g. RoadSpectrum.from_class('C'), "
                                f"got {type(spectrum).__name__} {repr(spectrum)[:60]}")
    return spectrum
