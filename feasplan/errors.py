"""The one exception tree of feasplan.

Expected outcomes of planning (a request that is infeasible in the paper's sense, a
configuration that is not singular) are *statuses* on result objects, not exceptions.
Exceptions are for misuse and bad input; every message names the field, the value and
what is allowed.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "FeasplanError",
    "InvalidInput",
    "InvalidRobotSpec",
    "InvalidFormula",
    "InvalidProblem",
    "NotSingular",
    "PlanningError",
    "OutputLocked",
    "OutputError",
    "BatchInterrupted",
    "did_you_mean",
]


class FeasplanError(Exception):
    """Root of every error feasplan raises on purpose."""


class InvalidInput(FeasplanError, ValueError):
    """An argument has the wrong shape, type or value.

    Attributes:
        field: the field path the message is about, as a problem file names it
            (``"limits.joint_velocity"``, ``"trajectory.x[1]"``), or ``None``.
    """

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class InvalidRobotSpec(InvalidInput):
    """A robot specification names an unknown model or parameter, or a bad value."""


class InvalidFormula(InvalidInput):
    """A trajectory formula uses something outside the whitelist grammar.

    Attributes (set by :mod:`feasplan.trajectory.formula`): ``short`` (the first line of the message),
    ``formula``, ``column`` (1-based or ``None``), ``token``.
    """

    short: str = ""
    formula: str | None = None
    column: int | None = None
    token: str | None = None

    def under(self, field: str) -> InvalidFormula:
        """The same error, its message prefixed with the field path it belongs to."""
        lines = str(self).split("\n")
        err = InvalidFormula("\n".join([f"{field}: {lines[0]}", *lines[1:]]), field=field)
        err.short = f"{field}: {self.short or lines[0]}"
        err.formula, err.column, err.token = self.formula, self.column, self.token
        return err


class InvalidProblem(InvalidInput):
    """A problem file or mapping breaks the problem schema."""


class NotSingular(InvalidInput):
    """A configuration given as singular is regular (σ_min above the rank tolerance)."""


class PlanningError(FeasplanError, RuntimeError):
    """A planning stage failed for a reason that is not the user's input."""


class OutputLocked(InvalidInput):
    """Another batch is writing into the same output folder (its lock is held)."""


class OutputError(FeasplanError, OSError):
    """The output folder stopped taking files (full disk, quota, permissions) mid-batch;
    what was written before stays whole."""


class BatchInterrupted(FeasplanError):
    """SIGINT or SIGTERM stopped a batch; ``summaries`` are the problems whose files are on
    disk (``summary.csv`` lists exactly those)."""

    def __init__(self, message: str, summaries: list | None = None, signal_name: str = "SIGINT") -> None:
        super().__init__(message)
        self.summaries = summaries or []
        self.signal_name = signal_name


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest choice, or ``""``: the choice equal up
    to case first (``UR5`` → ``ur5``), else the closest by spelling (case ignored). A word
    equal to a choice suggests nothing."""
    options = list(choices)
    text = str(word)
    if text in options:
        return ""
    by_case = [c for c in options if c.lower() == text.lower()]
    if by_case:
        return f" (did you mean {by_case[0]!r}?)"
    lowered = {c.lower(): c for c in options}
    close = difflib.get_close_matches(text.lower(), list(lowered), n=1, cutoff=0.6)
    return f" (did you mean {lowered[close[0]]!r}?)" if close else ""
