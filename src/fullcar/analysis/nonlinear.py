"""Time simulation with the car's limits: bump and rebound stops, tyre lift-off, damper curves, actuator limits.

The linear model (a Vehicle or a closed loop, ż = A z + G w, w = [r, ṙ]) is
kept as it is, and every limit of :mod:`fullcar.limits` adds a force through
the column its element already has in the model (a push-apart force on
element e enters q̈ as M⁻¹ W_eᵀ, an actuator command through B): the
correction between the limited force and the linear one. Each correction is
piecewise affine in a few linear functions ("channels") of the state and the
road: the tyre's load N₀ + n (lift-off: the correction is −N below 0), the
travel (the stops' curves), the extension rate (the damper curve, or a
semi-active damper's force, the median of the law's demand and −c_min v,
−c_max v), and a command (saturation; with an actuator lag, its rate limit).
So between two switches the car is linear, and each step is exact: the state
[z, e], e the road's exosystem ([r, s, 1] for a sampled road held first-order
with slope s, [1, cos Ωt, sin Ωt] for a haversine event), moves by one matrix
exponential of [[A_m, B_m], [0, S]] for the mode m (the pieces every element
is on), built once per mode and step length. For the mode with every limit
inactive on a sampled road this is the first-order-hold discretisation of
:func:`fullcar.analysis.timesim.discretise`, exactly.

Stretches in one mode are advanced as one block, and a step that leaves the
pieces it started on is split where it switches, the instant located to
1e-15 s (:mod:`fullcar.analysis._limit_march`; the pieces and modes are
:mod:`fullcar.analysis._limit_modes`). A boundary crossed and re-crossed
inside one step without showing at the end or at a scan point is not seen
(the vector field is continuous, so the error is the size of that
excursion). An ideal step (events) moves z by E·h, the tyre damper's
impulse, as in the linear model, except that a lifted tyre, or a tyre that
only pushes meeting a step down, gets no impulse.

Results report the accelerations of every coordinate (``<coordinate>_ddot``),
each corner's travel (``<suspension>_travel``) and tyre load, its damper,
stop and actuator forces (pushing the ends apart, N), and the power:
actuator power u·Δ̇ (W, positive supplied to the car) and damper power
−f_d·Δ̇ (W, dissipated, never negative for a passive or semi-active damper).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fullcar.errors import InputError
from fullcar.limits import Limits
from fullcar.road.events import RoadEvent
from fullcar.road.iso8608 import RoadSpectrum, check_spectrum
from fullcar.road.synthesis import wheel_realisations
from fullcar.validation import choice, finite_array, positive

from ._limit_march import event_road, march, sampled_road
from ._limit_modes import Plan
from .results import Result

__all__ = ["DamperLaw", "NonlinearResponse", "simulate_limits", "simulate_road_limits"]


class DamperLaw(NamedTuple):
    """A semi-active damper law: the force each corner's damper is asked for, p* = gain x + gain_w w (N).

    Made by :func:`fullcar.design.semi_active_law`; p* pushes the suspension's
    ends apart (the actuator's sign), x the plant's states, w = [r, ṙ]. The
    damper gives the demand clipped to what it can: between −c_min v and
    −c_max v at extension rate v (``damping_range`` of the limits).

    Attributes
    ----------
    gain : ndarray, shape (corners, nx)
        N per state unit.
    gain_w : ndarray, shape (corners, 2r)
        N per road unit.
    label : str
        For tables ("skyhook", "clipped-optimal", ...).


    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis.nonlinear import DamperLaw
    >>> law = DamperLaw(np.zeros((1, 4)), np.zeros((1, 2)), "none")
    >>> law.gain.shape, law.label
    ((1, 4), 'none')
    """

    gain: np.ndarray
    gain_w: np.ndarray
    label: str


@dataclass
class NonlinearResponse(Result):
    """Time histories of a simulation with limits, R realisations.

    Attributes
    ----------
    time : ndarray (N,)
        s.
    outputs : tuple of str
        ``<coordinate>_ddot`` for every coordinate, then ``<suspension>_travel`` and ``<tyre>_load``
        (dynamic, as the linear model's output: total load − static) per corner.
    units : tuple of str
        Their SI units.
    values : ndarray (R, N, ny)
        The outputs.
    states : ndarray (R, N, nz)
        The system's states.
    travel : ndarray (R, N, corners)
        Suspension extension from static, m.
    travel_rate : ndarray (R, N, corners)
        Its rate, m/s.
    tyre_load : ndarray (R, N, corners)
        Total tyre load, N (static plus dynamic; 0 while lifted off).
    static_load : ndarray (corners,)
        Static tyre loads, N.
    damper_force : ndarray (R, N, corners)
        Damper force pushing each suspension's ends apart, N.
    stop_force : ndarray (R, N, corners)
        The stops' force, the same sign, N.
    actuator_force : ndarray (R, N, corners)
        The actuator's applied force, the same sign, N.
    road : ndarray (R, N, r)
        Road displacement under each road input, m.
    switches : int
        Steps split at a switching instant.
    speed : float or None
        m/s, for energy per distance.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis.nonlinear import simulate_limits
    >>> from fullcar.limits import default_limits

    A 5 cm deep, 0.5 m long pothole at 10 m/s: the wheel drops into it and
    leaves the road for 55 ms:

    >>> from fullcar.road import pothole
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> event = pothole(0.05, 0.5, car.road_input_positions(), speed=10.0)
    >>> response = simulate_limits(car, event, np.linspace(0.0, 1.0, 1001), default_limits(car))
    >>> print(response.values.shape, f"min tyre load {response.tyre_load.min():.0f} N",
    ...       f"off the ground {response.time_off_ground().max() * 1e3:.0f} ms")
    (1, 1001, 4) min tyre load 0 N off the ground 55 ms
    """

    time: np.ndarray
    outputs: tuple
    units: tuple
    values: np.ndarray
    states: np.ndarray
    travel: np.ndarray
    travel_rate: np.ndarray
    tyre_load: np.ndarray
    static_load: np.ndarray
    damper_force: np.ndarray
    stop_force: np.ndarray
    actuator_force: np.ndarray
    road: np.ndarray
    switches: int
    speed: float | None = None

    axis = "time [s]"

    def _samples(self):
        return self.time

    def _data(self) -> np.ndarray:
        return self.values

    def _columns(self, realisation: int = 0) -> dict:
        return {f"{n} [{u}]": self.values[realisation, :, k] for k, (n, u) in enumerate(zip(self.outputs, self.units))}

    def to_pandas(self, realisation: int = 0):
        """One realisation's outputs as a DataFrame indexed by time (s); needs pandas."""
        return self._frame(self._columns(realisation))

    def actuator_power(self) -> np.ndarray:
        """Actuator power u·Δ̇ per sample and corner, W (positive: supplied to the car); (R, N, corners)."""
        return self.actuator_force * self.travel_rate

    def damper_power(self) -> np.ndarray:
        """Power dissipated by each damper, −f_d·Δ̇, W; (R, N, corners)."""
        return -self.damper_force * self.travel_rate

    def time_off_ground(self) -> np.ndarray:
        """Time each tyre spends with no load, s, per realisation and corner; (R, corners)."""
        dt = np.diff(self.time, append=self.time[-1])
        return np.einsum("rnc,n->rc", (self.tyre_load <= 0).astype(float), dt)

    def summary(self, skip: float = 0.0) -> dict:
        """Peaks and power after ``skip`` s, over every realisation (SI units; keys name them).

        Returns
        -------
        dict
            ``travel_peak_m`` (largest |travel|), ``min_tyre_load_N``, ``time_off_ground_s`` (largest corner,
            mean over realisations), ``stop_force_peak_N``, per corner ``actuator_mean_power_W`` (mean of
            the supplied part, max(P, 0)), ``actuator_peak_power_W`` (max |P|), ``damper_mean_power_W``
            and, with a speed, ``actuator_energy_per_km_J`` (supplied energy per km, all corners).
        """
        keep = self.time >= self.time[0] + skip
        p = self.actuator_power()[:, keep]
        out = {"travel_peak_m": float(np.abs(self.travel[:, keep]).max()),
               "min_tyre_load_N": float(self.tyre_load[:, keep].min()),
               "time_off_ground_s": float(self._off(keep).max(axis=1).mean()),
               "stop_force_peak_N": float(np.abs(self.stop_force[:, keep]).max()),
               "actuator_mean_power_W": np.maximum(p, 0).mean(axis=(0, 1)).tolist(),
               "actuator_peak_power_W": np.abs(p).max(axis=(0, 1)).tolist(),
               "damper_mean_power_W": self.damper_power()[:, keep].mean(axis=(0, 1)).tolist()}
        if self.speed:
            seconds = float(self.time[keep][-1] - self.time[keep][0]) or 1.0
            supplied = float(np.maximum(p, 0).sum(axis=2).mean()) * seconds
            out["actuator_energy_per_km_J"] = supplied / (self.speed * seconds / 1000.0)
        return out

    def _off(self, keep):
        dt = np.diff(self.time, append=self.time[-1])[keep]
        return np.einsum("rnc,n->rc", (self.tyre_load[:, keep] <= 0).astype(float), dt)


# -- public -----------------------------------------------------------------------------------------------

def simulate_limits(system, road, t, limits: Limits, *, semi_active: DamperLaw | None = None, hold: str = "foh",
                    start: str = "rest", speed: float | None = None) -> NonlinearResponse:
    """Response of ``system`` with ``limits`` to a road event or to sampled road displacements.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        The car, passive or under any controller (its actuators limited by ``limits``
        and by the loop's own force limit, whichever is lower).
    road : RoadEvent or array_like (N, r) or (R, N, r)
        An event (exact, from rest at t = 0), or road displacements (m) under each road input at
        t_k = k·dt, R realisations (a measured profile, a random road).
    t : array_like or float
        For an event: increasing sample times, s, from 0. For samples: the interval dt, s.
    limits : Limits
        From :func:`fullcar.limits.default_limits`, :func:`~fullcar.limits.load_limits` or
        :func:`~fullcar.limits.no_limits`.
    semi_active : DamperLaw, optional
        Semi-active dampers at every corner (a passive car only), in place of the damper curves.
    hold : {"foh", "zoh"}, optional
        How sampled roads move between samples.
    start : {"rest", "static"}, optional
        Sampled roads: from rest, or from the linear static equilibrium on the first road heights.
    speed : float, optional
        m/s: recorded for energy per kilometre.

    Returns
    -------
    NonlinearResponse
        Outputs, corner signals and power at the sample times.

    Examples
    --------
    With no limits the simulation is the linear model's exact response
    (:func:`fullcar.analysis.timesim.simulate`):

    >>> import numpy as np
    >>> from fullcar.analysis.nonlinear import simulate_limits
    >>> from fullcar.analysis.timesim import simulate
    >>> from fullcar.limits import no_limits
    >>> from fullcar.road import RoadSpectrum, wheel_realisations
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> road = wheel_realisations(RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0, 0.1, seed=1)[0]
    >>> linear = simulate(car, road, 0.005, ["z_s_ddot", "suspension_travel", "tyre_load"])
    >>> limited = simulate_limits(car, road, 0.005, no_limits(car))
    >>> print(np.abs(limited.values[..., [0, 2, 3]] - linear.values).max() / np.abs(linear.values).max() < 1e-9)
    True
    """
    plan = Plan(system, limits, semi_active)
    if isinstance(road, RoadEvent):
        times = finite_array("t", t, ndim=1)
        if times.size == 0 or times[0] < 0 or np.any(np.diff(times) <= 0):
            raise InputError("t: must be a non-empty, strictly increasing array of times >= 0 s")
        if road.arrival.size != plan.nr:
            raise InputError(f"road: the event is built for {road.arrival.size} road inputs, the model has {plan.nr}")
        intervals, grid = event_road(road, times, plan.nr)
        z, switches = march(plan, intervals, np.zeros((1, plan.nz)))
        at = np.searchsorted(grid, times)
        states = z[at].transpose(1, 0, 2)
        r = road.displacement(times)[None]
        w = np.concatenate([r, road.rate(times)[None]], axis=2)
        return _response(plan, times, states, w, switches, speed)
    dt = positive("t", t, "s")
    choice("hold", hold, ("foh", "zoh"))
    choice("start", start, ("rest", "static"))
    r = np.asarray(road, dtype=float)
    if r.ndim == 2:
        r = r[None]
    if r.ndim != 3 or r.shape[1] < 2 or r.shape[2] != plan.nr or not np.isfinite(r).all():
        raise InputError(f"road: expected finite samples (N, {plan.nr}) or (R, N, {plan.nr}) with N >= 2, got shape "
                         f"{np.shape(road)}")
    z0 = np.zeros((r.shape[0], plan.nz))
    if start == "static":
        z0 = r[:, 0] @ (-np.linalg.solve(plan.A, plan.G[:, :plan.nr])).T
    z, switches = march(plan, sampled_road(r, dt, hold, plan.nr), z0)
    states = z.transpose(1, 0, 2)
    rate = np.zeros_like(r)
    if hold == "foh":
        rate[:, :-1] = np.diff(r, axis=1) / dt
        rate[:, -1] = rate[:, -2]
    w = np.concatenate([r, rate], axis=2)
    return _response(plan, np.arange(r.shape[1]) * dt, states, w, switches, speed)


def _response(plan: Plan, time, states, w, switches, speed) -> NonlinearResponse:
    R, N = states.shape[:2]
    Y = np.concatenate([states, w, np.ones((R, N, 1))], axis=2)
    forces, pieces = plan.forces(Y)
    nq = plan.nq
    flat = Y.reshape(-1, plan.nY)  # 2-D products: one BLAS call each
    accel = (flat @ plan.base[nq:2 * nq].T).reshape(R, N, nq)  # q̈ rows of ż only
    if plan.elements:
        accel += (np.stack(forces, axis=2).reshape(-1, len(forces)) @ plan.element_columns[nq:2 * nq].T
                  ).reshape(R, N, nq)
    nc = len(plan.corners)
    rows = np.array(plan.travel_rows + plan.rate_rows + plan.load_rows).T
    travel, rate, dynamic = np.split((flat @ rows).reshape(R, N, 3 * nc), 3, axis=2)
    dynamic = dynamic.copy()
    stop = np.zeros((R, N, nc))
    damper = -rate * plan.linear_damping[plan.suspensions][None, None, :]
    actuator = np.zeros((R, N, nc))
    for element, f in zip(plan.elements, forces):
        if element.kind == "tyre":
            dynamic[:, :, element.corner] += f
        elif element.kind == "stop":
            stop[:, :, element.corner] += f
        elif element.kind in ("damper", "semi-active damper"):
            damper[:, :, element.corner] += f
    for j, (how, index, command) in plan.actuators.items():
        actuator[:, :, j] = states[:, :, index] if how == "state" else Y @ command
    for element, f in zip(plan.elements, forces):
        if element.kind == "saturation":
            actuator[:, :, element.corner] += f
    total = dynamic + np.array(plan.static_load)[None, None, :]
    for e, element in enumerate(plan.elements):
        if element.kind == "tyre":  # lifted off (piece 0): no load, not the round-off of N₀ + n − (N₀ + n)
            j = element.corner
            total[:, :, j] = np.where(pieces[:, :, e] == 0, 0.0, np.maximum(total[:, :, j], 0.0))
    names = plan.accel_names + [f"{plan.vehicle.module.ELEMENTS[e]}_travel" for e in plan.suspensions] + \
        [f"{plan.vehicle.module.ELEMENTS[e]}_load" for e in plan.tyres]
    units = plan.units + ["m"] * nc + ["N"] * nc
    values = np.concatenate([accel, travel, dynamic], axis=2)
    return NonlinearResponse(time, tuple(names), tuple(units), values, states, travel, rate, total,
                             np.array(plan.static_load), damper, stop, actuator, w[:, :, :plan.nr], switches, speed)


def simulate_road_limits(system, spectrum: RoadSpectrum, speed: float, duration: float, limits: Limits, *,
                         fs: float = 1000.0, realisations: int = 1, coherence: str = "isotropic",
                         seed: int | None = None, semi_active: DamperLaw | None = None,
                         hold: str = "foh") -> NonlinearResponse:
    """Random-road responses with limits: R realisations of ``duration`` s at ``fs`` Hz, batched.

    The roads are those of :func:`fullcar.analysis.timesim.simulate_road` for the same seed
    (:func:`fullcar.road.wheel_realisations`), and the start is the static equilibrium on the first heights.

    Parameters
    ----------
    system, spectrum, speed, duration, fs, realisations, coherence, seed, hold
        As in :func:`fullcar.analysis.timesim.simulate_road`.
    limits : Limits
        The car's limits.
    semi_active : DamperLaw, optional
        Semi-active dampers (a passive car only).

    Returns
    -------
    NonlinearResponse
        Outputs (R, N, ny), N = round(duration·fs).

    Examples
    --------
    >>> from fullcar.analysis.nonlinear import simulate_road_limits
    >>> from fullcar.limits import default_limits
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> result = simulate_road_limits(car, RoadSpectrum.from_class("C"), 20.0, 2.0, default_limits(car),
    ...                               fs=200.0, realisations=3, seed=1)
    >>> print(result.values.shape, result.tyre_load.min() > 0)
    (3, 400, 4) True
    """
    check_spectrum(spectrum)
    v = positive("speed", speed, "m/s")
    duration, fs = positive("duration", duration, "s"), positive("fs", fs, "Hz")
    road = wheel_realisations(spectrum, system.road_input_positions(), v * duration, v / fs, realisations,
                              coherence, seed=seed)
    return simulate_limits(system, road, 1.0 / fs, limits, semi_active=semi_active, hold=hold, start="static",
                           speed=v)
