"""Benchmark: the simulation with limits against SciPy's solve_ivp (Radau) on the same problem, one process.

Run: ``.venv/bin/python benchmarks/bench_nonlinear.py [--quick]``
(sets OPENBLAS_NUM_THREADS=1 before NumPy loads: every figure is single-threaded).

The problem: full8 (default car) with the default car's stops and tyre
lift-off (linear dampers, so the switches are the stops' and the tyres'), on
an ISO 8608 class E road at 25 m/s (rough enough that wheels leave the road
and stops are hit), sampled at 1 kHz with a first-order hold.

1. 60 s by :func:`fullcar.analysis.nonlinear.simulate_limits`.
2. The same problem by ``solve_ivp(method="Radau", rtol=1e-10, atol=1e-12)``
   with a terminal event on every switching surface (restarted there) and the
   road interpolated as the hold defines it, on the first ``T_REF`` seconds
   (its cost grows in proportion to the simulated time; the 60 s figure is
   that time scaled, stated as such), with its largest difference from 1. on
   that stretch, relative to the peak of each state: the accuracy both reach.
3. 1000 realisations of 2 s of class C at 20 m/s batched in one call, against
   one realisation.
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
from scipy.integrate import solve_ivp  # noqa: E402

from fullcar.analysis.nonlinear import simulate_limits  # noqa: E402
from fullcar.limits import default_limits, static_element_forces  # noqa: E402
from fullcar.road import RoadSpectrum, wheel_realisations  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402


def radau(car, limits, road, dt, t_end, rtol=1e-10, atol=1e-12):
    """The physics written out (linear car + clipped tyre loads + stop forces), Radau with events."""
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
        sol = solve_ivp(rhs, (t0, t_end), x, method="Radau", rtol=rtol, atol=atol, events=events, dense_output=True)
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10 s instead of 60 s, 0.2 s of Radau, 100 roads")
    args = parser.parse_args()
    duration, t_ref, many = (10.0, 0.2, 100) if args.quick else (60.0, 0.5, 1000)
    car = Vehicle("full8")
    limits = default_limits(car).replace_all(damper=None)
    fs, speed = 1000.0, 25.0
    road = wheel_realisations(RoadSpectrum.from_class("E"), car.road_input_positions(), speed * duration, speed / fs,
                              seed=7)[0]
    print(f"fullcar simulate_limits vs scipy {scipy.__version__} solve_ivp (Radau), numpy {np.__version__}, "
          f"Python {platform.python_version()}, OPENBLAS_NUM_THREADS=1")
    start = time.perf_counter()
    ours = simulate_limits(car, road, 1 / fs, limits, start="static")
    t_ours = time.perf_counter() - start
    s = ours.summary()
    print(f"1. {duration:g} s at 1 kHz, full8, stops and lift-off: {t_ours:.2f} s; {ours.switches} split steps, "
          f"{ours.time_off_ground().max():.3f} s off the ground (worst tyre), stop force peak "
          f"{s['stop_force_peak_N']:.0f} N, travel peak {s['travel_peak_m'] * 1000:.1f} mm")
    n_ref = int(round(t_ref * fs)) + 1
    start = time.perf_counter()
    reference = radau(car, limits, road[:n_ref + 1], 1 / fs, t_ref)
    t_radau = time.perf_counter() - start
    states = ours.states[0, :reference.shape[0]]
    error = (np.abs(states - reference).max(axis=0) / np.abs(reference).max(axis=0)).max()
    scaled = t_radau * duration / t_ref
    print(f"2. Radau rtol 1e-10 with events, first {t_ref:g} s: {t_radau:.1f} s, scaled to {duration:g} s: "
          f"{scaled:.0f} s -> {scaled / t_ours:.0f}x slower; largest difference on that stretch "
          f"{error:.1e} of each state's peak")
    roads = wheel_realisations(RoadSpectrum.from_class("C"), car.road_input_positions(), 20.0 * 2.0, 20.0 / fs,
                               realisations=many, seed=3)
    start = time.perf_counter()
    one = simulate_limits(car, roads[:1], 1 / fs, limits, start="static")
    t_one = time.perf_counter() - start
    start = time.perf_counter()
    batch = simulate_limits(car, roads, 1 / fs, limits, start="static")
    t_batch = time.perf_counter() - start
    print(f"3. {many} realisations x 2 s at 1 kHz (class C, 20 m/s, stops and lift-off) batched: {t_batch:.1f} s, "
          f"{t_batch / many * 1e3:.1f} ms per realisation against {t_one * 1e3:.0f} ms for one alone "
          f"({t_one * many / t_batch:.0f}x); {batch.switches} split steps; first realisation equal to the lone "
          f"run: {np.abs(batch.states[0] - one.states[0]).max():.1e}")


if __name__ == "__main__":
    main()
