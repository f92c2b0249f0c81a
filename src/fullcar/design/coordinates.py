"""Road-relative coordinates and the kinematic map between two models of one car.

A car on a road that has risen by r under its wheels comes to rest at the
static configuration q = X_q r, X_q = K⁻¹ K_r (the road's static response).
Measured from there, the state e = x − X r, X = [X_q; 0], obeys

    ė = A e + B u + (G_v − X) ṙ,

because A X + G_r = 0: only the road's *rate* drives it. A gain on e is a gain
on quantities a car can measure: e_q = K⁻¹ Wᵀ diag(k) Δ, with Δ = W q + E r
the element extensions (suspension travel, tyre deflection, seat cushion
deflection), and e_v = q̇, the absolute velocities (integrated accelerometers).

Two models of one car (a 7-DOF design model and the 8-DOF plant) share the
elements between wheels, body and road. :func:`kinematic_map` finds the
coordinates of one that give the same extension of every shared element as
the other, q_design = P q_plant. This is the rigid-body transformation of the
points where the elements attach (the design model's body heave is measured
at its own centre of mass, the plant's at another), not a match of names.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from fullcar.errors import InputError

__all__ = ["static_road_response", "deflection_gain", "kinematic_map", "KinematicMap"]


def static_road_response(vehicle) -> np.ndarray:
    """X (2n, r): the state at rest on a road raised by a unit displacement under each road input.

    Columns in m (or rad) per m of road; the velocity rows are zero.

    Parameters
    ----------
    vehicle : Vehicle
        The model (n coordinates, r displacement road inputs).

    Returns
    -------
    ndarray, shape (2n, r)
        X = [K⁻¹ K_r; 0]: the static configuration per m of road under each input.

    Examples
    --------
    A quarter car on a road raised by 1 m rises by 1 m, body and wheel alike:

    >>> from fullcar.design import static_road_response
    >>> from fullcar.vehicle import Vehicle
    >>> static_road_response(Vehicle("quarter2")).ravel().round(12).tolist()
    [1.0, 1.0, 0.0, 0.0]
    """
    _, _, K, _, K_r, _ = vehicle.second_order()
    n = K.shape[0]
    X = np.zeros((2 * n, K_r.shape[1]))
    X[:n] = np.linalg.solve(K, K_r)
    return X


def deflection_gain(vehicle, gain: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K_Δ, K_v): the gain ``gain`` (m, 2n) on e = x − X r written as u = −K_Δ Δ − K_v q̇.

    Δ are the extensions of the vehicle's ``ELEMENTS`` (m), q̇ the coordinate rates.

    Parameters
    ----------
    vehicle : Vehicle
        The model the gain acts on (n coordinates).
    gain : ndarray, shape (m, 2n)
        A gain on e = x − X r, e.g. :attr:`Controller.vehicle_gain`.

    Returns
    -------
    K_delta : ndarray, shape (m, elements)
        Gain on the element extensions, N/m.
    K_v : ndarray, shape (m, n)
        Gain on the coordinate rates, N·s/m (N·s/rad for rotations).

    Examples
    --------
    The same force from deflections as from the coordinates they follow from:

    >>> import numpy as np
    >>> from fullcar.design import Scheme, deflection_gain, design
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> controller = design(car, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0))
    >>> K_delta, K_v = deflection_gain(car, controller.vehicle_gain)
    >>> car.module.ELEMENTS, K_delta.shape, K_v.shape
    (('suspension', 'tyre'), (1, 2), (1, 2))
    >>> q = np.array([0.01, 0.002])  # m: body and wheel heave
    >>> W = car.module.element_kinematics(car.params).W  # Δ = W q on a flat road
    >>> bool(np.allclose(K_delta @ W @ q, controller.vehicle_gain[:, :2] @ q))
    True
    """
    W, _, k, _ = vehicle.module.element_kinematics(vehicle.params)
    _, _, K, _, _, _ = vehicle.second_order()
    n = K.shape[0]
    K_delta = gain[:, :n] @ np.linalg.solve(K, W.T * k)
    return K_delta, gain[:, n:2 * n].copy()


class KinematicMap(NamedTuple):
    """q_design = P q_plant (and the same for rates), from the shared elements.

    Made by :func:`kinematic_map`.

    Attributes
    ----------
    P : ndarray, shape (n_design, n_plant)
        The map of coordinates (and of their rates).
    elements : tuple of str
        The elements both models share, whose extensions P preserves.
    residual : float
        max |W_design P − W_plant| over the shared elements (m per unit coordinate).

    Examples
    --------
    A model maps onto itself by the identity:

    >>> import numpy as np
    >>> from fullcar.design import kinematic_map
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> mapping = kinematic_map(car, car)
    >>> bool(np.allclose(mapping.P, np.eye(2))), mapping.elements
    (True, ('suspension', 'tyre'))
    """

    P: np.ndarray
    elements: tuple
    residual: float


def kinematic_map(design, plant, tolerance: float = 1e-9) -> KinematicMap:
    """The coordinates of ``design`` that reproduce the plant's element extensions.

    Parameters
    ----------
    design, plant : Vehicle
        Two models of one car. Every element of ``design`` must exist in
        ``plant`` with the same role; the road inputs and actuators must be
        the same ones. Elements only the plant has (a seat cushion) are
        internal to it and do not enter the map.
    tolerance : float
        Largest allowed residual of the map, relative to the largest entry of W.

    Returns
    -------
    KinematicMap
        P solves W_design P = W_plant[shared] exactly (least squares, checked):
        every shared extension, and so every suspension travel, tyre
        deflection and static road response, is the same in both models.

    Raises
    ------
    InputError
        The models do not share the design model's elements, actuators and
        road inputs, or their geometries differ.

    Examples
    --------
    The 7-DOF design model (seat lumped into the body) onto the 8-DOF car:
    the body heave at the design model's centre of mass is the plant's heave
    plus 0.016 m per rad of the plant's pitch ``y7`` (the two centres of mass
    differ by the seat and driver), and the seat coordinate ``y8`` does not
    enter.

    >>> from fullcar.design import kinematic_map
    >>> from fullcar.vehicle import Vehicle
    >>> mapping = kinematic_map(Vehicle("full7", seat="lump"), Vehicle("full8"))
    >>> mapping.P.shape, len(mapping.elements), mapping.residual < 1e-12
    ((7, 8), 8, True)
    >>> round(float(mapping.P[4, 6]), 3), float(abs(mapping.P[:, 7]).max()) < 1e-12
    (0.016, True)
    """
    dm, pm = design.module, plant.module
    rows = _shared_rows(dm, pm)
    W_d, E_d, _, _ = dm.element_kinematics(design.params)
    W_p, E_p, _, _ = pm.element_kinematics(plant.params)
    W_s, E_s = W_p[rows], E_p[rows]
    if not np.array_equal(E_d, E_s):
        raise InputError(f"plant: the shared elements meet the road differently in {design.model} and {plant.model}")
    P, residual = _solve_map(W_d.shape, W_s.shape, W_d.tobytes(), W_s.tobytes(), float(tolerance),
                             design.model, plant.model)
    return KinematicMap(P, tuple(dm.ELEMENTS), residual)


@functools.lru_cache(maxsize=64)
def _shared_rows(dm, pm) -> list[int]:
    """Rows of the plant's elements that the design model's are, after checking that the two models match."""
    missing = [e for e in dm.ELEMENTS if e not in pm.ELEMENTS]
    if missing:
        raise InputError(f"plant: {pm.MODEL} lacks the design model's element(s) {', '.join(missing)}")
    wrong_role = [e for e in dm.ELEMENTS if dm.ELEMENT_ROLES[e] != pm.ELEMENT_ROLES[e]
                  or dm.ELEMENT_FORCES[e] != pm.ELEMENT_FORCES[e]]
    if wrong_role:
        raise InputError(f"plant: element(s) {', '.join(wrong_role)} differ in role or actuator between "
                         f"{dm.MODEL} and {pm.MODEL}")
    if tuple(dm.INPUTS) != tuple(pm.INPUTS) or tuple(dm.ROAD_INPUTS) != tuple(pm.ROAD_INPUTS):
        raise InputError(f"plant: {pm.MODEL} has actuators {pm.INPUTS} and road inputs {pm.ROAD_INPUTS[:len(pm.ROAD_INPUTS) // 2]}; "
                         f"the design model {dm.MODEL} has {dm.INPUTS} and {dm.ROAD_INPUTS[:len(dm.ROAD_INPUTS) // 2]}")
    return [pm.ELEMENTS.index(e) for e in dm.ELEMENTS]


@functools.lru_cache(maxsize=256)
def _solve_map(shape_d, shape_s, data_d: bytes, data_s: bytes, tolerance: float, design: str, plant: str):
    """(P, residual) from the element matrices given by their bytes: a sweep's cases mostly share the geometry."""
    W_d = np.frombuffer(data_d).reshape(shape_d)
    W_s = np.frombuffer(data_s).reshape(shape_s)
    P, _, rank, _ = np.linalg.lstsq(W_d, W_s, rcond=None)
    if rank < W_d.shape[1]:
        raise InputError(f"design: the elements of {design} do not fix all its coordinates; no map exists")
    residual = float(np.abs(W_d @ P - W_s).max())
    scale = max(float(np.abs(W_s).max()), 1.0)
    if residual > tolerance * scale:
        raise InputError(f"plant: no coordinates of {design} reproduce {plant}'s element extensions "
                         f"(residual {residual:.3g}); the geometries differ")
    P.flags.writeable = False  # cached: shared by every caller
    return P, residual
