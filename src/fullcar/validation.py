"""Argument checks with messages that name the argument, the value and the rule.

One place for the checks every runtime function needs, so that bad input
fails at the API boundary with a :class:`~fullcar.errors.InputError` or
:class:`~fullcar.errors.ShapeError`, never deep inside NumPy.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from fullcar.errors import InputError, ParameterError, ShapeError

__all__ = ["positive", "non_negative", "finite", "finite_array", "check_matrix", "choice", "parameter_error",
           "range_problem", "read_toml"]


def finite(name: str, value: object) -> float:
    """``value`` as a float; it must be a finite real number."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name}: expected a real number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{name}: must be finite, got {value}")
    return value


def positive(name: str, value: object, unit: str = "") -> float:
    """``value`` as a float; it must be finite and > 0."""
    value = finite(name, value)
    if value <= 0:
        raise InputError(f"{name}: must be > 0{' ' + unit if unit else ''}, got {value}")
    return value


def non_negative(name: str, value: object, unit: str = "") -> float:
    """``value`` as a float; it must be finite and >= 0."""
    value = finite(name, value)
    if value < 0:
        raise InputError(f"{name}: must be >= 0{' ' + unit if unit else ''}, got {value}")
    return value


def finite_array(name: str, value: object, ndim: int | None = None) -> np.ndarray:
    """``value`` as a float array with only finite entries (and ``ndim`` dimensions if given)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected an array of real numbers, got {type(value).__name__}") from None
    if ndim is not None and array.ndim != ndim:
        raise ShapeError(f"{name}: expected {ndim}-D, got shape {array.shape}")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise InputError(f"{name}: must be finite, got {array.flat[bad[0]]} at flat index {bad[0]}")
    return array


def check_matrix(name: str, value: object, shape: tuple[int | None, ...]) -> np.ndarray:
    """A finite float array of ``shape`` (None matches any size): "A: expected (16, 16), got (16, 14)"."""
    array = finite_array(name, value)
    if array.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, array.shape)):
        wanted = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise ShapeError(f"{name}: expected {wanted}, got {array.shape}")
    return array


def choice(name: str, value: object, allowed: Sequence[str]) -> str:
    """``value`` must be one of ``allowed``."""
    if value not in allowed:
        raise InputError(f"{name}: must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value  # type: ignore[return-value]


def read_toml(path: str | Path, error: type, text: str | None = None) -> dict:
    """The TOML table in file ``path`` (or in ``text``); an unreadable file or bad
    syntax raises ``error(source, [reason])`` naming the file."""
    source = str(path) if path is not None else "<text>"
    try:
        return tomllib.loads(text if text is not None else Path(path).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise error(source, [f"cannot read: {exc}"]) from None


_RULES = {"positive": (np.greater, "> 0"), "non-negative": (np.greater_equal, ">= 0")}


def range_problem(name: str, value, unit: str, kind: str, value_range: str) -> str | None:
    """The problem with ``value`` (a float or a 1-D array of batch rows) for a
    parameter that must be ``value_range`` ("positive", "non-negative", "any"), or None."""
    if value_range not in _RULES:
        return None
    test, rule = _RULES[value_range]
    array = np.asarray(value, dtype=float)
    bad = np.flatnonzero(~test(array.reshape(-1), 0.0))
    if not bad.size:
        return None
    article = "an" if kind[:1] in "aeiou" else "a"
    if array.ndim == 0:
        return f"{name} = {float(array)} {unit}: {article} {kind} must be {rule}"
    shown = ", ".join(f"row {int(i)}: {array[i]:g}" for i in bad[:5]) + (", ..." if bad.size > 5 else "")
    return f"{name}: {article} {kind} must be {rule} {unit}; {bad.size} bad row(s) ({shown})"


def parameter_error(model: str, names, units, descriptions, params, batch: bool, kinds=None,
                    ranges=None) -> ParameterError:
    """The error for a parameter mapping a generated builder refused, naming every problem.

    Missing and unknown names, non-numbers, non-finite values, values outside
    the parameter's declared range (``ranges``: name → "positive",
    "non-negative" or "any"; the batch builders name the offending rows) and,
    for the batch builders, arrays that are not 1-D or differ in length.
    """
    if not hasattr(params, "keys"):
        return ParameterError(model, [f"params must be a mapping of name to value, got {type(params).__name__}"])
    problems = [f"{name}: missing ({descriptions[name]}, {units[name]})" for name in names if name not in params]
    problems += [f"{name!r}: unknown parameter (expected: {', '.join(names)})" for name in params if name not in names]
    lengths = {}
    for name in names:
        if name not in params:
            continue
        value = params[name]
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            problems.append(f"{name}: expected a number, got {type(value).__name__} {value!r}")
            continue
        if batch and array.ndim > 1:
            problems.append(f"{name}: expected a float or a 1-D array, got shape {array.shape}")
            continue
        if not batch and array.ndim != 0:
            problems.append(f"{name}: expected a float, got shape {array.shape} (use state_space_batch for arrays)")
            continue
        if array.ndim == 1:
            lengths[name] = array.shape[0]
        bad = np.flatnonzero(~np.isfinite(array))
        if bad.size:
            where = "" if array.ndim == 0 else f" at index {int(bad[0])}"
            problems.append(f"{name}: not finite ({array.flat[int(bad[0])]}{where})")
            continue
        if ranges is not None:
            problem = range_problem(name, array, units[name], (kinds or {}).get(name, "value"), ranges[name])
            if problem:
                problems.append(problem)
    if len(set(lengths.values())) > 1:
        problems.append("arrays of different lengths: " + ", ".join(f"{k}: {v}" for k, v in lengths.items()))
    if not problems:
        problems.append("values overflow to infinity when combined")
    return ParameterError(model, problems)
