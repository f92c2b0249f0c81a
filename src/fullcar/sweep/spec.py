"""The sweep spec (TOML): what to vary, on which roads, speeds and control schemes, and what to measure.

A sweep is the product of its parameter points (a grid over named
parameters, optionally times random or Latin-hypercube samples over others)
with its control schemes, road classes and speeds. Example (SI units)::

    model = "full8"              # the plant: a shipped model or a generated module's .py path
    design_model = "full7"       # schemes are designed on it (seat lumped) and closed on the plant
    output = "out/sweep-passive" # results folder; `fullcar sweep -o` overrides it
    chunk = 256                  # cases per task and per Parquet file
    speeds = [20.0]              # m/s
    roads = ["C"]                # ISO 8608 classes
    schemes = ["passive", "comfort/preview"]   # passive, or scheme[/variant]; scheme: shipped name or .toml
    metrics = ["y8_ddot", "suspension1_travel", "tyre1_deflection",   # stationary RMS of these outputs
               {weighted = "y8_ddot"}, {margin = "sigma_min"}]       # and others: see fullcar.sweep.metrics

    [base]                       # overrides of the default car's set for the model
    c9 = 1500.0

    [grid]                       # every combination
    k2 = [15000.0, 17000.0, 19000.0]
    c2 = {start = 600.0, stop = 1800.0, num = 7}

    [sample]                     # times each grid point: `count` points in the bounds
    method = "lhs"               # or "random"
    count = 50
    seed = 1                     # default 0: a sweep is reproducible
    bounds = {k9 = [50000.0, 90000.0]}

    [tie]                        # parameters that follow a varied one, case by case
    k4 = "k2"                    # the other front spring moves with k2: both sides of the axle
    c4 = {as = "c2", scale = 1.0}   # value = scale × c2

A tied parameter is a column of the table like a varied one; it follows a
grid or sampled parameter (never another tie, and never one in ``[base]``).

Nothing in a spec is evaluated: names are checked against the model's
parameters and outputs, numbers must be finite, speeds within
:data:`fullcar.validation.SPEED_RANGE`. Every problem is collected
and one :class:`~fullcar.errors.InputError` lists them at once: unknown keys and names,
empty axes, bounds the wrong way round, and axis ends outside the
parameters' valid region (each axis end is validated with the base set and
the ties).

Sizes have budgets, checked from the counts before anything is allocated:
at most :data:`MAX_AXIS` values per grid axis, :data:`MAX_SAMPLES` samples,
:data:`MAX_CASES` cases and :data:`MAX_TASKS` chunks; a spec over a budget
is refused with the limit and the way around it.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fullcar.errors import FullcarError, InputError
from fullcar.validation import speed as check_speed

from .metrics import parse_metrics

__all__ = ["SweepSpec", "load_spec", "parse_spec", "split_scheme", "load_entry_scheme", "PASSIVE", "SAMPLE_METHODS"]

PASSIVE = "passive"
SAMPLE_METHODS = ("random", "lhs")
_KEYS = {"model", "design_model", "output", "chunk", "speeds", "roads", "schemes", "metrics", "rate_cutoff",
         "base", "grid", "sample", "tie"}
_SAMPLE_KEYS = {"method", "count", "seed", "bounds"}
#: Largest number of cases a spec may describe: the results table of 10⁷ cases with ten columns is
#: 0.8 GB in the driver, which reads it back at the end.
MAX_CASES = 10**7
#: Largest grid axis (values): the normalised spec, in the manifest, lists every value (10⁵ are ~2 MB of JSON).
MAX_AXIS = 10**5
#: Largest sample count: the samples are drawn at once in the driver ((count, d) floats: 10⁶ × 10 are 80 MB).
MAX_SAMPLES = 10**6
#: Most chunks (tasks) a sweep may have: the driver holds one future per chunk, the manifest one record.
MAX_TASKS = 10**5
RATE_CUTOFF = (0.1, 1e4)  # Hz
_PROBLEMS = "problem(s) in the sweep spec"


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep.

    Attributes
    ----------
    data : dict
        The normalised spec (plain JSON types); its hash identifies the sweep.
    source : str
        Where it came from (a path or ``"<dict>"``).

    Examples
    --------
    >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"], "speeds": [10.0, 20.0],
    ...                    "grid": {"c_s": [1000.0, 2000.0]}})
    >>> spec.n_cases, spec.parameters(), spec.groups()[1]
    (4, ['c_s'], ('passive', 'C', 20.0))
    """

    data: dict
    source: str

    @property
    def model(self) -> str:
        return self.data["model"]

    @property
    def output(self) -> str:
        return self.data["output"]

    @property
    def chunk(self) -> int:
        return self.data["chunk"]

    @property
    def metrics(self) -> list[str]:
        return list(self.data["metrics"])

    @property
    def hash(self) -> str:
        """SHA-256 of the normalised spec without its output path: the same sweep in any folder.

        The files it names (user models, scheme ``.toml`` files) count by
        content, not by path: an edited scheme file is another sweep, a
        renamed copy is the same one.
        """
        files = self.data.get("files", {})

        def content(name):
            return "sha256:" + files[name] if name in files else name

        def scheme(entry: str) -> str:
            name, variant = split_scheme(entry)
            return content(name) + ("/" + variant if variant else "")

        body = {k: v for k, v in self.data.items() if k not in ("output", "files", "model_spec")}
        body["model"], body["design_model"] = content(body["model"]), content(body["design_model"])
        body["schemes"] = [scheme(entry) for entry in body["schemes"]]
        return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()

    def parameters(self) -> list[str]:
        """The table's parameter columns: grid names, then sampled names, then tied names."""
        return (list(self.data["grid"]) + list(self.data["sample"]["bounds"] if self.data["sample"] else [])
                + list(self.data.get("tie", {})))

    def points(self) -> np.ndarray:
        """Parameter points (P, len(parameters())), SI units: the grid product times the samples, then the ties."""
        return self.points_at(np.arange(_point_count(self.data)))

    @functools.cached_property
    def _axes(self) -> list[np.ndarray]:
        """The grid axes as arrays, converted once (a chunk indexes them: 10⁵ values, 2000 chunks)."""
        return [np.asarray(axis, dtype=float) for axis in self.data["grid"].values()]

    def points_at(self, index) -> np.ndarray:
        """The parameter points of the given point numbers (n, len(parameters())), SI units.

        Point p is grid point p // count with sample p % count (the last grid
        axis varies fastest, samples innermost); only the rows asked for are
        built, so a chunk costs its own size whatever the grid's.

        Examples
        --------
        >>> spec = parse_spec({"model": "quarter2", "metrics": ["tyre_deflection"],
        ...                    "grid": {"c_s": [1e3, 2e3], "k_s": [1e4, 2e4, 3e4]}, "tie": {"c_t": "c_s"}})
        >>> spec.points_at([4]).tolist()
        [[2000.0, 20000.0, 2000.0]]
        """
        index = np.asarray(index, dtype=np.int64)
        sample = self.data["sample"]
        count = sample["count"] if sample else 1
        grid_index, sample_index = np.divmod(index, count)
        axes = self._axes
        columns = []
        if axes:
            for axis, at in zip(axes, np.unravel_index(grid_index, [len(a) for a in axes])):
                columns.append(axis[at])
        if sample:
            drawn = _drawn(json.dumps(sample, sort_keys=True))
            columns += list(drawn[sample_index].T)
        names = self.parameters()
        for name, rule in self.data.get("tie", {}).items():
            columns.append(rule["scale"] * columns[names.index(rule["as"])])
        return np.column_stack(columns) if columns else np.zeros((len(index), 0))

    def groups(self) -> list[tuple[str, str, float]]:
        """(scheme, road class, speed m/s) in the order cases run through them (points innermost)."""
        return [(s, r, v) for s in self.data["schemes"] for r in self.data["roads"] for v in self.data["speeds"]]

    @property
    def n_cases(self) -> int:
        return len(self.groups()) * _point_count(self.data)


def _point_count(data: dict) -> int:
    n = math.prod(len(v) for v in data["grid"].values())
    return n * (data["sample"]["count"] if data["sample"] else 1)


@functools.lru_cache(maxsize=4)
def _drawn(sample: str) -> np.ndarray:
    """The samples of a ``sample`` table (as sorted JSON), drawn once per process."""
    drawn = _draw(json.loads(sample))
    drawn.setflags(write=False)
    return drawn


def _draw(sample: dict) -> np.ndarray:
    """Samples (count, d) in the bounds: uniform, or one per stratum in every dimension (Latin hypercube)."""
    rng = np.random.default_rng(sample["seed"])
    bounds = np.array(list(sample["bounds"].values()), dtype=float)
    n, d = sample["count"], len(bounds)
    u = rng.random((n, d))
    if sample["method"] == "lhs":
        u = (np.argsort(rng.random((n, d)), axis=0) + u) / n
    return bounds[:, 0] + u * (bounds[:, 1] - bounds[:, 0])


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _numbers(where: str, value, problems: list[str], *, positive: bool = False) -> list[float]:
    if not isinstance(value, list) or not value:
        problems.append(f"{where}: expected a non-empty list of numbers, got {value!r}"[:300])
        return []
    bad = [v for v in value if not _number(v) or (positive and v <= 0)]
    if bad:
        rule = "positive finite numbers" if positive else "finite numbers"
        problems.append(f"{where}: expected {rule}, got {bad[0]!r}")
        return []
    return [float(v) for v in value]


def _speeds(value, problems: list[str]) -> list[float]:
    """The speeds, m/s, each within the domain every road and paper function enforces."""
    from fullcar.validation import speed

    speeds = _numbers("speeds", value, problems, positive=True)
    for k, v in enumerate(speeds):
        try:
            speed(f"speeds[{k}]", v)
        except FullcarError as exc:
            problems.append(str(exc))
    return speeds


def _ties(value, varied: list[str], base: dict, problems: list[str]) -> dict:
    """``[tie]``: name = "source" or {as = "source", scale = number}: name takes scale × source's value."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        problems.append(f"tie: expected a table of name = \"parameter\" or {{as, scale}}, got {type(value).__name__}")
        return {}
    ties = {}
    for name, rule in value.items():
        where = f"tie.{name}"
        if isinstance(rule, str):
            rule = {"as": rule}
        if not isinstance(rule, dict) or set(rule) - {"as", "scale"} or not isinstance(rule.get("as"), str):
            problems.append(f"{where}: expected \"parameter\" or {{as = \"parameter\", scale = number}}, "
                            f"got {rule!r}"[:300])
            continue
        scale = rule.get("scale", 1.0)
        if not _number(scale) or scale <= 0:
            problems.append(f"{where}.scale: expected a positive finite number, got {scale!r}")
            continue
        source = rule["as"]
        if name in varied or name in base:
            problems.append(f"{where}: {name} is also in {'[base]' if name in base else 'the grid or samples'}; "
                            "give it one of them")
        elif source in value:
            problems.append(f"{where}: follows {source}, which is itself tied; tie {name} to what {source} follows")
        elif source not in varied:
            problems.append(f"{where}: follows {source!r}, which is not a grid or sampled parameter "
                            f"(varied: {', '.join(varied) or 'none'}); a fixed value goes in [base]")
        else:
            ties[name] = {"as": source, "scale": float(scale)}
    return ties


def _size_problems(grid: dict, sample: dict | None, groups: int, chunk: int) -> list[str]:
    """The case and task budgets, from the counts alone (nothing is allocated)."""
    points = math.prod(len(v) for v in grid.values()) * (sample["count"] if sample else 1)
    cases = points * groups
    if cases > MAX_CASES:
        lengths = [len(v) for v in grid.values()]
        axes = (" x ".join(map(str, lengths)) if len(lengths) <= 8 else f"{len(lengths)} axes of "
                f"{min(lengths)} to {max(lengths)} values") if lengths else "1"
        return [f"the sweep has {cases} cases (grid {axes}"
                + (f", x {sample['count']} samples" if sample else "") + f", x {groups} scheme/road/speed "
                f"combination(s)); at most {MAX_CASES}: split it into several specs, each with its own -o (e.g. "
                "one per value of an outer axis), or sample the space ([sample] with method = \"lhs\") instead "
                "of a full grid"]
    if isinstance(chunk, int) and chunk >= 1 and -(-cases // chunk) > MAX_TASKS:
        return [f"chunk: {chunk} cases per task make {-(-cases // chunk)} tasks; at most {MAX_TASKS}: "
                f"set chunk = {-(-cases // MAX_TASKS)} or more"]
    return []


def _grid_axis(name: str, value, problems: list[str]) -> list[float]:
    where = f"grid.{name}"
    if isinstance(value, dict):
        unknown = set(value) - {"start", "stop", "num"}
        if unknown or not {"start", "stop", "num"} <= set(value):
            problems.append(f"{where}: expected {{start, stop, num}}, got keys {sorted(value)}")
            return []
        start, stop, num = value["start"], value["stop"], value["num"]
        if not (_number(start) and _number(stop)):
            problems.append(f"{where}: start and stop must be finite numbers, got {start!r}, {stop!r}")
            return []
        if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_AXIS:
            problems.append(f"{where}.num: expected an integer from 1 to {MAX_AXIS} (values per axis), got {num!r}; "
                            "for a finer look at a parameter, sample it ([sample]) or sweep a narrower range"[:300])
            return []
        if num > 1 and not start < stop:
            problems.append(f"{where}: start must be below stop, got start {start} >= stop {stop}")
            return []
        return np.linspace(float(start), float(stop), num).tolist()
    if isinstance(value, list) and len(value) > MAX_AXIS:
        problems.append(f"{where}: {len(value)} values; at most {MAX_AXIS} per axis")
        return []
    return _numbers(where, value, problems)


def _sample(value, problems: list[str]) -> dict | None:
    if value is None:
        return None
    if not isinstance(value, dict):
        problems.append(f"sample: expected a table, got {type(value).__name__}")
        return None
    for key in sorted(set(value) - _SAMPLE_KEYS):
        problems.append(f"sample.{key}: unknown key (allowed: {', '.join(sorted(_SAMPLE_KEYS))})")
    method = value.get("method", "lhs")
    if method not in SAMPLE_METHODS:
        problems.append(f"sample.method: must be one of {', '.join(SAMPLE_METHODS)}, got {method!r}")
    count = value.get("count")
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_SAMPLES:
        problems.append(f"sample.count: expected an integer from 1 to {MAX_SAMPLES}, got {count!r}; for more "
                        "points split the sweep into several specs, each with its own seed and -o"[:300])
        count = 1
    seed = value.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        problems.append(f"sample.seed: expected a non-negative integer, got {seed!r}")
        seed = 0
    bounds = value.get("bounds")
    clean = {}
    if not isinstance(bounds, dict) or not bounds:
        problems.append(f"sample.bounds: expected a non-empty table name = [low, high], got {bounds!r}"[:300])
    else:
        for name, pair in bounds.items():
            if not (isinstance(pair, list) and len(pair) == 2 and all(_number(v) for v in pair)):
                problems.append(f"sample.bounds.{name}: expected [low, high] of finite numbers, got {pair!r}"[:300])
            elif not pair[0] < pair[1]:
                problems.append(f"sample.bounds.{name}: low must be below high, got [{pair[0]}, {pair[1]}]")
            else:
                clean[name] = [float(pair[0]), float(pair[1])]
    return {"method": method, "count": count, "seed": seed, "bounds": clean}


def split_scheme(entry: str) -> tuple[str, str]:
    """(scheme, variant) of a ``schemes`` entry: ``"comfort"``, ``"comfort/preview"``, ``"dir/my.toml/preview"``.

    The variant is what follows the last ``/`` when that is a variant name,
    or when the entry has one ``/`` and no ``.toml`` after it (so that a
    misspelt variant of a shipped scheme is reported as one); otherwise the
    whole entry is the scheme, a path with folders included.

    Parameters
    ----------
    entry : str
        One entry of the spec's ``schemes`` list.

    Returns
    -------
    scheme : str
        A shipped scheme's name or a scheme file's path.
    variant : str
        The road-model variant, or "" for the scheme's own.

    Examples
    --------
    >>> split_scheme("comfort/preview"), split_scheme("runs/my.toml"), split_scheme("runs/my.toml/preview")
    (('comfort', 'preview'), ('runs/my.toml', ''), ('runs/my.toml', 'preview'))
    """
    from fullcar.road import VARIANTS

    head, slash, tail = entry.rpartition("/")
    if slash and (tail in VARIANTS or ("/" not in head and not tail.endswith(".toml"))):
        return head, tail
    return entry, ""


def _schemes(value, problems: list[str], files: dict) -> list[str]:
    from fullcar.design import scheme_names
    from fullcar.road import VARIANTS

    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        problems.append(f"schemes: expected a non-empty list of names, got {value!r}"[:300])
        return []
    for entry in value:
        if entry == PASSIVE:
            continue
        name, variant = split_scheme(entry)
        if name.endswith(".toml") and Path(name).is_file():
            files[name] = _content(name)
        elif not _shipped_active(name):
            problems.append(f"schemes: {name!r} is neither {PASSIVE!r}, a shipped scheme ({', '.join(scheme_names())}) "
                            "nor an existing scheme .toml file")
        if variant and variant not in VARIANTS:
            problems.append(f"schemes: variant {variant!r} of {name!r} is not one of {', '.join(VARIANTS)}")
    if len(set(value)) != len(value):
        problems.append(f"schemes: listed twice: {sorted({v for v in value if value.count(v) > 1})}")
    return list(value)


def load_entry_scheme(name: str):
    """The scheme a sweep's entry names (``split_scheme``'s first part): a file by path, read each time, or a
    shipped scheme, parsed once per process (a parse costs about a millisecond, and a small sweep read the
    same shipped file three times: the spec's check, the base car's design check and its chunk).

    Parameters
    ----------
    name : str
        A shipped scheme's name or a scheme file's path.

    Returns
    -------
    fullcar.design.Scheme

    Raises
    ------
    InputError
        As :func:`fullcar.design.load_scheme`.

    Examples
    --------
    >>> load_entry_scheme("comfort") is load_entry_scheme("comfort"), load_entry_scheme("comfort").name
    (True, 'comfort')
    """
    from fullcar.design import load_scheme

    return load_scheme(name) if name.endswith(".toml") else _shipped_scheme(name)


@functools.lru_cache(maxsize=64)
def _shipped_scheme(name: str):
    from fullcar.design import load_scheme

    return load_scheme(name)


def _shipped_active(name: str) -> bool:
    """Whether ``name`` is a shipped actuator scheme: one scheme loaded, not all of them (``scheme_names``
    parses every shipped file, which was a fifth of a small sweep's fixed cost)."""
    try:
        return _shipped_scheme(name).kind == "active"
    except FullcarError:
        return False


def _roads(value, problems: list[str]) -> list[str]:
    from fullcar.road.iso8608 import class_letter

    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        problems.append(f"roads: expected a non-empty list of ISO 8608 classes, got {value!r}"[:300])
        return []
    letters = []
    for road in value:
        try:
            letters.append(class_letter(road))  # "c" and "C" are one road: one case, labelled "C"
        except FullcarError as exc:
            problems.append(f"roads: {exc}")
    if len(set(letters)) != len(letters):
        problems.append(f"roads: a class listed twice (case and spaces do not count): {value!r}"[:300])
    return letters


def _content(path) -> str:
    """SHA-256 of a file's bytes: what a sweep's hash holds for a file it names (renaming keeps it)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _resolve(key: str, value, problems: list[str], files: dict):
    """(generated module, the model's string for the workers) of a model key, or (None, value) with the problem noted.

    A spec ``.toml`` (a user's model) is generated by the model resolver, in
    the driver, before any worker starts: the workers import the generated
    ``.py``, so they need no SymPy. A spec is data, so it never names a
    ``.py`` itself (:func:`fullcar.models.resolve` with ``source``). A spec
    file enters ``files`` by content.
    """
    from fullcar.models import resolve

    if not isinstance(value, str):
        problems.append(f"{key}: expected a model name, a generated module's .py path or a model spec .toml path, "
                        f"got {value!r}")
        return None, value
    if value.endswith(".toml") and not Path(value).is_file():
        problems.append(f"{key}: no model spec file {value!r}")
        return None, value
    try:
        module = resolve(value, source=key)  # a spec is data: it never names a .py to import
    except FullcarError as exc:
        problems.append(str(exc) if str(exc).startswith(f"{key}: ") else f"{key}: {exc}")
        return None, value
    if value.endswith(".toml"):  # the workers import the module generated from it
        files[module.__file__] = _content(value)
        return module, module.__file__
    return module, value


def parse_spec(data: dict, source: str = "<dict>") -> SweepSpec:
    """Validate a spec table (as read from TOML).

    Parameters
    ----------
    data : dict
        The spec (see the module docstring and :mod:`fullcar.sweep.metrics`).
    source : str
        Where it came from, for the messages.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        Listing every problem at once on ``.problems``.

    Examples
    --------
    >>> try:
    ...     parse_spec({"model": "quarter2", "metrics": ["nope"], "speeds": []})
    ... except InputError as exc:
    ...     print(len(exc.problems))
    2
    """
    from fullcar.parameters import default_parameters, validate

    problems: list[str] = []
    if not isinstance(data, dict):
        raise InputError.from_problems(source, [f"expected a table, got {type(data).__name__}"], _PROBLEMS)
    for key in sorted(set(data) - _KEYS):
        problems.append(f"{key}: unknown key (allowed: {', '.join(sorted(_KEYS))})")
    design_module = None
    files: dict[str, str] = {}
    model_spec = data.get("model") if isinstance(data.get("model"), str) and data["model"].endswith(".toml") else None
    module, model = _resolve("model", data.get("model"), problems, files)
    design_model = data.get("design_model", "full7")
    output = data.get("output", "sweep-results")
    if not isinstance(output, str) or not output:
        problems.append(f"output: expected a folder path, got {output!r}")
    chunk = data.get("chunk", 256)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or not 1 <= chunk <= 10**6:
        problems.append(f"chunk: expected an integer in 1..1000000 (cases per task), got {chunk!r}")
    speeds = _speeds(data.get("speeds", [20.0]), problems)
    roads = _roads(data.get("roads", ["C"]), problems)
    schemes = _schemes(data.get("schemes", [PASSIVE]), problems, files)
    if any(s != PASSIVE for s in schemes):
        design_module, design_model = _resolve("design_model", design_model, problems, files)
    rate_cutoff = data.get("rate_cutoff")
    if rate_cutoff is not None and (not _number(rate_cutoff) or not RATE_CUTOFF[0] <= rate_cutoff <= RATE_CUTOFF[1]):
        # Below the road band's lowest temporal frequency (ISO 8608 from 0.011 cycles/m, 0.1 Hz at 9 m/s)
        # the cutoff would remove the road itself, and the rate model's poles would span 10⁸.
        problems.append(f"rate_cutoff: expected a number of Hz from {RATE_CUTOFF[0]:g} to {RATE_CUTOFF[1]:g}, "
                        f"got {rate_cutoff!r}")
    rms_metrics, extra_metrics = parse_metrics(data.get("metrics"), module, problems)
    base = data.get("base", {})
    if not isinstance(base, dict) or not all(_number(v) for v in base.values()):
        problems.append(f"base: expected a table of name = finite number, got {base!r}"[:300])
        base = {}
    grid_in = data.get("grid", {})
    grid = {}
    if not isinstance(grid_in, dict):
        problems.append(f"grid: expected a table of name = axis, got {type(grid_in).__name__}")
    else:
        grid = {name: _grid_axis(name, axis, problems) for name, axis in grid_in.items()}
    sample = _sample(data.get("sample"), problems)
    sampled = list(sample["bounds"]) if sample else []
    for name in sorted(set(grid) & set(sampled)):
        problems.append(f"{name}: both a grid axis and a sampled parameter; give it one of them")
    ties = _ties(data.get("tie"), list(grid) + sampled, base, problems)
    size = _size_problems(grid, sample, len(schemes) * len(roads) * len(speeds), chunk)
    problems += size
    if module is not None:
        names = set(module.PARAMETERS) if hasattr(module, "PARAMETERS") else set(default_parameters(module))
        for where, keys in (("base", base), ("grid", grid), ("sample.bounds", sampled), ("tie", ties)):
            for name in keys:
                if name not in names:
                    problems.append(f"{where}.{name}: unknown parameter of {module.MODEL} "
                                    f"(known: {', '.join(sorted(names))})")
        if not problems:
            problems += _region_problems(module, base, grid, sample, ties, validate)

    if not problems and any(s != PASSIVE for s in schemes):
        problems += _design_problems(module, design_module, base, schemes, speeds[0])
    if problems:
        raise InputError.from_problems(source, problems, _PROBLEMS)
    normal = {"model": model, "design_model": design_model if design_module is not None else None,
              "output": output, "chunk": chunk, "speeds": speeds, "roads": roads, "schemes": schemes,
              "metrics": rms_metrics, "rate_cutoff": None if rate_cutoff is None else float(rate_cutoff),
              "base": {k: float(v) for k, v in base.items()}, "grid": grid, "sample": sample}
    if extra_metrics:  # absent otherwise: a spec of RMS metrics keeps the hash it always had
        normal["extra_metrics"] = extra_metrics
    if ties:  # likewise
        normal["tie"] = ties
    if files:
        normal["files"] = files
    if model_spec is not None:
        normal["model_spec"] = model_spec
    return SweepSpec(normal, source)


def _design_problems(module, design_module, base: dict, schemes: list[str], speed: float) -> list[str]:
    """Why the base car's schemes cannot be designed, if they cannot: a sweep in which every case
    would fail is refused at once (each case's own parameters can still fail on their own)."""
    from fullcar.design import design_problem
    from fullcar.errors import FullcarError, one_line
    from fullcar.parameters import derive_set
    from fullcar.vehicle import Vehicle

    try:
        car = Vehicle(design_module, derive_set(base_set(module, base), design_module, "lump"))
    except FullcarError as exc:
        return [f"design_model: the plant's base set cannot be carried to {design_module.MODEL}: {one_line(exc)}"]
    problems = []
    for entry in schemes:
        if entry == PASSIVE:
            continue
        name, variant = split_scheme(entry)
        try:
            design_problem(car, load_entry_scheme(name), variant=variant or None, speed=speed)
        except FullcarError as exc:
            problems.append(f"schemes: {entry!r} cannot be designed on {design_module.MODEL}: {one_line(exc)}"[:600])
    return problems


def base_set(model, base: dict):
    """The sweep's base parameter set: the default car's set for ``model`` with ``base`` over it.

    A user's model the default car does not map onto (e.g. one with two
    seats) takes its whole set from ``base``, which must then name every
    parameter.

    Parameters
    ----------
    model : str or module
        The plant.
    base : dict
        Name → value, SI units.

    Returns
    -------
    ParameterSet

    Raises
    ------
    InputError
        When the default set does not apply and ``base`` misses parameters.

    Examples
    --------
    >>> base_set("quarter2", {"c_s": 1500.0})["c_s"]
    1500.0
    """
    from fullcar.errors import InputError
    from fullcar.models import resolve
    from fullcar.parameters import Parameter, ParameterSet, default_parameters

    try:
        defaults = default_parameters(model)
    except InputError as exc:
        if exc.problems:  # the carried set breaks the model's rules: no missing rule, so no fallback
            raise
        module = resolve(model)
        missing = [n for n in module.PARAMETERS if n not in base]
        if missing:
            raise InputError(f"base: the default car gives no set for {module.MODEL} ({exc}); give every parameter "
                             f"in [base] (missing: {', '.join(missing)})") from None
        return ParameterSet(module.MODEL, [Parameter(n, float(base[n]), module.UNITS.get(n, ""), "sweep base")
                                           for n in module.PARAMETERS])
    return defaults.with_values(base)


def _region_problems(module, base, grid, sample, ties, validate) -> list[str]:
    """Each axis end, with the base set and the ties, must be a valid parameter set (e.g. masses > 0, dampers ≥ 0)."""
    problems = []
    try:
        start = dict(base_set(module, base))
    except FullcarError as exc:
        return [str(exc)]
    ends = [("base", {})]
    ends += [(f"grid.{n}", {n: v}) for n, axis in grid.items() for v in sorted({min(axis), max(axis)})]
    if sample:
        ends += [(f"sample.bounds.{n}", {n: v}) for n, pair in sample["bounds"].items() for v in sorted(set(pair))]
    for where, change in ends:
        change |= {n: rule["scale"] * change[rule["as"]] for n, rule in ties.items() if rule["as"] in change}
        try:
            validate(start | change, module, source=where)
        except InputError as exc:
            problems += [f"{where}: {p}" for p in exc.problems]
    return problems


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec file (TOML).

    Parameters
    ----------
    path : str or Path
        The spec file.

    Returns
    -------
    SweepSpec

    Examples
    --------
    >>> from pathlib import Path
    >>> _ = Path("sweep.toml").write_text('model = "quarter2"\\nmetrics = ["tyre_deflection"]\\n')
    >>> load_spec("sweep.toml").model
    'quarter2'
    """
    from fullcar.files import read_toml

    return parse_spec(read_toml(path, _PROBLEMS), str(path))
