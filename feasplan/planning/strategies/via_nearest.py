"""An exit from a measured near-singular start, planned through its nearest singular
configuration ``q*`` when the direct plan from the measured ``q`` fails.

Some exits cannot be followed from a start a hair off the singular set: the UR5 read at
``q5 = 0.001`` asked to turn its tool about the lost axis must flip its wrist over a path a
few mrad long, which no smooth joint path does. From ``q*`` itself (``q5 = 0``) the same
goal is an ordinary exit, or one through the self-motion (docs/method.md §7). The plan is
then two or three phases on one time axis:

1. a **joint move** ``q → q*``: the straight joint line, timed rest to rest (toppra), its task
   path the image ``f(q(σ))`` (the pose moves by ``J·(q* − q)``, a few µm here);
2. the plan from ``q*`` (a self-motion and an exit, or an exit), as
   :func:`~feasplan.planning.motion.plan_motion` makes it (and hands over here).

The whole motion is verified from the measured ``q`` like any plan: joint tracking during
the joint move and the self-motion, the task law in the exit.
"""

from __future__ import annotations

import numpy as np

from ...reasons import Reason, Why
from ...request.tasks import ExitRequest
from ...robots.robot import Robot
from ...status import Status
from ...trajectory.bezier import BezierPath
from ...trajectory.paths import Path
from ...util.arrays import fmt_vec
from ...util.stopwatch import Stopwatch
from ..choice import choose_verified
from ..options import PlanOptions
from ..result import PlanResult
from ..stages.branch import Candidate
from ..stages.lift import path_grid
from ..timeline import Phase, PhaseKind, Timeline
from ..timing.retime import retime

__all__ = ["ImagePath", "plan_via_nearest"]


class ImagePath(Path):
    """The task path ``P(σ) = f(Q(σ))`` of a joint path ``Q`` on ``[0, 1]``.

    ``P' = J Q'`` and ``P'' = J Q'' + Σ_k (∂J/∂q_k) Q' Q'_k`` (casadi's ∂J, shape ``(m, n)``
    for each joint ``k``).
    """

    def __init__(self, robot: Robot, joint_path: Path) -> None:
        self._robot, self._joint_path = robot, joint_path
        self.s_start, self.s_end = 0.0, 1.0

    @property
    def dim(self) -> int:
        return self._robot.n_task

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        q, dq, ddq = self._joint_path.evaluate(s)
        x, jac, djac = self._robot.kinematics(q)
        return np.asarray(x, float), jac @ dq, jac @ ddq + np.einsum("rck,c,k->r", djac, dq, dq)


def plan_via_nearest(request: ExitRequest, at_star: ExitRequest, direct: PlanResult, from_star: PlanResult,
                     options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """``request`` (an exit from a near-singular start) through ``q*``: the joint move to
    it, then ``from_star``, verified from the measured start; or ``direct`` (the failed plan
    from the measured start), with why this did not help either.

    Args:
        request: the exit; ``request.start_state.nearest`` is ``q*``.
        at_star: the same exit from ``q*`` (:meth:`~feasplan.request.tasks.ExitRequest.from_nearest_singular`).
        direct: the plan from the measured start, not ``ok``.
        from_star: the plan of ``at_star``.
        options: the fast paths to use.
        clock: the plan's stopwatch.
    """
    q, q_star = np.asarray(request.start_state.q, float), np.asarray(at_star.q_singular, float)
    tried = f"from the nearest singular configuration q* = {_fmt(q_star)}"
    if from_star.status is not Status.OK or from_star.timeline is None:
        return direct.within(suffix=f"; {tried} too: {from_star.why.render()}")
    with clock.stage("joint_move"):
        line = BezierPath(np.vstack([q, q_star]))
        timing = retime(line, request.limits, path_grid())
    if not timing.ok:
        return direct.within(suffix=f"; {tried}: the joint move to it: {timing.message}")
    # every task path in the chart centred at q* (the plan from q* is written in it)
    move = Phase(PhaseKind.JOINT_MOVE, ImagePath(at_star.robot, line), line, timing.time_law, q_star)
    timeline = Timeline((move, *from_star.timeline.pieces), False)
    motion = (f"a joint move of {np.linalg.norm(q_star - q):.3g} rad to the singular configuration "
              f"q* = {_fmt(q_star)} ({timing.duration:.4g} s), then {from_star.why.details['motion']}")
    candidate = Candidate(from_star.branch if from_star.branch is not None else 1, Status.OK,
                          Why(Reason.PLANNED, {"motion": motion}), from_star.path_plan, from_star.joint_plan,
                          from_star.timing, timeline)
    result = choose_verified(request, [candidate], clock, options, verified_as=at_star.starting_at(q))
    if result.status is not Status.OK:
        return direct.within(suffix=f"; through q* = {_fmt(q_star)}: {result.why.render()}")
    return result


def _fmt(q: np.ndarray) -> str:
    return fmt_vec(q, 6)
