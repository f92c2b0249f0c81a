"""Shared helpers of the tests in tests/errors/: run the CLI in-process and judge its answer."""

from __future__ import annotations

import re

import pytest

from fullcar.cli import main

NON_FINITE = re.compile(r"(?<![A-Za-z_])(nan|-?inf(inity)?)(?![A-Za-z_])", re.IGNORECASE)


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """``fullcar ARGV`` in this process: (exit status, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_clear_error(code: int, err: str, *fragments: str) -> None:
    """Exit 2, one line on stderr naming the command, no traceback, and each fragment in it."""
    assert code == 2, err
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if line.strip()]  # a RuntimeWarning would be a second line
    assert len(lines) == 1 and lines[0].startswith("fullcar"), err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if the paper pipeline or the paper check starts: paths and values must be
    refused before any work."""
    import fullcar.derive.paper_check as paper_check
    import fullcar.paper.reproduce as paper

    def forbidden(*args, **kwargs):
        raise AssertionError("the command started its work before refusing its input")

    monkeypatch.setattr(paper, "reproduce", forbidden)
    monkeypatch.setattr(paper_check, "check_paper", forbidden)
