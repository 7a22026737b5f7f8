r"""The open-loop SVD law of Theorem 4.1 (Section 4).

Away from the singularity, ``w = J(q)⁻¹ ξ̇`` computed in the SVD basis:
``w = V ω`` with ``ω_i = u_i(q)ᵀ ξ̇ / σ_i``. Where ``σ_n`` is numerically zero the last
ratio is 0/0; the law then uses its limit
``ω_n(0) = (α(0) + ū_n(0)ᵀ ξ̇(0)) / β(0)``, evaluated as the root of eq. 7 on the chosen
branch (:func:`feasplan.control.base.limit_velocity`): the two agree (docs/method.md §3) and the
root form needs no time derivatives of the SVD.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from ..analysis.svd import svd
from ..robots.robot import Robot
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
    """

    name = "open_loop"

    def __init__(self, robot: Robot, branch: int = 1, along_singular_set: bool = False) -> None:
        super().__init__(robot)
        self.branch = 1 if branch >= 0 else -1
        self.along_singular_set = bool(along_singular_set)
        self.used_limit = False  # whether the last path_velocity took the limit form

    def path_velocity(self, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        """``w_s = J⁻¹P'(s)`` (or its limit), the joint velocity per unit of ``s``."""
        jac, det, sq = self.robot.jacobian_det_unchecked(q)
        self.used_limit = False
        if self.clearly_regular(det, sq, jac.shape[0]):  # cheap: no SVD, J⁻¹ by LU
            return np.linalg.solve(jac, ref.x_s)
        U, s, V = svd(jac)
        if self.numerically_singular(s):
            self.used_limit = True
            return self._limit(q, ref.x_s, ref.x_ss, ref.sd, self.branch)
        return V @ ((U.T @ ref.x_s) / s)

    def compiled_steps(self) -> CompiledSteps | None:
        """The law stepped in one casadi call (:func:`~feasplan.control.compiled.dop853_open_loop_steps`);
        none along the singular set."""
        return None if self.along_singular_set else partial(dop853_open_loop_steps, self.robot)

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        w_s = self.path_velocity(q, ref)
        self._remember(w_s, ref.sd)
        return ref.sd * w_s
