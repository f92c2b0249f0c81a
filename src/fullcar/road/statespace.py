"""The road as a linear system: one set of blocks, two views of it.

Every road model here is ζ̇ = A ζ + B n, ṙ = C ζ + D n: the road *rates* ṙ
(m/s) under the contacts, driven by white noise n. It is assembled from the
same blocks, in the same order:

1. **Rate shaping.** ISO 8608 G(f) = G_d(n0) n0^w v^(w−1) f^(−w): the rate
   has the PSD b² (f/f0)^(2−w), b = 2π n0 √(G_d(n0) v), f0 = n0 v. For w = 2
   the rate is white: exactly b·n, a gain (the integrated-white-noise road,
   no band limit). For w ≠ 2 it is b·φ(s/ω0), an Oustaloup fit of
   |φ(ix)| = x^((2−w)/2) over the spectrum's band widened by a decade each
   side, order two per decade, with its largest relative PSD error inside
   the band as the fit error.
2. **Left/right coherence** (:func:`coherence_filters`). Two tracks are
   L = c + d and R = c − d with c, d independent of PSDs G·(1 ± ρ)/2, so
   that S_LL = G and S_LR = G ρ; |h_±(ix)|² ≈ (1 ± ρ(x))/2, x = 2π n B, is
   fitted once per waviness with three real poles each. ``"none"`` is one
   noise per track, ``"identical"`` one noise for every track.
3. **Wheelbase delay** (:func:`pade_state_space`). A contact a distance d
   behind its reference on the track reads the track d/v later: e^(−s d/v)
   as the [p/p] Padé approximant, a cascade of all-pass sections (``"delay"``);
   or each axle reads an independent copy of the tracks (``"independent"``);
   or every contact reads its track at once (``"simultaneous"``, τ = 0).
4. **Tracks** (:func:`tracks`): contacts with the same lateral position share
   a track; the left-most track first, each track front-most first. State
   order follows it: the tracks' states, then the delay blocks track by
   track, front to back.

The blocks are composed by a small state-space algebra (in series, side by
side, outputs mixed), NumPy only.

White-noise convention: a unit white noise n has a one-sided PSD of 1 per Hz,
i.e. E[n(t) n(t+τ)] = ½ δ(τ), the intensity :data:`NOISE_INTENSITY` = ½ in the
Lyapunov equation A P + P Aᵀ + ½ B Bᵀ = 0. The analysis view below and the
python-control blocks of :mod:`fullcar.road.filters` are driven by it; the
design view states its own intensity (:func:`white_noise_intensity`).

Two views use the blocks:

- :func:`road_rate_model` (the analysis): unit white noise n, shaped rates,
  delays counted from the front-most contact (the exact lag between tracks),
  optional first-order rate cutoff.
- :func:`road_model` (the preview design): the rates of waviness 2 with the
  gain b moved into the noise intensity (:func:`white_noise_intensity`), the
  delays counted from each track's leading contact, whose rates the
  controller measures: :meth:`RoadModel.observer` rebuilds the states from
  them. Its variants are the blocks' choices:

  ``"independent"``, every road input its own noise and no states;
  ``"preview"``, coherence ``"none"`` with front_rear ``"delay"``;
  ``"preview+coherence"``, front_rear ``"delay"`` with coherence
  ``"isotropic"`` (``coherence_form="filters"``) or ``"none"`` and one
  correlated noise (``"correlated"``).

  The observer needs the leading rates' model minimum phase, which the
  difference filter's zero at s = 0 (the tracks agree at infinite
  wavelength) is not: the design view moves it a decade below the
  spectrum's band, x = 2π (n1/10) B. That changes |h_−|² by at most 8·10⁻⁵
  of the track PSD, where the fit is closest; ``info["fit_error"]`` is the
  error of the filters so moved.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import choice, contact_positions, finite_array, integer, positive
from fullcar.validation import speed as check_speed

from .coherence import COHERENCE, FRONT_REAR, isotropic_coherence
from .iso8608 import ROAD_CLASSES, RoadSpectrum, check_spectrum

__all__ = ["RoadRateModel", "road_rate_model", "RoadModel", "road_model", "VARIANTS", "COHERENCE_FORMS",
           "NOISE_INTENSITY", "PADE_ORDER_RANGE", "tracks", "white_noise_intensity", "coherence_filters",
           "pade_coefficients", "pade_state_space", "pade_phase_error", "pade_bandwidth"]

#: Two-sided intensity of the unit white noise every white-noise road model expects (see the module doc).
NOISE_INTENSITY = 0.5
#: Padé orders accepted, inclusive: higher orders are ill-conditioned.
PADE_ORDER_RANGE = (1, 10)

#: Road models of the design (:func:`road_model`).
VARIANTS = ("independent", "preview", "preview+coherence")
#: How left/right coherence enters ``"preview+coherence"``: filters on a common and a
#: difference track, or correlated noise into the preview model.
COHERENCE_FORMS = ("filters", "correlated")
_COHERENCE_GRID = np.geomspace(1e-3, 1e3, 600)
_SAME = 1e-9  # m: contacts closer than this along or across the road share a position


# -- the algebra ----------------------------------------------------------------------------------
def _block_diagonal(blocks) -> np.ndarray:
    """scipy.linalg.block_diag of 2-D float arrays, without its per-call checks (a new geometry composes dozens)."""
    rows, cols = np.cumsum([(0, 0)] + [b.shape for b in blocks], axis=0).T
    out = np.zeros((rows[-1], cols[-1]))
    for b, r, c in zip(blocks, rows, cols):
        out[r:r + b.shape[0], c:c + b.shape[1]] = b
    return out


class _Lti:
    """ẋ = A x + B u, y = C x + D u; composed in series, side by side, or with its outputs mixed."""

    def __init__(self, A, B, C, D):
        self.D = np.atleast_2d(np.asarray(D, dtype=float))
        n = np.asarray(A).shape[0] if np.size(A) else 0
        self.A = np.asarray(A, dtype=float).reshape(n, n)
        self.B = np.asarray(B, dtype=float).reshape(n, self.D.shape[1])
        self.C = np.asarray(C, dtype=float).reshape(self.D.shape[0], n)

    @classmethod
    def gain(cls, k: float) -> "_Lti":
        return cls(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[k]])

    @classmethod
    def zpk(cls, zeros, poles, k: float) -> "_Lti":
        """k Π (s − z)/(s − p) over real zeros and poles of equal count, one balanced section each.

        (s − z)/(s − p) = 1 + (p − z)/(s − p): input and output weights √|p − z|,
        so no state is scaled against another (a companion form spans decades).
        """
        block = cls.gain(k)
        for z, p in zip(zeros, poles):
            w = math.sqrt(abs(p - z))
            block = block.then(cls([[p]], [[w]], [[math.copysign(w, p - z)]], [[1.0]]))
        return block

    def then(self, other: "_Lti") -> "_Lti":
        """Self's outputs feed ``other``: other ∘ self, self's states first."""
        n1 = self.A.shape[0]
        A = np.zeros((n1 + other.A.shape[0],) * 2)
        A[:n1, :n1], A[n1:, :n1], A[n1:, n1:] = self.A, other.B @ self.C, other.A
        B = np.concatenate([self.B, other.B @ self.D])
        C = np.concatenate([other.D @ self.C, other.C], axis=1)
        return _Lti(A, B, C, other.D @ self.D)

    @staticmethod
    def side_by_side(blocks) -> "_Lti":
        """Independent blocks: inputs, states and outputs stacked in turn."""
        return _Lti(*(_block_diagonal([getattr(b, name) for b in blocks]) for name in "ABCD"))

    def mix(self, M) -> "_Lti":
        """Outputs replaced by M @ outputs."""
        M = np.asarray(M, dtype=float)
        return _Lti(self.A, self.B, M @ self.C, M @ self.D)


# -- the blocks -----------------------------------------------------------------------------------
def pade_coefficients(order: int) -> np.ndarray:
    """c_0 … c_p of the [p/p] Padé approximant of e^(−σ): N(σ) = Σ c_j (−σ)^j, D(σ) = Σ c_j σ^j.

    The closed form c_j = (2p − j)! p! / ((2p)! j! (p − j)!), each rounded once
    from exact integers. With σ = sτ the approximant of e^(−sτ) is N(sτ)/D(sτ).

    Parameters
    ----------
    order : int
        p, within :data:`PADE_ORDER_RANGE` (1 to 10).

    Returns
    -------
    ndarray (p + 1,)
        c_0 = 1, …, c_p = p!/(2p)!, ascending powers.

    Examples
    --------
    The [2/2] approximant (1 − σ/2 + σ²/12)/(1 + σ/2 + σ²/12):

    >>> from fullcar.road.statespace import pade_coefficients
    >>> print(pade_coefficients(2).tolist())
    [1.0, 0.5, 0.08333333333333333]
    """
    p = integer("order", order, *PADE_ORDER_RANGE)
    f = math.factorial
    return np.array([f(2 * p - j) * f(p) / (f(2 * p) * f(j) * f(p - j)) for j in range(p + 1)])


@functools.lru_cache(maxsize=16)
def _pade_poles(order: int) -> np.ndarray:
    """Roots of D(σ) (delay-free: scaled by 1/τ for any delay), computed once per order."""
    return np.roots(pade_coefficients(order)[::-1])


def pade_state_space(delay: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of the [order/order] Padé approximant of e^(−s·delay), well scaled.

    The diagonal Padé approximant is all-pass, D(−s)/D(s); it is realised as a
    cascade of first- and second-order all-pass sections, one per real pole or
    pole pair, each with states of the size of its input. The companion form
    of the same transfer function has entries up to (order/delay)^order
    (~10¹⁵ for order 8 at 0.14 s), which ruins Riccati and Lyapunov solves.
    The poles are those of :func:`pade_coefficients`' D(σ), over τ.

    Parameters
    ----------
    delay : float
        The delay τ, s, > 0.
    order : int
        Padé order, within :data:`PADE_ORDER_RANGE` (1–10; as many states).

    Returns
    -------
    A, B, C, D : ndarray
        Shapes (order, order), (order, 1), (1, order), (1, 1); read-only
        (the result is cached).

    Examples
    --------
    All-pass: unit gain at DC and at every frequency, the phase near −2πfτ:

    >>> import numpy as np
    >>> from fullcar.road.statespace import pade_state_space
    >>> A, B, C, D = pade_state_space(0.145, 4)
    >>> s = 2j * np.pi * 3.0  # 3 Hz
    >>> H = (C @ np.linalg.solve(s * np.eye(4) - A, B) + D)[0, 0]
    >>> print(round(abs(H), 9), round(float(np.angle(H)), 3), round(-2 * np.pi * 3.0 * 0.145, 3))
    1.0 -2.733 -2.733
    >>> round(float((D - C @ np.linalg.solve(A, B))[0, 0]), 9)
    1.0
    """
    return _pade_cascade(positive("delay", delay, "s"), integer("order", order, *PADE_ORDER_RANGE))


@functools.lru_cache(maxsize=64)
def _pade_cascade(delay: float, order: int):
    poles = _pade_poles(order) / delay
    sections = []
    for lam in sorted(poles[poles.imag >= -1e-12 * np.abs(poles)], key=lambda z: (abs(z), z.imag)):
        if abs(lam.imag) <= 1e-9 * abs(lam):
            b = math.sqrt(-2 * lam.real)  # −(s + λ)/(s − λ) = −1 + 2|λ|/(s − λ)
            sections.append(_Lti([[lam.real]], [[b]], [[b]], [[-1.0]]))
        else:
            # (s² − 2σs + ω0²)/(s² + 2σs + ω0²) = 1 − 4σs/(s² + 2σs + ω0²)
            sigma, w0 = -lam.real, abs(lam)
            g = 2 * math.sqrt(sigma)
            sections.append(_Lti([[-2 * sigma, -w0], [w0, 0.0]], [[g], [0.0]], [[-g, 0.0]], [[1.0]]))
    block = sections[0]
    for section in sections[1:]:
        block = block.then(section)
    arrays = (block.A, block.B, block.C, block.D)
    for array in arrays:
        array.flags.writeable = False  # cached: shared by every caller
    return arrays


def pade_phase_error(delay: float, order: int, f) -> np.ndarray:
    """|phase error| (rad) of :func:`pade_state_space`'s approximant against e^(−i2πf·delay) at ``f`` (Hz).

    The Padé approximant is all-pass, so its magnitude is exact and the phase
    is all the error there is; every road model's delays and
    :func:`fullcar.road.pade_delay` share it.

    Parameters
    ----------
    delay, order
        As in :func:`pade_state_space`.
    f : array_like
        Frequencies, Hz.

    Returns
    -------
    ndarray
        Absolute phase error, rad, the shape of ``f``.

    Examples
    --------
    >>> from fullcar.road import pade_phase_error
    >>> error = pade_phase_error(0.145, 4, [1.0, 3.0, 6.0])
    >>> print([f"{e:.1e}" for e in error])
    ['1.7e-08', '2.7e-04', '6.6e-02']
    """
    A, B, C, D = pade_state_space(delay, order)
    f = finite_array("f", f)
    s = 2j * math.pi * f.ravel()
    x = np.linalg.solve(s[:, None, None] * np.eye(A.shape[0]) - A, np.broadcast_to(B, (s.size, *B.shape)))
    response = ((C @ x)[:, 0, 0] + D[0, 0]).reshape(f.shape)
    error = np.angle(response * np.exp(2j * math.pi * f * delay))
    return np.abs(error)


def pade_bandwidth(delay: float, order: int, tolerance: float = 0.01) -> float:
    """Highest frequency (Hz) up to which :func:`pade_phase_error` stays below ``tolerance`` (rad).

    Parameters
    ----------
    delay, order
        As in :func:`pade_state_space`.
    tolerance : float, optional
        Largest acceptable phase error, rad (> 0).

    Returns
    -------
    float
        The bandwidth, Hz, to 1/2000 of 1/τ; ``inf`` if the error never reaches ``tolerance``.

    Examples
    --------
    A first-order Padé block keeps a 0.145 s delay (2.9 m at 20 m/s) within
    0.01 rad up to 0.54 Hz, and no further:

    >>> from fullcar.road import pade_bandwidth, pade_phase_error
    >>> band = pade_bandwidth(0.145, 1, tolerance=0.01)
    >>> below, above = pade_phase_error(0.145, 1, [band, band * 1.01])
    >>> print(round(band, 2), "Hz", below < 0.01 <= above)
    0.54 Hz True
    """
    delay = positive("delay", delay, "s")
    order = integer("order", order, *PADE_ORDER_RANGE)
    tolerance = positive("tolerance", tolerance, "rad")
    # The error grows monotonically until it wraps, well before ωτ = 2π(order + 2);
    # scan up to there in steps of 1/2000 of a cycle of the delay.
    f = np.arange(1, (order + 2) * 2000 + 1) / (2000 * delay)
    error = pade_phase_error(delay, order, f)
    above = np.flatnonzero(error >= tolerance)
    return float(f[above[0] - 1]) if above.size and above[0] > 0 else float("inf")


def _fit_magnitude(target, x, zeros0, poles0, fixed_zero: bool):
    """Real-pole/zero h with |h(ix)|² ≈ target(x) in least squares of the absolute difference."""
    from scipy import optimize  # here: `import fullcar.road` stays light

    nz = len(zeros0)

    def response(theta):
        z, p, k = np.exp(theta[:nz]), np.exp(theta[nz:-1]), np.exp(theta[-1])
        s = 1j * x
        h = k * np.prod(s[:, None] + z[None], axis=1) / np.prod(s[:, None] + p[None], axis=1)
        return h * s if fixed_zero else h

    theta0 = np.concatenate([np.log(zeros0), np.log(poles0), [0.0]])
    fit = optimize.least_squares(lambda th: np.abs(response(th)) ** 2 - target, theta0, method="lm", max_nfev=4000)
    return np.exp(fit.x[:nz]), np.exp(fit.x[nz:-1]), float(np.exp(fit.x[-1]))


def _power(filt, x) -> np.ndarray:
    zeros, poles, k = filt
    s = 1j * x[:, None]
    return np.abs(k * np.prod(s - np.array(zeros), 1) / np.prod(s - np.array(poles), 1)) ** 2


def _coherence_error(plus, minus, waviness: float) -> float:
    """max over the fit grid of ||h_+|² − (1+ρ)/2| + ||h_−|² − (1−ρ)/2|, a fraction of the track PSD."""
    x = _COHERENCE_GRID
    rho = isotropic_coherence(x / (2 * math.pi), 1.0, waviness)
    return float((np.abs(_power(plus, x) - (1 + rho) / 2) + np.abs(_power(minus, x) - (1 - rho) / 2)).max())


@functools.lru_cache(maxsize=16)
def coherence_filters(waviness: float = 2.0, order: int = 3):
    """Fitted common/difference filters in x = 2π n B (a dimensionless Laplace variable).

    h_− has a zero at 0: the tracks agree at infinite wavelength. The error is
    max over 10⁻³ ≤ x ≤ 10³ of ||h_+|² − (1+ρ)/2| + ||h_−|² − (1−ρ)/2|, a
    fraction of the track PSD. In time, a pole or zero at x sits at ωB/v = x.

    Parameters
    ----------
    waviness : float, optional
        w of the track PSD, which sets ρ (:func:`fullcar.road.isotropic_coherence`).
    order : int, optional
        Number of poles of each filter (and of zeros).

    Returns
    -------
    plus : tuple
        (zeros, poles, gain) of h_+.
    minus : tuple
        (zeros, poles, gain) of h_−, its first zero at 0.
    error : float
        The fit's largest absolute error, a fraction of the track PSD.

    Examples
    --------
    At x → 0 the tracks are fully coherent: |h_+|² → 1, |h_−|² → 0:

    >>> import numpy as np
    >>> from fullcar.road.statespace import coherence_filters
    >>> (zp, pp, kp), (zm, pm, km), error = coherence_filters(2.0)
    >>> s = 1e-4j
    >>> plus = kp * np.prod([s - z for z in zp]) / np.prod([s - p for p in pp])
    >>> print(len(pp), round(abs(plus) ** 2, 3), zm[0], error < 0.003)
    3 1.0 0.0 True
    """
    shipped = _SHIPPED_COHERENCE_FILTERS.get((float(waviness), int(order)))
    if shipped is not None:
        return (*shipped, _coherence_error(*shipped, waviness))
    return _fit_coherence_filters(waviness, order)


#: :func:`coherence_filters` of the ISO 8608 tracks (w = 2) at the default order, as fitted by
#: :func:`_fit_coherence_filters` (its least-squares fit imports scipy.optimize, ~0.3 s, and costs
#: ~0.1 s more in every process that designs a coherence-aware law); the test suite fits them again.
_SHIPPED_COHERENCE_FILTERS = {
    (2.0, 3): (((-0.473438999232101, -2.793022110260774, -3.5864903004540274),
                (-0.4530915606527696, -1.7229750112719553, -4.297578540226103), 0.7072719337560144),
               ((0.0, -0.7584198139606704, -4.747711670266169),
                (-0.43528381172277836, -1.7006201946614923, -4.388029572420791), 0.7069367314740812)),
}


def _fit_coherence_filters(waviness: float, order: int):
    """:func:`coherence_filters` by a least-squares fit of each filter's squared magnitude."""
    x = _COHERENCE_GRID
    rho = isotropic_coherence(x / (2 * math.pi), 1.0, waviness)
    poles = np.geomspace(0.3, 6.0, order)
    zp, pp, kp = _fit_magnitude((1 + rho) / 2, x, poles * 2 ** (0.5 / order), poles, False)
    zm, pm, km = _fit_magnitude((1 - rho) / 2, x, poles[1:] * 1.5, poles, True)
    plus = (tuple(-zp), tuple(-pp), kp)
    minus = (tuple([0.0] + list(-zm)), tuple(-pm), km)
    return plus, minus, _coherence_error(plus, minus, waviness)


def _oustaloup(gamma: float, low: float, high: float, order: int):
    """Zeros, poles, gain of s^γ ≈ K Π (s − z_k)/(s − p_k) on [low, high] rad/s (Oustaloup 2N+1 cells)."""
    N = order
    k = np.arange(-N, N + 1)
    ratio = high / low
    zeros = -low * ratio ** ((k + N + 0.5 * (1 - gamma)) / (2 * N + 1))
    poles = -low * ratio ** ((k + N + 0.5 * (1 + gamma)) / (2 * N + 1))
    return zeros, poles, high**gamma


def _rate_filter(spectrum: RoadSpectrum, speed: float):
    """(block from unit noise to one track's rate, relative PSD error in the band)."""
    b = 2 * math.pi * spectrum.n0 * math.sqrt(spectrum.gd0 * speed)
    if math.isclose(spectrum.waviness, 2.0):
        return _Lti.gain(b), 0.0
    x1, x2 = spectrum.band[0] / spectrum.n0, spectrum.band[1] / spectrum.n0
    low, high = x1 / 10, x2 * 10
    order = int(math.ceil(math.log10(high / low)))
    gamma = (2 - spectrum.waviness) / 2
    z, p, k = _oustaloup(gamma, low, high, order)
    x = np.geomspace(x1, x2, 400)
    ratio = _power((z, p, k), x) / x ** (2 * gamma)
    k /= math.sqrt(math.sqrt(ratio.max() * ratio.min()))  # centre the ripple
    error = float(np.abs(ratio / math.sqrt(ratio.max() * ratio.min()) - 1).max())
    w0 = 2 * math.pi * spectrum.n0 * speed  # φ(s/ω0): zeros and poles scale by ω0
    return _Lti.zpk(z * w0, p * w0, b * k), error  # equal counts: the gain is unchanged by the scaling


def _track_rates(n: int, coherence: str, rate: _Lti, waviness: float, width: float, speed: float,
                 difference_zero: float = 0.0):
    """(block from the noises to the rates of n tracks in :func:`tracks` order, coherence fit error).

    ``difference_zero`` (in x) replaces h_−'s zero at 0 (the design's observer needs it off the axis).
    """
    if n == 1:
        return rate, 0.0
    if coherence == "identical":
        return rate.mix(np.ones((n, 1))), 0.0
    if coherence == "none":
        return _Lti.side_by_side([rate] * n), 0.0
    if n != 2:
        raise InputError(f"coherence: the isotropic model couples two tracks, the contacts have {n}")
    plus, (zm, pm, km), error = coherence_filters(float(waviness))
    if difference_zero:
        zm = (-difference_zero,) + zm[1:]
        error = _coherence_error(plus, (zm, pm, km), waviness)
    scale = speed / width  # x = ωB/v: a pole at x = p sits at ω = p v/B
    common = _Lti.zpk(np.array(plus[0]) * scale, np.array(plus[1]) * scale, plus[2]).then(rate)
    difference = _Lti.zpk(np.array(zm) * scale, np.array(pm) * scale, km).then(rate)
    return _Lti.side_by_side([common, difference]).mix([[1.0, 1.0], [1.0, -1.0]]), error  # left, right


def _contact_rates(track_rates: _Lti, groups, behind, speed: float, front_rear: str, pade_order: int):
    """(block from the noises to every contact's rate, [(contact, delay s)] of its delay blocks in state order).

    ``behind[i]``: how far (m) contact i trails the point where its track's rate is taken.
    """
    r = len(behind)
    track_of = np.empty(r, dtype=int)
    for t, group in enumerate(groups):
        track_of[group] = t
    if front_rear == "independent":
        # One independent copy of the tracks per axle; each contact reads its axle's copy.
        axles = np.unique(np.round(behind, 9))
        n = len(groups)
        select = np.zeros((r, n * axles.size))
        for i in range(r):
            select[i, int(np.searchsorted(axles, round(float(behind[i]), 9))) * n + track_of[i]] = 1.0
        return _Lti.side_by_side([track_rates] * axles.size).mix(select), []
    order = [i for group in groups for i in group]
    delayed = [(i, behind[i] / speed) for i in order if front_rear == "delay" and behind[i] > _SAME]
    lag = dict(delayed)
    blocks = [_Lti(*pade_state_space(lag[i], pade_order)) if i in lag else _Lti.gain(1.0) for i in order]
    back = np.zeros((r, r))
    back[order, np.arange(r)] = 1.0  # rows from track order back to the contacts' order
    return track_rates.mix(np.eye(len(groups))[track_of[order]]).then(_Lti.side_by_side(blocks)).mix(back), delayed


def tracks(positions: np.ndarray, tolerance: float = _SAME) -> list[list[int]]:
    """Road inputs grouped by track (same lateral position), each front-most first.

    Parameters
    ----------
    positions : ndarray, shape (r, 2)
        Each road input's contact point (x forward, y left), m, as
        ``Vehicle.road_input_positions()`` gives them.
    tolerance : float
        Largest difference of y within one track, m.

    Returns
    -------
    list of list of int
        Row indices of ``positions`` per track, the left-most track first and
        each track's leading (front-most) input first.

    Examples
    --------
    A four-wheel car, front axle 1.2 m ahead and rear axle 1.4 m behind the
    centre of mass, tracks at y = ±0.75 m:

    >>> import numpy as np
    >>> from fullcar.road.statespace import tracks
    >>> tracks(np.array([[1.2, 0.75], [1.2, -0.75], [-1.4, 0.75], [-1.4, -0.75]]))
    [[0, 2], [1, 3]]
    """
    groups: list[list[int]] = []
    for i in np.argsort(-positions[:, 1], kind="stable"):
        for group in groups:
            if abs(positions[group[0], 1] - positions[i, 1]) < tolerance:
                group.append(int(i))
                break
        else:
            groups.append([int(i)])
    return [sorted(g, key=lambda i: -positions[i, 0]) for g in groups]


def _width(positions, groups) -> float:
    return float(abs(positions[groups[0][0], 1] - positions[groups[-1][0], 1])) if len(groups) > 1 else 0.0


# -- the analysis' view: driven by unit white noise ------------------------------------------------
@dataclass(frozen=True, eq=False)
class RoadRateModel:
    """ζ̇ = A ζ + B n, ṙ = C ζ + D n: road rates (m/s) under r contacts from unit white noise n.

    Made by :func:`road_rate_model`; n has a one-sided PSD of 1 per Hz
    (intensity ``NOISE_INTENSITY`` = ½). Compared and hashed by identity
    (models are cached, so the analyses can cache what they derive from one).

    Attributes
    ----------
    A : ndarray (nζ, nζ)
        System matrix, 1/s.
    B : ndarray (nζ, nn)
        Input matrix of the unit white noises.
    C : ndarray (r, nζ)
        Road rates (m/s) from the states.
    D : ndarray (r, nn)
        Road rates (m/s) directly from the noises.
    fit_error : float
        Largest error of the modelled road PSDs inside the band from the
        rational fits (coherence: absolute, as a fraction of G; waviness:
        relative), dimensionless; 0 when nothing is fitted. Delay errors are
        separate: see ``pade_order``.
    pade_order : int or None
        Padé order of the wheelbase delays, None without delays.
    speed_scaling : tuple or None
        (the model at 1 m/s, v, g) when this model is that one rescaled to
        the speed v (m/s) and its noise inputs (B, D) by the gain g, as
        :func:`road_rate_model` makes it without a rate cutoff (g ≠ 1 for a
        waviness of 2 other than class C's G_d); None for a model composed at
        its own speed.

    Examples
    --------
    For w = 2 one track's rate is white: ṙ = b·n with b = 2π n0 √(G_d(n0) v),
    no state at all:

    >>> import math
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> road = RoadSpectrum.from_class("C")
    >>> model = road_rate_model(road, [[0.0, 0.0]], speed=20.0)
    >>> print(model.A.shape, round(float(model.D[0, 0]), 5), round(2 * math.pi * 0.1 * math.sqrt(road.gd0 * 20.0), 5))
    (0, 0) 0.04496 0.04496
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    fit_error: float
    pade_order: int | None
    speed_scaling: tuple | None = field(default=None, repr=False)


def road_rate_model(spectrum: RoadSpectrum, positions, speed: float, coherence: str = "isotropic",
                    front_rear: str = "delay", pade_order: int = 8, rate_cutoff: float | None = None) -> RoadRateModel:
    """The white-noise model of the road rates under each contact (see the module doc).

    Parameters
    ----------
    spectrum : RoadSpectrum
        The PSD of each track.
    positions : array_like (r, 2)
        (x, y) of each contact, m; contacts with the same y share a track.
    speed : float
        m/s.
    coherence : {"isotropic", "none", "identical"}
        Between the tracks: fitted (two tracks at most), independent, or one track.
    front_rear : {"delay", "independent", "simultaneous"}
        A contact behind the front-most reads its track later (Padé), an
        independent copy of the tracks per axle, or its track at once.
    pade_order : int
        Padé order (1-10) of the wheelbase delays.
    rate_cutoff : float, optional
        Hz; a first-order low-pass on every track rate.

    Returns
    -------
    RoadRateModel
        The model, with its fit error and Padé order; cached per arguments.

    Notes
    -----
    Without a rate cutoff every pole and zero of the model is proportional
    to v and its gain to √v: the rates' transfer function is
    H_v(s) = √v Ĥ(s/v), Ĥ the model at 1 m/s. That model (Â, B̂, Ĉ, D̂) is
    built once per spectrum, geometry and road options, and the model at v
    is its rescaled realisation (v Â, √v B̂, v Ĉ, √v D̂): no filter is
    converted or composed again for a new speed, and the stationary
    covariance of its states is that of the 1 m/s model
    (:func:`fullcar.analysis.lyapunov.road_modes` reuses its factors). For
    a waviness of 2 the model is also linear in b = 2π n0 √(G_d(n0) v)
    alone (the rate is b times white noise; no band, no fit): every such
    spectrum is class C's model with B and D times g = √(G_d / G_d,C), so a
    new road class reuses the factors too.

    Examples
    --------
    Four wheels on two coherent tracks with Padé delays of order 8 on the rear
    wheels; the coherence fit stays within 0.3 % of the track PSD:

    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> model = road_rate_model(RoadSpectrum.from_class("C"), wheels, speed=20.0)
    >>> print(model.A.shape, model.C.shape, model.pade_order, model.fit_error < 0.003)
    (22, 22) (4, 22) 8 True
    """
    check_spectrum(spectrum)
    positions = contact_positions("positions", positions)
    v = check_speed("speed", speed)
    choice("coherence", coherence, COHERENCE)
    choice("front_rear", front_rear, FRONT_REAR)
    integer("pade_order", pade_order, *PADE_ORDER_RANGE)
    cutoff = None if rate_cutoff is None else positive("rate_cutoff", rate_cutoff, "Hz")
    return _road_rate_model(spectrum, tuple(map(tuple, positions.tolist())), v, coherence, front_rear, int(pade_order),
                            cutoff)


@functools.lru_cache(maxsize=64)
def _road_rate_model(spectrum, positions, v, coherence, front_rear, pade_order, rate_cutoff) -> RoadRateModel:
    """Cached body of :func:`road_rate_model`: sweeps and repeated calls reuse the same road."""
    if rate_cutoff is not None:  # a cutoff in Hz does not scale with the speed
        return _built_road_rate_model(spectrum, positions, v, coherence, front_rear, pade_order, rate_cutoff)
    gain = 1.0
    if math.isclose(spectrum.waviness, 2.0) and spectrum.gd0 != ROAD_CLASSES["C"]:
        # w = 2: the model is linear in b = 2π n0 √(G_d v) alone (no band, no fit): class C's, times the gain.
        gain = math.sqrt(spectrum.gd0 / ROAD_CLASSES["C"])
        spectrum = replace(spectrum, gd0=ROAD_CLASSES["C"])
    unit = _built_road_rate_model(spectrum, positions, 1.0, coherence, front_rear, pade_order, None)
    if v == 1.0 and gain == 1.0:
        return unit
    root = math.sqrt(v) * gain
    return RoadRateModel(v * unit.A, root * unit.B, v * unit.C, root * unit.D, unit.fit_error, unit.pade_order,
                         (unit, v, gain))


@functools.lru_cache(maxsize=64)
def _built_road_rate_model(spectrum, positions, v, coherence, front_rear, pade_order, rate_cutoff) -> RoadRateModel:
    """The road model composed from its blocks at speed v (m/s)."""
    positions = np.array(positions, dtype=float)
    rate, error = _rate_filter(spectrum, v)
    if rate_cutoff is not None:
        wc = 2 * math.pi * rate_cutoff
        rate = rate.then(_Lti([[-wc]], [[wc]], [[1.0]], [[0.0]]))
    groups = tracks(positions)
    shared, fit = _track_rates(len(groups), coherence, rate, spectrum.waviness, _width(positions, groups), v)
    # Delays from the front-most contact: the lag between the tracks is exact too.
    behind = positions[:, 0].max() - positions[:, 0]
    model, delayed = _contact_rates(shared, groups, behind, v, front_rear, pade_order)
    return RoadRateModel(model.A, model.B, model.C, model.D, max(error, fit), pade_order if delayed else None)


# -- the design's view: driven by the leading contacts' measured rates ------------------------------
def white_noise_intensity(spectrum: RoadSpectrum, speed: float) -> float:
    """Two-sided intensity (m²/s², E[w(t)w(t')] = W δ(t − t')) of one track's road velocity, w = 2.

    W = 2π² G_d(n₀) n₀² v: half the one-sided PSD (2πf)² G_d(f/v)/v of the
    road's vertical velocity, which for waviness 2 is flat.

    Parameters
    ----------
    spectrum : RoadSpectrum
        The road; its waviness is taken as 2 (white velocity).
    speed : float
        Vehicle speed, m/s.

    Returns
    -------
    float
        W, m²/s² (per Hz, two-sided).

    Examples
    --------
    ISO 8608 class C at 20 m/s, checked against the velocity PSD at 2 Hz:

    >>> import math
    >>> from fullcar.road import RoadSpectrum, white_noise_intensity
    >>> road = RoadSpectrum.from_class("C")
    >>> W = white_noise_intensity(road, 20.0)
    >>> f"{W:.4e} m^2/s^2"
    '1.0106e-03 m^2/s^2'
    >>> velocity_psd = (2 * math.pi * 2.0) ** 2 * float(road.temporal_psd_hz(2.0, 20.0))  # one-sided
    >>> round(velocity_psd / 2 / W, 9)
    1.0
    """
    check_spectrum(spectrum)
    return 2 * math.pi**2 * spectrum.gd0 * spectrum.n0**2 * check_speed("speed", speed)


@dataclass(frozen=True)
class RoadModel:
    """The design's model of the road rates, driven by what the leading contacts measure.

    ż = A z + B w, ṙ = C z + D w, w white of two-sided intensity ``noise``;
    made by :func:`road_model` (see the module doc); every field is also a
    constructor argument.

    Attributes
    ----------
    variant : str
        ``"independent"``, ``"preview"`` or ``"preview+coherence"``.
    A : ndarray, shape (nz, nz)
        Dynamics of the exogenous states z, ż = A z + B w, 1/s.
    B : ndarray, shape (nz, nw)
        How the white noise w drives z.
    C : ndarray, shape (r, nz)
        ṙ = C z + D w: the rates of every road input (r of them, the
        displacement inputs of the vehicle), m/s per unit of z.
    D : ndarray, shape (r, nw)
        Direct part of ṙ.
    leaders : tuple of int
        Road inputs whose rates the controller measures (front wheels, or all
        inputs without preview).
    noise : ndarray, shape (nw, nw)
        Two-sided intensity of w, m²/s².
    states : tuple of str
        Names of z (``preview_<input>_<k>``, ``road_common_<k>``, ...).
    delays : dict
        Follower road input → (leader road input, delay in s).
    info : dict
        Padé order; the coherence fit's error or the noise correlation.

    Examples
    --------
    Without preview a quarter car's model has no states: the road rate is the
    white noise itself.

    >>> from fullcar.road import road_model
    >>> model = road_model([[0.0, 0.0]], ["z_r"], "independent", speed=20.0)
    >>> model.A.shape, model.leaders, model.D.tolist(), f"{model.noise[0, 0]:.4e}"
    ((0, 0), (0,), [[1.0]], '1.0106e-03')
    """

    variant: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    leaders: tuple
    noise: np.ndarray
    states: tuple
    delays: dict
    info: dict

    def observer(self) -> tuple[np.ndarray, np.ndarray]:
        """(A_o, B_o): ż = A_o z + B_o ṙ_lead rebuilds z from the measured leading rates.

        Returns
        -------
        A_o : ndarray, shape (nz, nz)
            A − B D_lead⁻¹ C_lead, stable (every filter is minimum phase).
        B_o : ndarray, shape (nz, leaders)
            B D_lead⁻¹.

        Examples
        --------
        >>> import numpy as np
        >>> from fullcar.road import road_model
        >>> model = road_model([[1.2, 0.0], [-1.7, 0.0]], ["front", "rear"], "preview", speed=20.0, pade_order=2)
        >>> A_o, B_o = model.observer()
        >>> A_o.shape, B_o.shape, bool(np.linalg.eigvals(A_o).real.max() < 0)
        ((2, 2), (2, 1), True)
        """
        return self._observer

    @functools.cached_property
    def _observer(self) -> tuple[np.ndarray, np.ndarray]:
        # Every loop closed with this controller needs it: computed once, handed out read-only.
        C_lead, D_lead = self.C[list(self.leaders)], self.D[list(self.leaders)]
        inverse = np.linalg.inv(D_lead)
        pair = (self.A - self.B @ inverse @ C_lead, self.B @ inverse)
        for array in pair:
            array.flags.writeable = False
        return pair


def road_model(positions, names, variant: str, *, speed: float, spectrum: RoadSpectrum | None = None,
               pade_order: int = 8, coherence_form: str = "filters") -> RoadModel:
    """The design's road model of ``variant`` for contacts at ``positions`` at ``speed`` (m/s).

    Parameters
    ----------
    positions : array_like, shape (r, 2)
        (x, y) of each road input's contact, m (``Vehicle.road_input_positions()``):
        they define the tracks and the delays.
    names : sequence of str
        The r road inputs' names (for the states and ``delays``).
    variant : {"independent", "preview", "preview+coherence"}
        No road knowledge; wheelbase preview; preview and left/right coherence.
    speed : float
        m/s, > 0.
    spectrum : RoadSpectrum, optional
        Sets the noise intensity (default ISO 8608 class C) and, for the
        filters, the waviness and the lowest wavelength; the gain does not
        depend on its roughness.
    pade_order : int
        Order of each delay's Padé approximation, 1–10.
    coherence_form : {"filters", "correlated"}
        How left/right coherence enters ``"preview+coherence"``.

    Returns
    -------
    RoadModel
        ż = A z + B w, ṙ = C z + D w, with the leaders, delays and noise intensity.

    Raises
    ------
    InputError
        A preview variant without a contact behind another on its track, or
        coherence without two tracks.

    Examples
    --------
    Preview on the two-axle pitch-plane car: the rear wheel meets the front
    wheel's road (2.885 m behind) 0.144 s later at 20 m/s, through a Padé
    approximation of that delay whose states the controller holds.

    >>> import numpy as np
    >>> from fullcar.road import road_model
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("pitch2")
    >>> names = car.road_inputs[:2]  # the displacement inputs (their rates follow)
    >>> model = road_model(car.road_input_positions(), names, "preview", speed=20.0, pade_order=2)
    >>> model.states, model.leaders
    (('preview_z0_r_1', 'preview_z0_r_2'), (0,))
    >>> model.delays
    {'z0_r': ('z0_f', 0.14425)}
    >>> bool(np.linalg.eigvals(model.A).real.max() < 0)
    True
    """
    positions = contact_positions("positions", positions)
    names = tuple(names)
    if len(names) != positions.shape[0]:
        raise InputError(f"names: one per contact ({positions.shape[0]}), got {len(names)}")
    choice("variant", variant, VARIANTS)
    choice("coherence_form", coherence_form, COHERENCE_FORMS)
    v = check_speed("speed", speed)
    spectrum = RoadSpectrum.from_class("C") if spectrum is None else check_spectrum(spectrum)
    integer("pade_order", pade_order, *PADE_ORDER_RANGE)
    intensity = white_noise_intensity(spectrum, v)
    r = len(names)
    if variant == "independent":
        return RoadModel(variant, np.zeros((0, 0)), np.zeros((0, r)), np.zeros((r, 0)), np.eye(r),
                         tuple(range(r)), intensity * np.eye(r), (), {}, {})
    groups = tracks(positions)
    leaders = [g[0] for g in groups]
    if not any(len(g) > 1 for g in groups):
        raise InputError(f"variant: {variant!r} needs road inputs one behind another on a track; these have none "
                         f"(contacts at x = {sorted(set(positions[:, 0].tolist()))} m)")
    filters = variant == "preview+coherence" and coherence_form == "filters"
    if variant == "preview+coherence" and (len(groups) < 2 or filters and len(groups) != 2):
        raise InputError(f"variant: 'preview+coherence' needs {'two' if filters else 'two or more'} tracks "
                         f"({coherence_form!r} form), the contacts have {len(groups)}")
    width = _width(positions, groups)
    # The common and difference tracks' states are named; the difference filter's zero at 0 moves a
    # decade below the band (the observer inverts the leaders' model).
    zero = 2 * math.pi * spectrum.band[0] / 10 * width if filters else 0.0
    shared, error = _track_rates(len(groups), "isotropic" if filters else "none", _Lti.gain(1.0),
                                 spectrum.waviness, width, v, zero)
    behind = np.empty(positions.shape[0])
    for group in groups:
        behind[group] = positions[group[0], 0] - positions[group, 0]
    model, delayed = _contact_rates(shared, groups, behind, v, "delay", pade_order)
    info: dict = {"pade_order": pade_order}
    states = []
    noise = intensity * np.eye(model.B.shape[1])
    if filters:
        n = len(coherence_filters(float(spectrum.waviness))[0][1])
        states = [f"road_common_{k + 1}" for k in range(n)] + [f"road_difference_{k + 1}" for k in range(n)]
        info["fit_error"] = error
    elif variant == "preview+coherence":
        # One constant correlation, the isotropic coherence at 1 Hz: the gain is independent of it.
        rho = float(isotropic_coherence(np.array([1.0 / v]), width, spectrum.waviness)[0])
        noise = intensity * (np.full((len(leaders), len(leaders)), rho) + (1 - rho) * np.eye(len(leaders)))
        info["correlation"] = rho
    lead_of = {i: g[0] for g in groups for i in g}
    states += [f"preview_{names[i]}_{k + 1}" for i, _ in delayed for k in range(pade_order)]
    delays = {names[i]: (names[lead_of[i]], float(tau)) for i, tau in delayed}
    return RoadModel(variant, model.A, model.B, model.C, model.D, tuple(leaders), noise, tuple(states), delays, info)
