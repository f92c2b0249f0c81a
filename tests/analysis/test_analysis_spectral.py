"""Frequency responses and output PSDs (fullcar.analysis.frequency_response, road_response).

References: the static limit (lifting every wheel by 1 m lifts the car by 1 m);
the stationary covariance of the car driven by the first-order road filter,
from the Lyapunov equation of the combined state-space model, which must equal
the integral of |H|² × the filter's PSD; the cross-spectral matrix's own tests.
"""

import control
import numpy as np
import pytest
from scipy import integrate, linalg

from fullcar import road
from fullcar.analysis import frequency_response, road_response
from fullcar.vehicle import Vehicle


def test_static_limit_lifts_the_car_with_the_road():
    car = Vehicle("full8")
    H = frequency_response(car, [1e-6], ["y5", "y8", "y1", "y6", "y7"]).response
    np.testing.assert_allclose(H[0].sum(axis=1).real, [1, 1, 1, 0, 0], atol=1e-6)


def test_filter_driven_quarter_car_variance_equals_the_integrated_psd():
    car = Vehicle("quarter2")
    spectrum = road.RoadSpectrum.from_class("C")
    v = 20.0
    filt = road.shaping_filter(spectrum, v, output="z_0")
    plant = car.system(inputs="road", outputs=["z_s_ddot", "suspension_travel"], road_form="displacement")
    combined = control.series(filt, plant)
    P = linalg.solve_continuous_lyapunov(combined.A, -road.NOISE_INTENSITY * combined.B @ combined.B.T)
    variance = np.diag(combined.C @ P @ combined.C.T)
    for k, name in enumerate(["z_s_ddot", "suspension_travel"]):
        def integrand(f, name=name):
            h = frequency_response(car, [f], name).response[0, 0, 0]
            return abs(h) ** 2 * road.shaping_filter_psd_hz(spectrum, v, [f])[0]
        value = sum(integrate.quad(integrand, a, b, limit=400)[0] for a, b in [(0, 1), (1, 20), (20, 200), (200, 2000)])
        assert value == pytest.approx(variance[k], rel=1e-5), name


def test_closed_loop_response_applies_the_gain_road_relative_by_default():
    """u = −K(x − X r) by default (X the static road response), u = −Kx only with law="absolute"."""
    from fullcar.design import static_controller, static_road_response

    car = Vehicle("quarter2")
    K = np.array([[1e4, -5e3, 2e3, 0.0]])
    f = np.array([1.0, 5.0])
    open_ = frequency_response(car, f, ["u_force"]).response
    names = ["u_force", "z_s", "z_u", "z_s_dot", "z_u_dot"]
    closed = frequency_response(static_controller(car, K).close(car), f, names).response
    assert not np.any(open_)
    X = static_road_response(car)[:, 0]  # per unit road displacement, the input of H
    np.testing.assert_allclose(closed[:, 0, 0], -(K @ (closed[:, 1:, 0] - X).T)[0], rtol=1e-10)
    absolute = frequency_response(static_controller(car, K).close(car, law="absolute"), f, names).response
    np.testing.assert_allclose(absolute[:, 0, 0], -(K @ absolute[:, 1:, 0].T)[0], rtol=1e-10)


def test_psd_options_change_the_input_model():
    car = Vehicle("full8")
    spectrum = road.RoadSpectrum.from_class("C")
    f = np.linspace(0.5, 20, 200)
    full = road_response(car, spectrum, 20.0, f, ["y6_ddot", "y7_ddot"])
    no_coh = road_response(car, spectrum, 20.0, f, ["y6_ddot", "y7_ddot"], coherence="none")
    same = road_response(car, spectrum, 20.0, f, ["y6_ddot"], coherence="identical")
    # Identical tracks cannot roll the (symmetric-track) car much: only the seat's offset couples roll in.
    assert same.rms()["y6_ddot"] < 0.2 * no_coh.rms()["y6_ddot"]
    assert full.rms()["y6_ddot"] < no_coh.rms()["y6_ddot"]
    indep = road_response(car, spectrum, 20.0, f, ["y7_ddot"], front_rear="independent")
    assert indep.rms()["y7_ddot"] != pytest.approx(full.rms()["y7_ddot"], rel=0.05)
