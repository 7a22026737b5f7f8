r"""The planner: exit from a singularity and approach into one, verified.

Four stages, each a function with an inspectable result (:mod:`.path`, :mod:`.lift`,
:mod:`.retime`, and the verification here):

1. **path** — ``ξ(σ)`` meeting Section 3 at the singular end ``σ = 0`` (osqp / ipopt);
2. **lift** — ``q(σ)`` on a branch, smooth in ``σ``;
3. **retime** — ``σ(t)`` under the joint limits (toppra; ruckig with jerk limits);
4. **verify** (:mod:`.verify`) — the paper's controller simulated on ``ξ(t) = ξ(σ(t))``.

An approach is planned as the exit it reverses: from ``q_s`` to ``f(q_start)``, landing at
``q_start``, then played backwards in time (MATH.md §6). When no branch is given, both
are tried and the shorter verified plan wins.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import least_squares

from .._arrays import as_vector, fmt_vec
from ..analysis import Singularity, analyze, signed_sigma_n
from ..errors import InvalidInput, NotSingular
from ..robots.robot import Robot
from ..trajectory import ReversedLaw, Trajectory
from .lift import JointPathPlan, joint_path_from_curve, lift_path, path_grid, path_size
from .path import TaskPathPlan, plan_free_approach, plan_free_exit, plan_line, plan_waypoints
from .retime import Timing, retime_jerk_limited, retime_toppra
from .verify import ARRIVAL_TOLERANCE, VERIFY_TOLERANCE, Verification, verify_trajectory

__all__ = ["PlanLimits", "Verification", "PlanResult", "plan_exit", "plan_approach", "GOAL_FAR"]

GOAL_FAR = 1e3
"""Goals farther than ``GOAL_FAR·(1 + ‖f(q_s)‖ + σ₁)`` from the singular pose are out of reach
without planning."""


@dataclass(frozen=True)
class PlanLimits:
    """Joint limits for planning: velocity required, acceleration and jerk optional.

    Attributes:
        velocity: ``(n,)`` [rad/s].
        acceleration: ``(n,)`` [rad/s²].
        jerk: ``(n,)`` [rad/s³] or ``None``.
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray | None = None

    @classmethod
    def build(cls, robot: Robot, velocity: object, acceleration: object | None = None,
              jerk: object | None = None) -> PlanLimits:
        """Checked limits; acceleration defaults to the robot's."""
        n = robot.n_joints
        if velocity is None:
            raise InvalidInput("limits.joint_velocity is required for exit and approach planning")
        v = as_vector(velocity, n, "limits.joint_velocity", positive=True)
        a = robot.limits.acceleration if acceleration is None else as_vector(
            acceleration, n, "limits.joint_acceleration", positive=True)
        j = None if jerk is None else as_vector(jerk, n, "limits.joint_jerk", positive=True)
        return cls(v, np.asarray(a, float), j)


@dataclass(frozen=True)
class PlanResult:
    """Everything about one plan.

    Attributes:
        task: ``"exit"`` or ``"approach"``.
        status: ``"ok"`` (planned and verified), ``"infeasible"`` (the request cannot be met,
            reason in the paper's terms), or ``"failed"`` (planned but not verified, or a
            stage broke down).
        message: one sentence.
        analysis: the Section 3 analysis at ``q_s``.
        branch: the branch the plan leaves (exit) or arrives (approach) on.
        path_plan, joint_plan, timing: the stage results.
        trajectory: ``ξ(t)`` (with ``σ(t)``), or ``None``.
        verification: stage 4, or ``None``.
        timings: seconds per stage (``path``, ``lift``, ``retime``, ``verify``, ``total``).
        alternatives: messages of the branches that were tried and not chosen.
    """

    task: str
    status: str
    message: str
    analysis: Singularity
    branch: int | None = None
    path_plan: TaskPathPlan | None = None
    joint_plan: JointPathPlan | None = None
    timing: Timing | None = None
    trajectory: Trajectory | None = None
    verification: Verification | None = None
    timings: dict[str, float] = field(default_factory=dict)
    alternatives: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """Planned and verified."""
        return self.status == "ok"

    @property
    def duration(self) -> float:
        """Duration of the motion [s] (``nan`` without a timing)."""
        return self.timing.duration if self.timing and self.timing.ok else float("nan")

    def joint_reference(self, n_samples: int = 201) -> dict[str, np.ndarray]:
        """The joint reference ``q(t)``, ``q̇(t)`` and task ``ξ(t)``, ``ξ̇(t)`` on a uniform grid.

        Returns arrays ``t`` (N,), ``q`` (N, n), ``qd`` (N, n), ``x`` (N, m), ``xd`` (N, m).
        """
        if self.trajectory is None or self.joint_plan is None or self.joint_plan.path is None:
            raise InvalidInput(f"no trajectory: the plan is {self.status}")
        ts = np.linspace(0.0, self.trajectory.duration, n_samples)
        law = np.array([self.trajectory.time_law.evaluate(t) for t in ts])
        q, q1, _ = self.joint_plan.path.evaluate_many(law[:, 0])
        x, xd, _ = self.trajectory.sample_many(ts)
        return {"t": ts, "q": q, "qd": q1 * law[:, 1:2], "x": x, "xd": xd}


def _singular_analysis(robot: Robot, q_singular: object) -> tuple[Robot, Singularity]:
    q = robot.configuration(q_singular, "q_singular")
    robot = robot.centred_at(q)
    s = analyze(robot, q)
    if not s.is_singular:
        raise NotSingular(f"q_singular {fmt_vec(q)} is not singular: σ_min = {s.sigma_min:.3g} > "
                          f"tolerance {s.tolerance:.3g}")
    return robot, s


def _inverse_kinematics(robot: Robot, s: Singularity, x_goal: np.ndarray, branch: int) -> np.ndarray | None:
    """An IK solution for ``x_goal`` on the side of ``branch`` (the sign of ``σ_n``), nearest
    to ``q_s``; ``None`` if there is none from the seeds tried."""
    best = None
    want = s.branch_side(branch)
    sign_ref = s.sign_reference
    rng = np.random.default_rng(0)
    seeds = [s.q + branch * step * s.v_n for step in (0.1, 0.3, 0.8, 1.5)]
    seeds += [s.q + branch * 0.5 * s.v_n + rng.normal(scale=0.5, size=s.n) for _ in range(4)]
    for seed in seeds:
        sol = least_squares(lambda q: robot.fk(q) - x_goal, seed, jac=robot.jacobian, xtol=1e-14,
                            ftol=1e-14, gtol=1e-14, max_nfev=200)
        if np.linalg.norm(sol.fun) >= 1e-9 * max(1.0, np.linalg.norm(x_goal)):
            continue
        cand = sol.x
        if want and np.sign(signed_sigma_n(robot.jacobian(cand), sign_ref)) != want:
            continue  # the other branch: reaching it means crossing the singularity again
        if best is None or np.linalg.norm(cand - s.q) < np.linalg.norm(best - s.q):
            best = cand
    return best


def _plan_branch(robot: Robot, s: Singularity, task: str, kind: str, target: np.ndarray,
                 waypoints: np.ndarray | None, q_start: np.ndarray | None, branch: int,
                 limits: PlanLimits, shared_path: TaskPathPlan | None) -> PlanResult:
    """Stages 1–3 on one branch; status ``planned`` (not yet verified) or a failure."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    grid = path_grid()
    # -- stage 1: the task path
    if shared_path is not None:
        pplan = shared_path
    elif kind == "line":
        pplan = plan_line(s, target)
    elif kind == "waypoints":
        pplan = plan_waypoints(s, waypoints, target)
    elif task == "exit":
        q_goal = _inverse_kinematics(robot, s, target, branch)
        if q_goal is None:
            return PlanResult(task, "infeasible", f"the goal {fmt_vec(target)} is out of reach on "
                              f"branch {branch:+d} (no inverse-kinematics solution on that side of "
                              "the singularity)", s, branch)
        pplan = plan_free_exit(robot, s, target, branch, limits.velocity, q_goal)
    else:
        pplan = plan_free_approach(robot, s, q_start, branch, limits.velocity)
    timings["path"] = time.perf_counter() - t0 if shared_path is None else 0.0
    if not pplan.ok:
        return PlanResult(task, "infeasible", pplan.reason, s, branch, pplan, timings=timings)
    # -- stage 2: the joint path
    t1 = time.perf_counter()
    if pplan.joint_path is not None:
        jplan = joint_path_from_curve(robot, pplan.path, pplan.joint_path, branch, grid, s.sign_reference,
                                      s.branch_side(branch))
    else:
        jplan = lift_path(robot, pplan.path, s.q, branch, grid, s.sign_reference, s.branch_side(branch))
    timings["lift"] = time.perf_counter() - t1
    if not jplan.ok:
        return PlanResult(task, jplan.status, f"branch {branch:+d}: {jplan.reason}", s, branch, pplan,
                          jplan, timings=timings)
    if task == "approach":
        end = jplan.q[-1]
        gap = float(np.linalg.norm(end - q_start))
        if gap > ARRIVAL_TOLERANCE:
            return PlanResult(task, "infeasible", f"branch {branch:+d}: the {kind} path from q_start "
                              f"does not arrive on this branch (its lift ends at {fmt_vec(end)}, "
                              f"{gap:.3g} from q_start)", s, branch, pplan, jplan, timings=timings)
    # -- stage 3: the time law
    t2 = time.perf_counter()
    if limits.jerk is not None:
        timing = retime_jerk_limited(jplan.path, limits.velocity, limits.acceleration, limits.jerk)
    else:
        timing = retime_toppra(jplan.path, limits.velocity, limits.acceleration, grid)
    timings["retime"] = time.perf_counter() - t2
    if not timing.ok:
        return PlanResult(task, "failed", timing.reason, s, branch, pplan, jplan, timing, timings=timings)
    law = timing.time_law if task == "exit" else ReversedLaw(timing.time_law)
    traj = Trajectory(pplan.path, law)
    return PlanResult(task, "planned", f"{task} along a {kind} path on branch {branch:+d}: "
                      f"{timing.duration:.4g} s", s, branch, pplan, jplan, timing, traj, None, timings)


def _verify_plan(robot: Robot, plan: PlanResult, q_start: np.ndarray | None, limits: PlanLimits,
                 controller: str, gains, initial_error, tolerance: float) -> PlanResult:
    """Stage 4 on a planned (not yet verified) result."""
    s, task = plan.analysis, plan.task
    t3 = time.perf_counter()
    grid = plan.joint_plan.s
    size = path_size(plan.path_plan.path, grid)
    q0 = s.q if task == "exit" else q_start
    ver = verify_trajectory(robot, s, plan.trajectory, q0, limits.velocity, plan.branch, task,
                            controller, gains, initial_error, tolerance, size, plan.joint_plan.path)
    timings = dict(plan.timings)
    timings["verify"] = timings.get("verify", 0.0) + time.perf_counter() - t3
    status = "ok" if ver.passed else "failed"
    msg = f"{plan.message}, verified" if ver.passed else f"branch {plan.branch:+d}: {ver.message}"
    return replace(plan, status=status, message=msg, verification=ver, timings=timings)


def _choose(results: list[PlanResult], started: float, verify) -> PlanResult:
    """Verify the planned branches, shortest first, until one passes; keep the best."""
    planned = sorted((r for r in results if r.status == "planned"), key=lambda r: r.duration)
    results = [r for r in results if r.status != "planned"]
    for plan in planned:
        checked = verify(plan)
        results.append(checked)
        if checked.ok:
            results.extend(planned[planned.index(plan) + 1:])
            break
    ok = [r for r in results if r.ok]
    pool = ok or [r for r in results if r.status == "failed"] or results
    best = min(pool, key=lambda r: (r.duration if np.isfinite(r.duration) else np.inf))
    others = tuple(f"branch {r.branch:+d}: {'planned, longer (not verified)' if r.status == 'planned' else r.status}: "
                   f"{r.message}" for r in results if r is not best)
    if len(results) > 1 and not ok and all(r.status == "infeasible" for r in results):
        reasons = {r.message.split(": ", 1)[-1] for r in results}
        if len(reasons) == 1:
            others = ()
    total = time.perf_counter() - started
    timings = dict(best.timings)
    for r in results:
        if r is not best:
            for k, v in r.timings.items():
                timings[k] = timings.get(k, 0.0) + v
    timings["total"] = total
    return PlanResult(best.task, best.status, best.message, best.analysis, best.branch, best.path_plan,
                      best.joint_plan, best.timing, best.trajectory, best.verification, timings, others)


def _branches(branch: int | None) -> list[int]:
    if branch is None:
        return [1, -1]
    if branch not in (1, -1):
        raise InvalidInput(f"branch must be +1, -1 or None, got {branch!r}")
    return [int(branch)]


def _path_kind(path: object, m: int) -> tuple[str, np.ndarray | None]:
    if isinstance(path, str):
        if path not in ("line", "free"):
            raise InvalidInput(f"path must be 'line', 'free' or {{'waypoints': [...]}}, got {path!r}")
        return path, None
    if isinstance(path, Mapping) and set(path) == {"waypoints"}:
        wp = np.asarray(path["waypoints"], dtype=float)
        if wp.ndim != 2 or wp.shape[1] != m or wp.shape[0] < 1 or not np.all(np.isfinite(wp)):
            raise InvalidInput(f"path.waypoints must be a non-empty list of points with {m} finite "
                               f"coordinates, got shape {wp.shape}")
        return "waypoints", wp
    raise InvalidInput(f"path must be 'line', 'free' or {{'waypoints': [...]}}, got {path!r}")


def _plan(task: str, robot: Robot, q_singular: object, target_kw: dict, path: object,
          limits: PlanLimits | None, velocity, acceleration, jerk, branch, controller, gains,
          initial_error, tolerance) -> PlanResult:
    started = time.perf_counter()
    robot, s = _singular_analysis(robot, q_singular)
    if limits is None:
        limits = PlanLimits.build(robot, velocity, acceleration, jerk)
    kind, waypoints = _path_kind(path, robot.n_task)
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidInput(f"verify.tolerance must be a positive number, got {tolerance}")
    if s.case == "rank_deficient_by_more_than_one":
        return PlanResult(task, "infeasible", f"rank {s.rank} < n − 1: several degenerate directions, "
                          "outside Propositions 3.1/3.2", s, timings={"total": time.perf_counter() - started})
    q_start = None
    if task == "exit":
        target = as_vector(target_kw["goal"], robot.n_task, "goal")
        with np.errstate(over="ignore"):
            reach = float(np.linalg.norm(target - s.x))
        if reach > GOAL_FAR * (1.0 + float(np.linalg.norm(s.x)) + s.singular_values[0]):
            return PlanResult(task, "infeasible", f"the goal {fmt_vec(target)} is out of reach (it is "
                              f"{reach:.3g} from the singular pose)", s,
                              timings={"total": time.perf_counter() - started})
    else:
        q_start = robot.configuration(target_kw["q_start"], "q_start")
        if analyze(robot, q_start).is_singular:
            raise InvalidInput(f"q_start {fmt_vec(q_start)} is itself singular; an approach starts "
                               "from a regular configuration")
        target = robot.fk(q_start)
        if waypoints is not None:
            waypoints = waypoints[::-1]  # planned from the singular end
    shared = None
    if kind in ("line", "waypoints"):
        shared = plan_line(s, target) if kind == "line" else plan_waypoints(s, waypoints, target)
        if not shared.ok:
            return PlanResult(task, "infeasible", shared.reason, s, None, shared,
                              timings={"path": shared.solve_time, "total": time.perf_counter() - started})
    results = [_plan_branch(robot, s, task, kind, target, waypoints, q_start, b, limits, shared)
               for b in _branches(branch)]
    if shared is not None:
        results[0].timings["path"] = shared.solve_time
    return _choose(results, started, lambda plan: _verify_plan(
        robot, plan, q_start, limits, controller, gains, initial_error, tolerance))


def plan_exit(robot: Robot, q_singular: object, goal: object, *, path: object = "line",
              velocity: object = None, acceleration: object = None, jerk: object = None,
              limits: PlanLimits | None = None, branch: int | None = None,
              controller: str = "open_loop", gains: Mapping[str, object] | None = None,
              initial_error: object | None = None, tolerance: float = VERIFY_TOLERANCE) -> PlanResult:
    """Plan, retime and verify an exit from the singular configuration ``q_singular``.

    Args:
        robot: the robot (6-DOF charts are centred at ``q_singular``).
        q_singular: the singular configuration, shape ``(n,)``, or its name.
        goal: task-space goal ``x_g``, shape ``(m,)``.
        path: ``"line"``, ``"free"`` or ``{"waypoints": [[...], ...]}``.
        velocity: joint speed limits, shape ``(n,)`` [rad/s] (required unless ``limits``).
        acceleration: joint acceleration limits [rad/s²] (default: the robot's).
        jerk: joint jerk limits [rad/s³] (optional; selects the ruckig timing).
        limits: a :class:`PlanLimits` instead of the three above.
        branch: ``+1``/``−1`` (the root of eq. 7) or ``None`` for the shorter.
        controller: ``"open_loop"`` or ``"closed_loop"`` for the verification.
        gains: closed-loop gains ``{"k": …, "c": …, "T": …}``.
        initial_error: joint offset added to the start in the verification.
        tolerance: task-error tolerance relative to the path size.

    Returns:
        A :class:`PlanResult` (``status`` ``ok`` / ``infeasible`` / ``failed``).

    Raises:
        NotSingular: ``q_singular`` is regular.
        InvalidInput: bad shapes or values.
    """
    return _plan("exit", robot, q_singular, {"goal": goal}, path, limits, velocity, acceleration, jerk,
                 branch, controller, gains, initial_error, tolerance)


def plan_approach(robot: Robot, q_singular: object, q_start: object, *, path: object = "line",
                  velocity: object = None, acceleration: object = None, jerk: object = None,
                  limits: PlanLimits | None = None, branch: int | None = None,
                  controller: str = "open_loop", gains: Mapping[str, object] | None = None,
                  initial_error: object | None = None,
                  tolerance: float = VERIFY_TOLERANCE) -> PlanResult:
    """Plan, retime and verify an approach from regular ``q_start`` into ``q_singular``.

    Same arguments as :func:`plan_exit`, with ``q_start`` (shape ``(n,)`` or a name) instead
    of the goal; the motion ends at rest exactly at ``q_singular``.
    """
    return _plan("approach", robot, q_singular, {"q_start": q_start}, path, limits, velocity,
                 acceleration, jerk, branch, controller, gains, initial_error, tolerance)
