"""Every result object's .plot() draws (headless) and labels its axes in SI units.

Reference: each result's own arrays (a plotted line holds the data of its
output, unchanged, against the result's axis).
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from fullcar import road
from fullcar.vehicle import Vehicle

CAR = Vehicle("quarter2")
SPECTRUM = road.RoadSpectrum.from_class("C")
OUTPUTS = ["z_s_ddot", "suspension_travel"]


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


def _along_an_axis():
    from fullcar.analysis import batch_rms, road_event_response, road_response, simulate_road

    f = np.linspace(0.5, 20.0, 40)
    yield road_response(CAR, SPECTRUM, 20.0, f, OUTPUTS), "frequency [Hz]", "(m/s^2)^2/Hz", "log"
    event = road.bump(0.05, 0.5, CAR.road_input_positions(), 10.0)
    yield road_event_response(CAR, event, np.linspace(0, 1, 101), outputs=OUTPUTS), "time [s]", "m/s^2", "linear"
    yield simulate_road(CAR, SPECTRUM, 20.0, 1.0, OUTPUTS, fs=200.0, seed=1), "time [s]", "m/s^2", "linear"
    sets = dict(CAR.params) | {"k_s": np.array([15e3, 20e3, 25e3])}
    yield batch_rms("quarter2", sets, OUTPUTS, spectrum=SPECTRUM, speed=20.0), "set", "m/s^2", "linear"


@pytest.mark.parametrize("result, axis, unit, scale", list(_along_an_axis()),
                         ids=["SpectralResponse", "EventResponse", "TimeResponse", "BatchRMS"])
def test_one_axes_per_output_against_the_result_axis(result, axis, unit, scale):
    axes = result.plot(OUTPUTS, label="passive")
    assert len(axes) == 2 and axes[-1].get_xlabel() == axis and axes[0].get_yscale() == scale
    assert axes[0].get_ylabel() == f"z_s_ddot\n[{unit}]"
    line = axes[0].lines[0]
    data = result.of("z_s_ddot")
    np.testing.assert_array_equal(line.get_ydata(), data[0] if data.ndim == 2 else data)
    assert line.get_label() == "passive"
    again = result.plot(OUTPUTS, axes=axes, label="again")  # a second case drawn over the first
    assert again is axes and len(axes[0].lines) == 2
    plt.close(axes[0].figure)


def test_frequency_response_draws_magnitude_and_phase_per_output():
    from fullcar.analysis import frequency_response

    res = frequency_response(Vehicle("full8"), np.geomspace(0.5, 20.0, 30), ["y5_ddot", "y8_ddot"])
    axes = res.plot("y8_ddot")
    assert len(axes) == 2 and len(axes[0].lines) == 4 and axes[0].get_xscale() == "log"
    np.testing.assert_array_equal(axes[0].lines[1].get_ydata(), np.abs(res.of("y8_ddot", res.inputs[1])))
    np.testing.assert_allclose(np.radians(axes[1].lines[1].get_ydata()), res.phase()[:, 1, 1])
    assert axes[0].lines[1].get_label() == res.inputs[1] and axes[1].get_xlabel() == "frequency [Hz]"
    plt.close(axes[0].figure)


def test_a_result_without_an_axis_is_one_bar_chart():
    from fullcar.analysis import covariance_rms

    res = covariance_rms(CAR, SPECTRUM, 20.0, OUTPUTS)
    (ax,) = res.plot()
    assert [p.get_height() for p in ax.patches] == [res.of(n) for n in OUTPUTS] and ax.get_ylabel() == "rms"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["z_s_ddot [m/s^2]", "suspension_travel [m]"]
    plt.close(ax.figure)
