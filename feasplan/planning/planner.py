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
Section 3 at ``t = 0`` (:meth:`~feasplan.analysis.singularity.Singularity.check`), then verified like a
plan, on each feasible branch; the verified branch with the lowest peak joint speed wins.

:func:`plan_exit`, :func:`plan_approach` and :func:`plan_track` build the request from
plain arguments and plan it.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from ..analysis.singularity import Case
from ..analysis.start_state import StartKind
from ..analysis.third_order import third_order
from ..request.base import Request
from ..request.settings import DEFAULT_TOLERANCE, Gains, PathKind, VerifySettings, limits_from
from ..request.tasks import TRAJECTORY_CHECK_SAMPLES, ApproachRequest, ExitRequest, TrackRequest
from ..robots.robot import Robot
from ..status import Status
from ..trajectory.paths import Trajectory
from ..util.arrays import fmt_vec
from .choice import choose, verify_shortest_first
from .result import PlanResult
from .stages.branch import plan_branch
from .stages.path import TaskPathPlan, plan_line, plan_waypoints
from .stages.verify import verify
from .strategies.self_motion import plan_through_self_motion
from .strategies.via_nearest import plan_via_nearest
from .timeline import Phase, PhaseKind, Timeline

__all__ = ["plan", "plan_exit", "plan_approach", "plan_track", "GOAL_FAR"]

GOAL_FAR = 1e3
"""Goals farther than ``GOAL_FAR·(1 + ‖f(q_s)‖ + σ₁)`` from the singular pose are out of reach
without planning."""


def plan(request: Request) -> PlanResult:
    """Plan and verify ``request``.

    Args:
        request: a :class:`~feasplan.request.tasks.TrackRequest`,
            :class:`~feasplan.request.tasks.ExitRequest` or :class:`~feasplan.request.tasks.ApproachRequest`
            (validated when it was built).

    Returns:
        A :class:`~feasplan.planning.result.PlanResult` with status ``ok`` (planned and
        verified), ``infeasible`` (the reason in the paper's terms) or ``failed``; never an
        exception for an expected outcome.
    """
    started = time.perf_counter()
    if isinstance(request, TrackRequest):
        return with_next_step(_plan_track(request, started))
    if isinstance(request, ExitRequest) and request.escape is not None:
        from .strategies.escape import plan_escape

        return with_next_step(plan_escape(request, plan))
    if isinstance(request, (ExitRequest, ApproachRequest)):
        return with_next_step(_plan_motion(request, started))
    raise TypeError(f"plan() needs a TrackRequest, ExitRequest or ApproachRequest, got {type(request).__name__}")


# -- tracks ------------------------------------------------------------------------------

def _plan_track(request: TrackRequest, started: float) -> PlanResult:
    s, traj = request.analysis, request.trajectory
    ref = traj.sample(0.0)
    verdict = s.check(ref.xd, ref.xdd)
    timings = {"check": time.perf_counter() - started}

    def timeline(branch: int | None) -> Timeline:
        return Timeline((Phase(PhaseKind.TRACK, traj.path, None, traj.time_law, request.q_singular, branch),))

    if not verdict.feasible:
        why = verdict.reason
        if s.case.a_zero and "third derivative decides" in why and hasattr(traj.path, "derivatives"):
            xddd = traj.path.derivatives(0.0)[3]  # s = t: the third derivative of the formulas
            why += f"; at third order: {third_order(s, ref.xd, ref.xdd, xddd).reason}"
        timings["total"] = time.perf_counter() - started
        return PlanResult(request, Status.INFEASIBLE, f"the trajectory fails Section 3 at t = 0: {why}",
                          timeline=timeline(None), timings=timings)
    branches = [request.branch] if request.branch is not None else [1, -1]
    if len(verdict.roots) == 1:  # eq. 7 is linear (a = 0): one branch
        branches = branches[:1]
    x = traj.sample_many(np.linspace(0.0, traj.duration, TRAJECTORY_CHECK_SAMPLES))[0]
    size = float(np.max(np.linalg.norm(x - x[0], axis=1)))
    t1 = time.perf_counter()
    tried = [(b, verify(request, timeline(b), path_size=size)) for b in branches]
    timings["verify"] = time.perf_counter() - t1
    b, ver = min(tried, key=lambda bv: (not bv[1].passed, float(np.max(bv[1].simulation.max_joint_speed))))
    sim = ver.simulation
    others = tuple(f"branch {ob:+d}: {'ok' if ov.passed else 'failed'}: {ov.message}"
                   for ob, ov in tried if ob != b)
    timings["total"] = time.perf_counter() - started
    if ver.passed:
        return PlanResult(request, Status.OK, f"track with {sim.controller} on branch {b:+d}: max task "
                          f"error {sim.max_task_error:.3g}, final {sim.final_task_error:.3g}; "
                          f"{verdict.reason}", b, timeline=timeline(b), verification=ver, timings=timings,
                          alternatives=others)
    return PlanResult(request, Status.FAILED, f"branch {b:+d}: {ver.message}", b, timeline=timeline(b),
                      verification=ver, timings=timings, alternatives=others)


# -- exits and approaches ------------------------------------------------------------------

def _plan_motion(request: ExitRequest | ApproachRequest, started: float) -> PlanResult:
    s = request.analysis
    if s.case is Case.RANK_DEFICIENT:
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
            refused = _stopped(request, started, Status.INFEASIBLE, shared.reason, timings, shared)
            if s.case.a_zero and waypoints is None:  # Proposition 3.2: the self-motion may help
                return plan_through_self_motion(request, target, refused, started)
            return refused
    branches = [request.branch] if request.branch is not None else [1, -1]
    if s.case is not Case.A_NONZERO:  # eq. 7 is linear (a = 0), or a regular start: one branch
        branches = branches[:1]
    side = request.start_state.side
    if side:  # near-singular: the measured start is on one branch's side already
        wanted = [b for b in (1, -1) if s.branch_side(b) == side]
        if request.branch is not None and request.branch not in wanted:
            return _stopped(request, started, Status.INFEASIBLE, f"the {request.start_state.describe()} lies on "
                            f"branch {wanted[0]:+d}'s side of the singular set; branch {request.branch:+d} would "
                            f"cross it; allowed: branch {wanted[0]:+d} or null", timings, shared)
        branches = wanted
    candidates = [plan_branch(request, s, target, b, shared) for b in branches]
    for c in candidates:
        for key, value in c.timings.items():
            timings[key] = timings.get(key, 0.0) + value
    verdicts = verify_shortest_first(request, candidates, timings)
    result = choose(request, candidates, verdicts, timings, started)
    start = request.start_state
    if start.kind is StartKind.NEAR_SINGULAR and result.status is not Status.OK and isinstance(request, ExitRequest):
        result = plan_via_nearest(request, result, plan, started)  # through q* itself
    if start.kind is not StartKind.SINGULAR:  # say where it really started
        result = replace(result, message=f"from a {start.describe()}: {result.message}")
    return result


def _stopped(request: Request, started: float, status: Status, message: str,
             timings: dict[str, float] | None = None, path_plan: TaskPathPlan | None = None) -> PlanResult:
    """A plan that stopped before its branches were planned."""
    timings = {**(timings or {}), "total": time.perf_counter() - started}
    return PlanResult(request, status, message, path_plan=path_plan, timings=timings)


NEXT_STEPS = (
    ("needs acceleration along", "a goal on the feasible side sign(a)·u_n, or path: {waypoints: …} through it"),
    ("out of reach", "a goal within the arm's reach"),
    ("leaves its limits", "the other branch, or path: free (it keeps the joint position limits)"),
    ("crosses another singular configuration", "path: free or {waypoints: …} around that configuration"),
    ("Proposition 3.2", "a line (the self-motion is planned for lines), or a direction inside Im J"),
    ("lift stops", "path: free, or a nearer goal"),
    ("side of the singular set", "the branch named, or branch: null"),
    ("fails Section 3 at t = 0", "a trajectory that starts at rest with its acceleration along sign(a)·u_n"),
)
"""Keyword of an infeasible result's reason → what to try next."""

APPROACH_WORDS = (
    ("no exit from rest", "no approach that arrives at rest"),
    ("the goal needs acceleration along", "arriving from q_start's pose needs acceleration along"),
    ("a goal on the feasible side sign(a)·u_n", "a q_start whose pose lies on the feasible side sign(a)·u_n"),
    ("a nearer goal", "a nearer q_start"),
)
"""The path planner plans an approach as the exit it reverses and speaks of that exit's goal
(``f(q_start)``); an approach's message says it in the approach's words. Acceleration keeps
its direction when time is reversed."""


def with_next_step(result: PlanResult) -> PlanResult:
    """An infeasible ``result`` with what to try next appended to its message (the first
    matching :data:`NEXT_STEPS`; else the other branch, ``path: free`` or a nearer goal)."""
    if result.status is not Status.INFEASIBLE or "; next: " in result.message:
        return result
    step = next((hint for key, hint in NEXT_STEPS if key in result.message),
                "the other branch, path: free, or a nearer goal")
    message = f"{result.message}; next: {step}"
    if isinstance(result.request, ApproachRequest):
        for exit_words, approach_words in APPROACH_WORDS:
            message = message.replace(exit_words, approach_words)
    return replace(result, message=message)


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

    Builds an :class:`~feasplan.request.tasks.ExitRequest` and calls :func:`plan`.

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

    Builds a :class:`~feasplan.request.tasks.TrackRequest` and calls :func:`plan`.

    Args:
        robot: the robot.
        q_singular: where ``trajectory`` starts (singular), shape ``(n,)`` or a name.
        trajectory: ``ξ(t)`` (e.g. :func:`~feasplan.trajectory.paths.formula_trajectory`).
        velocity: joint speed limits [rad/s] to check the motion against (default: none).
        branch, controller, gains, initial_error, tolerance, name: as for :func:`plan_exit`.
    """
    return plan(TrackRequest(robot=robot, q_singular=q_singular, trajectory=trajectory,
                             limits=limits_from(robot, velocity),
                             verify=_verify_settings(controller, gains, initial_error, tolerance),
                             branch=branch, name=name))
