"""Outputs are never half-written and inputs are read safely (fullcar.files), even when a command is interrupted.

fullcar.files: atomic single files and file sets, output-path checks, safe input reading, strict JSON.

Interrupting `fullcar road -o FILE` and `fullcar paper -o DIR` midway leaves the old files, whole.

Each test starts the command in a subprocess over a target holding a complete
"old" output, waits until the command is writing (its temporary file or
staging folder has appeared), sends SIGINT or SIGTERM, and then checks the
target: it holds the complete old files (or, had the command finished first,
the complete new ones), never a mixture, and no temporary file is left.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fullcar import files
from fullcar.errors import FileError, InputError, NumericalError


def test_atomic_file_replaces_the_target_only_when_the_block_succeeds(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with files.atomic_file(target) as handle:
            handle.write("new, half")
            raise RuntimeError("failed midway")
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["out.csv"]
    with files.atomic_file(target) as handle:
        handle.write("new")
    assert target.read_text() == "new" and os.listdir(tmp_path) == ["out.csv"]


def test_atomic_file_keeps_the_mode_of_the_file_it_replaces_and_a_symlink(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    real.chmod(0o640)
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    files.write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    assert stat.S_IMODE(real.stat().st_mode) == 0o640


def test_new_files_get_the_umask_mode_not_the_private_temp_mode(tmp_path):
    umask = os.umask(0o022)
    try:
        path = tmp_path / "a.bin"
        with files.atomic_file(path, "wb", suffixes=(".bin",)) as handle:
            handle.write(b"\x00\x01")
    finally:
        os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def _refuse(error):
    def refuse(*args, **kwargs):
        raise error
    return refuse


@pytest.mark.parametrize("call, error, message", [
    ("tempfile.mkstemp", PermissionError(13, "Permission denied"), "cannot write in the folder {}: Permission denied"),
    ("os.fsync", OSError(28, "No space left on device"), "cannot write it in the folder {}: No space left on device"),
], ids=["temporary-file-refused", "disk-full-at-fsync"])
def test_a_failed_write_names_the_folder_and_the_reason_and_changes_nothing(tmp_path, monkeypatch, call, error,
                                                                           message):
    """A folder that refuses the temporary file (atomic_file's writability probe: read-only file system,
    quota, ACL) or a disk that fills at fsync, simulated since root writes through permission bits: one
    FileError naming the folder and the reason; the old content stays and no temporary file is left."""
    target = tmp_path / "table.csv"
    target.write_text("old\n")
    module, name = call.split(".")
    monkeypatch.setattr(getattr(files, module), name, _refuse(error))
    with pytest.raises(FileError, match=message.format(tmp_path)):
        with files.atomic_file(target) as handle:
            handle.write("new\n")
    monkeypatch.undo()
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]


def test_keyboard_interrupt_in_the_block_removes_the_temporary_file(tmp_path):
    target = tmp_path / "road.csv"
    with pytest.raises(KeyboardInterrupt):
        with files.atomic_file(target) as handle:
            handle.write("x")
            raise KeyboardInterrupt
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("path, kind, fragment", [
    ("", InputError, "the path is empty"),
    ("a\0b", InputError, "NUL"),
    ("/dev/null", FileError, "not a regular file"),
])
def test_output_file_checks(path, kind, fragment):
    with pytest.raises(kind, match=fragment):
        files.check_output_file(path)


def test_output_file_suffix_check_names_the_allowed_types(tmp_path):
    with pytest.raises(InputError, match=r"--plot .*'.txt' is not supported; use one of .png, .pdf"):
        files.check_output_file(tmp_path / "a.txt", flag="--plot", suffixes=(".png", ".pdf"))


def test_output_dir_checks(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(FileError, match="is a file, not a folder"):
        files.check_output_dir(tmp_path / "file")
    with pytest.raises(FileError, match="is a file, so the folder cannot be created"):
        files.check_output_dir(tmp_path / "file" / "sub" / "dir")
    assert files.check_output_dir(tmp_path / "new" / "deep") == tmp_path / "new" / "deep"
    assert not (tmp_path / "new").exists()  # checking creates nothing


def test_atomic_directory_swaps_in_the_set_and_leaves_other_files_alone(tmp_path):
    out = tmp_path / "paper"
    out.mkdir()
    (out / "a.csv").write_text("old a")
    (out / "b.json").write_text("old b")
    (out / "notes.txt").write_text("mine")
    with files.atomic_directory(out) as staging:
        (staging / "a.csv").write_text("new a")
        (staging / "b.json").write_text("new b")
        (staging / "figures").mkdir()
        (staging / "figures" / "f.png").write_bytes(b"png")
    assert (out / "a.csv").read_text() == "new a" and (out / "b.json").read_text() == "new b"
    assert (out / "notes.txt").read_text() == "mine" and (out / "figures" / "f.png").read_bytes() == b"png"
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "b.json", "figures", "notes.txt"]


def test_atomic_directory_failure_leaves_the_old_set_and_no_new_folder(tmp_path):
    out = tmp_path / "paper"
    with pytest.raises(ValueError):
        with files.atomic_directory(out) as staging:
            (staging / "a.csv").write_text("new")
            raise ValueError("the run failed")
    assert not out.exists()
    out.mkdir()
    (out / "a.csv").write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with files.atomic_directory(out) as staging:
            (staging / "a.csv").write_text("new")
            raise KeyboardInterrupt
    assert [p.name for p in out.iterdir()] == ["a.csv"] and (out / "a.csv").read_text() == "old"


def test_an_interrupt_during_the_swap_waits_until_the_whole_set_is_in(tmp_path, monkeypatch):
    """SIGINT sent while the first file is being moved in takes effect only after the last one
    (and the process has BLAS threads the kernel may deliver it to)."""
    out = tmp_path / "paper"
    out.mkdir()
    names = [f"{i}.csv" for i in range(5)]
    for name in names:
        (out / name).write_text("old")
    real_replace = os.replace
    sent = []

    def replace_and_interrupt(src, dst):
        if not sent:
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)
        real_replace(src, dst)

    monkeypatch.setattr(files.os, "replace", replace_and_interrupt)
    with pytest.raises(KeyboardInterrupt):
        with files.atomic_directory(out) as staging:
            for name in names:
                (staging / name).write_text("new")
    assert sent and sorted(p.name for p in out.iterdir()) == names
    assert {(out / n).read_text() for n in names} == {"new"}


def test_read_text_refuses_what_is_not_a_small_utf8_regular_file(tmp_path):
    (tmp_path / "latin1.toml").write_bytes("m1 = 40 # café".encode("latin-1"))
    with pytest.raises(FileError, match=r"not UTF-8 text \(byte 0xe9 at offset 13\)"):
        files.read_text(tmp_path / "latin1.toml")
    with pytest.raises(FileError, match="no such parameter file"):
        files.read_text(tmp_path / "missing.toml", what="parameter file")
    with pytest.raises(FileError, match="is a folder"):
        files.read_text(tmp_path)
    (tmp_path / "big").write_text("x" * 101)
    with pytest.raises(FileError, match="at most 100 bytes"):
        files.read_text(tmp_path / "big", limit=100)
    (tmp_path / "bom.toml").write_bytes("\ufeffm1 = 40\n".encode("utf-8"))
    assert files.read_text(tmp_path / "bom.toml") == "m1 = 40\n"


def test_json_text_refuses_non_finite_numbers_naming_where():
    with pytest.raises(NumericalError, match=r"A\[1\]\[0\] = nan is not finite"):
        files.json_text({"model": "x", "A": [[1.0, 2.0], [float("nan"), 0.0]]})
    assert json.loads(files.json_text({"a": [1.0, 2]})) == {"a": [1.0, 2]}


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


@pytest.mark.slow
def test_generate_out_writes_nothing_outside_out_through_planted_links(tmp_path, capsys):
    """Links planted at every temporary name `generate --out` used to write through (``.NAME.py.tmp``,
    ``..fullcar-generated.tmp``) and at the targets themselves leave their victims as they were."""
    from fullcar.cli import main
    from fullcar.derive.spec import model_path

    spec = tmp_path / "mycar.toml"
    spec.write_text(model_path("quarter2").read_text().replace('name = "quarter2"', 'name = "mycar"'))
    out = tmp_path / "out"
    out.mkdir()
    victims = {}
    for name in (".mycar.py.tmp", "..fullcar-generated.tmp"):
        victims[name] = tmp_path / f"victim{len(victims)}"
        victims[name].write_text("precious\n")
        (out / name).symlink_to(victims[name])
    assert main(["generate", str(spec), "--out", str(out)]) == 0
    assert all(victim.read_text() == "precious\n" for victim in victims.values())
    assert (out / "mycar.py").is_file() and not (out / "mycar.py").is_symlink()
    # A link planted at a target, even under a name fullcar wrote before, is someone else's: refused.
    (out / "mycar.py").unlink()
    target = tmp_path / "victim-target"
    target.write_text("precious\n")
    (out / "mycar.py").symlink_to(target)
    capsys.readouterr()
    assert main(["generate", str(spec), "--out", str(out)]) == 2
    assert "not written by fullcar" in capsys.readouterr().err
    assert target.read_text() == "precious\n"
