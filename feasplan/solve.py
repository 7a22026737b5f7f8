"""Solve one :class:`~feasplan.problem.Problem`: the bridge from a problem file to the planner.

- ``exit`` / ``approach`` → :func:`feasplan.planning.plan_exit` / ``plan_approach``;
- ``track`` (the paper's setting) → check the prescribed trajectory at ``t = 0`` against
  Section 3 (:meth:`Singularity.check`), then simulate the chosen controller from
  ``q_singular`` (+ ``initial_error``) and measure it.

The result is an :class:`Outcome`: the status, the message, the figures, and the time
series for plots — everything a report needs, JSON-ready through :func:`outcome_to_dict`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .analysis import analyze
from .control import ClosedLoop, OpenLoop
from .errors import FeasplanError, InvalidInput
from .planning import plan_approach, plan_exit
from .planning.planner import PlanResult
from .planning.retime import LIMIT_SLACK
from .planning.verify import CONTINUITY_RTOL, Verification
from .problem import Problem
from .simulate import SimulationResult, simulate

__all__ = ["Outcome", "solve_problem", "invalid_outcome", "STATUSES"]

STATUSES = ("ok", "infeasible", "invalid", "failed")
"""Outcome statuses: planned and verified / cannot be done (reason in the paper's terms) /
bad input / planned but not verified, or a stage broke down."""


@dataclass
class Outcome:
    """What a batch reports for one problem.

    Attributes:
        name, source, task: the problem's.
        status: one of :data:`STATUSES`.
        message: one sentence.
        expect: the outcome the problem is meant to show.
        analysis: ``feasplan analyze --json`` keys for ``q_singular`` (``None`` if invalid).
        duration: of the motion [s] (``nan`` if none).
        branch: the branch taken, if any.
        trajectory: ``t``, ``q``, ``qd``, ``x``, ``xd`` arrays, or ``None``.
        verification: the verification figures, or ``None``.
        timing: seconds per stage.
        simulation: the verifying simulation (for plots; not serialised).
        problem: the problem as a JSON-ready mapping.
        limits_velocity: joint speed limits for plots, shape ``(n,)`` or ``None``.
        traceback: for an internal error, the Python traceback (for a bug report).
    """

    name: str
    source: str
    task: str | None
    status: str
    message: str
    expect: str = "ok"
    analysis: dict | None = None
    duration: float = float("nan")
    branch: int | None = None
    trajectory: dict | None = None
    verification: dict | None = None
    timing: dict = field(default_factory=dict)
    simulation: SimulationResult | None = None
    problem: dict | None = None
    limits_velocity: np.ndarray | None = None
    traceback: str | None = None

    @property
    def as_expected(self) -> bool:
        """The status is the one the problem is meant to show."""
        return self.status == self.expect


def invalid_outcome(name: str, source: str, error: str) -> Outcome:
    """The outcome of a problem that failed validation."""
    return Outcome(name, source, None, "invalid", error)


def _plan_outcome(problem: Problem, res: PlanResult, started: float) -> Outcome:
    out = Outcome(problem.name, problem.source, problem.task, res.status, res.message,
                  problem.expect, res.analysis.to_dict(), res.duration, res.branch,
                  problem=problem.to_dict(), limits_velocity=problem.limits.velocity)
    if res.alternatives:
        out.message += " [other branch: " + "; ".join(res.alternatives) + "]"
    if res.trajectory is not None and res.joint_plan is not None and res.joint_plan.path is not None:
        out.trajectory = res.joint_reference()
    if res.verification is not None:
        out.verification = res.verification.to_dict()
        out.simulation = res.verification.simulation
    out.timing = {k: float(v) for k, v in res.timings.items()}
    out.timing["total"] = time.perf_counter() - started
    return out


def _track(problem: Problem, started: float) -> Outcome:
    robot, q0, traj = problem.robot, problem.q_singular, problem.trajectory
    s = analyze(robot, q0)
    out = Outcome(problem.name, problem.source, "track", "failed", "", problem.expect,
                  s.to_dict(), float(traj.duration), problem=problem.to_dict(),
                  limits_velocity=problem.limits.velocity)
    ref = traj.sample(0.0)
    verdict = s.check(ref.xd, ref.xdd)
    out.timing["check"] = time.perf_counter() - started
    if not verdict.feasible:
        out.status, out.message = "infeasible", f"the trajectory fails Section 3 at t = 0: {verdict.reason}"
        out.timing["total"] = time.perf_counter() - started
        return out
    v = problem.verify
    branches = [problem.branch] if problem.branch is not None else [1, -1]
    if len(verdict.roots) == 1 or not s.is_singular:
        branches = branches[:1]
    t1 = time.perf_counter()
    sims = []
    for b in branches:
        if v.controller == "closed_loop":
            ctrl = ClosedLoop(robot, q0, k=v.k, c=v.c, T=v.T, branch=b)
        else:
            ctrl = OpenLoop(robot, b)
        sims.append((b, simulate(robot, traj, ctrl, q0, initial_error=v.initial_error, n_samples=801,
                                 velocity_limits=problem.limits.velocity, q_singular=q0)))
    out.timing["simulate"] = time.perf_counter() - t1
    # the branch with the lower peak joint speed among the successful ones
    b, sim = min(sims, key=lambda bs: (not bs[1].success, float(np.max(bs[1].max_joint_speed))))
    out.branch, out.simulation = b, sim
    xi = sim.xi
    size = float(np.max(np.linalg.norm(xi - xi[0], axis=1)))
    tol = v.tolerance * max(size, 1e-12)
    checks: dict[str, tuple[bool, float, float]] = {"integration": (sim.success, float(sim.success), 1.0)}
    if v.initial_error is None:
        checks["task_error"] = (sim.max_task_error <= tol, sim.max_task_error, tol)
    else:
        checks["final_task_error"] = (sim.final_task_error <= tol, sim.final_task_error, tol)
    if problem.limits.velocity is not None:
        r = sim.max_velocity_ratio
        checks["joint_velocity"] = (r <= 1 + LIMIT_SLACK, r, 1 + LIMIT_SLACK)
    scale = float(np.max(problem.limits.velocity)) if problem.limits.velocity is not None else \
        float(np.max(sim.max_joint_speed))
    jump_allowed = CONTINUITY_RTOL * max(scale, 1e-12)
    checks["continuity"] = (sim.velocity_jump_at_start <= jump_allowed, sim.velocity_jump_at_start,
                            jump_allowed)
    ver = Verification.from_checks(checks, sim)
    out.verification = ver.to_dict()
    out.trajectory = {"t": sim.t, "q": sim.q, "qd": sim.qd, "x": xi, "xd": sim.xid}
    k = ver.failed_check
    if k is None:
        out.status = "ok"
        out.message = (f"track with {sim.controller} on branch {b:+d}: max task error "
                       f"{sim.max_task_error:.3g}, final {sim.final_task_error:.3g}; {verdict.reason}")
    else:
        _, val, allowed = checks[k]
        hint = (" (the open loop keeps an initial error; closed_loop removes it)"
                if k == "final_task_error" and v.controller == "open_loop" else "")
        t_stop = float(sim.t[-1]) if sim.t.size else 0.0
        stop = (f"the simulation stopped at t = {t_stop:.4g} s of {traj.duration:.4g} s "
                f"(|σ_n| = {abs(sim.sigma_n[-1]) if sim.sigma_n.size else float('nan'):.3g}): the "
                f"trajectory runs into a singularity or out of the workspace ({sim.message})")
        out.message = (stop if k == "integration" else
                       f"{k.replace('_', ' ')} {val:.6g} exceeds {allowed:.6g}{hint}")
    out.timing["total"] = time.perf_counter() - started
    return out


def solve_problem(problem: Problem) -> Outcome:
    """Plan (or track) and verify one problem; never raises for a planning outcome."""
    started = time.perf_counter()
    try:
        if problem.task == "track":
            return _track(problem, started)
        v = problem.verify
        common = dict(path={"waypoints": problem.waypoints} if problem.path_kind == "waypoints"
                      else problem.path_kind,
                      velocity=problem.limits.velocity, acceleration=problem.limits.acceleration,
                      jerk=problem.limits.jerk, branch=problem.branch, controller=v.controller,
                      gains={"k": v.k, "c": v.c, "T": v.T}, initial_error=v.initial_error,
                      tolerance=v.tolerance)
        if problem.task == "exit":
            res = plan_exit(problem.robot, problem.q_singular, problem.goal, **common)
        else:
            res = plan_approach(problem.robot, problem.q_singular, problem.q_start, **common)
        return _plan_outcome(problem, res, started)
    except FeasplanError as err:  # bad input is "invalid"; anything else a stage failure
        status = "invalid" if isinstance(err, InvalidInput) else "failed"
        return Outcome(problem.name, problem.source, problem.task, status, str(err).splitlines()[0],
                       problem.expect, problem=problem.to_dict(),
                       timing={"total": time.perf_counter() - started})
