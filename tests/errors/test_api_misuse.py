"""The public Python API answers every misuse with a documented fullcar error.

First the misuses a hostile-input pass found (raw ``AttributeError``,
``ZeroDivisionError``, ``StopIteration``, silent accepts), each with the error
type and the words its message must hold. Then a fuzz pass over every name
``fullcar`` exports (``fullcar._HOMES``): each argument of a valid call is
replaced in turn by a wrong value of every kind (None, a name where an object
belongs, the class itself, negative, zero, NaN, 1e300, an empty container,
an arbitrary object); only a FullcarError (also the matching built-in) may
escape, or a result.
"""

from __future__ import annotations

import json
import math

import matplotlib
import matplotlib.pyplot
import numpy as np
import pytest

import fullcar
from fullcar.analysis import (batch_rms, covariance_rms, frequency_response, road_event_response, road_response,
                              simulate_road)
from fullcar.design import Controller, Scheme, design, load_controller, static_controller
from fullcar.design.compare import compare
from fullcar.design.evaluate import evaluate, margins
from fullcar.errors import ArgumentTypeError, FullcarError, InputError, NumericalError
from fullcar.modes import modal_analysis
from fullcar.parameters import default_parameters
from fullcar.road import RoadSpectrum, bump, ramp, step
from fullcar.vehicle import Vehicle

matplotlib.use("Agg")

CAR = Vehicle("quarter2")
ROAD = RoadSpectrum.from_class("C")
RIDE = Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0)
SKYHOOK = static_controller(CAR, [[0.0, 0.0, 2000.0, 0.0]])
LOOP = SKYHOOK.close()
POSITIONS = CAR.road_input_positions()


def unstable_loop():
    return static_controller(CAR, [[0.0, 0.0, -1e6, 0.0]]).close()


MISUSES = [
    ("design on a model name", lambda: design("quarter2", RIDE), ArgumentTypeError,
     "vehicle: expected a Vehicle, e.g. Vehicle('quarter2')"),
    ("scheme reference 0", lambda: Scheme("r", {"z_s_ddot": 1.0}, 0.0), InputError, "input_reference = 0.0"),
    ("scheme negative reference", lambda: Scheme("r", {"z_s_ddot": -1.0}, 1000.0), InputError,
     "outputs['z_s_ddot'] = -1.0"),
    ("scheme NaN time constant", lambda: Scheme("r", {"z_s_ddot": 1.0}, 1e3, time_constant=math.nan), InputError,
     "time_constant = nan"),
    ("scheme unknown variant", lambda: Scheme("r", {"z_s_ddot": 1.0}, 1e3, variant="psychic"), InputError,
     "variant = 'psychic'"),
    ("evaluate no cases", lambda: evaluate({}), InputError, "systems: give at least one case"),
    ("evaluate a list", lambda: evaluate([CAR]), ArgumentTypeError, "systems: expected a mapping"),
    ("evaluate a name", lambda: evaluate({"passive": "quarter2"}), InputError, "systems['passive']: expected"),
    ("evaluate two plants", lambda: evaluate({"a": CAR, "b": Vehicle("full8")}), InputError, "one plant model"),
    ("evaluate time domain 1e9", lambda: evaluate({"p": CAR}, time_domain=1e9), InputError, "at most 1,000,000"),
    ("evaluate negative seed", lambda: evaluate({"p": CAR}, seed=-1), InputError, "seed: must be an integer >= 0"),
    ("margins of the Vehicle class", lambda: margins(Vehicle), ArgumentTypeError, "got the class Vehicle"),
    ("margins of a passive car", lambda: margins(CAR), InputError, "has no loop parts"),
    ("margins of an unstable loop", lambda: margins(unstable_loop()), InputError, "loop: unstable"),
    ("margins at negative frequencies", lambda: margins(LOOP, f=[-1.0, 1.0]), InputError, "must be > 0"),
    ("simulate_road negative seed", lambda: simulate_road(CAR, ROAD, 20.0, 1.0, seed=-1), InputError,
     "seed: must be an integer >= 0"),
    ("simulate_road 1e7 s", lambda: simulate_road(CAR, ROAD, 20.0, 1e7), InputError,
     "duration: 1e+07 s at 1000 Hz is 1e+10 samples; at most 1,000,000"),
    ("simulate_road 1e6 Hz", lambda: simulate_road(CAR, ROAD, 20.0, 6.0, fs=1e6), InputError, "give duration <= 1 s"),
    ("simulate_road realisations", lambda: simulate_road(CAR, ROAD, 20.0, 1.0, realisations=0), InputError,
     "realisations"),
    ("Result.plot on no axes", lambda: frequency_response(CAR, [1.0, 2.0], "z_s").plot(axes=[]), InputError,
     "axes: expected 2 Axes"),
    ("Result.plot on a string", lambda: frequency_response(CAR, [1.0], "z_s").plot(axes="ax"), ArgumentTypeError,
     "axes: expected matplotlib Axes"),
    ("close on a model name", lambda: SKYHOOK.close("quarter2"), ArgumentTypeError, "plant: expected a Vehicle"),
    ("close with an unknown law", lambda: SKYHOOK.close(law="psychic"), InputError, "law: must be one of"),
    ("covariance at 1e9 m/s", lambda: covariance_rms(CAR, ROAD, 1e9, ["z_s_ddot"]), InputError,
     "speed: must be between 0.1 and 100 m/s"),
    ("batch at 1e9 m/s", lambda: batch_rms("quarter2", {k: np.array([v]) for k, v in CAR.params.items()}, ["z_s_ddot"],
                                           spectrum=ROAD, speed=1e9), InputError, "speed: must be between"),
    ("road response at 1e6 m/s", lambda: road_response(CAR, ROAD, 1e6, [1.0], "z_s"), InputError,
     "speed: must be between"),
    ("frequency response at -1 Hz", lambda: frequency_response(CAR, [-1.0, 1.0]), InputError,
     "f: every frequency must be > 0"),
    ("design at 1e6 m/s", lambda: design(CAR, RIDE, speed=1e6), InputError, "speed: must be between 0.1 and 100"),
    ("design at 1e-9 m/s", lambda: design(CAR, RIDE, speed=1e-9), InputError, "speed: must be between 0.1 and 100"),
    ("compare at 1e6 m/s", lambda: compare([RIDE], CAR, CAR, variants=("independent",), speed=1e6), InputError,
     "speed: must be between"),
    ("compare time domain 1e9", lambda: compare([RIDE], CAR, CAR, time_domain=1e9), InputError,
     "time_domain: 1e+09 s at 500 Hz"),
    ("step response with m_s = 1e-300", lambda: road_event_response(
        CAR.with_parameters(m_s=1e-300), step(0.05, POSITIONS, 20.0), np.linspace(0, 1, 50)), NumericalError,
     "time scales span too far"),
    ("step response with k_t = 1e300", lambda: road_event_response(
        CAR.with_parameters(k_t=1e300), step(0.05, POSITIONS, 20.0), np.linspace(0, 1, 50)), NumericalError,
     "time scales span too far"),
    ("design with k_t = 1e300", lambda: design(CAR.with_parameters(k_t=1e300), RIDE), NumericalError,
     "time scales span too far"),
    ("simulation with k_t = 1e300", lambda: simulate_road(CAR.with_parameters(k_t=1e300), ROAD, 20.0, 0.2),
     NumericalError, "time scales span too far"),
    ("final values of a singular loop", lambda: __import__("fullcar.design.evaluate", fromlist=["final_values"])
     .final_values(static_controller(CAR, [[-CAR.params["k_s"], CAR.params["k_s"], 0.0, 0.0]]).close(),
                   ["suspension_travel"], [0.05]),
     NumericalError, "no static equilibrium"),
    ("a road system that is a class", lambda: frequency_response(Vehicle, [1.0]), ArgumentTypeError,
     "got the class Vehicle; make one"),
]


@pytest.mark.parametrize("call, error, fragment", [case[1:] for case in MISUSES], ids=[case[0] for case in MISUSES])
def test_each_misuse_is_the_documented_error(call, error, fragment):
    with pytest.raises(error) as info:
        call()
    assert fragment in str(info.value)


def test_a_loaded_controller_with_swapped_inputs_names_the_order(tmp_path):
    document = design(Vehicle("full7", seat="lump"), "li-chen", variant="independent").to_dict()
    document["inputs"] = [document["inputs"][1], document["inputs"][0], *document["inputs"][2:]]
    path = tmp_path / "gain.json"
    path.write_text(json.dumps(document))
    with pytest.raises(InputError, match="inputs: the same names as full7's in another order"):
        load_controller(path)


# -- the fuzz pass ----------------------------------------------------------------------------------------------

class Opaque:
    def __repr__(self):
        return "Opaque()"


BAD = [None, "quarter2", Vehicle, -1, 0, math.nan, 1e300, -1e300, [], {}, (), Opaque(), [-1.0, 1.0], b"x", True]


def _controller_fields():
    return dict(SKYHOOK.__dict__)


#: Every callable name of fullcar._HOMES → a valid call (positional arguments, keyword arguments).
VALID = {
    "RoadSpectrum": ((2.56e-4, 2.0), {}),
    "step": ((0.05, POSITIONS, 20.0), {"start": 0.1}),
    "ramp": ((0.05, 2.0, POSITIONS, 20.0), {}),
    "bump": ((0.05, 2.0, POSITIONS, 20.0), {}),
    "default_parameters": (("quarter2",), {"seat": "drop"}),
    "load_parameter_set": ((), {"text": '[set]\nmodel = "quarter2"\nname = "rig"\n' + "".join(
        f'[values.{k}]\nvalue = {float(v)!r}\nunit = "{CAR.module.UNITS[k]}"\nsource = "test"\n'
        for k, v in CAR.params.items())}),
    "Vehicle": (("quarter2", dict(CAR.params)), {}),
    "modal_analysis": ((CAR,), {}),
    "frequency_response": ((CAR, [1.0, 2.0], ["z_s_ddot"]), {}),
    "road_response": ((CAR, ROAD, 20.0, [1.0, 2.0], ["z_s_ddot"]), {}),
    "covariance_rms": ((CAR, ROAD, 20.0, ["z_s_ddot"]), {"coherence": "isotropic"}),
    "batch_rms": (("quarter2", {k: np.array([v, v]) for k, v in CAR.params.items()}, ["z_s_ddot"]),
                  {"spectrum": ROAD, "speed": 20.0}),
    "road_event_response": ((CAR, step(0.05, POSITIONS, 20.0), np.linspace(0.0, 0.5, 26)), {"outputs": ["z_s"]}),
    "simulate_road": ((CAR, ROAD, 20.0, 0.5, ["z_s_ddot"]), {"fs": 200.0, "seed": 1, "realisations": 1}),
    "Scheme": (("ride", {"z_s_ddot": 1.0}, 1000.0), {"variant": "independent", "time_constant": 0.0,
                                                     "force_limit": 0.0, "pade_order": 8}),
    "Controller": ((), _controller_fields()),
    "load_controller": (("nonexistent.json",), {}),
    "static_controller": ((CAR, [[0.0, 0.0, 2000.0, 0.0]]), {"label": "skyhook"}),
    "evaluate": (({"passive": CAR},), {"speed": 20.0, "f": [1.0, 2.0], "duration": 0.2, "dt": 0.01, "seed": 1}),
    "compare": (([RIDE], CAR, CAR), {"variants": ("independent",), "speed": 20.0, "absolute": False}),
}
#: Names left out, and why.
NOT_CALLED = {
    "FullcarError": "the error class itself",
    "ClosedLoop": "made by Controller.close, which checks its arguments; not constructed by users",
    "reproduce": "minutes of work per valid call; its PaperSetup is fuzzed in test_fuzz.py",
}


def test_every_exported_name_is_fuzzed_or_says_why_not():
    assert set(VALID) | set(NOT_CALLED) == set(fullcar._HOMES)


def _cases():
    for name, (args, kwargs) in VALID.items():
        slots = [("arg", i) for i in range(len(args))] + [("kw", k) for k in kwargs]
        for slot in slots:
            for bad in BAD:
                yield name, slot, bad


CASES = list(_cases())


def _call(name, slot, bad):
    args, kwargs = VALID[name]
    args, kwargs = list(args), dict(kwargs)
    if slot[0] == "arg":
        args[slot[1]] = bad
    else:
        kwargs[slot[1]] = bad
    return getattr(fullcar, name)(*args, **kwargs)


@pytest.mark.parametrize("name", sorted(VALID))
def test_every_wrong_argument_of_every_public_name_is_a_fullcar_error_or_a_result(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    escaped = []
    for case_name, slot, bad in CASES:
        if case_name != name:
            continue
        try:
            _call(name, slot, bad)
        except FullcarError:
            pass
        except Exception as exc:  # noqa: BLE001 - any other exception is what this test looks for
            escaped.append(f"{name} {slot[1]}={bad!r}: {type(exc).__name__}: {exc}"[:300])
        finally:
            matplotlib.pyplot.close("all")
    assert not escaped, "\n".join(escaped)


@pytest.mark.parametrize("name", sorted(set(VALID) - {"load_controller"}))
def test_the_valid_call_each_fuzz_case_starts_from_succeeds(name):
    """So that each wrong argument is the only thing wrong with its call."""
    args, kwargs = VALID[name]
    assert getattr(fullcar, name)(*args, **kwargs) is not None
    matplotlib.pyplot.close("all")
