"""road_event_response on a Vehicle or a closed loop (fullcar.analysis.events).

References: the generated model's own road-displacement realisation (the
original module/params call) with the same gain; scipy.signal.lsim of the
road-displacement system on a fine grid for a smooth bump.
"""

import numpy as np
import pytest
from scipy import signal

from analysis_loops import LqrLoop
from fullcar import road
from fullcar.errors import InputError
from fullcar.analysis.events import road_event_response
from fullcar.vehicle import Vehicle


def test_vehicle_call_equals_the_module_call():
    car = Vehicle("full8")
    event = road.step(0.04, car.road_input_positions(), speed=15.0, start=0.05)
    t = np.linspace(0.0, 1.0, 201)
    old = road_event_response(car.module, car.params, event, t)
    new = road_event_response(car, event, t, outputs="all")
    np.testing.assert_allclose(new.values, old.values, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(new.states, old.states, rtol=1e-12, atol=1e-14)
    assert new.outputs == old.outputs and new.impulses == old.impulses and new.units[0] == "m/s^2"


def test_closed_loop_call_equals_the_gain_call():
    car = Vehicle("quarter2")
    loop = LqrLoop(car, q_scale=1e2, r_scale=1e-4)
    event = road.bump(0.05, 2.0, car.road_input_positions(), speed=10.0, start=0.1)
    t = np.linspace(0.0, 1.5, 301)
    old = road_event_response(car.module, car.params, event, t, gain=loop.K, law="absolute")  # LqrLoop: u = −Kx
    new = road_event_response(loop, event, t, outputs=list(car.outputs))
    np.testing.assert_allclose(new.values, old.values, rtol=1e-10, atol=1e-12 * np.abs(old.values).max())


def test_smooth_bump_equals_lsim_on_a_fine_grid():
    car = Vehicle("quarter2")
    event = road.bump(0.05, 1.0, car.road_input_positions(), speed=10.0, start=0.02)
    t = np.linspace(0.0, 0.5, 50001)
    res = road_event_response(car, event, t, outputs=["z_s_ddot", "suspension_travel"])
    rm = car.road_matrices(["z_s_ddot", "suspension_travel"])
    E = rm.G[:, 1:]
    plant = signal.StateSpace(rm.A, rm.A @ E + rm.G[:, :1], rm.C, rm.C @ E + rm.D[:, :1])
    reference = signal.lsim(plant, event.displacement(t), t, interp=True)[1]
    # lsim's first-order hold of the haversine differs by O(dt²) = 1e-10 of its curvature.
    assert np.abs(res.values - reference).max(axis=0).max() < 1e-6 * np.abs(reference).max()


def test_wrong_call_forms_raise_one_clear_error():
    car = Vehicle("quarter2")
    event = road.step(0.05, car.road_input_positions(), 10.0)
    with pytest.raises(InputError, match="closed loop"):
        road_event_response(car, event, [0.0, 0.1], gain=np.zeros((1, 4)))
    with pytest.raises(InputError, match="expected event and t"):
        road_event_response(car, car.params, event, [0.0, 0.1])
