"""Multi-file outputs are one set, and the leftovers of killed runs are cleaned by the next run.

``simulate -o DIR`` once wrote ride.csv, ride.png and summary.json one by one:
a disk that filled after the CSV left a new ride.csv beside the old PNG and
JSON. Now ``simulate`` and ``compare`` stage their files and move them in
together (:func:`fullcar.files.atomic_directory`); each test injects a failure
after the first file is staged and checks that DIR holds exactly the old set,
byte for byte, and no staging folder. Killed ``paper`` runs (SIGKILL, which no
handler sees) left ``.fullcar-new-*`` folders that no run removed; the next run
into the folder removes those whose process is gone.
"""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys

import pytest
from matplotlib.figure import Figure

from fullcar import files
from fullcar.cli import main
from fullcar.design.compare import write_comparison
from fullcar.design.evaluate import evaluate
from fullcar.vehicle import Vehicle

OLD = {"ride.csv": b"old csv\n", "ride.png": b"old png", "summary.json": b'{"old": true}\n',
       "notes.txt": b"not ours\n"}


def planted(folder, contents):
    folder.mkdir(exist_ok=True)
    for name, data in contents.items():
        (folder / name).write_bytes(data)


def disk_full(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device")


def test_simulate_keeps_the_old_set_when_the_disk_fills_after_the_csv(tmp_path, monkeypatch, capsys):
    out = tmp_path / "ride"
    planted(out, OLD)
    monkeypatch.setattr(Figure, "savefig", disk_full)  # ride.csv is staged by then
    code = main(["simulate", "quarter2", "--duration", "2", "--fs", "200", "--skip", "0.5", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "No space left on device" in err and "Traceback" not in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == OLD


def test_simulate_replaces_the_whole_set_and_leaves_other_files(tmp_path, capsys):
    out = tmp_path / "ride"
    planted(out, OLD)
    assert main(["simulate", "quarter2", "--duration", "2", "--fs", "200", "--skip", "0.5", "-o", str(out)]) == 0
    names = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(names) == sorted(OLD)
    assert names["notes.txt"] == OLD["notes.txt"]
    assert all(names[n] != OLD[n] for n in ("ride.csv", "ride.png", "summary.json"))


def test_compare_keeps_the_old_set_when_a_figure_fails(tmp_path, monkeypatch):
    out = tmp_path / "compare"
    old = {"comparison.csv": b"old", "comparison.json": b"{}", "seat_psd.png": b"old", "step.png": b"old"}
    planted(out, old)
    table = evaluate({"passive": Vehicle("quarter2")})
    monkeypatch.setattr(Figure, "savefig", disk_full)  # the CSV and JSON are staged by then
    with pytest.raises(OSError, match="No space left"):
        write_comparison(table, out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == old


@pytest.mark.slow
def test_a_killed_paper_run_leaves_a_staging_folder_that_the_next_run_removes(tmp_path, monkeypatch):
    """A process SIGKILLed while staging (no handler runs) leaves its folder; the next paper run removes it,
    and leaves alone the staging folder of a live process and the kept set of a blocked run."""
    from fullcar.paper import output

    out = tmp_path / "paper"
    planted(out, {"summary.json": b"old"})
    killed = subprocess.run([sys.executable, "-c", (
        "import os, signal, sys\n"
        "from pathlib import Path\n"
        "from fullcar.files import atomic_directory\n"
        "with atomic_directory(sys.argv[1]) as staging:\n"
        "    (staging / 'fig2.png').write_bytes(b'x' * 100_000)\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"), str(out)], capture_output=True, timeout=120)
    assert killed.returncode == -signal.SIGKILL
    leftovers = [p for p in out.iterdir() if p.name.startswith(".fullcar-new-")]
    assert len(leftovers) == 1 and (leftovers[0] / "fig2.png").exists()
    alive = out / (files._staging_prefix() + "live0000")  # this process: running
    alive.mkdir()
    kept = out / "fullcar-new-20261217-080000"  # a blocked set kept for the user (named in its error)
    kept.mkdir()

    def paper_files(results, staging, pending=None):
        (staging / "summary.json").write_text('{"new": true}\n')
        return [staging / "summary.json"]

    monkeypatch.setattr(output, "_write_files", paper_files)
    output.write(None, out)
    assert sorted(p.name for p in out.iterdir()) == sorted(["summary.json", alive.name, kept.name])
    assert (out / "summary.json").read_text() == '{"new": true}\n'


def test_a_staging_folder_of_another_host_or_a_link_is_left_alone(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    other = out / ".fullcar-new-1@elsewhere.example-abcdefgh"
    other.mkdir()
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "keep.txt").write_text("keep")
    link = out / (files._staging_prefix().replace(f"-{os.getpid()}@", "-999999999@") + "linked00")
    link.symlink_to(victim, target_is_directory=True)
    assert files.remove_stale_staging(out) == []
    assert other.exists() and (victim / "keep.txt").read_text() == "keep"
