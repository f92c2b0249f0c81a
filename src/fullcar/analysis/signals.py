"""What an analysis reads from a system: output names and road matrices.

One place that turns the user's ``outputs`` argument (a name, a list of names,
"states" or "all") into a :class:`fullcar.vehicle.RoadMatrices`, so that every
analysis accepts the same forms.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from fullcar.errors import ArgumentTypeError, InputError
from fullcar.validation import time_scales

from .lyapunov import _Content, _one_eigen

__all__ = ["output_list", "road_system", "ROAD_SYSTEM_MEMBERS", "is_road_system", "road_system_argument"]

#: The members of fullcar.loop.RoadSystem, what every analysis reads from a system.
ROAD_SYSTEM_MEMBERS = ("road_matrices", "road_input_positions", "unit", "road_inputs", "feedback", "loop_matrices",
                       "plant", "law", "realisable")


def output_list(outputs) -> str | list[str]:
    """``outputs`` as "states", "all" or a list of names; a single name becomes a one-element list.

    A bare string is one name, never split into characters.

    Parameters
    ----------
    outputs : str or iterable of str
        "states", "all", one output name, or several.

    Returns
    -------
    str or list of str
        "states" or "all" as given, else a non-empty list of names.

    Raises
    ------
    InputError
        For an empty list or a non-string name.

    Examples
    --------
    >>> from fullcar.analysis.signals import output_list
    >>> print(output_list("tyre_load"), output_list("all"), output_list(("z_s", "z_u")))
    ['tyre_load'] all ['z_s', 'z_u']
    """
    if isinstance(outputs, str):
        return outputs if outputs in ("states", "all") else [outputs]
    if not isinstance(outputs, Sequence) or isinstance(outputs, bytes):
        try:
            outputs = list(outputs)
        except TypeError:
            raise InputError(f"outputs: expected a name or a list of names, got {outputs!r}") from None
    bad = [o for o in outputs if not isinstance(o, str)]
    if bad or not outputs:
        raise InputError(f"outputs: expected a non-empty list of output names (str), got {list(outputs)!r}")
    return list(outputs)


def is_road_system(value) -> bool:
    """Whether ``value`` is a road system (an instance with every member of fullcar.loop.RoadSystem).

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    bool
        True for a Vehicle or a closed loop (not their classes).

    Examples
    --------
    >>> from fullcar.analysis.signals import is_road_system
    >>> from fullcar.vehicle import Vehicle
    >>> is_road_system(Vehicle("quarter2")), is_road_system(Vehicle), is_road_system("quarter2")
    (True, False, False)
    """
    return not isinstance(value, type) and all(hasattr(value, name) for name in ROAD_SYSTEM_MEMBERS)


def road_system_argument(name: str, value, wanted: str = "a Vehicle or a closed loop (fullcar.loop.RoadSystem)"):
    """``value`` if it is a road system (fullcar.loop.RoadSystem, duck-typed), else an ArgumentTypeError.

    Parameters
    ----------
    name : str
        The argument, first in the message.
    value : object
        What was given.
    wanted : str
        What is accepted, in words.

    Returns
    -------
    object
        ``value``.

    Examples
    --------
    >>> from fullcar.analysis.signals import road_system_argument
    >>> from fullcar.vehicle import Vehicle
    >>> road_system_argument("system", Vehicle)
    Traceback (most recent call last):
    ...
    fullcar.errors.ArgumentTypeError: system: expected a Vehicle or a closed loop (fullcar.loop.RoadSystem), got the class Vehicle; make one, e.g. Vehicle('full8')
    """
    if not is_road_system(value):
        if isinstance(value, type):
            shown = f"the class {value.__name__}; make one, e.g. Vehicle('full8')"
        else:
            missing = [member for member in ROAD_SYSTEM_MEMBERS if not hasattr(value, member)]
            shown = f"{type(value).__name__} {value!r}"[:80] + f", which lacks {', '.join(missing)}"
        raise ArgumentTypeError(f"{name}: expected {wanted}, got {shown}")
    return value


@functools.lru_cache(maxsize=64)
def _time_scales_checked(model: str, content: _Content, eigenbasis: bool) -> None:
    """:func:`fullcar.validation.time_scales` of the matrix ``content`` holds, once (its eigenvalues cost as
    much as a small analysis; a refusal raises again on every call, it is not cached). With ``eigenbasis``
    the eigenvalues are those of the matrix's eigen-decomposition (:func:`.lyapunov._state_eigen`, keyed by the same content), which
    the caller's eigenbasis then reads without a second ``eig``."""
    A = content.arrays[0]
    eigenvalues = _one_eigen(content)[0] if eigenbasis and np.isfinite(A).all() else None  # else time_scales refuses
    time_scales(model, A, eigenvalues)


def road_system(system, outputs, *, eigenbasis: bool = False):
    """``system.road_matrices`` for the normalised ``outputs``, shapes checked with each other and ``road_inputs``.

    The plant's state matrix is checked first (:func:`fullcar.validation.time_scales`, once per matrix).

    Parameters
    ----------
    system : RoadSystem
        A Vehicle, a closed loop, or anything with the members of
        :class:`fullcar.loop.RoadSystem`.
    outputs : str or sequence of str
        As :func:`output_list` accepts.
    eigenbasis : bool, optional
        The caller goes on to solve a passive system (``feedback`` false) in
        the eigenbasis of its state matrix (the covariance): the check reads
        the eigenvalues of the plant's eigen-decomposition, computed once and
        cached by the matrix's content for the caller, instead of computing
        eigenvalues alone. A loop's check computes eigenvalues alone either
        way (its solvers take Schur forms).

    Returns
    -------
    RoadMatrices
        A (nz, nz), G (nz, 2r), C (ny, nz), D (ny, 2r), names and units.

    Examples
    --------
    >>> from fullcar.analysis.signals import road_system
    >>> from fullcar.vehicle import Vehicle
    >>> road = road_system(Vehicle("quarter2"), "tyre_deflection")
    >>> print(road.outputs, road.units, road.G.shape)
    ('tyre_deflection',) ('m',) (4, 2)
    """
    road_system_argument("system", system)
    plant = system.plant
    if plant is not None:  # parameters a model cannot be computed with (m = 1e-300 kg) give NaN, never a number
        _time_scales_checked(plant.model, _Content(np.asarray(plant.state_space()[0], dtype=float)),
                             eigenbasis and not system.feedback)
    rm = system.road_matrices(output_list(outputs))
    nz = rm.A.shape[0]
    if rm.A.shape != (nz, nz) or rm.G.shape[0] != nz or rm.G.shape[1] % 2 or rm.C.shape[1] != nz \
            or rm.D.shape != (rm.C.shape[0], rm.G.shape[1]):
        raise InputError(f"system: inconsistent road matrices A {rm.A.shape}, G {rm.G.shape}, "
                         f"C {rm.C.shape}, D {rm.D.shape}")
    if len(system.road_inputs) != rm.G.shape[1]:
        raise InputError(f"system: road_inputs names {len(system.road_inputs)} signals, G has {rm.G.shape[1]} columns "
                         "(the road heights, then their rates)")
    return rm
