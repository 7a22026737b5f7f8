r"""The closed-loop SVD law of Section 5.

.. math::  w = J^{-1}\big(\dot ξ + K(t)(ξ - x)\big),\qquad
           K(t) = U(0)\,\mathrm{diag}(k_1, …, k_{n-1}, k_n(t))\,U(0)^T,

with constant ``k_i`` and ``k_n(t) = c·min(t, T)``: the gain along the degenerate
direction ``u_n(0)`` vanishes at the singularity. Where ``σ_n`` is numerically zero the
law uses its limit (docs/method.md §4):

- on a formula trajectory (a track), in time: the root of eq. 7 with ``ẋ`` the corrected
  velocity ``ξ̇ + K e`` and ``ÿ_n = u_nᵀ ξ̈ + c·u_n(0)ᵀ e`` (the derivative of
  ``k_n(t) u_n(0)ᵀe``);
- on a planned path, which is at rest at its singular end (``ṡ = 0``), in the path
  parameter like the open loop: ``w = ṡ·w_s + J0⁺(K e)_⊥`` with ``w_s`` the root of eq. 7
  for ``P'(s)``, ``P''(s)`` on the branch, and ``(K e)_⊥`` the correction without its
  ``u_n`` part (whose gain ``k_n`` is 0 there). In time, ``ξ̇`` and ``u_nᵀξ̈`` vanish
  together at rest, so the feedback of a round-off error (``c·u_n(0)ᵀe``, ~1e−14) would
  decide the root, and with it the side of the singular set the arm leaves on.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..analysis.singularity import analyze_in_chart
from ..analysis.svd import svd
from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.reference import ReferenceSample
from ..util.arrays import as_vector
from .base import Controller

__all__ = ["ClosedLoop", "gain_matrix"]


def gain_matrix(U0: np.ndarray, k: np.ndarray, c: float, T: float, t: float) -> np.ndarray:
    """``K(t) = U0 diag(k_1…k_{n−1}, c·min(t, T)) U0ᵀ``, shape ``(m, m)`` [1/s]."""
    diag = np.array(list(k[:-1]) + [c * min(max(t, 0.0), T)])
    return (U0 * diag) @ U0.T


class ClosedLoop(Controller):
    """Section 5: tracking with error feedback whose degenerate gain starts at zero.

    Args:
        robot: the robot.
        q_singular: the singular configuration whose ``U(0)`` shapes ``K``, shape ``(n,)``.
        k: gains ``k_1 … k_n`` [1/s]; ``k_n`` is replaced by ``k_n(t)`` (a sequence of
            ``n`` numbers; the last entry is ignored) or a single number for all.
        c: slope of ``k_n(t) = c·min(t, T)`` [1/s²].
        T: time after which ``k_n`` stays at ``c·T`` [s].
        branch: the root of eq. 7 to leave on.
        end_time: for an approach, the time the singularity is reached: the gain then
            uses ``k_n = c·min(end_time − t, T)`` so that it vanishes on arrival.
        start_time: for an exit, the time it leaves the singularity (0 unless a phase
            comes first): ``k_n = c·min(t − start_time, T)``.
        planned: the reference is a planned path, at rest at its singular end: the limit
            form is taken in the path parameter (see the module docstring).
    """

    name = "closed_loop"

    def __init__(self, robot: Robot, q_singular: np.ndarray, k: float | Sequence[float] = 10.0,
                 c: float = 50.0, T: float = 0.2, branch: int = 1,
                 end_time: float | None = None, start_time: float = 0.0, planned: bool = False) -> None:
        super().__init__(robot)
        n = robot.n_joints
        k_arr = np.full(n, float(k)) if np.isscalar(k) else as_vector(k, n, "gains.k")
        if np.any(k_arr < 0) or not np.isfinite(c) or c < 0 or not np.isfinite(T) or T <= 0:
            raise InvalidInput(f"verify.gains: need k ≥ 0, c ≥ 0 and T > 0, got k = {k_arr.tolist()}, "
                               f"c = {c}, T = {T}")
        self.k, self.c, self.T = k_arr, float(c), float(T)
        self.branch = 1 if branch >= 0 else -1
        self.end_time = end_time
        self.start_time = float(start_time)
        self.planned = bool(planned)
        self.U0 = analyze_in_chart(robot, q_singular).U
        self.u_n0 = self.U0[:, -1]

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        x, jac = self.robot.fk_jacobian_unchecked(q)
        e = ref.x - x
        tau = t - self.start_time if self.end_time is None else self.end_time - t  # time from the singularity
        K = gain_matrix(self.U0, self.k, self.c, self.T, tau)
        v = ref.xd + K @ e
        U, s, V = svd(jac)
        if not self.numerically_singular(s):
            w = V @ ((U.T @ v) / s)
            if not self.planned:
                self._remember(w, 1.0)
            elif ref.sd != 0:  # the direction in the path parameter, as the limit form compares it
                self._remember(w / ref.sd, ref.sd)
            return w
        if self.planned:
            w_s = self._limit(q, ref.x_s, ref.x_ss, ref.sd, self.branch)
            self._remember(w_s, ref.sd)
            u = U[:, -1]
            correction = K @ e
            correction = correction - (u @ correction) * u
            return ref.sd * w_s + V[:, :-1] @ ((U[:, :-1].T @ correction) / s[:-1])
        # limit form in time: P' = ξ̇ + K e, u_nᵀ(ξ̈ + c e) with k_n'(t) = c for t < T
        gain_rate = (self.c if self.end_time is None else -self.c) if tau < self.T else 0.0
        ydd = ref.xdd + gain_rate * (self.u_n0 @ e) * self.u_n0
        if np.linalg.norm(v) == 0 and np.linalg.norm(ydd) == 0:
            return np.zeros(self.robot.n_joints)
        w = self._limit(q, v, ydd, 1.0, self.branch)
        self._remember(w, 1.0)
        return w
