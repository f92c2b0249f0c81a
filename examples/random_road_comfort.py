"""Random-road time simulation with ISO 2631-1 comfort metrics.

The 8-DOF car, passive and with the ``comfort`` LQ controller (designed on
the 7-DOF model, applied road-relative), drives over the same ISO 8608
class C road at 20 m/s: isotropic left/right coherence, exact wheelbase
delay (``fullcar.analysis.timesim.simulate_road``). On the seat's vertical
acceleration ``fullcar.comfort.vibration_metrics`` gives the Wk-weighted RMS
a_w, MTVV, VDV and the crest factor. The first seconds (start from rest) are
dropped. The frequency-domain a_w of the same road
(``fullcar.analysis.road_response`` + ``fullcar.comfort.weighted_rms``) is
printed beside it: the two agree to within the scatter of one finite record.

Run from the repository root (``--quick``: 20 s of road instead of 120 s):

    python examples/random_road_comfort.py [--quick]
"""

from __future__ import annotations

import argparse

import numpy as np

from fullcar.analysis import road_response, simulate_road
from fullcar.comfort import comfort_reactions, vibration_metrics, weighted_rms
from fullcar.design import design
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle

SEAT = "y8_ddot"
FS = 400.0        # Hz: above 2 × the road band's 2.83 cycles/m × 20 m/s
SKIP = 5.0        # s of start-up transient left out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="20 s of road (for the tests)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    duration = 20.0 if args.quick else 120.0
    spectrum, speed = RoadSpectrum.from_class("C"), 20.0

    car = Vehicle("full8")
    controller = design(Vehicle("full7", seat="lump"), "comfort", variant="independent", speed=speed)
    systems = {"passive": car, "comfort LQ": controller.close(car)}
    f = np.geomspace(0.2, 50.0, 1500)

    print(f"seat ({SEAT}), ISO 8608 class C at {speed:g} m/s, {duration:g} s at {FS:g} Hz, seed {args.seed}")
    print(f"{'system':<12}{'a_w [m/s²]':>12}{'MTVV':>9}{'VDV [m/s^1.75]':>16}{'crest':>8}"
          f"{'a_w spectral':>14}  ISO 2631-1 comfort")
    for name, system in systems.items():
        run = simulate_road(system, spectrum, speed, duration, [SEAT], fs=FS, seed=args.seed)
        seat = run.of(SEAT)[0][run.time >= SKIP]      # realisation 0 of (R, N)
        metrics = vibration_metrics(seat, FS, "Wk")
        psd = road_response(system, spectrum, speed, f, [SEAT]).of(SEAT)
        spectral = weighted_rms(f, psd, "Wk")
        print(f"{name:<12}{metrics.rms:>12.4f}{metrics.mtvv:>9.4f}{metrics.vdv:>16.4f}{metrics.crest_factor:>8.2f}"
              f"{spectral:>14.4f}  {' / '.join(comfort_reactions(metrics.rms))}")


if __name__ == "__main__":
    main()
