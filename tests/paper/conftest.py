"""One quick reproduction, written to a folder, shared by the paper tests of a process (a few seconds)."""

import pytest

from fullcar.paper.reproduce import reproduce
from paper_support import FINDINGS, QUICK


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return reproduce(QUICK, out_dir=out, findings=FINDINGS), out
