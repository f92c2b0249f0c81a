"""Sensor sets and the LQG output feedback: Kalman gain against python-control and SciPy, the LQ limit, separation."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import linalg

from fullcar.design import design_problem, load_scheme, lqg
from fullcar.design.estimation import estimation_model, kalman_gain, separation_error
from fullcar.design.sensors import Sensor, SensorSet, load_sensor_set, sensor_set_names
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


def test_unobservable_set_names_the_states_it_cannot_see():
    """A force sensor alone sees none of the quarter car's motion: the error names its four states."""
    car = Vehicle("quarter2")
    problem = design_problem(car, _quarter_scheme())
    only_force = SensorSet("force only", (Sensor("force", ("u",), 1.0, 100.0),))
    with pytest.raises(InputError, match="cannot see state") as error:
        kalman_gain(estimation_model(problem, car, only_force))
    assert all(state in str(error.value) for state in ("z_s,", "z_u,", "z_s_dot", "z_u_dot"))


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
    L_ref = np.linalg.solve(R, model.C @ P_ref + N.T).T
    assert np.abs(P - P_ref).max() <= 1e-9 * np.abs(P_ref).max()
    # L = (P Cᵀ + N) R⁻¹ with R as small as 5e-11 m²: compared as L R, the gain's own scale. L itself agrees to
    # 5e-8 per column, the references' accuracy: their Riccati residual is 5e-11, fullcar's 2e-16.
    assert np.abs((L - L_ref) @ R).max() <= 1e-9 * np.abs(L_ref @ R).max()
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
