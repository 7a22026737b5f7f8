r"""The bench cases and how each method is run on them and measured.

A case is a shipped problem (an exit, an approach or a track), read from its problem file.
``feasplan`` plans it with :func:`feasplan.plan` (``repeat`` times, stage times as medians;
a track case is the paper's setting: Section 3 at ``t = 0``, then the control law verified
on the given ``ξ(t)``). Every baseline then runs
on the **same** task-space trajectory — ``result.trajectory`` for exits and approaches,
the formula for track cases — from the same start (``q_s`` for an exit or a track case,
``q_start`` for an approach):

- the controllers (:class:`~feasplan.control.PseudoInverse`,
  :class:`~feasplan.control.DampedLeastSquares`,
  :class:`~feasplan.bench.servo.ServoSingularityScaling`) simulated with
  :func:`feasplan.simulation.simulator.simulate` on ``ξ(t)``;
- IK at each Cartesian waypoint, then toppra (:func:`~.ik_retime.ik_then_toppra`) on the path.

Figures per method (one *row*, keys :data:`ROW_KEYS`): the verdict, max task error
``‖ξ − f(q)‖``, max error along the lost directions (``‖U0ᵀ(ξ − f(q))‖``, ``U0`` at ``q_s``:
``|u_nᵀ(ξ − f(q))|`` at rank ``n − 1``), the motion's
duration, the peak ``|q̇_i|/v_i``, when the robot gets out of the singularity (first time
``κ = σ₁/σₙ < 17``, Servo's lower threshold, and first time the tip is 1 % of the path size
away from ``f(q_s)``) or, for an approach, how far from ``q_s`` it ends, and the compute time.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..analysis.singularity import Singularity
from ..checks import LIMIT_SLACK
from ..control import Controller, DampedLeastSquares, PseudoInverse
from ..planning import PlanResult, plan
from ..planning.stages.lift import path_size
from ..planning.stages.verify import ARRIVAL_TOLERANCE
from ..planning.timeline import SingularContact
from ..request.base import Request
from ..request.defaults import DEFAULT_TOLERANCE
from ..request.tasks import ApproachRequest, TrackRequest
from ..robots.robot import Robot
from ..simulation.simulator import SimulationResult, simulate
from ..trajectory.reference import Trajectory
from .ik_retime import ik_then_toppra
from .optimum import radial_2r_optimum, velocity_limited_2r_line_optimum
from .servo import LOWER_THRESHOLD, ServoSingularityScaling

__all__ = ["ROW_KEYS", "STAGES", "FEEDBACK_GAIN", "DLS_DAMPINGS", "OPTIMA", "run_case", "escape_figures"]

FEEDBACK_GAIN = 10.0
"""Feedback gain ``k`` [1/s] of the pseudo-inverse, DLS and Servo baselines."""

DLS_DAMPINGS = (1e-3, 1e-2, 1e-1)
"""Damping factors ``λ`` of the damped-least-squares baselines."""

LEFT_FRACTION = 0.01
"""An exit has *left* once the tip is this fraction of the path size away from ``f(q_s)``."""

STAGES = ("self_motion", "path", "lift", "retime", "verify", "total")
"""feasplan's stage timings (:attr:`PlanResult.timings`)."""

OPTIMA = {"exit-2r-radial": "radial_2r", "exit-2r-line-vlimits": "velocity_2r_line",
          "exit-2r-radial-jerk": "radial_2r", "exit-2r-jerk-limited": "fine_grid_jerk"}
"""Cases with an independently known time-optimal duration, and which one."""

ROW_KEYS = ("method", "verdict", "max_task_error", "max_error_u_n", "duration",
            "peak_velocity_ratio", "t_kappa_below_lower", "t_left_1pct", "final_gap",
            "singular_end", "time_s", "details")
"""Keys of a method's row in ``bench.json``."""


@dataclass
class _Context:
    """What the baselines need from feasplan's run of a case."""

    robot: Robot
    analysis: Singularity
    trajectory: Trajectory
    q0: np.ndarray
    vmax: np.ndarray
    amax: np.ndarray
    size: float
    arrives: bool
    extra: dict = field(default_factory=dict)


def _median(values: Sequence[float]) -> float:
    vals = [v for v in values if v is not None and np.isfinite(v)]
    return float(statistics.median(vals)) if vals else float("nan")


def _t_eval(T: float, arrives: bool) -> np.ndarray:
    graded = np.geomspace(1e-6 * T, 0.05 * T, 60)
    near = T - graded if arrives else graded
    return np.unique(np.clip(np.concatenate([np.linspace(0, T, 801), near]), 0.0, T))


def _kappa(robot: Robot, q: np.ndarray) -> np.ndarray:
    out = np.empty(len(q))
    for i, qi in enumerate(q):
        s = np.linalg.svd(robot.jacobian_unchecked(qi), compute_uv=False)
        out[i] = s[0] / s[-1] if s[-1] > 0 else np.inf
    return out


def _first_time(t: np.ndarray, mask: np.ndarray) -> float | None:
    idx = np.nonzero(mask)[0]
    return float(t[idx[0]]) if idx.size else None


def escape_figures(ctx: _Context, t: np.ndarray, q: np.ndarray, x: np.ndarray) -> dict[str, object]:
    """When the motion gets out of the singularity (exit, track) or how close it ends (approach)."""
    a = ctx.analysis
    if ctx.arrives:
        gap = float(np.linalg.norm(q[-1] - a.q)) if len(q) else float("nan")
        return {"t_kappa_below_lower": None, "t_left_1pct": None, "final_gap": gap}
    kap = _kappa(ctx.robot, q)
    dist = np.linalg.norm(x - a.x, axis=1)
    return {"t_kappa_below_lower": _first_time(t, kap < LOWER_THRESHOLD),
            "t_left_1pct": _first_time(t, dist >= LEFT_FRACTION * ctx.size), "final_gap": None}


def _singular_end_text(row: dict, arrives: bool) -> str:
    if arrives:
        gap = row["final_gap"]
        return "" if gap is None or not np.isfinite(gap) else f"ends {gap:.2g} rad from q_s"
    tk, tl = row["t_kappa_below_lower"], row["t_left_1pct"]
    if tk is None and tl is None:
        return "never leaves"
    parts = [f"κ<17 at {tk:.3g} s" if tk is not None else "κ never < 17",
             f"1 % at {tl:.3g} s" if tl is not None else "never 1 % out"]
    return "; ".join(parts)


def _row(method: str, **values: object) -> dict[str, object]:
    row: dict[str, object] = {k: None for k in ROW_KEYS}
    row["method"] = method
    row["details"] = {}
    row.update(values)
    return row


def _classify(ctx: _Context, sim: SimulationResult, row: dict, halted: bool = False) -> str:
    tol = DEFAULT_TOLERANCE * max(ctx.size, 1e-12)
    if not sim.success:
        verdict = "diverges"
    elif halted:
        verdict = "halted"
    elif not ctx.arrives and row["t_left_1pct"] is None:
        verdict = "stuck"
    elif sim.max_task_error <= tol:
        if ctx.arrives and not (row["final_gap"] <= ARRIVAL_TOLERANCE):
            verdict = "tracks, misses q_s"
        else:
            verdict = "tracks"
    else:
        verdict = "deviates"
    ratio = sim.max_velocity_ratio
    if np.isfinite(ratio) and ratio > 1 + LIMIT_SLACK:
        verdict += f", |q̇| ×{ratio:.4g} over limit"
    return verdict


def _lost(analysis: Singularity) -> np.ndarray:
    """The lost task directions at ``q_s`` as columns, shape ``(m, k)`` (``u_n`` at rank ``n − 1``)."""
    return analysis.U[:, analysis.rank:]


def _simulation_row(ctx: _Context, method: str, sim: SimulationResult,
                    **extra: object) -> dict[str, object]:
    lost = _lost(ctx.analysis)
    err_n = float(np.max(np.linalg.norm((sim.xi - sim.x) @ lost, axis=1))) if sim.t.size else float("nan")
    row = _row(method, max_task_error=sim.max_task_error, max_error_u_n=err_n,
               duration=ctx.trajectory.duration,
               peak_velocity_ratio=float(np.max(sim.max_joint_speed / ctx.vmax)) if sim.t.size else None,
               time_s=sim.elapsed, **escape_figures(ctx, sim.t, sim.q, sim.x))
    row["details"] = {"simulation": {"success": sim.success, "message": sim.message,
                                     "reached_t": float(sim.t[-1]) if sim.t.size else 0.0,
                                     "final_task_error": sim.final_task_error,
                                     "min_abs_sigma_n": sim.min_abs_sigma_n}, **extra}
    return row


def _simulate(ctx: _Context, controller: Controller) -> SimulationResult:
    T = ctx.trajectory.duration
    arrival = (SingularContact(T, True),) if ctx.arrives else ()
    return simulate(ctx.robot, ctx.trajectory, controller, ctx.q0, velocity_limits=ctx.vmax,
                    q_singular=ctx.analysis.q, samples=_t_eval(T, ctx.arrives), contacts=arrival)


def _controller_rows(ctx: _Context, progress: Callable[[str], None]) -> list[dict[str, object]]:
    rows = []
    laws: list[tuple[str, Controller]] = [
        ("pseudo-inverse", PseudoInverse(ctx.robot, k=FEEDBACK_GAIN))]
    laws += [(f"DLS λ={lam:g}", DampedLeastSquares(ctx.robot, damping=lam, k=FEEDBACK_GAIN))
             for lam in DLS_DAMPINGS]
    servo = ServoSingularityScaling(ctx.robot, k=FEEDBACK_GAIN, velocity_limits=ctx.vmax)
    laws.append(("MoveIt Servo scaling", servo))
    for method, law in laws:
        progress(f"    {method}")
        sim = _simulate(ctx, law)
        extra: dict[str, object] = {"controller": law.name, "k": FEEDBACK_GAIN}
        halted = False
        if law is servo:
            twist = sim.xid + FEEDBACK_GAIN * (sim.xi - sim.x)
            scales = np.array([servo.scaling(q, w)[0] for q, w in zip(sim.q, twist)])
            zero = scales == 0.0
            halted = bool(zero.size and zero[-1] and (zero.all() or ctx.arrives))
            start = servo.scaling(sim.q[0], twist[0])[1] if sim.t.size else None
            extra.update({"thresholds": {"lower": servo.lower, "hard_stop": servo.hard_stop,
                                         "leaving_multiplier": servo.leaving_multiplier},
                          "variant": servo.variant, "status_at_start": start,
                          "halted_fraction": float(np.mean(zero)) if zero.size else float("nan"),
                          "first_halt_t": _first_time(sim.t, zero),
                          "min_scale": float(np.min(scales)) if scales.size else float("nan")})
        if isinstance(law, DampedLeastSquares):
            extra["damping"] = law.damping
        row = _simulation_row(ctx, method, sim, **extra)
        row["verdict"] = _classify(ctx, sim, row, halted)
        row["singular_end"] = _singular_end_text(row, ctx.arrives)
        if law is servo and not halted and np.isfinite(extra["min_scale"]):
            row["singular_end"] += f"; Servo scale ≥ {extra['min_scale']:.2g}"
        rows.append(row)
    return rows


def _ik_row(ctx: _Context, progress: Callable[[str], None]) -> dict[str, object]:
    progress("    IK + toppra")
    path = ctx.extra.get("task_path", ctx.trajectory.path)  # a plan with phases: its line alone
    res = ik_then_toppra(ctx.robot, path, ctx.q0, ctx.vmax, ctx.amax,
                         reverse=ctx.arrives,
                         lost=_lost(ctx.analysis))
    tol = DEFAULT_TOLERANCE * max(ctx.size, 1e-12)
    if res.status == "ik_failed":
        verdict = "IK fails"
    elif res.status == "retime_failed":
        verdict = "toppra fails"
    else:
        verdict = "ok" if res.max_deviation <= tol else "ok, off the path"
        ratio = res.ratios.get("velocity", float("nan"))
        if ratio > 1 + LIMIT_SLACK:
            verdict += f", |q̇| ×{ratio:.4g} over limit"
    q_end = res.q[-1]
    if ctx.arrives:
        esc = {"t_kappa_below_lower": None, "t_left_1pct": None,
               "final_gap": float(np.linalg.norm(q_end - ctx.analysis.q)) if res.ok else None}
    else:
        esc = {"t_kappa_below_lower": None, "t_left_1pct": None, "final_gap": None}
    row = _row("IK + toppra", verdict=verdict, max_task_error=res.max_deviation,
               max_error_u_n=res.max_deviation_u_n, duration=res.duration,
               peak_velocity_ratio=res.ratios.get("velocity"), time_s=res.elapsed.get("total"),
               **esc)
    if ctx.arrives:
        row["singular_end"] = _singular_end_text(row, True)
    else:
        n = res.ik_retries
        restarts = f"; {n} IK restart{'s' if n != 1 else ''}" if n else ""
        row["singular_end"] = (f"leaves (offline plan{restarts})" if res.ok
                               else f"no motion{restarts}")
    row["details"] = {"status": res.status, "reason": res.reason, "n_samples": res.n_samples,
                      "ik_retries": res.ik_retries, "max_joint_step": res.max_joint_step,
                      "acceleration_ratio": res.ratios.get("acceleration"), "elapsed": res.elapsed,
                      "elbow_end": q_end.tolist(),
                      "max_task_error_means": "max distance of f(q_spline(s)) from the path"}
    return row


def _feasplan(request: Request, repeat: int,
              progress: Callable[[str], None]) -> tuple[dict, _Context | None, dict, PlanResult]:
    """Plan the case ``repeat`` times; feasplan's row, the baselines' context, the case info."""
    runs = []
    for i in range(repeat):
        progress(f"    feasplan run {i + 1}/{repeat}")
        runs.append(plan(request))
    res = runs[-1]
    stage = {k: _median([r.timings.get(k, float("nan")) for r in runs]) for k in STAGES}
    goal = getattr(request, "goal", None)
    info = {"status": res.status.value, "message": res.message, "branch": res.branch,
            "goal": goal.tolist() if goal is not None else None, "stage_times_median": stage,
            "stage_times_runs": [{k: r.timings.get(k) for k in STAGES} for r in runs],
            "alternatives": list(res.alternatives)}
    if res.trajectory is None or res.verification is None:
        row = _row("feasplan", verdict=f"{res.status}: {res.message}", duration=res.duration,
                   time_s=stage["total"], singular_end="")
        row["details"] = {"message": res.message}
        return row, None, info, res
    a = res.analysis
    arrives = isinstance(request, ApproachRequest)  # at the singular configuration, at its end
    if res.path_plan is not None:
        size = path_size(res.path_plan.path, res.joint_plan.s)
    else:
        size = float(np.max(np.linalg.norm(res.verification.simulation.xi - a.x, axis=1)))
    vmax = request.limits.velocity if request.limits.velocity is not None else request.robot.limits.velocity
    extra: dict[str, object] = {"planned": not isinstance(request, TrackRequest)}
    if res.timeline is not None and len(res.timeline.pieces) > 1:
        extra["task_path"] = res.path_plan.path  # IK + toppra: the line, from q_s (no self-motion)
    ctx = _Context(a.robot, a, res.trajectory, request.start, np.asarray(vmax, float),
                   np.asarray(request.limits.acceleration, float), size, arrives, extra)
    sim = res.verification.simulation
    row = _simulation_row(ctx, "feasplan", sim, status=res.status.value, message=res.message,
                          branch=res.branch, verification=res.verification.to_dict())
    row["time_s"] = stage["total"]
    row["duration"] = res.duration
    row["verdict"] = "verified" if res.ok else f"{res.status}: {res.message}"
    ratio = row["peak_velocity_ratio"]
    if request.limits.velocity is None and ratio is not None and ratio > 1 + LIMIT_SLACK:
        row["verdict"] += f", |q̇| ×{ratio:.4g} the robot's default limit (the problem sets none)"
    row["singular_end"] = _singular_end_text(row, arrives)
    info["path_size"] = size
    if res.joint_plan is not None:
        info["joint_end"] = res.joint_plan.q[-1].tolist()
    info["limits_from"] = "problem" if request.limits.velocity is not None else "robot defaults"
    return row, ctx, info, res


FINE_GRID_NODES = 400
"""Nodes of the fine-grid jerk-limited reference (the planner uses ``JERK_NODES``)."""


def _fine_grid_jerk(request: Request, res: PlanResult) -> dict[str, float]:
    """The jerk-limited optimum on the plan's own joint path, by the transcription on
    :data:`FINE_GRID_NODES` nodes (the discretisation error far below the planner's)."""
    from ..planning.stages.lift import path_grid
    from ..planning.timing.jerk import transcribe
    from ..planning.timing.toppra import retime_toppra

    lim = request.limits
    path = res.joint_plan.path
    guess = retime_toppra(path, lim.velocity, lim.acceleration, path_grid())
    law, _ = transcribe(path, lim.velocity, lim.acceleration, lim.jerk, guess.time_law, FINE_GRID_NODES)
    return {"T": law.duration if law is not None else float("nan")}


def _optimum(name: str, request: Request, res: PlanResult, info: dict, rows: list[dict]) -> dict[str, object] | None:
    kind = OPTIMA.get(name)
    if kind is None:
        return None
    by = {r["method"]: r for r in rows}
    v, acc = request.limits.velocity, request.limits.acceleration
    jerk = request.limits.jerk
    if kind == "radial_2r":
        goal = info["goal"]
        ref = radial_2r_optimum(float(goal[0]), float(v[1]), float(acc[1]),
                                None if jerk is None else float(jerk[1]))
        how = ("closed form: q1 = −q2/2 is a straight joint line, q2 binds; "
               f"T* = D/v + v/a{'' if jerk is None else ' + a/j'}, D = {ref['q2_travel']:.6g} rad")
    elif kind == "fine_grid_jerk":
        ref = _fine_grid_jerk(request, res)
        how = f"the jerk-limited transcription on {FINE_GRID_NODES + 1} nodes (within the limits, dense check)"
    else:
        elbow = float(np.sign(info["joint_end"][1]))
        ref = velocity_limited_2r_line_optimum(info["goal"], v, elbow)
        how = (f"∫ max_i |dq_i/ds|/v_i ds on the closed-form IK (elbow {elbow:+.0f}, "
               f"s = u², quad error {ref['abserr']:.1g}); acceleration limit {acc[0]:g}")
    if jerk is not None:
        how += "; IK + toppra ignores the jerk limit"
    t_star = float(ref["T"])
    fp = by.get("feasplan", {}).get("duration")
    ik = by.get("IK + toppra", {}).get("duration")

    def ratio(value):
        return float(value) / t_star if value is not None and np.isfinite(value) else None

    return {"case": name, "reference": how, "T_optimum": t_star, "T_feasplan": fp,
            "ratio_feasplan": ratio(fp), "T_ik_toppra": ik, "ratio_ik_toppra": ratio(ik)}


def run_case(name: str, request: Request, repeat: int = 3,
             progress: Callable[[str], None] = lambda msg: None) -> dict[str, object]:
    """Run feasplan and every baseline on one case (a shipped problem); its JSON document."""
    started = time.perf_counter()
    row, ctx, info, res = _feasplan(request, repeat, progress)
    rows = [row]
    if ctx is not None:
        rows += _controller_rows(ctx, progress)
        rows.append(_ik_row(ctx, progress))
    robot = request.robot
    return {"name": name, "problem": request.to_dict(), "robot": robot.name,
            "n_joints": robot.n_joints, "task": request.task.value, "feasplan": info,
            "u_n": ctx.analysis.u_n.tolist() if ctx and ctx.analysis.rank == robot.n_joints - 1 else None,
            "lost_directions": _lost(ctx.analysis).T.tolist() if ctx else None,
            "limits": ({"velocity": ctx.vmax.tolist(), "acceleration": ctx.amax.tolist()}
                       if ctx else None),
            "trajectory_duration": ctx.trajectory.duration if ctx else None,
            "methods": rows, "optimum": _optimum(name, request, res, info, rows),
            "elapsed": time.perf_counter() - started}
