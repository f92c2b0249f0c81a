"""Hypothesis fuzzing of the public Python API's arguments.

Every call either returns finite results or raises a FullcarError (which is
also the matching built-in: ValueError, TypeError or OSError); never another
exception, and never a silently non-finite number.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fullcar import road
from fullcar.errors import FullcarError
from fullcar.parameters import default_parameters
from fullcar.vehicle import Vehicle

CASES = settings(max_examples=150, derandomize=True, deadline=None, database=None,
                 suppress_health_check=[HealthCheck.too_slow])

ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-10**400, 10**400),
    st.sampled_from([0, 1, -1, 1e-320, 1e308, 10**400, -10**309, True, None, "20", "", [1.0, 2.0], {"a": 1}, (0.01, 2.0), b"\x00",
                     np.float64("nan"), np.int64(3), complex(1, 1)]),
    st.text(max_size=5),
)
POSITIONS = default_parameters("full8")


def answers_clearly(call):
    """Run ``call``; a FullcarError is a clear answer. Returns the result or None."""
    try:
        return call()
    except FullcarError as exc:
        assert isinstance(exc, (ValueError, TypeError, OSError)), type(exc).__mro__
        assert str(exc) and "\n" not in str(exc).split(":", 1)[0]
        return None


def all_finite(array) -> bool:
    return bool(np.isfinite(np.asarray(array, dtype=complex)).all())


@CASES
@given(gd0=ANY, waviness=ANY, band=st.one_of(ANY, st.tuples(ANY, ANY)), n0=ANY)
def test_road_spectrum(gd0, waviness, band, n0):
    spectrum = answers_clearly(lambda: road.RoadSpectrum(gd0, waviness, band, n0))
    if spectrum is not None:
        assert math.isfinite(spectrum.variance()) and spectrum.variance() > 0
        assert all_finite(spectrum.spatial_psd(np.geomspace(*spectrum.band, 5)))


@CASES
@given(speed=ANY, length=st.one_of(ANY, st.floats(0.0, 30.0)), dx=st.one_of(ANY, st.floats(0.02, 0.2)),
       seed=ANY, coherence=st.sampled_from(["isotropic", "none", "identical", "x", 3]),
       method=st.sampled_from(["ifft", "harmonic", None]), n_harmonics=st.one_of(ANY, st.integers(1, 50)))
def test_wheel_inputs(speed, length, dx, seed, coherence, method, n_harmonics):
    spectrum = road.RoadSpectrum.from_class("C")
    positions = default_parameters("full8")
    from fullcar.generated import full8

    profile = answers_clearly(lambda: road.wheel_inputs(spectrum, full8.road_input_positions(positions), speed, length,
                                                        dx=dx, coherence=coherence, method=method,
                                                        n_harmonics=n_harmonics, seed=seed))
    if profile is not None:
        assert all_finite(profile.inputs) and all_finite(profile.time)


@CASES
@given(height=ANY, length=ANY, speed=ANY, start=ANY, side=st.sampled_from(["both", "left", "right", "up", None]),
       down=ANY, kind=st.sampled_from(["step", "ramp", "bump"]))
def test_road_events(height, length, speed, start, side, down, kind):
    from fullcar.generated import full8

    positions = full8.road_input_positions(POSITIONS)
    make = {"step": lambda: road.step(height, positions, speed, start, side, down),
            "ramp": lambda: road.ramp(height, length, positions, speed, start, side, down),
            "bump": lambda: road.bump(height, length, positions, speed, start, side, down)}[kind]
    event = answers_clearly(make)
    if event is not None:
        assert all_finite(event.displacement(np.linspace(0.0, 1.0, 11)))


@CASES
@given(delay=ANY, order=ANY)
def test_pade_delay(delay, order):
    block = answers_clearly(lambda: road.pade_delay(delay, order))
    if block is not None:
        assert all_finite(block.A)


@CASES
@given(name=st.sampled_from(["m1", "k2", "c2", "L1", "bogus"]), value=ANY)
def test_with_values(name, value):
    params = answers_clearly(lambda: default_parameters("full8").with_values({name: value}))
    if params is not None:
        assert math.isfinite(params[name])


@settings(max_examples=150, derandomize=True, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(model=st.sampled_from(["full8", "quarter2", "nosuch", 3, None]),
       params=st.one_of(ANY, st.none(), st.builds(lambda changes: {**default_parameters("quarter2"), **changes},
                                                  st.dictionaries(st.sampled_from(["m_s", "k_s", "c_s", "x"]), ANY,
                                                                  max_size=2))),
       seat=st.sampled_from(["drop", "lump", "keep", 1]),
       scale=st.sampled_from([1.0, 1e-150, 1e150, 1e-300, 1e300]))
def test_vehicle_and_modes(model, params, seat, scale):
    if params is None and model == "quarter2":
        params = {k: v * (scale if k.startswith("k") else 1.0) for k, v in default_parameters("quarter2").items()}
    car = answers_clearly(lambda: Vehicle(model, params, seat=seat))
    if car is not None:
        modes = answers_clearly(car.modes)
        if modes is not None:
            assert all(math.isfinite(m.frequency_hz) and m.frequency_hz > 0 for m in modes)


@CASES
@given(name=st.sampled_from(["m_s", "k_s", "c_s", "k_t"]), value=ANY)
def test_vehicle_parameter_values(name, value):
    """One value of a plain mapping replaced by anything: Vehicle's validation answers, and modes too."""
    params = {**default_parameters("quarter2"), name: value}
    car = answers_clearly(lambda: Vehicle("quarter2", params))
    if car is not None:
        modes = answers_clearly(car.modes)
        if modes is not None:
            assert all(math.isfinite(m.frequency_hz) and m.frequency_hz > 0 for m in modes)


@CASES
@given(speed=ANY, road_class=ANY, step_height=ANY, n_frequencies=ANY)
def test_paper_setup(speed, road_class, step_height, n_frequencies):
    from fullcar.paper.reproduce import PaperSetup

    answers_clearly(lambda: PaperSetup(speed=speed, road_class=road_class, step_height=step_height,
                                       n_frequencies=n_frequencies))


@CASES
@given(fmt=ANY, output=st.sampled_from([None, 3, ""]), model=st.sampled_from(["quarter2", "nosuch", 5]))
def test_export_matrices(fmt, output, model):
    from fullcar.export import export_matrices

    text = answers_clearly(lambda: export_matrices(model, None, fmt, output))
    if text is not None:
        assert "NaN" not in text and "Infinity" not in text


@CASES
@given(weights=st.one_of(ANY, st.dictionaries(st.one_of(st.sampled_from(["y5_ddot", "u1_force"]), st.text(max_size=3)),
                                              ANY, max_size=3)))
def test_weights_mapping(weights):
    from fullcar.validation import weights_mapping

    checked = answers_clearly(lambda: weights_mapping("output_weights", weights, ("y5_ddot", "u1_force")))
    if checked is not None:
        assert all(0 <= w <= 1e30 for w in checked.values())


@pytest.mark.parametrize("text", ["", "a\0b", "/dev/zero", "/nonexistent/x.toml"])
def test_parameters_from_file_paths(text):
    from fullcar.parameters import parameters_from_file

    answers_clearly(lambda: parameters_from_file(text, "full8"))
