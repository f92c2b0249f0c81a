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

A step whose end leaves the pieces it started on is split at the switching
instant: the state inside the step is a Taylor series of the mode's
exponential about its start (its terms built until they fall below 1e-17 of
the first, the interval halved when more than 40 would be needed), each
channel's boundary a polynomial in time, located by a sign scan of that
polynomial on 16 points then Brent's method to 1e-15 s; the new mode
starts from there. A boundary crossed and re-crossed inside one step without
showing at the end or at a scan point is not seen (the vector field is
continuous, so the error is the size of that excursion); neither is a
trajectory that runs along a boundary, where each piece sends it back to
the other: after 24 splits in one step the rest of it is finished in the
piece it is on. An ideal step
(events) moves z by E·h, the tyre damper's impulse, as in the linear model,
except that a lifted tyre, or a tyre that only pushes meeting a step down,
gets no impulse.

Results report the accelerations of every coordinate (``<coordinate>_ddot``),
each corner's travel (``<suspension>_travel``) and tyre load, its damper,
stop and actuator forces (pushing the ends apart, N), and the power:
actuator power u·Δ̇ (W, positive supplied to the car) and damper power
−f_d·Δ̇ (W, dissipated, never negative for a passive or semi-active damper).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import linalg, optimize

from fullcar.errors import InputError, NumericalError
from fullcar.limits import Limits, static_element_forces
from fullcar.road.events import RoadEvent
from fullcar.road.iso8608 import RoadSpectrum, check_spectrum
from fullcar.road.synthesis import wheel_realisations
from fullcar.validation import choice, finite_array, positive

from .results import Result

__all__ = ["DamperLaw", "NonlinearResponse", "simulate_limits", "simulate_road_limits"]

_TERMS, _SCAN, _MAX_SWITCHES, _GRAZING = 40, 16, 200, 24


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
    leaves the road for 47 ms:

    >>> from fullcar.road import pothole
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> event = pothole(0.05, 0.5, car.road_input_positions(), speed=10.0)
    >>> response = simulate_limits(car, event, np.linspace(0.0, 1.0, 1001), default_limits(car))
    >>> print(response.values.shape, f"min tyre load {response.tyre_load.min():.0f} N",
    ...       f"off the ground {response.time_off_ground().max() * 1e3:.0f} ms")
    (1, 1001, 4) min tyre load 0 N off the ground 47 ms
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


# -- elements: piecewise-affine forces of a few channels ----------------------------------------------------

class _Element:
    """A force f = coef[p] · [σ, 1] entering ż through ``column``, σ = rows · Y, on piece p = piece(σ).

    ``bounds[p]`` (nb, k+1): inside piece p every bounds[p] · [σ, 1] ≥ 0.
    """

    def __init__(self, kind, corner, rows, column, coef, bounds, piece, scale):
        self.kind, self.corner = kind, corner
        self.rows, self.column = np.asarray(rows, float), np.asarray(column, float)
        self.coef, self.bounds = np.asarray(coef, float), np.asarray(bounds, float)
        self.piece, self.tol = piece, 1e-10 * scale

    @property
    def pieces(self) -> int:
        return self.coef.shape[0]


def _curve_element(kind, corner, row, column, knots, slopes, intercepts, scale):
    """f = slope_p σ + intercept_p on the interval p of ``knots`` (one channel)."""
    knots = np.asarray(knots, float)
    m = knots.size
    coef = np.column_stack([slopes, intercepts])
    bounds = np.zeros((m + 1, 2, 2))
    for p in range(m + 1):
        bounds[p, 0] = (1.0, -knots[p - 1]) if p > 0 else (0.0, 1.0)
        bounds[p, 1] = (-1.0, knots[p]) if p < m else (0.0, 1.0)
    element = _Element(kind, corner, np.atleast_2d(row), column, coef, bounds,
                       lambda s, k=knots: np.searchsorted(k, s[:, 0], side="right"), scale)
    element.knots = knots
    return element


def _points_element(kind, corner, row, column, points, scale):
    """The piecewise-linear curve through ``points`` (x, f), continued with its end slopes."""
    x, f = np.asarray(points, float).T
    slopes = np.diff(f) / np.diff(x)
    return _curve_element(kind, corner, row, column, x[1:-1], slopes, f[:-1] - slopes * x[:-1], scale)


_ORDERS = list(itertools.permutations(range(3)))


def _median_element(corner, rows, column, c_min, c_max, c_linear, scale):
    """Semi-active: f = median(p*, −c_min v, −c_max v) + c_linear v, channels σ = [p*, v]."""
    g = np.array([[1.0, 0.0, 0.0], [0.0, -c_min, 0.0], [0.0, -c_max, 0.0]])  # over [p*, v, 1]
    coef = np.array([g[order[1]] + [0.0, c_linear, 0.0] for order in _ORDERS])
    bounds = np.array([[g[o[1]] - g[o[0]], g[o[2]] - g[o[1]]] for o in _ORDERS])
    code = {order: i for i, order in enumerate(_ORDERS)}

    def piece(s):
        values = s @ g[:, :2].T
        orders = np.argsort(values, axis=1, kind="stable")
        return np.array([code[tuple(o)] for o in orders])

    return _Element("semi-active damper", corner, rows, column, coef, bounds, piece, scale)


def _actuator_element(corner, rows, column, limit, rate, tau, scale):
    """A lagged actuator ḟ = clip((clip(c, ±L) − f)/τ, ±ρ); correction on ḟ over the linear (c − f)/τ; σ = [c, f]."""
    coef, bounds = [], []
    big = 1e300
    for s in range(3):
        sat = [(0.0, -limit), (1.0, 0.0), (0.0, limit)][s]  # clip(c) = a c + b on piece s
        q = np.array([sat[0] / tau, -1.0 / tau, sat[1] / tau])  # over [c, f, 1]
        sb = [np.array([-1.0, 0.0, -limit]), np.array([1.0, 0.0, limit]), np.array([-1.0, 0.0, limit]),
              np.array([1.0, 0.0, -limit])]
        sat_bounds = [sb[0], np.array([0.0, 0.0, 1.0])] if s == 0 else (
            [sb[1], sb[2]] if s == 1 else [sb[3], np.array([0.0, 0.0, 1.0])])
        for r in range(3):
            value = [np.array([0.0, 0.0, -rate]), q, np.array([0.0, 0.0, rate])][r]
            coef.append(value - np.array([1.0 / tau, -1.0 / tau, 0.0]))
            rb = ([-q + [0, 0, -rate], [0.0, 0.0, 1.0]] if r == 0 else
                  [q + [0, 0, rate], -q + [0, 0, rate]] if r == 1 else [q - [0, 0, rate], [0.0, 0.0, 1.0]])
            bounds.append(sat_bounds + [np.asarray(b, float) for b in rb])
    limit_, rate_ = min(limit, big), min(rate, big)

    def piece(s):
        c, f = s[:, 0], s[:, 1]
        sp = np.where(c < -limit_, 0, np.where(c > limit_, 2, 1))
        q = (np.clip(c, -limit_, limit_) - f) / tau
        rp = np.where(q < -rate_, 0, np.where(q > rate_, 2, 1))
        return 3 * sp + rp

    return _Element("actuator", corner, rows, column, coef, bounds, piece, scale)


# -- the plan: base matrices, channels, elements ----------------------------------------------------------

class _Plan:
    """Everything a march needs: ż = M_m Y, Y = [z, w, 1], for the system and its limits."""

    def __init__(self, system, limits: Limits, semi_active: DamperLaw | None):
        vehicle = system.plant
        if vehicle is None or not getattr(vehicle.module, "CORNERS", ()):
            raise InputError("system: limits need a model with corners (CORNERS metadata)")
        module = vehicle.module
        corners = module.CORNERS
        if not isinstance(limits, Limits) or len(limits.corners) != len(corners):
            raise InputError(f"limits: expected fullcar.limits.Limits for {len(corners)} corner(s) of "
                             f"{module.MODEL}, got {limits!r}"[:300])
        rm = system.road_matrices("states")
        self.A, self.G = rm.A, rm.G
        nz, nw = self.A.shape[0], self.G.shape[1]
        self.nz, self.nw, self.nr = nz, nw, nw // 2
        self.nY = nz + nw + 1
        nq = len(module.COORDINATES)
        nx = 2 * nq
        self.nq = nq
        M, _, _, _, _, _ = vehicle.second_order()
        W, E, k, c = module.element_kinematics(vehicle.params)
        static = static_element_forces(vehicle)
        elements = list(module.ELEMENTS)
        inputs = list(vehicle.inputs)
        Minv = np.linalg.inv(M)

        def row(x_part=None, w_part=None, const=0.0):
            out = np.zeros(self.nY)
            if x_part is not None:
                out[:nx] = x_part
            if w_part is not None:
                out[nz:nz + nw] = w_part
            out[-1] = const
            return out

        def column(e):
            out = np.zeros(nz)
            out[nq:nx] = Minv @ W[e]
            return out

        zero_q = np.zeros(nq)
        zero_r = np.zeros(self.nr)
        self.travel_rows, self.rate_rows, self.load_rows, self.columns = [], [], [], []
        self.static_load = []
        self.tyres, self.suspensions = [], []
        self.elements: list[_Element] = []
        parts = system.loop_matrices(())
        feedback = parts is not None
        if semi_active is not None and feedback:
            raise InputError("semi_active: a semi-active law acts on a passive car (a Vehicle), not on a closed loop")
        self.lag = {}
        for j, (corner, lim) in enumerate(zip(corners, limits.corners)):
            et, es = elements.index(corner["tyre"]), elements.index(corner["suspension"])
            self.tyres.append(et)
            self.suspensions.append(es)
            travel = row(np.concatenate([W[es], zero_q]), np.concatenate([E[es], zero_r]))
            rate = row(np.concatenate([zero_q, W[es]]), np.concatenate([zero_r, E[es]]))
            n0 = float(static[et])
            load = -k[et] * row(np.concatenate([W[et], zero_q]), np.concatenate([E[et], zero_r])) \
                - c[et] * row(np.concatenate([zero_q, W[et]]), np.concatenate([zero_r, E[et]]))
            self.travel_rows.append(travel)
            self.rate_rows.append(rate)
            self.load_rows.append(load)
            self.static_load.append(n0)
            self.columns.append(column(es))
            if lim.tyre_lift_off:
                self.elements.append(_curve_element("tyre", j, load + row(const=n0), column(et), [0.0],
                                                    [-1.0, 0.0], [0.0, 0.0], max(n0, 1.0)))
            stop = _stop_points(lim)
            if stop is not None:
                self.elements.append(_points_element("stop", j, travel, column(es), stop, 1.0))
            if semi_active is not None:
                if lim.damping_range is None:
                    raise InputError(f"limits: corner {corner['suspension']} has no damping_range; a semi-active "
                                     "damper needs [minimum, maximum] N s/m")
                demand = np.zeros(self.nY)
                demand[:nx] = semi_active.gain[j]
                demand[nz:nz + nw] = semi_active.gain_w[j]
                self.elements.append(_median_element(j, np.vstack([demand, rate]), column(es),
                                                     lim.damping_range[0], lim.damping_range[1], c[es], 1000.0))
            elif lim.damper is not None:
                points = [(v, c[es] * v - f) for v, f in lim.damper]
                self.elements.append(_points_element("damper", j, rate, column(es), points, 1000.0))
            self.linear_damping = c
        self.actuators = {}
        if feedback:
            self._actuators(parts, corners, limits, inputs, nx)
        self.limits = limits
        self.corners = corners
        self.E_rate = self.G[:, self.nr:]  # z jumps by E Δr at an ideal step
        self.lift_off = [lim.tyre_lift_off for lim in limits.corners]
        self.road_of_corner = [list(module.ROAD_INPUTS[: self.nr]).index(cn["road"]) for cn in corners]
        self.base = np.zeros((nz, self.nY))
        self.base[:, :nz], self.base[:, nz:nz + nw] = self.A, self.G
        self.channels = np.vstack([e.rows for e in self.elements]) if self.elements else np.zeros((0, self.nY))
        self.slices, start = [], 0
        for e in self.elements:
            self.slices.append(slice(start, start + e.rows.shape[0]))
            start += e.rows.shape[0]
        self.strides = np.cumprod([1] + [e.pieces for e in self.elements])[:-1].astype(np.int64)
        # One-channel curves, the most of the elements, are checked all at once at every step.
        self.curves = [i for i, e in enumerate(self.elements) if hasattr(e, "knots")]
        self.others = [i for i, e in enumerate(self.elements) if not hasattr(e, "knots")]
        width = max([self.elements[i].knots.size for i in self.curves], default=0)
        self.curve_rows = np.array([self.elements[i].rows[0] for i in self.curves]).reshape(-1, self.nY)
        self.knots = np.full((len(self.curves), max(width, 1)), np.inf)
        self.low = np.full((len(self.curves), width + 1), -np.inf)
        self.high = np.full((len(self.curves), width + 1), np.inf)
        for row, i in enumerate(self.curves):
            knots = self.elements[i].knots
            self.knots[row, :knots.size] = knots
            self.low[row, 1:knots.size + 1] = knots
            self.high[row, :knots.size] = knots
        self.curve_tol = np.array([self.elements[i].tol for i in self.curves])
        self._modes: dict = {}
        self.accel_names = [f"{q}_ddot" for q in module.COORDINATES]
        self.units = [vehicle.unit(n) for n in self.accel_names]
        self.vehicle = vehicle

    def _actuators(self, parts, corners, limits, inputs, nx):
        """Saturation (and with a lag, the rate limit) of each command, from the limits or the loop's force limit."""
        K, K_w, B = parts.K, parts.K_w, parts.B
        loop_limit = (np.full(B.shape[1], math.inf) if parts.force_limit is None
                      else np.broadcast_to(np.asarray(parts.force_limit, float), (B.shape[1],)))
        for j, (corner, lim) in enumerate(zip(corners, limits.corners)):
            u = inputs.index(corner["actuator"]) if corner.get("actuator") in inputs else None
            if u is None:
                continue
            limit = min(lim.force_limit, float(loop_limit[u]))
            command = np.zeros(self.nY)
            command[:self.nz], command[self.nz:self.nz + self.nw] = -K[u], -K_w[u]
            lagged = not np.any(B[:nx, u])
            if lagged:
                f = int(np.flatnonzero(B[:, u])[0])
                tau = 1.0 / B[f, u]
                self.lag[j] = (f, tau)
                force = np.zeros(self.nY)
                force[f] = 1.0
                if math.isfinite(limit) or math.isfinite(lim.rate_limit):
                    col = np.zeros(self.nz)
                    col[f] = 1.0
                    self.elements.append(_actuator_element(j, np.vstack([command, force]), col, limit,
                                                           lim.rate_limit, tau, max(limit if math.isfinite(limit)
                                                                                    else 1e3, 1.0)))
                self.actuators[j] = ("state", f, command)
            else:
                if math.isfinite(limit):
                    self.elements.append(_curve_element("saturation", j, command, B[:, u], [-limit, limit],
                                                        [-1.0, 0.0, -1.0], [-limit, 0.0, limit], limit))
                self.actuators[j] = ("command", u, command)

    def mode(self, pieces: np.ndarray) -> int:
        return int(pieces @ self.strides) if pieces.size else 0

    def matrix(self, code: int) -> np.ndarray:
        """M_m (nz, nY) of the mode with ``code``."""
        if code not in self._modes:
            M = self.base.copy()
            for e, element in enumerate(self.elements):
                p = (code // int(self.strides[e])) % element.pieces
                coef = element.coef[p]
                M += np.outer(element.column, coef[:-1] @ element.rows + coef[-1] * self._one())
            self._modes[code] = M
        return self._modes[code]

    def _one(self):
        one = np.zeros(self.nY)
        one[-1] = 1.0
        return one

    def pieces(self, Y: np.ndarray) -> np.ndarray:
        """(R, elements) pieces at Y (R, nY)."""
        out = np.zeros((Y.shape[0], len(self.elements)), dtype=np.int64)
        if self.curves:
            sigma = Y @ self.curve_rows.T
            out[:, self.curves] = (sigma[:, :, None] >= self.knots[None]).sum(axis=2)
        if self.others:
            sigma = Y @ self.channels.T
            for i in self.others:
                out[:, i] = self.elements[i].piece(sigma[:, self.slices[i]])
        return out

    def outside(self, Y: np.ndarray, pieces: np.ndarray) -> np.ndarray:
        """(R,) True where Y has left the pieces by more than the tolerance."""
        bad = np.zeros(Y.shape[0], dtype=bool)
        if self.curves:
            sigma = Y @ self.curve_rows.T
            p = pieces[:, self.curves]
            rows = np.arange(len(self.curves))[None, :]
            bad |= ((sigma < self.low[rows, p] - self.curve_tol) | (sigma > self.high[rows, p] + self.curve_tol)).any(axis=1)
        if not self.others:
            return bad
        sigma = Y @ self.channels.T
        for e in self.others:
            element, s = self.elements[e], self.slices[e]
            b = element.bounds[pieces[:, e]]  # (R, nb, k+1)
            values = np.einsum("rbk,rk->rb", b[:, :, :-1], sigma[:, s]) + b[:, :, -1]
            bad |= (values < -element.tol).any(axis=1)
        return bad

    def boundary_rows(self, pieces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Boundaries of one realisation's pieces as rows over Y (nb, nY), their tolerances and elements."""
        rows, tols, owners = [], [], []
        for e, element in enumerate(self.elements):
            for b in element.bounds[pieces[e]]:
                if np.any(b[:-1]):
                    rows.append(b[:-1] @ element.rows + b[-1] * self._one())
                    tols.append(element.tol)
                    owners.append(e)
        return (np.array(rows) if rows else np.zeros((0, self.nY))), np.array(tols), owners

    def forces(self, Y: np.ndarray) -> list[np.ndarray]:
        """Each element's correction force at Y (..., nY)."""
        flat = Y.reshape(-1, self.nY)
        pieces = self.pieces(flat)
        sigma = flat @ self.channels.T if self.elements else None
        out = []
        for e, (element, s) in enumerate(zip(self.elements, self.slices)):
            coef = element.coef[pieces[:, e]]
            out.append((np.einsum("rk,rk->r", coef[:, :-1], sigma[:, s]) + coef[:, -1]).reshape(Y.shape[:-1]))
        return out


def _stop_points(lim) -> list | None:
    """The stops' force (pushing apart) against travel as (travel, force) points, or None without stops."""
    points = []
    if math.isfinite(lim.bump_clearance):
        b = lim.bump_clearance
        points += [(-b - pen, force) for pen, force in reversed(lim.bump_stop)]
    else:
        points += [(-1.0, 0.0)]
    if math.isfinite(lim.rebound_clearance):
        r = lim.rebound_clearance
        points += [(r + pen, -force) for pen, force in lim.rebound_stop]
    else:
        points += [(1.0, 0.0)]
    if not (math.isfinite(lim.bump_clearance) or math.isfinite(lim.rebound_clearance)):
        return None
    if points[0][0] >= points[1][0]:  # no bump stop and a rebound clearance < 1 m
        points = [(points[1][0] - 1.0, 0.0)] + points[1:]
    return points


# -- the march ------------------------------------------------------------------------------------------

class _Road(NamedTuple):
    """Intervals of a march: length, exosystem (S, T: Y = T [z, e]) id, exo at each start (R, ne), jumps."""

    steps: np.ndarray          # (K,) s
    kinds: np.ndarray          # (K,) index into exo
    exo: list                  # [(S (ne, ne), Tw (nw+1, ne))]
    starts: np.ndarray         # (K, R, ne) exo state at each interval's start
    jumps: dict                # interval index → (R, r) Δr applied at its start


def _march(plan: _Plan, road: _Road, z0: np.ndarray):
    """z at every interval boundary (K+1, R, nz) and the number of split steps."""
    K, R = road.steps.size, z0.shape[0]
    nz = plan.nz
    z = np.empty((K + 1, R, nz))
    z[0] = z0
    cache: dict = {}
    augmented: dict = {}
    switches = 0

    def aug(code, kind):
        key = (code, kind)
        if key not in augmented:
            S, Tw = road.exo[kind]
            ne = S.shape[0]
            T = np.zeros((plan.nY, nz + ne))
            T[:nz, :nz] = np.eye(nz)
            T[nz:, nz:] = Tw
            Maug = np.zeros((nz + ne, nz + ne))
            Maug[:nz] = plan.matrix(code) @ T
            Maug[nz:, nz:] = S
            augmented[key] = (Maug, T)
        return augmented[key]

    for k in range(K):
        if k in road.jumps:  # states are reported right-continuous, as the linear event response does
            z[k] = _jump(plan, z[k], road.jumps[k], road, k)
        current = z[k].copy()
        e = road.starts[k]
        tau, kind = float(road.steps[k]), int(road.kinds[k])
        S, Tw = road.exo[kind]
        Y0 = np.concatenate([current, e @ Tw.T], axis=1)
        pieces = plan.pieces(Y0)
        codes = pieces @ plan.strides if pieces.shape[1] else np.zeros(R, dtype=np.int64)
        end = np.empty_like(current)
        for code in np.unique(codes):
            members = np.flatnonzero(codes == code)
            key = (int(code), kind, round(tau, 15))
            if key not in cache:
                Maug, _ = aug(int(code), kind)
                cache[key] = linalg.expm(Maug * tau)[:nz]
            end[members] = np.concatenate([current[members], e[members]], axis=1) @ cache[key].T
        e_end = e @ linalg.expm(S * tau).T if np.any(S) else e
        Y1 = np.concatenate([end, e_end @ Tw.T], axis=1)
        for i in np.flatnonzero(plan.outside(Y1, pieces)):
            end[i] = _split(plan, current[i], e[i], tau, kind, aug, pieces[i])
            switches += 1
        z[k + 1] = end
    return z, switches


def _jump(plan, z, dr, road, k):
    """z += E Δr at an ideal step, except for a lifted tyre and, for a tyre that only pushes, a step down."""
    z = z.copy()
    for j, lift in enumerate(plan.lift_off):
        col = plan.road_of_corner[j]
        h = dr[:, col]
        if not lift:
            z += np.outer(h, plan.E_rate[:, col])
            continue
        e = road.starts[k]
        Y = np.concatenate([z, e @ road.exo[int(road.kinds[k])][1].T], axis=1)
        loaded = Y @ plan.load_rows[j] + plan.static_load[j] > 0
        z += np.outer(np.where(loaded & (h > 0), h, 0.0), plan.E_rate[:, col])
    others = [c for c in range(plan.nr) if c not in plan.road_of_corner]
    for col in others:
        z += np.outer(dr[:, col], plan.E_rate[:, col])
    return z


def _taylor(Maug, Z, tau):
    """Krylov terms v_n τⁿ/n! of e^(M τ) Z, or None when more than _TERMS would be needed."""
    terms = [Z]
    scale = np.abs(Z).max() or 1.0
    v = Z
    for n in range(1, _TERMS + 1):
        v = (Maug @ v) * (tau / n)
        terms.append(v)
        if np.abs(v).max() <= 1e-17 * scale and n > 3:
            return np.array(terms)
    return None


def _split(plan, z, e, tau, kind, aug, pieces):
    """Advance one realisation over [0, τ], splitting at every switching instant."""
    Z = np.concatenate([z, e])
    left = tau
    for count in range(_MAX_SWITCHES):
        code = plan.mode(pieces)
        Maug, T = aug(code, kind)
        h = left
        terms = _taylor(Maug, Z, h)
        while terms is None:
            h /= 2
            terms = _taylor(Maug, Z, h)
        powers = np.arange(terms.shape[0])
        rows, tols, owners = plan.boundary_rows(pieces)
        g = (terms @ T.T) @ rows.T if rows.size else np.zeros((terms.shape[0], 0))  # (n, nb): coefficients in s=t/h
        first, forced = math.inf, None
        grid = np.linspace(0.0, 1.0, _SCAN + 1)
        # A trajectory that runs along a boundary (both pieces give the same force there, and each sends it
        # back to the other) is finished in the current piece: the force is continuous, so the error is of
        # the size of the excursion, below the boundaries' tolerance times the pieces' slopes.
        for b in range(g.shape[1] if count < _GRAZING else 0):
            values = (grid[:, None] ** powers[None]) @ g[:, b]
            if not np.any(values < -tols[b]):
                continue
            j = int(np.flatnonzero(values < 0)[0])  # the first sign change brackets the crossing
            if j == 0:  # already (within the tolerance) on the far side: the element moves on now
                first, forced = 0.0, (owners[b], grid[int(np.flatnonzero(values < -tols[b])[0])])
                break
            root = optimize.brentq(lambda s: (s ** powers) @ g[:, b], grid[j - 1], grid[j], xtol=1e-15 / h)
            first = min(first, root)
        if not math.isfinite(first):
            Z = (np.ones(powers.size) @ terms)
            left -= h
            if left <= 1e-15:
                return Z[:plan.nz]
            continue
        Z = (first ** powers) @ terms
        left -= first * h
        # The new pieces: where the trajectory goes just past the switch.
        if forced is not None:
            owner, at = forced
            pieces = pieces.copy()
            pieces[owner] = plan.pieces((T @ ((at ** powers) @ terms))[None])[0][owner]
        else:
            ahead = ((first + 1e-7) ** powers) @ terms if first + 1e-7 < 1 else Z + 1e-7 * h * (Maug @ Z)
            pieces = plan.pieces((T @ ahead)[None])[0]
        if left <= 1e-15:
            return Z[:plan.nz]
    raise NumericalError(f"limits: more than {_MAX_SWITCHES} switches within one step of {tau:g} s "
                         "(a chattering contact); take a smaller step")


# -- roads ------------------------------------------------------------------------------------------------

def _sampled(r: np.ndarray, dt: float, hold: str, nr: int) -> _Road:
    """A sampled road: exo e = [r, s, 1], r piecewise linear (FOH, slope s) or constant with jumps (ZOH)."""
    R, N, _ = r.shape
    ne = 2 * nr + 1
    S = np.zeros((ne, ne))
    if hold == "foh":
        S[:nr, nr:2 * nr] = np.eye(nr)
        slope = np.diff(r, axis=1) / dt
    else:
        slope = np.zeros((R, N - 1, nr))
    starts = np.concatenate([r[:, :-1], slope, np.ones((R, N - 1, 1))], axis=2).transpose(1, 0, 2)
    Tw = np.eye(ne)
    jumps = {k: r[:, k] - r[:, k - 1] for k in range(1, N - 1)} if hold == "zoh" else {}
    return _Road(np.full(N - 1, dt), np.zeros(N - 1, dtype=int), [(S, Tw)], starts, jumps)


def _event_road(event: RoadEvent, t: np.ndarray, nr: int):
    """An event: exo e = [1, cos Ωt, sin Ωt] on a grid of ``t`` and the event's breakpoints."""
    from .events import _breakpoints, _coefficients, _frequency

    omega = _frequency(event)
    S3 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -omega], [0.0, omega, 0.0]])
    breaks = _breakpoints(event)
    grid = np.unique(np.concatenate([[0.0], t, breaks[breaks < t[-1]]]))
    steps = np.diff(grid)
    piece_of = np.searchsorted(breaks, grid[:-1], side="right")
    exo, kinds = [], np.empty(steps.size, dtype=int)
    seen = {}
    for k, p in enumerate(piece_of):
        if p not in seen:
            P = _coefficients(event, grid[k] + 0.5 * steps[k], omega)
            Tw = np.zeros((2 * nr + 1, 3))
            Tw[:nr], Tw[nr:2 * nr], Tw[-1, 0] = P, P @ S3, 1.0
            seen[p] = len(exo)
            exo.append((S3, Tw))
        kinds[k] = seen[p]
    starts = np.stack([np.ones_like(grid[:-1]), np.cos(omega * grid[:-1]), np.sin(omega * grid[:-1])], axis=1)
    jumps = {}
    for when, column, height in event.jumps():
        k = int(np.searchsorted(grid, when))
        jumps.setdefault(k, np.zeros((1, nr)))[0, column] += height
    return _Road(steps, kinds, exo, starts[:, None, :], jumps), grid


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
    plan = _Plan(system, limits, semi_active)
    if isinstance(road, RoadEvent):
        times = finite_array("t", t, ndim=1)
        if times.size == 0 or times[0] < 0 or np.any(np.diff(times) <= 0):
            raise InputError("t: must be a non-empty, strictly increasing array of times >= 0 s")
        if road.arrival.size != plan.nr:
            raise InputError(f"road: the event is built for {road.arrival.size} road inputs, the model has {plan.nr}")
        march, grid = _event_road(road, times, plan.nr)
        z, switches = _march(plan, march, np.zeros((1, plan.nz)))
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
    z, switches = _march(plan, _sampled(r, dt, hold, plan.nr), z0)
    states = z.transpose(1, 0, 2)
    rate = np.zeros_like(r)
    if hold == "foh":
        rate[:, :-1] = np.diff(r, axis=1) / dt
        rate[:, -1] = rate[:, -2]
    w = np.concatenate([r, rate], axis=2)
    return _response(plan, np.arange(r.shape[1]) * dt, states, w, switches, speed)


def _response(plan: _Plan, time, states, w, switches, speed) -> NonlinearResponse:
    R, N = states.shape[:2]
    Y = np.concatenate([states, w, np.ones((R, N, 1))], axis=2)
    forces = plan.forces(Y)
    zdot = Y @ plan.base.T
    for element, f in zip(plan.elements, forces):
        zdot += f[..., None] * element.column
    nc = len(plan.corners)
    travel = np.stack([Y @ row for row in plan.travel_rows], axis=2)
    rate = np.stack([Y @ row for row in plan.rate_rows], axis=2)
    dynamic = np.stack([Y @ row for row in plan.load_rows], axis=2)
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
    names = plan.accel_names + [f"{plan.vehicle.module.ELEMENTS[e]}_travel" for e in plan.suspensions] + \
        [f"{plan.vehicle.module.ELEMENTS[e]}_load" for e in plan.tyres]
    units = plan.units + ["m"] * nc + ["N"] * nc
    values = np.concatenate([zdot[:, :, plan.nq:2 * plan.nq], travel, dynamic], axis=2)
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
