"""The LQG controller at a sample rate: equal to the continuous one at 1 kHz, its sampled-data loop against solve_ivp."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import integrate, io

from fullcar.design.discrete import _Plant, _zoh, continuous_covariance, discretise, sampled_covariance
from fullcar.design import lqg
from fullcar.errors import InputError
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle

OUTPUTS = ["y5_ddot", "y6_ddot", "y7_ddot", "suspension1_travel", "suspension3_travel", "tyre1_load", "tyre3_load"]


@pytest.fixture(scope="module")
def controller():
    return lqg(Vehicle("full7"), "li-chen", "production")


def test_discrete_controller_at_1khz_equals_the_continuous_one(controller):
    """Same plant, road (class C, 20 m/s, rates low-passed at 50 Hz) and sensor noise: every RMS of the 1 kHz
    controller within 1 % of the continuous LQG's (measured 0.78 %, the roll acceleration), and within a third of
    that at 8 kHz (measured 0.25 %). Between, the difference is not monotone: the continuous estimator's fastest
    pole (2.8e4 rad/s, from the low-noise travel sensors) is above every rate here."""
    reference = continuous_covariance(controller, outputs=OUTPUTS)
    errors = {}
    for rate in (1000.0, 8000.0):
        sampled = sampled_covariance(discretise(controller, rate), outputs=OUTPUTS)
        errors[rate] = max(abs(sampled[k] / reference[k] - 1) for k in OUTPUTS)
    assert errors[1000.0] < 1e-2
    assert errors[8000.0] < errors[1000.0] / 3


def test_sampled_data_response_equals_a_fine_time_simulation(controller):
    """The exact discretisation with the one-sample delay, between samples too, against solve_ivp of the hybrid
    loop (plant integrated with the command held, the controller stepped at each sample), from a body displaced
    by 1 cm with a 0.5 m/s² heave rate disturbance, at 250 Hz: agreement to 1e-7 of the response's size."""
    ecu = discretise(controller, 250.0)
    plant = _Plant(controller, controller.design_model, ["y5_ddot", "suspension1_travel"], RoadSpectrum.from_class("C"),
                   20.0, 50.0, 8)
    h = 1.0 / ecu.rate
    X0 = np.zeros(plant.A.shape[0])
    X0[4], X0[11] = 0.01, 0.05  # y5 (m), y5_dot (m/s)
    steps, sub = 40, 5
    Phi, Gam = _zoh(plant.A, plant.B, h)
    X, xc = X0.copy(), np.zeros(ecu.A.shape[0])
    exact, simulated = [], []
    Xs, xcs = X0.copy(), np.zeros(ecu.A.shape[0])
    for _ in range(steps):
        u = ecu.C @ xc
        y = plant.Cy @ X + plant.Dy @ u
        for j in range(1, sub + 1):
            P_t, G_t = _zoh(plant.A, plant.B, h * j / sub)
            exact.append(plant.Co @ (P_t @ X + G_t @ u) + plant.Do @ u)
        us = ecu.C @ xcs
        ys = plant.Cy @ Xs + plant.Dy @ us
        sol = integrate.solve_ivp(lambda t, x: plant.A @ x + plant.B @ us, (0.0, h), Xs, method="DOP853",
                                  t_eval=h * np.arange(1, sub + 1) / sub, rtol=1e-12, atol=1e-15)
        simulated.extend(plant.Co @ x + plant.Do @ us for x in sol.y.T)
        X, xc = Phi @ X + Gam @ u, ecu.A @ xc + ecu.B @ y
        Xs, xcs = sol.y[:, -1], ecu.A @ xcs + ecu.B @ ys
    exact, simulated = np.array(exact), np.array(simulated)
    scale = np.abs(exact).max(axis=0)
    assert np.all(scale > 0)
    assert np.abs(exact - simulated).max(axis=0).max() / scale.min() < 1e-7
    # ... and the quadrature of the intersample variance has converged: 12 nodes against 24.
    a = sampled_covariance(ecu, outputs=OUTPUTS[:2], nodes=12)
    b = sampled_covariance(ecu, outputs=OUTPUTS[:2], nodes=24)
    assert all(abs(a[k] / b[k] - 1) < 1e-10 for k in a)


def test_sampled_covariance_equals_the_plant_lifted_to_a_twentieth_of_the_sample(controller):
    """Independent reference for the sampled-data RMS: the plant stepped at h/20 (scipy.linalg.expm of the held
    command and of Van Loan's block for the road noise), the controller updated every 20th step, one period's
    map composed from the fine steps and its covariance by scipy.linalg.solve_discrete_lyapunov; the intersample
    variance averaged by the trapezoid rule on the 21 fine instants (error O((h/20)²)). At 1 kHz: agreement to
    5e-6 (measured 5e-7, body heave acceleration)."""
    from scipy import linalg

    outputs = ["y5_ddot", "suspension1_travel", "tyre1_load"]
    ecu = discretise(controller, 1000.0)
    p = _Plant(controller, controller.design_model, outputs, RoadSpectrum.from_class("C"), 20.0, 50.0, 8)
    sub = 20
    h = 1.0 / ecu.rate
    A, B, Bn = p.A, p.B, p.Bn
    n, m, nc = A.shape[0], B.shape[1], ecu.A.shape[0]
    E = linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * h / sub)
    V = linalg.expm(np.block([[-A, Bn @ p.noise @ Bn.T], [np.zeros((n, n)), A.T]]) * h / sub)
    Q_fine = V[n:, n:].T @ V[:n, n:]
    # Fine state [X, x_c (commanding), x_c' (next, from y_k)]: the update at t_k, then `sub` steps with u held.
    N3 = n + 2 * nc
    update = np.zeros((N3, n + nc))
    update[:n, :n], update[n:n + nc, n:] = np.eye(n), np.eye(nc)
    update[n + nc:, :n], update[n + nc:, n:] = ecu.B @ p.Cy, ecu.A + ecu.B @ p.Dy @ ecu.C
    noise_in = np.zeros((N3, p.Cy.shape[0]))
    noise_in[n + nc:] = ecu.B
    R_v = np.diag(p.noise_psd / h / 2)  # white sensor noise of one-sided PSD S seen through a sample: S/(2h)
    F = np.eye(N3)
    F[:n, :n], F[:n, n:n + nc] = E[:n, :n], E[:n, n:] @ ecu.C
    Q = np.zeros((N3, N3))
    Q[:n, :n] = (Q_fine + Q_fine.T) / 2
    keep = np.zeros((n + nc, N3))
    keep[:n, :n], keep[n:, n + nc:] = np.eye(n), np.eye(nc)
    M, W = update.copy(), noise_in @ R_v @ noise_in.T
    for _ in range(sub):
        M, W = F @ M, F @ W @ F.T + Q
    Sigma = linalg.solve_discrete_lyapunov(keep @ M, keep @ W @ keep.T)
    row = np.hstack([p.Co, p.Do @ ecu.C, np.zeros((len(outputs), nc))])
    S = update @ Sigma @ update.T + noise_in @ R_v @ noise_in.T
    variances = []
    for _ in range(sub + 1):
        variances.append(np.diag(row @ S @ row.T))
        S = F @ S @ F.T + Q
    v = np.array(variances)
    reference = np.sqrt((v[0] / 2 + v[1:-1].sum(axis=0) + v[-1] / 2) / sub)
    ours = sampled_covariance(ecu, outputs=outputs)
    assert all(abs(ours[k] / r - 1) < 5e-6 for k, r in zip(outputs, reference))


def test_export_json_and_mat_with_named_signals(tmp_path, controller):
    ecu = discretise(controller, 1000.0)
    document = json.loads(ecu.save(tmp_path / "ecu.json").read_text())
    assert document["sample_time_s"] == 1e-3 and document["inputs"][0] == "acceleration:body.corner1"
    assert document["input_units"][0] == "m/s^2" and document["outputs"] == ["u1", "u2", "u3", "u4"]
    mat = io.loadmat(ecu.save(tmp_path / "ecu.mat"))
    assert np.array_equal(mat["A"], ecu.A) and np.array_equal(mat["B"], ecu.B)
    assert [str(np.ravel(s)[0]) for s in np.ravel(mat["outputs"])] == ["u1", "u2", "u3", "u4"]  # a cell array


def test_ideal_sensors_with_white_road_content_cannot_be_sampled():
    ideal = lqg(Vehicle("full7"), "li-chen", "full-state")
    with pytest.raises(InputError, match="road_rate:y01.*finite bandwidth"):
        discretise(ideal, 1000.0)


@pytest.mark.parametrize("rate", [0.0, -5.0, 0.5, 1e9, float("inf")])
def test_sample_rates_outside_1_hz_to_100_khz_are_refused(controller, rate):
    with pytest.raises(InputError, match=r"rate: must be (in \[1, 100000\] Hz|finite)"):
        discretise(controller, rate)


def test_lqg_covariances_do_not_depend_on_the_order_of_the_plants_states(controller, monkeypatch):
    """A permutation of the plant's states is a similarity and cannot change an RMS: the continuous and the
    1 kHz sampled-data RMS with the states reversed equal the natural order's to 1e-10 relative. (Reference:
    the invariance itself. Bartels-Stewart alone, without the residual's correction, differed by 2e-8 to 8e-7
    between two orders on the paper's LQG: its loops' eigenvector condition is about 6e9.)"""
    import fullcar.design.discrete as discrete

    class Reversed(_Plant):
        def __init__(self, *args):
            super().__init__(*args)
            order = np.arange(self.A.shape[0])[::-1]
            self.A, self.B, self.Bn = self.A[np.ix_(order, order)], self.B[order], self.Bn[order]
            self.Cy, self.Co = self.Cy[:, order], self.Co[:, order]

    plant = Vehicle("full8")
    ecu = discretise(controller, 1000.0)
    natural = continuous_covariance(controller, plant, OUTPUTS), sampled_covariance(ecu, plant, OUTPUTS)
    monkeypatch.setattr(discrete, "_Plant", Reversed)
    reversed_ = continuous_covariance(controller, plant, OUTPUTS), sampled_covariance(ecu, plant, OUTPUTS)
    for ours, theirs in zip(natural, reversed_):
        for name in OUTPUTS:
            assert theirs[name] == pytest.approx(ours[name], rel=1e-10, abs=0), name
