r"""The lift of a Bézier task path by casadi's CVODES, in one call.

The ODE of stage 2, ``dq/dσ = J(q)⁻¹ ξ'(σ)``, with ``ξ(σ)`` a Bézier curve (a line's
profile or a waypoint path), is a casadi expression: the control points and the law's
limit at the singular end are parameters, so one integrator serves every plan of a robot
(built once, then cached). The solve is Householder QR. Where ``J`` is numerically
singular (``|det J| ≤ SINGULAR_DET_RTOL·‖J‖_F^n``, :mod:`feasplan.analysis.svd`; at
``σ = 0``) the right-hand side is the
law's limit form, ``w_σ(0) = J0⁺ξ'(0) + z v_n`` computed by the Python law (the root of
eq. 7 on the branch): without that switch CVODES lands far off. Adams with functional
iteration (the ODE is not stiff along the path) at :data:`RTOL`.

The integrator reports ``q`` on the grid halved ``levels`` times, the points the spline
refinement of :func:`~feasplan.planning.stages.lift.lift_path` may ask for.
"""

from __future__ import annotations

from math import comb

import casadi as ca
import numpy as np

from ...analysis.svd import SINGULAR_DET_RTOL
from ...robots.robot import Robot
from ...trajectory.bezier import BezierPath

__all__ = ["lift_samples", "RTOL", "ATOL"]

RTOL = 1e-11
"""CVODES's relative tolerance."""

ATOL = 1e-13
"""CVODES's absolute tolerance [rad]."""


CACHE_SIZE = 32
"""Integrators kept per process."""

_CACHE: dict[object, ca.Function] = {}


def _halved(grid: np.ndarray, levels: int) -> np.ndarray:
    points = np.asarray(grid, float)
    for _ in range(levels):
        points = np.sort(np.concatenate([points, 0.5 * (points[:-1] + points[1:])]))
    return points


def _bezier(cp: ca.SX, s: ca.SX) -> ca.SX:
    """``Σ_k C(d,k) s^k (1−s)^(d−k) P_k`` for symbolic control points ``cp`` ((d+1) × m)."""
    d = cp.shape[0] - 1
    return sum(comb(d, k) * s**k * (1 - s) ** (d - k) * cp[k, :].T for k in range(d + 1))


MAX_STEPS = 2000
"""CVODES's step budget per output interval. A lift of a shipped problem takes 30–400 steps
in all; a path running into a singular configuration hit the old 20 000 in 0.65 s before
handing over to DOP853 (which says where it stops)."""


def _integrator(robot: Robot, degree: int, points: np.ndarray) -> ca.Function:
    key = (robot.task_map_key, degree, points.size, hash(points.tobytes()))
    if key in _CACHE:
        return _CACHE[key]
    n, m = robot.n_joints, robot.n_task
    q, s = ca.SX.sym("q", n), ca.SX.sym("s")
    cp = ca.SX.sym("cp", degree + 1, m)
    w0 = ca.SX.sym("w0", n)
    xs = ca.jacobian(_bezier(cp, s), s)
    J = ca.substitute(ca.jacobian(robot.x, robot.q), robot.q, q)
    singular = ca.fabs(ca.det(J)) <= SINGULAR_DET_RTOL * ca.sumsqr(J) ** (n / 2)
    Q, R = ca.qr(J + singular * ca.DM.eye(n))
    rhs = ca.if_else(singular, w0, ca.solve(R, Q.T @ xs))
    opts = {"abstol": ATOL, "reltol": RTOL, "linear_multistep_method": "adams",
            "nonlinear_solver_iteration": "functional", "max_num_steps": MAX_STEPS,
            "disable_internal_warnings": True}  # a stop is reported by the result, not printed
    dae = {"x": q, "t": s, "p": ca.vertcat(ca.vec(cp), w0), "ode": rhs}
    integrator = ca.integrator("lift", "cvodes", dae, 0.0, points[1:], opts)
    if len(_CACHE) >= CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = integrator
    return integrator


def lift_samples(robot: Robot, path: BezierPath, q0: np.ndarray, w0: np.ndarray, grid: np.ndarray,
                 levels: int):
    """``q(σ)`` of the lift on ``grid`` halved ``levels`` times, as a lookup.

    Returns:
        ``dense(σ) -> q`` (shape ``(N, n)``, or ``None`` when asked for a parameter it does not
        hold), or ``None`` when CVODES fails (the caller integrates in Python).
    """
    points = _halved(grid, levels)
    if points[0] != 0.0:
        return None
    try:
        integrator = _integrator(robot, path.degree, points)
        p = np.concatenate([path.control_points.ravel(order="F"), np.asarray(w0, float)])
        out = integrator(x0=np.asarray(q0, float), p=p)
    except RuntimeError:  # CVODES gave up: the path stops (the Python lift says where and why)
        return None
    values = np.vstack([np.asarray(q0, float), np.asarray(out["xf"]).T])
    if not np.all(np.isfinite(values)):
        return None

    def dense(sigma: np.ndarray) -> np.ndarray | None:
        sigma = np.asarray(sigma, float)
        k = np.clip(np.searchsorted(points, sigma), 0, points.size - 1)
        if not np.array_equal(points[k], sigma):
            return None
        return values[k]

    return dense
