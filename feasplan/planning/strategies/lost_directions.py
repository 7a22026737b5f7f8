r"""Exits and approaches from configurations of rank ``≤ n − 2`` (docs/method.md §11).

Where several task directions are lost at once (the UR5 at its upright home: rank 3) the
paper's Propositions do not apply; the vector form of eq. 7 does
(:mod:`feasplan.analysis.corank`). A line to the target is

- **refused** with a certificate ``λ`` when no motion can follow it (the message names the
  lost direction ``ℓ = U0λ`` whose acceleration every motion keeps ``≥ 0``), or as
  *undecided* when neither a witness nor a certificate is found;
- else **planned on each branch** (each distinct witness ``w(0)``): the task path
  ``x_s + dσ²`` (its lost part from rest) or ``x_s + dσ`` (``d ∈ Im J``), the joint path by
  continuation (:mod:`..stages.continuation`) — on the singular set of the directions that
  stay lost, when some do — timed like any other (stage 3) and verified with the kernel
  velocity of the plan (:class:`~feasplan.control.OpenLoop`'s ``kernel_path``), shortest
  first (:func:`~..choice.choose_verified`).

Lines only (waypoints and free paths are planned at rank ``n − 1``); the open loop only (the
closed loop of Section 5 is built on one lost direction).
"""

from __future__ import annotations

import numpy as np

from ...analysis.corank import lost_directions
from ...reasons import Reason, Why
from ...request.settings import Law, PathKind
from ...request.tasks import ApproachRequest, ExitRequest
from ...status import Status
from ...trajectory.bezier import BezierPath
from ...util.stopwatch import Stopwatch
from ..choice import choose_verified
from ..options import PlanOptions
from ..result import PlanResult
from ..stages.branch import plan_branch
from ..stages.path import TaskPathPlan

__all__ = ["plan_from_lost_directions"]


def plan_from_lost_directions(request: ExitRequest | ApproachRequest, target: np.ndarray, options: PlanOptions,
                              clock: Stopwatch) -> PlanResult:
    """Plan the line from ``request.q_singular`` (rank ``≤ n − 2``) to ``target`` (the goal,
    or ``f(q_start)`` of an approach), or say why not.

    Args:
        request: the exit or approach.
        target: where the line ends, shape ``(m,)``.
        options: the fast paths to use.
        clock: the plan's stopwatch.
    """
    s = request.analysis
    lost = lost_directions(s)
    words = {"rank": s.rank, "k": lost.k}

    def stopped(why: Why, path_plan: TaskPathPlan | None = None) -> PlanResult:
        return PlanResult(request, Status.INFEASIBLE, why, path_plan=path_plan, timings=clock.timings())

    if request.path.kind is not PathKind.LINE:
        return stopped(Why(Reason.LOST_LINES_ONLY, {**words, "kind": request.path.kind.value}))
    if request.verify.controller is Law.CLOSED_LOOP:
        return stopped(Why(Reason.LOST_CLOSED_LOOP, words))
    with clock.stage("path"):
        reach = lost.reach(np.asarray(target, float) - s.x)
    if not reach.feasible:
        return stopped(reach.why)
    points = [s.x, s.x, target] if reach.from_rest else [s.x, target]
    path = BezierPath(np.array(points, float))
    d1 = path.evaluate(0.0)[1]
    pplan = TaskPathPlan(Status.OK, Why(Reason.PATH_PLANNED, {"kind": "line", "solver": "closed form",
                                                              "section3": reach.why}),
                         "line", "closed form", path, start_velocity=d1, start_acceleration_n=0.0)
    branches = reach.joint_velocities
    order = sorted(branches, key=lambda b: (abs(b), -b))  # +1 first: it wins a tie
    if request.branch is not None:
        if request.branch not in branches:
            return stopped(Why(Reason.LOST_NO_SUCH_BRANCH, {"branch": request.branch,
                                                            "branches": ", ".join(f"{b:+d}" for b in order)}),
                           pplan)
        order = [request.branch]
    candidates = [plan_branch(request, s, target, b, pplan, options, start_velocity=branches[b],
                              stay_lost=lost.k - lost.growing(branches[b])) for b in order]
    return choose_verified(request, candidates, clock, options)
