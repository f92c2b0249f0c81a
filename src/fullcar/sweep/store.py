"""A sweep's results folder: one Parquet file per finished chunk, each carrying the spec's hash.

Layout::

    RESULTS/_sweep.json          the normalised spec, its hash, the case and chunk counts
    RESULTS/chunk-000000.parquet cases [0, chunk), written atomically when that chunk finishes
    ...

``pandas.read_parquet(RESULTS)`` reads the whole table (pyarrow skips names
starting with ``_`` or ``.``, so the manifest and unfinished temporary files
are never read as data). A chunk file counts as finished only if its
metadata holds the sweep's hash: a folder is never silently mixed with
another sweep's results.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from fullcar.errors import FileError

__all__ = ["MANIFEST", "HASH_KEY", "chunk_path", "write_chunk", "finished_chunks", "prepare", "read_manifest", "read_results"]

MANIFEST = "_sweep.json"
HASH_KEY = b"fullcar.sweep.spec_sha256"
_CHUNK = re.compile(r"chunk-(\d{6,})\.parquet")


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


def write_chunk(folder: Path, index: int, frame, spec_hash: str) -> Path:
    """Write one chunk's rows atomically (a reader sees the whole file or none of it).

    Parameters
    ----------
    folder, index
        As in :func:`chunk_path`.
    frame : pandas.DataFrame
        Its rows (:func:`fullcar.sweep.evaluate.evaluate_chunk`).
    spec_hash : str
        The sweep's hash, stored in the file's metadata.

    Returns
    -------
    Path
        The file written.

    Examples
    --------
    >>> import pandas as pd
    >>> folder = Path("results")
    >>> folder.mkdir()
    >>> write_chunk(folder, 0, pd.DataFrame({"case": [0, 1]}), "ab12").name
    'chunk-000000.parquet'
    >>> finished_chunks(folder, "ab12"), finished_chunks(folder, "other")
    ({0}, set())
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from fullcar.files import atomic_file

    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = dict(table.schema.metadata or {}) | {HASH_KEY: spec_hash.encode(), b"fullcar.sweep.chunk": str(index).encode()}
    table = table.replace_schema_metadata(meta)
    path = chunk_path(folder, index)
    with atomic_file(path, "wb") as handle:
        pq.write_table(table, handle)
    return path


def finished_chunks(folder: Path, spec_hash: str, only=None) -> set[int]:
    """Indices of the chunk files in ``folder`` that belong to the sweep of ``spec_hash``.

    Parameters
    ----------
    folder : Path
        The results folder.
    spec_hash : str
        The sweep's hash.
    only : iterable of int, optional
        Look at these chunks only (default every chunk file).

    Returns
    -------
    set of int

    Examples
    --------
    >>> finished_chunks(Path("empty"), "ab12")
    set()
    """
    import pyarrow.parquet as pq

    done = set()
    paths = folder.glob("chunk-*.parquet") if only is None else [chunk_path(folder, i) for i in only]
    for path in paths:
        match = _CHUNK.fullmatch(path.name)
        if not match or not path.is_file():
            continue
        try:
            meta = pq.read_schema(path).metadata or {}
        except (OSError, ValueError):
            continue  # unreadable: computed again
        if meta.get(HASH_KEY) == spec_hash.encode():
            done.add(int(match.group(1)))
    return done


def prepare(folder: str | Path, spec, *, resume: bool) -> set[int]:
    """Create or check the results folder; the chunks already finished (only with ``resume``).

    A folder holding another sweep (a different hash in its manifest) is
    refused; so is a folder with results when ``resume`` is not given.

    Parameters
    ----------
    folder : str or Path
        The results folder (created with its manifest when new).
    spec : SweepSpec
        The sweep.
    resume : bool
        Accept a folder of this sweep and report its finished chunks.

    Returns
    -------
    set of int
        Chunks already finished.

    Raises
    ------
    FileError
        A folder of another sweep, or of this one without ``resume``.

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"]})
    >>> prepare("fresh", spec, resume=False), prepare("fresh", spec, resume=True)
    (set(), set())
    """
    from fullcar.files import check_output_dir, parse_json, write_text

    path = check_output_dir(folder, flag="-o")
    path.mkdir(parents=True, exist_ok=True)
    manifest = path / MANIFEST
    if manifest.exists():
        try:
            stored = parse_json(manifest.read_text(encoding="utf-8"), str(manifest), "manifest").get("spec_sha256")
        except (OSError, ValueError, AttributeError):
            stored = None
        if stored != spec.hash:
            raise FileError(str(folder), "holds the results of a different sweep (its spec hash differs); "
                            "choose another folder with -o")
        if not resume:
            raise FileError(str(folder), "already holds results of this sweep; add --resume to finish it, "
                            "or choose another folder with -o")
        return finished_chunks(path, spec.hash)
    if any(path.glob("chunk-*.parquet")):
        raise FileError(str(folder), "holds chunk files but no sweep manifest; choose another folder with -o")
    body = {"spec_sha256": spec.hash, "cases": spec.n_cases, "chunk": spec.chunk, "spec": spec.data}
    write_text(manifest, json.dumps(body, indent=2, allow_nan=False) + "\n")
    return set()


def read_manifest(folder: str | Path) -> dict:
    """The manifest of a results folder: ``spec_sha256``, ``cases``, ``chunk`` and the normalised ``spec``.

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
        When ``folder`` holds no readable manifest.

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
    from fullcar.files import parse_json

    path = Path(folder) / MANIFEST
    if not path.is_file():
        raise FileError(str(folder), f"is not a sweep results folder (no {MANIFEST})")
    try:
        return parse_json(path.read_text(encoding="utf-8"), str(path), "sweep manifest")
    except (OSError, ValueError) as exc:
        raise FileError(str(folder), f"has an unreadable {MANIFEST}: {exc}") from None


def read_results(folder: str | Path):
    """The results table (pandas), one row per finished case, ordered by case number.

    Parameters
    ----------
    folder : str or Path
        A sweep results folder.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    FileError
        Not a results folder, or no finished chunk in it.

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
    spec_hash = read_manifest(folder)["spec_sha256"]
    files = [chunk_path(path, i) for i in sorted(finished_chunks(path, spec_hash))]
    if not files:
        raise FileError(str(folder), "holds no finished chunk of its sweep")
    frame = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    return frame.sort_values("case", kind="stable").reset_index(drop=True)
