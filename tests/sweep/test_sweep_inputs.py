"""Sweep inputs and forms: the lazy Dask DataFrame, files hashed by content, a user's model spec by path.

References: the eager run of the same spec (the lazy frame must equal it
value for value), the chunk files' inode and mtime (a resumed computation
leaves finished chunks alone), and the single-case API on the user's
generated model.
"""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")
pytest.importorskip("dask.dataframe")

from distributed import Client, LocalCluster  # noqa: E402

from fullcar.analysis.covariance import covariance_rms  # noqa: E402
from fullcar.design import scheme_names  # noqa: E402
from fullcar.errors import FileError, InputError  # noqa: E402
from fullcar.road import RoadSpectrum  # noqa: E402
from fullcar.sweep import parse_spec, run  # noqa: E402
from fullcar.sweep.store import chunk_path  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402

SPEC = {"model": "quarter2", "chunk": 3, "speeds": [15.0, 25.0], "roads": ["C"],
        "metrics": ["suspension_travel", "tyre_deflection", {"weighted": "z_s_ddot"},
                    {"peak": "suspension_travel", "duration": 30.0}],
        "grid": {"c_s": {"start": 800.0, "stop": 2000.0, "num": 4}}}


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


def test_lazy_frame_computes_nothing_until_asked_and_equals_the_eager_table(client, tmp_path):
    """No chunk file before .compute(); after it, the eager run's table value for value; a resume skips chunks."""
    eager = run(SPEC, client, output=tmp_path / "eager", progress=None)
    frame = run(SPEC, client, output=tmp_path / "lazy", lazy=True)
    assert frame.npartitions == 3
    assert not list((tmp_path / "lazy").glob("chunk-*"))
    table = client.compute(frame).result().reset_index(drop=True)
    pd.testing.assert_frame_equal(table, eager, check_exact=True)
    kept = {i: chunk_path(tmp_path / "lazy", i).stat() for i in (0, 2)}
    chunk_path(tmp_path / "lazy", 1).unlink()
    again = run(SPEC, client, output=tmp_path / "lazy", lazy=True, resume=True).compute().reset_index(drop=True)
    pd.testing.assert_frame_equal(again, eager, check_exact=True)
    for i, st in kept.items():
        now = chunk_path(tmp_path / "lazy", i).stat()
        assert (now.st_ino, now.st_mtime_ns) == (st.st_ino, st.st_mtime_ns)
    assert chunk_path(tmp_path / "lazy", 1).is_file()


def _scheme_copy(folder, name="mine.toml"):
    from importlib import resources

    text = (resources.files("fullcar.design") / "schemes" / "comfort.toml").read_text(encoding="utf-8")
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def test_scheme_files_count_by_content_not_by_path(tmp_path, monkeypatch):
    """A renamed copy of a scheme file is the same sweep; an edited one is another, and --resume refuses it."""
    monkeypatch.chdir(tmp_path)
    assert "comfort" in scheme_names()
    first = _scheme_copy(tmp_path)
    spec = {"model": "full8", "schemes": ["mine.toml/independent"], "metrics": ["y8_ddot"], "grid": {"k9": [60000.0]}}
    original = parse_spec(spec).hash
    shutil.move(first, tmp_path / "renamed.toml")
    assert parse_spec(dict(spec, schemes=["renamed.toml/independent"])).hash == original
    assert parse_spec(dict(spec, schemes=["renamed.toml/preview"])).hash != original
    edited = tmp_path / "renamed.toml"
    edited.write_text(edited.read_text(encoding="utf-8") + "\n# a comment changes the file\n", encoding="utf-8")
    changed = parse_spec(dict(spec, schemes=["renamed.toml/independent"]))
    assert changed.hash != original
    from fullcar.sweep.store import prepare

    _scheme_copy(tmp_path)
    prepare(tmp_path / "out", parse_spec(spec), resume=False)
    with pytest.raises(FileError, match="different sweep"):
        prepare(tmp_path / "out", changed, resume=True)


def _user_model():
    # Loaded by path: the module lives in another test folder, which is on sys.path only when pytest has
    # collected it, so a plain import works in the full suite and fails when this file runs alone.
    path = Path(__file__).parents[1] / "model" / "test_user_models.py"
    spec = importlib.util.spec_from_file_location("user_models_spec", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.SPEC, module.VALUES


def test_a_users_model_spec_runs_and_counts_by_content(client, tmp_path):
    """A user's model spec .toml (tests/model/test_user_models.py's two-seat half car) as the plant, cases against
    the single-case API on the module generated from it; its content is in the hash, its path is not."""
    MODEL_SPEC, VALUES = _user_model()

    path = tmp_path / "twoseat.toml"
    path.write_text(MODEL_SPEC)
    spec = {"model": str(path), "metrics": ["susp_f_travel", {"weighted": "z_d_ddot"}],
            "grid": {"c_sf": [1200.0, 1800.0]}, "speeds": [20.0], "roads": ["C"], "base": VALUES}
    parsed = parse_spec(spec)
    table = run(parsed, client, output=tmp_path / "out", progress=None)
    assert (table["error"] == "").all() and len(table) == 2
    from fullcar.models import resolve

    module = resolve(parsed.model)
    assert module.MODEL == "twoseat"
    for _, row in table.iterrows():
        car = Vehicle(module, VALUES | {"c_sf": row["c_sf [N*s/m]"]})
        ref = covariance_rms(car, RoadSpectrum.from_class("C"), 20.0, ["susp_f_travel"]).of("susp_f_travel")
        assert row["susp_f_travel rms [m]"] == pytest.approx(ref, rel=1e-10, abs=0)
    assert np.isfinite(table["z_d_ddot a_w Wk [m/s^2]"]).all()
    # sweep-report needs no importable model: the module generated for the sweep lives in a
    # temporary folder that is gone once the sweep's process ends (simulated here).
    import json

    from fullcar.sweep.report import sweep_report

    manifest = tmp_path / "out" / "_sweep.json"
    data = json.loads(manifest.read_text(encoding="utf-8"))
    data["spec"]["model"] = str(tmp_path / "gone" / "twoseat.py")
    manifest.write_text(json.dumps(data), encoding="utf-8")
    written = sweep_report(tmp_path / "out", tmp_path / "report")
    assert any(p.name == "summary.csv" for p in written)
    moved = tmp_path / "elsewhere.toml"
    shutil.copy(path, moved)
    assert parse_spec(dict(spec, model=str(moved))).hash == parsed.hash
    moved.write_text(MODEL_SPEC.replace('name = "twoseat"', 'name = "twoseat_b"'))  # one name, one model
    assert parse_spec(dict(spec, model=str(moved))).hash != parsed.hash


def test_scheme_file_in_a_folder_is_one_scheme_with_or_without_a_variant(tmp_path, monkeypatch):
    """Scheme paths with folders (relative or absolute) are accepted, the
    variant split off only after the last '/', and they are the same sweep
    as the same file named in the current folder (content counts); the rows
    of one case equal the single-case API's design on the shipped scheme."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").mkdir()
    _scheme_copy(tmp_path / "runs")
    _scheme_copy(tmp_path)
    spec = {"model": "full8", "metrics": ["y8_ddot"], "grid": {"k9": [60000.0]}}
    here = parse_spec(dict(spec, schemes=["mine.toml/independent"])).hash
    for entry in ["runs/mine.toml/independent", str(tmp_path / "runs" / "mine.toml") + "/independent"]:
        assert parse_spec(dict(spec, schemes=[entry])).hash == here, entry
    assert parse_spec(dict(spec, schemes=["runs/mine.toml"])).hash != here  # the scheme's own variant
    with pytest.raises(InputError, match="variant 'preveiw'"):
        parse_spec(dict(spec, schemes=["comfort/preveiw"]))
    from fullcar.sweep.evaluate import single_case

    sweep = parse_spec(dict(spec, schemes=["runs/mine.toml/independent"]))
    shipped = parse_spec(dict(spec, schemes=["comfort/independent"]))
    np.testing.assert_array_equal(single_case(sweep.data, {"k9": 60000.0}, "runs/mine.toml/independent", "C", 20.0),
                                  single_case(shipped.data, {"k9": 60000.0}, "comfort/independent", "C", 20.0))


def test_a_sweep_whose_every_design_must_fail_is_refused_at_once(tmp_path, monkeypatch):
    """Schemes the base car cannot be designed with (outputs the design model
    lacks, a plant whose set does not carry to the design model, a scheme file
    that is not valid TOML) are problems of the spec, reported together,
    not a sweep that ends with every row failed."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "broken.toml").write_text("this is = = not toml", encoding="utf-8")
    grid = {"c_s": [1000.0, 2000.0]}
    with pytest.raises(InputError, match="cannot be carried to full7"):
        parse_spec({"model": "quarter2", "schemes": ["comfort"], "metrics": ["suspension_travel"], "grid": grid})
    with pytest.raises(InputError) as info:
        parse_spec({"model": "quarter2", "design_model": "quarter2", "schemes": ["comfort", "broken.toml"],
                    "metrics": ["suspension_travel"], "grid": grid})
    assert len(info.value.problems) == 2
    assert "'comfort' cannot be designed on quarter2" in str(info.value) and "y5_ddot" in str(info.value)
    assert "'broken.toml' cannot be designed" in str(info.value)


def test_run_refuses_an_empty_or_non_path_output():
    """run(output="") used to write its manifest into the current folder, and
    output=123 raised a bare TypeError: both are one InputError now."""
    from fullcar.errors import InputError

    spec = {"model": "quarter2", "metrics": ["suspension_travel"]}
    for bad in ("", 123):
        with pytest.raises(InputError, match="output: expected a folder path"):
            run(spec, output=bad, lazy=True)

