"""Tied parameters in a sweep spec: a name that follows a varied one, case by case.

Reference: the single-case API with every tied value set by hand
(``Vehicle("full8").with_parameters(k2=k, k4=k, ...)`` then
:func:`covariance_rms`), to 1e-10 relative.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyarrow")

from fullcar.analysis.covariance import covariance_rms  # noqa: E402
from fullcar.errors import InputError  # noqa: E402
from fullcar.road import RoadSpectrum  # noqa: E402
from fullcar.sweep import load_spec, parse_spec, run  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402

OUTPUTS = ["y8_ddot", "suspension1_travel", "suspension3_travel"]
AXLE = {"model": "full8", "chunk": 3, "speeds": [20.0], "roads": ["C"], "metrics": OUTPUTS,
        "grid": {"k2": [15000.0, 21000.0], "c2": [900.0, 1800.0]}, "tie": {"k4": "k2", "c4": "c2"}}


def _by_hand(values: dict) -> np.ndarray:
    car = Vehicle("full8").with_parameters(**values)
    rms = covariance_rms(car, RoadSpectrum.from_class("C"), 20.0, OUTPUTS)
    return np.array([rms.of(name) for name in OUTPUTS])


def _rows(table) -> np.ndarray:
    return table[[f"{name} rms [{unit}]" for name, unit in zip(OUTPUTS, ("m/s^2", "m", "m"))]].to_numpy()


def test_an_axle_tied_sweep_equals_the_same_cases_set_by_hand(tmp_path):
    """Both front springs and both front dampers moved together: every row equals the car with all four set."""
    table = run(AXLE, output=tmp_path / "tied", progress=None)
    assert len(table) == 4 and (table["error"] == "").all()
    assert (table["k4 [N/m]"] == table["k2 [N/m]"]).all() and (table["c4 [N*s/m]"] == table["c2 [N*s/m]"]).all()
    for (_, row), got in zip(table.iterrows(), _rows(table)):
        k, c = row["k2 [N/m]"], row["c2 [N*s/m]"]
        np.testing.assert_allclose(got, _by_hand({"k2": k, "k4": k, "c2": c, "c4": c}), rtol=1e-10, atol=0)
    # The tie changes the answer: one corner alone is another car (the example's "both sides" was not true).
    untied = run(AXLE | {"tie": {}}, output=tmp_path / "untied", progress=None)
    assert np.abs(_rows(untied)[:, 2] / _rows(table)[:, 2] - 1).max() > 0.02


def test_a_scaled_tie_and_a_tie_to_a_sampled_parameter(tmp_path):
    """Rear springs 1.2 x the front ones, the rear damper following a sampled front damper."""
    spec = AXLE | {"grid": {"k2": [15000.0, 21000.0]},
                   "sample": {"method": "random", "count": 2, "seed": 4, "bounds": {"c2": [800.0, 2000.0]}},
                   "tie": {"k6": {"as": "k2", "scale": 1.2}, "c6": "c2"}}
    parsed = parse_spec(spec)
    assert parsed.parameters() == ["k2", "c2", "k6", "c6"]
    table = run(parsed, output=tmp_path / "r", progress=None)
    for (_, row), got in zip(table.iterrows(), _rows(table)):
        k, c = row["k2 [N/m]"], row["c2 [N*s/m]"]
        assert row["k6 [N/m]"] == pytest.approx(1.2 * k, rel=1e-15) and row["c6 [N*s/m]"] == c
        np.testing.assert_allclose(got, _by_hand({"k2": k, "k6": 1.2 * k, "c2": c, "c6": c}), rtol=1e-10, atol=0)


def test_bad_ties_are_all_reported_at_once():
    bad = AXLE | {"base": {"k8": 19000.0},
                  "tie": {"k4": "k9", "c4": "c4x", "k8": "k2", "k6": "k4", "c6": {"as": "c2", "scale": -1.0},
                          "c8": 5, "nope": "k2"}}
    with pytest.raises(InputError) as info:
        parse_spec(bad)
    text = "\n".join(info.value.problems)
    for needle in ("tie.k4: follows 'k9', which is not a grid or sampled parameter",
                   "tie.c4: follows 'c4x'", "tie.k8: k8 is also in [base]", "tie.k6: follows k4, which is itself tied",
                   "tie.c6.scale: expected a positive finite number", "tie.c8: expected",
                   "tie.nope: unknown parameter of full8"):
        assert needle in text, (needle, text)


def test_a_tie_moves_the_validity_check_with_it():
    """A damper axis from 0 is valid for the damper (>= 0) but not for a spring tied to it (> 0): refused,
    naming the axis end and the tied parameter."""
    spec = AXLE | {"grid": {"c2": [0.0, 900.0]}, "tie": {"k4": "c2"}}
    with pytest.raises(InputError, match=r"grid\.c2: .*k4"):
        parse_spec(spec)
    parse_spec(spec | {"grid": {"c2": [100.0, 900.0]}})


def test_the_passive_example_ties_both_sides_of_the_front_axle():
    spec = load_spec(Path(__file__).parents[2] / "examples" / "sweep-passive.toml")
    assert spec.data["tie"] == {"k4": {"as": "k2", "scale": 1.0}, "c4": {"as": "c2", "scale": 1.0}}
    assert spec.n_cases == 6400 and spec.parameters() == ["k2", "c2", "c9", "k4", "c4"]
