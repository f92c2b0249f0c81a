"""The exception types of fullcar, in one place: one class per kind of failure.

Every error fullcar raises on purpose derives from :class:`FullcarError`, so a
caller can catch the whole family at once, and also from the matching built-in
(``ValueError``, ``TypeError``, ``OSError``, ``ImportError`` or
``RuntimeError``), so that ``except ValueError`` keeps working. The command line
exits with status 2 for any of them (``docs/errors.md``).

An input that can break several rules at once (a model spec, a parameter set,
a control scheme, a sweep spec, a transcription of printed equations) is
checked whole and gets one error listing every problem
(:meth:`FullcarError.from_problems`); the problems stay available on
``.problems`` for programs.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = [
    "FullcarError",
    "InputError",
    "ArgumentTypeError",
    "NumericalError",
    "FileError",
    "MissingDependencyError",
    "ExecutionError",
    "one_line",
]


class FullcarError(Exception):
    """Base class of every error that fullcar raises on purpose.

    Attributes
    ----------
    problems : list of str
        Every problem found in ``source``, for an error made by
        :meth:`from_problems`; empty otherwise.
    source : str or None
        Where the problems are (a file path or a short description).
    heading : str or None
        What the problems are about, e.g. "problem(s) in the sweep spec".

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

    problems: Sequence[str] = ()
    source: str | None = None
    heading: str | None = None

    @classmethod
    def from_problems(cls, source: str, problems: Sequence[str], heading: str = "problem(s)"):
        """One error for every problem found in one input, raised once.

        Parameters
        ----------
        source : str
            Where the problems are: a file path or a short description of the input.
        problems : sequence of str
            Every problem found, one sentence each; kept on ``.problems``.
        heading : str
            What they are about, after their count: "problem(s) in model spec".

        Returns
        -------
        FullcarError
            An instance of ``cls``; its message has one line per problem.

        Examples
        --------
        >>> from fullcar.errors import InputError
        >>> exc = InputError.from_problems("mycar.toml", ["[model] name is missing", "body 'cab' has no mass"],
        ...                                "problem(s) in model spec")
        >>> print(len(exc.problems), isinstance(exc, ValueError))
        2 True
        >>> print(exc)
        mycar.toml: 2 problem(s) in model spec:
          - [model] name is missing
          - body 'cab' has no mass
        """
        lines = "\n".join(f"  - {p}" for p in problems)
        error = cls(f"{source}: {len(problems)} {heading}:\n{lines}")
        # Instance attributes travel with the error when a worker process pickles it.
        error.source, error.problems, error.heading = source, list(problems), heading
        return error


class InputError(FullcarError, ValueError):
    """A value given is outside what is allowed: an argument, an array's shape,
    a parameter set, a model spec, a control scheme, a sweep spec, a
    transcription, a command line, or an ill-posed design. The message names
    the argument, the value given and what is allowed.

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


class NumericalError(FullcarError, ValueError):
    """A problem that is valid on paper cannot be computed in double precision
    (stiffness ratios beyond 1e10, matrices that overflow, LQ weights that make
    the Riccati solution fail its check): the message says what was checked,
    its value and the bound.

    Examples
    --------
    >>> from fullcar.errors import NumericalError
    >>> exc = NumericalError("stiffness ratio 3.0e+11 exceeds 1e10")
    >>> print(isinstance(exc, ValueError), exc)
    True stiffness ratio 3.0e+11 exceeds 1e10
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


class MissingDependencyError(FullcarError, ImportError):
    """An optional dependency a call needs is not installed; the message names the extra to install.

    Examples
    --------
    >>> from fullcar.errors import MissingDependencyError
    >>> exc = MissingDependencyError("to_pandas() needs pandas: pip install 'fullcar[pandas]'")
    >>> print(isinstance(exc, ImportError))
    True
    """


class ExecutionError(FullcarError, RuntimeError):
    """Work that the input allows could not be carried out: generated code that
    does not compile or import, a generation over its time budget, files a
    generation may not replace, sweep workers that died again and again.

    Examples
    --------
    Code written for the built-in catches it:

    >>> from fullcar.errors import ExecutionError
    >>> try:
    ...     raise ExecutionError("slow: took longer than the 60 s budget; simplify the spec")
    ... except RuntimeError as exc:
    ...     print(exc)
    slow: took longer than the 60 s budget; simplify the spec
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
    >>> from fullcar.errors import InputError, one_line
    >>> exc = InputError.from_problems("car.toml", ["m1: missing", "k2: not positive"], "problem(s) with the parameters")
    >>> print(one_line(exc))
    car.toml: 2 problem(s) with the parameters: m1: missing; k2: not positive
    """
    if isinstance(exc, FullcarError) and exc.heading is not None:
        return f"{exc.source}: {len(exc.problems)} {exc.heading}: " + "; ".join(exc.problems)
    return "; ".join(part.strip() for part in str(exc).splitlines() if part.strip())
