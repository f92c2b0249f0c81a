"""State-space road models against their closed forms.

References: for ż = −a z + b w with w of one-sided PSD 1/Hz (intensity ½),
|H(i2πf)|² = b²/((2πf)² + a²) and the stationary variance b²/(4a) (Lyapunov);
with a = 2π n00 v, b = 2π n0 √(G_d(n0) v) these are G_d n0² v/(f² + (n00 v)²)
and π G_d n0²/(2 n00). The Padé approximant of e^{−sτ} is all-pass, and its
[N/N] phase error grows like (ωτ)^(2N+1) for small ωτ.
"""

import math

import control
import numpy as np
import pytest
from scipy import linalg

from fullcar import road
from fullcar.errors import InputError

SPECTRUM = road.RoadSpectrum.from_class("C")


def response(sys, f):
    """H(i2πf) of a SISO system at each f (Hz)."""
    return np.asarray(sys(2j * np.pi * np.asarray(f))).reshape(-1)


@pytest.mark.parametrize("speed", [5.0, 20.0, 40.0])
def test_shaping_filter_psd_and_variance_equal_their_closed_forms(speed):
    sys = road.shaping_filter(SPECTRUM, speed)
    f = np.logspace(-2, 2, 50)
    h = response(sys, f)
    np.testing.assert_allclose(np.abs(h) ** 2 * 1.0, road.shaping_filter_psd_hz(SPECTRUM, speed, f), rtol=1e-12)
    P = linalg.solve_continuous_lyapunov(sys.A, -road.NOISE_INTENSITY * sys.B @ sys.B.T)
    assert P[0, 0] == pytest.approx(road.shaping_filter_variance(SPECTRUM), rel=1e-12)
    assert P[0, 0] == pytest.approx(math.pi * SPECTRUM.gd0 * 0.01 / (2 * SPECTRUM.band[0]), rel=1e-12)
    # Above the corner the filter is ISO 8608's w = 2 line.
    hi = f > 50 * SPECTRUM.band[0] * speed
    np.testing.assert_allclose(road.shaping_filter_psd_hz(SPECTRUM, speed, f[hi]),
                               SPECTRUM.temporal_psd_hz(f[hi], speed, band_limited=False), rtol=2.1e-3)


def test_shaping_filter_variance_from_simulated_white_noise():
    """A sampled realisation: discretised exactly, driven by noise of intensity ½."""
    v = 20.0
    sys = road.shaping_filter(SPECTRUM, v)
    a, b = float(sys.A[0, 0]), float(sys.B[0, 0])
    dt, n = 0.01, 400_000
    phi = math.exp(a * dt)
    q = b * b * road.NOISE_INTENSITY * (math.exp(2 * a * dt) - 1) / (2 * a)  # exact discrete noise variance
    rng = np.random.default_rng(0)
    z = np.empty(n)
    z[0] = 0.0
    noise = rng.normal(scale=math.sqrt(q), size=n)
    for k in range(1, n):
        z[k] = phi * z[k - 1] + noise[k]
    var = z[20_000:].var()
    tau = -1 / a  # correlation time; effective samples ≈ n dt / (2 tau)
    assert var == pytest.approx(road.shaping_filter_variance(SPECTRUM), rel=5 * math.sqrt(2 / (n * dt / (2 * tau))))


def test_integrated_white_noise_has_the_exact_w2_spectrum():
    sys = road.integrated_white_noise(SPECTRUM, 15.0)
    f = np.array([0.1, 1.0, 10.0])
    h = response(sys, f)
    np.testing.assert_allclose(np.abs(h) ** 2, SPECTRUM.temporal_psd_hz(f, 15.0, band_limited=False), rtol=1e-12)


def test_pade_delay_is_all_pass_with_named_signals():
    block = road.pade_delay(0.1, 4, input="y01", output="y03")
    assert block.input_labels == ["y01"] and block.output_labels == ["y03"]
    f = np.logspace(-1, 2, 30)
    mag = np.abs(response(block, f))
    np.testing.assert_allclose(mag, 1.0, rtol=1e-9)


def test_pade_phase_error_is_reported_and_bounded():
    """Wheelbase 2.885 m at 20 m/s: τ = 0.144 s. Over 0-3 Hz (body modes),
    order 4 is within 1e-3 rad; the error grows like (ωτ)^(2N+1)."""
    tau = 2.885 / 20.0
    f = np.linspace(0.01, 3.0, 300)
    err4 = road.pade_phase_error(tau, 4, f)
    assert err4.max() < 1e-3
    err2 = road.pade_phase_error(tau, 2, f)
    assert err2.max() > err4.max()
    small = f < 0.3
    slope = np.polyfit(np.log(2 * np.pi * f[small] * tau), np.log(err2[small]), 1)[0]
    assert slope == pytest.approx(5.0, abs=0.1)  # 2N + 1 for N = 2


def test_filters_refuse_bad_arguments():
    with pytest.raises(InputError, match="speed: must be > 0"):
        road.shaping_filter(SPECTRUM, 0.0)
    with pytest.raises(InputError, match="w = 2 only"):
        road.shaping_filter(road.RoadSpectrum(1e-4, waviness=2.5), 10.0)
    with pytest.raises(InputError, match="order: must be an integer from 1 to 10"):
        road.pade_delay(0.1, 12)
    with pytest.raises(InputError, match="delay: must be > 0"):
        road.pade_delay(-0.1, 2)
    assert isinstance(road.shaping_filter(SPECTRUM, 10.0), control.StateSpace)


def test_pade_bandwidth_grows_with_order_and_is_where_the_error_crosses_the_tolerance():
    tau = 2.885 / 20.0
    widths = [road.pade_bandwidth(tau, n) for n in (2, 4, 6, 8, 10)]
    assert all(b > a for a, b in zip(widths, widths[1:]))
    for n, width in zip((2, 4, 6, 8, 10), widths):
        assert road.pade_phase_error(tau, n, [width])[0] < 0.01
        assert road.pade_phase_error(tau, n, [width * 1.01])[0] >= 0.01
    # Even order 10 covers 15 Hz, far short of the 57 Hz the ISO band reaches at 20 m/s:
    # the exact delay (cross-spectra, synthesis) is what fullcar uses there.
    assert widths[-1] < road.RoadSpectrum.from_class("C").band[1] * 20.0
