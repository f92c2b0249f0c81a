"""schur_resolvent: C (sI − A)⁻¹ B by back-substitution in the complex Schur form.

References: the closed form of a Jordan block's resolvent (a defective A, where
no eigenbasis exists), and one LU solve per frequency (``numpy.linalg.solve``)
on a closed loop with a wheelbase-delay Padé model, whose eigenvectors have
κ(V) ≈ 10⁸.
"""

import numpy as np

from fullcar.design import design
from fullcar.linalg.resolvent import schur_resolvent
from fullcar.vehicle import Vehicle


def test_jordan_block_resolvent_equals_its_closed_form():
    a, n = -2.0 + 0.5j, 4
    A = a * np.eye(n) + np.diag(np.ones(n - 1), 1)  # one Jordan block: defective
    s = 2j * np.pi * np.geomspace(0.01, 100.0, 40)
    H = schur_resolvent(A, np.eye(n), np.eye(n), s)
    # (sI − A)⁻¹ of a Jordan block: entry (i, j) = (s − a)^−(j − i + 1) for j ≥ i.
    expected = np.zeros((s.size, n, n), dtype=complex)
    for i in range(n):
        for j in range(i, n):
            expected[:, i, j] = (s - a) ** -(j - i + 1)
    np.testing.assert_allclose(H, expected, rtol=1e-12, atol=1e-15)


def test_ill_conditioned_preview_loop_equals_one_lu_solve_per_frequency():
    car = Vehicle("full8")
    loop = design(Vehicle("full7"), "balanced", variant="preview", speed=20.0).close(car)  # with actuator lag
    rm = loop.road_matrices(["y8_ddot", "suspension1_travel"])
    assert np.linalg.cond(np.linalg.eig(rm.A)[1]) > 1e6  # the case the modal expansion would lose digits on
    s = 2j * np.pi * np.geomspace(0.05, 60.0, 300)
    n = rm.A.shape[0]
    X = np.linalg.solve(s[:, None, None] * np.eye(n) - rm.A, np.broadcast_to(rm.G.astype(complex), (s.size,) + rm.G.shape))
    expected = rm.C @ X
    H = schur_resolvent(rm.A, rm.G, rm.C, s)
    scale = np.abs(expected).max(axis=0)
    assert np.all(np.abs(H - expected) <= 1e-10 * scale + 1e-300)
