"""The road under every wheel as a linear system driven by white noise.

The covariance analysis needs the road *rates* ṙ (m/s) under the wheels as
the output of a stable state-space model driven by unit white noise n (one
component per independent source, one-sided PSD 1 per Hz, intensity
``NOISE_INTENSITY`` = ½ in the Lyapunov equation, as :mod:`fullcar.road.filters`):

    ζ̇ = A ζ + B n,   ṙ = C ζ + D n.

The displacements r are the rates' integral; the analysis removes them with
the system's static map (see :mod:`.covariance`), so the model needs no
(non-stationary) integrator.

Pieces, each with its own stated error:

- **Track spectrum.** ISO 8608 G(f) = G_d(n0) n0^w v^(w−1) f^(−w). Its rate
  has the PSD b² (f/f0)^(2−w), b = 2π n0 √(G_d(n0) v), f0 = n0 v. For w = 2 the
  rate is white: exactly b·n (the integrated-white-noise road, no band limit).
  For w ≠ 2 the rate filter b·φ(s/ω0) is an Oustaloup fit of |φ(ix)| = x^((2−w)/2)
  over the spectrum's band widened by a decade each side, order two per
  decade; ``fit_error`` holds its largest relative PSD error inside the band.
- **Left/right coherence.** Two tracks are written as L = c + d and R = c − d
  with c, d independent, PSDs G·(1 ± ρ)/2, so that S_LL = G and S_LR = G ρ.
  (1 ± ρ(x))/2, x = 2π n B, is fitted once per waviness by |h_±(ix)|² with real
  poles and zeros (:func:`coherence_filters`); the fit's largest absolute
  error, as a fraction of G, is ``fit_error``. "none" is h_± = 1/√2 exactly,
  "identical" h_+ = 1, h_− = 0.
- **Wheelbase delay.** A wheel a distance d behind the front-most sees its
  track d/v later: e^(−s d/v), realised by an [order/order] Padé block on the
  track rate ("delay"), or independent copies of the tracks per axle
  ("independent"). :func:`fullcar.road.pade_bandwidth` gives the frequency
  up to which a given order's phase error stays small.
- **Optional rate cutoff.** A first-order low-pass at ``rate_cutoff`` (Hz):
  outputs that feel ṙ directly (tyre damping) have infinite variance on an
  unlimited-band road; the cutoff makes them finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy import linalg, optimize, signal

from fullcar.errors import InputError
from fullcar.road.coherence import isotropic_coherence
from fullcar.road.iso8608 import RoadSpectrum
from fullcar.validation import check_matrix, choice, positive

from .lyapunov import RoadModes, road_modes

__all__ = ["RoadRateModel", "road_rate_model", "coherence_filters", "pade_realisation", "COHERENCE", "FRONT_REAR"]

COHERENCE = ("isotropic", "none", "identical")
FRONT_REAR = ("delay", "independent")
_COHERENCE_GRID = np.geomspace(1e-3, 1e3, 600)


@dataclass(frozen=True)
class RoadRateModel:
    """ζ̇ = A ζ + B n, ṙ = C ζ + D n: road rates (m/s) under r wheels from unit white noise n.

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
        separate: see ``delay_order``.
    delay_order : int or None
        Padé order of the wheelbase delays, None without delays.
    modes : RoadModes
        The model's stationary covariance and eigenbasis (for :mod:`.lyapunov`).

    Examples
    --------
    For w = 2 one track's rate is white: ṙ = b·n with b = 2π n0 √(G_d(n0) v),
    no state at all:

    >>> import math
    >>> from fullcar.analysis.roadmodel import road_rate_model
    >>> from fullcar.road import RoadSpectrum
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
    delay_order: int | None
    modes: RoadModes = field(repr=False, compare=False, default=None)

    def __post_init__(self):
        if self.modes is None:
            object.__setattr__(self, "modes", road_modes(self.A, self.B, self.C))


class _Lti:
    """Minimal (A, B, C, D) algebra, NumPy only."""

    def __init__(self, A, B, C, D):
        self.A, self.B, self.C, self.D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, B, C, D))
        if self.A.size == 0:
            self.A = np.zeros((0, 0))
            self.B = np.zeros((0, self.D.shape[1]))
            self.C = np.zeros((self.D.shape[0], 0))

    @classmethod
    def gain(cls, k: float) -> "_Lti":
        return cls(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[k]])

    @classmethod
    def zpk(cls, zeros, poles, k) -> "_Lti":
        if len(poles) == 0:
            return cls.gain(k)
        A, B, C, D = signal.zpk2ss(zeros, poles, k)
        return cls(A, B, C, D)

    def then(self, other: "_Lti") -> "_Lti":
        """other ∘ self (self's output feeds other)."""
        n1, n2 = self.A.shape[0], other.A.shape[0]
        A = np.block([[self.A, np.zeros((n1, n2))], [other.B @ self.C, other.A]])
        B = np.vstack([self.B, other.B @ self.D])
        C = np.hstack([other.D @ self.C, other.C])
        return _Lti(A, B, C, other.D @ self.D)

    @staticmethod
    def diagonal(blocks) -> "_Lti":
        """Independent blocks side by side (inputs and outputs stacked)."""
        from scipy.linalg import block_diag

        return _Lti(block_diag(*[b.A for b in blocks]) if sum(b.A.shape[0] for b in blocks) else np.zeros((0, 0)),
                    block_diag(*[b.B for b in blocks]), block_diag(*[b.C for b in blocks]),
                    block_diag(*[b.D for b in blocks]))

    def mix(self, M) -> "_Lti":
        """Outputs replaced by M @ outputs."""
        M = np.asarray(M, dtype=float)
        return _Lti(self.A, self.B, M @ self.C, M @ self.D)


def pade_realisation(delay: float, order: int) -> _Lti:
    """[order/order] Padé approximant of e^(−s·delay) as a state-space block (NumPy; delay in s).

    Parameters
    ----------
    delay : float
        τ, s (> 0).
    order : int
        Numerator and denominator degree (≥ 1).

    Returns
    -------
    block
        An object with arrays ``A`` (order, order), ``B`` (order, 1),
        ``C`` (1, order) and ``D`` (1, 1), balanced.

    Examples
    --------
    All-pass, with the phase of :func:`fullcar.road.pade_delay` (python-control's Padé):

    >>> import numpy as np
    >>> from fullcar.analysis.roadmodel import pade_realisation
    >>> block = pade_realisation(0.145, 4)
    >>> s = 2j * np.pi * 3.0
    >>> H = (block.C @ np.linalg.solve(s * np.eye(4) - block.A, block.B) + block.D)[0, 0]
    >>> print(round(abs(H), 9), round(float(np.angle(H)), 3), round(-2 * np.pi * 3.0 * 0.145, 3))
    1.0 -2.733 -2.733
    """
    p = order
    k = np.arange(p + 1)
    coeff = np.array([math.factorial(2 * p - j) * math.factorial(p) /
                      (math.factorial(2 * p) * math.factorial(j) * math.factorial(p - j)) for j in k])
    # In σ = s·delay: N(σ) = Σ c_j (−σ)^j, D(σ) = Σ c_j σ^j; realise in σ, then rescale time.
    num, den = (coeff * (-1.0) ** k)[::-1], coeff[::-1]
    A, B, C, D = signal.tf2ss(num, den)
    # The companion form's entries span many decades at high order; a diagonal
    # similarity (balancing) keeps the later Lyapunov solve well conditioned.
    A, (scale, _) = linalg.matrix_balance(A, permute=False, separate=True)
    return _Lti(A / delay, B / scale[:, None] / delay, C * scale[None, :], D)


def _fit_magnitude(target, x, zeros0, poles0, fixed_zero: bool):
    """Real-pole/zero h with |h(ix)|² ≈ target(x) in least squares of the absolute difference."""
    nz = len(zeros0)

    def response(theta):
        z, p, k = np.exp(theta[:nz]), np.exp(theta[nz:-1]), np.exp(theta[-1])
        s = 1j * x
        h = k * np.prod(s[:, None] + z[None], axis=1) / np.prod(s[:, None] + p[None], axis=1)
        return h * s if fixed_zero else h

    theta0 = np.concatenate([np.log(zeros0), np.log(poles0), [0.0]])
    fit = optimize.least_squares(lambda th: np.abs(response(th)) ** 2 - target, theta0, method="lm", max_nfev=4000)
    z, p, k = np.exp(fit.x[:nz]), np.exp(fit.x[nz:-1]), float(np.exp(fit.x[-1]))
    error = float(np.abs(np.abs(response(fit.x)) ** 2 - target).max())
    return z, p, k, error


@lru_cache(maxsize=16)
def coherence_filters(waviness: float = 2.0, order: int = 3):
    """Fitted common/difference filters in x = 2π n B (dimensionless Laplace variable).

    Returns ((zeros, poles, gain) of h_+, (zeros, poles, gain) of h_−, error):
    h_− has a further zero at 0. ``error`` = max over x of
    ||h_+|² − (1+ρ)/2| + ||h_−|² − (1−ρ)/2|, a fraction of the track PSD.

    Parameters
    ----------
    waviness : float, optional
        w of the track PSD, which sets ρ (:func:`fullcar.road.isotropic_coherence`).
    order : int, optional
        Number of poles of each filter.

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
    >>> from fullcar.analysis.roadmodel import coherence_filters
    >>> (zp, pp, kp), (zm, pm, km), error = coherence_filters(2.0)
    >>> s = 1e-4j
    >>> plus = kp * np.prod([s - z for z in zp]) / np.prod([s - p for p in pp])
    >>> print(len(pp), round(abs(plus) ** 2, 3), zm[0], error < 0.003)
    3 1.0 0.0 True
    """
    x = _COHERENCE_GRID
    rho = isotropic_coherence(x / (2 * math.pi), 1.0, waviness)
    poles = np.geomspace(0.3, 6.0, order)
    zp, pp, kp, ep = _fit_magnitude((1 + rho) / 2, x, poles * 2 ** (0.5 / order), poles, False)
    zm, pm, km, em = _fit_magnitude((1 - rho) / 2, x, poles[1:] * 1.5, poles, True)
    sp = np.abs(kp * np.prod(1j * x[:, None] + zp, 1) / np.prod(1j * x[:, None] + pp, 1)) ** 2
    sm = np.abs(km * 1j * x * np.prod(1j * x[:, None] + zm, 1) / np.prod(1j * x[:, None] + pm, 1)) ** 2
    error = float((np.abs(sp - (1 + rho) / 2) + np.abs(sm - (1 - rho) / 2)).max())
    return (tuple(-zp), tuple(-pp), kp), (tuple([0.0] + list(-zm)), tuple(-pm), km), error


def _oustaloup(gamma: float, low: float, high: float, order: int):
    """Zeros, poles, gain of s^γ ≈ K Π (s − z_k)/(s − p_k) on [low, high] rad/s (Oustaloup 2N+1 cells)."""
    N = order
    k = np.arange(-N, N + 1)
    ratio = high / low
    zeros = -low * ratio ** ((k + N + 0.5 * (1 - gamma)) / (2 * N + 1))
    poles = -low * ratio ** ((k + N + 0.5 * (1 + gamma)) / (2 * N + 1))
    return zeros, poles, high**gamma


def _waviness_filter(spectrum: RoadSpectrum, speed: float):
    """(block from noise to track rate, relative PSD error in the band)."""
    b = 2 * math.pi * spectrum.n0 * math.sqrt(spectrum.gd0 * speed)
    if math.isclose(spectrum.waviness, 2.0):
        return _Lti.gain(b), 0.0
    x1, x2 = spectrum.band[0] / spectrum.n0, spectrum.band[1] / spectrum.n0
    low, high = x1 / 10, x2 * 10
    order = int(math.ceil(math.log10(high / low)))
    gamma = (2 - spectrum.waviness) / 2
    z, p, k = _oustaloup(gamma, low, high, order)
    x = np.geomspace(x1, x2, 400)
    h = k * np.prod(1j * x[:, None] - z, 1) / np.prod(1j * x[:, None] - p, 1)
    ratio = np.abs(h) ** 2 / x ** (2 * gamma)
    k /= math.sqrt(math.sqrt(ratio.max() * ratio.min()))  # centre the ripple
    error = float(np.abs(ratio / math.sqrt(ratio.max() * ratio.min()) - 1).max())
    w0 = 2 * math.pi * spectrum.n0 * speed  # φ(s/ω0): zeros and poles scale by ω0
    return _Lti.zpk(z * w0, p * w0, b * k), error  # equal counts: the gain is unchanged by the scaling


def _track_pair(coherence: str, waviness: float, width: float, speed: float, rate: _Lti):
    """Two track rates (left, right) from two noises: (block, fit error)."""
    if coherence == "identical":
        return rate.mix([[1.0], [1.0]]), 0.0
    if coherence == "none":
        return _Lti.diagonal([rate, rate]), 0.0
    (zp, pp, kp), (zm, pm, km), error = coherence_filters(float(waviness))
    scale = speed / width  # x = ω B / v: a pole at x = p sits at ω = p v / B
    plus = _Lti.zpk(np.array(zp) * scale, np.array(pp) * scale, kp)
    minus = _Lti.zpk(np.array(zm) * scale, np.array(pm) * scale, km)  # as many zeros as poles: gain unscaled
    common = plus.then(rate)
    difference = minus.then(rate)
    return _Lti.diagonal([common, difference]).mix([[1.0, 1.0], [1.0, -1.0]]), error


def road_rate_model(spectrum: RoadSpectrum, positions, speed: float, coherence: str = "isotropic",
                    front_rear: str = "delay", delay_order: int = 8, rate_cutoff: float | None = None) -> RoadRateModel:
    """The white-noise model of the road rates under each wheel (see the module doc).

    Parameters
    ----------
    spectrum : RoadSpectrum
        The PSD of each track.
    positions : array_like (r, 2)
        (x, y) of each contact, m; wheels with the same y share a track (one or two tracks).
    speed : float
        m/s.
    coherence : {"isotropic", "none", "identical"}
        Coherency between the two tracks (fitted, independent, or one track).
    front_rear : {"delay", "independent"}
        Rear wheels see the front wheels' tracks delayed (Padé), or independent copies.
    delay_order : int
        Padé order (1-10) of the wheelbase delays.
    rate_cutoff : float, optional
        Hz; a first-order low-pass on every track rate.

    Returns
    -------
    RoadRateModel
        The model, with its fit error and delay order; cached per arguments.

    Examples
    --------
    Four wheels on two coherent tracks with Padé delays of order 8 on the rear
    wheels; the coherence fit stays within 0.3 % of the track PSD:

    >>> from fullcar.analysis.roadmodel import road_rate_model
    >>> from fullcar.road import RoadSpectrum
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> model = road_rate_model(RoadSpectrum.from_class("C"), wheels, speed=20.0)
    >>> print(model.A.shape, model.C.shape, model.delay_order, model.fit_error < 0.003)
    (22, 22) (4, 22) 8 True
    """
    positions = check_matrix("positions", positions, (None, 2))
    v = positive("speed", speed, "m/s")
    return _road_rate_model(spectrum, tuple(map(tuple, positions.tolist())), v, coherence, front_rear, delay_order,
                            rate_cutoff)


@lru_cache(maxsize=64)
def _road_rate_model(spectrum, positions, v, coherence, front_rear, delay_order, rate_cutoff) -> RoadRateModel:
    """Cached body of :func:`road_rate_model`: sweeps and repeated calls reuse the same road."""
    positions = np.array(positions, dtype=float)
    choice("coherence", coherence, COHERENCE)
    choice("front_rear", front_rear, FRONT_REAR)
    if isinstance(delay_order, bool) or not isinstance(delay_order, int) or not 1 <= delay_order <= 10:
        raise InputError(f"delay_order: must be an integer from 1 to 10, got {delay_order!r}")
    rate, error = _waviness_filter(spectrum, v)
    if rate_cutoff is not None:
        wc = 2 * math.pi * positive("rate_cutoff", rate_cutoff, "Hz")
        rate = rate.then(_Lti([[-wc]], [[wc]], [[1.0]], [[0.0]]))
    lateral, track_of = np.unique(np.round(positions[:, 1], 9), return_inverse=True)
    if lateral.size > 2:
        raise InputError(f"positions: the covariance road model handles one or two tracks, got {lateral.size} "
                         f"lateral positions {lateral.tolist()} m")
    if lateral.size == 2:
        tracks, fit = _track_pair(coherence, spectrum.waviness, float(lateral[1] - lateral[0]), v, rate)
        error = max(error, fit)
        tracks = tracks.mix([[0.0, 1.0], [1.0, 0.0]])  # outputs in the order of ``lateral`` (right, then left)
    else:
        tracks = rate
    behind = positions[:, 0].max() - positions[:, 0]
    axles = np.unique(np.round(behind, 9))
    ntr = lateral.size
    if front_rear == "independent":
        # One independent copy of the tracks per axle; each wheel reads its axle's copy.
        copies = _Lti.diagonal([tracks] * axles.size)
        select = np.zeros((positions.shape[0], ntr * axles.size))
        for i in range(positions.shape[0]):
            axle = int(np.searchsorted(axles, round(float(behind[i]), 9)))
            select[i, axle * ntr + track_of[i]] = 1.0
        return RoadRateModel(*_arrays(copies.mix(select)), error, None)
    # Shared track states; each wheel behind the front-most reads its track through a Padé block.
    select = np.eye(ntr)[track_of]
    blocks = [_Lti.gain(1.0) if d <= 1e-9 else pade_realisation(d / v, delay_order) for d in behind]
    model = tracks.mix(select).then(_Lti.diagonal(blocks))
    order = delay_order if np.any(behind > 1e-9) else None
    return RoadRateModel(*_arrays(model), error, order)


def _arrays(block: _Lti):
    return block.A, block.B, block.C, block.D
