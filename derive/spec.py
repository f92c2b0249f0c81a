"""Load and validate a model spec (TOML) into ordered, typed data.

A spec is data: it is read with :mod:`tomllib` and every expression in it goes
through :func:`fullcar.derive.expressions.parse_expression`. Validation
collects every problem it finds, each naming the entry and the rule, and raises
one :class:`~fullcar.errors.InputError` that lists them all.

Order is meaning: coordinates, parameters, inputs and road inputs keep the
order the spec lists them in, and that order becomes the order of rows,
columns and states everywhere downstream.
"""

from __future__ import annotations

import builtins
import hashlib
from importlib import resources
import keyword
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import sympy as sp

from fullcar.errors import InputError
from fullcar.files import parse_toml, read_bytes

from .expressions import parse_expression

__all__ = [
    "PARAMETER_UNITS",
    "PARAMETER_RANGES",
    "ELEMENT_ROLES",
    "ParameterSpec",
    "CoordinateSpec",
    "SignalSpec",
    "PointSpec",
    "BodySpec",
    "PointRef",
    "ElementSpec",
    "AntiRollBarSpec",
    "ModelSpec",
    "load_spec",
    "parse_spec",
    "MODELS_DIR",
    "model_path",
    "model_names",
]

#: Parameter kinds and the SI unit each kind is in.
PARAMETER_UNITS: dict[str, str] = {
    "mass": "kg",
    "inertia": "kg*m^2",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "length": "m",
    "torsion_stiffness": "N*m/rad",
    "ratio": "1",
}
#: What an element is for; output sets (suspension working space, tyre
#: deflection, tyre load) are built from these roles.
ELEMENT_ROLES = ("suspension", "tyre", "seat", "other")
#: The role of an anti-roll bar in the generated ``ELEMENT_ROLES`` (bars have their own spec section).
ANTI_ROLL_BAR_ROLE = "anti_roll_bar"
#: The ranges a parameter may declare (``range = ...``), by kind; the first is the default.
PARAMETER_RANGES: dict[str, tuple[str, ...]] = {
    "mass": ("positive",),
    "inertia": ("positive",),
    "stiffness": ("non-negative", "positive"),
    "damping": ("non-negative", "positive"),
    "length": ("any", "positive", "non-negative"),
    "torsion_stiffness": ("non-negative", "positive"),
    "ratio": ("positive",),
}
_COORDINATE_UNITS = {"translation": "m", "rotation": "rad"}
#: ASCII only: ``str.isidentifier`` would accept any Unicode letter, and
#: ``\w`` any Unicode digit.
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}\Z", re.ASCII)
#: Names the generated code itself uses where parameter names become local
#: variables (NumPy, the tuple and row arguments, its module-level names), and
#: every builtin, so that no spec name can shadow one of them.
_GENERATED_NAMES = frozenset({
    "np", "math", "operator", "struct", "t", "rows", "planes", "good", "params", "out", "annotations", "NamedTuple",
    "MODEL", "SPEC_SHA256", "PARAMETERS", "COORDINATES", "STATES", "INPUTS", "ROAD_INPUTS", "OUTPUTS",
    "ELEMENTS", "ELEMENT_ROLES", "ELEMENT_FORCES", "MODE_NAMES", "POINTS", "UNITS", "DESCRIPTIONS",
    "PARAMETER_KINDS", "PARAMETER_RANGES", "COORDINATE_KINDS", "BODIES", "CORNERS", "SEATS",
    "ELEMENT_PARAMETERS", "LENGTHS", "StateSpace", "SecondOrder", "OutputMatrices", "ElementKinematics",
    "RoadDisplacementRealisation",
})
_RESERVED = {"road"}

MODELS_DIR = Path(str(resources.files(__package__) / "models"))
#: Limits on a spec's size, so that derivation work stays bounded.
MAX_SPEC_BYTES = 256_000
_PROBLEMS = "problem(s) in model spec"
MAX_COUNTS = {"parameters": 200, "coordinates": 40, "inputs": 40, "road_inputs": 40, "bodies": 40, "elements": 200,
              "anti_roll_bars": 20}


@dataclass(frozen=True)
class ParameterSpec:
    """A symbolic parameter: ``name`` (a symbol in expressions), ``kind``, SI ``unit``."""

    name: str
    kind: str
    unit: str
    description: str
    range: str = "any"  # "positive", "non-negative" or "any"


@dataclass(frozen=True)
class CoordinateSpec:
    """A generalized coordinate, measured from static equilibrium."""

    name: str
    kind: str  # "translation" (m, positive up) or "rotation" (rad)
    unit: str
    description: str


@dataclass(frozen=True)
class SignalSpec:
    """An actuator input (N) or a road input (m)."""

    name: str
    unit: str
    description: str


@dataclass(frozen=True)
class PointSpec:
    """A named point of a body, offset from its centre of mass (m, body axes:
    x forward, y left, z up)."""

    name: str
    x: sp.Expr
    y: sp.Expr
    z: sp.Expr


@dataclass(frozen=True)
class BodySpec:
    """A rigid body (or point mass) that moves in heave and optionally roll/pitch."""

    name: str
    description: str
    mass: sp.Expr
    heave: str
    roll: str | None
    pitch: str | None
    roll_inertia: sp.Expr | None
    pitch_inertia: sp.Expr | None
    points: tuple[PointSpec, ...]


@dataclass(frozen=True)
class PointRef:
    """One end of an element: a body's point, a body's centre of mass, or a road input."""

    body: str | None  # None for a road input
    point: str | None  # None for the body's centre of mass
    road: str | None

    def __str__(self) -> str:
        if self.road is not None:
            return f"road.{self.road}"
        return self.body if self.point is None else f"{self.body}.{self.point}"


@dataclass(frozen=True)
class ElementSpec:
    """A vertical line of action between two points: spring, damper and/or actuator.

    Its extension is ``z(upper) - z(lower)``; a positive actuator force pushes
    the two ends apart. A motion (installation) ratio is the spring's (or
    damper's) own travel per unit extension: the spring stores
    ½·k·(ratio·Δ)², so at the element it acts as k·ratio² (N/m), the damper
    as c·ratio² (N·s/m). The actuator acts along the element itself.
    """

    name: str
    role: str
    upper: PointRef
    lower: PointRef
    stiffness: sp.Expr | None
    damping: sp.Expr | None
    force: str | None
    spring_ratio: sp.Expr | None = None
    damper_ratio: sp.Expr | None = None

    @property
    def rate(self) -> sp.Expr | None:
        """The stiffness at the element's line of action, k·ratio² (N/m); None without a spring."""
        if self.stiffness is None:
            return None
        return sp.expand(self.stiffness * (self.spring_ratio or 1) ** 2)

    @property
    def damping_rate(self) -> sp.Expr | None:
        """The damping at the element's line of action, c·ratio² (N·s/m); None without a damper."""
        if self.damping is None:
            return None
        return sp.expand(self.damping * (self.damper_ratio or 1) ** 2)


@dataclass(frozen=True)
class AntiRollBarSpec:
    """A torsion bar tying two elements (the left and right suspensions of an axle).

    Its twist is θ = (Δ_left − Δ_right)/t, Δ the body-side deflections of the
    two elements (each element's extension times its ``left_sign`` or
    ``right_sign``: +1 where the body point is the element's upper end, −1
    where the element is written the other way up) and ``track`` t (m) the
    lateral distance between their body points; it stores ½·k_bar·θ² with
    ``stiffness`` k_bar in N·m/rad. On the difference of the two deflections
    it acts as a spring of k_bar/t² (N/m): ``rate``.
    """

    name: str
    left: str
    right: str
    stiffness: sp.Expr
    track: sp.Expr
    description: str = ""
    left_sign: int = 1
    right_sign: int = 1

    @property
    def rate(self) -> sp.Expr:
        """k_bar/t², N/m: the bar's stiffness on Δ_left − Δ_right."""
        return self.stiffness / self.track**2


@dataclass(frozen=True)
class ModelSpec:
    """A validated model spec. Lists keep the spec's order."""

    name: str
    title: str
    description: str
    parameters: tuple[ParameterSpec, ...]
    coordinates: tuple[CoordinateSpec, ...]
    inputs: tuple[SignalSpec, ...]
    road_inputs: tuple[SignalSpec, ...]
    bodies: tuple[BodySpec, ...]
    elements: tuple[ElementSpec, ...]
    source: str
    sha256: str
    symbols: dict[str, sp.Symbol] = field(repr=False, compare=False)
    anti_roll_bars: tuple[AntiRollBarSpec, ...] = ()

    @property
    def parameter_names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def coordinate_names(self) -> list[str]:
        return [c.name for c in self.coordinates]

    def symbol(self, name: str) -> sp.Symbol:
        """The SymPy symbol of parameter ``name`` (positive and real)."""
        return self.symbols[name]


def model_path(name: str) -> Path:
    """Path of the shipped spec of model ``name`` (``derive/models/<name>.toml``)."""
    return MODELS_DIR / f"{name}.toml"


def model_names() -> list[str]:
    """Names of the shipped model specs, sorted."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.toml"))


def load_spec(path: str | Path) -> ModelSpec:
    """Read and validate a model spec file.

    Raises
    ------
    InputError
        Listing every problem: TOML syntax, unknown or missing keys, wrong
        types, bad names, unknown symbols, non-positive masses and so on.
    """
    path = Path(path)
    try:
        raw = read_bytes(path, what="model spec")  # regular files only: a FIFO would block
    except OSError as exc:
        raise InputError.from_problems(str(path), [f"cannot read the file: {exc.strerror}"], _PROBLEMS) from None
    return parse_spec(raw, source=str(path))


def parse_spec(raw: bytes | str, source: str = "<spec>") -> ModelSpec:
    """Validate spec text (TOML) and return a :class:`ModelSpec`.

    ``source`` names the spec in error messages.
    """
    data_bytes = raw.encode() if isinstance(raw, str) else raw
    if len(data_bytes) > MAX_SPEC_BYTES:
        raise InputError.from_problems(source, [f"the spec is {len(data_bytes)} bytes; at most {MAX_SPEC_BYTES} are read"],
                                       _PROBLEMS)
    try:
        text = data_bytes.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError.from_problems(source, [f"not valid TOML: {exc}"], _PROBLEMS) from None
    data = parse_toml(text, source, _PROBLEMS)
    return _Validator(source, hashlib.sha256(data_bytes).hexdigest()).run(data)


class _Validator:
    """Builds a ModelSpec, recording every problem instead of stopping at the first."""

    def __init__(self, source: str, sha256: str):
        self.source = source
        self.sha256 = sha256
        self.problems: list[str] = []
        self.symbols: dict[str, sp.Symbol] = {}
        self.kinds: dict[str, str] = {}
        self.ranges: dict[str, str] = {}
        # Names refused as reserved but otherwise well formed: later references to them are not
        # reported again (one problem for a parameter named ``t``, not one per expression using it).
        self.refused: set[str] = set()
        self.element_names: set[str] = set()  # every element named, valid or not
        self.bar_stiffness: list[sp.Expr] = []  # every bar's stiffness read, valid bar or not

    def problem(self, where: str, message: str) -> None:
        self.problems.append(f"{where}: {message}")

    # -- generic shape checks -------------------------------------------------
    def table(self, value: Any, where: str, required: set[str], optional: set[str]) -> dict:
        if not isinstance(value, dict):
            self.problem(where, f"expected a table, got {type(value).__name__}")
            return {}
        for key in sorted(required - value.keys()):
            self.problem(where, f"missing required key {key!r}")
        for key in sorted(value.keys() - required - optional):
            allowed = ", ".join(sorted(required | optional))
            self.problem(where, f"unknown key {key!r} (allowed: {allowed})")
        return value

    def string(self, entry: dict, key: str, where: str, default: str | None = None) -> str | None:
        value = entry.get(key, default)
        if value is None:
            return None
        if not isinstance(value, str):
            self.problem(where, f"{key!r} must be a string, got {type(value).__name__} {value!r}")
            return None
        return value

    def array(self, data: dict, key: str, required: bool = True) -> list:
        value = data.get(key)
        if value is None:
            if required:
                self.problem(key, "missing (an array of tables)")
            return []
        if not isinstance(value, list):
            self.problem(key, f"expected an array of tables, got {type(value).__name__}")
            return []
        return value

    def name(self, entry: dict, where: str, seen: dict[str, str], group: str) -> str | None:
        name = self.string(entry, "name", where)
        if name is None:
            return None
        if not _NAME.match(name):
            self.problem(
                where,
                f"name {name!r} is not an identifier (an ASCII letter, then up to 63 ASCII letters, "
                "digits or '_')",
            )
            return None
        if keyword.iskeyword(name) or keyword.issoftkeyword(name):
            self.problem(where, f"name {name!r} is a Python keyword")
            return None
        # A reserved name is reported once, then used for the rest of the checks, so that what refers
        # to it is not reported again (the spec still fails: the problem is recorded).
        if name in _GENERATED_NAMES or hasattr(builtins, name):
            self.problem(where, f"name {name!r} is reserved: the generated code uses it")
            self.refused.add(name)
        elif name in _RESERVED:
            self.problem(where, f"name {name!r} is reserved")
            self.refused.add(name)
        if name in seen:
            self.problem(where, f"duplicate name {name!r} (already used by {seen[name]})")
            return None
        seen[name] = f"{group} {where}"
        return name

    def expression(self, text: Any, where: str, kinds: tuple[str, ...]) -> sp.Expr | None:
        try:
            expr = parse_expression(text, self.symbols)
        except InputError as exc:
            self.problem(where, str(exc))
            return None
        for sym in sorted(expr.free_symbols, key=str):
            if self.kinds[str(sym)] not in kinds:
                self.problem(
                    where,
                    f"{sym} is a {self.kinds[str(sym)]} parameter; "
                    f"allowed here: {', '.join(kinds)}",
                )
                return None
        _, denominator = sp.fraction(sp.together(expr))
        if denominator.free_symbols:
            weak = sorted(str(s) for s in denominator.free_symbols if self.ranges.get(str(s)) != "positive")
            if weak or not denominator.is_positive:
                because = (f"{', '.join(weak)} may be zero or negative (declare range = \"positive\")" if weak
                           else "it is not positive for every positive value")
                self.problem(where, f"divides by {denominator}, which can vanish: {because}")
                return None
        return expr

    def positive(self, expr: sp.Expr | None, where: str, allow_zero: bool = False) -> None:
        """Require ``expr`` to be positive (or >= 0) for all positive parameter values."""
        if expr is None:
            return
        ok = expr.is_nonnegative if allow_zero else expr.is_positive
        if not ok:
            rule = "non-negative" if allow_zero else "positive"
            self.problem(
                where, f"must be {rule} for all positive parameter values, got {expr}"
            )

    # -- sections ---------------------------------------------------------------
    def run(self, data: dict) -> ModelSpec:
        self.table(
            data,
            "top level",
            {"model", "parameters", "coordinates", "bodies", "elements"},
            {"inputs", "road_inputs", "anti_roll_bars"},
        )
        model = self.table(data.get("model", {}), "model", {"name"}, {"title", "description"})
        given_name = self.string(model, "name", "model")
        model_name = "?" if given_name is None else given_name
        if given_name is not None and not _NAME.match(model_name):
            self.problem("model", f"name {model_name!r} is not an identifier (an ASCII letter, then up to 63 "
                                  "ASCII letters, digits or '_'); it names the generated module file")
        elif given_name is not None and (keyword.iskeyword(model_name) or keyword.issoftkeyword(model_name)
                                    or model_name in ("__init__", "np", "math", "operator")):
            self.problem("model", f"name {model_name!r} cannot name a Python module")
        for key, most in MAX_COUNTS.items():
            if isinstance(data.get(key), list) and len(data[key]) > most:
                self.problem(key, f"{len(data[key])} entries; at most {most} are allowed")
        if self.problems:
            raise InputError.from_problems(self.source, self.problems, _PROBLEMS)
        names: dict[str, str] = {}
        parameters = self.parameters(self.array(data, "parameters"), names)
        coordinates = self.coordinates(self.array(data, "coordinates"), names)
        inputs = self.signals(self.array(data, "inputs", False), names, "inputs", "N")
        roads = self.signals(self.array(data, "road_inputs", False), names, "road_inputs", "m")
        bodies = self.bodies(self.array(data, "bodies"), coordinates)
        elements = self.elements(self.array(data, "elements"), bodies, inputs, roads)
        bars = self.anti_roll_bars(self.array(data, "anti_roll_bars", False), bodies, elements)
        self.usage(parameters, bodies, elements, inputs, roads, bars)
        self.derived_names(parameters, coordinates, inputs, roads, elements)
        if self.problems:
            raise InputError.from_problems(self.source, self.problems, _PROBLEMS)
        return ModelSpec(
            name=model_name,
            title=self.string(model, "title", "model", "") or "",
            description=self.string(model, "description", "model", "") or "",
            parameters=tuple(parameters),
            coordinates=tuple(coordinates),
            inputs=tuple(inputs),
            road_inputs=tuple(roads),
            bodies=tuple(bodies.values()),
            elements=tuple(elements),
            source=self.source,
            sha256=self.sha256,
            symbols=dict(self.symbols),
            anti_roll_bars=tuple(bars),
        )

    def parameters(self, entries: list, names: dict[str, str]) -> list[ParameterSpec]:
        result = []
        for i, entry in enumerate(entries):
            where = f"parameters[{i}]"
            entry = self.table(entry, where, {"name", "kind"}, {"unit", "description", "range"})
            name = self.name(entry, where, names, "parameter")
            kind = self.string(entry, "kind", where)
            if kind is not None and kind not in PARAMETER_UNITS:
                self.problem(
                    where, f"kind {kind!r} is not one of {', '.join(PARAMETER_UNITS)}"
                )
                kind = None
            unit = self.string(entry, "unit", where)
            if kind is not None and unit is not None and unit != PARAMETER_UNITS[kind]:
                self.problem(
                    where, f"unit {unit!r} does not match kind {kind!r} (SI: {PARAMETER_UNITS[kind]})"
                )
            if name is None or kind is None:
                continue
            allowed = PARAMETER_RANGES[kind]
            value_range = self.string(entry, "range", where, allowed[0])
            if value_range is not None and value_range not in allowed:
                self.problem(where, f"range {value_range!r} is not allowed for a {kind} "
                                    f"(allowed: {', '.join(allowed)})")
                continue
            self.symbols[name] = sp.Symbol(name, positive=True)
            self.kinds[name] = kind
            self.ranges[name] = value_range or allowed[0]
            description = self.string(entry, "description", where, "") or ""
            result.append(ParameterSpec(name, kind, PARAMETER_UNITS[kind], description, value_range or allowed[0]))
        if not entries:
            self.problem("parameters", "at least one parameter is required")
        return result

    def coordinates(self, entries: list, names: dict[str, str]) -> list[CoordinateSpec]:
        result = []
        for i, entry in enumerate(entries):
            where = f"coordinates[{i}]"
            entry = self.table(entry, where, {"name", "kind"}, {"unit", "description"})
            name = self.name(entry, where, names, "coordinate")
            kind = self.string(entry, "kind", where)
            if kind is not None and kind not in _COORDINATE_UNITS:
                self.problem(where, f"kind {kind!r} is not 'translation' or 'rotation'")
                kind = None
            unit = self.string(entry, "unit", where)
            if kind is not None and unit is not None and unit != _COORDINATE_UNITS[kind]:
                self.problem(where, f"unit {unit!r} does not match kind {kind!r}")
            if name is None or kind is None:
                continue
            description = self.string(entry, "description", where, "") or ""
            result.append(CoordinateSpec(name, kind, _COORDINATE_UNITS[kind], description))
        if not entries:
            self.problem("coordinates", "at least one coordinate is required")
        return result

    def signals(self, entries: list, names: dict[str, str], group: str, unit: str) -> list[SignalSpec]:
        result = []
        for i, entry in enumerate(entries):
            where = f"{group}[{i}]"
            entry = self.table(entry, where, {"name"}, {"unit", "description"})
            name = self.name(entry, where, names, group)
            given = self.string(entry, "unit", where)
            if given is not None and given != unit:
                self.problem(where, f"unit must be {unit!r}, got {given!r}")
            if name is not None:
                result.append(SignalSpec(name, unit, self.string(entry, "description", where, "") or ""))
        return result

    def bodies(self, entries: list, coordinates: list[CoordinateSpec]) -> dict[str, BodySpec]:
        coordinate_kind = {c.name: c.kind for c in coordinates}
        used_by: dict[str, str] = {}
        bodies: dict[str, BodySpec] = {}
        seen: dict[str, str] = {}
        for i, entry in enumerate(entries):
            where = f"bodies[{i}]"
            entry = self.table(
                entry,
                where,
                {"name", "mass", "heave"},
                {"description", "roll", "pitch", "roll_inertia", "pitch_inertia", "points"},
            )
            name = self.name(entry, where, seen, "body")
            if name is not None:
                where = f"bodies[{i}] ({name})"
            mass = None
            if "mass" in entry:
                mass = self.expression(entry["mass"], f"{where}.mass", ("mass",))
                self.positive(mass, f"{where}.mass")
            dofs: dict[str, str | None] = {}
            for dof, kind in (("heave", "translation"), ("roll", "rotation"), ("pitch", "rotation")):
                coord = self.string(entry, dof, where)
                dofs[dof] = coord
                if coord is None:
                    continue
                if coord not in coordinate_kind:
                    self.problem(where, f"{dof} coordinate {coord!r} is not declared in [[coordinates]]")
                elif coordinate_kind[coord] != kind:
                    self.problem(where, f"{dof} coordinate {coord!r} must be a {kind}")
                elif coord in used_by:
                    self.problem(where, f"coordinate {coord!r} is already the {used_by[coord]}")
                else:
                    used_by[coord] = f"{dof} of body {name}"
            inertias: dict[str, sp.Expr | None] = {}
            for dof in ("roll", "pitch"):
                key = f"{dof}_inertia"
                if dofs[dof] is not None and key not in entry:
                    self.problem(where, f"has a {dof} coordinate but no {key!r}")
                if dofs[dof] is None and key in entry:
                    self.problem(where, f"{key!r} given but the body has no {dof} coordinate")
                inertias[key] = None
                if key in entry:
                    inertias[key] = self.expression(entry[key], f"{where}.{key}", ("inertia",))
                    self.positive(inertias[key], f"{where}.{key}")
            points = self.points(entry.get("points", []), where)
            if name is not None and mass is not None and dofs["heave"] is not None:
                bodies[name] = BodySpec(
                    name=name,
                    description=self.string(entry, "description", where, "") or "",
                    mass=mass,
                    heave=dofs["heave"],
                    roll=dofs["roll"],
                    pitch=dofs["pitch"],
                    roll_inertia=inertias["roll_inertia"],
                    pitch_inertia=inertias["pitch_inertia"],
                    points=tuple(points),
                )
        for coord in coordinate_kind:
            if coord not in used_by:
                self.problem("coordinates", f"coordinate {coord!r} is not a degree of freedom of any body")
        if not entries:
            self.problem("bodies", "at least one body is required")
        return bodies

    def points(self, entries: Any, where: str) -> list[PointSpec]:
        if not isinstance(entries, list):
            self.problem(where, f"'points' must be an array of tables, got {type(entries).__name__}")
            return []
        result = []
        seen: dict[str, str] = {}
        for j, entry in enumerate(entries):
            pwhere = f"{where}.points[{j}]"
            entry = self.table(entry, pwhere, {"name"}, {"x", "y", "z", "description"})
            name = self.name(entry, pwhere, seen, "point")
            offsets = [
                self.expression(entry.get(axis, 0), f"{pwhere}.{axis}", ("length",))
                for axis in ("x", "y", "z")
            ]
            if name is not None and None not in offsets:
                result.append(PointSpec(name, *offsets))
        return result

    def reference(self, text: Any, where: str, bodies: dict[str, BodySpec],
                  roads: list[SignalSpec]) -> PointRef | None:
        if not isinstance(text, str):
            self.problem(where, f"expected a point reference string, got {type(text).__name__}")
            return None
        head, _, tail = text.partition(".")
        if head == "road":
            if tail not in {r.name for r in roads}:
                self.problem(where, f"road input {tail!r} is not declared in [[road_inputs]]")
                return None
            return PointRef(None, None, tail)
        body = bodies.get(head)
        if body is None:
            self.problem(where, f"{text!r} names no body (write 'body', 'body.point' or 'road.<input>')")
            return None
        if tail and tail not in {p.name for p in body.points}:
            self.problem(where, f"body {head!r} has no point {tail!r}")
            return None
        return PointRef(head, tail or None, None)

    def elements(self, entries: list, bodies: dict[str, BodySpec], inputs: list[SignalSpec],
                 roads: list[SignalSpec]) -> list[ElementSpec]:
        result = []
        seen: dict[str, str] = {}
        forces: dict[str, str] = {}
        input_names = {s.name for s in inputs}
        for i, entry in enumerate(entries):
            where = f"elements[{i}]"
            before = len(self.problems)
            entry = self.table(
                entry, where, {"name", "upper", "lower"},
                {"role", "stiffness", "damping", "force", "description", "spring_ratio", "damper_ratio"}
            )
            name = self.name(entry, where, seen, "element")
            before += name in self.refused  # a reserved name is reported, and the element kept for the checks
            if name is not None:
                where = f"elements[{i}] ({name})"
                self.element_names.add(name)
            role = self.string(entry, "role", where, "other")
            if role is not None and role not in ELEMENT_ROLES:
                self.problem(where, f"role {role!r} is not one of {', '.join(ELEMENT_ROLES)}")
            upper = self.reference(entry.get("upper"), f"{where}.upper", bodies, roads) if "upper" in entry else None
            lower = self.reference(entry.get("lower"), f"{where}.lower", bodies, roads) if "lower" in entry else None
            if upper is not None and lower is not None:
                if upper.road is not None:
                    self.problem(where, "the road can only be the lower end of an element")
                if upper.body is not None and upper.body == lower.body:
                    self.problem(where, f"both ends are on body {upper.body!r}")
            stiffness = damping = None
            if "stiffness" in entry:
                stiffness = self.expression(entry["stiffness"], f"{where}.stiffness", ("stiffness",))
                self.positive(stiffness, f"{where}.stiffness")
            if "damping" in entry:
                damping = self.expression(entry["damping"], f"{where}.damping", ("damping",))
                self.positive(damping, f"{where}.damping", allow_zero=True)
            ratios = {}
            for key, needs in (("spring_ratio", "stiffness"), ("damper_ratio", "damping")):
                ratios[key] = None
                if key not in entry:
                    continue
                if needs not in entry:
                    self.problem(where, f"{key!r} given but the element has no {needs!r}")
                ratios[key] = self.expression(entry[key], f"{where}.{key}", ("ratio",))
                self.positive(ratios[key], f"{where}.{key}")
            force = self.string(entry, "force", where)
            if force is not None:
                if force not in input_names:
                    self.problem(where, f"force {force!r} is not declared in [[inputs]]")
                elif force in forces:
                    self.problem(where, f"input {force!r} already drives element {forces[force]}")
                else:
                    forces[force] = name or where
            if not ({"stiffness", "damping", "force"} & entry.keys()):
                self.problem(where, "needs at least one of 'stiffness', 'damping', 'force'")
            if len(self.problems) > before:
                continue
            result.append(ElementSpec(name, role, upper, lower, stiffness, damping, force,
                                      ratios["spring_ratio"], ratios["damper_ratio"]))
        for signal in inputs:
            if signal.name not in forces:
                self.problem("inputs", f"input {signal.name!r} drives no element")
        if not entries:
            self.problem("elements", "at least one element is required")
        return result

    def anti_roll_bars(self, entries: list, bodies: dict[str, BodySpec],
                       elements: list[ElementSpec]) -> list[AntiRollBarSpec]:
        by_name = {e.name: e for e in elements}
        seen: dict[str, str] = {e.name: "an element" for e in elements}
        result = []
        for i, entry in enumerate(entries):
            where = f"anti_roll_bars[{i}]"
            before = len(self.problems)
            entry = self.table(entry, where, {"name", "left", "right", "stiffness"}, {"description"})
            name = self.name(entry, where, seen, "anti-roll bar")
            before += name in self.refused
            if name is not None:
                where = f"anti_roll_bars[{i}] ({name})"
            ends = {}
            for side in ("left", "right"):
                element_name = self.string(entry, side, where)
                if element_name is None:
                    continue
                element = by_name.get(element_name)
                if element is None:
                    if element_name not in self.element_names:  # else: its own problem is reported
                        self.problem(where, f"{side} {element_name!r} is not an element "
                                            f"(elements: {', '.join(sorted(self.element_names))})")
                    continue
                # The end at a named point is the body side; +1 where it is the upper end (the extension is
                # then the body-side deflection), -1 where the element is written the other way up.
                mounts = [(ref, sign) for ref, sign in ((element.upper, 1), (element.lower, -1))
                          if ref.point is not None]
                if not mounts:
                    self.problem(where, f"{side} element {element_name!r} has no end at a named body point, so "
                                        "it has no lateral position for the bar's lever arm")
                    continue
                ends[side] = (element_name, mounts)
            stiffness = None
            if "stiffness" in entry:
                stiffness = self.expression(entry["stiffness"], f"{where}.stiffness", ("torsion_stiffness",))
                self.positive(stiffness, f"{where}.stiffness", allow_zero=True)
                if stiffness is not None:
                    self.bar_stiffness.append(stiffness)
            if {"left", "right"} <= entry.keys() and entry["left"] == entry["right"]:
                self.problem(where, "left and right are the same element")
            elif len(ends) == 2:
                pairs = [(a, b) for a in ends["left"][1] for b in ends["right"][1] if a[0].body == b[0].body]
                if len(pairs) != 1:
                    shown = {side: " or ".join(str(ref) for ref, _ in ends[side][1]) for side in ends}
                    reason = "are on different bodies" if not pairs else "could be on either end of an element"
                    self.problem(where, f"the bar's body points, {shown['left']} (left) and {shown['right']} "
                                        f"(right), {reason}: a bar is mounted on one body, its two ends at "
                                        "one named point of that body each")
                    continue
                (left_ref, left_sign), (right_ref, right_sign) = pairs[0]
                body_points = {p.name: p for p in bodies[left_ref.body].points}
                left_point, right_point = body_points[left_ref.point], body_points[right_ref.point]
                if sp.simplify(left_point.x - right_point.x) != 0:
                    self.problem(where, f"its ends {left_ref} (x = {left_point.x}) and {right_ref} "
                                        f"(x = {right_point.x}) are not on one axle: a bar ties the left and right "
                                        "corners at the same x")
                    continue
                track = sp.expand(left_point.y - right_point.y)
                weak = sorted(str(s) for s in track.free_symbols if self.ranges.get(str(s)) != "positive")
                if not track.is_positive:
                    self.problem(where, f"the track, y(left) - y(right) = {track}, must be positive for all "
                                        "positive parameter values: left must lie to the left (y up) of right")
                elif weak:  # the bar's rate is k_bar/t²: no builder may divide by a track that can vanish
                    self.problem(where, f"the track {track} divides the bar's stiffness, and {', '.join(weak)} "
                                        "may be zero or negative (declare range = \"positive\")")
            if len(self.problems) > before or name is None or stiffness is None or len(ends) != 2:
                continue
            result.append(AntiRollBarSpec(name, ends["left"][0], ends["right"][0], stiffness, track,
                                          self.string(entry, "description", where, "") or "",
                                          left_sign, right_sign))
        return result

    def derived_names(self, parameters, coordinates, inputs, roads, elements) -> None:
        """The generated module names signals after the spec's names (``z_s_dot``,
        ``tyre_load`` …): none may repeat a declared name or another derived one."""
        declared = {x.name: "parameter" for x in parameters}
        declared |= {x.name: "coordinate" for x in coordinates}
        declared |= {x.name: "input" for x in inputs} | {x.name: "road input" for x in roads}
        derived: dict[str, str] = {}
        for c in coordinates:
            derived[f"{c.name}_dot"] = f"the rate of coordinate {c.name}"
            derived[f"{c.name}_ddot"] = f"the acceleration of coordinate {c.name}"
        for r in roads:
            derived[f"{r.name}_dot"] = f"the rate of road input {r.name}"
        for u in inputs:
            derived[f"{u.name}_force"] = f"the force output of input {u.name}"
        for e in elements:
            suffixes = {"suspension": ("travel",), "tyre": ("deflection", "load")}.get(e.role, ())
            for suffix in suffixes:
                name = f"{e.name}_{suffix}"
                if name in derived:
                    self.problem(f"element {e.name}", f"its output {name!r} is already {derived[name]}")
                derived[name] = f"the {suffix} output of element {e.name}"
        for name, what in derived.items():
            if name in declared:
                self.problem(f"{declared[name]} {name}", f"the name is taken by {what}; rename it")

    def usage(self, parameters, bodies, elements, inputs, roads, bars=()) -> None:
        used: set[str] = set()
        exprs = list(self.bar_stiffness)
        for body in bodies.values():
            exprs += [body.mass, body.roll_inertia, body.pitch_inertia]
            exprs += [c for p in body.points for c in (p.x, p.y, p.z)]
        for element in elements:
            exprs += [element.stiffness, element.damping, element.spring_ratio, element.damper_ratio]
        for expr in exprs:
            if expr is not None:
                used |= {str(s) for s in expr.free_symbols}
        # Point offsets only matter where an element attaches; an unused
        # point's length still counts as "used" here, which is harmless.
        for p in parameters:
            if p.name not in used:
                self.problem(f"parameter {p.name}", "declared but never used")
        road_used = {str(e.lower) for e in elements} | {str(e.upper) for e in elements}
        for r in roads:
            if f"road.{r.name}" not in road_used:
                self.problem(f"road input {r.name}", "drives no element")
        # Every body must hang from the road through springs; otherwise K is
        # singular and there is no static equilibrium to linearise about.
        grounded = {"road"}
        springs = [(e.upper.body, e.lower.body or "road") for e in elements if e.stiffness is not None]
        grew = True
        while grew:
            grew = False
            for a, b in springs:
                if (a in grounded) != (b in grounded):
                    grounded |= {a, b}
                    grew = True
        for body in bodies:
            if body not in grounded:
                self.problem(
                    f"body {body}",
                    "is not connected to the road through springs (it would float free)",
                )
