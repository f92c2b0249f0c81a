"""Semi-active schemes and laws: the scheme kind, each law's demand, a dissipative clipped force."""

import numpy as np
import pytest

from fullcar.analysis.nonlinear import simulate_limits, simulate_road_limits
from fullcar.design import design, load_scheme, scheme_names, semi_active_law
from fullcar.errors import InputError
from fullcar.limits import default_limits
from fullcar.road import RoadSpectrum, step
from fullcar.vehicle import Vehicle


def test_semi_active_schemes_are_their_own_kind():
    assert scheme_names("semi-active") == ["clipped-optimal", "groundhook", "hybrid", "skyhook"]
    assert "skyhook" not in scheme_names()
    assert load_scheme("hybrid").semi_active.mix == 0.5
    with pytest.raises(InputError, match="semi-active; use fullcar.design.semi_active_law"):
        design(Vehicle("quarter2"), "skyhook")


def test_a_bad_semi_active_table_reports_every_problem(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[scheme]\nname = "x"\nkind = "semi-active"\n[semi_active]\nlaw = "hybrid"\nsky = -1.0\n'
                    'colour = 2\n')
    with pytest.raises(InputError) as info:
        load_scheme(path)
    problems = info.value.problems
    assert any("sky = -1.0: must be a number in [0, 1e+06]" in p for p in problems)
    assert any("colour: unknown key" in p for p in problems)
    assert any("ground: required for law = 'hybrid'" in p for p in problems)


def test_skyhook_and_groundhook_demand_what_their_definitions_say():
    """Skyhook −c v_body over the corner; groundhook +c v_wheel, read off the kinematics by hand (full8)."""
    car = Vehicle("full8")
    sky, ground = semi_active_law(car, "skyhook"), semi_active_law(car, "groundhook")
    nq = 8
    x = np.zeros(16)
    x[nq + 4], x[nq + 5], x[nq + 6], x[nq + 0] = 0.3, 0.1, -0.2, 0.5   # heave, roll, pitch rates; wheel 1
    a, b = car.params["L1"], car.params["B"] / 2
    body_over_corner1 = 0.3 + b * 0.1 - a * -0.2  # y5_dot + (B/2) y6_dot − L1 y7_dot
    assert sky.gain[0] @ x == pytest.approx(-2500.0 * body_over_corner1, rel=1e-12)
    assert ground.gain[0] @ x == pytest.approx(2000.0 * 0.5, rel=1e-12)


@pytest.mark.parametrize("scheme", ["skyhook", "groundhook", "hybrid", "clipped-optimal"])
def test_the_clipped_semi_active_force_is_dissipative_on_every_sample(scheme):
    """Each law on a rough road and over a step: f·v <= 0 and |f| within [c_min |v|, c_max |v|] on every sample."""
    car = Vehicle("full8")
    limits = default_limits(car)
    law = semi_active_law(car, scheme)
    rough = simulate_road_limits(car, RoadSpectrum.from_class("D"), 20.0, 1.0, limits, fs=500.0, seed=4,
                                 semi_active=law)
    hit = simulate_limits(car, step(0.05, car.road_input_positions(), 20.0, start=0.05), np.linspace(0, 1, 501),
                          limits, semi_active=law)
    c_min, c_max = limits.corners[0].damping_range
    for response in (rough, hit):
        f, v = response.damper_force, response.travel_rate
        assert np.all(f * v <= 1e-12 * np.abs(f * v).max())
        assert np.all(np.abs(f) >= c_min * np.abs(v) * (1 - 1e-9) - 1e-9)
        assert np.all(np.abs(f) <= c_max * np.abs(v) * (1 + 1e-9) + 1e-9)
        assert np.abs(f).max() > 50
