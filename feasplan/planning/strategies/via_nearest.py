"""An exit from a measured near-singular start, planned through its nearest singular
configuration ``q*`` when the direct plan from the measured ``q`` fails.

Some exits cannot be followed from a start a hair off the singular set: the UR5 read at
``q5 = 0.001`` asked to turn its tool about the lost axis must flip its wrist over a path a
few mrad long, which no smooth joint path does. From ``q*`` itself (``q5 = 0``) the same
goal is an ordinary exit, or one through the self-motion (docs/method.md §7). The plan is
then two or three phases on one time axis:

1. a **joint move** ``q → q*``: the straight joint line, timed rest to rest (toppra), its task
   path the image ``f(q(σ))`` (the pose moves by ``J·(q* − q)``, a few µm here);
2. the plan from ``q*`` (a self-motion and an exit, or an exit), as :func:`~.planner.plan`
   makes it.

The whole motion is verified from the measured ``q`` like any plan: joint tracking during
the joint move and the self-motion, the task law in the exit.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ...request.goals import EscapeGoal
from ...request.tasks import ExitRequest
from ...robots.robot import Robot
from ...status import Status
from ...trajectory.bezier import BezierPath
from ...trajectory.paths import Path
from ...util.arrays import fmt_vec
from ..choice import choose, verify_shortest_first
from ..result import PlanResult
from ..stages.branch import Candidate, retime
from ..stages.lift import path_grid
from ..timeline import Phase, PhaseKind, Timeline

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


def plan_via_nearest(request: ExitRequest, direct: PlanResult, plan, started: float) -> PlanResult:
    """``request`` (an exit from a near-singular start) planned through ``q*``, or ``direct``
    (the failed plan from the measured start) when that fails too.

    Args:
        request: the exit; ``request.start_state.nearest`` is ``q*``.
        direct: the plan from the measured start, not ``ok``.
        plan: :func:`~.planner.plan` (passed in: the planner calls this module).
        started: ``time.perf_counter()`` when planning began.
    """
    start = request.start_state
    if isinstance(request.goal, EscapeGoal) or start.nearest is None:
        return direct
    q, q_star = np.asarray(start.q, float), np.asarray(start.nearest, float)
    at_star = ExitRequest(robot=request.robot, q_singular=q_star, goal=request.goal, path=request.path,
                          limits=request.limits, verify=request.verify, branch=request.branch, name=request.name)
    from_star = plan(at_star)
    tried = f"from the nearest singular configuration q* = {_fmt(q_star)}"
    if from_star.status is not Status.OK or from_star.timeline is None:
        return replace(direct, message=f"{direct.message}; {tried} too: {from_star.message}")
    t0 = time.perf_counter()
    line = BezierPath(np.vstack([q, q_star]))
    timing = retime(line, request.limits, path_grid())
    if not timing.ok:
        return replace(direct, message=f"{direct.message}; {tried}: the joint move to it: {timing.reason}")
    # every task path in the chart centred at q* (the plan from q* is written in it)
    move = Phase(PhaseKind.JOINT_MOVE, ImagePath(at_star.robot, line), line, timing.time_law, q_star)
    timeline = Timeline((move, *from_star.timeline.pieces), False)
    timings = {**direct.timings, "joint_move": time.perf_counter() - t0}
    then = from_star.message.removesuffix(", verified")
    message = (f"a joint move of {np.linalg.norm(q_star - q):.3g} rad to the singular configuration "
               f"q* = {_fmt(q_star)} ({timing.duration:.4g} s), then {then}")
    candidate = Candidate(from_star.branch if from_star.branch is not None else 1, Status.OK, message,
                          from_star.path_plan, from_star.joint_plan, from_star.timing, timeline, timings)
    verdicts = verify_shortest_first(_MeasuredStart(at_star, q), [candidate], timings)
    result = choose(request, [candidate], verdicts, timings, started)
    if result.status is not Status.OK:
        return replace(direct, message=f"{direct.message}; through q* = {_fmt(q_star)}: {result.message}")
    return result


class _MeasuredStart:
    """The request from ``q*`` as the verification sees the whole motion: its robot (chart
    centred at ``q*``), analysis and settings, but starting at the measured ``q``."""

    def __init__(self, request: ExitRequest, start: np.ndarray) -> None:
        self._request, self.start = request, start

    def __getattr__(self, name: str):
        return getattr(self._request, name)


def _fmt(q: np.ndarray) -> str:
    return fmt_vec(q, 6)
