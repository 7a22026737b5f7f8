"""What one ``feasplan bench`` run measured (written as ``bench.json``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..report.summary import plain
from .cases import ROW_KEYS

__all__ = ["BenchReport"]


@dataclass
class BenchReport:
    """Everything one bench run measured.

    Attributes:
        suite: the suite's name.
        repeat: runs per timed measurement.
        machine: :func:`machine_info`.
        started: UTC start time (ISO 8601).
        cases: one document per case (``methods``: rows with :data:`ROW_KEYS`).
        optimum: the optimum table's rows.
        scaling: ``{"grid": [...], "dof": [...], "batch": {...}}``.
        wall_time: seconds for the whole run.
        files: ``{"json": path, "md": path}`` once written.
        markdown: the tables (also printed by the CLI).
    """

    suite: str
    repeat: int
    machine: dict[str, object]
    started: str
    cases: list[dict[str, object]] = field(default_factory=list)
    optimum: list[dict[str, object]] = field(default_factory=list)
    scaling: dict[str, object] = field(default_factory=dict)
    wall_time: float = float("nan")
    files: dict[str, str] = field(default_factory=dict)
    markdown: str = ""

    def to_dict(self) -> dict[str, object]:
        """The JSON document (NaN and infinities become ``null``)."""
        return plain({"suite": self.suite, "repeat": self.repeat, "machine": self.machine,
                       "started": self.started, "wall_time_s": self.wall_time,
                       "row_keys": list(ROW_KEYS), "cases": self.cases, "optimum": self.optimum,
                       "scaling": self.scaling})
