"""Design road-aware LQ controllers and compare them with the passive car.

Controllers are designed on the 7-DOF model with the seat lumped into the
body (``fullcar.design.design``) and applied to the 8-DOF car, road-relative
(u = −K(x − X_r r)). ``fullcar.design.compare.compare`` then evaluates the
passive car and every scheme × road model on an ISO 8608 class C road at
20 m/s: seat RMS and ISO 2631-1 a_w, working space, dynamic tyre load, actuator
force, the step response and the loop margins. ``--quick`` compares two
schemes without preview; the default compares three schemes with and
without wheelbase preview.

Run from the repository root (a few seconds; ``--quick`` for the tests):

    python examples/design_compare.py [--quick]

``fullcar compare`` is the same comparison from the command line.
"""

from __future__ import annotations

import argparse

from fullcar.design import design
from fullcar.design.compare import compare
from fullcar.design.evaluate import margins
from fullcar.vehicle import Vehicle

COLUMNS = {"seat a_w Wk [m/s^2]": "a_w Wk [m/s²]", "travel rms max [m]": "travel [m]",
           "tyre load rms / static max [-]": "load/static", "force rms max [N]": "force [N]",
           "step final travel [m]": "step final [m]", "sigma_min(I+L) [-]": "σ_min(I+L)"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two schemes, no preview (for the tests)")
    quick = parser.parse_args().quick
    plant, design_model = Vehicle("full8"), Vehicle("full7", seat="lump")

    # One design, looked at closely.
    controller = design(design_model, "comfort", variant="independent")
    loop = controller.close(plant)
    m = margins(loop)
    print(f"{controller.label}: gain {controller.gain.shape} on {len(controller.states)} states; "
          f"closed-loop poles max Re {loop.poles().real.max():.3f} 1/s; σ_min(I+L) {m['sigma_min']:.3f}, "
          f"phase margin {m['phase_margin_deg']:.1f}°")
    print("it measures:", "; ".join(controller.measured_signals()))

    schemes = ["comfort", "balanced"] if quick else ["comfort", "balanced", "road-holding"]
    variants = ("independent",) if quick else ("independent", "preview")
    table = compare(schemes, plant, design_model, variants=variants, absolute=False)
    width = max(len(row["case"]) for row in table.rows) + 2
    print(f"\nclass C, 20 m/s, on full8\n{'case':<{width}}" + "".join(f"{c:>15}" for c in COLUMNS.values()))
    for row in table.rows:
        print(f"{row['case']:<{width}}" + "".join(f"{row[c]:>15.4g}" for c in COLUMNS))


if __name__ == "__main__":
    main()
