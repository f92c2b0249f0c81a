"""Robustness of an output-feedback loop: margins at the plant input, and the nominal controller on perturbed cars.

Margins at the plant input (:func:`fullcar.design.estimation.input_margins`,
σ_min(I + L) with the estimator keeping its own command): LQ's α ≥ 1 does
not carry over to LQG; loop-transfer recovery (``recovery`` of
:func:`~fullcar.design.lqg`) brings it back where the plant allows.

Perturbed cars (:func:`perturbed_cars`), read from the model's metadata (the
bodies' mass and inertia parameters, the tyres' stiffness parameters):
body mass ±20 % (its inertias with it), a 150 kg driver at the driver's seat
(or at the body's centre of mass when the model has no seat mount; the
centre of mass is not moved), unsprung masses +30 %, tyre stiffness −20 %.
"""

from __future__ import annotations

import math

from fullcar.errors import InputError

__all__ = ["perturbed_cars", "robustness_table", "DRIVER_MASS"]

#: Mass of the driver added in :func:`perturbed_cars`, kg.
DRIVER_MASS = 150.0


def perturbed_cars(vehicle) -> dict:
    """The perturbed cars of the module docstring, by label, from ``vehicle``'s parameters.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal car.

    Returns
    -------
    dict of str to Vehicle
        ``"nominal"`` first, then one car per perturbation.

    Examples
    --------
    >>> from fullcar.design.robustness import perturbed_cars
    >>> from fullcar.vehicle import Vehicle
    >>> cars = perturbed_cars(Vehicle("full7"))
    >>> list(cars)
    ['nominal', 'body mass -20 %', 'body mass +20 %', '150 kg driver', 'unsprung mass +30 %', 'tyre stiffness -20 %']
    >>> round(cars["150 kg driver"].params["m5"] - cars["nominal"].params["m5"], 6)
    150.0
    """
    from fullcar.vehicle import Vehicle

    module = vehicle.module
    params = dict(vehicle.params)
    carried = {info.get("carrier") for info in getattr(module, "SEATS", ())}
    wheel_bodies = {corner["wheel_body"] for corner in getattr(module, "CORNERS", ())}
    bodies = [b for b in module.BODIES if b not in wheel_bodies and b not in
              {s["body"] for s in getattr(module, "SEATS", ())}]
    body = next((b for b in bodies if b in carried), bodies[0]) if bodies else None
    if body is None or not wheel_bodies:
        raise InputError(f"vehicle: {vehicle.model} has no sprung body and wheels in its metadata to perturb")
    info = module.BODIES[body]
    inertias = [info[k] for k in ("roll_inertia", "pitch_inertia") if info.get(k)]

    def scaled(keys, factor):
        return {**params, **{k: params[k] * factor for k in keys}}

    cars = {"nominal": vehicle}
    for sign in (-1, 1):
        cars[f"body mass {sign * 20:+d} %"] = Vehicle(module, scaled([info["mass"]] + inertias, 1 + 0.2 * sign))
    driver = dict(params)
    driver[info["mass"]] += DRIVER_MASS
    mount = next((s["mount"] for s in getattr(module, "SEATS", ()) if s["carrier"] == body), None)
    if mount is not None:
        x, y, _ = module.point_positions(vehicle.params)[list(module.POINTS).index(mount)]
        if info.get("roll_inertia"):
            driver[info["roll_inertia"]] += DRIVER_MASS * y**2
        if info.get("pitch_inertia"):
            driver[info["pitch_inertia"]] += DRIVER_MASS * x**2
    cars[f"{DRIVER_MASS:g} kg driver"] = Vehicle(module, driver)
    cars["unsprung mass +30 %"] = Vehicle(module, scaled([module.BODIES[w]["mass"] for w in sorted(wheel_bodies)], 1.3))
    tyres = [module.ELEMENT_PARAMETERS[e]["stiffness"] for e in module.ELEMENTS if module.ELEMENT_ROLES[e] == "tyre"]
    cars["tyre stiffness -20 %"] = Vehicle(module, scaled([k for k in tyres if k], 0.8))
    return cars


def robustness_table(controllers: dict, vehicle, *, spectrum=None, speed: float = 20.0, f=None) -> list[dict]:
    """Each nominal controller on each perturbed car: stability and the comfort ratio against the passive car.

    Parameters
    ----------
    controllers : dict of str to Controller or OutputFeedback
        Designed on the nominal car, by label.
    vehicle : Vehicle
        The nominal car (the perturbations are :func:`perturbed_cars`).
    spectrum : RoadSpectrum, optional
        Default ISO 8608 class C.
    speed : float
        m/s.
    f : array_like, optional
        Frequency grid of the comfort measure, Hz (default :func:`~fullcar.design.estimation_cost.ride_measures`'s).

    Returns
    -------
    list of dict
        One row per car and controller: ``car``, ``controller``,
        ``max pole real [1/s]``, ``stable``, ``comfort ratio [-]`` (the
        body-acceleration measure of :func:`~fullcar.design.estimation_cost.ride_measures`
        over the passive car's), ``sigma_min(I+L) [-]``.

    Examples
    --------
    >>> from fullcar.design import lqg
    >>> from fullcar.design.robustness import robustness_table
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("full7")
    >>> rows = robustness_table({"LQG": lqg(car, "li-chen", "production")}, car)
    >>> all(row["stable"] for row in rows), len(rows)
    (True, 6)
    """
    from .estimation import input_margins
    from .estimation_cost import ride_measures
    from .evaluate import margins

    rows = []
    for label, car in perturbed_cars(vehicle).items():
        passive = ride_measures(car, spectrum=spectrum, speed=speed, f=f)
        for name, controller in controllers.items():
            loop = controller.close(car)
            poles = loop.poles()
            worst = float(poles.real.max())
            row = {"car": label, "controller": name, "max pole real [1/s]": worst, "stable": worst < 0}
            if worst < 0:
                measures = ride_measures(loop, spectrum=spectrum, speed=speed, f=f)
                row["comfort ratio [-]"] = measures["comfort [m/s^2]"] / passive["comfort [m/s^2]"]
                row["sigma_min(I+L) [-]"] = (input_margins(loop) if hasattr(controller, "B_e")
                                             else margins(loop))["sigma_min"]
            else:
                row["comfort ratio [-]"] = row["sigma_min(I+L) [-]"] = math.nan
            rows.append(row)
    return rows
