"""A model's structure, from its spec, as plain data for the generated module.

The runtime reads a model's structure from this metadata (bodies, corners,
seats, the roles of its length parameters), never from its name or from label
text, so a user's model works like a shipped one:

* ``BODIES``: each body's heave/roll/pitch coordinates, the parameters that
  are its mass and inertias (when the spec writes a bare parameter), and its
  named points;
* ``CORNERS``: one per road input, the chain road input → wheel coordinate →
  tyre element → suspension element → actuator, and the body and point the
  corner carries;
* ``SEATS``: each seated mass, its cushion element and where it is mounted;
* ``ELEMENT_PARAMETERS``: the stiffness and damping parameter of each element
  (and anti-roll bar), and its spring's and damper's motion ratios;
* ``LENGTHS``: each length parameter's role (``corner_x``, ``corner_y``,
  ``seat_x``, ``seat_y`` or ``point_x`` …) and every point offset it sets,
  with its coefficient (offset = coefficient × parameter) where the offset is
  that simple.
"""

from __future__ import annotations

import sympy as sp

from .spec import ModelSpec, PointRef

__all__ = ["structure"]


def _bare(expr: sp.Expr | None) -> str | None:
    """The parameter name when ``expr`` is exactly one parameter, else None."""
    return str(expr) if isinstance(expr, sp.Symbol) else None


def _ratio(expr: sp.Expr | None) -> str | float | None:
    """A motion ratio: 1.0 when absent, a number, the parameter's name, or None (not that simple)."""
    if expr is None:
        return 1.0
    if expr.is_Number:
        return float(expr)
    return _bare(expr)


def _ref(ref: PointRef) -> str | None:
    return None if ref.point is None else f"{ref.body}.{ref.point}"


def _corners(spec: ModelSpec) -> list[dict]:
    bodies = {b.name: b for b in spec.bodies}
    corners = []
    for road in spec.road_inputs:
        contact = next(e for e in spec.elements if e.lower.road == road.name)
        upper_body = bodies[contact.upper.body]
        hanger = None
        if contact.upper.point is None and upper_body.roll is None and upper_body.pitch is None:
            hanger = next((e for e in spec.elements
                           if e.lower.body == upper_body.name and e.upper.body not in (None, upper_body.name)), None)
        if hanger is not None:  # road → tyre → wheel → suspension → body
            suspension, tyre, wheel = hanger, contact, upper_body
        else:  # the road acts on the body through one element (no wheel mass)
            suspension, tyre, wheel = contact, None, None
        actuator = suspension.force or (tyre.force if tyre is not None else None)
        corners.append({
            "road": road.name,
            "wheel": wheel.heave if wheel else None,
            "wheel_body": wheel.name if wheel else None,
            "tyre": tyre.name if tyre else None,
            "suspension": suspension.name,
            "actuator": actuator,
            "body": suspension.upper.body,
            "point": _ref(suspension.upper),
        })
    return corners


def _seats(spec: ModelSpec) -> list[dict]:
    bodies = {b.name: b for b in spec.bodies}
    seats = []
    for element in spec.elements:
        if element.role != "seat" or element.upper.body is None or element.lower.body is None:
            continue
        seats.append({
            "body": element.upper.body,
            "coordinate": bodies[element.upper.body].heave,
            "element": element.name,
            "carrier": element.lower.body,
            "mount": _ref(element.lower),
        })
    return seats


def _lengths(spec: ModelSpec, corners: list[dict], seats: list[dict]) -> dict[str, dict]:
    role_of_point = {c["point"]: "corner" for c in corners if c["point"]}
    role_of_point.update({s["mount"]: "seat" for s in seats if s["mount"]})
    lengths: dict[str, dict] = {p.name: {"role": None, "uses": []} for p in spec.parameters if p.kind == "length"}
    for body in spec.bodies:
        for point in body.points:
            ref = f"{body.name}.{point.name}"
            for axis, offset in (("x", point.x), ("y", point.y), ("z", point.z)):
                for sym in sorted(offset.free_symbols, key=str):
                    coefficient = sp.simplify(offset / sym)
                    value = float(coefficient) if coefficient.is_Number else None
                    entry = lengths[str(sym)]
                    entry["uses"].append((ref, axis, value))
                    if entry["role"] is None:
                        entry["role"] = f"{role_of_point.get(ref, 'point')}_{axis}"
    return {name: {"role": e["role"] or "unused", "uses": tuple(e["uses"])} for name, e in lengths.items()}


def structure(spec: ModelSpec) -> dict[str, object]:
    """The metadata of ``spec``: name → plain data (str, float, None, tuples, dicts)."""
    corners = _corners(spec)
    seats = _seats(spec)
    return {
        "PARAMETER_KINDS": {p.name: p.kind for p in spec.parameters},
        "PARAMETER_RANGES": {p.name: p.range for p in spec.parameters},
        "COORDINATE_KINDS": {c.name: c.kind for c in spec.coordinates},
        "BODIES": {
            b.name: {
                "heave": b.heave, "roll": b.roll, "pitch": b.pitch,
                "mass": _bare(b.mass), "roll_inertia": _bare(b.roll_inertia),
                "pitch_inertia": _bare(b.pitch_inertia),
                "points": tuple(f"{b.name}.{p.name}" for p in b.points),
            }
            for b in spec.bodies
        },
        "CORNERS": tuple(corners),
        "SEATS": tuple(seats),
        "ELEMENT_PARAMETERS": {
            e.name: {"stiffness": _bare(e.stiffness), "damping": _bare(e.damping),
                     "spring_ratio": _ratio(e.spring_ratio), "damper_ratio": _ratio(e.damper_ratio)}
            for e in spec.elements
        } | {
            bar.name: {"stiffness": _bare(bar.stiffness), "damping": None, "spring_ratio": 1.0, "damper_ratio": 1.0}
            for bar in spec.anti_roll_bars
        },
        "LENGTHS": _lengths(spec, corners, seats),
    }
