"""Output PSDs and RMS of a road-driven system on a random road, by S_y = H S_r Hᴴ.

For a system ż = A z + G w, y = C z + D w with w = [r, ṙ] (a Vehicle or a
closed loop), H(f) from the road displacements r to the outputs comes from
:func:`fullcar.analysis.frequency_response`; with the road's cross-spectral
matrix S_r(f) (:func:`fullcar.road.cross_spectral_matrix`: the tracks'
spectra, their coherence and the wheelbase delay) the outputs' one-sided PSD
matrix is S_y = H S_r Hᴴ (output unit²/Hz), and an output's RMS over the grid
is the trapezoidal integral of its PSD. The exact stationary RMS, on an
unlimited band: :mod:`fullcar.analysis.covariance`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fullcar.road import RoadSpectrum, check_spectrum, cross_spectral_matrix

from .frequency import frequency_response
from .results import Result

__all__ = ["SpectralResponse", "road_response"]


@dataclass
class SpectralResponse(Result):
    """Output PSDs under a random road.

    Attributes
    ----------
    frequency : ndarray (F,)
        Hz.
    outputs : tuple of str
        Output names (ny,).
    units : tuple of str
        Unit of each output; its PSD is in unit²/Hz (``data_units``).
    psd : ndarray (F, ny)
        One-sided auto-PSDs.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.analysis import road_response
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

    axis = "frequency [Hz]"
    log = True

    def _samples(self):
        return self.frequency

    def _data(self) -> np.ndarray:
        return self.psd

    @property
    def data_units(self) -> tuple[str, ...]:
        """The PSDs' units, (unit)^2/Hz."""
        return tuple(f"({u})^2/Hz" for u in self.units)

    def rms(self) -> dict[str, float]:
        """RMS of each output over the frequency grid (trapezoidal integral of the PSD), output units.

        Returns
        -------
        dict of str to float
            Output name → RMS.
        """
        return {name: float(np.sqrt(np.trapezoid(self.psd[:, k], self.frequency)))
                for k, name in enumerate(self.outputs)}


def road_response(system, spectrum: RoadSpectrum, speed: float, f, outputs, *, coherence: str = "isotropic",
                  front_rear: str = "delay") -> SpectralResponse:
    """Output PSDs of ``system`` on a random road at ``speed`` (m/s), at ``f`` (Hz).

    A controller acts through a closed loop: ``controller.close(car)``, or
    ``fullcar.design.static_controller(car, gain).close(car)`` for a bare gain.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        The road-driven system.
    spectrum : RoadSpectrum
        The PSD of each track.
    speed : float
        Forward speed, m/s.
    f : array_like, shape (F,)
        Frequencies, Hz.
    outputs : str or list of str
        An output or state name, a list of them, "states" or "all".
    coherence : {"isotropic", "none", "identical"}, optional
        Coherency between the left and right tracks (see
        :func:`fullcar.road.cross_spectral_matrix`).
    front_rear : {"delay", "independent", "simultaneous"}, optional
        How rear wheels relate to front wheels on a track.

    Returns
    -------
    SpectralResponse
        One-sided PSDs (F, ny), output unit²/Hz.

    Examples
    --------
    The output PSD is |H|² times the road's: at 1 Hz (near the bounce mode)
    the body's is amplified by |H(1 Hz)|² = 2.681² = 7.19:

    >>> from fullcar.analysis import road_response
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> road = RoadSpectrum.from_class("C")
    >>> result = road_response(Vehicle("quarter2"), road, 20.0, [1.0], "z_s")
    >>> print(round(float(result.of("z_s")[0] / road.temporal_psd_hz(1.0, 20.0)), 2))
    7.19
    """
    check_spectrum(spectrum)
    response = frequency_response(system, f, outputs)
    H = response.response
    S = cross_spectral_matrix(spectrum, system.road_input_positions(), speed, response.frequency, coherence,
                              front_rear)
    psd = np.einsum("fyi,fij,fyj->fy", H, S, np.conj(H)).real
    return SpectralResponse(response.frequency, response.outputs, response.units, np.clip(psd, 0.0, None))
