"""The exception types of fullcar, in one place.

Every error fullcar raises on bad input derives from :class:`FullcarError`, so a
caller can catch the whole family at once. Errors that can list several
problems (a model spec, a parameter set) collect them all and raise once; the
individual problems stay available on ``.problems`` for programs.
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


class ParameterError(_ProblemList, KeyError):
    """A parameter set is missing names, has unknown names or bad values."""

    heading = "problem(s) with the parameters"

    def __str__(self) -> str:  # KeyError would otherwise repr() the message
        return self.args[0]


class ShapeError(FullcarError, ValueError):
    """An array has the wrong shape, e.g. "A: expected (16, 16), got (16, 14)"."""


class InputError(FullcarError, ValueError):
    """A function argument is out of range: the message names the argument,
    the value given and what is allowed."""


class GenerationError(FullcarError, RuntimeError):
    """Generated code is stale or could not be written."""


class DesignError(FullcarError, ValueError):
    """A control design is ill-posed: weights that are not semi-definite, a
    plant that cannot be stabilised, or a Riccati solution that fails its check."""
