"""The numbers of docs/limits.md: passive, semi-active and active cars with and without the car's limits.

Run from the repository root (a few minutes, one core):

    OPENBLAS_NUM_THREADS=1 .venv/bin/python examples/limits_study.py

The 8-DOF car (``full8``) with the default car's limits (``[limits]`` of
``data/passenger_car.toml``: stops, tyre lift-off, asymmetric digressive
dampers, 3 kN actuators) on ISO 8608 class C at 20 m/s (30 s at 500 Hz, the
same realisation, seed 1, for every case; the first 2 s left out) and on the
paper's step (5 cm under the left wheels at 20 m/s, 3 s at 1 kHz). Active:
the ``li-chen`` and ``comfort`` schemes designed on the 7-DOF model with the
seat lumped. Semi-active: the shipped semi-active schemes. Nothing is tuned
to these numbers.
"""

import numpy as np

from fullcar.design import design, semi_active_law
from fullcar.design.limited import limited_comparison
from fullcar.limits import default_limits
from fullcar.road import RoadSpectrum, step
from fullcar.vehicle import Vehicle

COLUMNS = (("seat a_w Wk [m/s^2]", "seat a_w", 1), ("travel peak [m]", "travel mm", 1000),
           ("min tyre load [N]", "min load N", 1), ("time off ground [s]", "off ms", 1000),
           ("actuator mean power max [W]", "act. W", 1), ("actuator energy [kJ/km]", "kJ/km", 1),
           ("damper power total [W]", "damper W", 1),
           ("step peak seat [m/s^2]", "step seat", 1), ("step travel peak [m]", "step mm", 1000),
           ("step min tyre load [N]", "step load N", 1), ("step time off ground [s]", "step off ms", 1000),
           ("step actuator peak power max [W]", "step act. W", 1))


def main() -> None:
    car = Vehicle("full8")
    design_model = Vehicle("full7", seat="lump")
    cases = {"passive": car}
    for name in ("skyhook", "groundhook", "hybrid", "clipped-optimal"):
        cases[name] = semi_active_law(car, name)
    for name in ("li-chen", "comfort"):
        cases[f"active {name}"] = design(design_model, name, speed=20.0).close(car)
    event = step(0.05, car.road_input_positions(), 20.0, start=0.1, side="left")
    rows = limited_comparison(car, cases, default_limits(car), spectrum=RoadSpectrum.from_class("C"), speed=20.0,
                              duration=30.0, fs=500.0, seed=1, event=event,
                              event_time=np.arange(0.0, 3.0005, 0.001), skip=2.0)
    print("| case | limits | " + " | ".join(short for _, short, _ in COLUMNS) + " |")
    print("|---|---|" + "---:|" * len(COLUMNS))
    for row in rows:
        cells = [f"{row.get(key, float('nan')) * scale:.4g}" for key, _, scale in COLUMNS]
        print(f"| {row['case']} | {'default' if row['limits'] != 'none' else 'none'} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
