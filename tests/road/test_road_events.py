"""Deterministic road events and their exact responses.

References: closed forms (the step response of ξ̇ = Aξ + Gr is
A⁻¹(e^{A t} − I)G h; the tyre damper's velocity jump c_t h / m_u);
an independent integration of the original ẋ = Ax + Gw with scipy's
solve_ivp at tight tolerance (smooth events) and with the step replaced by
ever steeper ramps (the ideal step is their limit).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from fullcar import road
from fullcar.errors import InputError
from fullcar.parameters import default_parameters
from fullcar.generated import full8, quarter2
from fullcar.analysis import road_event_response
from fullcar.design import static_controller
from fullcar.vehicle import Vehicle


def test_step_response_equals_the_closed_form_and_the_damper_jump():
    p = default_parameters("quarter2")
    pos = quarter2.road_input_positions(p)
    h, t0 = 0.05, 0.1
    event = road.step(h, pos, speed=20.0, start=t0)
    t = np.linspace(0.0, 1.5, 301)
    res = road_event_response(Vehicle(quarter2, p), event, t)
    rd = quarter2.road_displacement_realisation(p)
    for k in (25, 100, 300):
        tau = t[k] - t0
        xi = np.linalg.solve(rd.A, (expm(rd.A * tau) - np.eye(4)) @ rd.G[:, 0] * h) if tau >= 0 else np.zeros(4)
        np.testing.assert_allclose(res.states[k], xi + rd.E[:, 0] * h * (tau >= 0), rtol=1e-10, atol=1e-14)
    after = np.searchsorted(t, t0)
    assert res.states[after, 3] == pytest.approx(p["c_t"] * h / p["m_u"], rel=1e-9)  # wheel velocity jump
    assert res.states[after - 1, 3] == 0
    assert [(w, name) for w, name, _ in res.impulses] == [(t0, "z_u_ddot"), (t0, "tyre_load")]


def test_ideal_step_is_the_limit_of_steep_ramps():
    p = default_parameters("quarter2")
    A, B, G = quarter2.state_space(p)
    h = 0.02
    event = road.step(h, quarter2.road_input_positions(p), speed=10.0, start=0.05)
    t = np.array([0.2, 0.4, 0.8])
    exact = road_event_response(Vehicle(quarter2, p), event, t).states
    errors = []
    for width in (4e-3, 2e-3, 1e-3):
        start = 0.05 - width / 2  # centred on the step

        def rhs(time, x, start=start, width=width):
            s = np.clip((time - start) / width, 0.0, 1.0)
            rate = h / width if 0.0 < time - start < width else 0.0
            return A @ x + G @ np.array([h * s, rate])

        sol = solve_ivp(rhs, (0, 0.8), np.zeros(4), t_eval=t, rtol=1e-12, atol=1e-14, max_step=width / 4)
        errors.append(np.abs(sol.y.T - exact).max())
    assert errors[2] < errors[1] < errors[0]
    assert errors[2] / errors[0] < 0.1  # a centred ramp converges to the step at second order


@pytest.mark.parametrize("kind", ["bump", "ramp"])
def test_haversine_events_match_an_independent_integration(kind):
    p = default_parameters("full8")
    pos = full8.road_input_positions(p)
    make = road.bump if kind == "bump" else road.ramp
    event = make(0.03, 0.6, pos, speed=8.0, start=0.1, side="left")
    t = np.linspace(0, 2.0, 401)
    res = road_event_response(Vehicle(full8, p), event, t)
    A, B, G = full8.state_space(p)

    def rhs(time, x):
        w = np.concatenate([event.displacement([time])[0], event.rate([time])[0]])
        return A @ x + G @ w

    sol = solve_ivp(rhs, (0, 2.0), np.zeros(16), t_eval=t, rtol=1e-10, atol=1e-13, max_step=0.002)
    scale = np.abs(sol.y).max(axis=1)
    np.testing.assert_allclose(res.states, sol.y.T, atol=1e-6 * scale.max())
    # Right wheels never meet a left-side event.
    assert not res.road[:, [1, 3]].any()


def test_closed_loop_gain_is_applied_road_relative_by_default():
    """u = −K(x − X r) with X = [K⁻¹K_r; 0] by default; u = −Kx with law="absolute"."""
    p = default_parameters("quarter2")
    event = road.step(0.01, quarter2.road_input_positions(p), speed=10.0)
    t = np.linspace(0, 1, 101)
    gain = np.array([[2e4, -1e4, 3e3, 0.0]])
    _, _, K, _, K_r, _ = quarter2.second_order(p)
    X = np.vstack([np.linalg.solve(K, K_r), np.zeros_like(K_r)])
    car = Vehicle(quarter2, p)
    res = road_event_response(static_controller(car, gain).close(car), event, t)
    expected = -((res.states - res.road @ X.T) @ gain.T)[:, 0]
    np.testing.assert_allclose(res.of("u_force"), expected, rtol=1e-10, atol=1e-9)
    res = road_event_response(static_controller(car, gain).close(car, law="absolute"), event, t)
    np.testing.assert_allclose(res.of("u_force"), -(res.states @ gain.T)[:, 0], rtol=1e-10, atol=1e-9)


def test_rear_wheels_meet_the_event_a_wheelbase_later():
    p = default_parameters("full8")
    pos = full8.road_input_positions(p)
    event = road.step(0.01, pos, speed=20.0, start=0.1)
    np.testing.assert_allclose(event.arrival, [0.1, 0.1, 0.1 + (p["L1"] + p["L2"]) / 20.0, 0.1 + (p["L1"] + p["L2"]) / 20.0])


def test_bad_events_are_refused():
    pos = [[1.0, 0.8], [1.0, -0.8]]
    with pytest.raises(InputError, match="length: must be > 0"):
        road.bump(0.05, -1.0, pos, 10.0)
    with pytest.raises(InputError, match="speed: must be > 0"):
        road.step(0.05, pos, 0.0)
    with pytest.raises(InputError, match="height: must be finite"):
        road.step(float("nan"), pos, 10.0)
    with pytest.raises(InputError, match=r"height: must be > 0 m \(use down=True"):
        road.bump(-0.05, 1.0, pos, 10.0)
    pothole = road.bump(0.05, 1.0, pos, 10.0, down=True)
    assert pothole.displacement([0.05])[0, 0] == pytest.approx(-0.05)
    with pytest.raises(InputError, match="side: must be one of"):
        road.step(0.05, pos, 10.0, side="middle")
    with pytest.raises(InputError, match="start: must be >= 0"):
        road.step(0.05, pos, 10.0, start=-1.0)
    p = default_parameters("quarter2")
    with pytest.raises(InputError, match="built for 2 road inputs, the model has 1"):
        road_event_response(Vehicle(quarter2, p), road.step(0.05, pos, 10.0), [0.0, 0.1])
    with pytest.raises(InputError, match="strictly increasing"):
        road_event_response(Vehicle(quarter2, p), road.step(0.05, [[0.0, 0.0]], 10.0), [0.2, 0.1])
