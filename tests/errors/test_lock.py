"""One writer per output folder (fullcar.files.exclusive_lock): held, refused, released, stale locks cleared.

The lock is a file made with O_CREAT | O_EXCL; the references are the
operating system's own answers: the file exists exactly while the lock is
held, a second taker gets FileExistsError inside (one FileError outside
naming the holder), and a process that has exited (its pid reaped) no longer
runs, so its lock is stale.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
import time

import pytest

from fullcar.cli import main
from fullcar.errors import FileError
from fullcar.files import LOCK_NAME, exclusive_lock


def _dead_pid() -> int:
    """The pid of a process that has exited and been reaped."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def _plant(folder, **holder) -> None:
    folder.mkdir(exist_ok=True)
    (folder / LOCK_NAME).write_text(json.dumps(holder))


def test_second_taker_is_refused_with_the_holders_pid_and_start_time(tmp_path):
    """Inside the block the lock file exists and names this process; a second taker gets one FileError."""
    with exclusive_lock(tmp_path / "out") as lock:
        holder = json.loads(lock.read_text())
        assert holder["pid"] == os.getpid() and holder["host"] == socket.gethostname()
        with pytest.raises(FileError, match=rf"in use by another fullcar run: process {os.getpid()} on "
                                            rf".*started {holder['started'][:10]}.*remove .*{LOCK_NAME}"):
            with exclusive_lock(tmp_path / "out"):
                pass
        assert lock.exists()
    assert not lock.exists() and not (tmp_path / "out").exists()  # a folder it made and left empty goes too


def test_lock_is_released_when_the_block_fails_or_is_interrupted(tmp_path):
    (tmp_path / "out").mkdir()
    for exc in (RuntimeError("the run failed"), KeyboardInterrupt()):
        with pytest.raises(type(exc)):
            with exclusive_lock(tmp_path / "out"):
                (tmp_path / "out" / "result.txt").write_text("partial")
                raise exc
        assert not (tmp_path / "out" / LOCK_NAME).exists()
    assert (tmp_path / "out").is_dir()  # a folder with files stays


def test_stale_lock_of_a_dead_process_is_cleared_with_a_message(tmp_path):
    pid = _dead_pid()
    _plant(tmp_path / "out", pid=pid, host=socket.gethostname(), started="2026-01-01T00:00:00", command="fullcar x")
    notes = []
    with exclusive_lock(tmp_path / "out", notify=notes.append) as lock:
        assert json.loads(lock.read_text())["pid"] == os.getpid()
    assert len(notes) == 1 and f"removed the stale lock of process {pid}" in notes[0] and "no longer runs" in notes[0]


def test_lock_of_a_live_process_or_another_host_is_never_cleared(tmp_path):
    """A running holder (this test's parent), or one on a host whose processes cannot be seen, keeps its lock."""
    for holder in ({"pid": os.getppid(), "host": socket.gethostname()}, {"pid": _dead_pid(), "host": "elsewhere"}):
        _plant(tmp_path / "out", **holder, started="2026-01-01T00:00:00")
        with pytest.raises(FileError, match=f"process {holder['pid']} on {holder['host']}"):
            with exclusive_lock(tmp_path / "out"):
                pass
        assert json.loads((tmp_path / "out" / LOCK_NAME).read_text())["pid"] == holder["pid"]


def test_empty_lock_is_held_while_fresh_and_stale_when_old(tmp_path):
    """A holder writes its lock at once: an empty one is a lock being written, unless it is old (a crash's)."""
    folder = tmp_path / "out"
    _plant(folder)
    (folder / LOCK_NAME).write_text("")
    with pytest.raises(FileError, match="an unknown process"):
        with exclusive_lock(folder):
            pass
    old = time.time() - 60
    os.utime(folder / LOCK_NAME, (old, old))
    with exclusive_lock(folder):
        pass


def test_a_link_at_the_lock_name_is_refused_and_its_target_untouched(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / LOCK_NAME).symlink_to(victim)
    with pytest.raises(FileError, match="not a regular file"):
        with exclusive_lock(tmp_path / "out"):
            pass
    assert victim.read_text() == "keep"


def test_threads_released_together_get_exactly_one_lock(tmp_path):
    """Eight threads released by a barrier: one holds the lock, seven get the FileError."""
    barrier, outcomes = threading.Barrier(8), []
    release = threading.Event()

    def take():
        barrier.wait()
        try:
            with exclusive_lock(tmp_path / "out"):
                outcomes.append("held")
                release.wait(5)
        except FileError as exc:
            outcomes.append(str(exc))

    threads = [threading.Thread(target=take) for _ in range(8)]
    for t in threads:
        t.start()
    time.sleep(0.5)
    release.set()
    for t in threads:
        t.join()
    assert outcomes.count("held") == 1
    assert sum("in use by another fullcar run" in o for o in outcomes) == 7


def test_generate_out_is_locked(tmp_path, capsys):
    """`fullcar generate --out DIR` refuses a folder another run is writing, before rendering anything."""
    _plant(tmp_path / "gen", pid=os.getppid(), host=socket.gethostname(), started="2026-01-01T00:00:00")
    assert main(["generate", "quarter2", "--out", str(tmp_path / "gen")]) == 2
    err = capsys.readouterr().err
    assert "in use by another fullcar run" in err and "Traceback" not in err
    assert sorted(p.name for p in (tmp_path / "gen").iterdir()) == [LOCK_NAME]
