"""How a sweep runs and reports: in this process when small, a weighted ETA, workers without python-control,
a clean interrupt, and a report per operating condition.

References: the same sweep on an in-process Dask cluster (tables equal value
for value), the ETA's closed form from the measured costs, a brute-force
dominance check within each condition, and the SVG text of each figure.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from distributed import Client, LocalCluster  # noqa: E402

from fullcar.files import LOCK_NAME  # noqa: E402
from fullcar.sweep import parse_spec, run  # noqa: E402
from fullcar.sweep.run import CASE_SECONDS  # noqa: E402
from fullcar.sweep.report import condition_title, sweep_report  # noqa: E402
from fullcar.sweep.run import IN_PROCESS_SECONDS, _Progress, chunk_tasks, estimate_seconds  # noqa: E402

QUARTER = {"model": "quarter2", "chunk": 3, "speeds": [10.0, 20.0], "roads": ["B", "C"],
           "metrics": ["z_s_ddot", "suspension_travel", "tyre_deflection"],
           "grid": {"c_s": {"start": 800.0, "stop": 2400.0, "num": 5}, "k_s": [12000.0, 18000.0]}}


def test_a_small_sweep_runs_in_this_process_and_equals_the_cluster_run(tmp_path, monkeypatch):
    """No cluster is started below IN_PROCESS_SECONDS of estimated work; the rows equal a Dask run's exactly."""
    module = sys.modules["fullcar.sweep.run"]

    spec = parse_spec(QUARTER)
    assert estimate_seconds(spec) < IN_PROCESS_SECONDS

    def no_cluster(workers):
        raise AssertionError("a cluster was started for a small sweep")

    monkeypatch.setattr(module, "_local_client", no_cluster)
    here = run(spec, output=tmp_path / "here", progress=None)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        there = run(spec, client, output=tmp_path / "there", progress=None)
    pd.testing.assert_frame_equal(here, there, check_exact=True)
    big = parse_spec(QUARTER | {"schemes": ["comfort/independent"], "model": "full8", "metrics": ["y8_ddot"],
                                "grid": {"k9": {"start": 5e4, "stop": 9e4, "num": 2000}}, "chunk": 50})
    assert estimate_seconds(big) == pytest.approx(2000 * 4 * CASE_SECONDS["design"])
    assert estimate_seconds(big) > IN_PROCESS_SECONDS  # this one would start the cluster


def test_free_cores_are_the_cpus_idle_share_over_the_sample_not_the_lagging_load_average(monkeypatch):
    """Two CPUs: 150 of 200 ticks idle over the sample is 1.5 cores free, whatever the 1-minute load average
    says (here 1.9: a job that has just ended); never more than the cores this process may use; without
    /proc/stat, the CPU count less the load average."""
    module = sys.modules["fullcar.sweep.run"]
    samples = iter([(1000.0, 4000.0), (1150.0, 4200.0)])
    monkeypatch.setattr(module, "_cpu_times", lambda: next(samples))
    monkeypatch.setattr(module, "IDLE_SAMPLE_SECONDS", 0.0)
    monkeypatch.setattr(module.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(module.os, "getloadavg", lambda: (1.9, 1.0, 0.5))
    monkeypatch.setattr(module.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    assert module._free_cores() == pytest.approx(1.5)
    samples = iter([(1000.0, 4000.0), (1200.0, 4200.0)])  # all idle, but this process may use one core only
    monkeypatch.setattr(module.os, "sched_getaffinity", lambda pid: {0}, raising=False)
    assert module._free_cores() == pytest.approx(1.0)
    monkeypatch.setattr(module, "_cpu_times", lambda: None)
    monkeypatch.setattr(module.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    assert module._free_cores() == pytest.approx(0.1)


@pytest.mark.parametrize("text", ["", "intr 1 2 3\n", "cpu 1 2\n", "cpu a b c d e f g h\n"])
def test_a_proc_stat_it_cannot_read_gives_no_cpu_times(tmp_path, monkeypatch, text):
    """An empty, foreign, short or non-numeric first line of /proc/stat: no CPU times (the load-average
    rule is used), never an exception."""
    import builtins

    module = sys.modules["fullcar.sweep.run"]
    fake = tmp_path / "stat"
    fake.write_text(text)
    real_open = builtins.open
    monkeypatch.setattr(builtins, "open",
                        lambda path, *a, **k: real_open(fake if path == "/proc/stat" else path, *a, **k))
    assert module._cpu_times() is None


def test_the_cpu_times_of_this_machine_are_read_and_grow():
    """/proc/stat where there is one: idle ≤ total, both non-decreasing; 0 ≤ free cores ≤ usable cores."""
    module = sys.modules["fullcar.sweep.run"]
    first = module._cpu_times()
    if first is None:
        pytest.skip("no /proc/stat on this platform")
    second = module._cpu_times()
    assert 0 <= first[0] <= first[1] and second[0] >= first[0] and second[1] >= first[1]
    assert 0.0 <= module._free_cores() <= (os.cpu_count() or 1)


def test_the_returned_table_is_the_folders_table_fresh_and_resumed(tmp_path):
    """run returns the rows it computed without reading the folder back; the reference is the folder read
    by read_results, exactly, for a fresh run and for a resumed one (resumed chunks read, the others kept)."""
    from fullcar.sweep import read_results
    from fullcar.sweep.store import chunk_path

    spec = parse_spec(QUARTER)
    fresh = run(spec, output=tmp_path / "out", progress=None, in_process=True)
    pd.testing.assert_frame_equal(fresh, read_results(tmp_path / "out"), check_exact=True)
    assert fresh["case"].tolist() == list(range(spec.n_cases))
    chunk_path(tmp_path / "out", 2).unlink()
    resumed = run(spec, output=tmp_path / "out", resume=True, progress=None, in_process=True)
    pd.testing.assert_frame_equal(resumed, fresh, check_exact=True)


def test_local_workers_are_spawned_with_the_stated_malloc_thresholds(monkeypatch):
    """The nannies read their environment when the cluster is made: it must then hold MALLOC_ENVIRON in
    place of Dask's 65536-byte trim threshold (which turns off glibc's adaptive mmap threshold), and keep
    Dask's one BLAS thread; Dask's own setting is restored afterwards. Reference: Dask's configuration,
    read where the nanny reads it, by a stand-in for LocalCluster."""
    import dask
    import distributed

    from fullcar.sweep.run import MALLOC_ENVIRON

    module = sys.modules["fullcar.sweep.run"]
    seen = {}

    class Cluster:
        def __init__(self, **options):
            seen.update(dask.config.get("distributed.nanny.pre-spawn-environ"))
            self.options = options

    monkeypatch.setattr(distributed, "LocalCluster", Cluster)
    monkeypatch.setattr(distributed, "Client", lambda cluster: ("client", cluster))
    before = dict(dask.config.get("distributed.nanny.pre-spawn-environ"))
    (_, cluster), _ = module._local_client(2)
    assert {k: seen[k] for k in MALLOC_ENVIRON} == MALLOC_ENVIRON
    assert str(seen["OPENBLAS_NUM_THREADS"]) == "1"
    assert cluster.options["n_workers"] == 2 and cluster.options["threads_per_worker"] == 1
    assert dict(dask.config.get("distributed.nanny.pre-spawn-environ")) == before


def test_eta_weights_each_scheme_by_its_measured_cost_per_case():
    """Passive cases measured at 1 ms, designs at 100 ms: the ETA is the remaining cases of each times its
    cost, over the parallelism seen (2 task-seconds per second here). A scheme not yet measured takes its
    a priori cost scaled as the measured schemes ran against theirs."""
    spec = parse_spec({"model": "full8", "chunk": 10, "speeds": [20.0], "roads": ["C"], "metrics": ["y8_ddot"],
                       "schemes": ["passive", "comfort/independent", "li-chen"],
                       "grid": {"k9": {"start": 5e4, "stop": 9e4, "num": 40}}})
    tasks = list(chunk_tasks(spec))
    meter = _Progress(spec, tasks, 0, None)
    assert meter.left == {"passive": 40, "comfort/independent": 40, "li-chen": 40}
    prior = CASE_SECONDS
    meter.add({"passive": (0.010, 10)})  # the cheap cases come first: an unweighted ETA says 0.06 s left
    after_passive = 30 * 1e-3 + 80 * prior["design"] * (1e-3 / prior["passive"])
    assert meter.eta(elapsed=0.005) == pytest.approx(after_passive / 2, rel=1e-12)
    assert meter.eta(elapsed=0.005) > 20 * 110 / (10 / 0.005)
    meter.add({"comfort/independent": (1.0, 10)})
    scale = np.mean([1e-3 / prior["passive"], 0.1 / prior["design"]])
    remaining = 30 * 1e-3 + 30 * 0.1 + 40 * prior["design"] * scale
    assert meter.eta(elapsed=1.01 / 2) == pytest.approx(remaining / 2, rel=1e-12)


@pytest.mark.slow
def test_workers_evaluate_every_kind_of_case_without_importing_python_control(tmp_path):
    """A fresh interpreter runs the worker's task (timed_chunk) for a passive car, an LQ design with and
    without preview, and every metric kind: python-control (1.3 s to import) and SymPy are never loaded."""
    code = """
import sys
from fullcar.sweep import parse_spec
from fullcar.sweep.evaluate import task_spec, timed_chunk
from fullcar.sweep.run import chunk_tasks
for scheme in ("passive", "comfort/independent", "comfort/preview"):
    spec = parse_spec({"model": "full8", "schemes": [scheme], "grid": {"k9": [60000.0]},
                       "metrics": ["y8_ddot", {"weighted": "y8_ddot"}, {"peak": "suspension1_travel", "sigma": 3.0},
                                   {"margin": "sigma_min"}, {"margin": "phase"}]})
    for modname in [m for m in sys.modules if m.startswith(("control", "sympy"))]:
        del sys.modules[modname]  # what validating the spec in the driver may load is not the worker's
    i, cases, points, group = next(chunk_tasks(spec))
    columns, _ = timed_chunk(task_spec(spec.data), spec.parameters(), cases, points, spec.groups(), group)
    assert columns["error"] == [""] * len(cases), columns["error"]
print(sorted({m.split(".")[0] for m in sys.modules if m.startswith(("control", "sympy"))}))
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == "[]", result.stdout


@pytest.mark.slow
def test_sigterm_midway_releases_the_lock_and_resume_completes(tmp_path):
    """`fullcar sweep` on a local cluster, SIGTERM after its first chunk: exit 143, no lock left, the
    recorded chunks kept; --resume completes the table, equal to an uninterrupted run, and its cluster stops
    without a nanny's kill warning."""
    spec = tmp_path / "spec.toml"
    spec.write_text('model = "full8"\nchunk = 1\nschemes = ["comfort/preview"]\nmetrics = ["y8_ddot"]\n'
                    '[grid]\nk9 = {start = 50000.0, stop = 90000.0, num = 10}\n')
    out = tmp_path / "out"
    sweep = subprocess.Popen([sys.executable, "-m", "fullcar.cli", "sweep", str(spec), "-o", str(out),
                              "--workers", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        end = time.monotonic() + 120
        while not list(out.glob("chunk-*.parquet")) and time.monotonic() < end and sweep.poll() is None:
            time.sleep(0.05)
        sweep.send_signal(signal.SIGTERM)
        _, err = sweep.communicate(timeout=120)
    finally:
        if sweep.poll() is None:
            sweep.kill()
            sweep.wait()
    err = err.decode()
    assert sweep.returncode in (0, 128 + signal.SIGTERM), err[-2000:]
    assert not (out / LOCK_NAME).exists()
    recorded = json.loads((out / "_sweep.json").read_text())["chunks"]
    assert recorded, "the finished chunks were not recorded"
    stats = {i: (out / f"chunk-{int(i):06d}.parquet").stat().st_mtime_ns for i in recorded}
    # Resumed on a cluster too: a run that ends stops its workers without the nannies' kill warning.
    resumed = subprocess.run([sys.executable, "-m", "fullcar.cli", "sweep", str(spec), "-o", str(out), "--resume",
                              "--workers", "1"], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    for i, mtime in stats.items():
        assert (out / f"chunk-{int(i):06d}.parquet").stat().st_mtime_ns == mtime, f"chunk {i} computed twice"
    table = pd.read_parquet(out).sort_values("case").reset_index(drop=True)
    whole = run(spec, output=tmp_path / "whole", progress=None)
    pd.testing.assert_frame_equal(table, whole, check_exact=True)
    assert "still alive" not in resumed.stderr


def test_report_is_grouped_by_operating_condition(tmp_path):
    """Two roads x two speeds: one summary row, one front and one titled panel per condition. A pooled front
    would hold class B at 10 m/s only (every metric is smallest there); each condition's front is checked
    against brute-force dominance within that condition."""
    run(QUARTER, output=tmp_path / "r", progress=None)
    files = sweep_report(tmp_path / "r", tmp_path / "rep")
    summary = pd.read_csv(tmp_path / "rep" / "summary.csv")
    assert sorted(zip(summary["road"], summary["speed [m/s]"])) == [("B", 10.0), ("B", 20.0), ("C", 10.0),
                                                                     ("C", 20.0)]
    assert (summary["cases"] == 10).all() and (summary["missing"] == 0).all()
    front = pd.read_csv(tmp_path / "rep" / "pareto.csv")
    table = pd.read_parquet(tmp_path / "r")
    metrics = ["z_s_ddot rms [m/s^2]", "suspension_travel rms [m]", "tyre_deflection rms [m]"]
    for (road, speed), part in table.groupby(["road", "speed [m/s]"]):
        values = part[metrics].to_numpy()
        expected = {c for c, v in zip(part["case"], values)
                    if not any(np.all(w <= v) and np.any(w < v) for w in values)}
        assert set(front[(front["road"] == road) & (front["speed [m/s]"] == speed)]["case"]) == expected
    for name in ("tradeoff", "pareto", "sensitivity"):
        svg = (tmp_path / "rep" / f"{name}.svg").read_text()
        sizes = [float(s) for s in re.findall(r"font-size: ([0-9.]+)px", svg)]
        assert sizes and min(sizes) >= 8.0, (name, min(sizes))
        for road in "BC":
            for speed in (10.0, 20.0):
                assert condition_title(road, speed) in svg, (name, road, speed)
        assert (tmp_path / "rep" / f"{name}.png").is_file()
    sensitivity = pd.read_csv(tmp_path / "rep" / "sensitivity.csv")
    assert len(sensitivity.groupby(["scheme", "road", "speed [m/s]"])) == 4
    assert len(files) == 9
