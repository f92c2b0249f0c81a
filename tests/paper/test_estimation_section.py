"""The control-law section's LQG rows are estimation_cost's numbers, in results.csv, estimation_cost.csv and report.md.

Reference: a direct call of fullcar.design.estimation_cost.estimation_cost with the arguments the issue states
(the 7-DOF design model with the seat lumped, the 8-DOF plant, the production sensor set, 1 kHz), made here
and not through the paper package; the paper computes its rows in the robustness child process.
"""

import math

import pytest

from fullcar.design.estimation_cost import estimation_cost
from fullcar.paper.claims import number
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle
from paper_support import QUICK, read_csv

CASES = ["full-state LQ", "LQG (production)", "LQG (production) at 1000 Hz"]
# report.md's columns, in order, and the estimation_cost key each shows.
COLUMNS = ["comfort rms [m/s^2]", "pitch rms [rad/s^2]", "travel rms max [m]", "tyre load rms / static max [-]",
           "comfort rms / LQ [-]", "travel rms max / LQ [-]", "tyre load rms / static max / LQ [-]",
           "sigma_min(I+L) [-]"]
# results.csv's (signal, statistic) for each estimation_cost key.
RESULTS_KEYS = {("seat acceleration", "covariance rms"): "comfort rms [m/s^2]",
                ("body pitch acceleration", "covariance rms"): "pitch rms [rad/s^2]",
                ("working space", "largest covariance rms"): "travel rms max [m]",
                ("dynamic tyre load / static load", "largest covariance rms"): "tyre load rms / static max [-]",
                ("seat acceleration", "covariance rms / full-state LQ"): "comfort rms / LQ [-]",
                ("working space", "largest covariance rms / full-state LQ"): "travel rms max / LQ [-]",
                ("dynamic tyre load / static load", "largest covariance rms / full-state LQ"):
                    "tyre load rms / static max / LQ [-]",
                ("loop at the actuators", "sigma_min(I+L)"): "sigma_min(I+L) [-]"}


@pytest.fixture(scope="module")
def direct():
    rows = estimation_cost(Vehicle("full7", seat=QUICK.seat_rule), [QUICK.scheme, "balanced"], "production",
                           plant=Vehicle("full8"), rate=1000,
                           spectrum=RoadSpectrum.from_class(QUICK.road_class), speed=QUICK.speed)
    return {(r["scheme"], r["case"]): r for r in rows}


def test_the_section_covers_li_chen_and_a_preview_scheme_in_all_three_cases(paper_run, direct):
    res, _ = paper_run
    assert [(r["scheme"], r["case"]) for r in res.estimation] == [(s, c) for s in ("li-chen", "balanced")
                                                                  for c in CASES]
    assert res.designs["balanced"].road_model.variant == "preview"
    assert set(direct) == {(r["scheme"], r["case"]) for r in res.estimation}


def test_report_rows_equal_a_direct_estimation_cost_call(paper_run, direct):
    _, out = paper_run
    report = (out / "report.md").read_text(encoding="utf-8")
    section = report.split("## What estimation costs", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 2 + len(COLUMNS) and cells[1] in CASES:
            rows[(cells[0].split(" (")[0], cells[1])] = cells[2:]
    assert set(rows) == set(direct)
    for key, expected in direct.items():
        shown = ["—" if math.isnan(expected[c]) else number(expected[c]) for c in COLUMNS]
        assert rows[key] == shown, key
    # The sampled loop is not an LTI loop: no sigma_min stated, for it only.
    assert [k for k, v in rows.items() if v[-1] == "—"] == [(s, CASES[2]) for s in ("li-chen", "balanced")]


def test_results_csv_and_estimation_cost_csv_hold_the_direct_numbers(paper_run, direct):
    _, out = paper_run
    results = {(r["case"], r["signal"], r["statistic"]): float(r["value"]) for r in read_csv(out / "results.csv")}
    ours = {k: v for k, v in results.items() if k[0].startswith("estimation: ")}
    assert len(ours) == 6 * 7 + 4 * 1  # seven numbers per case, sigma_min for the four continuous loops
    for (case, signal, statistic), value in ours.items():
        scheme, label = case.removeprefix("estimation: ").split(": ", 1)
        column = RESULTS_KEYS[(signal, statistic)]
        assert value == pytest.approx(direct[(scheme, label)][column], rel=1e-9), (case, signal, statistic)
    for r in read_csv(out / "estimation_cost.csv"):
        for column in COLUMNS:
            expected = direct[(r["scheme"], r["case"])][column]
            assert (math.isnan(expected) and r[column] == "nan") or \
                float(r[column]) == pytest.approx(expected, rel=1e-5), (r["scheme"], r["case"], column)
