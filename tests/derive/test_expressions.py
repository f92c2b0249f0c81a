"""The spec expression parser builds exact SymPy trees and refuses everything else."""

import re

import pytest
import sympy as sp

from fullcar.derive.expressions import parse_expression
from fullcar.errors import InputError

B, L1 = sp.symbols("B L1", positive=True)
SYMBOLS = {"B": B, "L1": L1}


@pytest.mark.parametrize(
    "text, expected",
    [
        ("B/2", B / 2),
        ("-(L1 + 0.1)", -L1 - sp.Rational(1, 10)),
        ("2*B**2 - L1*B", 2 * B**2 - L1 * B),
        ("B**-1", 1 / B),
        ("-B/2", -B / 2),
        ("1.5e-1", sp.Rational(3, 20)),
        (0.25, sp.Rational(1, 4)),
        (3, sp.Integer(3)),
    ],
)
def test_arithmetic_is_parsed_exactly(text, expected):
    assert sp.simplify(parse_expression(text, SYMBOLS) - expected) == 0


@pytest.mark.parametrize(
    "text, message",
    [
        ("__import__('os').system('touch /tmp/pwned')", "not allowed"),
        ("B.__class__", "not allowed"),
        ("exp(B)", "unknown symbol 'exp'"),
        ("L1(B)", "function calls are not allowed"),
        ("B L1", "write '*' for products"),
        ("k9", "unknown symbol 'k9'"),
        ("B/0", "division by zero"),
        ("B**L1", "exponent must be a number literal"),
        ("10**100", "outside"),
        ("(B", "missing ')'"),
        ("", "empty expression"),
        ("B +", "ends too early"),
        ("lambda: 0", "not allowed"),
    ],
)
def test_hostile_and_malformed_expressions_are_refused(text, message):
    with pytest.raises(InputError, match=re.escape(message)):
        parse_expression(text, SYMBOLS)


def test_refused_expression_runs_nothing(tmp_path):
    target = tmp_path / "pwned"
    with pytest.raises(InputError):
        parse_expression(f"__import__('os').system('touch {target}')", SYMBOLS)
    assert not target.exists()


@pytest.mark.parametrize("value", [True, None, [1], {"a": 1}, float("nan"), float("inf")])
def test_wrong_types_are_refused(value):
    with pytest.raises(InputError):
        parse_expression(value, SYMBOLS)


def test_deep_nesting_and_long_input_are_refused():
    with pytest.raises(InputError, match="nesting"):
        parse_expression("(" * 60 + "B" + ")" * 60, SYMBOLS)
    with pytest.raises(InputError, match="longer than"):
        parse_expression("B+" * 300 + "B", SYMBOLS)


from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=400, deadline=None, derandomize=True)
@given(st.text(alphabet="BL1()+-*/. _'\"[]{}:;,=eE0123456789abcxyz\\\n", max_size=60))
def test_arbitrary_text_parses_or_is_refused_with_an_expression_error(text):
    """Fuzz: any string either parses to an expression in B and L1 or raises
    InputError; nothing else escapes (no SyntaxError, RecursionError, ...)."""
    try:
        expr = parse_expression(text, SYMBOLS)
    except InputError:
        return
    assert expr.free_symbols <= {B, L1}
