r"""MoveIt Servo's singularity handling, as a :class:`~feasplan.control.Controller`.

The rule, as MoveIt 2 implements it in ``moveit_servo::velocityScalingFactorForSingularity``
(``moveit_ros/moveit_servo/src/utils/common.cpp`` on the rolling/jazzy branches;
``src/utilities.cpp`` on humble; thresholds from ``config/servo_parameters.yaml``:
``lower_singularity_threshold: 17``, ``hard_stop_singularity_threshold: 30``,
``leaving_singularity_threshold_multiplier: 2``; the "leaving" rule from moveit2 PR #620):

1. Commanded twist ``ẋ_c`` (here ``ξ̇ + k(ξ − x)``, Servo's pose-tracking form); base joint
   velocity ``w = J⁺ ẋ_c`` with ``J⁺ = V Σ⁻¹ Uᵀ`` from the SVD of ``J``.
2. Condition number ``κ = σ₁/σₙ``.
3. Towards or away: ``u = U[:, n]`` (the output direction of the smallest singular value);
   take the probe step ``δx = u/100``, ``q' = q + J⁺ δx``; if ``κ(q') ≤ κ(q)`` flip ``u``
   (its SVD sign is arbitrary; after this ``u`` points towards the singularity). The
   command moves towards the singularity iff ``uᵀẋ_c > 0``.
4. Upper threshold: ``hard`` when moving towards; ``lower + (hard − lower)·multiplier``
   (= 43) when moving away.
5. Scale: if ``lower < κ < hard``: ``1 − (κ − lower)/(upper − lower)``; if ``κ ≥ hard``:
   0 (halt) — rolling/jazzy. Humble (``variant="humble"``) halts only for ``κ ≥ upper``
   and leaves ``hard ≤ κ < upper`` unscaled while moving away.
6. Servo then scales the whole joint velocity down uniformly so that every joint is within
   its speed limit (``jointLimitVelocityScalingFactor``), when limits are given.

Departures, each forced by the exact singularity the benchmark starts from: Servo's
``Σ⁻¹`` is infinite when ``σₙ = 0``; here ``J⁺`` is truncated at
:data:`~feasplan.analysis.singularity.RANK_RTOL` (``w`` has no component along ``u_n`` there, and
the halt makes the velocity zero either way), and ``κ = ∞`` when ``σₙ = 0``. At an
exact singularity ``κ = ∞ ≥ hard`` (and ``≥ upper``): both variants halt, whatever the
direction of the command.
"""

from __future__ import annotations

import numpy as np

from ..analysis.svd import RANK_RTOL, svd
from ..control.base import Controller
from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.reference import ReferenceSample

__all__ = ["ServoSingularityScaling", "LOWER_THRESHOLD", "HARD_STOP_THRESHOLD",
           "LEAVING_MULTIPLIER", "PROBE_SCALE"]

LOWER_THRESHOLD = 17.0
"""``lower_singularity_threshold``: Servo starts to decelerate above this ``κ``."""

HARD_STOP_THRESHOLD = 30.0
"""``hard_stop_singularity_threshold``: Servo halts at this ``κ``."""

LEAVING_MULTIPLIER = 2.0
"""``leaving_singularity_threshold_multiplier``: the deceleration band is this much wider
when the command moves away from the singularity."""

PROBE_SCALE = 100.0
"""Servo's look-ahead step is ``u/PROBE_SCALE`` in task space."""


def _condition(s: np.ndarray) -> float:
    """``σ₁/σₙ`` (``inf`` when ``σₙ = 0``), never raising."""
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


class ServoSingularityScaling(Controller):
    """``w = scale(κ, direction)·J⁺(ξ̇ + k(ξ − x))``, MoveIt Servo's singularity rule.

    Args:
        robot: the robot.
        k: feedback gain of the commanded twist [1/s].
        lower, hard_stop, leaving_multiplier: Servo's three parameters (defaults 17, 30, 2).
        velocity_limits: joint speed limits ``(n,)`` [rad/s] for Servo's uniform velocity
            scaling, or ``None``.
        variant: ``"rolling"`` (``common.cpp``: halt at ``κ ≥ hard``) or ``"humble"``
            (``utilities.cpp``: halt at ``κ ≥ upper``).
        rcond: relative truncation of ``J⁺``.
    """

    name = "moveit_servo"

    def __init__(self, robot: Robot, k: float = 10.0, lower: float = LOWER_THRESHOLD,
                 hard_stop: float = HARD_STOP_THRESHOLD,
                 leaving_multiplier: float = LEAVING_MULTIPLIER,
                 velocity_limits: object | None = None, variant: str = "rolling",
                 rcond: float = RANK_RTOL) -> None:
        super().__init__(robot)
        if not (np.isfinite(k) and k >= 0):
            raise InvalidInput(f"moveit_servo gain k must be ≥ 0, got {k}")
        if not (0 < lower < hard_stop < np.inf) or not (np.isfinite(leaving_multiplier)
                                                        and leaving_multiplier >= 1):
            raise InvalidInput(f"moveit_servo needs 0 < lower < hard_stop and multiplier ≥ 1, got "
                               f"lower = {lower}, hard_stop = {hard_stop}, "
                               f"multiplier = {leaving_multiplier}")
        if variant not in ("rolling", "humble"):
            raise InvalidInput(f"moveit_servo variant must be 'rolling' or 'humble', "
                               f"got {variant!r}")
        self.k, self.lower, self.hard_stop = float(k), float(lower), float(hard_stop)
        self.leaving_multiplier = float(leaving_multiplier)
        self.variant, self.rcond = variant, float(rcond)
        self.velocity_limits = (None if velocity_limits is None
                                else np.asarray(velocity_limits, float))

    def _pinv(self, U: np.ndarray, s: np.ndarray, V: np.ndarray) -> np.ndarray:
        keep = s > self.rcond * s[0]
        inv = np.zeros_like(s)
        inv[keep] = 1.0 / s[keep]
        return (V[:, : s.size] * inv) @ U[:, : s.size].T

    def scaling(self, q: np.ndarray, twist: np.ndarray) -> tuple[float, str, float]:
        """Servo's singularity factor for the command ``twist`` at ``q``.

        Returns:
            ``(scale, status, κ)``: scale in ``[0, 1]``; status one of ``no_warning``,
            ``decelerate_approaching``, ``decelerate_leaving``, ``halt``.
        """
        jac = self.robot.jacobian_unchecked(np.asarray(q, float))
        U, s, V = svd(jac)
        return self._scaling(q, twist, U, s, V)

    def _scaling(self, q, twist, U, s, V) -> tuple[float, str, float]:
        kappa = _condition(s)
        u = U[:, s.size - 1].copy()
        q_next = np.asarray(q, float) + self._pinv(U, s, V) @ (u / PROBE_SCALE)
        jac_next = self.robot.jacobian_unchecked(q_next)
        kappa_next = _condition(np.linalg.svd(jac_next, compute_uv=False))
        if kappa_next <= kappa:
            u = -u
        towards = float(u @ twist) > 0
        upper = self.hard_stop if towards else (
            self.lower + (self.hard_stop - self.lower) * self.leaving_multiplier)
        if self.lower < kappa < self.hard_stop:
            scale = 1.0 - (kappa - self.lower) / (upper - self.lower)
            return scale, "decelerate_approaching" if towards else "decelerate_leaving", kappa
        halt_at = self.hard_stop if self.variant == "rolling" else upper
        if kappa >= halt_at:
            return 0.0, "halt", kappa
        return 1.0, "no_warning", kappa

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        x, jac = self.robot.fk_jacobian_unchecked(q)
        twist = ref.xd + self.k * (ref.x - x)
        U, s, V = svd(jac)
        scale, _, _ = self._scaling(q, twist, U, s, V)
        if scale == 0.0:
            return np.zeros(self.robot.n_joints)
        w = scale * (self._pinv(U, s, V) @ twist)
        if self.velocity_limits is not None:
            big = np.abs(w) > self.velocity_limits
            if big.any():
                w = w * float(np.min(self.velocity_limits[big] / np.abs(w[big])))
        return w
