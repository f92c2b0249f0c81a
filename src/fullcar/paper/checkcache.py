"""The paper check's findings, cached by the hashes of everything they follow from.

``fullcar paper`` opens with the symbolic paper check (seconds of SymPy). Its
findings depend only on the shipped 8-DOF spec, the transcription of the
printed equations, the derivation's source files and the SymPy version; the
cache key hashes all of them, so any change recomputes. The cache lives in
``$FULLCAR_CACHE`` or ``~/.cache/fullcar``; a cache that cannot be read or
written is simply not used.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.util
import json
import os
from pathlib import Path

__all__ = ["paper_findings", "cache_key"]


def _derive_dir() -> Path:
    return Path(importlib.util.find_spec("fullcar.derive").submodule_search_locations[0])


def cache_key() -> str:
    """sha256 over the spec, the transcription, the derivation's sources and the SymPy version.

    Returns
    -------
    str
        64 hexadecimal digits; it changes when any of those inputs changes.

    Examples
    --------
    >>> from fullcar.paper.checkcache import cache_key
    >>> key = cache_key()
    >>> len(key), key == cache_key(), set(key) <= set("0123456789abcdef")
    (64, True, True)
    """
    root = _derive_dir()
    digest = hashlib.sha256()
    files = sorted(root.glob("*.py")) + [root / "models" / "full8.toml"] + sorted((root / "paper").glob("*.toml"))
    for path in files:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    try:
        digest.update(importlib.metadata.version("sympy").encode())
    except importlib.metadata.PackageNotFoundError:
        pass
    return digest.hexdigest()


def _folder() -> Path:
    return Path(os.environ.get("FULLCAR_CACHE") or Path.home() / ".cache" / "fullcar")


def paper_findings() -> list[dict]:
    """The findings of ``fullcar check-paper``, cached by :func:`cache_key`.

    The first call runs the symbolic check (about 10 s of SymPy) and stores
    ``paper-check-<key>.json`` in ``$FULLCAR_CACHE`` (default
    ``~/.cache/fullcar``); later calls with the same key read that file.

    Returns
    -------
    list of dict
        One dict per finding, with keys ``equation``, ``term``, ``printed``,
        ``derived``, ``kind`` (e.g. ``"sign"``, ``"missing-term"``) and ``note``.

    Examples
    --------
    The full check (slow on the first call, a file read afterwards):

    >>> from fullcar.paper.checkcache import paper_findings
    >>> findings = paper_findings()  # doctest: +SKIP
    >>> len(findings), sorted(findings[0])  # doctest: +SKIP
    (18, ['derived', 'equation', 'kind', 'note', 'printed', 'term'])

    A cache file under the current key is what a later call returns:

    >>> import json, os
    >>> from pathlib import Path
    >>> from fullcar.paper.checkcache import cache_key
    >>> previous = os.environ.get("FULLCAR_CACHE")
    >>> os.environ["FULLCAR_CACHE"] = "demo-cache"
    >>> Path("demo-cache").mkdir()
    >>> cached = [{"equation": 5, "term": "y5", "kind": "missing-term"}]
    >>> _ = Path("demo-cache", f"paper-check-{cache_key()}.json").write_text(json.dumps(cached))
    >>> paper_findings() == cached
    True
    >>> if previous is None: del os.environ["FULLCAR_CACHE"]
    ... else: os.environ["FULLCAR_CACHE"] = previous
    """
    path = _folder() / f"paper-check-{cache_key()}.json"
    try:
        findings = json.loads(path.read_text(encoding="utf-8"))
        if isinstance(findings, list) and all(isinstance(f, dict) and "equation" in f for f in findings):
            return findings
    except (OSError, ValueError):
        pass
    from fullcar.derive.paper_check import check_paper

    findings = [f.to_dict() for f in check_paper().findings]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(findings, ensure_ascii=False), encoding="utf-8")
        tmp.replace(path)
    except OSError:
        pass
    return findings
