"""A small parameter sweep: suspension stiffness against comfort and road holding.

The four suspension springs of the 8-DOF car (k2, k4 front; k6, k8 rear) are
scaled together from 60 % to 140 % of the default car's values
(``Vehicle.with_parameters``), and each car is driven over an ISO 8608
class C road at 20 m/s (``fullcar.analysis.road_response``: exact output
PSDs for isotropic coherence and the exact wheelbase delay). Printed per
stiffness: the seat's RMS and Wk-weighted a_w, the largest working-space
RMS and the largest dynamic tyre load RMS over the static wheel load.

Run from the repository root (a few seconds; ``--quick``: three stiffnesses):

    python examples/parameter_sweep.py [--quick]

For thousands of parameter sets, ``fullcar.analysis.batch`` computes RMS
values from ``state_space_batch`` without a Python loop.
"""

from __future__ import annotations

import argparse

import numpy as np

from fullcar.analysis import road_response
from fullcar.comfort import weighted_rms
from fullcar.design.evaluate import static_tyre_loads
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle

SPRINGS = ("k2", "k4", "k6", "k8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="three stiffnesses (for the tests)")
    scales = (0.6, 1.0, 1.4) if parser.parse_args().quick else (0.6, 0.8, 1.0, 1.2, 1.4)

    base = Vehicle("full8")
    spectrum, speed = RoadSpectrum.from_class("C"), 20.0
    f = np.geomspace(0.2, 50.0, 1500)
    travel = [f"suspension{i}_travel" for i in range(1, 5)]
    tyres = [e for e in base.module.ELEMENTS if base.module.ELEMENT_ROLES[e] == "tyre"]
    load = [f"{tyre}_load" for tyre in tyres]

    print(f"full8 on ISO 8608 class C at {speed:g} m/s; suspension springs {', '.join(SPRINGS)} scaled")
    print(f"{'scale':>6}{'k2 [N/m]':>10}{'seat rms [m/s²]':>17}{'a_w Wk [m/s²]':>15}{'travel [mm]':>13}"
          f"{'load/static':>13}")
    for scale in scales:
        car = base.with_parameters(**{k: scale * base.params[k] for k in SPRINGS})
        response = road_response(car, spectrum, speed, f, ["y8_ddot", *travel, *load])
        rms = response.rms()
        static = static_tyre_loads(car)   # N, per tyre element; springs do not change it
        print(f"{scale:>6.1f}{car.params['k2']:>10.0f}{rms['y8_ddot']:>17.4f}"
              f"{weighted_rms(f, response.of('y8_ddot'), 'Wk'):>15.4f}"
              f"{1e3 * max(rms[n] for n in travel):>13.2f}"
              f"{max(rms[n] / s for n, s in zip(load, static)):>13.4f}")


if __name__ == "__main__":
    main()
