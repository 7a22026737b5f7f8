r"""How feasplan's planning time scales: grid size, degrees of freedom, batch throughput.

- :func:`grid_scaling`: stages 1–3 timed directly (``plan_line`` + ``lift_path`` +
  ``retime_toppra``) on a shipped 2R line exit, on grids ``path_grid(n_uniform, n_graded)``
  of growing size, with the resulting duration (it converges as the grid refines).
- :func:`dof_scaling`: the whole :func:`feasplan.plan` (both branches tried, verification
  included) on shipped line exits of robots with 2, 3 and 6 joints.
- :func:`batch_throughput`: ``feasplan plan DIR`` in a fresh process over generated
  planar-2R problems — line exits from full extension to random reachable goals on the
  feasible side, and line approaches into it from random bent-elbow configurations
  (fixed seed) — written as one YAML file per problem, with 1 and 2 worker processes and
  the default. Problems per second include the interpreter's and the workers' start-up
  (what a user waits for).
- :func:`cold_start`: ``feasplan plan FILE`` of one problem in a fresh process.
"""

from __future__ import annotations

import csv
import inspect
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence

import numpy as np
import yaml

from ..planning import plan
from ..planning.stages.lift import lift_path, path_grid
from ..planning.stages.path import plan_line
from ..planning.timing.toppra import retime_toppra
from ..request.base import Request
from ..request.tasks import ExitRequest

__all__ = ["grid_scaling", "dof_scaling", "batch_problems", "batch_throughput", "cold_start", "write_batch_problems"]

def _median(values: Sequence[float]) -> float:
    return float(statistics.median(values))


def _default_grid() -> tuple[int, int]:
    """``(n_uniform, n_graded)`` the planner uses (the defaults of ``path_grid``)."""
    params = inspect.signature(path_grid).parameters
    return int(params["n_uniform"].default), int(params["n_graded"].default)


def grid_scaling(request: ExitRequest, sizes: Sequence[tuple[int, int]], repeat: int = 3,
                 progress: Callable[[str], None] = lambda msg: None) -> list[dict[str, object]]:
    """Stages 1–3 of a line exit on its branch (``request.branch``, default +1) on each grid.

    The planner's own grid (the defaults of ``path_grid``) is always added to ``sizes``.
    """
    s, limits = request.analysis, request.limits
    branch = request.branch or 1
    default = _default_grid()
    sizes = sorted(set(map(tuple, sizes)) | {default}, key=lambda g: path_grid(*g).size)
    rows = []
    for n_uniform, n_graded in sizes:
        progress(f"  grid {n_uniform}+{n_graded}")
        grid = path_grid(n_uniform, n_graded)
        times: dict[str, list[float]] = {"path": [], "lift": [], "retime": [], "total": []}
        duration, status = float("nan"), "ok"
        for _ in range(repeat):
            t0 = time.perf_counter()
            pplan = plan_line(s, request.goal)
            t1 = time.perf_counter()
            jplan = lift_path(request.robot, pplan.path, s.q, branch, grid, s.sign_reference)
            t2 = time.perf_counter()
            timing = retime_toppra(jplan.path, limits.velocity, limits.acceleration, grid) if jplan.ok else None
            t3 = time.perf_counter()
            for key, val in (("path", t1 - t0), ("lift", t2 - t1), ("retime", t3 - t2),
                             ("total", t3 - t0)):
                times[key].append(val)
            if timing is None or not timing.ok:
                status = jplan.message if timing is None else timing.message
            else:
                duration = timing.duration
        rows.append({"n_uniform": n_uniform, "n_graded": n_graded, "grid_points": int(grid.size),
                     "planner_default": (n_uniform, n_graded) == default,
                     "status": status, "duration": duration,
                     **{f"{k}_s": _median(vals) for k, vals in times.items()}})
    return rows


def dof_scaling(requests: Sequence[tuple[str, Request]], repeat: int = 3,
                progress: Callable[[str], None] = lambda msg: None) -> list[dict[str, object]]:
    """:func:`feasplan.plan` on each ``(name, request)`` with both branches tried."""
    rows = []
    for name, given in requests:
        progress(f"  dof: {name}")
        request = given.replace(branch=None)
        runs = [plan(request) for _ in range(repeat)]
        res = runs[-1]
        robot = request.robot
        stage = {f"{k}_s": _median([r.timings.get(k, float("nan")) for r in runs])
                 for k in ("path", "lift", "retime", "verify", "total")}
        rows.append({"problem": name, "robot": robot.name, "n_joints": robot.n_joints,
                     "q_singular": request.q_singular.tolist(), "goal": request.goal.tolist(),
                     "status": res.status.value, "duration": res.duration,
                     "grid_points": (int(res.joint_plan.s.size) if res.joint_plan is not None else None),
                     **stage})
    return rows


def batch_problems(count: int, seed: int = 0) -> list[dict[str, object]]:
    """``count`` planar-2R problems (mappings in the YAML schema): ~80 % exits, ~20 % approaches."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        v = float(rng.uniform(1.5, 3.0))
        limits = {"joint_velocity": [v, v], "joint_acceleration": [10 * v, 10 * v]}
        if rng.random() < 0.8:
            theta = rng.uniform(-1.2, 1.2)  # angle from the feasible side −e1 [rad]
            d = rng.uniform(0.2, min(1.4, 3.5 * np.cos(theta)))
            goal = [round(float(2.0 - d * np.cos(theta)), 6), round(float(d * np.sin(theta)), 6)]
            out.append({"name": f"exit-{i:03d}", "robot": "planar2r", "task": "exit",
                        "q_singular": [0.0, 0.0], "goal": goal, "path": "line", "limits": limits})
        else:
            q2 = float(rng.uniform(0.6, 2.0)) * float(rng.choice([-1.0, 1.0]))
            q1 = float(rng.uniform(-0.5, 0.5))
            out.append({"name": f"approach-{i:03d}", "robot": "planar2r", "task": "approach",
                        "q_singular": [0.0, 0.0], "q_start": [round(q1, 6), round(q2, 6)],
                        "path": "line", "limits": limits})
    return out


def write_batch_problems(problems: list[dict[str, object]], folder: str) -> str:
    """``folder/problems/<name>.yaml``, one problem each; the folder of them."""
    src = os.path.join(folder, "problems")
    os.makedirs(src, exist_ok=True)
    for p in problems:
        with open(os.path.join(src, f"{p['name']}.yaml"), "w", encoding="utf-8") as fh:
            yaml.safe_dump(p, fh, sort_keys=False)
    return src


def _timed_command(args: Sequence[str]) -> float:
    """Wall time [s] of ``python -m feasplan ARGS`` in a fresh process (start-up included)."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "feasplan", *args], check=False, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _statuses(out: str) -> dict[str, int]:
    """Problems by status, read back from ``out/summary.csv``."""
    counts: dict[str, int] = {}
    path = os.path.join(out, "summary.csv")
    if not os.path.exists(path):
        return counts
    with open(path, encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            counts[row["status"]] = counts.get(row["status"], 0) + 1
    return counts


def batch_throughput(count: int, workers: Sequence[int | None] = (1, 2, None), seed: int = 0,
                     progress: Callable[[str], None] = lambda msg: None, repeat: int = 1) -> dict[str, object]:
    """Time ``feasplan plan DIR`` in a fresh process on :func:`batch_problems` (one YAML file
    each) per worker count (``None``: the default); wall time from the command's start to
    its exit, the median of ``repeat`` runs; statuses read back from ``summary.csv``."""
    problems = batch_problems(count, seed)
    folder = tempfile.mkdtemp(prefix="feasplan-bench-")
    try:
        src = write_batch_problems(problems, folder)
        rows = []
        for w in workers:
            label = "default" if w is None else str(w)
            progress(f"  batch: {count} problems, workers {label}")
            out = os.path.join(folder, f"out-{label}")
            args = ["plan", src, "--out", out, "--quiet"] + ([] if w is None else ["--workers", str(w)])
            wall = statistics.median(_timed_command(args) for _ in range(repeat))
            counts = _statuses(out)
            done = sum(counts.values())
            rows.append({"workers": label, "problems": done, "wall_s": wall,
                         "problems_per_s": done / wall if wall > 0 else float("nan"), "statuses": counts})
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    kinds = {"exit": sum(p["task"] == "exit" for p in problems),
             "approach": sum(p["task"] == "approach" for p in problems)}
    return {"count": count, "seed": seed, "kinds": kinds, "runs": rows}


def cold_start(repeat: int = 3, seed: int = 0) -> dict[str, object]:
    """``feasplan plan FILE`` of one problem (the first of :func:`batch_problems`, a 2R line
    exit) in a fresh process: the median wall time [s] of ``repeat`` runs, interpreter
    start-up and imports included."""
    folder = tempfile.mkdtemp(prefix="feasplan-bench-")
    try:
        problem = batch_problems(1, seed)[0]
        path = os.path.join(folder, "one.yaml")
        with open(path, "w", encoding="utf-8") as fh:
            yaml.safe_dump(problem, fh, sort_keys=False)
        out = os.path.join(folder, "out")
        times = [_timed_command(["plan", path, "--out", out, "--quiet"]) for _ in range(repeat)]
        statuses = _statuses(out)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return {"problem": problem["name"], "wall_s": statistics.median(times), "min_s": min(times),
            "max_s": max(times), "runs": repeat, "statuses": statuses}
