"""Control schemes as data: TOML files of Bryson reference values, a road model and an actuator.

A scheme file (shipped in ``fullcar/design/schemes/`` or the user's own)::

    [scheme]
    name = "comfort"
    description = "..."
    variant = "preview"          # independent | preview | preview+coherence
    coherence_form = "filters"   # filters | correlated (for preview+coherence)
    pade_order = 8               # of each wheelbase delay, 1-10

    [outputs]                    # reference values in the output's SI unit: weight 1/ref²
    y5_ddot = 1.0                # m/s²
    "suspension*_travel" = 0.05  # m; * matches any text in the design model's output names

    [inputs]
    reference = 1000.0           # N, every actuator (or one key per actuator)

    [actuator]
    time_constant = 0.005        # s, first-order lag in design and plant (0: ideal; else 1e-5 to 10)
    force_limit = 3000.0         # N, saturation in time simulations (0: none; else up to 1e7)

A semi-active scheme (``kind = "semi-active"`` in ``[scheme]``; the default
kind is ``"active"``) drives each corner's damper between its minimum and
maximum damping (``damping_range`` of :mod:`fullcar.limits`) instead of an
actuator; :func:`fullcar.design.semi_active_law` turns it into the law::

    [semi_active]
    law = "hybrid"               # skyhook | groundhook | hybrid | clipped-optimal
    sky = 2500.0                 # N s/m on the body's velocity over the corner
    ground = 2000.0              # N s/m on the wheel's velocity
    mix = 0.5                    # hybrid: share of skyhook (skyhook 1, groundhook 0)

``clipped-optimal`` clips an LQ force (the passive damper plus an ideal
actuator designed from ``[outputs]`` and ``[inputs]``, no road model) to what
the damper can give; the other laws need no ``[outputs]`` or ``[inputs]``.

Bryson's rule: an output at its reference value costs as much as an
actuator at its reference force. References lie in (1e-9, 1e9] (SI units).
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from fullcar.errors import FullcarError, InputError
from fullcar.files import read_toml
from fullcar.road import COHERENCE_FORMS, PADE_ORDER_RANGE, VARIANTS
from fullcar.validation import integer

__all__ = ["Scheme", "SemiActive", "load_scheme", "scheme_names", "value_problems", "REFERENCE_RANGE", "LAG_RANGE",
           "FORCE_LIMIT_RANGE", "KINDS", "SEMI_ACTIVE_LAWS"]

#: What a scheme drives: actuators (an LQ design) or semi-active dampers.
KINDS = ("active", "semi-active")
SEMI_ACTIVE_LAWS = ("skyhook", "groundhook", "hybrid", "clipped-optimal")


@dataclass(frozen=True)
class SemiActive:
    """A semi-active law's data (see the module docstring): the law and its gains, N·s/m.

    Attributes
    ----------
    law : str
        One of :data:`SEMI_ACTIVE_LAWS`.
    sky : float
        Skyhook gain, N·s/m.
    ground : float
        Groundhook gain, N·s/m.
    mix : float
        Share of skyhook in the demand (1 skyhook, 0 groundhook).

    Examples
    --------
    >>> from fullcar.design import load_scheme
    >>> load_scheme("skyhook").semi_active
    SemiActive(law='skyhook', sky=2500.0, ground=0.0, mix=1.0)
    """

    law: str
    sky: float = 0.0
    ground: float = 0.0
    mix: float = 1.0

_PROBLEMS = "problem(s) in the control scheme"
#: [scheme] keys that were renamed: old key → (new key, what it takes).
_RENAMED = {"coherence": ("coherence_form", f"one of {', '.join(COHERENCE_FORMS)}"),
            "delay_order": ("pade_order", "an integer from {} to {}".format(*PADE_ORDER_RANGE))}


@dataclass(frozen=True)
class Scheme:
    """A control scheme (see the module docstring). References in SI units; 0 s lag means ideal.

    Usually read from a file by :func:`load_scheme`; built directly for a
    model the shipped schemes (written for the 7- and 8-DOF cars) do not fit.

    Parameters
    ----------
    name : str
        Shown in controller labels (``"comfort / preview"``).
    outputs : dict of str to float
        Output name or wildcard pattern (``"suspension*_travel"``) → Bryson
        reference value in the output's SI unit (m/s², m, N); weight 1/ref².
    input_reference : float or dict of str to float
        Reference force, N, of every actuator, or one per actuator name.
    variant : {"independent", "preview", "preview+coherence"}
        Road model of the design (:func:`~fullcar.road.road_model`).
    coherence_form : {"filters", "correlated"}
        How left/right coherence enters ``"preview+coherence"``.
    pade_order : int
        Padé order of each wheelbase delay, 1–10.
    time_constant : float
        Actuator lag, s (0: ideal actuator).
    force_limit : float
        Actuator saturation in time simulations, N (0: none).
    description : str
        One line for listings.
    source : str
        Where the scheme came from (file path or ``"scheme <name>"``); not compared.
    semi_active : SemiActive, optional
        A semi-active law's data: the scheme drives dampers, not actuators (``kind``).

    Examples
    --------
    A quarter-car scheme: 1 m/s² of body acceleration costs as much as 5 cm
    of suspension travel or 1 kN of actuator force.

    >>> from fullcar.design import Scheme
    >>> from fullcar.vehicle import Vehicle
    >>> scheme = Scheme("ride", {"z_s_ddot": 1.0, "suspension_*": 0.05}, 1000.0)
    >>> car = Vehicle("quarter2")
    >>> {k: round(v, 6) for k, v in scheme.output_weights(car.outputs).items()}
    {'z_s_ddot': 1.0, 'suspension_travel': 400.0}
    >>> scheme.input_weights(car.inputs)
    {'u': 1e-06}
    """

    name: str
    outputs: dict
    input_reference: float | dict
    variant: str = "independent"
    coherence_form: str = "filters"
    pade_order: int = 8
    time_constant: float = 0.0
    force_limit: float = 0.0
    description: str = ""
    source: str = field(default="", compare=False)
    semi_active: SemiActive | None = None

    @property
    def kind(self) -> str:
        """``"semi-active"`` with a semi-active law, else ``"active"``."""
        return "active" if self.semi_active is None else "semi-active"

    def __post_init__(self):
        """Every field within its domain (the ranges of the module docstring); all problems raised at once."""
        problems = (_name_problems("name", self.name)
                    + value_problems(self.outputs, self.input_reference, self.variant, self.coherence_form,
                                     self.pade_order, self.time_constant, self.force_limit, _CONSTRUCTOR_WHERE,
                                     needs_lq=self.semi_active is None or self.semi_active.law == "clipped-optimal"))
        if not isinstance(self.description, str):
            problems.append(f"description: expected a str, got {type(self.description).__name__}")
        if problems:
            shown = self.name if isinstance(self.name, str) and self.name else "?"
            raise InputError.from_problems(self.source or f"Scheme {shown!r}", problems, _PROBLEMS)

    def output_weights(self, outputs) -> dict[str, float]:
        """Output name → 1/ref², resolving wildcards against ``outputs`` (a model's output names).

        Parameters
        ----------
        outputs : sequence of str
            The design model's output and state names.

        Returns
        -------
        dict of str to float
            Weights in 1/(output unit)².

        Raises
        ------
        InputError
            A scheme output matches none of ``outputs``.

        Examples
        --------
        >>> from fullcar.design import Scheme
        >>> scheme = Scheme("ride", {"suspension*_travel": 0.05}, {"u_f": 1000.0, "u_r": 2000.0})
        >>> {k: round(v) for k, v in scheme.output_weights(["suspension1_travel", "suspension2_travel"]).items()}
        {'suspension1_travel': 400, 'suspension2_travel': 400}
        """
        weights, unmatched = {}, []
        known = set(outputs)
        for pattern, ref in self.outputs.items():
            names = [pattern] if pattern in known else fnmatch.filter(outputs, pattern)
            if not names:
                unmatched.append(pattern)
            for name in names:
                weights[name] = 1.0 / ref**2
        if unmatched:
            raise InputError(f"scheme {self.name!r}: output(s) {', '.join(map(repr, unmatched))} match none of the "
                             f"model's outputs ({', '.join(outputs)})")
        return weights

    def input_weights(self, inputs) -> dict[str, float]:
        """Actuator name → 1/ref² (1/N²).

        Parameters
        ----------
        inputs : sequence of str
            The design model's actuators.

        Returns
        -------
        dict of str to float
            Weights in 1/N².

        Raises
        ------
        InputError
            Per-actuator references that do not name exactly ``inputs``.

        Examples
        --------
        >>> from fullcar.design import Scheme
        >>> scheme = Scheme("ride", {"suspension*_travel": 0.05}, {"u_f": 1000.0, "u_r": 2000.0})
        >>> scheme.input_weights(["u_f", "u_r"])
        {'u_f': 1e-06, 'u_r': 2.5e-07}
        """
        if isinstance(self.input_reference, dict):
            missing = [u for u in inputs if u not in self.input_reference]
            unknown = [u for u in self.input_reference if u not in inputs]
            if missing or unknown:
                raise InputError(f"scheme {self.name!r}: [inputs] must name exactly {', '.join(inputs)}; "
                                 f"missing {missing}, unknown {unknown}")
            return {u: 1.0 / self.input_reference[u] ** 2 for u in inputs}
        return {u: 1.0 / self.input_reference**2 for u in inputs}


def scheme_names(kind: str = "active") -> list[str]:
    """Names of the shipped schemes of one kind.

    Parameters
    ----------
    kind : {"active", "semi-active"}, optional
        Actuator schemes (for :func:`~fullcar.design.design`) or semi-active ones
        (for :func:`~fullcar.design.semi_active_law`).

    Returns
    -------
    list of str
        Sorted names, each accepted by :func:`load_scheme`.

    Examples
    --------
    >>> from fullcar.design import scheme_names
    >>> scheme_names()
    ['balanced', 'comfort', 'li-chen', 'road-holding']
    >>> scheme_names("semi-active")
    ['clipped-optimal', 'groundhook', 'hybrid', 'skyhook']
    """
    if kind not in KINDS:
        raise InputError(f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    return [name for name in _shipped() if load_scheme(name).kind == kind]


def _shipped() -> list[str]:
    folder = resources.files("fullcar.design") / "schemes"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


#: Reference values accepted (in the output's unit): their weights 1/ref² stay within
#: what the Riccati solver can balance against each other.
REFERENCE_RANGE = (1e-9, 1e9)
#: Actuator lags accepted, s (0 also: an ideal actuator); a controller's actuator obeys the same range.
LAG_RANGE = (1e-5, 10.0)
#: Force limits accepted, N (0 also: no saturation); a controller's actuator obeys the same range.
FORCE_LIMIT_RANGE = (0.0, 1e7)

#: How :func:`value_problems` names each field (``{key}``: the output, actuator or actuator setting), in a
#: scheme file (its tables) and in the constructor.
_FILE_WHERE = {"outputs": "[outputs] {key}", "inputs": "[inputs] {key}", "reference": "[inputs] reference",
               "variant": "[scheme] variant", "coherence_form": "[scheme] coherence_form",
               "pade_order": "[scheme] pade_order", "actuator": "[actuator] {key}", "outputs_table": "[outputs]",
               "inputs_table": "[inputs]"}
_CONSTRUCTOR_WHERE = {"outputs": "outputs[{key!r}]", "inputs": "input_reference[{key!r}]",
                      "reference": "input_reference", "variant": "variant", "coherence_form": "coherence_form",
                      "pade_order": "pade_order", "actuator": "{key}", "outputs_table": "outputs",
                      "inputs_table": "input_reference"}


def _number_problem(label: str, value, bounds: tuple[float, float], allow_zero: bool = False) -> str | None:
    """The problem with one number of a scheme (a reference, a lag, a limit), or None."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"{label} = {value!r}: must be a number"
    low, high = bounds
    if allow_zero and value == 0:
        return None
    if not (low < value <= high):  # NaN fails this too
        return f"{label} = {value!r}: must be {'0 or ' if allow_zero else ''}in ({low:g}, {high:g}]"
    return None


def _name_problems(key: str, value) -> list[str]:
    return [] if isinstance(value, str) and value else [f"{key}: required, a non-empty string, got {value!r}"]


def value_problems(outputs, input_reference, variant, coherence_form, pade_order, time_constant, force_limit,
                   where: dict | None = None, *, needs_lq: bool = True) -> list[str]:
    """Every problem with the values of a state-feedback scheme (the ranges of the module docstring).

    One table of rules for the file loader and the constructor alike; a new
    kind of scheme adds its own function beside this one.

    Parameters
    ----------
    outputs : dict of str to float
        Output name or pattern → reference value (SI units).
    input_reference : float or dict of str to float
        Reference force(s), N.
    variant, coherence_form, pade_order
        The road model's choices.
    time_constant, force_limit : float
        Actuator lag, s, and limit, N (0: ideal, none).
    where : dict, optional
        How to name each field in the messages (default: the scheme file's tables).
    needs_lq : bool
        Whether the scheme designs an LQ gain (every active scheme, and the
        clipped-optimal semi-active law): then outputs and input references are required.

    Returns
    -------
    list of str
        One sentence per problem; empty when every value is allowed.

    Examples
    --------
    >>> from fullcar.design.scheme import value_problems
    >>> value_problems({"z_s_ddot": 0.0}, 1000.0, "independent", "filters", 8, float("nan"), 0.0)
    ['[outputs] z_s_ddot = 0.0: must be in (1e-09, 1e+09]', '[actuator] time_constant = nan: must be 0 or in (1e-05, 10]']
    """
    where = _FILE_WHERE if where is None else where
    problems: list[str] = []

    def add(problem):
        if problem:
            problems.append(problem)

    if variant not in VARIANTS:
        problems.append(f"{where['variant']} = {variant!r}: must be one of {', '.join(VARIANTS)}")
    if coherence_form not in COHERENCE_FORMS:
        problems.append(f"{where['coherence_form']} = {coherence_form!r}: must be one of {', '.join(COHERENCE_FORMS)}")
    try:
        integer(where["pade_order"], pade_order, *PADE_ORDER_RANGE)
    except FullcarError as error:
        problems.append(str(error))
    if not isinstance(outputs, dict) or (not outputs and needs_lq):
        problems.append(f"{where['outputs_table']}: give at least one output with its reference value")
    else:
        for name, ref in outputs.items():
            if not isinstance(name, str) or not name:
                problems.append(f"{where['outputs_table']}: output names must be non-empty strings, got {name!r}")
            else:
                add(_number_problem(where["outputs"].format(key=name), ref, REFERENCE_RANGE))
    if isinstance(input_reference, dict) or input_reference is None:
        if not input_reference and needs_lq:
            problems.append(f"{where['inputs_table']}: give reference = <N> or one reference per actuator")
        for name, ref in (input_reference or {}).items():
            add(_number_problem(where["inputs"].format(key=name), ref, REFERENCE_RANGE))
    else:
        add(_number_problem(where["reference"], input_reference, REFERENCE_RANGE))
    add(_number_problem(where["actuator"].format(key="time_constant"), time_constant, LAG_RANGE, allow_zero=True))
    add(_number_problem(where["actuator"].format(key="force_limit"), force_limit, FORCE_LIMIT_RANGE,
                        allow_zero=True))
    return problems


def load_scheme(scheme: str | Path) -> Scheme:
    """A shipped scheme by name (``"comfort"``) or a scheme file by path; every problem reported at once.

    Parameters
    ----------
    scheme : str or Path
        A name from :func:`scheme_names`, or the path of a ``.toml`` scheme
        file (format in the module docstring).

    Returns
    -------
    Scheme
        The scheme, with references in SI units.

    Raises
    ------
    InputError
        An unknown shipped name, or a file that breaks the format
        (``.problems`` lists every rule it breaks).

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.design import load_scheme
    >>> comfort = load_scheme("comfort")
    >>> comfort.variant, comfort.time_constant, comfort.force_limit
    ('preview', 0.01, 3000.0)
    >>> _ = Path("mine.toml").write_text(
    ...     '[scheme]\\nname = "mine"\\nvariant = "preview"\\n'
    ...     '[outputs]\\nz_s_ddot = 1.0\\n[inputs]\\nreference = 1000.0\\n'
    ...     '[actuator]\\ntime_constant = 0.005\\n')
    >>> mine = load_scheme("mine.toml")
    >>> mine.name, mine.outputs, mine.input_reference, mine.time_constant
    ('mine', {'z_s_ddot': 1.0}, 1000.0, 0.005)
    >>> _ = Path("bad.toml").write_text('[scheme]\\nname = "bad"\\npade_order = 12\\n[outputs]\\n')
    >>> from fullcar.errors import InputError
    >>> try:
    ...     load_scheme("bad.toml")
    ... except InputError as error:
    ...     print(*error.problems, sep="\\n")
    [scheme] pade_order: must be an integer from 1 to 10, got 12
    [outputs]: give at least one output with its reference value
    [inputs]: give reference = <N> or one reference per actuator
    """
    text = None
    if isinstance(scheme, str) and not scheme.endswith(".toml"):
        if scheme not in _shipped():
            raise InputError(f"scheme: must be a shipped scheme ({', '.join(_shipped())}) or a .toml file, "
                             f"got {scheme!r}")
        source = f"scheme {scheme}"
        text = (resources.files("fullcar.design") / "schemes" / f"{scheme}.toml").read_text(encoding="utf-8")
        data = read_toml(source, _PROBLEMS, text=text)
    else:
        source = str(scheme)
        data = read_toml(scheme, _PROBLEMS)
    problems: list[str] = []
    for key in data:
        if key not in ("scheme", "outputs", "inputs", "actuator", "semi_active"):
            problems.append(f"[{key}]: unknown table (allowed: scheme, outputs, inputs, actuator, semi_active)")
    head = data.get("scheme", {})
    if not isinstance(head, dict) or not isinstance(head.get("name"), str) or not head.get("name"):
        problems.append("[scheme] name: required, a non-empty string")
        head = head if isinstance(head, dict) else {}
    for key in head:
        if key in _RENAMED:
            new, allowed = _RENAMED[key]
            problems.append(f"[scheme] {key}: renamed; write {new} = {head[key]!r} ({allowed})")
        elif key not in ("name", "description", "variant", "coherence_form", "pade_order", "kind"):
            problems.append(f"[scheme] {key}: unknown key")
    semi, lq = _semi_active(head, data, problems)
    variant = head.get("variant", "independent")
    coherence_form = head.get("coherence_form", "filters")
    order = head.get("pade_order", 8)
    outputs = data.get("outputs", {})
    outputs = outputs if isinstance(outputs, dict) else {}
    inputs = data.get("inputs", {})
    reference: float | dict | None = None
    if not lq and not inputs:
        reference = 1000.0  # unused: a semi-active law with no LQ design
    elif not isinstance(inputs, dict) or not inputs:
        reference = None  # value_problems names it
    elif set(inputs) == {"reference"}:
        reference = inputs["reference"]
    else:
        reference = dict(inputs)
    actuator = data.get("actuator", {})
    if not isinstance(actuator, dict):
        problems.append("[actuator]: must be a table")
        actuator = {}
    for key in actuator:
        if key not in ("time_constant", "force_limit"):
            problems.append(f"[actuator] {key}: unknown key (allowed: time_constant, force_limit)")
    lag, limit = actuator.get("time_constant", 0.0), actuator.get("force_limit", 0.0)
    problems += value_problems(outputs, reference, variant, coherence_form, order, lag, limit, needs_lq=lq)
    if problems:
        raise InputError.from_problems(source, problems, _PROBLEMS)
    reference = {k: float(v) for k, v in reference.items()} if isinstance(reference, dict) else float(reference)
    return Scheme(head["name"], {k: float(v) for k, v in outputs.items()}, reference, variant, coherence_form, order,
                  float(lag), float(limit), str(head.get("description", "")), source, semi)


def _semi_active(head: dict, data: dict, problems: list[str]) -> tuple[SemiActive | None, bool]:
    """The ``[semi_active]`` table of a ``kind = "semi-active"`` scheme, and whether an LQ design is needed."""
    kind = head.get("kind", "active")
    table = data.get("semi_active")
    if kind not in KINDS:
        problems.append(f"[scheme] kind = {kind!r}: must be one of {', '.join(KINDS)}")
        return None, True
    if kind == "active":
        if table is not None:
            problems.append('[semi_active]: only for kind = "semi-active" in [scheme]')
        return None, True
    if not isinstance(table, dict):
        problems.append(f"[semi_active]: required for a semi-active scheme, with law = one of "
                        f"{', '.join(SEMI_ACTIVE_LAWS)}")
        return None, False
    law = table.get("law")
    if law not in SEMI_ACTIVE_LAWS:
        problems.append(f"[semi_active] law = {law!r}: must be one of {', '.join(SEMI_ACTIVE_LAWS)}")
    gains = {}
    for key in table:
        if key == "law":
            continue
        if key not in ("sky", "ground", "mix"):
            problems.append(f"[semi_active] {key}: unknown key (allowed: law, sky, ground, mix)")
            continue
        value = table[key]
        top = 1.0 if key == "mix" else 1e6
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= top:
            problems.append(f"[semi_active] {key} = {value!r}: must be a number in [0, {top:g}]"
                            + ("" if key == "mix" else " N s/m"))
            continue
        gains[key] = float(value)
    defaults = {"skyhook": {"mix": 1.0}, "groundhook": {"mix": 0.0}}.get(law, {})
    for key in ("sky", "ground") if law == "hybrid" else ("sky",) if law == "skyhook" else (
            ("ground",) if law == "groundhook" else ()):
        if key not in gains:
            problems.append(f"[semi_active] {key}: required for law = {law!r} (N s/m)")
    if law not in SEMI_ACTIVE_LAWS:
        return None, False
    return SemiActive(law, **(defaults | gains)), law == "clipped-optimal"
