"""`fullcar road` writes time, distance and the four wheel inputs with units in the header."""

import csv

import numpy as np
import pytest

from fullcar.parameters import default_parameters
from fullcar.generated import full8

pytestmark = pytest.mark.slow  # the CLI end to end (or a subprocess) in every test


def test_road_csv_has_units_and_the_wheelbase_delay(tmp_path, cli):
    out = tmp_path / "road.csv"
    result = cli("road", "--class", "C", "--speed", "20", "--length", "500", "--seed", "1", "--coherence", "isotropic",
                 "-o", str(out))
    assert result.returncode == 0, result.stderr
    with open(out) as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["time [s]", "distance [m]", "y01 [m]", "y02 [m]", "y03 [m]", "y04 [m]"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (10_000, 6)
    np.testing.assert_allclose(data[:, 0] * 20, data[:, 1], rtol=1e-8, atol=1e-9)
    p = default_parameters("full8")
    wheelbase = p["L1"] + p["L2"]
    lag = int(round(wheelbase / 0.05))
    # 2.885 m is 57.7 samples: the rear input is the front one shifted by a
    # non-integer lag, so compare against linear interpolation of the front.
    shifted = np.interp(data[lag:, 1] - wheelbase, data[:, 1], data[:, 2])
    assert np.abs(shifted - data[lag:, 4]).max() < 0.05 * np.abs(data[:, 2]).max()
    again = cli("road", "--class", "C", "--speed", "20", "--length", "500", "--seed", "1")
    assert again.returncode == 0 and again.stdout.splitlines()[1] == ",".join(rows[1])


@pytest.mark.parametrize("args, message", [
    (["--class", "Q", "--speed", "20", "--length", "100"], "road_class: must be one of"),
    (["--speed", "0", "--length", "100"], "speed: must be > 0"),
    (["--speed", "10", "--length", "-5"], "length: must be > 0"),
])
def test_road_cli_errors_are_clear(args, message, cli):
    result = cli("road", *args)
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr


def test_full8_contacts_are_where_the_paper_equations_put_them():
    p = default_parameters("full8")
    np.testing.assert_allclose(full8.road_input_positions(p), [
        [p["L1"], p["B"] / 2], [p["L1"], -p["B"] / 2], [-p["L2"], p["B"] / 2], [-p["L2"], -p["B"] / 2]])
