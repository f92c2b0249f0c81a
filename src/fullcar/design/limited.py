"""Passive, semi-active and active cars side by side with the car's limits: one table of rides and events.

Every case runs on the same road: the same random realisation (one seed)
and the same event, with and without the limits of :mod:`fullcar.limits`.
"Without limits" is the linear car for passive and active cases (stops
removed, a tyre that also pulls, the model's linear dampers, ideal
actuators); a semi-active damper keeps its damping range, which is what
makes it semi-active. The signals come from the model's metadata: the
seat's coordinate (``SEATS``, else the first corner's body heave) and the
body's heave, with ISO 2631-1 Wk weighting (the standard's seat-surface
vertical weighting; wheel accelerations are not rated).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fullcar.analysis.nonlinear import DamperLaw, simulate_limits, simulate_road_limits
from fullcar.comfort import vibration_metrics
from fullcar.limits import Limits, no_limits
from fullcar.road import RoadEvent, RoadSpectrum

__all__ = ["limited_comparison", "occupant_coordinates", "table_flags"]


def occupant_coordinates(vehicle) -> tuple[str, str]:
    """(seat coordinate, body heave coordinate) from the metadata: the first seat, else the body's heave.

    Parameters
    ----------
    vehicle : Vehicle
        The model.

    Returns
    -------
    tuple of str
        The seat's coordinate (the body's heave without a seat) and the first corner's body's heave.

    Examples
    --------
    >>> from fullcar.design.limited import occupant_coordinates
    >>> from fullcar.vehicle import Vehicle
    >>> occupant_coordinates(Vehicle("full8")), occupant_coordinates(Vehicle("quarter2"))
    (('y8', 'y5'), ('z_s', 'z_s'))
    """
    module = vehicle.module
    body = module.CORNERS[0]["body"]
    heave = module.BODIES[body]["heave"]
    return (module.SEATS[0]["coordinate"] if module.SEATS else heave), heave


def _row(response, seat: str, body: str, fs: float | None, skip: float, prefix: str) -> dict:
    keep = response.time >= skip
    names = list(response.outputs)
    out = {}
    if fs is not None:
        for label, q in (("seat", seat), ("body", body)):
            x = response.values[:, keep, names.index(f"{q}_ddot")]
            out[f"{prefix}{label} a_w Wk [m/s^2]"] = float(np.mean([vibration_metrics(xi, fs, "Wk").rms for xi in x]))
    else:
        out[f"{prefix}peak seat [m/s^2]"] = float(np.abs(response.values[:, keep, names.index(f"{seat}_ddot")]).max())
    summary = response.summary(skip)
    out[f"{prefix}travel peak [m]"] = summary["travel_peak_m"]
    out[f"{prefix}min tyre load [N]"] = summary["min_tyre_load_N"]
    out[f"{prefix}time off ground [s]"] = summary["time_off_ground_s"]
    out[f"{prefix}actuator mean power max [W]"] = max(summary["actuator_mean_power_W"])
    out[f"{prefix}actuator peak power max [W]"] = max(summary["actuator_peak_power_W"])
    out[f"{prefix}damper power total [W]"] = float(sum(summary["damper_mean_power_W"]))
    if "actuator_energy_per_km_J" in summary:
        out[f"{prefix}actuator energy [kJ/km]"] = summary["actuator_energy_per_km_J"] / 1000.0
    return out


def limited_comparison(plant, cases: Mapping[str, object], limits: Limits, *, spectrum: RoadSpectrum,
                       speed: float, duration: float, event: RoadEvent, event_time, fs: float = 1000.0,
                       seed: int = 1, skip: float = 2.0) -> list[dict]:
    """One row per case and per limits ("none", the given): random-road comfort and peaks, event peaks, power.

    Parameters
    ----------
    plant : Vehicle
        The car (the passive case and the plant of every loop and law).
    cases : mapping of str to Vehicle, ClosedLoop or DamperLaw
        Label → the passive car, a closed loop on ``plant``, or a semi-active law for ``plant``.
    limits : Limits
        The car's limits.
    spectrum, speed, duration, fs, seed
        The random road (ISO 8608), m/s, s, Hz; the same realisation for every case.
    event, event_time
        A road event and its sample times, s.
    skip : float, optional
        Seconds of the random road left out of its metrics.

    Returns
    -------
    list of dict
        Keys ``case``, ``limits`` and values whose names carry their units
        (random road: ``seat a_w Wk [m/s^2]``, ``travel peak [m]``, ...; event: ``step ...``).

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import semi_active_law
    >>> from fullcar.design.limited import limited_comparison
    >>> from fullcar.limits import default_limits
    >>> from fullcar.road import RoadSpectrum, step
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> rows = limited_comparison(car, {"passive": car, "skyhook": semi_active_law(car, "skyhook")},
    ...                           default_limits(car), spectrum=RoadSpectrum.from_class("C"), speed=20.0,
    ...                           duration=4.0, fs=200.0, event=step(0.05, car.road_input_positions(), 20.0),
    ...                           event_time=np.linspace(0.0, 1.0, 201), skip=1.0)
    >>> [(r["case"], r["limits"]) for r in rows]
    [('passive', 'none'), ('passive', 'default car [limits]'), ('skyhook', 'none'), ('skyhook', 'default car [limits]')]
    >>> bool(rows[3]["seat a_w Wk [m/s^2]"] < rows[1]["seat a_w Wk [m/s^2]"])
    True
    """
    if not 0 <= skip < duration:
        from fullcar.errors import InputError

        raise InputError(f"skip: must be in [0, duration = {duration:g}) s, got {skip!r}")
    seat, body = occupant_coordinates(plant)
    rows = []
    for label, case in cases.items():
        law = case if isinstance(case, DamperLaw) else None
        system = plant if law is not None else case
        for name, lim in (("none", _free(plant, limits, law)), (limits.source or "limits", limits)):
            ride = simulate_road_limits(system, spectrum, speed, duration, lim, fs=fs, seed=seed, semi_active=law)
            hit = simulate_limits(system, event, event_time, lim, semi_active=law, speed=speed)
            row = {"case": label, "limits": name}
            row.update(_row(ride, seat, body, fs, skip, ""))
            row.update(_row(hit, seat, body, None, 0.0, f"{event.kind} "))
            rows.append(row)
    return rows


def _free(plant, limits: Limits, law) -> Limits:
    """No limits; a semi-active damper keeps its damping range."""
    free = no_limits(plant)
    if law is None:
        return free
    return Limits(tuple(type(c)(damping_range=lim.damping_range) for c, lim in zip(free.corners, limits.corners)),
                  "none")


def table_flags(rows: list[dict], limits: Limits) -> list[dict]:
    """Each comparison row (:class:`fullcar.design.evaluate.ComparisonTable`) with its validity flags added.

    From the row's own exact values: the Gaussian share of time a tyre is off the road,
    ½ erfc(1 / (ρ√2)) with ρ the largest "tyre load rms / static" ratio, and at a stop,
    ½ erfc(c / (σ√2)) with σ the largest travel RMS and c the smallest clearance; and the step's peak
    travel against that clearance.

    Parameters
    ----------
    rows : list of dict
        The table's rows; changed in place and returned.
    limits : Limits
        The car's limits.

    Returns
    -------
    list of dict
        The rows, with ``P(lift-off) [-]``, ``P(stop) [-]`` and ``step travel / clearance [-]``.

    Examples
    --------
    >>> from fullcar.design.limited import table_flags
    >>> from fullcar.limits import CornerLimits, Limits
    >>> row = {"tyre load rms / static max [-]": 0.25, "travel rms max [m]": 0.02, "step peak travel [m]": 0.06}
    >>> flags = table_flags([row], Limits((CornerLimits(bump_clearance=0.08, rebound_clearance=0.1),)))[0]
    >>> f"{flags['P(lift-off) [-]']:.2e}", f"{flags['P(stop) [-]']:.2e}", flags["step travel / clearance [-]"]
    ('3.17e-05', '3.17e-05', 0.75)
    """
    from scipy.special import erfc

    clearance = min(min(c.bump_clearance, c.rebound_clearance) for c in limits.corners)
    for row in rows:
        ratio, sigma = row.get("tyre load rms / static max [-]"), row.get("travel rms max [m]")
        if ratio is not None:
            row["P(lift-off) [-]"] = float(0.5 * erfc(1.0 / (ratio * np.sqrt(2.0)))) if ratio > 0 else 0.0
        if sigma is not None:
            row["P(stop) [-]"] = float(0.5 * erfc(clearance / (sigma * np.sqrt(2.0)))) if sigma > 0 else 0.0
        if "step peak travel [m]" in row:
            row["step travel / clearance [-]"] = float(row["step peak travel [m]"] / clearance)
    return rows
