r"""``feasplan bench``: feasplan against what users reach for today, at a singularity.

``feasplan bench [--suite NAME] [--repeat N] [--out DIR] [--problems DIR]`` runs a fixed
suite of exit, approach and track cases (planar 2R, planar 3R, UR5 elbow) — shipped
problems, read by name from the problem files in ``problems/`` — and writes ``DIR/bench.json``
(machine-readable: suite, machine, every figure of every method on every case) and
``DIR/bench.md`` (markdown tables), and prints the same markdown. Python:
:func:`run_bench` returns a :class:`BenchReport`.

For each case
-------------
**feasplan** plans it — :func:`feasplan.plan`: path + lift + retime + verify, ``repeat``
times; stage times are medians. A *track* case is the paper's Section 6: Section 3 at
``t = 0``, then the open-loop law of Theorem 4.1 verified on the given ``ξ(t)``.
Figures: verdict, max task error, max error along ``u_n``, duration, peak ``|q̇|/limit``.

**Baselines**, each on the *same* task-space trajectory ``ξ(t)`` feasplan planned
(``result.trajectory``; the formula for a track case), simulated with
:func:`feasplan.simulation.simulator.simulate` from the same start (``q_s``; ``q_start`` for an approach):

- *pseudo-inverse* ``w = J⁺(ξ̇ + k(ξ − x))``, ``k = 10``, ``J⁺`` truncated at the rank
  tolerance — the textbook resolved-rate law (Whitney 1969). At ``q_s``, ``J⁺`` has no
  component along ``u_n``: does it leave at all?
- *damped least squares* ``w = Jᵀ(JJᵀ + λ²I)⁻¹(ξ̇ + k(ξ − x))`` for ``λ ∈ {1e−3, 1e−2, 1e−1}``,
  ``k = 10`` (Wampler 1986; Nakamura & Hanafusa 1986) — with the max task error along ``u_n``.
- *MoveIt Servo's singularity velocity scaling* (:mod:`feasplan.bench.servo`, after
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
- *IK at each waypoint, then toppra* (:mod:`feasplan.bench.ik_retime`), as people do
  with MoveIt's ``computeCartesianPath``: 100 waypoints at even Cartesian arc length, IK
  by ``scipy.optimize.least_squares`` on ``f`` seeded by the previous solution (the first
  seed is ``q_s``; a failed sample is retried from perturbed seeds, like KDL / TRAC-IK
  restarts), a cubic spline of the joint waypoints in arc length (toppra's
  ``SplineInterpolator``), toppra on a uniform grid of 200 points
  (:func:`~feasplan.planning.timing.toppra.retime_toppra`). Reported: success, duration, dense
  peak ``|q̇|/limit``, and the max distance of ``f(q_spline(s))`` from the path (its
  *max task error* column) and its component along ``u_n``.

**The optimum** (:mod:`feasplan.bench.optimum`), where the time-optimal duration under
the joint limits is known independently: the radial 2R exit ``(2, 0) → (1, 0)`` under
``|q̇| ≤ 1.5``, ``|q̈| ≤ 10`` (bang-coast-bang on the straight joint line: ``T* ≈ 1.5463 s``)
and a non-radial 2R line exit under velocity limits only (``T* = ∫ max_i |q_i'(s)|/v_i ds``
on the closed-form IK). Reported: feasplan's duration / ``T*``.

**Scaling** (:mod:`feasplan.bench.scaling`): stages 1–3 against the grid size
(``path_grid(n_uniform, n_graded)``), :func:`feasplan.plan` against the number of joints
(2, 3, 6), ``feasplan plan`` of one problem from a cold start, and the throughput of
``feasplan plan DIR`` (a fresh process, start-up included) with 1 and 2 workers and the
default, on 100 problems and (1 → 2 workers) on 400.

**The online servo** (:mod:`feasplan.bench.online`): the per-cycle time of
:meth:`feasplan.online.Servo.step` (median, p99) for a 6- and a 7-joint arm, and the motion
a constant twist along ``sign(a)·u_n`` gets out of the UR5's stretched elbow in 1 s,
against MoveIt Servo's scaling, damped least squares and J-PARSE.

Suites: ``default`` (a few minutes on 2 cores) and ``smoke`` (two cases, a 4-problem
batch; for tests). Timings are wall-clock after one untimed warm-up plan (imports, casadi
functions); controllers' times are one simulation each, not medians.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import logging
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInput
from ..io.loader import load_problems
from ..request.base import Request
from ..request.tasks import ExitRequest
from .cases import run_case
from .engines import batch_memory, engine_throughput
from .markdown import render_markdown
from .report import BenchReport
from .scaling import batch_throughput, cold_start, dof_scaling, grid_scaling

__all__ = ["Suite", "SUITES", "BenchReport", "run_bench", "add_arguments", "run_from_args",
           "machine_info", "PROBLEMS_DIR"]

log = logging.getLogger(__name__)

PROBLEMS_DIR = Path("problems")
"""Where the bench reads its cases by default: ``problems/`` of the current folder (the
repository's, where the README's commands run); ``--problems DIR`` names another."""


@dataclass(frozen=True)
class Suite:
    """A named selection of cases and scaling measurements.

    Attributes:
        name: the suite's name.
        cases: names of shipped problems, each run by every method.
        grid_case: the line exit whose stages 1–3 are timed against the grid size.
        grid_sizes: ``(n_uniform, n_graded)`` pairs for the grid-size table.
        dof_cases: line exits of robots with growing joint counts (the DOF table).
        batch_count: problems in the throughput batch.
        batch_workers: worker counts timed (``None``: the default).
        speedup_count: problems in the 1 → 2 workers comparison (0: none).
        engine_count: problems in the local-pool-against-Dask comparison (0: none).
        engine_workers: worker counts in that comparison.
        memory_counts: problem counts whose batch's peak memory is measured.
    """

    name: str
    cases: tuple[str, ...]
    grid_case: str
    grid_sizes: tuple[tuple[int, int], ...]
    dof_cases: tuple[str, ...]
    batch_count: int
    batch_workers: tuple[int | None, ...] = (1, 2, None)
    speedup_count: int = 0
    engine_count: int = 0
    engine_workers: tuple[int, ...] = (1, 2)
    memory_counts: tuple[int, ...] = ()
    online_cycles: int = 0
    online_compiled: str = "native"


SUITES = {
    "default": Suite("default", ("exit-2r-radial", "exit-2r-line-up", "exit-2r-line-vlimits",
                                 "approach-2r-line", "exit-3r-line", "ur5-elbow-exit", "paper-section6",
                                 "exit-2r-folded", "puma560-wrist-exit", "exit-2r-radial-jerk",
                                 "exit-2r-jerk-limited", "approach-2r-jerk-limited", "ur5-home-down",
                                 "ur5-home-tool-spin", "ur5-home-escape", "puma560-rank4-down",
                                 "panda-regular-where-the-lock-is-singular", "iiwa14-elbow-inwards"),
                     "exit-2r-line-up", ((50, 10), (100, 20), (200, 40), (400, 80), (800, 160)),
                     ("exit-2r-line-up", "exit-3r-line", "exit-elbow3-line", "ur5-elbow-exit",
                      "panda-regular-where-the-lock-is-singular"), 100,
                     speedup_count=400, engine_count=200, memory_counts=(200, 2000), online_cycles=500),
    "batch": Suite("batch", (), "exit-2r-line-up", (), (), 100, speedup_count=400, engine_count=1000,
                   memory_counts=(1000, 10000)),
    "smoke": Suite("smoke", ("exit-2r-radial", "paper-section6"), "exit-2r-line-up", ((50, 10), (100, 20)),
                   ("exit-2r-line-up", "exit-3r-line"), 4, batch_workers=(2,), engine_count=4, engine_workers=(1,),
                   memory_counts=(4,), online_cycles=100, online_compiled="vm"),
}
"""The suites by name (cases are problem names in ``problems/``)."""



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


# -- the run --------------------------------------------------------------------------------

def _warm_up(request: Request) -> None:
    """One untimed plan: imports (toppra pulls in matplotlib), casadi functions, caches."""
    from ..planning import plan

    plan(request)


def load_cases(names: Sequence[str], problems: str | os.PathLike = PROBLEMS_DIR) -> dict[str, Request]:
    """The requests of the shipped problems ``names`` (every ``*.yaml`` of ``problems`` is read).

    Raises:
        InvalidInput: the folder is missing, or a case is not there or not valid.
    """
    folder = Path(problems)
    if not folder.is_dir():
        raise InvalidInput(f"--problems: {str(folder)!r} is not a folder of problem files; run from the "
                           "repository's root, or give the folder holding the shipped problems "
                           "(--problems path/to/problems)", field="problems")
    loaded = {item.name: item for item in load_problems([str(folder)])}
    out = {}
    for name in names:
        item = loaded.get(name)
        if item is None or item.request is None:
            why = "is not there" if item is None else f"is invalid: {item.error}"
            raise InvalidInput(f"bench case {name!r} {why} (in {folder})")
        out[name] = item.request
    return out


def run_bench(suite: str = "default", repeat: int = 3, out_dir: str = "bench",
              progress: Callable[[str], None] | None = None,
              problems: str | os.PathLike = PROBLEMS_DIR) -> BenchReport:
    """Run a suite and write ``out_dir/bench.json`` and ``out_dir/bench.md``.

    Args:
        suite: a key of :data:`SUITES` (``"default"`` or ``"smoke"``).
        repeat: runs per timed measurement (≥ 1); timings are medians.
        out_dir: output folder (created).
        progress: called with one line of text per step (e.g. to print on stderr).
        problems: the folder of problem files holding the suite's cases.

    Raises:
        InvalidInput: unknown suite, ``repeat < 1``, a case not found, or ``out_dir`` not
            writable.
    """
    from ..batch.outdir import prepare_output
    from ..util.files import write_atomic

    if suite not in SUITES:
        raise InvalidInput(f"--suite: unknown suite {suite!r}; "
                           f"allowed: {', '.join(sorted(SUITES))}")
    if isinstance(repeat, bool) or not isinstance(repeat, (int, np.integer)) or repeat < 1:
        raise InvalidInput(f"--repeat must be a positive integer, got {repeat!r}")
    repeat = int(repeat)
    say = progress or (lambda msg: log.info("%s", msg))
    spec = SUITES[suite]
    cases = load_cases(dict.fromkeys([*spec.cases, spec.grid_case, *spec.dof_cases]), problems)
    out_dir = prepare_output(out_dir)
    started = time.perf_counter()
    report = BenchReport(suite, repeat, machine_info(),
                         _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    say(f"feasplan bench: suite {suite}, repeat {repeat}: warming up")
    _warm_up(cases[spec.grid_case])
    for k, name in enumerate(spec.cases, start=1):
        say(f"[{k}/{len(spec.cases)}] case {name}")
        case = run_case(name, cases[name], repeat, say)
        report.cases.append(case)
        if case["optimum"] is not None:
            report.optimum.append(case["optimum"])
    say("scaling")
    grid = cases[spec.grid_case]
    if not isinstance(grid, ExitRequest):
        raise InvalidInput(f"bench grid case {spec.grid_case!r} must be an exit")
    report.scaling["grid_case"] = spec.grid_case
    report.scaling["grid"] = grid_scaling(grid, spec.grid_sizes, repeat, say)
    report.scaling["dof"] = dof_scaling([(n, cases[n]) for n in spec.dof_cases], repeat, say)
    say("  cold start: feasplan plan of one problem")
    report.scaling["cold_start"] = cold_start(repeat)
    report.scaling["batch"] = batch_throughput(spec.batch_count, spec.batch_workers, progress=say)
    if spec.speedup_count:
        report.scaling["speedup"] = batch_throughput(spec.speedup_count, (1, 2), progress=say)
    if spec.engine_count:
        report.scaling["engines"] = engine_throughput(spec.engine_count, spec.engine_workers, progress=say)
    if spec.memory_counts:
        report.scaling["memory"] = batch_memory(spec.memory_counts, progress=say)
    if spec.online_cycles:
        from .online import online_section

        report.scaling["online"] = online_section(say, spec.online_cycles, spec.online_compiled)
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
    parser.add_argument("--problems", default=str(PROBLEMS_DIR), metavar="DIR",
                        help="folder of the problem files holding the cases (default: the "
                             "repository's problems/)")


def run_from_args(args: argparse.Namespace) -> int:
    """Run the bench from parsed arguments, print the tables; returns the exit code 0."""
    def progress(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    report = run_bench(args.suite, args.repeat, args.out, progress=progress, problems=args.problems)
    print(report.markdown, end="")
    return 0
