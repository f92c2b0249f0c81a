"""A controller closed around a plant: the linear loop, its parts for saturation, its margins.

The loop's state is z = [x, f, ẑ]: the plant's state, the actuator forces (when
the actuator has a lag) and the controller's road states (rebuilt from the
measured leading road rates). With w = [r, ṙ], the plant's road inputs,

    ż = A z + B u + G w,    u = sat(−K z − K_w w),    y = C z + D_u u + D_w w.

The road-relative law has K_w = [K_e X, 0] folded in, so that u = −K_e(x̂ − X r)
acts on deflections; the paper's absolute law has K_w = 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from fullcar.vehicle import RoadMatrices

__all__ = ["ClosedLoop", "LoopMatrices", "LAWS"]

#: "road-relative": u = −K(x − X_r r), realisable; "absolute": u = −K x, the paper's literal law.
LAWS = ("road-relative", "absolute")


class LoopMatrices(NamedTuple):
    """ż = A z + B u + G w, u = clip(−K z − K_w w, ±force_limit), y = C z + D_u u + D_w w (see the module).

    Made by :meth:`ClosedLoop.loop_matrices`, for simulations that saturate
    the actuators. z has nz entries, u m, w 2r (road heights, then rates), y p.

    Attributes
    ----------
    A : ndarray, shape (nz, nz)
        Open-loop dynamics of plant, actuators and controller road states, 1/s.
    B : ndarray, shape (nz, m)
        How the commands u (N) enter.
    G : ndarray, shape (nz, 2r)
        How the road w = [r, ṙ] (m, m/s) enters.
    K : ndarray, shape (m, nz)
        Feedback gain, N per state unit.
    K_w : ndarray, shape (m, 2r)
        Feedthrough of the road into the commands (the road-relative law's K_e X).
    C : ndarray, shape (p, nz)
        Output rows on z.
    D_u : ndarray, shape (p, m)
        Output rows on u.
    D_w : ndarray, shape (p, 2r)
        Output rows on w.
    force_limit : ndarray, shape (m,), or None
        Saturation of each command, N; None for none.

    Examples
    --------
    >>> from fullcar.design import Scheme, design
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> controller = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0, force_limit=3000.0))
    >>> parts = controller.close(car).loop_matrices(["suspension_travel", "z_s_ddot"])
    >>> parts.A.shape, parts.K.shape, parts.K_w.shape, parts.C.shape, parts.force_limit.tolist()
    ((4, 4), (1, 4), (1, 2), (2, 4), [3000.0])
    """

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    K: np.ndarray
    K_w: np.ndarray
    C: np.ndarray
    D_u: np.ndarray
    D_w: np.ndarray
    force_limit: np.ndarray | None


class ClosedLoop:
    """A plant (:class:`~fullcar.vehicle.Vehicle`) under a controller; made by :meth:`Controller.close`.

    Every analysis that takes a Vehicle takes a ClosedLoop too: it offers
    :meth:`road_matrices`, :meth:`road_input_positions` and :meth:`unit`.

    Parameters
    ----------
    plant : Vehicle
        The car the controller acts on.
    controller : Controller
        The controller.
    law : {"road-relative", "absolute"}
        The feedback law (see :meth:`Controller.close`).
    parts : LoopMatrices
        The loop's matrices; its output rows (C, D_u, D_w) are not used.
    states : sequence of str
        Names of the loop's states.
    force_states : sequence of str, optional
        Names of the actuator-force states (an actuator lag), in the order of
        the plant's inputs; each is also an output, in N.

    Attributes
    ----------
    plant : Vehicle
        The car the controller acts on.
    controller : Controller
        The controller.
    law : {"road-relative", "absolute"}
        The feedback law.
    states : tuple of str
        Plant states, then actuator forces, then controller road states.
    outputs : tuple of str
        The plant's outputs and states, all available as outputs.
    realisable : bool
        False for the absolute law: no car measures absolute heights.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import Scheme, design
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> loop = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0, time_constant=0.01)).close(car)
    >>> loop
    ClosedLoop('quarter2' under 'ride / independent', road-relative law)
    >>> loop.states, loop.realisable
    (('z_s', 'z_u', 'z_s_dot', 'z_u_dot', 'u_actuator'), True)
    >>> bool(loop.poles().real.max() < 0), loop.unit("u_actuator")
    (True, 'N')
    """

    def __init__(self, plant, controller, law: str, parts: LoopMatrices, states: Sequence[str],
                 force_states: Sequence[str] = ()):
        self.plant, self.controller, self.law = plant, controller, law
        self._parts = parts
        self.states = tuple(states)
        # The actuator forces are outputs (in N) when they are states, after the plant's outputs and states.
        self._forces = {name: len(plant.states) + j for j, name in enumerate(force_states)}
        self.outputs = tuple(plant.outputs) + tuple(plant.states) + tuple(force_states)
        self._known = frozenset(self.outputs)
        self.realisable = law == "road-relative"
        self.model = plant.model

    def __repr__(self) -> str:
        label = "" if self.realisable else ", physically unrealisable"
        return f"ClosedLoop({self.plant.model!r} under {self.controller.label!r}, {self.law} law{label})"

    @property
    def label(self) -> str:
        """The controller's label, with the law when it is not the road-relative one.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> loop.label, feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]], law="absolute").label
        ('static gain', 'static gain [absolute law, unrealisable]')
        """
        return self.controller.label + ("" if self.realisable else " [absolute law, unrealisable]")

    @property
    def road_inputs(self) -> tuple[str, ...]:
        """The plant's road inputs: displacements (m), then their rates (m/s).

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> loop.road_inputs
        ('z_0', 'z_0_dot')
        """
        return self.plant.road_inputs

    def unit(self, name: str) -> str:
        """The SI unit of output or state ``name`` (e.g. ``"N"`` for an actuator force).

        Parameters
        ----------
        name : str
            An output or state of the loop.

        Returns
        -------
        str
            Its unit.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> loop.unit("suspension_travel"), loop.unit("u_force")
        ('m', 'N')
        """
        return "N" if name in self._forces else self.plant.unit(name)

    def road_input_positions(self) -> np.ndarray:
        """The plant's road contact points (x forward, y left), m.

        Returns
        -------
        ndarray, shape (r, 2)
            One row per displacement road input.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> loop.road_input_positions().shape
        (1, 2)
        """
        return self.plant.road_input_positions()

    def _select(self, outputs) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
        if isinstance(outputs, str):
            outputs = list(self.plant.states) if outputs == "states" else (
                list(self.outputs) if outputs == "all" else [outputs])
        unknown = [o for o in outputs if o not in self._known]
        if unknown:
            from fullcar.errors import InputError

            raise InputError(f"outputs: {', '.join(map(repr, unknown))} not among the loop's outputs "
                             f"({', '.join(self.outputs)})")
        p = self._parts
        n, m, nw = p.A.shape[0], p.B.shape[1], p.G.shape[1]
        nx = len(self.plant.states)
        at = [k for k, o in enumerate(outputs) if o not in self._forces]
        C, Du, Dw = np.zeros((len(outputs), n)), np.zeros((len(outputs), m)), np.zeros((len(outputs), nw))
        if at:
            _, C_p, D_p, D_r = self.plant.output_rows([outputs[k] for k in at])
            C[at, :nx], Dw[at] = C_p, D_r
            if self._forces:  # the actuator forces are states: y = C x + D f
                C[at, nx:nx + m] = D_p
            else:
                Du[at] = D_p
        for k, o in enumerate(outputs):
            if o in self._forces:
                C[k, self._forces[o]] = 1.0
        return list(outputs), C, Du, Dw

    def loop_matrices(self, outputs: str | Sequence[str] = "states") -> LoopMatrices:
        """The loop in parts, for time simulation with saturation (see the module docstring).

        Parameters
        ----------
        outputs : str or sequence of str
            Output and state names, ``"states"`` (the plant's states) or ``"all"``.

        Returns
        -------
        LoopMatrices
            A, B, G, K, K_w of the loop and the output rows C, D_u, D_w.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> loop.loop_matrices(["suspension_travel"]).C.shape
        (1, 4)
        """
        names, C, Du, Dw = self._select(outputs)
        p = self._parts
        return LoopMatrices(p.A, p.B, p.G, p.K, p.K_w, C, Du, Dw, p.force_limit)

    def road_matrices(self, outputs: str | Sequence[str] = "states") -> RoadMatrices:
        """The linear closed loop (no saturation) as a road-driven system.

        Parameters
        ----------
        outputs : str or sequence of str
            Output and state names, ``"states"`` (the plant's states) or ``"all"``.

        Returns
        -------
        RoadMatrices
            ż = A z + G w, y = C z + D w with w the road heights and rates, and
            the names and units of states and outputs.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> rm = loop.road_matrices(["z_s_ddot", "u_force"])
        >>> rm.A.shape, rm.D.shape, rm.units
        ((4, 4), (2, 2), ('m/s^2', 'N'))
        """
        names, C, Du, Dw = self._select(outputs)
        p = self._parts
        return RoadMatrices(p.A - p.B @ p.K, p.G - p.B @ p.K_w, C - Du @ p.K, Dw - Du @ p.K_w,
                            self.states, tuple(names), tuple(self.unit(n) for n in names))

    def force_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(C_f, D_f): the actuator forces of the linear loop, f = C_f z + D_f w (N).

        Returns
        -------
        C_f : ndarray, shape (m, nz)
            Force per unit of the loop's states.
        D_f : ndarray, shape (m, 2r)
            Force per unit of road height and rate.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> C_f, D_f = loop.force_matrices()
        >>> C_f.tolist()  # the skyhook force -2000 N·s/m times the body velocity
        [[-0.0, -0.0, -2000.0, -0.0]]
        """
        p = self._parts
        nf = len(self.controller.inputs) if self.controller.time_constant > 0 else 0
        if nf:
            nx = len(self.plant.states)
            C = np.zeros((nf, p.A.shape[0]))
            C[:, nx:nx + nf] = np.eye(nf)
            return C, np.zeros((nf, p.G.shape[1]))
        return -p.K, -p.K_w

    def poles(self) -> np.ndarray:
        """Closed-loop poles, rad/s (the road does not move them).

        Returns
        -------
        ndarray, shape (nz,)
            Eigenvalues of A − B K, complex.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> bool(loop.poles().real.max() < 0)
        True
        """
        p = self._parts
        return np.linalg.eigvals(p.A - p.B @ p.K)

    def return_difference(self, f) -> np.ndarray:
        """I + L(i2πf) with the loop broken at the actuator commands, L = K (sI − A)⁻¹ B; shape (F, m, m).

        Parameters
        ----------
        f : array_like, shape (F,)
            Frequencies, Hz.

        Returns
        -------
        ndarray, shape (F, m, m)
            The return difference at each frequency, complex.

        Examples
        --------
        >>> from fullcar.design import feedback_loop
        >>> from fullcar.vehicle import Vehicle
        >>> loop = feedback_loop(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> T = loop.return_difference([0.0, 1000.0])
        >>> T.shape, [round(abs(complex(x)), 3) for x in T[:, 0, 0]]  # no gain on heights: 1 at DC
        ((2, 1, 1), [1.0, 1.0])
        """
        p = self._parts
        s = 2j * np.pi * np.asarray(f, dtype=float)
        n = p.A.shape[0]
        X = np.linalg.solve(s[:, None, None] * np.eye(n) - p.A, np.broadcast_to(p.B, (s.size,) + p.B.shape))
        return np.eye(p.B.shape[1])[None] + np.einsum("mz,fzk->fmk", p.K, X)
