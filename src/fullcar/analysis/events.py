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

Any system works: a generated model with parameters (the original call
``road_event_response(module, params, event, t, gain=None)``), a
:class:`~fullcar.vehicle.Vehicle` or a closed loop
(``road_event_response(system, event, t, outputs="all")``); the
road-displacement form of the latter two is ξ = z − E r with E = G_ṙ.
The propagators are built once per distinct (interval, piece); the loop over
samples is one matrix product each. Random roads: :mod:`fullcar.analysis.timesim`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import ModuleType
from typing import NamedTuple

import numpy as np
from scipy.linalg import expm

from fullcar.errors import InputError
from fullcar.road.events import RoadEvent
from fullcar.validation import check_matrix, choice, finite_array

__all__ = ["EventResponse", "road_event_response", "LAWS"]

LAWS = ("road-relative", "absolute")


@dataclass
class EventResponse:
    """Time response to a road event.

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
    impulses : list of (float, str, float)
        (time s, output name, impulse weight in output-unit·s) of each Dirac
        component an ideal step puts into an output.
    units : tuple of str (ny,)
        SI unit of each output ("" where not given).

    Examples
    --------
    A 2 cm step under the quarter car's wheel: the wheel's velocity jumps by
    c_t·h/m_u (the tyre damper's impulse), the tyre load gets an impulse of
    c_t·h = 3 N·s, and the car settles 2 cm higher:

    >>> import numpy as np
    >>> from fullcar.generated import quarter2
    >>> from fullcar.parameters import default_parameters
    >>> from fullcar.road import step
    >>> from fullcar.analysis.events import road_event_response
    >>> params = default_parameters("quarter2")
    >>> event = step(0.02, quarter2.road_input_positions(params), speed=10.0)
    >>> response = road_event_response(quarter2, params, event, np.linspace(0.0, 5.0, 501))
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
    impulses: list = field(default_factory=list)
    units: tuple[str, ...] = ()

    @property
    def output_names(self) -> tuple[str, ...]:
        """Alias of ``outputs`` (the names), kept for older code."""
        return self.outputs

    def of(self, name: str) -> np.ndarray:
        """The time history of output ``name`` (N,).

        Parameters
        ----------
        name : str
            One of ``outputs``.

        Returns
        -------
        ndarray (N,)
            Its regular part, in the output's unit.
        """
        if name not in self.outputs:
            raise InputError(f"output: {name!r} is not one of {', '.join(self.outputs)}")
        return self.values[:, self.outputs.index(name)]

    output = of

    def to_pandas(self):
        """A pandas DataFrame of the outputs indexed by time (s), columns "name [unit]"; needs pandas.

        Returns
        -------
        pandas.DataFrame
            One column per output.

        Raises
        ------
        MissingDependencyError
            When pandas is not installed (``pip install 'fullcar[pandas]'``).
        """
        from fullcar.optional import pandas

        pd = pandas()

        units = self.units or ("",) * len(self.outputs)
        return pd.DataFrame(self.values, columns=[f"{n} [{u}]" for n, u in zip(self.outputs, units)],
                            index=pd.Index(self.time, name="time [s]"))

    def plot(self, outputs=None, ax=None):
        """Plot the named outputs (default: all) against time; returns the Axes.

        Parameters
        ----------
        outputs : str or list of str, optional
            Outputs to plot; default all.
        ax : matplotlib.axes.Axes, optional
            Where to draw; default a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The plot.
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.subplots(figsize=(8, 3))[1]
        for name in [outputs] if isinstance(outputs, str) else (outputs or self.outputs):
            ax.plot(self.time, self.of(name), label=name)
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


def _from_module(module, params, gain, law) -> _Realisation:
    rd = module.road_displacement_realisation(params)
    nx = rd.A.shape[0]
    A, G, C, D_road = rd.A, rd.G, rd.C, rd.D_road
    if gain is not None:
        choice("law", law, LAWS)
        K = check_matrix("gain", gain, (rd.B.shape[1], nx))
        # u = −K(ξ + (E − X) r): X = [K⁻¹K_r; 0] for the road-relative law, 0 for the absolute one.
        offset = rd.E.copy()
        if law == "road-relative":
            _, _, stiffness, _, K_r, _ = module.second_order(params)
            offset[: nx // 2] -= np.linalg.solve(stiffness, K_r)
        A = A - rd.B @ K
        G = G - rd.B @ K @ offset
        C = C - rd.D @ K
        D_road = D_road - rd.D @ K @ offset
    names = tuple(module.OUTPUTS)
    return _Realisation(A, G, rd.E, C, D_road, rd.D_road_rate, tuple(module.STATES), names,
                        tuple(module.UNITS.get(n, "") for n in names))


def _from_system(system, outputs) -> _Realisation:
    from fullcar.analysis.signals import road_system

    rm = road_system(system, outputs)
    nr = rm.G.shape[1] // 2
    E = rm.G[:, nr:]
    return _Realisation(rm.A, rm.A @ E + rm.G[:, :nr], E, rm.C, rm.C @ E + rm.D[:, :nr], rm.D[:, nr:],
                        tuple(rm.states), tuple(rm.outputs), tuple(rm.units))


def road_event_response(system, *args, outputs="all", gain=None, law: str = "road-relative") -> EventResponse:
    """Exact response to a road event, from rest.

    Call as ``road_event_response(system, event, t, outputs="all")`` with a
    Vehicle or a closed loop, or as ``road_event_response(module, params, event, t, gain=None,
    law="road-relative")`` with a generated model: ``gain`` (m, nx), u = −gain·(x − X r) with
    X the static road response (the road-relative law, what a car can apply) or, with
    ``law="absolute"``, the paper's u = −gain·x; default passive.

    Parameters
    ----------
    system : Vehicle, ClosedLoop or module
        The road-driven system, or a generated model module.
    *args : RoadEvent and array_like, after a mapping for a module
        ``event, t`` for a Vehicle or closed loop, ``params, event, t`` for a
        module: ``params`` its parameters (SI units); ``event`` a
        :class:`~fullcar.road.RoadEvent` from :func:`fullcar.road.step`,
        :func:`~fullcar.road.ramp` or :func:`~fullcar.road.bump`, built for
        this system's road inputs; ``t`` (N,) increasing sample times, s,
        t[0] ≥ 0, the system at rest at t = 0.
    outputs : str or list of str
        For a Vehicle or closed loop: the outputs to report.
    gain : array_like (m, nx), optional
        For a module: state feedback gain, N per state unit; default passive.
    law : {"road-relative", "absolute"}, optional
        For a module: u = −gain·(x − X r) or the paper's u = −gain·x.

    Returns
    -------
    EventResponse
        States (N, nz), outputs (N, ny) and road (N, r) at ``t``, with the
        impulses of ideal steps listed apart.

    Examples
    --------
    The quarter car over a 5 cm, 2 m bump at 10 m/s, from rest:

    >>> import numpy as np
    >>> from fullcar.road import bump
    >>> from fullcar.analysis.events import road_event_response
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> event = bump(0.05, 2.0, car.road_input_positions(), speed=10.0)
    >>> response = road_event_response(car, event, np.linspace(0.0, 3.0, 301), outputs=["z_s", "tyre_load"])
    >>> print(response.values.shape, response.units, f"peak z_s {response.of('z_s').max() * 1e3:.1f} mm")
    (301, 2) ('m', 'N') peak z_s 23.8 mm
    """
    if isinstance(system, ModuleType):
        if len(args) != 3:
            raise InputError("road_event_response(module, params, event, t): expected params, event and t")
        params, event, t = args
        model = _from_module(system, params, gain, law)
    else:
        if len(args) != 2:
            raise InputError("road_event_response(system, event, t): expected event and t")
        if gain is not None:
            raise InputError("gain: pass a closed loop as the system instead of a gain matrix")
        event, t = args
        model = _from_system(system, outputs)
    return _respond(model, event, t)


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
    keys = np.column_stack([np.round(steps, 15), piece_of])
    unique, which = np.unique(keys, axis=0, return_inverse=True)
    which = which.ravel()
    propagators = np.empty((unique.shape[0], nx + 3, nx + 3))
    for j, (dt, piece) in enumerate(unique):
        k = int(np.flatnonzero(which == j)[0])
        P = _coefficients(event, grid[k] + 0.5 * steps[k], omega)
        augmented = np.zeros((nx + 3, nx + 3))
        augmented[:nx, :nx], augmented[:nx, nx:], augmented[nx:, nx:] = model.A, model.G @ P, exo
        propagators[j] = expm(augmented * steps[k])
    # The state [ξ, e] with e = [1, cos Ωt, sin Ωt] is continuous across pieces: one product per interval.
    state = np.zeros((grid.size, nx + 3))
    state[0, nx:] = (1.0, 1.0, 0.0)
    for k, j in enumerate(which):
        state[k + 1] = propagators[j] @ state[k]
    xis = state[np.searchsorted(grid, t), :nx]
    r = event.displacement(t)
    rate = event.rate(t)
    states = xis + r @ model.E.T
    values = xis @ model.C.T + r @ model.D.T + rate @ model.D_rate.T
    impulses = []
    for when, column, height in event.jumps():
        for row in np.flatnonzero(model.D_rate[:, column]):
            impulses.append((when, model.outputs[row], float(model.D_rate[row, column] * height)))
    return EventResponse(t, states, values, r, model.states, model.outputs, impulses, model.units)
