r"""Baselines users reach for today, to compare with the SVD laws.

- :class:`PseudoInverse`: ``w = J⁺(ξ̇ + k e)`` with the pseudo-inverse truncated at the rank
  tolerance (numpy's ``pinv`` with ``rcond``); at a singularity it has no component along
  ``u_n``, so the robot does not leave along the degenerate direction.
- :class:`DampedLeastSquares`: ``w = Jᵀ(JJᵀ + λ²I)⁻¹(ξ̇ + k e)`` (Wampler; Nakamura &
  Hanafusa), with ``k = 0`` for the pure feed-forward variant.
- :class:`JParse`: J-PARSE (Guptasarma, Strong, Zhen & Kennedy, "J-PARSE: Jacobian-based
  Projection Algorithm for Resolving Singularities Effectively", arXiv 2505.00306, 2025;
  the formula of their ``jparse_robotics.JParseCore.compute``).
"""

from __future__ import annotations

import numpy as np

from ..analysis.svd import RANK_RTOL
from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.reference import ReferenceSample
from .base import Controller

__all__ = ["PseudoInverse", "DampedLeastSquares", "JParse", "jparse_inverse"]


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


def jparse_inverse(jac: np.ndarray, gamma: float = 0.1, gain: float = 1.0) -> np.ndarray:
    r"""J-PARSE's inverse of ``jac`` (shape ``(m, n)``), shape ``(n, m)``.

    With ``J = UΣVᵀ`` and the singular directions ``S = {i : σ_i ≤ γσ₁}``:

    .. math:: J_\text{parse} = J_s^+ \big(P + Φ\big),\quad
              J_s = U\,\mathrm{diag}(\max(σ_i, γσ_1))\,V^T,\quad
              P = \sum_{i \notin S} u_i u_i^T,\quad
              Φ = k\sum_{i \in S} \frac{σ_i}{γσ_1}\, u_i u_i^T .

    The "safety" Jacobian ``J_s`` caps the joint speeds; a command along a singular direction
    ``u_i`` passes with the weight ``σ_i/(γσ₁)`` — zero where ``σ_i = 0``: at an exact
    singularity J-PARSE, like damping, does not move along the lost direction.
    """
    U, s, Vt = np.linalg.svd(jac)
    r = s.size
    top = float(s[0])
    singular = s <= gamma * top
    safety = np.maximum(s, gamma * top)
    weights = np.where(singular, gain * s / (gamma * top), 1.0)
    Ur = U[:, :r]
    return (Vt[:r].T / safety) @ Ur.T @ (Ur * weights) @ Ur.T


class JParse(Controller):
    """``w = J_parse(ξ̇ + k(ξ − x))`` (:func:`jparse_inverse`).

    Args:
        robot: the robot.
        gamma: the singular threshold ``γ ∈ (0, 1)`` (J-PARSE's default 0.1).
        gain: ``k_p`` of the singular directions (J-PARSE's default 1).
        k: feedback gain [1/s].
    """

    name = "jparse"

    def __init__(self, robot: Robot, gamma: float = 0.1, gain: float = 1.0, k: float = 0.0) -> None:
        super().__init__(robot)
        if not (0 < gamma < 1) or not (np.isfinite(gain) and gain >= 0) or not (np.isfinite(k) and k >= 0):
            raise InvalidInput(f"jparse needs 0 < γ < 1, gain ≥ 0, k ≥ 0; got γ = {gamma}, gain = {gain}, k = {k}")
        self.gamma, self.gain, self.k = float(gamma), float(gain), float(k)

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        x, jac = self.robot.fk_jacobian_unchecked(q)
        return jparse_inverse(jac, self.gamma, self.gain) @ (ref.xd + self.k * (ref.x - x))
