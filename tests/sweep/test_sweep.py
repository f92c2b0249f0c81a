"""Sweep spec validation, the chunk store, and sweep results against the single-case API.

The runs here use an in-process Dask cluster (processes=False): what is tested
is the sweep's bookkeeping and numbers, not process isolation (that is
tests/sweep/test_sweep_cluster.py).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import linalg

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from distributed import Client, LocalCluster  # noqa: E402

from fullcar.cli import main  # noqa: E402
from fullcar.analysis.covariance import augmented_system, covariance_rms  # noqa: E402
from fullcar.road import road_rate_model  # noqa: E402
from fullcar.design import design  # noqa: E402
from fullcar.errors import FileError, FullcarError, InputError  # noqa: E402
from fullcar.parameters import derive_set  # noqa: E402
from fullcar.road import RoadSpectrum  # noqa: E402
from fullcar.road import NOISE_INTENSITY  # noqa: E402
from fullcar.sweep import parse_spec, read_results, run  # noqa: E402
from fullcar.sweep.store import chunk_path  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402

METRICS = ["y8_ddot", "y5_ddot", "suspension1_travel", "tyre3_deflection"]
PASSIVE = {"model": "full8", "chunk": 16, "speeds": [15.0, 25.0], "roads": ["B", "C"], "schemes": ["passive"],
           "metrics": METRICS, "grid": {"k2": {"start": 14000.0, "stop": 22000.0, "num": 3}},
           "sample": {"method": "lhs", "count": 10, "seed": 3, "bounds": {"c2": [700.0, 2000.0], "c9": [800.0, 2500.0]}}}


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, Client(cluster) as c:
        yield c


def _column(frame, name):
    return frame[[c for c in frame.columns if c.startswith(name + " rms [")][0]]


def test_bad_spec_lists_every_problem():
    """Unknown keys and names, empty axes, reversed bounds and an invalid parameter region, all in one error."""
    bad = {"model": "full8", "speeds": [], "roads": ["Z"], "schemes": ["passive", "nonesuch", "comfort/sideways"],
           "metrics": ["y8_ddot", "no_such_output"], "colour": "red",
           "grid": {"k2": [], "m5": {"start": -10.0, "stop": 100.0, "num": 3}, "zz": [1.0]},
           "sample": {"method": "sobol", "count": 0, "bounds": {"c9": [3000.0, 1000.0]}}}
    with pytest.raises(InputError) as info:
        parse_spec(bad)
    text = "\n".join(info.value.problems)
    for needle in ("colour: unknown key", "speeds:", "roads:", "'nonesuch'", "'sideways'", "'no_such_output'",
                   "grid.k2", "grid.zz", "sample.method", "sample.count", "sample.bounds.c9: low must be below high"):
        assert needle in text, needle
    assert isinstance(info.value, FullcarError)
    region = dict(PASSIVE, grid={"m5": {"start": -10.0, "stop": 100.0, "num": 3}}, sample=None)
    region.pop("sample")
    with pytest.raises(InputError, match=r"grid\.m5: .*m5"):
        parse_spec(region)


def test_a_one_value_axis_outside_the_region_is_one_problem_and_each_bad_end_of_an_axis_is_its_own():
    """An axis end equal to the other is validated once: m5 = -1 kg alone is one problem, not the same one
    twice; an axis from -2 to -1 kg has two bad ends, each reported."""
    one = dict(PASSIVE, grid={"m5": [-1.0]})
    one.pop("sample")
    with pytest.raises(InputError) as info:
        parse_spec(one)
    assert [p.split(":")[0] for p in info.value.problems] == ["grid.m5"]
    two = dict(one, grid={"m5": [-2.0, -1.0]})
    with pytest.raises(InputError) as info:
        parse_spec(two)
    assert [p.split(":")[0] for p in info.value.problems] == ["grid.m5", "grid.m5"]
    assert "-2" in info.value.problems[0] and "-1" in info.value.problems[1]


def test_spec_counts_and_reproducible_samples():
    """3 grid values x 10 LHS samples x 2 roads x 2 speeds = 120 cases; each LHS column has one sample per tenth."""
    spec = parse_spec(PASSIVE)
    assert spec.n_cases == 120
    points = spec.points()
    assert points.shape == (30, 3)
    np.testing.assert_array_equal(points, parse_spec(PASSIVE).points())
    strata = np.floor((points[:10, 1] - 700.0) / 130.0).astype(int)
    assert sorted(strata.tolist()) == list(range(10))


def test_sweep_cases_equal_single_case_api(client, tmp_path):
    """20 random passive cases and every scheme case against the single-case API, to 1e-10 relative.

    References: :func:`covariance_rms` on a ``Vehicle`` with the case's values
    (passive), and ``design(full7 lumped, scheme).close(full8)`` then
    :func:`covariance_rms` (schemes).
    """
    table = run(PASSIVE, client, output=tmp_path / "passive", progress=None)
    assert table["case"].tolist() == list(range(120)) and (table["error"] == "").all()
    rng = np.random.default_rng(7)
    for i in rng.choice(len(table), 20, replace=False):
        row = table.iloc[i]
        car = Vehicle("full8").with_parameters(k2=row["k2 [N/m]"], c2=row["c2 [N*s/m]"], c9=row["c9 [N*s/m]"])
        ref = covariance_rms(car, RoadSpectrum.from_class(row["road"]), row["speed [m/s]"], METRICS)
        for name in METRICS:
            assert _column(table, name).iloc[i] == pytest.approx(ref.of(name), rel=1e-10, abs=0)
    schemes = {"model": "full8", "chunk": 2, "speeds": [20.0], "roads": ["C"], "metrics": METRICS,
               "schemes": ["comfort/independent", "li-chen"], "grid": {"k9": [60000.0, 80000.0]}}
    table = run(schemes, client, output=tmp_path / "schemes", progress=None)
    assert len(table) == 4 and (table["error"] == "").all()
    for _, row in table.iterrows():
        plant = Vehicle("full8").with_parameters(k9=row["k9 [N/m]"])
        name, _, variant = row["scheme"].partition("/")
        loop = design(Vehicle("full7", derive_set(plant.params, "full7", "lump")), name,
                      variant=variant or None, speed=20.0).close(plant)
        ref = covariance_rms(loop, RoadSpectrum.from_class("C"), 20.0, METRICS)
        for name in METRICS:
            assert _column(table, name)[row.name] == pytest.approx(ref.of(name), rel=1e-10, abs=0)


def _refined_bartels_stewart(car, spectrum, speed, outputs):
    """Output variances by Bartels–Stewart on the whole augmented [z̃, ζ] system plus one residual correction."""
    rm = car.road_matrices(outputs)
    road = road_rate_model(spectrum, car.road_input_positions(), speed)
    M, B1, C2 = augmented_system(rm.A, rm.G, rm.C, rm.D, road, outputs)
    A = np.block([[rm.A, M], [np.zeros((road.A.shape[0], rm.A.shape[0])), road.A]])
    B, C = np.vstack([B1, road.B]), np.hstack([rm.C, C2])
    Q = NOISE_INTENSITY * B @ B.T
    P = linalg.solve_continuous_lyapunov(A, -Q)
    P = P + linalg.solve_continuous_lyapunov(A, -(A @ P + P @ A.T + Q))
    return np.sqrt(np.diag(C @ P @ C.T))


def test_batched_passive_rows_meet_1e10_against_single_case(client, tmp_path):
    """Sweep rows and covariance_rms both sit within 2e-11 of an independent solve, so within 1e-10 of each other.

    Reference: ``scipy.linalg.solve_continuous_lyapunov`` (Bartels–Stewart) on
    the whole augmented system, not the split solve of
    :mod:`fullcar.analysis.lyapunov`, plus one residual correction; checked
    offline against a 34-digit mpmath residual refinement on 16 cases (ISO B
    and C, 15-30 m/s, these outputs and more): within 1e-13. Against it,
    before the split solve formed its Sylvester right-hand side in the
    original coordinates (and refined the road's P22), the batched rows
    erred by up to 7e-10 and covariance_rms by up to 1.3e-9: neither path
    was the more accurate one, both lost digits in the same place. Now both
    stay within 7e-12; plain Bartels–Stewart without the correction errs by
    up to 7e-10.
    """
    table = run(PASSIVE, client, output=tmp_path / "p", progress=None)
    for i in range(0, 120, 6):
        row = table.iloc[i]
        car = Vehicle("full8").with_parameters(k2=row["k2 [N/m]"], c2=row["c2 [N*s/m]"], c9=row["c9 [N*s/m]"])
        spectrum, speed = RoadSpectrum.from_class(row["road"]), row["speed [m/s]"]
        ref = covariance_rms(car, spectrum, speed, METRICS)
        exact = _refined_bartels_stewart(car, spectrum, speed, METRICS)
        for k, name in enumerate(METRICS):
            assert _column(table, name).iloc[i] == pytest.approx(ref.of(name), rel=1e-10, abs=0)
            assert _column(table, name).iloc[i] == pytest.approx(exact[k], rel=2e-11, abs=0)
            assert ref.of(name) == pytest.approx(exact[k], rel=2e-11, abs=0)


def test_failed_case_is_recorded_with_its_message(client, tmp_path):
    """Tyre loads feel the white road rate through the tyre damper: every case fails, none is dropped."""
    spec = dict(PASSIVE, metrics=["tyre1_load"], sample=None, speeds=[20.0], roads=["C"])
    table = run(spec, client, output=tmp_path / "r", progress=None)
    assert len(table) == 3
    assert table["error"].str.contains("rate_cutoff").all()
    assert _column(table, "tyre1_load").isna().all()


def test_folder_of_another_sweep_or_without_resume_is_refused(client, tmp_path):
    """A results folder is never mixed: another spec's folder and a second run without --resume are refused."""
    spec = dict(PASSIVE, sample=None)
    run(spec, client, output=tmp_path, progress=None)
    with pytest.raises(FileError, match="--resume"):
        run(spec, client, output=tmp_path, progress=None)
    with pytest.raises(FileError, match="different sweep"):
        run(dict(spec, speeds=[10.0]), client, output=tmp_path, progress=None, resume=True)


def test_resume_skips_finished_chunks(client, tmp_path):
    """Resume recomputes only the missing chunk: the others keep their files (same inode and mtime)."""
    spec = parse_spec(PASSIVE)
    whole = run(spec, client, output=tmp_path, progress=None)
    kept = {i: chunk_path(tmp_path, i).stat() for i in range(8) if i != 3}
    chunk_path(tmp_path, 3).unlink()
    again = run(spec, client, output=tmp_path, resume=True, progress=None)
    for i, st in kept.items():
        now = chunk_path(tmp_path, i).stat()
        assert (now.st_ino, now.st_mtime_ns) == (st.st_ino, st.st_mtime_ns)
    pd.testing.assert_frame_equal(whole, again)
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path).sort_values("case").reset_index(drop=True), whole)
    assert read_results(tmp_path)["case"].is_unique


@pytest.mark.slow
def test_report_front_is_nondominated_and_files_written(client, tmp_path):
    """Pareto front against a brute-force dominance check; sensitivity against a known linear law."""
    from fullcar.sweep.report import pareto_mask, sensitivity, sweep_report

    rng = np.random.default_rng(2)
    values = rng.random((60, 3))
    front = pareto_mask(values)
    for i in range(60):
        dominated = any(np.all(values[j] <= values[i]) and np.any(values[j] < values[i]) for j in range(60))
        assert front[i] == (not dominated)
    x = rng.standard_normal((200, 2))
    y = np.column_stack([3 * x[:, 0], -x[:, 1]])
    np.testing.assert_allclose(sensitivity(x, y), [[3 / np.std(y[:, 0]) * np.std(x[:, 0]), 0], [0, -1]], atol=1e-12)
    run(PASSIVE, client, output=tmp_path / "r", progress=None)
    assert main(["sweep-report", str(tmp_path / "r"), "-o", str(tmp_path / "rep")]) == 0
    names = sorted(p.name for p in (tmp_path / "rep").iterdir())
    assert names == ["pareto.csv", "pareto.png", "pareto.svg", "sensitivity.csv", "sensitivity.png",
                     "sensitivity.svg", "summary.csv", "tradeoff.png", "tradeoff.svg"]
    summary = pd.read_csv(tmp_path / "rep" / "summary.csv")
    assert summary["cases"].tolist() == [30] * 4  # one row per road and speed


@pytest.mark.slow
def test_cli_sweep_refuses_a_bad_spec_with_exit_2(tmp_path, capsys):
    """`fullcar sweep` on a spec with two problems: exit 2, both problems on stderr, no results folder."""
    spec = tmp_path / "bad.toml"
    spec.write_text('model = "full8"\nmetrics = ["nope"]\nspeeds = [-1.0]\n')
    assert main(["sweep", str(spec), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "'nope'" in err and "speeds" in err
    assert not (tmp_path / "out").exists()
