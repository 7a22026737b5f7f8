"""The markdown tables of ``feasplan bench`` (``bench.md``)."""

from __future__ import annotations

import math

import numpy as np

from .cases import STAGES
from .report import BenchReport

__all__ = ["render_markdown", "TABLE_COLUMNS"]

TABLE_COLUMNS = {
    "methods": ("case", "method", "verdict", "max task err", "max err along u_n", "T [s]",
                "peak q̇/limit", "singular end", "time [s]"),
    "stages": ("case", "status", "branch", *(f"{k} [s]" for k in STAGES)),
    "optimum": ("case", "reference", "T* [s]", "feasplan T [s]", "feasplan / T*",
                "IK+toppra T [s]", "IK+toppra / T*"),
    "grid": ("grid (uniform+graded)", "points", "path [s]", "lift [s]", "retime [s]", "total [s]",
             "duration [s]", "status"),
    "dof": ("robot", "joints", "grid points", "path [s]", "lift [s]", "retime [s]", "verify [s]",
            "total [s]", "duration [s]", "status"),
    "batch": ("workers", "problems", "wall [s]", "problems/s", "statuses"),
    "engines": ("engine", "workers", "problems", "wall [s]", "problems/s", "overhead [ms/problem]", "statuses"),
    "memory": ("problems", "wall [s]", "peak RSS [MiB]", "error"),
    "online_timing": ("run", "joints", "cycles", "median [ms]", "p99 [ms]", "max [ms]", "native", "statuses"),
    "online_exit": ("method", "moved along sign(a)·u_n [m]", "of commanded", "off the line [m]", "peak q̇/limit",
                    "note"),
}
"""The columns of each markdown table in ``bench.md``."""


_LEGEND = (
    "Task error ‖ξ(t) − f(q(t))‖ in task units (m; rad for orientation charts); for "
    "IK + toppra it is the largest distance of f(q_spline(s)) from the path. *T*: the "
    "motion's duration (the controllers run on feasplan's ξ(t), so theirs is feasplan's). "
    "*singular end*: for exits, when κ = σ₁/σₙ first drops below 17 and when the tip is "
    "first 1 % of the path away from f(q_s); for approaches, ‖q(T) − q_s‖. *time*: "
    "feasplan plan + retime + verify (median; a track case: the simulation), one "
    "simulation for a controller, IK + spline + toppra for the last row. Verdicts: "
    "`tracks` = task error within feasplan's verification tolerance (1e−6 × path size); "
    "`deviates` = more; `stuck` = never 1 % out; `halted` = Servo's scale is 0; "
    "`diverges` = the integration broke down."
)
"""The legend under the methods table."""


def _f(value: object, spec: str) -> str:
    if value is None:
        return "—"
    if isinstance(value, (float, np.floating, int, np.integer)):
        v = float(value)
        if math.isnan(v):
            return "—"
        if math.isinf(v):
            return "∞"
        return format(int(v), spec) if spec.endswith("d") else format(v, spec)
    return str(value)


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(columns: tuple[str, ...], rows: list[tuple[object, ...]]) -> list[str]:
    lines = ["| " + " | ".join(_cell(c) for c in columns) + " |",
             "|" + "|".join("---" for _ in columns) + "|"]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]
    return lines


def render_markdown(report: BenchReport) -> str:
    """``bench.md``: the tables of :data:`TABLE_COLUMNS` with a short legend."""
    m = report.machine
    vers = ", ".join(f"{k} {v}" for k, v in m.get("versions", {}).items() if v)
    out = [f"# feasplan bench — suite `{report.suite}`", "",
           f"{m.get('platform')}, {m.get('cpu_count')} CPUs, Python {m.get('python')}; {vers}.  ",
           (f"Started {report.started}; wall time {_f(report.wall_time, '.1f')} s; timings are "
            f"medians of {report.repeat} run(s) where repeated."), ""]
    out += ["## Cases × methods", ""]
    rows = []
    for c in report.cases:
        for r in c["methods"]:
            rows.append((c["name"], r["method"], r["verdict"], _f(r["max_task_error"], ".2e"),
                         _f(r["max_error_u_n"], ".2e"), _f(r["duration"], ".4g"),
                         _f(r["peak_velocity_ratio"], ".4g"), r["singular_end"] or "—",
                         _f(r["time_s"], ".3g")))
    out += _table(TABLE_COLUMNS["methods"], rows)
    out += ["", _LEGEND, ""]
    out += [f"## feasplan stage times [s] (median of {report.repeat})", ""]
    rows = []
    for c in report.cases:
        fp = c["feasplan"]
        st = fp.get("stage_times_median", {})
        rows.append((c["name"], fp.get("status"), _f(fp.get("branch"), "+d"),
                     *(_f(st.get(k), ".3g") for k in STAGES)))
    out += _table(TABLE_COLUMNS["stages"], rows)
    out += ["", "## The optimum", ""]
    rows = [(o["case"], o["reference"], _f(o["T_optimum"], ".5g"), _f(o["T_feasplan"], ".5g"),
             _f(o["ratio_feasplan"], ".5f"), _f(o["T_ik_toppra"], ".5g"),
             _f(o["ratio_ik_toppra"], ".5f"))
            for o in report.optimum]
    out += _table(TABLE_COLUMNS["optimum"], rows)
    sc = report.scaling
    out += ["", "## Scaling: planning time against grid size", "",
            (f"Shipped problem `{sc.get('grid_case', '')}` (its branch): `plan_line` + `lift_path` + "
             "`retime_toppra` on `path_grid(n_uniform, n_graded)`."), ""]
    rows = [(f"{g['n_uniform']}+{g['n_graded']}"
             + (" (planner default)" if g.get("planner_default") else ""), g["grid_points"],
             _f(g["path_s"], ".3g"), _f(g["lift_s"], ".3g"), _f(g["retime_s"], ".3g"), _f(g["total_s"], ".3g"),
             _f(g["duration"], ".6g"), g["status"]) for g in sc.get("grid", [])]
    out += _table(TABLE_COLUMNS["grid"], rows)
    out += ["", "## Scaling: planning time against degrees of freedom", "",
            "`feasplan.plan` on shipped line exits (both branches tried, verification included).", ""]
    rows = [(d["robot"], d["n_joints"], _f(d["grid_points"], "d"), _f(d["path_s"], ".3g"),
             _f(d["lift_s"], ".3g"), _f(d["retime_s"], ".3g"), _f(d["verify_s"], ".3g"),
             _f(d["total_s"], ".3g"), _f(d["duration"], ".4g"), d["status"])
            for d in sc.get("dof", [])]
    out += _table(TABLE_COLUMNS["dof"], rows)
    cold = sc.get("cold_start")
    if cold:
        out += ["", "## Cold start", "",
                (f"`feasplan plan` of one problem ({cold['problem']}, a 2R line exit) in a fresh process: "
                 f"**{cold['wall_s']:.3g} s** wall (median of {cold['runs']}; min {cold['min_s']:.3g}, "
                 f"max {cold['max_s']:.3g}), interpreter start-up and imports included.")]
    for key, title in (("batch", "Batch throughput (`feasplan plan DIR`)"),
                       ("speedup", "Batch: one worker against two")):
        batch = sc.get(key)
        if not batch:
            continue
        kinds = batch.get("kinds", {})
        out += ["", f"## {title}", "",
                (f"{batch.get('count')} generated planar-2R problems ({kinds.get('exit')} line "
                 f"exits, {kinds.get('approach')} line approaches; seed {batch.get('seed')}), one "
                 "YAML file each, planned by `feasplan plan DIR` in a fresh process: the wall time "
                 "includes the interpreter's and the workers' start-up."), ""]
        runs = batch.get("runs", [])
        rows = [(b["workers"], b["problems"], _f(b["wall_s"], ".3g"), _f(b["problems_per_s"], ".3g"),
                 ", ".join(f"{v} {k}" for k, v in sorted(b["statuses"].items()))) for b in runs]
        out += _table(TABLE_COLUMNS["batch"], rows)
        one = next((b for b in runs if b["workers"] == "1"), None)
        two = next((b for b in runs if b["workers"] == "2"), None)
        if one and two and two["wall_s"] > 0:
            out += ["", f"Two workers: {one['wall_s'] / two['wall_s']:.2f}× faster than one."]
    engines = sc.get("engines")
    if engines:
        out += ["", "## Engines: the local pool and Dask", "",
                (f"{engines['count']} generated planar-2R problems through `feasplan plan DIR` (a fresh process) "
                 "with `--workers N` and with `--scheduler` on a Dask cluster started here (`dask scheduler`, "
                 "N × `dask worker --nthreads 1`). Overhead: (wall × workers − Σ plan time) / problems — "
                 "start-up, loading, transport and writing per problem."), ""]
        rows = [(e["engine"], e["workers"], e["problems"], _f(e["wall_s"], ".3g"), _f(e["problems_per_s"], ".3g"),
                 _f(e["overhead_ms"], ".3g"), ", ".join(f"{v} {k}" for k, v in sorted(e["statuses"].items())))
                for e in engines["runs"]]
        out += _table(TABLE_COLUMNS["engines"], rows)
    memory = sc.get("memory")
    if memory:
        out += ["", "## Memory of a batch", "",
                "Peak resident memory of the batch's own process (`ru_maxrss`; 2 workers), a fresh process each.", ""]
        rows = [(m["problems"], _f(m.get("wall_s"), ".3g"), _f(m.get("peak_rss_mib"), ".4g"), m.get("error", ""))
                for m in memory]
        out += _table(TABLE_COLUMNS["memory"], rows)
    online = sc.get("online")
    if online:
        out += ["", "## Online servo: the time of a cycle", "",
                (f"`feasplan.online.Servo.step` at dt = {online['dt_s'] * 1e3:g} ms, one process (wall time "
                 "per call; the near-singular cycles run the Python law)."), ""]
        rows = [(r["run"], r["joints"], r["cycles"], _f(r["median_ms"], ".3f"), _f(r["p99_ms"], ".3f"),
                 _f(r["max_ms"], ".3f"), "yes" if r["compiled"] else "no",
                 ", ".join(f"{v} {k}" for k, v in sorted(r["statuses"].items()))) for r in online["timing"]]
        out += _table(TABLE_COLUMNS["online_timing"], rows)
        out += ["", "## Online servo: out of the UR5's stretched elbow", "",
                (f"A constant twist of {online['speed_m_s']:g} m/s along sign(a)·u_n for 1 s from σ_n = 0, the "
                 "states fed back every cycle; the baselines as velocity commands with uniform joint-speed "
                 "scaling (no acceleration limit), feasplan's servo within v and a."), ""]
        rows = [(r["method"], _f(r["moved_m"], ".4g"), _f(r["fraction"], ".3f"), _f(r["off_line_m"], ".1e"),
                 _f(r["peak_velocity_ratio"], ".3f"), r["note"] or "—") for r in online["exit"]]
        out += _table(TABLE_COLUMNS["online_exit"], rows)
    return "\n".join(out) + "\n"
