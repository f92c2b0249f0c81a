"""LQ design on road-relative states with road models, checked against independent references.

References: the scalar Riccati closed form (ẋ = u, J = ∫ q x² + r u²: S = √(qr),
K = √(q/r)); SciPy's ``solve_continuous_are`` on augmented matrices assembled
here by hand; optimality (the LQ cost from an initial state is xᵀSx, and any
other stabilising gain costs more); the LQ return-difference inequality
σ_min(I + L) ≥ 1 for R = rI; python-control's ``stability_margins`` (the SISO
stability margin min |1 + L|). The road models themselves are tested with the
road (tests/road/test_road_statespace.py).
"""

import math

import numpy as np
import pytest
from scipy import linalg

from fullcar.design import (Scheme, design, kinematic_map, load_controller, load_scheme, scheme_names,
                            static_road_response)
from fullcar.design.evaluate import final_values, margins
from fullcar.design.lqr import solve_lqr
from fullcar.errors import InputError
from fullcar.road import road_model
from fullcar.vehicle import Vehicle

SEVEN = Vehicle("full7", seat="lump")
EIGHT = Vehicle("full8")


def test_scalar_riccati_closed_form():
    for q, r in [(1.0, 1.0), (4.0, 0.25), (10.0, 3.0)]:
        K, S, _ = solve_lqr(np.zeros((1, 1)), np.ones((1, 1)), q * np.eye(1), r * np.eye(1), np.zeros((1, 1)))
        assert S[0, 0] == pytest.approx(math.sqrt(q * r)) and K[0, 0] == pytest.approx(math.sqrt(q / r))


def _cost(A, B, Q, R, N, K, x0):
    """∫ xᵀQx + 2xᵀNu + uᵀRu with u = −Kx from x0: x0ᵀ P x0, P from a Lyapunov equation."""
    Acl = A - B @ K
    M = Q - N @ K - K.T @ N.T + K.T @ R @ K
    return float(x0 @ linalg.solve_continuous_lyapunov(Acl.T, -M) @ x0)


def _weighted(car, weights: dict, r: float):
    """The design with weights q (1/unit²) on outputs and r (1/N²) on every actuator: Bryson references q^(-1/2)."""
    return design(car, Scheme("lq", {name: q ** -0.5 for name, q in weights.items()}, r ** -0.5))


def test_design_is_optimal_for_its_output_weighted_cost():
    car = Vehicle("quarter2")
    weights = {"z_s_ddot": 1.0, "suspension_travel": 1e3, "tyre_deflection": 1e4}
    controller = _weighted(car, weights, 1e-6)
    A, B, _ = car.state_space()
    _, C, D, _ = car.output_rows(list(weights))
    W = np.diag(list(weights.values()))
    Q, N, R = C.T @ W @ C, C.T @ W @ D, 1e-6 * np.eye(1) + D.T @ W @ D
    x0 = np.array([0.01, 0.0, 0.1, -0.2])
    best = _cost(A, B, Q, R, N, controller.gain, x0)
    assert best == pytest.approx(x0 @ controller.riccati @ x0, rel=1e-8)
    rng = np.random.default_rng(0)
    for _ in range(5):
        other = controller.gain * (1 + 0.2 * rng.normal(size=controller.gain.shape))
        if np.linalg.eigvals(A - B @ other).real.max() < 0:
            assert _cost(A, B, Q, R, N, other, x0) > best


def _hand_assembled(vehicle, scheme, variant, coherence_form="filters", order=8, speed=20.0):
    """The augmented design matrices written out independently of fullcar.design.synthesis."""
    A, B, G = vehicle.state_space()
    M, Cd, Kq, F, K_r, C_r = vehicle.second_order()
    n = Kq.shape[0]
    nr = K_r.shape[1]
    X = np.vstack([np.linalg.solve(Kq, K_r), np.zeros((n, nr))])
    Gv = np.vstack([np.zeros((n, nr)), np.linalg.solve(M, C_r)])
    rm = road_model(vehicle.road_input_positions(), vehicle.road_inputs[:nr], variant, speed=speed, pade_order=order,
                    coherence_form=coherence_form)
    T = scheme.time_constant
    m = B.shape[1]
    nz = rm.A.shape[0]
    Abar = linalg.block_diag(A, -np.eye(m) / T, rm.A)
    Abar[: 2 * n, 2 * n:2 * n + m] = B
    Abar[: 2 * n, 2 * n + m:] = (Gv - X) @ rm.C
    Bbar = np.vstack([np.zeros((2 * n, m)), np.eye(m) / T, np.zeros((nz, m))])
    weights = scheme.output_weights(list(vehicle.outputs))
    _, C, D, _ = vehicle.output_rows(list(weights))
    Cz = np.hstack([C, D, np.zeros((len(weights), nz))])
    Q = Cz.T @ np.diag(list(weights.values())) @ Cz
    R = np.diag([1 / scheme.input_reference**2] * m)
    return Abar, Bbar, (Q + Q.T) / 2, R


@pytest.mark.parametrize("variant, form", [("independent", "filters"), ("preview", "filters"),
                                           ("preview+coherence", "filters"), ("preview+coherence", "correlated")])
def test_gain_equals_scipy_riccati_on_hand_assembled_augmented_matrices(variant, form):
    scheme = load_scheme("balanced")
    controller = design(SEVEN, scheme, variant=variant, coherence_form=form)
    A, B, Q, R = _hand_assembled(SEVEN, scheme, variant, form)
    S = linalg.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ S)
    assert controller.gain.shape == K.shape
    assert np.allclose(controller.gain, K, rtol=1e-7, atol=1e-7 * np.abs(K).max())


def test_preview_and_coherence_leave_the_feedback_on_vehicle_states_unchanged():
    """The road states are not controllable, so the Riccati solution's vehicle block is the one without them."""
    base = design(SEVEN, "comfort", variant="independent").gain
    for variant, form in [("preview", "filters"), ("preview+coherence", "filters")]:
        c = design(SEVEN, "comfort", variant=variant, coherence_form=form)
        assert np.allclose(c.gain[:, :base.shape[1]], base, rtol=1e-7, atol=1e-7 * np.abs(base).max())
        assert np.abs(c.gain[:, base.shape[1]:]).max() > 0


def test_correlated_noise_leaves_the_whole_gain_unchanged():
    """The full-state H2 gain does not depend on the noise covariance (conclusion 5b's reason)."""
    preview = design(SEVEN, "balanced", variant="preview")
    correlated = design(SEVEN, "balanced", variant="preview+coherence", coherence_form="correlated")
    assert correlated.road_model.info["correlation"] > 0.3
    assert np.allclose(preview.gain, correlated.gain, rtol=1e-10, atol=1e-10 * np.abs(preview.gain).max())


def test_kinematic_map_preserves_every_shared_element_extension():
    mp = kinematic_map(SEVEN, EIGHT)
    W7 = SEVEN.module.element_kinematics(SEVEN.params).W
    W8 = EIGHT.module.element_kinematics(EIGHT.params).W
    rows = [EIGHT.module.ELEMENTS.index(e) for e in SEVEN.module.ELEMENTS]
    q8 = np.random.default_rng(2).normal(size=W8.shape[1])
    assert np.allclose(W7 @ mp.P @ q8, W8[rows] @ q8, atol=1e-14)
    # The lumped model's heave is the body's at the combined centre of mass, x_c = −m8·L4/(m5 + m8).
    p = EIGHT.params
    x_c = -p["m8"] * p["L4"] / (p["m5"] + p["m8"])
    heave, pitch = EIGHT.module.COORDINATES.index("y5"), EIGHT.module.COORDINATES.index("y7")
    row = SEVEN.module.COORDINATES.index("y5")
    assert mp.P[row, heave] == pytest.approx(1.0) and mp.P[row, pitch] == pytest.approx(-x_c)
    # The static road response maps onto the design model's: zero offset carries over.
    X7, X8 = static_road_response(SEVEN), static_road_response(EIGHT)
    assert np.allclose(mp.P @ X8[:8], X7[:7], atol=1e-12)


def test_gain_in_deflection_form_equals_the_gain_on_road_relative_states():
    """u = −K_Δ Δ − K_v q̇ on measurable deflections equals u = −K(x − X r) for any state and road."""
    c = design(SEVEN, "balanced")
    K_delta, K_v = c.deflection_form()
    W, E, _, _ = SEVEN.module.element_kinematics(SEVEN.params)
    rng = np.random.default_rng(3)
    q, qd, r = rng.normal(size=7), rng.normal(size=7), rng.normal(size=4)
    e = np.concatenate([q, qd]) - static_road_response(SEVEN) @ r
    assert np.allclose(K_delta @ (W @ q + E @ r) + K_v @ qd, c.vehicle_gain @ e, rtol=1e-9)


@pytest.fixture(scope="module")
def rise_events():
    from fullcar.road import ramp, step

    positions = EIGHT.road_input_positions()
    return {"1 m rise": (ramp(1.0, 50.0, positions, 20.0, start=0.1), 1.0),
            "5 cm step": (step(0.05, positions, 20.0, start=0.1, side="left"), None)}


@pytest.mark.parametrize("event_name", ["1 m rise", "5 cm step"])
def test_road_relative_law_has_no_steady_state_offset_and_the_absolute_law_has(event_name, rise_events):
    from fullcar.analysis.events import road_event_response

    event, _ = rise_events[event_name]
    final_road = event.displacement(np.array([100.0]))[0]
    travel = [f"suspension{i}_travel" for i in range(1, 5)]
    forces = [f"u{i}_force" for i in range(1, 5)]
    t = np.arange(0.0, 30.0, 0.01)
    for scheme in ("li-chen", "balanced"):
        c = design(SEVEN, scheme)
        relative, absolute = c.close(EIGHT), c.close(EIGHT, law="absolute")
        exact = final_values(relative, travel + forces, final_road)
        assert np.abs(exact[:4]).max() < 1e-6 and np.abs(exact[4:]).max() < 1e-3
        end = road_event_response(relative, event, t, outputs=travel + forces).values[-1]
        assert np.abs(end[:4]).max() < 1e-6 and np.abs(end[4:]).max() < 1e-3
        offset = final_values(absolute, travel + forces, final_road)
        assert np.abs(offset[:4]).max() > 1e-3 and np.abs(offset[4:]).max() > 10.0


def test_closed_loop_tends_to_the_passive_car_as_the_input_weight_grows():
    """R → ∞ (reference force → 0): the gain vanishes like reference² and the seat PSD tends to the passive car's."""
    from dataclasses import replace

    from fullcar.analysis.spectral import road_response
    from fullcar.road import RoadSpectrum

    f = np.logspace(np.log10(0.3), np.log10(40.0), 300)
    road = RoadSpectrum.from_class("C")
    passive = road_response(EIGHT, road, 20.0, f, ["y8_ddot"]).of("y8_ddot")
    gaps, norms = [], []
    for reference in (10.0, 1.0, 0.1):
        c = design(SEVEN, replace(load_scheme("li-chen"), input_reference=reference))
        active = road_response(c.close(EIGHT), road, 20.0, f, ["y8_ddot"]).of("y8_ddot")
        gaps.append(np.abs(active - passive).max() / passive.max())
        norms.append(np.abs(c.gain).max())
    assert gaps[0] > 10 * gaps[1] > 100 * gaps[2] and gaps[2] < 1e-3
    assert norms[1] / norms[2] == pytest.approx(100.0, rel=0.01)


@pytest.mark.parametrize("scheme", scheme_names())
def test_every_shipped_scheme_and_variant_is_stable_on_full7_and_full8(scheme):
    for variant in ("independent", "preview", "preview+coherence"):
        c = design(SEVEN, scheme, variant=variant)
        for plant in (SEVEN, EIGHT):
            loop = c.close(plant)
            assert loop.poles().real.max() < 0
            mg = margins(loop, f=np.logspace(-2, 3, 400))
            assert 0 < mg["sigma_min"] and mg["gain_margin"][0] < 1 < mg["gain_margin"][1]


def test_lq_return_difference_is_at_least_one_on_the_design_model():
    """Kalman's inequality for R = rI and no cross term: σ_min(I + L(iω)) ≥ 1, so GM ⊇ [1/2, ∞), PM ≥ 60°.

    The shipped schemes with an actuator lag have no cross term (the command reaches the weighted
    outputs only through the actuator state)."""
    for scheme in ("comfort", "balanced", "road-holding"):
        loop = design(SEVEN, scheme, variant="independent").close(SEVEN)
        assert margins(loop)["sigma_min"] >= 1 - 1e-9


def test_stability_margin_equals_python_control_for_a_siso_loop():
    import control

    car = Vehicle("quarter2")
    c = _weighted(car, {"z_s_ddot": 1.0, "suspension_travel": 1e2}, 1e-7)
    loop = c.close(car)
    parts = loop.loop_matrices(())
    A, B, K = parts.A, parts.B, parts.K
    sm = control.stability_margins(control.ss(A, B, K, 0))[2]
    assert margins(loop, f=np.logspace(-2, 3, 4000))["sigma_min"] == pytest.approx(sm, rel=1e-4)


def test_road_holding_scheme_reduces_dynamic_tyre_load_below_passive():
    from fullcar.design.evaluate import evaluate

    table = evaluate({"passive": EIGHT, "road-holding": design(SEVEN, "road-holding").close(EIGHT)},
                     speed=20.0, f=np.logspace(np.log10(0.22), np.log10(50), 400), duration=1.0, dt=0.01)
    key = "tyre load rms / static max [-]"
    assert table.row("road-holding")[key] < 0.8 * table.row("passive")[key]


def test_controller_file_round_trip_gives_the_same_loop(tmp_path):
    c = design(SEVEN, "comfort", variant="preview")
    path = c.save(tmp_path / "gain.json")
    loaded = load_controller(path)
    a, b = c.close(EIGHT).road_matrices(["y8_ddot"]), loaded.close(EIGHT).road_matrices(["y8_ddot"])
    for x, y in zip(a[:4], b[:4]):
        assert np.allclose(x, y, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(x).max()))


def test_bad_design_input_is_refused_with_a_named_error():
    car = Vehicle("quarter2")
    with pytest.raises(InputError, match="'wind' match none of the model's outputs"):
        design(car, Scheme("q", {"wind": 1.0}, 1000.0))
    with pytest.raises(InputError, match="shipped scheme"):
        design(SEVEN, "fastest")
    with pytest.raises(InputError, match="one behind another"):
        design(car, Scheme("q", {"z_s_ddot": 1.0}, 1000.0), variant="preview")
    with pytest.raises(InputError, match="positive definite"):
        solve_lqr(np.zeros((1, 1)), np.ones((1, 1)), np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)))
    with pytest.raises(InputError, match="positive semi-definite"):
        solve_lqr(np.zeros((1, 1)), np.ones((1, 1)), -np.eye(1), np.eye(1), np.zeros((1, 1)))
    with pytest.raises(InputError, match="cannot be stabilised"):  # an unstable mode no input reaches
        solve_lqr(np.diag([1.0, -1.0]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1), np.zeros((2, 1)))


@pytest.mark.parametrize("option, value", [("pade_order", 0), ("variant", ""), ("coherence_form", "")])
def test_a_given_option_is_validated_not_replaced_by_the_schemes(option, value):
    """Only None means "the scheme's": 0 or "" is the caller's value, and refused by name."""
    with pytest.raises(InputError, match=option):
        design(SEVEN, "comfort", **{option: value})


def test_scheme_file_problems_are_listed_at_once(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[scheme]\nvariant = "psychic"\n[outputs]\ny5_ddot = -1\n[inputs]\nreference = 0\n'
                    '[actuator]\nlag = 1\n', encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_scheme(path)
    assert len(info.value.problems) == 5


def test_scheme_key_coherence_is_refused_naming_coherence_form(tmp_path):
    path = tmp_path / "old.toml"
    path.write_text('[scheme]\nname = "old"\nvariant = "preview+coherence"\ncoherence = "correlated"\n'
                    '[outputs]\ny5_ddot = 1.0\n[inputs]\nreference = 1000.0\n', encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_scheme(path)
    assert info.value.problems == ["[scheme] coherence: renamed; write coherence_form = 'correlated' "
                                   "(one of filters, correlated)"]
    path.write_text(path.read_text().replace("coherence =", "coherence_form ="), encoding="utf-8")
    assert load_scheme(path).coherence_form == "correlated"


def test_scheme_key_delay_order_is_refused_naming_pade_order_and_a_float_order_is_refused(tmp_path):
    path = tmp_path / "old.toml"
    path.write_text('[scheme]\nname = "old"\nvariant = "preview"\ndelay_order = 4\n'
                    '[outputs]\ny5_ddot = 1.0\n[inputs]\nreference = 1000.0\n', encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_scheme(path)
    assert info.value.problems == ["[scheme] delay_order: renamed; write pade_order = 4 (an integer from 1 to 10)"]
    path.write_text(path.read_text().replace("delay_order = 4", "pade_order = 4.0"), encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_scheme(path)
    assert info.value.problems == ["[scheme] pade_order: expected an integer, got float 4.0"]
    path.write_text(path.read_text().replace("pade_order = 4.0", "pade_order = 4"), encoding="utf-8")
    assert load_scheme(path).pade_order == 4


def test_saturation_caps_the_force_and_a_high_limit_converges_to_the_linear_loop():
    """Time simulation with saturation (fullcar.analysis.timesim) samples the control and holds it: with a limit
    far above the command it converges to the exact linear loop at first order in the sample time; with a low
    limit, |f| never exceeds it and the limit is hit."""
    from dataclasses import replace

    from fullcar.analysis.timesim import simulate_road
    from fullcar.road import RoadSpectrum

    road = RoadSpectrum.from_class("D")
    high = design(SEVEN, replace(load_scheme("li-chen"), force_limit=1e7)).close(EIGHT)
    free = design(SEVEN, "li-chen").close(EIGHT)
    errors = []
    for fs in (500.0, 1000.0):
        a = simulate_road(high, road, 20.0, 2.0, outputs=["y8_ddot"], fs=fs, seed=3)
        b = simulate_road(free, road, 20.0, 2.0, outputs=["y8_ddot"], fs=fs, seed=3).of("y8_ddot")
        assert a.saturated == 0.0
        errors.append(np.abs(a.of("y8_ddot") - b).max() / np.abs(b).max())
    assert errors[0] < 0.03 and errors[1] == pytest.approx(errors[0] / 2, rel=0.1)
    low = design(SEVEN, replace(load_scheme("li-chen"), force_limit=400.0)).close(EIGHT)
    run = simulate_road(low, road, 20.0, 2.0, outputs=["u1_force"], fs=500.0, seed=3)
    assert 0 < run.saturated < 1 and np.abs(run.forces).max() <= 400.0 + 1e-9


def test_unknown_evaluation_signal_is_one_input_error_naming_it():
    """final_values with a signal the system lacks raises InputError (a
    FullcarError) naming the bad name and listing what exists, for a passive
    car and for a loop alike."""
    from fullcar.design import Scheme, design
    from fullcar.design.evaluate import final_values
    from fullcar.errors import InputError
    from fullcar.vehicle import Vehicle

    car = Vehicle("quarter2")
    loop = design(car, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0)).close(car)
    for system in (car, loop):
        with pytest.raises(InputError, match=r"'nope'.*suspension_travel"):
            final_values(system, ["suspension_travel", "nope"], [0.05])
