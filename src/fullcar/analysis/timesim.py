"""Time simulation of a road-driven system: exact discretisation, many realisations, saturation.

The system is taken in its road-displacement form: with E = G_ṙ (the rate
columns of G), ξ = z − E r obeys ξ̇ = A ξ + (A E + G_r) r, and
y = C ξ + (C E + D_r) r + D_ṙ ṙ, so only the road displacement r enters the
state equation and an ideal hold of r needs no impulses.

Holds (as ``scipy.signal.lsim``'s ``interp``):

- ``"foh"`` (default): r is piecewise linear between samples; ṙ on
  [t_k, t_k+1) is the slope of that piece (reported right-continuous).
- ``"zoh"``: r is constant on [t_k, t_k+1); ṙ is zero except for Dirac
  impulses at the jumps, which outputs that feel ṙ directly would carry and
  which are not reported (their regular part is).

Over each step the state moves by one matrix exponential of the augmented
[A, G_ξ, ·] (the lsim construction), exactly for that input. Without
saturation the recursion ξ_{k+1} = Φ ξ_k + Γ_0 r_k + Γ_1 r_{k+1} is run in
the eigenbasis of Φ, one first-order recursion per mode (one
``scipy.signal.lfilter`` call per mode of each conjugate pair over a chunk of
realisations, or, for many realisations, one vectorised step per sample over
all of them), so the cost per sample does not depend on the record's length
(:func:`_linear_response`); a defective or nearly defective Φ (κ(V) > 10⁶)
is stepped in the state basis instead. With a force limit
(``loop_matrices().force_limit``) the control u = clip(−K z − K_w w, ±limit) is evaluated at every sample and held
over the step (a controller sampled at the simulation rate): a loop over
samples, vectorised over realisations.

Random roads: :func:`fullcar.road.wheel_realisations` synthesises them on the
FFT grid (``method="ifft"``), all realisations at once, profile length v·T
and spacing v/fs, and every wheel's samples are its track's exact values at
X − d (d behind the front-most wheel: the delay d/v is a phase shift of each
harmonic, not rounded to the grid); the hold then interpolates them like any input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from fullcar.errors import InputError
from fullcar.road.iso8608 import RoadSpectrum, check_spectrum
from fullcar.road.synthesis import wheel_realisations
from fullcar.validation import choice, finite_array, integer, positive, time_samples
from fullcar.validation import speed as check_speed

from .results import Result
from .signals import output_list, road_system, road_system_argument

__all__ = ["HOLDS", "TimeResponse", "discretise", "simulate", "simulate_road"]

HOLDS = ("foh", "zoh")
_CONDITION_LIMIT = 1e6


@dataclass
class TimeResponse(Result):
    """Time histories of outputs for R realisations.

    Attributes
    ----------
    time : ndarray (N,)
        s.
    outputs : tuple of str (ny,)
        Output names.
    units : tuple of str (ny,)
        SI unit of each output.
    values : ndarray (R, N, ny)
        Output histories, output units.
    road : ndarray (R, N, r)
        Road displacement under each road input, m.
    road_inputs : tuple of str (r,)
        Names of the road displacement inputs.
    forces : ndarray (R, N, m) or None
        Actuator forces applied (after saturation), N; None for a passive system.
    saturated : float
        Fraction of force samples at the limit (0 without a limit).
    hold : {"foh", "zoh"}
        How the road was held between samples.

    Examples
    --------
    >>> from fullcar.analysis.timesim import simulate_road
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> result = simulate_road(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, 5.0,
    ...                        ["z_s_ddot", "suspension_travel"], fs=200.0, realisations=2, seed=1)
    >>> print(result.values.shape, result.road.shape, result.of("z_s_ddot").shape, result.units, result.forces)
    (2, 1000, 2) (2, 1000, 1) (2, 1000) ('m/s^2', 'm') None
    """

    time: np.ndarray
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    values: np.ndarray
    road: np.ndarray
    road_inputs: tuple[str, ...]
    forces: np.ndarray | None
    saturated: float
    hold: str

    axis = "time [s]"

    def _samples(self):
        return self.time

    def _data(self) -> np.ndarray:
        return self.values

    def rms(self, skip: float = 0.0) -> dict[str, float]:
        """RMS over time (after ``skip`` s) and all realisations, output units.

        Parameters
        ----------
        skip : float, optional
            Seconds left out at the start, s.

        Returns
        -------
        dict of str to float
            Output name → RMS.
        """
        keep = self.time >= self.time[0] + skip
        return {n: float(np.sqrt(np.mean(self.values[:, keep, k] ** 2))) for k, n in enumerate(self.outputs)}

    def _columns(self, realisation: int = 0) -> dict:
        """One realisation's outputs, then its road inputs (m)."""
        columns = {f"{n} [{u}]": self.values[realisation, :, k] for k, (n, u) in enumerate(zip(self.outputs, self.units))}
        for j, name in enumerate(self.road_inputs):
            columns[f"{name} [m]"] = self.road[realisation, :, j]
        return columns

    def to_pandas(self, realisation: int = 0):
        """One realisation as a DataFrame indexed by time (s), columns "name [unit]"; needs pandas.

        Parameters
        ----------
        realisation : int, optional
            Which of the R realisations.

        Returns
        -------
        pandas.DataFrame
            Outputs, then the road inputs (m).

        Raises
        ------
        MissingDependencyError
            When pandas is not installed (``pip install 'fullcar[pandas]'``).
        """
        return self._frame(self._columns(realisation))


def discretise(A, B, dt: float, hold: str = "foh"):
    """(Φ, Γ_0, Γ_1) with x_{k+1} = Φ x_k + Γ_0 u_k + Γ_1 u_{k+1}, exact for the hold (Γ_1 = 0 for ZOH).

    Parameters
    ----------
    A : ndarray (n, n)
        System matrix, 1/s.
    B : ndarray (n, m)
        Input matrix.
    dt : float
        Sample interval, s.
    hold : {"foh", "zoh"}, optional
        Piecewise-linear or piecewise-constant input between samples.

    Returns
    -------
    Phi : ndarray (n, n)
        e^(A dt).
    Gamma_0 : ndarray (n, m)
        Weight of u_k.
    Gamma_1 : ndarray (n, m)
        Weight of u_{k+1}; zero for ZOH.

    Examples
    --------
    ZOH agrees with ``scipy.signal.cont2discrete``; for a constant input FOH's
    Γ_0 + Γ_1 is ZOH's Γ:

    >>> import numpy as np
    >>> from scipy.signal import cont2discrete
    >>> from fullcar.analysis.timesim import discretise
    >>> from fullcar.vehicle import Vehicle
    >>> A, B, _ = Vehicle("quarter2").state_space()
    >>> Phi, G0, _ = discretise(A, B, 0.01, hold="zoh")
    >>> Ad, Bd, *_ = cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), 0.01, method="zoh")
    >>> _, F0, F1 = discretise(A, B, 0.01, hold="foh")
    >>> print(np.allclose(Phi, Ad), np.allclose(G0, Bd), np.allclose(F0 + F1, Bd))
    True True True
    """
    n, m = B.shape
    if hold == "zoh":
        M = np.zeros((n + m, n + m))
        M[:n, :n], M[:n, n:] = A * dt, B * dt
        E = linalg.expm(M)
        return E[:n, :n], E[:n, n:], np.zeros((n, m))
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n:n + m], M[n:n + m, n + m:] = A * dt, B * dt, np.eye(m)
    E = linalg.expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    return Phi, G1 - G2, G2


def _linear_response(Phi, G0, G1, C, F, E, r, x0, chunk: int = 32):
    """y_k = C ξ_k + F r_k for ξ_{k+1} = Φ ξ_k + G0 r_k + G1 r_{k+1}, ξ_0 = x0 − E r_0; r (R, N, nr) → (R, N, ny).

    (E may include the start: with z(0) = X r_0, pass E − X.)

    With ξ̃ = ξ − G1 r the recursion has one input matrix Γ̃ = Φ G1 + G0 and
    y = C ξ̃ + (C G1 + F) r. In the eigenbasis Φ = V Λ V⁻¹ each mode is a
    first-order recursion η_{k+1} = λ η_k + (V⁻¹ Γ̃ r_k)_mode, summed in
    compiled code at a fixed cost per sample: for a few sequences (modes ×
    realisations below :data:`_STEP_WIDTH`) one ``scipy.signal.lfilter`` call
    per mode over a chunk of realisations; for many, one vectorised step per
    sample over all of them at once (:func:`_modal_steps`), whose Python cost
    per step is shared by the sequences. Φ is real, so its complex
    eigenvalues come in conjugate pairs whose LAPACK eigenvectors are exact
    conjugates: one mode of each pair is run and counted twice in the real
    part. A defective or nearly defective Φ (κ(V) > 10⁶, where the eigenbasis
    would lose more than 10⁻¹⁰ of the peak) is stepped in the state basis
    instead (:func:`_stepped_response`).
    """
    from scipy.signal import lfilter

    R, N, _ = r.shape
    lam, V = np.linalg.eig(Phi)
    if not np.isfinite(lam).all() or np.linalg.cond(V) > _CONDITION_LIMIT:
        return _stepped_response(Phi, G0, G1, C, F, E, r, x0)
    V = V.astype(complex, copy=False)
    keep = np.flatnonzero(lam.imag >= 0)  # one mode of each conjugate pair, and the real modes
    V_inv = np.linalg.inv(V)[keep]
    lam = lam[keep].astype(complex, copy=False)
    inputs = V_inv @ (Phi @ G1 + G0)  # (modes, nr): what r_k adds to each mode
    start = V_inv @ (E + G1)  # η̃_0 = V⁻¹ x0 − V⁻¹ (E + G1) r_0
    free = V_inv @ x0
    CV = (C @ V[:, keep]) * np.where(lam.imag > 0, 2.0, 1.0)  # (ny, modes); a pair's partner is the conjugate
    y = r @ (C @ G1 + F).T
    if lam.size * R >= _STEP_WIDTH:
        for first in range(0, R, _STEP_CHUNK):
            part = r[first:first + _STEP_CHUNK]
            _modal_steps(lam, inputs, CV, part, free - part[:, 0] @ start.T, y[first:first + _STEP_CHUNK])
        return y
    for first in range(0, R, chunk):
        part = np.ascontiguousarray(r[first:first + chunk].transpose(0, 2, 1))  # (q, nr, N): time contiguous
        u = inputs @ part  # (q, modes, N)
        eta0 = free - part[:, :, 0] @ start.T  # (q, modes)
        for i, value in enumerate(lam):
            # η̃[k] = λ η̃[k−1] + u[k−1] from η̃[0]: b = [0, 1], a = [1, −λ], the state zi = η̃[0].
            u[:, i], _ = lfilter([0.0, 1.0], [1.0, -value], u[:, i], axis=-1, zi=eta0[:, i, None])
        y[first:first + chunk] += np.matmul(CV, u).real.transpose(0, 2, 1)
    return y


#: Modes × realisations from which :func:`_linear_response` steps all sequences at once rather than
#: calling lfilter per mode (lfilter costs ~30 ns per sample and sequence, a vectorised step ~3 µs
#: plus ~2 ns per sequence).
_STEP_WIDTH = 128
_STEP_CHUNK, _STEP_BLOCK = 256, 1024  # realisations and samples per block of the stepped modal sum


def _modal_steps(lam, inputs, CV, r, eta, y):
    """y (q, N, ny) += Re(CV η̃_k) for η̃_{k+1} = λ η̃_k + inputs r_k from η̃_0 = ``eta`` (q, modes), in time blocks."""
    q, N, _ = r.shape
    step = np.empty_like(eta)
    # inputs with the real and imaginary part of each mode side by side: a real product is the complex array
    weights = np.ascontiguousarray(np.stack([inputs.real.T, inputs.imag.T], axis=-1).reshape(inputs.shape[1], -1))
    rows = np.stack([CV.real.T, -CV.imag.T], axis=1).reshape(-1, CV.shape[0])  # Re(CV η) from [Re η, Im η]
    for t0 in range(0, N, _STEP_BLOCK):
        t1 = min(t0 + _STEP_BLOCK, N)
        L = t1 - t0
        block = np.ascontiguousarray(r[:, t0:t1].transpose(1, 0, 2)).reshape(L * q, -1)  # time first
        X = (block @ weights).view(complex).reshape(L, q, lam.size)  # the inputs (L, q, modes)
        # In place, X[j] becomes η̃[t0 + j + 1] = λ η̃[t0 + j] + u[t0 + j].
        np.multiply(eta, lam, out=step)
        X[0] += step
        for j in range(1, L):
            np.multiply(X[j - 1], lam, out=step)
            X[j] += step
        y[:, t0] += (eta @ CV.T).real
        y[:, t0 + 1:t1] += (X[:-1].reshape(-1, lam.size).view(float) @ rows).reshape(L - 1, q, -1).transpose(1, 0, 2)
        eta = X[-1].copy()


def _stepped_response(Phi, G0, G1, C, F, E, r, x0):
    """The same recursion step by step (for ill-conditioned eigenvectors of Φ)."""
    R, N, _ = r.shape
    xi = np.empty((R, N, Phi.shape[0]))
    xi[:, 0] = x0 - r[:, 0] @ E.T
    forcing = r[:, :-1] @ G0.T + r[:, 1:] @ G1.T
    for k in range(N - 1):
        xi[:, k + 1] = xi[:, k] @ Phi.T + forcing[:, k]
    return xi @ C.T + r @ F.T


def _road_rate(r, dt, hold):
    """ṙ sampled as the hold defines it (FOH: right-continuous slope; ZOH: 0)."""
    if hold == "zoh":
        return np.zeros_like(r)
    rate = np.empty_like(r)
    rate[:, :-1] = np.diff(r, axis=1) / dt
    rate[:, -1] = rate[:, -2] if r.shape[1] > 1 else 0.0
    return rate


STARTS = ("rest", "static")


def simulate(system, road, dt: float, outputs="all", *, hold: str = "foh", x0=None,
             start: str = "rest") -> TimeResponse:
    """Response of ``system`` to sampled road displacements.

    Parameters
    ----------
    system : RoadSystem
        A Vehicle, a closed loop (:class:`fullcar.loop.RoadSystem`). One whose
        ``loop_matrices().force_limit`` is set is simulated with the saturated
        control evaluated at every sample.
    road : array_like (N, r) or (R, N, r)
        Road displacement under each road input at t_k = k·dt, m; R realisations.
    dt : float
        Sample interval, s.
    outputs : str or list of str
        Output and/or state names, "states" or "all".
    hold : {"foh", "zoh"}
        How the road moves between samples (see the module doc).
    x0 : array_like (nz,), optional
        Initial state z(0) (the system's own states), SI units, added to the start.
    start : {"rest", "static"}
        z(0) = x0 ("rest", x0 default 0), or x0 plus the static equilibrium on
        the initial road heights, X r_0 with X = −A⁻¹ G_r ("static": no
        start-up jolt from a road that does not begin at 0).

    Returns
    -------
    TimeResponse
        Outputs (R, N, ny) at t_k = k·dt, with the road and, for a closed
        loop with a limit, the forces.

    Examples
    --------
    From rest, the response equals ``scipy.signal.lsim`` (``interp=True``,
    the same first-order hold) on the road-displacement realisation, whose
    state starts at ξ(0) = −E r_0:

    >>> import numpy as np
    >>> from scipy.signal import lsim
    >>> from fullcar.analysis.timesim import simulate
    >>> from fullcar.road import RoadSpectrum, wheel_realisations
    >>> from fullcar.vehicle import Vehicle
    >>> car, dt = Vehicle("quarter2"), 0.005
    >>> road = wheel_realisations(RoadSpectrum.from_class("C"), car.road_input_positions(), 200.0, 20.0 * dt, seed=1)[0]
    >>> result = simulate(car, road, dt, ["z_s_ddot", "suspension_travel"], start="rest")
    >>> plant = car.system(inputs="road", outputs=["z_s_ddot", "suspension_travel"], road_form="displacement")
    >>> E = car.module.road_displacement_realisation(car.params).E
    >>> _, y, _ = lsim((plant.A, plant.B, plant.C, plant.D), road, result.time, X0=-E @ road[0], interp=True)
    >>> print(result.values.shape, np.allclose(result.values[0], y, rtol=1e-6, atol=1e-9))
    (1, 2000, 2) True
    """
    dt = positive("dt", dt, "s")
    choice("hold", hold, HOLDS)
    choice("start", start, STARTS)
    r = np.asarray(road, dtype=float)
    if r.ndim == 2:
        r = r[None]
    if r.ndim != 3 or r.shape[1] < 2 or not np.isfinite(r).all():
        raise InputError(f"road: expected finite samples (N, r) or (R, N, r) with N >= 2, got shape {np.shape(road)}")
    names = output_list(outputs)
    rm = road_system(system, names)
    limited = _force_limit(system, names)
    nr = rm.G.shape[1] // 2
    if r.shape[2] != nr:
        raise InputError(f"road: expected {nr} road inputs (columns), got {r.shape[2]}")
    nz = rm.A.shape[0]
    x0 = np.zeros(nz) if x0 is None else finite_array("x0", x0, ndim=1)
    if x0.shape != (nz,):
        raise InputError(f"x0: expected ({nz},), got {x0.shape}")
    # The static start is that of the linear system (a loop unsaturated at rest on r_0).
    static = -np.linalg.solve(rm.A, rm.G[:, :nr]) if start == "static" else np.zeros((nz, nr))
    forces, saturated = None, 0.0
    if limited is None:
        A, G, C, D = rm.A, rm.G, rm.C, rm.D
        E = G[:, nr:]
        Phi, G0, G1 = discretise(A, A @ E + G[:, :nr], dt, hold)
        # y = C ξ + (C E + D_r) r + D_ṙ ṙ: the states themselves are never formed.
        y = _linear_response(Phi, G0, G1, C, C @ E + D[:, :nr], E - static, r, x0)
        if np.any(D[:, nr:]):
            y += _road_rate(r, dt, hold) @ D[:, nr:].T
    else:
        z, u, saturated, y = _simulate_saturated(limited, r, _road_rate(r, dt, hold), dt, hold, x0, static)
        forces = u
    units = tuple(rm.units)
    return TimeResponse(np.arange(r.shape[1]) * dt, tuple(rm.outputs), units, y, r,
                        tuple(system.road_inputs[:nr]), forces, saturated, hold)


def _force_limit(system, names):
    """The loop in parts (fullcar.loop.RoadSystem.loop_matrices) when it has a force limit, else None."""
    lm = system.loop_matrices(names)
    return lm if lm is not None and lm.force_limit is not None else None


def _simulate_saturated(lm, r, rate, dt, hold, x0, static):
    """u = clip(−K z − K_w w) at every sample, held between samples; z(0) = x0 + static r_0."""
    A, B, G, K, K_w = lm.A, lm.B, lm.G, lm.K, lm.K_w
    nr = G.shape[1] // 2
    E = G[:, nr:]
    limit = np.broadcast_to(np.asarray(lm.force_limit, dtype=float), (B.shape[1],))
    n, m = A.shape[0], B.shape[1]
    Phi, G0, G1 = discretise(A, A @ E + G[:, :nr], dt, hold)
    _, Bu, _ = discretise(A, B, dt, "zoh")
    R, N, _ = r.shape
    w = np.concatenate([r, rate], axis=2)
    road_forcing = r[:, :-1] @ G0.T + r[:, 1:] @ G1.T
    xi = np.empty((R, N, n))
    u = np.empty((R, N, m))
    xi[:, 0] = x0 + r[:, 0] @ (static - E).T
    hits = 0
    for k in range(N):
        z = xi[:, k] + r[:, k] @ E.T
        raw = -(z @ K.T) - w[:, k] @ K_w.T
        u[:, k] = np.clip(raw, -limit, limit)
        hits += int(np.count_nonzero(np.abs(raw) >= limit))
        if k + 1 < N:
            xi[:, k + 1] = xi[:, k] @ Phi.T + u[:, k] @ Bu.T + road_forcing[:, k]
    z = xi + r @ E.T
    y = z @ lm.C.T + u @ lm.D_u.T + w @ lm.D_w.T
    return z, u, hits / u.size, y


def simulate_road(system, spectrum: RoadSpectrum, speed: float, duration: float, outputs="all", *,
                  fs: float = 1000.0, realisations: int = 1, coherence: str = "isotropic",
                  seed: int | None = None, hold: str = "foh", start: str = "static") -> TimeResponse:
    """Random-road time responses of ``system``: R realisations of ``duration`` s sampled at ``fs`` Hz.

    Roads from :func:`fullcar.road.wheel_realisations` under
    ``system.road_input_positions()`` (profile length v·duration, spacing
    v/fs); simulation by :func:`simulate`, by default from the static
    equilibrium on the first road heights.

    Parameters
    ----------
    system, spectrum, speed
        As in :func:`fullcar.analysis.road_response`.
    duration : float
        Record length, s.
    outputs : str or list of str, optional
        Output and/or state names, "states" or "all".
    fs : float, optional
        Sampling rate, Hz.
    realisations : int, optional
        Number R of independent roads.
    coherence : {"isotropic", "none", "identical"}, optional
        Coherency between tracks.
    seed : int, optional
        Seed of the road phases.
    hold : {"foh", "zoh"}, optional
        How the road moves between samples.
    start : {"static", "rest"}, optional
        Start from the static equilibrium on the first road heights, or from rest.

    Returns
    -------
    TimeResponse
        Outputs (R, N, ny), N = round(duration·fs).

    Examples
    --------
    Four 30 s rides: the body's RMS acceleration is the spectral RMS of
    :func:`fullcar.analysis.road_response`, 0.817 m/s², within the scatter of
    finite records:

    >>> from fullcar.analysis.timesim import simulate_road
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> result = simulate_road(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, 30.0, ["z_s_ddot"],
    ...                        fs=200.0, realisations=4, seed=1)
    >>> print(result.values.shape, round(result.rms(skip=2.0)["z_s_ddot"], 2), "m/s^2")
    (4, 6000, 1) 0.82 m/s^2
    """
    road_system_argument("system", system)
    check_spectrum(spectrum)
    v = check_speed("speed", speed)
    duration, fs = positive("duration", duration, "s"), positive("fs", fs, "Hz")
    time_samples("duration", duration, fs, integer("realisations", realisations, 1))
    dt = 1.0 / fs
    n2 = spectrum.band[1]
    if v * dt >= 1.0 / (2.0 * n2):
        raise InputError(f"fs: the road band reaches {n2} cycles/m, so at {v:g} m/s fs must be > 2·n2·v = "
                         f"{2 * n2 * v:.4g} Hz, got {fs:g}")
    road = wheel_realisations(spectrum, system.road_input_positions(), v * duration, v * dt, realisations,
                              coherence, seed=seed)
    return simulate(system, road, dt, outputs, hold=hold, start=start)
