r"""Joint-space tracking of a planned joint path: the law of a self-motion phase.

During a self-motion the pose is fixed, ``ξ̇ = 0``, so a task-space law (open or closed
loop) commands ``w = 0`` and cannot see the motion (docs/method.md §7). The plan's own
joint path is followed instead:

.. math::  w = Q'(s)\,\dot s + k\,(Q(s) - q),

with ``Q(s)`` the planned joint path and ``s(t)`` the reference's path parameter; ``k = 0``
(open loop) replays the plan, ``k > 0`` [1/s] pulls a perturbed start back onto it.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.paths import Path
from ..trajectory.reference import ReferenceSample
from .base import Controller

__all__ = ["JointTracking"]


class JointTracking(Controller):
    """Follow a joint path ``Q(s)`` along the reference's ``s(t)``.

    Args:
        robot: the robot.
        joint_path: ``Q(s)`` in the same parameter as the reference trajectory's path.
        k: feedback gain [1/s], ≥ 0.
    """

    name = "joint_tracking"

    def __init__(self, robot: Robot, joint_path: Path, k: float = 0.0) -> None:
        super().__init__(robot)
        if joint_path.dim != robot.n_joints or not (np.isfinite(k) and k >= 0):
            raise InvalidInput(f"joint tracking needs a joint path of {robot.n_joints} joints and k ≥ 0")
        self.joint_path, self.k = joint_path, float(k)

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        q_ref, q_s, _ = self.joint_path.evaluate(ref.s)
        return q_s * ref.sd + self.k * (q_ref - q)
