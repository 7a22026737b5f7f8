"""The outcome of planning, as one vocabulary for every stage and result."""

from __future__ import annotations

from enum import Enum

__all__ = ["Status"]


class Status(str, Enum):
    """How a plan (or one of its stages) ended; string-valued (``"ok"`` in JSON and CSV).

    - ``OK``: done — for a plan: planned *and* verified.
    - ``INFEASIBLE``: the request cannot be met, with the reason in the paper's terms
      (a Section 3 condition, a crossing of another singularity, a joint limit).
    - ``INVALID``: bad input (only in batches: the API raises
      :class:`~feasplan.errors.InvalidInput` instead).
    - ``FAILED``: planned but not verified, or a numerical stage broke down.
    """

    OK = "ok"
    INFEASIBLE = "infeasible"
    INVALID = "invalid"
    FAILED = "failed"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)
