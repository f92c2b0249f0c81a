"""fullcar: exact ride models and active-suspension controllers.

The runtime layer. It uses NumPy, SciPy and python-control and never imports
SymPy; the symbolic derivation lives in :mod:`fullcar.derive` and its output,
plain NumPy modules, in :mod:`fullcar.generated`.

The main names are here, loaded on first use (``import fullcar`` itself loads
no NumPy): ``fullcar.Vehicle("full8")``, ``fullcar.covariance_rms(...)``. The
subpackages keep their own names: ``fullcar.design`` is the design package
(its :func:`fullcar.design.design` makes a controller), ``fullcar.road`` the
road package.

Examples
--------
>>> import fullcar
>>> car = fullcar.Vehicle("quarter2")
>>> road = fullcar.RoadSpectrum.from_class("C")
>>> round(fullcar.covariance_rms(car, road, 20.0, ["z_s_ddot"]).of("z_s_ddot"), 3)
0.817
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: Flat name → the module that defines it.
_HOMES = {
    "FullcarError": "fullcar.errors",
    "RoadSpectrum": "fullcar.road",
    "step": "fullcar.road",
    "ramp": "fullcar.road",
    "bump": "fullcar.road",
    "default_parameters": "fullcar.parameters",
    "load_parameter_set": "fullcar.parameters",
    "Vehicle": "fullcar.vehicle",
    "modal_analysis": "fullcar.modes",
    "ClosedLoop": "fullcar.loop",
    "frequency_response": "fullcar.analysis",
    "road_response": "fullcar.analysis",
    "covariance_rms": "fullcar.analysis",
    "batch_rms": "fullcar.analysis",
    "road_event_response": "fullcar.analysis",
    "simulate_road": "fullcar.analysis",
    "Scheme": "fullcar.design",
    "Controller": "fullcar.design",
    "load_controller": "fullcar.design",
    "static_controller": "fullcar.design",
    "evaluate": "fullcar.design.evaluate",
    "compare": "fullcar.design.compare",
    "reproduce": "fullcar.paper.reproduce",
}

#: The modules and packages, reachable as attributes too (``fullcar.design.design``) without an import.
_SUBMODULES = frozenset({"errors", "validation", "files", "optional", "schema", "linalg", "road", "models",
                         "parameters", "limits", "set_rules", "vehicle", "modes", "comfort", "loop", "analysis", "design", "sweep",
                         "paper", "export", "cli", "generated", "derive"})

__all__ = ["__version__", *sorted(_HOMES)]


def __getattr__(name: str):
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'fullcar' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES) | _SUBMODULES)
