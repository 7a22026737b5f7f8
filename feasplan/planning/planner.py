r"""The planner: one entry point, :func:`plan`, for every request.

An **exit** or an **approach** runs four stages, each a function with an inspectable
result (docs/method.md §8):

1. **path** (:mod:`.path`) — ``ξ(σ)`` meeting Section 3 at the singular end ``σ = 0``;
2. **lift** (:mod:`.lift`) — ``q(σ)`` on a branch, smooth in ``σ``;
3. **retime** (:mod:`.retime`) — ``σ(t)`` under the joint limits (toppra; ruckig with jerk);
4. **verify** (:mod:`.verify`) — the request's control law simulated on ``ξ(σ(t))``.

An approach is planned as the exit it reverses: from ``q_s`` towards ``f(q_start)``,
landing at ``q_start``, then played backwards in time (docs/method.md §6). When no branch
is given both are planned; they are verified shortest first and the first that passes
wins.

A **track** enters at stage 4: its trajectory is given. It is first checked against
Section 3 at ``t = 0`` (:meth:`~feasplan.analysis.Singularity.check`), then verified like a
plan, on each feasible branch; the verified branch with the lowest peak joint speed wins.

:func:`plan_exit`, :func:`plan_approach` and :func:`plan_track` build the request from
plain arguments and plan it.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .._arrays import fmt_vec
from ..analysis import Singularity, signed_sigma_n
from ..request import (
    DEFAULT_TOLERANCE,
    TRAJECTORY_CHECK_SAMPLES,
    ApproachRequest,
    ExitRequest,
    Gains,
    PathKind,
    Request,
    TrackRequest,
    VerifySettings,
    limits_from,
)
from ..robots.robot import Robot
from ..status import Status
from ..trajectory import ReversedLaw, Trajectory
from .lift import JointPathPlan, joint_path_from_curve, lift_path, path_grid, path_size
from .path import TaskPathPlan, plan_free_approach, plan_free_exit, plan_line, plan_waypoints
from .result import PlanResult
from .retime import Timing, retime_jerk_limited, retime_toppra
from .verify import ARRIVAL_TOLERANCE, Verification, verify

__all__ = ["plan", "plan_exit", "plan_approach", "plan_track", "GOAL_FAR"]

GOAL_FAR = 1e3
"""Goals farther than ``GOAL_FAR·(1 + ‖f(q_s)‖ + σ₁)`` from the singular pose are out of reach
without planning."""


def plan(request: Request) -> PlanResult:
    """Plan and verify ``request``.

    Args:
        request: a :class:`~feasplan.request.TrackRequest`,
            :class:`~feasplan.request.ExitRequest` or :class:`~feasplan.request.ApproachRequest`
            (validated when it was built).

    Returns:
        A :class:`~feasplan.planning.result.PlanResult` with status ``ok`` (planned and
        verified), ``infeasible`` (the reason in the paper's terms) or ``failed``; never an
        exception for an expected outcome.
    """
    started = time.perf_counter()
    if isinstance(request, TrackRequest):
        return _plan_track(request, started)
    if isinstance(request, (ExitRequest, ApproachRequest)):
        return _plan_motion(request, started)
    raise TypeError(f"plan() needs a TrackRequest, ExitRequest or ApproachRequest, got {type(request).__name__}")


# -- tracks ------------------------------------------------------------------------------

def _plan_track(request: TrackRequest, started: float) -> PlanResult:
    s, traj = request.analysis, request.trajectory
    ref = traj.sample(0.0)
    verdict = s.check(ref.xd, ref.xdd)
    timings = {"check": time.perf_counter() - started}
    if not verdict.feasible:
        timings["total"] = time.perf_counter() - started
        return PlanResult(request, Status.INFEASIBLE, f"the trajectory fails Section 3 at t = 0: "
                          f"{verdict.reason}", trajectory=traj, timings=timings)
    branches = [request.branch] if request.branch is not None else [1, -1]
    if len(verdict.roots) == 1:  # eq. 7 is linear (a = 0): one branch
        branches = branches[:1]
    x = traj.sample_many(np.linspace(0.0, traj.duration, TRAJECTORY_CHECK_SAMPLES))[0]
    size = float(np.max(np.linalg.norm(x - x[0], axis=1)))
    t1 = time.perf_counter()
    tried = [(b, verify(request, traj, b, path_size=size)) for b in branches]
    timings["verify"] = time.perf_counter() - t1
    b, ver = min(tried, key=lambda bv: (not bv[1].passed, float(np.max(bv[1].simulation.max_joint_speed))))
    sim = ver.simulation
    others = tuple(f"branch {ob:+d}: {'ok' if ov.passed else 'failed'}: {ov.message}"
                   for ob, ov in tried if ob != b)
    timings["total"] = time.perf_counter() - started
    if ver.passed:
        return PlanResult(request, Status.OK, f"track with {sim.controller} on branch {b:+d}: max task "
                          f"error {sim.max_task_error:.3g}, final {sim.final_task_error:.3g}; "
                          f"{verdict.reason}", b, trajectory=traj, verification=ver, timings=timings,
                          alternatives=others)
    return PlanResult(request, Status.FAILED, f"branch {b:+d}: {ver.message}", b, trajectory=traj,
                      verification=ver, timings=timings, alternatives=others)


# -- exits and approaches ------------------------------------------------------------------

@dataclass(frozen=True)
class _Candidate:
    """Stages 1–3 on one branch: planned (``status`` OK, not yet verified) or stopped."""

    branch: int
    status: Status
    message: str
    path_plan: TaskPathPlan | None = None
    joint_plan: JointPathPlan | None = None
    timing: Timing | None = None
    trajectory: Trajectory | None = None
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.timing.duration if self.timing is not None and self.timing.ok else float("inf")


def _inverse_kinematics(robot: Robot, s: Singularity, x_goal: np.ndarray, branch: int) -> np.ndarray | None:
    """An IK solution for ``x_goal`` on the side of ``branch`` (the sign of ``σ_n``), nearest
    to ``q_s``; ``None`` if there is none from the seeds tried."""
    best = None
    want = s.branch_side(branch)
    rng = np.random.default_rng(0)
    seeds = [s.q + branch * step * s.v_n for step in (0.1, 0.3, 0.8, 1.5)]
    seeds += [s.q + branch * 0.5 * s.v_n + rng.normal(scale=0.5, size=s.n) for _ in range(4)]
    for seed in seeds:
        sol = least_squares(lambda q: robot.fk(q) - x_goal, seed, jac=robot.jacobian, xtol=1e-14,
                            ftol=1e-14, gtol=1e-14, max_nfev=200)
        if np.linalg.norm(sol.fun) >= 1e-9 * max(1.0, np.linalg.norm(x_goal)):
            continue
        cand = sol.x
        if want and np.sign(signed_sigma_n(robot.jacobian(cand), s.sign_reference)) != want:
            continue  # the other branch: reaching it means crossing the singularity again
        if best is None or np.linalg.norm(cand - s.q) < np.linalg.norm(best - s.q):
            best = cand
    return best


def _plan_branch(request: ExitRequest | ApproachRequest, target: np.ndarray, waypoints: np.ndarray | None,
                 branch: int, shared_path: TaskPathPlan | None) -> _Candidate:
    """Stages 1–3 on one branch (the task path may be shared by both branches)."""
    robot, s, limits = request.robot, request.analysis, request.limits
    approach = isinstance(request, ApproachRequest)
    kind = request.path.kind
    timings: dict[str, float] = {}
    grid = path_grid()
    # -- stage 1: the task path (free paths depend on the branch)
    t0 = time.perf_counter()
    if shared_path is not None:
        pplan = shared_path
    elif not approach:
        q_goal = _inverse_kinematics(robot, s, target, branch)
        if q_goal is None:
            return _Candidate(branch, Status.INFEASIBLE, f"the goal {fmt_vec(target)} is out of reach on "
                              f"branch {branch:+d} (no inverse-kinematics solution on that side of the "
                              "singularity)")
        pplan = plan_free_exit(robot, s, target, branch, limits.velocity, q_goal)
    else:
        pplan = plan_free_approach(robot, s, request.q_start, branch, limits.velocity)
    timings["path"] = 0.0 if shared_path is not None else time.perf_counter() - t0
    if not pplan.ok:
        return _Candidate(branch, Status.INFEASIBLE, pplan.reason, pplan, timings=timings)
    # -- stage 2: the joint path
    t1 = time.perf_counter()
    if pplan.joint_path is not None:
        jplan = joint_path_from_curve(robot, pplan.path, pplan.joint_path, branch, grid, s.sign_reference,
                                      s.branch_side(branch))
    else:
        jplan = lift_path(robot, pplan.path, s.q, branch, grid, s.sign_reference, s.branch_side(branch))
    timings["lift"] = time.perf_counter() - t1
    if not jplan.ok:
        return _Candidate(branch, jplan.status, f"branch {branch:+d}: {jplan.reason}", pplan, jplan,
                          timings=timings)
    if approach:
        end = jplan.q[-1]
        gap = float(np.linalg.norm(end - request.q_start))
        if gap > ARRIVAL_TOLERANCE:
            return _Candidate(branch, Status.INFEASIBLE, f"branch {branch:+d}: the {kind} path from q_start "
                              f"does not arrive on this branch (its lift ends at {fmt_vec(end)}, "
                              f"{gap:.3g} from q_start)", pplan, jplan, timings=timings)
    # -- stage 3: the time law
    t2 = time.perf_counter()
    if limits.jerk is not None:
        timing = retime_jerk_limited(jplan.path, limits.velocity, limits.acceleration, limits.jerk)
    else:
        timing = retime_toppra(jplan.path, limits.velocity, limits.acceleration, grid)
    timings["retime"] = time.perf_counter() - t2
    if not timing.ok:
        return _Candidate(branch, Status.FAILED, timing.reason, pplan, jplan, timing, timings=timings)
    law = ReversedLaw(timing.time_law) if approach else timing.time_law
    return _Candidate(branch, Status.OK, f"{request.task} along a {kind} path on branch {branch:+d}: "
                      f"{timing.duration:.4g} s", pplan, jplan, timing, Trajectory(pplan.path, law), timings)


def _plan_motion(request: ExitRequest | ApproachRequest, started: float) -> PlanResult:
    s = request.analysis
    if s.case == "rank_deficient_by_more_than_one":
        return _stopped(request, started, Status.INFEASIBLE, f"rank {s.rank} < n − 1: several degenerate "
                        "directions, outside Propositions 3.1/3.2")
    waypoints = request.path.waypoints
    if isinstance(request, ApproachRequest):
        target = request.robot.fk(request.q_start)
        if waypoints is not None:
            waypoints = waypoints[::-1]  # planned from the singular end
    else:
        target = request.goal
        with np.errstate(over="ignore"):
            reach = float(np.linalg.norm(target - s.x))
        if reach > GOAL_FAR * (1.0 + float(np.linalg.norm(s.x)) + s.singular_values[0]):
            return _stopped(request, started, Status.INFEASIBLE, f"the goal {fmt_vec(target)} is out of reach "
                            f"(it is {reach:.3g} from the singular pose)")
    shared = None
    timings: dict[str, float] = {"path": 0.0}
    if request.path.kind is not PathKind.FREE:  # a task-space path does not depend on the branch
        shared = plan_line(s, target) if waypoints is None else plan_waypoints(s, waypoints, target)
        timings["path"] = shared.solve_time
        if not shared.ok:
            return _stopped(request, started, Status.INFEASIBLE, shared.reason, timings, shared)
    branches = [request.branch] if request.branch is not None else [1, -1]
    candidates = [_plan_branch(request, target, waypoints, b, shared) for b in branches]
    for c in candidates:
        for key, value in c.timings.items():
            timings[key] = timings.get(key, 0.0) + value
    verdicts = _verify_shortest_first(request, candidates, timings)
    return _choose(request, candidates, verdicts, timings, started)


def _stopped(request: Request, started: float, status: Status, message: str,
             timings: dict[str, float] | None = None, path_plan: TaskPathPlan | None = None) -> PlanResult:
    """A plan that stopped before its branches were planned."""
    timings = {**(timings or {}), "total": time.perf_counter() - started}
    return PlanResult(request, status, message, path_plan=path_plan, timings=timings)


def _verify_shortest_first(request: Request, candidates: list[_Candidate],
                           timings: dict[str, float]) -> dict[int, Verification]:
    """Verify the planned branches, shortest first, until one passes (stage 4)."""
    verdicts: dict[int, Verification] = {}
    for c in sorted((c for c in candidates if c.status is Status.OK), key=lambda c: c.duration):
        t0 = time.perf_counter()
        size = path_size(c.path_plan.path, c.joint_plan.s)
        verdicts[c.branch] = verify(request, c.trajectory, c.branch, path_size=size, joint_path=c.joint_plan.path)
        timings["verify"] = timings.get("verify", 0.0) + time.perf_counter() - t0
        if verdicts[c.branch].passed:
            break
    return verdicts


def _choose(request: Request, candidates: list[_Candidate], verdicts: dict[int, Verification],
            timings: dict[str, float], started: float) -> PlanResult:
    """The result: the shortest verified branch, else the shortest that failed its
    verification, else the first; the others as one line each."""

    def outcome(c: _Candidate) -> tuple[Status, str]:
        ver = verdicts.get(c.branch)
        if c.status is not Status.OK:
            return c.status, c.message
        if ver is None:
            return Status.OK, "planned, longer (not verified)"
        return (Status.OK, f"{c.message}, verified") if ver.passed else (
            Status.FAILED, f"branch {c.branch:+d}: {ver.message}")

    outcomes = {c.branch: outcome(c) for c in candidates}
    verified = [c for c in candidates if c.branch in verdicts and verdicts[c.branch].passed]
    failed = [c for c in candidates if outcomes[c.branch][0] is Status.FAILED]
    best = min(verified or failed or candidates, key=lambda c: c.duration)
    others = tuple(f"branch {c.branch:+d}: {_label(c, outcomes[c.branch])}" for c in candidates if c is not best)
    if not verified and len(candidates) > 1 and all(c.status is Status.INFEASIBLE for c in candidates):
        if len({c.message.split(": ", 1)[-1] for c in candidates}) == 1:
            others = ()  # both branches refused for the same reason: say it once
    status, message = outcomes[best.branch]
    timings["total"] = time.perf_counter() - started
    return PlanResult(request, status, message, best.branch, best.path_plan, best.joint_plan, best.timing,
                      best.trajectory, verdicts.get(best.branch), timings, others)


def _label(c: _Candidate, outcome: tuple[Status, str]) -> str:
    status, message = outcome
    if status is Status.OK and message.startswith("planned, longer"):
        return f"{message}: {c.message}"
    return f"{status}: {message}"


# -- conveniences --------------------------------------------------------------------------

def _verify_settings(controller: str, gains: Mapping[str, object] | Gains | None, initial_error: object,
                     tolerance: float) -> VerifySettings:
    if isinstance(gains, Mapping):
        gains = Gains(**dict(gains))
    return VerifySettings(controller, initial_error, gains, tolerance)


def plan_exit(robot: Robot, q_singular: object, goal: object, *, path: object = "line",
              velocity: object = None, acceleration: object = None, jerk: object = None,
              branch: int | None = None, controller: str = "open_loop",
              gains: Mapping[str, object] | Gains | None = None, initial_error: object | None = None,
              tolerance: float = DEFAULT_TOLERANCE, name: str = "") -> PlanResult:
    """Plan, retime and verify an exit from the singular configuration ``q_singular``.

    Builds an :class:`~feasplan.request.ExitRequest` and calls :func:`plan`.

    Args:
        robot: the robot (6-DOF charts are centred at ``q_singular``).
        q_singular: the singular configuration, shape ``(n,)`` [rad], or its name.
        goal: task-space goal ``x_g``, shape ``(m,)``.
        path: ``"line"``, ``"free"`` or ``{"waypoints": [[...], ...]}``.
        velocity: joint speed limits, shape ``(n,)`` [rad/s] (required).
        acceleration: joint acceleration limits [rad/s²] (default: the robot's).
        jerk: joint jerk limits [rad/s³] (optional; selects the ruckig timing).
        branch: ``+1``/``−1`` (the root of eq. 7) or ``None`` for the shorter.
        controller: ``"open_loop"`` or ``"closed_loop"`` for the verification.
        gains: closed-loop gains ``{"k": …, "c": …, "T": …}`` (closed loop only).
        initial_error: joint offset added to the start in the verification [rad].
        tolerance: task-error tolerance relative to the path size.
        name: a label for reports.

    Raises:
        NotSingular: ``q_singular`` is regular.
        InvalidInput: a bad value (the message names the field).
    """
    return plan(ExitRequest(robot=robot, q_singular=q_singular, goal=goal, path=path,
                            limits=limits_from(robot, velocity, acceleration, jerk),
                            verify=_verify_settings(controller, gains, initial_error, tolerance),
                            branch=branch, name=name))


def plan_approach(robot: Robot, q_singular: object, q_start: object, *, path: object = "line",
                  velocity: object = None, acceleration: object = None, jerk: object = None,
                  branch: int | None = None, controller: str = "open_loop",
                  gains: Mapping[str, object] | Gains | None = None, initial_error: object | None = None,
                  tolerance: float = DEFAULT_TOLERANCE, name: str = "") -> PlanResult:
    """Plan, retime and verify an approach from the regular ``q_start`` into ``q_singular``.

    Same arguments as :func:`plan_exit`, with ``q_start`` (shape ``(n,)`` or a name) instead
    of the goal; the motion ends at rest exactly at ``q_singular``.
    """
    return plan(ApproachRequest(robot=robot, q_singular=q_singular, q_start=q_start, path=path,
                                limits=limits_from(robot, velocity, acceleration, jerk),
                                verify=_verify_settings(controller, gains, initial_error, tolerance),
                                branch=branch, name=name))


def plan_track(robot: Robot, q_singular: object, trajectory: Trajectory, *, velocity: object = None,
               branch: int | None = None, controller: str = "open_loop",
               gains: Mapping[str, object] | Gains | None = None, initial_error: object | None = None,
               tolerance: float = DEFAULT_TOLERANCE, name: str = "") -> PlanResult:
    """Check a prescribed trajectory against Section 3 and verify the control law on it.

    Builds a :class:`~feasplan.request.TrackRequest` and calls :func:`plan`.

    Args:
        robot: the robot.
        q_singular: where ``trajectory`` starts (singular), shape ``(n,)`` or a name.
        trajectory: ``ξ(t)`` (e.g. :func:`~feasplan.trajectory.formula_trajectory`).
        velocity: joint speed limits [rad/s] to check the motion against (default: none).
        branch, controller, gains, initial_error, tolerance, name: as for :func:`plan_exit`.
    """
    return plan(TrackRequest(robot=robot, q_singular=q_singular, trajectory=trajectory,
                             limits=limits_from(robot, velocity),
                             verify=_verify_settings(controller, gains, initial_error, tolerance),
                             branch=branch, name=name))
