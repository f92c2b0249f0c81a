"""The comparison of control schemes × road-model variants on one plant, and its files.

Passive first, then every scheme under every variant (designed on the design
model, applied road-relative to the plant), and, for contrast, the paper's
absolute-state law of the first scheme. Written as ``comparison.csv``,
``comparison.json`` (strict JSON: not-applicable values and unbounded
margins null), ``seat_psd.png`` and ``step.png``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from fullcar.road import RoadSpectrum

from .evaluate import ComparisonTable, evaluate
from .roadmodel import VARIANTS
from .synthesis import design

__all__ = ["compare", "write_comparison"]


def compare(schemes, plant, design_model, *, variants=VARIANTS, spectrum: RoadSpectrum | None = None,
            speed: float = 20.0, absolute: bool = True, coherence: str = "filters",
            time_domain: float = 0.0) -> ComparisonTable:
    """Evaluate passive and every scheme × variant on ``plant`` (see :func:`fullcar.design.evaluate.evaluate`).

    Parameters
    ----------
    schemes : list of str or Scheme
        Shipped names, file paths or :class:`Scheme` objects.
    plant, design_model : Vehicle
        The car the controllers act on, and the model they are designed on.
    variants : sequence of str
        Road models of the design (default all three).
    spectrum : RoadSpectrum, optional
        The true road (default ISO 8608 class C), isotropic coherence, exact delay.
    speed : float
        m/s.
    absolute : bool
        Also show the first scheme's gain under the paper's absolute law u = −Kx.
    coherence : {"filters", "correlated"}
        How coherence enters "preview+coherence".
    time_domain : float
        s of random road to simulate with saturating actuators (0: skip).
    """
    spectrum = spectrum or RoadSpectrum.from_class("C")
    systems = {"passive": plant}
    first = None
    for scheme in schemes:
        for variant in variants:
            controller = design(design_model, scheme, variant=variant, speed=speed, spectrum=spectrum,
                                coherence=coherence)
            systems[controller.label] = controller.close(plant)
            first = first or controller
    if absolute and first is not None:
        loop = first.close(plant, law="absolute")
        systems[loop.label] = loop
    table = evaluate(systems, spectrum=spectrum, speed=speed, time_domain=time_domain)
    table.setup.update({"design model": design_model.model, "variants": list(variants)})
    return table


def _strict(value):
    """Strict JSON: a value that is not applicable (NaN) or unbounded (an infinite gain margin) is null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_comparison(table: ComparisonTable, out: str | Path) -> list[Path]:
    """Write the table (CSV, JSON) and its figures into folder ``out`` as a set; returns the paths.

    The files go to a staging folder first (:func:`fullcar.files.atomic_directory`): a failed or
    interrupted run leaves the old set.
    """
    from fullcar.files import atomic_directory

    out = Path(out)
    with atomic_directory(out) as staging:
        written = _write_files(table, staging)
    return [out / p.relative_to(staging) for p in written]


def _write_files(table: ComparisonTable, out: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    files = [table.to_csv(out / "comparison.csv")]
    doc = {"setup": table.setup, "rows": [{k: _strict(v) for k, v in row.items()} for row in table.rows]}
    path = out / "comparison.json"
    path.write_text(json.dumps(doc, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    files.append(path)
    fig = table.plot(table.setup["seat signal"])
    files.append(out / "seat_psd.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4))
    travel = table.setup["travel signals"][0]
    for case, (t, outputs) in table.steps.items():
        ax.plot(t, outputs[travel], "--" if case == "passive" else "-", lw=1, label=case)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{travel} [m]")
    ax.set_title(f"step of {table.setup['step height [m]']} m under every wheel")
    ax.legend(fontsize="xx-small")
    fig.tight_layout()
    files.append(out / "step.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    return files
