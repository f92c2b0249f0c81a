"""Read the LaTeX subset of printed equations of motion into SymPy.

The printed equations use single-letter or Greek (``\\theta``) symbols with
subscripts (``k_1``, ``y_{01}``), ``\\dot{}``/``\\ddot{}``, implicit multiplication, ``/``, ``^``,
parentheses and square brackets, and one ``=``; the equation number
(``\\quad (1)`` or ``\\tag{5}``) is dropped. Like the spec parser this builds
the SymPy tree itself and never evaluates text.

Symbol names follow the term names of ``fullcar check-paper``: ``y_1`` is
``y1``, ``\\dot{y}_{01}`` is ``y01_dot``, ``\\ddot{y}_5`` is ``y5_ddot``,
``\\dot{\\theta}`` is ``theta_dot``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import sympy as sp

from fullcar.errors import InputError

__all__ = ["read_equation", "MAX_EQUATION_CHARS", "MAX_EXPONENT", "MAX_TERMS"]

#: Limits that keep reading bounded whatever the input: the length of one
#: equation (Li & Chen's longest is about 900 characters), the size of an
#: exponent, and the number of terms the equation can expand to (an upper
#: bound counted before SymPy expands it: (a + b)^n counts 2^n).
MAX_EQUATION_CHARS = 4000
MAX_EXPONENT = 64
MAX_TERMS = 10_000
#: The largest number (in bits) a power of a printed number may reach.
_MAX_POWER_BITS = 1024


def _error(shown: str, reason: str, column: int) -> InputError:
    """The error at 1-based ``column``, quoting the equation ``shown`` around it."""
    return InputError(f"{reason} at column {column}; near {shown[max(column - 30, 0):column + 10]!r}")


_EQUATION_NUMBER = re.compile(r"\s*(\\quad\s*\(\d+\)|\\tag\{\d+\})\s*$")
_GREEK = (r"\\(?:alpha|beta|gamma|delta|epsilon|varepsilon|zeta|eta|theta|vartheta|iota|kappa|lambda|mu|nu|xi"
          r"|pi|rho|sigma|tau|upsilon|phi|varphi|chi|psi|omega)(?![A-Za-z])")
_TOKEN = re.compile(
    r"""
    (?P<space>\s+)
  | (?P<dotted>\\(?P<dots>ddot|dot)\{(?P<dbase>[A-Za-z]|GREEK)\}(?:_(?:\{(?P<dsub1>\w+)\}|(?P<dsub2>\w)))?)
  | (?P<symbol>(?P<base>[A-Za-z]|GREEK)(?:_(?:\{(?P<sub1>\w+)\}|(?P<sub2>\w)))?)
  | (?P<frac>\\frac)
  | (?P<sizing>\\left|\\right)
  | (?P<number>\d+)
  | (?P<op>[-+/^=()\[\]{}])
    """.replace("GREEK", _GREEK),
    re.VERBOSE | re.ASCII,
)


def _tokens(text: str, shown: str) -> list[tuple[str, str, int]]:
    out = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise _error(shown, f"cannot read {text[pos:pos + 12]!r}", pos + 1)
        kind = m.lastgroup
        col = pos + 1
        if m.group("dotted"):
            sub = m.group("dsub1") or m.group("dsub2") or ""
            suffix = "_ddot" if m.group("dots") == "ddot" else "_dot"
            out.append(("name", m.group("dbase").lstrip("\\") + sub + suffix, col))
        elif m.group("symbol"):
            sub = m.group("sub1") or m.group("sub2") or ""
            out.append(("name", m.group("base").lstrip("\\") + sub, col))
        elif kind == "frac":
            out.append(("frac", "\\frac", col))
        elif kind == "number":
            out.append(("number", m.group(), col))
        elif kind == "op":
            out.append(("op", m.group(), col))
        pos = m.end()
    out.append(("end", "", len(text) + 1))
    return out


_CLOSING = {"(": ")", "[": "]", "{": "}"}


class _Reader:
    """expr := sign? term (('+'|'-') term)* ; term := factor (('/')? factor)* ;
    factor := primary ('^' primary)? ;
    primary := name | number | bracketed expr | '\\frac' primary primary.
    ``\\left`` and ``\\right`` are ignored."""

    def __init__(self, text: str, symbols: Mapping[str, sp.Symbol], shown: str):
        self.shown = shown  # the equation as given, for messages
        self.tokens = _tokens(text, shown)
        self.i = 0
        self.symbols = symbols

    def peek(self):
        return self.tokens[self.i]

    def take(self):
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def expr(self) -> sp.Expr:
        result = sp.Integer(0)
        sign = 1
        if self.peek()[1] in "+-" and self.peek()[0] == "op":
            sign = -1 if self.take()[1] == "-" else 1
        result += sign * self.term()
        while self.peek()[0] == "op" and self.peek()[1] in ("+", "-"):
            sign = -1 if self.take()[1] == "-" else 1
            result += sign * self.term()
        return result

    def _starts_primary(self) -> bool:
        kind, text, _ = self.peek()
        return kind in ("name", "number") or (kind == "op" and text in _CLOSING)

    def divide(self, numerator: sp.Expr, col: int, denominator: sp.Expr) -> sp.Expr:
        if sp.expand(denominator) == 0:
            raise _error(self.shown, "division by zero", col)
        return numerator / denominator

    def term(self) -> sp.Expr:
        result = self.factor()
        while True:
            kind, text, _ = self.peek()
            if kind == "op" and text == "/":
                self.take()
                col = self.peek()[2]
                result = self.divide(result, col, self.factor())
            elif self._starts_primary():
                result = result * self.factor()
            else:
                return result

    def factor(self) -> sp.Expr:
        base = self.primary()
        if self.peek()[1] == "^":
            self.take()
            col = self.peek()[2]
            exponent = self.primary()
            if not (exponent.is_Integer and abs(exponent) <= MAX_EXPONENT):
                raise _error(self.shown, f"the exponent {exponent} is not an integer from {-MAX_EXPONENT} to "
                                         f"{MAX_EXPONENT}", col)
            if exponent < 0 and sp.expand(base) == 0:
                raise _error(self.shown, "division by zero", col)
            if base.is_Rational and max(abs(base.p), base.q).bit_length() * abs(exponent) > _MAX_POWER_BITS:
                raise _error(self.shown, f"the power of a number exceeds {_MAX_POWER_BITS} bits", col)
            base = base ** exponent
        return base

    def primary(self) -> sp.Expr:
        kind, text, col = self.take()
        if kind == "number":
            return sp.Integer(text)
        if kind == "frac":
            numerator = self.primary()
            col = self.peek()[2]
            return self.divide(numerator, col, self.primary())
        if kind == "name":
            if text not in self.symbols:
                raise _error(self.shown, f"unknown symbol {text!r}", col)
            return self.symbols[text]
        if kind == "op" and text in _CLOSING:
            inner = self.expr()
            kind2, text2, col2 = self.take()
            if text2 != _CLOSING[text]:
                found = repr(text2) if text2 else "the end"
                raise _error(self.shown, f"unbalanced {text!r} opened at column {col}: found {found}", col2)
            return inner
        found = repr(text) if text else "the end"
        raise _error(self.shown, f"expected a symbol, number or bracket, found {found}", col)


def read_equation(latex: str, symbols: Mapping[str, sp.Symbol]) -> sp.Expr:
    """Read ``lhs = rhs`` and return ``lhs - rhs``, expanded.

    Parameters
    ----------
    latex : str
        One printed equation; a trailing ``\\quad (n)`` or ``\\tag{n}`` is ignored.
    symbols : mapping of str to sympy.Symbol
        Every name the equation may use (``k1``, ``y01_dot``, …).

    Raises
    ------
    InputError
        On an unknown symbol, an unbalanced bracket, a division by zero, an
        exponent that is not an integer within :data:`MAX_EXPONENT`, or
        anything else unreadable, naming the column and quoting the text
        around it; on an equation longer than :data:`MAX_EQUATION_CHARS` or
        one that would expand to more than :data:`MAX_TERMS` terms.
    """
    if len(latex) > MAX_EQUATION_CHARS:
        raise InputError(f"the equation has {len(latex)} characters, more than the {MAX_EQUATION_CHARS} allowed")
    body = _EQUATION_NUMBER.sub("", latex)
    reader = _Reader(body, symbols, latex)
    lhs = reader.expr()
    kind, text, col = reader.take()
    if text != "=":
        if text in (")", "]", "}"):
            raise _error(latex, f"closing {text!r} was never opened", col)
        raise _error(latex, f"expected '=', found {text!r}" if text else "no '=' in the equation", col)
    rhs = reader.expr()
    kind, text, col = reader.take()
    if kind != "end":
        if text in (")", "]", "}"):
            raise _error(latex, f"closing {text!r} was never opened", col)
        raise _error(latex, f"unexpected {text!r}", col)
    if _terms_bound(lhs - rhs) > MAX_TERMS:
        raise InputError(f"the equation would expand to more than {MAX_TERMS} terms (a power of a sum counts "
                         "its terms to that power)")
    return sp.expand(lhs - rhs)


def _terms_bound(expr: sp.Expr) -> int:
    """An upper bound on the number of terms of ``sp.expand(expr)``, capped just above :data:`MAX_TERMS`."""
    cap = MAX_TERMS + 1
    if expr.is_Add:
        return min(cap, sum(_terms_bound(a) for a in expr.args))
    if expr.is_Mul:
        count = 1
        for a in expr.args:
            count = min(cap, count * _terms_bound(a))
        return count
    if expr.is_Pow and expr.exp.is_Integer:
        base = _terms_bound(expr.base)
        return 1 if base == 1 else min(cap, base ** min(abs(int(expr.exp)), cap.bit_length()))
    return 1
