r"""Stage 1: the task-space path ``ξ(σ)``, ``σ ∈ [0, 1]``, as the solution of an optimisation.

``σ = 0`` is always the *singular end* (the start of an exit, the end of an approach: an
approach is planned as the exit it reverses, docs/method.md §6). The Section 3 conditions are
imposed in the path parameter (eq. 7 holds in any parameter in which ``y_n ~ σ²``):

- ``u_nᵀ ξ'(0) = 0`` — the start velocity lies in ``Im J0``;
- ``sign(a)·u_nᵀ ξ''(0) ≥ margin > 0`` when ``ξ'(0) = 0`` — strictly on the feasible side,
  so that ``σ̇_n(0) ≠ 0`` and Theorem 4.1 applies (lines: ``ACCEL_MARGIN·|u_nᵀ(x_g − x_s)|``,
  i.e. ``φ''(0) ≥ ACCEL_MARGIN``; waypoint paths: ``ACCEL_MARGIN·‖x_g − x_s‖``);
- otherwise the bound of Proposition 3.1, checked by :meth:`Singularity.check`.

Path kinds and solvers:

``line``
    ``ξ(σ) = x_s + φ(σ)(x_g − x_s)``; the scalar profile ``φ`` is a Bézier curve found by an
    **osqp** QP: ``min ∫φ''² + ε∫φ'²`` with ``φ(0) = 0``, ``φ(1) = 1``, ``φ' ≥ 0``
    (control-point differences), and ``φ'(0) = 0`` with the margin on ``φ''(0)`` when the
    line has a component along ``u_n``.
``waypoints``
    a Bézier curve of degree ``K + 5`` through the ``K`` waypoints (at chord-length
    parameters), **osqp** QP: ``min ∫‖ξ''‖² + ε∫‖ξ'‖²`` with the start tangent fixed at
    ``ξ'(0) = 0`` (so every Section 3 condition is linear) and the margin on ``u_nᵀξ''(0)``.
``free``
    planned in joint space: ``q(σ)`` a Bézier curve from ``q_s``, ``ξ(σ) = f(q(σ))``. The image
    of a smooth joint path meets Section 3 by construction; what remains is
    ``σ_n'(0) = q'(0)ᵀ ∂L v_n`` on the requested branch with a margin (linear in ``Q_1``),
    the goal ``f(q(1)) = x_g`` (non-linear) and the joint position limits (convex hull).
    Objective ``∫ Σ_i (q_i'/v_i)² dσ + ε∫‖q''‖²`` (a smooth proxy of the time under the
    velocity limits). Exit: **casadi/ipopt** (the goal constraint is non-linear). Approach:
    both ends fixed, every constraint linear: **osqp**.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ...analysis.cases import Case
from ...analysis.singularity import Singularity
from ...analysis.third_order import moves_along_singular_set
from ...reasons import Outcome, Reason, Why
from ...robots.limits import JointLimits
from ...robots.robot import Robot
from ...status import Status
from ...trajectory.bezier import BezierPath, basis, casadi_bezier, derivative_operator, gram
from ...trajectory.paths import CasadiPath, Path
from ...util.arrays import fmt_vec
from .qp import solve_qp

__all__ = ["ACCEL_MARGIN", "SIGMA_RATE_MARGIN", "SMOOTHING", "TaskPathPlan", "plan_line",
           "plan_waypoints", "plan_free_exit", "plan_free_approach", "joint_image_path"]

ACCEL_MARGIN = 0.05
"""Margin of the Section 3 sign condition (see the module docstring): a line's profile has
``φ''(0) ≥ ACCEL_MARGIN``; a waypoint path ``sign(a)·u_nᵀξ''(0) ≥ ACCEL_MARGIN·‖x_g − x_s‖``."""

SIGMA_RATE_MARGIN = 0.05
"""Margin for joint-space paths: ``branch·sign(a)·σ_n'(0) ≥ SIGMA_RATE_MARGIN·‖∂L v_n‖·‖Δq‖``."""

SMOOTHING = 1e-3
"""Weight ``ε`` of the first-derivative term in the path objectives."""

LINE_DEGREE = 5
"""Degree of the Bézier profile ``φ(σ)`` of a line."""


@dataclass(frozen=True)
class TaskPathPlan(Outcome):
    """The result of stage 1.

    Attributes:
        status: ``OK`` or ``INFEASIBLE``.
        why: why (in the paper's terms), or a summary of the solution.
        kind: ``line``, ``waypoints`` or ``free``.
        solver: ``osqp``, ``ipopt`` or ``none``.
        path: ``ξ(σ)`` (``σ = 0`` at the singular end), or ``None``.
        joint_path: for ``free`` paths, ``q(σ)`` (the optimisation variable), else ``None``.
        branch: the branch a ``free`` path leaves on, else ``None`` (decided by the lift).
        start_velocity: ``ξ'(0)``, shape ``(m,)``.
        start_acceleration_n: ``u_nᵀξ''(0)``.
        along_singular_set: the path stays on the singular set of ``q_s`` (its velocity in
            ``Im J`` with every order of eq. 7 met, :func:`~feasplan.analysis.third_order.
            moves_along_singular_set`): lifted and verified with ``z = 0`` all the way.
        objective: the optimal objective value.
        solve_time: seconds spent in the solver.
    """

    status: Status
    why: Why
    kind: str
    solver: str = "none"
    path: Path | None = None
    joint_path: BezierPath | None = None
    branch: int | None = None
    start_velocity: np.ndarray = field(default_factory=lambda: np.zeros(0))
    start_acceleration_n: float = float("nan")
    objective: float = float("nan")
    solve_time: float = 0.0
    along_singular_set: bool = False




def _infeasible(kind: str, why: Why) -> TaskPathPlan:
    return TaskPathPlan(Status.INFEASIBLE, why, kind)


def _finish(kind: str, solver: str, s: Singularity, path: Path, objective: float, t0: float,
            joint_path: BezierPath | None = None, branch: int | None = None, along: bool = False) -> TaskPathPlan:
    """Check the Section 3 conditions on the solution itself: never a wrong plan (``along``:
    the path stays on the singular set, checked here again from its own start)."""
    _, d1, d2 = path.evaluate(0.0)
    verdict = s.check(d1, d2)
    if along and moves_along_singular_set(s, d1):
        why = Why(Reason.ALONG_SINGULAR_SET)
    elif not verdict.feasible:
        return _infeasible(kind, Why(Reason.PATH_FAILS_SECTION_3, {"cause": verdict.why}))
    else:
        why = verdict.why
    return TaskPathPlan(Status.OK, Why(Reason.PATH_PLANNED, {"kind": kind, "solver": solver, "section3": why}),
                        kind, solver, path,
                        joint_path, branch, d1, float(s.u_n @ d2) if s.is_singular else 0.0, objective,
                        time.perf_counter() - t0, along)




def plan_line(s: Singularity, x_goal: np.ndarray) -> TaskPathPlan:
    """A straight line from ``f(q_s)`` to ``x_goal`` with an osqp-optimised profile ``φ(σ)``."""
    t0 = time.perf_counter()
    x_s = s.x
    d = np.asarray(x_goal, float) - x_s
    length = float(np.linalg.norm(d))
    if length == 0:
        return _infeasible("line", Why(Reason.GOAL_IS_SINGULAR_POSE))
    dn = float(s.u_n @ d) if s.is_singular else 0.0  # a regular start has no lost direction
    deg = LINE_DEGREE
    D1, D2 = derivative_operator(deg, 1), derivative_operator(deg, 2)
    rows, lo, hi = [], [], []

    def add(row, low, high):
        rows.append(row)
        lo.append(low)
        hi.append(high)

    e = np.eye(deg + 1)
    add(e[0], 0.0, 0.0)
    add(e[deg], 1.0, 1.0)
    for k in range(deg):
        add(e[k + 1] - e[k], 0.0, np.inf)  # φ' ≥ 0 (convex hull of φ')
    along_un = abs(dn) > 1e-9 * length
    if along_un:
        if s.case is not Case.A_NONZERO:
            return _infeasible("line", Why(Reason.LINE_ALONG_LOST_DIRECTION, {"case": s.case.value,
                                                                             "u_n": fmt_vec(s.u_n), "along": dn}))
        if np.sign(s.a[0]) * dn <= 0:
            return _infeasible("line", Why(Reason.GOAL_NEEDS_OTHER_SIDE, {
                "side": fmt_vec(np.sign(dn) * s.u_n), "feasible": fmt_vec(s.feasible_acceleration_direction)}))
        add(D1[0], 0.0, 0.0)  # φ'(0) = 0
        add(D2[0], ACCEL_MARGIN, np.inf)  # sign(a)·u_nᵀξ''(0) = |dn|·φ''(0) ≥ ACCEL_MARGIN·|dn|
    else:
        verdict = s.check(d, np.zeros_like(d)) if s.is_singular else None
        along = verdict is not None and not verdict.feasible and moves_along_singular_set(s, d)
        if verdict is not None and not verdict.feasible and not along:
            return _infeasible("line", Why(Reason.LINE_IN_IMAGE_INFEASIBLE, {"direction": fmt_vec(d / length),
                                                                            "cause": verdict.why}))
        add(D1[0], 0.1, np.inf)  # leave with φ'(0) > 0
    P = 2 * (gram(deg, 2) + SMOOTHING * gram(deg, 1))
    sol = solve_qp(P, np.zeros(deg + 1), np.array(rows), np.array(lo), np.array(hi))
    if not sol.found:
        return _infeasible("line", Why(Reason.LINE_QP_FAILED, {"status": sol.status}))
    phi = sol.x
    path = BezierPath(x_s[None, :] + phi[:, None] * d[None, :])
    return _finish("line", "osqp", s, path, sol.objective, t0, along=not along_un and along)


def plan_waypoints(s: Singularity, waypoints: np.ndarray, x_goal: np.ndarray) -> TaskPathPlan:
    """A smooth Bézier path through ``waypoints`` (shape ``(K, m)``) to ``x_goal`` (osqp QP)."""
    t0 = time.perf_counter()
    if s.case is not Case.A_NONZERO:
        return _infeasible("waypoints", Why(Reason.A_ZERO_NO_EXIT_FROM_REST, {"case": s.case.value,
                                                                             "u_n": fmt_vec(s.u_n)}))
    x_s = s.x
    pts = np.vstack([x_s, np.asarray(waypoints, float).reshape(-1, x_s.size), x_goal])
    chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if np.any(chord == 0):
        return _infeasible("waypoints", Why(Reason.WAYPOINTS_COINCIDE))
    sig = np.concatenate([[0.0], np.cumsum(chord)]) / chord.sum()
    K = pts.shape[0] - 2
    deg = K + 5
    m = x_s.size
    nv = (deg + 1) * m  # variables: control points, coordinate-major blocks
    B = basis(deg, sig)  # (K+2, deg+1)
    D1, D2 = derivative_operator(deg, 1), derivative_operator(deg, 2)
    rows, lo, hi = [], [], []
    for j in range(m):
        for i in range(K + 2):
            row = np.zeros(nv)
            row[j * (deg + 1):(j + 1) * (deg + 1)] = B[i]
            rows.append(row)
            lo.append(pts[i, j])
            hi.append(pts[i, j])
        row = np.zeros(nv)
        row[j * (deg + 1):(j + 1) * (deg + 1)] = D1[0]
        rows.append(row)  # ξ'(0) = 0
        lo.append(0.0)
        hi.append(0.0)
    sa = float(np.sign(s.a[0]))
    row = np.zeros(nv)
    for j in range(m):
        row[j * (deg + 1):(j + 1) * (deg + 1)] = sa * s.u_n[j] * D2[0]
    rows.append(row)
    lo.append(ACCEL_MARGIN * float(np.linalg.norm(x_goal - x_s)))
    hi.append(np.inf)
    G = gram(deg, 2) + SMOOTHING * gram(deg, 1)
    P = 2 * np.kron(np.eye(m), G)
    sol = solve_qp(P, np.zeros(nv), np.array(rows), np.array(lo), np.array(hi))
    if not sol.found:
        return _infeasible("waypoints", Why(Reason.WAYPOINTS_QP_FAILED, {
            "feasible": fmt_vec(s.feasible_acceleration_direction), "status": sol.status}))
    cp = sol.x.reshape(m, deg + 1).T
    return _finish("waypoints", "osqp", s, BezierPath(cp), sol.objective, t0)


def joint_image_path(robot: Robot, joint_path: BezierPath) -> CasadiPath:
    """``ξ(σ) = f(q(σ))`` as a casadi path (derivatives by AD)."""
    sym = ca.SX.sym("sigma")
    f, _ = robot.casadi_functions()
    return CasadiPath(f(casadi_bezier(joint_path.control_points, sym)), sym, 0.0, 1.0)


def _energy_matrix(deg: int, n: int, vmax: np.ndarray) -> np.ndarray:
    """Quadratic form of ``∫ Σ_i (q_i'/v_i)² + ε‖q''‖²`` over coordinate-major control points."""
    G1, G2 = gram(deg, 1), gram(deg, 2)
    return np.kron(np.diag(1.0 / vmax**2), G1) + SMOOTHING * np.kron(np.eye(n), G2)


FREE_DEGREE = 5
"""Degree of the joint-space Bézier curve of a ``free`` path."""


def _rate_row(s: Singularity, deg: int, branch: int) -> np.ndarray:
    """Row ``r`` with ``r·vec(Q) = branch·sign(a)·σ_n'(0) = branch·sign(a)·d(Q_1 − Q_0)ᵀ∂L v_n``."""
    n = s.n
    g = s.dL[0] @ s.v_n
    sa = float(np.sign(s.a[0])) if s.case is Case.A_NONZERO else 1.0
    D1 = derivative_operator(deg, 1)[0]
    row = np.zeros((deg + 1) * n)
    for i in range(n):
        row[i * (deg + 1):(i + 1) * (deg + 1)] = branch * sa * g[i] * D1
    return row


def plan_free_approach(robot: Robot, s: Singularity, q_start: np.ndarray, branch: int,
                       limits: JointLimits) -> TaskPathPlan:
    """Joint-space Bézier ``q(σ)`` from ``q_s`` (σ = 0) to ``q_start`` (σ = 1), osqp QP."""
    t0 = time.perf_counter()
    n, deg = s.n, FREE_DEGREE
    nv = (deg + 1) * n
    e = np.eye(deg + 1)
    rows, lo, hi = [], [], []
    for i in range(n):
        for k, val in ((0, s.q[i]), (deg, q_start[i])):
            row = np.zeros(nv)
            row[i * (deg + 1):(i + 1) * (deg + 1)] = e[k]
            rows.append(row)
            lo.append(val)
            hi.append(val)
        for k in range(deg + 1):
            row = np.zeros(nv)
            row[i * (deg + 1) + k] = 1.0
            rows.append(row)
            lo.append(limits.position_lower[i])
            hi.append(limits.position_upper[i])
    dq = float(np.linalg.norm(q_start - s.q))
    rows.append(_rate_row(s, deg, branch))
    lo.append(SIGMA_RATE_MARGIN * float(np.linalg.norm(s.dL[0] @ s.v_n)) * dq)
    hi.append(np.inf)
    sol = solve_qp(2 * _energy_matrix(deg, n, limits.velocity), np.zeros(nv), np.array(rows), np.array(lo),
                   np.array(hi))
    if not sol.found:
        return _infeasible("free", Why(Reason.FREE_APPROACH_FAILED, {"branch": branch, "status": sol.status}))
    joint = BezierPath(sol.x.reshape(n, deg + 1).T)
    return _finish("free", "osqp", s, joint_image_path(robot, joint), sol.objective, t0, joint, branch)


def plan_free_exit(robot: Robot, s: Singularity, x_goal: np.ndarray, branch: int,
                   limits: JointLimits, q_guess: np.ndarray) -> TaskPathPlan:
    """Joint-space Bézier from ``q_s`` with ``f(q(1)) = x_goal``: casadi/ipopt NLP.

    Args:
        q_guess: an inverse-kinematics solution for the goal, the initial guess of ``q(1)``.
    """
    t0 = time.perf_counter()
    n, deg = s.n, FREE_DEGREE
    f, _ = robot.casadi_functions()
    opti = ca.Opti()
    Q = opti.variable(n, deg + 1)  # column k = control point k
    opti.subject_to(Q[:, 0] == s.q)
    opti.subject_to(f(Q[:, deg]) == x_goal)
    lo, hi = limits.position_lower, limits.position_upper
    for i in range(n):
        if np.isfinite(lo[i]):
            opti.subject_to(Q[i, :] >= lo[i])
        if np.isfinite(hi[i]):
            opti.subject_to(Q[i, :] <= hi[i])
    row = _rate_row(s, deg, branch)
    vecQ = ca.reshape(Q.T, -1, 1)  # coordinate-major
    dq = float(np.linalg.norm(q_guess - s.q))
    opti.subject_to(ca.mtimes(row[None, :], vecQ) >=
                    SIGMA_RATE_MARGIN * float(np.linalg.norm(s.dL[0] @ s.v_n)) * dq)
    H = _energy_matrix(deg, n, limits.velocity)
    opti.minimize(ca.mtimes([vecQ.T, H, vecQ]))
    guess = s.q[:, None] + np.linspace(0, 1, deg + 1)[None, :] * (q_guess - s.q)[:, None]
    opti.set_initial(Q, guess)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "max_iter": 500,
                                                 "tol": 1e-10, "constr_viol_tol": 1e-10})
    try:
        sol = opti.solve()
        cp = np.asarray(sol.value(Q)).reshape(n, deg + 1).T
        obj = float(sol.value(opti.f))
    except RuntimeError as err:
        return _infeasible("free", Why(Reason.FREE_EXIT_FAILED, {
            "branch": branch, "status": opti.stats().get("return_status", err)}))
    joint = BezierPath(cp)
    resid = float(np.linalg.norm(robot.fk(cp[-1]) - x_goal))
    if resid > 1e-8 * max(1.0, float(np.linalg.norm(x_goal))):
        return _infeasible("free", Why(Reason.FREE_EXIT_MISSES_GOAL, {"residual": resid}))
    return _finish("free", "ipopt", s, joint_image_path(robot, joint), obj, t0, joint, branch)
