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
  to :data:`~feasplan.report.plotly_figures.DIGITS` significant digits; the time axes are stored
  once and referenced; :mod:`.plotly_figures` builds them).

Pages are readable on a phone (viewport meta, responsive figures, a layout that stacks).
A page's URL hash selects the animation's frame: ``#frame=K`` (``K < 0`` counts from the
end) or ``#t=SECONDS`` (the nearest frame). ``report.html#sort=KEY`` (``#sort=-KEY``:
descending) sorts the index on load by a column (its ``data-key``, e.g. ``duration``).

The figures are plain plotly.js JSON (:func:`~feasplan.report.plotly_figures.page_document`)
in ``<script type="application/json" id="feasplan-data">``; the pages' CSS and scripts are
the package files ``feasplan/report/assets/{report.css, page.js, index.js}``. Nothing here
imports plotly but :func:`plotly_js`.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Sequence
from functools import cache
from importlib import resources

from .figures import FigureData
from .plotly_figures import ARM_ID, MIN_PLAY_SECONDS, page_document
from .summary import Summary

__all__ = ["problem_page", "index_page", "plotly_js", "PLOTLY_JS", "INDEX_NAME", "DATA_ID", "ARM_ID"]

PLOTLY_JS = "plotly.min.js"
"""The file name of the shared plotly.js bundle, beside the pages."""

INDEX_NAME = "report.html"
"""The file name of the index page."""


DATA_ID = "feasplan-data"
"""The id of the ``<script type="application/json">`` holding a page's figures."""


STATUS_COLOURS = {"ok": "#1a7f37", "infeasible": "#9a6700", "invalid": "#8250df", "failed": "#cf222e"}
"""Badge colour of each status."""


def plotly_js() -> bytes:
    """The plotly.js bundle (minified, ~4.8 MB) that every page loads as :data:`PLOTLY_JS`."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs().encode()


# --- numbers -------------------------------------------------------------------------------


def _fmt(value: float | None, spec: str = ".3g") -> str:
    if value is None or not math.isfinite(value):
        return ""
    return format(value, spec)


# --- figures -------------------------------------------------------------------------------


# --- pages ---------------------------------------------------------------------------------


@cache
def _asset(name: str) -> str:
    """A file of ``feasplan/report/assets`` (the pages' CSS and scripts), read once."""
    return resources.files(__package__).joinpath("assets", name).read_text(encoding="utf-8")


def _head(title: str, plotly: bool) -> str:
    script = f'<script src="{PLOTLY_JS}" charset="utf-8"></script>' if plotly else ""
    return ('<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{html.escape(title)}</title><style>{_asset('report.css')}</style>{script}</head>")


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
            f"<script>{_asset('page.js') % {'data_id': DATA_ID, 'arm_id': ARM_ID}}</script>")
    return (_head(summary.name, plotly=True) + f"<body>{body}</body></html>\n").encode()


_INDEX_COLUMNS = (("name", "name", "text"), ("task", "task", "text"), ("status", "status", "text"),
                  ("expected", "expected", "text"), ("duration", "T [s]", "number"),
                  ("max_task_error", "max task error", "number"),
                  ("max_joint_velocity_ratio", "max |q̇|/limit", "number"), ("verified", "verified", "text"),
                  ("time_taken", "time [s]", "number"), ("message", "message", "text"))
"""The index's columns: (data-key, header, sort type)."""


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
            f'<tbody>{"".join(rows)}</tbody></table></div></main><script>{_asset("index.js")}</script>')
    return (_head("feasplan report", plotly=False) + f"<body>{body}</body></html>\n").encode()
