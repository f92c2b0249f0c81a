"""``fullcar sweep-report``: trade-off plots, Pareto fronts, sensitivities and a summary, per operating condition.

An operating condition is a (road class, speed) pair of the sweep: cases at
different speeds or on different roads are never pooled, since a car's
metrics move with both far more than with its parameters. Every table holds
the condition's columns and every plot has one panel per condition, titled
with it; the schemes are compared within each panel.

The metrics are taken in the spec's order: the first three are plotted as
the standard trade-off (comfort against suspension working space, coloured
by dynamic tyre load), so a spec lists them in that order. The Pareto front
of a condition is the set of its successful cases that no other case of the
condition beats in every metric (all minimised, margins maximised).
Sensitivity is the standardised regression coefficient of each metric on the
varied parameters, per scheme and condition: the change of the metric, in
its standard deviations, per standard deviation of the parameter.

Figures follow the project's print standard: labels and legends of 8 pt or
more at the figure's size, units in every axis label, titles that state the
condition, PNG at 200 dpi plus SVG (points rasterised, text as text).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fullcar.errors import ExecutionError, FileError
from .metrics import spec_metrics
from .store import read_manifest, read_results

__all__ = ["sweep_report", "pareto_mask", "sensitivity", "CONDITION", "condition_title"]

#: The columns that make an operating condition.
CONDITION = ("road", "speed [m/s]")
_FIXED = ("case", "scheme", "road", "speed [m/s]", "error")
#: Panels per figure at most: beyond, the tables hold every condition and the figure says so.
_MAX_PANELS = 12
_STYLE = {"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "xtick.labelsize": 8, "ytick.labelsize": 8,
          "legend.fontsize": 8, "svg.fonttype": "none"}


def condition_title(road: str, speed: float) -> str:
    """The title of an operating condition's panel.

    Parameters
    ----------
    road : str
        ISO 8608 class.
    speed : float
        m/s.

    Returns
    -------
    str

    Examples
    --------
    >>> condition_title("C", 20.0)
    'ISO 8608 class C, 20 m/s (72 km/h)'
    """
    return f"ISO 8608 class {road}, {speed:g} m/s ({speed * 3.6:g} km/h)"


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
    """Write the trade-off, Pareto and sensitivity figures (PNG and SVG) and their tables into ``out``.

    Files: ``tradeoff``, ``pareto`` and ``sensitivity`` (``.png``, ``.svg``),
    ``pareto.csv`` (each condition's front), ``sensitivity.csv`` and
    ``summary.csv`` (one row per scheme and condition). The metric columns are
    the spec's (from the folder's manifest); margins that a design wants
    large (σ_min, the upper gain margin, the phase margin) are maximised on
    the Pareto front, every other metric minimised. Only chunks that pass
    :func:`~fullcar.sweep.store.audit` are read; ``summary.csv`` counts the
    cases of each condition that are missing.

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

    Raises
    ------
    FileError
        Not a results folder, a malformed manifest, an edited chunk, or no finished chunk.
    ExecutionError
        Every case failed (the first error is quoted).

    Examples
    --------
    >>> from fullcar.sweep import run
    >>> spec = {"model": "quarter2", "metrics": ["z_s_ddot", "suspension_travel", "tyre_deflection"],
    ...         "grid": {"c_s": [800.0, 1200.0, 1600.0, 2000.0]}, "speeds": [10.0, 20.0], "output": "results"}
    >>> _ = run(spec, progress=False)
    >>> [p.name for p in sweep_report("results", "report")]  # doctest: +NORMALIZE_WHITESPACE
    ['tradeoff.png', 'tradeoff.svg', 'pareto.csv', 'pareto.png', 'pareto.svg', 'sensitivity.csv',
     'sensitivity.png', 'sensitivity.svg', 'summary.csv']
    """
    from fullcar.files import atomic_directory

    manifest = read_manifest(results)
    table = read_results(results)
    if (table["error"] != "").all():
        raise ExecutionError(f"{results}: every one of the {len(table)} cases failed, so there is nothing to plot; "
                             f"the first case's error: {table['error'].iloc[0]}")
    spec = manifest["spec"]
    metrics = _metric_columns(table, spec)
    # The Pareto front minimises: margins that a design wants large enter negated.
    sense = np.array([-1.0 if m.larger_is_better else 1.0 for m in spec_metrics(spec)])
    # A tied parameter moves with its source: it is a column of the table, not a regressor of its own.
    ties = spec.get("tie", {}) if isinstance(spec.get("tie"), dict) else {}
    parameters = [c for c in table.columns if c not in metrics and c not in _FIXED
                  and c.split(" [")[0] not in ties]
    expected = _expected_cases(spec, manifest["cases"])
    out = Path(out)
    with atomic_directory(out) as staging:
        written = _write(table, metrics, sense, parameters, ties, expected, staging)
    return [out / p.relative_to(staging) for p in written]


def _expected_cases(spec: dict, cases: int) -> dict:
    """(scheme, road, speed) → the number of cases the sweep has there (each group has the same count)."""
    groups = [(s, r, float(v)) for s in spec["schemes"] for r in spec["roads"] for v in spec["speeds"]]
    return {g: cases // max(len(groups), 1) for g in groups}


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


def _fronts(ok, metrics: list[str], sense: np.ndarray):
    """Each condition's Pareto front among its successful cases (NaN is neither better nor worse)."""
    import pandas as pd

    parts = []
    for _, part in ok.groupby(list(CONDITION), sort=True):
        values = part[metrics].to_numpy(float) * sense
        finite = ~np.isnan(values).any(axis=1)
        mask = np.zeros(len(part), dtype=bool)
        mask[finite] = pareto_mask(values[finite])
        parts.append(part[mask])
    return pd.concat(parts) if parts else ok.iloc[:0]


def _panels(conditions: list, what: str):
    """A figure of one panel per condition (at most _MAX_PANELS), and the conditions it shows."""
    import matplotlib.pyplot as plt

    shown = conditions[:_MAX_PANELS] or [None]
    cols = min(3, int(np.ceil(np.sqrt(len(shown)))))
    rows = -(-len(shown) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 3.6 * rows), squeeze=False, layout="constrained")
    for ax in axes.flat[len(shown):]:
        ax.set_visible(False)
    if len(conditions) > _MAX_PANELS:
        fig.suptitle(f"{what}: the first {_MAX_PANELS} of {len(conditions)} conditions (all in the tables)")
    return fig, list(axes.flat[:len(shown)]), shown


def _save(fig, out: Path, stem: str, files: list) -> None:
    import matplotlib.pyplot as plt

    for suffix, dpi in ((".png", 200), (".svg", None)):
        files.append(out / (stem + suffix))
        fig.savefig(files[-1], dpi=dpi)
    plt.close(fig)


def _empty(ax, title: str) -> None:
    ax.text(0.5, 0.5, "no successful case", ha="center", va="center", transform=ax.transAxes)
    ax.set_title(title)


def _tradeoff(ok, conditions, metrics, out, files) -> None:
    import matplotlib as mpl
    from matplotlib.lines import Line2D

    fig, axes, shown = _panels(conditions, "trade-off")
    x, y = metrics[0], metrics[1 % len(metrics)]
    colour = metrics[2] if len(metrics) > 2 else None
    norm = None
    if colour is not None and len(ok) and np.isfinite(ok[colour].to_numpy(float)).any():
        norm = mpl.colors.Normalize(np.nanmin(ok[colour].to_numpy(float)), np.nanmax(ok[colour].to_numpy(float)))
    markers = {s: m for s, m in zip(sorted(ok["scheme"].unique()), "o^sDvP*Xh<>")}
    for ax, condition in zip(axes, shown):
        part = ok if condition is None else ok[(ok["road"] == condition[0]) & (ok["speed [m/s]"] == condition[1])]
        title = "no condition" if condition is None else condition_title(*condition)
        if part.empty:
            _empty(ax, title)
            continue
        handles = []
        for scheme, rows in part.groupby("scheme"):
            ax.scatter(rows[x], rows[y], s=10, marker=markers.get(scheme, "o"), rasterized=True,
                       c=None if norm is None else rows[colour], cmap=None if norm is None else "viridis", norm=norm)
            # The legend shows the marker only: the colour is the tyre load's, not the scheme's.
            handles.append(Line2D([], [], ls="", marker=markers.get(scheme, "o"), color="0.3", label=scheme))
        ax.set(xlabel=x, ylabel=y, title=title)
        ax.legend(handles=handles, title="scheme")
    if norm is not None:
        fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=axes, label=colour)
    _save(fig, out, "tradeoff", files)


def _pareto(ok, front, conditions, metrics, out, files) -> None:
    fig, axes, shown = _panels(conditions, "Pareto front")
    x, y = metrics[0], metrics[1 % len(metrics)]
    for ax, condition in zip(axes, shown):
        title = "no condition" if condition is None else condition_title(*condition)
        if condition is None:
            _empty(ax, title)
            continue
        at = lambda t: t[(t["road"] == condition[0]) & (t["speed [m/s]"] == condition[1])]  # noqa: E731
        part, best = at(ok), at(front)
        if part.empty:
            _empty(ax, title)
            continue
        ax.scatter(part[x], part[y], s=6, c="0.75", label="all cases", rasterized=True)
        ax.scatter(best[x], best[y], s=14, c="C3", label=f"front of {len(metrics)} metrics ({len(best)})",
                   rasterized=True)
        ax.set(xlabel=x, ylabel=y, title=title)
        ax.legend()
    _save(fig, out, "pareto", files)


def _sensitivities(ok, metrics, parameters):
    """Rows (scheme, road, speed, parameter, metric, coefficient) of each scheme and condition."""
    import pandas as pd

    rows = []
    for (scheme, road, speed), part in ok.groupby(["scheme", *CONDITION], sort=True):
        # A regression needs finite values: a passive car's infinite gain margin, or a peak too short to
        # estimate (NaN), leaves its metric out.
        finite = [m for m in metrics if np.isfinite(part[m].to_numpy(float)).all()]
        varied = [p for p in parameters if part[p].nunique() > 1]
        if not varied or not finite or len(part) <= len(varied) + 1:
            continue
        coefficients = sensitivity(part[varied].to_numpy(float), part[finite].to_numpy(float))
        rows += [{"scheme": scheme, "road": road, "speed [m/s]": speed, "parameter": p, "metric": m,
                  "coefficient [-]": coefficients[i, j]} for i, p in enumerate(varied) for j, m in enumerate(finite)]
    return pd.DataFrame(rows, columns=["scheme", "road", "speed [m/s]", "parameter", "metric", "coefficient [-]"])


def _sensitivity_plot(coefficients, ties: dict, out, files) -> None:
    keys = list(coefficients.groupby(["scheme", *CONDITION], sort=True).groups) if len(coefficients) else []
    fig, axes, shown = _panels(keys, "sensitivity")
    handles = {}
    for ax, key in zip(axes, shown):
        if key is None:
            _empty(ax, "no sensitivity (too few cases or no varied parameter)")
            continue
        scheme, road, speed = key
        part = coefficients[(coefficients["scheme"] == scheme) & (coefficients["road"] == road)
                            & (coefficients["speed [m/s]"] == speed)]
        params, metric_names = list(dict.fromkeys(part["parameter"])), list(dict.fromkeys(part["metric"]))
        width = 0.8 / len(metric_names)
        for j, metric in enumerate(metric_names):
            values = part[part["metric"] == metric].set_index("parameter")["coefficient [-]"].reindex(params)
            handles[metric] = ax.bar(np.arange(len(params)) + j * width, values.to_numpy(), width, label=metric,
                                     color=f"C{j}")
        labels = []
        for name in params:
            followers = [t for t, rule in ties.items() if rule.get("as") == name.split(" [")[0]]
            labels.append(name.split(" [")[0] + (" (+" + ", ".join(followers) + ")" if followers else ""))
        ax.set_xticks(np.arange(len(params)) + 0.4 - width / 2, labels)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set(ylabel="standardised coefficient [-]", title=f"{scheme}: {condition_title(road, speed)}")
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncols=min(3, len(handles)))
    _save(fig, out, "sensitivity", files)


def _summary(table, front, metrics, expected):
    import pandas as pd

    rows = []
    for (scheme, road, speed), want in expected.items():
        part = table[(table["scheme"] == scheme) & (table["road"] == road) & (table["speed [m/s]"] == speed)]
        good = part[part["error"] == ""]
        row = {"scheme": scheme, "road": road, "speed [m/s]": speed, "cases": want,
               "missing": want - len(part), "failed": int((part["error"] != "").sum()),
               "on Pareto front": int(((front["scheme"] == scheme) & (front["road"] == road)
                                       & (front["speed [m/s]"] == speed)).sum())}
        for metric in metrics:
            row |= {f"{metric} min": good[metric].min(), f"{metric} median": good[metric].median(),
                    f"{metric} max": good[metric].max()}
        rows.append(row)
    return pd.DataFrame(rows)


def _write(table, metrics, sense, parameters, ties, expected, out: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    ok = table[table["error"] == ""]
    conditions = sorted({(r, float(v)) for _, r, v in expected})
    files: list[Path] = []
    with plt.rc_context(_STYLE):
        _tradeoff(ok, conditions, metrics, out, files)
        front = _fronts(ok, metrics, sense)
        files.append(out / "pareto.csv")
        front.to_csv(files[-1], index=False)
        _pareto(ok, front, conditions, metrics, out, files)
        coefficients = _sensitivities(ok, metrics, parameters)
        files.append(out / "sensitivity.csv")
        coefficients.to_csv(files[-1], index=False)
        _sensitivity_plot(coefficients, ties, out, files)
    files.append(out / "summary.csv")
    _summary(table, front, metrics, expected).to_csv(files[-1], index=False)
    return files
