r"""``feasplan bench``: feasplan against what users reach for today, at a singularity.

``feasplan bench [--suite NAME] [--repeat N] [--out DIR]`` runs a fixed suite of exit,
approach and track cases (planar 2R, planar 3R, UR5 elbow) and writes ``DIR/bench.json``
(machine-readable: suite, machine, every figure of every method on every case) and
``DIR/bench.md`` (markdown tables), and prints the same markdown. Python:
:func:`run_bench` returns a :class:`BenchReport`.

For each case
-------------
**feasplan** plans it — plan + retime + verify (:func:`feasplan.planning.plan_exit` /
``plan_approach``, line paths), ``repeat`` times; stage times are medians. A *track* case
is the paper's Section 6: the open-loop law of Theorem 4.1 simulated on the given ``ξ(t)``.
Figures: verdict, max task error, max error along ``u_n``, duration, peak ``|q̇|/limit``.

**Baselines**, each on the *same* task-space trajectory ``ξ(t)`` feasplan planned
(``result.trajectory``; the formula for a track case), simulated with
:func:`feasplan.simulate.simulate` from the same start (``q_s``; ``q_start`` for an approach):

- *pseudo-inverse* ``w = J⁺(ξ̇ + k(ξ − x))``, ``k = 10``, ``J⁺`` truncated at the rank
  tolerance — the textbook resolved-rate law (Whitney 1969). At ``q_s``, ``J⁺`` has no
  component along ``u_n``: does it leave at all?
- *damped least squares* ``w = Jᵀ(JJᵀ + λ²I)⁻¹(ξ̇ + k(ξ − x))`` for ``λ ∈ {1e−3, 1e−2, 1e−1}``,
  ``k = 10`` (Wampler 1986; Nakamura & Hanafusa 1986) — with the max task error along ``u_n``.
- *MoveIt Servo's singularity velocity scaling* (:mod:`feasplan.benchmarks.servo`, after
  ``moveit_servo::velocityScalingFactorForSingularity`` in moveit2's
  ``moveit_servo/src/utils/common.cpp``; parameters ``lower_singularity_threshold = 17``,
  ``hard_stop_singularity_threshold = 30``, ``leaving_singularity_threshold_multiplier = 2``
  from ``servo_parameters.yaml``; the leaving rule from moveit2 PR #620): base velocity
  ``J⁺(ξ̇ + k(ξ − x))``; ``κ = σ₁/σₙ``; towards/away decided by Servo's look-ahead
  (``u = U[:, n]``, probe ``q + J⁺u/100``, flip ``u`` unless ``κ`` grows, towards iff
  ``uᵀẋ_c > 0``); for ``17 < κ < 30`` scale by ``1 − (κ − 17)/(upper − 17)`` with
  ``upper = 30`` towards and ``17 + 13·2 = 43`` away; halt (zero velocity) at ``κ ≥ 30``;
  then Servo's uniform joint-speed-limit scaling. Reported: does it get out (first time
  ``κ < 17``, first time 1 % of the path away from ``f(q_s)``), or is it halted?
- *IK at each waypoint, then toppra* (:mod:`feasplan.benchmarks.ik_retime`), as people do
  with MoveIt's ``computeCartesianPath``: 100 waypoints at even Cartesian arc length, IK
  by ``scipy.optimize.least_squares`` on ``f`` seeded by the previous solution (the first
  seed is ``q_s``; a failed sample is retried from perturbed seeds, like KDL / TRAC-IK
  restarts), a cubic spline of the joint waypoints in arc length (toppra's
  ``SplineInterpolator``), toppra on a uniform grid of 200 points
  (:func:`~feasplan.planning.retime.retime_toppra`). Reported: success, duration, dense
  peak ``|q̇|/limit``, and the max distance of ``f(q_spline(s))`` from the path (its
  *max task error* column) and its component along ``u_n``.

**The optimum** (:mod:`feasplan.benchmarks.optimum`), where the time-optimal duration under
the joint limits is known independently: the radial 2R exit ``(2, 0) → (1, 0)`` under
``|q̇| ≤ 1.5``, ``|q̈| ≤ 10`` (bang-coast-bang on the straight joint line: ``T* ≈ 1.5463 s``)
and a non-radial 2R line exit under velocity limits only (``T* = ∫ max_i |q_i'(s)|/v_i ds``
on the closed-form IK). Reported: feasplan's duration / ``T*``.

**Scaling** (:mod:`feasplan.benchmarks.scaling`): stages 1–3 against the grid size
(``path_grid(n_uniform, n_graded)``), ``plan_exit`` against the number of joints (2, 3, 6),
and the throughput of :func:`feasplan.batch.run_batch` with 1 and 2 workers.

Suites: ``default`` (a few minutes on 2 cores) and ``smoke`` (two cases, a 4-problem
batch; for tests). Timings are wall-clock after one untimed warm-up plan (imports, casadi
functions); controllers' times are one simulation each, not medians.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import logging
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .benchmarks.cases import ROW_KEYS, STAGES, CaseSpec, run_case
from .benchmarks.scaling import batch_throughput, dof_scaling, grid_scaling
from .errors import InvalidInput

__all__ = ["Suite", "SUITES", "BenchReport", "run_bench", "add_arguments", "run_from_args",
           "render_markdown", "TABLE_COLUMNS", "machine_info"]

log = logging.getLogger(__name__)

_V2 = (2.0, 2.0)
_A2 = (20.0, 20.0)

CASES = {
    "2r-exit-radial": CaseSpec(
        "2r-exit-radial", "planar2r", "exit", (0.0, 0.0), goal=(1.0, 0.0), velocity=(1.5, 1.5),
        acceleration=(10.0, 10.0), branch=1, optimum="radial_2r",
        note="straight in along u_n from full extension; the optimum is known in closed form"),
    "2r-exit-line": CaseSpec(
        "2r-exit-line", "planar2r", "exit", (0.0, 0.0), goal=(1.2, 0.6), velocity=_V2,
        acceleration=_A2, note="a line with a lateral component (in Im J0)"),
    "2r-exit-line-vlimits": CaseSpec(
        "2r-exit-line-vlimits", "planar2r", "exit", (0.0, 0.0), goal=(1.2, 0.6), velocity=_V2,
        acceleration=(1e4, 1e4), optimum="velocity_2r_line",
        note="the same line under velocity limits only (acceleration 1e4)"),
    "2r-approach-line": CaseSpec(
        "2r-approach-line", "planar2r", "approach", (0.0, 0.0), q_start=(0.4, 1.2), velocity=_V2,
        acceleration=_A2, note="into full extension along a line, arriving at rest"),
    "3r-exit-line": CaseSpec(
        "3r-exit-line", "planar3r", "exit", "stretched", goal_offsets=(0.5, 0.3),
        velocity=(2.0, 2.0, 2.0), acceleration=(20.0, 20.0, 20.0),
        note="goal = f(q_s) + 0.5·sign(a)u_n + 0.3·u_1"),
    "ur5-exit-elbow": CaseSpec(
        "ur5-exit-elbow", "ur5", "exit", "elbow",
        goal=(-0.5847, -0.0414, 0.626, 0.0419, 0.0014, 0.1988),
        velocity=(3.14,) * 6, acceleration=(15.0,) * 6,
        note="problems/ur5-elbow.yaml: out of the stretched elbow, rotating the tool"),
    "2r-track-section6": CaseSpec(
        "2r-track-section6", "planar2r", "track", (0.0, 0.0),
        trajectory=(("2 - t^2", "0"), 1.0), branch=1,
        note="the paper's Section 6, ξ(t) = (2 − t², 0); limits: the robot's defaults"),
}
"""Every case by name."""


@dataclass(frozen=True)
class Suite:
    """A named selection of cases and scaling measurements.

    Attributes:
        name: the suite's name.
        cases: names of :data:`CASES`.
        grid_sizes: ``(n_uniform, n_graded)`` pairs for the grid-size table.
        dof_robots: robots of the DOF table (:data:`~feasplan.benchmarks.scaling.DOF_CASES`).
        batch_count: problems in the throughput batch.
        batch_workers: worker counts timed.
    """

    name: str
    cases: tuple[str, ...]
    grid_sizes: tuple[tuple[int, int], ...]
    dof_robots: tuple[str, ...]
    batch_count: int
    batch_workers: tuple[int, ...] = (1, 2)


SUITES = {
    "default": Suite("default", tuple(CASES),
                     ((50, 10), (100, 20), (200, 40), (400, 80), (800, 160)),
                     ("planar2r", "planar3r", "elbow3", "ur5"), 100),
    "smoke": Suite("smoke", ("2r-exit-radial", "2r-track-section6"), ((50, 10), (100, 20)),
                   ("planar2r", "planar3r"), 4),
}
"""The suites by name."""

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
}
"""The columns of each markdown table in ``bench.md``."""


def machine_info() -> dict[str, object]:
    """Platform, CPU count and the versions of the numerical dependencies."""
    from importlib import metadata

    versions = {}
    for pkg in ("feasplan", "numpy", "scipy", "casadi", "toppra", "ruckig", "osqp"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {"platform": platform.platform(), "machine": platform.machine(),
            "processor": platform.processor() or None, "python": platform.python_version(),
            "cpu_count": os.cpu_count(), "versions": versions}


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
        return _plain({"suite": self.suite, "repeat": self.repeat, "machine": self.machine,
                       "started": self.started, "wall_time_s": self.wall_time,
                       "row_keys": list(ROW_KEYS), "cases": self.cases, "optimum": self.optimum,
                       "scaling": self.scaling})

    def method_rows(self) -> list[dict[str, object]]:
        """Every (case, method) row, flattened with the case name."""
        return [{"case": c["name"], **row} for c in self.cases for row in c["methods"]]


def _plain(value: object) -> object:
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


# -- markdown -------------------------------------------------------------------------------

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
            ("Planar 2R line exit to (1.2, 0.6), branch +1: `plan_line` + `lift_path` + "
             "`retime_toppra` on `path_grid(n_uniform, n_graded)`."), ""]
    rows = [(f"{g['n_uniform']}+{g['n_graded']}"
             + (" (planner default)" if g.get("planner_default") else ""), g["grid_points"],
             _f(g["path_s"], ".3g"), _f(g["lift_s"], ".3g"), _f(g["retime_s"], ".3g"), _f(g["total_s"], ".3g"),
             _f(g["duration"], ".6g"), g["status"]) for g in sc.get("grid", [])]
    out += _table(TABLE_COLUMNS["grid"], rows)
    out += ["", "## Scaling: planning time against degrees of freedom", "",
            "`plan_exit` along a line (both branches tried, verification included).", ""]
    rows = [(d["robot"], d["n_joints"], _f(d["grid_points"], "d"), _f(d["path_s"], ".3g"),
             _f(d["lift_s"], ".3g"), _f(d["retime_s"], ".3g"), _f(d["verify_s"], ".3g"),
             _f(d["total_s"], ".3g"), _f(d["duration"], ".4g"), d["status"])
            for d in sc.get("dof", [])]
    out += _table(TABLE_COLUMNS["dof"], rows)
    batch = sc.get("batch", {})
    kinds = batch.get("kinds", {})
    out += ["", "## Batch throughput (`feasplan plan`)", "",
            (f"{batch.get('count')} generated planar-2R problems ({kinds.get('exit')} line "
             f"exits, {kinds.get('approach')} line approaches; seed {batch.get('seed')}), one "
             "YAML file each, through `run_batch`; wall time includes starting the workers."), ""]
    rows = [(b["workers"], b["problems"], _f(b["wall_s"], ".3g"), _f(b["problems_per_s"], ".3g"),
             ", ".join(f"{v} {k}" for k, v in sorted(b["statuses"].items())))
            for b in batch.get("runs", [])]
    out += _table(TABLE_COLUMNS["batch"], rows)
    return "\n".join(out) + "\n"


# -- the run --------------------------------------------------------------------------------

def _warm_up() -> None:
    """One untimed plan: imports (toppra pulls in matplotlib), casadi functions, caches."""
    from .planning import plan_exit
    from .robots import make_robot

    plan_exit(make_robot("planar2r"), [0.0, 0.0], [1.5, 0.3], velocity=[2.0, 2.0], branch=1)


def run_bench(suite: str = "default", repeat: int = 3, out_dir: str = "bench",
              progress: Callable[[str], None] | None = None) -> BenchReport:
    """Run a suite and write ``out_dir/bench.json`` and ``out_dir/bench.md``.

    Args:
        suite: a key of :data:`SUITES` (``"default"`` or ``"smoke"``).
        repeat: runs per timed measurement (≥ 1); timings are medians.
        out_dir: output folder (created).
        progress: called with one line of text per step (e.g. to print on stderr).

    Raises:
        InvalidInput: unknown suite, ``repeat < 1``, or ``out_dir`` not writable.
    """
    from .batch import prepare_output
    from .report import write_atomic

    if suite not in SUITES:
        raise InvalidInput(f"--suite: unknown suite {suite!r}; "
                           f"allowed: {', '.join(sorted(SUITES))}")
    if isinstance(repeat, bool) or not isinstance(repeat, (int, np.integer)) or repeat < 1:
        raise InvalidInput(f"--repeat must be a positive integer, got {repeat!r}")
    repeat = int(repeat)
    say = progress or (lambda msg: log.info("%s", msg))
    out_dir = prepare_output(out_dir)
    spec = SUITES[suite]
    started = time.perf_counter()
    report = BenchReport(suite, repeat, machine_info(),
                         _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    say(f"feasplan bench: suite {suite}, repeat {repeat}: warming up")
    _warm_up()
    for k, name in enumerate(spec.cases, start=1):
        say(f"[{k}/{len(spec.cases)}] case {name}")
        case = run_case(CASES[name], repeat, say)
        report.cases.append(case)
        if case["optimum"] is not None:
            report.optimum.append(case["optimum"])
    say("scaling")
    report.scaling["grid"] = grid_scaling(spec.grid_sizes, repeat, say)
    report.scaling["dof"] = dof_scaling(spec.dof_robots, repeat, say)
    report.scaling["batch"] = batch_throughput(spec.batch_count, spec.batch_workers, progress=say)
    report.wall_time = time.perf_counter() - started
    report.markdown = render_markdown(report)
    paths = {"json": os.path.join(out_dir, "bench.json"), "md": os.path.join(out_dir, "bench.md")}
    write_atomic(paths["json"], json.dumps(report.to_dict(), indent=1, allow_nan=False).encode())
    write_atomic(paths["md"], report.markdown.encode())
    report.files = paths
    say(f"wrote {paths['json']} and {paths['md']} ({report.wall_time:.1f} s)")
    return report


# -- the command ----------------------------------------------------------------------------

def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``feasplan bench``."""
    parser.add_argument("--suite", default="default", choices=sorted(SUITES), metavar="NAME",
                        help=f"which suite: {', '.join(sorted(SUITES))} (default: default)")
    parser.add_argument("--repeat", type=int, default=3, metavar="N",
                        help="runs per timed measurement; timings are medians (default: 3)")
    parser.add_argument("--out", default="bench", metavar="DIR",
                        help="output folder for bench.json and bench.md (default: bench)")


def run_from_args(args: argparse.Namespace) -> int:
    """Run the bench from parsed arguments, print the tables; returns the exit code 0."""
    def progress(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    report = run_bench(args.suite, args.repeat, args.out, progress=progress)
    print(report.markdown, end="")
    return 0
