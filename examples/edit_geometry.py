"""Edit a model's geometry in its spec, regenerate it and re-import it.

The half car with a seat (``half5``) has its seat mounted ``l_s`` behind the
body's centre of mass. This script copies the shipped spec into a temporary
folder under a name of its own (``my_half5``: a user's model may not reuse a
shipped model's name), generates it there with ``fullcar generate SPEC --out DIR``, then
moves the seat mount forward of the centre of mass (``x = "-l_s"`` becomes
``x = "l_s"``: an edit of the geometry, not of a parameter value),
regenerates, reloads the module in the same session and compares the seat's
ISO 2631-1 weighted acceleration on a class C road at 20 m/s.

Run from anywhere (a few seconds):

    python examples/edit_geometry.py
"""

from __future__ import annotations

import importlib
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from fullcar.analysis import road_response
from fullcar.comfort import weighted_rms
from fullcar.derive.spec import model_path
from fullcar.parameters import default_parameters
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle

SEAT_BEHIND = 'x = "-l_s"'
SEAT_AHEAD = 'x = "l_s"'
NAME = "my_half5"


def generate(spec: Path, out: Path) -> None:
    """`fullcar generate SPEC --out DIR`, with this interpreter's fullcar."""
    subprocess.run([sys.executable, "-m", "fullcar.cli", "generate", str(spec), "--out", str(out)],
                   check=True, capture_output=True, text=True)


def seat_comfort(module) -> tuple[float, float]:
    """Seat RMS and Wk-weighted a_w (m/s²) of the generated ``module`` with the default car."""
    car = Vehicle(module, dict(default_parameters("half5")))   # the shipped half5's values, SI units
    f = np.geomspace(0.2, 50.0, 800)
    psd = road_response(car, RoadSpectrum.from_class("C"), 20.0, f, ["z_s_ddot"]).of("z_s_ddot")
    return float(np.sqrt(np.trapezoid(psd, f))), weighted_rms(f, psd, "Wk")


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / f"{NAME}.toml"
        text = model_path("half5").read_text(encoding="utf-8")
        if text.count(SEAT_BEHIND) != 1 or text.count('name = "half5"') != 1:
            raise SystemExit(f"the shipped half5 spec no longer has exactly one {SEAT_BEHIND!r} and one name")
        text = text.replace('name = "half5"', f'name = "{NAME}"')
        spec.write_text(text, encoding="utf-8")
        package = Path(tmp) / "my_models"
        generate(spec, package)
        sys.path.insert(0, tmp)
        try:
            module = importlib.import_module(f"my_models.{NAME}")
            before = seat_comfort(module)
            spec.write_text(text.replace(SEAT_BEHIND, SEAT_AHEAD), encoding="utf-8")
            generate(spec, package)
            module = importlib.reload(module)   # the regenerated file, same session
            after = seat_comfort(module)
        finally:
            sys.path.remove(tmp)
            sys.modules.pop(f"my_models.{NAME}", None)
            sys.modules.pop("my_models", None)
    l_s = default_parameters("half5")["l_s"]
    print(f"half5 seat on ISO 8608 class C at 20 m/s (seat mount {l_s:g} m from the centre of mass)")
    print(f"{'seat mount':<28}{'RMS [m/s²]':>12}{'a_w Wk [m/s²]':>16}")
    print(f"{'behind (shipped spec)':<28}{before[0]:>12.4f}{before[1]:>16.4f}")
    print(f"{'ahead (edited spec)':<28}{after[0]:>12.4f}{after[1]:>16.4f}")


if __name__ == "__main__":
    main()
