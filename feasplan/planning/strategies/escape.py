r"""Escape goals: leave the singular region for the point where Servo can take over.

An :class:`~feasplan.request.tasks.EscapeGoal` asks for the fastest exact motion that ends at rest
where the condition number ``κ(q) = σ₁/σ_min`` of the geometric Jacobian
(:meth:`~feasplan.robots.Robot.geometric_jacobian`) is at most ``κ*`` (MoveIt Servo slows
down from 17 and stops at 30). The motion is the fastest of straight task-space lines from
the start, one per candidate direction ``d``:

- the direction the user gives, alone; or else
- ``sign(a)·u_n``, the one direction an exit from rest may take at an ``a ≠ 0`` singularity
  (Proposition 3.1), or ``u_n`` at an ``a = 0`` singularity, reached through the
  self-motion (docs/method.md §7);
- ``±J e_k``, the task image of each joint ``k`` that restores the rank: the joints that
  carry at least :data:`RESTORING_SHARE` of ``∇σ_n`` (at the PUMA wrist, joint 5 alone:
  0.209 s along ``J e5`` against 1.438 s through the self-motion, v = 2, a = 15);
- from a regular or near-singular start without a singular analysis, the task image
  ``J ∇σ_n`` of the joint direction in which ``σ_n`` grows fastest (a redundant arm: also
  ``J e_k``, each joint that carries :data:`RESTORING_SHARE` of ``∇σ_n``, moved the way that
  grows it);
- with ``hold_orientation``, the position part of each (those without one are dropped).

How far to go along ``d`` is found by planning: a probe exit to ``x_s + Λ d`` (``Λ`` doubled
from :data:`FIRST_REACH` until the probe's motion passes ``κ ≤ κ*``), whose verified joint
motion gives the first time ``κ`` falls to ``κ*(1 − ESCAPE_MARGIN)``; the escape is then
the exit to the pose there, on the probe's branch, so it follows the same line and stops
at rest at that configuration. The result carries the check ``escape_condition_number``:
``κ`` at the end of the verifying simulation against ``κ*``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...analysis.cases import Case
from ...analysis.corank import lost_directions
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

__all__ = ["plan_escape", "escape_directions", "Direction", "FIRST_REACH", "ESCAPE_MARGIN", "REACH_DOUBLINGS",
           "RESTORING_SHARE"]

FIRST_REACH = 0.05
"""The first probe goes this far along ``d``, as a fraction of ``σ₁`` at the start (≈ the
arm's reach) [task units]."""

REACH_DOUBLINGS = 6
"""The probe's reach is doubled at most this many times."""

ESCAPE_MARGIN = 1e-3
"""The escape stops where ``κ ≤ κ*(1 − ESCAPE_MARGIN)``: a margin for the integration."""

PROBE_SAMPLES = 2001
"""Samples of the probe's motion searched for the first ``κ ≤ κ*``."""

PROBE_STRIDE = 20
"""The search reads every ``PROBE_STRIDE``-th sample's ``κ`` first, then every sample before
the first of those that escaped (``κ`` along a line out of a singularity falls smoothly:
a dip below ``κ*`` and back within 20 of 2001 samples would be missed)."""


LOST_ESCAPES = 3
"""At rank ``≤ n − 2`` at most this many directions ``U0·Q(z)`` are tried (the kernel
velocities ``z`` best conditioned for restoring every lost direction)."""

RESTORING_SHARE = 0.1
"""A joint restores the rank when it carries at least this share of ``‖∇σ_n‖`` at the start
(``|g_k| ≥ RESTORING_SHARE·‖g‖``, ``g_k = u_nᵀ(∂J/∂q_k)v_n``): the line along its column
``J e_k`` is a candidate direction."""


@dataclass(frozen=True)
class Direction:
    """A candidate direction of the escape line.

    Attributes:
        words: what it is, for the message (``"J e5"``, ``"sign(a)·u_n"``).
        d: the unit task direction, shape ``(m,)``.
    """

    words: str
    d: np.ndarray


def escape_directions(request: ExitRequest, goal: EscapeGoal) -> list[Direction] | Why:
    """The candidate directions of the escape (see the module), duplicates dropped, or why
    there is none."""
    s: Singularity = request.analysis
    robot = request.robot
    q = request.q_singular
    candidates: list[tuple[str, np.ndarray]] = []
    if goal.direction is not None:
        candidates.append(("the direction given", np.asarray(goal.direction, float)))
    else:
        _, jac, djac = robot.kinematics(q)
        if s.is_singular and s.vector_form:
            candidates += _lost_directions_escapes(s)
        elif s.is_singular and s.rank == s.n - 1:
            if s.case is Case.A_NONZERO:
                candidates.append(("sign(a)·u_n", s.feasible_acceleration_direction))
            else:
                candidates.append(("u_n through the self-motion", s.u_n))
            g = sigma_n_gradient(djac, s.U[:, -1], s.V[:, -1])
            size = float(np.linalg.norm(g))
            for k in np.argsort(-np.abs(g)):
                if size > 0 and abs(g[k]) >= RESTORING_SHARE * size:
                    for sign in (1.0, -1.0):
                        candidates.append((f"{'' if sign > 0 else '−'}J e{k + 1} (joint {robot.joint_names[k]})",
                                           sign * jac[:, k]))
        else:  # regular or near-singular without a shaping analysis: grow σ_n fastest
            U, sv, Vt = np.linalg.svd(jac)
            v = Vt[sv.size - 1]  # paired with σ_min (a redundant arm's last rows span its kernel)
            grad = sigma_n_gradient(djac, U[:, -1], v)
            d = jac @ grad
            if float(U[:, -1] @ jac @ v) < 0:
                d = -d
            candidates.append(("J ∇σ_n", d))
            if s.redundant:  # and each joint that restores σ_n, moved the way that grows it
                size = float(np.linalg.norm(grad))
                sign = 1.0 if float(U[:, -1] @ jac @ v) >= 0 else -1.0
                for k in np.argsort(-np.abs(grad)):
                    if size > 0 and abs(grad[k]) >= RESTORING_SHARE * size:
                        candidates.append((f"J e{k + 1} (joint {robot.joint_names[k]})",
                                           sign * np.sign(grad[k]) * jac[:, k]))
    out: list[Direction] = []
    for words, d in candidates:
        if goal.hold_orientation:
            d = np.concatenate([d[:3], np.zeros(d.size - 3)])
        size = float(np.linalg.norm(d))
        if size < 1e-9 or not np.isfinite(size):
            continue
        unit = d / size
        if not any(np.allclose(unit, other.d, atol=1e-9) for other in out):
            out.append(Direction(words, unit))
    if not out:
        return Why(Reason.ESCAPE_CANNOT_HOLD_ORIENTATION if goal.hold_orientation else Reason.ESCAPE_NO_DIRECTION)
    return out


def _lost_directions_escapes(s: Singularity) -> list[tuple[str, np.ndarray]]:
    """At rank ``≤ n − 2``: the task directions ``U0 Q(z)`` a motion from rest produces with a
    kernel velocity ``V0 z`` that restores every lost direction at once (``∂F/∂z`` of rank
    ``k``), ``z`` the kernel basis vectors and their sums and differences, the
    :data:`LOST_ESCAPES` best conditioned."""
    lost = lost_directions(s)
    basis = list(np.eye(lost.d))
    basis += [(a + sign * b) / np.sqrt(2) for i, a in enumerate(np.eye(lost.d)) for b in np.eye(lost.d)[i + 1:]
              for sign in (1.0, -1.0)]
    scored = []
    for j, z in enumerate(basis):
        w = lost.V0 @ z
        c0 = lost.lost_acceleration(w)
        if np.linalg.norm(c0) <= 1e-9 * lost.scale or not lost.is_regular(w):
            continue
        sv = np.linalg.svd(2.0 * np.einsum("kij,j->ki", lost.S, w) @ lost.V0, compute_uv=False)
        scored.append((float(sv[-1] / sv[0]), j, lost.U0 @ c0))
    scored.sort(key=lambda item: -item[0])
    return [(f"U0·Q(z{j + 1})", d) for _, j, d in scored[:LOST_ESCAPES]]


def plan_escape(request: ExitRequest, options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """Plan the escape of ``request`` (its goal an :class:`~feasplan.request.goals.EscapeGoal`):
    along each candidate direction, probe exits (:func:`~feasplan.planning.motion.plan_motion`),
    then the exit to where the probe's motion first escapes; the fastest verified one wins."""
    goal = request.escape
    target_kappa = goal.condition_number
    robot = request.robot
    start_kappa = robot.condition_number(request.q_singular)
    if start_kappa <= target_kappa:
        return PlanResult(request, Status.INFEASIBLE, Why(Reason.NOTHING_TO_ESCAPE, {"kappa": start_kappa,
                                                                                    "target": target_kappa}),
                          timings=clock.timings())
    directions = escape_directions(request, goal)
    if isinstance(directions, Why):
        return PlanResult(request, Status.INFEASIBLE, directions, timings=clock.timings())
    found: list[tuple[Direction, PlanResult]] = []
    refusals: list[Why] = []
    for direction in directions:
        outcome = _escape_along(request, direction.d, target_kappa, options, clock)
        if isinstance(outcome, Why):
            refusals.append(outcome)
        else:
            found.append((direction, outcome))
    verified = [(dr, r) for dr, r in found if r.ok]
    if not found:
        first = refusals[0]
        extra = f" (and {len(refusals) - 1} other direction{'s' if len(refusals) > 2 else ''})" \
            if len(refusals) > 1 else ""
        return PlanResult(request, Status.INFEASIBLE, first.within(suffix=extra), timings=clock.timings())
    direction, best = min(verified or found, key=lambda item: item[1].duration)
    tried = len(directions)
    along = (f"along {direction.words}" if tried == 1 else
             f"along {direction.words}, the fastest of {tried} directions tried")
    return _with_escape_check(best, request, target_kappa, start_kappa, along)


def _escape_along(request: ExitRequest, d: np.ndarray, target_kappa: float, options: PlanOptions,
                  clock: Stopwatch) -> PlanResult | Why:
    """The escape along the line ``x_s + Λ d``: probes with ``Λ`` doubled from
    :data:`FIRST_REACH`, then the exit to the first configuration with ``κ ≤ κ*`` on the
    probe's motion; or why the line does not escape."""
    robot = request.robot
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
            return plan_motion(request.with_goal(robot.fk(found), probe.branch), options, clock)
        reach *= 2.0
    direction = np.round(d, 4).tolist()
    if last is not None and not last.ok:
        return Why(Reason.ESCAPE_PROBE_FAILED, {"direction": direction, "target": target_kappa, "cause": last.why})
    return Why(Reason.ESCAPE_NOT_REACHED, {"direction": direction, "target": target_kappa, "reach": reach})


def _first_escaped(result: PlanResult, kappa: float) -> np.ndarray | None:
    """The configuration of the first sample of ``result``'s motion with ``κ ≤ kappa`` in its
    last phase (after any self-motion), or ``None``."""
    samples = result.joint_reference(PROBE_SAMPLES)
    robot = result.request.robot
    last_start = max((start for start, _ in result.timeline.in_time_order()), default=0.0)
    candidates = [i for i, t in enumerate(samples["t"]) if t >= last_start and t > 0]

    def escaped(i: int) -> bool:
        return robot.condition_number(samples["q"][i]) <= kappa

    # every PROBE_STRIDE-th sample first, then the samples before the first coarse one that escaped
    coarse = candidates[PROBE_STRIDE - 1::PROBE_STRIDE] + candidates[-1:]
    hit = next((k for k, i in enumerate(coarse) if escaped(i)), None)
    if hit is None:
        return None
    low = coarse[hit - 1] + 1 if hit > 0 else candidates[0]
    first = next(i for i in range(low, coarse[hit] + 1) if i in candidates and (i == coarse[hit] or escaped(i)))
    return samples["q"][first]


def _with_escape_check(result: PlanResult, original: ExitRequest, target: float, start_kappa: float,
                       along: str) -> PlanResult:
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
    why = (result.why.within(prefix=f"escape from κ = {start_kappa:.3g} to κ = {end:.3g} (≤ {target:g}) {along}: ")
           if check.passed else Why(Reason.VERIFICATION_FAILED, {"check": check.describe(), "hint": ""}))
    return replace(result, request=original, status=status, why=why, verification=verification)
