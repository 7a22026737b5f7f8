"""Reports: per-problem JSON, the summary CSV, the table on stdout, and PNG plots.

Files are written atomically (a temporary file in the same folder, then ``os.replace``),
so a result file is whole or absent. Plotting (matplotlib) is imported only when asked.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from collections.abc import Sequence

import numpy as np

from .solve import Outcome

__all__ = ["outcome_to_dict", "write_atomic", "write_json", "summary_rows", "summary_csv",
           "format_table", "plot_outcome", "SUMMARY_COLUMNS"]

SUMMARY_COLUMNS = ("name", "task", "status", "expected", "duration_s", "max_task_error",
                   "final_task_error", "max_joint_velocity_ratio", "verified", "branch",
                   "time_taken_s", "message")
"""Columns of ``summary.csv`` (and of the table)."""


def _plain(value: object) -> object:
    """numpy → lists/floats; NaN and inf → None (JSON has neither)."""
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value.tolist()] if value.ndim else _plain(value.item())
    if isinstance(value, (np.floating, float)):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def outcome_to_dict(o: Outcome) -> dict[str, object]:
    """The JSON document of one outcome."""
    return _plain({
        "name": o.name, "source": o.source, "task": o.task, "status": o.status,
        "expect": o.expect, "as_expected": o.as_expected, "message": o.message,
        "analysis": o.analysis, "duration": o.duration, "branch": o.branch,
        "trajectory": o.trajectory, "verification": o.verification, "timing": o.timing,
        "problem": o.problem,
        **({"traceback": o.traceback} if o.traceback else {}),
    })


_UMASK = os.umask(0)
os.umask(_UMASK)


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all (mode as for a plain file: 0666 & ~umask)."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=os.path.basename(path))
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path: str, o: Outcome) -> None:
    """``path`` ← the outcome's JSON document (atomically)."""
    write_atomic(path, json.dumps(outcome_to_dict(o), indent=1, allow_nan=False).encode())


def _fmt(v: object, spec: str = ".3g") -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else format(v, spec)
    return str(v)


def summary_rows(outcomes: Sequence[Outcome]) -> list[dict[str, object]]:
    """One row per outcome with :data:`SUMMARY_COLUMNS`."""
    rows = []
    for o in outcomes:
        ver = o.verification or {}
        rows.append({
            "name": o.name, "task": o.task or "", "status": o.status,
            "expected": "yes" if o.as_expected else f"no (expected {o.expect})",
            "duration_s": o.duration, "max_task_error": ver.get("max_task_error"),
            "final_task_error": ver.get("final_task_error"),
            "max_joint_velocity_ratio": ver.get("max_joint_velocity_ratio"),
            "verified": "" if not ver else ("yes" if ver.get("passed") else "no"),
            "branch": "" if o.branch is None else f"{o.branch:+d}",
            "time_taken_s": o.timing.get("total"), "message": o.message,
        })
    return rows


def summary_csv(outcomes: Sequence[Outcome]) -> bytes:
    """``summary.csv`` as bytes."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SUMMARY_COLUMNS)
    w.writeheader()
    for row in summary_rows(outcomes):
        w.writerow({k: (_fmt(v, ".6g") if isinstance(v, float) else v) for k, v in row.items()})
    return buf.getvalue().encode()


def format_table(outcomes: Sequence[Outcome], width: int = 60) -> str:
    """The human table: one row per problem, the message cut to ``width``."""
    head = ("problem", "task", "status", "expected", "T [s]", "max err", "final err", "|q̇|/lim",
            "verified", "time [s]", "message")
    rows = [head]
    for r in summary_rows(outcomes):
        msg = str(r["message"])
        rows.append((str(r["name"]), str(r["task"]), str(r["status"]),
                     "yes" if r["expected"] == "yes" else "NO", _fmt(r["duration_s"], ".4g"),
                     _fmt(r["max_task_error"], ".2e"), _fmt(r["final_task_error"], ".2e"),
                     _fmt(r["max_joint_velocity_ratio"], ".4f"), str(r["verified"]),
                     _fmt(r["time_taken_s"], ".2f"), msg if len(msg) <= width else msg[:width - 1] + "…"))
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def plot_outcome(o: Outcome, path: str) -> bool:
    """``path`` ← PNG of the task path, joint velocities against limits, σ_n(t) and the
    task error against time. Returns False when there is nothing to plot."""
    sim = o.simulation
    if sim is None or sim.t.size < 2:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    ax = axes[0, 0]
    m = sim.xi.shape[1]
    if m >= 2:
        ax.plot(sim.xi[:, 0], sim.xi[:, 1], "k--", lw=2, label="planned ξ")
        ax.plot(sim.x[:, 0], sim.x[:, 1], "C1", lw=1, label="simulated f(q)")
        ax.plot(sim.xi[0, 0], sim.xi[0, 1], "ko", ms=4)
        ax.set_xlabel("task coordinate 1")
        ax.set_ylabel("task coordinate 2")
        ax.set_aspect("equal", adjustable="datalim")
    else:
        ax.plot(sim.t, sim.xi[:, 0], "k--", label="planned ξ")
        ax.plot(sim.t, sim.x[:, 0], "C1", label="simulated")
    ax.set_title("task path")
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    for j in range(sim.qd.shape[1]):
        ax.plot(sim.t, sim.qd[:, j], f"C{j}", label=f"q̇{j + 1}")
        if o.limits_velocity is not None:
            ax.axhline(o.limits_velocity[j], color=f"C{j}", ls=":", lw=1)
            ax.axhline(-o.limits_velocity[j], color=f"C{j}", ls=":", lw=1)
    ax.set_title("joint velocities [rad/s] (dotted: limits)")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8, ncol=2)
    ax = axes[1, 0]
    ax.plot(sim.t, sim.sigma_n, "C3")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_title("σ_n(t) (signed: its sign tells the branch)")
    ax.set_xlabel("t [s]")
    ax = axes[1, 1]
    ax.semilogy(sim.t, np.maximum(sim.task_error, 1e-17), "C2")
    ax.set_title("task error ‖ξ(t) − f(q(t))‖")
    ax.set_xlabel("t [s]")
    ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"{o.name}: {o.task}, {o.status} — {o.message[:110]}", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    write_atomic(path, buf.getvalue())
    return True
