"""Layers go one way.

The runtime's layers hold: every import, at module level and inside functions,
goes down the layer table of ``docs/api/internals.rst`` ("Layers"). The import
graph is read from the source with :mod:`ast` (nothing is imported), so an
import hidden in a function body or under ``if TYPE_CHECKING`` counts like any
other. Importing the runtime and the generated modules loads neither SymPy nor
Jinja2.
"""

from __future__ import annotations

import ast
import functools
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "src" / "fullcar"

#: Ground floor first. A unit is a top-level module or subpackage of ``fullcar``.
LAYERS = (
    ("base", {"errors", "validation", "files", "optional", "schema"}),
    ("numerics", {"linalg"}),
    ("road", {"road"}),
    ("model", {"models", "parameters", "limits", "set_rules", "data", "vehicle", "modes", "comfort", "generated"}),
    ("loop", {"loop"}),
    ("analysis", {"analysis"}),
    ("design", {"design"}),
    ("apps", {"sweep", "paper", "export", "cli"}),
)
LAYER_OF = {unit: level for level, (_, units) in enumerate(LAYERS) for unit in units}
#: Who may import the symbolic derivation (SymPy): the apps that run it, and the model resolver
#: (lazily, to generate a user's ``.toml`` spec).
DERIVE_USERS = {"cli", "paper", "models"}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in ``path``, relative imports resolved.

    Three spellings count besides ``import`` statements: a name from the flat
    namespace (``from fullcar import evaluate`` imports the module that
    defines it), a bare ``import fullcar`` (the whole facade, recorded as
    ``fullcar``), and ``importlib.import_module("fullcar...")`` with a literal
    (or the literal head of an f-string).
    """
    import fullcar

    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            # ``from fullcar.paper import report`` imports the module ``fullcar.paper.report``, not the
            # package's face; ``from fullcar import road`` likewise the unit ``road``; ``from fullcar import
            # evaluate`` the flat name's home.
            names = []
            for alias in node.names:
                if target == "fullcar" and alias.name in fullcar._HOMES:
                    names.append(fullcar._HOMES[alias.name])
                elif f"{target}.{alias.name}" in _known_modules() or target == "fullcar":
                    names.append(f"{target}.{alias.name}")
            found += [(node.lineno, name) for name in names or [target]]
        elif isinstance(node, ast.Call) and node.args and getattr(node.func, "attr", getattr(node.func, "id", None)) \
                == "import_module":
            head = node.args[0]
            if isinstance(head, ast.JoinedStr) and head.values and isinstance(head.values[0], ast.Constant):
                head = head.values[0]
            if isinstance(head, ast.Constant) and isinstance(head.value, str):
                found.append((node.lineno, head.value.rstrip(".")))
    return found


def _unit(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "fullcar" or len(parts) < 2:
        return None
    return "derive" if parts[1] == "derive" else parts[1]


def _graph():
    """(edges between units, edges between modules, derive importers, upward imports)."""
    units, modules, derive, upward = {}, {}, set(), []
    for path in sorted(ROOT.rglob("*.py")):
        source = _module_name(path)
        here = _unit(source)
        for line, target in _imports(path):
            where = f"{path.relative_to(ROOT.parent)}:{line}"
            if target == "fullcar" and here is not None:
                upward.append(f"{where}: {here} imports the flat namespace `fullcar` (import the defining module)")
                continue
            there = _unit(target)
            if there is None or here is None:
                continue
            if there == "derive":
                derive.add((here, where))
                continue
            if there == here:
                if target in _known_modules() and target != source:
                    modules.setdefault(source, set()).add(target)
                continue
            units.setdefault(here, set()).add(there)
            if target in _known_modules():
                modules.setdefault(source, set()).add(target)
            if there in LAYER_OF and here in LAYER_OF and LAYER_OF[there] > LAYER_OF[here]:
                upward.append(f"{where}: {here} ({LAYERS[LAYER_OF[here]][0]}) imports {target} "
                              f"({LAYERS[LAYER_OF[there]][0]})")
    return units, modules, derive, upward


def _known_modules() -> frozenset[str]:
    return _modules_below(ROOT)


@functools.lru_cache(maxsize=4)
def _modules_below(root: Path) -> frozenset[str]:
    return frozenset(_module_name(p) for p in root.rglob("*.py"))


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one member (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in list(edges):
        if v not in index:
            visit(v)
    return out


def test_every_runtime_unit_has_a_layer():
    units = {_unit(_module_name(p)) for p in ROOT.rglob("*.py")} - {None}
    assert units - set(LAYER_OF) == set()


def test_no_import_goes_up_a_layer():
    assert _graph()[3] == []


def test_no_cycle_between_units_or_modules():
    units, modules, _, _ = _graph()
    assert _cycles(units) == []
    assert _cycles(modules) == []


def test_only_the_apps_and_the_model_resolver_import_derive():
    users = {where for unit, where in _graph()[2] if unit not in DERIVE_USERS}
    assert users == set()


def test_the_check_sees_imports_inside_functions(tmp_path, monkeypatch):
    """The reader is not blind to the hidden kind: an import in a function body, resolved relatively."""
    package = tmp_path / "fullcar" / "road"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "hidden.py").write_text(
        "def f():\n    from ..design import thing\n    return thing\n\n"
        "def g():\n    from fullcar import compare\n    return compare\n\n"
        "def h():\n    import importlib\n    return importlib.import_module('fullcar.sweep')\n\n"
        "def i():\n    import fullcar\n    return fullcar.evaluate\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path / "fullcar")
    found = {target for _, target in _imports(package / "hidden.py") if target.startswith("fullcar")}
    assert found == {"fullcar.design", "fullcar.design.compare", "fullcar.sweep", "fullcar"}
    upward = _graph()[3]
    assert any("road (road) imports fullcar.design (design)" in up for up in upward)
    assert any("road (road) imports fullcar.design.compare (design)" in up for up in upward)
    assert any("road (road) imports fullcar.sweep (apps)" in up for up in upward)
    assert any("imports the flat namespace" in up for up in upward)


@pytest.mark.parametrize("unit", sorted(DERIVE_USERS))
def test_derive_users_are_real_units(unit):
    assert unit in LAYER_OF

CODE = """
import importlib, pkgutil, sys
import fullcar
import fullcar.generated as g
for m in pkgutil.iter_modules(g.__path__):
    importlib.import_module(f"fullcar.generated.{m.name}")
# Every runtime module (the derive package is mapped elsewhere and skipped).
for m in pkgutil.walk_packages(fullcar.__path__, "fullcar."):
    if not m.name.startswith(("fullcar.derive", "fullcar.generated")):
        importlib.import_module(m.name)
loaded = [m for m in ("sympy", "jinja2", "fullcar.derive") if m in sys.modules]
print(",".join(loaded))
"""


@pytest.mark.slow
def test_runtime_and_generated_modules_do_not_load_sympy_or_jinja2():
    """Imports every runtime module and every generated module in a fresh interpreter."""
    result = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == ""


def test_every_runtime_subpackage_is_packaged():
    """A wheel holds only the packages pyproject lists: every folder with an
    __init__.py under src/fullcar must be among them."""
    import tomllib

    root = Path(__file__).resolve().parents[1]
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"fullcar" + "".join(f".{p}" for p in init.parent.relative_to(root / "src" / "fullcar").parts)
             for init in (root / "src" / "fullcar").rglob("__init__.py")}
    assert found <= listed, f"not packaged: {sorted(found - listed)}"


def test_flat_names_are_the_objects_their_modules_define():
    """A flat name is the object under its own name in the module that defines it: no alias, no copy."""
    import importlib

    import fullcar

    for name in fullcar.__all__:
        if name == "__version__":
            continue
        value = getattr(fullcar, name)
        assert getattr(importlib.import_module(value.__module__), name) is value, name
    with pytest.raises(AttributeError, match="no attribute 'nosuch'"):
        fullcar.nosuch  # noqa: B018


def test_every_runtime_unit_is_reachable_as_an_attribute():
    import fullcar

    on_disk = {_unit(_module_name(p)) for p in ROOT.rglob("*.py")} - {None}
    assert on_disk | {"generated", "derive"} == set(fullcar._SUBMODULES)


@pytest.mark.slow
def test_a_fresh_fullcar_reaches_its_packages_without_an_import():
    """``import fullcar; fullcar.design.design`` works in a new interpreter (lazy, by PEP 562)."""
    code = ("import fullcar\n"
            "assert fullcar.design.design.__module__ == 'fullcar.design.synthesis'\n"
            "assert fullcar.road.step.__module__ == 'fullcar.road.events'\n"
            "assert fullcar.loop.ClosedLoop.__module__ == 'fullcar.loop'\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@pytest.mark.slow
def test_import_fullcar_loads_no_numpy():
    """The flat namespace is lazy: ``import fullcar`` alone imports nothing numerical."""
    code = "import sys, fullcar; print(sorted(m for m in ('numpy', 'scipy', 'control', 'matplotlib') if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
