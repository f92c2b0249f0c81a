"""Limits as data: the default car's table, per-corner overrides read through CORNERS, one error per bad limit."""

import math

import pytest

from fullcar.errors import InputError
from fullcar.limits import default_limits, limits_from_table, load_limits, static_element_forces
from fullcar.vehicle import Vehicle


def test_default_car_limits_reach_every_corner_by_its_side():
    car = Vehicle("full8")
    limits = default_limits(car)
    assert [c.bump_clearance for c in limits.corners] == [0.08] * 4
    assert limits.corners[0].damper[-1] == (1.0, 845.0) and limits.corners[2].damper[-1] == (1.0, 1014.0)
    assert all(c.tyre_lift_off and c.force_limit == 3000.0 for c in limits.corners)


def test_a_corner_table_overrides_one_corner_named_by_its_suspension_element(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text("[limits.front]\nbump_clearance = 0.07\n[limits.corners.suspension4]\nbump_clearance = 0.05\n")
    limits = load_limits(path, Vehicle("full8"))
    assert [c.bump_clearance for c in limits.corners] == [0.07, 0.07, 0.07, 0.05]
    assert math.isinf(limits.corners[0].rebound_clearance)


def test_bad_limits_give_one_clear_error_each_all_at_once():
    table = {"front": {"bump_clearance": 0.0, "rebound_clearance": -0.02,
                       "damper": [[-1.0, -300.0], [0.0, 0.0], [0.5, 400.0], [1.0, 350.0]],
                       "bump_stop": [[0.0, 0.0], [0.02, 1000.0], [0.01, 3000.0]],
                       "actuator_force_limit": -5.0, "colour": "red"},
             "corners": {"suspension9": {}}}
    with pytest.raises(InputError) as info:
        limits_from_table(table, Vehicle("full8"))
    problems = info.value.problems
    expected = ["colour: unknown key", "suspension9: not a corner", "bump_clearance = 0 m: the stop is inside the "
                "static deflection", "rebound_clearance = -0.02 m: negative clearance",
                "bump_stop: the penetrations must increase strictly", "damper: the force must not fall",
                "actuator_force_limit = -5 N: must be > 0"]
    for text in expected:
        assert sum(text in p for p in problems) == 1, (text, problems)
    assert len(problems) == len(expected)


def test_static_forces_carry_the_car_on_its_tyres():
    """Σ static tyre loads = total mass × g (an independent check: the masses of the parameter set)."""
    car = Vehicle("full8")
    module = car.module
    tyres = [module.ELEMENTS.index(c["tyre"]) for c in module.CORNERS]
    mass = sum(car.params[m] for m in ("m1", "m2", "m3", "m4", "m5", "m8"))
    assert sum(static_element_forces(car)[tyres]) == pytest.approx(mass * 9.80665, rel=1e-12)
