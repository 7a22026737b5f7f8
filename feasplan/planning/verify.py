"""Stage 4: verify a plan by simulating the paper's controller on it.

The plan is *verified* only if, in a simulation of the open-loop SVD law (Theorem 4.1; or
the closed loop of Section 5) on ``ξ(t) = ξ(σ(t))`` from the start configuration:

- the task error stays within ``tolerance × path size`` (:data:`VERIFY_TOLERANCE`);
- the joint velocities stay within their limits (:data:`~.retime.LIMIT_SLACK`);
- the joint velocity is continuous at the singular end (:data:`CONTINUITY_RTOL`);
- an approach ends at ``q_s`` (:data:`ARRIVAL_TOLERANCE`);
- the simulated joints follow the exported joint reference (:data:`JOINT_REFERENCE_TOLERANCE`).

With an initial joint error the final task error is checked instead of the maximum.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..analysis import Singularity
from ..control import ClosedLoop, OpenLoop
from ..errors import InvalidInput
from ..robots.robot import Robot
from ..simulate import SimulationResult, simulate
from ..trajectory import Path, Trajectory
from .retime import LIMIT_SLACK

__all__ = ["Verification", "verify_trajectory", "VERIFY_TOLERANCE", "CONTINUITY_RTOL",
           "ARRIVAL_TOLERANCE", "JOINT_REFERENCE_TOLERANCE", "VERIFY_SAMPLES"]

VERIFY_TOLERANCE = 1e-6
"""Default task-error tolerance of the verification, relative to the path size."""

CONTINUITY_RTOL = 1e-4
"""Max jump of the joint velocity at the singular end, relative to the largest speed limit."""

VERIFY_SAMPLES = 301
"""Evenly spaced samples of a verifying simulation with a smooth time law (plus 30 graded
at each end; planned toppra time laws are sampled at the integration nodes); the joint
limits are also checked densely on the plan itself (stage 3)."""

JOINT_REFERENCE_TOLERANCE = 1e-5
"""Max ``‖q_sim(t) − q_plan(σ(t))‖`` [rad] between the simulated motion and the exported joint
reference (near the fold a task error ε is a joint error ~√ε, hence not 1e-9)."""

ARRIVAL_TOLERANCE = 1e-6
"""An approach must end within this distance of ``q_s`` [rad]."""



@dataclass(frozen=True)
class Verification:
    """Stage 4: the simulated controller against the plan.

    Attributes:
        passed: every check below holds.
        checks: name → (passed, value, allowed) for each check.
        simulation: the simulated motion.
        message: the first failed check, or ``"verified"``.
    """

    passed: bool
    checks: dict[str, tuple[bool, float, float]]
    simulation: SimulationResult | None
    message: str

    @classmethod
    def from_checks(cls, checks: dict[str, tuple[bool, float, float]],
                    sim: SimulationResult) -> Verification:
        """The verdict of ``checks`` (name → (passed, value, allowed)) on ``sim``."""
        failed = [k for k, (p, _, _) in checks.items() if not p]
        if not failed:
            return cls(True, checks, sim, "verified")
        k = failed[0]
        _, val, allowed = checks[k]
        msg = sim.message if k == "integration" else f"{k.replace('_', ' ')} {val:.6g} exceeds {allowed:.6g}"
        return cls(False, checks, sim, f"verification failed: {msg}")

    @property
    def failed_check(self) -> str | None:
        """The first check that failed, or ``None``."""
        return next((k for k, (p, _, _) in self.checks.items() if not p), None)

    def to_dict(self) -> dict[str, object]:
        sim = self.simulation
        return {
            "controller": sim.controller if sim else None,
            "passed": self.passed,
            "message": self.message,
            "max_task_error": sim.max_task_error if sim else None,
            "final_task_error": sim.final_task_error if sim else None,
            "max_joint_velocity_ratio": sim.max_velocity_ratio if sim else None,
            "velocity_jump_at_singular_end": self.checks.get("continuity", (None, None))[1],
            "checks": {k: {"passed": bool(p), "value": float(v), "allowed": float(a)}
                       for k, (p, v, a) in self.checks.items()},
        }



def verify_trajectory(robot: Robot, s: Singularity, traj: Trajectory, q0: np.ndarray,
                      velocity_limits: np.ndarray, branch: int, task: str, controller: str = "open_loop",
                      gains: Mapping[str, object] | None = None, initial_error: object | None = None,
                      tolerance: float = VERIFY_TOLERANCE, size: float = 1.0,
                      joint_path: Path | None = None) -> Verification:
    """Simulate ``controller`` on ``traj`` from ``q0`` and check the plan.

    Args:
        robot: the robot (chart centred at the singularity).
        s: the analysis at the singular configuration.
        traj: the planned ``ξ(t)``.
        q0: start configuration: ``q_s`` for an exit, ``q_start`` for an approach.
        velocity_limits: joint speed limits ``(n,)`` [rad/s].
        branch: the branch the plan leaves / arrives on.
        task: ``"exit"`` or ``"approach"`` (where the singular end is).
        controller: ``"open_loop"`` or ``"closed_loop"`` (with ``gains`` ``{k, c, T}``).
        initial_error: joint offset added to ``q0``.
        tolerance: task error tolerance relative to ``size`` (the path size).
        joint_path: the exported joint reference ``q(σ)``, compared with the simulation.
    """
    if controller == "open_loop":
        ctrl = OpenLoop(robot, branch)
    elif controller == "closed_loop":
        g = dict(gains or {})
        ctrl = ClosedLoop(robot, s.q, k=g.get("k", 10.0), c=float(g.get("c", 50.0)),
                          T=float(g.get("T", 0.2)), branch=branch,
                          end_time=traj.duration if task == "approach" else None)
    else:
        raise InvalidInput(f"verify.controller must be open_loop or closed_loop, got {controller!r}")
    T = traj.duration
    graded = np.geomspace(1e-6 * T, 0.05 * T, 30)
    t_eval = np.unique(np.concatenate([np.linspace(0, T, VERIFY_SAMPLES), graded, T - graded]))
    sim = simulate(robot, traj, ctrl, q0, initial_error=initial_error, t_eval=t_eval,
                   velocity_limits=velocity_limits, q_singular=s.q,
                   singular_end="start" if task == "exit" else "end")
    checks: dict[str, tuple[bool, float, float]] = {}
    tol = tolerance * max(size, 1e-12)
    checks["integration"] = (sim.success, float(sim.success), 1.0)
    checks["task_error"] = (sim.max_task_error <= tol, sim.max_task_error, tol)
    ratio = sim.max_velocity_ratio
    checks["joint_velocity"] = (ratio <= 1 + LIMIT_SLACK, ratio, 1 + LIMIT_SLACK)
    # continuity of q̇ at the singular end (t = 0 for an exit, t = T for an approach)
    jump_allowed = CONTINUITY_RTOL * float(np.max(velocity_limits))
    if task == "exit":
        jump = sim.velocity_jump_at_start
    else:
        jump = sim.velocity_jump_at_end
        arrival = float(np.linalg.norm(sim.q[-1] - s.q))
        checks["arrival"] = (arrival <= ARRIVAL_TOLERANCE, arrival, ARRIVAL_TOLERANCE)
    checks["continuity"] = (bool(jump <= jump_allowed), jump, jump_allowed)
    if joint_path is not None and initial_error is None and sim.t.size:
        law = traj.time_law.evaluate_many(sim.t)
        gap = float(np.max(np.linalg.norm(sim.q - joint_path.evaluate_many(law[:, 0])[0], axis=1)))
        checks["joint_reference"] = (gap <= JOINT_REFERENCE_TOLERANCE, gap, JOINT_REFERENCE_TOLERANCE)
    if initial_error is not None:
        checks.pop("task_error")  # an initial error is not tracked away by the open loop
        checks["final_task_error"] = (sim.final_task_error <= max(tol, 1e-6), sim.final_task_error,
                                      max(tol, 1e-6))
    return Verification.from_checks(checks, sim)
