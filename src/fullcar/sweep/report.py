"""``fullcar sweep-report``: trade-off plots, the Pareto front, sensitivity bars and a summary table.

The metrics are taken in the spec's order: the first three are plotted as
the standard trade-off (comfort against suspension working space, coloured
by dynamic tyre load), so a spec lists them in that order. The Pareto front
is the set of successful cases that no other case beats in every metric
(all minimised). Sensitivity is the standardised regression coefficient of
each metric on the varied parameters, per scheme: the change of the metric,
in its standard deviations, per standard deviation of the parameter.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fullcar.errors import FileError
from .metrics import spec_metrics
from .store import read_manifest, read_results

__all__ = ["sweep_report", "pareto_mask", "sensitivity"]


def pareto_mask(values: np.ndarray) -> np.ndarray:
    """Cases on the Pareto front: those no other case beats in every column (all minimised).

    Parameters
    ----------
    values : array_like (N, m)
        Metrics of N cases.

    Returns
    -------
    ndarray of bool (N,)

    Examples
    --------
    >>> pareto_mask([[1.0, 3.0], [2.0, 2.0], [2.5, 2.5], [3.0, 1.0]]).tolist()
    [True, True, False, True]
    """
    values = np.asarray(values, dtype=float)
    keep = np.ones(len(values), dtype=bool)
    for i in range(len(values)):
        if keep[i]:
            dominated = np.all(values[i] <= values, axis=1) & np.any(values[i] < values, axis=1)
            keep &= ~dominated
    return keep


def sensitivity(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Standardised regression coefficients of metrics on parameters (least squares with an intercept).

    Parameters
    ----------
    x : ndarray (N, p)
        Parameter values of N cases.
    y : ndarray (N, m)
        Metric values.

    Returns
    -------
    ndarray (p, m)
        Change of each metric, in its standard deviations, per standard deviation of each parameter.

    Examples
    --------
    A metric that is a parameter exactly: coefficient 1; an unrelated one: 0.

    >>> import numpy as np
    >>> x = np.arange(10.0)[:, None]
    >>> print(np.round(sensitivity(x, np.column_stack([2 * x[:, 0] + 1, np.ones(10)])), 6))
    [[1. 0.]]
    """
    xs = (x - x.mean(axis=0)) / np.where(x.std(axis=0) > 0, x.std(axis=0), 1.0)
    ys = (y - y.mean(axis=0)) / np.where(y.std(axis=0) > 0, y.std(axis=0), 1.0)
    coefficients, *_ = np.linalg.lstsq(np.column_stack([np.ones(len(xs)), xs]), ys, rcond=None)
    return coefficients[1:]


def sweep_report(results: str | Path, out: str | Path) -> list[Path]:
    """Write tradeoff.png, pareto.png, pareto.csv, sensitivity.png and summary.csv into ``out``.

    The metric columns are the spec's (from the folder's manifest); margins
    that a design wants large (σ_min, the upper gain margin, the phase
    margin) are maximised on the Pareto front, every other metric minimised.

    Parameters
    ----------
    results : path
        A sweep results folder.
    out : path
        The report folder (written whole, atomically).

    Returns
    -------
    list of Path
        The files written.

    Examples
    --------
    >>> import dask
    >>> from fullcar.sweep import run
    >>> spec = {"model": "quarter2", "metrics": ["z_s_ddot", "suspension_travel", "tyre_deflection"],
    ...         "grid": {"c_s": [800.0, 1200.0, 1600.0, 2000.0]}, "output": "results"}
    >>> with dask.config.set(scheduler="synchronous"):
    ...     _ = run(spec, lazy=True).compute()
    >>> [p.name for p in sweep_report("results", "report")]
    ['tradeoff.png', 'pareto.csv', 'pareto.png', 'sensitivity.png', 'summary.csv']
    """
    from fullcar.files import atomic_directory

    table = read_results(results)
    spec = read_manifest(results)["spec"]
    metrics = _metric_columns(table, spec)
    # The Pareto front minimises: margins that a design wants large enter negated.
    sense = np.array([-1.0 if m.larger_is_better else 1.0 for m in spec_metrics(spec)])
    parameters = [c for c in table.columns if c not in metrics and c not in ("case", "scheme", "road", "speed [m/s]",
                                                                                "error")]
    ok = table[table["error"] == ""]
    out = Path(out)
    with atomic_directory(out) as staging:
        written = _write(ok, table, metrics, sense, parameters, staging)
    return [out / p.relative_to(staging) for p in written]


def _metric_columns(table, spec: dict) -> list[str]:
    """The spec's metric columns, found in the table by name and unit.

    The table carries the units; the model need not be importable here (a
    user's model spec is generated into a folder that is gone after the
    sweep), so :func:`~.evaluate.metric_columns` is not asked.
    """
    columns = []
    for metric in spec_metrics(spec):
        stem = metric.column("")
        prefix = stem[:-1] if stem.endswith("[]") else stem
        found = [c for c in table.columns if c == stem or (c.startswith(prefix) and c.endswith("]")
                                                           and "[" not in c[len(prefix):])]
        if len(found) != 1:
            raise FileError(f"results: no single column for the metric {stem!r} (found {found}); "
                            "the folder does not hold this sweep's table")
        columns.append(found[0])
    return columns


def _write(ok, table, metrics, sense, parameters, out: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    files = []
    fig, ax = plt.subplots(figsize=(7, 5))
    x, y = metrics[0], metrics[1 % len(metrics)]
    colour = ok[metrics[2]] if len(metrics) > 2 else None
    for scheme, part in ok.groupby("scheme"):
        points = ax.scatter(part[x], part[y], c=None if colour is None else colour[part.index], s=8,
                            marker="o" if scheme == "passive" else "^", label=scheme,
                            cmap=None if colour is None else "viridis")
    if colour is not None:
        fig.colorbar(points, ax=ax, label=metrics[2])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.legend(fontsize="x-small")
    ax.set_title("trade-off: comfort, working space, tyre load")
    fig.tight_layout()
    files.append(out / "tradeoff.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    values = ok[metrics].to_numpy(float) * sense
    front = ok[pareto_mask(values) & ~np.isnan(values).any(axis=1)]  # NaN is neither better nor worse
    files.append(out / "pareto.csv")
    front.to_csv(files[-1], index=False)
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.scatter(ok[x], ok[y], s=5, c="0.8", label="all cases")
    ax.scatter(front[x], front[y], s=12, c="C3", label=f"Pareto front of {len(metrics)} metrics ({len(front)})")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.legend(fontsize="x-small")
    fig.tight_layout()
    files.append(out / "pareto.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4))
    # A regression needs finite values: a passive car's infinite gain margin, or a peak too short to
    # estimate (NaN), leaves its metric out of the bars.
    finite = [m for m in metrics if np.isfinite(ok[m].to_numpy(float)).all()]
    if parameters and finite and len(ok) > len(parameters) + 1:
        coefficients = sensitivity(ok[parameters].to_numpy(), ok[finite].to_numpy(float))
        width = 0.8 / len(finite)
        for j, metric in enumerate(finite):
            ax.bar(np.arange(len(parameters)) + j * width, coefficients[:, j], width, label=metric)
        ax.set_xticks(np.arange(len(parameters)) + 0.4 - width / 2, parameters)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_ylabel("standardised coefficient [-]")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="xx-small")
    fig.tight_layout()
    files.append(out / "sensitivity.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)

    rows = []
    for scheme, part in table.groupby("scheme"):
        good = part[part["error"] == ""]
        row = {"scheme": scheme, "cases": len(part), "failed": int((part["error"] != "").sum()),
               "on Pareto front": int(front["scheme"].eq(scheme).sum())}
        for metric in metrics:
            row |= {f"{metric} min": good[metric].min(), f"{metric} median": good[metric].median(),
                    f"{metric} max": good[metric].max()}
        rows.append(row)
    import pandas as pd

    files.append(out / "summary.csv")
    pd.DataFrame(rows).to_csv(files[-1], index=False)
    return files
