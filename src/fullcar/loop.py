"""A controller closed around a plant: the linear loop, its parts for saturation, its margins.

The loop's state is z = [x, f, ẑ]: the plant's state, the actuator forces (when
the actuator has a lag) and the controller's road states (rebuilt from the
measured leading road rates). With w = [r, ṙ], the plant's road inputs,

    ż = A z + B u + G w,    u = sat(−K z − K_w w),    y = C z + D_u u + D_w w.

The road-relative law has K_w = [K_e X, 0] folded in, so that u = −K_e(x̂ − X r)
acts on deflections; the paper's absolute law has K_w = 0. Without saturation
the loop is :meth:`LoopMatrices.closed`, the one place the law is written.

Every analysis takes a :class:`RoadSystem`: a passive
:class:`~fullcar.vehicle.Vehicle`, a :class:`ClosedLoop`, or any object with
the same members.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Protocol

import numpy as np

from fullcar.linalg.resolvent import transfer
from fullcar.vehicle import RoadMatrices

__all__ = ["ClosedLoop", "LoopMatrices", "RoadSystem", "LAWS"]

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

    def closed(self, states: Sequence[str], outputs: Sequence[str], units: Sequence[str]) -> RoadMatrices:
        """The linear loop (no saturation): u = −K z − K_w w substituted into the parts.

        ż = (A − B K) z + (G − B K_w) w, y = (C − D_u K) z + (D_w − D_u K_w) w.

        Parameters
        ----------
        states : sequence of str
            Names of the nz states.
        outputs : sequence of str
            Names of the p output rows.
        units : sequence of str
            SI unit of each output.

        Returns
        -------
        RoadMatrices
            The closed loop as a road-driven system.

        Examples
        --------
        A zero gain leaves the plant as it is:

        >>> import numpy as np
        >>> from fullcar.loop import LoopMatrices
        >>> from fullcar.vehicle import Vehicle
        >>> car = Vehicle("quarter2")
        >>> A, B, G = car.state_space()
        >>> _, C, D_u, D_w = car.output_rows(["z_s_ddot"])
        >>> parts = LoopMatrices(A, B, G, np.zeros((1, 4)), np.zeros((1, 2)), C, D_u, D_w, None)
        >>> closed = parts.closed(car.states, ["z_s_ddot"], ["m/s^2"])
        >>> bool(np.array_equal(closed.A, A)), closed.C.shape, closed.units
        (True, (1, 4), ('m/s^2',))
        """
        return RoadMatrices(self.A - self.B @ self.K, self.G - self.B @ self.K_w, self.C - self.D_u @ self.K,
                            self.D_w - self.D_u @ self.K_w, tuple(states), tuple(outputs), tuple(units))

    def return_difference(self, f) -> np.ndarray:
        """I + L(i2πf) with the loop broken at the actuator commands, L = K (sI − A)⁻¹ B; shape (F, m, m).

        One eigendecomposition of A and one product for all frequencies,
        L = (K V) diag(1/(s − λ)) (V⁻¹ B), or batched solves when V is
        ill-conditioned (:func:`fullcar.linalg.resolvent.transfer`).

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
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
        >>> T = loop.loop_matrices(()).return_difference([0.0, 1000.0])
        >>> T.shape, [round(abs(complex(x)), 3) for x in T[:, 0, 0]]  # no gain on heights: 1 at DC
        ((2, 1, 1), [1.0, 1.0])
        """
        s = 2j * np.pi * np.asarray(f, dtype=float)
        return transfer(self.A, self.B, self.K, np.eye(self.B.shape[1]), s, refine=True).response


class RoadSystem(Protocol):
    """What every analysis takes: a linear system driven by the road, w = [r, ṙ].

    :class:`~fullcar.vehicle.Vehicle` (a passive car) and :class:`ClosedLoop`
    satisfy it; so can any object with these members. Analyses choose their
    numerics from these members, never from the system's class:

    * ``feedback``: the matrices are a loop's, A − B K, whose eigenvectors can
      be too ill-conditioned for an eigenbasis (the covariance takes Schur
      forms instead);
    * ``loop_matrices(outputs)``: the loop in parts (:class:`LoopMatrices`),
      for a simulation that saturates the actuator commands; None for a
      system with no commands to saturate (a passive car, or a view that has
      only the closed matrices).

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is not instantiated; a class satisfies it by having its members.

    Attributes
    ----------
    road_inputs : tuple of str
        Road displacements (m), then their rates (m/s), in the order of w.
    feedback : bool
        True when the matrices are a loop closed through actuators.
    plant : Vehicle or None
        The passive car the system is built on, whose model's metadata
        (coordinates, elements, seats) the analyses read: a Vehicle's is
        itself, a loop's the car it controls; None for a system built on no
        model (bare matrices).
    law : str
        How the actuators are driven: ``"passive"`` (none), or one of
        :data:`LAWS`.
    realisable : bool
        False when the law needs what no car measures (the absolute law's
        absolute heights).

    Examples
    --------
    >>> from fullcar.design import static_controller
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> loop = static_controller(car, [[0.0, 0.0, 2000.0, 0.0]]).close()
    >>> [(system.feedback, system.road_matrices(["z_s_ddot"]).A.shape) for system in (car, loop)]
    [(False, (4, 4)), (True, (4, 4))]
    >>> car.loop_matrices(["u_force"]) is None, loop.loop_matrices(["u_force"]).D_u.tolist()
    (True, [[1.0]])
    >>> [(system.plant is car, system.law, system.realisable) for system in (car, loop)]
    [(True, 'passive', True), (True, 'road-relative', True)]
    """

    @property
    def road_inputs(self) -> tuple[str, ...]:
        """Road displacements (m), then their rates (m/s)."""

    @property
    def feedback(self) -> bool:
        """True when the matrices are a loop closed through actuators."""

    @property
    def plant(self):
        """The passive car (a Vehicle) the system is built on; None for none."""

    @property
    def law(self) -> str:
        """``"passive"``, or the loop's law (one of :data:`LAWS`)."""

    @property
    def realisable(self) -> bool:
        """False when the law needs what no car measures."""

    def road_matrices(self, outputs: str | Sequence[str]) -> RoadMatrices:
        """ż = A z + G w, y = C z + D w for ``outputs`` (names, ``"states"`` or ``"all"``)."""

    def road_input_positions(self) -> np.ndarray:
        """(r, 2) road contact points (x forward, y left), m."""

    def unit(self, name: str) -> str:
        """The SI unit of output or state ``name``."""

    def loop_matrices(self, outputs: str | Sequence[str]) -> LoopMatrices | None:
        """The loop's parts with the rows of ``outputs`` (``road_matrices`` is their ``closed()``), or None."""


class ClosedLoop:
    """A plant (:class:`~fullcar.vehicle.Vehicle`) under a controller; made by :meth:`Controller.close`.

    Every analysis that takes a Vehicle takes a ClosedLoop too: both are a
    :class:`RoadSystem`.

    Parameters
    ----------
    plant : Vehicle
        The car the controller acts on.
    controller : Controller
        The controller.
    law : {"road-relative", "absolute", "output-feedback"}
        The feedback law (see :meth:`Controller.close`); ``"output-feedback"``
        for a controller on measured signals (:mod:`fullcar.design.estimation`).
    parts : LoopMatrices
        The loop's matrices; its output rows (C, D_u, D_w) are not used.
    states : sequence of str
        Names of the loop's states.
    force_states : sequence of str, optional
        Names of the actuator-force states (an actuator lag), in the order of
        the plant's inputs; each is also an output, in N.

    Attributes
    ----------
    plant, controller, law
        As given.
    states : tuple of str
        Plant states, then actuator forces, then controller road states.
    outputs : tuple of str
        The plant's outputs and states, all available as outputs.
    realisable : bool
        False for the absolute law: no car measures absolute heights.
    feedback : bool
        True (see :class:`RoadSystem`).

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

    feedback = True

    def __init__(self, plant, controller, law: str, parts: LoopMatrices, states: Sequence[str],
                 force_states: Sequence[str] = ()):
        self.plant, self.controller, self.law = plant, controller, law
        self._parts = parts
        self.states = tuple(states)
        # The actuator forces are outputs (in N) when they are states, after the plant's outputs and states;
        # each is the plant's input j.
        self._forces = {name: j for j, name in enumerate(force_states)}
        self.outputs = tuple(plant.outputs) + tuple(plant.states) + tuple(force_states)
        self._known = frozenset(self.outputs)
        self.realisable = law != "absolute"  # the road-relative law and an output feedback use what a car measures
        self.model = plant.model

    def __repr__(self) -> str:
        label = "" if self.realisable else ", physically unrealisable"
        return f"ClosedLoop({self.plant.model!r} under {self.controller.label!r}, {self.law} law{label})"

    @property
    def label(self) -> str:
        """The controller's label, with the law when it is not the road-relative one.

        Examples
        --------
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> skyhook = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]])
        >>> skyhook.close().label, skyhook.close(law="absolute").label
        ('static gain', 'static gain [absolute law, unrealisable]')
        """
        return self.controller.label + ("" if self.realisable else " [absolute law, unrealisable]")

    @property
    def road_inputs(self) -> tuple[str, ...]:
        """The plant's road inputs: displacements (m), then their rates (m/s).

        Examples
        --------
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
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
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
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
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
        >>> loop.road_input_positions().shape
        (1, 2)
        """
        return self.plant.road_input_positions()

    def plant_rows(self, C: np.ndarray, D_u: np.ndarray, D_w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Output rows on the plant, y = C x + D_u f + D_w w (f its actuator forces), as rows on the loop.

        With an actuator lag the forces are states of the loop, so D_u moves
        into C; without one they are the loop's commands u.

        Parameters
        ----------
        C : ndarray, shape (p, nx)
            Rows on the plant's states.
        D_u : ndarray, shape (p, m)
            Rows on the actuator forces, per N.
        D_w : ndarray, shape (p, 2r)
            Rows on the road heights and rates.

        Returns
        -------
        C : ndarray, shape (p, nz)
            Rows on the loop's states.
        D_u : ndarray, shape (p, m)
            Rows on the loop's commands.
        D_w : ndarray, shape (p, 2r)
            Rows on the road, as given.

        Examples
        --------
        >>> from fullcar.design import Scheme, design
        >>> from fullcar.vehicle import Vehicle
        >>> car = Vehicle("quarter2")
        >>> loop = design(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0, time_constant=0.01)).close(car)
        >>> _, C, D_u, D_w = car.output_rows(["u_force"])
        >>> C_z, D_z, _ = loop.plant_rows(C, D_u, D_w)
        >>> C_z.tolist(), D_z.tolist()  # the force is the actuator's state
        ([[0.0, 0.0, 0.0, 0.0, 1.0]], [[0.0]])
        """
        p = self._parts
        nx, m = len(self.plant.states), p.B.shape[1]
        C_z = np.zeros((C.shape[0], p.A.shape[0]))
        C_z[:, :nx] = C
        if self._forces:
            C_z[:, nx:nx + m] = D_u
            return C_z, np.zeros_like(D_u), D_w
        return C_z, D_u, D_w

    def _rows(self, outputs) -> tuple[list[str], LoopMatrices]:
        """The output names and the loop's parts with their rows."""
        if isinstance(outputs, str):
            outputs = list(self.plant.states) if outputs == "states" else (
                list(self.outputs) if outputs == "all" else [outputs])
        names = list(outputs)
        unknown = [o for o in names if o not in self._known]
        if unknown:
            from fullcar.errors import InputError

            raise InputError(f"outputs: {', '.join(map(repr, unknown))} not among the loop's outputs "
                             f"({', '.join(self.outputs)})")
        p = self._parts
        nx, m, nw = len(self.plant.states), p.B.shape[1], p.G.shape[1]
        C, D_u, D_w = np.zeros((len(names), nx)), np.zeros((len(names), m)), np.zeros((len(names), nw))
        at = [k for k, o in enumerate(names) if o not in self._forces]
        if at:
            _, C[at], D_u[at], D_w[at] = self.plant.output_rows([names[k] for k in at])
        for k, o in enumerate(names):
            if o in self._forces:
                D_u[k, self._forces[o]] = 1.0
        C, D_u, D_w = self.plant_rows(C, D_u, D_w)
        return names, p._replace(C=C, D_u=D_u, D_w=D_w)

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
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
        >>> loop.loop_matrices(["suspension_travel"]).C.shape
        (1, 4)
        """
        return self._rows(outputs)[1]

    def road_matrices(self, outputs: str | Sequence[str] = "states") -> RoadMatrices:
        """The linear closed loop (no saturation) as a road-driven system: :meth:`LoopMatrices.closed`.

        Parameters
        ----------
        outputs : str or sequence of str
            As in :meth:`loop_matrices`.

        Returns
        -------
        RoadMatrices
            ż = A z + G w, y = C z + D w with w the road heights and rates, and
            the names and units of states and outputs.

        Examples
        --------
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
        >>> rm = loop.road_matrices(["z_s_ddot", "u_force"])
        >>> rm.A.shape, rm.D.shape, rm.units
        ((4, 4), (2, 2), ('m/s^2', 'N'))
        """
        names, parts = self._rows(outputs)
        return parts.closed(self.states, names, [self.unit(n) for n in names])

    def poles(self) -> np.ndarray:
        """Closed-loop poles, rad/s (the road does not move them).

        Returns
        -------
        ndarray, shape (nz,)
            Eigenvalues of A − B K, complex.

        Examples
        --------
        >>> from fullcar.design import static_controller
        >>> from fullcar.vehicle import Vehicle
        >>> loop = static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]).close()
        >>> bool(loop.poles().real.max() < 0)
        True
        """
        return np.linalg.eigvals(self.road_matrices([]).A)
