"""Running a sweep: chunks as tasks, in this process or on dask.distributed, each finished chunk written at once.

The cases are numbered in the spec's order (schemes, roads, speeds, then
parameter points innermost) and cut into chunks of ``spec.chunk``
consecutive cases; chunk i is the file ``chunk-{i:06d}.parquet``. The
driver holds the folder's lock (:func:`fullcar.files.exclusive_lock`) for the
whole run, submits every unfinished chunk, writes each result as it arrives
(the workers need no shared file system) with its checksum in the manifest,
and prints a progress line with cases done, rate and an ETA weighted by
each scheme's measured cost per case. With ``resume`` the chunks already in
the folder (with this spec's hash and their recorded checksums) are skipped,
so no case is computed twice; a chunk interrupted midway, edited or
truncated is computed again as a whole.

A small sweep runs in this process: below :data:`IN_PROCESS_SECONDS` of
estimated work a local cluster's start (worker processes importing NumPy,
SciPy and fullcar) costs more than it saves; so it does on a machine whose
cores are taken (fewer than :data:`FREE_CORES` free). Otherwise, without a client, a
``LocalCluster`` of worker processes (one thread each) runs on this machine; a
worker killed midway is replaced by its nanny and its task rescheduled by
the scheduler. Each task carries only its own cases' points and the part of
the spec that evaluates them (:func:`~fullcar.sweep.evaluate.task_spec`),
never the grid.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from fullcar.errors import ArgumentTypeError, ExecutionError, InputError, MissingDependencyError

from .evaluate import evaluate_chunk, join_columns, task_spec, timed_chunk
from .spec import PASSIVE, SweepSpec, load_spec, parse_spec
from .store import audit, chunk_path, prepare, read_manifest, read_results, write_chunk, write_manifest, write_record

__all__ = ["run", "as_spec", "chunk_tasks", "distributed_module", "lazy_chunk", "estimate_seconds", "worker_environ",
           "MALLOC_ENVIRON", "IN_PROCESS_SECONDS", "CASE_SECONDS", "FREE_CORES"]

#: Work (s of one core, estimated by :func:`estimate_seconds`) below which a sweep without a client runs in
#: this process. Measured here (``benchmarks/bench_sweep.py``, idle machine): a local cluster of 2 workers
#: takes 3–4 s to start and import and then runs 1.6–1.8× the rate of one process, so it is ahead only
#: beyond about 3.5 s / (1 − 1/1.7) ≈ 8.5 s of work.
IN_PROCESS_SECONDS = 10.0
#: Cores that must be free (:func:`_free_cores`) for a local cluster to be started: on a machine whose
#: cores are taken the workers share them with the driver and gain nothing.
FREE_CORES = 1.5
#: s over which the idle share of the CPUs is sampled (Linux ``/proc/stat``) before a local cluster is started.
IDLE_SAMPLE_SECONDS = 0.1
#: A priori cost of one case, s of one core (docs/sweeps.md, "Sizing"): a passive case in a batch and a
#: designed case (LQ design on the design model, closed on the plant). The ETA replaces them by the
#: measured costs as chunks finish.
CASE_SECONDS = {PASSIVE: 2e-4, "design": 6e-3}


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

    Only each chunk's own points are built (:meth:`SweepSpec.points_at`).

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
    n_points = spec.n_cases // max(len(spec.groups()), 1)
    for index in range(math.ceil(spec.n_cases / spec.chunk)):
        if index in skip:
            continue
        cases = np.arange(index * spec.chunk, min((index + 1) * spec.chunk, spec.n_cases))
        group, point = np.divmod(cases, n_points)
        yield index, cases, spec.points_at(point), group


def _cpu_times() -> tuple[float, float] | None:
    """(idle, total) CPU time of every CPU since boot, in clock ticks, from ``/proc/stat``; None where it is absent."""
    try:
        with open("/proc/stat", encoding="ascii") as handle:
            fields = handle.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu" or len(fields) < 6:
        return None
    try:
        ticks = [float(f) for f in fields[1:9]]  # user nice system idle iowait irq softirq steal (guests in user)
    except ValueError:
        return None
    return ticks[3] + ticks[4], sum(ticks)


def _free_cores() -> float:
    """Cores idle now, of those this process may run on: the CPUs' idle share over :data:`IDLE_SAMPLE_SECONDS`
    (``/proc/stat``); elsewhere the CPU count less the 1-minute load average, which lags a minute behind: a job
    that has just ended still counts."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    first = _cpu_times()
    if first is not None:
        time.sleep(IDLE_SAMPLE_SECONDS)
        second = _cpu_times()
        if second is not None and second[1] > first[1]:
            idle = (second[0] - first[0]) / (second[1] - first[1])
            return min(float(usable), idle * (os.cpu_count() or usable))
    try:
        return min(float(usable), (os.cpu_count() or 1) - os.getloadavg()[0])
    except OSError:  # no load average on this platform
        return float(usable)


def _case_seconds(scheme: str) -> float:
    return CASE_SECONDS[PASSIVE if scheme == PASSIVE else "design"]


def estimate_seconds(spec: SweepSpec, skip: set[int] = frozenset()) -> float:
    """A priori work of a sweep's unfinished chunks, s of one core (:data:`CASE_SECONDS` per case).

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    skip : set of int
        Finished chunks.

    Returns
    -------
    float

    Examples
    --------
    >>> spec = as_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "grid": {"c_s": [1e3, 2e3]}})
    >>> estimate_seconds(spec)
    0.0004
    """
    groups = spec.groups()
    n_points = spec.n_cases // max(len(groups), 1)
    total = 0.0
    for index in range(math.ceil(spec.n_cases / spec.chunk)):
        if index in skip:
            continue
        first, stop = index * spec.chunk, min((index + 1) * spec.chunk, spec.n_cases)
        for g in range(first // n_points, (stop - 1) // n_points + 1):
            n = min(stop, (g + 1) * n_points) - max(first, g * n_points)
            total += n * _case_seconds(groups[g][0])
    return total


#: glibc's malloc settings for local workers, bytes: blocks up to 32 MiB from the heap (a batched solve's
#: temporaries are a few MiB each), and up to 256 MiB of freed heap kept for the next chunk.
MALLOC_ENVIRON = {"MALLOC_MMAP_THRESHOLD_": 32 * 2**20, "MALLOC_TRIM_THRESHOLD_": 256 * 2**20}


def worker_environ() -> dict:
    """The environment a local cluster's nannies set before they spawn a worker: Dask's, with
    :data:`MALLOC_ENVIRON` in place of its ``MALLOC_TRIM_THRESHOLD_`` of 65536.

    Dask sets that threshold so that workers hand freed memory back to the
    system; set at all, it turns off glibc's adaptive mmap threshold, so every
    temporary of a batched solve (a few MiB) was mapped, faulted in and
    unmapped again. Measured on chunks of 5000 six-metric passive cases on 2
    workers (load average 8): 40–54 µs of system time per case with Dask's
    setting, 4–18 with these (user time 210–296 µs either way). Stated
    values, not Dask's removed: a nanny sets its variables in the driver's own
    environment too, so an earlier cluster's would otherwise be inherited.

    Returns
    -------
    dict
        Variable → value (one BLAS thread per worker among them).

    Examples
    --------
    >>> environ = worker_environ()
    >>> environ["MALLOC_TRIM_THRESHOLD_"] == 256 * 2**20, str(environ.get("OPENBLAS_NUM_THREADS"))
    (True, '1')
    """
    import dask

    distributed_module()  # its defaults enter dask's configuration when it is imported
    return dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {}) | MALLOC_ENVIRON


def _local_client(workers: int | None):
    import dask

    distributed = distributed_module()
    # The nannies read their environment when they are made: a worker a nanny restarts gets it too.
    with dask.config.set({"distributed.nanny.pre-spawn-environ": worker_environ()}):
        cluster = distributed.LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address="127.0.0.1:0")
    return distributed.Client(cluster), cluster


#: s a local worker may take to exit once told to (the nannies' own limit is 4 s, which a loaded machine's
#: interpreter teardown exceeds, and they then print "Worker process still alive ... killing").
_WORKER_EXIT_SECONDS = 60.0


async def _close_nannies(cluster, timeout: float) -> None:
    import asyncio

    await asyncio.gather(*(w.close(timeout=timeout) for w in list(cluster.workers.values())))


def _close_local(client, cluster, done: bool = True) -> None:
    """Stop a local cluster: when its work is ``done``, each worker exiting on its own (no "killing"
    warnings); after an interrupt or a failure at once (a worker busy with a task is killed)."""
    client.close()
    try:
        if done:
            cluster.sync(_close_nannies, cluster, _WORKER_EXIT_SECONDS)
    finally:
        cluster.close()


class _Progress:
    """One line per second at most: cases done of total, rate, and an ETA weighted by each scheme's cost.

    The ETA is the remaining cases of each scheme times that scheme's measured
    seconds per case (its a priori :data:`CASE_SECONDS`, scaled by what the
    measured schemes ran at, until one of its chunks finishes), divided by
    the parallelism observed so far (measured task seconds per wall second).
    """

    def __init__(self, spec: SweepSpec, tasks: list, done: int, stream):
        groups = spec.groups()
        self.total, self.done, self.start_done = spec.n_cases, done, done
        self.left: dict[str, int] = {}
        for _, _, _, group in tasks:
            for g, n in zip(*np.unique(group, return_counts=True)):
                self.left[groups[g][0]] = self.left.get(groups[g][0], 0) + int(n)
        self.cost: dict[str, list[float]] = {}
        self.work, self.shown = 0.0, -1
        self.stream, self.start, self.last = stream, time.perf_counter(), 0.0

    def per_case(self, scheme: str) -> float:
        if scheme in self.cost:
            return self.cost[scheme][0] / self.cost[scheme][1]
        measured = [(c[0] / c[1]) / _case_seconds(s) for s, c in self.cost.items()]
        return _case_seconds(scheme) * (float(np.mean(measured)) if measured else 1.0)

    def eta(self, elapsed: float) -> float:
        remaining = sum(n * self.per_case(s) for s, n in self.left.items())
        parallel = self.work / elapsed if elapsed > 0 and self.work > 0 else 1.0
        return remaining / max(parallel, 1e-9)

    def add(self, seconds: dict, force: bool = False) -> None:
        for scheme, (spent, cases) in seconds.items():
            self.done += cases
            self.left[scheme] = self.left.get(scheme, 0) - cases
            self.work += spent
            cost = self.cost.setdefault(scheme, [0.0, 0])
            cost[0] += spent
            cost[1] += cases
        now = time.perf_counter()
        if self.stream is None or (now - self.last < 1.0 and not force) or (force and self.done == self.shown):
            return
        self.last, self.shown = now, self.done
        elapsed = now - self.start
        rate = (self.done - self.start_done) / max(elapsed, 1e-9)
        share = 100.0 * self.done / max(self.total, 1)
        print(f"sweep: {self.done}/{self.total} cases ({share:.0f}%), {rate:.0f} cases/s, "
              f"ETA {self.eta(elapsed):.0f} s", file=self.stream, flush=True)


class _Records:
    """The manifest's chunk records, written as chunks finish: at most once a second (and never more than
    5 % of the time), and at the end; a chunk whose record a kill lost is computed again by ``--resume``."""

    def __init__(self, folder: Path):
        self.folder, self.body = folder, read_manifest(folder)
        self.last, self.cost, self.pending = time.perf_counter(), 0.0, False

    def add(self, index: int, record: dict) -> None:
        self.body["chunks"][str(index)] = record
        self.pending = True
        if time.perf_counter() - self.last > max(1.0, 20 * self.cost):
            self.flush()

    def flush(self) -> None:
        if self.pending:
            start = time.perf_counter()
            write_manifest(self.folder, self.body)
            self.last = time.perf_counter()
            self.cost, self.pending = self.last - start, False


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
        The normalised spec (:attr:`SweepSpec.data`), or its :func:`~fullcar.sweep.evaluate.task_spec`.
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
    if index in audit(path, only={index}).good:
        return pandas().read_parquet(chunk_path(path, index))
    columns = evaluate_chunk(spec_data, parameters, cases, points, groups, group)
    write_record(path, index, write_chunk(path, index, columns, spec_hash))
    return pandas().DataFrame(columns, copy=False)  # the columns are this call's own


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
    data = task_spec(spec.data)
    parts = [task(data, spec.hash, str(folder), index, names, cases, points, groups, group)
             for index, cases, points, group in chunk_tasks(spec)]
    return dd.from_delayed(parts, meta=_columns_meta(spec), verify_meta=False)


def run(spec, client=None, *, output: str | Path | None = None, resume: bool = False, workers: int | None = None,
        progress=True, lazy: bool = False, in_process: bool | None = None):
    """Run a sweep; returns the results table (pandas, one row per case, ordered by case number).

    Parameters
    ----------
    spec : SweepSpec, path or dict
        The sweep (:mod:`fullcar.sweep.spec`).
    client : distributed.Client, optional
        Run on this cluster; default this process for a small sweep, else a
        local cluster of ``workers`` processes.
    output : path, optional
        Results folder (default the spec's ``output``): new, empty, or this
        sweep's with ``resume``. Locked for the run (:func:`fullcar.files.exclusive_lock`).
    resume : bool
        Finish a sweep already started in ``output``, skipping its finished chunks.
    workers : int, optional
        Worker processes of a local cluster (default 2); given, it asks for that cluster whatever the
        sweep's size.
    progress : bool or file
        Progress lines to standard error (True), to this file, or none (False or None).
    lazy : bool
        Return a dask DataFrame at once, one partition per chunk, and compute
        nothing: ``.compute()`` (on the default scheduler, e.g. ``client``'s)
        runs the unfinished chunks, writes each chunk's file as its task ends
        and reads the finished ones, so an interrupted computation resumes.
        The tasks write where they run: the folder must be theirs too (a local
        cluster, or a shared file system). The folder is locked while it is
        prepared only. ``workers``, ``progress`` and ``in_process`` do not apply.
    in_process : bool, optional
        Evaluate the chunks in this process (True) or on a cluster (False);
        default: in this process when neither ``client`` nor ``workers`` is given
        and the estimated work (:func:`estimate_seconds`) is below :data:`IN_PROCESS_SECONDS`,
        or fewer than :data:`FREE_CORES` cores are free (their idle share, sampled over
        :data:`IDLE_SAMPLE_SECONDS`).

    Returns
    -------
    pandas.DataFrame or dask.dataframe.DataFrame
        Columns ``case``, ``scheme``, ``road``, ``speed [m/s]``, the varied
        and tied parameters with units, the metrics (:func:`fullcar.sweep.evaluate.metric_columns`,
        e.g. ``"y8_ddot rms [m/s^2]"``) and ``error`` (the message of a failed
        case, "" otherwise). Lazy: the same rows, each partition indexed from 0.

    Raises
    ------
    FileError
        The folder is another run's (locked), another sweep's, of other files,
        or this sweep's without ``resume``.
    ExecutionError
        The workers running a chunk died again and again (out of memory,
        killed); the finished chunks are kept for ``resume``.

    Examples
    --------
    Three seat dampers of the quarter car, in this process (a small sweep):

    >>> import tempfile
    >>> table = run({"model": "quarter2", "metrics": ["suspension_travel"], "grid": {"c_s": [1e3, 2e3]}},
    ...             output=tempfile.mkdtemp() + "/r", progress=False)
    >>> print((table["suspension_travel rms [m]"] * 1e3).round(2).tolist())
    [16.08, 11.38]

    The lazy form computes nothing until asked, here on dask's synchronous
    scheduler (no cluster):

    >>> import dask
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
    from fullcar.files import exclusive_lock

    spec = as_spec(spec)
    progress = sys.stderr if progress is True else None if progress is False or progress is None else progress
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 512):
        raise InputError(f"workers: expected an integer in 1..512, got {workers!r}")
    if output is not None and (not isinstance(output, (str, os.PathLike)) or not str(output)):
        raise InputError(f"output: expected a folder path, got {output!r}")
    if in_process is not None and not isinstance(in_process, bool):
        raise ArgumentTypeError(f"in_process: expected True, False or None, got {in_process!r}")
    folder = Path(output if output is not None else spec.output)

    def note(line: str) -> None:
        if progress is not None:
            print(line, file=progress, flush=True)

    if lazy:
        distributed_module()
        with exclusive_lock(folder, flag="-o", notify=note):
            prepare(folder, spec, resume=resume, notify=note)
        return _lazy(spec, folder)
    with exclusive_lock(folder, flag="-o", notify=note):
        done = prepare(folder, spec, resume=resume, notify=note)
        here = in_process if in_process is not None else (client is None and workers is None and (
            estimate_seconds(spec, done) < IN_PROCESS_SECONDS or _free_cores() < FREE_CORES))
        tasks = list(chunk_tasks(spec, done))
        finished = spec.n_cases - sum(len(t[1]) for t in tasks)
        if done:
            note(f"sweep: resuming, {len(done)} chunk(s) ({finished} cases) already finished")
        meter = _Progress(spec, tasks, finished, progress)
        records = _Records(folder)
        computed: dict[int, dict] = {}
        try:
            if here:
                _run_here(spec, tasks, folder, records, meter, computed)
            else:
                _run_cluster(spec, tasks, folder, records, meter, client, workers, note, computed)
        except BaseException:
            records.flush()
            state = audit(folder, records.body)
            note(f"sweep: stopped with {state.missing_cases} of {state.cases} cases missing; the "
                 f"{len(state.good)} finished chunk(s) are kept: finish with --resume")
            raise
        records.flush()
        meter.add({}, force=True)
        return _table(folder, done, computed)


def _table(folder: Path, done: set[int], computed: dict):
    """The results table: this run's chunks from their columns as computed (their files were written from
    these very columns, so reading and hashing them back again was only a fixed cost), the chunks resumed
    from the folder read."""
    from fullcar.optional import pandas

    if not computed:
        return read_results(folder)
    # Chunk i holds cases [i·chunk, (i+1)·chunk) in order, so the chunks in index order are the table in
    # case order; only resumed chunks, read apart, need the sort. One frame for the whole run: a frame
    # costs 0.4 ms to build, whatever its length; not copied (0.55 ms with the copy): the columns are
    # this run's own, nothing else holds them.
    table = pandas().DataFrame(join_columns([computed[i] for i in sorted(computed)]), copy=False)
    if not done:
        return table
    table = pandas().concat([table, read_results(folder, only=done)], ignore_index=True)
    return table.sort_values("case", kind="stable").reset_index(drop=True)


def _finish(spec: SweepSpec, folder: Path, index: int, columns: dict, seconds: dict, records: _Records, meter,
            computed: dict) -> None:
    records.add(index, write_chunk(folder, index, columns, spec.hash))
    computed[index] = columns
    meter.add(seconds)


def _run_here(spec: SweepSpec, tasks: list, folder: Path, records: _Records, meter, computed: dict) -> None:
    data, names, groups = task_spec(spec.data), spec.parameters(), spec.groups()
    for index, cases, points, group in tasks:
        columns, seconds = timed_chunk(data, names, cases, points, groups, group)
        _finish(spec, folder, index, columns, seconds, records, meter, computed)


def _run_cluster(spec: SweepSpec, tasks: list, folder: Path, records: _Records, meter, client, workers, note,
                 computed: dict) -> None:
    distributed = distributed_module()
    own, done = None, False
    if client is None:
        client, own = _local_client(workers)
    try:
        if client.scheduler_info().get("services", {}).get("dashboard"):
            note(f"sweep: dashboard at {client.dashboard_link}")
        data, names, groups = task_spec(spec.data), spec.parameters(), spec.groups()
        # Each task carries its own cases and the few hundred bytes of the spec that evaluate them, never
        # the grid: nothing to scatter, no shared state between runs on one client. pure=False: each
        # run's tasks have their own keys.
        futures = {client.submit(timed_chunk, data, names, cases, points, groups, group, pure=False): index
                   for index, cases, points, group in tasks}
        try:
            for future in distributed.as_completed(futures):
                try:
                    columns, seconds = future.result()
                except distributed.KilledWorker as exc:
                    raise ExecutionError(f"chunk {futures[future]}: its workers died while running it ({exc}); "
                                         f"the finished chunks are kept in {folder}: give the workers more "
                                         "memory or a smaller chunk, and rerun with --resume") from None
                _finish(spec, folder, futures[future], columns, seconds, records, meter, computed)
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                client.cancel(pending)
        done = True
    finally:
        if own is not None:
            _close_local(client, own, done)
