"""Sensor sets as data: which signals a car measures, with each sensor's noise and bandwidth.

A sensor-set file (shipped in ``fullcar/design/sensors/`` or the user's own)::

    [sensors]
    name = "production"
    description = "..."

    [[sensor]]
    kind = "acceleration"            # acceleration | travel | force | road_rate | state
    at = ["body.corner1", "body.corner2"]  # names or wildcard patterns, resolved on the model
    noise_psd = 1.0e-5               # one-sided PSD of the sensor noise, unit²/Hz (>= 0)
    bandwidth = 100.0                # Hz, <= 1e5: first-order low-pass of the sensor (inf: an ideal sensor)

What ``at`` names, per kind, read from the model's generated metadata:

* ``acceleration``: a named body point (``POINTS``, e.g. ``"body.corner1"``)
  or a body (``BODIES``, e.g. ``"wheel1"``: its heave coordinate), m/s²;
* ``travel``: a ``suspension`` element (``"suspension1"``), m;
* ``force``: an actuator (``"u1"``), N;
* ``road_rate``: a road input (``"y01"``) or ``"leading"`` (the design road
  model's leading contacts, what a preview sensor reads), m/s;
* ``state``: a state of the model (``"y5_dot"``, ``"*"`` for all), measured
  from its static configuration on the current road (e = x − X r), SI units.

Noise: white, of one-sided PSD S (unit²/Hz), i.e. intensity S/2 in the
Kalman filter's E[v(t) v(t')] = V δ(t − t'). The bandwidth is the corner of
a first-order low-pass on the sensor's signal, a state of the plant and of
the estimator's model; a sampled controller needs every bandwidth finite
(point-sampling a signal with white content has infinite variance).
"""

from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from fullcar.errors import InputError
from fullcar.files import read_toml

__all__ = ["Sensor", "SensorSet", "Measurements", "load_sensor_set", "parse_sensor_set", "sensor_set_names", "SENSOR_KINDS"]

#: Kinds of sensor and the unit of what each measures.
SENSOR_KINDS = {"acceleration": "m/s^2", "travel": "m", "force": "N", "road_rate": "m/s", "state": ""}
_PROBLEMS = "problem(s) in the sensor set"
#: The fastest finite sensor low-pass, Hz. A faster pole (beyond −6e5 rad/s) sits 1e6 times above the car's
#: slowest modes and the estimator's matrices lose to round-off what the sensor sees; give ``inf`` instead.
MAX_BANDWIDTH = 1e5


@dataclass(frozen=True)
class Sensor:
    """One kind of sensor at one or more places (see the module docstring).

    Parameters
    ----------
    kind : str
        One of :data:`SENSOR_KINDS`.
    at : tuple of str
        Names or wildcard patterns of where it measures.
    noise_psd : float
        One-sided PSD of its white noise, unit²/Hz, >= 0.
    bandwidth : float
        Corner of its first-order low-pass, Hz, at most :data:`MAX_BANDWIDTH` in a file (inf: ideal).

    Examples
    --------
    >>> from fullcar.design.sensors import Sensor
    >>> Sensor("travel", ("suspension*",), 1e-10, 100.0).kind
    'travel'
    """

    kind: str
    at: tuple
    noise_psd: float
    bandwidth: float


@dataclass(frozen=True)
class Measurements:
    """A sensor set resolved on one model: y = C x + D_u u + D_w w, w = [r, ṙ], one row per signal.

    Attributes
    ----------
    names : tuple of str
        ``"<kind>:<at>"`` per signal.
    units : tuple of str
        SI unit of each.
    C : ndarray, shape (ny, nx)
        Rows on the model's states.
    D_u : ndarray, shape (ny, m)
        Rows on the actuator forces, per N.
    D_w : ndarray, shape (ny, 2r)
        Rows on the road heights (m) and rates (m/s).
    noise_psd : ndarray
        One-sided noise PSD of each signal, unit²/Hz.
    bandwidth : ndarray
        Low-pass corner of each, Hz (inf: ideal).

    Examples
    --------
    >>> from fullcar.design.sensors import load_sensor_set
    >>> from fullcar.vehicle import Vehicle
    >>> measured = load_sensor_set("production").resolve(Vehicle("full7"))
    >>> measured.names[:4]
    ('acceleration:body.corner1', 'acceleration:body.corner2', 'acceleration:body.corner3', 'travel:suspension1')
    >>> measured.C.shape
    (11, 14)
    """

    names: tuple
    units: tuple
    C: np.ndarray
    D_u: np.ndarray
    D_w: np.ndarray
    noise_psd: np.ndarray
    bandwidth: np.ndarray


@dataclass(frozen=True)
class SensorSet:
    """A set of sensors (see the module docstring); made by :func:`load_sensor_set` or directly.

    Parameters
    ----------
    name : str
        Shown in labels (``"balanced / preview, LQG (production)"``).
    sensors : tuple of Sensor
        The sensors.
    description : str
        One line for listings.
    source : str
        Where it came from; not compared.

    Examples
    --------
    >>> from fullcar.design.sensors import Sensor, SensorSet
    >>> from fullcar.vehicle import Vehicle
    >>> travel = SensorSet("travel only", (Sensor("travel", ("suspension_travel",), 1e-10, 100.0),))
    >>> travel.resolve(Vehicle("quarter2")).names
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: travel only: 1 problem(s) in the sensor set:
      - [[sensor]] 1 (travel) at 'suspension_travel': matches no suspension element of quarter2 (suspension)
    >>> SensorSet("s", (Sensor("travel", ("suspension",), 1e-10, 100.0),)).resolve(Vehicle("quarter2")).names
    ('travel:suspension',)
    """

    name: str
    sensors: tuple
    description: str = ""
    source: str = field(default="", compare=False)

    def resolve(self, vehicle, leaders=()) -> Measurements:
        """The signals on ``vehicle``, each pattern resolved from its generated metadata.

        Parameters
        ----------
        vehicle : Vehicle
            The model (design model or plant).
        leaders : sequence of int
            Indices of the design road model's leading road inputs, for ``at = "leading"``.

        Returns
        -------
        Measurements
            One row per signal, in the order of the file.

        Raises
        ------
        InputError
            Every ``at`` that matches nothing of its kind on the model, every noise PSD or bandwidth out of
            range, collected.
        """
        nx, m, nw = len(vehicle.states), len(vehicle.inputs), len(vehicle.road_inputs)
        nr = nw // 2
        candidates = _candidates(vehicle, leaders)
        names, units, rows, psd, bandwidth, problems = [], [], [], [], [], []
        X = None
        for k, sensor in enumerate(self.sensors, 1):
            problems += _value_problems(k, sensor.noise_psd, sensor.bandwidth)  # a set built in code, not parsed
            known = candidates[sensor.kind]
            for pattern in sensor.at:
                if pattern == "leading" and sensor.kind == "road_rate":
                    matched = [vehicle.road_inputs[i] for i in leaders]
                else:
                    matched = [pattern] if pattern in known else fnmatch.filter(known, pattern)
                if not matched:
                    what = {"acceleration": "body point or body", "travel": "suspension element",
                            "force": "actuator", "road_rate": "road input", "state": "state"}[sensor.kind]
                    problems.append(f"[[sensor]] {k} ({sensor.kind}) at {pattern!r}: matches no {what} of "
                                    f"{vehicle.model} ({', '.join(known) or 'none'})")
                for place in matched:
                    C, D_u, D_w = np.zeros(nx), np.zeros(m), np.zeros(nw)
                    if sensor.kind == "state":
                        if X is None:
                            from .coordinates import static_road_response

                            X = static_road_response(vehicle)
                        i = vehicle.states.index(place)
                        C[i], D_w[:nr] = 1.0, -X[i]
                        unit = vehicle.unit(place)
                    elif sensor.kind == "road_rate":
                        D_w[nr + vehicle.road_inputs.index(place)] = 1.0
                        unit = "m/s"
                    else:
                        weights = _output_weights(vehicle, sensor.kind, place)
                        _, Cy, Du, Dw = vehicle.output_rows(list(weights))
                        c = np.array(list(weights.values()))
                        C, D_u, D_w = c @ Cy, c @ Du, c @ Dw
                        unit = SENSOR_KINDS[sensor.kind]
                    names.append(f"{sensor.kind}:{place}")
                    units.append(unit)
                    rows.append((C, D_u, D_w))
                    psd.append(sensor.noise_psd)
                    bandwidth.append(sensor.bandwidth)
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            problems.append(f"signal(s) measured twice: {', '.join(repeated)}")
        if problems:
            raise InputError.from_problems(self.source or self.name, problems, _PROBLEMS)
        return Measurements(tuple(names), tuple(units), np.array([r[0] for r in rows]).reshape(-1, nx),
                            np.array([r[1] for r in rows]).reshape(-1, m), np.array([r[2] for r in rows]).reshape(-1, nw),
                            np.array(psd, dtype=float), np.array(bandwidth, dtype=float))


def _value_problems(k: int, psd, band) -> list[str]:
    """What is wrong with sensor ``k``'s noise PSD and bandwidth (the sensor-set rules), as messages."""
    problems = []
    if isinstance(psd, bool) or not isinstance(psd, (int, float)) or not (0 <= psd < math.inf):
        problems.append(f"[[sensor]] {k} noise_psd = {psd!r}: must be a number >= 0 (one-sided PSD, unit^2/Hz)")
    if (isinstance(band, bool) or not isinstance(band, (int, float)) or not band > 0
            or MAX_BANDWIDTH < band < math.inf):
        problems.append(f"[[sensor]] {k} bandwidth = {band!r}: must be a number in (0, {MAX_BANDWIDTH:g}] Hz, or inf "
                        "for an ideal sensor")
    return problems


def _candidates(vehicle, leaders) -> dict[str, list[str]]:
    """Per kind, the names ``at`` may take on ``vehicle`` (from its generated metadata)."""
    module = vehicle.module
    bodies = getattr(module, "BODIES", {})
    nr = len(vehicle.road_inputs) // 2
    return {"acceleration": list(getattr(module, "POINTS", ())) + list(bodies),
            "travel": [e for e in module.ELEMENTS if module.ELEMENT_ROLES[e] == "suspension"],
            "force": list(vehicle.inputs),
            "road_rate": list(vehicle.road_inputs[:nr]),
            "state": list(vehicle.states)}


def _output_weights(vehicle, kind: str, place: str) -> dict[str, float]:
    """The generated outputs a signal is made of, with their coefficients."""
    module = vehicle.module
    if kind == "travel":
        return {f"{place}_travel": 1.0}
    if kind == "force":
        return {f"{place}_force": 1.0}
    bodies = module.BODIES
    if place in bodies:
        return {f"{bodies[place]['heave']}_ddot": 1.0}
    body = next(b for b, info in bodies.items() if place in info["points"])
    x, y, _ = module.point_positions(vehicle.params)[list(module.POINTS).index(place)]
    heave, roll, pitch = (bodies[body][k] for k in ("heave", "roll", "pitch"))
    roll_sign, pitch_sign = _rotation_signs(vehicle, body)
    weights = {f"{heave}_ddot": 1.0}
    if roll is not None and y != 0:
        weights[f"{roll}_ddot"] = roll_sign * float(y)
    if pitch is not None and x != 0:
        weights[f"{pitch}_ddot"] = pitch_sign * float(x)
    return weights


def _rotation_signs(vehicle, body: str) -> tuple[float, float]:
    """Signs s with which roll and pitch move a point (x, y) of ``body`` up: Δz = z + s_r y φ + s_p x θ.

    Read from the suspension elements between the body's corner points and
    their wheels: an element's extension is a·(z_point − z_wheel), so the
    point's coefficients are −W[e, body] / W[e, wheel].
    """
    module = vehicle.module
    W = module.element_kinematics(vehicle.params).W
    coords = list(module.COORDINATES)
    info = module.BODIES[body]
    positions = module.point_positions(vehicle.params)
    roll_sign = pitch_sign = 1.0
    for corner in getattr(module, "CORNERS", ()):
        if corner.get("body") != body or corner.get("point") is None:
            continue
        e = list(module.ELEMENTS).index(corner["suspension"])
        a = -W[e, coords.index(corner["wheel"])]
        x, y, _ = positions[list(module.POINTS).index(corner["point"])]
        if info["roll"] is not None and y != 0:
            roll_sign = float(np.sign(W[e, coords.index(info["roll"])] / a / y)) or 1.0
        if info["pitch"] is not None and x != 0:
            pitch_sign = float(np.sign(W[e, coords.index(info["pitch"])] / a / x)) or 1.0
    return roll_sign, pitch_sign


def sensor_set_names() -> list[str]:
    """Names of the shipped sensor sets.

    Returns
    -------
    list of str
        Sorted names, each accepted by :func:`load_sensor_set`.

    Examples
    --------
    >>> from fullcar.design.sensors import sensor_set_names
    >>> sensor_set_names()
    ['full-state', 'production', 'production+preview']
    """
    folder = resources.files("fullcar.design") / "sensors"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_sensor_set(sensors: str | Path) -> SensorSet:
    """A shipped sensor set by name or a sensor-set file by path; every problem reported at once.

    Parameters
    ----------
    sensors : str or Path
        A name from :func:`sensor_set_names` or the path of a ``.toml`` file
        (format in the module docstring).

    Returns
    -------
    SensorSet
        The set; its signals are resolved on a model by :meth:`SensorSet.resolve`.

    Raises
    ------
    InputError
        An unknown shipped name, or a file that breaks the format (an unknown
        kind, a negative noise PSD, a bandwidth that is not positive, ...);
        ``.problems`` lists every one.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.design.sensors import load_sensor_set
    >>> production = load_sensor_set("production")
    >>> [(s.kind, len(s.at)) for s in production.sensors]
    [('acceleration', 3), ('travel', 1), ('acceleration', 1)]
    >>> _ = Path("bad-sensors.toml").write_text(
    ...     '[sensors]\\nname = "bad"\\n[[sensor]]\\nkind = "gyro"\\nat = "body"\\nnoise_psd = -1.0\\nbandwidth = 0\\n')
    >>> from fullcar.errors import InputError
    >>> try:
    ...     load_sensor_set("bad-sensors.toml")
    ... except InputError as error:
    ...     print(*error.problems, sep="\\n")
    [[sensor]] 1 kind = 'gyro': must be one of acceleration, travel, force, road_rate, state
    [[sensor]] 1 noise_psd = -1.0: must be a number >= 0 (one-sided PSD, unit^2/Hz)
    [[sensor]] 1 bandwidth = 0: must be a number in (0, 100000] Hz, or inf for an ideal sensor
    """
    if isinstance(sensors, str) and not sensors.endswith(".toml"):
        if sensors not in sensor_set_names():
            raise InputError(f"sensors: must be a shipped sensor set ({', '.join(sensor_set_names())}) or a .toml "
                             f"file, got {sensors!r}")
        source = f"sensor set {sensors}"
        text = (resources.files("fullcar.design") / "sensors" / f"{sensors}.toml").read_text(encoding="utf-8")
        data = read_toml(source, _PROBLEMS, text=text)
    else:
        source = str(sensors)
        data = read_toml(sensors, _PROBLEMS)
    return parse_sensor_set(data, source)


def parse_sensor_set(data: dict, source: str) -> SensorSet:
    """A sensor set from its parsed document (the ``.toml`` format of :func:`load_sensor_set`), every problem at once.

    Controller files store their sensor set in the same shape, so one rule set
    checks both.

    Parameters
    ----------
    data : dict
        ``{"sensors": {"name", "description"}, "sensor": [{"kind", "at", "noise_psd", "bandwidth"}, ...]}``;
        ``bandwidth`` in Hz (``inf``: ideal), ``noise_psd`` one-sided, unit²/Hz.
    source : str
        Named in the error (the file).

    Returns
    -------
    SensorSet

    Raises
    ------
    InputError
        ``.problems`` lists every rule the document breaks.

    Examples
    --------
    >>> from fullcar.design.sensors import parse_sensor_set
    >>> data = {"sensors": {"name": "travel only"},
    ...         "sensor": [{"kind": "travel", "at": "suspension*", "noise_psd": 1e-10, "bandwidth": 100.0}]}
    >>> parse_sensor_set(data, "memory").sensors[0].bandwidth
    100.0
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: a sensor set must be a table with [sensors] and [[sensor]], got "
                         f"{type(data).__name__}")
    problems: list[str] = []
    for key in data:
        if key not in ("sensors", "sensor"):
            problems.append(f"[{key}]: unknown table (allowed: sensors, sensor)")
    head = data.get("sensors", {})
    if not isinstance(head, dict) or not isinstance(head.get("name"), str) or not head.get("name"):
        problems.append("[sensors] name: required, a non-empty string")
        head = head if isinstance(head, dict) else {}
    for key in head:
        if key not in ("name", "description"):
            problems.append(f"[sensors] {key}: unknown key (allowed: name, description)")
    entries = data.get("sensor", [])
    if not isinstance(entries, list) or not entries:
        problems.append("[[sensor]]: give at least one sensor")
        entries = []
    parsed = []
    for k, entry in enumerate(entries, 1):
        if not isinstance(entry, dict):
            problems.append(f"[[sensor]] {k}: must be a table")
            continue
        for key in entry:
            if key not in ("kind", "at", "noise_psd", "bandwidth"):
                problems.append(f"[[sensor]] {k} {key}: unknown key (allowed: kind, at, noise_psd, bandwidth)")
        kind = entry.get("kind")
        if kind not in SENSOR_KINDS:
            problems.append(f"[[sensor]] {k} kind = {kind!r}: must be one of {', '.join(SENSOR_KINDS)}")
        at = entry.get("at")
        at = [at] if isinstance(at, str) else at
        if not isinstance(at, list) or not at or not all(isinstance(a, str) and a for a in at):
            problems.append(f"[[sensor]] {k} at = {entry.get('at')!r}: must be a name or a list of names")
            at = []
        psd, band = entry.get("noise_psd"), entry.get("bandwidth")
        problems += _value_problems(k, psd, band)
        if not problems:
            parsed.append(Sensor(kind, tuple(at), float(psd), float(band)))
    if problems:
        raise InputError.from_problems(source, problems, _PROBLEMS)
    return SensorSet(head["name"], tuple(parsed), str(head.get("description", "")), source)
