"""The files of ``fullcar paper``: figures, CSVs, ``report.md`` and ``summary.json``, written as a set.

Every file is a pure function of the results: two runs write byte-identical
CSV, JSON, Markdown and SVG files (the SVG's ids are salted with a fixed
string and carry no date; :mod:`fullcar.paper.figures`).
"""

from __future__ import annotations

import csv
from dataclasses import asdict
from pathlib import Path

import numpy as np

__all__ = ["write", "FILES"]

#: Every file ``write`` makes.
FILES = ("fig2_model_comparison.png", "fig2_model_comparison.svg", "fig4_active_passive_psd.png",
         "fig4_active_passive_psd.svg", "fig5_step_response.png", "fig5_step_response.svg",
         "fig_control_laws.png", "fig_control_laws.svg", "schemes.csv", "psd.csv", "fig2.csv", "step.csv",
         "control_laws.csv", "control_laws_psd.csv", "estimation_cost.csv", "results.csv", "claims.csv",
         "limits_step.csv", "fig_limits_step.png", "fig_limits_step.svg", "report.md", "summary.json")


def write(results, out: Path, *, pending=None) -> list[Path]:
    """Write every output of a full run into ``out`` as a set.

    The files go to a staging folder first and move into ``out`` together
    (:func:`fullcar.files.atomic_directory`): a failed or interrupted run
    leaves the old set of files, never a mixture of old and new.

    Parameters
    ----------
    results : PaperResults
        A full run (``reproduce(..., full=True)``), its claims evaluated.
    out : Path
        The folder; created if missing.
    pending : callable, optional
        ``pending(results)`` fills in what the forked processes compute (the
        other conditions, the estimation cost, the step with limits); called
        after the figures, which need none of it, so both cores stay busy.
        Meanwhile another forked process draws two of the figures and writes
        the headline's CSVs.

    Returns
    -------
    list of Path
        The files written (:data:`FILES`), in ``out``.

    Examples
    --------
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.output import write
    >>> files = write(reproduce(), Path("paper"))  # doctest: +SKIP
    >>> from fullcar.paper.output import FILES
    >>> len(FILES)
    22
    """
    from fullcar.files import atomic_directory
    from fullcar.paper import figures  # noqa: F401 - matplotlib loaded before the staging folder exists

    with atomic_directory(out) as staging:
        written = _write_files(results, staging, pending=pending)
    return [out / path.relative_to(staging) for path in written]


def _csv(path: Path, header: list[str], rows) -> Path:
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
    return path


def _table_csv(path: Path, header: list[str], first, columns) -> Path:
    """A CSV of one column ``first`` (``%.6g``) and many float columns (``%.6e``), one format per row."""
    with open(path, "w", newline="", encoding="utf-8") as handle:
        csv.writer(handle, lineterminator="\n").writerow(header)
        data = np.column_stack([first] + list(columns))
        line = ",".join(["%.6g"] + ["%.6e"] * (data.shape[1] - 1)) + "\n"
        handle.writelines(line % tuple(row) for row in data)
    return path


def _psd_csv(path: Path, frequency, cases) -> Path:
    header = ["frequency [Hz]"] + [f"{c} | {o} [({u})^2/Hz]" for c, r in cases for o, u in zip(r.outputs, r.units)]
    return _table_csv(path, header, frequency, [r.psd[:, j] for _, r in cases for j in range(len(r.outputs))])


def _headline_files(results, out: Path, stems) -> list[Path]:
    """The figures ``stems`` and the CSVs of the headline run (all but what the forked work fills in)."""
    from fullcar.paper import figures

    files = figures.paper_figures(results, out, stems)
    table = results.rms_table()
    files.append(_csv(out / "schemes.csv", list(table[0]), ([f"{v:.10g}" if isinstance(v, float) else v
                                                              for v in row.values()] for row in table)))
    files.append(_psd_csv(out / "psd.csv", results.frequency,
                          [("passive", results.passive_psd)] + list(results.active_psd.items())))
    files.append(_psd_csv(out / "fig2.csv", results.frequency, list(results.fig2.items())))
    cases = [("passive", results.passive_step)] + list(results.active_step.items())
    names = ("y5_ddot", "y8_ddot", "suspension1_travel", "suspension2_travel")
    files.append(_table_csv(out / "step.csv", ["time [s]"] + [f"{c} | {n} [{s.units[s.outputs.index(n)]}]"
                                                              for c, s in cases for n in names],
                            results.passive_step.time, [s.of(n) for _, s in cases for n in names]))
    files.append(results.control_laws.to_csv(out / "control_laws.csv"))
    law_cases = list(results.control_laws.psd)
    seat = results.control_laws.setup["seat signal"]
    pitch = "y7_ddot"
    files.append(_table_csv(out / "control_laws_psd.csv",
                            ["frequency [Hz]"] + [f"{c} | {n} [({u})^2/Hz]" for c in law_cases
                                                  for n, u in ((seat, "m/s^2"), (pitch, "rad/s^2"))],
                            results.frequency, [results.control_laws.psd[c][1][n] for c in law_cases
                                                for n in (seat, pitch)]))
    return files


#: Figures a forked process draws, with the headline's CSVs, while this one draws the others (measured: about
#: 0.6 s of CPU there, 0.3 s here, which then waits for the other forked work and writes the rest).
_FORKED_FIGURES = ("fig5_step_response", "fig_control_laws")


def _write_files(results, out: Path, pending=None) -> list[Path]:
    from fullcar.design.estimation_cost import write_estimation_cost
    from fullcar.files import json_text
    from fullcar.paper import claims as claim_module, figures, report
    from fullcar.paper.forked import beside
    from fullcar.paper.limits import limits_section

    # Forked after the imports (matplotlib included), so the process shares them; it writes into the same
    # staging folder, and if it fails, this process writes its files again.
    headline = beside(_headline_files, results, out, _FORKED_FIGURES)
    files = figures.paper_figures(results, out, [s for s in figures.PAPER_FIGURES if s not in _FORKED_FIGURES])
    if pending is not None:
        pending(results)
    files += headline()
    files.append(write_estimation_cost(results.estimation, out / "estimation_cost.csv"))
    rows = results.results()
    files.append(_csv(out / "results.csv", ["case", "signal", "statistic", "unit", "value"],
                      ([r["case"], r["signal"], r["statistic"], r["unit"], f"{r['value']:.10g}"] for r in rows)))
    claim_rows = [row for (speed, road_class), claims in results.robustness.claims.items()
                  for row in claim_module.claim_rows(claims, speed, road_class)]
    files.append(_csv(out / "claims.csv", list(claim_module.CLAIM_COLUMNS), claim_rows))
    path = out / "report.md"
    # The limits section writes its own CSV and figure beside the report, so it takes the folder.
    limits = limits_section(results.limits, out, files) if results.limits is not None else ""
    path.write_text(report.render(results, rows) + limits, encoding="utf-8")
    files.append(path)
    path = out / "summary.json"
    path.write_text(json_text({
        "setup": asdict(results.setup),
        "law": "road-relative u = -K(x - X_r r) unless the case says absolute",
        "schemes": {name: {"label": d.label, "road_model": d.road_model.variant, "output_weights": d.output_weights,
                           "input_weights": d.input_weights, "measured": d.measured_signals()}
                    for name, d in results.designs.items()},
        "table": results.rms_table(),
        "claims": [{"id": c.id, "verdict": c.verdict,
                    "factors": {f.name: f.verdict for f in c.factors},
                    "robustness": {f"{speed:g} m/s, class {road_class}": claims[i].verdict
                                   for (speed, road_class), claims in results.robustness.claims.items()}}
                   for i, c in enumerate(results.claims)],
    }, what="summary.json"), encoding="utf-8")
    files.append(path)
    return files
