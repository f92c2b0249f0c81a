"""The block march of the simulation with limits: equal to a step-by-step march and to SciPy's DOP853 with events.

References named in each test: a march written here step by step (the same
exact discretisation, one matrix exponential per step, the same split at a
switch: what the block march replaces), and ``scipy.integrate.solve_ivp``
(DOP853, rtol 1e-13, restarted at every switching surface) on the physics
written out (tests/analysis/_ivp_reference.py).
"""

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import linalg

from fullcar.analysis._limit_march import _jump, event_road, sampled_road, split
from fullcar.analysis._limit_modes import Plan
from fullcar.analysis.nonlinear import simulate_limits, simulate_road_limits
from fullcar.limits import default_limits
from fullcar.road import RoadSpectrum, bump, step, wheel_realisations
from fullcar.vehicle import Vehicle

sys.path.insert(0, str(Path(__file__).parent))
from _ivp_reference import reference  # noqa: E402


def _step_by_step(plan, road, z0):
    """z at every interval boundary, one step at a time: exponential of the mode at the step's start, split
    where the step's end leaves its pieces."""
    K, R = road.steps.size, z0.shape[0]
    nz = plan.nz
    z = np.empty((K + 1, R, nz))
    z[0] = z0
    augmented, exponentials = {}, {}

    def aug(code, kind):
        if (code, kind) not in augmented:
            S, Tw = road.exo[kind]
            ne = S.shape[0]
            T = np.zeros((plan.nY, nz + ne))
            T[:nz, :nz], T[nz:, nz:] = np.eye(nz), Tw
            Maug = np.zeros((nz + ne, nz + ne))
            Maug[:nz], Maug[nz:, nz:] = plan.matrix(code) @ T, S
            augmented[code, kind] = (Maug, T)
        return augmented[code, kind]

    for k in range(K):
        kind, tau = int(road.kinds[k]), float(road.steps[k])
        S, Tw = road.exo[kind]
        for r in range(R):
            current, e = z[k, r].copy(), road.starts[k, r]
            if k in road.jumps:  # an ideal step (an event's, or a held road's every sample)
                current = _jump(plan, current[None], road.jumps[k][[min(r, road.jumps[k].shape[0] - 1)]],
                                (e @ Tw.T)[None])[0]
                z[k, r] = current
            pieces = plan.pieces(np.concatenate([current, e @ Tw.T])[None])[0]
            code = plan.mode(pieces)
            if (code, kind, tau) not in exponentials:
                exponentials[code, kind, tau] = linalg.expm(aug(code, kind)[0] * tau), linalg.expm(S * tau)
            step_matrix, exo_matrix = exponentials[code, kind, tau]
            end = (step_matrix @ np.concatenate([current, e]))[:nz]
            e_end = exo_matrix @ e
            if plan.outside(np.concatenate([end, e_end @ Tw.T])[None], pieces[None])[0]:
                end = split(plan, current, e, tau, kind, aug, pieces)
            z[k + 1, r] = end
    return z


def _relative(a, b):
    """Largest difference of each last-axis column relative to that column's peak in b."""
    axes = tuple(range(a.ndim - 1))
    peak = np.abs(b).max(axis=axes)
    return (np.abs(a - b).max(axis=axes) / np.where(peak > 0, peak, 1.0)).max()


@pytest.fixture(scope="module")
def car():
    return Vehicle("full8")


def test_the_paper_step_with_limits_equals_the_step_by_step_march_for_the_passive_car_and_an_lq_loop(car):
    """The paper's step (0.8 s of it) on full8 with the default car's limits (stops, lift-off, asymmetric dampers,
    3 kN actuators): the block march's states equal the step-by-step march to 1e-10 of each state's peak,
    passive and under an LQ loop, and the outputs agree likewise."""
    from fullcar.design import design
    from fullcar.paper.reproduce import PaperSetup

    setup = PaperSetup()
    limits = default_limits(car)
    event = step(setup.step_height, car.road_input_positions(), setup.speed, start=0.1, side=setup.step_side)
    t = np.arange(0.0, 0.8 + 5e-4, 1e-3)
    loop = design(Vehicle("full7", seat=setup.seat_rule), setup.scheme, speed=setup.speed,
                  spectrum=RoadSpectrum.from_class(setup.road_class)).close(car)
    for system in (car, loop):
        fast = simulate_limits(system, event, t, limits)
        assert fast.switches > 10 and fast.tyre_load.min() == 0.0  # the step splits steps and lifts a wheel
        plan = Plan(system, limits, None)
        road, grid = event_road(event, t, plan.nr)
        slow = _step_by_step(plan, road, np.zeros((1, plan.nz)))[np.searchsorted(grid, t)].transpose(1, 0, 2)
        assert _relative(fast.states, slow) < 1e-10
        if system is loop:
            assert np.abs(fast.actuator_force).max() > 100.0


@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_batched_rough_roads_equal_the_step_by_step_march_realisation_by_realisation(car, hold):
    """Three class E roads at 20 m/s, 0.6 s at 500 Hz (stops and lift-off, realisations switching at different
    steps): the batched block march equals the step-by-step march to 1e-10 of each state's peak."""
    limits = default_limits(car)
    dt = 1 / 500
    road = wheel_realisations(RoadSpectrum.from_class("E"), car.road_input_positions(), 20.0 * 0.6, 20.0 * dt,
                              realisations=3, seed=4)
    fast = simulate_limits(car, road, dt, limits, hold=hold, start="static")
    assert fast.switches > 20
    plan = Plan(car, limits, None)
    z0 = road[:, 0] @ (-np.linalg.solve(plan.A, plan.G[:, :plan.nr])).T
    slow = _step_by_step(plan, sampled_road(road, dt, hold, plan.nr), z0).transpose(1, 0, 2)
    assert _relative(fast.states, slow) < 1e-10


def test_a_realisation_in_a_batch_is_that_realisation_run_alone(car):
    """Realisations in one call march on their own: each equals its lone run to 1e-12 of each state's peak."""
    batch = simulate_road_limits(car, RoadSpectrum.from_class("E"), 20.0, 0.5, default_limits(car), fs=500.0,
                                 realisations=3, seed=8)
    road = wheel_realisations(RoadSpectrum.from_class("E"), car.road_input_positions(), 10.0, 20.0 / 500.0,
                              realisations=3, seed=8)
    for r in range(3):
        alone = simulate_limits(car, road[r], 1 / 500, default_limits(car), start="static")
        assert _relative(batch.states[r], alone.states[0]) < 1e-12


def test_piecewise_linear_quarter_car_equals_dop853_with_events_to_1e_10_of_each_peak():
    """A 10 cm bump at 20 m/s on the quarter car with stops 4 cm / 2 cm away, tyre lift-off and linear dampers
    (piecewise linear): solve_ivp DOP853 at rtol 1e-13, restarted at every switching surface, agrees to 1e-10 of
    each state's peak; the travel and the tyre load, written from those states, to 1e-10 of theirs."""
    car = Vehicle("quarter2")
    limits = default_limits(car).replace_all(damper=None, bump_clearance=0.04, rebound_clearance=0.02)
    event = bump(0.1, 0.5, car.road_input_positions(), speed=20.0, start=0.02)
    t = np.linspace(0.0, 0.25, 251)
    limited = simulate_limits(car, event, t, limits)
    assert limited.switches >= 5 and limited.stop_force.max() > 1000 and limited.tyre_load.min() == 0.0
    x = reference(car, limits, event, 0.25, t, rtol=1e-13, atol=1e-16, method="DOP853")
    assert _relative(limited.states[0], x) < 1e-10
    module = car.module
    W, E, k, c = module.element_kinematics(car.params)
    corner = module.CORNERS[0]
    et, es = module.ELEMENTS.index(corner["tyre"]), module.ELEMENTS.index(corner["suspension"])
    nq = len(module.COORDINATES)
    r, rate = event.displacement(t), event.rate(t)
    travel = x[:, :nq] @ W[es] + r @ E[es]
    load = -k[et] * (x[:, :nq] @ W[et] + r @ E[et]) - c[et] * (x[:, nq:] @ W[et] + rate @ E[et])
    total = np.maximum(load + limited.static_load[0], 0.0)
    assert _relative(limited.travel[0, :, 0], travel) < 1e-10
    assert _relative(limited.tyre_load[0, :, 0], total) < 1e-10


def test_a_single_time_and_a_single_long_step_are_the_start_and_the_exact_step():
    """t = [0]: the state at rest; t = [0, 0.3] around a bump (its breakpoints inside): the step-by-step march."""
    car = Vehicle("quarter2")
    limits = default_limits(car)
    event = bump(0.05, 0.5, car.road_input_positions(), speed=10.0, start=0.1)
    assert np.all(simulate_limits(car, event, np.array([0.0]), limits).states == 0.0)
    t = np.array([0.0, 0.3])
    fast = simulate_limits(car, event, t, limits)
    plan = Plan(car, limits, None)
    road, grid = event_road(event, t, plan.nr)
    slow = _step_by_step(plan, road, np.zeros((1, plan.nz)))[np.searchsorted(grid, t)].transpose(1, 0, 2)
    assert _relative(fast.states, slow) < 1e-10
