"""Every case of issue 11, as observed on the old main, now gives one clear answer.

Each test is named after the case. The CLI runs in-process through
``fullcar.cli.main(argv)``; a clear answer is exit 2 with one line on stderr
naming what was wrong, no traceback, and no output file touched.
"""

from __future__ import annotations

import errno
import json
import os
import threading

import numpy as np
import pytest

from fullcar import files
from fullcar.errors import (ArgumentTypeError, ExecutionError, FileError, FullcarError, InputError,
                            MissingDependencyError, NumericalError)
from fullcar.parameters import default_parameters, load_parameter_set, parameters_from_file
from fullcar.vehicle import Vehicle
from hardening_support import assert_clear_error, no_work, run  # noqa: F401 (fixture)

pytestmark = pytest.mark.slow  # the CLI end to end (or a subprocess) in every test

ROAD = ("road", "--speed", "20", "--length", "10")


@pytest.fixture
def read_only(monkeypatch, tmp_path):
    """A folder on which creating files fails with EROFS, as on a read-only mount.

    The tests run as root here, where permission bits do not stop writes, so the
    file system's refusal is simulated at the one place fullcar creates files.
    """
    folder = tmp_path / "ro"
    folder.mkdir()
    real_mkstemp, real_mkdtemp = files.tempfile.mkstemp, files.tempfile.mkdtemp

    def refuse(real):
        def call(*args, dir=None, **kwargs):
            if dir is not None and str(dir).startswith(str(folder)):
                raise OSError(errno.EROFS, "Read-only file system", str(dir))
            return real(*args, dir=dir, **kwargs)
        return call

    monkeypatch.setattr(files.tempfile, "mkstemp", refuse(real_mkstemp))
    monkeypatch.setattr(files.tempfile, "mkdtemp", refuse(real_mkdtemp))
    return folder


# -- output paths --------------------------------------------------------------------------------

@pytest.mark.parametrize("argv", [
    (*ROAD, "-o", "{missing}/road.csv"),
    ("export", "full8", "-o", "{missing}/a.json"),
    ("export", "full8", "--format", "mat", "-o", "{missing}/a.mat"),
    ("modes", "full8", "--plot", "{missing}/m.png"),
])
def test_output_in_a_missing_folder_is_refused(capsys, tmp_path, argv):
    missing = tmp_path / "nonexistent" / "dir"
    code, _, err = run(capsys, *(a.format(missing=missing) for a in argv))
    assert_clear_error(code, err, "does not exist; create it first")


@pytest.mark.parametrize("argv", [
    (*ROAD, "-o", "{ro}/road.csv"),
    ("export", "full8", "-o", "{ro}/a.json"),
    ("modes", "full8", "--plot", "{ro}/m.png"),
    ("paper", "-o", "{ro}/paper"),
    ("check-paper", "-o", "{ro}/findings.txt"),
    ("generate", "--out", "{ro}/generated"),
])
def test_read_only_target_is_refused_before_any_work(capsys, read_only, no_work, argv):
    code, _, err = run(capsys, *(a.format(ro=read_only) for a in argv))
    assert_clear_error(code, err, "Read-only file system")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through permission bits")
def test_read_only_folder_by_permissions_is_refused(capsys, tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        code, _, err = run(capsys, *ROAD, "-o", str(folder / "road.csv"))
    finally:
        folder.chmod(0o700)
    assert_clear_error(code, err, "cannot write in the folder")


@pytest.mark.parametrize("argv", [
    (*ROAD, "-o", "{dir}"),
    ("export", "full8", "-o", "{dir}"),
    ("check-paper", "-o", "{dir}"),
    ("modes", "full8", "--plot", "{dir}/sub.png"),
])
def test_a_folder_given_as_output_file_is_refused(capsys, tmp_path, no_work, argv):
    (tmp_path / "sub.png").mkdir()
    code, _, err = run(capsys, *(a.format(dir=tmp_path) for a in argv))
    assert_clear_error(code, err, "is a folder")


def test_a_file_given_as_paper_output_folder_is_refused_before_any_work(capsys, tmp_path, no_work):
    target = tmp_path / "results"
    target.write_text("not a folder")
    code, _, err = run(capsys, "paper", "-o", str(target))
    assert_clear_error(code, err, "is a file, not a folder")
    assert target.read_text() == "not a folder"


def test_modes_plot_with_an_unsupported_file_type_is_refused(capsys, tmp_path):
    code, _, err = run(capsys, "modes", "full8", "--plot", str(tmp_path / "x.txt"))
    assert_clear_error(code, err, "'.txt' is not supported", ".png")
    assert not (tmp_path / "x.txt").exists()


def test_modes_plot_writes_the_figure_format_its_name_asks_for(capsys, tmp_path):
    code, _, err = run(capsys, "modes", "quarter2", "--plot", str(tmp_path / "m.svg"))
    assert code == 0, err
    assert (tmp_path / "m.svg").read_text().lstrip().startswith(("<?xml", "<svg"))


# -- non-atomic outputs --------------------------------------------------------------------------

def test_paper_output_set_is_not_mixed_when_one_target_is_a_folder(tmp_path):
    """The old failure: new figures and schemes.csv beside the old summary.json. Now nothing is replaced."""
    out = tmp_path / "paper"
    out.mkdir()
    (out / "summary.json").write_text("old")
    (out / "schemes.csv").write_text("old")
    (out / "psd.csv").mkdir()  # a target name taken by a folder
    with pytest.raises(FileError, match="psd.csv: not a regular file; nothing was replaced") as info:
        with files.atomic_directory(out) as staging:
            for name in ("schemes.csv", "psd.csv", "summary.json"):
                (staging / name).write_text("new")
    assert (out / "summary.json").read_text() == "old" and (out / "schemes.csv").read_text() == "old"
    kept = [p for p in out.iterdir() if p.name.startswith("fullcar-new-")]
    assert len(kept) == 1 and str(kept[0]) in str(info.value)
    assert sorted(p.name for p in kept[0].iterdir()) == ["psd.csv", "schemes.csv", "summary.json"]


def test_road_output_keeps_the_old_file_when_the_write_fails(tmp_path, monkeypatch, capsys):
    """The old `road -o existing.csv` truncated the file at once; now a failure midway leaves it whole."""
    target = tmp_path / "existing.csv"
    target.write_text("old,complete\n")
    from fullcar.road import synthesis

    original = synthesis.RoadProfile.to_csv

    def disk_full_midway(self, target, progress=False):
        if isinstance(target, (str, os.PathLike)):
            return original(self, target, progress)  # the atomic path, which calls back with the open file
        target.write("time [s],distance [m]\n0,0\n")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(synthesis.RoadProfile, "to_csv", disk_full_midway)
    code, _, err = run(capsys, *ROAD, "-o", str(target))
    assert_clear_error(code, err, "No space left on device")
    assert target.read_text() == "old,complete\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing.csv"]


# -- unbounded work ------------------------------------------------------------------------------

@pytest.mark.parametrize("length", ["1e6", "1e7", "1e9"])
def test_road_longer_than_the_stated_limit_is_refused_up_front(capsys, length):
    code, out, err = run(capsys, "road", "--speed", "20", "--length", length)
    assert_clear_error(code, err, "length:", "at most 10,000,000")
    assert out == ""


def test_road_at_the_limit_is_not_refused():
    """10,000,000 samples are allowed: the limit is the stated one, not lower (checked without building it)."""
    from fullcar.road.synthesis import MAX_SAMPLES

    assert MAX_SAMPLES == 10_000_000
    with pytest.raises(InputError, match="at most 10,000,000"):
        from fullcar import road
        road.synthesize_tracks(road.RoadSpectrum.from_class("C"), length=MAX_SAMPLES * 0.05 * 1.001, dx=0.05)


# -- parameter files -----------------------------------------------------------------------------

def test_integer_beyond_the_float_range_in_a_parameter_file(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text(f"m1 = {'9' * 400}\n")
    code, _, err = run(capsys, "export", "full8", "--params", str(path))
    assert_clear_error(code, err, "m1:", "400 digits", "beyond the float range")


def test_300_digit_integer_in_a_parameter_file_is_refused_by_export_as_by_modes(tmp_path, capsys):
    """A stiffness of 1e300 N/m passes the parameter checks but gives matrices no tool can use: export once
    wrote them (exit 0) while modes refused them; both now give the same error."""
    path = tmp_path / "p.toml"
    path.write_text(f"k2 = {'9' * 300}\n")
    for command in ("export", "modes"):
        code, out, err = run(capsys, command, "full8", "--params", str(path))
        assert_clear_error(code, err, "time scales span too far")
        assert out == ""


@pytest.mark.parametrize("text, fragment", [
    ("set = 1\n", "set: expected a table [set], got int 1"),
    ('values = 3\n[set]\nmodel = "full8"\n', "values: expected a table [values], got int 3"),
    ('check = "x"\n[set]\nmodel = "full8"\n', "check: expected a table [check]"),
])
def test_parameter_file_with_a_value_where_a_table_belongs(tmp_path, capsys, text, fragment):
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
        parameters_from_file(path, "full8")
    code, _, err = run(capsys, "modes", "full8", "--params", str(path))
    assert_clear_error(code, err, fragment)


@pytest.mark.parametrize("command", ["modes", "export"])
def test_subnormal_mass_is_refused_instead_of_linalg_error_or_nan_json(tmp_path, capsys, command):
    path = tmp_path / "p.toml"
    path.write_text("m1 = 1e-320\n")
    code, out, err = run(capsys, command, "full8", "--params", str(path))
    assert_clear_error(code, err, "m1:", "smallest normal double")
    assert out == ""


def test_tiny_mass_through_the_api_gives_numerical_error_not_nan():
    """1e-305 passes the parameter checks but k/m overflows: export and modes refuse the non-finite matrices."""
    from fullcar.export import export_matrices

    params = default_parameters("full8").with_values(m1=1e-305)
    with pytest.raises(NumericalError, match="not finite"):
        export_matrices("full8", params, "json", None)
    with pytest.raises(NumericalError, match="is not finite"):
        Vehicle("full8", params).modes()


def test_fifo_as_params_does_not_block(tmp_path, capsys):
    fifo = tmp_path / "p.toml"
    os.mkfifo(fifo)
    code, _, err = run_unblocked(capsys, fifo, "export", "full8", "--params", str(fifo))
    assert_clear_error(code, err, "not a regular file")


def run_unblocked(capsys, fifo, *argv):
    """Run the CLI in a thread; should it block on ``fifo`` for 20 s, unblock it and fail."""
    result = {}
    worker = threading.Thread(target=lambda: result.update(answer=run(capsys, *argv)))
    worker.start()
    worker.join(timeout=20)
    if worker.is_alive():  # unblock the reader so the test process can end, then fail
        with open(fifo, "w"):
            pass
        worker.join()
        pytest.fail("reading a FIFO blocked")
    return result["answer"]


def test_dev_zero_as_params_is_refused_without_reading(capsys):
    code, _, err = run(capsys, "export", "full8", "--params", "/dev/zero")
    assert_clear_error(code, err, "/dev/zero", "not a regular file")


def test_parameter_file_larger_than_the_limit_is_refused(tmp_path, capsys):
    big = tmp_path / "big.toml"
    with open(big, "wb") as handle:
        handle.truncate(files.MAX_INPUT_BYTES + 1)  # sparse: no disk space used
    code, _, err = run(capsys, "modes", "full8", "--params", str(big))
    assert_clear_error(code, err, f"at most {files.MAX_INPUT_BYTES} bytes")


# -- numeric nonsense at exit 0 ------------------------------------------------------------------

@pytest.mark.parametrize("speed", ["1e-6", "1e6"])
def test_paper_speed_outside_its_range_names_the_speed(capsys, no_work, speed):
    code, _, err = run(capsys, "paper", "--speed", speed)
    assert_clear_error(code, err, "speed: must be between 0.1 and 100 m/s")


def test_road_waviness_1e308_is_refused_instead_of_a_csv_of_nan(capsys):
    code, out, err = run(capsys, *ROAD, "--waviness", "1e308")
    assert_clear_error(code, err, "waviness: must be in [0.5, 5]")
    assert out == ""


def test_stiffness_1e300_is_refused_instead_of_naming_every_mode_seat(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text("".join(f"k{i} = 1e300\n" for i in range(1, 9)))
    code, out, err = run(capsys, "modes", "full8", "--params", str(path))
    assert_clear_error(code, err, "time scales span too far for double precision")
    assert "seat #" not in out


def test_negative_seed_is_a_clear_error(capsys):
    code, _, err = run(capsys, *ROAD, "--seed", "-1")
    assert_clear_error(code, err, "seed: must be an integer >= 0, got -1")


# -- Python API misuse ---------------------------------------------------------------------------

def test_vehicle_with_a_list_for_params_is_a_type_error_naming_params():
    with pytest.raises(ArgumentTypeError, match="params: expected a mapping") as info:
        Vehicle("full8", [1, 2, 3])
    assert isinstance(info.value, TypeError)


@pytest.mark.parametrize("value, fragment", [("a", "m1: expected a number, got str 'a'"),
                                             (10**400, "m1: 1000000000")])
def test_with_values_refuses_non_numbers_and_huge_integers(value, fragment):
    with pytest.raises(InputError, match=fragment):
        default_parameters("full8").with_values(m1=value)


def test_output_weights_as_a_list_is_a_type_error():
    """validation.weights_mapping: a list of names is not a mapping of weights."""
    from fullcar.validation import weights_mapping

    with pytest.raises(ArgumentTypeError, match="output_weights: expected a mapping of name to weight"):
        weights_mapping("output_weights", ["y5_ddot"], ("y5_ddot", "y6_ddot"))


def test_lq_weight_of_1e300_is_refused_with_its_name():
    from fullcar.validation import weights_mapping

    with pytest.raises(InputError, match=r"y5_ddot: must be >= 0 and <= 1e\+30"):
        weights_mapping("output_weights", {"y5_ddot": 1e300}, ("y5_ddot",))


def test_riccati_check_accepts_scipy_and_refuses_a_wrong_solution():
    """Reference: scipy.linalg.solve_continuous_are. Its solution passes the check the
    tests apply (riccati_residual, solve_lqr's measure); a 1 % error in S, or the
    anti-stabilising solution, fails it."""
    from scipy.linalg import solve_continuous_are

    from checks import assert_riccati_solution

    car = Vehicle("quarter2")
    A, B, _ = car.state_space()
    Q, R = np.eye(A.shape[0]), np.array([[1e-6]])
    S = solve_continuous_are(A, B, Q, R)
    assert_riccati_solution(A, B, Q, R, S)
    with pytest.raises(AssertionError, match="relative residual"):
        assert_riccati_solution(A, B, Q, R, 1.01 * S)
    anti = -solve_continuous_are(-A, B, Q, R)  # solves the same equation, destabilising
    with pytest.raises(AssertionError, match="not stable"):
        assert_riccati_solution(A, B, Q, R, anti)


def test_lyapunov_check_accepts_scipy_and_refuses_a_wrong_solution():
    """Reference: scipy.linalg.solve_continuous_lyapunov on the quarter car's road-driven system."""
    from scipy.linalg import solve_continuous_lyapunov

    from checks import assert_lyapunov_solution

    A, _, G = Vehicle("quarter2").state_space()
    Q = G @ G.T
    P = solve_continuous_lyapunov(A, -Q)
    assert_lyapunov_solution(A, Q, P)
    with pytest.raises(AssertionError, match="relative residual"):
        assert_lyapunov_solution(A, Q, 1.01 * P)


def test_fifo_as_model_spec_does_not_block(tmp_path, capsys):
    fifo = tmp_path / "spec.toml"
    os.mkfifo(fifo)
    code, _, err = run_unblocked(capsys, fifo, "generate", "--check", str(fifo))
    assert_clear_error(code, err, "not a regular file")


# -- error taxonomy ------------------------------------------------------------------------------

def test_export_with_an_unknown_format_is_an_input_error():
    from fullcar.export import export_matrices

    with pytest.raises(InputError, match="format: must be one of 'json', 'mat', 'csv', got 'xml'"):
        export_matrices("full8", None, "xml", None)


def test_cli_flag_problem_is_not_reported_as_a_parameter_problem(capsys):
    code, _, err = run(capsys, "export", "full8", "--format", "mat")
    assert_clear_error(code, err, "give -o FILE.mat")
    assert "parameters" not in err


def test_unreadable_latex_is_an_input_error_naming_the_column():
    from fullcar.derive.latex_reader import read_equation
    import sympy as sp

    with pytest.raises(InputError, match=r"cannot read '\\\\unknown' at column 7; near"):
        read_equation(r"m_1 = \unknown", {"m1": sp.Symbol("m1")})


def test_parameter_error_is_not_a_key_error_and_is_not_quoted():
    error = InputError.from_problems("car.toml", ["m1: missing"], "problem(s) with the parameters")
    assert not isinstance(error, KeyError) and isinstance(error, ValueError)
    assert str(error).startswith("car.toml: 1 problem(s)") and not str(error).startswith("'")


def test_a_problem_list_survives_pickling_from_a_worker():
    import pickle

    error = InputError.from_problems("sweep.toml", ["speeds: empty", "roads: unknown class 'Z'"], "problem(s)")
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is InputError and str(copy) == str(error)
    assert copy.problems == error.problems and copy.source == "sweep.toml" and copy.heading == "problem(s)"


def test_every_error_class_subclasses_its_builtin():
    assert issubclass(FileError, OSError) and issubclass(InputError, ValueError)
    assert issubclass(ArgumentTypeError, TypeError) and issubclass(NumericalError, ValueError)
    assert issubclass(MissingDependencyError, ImportError) and issubclass(ExecutionError, RuntimeError)
    assert all(issubclass(c, FullcarError) for c in (FileError, InputError, ArgumentTypeError, NumericalError,
                                                      MissingDependencyError, ExecutionError))
    error = FileError("/x/y.csv", "cannot write it: No space left on device", errno.ENOSPC)
    assert str(error) == "/x/y.csv: cannot write it: No space left on device" and error.errno == errno.ENOSPC


# -- the exit contract ---------------------------------------------------------------------------

def test_a_bug_shows_a_traceback_and_asks_for_a_report(capsys, monkeypatch):
    import fullcar.modes as modes

    def bug(vehicle):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(modes, "modal_analysis", bug)
    code, _, err = run(capsys, "modes", "full8")
    assert code == 3
    assert "Traceback" in err and "ZeroDivisionError: a bug" in err and "Please report it" in err


def test_stale_generate_check_keeps_exit_1(capsys, monkeypatch):
    from fullcar.derive import writing

    monkeypatch.setattr(writing, "check", lambda models, out_dir: ["--- a\n+++ b\n"])
    code, out, err = run(capsys, "generate", "--check")
    assert code == 1 and "stale" in err and "Traceback" not in err


def test_help_returns_zero_without_exiting(capsys):
    code, out, _ = run(capsys, "road", "--help")
    assert code == 0 and "--speed" in out


@pytest.mark.parametrize("argv, fragment", [
    (("road", "--speed", "nan", "--length", "10"), "argument --speed: must be a finite number, got 'nan'"),
    (("road", "--speed", "1e999", "--length", "10"), "must be a finite number"),
    (("road", "--speed", "fast", "--length", "10"), "expected a number, got 'fast'"),
    (("road", "--speed", "20"), "required: --length"),
    (("nosuch",), "invalid choice"),
    (("road", "--speed", "20", "--length", "10", "--seed", "1.5"), "expected an integer, got '1.5'"),
])
def test_malformed_command_lines_are_one_line_usage_errors(capsys, argv, fragment):
    code, _, err = run(capsys, *argv)
    assert_clear_error(code, err, fragment, "--help")


def test_pre_stop_hook_cases_end_without_traceback(capsys):
    for argv in (("road", "--speed", "0", "--length", "10"),
                 ("road", "--speed", "20", "--length", "10", "-o", "/nonexistent-dir/x.csv"),
                 ("export", "nosuch")):
        code, _, err = run(capsys, *argv)
        assert_clear_error(code, err)
