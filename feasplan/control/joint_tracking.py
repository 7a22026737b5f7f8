r"""Joint-space tracking of a planned joint path: the law of a self-motion phase.

During a self-motion the pose is fixed, ``ξ̇ = 0``, so a task-space law (open or closed
loop) commands ``w = 0`` and cannot see the motion (docs/method.md §7). The plan's own
joint path is followed instead:

.. math::  w = Q'(s)\,\dot s + k\,(Q(s) - q),

with ``Q(s)`` the planned joint path and ``s(t)`` the reference's path parameter; ``k = 0``
(open loop) replays the plan, ``k > 0`` [1/s] pulls a perturbed start back onto it.

Its stepper (:meth:`JointTracking.compiled_steps`) takes DOP853's fixed steps in numpy: the
joint path is evaluated at every stage at once, and with ``k = 0`` the stages do not depend on
``q`` (``q_{i+1} = q_i + h Σ_j b_j Q'(s_j)ṡ_j``, a sum); with ``k > 0`` each stage is
``Q'ṡ + k(Q − q_stage)``, a few vector operations. The Python law (one call per stage) is the
oracle the tests compare it with.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.paths import Path
from ..trajectory.reference import ReferenceSample
from .base import CompiledSteps, Controller, StageData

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

    @property
    def solves_the_task(self) -> bool:
        """No: it follows the joint path (no solve near a singular arrival)."""
        return False

    def compiled_steps(self) -> CompiledSteps:
        """DOP853's fixed steps in numpy (the module docstring)."""
        return self._steps

    def _steps(self, q0: np.ndarray, steps: np.ndarray, stages: StageData, A: np.ndarray,
               B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ns = A.shape[0]
        N = steps.size
        q_ref, q_s, _ = self.joint_path.evaluate_many(stages.s)
        feed = (q_s * stages.sd[:, None]).reshape(N, ns, -1)  # Q'(s)ṡ at every stage
        reference = q_ref.reshape(N, ns, -1)
        q = np.asarray(q0, float).copy()
        qs, ws = np.empty((N, q.size)), np.empty((N, q.size))
        K = np.empty((ns, q.size))
        k = self.k
        for i in range(N):
            h = steps[i]
            if k == 0.0:
                K = feed[i]
            else:
                for st in range(ns):
                    K[st] = feed[i, st] + k * (reference[i, st] - (q + h * (A[st, :st] @ K[:st])))
            ws[i] = K[0]
            q = q + h * (B @ K)
            qs[i] = q
        return qs, ws
