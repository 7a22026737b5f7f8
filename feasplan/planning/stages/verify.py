r"""Stage 4: verify a plan by simulating the paper's control law on it — for every task.

The reference ``ξ(t)`` (a planned exit or approach, or a track's prescribed trajectory) is
followed by the law the request names — the open loop of Theorem 4.1 or the closed loop
of Section 5 (:func:`controller_for`) — integrated from the request's start (plus its
``initial_error``), and the motion is measured (docs/method.md §8). The plan is verified
when every :class:`~feasplan.checks.Check` passes:

=================  =========================================================================
``integration``    the simulation reached ``t = T`` (value: the time reached [s])
``task_error``     ``max_t ‖ξ(t) − f(q(t))‖ ≤ tolerance × path size``
``final_task_error`` instead of ``task_error`` with an initial error: the error at ``T``
``joint_velocity`` ``max |q̇_i|/v_i ≤ 1 + LIMIT_SLACK`` (when a speed limit is given)
``continuity``     the jump of ``q̇`` at the singular end ``≤ CONTINUITY_RTOL·max v_i``
``joint_position`` the simulated joints within their position limits, to
                   :data:`POSITION_SLACK` (robots or requests with finite limits)
``arrival``        an approach ends within :data:`ARRIVAL_TOLERANCE` of ``q_s`` [rad]
``joint_reference`` the simulated joints follow the exported joint path within
                   :data:`JOINT_REFERENCE_TOLERANCE` [rad] (planned paths, no initial error)
``self_motion_pose`` (plans with phases) the pose held during every self-motion, within
                   the task-error tolerance
``at_rest_between_phases`` (plans with phases) ``‖q̇‖`` where one phase hands over to the
                   next, within ``CONTINUITY_RTOL·max v_i``
``joint_acceleration`` the exported ``q̈`` (of the planned path; of a track, the simulated
                   motion's), sampled at ``CHECK_RATE``, within ``1 + LIMIT_SLACK`` of the
                   acceleration limits
``joint_jerk``     (with jerk limits) its finite-difference jerk within the jerk limits
=================  =========================================================================

The law follows the phases (:func:`controller_for`): the task-space law in a track, an
exit or an approach; joint-space tracking of the planned joint path during a self-motion
(:class:`~feasplan.control.JointTracking`), whose pose the task law cannot see.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...analysis.svd import NEAR_SINGULAR_RTOL, ON_SINGULAR_SET_RTOL, sigma_ratio
from ...checks import LIMIT_SLACK, Check
from ...control import ClosedLoop, Controller, JointTracking, OpenLoop, PhasedController
from ...reasons import Reason, Why
from ...request.base import Request
from ...request.settings import Law
from ...request.tasks import ApproachRequest
from ...robots.robot import Robot
from ...simulation.simulator import SimulationResult, simulate
from ...trajectory.paths import Path
from ...trajectory.samples import CHECK_RATE, planned_samples, sample_times, simulated_samples
from ...util.arrays import fmt_vec
from ..options import DEFAULT_OPTIONS, PlanOptions
from ..timeline import Phase, PhaseKind, Timeline

__all__ = ["Verification", "verify", "controller_for", "task_unit", "CONTINUITY_RTOL",
           "ARRIVAL_TOLERANCE", "JOINT_REFERENCE_TOLERANCE", "VERIFY_SAMPLES", "POSITION_SLACK"]

CONTINUITY_RTOL = 1e-4
"""Max jump of the joint velocity at the singular end, relative to the largest speed limit
(to the largest simulated joint speed when there is no limit)."""

VERIFY_SAMPLES = 301
"""Evenly spaced output times of a verifying simulation with a smooth time law (plus 30
graded at each end); planned (toppra, ruckig) time laws are reported at the integration
nodes instead. The joint limits are also checked densely on the plan itself (stage 3)."""

JOINT_REFERENCE_TOLERANCE = 1e-5
"""Max ``‖q_sim(t) − q_plan(σ(t))‖`` [rad] between the simulated motion and the exported joint
reference (near the fold a task error ε is a joint error ~√(ε/|a|), hence not 1e−9)."""


POSITION_SLACK = 1e-6
"""How far [rad] or [m] a simulated joint may pass its position limit (``joint_position``)."""

ARRIVAL_TOLERANCE = 1e-6
"""An approach must end within this distance of ``q_s`` [rad]."""


OPEN_LOOP_HINT = " (the open loop keeps an initial error; closed_loop removes it)"
"""Added to a failed final-task-error check of the open loop."""


def task_unit(robot: Robot) -> str:
    """The unit of the task error: ``"m"``, ``"rad"``, or ``"m or rad"`` for poses."""
    units = sorted({name.rsplit("[", 1)[-1].rstrip("]") for name in robot.task_names if "[" in name})
    return " or ".join(units)


@dataclass(frozen=True)
class Verification:
    """Stage 4: the simulated control law against the plan.

    Attributes:
        checks: every :class:`~feasplan.checks.Check`, in the order of the module table.
        simulation: the simulated motion.
    """

    checks: tuple[Check, ...]
    simulation: SimulationResult

    @property
    def passed(self) -> bool:
        """Every check passed."""
        return all(c.passed for c in self.checks)

    @property
    def failed_check(self) -> Check | None:
        """The first check that failed, or ``None``."""
        return next((c for c in self.checks if not c.passed), None)

    def check(self, name: str) -> Check:
        """The check called ``name`` (KeyError if it was not made)."""
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(f"no check {name!r}; made: {', '.join(c.name for c in self.checks)}")

    @property
    def why(self) -> Why:
        """``verified``, or ``verification_failed`` with the first failed check (and, for an
        open loop that keeps an initial error, :data:`OPEN_LOOP_HINT`)."""
        failed = self.failed_check
        if failed is None:
            return Why(Reason.VERIFIED)
        hint = OPEN_LOOP_HINT if (failed.name == "final_task_error"
                                  and self.simulation.controller == Law.OPEN_LOOP.value) else ""
        return Why(Reason.VERIFICATION_FAILED, {"check": failed.describe(), "hint": hint, "name": failed.name})

    @property
    def message(self) -> str:
        """``"verified"``, or ``"verification failed: <the first failed check>"``."""
        return self.why.message

    def to_dict(self) -> dict[str, object]:
        """JSON-ready figures and every check."""
        sim = self.simulation
        jump = next((c.value for c in self.checks if c.name == "continuity"), None)
        return {
            "controller": sim.controller,
            "passed": self.passed,
            "message": self.message,
            "max_task_error": sim.max_task_error,
            "final_task_error": sim.final_task_error,
            "max_joint_velocity_ratio": sim.max_velocity_ratio,
            "velocity_jump_at_singular_end": jump,
            "checks": {c.name: c.to_dict() for c in self.checks},
        }


def controller_for(request: Request, piece: Phase, start: float, duration: float,
                   reverse: bool, joint_path: Path | None = None) -> Controller:
    """The task-space law that verifies a task-law phase of ``request``.

    The closed loop's degenerate gain ``k_n`` grows from the phase's singular end: from its
    start when the motion leaves the singularity, towards its arrival for an approach
    (docs/method.md §4); ``K(t)`` is built on ``U`` at the phase's singular configuration.

    Args:
        request: the request (its verification settings).
        piece: the phase, in path order.
        start: when the phase starts in path order (forward time) [s].
        duration: of the whole motion [s].
        reverse: the motion runs backwards (an approach).
        joint_path: the plan's ``q(s)`` in the trajectory's parameter: the kernel velocity of
            a phase that leaves several lost directions (``piece.corank ≥ 2``).
    """
    v = request.verify
    branch = piece.branch if piece.branch is not None else 1
    if v.controller is Law.OPEN_LOOP:
        kernel = joint_path if piece.corank >= 2 or request.robot.n_task < request.robot.n_joints else None
        return OpenLoop(request.robot, branch, along_singular_set=piece.along_singular_set,
                        start_velocity=piece.start_velocity, kernel_path=kernel)
    g = v.effective_gains
    planned = piece.kind is not PhaseKind.TRACK  # at rest at its singular end
    if reverse:
        return ClosedLoop(request.robot, piece.q_singular, k=request.gains_k, c=g.c, T=g.T, branch=branch,
                          end_time=duration - start, planned=planned)
    return ClosedLoop(request.robot, piece.q_singular, k=request.gains_k, c=g.c, T=g.T, branch=branch,
                      start_time=start, planned=planned)


def _law(request: Request, timeline: Timeline) -> Controller:
    """The controller of the whole motion: the task law in task-law phases, joint tracking
    of the planned joint path in self-motions (gain 0 in open loop, the largest ``k_i`` in
    closed loop)."""
    T = timeline.duration
    laws: list[Controller] = []
    for start, piece in zip(timeline.piece_starts(), timeline.pieces):
        if piece.kind.task_law:
            laws.append(controller_for(request, piece, float(start), T, timeline.reverse, timeline.joint_path))
        else:
            k = float(np.max(request.gains_k)) if request.verify.controller is Law.CLOSED_LOOP else 0.0
            laws.append(JointTracking(request.robot, timeline.joint_path, k))
    return laws[0] if len(laws) == 1 else PhasedController(laws)


def _output_times(T: float) -> np.ndarray:
    graded = np.geomspace(1e-6 * T, 0.05 * T, 30)
    return np.unique(np.concatenate([np.linspace(0, T, VERIFY_SAMPLES), graded, T - graded]))


def verify(request: Request, timeline: Timeline, *, path_size: float,
           options: PlanOptions = DEFAULT_OPTIONS) -> Verification:
    """Simulate the request's control law on the plan's trajectory and check the motion.

    Args:
        request: what was planned (robot, start, limits, verification settings).
        timeline: the plan's phases (a track: its prescribed trajectory, one phase).
        path_size: ``max ‖ξ − ξ(0)‖`` over the path: the scale of the task-error tolerance.
        options: whether the law's compiled stepper may take the regular interior.

    Returns:
        The :class:`Verification`.
    """
    robot, v = request.robot, request.verify
    approach = isinstance(request, ApproachRequest)
    trajectory, joint_path = timeline.trajectory, timeline.joint_path
    T = trajectory.duration
    limits = request.limits.velocity
    contacts = timeline.singular_contacts()
    sim = simulate(robot, trajectory, _law(request, timeline), request.start, initial_error=v.initial_error,
                   samples=_output_times(T), velocity_limits=limits, q_singular=request.q_singular,
                   contacts=contacts, compiled=options.compiled_verification)
    unit = task_unit(robot)
    tol = v.tolerance * max(path_size, 1e-12)
    t_reached = float(sim.t[-1]) if sim.t.size else 0.0
    sigma = abs(sim.sigma_n[-1]) if sim.sigma_n.size else float("nan")
    stopped = (f"the simulation stopped at t = {t_reached:.4g} s of {T:.4g} s (|σ_n| = {sigma:.3g}): the "
               f"reference runs into a singularity or out of the workspace ({sim.message})")
    checks = [Check("integration", t_reached, T, "s", sim.success, "" if sim.success else stopped)]
    if v.initial_error is None:
        checks.append(_where_the_error_grows(robot, sim, Check.at_most("task_error", sim.max_task_error, tol, unit)))
    else:  # the open loop keeps an initial error: only its end is judged
        checks.append(Check.at_most("final_task_error", sim.final_task_error, tol, unit))
    position = _position_check(request, sim)
    if position is not None:
        checks.append(position)
    if limits is not None:
        worst = int(np.argmax(sim.max_joint_speed / limits)) if sim.t.size else 0
        checks.append(Check.at_most("joint_velocity", sim.max_velocity_ratio, 1 + LIMIT_SLACK, "×limit",
                                    f"joint {robot.joint_names[worst]}"))
    scale = float(np.max(limits)) if limits is not None else float(np.max(sim.max_joint_speed, initial=0.0))
    probed = dict(sim.velocity_jumps)
    jumps = [sim.velocity_jump_at_start if c.t == 0.0 else sim.velocity_jump_at_end if c.t == T
             else probed.get(c.t, np.nan) for c in contacts]
    checks.append(Check.at_most("continuity", max(jumps), CONTINUITY_RTOL * max(scale, 1e-12), "rad/s"))
    if len(timeline.pieces) > 1:
        checks.extend(_phase_checks(timeline, sim, request, tol, unit, CONTINUITY_RTOL * max(scale, 1e-12)))
    if approach:
        arrival_gap = float(np.linalg.norm(sim.q[-1] - request.q_singular))
        checks.append(Check.at_most("arrival", arrival_gap, ARRIVAL_TOLERANCE, "rad"))
    if joint_path is not None:
        times = sample_times(trajectory.duration, CHECK_RATE)
        checks.extend(_exported_checks(request, planned_samples(trajectory, joint_path, times,
                                                                 request.robot.joint_names)))
    elif sim.t.size > 1 and sim.success:  # a track exports its simulated motion: check that
        times = sample_times(float(sim.t[-1] - sim.t[0]), CHECK_RATE) + sim.t[0]
        checks.extend(_exported_checks(request, simulated_samples(sim.t, sim.q, sim.qd, times, trajectory,
                                                                   request.robot.joint_names)))
    if joint_path is not None and v.initial_error is None and sim.t.size:
        checks.append(_joint_reference_check(request, timeline, trajectory, joint_path, sim))
    return Verification(tuple(checks), sim)


def _position_check(request: Request, sim: SimulationResult) -> Check | None:
    """``joint_position``: how far [rad] the simulated joints go beyond the request's position
    limits (``None`` when every joint is unbounded), allowed :data:`POSITION_SLACK`; a track
    is checked like a plan (its stated limits used to be ignored)."""
    lower, upper = request.limits.position_lower, request.limits.position_upper
    if not sim.t.size or not (np.isfinite(lower).any() or np.isfinite(upper).any()):
        return None
    over = np.maximum(np.max(lower - sim.q, axis=0), np.max(sim.q - upper, axis=0))  # (n,)
    worst = int(np.argmax(over))
    return Check.at_most("joint_position", max(float(over[worst]), 0.0), POSITION_SLACK, "rad",
                         f"joint {request.robot.joint_names[worst]}")


def _where_the_error_grows(robot: Robot, sim: SimulationResult, check: Check) -> Check:
    """A failed task-error check, with where the error first exceeds its bound when the arm is
    at a singular configuration there (``σ_n/σ₁ < ON_SINGULAR_SET_RTOL``): the reference runs into the
    singular set or out of the workspace, and no joint velocity follows it."""
    if check.passed or not sim.t.size:
        return check
    k = int(np.argmax(sim.task_error > check.bound))
    ratio = sigma_ratio(robot.jacobian(sim.q[k]))
    if ratio >= ON_SINGULAR_SET_RTOL:
        return check
    unit = f" {check.unit}" if check.unit else ""
    return replace(check, note=f"task error {check.value:.3g}{unit} exceeds the allowed {check.bound:.3g}{unit}; "
                               f"it grows from t = {sim.t[k]:.4g} s, where the arm is at a singular configuration "
                               f"(q = {fmt_vec(sim.q[k])}, σ_n/σ₁ = {ratio:.1g}): the reference runs into a "
                               f"singularity or out of the workspace there")


def _joint_reference_check(request: Request, timeline: Timeline, trajectory, joint_path,
                           sim: SimulationResult) -> Check:
    """``max ‖q_sim(t) − q_plan(σ(t))‖`` over the samples clear of the singularity
    (``|σ_n|/σ₁ ≥ NEAR_SINGULAR_RTOL``, σ₁ at ``q_s``) and every self-motion sample.

    Nearer the singularity the task fixes the joints only to ``ε/σ_n`` along ``v_n``.
    Measured: a jerk-limited 2R exit from the fold integrated with adaptive steps differed by
    1.6e−5 rad where ``σ_n/σ₁ = 7e−5``, both motions on the task to 1e−9, and by 1e−7 once
    ``σ_n/σ₁ > 1e−2`` (with fixed steps on ruckig's phase boundaries: 1.6e−11).
    The singular end itself is the ``continuity`` check's; a motion on another branch
    differs by radians away from it. Self-motion samples are always compared (their joints
    are tracked, not solved for), and so are those of a phase along the singular set (the
    plan and the law both take ``z = 0`` there)."""
    law = trajectory.time_law.evaluate_many(sim.t)
    gap = np.linalg.norm(sim.q - joint_path.evaluate_many(law[:, 0])[0], axis=1)
    sigma_1 = float(request.analysis.singular_values[0])
    compared = np.abs(sim.sigma_n) >= NEAR_SINGULAR_RTOL * sigma_1
    for start, phase in timeline.in_time_order():
        if phase.kind is PhaseKind.SELF_MOTION or phase.along_singular_set or phase.corank >= 2:
            # joints tracked, z = 0 all along, or the kernel velocity taken from the plan
            compared |= (sim.t >= start) & (sim.t <= start + phase.duration)
    value = float(np.max(gap[compared])) if compared.any() else 0.0
    return Check.at_most("joint_reference", value, JOINT_REFERENCE_TOLERANCE, "rad")


def _exported_checks(request: Request, samples) -> list[Check]:
    """The exported motion (``samples`` at :data:`~feasplan.trajectory.samples.CHECK_RATE`: the
    plan's, or a track's simulated one): its ``q̈`` within the acceleration limits and, with
    jerk limits, its finite-difference jerk within them."""
    limits = request.limits
    times = samples.t
    out = [Check.at_most("joint_acceleration", float(np.max(np.abs(samples.qdd) / limits.acceleration)),
                         1 + LIMIT_SLACK, "×limit")]
    if limits.jerk is not None and times.size > 1:
        jerk = np.diff(samples.qdd, axis=0) / np.diff(times)[:, None]
        out.append(Check.at_most("joint_jerk", float(np.max(np.abs(jerk) / limits.jerk)), 1 + LIMIT_SLACK, "×limit"))
    return out


def _phase_checks(timeline: Timeline, sim: SimulationResult, request: Request, tol: float, unit: str,
                  rest_bound: float) -> list[Check]:
    """A multi-phase plan: the pose held during every self-motion, at rest between phases."""
    out = []
    drift, rest = 0.0, 0.0
    for start, phase in timeline.in_time_order():
        inside = (sim.t >= start) & (sim.t <= start + phase.duration)
        if phase.kind is PhaseKind.SELF_MOTION and inside.any():
            x_s = phase.task_path.evaluate(0.0)[0]  # the pose it holds
            drift = max(drift, float(np.max(np.linalg.norm(sim.x[inside] - x_s, axis=1))))
        if start > 0.0 and sim.t.size:
            k = int(np.argmin(np.abs(sim.t - start)))
            rest = max(rest, float(np.linalg.norm(sim.qd[k])))
    out.append(Check.at_most("self_motion_pose", drift, tol, unit))
    out.append(Check.at_most("at_rest_between_phases", rest, rest_bound, "rad/s"))
    return out
