"""Sweeps across real processes: an external Dask scheduler and worker, and interruption and resume.

Only the loopback address is used. The reference in both tests is the same
sweep run uninterrupted on an in-process cluster: the tables must agree
value for value (exact equality), since every case is computed by the same
code whatever the process it runs in (with one BLAS thread in every process,
see conftest.py). The external scheduler and worker are started once for the
module: the first test sweeps on them, the second resumes its interrupted
sweep on them.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")
psutil = pytest.importorskip("psutil")

from distributed import Client, LocalCluster  # noqa: E402

from fullcar.cli import main  # noqa: E402
from fullcar.sweep import read_results, run  # noqa: E402

# 12 cases in chunks of 5: two full chunks and a short last one.
PASSIVE = """
model = "full8"
chunk = 5
speeds = [20.0, 30.0]
roads = ["C"]
schemes = ["passive"]
metrics = ["y8_ddot", "suspension1_travel", "tyre1_deflection"]
[grid]
k2 = {start = 14000.0, stop = 22000.0, num = 3}
c2 = [800.0, 2000.0]
"""

# Designs with preview take ~0.2 s per case: slow enough to interrupt midway. The sweep
# is interrupted at the first chunk that ends after the kill, two or three chunks in.
CASES = 12
SCHEMES = f"""
model = "full8"
chunk = 1
speeds = [20.0]
roads = ["C"]
schemes = ["comfort/preview"]
metrics = ["y8_ddot", "suspension1_travel", "tyre1_deflection"]
[grid]
k9 = {{start = 50000.0, stop = 90000.0, num = {CASES}}}
"""

ENV = os.environ | {"OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}


def _reference(text: str, folder: Path) -> pd.DataFrame:
    spec = folder / "spec.toml"
    spec.write_text(text)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        return run(spec, client, output=folder / "reference", progress=None)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _stop(processes) -> None:
    for process in processes:
        process.send_signal(signal.SIGINT)
    for process in processes:
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@pytest.fixture(scope="module")
def scheduler():
    """The address of a `dask scheduler` subprocess on 127.0.0.1 with one `dask worker` subprocess."""
    dask = str(Path(sys.executable).with_name("dask"))
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    processes = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                  env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        # No nanny: the worker is this one process, which starts and stops faster.
        processes.insert(0, subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-nanny",
                                              "--host", "127.0.0.1", "--no-dashboard"],
                                             env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(1, timeout=30)
        yield address
    finally:
        _stop(processes)  # the worker first


@pytest.mark.slow
def test_external_scheduler_and_worker_give_the_local_table(tmp_path, scheduler):
    """`dask scheduler` and `dask worker` subprocesses on 127.0.0.1; `fullcar sweep --scheduler` = local run."""
    reference = _reference(PASSIVE, tmp_path)
    assert main(["sweep", str(tmp_path / "spec.toml"), "-o", str(tmp_path / "remote"), "--scheduler", scheduler]) == 0
    remote = pd.read_parquet(tmp_path / "remote").sort_values("case").reset_index(drop=True)
    assert len(remote) == 12 and len(list((tmp_path / "remote").glob("chunk-*.parquet"))) == 3
    pd.testing.assert_frame_equal(remote, reference, check_exact=True)


@pytest.mark.slow
def test_sweep_killed_midway_resumes_every_case_once(tmp_path, scheduler):
    """SIGKILL of a worker, then SIGINT of the sweep; --resume (on the external worker) keeps the
    finished files and completes the table."""
    reference = _reference(SCHEMES, tmp_path)
    out = tmp_path / "out"
    sweep = subprocess.Popen([sys.executable, "-m", "fullcar.cli", "sweep", str(tmp_path / "spec.toml"), "-o", str(out),
                              "--workers", "2"], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        chunks = lambda: len(list(out.glob("chunk-*.parquet")))  # noqa: E731
        _wait(lambda: chunks() >= 2, 90, "two finished chunks")
        workers = [p for p in psutil.Process(sweep.pid).children(recursive=True)
                   if any("spawn_main" in part for part in p.cmdline())]
        assert workers, "no worker process found"
        workers[0].send_signal(signal.SIGKILL)
        after_kill = chunks()
        _wait(lambda: chunks() > after_kill, 60, "a chunk finished after the worker was killed")
        sweep.send_signal(signal.SIGINT)
        _, err = sweep.communicate(timeout=60)
    finally:
        if sweep.poll() is None:
            sweep.kill()
            sweep.wait()
    assert sweep.returncode == 128 + signal.SIGINT, err.decode()[-2000:]
    finished = {p.name: p.stat() for p in out.glob("chunk-*.parquet")}
    assert 0 < len(finished) < CASES, "the sweep was not interrupted midway"
    assert main(["sweep", str(tmp_path / "spec.toml"), "-o", str(out), "--resume", "--scheduler", scheduler]) == 0
    for name, st in finished.items():
        now = (out / name).stat()
        assert (now.st_ino, now.st_mtime_ns) == (st.st_ino, st.st_mtime_ns), f"{name} was computed twice"
    table = read_results(out)
    assert table["case"].tolist() == list(range(CASES))
    pd.testing.assert_frame_equal(table, reference, check_exact=True)
