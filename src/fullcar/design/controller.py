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

from fullcar.errors import InputError

from .coordinates import deflection_gain, kinematic_map, static_road_response
from fullcar.loop import LAWS, ClosedLoop, LoopMatrices
from fullcar.road.statespace import RoadModel, road_model

__all__ = ["Controller", "load_controller", "static_controller"]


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

    The design model is rebuilt from the model name and parameters in the
    file; the gain, road model and actuator are taken as written.

    Parameters
    ----------
    path : str or Path
        The controller file (JSON).

    Returns
    -------
    Controller
        The controller, ready for :meth:`Controller.close`; its ``riccati``
        and ``poles`` are empty (not stored in the file).

    Raises
    ------
    InputError
        Not JSON, not a controller file, or a gain that does not fit the model.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import Scheme, design, load_controller
    >>> from fullcar.vehicle import Vehicle
    >>> controller = design(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
    >>> path = controller.save("ride.json")
    >>> loaded = load_controller("ride.json")
    >>> loaded.label, bool(np.array_equal(loaded.gain, controller.gain))
    ('ride / independent', True)
    """
    from fullcar.files import parse_json, read_text
    from fullcar.models import resolve
    from fullcar.validation import finite_array
    from fullcar.vehicle import Vehicle

    data = parse_json(read_text(path), str(path), "controller file")
    if isinstance(data, dict) and data.get("kind") == "output-feedback":
        from .estimation import output_feedback_from_dict

        return output_feedback_from_dict(data, str(path))
    required = ("model", "states", "inputs", "gain", "road_offset", "road_model", "actuator", "parameters")
    missing = [k for k in required if not isinstance(data, dict) or k not in data]
    if missing:
        raise InputError(f"{path}: not a fullcar controller file; missing key(s) {', '.join(missing)}")
    # A data file names its model, never code: a .py here is refused before anything is imported.
    vehicle = Vehicle(resolve(data["model"], source=f"{path}: \"model\""), data["parameters"])
    rm = data["road_model"]
    mats = {k: finite_array(f"{path}: road_model.{k}", rm[k], ndim=2) if rm[k] else None for k in "ABCD"}
    leaders = tuple(vehicle.road_inputs.index(name) for name in rm["leaders"])
    nr = len(vehicle.road_inputs) // 2
    nz = len(rm["states"])
    A = mats["A"] if nz else np.zeros((0, 0))
    B = mats["B"] if nz else np.zeros((0, len(leaders)))
    C = mats["C"] if nz else np.zeros((nr, 0))
    D = mats["D"] if mats["D"] is not None else np.eye(nr)
    road = RoadModel(rm["variant"], A, B, C, D, leaders, np.eye(B.shape[1]), tuple(rm["states"]), {}, {})
    gain = finite_array(f"{path}: gain", data["gain"], ndim=2)
    expected = (len(vehicle.inputs), len(data["states"]))
    if gain.shape != expected or tuple(data["inputs"]) != tuple(vehicle.inputs):
        raise InputError(f"{path}: gain: expected {expected} for inputs {vehicle.inputs}, got {gain.shape}")
    X = finite_array(f"{path}: road_offset.X_r", data["road_offset"]["X_r"], ndim=2)
    act = data["actuator"]
    return Controller(vehicle, data.get("label", "loaded"), tuple(data["states"]), tuple(data["inputs"]), gain, X, road,
                      float(act["time_constant_s"]), float(act["force_limit_N"]), np.zeros((0, 0)), np.array([]),
                      data.get("output_weights", {}), data.get("input_weights", {}), info=data.get("info", {}))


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
    from fullcar.validation import check_matrix

    K = check_matrix("gain", gain, (len(vehicle.inputs), len(vehicle.states)))
    rm = road_model(vehicle.road_input_positions(), vehicle.road_inputs[: len(vehicle.road_inputs) // 2],
                    "independent", speed=1.0)
    return Controller(vehicle, label, tuple(vehicle.states), tuple(vehicle.inputs), K, static_road_response(vehicle),
                      rm, 0.0, 0.0, np.zeros((0, 0)), np.array([]), {}, {})
