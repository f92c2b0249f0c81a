"""Hypothesis fuzzing of every CLI command and of the public Python API.

Hypothesis fuzzing of every CLI command, in-process through ``fullcar.cli.main(argv)``.

Each command gets 500 generated command lines (derandomized, so every run
tries the same ones): numbers of every kind (NaN, ±inf, overflowing literals,
subnormals, negatives, garbage text), and paths that are missing, a folder, a
FIFO, /dev/zero, a sparse file beyond the size limit, binary, non-UTF-8, or
TOML with random names and values. The contract checked on every case
(docs/errors.md): the exit status is 0 or 2 (or 1 for a stale
``generate --check``), no traceback, exit 2 prints exactly one line, and exit 0
never prints a non-finite number.

``export``, ``modes`` and ``road`` run for real. ``paper``, ``check-paper`` and
``generate`` take seconds of SymPy work per run, so their library calls are
replaced by recorders: what is fuzzed there is everything the CLI does before
and after (argument parsing, ``PaperSetup``'s domain checks, output-path
validation and the writing of the outputs).

Hypothesis fuzzing of the public Python API's arguments.

Every call either returns finite results or raises a FullcarError (which is
also the matching built-in: ValueError, TypeError or OSError); never another
exception, and never a silently non-finite number.
"""

from __future__ import annotations

import math
import os
from types import SimpleNamespace
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fullcar import road
from fullcar.cli import main
from fullcar.errors import FullcarError
from fullcar.parameters import default_parameters
from fullcar.vehicle import Vehicle

from hardening_support import NON_FINITE


CLI_CASES = settings(max_examples=500, derandomize=True, deadline=None, database=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                            HealthCheck.data_too_large])

PARAMETER_NAMES = ["m1", "m5", "k1", "k2", "k9", "c2", "L1", "L2", "B", "L3", "m_s", "k_s", "bogus"]


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """Input and output paths of every awkward kind, made once."""
    root = tmp_path_factory.mktemp("hostile")
    fifo = root / "fifo.toml"
    os.mkfifo(fifo)
    (root / "binary.toml").write_bytes(bytes(range(256)) * 4)
    (root / "latin1.toml").write_bytes("m1 = 40.0 # é".encode("latin-1"))
    (root / "empty.toml").write_text("")
    (root / "overrides.toml").write_text("k2 = 21000.0\nm5 = 1500\n")
    (root / "set.toml").write_text('[set]\nmodel = "quarter2"\n[values.m_s]\nvalue = 400.0\nunit = "kg"\nsource = "x"\n')
    with open(root / "huge.toml", "wb") as handle:
        handle.truncate(64 * 2**20)
    (root / "folder").mkdir()
    (root / "a_file").write_text("x")
    inputs = [str(root / n) for n in ("fifo.toml", "binary.toml", "latin1.toml", "empty.toml", "overrides.toml",
                                      "set.toml", "huge.toml", "folder", "missing.toml")] + ["/dev/zero", "/dev/null", ""]
    outputs = [str(root / "out" / "nested" / "x.csv"), str(root / "folder"), str(root / "a_file"), "/dev/null",
               str(fifo), str(root / "written.out"), str(root / "written.out"), "", "a\0b"]
    return SimpleNamespace(root=root, inputs=inputs, outputs=outputs, generated=root / "generated.toml")


def _number_texts():
    floats = st.floats(allow_nan=True, allow_infinity=True).map(repr)
    special = st.sampled_from(["nan", "-inf", "1e999", "-1e999", "1e-320", "0", "-0", "-1", "1e308", "0x10", "1_0",
                               " 5", "五", "", "--", "1e", "20", "2", "0.05"])
    return st.one_of(floats, special, st.integers(-10**30, 10**30).map(str), st.text(max_size=6))


NUMBERS = _number_texts()


def _toml_value():
    return st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                     st.integers(-10**400, 10**400).map(str), st.sampled_from(['"soft"', "true", "[1, 2]", "{}", "1e-320",
                                                                               "1e300", "0", "-5"]))


@st.composite
def params_path(draw, hostile):
    """A hostile path, or a TOML file with random names and values written for this case."""
    if draw(st.integers(0, 2)) == 0:
        return draw(st.sampled_from(hostile.inputs))
    lines = [f"{draw(st.sampled_from(PARAMETER_NAMES))} = {draw(_toml_value())}" for _ in range(draw(st.integers(0, 4)))]
    if draw(st.booleans()):
        lines = [draw(st.sampled_from(['[set]', 'set = 1', 'values = 3', '[set]\nmodel = "full8"', '[values.m1]',
                                       '[set]\nmodel = 5']))] + lines
    hostile.generated.write_text("\n".join(lines) + "\n")
    return str(hostile.generated)


class Field:
    """One argument: its flag (None for a positional), valid values, hostile values, and whether it is required."""

    def __init__(self, flag, valid, hostile, required=False):
        self.flag, self.valid, self.hostile, self.required = flag, valid, hostile, required


@st.composite
def command_line(draw, command, fields):
    """A command line with up to three fields hostile (or a required one left out) and the rest valid,
    so that each hostile value is tried alone and in company, and valid runs are common."""
    spoiled = draw(st.sets(st.sampled_from(range(len(fields))), max_size=draw(st.integers(0, 3))))
    argv = [command]
    for i, field in enumerate(fields):
        if i in spoiled:
            if field.required and draw(st.integers(0, 4)) == 0:
                continue  # a required argument left out
            value = draw(field.hostile)
        elif field.required or draw(st.integers(0, 2)) == 0:
            value = draw(field.valid)
        else:
            continue
        if value is None:  # a flag without a value (store_true) or nothing
            continue
        if isinstance(value, list):
            argv += value
        else:
            argv += [value] if field.flag is None else [field.flag, value]
    return argv


def check_contract(argv, capsys, allowed=(0, 2)):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code in allowed, (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        lines = [line for line in err.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("fullcar"), (argv, err)
    if code == 0:
        assert not NON_FINITE.search(out), (argv, out[:500])
    return code, out, err


MODELS = st.sampled_from(["full8", "full7", "half5", "half4", "pitch2", "quarter2"])
BAD_MODELS = st.one_of(st.sampled_from(["nosuch", "", "../full8", "FULL8", "-o"]), st.text(max_size=8))
GOOD_PARAMS = st.sampled_from(["overrides.toml"])


def road_argv(hostile):
    # Valid lengths and steps stay small, so a case costs milliseconds.
    return command_line("road", [
        Field("--speed", st.sampled_from(["20", "0.1", "100", "7.5"]), st.one_of(NUMBERS, st.just("0.09")), True),
        Field("--length", st.sampled_from(["5", "20", "0.2", "33.3"]),
              st.one_of(NUMBERS.filter(lambda t: not _big(t)), st.sampled_from(["1e6", "1e9", "0.01"])), True),
        Field("--dx", st.sampled_from(["0.05", "0.1", "0.17"]), st.sampled_from(["0.2", "0", "-1", "1e-300", "nan", "x"])),
        Field("--class", st.sampled_from(list("ABCDEFGH") + ["c", " C"]), st.sampled_from(["Z", "", "AB", "5"])),
        Field("--gd0", st.sampled_from(["1e-6", "2.56e-4", "1"]), NUMBERS),
        Field("--waviness", st.sampled_from(["2", "0.5", "5", "2.5"]), NUMBERS),
        Field("--seed", st.sampled_from(["0", "1", str(2**70)]),
              st.one_of(st.integers(-2**70, -1).map(str), st.sampled_from(["x", "1.5", "", "1e3"]))),
        Field("--coherence", st.sampled_from(["isotropic", "none", "identical"]), st.sampled_from(["partial", ""])),
        Field("--method", st.sampled_from(["ifft"] * 9 + ["harmonic"]), st.sampled_from(["fft", ""])),
        Field("--model", MODELS, BAD_MODELS),
        Field("--params", st.just(str(hostile.root / "overrides.toml")), params_path(hostile)),
        Field("-o", st.just(str(hostile.root / "written.out")), st.sampled_from(hostile.outputs)),
    ])


def _big(text):
    try:
        return abs(float(text)) > 50
    except ValueError:
        return False


@pytest.mark.slow
def test_fuzz_road(capsys, hostile):
    @CLI_CASES
    @given(argv=road_argv(hostile))
    def case(argv):
        check_contract(argv, capsys)

    case()


def export_argv(hostile):
    return command_line("export", [
        Field(None, MODELS, BAD_MODELS, True),
        Field("--params", st.sampled_from([str(hostile.root / n) for n in ("overrides.toml", "set.toml")]),
              params_path(hostile)),
        Field("--format", st.sampled_from(["json", "csv"]), st.sampled_from(["mat", "xml", ""])),
        Field("-o", st.just(str(hostile.root / "written.out")), st.sampled_from(hostile.outputs)),
    ])


@pytest.mark.slow
def test_fuzz_export(capsys, hostile):
    @CLI_CASES
    @given(argv=export_argv(hostile))
    def case(argv):
        check_contract(argv, capsys)

    case()


def modes_argv(hostile):
    plots = [p for p in hostile.outputs if p != str(hostile.root / "written.out")] + [str(hostile.root / "m.txt")]
    return command_line("modes", [
        Field(None, MODELS, BAD_MODELS, True),
        Field("--params", st.sampled_from([str(hostile.root / n) for n in ("overrides.toml", "set.toml")]),
              params_path(hostile)),
        Field("--seat", st.sampled_from(["drop", "lump"]), st.sampled_from(["keep", ""])),
        Field("--json", st.just(["--json"]), st.just(["--json", "--json"])),
        # Valid plots take a tenth of a second each; tests/errors/test_regressions.py writes one.
        Field("--plot", st.none(), st.sampled_from(plots)),
    ])


@pytest.mark.slow
def test_fuzz_modes(capsys, hostile):
    @CLI_CASES
    @given(argv=modes_argv(hostile))
    def case(argv):
        check_contract(argv, capsys)

    case()


def paper_argv(hostile):
    return command_line("paper", [
        Field("--speed", st.sampled_from(["20", "0.1", "100"]), st.one_of(NUMBERS, st.sampled_from(["1e-6", "1e6"]))),
        Field("--class", st.sampled_from(list("ABCDEFGH") + ["c"]), st.sampled_from(["Z", ""])),
        Field("-o", st.just(str(hostile.root / "paper_out")), st.sampled_from(hostile.outputs)),
    ])


@pytest.mark.slow
def test_fuzz_paper(capsys, hostile):
    """The real PaperSetup checks and output-folder checks; reproduce() and the paper check are recorders."""
    import fullcar.paper.checkcache as checkcache
    import fullcar.paper.reproduce as paper

    calls = []

    def reproduce(setup, out_dir=None, findings=None):
        calls.append(setup)
        return SimpleNamespace(summary=lambda: f"reproduction at {setup.speed} m/s")

    with mock.patch.object(paper, "reproduce", reproduce), \
            mock.patch.object(checkcache, "paper_findings", lambda: []):
        @CLI_CASES
        @given(argv=paper_argv(hostile))
        def case(argv):
            code, _, _ = check_contract(argv, capsys)
            if code == 0:
                assert 0.1 <= calls[-1].speed <= 100

        case()
    assert calls, "no generated case was valid"


def check_paper_argv(hostile):
    return command_line("check-paper", [
        Field("form", st.sampled_from([["--json"], ["--errata"], None]), st.sampled_from([["--json", "--errata"], ["--csv"]])),
        Field("-o", st.just(str(hostile.root / "written.out")), st.sampled_from(hostile.outputs)),
    ])


@pytest.mark.slow
def test_fuzz_check_paper(capsys, hostile, paper_check):
    """The CLI around the paper check: the session's real check, rendered once by each real
    renderer (the errata take a tenth of a second), then fuzzed options and output paths."""
    import fullcar.derive.errata as errata
    import fullcar.derive.paper_check as module

    rendered = {name: getattr(errata, name)(paper_check) for name in ("findings_json", "findings_table", "render_errata")}
    with mock.patch.object(module, "check_paper", lambda transcription=None: paper_check), \
            mock.patch.multiple(errata, **{name: (lambda text: lambda check, *_: text)(text) for name, text in rendered.items()}):
        @CLI_CASES
        @given(argv=check_paper_argv(hostile))
        def case(argv):
            code, out, _ = check_contract(argv, capsys, allowed=(1, 2))  # the paper has findings: status 1
            if code == 1 and "-o" not in argv:
                assert out.rstrip("\n") in {text.rstrip("\n") for text in rendered.values()}

        case()


def generate_argv(hostile):
    return command_line("generate", [
        Field("models", st.lists(MODELS, max_size=3), st.lists(st.one_of(BAD_MODELS, st.sampled_from(hostile.inputs)),
                                                                min_size=1, max_size=3)),
        Field("--check", st.just(["--check"]), st.just(["--check", "--check"])),
        Field("--out", st.just(str(hostile.root / "gen")), st.sampled_from(hostile.outputs)),
    ])


@pytest.mark.slow
def test_fuzz_generate(capsys, hostile):
    """The CLI around code generation (argument parsing, --out validation, exit 1 for stale);
    writing.generate and writing.check are recorders."""
    from fullcar.derive import writing

    with mock.patch.object(writing, "generate", lambda models, out_dir: []), \
            mock.patch.object(writing, "check", lambda models, out_dir: ["--- a\n+++ b\n"] if models else []):
        @CLI_CASES
        @given(argv=generate_argv(hostile))
        def case(argv):
            check_contract(argv, capsys, allowed=(0, 1, 2))

        case()



def design_argv(hostile):
    schemes = st.sampled_from(["comfort", "li-chen", "balanced"])
    bad_schemes = st.sampled_from(["nosuch", "", str(hostile.root / "binary.toml"), str(hostile.root / "fifo.toml"),
                                   str(hostile.root / "missing.toml"), "/dev/zero", str(hostile.root / "folder")])
    return command_line("design", [
        Field(None, st.sampled_from(["full7", "full8"]), st.sampled_from(["quarter2", "nosuch", "", "../x.py"]), True),
        Field("--scheme", schemes, bad_schemes, True),
        Field("road", st.sampled_from([["--preview"], ["--no-preview"], ["--coherence-form"],
                                       ["--coherence-form", "correlated"], None]),
              st.sampled_from([["--preview", "--no-preview"], ["--coherence-form", "psychic"],
                               ["--coherence", "filters"]])),
        Field("--speed", st.sampled_from(["20", "5", "40"]), NUMBERS),
        Field("--class", st.sampled_from(["C", "D"]), st.sampled_from(["Z", ""])),
        Field("--plant", st.sampled_from(["full8", None]), st.sampled_from(["quarter2", "half4", "nosuch"])),
        Field("-o", st.just(str(hostile.root / "gain.json")), st.sampled_from(hostile.outputs)),
    ])


@pytest.mark.slow
def test_fuzz_design(capsys, hostile):
    """The real design on the real models; the margin scan (a 2000-point SVD sweep) is a recorder."""
    import fullcar.design.evaluate as evaluate

    stand_in = {"sigma_min": 1.0, "at_hz": 1.0, "gain_margin": [0.5, float("inf")], "phase_margin_deg": 60.0,
                "at_grid_edge": False}
    with mock.patch.object(evaluate, "margins", lambda loop: dict(stand_in)):
        @settings(max_examples=250, derandomize=True, deadline=None, database=None,
                  suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
        @given(argv=design_argv(hostile))
        def case(argv):
            check_contract(argv, capsys)

        case()


@pytest.mark.slow
def test_fuzz_compare(capsys, hostile):
    """Argument handling and output-folder checks of compare; the comparison itself is a recorder."""
    import fullcar.design.compare as compare

    calls = []

    def recorder(schemes, plant, design_model, **options):
        calls.append(options)
        return SimpleNamespace(rows=[{"case": "passive", "seat a_w Wk [m/s^2]": 0.4}], setup={})

    argv = command_line("compare", [
        Field("--schemes", st.just(["--schemes", "comfort"]), st.just(["--schemes"])),
        Field("--variants", st.just(["--variants", "preview"]), st.just(["--variants", "psychic"])),
        Field("--speed", st.sampled_from(["20"]), NUMBERS),
        Field("--time-domain", st.sampled_from(["0", "10"]), NUMBERS),
        Field("--plant", st.sampled_from(["full8"]), st.sampled_from(["nosuch", ""])),
        Field("-o", st.just(str(hostile.root / "cmp")), st.sampled_from(hostile.outputs)),
    ])
    with mock.patch.object(compare, "compare", recorder), \
            mock.patch.object(compare, "write_comparison", lambda table, out: []):
        @CLI_CASES
        @given(argv=argv)
        def case(argv):
            check_contract(argv, capsys)

        case()
    assert calls, "no generated case was valid"


API_CASES = settings(max_examples=150, derandomize=True, deadline=None, database=None,
                     suppress_health_check=[HealthCheck.too_slow])

ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-10**400, 10**400),
    st.sampled_from([0, 1, -1, 1e-320, 1e308, 10**400, -10**309, True, None, "20", "", [1.0, 2.0], {"a": 1}, (0.01, 2.0), b"\x00",
                     np.float64("nan"), np.int64(3), complex(1, 1)]),
    st.text(max_size=5),
)
POSITIONS = default_parameters("full8")


def answers_clearly(call):
    """Run ``call``; a FullcarError is a clear answer. Returns the result or None."""
    try:
        return call()
    except FullcarError as exc:
        assert isinstance(exc, (ValueError, TypeError, OSError)), type(exc).__mro__
        assert str(exc) and "\n" not in str(exc).split(":", 1)[0]
        return None


def all_finite(array) -> bool:
    return bool(np.isfinite(np.asarray(array, dtype=complex)).all())


@API_CASES
@given(gd0=ANY, waviness=ANY, band=st.one_of(ANY, st.tuples(ANY, ANY)), n0=ANY)
def test_road_spectrum(gd0, waviness, band, n0):
    spectrum = answers_clearly(lambda: road.RoadSpectrum(gd0, waviness, band, n0))
    if spectrum is not None:
        assert math.isfinite(spectrum.variance()) and spectrum.variance() > 0
        assert all_finite(spectrum.spatial_psd(np.geomspace(*spectrum.band, 5)))


@API_CASES
@given(speed=ANY, length=st.one_of(ANY, st.floats(0.0, 30.0)), dx=st.one_of(ANY, st.floats(0.02, 0.2)),
       seed=ANY, coherence=st.sampled_from(["isotropic", "none", "identical", "x", 3]),
       method=st.sampled_from(["ifft", "harmonic", None]), n_harmonics=st.one_of(ANY, st.integers(1, 50)))
def test_wheel_inputs(speed, length, dx, seed, coherence, method, n_harmonics):
    spectrum = road.RoadSpectrum.from_class("C")
    positions = default_parameters("full8")
    from fullcar.generated import full8

    profile = answers_clearly(lambda: road.wheel_inputs(spectrum, full8.road_input_positions(positions), speed, length,
                                                        dx=dx, coherence=coherence, method=method,
                                                        n_harmonics=n_harmonics, seed=seed))
    if profile is not None:
        assert all_finite(profile.inputs) and all_finite(profile.time)


@API_CASES
@given(height=ANY, length=ANY, speed=ANY, start=ANY, side=st.sampled_from(["both", "left", "right", "up", None]),
       down=ANY, kind=st.sampled_from(["step", "ramp", "bump"]))
def test_road_events(height, length, speed, start, side, down, kind):
    from fullcar.generated import full8

    positions = full8.road_input_positions(POSITIONS)
    make = {"step": lambda: road.step(height, positions, speed, start, side, down),
            "ramp": lambda: road.ramp(height, length, positions, speed, start, side, down),
            "bump": lambda: road.bump(height, length, positions, speed, start, side, down)}[kind]
    event = answers_clearly(make)
    if event is not None:
        assert all_finite(event.displacement(np.linspace(0.0, 1.0, 11)))


@API_CASES
@given(delay=ANY, order=ANY)
def test_pade_delay(delay, order):
    block = answers_clearly(lambda: road.pade_delay(delay, order))
    if block is not None:
        assert all_finite(block.A)


@API_CASES
@given(name=st.sampled_from(["m1", "k2", "c2", "L1", "bogus"]), value=ANY)
def test_with_values(name, value):
    params = answers_clearly(lambda: default_parameters("full8").with_values({name: value}))
    if params is not None:
        assert math.isfinite(params[name])


@settings(max_examples=150, derandomize=True, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(model=st.sampled_from(["full8", "quarter2", "nosuch", 3, None]),
       params=st.one_of(ANY, st.none(), st.builds(lambda changes: {**default_parameters("quarter2"), **changes},
                                                  st.dictionaries(st.sampled_from(["m_s", "k_s", "c_s", "x"]), ANY,
                                                                  max_size=2))),
       seat=st.sampled_from(["drop", "lump", "keep", 1]),
       scale=st.sampled_from([1.0, 1e-150, 1e150, 1e-300, 1e300]))
def test_vehicle_and_modes(model, params, seat, scale):
    if params is None and model == "quarter2":
        params = {k: v * (scale if k.startswith("k") else 1.0) for k, v in default_parameters("quarter2").items()}
    car = answers_clearly(lambda: Vehicle(model, params, seat=seat))
    if car is not None:
        modes = answers_clearly(car.modes)
        if modes is not None:
            assert all(math.isfinite(m.frequency_hz) and m.frequency_hz > 0 for m in modes)


@API_CASES
@given(name=st.sampled_from(["m_s", "k_s", "c_s", "k_t"]), value=ANY)
def test_vehicle_parameter_values(name, value):
    """One value of a plain mapping replaced by anything: Vehicle's validation answers, and modes too."""
    params = {**default_parameters("quarter2"), name: value}
    car = answers_clearly(lambda: Vehicle("quarter2", params))
    if car is not None:
        modes = answers_clearly(car.modes)
        if modes is not None:
            assert all(math.isfinite(m.frequency_hz) and m.frequency_hz > 0 for m in modes)


@API_CASES
@given(speed=ANY, road_class=ANY, step_height=ANY, n_frequencies=ANY)
def test_paper_setup(speed, road_class, step_height, n_frequencies):
    from fullcar.paper.reproduce import PaperSetup

    answers_clearly(lambda: PaperSetup(speed=speed, road_class=road_class, step_height=step_height,
                                       n_frequencies=n_frequencies))


@API_CASES
@given(fmt=ANY, output=st.sampled_from([None, 3, ""]), model=st.sampled_from(["quarter2", "nosuch", 5]))
def test_export_matrices(fmt, output, model):
    from fullcar.export import export_matrices

    text = answers_clearly(lambda: export_matrices(model, None, fmt, output))
    if text is not None:
        assert "NaN" not in text and "Infinity" not in text


@API_CASES
@given(weights=st.one_of(ANY, st.dictionaries(st.one_of(st.sampled_from(["y5_ddot", "u1_force"]), st.text(max_size=3)),
                                              ANY, max_size=3)))
def test_weights_mapping(weights):
    from fullcar.validation import weights_mapping

    checked = answers_clearly(lambda: weights_mapping("output_weights", weights, ("y5_ddot", "u1_force")))
    if checked is not None:
        assert all(0 <= w <= 1e30 for w in checked.values())


@pytest.mark.parametrize("text", ["", "a\0b", "/dev/zero", "/nonexistent/x.toml"])
def test_parameters_from_file_paths(text):
    from fullcar.parameters import parameters_from_file

    answers_clearly(lambda: parameters_from_file(text, "full8"))


def _spectrum_entries():
    """Every public function that takes a spectrum, called with ``spectrum`` and otherwise valid arguments."""
    from fullcar.analysis import covariance_rms, road_response, simulate_road
    from fullcar.analysis.batch import batch_rms
    from fullcar.analysis.ride import ride
    from fullcar.design import design
    from fullcar.design.compare import compare
    from fullcar.design.evaluate import evaluate

    car, full7 = Vehicle("quarter2"), Vehicle("full7")
    wheels = car.road_input_positions()
    return {
        "road_rate_model": lambda s: road.road_rate_model(s, wheels, 20.0),
        "road_model": lambda s: road.road_model(wheels, ["z_0"], "independent", speed=20.0, spectrum=s),
        "white_noise_intensity": lambda s: road.white_noise_intensity(s, 20.0),
        "cross_spectral_matrix": lambda s: road.cross_spectral_matrix(s, wheels, 20.0, [1.0]),
        "synthesize_tracks": lambda s: road.synthesize_tracks(s, 100.0, 0.05),
        "wheel_realisations": lambda s: road.wheel_realisations(s, wheels, 100.0),
        "wheel_inputs": lambda s: road.wheel_inputs(s, wheels, 20.0, 100.0),
        "shaping_filter": lambda s: road.shaping_filter(s, 20.0),
        "shaping_filter_psd_hz": lambda s: road.shaping_filter_psd_hz(s, 20.0, [1.0]),
        "shaping_filter_variance": lambda s: road.shaping_filter_variance(s),
        "integrated_white_noise": lambda s: road.integrated_white_noise(s, 20.0),
        "road_response": lambda s: road_response(car, s, 20.0, [1.0], "z_s"),
        "covariance_rms": lambda s: covariance_rms(car, s, 20.0),
        "batch_rms": lambda s: batch_rms("quarter2", {}, "z_s", spectrum=s, speed=20.0),
        "simulate_road": lambda s: simulate_road(car, s, 20.0, 1.0),
        "ride": lambda s: ride(car, s, 20.0, 10.0),
        "design": lambda s: design(full7, "comfort", spectrum=s),
        "evaluate": lambda s: evaluate({"passive": car}, spectrum=s),
        "compare": lambda s: compare(["comfort"], Vehicle("full8"), full7, spectrum=s),
    }


def _spectrum_error(call, value) -> str:
    """The one spectrum message ``call(value)`` raises: an ArgumentTypeError's, or a line of batch_rms's
    InputError, which lists every argument problem at once."""
    from fullcar.errors import ArgumentTypeError

    with pytest.raises(FullcarError) as error:
        call(value)
    if isinstance(error.value, ArgumentTypeError):
        return str(error.value)
    lines = [line.strip().removeprefix("- ") for line in str(error.value).splitlines()]
    return next(line for line in lines if line.startswith("spectrum:"))


def test_every_function_that_takes_a_spectrum_refuses_anything_else_with_one_message():
    entries = _spectrum_entries()

    @settings(max_examples=20, derandomize=True, deadline=None, database=None)
    @given(value=ANY.filter(lambda v: v is not None), entry=st.sampled_from(sorted(entries)))
    def case(value, entry):
        assert _spectrum_error(entries[entry], value).startswith(
            f"spectrum: expected a RoadSpectrum, e.g. RoadSpectrum.from_class('C'), got {type(value).__name__}"), entry

    case()
    for entry, call in entries.items():  # a class letter, the likeliest slip, at every entry
        assert _spectrum_error(call, "C") == ("spectrum: expected a RoadSpectrum, e.g. RoadSpectrum.from_class('C'), "
                                              "got str 'C'"), entry


@pytest.mark.parametrize("call", [
    lambda s, p: road.road_rate_model(s, p, 20.0),
    lambda s, p: road.road_model(p, [], "independent", speed=20.0),
    lambda s, p: road.cross_spectral_matrix(s, p, 20.0, [1.0]),
    lambda s, p: road.wheel_realisations(s, p, 100.0),
    lambda s, p: road.wheel_inputs(s, p, 20.0, 100.0),
    lambda s, p: road.step(0.05, p, 20.0),
], ids=["road_rate_model", "road_model", "cross_spectral_matrix", "wheel_realisations", "wheel_inputs", "step"])
def test_no_contact_at_all_is_one_clear_error(call):
    from fullcar.errors import InputError

    with pytest.raises(InputError, match=r"^positions: expected \(x, y\) of at least one contact"):
        call(road.RoadSpectrum.from_class("C"), np.zeros((0, 2)))
