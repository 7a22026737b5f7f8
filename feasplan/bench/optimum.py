r"""Time-optimal durations known independently of the planner (planar 2R, ``l1 = l2 = 1``).

Both references follow a straight task-space line out of full extension ``q_s = (0, 0)``,
``x_s = (2, 0)``, through the closed-form inverse kinematics

.. math::  q_2 = ±\arccos\frac{r^2 - 2}{2}, \qquad q_1 = \operatorname{atan2}(y, x) − q_2/2,

so they owe nothing to feasplan's path, lift or retiming stages.

- :func:`radial_2r_optimum`: the radial exit to ``(ρ, 0)``: ``q_1 = −q_2/2``, a straight
  line in joint space; ``q_2`` travels farther, so it binds, and the rest-to-rest optimum
  under ``|q̇| ≤ v``, ``|q̈| ≤ a`` is bang-coast-bang: ``T* = D/v + v/a`` (``D ≥ v²/a``),
  else ``2√(D/a)``. For ``ρ = 1``, ``v = 1.5``, ``a = 10``: ``(2π/3)/1.5 + 0.15 ≈ 1.5463 s``
  (docs/method.md §6).
- :func:`velocity_limited_2r_line_optimum`: any line under velocity limits only: the fastest
  traversal runs at ``ṡ = min_i v_i/|q_i'(s)|`` everywhere, ``T* = ∫ max_i |q_i'(s)|/v_i ds``
  (arc length ``s``). Near the singular end ``q'(s) ~ 1/√s``; with ``s = u²`` the integrand
  ``2u · max_i |q_i'(u²)|/v_i`` is bounded, and scipy's ``quad`` takes it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["radial_2r_optimum", "velocity_limited_2r_line_optimum", "ik_2r", "rest_to_rest_time"]

X_SINGULAR = np.array([2.0, 0.0])
"""Tip of the unit-link planar 2R at full extension."""


def ik_2r(x: np.ndarray, elbow: float) -> np.ndarray:
    """Closed-form IK of the unit-link planar 2R on the branch ``sign(q2) = elbow``."""
    r2 = float(x[0] ** 2 + x[1] ** 2)
    q2 = math.copysign(math.acos(min(1.0, max(-1.0, (r2 - 2.0) / 2.0))), elbow)
    return np.array([math.atan2(x[1], x[0]) - q2 / 2.0, q2])


def _jacobian_2r(q: np.ndarray) -> np.ndarray:
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return np.array([[-s1 - s12, -s12], [c1 + c12, c12]])


def rest_to_rest_time(distance: float, vmax: float, amax: float, jmax: float | None = None) -> float:
    """The time-optimal rest-to-rest duration of one axis over ``distance`` [s].

    Without a jerk limit: bang-coast-bang, ``D/v + v/a`` when the speed limit is reached
    (``D ≥ v²/a``), else the triangle ``2√(D/a)``. With one: the seven-segment profile
    ``D/v + v/a + a/j``, valid when the acceleration limit and the cruise speed are reached
    (``v/a ≥ a/j`` and ``D ≥ v(v/a + a/j)``; ``ValueError`` otherwise).
    """
    d = abs(float(distance))
    if jmax is not None:
        if vmax / amax < amax / jmax or d < vmax * (vmax / amax + amax / jmax):
            raise ValueError("the closed form needs v/a ≥ a/j and room to cruise")
        return d / vmax + vmax / amax + amax / jmax
    return d / vmax + vmax / amax if d >= vmax**2 / amax else 2.0 * math.sqrt(d / amax)


def radial_2r_optimum(rho: float = 1.0, vmax: float = 1.5, amax: float = 10.0,
                      jmax: float | None = None) -> dict[str, float]:
    """The time-optimal radial exit from ``(2, 0)`` to ``(rho, 0)`` [s], and its pieces.

    Without a jerk limit: bang-coast-bang of ``q2``, ``D/v + v/a`` (``D ≥ v²/a``). With one,
    the seven-segment profile ``D/v + v/a + a/j``, valid when the acceleration limit is
    reached (``v/a ≥ a/j``) and the cruise speed too (``D ≥ v(v/a + a/j)``).

    Returns:
        ``{"T": T*, "q2_travel": D, "binding_joint": 2}`` (``q2`` travels ``D``, ``q1`` half).
    """
    if not (0.0 < rho < 2.0):
        raise ValueError(f"rho must lie in (0, 2), got {rho}")
    d = abs(ik_2r(np.array([rho, 0.0]), 1.0)[1])
    return {"T": rest_to_rest_time(d, vmax, amax, jmax), "q2_travel": d, "binding_joint": 2}


def velocity_limited_2r_line_optimum(goal: object, vmax: object,
                                     elbow: float = 1.0) -> dict[str, float]:
    """``T* = ∫ max_i |dq_i/ds|/v_i ds`` along the line from ``(2, 0)`` to ``goal`` [s].

    Args:
        goal: the end point ``(2,)``, inside the workspace, off the base.
        vmax: joint speed limits ``(2,)`` [rad/s].
        elbow: the branch, ``sign(q2)`` along the motion.

    Returns:
        ``{"T": T*, "abserr": quad's error estimate, "length": line length [m]}``.
    """
    goal = np.asarray(goal, float)
    v = np.asarray(vmax, float)
    delta = goal - X_SINGULAR
    length = float(np.linalg.norm(delta))
    d = delta / length

    def integrand(u: float) -> float:
        s = u * u
        if s <= 0.0:
            return _limit_integrand(d, v, elbow)
        q = ik_2r(X_SINGULAR + s * d, elbow)
        dq = np.linalg.solve(_jacobian_2r(q), d)
        return 2.0 * u * float(np.max(np.abs(dq) / v))

    from scipy.integrate import quad  # lazily: keeps scipy off feasplan's start-up

    total, err = quad(integrand, 0.0, math.sqrt(length), limit=400, epsabs=1e-12, epsrel=1e-10)
    return {"T": float(total), "abserr": float(err), "length": length}


def _limit_integrand(d: np.ndarray, v: np.ndarray, elbow: float) -> float:
    """The integrand's limit at ``u = 0`` (quad never evaluates the end point; a guard)."""
    u = 1e-8
    q = ik_2r(X_SINGULAR + u * u * d, elbow)
    return 2.0 * u * float(np.max(np.abs(np.linalg.solve(_jacobian_2r(q), d)) / v))
