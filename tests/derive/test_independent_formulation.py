"""The 8-DOF matrices agree with two formulations written independently of the spec machinery.

References:
1. Assembly from the corner kinematics typed here by hand: every element acts
   along a row w of "how much the element extends per unit of each
   coordinate", so K = Σ k w wᵀ, C = Σ c w wᵀ and the actuator column is w.
2. sympy.physics.mechanics: bodies in reference frames, LagrangesMethod on
   L = T − V with the springs' and dampers' forces applied as loads, linearised
   by the library's own linearizer.
"""

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics import mechanics as me


def random_values(derivation, rng):
    return {derivation.spec.symbol(n): float(rng.uniform(0.5, 2.0)) for n in derivation.spec.parameter_names}


def numeric(matrix, values):
    # xreplace, not subs: every symbol gets a number, so the entries collapse to
    # numbers as the tree is rebuilt, without subs' pattern matching.
    return np.array(matrix.xreplace(values), dtype=float)


def test_full8_matches_hand_assembly_from_corner_kinematics(derivations):
    d = derivations["full8"]
    s = {n: d.spec.symbol(n) for n in d.spec.parameter_names}
    b = s["B"] / 2
    # Extension of each element per unit of (y1..y8): body corner minus wheel,
    # wheel minus road, seat minus seat mount. Corners: 1 LF, 2 RF, 3 LR, 4 RR.
    corners = [(b, -s["L1"]), (-b, -s["L1"]), (b, s["L2"]), (-b, s["L2"])]
    rows, ks, cs, road_of = [], [], [], []
    for i, (roll, pitch) in enumerate(corners):
        tyre = [0] * 8
        tyre[i] = 1
        rows.append(tyre); ks.append(s[f"k{2 * i + 1}"]); cs.append(s[f"c{2 * i + 1}"]); road_of.append(i)
        susp = [0] * 8
        susp[i] = -1
        susp[4], susp[5], susp[6] = 1, roll, pitch
        rows.append(susp); ks.append(s[f"k{2 * i + 2}"]); cs.append(s[f"c{2 * i + 2}"]); road_of.append(None)
    seat = [0, 0, 0, 0, -1, -s["L3"], -s["L4"], 1]
    rows.append(seat); ks.append(s["k9"]); cs.append(s["c9"]); road_of.append(None)
    W = sp.Matrix(rows)
    K = W.T * sp.diag(*ks) * W
    C = W.T * sp.diag(*cs) * W
    M = sp.diag(*[s[f"m{i}"] for i in range(1, 9)])
    F = sp.Matrix.hstack(*[W[2 * i + 1, :].T for i in range(4)])
    K_r = sp.zeros(8, 4)
    C_r = sp.zeros(8, 4)
    for e, road in enumerate(road_of):
        if road is not None:
            K_r[:, road] = ks[e] * W[e, :].T
            C_r[:, road] = cs[e] * W[e, :].T
    rng = np.random.default_rng(8)
    for _ in range(3):
        v = random_values(d, rng)
        for name, ours, theirs in [("M", d.M, M), ("C", d.C, C), ("K", d.K, K), ("F", d.F, F),
                                   ("K_r", d.K_r, K_r), ("C_r", d.C_r, C_r)]:
            np.testing.assert_allclose(numeric(ours, v), numeric(theirs, v), rtol=1e-13, atol=1e-13, err_msg=name)


def test_full8_matches_sympy_mechanics_lagranges_method(derivations):
    d = derivations["full8"]
    s = {n: sp.Symbol(n, positive=True) for n in d.spec.parameter_names}
    q = me.dynamicsymbols("y1:9")
    qd = [me.dynamicsymbols(f"y{i}", 1) for i in range(1, 9)]
    u = sp.symbols("u1:5")
    r = sp.symbols("y01:05")
    rd = sp.symbols("y01_dot:05_dot")
    t = me.dynamicsymbols._t
    N = me.ReferenceFrame("N")  # x forward, y left, z up
    O = me.Point("O")
    O.set_vel(N, 0)
    body_frame = N.orientnew("body", "Body", (q[6], q[5], 0), "YXZ")  # pitch, then roll
    G = O.locatenew("G", q[4] * N.z)
    G.set_vel(N, G.pos_from(O).dt(N))
    body = me.RigidBody("body", G, body_frame, s["m5"],
                        (me.inertia(body_frame, s["m6"], s["m7"], 1), G))
    b = s["B"] / 2
    offsets = [(s["L1"], b), (s["L1"], -b), (-s["L2"], b), (-s["L2"], -b)]
    corners = [G.locatenew(f"P{i}", x * body_frame.x + y * body_frame.y) for i, (x, y) in enumerate(offsets)]
    mount = G.locatenew("S", -s["L4"] * body_frame.x + s["L3"] * body_frame.y)
    particles, potential, loads = [], 0, []
    for i in range(4):
        wheel = O.locatenew(f"W{i}", q[i] * N.z)
        wheel.set_vel(N, wheel.pos_from(O).dt(N))
        particles.append(me.Particle(f"wheel{i}", wheel, s[f"m{i + 1}"]))
        for P in corners:
            P.set_vel(N, P.pos_from(O).dt(N))
        ext = corners[i].pos_from(O).dot(N.z) - q[i]
        ext_rate = ext.diff(t)
        tyre_ext = q[i] - r[i]
        potential += s[f"k{2 * i + 2}"] * ext**2 / 2 + s[f"k{2 * i + 1}"] * tyre_ext**2 / 2
        damper = s[f"c{2 * i + 2}"] * ext_rate
        # Suspension: damper force and actuator force act up on the corner and down on the wheel.
        loads += [(corners[i], (-damper + u[i]) * N.z), (wheel, (damper - u[i]) * N.z)]
        loads.append((wheel, -s[f"c{2 * i + 1}"] * (qd[i] - rd[i]) * N.z))
    mount.set_vel(N, mount.pos_from(O).dt(N))
    seat = O.locatenew("Z", q[7] * N.z)
    seat.set_vel(N, seat.pos_from(O).dt(N))
    particles.append(me.Particle("seat", seat, s["m8"]))
    seat_ext = q[7] - mount.pos_from(O).dot(N.z)
    potential += s["k9"] * seat_ext**2 / 2
    seat_force = s["c9"] * seat_ext.diff(t)
    loads += [(seat, -seat_force * N.z), (mount, seat_force * N.z)]
    for p in particles:
        p.potential_energy = 0
    body.potential_energy = potential
    L = me.Lagrangian(N, body, *particles)
    lm = me.LagrangesMethod(L, q, forcelist=loads, frame=N)
    lm.form_lagranges_equations()
    # Linearise by hand from the library's M(q) and forcing f(q, q̇, u, r): M q̈ = f.
    # The coordinates and their rates become plain symbols first: the same
    # expressions, but differentiating by a Symbol is far cheaper than by a
    # function of t.
    q_plain, qd_plain = sp.symbols("q1:9"), sp.symbols("qd1:9")
    # xreplace matches whole subtrees from the top, so q̇ = Derivative(q, t) is renamed as a whole.
    plain = dict(zip(q, q_plain)) | dict(zip(qd, qd_plain))
    rest = {x: 0 for x in q_plain + qd_plain}
    mass = lm.mass_matrix.xreplace(plain).xreplace(rest)
    forcing = lm.forcing.xreplace(plain)
    assert not forcing.atoms(sp.Derivative, AppliedUndef), "a function of t escaped the renaming"
    K = -forcing.jacobian(q_plain).xreplace(rest)
    C = -forcing.jacobian(qd_plain).xreplace(rest)
    F = forcing.jacobian(u).xreplace(rest)
    tyre_forcing = forcing.jacobian(r).xreplace(rest)
    rng = np.random.default_rng(88)
    v = random_values(d, rng)
    v_named = {s[str(k)]: val for k, val in v.items()}
    for name, ours, theirs in [("M", d.M, mass), ("K", d.K, K), ("C", d.C, C), ("F", d.F, F),
                               ("K_r", d.K_r, tyre_forcing)]:
        np.testing.assert_allclose(numeric(ours, v), numeric(theirs, v_named), rtol=1e-12, atol=1e-12, err_msg=name)
