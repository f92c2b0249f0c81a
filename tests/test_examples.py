"""Every script in examples/ runs as a user would run it and prints what its docstring promises.

The scripts run at once, each in its own interpreter (subprocess, with a
timeout), from the repository root; each test then checks that script's
output against an independent expectation named in its docstring.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # the CLI end to end (or a subprocess) in every test

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TIMEOUT = 180  # s per script; they take a few seconds each

# script -> arguments (small sizes for the tests)
RUNS = {
    "edit_geometry.py": [],
    "custom_model.py": [],
    "generated_alone.py": [],
    "design_compare.py": ["--quick"],
    "random_road_comfort.py": ["--quick"],
    "parameter_sweep.py": ["--quick"],
}
# Not run here: the study behind docs/control.md takes about a minute.
NOT_RUN = {"control_study.py", "estimation_study.py", "limits_study.py"}  # minutes each; their numbers are in docs/control.md and docs/limits.md


@pytest.fixture(scope="module")
def outputs() -> dict[str, subprocess.CompletedProcess]:
    """Start every script at once, then collect each one's result."""
    env = os.environ | {"OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    running = {name: subprocess.Popen([sys.executable, str(EXAMPLES / name), *args], cwd=ROOT, env=env, text=True,
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE)
               for name, args in RUNS.items()}
    results = {}
    for name, process in running.items():
        try:
            stdout, stderr = process.communicate(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            process.kill()
            stdout, stderr = process.communicate()
            stderr += f"\n(killed after {TIMEOUT} s)"
        results[name] = subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)
    return results


def run(outputs, name: str) -> str:
    result = outputs[name]
    assert result.returncode == 0, f"examples/{name} failed:\n{result.stderr[-3000:]}"
    return result.stdout


def numbers(line: str) -> list[float]:
    """The decimal numbers (with a point) in ``line``, in order."""
    return [float(x) for x in re.findall(r"-?\d+\.\d+(?:e[-+]?\d+)?", line)]


def cells(line: str) -> list[str]:
    """The columns of a table row: fields separated by two or more spaces."""
    return re.split(r"\s{2,}", line.strip())


def test_every_example_script_is_run_here():
    """A new script in examples/ must be added to RUNS (or, if it is slow, to NOT_RUN)."""
    assert {p.name for p in EXAMPLES.glob("*.py")} == set(RUNS) | NOT_RUN


def test_every_example_documents_how_to_run_it():
    for name in RUNS:
        text = (EXAMPLES / name).read_text(encoding="utf-8")
        assert text.startswith('"""') and f"python examples/{name}" in text, name


def test_edit_geometry_regenerates_a_model_whose_seat_moved(outputs):
    """Moving the seat mount changes the seat's response (the regenerated module was
    really re-imported), while the comfort stays of the same order."""
    out = run(outputs, "edit_geometry.py")
    behind = numbers(next(line for line in out.splitlines() if line.startswith("behind")))
    ahead = numbers(next(line for line in out.splitlines() if line.startswith("ahead")))
    assert behind != ahead
    assert all(0.05 < a < 5.0 for a in behind + ahead)


def test_custom_model_has_three_modes_and_returns_to_rest(outputs):
    """The 3-DOF spec written by the script has three underdamped modes, the wheel hop's
    undamped frequency is the closed form sqrt((k_s + k_t)/m_wheel)/2π (a wheel between a
    body at rest and the road); road_response's seat RMS equals the one computed by hand
    from the generated matrices; after a step the travel decays toward its static value 0."""
    out = run(outputs, "custom_model.py")
    assert out.startswith("quarter3: coordinates z_seat, z_body, z_wheel")
    table = out.split("-----\n")[1].split("\n\n")[0].splitlines()
    modes = {cells(line)[0]: [float(x) for x in cells(line)[2:]] for line in table}
    assert len(modes) == 3 and all(0 < zeta < 1 for _, _, zeta, _, _ in modes.values())
    hop = next(values for name, values in modes.items() if name.startswith("wheel hop"))
    assert hop[4] == pytest.approx(((1.7e4 + 1.8e5) / 35.0) ** 0.5 / (2 * math.pi), rel=0.01)
    road = next(line for line in out.splitlines() if line.startswith("ISO 8608"))
    rms, by_hand = numbers(road)[:2]
    assert rms == by_hand and rms > 0
    step = next(line for line in out.splitlines() if line.startswith("5 cm step"))
    peak_travel, final_travel = numbers(step)[1], numbers(step)[-1]
    assert abs(final_travel) < 0.05 * peak_travel


def test_generated_module_alone_loads_neither_fullcar_nor_sympy(outputs):
    """The copied full8.py runs with fullcar and SymPy blocked; its heave stiffness term
    A[y5_dot, y5] = −(k2 + k4 + k6 + k8 + k9)/m5 scales as 1/m5 across the batch."""
    out = run(outputs, "generated_alone.py")
    assert "A (16, 16), B (16, 4), G (16, 8)" in out
    assert "fullcar or sympy modules loaded: none" in out
    assert "bad input: ValueError: full8: 1 problem(s) in the parameters: k2 = -17000.0 N/m: a stiffness must be > 0" in out
    from fullcar.parameters import default_parameters

    p = default_parameters("full8")
    springs = sum(p[k] for k in ("k2", "k4", "k6", "k8", "k9"))   # every spring on the body
    rows = [[float(x) for x in line.split()] for line in out.splitlines() if re.match(r"^\s+\d+\s+-\d+\.\d+$", line)]
    assert len(rows) == 5
    for mass, term in rows:
        assert term == pytest.approx(-springs / mass, abs=1e-3)


def test_design_compare_controllers_beat_passive_comfort(outputs):
    """Every LQ scheme lowers the seat's weighted acceleration below the passive car's,
    and the road-relative law returns to zero working space after a step (below 1 µm)."""
    out = run(outputs, "design_compare.py")
    table = out.split("\ncase")[1].splitlines()[1:]   # the rows under the comparison's header
    rows = {cells(line)[0]: [float(x) for x in cells(line)[1:]] for line in table if line.strip()}
    assert set(rows) == {"passive", "comfort / independent", "balanced / independent"}
    passive = rows.pop("passive")   # a_w, travel, load/static, force, step final travel, sigma_min
    assert all(values[0] < passive[0] for values in rows.values())
    assert all(abs(values[4]) < 1e-6 for values in rows.values())


def test_random_road_time_domain_comfort_matches_the_spectral_value(outputs):
    """Independent reference: the frequency-domain a_w (exact PSD, weighted_rms) against the
    time-domain a_w (harmonic road, exact discretisation, DFT weighting) of one 15 s record
    (seed 1). They must agree within 10 %: an RMS from T = 15 s of a signal with an effective
    bandwidth B of a few Hz scatters by about 1/sqrt(2BT), 5-8 %."""
    out = run(outputs, "random_road_comfort.py")
    rows = {name: numbers(line) for line in out.splitlines() for name in ("passive", "comfort LQ")
            if line.startswith(name)}
    assert set(rows) == {"passive", "comfort LQ"}
    for a_w, mtvv, vdv, crest, spectral in rows.values():
        assert a_w == pytest.approx(spectral, rel=0.10)
        assert mtvv >= a_w and crest > 1.0
    assert rows["comfort LQ"][0] < rows["passive"][0]


def test_parameter_sweep_softer_springs_ride_better(outputs):
    """Over 60–140 % suspension stiffness the seat's a_w rises with stiffness (softer springs
    isolate better, the body mode's frequency rising as sqrt(k)), and the default car's row
    (scale 1.0) is the passive row of docs/control.md: a_w 0.4116 m/s², tyre load 0.1745."""
    out = run(outputs, "parameter_sweep.py")
    rows = [[float(x) for x in cells(line)] for line in out.splitlines() if re.match(r"^\s+\d\.\d\s", line)]
    # columns: scale, k2, seat rms, a_w, travel, load/static
    assert [r[0] for r in rows] == [0.6, 1.0, 1.4]
    assert [r[1] for r in rows] == [0.6 * 17000, 17000, 1.4 * 17000]
    a_w = [r[3] for r in rows]
    assert a_w == sorted(a_w) and a_w[0] < a_w[-1]
    assert rows[1][3] == pytest.approx(0.4116, abs=5e-5) and rows[1][5] == pytest.approx(0.1745, abs=5e-5)
