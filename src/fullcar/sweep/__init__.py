"""Design sweeps at scale: parameters × speeds × roads × control schemes, on dask.distributed.

* :mod:`.spec` — the TOML sweep spec, validated at once.
* :mod:`.run` — :func:`run`, chunked execution on a local or remote Dask cluster, resumable.
* :mod:`.evaluate` — one chunk: batched passive RMS, per-case LQ designs.
* :mod:`.store` — the results folder: one Parquet file per finished chunk.
* :mod:`.report` — trade-off plots, Pareto front, sensitivity and summary (``fullcar sweep-report``).

``pandas.read_parquet(RESULTS)`` reads the table of a results folder.
"""

from .run import run
from .spec import SweepSpec, load_spec, parse_spec
from .store import read_results

__all__ = ["run", "SweepSpec", "load_spec", "parse_spec", "read_results"]
