"""Sensor sets and the LQG output feedback: Kalman gain against python-control and SciPy, the LQ limit, separation."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from scipy import linalg

from fullcar.design import design_problem, load_scheme, lqg
from fullcar.design.estimation import estimation_model, kalman_gain, separation_error, unobservable_states
from fullcar.design.sensors import Sensor, SensorSet, load_sensor_set, parse_sensor_set, sensor_set_names
from fullcar.errors import InputError
from fullcar.vehicle import Vehicle


@pytest.fixture(scope="module")
def full7():
    return Vehicle("full7")


def _ideal(v: float) -> SensorSet:
    return SensorSet("ideal", (Sensor("state", ("*",), v, np.inf), Sensor("force", ("*",), v, np.inf),
                               Sensor("road_rate", ("leading",), v, np.inf)))


def test_shipped_sensor_sets_resolve_from_metadata(full7):
    assert sensor_set_names() == ["full-state", "production", "production+preview"]
    measured = load_sensor_set("production").resolve(full7)
    assert len(measured.names) == 11
    # A corner accelerometer is heave + roll·y + pitch·x with the signs of the model's kinematics:
    # its row equals the body-point acceleration implied by the suspension's own row (extension rate').
    _, C, D_u, D_w = full7.output_rows(["y5_ddot", "y6_ddot", "y7_ddot"])
    x, y, _ = full7.module.point_positions(full7.params)[0]
    W = full7.module.element_kinematics(full7.params).W
    e = list(full7.module.ELEMENTS).index("suspension1")
    c = -W[e, 4:7] / W[e, 0]  # the corner's coefficients on heave, roll, pitch from the travel kinematics
    assert np.allclose(c, [1.0, abs(c[1]) * np.sign(c[1]), abs(c[2]) * np.sign(c[2])])
    assert abs(abs(c[1]) - abs(y)) < 1e-12 and abs(abs(c[2]) - abs(x)) < 1e-12
    assert np.allclose(measured.C[0], c @ C, rtol=1e-12, atol=0)


def test_bad_sensor_files_get_one_error_each(tmp_path, full7):
    bad = tmp_path / "bad.toml"
    bad.write_text('[sensors]\nname = "bad"\n[[sensor]]\nkind = "gyro"\nat = "body"\nnoise_psd = -1.0\nbandwidth = 0\n'
                   '[[sensor]]\nkind = "travel"\nat = "suspension1"\nnoise_psd = 1e-10\nbandwidth = 100\ncolour = 1\n')
    with pytest.raises(InputError) as error:
        load_sensor_set(bad)
    assert len(error.value.problems) == 4
    unknown = SensorSet("unknown", (Sensor("travel", ("spring*",), 1e-10, 100.0),
                                    Sensor("acceleration", ("body.nose",), 1e-5, 100.0)))
    with pytest.raises(InputError) as error:
        unknown.resolve(full7)
    assert len(error.value.problems) == 2 and "body.nose" in error.value.problems[1]


def test_pbh_test_sees_an_unobservable_combination_at_a_repeated_eigenvalue():
    """Reference: the PBH rank of [λI − A; C] by hand. Two equal modes seen through their sum: a − b cannot be
    seen; undetectable at λ = 0 (a filter needs it), detectable at λ = −1. A per-eigenvector test misses both."""
    C = np.array([[1.0, 1.0]])
    assert unobservable_states(np.zeros((2, 2)), C, ["a", "b"], detectable=True) == ["a", "b"]
    assert unobservable_states(-np.eye(2), C, ["a", "b"]) == ["a", "b"]
    assert unobservable_states(-np.eye(2), C, ["a", "b"], detectable=True) == []
    assert unobservable_states(np.diag([-1.0, -2.0]), C, ["a", "b"]) == []  # distinct modes, both seen


def test_force_sensor_alone_is_detectable_and_the_filter_keeps_the_passive_poles():
    """A force sensor sees none of the quarter car's motion, but its modes decay: the Kalman filter exists and
    its poles contain the passive car's four (eig of Vehicle.state_space's A) to 1e-9 relative."""
    car = Vehicle("quarter2")
    model = estimation_model(design_problem(car, _quarter_scheme()), car,
                             SensorSet("force only", (Sensor("force", ("u",), 1.0, 100.0),)))
    assert unobservable_states(model.A, model.C, model.states) == ["z_s", "z_s_dot", "z_u", "z_u_dot"]
    _, _, poles = kalman_gain(model)
    passive = np.linalg.eigvals(car.state_space()[0])
    assert all(np.abs(poles - p).min() <= 1e-9 * abs(p) for p in passive)


def test_an_undetectable_set_names_the_states_it_cannot_see():
    """The quarter car's body made free (ż_s = 0: a mode at 0) and seen by a force sensor only: refused, naming z_s."""
    car = Vehicle("quarter2")
    model = estimation_model(design_problem(car, _quarter_scheme()), car,
                             SensorSet("force only", (Sensor("force", ("u",), 1.0, 100.0),)))
    A = model.A.copy()
    A[model.states.index("z_s")] = 0.0
    with pytest.raises(InputError, match="cannot see state.*z_s.*do not decay") as error:
        kalman_gain(dataclasses.replace(model, A=A))
    assert "force:u" in str(error.value)


def test_fast_sensors_up_to_the_bandwidth_cap_are_observable_and_beyond_it_refused(full7):
    """Travel sensors at the cap (1e5 Hz) see every state (no false 'cannot see'); at 1e10 Hz the set is refused
    by the sensor-set rules, in a file and in code, naming the bandwidth and the allowed range."""
    production = load_sensor_set("production")

    def travel_at(bandwidth):
        return dataclasses.replace(production, sensors=tuple(
            dataclasses.replace(s, bandwidth=bandwidth) if s.kind == "travel" else s for s in production.sensors))

    model = estimation_model(design_problem(full7, load_scheme("li-chen")), full7, travel_at(1e5))
    assert unobservable_states(model.A, model.C, model.states) == []
    with pytest.raises(InputError, match=r"bandwidth = 10000000000.0: must be a number in \(0, 100000\] Hz"):
        travel_at(1e10).resolve(full7)
    with pytest.raises(InputError, match=r"bandwidth = 10000000000.0"):
        parse_sensor_set({"sensors": {"name": "fast"}, "sensor": [
            {"kind": "travel", "at": "suspension*", "noise_psd": 1e-10, "bandwidth": 1e10}]}, "memory")


def _quarter_scheme():
    from fullcar.design import Scheme

    return Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0, time_constant=0.01)


@pytest.mark.parametrize("scheme, sensors", [("li-chen", "production"), ("balanced", "production"),
                                             ("li-chen", "full-state")])
def test_kalman_gain_equals_python_control_and_scipy(full7, scheme, sensors):
    """References: scipy.linalg.solve_continuous_are on the dual problem, and control.lqe. control.lqe has no
    cross covariance, so an ideal road-rate sensor (noise N = G W Hᵀ ≠ 0) is first decorrelated:
    Ā = A − N R⁻¹ C, Q̄ = Q − N R⁻¹ Nᵀ, L = (P Cᵀ + N) R⁻¹."""
    control = pytest.importorskip("control")
    model = estimation_model(design_problem(full7, load_scheme(scheme)), full7, load_sensor_set(sensors))
    L, P, _ = kalman_gain(model)
    Q = model.G @ model.W @ model.G.T
    R = model.H @ model.W @ model.H.T + model.V
    Q, R = (Q + Q.T) / 2, (R + R.T) / 2
    N = model.G @ model.W @ model.H.T
    assert (np.abs(N).max() == 0) == (sensors == "production")  # every production sensor has a low-pass
    P_scipy = linalg.solve_continuous_are(model.A.T, model.C.T, Q, R, s=N)
    assert np.abs(P - P_scipy).max() <= 1e-9 * np.abs(P_scipy).max()
    NRi = N @ np.linalg.inv(R)
    _, P_ref, _ = control.lqe(model.A - NRi @ model.C, np.eye(model.A.shape[0]), model.C, (Q - NRi @ N.T + (Q - NRi @ N.T).T) / 2, R)
    assert np.abs(P - P_ref).max() <= 1e-9 * np.abs(P_ref).max()
    # L = (P Cᵀ + N) R⁻¹ with R as small as 5e-11 m² magnifies the references' Riccati residual (5e-11 relative)
    # into L (5e-8). One Newton–Kleinman step in defect-correction form on SciPy's P, (A − L_k C) ΔP + ΔP (A − L_k C)ᵀ
    # = −Res(P_k), brings the reference's residual to round-off (2e-16); L itself then agrees to 1e-9 of its
    # largest entry and per measured signal's column (measured: 4e-14 li-chen, 3e-11 balanced and full-state).
    A, C = model.A, model.C

    def defect(P):
        return A @ P + P @ A.T - (P @ C.T + N) @ np.linalg.solve(R, C @ P + N.T) + Q

    L_k = np.linalg.solve(R, C @ P_scipy + N.T).T
    dP = linalg.solve_continuous_lyapunov(A - L_k @ C, -defect(P_scipy))
    P_newton = P_scipy + (dP + dP.T) / 2
    assert np.abs(defect(P_newton)).max() <= 1e-14 * max(np.abs(A @ P_newton).max(), np.abs(Q).max())
    L_ref = np.linalg.solve(R, C @ P_newton + N.T).T
    assert np.abs(L - L_ref).max() <= 1e-9 * np.abs(L_ref).max()
    columns = np.abs(L_ref).max(axis=0)
    assert np.all(np.abs(L - L_ref).max(axis=0) <= 1e-9 * columns)
    residual = model.A @ P + P @ model.A.T - (P @ model.C.T + N) @ np.linalg.solve(R, model.C @ P + N.T) + Q
    assert np.abs(residual).max() <= 1e-12 * max(np.abs(model.A @ P).max(), np.abs(Q).max())


def test_separation_principle_holds_on_the_design_model(full7):
    for scheme, sensors in (("li-chen", "production"), ("balanced", "production+preview")):
        assert separation_error(lqg(full7, scheme, sensors)) < 1e-7


def _cost(controller, estimate: bool) -> float:
    """E[zᵀ diag(q) z + uᵀ diag(r) u] on the estimator's model under w and v: LQG (estimate) or LQ (the true state)."""
    model = controller.model
    problem = controller.problem
    A, B, G, C, D, H, L = model.A, model.B, model.G, model.C, model.D, model.H, controller.L
    n, nd = A.shape[0], model.design_states
    K = controller.K
    if estimate:
        A_cl = np.block([[A, -B @ K], [L @ C, A - L @ C - B @ K]])
        B_cl = np.block([[G, np.zeros((n, C.shape[0]))], [L @ H, L]])
        U = np.hstack([np.zeros((K.shape[0], n)), -K])
    else:
        A_cl, B_cl, U = A - B @ K, G, -K
    noise = linalg.block_diag(model.W, model.V) if estimate else model.W
    Sigma = linalg.solve_continuous_lyapunov(A_cl, -B_cl @ noise @ B_cl.T)
    Z = np.zeros((problem.C.shape[0], A_cl.shape[0]))
    Z[:, :nd] = problem.C
    Z = Z + problem.D @ U
    return float(np.trace(np.diag(problem.q) @ Z @ Sigma @ Z.T) + np.trace(np.diag(problem.r) @ U @ Sigma @ U.T))


def test_lqg_tends_to_lq_as_the_noise_vanishes_linearly(full7):
    """Every state and the leading road rates measured: the LQG cost's excess over LQ falls like V (not √V:
    the measured road rates are the process noise itself), within a factor 2 of 100 per factor 100 of V."""
    excess = []
    for v in (1e-6, 1e-8):
        controller = lqg(full7, "li-chen", _ideal(v))
        lq = _cost(controller, estimate=False)
        excess.append((_cost(controller, estimate=True) - lq) / lq)
    assert 0 < excess[1] < 1e-4
    assert 50 < excess[0] / excess[1] < 200


def test_output_feedback_file_round_trip(tmp_path, full7):
    from fullcar.design import load_controller

    controller = lqg(full7, "balanced", "production")
    path = controller.save(tmp_path / "lqg.json")
    data = json.loads(path.read_text())
    assert data["kind"] == "output-feedback" and len(data["measurements"]) == 11
    loaded = load_controller(path)
    a, b = controller.close().poles(), loaded.close().poles()
    assert np.allclose(np.sort_complex(a), np.sort_complex(b), rtol=1e-12)


def test_noise_psds_come_from_the_checked_sensor_set_not_the_files_info(full7):
    """A file without "info" loads and gives its noise PSDs; a tampered info.noise_psd is not read: the PSDs are
    the sensor set's own (production: 1e-5 (m/s²)²/Hz for an accelerometer, in the order of the measurements)."""
    from fullcar.design.estimation import output_feedback_from_dict

    controller = lqg(full7, "li-chen", "production")
    expected = controller.model.measurements.noise_psd
    document = controller.to_dict()
    document["info"]["noise_psd"] = [-1.0] * len(expected)
    assert np.array_equal(output_feedback_from_dict(document, "memory").noise_psd(), expected)
    del document["info"]
    loaded = output_feedback_from_dict(document, "memory")
    assert np.array_equal(loaded.noise_psd(), expected)
    assert np.array_equal(controller.noise_psd(), expected)
