"""The lagged-actuator and sensor low-pass blocks against their transfer functions in closed form.

Reference: at s = jω the lagged plant's response to a command is the plant's
(sI − A)⁻¹B times the lag 1/(τ s + 1), and a sensor's reading is its signal's
response C(sI − A)⁻¹[B | G] + [D | H] times ω_c/(s + ω_c) (ideal: times 1).
"""

import numpy as np
import pytest

from fullcar.design.assembly import actuator_lag, force_rows, sensor_lags
from fullcar.vehicle import Vehicle

FREQUENCIES = 2j * np.pi * np.array([0.3, 1.7, 11.0, 60.0])  # rad/s


def _response(A, B, C, D, s):
    return C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D


@pytest.mark.parametrize("time_constant", [0.0, 0.004, 0.02])
def test_a_lagged_actuator_is_the_plant_times_its_first_order_lag(time_constant):
    car = Vehicle("quarter2")
    A, B, _ = car.state_space()
    _, C, D, _ = car.output_rows(["z_s_ddot", "suspension_travel"])
    A_x, B_x = actuator_lag(A, B, time_constant)
    C_x, D_x = force_rows(C, D, time_constant > 0)
    assert A_x.shape[0] == A.shape[0] + (B.shape[1] if time_constant > 0 else 0)
    for s in FREQUENCIES:
        expected = _response(A, B, C, D, s) / (time_constant * s + 1)
        np.testing.assert_allclose(_response(A_x, B_x, C_x, D_x, s), expected, rtol=1e-12, atol=0)


def test_each_sensor_reads_its_signal_through_its_own_low_pass_and_an_ideal_one_directly():
    car = Vehicle("quarter2")
    A, B, G = car.state_space()
    _, C, D, H = car.output_rows(["z_s_ddot", "suspension_travel", "tyre_deflection"])
    bandwidth = np.array([25.0, np.inf, 4.0])  # Hz
    lags = sensor_lags(A, B, G, C, D, H, bandwidth)
    assert lags.lagged.tolist() == [0, 2] and lags.ideal.tolist() == [1]
    inputs = np.hstack([B, G])
    for s in FREQUENCIES:
        signal = _response(A, inputs, C, np.hstack([D, H]), s)
        filters = np.array([2 * np.pi * f / (s + 2 * np.pi * f) if np.isfinite(f) else 1.0 for f in bandwidth])
        read = _response(lags.A, np.hstack([lags.B, lags.G]), lags.C, np.hstack([lags.D, lags.H]), s)
        np.testing.assert_allclose(read, filters[:, None] * signal, rtol=1e-11, atol=0)


@pytest.mark.parametrize("bad", [-0.01, float("nan"), float("inf")])
def test_a_time_constant_that_is_negative_or_not_finite_is_refused(bad):
    from fullcar.errors import InputError

    with pytest.raises(InputError, match="time_constant"):
        actuator_lag(-np.eye(1), np.ones((1, 1)), bad)


def test_a_corner_frequency_that_is_not_positive_is_refused_naming_the_sensor():
    from fullcar.errors import InputError

    with pytest.raises(InputError, match=r"sensor\(s\) \[1, 2\] have \[nan, 0.0\]"):
        sensor_lags(-np.eye(1), np.ones((1, 1)), np.zeros((1, 1)), np.ones((3, 1)), np.zeros((3, 1)),
                    np.zeros((3, 1)), np.array([10.0, np.nan, 0.0]))
