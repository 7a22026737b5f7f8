r"""The open-loop SVD law of Theorem 4.1 (Section 4).

Away from the singularity, ``w = J(q)⁻¹ ξ̇`` computed in the SVD basis:
``w = V ω`` with ``ω_i = u_i(q)ᵀ ξ̇ / σ_i``. Where ``σ_n`` is numerically zero the last
ratio is 0/0; the law then uses its limit
``ω_n(0) = (α(0) + ū_n(0)ᵀ ξ̇(0)) / β(0)``, evaluated as the root of eq. 7 on the chosen
branch (:func:`feasplan.control.base.limit_velocity`): the two agree (docs/method.md §3) and the
root form needs no time derivatives of the SVD.
"""

from __future__ import annotations

import numpy as np

from ..analysis.svd import ON_SINGULAR_SET_RTOL, svd
from ..robots.robot import Robot
from ..trajectory.paths import Path
from ..trajectory.reference import ReferenceSample
from .base import CompiledSteps, Controller
from .compiled import dop853_open_loop_steps

__all__ = ["OpenLoop"]


class OpenLoop(Controller):
    """Theorem 4.1: exact tracking of a feasible trajectory, continuous at the singularity.

    Args:
        robot: the robot.
        branch: ``+1`` or ``−1``, the root of eq. 7 to leave on (canonical signs).
        along_singular_set: the reference stays on the singular set: the limit form at every
            step, and no compiled stepper (its regular solve has nothing to solve there).
        start_velocity: ``w(0)`` of a plan that leaves a configuration of rank ``≤ n − 2``
            (its branch: the kernel velocity the vector form of eq. 7 starts from), shape
            ``(n,)`` [rad per unit of path parameter].
        kernel_path: the plan's joint path ``q(s)`` of a motion that leaves several lost
            directions: where singular values are below ``ON_SINGULAR_SET_RTOL·σ₁`` the law is
            ``w = V1 Σ1⁻¹ U1ᵀ P' + V0 V0ᵀ q'(s)`` — the task fixes the rest, the plan the kernel
            part, which the task sees only at second order (on a singular set only to ``√ε``,
            docs/method.md §11); the verification then measures whether that kernel motion
            produces the lost part of the task. No compiled stepper.
    """

    name = "open_loop"

    def __init__(self, robot: Robot, branch: int = 1, along_singular_set: bool = False,
                 start_velocity: np.ndarray | None = None, kernel_path: Path | None = None) -> None:
        super().__init__(robot)
        self.branch = 1 if branch >= 0 else -1
        self.along_singular_set = bool(along_singular_set)
        self.start_velocity = None if start_velocity is None else np.asarray(start_velocity, float)
        self.kernel_path = kernel_path
        self.used_limit = False  # whether the last path_velocity took the limit form

    def path_velocity(self, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        """``w_s = J⁻¹P'(s)`` (or its limit), the joint velocity per unit of ``s``. A redundant
        arm (``m < n``): ``J⁺P'`` plus the kernel part of the plan's ``q'(s)`` (``kernel_path``;
        without one, the minimum-norm ``J⁺P'``)."""
        self.used_limit = False
        if self.robot.n_task < self.robot.n_joints:
            U, s, V = svd(self.robot.jacobian_unchecked(q))
            r = int(np.sum(s > ON_SINGULAR_SET_RTOL * s[0]))
            if r < s.size and self.kernel_path is None and self.numerically_singular(s):
                self.used_limit = True
                return self._limit(q, ref.x_s, ref.x_ss, ref.sd, self.branch)
            return self._kernel_fed(U, s, V, r, ref)
        jac, det, sq = self.robot.jacobian_det_unchecked(q)
        if self.clearly_regular(det, sq, jac.shape[0]):  # cheap: no SVD, J⁻¹ by LU
            return np.linalg.solve(jac, ref.x_s)
        U, s, V = svd(jac)
        if self.kernel_path is not None and s[-1] <= ON_SINGULAR_SET_RTOL * s[0]:
            return self._kernel_fed(U, s, V, int(np.sum(s > ON_SINGULAR_SET_RTOL * s[0])), ref)
        if self.numerically_singular(s):
            self.used_limit = True
            if self.along_singular_set:  # eq. 7 leaves z free there and the plan takes z = 0: w = J0⁺P'
                r = s.size - 1
                return V[:, :r] @ ((U[:, :r].T @ ref.x_s) / s[:r])
            return self._limit(q, ref.x_s, ref.x_ss, ref.sd, self.branch)
        return V @ ((U.T @ ref.x_s) / s)

    def _kernel_fed(self, U: np.ndarray, s: np.ndarray, V: np.ndarray, r: int, ref: ReferenceSample) -> np.ndarray:
        """``V1 Σ1⁻¹ U1ᵀ P' + V0 V0ᵀ q'_plan(s)`` at rank ``r`` (the minimum-norm part alone without a plan)."""
        w = V[:, :r] @ ((U[:, :r].T @ ref.x_s) / s[:r])
        if self.kernel_path is None:
            return w
        V0 = V[:, r:]
        return w + V0 @ (V0.T @ self.kernel_path.evaluate(ref.s)[1])

    def compiled_steps(self) -> CompiledSteps | None:
        """The law stepped in one casadi call (:func:`~feasplan.control.compiled.dop853_open_loop_steps`);
        none along the singular set."""
        if self.along_singular_set or self.kernel_path is not None or self.robot.n_task < self.robot.n_joints:
            return None
        robot = self.robot
        return lambda q0, steps, stages, A, B: dop853_open_loop_steps(robot, q0, steps, stages.x_s, stages.sd, A, B)

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        w_s = self.path_velocity(q, ref)
        self._remember(w_s, ref.sd)
        return ref.sd * w_s
