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
* :func:`semi_active_law` — skyhook, groundhook, hybrid and clipped-optimal dampers from semi-active schemes.
"""

from .controller import Controller, load_controller, static_controller
from .coordinates import deflection_gain, kinematic_map, static_road_response
from .scheme import Scheme, load_scheme, scheme_names
from .semiactive import semi_active_law
from .synthesis import design, design_problem

__all__ = ["design", "design_problem", "Controller", "load_controller", "static_controller", "Scheme", "load_scheme",
           "scheme_names", "kinematic_map", "static_road_response", "deflection_gain", "semi_active_law"]
