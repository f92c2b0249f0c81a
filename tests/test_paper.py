"""The paper pipeline runs end to end and shows what the paper claims where physics agrees.

Claims checked (Li & Chen 2002, sect. 4-5): the LQ controller designed on the
7-DOF model, applied road-relative to the 8-DOF car, reduces body and seat
acceleration on the random road (Fig. 4) and damps the step response quickly
(Fig. 5); the front-to-rear delay changes the pitch response (Fig. 2);
preview of the wheelbase delay in the law helps (5c), coherence in the law
does not (5b). Reference for the numbers themselves: the modules tested
elsewhere (response, design, simulate).
"""

import json

import numpy as np
import pytest

from fullcar.paper import PaperSetup, reproduce


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    return reproduce(PaperSetup(n_frequencies=300, step_duration=2.0, step_dt=0.002), out_dir=out), out


def test_files_are_written(results):
    res, out = results
    names = {p.name for p in res.files}
    assert {"fig2_model_comparison.png", "fig4_active_passive_psd.png", "fig5_step_response.png",
            "schemes.csv", "psd.csv", "summary.json", "control_laws.csv"} <= names
    data = json.loads((out / "summary.json").read_text())
    assert data["setup"]["speed"] == 20.0 and len(data["table"]) == 1 + len(res.active_psd)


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
        active = np.abs(res.active_step[res.setup.scheme].output(name)[late]).max()
        passive = np.abs(res.passive_step.output(name)[late]).max()
        assert active < 0.3 * passive, name


def test_wheelbase_delay_matters_for_pitch(results):
    res, _ = results
    full = res.fig2["8-DOF: seat, coherence, delay"].rms()["y7_ddot"]
    no_delay = res.fig2["8-DOF without front/rear delay"].rms()["y7_ddot"]
    assert abs(no_delay / full - 1) > 0.1


def test_summary_names_the_setup(results):
    res, _ = results
    text = res.summary()
    assert "ISO 8608 class C" in text and "20 m/s" in text and "li-chen" in text and "road-relative" in text


def test_absolute_law_holds_an_offset_in_the_step_and_the_road_relative_law_does_not(results):
    res, _ = results
    relative = res.active_step[res.setup.scheme].output("suspension1_travel")[-1]
    absolute = res.active_step[res.absolute_case].output("suspension1_travel")[-1]
    # 2 s after the step the road-relative car is still settling; the exact zero offset is test_design's.
    assert abs(absolute) > 0.01 and abs(relative) < 0.02 * abs(absolute)


def test_preview_helps_and_coherence_in_the_law_does_not(results):
    """Conclusions 5c and 5b, measured on the 8-DOF car with the exact delay and isotropic coherence."""
    res, _ = results
    key = "seat a_w Wk [m/s^2]"
    none, preview = res.control_laws.row("no road knowledge")[key], res.control_laws.row("wheelbase preview")[key]
    correlated = res.control_laws.row("preview + coherence (correlated noise)")[key]
    filters = res.control_laws.row("preview + coherence (common/difference filters)")[key]
    assert preview < 0.95 * none
    assert correlated == pytest.approx(preview, rel=1e-9)
    assert filters > 0.98 * preview


@pytest.mark.parametrize("field, value, message", [
    ("speed", -1.0, "speed: must be > 0"),
    ("scheme", "fast", "scheme: must be one of"),
    ("f_max", 0.05, "f_max: must exceed f_min"),
])
def test_bad_setup_is_refused(field, value, message):
    from fullcar.errors import InputError

    with pytest.raises(InputError, match=message):
        PaperSetup(**{field: value})
