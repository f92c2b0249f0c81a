"""Response analysis of a road-driven system (a passive Vehicle or a closed loop).

Every function takes a ``system`` that gives ``road_matrices(outputs)``
(:class:`fullcar.vehicle.RoadMatrices`), ``road_input_positions()`` and
``unit(name)``: a :class:`fullcar.vehicle.Vehicle` or a
:class:`fullcar.loop.ClosedLoop` (``controller.close(car)``, or
``fullcar.design.static_controller(car, gain).close(car)`` for a bare gain). One function per
operation, and every result derives from :class:`Result` (``.of(name)``,
``.to_pandas()``, ``.plot()``, names and units):

- :mod:`.frequency`: frequency responses from the road, by modal expansion
  (:func:`frequency_response` → :class:`FrequencyResponse`).
- :mod:`.spectral`: output PSDs and RMS on random roads by H S Hᴴ
  (:func:`road_response` → :class:`SpectralResponse`).
- :mod:`.covariance`: the exact stationary RMS by the Lyapunov equation
  (:func:`covariance_rms` → :class:`CovarianceResponse`), on the road's
  white-noise model (:func:`fullcar.road.road_rate_model`), solved by :mod:`.lyapunov`.
- :mod:`.batch`: RMS over N parameter sets of ``state_space_batch``
  (:func:`batch_rms` → :class:`BatchRMS`).
- :mod:`.events`: exact responses to steps, ramps and bumps
  (:func:`road_event_response` → :class:`EventResponse`).
- :mod:`.timesim`: random-road time simulation
  (:func:`simulate`, :func:`simulate_road` → :class:`TimeResponse`).
- :mod:`.ride`: a simulated ride and its ISO 2631-1 metrics (:func:`fullcar.analysis.ride.ride` →
  :class:`RideReport`; the function is not exported here, where its name is the module's).
- :mod:`.results`: the result base; :mod:`.signals`: how ``outputs`` is read.
"""

from __future__ import annotations

import importlib

#: Each exported name → the submodule that defines it; imported on first use, so that importing one
#: submodule (or this package) does not load SciPy's signal package and every other analysis.
_EXPORTS = {
    "Result": "results",
    "FrequencyResponse": "frequency", "frequency_response": "frequency",
    "SpectralResponse": "spectral", "road_response": "spectral",
    "CovarianceResponse": "covariance", "covariance_rms": "covariance",
    "BatchRMS": "batch", "batch_rms": "batch",
    "EventResponse": "events", "road_event_response": "events",
    "TimeResponse": "timesim", "simulate": "timesim", "simulate_road": "timesim",
    "RideReport": "ride",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
