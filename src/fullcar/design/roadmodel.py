"""Road models for the design: which road inputs lead, which follow, and what drives them.

The design treats the road's *rates* as the disturbance. For ISO 8608 roads of
waviness 2 the track velocity is white noise of one-sided PSD
4π² G_d(n₀) n₀² v (m²/s² per Hz), so an H2-optimal state feedback for the
road needs no further road states (variant ``"independent"``). What a
controller can know ahead comes in through exogenous states z:

* ``"preview"``: a wheel behind another on the same track sees its road
  Δx/v later. Each follower's rate is its leader's through a Padé
  approximation of e^{−sΔx/v}; the chain's states hold what the rear wheels
  will meet.
* ``"preview+coherence"``: as preview, with left/right coherence in the
  model, either as correlated noise into the same model (``coherence=
  "correlated"``: the full-state gain cannot depend on a noise covariance) or
  as a common and a difference track with their own first-order filters
  fitted to the isotropic coherence (``coherence="filters"``).

Every model is ż = A z + B w with the rates of the leading inputs
ṙ_lead = C_lead z + D_lead w (D_lead invertible) and of all inputs
ṙ = C z + D w. A controller reconstructs z from the measured leading rates
with the inverse model (stable: every filter is minimum phase).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from fullcar.errors import InputError
from fullcar.road import RoadSpectrum, isotropic_coherence
from fullcar.validation import choice, positive

__all__ = ["VARIANTS", "COHERENCE_FORMS", "RoadModel", "road_model", "tracks", "coherence_filters",
           "pade_state_space", "white_noise_intensity"]

VARIANTS = ("independent", "preview", "preview+coherence")
COHERENCE_FORMS = ("filters", "correlated")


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
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.design.roadmodel import white_noise_intensity
    >>> road = RoadSpectrum.from_class("C")
    >>> W = white_noise_intensity(road, 20.0)
    >>> f"{W:.4e} m^2/s^2"
    '1.0106e-03 m^2/s^2'
    >>> velocity_psd = (2 * math.pi * 2.0) ** 2 * float(road.temporal_psd_hz(2.0, 20.0))  # one-sided
    >>> round(velocity_psd / 2 / W, 9)
    1.0
    """
    return 2 * math.pi**2 * spectrum.gd0 * spectrum.n0**2 * speed


def tracks(positions: np.ndarray, tolerance: float = 1e-9) -> list[list[int]]:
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
    >>> from fullcar.design.roadmodel import tracks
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


@functools.lru_cache(maxsize=64)
def pade_state_space(delay: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of the [order/order] Padé approximation of e^{−s·delay}, well scaled.

    The diagonal Padé approximant is all-pass, N(−s)/N(s); it is built as a
    cascade of first- and second-order all-pass sections, one per real pole or
    pole pair, each with states of the size of its input. The companion form
    of the same transfer function has entries up to (order/delay)^order
    (~10¹⁵ for order 8 at 0.14 s), which ruins the Riccati equation.

    Parameters
    ----------
    delay : float
        The delay τ, s, > 0.
    order : int
        Padé order, 1–10 (as many states).

    Returns
    -------
    A, B, C, D : ndarray
        Shapes (order, order), (order, 1), (1, order), (1, 1); read-only
        (the result is cached).

    Examples
    --------
    All-pass: unit gain at DC and at every frequency.

    >>> import numpy as np
    >>> from fullcar.design.roadmodel import pade_state_space
    >>> A, B, C, D = pade_state_space(0.14425, 4)
    >>> s = 2j * np.pi * 3.0  # 3 Hz
    >>> H = (C @ np.linalg.solve(s * np.eye(4) - A, B) + D)[0, 0]
    >>> round(float(abs(H)), 9), round(float((D - C @ np.linalg.solve(A, B))[0, 0]), 9)
    (1.0, 1.0)
    """
    import control

    _, den = control.pade(delay, order)
    poles = np.roots(den)
    sections = []
    for lam in sorted(poles[poles.imag >= -1e-12 * np.abs(poles)], key=lambda z: (abs(z), z.imag)):
        if abs(lam.imag) <= 1e-9 * abs(lam):
            b = math.sqrt(-2 * lam.real)  # −(s + λ)/(s − λ) = −1 + 2|λ|/(s − λ)
            sections.append((np.array([[lam.real]]), np.array([[b]]), np.array([[b]]), np.array([[-1.0]])))
        else:
            sigma, w0 = -lam.real, abs(lam)  # (s² − 2σs + ω0²)/(s² + 2σs + ω0²) = 1 − 4σs/(s² + 2σs + ω0²)
            g = 2 * math.sqrt(sigma)
            sections.append((np.array([[-2 * sigma, -w0], [w0, 0.0]]), np.array([[g], [0.0]]),
                             np.array([[-g, 0.0]]), np.array([[1.0]])))
    A, B, C, D = sections[0]
    for A2, B2, C2, D2 in sections[1:]:
        A = np.block([[A, np.zeros((A.shape[0], A2.shape[0]))], [B2 @ C, A2]])
        B = np.vstack([B, B2 @ D])
        C = np.hstack([D2 @ C, C2])
        D = D2 @ D
    for array in (A, B, C, D):
        array.flags.writeable = False  # cached: shared by every caller
    return A, B, C, D


@functools.lru_cache(maxsize=8)
def _normalised_filter_fit(waviness: float) -> tuple[float, float, float, float]:
    """First-order fits in x = ωB/v of |H_c|² = ½(x² + 2a_c²)/(x² + a_c²)·… (see coherence_filters)."""
    x = np.logspace(-2.5, 1.5, 400)
    gamma = isotropic_coherence(x / (2 * math.pi), 1.0, waviness)  # n·B = x/2π with B = 1

    def common(p):
        a, b = np.exp(p)
        return 0.5 * (x**2 + b**2) / (x**2 + a**2)

    def difference(p):
        a, b = np.exp(p)
        return 0.5 * (x**2 + a**2) / (x**2 + b**2)

    fit_c = optimize.least_squares(lambda p: common(p) - (1 + gamma) / 2, np.log([0.5, 0.7]))
    fit_d = optimize.least_squares(lambda p: difference(p) - (1 - gamma) / 2, np.log([0.05, 1.0]))
    a_c, b_c = np.exp(fit_c.x)
    a_d, b_d = np.exp(fit_d.x)
    return float(a_c), float(b_c), float(a_d), float(b_d)


def coherence_filters(track_width: float, speed: float, waviness: float = 2.0) -> dict:
    """Common- and difference-track filters for two tracks ``track_width`` (m) apart at ``speed`` (m/s).

    With w_c, w_d independent white noises of one track's intensity,
    ṙ_left = H_c w_c + H_d w_d and ṙ_right = H_c w_c − H_d w_d, where
    H_c(s) = (s + b_c)/(√2 (s + a_c)) and H_d(s) = (s + a_d)/(√2 (s + b_d)):
    |H_c|² and |H_d|² approximate (1 ± ρ)/2, ρ the isotropic coherence, so
    the tracks' coherence is (|H_c|² − |H_d|²)/(|H_c|² + |H_d|²).

    Parameters
    ----------
    track_width : float
        Lateral distance B of the two tracks, m.
    speed : float
        Vehicle speed v, m/s.
    waviness : float
        ISO 8608 waviness w of the road.

    Returns
    -------
    dict
        ``a_c, b_c, a_d, b_d`` in rad/s and ``coherence_error``, the largest
        |ρ_fit − ρ| over 0.003 ≤ ωB/v ≤ 30.

    Examples
    --------
    The fit is made once in ωB/v, so the corner frequencies scale with v/B:

    >>> from fullcar.design.roadmodel import coherence_filters
    >>> fit = coherence_filters(1.5, 20.0)
    >>> round(fit["coherence_error"], 3)
    0.035
    >>> round(coherence_filters(1.5, 40.0)["a_c"] / fit["a_c"], 9)
    2.0
    """
    width = positive("track_width", track_width, "m")
    v = positive("speed", speed, "m/s")
    a_c, b_c, a_d, b_d = _normalised_filter_fit(float(waviness))
    x = np.logspace(-2.5, 1.5, 400)
    hc = 0.5 * (x**2 + b_c**2) / (x**2 + a_c**2)
    hd = 0.5 * (x**2 + a_d**2) / (x**2 + b_d**2)
    rho = isotropic_coherence(x / (2 * math.pi), 1.0, waviness)
    error = float(np.abs((hc - hd) / (hc + hd) - rho).max())
    scale = v / width
    return {"a_c": a_c * scale, "b_c": b_c * scale, "a_d": a_d * scale, "b_d": b_d * scale,
            "coherence_error": error}


@dataclass(frozen=True)
class RoadModel:
    """The design's model of the road rates (see the module docstring).

    Made by :func:`road_model`; every field is also a constructor argument.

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
        Names of z (``preview_<input>_<k>``, ``road_common``, ...).
    delays : dict
        Follower road input → (leader road input, delay in s).
    info : dict
        Padé order, coherence filter poles and their fit error.

    Examples
    --------
    Without preview a quarter car's model has no states: the road rate is the
    white noise itself.

    >>> from fullcar.design import road_model
    >>> from fullcar.vehicle import Vehicle
    >>> model = road_model(Vehicle("quarter2"), "independent", speed=20.0)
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
        >>> from fullcar.design import road_model
        >>> from fullcar.vehicle import Vehicle
        >>> A_o, B_o = road_model(Vehicle("pitch2"), "preview", speed=20.0, pade_order=2).observer()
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


def road_model(vehicle, variant: str, *, speed: float, spectrum: RoadSpectrum | None = None,
               pade_order: int = 8, coherence: str = "filters") -> RoadModel:
    """The road model of ``variant`` for ``vehicle``'s road inputs at ``speed`` (m/s).

    Parameters
    ----------
    vehicle : Vehicle
        Its road contact positions define the tracks and the delays.
    variant : {"independent", "preview", "preview+coherence"}
    speed : float
        m/s, > 0.
    spectrum : RoadSpectrum, optional
        Sets the noise intensity (default ISO 8608 class C); the gain does not
        depend on it.
    pade_order : int
        Order of each delay's Padé approximation, 1–10.
    coherence : {"filters", "correlated"}
        How left/right coherence enters ``"preview+coherence"``.

    Returns
    -------
    RoadModel
        ż = A z + B w, ṙ = C z + D w, with the leaders, delays and noise intensity.

    Examples
    --------
    Preview on the two-axle pitch-plane car: the rear wheel meets the front
    wheel's road (2.885 m behind) 0.144 s later at 20 m/s, through a Padé
    approximation of that delay whose states the controller holds.

    >>> import numpy as np
    >>> from fullcar.design import road_model
    >>> from fullcar.vehicle import Vehicle
    >>> model = road_model(Vehicle("pitch2"), "preview", speed=20.0, pade_order=2)
    >>> model.states, model.leaders
    (('preview_z0_r_1', 'preview_z0_r_2'), (0,))
    >>> model.delays
    {'z0_r': ('z0_f', 0.14425)}
    >>> bool(np.linalg.eigvals(model.A).real.max() < 0)
    True
    """
    choice("variant", variant, VARIANTS)
    choice("coherence", coherence, COHERENCE_FORMS)
    v = positive("speed", speed, "m/s")
    spectrum = spectrum or RoadSpectrum.from_class("C")
    if isinstance(pade_order, bool) or not isinstance(pade_order, int) or not 1 <= pade_order <= 10:
        raise InputError(f"pade_order: must be an integer from 1 to 10, got {pade_order!r}")
    names = vehicle.road_inputs[: len(vehicle.road_inputs) // 2]
    r = len(names)
    intensity = white_noise_intensity(spectrum, v)
    if variant == "independent":
        return RoadModel(variant, np.zeros((0, 0)), np.zeros((0, r)), np.zeros((r, 0)), np.eye(r),
                         tuple(range(r)), intensity * np.eye(r), (), {}, {})
    positions = vehicle.road_input_positions()
    groups = tracks(positions)
    if not any(len(g) > 1 for g in groups):
        raise InputError(f"variant: {variant!r} needs road inputs one behind another on a track; "
                         f"{vehicle.model} has none (contacts at x = {sorted(set(positions[:, 0].tolist()))} m)")
    leaders = [g[0] for g in groups]
    nl = len(leaders)
    info: dict = {"pade_order": pade_order}
    # The leaders' model: ṙ_lead = C_l z + D_l w.
    if variant == "preview+coherence" and coherence == "filters":
        if nl != 2:
            raise InputError(f"coherence: the common/difference model needs two tracks, {vehicle.model} has {nl}")
        width = abs(positions[leaders[0], 1] - positions[leaders[1], 1])
        fit = coherence_filters(width, v, spectrum.waviness)
        info.update(fit)
        s2 = 1 / math.sqrt(2)
        # H_c = (s + b_c)/(√2(s + a_c)): ẋ = −a_c x + w_c, ṙ_c = s2((b_c − a_c) x + w_c); likewise H_d.
        A_l = np.diag([-fit["a_c"], -fit["b_d"]])
        B_l = np.eye(2)
        hc, hd = s2 * (fit["b_c"] - fit["a_c"]), s2 * (fit["a_d"] - fit["b_d"])
        C_l = np.array([[hc, hd], [hc, -hd]])  # leaders[0] is the left (larger y) track
        D_l = np.array([[s2, s2], [s2, -s2]])
        states = ["road_common", "road_difference"]
        noise = intensity * np.eye(2)
    else:
        A_l, B_l, C_l, D_l = np.zeros((0, 0)), np.zeros((0, nl)), np.zeros((nl, 0)), np.eye(nl)
        states = []
        noise = intensity * np.eye(nl)
        if variant == "preview+coherence":
            # One constant correlation, the isotropic coherence at 1 Hz: the gain is independent of it.
            width = abs(positions[leaders[0], 1] - positions[leaders[-1], 1])
            rho = float(isotropic_coherence(np.array([1.0 / v]), width, spectrum.waviness)[0])
            noise = intensity * (np.full((nl, nl), rho) + (1 - rho) * np.eye(nl))
            info["correlation"] = rho
    rows_C = {lead: C_l[k] for k, lead in enumerate(leaders)}
    rows_D = {lead: D_l[k] for k, lead in enumerate(leaders)}
    chains = []
    delays = {}
    for group in groups:
        lead = group[0]
        for follower in group[1:]:
            tau = (positions[lead, 0] - positions[follower, 0]) / v
            delays[names[follower]] = (names[lead], float(tau))
            chains.append((lead, follower, *pade_state_space(tau, pade_order)))
    nz = A_l.shape[0] + sum(c[2].shape[0] for c in chains)
    A = np.zeros((nz, nz))
    B = np.zeros((nz, B_l.shape[1]))
    C = np.zeros((r, nz))
    D = np.zeros((r, B_l.shape[1]))
    n0 = A_l.shape[0]
    A[:n0, :n0], B[:n0] = A_l, B_l
    for lead in leaders:
        C[lead, :n0], D[lead] = rows_C[lead], rows_D[lead]
    offset = n0
    for lead, follower, Ap, Bp, Cp, Dp in chains:
        p = Ap.shape[0]
        block = slice(offset, offset + p)
        A[block, block] = Ap
        # The chain's input is the leader's rate, itself C[lead] z + D[lead] w.
        A[block, :n0] += Bp @ C[lead, :n0][None, :]
        B[block] = Bp @ D[lead][None, :]
        C[follower, block] = Cp[0]
        C[follower, :n0] += Dp[0, 0] * C[lead, :n0]
        D[follower] = Dp[0, 0] * D[lead]
        states += [f"preview_{names[follower]}_{i + 1}" for i in range(p)]
        offset += p
    return RoadModel(variant, A, B, C, D, tuple(leaders), noise, tuple(states), delays, info)
