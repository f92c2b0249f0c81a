"""Response analysis of a road-driven system (a passive Vehicle or a closed loop).

Every function takes a ``system`` that gives ``road_matrices(outputs)``
(:class:`fullcar.vehicle.RoadMatrices`), ``road_input_positions()`` and
``unit(name)``: a :class:`fullcar.vehicle.Vehicle` or a
``fullcar.design.ClosedLoop``.

- :mod:`.frequency`: modal frequency responses (:func:`frequency_response`).
- :mod:`.covariance`: stationary RMS by the Lyapunov equation (:func:`covariance_rms`), on the
  road's white-noise model (:func:`fullcar.road.road_rate_model`).
- :mod:`.batch`: RMS over N parameter sets of ``state_space_batch`` (:func:`batch_rms`).
- :mod:`.timesim`: random-road time simulation (:func:`simulate_road`).
"""

from __future__ import annotations

from .frequency import FrequencyResponse, frequency_response

__all__ = ["FrequencyResponse", "frequency_response"]
