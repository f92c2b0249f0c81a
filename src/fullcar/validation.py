"""Argument checks with messages that name the argument, the value and the rule.

One place for the checks every runtime function needs, so that bad input
fails at the API boundary with an :class:`~fullcar.errors.InputError` (or an
:class:`~fullcar.errors.ArgumentTypeError` for a wrong type), never deep inside NumPy.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fullcar.errors import ArgumentTypeError, InputError, NumericalError

__all__ = ["positive", "non_negative", "finite", "finite_array", "check_matrix", "choice", "parameter_error",
           "range_problem", "in_range", "integer", "seed", "weights_mapping", "MAX_WEIGHT", "SPEED_RANGE", "speed",
           "contact_positions", "finite_matrices", "PARAMETER_PROBLEMS", "names_problem",
           "MAX_TIME_SAMPLES", "time_samples", "frequencies",
           "MAX_SPREAD", "time_scales", "instance"]

#: Vehicle speeds accepted, m/s (0.36 to 360 km/h): below, the road's spectrum
#: leaves any vehicle frequency band; above, no road vehicle drives.
SPEED_RANGE = (0.1, 100.0)

#: Most samples (duration × rate × realisations) a time simulation may ask for: the 8-DOF car's ride at
#: 1,000,000 samples (2000 s at 500 Hz) took 93 s and 2.1 GB of memory and wrote 214 MB of CSV.
MAX_TIME_SAMPLES = 1_000_000

#: Largest ‖A‖₁ / min |λ| of a model accepted. An eigenvalue of A is computed with an
#: absolute error of about eps·‖A‖, so beyond 1e10 the slowest mode keeps fewer
#: than 6 correct digits, and its shape (hence its name) none.
MAX_SPREAD = 1e10

#: Largest LQ weight accepted (any unit): beyond it the Riccati equation's
#: terms differ by more than double precision can carry.
MAX_WEIGHT = 1e30
#: The heading of the error listing a parameter set's problems (:meth:`~fullcar.errors.FullcarError.from_problems`).
PARAMETER_PROBLEMS = "problem(s) with the parameters"


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:40] + f"... ({len(text)} characters)"


def finite(name: str, value: object) -> float:
    """``value`` as a float; it must be a finite real number.

    Parameters
    ----------
    name : str
        The argument's name, first in the message.
    value : object
        An int, float or NumPy scalar (not a bool).

    Returns
    -------
    float
        ``value`` as a Python float.

    Raises
    ------
    ArgumentTypeError
        Not a real number.
    InputError
        NaN, infinite, or an integer beyond the float range.

    Examples
    --------
    >>> from fullcar.validation import finite
    >>> finite("mass", 1500)
    1500.0
    >>> finite("mass", float("nan"))
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: mass: must be finite, got nan
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ArgumentTypeError(f"{name}: expected a real number, got {type(value).__name__} {_short(value)}")
    try:
        value = float(value)
    except OverflowError:
        raise InputError(f"{name}: {_short(value)} is beyond the float range (±1.8e308)") from None
    if not math.isfinite(value):
        raise InputError(f"{name}: must be finite, got {value}")
    return value


def positive(name: str, value: object, unit: str = "") -> float:
    """``value`` as a float; it must be finite and > 0.

    Parameters
    ----------
    name, value
        As in :func:`finite`.
    unit : str
        Its SI unit, for the message.

    Returns
    -------
    float
        ``value`` as a Python float, known to be > 0.

    Examples
    --------
    >>> from fullcar.validation import positive
    >>> positive("speed", 20, "m/s")
    20.0
    >>> positive("speed", 0.0, "m/s")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: speed: must be > 0 m/s, got 0.0
    """
    return _signed(name, value, unit, strict=True)


def non_negative(name: str, value: object, unit: str = "") -> float:
    """``value`` as a float; it must be finite and >= 0: :func:`positive` with zero allowed.

    Parameters
    ----------
    name, value, unit
        As in :func:`positive`.

    Returns
    -------
    float
        ``value`` as a Python float (0.0 allowed).

    Examples
    --------
    >>> from fullcar.validation import non_negative
    >>> non_negative("time_constant", 0, "s")
    0.0
    >>> non_negative("time_constant", -0.005, "s")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: time_constant: must be >= 0 s, got -0.005
    """
    return _signed(name, value, unit, strict=False)


def _signed(name: str, value: object, unit: str, strict: bool) -> float:
    value = finite(name, value)
    if value < 0 or (strict and value == 0):
        raise InputError(f"{name}: must be {'>' if strict else '>='} 0{' ' + unit if unit else ''}, got {value}")
    return value


def speed(name: str, value: object) -> float:
    """A vehicle speed in m/s, within :data:`SPEED_RANGE`.

    Parameters
    ----------
    name, value
        As in :func:`finite`: the value is the speed in m/s.

    Returns
    -------
    float
        The speed, m/s.

    Examples
    --------
    >>> from fullcar.validation import speed
    >>> speed("speed", 72 / 3.6)
    20.0
    >>> speed("speed", 200.0)
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: speed: must be between 0.1 and 100 m/s (0.36 to 360 km/h), got 200 m/s
    """
    value = positive(name, value, "m/s")
    low, high = SPEED_RANGE
    if not low <= value <= high:
        raise InputError(f"{name}: must be between {low:g} and {high:g} m/s ({low * 3.6:g} to {high * 3.6:g} km/h), "
                         f"got {value:g} m/s")
    return value


def in_range(name: str, value: object, low: float, high: float, unit: str = "", *, low_open: bool = False) -> float:
    """``value`` as a float in [low, high] (``low_open``: (low, high]), naming the range and unit.

    Parameters
    ----------
    name, value
        As in :func:`finite`.
    low, high : float
        The bounds, in ``unit``.
    unit : str
        The SI unit, for the message.
    low_open : bool
        Exclude ``low`` itself.

    Returns
    -------
    float
        ``value`` as a Python float in [low, high] (or (low, high]).

    Examples
    --------
    >>> from fullcar.validation import in_range
    >>> in_range("coherence", 0.5, 0.0, 1.0)
    0.5
    >>> in_range("input_weights", 0.0, 0.0, 1e30, "1/N^2", low_open=True)
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: input_weights: must be in (0, 1e+30] 1/N^2, got 0
    """
    value = finite(name, value)
    below = value <= low if low_open else value < low
    if below or value > high:
        bracket = "(" if low_open else "["
        raise InputError(f"{name}: must be in {bracket}{low:g}, {high:g}]{' ' + unit if unit else ''}, got {value:g}")
    return value


def integer(name: str, value: object, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int (not a bool, not a float) within [minimum, maximum].

    Parameters
    ----------
    name : str
        As in :func:`finite`.
    value : object
        An int or NumPy integer.
    minimum, maximum : int, optional
        Bounds, inclusive; None for none.

    Returns
    -------
    int
        ``value`` as a Python int.

    Examples
    --------
    >>> from fullcar.validation import integer
    >>> integer("pade_order", 8, 1, 10)
    8
    >>> integer("pade_order", 12, 1, 10)
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: pade_order: must be an integer from 1 to 10, got 12
    >>> integer("pade_order", 8.0, 1, 10)
    Traceback (most recent call last):
    ...
    fullcar.errors.ArgumentTypeError: pade_order: expected an integer, got float 8.0
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ArgumentTypeError(f"{name}: expected an integer, got {type(value).__name__} {_short(value)}")
    value = int(value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        if minimum is not None and maximum is not None:
            rule = f"from {minimum} to {maximum}"
        else:
            rule = f">= {minimum}" if minimum is not None else f"<= {maximum}"
        raise InputError(f"{name}: must be an integer {rule}, got {_short(value)}")
    return value


def seed(name: str, value: object) -> int | None:
    """A random seed: None (fresh entropy) or an integer >= 0 (the same seed, the same draw).

    Parameters
    ----------
    name : str
        As in :func:`finite`.
    value : int or None
        The seed.

    Returns
    -------
    int or None
        The seed, as given.

    Examples
    --------
    >>> from fullcar.validation import seed
    >>> seed("seed", 1), seed("seed", None)
    (1, None)
    >>> seed("seed", -1)
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: seed: must be an integer >= 0, got -1
    """
    return None if value is None else integer(name, value, minimum=0)


def weights_mapping(name: str, value: object, allowed: Sequence[str], *, strictly_positive: bool = False,
                    unit: str = "") -> dict[str, float]:
    """A mapping name → weight, checked: a mapping (not a list of names), known
    names, finite weights >= 0 (> 0 with ``strictly_positive``) and <= :data:`MAX_WEIGHT`.

    Every problem is collected and raised once, as an :class:`InputError` listing
    them (:meth:`~fullcar.errors.FullcarError.from_problems`), or an
    :class:`ArgumentTypeError` when ``value`` is not a mapping at all.

    Parameters
    ----------
    name : str
        As in :func:`finite`.
    value : mapping of str to float
        Name → weight.
    allowed : sequence of str
        The names a weight may be given for (a model's outputs and states).
    strictly_positive : bool
        Refuse zero weights too.
    unit : str
        The weights' unit, for the message.

    Returns
    -------
    dict of str to float
        The weights, as floats.

    Examples
    --------
    >>> from fullcar.validation import weights_mapping
    >>> weights_mapping("output_weights", {"z_s_ddot": 1}, ("z_s_ddot", "suspension_travel"))
    {'z_s_ddot': 1.0}
    >>> weights_mapping("output_weights", {"z_s_dd": 1.0, "suspension_travel": -1.0},
    ...                 ("z_s_ddot", "suspension_travel"), unit="1/(output unit)^2")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: output_weights: 2 problem(s):
      - 'z_s_dd': unknown name (allowed: z_s_ddot, suspension_travel)
      - suspension_travel: must be >= 0 and <= 1e+30 1/(output unit)^2, got -1
    """
    from collections.abc import Mapping

    if not isinstance(value, Mapping):
        raise ArgumentTypeError(f"{name}: expected a mapping of name to weight, e.g. {{'{allowed[0] if allowed else 'name'}': 1.0}}, "
                                f"got {type(value).__name__} {_short(value)}")
    problems, weights = [], {}
    bound = "> 0" if strictly_positive else ">= 0"
    for key, weight in value.items():
        if not isinstance(key, str) or key not in allowed:
            shown = ", ".join(list(allowed)[:12]) + (", ..." if len(allowed) > 12 else "")
            problems.append(f"{_short(key)}: unknown name (allowed: {shown})")
            continue
        try:
            number = finite(f"{key}", weight)
        except (InputError, ArgumentTypeError) as exc:
            problems.append(str(exc))
            continue
        if number < 0 or (strictly_positive and number == 0) or number > MAX_WEIGHT:
            problems.append(f"{key}: must be {bound} and <= {MAX_WEIGHT:g}{' ' + unit if unit else ''}, got {number:g}")
            continue
        weights[key] = number
    if problems:
        raise InputError.from_problems(name, problems)
    return weights


def finite_matrices(what: str, matrices: dict, rows: Sequence[str], columns: dict) -> None:
    """Refuse non-finite entries of computed matrices, naming the first by its row and column.

    For matrices built from parameters that pass their checks but overflow
    when combined (a mass of 1e-305 kg makes k/m infinite).

    Parameters
    ----------
    what : str
        Named first in the message (the model).
    matrices : dict of str to ndarray, each of shape (n, ·)
        The matrices by name.
    rows : sequence of str, length n
        Row names, shared by all matrices.
    columns : dict of str to sequence of str
        Column names of each matrix.

    Raises
    ------
    NumericalError
        An entry is NaN or infinite; the message names the first by row and column.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.validation import finite_matrices
    >>> finite_matrices("quarter2", {"A": np.eye(2)}, ["z_s", "z_u"], {"A": ["z_s", "z_u"]})
    >>> finite_matrices("quarter2", {"A": np.array([[1.0, np.inf], [0.0, 1.0]])}, ["z_s", "z_u"],
    ...                 {"A": ["z_s", "z_u"]})
    Traceback (most recent call last):
    ...
    fullcar.errors.NumericalError: quarter2: A[z_s, z_u] = inf is not finite (1 such entries): ...
    """
    for name, matrix in matrices.items():
        bad = np.argwhere(~np.isfinite(matrix))
        if bad.size:
            i, j = bad[0]
            raise NumericalError(f"{what}: {name}[{rows[i]}, {columns[name][j]}] = {matrix[i, j]} is not finite "
                                 f"({len(bad)} such entries): a mass, inertia or stiffness is beyond what double "
                                 "precision can hold; check the parameters' units")


def finite_array(name: str, value: object, ndim: int | None = None) -> np.ndarray:
    """``value`` as a float array with only finite entries (and ``ndim`` dimensions if given).

    Parameters
    ----------
    name : str
        As in :func:`finite`.
    value : array_like
        Real numbers.
    ndim : int, optional
        The number of dimensions required.

    Returns
    -------
    ndarray
        ``value`` as a float array, every entry finite.

    Examples
    --------
    >>> from fullcar.validation import finite_array
    >>> finite_array("f", [0.5, 1, 2]).tolist()
    [0.5, 1.0, 2.0]
    >>> finite_array("f", [0.5, float("nan")])
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: f: must be finite, got nan at flat index 1
    """
    try:
        array = np.asarray(value, dtype=float)
    except OverflowError:
        raise InputError(f"{name}: a value is beyond the float range (about 1.8e308)") from None
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected an array of real numbers, got {type(value).__name__}") from None
    if ndim is not None and array.ndim != ndim:
        raise InputError(f"{name}: expected {ndim}-D, got shape {array.shape}")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise InputError(f"{name}: must be finite, got {array.flat[bad[0]]} at flat index {bad[0]}")
    return array


def check_matrix(name: str, value: object, shape: tuple[int | None, ...]) -> np.ndarray:
    """A finite float array of ``shape`` (None matches any size): "A: expected (16, 16), got (16, 14)".

    Parameters
    ----------
    name, value
        As in :func:`finite_array`.
    shape : tuple of int or None
        The shape required; None matches any size along that axis.

    Returns
    -------
    ndarray
        ``value`` as a float array of that shape.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.validation import check_matrix
    >>> check_matrix("gain", np.ones((1, 4)), (1, 4)).shape
    (1, 4)
    >>> check_matrix("gain", np.ones((1, 3)), (1, 4))
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: gain: expected (1, 4), got (1, 3)
    """
    array = finite_array(name, value)
    if array.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, array.shape)):
        wanted = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise InputError(f"{name}: expected {wanted}, got {array.shape}")
    return array


def contact_positions(name: str, value: object) -> np.ndarray:
    """(x, y) of each road contact, m: a finite (r, 2) array with at least one row.

    Parameters
    ----------
    name, value
        As in :func:`check_matrix`: the value is (x forward, y left) of each
        contact, as ``road_input_positions()`` gives them.

    Returns
    -------
    ndarray, shape (r, 2)
        ``value`` as a float array, r >= 1.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.validation import contact_positions
    >>> contact_positions("positions", [[1.2, 0.0], [-1.7, 0.0]]).shape
    (2, 2)
    >>> contact_positions("positions", np.zeros((0, 2)))
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: positions: expected (x, y) of at least one contact, shape (r, 2) with r >= 1, got (0, 2)
    """
    array = check_matrix(name, value, (None, 2))
    if array.shape[0] == 0:
        raise InputError(f"{name}: expected (x, y) of at least one contact, shape (r, 2) with r >= 1, got (0, 2)")
    return array


def choice(name: str, value: object, allowed: Sequence[str]) -> str:
    """``value`` must be one of ``allowed``.

    Parameters
    ----------
    name : str
        As in :func:`finite`.
    value : object
        The value given.
    allowed : sequence of str
        The values accepted.

    Returns
    -------
    str
        ``value`` itself, one of ``allowed``.

    Examples
    --------
    >>> from fullcar.validation import choice
    >>> choice("law", "absolute", ("road-relative", "absolute"))
    'absolute'
    >>> choice("law", "relative", ("road-relative", "absolute"))
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: law: must be one of 'road-relative', 'absolute', got 'relative'
    """
    if value not in allowed:
        raise InputError(f"{name}: must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value  # type: ignore[return-value]


_RULES = {"positive": (np.greater, "> 0"), "non-negative": (np.greater_equal, ">= 0")}


def range_problem(name: str, value, unit: str, kind: str, value_range: str) -> str | None:
    """The problem with ``value`` (a float or a 1-D array of batch rows) for a
    parameter that must be ``value_range`` ("positive", "non-negative", "any"), or None.

    Parameters
    ----------
    name : str
        The parameter's name.
    value : float or array_like, shape (rows,)
        Its value, or its values over a batch.
    unit : str
        Its SI unit.
    kind : str
        What it is ("mass", "stiffness"), for the message.
    value_range : {"positive", "non-negative", "any"}
        The parameter's declared range.

    Returns
    -------
    str or None
        One line naming the value (or up to five bad batch rows) and the rule;
        None when the value is allowed.

    Examples
    --------
    >>> from fullcar.validation import range_problem
    >>> print(range_problem("m_s", 400.0, "kg", "mass", "positive"))
    None
    >>> range_problem("m_s", -1.0, "kg", "mass", "positive")
    'm_s = -1.0 kg: a mass must be > 0'
    >>> range_problem("k_t", [2e5, -1.0, 0.0], "N/m", "stiffness", "non-negative")
    'k_t: a stiffness must be >= 0 N/m; 1 bad row(s) (row 1: -1)'
    """
    if value_range not in _RULES:
        return None
    if type(value) is float and (value > 0.0 or (value == 0.0 and value_range == "non-negative")):
        return None  # the common case, a valid float, without building an array (sweeps validate every case)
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
                    ranges=None) -> InputError:
    """The error for a parameter mapping a generated builder refused, naming every problem.

    Missing and unknown names, non-numbers, non-finite values, values outside
    the parameter's declared range (``ranges``: name → "positive",
    "non-negative" or "any"; the batch builders name the offending rows) and,
    for the batch builders, arrays that are not 1-D or differ in length.

    Parameters
    ----------
    model : str
        The model, named first in the message.
    names : sequence of str
        The model's parameter names, in order.
    units, descriptions : dict of str to str
        Each parameter's SI unit and description.
    params : mapping of str to float or array_like
        What the caller gave.
    batch : bool
        Whether arrays of batch rows are allowed (the ``*_batch`` builders).
    kinds : dict of str to str, optional
        Each parameter's kind ("mass"), for range messages.
    ranges : dict of str to str, optional
        Each parameter's declared range; None skips the range check.

    Returns
    -------
    InputError
        The error to raise, listing every problem found on ``.problems``.

    Examples
    --------
    >>> from fullcar.validation import parameter_error
    >>> error = parameter_error("quarter2", ["m_s", "k_s"], {"m_s": "kg", "k_s": "N/m"},
    ...                         {"m_s": "sprung mass", "k_s": "spring stiffness"},
    ...                         {"m_s": -400.0, "c_s": 1.0}, batch=False,
    ...                         kinds={"m_s": "mass"}, ranges={"m_s": "positive", "k_s": "positive"})
    >>> for problem in error.problems:
    ...     print(problem)
    k_s: missing (spring stiffness, N/m)
    'c_s': unknown parameter (expected: m_s, k_s)
    m_s = -400.0 kg: a mass must be > 0
    """
    if not hasattr(params, "keys"):
        return InputError.from_problems(model, [f"params must be a mapping of name to value, got {type(params).__name__}"],
                                        PARAMETER_PROBLEMS)
    problems = [f"{name}: missing ({descriptions[name]}, {units[name]})" for name in names if name not in params]
    problems += [f"{name!r}: unknown parameter (expected: {', '.join(names)})" for name in params if name not in names]
    lengths = {}
    for name in names:
        if name not in params:
            continue
        value = params[name]
        try:
            array = np.asarray(value, dtype=float)
        except OverflowError:
            problems.append(f"{name}: {str(value)[:20]}... is beyond the float range (about 1.8e308)")
            continue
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
    return InputError.from_problems(model, problems, PARAMETER_PROBLEMS)


def names_problem(name: str, given: Sequence, expected: Sequence[str], whose: str = "the model") -> str | None:
    """What differs between the names ``given`` and the ``expected`` ones, in words, or None if they are equal.

    A shape message cannot tell two inputs swapped ("expected (4, 34), got
    (4, 34)"); this one names what differs: unknown names, missing names, or
    the same names in another order (and where).

    Parameters
    ----------
    name : str
        What the names are (``"inputs"``, ``"states"``), first in the message.
    given : sequence
        The names given (e.g. read from a file).
    expected : sequence of str
        The names required, in order.
    whose : str
        Whose names they are, for the message.

    Returns
    -------
    str or None
        One sentence, or None when ``given`` equals ``expected`` in order.

    Examples
    --------
    >>> from fullcar.validation import names_problem
    >>> print(names_problem("inputs", ["u1", "u2"], ["u1", "u2"]))
    None
    >>> names_problem("inputs", ["u2", "u1"], ["u1", "u2"])
    "inputs: the same names as the model's in another order: position 0 holds 'u2', the model's is 'u1'; position 1 holds 'u1', the model's is 'u2'"
    >>> names_problem("states", ["z_s", "zu"], ["z_s", "z_u"])
    "states: 'zu' is not one of the model's (missing: 'z_u')"
    """
    given = list(given)
    expected = list(expected)
    if given == expected:
        return None
    if not all(isinstance(g, str) for g in given):
        bad = next(g for g in given if not isinstance(g, str))
        return f"{name}: expected names (strings), got {type(bad).__name__} {_short(bad)}"
    unknown = [g for g in given if g not in expected]
    missing = [e for e in expected if e not in given]
    repeated = sorted({g for g in given if given.count(g) > 1})
    shown = lambda names: ", ".join(map(repr, names[:6])) + (f" and {len(names) - 6} more" if len(names) > 6 else "")
    if unknown or missing:
        parts = [f"{shown(unknown)} {'is' if len(unknown) == 1 else 'are'} not one of {whose}'s"] if unknown else []
        if missing:
            parts.append(f"missing: {shown(missing)}")
        text = parts[0] + (f" ({parts[1]})" if len(parts) == 2 else "")
        return f"{name}: {text}"
    if repeated:
        return f"{name}: listed more than once: {shown(repeated)}"
    moved = [i for i, (g, e) in enumerate(zip(given, expected)) if g != e]
    where = "; ".join(f"position {i} holds {given[i]!r}, {whose}'s is {expected[i]!r}" for i in moved[:4])
    return f"{name}: the same names as {whose}'s in another order: {where}" + ("; ..." if len(moved) > 4 else "")


def time_samples(name: str, duration: object, fs: object, realisations: int = 1) -> int:
    """The number of samples of a time simulation, refused beyond :data:`MAX_TIME_SAMPLES` before anything is allocated.

    Parameters
    ----------
    name : str
        The argument that sets the length (``"duration"``, ``"time_domain"``), first in the message.
    duration : float
        Simulated time, s; finite and > 0.
    fs : float
        Sampling rate, Hz; finite and > 0.
    realisations : int
        Independent records simulated together.

    Returns
    -------
    int
        round(duration · fs) · realisations.

    Raises
    ------
    InputError
        Beyond the budget; the message gives the limit and how to stay within it.

    Examples
    --------
    >>> from fullcar.validation import time_samples
    >>> time_samples("duration", 60.0, 500.0)
    30000
    >>> time_samples("duration", 1e9, 500.0)
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: duration: 1e+09 s at 500 Hz is 5e+11 samples; at most 1,000,000 fit the memory and time budget: give duration <= 2000 s at this rate, a lower rate, or several shorter runs with different seeds
    """
    duration, fs = positive(name, duration, "s"), positive("fs", fs, "Hz")
    count = duration * fs * realisations
    if count > MAX_TIME_SAMPLES:
        longest = MAX_TIME_SAMPLES / (fs * realisations)
        runs = f" × {realisations} realisations" if realisations > 1 else ""
        raise InputError(f"{name}: {duration:g} s at {fs:g} Hz{runs} is {count:.3g} samples; at most "
                         f"{MAX_TIME_SAMPLES:,} fit the memory and time budget: give {name} <= {longest:.4g} s at "
                         "this rate, a lower rate, or several shorter runs with different seeds")
    return int(round(duration * fs)) * realisations


def frequencies(name: str, value: object) -> np.ndarray:
    """A frequency grid, Hz: a finite 1-D array of values > 0 (at least one).

    Parameters
    ----------
    name : str
        As in :func:`finite`.
    value : array_like
        Frequencies, Hz.

    Returns
    -------
    ndarray, shape (k,)
        The grid as floats.

    Examples
    --------
    >>> from fullcar.validation import frequencies
    >>> frequencies("f", [0.5, 1.0]).tolist()
    [0.5, 1.0]
    >>> frequencies("f", [-1, 1])
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: f: every frequency must be > 0, got -1 at index 0
    """
    array = finite_array(name, value)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1 or array.size == 0:
        raise InputError(f"{name}: expected a 1-D array of frequencies in Hz, at least one, got shape {array.shape}")
    bad = np.flatnonzero(array <= 0)
    if bad.size:
        raise InputError(f"{name}: every frequency must be > 0, got {array[bad[0]]:g} at index {bad[0]}")
    return array


def time_scales(what: str, A: np.ndarray, eigenvalues: np.ndarray | None = None) -> float:
    """‖A‖₁ / min |λ| of a model's state matrix, refused beyond :data:`MAX_SPREAD` (or non-finite).

    Parameters may pass their own checks and still give a model no analysis
    can compute in double precision (a mass of 1e-300 kg, a stiffness of
    1e300 N/m): its eigenvalues, time responses and step responses come out
    NaN. Every analysis of a model checks this first.

    Parameters
    ----------
    what : str
        The model, first in the message.
    A : ndarray, shape (n, n)
        Its state matrix, 1/s.
    eigenvalues : ndarray, optional
        A's eigenvalues, if already computed.

    Returns
    -------
    float
        The spread ‖A‖₁ / min |λ|.

    Raises
    ------
    NumericalError
        A holds non-finite entries, or the spread exceeds :data:`MAX_SPREAD`.
    InputError
        A is not a square matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.validation import time_scales
    >>> round(time_scales("quarter2", np.array([[0.0, 1.0], [-100.0, -1.0]])), 1)
    10.0
    >>> time_scales("stiff", np.array([[0.0, 1.0], [-1e300, -1.0]]))
    Traceback (most recent call last):
    ...
    fullcar.errors.NumericalError: stiff: the model's time scales span too far for double precision: ‖A‖₁ / min |λ| = 1e+150 (allowed: 1e+10; the default car has about 1e3); the stiffness/mass ratios differ by too many orders of magnitude (check the parameters' units)
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise InputError(f"{what}: expected a square state matrix (n, n), got shape {A.shape}")
    if A.size == 0:
        return 1.0
    if not np.isfinite(A).all():
        raise NumericalError(f"{what}: the model's state matrix is not finite: a mass, inertia or stiffness is "
                             "beyond what double precision can hold; check the parameters' units")
    with np.errstate(all="ignore"):
        lam = np.linalg.eigvals(A) if eigenvalues is None else eigenvalues
        slowest = float(np.abs(lam).min()) if np.isfinite(lam).all() else 0.0
        # ‖A‖₁ as np.linalg.norm(A, 1) computes it (the same bits), without its dispatch.
        spread = float(np.abs(A).sum(axis=0).max() / slowest) if slowest > 0 else math.inf
    if not spread <= MAX_SPREAD:
        raise NumericalError(f"{what}: the model's time scales span too far for double precision: "
                             f"‖A‖₁ / min |λ| = {spread:.3g} (allowed: {MAX_SPREAD:g}; the default car has "
                             "about 1e3); the stiffness/mass ratios differ by too many orders of magnitude "
                             "(check the parameters' units)")
    return spread


def instance(name: str, value: object, types, wanted: str):
    """``value`` itself if it is an instance of ``types``, else an :class:`ArgumentTypeError` naming ``wanted``.

    Parameters
    ----------
    name : str
        The argument's name, first in the message.
    value : object
        What was given.
    types : type or tuple of type
        What is accepted.
    wanted : str
        What is accepted, in words, with an example (``"a Vehicle, e.g. Vehicle('full7')"``).

    Returns
    -------
    object
        ``value``.

    Examples
    --------
    >>> from fullcar.validation import instance
    >>> instance("label", "LQ", str, "a str")
    'LQ'
    >>> instance("vehicle", "quarter2", dict, "a Vehicle, e.g. Vehicle('quarter2')")
    Traceback (most recent call last):
    ...
    fullcar.errors.ArgumentTypeError: vehicle: expected a Vehicle, e.g. Vehicle('quarter2'), got str 'quarter2'
    """
    if isinstance(value, type) or not isinstance(value, types):
        shown = f"the class {value.__name__}" if isinstance(value, type) else f"{type(value).__name__} {_short(value)}"
        raise ArgumentTypeError(f"{name}: expected {wanted}, got {shown}")
    return value
