"""Where a linear result stops describing the car: its travels against the stops, its tyre loads against zero.

A linear response is valid while every tyre pushes (total load = static +
dynamic > 0), every travel stays between the stops and every actuator
command within its limit (:mod:`fullcar.limits`). For an event the response
is exact, so the flags are its extremes (:func:`event_flags`). For a
stationary random road every signal is Gaussian with zero mean, so the share
of time beyond a level a is P = ½ erfc(a / (σ√2)) on one side
(:func:`gaussian_flags`): lift-off below −N₀, the bump stop below −b, the
rebound stop above r, the actuator beyond ±L (both sides).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

__all__ = ["actuator_flags", "event_flags", "gaussian_flags"]


def _beyond(level: float, sigma: float) -> float:
    """P(y > level) for zero-mean Gaussian y of deviation sigma (0 for an infinite level)."""
    if not math.isfinite(level):
        return 0.0
    if sigma <= 0:
        return float(level < 0)
    return float(0.5 * special.erfc(level / (sigma * math.sqrt(2.0))))


def gaussian_flags(limits, static_load, travel_rms, load_rms, command_rms=None) -> dict:
    """Gaussian probabilities of leaving the linear model on a random road, the worst corner of each.

    Parameters
    ----------
    limits : Limits
        The car's limits, one per corner.
    static_load : array_like (corners,)
        Static tyre loads, N.
    travel_rms, load_rms : array_like (corners,)
        RMS suspension travel (m) and dynamic tyre load (N) of each corner.
    command_rms : array_like (corners,), optional
        RMS actuator command, N.

    Returns
    -------
    dict
        ``P_lift_off``, ``P_bump_stop``, ``P_rebound_stop`` and, with commands, ``P_actuator_limit``
        (each the largest over corners, the share of time), and ``valid`` (all below 1e-3).

    Examples
    --------
    A tyre whose dynamic load has σ = N₀/3 is off the road 0.13 % of the time:

    >>> from fullcar.analysis.validity import gaussian_flags
    >>> from fullcar.limits import CornerLimits, Limits
    >>> flags = gaussian_flags(Limits((CornerLimits(),)), [3000.0], [0.01], [1000.0])
    >>> round(flags["P_lift_off"], 5), flags["P_bump_stop"], flags["valid"]
    (0.00135, 0.0, False)
    """
    corners = limits.corners
    out = {"P_lift_off": max(_beyond(n0, s) for n0, s in zip(static_load, load_rms)),
           "P_bump_stop": max(_beyond(c.bump_clearance, s) for c, s in zip(corners, travel_rms)),
           "P_rebound_stop": max(_beyond(c.rebound_clearance, s) for c, s in zip(corners, travel_rms))}
    if command_rms is not None:
        out["P_actuator_limit"] = max(2 * _beyond(c.force_limit, s) for c, s in zip(corners, command_rms))
    out["valid"] = bool(max(out.values()) < 1e-3)
    return out


def event_flags(limits, static_load, travel, dynamic_load, command=None) -> dict:
    """The extremes of an exact event response against the limits.

    Parameters
    ----------
    limits : Limits
        The car's limits.
    static_load : array_like (corners,)
        N.
    travel, dynamic_load : array_like (N, corners)
        Suspension travel (m) and dynamic tyre load (N) at the samples.
    command : array_like (N, corners), optional
        Actuator commands, N.

    Returns
    -------
    dict
        ``min_tyre_load_N`` (total), ``lift_off``, ``travel_peak_m``, ``bump_margin_m`` and
        ``rebound_margin_m`` (clearance left, negative once a stop is reached), ``reaches_stop``,
        ``force_peak_N`` and ``saturates`` with commands, and ``valid``.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis.validity import event_flags
    >>> from fullcar.limits import CornerLimits, Limits
    >>> flags = event_flags(Limits((CornerLimits(bump_clearance=0.08),)), [3000.0],
    ...                     np.array([[0.0], [-0.09]]), np.array([[0.0], [-3100.0]]))
    >>> flags["min_tyre_load_N"], flags["lift_off"], round(flags["bump_margin_m"], 3), flags["valid"]
    (-100.0, True, -0.01, False)
    """
    travel, dynamic = np.atleast_2d(travel), np.atleast_2d(dynamic_load)
    total = dynamic + np.asarray(static_load, float)[None]
    bump = min(c.bump_clearance + travel[:, j].min() for j, c in enumerate(limits.corners))
    rebound = min(c.rebound_clearance - travel[:, j].max() for j, c in enumerate(limits.corners))
    out = {"min_tyre_load_N": float(total.min()), "lift_off": bool(total.min() < 0),
           "travel_peak_m": float(np.abs(travel).max()), "bump_margin_m": float(bump),
           "rebound_margin_m": float(rebound), "reaches_stop": bool(bump < 0 or rebound < 0)}
    if command is not None:
        command = np.atleast_2d(command)
        out["force_peak_N"] = float(np.abs(command).max())
        out["saturates"] = bool(any(np.abs(command[:, j]).max() > c.force_limit for j, c in enumerate(limits.corners)))
    out["valid"] = not (out["lift_off"] or out["reaches_stop"] or out.get("saturates", False))
    return out


def actuator_flags(system, limits) -> dict:
    """Whether a loop assumes a faster actuator than the car's (``actuator_bandwidth`` of the limits).

    The loop's actuator bandwidth is 1/(2πτ) of its first-order lag τ, read off the loop's matrices (a
    command that enters only an actuator-force state); an ideal actuator has an infinite one.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        The system (a passive car has no actuator).
    limits : Limits
        The car's limits.

    Returns
    -------
    dict
        ``loop_bandwidth_Hz`` (per command, None for an ideal actuator; empty for a passive car),
        ``limit_bandwidth_Hz`` (the smallest corner's) and ``too_fast`` (True when the loop assumes more
        than the limit).

    Examples
    --------
    >>> from fullcar.analysis.validity import actuator_flags
    >>> from fullcar.design import Scheme, design
    >>> from fullcar.limits import default_limits
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> loop = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0)).close(car)  # an ideal actuator
    >>> flags = actuator_flags(loop, default_limits(car))
    >>> flags["loop_bandwidth_Hz"], flags["limit_bandwidth_Hz"], flags["too_fast"]
    ([None], 16.0, True)
    """
    parts = system.loop_matrices(())
    limit = min(c.bandwidth for c in limits.corners)
    if parts is None:
        return {"loop_bandwidth_Hz": [], "limit_bandwidth_Hz": limit, "too_fast": False}
    nx = len(system.plant.states)
    bands = []
    for u in range(parts.B.shape[1]):
        column = parts.B[:, u]
        lagged = not np.any(column[:nx])
        bands.append(float(column[np.flatnonzero(column)[0]] / (2 * math.pi)) if lagged else None)
    fastest = max(math.inf if b is None else b for b in bands)
    return {"loop_bandwidth_Hz": bands, "limit_bandwidth_Hz": limit, "too_fast": bool(fastest > limit)}
