"""Benchmark: the simulation with limits against SciPy's solve_ivp with events and, per sample, the linear lsim.

Run: ``.venv/bin/python benchmarks/bench_nonlinear.py [--quick]``
(sets OPENBLAS_NUM_THREADS=1 before NumPy loads: every figure is single-threaded; each timing is one run
after one untimed warm-up call, CPU time and wall time both printed).

What a user would otherwise run is ``scipy.integrate.solve_ivp`` on the same piecewise-linear system with a
terminal event on every switching surface (restarted there), and for the cost of a sample the linear
``scipy.signal.lsim``. Every result is checked equal first (states, relative to each state's peak).

1. The paper's step: full8 with the default car's limits (stops, tyre lift-off, the asymmetric dampers),
   passive, a 5 cm step on the left track at 20 m/s met at 0.1 s, 5 s at 1 kHz, by
   :func:`fullcar.analysis.nonlinear.simulate_limits`; against solve_ivp (DOP853, rtol 1e-12) on the
   physics written out (the same ideal-step impulse E·h, none for a lifted tyre), and against ``lsim`` of
   the linear car on the same 5001 samples (cost per sample).
2. A rough road: full8 with stops and lift-off (linear dampers) on an ISO 8608 class E road at 25 m/s,
   10 s at 1 kHz (first-order hold), against solve_ivp (DOP853, rtol 1e-12) on its first ``T_REF`` s
   (its cost grows in proportion to the simulated time and the events; the 10 s figure is that time
   scaled, stated as such).
3. Realisations batched in one call against one realisation (class C, 20 m/s, 2 s).
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy import signal  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from fullcar.analysis.nonlinear import simulate_limits  # noqa: E402
from fullcar.limits import default_limits, static_element_forces  # noqa: E402
from fullcar.road import RoadSpectrum, step, wheel_realisations  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402


def timed(f):
    """(result, wall s, CPU s) of one run of f after one untimed warm-up run."""
    f()
    wall, cpu = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - wall, time.process_time() - cpu


def ivp_step(car, limits, event, t_eval, method="DOP853", rtol=1e-12, atol=1e-15):
    """An event of ideal steps: the physics written out (linear car; tyre load clipped at 0; the stops' and
    the damper curves' forces), solve_ivp with a terminal event on every switching surface, restarted there;
    at each step the state jumps by E·h (the tyre damper's impulse), except a lifted tyre's or, for a tyre
    that only pushes, a step down."""
    module = car.module
    A, _, G = car.state_space()
    M, *_ = car.second_order()
    W, E, k, c = module.element_kinematics(car.params)
    static = static_element_forces(car)
    nq, nr = len(module.COORDINATES), G.shape[1] // 2
    Minv = np.linalg.inv(M)
    corners = [(module.ELEMENTS.index(cn["tyre"]), module.ELEMENTS.index(cn["suspension"]),
                list(module.ROAD_INPUTS[:nr]).index(cn["road"]), lim)
               for cn, lim in zip(module.CORNERS, limits.corners)]
    r_now = np.zeros(nr)

    def values(x):
        q, qd = x[:nq], x[nq:]
        return [(static[et] - k[et] * (W[et] @ q + E[et] @ r_now) - c[et] * (W[et] @ qd), W[es] @ q + E[es] @ r_now,
                 W[es] @ qd) for et, es, _, _ in corners]

    def rhs(t, x):
        dx = A @ x + G[:, :nr] @ r_now
        for (et, es, _, lim), (load, travel, rate) in zip(corners, values(x)):
            push = (max(0.0, load) - load) if lim.tyre_lift_off else 0.0
            dx[nq:] += Minv @ W[et] * push + Minv @ W[es] * (lim.stop_force(travel) + c[es] * rate
                                                              - lim.damper_force(rate, c[es]))
        return dx

    surfaces = []
    for j, (_, _, _, lim) in enumerate(corners):
        surfaces += [(j, 0, 0.0)] if lim.tyre_lift_off else []
        surfaces += [(j, 1, -lim.bump_clearance - p) for p, _ in lim.bump_stop]
        surfaces += [(j, 1, lim.rebound_clearance + p) for p, _ in lim.rebound_stop]
        surfaces += [(j, 2, v) for v, _ in (lim.damper or [])[1:-1]]

    def make(s, direction):
        def g(t, x):
            return values(x)[s[0]][s[1]] - s[2]
        g.terminal, g.direction = True, direction
        return g

    def leaving(events, t, x, fired):
        """Where the state sits on a surface (just crossed, or exactly on it), the next crossing is the
        other way: it leaves it now."""
        probe = x + 1e-9 * rhs(t, x)
        directions = [0.0] * len(surfaces)
        for i, g in enumerate(events):
            now = g(t, x)
            if i in fired or now == 0.0:
                directions[i] = -np.sign(g(t + 1e-9, probe) - now)
        return directions

    jumps = event.jumps()
    x, t0, out = np.zeros(A.shape[0]), 0.0, np.empty((t_eval.size, A.shape[0]))
    stops = sorted({when for when, _, _ in jumps if when < t_eval[-1]} | {float(t_eval[-1])})
    for stop in stops:
        directions = leaving([make(s, 0.0) for s in surfaces], t0, x, [])
        while t0 < stop:
            if not (x.any() or r_now.any()):  # at rest on a flat road the car stays there (and on v = 0)
                out[(t_eval >= t0) & (t_eval <= stop)] = 0.0
                t0 = stop
                break
            events = [make(s, d) for s, d in zip(surfaces, directions)]
            sol = solve_ivp(rhs, (t0, stop), x, method=method, rtol=rtol, atol=atol, events=events,
                            dense_output=True)
            x, t_new = sol.y[:, -1], sol.t[-1]
            keep = (t_eval >= t0) & (t_eval <= t_new)
            if keep.any():
                out[keep] = sol.sol(t_eval[keep]).T if t_new > t0 else x
            fired = [i for i, te in enumerate(sol.t_events or []) if te.size]
            directions = leaving(events, t_new, x, fired)
            t0 = t_new
        for when, column, height in jumps:
            if when == stop:
                loads = values(x)
                for j, (_, _, col, lim) in enumerate(corners):
                    if col == column and lim.tyre_lift_off and not (loads[j][0] > 0 and height > 0):
                        break
                else:
                    x = x + G[:, nr + column] * height
                r_now[column] += height
        if stop < t_eval[-1]:
            at = t_eval == stop  # the states are reported right-continuous
            out[at] = x
    return out


def ivp_sampled(car, limits, road, dt, t_end, method="DOP853", rtol=1e-12, atol=1e-15):
    """A sampled road (first-order hold): the physics written out (linear car + clipped tyre loads + stop
    forces, linear dampers), solve_ivp with a terminal event on every switching surface, restarted there."""
    module = car.module
    A, _, G = car.state_space()
    M, *_ = car.second_order()
    W, E, k, c = module.element_kinematics(car.params)
    static = static_element_forces(car)
    nq, nr = len(module.COORDINATES), G.shape[1] // 2
    Minv = np.linalg.inv(M)
    corners = [(module.ELEMENTS.index(cn["tyre"]), module.ELEMENTS.index(cn["suspension"]), lim)
               for cn, lim in zip(module.CORNERS, limits.corners)]
    times = np.arange(road.shape[0]) * dt
    slopes = np.diff(road, axis=0) / dt

    def w(t):
        k_ = min(int(t / dt), road.shape[0] - 2)
        return np.concatenate([road[k_] + (t - k_ * dt) * slopes[k_], slopes[k_]])

    def values(t, x):
        wt = w(t)
        q, qd = x[:nq], x[nq:]
        return wt, [(static[et] - k[et] * (W[et] @ q + E[et] @ wt[:nr]) - c[et] * (W[et] @ qd + E[et] @ wt[nr:]),
                     W[es] @ q) for et, es, _ in corners]

    def rhs(t, x):
        wt, vals = values(t, x)
        dx = A @ x + G @ wt
        for (et, es, lim), (load, travel) in zip(corners, vals):
            dx[nq:] += Minv @ W[et] * (max(0.0, load) - load) + Minv @ W[es] * lim.stop_force(travel)
        return dx

    surfaces = []
    for j, (_, _, lim) in enumerate(corners):
        surfaces += [(j, 0, 0.0)] + [(j, 1, -lim.bump_clearance - p) for p, _ in lim.bump_stop] + \
            [(j, 1, lim.rebound_clearance + p) for p, _ in lim.rebound_stop]

    def make(s, direction):
        def g(t, x):
            return values(t, x)[1][s[0]][s[1]] - s[2]
        g.terminal, g.direction = True, direction
        return g

    x = -np.linalg.solve(A, G[:, :nr]) @ road[0]
    t0, directions, out_t, out_x = 0.0, [0.0] * len(surfaces), [], []
    t_eval = times[times <= t_end]
    while t0 < t_end:
        events = [make(s, d) for s, d in zip(surfaces, directions)]
        sol = solve_ivp(rhs, (t0, t_end), x, method=method, rtol=rtol, atol=atol, events=events, dense_output=True)
        keep = (t_eval >= t0) & (t_eval <= sol.t[-1])
        out_t.append(t_eval[keep])
        out_x.append(sol.sol(t_eval[keep]).T if keep.any() else np.zeros((0, A.shape[0])))
        x, t_new = sol.y[:, -1], sol.t[-1]
        directions = [0.0] * len(surfaces)
        for i, te in enumerate(sol.t_events or []):
            if te.size:
                directions[i] = -np.sign(events[i](t_new + 1e-9, x + 1e-9 * rhs(t_new, x)) - events[i](t_new, x))
        t0 = t_new
    t_all, x_all = np.concatenate(out_t), np.concatenate(out_x)
    _, idx = np.unique(t_all, return_index=True)
    return x_all[idx]


def _relative(a, b):
    return float((np.abs(a - b).max(axis=0) / np.maximum(np.abs(b).max(axis=0), 1e-300)).max())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 s of rough road, 0.05 s of solve_ivp, 100 roads")
    args = parser.parse_args()
    duration, t_ref, many = (2.0, 0.05, 100) if args.quick else (10.0, 0.1, 1000)
    car = Vehicle("full8")
    print(f"fullcar simulate_limits vs scipy {scipy.__version__} solve_ivp and lsim, numpy {np.__version__}, "
          f"Python {platform.python_version()}, OPENBLAS_NUM_THREADS=1; load average "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min)")

    limits = default_limits(car)
    event = step(0.05, car.road_input_positions(), 20.0, start=0.1, side="left")
    t = np.arange(0.0, 5.0 + 5e-4, 1e-3)
    ours, wall, cpu = timed(lambda: simulate_limits(car, event, t, limits))
    start_wall, start_cpu = time.perf_counter(), time.process_time()
    reference = ivp_step(car, limits, event, t)
    ivp_wall, ivp_cpu = time.perf_counter() - start_wall, time.process_time() - start_cpu
    error = _relative(ours.states[0], reference)
    assert error < 1e-8, f"simulate_limits and solve_ivp differ by {error:.1e} of a state's peak"
    A_, _, G_ = car.state_space()
    nr = G_.shape[1] // 2
    r = event.displacement(t)
    linear = signal.StateSpace(A_, G_[:, :nr], np.eye(A_.shape[0]), np.zeros((A_.shape[0], nr)))
    _, lsim_wall, lsim_cpu = timed(lambda: signal.lsim(linear, r, t, interp=True))
    n = t.size
    print(f"1. the paper's step, 5 s at 1 kHz, full8, default limits: simulate_limits {cpu * 1e3:.0f} ms CPU "
          f"({wall * 1e3:.0f} ms wall), {ours.switches} split steps; solve_ivp DOP853 rtol 1e-12 with events "
          f"{ivp_cpu:.1f} s CPU ({ivp_wall:.1f} s wall) -> {ivp_cpu / cpu:.0f}x slower; equal to {error:.1e} of each "
          f"state's peak; {cpu / n * 1e6:.1f} us per sample, {cpu / lsim_cpu:.2f}x lsim's "
          f"{lsim_cpu / n * 1e6:.1f} us on the linear car (no limits)")

    rough = default_limits(car).replace_all(damper=None)
    fs, speed = 1000.0, 25.0
    road = wheel_realisations(RoadSpectrum.from_class("E"), car.road_input_positions(), speed * duration, speed / fs,
                              seed=7)[0]
    ours, wall, cpu = timed(lambda: simulate_limits(car, road, 1 / fs, rough, start="static"))
    n_ref = int(round(t_ref * fs)) + 1
    start_wall, start_cpu = time.perf_counter(), time.process_time()
    reference = ivp_sampled(car, rough, road[:n_ref + 1], 1 / fs, t_ref)
    ivp_cpu = time.process_time() - start_cpu
    error = _relative(ours.states[0, :reference.shape[0]], reference)
    assert error < 1e-8, f"simulate_limits and solve_ivp differ by {error:.1e} of a state's peak"
    scaled = ivp_cpu * duration / t_ref
    print(f"2. class E at 25 m/s, {duration:g} s at 1 kHz, stops and lift-off: simulate_limits {cpu:.2f} s CPU "
          f"({wall:.2f} s wall), {ours.switches} split steps; solve_ivp DOP853 rtol 1e-12 with events on the first "
          f"{t_ref:g} s {ivp_cpu:.1f} s CPU, scaled to {duration:g} s {scaled:.0f} s -> {scaled / cpu:.0f}x slower; "
          f"equal on that stretch to {error:.1e} of each state's peak")

    roads = wheel_realisations(RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0 * 2.0, 20.0 / fs,
                               realisations=many, seed=3)
    one, _, t_one = timed(lambda: simulate_limits(car, roads[:1], 1 / fs, rough, start="static"))
    batch, _, t_batch = timed(lambda: simulate_limits(car, roads, 1 / fs, rough, start="static"))
    print(f"3. {many} realisations x 2 s at 1 kHz (class C, 20 m/s, stops and lift-off) batched: {t_batch:.2f} s "
          f"CPU, {t_batch / many * 1e3:.1f} ms per realisation against {t_one * 1e3:.0f} ms for one alone "
          f"({t_one * many / t_batch:.1f}x); {batch.switches} split steps; first realisation equal to the lone "
          f"run: {np.abs(batch.states[0] - one.states[0]).max():.1e}")


if __name__ == "__main__":
    main()
