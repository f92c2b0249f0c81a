"""Sweep metrics beyond RMS: ISO 2631-1 weighted RMS, expected peaks and closed-loop margins.

References: fullcar.comfort's weighting responses and weighted_rms applied to
the output PSD of fullcar.analysis.spectral.road_response (an independent, spectral
route) on a band wide enough to hold every moment; Davenport's closed form on
Rice's crossing rate from the same PSD's spectral moments; and the
single-case margins of fullcar.design.evaluate.margins.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from distributed import Client, LocalCluster  # noqa: E402

from fullcar.analysis.covariance import covariance_rms  # noqa: E402
from fullcar.comfort import WEIGHTINGS, weighted_rms, weighting_response  # noqa: E402
from fullcar.design import design  # noqa: E402
from fullcar.design.evaluate import margins  # noqa: E402
from fullcar.errors import InputError  # noqa: E402
from fullcar.parameters import derive_set  # noqa: E402
from fullcar.analysis.spectral import road_response  # noqa: E402
from fullcar.road import RoadSpectrum  # noqa: E402
from fullcar.sweep import parse_spec, run  # noqa: E402
from fullcar.sweep.evaluate import evaluate_chunk, single_case  # noqa: E402
from fullcar.sweep.metrics import case_metrics, davenport_peak, weighting_system  # noqa: E402
from fullcar.sweep.run import chunk_tasks  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402

WIDE_F = np.logspace(-3, 4.5, 60001)  # Hz: the quarter car's moments converge well inside


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


def _wide_psd(car, names, speed=20.0):
    """One-sided output PSDs on class C over 10⁻⁴…10³ cycles/m (the covariance's road has no band limit)."""
    wide = RoadSpectrum(RoadSpectrum.from_class("C").gd0, band=(1e-4, 1e3))
    return road_response(car, wide, speed, WIDE_F, names)


def test_weighting_realisations_equal_the_comfort_responses():
    """Every ISO 8041 weighting's state space equals fullcar.comfort.weighting_response from 0.01 Hz to 1 kHz."""
    f = np.logspace(-2, 3, 300)
    s = 2j * np.pi * f
    for name in WEIGHTINGS:
        A, B, C, D = weighting_system(name)
        W = np.array([(C @ np.linalg.solve(x * np.eye(len(A)) - A, B) + D)[0, 0] for x in s])
        reference = weighting_response(name, f)
        assert np.abs(W - reference).max() <= 1e-12 * np.abs(reference).max(), name


def test_weighted_rms_equals_comfort_on_the_spectrum():
    """a_w of the sprung and unsprung accelerations (quarter car, tyre damped) against comfort.weighted_rms.

    The reference integrates |W|² times road_response's PSD on a 60001-point
    grid; the one-track road is exact in both routes, so they agree to 1e-6.
    The unsprung acceleration's RMS is unbounded (white road rate through the
    tyre damper) while its a_w is finite: the weighting's low-pass.
    """
    car = Vehicle("quarter2")
    spec = parse_spec({"model": "quarter2", "metrics": [{"weighted": "z_s_ddot"},
                                                          {"weighted": "z_u_ddot", "weighting": "Wd"}]})
    values = case_metrics(spec.data, car, "C", 20.0)
    psd = _wide_psd(car, ["z_s_ddot", "z_u_ddot"])
    assert values[0] == pytest.approx(weighted_rms(WIDE_F, psd.of("z_s_ddot"), "Wk"), rel=1e-6)
    assert values[1] == pytest.approx(weighted_rms(WIDE_F, psd.of("z_u_ddot"), "Wd"), rel=1e-6)


def test_davenport_peak_equals_its_closed_form_on_the_spectral_moments():
    """Expected largest |suspension travel| in 60 s: Rice's ν₀ = √(λ₂/λ₀)/2π from the PSD, then Davenport.

    Also the k-sigma peak (3 σ against the spectral σ) and Davenport's factor
    at one crossing count written out: N = 1000 gives √(2 ln N) + γ/√(2 ln N).
    """
    car = Vehicle("quarter2")
    spec = parse_spec({"model": "quarter2", "metrics": [{"peak": "suspension_travel", "duration": 60.0},
                                                          {"peak": "suspension_travel", "sigma": 3.0}]})
    values = case_metrics(spec.data, car, "C", 20.0)
    S = _wide_psd(car, ["suspension_travel"]).of("suspension_travel")
    lam0 = np.trapezoid(S, WIDE_F)
    lam2 = np.trapezoid((2 * np.pi * WIDE_F) ** 2 * S, WIDE_F)
    root = math.sqrt(2 * math.log(2 * math.sqrt(lam2 / lam0) / (2 * math.pi) * 60.0))
    assert values[0] == pytest.approx(math.sqrt(lam0) * (root + 0.5772156649015329 / root), rel=1e-6)
    assert values[1] == pytest.approx(3 * math.sqrt(lam0), rel=1e-6)
    n = 1000.0
    factor = math.sqrt(2 * math.log(n)) + 0.5772156649015329 / math.sqrt(2 * math.log(n))
    assert float(davenport_peak(2.0, 2 * math.pi * 2.0 * n / (2 * 10.0), 10.0)) == pytest.approx(2.0 * factor, rel=1e-14)
    assert math.isnan(float(davenport_peak(1.0, 0.1, 1.0)))  # N = 0.03 crossings: no asymptotic peak


def test_peak_of_an_output_with_a_white_rate_needs_rate_cutoff():
    """Sprung acceleration behind a damped tyre: its rate is white on a w = 2 road; with rate_cutoff it is finite."""
    car = Vehicle("quarter2")
    metrics = [{"peak": "z_s_ddot", "duration": 10.0}]
    with pytest.raises(InputError, match="rate_cutoff"):
        case_metrics(parse_spec({"model": "quarter2", "metrics": metrics}).data, car, "C", 20.0)
    value = case_metrics(parse_spec({"model": "quarter2", "metrics": metrics, "rate_cutoff": 50.0}).data,
                         car, "C", 20.0)
    assert np.isfinite(value).all() and value[0] > 0


def test_a_loops_metrics_take_the_loops_covariance_solve():
    """A preview loop's k-sigma peaks are k times covariance_rms of the same loop (both take the block solve
    its feedback chooses; the eigenbasis solve it used to take here was 1.1e-8 off)."""
    plant = Vehicle("full8")
    loop = design(Vehicle("full7", derive_set(plant.params, "full7", "lump")), "comfort", variant="preview").close(plant)
    outputs = ["suspension1_travel", "y8_ddot"]
    spec = parse_spec({"model": "full8", "metrics": [{"peak": name, "sigma": 3.0} for name in outputs]})
    rms = covariance_rms(loop, RoadSpectrum.from_class("C"), 20.0, outputs).values
    np.testing.assert_allclose(case_metrics(spec.data, loop, "C", 20.0), 3 * rms, rtol=1e-14)


def test_batched_passive_metrics_equal_the_single_case_path():
    """Weighted, peak and margin columns of a batched passive chunk against single_case.

    RMS, peaks and margins to 1e-10 relative. The weighted columns to 1e-9:
    the batched and scalar builders differ by rounding (1e-16 relative in A),
    which the eigenbasis solve of the series weighting system amplifies to up
    to 4.7e-10 (measured over 12 full8 cases), although the problem itself is
    well conditioned (a refined dense Bartels–Stewart solve moves by 2e-14
    under the same perturbation): a known limit, stated in docs/sweeps.md.
    """
    spec = parse_spec({"model": "full8", "chunk": 6, "metrics": [
        "y8_ddot", {"weighted": "y8_ddot"}, {"weighted": "y6_ddot"}, {"peak": "y8_ddot", "duration": 60.0},
        {"peak": "suspension1_travel", "sigma": 3.0}, {"margin": "sigma_min"}, {"margin": "gain_high"}],
        "grid": {"c9": [800.0, 1600.0], "k2": [15000.0, 18000.0, 21000.0]}})
    index, cases, points, group = next(chunk_tasks(spec))
    frame = pd.DataFrame(evaluate_chunk(spec.data, spec.parameters(), cases, points, spec.groups(), group))
    assert (frame["error"] == "").all()
    columns = ["y8_ddot rms [m/s^2]", "y8_ddot a_w Wk [m/s^2]", "y6_ddot a_w We [rad/s^2]",
               "y8_ddot peak 60 s [m/s^2]", "suspension1_travel peak 3 sigma [m]", "sigma_min(I+L) [-]",
               "gain margin high [-]"]
    assert [c for c in frame.columns if c in columns] == columns
    for k in range(len(cases)):
        reference = single_case(spec.data, dict(zip(spec.parameters(), points[k].tolist())), *spec.groups()[group[k]])
        got = frame[columns].iloc[k].to_numpy(float)
        tolerance = np.where([" a_w " in c for c in columns], 1e-9, 1e-10)
        with np.errstate(invalid="ignore"):  # inf == inf for the passive gain margin
            close = (got == reference) | (np.abs(got - reference) <= tolerance * np.abs(reference))
        assert close.all(), (got, reference)
    assert frame["sigma_min(I+L) [-]"].eq(1.0).all() and np.isinf(frame["gain margin high [-]"]).all()


def test_scheme_margins_equal_the_single_case_margins(client, tmp_path):
    """Margin columns of a scheme sweep against design(...).close(plant) and evaluate.margins, exactly."""
    spec = {"model": "full8", "chunk": 2, "schemes": ["passive", "comfort/independent"], "grid": {"k9": [60000.0]},
            "metrics": [{"margin": m} for m in ("sigma_min", "gain_low", "gain_high", "phase")]}
    table = run(spec, client, output=tmp_path / "m", progress=None)
    assert (table["error"] == "").all()
    passive, active = table.iloc[0], table.iloc[1]
    assert [passive[c] for c in ("sigma_min(I+L) [-]", "gain margin low [-]", "phase margin [deg]")] == [1.0, 0.0, 180.0]
    plant = Vehicle("full8").with_parameters(k9=60000.0)
    loop = design(Vehicle("full7", derive_set(plant.params, "full7", "lump")), "comfort", variant="independent",
                  speed=20.0).close(plant)
    found = margins(loop)
    assert active["sigma_min(I+L) [-]"] == found["sigma_min"]
    assert [active["gain margin low [-]"], active["gain margin high [-]"]] == found["gain_margin"]
    assert active["phase margin [deg]"] == found["phase_margin_deg"]
    # The report maximises the phase margin and minimises the lower gain margin: the passive car (180°, 0)
    # dominates the loop (60°, 0.5), which a minimised phase would put on the front.
    from fullcar.sweep.report import sweep_report

    run(dict(spec, metrics=[{"margin": "gain_low"}, {"margin": "phase"}]), client, output=tmp_path / "two",
        progress=None)
    sweep_report(tmp_path / "two", tmp_path / "report")
    front = pd.read_csv(tmp_path / "report" / "pareto.csv")
    assert front["scheme"].tolist() == ["passive"]


def test_bad_metric_tables_are_all_reported():
    """Unknown kinds and keys, a weighting on a non-acceleration, a peak without (or with both) durations."""
    bad = ["y8_ddot", {"weighted": "suspension1_travel"}, {"weighted": "y8_ddot", "weighting": "Wz"},
           {"peak": "y8_ddot"}, {"peak": "y8_ddot", "duration": 1.0, "sigma": 3.0}, {"peak": "y8_ddot", "sigma": -1.0},
           {"margin": "delay"}, {"rms": "nope"}, {"mean": "y8_ddot"}, {"weighted": "y6_ddot", "colour": 1},
           {"weighted": "y6_ddot", "weighting": "Wk"}, "y8_ddot", 3, {"margin": ["phase"]},
           {"weighted": "y8_ddot", "weighting": ["Wk"]}]
    with pytest.raises(InputError) as info:
        parse_spec({"model": "full8", "metrics": bad})
    text = "\n".join(info.value.problems)
    for needle in ("metrics[1]: 'suspension1_travel' is in 'm'", "metrics[2].weighting", "metrics[3]:",
                   "metrics[4]:", "metrics[5].sigma", "metrics[6].margin", "metrics[7]: 'nope'", "metrics[8]:",
                   "metrics[9].colour", "metrics[10]: weighting Wk", "listed twice: y8_ddot rms", "metrics[12]:",
                   "metrics[13].margin", "metrics[14].weighting"):
        assert needle in text, needle


def test_huge_grid_and_sample_counts_are_refused_before_anything_is_allocated():
    """num = 1e20 or 1e10, or sample.count = 1e20: one InputError naming the
    field and the allowed range, raised before np.linspace or the sampler
    would allocate (they used to crash with MemoryError or ValueError)."""
    from fullcar.sweep.spec import MAX_AXIS, MAX_SAMPLES

    for num in (10**20, 10**10):
        with pytest.raises(InputError, match=rf"grid.c_s.num: expected an integer from 1 to {MAX_AXIS}"):
            parse_spec({"model": "quarter2", "metrics": ["suspension_travel"],
                        "grid": {"c_s": {"start": 1000.0, "stop": 2000.0, "num": num}}})
    with pytest.raises(InputError, match=rf"sample.count: expected an integer from 1 to {MAX_SAMPLES}"):
        parse_spec({"model": "quarter2", "metrics": ["suspension_travel"],
                    "sample": {"method": "uniform", "count": 10**20, "bounds": {"c_s": [1000.0, 2000.0]}}})


def test_davenport_peak_with_too_few_crossings_fails_the_case_with_its_reason():
    """A duration too short for Davenport's asymptotic form (fewer than e
    expected crossings) is not a silent NaN: each case's row carries an
    InputError saying why, and the rest of the sweep is unaffected."""
    from fullcar.sweep.evaluate import evaluate_chunk
    from fullcar.sweep.run import chunk_tasks

    spec = parse_spec({"model": "quarter2", "metrics": [{"peak": "suspension_travel", "duration": 0.1}],
                       "grid": {"c_s": [1000.0, 2000.0]}})
    _, cases, points, group = next(chunk_tasks(spec))
    rows = pd.DataFrame(evaluate_chunk(spec.data, spec.parameters(), cases, points, spec.groups(), group))
    assert rows["error"].str.contains("too few for Davenport's peak factor").all()
    longer = parse_spec({"model": "quarter2", "metrics": [{"peak": "suspension_travel", "duration": 60.0}],
                         "grid": {"c_s": [1000.0, 2000.0]}})
    rows = pd.DataFrame(evaluate_chunk(longer.data, longer.parameters(), cases, points, longer.groups(), group))
    assert (rows["error"] == "").all() and np.isfinite(rows["suspension_travel peak 60 s [m]"]).all()


def test_rate_cutoff_below_the_road_band_is_refused():
    """rate_cutoff = 1e-6 Hz gave wrong RMS values (the cutoff removes the road
    itself); the spec now accepts 0.1 Hz to 1e4 Hz and names the range."""

    for bad in (1e-6, 0.0, 1e5):
        with pytest.raises(InputError, match="rate_cutoff: expected a number of Hz from 0.1 to 10000"):
            parse_spec({"model": "quarter2", "metrics": ["suspension_travel"], "rate_cutoff": bad})
    assert parse_spec({"model": "quarter2", "metrics": ["suspension_travel"], "rate_cutoff": 50.0}).data["rate_cutoff"] == 50.0


def test_an_exceed_metric_is_the_gaussian_share_of_time_past_its_level():
    """P(travel < −b) = Φ(−b/σ) (scipy.stats.norm) with σ the exact stationary RMS (covariance_rms)."""
    from scipy.stats import norm

    from fullcar.analysis.covariance import covariance_rms
    from fullcar.models import resolve
    from fullcar.road import RoadSpectrum, road_rate_model
    from fullcar.sweep.metrics import Metric, parse_metrics, stationary_metrics
    from fullcar.vehicle import Vehicle

    problems = []
    _, extra = parse_metrics([{"exceed": "suspension_travel", "level": -0.03}, {"exceed": "tyre_load", "level": 0}],
                             resolve("quarter2"), problems)
    assert extra == [{"kind": "exceed", "output": "suspension_travel", "level": -0.03}]
    assert len(problems) == 1 and "level: expected a finite, non-zero number" in problems[0]
    metric = Metric.from_data(extra[0])
    assert metric.column("m") == "P(suspension_travel < -0.03) [-]"
    car, road = Vehicle("quarter2"), RoadSpectrum.from_class("E")
    rm = car.road_matrices(["suspension_travel"])
    model = road_rate_model(road, car.road_input_positions(), 20.0)
    p = stationary_metrics(rm.A[None], rm.G[None], rm.C[None], rm.D[None], model, ["suspension_travel"], [metric])
    sigma = covariance_rms(car, road, 20.0, ["suspension_travel"]).of("suspension_travel")
    assert p[0, 0] == pytest.approx(norm.cdf(-0.03 / sigma), rel=1e-9) and p[0, 0] > 1e-3
