"""A measured profile from CSV: units from the header, each wheel on its track and delay, every problem at once."""

import numpy as np
import pytest

from fullcar.analysis.nonlinear import simulate_limits
from fullcar.errors import InputError
from fullcar.limits import default_limits
from fullcar.road import read_profile
from fullcar.vehicle import Vehicle


def test_a_profile_in_mm_reaches_each_wheel_on_its_track_after_its_delay(tmp_path):
    path = tmp_path / "track.csv"
    s = np.arange(0.0, 40.0, 0.05)
    left, right = 10 * np.sin(2 * np.pi * s / 5.0), 5 * np.cos(2 * np.pi * s / 3.0)
    path.write_text("distance [m],left [mm],right [mm]\n" + "".join(f"{a},{b},{c}\n" for a, b, c in zip(s, left, right)))
    profile = read_profile(path)
    assert profile.left.max() == pytest.approx(0.01, rel=1e-3)
    car = Vehicle("full8")
    positions = car.road_input_positions()
    v, fs = 10.0, 200.0
    road = profile.wheel_inputs(positions, v, fs)
    wheelbase = positions[0, 0] - positions[2, 0]
    lag = int(round(wheelbase / v * fs))
    # The rear-left wheel sees the front-left's profile wheelbase/v later (the profile is linear between points).
    assert np.allclose(road[lag + 10:, 2], road[10:-lag, 0], atol=2e-4)
    t = np.arange(road.shape[0]) / fs
    assert np.allclose(road[:, 1], np.interp(v * t, s, right * 1e-3), atol=1e-12)
    ride = simulate_limits(car, road, 1 / fs, default_limits(car), start="static")
    assert ride.tyre_load.min() > 0 and ride.values.shape[1] == road.shape[0]


def test_a_bad_profile_reports_every_problem(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("distance [m],left [in],right [mm]\n0,1,2\n1,x,2\n-0.5,1,1\n")
    with pytest.raises(InputError) as info:
        read_profile(path)
    problems = info.value.problems
    assert any("left [in]" in p and "'left [mm]'" in p for p in problems)
    assert any(p.startswith("line 3") for p in problems)
    assert any("distance must increase strictly" in p for p in problems)
