"""The result family: every result object's .to_pandas() and .plot().

Every result object's to_pandas() gives the same numbers as its arrays, and names the extra when pandas is missing.

Reference: the result objects' own arrays (the frame must hold them unchanged, indexed
by frequency, time or case), and fullcar.optional's contract for a missing optional
dependency (a MissingDependencyError that names ``fullcar[pandas]``).

Every result object's .plot() draws (headless) and labels its axes in SI units.

Reference: each result's own arrays (a plotted line holds the data of its
output, unchanged, against the result's axis).
"""

import builtins
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np
import pytest

from fullcar import road
from fullcar.errors import FullcarError, MissingDependencyError
from fullcar.vehicle import Vehicle


CAR = Vehicle("quarter2")
SPECTRUM = road.RoadSpectrum.from_class("C")


def _results():
    from fullcar.analysis import (batch_rms, covariance_rms, frequency_response, road_event_response, road_response,
                                  simulate_road)
    from fullcar.analysis.ride import ride
    from fullcar.design import design, Scheme
    from fullcar.design.evaluate import evaluate

    f = np.linspace(0.5, 20, 40)
    psd = road_response(CAR, SPECTRUM, 20.0, f, ["z_s_ddot"])
    yield "SpectralResponse", psd, lambda frame: np.allclose(frame.to_numpy()[:, 0], psd.of("z_s_ddot"))
    frf = frequency_response(CAR, f, ["z_s_ddot"])
    h = frf.of("z_s_ddot")[:, 0]
    yield "FrequencyResponse", frf, lambda frame: (np.allclose(frame.to_numpy()[:, 0], np.abs(h))
                                                   and np.allclose(frame.to_numpy()[:, 1], np.angle(h)))
    event = road.step(0.01, CAR.road_input_positions(), 10.0)
    t = np.linspace(0, 1, 51)
    ev = road_event_response(CAR, event, t, outputs=["z_s_ddot"])
    yield "EventResponse", ev, lambda frame: np.allclose(frame.to_numpy()[:, 0], ev.of("z_s_ddot"))
    run = simulate_road(CAR, SPECTRUM, 20.0, 1.0, outputs=["z_s_ddot"], fs=200.0, seed=1)
    yield "TimeResponse", run, lambda frame: np.allclose(frame.to_numpy()[:, 0], run.of("z_s_ddot")[0])
    exact = covariance_rms(CAR, SPECTRUM, 20.0, ["z_s_ddot", "suspension_travel"])
    yield "CovarianceResponse", exact, lambda frame: list(frame["rms"]) == [exact.of("z_s_ddot"),
                                                                            exact.of("suspension_travel")]
    sets = dict(CAR.params) | {"k_s": np.array([15e3, 20e3])}
    batch = batch_rms("quarter2", sets, "z_s_ddot", spectrum=SPECTRUM, speed=20.0)
    yield "BatchRMS", batch, lambda frame: np.array_equal(frame["z_s_ddot [m/s^2]"], batch.of("z_s_ddot"))
    report = ride(CAR, SPECTRUM, 20.0, 2.0, fs=200.0, seed=1)
    yield "RideReport", report, lambda frame: (frame.loc["z_s_ddot", "rms"] == report.of("z_s_ddot")
                                               and frame.loc["z_s_ddot", "vdv"] == report.metrics["z_s_ddot"]["vdv"])
    modes = CAR.modes()
    yield "ModalAnalysis", modes, lambda frame: len(frame) == len(modes.modes)
    profile = road.wheel_inputs(SPECTRUM, CAR.road_input_positions(), 20.0, 20.0, seed=1, names=["z_0"])
    yield "RoadProfile", profile, lambda frame: len(frame) == len(profile.time)
    loop = design(CAR, Scheme("q", {"z_s_ddot": 1.0}, 1000.0)).close(CAR)
    table = evaluate({"passive": CAR, "active": loop}, f=f, duration=0.5, dt=0.01)
    yield "ComparisonTable", table, lambda frame: list(frame.index) == ["passive", "active"]


@pytest.mark.parametrize("name, result, check", list(_results()), ids=lambda x: x if isinstance(x, str) else "")
def test_to_pandas_holds_the_result_arrays(name, result, check):
    frame = result.to_pandas()
    assert check(frame), name


def test_to_pandas_without_pandas_names_the_extra(monkeypatch):
    from fullcar.optional import pandas

    real_import = builtins.__import__

    def no_pandas(module, *args, **kwargs):
        if module == "pandas" or module.startswith("pandas."):
            raise ImportError("No module named 'pandas'")
        return real_import(module, *args, **kwargs)

    monkeypatch.delitem(sys.modules, "pandas", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(MissingDependencyError, match=r"fullcar\[pandas\]") as info:
        pandas()
    assert isinstance(info.value, FullcarError) and isinstance(info.value, ImportError)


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
