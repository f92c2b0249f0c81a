"""A generated model module on its own: plain NumPy, without fullcar or SymPy.

``generated/full8.py`` imports only NumPy, so it can be copied into any
project. This script copies it into a temporary folder and runs it in a fresh
interpreter in which importing ``fullcar`` or ``sympy`` fails, with the
default car's parameter values passed in as a plain dict (SI units). There it
builds A, B, G for one parameter set, prints the undamped body frequencies,
builds 5 sets at once with ``state_space_batch`` (the body mass from
1500 to 2100 kg), and shows the error a bad value gets without fullcar: a
``ValueError`` naming the parameter, its value and the rule.

Run from anywhere (a second or two):

    python examples/generated_alone.py
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from fullcar.parameters import default_parameters

# Runs in the fresh interpreter: fullcar and sympy are blocked, full8.py is found in the temporary folder.
ALONE = r'''
import json, sys
sys.modules["fullcar"] = None     # any `import fullcar...` now raises ImportError
sys.modules["sympy"] = None
sys.path.insert(0, sys.argv[1])
import numpy as np
import full8

params = json.loads(sys.argv[2])                       # name -> float, SI units
A, B, G = full8.state_space(params)
print(f"full8 alone: A {A.shape}, B {B.shape}, G {G.shape}; inputs {', '.join(full8.INPUTS)}")

M, C, K, F, K_r, C_r = full8.second_order(params)
omega2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
print("undamped natural frequencies [Hz]:", " ".join(f"{f:.2f}" for f in np.sort(np.sqrt(omega2)) / (2 * np.pi)))

masses = np.linspace(1500.0, 2100.0, 5)
batch = full8.state_space_batch(params | {"m5": masses})  # one array for m5, floats for the rest
heave = full8.STATES.index("y5_dot"), full8.STATES.index("y5")
print("body mass m5 [kg] and the heave row's stiffness term A[y5_dot, y5] [1/s²]:")
for m, a in zip(masses, batch.A[:, heave[0], heave[1]]):
    print(f"  {m:7.0f}  {a:9.3f}")
try:
    full8.state_space(params | {"k2": -17000.0})        # a negative spring: refused, by name
except ValueError as exc:
    print(f"bad input: {type(exc).__name__}: {exc}")
loaded = sorted(name for name in sys.modules if name.split(".")[0] in ("fullcar", "sympy") and sys.modules[name])
print("fullcar or sympy modules loaded:", loaded or "none")
'''


def main() -> None:
    source = Path(importlib.util.find_spec("fullcar.generated.full8").origin)
    params = {name: float(value) for name, value in default_parameters("full8").items()}
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(source, Path(tmp) / "full8.py")
        result = subprocess.run([sys.executable, "-c", ALONE, tmp, json.dumps(params)], capture_output=True,
                                text=True, cwd=tmp)
    if result.returncode != 0:
        raise SystemExit(f"the copied module failed on its own:\n{result.stderr}")
    print(result.stdout, end="")


if __name__ == "__main__":
    main()
