"""Sweep throughput: cases/s on 1 and 2 local Dask worker processes, against the single-case API in a loop.

Run from the repository root, BLAS single-threaded (one thread per worker process):

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweep.py [passive] [mixed] [design] [small] [pieces]

Two sweeps of the 8-DOF car on ISO 8608 class C at 20 m/s:

* passive seat RMS (y8_ddot) over a grid of front spring x damper x seat damper;
* LQ design ("comfort", independent wheels and with preview) over the body mass m5
  (every case its own design problem; the seat, lumped into the design model,
  would leave it unchanged): design on full7 (seat lumped), close on full8,
  stationary RMS, chunks of 50 designs.

Each sweep's time excludes the cluster's start (the client is made first).
References, side by side in one run: the single-case API in a loop
(``covariance_rms(Vehicle)``; ``design().close()`` then ``covariance_rms``),
for the passive sweep also ``batch_rms`` on all its cases in this process
(the computation without Dask, Parquet or the driver), and, for the design,
the bare SciPy cost of one case: ``solve_continuous_are`` on the design
problem plus ``solve_continuous_lyapunov`` on its closed loop.

The machine is shared: the header prints the load average, and each sweep
also reports the CPU time of all its processes (driver, scheduler, workers)
per case, which other load inflates less than the wall-clock rate.
``bench_sweep.py passive`` or ``bench_sweep.py design`` runs one part.

``bench_sweep.py mixed``: the six metrics of ``examples/sweep-passive.toml``
(its roads, speeds, tie and seat-damper sample) on a grid 25 x 40 x 25
points, 10⁵ cases in chunks of 5000, run as a user runs it: the command
``fullcar sweep SPEC -o DIR --workers 2`` in a subprocess (its imports, the
cluster's start and stop included; the steady rate is read from its own
progress lines, timed as they arrive), and the same command without
``--workers`` (the default path: in this process when fewer than
``FREE_CORES`` cores are free); against the single-case API in a plain loop over the
same cases (``covariance_rms`` of each ``Vehicle``, timed on 300 of them)
and ``batch_rms`` in this process. ``MIXED_ROUNDS`` interleaved rounds, each printed.

``bench_sweep.py small``: sweeps as a user starts them (``run(spec)``, no
client: in this process below ``IN_PROCESS_SECONDS`` of estimated work or
when fewer than ``FREE_CORES`` cores are free, else a fresh local cluster,
its start included) against the single-case API in a
plain loop over the same cases, side by side in this process, in wall and
in this process's CPU time, with the free cores seen; the goal is a ratio
loop / sweep at or above 1 (a sweep never loses to the loop), which a sweep of
ten designs in this process misses by its fixed cost (docs/sweeps.md). For up
to 20 passive cases also a loop that keeps its numbers in a file (a pandas
frame of its rows, ``DataFrame.to_parquet``), in the same rounds.

``bench_sweep.py pieces`` (not in the default set): where a one-case sweep's
time goes, passive and with a design, each part of ``run`` timed (the mean of
30 runs in this process).
"""

from __future__ import annotations

import math
import os
import re
import sys
import tempfile
import time

import numpy as np
from scipy import linalg

from fullcar.analysis.batch import batch_rms
from fullcar.analysis.covariance import covariance_rms
from fullcar.design import design, design_problem, load_scheme
from fullcar.parameters import default_parameters, derive_set
from fullcar.road import RoadSpectrum
from fullcar.sweep import parse_spec, run
from fullcar.sweep.run import FREE_CORES, IN_PROCESS_SECONDS, _free_cores, estimate_seconds
from fullcar.vehicle import Vehicle

PASSIVE = {"model": "full8", "chunk": 5000, "speeds": [20.0], "roads": ["C"], "schemes": ["passive"],
           "metrics": ["y8_ddot"], "grid": {"k2": {"start": 12000.0, "stop": 26000.0, "num": 25},
                                            "c2": {"start": 600.0, "stop": 2400.0, "num": 40},
                                            "c9": {"start": 800.0, "stop": 2500.0, "num": 100}}}
# 10⁵ cases, 20 chunks: the steady rate of a sweep at scale. At 2·10⁴ cases (4 chunks) the fixed
# costs (first tasks' latency, the final read of the folder) take 15–20 % of a 2-second run.


#: The six metrics of examples/sweep-passive.toml, its conditions, tie and sample, on a grid scaled to 10⁵ cases.
MIXED_METRICS = ["y8_ddot", "y5_ddot", "suspension1_travel", "suspension3_travel", "tyre1_deflection",
                 "tyre3_deflection"]
MIXED = {"model": "full8", "chunk": 5000, "speeds": [20.0, 30.0], "roads": ["B", "C"], "schemes": ["passive"],
         "metrics": MIXED_METRICS, "grid": {"k2": {"start": 12000.0, "stop": 26000.0, "num": 25},
                                            "c2": {"start": 600.0, "stop": 2400.0, "num": 40}},
         "tie": {"k4": "k2", "c4": "c2"},
         "sample": {"method": "lhs", "count": 25, "seed": 1, "bounds": {"c9": [600.0, 3000.0]}}}
MIXED_ROUNDS = 2

DESIGN_CHUNK = 50
BODY_MASS = (1400.0, 1900.0)  # kg, m5


def design_spec(variant: str, n: int) -> dict:
    return {"model": "full8", "chunk": DESIGN_CHUNK, "speeds": [20.0], "roads": ["C"],
            "schemes": [f"comfort/{variant}"], "metrics": ["y8_ddot", "suspension1_travel", "tyre1_deflection"],
            "grid": {"m5": {"start": BODY_MASS[0], "stop": BODY_MASS[1], "num": n}}}


def _cpu_seconds() -> dict[int, float]:
    """CPU time (user + system, s) of this process and each of its children, by pid."""
    import psutil

    me = psutil.Process()
    seconds = {}
    for proc in [me, *me.children(recursive=True)]:
        try:
            times = proc.cpu_times()
        except psutil.Error:
            continue
        seconds[proc.pid] = times.user + times.system
    return seconds


def sweep_rate(spec: dict, workers: int, cpu: list | None = None) -> float:
    """Cases per second of a sweep on a fresh local cluster; appends the CPU s per case of all processes to ``cpu``."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client, \
            tempfile.TemporaryDirectory() as out:
        client.wait_for_workers(workers)
        # Imports and per-process caches (Padé blocks, road models) outside the timing: a small warm-up sweep.
        name, axis = next(iter(spec["grid"].items()))
        warm = {k: v for k, v in spec.items() if k not in ("sample", "tie")} | {
            "chunk": 1, "grid": {name: axis | {"num": 2 * workers}}}
        run(warm, client, output=os.path.join(out, "warm"), progress=None)
        before = _cpu_seconds()
        start = time.perf_counter()
        table = run(spec, client, output=os.path.join(out, "timed"), progress=None)
        elapsed = time.perf_counter() - start
        after = _cpu_seconds()
    assert (table["error"] == "").all()
    if cpu is not None:
        cpu.append(sum(t - before.get(pid, 0.0) for pid, t in after.items()) / len(table))
    return len(table) / elapsed


def single_passive(n: int) -> float:
    spectrum = RoadSpectrum.from_class("C")
    start = time.perf_counter()
    for k in np.linspace(12000.0, 26000.0, n):
        covariance_rms(Vehicle("full8").with_parameters(k2=float(k)), spectrum, 20.0, ["y8_ddot"])
    return (time.perf_counter() - start) / n


def batched_passive() -> tuple[float, float]:
    """(wall s, CPU s) per case of ``batch_rms`` on every case of the passive sweep, in this process."""
    spec = parse_spec(PASSIVE)
    points = spec.points()
    params = dict(default_parameters("full8")) | {n: points[:, j].copy() for j, n in enumerate(spec.parameters())}
    spectrum = RoadSpectrum.from_class("C")
    batch_rms("full8", {k: (v[:10] if np.ndim(v) else v) for k, v in params.items()}, ["y8_ddot"],
              spectrum=spectrum, speed=20.0)
    wall, cpu = time.perf_counter(), time.process_time()
    batch_rms("full8", params, ["y8_ddot"], spectrum=spectrum, speed=20.0, chunk=PASSIVE["chunk"])
    return (time.perf_counter() - wall) / len(points), (time.process_time() - cpu) / len(points)


def single_design(variant: str, n: int) -> float:
    spectrum = RoadSpectrum.from_class("C")
    masses = np.linspace(*BODY_MASS, n + 1)
    start = time.perf_counter()
    for i, mass in enumerate(masses):
        if i == 1:  # the first case (imports, road models built once per process) is not timed
            start = time.perf_counter()
        plant = Vehicle("full8").with_parameters(m5=float(mass))
        loop = design(Vehicle("full7", derive_set(plant.params, "full7", "lump")), "comfort", variant=variant,
                      speed=20.0).close(plant)
        covariance_rms(loop, spectrum, 20.0, ["y8_ddot", "suspension1_travel", "tyre1_deflection"])
    return (time.perf_counter() - start) / n


def _problems(variant: str, n: int) -> list:
    scheme = load_scheme("comfort")
    return [design_problem(Vehicle("full7", derive_set(Vehicle("full8").with_parameters(m5=float(mass)).params,
                                                      "full7", "lump")), scheme, variant=variant, speed=20.0)
            for mass in np.linspace(*BODY_MASS, n)]


def _bare(problems: list) -> None:
    for p in problems:
        P = linalg.solve_continuous_are(p.A, p.B, p.Q, p.R, s=p.N)
        K = np.linalg.solve(p.R, p.B.T @ P + p.N.T)
        linalg.solve_continuous_lyapunov(p.A - p.B @ K, -p.G @ p.noise @ p.G.T)


def bare_scipy(variant: str, n: int) -> float:
    """Riccati on the design problem + Lyapunov on its closed loop, nothing else (SciPy only)."""
    problems = _problems(variant, n)
    start = time.perf_counter()
    _bare(problems)
    return (time.perf_counter() - start) / n


def chunk_against_bare(variant: str, rounds: int = 5) -> tuple[float, float]:
    """(chunk, bare) CPU seconds per case: one worker's chunk of DESIGN_CHUNK designs in this process,
    interleaved with the bare SciPy solves of the same cases, best of ``rounds`` (robust to a loaded machine)."""
    from fullcar.sweep.evaluate import evaluate_chunk
    from fullcar.sweep.run import chunk_tasks

    spec = parse_spec(design_spec(variant, DESIGN_CHUNK))
    _, cases, points, group = next(chunk_tasks(spec))
    problems = _problems(variant, DESIGN_CHUNK)
    ours, bare = [], []
    for _ in range(rounds + 1):  # the first round warms the caches
        t0 = time.process_time()
        evaluate_chunk(spec.data, spec.parameters(), cases, points, spec.groups(), group)
        t1 = time.process_time()
        _bare(problems)
        t2 = time.process_time()
        ours.append(t1 - t0)
        bare.append(t2 - t1)
    return min(ours[1:]) / DESIGN_CHUNK, min(bare[1:]) / DESIGN_CHUNK


def passive() -> None:
    n = parse_spec(PASSIVE).n_cases
    one = single_passive(300)
    wall, cpu = batched_passive()
    print(f"\npassive seat RMS, {n} cases, chunk {PASSIVE['chunk']}; single-case API loop {one * 1e3:.3f} ms/case "
          f"({1 / one:.0f} cases/s); batch_rms in this process {wall * 1e6:.1f} us/case ({1 / wall:.0f} cases/s, "
          f"CPU {cpu * 1e6:.1f} us/case)")
    cpus: list[float] = []
    rates = {w: sweep_rate(PASSIVE, w, cpus) for w in (1, 2)}
    for (w, r), c in zip(rates.items(), cpus):
        print(f"  {w} worker(s): {r:8.0f} cases/s  {1e6 / r:8.1f} us/case  {r * one:6.1f}x the loop  "
              f"CPU of all processes {c * 1e6:6.1f} us/case")
    print(f"  scaling 2/1 workers: {rates[2] / rates[1]:.2f}")


def _toml(spec: dict) -> str:
    """A spec table as TOML (the few value kinds a spec holds)."""
    def value(v):
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return f'"{v}"' if isinstance(v, str) else repr(v)

    lines = [f"{k} = {value(v)}" for k, v in spec.items() if not isinstance(v, dict)]
    for table in ("grid", "tie", "sample"):
        lines += [f"[{table}]"] + [f"{k} = {value(v)}" for k, v in spec.get(table, {}).items()]
    return "\n".join(lines) + "\n"


_PROGRESS = re.compile(r"sweep: (\d+)/(\d+) cases")


def cli_sweep(spec: dict, folder: str, workers: int | None = 2) -> dict:
    """``fullcar sweep SPEC -o folder [--workers N]`` in a subprocess, as a user types it.

    Returns the wall time of the whole command (s), the CPU time of it and every process it started
    (driver, scheduler, nannies, workers; s, from the children's resource usage), and the steady rate:
    cases between its first and its last progress line over the time between them (each line timed as it
    arrives), which leaves out the imports, the cluster's start and stop and the first chunks' latency.
    """
    import resource
    import subprocess

    path = os.path.join(folder, "spec.toml")
    with open(path, "w") as handle:
        handle.write(_toml(spec))
    command = [os.path.join(os.path.dirname(sys.executable), "fullcar"), "sweep", path, "-o",
               os.path.join(folder, "out")] + ([] if workers is None else ["--workers", str(workers)])
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    lines = []
    with subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
                          env=os.environ | {"OPENBLAS_NUM_THREADS": "1"}) as proc:
        for line in proc.stderr:
            match = _PROGRESS.search(line)
            if match:
                lines.append((time.perf_counter(), int(match.group(1))))
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert proc.returncode == 0, f"fullcar sweep exited {proc.returncode}"
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    (t0, n0), (t1, n1) = lines[0], lines[-1]
    return {"wall": wall, "cpu": cpu, "steady": (n1 - n0) / (t1 - t0) if t1 > t0 else math.nan,
            "first": t0 - start, "where": "cluster" if workers else "default"}


def mixed_loop(spec: dict, n: int = 300) -> tuple[float, float]:
    """(wall, CPU) s per case of the single-case API over ``n`` of the sweep's cases, evenly spread."""
    parsed = parse_spec(spec)
    groups, points, names = parsed.groups(), parsed.points(), parsed.parameters()
    spectra = {road: RoadSpectrum.from_class(road) for _, road, _ in groups}
    cases = np.linspace(0, parsed.n_cases - 1, n).astype(int)
    wall, cpu = time.perf_counter(), time.process_time()
    for case in cases:
        group, point = divmod(int(case), len(points))
        _, road, speed = groups[group]
        values = dict(zip(names, points[point].tolist()))
        covariance_rms(Vehicle("full8").with_parameters(**values), spectra[road], speed, spec["metrics"])
    return (time.perf_counter() - wall) / n, (time.process_time() - cpu) / n


def mixed_batch(spec: dict) -> tuple[float, float]:
    """(wall, CPU) s per case of ``batch_rms`` over one chunk of the sweep's cases (one condition) in this process."""
    from fullcar.sweep.evaluate import BATCH_SETS

    parsed = parse_spec(spec)
    points = parsed.points()[:spec["chunk"]]
    params = dict(default_parameters("full8")) | {n: points[:, j].copy() for j, n in enumerate(parsed.parameters())}
    spectrum = RoadSpectrum.from_class("C")
    wall, cpu = time.perf_counter(), time.process_time()
    batch_rms("full8", params, spec["metrics"], spectrum=spectrum, speed=20.0, chunk=BATCH_SETS)
    return (time.perf_counter() - wall) / len(points), (time.process_time() - cpu) / len(points)


def mixed() -> None:
    n = parse_spec(MIXED).n_cases
    print(f"\nmixed metrics ({', '.join(MIXED_METRICS)}), {n} cases, chunk {MIXED['chunk']}, 2 roads x 2 speeds; "
          f"interleaved, best of {MIXED_ROUNDS}; load average before {os.getloadavg()[0]:.1f}")
    mixed_loop(MIXED, 5)  # imports and caches
    mixed_batch(MIXED | {"chunk": 20})
    loops, batches, clis = [], [], []
    for _ in range(MIXED_ROUNDS):
        loops.append(mixed_loop(MIXED))
        batches.append(mixed_batch(MIXED))
        for workers in (2, None):
            with tempfile.TemporaryDirectory() as folder:
                clis.append(cli_sweep(MIXED, folder, workers) | {"load": os.getloadavg()[0]})
    loop = min(w for w, _ in loops)
    batch_cpu = min(c for _, c in batches)
    print(f"  single-case API loop: {loop * 1e3:.3f} ms/case ({1 / loop:.0f} cases/s), CPU "
          f"{min(c for _, c in loops) * 1e3:.3f} ms/case")
    print(f"  batch_rms, one chunk in this process: {min(w for w, _ in batches) * 1e6:.1f} us/case, CPU "
          f"{batch_cpu * 1e6:.1f} us/case ({1 / batch_cpu:.0f} cases per CPU-s; two busy cores: "
          f"{2 / batch_cpu:.0f} cases/s at most)")
    for c in clis:
        how = "--workers 2" if c["where"] == "cluster" else "(default: where the free-core rule puts it)"
        print(f"  `fullcar sweep {how}`: {c['wall']:.2f} s wall ({n / c['wall']:.0f} cases/s end to end, first "
              f"chunk at {c['first']:.1f} s), steady {c['steady']:.0f} cases/s ({c['steady'] * loop:.0f}x the loop), "
              f"CPU of all its processes {c['cpu'] / n * 1e6:.0f} us/case; load average at its end {c['load']:.1f}")
    print(f"  load average after {os.getloadavg()[0]:.1f}")


def designs() -> None:
    for variant, cases in (("independent", 400), ("preview", 200)):
        loop = single_design(variant, 20)
        bare = bare_scipy(variant, 20)
        rates = {w: sweep_rate(design_spec(variant, cases), w) for w in (1, 2)}
        bare = min(bare, bare_scipy(variant, 20))  # before and after the sweeps: the lower, against a loaded machine
        print(f"\nLQ design comfort/{variant}, {cases} cases, chunk {DESIGN_CHUNK}; single-case API loop "
              f"{loop * 1e3:.2f} ms/case, bare SciPy Riccati + Lyapunov {bare * 1e3:.2f} ms/case")
        for w, r in rates.items():
            print(f"  {w} worker(s): {r:8.1f} cases/s  {1e3 / r:8.2f} ms/case  {r * loop:5.2f}x the loop  "
                  f"wall per case {1 / (r * bare):5.2f}x the bare SciPy cost, per worker {w / (r * bare):5.2f}x")
        print(f"  scaling 2/1 workers: {rates[2] / rates[1]:.2f}")
        ours, bare_cpu = chunk_against_bare(variant)
        print(f"  one chunk in-process, CPU time interleaved with the bare solves (best of 5): {ours * 1e3:.2f} "
              f"ms/case against {bare_cpu * 1e3:.2f} ms/case bare: {ours / bare_cpu:.2f}x")


#: The loop is timed on at most this many cases and scaled to the sweep's (its cost per case is constant).
LOOP_CASES = 300


def _loop_seconds(spec: dict) -> tuple[float, float]:
    """(wall, CPU) s of the single-case API over the cases of a one-axis spec in a plain loop (what a user
    would write): timed on at most LOOP_CASES of them, evenly spread, and scaled to all."""
    name, axis = next(iter(spec["grid"].items()))
    values = np.linspace(axis["start"], axis["stop"], axis["num"])
    values, scale = values[::max(1, len(values) // LOOP_CASES)], len(values)
    scale /= len(values)
    spectrum = RoadSpectrum.from_class("C")
    scheme = spec["schemes"][0]
    start, cpu = time.perf_counter(), time.process_time()
    for value in values:
        plant = Vehicle("full8").with_parameters(**{name: float(value)})
        system = plant
        if scheme != "passive":
            model = Vehicle("full7", derive_set(plant.params, "full7", "lump"))
            system = design(model, scheme.split("/")[0], variant=scheme.split("/")[1], speed=20.0).close(plant)
        covariance_rms(system, spectrum, 20.0, spec["metrics"])
    return (time.perf_counter() - start) * scale, (time.process_time() - cpu) * scale


def _kept_loop_seconds(spec: dict, folder: str) -> float:
    """Wall s of a passive loop that keeps its numbers in a file: each case's row (the varied parameter and the
    metrics; a sweep's table also has the case, scheme, road, speed and error columns), then one pandas frame
    written with ``DataFrame.to_parquet`` (no lock, manifest or fsync). For a few cases only."""
    import pandas as pd

    name, axis = next(iter(spec["grid"].items()))
    spectrum = RoadSpectrum.from_class("C")
    start = time.perf_counter()
    rows = []
    for value in np.linspace(axis["start"], axis["stop"], axis["num"]):
        rms = covariance_rms(Vehicle("full8").with_parameters(**{name: float(value)}), spectrum, 20.0,
                             spec["metrics"]).values
        rows.append({f"{name} [kg]": float(value)} | {f"{m} rms": v for m, v in zip(spec["metrics"], rms)})
    pd.DataFrame(rows).to_parquet(os.path.join(folder, "loop.parquet"))
    return time.perf_counter() - start


def small() -> None:
    print(f"\nsmall sweeps, run(spec) with no client (in this process below {IN_PROCESS_SECONDS:g} s of estimated "
          f"work or below {FREE_CORES:g} free cores, else a local cluster of 2 workers, its start included) "
          "against a plain single-case loop "
          f"(timed on at most {LOOP_CASES} of the cases, scaled)")
    cases = [("passive", 1), ("passive", 5), ("passive", 20), ("passive", 2000), ("passive", 20000),
             ("comfort/independent", 1), ("comfort/independent", 3), ("comfort/independent", 10),
             ("comfort/independent", 200), ("comfort/independent", 2500)]

    def small_spec(scheme, n):
        axis = {"m5": {"start": BODY_MASS[0], "stop": BODY_MASS[1], "num": n}}
        return {"model": "full8", "chunk": 5000 if scheme == "passive" else DESIGN_CHUNK, "speeds": [20.0],
                "roads": ["C"], "schemes": [scheme], "metrics": ["y8_ddot"], "grid": axis}

    # Both sides warm: imports (a sweep's pandas and pyarrow among them) and per-process caches outside the
    # timing, as for a user's second sweep in one session; the one-off import cost is printed apart.
    start = time.perf_counter()
    for scheme in ("passive", "comfort/independent"):
        with tempfile.TemporaryDirectory() as out:
            run(small_spec(scheme, 2), output=os.path.join(out, "r"), progress=None)
        _loop_seconds(small_spec(scheme, 2))
    print(f"  warm-up (imports, caches; once per process): {time.perf_counter() - start:.2f} s")
    for scheme, n in cases:
        spec = small_spec(scheme, n)
        parsed = parse_spec(spec)
        estimate = estimate_seconds(parsed)
        # Interleaved, best of several (more for the short ones) against the load's noise; wall and this
        # process's CPU time (a cluster's workers are other processes: their CPU is not in it).
        rounds = 15 if estimate < 0.05 else 5 if estimate < 0.5 else 3 if estimate < 5 else 1
        loop, swept, loop_cpu, swept_cpu, free, kept = math.inf, math.inf, math.inf, math.inf, [], math.inf
        keeps = scheme == "passive" and n <= 20  # where the sweep's files are most of its time
        for _ in range(rounds):
            wall, cpu = _loop_seconds(spec)
            loop, loop_cpu = min(loop, wall), min(loop_cpu, cpu)
            with tempfile.TemporaryDirectory() as out:
                start, cpu = time.perf_counter(), time.process_time()
                table = run(spec, output=os.path.join(out, "r"), progress=None)
                swept = min(swept, time.perf_counter() - start)
                swept_cpu = min(swept_cpu, time.process_time() - cpu)
            if keeps:  # in the same rounds as the two above, so that the load's drift is shared
                with tempfile.TemporaryDirectory() as out:
                    kept = min(kept, _kept_loop_seconds(spec, out))
            # After the timing: the rule samples the CPUs' idle share over 0.1 s, and a run right after a
            # sleep starts with cold caches (measured: 1-case sweeps 60 % slower).
            free.append(_free_cores())
        assert (table["error"] == "").all()
        here = estimate < IN_PROCESS_SECONDS or min(free) < FREE_CORES
        where = "here" if here else "cluster"
        kept = f"; loop keeping its table (to_parquet) {kept * 1e3:.2f} ms, that / sweep {kept / swept:4.2f}" \
            if keeps else ""
        print(f"  {scheme:20s} {n:6d} cases ({where:7s}, estimated {estimate:6.2f} s, free cores "
              f"{min(free):4.1f}-{max(free):4.1f}, best of {rounds}): loop {loop * 1e3:9.2f} ms, sweep {swept * 1e3:9.2f} ms, "
              f"loop/sweep {loop / swept:5.2f}; CPU of this process: loop {loop_cpu * 1e3:9.2f} ms, sweep "
              f"{swept_cpu * 1e3:9.2f} ms, ratio {loop_cpu / swept_cpu:5.2f}{kept}")


def pieces(reps: int = 30) -> None:
    """Where a one-case sweep's time goes: the mean over ``reps`` runs in this process of each part of
    :func:`fullcar.sweep.run` (each wrapped with a timer; the wrappers add a few µs)."""
    import collections
    import functools
    import importlib

    runner = importlib.import_module("fullcar.sweep.run")  # the module: fullcar.sweep.run is also the function

    spent = collections.defaultdict(float)

    def timed(module, name, label):
        real = getattr(module, name)

        @functools.wraps(real)
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return real(*args, **kwargs)
            finally:
                spent[label] += time.perf_counter() - start
        return wrapper

    parts = {"as_spec": "the spec's checks", "prepare": "the folder and its first manifest",
             "timed_chunk": "the chunk's evaluation", "write_chunk": "the chunk's file",
             "_table": "the results frame"}
    saved = {name: getattr(runner, name) for name in parts} | {"flush": runner._Records.flush}
    real_fsync = os.fsync
    try:
        for name, label in parts.items():
            setattr(runner, name, timed(runner, name, label))
        runner._Records.flush = timed(runner._Records, "flush", "the last manifest")
        os.fsync = timed(os, "fsync", "(the fsyncs within these)")
        print(f"\nwhere a one-case sweep's time goes (full8, class C, 20 m/s; mean of {reps} runs in this process)")
        for scheme in ("passive", "comfort/independent"):
            spec = {"model": "full8", "chunk": 50, "speeds": [20.0], "roads": ["C"], "schemes": [scheme],
                    "metrics": ["y8_ddot"], "grid": {"m5": [1500.0]}}
            for _ in range(5):  # warm
                with tempfile.TemporaryDirectory() as out:
                    run(spec, output=os.path.join(out, "r"), progress=None)
            spent.clear()
            total = 0.0
            for _ in range(reps):
                with tempfile.TemporaryDirectory() as out:
                    start = time.perf_counter()
                    run(spec, output=os.path.join(out, "r"), progress=None)
                    total += time.perf_counter() - start
            syncs = spent.pop("(the fsyncs within these)")
            rest = total - sum(spent.values())
            print(f"  {scheme}: {total / reps * 1e3:.2f} ms in all; " + ", ".join(
                f"{label} {seconds / reps * 1e3:.2f} ms" for label, seconds in
                sorted(spent.items(), key=lambda kv: -kv[1])) + f", the rest (the lock, reading the manifest back, the "
                f"meter) {rest / reps * 1e3:.2f} ms; the fsyncs within these {syncs / reps * 1e3:.2f} ms")
    finally:
        os.fsync = real_fsync
        for name, real in saved.items():
            if name == "flush":
                runner._Records.flush = real
            else:
                setattr(runner, name, real)
    # The floor of any sweep that returns a table, files or not: the spec's checks, the chunk's evaluation and
    # the results frame, against the one call of the loop (CPU time, interleaved, best of 300).
    import pandas as pd

    from fullcar.sweep.evaluate import task_spec, timed_chunk

    spec = {"model": "full8", "chunk": 50, "speeds": [20.0], "roads": ["C"], "schemes": ["passive"],
            "metrics": ["y8_ddot"], "grid": {"m5": [1500.0]}}
    spectrum = RoadSpectrum.from_class("C")

    def no_files():
        parsed = parse_spec(spec)
        _, cases, points, group = next(runner.chunk_tasks(parsed))
        columns, _ = timed_chunk(task_spec(parsed.data), parsed.parameters(), cases, points, parsed.groups(), group)
        return pd.DataFrame(columns)

    def one_call():
        return covariance_rms(Vehicle("full8").with_parameters(m5=1500.0), spectrum, 20.0, ["y8_ddot"])

    best = {no_files: math.inf, one_call: math.inf}
    for _ in range(300):
        for f in best:
            start = time.process_time()
            f()
            best[f] = min(best[f], time.process_time() - start)
    print(f"  passive, with no files at all (spec checks, evaluation, results frame): {best[no_files] * 1e3:.2f} ms "
          f"CPU against the loop's one call {best[one_call] * 1e3:.2f} ms, loop / that {best[one_call] / best[no_files]:.2f}")


def main(parts=("passive", "mixed", "design", "small")) -> None:
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, {os.cpu_count()} cores, "
          f"python {sys.version.split()[0]}, load average {os.getloadavg()[0]:.1f} (other processes share the cores)")
    if "passive" in parts:
        passive()
    if "mixed" in parts:
        mixed()
    if "design" in parts:
        designs()
    if "small" in parts:
        small()
    if "pieces" in parts:
        pieces()


if __name__ == "__main__":
    main(sys.argv[1:] or ("passive", "mixed", "design", "small"))  # e.g. `bench_sweep.py design` for the LQ part only
