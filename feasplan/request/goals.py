"""Goals of an exit: task coordinates in a chart, a pose as people write it, or an escape
from the singular region."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..robots.orientation import chart_coordinates
from ..robots.robot import Robot
from ..util.arrays import as_vector, is_number, short_repr
from ..util.values import set_fields
from .defaults import SERVO_CONDITION_NUMBER
from .pose_goals import PoseGoal, chart_goal, check_chart_goal, pose_of_chart
from .settings import Choice, task_words

__all__ = ["EscapeGoal", "GoalChart", "START_RTOL", "goal_in_chart", "is_escape_mapping"]

START_RTOL = 1e-6
"""A track trajectory must start within ``START_RTOL·max(1, ‖f(q_singular)‖)`` of
``f(q_singular)``; an exit goal must be farther than that from it."""


class GoalChart(Choice):
    """The chart a goal given as task coordinates is written in (6-DOF orientation ``φ``).

    - ``robot``: what the robot passed to the request returns from ``fk`` (the Python
      API's default: ``robot.fk(q)`` offset by the motion is a goal);
    - ``q_singular``: the chart centred at the pose of ``q_singular``, where ``φ = 0`` is its
      orientation (what a problem file writes, and what a request stores).

    The two differ only for robots whose orientation chart has a centre other than
    ``q_singular``'s pose.
    """

    ROBOT = "robot"
    Q_SINGULAR = "q_singular"


def goal_in_chart(given: Robot, robot: Robot, value: object, q0: np.ndarray,
                  chart: GoalChart = GoalChart.ROBOT) -> np.ndarray:
    """The chart goal of ``robot`` (centred at ``q0``) for ``value``: a pose goal
    (:class:`~feasplan.request.pose_goals.PoseGoal` or its mapping), or task coordinates in
    ``chart`` (``robot``: the chart of ``given``, the robot the caller gave, re-expressed in
    the centred chart when the two differ; ``q_singular``: the centred chart already)."""
    m = robot.n_task
    if isinstance(value, PoseGoal):
        goal = chart_goal(robot, q0, value)
    elif isinstance(value, Mapping):
        goal = chart_goal(robot, q0, PoseGoal.from_mapping(value))
    else:
        goal = as_vector(value, m, "goal", allowed=f"{m} finite numbers ({task_words(robot)}), or a pose "
                                                  "{position, rpy | quaternion | rotvec, relative, frame}")
        if robot.chart_centre is not None:
            source = robot if chart is GoalChart.Q_SINGULAR else given
            goal = check_chart_goal(source, goal)  # degrees typed into φ: refused here, not a hang
            if source.chart_centre is not None and not np.allclose(source.chart_centre, robot.chart_centre,
                                                                     atol=1e-14):
                p, R = pose_of_chart(source, goal)
                goal = np.concatenate([p, chart_coordinates(R, robot.chart_centre, robot.chart)])
    f0 = robot.fk(q0)
    with np.errstate(over="ignore"):
        gap = float(np.linalg.norm(goal - f0))
    if gap <= START_RTOL * max(1.0, float(np.linalg.norm(f0))):
        raise InvalidInput(f"goal: is the singular pose f(q_singular) itself, got {short_repr(value)}; "
                           "allowed: a goal away from f(q_singular)", field="goal")
    return goal


def is_escape_mapping(value: object) -> bool:
    """``{"escape": …}``: an escape goal written as a mapping."""
    return isinstance(value, Mapping) and "escape" in value


@dataclass(frozen=True, init=False)
class EscapeGoal:
    """Leave the singular region: the fastest exact motion that ends at rest where the
    condition number ``κ = σ₁/σ_min`` of the geometric Jacobian (base-frame linear and
    angular velocity, what MoveIt Servo measures) is at most ``condition_number`` — the
    point where Servo or a resolved-rate controller can take over.

    Attributes:
        condition_number: the largest ``κ`` allowed at the end (> 1).
        direction: the task direction to move in, shape ``(m,)``, unit length once checked
            against a robot (:meth:`checked`) (``None``: the feasible direction
            ``sign(a)·u_n``, or ``u_n`` through the self-motion where ``a = 0``).
        hold_orientation: keep the tool orientation (6-DOF): move the position only.
    """

    condition_number: float
    direction: np.ndarray | None
    hold_orientation: bool

    def __init__(self, condition_number: float = SERVO_CONDITION_NUMBER,
                 direction: Sequence[float] | np.ndarray | None = None, hold_orientation: bool = False) -> None:
        k = condition_number
        if not is_number(k) or not np.isfinite(float(k)) or float(k) <= 1.0:
            raise InvalidInput(f"goal.escape.condition_number: must be a number above 1, got {short_repr(k)}; "
                               f"allowed: e.g. {SERVO_CONDITION_NUMBER:g} (MoveIt Servo's slow-down threshold)",
                               field="goal.escape.condition_number")
        if not isinstance(hold_orientation, (bool, np.bool_)):
            raise InvalidInput(f"goal.escape.hold_orientation: must be true or false, got "
                               f"{short_repr(hold_orientation)}", field="goal.escape.hold_orientation")
        set_fields(self, condition_number=float(k),
                   direction=None if direction is None else np.asarray(direction, dtype=float),
                   hold_orientation=bool(hold_orientation))

    @classmethod
    def from_mapping(cls, data: object) -> EscapeGoal:
        """An escape goal from ``{"escape": {condition_number, direction, hold_orientation}}``
        (the shape checked by :class:`~feasplan.request.sections.EscapeGoalModel`)."""
        from .sections import EscapeGoalModel, parse_section

        if isinstance(data, Mapping) and data.get("escape", {}) is None:
            data = {**data, "escape": {}}  # {escape: null}: the defaults
        return cls.from_model(parse_section(EscapeGoalModel, data, "goal").escape)

    @classmethod
    def from_model(cls, model) -> EscapeGoal:
        """An escape goal from a validated :class:`~feasplan.request.sections.EscapeModel`."""
        return cls(model.condition_number, model.direction, model.hold_orientation)

    def checked(self, robot: Robot) -> EscapeGoal:
        """This goal with its direction checked against ``robot`` (unit length)."""
        if self.direction is None:
            if self.hold_orientation and robot.n_task != 6:
                raise InvalidInput("goal.escape.hold_orientation: needs a pose robot (6 task coordinates)",
                                   field="goal.escape.hold_orientation")
            return self
        m = robot.n_task
        d = as_vector(self.direction, m, "goal.escape.direction", allowed=f"{m} finite numbers ({task_words(robot)})")
        peak = float(np.max(np.abs(d)))  # scaled first: ‖[−1e300, 1e300]‖ overflows to inf
        if peak == 0:
            raise InvalidInput("goal.escape.direction: must not be zero; allowed: a task direction",
                               field="goal.escape.direction")
        d = d / peak
        return EscapeGoal(self.condition_number, d / float(np.linalg.norm(d)), self.hold_orientation)

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"condition_number": self.condition_number}
        if self.direction is not None:
            out["direction"] = np.asarray(self.direction).tolist()
        if self.hold_orientation:
            out["hold_orientation"] = True
        return {"escape": out}
