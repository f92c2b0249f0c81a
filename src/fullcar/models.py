"""Which generated module a model argument means: a shipped name, a module, a module's file, or a spec.

Everything that takes a model (:class:`~fullcar.vehicle.Vehicle`, parameter
validation, ``export``, sweeps, the CLI) resolves it here, so a user's
generated module works wherever a shipped one does. A user's spec ``.toml``
path needs the symbolic layer to become a module: only then, and only here
in the runtime, is :mod:`fullcar.derive` imported.

Modules loaded from files are remembered by their ``MODEL`` name, so that a
parameter set that names a user's model (``[set] model = "mycar"``) finds it
once the model has been resolved in this process.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

from fullcar.errors import InputError

__all__ = ["resolve", "is_generated_module", "load_module_file", "shipped_names"]

#: What a generated module must provide for the runtime to use it.
_REQUIRED = ("MODEL", "PARAMETERS", "COORDINATES", "STATES", "INPUTS", "ROAD_INPUTS", "OUTPUTS", "UNITS",
             "PARAMETER_KINDS", "PARAMETER_RANGES", "BODIES", "CORNERS", "SEATS", "LENGTHS",
             "state_space", "state_space_batch", "second_order", "output_matrices", "road_input_positions")
_USER_MODULES: dict[str, ModuleType] = {}


def shipped_names() -> tuple[str, ...]:
    """Names of the generated modules shipped in :mod:`fullcar.generated`.

    Returns
    -------
    tuple of str
        The shipped model names, e.g. ``"quarter2"`` and ``"full8"``.

    Examples
    --------
    >>> from fullcar.models import shipped_names
    >>> print(sorted(shipped_names()))
    ['full7', 'full8', 'half4', 'half5', 'pitch2', 'quarter2']
    """
    from fullcar.generated import MODELS

    return MODELS


def is_generated_module(module: object) -> bool:
    """True when ``module`` has everything the runtime reads from a generated model module.

    Parameters
    ----------
    module : object
        Anything; only a module object can qualify.

    Returns
    -------
    bool
        Whether ``module`` provides the metadata (``MODEL``, ``STATES``,
        ``CORNERS``, ...) and builders (``state_space``, ...) of a generated model.

    Examples
    --------
    >>> import math
    >>> from fullcar.generated import quarter2
    >>> from fullcar.models import is_generated_module
    >>> print(is_generated_module(quarter2), is_generated_module(math))
    True False
    """
    return isinstance(module, ModuleType) and all(hasattr(module, name) for name in _REQUIRED)


def _register(module: ModuleType, where: str) -> ModuleType:
    name = module.MODEL
    if name in shipped_names():
        shipped = sys.modules.get(f"fullcar.generated.{name}")
        if shipped is None:
            from fullcar.generated import load

            shipped = load(name)
        if module is not shipped:
            raise InputError(f"model: {where} declares the name {name!r} of a shipped model; "
                             "give it another [model] name in its spec and regenerate")
        return module
    known = _USER_MODULES.get(name)
    if known is not None and known is not module and getattr(known, "SPEC_SHA256", None) != getattr(module, "SPEC_SHA256", ""):
        raise InputError(f"model: {where} is named {name!r}, like {known.__file__}, loaded earlier; "
                         "from another spec; two different models need different names")
    _USER_MODULES[name] = module
    return module


def load_module_file(path: str | Path) -> ModuleType:
    """Import the generated module in file ``path`` (a ``.py`` that ``fullcar generate`` wrote).

    Parameters
    ----------
    path : str or os.PathLike
        The generated module's ``.py`` file. It is imported under a private
        name, once per file, and remembered by its ``MODEL`` name.

    Returns
    -------
    module
        The generated model module.

    Raises
    ------
    InputError
        When the file is missing, fails to import or is not a generated model
        module (naming what it lacks).

    Examples
    --------
    A user's model (here a renamed copy of the shipped quarter car) loads from
    its file, and from then on resolves by its name too:

    >>> import tempfile
    >>> from pathlib import Path
    >>> from fullcar.generated import quarter2
    >>> from fullcar.models import load_module_file, resolve
    >>> text = Path(quarter2.__file__).read_text().replace("MODEL = 'quarter2'", "MODEL = 'myquarter'")
    >>> path = Path(tempfile.mkdtemp()) / "myquarter.py"
    >>> _ = path.write_text(text)
    >>> module = load_module_file(path)
    >>> print(module.MODEL, module.STATES, resolve("myquarter") is module)
    myquarter ('z_s', 'z_u', 'z_s_dot', 'z_u_dot') True
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"model: no file {str(path)!r}")
    resolved = path.resolve()
    # One module per file, under a name no import statement can reach.
    key = f"_fullcar_user_model_{hashlib.sha256(str(resolved).encode()).hexdigest()[:16]}"
    module = sys.modules.get(key)
    if module is None:
        spec = importlib.util.spec_from_file_location(key, resolved)
        if spec is None or spec.loader is None:
            raise InputError(f"model: cannot import {str(path)!r} (expected a generated .py module)")
        module = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(module)
        except Exception as exc:  # a foreign or broken file: report it, do not crash
            raise InputError(f"model: {str(path)!r} failed to import: {type(exc).__name__}: {exc}") from None
        sys.modules[key] = module
    if not is_generated_module(module):
        missing = [n for n in _REQUIRED if not hasattr(module, n)]
        raise InputError(f"model: {str(path)!r} is not a module generated by this fullcar "
                         f"(missing {', '.join(missing)}); regenerate it with `fullcar generate`")
    return _register(module, repr(str(path)))


def resolve(model: object) -> ModuleType:
    """The generated module ``model`` means.

    Parameters
    ----------
    model : str, os.PathLike or module
        A shipped model name (``"full8"``), the name of a user model resolved
        earlier in this process, a generated module's ``.py`` path, a user's
        model spec ``.toml`` path (generated, checked and imported on every
        call; this loads the symbolic layer), or the module itself.

    Returns
    -------
    module
        The generated model module (``MODEL``, ``STATES``, ``state_space``, ...).

    Raises
    ------
    InputError
        For anything else, naming what is accepted; for a spec that breaks a
        rule, listing every problem.

    Examples
    --------
    >>> from fullcar.models import resolve
    >>> full8 = resolve("full8")
    >>> print(full8.MODEL, len(full8.STATES), len(full8.INPUTS))
    full8 16 4
    """
    if isinstance(model, ModuleType):
        if not is_generated_module(model):
            raise InputError(f"model: module {model.__name__!r} is not a generated model module")
        return _register(model, f"module {model.__name__!r}")
    if isinstance(model, (str, Path)) and str(model).endswith(".toml"):
        from fullcar.derive.writing import module_from_spec

        return module_from_spec(model)
    if isinstance(model, Path) or (isinstance(model, str) and model.endswith(".py")):
        return load_module_file(model)
    if isinstance(model, str):
        if model in shipped_names():
            from fullcar.generated import load

            return load(model)
        if model in _USER_MODULES:
            return _USER_MODULES[model]
    raise InputError(f"model: no generated model {model!r} (available: {', '.join(shipped_names())}; "
                     "or a generated module's .py path, or a model spec .toml path)")
