"""One sweep folder, one writer, and a table that is never silently wrong: locks, checksums, leftovers, counts.

The sweeps here are small, so they run in this process (no cluster). The
references: an uninterrupted run of the same spec (tables compared value for
value), the chunk files' bytes (sha256, sizes) and the case counts the spec
implies.
"""

from __future__ import annotations

import json
import os
import pickle
import socket
import threading

import pandas as pd
import pyarrow.parquet as pq
import pytest

pytest.importorskip("pyarrow")

from fullcar.cli import main  # noqa: E402
from fullcar.errors import FileError, InputError  # noqa: E402
from fullcar.files import LOCK_NAME  # noqa: E402
from fullcar.sweep import parse_spec, read_results, run  # noqa: E402
from fullcar.sweep.store import MANIFEST, audit, chunk_path  # noqa: E402

# 12 chunks of 2 cases of the quarter car: a few tens of milliseconds each, in this process.
SPEC = {"model": "quarter2", "chunk": 2, "speeds": [10.0, 20.0], "roads": ["C"], "metrics": ["suspension_travel"],
        "grid": {"c_s": {"start": 800.0, "stop": 2000.0, "num": 12}}}


def _quiet(spec=SPEC, **kw):
    return run(spec, progress=None, **kw)


class _Lines(list):
    def write(self, text):
        self.append(text)

    def flush(self):
        pass


def test_two_sweeps_released_together_one_runs_the_other_is_refused(tmp_path):
    """Two runs on one folder released by a barrier: exactly one runs, the other gets the lock's FileError
    (no manifest of one with the chunks of the other), and the survivor's table is complete."""
    barrier, outcomes = threading.Barrier(2), {}

    def sweep(name):
        barrier.wait()
        try:
            outcomes[name] = _quiet(output=tmp_path / "out")
        except FileError as exc:
            outcomes[name] = exc

    threads = [threading.Thread(target=sweep, args=(n,)) for n in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    errors = [o for o in outcomes.values() if isinstance(o, FileError)]
    tables = [o for o in outcomes.values() if isinstance(o, pd.DataFrame)]
    assert len(errors) == 1 and len(tables) == 1, outcomes
    assert f"in use by another fullcar run: process {os.getpid()}" in str(errors[0])
    assert tables[0]["case"].tolist() == list(range(24)) and (tables[0]["error"] == "").all()
    pd.testing.assert_frame_equal(read_results(tmp_path / "out"), tables[0])
    assert audit(tmp_path / "out").summary() == "" and not (tmp_path / "out" / LOCK_NAME).exists()


def test_a_folder_of_someone_elses_files_is_refused(tmp_path):
    (tmp_path / "thesis").mkdir()
    (tmp_path / "thesis" / "chapter1.tex").write_text("\\chapter{One}")
    with pytest.raises(FileError, match=r"not a fullcar sweep's \(chapter1.tex\)"):
        _quiet(output=tmp_path / "thesis")
    assert sorted(p.name for p in (tmp_path / "thesis").iterdir()) == ["chapter1.tex"]
    _quiet(output=tmp_path / "empty")  # a new folder, and an empty one, are fine
    (tmp_path / "blank").mkdir()
    _quiet(output=tmp_path / "blank")


def test_leftovers_and_a_stale_lock_of_a_killed_run_are_cleaned_by_the_next(tmp_path):
    out = tmp_path / "out"
    whole = _quiet(output=out)
    chunk_path(out, 5).unlink()
    leftovers = [out / ".chunk-000005.parquet.k3j2h1.tmp", out / f".{MANIFEST}.a8b7c6.tmp"]
    for path in leftovers:
        path.write_bytes(b"half a file")
    import subprocess
    import sys

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / LOCK_NAME).write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(), "started": "x"}))
    lines = _Lines()
    again = run(SPEC, output=out, resume=True, progress=lines)
    text = "".join(lines)
    assert "removed 2 leftover file(s)" in text and f"stale lock of process {dead.pid}" in text
    assert not any(p.exists() for p in leftovers) and not (out / LOCK_NAME).exists()
    pd.testing.assert_frame_equal(again, whole)


def _edit(path, column="suspension_travel rms [m]", factor=1.01) -> None:
    """Rewrite a chunk with one value changed, keeping its metadata (the sweep's hash): only the checksum can tell."""
    table = pq.read_table(path)
    frame = table.to_pandas()
    frame.loc[0, column] *= factor
    import pyarrow as pa

    pq.write_table(pa.Table.from_pandas(frame, preserve_index=False).replace_schema_metadata(table.schema.metadata),
                   path)


def test_an_edited_chunk_is_refused_by_the_report_and_computed_again_by_resume(tmp_path, capsys):
    out = tmp_path / "out"
    whole = _quiet(output=out)
    _edit(chunk_path(out, 3))
    with pytest.raises(FileError, match=r"chunk\(s\) 3: edited or corrupted .*--resume"):
        read_results(out)
    assert main(["sweep-report", str(out), "-o", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err
    assert "chunk(s) 3: edited or corrupted" in err and "Traceback" not in err
    lines = _Lines()
    again = run(SPEC, output=out, resume=True, progress=lines)
    assert "chunk 3 edited or corrupted (its sha256 differs from the one recorded when it was written): " \
           "computed again" in "".join(lines)
    pd.testing.assert_frame_equal(again, whole, check_exact=True)


def test_missing_and_truncated_chunks_are_counted_and_named(tmp_path, capsys):
    """Of 24 cases, chunks 2 and 7 deleted and chunk 9 cut in half: '6 of 24 cases missing', each chunk named."""
    out = tmp_path / "out"
    _quiet(output=out)
    chunk_path(out, 2).unlink()
    chunk_path(out, 7).unlink()
    data = chunk_path(out, 9).read_bytes()
    chunk_path(out, 9).write_bytes(data[:len(data) // 2])
    state = audit(out)
    expected = f"6 of 24 cases missing: chunk 2 absent; chunk 7 absent; chunk 9 truncated ({len(data) // 2} of " \
               f"{len(data)} bytes)"
    assert state.summary() == expected
    assert len(read_results(out)) == 18
    assert main(["sweep-report", str(out), "-o", str(tmp_path / "rep")]) == 0
    assert expected in capsys.readouterr().err
    summary = pd.read_csv(tmp_path / "rep" / "summary.csv")
    assert summary["missing"].sum() == 6 and summary["cases"].sum() == 24


def test_a_sweep_whose_every_case_failed_exits_2_and_its_report_says_why(tmp_path, capsys):
    """Tyre load feels the white road rate through the tyre damper: every case fails."""
    spec = tmp_path / "spec.toml"
    spec.write_text('model = "full8"\nmetrics = ["tyre1_load"]\n[grid]\nk2 = [15000.0, 20000.0]\n')
    assert main(["sweep", str(spec), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "every one of the 2 cases failed" in err and "rate_cutoff" in err and "Traceback" not in err
    assert main(["sweep-report", str(tmp_path / "out"), "-o", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err
    assert "every one of the 2 cases failed" in err and "Traceback" not in err


@pytest.mark.parametrize("change, needle", [
    (lambda m: [m], "expected a JSON object"),
    (lambda m: {k: v for k, v in m.items() if k != "spec"}, "spec: expected the normalised spec"),
    (lambda m: m | {"cases": "ten"}, "cases: expected an integer"),
    (lambda m: m | {"chunk": 0}, "chunk: expected an integer >= 1"),
    (lambda m: m | {"spec_sha256": 7}, "spec_sha256: expected 64 hexadecimal digits"),
    (lambda m: m | {"spec": m["spec"] | {"metrics": 5}}, "spec.metrics: expected list"),
    (lambda m: m | {"spec": m["spec"] | {"metrics": [{"kind": "nope"}]}}, "spec.metrics: not a list of fullcar"),
    (lambda m: m | {"spec": {k: v for k, v in m["spec"].items() if k != "roads"}}, "spec.roads: expected list"),
    (lambda m: m | {"chunks": [1, 2]}, "chunks: expected an object"),
    (lambda m: m | {"chunks": {"0": {"sha256": "x"}}}, "chunks: expected an object"),
    (lambda m: m | {"spec": m["spec"] | {"tie": {"k4": 3}}}, "spec.tie: expected an object"),
])
def test_odd_manifests_give_one_clear_error(tmp_path, capsys, change, needle):
    out = tmp_path / "out"
    _quiet(output=out)
    body = json.loads((out / MANIFEST).read_text())
    (out / MANIFEST).write_text(json.dumps(change(body)))
    assert main(["sweep-report", str(out), "-o", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err
    assert f"malformed {MANIFEST}" in err and needle in err and "Traceback" not in err, err
    with pytest.raises(FileError, match=needle.replace("(", r"\(")):
        _quiet(output=out, resume=True)


@pytest.mark.parametrize("grid, sample, needle", [
    ({"k2": {"start": 1e4, "stop": 3e4, "num": 10**4}, "c2": {"start": 500.0, "stop": 3e3, "num": 10**4}}, None,
     "the sweep has 100000000 cases (grid 10000 x 10000"),
    ({f"{p}{i}": [1.0e3 * (2 if p == "c" else 20), 1.1e3 * (2 if p == "c" else 20)]
      for p in "kc" for i in range(1, 9)} | {f"m{i}": [30.0, 31.0] for i in range(1, 9)} | {"c9": [1e3, 2e3],
                                                                                         "k9": [6e4, 7e4]},
     None, "the sweep has 67108864 cases (grid 26 axes of 2 to 2 values"),
    ({"k2": {"start": 1e4, "stop": 3e4, "num": 10**8}}, None, "grid.k2.num: expected an integer from 1 to 100000"),
    ({}, {"count": 10**8, "bounds": {"k2": [1e4, 3e4]}}, "sample.count: expected an integer from 1 to 1000000"),
])
def test_size_bombs_are_refused_at_validation_with_the_way_around(tmp_path, capsys, grid, sample, needle):
    """Two 1e4-point axes, 26 two-point axes, num = 1e8, count = 1e8: exit 2 before the folder exists."""
    spec = {"model": "full8", "metrics": ["y8_ddot"], "grid": grid} | ({"sample": sample} if sample else {})
    with pytest.raises(InputError) as info:
        parse_spec(spec)
    text = str(info.value)
    assert needle in text, text
    assert "split" in text or "sample" in text
    (tmp_path / "spec.toml").write_text(_toml(spec))
    assert main(["sweep", str(tmp_path / "spec.toml"), "-o", str(tmp_path / "out")]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def _toml(spec: dict) -> str:
    def value(v):
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        return json.dumps(v)

    lines = [f"{k} = {value(v)}" for k, v in spec.items() if not isinstance(v, dict)]
    for table in ("grid", "sample"):
        if table in spec:
            lines.append(f"[{table}]")
            lines += [f"{k} = {value(v)}" for k, v in spec[table].items()]
    return "\n".join(lines) + "\n"


def test_a_task_carries_its_own_cases_not_the_grid(tmp_path):
    """A 1e5-case grid in chunks of 50: each task's pickled arguments are a few kB, whatever the grid's size,
    and the first chunk's points are built without the other 99 950."""
    from fullcar.sweep.evaluate import task_spec
    from fullcar.sweep.run import chunk_tasks

    spec = parse_spec({"model": "full8", "metrics": ["y8_ddot"], "chunk": 50,
                       "grid": {"k2": {"start": 1e4, "stop": 3e4, "num": 10**5}}})
    assert spec.n_cases == 10**5
    index, cases, points, group = next(chunk_tasks(spec))
    payload = pickle.dumps((task_spec(spec.data), spec.parameters(), cases, points, spec.groups(), group))
    assert len(payload) < 4000, len(payload)
    assert len(pickle.dumps(spec.data)) > 800_000  # what each task used to carry
    assert points.shape == (50, 1) and points[:, 0].tolist() == spec.data["grid"]["k2"][:50]


def test_speeds_outside_the_physics_and_a_bad_scheduler_are_one_clear_error(tmp_path, capsys):
    with pytest.raises(InputError, match=r"speeds\[1\]: must be between 0.1 and 100 m/s .* got 1e\+06 m/s"):
        parse_spec(SPEC | {"speeds": [20.0, 1e6]})
    (tmp_path / "spec.toml").write_text('model = "quarter2"\nmetrics = ["suspension_travel"]\n')
    assert main(["sweep", str(tmp_path / "spec.toml"), "-o", str(tmp_path / "o"), "--scheduler", "not a url"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler: cannot reach a Dask scheduler at 'not a url'" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_an_interrupted_sweep_says_how_many_cases_are_missing_and_resumes(tmp_path, monkeypatch):
    """Interrupted at its third chunk (in this process): the stop note counts the missing cases, the two
    finished chunks are recorded, and --resume computes the other ten only."""
    import sys

    module = sys.modules["fullcar.sweep.run"]
    real, calls = module.timed_chunk, []

    def interrupted(*args):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(module, "timed_chunk", interrupted)
    lines = _Lines()
    with pytest.raises(KeyboardInterrupt):
        run(SPEC, output=tmp_path / "out", progress=lines)
    assert "sweep: stopped with 20 of 24 cases missing; the 2 finished chunk(s) are kept" in "".join(lines)
    assert audit(tmp_path / "out").good == {0, 1} and not (tmp_path / "out" / LOCK_NAME).exists()
    monkeypatch.setattr(module, "timed_chunk", real)
    stamps = {i: chunk_path(tmp_path / "out", i).stat().st_mtime_ns for i in (0, 1)}
    table = _quiet(output=tmp_path / "out", resume=True)
    assert table["case"].tolist() == list(range(24))
    assert {i: chunk_path(tmp_path / "out", i).stat().st_mtime_ns for i in (0, 1)} == stamps
