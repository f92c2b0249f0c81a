"""Deterministic road inputs: ideal steps, haversine ramps and bumps, speed humps and potholes.

Heights and lengths are positive; ``down=True`` turns an event into a step
down, a ramp down or a pothole (z → −z). Every event starts when the
front-most wheel reaches it at ``start`` (s);
a wheel a distance d behind meets it d / v later. ``side`` picks the tracks:
``"both"``, ``"left"`` (y > 0) or ``"right"`` (y < 0).

Shapes, with s the distance a wheel has travelled into the event (m):

* step:  z = h for s ≥ 0;
* ramp:  z = h (1 − cos(π s / ℓ)) / 2 for 0 ≤ s ≤ ℓ, then h;
* bump:  z = h (1 − cos(2π s / ℓ)) / 2 for 0 ≤ s ≤ ℓ, else 0;
* pothole: z = −d for 0 ≤ s < ℓ, else 0: a sharp-edged pit, two ideal steps
  (:func:`pothole`).

A speed hump (:func:`speed_hump`) is a bump of the sinusoidal profile
(UK Department for Transport, Traffic Advisory Leaflet 9/98, "Sinusoidal,
'H' and 'S' humps": 75 mm high, 3.7 m long, the ramp a sine curve). The
contact is a point: a real tyre's footprint rounds a pothole's edges, so the
pothole here is the harsher upper bound.

An ideal step has no finite rate: simulate it with a model's road-displacement
realisation (:func:`fullcar.analysis.events.road_event_response` does so exactly),
never as a numerical impulse.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import choice, contact_positions, finite, finite_array, non_negative, positive

__all__ = ["RoadEvent", "step", "ramp", "bump", "speed_hump", "pothole", "SIDES"]

SIDES = ("both", "left", "right")


@dataclass(frozen=True)
class RoadEvent:
    """A deterministic road event under r wheels.

    Attributes
    ----------
    kind : {"step", "ramp", "bump", "pothole"}
        The shape (see the module doc).
    height : float
        h, m: positive up, negative for an event built with ``down=True``.
    length : float
        ℓ, m (0 for a step).
    speed : float
        m/s.
    arrival : ndarray (r,)
        Time each wheel meets the event, s; NaN for a wheel on a track the event misses.

    Examples
    --------
    A 10 cm, 2 m bump on the left track at 10 m/s: the rear wheel (2.9 m
    behind) meets it 0.29 s after the front one; at mid-bump (0.1 s) the
    front-left elevation is the full height:

    >>> from fullcar.road import bump
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> event = bump(0.1, 2.0, wheels, speed=10.0, side="left")
    >>> print(event.kind, event.arrival.round(2).tolist())
    bump [0.0, nan, 0.29, nan]
    >>> print(event.displacement([0.1, 0.39]).round(3).tolist())
    [[0.1, 0.0, 0.0, 0.0], [0.0, 0.0, 0.1, 0.0]]
    """

    kind: str
    height: float
    length: float
    speed: float
    arrival: np.ndarray

    def _distance(self, t) -> np.ndarray:
        """How far each wheel is into the event at each of the times ``t``, m; −1 for a wheel it misses."""
        t = finite_array("t", t)
        s = (t[:, None] - self.arrival[None, :]) * self.speed
        return np.where(np.isnan(s), -1.0, s)

    def displacement(self, t) -> np.ndarray:
        """Road elevation under each wheel at times ``t`` (s): (len(t), r), m.

        Parameters
        ----------
        t : array_like (N,)
            Times, s.

        Returns
        -------
        ndarray (N, r)
            Elevation, m.
        """
        s = self._distance(t)
        if self.kind == "step":
            z = (s >= 0).astype(float)
        elif self.kind == "ramp":
            z = np.where(s < 0, 0.0, np.where(s >= self.length, 1.0, (1 - np.cos(math.pi * s / self.length)) / 2))
        elif self.kind == "pothole":
            z = ((s >= 0) & (s < self.length)).astype(float)
        else:
            inside = (s >= 0) & (s <= self.length)
            z = np.where(inside, (1 - np.cos(2 * math.pi * s / self.length)) / 2, 0.0)
        return self.height * z

    def rate(self, t) -> np.ndarray:
        """d/dt of :meth:`displacement`, m/s; for a step it is 0 except at the jump (use the jump instead).

        Parameters
        ----------
        t : array_like (N,)
            As in :meth:`displacement`.

        Returns
        -------
        ndarray (N, r)
            Rate, m/s.
        """
        s = self._distance(t)
        v, h, ell = self.speed, self.height, self.length
        if self.kind in ("step", "pothole"):
            dz = np.zeros_like(s)
        elif self.kind == "ramp":
            inside = (s >= 0) & (s <= ell)
            dz = np.where(inside, h * math.pi * v / (2 * ell) * np.sin(math.pi * s / ell), 0.0)
        else:
            inside = (s >= 0) & (s <= ell)
            dz = np.where(inside, h * math.pi * v / ell * np.sin(2 * math.pi * s / ell), 0.0)
        return dz

    def jumps(self) -> list[tuple[float, int, float]]:
        """(time s, input index, height m) of every discontinuity (steps; a pothole's two edges).

        Returns
        -------
        list of (float, int, float)
            Sorted by time; empty for ramps and bumps.
        """
        met = [(float(t), i) for i, t in enumerate(self.arrival) if not np.isnan(t)]
        if self.kind == "step":
            return sorted((t, i, self.height) for t, i in met)
        if self.kind == "pothole":
            out = met and [(t, i, self.height) for t, i in met] + [(t + self.length / self.speed, i, -self.height)
                                                                  for t, i in met]
            return sorted(out)
        return []


def _event(kind: str, height, length, positions, speed, start, side, down) -> RoadEvent:
    positions = contact_positions("positions", positions)
    height = finite("height", height)
    if height <= 0:
        raise InputError(f"height: must be > 0 m (use down=True for a step down or a pothole), got {height}")
    if not isinstance(down, bool):
        raise InputError(f"down: must be True or False, got {down!r}")
    height = -height if down else height
    speed = positive("speed", speed, "m/s")
    start = non_negative("start", start, "s")
    choice("side", side, SIDES)
    x, y = positions[:, 0], positions[:, 1]
    arrival = start + (x.max() - x) / speed
    if side == "left":
        arrival = np.where(y > 0, arrival, np.nan)
    elif side == "right":
        arrival = np.where(y < 0, arrival, np.nan)
    if np.isnan(arrival).all():
        raise InputError(f"side: no wheel is on the {side} track (wheel y positions: {y.tolist()})")
    return RoadEvent(kind, height, length, speed, arrival)


def step(height: float, positions, speed: float, start: float = 0.0, side: str = "both",
         down: bool = False) -> RoadEvent:
    """Ideal step of ``height`` (m) met by the front wheels at ``start`` (s).

    Parameters
    ----------
    height : float
        Step height h, m (> 0; use ``down`` for a step down).
    positions : array_like, shape (r, 2)
        (x, y) of each road contact, m (x forward, y left), as a generated
        model's ``road_input_positions(params)``.
    speed : float
        Forward speed, m/s (> 0).
    start : float, optional
        Time the front-most wheels reach the event, s (≥ 0).
    side : {"both", "left", "right"}, optional
        The tracks the event lies on (left: y > 0).
    down : bool, optional
        Mirror the event downwards (z → −z).

    Returns
    -------
    RoadEvent
        The event, with each wheel's arrival time.

    Examples
    --------
    A step has no finite rate; its jumps say when each wheel meets it:

    >>> from fullcar.road import step
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> event = step(0.05, wheels, speed=10.0)
    >>> print([(round(t, 2), i, h) for t, i, h in event.jumps()])
    [(0.0, 0, 0.05), (0.0, 1, 0.05), (0.29, 2, 0.05), (0.29, 3, 0.05)]
    """
    return _event("step", height, 0.0, positions, speed, start, side, down)


def ramp(height: float, length: float, positions, speed: float, start: float = 0.0, side: str = "both",
         down: bool = False) -> RoadEvent:
    """Haversine ramp rising (falling, with ``down``) by ``height`` (m) over ``length`` (m).

    Parameters
    ----------
    height : float
        Rise h, m (> 0; use ``down`` for a fall).
    length : float
        Ramp length ℓ, m (> 0).
    positions, speed, start, side, down
        As in :func:`step`.

    Returns
    -------
    RoadEvent
        Rising from 0 to h over ℓ from each wheel's arrival time on.

    Examples
    --------
    Half-way up (1 m of 2 m, at 0.1 s at 10 m/s) a ramp is at h/2:

    >>> from fullcar.road import ramp
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> event = ramp(0.1, 2.0, wheels, speed=10.0, down=True)
    >>> print((event.displacement([0.1, 1.0]) + 0.0).round(3).tolist())  # + 0.0: no -0.0
    [[-0.05, -0.05, 0.0, 0.0], [-0.1, -0.1, -0.1, -0.1]]
    """
    return _event("ramp", height, positive("length", length, "m"), positions, speed, start, side, down)


def bump(height: float, length: float, positions, speed: float, start: float = 0.0, side: str = "both",
         down: bool = False) -> RoadEvent:
    """Haversine bump (a pothole, with ``down``) of ``height`` (m) and ``length`` (m).

    Parameters
    ----------
    height, length, positions, speed, start, side, down
        As in :func:`ramp`: h and ℓ the bump's height and length (``down``: a pothole's depth).

    Returns
    -------
    RoadEvent
        Up to h and back to 0 over ℓ from each wheel's arrival time on.

    Examples
    --------
    The steepest rate, at a quarter of the bump, is πhv/ℓ:

    >>> import math
    >>> from fullcar.road import bump
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> event = bump(0.1, 2.0, wheels, speed=10.0)
    >>> print(round(float(event.rate([0.05])[0, 0]), 4), round(math.pi * 0.1 * 10.0 / 2.0, 4), "m/s")
    1.5708 1.5708 m/s
    """
    return _event("bump", height, positive("length", length, "m"), positions, speed, start, side, down)


def speed_hump(positions, speed: float, height: float = 0.075, length: float = 3.7, start: float = 0.0,
               side: str = "both") -> RoadEvent:
    """A sinusoidal speed hump (UK DfT Traffic Advisory Leaflet 9/98): a haversine bump, 75 mm by 3.7 m.

    Parameters
    ----------
    positions, speed, start, side
        As in :func:`step`.
    height : float, optional
        m (the leaflet's 75 mm by default).
    length : float, optional
        m along the road (3.7 m by default).

    Returns
    -------
    RoadEvent
        A ``"bump"`` event.

    Examples
    --------
    >>> from fullcar.road import speed_hump
    >>> event = speed_hump([[1.2, 0.8], [-1.7, 0.8]], speed=30 / 3.6)
    >>> event.kind, event.height, event.length
    ('bump', 0.075, 3.7)
    """
    return bump(height, length, positions, speed, start, side)


def pothole(depth: float, length: float, positions, speed: float, start: float = 0.0,
            side: str = "both") -> RoadEvent:
    """A sharp-edged pothole: the road falls by ``depth`` (m) for ``length`` (m), two ideal steps.

    Parameters
    ----------
    depth : float
        d, m (> 0).
    length : float
        ℓ, m (> 0) along the road.
    positions, speed, start, side
        As in :func:`step`.

    Returns
    -------
    RoadEvent
        A ``"pothole"`` event: a step down at each wheel's arrival, back up ℓ/v later.

    Examples
    --------
    >>> from fullcar.road import pothole
    >>> event = pothole(0.05, 0.5, [[1.2, 0.8], [-1.7, 0.8]], speed=10.0)
    >>> [(round(t, 2), i, h) for t, i, h in event.jumps()]
    [(0.0, 0, -0.05), (0.05, 0, 0.05), (0.29, 1, -0.05), (0.34, 1, 0.05)]
    >>> (event.displacement([0.02, 0.06]) + 0.0).tolist()
    [[-0.05, 0.0], [0.0, 0.0]]
    """
    return _event("pothole", depth, positive("length", length, "m"), positions, speed, start, side, True)
