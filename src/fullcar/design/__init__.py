"""Active-suspension control: road-aware LQ designs, schemes, closed loops and their evaluation.

* :func:`design` — an H2-optimal state feedback for the road on a design
  model, with the road's rates as the disturbance and optional wheelbase
  preview and left/right coherence in the road model
  (:func:`fullcar.road.road_model`), for a :class:`Scheme` of reference
  values on named outputs.
* :class:`Controller` — the gain on road-relative states (deflections and
  velocities, not absolute heights), what it measures, and
  :meth:`Controller.close`, which applies it to any model of the same car
  through the kinematic map of shared elements: a :class:`fullcar.loop.ClosedLoop`,
  the loop as every analysis takes it.
* :mod:`fullcar.design.scheme` — schemes as TOML data.
* :mod:`fullcar.design.evaluate` — poles, margins and the comparison table.
* :func:`lqg` — the output feedback from what a car measures: a Kalman
  filter on a :class:`SensorSet` (:mod:`fullcar.design.sensors`) with the LQ
  gain (:mod:`fullcar.design.estimation`); at a sample rate
  (:mod:`fullcar.design.discrete`); its robustness (:mod:`fullcar.design.robustness`)
  and what estimation costs (:mod:`fullcar.design.estimation_cost`).
* :func:`semi_active_law` — skyhook, groundhook, hybrid and clipped-optimal dampers from semi-active schemes.
"""

from .controller import Controller, static_controller
from .loading import load_controller
from .coordinates import deflection_gain, kinematic_map, static_road_response
from .estimation import OutputFeedback
from .scheme import Scheme, load_scheme, scheme_names
from .semiactive import semi_active_law
from .sensors import SensorSet, load_sensor_set, sensor_set_names
from .synthesis import design, design_problem, lqg

__all__ = ["design", "design_problem", "Controller", "load_controller", "static_controller", "Scheme", "load_scheme",
           "scheme_names", "kinematic_map", "static_road_response", "deflection_gain", "lqg", "OutputFeedback",
           "SensorSet", "load_sensor_set", "sensor_set_names", "semi_active_law"]
