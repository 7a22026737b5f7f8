r"""The servo's self-motion: where ``a = 0``, turn the arm at fixed pose until the command can go.

At a wrist or shoulder singularity ``a = 0`` (docs/method.md §7): from rest no motion has an
acceleration along ``u_n``, so a command with a lost part is refused (``a_zero_from_rest``).
But the configuration lies on a *self-motion* ``q(ℓ)`` — a curve at fixed pose, singular all
along — and ``u_n`` turns as ``ℓ`` moves. Where the command's direction ``ĉ`` lies in
``Im J`` (the first root of ``u_n(q(ℓ))ᵀĉ``) the command can leave.

:func:`plan_fibre` traces that curve once (:func:`~feasplan.analysis.self_motion.trace_self_motion`,
~0.1 s: the one cycle that pays for it overruns a real-time period) and times the arc
``ℓ ∈ [0, L]`` rest to rest with ruckig under bounds that keep every joint within its
limits: with ``Q(ℓ)`` by arc length (``|Q'| = 1``), ``q̇ = ℓ̇Q'`` and
``q̈ = ℓ̈Q' + ℓ̇²Q''``, so

    v_ℓ = 0.98 min_i v_i / max|Q'_i|,   ℓ̇² max|Q''_i| ≤ a_i/2,   a_ℓ = min_i (a_i/2) / max|Q'_i|,

and ``j_ℓ = min_i (j_i/2)/max|Q'_i|`` (without a jerk limit, ``a_ℓ/dt``). :class:`Fibre` then
gives the state at each cycle; the servo follows it with the status ``self_motion`` and
takes the command from ``q(L)`` at rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.self_motion import POSE_RTOL, project_on_pose, trace_self_motion
from ..planning.timing.jerk import rest_to_rest_law
from ..robots.limits import JointLimits
from ..robots.robot import Robot
from ..trajectory.hermite import hermite_basis

__all__ = ["Fibre", "plan_fibre", "VELOCITY_MARGIN"]

VELOCITY_MARGIN = 0.98
"""The arc speed bound keeps the joint speeds below this fraction of their limits (the
interpolant's slope between samples may exceed theirs by a little)."""


@dataclass(frozen=True)
class Fibre:
    """A timed self-motion from the servo's configuration to where ``ĉ`` lies in ``Im J``.

    Attributes:
        arc: the samples' arc length, shape ``(N,)`` [rad], from 0 to ``L``.
        q: the samples on the pose, shape ``(N, n)`` [rad]; the last is the target.
        law: ``ℓ(t)`` rest to rest (a ruckig law: ``evaluate(t) → (ℓ, ℓ̇, ℓ̈)``).
        direction: the command's unit direction ``ĉ``, shape ``(m,)``.
        robot: the servo's robot (its chart).
        pose: the task coordinates held, shape ``(m,)``.
    """

    arc: np.ndarray
    q: np.ndarray
    law: object
    direction: np.ndarray
    robot: Robot
    pose: np.ndarray

    @property
    def duration(self) -> float:
        """How long the self-motion takes [s]."""
        return float(self.law.duration)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``(q, q̇)`` at ``t`` [s] from the start (at rest on the target after the end)."""
        if t >= self.duration:
            return self.q[-1].copy(), np.zeros(self.q.shape[1])
        ell, ell_d, _ = self.law.evaluate(max(t, 0.0))
        q, q_prime = _on_curve(self.arc, self.q, ell)
        # between the samples the interpolant leaves a curved self-motion by ~h⁴: back onto the pose
        q, _ = project_on_pose(self.robot, q, self.pose, POSE_RTOL * max(1.0, float(np.linalg.norm(self.pose))))
        return q, ell_d * q_prime


def _on_curve(arc: np.ndarray, q: np.ndarray, ell: float) -> tuple[np.ndarray, np.ndarray]:
    """``Q(ℓ)`` and ``Q'(ℓ)`` by piecewise-cubic Hermite interpolation of the samples (the
    slopes from central differences): continuous, exact at the samples."""
    ell = min(max(float(ell), float(arc[0])), float(arc[-1]))
    i = int(np.clip(np.searchsorted(arc, ell) - 1, 0, arc.size - 2))
    slopes = np.gradient(q, arc, axis=0)
    h = arc[i + 1] - arc[i]
    (h00, h10, h01, h11), (d00, d10, d01, d11) = hermite_basis((ell - arc[i]) / h)
    a, b, va, vb = q[i], q[i + 1], slopes[i], slopes[i + 1]
    return (h00 * a + h10 * h * va + h01 * b + h11 * h * vb,
            (d00 * a + d10 * h * va + d01 * b + d11 * h * vb) / h)


def plan_fibre(robot: Robot, q: np.ndarray, direction: np.ndarray, limits: JointLimits, dt: float) -> Fibre | None:
    """The self-motion from ``q`` to the first configuration where ``direction`` lies in
    ``Im J``, timed within ``limits`` (see the module docstring), or ``None``: no self-motion
    there, or no such configuration on it within the traced length and the position limits."""
    motion = trace_self_motion(robot, q, limits=limits, until=direction)
    if not motion.exists:
        return None
    points = motion.points_where(direction)
    if not points:
        return None
    point = points[0]
    trace = motion.traces[point.direction]
    keep = trace.arc < point.arc
    arc = np.concatenate([trace.arc[keep], [point.arc]])
    samples = np.vstack([trace.q[keep], point.q[None, :]])
    if arc.size < 2 or point.arc <= 0:
        return None
    slopes = np.gradient(samples, arc, axis=0)
    curvature = np.gradient(slopes, arc, axis=0) if arc.size > 2 else np.zeros_like(slopes)
    reach = np.maximum(np.max(np.abs(slopes), axis=0), 1e-12)
    bend = np.max(np.abs(curvature), axis=0)
    velocity = float(np.min(VELOCITY_MARGIN * limits.velocity / reach))
    with np.errstate(divide="ignore"):
        velocity = min(velocity, float(np.min(np.sqrt(0.5 * limits.acceleration / np.maximum(bend, 1e-300)))))
    acceleration = float(np.min(0.5 * limits.acceleration / reach))
    jerk = acceleration / dt if limits.jerk is None else float(np.min(0.5 * limits.jerk / reach))
    law = rest_to_rest_law(velocity, acceleration, jerk, float(point.arc))
    if law is None:
        return None
    unit = np.asarray(direction, float) / max(float(np.linalg.norm(direction)), np.finfo(float).tiny)
    return Fibre(arc, samples, law, unit, robot, motion.analysis.x.copy())
