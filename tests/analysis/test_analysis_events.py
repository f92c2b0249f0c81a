"""road_event_response on a Vehicle or a closed loop (fullcar.analysis.events).

References: the closed form of a step response, ξ(t) = A⁻¹(e^{Aτ} − I) G h
per wheel (τ the time since the wheel met the step), on the generated
model's own road-displacement realisation; scipy.signal.lsim of the
road-displacement system on a fine grid for smooth bumps, passive and under
a hand-built LQR loop.
"""

import numpy as np
import pytest
from scipy import signal
from scipy.linalg import expm

from analysis_loops import LqrLoop
from fullcar import road
from fullcar.analysis import road_event_response
from fullcar.errors import ArgumentTypeError, InputError
from fullcar.vehicle import Vehicle


def test_step_response_equals_the_closed_form_of_the_generated_realisation():
    car = Vehicle("full8")
    h = 0.04
    event = road.step(h, car.road_input_positions(), speed=15.0, start=0.05)
    t = np.linspace(0.0, 1.0, 201)
    res = road_event_response(car, event, t, outputs="all")
    rd = car.module.road_displacement_realisation(car.params)
    tau = t[:, None] - event.arrival[None, :]  # (N, r)
    xi = np.zeros((t.size, rd.A.shape[0]))
    for k in range(t.size):
        for i in np.flatnonzero(tau[k] >= 0):
            xi[k] += np.linalg.solve(rd.A, (expm(rd.A * tau[k, i]) - np.eye(rd.A.shape[0])) @ rd.G[:, i] * h)
    r = h * (tau >= 0)
    expected = xi @ rd.C.T + r @ rd.D_road.T
    np.testing.assert_allclose(res.states, xi + r @ rd.E.T, rtol=1e-9, atol=1e-12)
    assert np.all(np.abs(res.values - expected).max(axis=0) <= 1e-9 * np.abs(expected).max(axis=0) + 1e-14)
    assert res.outputs == tuple(car.module.OUTPUTS) and res.units[0] == "m/s^2"


def _lsim_reference(system, event, t, outputs):
    rm = system.road_matrices(outputs)
    nr = rm.G.shape[1] // 2
    E = rm.G[:, nr:]
    plant = signal.StateSpace(rm.A, rm.A @ E + rm.G[:, :nr], rm.C, rm.C @ E + rm.D[:, :nr])
    return signal.lsim(plant, event.displacement(t), t, interp=True)[1].reshape(t.size, -1)


@pytest.mark.parametrize("loop", [False, True], ids=["passive", "lqr loop"])
def test_smooth_bump_equals_lsim_on_a_fine_grid(loop):
    car = Vehicle("quarter2")
    system = LqrLoop(car, q_scale=1e2, r_scale=1e-4) if loop else car
    outputs = ["z_s_ddot", "suspension_travel"] + (["u_force"] if loop else [])
    event = road.bump(0.05, 1.0, car.road_input_positions(), speed=10.0, start=0.02)
    t = np.linspace(0.0, 0.5, 50001)
    res = road_event_response(system, event, t, outputs=outputs)
    reference = _lsim_reference(system, event, t, outputs)
    # lsim's first-order hold of the haversine differs by O(dt²) = 1e-10 of its curvature.
    assert np.all(np.abs(res.values - reference).max(axis=0) < 1e-6 * np.abs(reference).max(axis=0))


def test_wrong_arguments_raise_one_clear_error():
    car = Vehicle("quarter2")
    event = road.step(0.05, car.road_input_positions(), 10.0)
    with pytest.raises(ArgumentTypeError, match="system: expected a Vehicle or a closed loop .* lacks road_matrices"):
        road_event_response(car.module, event, [0.0, 0.1])
    with pytest.raises(InputError, match="event: expected a RoadEvent"):
        road_event_response(car, car.params, [0.0, 0.1])
    with pytest.raises(InputError, match="output: 'z_s' is not one of tyre_load"):
        road_event_response(car, event, [0.0, 0.1], outputs="tyre_load").of("z_s")
