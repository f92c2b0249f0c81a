"""`fullcar design` and `fullcar compare`: the JSON contract, the loop it describes, and clear refusals.

Reference for the gain in the file: the same design through the Python API, and the closed loop
rebuilt from the file's matrices alone (u = −K(x − X_r r)).
"""

import json

import numpy as np
import pytest

from fullcar.cli import main
from fullcar.design import design
from fullcar.vehicle import Vehicle

pytestmark = pytest.mark.slow  # the CLI end to end (or a subprocess) in every test


def test_design_json_holds_the_contract_keys_and_the_api_gain(tmp_path):
    path = tmp_path / "gain.json"
    assert main(["design", "full7", "--scheme", "balanced", "--preview", "--plant", "full8", "-o", str(path)]) == 0
    data = json.loads(path.read_text())
    for key in ("states", "inputs", "gain", "output_weights", "input_weights", "poles_rad_per_s", "margins",
                "road_offset", "measured", "actuator", "road_model"):
        assert key in data
    gain = np.array(data["gain"])
    assert gain.shape == (len(data["inputs"]), len(data["states"]))
    api = design(Vehicle("full7", seat="lump"), "balanced", variant="preview")
    assert data["states"] == list(api.states)
    assert np.allclose(gain, api.gain, rtol=1e-12)
    assert set(data["margins"]) == {"full7", "full8"} and data["margins"]["full8"]["sigma_min"] > 0


def test_the_file_alone_rebuilds_the_road_relative_law(tmp_path):
    """u from the JSON's gain and X_r equals the loop's actuator force for a random state and road."""
    path = tmp_path / "gain.json"
    assert main(["design", "full7", "--scheme", "li-chen", "-o", str(path)]) == 0
    data = json.loads(path.read_text())
    car = Vehicle("full7", seat="lump")
    loop = design(car, "li-chen").close(car)
    rng = np.random.default_rng(4)
    x, r, rdot = rng.normal(size=14), rng.normal(size=4), rng.normal(size=4)
    K, X = np.array(data["gain"]), np.array(data["road_offset"]["X_r"])
    forces = loop.road_matrices([f"{u}_force" for u in car.inputs])
    assert np.allclose(-K @ (x - X @ r), forces.C @ x + forces.D @ np.concatenate([r, rdot]), rtol=1e-10)


@pytest.mark.parametrize("argv, message", [
    (["design", "full7", "--scheme", "nosuch"], "shipped scheme"),
    (["design", "quarter2", "--scheme", "li-chen"], "match none of the model's outputs"),
    (["design", "full7", "--scheme", "li-chen", "--speed", "-3"], "speed: must be > 0"),
    (["design", "full7", "--scheme", "li-chen", "--coherence", "filters"],
     "--coherence is now --coherence-form: use --coherence-form filters"),
    (["design", "full7", "--scheme", "li-chen", "--coherence"], "use --coherence-form filters"),
])
def test_design_refuses_bad_input_in_one_line_with_exit_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_design_refuses_preview_on_a_model_without_axles_one_behind_another(tmp_path, capsys):
    scheme = tmp_path / "q.toml"
    scheme.write_text('[scheme]\nname = "q"\nvariant = "preview"\n[outputs]\nz_s_ddot = 1.0\n'
                      '[inputs]\nreference = 1000.0\n', encoding="utf-8")
    assert main(["design", "quarter2", "--scheme", str(scheme)]) == 2
    assert "one behind another" in capsys.readouterr().err


def test_compare_writes_the_table_and_its_plots(tmp_path):
    out = tmp_path / "cmp"
    assert main(["compare", "--schemes", "road-holding", "--variants", "preview", "-o", str(out)]) == 0
    rows = json.loads((out / "comparison.json").read_text())["rows"]
    cases = [r["case"] for r in rows]
    assert cases[0] == "passive" and "road-holding / preview" in cases and any("absolute" in c for c in cases)
    by = {r["case"]: r for r in rows}
    key = "tyre load rms / static max [-]"
    assert by["road-holding / preview"][key] < by["passive"][key]
    assert (out / "comparison.csv").exists() and (out / "seat_psd.png").exists() and (out / "step.png").exists()
