"""Lagrangian derivation of the linear ride model of a spec.

For a spec with generalized coordinates q (measured from static equilibrium),
road inputs r and actuator forces u, this module forms

* the kinetic energy T(q, q̇) from exact rigid-body kinematics: each body's
  centre of mass moves vertically by its heave coordinate and the body turns
  by R = R_y(pitch) · R_x(roll) (body axes x forward, y left, z up; roll
  positive right-hand about x, i.e. left side up; pitch positive right-hand
  about y, i.e. nose down);
* the elastic potential V = Σ ½ k (ρ_k Δ)² and Rayleigh's dissipation
  D = Σ ½ c (ρ_c Δ̇)², Δ the exact vertical extension of each element and
  ρ_k, ρ_c its spring's and damper's motion ratios (1 unless the spec gives
  them), plus Σ ½ k_bar θ² of each anti-roll bar, θ = (Δ_left − Δ_right)/t
  its twist over the track t;
* the virtual work of the actuators, δW = Σ u δΔ,

and linearises Lagrange's equations d/dt(∂L/∂q̇) − ∂L/∂q + ∂D/∂q̇ = Q about
q = q̇ = 0. For T = ½ q̇ᵀ M(q) q̇ the terms carrying ∂M/∂q are quadratic in q̇
and vanish, so the linear model is

    M q̈ + C q̇ + K q = F u + K_r r + C_r ṙ

with M = ∂²T/∂q̇²|₀, C = ∂²D/∂q̇²|₀, K = ∂²V/∂q²|₀, F = ∂Δ/∂q|₀ (one column
per actuator), K_r = −∂²V/∂q∂r|₀ and C_r = −∂²D/∂q̇∂ṙ|₀. The small-angle
model is thus the outcome of the derivation, not an assumption. Deflections
are measured from static equilibrium, where spring preload balances gravity;
the second-order effect of that preload through a point's height (a
geometric stiffness of order preload × height) is neglected, as in every
ride model of this kind.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from .spec import ANTI_ROLL_BAR_ROLE, BodySpec, ElementSpec, ModelSpec, PointRef

__all__ = ["Derivation", "Line", "derive"]


@dataclass(frozen=True)
class Line:
    """One row of the element kinematics: a spec element or an anti-roll bar.

    ``stiffness`` (N/m) and ``damping`` (N·s/m) are along the row, motion
    ratios included (zero where the line has none); ``force`` the actuator
    acting along it, or None.
    """

    name: str
    role: str
    stiffness: sp.Expr
    damping: sp.Expr
    force: str | None


@dataclass(frozen=True)
class Derivation:
    """The linear model of a spec, as SymPy matrices with named rows and columns.

    Attributes
    ----------
    spec : ModelSpec
    coordinates, inputs, road_inputs : list of str
        Row/column names: M, C, K are (n, n) over ``coordinates``; F is
        (n, len(inputs)); K_r and C_r are (n, len(road_inputs)).
    M, C, K, F, K_r, C_r : sympy.Matrix
        Units: M in kg and kg·m², C in N·s/m (and N·m·s/rad …), K in N/m,
        F dimensionless or m (lever arms), K_r in N/m, C_r in N·s/m.
    element_jacobian : sympy.Matrix
        (n_elements, n): row e is ∂Δ_e/∂q at equilibrium, Δ_e the extension of
        element e in the spec's order.
    element_road : sympy.Matrix
        (n_elements, len(road_inputs)): row e is ∂Δ_e/∂r (−1 where the lower
        end of element e is that road input, else 0).
    lines : tuple of Line
        The rows of ``element_jacobian``: the spec's elements in its order,
        then its anti-roll bars (a bar's row is Δ_left − Δ_right, its rate
        k_bar/t²), each with the stiffness and damping it has along that row.
    """

    spec: ModelSpec
    coordinates: list[str]
    inputs: list[str]
    road_inputs: list[str]
    M: sp.Matrix
    C: sp.Matrix
    K: sp.Matrix
    F: sp.Matrix
    K_r: sp.Matrix
    C_r: sp.Matrix
    element_jacobian: sp.Matrix
    element_road: sp.Matrix
    lines: tuple = ()

    @cached_property
    def coordinate_symbols(self) -> list[sp.Symbol]:
        return [sp.Symbol(n, real=True) for n in self.coordinates]

    def equations(self) -> list[sp.Expr]:
        """Left-hand sides of ``M q̈ + C q̇ + K q − F u − K_r r − C_r ṙ = 0``.

        Symbols: ``<q>``, ``<q>_dot``, ``<q>_ddot``, ``<u>``, ``<r>``, ``<r>_dot``.
        """
        q = sp.Matrix(self.coordinate_symbols)
        qd = sp.Matrix([sp.Symbol(f"{n}_dot", real=True) for n in self.coordinates])
        qdd = sp.Matrix([sp.Symbol(f"{n}_ddot", real=True) for n in self.coordinates])
        u = sp.Matrix([sp.Symbol(n, real=True) for n in self.inputs])
        r = sp.Matrix([sp.Symbol(n, real=True) for n in self.road_inputs])
        rd = sp.Matrix([sp.Symbol(f"{n}_dot", real=True) for n in self.road_inputs])
        lhs = self.M * qdd + self.C * qd + self.K * q
        if u.rows:
            lhs -= self.F * u
        if r.rows:
            lhs -= self.K_r * r + self.C_r * rd
        return [sp.expand(e) for e in lhs]


def _rotation(roll: sp.Expr, pitch: sp.Expr) -> sp.Matrix:
    """R = R_y(pitch) · R_x(roll): body axes to road axes (x fwd, y left, z up)."""
    rx = sp.Matrix([[1, 0, 0], [0, sp.cos(roll), -sp.sin(roll)], [0, sp.sin(roll), sp.cos(roll)]])
    ry = sp.Matrix([[sp.cos(pitch), 0, sp.sin(pitch)], [0, 1, 0], [-sp.sin(pitch), 0, sp.cos(pitch)]])
    return ry * rx


class _Kinematics:
    """Exact positions and velocities of the bodies of a spec."""

    def __init__(self, spec: ModelSpec):
        self.spec = spec
        self.q = [sp.Symbol(c.name, real=True) for c in spec.coordinates]
        self.qd = [sp.Symbol(f"{c.name}_dot", real=True) for c in spec.coordinates]
        self.index = {c.name: i for i, c in enumerate(spec.coordinates)}
        self.bodies = {b.name: b for b in spec.bodies}
        self.at_rest = {s: 0 for s in self.q}

    def coordinate(self, name: str | None) -> sp.Expr:
        return sp.Integer(0) if name is None else self.q[self.index[name]]

    def rotation(self, body: BodySpec) -> sp.Matrix:
        return _rotation(self.coordinate(body.roll), self.coordinate(body.pitch))

    def vertical_displacement(self, ref: PointRef) -> sp.Expr:
        """Exact vertical displacement of a body point from its static position (m)."""
        body = self.bodies[ref.body]
        offset = sp.zeros(3, 1)
        if ref.point is not None:
            point = next(p for p in body.points if p.name == ref.point)
            offset = sp.Matrix([point.x, point.y, point.z])
        z = self.coordinate(body.heave) + (self.rotation(body) * offset)[2]
        return z - offset[2]

    def time_derivative(self, expr: sp.Expr) -> sp.Expr:
        return sum((sp.diff(expr, qi) * qdi for qi, qdi in zip(self.q, self.qd)), sp.Integer(0))

    def kinetic_energy(self) -> sp.Expr:
        total = sp.Integer(0)
        for body in self.spec.bodies:
            heave_rate = self.time_derivative(self.coordinate(body.heave))
            total += body.mass * heave_rate**2 / 2
            rot = self.rotation(body)
            rot_rate = rot.applyfunc(self.time_derivative)
            skew = rot.T * rot_rate  # ω̂ in body axes
            omega = [skew[2, 1], skew[0, 2], skew[1, 0]]
            if body.roll_inertia is not None:
                total += body.roll_inertia * omega[0] ** 2 / 2
            if body.pitch_inertia is not None:
                total += body.pitch_inertia * omega[1] ** 2 / 2
            # No yaw coordinate: ω_z is second order at equilibrium, so the yaw
            # inertia cannot enter the linear model and is not asked for.
        return total

    def extension(self, element: ElementSpec, road: dict[str, sp.Symbol]) -> sp.Expr:
        upper = self.vertical_displacement(element.upper)
        if element.lower.road is not None:
            lower = road[element.lower.road]
        else:
            lower = self.vertical_displacement(element.lower)
        return upper - lower


def _hessian_at_rest(expr: sp.Expr, a: list[sp.Symbol], b: list[sp.Symbol], rest: dict) -> sp.Matrix:
    """∂²expr/∂a∂b evaluated at rest, (len(a), len(b))."""
    if not (a and b):
        return sp.zeros(len(a), len(b))
    first = [sp.diff(expr, x) for x in a]
    return sp.Matrix([[sp.expand(sp.diff(f, y).subs(rest)) for y in b] for f in first])


def derive(spec: ModelSpec) -> Derivation:
    """Derive the linear equations of motion of ``spec`` by Lagrange's method.

    Returns
    -------
    Derivation
        M, C, K and the input matrices, rows and columns in the spec's order.
    """
    kin = _Kinematics(spec)
    road = {r.name: sp.Symbol(r.name, real=True) for r in spec.road_inputs}
    road_rate = {r.name: sp.Symbol(f"{r.name}_dot", real=True) for r in spec.road_inputs}
    r = list(road.values())
    rd = list(road_rate.values())
    rest = dict(kin.at_rest) | {s: 0 for s in r}

    potential = sp.Integer(0)
    dissipation = sp.Integer(0)
    jacobian_rows = []
    road_rows = []
    actuator_columns = {}
    extensions = {}
    lines = []
    for element in spec.elements:
        extension = kin.extension(element, road)
        extensions[element.name] = extension
        rate = kin.time_derivative(extension)
        if element.lower.road is not None:
            rate -= road_rate[element.lower.road]
        if element.stiffness is not None:
            potential += element.rate * extension**2 / 2
        if element.damping is not None:
            dissipation += element.damping_rate * rate**2 / 2
        gradient = [sp.expand(sp.diff(extension, qi).subs(rest)) for qi in kin.q]
        jacobian_rows.append(gradient)
        road_rows.append([sp.diff(extension, s) for s in r])
        if element.force is not None:
            actuator_columns[element.force] = gradient
        lines.append(Line(element.name, element.role, element.rate if element.stiffness is not None else sp.Integer(0),
                          element.damping_rate if element.damping is not None else sp.Integer(0), element.force))
    for bar in spec.anti_roll_bars:
        difference = bar.left_sign * extensions[bar.left] - bar.right_sign * extensions[bar.right]
        potential += bar.stiffness * (difference / bar.track) ** 2 / 2
        jacobian_rows.append([sp.expand(sp.diff(difference, qi).subs(rest)) for qi in kin.q])
        road_rows.append([sp.diff(difference, s) for s in r])
        lines.append(Line(bar.name, ANTI_ROLL_BAR_ROLE, bar.rate, sp.Integer(0), None))

    kinetic = kin.kinetic_energy()
    rest_all = rest | {s: 0 for s in kin.qd} | {s: 0 for s in rd}
    M = _hessian_at_rest(kinetic, kin.qd, kin.qd, rest_all)
    K = _hessian_at_rest(potential, kin.q, kin.q, rest_all)
    C = _hessian_at_rest(dissipation, kin.qd, kin.qd, rest_all)
    K_r = -_hessian_at_rest(potential, kin.q, r, rest_all)
    C_r = -_hessian_at_rest(dissipation, kin.qd, rd, rest_all)
    n = len(kin.q)
    F = sp.Matrix([[actuator_columns[u.name][i] for u in spec.inputs] for i in range(n)]) \
        if spec.inputs else sp.zeros(n, 0)
    return Derivation(
        spec=spec,
        coordinates=[c.name for c in spec.coordinates],
        inputs=[u.name for u in spec.inputs],
        road_inputs=[s.name for s in spec.road_inputs],
        M=M,
        C=C,
        K=K,
        F=F,
        K_r=K_r,
        C_r=C_r,
        element_jacobian=sp.Matrix(jacobian_rows) if jacobian_rows else sp.zeros(0, n),
        element_road=sp.Matrix(road_rows) if r else sp.zeros(len(jacobian_rows), 0),
        lines=tuple(lines),
    )
