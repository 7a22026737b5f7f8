r"""What the plots show, as arrays: one :class:`FigureData` per plan, for any drawing library.

Both the PNG (:mod:`feasplan.report.png`, matplotlib) and the HTML report
(:mod:`feasplan.report.html`, plotly) draw from this, so they show the same things:

- the task path (the simulated ``x(t)`` and the reference ``ξ(t)``): planar robots in the
  plane, spatial ones in 3-D (the tip position), with the start, the goal, the waypoints and
  the singular pose marked;
- the tip orientation against time (spatial arms): the rotation vector of ``R0ᵀR(t)``
  [rad] relative to the orientation at the start;
- every joint's ``q``, ``q̇``, ``q̈`` (and the jerk when it is limited) of the plan sent to
  the robot, with the limits;
- ``σ_n(t)`` of the simulated motion and the condition number ``κ(t)`` of the geometric
  Jacobian;
- the task error ``‖x − ξ‖`` of the verifying simulation and, for approaches, the joint
  distance ``‖q(t) − q_singular‖``;
- the phases (self-motion, exit, approach) as time intervals;
- the arm's skeleton (:meth:`~feasplan.robots.Robot.skeleton_points`) at :data:`FRAMES`
  instants, for the animation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInput
from ..planning.result import PlanResult
from ..request.tasks import ApproachRequest, ExitRequest
from ..robots.rotations import rotation_to_rotvec

__all__ = ["FigureData", "figure_data", "FRAMES", "SAMPLES"]

SAMPLES = 400
"""Samples of the plan's motion drawn (evenly in time)."""

FRAMES = 60
"""Skeleton poses of the animation (evenly in time, both ends included)."""


@dataclass(frozen=True)
class FigureData:
    """Everything a figure of one plan draws (see the module docstring).

    Attributes:
        name, status, message: of the problem.
        task: ``"exit"``, ``"approach"`` or ``"track"``.
        spatial: the tip moves in 3-D (else the plane).
        joint_names, task_names: labels.
        t: plan times, shape ``(N,)`` [s]; q, qd, qdd, jerk: ``(N, n)`` [rad], [rad/s], …
        limits: ``{"velocity": (n,), "acceleration": (n,), "jerk": (n,) | None,
            "lower": (n,), "upper": (n,)}``.
        tip: the planned tip position, ``(N, 3)`` [m] (planar: ``z = 0``).
        orientation: the tip's rotation vector relative to the start, ``(N, 3)`` [rad], or ``None``.
        sim_t, task_error, sigma_n, kappa: the verifying simulation's times [s], ``‖x − ξ‖``,
            ``σ_n``, ``κ`` (each ``(M,)``).
        joint_distance: ``‖q(t) − q_singular‖`` [rad] of the simulation, approaches only.
        marks: named points of the task path, ``{"start": (3,), "goal": (3,),
            "singular pose": (3,), "waypoints": (K, 3)}`` (what applies).
        phases: ``(kind, start, end)`` [s].
        frames_t, skeletons: the animation: times ``(F,)`` and skeleton points ``(F, k, 3)`` [m].
    """

    name: str
    status: str
    message: str
    task: str
    spatial: bool
    joint_names: tuple[str, ...]
    task_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray
    limits: dict[str, np.ndarray | None]
    tip: np.ndarray
    orientation: np.ndarray | None
    sim_t: np.ndarray
    task_error: np.ndarray
    sigma_n: np.ndarray
    kappa: np.ndarray
    joint_distance: np.ndarray | None
    marks: dict[str, np.ndarray] = field(default_factory=dict)
    phases: tuple[tuple[str, float, float], ...] = ()
    frames_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    skeletons: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))


def _point(robot, q: np.ndarray) -> np.ndarray:
    if robot.tip is not None:
        return robot.tip_pose(q)[0]
    x = robot.fk(q)
    return np.array([x[0], x[1] if x.size > 1 else 0.0, 0.0])


def figure_data(result: PlanResult, samples: int = SAMPLES, frames: int = FRAMES) -> FigureData | None:
    """The :class:`FigureData` of ``result``, or ``None`` when there is nothing to draw (no
    trajectory: infeasible, invalid, or failed before timing)."""
    request = result.request
    robot = request.robot
    try:
        motion = result.joint_reference(samples)
    except InvalidInput:
        return None
    t, q, qd, qdd = motion["t"], motion["q"], motion["qd"], motion["qdd"]
    dt = np.gradient(t) if t.size > 1 else np.ones(1)
    jerk = np.gradient(qdd, axis=0) / dt[:, None] if t.size > 1 else np.zeros_like(qdd)
    lim = request.limits
    limits = {"velocity": lim.velocity, "acceleration": lim.acceleration, "jerk": lim.jerk,
              "lower": lim.position_lower, "upper": lim.position_upper}
    tip = np.array([_point(robot, qk) for qk in q])
    orientation = None
    if robot.tip is not None and robot.n_task == 6:
        R_start = robot.tip_pose(q[0])[1]
        orientation = np.array([rotation_to_rotvec(R_start.T @ robot.tip_pose(qk)[1]) for qk in q])
    ver = result.verification
    sim = ver.simulation if ver is not None else None
    if sim is not None and sim.t.size:
        sim_t, task_error, sigma_n = sim.t, sim.task_error, sim.sigma_n
        kappa = np.array([robot.condition_number(qk) for qk in sim.q])
        joint_distance = (np.linalg.norm(sim.q - request.q_singular, axis=1)
                          if isinstance(request, ApproachRequest) else None)
    else:
        sim_t = task_error = sigma_n = kappa = np.zeros(0)
        joint_distance = None
    marks: dict[str, np.ndarray] = {"start": tip[0], "singular pose": _point(robot, request.q_singular)}
    if isinstance(request, ExitRequest):
        marks["goal"] = tip[-1]
    elif isinstance(request, ApproachRequest):
        marks["goal"] = tip[-1]
    waypoints = getattr(getattr(request, "path", None), "waypoints", None)
    if waypoints is not None and np.asarray(waypoints).ndim == 2:
        w = np.asarray(waypoints, float)
        planar = robot.tip is None  # task (x, y[, φ]): the first two are the point
        marks["waypoints"] = np.column_stack([w[:, :2], np.zeros(len(w))]) if planar else w[:, :3]
    phases = tuple((str(p["kind"]), float(p["start"]), float(p["start"]) + float(p["duration"]))
                   for p in result.phases) if len(result.phases) > 1 else ()
    pick = np.unique(np.linspace(0, t.size - 1, min(frames, t.size)).round().astype(int))
    skeletons = np.array([robot.skeleton_points(q[k]) for k in pick])
    spatial = robot.tip is not None
    return FigureData(request.name, result.status.value, result.message, result.task.value, spatial,
                      tuple(robot.joint_names), tuple(robot.task_names), t, q, qd, qdd, jerk, limits, tip,
                      orientation, sim_t, task_error, sigma_n, kappa, joint_distance, marks, phases,
                      t[pick], skeletons)
