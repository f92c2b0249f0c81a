"""What an analysis reads from a system: output names, road matrices, road input names.

One place that turns the user's ``outputs`` argument (a name, a list of names,
"states" or "all") into a :class:`fullcar.vehicle.RoadMatrices`, so that every
analysis accepts the same forms.
"""

from __future__ import annotations

from collections.abc import Sequence

from fullcar.errors import InputError

__all__ = ["output_list", "road_system", "road_input_names"]


def output_list(outputs) -> str | list[str]:
    """``outputs`` as "states", "all" or a list of names; a single name becomes a one-element list.

    A bare string is one name, never split into characters.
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


def road_system(system, outputs):
    """``system.road_matrices`` for the normalised ``outputs``, with its shapes checked."""
    if not hasattr(system, "road_matrices"):
        raise InputError(f"system: expected a Vehicle or a closed loop with road_matrices(), got {type(system).__name__}")
    rm = system.road_matrices(output_list(outputs))
    nz = rm.A.shape[0]
    if rm.A.shape != (nz, nz) or rm.G.shape[0] != nz or rm.G.shape[1] % 2 or rm.C.shape[1] != nz \
            or rm.D.shape != (rm.C.shape[0], rm.G.shape[1]):
        raise InputError(f"system: inconsistent road matrices A {rm.A.shape}, G {rm.G.shape}, "
                         f"C {rm.C.shape}, D {rm.D.shape}")
    return rm


def road_input_names(system, count: int) -> tuple[str, ...]:
    """Names of the ``count`` road displacement inputs (m): the system's own, else r1, r2, …"""
    names = getattr(system, "road_inputs", None)
    if names is not None and len(names) == 2 * count:
        return tuple(names[:count])
    return tuple(f"r{i + 1}" for i in range(count))
