"""Semi-active damper laws from schemes: skyhook, groundhook, hybrid and clipped-optimal.

Each law is the force each corner's damper is asked for, pushing the
suspension's ends apart (the actuator's sign), linear in the plant's state
and the road (a :class:`fullcar.analysis.nonlinear.DamperLaw`); the damper
gives the nearest force it can, between −c_min v and −c_max v at extension
rate v (:func:`fullcar.analysis.nonlinear.simulate_limits` clips it, exactly,
as a piecewise-affine force). With v_b the body's vertical velocity over the
corner (the suspension's extension rate plus the wheel's velocity) and v_w
the wheel's:

* skyhook: p* = −c_sky v_b;
* groundhook: p* = c_ground v_w (the wheel is pushed against its velocity);
* hybrid: p* = mix·(−c_sky v_b) + (1 − mix)·c_ground v_w;
* clipped-optimal: p* = −c v + u_LQ, the passive damper's force plus the LQ
  force of the scheme's index (:func:`fullcar.design.design` with an ideal
  actuator and no road model), so that an unclipped damper would be the LQ
  active car.

Corners, wheels and actuators are read from the model's ``CORNERS`` metadata.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fullcar.analysis.nonlinear import DamperLaw
from fullcar.errors import InputError

from .scheme import Scheme, load_scheme
from .synthesis import design

__all__ = ["semi_active_law"]


def semi_active_law(vehicle, scheme: Scheme | str, *, speed: float = 20.0) -> DamperLaw:
    """The damper law of a semi-active scheme on ``vehicle`` (a passive car).

    Parameters
    ----------
    vehicle : Vehicle
        The car whose dampers are driven.
    scheme : Scheme or str
        A semi-active scheme, its shipped name (``fullcar.design.scheme_names("semi-active")``) or file.
    speed : float, optional
        m/s, for the clipped-optimal law's LQ design.

    Returns
    -------
    DamperLaw
        Gains (corners, nx) on the states and (corners, 2r) on the road, N per unit.

    Raises
    ------
    InputError
        A scheme that is not semi-active, or a model with no corners.

    Examples
    --------
    Skyhook asks the front-left damper for −2500 N·s/m times the body's
    velocity over that corner:

    >>> from fullcar.design import semi_active_law
    >>> from fullcar.vehicle import Vehicle
    >>> law = semi_active_law(Vehicle("quarter2"), "skyhook")
    >>> law.label, law.gain.tolist()
    ('skyhook', [[0.0, 0.0, -2500.0, 0.0]])
    """
    scheme = scheme if isinstance(scheme, Scheme) else load_scheme(scheme)
    if scheme.semi_active is None:
        raise InputError(f"scheme: {scheme.name!r} is an active scheme (use fullcar.design.design); a semi-active "
                         'one has kind = "semi-active"')
    module = vehicle.module
    if not module.CORNERS:
        raise InputError(f"vehicle: {module.MODEL} has no corners (CORNERS metadata) to put dampers in")
    law = scheme.semi_active
    W, E, _, c = module.element_kinematics(vehicle.params)
    nq = len(module.COORDINATES)
    nx, nw = 2 * nq, len(vehicle.road_inputs)
    gain, gain_w = np.zeros((len(module.CORNERS), nx)), np.zeros((len(module.CORNERS), nw))
    lq = None
    if law.law == "clipped-optimal":
        active = replace(scheme, semi_active=None, variant="independent", time_constant=0.0, force_limit=0.0)
        parts = design(vehicle, active, speed=speed).close(vehicle).loop_matrices(())
        lq = (parts.K[:, :nx], parts.K_w)
    for j, corner in enumerate(module.CORNERS):
        es = module.ELEMENTS.index(corner["suspension"])
        rate = np.concatenate([np.zeros(nq), W[es]])
        wheel = np.zeros(nx)
        wheel[nq + module.COORDINATES.index(corner["wheel"])] = 1.0
        if lq is None:
            gain[j] = -law.mix * law.sky * (rate + wheel) + (1 - law.mix) * law.ground * wheel
        else:
            u = list(vehicle.inputs).index(corner["actuator"])
            gain[j] = -c[es] * rate - lq[0][u]
            gain_w[j] = -lq[1][u]
    return DamperLaw(gain, gain_w, scheme.name)
