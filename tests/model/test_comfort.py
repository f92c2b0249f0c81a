"""ISO 2631-1 comfort: the frequency weightings and the time-domain metrics (fullcar.comfort).

ISO 2631-1 frequency weightings.

References: ISO 8041's values of the weightings at the reference frequency
100 rad/s (15.915 Hz) — Wb 0.8126, Wc 0.5145, Wd 0.1261, We 0.06287, Wj 1.019;
ISO 2631-1 Table 3, Wk at the one-third-octave centres (×1000: 1 Hz 482,
2 Hz 531, 4 Hz 967, 8 Hz 1036, 16 Hz 768, 31.5 Hz 405, 63 Hz 186); the
definition of the weighted RMS as an integral of |W|² S.

ISO 2631-1 time-domain metrics (fullcar.comfort: weight_signal, running_rms, vibration_metrics).

References: closed forms — a steady sinusoid A sin 2πft through W has weighted
RMS |W(f)|·A/√2, running RMS and MTVV equal to it, crest factor √2, and VDV
|W(f)|·A·(3T/8)^¼ (∫sin⁴ = 3T/8 over whole periods); a rectangular burst of
height a and length d has VDV a·d^¼; ISO 2631-1 Table 4 for Wf (0.1 Hz 0.695,
0.16 Hz 1.006, 0.2 Hz 0.992, 0.4 Hz 0.384, 1 Hz 0.0235); ISO 2631-1 eq. 11 and
§8.2 for the point vibration total value.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fullcar.comfort import comfort_reactions, weighted_rms, weighting_response
from fullcar.comfort import (SEAT_SURFACE, point_vibration_total_value, running_rms, vibration_metrics,
                             weight_signal, weighting_response)
from fullcar.errors import InputError


@pytest.mark.parametrize("name, value", [("Wb", 0.8126), ("Wc", 0.5145), ("Wd", 0.1261), ("We", 0.06287), ("Wj", 1.019)])
def test_weightings_at_the_reference_frequency(name, value):
    assert abs(weighting_response(name, [100 / (2 * np.pi)])[0]) == pytest.approx(value, abs=6e-4 * value + 5e-5)


def test_wk_follows_the_iso_2631_table():
    f = [1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0]
    table = np.array([482, 531, 967, 1036, 768, 405, 186]) / 1000
    np.testing.assert_allclose(np.abs(weighting_response("Wk", f)), table, atol=2e-3)


def test_weighted_rms_of_a_flat_band_is_the_integral_of_the_squared_weighting():
    f = np.linspace(4.0, 8.0, 2001)
    psd = np.full_like(f, 0.01)  # (m/s²)²/Hz
    expected = np.sqrt(np.trapezoid(np.abs(weighting_response("Wk", f)) ** 2 * 0.01, f))
    assert weighted_rms(f, psd, "Wk") == pytest.approx(expected)
    assert 0.19 < weighted_rms(f, psd, "Wk") < 0.21  # |Wk| ≈ 0.97–1.04 over 4–8 Hz, √(0.04) = 0.2


def test_comfort_reactions_and_errors():
    assert comfort_reactions(0.2) == ["not uncomfortable"]
    assert comfort_reactions(0.55) == ["a little uncomfortable", "fairly uncomfortable"]
    assert comfort_reactions(3.0) == ["extremely uncomfortable"]
    with pytest.raises(InputError, match="weighting: must be one of"):
        weighting_response("Wz", [1.0])
    with pytest.raises(InputError, match="a_w: must be >= 0"):
        comfort_reactions(-1.0)


FS = 512.0


@settings(max_examples=25, deadline=None, derandomize=True)
@given(name=st.sampled_from(["Wk", "Wd", "We", "Wc", "Wj", "Wb"]), cycles=st.integers(8, 600),
       amplitude=st.floats(0.01, 10.0))
def test_sinusoid_weighted_rms_vdv_and_crest_factor_equal_their_closed_forms(name, cycles, amplitude):
    duration = 16.0
    f = cycles / duration  # whole periods in the record: 0.5–37.5 Hz
    t = np.arange(int(duration * FS)) / FS
    x = amplitude * np.sin(2 * math.pi * f * t)
    m = vibration_metrics(x, FS, name, padding="periodic")
    gain = abs(weighting_response(name, [f])[0])
    assert m.rms == pytest.approx(gain * amplitude / math.sqrt(2), rel=1e-9)
    assert m.vdv == pytest.approx(gain * amplitude * (3 * duration / 8) ** 0.25, rel=1e-9)
    assert m.crest_factor == pytest.approx(math.sqrt(2), rel=2e-3)  # the sampled peak lies within a sample
    if f >= 1.0:  # τ = 1 s then holds whole periods, up to one sample
        assert m.mtvv == pytest.approx(m.rms, rel=0.2 / (f * 1.0))


def test_wf_follows_the_iso_2631_table():
    np.testing.assert_allclose(np.abs(weighting_response("Wf", [0.1, 0.16, 0.2, 0.4, 1.0])),
                               [0.695, 1.006, 0.992, 0.384, 0.0235], rtol=5e-3)


def test_vdv_and_running_rms_of_a_rectangular_burst():
    d, a, tau = 2.0, 3.0, 1.0
    x = np.zeros(int(10 * FS))
    x[int(3 * FS):int((3 + d) * FS)] = a
    m = vibration_metrics(x, FS, weighting=None, tau=tau)
    assert m.vdv == pytest.approx(a * d**0.25, rel=1e-12)
    assert m.mtvv == pytest.approx(a, rel=1e-12)  # a full window inside the burst
    assert m.rms == pytest.approx(a * math.sqrt(d / 10.0), rel=1e-12)
    r = running_rms(x, FS, tau)
    assert r[int(3.5 * FS)] == pytest.approx(a * math.sqrt(0.5), rel=2e-3)  # half the window in the burst


def test_weighting_from_rest_approaches_the_steady_state_after_the_transient():
    f, duration = 5.0, 30.0
    t = np.arange(int(duration * FS)) / FS
    x = np.sin(2 * math.pi * f * t)
    steady = weight_signal(x, FS, "Wk", padding="periodic")
    from_rest = weight_signal(x, FS, "Wk")
    late = t > 10.0
    assert np.abs(from_rest[late] - steady[late]).max() < 1e-3 * np.abs(steady).max()
    assert abs(from_rest[0]) < 1e-2 * np.abs(steady).max()  # it starts from rest


def test_point_vibration_total_value_uses_the_seat_surface_factors():
    values = {"x": 0.3, "y": 0.2, "z": 0.5, "ry": 0.4}
    expected = math.sqrt(0.3**2 + 0.2**2 + 0.5**2 + (0.4 * 0.4) ** 2)
    assert point_vibration_total_value(values) == pytest.approx(expected)
    assert SEAT_SURFACE["z"] == ("Wk", 1.0)
    with pytest.raises(InputError, match="no multiplying factor"):
        point_vibration_total_value({"q": 1.0})
    with pytest.raises(InputError, match="padding"):
        weight_signal(np.zeros(8), FS, "Wk", padding="circular")
