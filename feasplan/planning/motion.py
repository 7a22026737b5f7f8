r"""Exits and approaches: from the request to its result (docs/method.md §8).

An exit or an approach runs four stages, each a function with an inspectable result:

1. **path** (:mod:`.stages.path`) — ``ξ(σ)`` meeting Section 3 at the singular end ``σ = 0``;
2. **lift** (:mod:`.stages.lift`) — ``q(σ)`` on a branch, smooth in ``σ``;
3. **retime** (:mod:`.timing`) — ``σ(t)`` under the joint limits;
4. **verify** (:mod:`.stages.verify`) — the request's control law simulated on ``ξ(σ(t))``.

An approach is planned as the exit it reverses: from ``q_s`` towards ``f(q_start)``,
landing at ``q_start``, then played backwards in time (docs/method.md §6). When no branch
is given both are planned; they are verified shortest first and the first that passes
wins (:func:`~.choice.choose_verified`).

Where the direct plan is refused, two strategies may still find one:

- a line refused by Proposition 3.2 at an ``a = 0`` singularity goes through the
  self-motion (:mod:`.strategies.self_motion`);
- an exit from a measured near-singular start that fails from there goes through the
  nearest singular configuration ``q*`` (:mod:`.strategies.via_nearest`): the plan from
  ``q*`` is made here, the joint move to it and the whole motion's verification there.
"""

from __future__ import annotations

import numpy as np

from ..analysis.cases import Case
from ..analysis.start_state import StartKind
from ..reasons import Reason, Why
from ..request.settings import PathKind
from ..request.tasks import ApproachRequest, ExitRequest
from ..status import Status
from ..util.arrays import fmt_vec
from ..util.stopwatch import Stopwatch
from .choice import choose_verified
from .options import PlanOptions
from .result import PlanResult
from .stages.branch import plan_branch
from .stages.path import TaskPathPlan, plan_line, plan_waypoints
from .strategies.lost_directions import plan_from_lost_directions
from .strategies.self_motion import plan_through_self_motion
from .strategies.via_nearest import plan_via_nearest

__all__ = ["plan_motion", "GOAL_FAR"]

GOAL_FAR = 1e3
"""Goals farther than ``GOAL_FAR·(1 + ‖f(q_s)‖ + σ₁)`` from the singular pose are out of reach
without planning."""


def plan_motion(request: ExitRequest | ApproachRequest, options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """Plan and verify the exit or approach ``request`` (its goal a pose, not an escape).

    Args:
        request: the request, validated.
        options: the fast paths to use.
        clock: the plan's stopwatch.

    Returns:
        The :class:`~.result.PlanResult`; where branches were planned from a start off the
        singular set, its message says where it really started.
    """
    return _plan_from_start(request, options, clock, measured=True)


def _from_where_it_started(request: ExitRequest | ApproachRequest, result: PlanResult, options: PlanOptions,
                           clock: Stopwatch) -> PlanResult:
    """``result`` (chosen among the branches planned from the measured start) with the plan
    through ``q*`` when that failed from a near-singular start, and the start said."""
    start = request.start_state
    if (start.kind is StartKind.NEAR_SINGULAR and result.status is not Status.OK
            and isinstance(request, ExitRequest) and start.nearest is not None):
        at_star = request.from_nearest_singular()
        from_star = _plan_from_start(at_star, options, Stopwatch(), measured=False)
        result = plan_via_nearest(request, at_star, result, from_star, options, clock)
    if start.kind is not StartKind.SINGULAR:
        result = result.within(prefix=f"from a {start.describe()}: ")
    return result


def _stopped(request: ExitRequest | ApproachRequest, clock: Stopwatch, status: Status, why: Why,
             path_plan: TaskPathPlan | None = None) -> PlanResult:
    """A plan that stopped before its branches were planned."""
    return PlanResult(request, status, why, path_plan=path_plan, timings=clock.timings())


def _plan_from_start(request: ExitRequest | ApproachRequest, options: PlanOptions, clock: Stopwatch, *,
                     measured: bool) -> PlanResult:
    """The plan from where ``request`` starts: directly, or through the self-motion; with
    ``measured``, branches planned from a start off the singular set go on in
    :func:`_from_where_it_started` (a refusal before them is final)."""
    s = request.analysis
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
            return _stopped(request, clock, Status.INFEASIBLE,
                            Why(Reason.GOAL_OUT_OF_REACH, {"goal": fmt_vec(target), "distance": reach}))
    if s.vector_form:  # several lost directions, or a redundant arm: the vector form of eq. 7
        return plan_from_lost_directions(request, target, options, clock)
    shared = None
    if request.path.kind is PathKind.FREE:
        clock.add("path", 0.0)
    else:  # a task-space path does not depend on the branch
        shared = plan_line(s, target) if waypoints is None else plan_waypoints(s, waypoints, target)
        clock.add("path", shared.solve_time)
        if not shared.ok:
            refused = _stopped(request, clock, Status.INFEASIBLE, shared.why, shared)
            if s.case.a_zero and waypoints is None:  # Proposition 3.2: the self-motion may help
                return plan_through_self_motion(request, target, refused, options, clock)
            return refused
    branches = [request.branch] if request.branch is not None else [1, -1]
    if s.case is not Case.A_NONZERO:  # eq. 7 is linear (a = 0), or a regular start: one branch
        branches = branches[:1]
    side = request.start_state.side
    if side:  # near-singular: the measured start is on one branch's side already
        wanted = [b for b in (1, -1) if s.branch_side(b) == side]
        if request.branch is not None and request.branch not in wanted:
            return _stopped(request, clock, Status.INFEASIBLE, Why(Reason.START_ON_OTHER_SIDE, {
                "start": request.start_state.describe(), "wanted": wanted[0], "branch": request.branch}), shared)
        branches = wanted
    candidates = [plan_branch(request, s, target, b, shared, options) for b in branches]
    result = choose_verified(request, candidates, clock, options)
    if shared is None and not result.ok and s.is_singular:
        result = _free_as_the_line_along_the_set(request, target, result, options, clock)
    return _from_where_it_started(request, result, options, clock) if measured else result


def _free_as_the_line_along_the_set(request: ExitRequest | ApproachRequest, target: np.ndarray, result: PlanResult,
                                    options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """A free path that found no plan, when the straight line to ``target`` stays on the
    singular set (:func:`~feasplan.analysis.third_order.moves_along_singular_set`): the free
    optimisation asks the path to leave the set (``σ̇_n(0) ≠ 0``), the line does not need
    to; the line's plan if it is verified, else ``result``."""
    line = plan_line(request.analysis, target)
    if not (line.ok and line.along_singular_set):
        return result
    along = choose_verified(request, [plan_branch(request, request.analysis, target, 1, line, options)], clock,
                            options)
    if not along.ok:
        return result
    return along.within(prefix="path: free, as the straight line, which stays on the singular set (a free path "
                               "is optimised to leave it): ")
