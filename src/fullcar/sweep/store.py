"""A sweep's results folder: one Parquet file per finished chunk, each carrying the spec's hash and checksum.

Layout::

    RESULTS/_sweep.json          the normalised spec, its hash, the case and chunk counts, and each
                                 finished chunk's sha256, size and case count ("chunks")
    RESULTS/chunk-000000.parquet cases [0, chunk), written atomically when that chunk finishes
    ...
    RESULTS/.fullcar.lock        while a run writes the folder (:func:`fullcar.files.exclusive_lock`)

``pandas.read_parquet(RESULTS)`` reads the whole table (pyarrow skips names
starting with ``_`` or ``.``, so the manifest, the lock and unfinished
temporary files are never read as data). A chunk counts as finished only if
its metadata holds the sweep's hash and its bytes have the sha256 the
manifest recorded when it was written: a folder is never silently mixed with
another sweep's results, and an edited or truncated chunk is never trusted
(:func:`audit`). The tasks of the lazy form write where they run and cannot
update the manifest: each records its chunk's checksum in
``_chunk-NNNNNN.sha256`` beside it, which the next run folds into the
manifest.

A folder is a sweep's only if it is new, empty or holds a manifest: a folder
of other files is refused, never written into. Leftovers of a killed run
(temporary chunk and manifest files) are removed by the next run, which holds
the folder's lock while it does.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from fullcar.errors import FileError

__all__ = ["MANIFEST", "HASH_KEY", "chunk_path", "write_chunk", "record_path", "write_record", "audit", "Audit",
           "prepare", "write_manifest", "read_manifest", "read_results", "chunk_cases"]

MANIFEST = "_sweep.json"
HASH_KEY = b"fullcar.sweep.spec_sha256"
_CHUNK = re.compile(r"chunk-(\d{6,})\.parquet")
_RECORD = re.compile(r"_chunk-(\d{6,})\.sha256")
#: Names of a killed run's leftovers (atomic writes' temporary files), removed by the next run.
_LEFTOVERS = (".chunk-*.tmp", f".{MANIFEST}.*.tmp", "._chunk-*.sha256.*.tmp")
_LOCK_FILES = (".fullcar.lock", ".fullcar.lock.break")
_HEX64 = re.compile(r"[0-9a-f]{64}")


def chunk_path(folder: Path, index: int) -> Path:
    """The file of chunk ``index`` in a results folder.

    Parameters
    ----------
    folder : Path
        The results folder.
    index : int
        The chunk's number.

    Returns
    -------
    Path

    Examples
    --------
    >>> chunk_path(Path("out"), 12).name
    'chunk-000012.parquet'
    """
    return folder / f"chunk-{index:06d}.parquet"


def chunk_cases(index: int, cases: int, chunk: int) -> int:
    """How many cases chunk ``index`` holds in a sweep of ``cases`` cases cut every ``chunk``.

    Parameters
    ----------
    index : int
        The chunk's number.
    cases : int
        Cases of the sweep.
    chunk : int
        Cases per chunk.

    Returns
    -------
    int

    Examples
    --------
    >>> chunk_cases(0, 12, 5), chunk_cases(2, 12, 5)
    (5, 2)
    """
    return max(0, min(chunk, cases - index * chunk))


def write_chunk(folder: Path, index: int, columns: dict, spec_hash: str) -> dict:
    """Write one chunk's rows atomically (a reader sees the whole file or none of it); returns its record.

    Parameters
    ----------
    folder, index
        As in :func:`chunk_path`.
    columns : dict
        Its columns, name → array or list of equal length
        (:func:`fullcar.sweep.evaluate.evaluate_chunk`); one must be ``case``.
    spec_hash : str
        The sweep's hash, stored in the file's metadata.

    Returns
    -------
    dict
        ``sha256`` (of the file's bytes), ``bytes`` and ``cases``: what the
        manifest records for the chunk.

    Examples
    --------
    >>> import numpy as np
    >>> folder = Path("results")
    >>> folder.mkdir()
    >>> record = write_chunk(folder, 0, {"case": np.array([0, 1]), "error": ["", ""]}, "ab12")
    >>> chunk_path(folder, 0).stat().st_size == record["bytes"], record["cases"]
    (True, 2)
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from fullcar.files import atomic_file

    # Straight from the columns, without pandas' schema metadata (a reader's default mapping gives the same
    # dtypes back): from a pandas frame it cost 0.5 ms a small chunk, a fixed cost of every small sweep.
    table = pa.table(columns)
    table = table.replace_schema_metadata({HASH_KEY: spec_hash.encode(), b"fullcar.sweep.chunk": str(index).encode()})
    buffer = io.BytesIO()
    pq.write_table(table, buffer)
    data = buffer.getvalue()
    with atomic_file(chunk_path(folder, index), "wb") as handle:
        handle.write(data)
    return {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data), "cases": table.num_rows}


def record_path(folder: Path, index: int) -> Path:
    """The checksum file a lazy task writes beside chunk ``index`` (folded into the manifest by the next run).

    Parameters
    ----------
    folder : Path
        The results folder.
    index : int
        The chunk's number.

    Returns
    -------
    Path

    Examples
    --------
    >>> record_path(Path("out"), 12).name
    '_chunk-000012.sha256'
    """
    return folder / f"_chunk-{index:06d}.sha256"


def write_record(folder: Path, index: int, record: dict) -> None:
    """Write a chunk's record (:func:`write_chunk`) to its checksum file, atomically.

    Parameters
    ----------
    folder : Path
        The results folder.
    index : int
        The chunk's number.
    record : dict
        ``sha256``, ``bytes`` and ``cases``, as :func:`write_chunk` returns.

    Examples
    --------
    >>> folder = Path("records")
    >>> folder.mkdir()
    >>> write_record(folder, 3, {"sha256": "0" * 64, "bytes": 10, "cases": 2})
    >>> json.loads(record_path(folder, 3).read_text())["cases"]
    2
    """
    from fullcar.files import write_text

    write_text(record_path(folder, index), json.dumps(record) + "\n")


def _file_sha256(path: Path) -> tuple[str, int]:
    digest = hashlib.sha256()
    size = 0
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
            size += len(block)
    return digest.hexdigest(), size


def _valid_record(record) -> bool:
    return (isinstance(record, dict) and isinstance(record.get("sha256"), str) and _HEX64.fullmatch(record["sha256"])
            is not None and all(isinstance(record.get(k), int) and not isinstance(record.get(k), bool)
                                and record[k] >= 0 for k in ("bytes", "cases")))


def _read_record(folder: Path, index: int) -> dict | None:
    try:
        record = json.loads(record_path(folder, index).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return record if _valid_record(record) else None


@dataclass
class Audit:
    """The state of a results folder's chunks against its manifest.

    Attributes
    ----------
    cases : int
        Cases the sweep has.
    chunks : int
        Chunks it has.
    chunk : int
        Cases per chunk.
    good : set of int
        Chunks whose file carries the sweep's hash and the recorded sha256.
    records : dict
        Index → record (sha256, bytes, cases) of every good chunk.
    problems : dict
        Index → why the chunk does not count (absent, truncated, edited, …).
    edited : set of int
        The chunks among ``problems`` whose content differs from what was written:
        never read as results.

    Examples
    --------
    >>> state = Audit(cases=10, chunks=2, chunk=5, good={0}, problems={1: "absent"})
    >>> state.missing_cases, state.summary()
    (5, '5 of 10 cases missing: chunk 1 absent')
    """

    cases: int
    chunks: int
    chunk: int
    good: set = field(default_factory=set)
    records: dict = field(default_factory=dict)
    problems: dict = field(default_factory=dict)
    edited: set = field(default_factory=set)

    @property
    def missing_cases(self) -> int:
        """Cases of the chunks that do not count."""
        return sum(chunk_cases(i, self.cases, self.chunk) for i in range(self.chunks) if i not in self.good)

    def summary(self, limit: int = 6) -> str:
        """One line: how many cases are missing and why, naming the chunks ("" when complete).

        Examples
        --------
        >>> state = Audit(cases=600, chunks=6, chunk=100, good={0, 1, 2, 4}, problems={3: "absent", 5: "truncated"})
        >>> state.summary()
        '200 of 600 cases missing: chunk 3 absent; chunk 5 truncated'
        """
        if self.missing_cases == 0:
            return ""
        named = [f"chunk {i} {self.problems.get(i, 'absent')}" for i in sorted(set(range(self.chunks)) - self.good)]
        more = f"; and {len(named) - limit} more chunk(s)" if len(named) > limit else ""
        return f"{self.missing_cases} of {self.cases} cases missing: " + "; ".join(named[:limit]) + more


def audit(folder: str | Path, manifest: dict | None = None, only=None) -> Audit:
    """Check every chunk of a results folder against its manifest (hash, size and sha256 of each file).

    A chunk counts (``good``) only when its file's metadata holds the
    sweep's hash and its bytes have the sha256 recorded when it was written,
    in the manifest's ``chunks`` or in the chunk's checksum file (lazy tasks).

    Parameters
    ----------
    folder : path
        A results folder.
    manifest : dict, optional
        Its manifest (default :func:`read_manifest`).
    only : iterable of int, optional
        Check these chunks only.

    Returns
    -------
    Audit

    Examples
    --------
    >>> import tempfile
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "grid": {"c_s": [1e3, 2e3]}})
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = prepare(folder, spec, resume=False)
    >>> audit(folder).summary()
    '2 of 2 cases missing: chunk 0 absent'
    """
    import pyarrow.parquet as pq

    folder = Path(folder)
    manifest = read_manifest(folder) if manifest is None else manifest
    spec_hash = manifest["spec_sha256"].encode()
    chunks = -(-manifest["cases"] // manifest["chunk"])
    state = Audit(manifest["cases"], chunks, manifest["chunk"])
    recorded = manifest.get("chunks", {})
    for index in (range(chunks) if only is None else only):
        path = chunk_path(folder, index)
        if not path.is_file():
            state.problems[index] = "absent"
            continue
        record = recorded.get(str(index)) or _read_record(folder, index)
        try:
            digest, size = _file_sha256(path)
        except OSError as exc:
            state.problems[index] = f"unreadable ({exc.strerror or exc})"
            continue
        if record is None:
            state.problems[index] = ("has no recorded checksum (the run writing it was stopped before recording "
                                     "it), so it is not trusted")
        elif size < record["bytes"]:
            state.problems[index] = f"truncated ({size} of {record['bytes']} bytes)"
        elif digest != record["sha256"] or size != record["bytes"]:
            state.problems[index] = "edited or corrupted (its sha256 differs from the one recorded when it was written)"
            state.edited.add(index)
        else:
            try:
                meta = pq.read_schema(path).metadata or {}
            except (OSError, ValueError) as exc:
                state.problems[index] = f"unreadable ({exc})"
                continue
            if meta.get(HASH_KEY) != spec_hash:
                state.problems[index] = "belongs to another sweep (its spec hash differs)"
            elif record["cases"] != chunk_cases(index, state.cases, state.chunk):
                state.problems[index] = f"holds {record['cases']} cases, not {chunk_cases(index, state.cases, state.chunk)}"
            else:
                state.good.add(index)
                state.records[index] = record
    return state


def _clean_leftovers(path: Path) -> list[str]:
    removed = []
    for pattern in _LEFTOVERS:
        for leftover in path.glob(pattern):
            try:
                leftover.unlink()
                removed.append(leftover.name)
            except OSError:
                pass
    return removed


def _foreign(path: Path) -> list[str]:
    """Names in a folder without a manifest that are not a sweep's own (its lock, a killed run's leftovers)."""
    return sorted(p.name for p in path.iterdir() if p.name not in _LOCK_FILES)


def prepare(folder: str | Path, spec, *, resume: bool, notify=None) -> set[int]:
    """Create or check the results folder; the chunks already finished (only with ``resume``).

    Call it holding the folder's lock (:func:`fullcar.files.exclusive_lock`,
    as :func:`fullcar.sweep.run` does). A folder holding another sweep (a
    different hash in its manifest) is refused; so is a folder with results
    when ``resume`` is not given, and a folder of files that are not a
    sweep's. Leftovers of a killed run are removed. With ``resume`` every
    chunk is checked (:func:`audit`): one that is edited, truncated or
    unrecorded is computed again, and ``notify`` is told which and why.

    Parameters
    ----------
    folder : str or Path
        The results folder (created with its manifest when new).
    spec : SweepSpec
        The sweep.
    resume : bool
        Accept a folder of this sweep and report its finished chunks.
    notify : callable, optional
        Called with one line per chunk computed again, and per cleaning.

    Returns
    -------
    set of int
        Chunks already finished (their records are in the manifest).

    Raises
    ------
    FileError
        A folder of another sweep, of this one without ``resume``, or of other files.

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"]})
    >>> prepare("fresh", spec, resume=False), prepare("fresh", spec, resume=True)
    (set(), set())
    """
    from fullcar.files import check_output_dir

    notify = notify or (lambda line: None)
    path = check_output_dir(folder, flag="-o")
    path.mkdir(parents=True, exist_ok=True)
    manifest = path / MANIFEST
    removed = _clean_leftovers(path)
    if removed:
        notify(f"sweep: removed {len(removed)} leftover file(s) of an interrupted run ({', '.join(removed[:3])}"
               + (", ..." if len(removed) > 3 else "") + ")")
    if manifest.exists():
        body = read_manifest(path)
        if body["spec_sha256"] != spec.hash:
            raise FileError(str(folder), "holds the results of a different sweep (its spec hash differs); "
                            "choose another folder with -o")
        if not resume:
            raise FileError(str(folder), "already holds results of this sweep; add --resume to finish it, "
                            "or choose another folder with -o")
        state = audit(path, body)
        for index in sorted(state.problems):
            if state.problems[index] != "absent":
                notify(f"sweep: chunk {index} {state.problems[index]}: computed again")
        body["chunks"] = {str(i): state.records[i] for i in sorted(state.good)}
        write_manifest(path, body)
        for record in path.glob("_chunk-*.sha256"):  # folded into the manifest
            record.unlink(missing_ok=True)
        return state.good
    others = _foreign(path)
    if others:
        shown = ", ".join(others[:5]) + (", ..." if len(others) > 5 else "")
        raise FileError(str(folder), f"holds files that are not a fullcar sweep's ({shown}) and no {MANIFEST}; "
                        "a sweep writes into a new or empty folder: choose another folder with -o")
    write_manifest(path, {"spec_sha256": spec.hash, "cases": spec.n_cases, "chunk": spec.chunk, "spec": spec.data,
                          "chunks": {}})
    return set()


def write_manifest(folder: str | Path, body: dict) -> None:
    """Write a results folder's manifest atomically (see :func:`read_manifest` for its keys).

    Parameters
    ----------
    folder : str or Path
        The results folder.
    body : dict
        The manifest.

    Examples
    --------
    >>> folder = Path("manifested")
    >>> folder.mkdir()
    >>> write_manifest(folder, {"spec_sha256": "0" * 64, "cases": 1, "chunk": 1, "spec": {}, "chunks": {}})
    >>> (folder / MANIFEST).is_file()
    True
    """
    from fullcar.files import write_text

    write_text(Path(folder) / MANIFEST, json.dumps(body, indent=1, allow_nan=False) + "\n")


def _manifest_problems(body) -> list[str]:
    if not isinstance(body, dict):
        return [f"expected a JSON object, got {type(body).__name__}"]
    problems = []
    if not (isinstance(body.get("spec_sha256"), str) and _HEX64.fullmatch(body["spec_sha256"])):
        problems.append(f"spec_sha256: expected 64 hexadecimal digits, got {body.get('spec_sha256')!r}"[:200])
    for key, low in (("cases", 0), ("chunk", 1)):
        value = body.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            problems.append(f"{key}: expected an integer >= {low}, got {value!r}"[:200])
    spec = body.get("spec")
    kinds = {"model": str, "schemes": list, "roads": list, "speeds": list, "metrics": list, "grid": dict,
             "base": dict}
    if not isinstance(spec, dict):
        problems.append(f"spec: expected the normalised spec (an object), got {type(spec).__name__}")
    else:
        for key, kind in kinds.items():
            if not isinstance(spec.get(key), kind):
                problems.append(f"spec.{key}: expected {kind.__name__}, got {type(spec.get(key)).__name__}")
        if spec.get("sample") is not None and not isinstance(spec["sample"], dict):
            problems.append(f"spec.sample: expected an object or null, got {type(spec['sample']).__name__}")
        tie = spec.get("tie", {})
        if not isinstance(tie, dict) or not all(isinstance(r, dict) and isinstance(r.get("as"), str)
                                                for r in tie.values()):
            problems.append("spec.tie: expected an object of name -> {as, scale}")
        if not problems:
            from .metrics import KINDS, spec_metrics

            try:
                for metric in spec_metrics(spec):
                    if metric.kind not in KINDS:
                        raise ValueError(f"unknown kind {metric.kind!r}")
                    metric.column("")
            except (KeyError, TypeError, ValueError, AttributeError) as exc:
                problems.append(f"spec.metrics: not a list of fullcar metrics ({type(exc).__name__}: {exc})"[:200])
    chunks = body.get("chunks", {})
    if not isinstance(chunks, dict) or not all(isinstance(k, str) and k.isdigit() and _valid_record(v)
                                               for k, v in chunks.items()):
        problems.append("chunks: expected an object of chunk number -> {sha256, bytes, cases}")
    return problems


def read_manifest(folder: str | Path) -> dict:
    """The manifest of a results folder, checked: ``spec_sha256``, ``cases``, ``chunk``, the normalised ``spec``
    and ``chunks`` (each finished chunk's ``sha256``, ``bytes`` and ``cases``).

    Parameters
    ----------
    folder : path
        A sweep results folder.

    Returns
    -------
    dict

    Raises
    ------
    FileError
        When ``folder`` holds no manifest, or one that is unreadable or malformed
        (every problem named at once).

    Examples
    --------
    >>> import tempfile
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"]})
    >>> folder = tempfile.mkdtemp()
    >>> _ = prepare(folder, spec, resume=False)
    >>> read_manifest(folder)["cases"]
    1
    """
    from fullcar.errors import FullcarError
    from fullcar.files import parse_json, read_text

    path = Path(folder) / MANIFEST
    if not path.is_file():
        raise FileError(str(folder), f"is not a sweep results folder (no {MANIFEST})")
    try:
        body = parse_json(read_text(path, what="sweep manifest"), str(path), "sweep manifest")
    except (OSError, ValueError, FullcarError) as exc:
        raise FileError(str(folder), f"has an unreadable {MANIFEST}: {exc}") from None
    problems = _manifest_problems(body)
    if problems:
        raise FileError(str(folder), f"has a malformed {MANIFEST} (not written by fullcar, or edited): "
                        + "; ".join(problems))
    body.setdefault("chunks", {})
    return body


def read_results(folder: str | Path, only=None):
    """The results table (pandas), one row per finished case, ordered by case number.

    Only chunks that pass :func:`audit` are read; :func:`audit` says which
    cases are missing and why.

    Parameters
    ----------
    folder : str or Path
        A sweep results folder.
    only : iterable of int, optional
        Read these chunks only (as :func:`audit`'s ``only``).

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    FileError
        Not a results folder, a chunk whose content was edited after it was
        written (named; ``--resume`` computes it again), or no finished chunk.

    Examples
    --------
    >>> import dask
    >>> from fullcar.sweep import run
    >>> spec = {"model": "quarter2", "metrics": ["tyre_deflection"], "grid": {"c_s": [1000.0, 2000.0]}}
    >>> with dask.config.set(scheduler="synchronous"):
    ...     _ = run(spec, output="done", lazy=True).compute()
    >>> read_results("done")["case"].tolist()
    [0, 1]
    """
    from fullcar.optional import pandas

    pd = pandas()
    path = Path(folder)
    state = audit(path, only=only)
    if state.edited:
        shown = ", ".join(str(i) for i in sorted(state.edited)[:6])
        raise FileError(str(folder), f"chunk(s) {shown}: edited or corrupted after they were written (the sha256 "
                        "differs from the manifest's); refusing to read them: run the sweep again with --resume "
                        "to compute them again")
    files = [chunk_path(path, i) for i in sorted(state.good)]
    if not files:
        raise FileError(str(folder), "holds no finished chunk of its sweep"
                        + (f" ({state.summary()})" if state.summary() else ""))
    frame = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    return frame.sort_values("case", kind="stable").reset_index(drop=True)
