"""Specs written the way textbooks write cars generate, and the elements real cars have.

* A symmetric roll-plane body on two springs sharing one ``k`` (its exact
  heave-roll coupling k·w − k·w = 0 comes out as 0 from one builder and as
  round-off from the other) and a 7-DOF car with shared left/right parameters
  generate, and their M, C, K agree with the matrices written out by hand.
* Anti-roll bars (a torsion stiffness k_bar between the left and right
  suspension of an axle), motion ratios and a per-axle track: a 7-DOF car with
  front and rear bars against K written out by hand from the bar's energy
  ½·k_bar·(φ − (z_l − z_r)/t)², and its roll frequency against the closed form
  for massless wheels, ω² = Σ_axles (K_s·K_t/(K_s + K_t))/I_x with
  K_s = k·t²/2 + k_bar and K_t = k_t·t²/2.

References: the hand-written matrices below (Newton's laws for each body,
contact at z_b + y·φ − x·θ, pitch θ positive nose down) and the closed form.
"""

import numpy as np
import pytest
from scipy import linalg

from fullcar.derive.lagrange import derive
from fullcar.derive.spec import parse_spec
from fullcar.derive.writing import generate
from fullcar.models import load_module_file


def _params(kinds):
    return "".join(f'[[parameters]]\nname = "{n}"\nkind = "{k}"\n' + ('range = "positive"\n' if n[:2] == "B_" else "")
                   + "\n" for n, k in kinds)


ROLL_PLANE = '[model]\nname = "rollplane"\n\n' + _params(
    [("m", "mass"), ("I", "inertia"), ("k", "stiffness"), ("c", "damping"), ("w", "length")]) + '''
[[coordinates]]
name = "z"
kind = "translation"

[[coordinates]]
name = "phi"
kind = "rotation"

[[road_inputs]]
name = "r_l"

[[road_inputs]]
name = "r_r"

[[bodies]]
name = "body"
mass = "m"
heave = "z"
roll = "phi"
roll_inertia = "I"

[[bodies.points]]
name = "left"
y = "w"

[[bodies.points]]
name = "right"
y = "-w"

[[elements]]
name = "spring_l"
role = "suspension"
upper = "body.left"
lower = "road.r_l"
stiffness = "k"
damping = "c"

[[elements]]
name = "spring_r"
role = "suspension"
upper = "body.right"
lower = "road.r_r"
stiffness = "k"
damping = "c"
'''

CORNERS = [("fl", "a", "B_f/2", "f"), ("fr", "a", "-B_f/2", "f"), ("rl", "-b", "B_r/2", "r"), ("rr", "-b", "-B_r/2", "r")]


def car7(bars: bool = False, ratios: bool = False, name: str = "car7") -> str:
    """A 7-DOF car with one parameter per axle (left and right share it) and a track per axle."""
    kinds = [("m_b", "mass"), ("I_x", "inertia"), ("I_y", "inertia"), ("m_uf", "mass"), ("m_ur", "mass"),
             ("k_f", "stiffness"), ("k_r", "stiffness"), ("c_f", "damping"), ("c_r", "damping"),
             ("k_t", "stiffness"), ("c_t", "damping"), ("a", "length"), ("b", "length"),
             ("B_f", "length"), ("B_r", "length")]
    if bars:
        kinds += [("k_bf", "torsion_stiffness"), ("k_br", "torsion_stiffness")]
    if ratios:
        kinds += [("i_f", "ratio"), ("i_r", "ratio")]
    text = f'[model]\nname = "{name}"\n\n' + _params(kinds)
    for coordinate, kind in [("z_b", "translation"), ("phi", "rotation"), ("theta", "rotation")] + [
            (f"z_{c}", "translation") for c, *_ in CORNERS]:
        text += f'[[coordinates]]\nname = "{coordinate}"\nkind = "{kind}"\n\n'
    text += "".join(f'[[inputs]]\nname = "u_{c}"\n\n' for c, *_ in CORNERS)
    text += "".join(f'[[road_inputs]]\nname = "r_{c}"\n\n' for c, *_ in CORNERS)
    text += '[[bodies]]\nname = "body"\nmass = "m_b"\nheave = "z_b"\nroll = "phi"\npitch = "theta"\n'
    text += 'roll_inertia = "I_x"\npitch_inertia = "I_y"\n\n'
    text += "".join(f'[[bodies.points]]\nname = "{c}"\nx = "{x}"\ny = "{y}"\n\n' for c, x, y, _ in CORNERS)
    for c, _, _, axle in CORNERS:
        text += f'[[bodies]]\nname = "wheel_{c}"\nmass = "m_u{axle}"\nheave = "z_{c}"\n\n'
        text += (f'[[elements]]\nname = "tyre_{c}"\nrole = "tyre"\nupper = "wheel_{c}"\nlower = "road.r_{c}"\n'
                 'stiffness = "k_t"\ndamping = "c_t"\n\n')
        text += (f'[[elements]]\nname = "suspension_{c}"\nrole = "suspension"\nupper = "body.{c}"\n'
                 f'lower = "wheel_{c}"\nstiffness = "k_{axle}"\ndamping = "c_{axle}"\nforce = "u_{c}"\n')
        if ratios:
            text += f'spring_ratio = "i_{axle}"\ndamper_ratio = "i_{axle}"\n'
        text += "\n"
    if bars:
        text += ('[[anti_roll_bars]]\nname = "bar_f"\nleft = "suspension_fl"\nright = "suspension_fr"\n'
                 'stiffness = "k_bf"\n\n[[anti_roll_bars]]\nname = "bar_r"\nleft = "suspension_rl"\n'
                 'right = "suspension_rr"\nstiffness = "k_br"\n')
    return text


VALUES = {"m_b": 1730.0, "I_x": 818.0, "I_y": 3267.0, "m_uf": 35.0, "m_ur": 30.0, "k_f": 17e3, "k_r": 19e3,
          "c_f": 1000.0, "c_r": 1200.0, "k_t": 180e3, "c_t": 150.0, "a": 1.189, "b": 1.696,
          "B_f": 1.595, "B_r": 1.631}
BARS = {"k_bf": 25e3, "k_br": 9e3}


def _generated(tmp_path, text, name):
    spec = tmp_path / f"{name}.toml"
    spec.write_text(text)
    generate([str(spec)], tmp_path / "out")
    return load_module_file(tmp_path / "out" / f"{name}.py")


def _close(got, want):
    """Agreement to 1e-14 of the matrix's size (entries span N/m to N·m/rad)."""
    scale = np.abs(want).max()
    assert np.abs(got - want).max() <= 1e-14 * scale, np.abs(got - want).max() / scale


def car7_by_hand(v, bars=None, ratio=(1.0, 1.0)):
    """M, C, K of the 7-DOF car (z_b, φ, θ, z_fl, z_fr, z_rl, z_rr), written out by hand.

    Corner i at (x_i, y_i) moves by z_b + y_i·φ − x_i·θ; its suspension
    (stiffness k·ρ², damping c·ρ² with motion ratio ρ) spans corner and wheel,
    its tyre wheel and road. A bar's twist is (Δ_l − Δ_r)/t with Δ the two
    suspension extensions: φ − (z_l − z_r)/t.
    """
    a, b, tf, tr = v["a"], v["b"], v["B_f"], v["B_r"]
    out = []
    for spring, tyre in ((("k_f", "k_r"), "k_t"), (("c_f", "c_r"), "c_t")):
        sf, sr = v[spring[0]] * ratio[0] ** 2, v[spring[1]] * ratio[1] ** 2
        kt = v[tyre]
        K = np.zeros((7, 7))
        K[0, 0] = 2 * sf + 2 * sr
        K[0, 2] = K[2, 0] = -2 * sf * a + 2 * sr * b
        K[1, 1] = sf * tf**2 / 2 + sr * tr**2 / 2
        K[2, 2] = 2 * sf * a**2 + 2 * sr * b**2
        for i, (s, x, y) in enumerate([(sf, a, tf / 2), (sf, a, -tf / 2), (sr, -b, tr / 2), (sr, -b, -tr / 2)]):
            w = 3 + i
            K[w, w] = s + kt
            K[w, 0] = K[0, w] = -s
            K[w, 1] = K[1, w] = -s * y
            K[w, 2] = K[2, w] = s * x
        out.append(K)
    K, C = out
    if bars:
        for k_bar, t, left, right in ((bars["k_bf"], tf, 3, 4), (bars["k_br"], tr, 5, 6)):
            K[1, 1] += k_bar
            K[1, left] -= k_bar / t
            K[left, 1] -= k_bar / t
            K[1, right] += k_bar / t
            K[right, 1] += k_bar / t
            K[left, left] += k_bar / t**2
            K[right, right] += k_bar / t**2
            K[left, right] -= k_bar / t**2
            K[right, left] -= k_bar / t**2
    M = np.diag([v["m_b"], v["I_x"], v["I_y"], v["m_uf"], v["m_uf"], v["m_ur"], v["m_ur"]])
    return M, C, K


@pytest.mark.slow
def test_a_symmetric_roll_plane_body_on_one_shared_k_generates_and_matches_by_hand(tmp_path):
    module = _generated(tmp_path, ROLL_PLANE, "rollplane")
    v = {"m": 900.0, "I": 450.0, "k": 3.3e4, "c": 2.1e3, "w": 0.7}
    so = module.second_order(v)
    _close(so.M, np.diag([v["m"], v["I"]]))
    _close(so.K, np.array([[2 * v["k"], 0.0], [0.0, 2 * v["k"] * v["w"] ** 2]]))
    _close(so.C, np.array([[2 * v["c"], 0.0], [0.0, 2 * v["c"] * v["w"] ** 2]]))
    batch = module.state_space_batch({n: np.full(3, x) for n, x in v.items()})
    _close(batch.A[1], module.state_space(v).A)


@pytest.mark.slow
def test_a_7dof_car_with_shared_left_right_parameters_generates_and_matches_by_hand(tmp_path):
    module = _generated(tmp_path, car7(), "car7")
    M, C, K = car7_by_hand(VALUES)
    so = module.second_order(VALUES)
    _close(so.M, M)
    _close(so.C, C)
    _close(so.K, K)


@pytest.mark.slow
def test_anti_roll_bars_enter_k_as_their_energy_says_and_set_the_roll_frequency(tmp_path):
    module = _generated(tmp_path, car7(bars=True, name="car7bars"), "car7bars")
    values = VALUES | BARS
    M, C, K = car7_by_hand(VALUES, BARS)
    so = module.second_order(values)
    _close(so.K, K)
    _close(so.C, C)
    # The bar's rate k_bar/t² on the difference of the two wheels, and k_bar itself in the roll row.
    without = module.second_order(values | {"k_bf": 0.0, "k_br": 0.0}).K
    assert so.K[3, 3] - without[3, 3] == pytest.approx(BARS["k_bf"] / VALUES["B_f"] ** 2, rel=1e-14)
    assert so.K[1, 1] - without[1, 1] == pytest.approx(BARS["k_bf"] + BARS["k_br"], rel=1e-12)
    assert module.ELEMENT_ROLES["bar_f"] == "anti_roll_bar" and module.ELEMENT_PARAMETERS["bar_f"]["stiffness"] == "k_bf"
    # Roll frequency: with (nearly) massless wheels the roll mode is the body on each axle's roll
    # stiffness, springs and bar in series with the tyres. The wheels' 1e-4 kg shift it by ~1e-8.
    light = values | {"m_uf": 1e-4, "m_ur": 1e-4, "c_f": 0.0, "c_r": 0.0, "c_t": 0.0}
    light_so = module.second_order(light)
    omega = np.sqrt(linalg.eigh(light_so.K, light_so.M, eigvals_only=True))
    axles = []
    for k, k_bar, t in (("k_f", "k_bf", "B_f"), ("k_r", "k_br", "B_r")):
        spring, tyre = light[k] * light[t] ** 2 / 2 + light[k_bar], light["k_t"] * light[t] ** 2 / 2
        axles.append(spring * tyre / (spring + tyre))
    closed = np.sqrt(sum(axles) / light["I_x"])
    assert np.min(np.abs(omega - closed)) / closed < 1e-6
    # and the bars stiffen roll alone: the mode nearest the closed form without bars is lower.
    bare = module.second_order(light | {"k_bf": 0.0, "k_br": 0.0})
    assert np.sqrt(linalg.eigh(bare.K, bare.M, eigvals_only=True)).min() < closed


def test_motion_ratios_scale_spring_and_damper_by_the_ratio_squared():
    d = derive(parse_spec(car7(ratios=True), source="car7"))
    values = VALUES | {"i_f": 0.6, "i_r": 0.7}
    subs = {d.spec.symbol(n): x for n, x in values.items()}
    M, C, K = car7_by_hand(VALUES, ratio=(0.6, 0.7))
    _close(np.array(d.K.subs(subs), dtype=float), K)
    _close(np.array(d.C.subs(subs), dtype=float), C)
    # The actuator acts along the element: F is the extension's gradient, unscaled.
    plain = derive(parse_spec(car7(), source="car7"))
    assert (d.F - plain.F).is_zero_matrix


def test_bad_anti_roll_bars_and_ratios_are_each_named():
    text = car7(bars=True, ratios=True).replace('right = "suspension_fr"', 'right = "suspension_fl"')
    text = text.replace('right = "suspension_rr"', 'right = "tyre_rr"')
    text = text.replace('spring_ratio = "i_f"', 'spring_ratio = "k_f"', 1)
    with pytest.raises(Exception) as info:
        parse_spec(text, source="bad")
    problems = info.value.problems
    assert any("bar_f" in p and "same element" in p for p in problems)
    assert any("bar_r" in p and "no end at a named body point" in p for p in problems)
    assert any("spring_ratio" in p and "k_f is a stiffness parameter" in p for p in problems)
    weak = car7(bars=True).replace('name = "B_r"\nkind = "length"\nrange = "positive"\n', 'name = "B_r"\nkind = "length"\n')
    with pytest.raises(Exception) as info:
        parse_spec(weak, source="weak")
    assert info.value.problems == ['anti_roll_bars[1] (bar_r): the track B_r divides the bar\'s stiffness, and B_r may '
                                   'be zero or negative (declare range = "positive")']


@pytest.mark.parametrize("old, new, where", [
    ('"k2"', '"t"', "parameters[8]"), ('"y5"', '"t"', "coordinates[4]"), ('"wheel1"', '"np"', "bodies[1]"),
    ('"suspension1"', '"rows"', "elements[1]"), ('"k2"', '"planes"', "parameters[8]"),
    ('"k2"', '"good"', "parameters[8]")])
def test_a_reserved_name_is_one_problem_not_a_cascade(old, new, where):
    from fullcar.derive.spec import model_path

    with pytest.raises(Exception) as info:
        parse_spec(model_path("full8").read_text().replace(old, new), source="reserved")
    name = new.strip('"')
    assert info.value.problems == [f"{where}: name '{name}' is reserved: the generated code uses it"]


@pytest.mark.slow
def test_the_default_car_carries_its_two_tracks_and_no_bar_onto_a_per_axle_model(tmp_path):
    """Reference: the default car's source, Minaker's example: tracks 1.595 m front and
    1.631 m rear, no anti-roll bar; its one-tread models keep the mean, 1.613 m."""
    from fullcar.errors import InputError
    from fullcar.parameters import default_car, default_parameters, validate

    module = _generated(tmp_path, car7(bars=True, name="car7axles"), "car7axles")
    params = default_parameters(module)
    assert (params["B_f"], params["B_r"]) == (1.595, 1.631)
    assert (params["k_bf"], params["k_br"]) == (0.0, 0.0)
    assert "front track" in params.entry("B_f").source
    assert default_parameters("full7")["B"] == default_car()["B"] == 1.613
    with pytest.raises(InputError, match="the front track is 1.7 m, the set states 1.595 m"):
        validate(params.to_dict() | {"B_f": 1.7}, module, checks=default_car().checks)


@pytest.mark.slow
def test_a_spring_behind_a_motion_ratio_takes_the_wheel_rate_over_its_square(tmp_path):
    """Reference: the spring's energy ½k(ρΔ)²: the same wheel rate k_wheel needs k = k_wheel/ρ²."""
    from fullcar.errors import InputError
    from fullcar.parameters import default_car, default_parameters, load_parameter_set, parameter_template

    text = car7(ratios=True, name="car7ratio").replace('spring_ratio = "i_f"', "spring_ratio = 0.5")
    text = text.replace('damper_ratio = "i_f"', "damper_ratio = 0.5")
    text = text.replace('[[parameters]]\nname = "i_f"\nkind = "ratio"\n\n', "")
    module = _generated(tmp_path, text, "car7ratio")
    with pytest.raises(InputError, match="no rule gives the motion ratio i_r"):
        default_parameters(module)
    params = load_parameter_set(text=parameter_template(module))
    car = default_car()
    assert (params["k_f"], params["c_f"]) == (car["k2"] / 0.25, car["c2"] / 0.25)
    assert (params["i_r"], params["k_r"]) == (1.0, car["k6"])
    assert params.entry("i_r").source.startswith("template:")
    # the wheel sees the car's own rate
    K = module.second_order(params).K
    assert K[3, 3] == pytest.approx(car["k2"] + car["k1"], rel=1e-14)


def _stiffness(text, values):
    d = derive(parse_spec(text, source="car"))
    return np.array(d.K.subs({d.spec.symbol(n): x for n, x in values.items()}), dtype=float)


def test_a_bar_on_a_suspension_written_upside_down_still_twists_with_roll():
    """Reference: car7_by_hand (the bar's energy ½k_bar(φ − (z_l − z_r)/t)²), whichever way each
    element names its ends: the bar twists with the body-side deflections, not the extensions."""
    values = VALUES | BARS
    normal = car7(bars=True)
    flipped = normal.replace('upper = "body.fr"\nlower = "wheel_fr"', 'upper = "wheel_fr"\nlower = "body.fr"')
    assert flipped != normal
    K = _stiffness(flipped, values)
    _close(K, _stiffness(normal, values))
    _close(K, car7_by_hand(VALUES, BARS)[2])


def test_a_diagonal_bar_and_a_bar_across_two_bodies_are_each_one_problem():
    diagonal = car7(bars=True).replace('right = "suspension_fr"', 'right = "suspension_rr"')
    diagonal = diagonal.replace('left = "suspension_rl"\nright = "suspension_rr"',
                                'left = "suspension_rl"\nright = "suspension_fr"')
    with pytest.raises(Exception) as info:
        parse_spec(diagonal, source="diagonal")
    assert info.value.problems == [
        "anti_roll_bars[0] (bar_f): its ends body.fl (x = a) and body.rr (x = -b) are not on one axle: "
        "a bar ties the left and right corners at the same x",
        "anti_roll_bars[1] (bar_r): its ends body.rl (x = -b) and body.fr (x = a) are not on one axle: "
        "a bar ties the left and right corners at the same x"]
    # The right end on a wheel: tyre_fr attached at a point of wheel_fr, on the same axle.
    across = car7(bars=True).replace('heave = "z_fr"\n', 'heave = "z_fr"\n\n[[bodies.points]]\nname = "hub"\n'
                                     'x = "a"\ny = "-B_f/2"\n')
    across = across.replace('upper = "wheel_fr"\nlower = "road.r_fr"', 'upper = "wheel_fr.hub"\nlower = "road.r_fr"')
    across = across.replace('right = "suspension_fr"', 'right = "tyre_fr"')
    with pytest.raises(Exception) as info:
        parse_spec(across, source="across")
    assert info.value.problems == [
        "anti_roll_bars[0] (bar_f): the bar's body points, body.fl (left) and wheel_fr.hub (right), are on "
        "different bodies: a bar is mounted on one body, its two ends at one named point of that body each"]


ROLL_BAR_PER_SIDE = """[model]
name = "rollbar"

[[parameters]]
name = "m"
kind = "mass"
[[parameters]]
name = "I"
kind = "inertia"
[[parameters]]
name = "m_w"
kind = "mass"
[[parameters]]
name = "k"
kind = "stiffness"
[[parameters]]
name = "k_t"
kind = "stiffness"
[[parameters]]
name = "k_bar"
kind = "torsion_stiffness"
[[parameters]]
name = "w_l"
kind = "length"
range = "positive"
[[parameters]]
name = "w_r"
kind = "length"
range = "positive"

[[coordinates]]
name = "z"
kind = "translation"
[[coordinates]]
name = "phi"
kind = "rotation"
[[coordinates]]
name = "z_l"
kind = "translation"
[[coordinates]]
name = "z_r"
kind = "translation"

[[road_inputs]]
name = "r_l"
[[road_inputs]]
name = "r_r"

[[bodies]]
name = "body"
mass = "m"
heave = "z"
roll = "phi"
roll_inertia = "I"
[[bodies.points]]
name = "left"
y = "w_l"
[[bodies.points]]
name = "right"
y = "-w_r"

[[bodies]]
name = "wheel_l"
mass = "m_w"
heave = "z_l"
[[bodies]]
name = "wheel_r"
mass = "m_w"
heave = "z_r"

[[elements]]
name = "spring_l"
role = "suspension"
upper = "body.left"
lower = "wheel_l"
stiffness = "k"
[[elements]]
name = "spring_r"
role = "suspension"
upper = "body.right"
lower = "wheel_r"
stiffness = "k"
[[elements]]
name = "tyre_l"
role = "tyre"
upper = "wheel_l"
lower = "road.r_l"
stiffness = "k_t"
[[elements]]
name = "tyre_r"
role = "tyre"
upper = "wheel_r"
lower = "road.r_r"
stiffness = "k_t"

[[anti_roll_bars]]
name = "bar"
left = "spring_l"
right = "spring_r"
stiffness = "k_bar"
"""


@pytest.mark.slow
def test_a_bar_over_a_track_that_is_a_sum_of_half_tracks_generates_and_matches_by_hand(tmp_path):
    """Reference: K by hand from the energy, (z, φ, z_l, z_r), half-tracks w_l left and w_r right:
    ½k(z + w_l·φ − z_l)² + ½k(z − w_r·φ − z_r)² + ½k_t(z_l² + z_r²) + ½k_bar(φ − (z_l − z_r)/t)²,
    t = w_l + w_r. The bar's rate k_bar/t² over that sum once crashed the generator."""
    module = _generated(tmp_path, ROLL_BAR_PER_SIDE, "rollbar")
    v = {"m": 900.0, "I": 450.0, "m_w": 40.0, "k": 3.3e4, "k_t": 2.0e5, "k_bar": 1.2e4, "w_l": 0.71, "w_r": 0.78}
    t = v["w_l"] + v["w_r"]
    left, right = np.array([1.0, v["w_l"], -1.0, 0.0]), np.array([1.0, -v["w_r"], 0.0, -1.0])
    bar = np.array([0.0, 1.0, -1.0 / t, 1.0 / t])
    K = (v["k"] * (np.outer(left, left) + np.outer(right, right)) + v["k_t"] * np.diag([0.0, 0.0, 1.0, 1.0])
         + v["k_bar"] * np.outer(bar, bar))
    so = module.second_order(v)
    _close(so.K, K)
    _close(so.M, np.diag([v["m"], v["I"], v["m_w"], v["m_w"]]))
    assert module.ELEMENT_ROLES["bar"] == "anti_roll_bar"
