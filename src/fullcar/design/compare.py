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

from fullcar.errors import ArgumentTypeError
from fullcar.road import VARIANTS, RoadSpectrum, check_spectrum

from fullcar.validation import non_negative, time_samples
from fullcar.validation import speed as check_speed

from .evaluate import TIME_DOMAIN_FS, ComparisonTable, evaluate
from .synthesis import design

__all__ = ["compare", "write_comparison"]


def compare(schemes, plant, design_model, *, variants=VARIANTS, spectrum: RoadSpectrum | None = None,
            speed: float = 20.0, absolute: bool = True, coherence_form: str = "filters",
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
    coherence_form : {"filters", "correlated"}
        How coherence enters "preview+coherence".
    time_domain : float
        s of random road to simulate with saturating actuators (0: skip).

    Returns
    -------
    ComparisonTable
        Rows ``passive``, then ``<scheme> / <variant>`` for every scheme and
        variant, then the absolute-law contrast.

    Examples
    --------
    On the quarter car, the absolute law holds the body down after a step:

    >>> from fullcar.design import Scheme
    >>> from fullcar.design.compare import compare
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> scheme = Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0)
    >>> table = compare([scheme], car, car, variants=("independent",))
    >>> for row in table.rows:
    ...     print(f"{row['case']:48} {row['step final travel [m]'] * 1000:5.1f} mm")
    passive                                            0.0 mm
    ride / independent                                 0.0 mm
    ride / independent [absolute law, unrealisable]   26.9 mm
    """
    spectrum = RoadSpectrum.from_class("C") if spectrum is None else check_spectrum(spectrum)
    for name, value in (("schemes", schemes), ("variants", variants)):
        if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)):
            raise ArgumentTypeError(f"{name}: expected a list, e.g. ['comfort'], got {type(value).__name__} "
                                    f"{value!r}"[:200])
    check_speed("speed", speed)  # before any design: the budget and domain of evaluate's, up front
    if non_negative("time_domain", time_domain, "s"):
        time_samples("time_domain", time_domain, TIME_DOMAIN_FS)
    systems = {"passive": plant}
    first = None
    for scheme in schemes:
        for variant in variants:
            controller = design(design_model, scheme, variant=variant, speed=speed, spectrum=spectrum,
                                coherence_form=coherence_form)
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

    Parameters
    ----------
    table : ComparisonTable
        From :func:`compare` or :func:`~fullcar.design.evaluate.evaluate`.
    out : str or Path
        The output folder (created if missing).

    Returns
    -------
    list of Path
        ``comparison.csv``, ``comparison.json``, ``seat_psd.png`` and ``step.png`` in ``out``.

    Examples
    --------
    >>> import json
    >>> from fullcar.design.compare import write_comparison
    >>> from fullcar.design.evaluate import evaluate
    >>> from fullcar.vehicle import Vehicle
    >>> paths = write_comparison(evaluate({"passive": Vehicle("quarter2")}), "comparison")
    >>> [p.name for p in paths]
    ['comparison.csv', 'comparison.json', 'seat_psd.png', 'step.png']
    >>> document = json.loads(paths[1].read_text())
    >>> document["setup"]["plant"], document["rows"][0]["case"], round(document["rows"][0]["wheel hop [Hz]"], 2)
    ('quarter2', 'passive', 11.89)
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
    fig.savefig(files[-1], dpi=200)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    travel = table.setup["travel signals"][0]
    for case, (t, outputs) in table.steps.items():
        ax.plot(t, 1e3 * outputs[travel], label=case, **table.case_style(case))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{travel} [mm] (positive = extension)")
    ax.set_title(f"{table.setup['step height [m]'] * 100:g} cm step under every wheel at "
                 f"{table.setup['speed [m/s]']:g} m/s, {table.setup['plant']}", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(out / "step.png")
    fig.savefig(files[-1], dpi=200)
    plt.close(fig)
    return files
