"""PNG plots of a plan (matplotlib, imported only here and only when plots are asked for)."""

from __future__ import annotations

import io

import numpy as np

from .planning.result import PlanResult
from .report import write_atomic

__all__ = ["plot_result", "plot_png"]


def plot_result(result: PlanResult, path: str) -> bool:
    """``path`` ← :func:`plot_png`. Returns False when there is nothing to plot."""
    png = plot_png(result)
    if png is None:
        return False
    write_atomic(path, png)
    return True


def plot_png(result: PlanResult) -> bytes | None:
    """PNG of the task path, joint velocities against limits, ``σ_n(t)`` and the task error
    against time; ``None`` when there is nothing to plot (no simulation)."""
    ver = result.verification
    sim = ver.simulation if ver is not None else None
    if sim is None or sim.t.size < 2:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    limits = result.request.limits.velocity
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
        if limits is not None:
            ax.axhline(limits[j], color=f"C{j}", ls=":", lw=1)
            ax.axhline(-limits[j], color=f"C{j}", ls=":", lw=1)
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
    fig.suptitle(f"{result.request.name}: {result.task}, {result.status} — {result.message[:110]}", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()
