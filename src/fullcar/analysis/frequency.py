"""Frequency responses from the road to any outputs, by modal expansion.

For ż = A z + G w, y = C z + D w with w = [r, ṙ] (road displacements, m, then
rates, m/s), the response to the road displacements is

    H(s) = H_w(s)[:, :r] + s · H_w(s)[:, r:],   H_w(s) = C (sI − A)⁻¹ G + D,

that is C (sI − A)⁻¹ (G_r + s G_ṙ) + D_r + s D_ṙ: one call of
:func:`fullcar.linalg.resolvent.transfer`, which takes one eigendecomposition
and one complex product for all frequencies, and falls back to batched LU
solves when the eigenvector matrix's condition number passes
:data:`fullcar.linalg.resolvent.MODAL_CONDITION_LIMIT` = 10⁶ (defective and
near-defective A)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fullcar.errors import InputError
from fullcar.linalg.resolvent import METHODS, MODAL_CONDITION_LIMIT, transfer
from fullcar.validation import choice, frequencies
from fullcar.vehicle import ROAD_FORMS

from .results import Result
from .signals import road_system

__all__ = ["FrequencyResponse", "frequency_response"]


@dataclass
class FrequencyResponse(Result):
    """Complex frequency response from road inputs to named outputs.

    Attributes
    ----------
    frequency : ndarray (F,)
        Hz (``omega`` gives rad/s).
    outputs : tuple of str (ny,)
        Output names.
    inputs : tuple of str (nu,)
        Road displacements (m), or displacements then rates (m/s) for ``road_form="rates"``.
    units : tuple of str (ny,)
        SI unit of each output; H[:, i, j] is in units[i] per input_units[j].
    input_units : tuple of str (nu,)
        "m" for displacements, "m/s" for rates.
    response : ndarray (F, ny, nu), complex
        H, output unit per input unit.
    method : {"modal", "solve"}
        How it was computed (see the module doc).
    condition : float
        κ(V) of the eigenvector matrix, 2-norm.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis import frequency_response
    >>> from fullcar.vehicle import Vehicle
    >>> H = frequency_response(Vehicle("quarter2"), [0.01, 1.0, 10.0], ["z_s", "tyre_load"])
    >>> print(H.response.shape, H.inputs, H.units, H.method)
    (3, 2, 1) ('z_0',) ('m', 'N') modal
    >>> print(np.abs(H.of("z_s", "z_0")).round(3).tolist())
    [1.0, 2.681, 0.067]
    """

    frequency: np.ndarray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    units: tuple[str, ...]
    input_units: tuple[str, ...]
    response: np.ndarray
    method: str
    condition: float

    axis = "frequency [Hz]"
    log = True

    @property
    def omega(self) -> np.ndarray:
        """Angular frequency, rad/s, (F,)."""
        return 2 * math.pi * self.frequency

    def _samples(self):
        return self.frequency

    def _data(self) -> np.ndarray:
        return np.moveaxis(self.response, 2, 0)  # (nu, F, ny): one curve per input

    def _traces(self) -> tuple[str, ...]:
        return self.inputs

    @property
    def data_units(self) -> tuple[str, ...]:
        """Each output's unit per input unit."""
        per = self.input_units[0] if len(set(self.input_units)) == 1 else "input unit"
        return tuple(f"({u})/({per})" for u in self.units)

    def of(self, output: str, input: str | None = None) -> np.ndarray:
        """H of ``output`` from ``input`` (F,), or from every input (F, nu); complex.

        Parameters
        ----------
        output : str
            One of ``outputs``.
        input : str, optional
            One of ``inputs``; default all of them.

        Returns
        -------
        ndarray (F,) or (F, nu), complex
            Output unit per input unit.

        Raises
        ------
        InputError
            When ``output`` or ``input`` is not one of ``outputs`` or ``inputs``.
        """
        row = self.response[:, self._index(output)]
        return row if input is None else row[:, self._index(input, self.inputs, "input")]

    def magnitude(self) -> np.ndarray:
        """|H| (F, ny, nu), output unit per input unit.

        Returns
        -------
        ndarray (F, ny, nu)
            The magnitude of ``response``.
        """
        return np.abs(self.response)

    def phase(self, unwrap: bool = True) -> np.ndarray:
        """Phase of H (F, ny, nu), rad, unwrapped along frequency by default.

        Parameters
        ----------
        unwrap : bool, optional
            Unwrap along frequency (no 2π jumps).

        Returns
        -------
        ndarray (F, ny, nu)
            Phase, rad.
        """
        angle = np.angle(self.response)
        return np.unwrap(angle, axis=0) if unwrap else angle

    def _columns(self) -> dict:
        """|H| and its phase (rad) of every output/input pair."""
        columns = {}
        mag, ph = self.magnitude(), self.phase()
        for i, (out, unit) in enumerate(zip(self.outputs, self.units)):
            for j, (inp, iu) in enumerate(zip(self.inputs, self.input_units)):
                columns[f"|{out}/{inp}| [({unit})/({iu})]"] = mag[:, i, j]
                columns[f"phase {out}/{inp} [rad]"] = ph[:, i, j]
        return columns


def frequency_response(system, f=None, outputs="all", *, omega=None, road_form: str = "displacement",
                       method: str = "auto") -> FrequencyResponse:
    """H from the road to ``outputs`` of ``system`` at frequencies ``f`` (Hz) or ``omega`` (rad/s).

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        Anything with ``road_matrices(outputs)`` (see :mod:`fullcar.analysis`).
    f : array_like (F,), optional
        Hz. Give exactly one of ``f`` and ``omega``.
    outputs : str or list of str
        An output or state name, a list of them, "states" or "all".
    omega : array_like (F,), optional
        rad/s.
    road_form : {"displacement", "rates"}
        From the road displacements r (m; r columns) or from w = [r, ṙ] (2r
        columns), as in :meth:`fullcar.vehicle.Vehicle.system`.
    method : {"auto", "modal", "solve"}
        "auto": modal unless κ(V) > :data:`~fullcar.linalg.resolvent.MODAL_CONDITION_LIMIT`.

    Returns
    -------
    FrequencyResponse
        H (F, ny, nu) with the names and units of outputs and inputs.

    Examples
    --------
    The modal expansion agrees with one LU solve per frequency, and with
    python-control's evaluation of the road-displacement system:

    >>> import numpy as np
    >>> from fullcar.analysis import frequency_response
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("full8")
    >>> f = np.geomspace(0.1, 30.0, 50)
    >>> modal = frequency_response(car, f, ["y5_ddot", "y8_ddot"])
    >>> solved = frequency_response(car, f, ["y5_ddot", "y8_ddot"], method="solve")
    >>> plant = car.system(inputs="road", outputs=["y5_ddot", "y8_ddot"], road_form="displacement")
    >>> print(modal.response.shape, np.allclose(modal.response, solved.response),
    ...       np.allclose(modal.response[10], plant(2j * np.pi * f[10])))
    (50, 2, 4) True True
    """
    if (f is None) == (omega is None):
        raise InputError("frequency_response: give exactly one of f (Hz) and omega (rad/s)")
    freq = frequencies("f", f) if f is not None else frequencies("omega", omega) / (2 * math.pi)
    choice("road_form", road_form, ROAD_FORMS)
    choice("method", method, METHODS)
    rm = road_system(system, outputs)
    nr = rm.G.shape[1] // 2
    rates = road_form == "rates"
    s = 2j * math.pi * freq
    G, D = (rm.G, rm.D) if rates else (rm.G[:, :nr], rm.D[:, :nr])
    B_s, D_s = (None, None) if rates else (rm.G[:, nr:], rm.D[:, nr:])
    H, use, condition = transfer(rm.A, G, rm.C, D, s, B_s=B_s, D_s=D_s, method=method)
    names = tuple(system.road_inputs) if rates else tuple(system.road_inputs[:nr])
    input_units = ("m",) * nr + ("m/s",) * nr if rates else ("m",) * nr
    return FrequencyResponse(freq, tuple(rm.outputs), names, tuple(rm.units), input_units, H, use, condition)
