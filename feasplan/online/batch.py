r"""Many arms served at once: :class:`ServoBatch`, with numpy arrays ``(N, n)``.

A simulator steps ``N`` environments together (Isaac Lab's
``DifferentialIKController.compute(ee_pos, ee_quat, jacobian, joint_pos)`` takes ``(N, …)``
tensors and returns ``(N, n)`` joint targets). :meth:`ServoBatch.step` takes the joint states
``(N, n)`` and twists ``(N, m)`` and returns the next joint states.

Each arm is its own :class:`~feasplan.online.servo.Servo` — its reference, chart and
history — stepped in turn, so a cycle of ``N`` arms costs ``N`` servo cycles (~0.1 ms each
off the singular set) and the results are those of ``N`` separate servos
(``tests/online/test_batch.py`` checks it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..robots.limits import JointLimits
from ..robots.robot import Robot
from .servo import Servo
from .step import ServoStep

__all__ = ["ServoBatch", "BatchStep"]


@dataclass(frozen=True)
class BatchStep:
    """One cycle of ``N`` arms.

    Attributes:
        q, qd, qdd: the next joint positions [rad], velocities [rad/s] and mean accelerations
            [rad/s²], each ``(N, n)``.
        status: the :class:`~feasplan.online.step.ServoStatus` codes, ``(N,)`` of ``str``.
        scale: ``(N,)``, as :attr:`ServoStep.scale <feasplan.online.step.ServoStep.scale>`.
        task_error: ``(N,)`` [task units].
        steps: the arms' :class:`~feasplan.online.step.ServoStep` objects, for the rest.
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    status: np.ndarray
    scale: np.ndarray
    task_error: np.ndarray
    steps: tuple[ServoStep, ...]


class ServoBatch:
    """``N`` servos of one robot model, stepped together.

    Args:
        robot: the robot (every arm).
        count: ``N``.
        limits, dt, frame, gain, branch, substeps, compiled: as :class:`~feasplan.online.servo.Servo`.
    """

    def __init__(self, robot: Robot, count: int, limits: JointLimits | None = None, dt: float = 0.002,
                 **options: object) -> None:
        if not (isinstance(count, (int, np.integer)) and 1 <= count <= 100_000):
            raise InvalidInput(f"count: {count!r}; allowed: an integer 1 … 100000 (the number of arms)")
        self.servos = [Servo(robot, limits, dt, **options) for _ in range(int(count))]
        self.robot = robot

    @property
    def count(self) -> int:
        """``N``."""
        return len(self.servos)

    def reset(self, q: object | None = None, qd: object | None = None, arms: object | None = None) -> None:
        """Reset every arm (or the indices ``arms``) at ``q`` ``(N, n)`` (or the arms' rows)."""
        index = range(self.count) if arms is None else [int(i) for i in np.atleast_1d(arms)]
        q_all = None if q is None else self._array(q, "q", len(index))
        qd_all = None if qd is None else self._array(qd, "qd", len(index))
        for row, i in enumerate(index):
            self.servos[i].reset(None if q_all is None else q_all[row], None if qd_all is None else qd_all[row])

    def _array(self, value: object, name: str, rows: int, width: int | None = None) -> np.ndarray:
        width = self.robot.n_joints if width is None else width
        array = np.asarray(value, dtype=float)
        if array.shape != (rows, width) or not np.all(np.isfinite(array)):
            raise InvalidInput(f"{name}: expected a finite array of shape ({rows}, {width}), got shape "
                               f"{array.shape}")
        return array

    def step(self, q: object, qd: object, twist: object) -> BatchStep:
        """One cycle of every arm: ``q``, ``qd`` ``(N, n)``, ``twist`` ``(N, m)``."""
        N, n, m = self.count, self.robot.n_joints, self.robot.n_task
        q, qd = self._array(q, "q", N), self._array(qd, "qd", N)
        twist = self._array(twist, "twist", N, m)
        steps = [servo.step(q[i], qd[i], twist[i]) for i, servo in enumerate(self.servos)]
        return BatchStep(q=np.array([s.q for s in steps]).reshape(N, n),
                         qd=np.array([s.qd for s in steps]).reshape(N, n),
                         qdd=np.array([s.qdd for s in steps]).reshape(N, n),
                         status=np.array([s.status.value for s in steps]),
                         scale=np.array([s.scale for s in steps]),
                         task_error=np.array([s.task_error for s in steps]),
                         steps=tuple(steps))

