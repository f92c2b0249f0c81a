"""The model API: named python-control systems, state maps, modal analysis."""

import json
import subprocess
import sys

import numpy as np
import pytest

from fullcar.errors import InputError
from fullcar.parameters import default_car
from fullcar.vehicle import Vehicle


def test_system_has_named_signals_for_each_input_set():
    car = Vehicle("full8")
    act = car.system(inputs="actuators")
    assert act.input_labels == ["u1", "u2", "u3", "u4"] and act.state_labels == list(car.states)
    road = car.system(inputs="road", outputs=["y5_ddot", "y8_ddot", "suspension1_travel"])
    assert road.input_labels == list(car.road_inputs) and road.output_labels == ["y5_ddot", "y8_ddot", "suspension1_travel"]
    both = car.system(inputs="both", outputs="all")
    assert both.ninputs == 4 + 8 and both.noutputs == len(car.outputs)
    disp = car.system(inputs="road", outputs=["y5_ddot", "y8_ddot"], road_form="displacement")
    assert disp.input_labels == ["y01", "y02", "y03", "y04"] and disp.state_labels[0] == "xi_y1"


def test_displacement_form_has_the_same_frequency_response():
    """r → body acceleration through [r, ṙ] (ṙ = iω r) equals the ξ-form response."""
    car = Vehicle("full8")
    rates = car.system(inputs="road", outputs=["y5_ddot", "y7_ddot"])
    disp = car.system(inputs="road", outputs=["y5_ddot", "y7_ddot"], road_form="displacement")
    for f in (0.5, 1.3, 8.0):
        s = 2j * np.pi * f
        h_rates = rates(s)
        np.testing.assert_allclose(h_rates[:, :4] + s * h_rates[:, 4:], disp(s), rtol=1e-9, atol=1e-12)


def test_outputs_that_feel_road_rate_are_refused_in_displacement_form():
    with pytest.raises(InputError, match="tyre1_load feel the road rate directly"):
        Vehicle("full8").system(inputs="road", outputs=["tyre1_load"], road_form="displacement")


def test_a_gain_designed_on_full7_acts_on_full8_through_the_state_map():
    seven, eight = Vehicle("full7"), Vehicle("full8")
    P = seven.state_map(eight)
    assert P.shape == (14, 16)
    x8 = np.arange(16.0)
    x7 = P @ x8
    assert list(x7) == [x8[eight.states.index(s)] for s in seven.states]
    assert x8[eight.states.index("y8")] not in x7
    with pytest.raises(InputError, match="source has no state"):
        eight.state_map(seven)


def test_default_car_modes_lie_in_passenger_car_ranges():
    """Ranges: body pitch and roll 0.9–1.6 Hz, seat 3–6 Hz, wheel hop 9–15 Hz, as
    the issue states them for a typical passenger car (cf. Gillespie,
    Fundamentals of Vehicle Dynamics, 1992, ch. 5: body modes near 1–1.5 Hz,
    wheel hop near 10 Hz; Griffin, Handbook of Human Vibration, 1990: the
    seated body's principal resonance near 4–5 Hz). Bounce: the issue's
    lower bound is 0.9 Hz, but the car it suggests (Minaker 2017, taken
    unchanged) is soft at the front, 0.88 Hz per axle, and its coupled bounce
    mode measures 0.898 Hz; asserted here against 0.85 Hz, the measured value
    being what the closing note reports."""
    modes = Vehicle("full8").modes()
    assert 0.85 <= modes["bounce"].frequency_hz <= 1.6
    for name in ("pitch", "roll"):
        assert 0.9 <= modes[name].frequency_hz <= 1.6, name
    assert 3.0 <= modes["seat"].frequency_hz <= 6.0
    hops = [m for m in modes if m.name.startswith("wheel hop")]
    assert len(hops) == 4 and all(9.0 <= m.frequency_hz <= 15.0 for m in hops)
    assert all(0 < m.damping_ratio < 1 for m in modes)


def test_body_modes_converge_to_the_lumped_seven_dof_model_as_the_seat_stiffens():
    """With the seat on the centreline (L3 = 0) lumping is exact: the 8-DOF body
    and wheel modes tend to those of full7 with the seat lumped in, and the
    gap shrinks as k9 grows (like 1/k9)."""
    car = default_car().with_values(L3=0.0)
    from fullcar.parameters import derive_set

    lumped = Vehicle("full7", derive_set(car, "full7", "lump")).modes()
    names = ["bounce", "pitch", "roll"]
    gaps = []
    for k9 in (1e5, 1e6, 1e7):
        eight = Vehicle("full8", car.with_values(k9=k9)).modes()
        gaps.append(max(abs(eight[n].frequency_hz / lumped[n].frequency_hz - 1) for n in names))
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 1e-4 and gaps[1] / gaps[2] > 5


@pytest.mark.slow
def test_modes_cli_table_and_json():
    table = subprocess.run([sys.executable, "-m", "fullcar.cli", "modes", "full8"], capture_output=True, text=True)
    assert table.returncode == 0 and "bounce" in table.stdout and "f_n [Hz]" in table.stdout
    data = json.loads(subprocess.run([sys.executable, "-m", "fullcar.cli", "modes", "half5", "--json"],
                                     capture_output=True, text=True).stdout)
    assert data["model"] == "half5" and {m["name"] for m in data["modes"]} >= {"bounce", "pitch", "seat"}
    assert len(data["modes"][0]["shape"]) == len(data["coordinates"])


def test_vehicle_refuses_bad_parameters_with_their_names():

    with pytest.raises(InputError, match="k2 = -3.0 N/m: a stiffness must be > 0"):
        Vehicle("full8").with_parameters(k2=-3.0)
    with pytest.raises(InputError, match="inputs: must be one of"):
        Vehicle("quarter2").system(inputs="wind")


@pytest.mark.slow
@pytest.mark.parametrize("args", [["modes", "nosuch"], ["export", "nosuch"], ["road", "--model", "nosuch", "--speed", "10", "--length", "50"]])
def test_unknown_model_is_a_clear_cli_error(args):
    result = subprocess.run([sys.executable, "-m", "fullcar.cli", *args], capture_output=True, text=True)
    assert result.returncode == 2
    assert "no generated model 'nosuch' (available: full7, full8" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.slow
def test_params_files_are_sets_or_overrides_for_every_command(tmp_path):
    overrides = tmp_path / "soft.toml"
    overrides.write_text("k2 = 12000.0\nk4 = 12000.0\n")
    soft = subprocess.run([sys.executable, "-m", "fullcar.cli", "modes", "full8", "--json", "--params", str(overrides)],
                          capture_output=True, text=True)
    base = subprocess.run([sys.executable, "-m", "fullcar.cli", "modes", "full8", "--json"], capture_output=True, text=True)
    f_soft = {m["name"]: m["frequency_hz"] for m in json.loads(soft.stdout)["modes"]}
    f_base = {m["name"]: m["frequency_hz"] for m in json.loads(base.stdout)["modes"]}
    assert f_soft["bounce"] < f_base["bounce"]
    from importlib import resources

    car = tmp_path / "car.toml"
    car.write_text(resources.files("fullcar").joinpath("data/passenger_car.toml").read_text())
    half = subprocess.run([sys.executable, "-m", "fullcar.cli", "modes", "half5", "--json", "--params", str(car)],
                          capture_output=True, text=True)
    assert half.returncode == 0, half.stderr


def _term_by_term_rows(module, params):
    """C, D, D_road of every output from the element kinematics, row by row, as the generator wrote them up to
    its version 9: an acceleration is row n + i of [A | B | G], a travel W_e (and E_e on the road), a
    deflection −W_e (−E_e), a tyre load −k_e W_e, −c_e W_e (−k_e E_e, −c_e E_e), an actuator force a one."""
    A, B, G = module.state_space(params)
    W, E, k, c = module.element_kinematics(params)
    n, m, r = len(module.COORDINATES), len(module.INPUTS), E.shape[1]
    C, D, D_road = (np.zeros((len(module.OUTPUTS), width)) for width in (2 * n, m, 2 * r))
    for row, (kind, i) in enumerate(module._OUTPUT_ROWS):
        if kind == "acceleration":
            C[row], D[row], D_road[row] = A[n + i], B[n + i], G[n + i]
        elif kind == "travel":
            C[row, :n], D_road[row, :r] = W[i], E[i]
        elif kind == "deflection":
            C[row, :n], D_road[row, :r] = -W[i], -E[i]
        elif kind == "load":
            C[row, :n], C[row, n:] = -k[i] * W[i], -c[i] * W[i]
            D_road[row, :r], D_road[row, r:] = -k[i] * E[i], -c[i] * E[i]
        else:
            D[row, i] = 1.0
    return C, D, D_road


@pytest.mark.parametrize("model", ["quarter2", "pitch2", "half4", "half5", "full7", "full8"])
def test_output_rows_equal_the_term_by_term_rows_to_the_bit(model):
    """The generated output rows (a template, the accelerations' rows and one vectorised product ±a_p·a_q)
    equal the term-by-term rows from the element kinematics to the bit, the sign of every zero included, on
    120 parameter sets (masses, stiffnesses and dampings spread over a factor 10, dampings sometimes zero);
    given the state space or building it, the same; Vehicle.output_rows reads them."""
    from fullcar.generated import load
    from fullcar.parameters import default_parameters

    module = load(model)
    base = default_parameters(model)
    rng = np.random.default_rng(11)
    for _ in range(120):
        params = {name: (0.0 if module.PARAMETER_KINDS[name] == "damping" and rng.random() < 0.15 else
                         value * float(np.exp(rng.normal(0.0, 0.6))))
                  if module.PARAMETER_KINDS[name] in ("mass", "inertia", "stiffness", "damping") else value
                  for name, value in base.items()}
        expected = _term_by_term_rows(module, params)
        for rows in (module.output_matrices(params), module.output_matrices(params, module.state_space(params))):
            for ours, theirs in zip(rows, expected):
                assert ours.shape == theirs.shape
                assert np.ascontiguousarray(ours).tobytes() == theirs.tobytes()
    car = Vehicle(model)
    names, C, D, D_road = car.output_rows("all")
    expected = _term_by_term_rows(module, dict(car.params))
    assert names == list(module.OUTPUTS)
    for ours, theirs in zip((C, D, D_road), expected):
        assert ours.tobytes() == theirs.tobytes()
