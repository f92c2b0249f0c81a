"""Frequency-domain response to random roads: frequency responses, output PSDs, RMS.

For outputs y = C x + D u + D_road w of a vehicle (w = [r, ṙ]), optionally
under state feedback u = −K x, the response to road displacements r is

    H(f) = H_w(i2πf)[:, :r] + i2πf · H_w(i2πf)[:, r:],
    H_w(s) = (C − DK)(sI − A + BK)⁻¹ G + D_road,

and with the road's cross-spectral matrix S_r(f) (``fullcar.road``) the
outputs' one-sided PSD matrix is S_y = H S_r Hᴴ (output unit²/Hz).

A compatibility layer: H comes from the modal evaluation of
:func:`fullcar.analysis.frequency_response` (which returns a labelled
result object; this module's :func:`frequency_response` returns its array).
Covariance RMS, batches and time simulation live in :mod:`fullcar.analysis`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fullcar.analysis.signals import output_list
from fullcar.errors import InputError
from fullcar.road import RoadSpectrum, cross_spectral_matrix
from fullcar.validation import finite_array

__all__ = ["SpectralResponse", "frequency_response", "road_response"]


@dataclass
class SpectralResponse:
    """Output PSDs under a random road.

    Attributes
    ----------
    frequency : ndarray (F,)
        Hz.
    outputs : tuple of str
        Output names (ny,).
    units : tuple of str
        Unit of each output; its PSD is in unit²/Hz.
    psd : ndarray (F, ny)
        One-sided auto-PSDs.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis.spectral import road_response
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> f = np.linspace(0.1, 30.0, 600)
    >>> result = road_response(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, f, ["z_s_ddot"])
    >>> print(result.psd.shape, result.units, f"{result.rms()['z_s_ddot']:.3f} m/s^2")
    (600, 1) ('m/s^2',) 0.815 m/s^2
    """

    frequency: np.ndarray
    outputs: tuple[str, ...]
    units: tuple[str, ...]
    psd: np.ndarray

    def of(self, name: str) -> np.ndarray:
        """The PSD of output ``name`` (unit²/Hz).

        Parameters
        ----------
        name : str
            One of ``outputs``.

        Returns
        -------
        ndarray (F,)
            The one-sided PSD, unit²/Hz.
        """
        if name not in self.outputs:
            raise InputError(f"output: {name!r} is not one of {', '.join(self.outputs)}")
        return self.psd[:, self.outputs.index(name)]

    def rms(self) -> dict[str, float]:
        """RMS of each output over the frequency grid (trapezoidal integral of the PSD), output units.

        Returns
        -------
        dict of str to float
            Output name → RMS.
        """
        return {name: float(np.sqrt(np.trapezoid(self.psd[:, k], self.frequency)))
                for k, name in enumerate(self.outputs)}

    def to_pandas(self):
        """A pandas DataFrame of the PSDs indexed by frequency (Hz); needs pandas.

        Returns
        -------
        pandas.DataFrame
            One column per output, units in the headers.

        Raises
        ------
        MissingDependencyError
            When pandas is not installed (``pip install 'fullcar[pandas]'``).
        """
        from fullcar.optional import pandas

        pd = pandas()

        columns = [f"{n} [({u})^2/Hz]" for n, u in zip(self.outputs, self.units)]
        return pd.DataFrame(self.psd, columns=columns, index=pd.Index(self.frequency, name="frequency [Hz]"))

    def plot(self, outputs=None, ax=None, label: str = "", **style):
        """Log-log PSD plot of the named outputs; returns the Axes.

        Parameters
        ----------
        outputs : list of str, optional
            Outputs to plot; default all.
        ax : matplotlib.axes.Axes, optional
            Where to draw; default a new figure.
        label : str, optional
            Prefix of each line's legend label.
        **style
            Passed to ``Axes.loglog``.

        Returns
        -------
        matplotlib.axes.Axes
            The plot.
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.subplots(figsize=(6, 4))[1]
        for name in outputs or self.outputs:
            ax.loglog(self.frequency, self.of(name), label=f"{label} {name}".strip(), **style)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [unit²/Hz]")
        return ax


def frequency_response(vehicle, f, outputs: Sequence[str], gain=None, law: str = "road-relative") -> np.ndarray:
    """H(f) from road displacements (m) to ``outputs``: (len(f), ny, r), complex.

    ``vehicle``: a Vehicle or a closed loop (:class:`fullcar.design.ClosedLoop`).
    ``gain``: a :class:`fullcar.design.Controller`, closed on ``vehicle``, or a
    matrix (m, nx) on the vehicle's states, applied as u = −gain·(x − X r)
    (``law="road-relative"``, the default) or as the paper's physically
    unrealisable u = −gain·x (``law="absolute"``); default passive.

    Parameters
    ----------
    vehicle : Vehicle or ClosedLoop
        The road-driven system.
    f : array_like, shape (F,)
        Frequencies, Hz.
    outputs : sequence of str
        Output and/or state names of ``vehicle``.
    gain : Controller or array_like (m, nx), optional
        A state feedback to close first; default passive.
    law : {"road-relative", "absolute"}, optional
        How a gain matrix acts (see above).

    Returns
    -------
    ndarray, shape (F, ny, r), complex
        H(f), output units per m of road displacement.

    Examples
    --------
    The quarter car's body follows slow road undulations (|H| → 1), and H
    agrees with python-control's evaluation of the road-displacement system:

    >>> import numpy as np
    >>> from fullcar.analysis.spectral import frequency_response
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> f = [0.01, 1.0, 10.0]
    >>> H = frequency_response(car, f, ["z_s", "z_s_ddot"])
    >>> print(H.shape, np.abs(H[:, 0, 0]).round(3).tolist())
    (3, 2, 1) [1.0, 2.681, 0.067]
    >>> system = car.system(inputs="road", outputs=["z_s", "z_s_ddot"], road="displacement")
    >>> print(np.allclose(H[:, :, 0], [system(2j * np.pi * fk)[:, 0] for fk in f]))
    True
    """
    from fullcar.analysis import frequency_response as modal_response

    f = finite_array("f", f, ndim=1)
    if gain is not None:
        from fullcar.design import Controller, static_controller

        controller = gain if isinstance(gain, Controller) else static_controller(vehicle, gain)
        vehicle = controller.close(vehicle, law=law)
    return modal_response(vehicle, f, output_list(outputs)).response


def road_response(vehicle, spectrum: RoadSpectrum, speed: float, f, outputs: Sequence[str],
                  coherence: str = "isotropic", front_rear: str = "delay", gain=None,
                  law: str = "road-relative") -> SpectralResponse:
    """Output PSDs of ``vehicle`` on a random road at ``speed`` (m/s), at ``f`` (Hz).

    ``coherence`` and ``front_rear`` choose the road's input model (see
    :func:`fullcar.road.cross_spectral_matrix`); ``gain`` and ``law`` close a
    feedback as in :func:`frequency_response`.

    Parameters
    ----------
    vehicle : Vehicle or ClosedLoop
        The road-driven system.
    spectrum : RoadSpectrum
        The PSD of each track.
    speed : float
        Forward speed, m/s.
    f : array_like, shape (F,)
        Frequencies, Hz.
    outputs : sequence of str, "states" or "all"
        The outputs whose PSDs to compute.
    coherence : {"isotropic", "none", "identical"}, optional
        Coherency between the left and right tracks.
    front_rear : {"delay", "independent", "simultaneous"}, optional
        How rear wheels relate to front wheels on a track.
    gain : Controller or array_like (m, nx), optional
        A state feedback to close first; default passive.
    law : {"road-relative", "absolute"}, optional
        How a gain matrix acts.

    Returns
    -------
    SpectralResponse
        One-sided PSDs (F, ny), output unit²/Hz.

    Examples
    --------
    The output PSD is |H|² times the road's: at 1 Hz (near the bounce mode)
    the body's is amplified by |H(1 Hz)|² = 2.681² = 7.19:

    >>> import numpy as np
    >>> from fullcar.analysis.spectral import road_response
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> road = RoadSpectrum.from_class("C")
    >>> result = road_response(Vehicle("quarter2"), road, 20.0, [1.0], ["z_s"])
    >>> print(round(float(result.of("z_s")[0] / road.temporal_psd_hz(1.0, 20.0)), 2))
    7.19
    """
    names = output_list(outputs)
    if isinstance(names, str):  # "states" or "all": the names the system resolves them to
        names = list(vehicle.road_matrices(names).outputs)
    H = frequency_response(vehicle, f, names, gain, law)
    S = cross_spectral_matrix(spectrum, vehicle.road_input_positions(), speed, np.asarray(f, dtype=float),
                              coherence, front_rear)
    psd = np.einsum("fyi,fij,fyj->fy", H, S, np.conj(H)).real
    units = tuple(vehicle.unit(n) for n in names)
    return SpectralResponse(np.asarray(f, dtype=float), tuple(names), units, np.clip(psd, 0.0, None))
