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
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from ..analysis.singularity import analyze_in_chart
from ..analysis.start_state import StartKind
from ..errors import InvalidInput
from ..trajectory.paths import FormulaPath
from ..trajectory.reference import Trajectory
from ..util.arrays import entries, fmt_vec, short_repr
from .base import Request, checked_configuration, describe_configuration
from .goals import START_RTOL, EscapeGoal, goal_in_chart
from .path_spec import PathSpec
from .settings import PathKind, Task, task_words

__all__ = ["TrackRequest", "ExitRequest", "ApproachRequest", "TRAJECTORY_CHECK_SAMPLES"]


TRAJECTORY_CHECK_SAMPLES = 201
"""Times in ``[0, duration]`` at which a track trajectory, its velocity and its acceleration
must be finite."""


@dataclass(frozen=True, eq=False, kw_only=True)
class TrackRequest(Request):
    """Follow a prescribed task trajectory ``ξ(t)`` from ``q_singular``.

    Attributes:
        trajectory: ``ξ(t)`` on ``[0, duration]``; it must start at ``f(q_singular)`` and be
            finite with its first two time derivatives (e.g.
            :func:`~feasplan.trajectory.paths.formula_trajectory`).
    """

    task: ClassVar[Task] = Task.TRACK
    trajectory: Trajectory

    def __post_init__(self) -> None:
        super().__post_init__()
        traj, robot = self.trajectory, self.robot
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

    def _task_fields(self) -> dict[str, object]:
        path = self.trajectory.path
        traj: dict[str, object] = {}
        if isinstance(path, FormulaPath):
            traj["x"] = list(path.formulas)
        traj["duration"] = self.trajectory.duration
        return {"trajectory": traj}


@dataclass(frozen=True, eq=False, kw_only=True)
class ExitRequest(Request):
    """Leave ``q_singular`` for a task-space goal, as fast as the joint limits allow.

    ``q_singular`` may be a measured configuration near a singularity, or a regular one
    (:mod:`feasplan.analysis.start_state`): the exit then starts there, exactly, along a line shaped
    by the nearest singular configuration's analysis.

    Attributes:
        goal: the task-space goal ``x_g``, shape ``(m,)``, in the task coordinates of the
            robot given (what its ``fk`` returns; 6-DOF: position [m] and the orientation
            chart of that robot), stored in the chart centred at ``q_singular``; or a pose
            goal (:class:`~feasplan.request.pose_goals.PoseGoal`, or ``{"position": …, "rpy" |
            "quaternion" | "rotvec": …, "relative": …, "frame": …}``); or an
            :class:`EscapeGoal` (also as ``{"escape": {"condition_number": 17, …}}``).
        path: ``"line"`` (default), ``"free"``, ``{"waypoints": [[…], …]}`` or a
            :class:`PathSpec`; stored as a PathSpec.
        measured_start: where the robot is when the motion starts, when that is not
            ``q_singular`` (``None``): the exit from a near-singular start planned through
            its nearest singular configuration ``q_singular = q*`` starts at the measured
            ``q`` (:meth:`from_nearest_singular`, :meth:`starting_at`), shape ``(n,)``.
    """

    task: ClassVar[Task] = Task.EXIT
    goal: np.ndarray
    path: PathSpec | str | Mapping = PathKind.LINE.value
    measured_start: np.ndarray | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        goal = self.goal
        if isinstance(goal, Mapping) and "escape" in goal:
            if set(goal) != {"escape"}:
                raise InvalidInput(f"goal: an escape goal has only the key escape, got {sorted(goal)}",
                                   field="goal")
            spec = goal["escape"] or {}
            if not isinstance(spec, Mapping):
                raise InvalidInput(f"goal.escape: must be a mapping, got {short_repr(spec)}", field="goal.escape")
            goal = EscapeGoal(**dict(spec))
        if isinstance(goal, EscapeGoal):
            object.__setattr__(self, "goal", goal.checked(self.robot))
        else:
            object.__setattr__(self, "goal", goal_in_chart(self._given_robot, self.robot, goal, self.q_singular))
        object.__setattr__(self, "path", PathSpec.parse(self.path, self.robot))
        if self.start_state.kind is not StartKind.SINGULAR and self.path.kind is not PathKind.LINE:
            raise InvalidInput(f"path: {self.path.to_value()!r} is planned from a singular start only; this is a "
                               f"{self.start_state.describe()}; allowed: line", field="path")
        if self.measured_start is not None:
            object.__setattr__(self, "measured_start", checked_configuration(self.robot, self.measured_start,
                                                                             "measured_start"))

    @property
    def start(self) -> np.ndarray:
        """Where the motion starts: :attr:`measured_start`, else ``q_singular``."""
        return self.q_singular if self.measured_start is None else self.measured_start

    def with_goal(self, goal: np.ndarray, branch: int | None) -> ExitRequest:
        """The same exit to another goal (task coordinates in this request's chart), on ``branch``."""
        return replace(self, goal=goal, branch=branch)

    def from_nearest_singular(self) -> ExitRequest:
        """The same exit from the nearest singular configuration ``q*`` of a near-singular
        start (its goal re-expressed in the chart centred at ``q*``)."""
        q_star = self.start_state.nearest
        if q_star is None:
            raise InvalidInput("q_singular: no singular configuration is near this start", field="q_singular")
        return replace(self, q_singular=q_star)

    def starting_at(self, q: np.ndarray) -> ExitRequest:
        """The same exit (from ``q_singular``) with the robot at ``q`` when it starts."""
        return replace(self, measured_start=q)

    @property
    def escape(self) -> EscapeGoal | None:
        """The escape goal, or ``None`` for a goal pose."""
        return self.goal if isinstance(self.goal, EscapeGoal) else None

    def _task_fields(self) -> dict[str, object]:
        goal = self.goal.to_dict() if isinstance(self.goal, EscapeGoal) else self.goal.tolist()
        return {"goal": goal, "path": self.path.to_value()}


@dataclass(frozen=True, eq=False, kw_only=True)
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
    path: PathSpec | str | Mapping = PathKind.LINE.value

    def __post_init__(self) -> None:
        super().__post_init__()
        given = self.q_start
        q_start = checked_configuration(self.robot, given, "q_start")
        regular = analyze_in_chart(self.robot, q_start)
        if regular.is_singular:
            raise InvalidInput(f"q_start: {describe_configuration(given, q_start)} is singular: σ_min = "
                               f"{regular.sigma_min:.3g} ≤ tolerance {regular.tolerance:.3g}; allowed: a "
                               "regular configuration (an approach starts away from the singularity)",
                               field="q_start")
        object.__setattr__(self, "q_start", q_start)
        object.__setattr__(self, "path", PathSpec.parse(self.path, self.robot))

    @property
    def start(self) -> np.ndarray:
        return self.q_start

    def _task_fields(self) -> dict[str, object]:
        return {"q_start": self.q_start.tolist(), "path": self.path.to_value()}


