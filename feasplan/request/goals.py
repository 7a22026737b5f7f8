"""Goals of an exit: task coordinates in a chart, a pose as people write it, or an escape
from the singular region."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InvalidInput
from ..robots.orientation import chart_coordinates
from ..robots.robot import Robot
from ..util.arrays import as_vector, is_number, short_repr
from .pose_goals import PoseGoal, chart_goal, check_chart_goal, pose_of_chart
from .settings import task_words

__all__ = ["EscapeGoal", "SERVO_CONDITION_NUMBER", "START_RTOL", "goal_in_chart"]

START_RTOL = 1e-6
"""A track trajectory must start within ``START_RTOL·max(1, ‖f(q_singular)‖)`` of
``f(q_singular)``; an exit goal must be farther than that from it."""


def goal_in_chart(given: Robot, robot: Robot, value: object, q0: np.ndarray) -> np.ndarray:
    """The chart goal of ``robot`` (centred at ``q0``) for ``value``: a pose goal
    (:class:`~feasplan.request.pose_goals.PoseGoal` or its mapping), or task coordinates in the
    chart of the robot the caller gave (``given``: what its ``fk`` returns), re-expressed in
    the centred chart when the two charts differ."""
    m = robot.n_task
    if isinstance(value, (PoseGoal, Mapping)):
        goal = chart_goal(robot, q0, value)
    else:
        goal = as_vector(value, m, "goal", allowed=f"{m} finite numbers ({task_words(robot)}), or a pose "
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
        d = as_vector(self.direction, m, "goal.escape.direction", allowed=f"{m} finite numbers ({task_words(robot)})")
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
