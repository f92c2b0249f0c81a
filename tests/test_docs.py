"""The documentation a newcomer reads works: the Sphinx site builds with -W and
every code block of the README runs (python) or names real commands (sh)."""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from fullcar.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def readme_blocks(language: str) -> list[tuple[str, int, str]]:
    """(section heading, line number, code) of every ```language block of the README."""
    text = README.read_text(encoding="utf-8")
    blocks = []
    for match in FENCE.finditer(text):
        if match.group(1) != language:
            continue
        before = text[: match.start()]
        headings = re.findall(r"^#+ (.+)$", before, re.M)
        blocks.append((headings[-1] if headings else "", before.count("\n") + 1, match.group(2)))
    return blocks


def fullcar_help(*command: str) -> str:
    """What `fullcar [COMMAND] --help` prints, run in this process by fullcar.cli.main."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([*command, "--help"])
    assert code == 0, err.getvalue()
    return out.getvalue()


def cli_commands() -> set[str]:
    """The subcommands `fullcar --help` lists (its {a,b,...} choice list)."""
    usage = fullcar_help()
    choices = re.search(r"\{([a-z0-9,-]+)\}", usage)
    assert choices, f"no command list in `fullcar --help`:\n{usage}"
    return set(choices.group(1).split(","))


# -- the Sphinx site -------------------------------------------------------------

@pytest.mark.slow
def test_sphinx_site_builds_with_warnings_as_errors(tmp_path):
    """`sphinx-build -W -b html docs OUT` succeeds (any warning fails it: broken
    markup, unresolved page links, autodoc import errors), and the pages a
    reader starts from exist, with the API pages holding autodoc's entries."""
    pytest.importorskip("sphinx", reason="sphinx is not installed (pip install -e '.[docs]')")
    out = tmp_path / "html"
    result = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-j", "auto", "-b", "html",
                             str(ROOT / "docs"), str(out)], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, f"sphinx-build -W failed:\n{result.stderr[-6000:]}"
    pages = ["index", "getting-started", "theory/derivation", "theory/road", "theory/control", "theory/comfort",
             "models", "road", "control", "paper-errata", "paper-reproduction", "parameters", "performance", "analysis",
             "errors", "paper-check",
             "api/index", "api/vehicle", "api/design", "api/generated"]
    missing = [page for page in pages if not (out / f"{page}.html").is_file()]
    assert not missing, f"pages not built: {missing}"
    # autodoc ran: the objects carry their full names as anchors
    for page, anchor in [("api/vehicle", "fullcar.vehicle.Vehicle"), ("api/design", "fullcar.design.design"),
                         ("api/design", "fullcar.design.Controller"), ("api/generated", "fullcar.generated.full8.state_space"),
                         ("api/errors", "fullcar.errors.FullcarError")]:
        assert f'id="{anchor}"' in (out / f"{page}.html").read_text(encoding="utf-8"), f"{anchor} not in {page}"


def test_docstring_bars_are_escaped_outside_literals():
    """docs/_ext/plaintext_pipes: |x| in prose becomes \\|x\\| (an absolute value for
    docutils), while inline literals, math roles, directive bodies and doctests keep it."""
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        from plaintext_pipes import escape_bars
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    lines = ["ω_n = |λ|, ``|x|`` and :math:`|y|`", "", ".. math::", "", "   \\|a\\| = |b|", "",
             ">>> abs(-1)  # |x|", "1", "", "| a line block", "|H| (F, ny, nu)"]
    assert escape_bars(lines) == ["ω_n = \\|λ\\|, ``|x|`` and :math:`|y|`", "", ".. math::", "", "   \\|a\\| = |b|", "",
                                  ">>> abs(-1)  # |x|", "1", "", "| a line block", "\\|H\\| (F, ny, nu)"]


# -- the README's code blocks ------------------------------------------------------

PYTHON_BLOCKS = readme_blocks("python")


@pytest.mark.slow
@pytest.mark.parametrize("heading, line, code", [pytest.param(*block, id=f"line{block[1]}") for block in PYTHON_BLOCKS])
def test_readme_python_block_runs(heading, line, code):
    """Each ```python block of the README runs on its own, in a fresh interpreter
    started in the repository root, as a reader would paste it."""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 0, f"README line {line} ({heading}) failed:\n{result.stderr[-3000:]}"


def test_readme_has_python_blocks():
    """Guards the parametrised test above against a README the parser reads as empty."""
    assert len(PYTHON_BLOCKS) >= 2


def fullcar_invocations(code: str) -> list[list[str]]:
    """The argument lists of every `fullcar ...` (or `.venv/bin/fullcar ...`) in a shell block."""
    calls = []
    for line in code.splitlines():
        for command in re.split(r"&&|\|\||;|\|", line):
            words = shlex.split(command, comments=True)
            if words and Path(words[0]).name == "fullcar":
                calls.append(words[1:])
    return calls


def test_readme_shell_blocks_name_existing_commands_and_options():
    """Every `fullcar CMD --opt` in a ```sh block names a command of `fullcar --help`
    and options of `fullcar CMD --help`; every pip extra `.[x]` exists in pyproject.toml."""
    commands = cli_commands()
    extras = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])
    blocks = readme_blocks("sh")
    assert blocks, "the README has no ```sh block"
    problems, calls = [], 0
    for heading, line, code in blocks:
        for extra in re.findall(r"\.\[([\w,-]+)\]", code):
            problems += [f"line {line}: extra {e!r} not in pyproject ({sorted(extras)})"
                         for e in extra.split(",") if e not in extras]
        for args in fullcar_invocations(code):
            calls += 1
            if not args or args[0] not in commands:
                problems.append(f"line {line}: `fullcar {' '.join(args)}` is not a command ({sorted(commands)})")
                continue
            options = [a.split("=")[0] for a in args[1:] if a.startswith("-")]
            if options:
                usage = fullcar_help(args[0])
                # Whole flags only: --coherence must not pass because --coherence-form exists.
                problems += [f"line {line}: `fullcar {args[0]}` has no option {o}" for o in options
                             if not re.search(rf"(?<![\w-]){re.escape(o)}(?![\w-])", usage)]
    assert calls, "no fullcar command in the README's sh blocks"
    assert not problems, "\n".join(problems)


def readme_command_list() -> set[str]:
    """The commands of the README's command reference (list items "- `fullcar CMD ...`")."""
    return set(re.findall(r"^- `fullcar ([a-z-]+)", README.read_text(encoding="utf-8"), re.M))


def test_readme_command_list_names_only_existing_commands():
    named = readme_command_list()
    assert named and named <= cli_commands(), f"not commands: {sorted(named - cli_commands())}"


def test_readme_command_list_covers_every_command():
    """Every command `fullcar --help` lists has its entry in the README."""
    missing = cli_commands() - readme_command_list()
    assert not missing, f"commands the README does not list: {sorted(missing)}"
