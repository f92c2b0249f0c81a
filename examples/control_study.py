"""The numbers of docs/control.md: road-aware LQ on the 8-DOF car, every comparison the paper's claims need.

Run from the repository root (about a minute):

    .venv/bin/python examples/control_study.py

Every controller is designed on the 7-DOF model with the seat lumped into the
body and applied to the 8-DOF car (``full8``) through the kinematic map of the
shared elements; the true road is ISO 8608 class C at 20 m/s with isotropic
left/right coherence and the exact wheelbase delay.
"""

from fullcar.design import design
from fullcar.design.compare import compare
from fullcar.design.evaluate import evaluate
from fullcar.vehicle import Vehicle

COLUMNS = ("seat rms [m/s^2]", "seat a_w Wk [m/s^2]", "y7_ddot rms [rad/s^2]", "travel rms max [m]",
           "tyre load rms / static max [-]", "force rms max [N]", "step peak travel [m]",
           "step final travel [m]", "step final force [N]", "sigma_min(I+L) [-]", "phase margin [deg]",
           "wheel hop damping [-]")
SHORT = ("seat", "a_w Wk", "pitch", "travel", "load/stat", "force", "step trv", "final trv", "final F",
         "sigma", "PM deg", "hop zeta")


def show(title: str, table) -> None:
    print(f"\n## {title}\n")
    width = max(len(r["case"]) for r in table.rows) + 2
    print(f"{'case':<{width}}" + "".join(f"{s:>11}" for s in SHORT))
    for row in table.rows:
        print(f"{row['case']:<{width}}" + "".join(f"{row[c]:>11.4g}" for c in COLUMNS))


def main() -> None:
    plant, seven = Vehicle("full8"), Vehicle("full7", seat="lump")
    show("Schemes x road models (fullcar compare)", compare(["comfort", "balanced", "road-holding", "li-chen"],
                                                            plant, seven))
    systems = {"passive": plant}
    for order in (2, 4, 6, 8, 10):
        systems[f"li-chen / preview, Pade order {order}"] = design(seven, "li-chen", variant="preview",
                                                                   pade_order=order).close(plant)
    show("Pade order of the preview (convergence)", evaluate(systems))
    systems = {"passive": plant}
    for name in ("li-chen", "comfort"):
        for model, label in ((seven, "7-DOF design"), (plant, "8-DOF design")):
            systems[f"{name} / preview, {label}"] = design(model, name, variant="preview").close(plant)
    show("Design model: 7-DOF (seat lumped) against 8-DOF", evaluate(systems))
    systems = {"passive": plant}
    for name in ("li-chen", "comfort"):
        controller = design(seven, name, variant="independent")
        systems[f"{name}, road-relative"] = controller.close(plant)
        systems[f"{name}, absolute u = -Kx"] = controller.close(plant, law="absolute")
    show("Road-relative against the paper's absolute law", evaluate(systems))


if __name__ == "__main__":
    main()
