"""One road event met at many speeds: peak seat acceleration, travel and the smallest tyre load against speed.

Each speed builds its own event (a callable ``speed → RoadEvent``, e.g.
``lambda v: speed_hump(positions, v)``) and runs it from rest with the car's
limits by :func:`fullcar.analysis.nonlinear.simulate_limits` (with
:func:`fullcar.limits.no_limits` this is the linear exact response). The seat
is the model's first ``SEATS`` coordinate, else the first corner's body heave.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import finite_array, positive

from .nonlinear import simulate_limits
from .results import Result

__all__ = ["SpeedSweep", "event_over_speed"]


@dataclass
class SpeedSweep(Result):
    """An event's extremes against speed.

    Attributes
    ----------
    speeds : ndarray (S,)
        m/s.
    outputs : tuple of str
        ``peak seat acceleration``, ``travel peak``, ``min tyre load``, ``time off ground``.
    units : tuple of str
        m/s^2, m, N, s.
    values : ndarray (S, 4)
        One row per speed.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis.speed_sweep import SpeedSweep
    >>> sweep = SpeedSweep(np.array([5.0]), ("travel peak",), ("m",), np.array([[0.05]]))
    >>> sweep.of("travel peak").tolist()
    [0.05]
    """

    speeds: np.ndarray
    outputs: tuple
    units: tuple
    values: np.ndarray

    axis = "speed [m/s]"

    def _samples(self):
        return self.speeds

    def _data(self) -> np.ndarray:
        return self.values


def event_over_speed(system, make_event, speeds, limits, *, duration: float = 3.0, dt: float = 0.001,
                     semi_active=None) -> SpeedSweep:
    """Run ``make_event(v)`` at every speed v of ``speeds`` with ``limits``; the extremes of each run.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        The car.
    make_event : callable
        speed (m/s) → RoadEvent for this system's road inputs.
    speeds : array_like (S,)
        m/s, each > 0.
    limits : Limits
        The car's limits (``no_limits`` for the linear car).
    duration, dt : float, optional
        s: each run's window and sampling, from the event's start at 0.
    semi_active : DamperLaw, optional
        Semi-active dampers (a passive car only).

    Returns
    -------
    SpeedSweep
        (S, 4): peak |seat acceleration| (m/s²), peak |travel| (m), smallest total tyre load (N),
        time the worst tyre spends off the road (s).

    Examples
    --------
    The default car's quarter over the sinusoidal speed hump (75 mm by 3.7 m): at 5 m/s the hump
    meets the body's resonance (1.35 Hz), at 15 m/s (4 Hz) the wheel takes more of it:

    >>> from fullcar.analysis.speed_sweep import event_over_speed
    >>> from fullcar.limits import default_limits
    >>> from fullcar.road import speed_hump
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> sweep = event_over_speed(car, lambda v: speed_hump(car.road_input_positions(), v), [5.0, 15.0],
    ...                          default_limits(car), duration=2.0, dt=0.002)
    >>> sweep.values.round(3).tolist()  # m/s^2, m, N, s
    [[2.897, 0.072, 3676.641, 0.0], [2.707, 0.064, 4055.441, 0.0]]
    """
    speeds = finite_array("speeds", speeds, ndim=1)
    if speeds.size == 0 or np.any(speeds <= 0):
        raise InputError(f"speeds: expected speeds > 0 m/s, got {speeds.tolist()}"[:300])
    duration, dt = positive("duration", duration, "s"), positive("dt", dt, "s")
    t = np.arange(0.0, duration + dt / 2, dt)
    vehicle = system.plant
    module = vehicle.module
    seat = module.SEATS[0]["coordinate"] if module.SEATS else module.BODIES[module.CORNERS[0]["body"]]["heave"]
    rows = []
    for v in speeds:
        response = simulate_limits(system, make_event(float(v)), t, limits, semi_active=semi_active, speed=float(v))
        accel = response.values[0, :, list(response.outputs).index(f"{seat}_ddot")]
        rows.append([np.abs(accel).max(), np.abs(response.travel).max(), response.tyre_load.min(),
                     response.time_off_ground().max()])
    return SpeedSweep(speeds, ("peak seat acceleration", "travel peak", "min tyre load", "time off ground"),
                      ("m/s^2", "m", "N", "s"), np.array(rows))
