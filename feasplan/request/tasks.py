r"""Planning requests: what to plan, validated once, against the robot.

One request type per task, all planned by :func:`feasplan.plan`:

- :class:`TrackRequest` — follow a prescribed ``ξ(t)`` that starts at the singular pose
  (the paper's setting: is it feasible at ``t = 0`` (Section 3), and does the control law
  follow it?);
- :class:`ExitRequest` — leave ``q_singular`` for a task-space goal along a ``line``, a
  ``free`` path or through ``waypoints``, as fast as the joint limits allow;
- :class:`ApproachRequest` — arrive at ``q_singular``, at rest, from a regular ``q_start``.

A request is a frozen value: its constructor checks every value against the robot (the
lengths of vectors, the signs of limits and gains, that ``q_singular`` is singular, that
the trajectory starts at the singular pose …) and stores the normalised result, so an
invalid request cannot exist. Every message names the field as a problem file writes it
(``limits.joint_velocity``), the value and what is allowed, and the exception carries the
field path (``err.field``). Problem files (:mod:`feasplan.io.problem`) only map YAML onto
these constructors.

The shared part (robot, limits, verification, branch) is :class:`~feasplan.request.base.Request`;
the settings are in :mod:`.settings`, paths in :mod:`.path_spec`, goals in :mod:`.goals`.

The robot of a request is ``robot.centred_at(q_singular)``: for 6-DOF arms the orientation
part of goals, waypoints and trajectories is written in the chart centred at the singular
pose (docs/method.md §1), and ``f(q_singular)`` has orientation coordinates 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..analysis.singularity import analyze_in_chart
from ..analysis.start_state import StartKind
from ..errors import InvalidInput
from ..robots.limits import JointLimits
from ..robots.robot import Robot
from ..trajectory.paths import FormulaPath
from ..trajectory.reference import Trajectory
from ..util.arrays import as_scalar, entries, fmt_vec, short_repr
from ..util.values import set_fields
from .base import Request, checked_configuration, describe_configuration
from .goals import START_RTOL, EscapeGoal, GoalChart, goal_in_chart, is_escape_mapping
from .path_spec import PathSpec
from .pose_goals import check_configuration_in_chart
from .settings import PathKind, Task, VerifySettings, task_words

__all__ = ["TrackRequest", "ExitRequest", "ApproachRequest", "TRAJECTORY_CHECK_SAMPLES"]


TRAJECTORY_CHECK_SAMPLES = 201
"""Times in ``[0, duration]`` at which a track trajectory, its velocity and its acceleration
must be finite."""


@dataclass(frozen=True, eq=False, init=False)
class TrackRequest(Request):
    """Follow a prescribed task trajectory ``ξ(t)`` from ``q_singular``.

    Attributes:
        trajectory: ``ξ(t)`` on ``[0, duration]``; it must start at ``f(q_singular)`` and be
            finite with its first two time derivatives (e.g.
            :func:`~feasplan.trajectory.paths.formula_trajectory`).
    """

    task: ClassVar[Task] = Task.TRACK
    trajectory: Trajectory

    def __init__(self, *, robot: Robot, q_singular: object, trajectory: Trajectory, limits: JointLimits | None = None,
                 verify: VerifySettings | Mapping[str, object] | None = None, branch: int | None = None,
                 name: str = "") -> None:
        self._store_common(robot, q_singular, limits, verify, branch, name)
        traj, robot = trajectory, self.robot
        m = robot.n_task
        if isinstance(traj, Trajectory) and isinstance(traj.path, FormulaPath) and traj.dim != m:
            raise InvalidInput(f"trajectory.x: has {entries(traj.dim)}, needs {m}, got "
                               f"{short_repr(list(traj.path.formulas))}; allowed: a list of {m} formulas in t "
                               f"or numbers, one per task coordinate ({task_words(robot)})", field="trajectory.x")
        if not isinstance(traj, Trajectory) or traj.dim != m:
            raise InvalidInput(f"trajectory: must be a Trajectory with {robot.n_task} coordinates "
                               f"({task_words(robot)}), got {short_repr(traj)}", field="trajectory")
        formulas = traj.path.formulas if isinstance(traj.path, FormulaPath) else None
        ts = np.linspace(0.0, traj.duration, TRAJECTORY_CHECK_SAMPLES)
        with np.errstate(all="ignore"):
            samples = traj.sample_many(ts)
        for arr, what in zip(samples, ("value", "velocity", "acceleration")):
            bad = np.argwhere(~np.isfinite(arr))
            if bad.size:
                i, j = (int(v) for v in bad[0])
                got = f", got {formulas[j]!r}" if formulas else ""
                raise InvalidInput(f"trajectory.x[{j}]: its {what} is not finite at t = {ts[i]:.4g} s{got}; "
                                   "allowed: formulas finite, with their first two time derivatives, on "
                                   f"[0, duration] = [0, {traj.duration:g}] s", field=f"trajectory.x[{j}]")
        x0, f0 = samples[0][0], robot.fk(self.q_singular)
        if np.linalg.norm(x0 - f0) > START_RTOL * max(1.0, float(np.linalg.norm(f0))):
            raise InvalidInput(f"trajectory.x: starts at {fmt_vec(x0)} (t = 0), not at the singular pose "
                               f"f(q_singular) = {fmt_vec(f0)}; allowed: a trajectory that starts at "
                               "f(q_singular)", field="trajectory.x")
        set_fields(self, trajectory=traj)

    def _arguments(self) -> dict[str, object]:
        return {**super()._arguments(), "trajectory": self.trajectory}

    def _task_fields(self) -> dict[str, object]:
        path = self.trajectory.path
        traj: dict[str, object] = {}
        if isinstance(path, FormulaPath):
            traj["x"] = list(path.formulas)
        traj["duration"] = self.trajectory.duration
        return {"trajectory": traj}


@dataclass(frozen=True, eq=False, init=False)
class ExitRequest(Request):
    """Leave ``q_singular`` for a task-space goal, as fast as the joint limits allow.

    ``q_singular`` may be a measured configuration near a singularity, or a regular one
    (:mod:`feasplan.analysis.start_state`): the exit then starts there, exactly, along a line shaped
    by the nearest singular configuration's analysis.

    Args:
        goal: the task-space goal ``x_g``, ``m`` numbers (6-DOF: position [m] and the
            orientation chart ``φ``, written in ``goal_chart``); or a pose goal
            (:class:`~feasplan.request.pose_goals.PoseGoal`, or ``{"position": …, "rpy" |
            "quaternion" | "rotvec": …, "relative": …, "frame": …}``); or an
            :class:`~feasplan.request.goals.EscapeGoal` (also ``{"escape": {"condition_number":
            17, …}}``).
        goal_chart: the chart of a goal given as numbers
            (:class:`~feasplan.request.goals.GoalChart`): ``"robot"`` (default: what the
            ``robot`` given returns from ``fk``) or ``"q_singular"`` (the chart centred at the
            pose of ``q_singular``, as problem files write goals).
        path: ``"line"`` (default), ``"free"``, ``{"waypoints": [[…], …]}`` or a
            :class:`~feasplan.request.path_spec.PathSpec`.
        measured_start: where the robot is when the motion starts, when that is not
            ``q_singular`` (``None``): the exit from a near-singular start planned through its
            nearest singular configuration ``q_singular = q*`` starts at the measured ``q``
            (:meth:`from_nearest_singular`, :meth:`starting_at`), ``n`` numbers [rad].
        robot, q_singular, limits, verify, branch, name: as for :class:`~feasplan.request.base.Request`.

    Attributes:
        goal: the chart goal ``x_g`` in the chart centred at ``q_singular``, shape ``(m,)``;
            ``None`` for an escape.
        escape: the :class:`~feasplan.request.goals.EscapeGoal`, or ``None``.
        path: the :class:`~feasplan.request.path_spec.PathSpec`.
        measured_start: shape ``(n,)``, or ``None``.
        max_self_motion_travel: the most any joint may swing during a self-motion phase
            [rad] (``self_motion: {max_joint_travel}`` in a problem file), or ``None``.
    """

    task: ClassVar[Task] = Task.EXIT
    goal: np.ndarray | None
    escape: EscapeGoal | None
    path: PathSpec
    measured_start: np.ndarray | None
    max_self_motion_travel: float | None

    def __init__(self, *, robot: Robot, q_singular: object, goal: object, goal_chart: GoalChart | str = "robot",
                 path: PathSpec | str | Mapping[str, object] = PathKind.LINE.value,
                 measured_start: object | None = None, limits: JointLimits | None = None,
                 verify: VerifySettings | Mapping[str, object] | None = None, branch: int | None = None,
                 name: str = "", max_self_motion_travel: object | None = None) -> None:
        self._store_common(robot, q_singular, limits, verify, branch, name)
        set_fields(self, max_self_motion_travel=_travel(max_self_motion_travel))
        chart = GoalChart.parse(goal_chart, "goal_chart", "goal chart")
        escape = EscapeGoal.from_mapping(goal) if is_escape_mapping(goal) else goal
        if isinstance(escape, EscapeGoal):
            escape, chart_goal = escape.checked(self.robot), None
        else:
            escape, chart_goal = None, goal_in_chart(robot, self.robot, goal, self.q_singular, chart)
        spec = PathSpec.parse(path, self.robot)
        if self.start_state.kind is not StartKind.SINGULAR and spec.kind is not PathKind.LINE:
            raise InvalidInput(f"path: {spec.to_value()!r} is planned from a singular start only; this is a "
                               f"{self.start_state.describe()}; allowed: line", field="path")
        start = None if measured_start is None else checked_configuration(self.robot, measured_start, "measured_start")
        set_fields(self, goal=chart_goal, escape=escape, path=spec, measured_start=start)

    @property
    def start(self) -> np.ndarray:
        """Where the motion starts: :attr:`measured_start`, else ``q_singular``."""
        return self.q_singular if self.measured_start is None else self.measured_start

    def _arguments(self) -> dict[str, object]:
        return {**super()._arguments(), "goal": self.escape if self.escape is not None else self.goal,
                "goal_chart": GoalChart.Q_SINGULAR, "path": self.path, "measured_start": self.measured_start,
                "max_self_motion_travel": self.max_self_motion_travel}

    def with_goal(self, goal: np.ndarray, branch: int | None) -> ExitRequest:
        """The same exit to another goal (task coordinates in this request's chart), on ``branch``."""
        return self.replace(goal=goal, branch=branch)

    def from_nearest_singular(self) -> ExitRequest:
        """The same exit from the nearest singular configuration ``q*`` of a near-singular
        start (its goal re-expressed in the chart centred at ``q*``)."""
        q_star = self.start_state.nearest
        if q_star is None:
            raise InvalidInput("q_singular: no singular configuration is near this start", field="q_singular")
        return self.replace(q_singular=q_star, goal_chart=GoalChart.ROBOT, measured_start=None)

    def starting_at(self, q: np.ndarray) -> ExitRequest:
        """The same exit (from ``q_singular``) with the robot at ``q`` when it starts."""
        return self.replace(measured_start=q)

    def _task_fields(self) -> dict[str, object]:
        goal = self.escape.to_dict() if self.escape is not None else self.goal.tolist()
        return {"goal": goal, "path": self.path.to_value(), **_travel_field(self.max_self_motion_travel)}


@dataclass(frozen=True, eq=False, init=False)
class ApproachRequest(Request):
    """Arrive at ``q_singular`` exactly and at rest, from the regular ``q_start``.

    Attributes:
        q_start: the regular start configuration, ``n`` numbers [rad] or a name; stored
            as ``(n,)``.
        path: as for :class:`ExitRequest` (waypoints from ``q_start`` towards the
            singularity).
    """

    task: ClassVar[Task] = Task.APPROACH
    q_start: np.ndarray
    path: PathSpec
    max_self_motion_travel: float | None

    def __init__(self, *, robot: Robot, q_singular: object, q_start: object,
                 path: PathSpec | str | Mapping[str, object] = PathKind.LINE.value, limits: JointLimits | None = None,
                 verify: VerifySettings | Mapping[str, object] | None = None, branch: int | None = None,
                 name: str = "", max_self_motion_travel: object | None = None) -> None:
        self._store_common(robot, q_singular, limits, verify, branch, name)
        set_fields(self, max_self_motion_travel=_travel(max_self_motion_travel))
        start = checked_configuration(self.robot, q_start, "q_start")
        check_configuration_in_chart(self.robot, start, "q_start")
        regular = analyze_in_chart(self.robot, start)
        if regular.is_singular:
            raise InvalidInput(f"q_start: {describe_configuration(q_start, start)} is singular: σ_min = "
                               f"{regular.sigma_min:.3g} ≤ tolerance {regular.tolerance:.3g}; allowed: a "
                               "regular configuration (an approach starts away from the singularity)",
                               field="q_start")
        set_fields(self, q_start=start, path=PathSpec.parse(path, self.robot))

    @property
    def start(self) -> np.ndarray:
        return self.q_start

    def _arguments(self) -> dict[str, object]:
        return {**super()._arguments(), "q_start": self.q_start, "path": self.path,
                "max_self_motion_travel": self.max_self_motion_travel}

    def _task_fields(self) -> dict[str, object]:
        return {"q_start": self.q_start.tolist(), "path": self.path.to_value(),
                **_travel_field(self.max_self_motion_travel)}


MAX_TRAVEL_FIELD = "self_motion.max_joint_travel"


def _travel(value: object | None) -> float | None:
    """``self_motion.max_joint_travel`` [rad] checked: ``None`` (no bound) or a positive number."""
    if value is None:
        return None
    return as_scalar(value, MAX_TRAVEL_FIELD, positive=True,
                     allowed="a positive number of radians (the most any joint may swing during the self-motion)")


def _travel_field(value: float | None) -> dict[str, object]:
    """The problem-file entry of the bound (nothing when there is none)."""
    return {} if value is None else {"self_motion": {"max_joint_travel": value}}
