"""`fullcar params MODEL` writes a complete parameter set for any model, and parameter files
report every problem at once, in the user's file and line.

The model: full8 with a second (passenger) seat mounted at (−L4, −L3), the
driver's mirror image, written here as a user's spec (``full9``). Reference:
the default car itself: every value the rules carry equals the car's, the
second seat starts as the driver's, and ``modes --params`` reads the file back
giving the same frequencies as the set the function returns.
"""

import json

import pytest

from fullcar.derive.spec import model_path
from fullcar.errors import InputError
from fullcar.parameters import default_car, default_parameters, load_parameter_set, parameter_template, \
    parameters_from_file

PASSENGER = '''
[[parameters]]
name = "m9"
kind = "mass"
description = "mass of passenger seat and passenger"

[[parameters]]
name = "k10"
kind = "stiffness"
description = "passenger seat cushion stiffness"

[[parameters]]
name = "c10"
kind = "damping"
description = "passenger seat cushion damping"

[[coordinates]]
name = "y9"
kind = "translation"

[[bodies]]
name = "passenger_seat"
mass = "m9"
heave = "y9"

[[elements]]
name = "passenger_cushion"
role = "seat"
upper = "passenger_seat"
lower = "body.passenger_mount"
stiffness = "k10"
damping = "c10"
'''


def _full9(tmp_path):
    text = model_path("full8").read_text().replace('name = "full8"', 'name = "full9"')
    text = text.replace('[[bodies.points]]\nname = "seat_mount"',
                        '[[bodies.points]]\nname = "passenger_mount"\nx = "-L4"\ny = "-L3"\n\n'
                        '[[bodies.points]]\nname = "seat_mount"')
    path = tmp_path / "full9.toml"
    path.write_text(text + PASSENGER)
    return path


@pytest.mark.slow
def test_params_of_a_two_seat_model_is_a_file_modes_accepts(tmp_path, cli, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _full9(tmp_path)
    written = cli("params", "full9.toml", "-o", "full9-params.toml")
    assert written.returncode == 0, written.stderr
    params = load_parameter_set("full9-params.toml")
    car = default_car()
    assert params.model == "full9" and len(params) == len(car) + 3
    assert all(params[n] == car[n] for n in car)  # every carried value is the car's
    assert (params["m9"], params["k10"], params["c10"]) == (car["m8"], car["k9"], car["c9"])
    assert params.entry("m9").source.startswith("template: as seat, the first seat")
    modes = cli("modes", "full9.toml", "--params", "full9-params.toml", "--json")
    assert modes.returncode == 0, modes.stderr
    names = [m["name"] for m in json.loads(modes.stdout)["modes"]]
    # Two equal seats side by side move together and against each other: named as the pair, not "#2".
    assert len(names) == 9 and not any("#" in n for n in names)
    assert {"seat (passenger_seat − seat)", "seat (passenger_seat + seat)"} <= set(names)


def test_every_shipped_model_has_a_template_that_loads_as_its_default_set():
    for model in ("quarter2", "pitch2", "half4", "half5", "full7", "full8"):
        params = load_parameter_set(text=parameter_template(model))
        assert params.to_dict() == default_parameters(model).to_dict(), model


def test_overrides_move_the_geometry_and_report_every_problem_with_its_line(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text("L1 = 1.3\nL2 = 1.7\n")
    params = parameters_from_file(path, "full7")
    assert params["L1"] + params["L2"] == pytest.approx(3.0)  # the wheelbase follows L1 + L2
    path.write_text("k2 = 2e4\nkk = 1.0\nc2 = -5.0\nm1 = 'heavy'\n")
    with pytest.raises(InputError) as info:
        parameters_from_file(path, "full7")
    problems = info.value.problems
    assert str(path) in str(info.value)
    assert any(p.startswith("line 2: 'kk': unknown parameter of full7") for p in problems)
    assert any(p.startswith("line 3: c2 = -5.0 N*s/m: a damping must be >= 0") for p in problems)
    assert any(p.startswith("line 4: m1: expected a number") for p in problems)


def test_a_stated_wheelbase_is_checked_where_the_user_states_it(tmp_path):
    text = parameter_template("full7").replace("value = 1.189", "value = 1.3", 1)
    with pytest.raises(InputError, match=r"line \d+: geometry: wheelbase from the axle distances is 2.996 m"):
        path = tmp_path / "stated.toml"
        path.write_text(text)
        load_parameter_set(path)
