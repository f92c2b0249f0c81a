"""Hand-built systems implementing the analysis protocol (fullcar.loop.RoadSystem), for the analysis tests.

``LqrLoop`` closes u = −K x around a Vehicle with a python-control LQR gain and
exposes ``road_matrices``/``loop_matrices`` the way ``fullcar.loop.ClosedLoop``
does (written here independently of fullcar's loop); ``MatrixSystem`` wraps raw
matrices (e.g. a near-defective A), with no feedback and no loop.
"""

from __future__ import annotations


import control
import numpy as np

from fullcar.loop import LoopMatrices
from fullcar.vehicle import RoadMatrices


class LqrLoop:
    """u = clip(−K x, ±force_limit) around ``vehicle``, K from control.lqr(A, B, Q, R)."""

    feedback, law, realisable = True, "absolute", False  # −K x on absolute states

    def __init__(self, vehicle, q_scale: float = 1e6, r_scale: float = 1e-6, force_limit=None):
        self.vehicle = self.plant = vehicle
        A, B, _ = vehicle.state_space()
        Q = q_scale * np.eye(A.shape[0])
        self.K = np.asarray(control.lqr(A, B, Q, r_scale * np.eye(B.shape[1]))[0])
        self.force_limit = None if force_limit is None else np.broadcast_to(float(force_limit), (B.shape[1],)).copy()
        self.road_inputs = vehicle.road_inputs

    def road_input_positions(self):
        return self.vehicle.road_input_positions()

    def unit(self, name):
        return self.vehicle.unit(name)

    def loop_matrices(self, outputs):
        names, C, D_u, D_w = self.vehicle.output_rows(outputs)
        A, B, G = self.vehicle.state_space()
        return LoopMatrices(A, B, G, self.K, np.zeros((B.shape[1], G.shape[1])), C, D_u, D_w, self.force_limit)

    def road_matrices(self, outputs):
        names, C, D_u, D_w = self.vehicle.output_rows(outputs)
        A, B, G = self.vehicle.state_space()
        return RoadMatrices(A - B @ self.K, G, C - D_u @ self.K, D_w, tuple(self.vehicle.states), tuple(names),
                            tuple(self.vehicle.unit(n) for n in names))


class MatrixSystem:
    """ż = A z + G w, y = C z + D w from given matrices, outputs named y1, y2, … (unit "m"); built on no model."""

    feedback, law, realisable, plant = False, "passive", True, None

    def __init__(self, A, G, C, D, positions=None):
        self.A, self.G, self.C, self.D = (np.asarray(m, dtype=float) for m in (A, G, C, D))
        nr = self.G.shape[1] // 2
        self.road_inputs = tuple(f"r{i + 1}" for i in range(nr)) + tuple(f"r{i + 1}_dot" for i in range(nr))
        self.positions = np.zeros((nr, 2)) if positions is None else np.asarray(positions, float)

    def road_matrices(self, outputs):
        names = tuple(f"y{i + 1}" for i in range(self.C.shape[0]))
        return RoadMatrices(self.A, self.G, self.C, self.D, tuple(f"z{i + 1}" for i in range(self.A.shape[0])),
                            names, ("m",) * len(names))

    def road_input_positions(self):
        return self.positions

    def loop_matrices(self, outputs):
        return None

    def unit(self, name):
        return "m"
