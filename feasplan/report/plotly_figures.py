r"""The figures of a problem's HTML page as plain plotly.js JSON (no plotly import).

:func:`page_document` turns :class:`~feasplan.report.figures.FigureData` into
``{"arrays": {name: [...]}, "figures": {div id: {"data", "layout", "frames"?}},
"frames": {"t": (F,), "q": (F, n)}}``: the arm's animation (its skeleton, the tip path and
the marks, a time slider and play/pause; 3-D for spatial arms, the plane for planar ones)
and the time plots (``q``, ``q̇``, ``q̈`` and a limited jerk against their limits, ``σ_n``
and ``κ``, the task error, an approach's ``‖q − q_singular‖``, the tip orientation), with
the phases as shaded bands and a cursor line. ``{"$array": name}`` anywhere in a figure
stands for ``arrays[name]``: the time axes are stored once; floats are rounded to
:data:`DIGITS` significant digits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .figures import FigureData

__all__ = ["page_document", "DIGITS", "ARM_ID", "MIN_PLAY_SECONDS"]


DIGITS = 5
"""Significant digits of the floats embedded in a page."""


PHASE_LABEL_MIN = 0.1
"""A phase band is labelled only when it spans at least this fraction of the time axis
(a 0.016 s joint move beside a 0.24 s exit would print over its neighbour)."""


FEW_DECADES = 2.0
"""A log axis spanning fewer decades than this is ticked at 1, 2 and 5 of each decade
(plotly's ``dtick="D2"``); otherwise plotly's own decades. Without it plotly labels every
digit of a narrow range and the labels overlap."""


ARM_ID = "arm"
"""The id of the animated view (and its figure's key)."""


JOINT_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                 "#bcbd22", "#17becf")


PHASE_COLOURS = {"self_motion": "rgba(255,165,0,0.16)", "exit": "rgba(31,119,180,0.10)",
                 "approach": "rgba(44,160,44,0.12)"}


MIN_PLAY_SECONDS = 3.0
"""Play shows the motion in real time, slowed down so that it lasts at least this long [s]."""


def _num(values: object, positive: bool = False) -> object:
    """``values`` (any shape) as nested lists of floats rounded to :data:`DIGITS` significant
    digits; non-finite values (and, with ``positive``, values ≤ 0: a log axis) as ``None``."""
    a = np.asarray(values, dtype=float)
    flat = [float(f"{v:.{DIGITS}g}") if math.isfinite(v) and (v > 0 or not positive) else None
            for v in a.ravel().tolist()]
    if a.ndim == 0:
        return flat[0]
    if a.ndim == 1:
        return flat
    return np.array(flat, dtype=object).reshape(a.shape).tolist()


def _ref(name: str) -> dict[str, str]:
    return {"$array": name}


def _bounds(points: np.ndarray, pad: float = 0.08) -> list[list[float]]:
    """Fixed axis ranges [m] around ``points`` (K, 3): padded, and never thinner than a tenth
    of the largest span, so the view neither jumps nor collapses to a plane."""
    lo, hi = np.nanmin(points, axis=0), np.nanmax(points, axis=0)
    span = float(np.max(hi - lo)) or 1.0
    centre, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, span / 20) + pad * span
    return [[float(f"{c - h:.{DIGITS}g}"), float(f"{c + h:.{DIGITS}g}")] for c, h in zip(centre, half)]


def _play_controls(times: np.ndarray, active: int, below: int) -> dict[str, object]:
    """The time slider (one step per frame) and the play/pause buttons of the animation,
    ``below`` [px] under the plotting area (room for axis labels)."""
    n = len(times)
    duration = float(times[-1] - times[0]) if n > 1 else 0.0
    frame_ms = max(1000.0 * duration / max(n - 1, 1), 1000.0 * MIN_PLAY_SECONDS / max(n - 1, 1))
    still = {"mode": "immediate", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}
    steps = [{"method": "animate", "label": f"{t:.4g}", "value": str(k), "args": [[str(k)], still]}
             for k, t in enumerate(times)]
    play = {"frame": {"duration": round(frame_ms), "redraw": True}, "fromcurrent": True,
            "transition": {"duration": 0}, "mode": "immediate"}
    return {
        "sliders": [{"active": active, "steps": steps, "x": 0, "len": 1, "y": 0, "yanchor": "top",
                     "pad": {"t": below + 44, "b": 4, "l": 10, "r": 10},
                     "font": {"size": 1, "color": "rgba(0,0,0,0)"}, "ticklen": 0, "minorticklen": 0,
                     "currentvalue": {"prefix": "t = ", "suffix": " s", "xanchor": "right",
                                      "font": {"size": 13, "color": "#333"}},
                     "transition": {"duration": 0}}],
        "updatemenus": [{"type": "buttons", "direction": "left", "showactive": False, "x": 0, "y": 0,
                         "xanchor": "left", "yanchor": "top", "pad": {"t": below, "r": 4},
                         "buttons": [{"label": "▶ play", "method": "animate", "args": [None, play]},
                                     {"label": "❚❚ pause", "method": "animate",
                                      "args": [[None], {**still, "frame": {"duration": 0, "redraw": False}}]}]}],
    }


_MARK_STYLES = {"start": ("circle", "#1a7f37", 6), "goal": ("diamond", "#cf222e", 6),
                "singular pose": ("x", "#9a6700", 6), "waypoints": ("square", "#8250df", 4)}


def _arm_figure(data: FigureData) -> dict[str, object]:
    """The animated view: trace 0 is the skeleton (one frame per entry of ``data.frames_t``)."""
    skel = np.asarray(data.skeletons, float)
    k = skel.shape[1]
    spatial = data.spatial
    marks = {name: np.atleast_2d(np.asarray(p, float)) for name, p in data.marks.items()}
    everything = np.vstack([skel.reshape(-1, 3), data.tip, *marks.values()])
    ranges = _bounds(everything)
    sizes = [9] + [6] * max(k - 2, 0) + ([10] if k > 1 else [])
    first = skel[0]
    kind = "scatter3d" if spatial else "scatter"

    def coords(points: np.ndarray) -> dict[str, object]:
        out = {"x": _num(points[:, 0]), "y": _num(points[:, 1])}
        if spatial:
            out["z"] = _num(points[:, 2])
        return out

    arm = {"type": kind, "mode": "lines+markers", "name": "arm", **coords(first),
           "line": {"color": "#333", "width": 7 if spatial else 5},
           "marker": {"size": sizes if spatial else [s + 3 for s in sizes], "color": "#555"},
           "hovertemplate": "(%{x:.4g}, %{y:.4g}" + (", %{z:.4g}" if spatial else "") + ") m<extra>arm</extra>"}
    tip = {"type": kind, "mode": "lines", "name": "tip path", **coords(np.asarray(data.tip, float)),
           "line": {"color": "#1f77b4", "width": 4 if spatial else 2}, "hoverinfo": "skip"}
    traces = [arm, tip]
    for name, points in marks.items():
        symbol, colour, size = _MARK_STYLES.get(name, ("circle", "#000", 5))
        if not spatial and symbol == "x":
            symbol = "x-thin-open"
        traces.append({"type": kind, "mode": "markers", "name": name, **coords(points),
                       "marker": {"symbol": symbol, "color": colour, "size": size if spatial else size + 5,
                                  "line": {"color": colour, "width": 2}},
                       "hovertemplate": f"{name}<extra></extra>"})
    frames = [{"name": str(i), "data": [coords(s)], "traces": [0]} for i, s in enumerate(skel)]
    layout: dict[str, object] = {
        "margin": {"l": 10 if spatial else 60, "r": 10, "t": 10, "b": 100 if spatial else 150},
        "showlegend": True,
        "legend": {"orientation": "h", "x": 0, "y": 1, "yanchor": "bottom", "bgcolor": "rgba(255,255,255,0.6)"},
        "uirevision": "arm", **_play_controls(data.frames_t, 0, 0 if spatial else 50),
    }
    if spatial:
        spans = [r[1] - r[0] for r in ranges]
        biggest = max(spans)
        layout["scene"] = {
            "xaxis": {"range": ranges[0], "autorange": False, "title": {"text": "x"}},
            "yaxis": {"range": ranges[1], "autorange": False, "title": {"text": "y"}},
            "zaxis": {"range": ranges[2], "autorange": False, "title": {"text": "z"}},
            "aspectmode": "manual",  # the fixed ranges in true proportion ("data" on these ranges)
            "aspectratio": {"x": spans[0] / biggest, "y": spans[1] / biggest, "z": spans[2] / biggest},
            "camera": {"eye": {"x": 1.15, "y": -1.15, "z": 0.7}},
        }
    else:
        layout["xaxis"] = {"range": ranges[0], "autorange": False, "title": {"text": "x [m]"}, "zeroline": False}
        layout["yaxis"] = {"range": ranges[1], "autorange": False, "title": {"text": "y [m]"}, "zeroline": False,
                           "scaleanchor": "x", "scaleratio": 1}
    return {"data": traces, "layout": layout, "frames": frames}


def _time_layout(title: str, data: FigureData, ytitle: str, log: bool = False,
                 shapes: Sequence[dict] = ()) -> dict[str, object]:
    """Layout of a plot against time: phases as bands, then ``shapes``, then the cursor."""
    end = float(data.t[-1]) if data.t.size else 1.0
    if data.sim_t.size:
        end = max(end, float(data.sim_t[-1]))
    bands = [{"type": "rect", "xref": "x", "yref": "paper", "x0": a, "x1": b, "y0": 0, "y1": 1, "layer": "below",
              "fillcolor": PHASE_COLOURS.get(kind, "rgba(128,128,128,0.1)"), "line": {"width": 0}}
             for kind, a, b in data.phases]
    cursor = {"type": "line", "name": "cursor", "xref": "x", "yref": "paper", "x0": 0, "x1": 0, "y0": 0, "y1": 1,
              "line": {"color": "rgba(0,0,0,0.45)", "width": 1}}
    annotations = [{"xref": "x", "yref": "paper", "x": (a + b) / 2, "y": 1, "yanchor": "top", "showarrow": False,
                    "text": kind.replace("_", " "), "font": {"size": 10, "color": "#555"}}
                   for kind, a, b in data.phases if b - a >= PHASE_LABEL_MIN * end]  # the message lists them all
    return {"title": {"text": title, "font": {"size": 14}, "x": 0.01, "xanchor": "left"},
            "margin": {"l": 60, "r": 60, "t": 36, "b": 40}, "hovermode": "x unified",
            "xaxis": {"title": {"text": "t [s]"}, "range": [0, end], "zeroline": False},
            "yaxis": {"title": {"text": ytitle}, "type": "log" if log else "linear", "exponentformat": "e"},
            "legend": {"orientation": "h", "x": 0, "y": -0.3, "yanchor": "top", "font": {"size": 11}},
            "shapes": [*bands, *shapes, cursor], "annotations": annotations}


def _log_ticks(values: np.ndarray) -> dict[str, str]:
    """Tick settings of a log axis showing ``values`` (see :data:`FEW_DECADES`)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v) & (v > 0)]
    if v.size and np.log10(v.max() / v.min()) < FEW_DECADES:
        return {"dtick": "D2"}
    return {}


def _limit_lines(values: np.ndarray | None, symmetric: bool, colours: Sequence[str],
                 lower: np.ndarray | None = None) -> list[dict]:
    """Dashed horizontal lines at the limits (±values, or lower/upper); infinite ones left out."""
    lines = []
    if values is None:
        return lines
    for j, v in enumerate(np.asarray(values, float)):
        levels = [v, -v] if symmetric else [v]
        if lower is not None:
            levels.append(float(lower[j]))
        for y in levels:
            if math.isfinite(y):
                lines.append({"type": "line", "xref": "paper", "x0": 0, "x1": 1, "yref": "y",
                              "y0": float(f"{y:.{DIGITS}g}"), "y1": float(f"{y:.{DIGITS}g}"),
                              "line": {"color": colours[j % len(colours)], "width": 1, "dash": "dash"}})
    return lines


def _joint_figure(data: FigureData, key: str, title: str, unit: str, limits: list[dict]) -> dict[str, object]:
    values = getattr(data, key)
    traces = [{"type": "scatter", "mode": "lines", "name": name, "x": _ref("t"), "y": _num(values[:, j]),
               "line": {"color": JOINT_COLOURS[j % len(JOINT_COLOURS)], "width": 1.6}}
              for j, name in enumerate(data.joint_names)]
    return {"data": traces, "layout": _time_layout(title, data, unit, shapes=limits)}


def _time_figures(data: FigureData) -> dict[str, dict[str, object]]:
    """The plots against time, by div id (see the module docstring)."""
    lim = data.limits
    figures = {
        "q": _joint_figure(data, "q", "joint positions (dashed: limits)", "q [rad]",
                           _limit_lines(lim.get("upper"), False, JOINT_COLOURS, lim.get("lower"))),
        "qd": _joint_figure(data, "qd", "joint velocities (dashed: limits)", "q̇ [rad/s]",
                            _limit_lines(lim.get("velocity"), True, JOINT_COLOURS)),
        "qdd": _joint_figure(data, "qdd", "joint accelerations (dashed: limits)", "q̈ [rad/s²]",
                             _limit_lines(lim.get("acceleration"), True, JOINT_COLOURS)),
    }
    if lim.get("jerk") is not None:
        figures["jerk"] = _joint_figure(data, "jerk", "joint jerk (finite differences; dashed: limits)",
                                        "jerk [rad/s³]", _limit_lines(lim["jerk"], True, JOINT_COLOURS))
    if data.sim_t.size:
        # σ_n is signed (its sign tells the branch); a log axis shows its magnitude.
        sigma = [{"type": "scatter", "mode": "lines", "name": "|σ_n|", "x": _ref("sim_t"),
                  "y": _num(np.abs(data.sigma_n), positive=True), "line": {"color": "#1f77b4"}},
                 {"type": "scatter", "mode": "lines", "name": "κ (geometric Jacobian)", "x": _ref("sim_t"),
                  "y": _num(data.kappa, positive=True), "yaxis": "y2", "line": {"color": "#d62728"}}]
        layout = _time_layout("smallest singular value |σ_n| and condition number κ", data, "|σ_n|", log=True)
        layout["yaxis"].update(_log_ticks(np.abs(data.sigma_n)))
        layout["yaxis2"] = {"title": {"text": "κ"}, "type": "log", "overlaying": "y", "side": "right",
                            "exponentformat": "e", "showgrid": False, "tickmode": "auto",
                            **_log_ticks(data.kappa)}
        figures["sigma"] = {"data": sigma, "layout": layout}
        error = [{"type": "scatter", "mode": "lines", "name": "task error ‖x − ξ‖", "x": _ref("sim_t"),
                  "y": _num(data.task_error, positive=True), "line": {"color": "#2ca02c"}}]
        layout = _time_layout("task error of the verifying simulation", data,
                              "‖x − ξ‖ (position [m], chart [rad])", log=True)
        layout["yaxis"].update(_log_ticks(data.task_error))
        if data.joint_distance is not None:
            error.append({"type": "scatter", "mode": "lines", "name": "‖q − q_singular‖ [rad]", "x": _ref("sim_t"),
                          "y": _num(data.joint_distance, positive=True), "yaxis": "y2",
                          "line": {"color": "#9467bd"}})
            layout["yaxis2"] = {"title": {"text": "‖q − q_singular‖ [rad]"}, "type": "log", "overlaying": "y",
                                "side": "right", "exponentformat": "e", "showgrid": False, "tickmode": "auto",
                                **_log_ticks(data.joint_distance)}
        figures["error"] = {"data": error, "layout": layout}
    if data.orientation is not None:
        rot = [{"type": "scatter", "mode": "lines", "name": f"r{axis}", "x": _ref("t"),
                "y": _num(data.orientation[:, i]), "line": {"color": JOINT_COLOURS[i]}}
               for i, axis in enumerate("xyz")]
        figures["orientation"] = {"data": rot, "layout": _time_layout(
            "tip orientation: rotation vector of R₀ᵀR(t), from the start", data, "[rad]")}
    return figures


def page_document(data: FigureData) -> dict[str, object]:
    """The JSON embedded in a problem page (see the module docstring)."""
    return {"arrays": {"t": _num(data.t), "sim_t": _num(data.sim_t)},
            "figures": {ARM_ID: _arm_figure(data), **_time_figures(data)},
            "frames": {"t": _num(data.frames_t), "q": _num(np.asarray(data.q)[_frame_rows(data)])}}


def _frame_rows(data: FigureData) -> np.ndarray:
    """The rows of ``data.t`` the animation's frames were taken at."""
    return np.searchsorted(data.t, data.frames_t).clip(0, max(data.t.size - 1, 0))
