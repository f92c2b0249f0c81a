"""The analysis layer on the design layer's ClosedLoop (fullcar.design), and `fullcar simulate`.

References: fullcar.analysis.road_response of the same closed loop (spectral RMS);
the summary JSON against the metrics recomputed from the written CSV with
fullcar.comfort.vibration_metrics, and its point vibration total value against
ISO 2631-1 eq. 11.
"""

import json

import numpy as np
import pandas as pd
import pytest

from fullcar import road
from fullcar.analysis import frequency_response
from fullcar.analysis.covariance import covariance_rms
from fullcar.analysis.timesim import simulate_road
from fullcar.cli import main
from fullcar.comfort import vibration_metrics
from fullcar.design import design
from fullcar.analysis import road_response
from fullcar.vehicle import Vehicle

SPECTRUM = road.RoadSpectrum.from_class("C")


@pytest.fixture(scope="module")
def loop():
    car = Vehicle("full8")
    return design(Vehicle("full7", seat="lump"), "balanced").close(car)


def test_closed_loop_covariance_equals_its_spectral_rms(loop):
    outputs = ["y8_ddot", "suspension1_travel", "suspension4_travel"]
    wide = road.RoadSpectrum(SPECTRUM.gd0, band=(1e-4, 1e3))  # the widest band fullcar.road accepts
    spectral = road_response(loop, wide, 20.0, np.geomspace(1e-3, 1e5, 20000), outputs).rms()
    covariance = covariance_rms(loop, SPECTRUM, 20.0, outputs)
    tolerance = covariance.road.fit_error / 2 + 5e-4 + 1e-4  # coherence fit, Padé order 8, quadrature
    for name in outputs:
        assert covariance.of(name) == pytest.approx(spectral[name], rel=tolerance), name


def test_closed_loop_frequency_response_equals_the_solve_path(loop):
    f = np.geomspace(0.05, 100.0, 300)
    modal = frequency_response(loop, f, ["y8_ddot", "u1_force"])
    solved = frequency_response(loop, f, ["y8_ddot", "u1_force"], method="solve")
    peak = np.abs(solved.response).max(axis=(0, 2))
    assert (np.abs(modal.response - solved.response).max(axis=(0, 2)) / peak).max() < 1e-9


def test_saturated_simulation_keeps_the_forces_within_the_actuator_limit(loop):
    limit = loop.loop_matrices("states").force_limit
    res = simulate_road(loop, road.RoadSpectrum.from_class("E"), 25.0, 4.0, ["y8_ddot"], fs=400.0, seed=2)
    assert res.forces.shape == (1, 1600, 4)
    assert np.all(np.abs(res.forces) <= limit[None, None, :] * (1 + 1e-12))
    assert res.saturated > 0  # class E at 25 m/s asks for more than the limit


@pytest.mark.slow
def test_simulate_command_writes_csv_png_and_a_summary_consistent_with_the_csv(tmp_path):
    gain = tmp_path / "gain.json"
    assert main(["design", "full7", "--scheme", "balanced", "-o", str(gain)]) == 0
    out = tmp_path / "ride"
    assert main(["simulate", "full8", "--road", "C", "--speed", "20", "--duration", "6", "--seed", "3",
                 "--skip", "1", "--gain", str(gain), "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    frame = pd.read_csv(out / "ride.csv", index_col=0)
    assert (out / "ride.png").stat().st_size > 1000
    assert "forces" in summary and summary["setup"]["fs_Hz"] == 500.0
    seat = frame["y8_ddot [m/s^2]"].to_numpy()[frame.index.to_numpy() >= 1.0]
    expected = vibration_metrics(seat, 500.0, "Wk")
    assert summary["metrics"]["y8_ddot"]["rms"] == pytest.approx(expected.rms, rel=1e-6)
    assert summary["metrics"]["y8_ddot"]["vdv"] == pytest.approx(expected.vdv, rel=1e-6)
    assert summary["metrics"]["y6_ddot"]["weighting"] == "We"
    # The occupant from the SEATS/BODIES metadata; a_v by ISO 2631-1 eq. 11 with k = 1, 0.63, 0.4.
    occupant, m = summary["occupant"], summary["metrics"]
    assert (occupant["z"], occupant["rx"], occupant["ry"]) == ("y8_ddot", "y6_ddot", "y7_ddot")
    expected_av = np.sqrt(m["y8_ddot"]["rms"] ** 2 + (0.63 * m["y6_ddot"]["rms"]) ** 2
                          + (0.4 * m["y7_ddot"]["rms"]) ** 2)
    assert occupant["a_v"] == pytest.approx(expected_av, rel=1e-12)


@pytest.mark.slow
def test_simulate_command_refuses_a_bad_gain_file_without_writing(tmp_path, capsys):
    bad = tmp_path / "gain.json"
    bad.write_text("{}")
    assert main(["simulate", "quarter2", "--gain", str(bad), "-o", str(tmp_path / "out")]) == 2
    assert "not a fullcar controller file" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_simulate_records_its_seed_rates_seat_and_body_only_and_runs_the_same_road_with_limits(tmp_path, capsys):
    """No --seed: one is drawn and recorded, and giving it back gives the same road; a negative seed is one
    clear error; ISO metrics only for seat and body (no wheel); travel, tyre load, the validity flags and
    the run with semi-active dampers and limits in the summary."""
    out = tmp_path / "a"
    assert main(["simulate", "full8", "--duration", "3", "--skip", "1", "-o", str(out)]) == 0
    first = json.loads((out / "summary.json").read_text())
    seed = first["setup"]["seed"]
    assert isinstance(seed, int) and seed >= 0
    again = tmp_path / "b"
    assert main(["simulate", "full8", "--duration", "3", "--skip", "1", "--seed", str(seed), "--semi-active",
                 "skyhook", "-o", str(again)]) == 0
    second = json.loads((again / "summary.json").read_text())
    assert second["metrics"] == first["metrics"] and second["setup"]["seed"] == seed
    assert set(first["metrics"]) == {"y5_ddot", "y6_ddot", "y7_ddot", "y8_ddot"}
    assert set(first["travel"]) == {f"suspension{i}_travel" for i in range(1, 5)}
    assert first["tyre_load"]["tyre1_load"]["static_N"] > 5000 and 0 < first["validity"]["P_lift_off"] < 1e-3
    assert second["with_limits"]["semi_active"] == "skyhook" and second["with_limits"]["min_tyre_load_N"] > 0
    capsys.readouterr()
    assert main(["simulate", "full8", "--seed", "-3", "-o", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert "--seed: must be an integer >= 0, got -3" in err and err.count("error") == 1
