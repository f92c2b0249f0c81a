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
from fullcar.validation import names_problem, time_scales
from fullcar.vehicle import Vehicle

from .coordinates import deflection_gain, kinematic_map, static_road_response
from .scheme import FORCE_LIMIT_RANGE, LAG_RANGE

__all__ = ["Controller", "load_controller", "static_controller", "CONTROLLER_FORMAT", "MAX_GAIN"]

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


def load_controller(path: str | Path) -> Controller:
    """A controller from the JSON that :meth:`Controller.save` (``fullcar design -o``) wrote.

    The file is checked whole against its schema before anything is built
    (``docs/errors.md``): its ``"format"`` version, its ``"kind"``, every
    key's type, the state and input names against the model's (names and
    order), every matrix's shape, the actuator's ranges, the road offset
    against the model's static response, gains up to :data:`MAX_GAIN`, and the
    closed loop on the design model stable. The design model is rebuilt from
    the model name and parameters in the file.

    Parameters
    ----------
    path : str or Path
        The controller file (JSON).

    Returns
    -------
    Controller
        The controller, ready for :meth:`Controller.close`; its ``riccati``
        is empty (not stored in the file) and its ``poles`` are those of the
        closed loop on the design model.

    Raises
    ------
    InputError
        Not JSON, not a controller file, an old or unknown format version, or
        any schema problem (all listed on ``.problems``), or a gain whose loop
        is unstable.
    NumericalError
        A closed loop whose poles cannot be computed in double precision.

    Examples
    --------
    >>> import json
    >>> import numpy as np
    >>> from fullcar.design import Scheme, design, load_controller
    >>> from fullcar.vehicle import Vehicle
    >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
    >>> path = controller.save("ride.json")
    >>> loaded = load_controller("ride.json")
    >>> loaded.label, bool(np.array_equal(loaded.gain, controller.gain))
    ('ride / independent', True)
    >>> document = json.loads(path.read_text())
    >>> document["format"], document["kind"]
    (1, 'state-feedback')
    >>> document["states"] = ["z_u", "z_s", "z_s_dot", "z_u_dot"]
    >>> _ = path.write_text(json.dumps(document))
    >>> load_controller("ride.json")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: ride.json: 1 problem(s) in the controller:
      - states: the same names as quarter2's in another order: position 0 holds 'z_u', quarter2's is 'z_s'; ...
    """
    from fullcar.files import parse_json, read_text

    data = parse_json(read_text(path, what="controller file"), str(path), "controller file")
    kind = _kind(data, str(path))
    return _KINDS[kind](data, str(path))


def _kind(data, source: str) -> str:
    """The file's kind, after its format version checks out."""
    if not isinstance(data, dict):
        raise InputError(f"{source}: not a fullcar controller file: expected a JSON object, got "
                         f"{type(data).__name__}")
    if "format" not in data:
        missing = [k for k in ("model", "gain", "states", "inputs") if k not in data]
        if missing:
            raise InputError(f"{source}: not a fullcar controller file (no \"format\" key; missing "
                             f"{', '.join(missing)})")
        raise InputError(f"{source}: controller file format 0 (unversioned, from an older fullcar); this fullcar "
                         f"reads format {CONTROLLER_FORMAT}: design it again (fullcar design ... -o FILE)")
    version = data["format"]
    if isinstance(version, bool) or not isinstance(version, int) or version != CONTROLLER_FORMAT:
        raise InputError(f"{source}: controller file format {version!r}; this fullcar reads format "
                         f"{CONTROLLER_FORMAT} only" + (": design it again (fullcar design ... -o FILE)"
                                                        if isinstance(version, int) and version < CONTROLLER_FORMAT
                                                        else ": it was written by a newer fullcar"))
    kind = data.get("kind", "state-feedback")
    if not isinstance(kind, str) or kind not in _KINDS:
        raise InputError(f"{source}: \"kind\": must be one of {', '.join(map(repr, _KINDS))}, got {kind!r}"[:300])
    return kind


#: The schema of a state-feedback controller file: key → its JSON type, required or not.
_STATE_FEEDBACK_KEYS = {
    "format": (int, True), "kind": (str, False), "model": (str, True), "parameters": (dict, True),
    "states": (list, True), "inputs": (list, True), "gain": (list, True), "road_offset": (dict, True),
    "road_model": (dict, True), "actuator": (dict, True), "label": (str, False), "law": (str, False),
    "output_weights": (dict, False), "input_weights": (dict, False), "measured": (list, False),
    "poles_rad_per_s": (list, False), "design_rms": (dict, False), "info": (dict, False), "margins": (dict, False),
}
_ROAD_MODEL_KEYS = {"variant": (str, True), "states": (list, True), "leaders": (list, True),
                    "delays_s": (dict, False), "A": (list, True), "B": (list, True), "C": (list, True),
                    "D": (list, True)}
_ROAD_OFFSET_KEYS = {"rows": (list, True), "columns": (list, True), "X_r": (list, True)}
_ACTUATOR_KEYS = {"time_constant_s": ((int, float), True), "force_limit_N": ((int, float), True)}
_JSON_TYPES = {int: "an integer", str: "a string", dict: "an object", list: "an array", (int, float): "a number"}


def _keys(table: dict, schema: dict, where: str, problems: list[str], extra: bool = False) -> bool:
    """Check ``table``'s keys and value types against ``schema``; True when every required key is usable."""
    usable = True
    for key, (kind, required) in schema.items():
        if key not in table:
            if required:
                problems.append(f"{where}{key}: missing")
                usable = False
        elif isinstance(table[key], bool) or not isinstance(table[key], kind):
            problems.append(f"{where}{key}: expected {_JSON_TYPES[kind]}, got {type(table[key]).__name__} "
                            f"{table[key]!r}"[:200])
            usable = usable and not required
    if not extra:
        unknown = [k for k in table if k not in schema]
        if unknown:
            problems.append(f"{where[:-1] if where else 'file'}: unknown key(s) {', '.join(map(repr, unknown[:8]))}")
    return usable


def _array(value, where: str, shape: tuple[int, int], problems: list[str]) -> np.ndarray | None:
    """A JSON array as a finite float matrix of ``shape`` ([] stands for an empty matrix), or None (a problem)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        problems.append(f"{where}: expected a rectangular array of numbers")
        return None
    if array.size == 0 and 0 in shape:
        array = array.reshape(shape)
    if array.shape != shape:
        problems.append(f"{where}: expected shape {shape}, got {array.shape}")
        return None
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        problems.append(f"{where}: not finite at {np.unravel_index(bad[0], shape)}")
        return None
    return array


def _names(value, where: str, problems: list[str]) -> list[str] | None:
    if not all(isinstance(v, str) for v in value):
        problems.append(f"{where}: expected an array of names (strings)")
        return None
    return list(value)


def _actuator_problems(time_constant, force_limit, where: str) -> list[str]:
    """The actuator's lag (s) and limit (N) within the scheme's ranges (0: ideal, none)."""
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
    problems = _actuator_problems(c.time_constant, c.force_limit, "")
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
    gain = _array(c.gain, "gain", (m, nz), problems)
    if gain is not None and np.abs(gain).max(initial=0.0) > MAX_GAIN:
        i, j = np.unravel_index(np.argmax(np.abs(gain)), gain.shape)
        problems.append(f"gain[{model.inputs[i]}, {expected_states[j]}] = {gain[i, j]:.3g}: beyond {MAX_GAIN:g}, "
                        "where the closed loop's poles are out of double precision's reach")
    nr = len(model.road_inputs) // 2
    _array(c.road_offset, "road_offset", (len(model.states), nr), problems)
    rm = c.road_model
    if tuple(rm.leaders) and (min(rm.leaders) < 0 or max(rm.leaders) >= nr):
        problems.append(f"road_model.leaders: indices must lie in 0..{nr - 1}, got {tuple(rm.leaders)}")
    for key, value in (("output_weights", c.output_weights), ("input_weights", c.input_weights),
                       ("design_rms", c.design_rms), ("info", c.info)):
        if not isinstance(value, dict) and not hasattr(value, "keys"):
            problems.append(f"{key}: expected a mapping, got {type(value).__name__}")
    return problems


def _state_feedback(data: dict, source: str) -> Controller:
    """Read a state-feedback controller file (format 1): its schema, then the loop's stability."""
    from fullcar.errors import FullcarError, one_line
    from fullcar.models import resolve
    from fullcar.road import VARIANTS

    problems: list[str] = []
    usable = _keys(data, _STATE_FEEDBACK_KEYS, "", problems)
    rm = data.get("road_model") if isinstance(data.get("road_model"), dict) else None
    offset = data.get("road_offset") if isinstance(data.get("road_offset"), dict) else None
    actuator = data.get("actuator") if isinstance(data.get("actuator"), dict) else None
    if rm is not None:
        usable &= _keys(rm, _ROAD_MODEL_KEYS, "road_model.", problems, extra=True)
        if isinstance(rm.get("variant"), str) and rm["variant"] not in VARIANTS:
            problems.append(f"road_model.variant: must be one of {', '.join(VARIANTS)}, got {rm['variant']!r}")
    if offset is not None:
        usable &= _keys(offset, _ROAD_OFFSET_KEYS, "road_offset.", problems)
    if actuator is not None:
        usable &= _keys(actuator, _ACTUATOR_KEYS, "actuator.", problems)
        if usable:
            problems += _actuator_problems(actuator["time_constant_s"], actuator["force_limit_N"], "actuator.")
    vehicle = None
    if isinstance(data.get("model"), str) and isinstance(data.get("parameters"), dict):
        try:
            # A data file names its model, never code: a .py here is refused before anything is imported.
            vehicle = Vehicle(resolve(data["model"], source=f"{source}: \"model\""), data["parameters"])
            with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused just below, by name
                time_scales(vehicle.model, vehicle.state_space()[0])  # parameters no analysis can compute with
        except FullcarError as exc:
            vehicle = None
            problems.append(f"model {data['model']!r}: {one_line(exc)}"[:600])
    if vehicle is None or not usable:
        problems = problems or ["the file cannot be checked against its model"]
        raise InputError.from_problems(source, problems, _PROBLEMS)

    nr = len(vehicle.road_inputs) // 2
    displacement = list(vehicle.road_inputs[:nr])
    lag = actuator["time_constant_s"] > 0  # no float() yet: an integer beyond the float range is a listed problem
    inputs = _names(data["inputs"], "inputs", problems)
    road_states = _names(rm["states"], "road_model.states", problems)
    leaders = _names(rm["leaders"], "road_model.leaders", problems)
    for where, value, expected in (("inputs", inputs, vehicle.inputs),
                                   ("road_offset.rows", _names(offset["rows"], "road_offset.rows", problems),
                                    vehicle.states),
                                   ("road_offset.columns", _names(offset["columns"], "road_offset.columns", problems),
                                    displacement)):
        if value is not None and (problem := names_problem(where, value, expected, vehicle.model)):
            problems.append(problem)
    if leaders is not None:
        unknown = [name for name in leaders if name not in displacement]
        if unknown:
            problems.append(f"road_model.leaders: {', '.join(map(repr, unknown))} not among the model's road "
                            f"inputs ({', '.join(displacement)})")
            leaders = None
        elif not leaders or len(set(leaders)) != len(leaders):
            problems.append(f"road_model.leaders: expected distinct road inputs, at least one, got {leaders}")
            leaders = None
    states = _names(data["states"], "states", problems)
    if states is not None and road_states is not None:
        expected = list(vehicle.states) + ([f"{u}_actuator" for u in vehicle.inputs] if lag else []) + road_states
        if problem := names_problem("states", states, expected, vehicle.model):
            problems.append(problem)
    nx, m = len(vehicle.states), len(vehicle.inputs)
    nz = len(road_states) if road_states is not None else None
    gain = X = road = None
    if nz is not None:
        nw = len(leaders) if leaders is not None else None
        A = _array(rm["A"], "road_model.A", (nz, nz), problems)
        C = _array(rm["C"], "road_model.C", (nr, nz), problems)
        if nw is not None:
            B = _array(rm["B"], "road_model.B", (nz, nw), problems)
            D = _array(rm["D"], "road_model.D", (nr, nw), problems)
            if D is not None and np.linalg.cond(D[[displacement.index(n) for n in leaders]]) > 1e12:
                problems.append("road_model.D: its rows of the leading road inputs are singular, so the road "
                                "states cannot be rebuilt from the measured rates")
            elif not any(v is None for v in (A, B, C, D)):
                road = RoadModel(rm["variant"], A, B, C, D, tuple(displacement.index(n) for n in leaders),
                                 np.eye(nw), tuple(road_states), {}, {})
        gain = _array(data["gain"], "gain", (m, nx + (m if lag else 0) + nz), problems)
        if gain is not None and np.abs(gain).max(initial=0.0) > MAX_GAIN:
            problems.append(f"gain: an entry of {np.abs(gain).max():.3g} is beyond {MAX_GAIN:g}, where the closed "
                            "loop's poles are out of double precision's reach")
    X = _array(offset["X_r"], "road_offset.X_r", (nx, nr), problems)
    if X is not None:
        static = static_road_response(vehicle)
        if not np.allclose(X, static, rtol=1e-9, atol=1e-12):
            problems.append(f"road_offset.X_r: differs from {vehicle.model}'s static response to the road by up to "
                            f"{np.abs(X - static).max():.3g} m per m: the file's model or parameters were changed")
    if problems or road is None or gain is None:
        raise InputError.from_problems(source, problems or ["the road model cannot be built"], _PROBLEMS)
    label = data.get("label", "loaded")
    controller = Controller(vehicle, label, tuple(states), tuple(inputs), gain, X, road,
                            float(actuator["time_constant_s"]), float(actuator["force_limit_N"]), np.zeros((0, 0)),
                            np.array([]), data.get("output_weights", {}), data.get("input_weights", {}),
                            info=data.get("info", {}))
    controller.poles = stable_poles(controller, source)
    return controller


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


#: Controller file kinds → their readers (the file's ``"kind"``; default ``"state-feedback"``).
_KINDS = {"state-feedback": _state_feedback}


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
