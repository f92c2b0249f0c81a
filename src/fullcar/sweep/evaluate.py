"""One chunk of a sweep, evaluated where a worker runs it: cases in, one table row per case out.

Passive cases of one (road, speed) go through :func:`fullcar.analysis.batch.batch_rms`
together, in batches of :data:`BATCH_SETS` (the batched builders and the batched Lyapunov solve); a group
of fewer than :data:`BATCH_MIN` goes case by case, as :func:`single_case`. A control
scheme is designed case by case (:func:`fullcar.design.design` on the design
model, the seat lumped, then :meth:`Controller.close` on the plant) and
evaluated by :func:`fullcar.analysis.covariance.covariance_rms`: each case
has its own Riccati equation. A case that fails keeps its row, with NaN
metrics and the error message in ``error``; when a batch fails, its cases
are retried one by one so that only the failing ones are marked.
"""

from __future__ import annotations

import numpy as np

__all__ = ["evaluate_chunk", "join_columns", "metric_columns", "single_case", "task_spec", "timed_chunk"]

#: What a chunk's evaluation reads of the normalised spec: the grid, samples and ties are not among it
#: (each task carries its own cases' points), so a task's payload does not grow with the grid.
_TASK_KEYS = ("model", "design_model", "base", "metrics", "extra_metrics", "rate_cutoff")


#: Parameter sets per batched solve within a chunk. A sweep's chunk of 5000 passive cases solved as one batch
#: cost 12–18 % more CPU per case than batches of 512–2048 (``benchmarks/bench_sweep.py mixed``, six metrics,
#: full8): its (N, 16, 16) complex temporaries no longer stay in cache; it also needed ~45 kB per set at once.
BATCH_SETS = 1024

#: Passive groups of fewer cases go case by case: a batched solve has a fixed cost of about 1.6 ms (its
#: argument checks, output rows and road model) against 0.6 ms a single case (full8, one to six metrics).
BATCH_MIN = 4


def task_spec(spec: dict) -> dict:
    """The part of a normalised spec that one chunk's evaluation needs (a few hundred bytes).

    Parameters
    ----------
    spec : dict
        The normalised spec (:attr:`fullcar.sweep.SweepSpec.data`).

    Returns
    -------
    dict

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"],
    ...                    "grid": {"c_s": {"start": 500.0, "stop": 3000.0, "num": 10000}}})
    >>> sorted(task_spec(spec.data))
    ['base', 'design_model', 'metrics', 'model', 'rate_cutoff']
    """
    return {k: spec[k] for k in _TASK_KEYS if k in spec}


def metric_columns(spec: dict, module=None) -> list[str]:
    """The metric columns of a sweep, in the order of its rows' values: the RMS metrics, then the others.

    Parameters
    ----------
    spec : dict
        The normalised spec (:attr:`fullcar.sweep.SweepSpec.data`).
    module : module, optional
        The plant's generated module (default: resolved from the spec).

    Returns
    -------
    list of str
        Column names with SI units (:meth:`fullcar.sweep.metrics.Metric.column`).

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection", {"weighted": "z_s_ddot"}]})
    >>> metric_columns(spec.data)
    ['tyre_deflection rms [m]', 'z_s_ddot a_w Wk [m/s^2]']
    """
    from fullcar.models import resolve

    from .metrics import spec_metrics

    module = module or resolve(spec["model"])
    return [m.column(module.UNITS.get(m.output, "")) for m in spec_metrics(spec)]


def _vehicle(spec: dict, values: dict):
    from fullcar.vehicle import Vehicle

    from .spec import base_set

    base = base_set(spec["model"], spec["base"])
    return Vehicle(spec["model"], base.with_values(values))


def _spectrum(road: str):
    from fullcar.road import RoadSpectrum

    return RoadSpectrum.from_class(road)


def single_case(spec: dict, values: dict, scheme: str, road: str, speed: float) -> np.ndarray:
    """Metrics of one case by the single-case API (the batched path's reference).

    Parameters
    ----------
    spec : dict
        As in :func:`fullcar.sweep.metrics.case_metrics`.
    values : dict
        The varied parameters' values, SI units.
    scheme : str
        ``"passive"`` or ``scheme[/variant]``.
    road, speed
        As in :func:`fullcar.sweep.metrics.case_metrics`.

    Returns
    -------
    ndarray (len(metrics) + len(extra_metrics),)
        In the order of :func:`metric_columns`.

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["suspension_travel"]})
    >>> print(f"{single_case(spec.data, {'c_s': 1000.0}, 'passive', 'C', 20.0)[0] * 1e3:.2f} mm")
    16.08 mm
    """
    plant = _vehicle(spec, values)
    system = plant if scheme == "passive" else _loop(spec, plant, scheme, speed)
    return _row(spec, system, _spectrum(road), road, speed)


def _row(spec: dict, system, spectrum, road: str, speed: float) -> np.ndarray:
    """One case's metrics, in the order of :func:`metric_columns`: the RMS values, then the table metrics."""
    from fullcar.analysis.covariance import covariance_rms

    from .metrics import case_metrics

    rms = []
    if spec["metrics"]:
        rms = covariance_rms(system, spectrum, speed, spec["metrics"], rate_cutoff=spec["rate_cutoff"]).values
    return np.concatenate([rms, case_metrics(spec, system, road, speed)])


def _loop(spec: dict, plant, scheme: str, speed: float, chosen=None):
    """``scheme`` ("name" or "name/variant") designed on the spec's design model (seat lumped), closed on ``plant``.

    ``chosen``: the scheme already loaded (a chunk loads each scheme once).
    """
    from fullcar.design import design
    from fullcar.parameters import derive_set
    from fullcar.vehicle import Vehicle

    from .spec import split_scheme

    name, variant = split_scheme(scheme)
    model = Vehicle(spec["design_model"], derive_set(plant.params, spec["design_model"], "lump"))
    return design(model, chosen or name, variant=variant or None, speed=speed).close(plant)


def _designs(spec: dict, names: list[str], points: np.ndarray, scheme: str, road: str, speed: float):
    """Metrics (n, len(metrics)) and error messages of one scheme's cases, each with its own design.

    What every case shares is built once: the base parameter set, the scheme,
    the road spectrum (the road models behind the design and the covariance
    are cached where they are built). Each case is then exactly
    :func:`single_case`'s computation.
    """
    from fullcar.errors import FullcarError
    from fullcar.vehicle import Vehicle

    from .spec import base_set, load_entry_scheme, split_scheme

    values = np.full((len(points), len(spec["metrics"]) + len(spec.get("extra_metrics", ()))), np.nan)
    errors = [""] * len(points)
    try:
        base = base_set(spec["model"], spec["base"])  # as single_case: a user model's set may be all in [base]
        chosen = load_entry_scheme(split_scheme(scheme)[0])
        spectrum = _spectrum(road)
    except (FullcarError, ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        return values, [_message(exc)] * len(points)
    for k, point in enumerate(points):
        try:
            plant = Vehicle(spec["model"], base.with_values(dict(zip(names, point.tolist()))))
            values[k] = _row(spec, _loop(spec, plant, scheme, speed, chosen), spectrum, road, speed)
        except (FullcarError, ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
            errors[k] = _message(exc)
    return values, errors


def _message(exc: BaseException) -> str:
    from fullcar.errors import one_line

    return f"{type(exc).__name__}: {one_line(exc)}"[:500]


def _batch(spec: dict, names: list[str], points: np.ndarray, road: str, speed: float) -> np.ndarray:
    from fullcar.analysis.batch import batch_rms

    from .metrics import batch_metrics
    from .spec import base_set

    base = dict(base_set(spec["model"], spec["base"]))
    params = base | {n: points[:, j].copy() for j, n in enumerate(names)}
    if not names:
        params = {k: np.full(len(points), v) for k, v in base.items()}
    rms = np.zeros((len(points), 0))
    if spec["metrics"]:
        rms = batch_rms(spec["model"], params, spec["metrics"], spectrum=_spectrum(road), speed=speed,
                        rate_cutoff=spec["rate_cutoff"], chunk=BATCH_SETS).values
    if not spec.get("extra_metrics"):
        return rms
    full = {k: np.broadcast_to(np.asarray(v, dtype=float), (len(points),)) for k, v in params.items()}
    return np.hstack([rms, batch_metrics(spec, full, road, speed)])


def evaluate_chunk(spec: dict, parameters: list[str], cases: np.ndarray, points: np.ndarray,
                   groups: list[tuple[str, str, float]], group: np.ndarray):
    """The rows of one chunk.

    Parameters
    ----------
    spec : dict
        The normalised spec (:attr:`SweepSpec.data`).
    parameters : list of str
        Names of the columns of ``points``.
    cases : ndarray of int (n,)
        Case numbers.
    points : ndarray (n, len(parameters))
        Parameter values of each case, SI units.
    groups : list of (scheme, road, speed)
        The sweep's (scheme, ISO 8608 class, speed in m/s) combinations (:meth:`SweepSpec.groups`).
    group : ndarray of int (n,)
        Each case's index into ``groups``.

    Returns
    -------
    dict
        The chunk's columns, name → values in case order: ``case`` (int64
        array), ``scheme`` and ``road`` (lists of str), ``speed [m/s]``, the
        parameters with their units and one column per metric
        (:func:`metric_columns`), float arrays, and ``error`` (list of str,
        "" when the case succeeded). Columns, not a pandas frame: the chunk's
        file is written from them directly (:func:`fullcar.sweep.store.write_chunk`),
        and a run builds one frame of all its chunks (building a frame per
        chunk and turning it into an Arrow table was the largest part of a
        one-case sweep's fixed cost).

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> from fullcar.sweep.run import chunk_tasks
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["suspension_travel"], "grid": {"c_s": [1000.0, 2000.0]}})
    >>> index, cases, points, group = next(chunk_tasks(spec))
    >>> rows = evaluate_chunk(spec.data, spec.parameters(), cases, points, spec.groups(), group)
    >>> print((rows["suspension_travel rms [m]"] * 1e3).round(2).tolist(), rows["error"])
    [16.08, 11.38] ['', '']
    """
    from fullcar.errors import FullcarError
    from fullcar.models import resolve

    module = resolve(spec["model"])
    columns = metric_columns(spec, module)
    values = np.full((len(cases), len(columns)), np.nan)
    errors = [""] * len(cases)
    for g in np.unique(group):
        scheme, road, speed = groups[g]
        sel = np.flatnonzero(group == g)
        if scheme == "passive" and len(sel) >= BATCH_MIN:
            try:
                values[sel] = _batch(spec, parameters, points[sel], road, speed)
                continue
            except (FullcarError, ArithmeticError, np.linalg.LinAlgError, ValueError):
                pass  # retried case by case below, so that only the failing cases are marked
        elif scheme != "passive":
            values[sel], failed = _designs(spec, parameters, points[sel], scheme, road, speed)
            for k, message in zip(sel, failed):
                errors[k] = message
            continue
        for k in sel:
            try:
                values[k] = single_case(spec, dict(zip(parameters, points[k].tolist())), scheme, road, speed)
            except (FullcarError, ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
                errors[k] = _message(exc)
    table = {"case": np.asarray(cases, dtype=np.int64),
             "scheme": [groups[g][0] for g in group], "road": [groups[g][1] for g in group],
             "speed [m/s]": np.array([groups[g][2] for g in group], dtype=float)}
    for j, name in enumerate(parameters):
        table[f"{name} [{module.UNITS.get(name, '')}]"] = points[:, j]
    for j, name in enumerate(columns):
        table[name] = values[:, j]
    table["error"] = errors
    return table


def timed_chunk(spec: dict, parameters: list[str], cases: np.ndarray, points: np.ndarray,
                groups: list[tuple[str, str, float]], group: np.ndarray):
    """:func:`evaluate_chunk`, group by group, with each scheme's measured time: what a weighted ETA needs.

    Parameters
    ----------
    spec, parameters, cases, points, groups, group
        As for :func:`evaluate_chunk`.

    Returns
    -------
    columns : dict
        The columns of :func:`evaluate_chunk`, in its row order (each (road, speed) group is its own batch
        there too).
    seconds : dict
        Scheme → (seconds, cases) spent in this chunk (``time.perf_counter``).

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> from fullcar.sweep.run import chunk_tasks
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["suspension_travel"], "grid": {"c_s": [1e3, 2e3]}})
    >>> index, cases, points, group = next(chunk_tasks(spec))
    >>> columns, seconds = timed_chunk(spec.data, spec.parameters(), cases, points, spec.groups(), group)
    >>> columns["case"].tolist(), list(seconds), seconds["passive"][1]
    ([0, 1], ['passive'], 2)
    """
    import time

    parts, seconds = [], {}
    for g in np.unique(group):
        sel = np.flatnonzero(group == g)
        start = time.perf_counter()
        parts.append(evaluate_chunk(spec, parameters, cases[sel], points[sel], groups, group[sel]))
        spent, count = seconds.get(groups[g][0], (0.0, 0))
        seconds[groups[g][0]] = (spent + time.perf_counter() - start, count + len(sel))
    return join_columns(parts), seconds


def join_columns(parts: list[dict]) -> dict:
    """Chunks' columns (:func:`evaluate_chunk`) one after another: arrays concatenated, lists joined.

    Parameters
    ----------
    parts : list of dict
        At least one; all with the same columns.

    Returns
    -------
    dict

    Examples
    --------
    >>> joined = join_columns([{"case": np.array([0]), "error": [""]}, {"case": np.array([1]), "error": ["x"]}])
    >>> joined["case"].tolist(), joined["error"]
    ([0, 1], ['', 'x'])
    """
    if len(parts) == 1:
        return parts[0]
    return {name: (np.concatenate([p[name] for p in parts]) if isinstance(first, np.ndarray)
                   else [v for p in parts for v in p[name]]) for name, first in parts[0].items()}
