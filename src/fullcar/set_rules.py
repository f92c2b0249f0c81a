"""Carry a full car's parameter set onto another model, by the models' structure.

The rules read only the generated metadata (``BODIES``, ``CORNERS``,
``SEATS``, ``ELEMENT_PARAMETERS``, ``LENGTHS``) of the two models, never their
names, so they serve a user's model as they serve the shipped ones:

* the source is a full car: one body with roll and pitch carrying every
  corner, each corner a wheel on a tyre under a suspension, and at most one
  seat on the body;
* a target without a seat gets the source body without its seat
  (``seat="drop"``) or with the seat fixed to it (``"lump"``: masses added,
  centre of mass moved, inertias by the parallel-axis theorem; the lateral
  shift and the product of inertia are left out);
* a target body with roll and pitch takes each corner from the source corner
  on the same side and axle; with pitch only (a half car) it takes the
  driver's side (the seat's side, left without a seat) and half the body's
  mass and pitch inertia, or, for a corner without a wheel, the whole axle's
  springs in series with their tyres (damping scaled by (k_t/(k_t + k_s))²)
  and the whole body; with neither (a quarter car) the driver's front corner
  and that corner's static share of the body mass;
* a seat, its cushion and mount come from the source's seat;
* every length comes from the point offset it sets.

Where no rule applies, :class:`~fullcar.errors.InputError` names what is
missing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from fullcar.errors import InputError

__all__ = ["carry_values"]


@dataclass
class _Corner:
    x: float
    y: float
    wheel_mass: tuple[float, str]
    tyre: tuple[tuple[float, str], tuple[float, str]]  # (stiffness, source), (damping, source)
    suspension: tuple[tuple[float, str], tuple[float, str]]


@dataclass
class _Car:
    """The source car in numbers: body, corners and seat, offsets from the body's centre of mass (m)."""

    mass: tuple[float, str]
    roll_inertia: tuple[float, str]
    pitch_inertia: tuple[float, str]
    corners: list[_Corner]
    seat: dict | None  # mass, stiffness, damping: (value, source); mount: (x, y, z)


def _param(module: ModuleType, name: str | None, what: str, values) -> tuple[float, str]:
    if name is None:
        raise InputError(f"car: {module.MODEL}'s {what} is not a single parameter; no rule can carry it")
    return float(values[name]), name


def _source_car(module: ModuleType, values) -> _Car:
    carriers = {c["body"] for c in module.CORNERS}
    body = module.BODIES[next(iter(carriers))] if len(carriers) == 1 else None
    if body is None or body["roll"] is None or body["pitch"] is None:
        raise InputError(f"car: the rules carry a full car's set (one body with roll and pitch on every corner); "
                         f"{module.MODEL} is not one")
    positions = module.road_input_positions(values)
    corners = []
    for corner, (x, y) in zip(module.CORNERS, positions):
        if corner["wheel_body"] is None or corner["tyre"] is None:
            raise InputError(f"car: corner {corner['road']} of {module.MODEL} has no wheel and tyre; "
                             "the rules need a full car with wheels")
        tyre, susp = module.ELEMENT_PARAMETERS[corner["tyre"]], module.ELEMENT_PARAMETERS[corner["suspension"]]
        corners.append(_Corner(
            float(x), float(y),
            _param(module, module.BODIES[corner["wheel_body"]]["mass"], f"mass of {corner['wheel_body']}", values),
            (_param(module, tyre["stiffness"], f"{corner['tyre']} stiffness", values),
             _param(module, tyre["damping"], f"{corner['tyre']} damping", values)),
            (_param(module, susp["stiffness"], f"{corner['suspension']} stiffness", values),
             _param(module, susp["damping"], f"{corner['suspension']} damping", values)),
        ))
    seat = None
    if len(module.SEATS) > 1:
        raise InputError(f"car: {module.MODEL} has {len(module.SEATS)} seats; the rules carry at most one")
    if module.SEATS:
        s = module.SEATS[0]
        cushion = module.ELEMENT_PARAMETERS[s["element"]]
        mount = dict(zip(module.POINTS, module.point_positions(values)))[s["mount"]] if s["mount"] else (0, 0, 0)
        seat = {"mass": _param(module, module.BODIES[s["body"]]["mass"], f"mass of {s['body']}", values),
                "stiffness": _param(module, cushion["stiffness"], f"{s['element']} stiffness", values),
                "damping": _param(module, cushion["damping"], f"{s['element']} damping", values),
                "mount": tuple(float(v) for v in mount)}
    return _Car(_param(module, body["mass"], "body mass", values),
                _param(module, body["roll_inertia"], "roll inertia", values),
                _param(module, body["pitch_inertia"], "pitch inertia", values), corners, seat)


def _lump(car: _Car) -> _Car:
    """The seat fixed to the body: one rigid body about the combined centre of mass."""
    (m, m_src), (ms, ms_src) = car.mass, car.seat["mass"]
    xs, ys, _ = car.seat["mount"]
    total = m + ms
    mu = m * ms / total
    x_c = ms * xs / total  # the centre of mass moves this far forward (xs < 0: rearward)
    corners = [_Corner(c.x - x_c, c.y, c.wheel_mass, c.tyre, c.suspension) for c in car.corners]
    return _Car(
        (total, f"{m_src} + {ms_src}: seat and driver fixed to the body"),
        (car.roll_inertia[0] + mu * ys**2, f"{car.roll_inertia[1]} + μ·(seat y)², μ = {m_src}·{ms_src}/({m_src} + {ms_src})"),
        (car.pitch_inertia[0] + mu * xs**2, f"{car.pitch_inertia[1]} + μ·(seat x)², μ = {m_src}·{ms_src}/({m_src} + {ms_src})"),
        corners, None)


class _Assignment:
    """Target values, each set once (or again to the same value), with its source."""

    def __init__(self, target: ModuleType):
        self.target = target
        self.values: dict[str, tuple[float, str]] = {}
        self.problems: list[str] = []

    def set(self, name: str | None, value: float, source: str, what: str) -> None:
        if name is None:
            self.problems.append(f"{what} is not a single parameter of {self.target.MODEL}")
            return
        old = self.values.get(name)
        if old is not None and not math.isclose(old[0], value, rel_tol=1e-12, abs_tol=1e-15):
            self.problems.append(f"{name} would be both {old[0]:g} ({old[1]}) and {value:g} ({source})")
            return
        self.values[name] = (float(value), source)


def _sample_positions(target: ModuleType) -> np.ndarray:
    """Where the target's contacts are at the all-ones sample: their sides and axles (signs) only."""
    return target.road_input_positions(dict.fromkeys(target.PARAMETERS, 1.0))


def _series(tyre: tuple[float, str], spring: tuple[float, str]) -> tuple[float, float]:
    kt, ks = tyre[0], spring[0]
    return kt * ks / (kt + ks), (kt / (kt + ks)) ** 2


def carry_values(source: ModuleType, values, target: ModuleType, seat: str) -> tuple[dict[str, tuple[float, str]], bool]:
    """Values (name → (value, source text)) of ``target``'s parameters from a full car's ``values``.

    Returns the values and whether the target keeps the source's axles (so
    that a wheelbase check still applies).

    Parameters
    ----------
    source : module
        The full car's generated module (one body with roll and pitch).
    values : mapping of str to float
        ``source``'s parameter values, SI units.
    target : module
        The generated module of the model to carry the values to.
    seat : {"drop", "lump"}
        For a seatless target: leave the source's seat out or fix it to the body.

    Returns
    -------
    values : dict of str to (float, str)
        Every parameter of ``target``: its value (SI) and the rule or source
        parameter it comes from.
    keeps_axles : bool
        True when the target has the source's axle distances (a body with pitch).

    Raises
    ------
    InputError
        When no rule gives some value, naming the values it cannot derive.

    Examples
    --------
    A half car takes the driver's side of the full car, with half its body mass:

    >>> from fullcar.generated import full8, half4
    >>> from fullcar.parameters import default_car
    >>> from fullcar.set_rules import carry_values
    >>> values, keeps_axles = carry_values(full8, default_car(), half4, "drop")
    >>> mass = [name for name in values if values[name][1] == "half of m5"]
    >>> print(mass, values[mass[0]][0], keeps_axles)
    ['m_b'] 820.0 True
    """
    car = _source_car(source, values)
    if not target.SEATS and car.seat is not None:
        car = _lump(car) if seat == "lump" else _Car(car.mass, car.roll_inertia, car.pitch_inertia, car.corners, None)
    if len(target.SEATS) > (1 if car.seat else 0):
        raise InputError(f"model: {target.MODEL} has {len(target.SEATS)} seat(s), {source.MODEL}'s set "
                         f"{'one' if car.seat else 'none'}; no rule derives the missing seat's values")
    carriers = {c["body"] for c in target.CORNERS}
    if len(carriers) != 1:
        raise InputError(f"model: {target.MODEL}'s corners hang from {len(carriers)} bodies; the rules need one body")
    body_name = carriers.pop()
    body = target.BODIES[body_name]
    out = _Assignment(target)
    side = 1.0 if car.seat is None or car.seat["mount"][1] >= 0 else -1.0  # the driver's side
    sample = _sample_positions(target)
    mount_of: dict[str, tuple[float, float, float]] = {}
    share = 1.0
    for corner, (sx, sy) in zip(target.CORNERS, sample):
        if body["roll"] is not None:
            matches = [c for c in car.corners if np.sign(c.x) == np.sign(sx) and np.sign(c.y) == np.sign(sy)]
        elif body["pitch"] is not None:
            matches = [c for c in car.corners if np.sign(c.x) == np.sign(sx)]
        else:
            matches = [c for c in car.corners if c.x == max(k.x for k in car.corners)]
        if not matches:
            raise InputError(f"model: no corner of {source.MODEL} lies where {target.MODEL}'s corner "
                             f"{corner['road']} does")
        tyre = target.ELEMENT_PARAMETERS.get(corner["tyre"]) if corner["tyre"] else None
        susp = target.ELEMENT_PARAMETERS[corner["suspension"]]
        if corner["wheel"] is not None and body["roll"] is None:
            matches = [c for c in matches if np.sign(c.y) == side] or matches
            share = 0.5 if body["pitch"] is not None else share
        if corner["wheel"] is not None:
            c = matches[0]
            out.set(target.BODIES[corner["wheel_body"]]["mass"], *c.wheel_mass, f"mass of {corner['wheel_body']}")
            out.set(tyre["stiffness"], *c.tyre[0], f"{corner['tyre']} stiffness")
            out.set(tyre["damping"], *c.tyre[1], f"{corner['tyre']} damping")
            out.set(susp["stiffness"], *c.suspension[0], f"{corner['suspension']} stiffness")
            out.set(susp["damping"], *c.suspension[1], f"{corner['suspension']} damping")
        else:  # the whole axle: each side's suspension in series with its tyre
            series = [_series(c.tyre[0], c.suspension[0]) for c in matches]
            names = ", ".join(c.suspension[0][1] for c in matches)
            out.set(susp["stiffness"], sum(k for k, _ in series),
                    f"springs {names} each in series with its tyre", f"{corner['suspension']} stiffness")
            out.set(susp["damping"], sum(c.suspension[1][0] * s for c, (_, s) in zip(matches, series)),
                    f"dampers of {names} scaled by (k_t/(k_t + k_s))^2", f"{corner['suspension']} damping")
        if corner["point"] is not None:
            mount_of[corner["point"]] = (float(np.mean([c.x for c in matches])), matches[0].y, 0.0)
    if body["roll"] is None and body["pitch"] is None:
        front = max(c.x for c in car.corners)
        rear = min(c.x for c in car.corners)
        if len(target.CORNERS) != 1 or front == rear:
            raise InputError(f"model: {target.MODEL} has a body without roll and pitch on "
                             f"{len(target.CORNERS)} corners; the rules derive only one corner's share")
        share = 0.5 * -rear / (front - rear)
        out.set(body["mass"], car.mass[0] * share, f"static share of one front corner of {car.mass[1]}", "body mass")
    else:
        half = "half of " if share == 0.5 else ""
        out.set(body["mass"], car.mass[0] * share, f"{half}{car.mass[1]}", "body mass")
        if body["pitch"] is not None:
            out.set(body["pitch_inertia"], car.pitch_inertia[0] * share, f"{half}{car.pitch_inertia[1]}", "pitch inertia")
        if body["roll"] is not None:
            out.set(body["roll_inertia"], car.roll_inertia[0] * share, car.roll_inertia[1], "roll inertia")
    for s in target.SEATS:
        cushion = target.ELEMENT_PARAMETERS[s["element"]]
        out.set(target.BODIES[s["body"]]["mass"], *car.seat["mass"], f"mass of {s['body']}")
        out.set(cushion["stiffness"], *car.seat["stiffness"], f"{s['element']} stiffness")
        out.set(cushion["damping"], *car.seat["damping"], f"{s['element']} damping")
        if s["mount"] is not None:
            mount_of[s["mount"]] = car.seat["mount"]
    axis_index = {"x": 0, "y": 1, "z": 2}
    for name, info in target.LENGTHS.items():
        use = next(((p, a, k) for p, a, k in info["uses"] if k and p in mount_of), None)
        if use is None:
            out.problems.append(f"length {name} (role {info['role']}) sets no corner or seat point with a "
                                "simple offset; no rule gives its value")
            continue
        point, axis, coefficient = use
        out.set(name, mount_of[point][axis_index[axis]] / coefficient, f"{axis} of {point}", f"length {name}")
    missing = [n for n in target.PARAMETERS if n not in out.values]
    if missing:
        out.problems.append(f"no rule gives {', '.join(missing)}")
    if out.problems:
        raise InputError(f"model: cannot derive a {target.MODEL} set from a {source.MODEL} set: "
                         + "; ".join(out.problems))
    return out.values, body["pitch"] is not None
