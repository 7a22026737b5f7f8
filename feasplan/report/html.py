r"""The HTML report: a page per problem with the arm moving along the plan, and ``report.html``.

- :func:`problem_page` — one standalone page per problem: a header (name, status, figures,
  the whole message, links to the problem's JSON and to ``report.html``), an interactive
  view of the arm moving along the plan (its skeleton — joint frames as markers, links as
  lines — the tip path and the marks: start, goal, singular pose, waypoints; 3-D for
  spatial arms, the plane for planar ones) with a time slider and play/pause, and below
  it the plots of the PNG made interactive: ``q``, ``q̇``, ``q̈`` (and the jerk when it is
  limited) against their limits, ``σ_n`` and ``κ``, the task error (and, for approaches,
  ``‖q − q_singular‖``), the tip orientation of spatial arms; the phases as shaded bands
  and a cursor at the animation's time. All from :class:`~feasplan.report.figures.FigureData`.
- :func:`index_page` — ``report.html``: every problem of the batch in a table sortable by
  clicking a column header, with the counts by status.
- :func:`plotly_js` — the plotly.js bundle, written once per report as
  :data:`PLOTLY_JS` beside the pages, which load it with ``<script src="plotly.min.js">``:
  the report works offline and a page is small (floats of the embedded figures are rounded
  to :data:`DIGITS` significant digits; the time axes are stored once and referenced).

Pages are readable on a phone (viewport meta, responsive figures, a layout that stacks).
A page's URL hash selects the animation's frame: ``#frame=K`` (``K < 0`` counts from the
end) or ``#t=SECONDS`` (the nearest frame). ``report.html#sort=KEY`` (``#sort=-KEY``:
descending) sorts the index on load by a column (its ``data-key``, e.g. ``duration``).

The figures are plain plotly.js JSON in ``<script type="application/json"
id="feasplan-data">``: ``{"arrays": {name: [...]}, "figures": {div id: {"data", "layout",
"frames"?}}, "frames": {"t": (F,), "q": (F, n)}}``, where ``{"$array": name}`` anywhere
in a figure stands for ``arrays[name]``. Nothing here imports plotly but :func:`plotly_js`.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Sequence

import numpy as np

from .figures import FigureData
from .summary import Summary

__all__ = ["problem_page", "index_page", "plotly_js", "page_document", "PLOTLY_JS", "INDEX_NAME", "DIGITS",
           "DATA_ID", "ARM_ID"]

PLOTLY_JS = "plotly.min.js"
"""The file name of the shared plotly.js bundle, beside the pages."""

INDEX_NAME = "report.html"
"""The file name of the index page."""

DIGITS = 5
"""Significant digits of the floats embedded in a page."""

PHASE_LABEL_MIN = 0.1
"""A phase band is labelled only when it spans at least this fraction of the time axis
(a 0.016 s joint move beside a 0.24 s exit would print over its neighbour)."""

FEW_DECADES = 2.0
"""A log axis spanning fewer decades than this is ticked at 1, 2 and 5 of each decade
(plotly's ``dtick="D2"``); otherwise plotly's own decades. Without it plotly labels every
digit of a narrow range and the labels overlap."""

DATA_ID = "feasplan-data"
"""The id of the ``<script type="application/json">`` holding a page's figures."""

ARM_ID = "arm"
"""The id of the animated view (and its figure's key)."""

STATUS_COLOURS = {"ok": "#1a7f37", "infeasible": "#9a6700", "invalid": "#8250df", "failed": "#cf222e"}
"""Badge colour of each status."""

JOINT_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                 "#bcbd22", "#17becf")
PHASE_COLOURS = {"self_motion": "rgba(255,165,0,0.16)", "exit": "rgba(31,119,180,0.10)",
                 "approach": "rgba(44,160,44,0.12)"}
MIN_PLAY_SECONDS = 3.0
"""Play shows the motion in real time, slowed down so that it lasts at least this long [s]."""


def plotly_js() -> bytes:
    """The plotly.js bundle (minified, ~4.8 MB) that every page loads as :data:`PLOTLY_JS`."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs().encode()


# --- numbers -------------------------------------------------------------------------------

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


def _fmt(value: float | None, spec: str = ".3g") -> str:
    if value is None or not math.isfinite(value):
        return ""
    return format(value, spec)


# --- figures -------------------------------------------------------------------------------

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


# --- pages ---------------------------------------------------------------------------------

_CSS = """
*{box-sizing:border-box}
body{font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1f2328;background:#f6f8fa}
main{max-width:1200px;margin:0 auto;padding:12px}
h1{font-size:1.35em;margin:.2em 0;word-break:break-word}
a{color:#0969da}
.badge{display:inline-block;padding:.1em .6em;border-radius:1em;color:#fff;font-weight:600;font-size:.9em}
.card{background:#fff;border:1px solid #d0d7de;border-radius:8px;padding:10px;margin:10px 0}
.facts{display:grid;grid-template-columns:repeat(auto-fill,minmax(190px,1fr));gap:4px 16px;margin:.5em 0}
.facts div{display:flex;justify-content:space-between;gap:8px;border-bottom:1px dotted #d0d7de}
.facts dt{color:#59636e;white-space:nowrap}
.facts dd{margin:0;font-variant-numeric:tabular-nums;text-align:right;white-space:nowrap}
.facts dd.text{white-space:normal;overflow-wrap:anywhere;min-width:0}
.message{white-space:pre-wrap;word-break:break-word;margin:.5em 0 0}
#arm{width:100%;height:min(78vh,640px);min-height:380px}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(min(100%,520px),1fr));gap:10px}
.plot{width:100%;height:330px}
.note{color:#59636e;font-size:.9em;margin:.3em 0}
table{border-collapse:collapse;width:100%;background:#fff;font-size:.92em}
th,td{border-bottom:1px solid #d0d7de;padding:5px 8px;text-align:left;vertical-align:top}
th{cursor:pointer;user-select:none;white-space:nowrap;background:#eef1f4;position:sticky;top:0}
th[aria-sort=ascending]::after{content:" ▲"}th[aria-sort=descending]::after{content:" ▼"}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.msg{min-width:16em}td.name{white-space:nowrap}
.scroll{overflow-x:auto}
"""

_PAGE_JS = r"""
(function () {
  const doc = JSON.parse(document.getElementById("%(data_id)s").textContent);
  const resolve = (v) => {
    if (Array.isArray(v)) return (v.length && typeof v[0] === "number") ? v : v.map(resolve);
    if (v && typeof v === "object") {
      const keys = Object.keys(v);
      if (keys.length === 1 && keys[0] === "$array") return doc.arrays[v.$array];
      for (const k of keys) v[k] = resolve(v[k]);
    }
    return v;
  };
  const figures = resolve(doc.figures), times = doc.frames.t, n = times.length;
  const config = {responsive: true, displaylogo: false};
  function frameFromHash() {
    const h = new URLSearchParams(location.hash.slice(1));
    let k = 0;
    if (h.has("frame")) {
      k = parseInt(h.get("frame"), 10) || 0;
      if (k < 0) k += n;
    } else if (h.has("t")) {
      const t = parseFloat(h.get("t"));
      let best = Infinity;
      times.forEach((tk, i) => { if (Math.abs(tk - t) < best) { best = Math.abs(tk - t); k = i; } });
    }
    return Math.max(0, Math.min(n - 1, k));
  }
  const timePlots = [];
  function setCursor(k) {
    const t = times[k];
    for (const div of timePlots) {
      const i = div.layout.shapes.findIndex((s) => s.name === "cursor");
      if (i >= 0) Plotly.relayout(div, {["shapes[" + i + "].x0"]: t, ["shapes[" + i + "].x1"]: t});
    }
    const arm = document.getElementById("%(arm_id)s");
    arm.dataset.frame = String(k);
    const label = document.getElementById("frame-q");
    if (label) label.textContent = "t = " + t.toPrecision(4) + " s, q = [" +
      doc.frames.q[k].map((x) => x.toFixed(3)).join(", ") + "] rad";
  }
  const drawn = [];
  const start = n ? frameFromHash() : 0;
  for (const [id, fig] of Object.entries(figures)) {
    const div = document.getElementById(id);
    if (!div) continue;
    if (id === "%(arm_id)s") {
      Object.assign(fig.data[0], fig.frames[start].data[0]);
      fig.layout.sliders[0].active = start;
      drawn.push(Plotly.newPlot(div, {data: fig.data, layout: fig.layout, frames: fig.frames, config}).then(() => {
        div.on("plotly_animatingframe", (e) => setCursor(parseInt(e.name, 10)));
      }));
    } else {
      timePlots.push(div);
      drawn.push(Plotly.newPlot(div, fig.data, fig.layout, config));
    }
  }
  Promise.all(drawn).then(() => {
    if (n) setCursor(start);
    document.body.dataset.ready = "yes";
  });
  window.addEventListener("hashchange", () => {
    const arm = document.getElementById("%(arm_id)s");
    const k = frameFromHash();
    Plotly.animate(arm, [String(k)], {mode: "immediate", frame: {duration: 0, redraw: true},
                                      transition: {duration: 0}});
  });
})();
"""


def _head(title: str, plotly: bool) -> str:
    script = f'<script src="{PLOTLY_JS}" charset="utf-8"></script>' if plotly else ""
    return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{html.escape(title)}</title><style>{_CSS}</style>{script}</head>")


def _badge(status: str) -> str:
    colour = STATUS_COLOURS.get(status, "#59636e")
    return f'<span class="badge" style="background:{colour}">{html.escape(status)}</span>'


def _expected(summary: Summary) -> str:
    return "yes" if summary.as_expected else f"no (expected {summary.expect})"


def _verified(summary: Summary) -> str:
    return "" if summary.verified is None else ("yes" if summary.verified else "no")


def _json_script(document: object) -> str:
    text = json.dumps(document, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    return text.replace("<", "\\u003c")  # no "</script>" inside the element


TEXT_CLASS = ' class="text"'


def problem_page(summary: Summary, data: FigureData | None, json_name: str) -> bytes:
    """The standalone HTML page of one problem (UTF-8 bytes), to be written beside
    :data:`PLOTLY_JS` and :data:`INDEX_NAME`.

    Args:
        summary: the problem's row (the header's figures and its whole message).
        data: what to draw (:func:`~feasplan.report.figures.figure_data`), or ``None`` when nothing
            was planned (infeasible, invalid, failed early): the header and the message only.
        json_name: the problem's JSON file, relative to the page (linked).
    """
    facts = [("task", summary.task or "–"), ("expected", _expected(summary)),
             ("motion duration T [s]", _fmt(summary.duration, ".4g")),
             ("max task error", _fmt(summary.max_task_error, ".3g")),
             ("final task error", _fmt(summary.final_task_error, ".3g")),
             ("max |q̇|/limit", _fmt(summary.max_joint_velocity_ratio, ".4f")),
             ("verified", _verified(summary)), ("branch", "" if summary.branch is None else f"{summary.branch:+d}"),
             ("planning time [s]", _fmt(summary.time_taken, ".2f")), ("source", summary.source)]
    wrap = {"source"}  # free text may wrap anywhere; numbers never break
    dl = "".join(f"<div><dt>{html.escape(k)}</dt><dd{TEXT_CLASS if k in wrap else ''}>{html.escape(str(v))}</dd></div>"
                 for k, v in facts if v != "")
    header = (f'<div class="card"><p class="note"><a href="{INDEX_NAME}">← all problems</a> · '
              f'<a href="{html.escape(json_name)}">{html.escape(json_name)}</a></p>'
              f"<h1>{html.escape(summary.name)} {_badge(summary.status.value)}</h1>"
              f'<dl class="facts">{dl}</dl><p class="message">{html.escape(summary.message)}</p></div>')
    if data is None:
        why = ("the figures could not be drawn" if summary.status.value == "ok"
               else "nothing was planned, so there is no motion to show")
        body = f'<main>{header}<p class="note">No figures: {why}.</p></main>'
        return (_head(summary.name, plotly=False) + f"<body>{body}</body></html>\n").encode()
    view = "3-D, axes in m" if data.spatial else "the plane, axes in m"
    arm = (f'<div class="card"><h2 style="font-size:1.1em;margin:.2em 0">the arm along the plan ({view})</h2>'
           f'<div id="{ARM_ID}"></div><p class="note" id="frame-q"></p>'
           '<p class="note">Drag the slider or press play (real time, slowed down to at least '
           f'{MIN_PLAY_SECONDS:g} s); drag the view to turn it. Link a frame with <code>#frame=K</code> or '
           '<code>#t=SECONDS</code>.</p></div>')
    document = page_document(data)
    plots = "".join(f'<div class="card"><div id="{i}" class="plot"></div></div>' for i in document["figures"]
                    if i != ARM_ID)
    body = (f"<main>{header}{arm}<div class=\"grid\">{plots}</div></main>"
            f'<script type="application/json" id="{DATA_ID}">{_json_script(document)}</script>'
            f"<script>{_PAGE_JS % {'data_id': DATA_ID, 'arm_id': ARM_ID}}</script>")
    return (_head(summary.name, plotly=True) + f"<body>{body}</body></html>\n").encode()


_INDEX_COLUMNS = (("name", "name", "text"), ("task", "task", "text"), ("status", "status", "text"),
                  ("expected", "expected", "text"), ("duration", "T [s]", "number"),
                  ("max_task_error", "max task error", "number"),
                  ("max_joint_velocity_ratio", "max |q̇|/limit", "number"), ("verified", "verified", "text"),
                  ("time_taken", "time [s]", "number"), ("message", "message", "text"))
"""The index's columns: (data-key, header, sort type)."""

_INDEX_JS = r"""
(function () {
  const table = document.getElementById("problems");
  const heads = Array.from(table.tHead.rows[0].cells);
  function sortBy(th, descending) {
    const col = heads.indexOf(th), numeric = th.dataset.type === "number";
    const value = (row) => {
      const cell = row.cells[col], raw = cell.dataset.sort !== undefined ? cell.dataset.sort : cell.textContent;
      return numeric ? (raw === "" ? NaN : parseFloat(raw)) : raw.toLowerCase();
    };
    const rows = Array.from(table.tBodies[0].rows);
    rows.sort((a, b) => {
      const x = value(a), y = value(b);
      if (numeric) {
        if (isNaN(x) || isNaN(y)) return isNaN(x) - isNaN(y);  // blanks last either way
        return descending ? y - x : x - y;
      }
      return descending ? y.localeCompare(x) : x.localeCompare(y);
    });
    heads.forEach((h) => h.removeAttribute("aria-sort"));
    th.setAttribute("aria-sort", descending ? "descending" : "ascending");
    for (const row of rows) table.tBodies[0].appendChild(row);
  }
  heads.forEach((th) => th.addEventListener("click", () =>
    sortBy(th, th.getAttribute("aria-sort") === "ascending")));
  const key = new URLSearchParams(location.hash.slice(1)).get("sort");
  if (key) {
    const th = heads.find((h) => h.dataset.key === key.replace(/^-/, ""));
    if (th) sortBy(th, key.startsWith("-"));
  }
})();
"""


def index_page(summaries: Sequence[Summary], pages: dict[str, str]) -> bytes:
    """``report.html`` (UTF-8 bytes): the counts by status and a table of every problem,
    sortable by clicking a column header (a second click reverses; blanks stay last).

    Args:
        summaries: the rows, in batch order.
        pages: problem name → its page, relative to the index; a problem without one is
            listed without a link (only the first row of a name is linked).
    """
    counts: dict[str, int] = {}
    for s in summaries:
        counts[s.status.value] = counts.get(s.status.value, 0) + 1
    unexpected = [s.name for s in summaries if not s.as_expected]
    tally = ", ".join(f"{v} {_badge(k)}" for k, v in sorted(counts.items()))
    verdict = ("all as expected" if not unexpected else
               "not as expected: " + ", ".join(html.escape(n) for n in unexpected))
    head = "".join(f'<th data-key="{k}" data-type="{t}" scope="col">{html.escape(label)}</th>'
                   for k, label, t in _INDEX_COLUMNS)
    rows, linked = [], set()
    for s in summaries:
        page = pages.get(s.name) if s.name not in linked else None
        linked.add(s.name)
        name = (f'<a href="{html.escape(page)}">{html.escape(s.name)}</a>' if page else html.escape(s.name))

        def num(v: float, spec: str) -> str:
            shown = _fmt(v, spec)
            return f'<td class="num" data-sort="{repr(float(v)) if shown else ""}">{shown}</td>'

        rows.append(f'<tr><td class="name">{name}</td>'
                    f"<td>{html.escape(s.task)}</td>"
                    f'<td data-sort="{s.status.value}">{_badge(s.status.value)}</td>'
                    f"<td>{html.escape(_expected(s))}</td>{num(s.duration, '.4g')}"
                    f"{num(s.max_task_error, '.3g')}{num(s.max_joint_velocity_ratio, '.4f')}"
                    f"<td>{_verified(s)}</td>{num(s.time_taken, '.2f')}"
                    f'<td class="msg">{html.escape(s.message)}</td></tr>')
    body = (f'<main><h1>feasplan report</h1><p>{len(summaries)} problems: {tally}; {verdict}.</p>'
            '<p class="note">Click a column header to sort (again to reverse); a name opens the problem\'s '
            'page with the arm moving.</p>'
            f'<div class="scroll"><table id="problems"><thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(rows)}</tbody></table></div></main><script>{_INDEX_JS}</script>')
    return (_head("feasplan report", plotly=False) + f"<body>{body}</body></html>\n").encode()
