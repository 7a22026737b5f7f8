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
``arrival``        an approach ends within :data:`ARRIVAL_TOLERANCE` of ``q_s`` [rad]
``joint_reference`` the simulated joints follow the exported joint path within
                   :data:`JOINT_REFERENCE_TOLERANCE` [rad] (planned paths, no initial error)
=================  =========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import LIMIT_SLACK, Check
from ..control import ClosedLoop, Controller, OpenLoop
from ..request import ApproachRequest, Law, Request
from ..robots.robot import Robot
from ..simulate import SimulationResult, simulate
from ..trajectory import Path, Trajectory

__all__ = ["Verification", "verify", "controller_for", "task_unit", "CONTINUITY_RTOL",
           "ARRIVAL_TOLERANCE", "JOINT_REFERENCE_TOLERANCE", "VERIFY_SAMPLES"]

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
    def message(self) -> str:
        """``"verified"``, or ``"verification failed: <the first failed check>"``."""
        failed = self.failed_check
        if failed is None:
            return "verified"
        hint = OPEN_LOOP_HINT if (failed.name == "final_task_error"
                                  and self.simulation.controller == Law.OPEN_LOOP.value) else ""
        return f"verification failed: {failed.describe()}{hint}"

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


def controller_for(request: Request, branch: int, duration: float) -> Controller:
    """The control law that verifies ``request`` on ``branch``.

    The closed loop's degenerate gain ``k_n`` grows from the singular end: from ``t = 0``
    for a track or an exit, towards ``t = duration`` for an approach (docs/method.md §4).
    """
    v = request.verify
    if v.controller is Law.OPEN_LOOP:
        return OpenLoop(request.robot, branch)
    g = v.effective_gains
    end = duration if isinstance(request, ApproachRequest) else None
    return ClosedLoop(request.robot, request.q_singular, k=request.gains_k, c=g.c, T=g.T,
                      branch=branch, end_time=end)


def _output_times(T: float) -> np.ndarray:
    graded = np.geomspace(1e-6 * T, 0.05 * T, 30)
    return np.unique(np.concatenate([np.linspace(0, T, VERIFY_SAMPLES), graded, T - graded]))


def verify(request: Request, trajectory: Trajectory, branch: int, *, path_size: float,
           joint_path: Path | None = None) -> Verification:
    """Simulate the request's control law on ``trajectory`` and check the motion.

    Args:
        request: what was planned (robot, start, limits, verification settings).
        trajectory: the reference ``ξ(t)``: the plan, or a track's prescribed trajectory.
        branch: the branch the motion leaves (or, for an approach, arrives) on.
        path_size: ``max ‖ξ − ξ(0)‖`` over the path: the scale of the task-error tolerance.
        joint_path: the exported joint reference ``q(σ)`` of a plan, compared with the
            simulation (``None`` for a track).

    Returns:
        The :class:`Verification`.
    """
    robot, v = request.robot, request.verify
    approach = isinstance(request, ApproachRequest)
    T = trajectory.duration
    limits = request.limits.velocity
    sim = simulate(robot, trajectory, controller_for(request, branch, T), request.start,
                   initial_error=v.initial_error, t_eval=_output_times(T), velocity_limits=limits,
                   q_singular=request.q_singular, singular_end="end" if approach else "start")
    unit = task_unit(robot)
    tol = v.tolerance * max(path_size, 1e-12)
    t_reached = float(sim.t[-1]) if sim.t.size else 0.0
    sigma = abs(sim.sigma_n[-1]) if sim.sigma_n.size else float("nan")
    stopped = (f"the simulation stopped at t = {t_reached:.4g} s of {T:.4g} s (|σ_n| = {sigma:.3g}): the "
               f"reference runs into a singularity or out of the workspace ({sim.message})")
    checks = [Check("integration", t_reached, T, "s", sim.success, "" if sim.success else stopped)]
    if v.initial_error is None:
        checks.append(Check.at_most("task_error", sim.max_task_error, tol, unit))
    else:  # the open loop keeps an initial error: only its end is judged
        checks.append(Check.at_most("final_task_error", sim.final_task_error, tol, unit))
    if limits is not None:
        checks.append(Check.at_most("joint_velocity", sim.max_velocity_ratio, 1 + LIMIT_SLACK, "×limit"))
    scale = float(np.max(limits)) if limits is not None else float(np.max(sim.max_joint_speed, initial=0.0))
    jump = sim.velocity_jump_at_end if approach else sim.velocity_jump_at_start
    checks.append(Check.at_most("continuity", jump, CONTINUITY_RTOL * max(scale, 1e-12), "rad/s"))
    if approach:
        arrival = float(np.linalg.norm(sim.q[-1] - request.q_singular))
        checks.append(Check.at_most("arrival", arrival, ARRIVAL_TOLERANCE, "rad"))
    if joint_path is not None and v.initial_error is None and sim.t.size:
        law = trajectory.time_law.evaluate_many(sim.t)
        gap = float(np.max(np.linalg.norm(sim.q - joint_path.evaluate_many(law[:, 0])[0], axis=1)))
        checks.append(Check.at_most("joint_reference", gap, JOINT_REFERENCE_TOLERANCE, "rad"))
    return Verification(tuple(checks), sim)
