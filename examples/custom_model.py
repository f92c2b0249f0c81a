"""A model of your own, end to end: write a spec, generate it, use it.

The script writes a quarter car with a driver seat (3 DOF: seat, body, wheel)
as a TOML spec into a temporary folder, generates its NumPy module with
``fullcar generate SPEC --out DIR`` and imports it. A ``Vehicle`` built on
the module, with the script's own parameter values (SI units), gives

- the modes (natural frequencies, damping ratios, dominant coordinates);
- the seat's acceleration PSD on an ISO 8608 class C road at 20 m/s
  (``fullcar.analysis.road_response``), its RMS and ISO 2631-1 Wk-weighted
  a_w (``fullcar.comfort.weighted_rms``), beside the same RMS computed by hand
  from the generated matrices, |H(i2πf)|² G(f);
- the exact response to a 5 cm step (``fullcar.analysis.road_event_response``).

Run from anywhere (a few seconds):

    python examples/custom_model.py
"""

from __future__ import annotations

import importlib
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from fullcar.analysis import road_event_response, road_response
from fullcar.comfort import weighted_rms
from fullcar.road import RoadSpectrum, step
from fullcar.vehicle import Vehicle

SPEC = '''
[model]
name = "quarter3"
title = "Quarter car with seat (3 DOF)"

[[parameters]]
name = "m_seat"
kind = "mass"
description = "seat and driver"

[[parameters]]
name = "m_body"
kind = "mass"
description = "quarter of the body"

[[parameters]]
name = "m_wheel"
kind = "mass"
description = "wheel, unsprung"

[[parameters]]
name = "k_seat"
kind = "stiffness"

[[parameters]]
name = "c_seat"
kind = "damping"

[[parameters]]
name = "k_s"
kind = "stiffness"

[[parameters]]
name = "c_s"
kind = "damping"

[[parameters]]
name = "k_t"
kind = "stiffness"

[[parameters]]
name = "c_t"
kind = "damping"

[[coordinates]]
name = "z_seat"
kind = "translation"

[[coordinates]]
name = "z_body"
kind = "translation"

[[coordinates]]
name = "z_wheel"
kind = "translation"

[[inputs]]
name = "u"

[[road_inputs]]
name = "z_0"

[[bodies]]
name = "seat"
mass = "m_seat"
heave = "z_seat"

[[bodies]]
name = "body"
mass = "m_body"
heave = "z_body"

[[bodies]]
name = "wheel"
mass = "m_wheel"
heave = "z_wheel"

[[elements]]
name = "cushion"
role = "seat"
upper = "seat"
lower = "body"
stiffness = "k_seat"
damping = "c_seat"

[[elements]]
name = "suspension"
role = "suspension"
upper = "body"
lower = "wheel"
stiffness = "k_s"
damping = "c_s"
force = "u"

[[elements]]
name = "tyre"
role = "tyre"
upper = "wheel"
lower = "road.z_0"
stiffness = "k_t"
damping = "c_t"
'''

PARAMS = {  # SI units: kg, N/m, N·s/m
    "m_seat": 80.0, "m_body": 400.0, "m_wheel": 35.0,
    "k_seat": 5.0e4, "c_seat": 1.0e3, "k_s": 1.7e4, "c_s": 1.0e3, "k_t": 1.8e5, "c_t": 0.0,
}


def build(tmp: Path):
    """Write the spec, run `fullcar generate SPEC --out DIR`, import the module."""
    spec = tmp / "quarter3.toml"
    spec.write_text(SPEC, encoding="utf-8")
    subprocess.run([sys.executable, "-m", "fullcar.cli", "generate", str(spec), "--out", str(tmp / "my_models")],
                   check=True, capture_output=True, text=True)
    sys.path.insert(0, str(tmp))
    try:
        return importlib.import_module("my_models.quarter3")
    finally:
        sys.path.remove(str(tmp))


def seat_psd(model, f: np.ndarray, spectrum: RoadSpectrum, speed: float) -> np.ndarray:
    """One-sided PSD (m²/s⁴/Hz) of the seat acceleration: |H(i2πf)|² G(f), H from road height to seat."""
    A, _, G = model.state_space(PARAMS)
    C, _, D_road = model.output_matrices(PARAMS)
    row = model.OUTPUTS.index("z_seat_ddot")
    s = 2j * np.pi * f
    X = np.linalg.solve(s[:, None, None] * np.eye(A.shape[0]) - A, np.broadcast_to(G, (f.size,) + G.shape))
    Hw = C[row] @ X + D_road[row]          # (F, 2): per road height and per road rate
    H = Hw[:, 0] + s * Hw[:, 1]            # a road rate is i2πf times the height
    return np.abs(H) ** 2 * spectrum.temporal_psd_hz(f, speed)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        model = build(Path(tmp))
    car = Vehicle(model, PARAMS)
    print(f"{model.MODEL}: coordinates {', '.join(model.COORDINATES)}; outputs {len(model.OUTPUTS)}\n")
    print(car.modes().table())

    spectrum, speed = RoadSpectrum.from_class("C"), 20.0
    f = np.geomspace(0.2, 50.0, 1500)
    psd = road_response(car, spectrum, speed, f, ["z_seat_ddot"]).of("z_seat_ddot")
    by_hand = seat_psd(model, f, spectrum, speed)
    print(f"\nISO 8608 class C at {speed:g} m/s: seat RMS {np.sqrt(np.trapezoid(psd, f)):.6f} m/s² "
          f"(by hand from the generated matrices: {np.sqrt(np.trapezoid(by_hand, f)):.6f}), "
          f"Wk-weighted a_w {weighted_rms(f, psd, 'Wk'):.4f} m/s²")

    t = np.linspace(0.0, 3.0, 1501)
    event = step(0.05, car.road_input_positions(), speed)
    response = road_event_response(car, event, t, outputs=["z_seat_ddot", "suspension_travel"])
    seat, travel = response.of("z_seat_ddot"), response.of("suspension_travel")
    print(f"5 cm step: seat peak {np.abs(seat).max():.3f} m/s², travel peak {np.abs(travel).max() * 1e3:.1f} mm, "
          f"travel at {t[-1]:g} s {travel[-1] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
