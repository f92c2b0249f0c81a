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
    """Base class of every error that fullcar raises on purpose.

    Examples
    --------
    One ``except`` clause catches every error of fullcar, here an unknown
    ISO 8608 road class:

    >>> from fullcar.errors import FullcarError
    >>> from fullcar.road.iso8608 import class_gd0
    >>> try:
    ...     class_gd0("Z")
    ... except FullcarError as exc:
    ...     print(type(exc).__name__)
    InputError
    """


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

    Examples
    --------
    >>> from fullcar.errors import ExpressionError
    >>> print(ExpressionError("a + * b", 5, "unexpected '*'"))
    unexpected '*' at column 5 in expression 'a + * b'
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
    """A model spec is malformed. ``problems`` lists every rule it breaks.

    Parameters
    ----------
    source : str
        Where the problems are: a file path or a short description of the input.
    problems : list of str
        Every problem found, one sentence each; kept on ``.problems``.

    Examples
    --------
    >>> from fullcar.errors import SpecError
    >>> exc = SpecError("mycar.toml", ["[model] name is missing", "body 'cab' has no mass"])
    >>> print(len(exc.problems), isinstance(exc, ValueError))
    2 True
    >>> print(exc)  # doctest: +ELLIPSIS
    mycar.toml: 2 ...:
      - [model] name is missing
      - body 'cab' has no mass
    """

    heading = "problem(s) in model spec"


class PaperError(_ProblemList):
    """The transcription of the paper's printed equations cannot be read.

    Parameters
    ----------
    source : str
        Where the problems are: a file path or a short description of the input.
    problems : list of str
        Every problem found, one sentence each; kept on ``.problems``.

    Examples
    --------
    >>> from fullcar.errors import PaperError
    >>> exc = PaperError("li_chen.toml", ["equation 3 has no left side", "unknown symbol 'q9'"])
    >>> print(len(exc.problems), isinstance(exc, ValueError))
    2 True
    >>> print(exc)  # doctest: +ELLIPSIS
    li_chen.toml: 2 ...:
      - equation 3 has no left side
      - unknown symbol 'q9'
    """

    heading = "problem(s) in the transcription of the printed equations"


class ParameterError(_ProblemList):
    """A parameter set is missing names, has unknown names or bad values.

    Not a ``KeyError``: that would quote the message in ``str()``.

    Parameters
    ----------
    source : str
        Where the problems are: a file path or a short description of the input.
    problems : list of str
        Every problem found, one sentence each; kept on ``.problems``.

    Examples
    --------
    >>> from fullcar.errors import ParameterError
    >>> exc = ParameterError("car.toml", ["m1: missing", "k2: -1 N/m is not positive"])
    >>> print(len(exc.problems), isinstance(exc, ValueError))
    2 True
    >>> print(exc)  # doctest: +ELLIPSIS
    car.toml: 2 ...:
      - m1: missing
      - k2: -1 N/m is not positive
    """

    heading = "problem(s) with the parameters"


class ShapeError(FullcarError, ValueError):
    """An array has the wrong shape, e.g. "A: expected (16, 16), got (16, 14)".

    Examples
    --------
    >>> from fullcar.errors import ShapeError
    >>> exc = ShapeError("A: expected (16, 16), got (16, 14)")
    >>> print(isinstance(exc, ValueError), exc)
    True A: expected (16, 16), got (16, 14)
    """


class InputError(FullcarError, ValueError):
    """A function argument is out of range: the message names the argument,
    the value given and what is allowed.

    Examples
    --------
    >>> from fullcar.errors import InputError
    >>> from fullcar.road.iso8608 import class_gd0
    >>> try:
    ...     class_gd0("Z")
    ... except InputError as exc:
    ...     print(isinstance(exc, ValueError))
    True
    """


class ArgumentTypeError(FullcarError, TypeError):
    """A function argument has the wrong type: the message names the argument,
    the type given and the types allowed.

    Examples
    --------
    >>> from fullcar.errors import ArgumentTypeError
    >>> exc = ArgumentTypeError("speed: expected a number, got str")
    >>> print(isinstance(exc, TypeError), exc)
    True speed: expected a number, got str
    """


class UsageError(FullcarError, ValueError):
    """A command-line argument is missing, unknown or malformed, or two flags
    conflict (e.g. "--format mat writes a binary file: give -o FILE.mat").

    Examples
    --------
    >>> from fullcar.errors import UsageError
    >>> print(UsageError("--format mat writes a binary file: give -o FILE.mat"))
    --format mat writes a binary file: give -o FILE.mat
    """


class FileError(FullcarError, OSError):
    """A file or folder cannot be read or written: the message names the path,
    what is wrong with it and, where it helps, the fix.

    ``path`` is the file in question. Being an ``OSError``, it is caught by
    ``except OSError``; its ``errno`` is that of the underlying failure, if any.

    Parameters
    ----------
    path : str or os.PathLike
        The file or folder in question.
    reason : str
        What is wrong with it and, where it helps, the fix.
    errno : int, optional
        The ``errno`` of the underlying ``OSError``, if there was one.

    Examples
    --------
    >>> import errno
    >>> from fullcar.errors import FileError
    >>> exc = FileError("out/gain.json", "folder does not exist", errno.ENOENT)
    >>> print(exc, isinstance(exc, OSError), exc.errno == errno.ENOENT)
    out/gain.json: folder does not exist True True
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
    singular): the message says what was checked, its value and the bound.

    Examples
    --------
    >>> from fullcar.errors import NumericalError
    >>> exc = NumericalError("stiffness ratio 3.0e+11 exceeds 1e10")
    >>> print(isinstance(exc, ValueError), exc)
    True stiffness ratio 3.0e+11 exceeds 1e10
    """


class GenerationError(FullcarError, RuntimeError):
    """Generated code is stale or could not be written.

    Examples
    --------
    >>> from fullcar.errors import GenerationError
    >>> exc = GenerationError("generated/full8.py is stale: run `fullcar generate full8`")
    >>> print(isinstance(exc, RuntimeError))
    True
    """


class DesignError(FullcarError, ValueError):
    """A control design is ill-posed: weights that are not semi-definite, a
    plant that cannot be stabilised, or a Riccati solution that fails its check.

    Examples
    --------
    >>> from fullcar.errors import DesignError
    >>> exc = DesignError("Q: not positive semi-definite (smallest eigenvalue -1.0)")
    >>> print(isinstance(exc, ValueError))
    True
    """
def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line: a problem list becomes
    "source: N heading: first; second; ...".

    Parameters
    ----------
    exc : BaseException
        Any exception; fullcar's problem lists are joined with "; ".

    Returns
    -------
    str
        The message without line breaks, as the command line prints it.

    Examples
    --------
    >>> from fullcar.errors import ParameterError, one_line
    >>> print(one_line(ParameterError("car.toml", ["m1: missing", "k2: not positive"])))
    car.toml: 2 problem(s) with the parameters: m1: missing; k2: not positive
    """
    if isinstance(exc, _ProblemList):
        return f"{exc.source}: {len(exc.problems)} {exc.heading}: " + "; ".join(exc.problems)
    return "; ".join(part.strip() for part in str(exc).splitlines() if part.strip())


class MissingDependencyError(FullcarError, ImportError):
    """An optional dependency a call needs is not installed; the message names the extra to install.

    Examples
    --------
    >>> from fullcar.errors import MissingDependencyError
    >>> exc = MissingDependencyError("to_pandas() needs pandas: pip install 'fullcar[pandas]'")
    >>> print(isinstance(exc, ImportError))
    True
    """


class SchemeError(_ProblemList, InputError):
    """A control scheme file is malformed. ``problems`` lists every rule it breaks.

    Parameters
    ----------
    source : str
        Where the problems are: a file path or a short description of the input.
    problems : list of str
        Every problem found, one sentence each; kept on ``.problems``.

    Examples
    --------
    >>> from fullcar.errors import SchemeError
    >>> exc = SchemeError("comfort.toml", ["weights: unknown output 'y99'", "rho: must be positive"])
    >>> print(len(exc.problems), isinstance(exc, ValueError))
    2 True
    >>> print(exc)  # doctest: +ELLIPSIS
    comfort.toml: 2 ...:
      - weights: unknown output 'y99'
      - rho: must be positive
    """

    heading = "problem(s) in the control scheme"


class SweepSpecError(_ProblemList, InputError):
    """A sweep spec is malformed. ``problems`` lists every rule it breaks.

    Parameters
    ----------
    source : str
        Where the problems are: a file path or a short description of the input.
    problems : list of str
        Every problem found, one sentence each; kept on ``.problems``.

    Examples
    --------
    >>> from fullcar.errors import SweepSpecError
    >>> exc = SweepSpecError("sweep.toml", ["speeds: empty", "roads: unknown class 'Z'"])
    >>> print(len(exc.problems), isinstance(exc, ValueError))
    2 True
    >>> print(exc)  # doctest: +ELLIPSIS
    sweep.toml: 2 ...:
      - speeds: empty
      - roads: unknown class 'Z'
    """

    heading = "problem(s) in the sweep spec"
