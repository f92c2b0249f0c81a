"""Parameter sets: values with units and provenance, validation, and the rules
that derive every model's set from a full car's.

A :class:`ParameterSet` is a read-only mapping name → float (SI units) that
generated builders accept directly, carrying each value's unit and source.
The default car (``data/passenger_car.toml``) is an 8-DOF set; the other
models' sets follow from it by :func:`derive_set`, whose rules
(:mod:`fullcar.set_rules`) read the models' structure from their generated
metadata, so that they serve a user's model as they serve the shipped ones:

* a seatless model drops the seat and driver (``seat="drop"``) or fixes them
  rigidly to the body (``"lump"``: mass m5 + m8, centre of mass moved to
  x_c = −m8·L4/(m5 + m8), axle distances measured from it, roll and pitch
  inertias about it by the parallel-axis theorem, m6 + μL3², m7 + μL4²,
  μ = m5·m8/(m5 + m8)). The lateral shift y_c = m8·L3/(m5 + m8) (2 cm for
  the default car) and the product of inertia μ·L3·L4 have no place in the
  symmetric 7-DOF model and are left out; with L3 = 0 the lumping is exact;
* a half car (a body with pitch but no roll) takes the driver's side (the
  side of the seat, left if L3 ≥ 0): its front and rear corners, half the
  body mass and half the pitch inertia, and the whole seat if it has one;
* a pitch-plane body on axle springs without wheels (``pitch2``) takes the
  whole body on front and rear axle springs, each the two sides' suspension
  springs in series with their tyres; damping scaled by (k_t/(k_t + k_s))²,
  the share of the wheel-to-body motion the suspension sees at body
  frequencies;
* a quarter car (a body with neither) takes the front corner of the driver's
  side with its static share of the body mass, m_s = (m5/2)·L2/(L1 + L2).
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType, ModuleType

import numpy as np

from fullcar.errors import InputError
from fullcar.files import read_toml
from fullcar.validation import PARAMETER_PROBLEMS, choice, range_problem

__all__ = [
    "Parameter",
    "ParameterSet",
    "load_parameter_set",
    "default_car",
    "default_parameters",
    "derive_set",
    "parameter_template",
    "validate",
    "parameters_from_file",
    "SEAT_RULES",
]

SEAT_RULES = ("drop", "lump")


@dataclass(frozen=True)
class Parameter:
    """One value: ``value`` in ``unit`` (SI), with where it comes from.

    Parameters
    ----------
    name : str
        The model's parameter name (e.g. ``"k2"``).
    value : float
        The value, in ``unit``.
    unit : str
        Its SI unit as the model writes it (``"kg"``, ``"N/m"``, ``"N*s/m"``, ``"m"``).
    source : str
        Where the value comes from (a reference, a rule, or ``"override"``).

    Examples
    --------
    >>> from fullcar.parameters import default_car
    >>> k2 = default_car().entry("k2")
    >>> print(k2.name, k2.value, k2.unit)
    k2 17000.0 N/m
    """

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
        One :class:`Parameter` per model parameter, in SI units.
    name : str, optional
        The set's name (e.g. ``"passenger_car"``).
    description : str, optional
        One line on what the set describes.
    checks : mapping of str to Parameter, optional
        Consistency data (e.g. ``wheelbase``) that :func:`validate` compares
        with the model's geometry.

    Examples
    --------
    A set is a mapping that generated builders take as it is; ``with_values``
    copies it with values overridden:

    >>> from fullcar.generated import quarter2
    >>> from fullcar.parameters import default_parameters
    >>> params = default_parameters("quarter2")
    >>> softer = params.with_values(k_s=12e3)
    >>> print(params["k_s"], softer["k_s"], softer.entry("k_s").source)
    17000.0 12000.0 override
    >>> A, B, G = quarter2.state_space(softer)
    >>> print(A.shape, B.shape, G.shape)
    (4, 4) (4, 1) (4, 2)
    """

    def __init__(self, model: str, entries, name: str = "", description: str = "", checks=None):
        self.model = model
        self.name = name
        self.description = description
        self._entries = {p.name: p for p in entries}
        self.checks = MappingProxyType(dict(checks or {}))
        self._valid_for = None  # the module validate() accepted this (immutable) set for, if any

    def __getitem__(self, key: str) -> float:
        return self._entries[key].value

    def __contains__(self, key: object) -> bool:  # Mapping's goes through __getitem__ and an exception
        return key in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"ParameterSet(model={self.model!r}, name={self.name!r}, {len(self)} values)"

    def entry(self, name: str) -> Parameter:
        """The :class:`Parameter` (value, unit, source) of ``name``.

        Parameters
        ----------
        name : str
            The name of one of the set's parameters (a key of the set).

        Returns
        -------
        Parameter
            Its value, unit and source.
        """
        return self._entries[name]

    def entries(self) -> list[Parameter]:
        """Every :class:`Parameter` (value, unit, source), in the set's order.

        Returns
        -------
        list of Parameter
            One per value.
        """
        return list(self._entries.values())

    def with_values(self, values: Mapping[str, float] | None = None, **more: float) -> "ParameterSet":
        """A copy with single values overridden (source "override"); names must already exist.

        Parameters
        ----------
        values : mapping of str to float, optional
            Name → new value, SI units.
        **more : float
            More name → value overrides.

        Returns
        -------
        ParameterSet
            The new set; this one is unchanged.

        Raises
        ------
        InputError
            Listing every unknown name and non-numeric value.
        """
        if values is not None and not isinstance(values, Mapping):
            raise InputError.from_problems(self.name or self.model,
                                           [f"values: expected a mapping of name to number, got {type(values).__name__}"],
                                           PARAMETER_PROBLEMS)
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
            raise InputError.from_problems(self.name or self.model, problems, PARAMETER_PROBLEMS)
        entries = [Parameter(p.name, numbers[p.name], p.unit, "override") if p.name in changes else p
                   for p in self._entries.values()]
        # The checks are the stated geometry: a new length makes new geometry (the wheelbase follows L1 + L2).
        moved = any(self._entries[name].unit == "m" for name in changes)
        return ParameterSet(self.model, entries, self.name, self.description, {} if moved else self.checks)

    def to_dict(self) -> dict[str, float]:
        """A plain dict name → value (SI units), e.g. for a generated module's builders.

        Returns
        -------
        dict of str to float
            Every value, in the set's order.
        """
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
    r"""Read a parameter-set TOML file (``[set]``, ``[values.<name>]``, optional ``[check.<name>]``).

    The set is validated against its model; every problem is reported at once.

    Parameters
    ----------
    path : str or os.PathLike, optional
        The TOML file to read.
    text : str, optional
        The TOML text itself, instead of ``path``.

    Returns
    -------
    ParameterSet
        The set, for the model named by ``[set] model``.

    Raises
    ------
    InputError
        Listing every problem: missing tables or keys, unknown parameters,
        values out of range or against the geometry.

    Examples
    --------
    >>> from fullcar.parameters import load_parameter_set
    >>> rows = [f'[values.{n}]\nvalue = {v}\nunit = "{u}"\nsource = "test rig"'
    ...         for n, v, u in [("m_s", 400.0, "kg"), ("m_u", 40.0, "kg"), ("k_s", 2e4, "N/m"),
    ...                         ("c_s", 1500.0, "N*s/m"), ("k_t", 2e5, "N/m"), ("c_t", 0.0, "N*s/m")]]
    >>> params = load_parameter_set(text='[set]\nmodel = "quarter2"\nname = "rig"\n' + "\n".join(rows))
    >>> print(params.model, params.name, len(params), params["k_s"], params.entry("k_s").unit)
    quarter2 rig 6 20000.0 N/m
    """
    source = str(path) if path is not None else "<text>"
    data = read_toml(path, PARAMETER_PROBLEMS, text)
    problems: list[str] = []
    meta = _table(data, "set", problems)
    model = meta.get("model")
    if not isinstance(model, str):
        problems.insert(0, "[set] needs model = \"<generated model name>\"")
        raise InputError.from_problems(source, problems, PARAMETER_PROBLEMS)
    model = _module(model, source=f"{source}: [set] model").MODEL  # a data file never names code to import
    entries = [e for n, raw in _table(data, "values", problems).items()
               if (e := _read_entry(n, raw, "values", problems))]
    checks = {n: e for n, raw in _table(data, "check", problems).items()
              if (e := _read_entry(n, raw, "check", problems))}
    for key in sorted(set(data) - {"set", "values", "check", "limits"}):  # [limits]: fullcar.limits reads it
        problems.append(f"unknown table [{key}] (allowed: set, values, check, limits)")
    result = ParameterSet(model, entries, str(meta.get("name", "")), str(meta.get("description", "")), checks)
    try:
        validate(result, source=source)
    except InputError as exc:  # reported with the problems above, not after they are fixed
        given = set(_table(data, "values", []))
        problems += [p for p in exc.problems if not any(p.startswith(f"{n}: missing") for n in given)]
    if problems:
        lines = _lines(text if text is not None else Path(path).read_text(encoding="utf-8", errors="replace"))
        raise InputError.from_problems(source, [_at_line(p, lines) for p in problems], PARAMETER_PROBLEMS)
    return result


def parameters_from_file(path: str | Path, model: str, seat: str = "drop") -> ParameterSet:
    r"""The parameters for ``model`` that a file gives.

    The file is either a parameter set (with a ``[set]`` table; a ``full8``
    set is carried to other models by :func:`derive_set`) or plain
    ``name = value`` overrides (SI units) of the default car's set for ``model``.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file.
    model : str
        The model the parameters are for (a shipped or resolved model name).
    seat : {"drop", "lump"}, optional
        What a seatless ``model`` does with a full car's seat (see :func:`derive_set`).

    Returns
    -------
    ParameterSet
        The validated set for ``model``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from fullcar.parameters import parameters_from_file
    >>> path = Path(tempfile.mkdtemp()) / "stiffer.toml"
    >>> _ = path.write_text("k_s = 25000.0\n")
    >>> params = parameters_from_file(path, "quarter2")
    >>> print(params["k_s"], params.entry("k_s").source, params["m_u"])
    25000.0 override 35.0
    """
    data = read_toml(path, PARAMETER_PROBLEMS)
    if "set" in data:
        params = load_parameter_set(path)
        choice("seat", seat, SEAT_RULES)
        return params if params.model == model else derive_set(params, model, seat)
    return _overrides(path, data, model, seat)


def _overrides(path, data: dict, model, seat: str) -> ParameterSet:
    """The default car's set for ``model`` with a file's ``name = value`` lines; every problem at once.

    The default car's stated geometry (its wheelbase) is not a check here: the
    file's lengths make the geometry.
    """
    from fullcar.files import read_text

    base = default_parameters(model, seat)
    lines = _lines(read_text(path, what="parameter file"))
    problems, values = [], {}
    for name, value in data.items():
        if name == "limits" and isinstance(value, dict):  # fullcar.limits reads it
            continue
        if name not in base:
            problems.append(f"{name!r}: unknown parameter of {base.model} (known: {', '.join(base)})")
            continue
        number, problem = _as_number(name, value)
        if problem:
            problems.append(problem)
        else:
            values[name] = number
    params = base.with_values(values)
    params = ParameterSet(params.model, params.entries(), params.name, params.description, {})
    try:
        validate(params, source=str(path))
    except InputError as exc:
        problems += exc.problems
    if problems:
        raise InputError.from_problems(str(path), [_at_line(p, lines) for p in problems], PARAMETER_PROBLEMS)
    return params


def _lines(text: str) -> dict[str, int]:
    """Line number (1-based) of each ``name = ...`` and ``[values.name]`` in a TOML text."""
    import re

    found: dict[str, int] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        match = re.match(r"\s*(?:\[(?:values|check)\.([A-Za-z_][A-Za-z0-9_]*)\]|([A-Za-z_][A-Za-z0-9_]*)\s*=)", line)
        if match:
            found.setdefault(match.group(1) or match.group(2), number)
    return found


def _at_line(problem: str, lines: dict[str, int]) -> str:
    """``problem`` prefixed by the line of the name it starts with, where the file has one."""
    import re

    match = re.match(r"'?(?:values\.|check\.)?([A-Za-z_][A-Za-z0-9_]*)", problem)
    if match and match.group(1) in lines:
        return f"line {lines[match.group(1)]}: {problem}"
    stated = next((c for c in ("wheelbase", "track_front", "track_rear") if c in lines
                   and problem.startswith("geometry:") and c.split("_")[0] in problem), None)
    return f"line {lines[stated]}: {problem}" if stated else problem


def default_car() -> ParameterSet:
    """The default passenger car, an 8-DOF (``full8``) set.

    Returns
    -------
    ParameterSet
        31 values in SI units with their sources (``docs/parameters.md``).

    Examples
    --------
    The axle distances add up to the stated wheelbase, 2.885 m:

    >>> from fullcar.parameters import default_car
    >>> car = default_car()
    >>> print(car.model, len(car), round(car["L1"] + car["L2"], 3), car.checks["wheelbase"].value)
    full8 31 2.885 2.885
    """
    return _default_car()


@functools.lru_cache(maxsize=1)
def _default_car() -> ParameterSet:
    # Parsed once: a ParameterSet is immutable, so every caller can share it. Anchored at the data
    # package, not at "fullcar": a folder named fullcar in the working directory (a clone) can stand
    # in for the top-level package, never for its data package.
    text = resources.files("fullcar.data").joinpath("passenger_car.toml").read_text(encoding="utf-8")
    return load_parameter_set(text=text)


def default_parameters(model: str, seat: str = "drop") -> ParameterSet:
    """The default car's set for ``model``, by the rules of :func:`derive_set`.

    Parameters
    ----------
    model : str
        A shipped model name or a resolved user model's name.
    seat : {"drop", "lump"}, optional
        What a seatless ``model`` does with the car's seat and driver.

    Returns
    -------
    ParameterSet
        The set for ``model``, each value's source naming the rule.

    Examples
    --------
    The quarter car takes the static share of the body mass over one front
    wheel, (m5/2)·L2/(L1 + L2):

    >>> from fullcar.parameters import default_car, default_parameters
    >>> car, quarter = default_car(), default_parameters("quarter2")
    >>> share = car["m5"] / 2 * car["L2"] / (car["L1"] + car["L2"])
    >>> print(round(quarter["m_s"], 2), round(share, 2), quarter["k_s"] == car["k2"])
    482.05 482.05 True
    """
    choice("seat", seat, SEAT_RULES)  # before the cache, which would hash any value it is given
    return _default_parameters(_module(model), seat)


@functools.lru_cache(maxsize=64)
def _default_parameters(module: ModuleType, seat: str) -> ParameterSet:
    # Derived and validated once per model and seat rule (a Vehicle per case costs no TOML parse); shared, immutable.
    params = derive_set(default_car(), module, seat)
    if params._valid_for is not module:  # the car's own model: derive_set hands back the unvalidated car
        validate(params, module)
    return params


def _module(model, source: str | None = None) -> ModuleType:
    from fullcar.models import resolve

    return resolve(model, source=source)


def validate(params: Mapping[str, float], model: str | None = None, checks: Mapping | None = None,
             source: str | None = None) -> None:
    """Check a parameter mapping against its model; raise one :class:`~fullcar.errors.InputError` listing every problem.

    Rules: every required name present and no unknown name; values finite;
    masses, inertias and stiffnesses > 0; dampings ≥ 0; the body's centre of
    mass and every named body point (e.g. the seat mount) within the footprint
    of the road contacts; and, for a set with checks, the wheelbase (front-most
    to rear-most contact) equal to ``check.wheelbase``.

    Parameters
    ----------
    params : mapping of str to float
        Parameter values in SI units (a :class:`ParameterSet` or a plain dict).
    model : str or module, optional
        The model they are for; default ``params.model``.
    checks : mapping, optional
        Consistency data such as ``wheelbase`` (m); default ``params.checks``.
    source : str, optional
        What to call the parameters in the error message.

    Raises
    ------
    InputError
        Listing every problem at once.

    Examples
    --------
    >>> from fullcar.errors import InputError
    >>> from fullcar.parameters import default_parameters, validate
    >>> values = default_parameters("quarter2").to_dict() | {"k_s": -1.0}
    >>> try:
    ...     validate(values, "quarter2")
    ... except InputError as exc:
    ...     print(exc.problems)
    ['k_s = -1.0 N/m: a stiffness must be > 0']
    """
    model = model if model is not None else getattr(params, "model", None)
    if model is None:
        raise InputError("model: give the model the parameters are for")
    module = _module(model)
    model = module.MODEL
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
        elif problem := range_problem(name, value, unit, module.PARAMETER_KINDS[name], module.PARAMETER_RANGES[name]):
            problems.append(problem)
    if not problems:
        problems += _geometry_problems(module, params, checks)
    if problems:
        raise InputError.from_problems(where, problems, PARAMETER_PROBLEMS)
    if isinstance(params, ParameterSet) and checks is params.checks:
        params._valid_for = module


def _geometry_problems(module: ModuleType, params: Mapping[str, float], checks: Mapping) -> list[str]:
    """Each body that carries corners must stand on them: its centre of mass between
    its front and rear contacts if it pitches, between its sides if it rolls, and its
    named points within their footprint (from ``BODIES`` and ``CORNERS``)."""
    # On Python floats: every Vehicle and derived set passes here, and a dozen NumPy reductions over four
    # contacts cost several times the generated positions themselves.
    problems = []
    contacts = module.road_input_positions(params).tolist()
    points = dict(zip(module.POINTS, module.point_positions(params).tolist()))
    for body, info in module.BODIES.items():
        rows = [i for i, corner in enumerate(module.CORNERS) if corner["body"] == body]
        if not rows:
            continue
        x, y = [contacts[i][0] for i in rows], [contacts[i][1] for i in rows]
        x_low, x_high, y_low, y_high = min(x), max(x), min(y), max(y)
        if info["pitch"] is not None and not (x_low < 0 < x_high):
            problems.append(f"geometry: the centre of mass must lie between the axles (body {body}); "
                            f"contacts at x = {sorted(set(x))} m")
        if info["roll"] is not None and not (y_low < 0 < y_high):
            problems.append(f"geometry: the centre of mass must lie between the tracks (body {body}); "
                            f"contacts at y = {sorted(set(y))} m")
        for name in info["points"]:
            px, py, _ = points[name]
            inside = x_low - 1e-12 <= px <= x_high + 1e-12 and y_low - 1e-12 <= py <= y_high + 1e-12
            if not inside:
                problems.append(f"geometry: point {name} at (x, y) = ({px:g}, {py:g}) m lies outside the footprint "
                                f"x in [{x_low:g}, {x_high:g}], y in [{y_low:g}, {y_high:g}] m")
    problems += _track_problems(contacts, checks)
    if "wheelbase" in checks and contacts:
        x = [c[0] for c in contacts]
        wheelbase = checks["wheelbase"].value if isinstance(checks["wheelbase"], Parameter) else checks["wheelbase"]
        if not math.isclose(max(x) - min(x), wheelbase, rel_tol=1e-6, abs_tol=1e-6):
            problems.append(f"geometry: wheelbase from the axle distances is {max(x) - min(x):g} m, "
                            f"the set states {wheelbase:g} m")
    return problems


def _track_problems(contacts: list[list[float]], checks: Mapping) -> list[str]:
    """The stated front and rear tracks against the model's: each axle's, or, for a model with one
    track for both axles, their mean (the default car's single-tread models use the mean).
    ``contacts``: the (x, y) of each road contact, m."""
    if not {"track_front", "track_rear"} <= checks.keys() or not contacts:
        return []
    x_front, x_rear = max(c[0] for c in contacts), min(c[0] for c in contacts)
    front_y = [c[1] for c in contacts if c[0] == x_front]
    rear_y = [c[1] for c in contacts if c[0] == x_rear]
    front, rear = max(front_y) - min(front_y), max(rear_y) - min(rear_y)
    if x_front == x_rear or front == 0 or rear == 0:
        return []  # one axle, or one side (a half car): no track to compare
    stated = [c.value if isinstance(c, Parameter) else float(c) for c in (checks["track_front"], checks["track_rear"])]
    if math.isclose(front, rear, rel_tol=1e-9):
        mean = (stated[0] + stated[1]) / 2
        if not math.isclose(front, mean, rel_tol=1e-6, abs_tol=1e-6):
            return [f"geometry: the track (one for both axles) is {front:g} m; the set states {stated[0]:g} m "
                    f"front and {stated[1]:g} m rear, mean {mean:g} m"]
        return []
    return [f"geometry: the {axle} track is {got:g} m, the set states {want:g} m"
            for axle, got, want in (("front", front, stated[0]), ("rear", rear, stated[1]))
            if not math.isclose(got, want, rel_tol=1e-6, abs_tol=1e-6)]


def derive_set(car: ParameterSet, model, seat: str = "drop", template: bool = False) -> ParameterSet:
    """The set for ``model`` that follows from a full car's set by the rules of
    :mod:`fullcar.set_rules`, which read both models' structure.

    ``model``: a shipped name, a resolved user model's name, or a generated
    module. ``seat`` ("drop" or "lump") says what a seatless model does with
    the car's seat.

    Parameters
    ----------
    car : ParameterSet
        A full car's set (one body with roll and pitch, wheels at every corner).
    model : str or module
        The target model.
    seat : {"drop", "lump"}, optional
        For a seatless target: leave the seat and driver out, or fix them to the body.
    template : bool, optional
        Fill the values no rule gives (a second seat, motion-ratio parameters)
        with stated starting values (:func:`parameter_template`).

    Returns
    -------
    ParameterSet
        The validated set for ``model``; ``car`` itself when ``model`` is its model.

    Examples
    --------
    Lumping the seat adds the driver's mass m8 to the body's m5:

    >>> from fullcar.parameters import default_car, derive_set
    >>> car = default_car()
    >>> lumped = derive_set(car, "full7", seat="lump")
    >>> print(lumped["m5"], car["m5"] + car["m8"], derive_set(car, "full7")["m5"])
    1730.0 1730.0 1640.0
    """
    choice("seat", seat, SEAT_RULES)
    from fullcar.set_rules import carry_values

    source, target = _module(car.model), _module(model)
    if target is source:
        return car
    carried, keeps_axles = carry_values(source, car, target, seat, template=template)
    seatless = bool(source.SEATS) and not target.SEATS
    name = f"{car.name} ({target.MODEL}{', seat ' + seat if seatless else ''})"
    entries = [Parameter(n, carried[n][0], target.UNITS[n], carried[n][1]) for n in target.PARAMETERS]
    result = ParameterSet(target.MODEL, entries, name, car.description, dict(car.checks) if keeps_axles else {})
    validate(result, target)
    return result


def parameter_template(model, seat: str = "drop") -> str:
    """A complete, commented parameter set (TOML) for any model: a starting point to edit.

    The values follow from the default car by the rules of :func:`derive_set`;
    where no rule gives a value (a second seat, a motion ratio that is a
    parameter), a stated starting value fills it, its source beginning with
    ``template:``. The text loads with :func:`load_parameter_set` as it stands.

    Parameters
    ----------
    model : str, os.PathLike or module
        A shipped model name, a user's spec ``.toml`` or generated ``.py``, or
        the module; a path is written as ``[set] model`` as given.
    seat : {"drop", "lump"}, optional
        For a seatless model: what it does with the default car's seat.

    Returns
    -------
    str
        The TOML text: ``[set]``, then one commented ``[values.<name>]`` per
        parameter in the model's order (SI units), then the carried checks.

    Examples
    --------
    >>> from fullcar.parameters import load_parameter_set, parameter_template
    >>> text = parameter_template("quarter2")
    >>> print(text.splitlines()[0])
    # Parameters of quarter2 (Quarter car (2 DOF)), SI units: a starting point to edit.
    >>> params = load_parameter_set(text=text)
    >>> print(params.model, len(params), params["k_s"])
    quarter2 6 17000.0
    """
    import json

    choice("seat", seat, SEAT_RULES)
    module = _module(model)
    car = default_car()
    params = derive_set(car, module, seat, template=True)
    # A spec path is data and stays as given; a module's .py is code, which a data file never names: its MODEL.
    written = str(model) if isinstance(model, (str, Path)) and str(model).endswith(".toml") else module.MODEL
    title = (module.__doc__ or "").split(":")[0].strip() or module.MODEL
    lines = [f"# Parameters of {module.MODEL} ({title}), SI units: a starting point to edit.",
             f"# Each value follows from the default car ({car.name}, docs/parameters.md) by the rules of",
             "# fullcar.set_rules; a source starting with \"template:\" is a starting value no rule gives.",
             "", "[set]", f"name = {json.dumps(module.MODEL + ' (from ' + car.name + ')')}",
             f"model = {json.dumps(written)}" + ("  # the spec as given: a path from the working directory"
                                                 if written.endswith(".toml") else ""),
             f"description = {json.dumps(car.description)}"]
    for entry in params.entries():
        kind, rule = module.PARAMETER_KINDS[entry.name], module.PARAMETER_RANGES[entry.name]
        allowed = {"positive": "> 0", "non-negative": ">= 0"}.get(rule, "any value")
        source = entry.source
        if source in car:  # a value of the car itself: say where the car has it from
            source = f"{car.name} {source}: {car.entry(source).source}"
        lines += ["", f"# {module.DESCRIPTIONS[entry.name] or entry.name} ({kind}, {allowed})", f"[values.{entry.name}]",
                  f"value = {entry.value!r}", f"unit = {json.dumps(entry.unit)}", f"source = {json.dumps(source)}"]
    for name, check in params.checks.items():
        lines += ["", f"# consistency data: checked against the geometry, not a parameter", f"[check.{name}]",
                  f"value = {check.value!r}", f"unit = {json.dumps(check.unit)}", f"source = {json.dumps(check.source)}"]
    return "\n".join(lines) + "\n"
