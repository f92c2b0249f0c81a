"""Model + parameters → python-control systems with named signals.

:class:`Vehicle` ties a generated model to a validated parameter set and
builds the systems users work with: actuator inputs, road inputs, or both,
and any choice of the model's outputs, all as ``control.StateSpace`` with
named states, inputs and outputs so that ``feedback``, ``series`` and
``interconnect`` keep the names. :meth:`Vehicle.state_map` maps states between
models by name, so a gain designed on ``full7`` acts on ``full8``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from types import ModuleType
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from fullcar.errors import ArgumentTypeError, InputError
from fullcar.parameters import ParameterSet, default_parameters, validate
from fullcar.validation import choice

if TYPE_CHECKING:  # python-control is imported only when a system is built
    import control

__all__ = ["Vehicle", "RoadMatrices", "state_map", "INPUT_SETS", "ROAD_FORMS"]

INPUT_SETS = ("actuators", "road", "both")
#: How the road enters a system (``road_form``): its displacements and their rates
#: w = [r, ṙ] (m, m/s), or the displacements r (m) alone.
ROAD_FORMS = ("rates", "displacement")


def state_map(target: Sequence[str], source: Sequence[str]) -> np.ndarray:
    """P with x_target = P x_source, matching states by name.

    Every target state must exist in the source; extra source states (e.g.
    the seat of an 8-DOF model seen from a 7-DOF one) are ignored.

    Parameters
    ----------
    target : sequence of str
        The state names of the model to map to (n_target,).
    source : sequence of str
        The state names of the model to map from (n_source,).

    Returns
    -------
    ndarray, shape (n_target, n_source)
        A 0/1 selection matrix, one 1 per row.

    Raises
    ------
    InputError
        When a target state is not among the source's, naming it.

    Examples
    --------
    >>> from fullcar.vehicle import state_map
    >>> print(state_map(["y1", "y1_dot"], ["y1", "y8", "y1_dot", "y8_dot"]).tolist())
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    """
    index = {name: j for j, name in enumerate(source)}
    missing = [name for name in target if name not in index]
    if missing:
        raise InputError(f"state_map: source has no state(s) {', '.join(missing)} (source states: {', '.join(source)})")
    P = np.zeros((len(target), len(source)))
    for i, name in enumerate(target):
        P[i, index[name]] = 1.0
    return P


class RoadMatrices(NamedTuple):
    """A road-driven linear system: ż = A z + G w, y = C z + D w, w = [r, ṙ].

    r are the road displacements under each road input (m) and ṙ their rates
    (m/s), in the order of the plant's ``road_inputs``. Every road system
    (:class:`fullcar.loop.RoadSystem`: the passive :class:`Vehicle`, a closed
    loop) gives one, so that every analysis works on either.

    Attributes
    ----------
    A : ndarray (nz, nz)
        System matrix, SI units (ż = A z + G w).
    G : ndarray (nz, 2r)
        Road input matrix, columns r (m) then ṙ (m/s).
    C : ndarray (ny, nz)
        Output matrix.
    D : ndarray (ny, 2r)
        Road feedthrough (e.g. tyre load from the road displacement).
    states : tuple of str (nz,)
        State names.
    outputs : tuple of str (ny,)
        Output names.
    units : tuple of str (ny,)
        SI unit of each output.

    Examples
    --------
    >>> from fullcar.vehicle import Vehicle
    >>> road = Vehicle("quarter2").road_matrices(["z_s_ddot", "tyre_load"])
    >>> print(road.A.shape, road.G.shape, road.C.shape, road.D.shape, road.units)
    (4, 4) (4, 2) (2, 4) (2, 2) ('m/s^2', 'N')
    """

    A: np.ndarray
    G: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple
    outputs: tuple
    units: tuple


def _module_names(constant: str, doc: str) -> property:
    """A read-only property: the generated module's tuple of names ``constant``."""
    return property(lambda self: getattr(self.module, constant), doc=doc)


class Vehicle:
    """A generated model with one validated parameter set.

    Parameters
    ----------
    model : str, path or module
        Name of a shipped generated model (``"full8"``), a generated module's
        ``.py`` path, or the module itself (see :func:`fullcar.models.resolve`).
    params : mapping or ParameterSet, optional
        Values in SI units; default: the default car's set for the model.
    seat : {"drop", "lump"}
        What seatless models do with the default car's seat (see
        :mod:`fullcar.parameters`); ignored when ``params`` is given.

    Examples
    --------
    A quarter car with named signals; standing on a road raised by 1 m, its
    body and wheel settle 1 m higher (static gain 1):

    >>> import control
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> print(car.states, car.inputs, car.road_inputs)
    ('z_s', 'z_u', 'z_s_dot', 'z_u_dot') ('u',) ('z_0', 'z_0_dot')
    >>> road = car.system(inputs="road", outputs=["z_s", "z_u"], road_form="displacement")
    >>> print(road.input_labels, control.dcgain(road).round(6).ravel().tolist())
    ['z_0'] [1.0, 1.0]

    A gain designed on the 7-DOF car acts on the 8-DOF car's states through
    the state map:

    >>> print(Vehicle("full7").state_map(Vehicle("full8")).shape)
    (14, 16)
    """

    #: The passive car's matrices are not a loop's, no actuator is driven, and nothing needs measuring
    #: (see fullcar.loop.RoadSystem).
    feedback, law, realisable = False, "passive", True

    def __init__(self, model: str | os.PathLike | ModuleType, params: Mapping[str, float] | None = None,
                 seat: str = "drop"):
        from fullcar.models import resolve

        if isinstance(model, os.PathLike):
            model = os.fspath(model)
        if not isinstance(model, (str, ModuleType)) or (isinstance(model, ModuleType) and not hasattr(model, "MODEL")):
            raise ArgumentTypeError(f"model: expected a generated model's name, module or path, got {type(model).__name__} "
                                    f"{model!r}"[:200])
        self.module = resolve(model)
        self.model = self.module.MODEL
        if params is None:
            params = default_parameters(self.module, seat)
        elif not isinstance(params, Mapping):
            raise ArgumentTypeError(f"params: expected a mapping of parameter name to value (SI units) or a "
                                    f"ParameterSet, got {type(params).__name__} {params!r}"[:200])
        elif not isinstance(params, ParameterSet):
            params = dict(params)
        if not (isinstance(params, ParameterSet) and params._valid_for is self.module):  # a set is immutable
            validate(params, self.module, source=f"{self.model} parameters")
        self.params = params
        self._matrices: dict = {}

    @property
    def plant(self) -> "Vehicle":
        """The car itself: a passive car is its own plant (see fullcar.loop.RoadSystem).

        Examples
        --------
        >>> from fullcar.vehicle import Vehicle
        >>> car = Vehicle("quarter2")
        >>> car.plant is car
        True
        """
        return self

    def _memo(self, key: str, build):
        """The model's matrices are fixed by its parameters: build each set once, hand it out read-only."""
        if key not in self._matrices:
            value = build()
            for array in value:
                array.flags.writeable = False
            self._matrices[key] = value
        return self._matrices[key]

    def __repr__(self) -> str:
        return f"Vehicle({self.model!r}, {len(self.params)} parameters)"

    # -- names ------------------------------------------------------------------
    coordinates = _module_names("COORDINATES", "The generalized coordinates q (m or rad), from the generated module.")
    states = _module_names("STATES", "The state names, x = [q, q̇] (m or rad, then m/s or rad/s).")
    inputs = _module_names("INPUTS", "The actuator force inputs u (N).")
    road_inputs = _module_names("ROAD_INPUTS", "Road displacements (m) then their rates (m/s).")
    outputs = _module_names("OUTPUTS", "The named outputs the generated module builds (accelerations, travels, "
                            "tyre loads, ...).")

    def with_parameters(self, **values: float) -> "Vehicle":
        """The same model with single values changed.

        Parameters
        ----------
        **values : float
            Parameter name → new value, SI units; names must be the model's.

        Returns
        -------
        Vehicle
            A new vehicle; this one is unchanged.
        """
        if isinstance(self.params, ParameterSet):
            return Vehicle(self.module, self.params.with_values(values))
        return Vehicle(self.module, dict(self.params) | values)

    # -- matrices ---------------------------------------------------------------
    def state_space(self):
        """(A, B, G) NumPy arrays (read-only); see the generated module.

        Returns
        -------
        A : ndarray (nx, nx)
            ẋ = A x + B u + G w.
        B : ndarray (nx, m)
            Actuator forces u (N).
        G : ndarray (nx, 2r)
            Road inputs w = [r, ṙ] (m, m/s).
        """
        return self._memo("state_space", lambda: self.module.state_space(self.params))

    def second_order(self):
        """(M, C, K, F, K_r, C_r) NumPy arrays (read-only).

        Returns
        -------
        tuple of ndarray
            M q̈ + C q̇ + K q = F u + K_r r + C_r ṙ: mass (n, n), damping (n, n),
            stiffness (n, n), force input (n, m), road stiffness (n, r) and
            road damping (n, r) matrices, SI units.
        """
        return self._memo("second_order", lambda: self.module.second_order(self.params))

    def road_input_positions(self) -> np.ndarray:
        """(x, y) of each road contact, m.

        Returns
        -------
        ndarray (r, 2)
            x forward and y left of the body's centre of mass, m.
        """
        return self.module.road_input_positions(self.params)

    def output_rows(self, outputs) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
        """(names, C, D, D_road) of ``outputs``: "states", "all", or names of outputs and/or states.

        y = C x + D u + D_road w, w = [r, ṙ]; shapes (ny, nx), (ny, m), (ny, 2r).

        Parameters
        ----------
        outputs : str or sequence of str
            "states", "all", or output and/or state names.

        Returns
        -------
        names : list of str
            The output names (ny,).
        C : ndarray (ny, nx)
            From the states.
        D : ndarray (ny, m)
            From the actuator forces.
        D_road : ndarray (ny, 2r)
            From the road inputs [r, ṙ].
        """
        nx = len(self.states)
        if isinstance(outputs, str):
            if outputs == "states":
                return list(self.states), np.eye(nx), np.zeros((nx, len(self.inputs))), np.zeros((nx, len(self.road_inputs)))
            outputs = list(self.outputs) if outputs == "all" else [outputs]
        out = self._memo("output_matrices", lambda: self.module.output_matrices(self.params, self.state_space()))
        names = list(outputs)
        rows_c, rows_d, rows_r = [], [], []
        for name in names:
            if name in self.outputs:
                k = self.outputs.index(name)
                rows_c.append(out.C[k]); rows_d.append(out.D[k]); rows_r.append(out.D_road[k])
            elif name in self.states:
                rows_c.append(np.eye(nx)[self.states.index(name)])
                rows_d.append(np.zeros(len(self.inputs))); rows_r.append(np.zeros(len(self.road_inputs)))
            else:
                raise InputError(f"outputs: {name!r} is neither an output ({', '.join(self.outputs)}) nor a state")
        return names, np.array(rows_c), np.array(rows_d), np.array(rows_r)

    def unit(self, name: str) -> str:
        """SI unit of a state, input, road input or output.

        Parameters
        ----------
        name : str
            A signal name of the model.

        Returns
        -------
        str
            Its unit ("m", "m/s^2", "N", ...), or "" for an unknown name.
        """
        return self.module.UNITS.get(name, "")

    def road_matrices(self, outputs: str | Sequence[str] = "states") -> RoadMatrices:
        """The passive car driven by the road: ẋ = A x + G w, y = C x + D w (actuator forces zero).

        Parameters
        ----------
        outputs : str or sequence of str, optional
            "states", "all", or output and/or state names.

        Returns
        -------
        RoadMatrices
            A, G, C, D with state and output names and units.
        """
        names, C, _, D_road = self.output_rows(outputs)
        A, _, G = self.state_space()
        return RoadMatrices(A, G, C, D_road, tuple(self.states), tuple(names), tuple(self.unit(n) for n in names))

    def loop_matrices(self, outputs: str | Sequence[str] = "states") -> None:
        """None: a passive car has no actuator commands to saturate (see fullcar.loop.RoadSystem).

        Parameters
        ----------
        outputs : str or sequence of str, optional
            As for :meth:`road_matrices`; a passive car has no loop for any of them.

        Returns
        -------
        None
            Always; a closed loop (fullcar.loop.ClosedLoop) returns its parts.
        """
        return None

    def system(self, inputs: str = "actuators", outputs: str | Sequence[str] = "states",
               road_form: str = "rates", name: str | None = None) -> "control.StateSpace":
        """A named python-control system.

        Parameters
        ----------
        inputs : {"actuators", "road", "both"}
            Actuator forces (N), road inputs, or actuators then road inputs.
        outputs : "states", "all" or list of str
            The states themselves, every model output, or the named outputs
            and/or states.
        road_form : {"rates", "displacement"}
            "rates": road inputs are [r, ṙ] (m, m/s) and the states are x.
            "displacement": road inputs are r only (m), in the realisation
            ξ = x − E r, whose states are named ``xi_<state>`` because their
            velocity entries differ from x while a road input is applied.
        name : str, optional
            The system's name; default the model's.

        Returns
        -------
        control.StateSpace
            With named states, inputs and outputs.
        """
        import control  # here, not at module import: `import fullcar.vehicle` stays light (docs/performance.md)

        choice("inputs", inputs, INPUT_SETS)
        choice("road_form", road_form, ROAD_FORMS)
        names, C, D, D_road = self.output_rows(outputs)
        A, B, G = self.state_space()
        states = list(self.states)
        road_names = list(self.road_inputs)
        D_rate = None
        if road_form == "displacement":
            rd = self.module.road_displacement_realisation(self.params)
            nr = len(road_names) // 2
            road_names = road_names[:nr]
            if isinstance(outputs, str) and outputs == "states":
                # x = ξ + E r: the state outputs of ξ-form carry E as road feedthrough.
                D_road, D_rate = rd.E.copy(), np.zeros((len(states), nr))
            else:
                D_rate = D_road[:, nr:]
                D_road = D_road[:, :nr] + C @ rd.E
            if inputs != "actuators" and np.any(D_rate):
                bad = [names[i] for i in np.flatnonzero(np.abs(D_rate).sum(axis=1))]
                raise InputError(
                    f"outputs: {', '.join(bad)} feel the road rate directly (tyre damping); with "
                    "road_form='displacement' they would need ṙ. Use road_form='rates' or other outputs."
                )
            G = rd.G
            states = [f"xi_{s}" for s in states]
        if inputs == "actuators":
            Bs, Ds, labels = B, D, list(self.inputs)
        elif inputs == "road":
            Bs, Ds, labels = G, D_road, road_names
        else:
            Bs, Ds, labels = np.hstack([B, G]), np.hstack([D, D_road]), list(self.inputs) + road_names
        return control.ss(A, Bs, C, Ds, states=states, inputs=labels, outputs=names, name=name or self.model)

    # -- other models ---------------------------------------------------------------
    def state_map(self, source: "Vehicle | Sequence[str]") -> np.ndarray:
        """P with x_self = P x_source, states matched by name (e.g. full7 from full8).

        Parameters
        ----------
        source : Vehicle or sequence of str
            The other model, or its state names.

        Returns
        -------
        ndarray (nx, n_source)
            See :func:`state_map`.
        """
        names = source.states if isinstance(source, Vehicle) else list(source)
        return state_map(self.states, names)

    def modes(self):
        """Modal analysis; see :func:`fullcar.modes.modal_analysis`.

        Returns
        -------
        ModalAnalysis
            The modes, sorted by frequency.
        """
        from fullcar.modes import modal_analysis

        return modal_analysis(self)
