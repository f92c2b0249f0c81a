"""Spec text into generated source, only ever as a quoted literal.

Everything a spec author writes (titles, descriptions, names, file paths)
reaches a generated module through one of these functions, so no spec can
close a string, a docstring or a comment and add code of its own.
"""

from __future__ import annotations

import math

__all__ = ["literal", "docstring_text", "comment_text"]


def literal(value) -> str:
    """Python source for ``value``: str, bool, None, int, float, or tuples/lists/dicts of them.

    Strings use :func:`repr`, which always yields a literal that evaluates
    back to the same string (quotes, backslashes, newlines and non-printable
    characters escaped). Lists become tuples so the module's data is read-only.
    """
    if value is None or isinstance(value, bool):
        return repr(value)
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, int):
        return repr(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"cannot write a non-finite float {value!r} as a literal")
        return repr(value)
    if isinstance(value, (tuple, list)):
        items = ", ".join(literal(v) for v in value)
        return f"({items},)" if len(value) == 1 else f"({items})"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{literal(k)}: {literal(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no literal for {type(value).__name__}")


def _escape(ch: str) -> str:
    code = ord(ch)
    if code < 0x100:
        return f"\\x{code:02x}"
    if code < 0x10000:
        return f"\\u{code:04x}"
    return f"\\U{code:08x}"


def docstring_text(text: str) -> str:
    """``text`` made safe inside a non-raw ``\"\"\"…\"\"\"`` docstring: it reads back as ``text``.

    Backslashes and every double quote are escaped (so no run of three can
    close the docstring), and so is any character that is not printable
    (other than newline), e.g. a carriage return the tokenizer would rewrite.
    """
    out = []
    for ch in text:
        if ch == "\\":
            out.append("\\\\")
        elif ch == '"':
            out.append('\\"')
        elif ch == "\n" or ch.isprintable():
            out.append(ch)
        else:
            out.append(_escape(ch))
    return "".join(out)


def comment_text(text: str) -> str:
    """``text`` for a ``#`` comment: one line, non-printable characters escaped."""
    return "".join(ch if ch.isprintable() else _escape(ch) for ch in text)
