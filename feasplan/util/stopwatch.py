"""Seconds spent per stage of a plan, and in all."""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager

__all__ = ["Stopwatch"]


class Stopwatch:
    """Wall time per named stage [s], summed over repeats (two branches: two lifts), and
    the total since the stopwatch was made.

    Example::

        clock = Stopwatch()
        with clock.stage("lift"):
            ...
        clock.timings()  # {"lift": 0.012, "total": 0.013}
    """

    def __init__(self) -> None:
        self._started = time.perf_counter()
        self._stages: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Time the ``with`` block as (a part of) stage ``name``."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.add(name, time.perf_counter() - t0)

    def add(self, name: str, seconds: float) -> None:
        """Count ``seconds`` [s] to stage ``name``."""
        self._stages[name] = self._stages.get(name, 0.0) + float(seconds)

    def merge(self, timings: Mapping[str, float]) -> None:
        """Count every stage of ``timings`` (another stopwatch's, without its total)."""
        for name, seconds in timings.items():
            if name != "total":
                self.add(name, seconds)

    def stages(self) -> dict[str, float]:
        """The stages so far [s]."""
        return dict(self._stages)

    def timings(self) -> dict[str, float]:
        """The stages and ``total``: the seconds since the stopwatch was made."""
        return {**self._stages, "total": time.perf_counter() - self._started}
