"""ISO 2631-1 time-domain metrics (fullcar.comfort: weight_signal, running_rms, vibration_metrics).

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

from fullcar.comfort import (SEAT_SURFACE, point_vibration_total_value, running_rms, vibration_metrics,
                             weight_signal, weighting_response)
from fullcar.errors import InputError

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
