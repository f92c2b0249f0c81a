"""Every result object's .plot() draws (headless) and labels its axes in SI units."""

import matplotlib

matplotlib.use("Agg")

import numpy as np

from fullcar import road
from fullcar.analysis.events import road_event_response
from fullcar.vehicle import Vehicle


def test_road_profile_plot():
    car = Vehicle("full8")
    profile = road.wheel_inputs(road.RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0, 50.0, seed=1,
                                names=car.road_inputs[:4])
    ax = profile.plot()
    assert ax.get_xlabel() == "distance [m]" and ax.get_ylabel() == "road elevation [mm]"
    assert len(ax.lines) == 4


def test_mode_shape_plot():
    fig = Vehicle("full8").modes().plot()
    assert len(fig.axes) == 8 and "bounce" in fig.axes[0].get_title()


def test_event_response_plot():
    car = Vehicle("quarter2")
    event = road.bump(0.05, 0.5, car.road_input_positions(), 10.0)
    res = road_event_response(car.module, car.params, event, np.linspace(0, 1, 101))
    ax = res.plot(["z_s_ddot", "suspension_travel"])
    assert ax.get_xlabel() == "time [s]" and len(ax.lines) == 2
