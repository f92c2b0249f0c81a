"""Read ``|x|`` in docstrings as an absolute value, not as a reST substitution.

fullcar's docstrings write their formulas as plain text (``ω_n = |λ|``,
``a_w = (∫ |W|² S df)^½``), readable in ``help()`` and in an editor. To
docutils a pair of bars is a substitution reference, and an undefined one is
an error, which ``-W`` turns into a failed build. No docstring uses
substitutions, so this extension escapes the bars in prose before docutils
sees them. It leaves alone everything where a bar already means what it says:
inline literals and roles (````|x|````, ``:math:`|x|```), literal blocks and
directive bodies (``.. math::``, where ``\\|`` would be LaTeX's norm), doctest
lines and their output, line blocks and grid tables.
"""

from __future__ import annotations

import re

# Spans that docutils reads literally or hands to a role: keep their bars.
_LITERAL_SPAN = re.compile(r"(``.+?``|:[\w.:+-]+:`[^`]*`|`[^`]*`_{0,2})")


def escape_line(line: str) -> str:
    """``line`` with every bar outside literal spans escaped (``|`` → ``\\|``)."""
    parts = _LITERAL_SPAN.split(line)
    # re.split with one group alternates: prose, span, prose, span, ...
    return "".join(part if k % 2 else part.replace("|", r"\|") for k, part in enumerate(parts))


def escape_bars(lines: list[str]) -> list[str]:
    """The docstring ``lines`` (reST, after numpydoc) with the bars of plain-text formulas escaped."""
    out: list[str] = []
    block_indent: int | None = None   # inside a literal block or directive body indented beyond this
    in_doctest = False
    for line in lines:
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if block_indent is not None:
            if not stripped or indent > block_indent:
                out.append(line)
                continue
            block_indent = None
        if in_doctest:
            if stripped:
                out.append(line)
                continue
            in_doctest = False
        if stripped.startswith((">>>", "... ")):
            in_doctest = True
            out.append(line)
            continue
        if stripped.startswith(".. ") or (stripped.endswith("::") and not stripped.startswith(":")):
            block_indent = indent
            out.append(line if stripped.startswith(".. ") else escape_line(line))
            continue
        if stripped == "|" or stripped.startswith(("| ", "+-", "+=")):   # a line block or a grid table
            out.append(line)
            continue
        out.append(escape_line(line))
    return out


def _process(app, what, name, obj, options, lines: list[str]) -> None:
    lines[:] = escape_bars(lines)


def setup(app):
    # after numpydoc (priority 500), so that the lines are the final reST
    app.connect("autodoc-process-docstring", _process, priority=600)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
