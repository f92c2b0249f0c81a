"""Parameter sets: values with units and provenance, validation, and the rules
that derive every model's set from the 8-DOF car.

A :class:`ParameterSet` is a read-only mapping name → float (SI units) that
generated builders accept directly, carrying each value's unit and source.
The default car (``data/passenger_car.toml``) is an 8-DOF set; the other
models' sets follow from it by :func:`derive_set`:

* ``full7``, ``seat="drop"``: the seat and driver are removed (the body is
  the 8-DOF body without them);
* ``full7``, ``seat="lump"``: the seat and driver are fixed rigidly to the
  body: mass m5 + m8, centre of mass moved to x_c = −m8·L4/(m5 + m8), axle
  distances measured from it, roll and pitch inertias about it by the
  parallel-axis theorem (m6 + μL3², m7 + μL4², μ = m5·m8/(m5 + m8)). The
  lateral shift y_c = m8·L3/(m5 + m8) (2 cm for the default car) and the
  product of inertia μ·L3·L4 have no place in the symmetric 7-DOF model and
  are left out; with L3 = 0 the lumping is exact;
* ``half5`` / ``half4``: the driver's side (the side of the seat, left if
  L3 ≥ 0): its front and rear corners, half the body mass and half the pitch
  inertia, the whole seat (half5); half4 takes the 7-DOF body by ``seat``;
* ``pitch2``: the whole (7-DOF) body on front and rear axle springs, each the
  two sides' suspension springs in series with their tyres; damping scaled by
  (k_t/(k_t + k_s))², the share of the wheel-to-body motion the suspension
  sees at body frequencies;
* ``quarter2``: the front corner of the driver's side with its static share
  of the body mass, m_s = (m5/2)·L2/(L1 + L2).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType, ModuleType

import numpy as np

from fullcar.errors import InputError, ParameterError
from fullcar.validation import choice, read_toml

__all__ = [
    "Parameter",
    "ParameterSet",
    "load_parameter_set",
    "default_car",
    "default_parameters",
    "derive_set",
    "validate",
    "parameters_from_file",
    "SEAT_RULES",
]

SEAT_RULES = ("drop", "lump")
_POSITIVE_UNITS = {"kg": "a mass", "kg*m^2": "an inertia", "N/m": "a stiffness"}


@dataclass(frozen=True)
class Parameter:
    """One value: ``value`` in ``unit`` (SI), with where it comes from."""

    name: str
    value: float
    unit: str
    source: str


class ParameterSet(Mapping):
    """Read-only mapping name → value (SI units) for one model, with units and sources.

    Parameters
    ----------
    model : str
        The generated model the set is for.
    entries : iterable of Parameter
    name, description : str
    checks : mapping of str to Parameter
        Consistency data (e.g. ``wheelbase``) that :func:`validate` compares
        with the model's geometry.
    """

    def __init__(self, model: str, entries, name: str = "", description: str = "", checks=None):
        self.model = model
        self.name = name
        self.description = description
        self._entries = {p.name: p for p in entries}
        self.checks = MappingProxyType(dict(checks or {}))

    def __getitem__(self, key: str) -> float:
        return self._entries[key].value

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"ParameterSet(model={self.model!r}, name={self.name!r}, {len(self)} values)"

    def entry(self, name: str) -> Parameter:
        """The :class:`Parameter` (value, unit, source) of ``name``."""
        return self._entries[name]

    def entries(self) -> list[Parameter]:
        return list(self._entries.values())

    def with_values(self, values: Mapping[str, float] | None = None, **more: float) -> "ParameterSet":
        """A copy with single values overridden (source "override"); names must already exist."""
        if values is not None and not isinstance(values, Mapping):
            raise ParameterError(self.name or self.model,
                                 [f"values: expected a mapping of name to number, got {type(values).__name__}"])
        changes = dict(values or {}) | more
        problems = [f"{k!r}: unknown parameter of {self.model} (known: {', '.join(self._entries)})"
                    for k in changes if k not in self._entries]
        numbers = {}
        for name, value in changes.items():
            if name in self._entries:
                number, problem = _as_number(name, value)
                if problem:
                    problems.append(problem)
                numbers[name] = number
        if problems:
            raise ParameterError(self.name or self.model, problems)
        entries = [Parameter(p.name, numbers[p.name], p.unit, "override") if p.name in changes else p
                   for p in self._entries.values()]
        return ParameterSet(self.model, entries, self.name, self.description, self.checks)

    def to_dict(self) -> dict[str, float]:
        return {k: p.value for k, p in self._entries.items()}


def _as_number(name: str, value: object, type_message: str = "expected a number") -> tuple[float | None, str | None]:
    """``value`` as a float and None, or None and the problem: not a real number,
    beyond the float range (a 300-digit integer), not finite, or subnormal
    (nonzero below 2.2e-308, where 1/x and x·y lose every digit)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return None, f"{name}: {type_message}, got {type(value).__name__} {value!r}"[:300]
    try:
        number = float(value)
    except OverflowError:
        return None, f"{name}: {str(value)[:12]}... ({len(str(abs(value)))} digits) is beyond the float range (±1.8e308)"
    if not math.isfinite(number):
        return None, f"{name}: not finite ({number})"
    if number != 0 and abs(number) < sys.float_info.min:
        return None, (f"{name}: {number:g} is below {sys.float_info.min:.3g}, the smallest normal double: "
                      "too small to compute with (check the unit)")
    return number, None


def _table(data: dict, key: str, problems: list[str]) -> dict:
    """``data[key]`` when it is a TOML table (or absent: empty); anything else is a problem."""
    value = data.get(key, {})
    if isinstance(value, dict):
        return value
    problems.append(f"{key}: expected a table [{key}], got {type(value).__name__} {value!r}"[:300])
    return {}


def _read_entry(name: str, raw: object, where: str, problems: list[str]) -> Parameter | None:
    if not isinstance(raw, dict) or {"value", "unit", "source"} - raw.keys():
        problems.append(f"{where}.{name}: needs value, unit and source")
        return None
    value, problem = _as_number(f"{where}.{name}", raw["value"], "value must be a number")
    if problem:
        problems.append(problem)
        return None
    for key in ("unit", "source"):
        if not isinstance(raw[key], str):
            problems.append(f"{where}.{name}.{key}: expected a string, got {type(raw[key]).__name__}")
            return None
    return Parameter(name, value, raw["unit"], raw["source"])


def load_parameter_set(path: str | Path | None = None, text: str | None = None) -> ParameterSet:
    """Read a parameter-set TOML file (``[set]``, ``[values.<name>]``, optional ``[check.<name>]``).

    The set is validated against its model; every problem is reported at once.
    """
    source = str(path) if path is not None else "<text>"
    data = read_toml(path, ParameterError, text)
    problems: list[str] = []
    meta = _table(data, "set", problems)
    model = meta.get("model")
    if not isinstance(model, str):
        problems.insert(0, "[set] needs model = \"<generated model name>\"")
        raise ParameterError(source, problems)
    entries = [e for n, raw in _table(data, "values", problems).items()
               if (e := _read_entry(n, raw, "values", problems))]
    checks = {n: e for n, raw in _table(data, "check", problems).items()
              if (e := _read_entry(n, raw, "check", problems))}
    for key in sorted(set(data) - {"set", "values", "check"}):
        problems.append(f"unknown table [{key}] (allowed: set, values, check)")
    if problems:
        raise ParameterError(source, problems)
    result = ParameterSet(model, entries, str(meta.get("name", "")), str(meta.get("description", "")), checks)
    validate(result, source=source)
    return result


def parameters_from_file(path: str | Path, model: str, seat: str = "drop") -> ParameterSet:
    """The parameters for ``model`` that a file gives.

    The file is either a parameter set (with a ``[set]`` table; a ``full8``
    set is carried to other models by :func:`derive_set`) or plain
    ``name = value`` overrides (SI units) of the default car's set for ``model``.
    """
    data = read_toml(path, ParameterError)
    if "set" in data:
        params = load_parameter_set(path)
        choice("seat", seat, SEAT_RULES)
        return params if params.model == model else derive_set(params, model, seat)
    problems = []
    values = {}
    for name, value in data.items():
        number, problem = _as_number(name, value)
        if problem:
            problems.append(problem)
        else:
            values[name] = number
    if problems:
        raise ParameterError(str(path), problems)
    params = default_parameters(model, seat).with_values(values)
    validate(params, source=str(path))
    return params


def default_car() -> ParameterSet:
    """The default passenger car, an 8-DOF (``full8``) set."""
    text = resources.files("fullcar").joinpath("data/passenger_car.toml").read_text(encoding="utf-8")
    return load_parameter_set(text=text)


def default_parameters(model: str, seat: str = "drop") -> ParameterSet:
    """The default car's set for ``model``, by the rules of :func:`derive_set`."""
    return derive_set(default_car(), model, seat)


def _module(model: str) -> ModuleType:
    from fullcar.generated import MODELS, load

    if model not in MODELS:
        raise InputError(f"model: must be one of {', '.join(MODELS)}, got {model!r}")
    return load(model)


def validate(params: Mapping[str, float], model: str | None = None, checks: Mapping | None = None,
             source: str | None = None) -> None:
    """Check a parameter mapping against its model; raise one :class:`ParameterError` listing every problem.

    Rules: every required name present and no unknown name; values finite;
    masses, inertias and stiffnesses > 0; dampings ≥ 0; the body's centre of
    mass and every named body point (e.g. the seat mount) within the footprint
    of the road contacts; and, for a set with checks, the wheelbase (front-most
    to rear-most contact) equal to ``check.wheelbase``.
    """
    model = model or getattr(params, "model", None)
    if model is None:
        raise InputError("model: give the model the parameters are for")
    module = _module(model)
    checks = checks if checks is not None else getattr(params, "checks", {})
    where = source or getattr(params, "name", "") or model
    problems = []
    for name in module.PARAMETERS:
        if name not in params:
            problems.append(f"{name}: missing ({module.DESCRIPTIONS[name]}, {module.UNITS[name]})")
    for name in params:
        if name not in module.PARAMETERS:
            problems.append(f"{name!r}: unknown parameter of {model} (expected: {', '.join(module.PARAMETERS)})")
    for name in module.PARAMETERS:
        if name not in params:
            continue
        value, unit = params[name], module.UNITS[name]
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
            problems.append(f"{name} = {value!r}: must be a number ({unit})")
            continue
        if isinstance(params, ParameterSet) and params.entry(name).unit != unit:
            problems.append(f"{name}: unit {params.entry(name).unit!r} given, the model uses {unit!r}")
        try:
            finite_value = math.isfinite(value)
        except OverflowError:  # an int beyond the float range
            problems.append(f"{name}: a {len(str(abs(int(value))))}-digit integer is beyond the float range (±1.8e308)")
            continue
        if not finite_value:
            problems.append(f"{name} = {value}: must be finite")
        elif unit in _POSITIVE_UNITS and value <= 0:
            problems.append(f"{name} = {value} {unit}: {_POSITIVE_UNITS[unit]} must be > 0")
        elif unit == "N*s/m" and value < 0:
            problems.append(f"{name} = {value} {unit}: a damping must be >= 0")
    if not problems:
        problems += _geometry_problems(module, params, checks)
    if problems:
        raise ParameterError(where, problems)


def _geometry_problems(module: ModuleType, params: Mapping[str, float], checks: Mapping) -> list[str]:
    problems = []
    contacts = module.road_input_positions(params)
    x, y = contacts[:, 0], contacts[:, 1]
    has = set(module.MODE_NAMES.values())
    if "pitch" in has and not (x.min() < 0 < x.max()):
        problems.append(f"geometry: the centre of mass must lie between the axles; contacts at x = {sorted(set(x.tolist()))} m")
    if "roll" in has and not (y.min() < 0 < y.max()):
        problems.append(f"geometry: the centre of mass must lie between the tracks; contacts at y = {sorted(set(y.tolist()))} m")
    for name, (px, py, _) in zip(module.POINTS, module.point_positions(params)):
        inside = x.min() - 1e-12 <= px <= x.max() + 1e-12 and y.min() - 1e-12 <= py <= y.max() + 1e-12
        if not inside:
            problems.append(f"geometry: point {name} at (x, y) = ({px:g}, {py:g}) m lies outside the footprint "
                            f"x in [{x.min():g}, {x.max():g}], y in [{y.min():g}, {y.max():g}] m")
    if "wheelbase" in checks:
        wheelbase = checks["wheelbase"].value if isinstance(checks["wheelbase"], Parameter) else checks["wheelbase"]
        if not math.isclose(x.max() - x.min(), wheelbase, rel_tol=1e-6, abs_tol=1e-6):
            problems.append(f"geometry: wheelbase from the axle distances is {x.max() - x.min():g} m, "
                            f"the set states {wheelbase:g} m")
    return problems


def _p(name: str, value: float, unit: str, source: str) -> Parameter:
    return Parameter(name, float(value), unit, source)


def derive_set(car: ParameterSet, model: str, seat: str = "drop") -> ParameterSet:
    """The set for ``model`` that follows from an 8-DOF set by the module's rules.

    ``seat`` ("drop" or "lump") says what the seatless models do with the seat.
    """
    choice("seat", seat, SEAT_RULES)
    if car.model != "full8":
        raise InputError(f"car: derive_set needs a full8 set, got one for {car.model!r}")
    if model == "full8":
        return car
    v = car.to_dict()
    unit = {p.name: p.unit for p in car.entries()}
    src = {p.name: p.source for p in car.entries()}
    name = f"{car.name} ({model}{', seat ' + seat if model in ('full7', 'half4', 'pitch2', 'quarter2') else ''})"
    seven = _seven(v, unit, src, seat)
    s7 = {p.name: p for p in seven}
    if model == "full7":
        entries = seven
    elif model in ("half4", "half5"):
        body = s7 if model == "half4" else {p.name: p for p in car.entries()}
        left = v["L3"] >= 0
        f, r = (1, 3) if left else (2, 4)  # wheel numbers of the driver's side
        side = "left" if left else "right"
        entries = [
            _p("m_f", v[f"m{f}"], "kg", f"m{f}, {side} front unsprung mass"),
            _p("m_r", v[f"m{r}"], "kg", f"m{r}, {side} rear unsprung mass"),
            _p("m_b", body["m5"].value / 2, "kg", "half of the body mass m5" + (" (7-DOF, seat " + seat + ")" if model == "half4" else "")),
            _p("I_p", body["m7"].value / 2, "kg*m^2", "half of the pitch inertia m7"),
            _p("k_tf", v[f"k{2 * f - 1}"], "N/m", f"k{2 * f - 1}"), _p("k_f", v[f"k{2 * f}"], "N/m", f"k{2 * f}"),
            _p("k_tr", v[f"k{2 * r - 1}"], "N/m", f"k{2 * r - 1}"), _p("k_r", v[f"k{2 * r}"], "N/m", f"k{2 * r}"),
            _p("c_tf", v[f"c{2 * f - 1}"], "N*s/m", f"c{2 * f - 1}"), _p("c_f", v[f"c{2 * f}"], "N*s/m", f"c{2 * f}"),
            _p("c_tr", v[f"c{2 * r - 1}"], "N*s/m", f"c{2 * r - 1}"), _p("c_r", v[f"c{2 * r}"], "N*s/m", f"c{2 * r}"),
            _p("a", body["L1"].value, "m", "L1"), _p("b", body["L2"].value, "m", "L2"),
        ]
        if model == "half5":
            entries += [_p("m_s", v["m8"], "kg", "m8, the whole seat"), _p("k_s", v["k9"], "N/m", "k9"),
                        _p("c_s", v["c9"], "N*s/m", "c9"), _p("l_s", v["L4"], "m", "L4")]
    elif model == "pitch2":
        def axle(tyre: str, spring: str) -> tuple[float, float]:
            kt, ks = v[tyre], v[spring]
            return kt * ks / (kt + ks), (kt / (kt + ks)) ** 2

        (kf1, sf1), (kf2, sf2) = axle("k1", "k2"), axle("k3", "k4")
        (kr1, sr1), (kr2, sr2) = axle("k5", "k6"), axle("k7", "k8")
        entries = [
            _p("m", s7["m5"].value, "kg", "m5 of the 7-DOF body"), _p("I_p", s7["m7"].value, "kg*m^2", "m7 of the 7-DOF body"),
            _p("k_f", kf1 + kf2, "N/m", "front springs k2, k4 each in series with its tyre k1, k3"),
            _p("k_r", kr1 + kr2, "N/m", "rear springs k6, k8 each in series with its tyre k5, k7"),
            _p("c_f", v["c2"] * sf1 + v["c4"] * sf2, "N*s/m", "c2, c4 scaled by (k_t/(k_t + k_s))^2"),
            _p("c_r", v["c6"] * sr1 + v["c8"] * sr2, "N*s/m", "c6, c8 scaled by (k_t/(k_t + k_s))^2"),
            _p("a", s7["L1"].value, "m", "L1 of the 7-DOF body"), _p("b", s7["L2"].value, "m", "L2 of the 7-DOF body"),
        ]
    elif model == "quarter2":
        f = 1 if v["L3"] >= 0 else 2
        L1, L2 = s7["L1"].value, s7["L2"].value
        entries = [
            _p("m_s", s7["m5"].value / 2 * L2 / (L1 + L2), "kg", "static share of one front corner: (m5/2)·L2/(L1 + L2)"),
            _p("m_u", v[f"m{f}"], "kg", f"m{f}"), _p("k_s", v[f"k{2 * f}"], "N/m", f"k{2 * f}"),
            _p("c_s", v[f"c{2 * f}"], "N*s/m", f"c{2 * f}"), _p("k_t", v[f"k{2 * f - 1}"], "N/m", f"k{2 * f - 1}"),
            _p("c_t", v[f"c{2 * f - 1}"], "N*s/m", f"c{2 * f - 1}"),
        ]
    else:
        _module(model)  # raises for an unknown model name
        raise InputError(f"model: no rule derives a {model!r} set from a full8 set")
    checks = dict(car.checks) if model != "quarter2" else {}
    result = ParameterSet(model, entries, name, car.description, checks)
    validate(result)
    return result


def _seven(v: dict, unit: dict, src: dict, seat: str) -> list[Parameter]:
    keep = [n for n in v if n not in ("m8", "k9", "c9", "L3", "L4")]
    entries = {n: Parameter(n, v[n], unit[n], src[n]) for n in keep}
    if seat == "lump":
        total = v["m5"] + v["m8"]
        mu = v["m5"] * v["m8"] / total
        shift = v["m8"] * v["L4"] / total  # the centre of mass moves this far rearward
        entries["m5"] = _p("m5", total, "kg", "m5 + m8: seat and driver fixed to the body")
        entries["m6"] = _p("m6", v["m6"] + mu * v["L3"] ** 2, "kg*m^2", "m6 + μ·L3², μ = m5·m8/(m5 + m8)")
        entries["m7"] = _p("m7", v["m7"] + mu * v["L4"] ** 2, "kg*m^2", "m7 + μ·L4², μ = m5·m8/(m5 + m8)")
        entries["L1"] = _p("L1", v["L1"] + shift, "m", "L1 + m8·L4/(m5 + m8), from the combined centre of mass")
        entries["L2"] = _p("L2", v["L2"] - shift, "m", "L2 − m8·L4/(m5 + m8), from the combined centre of mass")
    return list(entries.values())
