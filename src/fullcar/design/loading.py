"""Reading controller files of every kind: the format version, the kind, and each kind's schema.

A controller file is JSON with ``"format"`` (:data:`~fullcar.design.controller.CONTROLLER_FORMAT`)
and ``"kind"``: ``"state-feedback"`` (:meth:`Controller.save`) or ``"output-feedback"``
(:meth:`~fullcar.design.estimation.OutputFeedback.save`). Each kind's reader checks the whole
document against its model (types, names and their order, shapes, ranges, closed-loop stability)
and reports every problem at once. The file names its model only by shipped name or spec ``.toml``:
data never runs code.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fullcar.errors import FullcarError, InputError, one_line
from fullcar.files import parse_json, read_text
from fullcar.models import resolve
from fullcar.road import VARIANTS
from fullcar.road.statespace import RoadModel
from fullcar.schema import key_problems, matrix, name_list
from fullcar.validation import names_problem, time_scales
from fullcar.vehicle import Vehicle

from .controller import ACTUATOR_KEYS, CONTROLLER_FORMAT, MAX_GAIN, Controller, actuator_problems, stable_poles
from .coordinates import static_road_response
from .estimation import output_feedback_from_dict

__all__ = ["load_controller"]

_PROBLEMS = "problem(s) in the controller"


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
def _state_feedback(data: dict, source: str) -> Controller:
    """Read a state-feedback controller file (format 1): its schema, then the loop's stability."""
    problems: list[str] = []
    usable = key_problems(data, _STATE_FEEDBACK_KEYS, "", problems)
    rm = data.get("road_model") if isinstance(data.get("road_model"), dict) else None
    offset = data.get("road_offset") if isinstance(data.get("road_offset"), dict) else None
    actuator = data.get("actuator") if isinstance(data.get("actuator"), dict) else None
    if rm is not None:
        usable &= key_problems(rm, _ROAD_MODEL_KEYS, "road_model.", problems, extra=True)
        if isinstance(rm.get("variant"), str) and rm["variant"] not in VARIANTS:
            problems.append(f"road_model.variant: must be one of {', '.join(VARIANTS)}, got {rm['variant']!r}")
    if offset is not None:
        usable &= key_problems(offset, _ROAD_OFFSET_KEYS, "road_offset.", problems)
    if actuator is not None:
        usable &= key_problems(actuator, ACTUATOR_KEYS, "actuator.", problems)
        if usable:
            problems += actuator_problems(actuator["time_constant_s"], actuator["force_limit_N"], "actuator.")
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
    inputs = name_list(data["inputs"], "inputs", problems)
    road_states = name_list(rm["states"], "road_model.states", problems)
    leaders = name_list(rm["leaders"], "road_model.leaders", problems)
    for where, value, expected in (("inputs", inputs, vehicle.inputs),
                                   ("road_offset.rows", name_list(offset["rows"], "road_offset.rows", problems),
                                    vehicle.states),
                                   ("road_offset.columns", name_list(offset["columns"], "road_offset.columns", problems),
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
    states = name_list(data["states"], "states", problems)
    if states is not None and road_states is not None:
        expected = list(vehicle.states) + ([f"{u}_actuator" for u in vehicle.inputs] if lag else []) + road_states
        if problem := names_problem("states", states, expected, vehicle.model):
            problems.append(problem)
    nx, m = len(vehicle.states), len(vehicle.inputs)
    nz = len(road_states) if road_states is not None else None
    gain = X = road = None
    if nz is not None:
        nw = len(leaders) if leaders is not None else None
        A = matrix(rm["A"], "road_model.A", (nz, nz), problems)
        C = matrix(rm["C"], "road_model.C", (nr, nz), problems)
        if nw is not None:
            B = matrix(rm["B"], "road_model.B", (nz, nw), problems)
            D = matrix(rm["D"], "road_model.D", (nr, nw), problems)
            if D is not None and np.linalg.cond(D[[displacement.index(n) for n in leaders]]) > 1e12:
                problems.append("road_model.D: its rows of the leading road inputs are singular, so the road "
                                "states cannot be rebuilt from the measured rates")
            elif not any(v is None for v in (A, B, C, D)):
                road = RoadModel(rm["variant"], A, B, C, D, tuple(displacement.index(n) for n in leaders),
                                 np.eye(nw), tuple(road_states), {}, {})
        gain = matrix(data["gain"], "gain", (m, nx + (m if lag else 0) + nz), problems)
        if gain is not None and np.abs(gain).max(initial=0.0) > MAX_GAIN:
            problems.append(f"gain: an entry of {np.abs(gain).max():.3g} is beyond {MAX_GAIN:g}, where the closed "
                            "loop's poles are out of double precision's reach")
    X = matrix(offset["X_r"], "road_offset.X_r", (nx, nr), problems)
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


#: Controller file kinds → their readers (the file's ``"kind"``; default ``"state-feedback"``).
_KINDS = {"state-feedback": _state_feedback, "output-feedback": output_feedback_from_dict}
