"""The package's data is found from any working directory, even one holding a clone named fullcar.

A folder ``fullcar/`` (a checkout of the project: no ``__init__.py`` at its top) in the
working directory can be taken by Python for the top-level package; the data is read
through ``importlib.resources`` from the package that holds it, so the default car and
the shipped specs still load. Reference: the values of the default car read in this
process.
"""

import json
import subprocess
import sys

import pytest

from fullcar.parameters import default_car

SCRIPT = """
import json
from fullcar.parameters import default_car
from fullcar.derive.spec import model_names
print(json.dumps({"k2": default_car()["k2"], "models": model_names()}))
"""


@pytest.mark.slow
def test_a_clone_named_fullcar_in_the_working_directory_does_not_hide_the_data(tmp_path):
    clone = tmp_path / "fullcar"
    for folder in ("src", "docs", "examples"):
        (clone / folder).mkdir(parents=True)
    (clone / "README.md").write_text("a checkout\n")
    result = subprocess.run([sys.executable, "-c", SCRIPT], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["k2"] == default_car()["k2"] and "full8" in out["models"]
