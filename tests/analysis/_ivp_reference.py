"""An independent reference for simulations with limits: SciPy's Radau with events at every switching surface.

The right-hand side is written from the physics, not from fullcar.analysis.nonlinear: the linear car
ẋ = A x + G w(t) plus, per corner, the tyre's load clipped at 0 (N = max(0, N₀ + n)) and the stops' force
(CornerLimits.stop_force), each entering q̈ through M⁻¹ W_eᵀ. Integration stops at each event (a tyre's
load through 0, a travel through a knot of a stop curve, a breakpoint of the road) and restarts there.
"""

import numpy as np
from scipy.integrate import solve_ivp

from fullcar.limits import static_element_forces


def reference(car, limits, event, t_end, t_eval, rtol=1e-10, atol=1e-13, method="Radau"):
    module = car.module
    A, _, G = car.state_space()
    M, *_ = car.second_order()
    W, E, k, c = module.element_kinematics(car.params)
    static = static_element_forces(car)
    nq = len(module.COORDINATES)
    Minv = np.linalg.inv(M)
    nr = G.shape[1] // 2
    corners = []
    for corner, lim in zip(module.CORNERS, limits.corners):
        et, es = module.ELEMENTS.index(corner["tyre"]), module.ELEMENTS.index(corner["suspension"])
        corners.append((et, es, lim))

    assert event.kind == "bump"
    h, ell, v = event.height, event.length, event.speed
    arrival = np.nan_to_num(event.arrival, nan=np.inf)
    omega = 2 * np.pi * v / ell

    def road(t):
        """The haversine bump written out: h (1 − cos Ω(t − a)) / 2 while a wheel is on it."""
        s = t - arrival
        inside = (s >= 0) & (s <= ell / v)
        return np.concatenate([np.where(inside, h * (1 - np.cos(omega * s)) / 2, 0.0),
                               np.where(inside, h * omega / 2 * np.sin(omega * s), 0.0)])

    def parts(t, x):
        w = road(t)
        q, qd = x[:nq], x[nq:]
        out = []
        for et, es, lim in corners:
            n = -k[et] * (W[et] @ q + E[et] @ w[:nr]) - c[et] * (W[et] @ qd + E[et] @ w[nr:])
            travel = W[es] @ q + E[es] @ w[:nr]
            out.append((static[et] + n, travel))
        return w, out

    def rhs(t, x):
        w, values = parts(t, x)
        dx = A @ x + G @ w
        for (et, es, lim), (load, travel) in zip(corners, values):
            tyre = (max(0.0, load) - load) if lim.tyre_lift_off else 0.0
            dx[nq:] += Minv @ W[et] * tyre + Minv @ W[es] * lim.stop_force(travel)
        return dx

    def jac(t, x):
        """The mode's matrix (piecewise constant): spares Radau its finite differences."""
        w, values = parts(t, x)
        J = A.copy()
        for (et, es, lim), (load, travel) in zip(corners, values):
            if lim.tyre_lift_off and load < 0:  # the correction −n cancels the tyre's stiffness and damping
                J[nq:, :nq] += np.outer(Minv @ W[et], k[et] * W[et])
                J[nq:, nq:] += np.outer(Minv @ W[et], c[et] * W[et])
            slope = (lim.stop_force(travel + 1e-7) - lim.stop_force(travel)) / 1e-7
            J[nq:, :nq] += slope * np.outer(Minv @ W[es], W[es])
        return J

    surfaces = []
    for j, (et, es, lim) in enumerate(corners):
        if lim.tyre_lift_off:
            surfaces.append((j, 0, 0.0))
        if np.isfinite(lim.bump_clearance):
            surfaces += [(j, 1, -lim.bump_clearance - p) for p, _ in lim.bump_stop]
        if np.isfinite(lim.rebound_clearance):
            surfaces += [(j, 1, lim.rebound_clearance + p) for p, _ in lim.rebound_stop]

    def make(s, direction):
        j, which, level = s

        def g(t, x):
            return parts(t, x)[1][j][which] - level
        g.terminal, g.direction = True, direction
        return g

    met = event.arrival[~np.isnan(event.arrival)]
    breaks = sorted(set(np.concatenate([met, met + ell / v]).tolist()) | {t_end})
    x = np.zeros(A.shape[0])
    t0, directions = 0.0, [0.0] * len(surfaces)
    times, states = [], []
    for stop in breaks:
        if stop <= t0:
            continue
        while t0 < stop:
            events = [make(s, d) for s, d in zip(surfaces, directions)]
            sol = solve_ivp(rhs, (t0, stop), x, method=method, rtol=rtol, atol=atol, events=events,
                            dense_output=True, **({"jac": jac} if method == "Radau" else {}))
            keep = (t_eval >= t0) & (t_eval <= sol.t[-1])
            times.append(t_eval[keep])
            states.append(sol.sol(t_eval[keep]).T if keep.any() else np.zeros((0, A.shape[0])))
            x, t_new = sol.y[:, -1], sol.t[-1]
            directions = [0.0] * len(surfaces)
            if sol.status == 1:
                for i, te in enumerate(sol.t_events):
                    if te.size:
                        slope = events[i](t_new + 1e-9, x + 1e-9 * rhs(t_new, x)) - events[i](t_new, x)
                        directions[i] = -np.sign(slope)  # next crossing of this surface goes the other way
            t0 = t_new
    t_all = np.concatenate(times)
    x_all = np.concatenate(states)
    _, idx = np.unique(t_all, return_index=True)
    return x_all[idx]
