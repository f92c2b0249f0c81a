"""A user's model works everywhere: a spec nobody hard-coded, generated outside
the project, through every runtime feature and the CLI, given by path.

The model: a half car (pitch plane) with two seats, a driver's seat ahead of
the body's centre of mass and a passenger's behind it. References: the static
equilibrium after a road step (everything rises by the step, no pitch), SciPy's
Riccati solver for the LQ design, python-control's frequency response for the
road PSD, and the generated builder itself for the exported matrices.
"""

import io
import json
from contextlib import redirect_stdout

import control
import numpy as np
import pytest
from scipy import linalg

from fullcar import cli
from fullcar.derive.writing import generate
from fullcar.design import Scheme, design
from fullcar.errors import InputError
from fullcar.export import export_matrices
from fullcar.models import resolve
from fullcar.parameters import derive_set, default_car, validate
from fullcar.analysis import road_event_response, road_response
from fullcar.road import RoadSpectrum, cross_spectral_matrix
from fullcar.road.events import step
from fullcar.vehicle import Vehicle


def _param(name, kind, extra=""):
    return f'[[parameters]]\nname = "{name}"\nkind = "{kind}"\n{extra}\n'


SPEC = (
    '[model]\nname = "twoseat"\ntitle = "Half car with two seats"\n'
    'description = "A pitch-plane car with a driver ahead of and a passenger behind the centre of mass."\n\n'
    + "".join(_param(n, k) for n, k in [
        ("m_b", "mass"), ("I_b", "inertia"), ("m_wf", "mass"), ("m_wr", "mass"),
        ("k_tf", "stiffness"), ("c_tf", "damping"), ("k_tr", "stiffness"), ("c_tr", "damping"),
        ("k_sf", "stiffness"), ("c_sf", "damping"), ("k_sr", "stiffness"), ("c_sr", "damping"),
        ("l_f", "length"), ("l_r", "length"),
        ("m_d", "mass"), ("k_d", "stiffness"), ("c_d", "damping"), ("x_d", "length"),
        ("m_p", "mass"), ("k_p", "stiffness"), ("c_p", "damping"), ("x_p", "length"),
    ])
    + "".join(f'[[coordinates]]\nname = "{n}"\nkind = "{k}"\n\n' for n, k in [
        ("z_wf", "translation"), ("z_wr", "translation"), ("z_b", "translation"), ("phi", "rotation"),
        ("z_d", "translation"), ("z_p", "translation")])
    + '[[inputs]]\nname = "u_f"\n\n[[inputs]]\nname = "u_r"\n\n'
    + '[[road_inputs]]\nname = "r_f"\n\n[[road_inputs]]\nname = "r_r"\n\n'
    + '[[bodies]]\nname = "body"\nmass = "m_b"\nheave = "z_b"\npitch = "phi"\npitch_inertia = "I_b"\n\n'
    + '[[bodies.points]]\nname = "front"\nx = "l_f"\n\n[[bodies.points]]\nname = "rear"\nx = "-l_r"\n\n'
    + '[[bodies.points]]\nname = "driver"\nx = "x_d"\n\n[[bodies.points]]\nname = "passenger"\nx = "-x_p"\n\n'
    + "".join(f'[[bodies]]\nname = "{n}"\nmass = "{m}"\nheave = "{z}"\n\n' for n, m, z in [
        ("wheel_f", "m_wf", "z_wf"), ("wheel_r", "m_wr", "z_wr"), ("driver", "m_d", "z_d"),
        ("passenger", "m_p", "z_p")])
    + "".join(f'[[elements]]\nname = "{n}"\nrole = "{r}"\nupper = "{u}"\nlower = "{lo}"\nstiffness = "{k}"\n'
              f'damping = "{c}"\n{f}\n' for n, r, u, lo, k, c, f in [
                  ("tyre_f", "tyre", "wheel_f", "road.r_f", "k_tf", "c_tf", ""),
                  ("tyre_r", "tyre", "wheel_r", "road.r_r", "k_tr", "c_tr", ""),
                  ("susp_f", "suspension", "body.front", "wheel_f", "k_sf", "c_sf", 'force = "u_f"'),
                  ("susp_r", "suspension", "body.rear", "wheel_r", "k_sr", "c_sr", 'force = "u_r"'),
                  ("cushion_d", "seat", "driver", "body.driver", "k_d", "c_d", ""),
                  ("cushion_p", "seat", "passenger", "body.passenger", "k_p", "c_p", ""),
              ])
)

VALUES = {"m_b": 700.0, "I_b": 1200.0, "m_wf": 40.0, "m_wr": 45.0, "k_tf": 2.0e5, "c_tf": 50.0, "k_tr": 2.0e5,
          "c_tr": 50.0, "k_sf": 2.2e4, "c_sf": 1500.0, "k_sr": 2.0e4, "c_sr": 1400.0, "l_f": 1.1, "l_r": 1.5,
          "m_d": 80.0, "k_d": 5.0e4, "c_d": 800.0, "x_d": 0.3, "m_p": 75.0, "k_p": 4.5e4, "c_p": 700.0, "x_p": 0.6}


@pytest.fixture(scope="module")
def user_model(tmp_path_factory):
    """The spec, generated into a package of the user's own, outside the project."""
    root = tmp_path_factory.mktemp("user")
    spec = root / "specs" / "twoseat.toml"
    spec.parent.mkdir()
    spec.write_text(SPEC)
    package = root / "mymodels"
    written = generate([str(spec)], package)
    assert {p.name for p in written} == {"twoseat.py", "__init__.py"}
    header = (package / "twoseat.py").read_text().splitlines()[0]
    assert "from ../specs/twoseat.toml." in header  # relative to where it was found
    return spec, package / "twoseat.py", resolve(package / "twoseat.py")


def test_the_user_model_carries_its_structure(user_model):
    _, _, module = user_model
    assert [s["body"] for s in module.SEATS] == ["driver", "passenger"]
    assert [(c["road"], c["wheel"], c["tyre"], c["suspension"], c["actuator"]) for c in module.CORNERS] == [
        ("r_f", "z_wf", "tyre_f", "susp_f", "u_f"), ("r_r", "z_wr", "tyre_r", "susp_r", "u_r")]
    assert module.LENGTHS["x_p"] == {"role": "seat_x", "uses": (("body.passenger", "x", -1.0),)}
    assert module.PARAMETER_KINDS["I_b"] == "inertia" and module.BODIES["body"]["pitch"] == "phi"


def test_modes_name_both_seats_and_both_wheels(user_model):
    _, _, module = user_model
    modes = Vehicle(module, VALUES).modes()
    names = {m.name for m in modes}
    # The two seats share their modes about equally: each is named as the pair, in and out of phase.
    assert {"bounce", "pitch", "seat (driver + passenger)", "seat (driver − passenger)",
            "wheel hop (wheel_f)", "wheel hop (wheel_r)"} <= names, names


def test_a_road_step_ends_in_the_raised_static_equilibrium(user_model):
    """Reference: after a step h under both wheels every mass rises by h and nothing pitches."""
    _, _, module = user_model
    car = Vehicle(module, VALUES)
    event = step(0.05, car.road_input_positions(), speed=10.0)
    t = np.array([0.0, 30.0])
    result = road_event_response(car, event, t)
    final = dict(zip(result.state_names, result.states[-1]))
    for name in ("z_wf", "z_wr", "z_b", "z_d", "z_p"):
        assert final[name] == pytest.approx(0.05, abs=1e-9)
    assert final["phi"] == pytest.approx(0.0, abs=1e-9)


def test_lq_design_solves_the_riccati_equation(user_model):
    """Reference: scipy.linalg.solve_continuous_are on the same Q, R, N."""
    _, _, module = user_model
    car = Vehicle(module, VALUES)
    # Bryson references: weight 1/ref² (1, 1 and 1e4; the actuators 1e-8 1/N²).
    controller = design(car, Scheme("lq", {"z_b_ddot": 1.0, "z_d_ddot": 1.0, "susp_f_travel": 1e-2}, 1e4))
    _, C, D, _ = car.output_rows(["z_b_ddot", "z_d_ddot", "susp_f_travel"])
    A, B, _ = car.state_space()
    W = np.diag([1.0, 1.0, 1e4])
    Q, N, R = C.T @ W @ C, C.T @ W @ D, 1e-8 * np.eye(2) + D.T @ W @ D
    S = linalg.solve_continuous_are(A, B, (Q + Q.T) / 2, (R + R.T) / 2, s=N)
    np.testing.assert_allclose(controller.riccati, S, rtol=1e-6, atol=1e-9 * np.abs(S).max())
    assert np.all(np.linalg.eigvals(A - B @ controller.gain).real < 0)


def test_road_psd_matches_python_control(user_model):
    """Reference: |H|² weighted by the road's cross-spectral matrix, H from control.frequency_response."""
    _, _, module = user_model
    car = Vehicle(module, VALUES)
    spectrum = RoadSpectrum.from_class("C")
    f = np.array([0.5, 1.2, 4.0, 11.0])
    result = road_response(car, spectrum, 15.0, f, ["z_d_ddot"])
    sys = car.system(inputs="road", outputs=["z_d_ddot"], road_form="displacement")
    H = control.frequency_response(sys, 2 * np.pi * f).complex[0]  # (inputs, f)
    S = cross_spectral_matrix(spectrum, car.road_input_positions(), 15.0, f, "isotropic", "delay")
    expected = np.einsum("if,fij,jf->f", H, S, np.conj(H)).real  # H S Hᴴ
    np.testing.assert_allclose(result.psd[:, 0], expected, rtol=1e-8)


@pytest.mark.slow
def test_export_and_the_cli_take_the_model_by_path(user_model, tmp_path):
    spec, path, module = user_model
    exported = json.loads(export_matrices(module, VALUES, "json", None))
    np.testing.assert_array_equal(exported["A"], module.state_space(VALUES).A)
    params = tmp_path / "twoseat_set.toml"
    params.write_text('[set]\nmodel = "twoseat"\nname = "test car"\n' + "".join(
        f'[values.{n}]\nvalue = {v}\nunit = "{module.UNITS[n]}"\nsource = "test"\n' for n, v in VALUES.items()))
    out = io.StringIO()
    with redirect_stdout(out):
        assert cli.main(["modes", str(path), "--params", str(params), "--json"]) == 0
    assert {m["name"] for m in json.loads(out.getvalue())["modes"]} >= {"seat (driver + passenger)", "seat (driver − passenger)"}
    out = io.StringIO()
    with redirect_stdout(out):
        assert cli.main(["export", str(spec), "--params", str(params)]) == 0  # the spec itself, by path
    np.testing.assert_allclose(json.loads(out.getvalue())["A"], exported["A"], rtol=1e-14)
    road = tmp_path / "road.csv"
    assert cli.main(["road", "--model", str(path), "--params", str(params), "--speed", "10", "--length", "20",
                     "--seed", "1", "-o", str(road)]) == 0
    assert "r_f" in road.read_text().splitlines()[0] or "r_f" in road.read_text()[:400]


def test_the_resolver_generates_a_module_from_the_spec_path(user_model):
    """Vehicle and resolve take the spec .toml too: the module generated on the fly has
    the same matrices as the one `fullcar generate` wrote, and is another module object."""
    spec, _, module = user_model
    generated = resolve(spec)
    assert generated.MODEL == "twoseat" and generated is not module
    np.testing.assert_array_equal(Vehicle(str(spec), VALUES).state_space().A, module.state_space(VALUES).A)


def test_no_rule_derives_two_seats_from_one(user_model):
    _, _, module = user_model
    with pytest.raises(InputError, match=r"twoseat has 2 seat\(s\), full8's set one; no rule derives"):
        derive_set(default_car(), module)
    validate(VALUES, module)
