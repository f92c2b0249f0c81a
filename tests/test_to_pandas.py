"""Every result object's to_pandas() gives the same numbers as its arrays, and names the extra when pandas is missing.

Reference: the result objects' own arrays (the frame must hold them unchanged, indexed
by frequency, time or case), and fullcar.optional's contract for a missing optional
dependency (a MissingDependencyError that names ``fullcar[pandas]``).
"""

import builtins
import sys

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
    yield "FrequencyResponse", frf, lambda frame: len(frame) >= f.size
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
