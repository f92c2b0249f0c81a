"""The loop (fullcar.loop): the law u = −K(x − X_r r) written once, and the road-system protocol.

References: the closed loop assembled by hand from the plant's state space,
output rows and static road response (ẋ = A x + B f + G w, τ ḟ = u − f,
u = −K_x(x − X r) − K_f f), independent of LoopMatrices.closed; the
covariance of a loop against scipy.linalg.solve_continuous_lyapunov on the
augmented system [z̃, ζ] of fullcar.analysis.covariance.augmented_system;
the static equilibrium −A⁻¹G_r r₀ of the linear loop.

Tolerances: hand assembly and the code form the same products in another
order (K/τ against (I/τ)K), so agreement is to rounding, 1e-12 relative; the
balanced dense Bartels–Stewart reference agrees with the block solve of
fullcar.analysis.lyapunov.road_covariance to 1e-10.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import matrix_balance, solve_continuous_lyapunov

from fullcar import road
from fullcar.analysis.covariance import augmented_system, covariance_rms
from fullcar.analysis.lyapunov import road_covariance, road_modes
from fullcar.analysis.timesim import simulate
from fullcar.design import Scheme, design, static_controller
from fullcar.design.evaluate import _SignalSystem
from fullcar.design.coordinates import static_road_response
from fullcar.errors import InputError
from fullcar.loop import LoopMatrices
from fullcar.road.statespace import road_rate_model
from fullcar.vehicle import Vehicle

QUARTER = Vehicle("quarter2")
EIGHT = Vehicle("full8")
SPECTRUM = road.RoadSpectrum.from_class("C")
OUTPUTS = ["z_s_ddot", "suspension_travel", "tyre_load", "u_force"]


@pytest.fixture(scope="module")
def preview_loop():
    """The balanced scheme (preview road states, actuator lag) designed on full7, on the 8-DOF car."""
    return design(Vehicle("full7", seat="lump"), "balanced").close(EIGHT)


@pytest.mark.parametrize("law", ["road-relative", "absolute"])
def test_static_gain_loop_equals_a_minus_b_k_assembled_by_hand(law):
    K = np.array([[1500.0, -300.0, 2000.0, 50.0]])
    loop = static_controller(QUARTER, K).close(law=law)
    A, B, G = QUARTER.state_space()
    _, C, D, D_w = QUARTER.output_rows(OUTPUTS)
    K_w = np.zeros((1, 2))
    if law == "road-relative":
        K_w[:, :1] = -K @ static_road_response(QUARTER)
    closed = loop.road_matrices(OUTPUTS)
    np.testing.assert_allclose(closed.A, A - B @ K, rtol=1e-12, atol=0)
    np.testing.assert_allclose(closed.G, G - B @ K_w, rtol=1e-12, atol=0)
    np.testing.assert_allclose(closed.C, C - D @ K, rtol=1e-12, atol=0)
    np.testing.assert_allclose(closed.D, D_w - D @ K_w, rtol=1e-12, atol=0)
    assert closed.outputs == tuple(OUTPUTS) and closed.units == ("m/s^2", "m", "N", "N")
    np.testing.assert_allclose(np.sort_complex(loop.poles()), np.sort_complex(np.linalg.eigvals(A - B @ K)),
                               rtol=1e-12)


def test_loop_with_an_actuator_lag_equals_the_hand_assembled_augmented_loop():
    tau = 0.01
    controller = design(QUARTER, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0,
                                        time_constant=tau))
    loop = controller.close(QUARTER)
    A, B, G = QUARTER.state_space()
    _, C, D, D_w = QUARTER.output_rows(OUTPUTS)
    K_x, K_f = controller.gain[:, :4], controller.gain[:, 4:]
    X = controller.road_offset
    # τ ḟ = u − f with u = −K_x(x − X r) − K_f f.
    A_cl = np.block([[A, B], [-K_x / tau, -(np.eye(1) + K_f) / tau]])
    G_cl = np.vstack([G, np.hstack([K_x @ X, np.zeros((1, 1))]) / tau])
    C_cl = np.vstack([np.hstack([C, D]), [[0.0, 0.0, 0.0, 0.0, 1.0]]])
    D_cl = np.vstack([D_w, np.zeros((1, 2))])
    closed = loop.road_matrices(OUTPUTS + ["u_actuator"])
    for got, want in ((closed.A, A_cl), (closed.G, G_cl), (closed.C, C_cl), (closed.D, D_cl)):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    # The actuator's force state and the plant's force output are one signal.
    np.testing.assert_array_equal(closed.C[3], closed.C[4])


def test_loop_matrices_close_to_the_loops_road_matrices(preview_loop):
    names = ["y8_ddot", "suspension1_travel", "tyre4_load", "u2_force", "u3_actuator"]
    parts = preview_loop.loop_matrices(names)
    assert isinstance(parts, LoopMatrices)
    closed = preview_loop.road_matrices(names)
    A_cl = parts.A - parts.B @ parts.K
    np.testing.assert_array_equal(closed.A, A_cl)
    np.testing.assert_array_equal(closed.C, parts.C - parts.D_u @ parts.K)
    np.testing.assert_array_equal(closed.D, parts.D_w - parts.D_u @ parts.K_w)
    # The scheme's actuator limit reaches every command, for the saturated simulation.
    np.testing.assert_array_equal(parts.force_limit, np.full(4, preview_loop.controller.force_limit))
    assert preview_loop.controller.force_limit > 0


def test_evaluation_view_is_the_loop_with_its_commands(preview_loop):
    shared = ["y8_ddot", "y5_ddot", "suspension1_travel", "tyre1_load", "u1_force", "u4_force"]
    view = _SignalSystem(preview_loop)
    mine, loops = view.road_matrices(shared), preview_loop.road_matrices(shared)
    for x, y in zip(mine[:4], loops[:4]):  # the loop's own rows: the same numbers
        np.testing.assert_array_equal(x, y)
    assert mine.units == loops.units and view.feedback and view.road_inputs == EIGHT.road_inputs
    assert (view.plant, view.law, view.realisable) == (EIGHT, "road-relative", True)
    # The commands, what saturates, are −K z − K_w w of the linear loop, beside the loop's rows.
    both = view.road_matrices(["u2_command", "y8_ddot"])
    parts = preview_loop.loop_matrices(())
    np.testing.assert_array_equal(both.C[0], -parts.K[1])
    np.testing.assert_array_equal(both.D[0], -parts.K_w[1])
    np.testing.assert_allclose(both.C[1], loops.C[0], rtol=1e-15, atol=1e-15 * np.abs(loops.C[0]).max())
    assert both.units == ("N", "m/s^2") and view.loop_matrices(["u2_command"]).force_limit.tolist() == [3000.0] * 4


def test_evaluation_view_of_a_passive_car_is_the_car():
    shared = ["y8_ddot", "suspension3_travel", "tyre2_load"]
    view = _SignalSystem(EIGHT)
    for x, y in zip(view.road_matrices(shared)[:4], EIGHT.road_matrices(shared)[:4]):
        np.testing.assert_array_equal(x, y)
    assert not view.feedback and view.loop_matrices(shared) is None and view.law == "passive"
    with pytest.raises(InputError, match="u1_command"):  # a passive car has no commands
        view.road_matrices(["u1_command"])


def test_loop_covariance_equals_scipy_lyapunov_on_the_augmented_loop(preview_loop):
    outputs = ["y8_ddot", "suspension1_travel", "suspension4_travel", "u1_force"]
    result = covariance_rms(preview_loop, SPECTRUM, 20.0, outputs)
    rm = preview_loop.road_matrices(outputs)
    model = road_rate_model(SPECTRUM, EIGHT.road_input_positions(), 20.0)
    M, B1, C2 = augmented_system(rm.A, rm.G, rm.C, rm.D, model, outputs)
    n, nw = rm.A.shape[0], model.A.shape[0]
    A_a = np.block([[rm.A, M], [np.zeros((nw, n)), model.A]])
    B_a, C_a = np.vstack([B1, model.B]), np.hstack([rm.C, C2])
    # SciPy's Bartels–Stewart on the loop as it stands loses digits to its scaling (states in m, rad and N:
    # 1.3e-7 relative measured); a diagonal similarity of powers of two (SciPy's matrix_balance) is exact,
    # and balanced the two agree to 3e-14.
    _, (d, _) = matrix_balance(A_a, permute=False, separate=True)
    balanced = solve_continuous_lyapunov(A_a * (d[None, :] / d[:, None]), -0.5 * (B_a / d[:, None]) @ (B_a / d[:, None]).T)
    reference = (C_a * d[None, :]) @ balanced @ (C_a * d[None, :]).T
    np.testing.assert_allclose(result.covariance, reference, rtol=1e-10, atol=1e-10 * np.abs(reference).max())
    # A loop takes the block solve (it has feedback); the answer is that solve's, to the bit.
    np.testing.assert_array_equal(result.covariance, road_covariance(rm.A, rm.G, B1, rm.C, rm.D, road_modes(model),
                                                                     feedback=True))


class _Delegate:
    """A road system that is not a ClosedLoop: it hands every member of the protocol on to ``system``."""

    def __init__(self, system):
        self.system = system
        self.feedback, self.road_inputs, self.plant = system.feedback, system.road_inputs, system.plant
        self.law, self.realisable = system.law, system.realisable

    def road_matrices(self, outputs):
        return self.system.road_matrices(outputs)

    def road_input_positions(self):
        return self.system.road_input_positions()

    def unit(self, name):
        return self.system.unit(name)

    def loop_matrices(self, outputs):
        return self.system.loop_matrices(outputs)


def test_covariance_chooses_its_solver_from_the_protocol_not_the_class(preview_loop):
    outputs = ["y8_ddot", "suspension1_travel"]
    for system in (preview_loop, EIGHT):
        direct = covariance_rms(system, SPECTRUM, 20.0, outputs).covariance
        np.testing.assert_array_equal(covariance_rms(_Delegate(system), SPECTRUM, 20.0, outputs).covariance, direct)
    model = road_rate_model(SPECTRUM, EIGHT.road_input_positions(), 20.0)
    for system in (preview_loop, EIGHT):  # the block solve for the loop, the eigenbases for the car
        rm = system.road_matrices(outputs)
        _, B1, _ = augmented_system(rm.A, rm.G, rm.C, rm.D, model, outputs)
        chosen = road_covariance(rm.A, rm.G, B1, rm.C, rm.D, road_modes(model), feedback=system.feedback)
        np.testing.assert_array_equal(covariance_rms(system, SPECTRUM, 20.0, outputs).covariance, chosen)


def test_evaluation_and_ride_read_the_protocol_not_the_class(preview_loop):
    """A road system that is neither a Vehicle nor a ClosedLoop gets the same comparison row (labels, force
    limit, structure) and the same occupant as the system it stands for."""
    from fullcar.analysis.ride import ride
    from fullcar.design.evaluate import evaluate

    options = {"f": np.logspace(-0.5, 1.5, 60), "duration": 0.5, "dt": 0.01}
    rows = [evaluate({"case": system}, **options).rows[0] for system in (preview_loop, _Delegate(preview_loop))]
    assert rows[0] == rows[1] and rows[0]["law"] == "road-relative" and rows[0]["P(|u| > limit) [-]"] > 0
    occupants = [ride(system, SPECTRUM, 20.0, 1.0, fs=200.0, seed=1).occupant for system in (EIGHT, _Delegate(EIGHT))]
    assert occupants[0] == occupants[1] and occupants[0]["z"] == "y8_ddot"


def test_saturated_simulation_starts_at_the_linear_loops_equilibrium_and_stays_there():
    controller = design(QUARTER, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0,
                                        force_limit=1e6))
    limited = controller.close(QUARTER, law="absolute")  # the absolute law holds a lasting force on a raised road
    free = replace(controller, force_limit=0.0).close(QUARTER, law="absolute")
    assert limited.loop_matrices(["u_force"]).force_limit is not None and free.loop_matrices(()).force_limit is None
    height, dt = 0.05, 1e-3
    r = np.full((200, 1), height)
    names = ["z_s", "suspension_travel", "u_force"]
    closed = free.road_matrices(names)
    z = -np.linalg.solve(closed.A, closed.G[:, :1] * height)
    rest = (closed.C @ z + closed.D[:, :1] * height).ravel()
    assert abs(rest[2]) > 100.0  # a lasting force, N: the equilibrium is the loop's, not the passive car's
    for system in (limited, free):
        y = simulate(system, r, dt, names, start="static").values[0]
        np.testing.assert_allclose(y, np.broadcast_to(rest, y.shape), rtol=1e-9, atol=1e-12)
    assert simulate(limited, r, dt, names, start="static").forces is not None
