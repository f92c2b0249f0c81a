"""Where the linear car stops: bump and rebound stops, tyre lift-off, damper curves and actuator limits, per corner.

A corner is one entry of the generated model's ``CORNERS`` metadata (its
road input, wheel, tyre and suspension elements and actuator), so a user's
model gets its limits the way it gets every other structural fact. Limits
are data: the ``[limits]`` table of a parameter-set TOML file (the default
car's in ``data/passenger_car.toml``), or of a file of its own::

    [limits]
    description = "..."

    [limits.front]                 # corners whose road contact is at x >= 0
    bump_clearance = 0.08          # m, compression from the static ride height to the bump stop
    rebound_clearance = 0.10       # m, extension from the static ride height to the rebound stop
    bump_stop = [[0.0, 0.0], [0.01, 1500.0], [0.02, 6000.0]]    # (penetration m, force N), convex
    rebound_stop = [[0.0, 0.0], [0.005, 2500.0], [0.01, 10000.0]]
    tyre_lift_off = true           # the tyre only pushes
    damper = [[-1.0, -455.0], [-0.3, -210.0], [0.0, 0.0], [0.3, 390.0], [1.0, 845.0]]  # (m/s, N)
    damping_range = [300.0, 4000.0]    # N s/m, a semi-active damper's minimum and maximum
    actuator_force_limit = 3000.0  # N
    actuator_rate_limit = 30000.0  # N/s
    actuator_bandwidth = 16.0      # Hz

    [limits.rear]                  # x < 0; keys left out take the front's values
    ...

    [limits.corners.suspension3]   # one corner, by its suspension element's name (metadata)
    bump_clearance = 0.09

Conventions (SI units). Travel Δ is the suspension element's extension from
the static ride height (the linear model's ``<suspension>_travel``); the bump
stop pushes the ends apart with F(−b − Δ) once Δ < −b, the rebound stop
pulls them together with F(Δ − r) once Δ > r, both curves piecewise linear
through (0, 0) and extended beyond their last point with their last slope.
The damper curve is the force resisting extension, F(v) with v = Δ̇ (m/s),
piecewise linear through (0, 0), asymmetric in general, extended with its end
slopes; ``damper`` left out means the model's own linear damping. Every
value in the default car's table is an engineering estimate ("assumed"):
``docs/limits.md`` states each and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from importlib import resources

import numpy as np

from fullcar.errors import InputError
from fullcar.files import read_toml

__all__ = ["CornerLimits", "Limits", "STANDARD_GRAVITY", "default_limits", "load_limits", "limits_from_table",
           "no_limits", "static_element_forces", "corner_sides"]

STANDARD_GRAVITY = 9.80665  # m/s²
_PROBLEMS = "problem(s) in the limits"
_KEYS = ("bump_clearance", "rebound_clearance", "bump_stop", "rebound_stop", "tyre_lift_off", "damper",
         "damping_range", "actuator_force_limit", "actuator_rate_limit", "actuator_bandwidth")


@dataclass(frozen=True)
class CornerLimits:
    """The limits of one corner (see the module docstring for conventions); ``inf`` means none.

    Attributes
    ----------
    bump_clearance : float
        m from the static ride height to the bump stop's first contact.
    rebound_clearance : float
        m from the static ride height to the rebound stop's first contact.
    bump_stop : tuple of (float, float)
        (penetration m, force N) points of the bump stop's curve, from (0, 0).
    rebound_stop : tuple of (float, float)
        The same for the rebound stop.
    tyre_lift_off : bool
        True: the tyre only pushes (its load never falls below 0 N).
    damper : tuple of (float, float) or None
        (extension rate m/s, force N resisting it) points; None: the model's linear damping.
    damping_range : tuple of (float, float) or None
        A semi-active damper's (minimum, maximum) damping, N·s/m.
    force_limit : float
        Actuator force limit, N.
    rate_limit : float
        Actuator force rate limit, N/s.
    bandwidth : float
        Actuator bandwidth, Hz (a controller that assumes a faster actuator is flagged).

    Examples
    --------
    >>> from fullcar.limits import CornerLimits
    >>> corner = CornerLimits(bump_clearance=0.08, bump_stop=((0.0, 0.0), (0.01, 1500.0)))
    >>> round(corner.stop_force(-0.085), 6), corner.stop_force(0.0), corner.damper_force(0.2, linear=1000.0)
    (750.0, 0.0, 200.0)
    """

    bump_clearance: float = math.inf
    rebound_clearance: float = math.inf
    bump_stop: tuple = ((0.0, 0.0), (0.01, 1e5))
    rebound_stop: tuple = ((0.0, 0.0), (0.01, 1e5))
    tyre_lift_off: bool = False
    damper: tuple | None = None
    damping_range: tuple | None = None
    force_limit: float = math.inf
    rate_limit: float = math.inf
    bandwidth: float = math.inf

    def stop_force(self, travel: float) -> float:
        """Force of the stops pushing the ends apart at ``travel`` (m), N (negative: the rebound stop pulls)."""
        if travel < -self.bump_clearance:
            return float(_curve(self.bump_stop, -self.bump_clearance - travel))
        if travel > self.rebound_clearance:
            return -float(_curve(self.rebound_stop, travel - self.rebound_clearance))
        return 0.0

    def damper_force(self, rate: float, linear: float) -> float:
        """Damper force resisting extension at extension rate ``rate`` (m/s), N; ``linear`` (N·s/m) without a curve."""
        return float(linear * rate) if self.damper is None else float(_curve(self.damper, rate))


def _curve(points, x):
    """Piecewise-linear interpolation, continued beyond the ends with the end slopes."""
    p = np.asarray(points, dtype=float)
    x = np.asarray(x, dtype=float)
    inside = np.interp(x, p[:, 0], p[:, 1])
    low = p[0, 1] + (x - p[0, 0]) * (p[1, 1] - p[0, 1]) / (p[1, 0] - p[0, 0])
    high = p[-1, 1] + (x - p[-1, 0]) * (p[-1, 1] - p[-2, 1]) / (p[-1, 0] - p[-2, 0])
    return np.where(x < p[0, 0], low, np.where(x > p[-1, 0], high, inside))


@dataclass(frozen=True)
class Limits:
    """The limits of every corner of a model, in the order of its ``CORNERS`` metadata.

    Attributes
    ----------
    corners : tuple of CornerLimits
        One per corner.
    source : str
        Where they were read from.

    Examples
    --------
    >>> from fullcar.limits import default_limits
    >>> from fullcar.vehicle import Vehicle
    >>> limits = default_limits(Vehicle("full8"))
    >>> len(limits.corners), limits.corners[0].bump_clearance, limits.corners[0].tyre_lift_off
    (4, 0.08, True)
    """

    corners: tuple
    source: str = field(default="", compare=False)

    def replace_all(self, **changes) -> "Limits":
        """The same limits with ``changes`` (CornerLimits fields) at every corner.

        Examples
        --------
        >>> from fullcar.limits import default_limits
        >>> from fullcar.vehicle import Vehicle
        >>> default_limits(Vehicle("quarter2")).replace_all(damper=None).corners[0].damper is None
        True
        """
        return Limits(tuple(replace(c, **changes) for c in self.corners), self.source)


def no_limits(vehicle) -> Limits:
    """Limits that never act: the linear model (no stops, a tyre that also pulls, linear dampers, ideal actuators).

    Parameters
    ----------
    vehicle : Vehicle
        The model (its number of corners).

    Returns
    -------
    Limits
        One CornerLimits() per corner.

    Examples
    --------
    >>> from fullcar.limits import no_limits
    >>> from fullcar.vehicle import Vehicle
    >>> no_limits(Vehicle("full8")).corners[0].bump_clearance
    inf
    """
    return Limits(tuple(CornerLimits() for _ in vehicle.module.CORNERS), "no limits")


def corner_sides(vehicle) -> list[str]:
    """"front" or "rear" for each corner: its road contact's x ≥ 0 or < 0 (metadata and parameters).

    Parameters
    ----------
    vehicle : Vehicle
        The model.

    Returns
    -------
    list of str
        One per corner, in the order of ``CORNERS``.

    Examples
    --------
    >>> from fullcar.limits import corner_sides
    >>> from fullcar.vehicle import Vehicle
    >>> corner_sides(Vehicle("full8"))
    ['front', 'front', 'rear', 'rear']
    """
    module = vehicle.module
    roads = list(module.ROAD_INPUTS[: len(module.ROAD_INPUTS) // 2])
    x = vehicle.road_input_positions()[:, 0]
    return ["front" if x[roads.index(c["road"])] >= 0 else "rear" for c in module.CORNERS]


def static_element_forces(vehicle, gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """Static compression force (N, positive pushing the ends apart) of every element under gravity.

    Gravity acts on every translation coordinate's mass (the generalised
    mass matrix's diagonal), the car stands on a level road, and the
    elements are linear: q = K⁻¹ f_g, force −k W q.

    Parameters
    ----------
    vehicle : Vehicle
        The model.
    gravity : float, optional
        m/s².

    Returns
    -------
    ndarray, shape (elements,)
        In the order of the model's ``ELEMENTS``.

    Examples
    --------
    A quarter car's tyre carries its whole mass, its suspension the body:

    >>> from fullcar.limits import STANDARD_GRAVITY, static_element_forces
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> suspension, tyre = static_element_forces(car)
    >>> round(float(tyre / ((car.params["m_s"] + car.params["m_u"]) * STANDARD_GRAVITY)), 9)
    1.0
    >>> round(float(suspension / (car.params["m_s"] * STANDARD_GRAVITY)), 9)
    1.0
    """
    M, _, K, _, _, _ = vehicle.second_order()
    module = vehicle.module
    translation = np.array([module.UNITS[c] == "m" for c in module.COORDINATES], dtype=float)
    q = np.linalg.solve(K, -gravity * np.diag(M) * translation)
    W, _, k, _ = module.element_kinematics(vehicle.params)
    return -k * (W @ q)


def _pairs(value, name: str, where: str, problems: list[str]) -> tuple | None:
    if (not isinstance(value, list) or len(value) < 2
            or not all(isinstance(p, list) and len(p) == 2 for p in value)
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for p in value for v in p)):
        problems.append(f"{where} {name} = {value!r}: must be a list of at least two [x, y] pairs of finite numbers")
        return None
    return tuple((float(a), float(b)) for a, b in value)


def _corner(table: dict, base: CornerLimits, where: str, problems: list[str]) -> CornerLimits:
    """A corner from a TOML table over ``base``; every problem appended."""
    values = {}
    for key, value in table.items():
        if key not in _KEYS:
            problems.append(f"{where} {key}: unknown key (allowed: {', '.join(_KEYS)})")
            continue
        if key in ("bump_stop", "rebound_stop", "damper"):
            values[key] = _pairs(value, key, where, problems)
        elif key == "damping_range":
            ok = (isinstance(value, list) and len(value) == 2
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value))
            if not ok:
                problems.append(f"{where} damping_range = {value!r}: must be [minimum, maximum] in N s/m")
            values[key] = tuple(float(v) for v in value) if ok else None
        elif key == "tyre_lift_off":
            if not isinstance(value, bool):
                problems.append(f"{where} tyre_lift_off = {value!r}: must be true or false")
            values[key] = bool(value)
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
                problems.append(f"{where} {key} = {value!r}: must be a number (SI units)")
                continue
            values[{"actuator_force_limit": "force_limit", "actuator_rate_limit": "rate_limit",
                    "actuator_bandwidth": "bandwidth"}.get(key, key)] = float(value)
    return replace(base, **{k: v for k, v in values.items() if v is not None})


def limits_from_table(table: dict, vehicle, source: str = "limits") -> Limits:
    """Limits for ``vehicle``'s corners from a ``[limits]`` table (format in the module docstring), checked.

    Parameters
    ----------
    table : dict
        The parsed ``[limits]`` table.
    vehicle : Vehicle
        The model whose ``CORNERS`` they are for.
    source : str, optional
        Named in errors.

    Returns
    -------
    Limits
        One CornerLimits per corner.

    Raises
    ------
    InputError
        Every problem at once (``.problems``): unknown keys, a clearance below 0 m (negative clearance)
        or at 0 m (a stop inside the static deflection: engaged at rest), stop or damper curves that are
        not monotonic or miss (0, 0), non-positive actuator limits, a damping range outside
        0 <= minimum <= maximum.

    Examples
    --------
    >>> from fullcar.errors import InputError
    >>> from fullcar.limits import limits_from_table
    >>> from fullcar.vehicle import Vehicle
    >>> bad = {"front": {"bump_clearance": -0.01, "rebound_clearance": 0.0,
    ...                  "damper": [[-1.0, -300.0], [0.0, 0.0], [0.5, 400.0], [1.0, 350.0]]}}
    >>> try:
    ...     limits_from_table(bad, Vehicle("quarter2"))
    ... except InputError as error:
    ...     print(*error.problems, sep="\\n")
    [limits.front] bump_clearance = -0.01 m: negative clearance; must be > 0 m, measured from the static ride height
    [limits.front] rebound_clearance = 0 m: the stop is inside the static deflection (engaged at rest); must be > 0 m
    [limits.front] damper: the force must not fall as the rate rises (monotonic); it does between 0.5 and 1 m/s
    """
    problems: list[str] = []
    if not isinstance(table, dict):
        raise InputError.from_problems(source, ["[limits]: must be a table"], _PROBLEMS)
    for key in table:
        if key not in ("description", "source", "front", "rear", "corners"):
            problems.append(f"[limits] {key}: unknown key (allowed: description, source, front, rear, corners)")
    front = _corner(table.get("front", {}), CornerLimits(), "[limits.front]", problems)
    rear = _corner(table.get("rear", {}), front, "[limits.rear]", problems)
    module = vehicle.module
    named = table.get("corners", {})
    suspensions = [c["suspension"] for c in module.CORNERS]
    for name in named:
        if name not in suspensions:
            problems.append(f"[limits.corners] {name}: not a corner's suspension element of {module.MODEL} "
                            f"({', '.join(suspensions)})")
    corners = []
    for corner, side in zip(module.CORNERS, corner_sides(vehicle)):
        base = front if side == "front" else rear
        extra = named.get(corner["suspension"])
        corners.append(base if extra is None else
                       _corner(extra, base, f"[limits.corners.{corner['suspension']}]", problems))
    limits = Limits(tuple(corners), source)
    # Each table is checked for the keys it states (the front for all): an inherited problem is reported once.
    problems += _check_corner(front, "[limits.front]")
    if isinstance(table.get("rear"), dict):
        problems += _check_corner(rear, "[limits.rear]", set(table["rear"]))
    for corner, name in zip(limits.corners, suspensions):
        if isinstance(named.get(name), dict):
            problems += _check_corner(corner, f"[limits.corners.{name}]", set(named[name]))
    if problems:
        raise InputError.from_problems(source, problems, _PROBLEMS)
    return limits


_FIELD = {"actuator_force_limit": "force_limit", "actuator_rate_limit": "rate_limit",
          "actuator_bandwidth": "bandwidth"}


def _check_corner(c: CornerLimits, where: str, keys=None) -> list[str]:
    """Every problem of one corner's limits (of the TOML ``keys`` only, when given)."""
    out = [] if keys is None else _check_corner(c, where)
    if keys is not None:
        stated = {_FIELD.get(k, k) for k in keys}
        return [p for p in out if p.split(" ", 2)[1].split("=")[0].strip(":") in stated | set(keys)]
    for key in ("bump_clearance", "rebound_clearance"):
        value = getattr(c, key)
        if value < 0:
            out.append(f"{where} {key} = {value:g} m: negative clearance; must be > 0 m, measured from the "
                       "static ride height")
        elif value == 0:
            out.append(f"{where} {key} = 0 m: the stop is inside the static deflection (engaged at rest); "
                       "must be > 0 m")
    for key in ("bump_stop", "rebound_stop"):
        p = np.asarray(getattr(c, key), dtype=float)
        if p[0, 0] != 0 or p[0, 1] != 0:
            out.append(f"{where} {key}: must start at [0, 0] (no force at first contact), got {p[0].tolist()}")
        out += _monotonic(p, f"{where} {key}", "penetration", "m")
    if c.damper is not None:
        p = np.asarray(c.damper, dtype=float)
        out += _monotonic(p, f"{where} damper", "rate", "m/s")
        zero = np.flatnonzero(p[:, 0] == 0)
        if zero.size != 1 or p[zero[0], 1] != 0:
            out.append(f"{where} damper: must pass through [0, 0] (a passive damper gives no force at rest)")
    if c.damping_range is not None:
        low, high = c.damping_range
        if not (0 <= low <= high) or not math.isfinite(high):
            out.append(f"{where} damping_range = [{low:g}, {high:g}]: must be 0 <= minimum <= maximum < inf N s/m")
    for key, unit in (("force_limit", "N"), ("rate_limit", "N/s"), ("bandwidth", "Hz")):
        if not getattr(c, key) > 0:
            name = {"force_limit": "actuator_force_limit", "rate_limit": "actuator_rate_limit",
                    "bandwidth": "actuator_bandwidth"}[key]
            out.append(f"{where} {name} = {getattr(c, key):g} {unit}: must be > 0")
    return out


def _monotonic(p: np.ndarray, where: str, what: str, unit: str) -> list[str]:
    if np.any(np.diff(p[:, 0]) <= 0):
        return [f"{where}: the {what}s must increase strictly, got {p[:, 0].tolist()} {unit}"]
    falls = np.flatnonzero(np.diff(p[:, 1]) < 0)
    if falls.size:
        k = falls[0]
        return [f"{where}: the force must not fall as the {what} rises (monotonic); it does between "
                f"{p[k, 0]:g} and {p[k + 1, 0]:g} {unit}"]
    return []


def load_limits(path, vehicle) -> Limits:
    """The ``[limits]`` table of a TOML file (a parameter set or a limits file) for ``vehicle``.

    Parameters
    ----------
    path : str or Path
        The file.
    vehicle : Vehicle
        The model.

    Returns
    -------
    Limits
        Checked (see :func:`limits_from_table`).

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.limits import load_limits
    >>> from fullcar.vehicle import Vehicle
    >>> _ = Path("stops.toml").write_text("[limits.front]\\nbump_clearance = 0.05\\n")
    >>> load_limits("stops.toml", Vehicle("full8")).corners[3].bump_clearance  # the rear takes the front's
    0.05
    """
    data = read_toml(path, _PROBLEMS)
    if "limits" not in data:
        raise InputError.from_problems(str(path), ["no [limits] table"], _PROBLEMS)
    return limits_from_table(data["limits"], vehicle, str(path))


def default_limits(vehicle) -> Limits:
    """The default car's limits (``[limits]`` of ``data/passenger_car.toml``) for ``vehicle``'s corners.

    Parameters
    ----------
    vehicle : Vehicle
        Any model with corners; each takes the front or rear values by its road contact's x.

    Returns
    -------
    Limits
        The documented, assumed defaults (``docs/limits.md``).

    Examples
    --------
    >>> from fullcar.limits import default_limits
    >>> from fullcar.vehicle import Vehicle
    >>> limits = default_limits(Vehicle("full8"))
    >>> [c.bump_clearance for c in limits.corners], limits.corners[0].force_limit
    ([0.08, 0.08, 0.08, 0.08], 3000.0)
    """
    from fullcar.files import parse_toml

    text = resources.files("fullcar").joinpath("data/passenger_car.toml").read_text(encoding="utf-8")
    data = parse_toml(text, "default car", _PROBLEMS)
    return limits_from_table(data["limits"], vehicle, "default car [limits]")
