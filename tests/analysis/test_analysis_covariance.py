"""Covariance (Lyapunov) RMS on random roads (fullcar.analysis.covariance; the road model's own
tests are tests/road/test_road_statespace.py).

References: the spectral RMS of fullcar.analysis.road_response (|H|² times
the cross-spectral matrix of fullcar.road, integrated on a fine grid over an
effectively unlimited band), for the quarter car and for full8 with
coherence and wheelbase delay; for the cold covariance (a new speed, road
class, waviness, geometry or car, the cached and uncached paths) SciPy's
scipy.linalg.solve_continuous_lyapunov on the whole augmented system with the
road model composed at that speed, balanced by scipy.linalg.matrix_balance,
to 1e-9 (measured: 3e-13 to 4e-11).

Tolerances: the spectral quadrature (trapezoid on 20 000 log-spaced points
from 1 mHz to 100 kHz) is good to 10⁻⁴ relative in RMS; the coherence fit
adds at most fit_error/2 (its PSD error is ≤ fit_error·G); the Padé delay
of order 10 adds < 10⁻⁵, of order 8 < 5·10⁻⁴ (measured, docs/analysis.md).
"""

import re

import numpy as np
import pytest

from analysis_loops import LqrLoop
from fullcar import road
from fullcar.analysis import covariance_rms, road_response
from fullcar.errors import InputError
from fullcar.road.statespace import coherence_filters
from fullcar.vehicle import Vehicle

SPECTRUM = road.RoadSpectrum.from_class("C")
UNLIMITED = road.RoadSpectrum(SPECTRUM.gd0, band=(1e-4, 1e3))  # the widest band fullcar.road accepts
GRID = np.geomspace(1e-3, 1e5, 20000)
QUADRATURE = 1e-4
FULL8_OUTPUTS = ["y5_ddot", "y6_ddot", "y7_ddot", "y8_ddot", "suspension1_travel", "suspension3_travel",
                 "tyre1_deflection", "tyre4_deflection"]


def _compare(system, outputs, rel, **options):
    spectral = road_response(system, UNLIMITED, 20.0, GRID, outputs,
                             **{k: v for k, v in options.items() if k in ("coherence", "front_rear")}).rms()
    covariance = covariance_rms(system, SPECTRUM, 20.0, outputs, **options)
    for name in outputs:
        assert covariance.of(name) == pytest.approx(spectral[name], rel=rel), name
    return covariance


def test_quarter_car_covariance_rms_equals_the_spectral_rms():
    _compare(Vehicle("quarter2"), ["z_s_ddot", "suspension_travel", "tyre_deflection"], QUADRATURE)


def test_full8_with_coherence_and_delay_agrees_with_the_spectral_rms_within_the_fit_error():
    car = Vehicle("full8")
    res = _compare(car, FULL8_OUTPUTS, rel=coherence_filters()[2] / 2 + 5e-4 + QUADRATURE)
    assert res.road.pade_order == 8 and res.road.fit_error < 3e-3


@pytest.mark.parametrize("coherence", ["none", "identical"])
def test_full8_with_exact_coherence_and_order_10_delay_equals_the_spectral_rms(coherence):
    _compare(Vehicle("full8"), FULL8_OUTPUTS, 1e-5 + QUADRATURE, coherence=coherence, pade_order=10)


def test_closed_loop_covariance_equals_the_closed_loop_spectral_rms():
    loop = LqrLoop(Vehicle("quarter2"), q_scale=1e2, r_scale=1e-4)
    # An LQR on absolute states pulls the body towards the ground frame: only outputs with no static
    # response to the road level are stationary. Of those, the accelerations' spectra decay fast enough
    # at both ends for the truncated quadrature of the reference.
    _compare(loop, ["z_s_ddot"], QUADRATURE)


def test_outputs_without_a_stationary_variance_are_refused_with_the_reason():
    car = Vehicle("full8")
    with pytest.raises(InputError, match="y5 respond statically"):
        covariance_rms(car, SPECTRUM, 20.0, ["y8_ddot", "y5"])
    with pytest.raises(InputError, match="tyre1_load feel the road rate directly.*rate_cutoff"):
        covariance_rms(car, SPECTRUM, 20.0, "tyre1_load")
    limited = covariance_rms(car, SPECTRUM, 20.0, "tyre1_load", rate_cutoff=60.0)
    assert np.isfinite(limited.of("tyre1_load")) and limited.of("tyre1_load") > 0


def test_result_object_accessors_and_frame():
    res = covariance_rms(Vehicle("quarter2"), SPECTRUM, 20.0, "z_s_ddot")
    assert res.outputs == ("z_s_ddot",) and res.units == ("m/s^2",)
    assert res.rms() == {"z_s_ddot": res.of("z_s_ddot")}
    frame = res.to_pandas()
    assert frame.loc["z_s_ddot", "rms"] == res.of("z_s_ddot") and frame.loc["z_s_ddot", "unit"] == "m/s^2"


@pytest.mark.parametrize("speed", [7.3, 23.9])
@pytest.mark.parametrize("options", [{}, {"coherence": "none"}, {"front_rear": "independent"}])
def test_a_new_speed_equals_scipy_on_the_whole_augmented_system_to_1e9(speed, options):
    """The road model at a new speed is the 1 m/s model rescaled (its factors reused); reference:
    scipy.linalg.solve_continuous_lyapunov on the whole augmented system [z̃, ζ] of the road model
    composed from its blocks at that speed, and that model's transfer function √v Ĥ(s/v)."""
    from scipy.linalg import solve_continuous_lyapunov

    from fullcar.analysis.covariance import augmented_system
    from fullcar.road.statespace import _built_road_rate_model

    car = Vehicle("full8")
    outputs = ["y8_ddot", "y5_ddot", "y6_ddot", "suspension2_travel", "tyre3_deflection"]
    rm = car.road_matrices(outputs)
    positions = car.road_input_positions()
    args = (SPECTRUM, tuple(map(tuple, positions.tolist())), speed, options.get("coherence", "isotropic"),
            options.get("front_rear", "delay"), 8, None)
    built = _built_road_rate_model(*args)
    scaled = road.road_rate_model(SPECTRUM, positions, speed, **options)
    assert scaled.speed_scaling is not None and scaled.speed_scaling[1] == speed
    for s in 2j * np.pi * np.array([0.3, 2.0, 11.0]):
        h = [m.C @ np.linalg.solve(s * np.eye(m.A.shape[0]) - m.A, m.B) + m.D for m in (built, scaled)]
        np.testing.assert_allclose(h[1], h[0], rtol=1e-11, atol=1e-13 * np.abs(h[0]).max())
    M, B1, C2 = augmented_system(rm.A, rm.G, rm.C, rm.D, built)
    n, nw = rm.A.shape[0], built.A.shape[0]
    A_a = np.block([[rm.A, M], [np.zeros((nw, n)), built.A]])
    B_a, C_a = np.vstack([B1, built.B]), np.hstack([rm.C, C2])
    reference = C_a @ solve_continuous_lyapunov(A_a, -0.5 * B_a @ B_a.T) @ C_a.T
    result = covariance_rms(car, SPECTRUM, speed, outputs, **options)
    np.testing.assert_allclose(result.covariance, reference, rtol=1e-9, atol=1e-9 * np.abs(np.diag(reference)).min())


# -- the cold covariance: the car's factors cached by content, the road rescaled with speed ------------------
COLD_OUTPUTS = ["y8_ddot", "y5_ddot", "y7_ddot", "suspension2_travel", "suspension3_travel", "tyre1_deflection",
                "tyre4_deflection"]


def _empty_caches():
    """Forget every factor the covariance caches per system (the uncached path)."""
    from fullcar.analysis import covariance, lyapunov, signals

    for cache in (lyapunov._one_factors, lyapunov._one_eigen, covariance._one_static_map,
                  signals._time_scales_checked):
        cache.cache_clear()


def _scipy_covariance(system, spectrum, speed, outputs, **options):
    """C_a P C_aᵀ by scipy.linalg.solve_continuous_lyapunov on the whole augmented system [z̃, ζ], with the
    road model composed from its blocks at ``speed`` (not the rescaled 1 m/s model), balanced first by SciPy's
    matrix_balance (a similarity by powers of two, so exact: unbalanced, SciPy loses digits on a loop)."""
    from scipy.linalg import matrix_balance, solve_continuous_lyapunov

    from fullcar.analysis.covariance import augmented_system
    from fullcar.road.statespace import _built_road_rate_model

    positions = tuple(map(tuple, system.road_input_positions().tolist()))
    built = _built_road_rate_model(spectrum, positions, speed, options.get("coherence", "isotropic"),
                                   options.get("front_rear", "delay"), 8, None)
    assert built.speed_scaling is None
    rm = system.road_matrices(outputs)
    M, B1, C2 = augmented_system(rm.A, rm.G, rm.C, rm.D, built, outputs)
    n, nw = rm.A.shape[0], built.A.shape[0]
    A_a = np.block([[rm.A, M], [np.zeros((nw, n)), built.A]])
    B_a, C_a = np.vstack([B1, built.B]), np.hstack([rm.C, C2])
    _, (d, _) = matrix_balance(A_a, permute=False, separate=True)
    B_d = B_a / d[:, None]
    P = solve_continuous_lyapunov(A_a * (d[None, :] / d[:, None]), -0.5 * B_d @ B_d.T)
    return (C_a * d[None, :]) @ P @ (C_a * d[None, :]).T


def _assert_scipy(covariance, reference, rtol=1e-9):
    np.testing.assert_allclose(covariance, reference, rtol=rtol, atol=rtol * np.abs(np.diag(reference)).min())


GEOMETRY = {"L1": 1.31, "L2": 1.52, "B": 1.48}  # m: another wheelbase split and track


@pytest.mark.parametrize("case", ["new speed", "new spectrum", "new waviness", "new geometry", "new damper"])
def test_cold_covariance_cached_and_uncached_equal_scipy_to_1e9(case):
    """A car analysed before (its factors cached) at a new speed or on a new spectrum, or a new car of
    another geometry (a new road model) or of the same geometry: each equal to SciPy's Lyapunov solve on its
    whole augmented system to 1e-9, the cached call equal to the uncached one to the bit, the car factored
    once."""
    from fullcar.analysis import lyapunov
    from fullcar.parameters import default_parameters

    car, spectrum, speed = Vehicle("full8"), SPECTRUM, 23.9
    covariance_rms(car, SPECTRUM, 20.0, COLD_OUTPUTS)  # what was analysed before
    if case == "new speed":
        pass
    elif case == "new spectrum":
        spectrum = road.RoadSpectrum.from_class("D")
    elif case == "new waviness":
        spectrum = road.RoadSpectrum(SPECTRUM.gd0, waviness=2.5)
    else:
        changes = GEOMETRY if case == "new geometry" else {"c2": 1400.0, "c6": 900.0}
        car = Vehicle("full8", dict(default_parameters("full8")) | changes)
    reference = _scipy_covariance(car, spectrum, speed, COLD_OUTPUTS)
    info = lyapunov._one_factors.cache_info
    before = info()
    cold = covariance_rms(car, spectrum, speed, COLD_OUTPUTS).covariance
    seen = case in ("new speed", "new spectrum", "new waviness")  # the car analysed before
    assert info().hits == before.hits + seen
    _assert_scipy(cold, reference)
    again = covariance_rms(car, spectrum, speed * 1.37, COLD_OUTPUTS)  # and a further new speed
    assert info().hits == before.hits + 1 + seen
    _assert_scipy(again.covariance, _scipy_covariance(car, spectrum, speed * 1.37, COLD_OUTPUTS))
    _empty_caches()
    np.testing.assert_array_equal(covariance_rms(car, spectrum, speed, COLD_OUTPUTS).covariance, cold)
    assert info().hits == 0 and info().misses == 1


def test_a_changed_matrix_is_not_served_the_cached_factors():
    """The cache is keyed by the matrices' content: the same system object with a changed A (in place)
    is solved again, equal to SciPy's solve of the new system."""
    from analysis_loops import MatrixSystem

    rm = Vehicle("full8").road_matrices(COLD_OUTPUTS[:3])
    system = MatrixSystem(rm.A.copy(), rm.G, rm.C, rm.D, Vehicle("full8").road_input_positions())
    first = covariance_rms(system, SPECTRUM, 20.0, ["y1", "y2", "y3"]).covariance
    system.A[:, 8:] *= 1.3  # every damper 30 % harder
    changed = covariance_rms(system, SPECTRUM, 20.0, ["y1", "y2", "y3"]).covariance
    assert not np.allclose(changed, first, rtol=1e-3)
    _assert_scipy(changed, _scipy_covariance(system, SPECTRUM, 20.0, ["y1", "y2", "y3"]))


class _Declared:
    """``system`` with its ``feedback`` declared anew (a user's road system may say either)."""

    def __init__(self, system, feedback: bool):
        self.system, self.feedback = system, feedback
        self.road_inputs, self.plant, self.law, self.realisable = (system.road_inputs, system.plant, system.law,
                                                                   system.realisable)

    def __getattr__(self, name):
        return getattr(self.system, name)


@pytest.fixture(scope="module")
def designed_loop():
    """The balanced scheme designed on full7 and closed on full8: 36 states, κ(V) ≈ 4·10⁸."""
    from fullcar.design import design

    return design(Vehicle("full7", seat="lump"), "balanced").close(Vehicle("full8"))


@pytest.mark.parametrize("feedback", [True, False])
def test_an_ill_conditioned_loop_takes_the_schur_path_cached_and_uncached(designed_loop, feedback, monkeypatch):
    """A loop's eigenvectors are too ill-conditioned for the eigenbasis route: as a loop (feedback) it is
    solved by Schur blocks, and declared passive (a user's system) the cascade sees κ(V) > 10³ and falls back
    to them. At a new speed, cached and uncached, equal to SciPy on the balanced augmented system to 1e-9."""
    from fullcar.analysis import lyapunov

    system = _Declared(designed_loop, feedback)
    outputs = ["y8_ddot", "y5_ddot", "suspension1_travel", "suspension4_travel", "u1_force"]
    rm = system.road_matrices(outputs)
    assert lyapunov._eigenbasis(rm.A[None])[3][0] > 1e3 * lyapunov.CASCADE_CONDITION_LIMIT
    calls = []
    blocks = lyapunov._blocks
    monkeypatch.setattr(lyapunov, "_blocks", lambda *args: calls.append(1) or blocks(*args))
    covariance_rms(system, SPECTRUM, 20.0, outputs)
    _empty_caches()
    results = [covariance_rms(system, SPECTRUM, 17.3, outputs).covariance for _ in range(2)]  # uncached, cached
    assert len(calls) == 3
    np.testing.assert_array_equal(results[1], results[0])
    _assert_scipy(results[0], _scipy_covariance(system, SPECTRUM, 17.3, outputs))


class _Counted:
    """Counts the calls of np.linalg.eig and np.linalg.eigvals (by matrix size) while it is in place."""

    def __init__(self, monkeypatch):
        self.calls = []
        for name in ("eig", "eigvals"):
            original = getattr(np.linalg, name)
            monkeypatch.setattr(np.linalg, name, self._wrap(name, original))

    def _wrap(self, name, original):
        def counted(a, *args, **kwargs):
            self.calls.append((name, np.shape(a)[-1]))
            return original(a, *args, **kwargs)
        return counted

    def of(self, n):
        return sorted(name for name, size in self.calls if size == n)


def test_a_new_car_is_decomposed_once_for_its_time_scales_and_its_eigenbasis(monkeypatch):
    """The first covariance of a new passive car (another c2) computes one eig of its 16-state matrix,
    shared by the time-scale check and the eigenbasis (no eigvals), equal to SciPy's Lyapunov solve on the
    augmented system to 1e-9 and, with every cache emptied, to itself to the bit; a loop on a new car pays
    the check's eigvals of its plant and no eig of it (its covariance takes Schur forms)."""
    from fullcar.design import static_controller
    from fullcar.parameters import default_parameters

    covariance_rms(Vehicle("full8"), SPECTRUM, 20.0, COLD_OUTPUTS)  # the road model and its factors exist
    car = Vehicle("full8", dict(default_parameters("full8")) | {"c2": 1111.0})
    counted = _Counted(monkeypatch)
    first = covariance_rms(car, SPECTRUM, 20.0, COLD_OUTPUTS).covariance
    assert counted.of(16) == ["eig"]
    _assert_scipy(first, _scipy_covariance(car, SPECTRUM, 20.0, COLD_OUTPUTS))
    _empty_caches()
    np.testing.assert_array_equal(covariance_rms(car, SPECTRUM, 20.0, COLD_OUTPUTS).covariance, first)
    assert counted.of(16) == ["eig", "eig"]

    plant = Vehicle("full8", dict(default_parameters("full8")) | {"c2": 1222.0})
    gain = np.zeros((4, 16))
    gain[:, 8:12] = 500.0 * np.eye(4)  # skyhook-like: each actuator against its wheel's velocity
    loop = static_controller(plant, gain).close()
    counted.calls.clear()
    outputs = ["y8_ddot", "suspension1_travel"]
    looped = covariance_rms(loop, SPECTRUM, 20.0, outputs).covariance
    assert counted.of(16) == ["eigvals"]
    _assert_scipy(looped, _scipy_covariance(loop, SPECTRUM, 20.0, outputs))


def test_the_eigen_cache_keyed_by_content_never_serves_another_matrix():
    """The shared decomposition is served again for equal bytes (another array of the same content), never for
    a matrix changed by one ulp in one entry: that one gets np.linalg.eig's own decomposition, to the bit."""
    from fullcar.analysis.lyapunov import _state_eigen

    A = np.array(Vehicle("full8").state_space()[0])
    lam, V = _state_eigen(A)
    assert _state_eigen(A.copy())[0] is lam and not lam.flags.writeable
    changed = A.copy()
    changed[12, 3] = np.nextafter(changed[12, 3], np.inf)
    other, vectors = _state_eigen(changed)
    assert other is not lam  # (one ulp may leave the eigenvalues' bits as they were: not served, all the same)
    expected, expected_vectors = np.linalg.eig(changed)
    np.testing.assert_array_equal(other, expected.astype(complex))
    np.testing.assert_array_equal(vectors, expected_vectors.astype(complex))
    np.testing.assert_array_equal(_state_eigen(A)[1], np.linalg.eig(A)[1].astype(complex))


@pytest.mark.parametrize("model", ["quarter2", "pitch2", "half4", "half5", "full7", "full8"])
def test_time_scale_decisions_with_the_shared_eigenvalues_equal_those_of_eigvals(model):
    """time_scales given eig's eigenvalues (what road_system(eigenbasis=True) passes) decides as it does with
    its own eigvals, on each model's default car and on cars with one stiffness stretched towards and past the
    limit (MAX_SPREAD): the same spread to 1e-12 relative, the same refusals with the same message."""
    from fullcar.analysis.signals import road_system
    from fullcar.errors import NumericalError
    from fullcar.parameters import default_parameters
    from fullcar.validation import time_scales

    base = default_parameters(model)
    kinds = Vehicle(model).module.PARAMETER_KINDS
    stiffness = next(name for name in base if kinds[name] == "stiffness")
    decided = []
    for factor in (1.0, 1e4, 1e6, 1e7, 3e7, 1e8, 3e8, 1e9, 1e12):  # the spread grows about as the factor
        params = dict(base) | {stiffness: base[stiffness] * factor}
        A = np.array(Vehicle(model, params).state_space()[0])
        outcomes = []
        for eigenvalues in (None, np.linalg.eig(A)[0]):
            try:
                outcomes.append(time_scales(model, A, eigenvalues))
            except NumericalError as error:
                outcomes.append(str(error))
        if isinstance(outcomes[0], float):
            assert outcomes[1] == pytest.approx(outcomes[0], rel=1e-12)
        else:
            assert outcomes[1] == outcomes[0]
            with pytest.raises(NumericalError, match="time scales span too far"):
                road_system(Vehicle(model, params), "states", eigenbasis=True)
        decided.append(isinstance(outcomes[0], float))
    assert decided[0] and not decided[-1]  # both decisions were exercised


def _road_only_system(n_states: int, batch):
    """(A, G, B1, C, D) of a system whose one output is fed by the road alone (D ≠ 0): the front wheel's road
    rate, band-limited to 20 Hz so that its variance is finite. Its n_states states are stable, unexcited and
    unobserved, so the output's covariance cannot depend on them."""
    from fullcar.analysis.lyapunov import road_modes

    model = road.road_rate_model(road.RoadSpectrum.from_class("C"), [[1.0, 0.0], [-1.0, 0.0]], 20.0,
                                 rate_cutoff=20.0)
    modes = road_modes(model)
    k, nn = modes.H.shape[0], modes.B.shape[1]
    D = np.zeros((1, k))
    D[0, k // 2] = 1.0  # the front wheel's road rate, m/s
    arrays = (-np.eye(n_states), np.zeros((n_states, k)), np.zeros((n_states, nn)), np.zeros((1, n_states)), D)
    if batch is not None:
        arrays = tuple(np.broadcast_to(X, (batch,) + X.shape).copy() for X in arrays)
    return arrays, modes


@pytest.mark.parametrize("batch", [None, 1, 3])
def test_a_system_without_states_has_the_covariance_of_its_road_feed(batch):
    """n = 0 (an output of the road heights alone, D ≠ 0): the covariance is that of a system with the same feed and
    one stable state that neither the road nor the output sees, single and batched (an empty eigenbasis used to
    raise a bare ValueError)."""
    from fullcar.analysis.lyapunov import road_covariance

    empty, modes = _road_only_system(0, batch)
    one, _ = _road_only_system(1, batch)
    got, reference = road_covariance(*empty, modes), road_covariance(*one, modes)
    assert got.shape == reference.shape == ((1, 1) if batch is None else (batch, 1, 1))
    assert np.all(reference > 0)
    np.testing.assert_allclose(got, reference, rtol=1e-13, atol=0)


@pytest.mark.parametrize("feedback", [False, True])
def test_an_empty_batch_has_an_empty_covariance(feedback):
    from fullcar.analysis.lyapunov import road_covariance

    arrays, modes = _road_only_system(2, 0)
    assert road_covariance(*arrays, modes, feedback=feedback).shape == (0, 1, 1)


@pytest.mark.parametrize("shape", [(2, 2, 2), (2, 3), (4,)])
def test_time_scales_refuses_what_is_not_one_square_matrix(shape):
    """A stack of matrices (or a non-square or flat array) is one InputError naming the shape: its ‖A‖₁ would
    be summed over the stack and give a number for no matrix."""
    from fullcar.validation import time_scales

    with pytest.raises(InputError, match=re.escape(f"expected a square state matrix (n, n), got shape {shape}")):
        time_scales("stack", -np.ones(shape))


def test_an_unstable_system_is_refused_alike_by_both_solvers_and_a_batch_names_its_set():
    """One unstable system (an eigenvalue at +1/s) gets the same refusal from the eigenbasis (passive) and the
    Schur (feedback) paths, naming the eigenvalue; in a batch the message counts the unstable sets and names
    the first."""
    from fullcar.analysis.lyapunov import road_covariance

    (A, G, B1, C, D), modes = _road_only_system(2, None)
    A = np.diag([-1.0, 1.0])
    for feedback in (False, True):
        with pytest.raises(InputError, match=r"^system: not asymptotically stable \(eigenvalue 1\); a stationary"):
            road_covariance(A, G, B1, C, D, modes, feedback=feedback)
    batch = [np.stack([X, X]) for X in (A, G, B1, C, D)]
    batch[0][0] = -np.eye(2)
    with pytest.raises(InputError, match=r"1 of 2 systems are not asymptotically stable \(first: set 1, eigenvalue 1\)"):
        road_covariance(*batch, modes)
