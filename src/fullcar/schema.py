"""JSON document schemas: key types, finite matrices of a stated shape, lists of names.

The controller files' readers (state feedback and output feedback) check a
parsed document with these three functions. Each appends what is wrong to a
``problems`` list instead of raising, so a reader reports every problem of a
file at once (:meth:`fullcar.errors.FullcarError.from_problems`).

A schema is a dict ``key → (type, required)``; the type is one of the keys of
:data:`JSON_TYPES`. JSON ``true``/``false`` never pass for a number.
"""

from __future__ import annotations

import numpy as np

__all__ = ["JSON_TYPES", "key_problems", "matrix", "name_list"]

#: The JSON types a schema may name, and how a message says them.
JSON_TYPES = {int: "an integer", str: "a string", dict: "an object", list: "an array", (int, float): "a number"}


def key_problems(table: dict, schema: dict, where: str, problems: list[str], *, extra: bool = False) -> bool:
    """Check ``table``'s keys and value types against ``schema``, appending each problem to ``problems``.

    Parameters
    ----------
    table : dict
        A parsed JSON object.
    schema : dict
        ``key → (type, required)``, the type a key of :data:`JSON_TYPES`.
    where : str
        Prefix of every key in the messages (``"road_model."``; ``""`` at the top).
    problems : list of str
        Appended to.
    extra : bool
        Whether keys the schema does not name are allowed.

    Returns
    -------
    bool
        True when every required key is present with its type.

    Examples
    --------
    >>> from fullcar.schema import key_problems
    >>> problems = []
    >>> key_problems({"gain": "1", "law": "x"}, {"gain": (list, True), "model": (str, True)}, "", problems)
    False
    >>> problems
    ["gain: expected an array, got str '1'", 'model: missing', "file: unknown key(s) 'law'"]
    """
    usable = True
    for key, (kind, required) in schema.items():
        if key not in table:
            if required:
                problems.append(f"{where}{key}: missing")
                usable = False
        elif isinstance(table[key], bool) or not isinstance(table[key], kind):
            problems.append(f"{where}{key}: expected {JSON_TYPES[kind]}, got {type(table[key]).__name__} "
                            f"{table[key]!r}"[:200])
            usable = usable and not required
    if not extra:
        unknown = [k for k in table if k not in schema]
        if unknown:
            problems.append(f"{where[:-1] if where else 'file'}: unknown key(s) {', '.join(map(repr, unknown[:8]))}")
    return usable


def matrix(value, where: str, shape: tuple[int, int], problems: list[str]) -> np.ndarray | None:
    """A JSON array as a finite float matrix of ``shape``, or None with the problem appended.

    Parameters
    ----------
    value : object
        The parsed JSON value (nested lists; ``[]`` stands for a matrix with a zero dimension).
    where : str
        The key, named in the message.
    shape : tuple of int
        The shape the reader expects, from the model.
    problems : list of str
        Appended to.

    Returns
    -------
    ndarray or None
        ``float64``, of ``shape``.

    Examples
    --------
    >>> from fullcar.schema import matrix
    >>> problems = []
    >>> matrix([[1.0, 2.0]], "gain", (1, 2), problems).shape, problems
    ((1, 2), [])
    >>> matrix([[1.0, 2.0]], "gain", (2, 1), problems), problems
    (None, ['gain: expected shape (2, 1), got (1, 2)'])
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        problems.append(f"{where}: expected a rectangular array of numbers")
        return None
    if array.size == 0 and 0 in shape:
        array = array.reshape(shape)
    if array.shape != shape:
        problems.append(f"{where}: expected shape {shape}, got {array.shape}")
        return None
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        problems.append(f"{where}: not finite at {tuple(int(i) for i in np.unravel_index(bad[0], shape))}")
        return None
    return array


def name_list(value, where: str, problems: list[str]) -> list[str] | None:
    """A JSON array of names as a list of str, or None with the problem appended.

    Parameters
    ----------
    value : list
        The parsed JSON array.
    where : str
        The key, named in the message.
    problems : list of str
        Appended to.

    Returns
    -------
    list of str or None

    Examples
    --------
    >>> from fullcar.schema import name_list
    >>> problems = []
    >>> name_list(["u1", 2], "inputs", problems), problems
    (None, ['inputs: expected an array of names (strings)'])
    """
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        problems.append(f"{where}: expected an array of names (strings)")
        return None
    return list(value)
