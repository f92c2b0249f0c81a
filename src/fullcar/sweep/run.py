"""Running a sweep on dask.distributed: chunks as tasks, each finished chunk written at once.

The cases are numbered in the spec's order (schemes, roads, speeds, then
parameter points innermost) and cut into chunks of ``spec.chunk``
consecutive cases; chunk i is the file ``chunk-{i:06d}.parquet``. The
driver submits every unfinished chunk, writes each result as it arrives
(the workers need no shared file system), and prints a progress line with
cases done, rate and ETA. With ``resume`` the chunks already in the folder
(with this spec's hash) are skipped, so no case is computed twice; a chunk
interrupted midway is computed again as a whole.

Without a client a ``LocalCluster`` of worker processes (one thread each)
runs on this machine; a worker killed midway is replaced by its nanny and
its task rescheduled by the scheduler.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from fullcar.errors import ArgumentTypeError, ExecutionError, InputError, MissingDependencyError

from .evaluate import evaluate_chunk
from .spec import SweepSpec, load_spec, parse_spec
from .store import chunk_path, finished_chunks, prepare, read_results, write_chunk

__all__ = ["run", "as_spec", "chunk_tasks", "distributed_module", "lazy_chunk"]


def distributed_module():
    """The ``distributed`` package, checked with pyarrow (what a sweep needs).

    Returns
    -------
    module

    Raises
    ------
    MissingDependencyError
        Naming the extra to install.

    Examples
    --------
    >>> distributed_module().__name__
    'distributed'
    """
    try:
        import distributed
        import pyarrow  # noqa: F401  (needed to write the chunks)
    except ImportError:
        raise MissingDependencyError("sweep: needs dask[distributed] and pyarrow; install the extra with "
                                     "pip install 'fullcar[sweep]'") from None
    return distributed


def as_spec(spec) -> SweepSpec:
    """A :class:`SweepSpec` from a spec, a TOML path or a spec table.

    Parameters
    ----------
    spec : SweepSpec, str, Path or dict
        The sweep.

    Returns
    -------
    SweepSpec

    Examples
    --------
    >>> as_spec({"model": "quarter2", "metrics": ["tyre_deflection"]}).n_cases
    1
    """
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, dict):
        return parse_spec(spec)
    if isinstance(spec, (str, Path)):
        return load_spec(spec)
    raise ArgumentTypeError(f"spec: expected a SweepSpec, a TOML path or a table, got {type(spec).__name__}")


def chunk_tasks(spec: SweepSpec, skip: set[int] = frozenset()):
    """The chunks of a sweep: consecutive case numbers cut every ``spec.chunk`` cases.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    skip : set of int
        Chunk indices to leave out (the finished ones).

    Yields
    ------
    index : int
        The chunk's number.
    cases : ndarray of int (n,)
        Its case numbers.
    points : ndarray (n, len(spec.parameters()))
        Each case's parameter values, SI units.
    group : ndarray of int (n,)
        Each case's index into :meth:`SweepSpec.groups`.

    Examples
    --------
    >>> spec = as_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "chunk": 2, "speeds": [10.0, 20.0],
    ...                 "grid": {"c_s": [1000.0, 2000.0, 3000.0]}})
    >>> [(i, cases.tolist(), group.tolist()) for i, cases, _, group in chunk_tasks(spec, skip={1})]
    [(0, [0, 1], [0, 0]), (2, [4, 5], [1, 1])]
    """
    points = spec.points()
    n_points = len(points)
    for index in range(math.ceil(spec.n_cases / spec.chunk)):
        if index in skip:
            continue
        cases = np.arange(index * spec.chunk, min((index + 1) * spec.chunk, spec.n_cases))
        group, point = np.divmod(cases, n_points)
        yield index, cases, points[point], group


def _local_client(workers: int | None):
    distributed = distributed_module()
    cluster = distributed.LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address="127.0.0.1:0")
    return distributed.Client(cluster), cluster




class _Progress:
    """One line per second at most: cases done of total, rate since start, ETA."""

    def __init__(self, total: int, done: int, stream):
        self.total, self.done, self.start_done = total, done, done
        self.stream, self.start, self.last = stream, time.perf_counter(), 0.0

    def add(self, n: int, force: bool = False) -> None:
        self.done += n
        now = time.perf_counter()
        if self.stream is None or (now - self.last < 1.0 and not force):
            return
        self.last = now
        rate = (self.done - self.start_done) / max(now - self.start, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        share = 100.0 * self.done / max(self.total, 1)
        print(f"sweep: {self.done}/{self.total} cases ({share:.0f}%), {rate:.0f} cases/s, ETA {eta:.0f} s",
              file=self.stream, flush=True)


def _columns_meta(spec: SweepSpec):
    """An empty results frame with the sweep's columns and dtypes (the ``meta`` of the lazy frame)."""
    from fullcar.models import resolve
    from fullcar.optional import pandas

    from .evaluate import metric_columns

    pd = pandas()
    module = resolve(spec.model)
    text = pd.Series(["a"]).iloc[:0]  # the string dtype pandas gives the chunks' text columns
    columns = {"case": pd.Series([], dtype="int64"), "scheme": text, "road": text,
               "speed [m/s]": pd.Series([], dtype=float)}
    columns |= {f"{n} [{module.UNITS.get(n, '')}]": pd.Series([], dtype=float) for n in spec.parameters()}
    columns |= {c: pd.Series([], dtype=float) for c in metric_columns(spec.data, module)}
    columns["error"] = text
    return pd.DataFrame(columns)


def lazy_chunk(spec_data: dict, spec_hash: str, folder: str, index: int, parameters: list[str], cases, points,
               groups, group):
    """One partition of the lazy results frame: the chunk's file if it is finished, else computed and written.

    Parameters
    ----------
    spec_data : dict
        The normalised spec (:attr:`SweepSpec.data`).
    spec_hash : str
        Its :attr:`SweepSpec.hash`.
    folder : str
        The results folder (where the task runs: a local cluster, or a file system the workers share).
    index : int
        The chunk's number.
    parameters, cases, points, groups, group
        As for :func:`fullcar.sweep.evaluate.evaluate_chunk`.

    Returns
    -------
    pandas.DataFrame
        The chunk's rows, ordered by case.

    Examples
    --------
    >>> import tempfile
    >>> from fullcar.sweep import parse_spec
    >>> from fullcar.sweep.store import prepare
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"]})
    >>> folder = tempfile.mkdtemp()
    >>> _ = prepare(folder, spec, resume=False)
    >>> index, cases, points, group = next(chunk_tasks(spec))
    >>> rows = lazy_chunk(spec.data, spec.hash, folder, index, spec.parameters(), cases, points, spec.groups(), group)
    >>> print(f"{rows['tyre_deflection rms [m]'].iloc[0] * 1e3:.3f} mm")
    4.213 mm
    """
    from fullcar.optional import pandas

    path = Path(folder)
    if index in finished_chunks(path, spec_hash, only={index}):
        return pandas().read_parquet(chunk_path(path, index))
    frame = evaluate_chunk(spec_data, parameters, cases, points, groups, group)
    write_chunk(path, index, frame, spec_hash)
    return frame


def _lazy(spec: SweepSpec, folder: Path):
    """The results as a dask DataFrame of one delayed partition per chunk (nothing runs until it is computed)."""
    try:
        import dask
        import dask.dataframe as dd
    except ImportError:
        raise MissingDependencyError("sweep: the lazy form needs dask[dataframe]; install the extra with "
                                     "pip install 'fullcar[sweep]'") from None
    task = dask.delayed(lazy_chunk, pure=False)
    names, groups = spec.parameters(), spec.groups()
    # pure=False: every call of run gets fresh task keys, so a cluster never serves a chunk from a
    # result it still holds instead of reading or writing the chunk's file.
    parts = [task(spec.data, spec.hash, str(folder), index, names, cases, points, groups, group)
             for index, cases, points, group in chunk_tasks(spec)]
    return dd.from_delayed(parts, meta=_columns_meta(spec), verify_meta=False)


def run(spec, client=None, *, output: str | Path | None = None, resume: bool = False, workers: int | None = None,
        progress=True, lazy: bool = False):
    """Run a sweep; returns the results table (pandas, one row per case, ordered by case number).

    Parameters
    ----------
    spec : SweepSpec, path or dict
        The sweep (:mod:`fullcar.sweep.spec`).
    client : distributed.Client, optional
        Run on this cluster; default a local cluster of ``workers`` processes.
    output : path, optional
        Results folder (default the spec's ``output``).
    resume : bool
        Finish a sweep already started in ``output``, skipping its finished chunks.
    workers : int, optional
        Worker processes of the local cluster (default 2).
    progress : bool or file
        Progress lines to standard error (True), to this file, or none (False or None).
    lazy : bool
        Return a dask DataFrame at once, one partition per chunk, and compute
        nothing: ``.compute()`` (on the default scheduler, e.g. ``client``'s)
        runs the unfinished chunks, writes each chunk's file as its task ends
        and reads the finished ones, so an interrupted computation resumes.
        The tasks write where they run: the folder must be theirs too (a local
        cluster, or a shared file system). ``workers`` and ``progress`` do not apply.

    Returns
    -------
    pandas.DataFrame or dask.dataframe.DataFrame
        Columns ``case``, ``scheme``, ``road``, ``speed [m/s]``, the varied
        parameters with units, the metrics (:func:`fullcar.sweep.evaluate.metric_columns`,
        e.g. ``"y8_ddot rms [m/s^2]"``) and ``error`` (the message of a failed
        case, "" otherwise). Lazy: the same rows, each partition indexed from 0.

    Raises
    ------
    ExecutionError
        The workers running a chunk died again and again (out of memory,
        killed); the finished chunks are kept for ``resume``.

    Examples
    --------
    The lazy form computes nothing until asked, here on dask's synchronous
    scheduler (no cluster): three seat dampers of the quarter car.

    >>> import tempfile, dask
    >>> spec = {"model": "quarter2", "metrics": ["suspension_travel", {"peak": "suspension_travel", "sigma": 3.0}],
    ...         "grid": {"c_s": [1000.0, 1500.0, 2000.0]}, "chunk": 2}
    >>> frame = run(spec, output=tempfile.mkdtemp() + "/r", lazy=True)
    >>> frame.npartitions
    2
    >>> with dask.config.set(scheduler="synchronous"):
    ...     table = frame.compute()
    >>> print((table["suspension_travel rms [m]"] * 1e3).round(2).tolist())
    [16.08, 13.14, 11.38]
    """
    spec = as_spec(spec)
    progress = sys.stderr if progress is True else progress or None
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 512):
        raise InputError(f"workers: expected an integer in 1..512, got {workers!r}")
    if output is not None and (not isinstance(output, (str, os.PathLike)) or not str(output)):
        raise InputError(f"output: expected a folder path, got {output!r}")
    folder = Path(output if output is not None else spec.output)
    if lazy:
        distributed_module()
        prepare(folder, spec, resume=resume)
        return _lazy(spec, folder)
    distributed = distributed_module()
    done = prepare(folder, spec, resume=resume)
    tasks = list(chunk_tasks(spec, done))
    finished = spec.n_cases - sum(len(t[1]) for t in tasks)
    own = None
    if client is None:
        client, own = _local_client(workers)
    try:
        dashboard = client.scheduler_info().get("services", {}).get("dashboard")
        if progress is not None and dashboard:
            print(f"sweep: dashboard at {client.dashboard_link}", file=progress)
        meter = _Progress(spec.n_cases, finished, progress)
        if progress is not None and done:
            print(f"sweep: resuming, {len(done)} chunk(s) ({finished} cases) already finished", file=progress)
        groups = spec.groups()
        names = spec.parameters()
        # The spec is small (a few kB) and goes with every task: nothing to scatter, no shared state
        # between runs on one client. pure=False: each run's tasks have their own keys.
        futures = {client.submit(evaluate_chunk, spec.data, names, cases, points, groups, group, pure=False): index
                   for index, cases, points, group in tasks}
        try:
            for future in distributed.as_completed(futures):
                try:
                    frame = future.result()
                except distributed.KilledWorker as exc:
                    raise ExecutionError(f"chunk {futures[future]}: its workers died while running it ({exc}); "
                                         f"the finished chunks are kept in {folder}: give the workers more "
                                         "memory or a smaller chunk, and rerun with --resume") from None
                write_chunk(folder, futures[future], frame, spec.hash)
                meter.add(len(frame))
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                client.cancel(pending)
        meter.add(0, force=True)
    finally:
        if own is not None:
            client.close()
            own.close()
    return read_results(folder)
