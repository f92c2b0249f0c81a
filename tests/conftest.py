"""Shared fixtures: the shipped specs and their derivations, each derived once per session when first asked for."""

from __future__ import annotations

import os

# One BLAS thread in every test process and in the processes the tests start (they inherit the
# environment): the cluster tests compare tables computed in different processes bit for bit,
# and OpenBLAS's result for a product depends on how many threads split it. One thread per
# pytest worker also keeps the workers from oversubscribing the cores. Set before NumPy loads.
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import pytest  # noqa: E402

MODELS = ["quarter2", "pitch2", "half4", "half5", "full7", "full8"]


class _Derivations(dict):
    """``derivations[name]``: the shipped spec's derivation, derived on first use (a module that
    needs only full8 does not wait for the other five)."""

    def __missing__(self, name: str):
        from fullcar.derive.lagrange import derive
        from fullcar.derive.spec import load_spec, model_path

        self[name] = derive(load_spec(model_path(name)))
        return self[name]


@pytest.fixture(scope="session")
def derivations():
    return _Derivations()


@pytest.fixture(scope="session")
def paper_check(derivations):
    from fullcar.derive.paper_check import check_paper

    return check_paper(derivation=derivations["full8"])


@pytest.fixture
def cli(capsys):
    """``cli(*argv)``: ``fullcar ARGV`` run in this process by :func:`fullcar.cli.main` (what the
    installed command runs), its exit status and output as ``.returncode``, ``.stdout``, ``.stderr``.
    For tests about a command's result; a test about the process itself (signals, a fresh
    interpreter's imports) starts one instead."""
    from types import SimpleNamespace

    from fullcar.cli import main

    def run(*argv: str) -> SimpleNamespace:
        capsys.readouterr()  # only this command's output
        code = main(list(argv))
        out, err = capsys.readouterr()
        return SimpleNamespace(returncode=code, stdout=out, stderr=err)

    return run
