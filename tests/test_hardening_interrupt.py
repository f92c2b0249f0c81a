"""Interrupting `fullcar road -o FILE` and `fullcar paper -o DIR` midway leaves the old files, whole.

Each test starts the command in a subprocess over a target holding a complete
"old" output, waits until the command is writing (its temporary file or
staging folder has appeared), sends SIGINT or SIGTERM, and then checks the
target: it holds the complete old files (or, had the command finished first,
the complete new ones), never a mixture, and no temporary file is left.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

TIMEOUT = 120  # s; a hang fails the test rather than the suite


def start(*argv: str) -> subprocess.Popen:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, "-m", "fullcar.cli", *argv], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=env)


def wait_for(condition, process: subprocess.Popen) -> bool:
    """Poll until ``condition()`` holds (True) or the process ends (False)."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        if condition():
            return True
        if process.poll() is not None:
            return False
        time.sleep(0.01)
    process.kill()
    pytest.fail("the command neither started writing nor ended")


@pytest.mark.slow
@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_road_leaves_the_old_csv_whole(tmp_path, signum, status):
    target = tmp_path / "road.csv"
    target.write_text("old,complete\n")
    # 400,001 rows: the writing takes seconds, and the signal lands after the first megabyte.
    process = start("road", "--speed", "20", "--length", "20000", "--seed", "1", "-o", str(target))

    def writing():
        temps = [p for p in tmp_path.iterdir() if p.name.startswith(".road.csv.") and p.suffix == ".tmp"]
        return bool(temps) and temps[0].stat().st_size > 1_000_000

    interrupted = wait_for(writing, process)
    if interrupted:
        process.send_signal(signum)
    _, err = process.communicate(timeout=TIMEOUT)
    assert "Traceback" not in err, err
    assert interrupted, f"the command ended before it was interrupted: {err}"
    assert process.returncode == status, err
    assert "interrupted" in err
    assert target.read_text() == "old,complete\n"
    assert [p.name for p in tmp_path.iterdir()] == ["road.csv"]


@pytest.mark.slow
def test_interrupted_paper_leaves_the_old_set_whole(tmp_path):
    out = tmp_path / "paper"
    out.mkdir()
    old = {"summary.json": '{"old": true}', "schemes.csv": "old", "psd.csv": "old", "fig2.png": "old",
           "fig4.png": "old", "fig5.png": "old"}
    for name, text in old.items():
        (out / name).write_text(text)
    process = start("paper", "-o", str(out))

    def writing():
        return any(p.name.startswith(".fullcar-new-") for p in out.iterdir())

    interrupted = wait_for(writing, process)
    if interrupted:
        time.sleep(0.2)  # well into the figures
        process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=TIMEOUT)
    assert "Traceback" not in err, err
    names = sorted(p.name for p in out.iterdir())
    if process.returncode == 0:  # it finished before the signal: the complete new set
        assert all((out / n).read_bytes() != old.get(n, "").encode() for n in names), names
        pytest.skip("paper finished before the signal arrived; the new set is complete")
    assert process.returncode == 143, err
    assert names == sorted(old)
    assert {n: (out / n).read_text() for n in names} == old
