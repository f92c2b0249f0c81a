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
* a spring or damper with a motion ratio ρ takes the source's rate at the
  wheel over ρ² (a ratio that is a parameter has no source: see templates);
* an anti-roll bar takes zero torsion stiffness: the source car has none;
* every length comes from the point offset it sets; a length that sets the
  corners of one axle only takes that axle's track from the set's check data
  (``track_front``, ``track_rear``) where it has them.

Where no rule applies, :class:`~fullcar.errors.InputError` names what is
missing. With ``template=True`` (``fullcar params``) the values no rule gives
are filled as a starting point, each source saying so: a second seat as the
first (mirrored to the other side), a motion ratio that is a parameter 1.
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


def _ratios(target: ModuleType, out: _Assignment, template: bool) -> None:
    """Motion ratios that are parameters: no source car has them; a template starts them at 1."""
    if not template:
        return
    for info in target.ELEMENT_PARAMETERS.values():
        for key in ("spring_ratio", "damper_ratio"):
            if isinstance(info.get(key), str):
                out.set(info[key], 1.0, "template: 1, the spring (damper) at the wheel; give the installation "
                                        "ratio", key)


def _at_ratio(rate: tuple[float, str], element: dict, key: str, out: _Assignment) -> tuple[float, str]:
    """(value, source) of an element's spring (damper) parameter for a rate at the wheel: rate/ρ²."""
    ratio = element.get(key, 1.0)
    if ratio == 1.0:
        return rate
    if isinstance(ratio, str):
        if ratio not in out.values:
            out.problems.append(f"no rule gives the motion ratio {ratio}")
            return rate
        ratio_value = out.values[ratio][0]
    elif ratio is None:
        out.problems.append(f"a {key.replace('_', ' ')} that is not a single parameter or a number")
        return rate
    else:
        ratio_value = float(ratio)
    return rate[0] / ratio_value**2, f"{rate[1]} (at the wheel) / {ratio}^2"


def _tracks(values) -> dict[str, tuple[float, str]]:
    """The front and rear tracks (m) that a set states as check data, if it states both."""
    checks = getattr(values, "checks", {})
    if not {"track_front", "track_rear"} <= checks.keys():
        return {}
    return {axle: (float(checks[f"track_{axle}"].value), checks[f"track_{axle}"].source) for axle in ("front", "rear")}


def _sign(value: float) -> int:
    """−1, 0 or 1: ``np.sign`` of a finite float, at a tenth of its cost (a derivation asks it some fifty times)."""
    return 1 if value > 0 else -1 if value < 0 else 0


def _series(tyre: tuple[float, str], spring: tuple[float, str]) -> tuple[float, float]:
    kt, ks = tyre[0], spring[0]
    return kt * ks / (kt + ks), (kt / (kt + ks)) ** 2


def carry_values(source: ModuleType, values, target: ModuleType, seat: str,
                 template: bool = False) -> tuple[dict[str, tuple[float, str]], bool]:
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
    template : bool, optional
        Fill what no rule gives (a second seat, motion-ratio parameters) with
        a stated starting value instead of refusing.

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
    if len(target.SEATS) > (1 if car.seat else 0) and not (template and car.seat):
        raise InputError(f"model: {target.MODEL} has {len(target.SEATS)} seat(s), {source.MODEL}'s set "
                         f"{'one' if car.seat else 'none'}; no rule derives the missing seat's values")
    carriers = {c["body"] for c in target.CORNERS}
    if len(carriers) != 1:
        raise InputError(f"model: {target.MODEL}'s corners hang from {len(carriers)} bodies; the rules need one body")
    body_name = carriers.pop()
    body = target.BODIES[body_name]
    out = _Assignment(target)
    _ratios(target, out, template)
    side = 1.0 if car.seat is None or car.seat["mount"][1] >= 0 else -1.0  # the driver's side
    sample = _sample_positions(target)
    mount_of: dict[str, tuple[float, float, float]] = {}
    corner_points = {c["point"] for c in target.CORNERS if c["point"] is not None}
    share = 1.0
    for corner, (sx, sy) in zip(target.CORNERS, sample):
        if body["roll"] is not None:
            matches = [c for c in car.corners if _sign(c.x) == _sign(sx) and _sign(c.y) == _sign(sy)]
        elif body["pitch"] is not None:
            matches = [c for c in car.corners if _sign(c.x) == _sign(sx)]
        else:
            matches = [c for c in car.corners if c.x == max(k.x for k in car.corners)]
        if not matches:
            raise InputError(f"model: no corner of {source.MODEL} lies where {target.MODEL}'s corner "
                             f"{corner['road']} does")
        tyre = target.ELEMENT_PARAMETERS.get(corner["tyre"]) if corner["tyre"] else None
        susp = target.ELEMENT_PARAMETERS[corner["suspension"]]
        if corner["wheel"] is not None and body["roll"] is None:
            matches = [c for c in matches if _sign(c.y) == side] or matches
            share = 0.5 if body["pitch"] is not None else share
        if corner["wheel"] is not None:
            c = matches[0]
            out.set(target.BODIES[corner["wheel_body"]]["mass"], *c.wheel_mass, f"mass of {corner['wheel_body']}")
            out.set(tyre["stiffness"], *_at_ratio(c.tyre[0], tyre, "spring_ratio", out), f"{corner['tyre']} stiffness")
            out.set(tyre["damping"], *_at_ratio(c.tyre[1], tyre, "damper_ratio", out), f"{corner['tyre']} damping")
            out.set(susp["stiffness"], *_at_ratio(c.suspension[0], susp, "spring_ratio", out),
                    f"{corner['suspension']} stiffness")
            out.set(susp["damping"], *_at_ratio(c.suspension[1], susp, "damper_ratio", out),
                    f"{corner['suspension']} damping")
        else:  # the whole axle: each side's suspension in series with its tyre
            series = [_series(c.tyre[0], c.suspension[0]) for c in matches]
            names = ", ".join(c.suspension[0][1] for c in matches)
            out.set(susp["stiffness"], sum(k for k, _ in series),
                    f"springs {names} each in series with its tyre", f"{corner['suspension']} stiffness")
            out.set(susp["damping"], sum(c.suspension[1][0] * s for c, (_, s) in zip(matches, series)),
                    f"dampers of {names} scaled by (k_t/(k_t + k_s))^2", f"{corner['suspension']} damping")
        if corner["point"] is not None:
            mount_of[corner["point"]] = (sum(c.x for c in matches) / len(matches), matches[0].y, 0.0)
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
    for i, s in enumerate(target.SEATS):
        cushion = target.ELEMENT_PARAMETERS[s["element"]]
        # Only in a template is there an i > 0: the first seat's values, mirrored to the other side.
        note = "" if i == 0 else f"template: as {target.SEATS[0]['body']}, the first seat; check it: "
        out.set(target.BODIES[s["body"]]["mass"], car.seat["mass"][0], note + car.seat["mass"][1], f"mass of {s['body']}")
        out.set(cushion["stiffness"], *_at_ratio((car.seat["stiffness"][0], note + car.seat["stiffness"][1]), cushion,
                                                 "spring_ratio", out), f"{s['element']} stiffness")
        out.set(cushion["damping"], *_at_ratio((car.seat["damping"][0], note + car.seat["damping"][1]), cushion,
                                               "damper_ratio", out), f"{s['element']} damping")
        if s["mount"] is not None:
            x, y, z = car.seat["mount"]
            mount_of[s["mount"]] = (x, y, z) if i == 0 else (x, -y, z)
    for name, info in target.ELEMENT_PARAMETERS.items():
        if target.ELEMENT_ROLES[name] == "anti_roll_bar" and info["stiffness"] is not None:
            out.set(info["stiffness"], 0.0, f"{source.MODEL}'s set has no anti-roll bar: none (0)",
                    f"{name} stiffness")
    axis_index = {"x": 0, "y": 1, "z": 2}
    tracks = _tracks(values)
    for name, info in target.LENGTHS.items():
        uses = [(p, a, k) for p, a, k in info["uses"] if k and p in mount_of]
        if not uses:
            out.problems.append(f"length {name} (role {info['role']}) sets no corner or seat point with a "
                                "simple offset; no rule gives its value")
            continue
        point, axis, coefficient = uses[0]
        axles = {_sign(mount_of[p][0]) for p, _, _ in uses if p in corner_points}
        if axis == "y" and len(axles) == 1 and all(p in corner_points for p, _, _ in uses) and tracks:
            axle = "front" if axles.pop() > 0 else "rear"
            track, source_text = tracks[axle]
            out.set(name, _sign(mount_of[point][1]) * track / 2 / coefficient, f"{axle} track ({source_text})",
                    f"length {name}")
            continue
        out.set(name, mount_of[point][axis_index[axis]] / coefficient, f"{axis} of {point}", f"length {name}")
    missing = [n for n in target.PARAMETERS if n not in out.values]
    if missing:
        out.problems.append(f"no rule gives {', '.join(missing)}")
    if out.problems:
        raise InputError(f"model: cannot derive a {target.MODEL} set from a {source.MODEL} set: "
                         + "; ".join(out.problems))
    return out.values, body["pitch"] is not None
