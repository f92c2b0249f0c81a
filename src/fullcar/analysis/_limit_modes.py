"""The limits' forces as pieces and modes: what :mod:`fullcar.analysis.nonlinear` marches through.

Every limit is an element: a force, the correction between the limited force
and the linear one, entering ż through one column, piecewise affine in a few
linear functions ("channels") of Y = [z, w, 1]. A mode is the tuple of the
pieces every element is on, coded as one integer; :class:`Plan` holds the
base matrices, the channels, the mode matrices M_m (ż = M_m Y) and the tests
of a state against its pieces' boundaries.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from fullcar.errors import InputError
from fullcar.limits import Limits, static_element_forces

__all__ = ["Plan"]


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

class Plan:
    """Everything a march needs: ż = M_m Y, Y = [z, w, 1], for the system and its limits."""

    def __init__(self, system, limits: Limits, semi_active):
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
        self.piece_counts = np.array([e.pieces for e in self.elements], dtype=np.int64)
        one = np.zeros(self.nY)
        one[-1] = 1.0
        # Per element and piece: its force as a row over Y, and its boundaries' rows (those that move).
        self.force_rows = [e.coef[:, :-1] @ e.rows + e.coef[:, -1:] * one for e in self.elements]
        self.element_columns = (np.column_stack([e.column for e in self.elements]) if self.elements
                                else np.zeros((nz, 0)))
        self.tols = np.array([e.tol for e in self.elements])
        self.piece_bounds = []
        for index, e in enumerate(self.elements):
            per_piece = []
            for bounds in e.bounds:
                moving = bounds[np.any(bounds[:, :-1] != 0, axis=1)]
                per_piece.append((moving[:, :-1] @ e.rows + moving[:, -1:] * one,
                                  np.full(moving.shape[0], index, dtype=np.int64)))
            self.piece_bounds.append(per_piece)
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
        self._boundaries: dict = {}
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
            if self.elements:
                p = (code // self.strides) % self.piece_counts
                M += self.element_columns @ np.array([rows[q] for rows, q in zip(self.force_rows, p)])
            self._modes[code] = M
        return self._modes[code]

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
            bad |= ((sigma < self.low[rows, p] - self.curve_tol)
                    | (sigma > self.high[rows, p] + self.curve_tol)).any(axis=1)
        if not self.others:
            return bad
        sigma = Y @ self.channels.T
        for e in self.others:
            element, s = self.elements[e], self.slices[e]
            b = element.bounds[pieces[:, e]]  # (R, nb, k+1)
            values = np.einsum("rbk,rk->rb", b[:, :, :-1], sigma[:, s]) + b[:, :, -1]
            bad |= (values < -element.tol).any(axis=1)
        return bad

    def boundary_rows(self, pieces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Boundaries of one realisation's pieces as rows over Y (nb, nY), their tolerances and elements."""
        key = pieces.tobytes()
        if key not in self._boundaries:
            parts = [self.piece_bounds[e][p] for e, p in enumerate(pieces)]
            rows = np.concatenate([rows for rows, _ in parts]) if parts else np.zeros((0, self.nY))
            owners = np.concatenate([owner for _, owner in parts]) if parts else np.zeros(0, dtype=np.int64)
            self._boundaries[key] = rows, self.tols[owners], owners
        return self._boundaries[key]

    def forces(self, Y: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
        """Each element's correction force at Y (..., nY), and the pieces (..., elements)."""
        flat = Y.reshape(-1, self.nY)
        pieces = self.pieces(flat)
        sigma = flat @ self.channels.T if self.elements else None
        out = []
        for e, (element, s) in enumerate(zip(self.elements, self.slices)):
            coef = element.coef[pieces[:, e]]
            out.append((np.einsum("rk,rk->r", coef[:, :-1], sigma[:, s]) + coef[:, -1]).reshape(Y.shape[:-1]))
        return out, pieces.reshape(Y.shape[:-1] + (len(self.elements),))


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
