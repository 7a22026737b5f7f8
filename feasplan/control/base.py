r"""The controller interface and the SVD pieces the laws share.

A controller maps ``(t, q, reference sample)`` to a joint velocity ``w = q̇`` [rad/s].
Laws are evaluated in the reference's path parameter ``s`` and scaled by ``ṡ``
(``w = ṡ·w_s``), so a plan that starts from rest in joint space (``ṡ(0) = 0``) keeps a
regular limit (docs/method.md §6).

*Numerically singular* means ``σ_n ≤ RANK_RTOL·σ₁`` (:data:`feasplan.analysis.singularity.RANK_RTOL`):
there the ratio ``u_nᵀξ̇/σ_n`` is 0/0 to working precision and the laws use their limit
form — the root of eq. 7 on the branch being followed (:func:`limit_velocity`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from ..analysis.cache import analyze_in_chart_cached
from ..analysis.corank import lost_directions
from ..analysis.singularity import Singularity
from ..analysis.svd import NEAR_SINGULAR_RTOL, RANK_RTOL
from ..robots.robot import Robot
from ..trajectory.reference import ReferenceSample

__all__ = ["Controller", "CompiledSteps", "StageData", "limit_velocity"]

class StageData(NamedTuple):
    """The planned reference at every stage time of ``N`` fixed steps (step-major).

    Attributes:
        s: the path parameter ``s``, shape ``(N·stages,)``.
        sd: ``ṡ``, shape ``(N·stages,)``.
        x_s: ``P'(s)``, shape ``(N·stages, m)``.
    """

    s: np.ndarray
    sd: np.ndarray
    x_s: np.ndarray


CompiledSteps = Callable[[np.ndarray, np.ndarray, StageData, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""``(q0 (n,), steps (N,), stages: StageData, A, B) → (q (N, n), w (N, n))``: ``N`` fixed steps of a
Runge–Kutta tableau ``(A, B)`` in one call (:mod:`feasplan.control.compiled`, and
:meth:`JointTracking.compiled_steps <feasplan.control.joint_tracking.JointTracking.compiled_steps>`)."""



def limit_velocity(robot: Robot, q: np.ndarray, x_s: np.ndarray, ydd: np.ndarray,
                   branch: int, previous: np.ndarray | None, start: np.ndarray | None = None,
                   analyze: Callable[..., Singularity] = analyze_in_chart_cached) -> np.ndarray:
    r"""The joint velocity (per unit of path parameter) at a numerically singular ``q``.

    Theorem 4.1's limit: ``w_s = J0⁺ P' + z v_n`` with ``z`` a root of eq. 7,
    ``a z² + (P'ᵀB) z + P'ᵀCP' = u_nᵀ P''``, where ``P'`` (projected on ``Im J0``) and
    ``P''`` are the path derivatives. The root is chosen for continuity with
    ``previous`` (the last joint velocity direction, if any), else by ``branch``
    (``+1``: the larger root in canonical signs, see :mod:`feasplan.analysis.singularity`).

    Args:
        robot: the robot.
        q: configuration, shape ``(n,)``.
        x_s: ``P'(s)``, shape ``(m,)``.
        ydd: ``P''(s)`` (already including any feedback terms), shape ``(m,)``.
        branch: ``+1`` or ``−1``.
        previous: the last velocity direction ``w_s`` used, shape ``(n,)``, or ``None``.
        start: where two or more singular values are numerically zero (rank ``≤ n − 2``), or
            on a redundant arm: the plan's ``w(0)`` (its branch), used when there is no
            ``previous``.
        analyze: ``analyze_in_chart`` or a cache of it (by default the per-robot one of
            :func:`~feasplan.analysis.cache.analyze_in_chart_cached`).

    Returns:
        ``w_s``, shape ``(n,)``. At rank ``≤ n − 2`` the vector form of eq. 7,
        ``U0ᵀP'' = F(z)`` (:meth:`~feasplan.analysis.corank.LostDirections.limit_velocity`),
        solved nearest ``previous`` (else ``start``).
    """
    sv = np.linalg.svd(robot.jacobian_unchecked(q), compute_uv=False)
    if int(np.sum(sv <= RANK_RTOL * sv[0])) >= 2 or robot.n_task < robot.n_joints:
        lost = lost_directions(analyze(robot, q))
        return lost.limit_velocity(x_s, ydd, previous if previous is not None else start)
    s0 = analyze(robot, q, assume_rank=robot.n_joints - 1)
    u = s0.u_n
    xd = x_s - (u @ x_s) * u
    base = s0.pinv @ xd
    roots = s0.eq7_roots(xd, float(u @ ydd))
    cands = {k: base + z * s0.v_n for k, z in roots.items()}
    if previous is not None and np.linalg.norm(previous) > 0:
        return min(cands.values(), key=lambda w: float(np.linalg.norm(w - previous)))
    return cands[1 if branch >= 0 else -1]


class Controller(ABC):
    """A Cartesian control law ``w = q̇`` from time, configuration and reference.

    Attributes:
        name: short identifier (``open_loop``, ``closed_loop``, …).
    """

    name: str = "controller"

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self._previous: np.ndarray | None = None
        self.start_velocity: np.ndarray | None = None  # w(0) of a plan from rank ≤ n − 2

    def reset(self) -> None:
        """Forget the history (call before a new simulation)."""
        self._previous = None

    @abstractmethod
    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        """Joint velocity ``w``, shape ``(n,)`` [rad/s]."""

    def compiled_steps(self) -> CompiledSteps | None:
        """This law's compiled stepper for DOP853's fixed steps on a planned reference, or
        ``None``: the Python law takes every step (the default)."""
        return None

    def phases(self) -> tuple[Controller, ...]:
        """The laws of the plan's phases, phase ``k`` for ``k ≤ s < k + 1`` (one: this law)."""
        return (self,)

    @property
    def solves_the_task(self) -> bool:
        """The law inverts the task Jacobian (its compiled steps hand over near a singular
        arrival, :func:`~feasplan.simulation.simulator._regular_prefix`)."""
        return True

    def _remember(self, w_s: np.ndarray, sd: float) -> None:
        """Keep the direction of motion in time (for root continuity at a singularity)."""
        if sd > 0:
            self._previous = w_s
        elif sd < 0:
            self._previous = -w_s

    def _limit(self, q: np.ndarray, x_s: np.ndarray, x_ss: np.ndarray, sd: float,
               branch: int) -> np.ndarray:
        prev = None if self._previous is None or sd == 0 else self._previous * np.sign(sd)
        return limit_velocity(self.robot, q, x_s, x_ss, branch, prev, self.start_velocity)

    @staticmethod
    def clearly_regular(det: float, frobenius_sq: float, n: int) -> bool:
        """A sufficient test for ``σ_n > NEAR_SINGULAR_RTOL·σ₁`` without an SVD.

        ``|det J| = ∏σ_i ≤ σ_n σ₁^{n−1} ≤ σ_n ‖J‖_F^{n−1}``, so
        ``|det J| > NEAR_SINGULAR_RTOL ‖J‖_F^n`` implies ``σ_n > NEAR_SINGULAR_RTOL·σ₁``; there
        ``J⁻¹ξ̇`` is computed by LU (same result as the SVD basis, to rounding).

        Args:
            det: ``det J``.
            frobenius_sq: ``‖J‖_F²``.
            n: the size of ``J``.
        """
        return abs(det) > NEAR_SINGULAR_RTOL * frobenius_sq ** (n / 2)

    @staticmethod
    def numerically_singular(s: np.ndarray) -> bool:
        """``σ_n ≤ RANK_RTOL·σ₁``."""
        return bool(s[-1] <= RANK_RTOL * s[0])
