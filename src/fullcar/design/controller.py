"""A designed controller: its gain, what it must measure, and how it closes around a plant.

The gain K acts on the design state [e, f, z]: e = x − X r, the vehicle's
state measured from its static configuration on the current road; f, the
actuator forces (with an actuator lag); z, the road states of the design's
road model. u = −K [e; f; z] needs, on a real car:

* element deflections (suspension travel sensors; tyre deflections estimated),
  for e's displacement part, since e_q = K⁻¹ Wᵀ diag(k) Δ;
* absolute velocities of the wheels and the body (integrated accelerometers);
* actuator forces (load cells), with an actuator lag;
* for preview and coherence models, the road rate under the leading wheels
  (from the front axle's wheel and tyre signals, or a preview sensor).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fullcar.errors import ArgumentTypeError, InputError, NumericalError
from fullcar.loop import LAWS, ClosedLoop, LoopMatrices
from fullcar.road.statespace import RoadModel, road_model
from fullcar.schema import matrix
from fullcar.validation import names_problem
from fullcar.vehicle import Vehicle

from .coordinates import deflection_gain, kinematic_map, static_road_response
from .scheme import FORCE_LIMIT_RANGE, LAG_RANGE

__all__ = ["Controller", "static_controller", "stable_poles", "actuator_problems", "ACTUATOR_KEYS", "CONTROLLER_FORMAT",
           "MAX_GAIN"]

#: The version of the controller file that :meth:`Controller.save` writes and :func:`load_controller` reads
#: (its ``"format"`` key). Version 1 is the first versioned one; files without the key are older.
CONTROLLER_FORMAT = 1
#: Largest gain entry accepted (N/m, N·s/m, N/N, ...): the shipped designs stay below 1e5; beyond 1e15 the
#: closed loop's poles lie more than 1e12 times the car's own apart, where double precision loses them.
MAX_GAIN = 1e15
_PROBLEMS = "problem(s) in the controller"


@dataclass
class Controller:
    """An LQ state feedback on a design model, with its road model and actuator.

    Made by :func:`~fullcar.design.design`, :func:`load_controller` or
    :func:`static_controller`; every field is also a constructor argument.

    Attributes
    ----------
    design_model : Vehicle
        The model it was designed on.
    label : str
        Scheme and variant, e.g. ``"comfort / preview"``.
    states : tuple of str
        Columns of ``gain``: the design model's states (as e = x − X r), then
        ``<input>_actuator`` forces (with a lag), then road states.
    inputs : tuple of str
        Actuators (rows of ``gain``), N.
    gain : ndarray (m, nz)
        u = −gain · [e; f; z], SI units (N/m, N·s/m, N/N, N per road-state unit).
    road_offset : ndarray (2n, r)
        X: the design model's static state per m of road under each road input.
    road_model : RoadModel
        The design's model of the road rates (:func:`~fullcar.road.road_model`).
    time_constant : float
        Actuator lag, s (0: ideal actuator).
    force_limit : float
        Actuator saturation in time simulations, N (0: none).
    riccati : ndarray (nz, nz)
        The Riccati solution of the design (empty for loaded or static gains).
    poles : ndarray (nz,)
        Closed-loop poles of the design model, rad/s.
    output_weights : dict
        Output or state name → weight of the cost, 1/(output unit)².
    input_weights : dict
        Actuator name → weight of the cost, 1/N².
    design_rms : dict
        Stationary RMS of each weighted output and actuator force on the
        design model under its road model (class C, the design speed), SI units.
    info : dict
        Scheme, variant, speed and road-model details.

    Examples
    --------
    >>> from fullcar.design import Scheme, design
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> controller = design(car, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0))
    >>> controller.label, controller.states, controller.gain.shape
    ('ride / independent', ('z_s', 'z_u', 'z_s_dot', 'z_u_dot'), (1, 4))
    >>> {name: round(rms, 3) for name, rms in controller.design_rms.items()}  # m/s^2, m, N
    {'z_s_ddot': 0.4, 'suspension_travel': 0.014, 'u_command': 294.4}
    >>> print(*controller.measured_signals(), sep="\\n")
    element deflections (suspension, tyre): suspension travel measured, tyre deflection estimated
    absolute velocities of wheels and body (integrated accelerometers)
    """

    design_model: object
    label: str
    states: tuple
    inputs: tuple
    gain: np.ndarray
    road_offset: np.ndarray
    road_model: RoadModel
    time_constant: float
    force_limit: float
    riccati: np.ndarray
    poles: np.ndarray
    output_weights: dict
    input_weights: dict
    design_rms: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        """Types, names and shapes against the design model, actuator ranges; every problem raised at once."""
        if not isinstance(self.design_model, Vehicle):
            raise ArgumentTypeError(f"design_model: expected a Vehicle, got {type(self.design_model).__name__} "
                                    f"{self.design_model!r}"[:200])
        if not isinstance(self.road_model, RoadModel):
            raise ArgumentTypeError(f"road_model: expected a RoadModel (fullcar.road.road_model), got "
                                    f"{type(self.road_model).__name__}")
        problems = controller_problems(self)
        if problems:
            shown = self.label if isinstance(self.label, str) else "?"
            raise InputError.from_problems(f"Controller {shown!r}", problems, _PROBLEMS)
        self.states, self.inputs = tuple(self.states), tuple(self.inputs)
        self.gain = np.asarray(self.gain, dtype=float)
        self.road_offset = np.asarray(self.road_offset, dtype=float)
        self.time_constant, self.force_limit = float(self.time_constant), float(self.force_limit)

    # -- blocks of the gain ------------------------------------------------------
    @property
    def _nx(self) -> int:
        return len(self.design_model.states)

    @property
    def _nf(self) -> int:
        return len(self.inputs) if self.time_constant > 0 else 0

    @property
    def vehicle_gain(self) -> np.ndarray:
        """K_e (m, 2n): the part acting on e = x − X r, N/m and N·s/m.

        Examples
        --------
        >>> from fullcar.design import Scheme, design
        >>> from fullcar.vehicle import Vehicle
        >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
        >>> controller.vehicle_gain.shape
        (1, 4)
        """
        return self.gain[:, : self._nx]

    def measured_signals(self) -> list[str]:
        """What a car must measure or estimate to apply this law.

        Returns
        -------
        list of str
            One line per kind of signal.

        Examples
        --------
        >>> from fullcar.design import Scheme, design
        >>> from fullcar.vehicle import Vehicle
        >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
        >>> len(controller.measured_signals())
        2
        """
        module = self.design_model.module
        roles = sorted({module.ELEMENT_ROLES[e] for e in module.ELEMENTS})
        needs = [f"element deflections ({', '.join(roles)}): suspension travel measured, tyre deflection estimated",
                 "absolute velocities of wheels and body (integrated accelerometers)"]
        if self._nf:
            needs.append("actuator forces (load cells)")
        if self.road_model.A.shape[0]:
            lead = [self.design_model.road_inputs[i] for i in self.road_model.leaders]
            needs.append(f"road rate under the leading wheels {', '.join(lead)} (front-axle estimate or preview sensor)")
        return needs

    def deflection_form(self) -> tuple[np.ndarray, np.ndarray]:
        """(K_Δ, K_v): the vehicle part as u = −K_Δ Δ − K_v q̇ on element deflections and velocities.

        Returns
        -------
        K_delta : ndarray, shape (m, elements)
            N/m on the extensions of the design model's elements.
        K_v : ndarray, shape (m, n)
            N·s/m (N·s/rad) on the coordinate rates.

        See :func:`~fullcar.design.deflection_gain`.

        Examples
        --------
        >>> from fullcar.design import Scheme, design
        >>> from fullcar.vehicle import Vehicle
        >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
        >>> [part.shape for part in controller.deflection_form()]
        [(1, 2), (1, 2)]
        """
        return deflection_gain(self.design_model, self.vehicle_gain)

    # -- the loop ------------------------------------------------------------------
    def close(self, plant=None, law: str = "road-relative") -> ClosedLoop:
        """This controller on ``plant`` (default: its design model).

        Parameters
        ----------
        plant : Vehicle, optional
            Any model of the same car: the gain reaches its states through the
            kinematic map of the shared elements (:func:`kinematic_map`).
        law : {"road-relative", "absolute"}
            "road-relative": u = −K(x − X r), what a car can apply.
            "absolute": u = −K x, the paper's literal law; it needs absolute
            heights no car can measure, and holds the body at its old height
            when the road rises. Shown only for contrast.

        Returns
        -------
        ClosedLoop
            The plant under this controller.

        Examples
        --------
        Designed on the 7-DOF model, applied to the 8-DOF car:

        >>> from fullcar.design import design
        >>> from fullcar.vehicle import Vehicle
        >>> controller = design(Vehicle("full7", seat="lump"), "li-chen", variant="independent")
        >>> loop = controller.close(Vehicle("full8"))
        >>> loop.plant.model, bool(loop.poles().real.max() < 0)
        ('full8', True)
        >>> controller.close(Vehicle("full8"), law="absolute").realisable
        False
        """
        if law not in LAWS:
            raise InputError(f"law: must be one of {', '.join(LAWS)}, got {law!r}")
        if plant is not None and not isinstance(plant, Vehicle):
            raise ArgumentTypeError(f"plant: expected a Vehicle (e.g. Vehicle({plant!r})), got "
                                    f"{type(plant).__name__} {plant!r}"[:200])
        plant = plant or self.design_model
        if plant is self.design_model:
            P = np.eye(len(self.design_model.coordinates))
        else:
            P = kinematic_map(self.design_model, plant).P
        A, B, G = plant.state_space()
        nx, m = B.shape
        nr = G.shape[1] // 2
        rm = self.road_model
        A_o, B_o = rm.observer()
        nz, nf = A_o.shape[0], self._nf
        n = nx + nf + nz
        A_l = np.zeros((n, n))
        B_l = np.zeros((n, m))
        G_l = np.zeros((n, 2 * nr))
        A_l[:nx, :nx] = A
        G_l[:nx] = G
        if nf:
            A_l[:nx, nx:nx + nf] = B
            A_l[nx:nx + nf, nx:nx + nf] = -np.eye(m) / self.time_constant
            B_l[nx:nx + nf] = np.eye(m) / self.time_constant
        else:
            B_l[:nx] = B
        if nz:
            A_l[nx + nf:, nx + nf:] = A_o
            G_l[nx + nf:, [nr + i for i in rm.leaders]] = B_o
        # K_e acts on [q, q̇] of the design model, each through q_design = P q_plant.
        K_e = self.vehicle_gain
        n_d = P.shape[0]
        K = np.empty((m, n))
        K[:, :nx // 2] = K_e[:, :n_d] @ P
        K[:, nx // 2:nx] = K_e[:, n_d:] @ P
        K[:, nx:] = self.gain[:, self._nx:]
        K_w = np.zeros((m, 2 * nr))
        if law == "road-relative":
            K_w[:, :nr] = -K_e @ self.road_offset
        limit = np.full(m, self.force_limit) if self.force_limit > 0 else None
        parts = LoopMatrices(A_l, B_l, G_l, K, K_w, None, None, None, limit)
        force_states = [f"{u}_actuator" for u in self.inputs] if nf else []
        states = list(plant.states) + force_states + list(rm.states)
        return ClosedLoop(plant, self, law, parts, states, force_states)

    # -- files ---------------------------------------------------------------------
    def to_dict(self, margins: dict | None = None) -> dict:
        """The JSON document of ``fullcar design`` (keys ``states``, ``inputs``, ``gain``, ...).

        Parameters
        ----------
        margins : dict, optional
            Loop margins (:func:`~fullcar.design.evaluate.margins`) to store too.

        Returns
        -------
        dict
            JSON-serialisable; SI units, named in the keys where not implied.

        Examples
        --------
        >>> from fullcar.design import Scheme, design
        >>> from fullcar.vehicle import Vehicle
        >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
        >>> document = controller.to_dict()
        >>> document["model"], document["label"], document["actuator"]
        ('quarter2', 'ride / independent', {'time_constant_s': 0.0, 'force_limit_N': 0.0})
        """
        def real(z):
            return [[float(v.real), float(v.imag)] for v in z]

        data = {
            "format": CONTROLLER_FORMAT,
            "kind": "state-feedback",
            "law": "u = -K (x - X_r r): gain K on the design state [x - X_r r, actuator forces, road states]",
            "model": self.design_model.model,
            "label": self.label,
            "states": list(self.states),
            "inputs": list(self.inputs),
            "gain": self.gain.tolist(),
            "road_offset": {"rows": list(self.design_model.states),
                            "columns": list(self.design_model.road_inputs[: len(self.design_model.road_inputs) // 2]),
                            "X_r": self.road_offset.tolist()},
            "output_weights": self.output_weights,
            "input_weights": self.input_weights,
            "actuator": {"time_constant_s": self.time_constant, "force_limit_N": self.force_limit},
            "road_model": {"variant": self.road_model.variant, "states": list(self.road_model.states),
                           "leaders": [self.design_model.road_inputs[i] for i in self.road_model.leaders],
                           "delays_s": {k: v[1] for k, v in self.road_model.delays.items()},
                           "A": self.road_model.A.tolist(), "B": self.road_model.B.tolist(),
                           "C": self.road_model.C.tolist(), "D": self.road_model.D.tolist(),
                           **{k: v for k, v in self.road_model.info.items()}},
            "measured": self.measured_signals(),
            "poles_rad_per_s": real(self.poles),
            "design_rms": dict(self.design_rms),
            "info": self.info,
            "parameters": {k: float(v) for k, v in self.design_model.params.items()},
        }
        if margins is not None:
            data["margins"] = margins
        return data

    def save(self, path: str | Path, margins: dict | None = None) -> Path:
        """Write :meth:`to_dict` as strict JSON, atomically (:func:`fullcar.files.write_text`).

        Parameters
        ----------
        path : str or Path
            The file to write; :func:`load_controller` reads it back.
        margins : dict, optional
            Loop margins to store with the gain.

        Returns
        -------
        Path
            The file written (:func:`fullcar.files.write_text` returns it).

        Examples
        --------
        >>> from fullcar.design import Scheme, design
        >>> from fullcar.vehicle import Vehicle
        >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
        >>> controller.save("ride.json").name
        'ride.json'
        """
        from fullcar.files import json_text, write_text

        return write_text(path, json_text(self.to_dict(margins), what="controller file"))




#: The schema of a controller file's ``actuator`` table (both kinds): key → (JSON type, required).
ACTUATOR_KEYS = {"time_constant_s": ((int, float), True), "force_limit_N": ((int, float), True)}


def actuator_problems(time_constant, force_limit, where: str) -> list[str]:
    """The problems of an actuator's lag and force limit against the scheme loader's ranges.

    Parameters
    ----------
    time_constant : float
        First-order lag, s; 0 for an ideal actuator, else in :data:`~fullcar.design.scheme.LAG_RANGE`.
    force_limit : float
        Saturation, N; 0 for none, else in :data:`~fullcar.design.scheme.FORCE_LIMIT_RANGE`.
    where : str
        Prefix of the keys in the messages (``"actuator."``).

    Returns
    -------
    list of str
        Empty when both are allowed.

    Examples
    --------
    >>> from fullcar.design.controller import actuator_problems
    >>> actuator_problems(0.005, 0.0, "actuator.")
    []
    >>> actuator_problems(1e300, -1.0, "actuator.")  # doctest: +NORMALIZE_WHITESPACE
    ['actuator.time_constant = 1e+300 s: must be 0 or in (1e-05, 10] s',
     'actuator.force_limit = -1.0 N: must be 0 or in (0, 1e+07] N']
    """
    problems = []
    for key, value, (low, high), unit in ((f"{where}time_constant", time_constant, LAG_RANGE, "s"),
                                          (f"{where}force_limit", force_limit, FORCE_LIMIT_RANGE, "N")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            problems.append(f"{key}: expected a number, got {type(value).__name__}")
        elif value != 0 and not low < value <= high:
            problems.append(f"{key} = {value!r} {unit}: must be 0 or in ({low:g}, {high:g}] {unit}")
    return problems


def controller_problems(controller: Controller) -> list[str]:
    """Every problem of a state-feedback controller's fields against its design model (see :class:`Controller`).

    Parameters
    ----------
    controller : Controller
        Its ``design_model`` a Vehicle and its ``road_model`` a RoadModel.

    Returns
    -------
    list of str
        One sentence per problem: names, shapes, finiteness, the gain's size, the actuator's ranges.

    Examples
    --------
    >>> from fullcar.design import static_controller
    >>> from fullcar.design.controller import controller_problems
    >>> from fullcar.vehicle import Vehicle
    >>> controller_problems(static_controller(Vehicle("quarter2"), [[0.0, 0.0, 2000.0, 0.0]]))
    []
    """
    c, model = controller, controller.design_model
    problems = actuator_problems(c.time_constant, c.force_limit, "")
    if not isinstance(c.label, str):
        problems.append(f"label: expected a str, got {type(c.label).__name__}")
    lag = not problems and c.time_constant > 0
    expected_states = list(model.states) + ([f"{u}_actuator" for u in model.inputs] if lag else []) + list(
        c.road_model.states)
    for name, given, expected in (("inputs", c.inputs, model.inputs), ("states", c.states, expected_states)):
        try:
            problem = names_problem(name, given, expected, f"{model.model}")
        except TypeError:
            problem = f"{name}: expected a sequence of names, got {type(given).__name__}"
        if problem:
            problems.append(problem)
    m, nz = len(model.inputs), len(expected_states)
    gain = matrix(c.gain, "gain", (m, nz), problems)
    if gain is not None and np.abs(gain).max(initial=0.0) > MAX_GAIN:
        i, j = np.unravel_index(np.argmax(np.abs(gain)), gain.shape)
        problems.append(f"gain[{model.inputs[i]}, {expected_states[j]}] = {gain[i, j]:.3g}: beyond {MAX_GAIN:g}, "
                        "where the closed loop's poles are out of double precision's reach")
    nr = len(model.road_inputs) // 2
    matrix(c.road_offset, "road_offset", (len(model.states), nr), problems)
    rm = c.road_model
    if tuple(rm.leaders) and (min(rm.leaders) < 0 or max(rm.leaders) >= nr):
        problems.append(f"road_model.leaders: indices must lie in 0..{nr - 1}, got {tuple(rm.leaders)}")
    for key, value in (("output_weights", c.output_weights), ("input_weights", c.input_weights),
                       ("design_rms", c.design_rms), ("info", c.info)):
        if not isinstance(value, dict) and not hasattr(value, "keys"):
            problems.append(f"{key}: expected a mapping, got {type(value).__name__}")
    return problems


def stable_poles(controller: Controller, source: str = "controller") -> np.ndarray:
    """The closed-loop poles of ``controller`` on its design model, rad/s; an error unless all are stable.

    Parameters
    ----------
    controller : Controller
        The controller to check.
    source : str
        Named first in the message (the file).

    Returns
    -------
    ndarray, shape (nz,)
        The poles, every real part < 0.

    Raises
    ------
    InputError
        A pole with real part >= 0: the gain does not stabilise its design model.
    NumericalError
        The poles cannot be computed (non-finite closed-loop matrix).

    Examples
    --------
    A skyhook damper keeps the quarter car stable; a negative one of 10⁶ N·s/m does not:

    >>> from fullcar.design import static_controller
    >>> from fullcar.design.controller import stable_poles
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> bool(stable_poles(static_controller(car, [[0.0, 0.0, 2000.0, 0.0]])).real.max() < 0)
    True
    >>> stable_poles(static_controller(car, [[0.0, 0.0, -1e6, 0.0]]), "skyhook")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: skyhook: the gain does not stabilise quarter2: closed-loop pole at +2.04e+03 rad/s (2 of 4 poles ...
    """
    try:
        with np.errstate(all="ignore"):
            poles = controller.close().poles()
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NumericalError(f"{source}: the closed loop's poles cannot be computed in double precision ({exc}); "
                             "check the gain's units") from None
    if not np.isfinite(poles).all():
        raise NumericalError(f"{source}: the closed loop's poles are not finite; check the gain's units")
    worst = poles[np.argmax(poles.real)]
    if worst.real >= 0:
        unstable = int(np.count_nonzero(poles.real >= 0))
        raise InputError(f"{source}: the gain does not stabilise {controller.design_model.model}: closed-loop pole at "
                         f"{worst.real:+.3g} rad/s ({unstable} of {poles.size} poles with real part >= 0); a "
                         "controller must stabilise its design model")
    return poles


def static_controller(vehicle, gain, label: str = "static gain") -> Controller:
    """A controller from a bare gain (m, 2n) on ``vehicle``'s states: ideal actuators, no road model.

    Its law is u = −gain·(x − X r) when closed road-relative; ``.close()``
    puts it on ``vehicle`` (:meth:`Controller.close`).

    Parameters
    ----------
    vehicle : Vehicle
        The model whose states (2n of them, m actuators) the gain acts on.
    gain : array_like, shape (m, 2n)
        SI units: N/m on displacements, N·s/m on velocities (N/rad, N·s/rad
        on rotations).
    label : str
        The controller's label in tables and plots.

    Returns
    -------
    Controller
        With the independent road model and no Riccati solution.

    Examples
    --------
    A skyhook damper of 2000 N·s/m on the body's velocity triples the
    damping ratio of the quarter car's body mode; a zero gain leaves its
    poles where they were:

    >>> import numpy as np
    >>> from fullcar.design import static_controller
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> skyhook = static_controller(car, [[0.0, 0.0, 2000.0, 0.0]], label="skyhook")
    >>> skyhook.label, skyhook.inputs, skyhook.time_constant
    ('skyhook', ('u',), 0.0)
    >>> def body_damping(poles):
    ...     slow = poles[np.argmin(abs(poles))]
    ...     return round(float(-slow.real / abs(slow)), 2)
    >>> body_damping(np.linalg.eigvals(car.state_space()[0])), body_damping(skyhook.close().poles())
    (0.15, 0.49)
    >>> passive = np.sort_complex(np.linalg.eigvals(car.state_space()[0]))
    >>> bool(np.allclose(np.sort_complex(static_controller(car, np.zeros((1, 4))).close().poles()), passive))
    True
    """
    from fullcar.validation import check_matrix, instance

    instance("vehicle", vehicle, Vehicle, "a Vehicle, e.g. Vehicle('quarter2')")
    K = check_matrix("gain", gain, (len(vehicle.inputs), len(vehicle.states)))
    rm = road_model(vehicle.road_input_positions(), vehicle.road_inputs[: len(vehicle.road_inputs) // 2],
                    "independent", speed=1.0)
    return Controller(vehicle, label, tuple(vehicle.states), tuple(vehicle.inputs), K, static_road_response(vehicle),
                      rm, 0.0, 0.0, np.zeros((0, 0)), np.array([]), {}, {})
