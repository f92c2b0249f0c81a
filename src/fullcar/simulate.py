"""Exact time responses to deterministic road events (steps, haversine ramps and bumps).

The model is taken in its road-displacement realisation (ξ = x − E r, see the
generated modules): ξ̇ = A ξ + B u + G r. Between two breakpoints of the event
every road input is a + b·cos Ωt + c·sin Ωt, the output of a three-state
exosystem e = [1, cos Ωt, sin Ωt]; so over each sample interval the augmented
state [ξ, e] moves by one matrix exponential, exactly. An ideal step only
changes the coefficients at its breakpoint: ξ stays continuous, the velocity
states x jump by E·h (the tyre damper's impulse, physically), and outputs that
feel ṙ directly (``D_road_rate`` ≠ 0) receive an impulse of weight
D_road_rate·h, reported in ``impulses`` rather than smeared over a sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm

from fullcar.errors import InputError
from fullcar.road.events import RoadEvent
from fullcar.validation import check_matrix, finite_array

__all__ = ["EventResponse", "road_event_response"]


@dataclass
class EventResponse:
    """Time response to a road event.

    Attributes
    ----------
    time : ndarray (N,)
        s.
    states : ndarray (N, nx)
        x = [q, q̇] in SI units, right-continuous at step times.
    outputs : ndarray (N, ny)
        The model's outputs (``output_names``), regular part.
    road : ndarray (N, r)
        Road elevation under each wheel, m.
    state_names, output_names : tuple of str
    impulses : list of (float, str, float)
        (time s, output name, impulse weight in output-unit·s) of each Dirac
        component an ideal step puts into an output.
    """

    time: np.ndarray
    states: np.ndarray
    outputs: np.ndarray
    road: np.ndarray
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]
    impulses: list = field(default_factory=list)

    def output(self, name: str) -> np.ndarray:
        """The time history of output ``name``."""
        if name not in self.output_names:
            raise InputError(f"output: {name!r} is not one of {', '.join(self.output_names)}")
        return self.outputs[:, self.output_names.index(name)]

    def to_pandas(self):
        """A pandas DataFrame of the outputs indexed by time (s); needs pandas."""
        import pandas as pd

        return pd.DataFrame(self.outputs, columns=list(self.output_names), index=pd.Index(self.time, name="time [s]"))

    def plot(self, outputs=None, ax=None):
        """Plot the named outputs (default: all) against time; returns the Axes."""
        import matplotlib.pyplot as plt

        ax = ax or plt.subplots(figsize=(8, 3))[1]
        for name in outputs or self.output_names:
            ax.plot(self.time, self.output(name), label=name)
        ax.set_xlabel("time [s]")
        ax.legend(fontsize="small")
        return ax


def _frequency(event: RoadEvent) -> float:
    if event.kind == "ramp":
        return math.pi * event.speed / event.length
    if event.kind == "bump":
        return 2 * math.pi * event.speed / event.length
    return 0.0


def _breakpoints(event: RoadEvent) -> np.ndarray:
    arrival = event.arrival[~np.isnan(event.arrival)]
    ends = arrival + event.length / event.speed if event.kind != "step" else arrival
    return np.unique(np.concatenate([arrival, ends]))


def _coefficients(event: RoadEvent, t_mid: float, omega: float) -> np.ndarray:
    """P (r, 3) with r(t) = P @ [1, cos Ωt, sin Ωt] on the piece containing ``t_mid``."""
    h = event.height
    out = np.zeros((event.arrival.size, 3))
    for i, a in enumerate(event.arrival):
        if np.isnan(a) or t_mid < a:
            continue
        inside = event.kind != "step" and t_mid < a + event.length / event.speed
        if event.kind == "step" or (event.kind == "ramp" and not inside):
            out[i] = (h, 0.0, 0.0)
        elif inside:  # h/2 − h/2 cos Ω(t − a)
            out[i] = (h / 2, -h / 2 * math.cos(omega * a), -h / 2 * math.sin(omega * a))
    return out


def road_event_response(module, params, event: RoadEvent, t, gain=None, law: str = "road-relative") -> EventResponse:
    """Exact response of a generated model to a road event, from rest.

    Parameters
    ----------
    module : module
        A generated model (``fullcar.generated.<model>``).
    params : mapping
        Its parameters, SI units.
    event : RoadEvent
        From :func:`fullcar.road.step`, :func:`~fullcar.road.ramp` or
        :func:`~fullcar.road.bump`, built for this model's road inputs.
    t : array_like (N,)
        Increasing sample times, s, t[0] ≥ 0; the car is at rest at t = 0.
    gain : array_like (m, nx), optional
        State feedback (N/m, N·s/m); default passive (u = 0).
    law : {"road-relative", "absolute"}
        u = −gain·(x − X r), X the static road response (what a car can
        apply: deflections and velocities), or the paper's u = −gain·x, which
        needs absolute heights and is physically unrealisable.
    """
    rd = module.road_displacement_realisation(params)
    nx, nr = rd.A.shape[0], rd.G.shape[1]
    if event.arrival.size != nr:
        raise InputError(f"event: built for {event.arrival.size} road inputs, the model has {nr}")
    t = finite_array("t", t, ndim=1)
    if t.size == 0 or t[0] < 0 or np.any(np.diff(t) <= 0):
        raise InputError("t: must be a non-empty, strictly increasing array of times >= 0 s")
    A, G, C, D_road, E = rd.A, rd.G, rd.C, rd.D_road, rd.E
    if gain is not None:
        from fullcar.validation import choice

        choice("law", law, ("road-relative", "absolute"))
        K = check_matrix("gain", gain, (rd.B.shape[1], nx))
        # u = −K(ξ + (E − X) r): X = [K⁻¹K_r; 0] for the road-relative law, 0 for the absolute one.
        offset = E.copy()
        if law == "road-relative":
            _, _, stiffness, _, K_r, _ = module.second_order(params)
            offset[: nx // 2] -= np.linalg.solve(stiffness, K_r)
        A = A - rd.B @ K
        G = G - rd.B @ K @ offset
        C = C - rd.D @ K
        D_road = D_road - rd.D @ K @ offset
    omega = _frequency(event)
    exo = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -omega], [0.0, omega, 0.0]])
    breaks = _breakpoints(event)
    grid = np.unique(np.concatenate([[0.0], t, breaks[breaks < t[-1]]]))
    xi = np.zeros(nx)
    sampled = {0.0: xi} if t[0] == 0.0 else {}
    propagators: dict[tuple[float, int], np.ndarray] = {}
    piece_of = np.searchsorted(breaks, grid[:-1], side="right")  # intervals [grid_k, grid_k+1) by piece
    coefficient_cache: dict[int, np.ndarray] = {}
    for k in range(grid.size - 1):
        t0, dt, piece = grid[k], grid[k + 1] - grid[k], int(piece_of[k])
        if piece not in coefficient_cache:
            coefficient_cache[piece] = _coefficients(event, t0 + 0.5 * dt, omega)
        P = coefficient_cache[piece]
        key = (round(dt, 15), piece)
        if key not in propagators:
            augmented = np.zeros((nx + 3, nx + 3))
            augmented[:nx, :nx], augmented[:nx, nx:], augmented[nx:, nx:] = A, G @ P, exo
            propagators[key] = expm(augmented * dt)
        phi = propagators[key]
        e0 = np.array([1.0, math.cos(omega * t0), math.sin(omega * t0)])
        xi = phi[:nx, :nx] @ xi + phi[:nx, nx:] @ e0
        sampled[grid[k + 1]] = xi
    xis = np.array([sampled[float(x)] for x in t])
    r = event.displacement(t)
    rate = event.rate(t)
    states = xis + r @ E.T
    outputs = xis @ C.T + r @ D_road.T + rate @ rd.D_road_rate.T
    names = tuple(module.OUTPUTS)
    impulses = []
    for when, column, height in event.jumps():
        for row in np.flatnonzero(rd.D_road_rate[:, column]):
            impulses.append((when, names[row], float(rd.D_road_rate[row, column] * height)))
    return EventResponse(t, states, outputs, r, tuple(module.STATES), names, impulses)
