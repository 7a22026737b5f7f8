r"""Exits and approaches at ``a = 0`` singularities, through the self-motion (docs/method.md §7).

Where Proposition 3.2 refuses a line from ``q_s`` (its direction ``d`` has a component
along the lost ``u_n``, which ``a = 0`` cannot produce), the plan is made of two phases:

1. **the self-motion** from ``q_s``, at rest at both ends, the pose fixed, to a
   configuration ``q*`` of the self-motion where ``d`` lies in ``Im J``
   (:meth:`~feasplan.analysis.self_motion.SelfMotion.points_where`, the first one each way);
2. **the exit** from ``q*`` along the line, planned by stages 1–3 like any exit (the
   Section 3 conditions now hold there).

Each phase is timed on its own joint path under the request's limits, rest to rest:
where one hands over to the next the joint direction turns (from ``v_n`` to the exit's
``q'(0)``), so the robot stops there. The candidates — each way along the self-motion —
are verified shortest first, as one motion (:mod:`.verify`). An approach is the mirror:
the exit it reverses runs from ``q_s`` through ``q*`` and must land at ``q_start``.

``branch`` of the request, if given, chooses the way along the self-motion (``+1``: along
the canonical ``v_n`` of ``q_s``).
"""

from __future__ import annotations

import numpy as np

from ...analysis.self_motion import MAX_ARC, ROOT_ATOL, SelfMotionPoint, trace_self_motion
from ...analysis.singularity import analyze_in_chart
from ...reasons import Reason, Why
from ...request.tasks import ApproachRequest, ExitRequest
from ...status import Status
from ...trajectory.paths import ConstantPath
from ...util.arrays import fmt_vec
from ...util.stopwatch import Stopwatch
from ..choice import choose_verified
from ..options import PlanOptions
from ..result import PlanResult
from ..stages.branch import Candidate, plan_branch, side_text
from ..stages.lift import path_grid
from ..stages.path import plan_line
from ..timeline import Phase, PhaseKind, Timeline
from ..timing.retime import retime

__all__ = ["plan_through_self_motion"]


def _way(direction: int) -> str:
    return "+v_n" if direction > 0 else "−v_n"


def plan_through_self_motion(request: ExitRequest | ApproachRequest, target: np.ndarray, refused: PlanResult,
                             options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """Plan ``request`` (a line) through the self-motion of ``q_s``, or say why not.

    Args:
        request: the exit or approach refused at ``q_s`` by Proposition 3.2.
        target: the end of the task line (the goal, or ``f(q_start)``).
        refused: the direct refusal (quoted, with why the self-motion does not help either,
            when no plan is found).
        options: the fast paths to use.
        clock: the plan's stopwatch.
    """
    s, robot = request.analysis, request.robot
    d = np.asarray(target, float) - s.x
    with clock.stage("self_motion"):  # each way only as far as just past where d comes into Im J
        motion = trace_self_motion(robot, s.q, limits=request.limits, until=d)

    def refuse(cause: Why) -> PlanResult:
        return PlanResult(request, Status.INFEASIBLE, Why(Reason.SELF_MOTION_REFUSED, {"refused": refused.why,
                                                                                       "cause": cause}),
                          path_plan=refused.path_plan, timings=clock.timings())

    if not motion.exists:
        return refuse(motion.why)
    direction = fmt_vec(d / np.linalg.norm(d))
    found = motion.points_where(d)
    points = [p for p in found if request.branch is None or p.direction == request.branch]
    if not found and _in_image_all_along(motion, d):
        return refuse(Why(Reason.SELF_MOTION_DOES_NOT_HELP, {"direction": direction}))
    if not points:
        ways = "the requested way" if request.branch is not None else "either way"
        return refuse(Why(Reason.SELF_MOTION_REACHES_NO_POINT, {"joints": ", ".join(motion.joints),
                                                                 "direction": direction, "ways": ways,
                                                                 "arc": MAX_ARC}))
    candidates = [_candidate(request, motion.joint_path(p), p, target, options, clock) for p in points]
    return choose_verified(request, candidates, clock, options)


def _in_image_all_along(motion, d: np.ndarray) -> bool:
    unit = d / np.linalg.norm(d)
    return all(np.max(np.abs(t.u_n @ unit)) <= ROOT_ATOL for t in motion.traces.values())


def _candidate(request: ExitRequest | ApproachRequest, joint_path, point: SelfMotionPoint, target: np.ndarray,
               options: PlanOptions, clock: Stopwatch) -> Candidate:
    """The self-motion to ``point``, then stages 1–3 from there; one candidate."""
    s, robot = request.analysis, request.robot
    at = fmt_vec(point.q)
    grid = np.linspace(joint_path.s_start, joint_path.s_end, 201)
    travel = np.ptp(joint_path.evaluate_many(grid)[0], axis=0)  # how far each joint swings [rad]
    bound = request.max_self_motion_travel
    if bound is not None and float(np.max(travel)) > bound:  # refused before anything is planned
        worst = int(np.argmax(travel))
        return Candidate(point.direction, Status.INFEASIBLE,
                         Why(Reason.SELF_MOTION_TRAVEL, {"way": f"({_way(point.direction)})",
                                                         "joint": robot.joint_names[worst],
                                                         "travel": float(travel[worst]), "bound": bound}))
    with clock.stage("self_motion"):
        s_star = analyze_in_chart(robot, point.q, assume_rank=robot.n_joints - 1)
        line = plan_line(s_star, target)
        if not line.ok:
            return Candidate(point.direction, Status.INFEASIBLE,
                             line.why.within(prefix=f"from the self-motion at {at}: "), line,
                             timings={"path": line.solve_time})
        exit_ = plan_branch(request, s_star, target, 1, line, options)
        motion_timing = retime(joint_path, request.limits, path_grid())
    if exit_.status is not Status.OK:
        return Candidate(point.direction, exit_.status, exit_.why.within(prefix=f"from the self-motion at {at}: "),
                         exit_.path_plan, exit_.joint_plan, exit_.timing, timings=exit_.timings)
    if not motion_timing.ok:
        return Candidate(point.direction, Status.FAILED, motion_timing.why.within(prefix=f"the self-motion to {at}: "),
                         exit_.path_plan, exit_.joint_plan, exit_.timing, timings=exit_.timings)
    first = Phase(PhaseKind.SELF_MOTION, ConstantPath(s.x), joint_path, motion_timing.time_law, s.q, point.direction)
    second = exit_.timeline.pieces[0]
    timeline = Timeline((first, second), isinstance(request, ApproachRequest))

    moved = [f"{n} {t:.3g} rad" for n, t in zip(robot.joint_names, travel, strict=True) if t > 1e-6]
    motion_text = (f"the self-motion (branch {point.direction:+d}: {_way(point.direction)}, {point.arc:.4g} rad: "
                   f"{', '.join(moved)} while the tool holds its pose)")
    side = side_text(s_star, exit_.joint_plan.path).strip().removeprefix("(").removesuffix(")")
    line_text = f"along a line (root {exit_.branch:+d} of eq. 7 at q*{', ' + side if side else ''})"
    if isinstance(request, ApproachRequest):
        motion = (f"approach {line_text}, then {motion_text}: {exit_.timing.duration:.4g} + "
                  f"{motion_timing.duration:.4g} s")
    else:
        motion = (f"exit through {motion_text}, then {line_text}: {motion_timing.duration:.4g} + "
                  f"{exit_.timing.duration:.4g} s")
    return Candidate(point.direction, Status.OK, Why(Reason.PLANNED, {"motion": motion}), exit_.path_plan,
                     exit_.joint_plan, exit_.timing, timeline, exit_.timings)
