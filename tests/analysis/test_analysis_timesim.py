"""Random-road time simulation (fullcar.analysis.timesim).

References: scipy.signal.lsim on the same road-displacement system with the
same hold (interp=True: first-order hold, False: zero-order hold); a step
loop built from scipy.signal.cont2discrete for the saturated loop; the
covariance RMS (fullcar.analysis.covariance) for long runs, with a tolerance
from the run length (below); a circular shift for the wheelbase delay.
"""

import math

import numpy as np
import pytest
from scipy import linalg, signal

from analysis_loops import LqrLoop
from fullcar import road
from fullcar.analysis.covariance import covariance_rms
from fullcar.analysis.timesim import simulate, simulate_road
from fullcar.errors import InputError
from fullcar.analysis import road_response
from fullcar.vehicle import Vehicle

SPECTRUM = road.RoadSpectrum.from_class("C")
OUTPUTS = ["y8_ddot", "suspension1_travel", "y5", "tyre3_deflection"]


def _lsim(rm, r, dt, hold, x0=0.0):
    """lsim of ξ = z − E r (E = G_ṙ) from z(0) = x0, outputs y = C ξ + (C E + D_r) r."""
    nr = rm.G.shape[1] // 2
    E = rm.G[:, nr:]
    plant = signal.StateSpace(rm.A, rm.A @ E + rm.G[:, :nr], rm.C, rm.C @ E + rm.D[:, :nr])
    t = np.arange(r.shape[0]) * dt
    return signal.lsim(plant, r, t, X0=x0 - E @ r[0], interp=hold == "foh")[1]


@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_simulation_equals_lsim_with_the_same_hold_to_1e10(hold):
    car = Vehicle("full8")
    dt = 1e-3
    r = road.wheel_realisations(SPECTRUM, car.road_input_positions(), 20.0 * 3.0, 20.0 * dt, 2, seed=4)
    res = simulate(car, r, dt, OUTPUTS, hold=hold)
    for q in range(2):
        reference = _lsim(car.road_matrices(OUTPUTS), r[q], dt, hold)
        err = np.abs(res.values[q] - reference).max(axis=0) / np.abs(reference).max(axis=0)
        assert err.max() < 1e-10
    x0 = np.linspace(-0.01, 0.01, 16)  # a given initial state (m, rad, m/s, rad/s)
    moved = simulate(car, r[:1], dt, OUTPUTS, hold=hold, x0=x0)
    reference = _lsim(car.road_matrices(OUTPUTS), r[0], dt, hold, x0)
    assert (np.abs(moved.values[0] - reference).max(axis=0) / np.abs(reference).max(axis=0)).max() < 1e-10


def test_closed_loop_without_limit_equals_lsim_of_the_closed_loop():
    loop = LqrLoop(Vehicle("quarter2"), q_scale=1e2, r_scale=1e-4)
    dt = 2e-3
    r = road.wheel_realisations(SPECTRUM, loop.road_input_positions(), 15.0 * 4.0, 15.0 * dt, 1, seed=5)[0]
    outputs = ["z_s_ddot", "suspension_travel", "u_force"]
    res = simulate(loop, r, dt, outputs)
    reference = _lsim(loop.road_matrices(outputs), r, dt, "foh")
    assert (np.abs(res.values[0] - reference).max(axis=0) / np.abs(reference).max(axis=0)).max() < 1e-10
    assert res.forces is None and res.saturated == 0.0


def test_saturated_loop_equals_a_cont2discrete_step_loop_and_clips_the_force():
    limit = 300.0
    loop = LqrLoop(Vehicle("quarter2"), q_scale=1e2, r_scale=1e-4, force_limit=limit)
    dt = 2e-3
    r = road.wheel_realisations(SPECTRUM, loop.road_input_positions(), 15.0 * 2.0, 15.0 * dt, 3, seed=6)
    res = simulate(loop, r, dt, ["z_s_ddot", "u_force"])
    lm = loop.loop_matrices(["z_s_ddot", "u_force"])
    E = lm.G[:, 1:]
    Gxi = lm.A @ E + lm.G[:, :1]
    Phi, Bu = signal.cont2discrete((lm.A, lm.B, np.eye(4), 0), dt, method="zoh")[:2]
    # First-order hold of r (the lsim construction, written out): expm of [[A, G_ξ, 0], [0, 0, I/dt], [0, 0, 0]]·dt.
    M = np.zeros((6, 6))
    M[:4, :4], M[:4, 4:5], M[4, 5] = lm.A * dt, Gxi * dt, 1.0
    X = linalg.expm(M)
    G1 = X[:4, 5:6]
    G0 = X[:4, 4:5] - G1
    for q in range(3):
        xi = -E[:, 0] * r[q, 0, 0]
        forces = []
        for k in range(r.shape[1]):
            z = xi + E[:, 0] * r[q, k, 0]
            u = np.clip(-lm.K @ z, -limit, limit)
            forces.append(u[0])
            if k + 1 < r.shape[1]:
                xi = Phi @ xi + Bu @ u + G0[:, 0] * r[q, k, 0] + G1[:, 0] * r[q, k + 1, 0]
        np.testing.assert_allclose(res.forces[q, :, 0], forces, rtol=1e-10, atol=1e-9 * limit)
    np.testing.assert_allclose(res.of("u_force"), res.forces[:, :, 0], rtol=1e-12)
    assert np.abs(res.forces).max() == pytest.approx(limit) and 0 < res.saturated < 1


def test_long_run_rms_converges_to_the_covariance_rms_within_the_run_length_tolerance():
    """Tolerance: an RMS estimated over total time T of a signal with one-sided PSD S has a relative
    standard deviation of at most 1/(2√(T·B_e)), B_e = (∫S df)²/∫S² df (Gaussian bound; random-phase
    harmonic roads vary less); allow 4 of them, plus the band-limit bias between the simulated
    (band-limited ISO road) and the covariance (unbounded w = 2) spectra, computed spectrally."""
    car = Vehicle("full8")
    fs, duration, realisations, speed = 500.0, 40.0, 6, 20.0
    res = simulate_road(car, SPECTRUM, speed, duration, ["y8_ddot", "y5_ddot"], fs=fs,
                        realisations=realisations, seed=11)
    skip = 5.0
    measured = res.rms(skip=skip)
    exact = covariance_rms(car, SPECTRUM, speed, ["y8_ddot", "y5_ddot"])
    f = np.geomspace(0.05, fs / 2, 4000)
    banded = road_response(car, SPECTRUM, speed, f, ["y8_ddot", "y5_ddot"])
    T = (duration - skip) * realisations
    for name in ("y8_ddot", "y5_ddot"):
        S = banded.of(name)
        bandwidth = np.trapezoid(S, f) ** 2 / np.trapezoid(S**2, f)
        sigma = 1.0 / (2.0 * math.sqrt(T * bandwidth))
        bias = abs(banded.rms()[name] / exact.of(name) - 1)
        assert measured[name] == pytest.approx(exact.of(name), rel=4 * sigma + bias), name


def test_rear_wheels_see_the_front_track_delayed_by_the_wheelbase_over_speed():
    car = Vehicle("full8")
    x = car.road_input_positions()[:, 0]
    speed = 20.0
    steps = 140
    dt = (x.max() - x.min()) / speed / steps  # the delay is a whole number of samples
    r = road.wheel_realisations(SPECTRUM, car.road_input_positions(), speed * 4.0, speed * dt, 1, seed=3)[0]
    front = [i for i in range(4) if x[i] == x.max()]
    rear = [i for i in range(4) if x[i] == x.min()]
    y = car.road_input_positions()[:, 1]
    for i in front:
        j = next(k for k in rear if y[k] == y[i])
        np.testing.assert_allclose(r[:, j], np.roll(r[:, i], steps), rtol=0, atol=1e-12 * np.abs(r).max())


def test_result_object_and_bad_input():
    import matplotlib

    matplotlib.use("Agg")
    car = Vehicle("quarter2")
    res = simulate_road(car, SPECTRUM, 20.0, 2.0, "z_s_ddot", fs=200.0, realisations=2, seed=1)
    assert res.values.shape == (2, 400, 1) and res.units == ("m/s^2",) and res.road_inputs == ("z_0",)
    frame = res.to_pandas(1)
    assert list(frame.columns) == ["z_s_ddot [m/s^2]", "z_0 [m]"] and frame.index.name == "time [s]"
    assert len(res.plot()) == 1
    with pytest.raises(InputError, match="road inputs"):
        simulate(car, np.zeros((10, 3)), 0.01, "z_s")
    with pytest.raises(InputError, match="fs: .* fs must be > 2·n2·v = 113.2 Hz"):
        simulate_road(car, SPECTRUM, 20.0, 2.0, fs=20.0)


def test_near_defective_system_is_stepped_and_still_equals_lsim():
    """κ(V) of Φ ≈ 10¹¹: the modal convolution would lose digits; the step loop takes over."""
    from analysis_loops import MatrixSystem

    A = [[-1.0, 1.0], [0.0, -1.0 - 1e-11]]
    G = [[0.0, 0.0], [1.0, 0.0]]
    system = MatrixSystem(A, G, np.eye(2), np.zeros((2, 2)))
    dt = 0.01
    r = np.sin(np.arange(400) * dt * 3.0)[:, None]
    res = simulate(system, r, dt, "all")
    reference = _lsim(system.road_matrices("all"), r, dt, "foh")
    assert np.abs(res.values[0] - reference).max() < 1e-10 * np.abs(reference).max()


def test_real_and_complex_modes_over_more_realisations_than_a_chunk_equal_lsim():
    """An overdamped quarter car (real eigenvalues of Φ next to a complex pair) and 35 realisations,
    more than one chunk of the modal recursion, each against its own lsim run, from a given state."""
    car = Vehicle("quarter2").with_parameters(c_s=2.5e4)
    assert np.any(np.linalg.eigvals(car.state_space()[0]).imag == 0)
    dt = 2e-3
    r = road.wheel_realisations(SPECTRUM, car.road_input_positions(), 20.0 * 0.6, 20.0 * dt, 35, seed=9)
    outputs = ["z_s_ddot", "suspension_travel", "z_u"]
    x0 = np.array([0.01, -0.02, 0.1, 0.3])
    res = simulate(car, r, dt, outputs, x0=x0)
    rm = car.road_matrices(outputs)
    for q in (0, 17, 31, 32, 34):
        reference = _lsim(rm, r[q], dt, "foh", x0)
        assert (np.abs(res.values[q] - reference).max(axis=0) / np.abs(reference).max(axis=0)).max() < 1e-10


def test_many_realisations_stepped_together_across_blocks_and_chunks_equal_lsim():
    """Enough realisations for the vectorised modal steps (modes × realisations ≥ 128), more than one chunk
    of them (256) and a record longer than one time block (1024 samples); each checked one against lsim."""
    car = Vehicle("full8")
    dt = 1e-3
    r = road.wheel_realisations(SPECTRUM, car.road_input_positions(), 20.0 * 1.2, 20.0 * dt, 260, seed=12)
    x0 = np.linspace(0.01, -0.01, 16)
    res = simulate(car, r, dt, OUTPUTS, x0=x0)
    rm = car.road_matrices(OUTPUTS)
    for q in (0, 255, 256, 259):
        reference = _lsim(rm, r[q], dt, "foh", x0)
        assert (np.abs(res.values[q] - reference).max(axis=0) / np.abs(reference).max(axis=0)).max() < 1e-10
