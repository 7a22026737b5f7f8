"""Pose goals as a person writes them, turned into the chart goal the planner uses.

The chart: φ = 2 sin(θ/2)·k, dimensionless, in the axes of the orientation at q_singular
(``θ`` [rad], ``k`` the angle and unit axis of ``A = R0ᵀ R``; docs/method.md §9).

A 6-DOF exit goal is, inside feasplan, ``x_goal = (p, φ)`` (6,): the tip position ``p`` [m]
in the base frame and the chart coordinates ``φ`` of the tip rotation ``R`` about the chart
centre ``R0`` (the planner centres it at ``q_singular``, so ``R0 = R(q_singular)``). ``φ``
is not an angle (``|φ| = 1.5`` is 97°) and is expressed in the axes of ``R0``, not of the
base, so it is hard to write by hand. A :class:`PoseGoal` says the same thing in the usual
words — a position and a roll-pitch-yaw, quaternion or rotation vector, absolute or
relative to the start pose, in the base or the tool frame — and :func:`chart_goal` turns it
into ``x_goal``; :func:`pose_of_chart` goes back, for reports.

The rpy, quaternion and rotation-vector conventions are those of
:mod:`feasplan.robots.rotations`, where every conversion lives.

Relative goals compose with the start pose ``(p_s, R_s)`` (the tip at ``q_start``): in the
base frame ``p = p_s + d``, ``R = R_rel · R_s``; in the tool frame ``p = p_s + R_s d``,
``R = R_s · R_rel``. A goal without an orientation keeps ``R_s``; one without a position
keeps ``p_s``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, did_you_mean
from ..robots.orientation import chart_coordinates, chart_rotation
from ..robots.robot import Robot
from ..robots.rotations import (
    checked_rotation,
    quaternion_to_rotation,
    rotation_angle,
    rotvec_to_rotation,
    rpy_to_rotation,
    unit_quaternion,
)
from ..util.arrays import as_vector, fmt_vec, short_repr
from ..util.values import set_fields

__all__ = ["FRAMES", "ORIENTATIONS", "KEYS", "MAX_ANGLE", "HALF_TURN_MARGIN", "PoseGoal", "chart_goal",
           "check_configuration_in_chart",
           "check_chart_goal", "pose_of_chart"]

#: Frames a relative goal can be written in.
FRAMES = ("base", "tool")
#: The ways to write an orientation (at most one per goal).
ORIENTATIONS = ("rpy", "quaternion", "rotvec")
#: Keys of a pose goal mapping (:meth:`PoseGoal.from_mapping`).
KEYS = ("position", *ORIENTATIONS, "relative", "frame")

#: Largest angle magnitude accepted in ``rpy`` entries and ``|rotvec|`` [rad]; larger
#: values are almost surely degrees typed by mistake.
MAX_ANGLE = 2 * math.pi
#: The quaternion chart covers ``θ < π``; orientations within this much of a half-turn
#: [rad] count as a half-turn (``φ`` loses digits as ``1 / cos(θ/2)`` there).
HALF_TURN_MARGIN = 1e-6

_CHART_LIMIT = {"quaternion": 2.0, "skew": 1.0}  # sup |φ| of each chart
_CHART_ANGLE = {"quaternion": math.pi, "skew": math.pi / 2}  # sup θ of each chart [rad]
_CHART_FORMULA = {"quaternion": "φ = 2 sin(θ/2)·k", "skew": "φ = sin θ·k"}



# -- the goal -------------------------------------------------------------------------------

def _angles(value: object, field: str) -> tuple[float, ...]:
    allowed = "3 finite angles (roll, pitch, yaw) [rad], each of magnitude ≤ 2π"
    rpy = np.array(as_vector(value, 3, field, allowed=allowed))
    for i, v in enumerate(rpy):
        if abs(v) > MAX_ANGLE:
            raise InvalidInput(f"{field}: entry {i + 1} is {v:g} [rad], more than 2π in magnitude (degrees? "
                               f"{v:g}° = {math.radians(v):.4g} rad), got {short_repr(value)}; allowed: {allowed}",
                               field=field)
    return tuple(float(v) for v in rpy)


def _rotvec(value: object, field: str) -> tuple[float, ...]:
    allowed = "3 finite numbers, the axis times the angle [rad], of magnitude ≤ 2π"
    r = np.array(as_vector(value, 3, field, allowed=allowed))
    size = float(np.linalg.norm(r))
    if size > MAX_ANGLE:
        raise InvalidInput(f"{field}: has magnitude {size:.4g} [rad], more than 2π (degrees? {size:.4g}° = "
                           f"{math.radians(size):.4g} rad), got {short_repr(value)}; allowed: {allowed}",
                           field=field)
    return tuple(float(v) for v in r)


@dataclass(frozen=True, init=False)
class PoseGoal:
    """A tip pose goal as a person writes it; every field is checked here.

    Args:
        position: the position [m] (3,) — absolute: the tip position in the base frame;
            relative: the displacement ``d`` (in the base or the tool frame). ``None``: keep
            the start position.
        rpy: orientation as roll, pitch, yaw [rad] (3,): ``R = R_z(y) R_y(p) R_x(r)``
            (:func:`rpy_to_rotation`); each angle of magnitude ≤ 2π.
        quaternion: orientation as a quaternion ``(w, x, y, z)`` (4,), scalar first; stored
            normalised (either sign; zero norm is refused).
        rotvec: orientation as a rotation vector, axis times angle [rad] (3,),
            ``|rotvec| ≤ 2π`` (:func:`rotvec_to_rotation`).
        relative: ``False``: ``position`` and the orientation are the goal pose in the base
            frame; ``True``: they are a displacement and a rotation from the start pose.
        frame: for relative goals, ``"base"`` (``p = p_s + d``, ``R = R_rel R_s``) or
            ``"tool"`` (``p = p_s + R_s d``, ``R = R_s R_rel``); absolute goals take ``"base"``.

    At most one of ``rpy``, ``quaternion``, ``rotvec``; none keeps the start orientation
    ``R_s``. A goal must give a position or an orientation.

    Raises:
        InvalidInput: naming the field (``goal.position``, ``goal.rpy``, ``goal.quaternion``,
            ``goal.rotvec``, ``goal.relative``, ``goal.frame``, or ``goal``), the value and
            what is allowed; ``err.field`` is that field.
    """

    position: tuple[float, float, float] | None
    rpy: tuple[float, float, float] | None
    quaternion: tuple[float, float, float, float] | None
    rotvec: tuple[float, float, float] | None
    relative: bool
    frame: str

    def __init__(self, position: Sequence[float] | None = None, rpy: Sequence[float] | None = None,
                 quaternion: Sequence[float] | None = None, rotvec: Sequence[float] | None = None,
                 relative: bool = False, frame: str = "base") -> None:
        orientations = {"rpy": rpy, "quaternion": quaternion, "rotvec": rotvec}
        given = [name for name in ORIENTATIONS if orientations[name] is not None]
        if len(given) > 1:
            raise InvalidInput(f"goal.{given[1]}: given together with goal.{given[0]}; allowed: at most one "
                               f"orientation (rpy, quaternion or rotvec)", field=f"goal.{given[1]}")
        if position is not None:
            p = np.array(as_vector(position, 3, "goal.position", allowed="3 finite numbers (x, y, z) [m]"))
            position = tuple(float(v) for v in p)
        if rpy is not None:
            rpy = _angles(rpy, "goal.rpy")
        if quaternion is not None:
            quaternion = tuple(float(v) for v in unit_quaternion(quaternion, "goal.quaternion"))
        if rotvec is not None:
            rotvec = _rotvec(rotvec, "goal.rotvec")
        if not isinstance(relative, (bool, np.bool_)):
            raise InvalidInput(f"goal.relative: must be true or false, got {short_repr(relative)}; "
                               f"allowed: true (from the start pose) or false (in the base frame)",
                               field="goal.relative")
        if not isinstance(frame, str) or frame not in FRAMES:
            hint = did_you_mean(frame, FRAMES) if isinstance(frame, str) else ""
            raise InvalidInput(f"goal.frame: unknown frame {short_repr(frame)}{hint}; allowed: "
                               f"{', '.join(FRAMES)}", field="goal.frame")
        if frame == "tool" and not relative:
            raise InvalidInput("goal.frame: 'tool' needs relative: true (an absolute goal is in the base "
                               "frame), got 'tool'; allowed: base, or tool with relative: true", field="goal.frame")
        if position is None and not given:
            raise InvalidInput("goal: gives neither a position nor an orientation; allowed: a position "
                               "and/or one of rpy, quaternion, rotvec", field="goal")
        set_fields(self, position=position, rpy=rpy, quaternion=quaternion, rotvec=rotvec, relative=bool(relative),
                   frame=frame)

    @classmethod
    def from_mapping(cls, data: object, *, field: str = "goal") -> PoseGoal:
        """A goal from a mapping with the keys :data:`KEYS` (as in a problem file; its shape
        is :class:`~feasplan.request.sections.PoseGoalModel`'s).

        Args:
            data: e.g. ``{"position": [0.4, 0.1, 0.3], "rpy": [0, 3.1416, 0]}``; ``null``
                values count as not given.
            field: the field path the mapping sits at, used in messages in place of ``goal``.

        Raises:
            InvalidInput: not a mapping, an unknown key, or any rejection of the constructor.
        """
        from .sections import PoseGoalModel, parse_section

        model = parse_section(PoseGoalModel, data, field)
        try:
            return cls.from_model(model)
        except InvalidInput as err:
            if field == "goal":
                raise
            where = (err.field or "goal").replace("goal", field, 1)
            text = str(err)
            if err.field and text.startswith(err.field):
                text = where + text[len(err.field):]
            raise InvalidInput(text, field=where) from None

    @classmethod
    def from_model(cls, model, *, angle_scale: float = 1.0) -> PoseGoal:
        """A goal from a validated :class:`~feasplan.request.sections.PoseGoalModel`; ``rpy``
        and ``rotvec`` multiplied by ``angle_scale`` (π/180 for a problem in degrees)."""
        def scaled(v):
            return None if v is None else [angle_scale * float(x) for x in v]

        return cls(model.position, scaled(model.rpy), model.quaternion, scaled(model.rotvec), model.relative,
                   model.frame)

    def to_mapping(self) -> dict[str, object]:
        """The goal as a JSON-ready mapping (the keys that are set, and ``relative``, ``frame``)."""
        out: dict[str, object] = {k: list(getattr(self, k)) for k in ("position", *ORIENTATIONS)
                                  if getattr(self, k) is not None}
        return {**out, "relative": self.relative, "frame": self.frame}

    @property
    def orientation(self) -> str | None:
        """Which orientation is given: ``"rpy"``, ``"quaternion"``, ``"rotvec"`` or ``None``."""
        return next((name for name in ORIENTATIONS if getattr(self, name) is not None), None)

    @property
    def rotation(self) -> np.ndarray | None:
        """The written rotation (3, 3) — the goal ``R`` (absolute) or ``R_rel`` (relative) —
        or ``None`` when no orientation is given."""
        if self.rpy is not None:
            return rpy_to_rotation(self.rpy)
        if self.quaternion is not None:
            return quaternion_to_rotation(self.quaternion)
        if self.rotvec is not None:
            return rotvec_to_rotation(self.rotvec)
        return None

    def resolve(self, p_start: object, R_start: object) -> tuple[np.ndarray, np.ndarray]:
        """The goal pose ``(p (3,) [m], R (3, 3))`` in the base frame, from the start pose.

        Args:
            p_start: the start position ``p_s`` [m] (3,), base frame.
            R_start: the start rotation ``R_s`` (3, 3), base frame.

        Absolute: ``p = position`` (or ``p_s``), ``R = rotation`` (or ``R_s``). Relative, base
        frame: ``p = p_s + d``, ``R = R_rel R_s``; tool frame: ``p = p_s + R_s d``,
        ``R = R_s R_rel`` (``d = 0``, ``R_rel = I`` when omitted).
        """
        p_s = np.array(as_vector(p_start, 3, "p_start", allowed="3 finite numbers [m]"))
        R_s = checked_rotation(R_start, "R_start")
        d = None if self.position is None else np.array(self.position)
        R_g = self.rotation
        if not self.relative:
            return (p_s if d is None else d), (R_s if R_g is None else R_g)
        d = np.zeros(3) if d is None else d
        R_g = np.eye(3) if R_g is None else R_g
        if self.frame == "tool":
            return p_s + R_s @ d, R_s @ R_g
        return p_s + d, R_g @ R_s


# -- chart goals ----------------------------------------------------------------------------

def _pose_chart(robot: Robot, field: str) -> tuple[np.ndarray, str]:
    """``(R0, chart)`` of a pose robot, or InvalidInput."""
    if robot.chart_centre is None or robot.chart is None:
        raise InvalidInput(f"{field}: robot {robot.name} has no orientation chart (task "
                           f"{', '.join(robot.task_names)}); allowed: a pose robot (6 joints, task pose)",
                           field=field)
    return np.asarray(robot.chart_centre, dtype=float), str(robot.chart)


def _check_orientation(R: np.ndarray, R0: np.ndarray, chart: str, field: str,
                       what: str = "the goal orientation") -> None:
    """InvalidInput if ``R`` lies outside the chart about ``R0`` (``θ`` ≥ its limit)."""
    theta = rotation_angle(R0.T @ R)
    limit = _CHART_ANGLE[chart]
    margin = HALF_TURN_MARGIN if chart == "quaternion" else 0.0
    if not theta < limit - margin:
        raise InvalidInput(f"{field}: {what} is {math.degrees(theta):.1f}° from the orientation at "
                           f"the chart centre (q_singular when the planner centres it), outside the {chart} chart; "
                           f"allowed: less than {math.degrees(limit):.0f}°", field=field)


def check_configuration_in_chart(robot: Robot, q: np.ndarray, field: str) -> None:
    """InvalidInput if the tip orientation at ``q`` (n,) [rad] lies outside the robot's
    orientation chart (the chart cannot hold it, so no path in task coordinates can start
    or end there; e.g. an approach from the Panda's ``ready`` pose, flange down, into a
    singular pose with the flange up). Robots without a chart pass."""
    if robot.chart is None or robot.chart_centre is None or robot.tip is None:
        return
    _, R = robot.tip_pose(q)
    _check_orientation(R, np.asarray(robot.chart_centre, dtype=float), str(robot.chart), field,
                       what=f"the tool orientation at {field}")


def chart_goal(robot: Robot, q_start: object, goal: PoseGoal | Mapping) -> np.ndarray:
    """The task coordinates ``x = (p, φ)`` (6,) of a pose goal for ``robot``.

    ``(p_s, R_s) = robot.tip_pose(q_start)`` is the start pose; the goal pose ``(p, R)`` is
    :meth:`PoseGoal.resolve` of it; ``φ = chart_coordinates(R, robot.chart_centre,
    robot.chart)`` (wherever the robot's chart is centred — the planner centres it at
    ``q_singular``). A robot whose task is the tip position alone (3 coordinates) takes
    goals without an orientation and gets ``x = p`` (3,).

    Args:
        robot: a robot with a spatial tip frame (a pose robot, or a position robot).
        q_start: the start configuration (n,) [rad] or the name of a named configuration.
        goal: a :class:`PoseGoal` or a mapping for :meth:`PoseGoal.from_mapping`.

    Raises:
        InvalidInput: a bad goal; an orientation farther from the chart centre than the
            chart reaches (180° for the quaternion chart, 90° for the skew chart), naming
            the angle in degrees; a planar robot, or an orientation for a position robot.
    """
    if not isinstance(goal, PoseGoal):
        goal = PoseGoal.from_mapping(goal)
    field = f"goal.{goal.orientation}" if goal.orientation else "goal"
    if robot.tip is None:
        raise InvalidInput(f"goal: robot {robot.name} has no spatial tip frame (Robot.tip), so a pose goal does "
                           f"not apply; allowed: a plain list of {robot.n_task} task coordinates "
                           f"({', '.join(robot.task_names)})", field="goal")
    p_s, R_s = robot.tip_pose(robot.configuration(q_start, "q_start"))
    p, R = goal.resolve(p_s, R_s)
    if robot.chart is None:
        if goal.orientation is not None or robot.n_task != 3:
            raise InvalidInput(f"{field}: robot {robot.name} has task {', '.join(robot.task_names)} (no "
                               f"orientation); allowed: a goal with a position only", field=field)
        return np.array(p, dtype=float)
    R0, chart = _pose_chart(robot, field)
    _check_orientation(R, R0, chart, field)
    return np.concatenate([p, chart_coordinates(R, R0, chart)])


def check_chart_goal(robot: Robot, x: object, *, field: str = "goal") -> np.ndarray:
    """A plain chart goal (the robot's ``m`` task coordinates) checked, as a float array (m,).

    For a pose robot ``x = (p [m], φ)`` and ``φ`` must lie inside the chart: ``|φ| < 2``
    (quaternion chart, ``φ = 2 sin(θ/2)·k``) or ``|φ| < 1`` (skew chart, ``φ = sin θ·k``).
    ``φ`` is not an angle; a value outside the chart is most often degrees or radians typed
    in place of chart coordinates, and the message says so.

    Raises:
        InvalidInput: not ``m`` finite numbers, or ``φ`` outside the chart.
    """
    m = robot.n_task
    out = np.array(as_vector(x, m, field, allowed=f"{m} finite numbers ({', '.join(robot.task_names)})"))
    if robot.chart is None or m != 6:
        return out
    _, chart = _pose_chart(robot, field)
    phi = out[3:]
    size = float(np.linalg.norm(phi))
    limit = _CHART_LIMIT[chart]
    if size >= limit:
        raise InvalidInput(f"{field}: the orientation coordinates φ = {fmt_vec(phi)} have |φ| = {size:.4g}, "
                           f"outside the chart (allowed: |φ| < {limit:g}); {_CHART_FORMULA[chart]} is not an "
                           f"angle: write the orientation as rpy, quaternion or rotvec", field=field)
    return out


def pose_of_chart(robot: Robot, x: object) -> tuple[np.ndarray, np.ndarray]:
    """The pose ``(p (3,) [m], R (3, 3))``, base frame, of chart coordinates ``x = (p, φ)`` (6,).

    ``R = chart_rotation(φ, robot.chart_centre, robot.chart) = R0 · exp([θ k]×)`` with
    ``θ = 2 asin(|φ|/2)`` (quaternion chart) or ``asin |φ|`` (skew), ``k = φ / |φ|``.
    Report it with :func:`rotation_to_rpy`, :func:`rotation_to_quaternion` or
    :func:`rotation_to_rotvec`.

    Raises:
        InvalidInput: not a pose robot, not 6 finite numbers, or ``φ`` outside the chart.
    """
    R0, chart = _pose_chart(robot, "x")
    x = check_chart_goal(robot, x, field="x")
    return x[:3].copy(), chart_rotation(x[3:], R0, chart)
