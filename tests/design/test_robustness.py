"""Margins of the output-feedback loop, loop-transfer recovery, perturbed cars, and what estimation costs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fullcar.analysis import covariance_rms
from fullcar.design import design
from fullcar.design.discrete import continuous_covariance
from fullcar.design import lqg
from fullcar.design.estimation_cost import estimation_cost, noise_psd
from fullcar.design.evaluate import margins
from fullcar.design.estimation import _InputBreak, input_margins
from fullcar.design.robustness import perturbed_cars, robustness_table
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle


@pytest.fixture(scope="module")
def car():
    return Vehicle("full7")


@pytest.fixture(scope="module")
def controller(car):
    return lqg(car, "li-chen", "production")


def test_return_difference_at_the_plant_input_equals_controller_times_plant(controller):
    """Reference: I + L with L = −C(s) P(s) built from its two halves, C(s) = −K (sI − A_e + B_e K)⁻¹ L
    (the controller with its own command inside) and P(s) = C (sI − A)⁻¹ B + D of the estimator's model
    (the plant's command-to-sensor transfer, sensor low-passes and actuator lag included)."""
    loop = controller.close()
    f = np.array([0.05, 1.3, 11.0, 90.0])
    T = _InputBreak(loop).loop_matrices(()).return_difference(f)
    model = controller.model
    for k, s in enumerate(2j * np.pi * f):
        n = model.A.shape[0]
        P = model.C @ np.linalg.solve(s * np.eye(n) - model.A, model.B) + model.D
        Cs = -controller.K @ np.linalg.solve(s * np.eye(n) - controller.A_e + controller.B_e @ controller.K, controller.L)
        reference = np.eye(P.shape[1]) - Cs @ P
        assert np.abs(T[k] - reference).max() <= 1e-9 * np.abs(reference).max()


def test_margins_include_dc_below_the_frequency_grid_and_flag_a_grid_edge(car, controller):
    """The production LQG's σ_min(I + L) falls towards DC (a slow estimator mode): the default grid (0.01 Hz to
    1 kHz) alone gives 0.0074 at its bottom edge; with DC evaluated exactly the minimum is DC's, 0.00154. References:
    I + K (−A)⁻¹ B by an LU solve at s = 0, written here, and a grid reaching 1e-6 Hz (agree to 1e-6)."""
    loop = controller.close()
    found = input_margins(loop)
    grid = np.logspace(-2, 3, 2000)
    on_grid = np.linalg.svd(_InputBreak(loop).loop_matrices(()).return_difference(grid), compute_uv=False)[:, -1]
    assert int(np.argmin(on_grid)) == 0 and found["sigma_min"] < 0.25 * on_grid.min()
    parts = _InputBreak(loop).loop_matrices(())
    at_dc = np.eye(parts.B.shape[1]) + parts.K @ np.linalg.solve(-parts.A, parts.B)  # I + K (0·I − A)⁻¹ B, LU
    dc = np.linalg.svd(at_dc, compute_uv=False)[-1]
    assert found["at_hz"] == 0.0 and not found["at_grid_edge"]
    assert found["sigma_min"] == pytest.approx(dc, rel=1e-9)
    deep = input_margins(loop, np.logspace(-6, 3, 3000))["sigma_min"]
    assert deep == pytest.approx(found["sigma_min"], rel=1e-6)
    # A grid that stops above the LQ loop's minimum (li-chen, 11.8 Hz) says so; one that holds it does not.
    lq = design(car, "li-chen").close()
    assert margins(lq, np.logspace(0.0, 1.0, 300))["at_grid_edge"]  # min at 10 Hz, its top; DC gives 0.67
    inside = margins(lq)
    assert not inside["at_grid_edge"] and 11 < inside["at_hz"] < 12.5


def test_lqg_loses_the_lq_margin_and_recovery_brings_it_back(car, controller):
    """Li-chen (ideal actuators, a cross term): LQ's σ_min(I + L) = 0.476; the production LQG's falls below 0.01
    (a slow estimator mode at 0.008 rad/s); recovery of 1e4 N²/Hz brings it back within 1 % of LQ's."""
    lq = margins(design(car, "li-chen").close())["sigma_min"]
    plain = input_margins(controller.close())["sigma_min"]
    recovered = input_margins(lqg(car, "li-chen", "production", recovery=1e4).close())["sigma_min"]
    assert plain < 0.01 < lq
    assert abs(recovered / lq - 1) < 0.01


def test_perturbed_cars_change_what_they_say(car):
    cars = perturbed_cars(car)
    p0 = car.params
    assert cars["body mass +20 %"].params["m5"] == pytest.approx(1.2 * p0["m5"], rel=1e-12)
    assert cars["body mass -20 %"].params["m7"] == pytest.approx(0.8 * p0["m7"], rel=1e-12)  # pitch inertia too
    assert cars["unsprung mass +30 %"].params["m3"] == pytest.approx(1.3 * p0["m3"], rel=1e-12)
    assert cars["tyre stiffness -20 %"].params["k1"] == pytest.approx(0.8 * p0["k1"], rel=1e-12)
    assert cars["tyre stiffness -20 %"].params["k2"] == p0["k2"]  # the suspension spring is not a tyre
    # On full8 the driver sits at the seat mount: the body's inertias grow by m·y² and m·x².
    full8 = Vehicle("full8")
    driver = perturbed_cars(full8)["150 kg driver"].params
    x, y, _ = full8.module.point_positions(full8.params)[list(full8.module.POINTS).index("body.seat_mount")]
    assert driver["m6"] - full8.params["m6"] == pytest.approx(150.0 * y**2, rel=1e-12)
    assert driver["m7"] - full8.params["m7"] == pytest.approx(150.0 * x**2, rel=1e-12)


def test_nominal_lqg_keeps_every_perturbed_car_stable_and_comfortable(car, controller):
    rows = robustness_table({"LQG": controller}, car, f=np.logspace(np.log10(0.3), np.log10(50.0), 300))
    assert [r["car"] for r in rows][0] == "nominal" and len(rows) == 6
    assert all(r["stable"] and 0.55 < r["comfort ratio [-]"] < 0.75 for r in rows)


def test_continuous_lqg_covariance_equals_the_loops_own_without_noise(controller):
    """Reference: fullcar.analysis.covariance_rms on the loop made by close() (its own road augmentation)."""
    outputs = ["y5_ddot", "y7_ddot", "suspension1_travel", "tyre3_load"]
    quiet = dataclasses.replace(controller.sensors, sensors=tuple(dataclasses.replace(s, noise_psd=0.0)
                                                                  for s in controller.sensors.sensors))
    ours = continuous_covariance(dataclasses.replace(controller, sensors=quiet), outputs=outputs)
    theirs = covariance_rms(controller.close(), RoadSpectrum.from_class("C"), 20.0, outputs, rate_cutoff=50.0).rms()
    assert all(abs(ours[k] / theirs[k] - 1) < 1e-6 for k in outputs)


def test_sensor_noise_psd_integrates_to_the_covariance_noise_share(controller):
    """The noise's variance by Lyapunov (intensity S/2) equals ∫ of the noise PSD (one-sided S) to 0.5 % (measured 4e-4):
    a factor-2 slip in either convention would show."""
    name = "suspension1_travel"
    quiet = dataclasses.replace(controller.sensors, sensors=tuple(dataclasses.replace(s, noise_psd=0.0)
                                                                  for s in controller.sensors.sensors))
    noisy = continuous_covariance(controller, outputs=[name])[name] ** 2
    road = continuous_covariance(dataclasses.replace(controller, sensors=quiet), outputs=[name])[name] ** 2
    f = np.logspace(-6, 5, 4000)  # the slow estimator mode (0.0012 Hz) carries noise down to DC
    spectral = np.trapezoid(noise_psd(controller.close(), [name], f)[:, 0], f)
    assert spectral == pytest.approx(noisy - road, rel=5e-3)


def test_estimation_cost_rows_per_scheme(car):
    rows = estimation_cost(car, ["li-chen"])
    assert [r["case"] for r in rows] == ["full-state LQ", "LQG (production)", "LQG (production) at 1000 Hz"]
    assert rows[0]["comfort rms / LQ [-]"] == 1.0
    assert all(0.98 < r["comfort rms / LQ [-]"] < 1.02 for r in rows)


def test_sensor_noise_is_refused_for_a_controller_that_saturates(car):
    """balanced saturates at 3000 N: its noise response, added after the road simulation, would bypass the
    saturation, so sensor_noise refuses it with the reason; li-chen (no limit) is a linear loop and runs."""
    from fullcar.design.estimation_cost import sensor_noise
    from fullcar.errors import InputError

    with pytest.raises(InputError, match="saturates its commands at 3000 N.*outside that saturation"):
        sensor_noise(lqg(car, "balanced", "production").close())
    assert sensor_noise(lqg(car, "li-chen", "production").close(), seed=1)(np.arange(0.0, 0.1, 0.01), ["y5_ddot"]).shape == (10, 1)
