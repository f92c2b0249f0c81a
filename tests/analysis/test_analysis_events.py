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


def test_long_record_at_1khz_keeps_the_closed_form_to_the_last_sample():
    """5 s at 1 kHz: runs of equal intervals far longer than one power block (events.POWER_BLOCK)."""
    car = Vehicle("full8")
    h = 0.05
    event = road.step(h, car.road_input_positions(), speed=20.0, start=0.1, side="left")
    t = np.arange(0.0, 5.0 + 5e-4, 1e-3)
    res = road_event_response(car, event, t, outputs="all")
    rd = car.module.road_displacement_realisation(car.params)
    picks = np.r_[np.arange(0, t.size, 97), t.size - 1]
    tau = t[picks, None] - event.arrival[None, :]
    xi = np.zeros((picks.size, rd.A.shape[0]))
    for k in range(picks.size):
        for i in np.flatnonzero(tau[k] >= 0):
            xi[k] += np.linalg.solve(rd.A, (expm(rd.A * tau[k, i]) - np.eye(rd.A.shape[0])) @ rd.G[:, i] * h)
    expected = xi @ rd.C.T + (h * (tau >= 0)) @ rd.D_road.T
    peak = np.abs(expected).max(axis=0)
    assert np.all(np.abs(res.values[picks] - expected).max(axis=0) <= 1e-9 * peak + 1e-14)


def test_blocked_powers_equal_the_sample_by_sample_recursion():
    """x_{k+1} = P_{which[k]} x_k, runs of 1 to 3 blocks long and shorter than the power threshold."""
    from fullcar.analysis import events

    rng = np.random.default_rng(3)
    n = 7
    P = np.stack([np.linalg.qr(rng.standard_normal((n, n)))[0] * 0.995 for _ in range(3)])
    runs = [(0, 1), (1, 3), (0, events.POWER_BLOCK), (2, 5), (0, 3 * events.POWER_BLOCK + 7), (1, 2),
            (2, events.POWER_BLOCK + 1)]
    which = np.concatenate([np.full(length, j) for j, length in runs])
    x0 = rng.standard_normal(n)
    expected = np.empty((which.size + 1, n))
    expected[0] = x0
    for k, j in enumerate(which):
        expected[k + 1] = P[j] @ expected[k]
    np.testing.assert_allclose(events._propagate(P, which, x0), expected, rtol=0, atol=1e-13)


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


def test_a_single_sample_record_is_the_rest_state():
    car = Vehicle("quarter2")
    event = road.step(0.05, car.road_input_positions(), speed=10.0, start=0.1)
    res = road_event_response(car, event, [0.0], outputs="states")
    assert res.states.shape == (1, len(car.states)) and not np.any(res.states)
