r"""The servo's cycle in Python: the law of :mod:`feasplan.online.servo` with its limit form.

Every stage evaluates ``J`` and its SVD; where ``σ_n ≤ RANK_RTOL·σ₁`` the law takes the limit
form (:func:`~feasplan.control.base.limit_velocity`: the root of eq. 7 nearest the last
joint velocity, else ``branch``; the vector form at rank ``≤ n − 2``). It runs the cycles
near or on the singular set, and it is the oracle of the compiled cycle
(:mod:`feasplan.online.compiled`).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from ..analysis.svd import NEAR_SINGULAR_RTOL, RANK_RTOL
from ..control.base import limit_velocity
from ..robots.robot import Robot
from .compiled import inverse_condition

__all__ = ["PythonCycle", "servo_kinematics"]


def servo_kinematics(robot: Robot) -> ca.Function:
    """``[q; w] → (f(q), J(q), J̇w)`` with ``J̇w = (∂(Jw)/∂q) w`` (casadi AD), kept on the robot
    (each caller wraps it in its own FastCall)."""
    function = robot.__dict__.get("_servo_kinematics")
    if function is None:
        w = ca.SX.sym("w", robot.n_joints)
        jac = ca.jacobian(robot.x, robot.q)
        jdot_w = ca.jtimes(ca.mtimes(jac, w), robot.q, w)
        function = robot.__dict__["_servo_kinematics"] = ca.Function(
            "servo_kin", [ca.vertcat(robot.q, w)], [robot.x, jac, jdot_w])
    return function


class PythonCycle:
    """One cycle of the servo's law, integrated by classical Runge–Kutta in Python.

    Args:
        robot: the servo's robot (its chart).
        gain: the feedback gain ``k`` [1/s].
        branch: the root of eq. 7 from joint rest.
        substeps: Runge–Kutta steps per cycle.
        dt: the period [s].
        velocity: the joint speed limits ``(n,)`` [rad/s] (for the stages' peak).
        kinematics: ``[q; w] → (f(q), J(q), J̇w)`` (a :class:`~feasplan.util.fastcall.FastCall`).
    """

    def __init__(self, robot: Robot, gain: float, branch: int, substeps: int, dt: float, velocity: np.ndarray,
                 kinematics: Callable) -> None:
        self.robot, self.gain, self.branch, self.substeps, self.dt = robot, gain, branch, substeps, dt
        self.velocity, self._kinematics = velocity, kinematics

    def __call__(self, q: np.ndarray, xd0: np.ndarray, xdd: np.ndarray, x0: np.ndarray,
                 previous: np.ndarray | None) -> tuple:
        """The cycle from ``q`` with the reference ``x_ref,k = x0``, ``ẋ_ref,k = xd0`` and ``ẍ``:
        ``(q1, w1, peak |w|/v over the stages, hold, error, (limit form used, lost directions
        restored), 1/κ_F at the start)``."""
        dt = self.dt
        h = dt / self.substeps
        qc = q.copy()
        peak = 0.0
        limit_form = False
        tau = 0.0
        start = None
        for _ in range(self.substeps):
            k1, lf, (_, _, s, _) = self._law(qc, tau, xd0, xdd, x0, previous)
            if start is None:
                start, zeros_start = inverse_condition(s), int(np.sum(s <= RANK_RTOL * s[0]))
            limit_form |= lf
            k2, _, _ = self._law(qc + 0.5 * h * k1, tau + 0.5 * h, xd0, xdd, x0, k1)
            k3, _, _ = self._law(qc + 0.5 * h * k2, tau + 0.5 * h, xd0, xdd, x0, k2)
            k4, _, _ = self._law(qc + h * k3, tau + h, xd0, xdd, x0, k3)
            peak = max(peak, *(float(np.max(np.abs(k) / self.velocity)) for k in (k1, k2, k3, k4)))
            qc = qc + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
            tau += h
            previous = k4
        x_ref = x0 + dt * xd0 + 0.5 * dt * dt * xdd
        w1, zeros_end, hold, error = self._end(qc, xd0 + dt * xdd, xdd, x_ref, previous)
        return qc, w1, peak, hold, error, (limit_form, zeros_start - zeros_end), start

    def _law(self, q: np.ndarray, tau: float, xd0: np.ndarray, xdd: np.ndarray, x0: np.ndarray,
             previous: np.ndarray | None) -> tuple[np.ndarray, bool, tuple]:
        """``w`` at ``q`` and cycle time ``tau`` (the module docstring's law); returns
        ``(w, limit form used, (x, U, s, V))``."""
        robot = self.robot
        x, jac = robot.fk_jacobian_unchecked(q)
        xd = xd0 + tau * xdd
        e = (x0 + tau * xd0 + 0.5 * tau * tau * xdd) - x
        U, s, Vt = np.linalg.svd(jac)
        if s[-1] <= RANK_RTOL * s[0]:
            if not (xd.any() or xdd.any() or (self.gain and e.any())):
                return np.zeros(q.size), True, (x, U, s, Vt)  # eq. 7 with P' = P'' = 0: z = 0
            keep = s > RANK_RTOL * s[0]
            Ur = U[:, :s.size][:, keep]
            feedback = self.gain * (Ur @ (Ur.T @ e))
            prev = previous if previous is not None and np.any(previous) else None
            w = limit_velocity(robot, q, xd + feedback, xdd, self.branch, prev)
            return w, True, (x, U, s, Vt)
        gain = self.gain * min(1.0, inverse_condition(s) / NEAR_SINGULAR_RTOL)
        c = U[:, :s.size].T @ (xd + gain * e)
        return Vt[:s.size].T @ (c / s), False, (x, U, s, Vt)

    def _end(self, q: np.ndarray, xd: np.ndarray, xdd: np.ndarray, x_ref: np.ndarray,
             previous: np.ndarray | None) -> tuple[np.ndarray, int, np.ndarray, float]:
        """The velocity at the end of the cycle, how many singular values are numerically zero
        there, the joint acceleration that would hold the reference velocity there
        (``−J⁺J̇q̇``) and the task error ``‖x_ref − f(q)‖``."""
        w, lf, (x, U, s, Vt) = self._law(q, 0.0, xd, xdd, x_ref, previous)
        _, _, jdot_w = self._kinematics(np.concatenate([q, w]))
        keep = s > RANK_RTOL * s[0]
        inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
        hold = -(Vt[:s.size].T @ (inv * (U[:, :s.size].T @ jdot_w.ravel())))
        return w, int(np.sum(s <= RANK_RTOL * s[0])), hold, float(np.linalg.norm(x_ref - x))
