"""Parameter sets: provenance, derivation rules for the family, and validation errors."""

import math

import pytest

from fullcar.errors import InputError
from fullcar.generated import MODELS, load
from fullcar.parameters import default_car, default_parameters, derive_set, load_parameter_set, validate

CAR_FILE = """
[set]
name = "mine"
model = "quarter2"

[values.m_s]
value = 400.0
unit = "kg"
source = "scale"
{more}
"""


def test_default_car_has_unit_and_source_for_every_value():
    car = default_car()
    assert car.model == "full8" and len(car) == len(load("full8").PARAMETERS)
    for entry in car.entries():
        assert entry.unit == load("full8").UNITS[entry.name]
        assert entry.source.startswith("[M]") or entry.source.startswith("[E]")


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("seat", ["drop", "lump"])
def test_every_model_has_a_valid_default_set(model, seat):
    params = default_parameters(model, seat)
    assert set(params) == set(load(model).PARAMETERS)
    validate(params)


def test_lumping_conserves_mass_and_first_moment():
    car, seven = default_car(), default_parameters("full7", "lump")
    assert seven["m5"] == car["m5"] + car["m8"]
    # The axles are measured from the combined centre of mass: the static
    # moment of body + seat about it vanishes, and the wheelbase is unchanged.
    x_body, x_seat = seven["L1"] - car["L1"], seven["L1"] - car["L1"] - car["L4"]
    assert car["m5"] * x_body + car["m8"] * x_seat == pytest.approx(0, abs=1e-9)
    assert seven["L1"] + seven["L2"] == pytest.approx(car["L1"] + car["L2"])
    mu = car["m5"] * car["m8"] / (car["m5"] + car["m8"])
    assert seven["m7"] == pytest.approx(car["m7"] + mu * car["L4"] ** 2)
    # The default car is split so that lumping gives back Minaker's inertias.
    assert seven["m6"] == pytest.approx(818, abs=0.1) and seven["m7"] == pytest.approx(3267, abs=0.1)


def test_half_and_quarter_rules():
    car, half = default_car(), default_parameters("half5")
    assert half["m_b"] == car["m5"] / 2 and half["I_p"] == car["m7"] / 2
    assert (half["m_f"], half["k_f"], half["k_tr"]) == (car["m1"], car["k2"], car["k5"])  # driver's (left) side
    assert half["m_s"] == car["m8"] and half["l_s"] == car["L4"]
    quarter = default_parameters("quarter2")
    assert quarter["m_s"] == pytest.approx(car["m5"] / 2 * car["L2"] / (car["L1"] + car["L2"]))
    pitch = default_parameters("pitch2")
    series = car["k1"] * car["k2"] / (car["k1"] + car["k2"])
    assert pitch["k_f"] == pytest.approx(2 * series)


def test_users_load_their_own_set_and_override_single_values(tmp_path):
    more = "".join(f'\n[values.{n}]\nvalue = {v}\nunit = "{u}"\nsource = "mine"\n' for n, v, u in [
        ("m_u", 40.0, "kg"), ("k_s", 2e4, "N/m"), ("c_s", 1500.0, "N*s/m"), ("k_t", 2e5, "N/m"), ("c_t", 0.0, "N*s/m")])
    path = tmp_path / "car.toml"
    path.write_text(CAR_FILE.format(more=more))
    params = load_parameter_set(path)
    assert params["m_s"] == 400.0 and params.entry("k_t").source == "mine"
    stiffer = params.with_values(k_s=3e4)
    assert stiffer["k_s"] == 3e4 and stiffer.entry("k_s").source == "override" and params["k_s"] == 2e4
    with pytest.raises(InputError, match="'k_x': unknown parameter of quarter2"):
        params.with_values(k_x=1.0)


def problems(params, model):
    with pytest.raises(InputError) as info:
        validate(params, model)
    return info.value.problems


@pytest.mark.parametrize("name, value, message", [
    ("m1", 0.0, "m1 = 0.0 kg: a mass must be > 0"),
    ("m6", -5.0, "m6 = -5.0 kg*m^2: an inertia must be > 0"),
    ("k2", -1.0, "k2 = -1.0 N/m: a stiffness must be > 0"),
    ("c2", -1.0, "c2 = -1.0 N*s/m: a damping must be >= 0"),
    ("k9", math.inf, "k9 = inf: must be finite"),
    ("B", math.nan, "B = nan: must be finite"),
    ("m8", "heavy", "m8 = 'heavy': must be a number"),
])
def test_each_invalid_value_gets_its_specific_error(name, value, message):
    params = default_car().to_dict() | {name: value}
    assert any(p.startswith(message) for p in problems(params, "full8"))


def test_missing_unknown_and_all_at_once():
    params = default_car().to_dict()
    del params["k4"]
    params["k10"] = 1.0
    params["m1"] = -1.0
    found = problems(params, "full8")
    assert any(p.startswith("k4: missing") for p in found)
    assert any(p.startswith("'k10': unknown parameter") for p in found)
    assert any("m1 = -1.0 kg" in p for p in found)


def test_geometry_is_checked():
    car = default_car()
    outside = problems(car.to_dict() | {"L3": 1.2}, "full8")
    assert any("point body.seat_mount at (x, y) = (-0.3, 1.2) m lies outside the footprint" in p for p in outside)
    behind = problems(car.to_dict() | {"L1": -0.2}, "full8")
    assert any("centre of mass must lie between the axles" in p for p in behind)
    # A new axle distance makes a new wheelbase; the car's stated one is checked only where it is stated.
    longer = car.with_values(L2=1.796)
    validate(longer)
    assert not longer.checks and car.with_values(k2=2e4).checks == car.checks
    with pytest.raises(InputError, match="wheelbase from the axle distances is 2.985 m, the set states 2.885 m"):
        validate(longer, checks=car.checks)


def test_stated_tracks_are_checked_against_the_contacts():
    """A set's stated front and rear tracks against its contacts' lateral spread (m): for full8, one tread B
    for both axles, so B against the stated tracks' mean (1.595 + 1.631) / 2 = 1.613 m, to 1e-6."""
    car = default_car()
    validate(car)  # B = 1.613 m, the mean
    wide = car.with_values(B=1.7)
    with pytest.raises(InputError, match=r"the track \(one for both axles\) is 1.7 m; the set states 1.595 m front "
                                         r"and 1.631 m rear, mean 1.613 m"):
        validate(wide, checks=car.checks)
    validate(car.with_values(B=1.613 + 5e-7), checks=car.checks)  # within the 1e-6 tolerance


def test_file_errors_name_the_entry(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[set]\nmodel = "quarter2"\n[values.m_s]\nvalue = 400.0\nunit = "kg"\n[values.k_s]\nvalue = "x"\nunit = "N/m"\nsource = "?"\n')
    with pytest.raises(InputError) as info:
        load_parameter_set(path)
    text = str(info.value)
    assert "values.m_s: needs value, unit and source" in text and "values.k_s: value must be a number" in text
    path.write_text(CAR_FILE.format(more="").replace('unit = "kg"', 'unit = "g"'))
    with pytest.raises(InputError, match="m_s: unit 'g' given, the model uses 'kg'"):
        load_parameter_set(path)


def test_derivation_names_what_the_source_set_lacks():
    """The rules read structure: a full7 set (a full car) carries to half4, but
    half5 needs a seat that full7 has not, and a half car is no full car."""
    half4 = derive_set(default_parameters("full7"), "half4")
    assert half4["m_b"] == default_parameters("full7")["m5"] / 2
    with pytest.raises(InputError, match=r"half5 has 1 seat\(s\), full7's set none; no rule derives"):
        derive_set(default_parameters("full7"), "half5")
    with pytest.raises(InputError, match="the rules carry a full car's set .* half4 is not one"):
        derive_set(default_parameters("half4"), "quarter2")


def test_cached_default_sets_equal_a_fresh_parse_and_cannot_be_changed():
    """The default car is parsed once; every model's set is derived once and shared (a Vehicle per case
    costs no TOML parse). Reference: the shipped file parsed again and derived again."""
    from importlib import resources

    text = resources.files("fullcar").joinpath("data/passenger_car.toml").read_text(encoding="utf-8")
    fresh = load_parameter_set(text=text)
    for model in MODELS:
        for seat in ("drop", "lump"):
            cached = default_parameters(model, seat)
            assert cached is default_parameters(model, seat)
            again = derive_set(fresh, model, seat)
            assert [(p.name, p.value, p.unit, p.source) for p in cached.entries()] == \
                   [(p.name, p.value, p.unit, p.source) for p in again.entries()]
    params = default_parameters("full8")
    with pytest.raises(TypeError):
        params["m5"] = 1.0
    changed = params.with_values(m5=1500.0)
    assert changed["m5"] == 1500.0 and default_parameters("full8")["m5"] == fresh["m5"]
