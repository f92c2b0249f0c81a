"""The road as a state-space model (fullcar.road.statespace): its blocks and its two views.

References: python-control's ``control.pade`` (the Padé coefficients, by its
own recursion) and the closed-form transfer function N(sτ)/D(sτ); the
isotropic coherence of fullcar.road.coherence; fullcar.road.cross_spectral_matrix
(|H|² of the white-noise model against S_ṙ(f) = (2πf)² S_r(f)); the ISO 8608
PSD for waviness ≠ 2; transfer functions of the observer against the model.
"""

import math

import numpy as np
import pytest

from fullcar import road
from fullcar.errors import InputError
from fullcar.road import road_model, road_rate_model, white_noise_intensity
from fullcar.road.statespace import coherence_filters, pade_coefficients, pade_state_space, tracks
from fullcar.vehicle import Vehicle

SPECTRUM = road.RoadSpectrum.from_class("C")
UNLIMITED = road.RoadSpectrum(SPECTRUM.gd0, band=(1e-4, 1e3))  # the widest band fullcar.road accepts
FULL8 = Vehicle("full8").road_input_positions()
SEVEN = Vehicle("full7", seat="lump")


def _response(model, f):
    """H(i2πf) (F, r, nn) of ṙ = C ζ + D n."""
    n = model.A.shape[0]
    return np.array([model.C @ np.linalg.solve(2j * math.pi * fi * np.eye(n) - model.A, model.B) + model.D
                     for fi in np.atleast_1d(f)])


def _spectra(model, f):
    H = _response(model, f)
    return np.einsum("fij,fkj->fik", H, H.conj())


# -- the Padé block ------------------------------------------------------------------------------
@pytest.mark.parametrize("order", range(1, 11))
def test_closed_form_pade_coefficients_equal_control_pade(order):
    """control.pade normalises D's leading coefficient to 1 and writes descending powers of s."""
    import control

    tau = 0.144
    num, den = control.pade(tau, order)
    c = pade_coefficients(order)
    j = np.arange(order + 1)
    d = (c * tau**j)[::-1]
    n = (c * (-tau) ** j)[::-1]
    np.testing.assert_allclose(d / d[0], den, rtol=1e-13)
    np.testing.assert_allclose(n / d[0], num, rtol=1e-13)


@pytest.mark.parametrize("order", range(1, 11))
def test_pade_cascade_is_the_pade_transfer_function_and_well_scaled(order):
    import control

    tau = 0.144
    s = 2j * np.pi * np.logspace(-1, 2, 60)
    A, B, C, D = pade_state_space(tau, order)
    H = np.array([(C @ np.linalg.solve(x * np.eye(order) - A, B) + D)[0, 0] for x in s])
    c = pade_coefficients(order)
    closed = np.polyval((c * (-1.0) ** np.arange(order + 1))[::-1], s * tau) / np.polyval(c[::-1], s * tau)
    num, den = control.pade(tau, order)
    np.testing.assert_allclose(H, closed, atol=1e-12)
    np.testing.assert_allclose(H, np.polyval(num, s) / np.polyval(den, s), atol=1e-12)  # 2.8e-14 measured
    assert np.abs(A).max() < 10 * order / tau


def test_pade_delay_and_its_phase_error_use_the_cascade():
    A, B, C, D = pade_state_space(0.1, 6)
    block = road.pade_delay(0.1, 6)
    assert all(np.array_equal(np.asarray(x), y) for x, y in zip((block.A, block.B, block.C, block.D), (A, B, C, D)))
    f = np.array([0.5, 2.0, 8.0])
    H = np.array([(C @ np.linalg.solve(2j * np.pi * x * np.eye(6) - A, B) + D)[0, 0] for x in f])
    np.testing.assert_allclose(road.pade_phase_error(0.1, 6, f), np.abs(np.angle(H * np.exp(2j * np.pi * f * 0.1))),
                               atol=1e-15)


# -- the coherence fit ----------------------------------------------------------------------------
@pytest.mark.parametrize("waviness", [2.0, 2.5])
def test_coherence_filters_reproduce_the_isotropic_coherence_within_their_stated_error(waviness):
    (zp, pp, kp), (zm, pm, km), error = coherence_filters(waviness)
    assert 0 < error < 3e-3 and zm[0] == 0.0 and max(zp + pp + zm[1:] + pm) < 0  # minimum phase, stable
    x = np.geomspace(1e-3, 1e3, 2000)
    s = 1j * x[:, None]
    plus = np.abs(kp * np.prod(s - np.array(zp), 1) / np.prod(s - np.array(pp), 1)) ** 2
    minus = np.abs(km * np.prod(s - np.array(zm), 1) / np.prod(s - np.array(pm), 1)) ** 2
    rho = road.isotropic_coherence(x / (2 * np.pi), 1.0, waviness)
    # The stated error is the maximum on the fit's own 600-point grid; this grid is finer, so a peak
    # between two of its points may stand a hair above it.
    assert (np.abs(plus - (1 + rho) / 2) + np.abs(minus - (1 - rho) / 2)).max() <= error * 1.01


# -- the white-noise view --------------------------------------------------------------------------
@pytest.mark.parametrize("front_rear", ["independent", "simultaneous"])
def test_road_rate_model_cross_spectra_match_the_isotropic_road_within_the_fit_error(front_rear):
    """Rates: S_ṙ(f) = (2πf)² S_r(f); no Padé block, so the coherence fit is all the error."""
    model = road_rate_model(SPECTRUM, FULL8, 20.0, front_rear=front_rear)
    assert model.pade_order is None
    f = np.geomspace(0.05, 80.0, 60)
    S = _spectra(model, f)
    ref = road.cross_spectral_matrix(UNLIMITED, FULL8, 20.0, f, front_rear=front_rear) * \
        (2 * math.pi * f[:, None, None]) ** 2
    track = ref[:, 0, 0].real
    np.testing.assert_array_less(np.abs(S - ref).max(axis=(1, 2)), model.fit_error * track * (1 + 1e-9))


def test_road_rate_model_with_delays_matches_the_road_within_the_pade_error():
    """Exact coherence ("none"), order 10: the Padé phase error at ≤ 5 Hz over 0.145 s is < 1e-6."""
    model = road_rate_model(SPECTRUM, FULL8, 20.0, coherence="none", pade_order=10)
    assert model.pade_order == 10 and model.fit_error == 0.0 and model.A.shape == (20, 20)
    f = np.geomspace(0.05, 5.0, 30)
    ref = road.cross_spectral_matrix(UNLIMITED, FULL8, 20.0, f, coherence="none") * (2 * math.pi * f[:, None, None]) ** 2
    np.testing.assert_allclose(_spectra(model, f), ref, rtol=0, atol=1e-6 * ref[:, 0, 0].real.max())


def test_general_waviness_rate_filter_matches_the_iso_psd_within_its_stated_error():
    spectrum = road.RoadSpectrum(SPECTRUM.gd0, waviness=2.5)
    model = road_rate_model(spectrum, [[0.0, 0.0]], 15.0)
    n1, n2 = spectrum.band
    f = np.geomspace(n1 * 15.0, n2 * 15.0, 300)
    H = _response(model, f)[:, 0, 0]
    target = (2 * math.pi * f) ** 2 * spectrum.temporal_psd_hz(f, 15.0)
    assert 0 < model.fit_error < 0.01
    assert np.abs(np.abs(H) ** 2 / target - 1).max() <= model.fit_error * (1 + 1e-9)


def test_general_waviness_model_is_well_scaled_for_the_lyapunov_solve():
    """The state covariance by Lyapunov (A P + P Aᵀ + ½ B Bᵀ = 0) equals the quadrature of the model's own
    |C(sI − A)⁻¹B|²; a companion-form realisation of the same Oustaloup filter (entries up to 10¹⁵) missed by 5 %."""
    from scipy import linalg

    model = road_rate_model(road.RoadSpectrum(SPECTRUM.gd0, waviness=2.5), [[0.0, 0.0]], 20.0)
    A, B, C = model.A, model.B, model.C
    assert A.shape == (11, 11) and np.abs(A).max() < 1e4
    P = linalg.solve_continuous_lyapunov(A, -0.5 * B @ B.T)
    f = np.geomspace(1e-6, 1e8, 40001)
    H = np.array([(C @ np.linalg.solve(2j * np.pi * x * np.eye(11) - A, B))[0, 0] for x in f])
    assert (C @ P @ C.T)[0, 0] == pytest.approx(np.trapezoid(np.abs(H) ** 2, f), rel=1e-5)


def test_rate_cutoff_is_a_first_order_low_pass():
    fc = 30.0
    plain, cut = (road_rate_model(SPECTRUM, [[0.0, 0.0]], 20.0, rate_cutoff=c) for c in (None, fc))
    f = np.array([1.0, 30.0, 300.0])
    ratio = np.abs(_response(cut, f)[:, 0, 0] / _response(plain, f)[:, 0, 0]) ** 2
    np.testing.assert_allclose(ratio, 1 / (1 + (f / fc) ** 2), rtol=1e-12)


def test_road_rate_model_refuses_bad_arguments():
    with pytest.raises(InputError, match="pade_order: must be an integer from 1 to 10"):
        road_rate_model(SPECTRUM, FULL8, 20.0, pade_order=11)
    with pytest.raises(InputError, match="front_rear"):
        road_rate_model(SPECTRUM, FULL8, 20.0, front_rear="later")
    three = [[0.0, 1.0], [0.0, 0.0], [0.0, -1.0]]
    with pytest.raises(InputError, match="isotropic model couples two tracks, the contacts have 3"):
        road_rate_model(SPECTRUM, three, 20.0)
    assert road_rate_model(SPECTRUM, three, 20.0, coherence="none").D.shape == (3, 3)


# -- the design's view -----------------------------------------------------------------------------
def _design_view(variant, **options):
    return road_model(SEVEN.road_input_positions(), SEVEN.road_inputs[:4], variant, speed=20.0, **options)


@pytest.mark.parametrize("variant, form", [("preview", "filters"), ("preview+coherence", "filters"),
                                           ("preview+coherence", "correlated")])
def test_observer_rebuilds_the_road_states_from_the_leading_rates(variant, form):
    """ẑ(s) = (sI − A_o)⁻¹ B_o ṙ_lead(s) equals z(s) = (sI − A)⁻¹ B w(s) for every noise w."""
    rm = _design_view(variant, pade_order=4, coherence_form=form)
    A_o, B_o = rm.observer()
    assert np.linalg.eigvals(A_o).real.max() < 0
    lead = list(rm.leaders)
    eye = np.eye(rm.A.shape[0])
    for f in (0.05, 1.0, 7.0, 40.0):
        s = 2j * np.pi * f
        z = np.linalg.solve(s * eye - rm.A, rm.B)
        rate = rm.C[lead] @ z + rm.D[lead]
        zhat = np.linalg.solve(s * eye - A_o, B_o @ rate)
        assert np.allclose(zhat, z, rtol=1e-10, atol=1e-12)


def test_design_view_with_filters_models_the_isotropic_road_within_its_fit_error():
    """The leaders' rate spectra W·H Hᴴ against the w = 2 road's (2πf)² S_r(f), one-sided = 2W per track."""
    rm = _design_view("preview+coherence", coherence_form="filters")
    W = white_noise_intensity(SPECTRUM, 20.0)
    assert rm.states[:6] == tuple(f"road_{part}_{k}" for part in ("common", "difference") for k in (1, 2, 3))
    assert 0 < rm.info["fit_error"] < 3e-3
    lead = list(rm.leaders)
    positions = SEVEN.road_input_positions()[lead]
    f = np.geomspace(0.05, 80.0, 60)
    H = _response(rm, f)[:, lead]
    S = 2 * np.einsum("fij,jk,flk->fil", H, rm.noise, H.conj())
    ref = road.cross_spectral_matrix(UNLIMITED, positions, 20.0, f) * (2 * math.pi * f[:, None, None]) ** 2
    np.testing.assert_array_less(np.abs(S - ref).max(axis=(1, 2)), rm.info["fit_error"] * ref[:, 0, 0].real)


def test_both_views_share_their_blocks():
    """Preview is the white-noise view's independent tracks with delays, its gain b in the noise:
    H_design √(2W) = H_analysis (one-sided unit noise) at every frequency."""
    design = _design_view("preview", pade_order=6)
    analysis = road_rate_model(SPECTRUM, SEVEN.road_input_positions(), 20.0, coherence="none", pade_order=6)
    f = np.geomspace(0.1, 50.0, 25)
    scale = math.sqrt(2 * white_noise_intensity(SPECTRUM, 20.0))
    np.testing.assert_allclose(_response(design, f) * scale, _response(analysis, f), rtol=1e-12, atol=1e-15)
    assert design.delays == {"y03": ("y01", pytest.approx(2.885 / 20.0, rel=1e-3)),
                             "y04": ("y02", pytest.approx(2.885 / 20.0, rel=1e-3))}


def test_design_view_refuses_what_it_cannot_model():
    with pytest.raises(InputError, match="one behind another"):
        road_model([[0.0, 0.8], [0.0, -0.8]], ["l", "r"], "preview", speed=20.0)
    with pytest.raises(InputError, match="needs two tracks"):
        road_model([[1.2, 0.0], [-1.7, 0.0]], ["f", "r"], "preview+coherence", speed=20.0)
    with pytest.raises(InputError, match="coherence_form"):
        _design_view("preview+coherence", coherence_form="isotropic")
    with pytest.raises(InputError, match="names: one per contact"):
        road_model([[1.2, 0.0], [-1.7, 0.0]], ["f"], "preview", speed=20.0)


def test_tracks_group_left_first_and_front_first():
    positions = np.array([[-1.4, -0.75], [1.2, 0.75], [1.2, -0.75], [-1.4, 0.75]])
    assert tracks(positions) == [[1, 3], [2, 0]]


@pytest.mark.parametrize("road_class", ["A", "D", "H"])
def test_a_road_class_is_class_c_rescaled_with_the_same_transfer_function_and_spectra(road_class):
    """Waviness 2: the model of any class is class C's 1 m/s model rescaled, B and D times √(G_d/G_d,C) and
    √v; reference: the model composed from its blocks for that class at that speed (its transfer function)
    and the cross-spectral matrix of fullcar.road (|H|² against S_ṙ)."""
    from fullcar.road.statespace import _built_road_rate_model

    spectrum = road.RoadSpectrum.from_class(road_class)
    scaled = road_rate_model(spectrum, FULL8, 17.0)
    unit, v, gain = scaled.speed_scaling
    assert v == 17.0 and gain == pytest.approx(math.sqrt(spectrum.gd0 / SPECTRUM.gd0), rel=1e-15)
    assert unit is road_rate_model(SPECTRUM, FULL8, 1.0)
    built = _built_road_rate_model(spectrum, tuple(map(tuple, FULL8.tolist())), 17.0, "isotropic", "delay", 8, None)
    f = np.array([0.2, 1.5, 9.0])
    h = _response(built, f)
    np.testing.assert_allclose(_response(scaled, f), h, rtol=1e-11, atol=1e-13 * np.abs(h).max())
    psd = road.cross_spectral_matrix(spectrum, FULL8, 17.0, f)
    rate = (2 * math.pi * f)[:, None, None] ** 2 * psd
    np.testing.assert_allclose(_spectra(scaled, f), rate, rtol=3e-3 * 2, atol=3e-3 * np.abs(rate).max())


def test_shipped_coherence_filters_are_the_least_squares_fit_of_the_iso_tracks():
    """Reference: the fit itself (``_fit_coherence_filters``, scipy.optimize.least_squares), run again here."""
    import numpy as np

    from fullcar.road import statespace

    for (waviness, order), (plus, minus) in statespace._SHIPPED_COHERENCE_FILTERS.items():
        fit_plus, fit_minus, fit_error = statespace._fit_coherence_filters(waviness, order)
        for shipped, fitted in ((plus, fit_plus), (minus, fit_minus)):
            for a, b in zip(shipped, fitted):
                np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
        assert abs(statespace.coherence_filters(waviness, order)[2] - fit_error) <= 1e-9
