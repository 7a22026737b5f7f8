r"""Baselines users reach for today, to compare with the SVD laws.

- :class:`PseudoInverse`: ``w = J⁺(ξ̇ + k e)`` with the pseudo-inverse truncated at the rank
  tolerance (numpy's ``pinv`` with ``rcond``); at a singularity it has no component along
  ``u_n``, so the robot does not leave along the degenerate direction.
- :class:`DampedLeastSquares`: ``w = Jᵀ(JJᵀ + λ²I)⁻¹(ξ̇ + k e)`` (Wampler; Nakamura &
  Hanafusa), with ``k = 0`` for the pure feed-forward variant.
"""

from __future__ import annotations

import numpy as np

from ..analysis.svd import RANK_RTOL
from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.reference import ReferenceSample
from .base import Controller

__all__ = ["PseudoInverse", "DampedLeastSquares"]


class PseudoInverse(Controller):
    """``w = J⁺(ξ̇ + k(ξ − x))``; ``rcond`` is the relative cut-off of small σ_i.

    Args:
        robot: the robot.
        k: feedback gain [1/s] (0: feed-forward only).
        rcond: singular values below ``rcond·σ₁`` are treated as zero.
    """

    name = "pseudo_inverse"

    def __init__(self, robot: Robot, k: float = 0.0, rcond: float = RANK_RTOL) -> None:
        super().__init__(robot)
        if k < 0 or not np.isfinite(k):
            raise InvalidInput(f"pseudo_inverse gain k must be ≥ 0, got {k}")
        self.k, self.rcond = float(k), float(rcond)

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        x, jac = self.robot.fk_jacobian_unchecked(q)
        return np.linalg.pinv(jac, rcond=self.rcond) @ (ref.xd + self.k * (ref.x - x))


class DampedLeastSquares(Controller):
    """``w = Jᵀ(JJᵀ + λ²I)⁻¹(ξ̇ + k(ξ − x))``.

    Args:
        robot: the robot.
        damping: ``λ`` [task units].
        k: feedback gain [1/s] (0: without the feedback term).
    """

    name = "damped_least_squares"

    def __init__(self, robot: Robot, damping: float = 1e-2, k: float = 0.0) -> None:
        super().__init__(robot)
        if damping <= 0 or not np.isfinite(damping) or k < 0 or not np.isfinite(k):
            raise InvalidInput(f"damped_least_squares needs λ > 0 and k ≥ 0, got λ = {damping}, k = {k}")
        self.damping, self.k = float(damping), float(k)

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        x, jac = self.robot.fk_jacobian_unchecked(q)
        m = jac.shape[0]
        rhs = ref.xd + self.k * (ref.x - x)
        return jac.T @ np.linalg.solve(jac @ jac.T + self.damping**2 * np.eye(m), rhs)
