"""The numbers of docs/control.md's section on estimation: LQG from what a car measures, against full-state LQ.

Run from the repository root (a few minutes):

    .venv/bin/python examples/estimation_study.py

Every controller is designed on the 7-DOF model with the seat lumped into the
body and applied to the 8-DOF car (``full8``); the true road is ISO 8608 class
C at 20 m/s, isotropic left/right coherence, exact wheelbase delay; the sensor
noise is that of the sensor set's file.
"""

from fullcar.design import design, lqg
from fullcar.design.discrete import continuous_covariance, discretise, sampled_covariance
from fullcar.design.estimation_cost import estimation_cost, ride_measures
from fullcar.design.evaluate import margins
from fullcar.design.estimation import input_margins
from fullcar.design.robustness import robustness_table
from fullcar.vehicle import Vehicle

SCHEMES = ("li-chen", "balanced", "comfort")
RECOVERY = 1e6  # N²/Hz of loop-transfer recovery noise at each actuator


def controllers(seven, scheme):
    return {"full-state LQ": design(seven, scheme),
            "LQG (production)": lqg(seven, scheme, "production"),
            "LQG (production+preview)": lqg(seven, scheme, "production+preview"),
            f"LQG (production), LTR {RECOVERY:g} N^2/Hz": lqg(seven, scheme, "production", recovery=RECOVERY)}


def loop_margins(loop):
    return input_margins(loop) if loop.law == "output-feedback" else margins(loop)


def main() -> None:
    plant, seven = Vehicle("full8"), Vehicle("full7", seat="lump")
    print("## Full-state LQ against LQG (spectral, sensor noise included; margins at the plant input)\n")
    head = ("seat a_w", "pitch", "travel", "load/stat", "sigma", "at Hz", "GM low", "GM high", "PM deg", "noise share")
    print(f"{'case':<52}" + "".join(f"{h:>12}" for h in head))
    rows = {"passive": ride_measures(plant)}
    print(f"{'passive':<52}{rows['passive']['comfort [m/s^2]']:>12.4g}{rows['passive']['pitch rms [rad/s^2]']:>12.4g}"
          f"{rows['passive']['travel rms max [m]']:>12.4g}{rows['passive']['tyre load rms / static max [-]']:>12.4g}")
    for scheme in SCHEMES:
        for case, controller in controllers(seven, scheme).items():
            loop = controller.close(plant)
            m = ride_measures(loop)
            g = loop_margins(loop)
            values = (m["comfort [m/s^2]"], m["pitch rms [rad/s^2]"], m["travel rms max [m]"],
                      m["tyre load rms / static max [-]"], g["sigma_min"], g["at_hz"], g["gain_margin"][0], g["gain_margin"][1],
                      g["phase_margin_deg"], m.get("noise share of comfort [-]", 0.0))
            print(f"{scheme + ' / ' + case:<52}" + "".join(f"{v:>12.4g}" for v in values))

    print("\n## Per scheme: full-state LQ, LQG, LQG at 1 kHz (covariance, one road model: rates low-passed at "
          "50 Hz, Pade order 8)\n")
    cost = estimation_cost(seven, SCHEMES, "production", plant=plant, rate=1000.0)
    keys = ("comfort rms [m/s^2]", "pitch rms [rad/s^2]", "travel rms max [m]", "tyre load rms / static max [-]",
            "comfort rms / LQ [-]", "travel rms max / LQ [-]", "tyre load rms / static max / LQ [-]")
    short = ("seat", "pitch", "travel", "load/stat", "seat/LQ", "travel/LQ", "load/LQ")
    print(f"{'scheme':<10}{'case':<34}" + "".join(f"{s:>11}" for s in short))
    for row in cost:
        print(f"{row['scheme']:<10}{row['case']:<34}" + "".join(f"{row[k]:>11.4g}" for k in keys))

    print("\n## The discrete controller against the continuous one (li-chen, production; largest RMS difference)\n")
    controller = lqg(seven, "li-chen", "production")
    names = ["y8_ddot", "y7_ddot", "suspension1_travel", "suspension3_travel", "tyre1_load", "tyre3_load"]
    reference = continuous_covariance(controller, plant, names)
    for rate in (250.0, 500.0, 1000.0, 2000.0, 4000.0):
        sampled = sampled_covariance(discretise(controller, rate), plant, names)
        worst = max(abs(sampled[k] / reference[k] - 1) for k in names)
        print(f"{rate:>7g} Hz: {worst * 100:.3f} %")

    print(f"\n## Robustness: the nominal balanced controllers on perturbed cars (comfort ratio: seat a_w over the "
          f"passive car's)\n")
    nominal = {"LQ": design(seven, "balanced"), "LQG": lqg(seven, "balanced", "production"),
               "LQG+LTR": lqg(seven, "balanced", "production", recovery=RECOVERY)}
    print(f"{'car':<24}{'controller':<10}{'stable':>8}{'max Re pole':>14}{'comfort ratio':>15}{'sigma_min':>11}")
    for row in robustness_table(nominal, plant):
        print(f"{row['car']:<24}{row['controller']:<10}{str(row['stable']):>8}{row['max pole real [1/s]']:>14.4g}"
              f"{row['comfort ratio [-]']:>15.4g}{row['sigma_min(I+L) [-]']:>11.4g}")


if __name__ == "__main__":
    main()
