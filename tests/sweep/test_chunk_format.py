"""Chunks of the earlier format (written by ``pyarrow.Table.from_pandas``, with pandas' schema metadata) and of
the current one (column by column, without it) in one folder: resumed and read back, the table equals an
uninterrupted run's value for value and dtype for dtype. A passive group smaller than ``BATCH_MIN`` (case by
case) gives the batched solve's numbers.

Reference: an uninterrupted run of the same spec in the current format, and the same chunk with every
group batched (``BATCH_MIN = 1``).
"""

from __future__ import annotations

import hashlib
import io
import sys

import pytest

pa = pytest.importorskip("pyarrow")
import pyarrow.parquet as pq  # noqa: E402

from fullcar.sweep import read_results, run  # noqa: E402
from fullcar.sweep import evaluate, store  # noqa: E402

SPEC = {"model": "quarter2", "metrics": ["suspension_travel", "tyre_deflection"], "chunk": 2,
        "grid": {"c_s": [1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 3500.0, 4000.0]}}


def _from_pandas_chunk(folder, index, columns, spec_hash):
    """write_chunk as it was before the column-by-column table: from_pandas and pandas' metadata kept."""
    import pandas as pd

    from fullcar.files import atomic_file

    frame = pd.DataFrame(columns)
    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = dict(table.schema.metadata) | {store.HASH_KEY: spec_hash.encode(), b"fullcar.sweep.chunk": str(index).encode()}
    buffer = io.BytesIO()
    pq.write_table(table.replace_schema_metadata(meta), buffer)
    data = buffer.getvalue()
    with atomic_file(store.chunk_path(folder, index), "wb") as handle:
        handle.write(data)
    return {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data), "cases": len(frame)}


def test_a_folder_of_old_format_chunks_resumes_in_the_new_format_and_reads_back_the_same_table(tmp_path,
                                                                                                monkeypatch):
    fresh = run(SPEC, output=tmp_path / "fresh", progress=False, in_process=True)
    written = []

    def old_then_stop(folder, index, columns, spec_hash):
        if len(written) == 2:
            raise KeyboardInterrupt
        written.append(index)
        return _from_pandas_chunk(folder, index, columns, spec_hash)

    runner = sys.modules["fullcar.sweep.run"]
    monkeypatch.setattr(runner, "write_chunk", old_then_stop)
    with pytest.raises(KeyboardInterrupt):
        run(SPEC, output=tmp_path / "mixed", progress=False, in_process=True)
    monkeypatch.undo()
    resumed = run(SPEC, output=tmp_path / "mixed", resume=True, progress=False, in_process=True)
    kinds = [b"pandas" in pq.read_schema(p).metadata for p in sorted((tmp_path / "mixed").glob("chunk-*.parquet"))]
    assert written == [0, 1] and kinds == [True, True, False, False]
    for table in (resumed, read_results(tmp_path / "mixed")):
        assert table.dtypes.to_dict() == fresh.dtypes.to_dict()
        assert table.equals(fresh)


def test_a_small_passive_group_case_by_case_gives_the_batched_numbers(tmp_path, monkeypatch):
    spec = dict(SPEC, chunk=3, grid={"c_s": [1000.0, 2000.0, 3000.0]}, speeds=[10.0, 20.0])
    by_case = run(spec, output=tmp_path / "a", progress=False, in_process=True)
    monkeypatch.setattr(evaluate, "BATCH_MIN", 1)
    batched = run(spec, output=tmp_path / "b", progress=False, in_process=True)
    assert len(by_case) == 6 and by_case.equals(batched)
