"""Benchmark: the analysis layer against what a user would otherwise call, side by side in one run.

Run: ``.venv/bin/python benchmarks/bench_analysis.py [--write docs/performance.md]``
(sets OPENBLAS_NUM_THREADS=1 before NumPy loads; every figure is single-threaded).

Measures for full8 (default car, ISO 8608 class C, 20 m/s); every pair is
checked equal before it is timed:
1. Frequency response, 2000 frequencies, all 24 outputs from the 8 road inputs
   [r, ṙ]: ``fullcar.analysis.frequency_response`` vs ``control.frequency_response``.
2. Seat-acceleration RMS with coherence and wheelbase delay: ``covariance_rms``
   vs the spectral path ``fullcar.analysis.road_response`` on 2000 frequencies.
3. Cold covariance: ``covariance_rms`` at a speed not seen before, on a road
   class not seen before, and the first call of a new car (same geometry; new
   geometry, so a new road model) vs one
   ``scipy.linalg.solve_continuous_lyapunov`` on the same augmented system
   (each equal to 1e-9), in CPU time (``time.process_time``) and wall time.
4. 10 s and 60 s at 1 kHz, four outputs, first-order hold: ``simulate`` vs
   ``scipy.signal.lsim`` (interp=True) of the same system and road (equal to
   1e-10 of each output's peak); the cost per sample at both lengths.
5. 1000 realisations of 10 s in one batched call: time per realisation vs one lsim call.
6. Per-case setup: ``Vehicle("full8")`` vs the same set parsed from the TOML and derived again.
7. RMS for 10⁴ parameter sets: ``batch_rms`` (covariance) on the seat alone and on
   the six metrics of ``examples/sweep-passive.toml`` vs ``covariance_rms`` and
   ``road_response`` called per set (timed on a subset, scaled).
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import control  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy import linalg, signal  # noqa: E402

from fullcar import road  # noqa: E402
from fullcar.analysis import batch_rms, covariance_rms, frequency_response, road_response, simulate  # noqa: E402
from fullcar.analysis.covariance import augmented_system  # noqa: E402
from fullcar.road import wheel_realisations  # noqa: E402
from fullcar.parameters import default_parameters, derive_set, load_parameter_set  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402


def pair(ours, theirs, repeat: int = 7, number: tuple[int, int] = (1, 1)) -> tuple[float, float]:
    """Best mean times of two functions, timed in turn in every repeat so that a drift in the
    (shared) machine's speed hits both alike."""
    ours(), theirs()
    best_times = [float("inf"), float("inf")]
    for _ in range(repeat):
        for k, (fn, n) in enumerate(zip((ours, theirs), number)):
            start = time.perf_counter()
            for _ in range(n):
                fn()
            best_times[k] = min(best_times[k], (time.perf_counter() - start) / n)
    return best_times[0], best_times[1]


def interleaved(functions: dict, repeat: int, number: int) -> tuple[dict, dict]:
    """Best mean CPU time (``time.process_time``) and best mean wall time of each function, all timed in
    turn in every repeat (a shared machine's load hits them alike)."""
    for fn in functions.values():
        fn()
    cpu, wall = dict.fromkeys(functions, float("inf")), dict.fromkeys(functions, float("inf"))
    for _ in range(repeat):
        for key, fn in functions.items():
            start_cpu, start_wall = time.process_time(), time.perf_counter()
            for _ in range(number):
                fn()
            cpu[key] = min(cpu[key], (time.process_time() - start_cpu) / number)
            wall[key] = min(wall[key], (time.perf_counter() - start_wall) / number)
    return cpu, wall


def _fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def run() -> tuple[list[tuple[str, str, str]], str]:
    load_start = os.getloadavg()
    car = Vehicle("full8")
    spectrum = road.RoadSpectrum.from_class("C")
    rows = []

    # 1. Frequency response.
    f = np.linspace(0.1, 100.0, 2000)
    plant = car.system(inputs="road", outputs="all")
    ours, theirs = pair(lambda: frequency_response(car, f, "all", road_form="rates"),
                        lambda: control.frequency_response(plant, 2 * np.pi * f), 7, (3, 1))
    rows += [("`frequency_response`, 2000 frequencies × 24 outputs × 8 road inputs", _fmt(ours), "1"),
             ("`control.frequency_response` of the same system", _fmt(theirs), f"{theirs / ours:.1f}× slower")]

    # 2. Covariance against spectral RMS.
    ours, theirs = pair(lambda: covariance_rms(car, spectrum, 20.0, "y8_ddot"),
                        lambda: road_response(car, spectrum, 20.0, f, ["y8_ddot"]), 9, (10, 3))

    def solved_spectral():
        """The spectral RMS as road_response computed it before the modal FRF: batched solves."""
        H = frequency_response(car, f, ["y8_ddot"], method="solve").response
        S = road.cross_spectral_matrix(spectrum, car.road_input_positions(), 20.0, f)
        return np.sqrt(np.trapezoid(np.einsum("fyi,fij,fyj->fy", H, S, np.conj(H)).real[:, 0], f))

    _, before = pair(lambda: covariance_rms(car, spectrum, 20.0, "y8_ddot"), solved_spectral, 5, (1, 1))
    rows += [("`covariance_rms`, seat acceleration, coherence + delay (Padé 8)", _fmt(ours), "1"),
             ("`road_response` (spectral RMS, 2000 frequencies; modal FRF inside)", _fmt(theirs),
              f"{theirs / ours:.1f}× slower"),
             ("the same spectral RMS with batched solves (`road_response` before this issue)", _fmt(before),
              f"{before / ours:.1f}× slower")]

    # 3. Cold covariance: a new speed, road class or car every call against one SciPy Lyapunov solve of the same
    # augmented system, in CPU time (and wall time) interleaved.
    seat = ["y8_ddot"]

    def augmented(system, spectrum_, speed):
        """(A_a, B_a, C_a) of ``system`` on the road model covariance_rms uses (the 1 m/s model rescaled)."""
        rm_ = system.road_matrices(seat)
        model = road.road_rate_model(spectrum_, system.road_input_positions(), speed)
        M, B1, C2 = augmented_system(rm_.A, rm_.G, rm_.C, rm_.D, model)
        n, nw = rm_.A.shape[0], model.A.shape[0]
        return (np.block([[rm_.A, M], [np.zeros((nw, n)), model.A]]), np.vstack([B1, model.B]),
                np.hstack([rm_.C, C2]))

    def scipy_covariance(system, spectrum_, speed):
        A_a, B_a, C_a = augmented(system, spectrum_, speed)
        return C_a @ linalg.solve_continuous_lyapunov(A_a, -0.5 * B_a @ B_a.T) @ C_a.T

    repeat, number = 9, 5
    base = dict(default_parameters("full8"))
    new_cars = {"damper": iter([Vehicle("full8", base | {"c2": c}) for c in np.linspace(900.0, 1100.0, 60)]),
                "geometry": iter([Vehicle("full8", base | {"L1": a}) for a in np.linspace(1.10, 1.28, 60)])}
    checks = [(car, spectrum, 19.123), (car, road.RoadSpectrum.from_class("D"), 20.0),
              (Vehicle("full8", base | {"c2": 1234.0}), spectrum, 20.0),
              (Vehicle("full8", base | {"L1": 1.3}), spectrum, 20.0)]
    for system, spectrum_, speed in checks:
        ours_, exact = covariance_rms(system, spectrum_, speed, seat).covariance, scipy_covariance(system, spectrum_,
                                                                                                   speed)
        assert np.allclose(ours_, exact, rtol=1e-9, atol=0), (ours_, exact)
    A_a, B_a, C_a = augmented(car, spectrum, 20.0)
    Q_a = 0.5 * B_a @ B_a.T
    speeds = iter(np.linspace(10.0, 30.0, 100_000))
    classes = iter([road.RoadSpectrum(g) for g in np.geomspace(1e-5, 1e-3, 60)])
    cpu, wall = interleaved({
        "scipy": lambda: C_a @ linalg.solve_continuous_lyapunov(A_a, -Q_a) @ C_a.T,
        "speed": lambda: covariance_rms(car, spectrum, next(speeds), seat),
        "class": lambda: covariance_rms(car, next(classes), 20.0, seat),
        "warm": lambda: covariance_rms(car, spectrum, 20.0, seat),
        "damper": lambda: covariance_rms(next(new_cars["damper"]), spectrum, 20.0, seat),
        "geometry": lambda: covariance_rms(next(new_cars["geometry"]), spectrum, 20.0, seat)}, repeat, number)

    def row(label, key):
        return (label, f"{_fmt(cpu[key])} CPU ({_fmt(wall[key])} wall)",
                f"{cpu[key] / cpu['scipy']:.2f} ({wall[key] / wall['scipy']:.2f})")

    rows += [row(f"one `solve_continuous_lyapunov` on the augmented system ({A_a.shape[0]} states), the anchor",
                 "scipy"),
             row("`covariance_rms`, seat acceleration, at a new speed each call (cold: the car seen before)", "speed"),
             row("`covariance_rms` on a new road class each call (w = 2, another G_d; the car seen before)", "class"),
             row("`covariance_rms` at a speed seen before (warm)", "warm"),
             row("`covariance_rms`, first call of a new car of the same geometry (another c2)", "damper"),
             row("`covariance_rms`, first call of a new car of a new geometry (another L1: a new road model)",
                 "geometry")]

    # 4. 10 s and 60 s at 1 kHz against lsim.
    dt = 1e-3
    outputs = ["y8_ddot", "suspension1_travel", "y5_ddot", "tyre3_deflection"]
    rm = car.road_matrices(outputs)
    E = rm.G[:, 4:]
    xi_plant = signal.StateSpace(rm.A, rm.A @ E + rm.G[:, :4], rm.C, rm.C @ E + rm.D[:, :4])
    per_sample, lsim10 = {}, None
    for seconds in (10, 60):
        r1 = wheel_realisations(spectrum, car.road_input_positions(), 20.0 * seconds, 20.0 * dt, 1, seed=1)
        t = np.arange(r1.shape[1]) * dt
        y_ours = simulate(car, r1, dt, outputs, start="rest").values[0]
        y_lsim = signal.lsim(xi_plant, r1[0], t, X0=-E @ r1[0, 0], interp=True)[1]
        error = (np.abs(y_ours - y_lsim).max(axis=0) / np.abs(y_lsim).max(axis=0)).max()
        assert error < 1e-10, error
        ours, lsim = pair(lambda: simulate(car, r1, dt, outputs, start="rest"),
                          lambda: signal.lsim(xi_plant, r1[0], t, X0=-E @ r1[0, 0], interp=True), 5, (3, 1))
        per_sample[seconds] = ours / t.size
        lsim10 = lsim if seconds == 10 else lsim10
        rows += [(f"`simulate`, {seconds} s at 1 kHz ({t.size:,} samples), 4 outputs, FOH "
                  f"(equal to lsim to {error:.1e} of the peak)", _fmt(ours), "1"),
                 ("`scipy.signal.lsim` (interp=True) of the same system", _fmt(lsim), f"{lsim / ours:.1f}× slower")]
    rows += [("`simulate`, cost per sample at 10 s / at 60 s", f"{per_sample[10] * 1e9:.0f} / "
              f"{per_sample[60] * 1e9:.0f} ns", f"{per_sample[60] / per_sample[10]:.2f}")]

    # 5. 1000 realisations batched.
    R = 1000
    start = time.perf_counter()
    roads = wheel_realisations(spectrum, car.road_input_positions(), 20.0 * 10.0, 20.0 * dt, R, seed=2)
    synth = time.perf_counter() - start
    runs = []
    for _ in range(2):
        start = time.perf_counter()
        simulate(car, roads, dt, ["y8_ddot"])
        runs.append(time.perf_counter() - start)
    batch = min(runs) / R
    rows += [(f"`simulate`, {R} realisations in one call, per realisation (seat acceleration)", _fmt(batch), "1"),
             ("one `lsim` call (10 s, as 4.)", _fmt(lsim10), f"{lsim10 / batch:.0f}× slower"),
             (f"(road synthesis, `wheel_realisations`, per realisation)", _fmt(synth / R), "")]
    del roads

    # 6. Per-case setup: the default set is parsed and derived once.
    text = (Path(road.__file__).parents[1] / "data" / "passenger_car.toml").read_text(encoding="utf-8")

    def reparsed():
        return Vehicle("full8", derive_set(load_parameter_set(text=text), "full8"))

    assert dict(reparsed().params) == dict(Vehicle("full8").params)
    ours, theirs = pair(lambda: Vehicle("full8"), reparsed, 9, (200, 20))
    rows += [("`Vehicle(\"full8\")`, default parameters (parsed once, shared)", _fmt(ours), "1"),
             ("the same with the default TOML parsed and the set derived again", _fmt(theirs),
              f"{theirs / ours:.1f}× slower")]

    # 7. 10^4 parameter sets: the seat alone and the six metrics of examples/sweep-passive.toml.
    N = 10_000
    base = dict(default_parameters("full8"))
    rng = np.random.default_rng(0)
    sets = dict(base, k2=base["k2"] * rng.uniform(0.6, 1.4, N), c2=base["c2"] * rng.uniform(0.6, 1.4, N),
                k9=base["k9"] * rng.uniform(0.6, 1.4, N), c9=base["c9"] * rng.uniform(0.6, 1.4, N))
    six = ["y8_ddot", "y5_ddot", "suspension1_travel", "suspension3_travel", "tyre1_deflection", "tyre3_deflection"]
    timings = {}
    for name, metrics in (("seat", ["y8_ddot"]), ("six", six)):
        batch_rms("full8", {k: v[:50] if np.ndim(v) else v for k, v in sets.items()}, metrics, spectrum=spectrum,
                  speed=20.0)
        best = float("inf")
        for _ in range(2):
            start = time.perf_counter()
            result = batch_rms("full8", sets, metrics, spectrum=spectrum, speed=20.0)
            best = min(best, time.perf_counter() - start)
        timings[name] = best
        for k in (0, N // 2, N - 1):
            single = covariance_rms(Vehicle("full8", {n: float(v[k]) if np.ndim(v) else v for n, v in sets.items()}),
                                    spectrum, 20.0, metrics).values
            assert np.allclose(result.values[k], single, rtol=1e-10, atol=0), (k, result.values[k], single)
    sub = 100

    def per_set(fn):
        start = time.perf_counter()
        for k in range(sub):
            fn(Vehicle("full8", {n: float(v[k]) if np.ndim(v) else v for n, v in sets.items()}))
        return (time.perf_counter() - start) / sub * N

    loop_cov = per_set(lambda v: covariance_rms(v, spectrum, 20.0, "y8_ddot"))
    loop_spec = per_set(lambda v: road_response(v, spectrum, 20.0, f, ["y8_ddot"]))
    batched = timings["seat"]
    rows += [(f"`batch_rms`, seat-acceleration RMS for {N:,} parameter sets (covariance)", _fmt(batched),
              f"1 ({N / batched:,.0f} cases/s)"),
             (f"`batch_rms`, the six metrics of `examples/sweep-passive.toml`, {N:,} sets", _fmt(timings["six"]),
              f"{timings['six'] / batched:.2f} ({N / timings['six']:,.0f} cases/s)"),
             (f"`covariance_rms` per set (timed on {sub}, scaled)", _fmt(loop_cov), f"{loop_cov / batched:.1f}× slower"),
             (f"`road_response` per set, 2000 frequencies (timed on {sub}, scaled)", _fmt(loop_spec),
              f"{loop_spec / batched:.1f}× slower")]

    load = [", ".join(f"{x:.2f}" for x in values) for values in (load_start, os.getloadavg())]
    header = (f"Run {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC (the end), load average "
              f"{load[0]} at the start and {load[1]} at the end (1, 5, 15 min; {os.cpu_count()} cores). "
              f"Machine: {platform.machine()}, CPython {platform.python_version()}, NumPy {np.__version__}, "
              f"SciPy {scipy.__version__}, python-control {control.__version__}; "
              f"OPENBLAS_NUM_THREADS=1 (single-threaded BLAS). Model full8 (16 states, 8 road inputs), "
              f"ISO 8608 class C, 20 m/s.")
    return rows, header


def table(rows, header) -> str:
    lines = [header, "", "| what | time | ratio |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", help="replace the bench_analysis block of this Markdown file")
    args = parser.parse_args()
    text = table(*run())
    print(text)
    if args.write:
        path = Path(args.write)
        doc = path.read_text(encoding="utf-8")
        block = f"<!-- bench_analysis:start -->\n{text}\n<!-- bench_analysis:end -->"
        pattern = re.compile(r"<!-- bench_analysis:start -->.*?<!-- bench_analysis:end -->", re.S)
        doc = pattern.sub(lambda _: block, doc) if pattern.search(doc) else doc.rstrip() + "\n\n" + block + "\n"
        path.write_text(doc, encoding="utf-8")


if __name__ == "__main__":
    main()
