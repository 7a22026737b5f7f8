"""PNG plots of a plan that fit the robot (matplotlib, imported only here, only when asked).

One figure per problem, from :func:`feasplan.report.figures.figure_data`:

- **task path** — 3-D for spatial arms (the tip position), 2-D for planar ones, the
  simulated path over the plan, with the start, the goal, the waypoints and the singular
  pose marked, and the arm drawn at the start and the end;
- **orientation** — the tip's rotation vector relative to the start [rad] (spatial arms);
- **joints** — ``q``, ``q̇``, ``q̈`` (and the jerk when it is limited), one panel each, with
  the limits dashed;
- **singularity** — ``σ_n(t)`` and the condition number ``κ(t)`` (log scale);
- **errors** — the task error ``‖x − ξ‖`` (log) and, for approaches, the joint distance
  to ``q_singular`` (log), so a miss in joint space shows even when the task error is tiny;
- phases (self-motion, exit, approach) shaded in every time panel.

Titles are wrapped at words (never cut), log axes use plain decade ticks.
"""

from __future__ import annotations

import io
import textwrap

import numpy as np

from ..planning.result import PlanResult
from ..util.files import write_atomic
from .figures import FigureData, figure_data

__all__ = ["plot_result", "plot_png", "draw"]

_PHASE_COLOURS = {"self_motion": "#f3d9a4", "exit": "#d4e8f7", "approach": "#d9f2d0"}
_TINY = 1e-18


def plot_result(result: PlanResult, path: str) -> bool:
    """``path`` ← :func:`plot_png`. Returns False when there is nothing to plot."""
    png = plot_png(result)
    if png is None:
        return False
    write_atomic(path, png)
    return True


def plot_png(result: PlanResult, dpi: int = 80) -> bytes | None:
    """The PNG of ``result`` (see the module docstring); ``None`` when nothing was planned."""
    data = figure_data(result)
    if data is None:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = draw(data)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def draw(data: FigureData):
    """The matplotlib Figure of ``data`` (the caller saves and closes it)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator, NullFormatter

    jerk = data.limits.get("jerk") is not None
    rows = 4
    fig = plt.figure(figsize=(13, 3.1 * rows + 0.6))
    grid = fig.add_gridspec(rows, 3)
    path_ax = fig.add_subplot(grid[0:2, 0], projection="3d" if data.spatial else None)
    _task_path(path_ax, data)
    joint_panels = [("q", data.q, "q [rad]", "lower"), ("q̇", data.qd, "q̇ [rad/s]", "velocity"),
                    ("q̈", data.qdd, "q̈ [rad/s²]", "acceleration")]
    if jerk:
        joint_panels.append(("jerk", data.jerk, "jerk [rad/s³]", "jerk"))
    slots = [grid[0, 1], grid[0, 2], grid[1, 1], grid[1, 2]]
    spare = grid[1, 2] if not jerk else grid[3, 1]  # the distance / tip-speed panel
    for slot, (label, values, ylabel, key) in zip(slots, joint_panels):
        ax = fig.add_subplot(slot)
        _joints(ax, data, values, ylabel, key)
        ax.set_title(f"joint {label} (dashed: limits)", fontsize=10)
    ax = fig.add_subplot(grid[2, 0])
    if data.orientation is not None:
        for i, axis in enumerate("xyz"):
            ax.plot(data.t, data.orientation[:, i], label=f"about {axis}")
        ax.set_ylabel("rotation vector [rad]")
        ax.set_title("tip orientation relative to the start", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    else:
        ax.plot(data.t, data.tip[:, 0], label="x")
        ax.plot(data.t, data.tip[:, 1], label="y")
        ax.set_ylabel("tip [m]")
        ax.set_title("tip position", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    _shade(ax, data)
    ax.set_xlabel("t [s]")
    ax = fig.add_subplot(grid[2, 1])
    if data.sim_t.size:
        ax.plot(data.sim_t, data.sigma_n, "C3")
        ax.axhline(0, color="k", lw=0.5)
    ax.set_title("σ_n(t) (signed: its sign tells the branch)", fontsize=10)
    ax.set_xlabel("t [s]")
    _shade(ax, data)
    ax = fig.add_subplot(grid[2, 2])
    if data.sim_t.size:
        ax.semilogy(data.sim_t, np.clip(data.kappa, 1.0, 1e17), "C4")
        ax.axhline(17, color="C4", ls=":", lw=1)
        ax.text(data.sim_t[-1], 17, " 17 (Servo)", fontsize=7, va="bottom", ha="right", color="C4")
        _decades(ax, LogLocator, NullFormatter)
    ax.set_title("condition number κ of the geometric Jacobian", fontsize=10)
    ax.set_xlabel("t [s]")
    _shade(ax, data)
    ax = fig.add_subplot(grid[3, 0])
    if data.sim_t.size:
        ax.semilogy(data.sim_t, np.maximum(data.task_error, _TINY), "C2")
        _decades(ax, LogLocator, NullFormatter)
    ax.set_title("task error ‖ξ(t) − f(q(t))‖", fontsize=10)
    ax.set_xlabel("t [s]")
    _shade(ax, data)
    ax = fig.add_subplot(spare)
    if data.joint_distance is not None:
        ax.semilogy(data.sim_t, np.maximum(data.joint_distance, _TINY), "C5")
        _decades(ax, LogLocator, NullFormatter)
        ax.set_title("joint distance to q_singular [rad]", fontsize=10)
    else:
        tip_speed = np.linalg.norm(np.gradient(data.tip, axis=0), axis=1) / np.maximum(np.gradient(data.t), 1e-300)
        ax.plot(data.t, tip_speed, "C6")
        ax.set_title("tip speed [m/s]", fontsize=10)
    ax.set_xlabel("t [s]")
    _shade(ax, data)
    ax = fig.add_subplot(grid[3, 1:] if not jerk else grid[3, 2])
    ax.axis("off")
    lines = [f"status: {data.status}", f"task: {data.task}", f"duration: {data.t[-1]:.4g} s",
             f"joints: {', '.join(data.joint_names)}"]
    ax.text(0.0, 1.0, "\n".join(lines) + "\n\n" + "\n".join(textwrap.wrap(data.message, 60 if jerk else 110)[:8]),
            va="top", fontsize=8, family="monospace", transform=ax.transAxes)
    if data.phases:  # what the shaded bands are
        from matplotlib.patches import Patch
        handles = [Patch(color=_PHASE_COLOURS.get(kind, "#eeeeee"), alpha=0.5,
                         label=f"{kind.replace('_', ' ')}: {start:.4g}–{end:.4g} s")
                   for kind, start, end in data.phases]
        ax.legend(handles=handles, title="phases (shaded)", loc="lower left", fontsize=8, title_fontsize=8,
                  frameon=False)
    title = "\n".join(textwrap.wrap(f"{data.name}: {data.task}, {data.status}", 110))
    fig.suptitle(title, fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return fig


def _task_path(ax, data: FigureData) -> None:
    tip = data.tip
    marks = data.marks
    styles = {"start": ("o", "k"), "goal": ("*", "C3"), "singular pose": ("X", "C1")}
    if data.spatial:
        ax.plot(tip[:, 0], tip[:, 1], tip[:, 2], "C0", lw=2, label="tip path")
        for name, (marker, colour) in styles.items():
            if name in marks:
                p = marks[name]
                ax.scatter([p[0]], [p[1]], [p[2]], marker=marker, color=colour, s=60, label=name)
        if "waypoints" in marks:
            w = marks["waypoints"]
            ax.scatter(w[:, 0], w[:, 1], w[:, 2], marker="D", color="C2", s=30, label="waypoints")
        for k, alpha in ((0, 0.35), (-1, 0.9)):
            bones = data.skeletons[k]
            ax.plot(bones[:, 0], bones[:, 1], bones[:, 2], "-o", color="0.3", alpha=alpha, ms=3, lw=2)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        pts = np.vstack([tip, *data.skeletons[[0, -1]]])
        centre, half = pts.mean(axis=0), max(float(np.ptp(pts, axis=0).max()) / 2, 1e-3)
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
    else:
        ax.plot(tip[:, 0], tip[:, 1], "C0", lw=2, label="tip path")
        for name, (marker, colour) in styles.items():
            if name in marks:
                p = marks[name]
                ax.plot(p[0], p[1], marker, color=colour, ms=9, label=name, ls="none")
        if "waypoints" in marks:
            w = marks["waypoints"]
            ax.plot(w[:, 0], w[:, 1], "D", color="C2", ms=5, label="waypoints", ls="none")
        for k, alpha in ((0, 0.35), (-1, 0.9)):
            bones = data.skeletons[k]
            ax.plot(bones[:, 0], bones[:, 1], "-o", color="0.3", alpha=alpha, ms=4, lw=2)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    ax.set_title("task path (arm at start, faint, and end)", fontsize=10)
    ax.legend(fontsize=7, loc="best")


def _joints(ax, data: FigureData, values: np.ndarray, ylabel: str, key: str) -> None:
    for j, name in enumerate(data.joint_names):
        ax.plot(data.t, values[:, j], f"C{j % 10}", lw=1.2, label=name)
    if key == "lower":
        lo, hi = data.limits.get("lower"), data.limits.get("upper")
        span = float(np.ptp(values)) if values.size else 1.0
        for j in range(len(data.joint_names)):
            for bound in (lo, hi):
                # draw a position limit only when it is near the motion (else it flattens the plot)
                if bound is not None and np.isfinite(bound[j]) and \
                        abs(bound[j] - values[:, j].mean()) < max(span, 0.5):
                    ax.axhline(bound[j], color=f"C{j % 10}", ls="--", lw=0.8)
    else:
        limit = data.limits.get(key)
        if limit is not None:
            for j in range(len(data.joint_names)):
                ax.axhline(limit[j], color=f"C{j % 10}", ls="--", lw=0.8)
                ax.axhline(-limit[j], color=f"C{j % 10}", ls="--", lw=0.8)
    ax.set_ylabel(ylabel)
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=7, ncol=min(len(data.joint_names), 4), loc="best")
    _shade(ax, data)


def _shade(ax, data: FigureData) -> None:
    for kind, start, end in data.phases:
        ax.axvspan(start, end, color=_PHASE_COLOURS.get(kind, "#eeeeee"), alpha=0.5, lw=0, zorder=0)


def _decades(ax, LogLocator, NullFormatter) -> None:
    """Plain decade ticks (``10⁻⁸``, ``10⁻⁶`` …) on a log axis, no crowded minor labels."""
    lo, hi = ax.get_ylim()
    lo, hi = 10.0 ** np.floor(np.log10(max(lo, _TINY))), 10.0 ** np.ceil(np.log10(max(hi, _TINY)))
    if hi / lo < 100:  # at least two decades, so the axis has labelled ticks
        hi = lo * 100
    ax.set_ylim(lo, hi)
    ax.yaxis.set_major_locator(LogLocator(base=10, numticks=8))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="major", alpha=0.3)
