"""Optional dependencies: imported when a call needs them, one clear error when one is missing."""

from __future__ import annotations

from fullcar.errors import MissingDependencyError

__all__ = ["pandas"]


def pandas():
    """The pandas module, for the ``to_pandas()`` methods; it is the ``fullcar[pandas]`` extra.

    Returns
    -------
    module
        ``pandas``, imported on first use.

    Raises
    ------
    MissingDependencyError
        pandas is not installed; the message names the extra to install.

    Examples
    --------
    >>> from fullcar.errors import MissingDependencyError
    >>> from fullcar.optional import pandas
    >>> try:
    ...     frame = pandas().DataFrame({"speed [m/s]": [20.0]})
    ...     print(frame.columns[0])
    ... except MissingDependencyError as error:  # without the extra: one clear message
    ...     print("speed [m/s]" if "fullcar[pandas]" in str(error) else error)
    speed [m/s]
    """
    try:
        import pandas as module
    except ImportError:
        raise MissingDependencyError("to_pandas: needs pandas, which is not installed; install the extra with "
                                     "pip install 'fullcar[pandas]'") from None
    return module
