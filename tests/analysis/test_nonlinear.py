"""Simulation with limits against the linear exact simulation and against SciPy's Radau with events."""

import sys
from pathlib import Path

import numpy as np
import pytest

from fullcar.analysis.events import road_event_response
from fullcar.analysis.nonlinear import simulate_limits, simulate_road_limits
from fullcar.analysis.timesim import simulate
from fullcar.limits import default_limits, no_limits
from fullcar.road import RoadSpectrum, bump, step, wheel_realisations
from fullcar.vehicle import Vehicle

sys.path.insert(0, str(Path(__file__).parent))
from _ivp_reference import reference  # noqa: E402


@pytest.fixture(scope="module")
def car():
    return Vehicle("full8")


def _linear_names(car):
    module = car.module
    travel = [f"{c['suspension']}_travel" for c in module.CORNERS]
    loads = [f"{c['tyre']}_load" for c in module.CORNERS]
    return [f"{q}_ddot" for q in module.COORDINATES] + travel + loads


def test_far_limits_equal_the_linear_exact_simulation_on_a_random_road(car):
    """No limits: the march is timesim.simulate's exact first-order hold, to 1e-9 of each output's peak."""
    road = wheel_realisations(RoadSpectrum.from_class("D"), car.road_input_positions(), 20.0, 20.0 / 500,
                              realisations=2, seed=3)
    names = _linear_names(car)
    linear = simulate(car, road, 1 / 500, names, start="static")
    limited = simulate_limits(car, road, 1 / 500, no_limits(car), start="static")
    assert limited.outputs == tuple(names)
    error = np.abs(limited.values - linear.values).max(axis=(0, 1)) / np.abs(linear.values).max(axis=(0, 1))
    assert error.max() < 1e-9, dict(zip(names, error))


def test_far_limits_equal_the_exact_event_response(car):
    """Stops 10 m away and a tyre that also pulls: road_event_response's exact bump, to 1e-9 of the peak."""
    event = bump(0.05, 2.0, car.road_input_positions(), speed=15.0, start=0.05, side="left")
    t = np.linspace(0.0, 1.5, 751)
    names = _linear_names(car)
    linear = road_event_response(car, event, t, outputs=names)
    far = default_limits(car).replace_all(bump_clearance=10.0, rebound_clearance=10.0, tyre_lift_off=False,
                                          damper=None)
    limited = simulate_limits(car, event, t, far)
    assert np.abs(limited.values[0] - linear.values).max() < 1e-9 * np.abs(linear.values).max()
    assert np.abs(limited.states[0] - linear.states).max() < 1e-9 * np.abs(linear.states).max()


def test_lift_off_and_stops_equal_radau_with_events():
    """A 10 cm bump at 20 m/s: the wheel leaves the road and both stops are hit; Radau (rtol 1e-10, events
    at every switching surface, restarted there) agrees to 1e-6 of each state's peak."""
    car = Vehicle("quarter2")
    limits = default_limits(car).replace_all(damper=None, bump_clearance=0.04, rebound_clearance=0.02)
    event = bump(0.1, 0.5, car.road_input_positions(), speed=20.0, start=0.02)
    t = np.linspace(0.0, 0.25, 251)
    limited = simulate_limits(car, event, t, limits)
    assert limited.time_off_ground().max() > 0.01 and limited.tyre_load.min() == 0.0
    assert limited.stop_force.max() > 1000 and limited.stop_force.min() < -1000  # bump and rebound stops
    x = reference(car, limits, event, 0.25, t)
    assert np.abs(limited.states[0] - x).max(axis=0).max() / np.abs(x).max() < 1e-6
    assert (np.abs(limited.states[0] - x).max(axis=0) / np.abs(x).max(axis=0)).max() < 1e-6


def test_passive_damper_curve_never_supplies_energy(car):
    """The default car's asymmetric, digressive dampers: F·v <= 0 on every sample, on a rough road and a step."""
    limits = default_limits(car)
    rough = simulate_road_limits(car, RoadSpectrum.from_class("E"), 20.0, 2.0, limits, fs=500.0, realisations=2,
                                 seed=2)
    hit = simulate_limits(car, step(0.08, car.road_input_positions(), 20.0, start=0.05), np.linspace(0, 1, 501),
                          limits)
    for response in (rough, hit):
        assert np.all(response.damper_force * response.travel_rate <= 0)
        assert np.all(response.damper_power() >= 0)
        assert np.abs(response.damper_force).max() > 100


def test_a_pothole_is_two_ideal_steps_in_the_linear_and_the_limited_simulation():
    """The pothole's exact linear response is the sum of a step down and a step up ℓ/v later (superposition),
    and the simulation with far limits equals it."""
    car = Vehicle("quarter2")
    from fullcar.road import pothole

    positions, v = car.road_input_positions(), 10.0
    t = np.linspace(0.0, 1.0, 501)
    hole = road_event_response(car, pothole(0.03, 0.5, positions, v, start=0.1), t, outputs=["z_s", "tyre_load"])
    down = road_event_response(car, step(0.03, positions, v, start=0.1, down=True), t, outputs=["z_s", "tyre_load"])
    up = road_event_response(car, step(0.03, positions, v, start=0.1 + 0.5 / v), t, outputs=["z_s", "tyre_load"])
    assert np.allclose(hole.values, down.values + up.values, rtol=0, atol=1e-12 * np.abs(down.values).max())
    limited = simulate_limits(car, pothole(0.03, 0.5, positions, v, start=0.1), t, no_limits(car))
    load = limited.values[0, :, limited.outputs.index("tyre_load")]
    assert np.abs(load - hole.values[:, 1]).max() < 1e-9 * np.abs(hole.values[:, 1]).max()


def test_an_active_loop_with_far_limits_is_the_linear_loop_and_its_actuator_stays_within_its_limits():
    """Quarter car under an LQ design with an actuator lag: no limits → road_event_response of the loop to 1e-9;
    a 600 N force limit and a 20 kN/s rate limit → the applied force never passes either, and it moves at the
    rate limit somewhere (the limit binds)."""
    from dataclasses import replace

    from fullcar.design import Scheme, design

    car = Vehicle("quarter2")
    loop = design(car, Scheme("ride", {"z_s_ddot": 0.2, "suspension_travel": 0.05}, 1000.0,
                              time_constant=0.01)).close(car)
    event = bump(0.05, 1.0, car.road_input_positions(), speed=15.0, start=0.05)
    t = np.linspace(0.0, 1.0, 1001)
    linear = road_event_response(loop, event, t, outputs=["z_s_ddot", "suspension_travel"])
    free = simulate_limits(loop, event, t, no_limits(car))
    assert np.abs(free.values[0, :, [0, 2]].T - linear.values).max() < 1e-9 * np.abs(linear.values).max()
    tight = no_limits(car)
    tight = type(tight)((replace(tight.corners[0], force_limit=600.0, rate_limit=20000.0),))
    limited = simulate_limits(loop, event, t, tight)
    force = limited.actuator_force[0, :, 0]
    assert np.abs(force).max() <= 600.0 * (1 + 1e-9) and np.abs(free.actuator_force).max() > 800.0
    rate = np.abs(np.diff(force)) / np.diff(t)
    assert rate.max() <= 20000.0 * (1 + 1e-6) and rate.max() > 19000.0


def test_an_event_over_speed_is_each_speeds_own_run_and_with_no_limits_the_linear_exact_one():
    from fullcar.analysis.speed_sweep import event_over_speed
    from fullcar.road import speed_hump

    car = Vehicle("quarter2")
    positions = car.road_input_positions()
    speeds = [4.0, 12.0]
    sweep = event_over_speed(car, lambda v: speed_hump(positions, v), speeds, no_limits(car), duration=2.0, dt=0.002)
    t = np.arange(0.0, 2.001, 0.002)
    for k, v in enumerate(speeds):
        linear = road_event_response(car, speed_hump(positions, v), t, outputs=["z_s_ddot", "suspension_travel"])
        assert sweep.values[k, 0] == pytest.approx(np.abs(linear.values[:, 0]).max(), rel=1e-9)
        assert sweep.values[k, 1] == pytest.approx(np.abs(linear.values[:, 1]).max(), rel=1e-9)
    assert sweep.to_pandas().shape == (2, 4)
