"""Validity flags of linear results: exact event extremes, Gaussian shares of time, the actuator's bandwidth."""

import math

import numpy as np
import pytest
from scipy.stats import norm

from fullcar.analysis.events import road_event_response
from fullcar.analysis.validity import actuator_flags, event_flags, gaussian_flags
from fullcar.design import Scheme, design
from fullcar.limits import default_limits, static_element_forces
from fullcar.road import step
from fullcar.vehicle import Vehicle


def test_gaussian_flags_are_normal_tail_probabilities():
    limits = default_limits(Vehicle("quarter2"))
    flags = gaussian_flags(limits, [4000.0], [0.03], [1500.0], [1000.0])
    assert flags["P_lift_off"] == pytest.approx(norm.sf(4000.0 / 1500.0), rel=1e-12)
    assert flags["P_bump_stop"] == pytest.approx(norm.sf(0.08 / 0.03), rel=1e-12)
    assert flags["P_rebound_stop"] == pytest.approx(norm.sf(0.10 / 0.03), rel=1e-12)
    assert flags["P_actuator_limit"] == pytest.approx(2 * norm.sf(3.0), rel=1e-12)
    assert flags["valid"] is False


def test_the_paper_step_under_li_chen_is_flagged_as_lifting_a_wheel():
    """The exact linear step (road_event_response) of li-chen on full8: a total tyre load below 0 N."""
    car = Vehicle("full8")
    loop = design(Vehicle("full7", seat="lump"), "li-chen", speed=20.0).close(car)
    event = step(0.05, car.road_input_positions(), 20.0, start=0.1, side="left")
    corners = car.module.CORNERS
    names = [f"{c['suspension']}_travel" for c in corners] + [f"{c['tyre']}_load" for c in corners]
    response = road_event_response(loop, event, np.arange(0.0, 3.0005, 0.001), outputs=names)
    static = static_element_forces(car)[[car.module.ELEMENTS.index(c["tyre"]) for c in corners]]
    flags = event_flags(default_limits(car), static, response.values[:, :4], response.values[:, 4:])
    assert flags["lift_off"] and -40.0 < flags["min_tyre_load_N"] < 0.0
    assert 0.07 < flags["travel_peak_m"] < 0.08 and not flags["reaches_stop"] and not flags["valid"]


def test_the_actuator_flag_reads_the_loops_lag():
    car = Vehicle("quarter2")
    limits = default_limits(car)
    lagged = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0, time_constant=0.02)).close(car)
    flags = actuator_flags(lagged, limits)
    assert flags["loop_bandwidth_Hz"][0] == pytest.approx(1 / (2 * math.pi * 0.02), rel=1e-12)
    assert flags["too_fast"] is False
    assert actuator_flags(car, limits)["loop_bandwidth_Hz"] == []
