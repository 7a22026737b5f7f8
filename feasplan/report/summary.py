"""Reports: one JSON document per problem, the summary rows, ``summary.csv`` and the table.

Files are written atomically (a temporary file in the same folder, then ``os.replace``),
so a result file is whole or absent. PNG plots are in :mod:`feasplan.report.png`.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..planning.result import PlanResult
from ..reasons import Reason
from ..status import Status
from ..util.files import write_atomic
from ..util.json_bytes import json_bytes

__all__ = ["Summary", "result_document", "invalid_document", "write_atomic", "write_json",
           "summary_csv", "format_table", "SUMMARY_COLUMNS", "plain"]

SUMMARY_COLUMNS = ("name", "task", "status", "expected", "duration_s", "max_task_error",
                   "final_task_error", "max_joint_velocity_ratio", "verified", "branch",
                   "time_taken_s", "reason", "message")
"""Columns of ``summary.csv`` (and of the table)."""


def plain(value: object) -> object:
    """numpy → lists and floats, enums → their strings; NaN and inf → None (JSON has neither)."""
    if isinstance(value, Status):
        return value.value
    if isinstance(value, np.ndarray):
        if not value.ndim:
            return plain(value.item())
        if value.dtype.kind == "f" and np.isfinite(value).all():
            return value.tolist()  # the common case, without a Python call per number
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (np.floating, float)):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Mapping):  # dicts, and read-only mappings such as PhaseSummary
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if value and isinstance(value[0], (float, list)):  # maybe a float table: convert it in one go
            try:
                table = np.asarray(value)
            except ValueError:  # ragged
                table = None
            if table is not None and table.dtype.kind == "f" and np.isfinite(table).all():
                return table.tolist()
        return [plain(v) for v in value]
    return value


@dataclass(frozen=True)
class Summary:
    """One row of ``summary.csv``: what a batch keeps of each problem (small, picklable).

    Attributes:
        name, source: the problem's.
        task: ``track``/``exit``/``approach``, or ``""`` for an invalid problem.
        status: the :class:`~feasplan.status.Status`.
        expect: the outcome the problem is meant to show.
        message: one sentence.
        duration: of the motion [s] (``nan`` if none).
        branch: the branch taken, or ``None``.
        max_task_error, final_task_error: of the verifying simulation (``nan`` if none).
        max_joint_velocity_ratio: peak ``|q̇_i|/v_i`` of the simulation (``nan`` if none).
        verified: the verification passed (``None`` if there was none).
        time_taken: seconds spent on the problem.
        reason: the outcome's code (a :class:`~feasplan.reasons.Reason` value).
    """

    name: str
    source: str
    task: str
    status: Status
    expect: str
    message: str
    duration: float = float("nan")
    branch: int | None = None
    max_task_error: float = float("nan")
    final_task_error: float = float("nan")
    max_joint_velocity_ratio: float = float("nan")
    verified: bool | None = None
    time_taken: float = float("nan")
    reason: str = ""

    @property
    def as_expected(self) -> bool:
        """The status is the one the problem is meant to show."""
        return self.status.value == self.expect

    @classmethod
    def of(cls, result: PlanResult, source: str, expect: str) -> Summary:
        """The row of a planned problem."""
        ver = result.verification
        sim = ver.simulation if ver is not None else None
        return cls(result.request.name, source, result.task.value, result.status, expect, result.message,
                   result.duration, result.branch,
                   sim.max_task_error if sim else float("nan"), sim.final_task_error if sim else float("nan"),
                   sim.max_velocity_ratio if sim else float("nan"), None if ver is None else ver.passed,
                   result.timings.get("total", float("nan")), result.reason.value)

    @classmethod
    def failure(cls, name: str, source: str, status: Status, message: str, expect: str,
                task: str = "", reason: Reason | None = None) -> Summary:
        """The row of a problem that was not planned: invalid, or a stage that raised
        (``reason``: by default ``invalid_input`` for an invalid problem, else
        ``internal_error``)."""
        status = Status(status)
        if reason is None:
            reason = Reason.INVALID_INPUT if status is Status.INVALID else Reason.INTERNAL_ERROR
        return cls(name, source, task, status, expect, message, reason=reason.value)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready fields (non-finite figures as ``None``); :meth:`from_dict` reads it back."""
        return plain({k: getattr(self, k) for k in self.__dataclass_fields__})

    @classmethod
    def from_dict(cls, data: object) -> Summary | None:
        """The row stored by :meth:`to_dict`, or ``None`` if ``data`` is not one."""
        if not isinstance(data, dict):
            return None
        try:
            fields = {k: data[k] for k in cls.__dataclass_fields__ if k != "reason"}
            fields["reason"] = str(data.get("reason", ""))
            fields["status"] = Status(fields["status"])
            for k in ("duration", "max_task_error", "final_task_error", "max_joint_velocity_ratio", "time_taken"):
                fields[k] = float("nan") if fields[k] is None else float(fields[k])
            return cls(**fields)
        except (KeyError, TypeError, ValueError):
            return None

    def row(self) -> dict[str, object]:
        """The row under :data:`SUMMARY_COLUMNS`."""
        return {"name": self.name, "task": self.task, "status": self.status.value,
                "expected": "yes" if self.as_expected else f"no (expected {self.expect})",
                "duration_s": self.duration, "max_task_error": self.max_task_error,
                "final_task_error": self.final_task_error,
                "max_joint_velocity_ratio": self.max_joint_velocity_ratio,
                "verified": "" if self.verified is None else ("yes" if self.verified else "no"),
                "branch": "" if self.branch is None else f"{self.branch:+d}",
                "time_taken_s": self.time_taken, "reason": self.reason, "message": self.message}


def result_document(result: PlanResult, source: str, expect: str,
                    rate: float | None = None) -> dict[str, object]:
    """The JSON document of a planned problem (see the README for its keys); its
    ``trajectory`` at the plan's nodes, or uniformly at ``rate`` [Hz]."""
    try:
        trajectory = result.sample(rate).to_dict()
    except InvalidInput:  # nothing planned or simulated
        trajectory = None
    problem = {**result.request.to_dict(), "expect": expect}
    return plain({
        "name": result.request.name, "source": source, "task": result.task.value, "status": result.status,
        "expect": expect, "as_expected": result.status.value == expect, "reason": result.reason.value,
        "message": result.message,
        "analysis": result.analysis.to_dict(), "start": result.request.start_state.to_dict(),
        "duration": result.duration, "branch": result.branch, "branch_of": _branch_of(result),
        "alternatives": list(result.alternatives), "phases": result.phases, "trajectory": trajectory,
        "verification": None if result.verification is None else result.verification.to_dict(),
        "timing": dict(result.timings), "problem": problem,
    })


def _branch_of(result) -> str | None:
    """What ``branch`` counts: ``"self_motion"`` (the way along ``v_n``, ``+1`` the canonical
    one) for a plan through the self-motion, whose exit phase has its own ``branch`` (the root
    of eq. 7) in ``phases``; else ``"eq7_root"``; ``None`` without a branch."""
    if result.branch is None:
        return None
    kinds = [p.get("kind") for p in result.phases or ()]
    return "self_motion" if "self_motion" in kinds else "eq7_root"


def invalid_document(summary: Summary, traceback: str | None = None) -> dict[str, object]:
    """The JSON document of a problem that was not planned."""
    doc = {"name": summary.name, "source": summary.source, "task": summary.task or None,
           "status": summary.status.value, "expect": summary.expect, "as_expected": summary.as_expected,
           "reason": summary.reason, "message": summary.message, "analysis": None, "duration": None, "branch": None,
           "alternatives": [], "phases": [], "trajectory": None, "verification": None, "timing": {},
           "problem": None}
    if traceback:
        doc["traceback"] = traceback
    return doc


def write_json(path: str, document: dict[str, object]) -> None:
    """``path`` ← the document as strict JSON (:func:`~feasplan.util.json_bytes.json_bytes`),
    atomically, on one line; ``python -m json.tool FILE`` shows it indented."""
    write_atomic(path, json_bytes(document))


def _fmt(v: object, spec: str = ".3g") -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else format(v, spec)
    return str(v)


FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")
"""A text cell starting with one of these is a formula to a spreadsheet (a problem named
``=1+2``, or worse): :func:`summary_csv` writes it with a leading ``'``, which spreadsheets
show as text (OWASP's CSV-injection rule). Numbers are written as numbers."""


def _text_cell(value: object) -> object:
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return value


def summary_csv(summaries: Sequence[Summary]) -> bytes:
    """``summary.csv`` as bytes (text cells that a spreadsheet would run as formulas are
    quoted, :data:`FORMULA_STARTS`)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SUMMARY_COLUMNS)
    w.writeheader()
    for s in summaries:
        w.writerow({k: (_fmt(v, ".6g") if isinstance(v, float) else _text_cell(v)) for k, v in s.row().items()})
    return buf.getvalue().encode()


def _short(message: str, width: int) -> str:
    """``message`` if it fits ``width``, else cut at a word boundary, with "…"."""
    if len(message) <= width:
        return message
    cut = message[:width - 2].rsplit(" ", 1)[0].rstrip(",;:(")
    return f"{cut} …"


def format_table(summaries: Sequence[Summary], width: int = 60) -> str:
    """The human table: one row per problem, the message cut at a word to ``width`` (the
    whole message is in each problem's JSON and in ``summary.csv``)."""
    head = ("problem", "task", "status", "expected", "T [s]", "max err", "final err", "|q̇|/lim",
            "verified", "time [s]", "message")
    rows = [head]
    for s in summaries:
        r = s.row()
        msg = str(r["message"])
        rows.append((str(r["name"]), str(r["task"]), str(r["status"]),
                     "yes" if s.as_expected else "NO", _fmt(r["duration_s"], ".4g"),
                     _fmt(r["max_task_error"], ".2e"), _fmt(r["final_task_error"], ".2e"),
                     _fmt(r["max_joint_velocity_ratio"], ".4f"), str(r["verified"]),
                     _fmt(r["time_taken_s"], ".2f"), _short(msg, width)))
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    if any(len(str(s.message)) > width for s in summaries):
        lines.append("(messages cut at a word: the whole of each is in <name>.json and summary.csv)")
    return "\n".join(lines)
