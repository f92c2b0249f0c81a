"""A generated module copied out alone runs with NumPy only, and refuses bad input clearly.

The module is copied into an empty folder and run in a fresh interpreter
started with ``-S`` (no site packages processed, so the installed fullcar is
not importable) and only NumPy's folder on its path. Reference: the spec's own
rules (k_s > 0, every parameter present) and the name it gives the module.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fullcar.generated

SCRIPT = r"""
import json, sys
sys.path.append(sys.argv[1])  # NumPy's folder, and nothing that holds fullcar
try:
    import fullcar
except ImportError:
    pass
else:
    raise SystemExit("fullcar is importable here: the test proves nothing")
import quarter2
good = json.loads(sys.argv[2])
A, B, G = quarter2.state_space(good)
results = {"A": A.tolist()}
for name, bad, batch in (("negative k_s", dict(good, k_s=-1.0), False), ("missing m_u", {k: v for k, v in good.items() if k != "m_u"}, False),
                         ("batch row", dict(good, c_s=[1500.0, -3.0]), True)):
    try:
        (quarter2.state_space_batch if batch else quarter2.state_space)(bad)
    except ValueError as exc:
        results[name] = f"{type(exc).__name__}: {exc}"
print(json.dumps(results))
"""


@pytest.mark.slow
def test_a_copied_module_without_fullcar_names_the_bad_value(tmp_path):
    shutil.copy(Path(fullcar.generated.__file__).parent / "quarter2.py", tmp_path / "quarter2.py")
    good = {"m_s": 400.0, "m_u": 40.0, "k_s": 2e4, "c_s": 1500.0, "k_t": 2e5, "c_t": 0.0}
    numpy_folder = str(Path(np.__file__).parent.parent)
    result = subprocess.run([sys.executable, "-S", "-c", SCRIPT, numpy_folder, json.dumps(good)], cwd=tmp_path,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert np.array(out["A"]).shape == (4, 4)
    assert out["negative k_s"] == ("ValueError: quarter2: 1 problem(s) in the parameters: "
                                   "k_s = -1.0 N/m: a stiffness must be > 0")
    assert "m_u: missing (unsprung mass" in out["missing m_u"] and "kg)" in out["missing m_u"]
    assert "c_s = [1500.0, -3.0] N*s/m: a damping must be >= 0" in out["batch row"]
