"""Every public function and class of the runtime has a numpydoc docstring with
Parameters, Returns and an Examples section, and every example runs.

The sections are checked by numpydoc's own validator (``numpydoc.validate``),
the reference the Sphinx site renders with, not by a regular expression of
ours; the examples run through the standard library's ``doctest`` runner.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import os
import pkgutil
import re

import pytest

import fullcar

# The command line's interface is its --help text (tested in test_docs.py), not
# the Python function behind it.
INTERNAL = {"fullcar.cli", "fullcar.__main__"}

# numpydoc's codes for what the issue asks of every public callable: a
# docstring (GL08), each parameter named and described (PR01, PR02, PR07), a
# Returns or Yields section when something is returned (RT01, YD01) and an
# Examples section (EX01).  Style codes (summary punctuation, See Also,
# capitalisation) are left to review.
REQUIRED = {"GL08", "PR01", "PR02", "PR07", "RT01", "YD01", "EX01"}

# Examples that build a vehicle or design a controller need a second or so;
# doctests of one module together must stay within this budget of the suite.
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def public_modules() -> list[str]:
    """The runtime's importable modules, excluding the generator, the generated
    models (whose docstrings the generator writes) and private modules."""
    names = ["fullcar"]
    for info in pkgutil.walk_packages(fullcar.__path__, "fullcar."):
        parts = info.name.split(".")
        if parts[1] in {"derive", "generated"} or any(part.startswith("_") for part in parts):
            continue
        if info.name not in INTERNAL:
            names.append(info.name)
    return sorted(names)


def public_callables(module) -> list[tuple[str, object]]:
    """(qualified name, object) of the functions and classes a module defines
    and exports: its ``__all__`` if it has one, else its non-underscore names."""
    exported = getattr(module, "__all__", None)
    if exported is None:
        exported = [name for name in vars(module) if not name.startswith("_")]
    found = []
    for name in exported:
        obj = getattr(module, name, None)
        target = inspect.unwrap(obj) if callable(obj) else obj  # functools.lru_cache and other wrappers
        if (inspect.isfunction(target) or inspect.isclass(target)) and target.__module__ == module.__name__:
            found.append((f"{module.__name__}.{name}", obj))
    return found


def attributes_cover(obj, message: str) -> bool:
    """True when numpydoc's PR01 complaint about a class names only fields that
    its Attributes section documents (result objects document their fields as
    attributes, the numpydoc convention for classes users do not construct)."""
    missing = re.findall(r"'([A-Za-z_][A-Za-z0-9_]*)'", message)
    doc = inspect.getdoc(obj) or ""
    section = re.search(r"^Attributes\n-+\n(.*?)(?:^\S[^\n]*\n-+\n|\Z)", doc, re.S | re.M)
    if not section:
        return False
    documented = set(re.findall(r"^([A-Za-z_][A-Za-z0-9_]*)\s*(?::|$)", section.group(1), re.M))
    return bool(missing) and set(missing) <= documented


MODULES = public_modules()


@pytest.mark.parametrize("module_name", MODULES)
def test_public_callables_have_parameters_returns_and_examples(module_name):
    """numpydoc.validate finds no missing docstring, undocumented parameter,
    missing Returns or missing Examples in any public callable of the module."""
    validate = pytest.importorskip("numpydoc.validate", reason="numpydoc is not installed (pip install -e '.[docs]')")
    module = importlib.import_module(module_name)
    problems = []
    for qualified, obj in public_callables(module):
        for code, message in validate.validate(qualified)["errors"]:
            if code not in REQUIRED:
                continue
            if code == "PR01" and inspect.isclass(obj) and attributes_cover(obj, message):
                continue
            problems.append(f"{qualified}: {code} {message}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("module_name", MODULES)
def test_docstring_examples_run(module_name, tmp_path, monkeypatch):
    """Every Examples section of the module runs under doctest and prints what
    it shows (ELLIPSIS and NORMALIZE_WHITESPACE; no other leniency)."""
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("FULLCAR_CACHE", str(tmp_path / "cache"))
    module = importlib.import_module(module_name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    tests = [test for test in finder.find(module, module_name) if test.examples]
    assert tests or not public_callables(module), f"{module_name} exports callables but has no examples"
    failures = []
    for test in tests:
        output: list[str] = []
        result = runner.run(test, out=output.append, clear_globs=True)
        if result.failed:
            failures.append("".join(output))
    assert not failures, "\n".join(failures)[-8000:]


def test_inventory_sees_the_known_public_api():
    """The inventory is not vacuous: it reaches the design, analysis and sweep
    entry points that the issues fix as contracts."""
    names = {name for module in MODULES for name, _ in public_callables(importlib.import_module(module))}
    for contract in ["fullcar.design.synthesis.design", "fullcar.analysis.covariance.covariance_rms",
                     "fullcar.sweep.run.run", "fullcar.vehicle.Vehicle", "fullcar.analysis.events.road_event_response"]:
        assert contract in names, contract
    assert os.path.basename(fullcar.__file__) == "__init__.py"
