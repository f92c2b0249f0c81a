"""Designs per second: fullcar's road-aware LQ design (with its closed-loop covariance) against bare SciPy.

Each round, interleaved, on the same augmented matrices:

* fullcar: ``fullcar.design.design(vehicle, scheme, variant=...)``: the
  augmented problem, the Riccati solution with its checks, the closed-loop
  poles and the stationary covariance of every weighted output (Lyapunov);
* SciPy: ``scipy.linalg.solve_continuous_are`` + ``solve_continuous_lyapunov``
  on the matrices of ``design_problem`` (what a user would write by hand, given
  those matrices).

Run with one BLAS thread (``OPENBLAS_NUM_THREADS=1``; set below before NumPy
loads): on this 2-core machine the default OpenBLAS threading makes these
16-40-state LAPACK calls several times slower.

    python benchmarks/bench_design.py
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy import linalg  # noqa: E402

from fullcar.design import design, design_problem, load_scheme  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402


def bare_scipy(problem):
    S = linalg.solve_continuous_are(problem.A, problem.B, problem.Q, problem.R, s=problem.N)
    K = np.linalg.solve(problem.R, problem.B.T @ S + problem.N.T)
    return linalg.solve_continuous_lyapunov(problem.A - problem.B @ K, -problem.G @ problem.noise @ problem.G.T)


def main(rounds: int = 15, per_round: int = 20) -> None:
    try:
        from threadpoolctl import threadpool_info

        threads = {i["internal_api"]: i["num_threads"] for i in threadpool_info()}
    except ImportError:
        threads = {"OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS")}
    print(f"BLAS threads: {threads}")
    vehicle = Vehicle("full7", seat="lump")
    scheme = load_scheme("balanced")
    print(f"{'variant':<20}{'states':>8}{'fullcar [designs/s]':>22}{'SciPy [designs/s]':>20}{'overhead':>10}")
    for variant in ("independent", "preview", "preview+coherence"):
        problem = design_problem(vehicle, scheme, variant=variant)
        ours, theirs = [], []
        for _ in range(rounds):
            t0 = time.perf_counter()
            for _ in range(per_round):
                # design_rms is solved when first read: read it, so that the covariance is in the timing
                design(vehicle, scheme, variant=variant).design_rms["y5_ddot"]
            t1 = time.perf_counter()
            for _ in range(per_round):
                bare_scipy(problem)
            t2 = time.perf_counter()
            ours.append((t1 - t0) / per_round)
            theirs.append((t2 - t1) / per_round)
        a, b = statistics.median(ours), statistics.median(theirs)
        print(f"{variant:<20}{problem.A.shape[0]:>8}{1 / a:>22.1f}{1 / b:>20.1f}{a / b - 1:>9.0%}")


if __name__ == "__main__":
    main()
