"""The exception types of fullcar, in one place.

Every error fullcar raises on bad input derives from :class:`FullcarError`, so a
caller can catch the whole family at once, and also from the matching built-in
(``ValueError``, ``TypeError`` or ``OSError``), so that ``except ValueError``
keeps working. Errors that can list several problems (a model spec, a parameter
set) collect them all and raise once; the individual problems stay available
on ``.problems`` for programs. The contract, and which input gives which
error, is written down in ``docs/errors.md``.
"""

from __future__ import annotations

__all__ = [
    "FullcarError",
    "ExpressionError",
    "SpecError",
    "PaperError",
    "ParameterError",
    "ShapeError",
    "InputError",
    "GenerationError",
    "DesignError",
    "MissingDependencyError",
    "SchemeError",
    "SweepSpecError",
    "UsageError",
    "ArgumentTypeError",
    "FileError",
    "NumericalError",
    "one_line",
]


class FullcarError(Exception):
    """Base class of every error that fullcar raises on purpose."""


class ExpressionError(FullcarError, ValueError):
    """An arithmetic expression in a spec could not be parsed.

    Parameters
    ----------
    text : str
        The expression as written.
    column : int
        1-based column of the offending character, or 0 when the expression as
        a whole is at fault.
    reason : str
        What is wrong and what is allowed.
    """

    def __init__(self, text: str, column: int, reason: str):
        self.text = text
        self.column = column
        self.reason = reason
        where = f" at column {column}" if column else ""
        super().__init__(f"{reason}{where} in expression {text!r}")


class _ProblemList(FullcarError, ValueError):
    """An error carrying a list of independent problems, all reported at once."""

    heading = "problems"

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = list(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        count = len(self.problems)
        super().__init__(f"{source}: {count} {self.heading}:\n{lines}")


class SpecError(_ProblemList):
    """A model spec is malformed. ``problems`` lists every rule it breaks."""

    heading = "problem(s) in model spec"


class PaperError(_ProblemList):
    """The transcription of the paper's printed equations cannot be read."""

    heading = "problem(s) in the transcription of the printed equations"


class ParameterError(_ProblemList):
    """A parameter set is missing names, has unknown names or bad values.

    Not a ``KeyError``: that would quote the message in ``str()``.
    """

    heading = "problem(s) with the parameters"


class ShapeError(FullcarError, ValueError):
    """An array has the wrong shape, e.g. "A: expected (16, 16), got (16, 14)"."""


class InputError(FullcarError, ValueError):
    """A function argument is out of range: the message names the argument,
    the value given and what is allowed."""


class ArgumentTypeError(FullcarError, TypeError):
    """A function argument has the wrong type: the message names the argument,
    the type given and the types allowed."""


class UsageError(FullcarError, ValueError):
    """A command-line argument is missing, unknown or malformed, or two flags
    conflict (e.g. "--format mat writes a binary file: give -o FILE.mat")."""


class FileError(FullcarError, OSError):
    """A file or folder cannot be read or written: the message names the path,
    what is wrong with it and, where it helps, the fix.

    ``path`` is the file in question. Being an ``OSError``, it is caught by
    ``except OSError``; its ``errno`` is that of the underlying failure, if any.
    """

    def __init__(self, path, reason: str, errno: int | None = None):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")
        self.errno = errno
        self.strerror = reason  # what code that formats OSError.strerror shows
        self.filename = self.path

    def __str__(self) -> str:  # OSError would otherwise format (errno, strerror)
        return f"{self.path}: {self.reason}"

    def __reduce__(self):
        return type(self), (self.path, self.reason, self.errno)


class NumericalError(FullcarError, ValueError):
    """A problem that is valid on paper cannot be computed in double precision
    (stiffness ratios beyond 1e10, LQ weights that make the Riccati equation
    singular): the message says what was checked, its value and the bound."""


class GenerationError(FullcarError, RuntimeError):
    """Generated code is stale or could not be written."""


class DesignError(FullcarError, ValueError):
    """A control design is ill-posed: weights that are not semi-definite, a
    plant that cannot be stabilised, or a Riccati solution that fails its check."""
def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line: a problem list becomes
    "source: N heading: first; second; ..."."""
    if isinstance(exc, _ProblemList):
        return f"{exc.source}: {len(exc.problems)} {exc.heading}: " + "; ".join(exc.problems)
    return "; ".join(part.strip() for part in str(exc).splitlines() if part.strip())


class MissingDependencyError(FullcarError, ImportError):
    """An optional dependency a call needs is not installed; the message names the extra to install."""


class SchemeError(_ProblemList, InputError):
    """A control scheme file is malformed. ``problems`` lists every rule it breaks."""

    heading = "problem(s) in the control scheme"


class SweepSpecError(_ProblemList, InputError):
    """A sweep spec is malformed. ``problems`` lists every rule it breaks."""

    heading = "problem(s) in the sweep spec"
