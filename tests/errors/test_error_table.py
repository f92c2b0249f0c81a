"""Every row of the tables of cases in docs/errors.md is what fullcar answers.

The tables are read from the document itself, so the document cannot drift
from the program: each row's command line runs in-process, and its exit
status, error class (the FullcarError subclass the CLI printed) and message
fragment must be the row's; each row of the Python API table is evaluated,
and the error it raises must be the row's class with the row's fragment.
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


API_ROW = re.compile(r"^\| (?P<kind>[^|]+) \| `(?P<call>[^`]*)` \| (?P<error>\w+) \| `(?P<fragment>[^`]*)` \|$")


def table_rows(heading: str = "## Input classes × commands", row: re.Pattern = ROW) -> list[dict]:
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index(heading):]
    section = section[: section.find("\n## ", 1) if "\n## " in section[1:] else None]
    return [m.groupdict() for line in section.splitlines() if (m := row.match(line))]


ROWS = table_rows()
API_ROWS = table_rows("## Python API cases", API_ROW)


def test_the_table_has_a_row_for_every_command():
    commands = {shlex.split(row["argv"].replace("{", "").replace("}", ""))[0] for row in ROWS}
    assert commands == {"road", "export", "modes", "paper", "check-paper", "generate", "simulate", "design",
                        "compare"}
    assert len(ROWS) >= 70 and len(API_ROWS) >= 15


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


def api_namespace() -> dict:
    import numpy as np

    import fullcar
    from fullcar.design import static_controller
    from fullcar.road import RoadSpectrum
    from fullcar.vehicle import Vehicle

    names = {name: getattr(fullcar, name) for name in fullcar.__all__ if name != "__version__"}
    car = Vehicle("quarter2")
    return {**names, "fullcar": fullcar, "np": np, "car": car, "road": RoadSpectrum.from_class("C"),
            "ride": fullcar.Scheme("ride", {"z_s_ddot": 1.0}, 1000.0), "design": fullcar.design.design,
            "skyhook": static_controller(car, [[0.0, 0.0, 2000.0, 0.0]])}


@pytest.mark.parametrize("row", API_ROWS, ids=[row["kind"] for row in API_ROWS])
def test_api_row(row):
    import matplotlib

    matplotlib.use("Agg")
    from fullcar import errors

    with pytest.raises(getattr(errors, row["error"])) as info:
        eval(row["call"], api_namespace())  # noqa: S307 - the document's own rows
    assert type(info.value).__name__ == row["error"]
    assert row["fragment"] in str(info.value)
