"""Modal frequency responses (fullcar.analysis.frequency).

References: control.frequency_response of the named python-control system
(an independent evaluation) on every shipped model, open and closed loop;
the closed-form resolvent of a near-defective 2×2 Jordan-like matrix.
"""

import math

import control
import numpy as np
import pytest

from analysis_loops import LqrLoop, MatrixSystem
from fullcar.analysis import frequency_response
from fullcar.linalg.resolvent import MODAL_CONDITION_LIMIT
from fullcar.errors import InputError
from fullcar.vehicle import Vehicle

MODELS = ["quarter2", "pitch2", "half4", "half5", "full7", "full8"]
F = np.geomspace(0.01, 200.0, 400)


def _reference(plant, f):
    """control.frequency_response as (F, ny, nu)."""
    data = control.frequency_response(plant, 2 * np.pi * f).frdata
    return np.moveaxis(np.asarray(data).reshape(plant.noutputs, plant.ninputs, f.size), -1, 0)


def _peak_relative_error(H, R):
    peak = np.abs(R).max(axis=(0, 2))
    err = np.abs(H - R).max(axis=(0, 2))
    assert np.all(err[peak == 0] == 0)
    return (err[peak > 0] / peak[peak > 0]).max()


@pytest.mark.parametrize("model", MODELS)
def test_modal_response_equals_control_frequency_response_within_1e9_of_each_peak(model):
    car = Vehicle(model)
    rates = frequency_response(car, F, "all", road_form="rates")
    assert rates.method == "modal"
    R = _reference(car.system(inputs="road", outputs="all"), F)
    assert _peak_relative_error(rates.response, R) < 1e-9
    # Displacement inputs: H = H_w[:, :, :r] + s H_w[:, :, r:].
    nr = R.shape[2] // 2
    s = 2j * np.pi * F[:, None, None]
    disp = frequency_response(car, F, "all")
    assert _peak_relative_error(disp.response, R[:, :, :nr] + s * R[:, :, nr:]) < 1e-9


def test_closed_loop_response_equals_control_frequency_response_of_the_feedback_system():
    car = Vehicle("full8")
    loop = LqrLoop(car)
    outputs = ["y8_ddot", "suspension1_travel", "u1_force", "tyre3_load"]
    A, B, G = car.state_space()
    names, C, D_u, D_w = car.output_rows(outputs)
    closed = control.ss(A - B @ loop.K, G, C - D_u @ loop.K, D_w)
    H = frequency_response(loop, F, outputs, road_form="rates")
    assert _peak_relative_error(H.response, _reference(closed, F)) < 1e-9


def test_near_defective_matrix_falls_back_to_solves_and_matches_the_closed_form():
    delta = 1e-11
    A = [[-1.0, 1.0], [0.0, -1.0 - delta]]
    G = [[0.0, 0.0], [1.0, 0.0]]  # r drives z2; no rate input
    C = np.eye(2)
    system = MatrixSystem(A, G, C, np.zeros((2, 2)))
    f = np.geomspace(0.01, 10.0, 50)
    s = 2j * math.pi * f
    exact = np.stack([1.0 / ((s + 1) * (s + 1 + delta)), 1.0 / (s + 1 + delta)], axis=1)
    auto = frequency_response(system, f, "all")
    assert auto.condition > MODAL_CONDITION_LIMIT and auto.method == "solve"
    np.testing.assert_allclose(auto.response[:, :, 0], exact, rtol=1e-12)
    # The modal expansion on the same matrix loses digits in proportion to κ(V): the reason for the fallback.
    modal = frequency_response(system, f, "all", method="modal")
    assert np.abs(modal.response[:, :, 0] - exact).max() / np.abs(exact).max() > 1e-9


def test_result_object_names_units_hz_and_rad_per_s():
    car = Vehicle("quarter2")
    res = frequency_response(car, omega=2 * np.pi * np.array([1.0, 2.0]), outputs="z_s_ddot")
    assert res.outputs == ("z_s_ddot",) and res.units == ("m/s^2",) and res.input_units == ("m",)
    np.testing.assert_allclose(res.frequency, [1.0, 2.0])
    np.testing.assert_allclose(res.omega, 2 * np.pi * res.frequency)
    assert res.of("z_s_ddot", res.inputs[0]).shape == (2,)
    frame = res.to_pandas()
    assert frame.index.name == "frequency [Hz]"
    assert list(frame.columns) == [f"|z_s_ddot/{res.inputs[0]}| [(m/s^2)/(m)]", f"phase z_s_ddot/{res.inputs[0]} [rad]"]
    np.testing.assert_allclose(frame.iloc[:, 0], np.abs(res.of("z_s_ddot", res.inputs[0])))


def test_bode_plot_draws_magnitude_and_phase():
    import matplotlib

    matplotlib.use("Agg")
    res = frequency_response(Vehicle("quarter2"), F, ["z_s_ddot", "suspension_travel"])
    axes = res.plot("z_s_ddot")
    assert len(axes) == 2 and len(axes[0].lines) == 1 and len(axes[1].lines) == 1
    np.testing.assert_allclose(axes[0].lines[0].get_ydata(), np.abs(res.of("z_s_ddot")[:, 0]))
    np.testing.assert_allclose(np.radians(axes[1].lines[0].get_ydata()), res.phase()[:, 0, 0])


def test_bad_arguments_raise_one_clear_error():
    car = Vehicle("quarter2")
    with pytest.raises(InputError, match="exactly one of f"):
        frequency_response(car, [1.0], "z_s", omega=[1.0])
    with pytest.raises(InputError, match="method"):
        frequency_response(car, [1.0], "z_s", method="fast")
    with pytest.raises(InputError, match="not_an_output"):
        frequency_response(car, [1.0], "not_an_output")
    res = frequency_response(car, [1.0], "z_s")
    with pytest.raises(InputError, match="is not one of"):
        res.of("z_u")


def test_a_single_output_name_is_one_output_everywhere():
    """road_response("y8_ddot") once split the name into characters."""
    from fullcar import road
    from fullcar.analysis import road_response

    car = Vehicle("full8")
    spectrum = road.RoadSpectrum.from_class("C")
    f = np.linspace(0.5, 30.0, 50)
    single = road_response(car, spectrum, 20.0, f, "y8_ddot")
    listed = road_response(car, spectrum, 20.0, f, ["y8_ddot"])
    assert single.outputs == ("y8_ddot",)
    np.testing.assert_array_equal(single.psd, listed.psd)
    assert frequency_response(car, f, "y8_ddot").outputs == ("y8_ddot",)
