"""Loop margins per second: ``fullcar.design.evaluate.margins`` against what a user would otherwise write.

For each loop (the paper's design model, 7-DOF with the seat lumped, 20 m/s,
applied to the 8-DOF car), interleaved in one process on the same 2000
log-spaced frequencies from 0.01 Hz to 1 kHz:

* fullcar: ``margins(loop)`` (grid, local refinement, exact DC point);
* batched solve: ``np.linalg.solve`` of (sI − A) X = B at every frequency,
  then σ_min(I + K X) by a batched SVD (the grid only);
* python-control: ``control.frequency_response`` of ``control.ss(A, B, K, 0)``,
  then σ_min(I + L) likewise.

The grid's minimum of each anchor is checked equal to fullcar's to 1e-9
(relative) before anything is timed. CPU time (``time.process_time``), best of
``rounds``. Run with one BLAS thread (set below before NumPy loads):

    python benchmarks/bench_margins.py
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import time  # noqa: E402

import control  # noqa: E402
import numpy as np  # noqa: E402

from fullcar.design import design, lqg  # noqa: E402
from fullcar.design.estimation import _InputBreak  # noqa: E402
from fullcar.design.evaluate import margins  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402

F = np.logspace(-2, 3, 2000)


def batched_solve(parts):
    s = 2j * np.pi * F
    n, m = parts.B.shape
    X = np.linalg.solve(s[:, None, None] * np.eye(n) - parts.A, np.broadcast_to(parts.B, (s.size, n, m)))
    return np.linalg.svd(np.eye(m) + parts.K @ X, compute_uv=False)[:, -1].min()


def python_control(parts):
    m = parts.B.shape[1]
    response = control.frequency_response(control.ss(parts.A, parts.B, parts.K, np.zeros((m, m))), 2 * np.pi * F)
    L = np.moveaxis(np.asarray(response.frdata).reshape(m, m, F.size), -1, 0)
    return np.linalg.svd(np.eye(m) + L, compute_uv=False)[:, -1].min()


def best(fn, arg, rounds):
    times = []
    for _ in range(rounds):
        t = time.process_time()
        fn(arg)
        times.append(time.process_time() - t)
    return min(times)


def main(rounds: int = 5) -> None:
    model, car = Vehicle("full7", seat="lump"), Vehicle("full8")
    lq = design(model, "li-chen", speed=20.0)
    output_feedback = lqg(model, "li-chen", "production", speed=20.0).close(car)
    loops = {"LQ": lq.close(car), "LQ, absolute law": lq.close(car, law="absolute"),
             "LQG (production), plant input": _InputBreak(output_feedback)}
    print(f"BLAS threads: {os.environ['OPENBLAS_NUM_THREADS']}; CPU time, best of {rounds}")
    print(f"{'loop':<32}{'states':>7}{'fullcar [ms]':>14}{'solve [ms]':>12}{'control [ms]':>14}"
          f"{'vs solve':>10}{'vs control':>12}")
    for name, loop in loops.items():
        parts = loop.loop_matrices(())
        grid = np.linalg.svd(parts.return_difference(F), compute_uv=False)[:, -1].min()
        for anchor in (batched_solve, python_control):
            assert abs(anchor(parts) - grid) <= 1e-9 * grid, (name, anchor.__name__)
        ours = best(margins, loop, rounds)
        solve = best(batched_solve, parts, rounds)
        ctrl = best(python_control, parts, rounds)
        print(f"{name:<32}{parts.A.shape[0]:>7}{ours * 1e3:>14.1f}{solve * 1e3:>12.1f}{ctrl * 1e3:>14.1f}"
              f"{solve / ours:>9.1f}×{ctrl / ours:>11.1f}×")


if __name__ == "__main__":
    main()
