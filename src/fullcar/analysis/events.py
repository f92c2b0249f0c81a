"""Exact time responses of a road-driven system to deterministic road events (steps, haversine ramps and bumps).

The system (a Vehicle or a closed loop, ż = A z + G w with w = [r, ṙ]) is
taken in its road-displacement form ξ = z − E r with E = G_ṙ:
ξ̇ = A ξ + (A E + G_r) r. Between two breakpoints of the event every road
input is a + b·cos Ωt + c·sin Ωt, the output of a three-state exosystem
e = [1, cos Ωt, sin Ωt]; so over each sample interval the augmented state
[ξ, e] moves by one matrix exponential, exactly. An ideal step only changes
the coefficients at its breakpoint: ξ stays continuous, the states z jump by
E·h (the tyre damper's impulse, physically), and outputs that feel ṙ
directly (D_ṙ ≠ 0) receive an impulse of weight D_ṙ·h, reported in
``impulses`` rather than smeared over a sample. The propagators are built
once per distinct (interval, piece); a run of equal intervals advances a
block of samples per product (powers of its propagator). Random roads: :mod:`fullcar.analysis.timesim`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.linalg import expm

from fullcar.errors import InputError
from fullcar.road.events import RoadEvent
from fullcar.validation import finite_array

from .results import Result
from .signals import road_system

__all__ = ["EventResponse", "road_event_response"]


@dataclass
class EventResponse(Result):
    """Time response to a road event.

    Made by :func:`road_event_response`: ``values`` holds each output's
    regular part, ``impulses`` the Dirac parts an ideal step puts into them.

    Attributes
    ----------
    time : ndarray (N,)
        s.
    states : ndarray (N, nz)
        The system's states in SI units, right-continuous at step times.
    values : ndarray (N, ny)
        The outputs (``outputs``), regular part, in ``units``.
    road : ndarray (N, r)
        Road elevation under each wheel, m.
    state_names : tuple of str
        State names (nz,).
    outputs : tuple of str
        Output names (ny,).
    units : tuple of str (ny,)
        SI unit of each output ("" where not given).
    impulses : list of (float, str, float)
        (time s, output name, impulse weight in output-unit·s) of each Dirac
        component an ideal step puts into an output.

    Examples
    --------
    A 2 cm step under the quarter car's wheel: the wheel's velocity jumps by
    c_t·h/m_u (the tyre damper's impulse), the tyre load gets an impulse of
    c_t·h = 3 N·s, and the car settles 2 cm higher:

    >>> import numpy as np
    >>> from fullcar.analysis import road_event_response
    >>> from fullcar.road import step
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> params = car.params
    >>> event = step(0.02, car.road_input_positions(), speed=10.0)
    >>> response = road_event_response(car, event, np.linspace(0.0, 5.0, 501))
    >>> print(response.state_names[3], round(response.states[0, 3], 5),
    ...       round(params["c_t"] * 0.02 / params["m_u"], 5))
    z_u_dot 0.08571 0.08571
    >>> print([(t, name, round(w, 3)) for t, name, w in response.impulses])
    [(0.0, 'z_u_ddot', 0.086), (0.0, 'tyre_load', 3.0)]
    >>> print(round(response.states[-1, 0], 3), "m")
    0.02 m
    """

    time: np.ndarray
    states: np.ndarray
    values: np.ndarray
    road: np.ndarray
    state_names: tuple[str, ...]
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    impulses: list = field(default_factory=list)

    axis = "time [s]"

    def _samples(self):
        return self.time

    def _data(self) -> np.ndarray:
        return self.values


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
        if event.kind == "pothole":
            out[i] = (h if inside else 0.0, 0.0, 0.0)
        elif event.kind == "step" or (event.kind == "ramp" and not inside):
            out[i] = (h, 0.0, 0.0)
        elif inside:  # h/2 − h/2 cos Ω(t − a)
            out[i] = (h / 2, -h / 2 * math.cos(omega * a), -h / 2 * math.sin(omega * a))
    return out


class _Realisation(NamedTuple):
    """ξ̇ = A ξ + G r, z = ξ + E r, y = C ξ + D r + D_rate ṙ."""

    A: np.ndarray
    G: np.ndarray
    E: np.ndarray
    C: np.ndarray
    D: np.ndarray
    D_rate: np.ndarray
    states: tuple
    outputs: tuple
    units: tuple


def _realisation(system, outputs) -> _Realisation:
    rm = road_system(system, outputs)
    nr = rm.G.shape[1] // 2
    E = rm.G[:, nr:]
    return _Realisation(rm.A, rm.A @ E + rm.G[:, :nr], E, rm.C, rm.C @ E + rm.D[:, :nr], rm.D[:, nr:],
                        tuple(rm.states), tuple(rm.outputs), tuple(rm.units))


def road_event_response(system, event: RoadEvent, t, *, outputs="all") -> EventResponse:
    """Exact response of ``system`` to a road event, from rest.

    A controller acts through a closed loop: ``controller.close(car)``, or
    ``fullcar.design.static_controller(car, gain).close(car)`` for a bare gain; a generated module
    and its parameters through ``Vehicle(module, params)``.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        The road-driven system.
    event : RoadEvent
        From :func:`fullcar.road.step`, :func:`~fullcar.road.ramp` or
        :func:`~fullcar.road.bump`, built for this system's road inputs.
    t : array_like (N,)
        Increasing sample times, s, t[0] ≥ 0; the system is at rest at t = 0.
    outputs : str or list of str, optional
        An output or state name, a list of them, "states" or "all".

    Returns
    -------
    EventResponse
        States (N, nz), outputs (N, ny) and road (N, r) at ``t``, with the
        impulses of ideal steps listed apart.

    Examples
    --------
    The quarter car over a 5 cm, 2 m bump at 10 m/s, from rest:

    >>> import numpy as np
    >>> from fullcar.analysis import road_event_response
    >>> from fullcar.road import bump
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> event = bump(0.05, 2.0, car.road_input_positions(), speed=10.0)
    >>> response = road_event_response(car, event, np.linspace(0.0, 3.0, 301), outputs=["z_s", "tyre_load"])
    >>> print(response.values.shape, response.units, f"peak z_s {response.of('z_s').max() * 1e3:.1f} mm")
    (301, 2) ('m', 'N') peak z_s 23.8 mm
    """
    if not isinstance(event, RoadEvent):
        raise InputError(f"event: expected a RoadEvent (fullcar.road.step, ramp or bump), got {type(event).__name__}")
    return _respond(_realisation(system, outputs), event, t)


#: Samples advanced by one product in a run of equal propagators (see :func:`_propagate`).
POWER_BLOCK = 64


def _propagate(propagators: np.ndarray, which: np.ndarray, first: np.ndarray) -> np.ndarray:
    """The states of x_{k+1} = P_{which[k]} x_k from x_0 = ``first``; shape (len(which) + 1, n).

    Uniform sampling makes long runs of one propagator P. A run advances a
    block of up to :data:`POWER_BLOCK` samples at a time, x_{k+i} = P^i x_k for
    i = 1 … block, with the powers P, P², … made once per propagator by
    repeated products: the same products the sample-by-sample recursion
    makes, in one NumPy call per block instead of one per sample.
    """
    n = first.size
    state = np.empty((which.size + 1, n))
    state[0] = first
    if which.size == 0:  # one sample: nothing to advance
        return state
    change = np.flatnonzero(np.diff(which)) + 1
    starts, ends = np.concatenate([[0], change]), np.concatenate([change, [which.size]])
    powers: dict[int, np.ndarray] = {}
    for a, b in zip(starts, ends):
        j = int(which[a])
        k = a
        if b - a < 4:  # a short run (at a breakpoint) costs less sample by sample than its powers
            for k in range(a, b):
                state[k + 1] = propagators[j] @ state[k]
            continue
        if j not in powers:
            stack = np.empty((POWER_BLOCK, n, n))
            stack[0] = propagators[j]
            for i in range(1, POWER_BLOCK):
                stack[i] = propagators[j] @ stack[i - 1]
            powers[j] = stack.reshape(-1, n)  # (block·n, n): one matrix-vector product per block
        flat = powers[j]
        while k < b:
            m = min(POWER_BLOCK, b - k)
            state[k + 1:k + 1 + m] = (flat[:m * n] @ state[k]).reshape(m, n)
            k += m
    return state


def _respond(model: _Realisation, event: RoadEvent, t) -> EventResponse:
    nx, nr = model.A.shape[0], model.G.shape[1]
    if event.arrival.size != nr:
        raise InputError(f"event: built for {event.arrival.size} road inputs, the model has {nr}")
    t = finite_array("t", t, ndim=1)
    if t.size == 0 or t[0] < 0 or np.any(np.diff(t) <= 0):
        raise InputError("t: must be a non-empty, strictly increasing array of times >= 0 s")
    omega = _frequency(event)
    exo = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -omega], [0.0, omega, 0.0]])
    breaks = _breakpoints(event)
    grid = np.unique(np.concatenate([[0.0], t, breaks[breaks < t[-1]]]))
    steps = np.diff(grid)
    piece_of = np.searchsorted(breaks, grid[:-1], side="right")  # intervals [grid_k, grid_k+1) by piece
    # One propagator per distinct (step, piece); steps equal to 1e-15 s share one.
    # (Two one-dimensional sorts: np.unique over rows sorts a structured view, several times slower.)
    _, step_id = np.unique(np.round(steps, 15), return_inverse=True)
    unique, representative, which = np.unique(step_id.ravel() * (breaks.size + 1) + piece_of, return_index=True,
                                     return_inverse=True)
    which = which.ravel()
    propagators = np.empty((unique.size, nx + 3, nx + 3))
    for j, k in enumerate(representative):
        P = _coefficients(event, grid[k] + 0.5 * steps[k], omega)
        augmented = np.zeros((nx + 3, nx + 3))
        augmented[:nx, :nx], augmented[:nx, nx:], augmented[nx:, nx:] = model.A, model.G @ P, exo
        propagators[j] = expm(augmented * steps[k])
    # The state [ξ, e] with e = [1, cos Ωt, sin Ωt] is continuous across pieces.
    rest = np.zeros(nx + 3)
    rest[nx:] = (1.0, 1.0, 0.0)
    state = _propagate(propagators, which, rest)
    xis = state[np.searchsorted(grid, t), :nx]
    r = event.displacement(t)
    rate = event.rate(t)
    states = xis + r @ model.E.T
    values = xis @ model.C.T + r @ model.D.T + rate @ model.D_rate.T
    impulses = []
    for when, column, height in event.jumps():
        for row in np.flatnonzero(model.D_rate[:, column]):
            impulses.append((when, model.outputs[row], float(model.D_rate[row, column] * height)))
    return EventResponse(t, states, values, r, model.states, model.outputs, model.units, impulses)
