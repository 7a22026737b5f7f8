"""What every engine offers the batch (:mod:`feasplan.batch.run`)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Protocol

from ..jobs import Job, JobResult, Outputs

__all__ = ["Engine"]


class Engine(Protocol):
    """Runs a batch's jobs somewhere and yields their results as they finish (any order)."""

    def run(self, jobs: Sequence[Job], outputs: Outputs) -> Iterator[JobResult]:
        """Plan ``jobs``, writing nothing: each result holds its files as bytes."""
        ...

    def kill_now(self) -> None:
        """Stop every local worker at once (a second Ctrl-C)."""
        ...

    def close(self) -> None:
        """Stop the workers and release what the engine holds."""
        ...
