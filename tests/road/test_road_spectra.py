"""ISO 8608 spectra, synthesized profiles and their statistics.

References: ISO 8608:2016 (class G_d(n0) = 16·4^k × 10⁻⁶ m³, n0 = 0.1 cycles/m,
w = 2); the band integral σ² = G_d(n0) n0² (1/n1 − 1/n2); Dodds & Robson
(1973) for the isotropic coherency 2πnB·K₁(2πnB); Welch's method for the
estimated spectra, whose relative scatter per bin with K averaged segments is
about 1/√K for Gaussian data (less here: the harmonic amplitudes are fixed).
"""

import math

import numpy as np
import pytest
from scipy import integrate, signal, special

from fullcar import road
from fullcar.errors import InputError

POSITIONS = np.array([[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]])  # LF, RF, LR, RR (m)


def test_class_values_follow_the_standard():
    assert road.class_gd0("A") == pytest.approx(16e-6)
    assert road.class_gd0("c") == pytest.approx(256e-6)
    assert road.class_gd0("H") == pytest.approx(16 * 4**7 * 1e-6)


def test_temporal_forms_are_consistent():
    s = road.RoadSpectrum.from_class("B")
    v, f = 20.0, np.array([0.5, 2.0, 10.0])
    np.testing.assert_allclose(s.temporal_psd_hz(f, v), s.gd0 * (f / v / 0.1) ** -2 / v)
    np.testing.assert_allclose(s.temporal_psd_rad(2 * np.pi * f, v) * 2 * np.pi, s.temporal_psd_hz(f, v))
    # Variance is the same integral in every form.
    spatial = integrate.quad(lambda n: s.spatial_psd(n), *s.band, limit=200)[0]
    temporal = integrate.quad(lambda x: s.temporal_psd_hz(x, v), s.band[0] * v, s.band[1] * v, limit=200)[0]
    assert spatial == pytest.approx(s.variance(), rel=1e-9)
    assert temporal == pytest.approx(s.variance(), rel=1e-9)
    assert s.variance() == pytest.approx(s.gd0 * 0.1**2 * (1 / s.band[0] - 1 / s.band[1]))


@pytest.mark.parametrize("method", ["ifft", "harmonic"])
def test_welch_psd_matches_the_target_over_the_band(method):
    s = road.RoadSpectrum.from_class("C")
    # The harmonic sum costs samples × harmonics: its profile is sampled at 0.1 m (Nyquist
    # 5 cycles/m, above the band's 2.83), with segments of the same 204.8 m.
    dx = 0.05 if method == "ifft" else 0.1
    p = road.wheel_inputs(s, POSITIONS[:1], 20.0, 20_000 if method == "ifft" else 4_000, dx=dx, method=method,
                          n_harmonics=2000, seed=3)
    nperseg = 2**14 if method == "ifft" else 2**11
    n, psd = signal.welch(p.inputs[:, 0], fs=1 / dx, nperseg=nperseg)
    band = (n > 3 * s.band[0]) & (n < 0.8 * s.band[1])
    ratio = psd[band] / s.spatial_psd(n[band])
    segments = 2 * len(p.distance) // nperseg
    # Averages over groups of 10 bins: 5σ of the Gaussian bound is 5/√(10 K).
    groups = ratio[: ratio.size // 10 * 10].reshape(-1, 10).mean(axis=1)
    assert np.abs(groups - 1).max() < 5 / math.sqrt(10 * segments)


def test_ifft_profile_variance_is_the_band_integral():
    s = road.RoadSpectrum.from_class("D")
    p = road.wheel_inputs(s, POSITIONS[:1], 15.0, 50_000, dx=0.1, seed=7)
    # Parseval: fixed amplitudes make the sample variance exactly Σ|C|²/2 ...
    assert p.inputs[:, 0].var() == pytest.approx(0.5 * np.sum(np.abs(p.tracks.coefficients[0]) ** 2), rel=1e-12)
    # ... and that sum is the band integral up to the frequency step 1/length.
    assert p.inputs[:, 0].var() == pytest.approx(s.variance(), rel=5e-3)


def test_isotropic_coherence_closed_form_and_limits():
    n = np.array([0.0, 0.01, 0.1, 1.0])
    rho = road.isotropic_coherence(n, 1.6)
    x = 2 * np.pi * n[1:] * 1.6
    np.testing.assert_allclose(rho[1:], x * special.k1(x), rtol=1e-14)
    assert rho[0] == 1.0 and np.all(np.diff(rho) < 0)
    # General waviness: w = 2 from the Bessel-K_ν form with ν = w/2 = 1.
    np.testing.assert_allclose(road.isotropic_coherence(n, 1.6, waviness=2.0000001), rho, rtol=1e-6)


@pytest.mark.parametrize("coherence", ["isotropic", "none", "identical"])
def test_synthesized_left_right_coherency_matches_the_model(coherence):
    s = road.RoadSpectrum.from_class("C")
    dx, width = 0.05, 1.6
    p = road.wheel_inputs(s, [[0.0, width / 2], [0.0, -width / 2]], 20.0, 40_000, dx=dx, coherence=coherence, seed=11)
    left, right = p.inputs.T
    nperseg = 2**12
    n, pxy = signal.csd(left, right, fs=1 / dx, nperseg=nperseg)
    _, pxx = signal.welch(left, fs=1 / dx, nperseg=nperseg)
    _, pyy = signal.welch(right, fs=1 / dx, nperseg=nperseg)
    band = (n > 0.05) & (n < 1.0)
    measured = (pxy.real / np.sqrt(pxx * pyy))[band]
    model = {"isotropic": road.isotropic_coherence(n[band], width), "none": 0 * n[band],
             "identical": 1 + 0 * n[band]}[coherence]
    segments = 2 * len(left) // nperseg
    groups = (measured - model)[: measured.size // 8 * 8].reshape(-1, 8).mean(axis=1)
    assert np.abs(groups).max() < 4 / math.sqrt(8 * segments) + 1e-9


@pytest.mark.parametrize("method", ["ifft", "harmonic"])
def test_rear_wheels_see_the_front_track_delayed_by_the_wheelbase_exactly(method):
    s = road.RoadSpectrum.from_class("C")
    # 250 harmonics: the delay does not depend on how many there are, the cost does (ifft ignores it).
    p = road.wheel_inputs(s, POSITIONS, 20.0, 300.0, dx=0.05, method=method, n_harmonics=250, seed=5)
    wheelbase = POSITIONS[0, 0] - POSITIONS[2, 0]
    # Reference: the harmonic sum itself, evaluated at x − wheelbase.
    for front, rear in ((0, 2), (1, 3)):
        track = int(np.flatnonzero(p.tracks.lateral == POSITIONS[front, 1])[0])
        expected = p.tracks.evaluate(p.distance, shift=wheelbase, track=track)
        scale = np.abs(expected).max()
        np.testing.assert_allclose(p.inputs[:, rear], expected, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(p.inputs[:, front], p.tracks.evaluate(p.distance, track=track),
                                   rtol=0, atol=1e-12 * scale)
    assert p.time[1] - p.time[0] == pytest.approx(0.05 / 20.0)


def test_same_seed_same_road_different_seed_different_road():
    s = road.RoadSpectrum.from_class("B")
    a = road.wheel_inputs(s, POSITIONS, 10.0, 100.0, seed=1).inputs
    b = road.wheel_inputs(s, POSITIONS, 10.0, 100.0, seed=1).inputs
    c = road.wheel_inputs(s, POSITIONS, 10.0, 100.0, seed=2).inputs
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_cross_spectral_matrix_is_hermitian_with_coherence_and_delay():
    s = road.RoadSpectrum.from_class("C")
    f = np.array([0.5, 1.0, 4.0])
    v = 20.0
    S = road.cross_spectral_matrix(s, POSITIONS, v, f)
    np.testing.assert_allclose(S, np.conj(np.swapaxes(S, 1, 2)))
    g = s.temporal_psd_hz(f, v)
    np.testing.assert_allclose(np.diagonal(S, axis1=1, axis2=2).real, np.repeat(g[:, None], 4, 1))
    tau = (POSITIONS[0, 0] - POSITIONS[2, 0]) / v
    np.testing.assert_allclose(S[:, 2, 0], g * np.exp(-2j * np.pi * f * tau))  # R_rear = R_front e^{-iωτ}
    np.testing.assert_allclose(S[:, 1, 0], g * road.isotropic_coherence(f / v, 1.6))
    assert np.all(np.linalg.eigvalsh(S).min(axis=1) > -1e-12 * g)


def test_cross_spectral_matrix_agrees_with_synthesized_profiles():
    """The model S(f) against Welch cross-spectra of a synthesized road, delay included."""
    s = road.RoadSpectrum.from_class("C")
    v, dx = 20.0, 0.05
    p = road.wheel_inputs(s, POSITIONS, v, 20_000, dx=dx, seed=2)
    fs = v / dx
    # Same track, delayed (LR against LF), and across tracks where ρ > 0.5 (LR against RF).
    for i, j, top in ((2, 0, 10.0), (2, 1, 1.5)):
        f, pxy = signal.csd(p.inputs[:, i], p.inputs[:, j], fs=fs, nperseg=2**12)
        band = (f > 0.5) & (f < top)
        S = road.cross_spectral_matrix(s, POSITIONS, v, f[band])
        # scipy's csd(x, y) estimates E[X* Y]; S_ij = E[R_i R_j*], so csd(x=i, y=j) = conj(S_ij).
        ratio = pxy[band] / np.conj(S[:, i, j])
        assert np.median(np.abs(ratio - 1)) < 0.15, (i, j)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: road.class_gd0("Z"), "road_class: must be one of A, B"),
        (lambda: road.RoadSpectrum(1e-4, band=(2.0, 1.0)), "need n1 < n2"),
        (lambda: road.RoadSpectrum(-1e-4), "gd0: must be > 0"),
        (lambda: road.RoadSpectrum(float("nan")), "gd0: must be finite"),
        (lambda: road.RoadSpectrum.from_class("C").temporal_psd_hz([1.0], 0.0), "speed: must be > 0"),
        (lambda: road.wheel_inputs(road.RoadSpectrum.from_class("C"), POSITIONS, -5.0, 100.0), "speed: must be > 0"),
        (lambda: road.wheel_inputs(road.RoadSpectrum.from_class("C"), POSITIONS, 5.0, -100.0), "length: must be > 0"),
        (lambda: road.wheel_inputs(road.RoadSpectrum.from_class("C"), POSITIONS, 5.0, 100.0, coherence="partial"),
         "coherence: must be one of"),
        (lambda: road.wheel_inputs(road.RoadSpectrum.from_class("C"), [[0.0, 1.0, 2.0]], 5.0, 100.0),
         "positions: expected (N, 2), got (1, 3)"),
        (lambda: road.wheel_inputs(road.RoadSpectrum.from_class("C"), POSITIONS, 5.0, 100.0, dx=0.5), "dx: must be <"),
        (lambda: road.isotropic_coherence([0.1, float("inf")], 1.6), "n: must be finite"),
        (lambda: road.isotropic_coherence([0.1], 0.0), "track_width: must be > 0"),
    ],
)
def test_bad_road_input_is_refused_clearly(call, message):
    with pytest.raises(InputError) as info:
        call()
    assert message in str(info.value)


def test_half_car_cross_spectrum_is_one_track_with_the_wheelbase_delay():
    """Two contacts on one track (a half car): coherency 1, phase the delay."""
    from fullcar.parameters import default_parameters
    from fullcar.generated import half5

    positions = half5.road_input_positions(default_parameters("half5"))
    s = road.RoadSpectrum.from_class("C")
    f = np.array([0.7, 3.0])
    S = road.cross_spectral_matrix(s, positions, 20.0, f)
    assert S.shape == (2, 2, 2)
    tau = (positions[0, 0] - positions[1, 0]) / 20.0
    np.testing.assert_allclose(np.abs(S[:, 1, 0]), s.temporal_psd_hz(f, 20.0))
    np.testing.assert_allclose(S[:, 1, 0] / S[:, 0, 0], np.exp(-2j * np.pi * f * tau))
