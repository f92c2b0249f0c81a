"""Safe arithmetic parser: spec strings to SymPy expressions, without ``eval``.

A spec expression may contain only declared symbol names, decimal numbers,
``+ - * / **`` and parentheses. Nothing is ever handed to ``eval``,
``sympify`` or ``parse_expr``: the string is tokenised here and the SymPy tree
is built node by node, so an expression like ``__import__('os').system('x')``
is refused at its first illegal character and runs nothing.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

from fullcar.errors import InputError

__all__ = ["parse_expression", "MAX_LENGTH", "MAX_DEPTH", "MAX_EXPONENT", "MAX_DIGITS", "MAX_LITERAL_EXPONENT",
           "MAX_TERMS"]

#: Longest expression accepted, in characters. Spec expressions are short
#: geometry terms; a long one is a mistake or an attack.
MAX_LENGTH = 400
#: Deepest nesting of parentheses and unary signs accepted.
MAX_DEPTH = 40
#: Largest absolute exponent accepted after ``**`` (a numeric literal only),
#: so that ``10**10**10`` cannot exhaust memory.
MAX_EXPONENT = 8

#: Most significant digits in a number literal, and the largest power of ten
#: it may carry (``1e30``): checked on the text, before any conversion, so that
#: ``1e999999999`` is refused instead of building a billion-digit integer.
MAX_DIGITS = 30
MAX_LITERAL_EXPONENT = 30
#: Most terms an expression may expand to (bounded before expanding), so that
#: ``(((a+b)**8+a)**8+a)**8`` is refused instead of exhausting memory.
MAX_TERMS = 2000

_TOKEN = re.compile(
    r"""
    (?P<space>\s+)
  | (?P<number>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z][A-Za-z0-9_]*)
  | (?P<op>\*\*|[-+*/()])
    """,
    re.VERBOSE | re.ASCII,  # \d and \s: ASCII only, no Bengali or Arabic-Indic digits
)
_LITERAL = re.compile(r"(?P<mantissa>[0-9.]+)(?:[eE](?P<exponent>[+-]?[0-9]+))?\Z", re.ASCII)


def _error(text: str, column: int, reason: str) -> InputError:
    """The error for expression ``text``, pointing at 1-based ``column`` (0: the expression as a whole)."""
    where = f" at column {column}" if column else ""
    return InputError(f"{reason}{where} in expression {text!r}")


def _number(text: str, column: int, source: str) -> sp.Rational:
    """The exact value of a number literal, refused beyond MAX_DIGITS / MAX_LITERAL_EXPONENT."""
    match = _LITERAL.match(text)
    if match is None:
        raise _error(source, column, f"{text!r} is not a decimal number")
    digits = match.group("mantissa").replace(".", "").lstrip("0")
    if len(digits) > MAX_DIGITS:
        raise _error(source, column, f"number {text[:20]}... has more than {MAX_DIGITS} digits")
    exponent = match.group("exponent")
    if exponent is not None and (len(exponent.lstrip("+-")) > 3 or abs(int(exponent)) > MAX_LITERAL_EXPONENT):
        raise _error(source, column, f"exponent of {text[:40]!r} is outside "
                                     f"[-{MAX_LITERAL_EXPONENT}, {MAX_LITERAL_EXPONENT}]")
    return sp.Rational(text)


def _terms(expr: sp.Expr) -> int:
    """An upper bound on the number of terms of ``expand(expr)``, capped just above MAX_TERMS."""
    if expr.is_Add:
        return min(sum(_terms(a) for a in expr.args), MAX_TERMS + 1)
    if expr.is_Mul:
        total = 1
        for a in expr.args:
            total = min(total * _terms(a), MAX_TERMS + 1)
        return total
    if expr.is_Pow and expr.exp.is_Integer:
        base = _terms(expr.base)
        return min(base ** min(abs(int(expr.exp)), 64), MAX_TERMS + 1) if base > 1 else 1
    return 1


@dataclass(frozen=True)
class _Token:
    kind: str  # "number", "name", "op" or "end"
    text: str
    column: int  # 1-based


def _tokenise(text: str) -> list[_Token]:
    tokens: list[_Token] = []
    pos = 0
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            raise _error(
                text,
                pos + 1,
                f"character {text[pos]!r} is not allowed (allowed: declared names, "
                "numbers, + - * / ** and parentheses)",
            )
        kind = match.lastgroup
        if kind != "space":
            tokens.append(_Token(kind, match.group(), pos + 1))
        pos = match.end()
    tokens.append(_Token("end", "", len(text) + 1))
    return tokens


class _Parser:
    """Recursive descent over the grammar::

        expr  := term (('+' | '-') term)*
        term  := unary (('*' | '/') unary)*
        unary := ('+' | '-') unary | power
        power := atom ('**' exponent)?
        atom  := number | name | '(' expr ')'
        exponent := ('+' | '-')? number
    """

    def __init__(self, text: str, symbols: Mapping[str, sp.Symbol]):
        self.text = text
        self.symbols = symbols
        self.tokens = _tokenise(text)
        self.index = 0
        self.depth = 0

    def _peek(self) -> _Token:
        return self.tokens[self.index]

    def _take(self) -> _Token:
        token = self.tokens[self.index]
        self.index += 1
        return token

    def _fail(self, token: _Token, reason: str) -> InputError:
        return _error(self.text, token.column, reason)

    def parse(self) -> sp.Expr:
        if self._peek().kind == "end":
            raise _error(self.text, 0, "empty expression")
        result = self._expr()
        token = self._peek()
        if token.kind != "end":
            if token.text == "(" or token.kind in ("name", "number"):
                raise self._fail(
                    token,
                    f"unexpected {token.text!r}: write '*' for products; "
                    "function calls are not allowed",
                )
            raise self._fail(token, f"unexpected {token.text!r}")
        return result

    def _enter(self, token: _Token) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self._fail(token, f"nesting deeper than {MAX_DEPTH} levels")

    def _expr(self) -> sp.Expr:
        result = self._term()
        while self._peek().text in ("+", "-"):
            op = self._take().text
            rhs = self._term()
            result = result + rhs if op == "+" else result - rhs
        return result

    def _term(self) -> sp.Expr:
        result = self._unary()
        while self._peek().text in ("*", "/"):
            op = self._take()
            rhs = self._unary()
            if op.text == "/":
                if rhs == 0:
                    raise self._fail(op, "division by zero")
                result = result / rhs
            else:
                result = result * rhs
        return result

    def _unary(self) -> sp.Expr:
        token = self._peek()
        if token.text in ("+", "-"):
            self._take()
            self._enter(token)
            operand = self._unary()
            self.depth -= 1
            return -operand if token.text == "-" else operand
        return self._power()

    def _power(self) -> sp.Expr:
        base = self._atom()
        if self._peek().text == "**":
            self._take()
            sign = 1
            if self._peek().text in ("+", "-"):
                sign = -1 if self._take().text == "-" else 1
            token = self._take()
            if token.kind != "number":
                raise self._fail(token, "an exponent must be a number literal")
            exponent = sign * _number(token.text, token.column, self.text)
            if not exponent.is_Integer:
                raise self._fail(token, f"exponent {exponent} is not an integer (roots are not allowed)")
            if abs(exponent) > MAX_EXPONENT:
                raise self._fail(
                    token, f"exponent {exponent} is outside [-{MAX_EXPONENT}, {MAX_EXPONENT}]"
                )
            if base == 0 and exponent < 0:
                raise self._fail(token, "zero raised to a negative power")
            return base**exponent
        return base

    def _atom(self) -> sp.Expr:
        token = self._take()
        if token.kind == "number":
            return _number(token.text, token.column, self.text)
        if token.kind == "name":
            symbol = self.symbols.get(token.text)
            if symbol is None:
                known = ", ".join(sorted(self.symbols)) or "none"
                raise self._fail(
                    token, f"unknown symbol {token.text!r} (declared: {known})"
                )
            if self._peek().text == "(":
                raise self._fail(self._peek(), "function calls are not allowed")
            return symbol
        if token.text == "(":
            self._enter(token)
            inner = self._expr()
            closing = self._take()
            if closing.text != ")":
                raise self._fail(closing, "missing ')'")
            self.depth -= 1
            return inner
        if token.kind == "end":
            raise self._fail(token, "expression ends too early")
        raise self._fail(token, f"unexpected {token.text!r}")


def parse_expression(text: object, symbols: Mapping[str, sp.Symbol]) -> sp.Expr:
    """Parse a spec expression into a SymPy expression.

    Parameters
    ----------
    text : str, int or float
        The expression, e.g. ``"B/2"`` or ``"-(L1 + 0.1)"``. An int or float is
        taken as that number (exactly: ``0.1`` becomes ``1/10``).
    symbols : mapping of str to sympy.Symbol
        The only names the expression may use.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    InputError
        On anything outside the grammar, an unknown name, a call, a division
        by zero or an expression longer than :data:`MAX_LENGTH`.
    """
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise _error(
            repr(text), 0, f"expected a string or a number, got {type(text).__name__}"
        )
    if isinstance(text, (int, float)):
        if text != text or text in (float("inf"), float("-inf")):
            raise _error(repr(text), 0, "number is not finite")
        return _number(repr(abs(text)), 0, repr(text)) * (-1 if text < 0 else 1)
    if len(text) > MAX_LENGTH:
        raise _error(
            text[:40] + "...", 0, f"expression longer than {MAX_LENGTH} characters"
        )
    parsed = _Parser(text, symbols).parse()
    if _terms(parsed) > MAX_TERMS:
        raise _error(text, 0, f"expands to more than {MAX_TERMS} terms")
    return sp.expand(parsed)
