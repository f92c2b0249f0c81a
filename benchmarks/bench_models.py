"""Benchmark: generated builders against sympy.lambdify and subs, side by side in one run.

Run: ``.venv/bin/python benchmarks/bench_models.py [--write docs/performance.md]``
(sets OPENBLAS_NUM_THREADS=1 before NumPy loads).

Measures for full8 (every pair checked equal first):
1. A, B, G for one parameter set: generated ``state_space`` vs ``sympy.lambdify``
   (NumPy backend, with and without CSE) of the same three matrices vs ``Matrix.subs``.
2. ``state_space_batch`` for N = 100 000, allocating and into a given ``out=``
   buffer, vs the allocate-and-first-touch bound (allocate and write,
   contiguously, an array of the output's shape) and vs a loop over the
   scalar builder.
3. What the physical range checks (masses > 0, dampings >= 0, ...) cost: the
   same module with the checks cut out of its source, timed in turn with it.

Times are CPU time of this process (``time.process_time``, which counts the
kernel's page faults of a fresh allocation too), best of several repeats
taken in turn: on a shared machine wall time measures the other processes.
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import platform
import re  # noqa: E402
import time  # noqa: E402
import types  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

from fullcar.derive.lagrange import derive  # noqa: E402
from fullcar.derive.spec import load_spec, model_path  # noqa: E402
from fullcar.generated import full8  # noqa: E402


def best_of(fn, repeat: int, number: int) -> float:
    """Best mean CPU time per call in seconds over ``repeat`` runs of ``number`` calls."""
    fn()
    times = []
    for _ in range(repeat):
        start = time.process_time()
        for _ in range(number):
            fn()
        times.append((time.process_time() - start) / number)
    return min(times)


def best_of_interleaved(fns, repeat: int, numbers) -> list[float]:
    """Best mean CPU time per call of each function, timing them in turn in every
    repeat so that a drift in the machine's speed hits all of them alike."""
    for fn in fns:
        fn()
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for k, (fn, number) in enumerate(zip(fns, numbers)):
            start = time.process_time()
            for _ in range(number):
                fn()
            best[k] = min(best[k], (time.process_time() - start) / number)
    return best


def without_range_checks(module) -> types.ModuleType:
    """``module`` re-executed from its source with the parameter range checks removed."""
    text = Path(module.__file__).read_text(encoding="utf-8")
    scalar = re.compile(r" and (?:t\[\d+\]|\w+) >=? 0\.0")
    batch = re.compile(r" and low\[\d+\] >=? 0\.0")
    stripped, n_scalar = scalar.subn("", text)
    stripped, n_batch = batch.subn("", stripped)
    assert n_scalar >= 1 and n_batch >= 1, (n_scalar, n_batch)
    clone = types.ModuleType(f"{module.__name__}_unchecked")
    exec(compile(stripped, f"{module.__file__} (unchecked)", "exec"), clone.__dict__)
    return clone


def symbolic_abg(d):
    n = len(d.coordinates)
    m_inv = sp.diag(*[1 / d.M[i, i] for i in range(n)])
    A = sp.zeros(2 * n, 2 * n)
    A[:n, n:] = sp.eye(n)
    A[n:, :n] = -m_inv * d.K
    A[n:, n:] = -m_inv * d.C
    B = sp.zeros(2 * n, len(d.inputs))
    B[n:, :] = m_inv * d.F
    G = sp.zeros(2 * n, 2 * len(d.road_inputs))
    G[n:, :] = m_inv * sp.Matrix.hstack(d.K_r, d.C_r)
    return A, B, G


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--write", help="write the results table into this Markdown file")
    parser.add_argument("--batch", type=int, default=100_000)
    args = parser.parse_args()

    d = derive(load_spec(model_path("full8")))
    A, B, G = symbolic_abg(d)
    names = list(full8.PARAMETERS)
    symbols = [d.spec.symbol(n) for n in names]
    rng = np.random.default_rng(0)
    values = {n: float(rng.uniform(0.5, 2.0)) for n in names}
    load_start = os.getloadavg()
    lambdified = sp.lambdify(symbols, [A, B, G], "numpy", cse=True)
    plain = sp.lambdify(symbols, [A, B, G], "numpy")
    substitution = {d.spec.symbol(n): v for n, v in values.items()}
    ours = full8.state_space(values)
    for fn in (lambdified, plain):
        theirs = fn(*[values[n] for n in names])
        for x, y in zip(ours, theirs):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)

    t_gen, t_lam, t_plain = best_of_interleaved(
        [lambda: full8.state_space(values), lambda: lambdified(*[values[n] for n in names]),
         lambda: plain(*[values[n] for n in names])], repeat=21, numbers=[10_000, 2_000, 2_000])
    t_subs = best_of(lambda: (A.subs(substitution), B.subs(substitution), G.subs(substitution)), repeat=3, number=3)

    N = args.batch
    batch = {n: rng.uniform(0.5, 2.0, N) for n in names}
    shape = (N, 2 * len(full8.COORDINATES), 2 * len(full8.COORDINATES) + len(full8.INPUTS) + len(full8.ROAD_INPUTS))
    def bound():
        out = np.empty(shape)
        out[...] = 1.0
        return out

    buffer = np.full(shape, np.nan)
    fresh = full8.state_space_batch(batch)
    for x, y in zip(fresh, full8.state_space_batch(batch, out=buffer)):
        np.testing.assert_array_equal(x, y)
    for i in (0, N // 2, N - 1):
        for x, y in zip(fresh, full8.state_space({n: float(batch[n][i]) for n in names})):
            np.testing.assert_allclose(x[i], y, rtol=1e-12, atol=1e-12 * np.abs(y).max())
    del fresh
    t_batch, t_out, t_bound = best_of_interleaved(
        [lambda: full8.state_space_batch(batch), lambda: full8.state_space_batch(batch, out=buffer), bound],
        repeat=9, numbers=[1, 1, 1])

    loop_n = min(N, 20_000)
    rows = [{n: float(batch[n][i]) for n in names} for i in range(loop_n)]

    def loop():
        a = np.empty((loop_n, shape[1], shape[1]))
        b = np.empty((loop_n, shape[1], len(full8.INPUTS)))
        g = np.empty((loop_n, shape[1], len(full8.ROAD_INPUTS)))
        for i, p in enumerate(rows):
            a[i], b[i], g[i] = full8.state_space(p)

    t_loop = best_of(loop, repeat=3, number=1) * N / loop_n

    # The checks are the only difference between the two modules' argument
    # readers (_state_atoms, which reads, checks and makes the atoms of
    # state_space, and _batch_values), which are timed here: a whole build is
    # too noisy on a shared machine to show a difference of a few per cent.
    unchecked = without_range_checks(full8)
    np.testing.assert_array_equal(unchecked.state_space(values).A, full8.state_space(values).A)
    t_read, t_read_unchecked = best_of_interleaved(
        [lambda: full8._state_atoms(values), lambda: unchecked._state_atoms(values)], repeat=31,
        numbers=[20_000] * 2)
    t_bread, t_bread_unchecked = best_of_interleaved(
        [lambda: full8._batch_values(batch), lambda: unchecked._batch_values(batch)], repeat=15, numbers=[5, 5])
    scalar_cost, batch_cost = t_read - t_read_unchecked, t_bread - t_bread_unchecked
    gib = np.prod(shape) * 8 / 1e9

    load = [", ".join(f"{x:.2f}" for x in values) for values in (load_start, os.getloadavg())]
    lines = [
        f"Run {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC (the end), load average {load[0]} "
        f"at the start and {load[1]} at the end (1, 5, 15 min; {os.cpu_count()} cores). "
        f"Machine: {platform.machine()}, {platform.python_implementation()} {platform.python_version()}, "
        f"NumPy {np.__version__}, SymPy {sp.__version__}, OPENBLAS_NUM_THREADS="
        f"{os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}. Model full8 (16 states, 4 actuators, 8 road inputs). "
        "Times: CPU time of the process, best of repeats taken in turn.",
        "",
        "| what | time | ratio |",
        "|---|---|---|",
        f"| `full8.state_space` (A, B, G), one parameter set | {t_gen * 1e6:.1f} µs | 1 |",
        f"| `sympy.lambdify` (NumPy, cse=True) of the same A, B, G | {t_lam * 1e6:.1f} µs | {t_lam / t_gen:.1f}× slower |",
        f"| `sympy.lambdify` (NumPy, no CSE) of the same A, B, G | {t_plain * 1e6:.1f} µs | "
        f"{t_plain / t_gen:.1f}× slower |",
        f"| `Matrix.subs` of A, B, G | {t_subs * 1e3:.0f} ms | {t_subs / t_gen:,.0f}× slower |",
        f"| `state_space_batch`, N = {N:,} ({gib:.2f} GB out) | {t_batch:.3f} s | 1 |",
        f"| `state_space_batch(..., out=buffer)`, the same N into a buffer of an earlier call | {t_out:.3f} s | "
        f"{t_out / t_batch:.2f} |",
        f"| memory-write bound: allocate and fill an array of that shape | {t_bound:.3f} s | batch is "
        f"{t_batch / t_bound:.2f}× the bound ({t_out / t_bound:.2f}× with `out=`) |",
        f"| loop of `state_space` into batch arrays (timed on {loop_n:,}, scaled) | {t_loop:.2f} s | {t_loop / t_batch:.1f}× slower than batch |",
        f"| parameter range checks in `state_space` (its argument reader with minus without them) | "
        f"{scalar_cost * 1e6:.2f} µs | {scalar_cost / t_gen:.1%} of a build |",
        f"| parameter range checks in `state_space_batch`, N = {N:,} (the same) | {batch_cost * 1e3:.2f} ms | "
        f"{batch_cost / t_batch:.1%} of a build |",
    ]
    table = "\n".join(lines)
    print(table)
    if args.write:
        path = Path(args.write)
        text = path.read_text() if path.exists() else ""
        start, end = "<!-- bench_models:start -->", "<!-- bench_models:end -->"
        block = f"{start}\n{table}\n{end}"
        if start in text:
            text = text[: text.index(start)] + block + text[text.index(end) + len(end):]
        else:
            text += "\n" + block + "\n"
        path.write_text(text)


if __name__ == "__main__":
    main()
