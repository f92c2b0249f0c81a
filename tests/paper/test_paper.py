"""The paper pipeline runs end to end; its report's numbers and verdicts follow from its own CSVs.

Claims checked (Li & Chen 2002, sect. 4-5): the LQ controller designed on the
7-DOF model, applied road-relative to the 8-DOF car, reduces body and seat
acceleration on the random road (Fig. 4) and damps the step response quickly
(Fig. 5); the front-to-rear delay changes the pitch response (Fig. 2);
preview of the wheelbase delay in the law helps (5c), coherence in the law
does not (5b). Reference for the numbers themselves: the modules tested
elsewhere (response, design, simulate); here the report is checked against
results.csv and claims.csv, re-evaluating every rule independently.
"""

import csv
import json
import re

import numpy as np
import pytest

from fullcar.paper.reproduce import FIG2_MODELS, PaperSetup, reproduce
from paper_support import FINDINGS, QUICK, read_csv as _csv

FILES = {f"{stem}.{ext}" for stem in ("fig2_model_comparison", "fig4_active_passive_psd", "fig5_step_response",
                                      "fig_control_laws", "fig_limits_step") for ext in ("png", "svg")} | {
    "schemes.csv", "psd.csv", "fig2.csv", "step.csv", "control_laws.csv", "control_laws_psd.csv", "estimation_cost.csv",
    "results.csv", "claims.csv", "report.md", "summary.json", "limits_step.csv"}


@pytest.fixture(scope="module")
def results(paper_run):
    return paper_run


def test_every_figure_csv_and_the_report_are_written(results):
    res, out = results
    assert {p.name for p in res.files} == FILES
    assert all((out / name).stat().st_size > 0 for name in FILES)
    data = json.loads((out / "summary.json").read_text())
    assert data["setup"]["speed"] == 20.0 and len(data["table"]) == 1 + len(res.active_psd)
    assert {c["id"]: c["verdict"] for c in data["claims"]} == {c.id: c.verdict for c in res.claims}


def test_fig2_has_every_model_and_both_readings_of_no_delay(results):
    res, out = results
    assert list(res.fig2) == [label for label, *_ in FIG2_MODELS]
    header = next(csv.reader(open(out / "fig2.csv", encoding="utf-8")))
    for label, *_ in FIG2_MODELS:
        assert any(h.startswith(label + " |") for h in header), label
    assert "pitch" not in " ".join(res.fig2["quarter car (2-DOF)"].outputs)  # the quarter car has none


def test_every_number_in_the_report_equals_the_csvs_at_the_printed_precision(results):
    """Value tables quote results.csv (case, signal, statistic); condition tables quote claims.csv."""
    _, out = results
    values = {(r["case"], r["signal"], r["statistic"]): float(r["value"]) for r in _csv(out / "results.csv")}
    measured = {}
    for r in _csv(out / "claims.csv"):
        if r["measured"] and (r["speed [m/s]"], r["road class"]) == ("20", "C"):
            measured.setdefault(r["claim"], []).append(float(r["measured"]))
    report = (out / "report.md").read_text(encoding="utf-8")
    quoted = 0
    for case, signal, statistic, value, _unit in re.findall(r"^\| (.+?) \| (.+?) \| (.+?) \| (\S+) \| (\S*) \| .+ \|$",
                                                           report, flags=re.M):
        if (case, signal, statistic) in values:
            assert value == f"{values[(case, signal, statistic)]:.4g}", (case, signal, statistic)
            quoted += 1
    assert quoted >= 60
    for claim, block in re.findall(r"^## Claim (\S+) .*?\n(.*?)(?=^## |\Z)", report, flags=re.M | re.S):
        shown = [float(m) for m in re.findall(r"^\| .+? \| .+? \| (\S+) \| (?:yes|no) \| .+? \|$", block,
                                              flags=re.M)]
        assert [f"{v:.4g}" for v in shown] == [f"{v:.4g}" for v in measured.get(claim, [])], claim


def test_a_second_run_gives_byte_identical_csvs_json_report_and_svgs(results, tmp_path):
    """Every CSV, JSON, Markdown and SVG file (five figures) is a pure function of the inputs (PNG files may differ)."""
    _, out = results
    reproduce(QUICK, out_dir=tmp_path, findings=FINDINGS)
    compared = [name for name in sorted(FILES) if name.endswith((".csv", ".json", ".md", ".svg"))]
    assert len(compared) == 17
    for name in compared:
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def test_active_control_reduces_body_and_seat_acceleration(results):
    res, _ = results
    passive = res.passive_psd.rms()
    for scheme in ("comfort", "li-chen"):
        active = res.active_psd[scheme].rms()
        assert active["y5_ddot"] < 0.7 * passive["y5_ddot"]
        assert active["y8_ddot"] < 0.7 * passive["y8_ddot"]


def test_step_response_is_damped_quickly_by_the_controller(results):
    res, _ = results
    t = res.passive_step.time
    late = t > 1.2
    for name in ("y5_ddot", "y8_ddot"):
        active = np.abs(res.active_step[res.setup.scheme].of(name)[late]).max()
        passive = np.abs(res.passive_step.of(name)[late]).max()
        assert active < 0.3 * passive, name


def test_absolute_law_holds_an_offset_in_the_step_and_the_road_relative_law_does_not(results):
    res, _ = results
    relative = res.active_step[res.setup.scheme].of("suspension1_travel")[-1]
    absolute = res.active_step[res.absolute_case].of("suspension1_travel")[-1]
    # The exact zero offset is test_design's; here the window's end against the absolute law's offset.
    assert abs(absolute) > 0.01 and abs(relative) < 0.02 * abs(absolute)


def test_summary_names_the_setup(results):
    res, _ = results
    text = res.summary()
    assert "ISO 8608 class C" in text and "20 m/s" in text and "li-chen" in text and "road-relative" in text


@pytest.mark.parametrize("field, value, message", [
    ("speed", -1.0, "speed"),
    ("scheme", "fast", "scheme: must be one of"),
    ("f_max", 0.05, "f_max: must exceed f_min"),
    ("f_max", 0.1, "misses the frequency grid"),
])
def test_bad_setup_is_refused(field, value, message):
    from fullcar.errors import InputError

    extra = {"f_min": 0.1} if message.startswith("f_max") else {}
    with pytest.raises(InputError, match=message):
        PaperSetup(**{field: value}, **extra)


def test_the_rms_band_is_the_road_bands_image_exactly(results):
    """The grid runs from n1*v to n2*v (ISO 8608's 0.011-2.83 cycles/m at 20 m/s: 0.22-56.6 Hz), not to 50 Hz."""
    res, _ = results
    assert res.frequency[0] == pytest.approx(0.011 * 20.0, rel=1e-12)
    assert res.frequency[-1] == pytest.approx(2.83 * 20.0, rel=1e-12)


def test_verdicts_are_the_ones_docs_paper_reproduction_reports(results):
    """The physics behind docs/paper-reproduction.md at the headline: the delay matters (passive and in the law),
    coherence in the law does not; the seat changes neither the body's pitch nor the occupant's a_w by a tenth;
    pitch is not greatly suppressed; the law uses more working space in the step; designing on the 8-DOF car
    gains nothing."""
    _, out = results
    verdicts = {r["claim"]: r["verdict"] for r in _csv(out / "claims.csv")
                if (r["speed [m/s]"], r["road class"]) == ("20", "C")}
    assert verdicts == {"2.3a": "contradicted", "2.3b": "supported", "4.1": "contradicted", "4.2a": "contradicted",
                        "4.2b": "contradicted", "5a": "contradicted", "5b": "supported", "5c": "supported",
                        "5d": "not testable as stated", "5e": "contradicted"}


def test_every_table_says_which_road_model_each_design_used(results):
    """The claims' value tables, the schemes and the comfort table name each design's road model; the paper's
    scheme knows no road, the shipped preview schemes and the preview laws do."""
    res, out = results
    report = (out / "report.md").read_text(encoding="utf-8")
    assert report.count("| road model in the design |") >= 2 + len(res.claims)
    assert "| li-chen | body pitch acceleration | rms | " in report
    assert re.search(r"^\| li-chen \| body pitch acceleration \| rms \| \S+ \| rad/s\^2 \| independent \|$", report, re.M)
    assert re.search(r"^\| balanced \| preview \| ", report, re.M)
    assert re.search(r"^\| law: wheelbase preview \| seat acceleration \| a_w Wk \| \S+ \| m/s\^2 \| preview \|$",
                     report, re.M)


def test_results_csv_names_each_number_once(results):
    _, out = results
    keys = [(r["case"], r["signal"], r["statistic"]) for r in _csv(out / "results.csv")]
    assert len(keys) == len(set(keys))


def test_the_report_explains_what_the_paper_leaves_unstated_and_every_odd_label(results):
    from fullcar.parameters import default_car

    _, out = results
    report = (out / "report.md").read_text(encoding="utf-8")
    unstated = report.split("## What the paper leaves unstated", 1)[1].split("\n## ", 1)[0]
    assert "no vehicle data" in unstated
    for entry in default_car().entries():
        assert f"| {entry.name} | {entry.value:g} | {entry.unit} | {entry.source} |" in unstated
    errata = report.split("## Errata", 1)[1].split("\n## ", 1)[0]
    assert "| text | y2 | text-definition |" in errata and "| 0 |" not in errata
    glossary = report.split("## How to read the tables", 1)[1]
    for label in ("fig2: <model>", "law: <road model>", "effect: <car>", "a_w Wk", "sigma_min(I+L)", "equation 0",
                  "step settling"):
        assert f"| {label} |" in glossary


def test_the_report_states_the_steps_lift_off_and_shows_the_run_with_limits(results):
    """The li-chen step's linear tyre load falls below 0 N (lift-off); the run with limits never does."""
    res, out = results
    text = (out / "report.md").read_text(encoding="utf-8")
    section = text[text.index("## Limits: the step"):]
    linear = next(line for line in section.splitlines() if line.startswith("| li-chen | linear |"))
    limited = next(line for line in section.splitlines() if line.startswith("| li-chen | with limits |"))
    assert float(linear.split("|")[3]) < 0 and linear.split("|")[5].strip() == "yes"
    assert float(limited.split("|")[3]) == 0.0 and float(limited.split("|")[6]) > 0
    header = (out / "limits_step.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header.startswith("time [s],linear | tyre1_load total [N]")
