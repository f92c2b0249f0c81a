"""Optional dependencies: imported when a call needs them, one clear error when one is missing."""

from __future__ import annotations

from fullcar.errors import MissingDependencyError

__all__ = ["pandas"]


def pandas():
    """The pandas module, for the ``to_pandas()`` methods; it is the ``fullcar[pandas]`` extra."""
    try:
        import pandas as module
    except ImportError:
        raise MissingDependencyError("to_pandas: needs pandas, which is not installed; install the extra with "
                                     "pip install 'fullcar[pandas]'") from None
    return module
