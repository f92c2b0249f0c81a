"""`fullcar design --sensors/--rate`, `simulate --gain` with an output feedback, `compare --sensors`."""

import json

import numpy as np
import pytest
from scipy import io

from fullcar.cli import main
from fullcar.design import load_controller, lqg
from fullcar.vehicle import Vehicle

pytestmark = pytest.mark.slow  # the CLI end to end in every test


def test_design_with_sensors_writes_the_output_feedback_and_its_plant_input_margins(tmp_path):
    path = tmp_path / "lqg.json"
    assert main(["design", "full7", "--scheme", "li-chen", "--sensors", "production", "--plant", "full8",
                 "-o", str(path)]) == 0
    data = json.loads(path.read_text())
    assert data["kind"] == "output-feedback" and set(data["margins"]) == {"full7", "full8"}
    api = lqg(Vehicle("full7", seat="lump"), "li-chen", "production")
    assert np.allclose(np.array(data["L"]), api.L, rtol=1e-12, atol=0)
    assert data["margins"]["full7"]["sigma_min"] < 0.01  # the LQG's lost margin, at the plant input


def test_design_at_a_rate_exports_mat_and_refuses_without_sensors(tmp_path, capsys):
    path = tmp_path / "ecu.mat"
    assert main(["design", "full7", "--scheme", "li-chen", "--sensors", "production", "--rate", "500",
                 "-o", str(path)]) == 0
    mat = io.loadmat(path)
    assert float(mat["sample_time_s"].item()) == 0.002 and mat["B"].shape[1] == 11
    assert main(["design", "full7", "--scheme", "li-chen", "--rate", "500"]) != 0
    assert "--rate, --recovery: need --sensors" in capsys.readouterr().err
    assert main(["design", "full7", "--scheme", "li-chen", "--rate", "0"]) != 0  # not the continuous controller
    assert "--rate, --recovery: need --sensors" in capsys.readouterr().err
    for rate in ("0", "1e9"):
        out = tmp_path / f"ecu-{rate}.json"
        assert main(["design", "full7", "--scheme", "li-chen", "--sensors", "production", "--rate", rate,
                     "-o", str(out)]) != 0
        assert "rate: must be in [1, 100000] Hz" in capsys.readouterr().err and not out.exists()


def test_simulate_runs_the_output_feedback_with_sensor_noise(tmp_path):
    path = tmp_path / "lqg.json"
    assert main(["design", "full7", "--scheme", "li-chen", "--sensors", "production", "-o", str(path)]) == 0
    assert isinstance(load_controller(path).close(Vehicle("full8")).controller.L, np.ndarray)
    out = tmp_path / "sim"
    assert main(["simulate", "full8", "--gain", str(path), "--duration", "4", "--skip", "1", "--seed", "3",
                 "-o", str(out)]) == 0
    assert any(out.iterdir())
