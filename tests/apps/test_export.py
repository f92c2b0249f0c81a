"""`fullcar export` writes the same matrices the generated module builds, in JSON, .mat and CSV."""

import csv
import io
import json

import numpy as np
import pytest
from scipy.io import loadmat

from fullcar.parameters import default_parameters, parameters_from_file
from fullcar.errors import InputError
from fullcar.generated import full8


@pytest.mark.slow
def test_json_has_the_contract_keys_and_the_module_matrices(tmp_path, cli):
    params = tmp_path / "p.toml"
    params.write_text("k2 = 21000.0\nm5 = 1500\n")
    result = cli("export", "full8", "--params", str(params), "--format", "json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert {"model", "parameters", "states", "inputs", "road_inputs", "A", "B", "G"} <= set(data)
    assert data["parameters"]["k2"] == 21000.0 and data["parameters"]["m5"] == 1500.0
    expected = full8.state_space(default_parameters("full8").with_values(k2=21000.0, m5=1500.0))
    for name, matrix in zip("ABG", expected):
        np.testing.assert_array_equal(np.array(data[name]), matrix)
    assert data["states"] == list(full8.STATES)


@pytest.mark.slow
def test_mat_and_csv(tmp_path, cli):
    target = tmp_path / "f8.mat"
    assert cli("export", "full8", "--format", "mat", "-o", str(target)).returncode == 0
    mat = loadmat(target)
    np.testing.assert_array_equal(mat["A"], full8.state_space(default_parameters("full8")).A)
    result = cli("export", "quarter2", "--format", "csv")
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == ["matrix", "row", "column", "value"]
    assert len(rows) == 1 + 4 * 4 + 4 * 1 + 4 * 2


@pytest.mark.slow
def test_bad_parameter_files_are_refused(tmp_path, cli):
    bad = tmp_path / "bad.toml"
    bad.write_text('k2 = "soft"\nm5 = nan\n')
    with pytest.raises(InputError) as info:
        parameters_from_file(bad, "full8")
    assert "k2: expected a number" in str(info.value) and "m5: not finite" in str(info.value)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("k99 = 1.0\n")
    result = cli("export", "full8", "--params", str(unknown))
    assert result.returncode == 2 and "'k99': unknown parameter" in result.stderr
    assert "Traceback" not in result.stderr
    result = cli("export", "full8", "--format", "mat")
    assert result.returncode == 2 and "give -o FILE.mat" in result.stderr
