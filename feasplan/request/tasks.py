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

The robot of a request is ``robot.centred_at(q_singular)``: for 6-DOF arms the orientation
part of goals, waypoints and trajectories is written in the chart centred at the singular
pose (docs/method.md §1), and ``f(q_singular)`` has orientation coordinates 0.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import ClassVar

import numpy as np

from ..analysis.singularity import Singularity, analyze_in_chart
from ..analysis.start_state import StartState, classify_start
from ..errors import InvalidInput, NotSingular, did_you_mean
from ..robots.limits import LIMIT_FIELDS, JointLimits
from ..robots.orientation import chart_coordinates
from ..robots.robot import Robot
from ..trajectory.paths import FormulaPath, Trajectory
from ..util.arrays import as_scalar, as_vector, entries, fmt_vec, is_number, short_repr

__all__ = [
    "Task", "PathKind", "Law", "Gains", "VerifySettings", "PathSpec",
    "Request", "TrackRequest", "ExitRequest", "ApproachRequest", "EscapeGoal", "SERVO_CONDITION_NUMBER",
    "DEFAULT_TOLERANCE", "DEFAULT_GAIN_K", "DEFAULT_GAIN_C", "DEFAULT_GAIN_T", "START_RTOL",
    "TRAJECTORY_CHECK_SAMPLES", "limits_from",
]

DEFAULT_TOLERANCE = 1e-6
"""Default task-error tolerance of the verification, relative to the path size."""

DEFAULT_GAIN_K = 10.0
"""Default closed-loop gains ``k_1 … k_{n−1}`` [1/s] (docs/method.md §4)."""

DEFAULT_GAIN_C = 50.0
"""Default slope ``c`` of ``k_n(t) = c·min(t, T)`` [1/s²]."""

DEFAULT_GAIN_T = 0.2
"""Default time ``T`` after which ``k_n`` stays at ``c·T`` [s]."""

START_RTOL = 1e-6
"""A track trajectory must start within ``START_RTOL·max(1, ‖f(q_singular)‖)`` of
``f(q_singular)``; an exit goal must be farther than that from it."""

TRAJECTORY_CHECK_SAMPLES = 201
"""Times in ``[0, duration]`` at which a track trajectory, its velocity and its acceleration
must be finite."""


class _Choice(str, Enum):
    """A string-valued choice whose constructor names the field and the near miss."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    @classmethod
    def parse(cls, value: object, field: str, noun: str) -> _Choice:
        """``cls(value)``, or InvalidInput naming ``field`` and the allowed words."""
        if isinstance(value, cls):
            return value
        words = [m.value for m in cls]
        if isinstance(value, str) and value in words:
            return cls(value)
        raise InvalidInput(f"{field}: unknown {noun} {short_repr(value)}{did_you_mean(str(value), words)}; "
                           f"allowed: {', '.join(words)}", field=field)


class Task(_Choice):
    """What a request asks for."""

    TRACK = "track"
    EXIT = "exit"
    APPROACH = "approach"


class PathKind(_Choice):
    """The shape of an exit's or an approach's task path (docs/method.md §8)."""

    LINE = "line"
    FREE = "free"
    WAYPOINTS = "waypoints"


class Law(_Choice):
    """The control law a plan is verified with: Theorem 4.1 or Section 5 (§3, §4)."""

    OPEN_LOOP = "open_loop"
    CLOSED_LOOP = "closed_loop"


def _joints(robot: Robot) -> str:
    return ", ".join(robot.joint_names)


def _tasks(robot: Robot) -> str:
    return ", ".join(robot.task_names)


@dataclass(frozen=True)
class Gains:
    """The gains of the Section 5 law ``K(t) = U(0) diag(k_1, …, k_{n−1}, c·min(t, T)) U(0)ᵀ``.

    Attributes:
        k: ``k_i ≥ 0`` [1/s]: one number for every joint, or ``n`` numbers (the last is
            replaced by ``k_n(t)``); a tuple once validated.
        c: slope of ``k_n(t) = c·t`` [1/s²], ≥ 0.
        T: time after which ``k_n = c·T`` [s], > 0.
    """

    k: float | tuple[float, ...] = DEFAULT_GAIN_K
    c: float = DEFAULT_GAIN_C
    T: float = DEFAULT_GAIN_T

    def __post_init__(self) -> None:
        if is_number(self.k):
            k: float | tuple[float, ...] = as_scalar(self.k, "verify.gains.k", nonnegative=True,
                                                     allowed="one number ≥ 0 or n numbers ≥ 0 [1/s]")
        else:
            size = len(self.k) if isinstance(self.k, (list, tuple, np.ndarray)) else 0
            k = tuple(as_vector(self.k, size, "verify.gains.k", nonnegative=True,
                                allowed="one number ≥ 0 or n numbers ≥ 0 [1/s]").tolist())
        object.__setattr__(self, "k", k)
        object.__setattr__(self, "c", as_scalar(self.c, "verify.gains.c", nonnegative=True,
                                                allowed="a number ≥ 0 [1/s²]"))
        object.__setattr__(self, "T", as_scalar(self.T, "verify.gains.T", positive=True,
                                                allowed="a positive number [s]"))

    def k_vector(self, robot: Robot) -> np.ndarray:
        """``k`` as ``n`` numbers (a single number broadcast), checked against the robot."""
        n = robot.n_joints
        if isinstance(self.k, tuple):
            return as_vector(self.k, n, "verify.gains.k", nonnegative=True,
                             allowed=f"one number ≥ 0 or {n} numbers ≥ 0 ({_joints(robot)}) [1/s]")
        return np.full(n, float(self.k))


@dataclass(frozen=True)
class VerifySettings:
    """How a plan is verified: the control law simulated on it (docs/method.md §8).

    Attributes:
        controller: :class:`Law` (``"open_loop"`` or ``"closed_loop"``).
        initial_error: joint offset added to the start [rad], ``(n,)``, or ``None``. With
            it the *final* task error is checked (the open loop keeps an initial error).
        gains: the closed-loop :class:`Gains` (``None``: the defaults); only for
            ``closed_loop``.
        tolerance: task-error tolerance relative to the path size, > 0.
    """

    controller: Law | str = Law.OPEN_LOOP
    initial_error: np.ndarray | None = None
    gains: Gains | None = None
    tolerance: float = DEFAULT_TOLERANCE

    def __post_init__(self) -> None:
        law = Law.parse(self.controller, "verify.controller", "controller")
        object.__setattr__(self, "controller", law)
        if self.gains is not None:
            if law is not Law.CLOSED_LOOP:
                raise InvalidInput(f"verify.gains: is only used by controller closed_loop (this "
                                   f"problem's controller is {law})", field="verify.gains")
            if isinstance(self.gains, Mapping):
                object.__setattr__(self, "gains", Gains(**dict(self.gains)))
            elif not isinstance(self.gains, Gains):
                raise InvalidInput(f"verify.gains: must be {{k, c, T}}, got {short_repr(self.gains)}",
                                   field="verify.gains")
        object.__setattr__(self, "tolerance", as_scalar(
            self.tolerance, "verify.tolerance", positive=True,
            allowed="a positive number (relative to the path size)"))

    @property
    def effective_gains(self) -> Gains:
        """The gains in use (the defaults when none were given)."""
        return self.gains if self.gains is not None else Gains()


@dataclass(frozen=True)
class PathSpec:
    """The kind of task path of an exit or an approach, and its waypoints.

    Attributes:
        kind: :class:`PathKind`.
        waypoints: intermediate task points between the ends, shape ``(K, m)``, ``K ≥ 1``
            (``waypoints`` only; ``None`` otherwise). For an approach they are listed from
            ``q_start`` towards the singularity.
    """

    kind: PathKind
    waypoints: np.ndarray | None = None

    @classmethod
    def parse(cls, value: object, robot: Robot) -> PathSpec:
        """``"line"``, ``"free"``, ``{"waypoints": [[…], …]}`` or a PathSpec, checked."""
        m = robot.n_task
        allowed = "line, free or {waypoints: [[…], …]}"
        if isinstance(value, PathSpec):
            value = value.kind.value if value.waypoints is None else {"waypoints": value.waypoints}
        if isinstance(value, str):
            if value == PathKind.WAYPOINTS:
                raise InvalidInput(f"path: 'waypoints' needs the points; allowed: path: {{waypoints: "
                                   f"[[…], …]}} with lists of {m} numbers ({_tasks(robot)})", field="path")
            kind = PathKind.parse(value, "path", "path kind")
            return cls(kind)
        if not isinstance(value, Mapping) or set(value) != {"waypoints"}:
            raise InvalidInput(f"path: must be a path kind or {{waypoints: …}}, got {short_repr(value)}; "
                               f"allowed: {allowed}", field="path")
        points = value["waypoints"]
        if isinstance(points, np.ndarray):
            points = list(points)
        if not isinstance(points, (list, tuple)) or not points:
            raise InvalidInput(f"path.waypoints: must be a non-empty list of task points, got "
                               f"{short_repr(points)}; allowed: K ≥ 1 lists of {m} numbers ({_tasks(robot)})",
                               field="path.waypoints")
        rows = [as_vector(p, m, f"path.waypoints[{k}]", allowed=f"{m} finite numbers ({_tasks(robot)})")
                for k, p in enumerate(points)]
        waypoints = np.stack(rows)
        waypoints.setflags(write=False)
        return cls(PathKind.WAYPOINTS, waypoints)

    def to_value(self) -> object:
        """As a problem file writes it."""
        if self.kind is PathKind.WAYPOINTS:
            return {"waypoints": self.waypoints.tolist()}
        return self.kind.value


def _configuration(robot: Robot, value: object, field: str) -> np.ndarray:
    """A named or numeric configuration within the joint position limits."""
    q = robot.configuration(value, field)
    q.setflags(write=False)
    if not robot.limits.within_position(q):
        raise InvalidInput(f"{field}: {fmt_vec(q)} is outside the joint position limits of "
                           f"{robot.name}; allowed: {fmt_vec(robot.limits.position_lower)} ≤ q ≤ "
                           f"{fmt_vec(robot.limits.position_upper)}", field=field)
    return q


def _describe_q(value: object, q: np.ndarray) -> str:
    return f"{value!r} = {fmt_vec(q)}" if isinstance(value, str) else fmt_vec(q)


@dataclass(frozen=True, eq=False, kw_only=True)
class Request:
    """What every request holds (use :class:`TrackRequest`, :class:`ExitRequest` or
    :class:`ApproachRequest`).

    Attributes:
        robot: the robot; stored centred at ``q_singular`` (``robot.centred_at(q_singular)``).
        q_singular: the singular configuration, ``n`` numbers [rad] or the name of a named
            configuration; stored as ``(n,)``. It starts a track and an exit and ends an
            approach.
        limits: :class:`~feasplan.robots.JointLimits` (``None``: the robot's, without a
            speed or jerk limit). Exits and approaches need ``velocity``; a jerk limit
            selects the ruckig timing.
        verify: :class:`VerifySettings`.
        branch: ``+1`` / ``−1`` (the root of eq. 7 to leave or arrive on, docs/method.md
            §2) or ``None``: both are tried, the shorter verified plan wins.
        name: a label for reports.
        analysis: the Section 3 analysis at ``q_singular`` (computed); for an exit from a
            near-singular start, that of the nearest singular configuration, moved to the
            measured start (:mod:`feasplan.analysis.start_state`).
        start_state: where the motion starts: singular, near-singular or regular
            (:class:`~feasplan.analysis.start_state.StartState`; exits only may start off the
            singular set).

    Raises:
        InvalidInput: a value is wrong for this robot (the message names the field).
        NotSingular: ``q_singular`` is regular in a track or an approach.
    """

    task: ClassVar[Task]

    robot: Robot
    q_singular: np.ndarray
    limits: JointLimits | None = None
    verify: VerifySettings = field(default_factory=VerifySettings)
    branch: int | None = None
    name: str = ""
    analysis: Singularity = field(init=False, repr=False)
    start_state: StartState = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if type(self) is Request:
            raise TypeError("Request is the common part; build a TrackRequest, ExitRequest or ApproachRequest")
        base = self.robot
        if not isinstance(base, Robot):
            raise InvalidInput(f"robot: must be a Robot (see feasplan.make_robot), got {short_repr(base)}",
                               field="robot")
        if base.n_task != base.n_joints:
            raise InvalidInput(f"robot: {base.name} has {base.n_joints} joints but {base.n_task} task "
                               "coordinates; allowed: a non-redundant robot (as many task coordinates "
                               "as joints)", field="robot")
        given = self.q_singular
        q0 = _configuration(base, given, "q_singular")
        robot = base.centred_at(q0)
        start = classify_start(robot, q0)
        s = start.analysis
        if start.kind != "singular" and self.task is not Task.EXIT:
            singular = [n for n, q in robot.named_configurations.items()
                        if classify_start(robot, q).kind == "singular"]
            named = ", ".join(sorted(singular)) or "none"
            if isinstance(given, str) and given in robot.named_configurations:
                named += f"; '{given}' is named for the bare {base.name} and is not singular with its tool or lock"
            what = "starts a track" if self.task is Task.TRACK else "ends an approach"
            raise NotSingular(f"q_singular: {_describe_q(given, q0)} is not singular: σ_min = "
                              f"{s.sigma_min:.3g} > tolerance {s.tolerance:.3g} (κ = {start.condition_number:.3g}); "
                              f"it {what}, so it must be singular; allowed: a singular configuration of "
                              f"{robot.name} (named: {named}); an exit may start near one or anywhere",
                              field="q_singular")
        object.__setattr__(self, "_given_robot", base)  # for goals written in its own chart
        object.__setattr__(self, "robot", robot)
        object.__setattr__(self, "q_singular", q0)
        object.__setattr__(self, "analysis", s)
        object.__setattr__(self, "start_state", start)
        limits = self._checked_limits(robot)
        object.__setattr__(self, "limits", limits)
        if not (np.array_equal(limits.position_lower, robot.limits.position_lower)
                and np.array_equal(limits.position_upper, robot.limits.position_upper)):
            robot = copy.copy(robot)  # the planner checks positions against robot.limits
            robot.limits = robot.limits.replace(position_lower=limits.position_lower,
                                                position_upper=limits.position_upper)
            object.__setattr__(self, "robot", robot)
        object.__setattr__(self, "verify", self._checked_verify(robot))
        object.__setattr__(self, "branch", self._checked_branch())
        if not isinstance(self.name, str):
            raise InvalidInput(f"name: must be a string, got {short_repr(self.name)}", field="name")

    # -- the shared fields ------------------------------------------------------------
    def _checked_limits(self, robot: Robot) -> JointLimits:
        n = robot.n_joints
        limits = self.limits
        if limits is None:  # the robot's, with its speed limit for a motion that needs one
            limits = robot.limits.replace(velocity=None if self.task is Task.TRACK else robot.limits.velocity,
                                          jerk=None)
        elif not isinstance(limits, JointLimits):
            raise InvalidInput(f"limits: must be JointLimits (e.g. robot.limits.replace(velocity=…)), got "
                               f"{short_repr(limits)}", field="limits")
        if limits.n_joints != n:
            raise InvalidInput(f"limits: has {limits.n_joints} joints, needs {n} ({_joints(robot)})",
                               field="limits")
        if self.task is not Task.TRACK and limits.velocity is None:
            raise InvalidInput(f"limits.joint_velocity: is required for task {self.task}; allowed: {n} "
                               f"positive finite numbers ({_joints(robot)}) [rad/s]",
                               field="limits.joint_velocity")
        return limits

    def _checked_verify(self, robot: Robot) -> VerifySettings:
        v = self.verify
        if isinstance(v, Mapping):
            v = VerifySettings(**dict(v))
        if not isinstance(v, VerifySettings):
            raise InvalidInput(f"verify: must be VerifySettings, got {short_repr(v)}", field="verify")
        n = robot.n_joints
        if v.initial_error is not None:
            error = as_vector(v.initial_error, n, "verify.initial_error",
                              allowed=f"{n} finite numbers ({_joints(robot)}) [rad]")
            v = replace(v, initial_error=error)
        if v.gains is not None:
            v.gains.k_vector(robot)  # the length of k
        return v

    def _checked_branch(self) -> int | None:
        b = self.branch
        if b is None:
            return None
        if not is_number(b) or float(b) not in (1.0, -1.0):
            raise InvalidInput(f"branch: must be +1, -1 or null, got {short_repr(b)}; allowed: 1, -1 or "
                               "null (the planner picks)", field="branch")
        return int(b)

    # -- derived --------------------------------------------------------------------
    @property
    def gains_k(self) -> np.ndarray:
        """The closed-loop ``k_1 … k_n``, shape ``(n,)`` [1/s]."""
        return self.verify.effective_gains.k_vector(self.robot)

    @property
    def start(self) -> np.ndarray:
        """Where the motion starts: ``q_start`` for an approach, else ``q_singular``."""
        return self.q_singular

    def to_dict(self) -> dict[str, object]:
        """The request as a problem-file mapping (defaults filled in, named configurations
        as their joint values); a valid problem that rebuilds an equal request."""
        out: dict[str, object] = {"name": self.name, "task": self.task.value,
                                  "robot": dict(self.robot.spec) if self.robot.spec else self.robot.name,
                                  "q_singular": self.q_singular.tolist()}
        out.update(self._task_fields())
        out["branch"] = self.branch
        limits = {k: v for k, v in self.limits.to_dict().items() if v is not None}
        out["limits"] = limits
        v = self.verify
        verify: dict[str, object] = {"controller": v.controller.value}
        if v.initial_error is not None:
            verify["initial_error"] = v.initial_error.tolist()
        if v.controller is Law.CLOSED_LOOP:
            g = v.effective_gains
            verify["gains"] = {"k": self.gains_k.tolist(), "c": g.c, "T": g.T}
        verify["tolerance"] = v.tolerance
        out["verify"] = verify
        return out

    def _task_fields(self) -> dict[str, object]:
        return {}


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
                               f"or numbers, one per task coordinate ({_tasks(robot)})", field="trajectory.x")
        if not isinstance(traj, Trajectory) or traj.dim != m:
            raise InvalidInput(f"trajectory: must be a Trajectory with {robot.n_task} coordinates "
                               f"({_tasks(robot)}), got {short_repr(traj)}", field="trajectory")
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


def _goal(given: Robot, robot: Robot, value: object, q0: np.ndarray) -> np.ndarray:
    """The chart goal of ``robot`` (centred at ``q0``) for ``value``: a pose goal
    (:class:`~feasplan.request.pose_goals.PoseGoal` or its mapping), or task coordinates in the
    chart of the robot the caller gave (``given``: what its ``fk`` returns), re-expressed in
    the centred chart when the two charts differ."""
    from .pose_goals import PoseGoal, chart_goal, check_chart_goal, pose_of_chart

    m = robot.n_task
    if isinstance(value, (PoseGoal, Mapping)):
        goal = chart_goal(robot, q0, value)
    else:
        goal = as_vector(value, m, "goal", allowed=f"{m} finite numbers ({_tasks(robot)}), or a pose "
                                                  "{position, rpy | quaternion | rotvec, relative, frame}")
        if robot.chart_centre is not None:
            goal = check_chart_goal(given, goal)  # degrees typed into φ: refused here, not a hang
            if given.chart_centre is not None and not np.allclose(given.chart_centre, robot.chart_centre,
                                                                    atol=1e-14):
                p, R = pose_of_chart(given, goal)
                goal = np.concatenate([p, chart_coordinates(R, robot.chart_centre, robot.chart)])
    f0 = robot.fk(q0)
    with np.errstate(over="ignore"):
        gap = float(np.linalg.norm(goal - f0))
    if gap <= START_RTOL * max(1.0, float(np.linalg.norm(f0))):
        raise InvalidInput(f"goal: is the singular pose f(q_singular) itself, got {short_repr(value)}; "
                           "allowed: a goal away from f(q_singular)", field="goal")
    return goal


SERVO_CONDITION_NUMBER = 17.0
"""MoveIt Servo's default ``lower_singularity_threshold``: from this condition number of
the geometric Jacobian it starts slowing down (it halts at 30, the hard stop)."""


@dataclass(frozen=True)
class EscapeGoal:
    """Leave the singular region: the fastest exact motion that ends at rest where the
    condition number ``κ = σ₁/σ_min`` of the geometric Jacobian (base-frame linear and
    angular velocity, what MoveIt Servo measures) is at most ``condition_number`` — the
    point where Servo or a resolved-rate controller can take over.

    Attributes:
        condition_number: the largest ``κ`` allowed at the end (> 1).
        direction: the task direction to move in, shape ``(m,)`` (``None``: the feasible
            direction ``sign(a)·u_n``, or ``u_n`` through the self-motion where ``a = 0``).
        hold_orientation: keep the tool orientation (6-DOF): move the position only.
    """

    condition_number: float = SERVO_CONDITION_NUMBER
    direction: np.ndarray | None = None
    hold_orientation: bool = False

    def __post_init__(self) -> None:
        k = self.condition_number
        if not is_number(k) or not np.isfinite(float(k)) or float(k) <= 1.0:
            raise InvalidInput(f"goal.escape.condition_number: must be a number above 1, got {short_repr(k)}; "
                               f"allowed: e.g. {SERVO_CONDITION_NUMBER:g} (MoveIt Servo's slow-down threshold)",
                               field="goal.escape.condition_number")
        object.__setattr__(self, "condition_number", float(k))
        if not isinstance(self.hold_orientation, (bool, np.bool_)):
            raise InvalidInput(f"goal.escape.hold_orientation: must be true or false, got "
                               f"{short_repr(self.hold_orientation)}", field="goal.escape.hold_orientation")

    def checked(self, robot: Robot) -> EscapeGoal:
        """This goal with its direction checked against ``robot`` (unit length)."""
        if self.direction is None:
            if self.hold_orientation and robot.n_task != 6:
                raise InvalidInput("goal.escape.hold_orientation: needs a pose robot (6 task coordinates)",
                                   field="goal.escape.hold_orientation")
            return self
        m = robot.n_task
        d = as_vector(self.direction, m, "goal.escape.direction", allowed=f"{m} finite numbers ({_tasks(robot)})")
        size = float(np.linalg.norm(d))
        if size == 0:
            raise InvalidInput("goal.escape.direction: must not be zero; allowed: a task direction",
                               field="goal.escape.direction")
        return replace(self, direction=d / size)

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"condition_number": self.condition_number}
        if self.direction is not None:
            out["direction"] = np.asarray(self.direction).tolist()
        if self.hold_orientation:
            out["hold_orientation"] = True
        return {"escape": out}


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
    """

    task: ClassVar[Task] = Task.EXIT
    goal: np.ndarray
    path: PathSpec | str | Mapping = PathKind.LINE.value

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
            object.__setattr__(self, "goal", _goal(self._given_robot, self.robot, goal, self.q_singular))
        object.__setattr__(self, "path", PathSpec.parse(self.path, self.robot))
        if self.start_state.kind != "singular" and self.path.kind is not PathKind.LINE:
            raise InvalidInput(f"path: {self.path.to_value()!r} is planned from a singular start only; this is a "
                               f"{self.start_state.describe()}; allowed: line", field="path")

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
        q_start = _configuration(self.robot, given, "q_start")
        regular = analyze_in_chart(self.robot, q_start)
        if regular.is_singular:
            raise InvalidInput(f"q_start: {_describe_q(given, q_start)} is singular: σ_min = "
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


def limits_from(robot: Robot, velocity: object = None, acceleration: object = None,
                jerk: object = None, *, robot_velocity: bool = False, position_lower: object = None,
                position_upper: object = None) -> JointLimits:
    """``robot.limits`` with the given bounds. A single number stands for every joint.

    Args:
        robot: the robot (its limits are the defaults).
        velocity, acceleration, jerk: ``|q̇|``, ``|q̈|``, ``|q⃛|`` bounds, ``(n,)`` or one number
            [rad/s], [rad/s²], [rad/s³]; ``None``: no speed limit (the robot's with
            ``robot_velocity``: a URDF's ``<limit velocity>``, a catalog model's), the
            robot's acceleration limit, no jerk limit.
        position_lower, position_upper: joint position bounds, ``(n,)`` or one number [rad]
            (``None``: the robot's).
    """
    changes: dict[str, object] = {"velocity": velocity, "jerk": jerk}
    if velocity is None and robot_velocity:
        changes["velocity"] = robot.limits.velocity
    if acceleration is not None:
        changes["acceleration"] = acceleration
    n = robot.n_joints
    for attr in ("velocity", "acceleration", "jerk"):  # name the joints in the message
        value = changes.get(attr)
        key, unit = LIMIT_FIELDS[attr]
        if value is not None:
            changes[attr] = _per_joint(value, n, f"limits.{key}", positive=True,
                                       allowed=f"{n} positive finite numbers ({_joints(robot)}) or one for all "
                                               f"[{unit}]")
    for attr, value in (("position_lower", position_lower), ("position_upper", position_upper)):
        if value is not None:
            changes[attr] = _per_joint(value, n, f"limits.joint_position.{attr.split('_')[1]}",
                                       allowed=f"{n} finite numbers ({_joints(robot)}) or one for all [rad]")
    return robot.limits.replace(**changes)


def _per_joint(value: object, n: int, field_name: str, **kw) -> np.ndarray:
    """``value`` as ``(n,)``; one number stands for every joint."""
    if is_number(value):
        value = [float(value)] * n
    return as_vector(value, n, field_name, **kw)

