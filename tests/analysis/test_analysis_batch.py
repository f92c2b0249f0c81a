"""Batched RMS over parameter sets (fullcar.analysis.batch).

References: the one-set paths, covariance_rms and fullcar.analysis.road_response,
evaluated set by set on Vehicles built from the same values; chunking must not
change the numbers.
"""

import numpy as np
import pytest

from fullcar import road
from fullcar.analysis.batch import batch_rms, output_rows_batch
from fullcar.analysis.covariance import covariance_rms
from fullcar.errors import InputError
from fullcar.generated import full8
from fullcar.parameters import default_parameters
from fullcar.analysis import road_response
from fullcar.vehicle import Vehicle

SPECTRUM = road.RoadSpectrum.from_class("C")
BASE = dict(default_parameters("full8"))


def _sets(n, seed=0):
    rng = np.random.default_rng(seed)
    params = dict(BASE)
    params["k2"] = BASE["k2"] * rng.uniform(0.6, 1.4, n)
    params["c9"] = BASE["c9"] * rng.uniform(0.6, 1.4, n)
    params["L1"] = BASE["L1"] * rng.choice([0.9, 1.0, 1.1], n)  # moves the front contacts: several road geometries
    return params


def _vehicle(params, k):
    return Vehicle("full8", {name: float(v[k]) if np.ndim(v) else v for name, v in params.items()})


def test_batched_covariance_rms_equals_the_one_set_covariance_for_every_set():
    params = _sets(40)
    outputs = ["y8_ddot", "suspension1_travel", "tyre4_deflection"]
    res = batch_rms("full8", params, outputs, spectrum=SPECTRUM, speed=20.0, chunk=16)
    for k in (0, 7, 23, 39):
        one = covariance_rms(_vehicle(params, k), SPECTRUM, 20.0, outputs)
        np.testing.assert_allclose(res.values[k], one.values, rtol=1e-10)


def test_batched_spectral_rms_equals_road_response_for_every_set():
    params = _sets(12, seed=1)
    f = np.linspace(0.2, 40.0, 300)
    outputs = ["y8_ddot", "suspension3_travel"]
    res = batch_rms("full8", params, outputs, spectrum=SPECTRUM, speed=20.0, method="spectral", f=f, memory=2e5)
    for k in (0, 5, 11):
        one = road_response(_vehicle(params, k), SPECTRUM, 20.0, f, outputs).rms()
        np.testing.assert_allclose(res.values[k], [one[o] for o in outputs], rtol=1e-9)


def test_chunk_size_does_not_change_the_result():
    params = _sets(30, seed=2)
    a = batch_rms("full8", params, "y8_ddot", spectrum=SPECTRUM, speed=20.0, chunk=1024)
    b = batch_rms("full8", params, "y8_ddot", spectrum=SPECTRUM, speed=20.0, chunk=7)
    np.testing.assert_allclose(a.of("y8_ddot"), b.of("y8_ddot"), rtol=1e-12)


def test_output_rows_of_a_chunk_equal_each_vehicles_output_rows():
    params = _sets(5, seed=3)
    outputs = ["y8_ddot", "suspension2_travel", "tyre1_load", "y5_dot"]
    A, B, G = full8.state_space_batch(params)
    C, D = output_rows_batch(full8, params, outputs, A, B, G)
    for k in range(5):
        _, Ck, _, Dk = _vehicle(params, k).output_rows(outputs)
        np.testing.assert_allclose(C[k], Ck, rtol=1e-12, atol=1e-12 * np.abs(Ck).max())
        np.testing.assert_allclose(D[k], Dk, rtol=1e-12, atol=1e-12 * np.abs(Dk).max())


def test_result_object_and_bad_input():
    params = _sets(4)
    res = batch_rms("full8", params, "y8_ddot", spectrum=SPECTRUM, speed=20.0)
    frame = res.to_pandas()
    assert list(frame.columns) == ["y8_ddot [m/s^2]"] and len(frame) == 4
    bad = dict(params, c2=np.ones(3))
    with pytest.raises(InputError, match="common length"):
        batch_rms("full8", bad, "y8_ddot", spectrum=SPECTRUM, speed=20.0)
    with pytest.raises(InputError, match="frequency grid"):
        batch_rms("full8", params, "y8_ddot", spectrum=SPECTRUM, speed=20.0, method="spectral")
    with pytest.raises(InputError, match="nonsense"):
        batch_rms("full8", params, ["y8_ddot", "nonsense"], spectrum=SPECTRUM, speed=20.0)


def test_bad_arguments_are_reported_together_in_one_error():
    """Five wrong arguments, one InputError naming each; road columns that do not match the road's inputs are
    refused with every shape."""
    from fullcar.analysis.lyapunov import RoadModes, road_covariance

    with pytest.raises(InputError) as info:
        batch_rms("full8", dict(_sets(4), c2=np.ones(3)), "y8_ddot", spectrum="C", speed=-1.0, chunk=0,
                  method="exact")
    text = str(info.value)
    for needle in ("5 problems", "method:", "speed:", "chunk:", "spectrum:", "common length"):
        assert needle in text, needle
    A = -np.eye(2)[None]
    with pytest.raises(InputError, match=r"road's k = 1 inputs.*G \(1, 2, 2\)"):
        road_covariance(A, np.zeros((1, 2, 2)), np.zeros((1, 2, 1)), np.eye(2)[None], np.zeros((1, 2, 2)),
                        RoadModes(np.array([[-1.0]]), np.array([[1.0]])))
