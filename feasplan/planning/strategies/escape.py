r"""Escape goals: leave the singular region for the point where Servo can take over.

An :class:`~feasplan.request.tasks.EscapeGoal` asks for the fastest exact motion that ends at rest
where the condition number ``κ(q) = σ₁/σ_min`` of the geometric Jacobian
(:meth:`~feasplan.robots.Robot.geometric_jacobian`) is at most ``κ*`` (MoveIt Servo slows
down from 17 and stops at 30). The motion is a straight task-space line from the start
along a direction ``d``:

- given by the user, or else
- ``sign(a)·u_n``, the one direction an exit from rest may take at an ``a ≠ 0`` singularity
  (Proposition 3.1), which is also the direction in which ``σ_n`` grows fastest;
- ``u_n`` at an ``a = 0`` singularity, reached through the self-motion (docs/method.md §7);
- from a regular or near-singular start without a singular analysis, the task image
  ``J ∇σ_n`` of the joint direction in which ``σ_n`` grows fastest;
- with ``hold_orientation``, the position part of that direction only.

How far to go along ``d`` is found by planning: a probe exit to ``x_s + Λ d`` (``Λ`` doubled
from :data:`FIRST_REACH` until the probe's motion passes ``κ ≤ κ*``), whose verified joint
motion gives the first time ``κ`` falls to ``κ*(1 − ESCAPE_MARGIN)``; the escape is then
the exit to the pose there, on the probe's branch, so it follows the same line and stops
at rest at that configuration. The result carries the check ``escape_condition_number``:
``κ`` at the end of the verifying simulation against ``κ*``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...analysis.cases import Case
from ...analysis.singularity import Singularity
from ...analysis.svd import sigma_n_gradient
from ...checks import Check
from ...reasons import Reason, Why
from ...request.goals import EscapeGoal
from ...request.tasks import ExitRequest
from ...status import Status
from ...util.stopwatch import Stopwatch
from ..motion import plan_motion
from ..options import PlanOptions
from ..result import PlanResult
from ..stages.verify import Verification

__all__ = ["plan_escape", "escape_direction", "FIRST_REACH", "ESCAPE_MARGIN", "REACH_DOUBLINGS"]

FIRST_REACH = 0.05
"""The first probe goes this far along ``d``, as a fraction of ``σ₁`` at the start (≈ the
arm's reach) [task units]."""

REACH_DOUBLINGS = 6
"""The probe's reach is doubled at most this many times."""

ESCAPE_MARGIN = 1e-3
"""The escape stops where ``κ ≤ κ*(1 − ESCAPE_MARGIN)``: a margin for the integration."""

PROBE_SAMPLES = 2001
"""Samples of the probe's motion searched for the first ``κ ≤ κ*``."""


def escape_direction(request: ExitRequest, goal: EscapeGoal) -> np.ndarray | Why:
    """The unit task direction of the escape (see the module), or why there is none."""
    s: Singularity = request.analysis
    robot = request.robot
    if goal.direction is not None:
        d = np.asarray(goal.direction, float)
    elif s.is_singular and s.rank == s.n - 1:
        d = s.feasible_acceleration_direction if s.case is Case.A_NONZERO else s.u_n
    else:  # regular or near-singular without a shaping analysis: grow σ_n fastest
        q = request.q_singular
        _, jac, djac = robot.kinematics(q)
        U, _, Vt = np.linalg.svd(jac)
        grad = sigma_n_gradient(djac, U[:, -1], Vt[-1])
        d = jac @ grad
        if float(U[:, -1] @ jac @ Vt[-1]) < 0:
            d = -d
    if goal.hold_orientation:
        d = np.concatenate([d[:3], np.zeros(d.size - 3)])
        if np.linalg.norm(d) < 1e-9:
            return Why(Reason.ESCAPE_CANNOT_HOLD_ORIENTATION)
    size = float(np.linalg.norm(d))
    if size == 0 or not np.isfinite(size):
        return Why(Reason.ESCAPE_NO_DIRECTION)
    return d / size


def plan_escape(request: ExitRequest, options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """Plan the escape of ``request`` (its goal an :class:`~feasplan.request.goals.EscapeGoal`):
    probe exits along the escape direction (:func:`~feasplan.planning.motion.plan_motion`),
    then the exit to where the probe's motion first escapes."""
    goal = request.escape
    target_kappa = goal.condition_number
    robot = request.robot
    start_kappa = robot.condition_number(request.q_singular)
    if start_kappa <= target_kappa:
        return PlanResult(request, Status.INFEASIBLE, Why(Reason.NOTHING_TO_ESCAPE, {"kappa": start_kappa,
                                                                                    "target": target_kappa}),
                          timings=clock.timings())
    d = escape_direction(request, goal)
    if isinstance(d, Why):
        return PlanResult(request, Status.INFEASIBLE, d, timings=clock.timings())
    x0 = robot.fk(request.q_singular)
    reach = FIRST_REACH * float(request.analysis.singular_values[0])
    last = None
    for _ in range(REACH_DOUBLINGS + 1):
        probe = plan_motion(request.with_goal(x0 + reach * d, request.branch), options, Stopwatch())
        last = probe
        if not probe.ok:
            break
        found = _first_escaped(probe, target_kappa * (1.0 - ESCAPE_MARGIN))
        if found is not None:
            final = plan_motion(request.with_goal(robot.fk(found), probe.branch), options, clock)
            return _with_escape_check(final, request, target_kappa, start_kappa)
        reach *= 2.0
    direction = np.round(d, 4).tolist()
    if last is not None and not last.ok:
        why = Why(Reason.ESCAPE_PROBE_FAILED, {"direction": direction, "target": target_kappa, "cause": last.why})
    else:
        why = Why(Reason.ESCAPE_NOT_REACHED, {"direction": direction, "target": target_kappa, "reach": reach})
    return PlanResult(request, Status.INFEASIBLE, why, timings=clock.timings())


def _first_escaped(result: PlanResult, kappa: float) -> np.ndarray | None:
    """The configuration of the first sample of ``result``'s motion with ``κ ≤ kappa`` in its
    last phase (after any self-motion), or ``None``."""
    samples = result.joint_reference(PROBE_SAMPLES)
    robot = result.request.robot
    last_start = max((start for start, _ in result.timeline.in_time_order()), default=0.0)
    for t, q in zip(samples["t"], samples["q"]):
        if t >= last_start and t > 0 and robot.condition_number(q) <= kappa:
            return q
    return None


def _with_escape_check(result: PlanResult, original: ExitRequest, target: float, start_kappa: float) -> PlanResult:
    """``result`` (of the exit to the escape pose) as the result of the ``original`` escape
    request, with the check that its simulated motion ends at ``κ ≤ target``."""
    request = result.request
    if result.verification is None:
        return replace(result, request=original)
    sim = result.verification.simulation
    end = float(request.robot.condition_number(sim.q[-1]))
    check = Check.at_most("escape_condition_number", end, target, "")
    verification = Verification((*result.verification.checks, check), sim)
    status = result.status if check.passed or result.status is not Status.OK else Status.FAILED
    why = (result.why.within(prefix=f"escape from κ = {start_kappa:.3g} to κ = {end:.3g} (≤ {target:g}): ")
           if check.passed else Why(Reason.VERIFICATION_FAILED, {"check": check.describe(), "hint": ""}))
    return replace(result, request=original, status=status, why=why, verification=verification)
