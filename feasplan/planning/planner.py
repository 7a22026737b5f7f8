r"""The planner: one entry point, :func:`plan`, for every request.

- a **track** (:mod:`.track`) enters at stage 4: its trajectory is given;
- an **exit** or an **approach** (:mod:`.motion`) runs the four stages (path, lift,
  retime, verify) on each branch, through the self-motion or the nearest singular
  configuration where the direct plan is refused;
- an **escape** (:mod:`.strategies.escape`) probes exits along the escape direction.

:func:`plan_exit`, :func:`plan_approach` and :func:`plan_track` build the request from
plain arguments and plan it.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..request.base import Request
from ..request.defaults import DEFAULT_TOLERANCE
from ..request.settings import Gains, VerifySettings, limits_from
from ..request.tasks import ApproachRequest, ExitRequest, TrackRequest
from ..robots.robot import Robot
from ..trajectory.reference import Trajectory
from ..util.stopwatch import Stopwatch
from .motion import plan_motion
from .options import DEFAULT_OPTIONS, PlanOptions
from .result import PlanResult
from .strategies.escape import plan_escape
from .track import plan_track_request

__all__ = ["plan", "plan_exit", "plan_approach", "plan_track"]


def plan(request: Request, options: PlanOptions = DEFAULT_OPTIONS) -> PlanResult:
    """Plan and verify ``request``.

    Args:
        request: a :class:`~feasplan.request.tasks.TrackRequest`,
            :class:`~feasplan.request.tasks.ExitRequest` or
            :class:`~feasplan.request.tasks.ApproachRequest` (validated when it was built).
        options: the fast paths to use (:class:`~feasplan.planning.options.PlanOptions`;
            the results agree with the oracles to round-off).

    Returns:
        A :class:`~feasplan.planning.result.PlanResult` with status ``ok`` (planned and
        verified), ``infeasible`` (the reason in the paper's terms, and what to try next) or
        ``failed``; never an exception for an expected outcome. ``result.reason`` is the
        outcome's code.
    """
    clock = Stopwatch()
    if isinstance(request, TrackRequest):
        result = plan_track_request(request, options, clock)
    elif isinstance(request, ExitRequest) and request.escape is not None:
        result = plan_escape(request, options, clock)
    elif isinstance(request, (ExitRequest, ApproachRequest)):
        result = plan_motion(request, options, clock)
    else:
        raise TypeError(f"plan() needs a TrackRequest, ExitRequest or ApproachRequest, got {type(request).__name__}")
    note = _what_the_lock_costs(request)
    return result.within(suffix=note) if note else result


def _what_the_lock_costs(request: Request) -> str:
    """For a robot with locked joints at a singular start: ``""``, or — when the arm with every
    joint is regular there — what the lock costs and how to unlock."""
    robot = request.robot
    if not robot.params.get("lock") or robot.spec is None or not request.analysis.is_singular:
        return ""
    from ..analysis.svd import RANK_RTOL
    from ..robots import make_robot

    full = make_robot({k: v for k, v in robot.spec.items() if k != "lock"})
    _, q = robot.every_joint(request.q_singular)
    s = np.linalg.svd(full.jacobian(q), compute_uv=False)
    if s[-1] <= RANK_RTOL * s[0]:
        return ""
    locked = ", ".join(robot.params["lock"])
    return (f" (note: the lock of {locked} makes this arm singular here, σ_min = {request.analysis.sigma_min:.2g}; "
            f"the arm with all {full.n_joints} joints is not, σ_min = {s[-1]:.3g}: drop lock to plan with every "
            "joint)")


# -- conveniences --------------------------------------------------------------------------

def _verify_settings(controller: str, gains: Mapping[str, object] | Gains | None, initial_error: object,
                     tolerance: float) -> VerifySettings:
    return VerifySettings(controller, initial_error, gains, tolerance)


def plan_exit(robot: Robot, q_singular: object, goal: object, *, path: object = "line",
              velocity: object = None, acceleration: object = None, jerk: object = None,
              branch: int | None = None, controller: str = "open_loop",
              gains: Mapping[str, object] | Gains | None = None, initial_error: object | None = None,
              tolerance: float = DEFAULT_TOLERANCE, name: str = "",
              options: PlanOptions = DEFAULT_OPTIONS) -> PlanResult:
    """Plan, retime and verify an exit from the singular configuration ``q_singular``.

    Builds an :class:`~feasplan.request.tasks.ExitRequest` and calls :func:`plan`.

    Args:
        robot: the robot (6-DOF charts are centred at ``q_singular``).
        q_singular: the singular configuration, shape ``(n,)`` [rad], or its name.
        goal: task-space goal ``x_g``, shape ``(m,)``.
        path: ``"line"``, ``"free"`` or ``{"waypoints": [[...], ...]}``.
        velocity: joint speed limits, shape ``(n,)`` or one number [rad/s] (default: the
            robot's, as a problem file without ``limits.joint_velocity``).
        acceleration: joint acceleration limits [rad/s²] (default: the robot's).
        jerk: joint jerk limits [rad/s³] (optional; selects the jerk-limited timing).
        branch: ``+1``/``−1`` (the root of eq. 7) or ``None`` for the shorter.
        controller: ``"open_loop"`` or ``"closed_loop"`` for the verification.
        gains: closed-loop gains ``{"k": …, "c": …, "T": …}`` (closed loop only).
        initial_error: joint offset added to the start in the verification [rad].
        tolerance: task-error tolerance relative to the path size.
        name: a label for reports.
        options: the fast paths to use (:class:`~feasplan.planning.options.PlanOptions`).

    Raises:
        NotSingular: ``q_singular`` is regular.
        InvalidInput: a bad value (the message names the field).
    """
    return plan(ExitRequest(robot=robot, q_singular=q_singular, goal=goal, path=path,
                            limits=limits_from(robot, velocity, acceleration, jerk, robot_velocity=True),
                            verify=_verify_settings(controller, gains, initial_error, tolerance),
                            branch=branch, name=name), options)


def plan_approach(robot: Robot, q_singular: object, q_start: object, *, path: object = "line",
                  velocity: object = None, acceleration: object = None, jerk: object = None,
                  branch: int | None = None, controller: str = "open_loop",
                  gains: Mapping[str, object] | Gains | None = None, initial_error: object | None = None,
                  tolerance: float = DEFAULT_TOLERANCE, name: str = "",
                  options: PlanOptions = DEFAULT_OPTIONS) -> PlanResult:
    """Plan, retime and verify an approach from the regular ``q_start`` into ``q_singular``.

    Same arguments as :func:`plan_exit`, with ``q_start`` (shape ``(n,)`` or a name) instead
    of the goal; the motion ends at rest exactly at ``q_singular``.
    """
    return plan(ApproachRequest(robot=robot, q_singular=q_singular, q_start=q_start, path=path,
                                limits=limits_from(robot, velocity, acceleration, jerk, robot_velocity=True),
                                verify=_verify_settings(controller, gains, initial_error, tolerance),
                                branch=branch, name=name), options)


def plan_track(robot: Robot, q_singular: object, trajectory: Trajectory, *, velocity: object = None,
               branch: int | None = None, controller: str = "open_loop",
               gains: Mapping[str, object] | Gains | None = None, initial_error: object | None = None,
               tolerance: float = DEFAULT_TOLERANCE, name: str = "",
               options: PlanOptions = DEFAULT_OPTIONS) -> PlanResult:
    """Check a prescribed trajectory against Section 3 and verify the control law on it.

    Builds a :class:`~feasplan.request.tasks.TrackRequest` and calls :func:`plan`.

    Args:
        robot: the robot.
        q_singular: where ``trajectory`` starts (singular), shape ``(n,)`` or a name.
        trajectory: ``ξ(t)`` (e.g. :func:`~feasplan.trajectory.paths.formula_trajectory`).
        velocity: joint speed limits [rad/s] to check the motion against (default: none).
        branch, controller, gains, initial_error, tolerance, name, options: as for :func:`plan_exit`.
    """
    return plan(TrackRequest(robot=robot, q_singular=q_singular, trajectory=trajectory,
                             limits=limits_from(robot, velocity),
                             verify=_verify_settings(controller, gains, initial_error, tolerance),
                             branch=branch, name=name), options)
