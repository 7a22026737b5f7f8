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

import time

import numpy as np

from ...analysis.self_motion import MAX_ARC, ROOT_ATOL, SelfMotionPoint, trace_self_motion
from ...analysis.singularity import analyze_in_chart
from ...request.tasks import ApproachRequest, ExitRequest
from ...status import Status
from ...trajectory.paths import ConstantPath
from ...util.arrays import fmt_vec
from ..choice import choose, verify_shortest_first
from ..result import PlanResult
from ..stages.branch import Candidate, plan_branch, retime, side_text
from ..stages.lift import path_grid
from ..stages.path import plan_line
from ..timeline import Phase, PhaseKind, Timeline

__all__ = ["plan_through_self_motion"]


def _way(direction: int) -> str:
    return "+v_n" if direction > 0 else "−v_n"


def plan_through_self_motion(request: ExitRequest | ApproachRequest, target: np.ndarray, refused: PlanResult,
                             started: float) -> PlanResult:
    """Plan ``request`` (a line) through the self-motion of ``q_s``, or say why not.

    Args:
        request: the exit or approach refused at ``q_s`` by Proposition 3.2.
        target: the end of the task line (the goal, or ``f(q_start)``).
        refused: the direct refusal (returned, with the reason added, when no plan is found).
        started: ``time.perf_counter()`` when planning began.
    """
    s, robot = request.analysis, request.robot
    timings = dict(refused.timings)
    t0 = time.perf_counter()
    motion = trace_self_motion(robot, s.q)
    timings["self_motion"] = time.perf_counter() - t0

    def refuse(why: str) -> PlanResult:
        timings["total"] = time.perf_counter() - started
        return PlanResult(request, Status.INFEASIBLE, f"{refused.message}; {why}", path_plan=refused.path_plan,
                          timings=timings)

    if not motion.exists:
        return refuse(motion.reason)
    d = np.asarray(target, float) - s.x
    found = motion.points_where(d)
    points = [p for p in found if request.branch is None or p.direction == request.branch]
    if not found and _in_image_all_along(motion, d):
        return refuse(f"the direction {fmt_vec(d / np.linalg.norm(d))} lies in Im J all along the self-motion "
                      "through q_s, so moving along it does not help")
    if not points:
        ways = "the requested way" if request.branch is not None else "either way"
        return refuse(f"the self-motion through q_s (joints {', '.join(motion.joints)}) reaches no configuration "
                      f"where the direction {fmt_vec(d / np.linalg.norm(d))} can be produced, {ways}, within "
                      f"{MAX_ARC:.3g} rad and the joint position limits")
    candidates = [_candidate(request, motion.joint_path(p), p, target, timings) for p in points]
    for c in candidates:
        for key, value in c.timings.items():
            timings[key] = timings.get(key, 0.0) + value
    verdicts = verify_shortest_first(request, candidates, timings)
    return choose(request, candidates, verdicts, timings, started)


def _in_image_all_along(motion, d: np.ndarray) -> bool:
    unit = d / np.linalg.norm(d)
    return all(np.max(np.abs(t.u_n @ unit)) <= ROOT_ATOL for t in motion.traces.values())


def _candidate(request: ExitRequest | ApproachRequest, joint_path, point: SelfMotionPoint, target: np.ndarray,
               timings: dict[str, float]) -> Candidate:
    """The self-motion to ``point``, then stages 1–3 from there; one candidate."""
    s, robot = request.analysis, request.robot
    t0 = time.perf_counter()
    s_star = analyze_in_chart(robot, point.q, assume_rank=robot.n_joints - 1)
    line = plan_line(s_star, target)
    if not line.ok:
        return Candidate(point.direction, Status.INFEASIBLE, f"from the self-motion at {fmt_vec(point.q)}: "
                         f"{line.reason}", line, timings={"path": line.solve_time})
    exit_ = plan_branch(request, s_star, target, 1, line)
    motion_timing = retime(joint_path, request.limits, path_grid())
    timings["self_motion"] = timings.get("self_motion", 0.0) + time.perf_counter() - t0
    if exit_.status is not Status.OK:
        return Candidate(point.direction, exit_.status, f"from the self-motion at {fmt_vec(point.q)}: "
                         f"{exit_.message}", exit_.path_plan, exit_.joint_plan, exit_.timing, timings=exit_.timings)
    if not motion_timing.ok:
        return Candidate(point.direction, Status.FAILED, f"the self-motion to {fmt_vec(point.q)}: "
                         f"{motion_timing.reason}", exit_.path_plan, exit_.joint_plan, exit_.timing,
                         timings=exit_.timings)
    first = Phase(PhaseKind.SELF_MOTION, ConstantPath(s.x), joint_path, motion_timing.time_law, s.q, point.direction)
    second = exit_.timeline.pieces[0]
    timeline = Timeline((first, second), isinstance(request, ApproachRequest))
    moved = [n for n, m in zip(robot.joint_names, np.abs(point.q - s.q) > 1e-6) if m]
    motion_text = f"the self-motion ({_way(point.direction)}, {point.arc:.4g} rad: {', '.join(moved)})"
    line_text = f"along a line on branch {exit_.branch:+d}{side_text(s_star, exit_.joint_plan.path)}"
    if isinstance(request, ApproachRequest):
        message = (f"approach {line_text}, then {motion_text}: {exit_.timing.duration:.4g} + "
                   f"{motion_timing.duration:.4g} s")
    else:
        message = (f"exit through {motion_text}, then {line_text}: {motion_timing.duration:.4g} + "
                   f"{exit_.timing.duration:.4g} s")
    return Candidate(point.direction, Status.OK, message, exit_.path_plan, exit_.joint_plan, exit_.timing,
                     timeline, exit_.timings)
