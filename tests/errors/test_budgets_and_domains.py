"""Sizes have budgets checked before any work, speeds their physical range everywhere, and resource
exhaustion is one line.

The hostile-input pass: ``simulate --duration 1e9`` asked for 1.82 TiB,
``--fs 1e6 --duration 6`` hung, ``compare --time-domain 1e9`` likewise, and
``compare --speed 1e6``, ``design --speed 1e6``/``1e-9`` and sweep
``speeds = [1e6]`` gave numbers (NaN after a RuntimeWarning, or exit 0).
Each refusal here is checked to come before the expensive step: the road
synthesis, the first design, the first case.
"""

from __future__ import annotations

import pytest

import fullcar.analysis.timesim as timesim
import fullcar.cli as cli
import fullcar.design.compare as compare_module
from fullcar.errors import InputError
from fullcar.paper.reproduce import PaperSetup
from fullcar.road import RoadSpectrum, class_gd0, class_letter
from fullcar.sweep.spec import parse_spec
from fullcar.validation import MAX_TIME_SAMPLES, time_samples
from fullcar.vehicle import Vehicle
from hardening_support import assert_clear_error


def forbid(monkeypatch, module, name):
    def forbidden(*args, **kwargs):
        raise AssertionError(f"{name} ran before the input was refused")

    monkeypatch.setattr(module, name, forbidden)


@pytest.mark.parametrize("argv, fragment", [
    (["--duration", "1e9"], "--duration: 1e+09 s at 500 Hz is 5e+11 samples; at most 1,000,000"),
    (["--fs", "1e9"], "give --duration <= 0.001 s at this rate"),
    (["--fs", "1e6", "--duration", "6"], "6e+06 samples"),
])
def test_simulate_beyond_the_sample_budget_is_refused_before_the_road_is_drawn(argv, fragment, monkeypatch, capsys,
                                                                                tmp_path):
    forbid(monkeypatch, timesim, "wheel_realisations")
    code = cli.main(["simulate", "full8", *argv, "-o", str(tmp_path / "out")])
    assert_clear_error(code, capsys.readouterr().err, fragment, "several shorter runs")
    assert not (tmp_path / "out").exists()


def test_the_budget_is_a_limit_not_a_guess():
    """At the limit the count is accepted; one sample more is refused (duration × fs × realisations)."""
    assert time_samples("duration", MAX_TIME_SAMPLES / 500.0, 500.0) == MAX_TIME_SAMPLES
    with pytest.raises(InputError, match="at most 1,000,000"):
        time_samples("duration", (MAX_TIME_SAMPLES + 1) / 500.0, 500.0)
    with pytest.raises(InputError, match=r"× 11 realisations is 1.1e\+06 samples"):
        time_samples("duration", MAX_TIME_SAMPLES / 5000.0, 500.0, realisations=11)


@pytest.mark.parametrize("argv, fragment", [
    (["--time-domain", "1e9"], "time_domain: 1e+09 s at 500 Hz"),
    (["--speed", "1e6"], "speed: must be between 0.1 and 100 m/s"),
    (["--speed", "1e-9"], "speed: must be between 0.1 and 100 m/s"),
])
def test_compare_refuses_sizes_and_speeds_before_the_first_design(argv, fragment, monkeypatch, capsys, tmp_path):
    forbid(monkeypatch, compare_module, "design")
    code = cli.main(["compare", "--plant", "quarter2", "--design-model", "quarter2", *argv, "-o", str(tmp_path)])
    assert_clear_error(code, capsys.readouterr().err, fragment)


@pytest.mark.parametrize("speed", ["1e6", "1e-9"])
def test_design_outside_the_speed_range_is_refused(speed, capsys):
    code = cli.main(["design", "quarter2", "--scheme", "comfort", "--speed", speed])
    assert_clear_error(code, capsys.readouterr().err, "speed: must be between 0.1 and 100 m/s")


def test_a_sweep_with_a_speed_outside_the_range_is_refused_with_its_other_problems():
    with pytest.raises(InputError) as info:
        parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "speeds": [20.0, 1e6]})
    assert info.value.problems == ["speeds[1]: must be between 0.1 and 100 m/s (0.36 to 360 km/h), got 1e+06 m/s"]


@pytest.mark.parametrize("error, fragment", [
    (MemoryError, "out of memory"),
    (RecursionError, "nested too deeply"),
])
def test_memory_and_recursion_errors_are_one_line_with_exit_2(error, fragment, monkeypatch, capsys):
    def exhausted(args):
        raise error()

    monkeypatch.setattr(cli, "_export", exhausted)
    cli._parser.cache_clear()
    try:
        code = cli.main(["export", "quarter2"])
    finally:
        cli._parser.cache_clear()
    assert_clear_error(code, capsys.readouterr().err, fragment)


def test_road_classes_c_and_C_are_one_road():
    """The spectrum is the same; the places that keep the class keep one spelling, and a sweep listing both
    is refused instead of running the same road twice under two labels."""
    assert class_letter("c") == class_letter(" C ") == "C" and class_gd0("c") == class_gd0("C")
    assert RoadSpectrum.from_class("c") == RoadSpectrum.from_class("C")
    assert PaperSetup(road_class="c").road_class == "C"
    spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "roads": ["c", "D"]})
    assert [road for _, road, _ in spec.groups()] == ["C", "D"]
    with pytest.raises(InputError, match="a class listed twice"):
        parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "roads": ["C", "c"]})


def test_every_speed_taking_function_shares_the_range():
    car = Vehicle("quarter2")
    road = RoadSpectrum.from_class("C")
    from fullcar.analysis import covariance_rms, road_response, simulate_road
    from fullcar.road import cross_spectral_matrix, road_model

    calls = {
        "covariance_rms": lambda v: covariance_rms(car, road, v, ["z_s_ddot"]),
        "road_response": lambda v: road_response(car, road, v, [1.0], "z_s"),
        "simulate_road": lambda v: simulate_road(car, road, v, 1.0),
        "cross_spectral_matrix": lambda v: cross_spectral_matrix(road, car.road_input_positions(), v, [1.0]),
        "road_model": lambda v: road_model(car.road_input_positions(), ["z_r"], "independent", speed=v),
    }
    for name, call in calls.items():
        for speed in (1e-9, 1e6, 1e9):
            with pytest.raises(InputError, match="speed: must be between 0.1 and 100 m/s"):
                call(speed)
