"""Every row of the input-class × command table in docs/errors.md is what the CLI answers.

The table is read from the document itself, so the document cannot drift from
the program: each row's command line runs in-process, and its exit status,
error class (the FullcarError subclass the CLI printed) and message fragment
must be the row's.
"""

from __future__ import annotations

import os
import re
import shlex
from pathlib import Path

import pytest

import fullcar.cli as cli
from fullcar import files
from hardening_support import assert_clear_error, no_work  # noqa: F401 (fixture)

pytestmark = pytest.mark.slow  # the CLI end to end (or a subprocess) in every test

DOC = Path(__file__).resolve().parents[2] / "docs" / "errors.md"
ROW = re.compile(r"^\| (?P<kind>[^|]+) \| `(?P<argv>[^`]*)` \| (?P<exit>\d) \| (?P<error>\w+) \| `(?P<fragment>[^`]*)` \|$")


def table_rows() -> list[dict]:
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index("## Input classes × commands"):]
    return [m.groupdict() for line in section.splitlines() if (m := ROW.match(line))]


ROWS = table_rows()


def test_the_table_has_a_row_for_every_command():
    commands = {shlex.split(row["argv"].replace("{", "").replace("}", ""))[0] for row in ROWS}
    assert commands == {"road", "export", "modes", "paper", "check-paper", "generate"}
    assert len(ROWS) >= 50


@pytest.fixture
def places(tmp_path):
    (tmp_path / "dir").mkdir()
    (tmp_path / "file").write_text("x")
    os.mkfifo(tmp_path / "fifo.toml")  # .toml: generate takes it for a spec path
    with open(tmp_path / "huge", "wb") as handle:
        handle.truncate(files.MAX_INPUT_BYTES + 1)
    (tmp_path / "latin1").write_bytes("m1 = 40.0 # café".encode("latin-1"))
    return tmp_path


def expand(argv: str, places: Path) -> list[str]:
    counter = iter(range(1000))

    def toml(match):
        path = places / f"p{next(counter)}.toml"
        path.write_text(match.group(1).replace("\\n", "\n") + "\n", encoding="utf-8")
        return str(path)

    argv = re.sub(r"\{toml:(.*?)\}(?= |$)", toml, argv)
    for name in ("missing", "dir", "file", "fifo", "huge", "latin1"):
        file_name = {"missing": "no/such", "fifo": "fifo.toml"}.get(name, name)
        argv = argv.replace("{" + name + "}", str(places / file_name))
    parts = shlex.split(argv)
    if argv.endswith(" "):  # an empty last argument, as in `-o `
        parts.append("")
    return parts


@pytest.mark.parametrize("row", ROWS, ids=[f"{r['kind']}: {r['argv'][:40]}" for r in ROWS])
def test_row(row, places, capsys, monkeypatch, no_work):
    raised = []
    real_one_line = cli.one_line
    monkeypatch.setattr(cli, "one_line", lambda exc: raised.append(type(exc).__name__) or real_one_line(exc))
    code = cli.main(expand(row["argv"], places))
    _, err = capsys.readouterr()
    assert code == int(row["exit"]), err
    assert_clear_error(code, err, row["fragment"])
    assert raised == [row["error"]], err
