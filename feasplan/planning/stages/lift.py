r"""Stage 2: lift the task path ``ξ(σ)`` to a joint path ``q(σ)`` on a branch.

The lift integrates the open-loop law in the path parameter,

.. math::  \frac{dq}{dσ} = w_σ(q, σ) = J(q)^{-1} ξ'(σ),

from ``q_s`` at ``σ = 0``, where the law takes its limit form (the root of eq. 7 on the
branch). Because ``y_n(σ) ~ σ²`` near the singular end, ``q(σ)`` is smooth in ``σ`` with
``q'(0) = J0⁺ξ'(0) + z v_n`` (docs/method.md §6) — unlike an arc-length parameterisation, whose
``q'(s)`` is unbounded there. The result is checked: ``f(q(σ)) = ξ(σ)`` to
:data:`LIFT_TOLERANCE` (relative to the path size), no other singularity crossed, joint
position limits respected.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...analysis.singularity import analyze_in_chart
from ...analysis.svd import NEAR_SINGULAR_RTOL, ON_SINGULAR_SET_RTOL, signed_sigma_n_many
from ...control.open_loop import OpenLoop
from ...reasons import Outcome, Reason, Why
from ...robots.limits import JointLimits
from ...robots.robot import Robot
from ...status import Status
from ...trajectory.bezier import BezierPath
from ...trajectory.paths import Path, SplinePath
from ...trajectory.reference import ReferenceSample
from ...util.arrays import fmt_vec
from .compiled_lift import lift_samples

__all__ = ["path_size", "LIFT_TOLERANCE", "JointPathPlan", "lift_path", "joint_path_from_curve", "path_grid",
           "check_joint_path", "graded_at_both_ends", "refine_and_check", "REFINE_ROUNDS"]

LIFT_TOLERANCE = 1e-8
"""Max ``‖f(q(σ)) − ξ(σ)‖`` of a joint path (at its samples and midpoints), relative to the
path size."""

LIFT_RTOL = 1e-11
"""Relative tolerance of the lift's DOP853 integration in σ."""

REFINE_TOLERANCE = 1e-10
"""The lift adds samples until its spline is within this of the integrator's dense output
[rad] (relative to ``1 + ‖q‖``)."""

REFINE_ROUNDS = 8
"""At most this many refinement rounds."""

REFINE_LEVELS = 4
"""The compiled lift reports the grid halved this many times (enough for that many
refinement rounds; the Python lift takes over where more are needed)."""


MAX_SINGULAR_EVALUATIONS = 200
"""The DOP853 lift gives up after this many evaluations of the law's limit form (``σ_n``
numerically 0): a lift that stays there is hovering at a singular configuration it cannot
pass — the path's velocity has a component along ``u_n`` — where the step size shrinks
to nothing (measured: 200 000 evaluations, 50 s, on a UR5 shoulder exit). A lift leaves
its singular start in a handful (6 on the 2R) and passes an interior crossing in none."""

MAX_LIFT_EVALUATIONS = 20_000
"""The DOP853 lift gives up after this many evaluations of the law in all (a lift of a
shipped problem takes 300–1300)."""



def path_grid(n_uniform: int = 150, n_graded: int = 20) -> np.ndarray:
    """A grid on ``[0, 1]`` graded towards the singular end ``σ = 0``.

    Uniform points plus geometrically spaced ones in ``[1e-4, 0.05]``; shape ``(N,)``.
    toppra's constant-acceleration segments make the duration converge like ``1/N``: with
    the default 170 points it is within 0.1 % of the optimum on the radial 2R exit and
    within ~1 % in the worst case measured (a long 2R line under velocity limits only,
    where 80 points gave 3 %).
    """
    return np.unique(np.concatenate([np.linspace(0, 1, n_uniform), np.geomspace(1e-4, 0.05, n_graded)]))



END_GRADED_POINTS = 40
"""Geometric points added in ``1 − [END_GRADED_FROM, 0.05]`` by :func:`graded_at_both_ends`."""

END_GRADED_FROM = 1e-7
"""The finest spacing of that grading. The grid is the lift's and toppra's, and the
verification steps on toppra's breakpoints: from 1e−5 the simulated approach from elbow3's
q3 = −5e−5 arrived 1.2e−6 rad off; at 1e−10 toppra found a PUMA 560 shoulder approach
"not controllable"; 1e−8 to 1e−6 served all five cases measured."""


def graded_at_both_ends(grid: np.ndarray) -> np.ndarray:
    """``grid`` plus :data:`END_GRADED_POINTS` geometric points towards ``σ = 1``, down to
    :data:`END_GRADED_FROM` from it: for a joint path whose far end (an approach's
    ``q_start``) has ``σ_n/σ₁`` below ``NEAR_SINGULAR_RTOL``, which ends next to the singular
    set where ``q(σ)`` turns steeply (a near square root: the chord from the singular pose
    meets ``f(q_start)`` with a component along its ``u_n``). An approach from
    ``q3 = −5e−5`` on elbow3 needed them: the spline refinement could not follow ``q(σ)`` in
    8 rounds from the uniform grid."""
    return np.unique(np.concatenate([grid, 1.0 - np.geomspace(END_GRADED_FROM, 0.05, END_GRADED_POINTS)]))


@dataclass(frozen=True)
class JointPathPlan(Outcome):
    """The result of stage 2.

    Attributes:
        status: ``OK``; ``INFEASIBLE`` (the path crosses or touches another singular
            configuration, leaves the joint position limits, or runs out of the workspace:
            the integration stops); ``FAILED`` (the integration broke down, the joint path
            misses ``ξ(σ)`` by more than :data:`LIFT_TOLERANCE`, or it leaves on the other
            branch than requested).
        why: why, or a summary (:class:`~feasplan.reasons.Why`).
        branch: the branch it leaves the singular end on.
        path: ``q(σ)`` (a quintic spline through the samples, or the optimised curve).
        s: the grid, shape ``(N,)``.
        q: samples, shape ``(N, n)``.
        residual: max ``‖f(q(σ)) − ξ(σ)‖`` on the grid.
        sigma_n: signed ``σ_n`` on the grid, shape ``(N,)``.
        elapsed: seconds.
        crossings: ``σ`` where a lifted path passes through another singular configuration.
    """

    status: Status
    why: Why
    branch: int
    path: Path | None
    s: np.ndarray
    q: np.ndarray
    residual: float
    sigma_n: np.ndarray
    elapsed: float = 0.0
    crossings: tuple[float, ...] = ()




def check_joint_path(robot: Robot, task_path: Path, path: Path, s: np.ndarray, sign_ref: float,
                     scale: float, expected_sign: float = 0.0,
                     allow_crossing: bool = False, limits: JointLimits | None = None
                     ) -> tuple[Status, Why, float, np.ndarray, tuple[float, ...]]:
    """Check the joint path ``q(σ)`` at the parameters ``s`` (sorted, shape ``(N,)``).

    Checks ``‖f(q(σ)) − ξ(σ)‖ ≤ LIFT_TOLERANCE·scale``; that the signed ``σ_n`` starts with
    the sign ``expected_sign`` of the requested branch (when given); and the joint position
    limits (``limits``: the request's; ``None``: the robot's). Where the signed ``σ_n``
    changes sign or comes within ``ON_SINGULAR_SET_RTOL·σ₁`` of zero away from the singular
    end, the path meets another singular configuration: refused for a joint-space curve (its
    task image may stall there), allowed with ``allow_crossing`` — a lifted task path that
    still meets ``ξ(σ)`` to the tolerance passes through it smoothly (docs/method.md §7),
    and the crossings are returned.

    Returns:
        ``(status, why, residual, signed σ_n at s, σ of the crossings)``.
    """
    q = path.evaluate_many(s)[0]
    x = robot.fk_many(q)
    xi, _, _ = task_path.evaluate_many(s)
    residual = float(np.max(np.linalg.norm(x - xi, axis=1)))
    jacs = robot.jacobian_many(q)
    sig, s1 = signed_sigma_n_many(jacs, sign_ref, with_sigma_1=True)
    if residual > LIFT_TOLERANCE * max(scale, 1e-12):
        k = int(np.argmax(np.linalg.norm(x - xi, axis=1)))
        return (Status.FAILED, Why(Reason.JOINT_PATH_MISSES_TASK, {"residual": residual, "sigma": float(s[k])}),
                residual, sig, ())
    moving = s > 0
    signs = np.sign(sig[moving])
    first = signs[signs != 0][:1]
    if expected_sign and first.size and first[0] != np.sign(expected_sign):
        return Status.FAILED, Why(Reason.JOINT_PATH_OTHER_BRANCH), residual, sig, ()
    flips = np.nonzero(signs[1:] != signs[:-1])[0]
    near_zero = (s > 0.02) & (np.abs(sig) <= ON_SINGULAR_SET_RTOL * s1)
    crossings: tuple[float, ...] = ()
    if near_zero.any() or flips.size:
        k = int(np.argmax(near_zero)) if near_zero.any() else int(np.nonzero(moving)[0][flips[0] + 1])
        if not allow_crossing:
            return (Status.INFEASIBLE, Why(Reason.CROSSES_SINGULAR, {"sigma": float(s[k]),
                                                                      "q": np.round(q[k], 4).tolist()}),
                    residual, sig, ())
        at = np.nonzero(moving)[0][flips + 1] if flips.size else np.nonzero(near_zero)[0][:1]
        crossings = tuple(float(s[i]) for i in at)
    lo, hi = (limits or robot.limits).position_lower, (limits or robot.limits).position_upper
    bad = np.nonzero(np.any((q < lo - 1e-9) | (q > hi + 1e-9), axis=1))[0]
    if bad.size:
        k = int(bad[0])
        j = int(np.argmax((q[k] < lo - 1e-9) | (q[k] > hi + 1e-9)))
        return (Status.INFEASIBLE, Why(Reason.LEAVES_JOINT_LIMITS, {
            "joint": robot.joint_names[j], "lower": float(lo[j]), "upper": float(hi[j]), "sigma": float(s[k]),
            "value": float(q[k, j])}), residual, sig, ())
    return Status.OK, Why(Reason.LIFTED, {"residual": residual}), residual, sig, crossings


def path_size(task_path: Path, s: np.ndarray) -> float:
    """``max_σ ‖ξ(σ) − ξ(0)‖`` over the samples ``s``: the scale of the path's tolerances."""
    x = task_path.evaluate_many(s)[0]
    return float(np.max(np.linalg.norm(x - task_path.evaluate(0.0)[0], axis=1)))


def _stop_reason(robot: Robot, task_path: Path, sigma: float, q: np.ndarray, message: str) -> Why:
    """Why the lift cannot go on: which Section 3 condition fails where it stops."""
    s = analyze_in_chart(robot, q, assume_rank=robot.n_joints - 1)
    ratio = float(s.singular_values[-1] / s.singular_values[0])
    if ratio > NEAR_SINGULAR_RTOL:
        return Why(Reason.LIFT_STOPS, {"sigma": sigma, "solver": message})
    d = task_path.evaluate(sigma)[1]
    dn = float(s.u_n @ d) / max(float(np.linalg.norm(d)), np.finfo(float).tiny)
    return Why(Reason.LIFT_STOPS_AT_SINGULAR, {"sigma": sigma, "q": fmt_vec(q), "ratio": ratio, "along": dn,
                                               "u_n": fmt_vec(s.u_n)})


class _Hovering(Exception):
    """The DOP853 lift's step size collapsed (see :data:`MAX_SINGULAR_EVALUATIONS`)."""

    def __init__(self, s: float, q: np.ndarray, calls: int, limit_calls: int) -> None:
        super().__init__(s)
        self.s, self.q, self.calls, self.limit_calls = s, q, calls, limit_calls


def _with_midpoints(s: np.ndarray) -> np.ndarray:
    return np.sort(np.concatenate([s, 0.5 * (s[:-1] + s[1:])]))


def lift_path(robot: Robot, task_path: Path, q_singular: np.ndarray, branch: int,
              grid: np.ndarray | None = None, sign_ref: float = 1.0,
              expected_sign: float = 0.0, compiled: bool = True,
              limits: JointLimits | None = None, along_singular_set: bool = False,
              start_velocity: np.ndarray | None = None) -> JointPathPlan:
    """Integrate ``dq/dσ = J⁻¹ξ'(σ)`` from ``q_singular`` on ``branch`` and check the result.

    The samples of the integration are refined (midpoints added where the quintic spline
    through them strays more than :data:`REFINE_TOLERANCE` from the integration) so that
    the spline — the joint path toppra times and the joint reference — is as good as the
    integration between the samples too; it is checked at every sample and midpoint.

    A Bézier task path (lines, waypoints) is integrated by casadi's CVODES
    (:func:`~feasplan.planning.stages.compiled_lift.lift_samples`, the law's limit form switched
    in at the singular configuration); where that gives no clean answer — the path stops,
    crosses another singular configuration, or needs finer samples — and for any other
    path the Python law is integrated by scipy's DOP853 (the definitive answer and the
    oracle of the compiled lift). ``compiled=False`` goes to DOP853 at once: a path that
    ends next to the singular set is stiff there for CVODES's Adams steps (366 694 steps,
    3.6 s, on a UR5 approach from q5 = 0.001, against 0.07 s for DOP853).

    ``along_singular_set``: the task path stays on the singular set (:class:`TaskPathPlan`'s
    flag): the law takes its limit form (``z = 0``) at every step, so neither the compiled
    lift (its limit form is switched in at ``σ = 0`` only) nor the hovering guard
    (:data:`MAX_SINGULAR_EVALUATIONS`) applies.

    ``start_velocity``: ``q_singular`` has rank ``≤ n − 2`` and the path leaves with this
    ``w(0)`` (the branch's witness, :mod:`feasplan.analysis.corank`); the law's limit form is
    the vector eq. 7, and the path may stay on a singular set of lower corank all the way
    (the hovering guard is off, the compiled lift is not tried).
    """
    t0 = time.perf_counter()
    grid = path_grid() if grid is None else np.asarray(grid, float)
    scale = path_size(task_path, grid)
    law = OpenLoop(robot, branch, start_velocity=start_velocity)
    along_singular_set = along_singular_set or start_velocity is not None
    if compiled and not along_singular_set and isinstance(task_path, BezierPath):
        x, x_s, x_ss = task_path.evaluate(0.0)
        w0 = law.path_velocity(np.asarray(q_singular, float), ReferenceSample(0.0, 0.0, x, x_s, x_ss, 1.0, 0.0))
        dense = lift_samples(robot, task_path, np.asarray(q_singular, float), w0, grid, REFINE_LEVELS)
        if dense is not None:
            plan = refine_and_check(robot, task_path, dense, grid, sign_ref, scale, expected_sign, branch, t0,
                                    REFINE_LEVELS, limits)
            if plan is not None and plan.status is Status.OK and not plan.crossings:
                return plan

    calls = {"law": 0, "limit": 0}

    def rhs(s: float, q: np.ndarray) -> np.ndarray:
        x, x_s, x_ss = task_path.evaluate(s)
        w = law.path_velocity(q, ReferenceSample(s, s, x, x_s, x_ss, 1.0, 0.0))
        law._remember(w, 1.0)
        calls["law"] += 1
        calls["limit"] += law.used_limit
        hovering = calls["limit"] > MAX_SINGULAR_EVALUATIONS and not along_singular_set
        if hovering or calls["law"] > MAX_LIFT_EVALUATIONS:
            raise _Hovering(s, np.array(q, float), calls["law"], calls["limit"])
        return w

    from scipy.integrate import solve_ivp  # lazily (start-up): only where the compiled lift gives no answer

    empty = np.zeros((0, robot.n_joints))
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            sol = solve_ivp(rhs, (0.0, 1.0), np.asarray(q_singular, float), method="DOP853",
                            rtol=LIFT_RTOL, atol=LIFT_RTOL * 0.1, dense_output=True, max_step=0.05)
    except (FloatingPointError, np.linalg.LinAlgError) as err:
        return JointPathPlan(Status.FAILED, Why(Reason.LIFT_BROKE_DOWN, {"error": str(err)}), branch, None, grid,
                             empty, np.inf, np.zeros(0), time.perf_counter() - t0)
    except _Hovering as stop:
        message = (f"{stop.limit_calls} evaluations at a singular configuration" if stop.limit_calls >
                   MAX_SINGULAR_EVALUATIONS else f"{stop.calls} evaluations of the law")
        return JointPathPlan(Status.INFEASIBLE, _stop_reason(robot, task_path, stop.s, stop.q, message), branch,
                             None, grid, empty, np.inf, np.zeros(0), time.perf_counter() - t0)
    if not sol.success:
        return JointPathPlan(Status.INFEASIBLE, _stop_reason(robot, task_path, float(sol.t[-1]), sol.y[:, -1],
                                                             sol.message), branch, None, grid, empty, np.inf,
                             np.zeros(0), time.perf_counter() - t0)
    return refine_and_check(robot, task_path, lambda pts: sol.sol(pts).T, grid, sign_ref, scale, expected_sign, branch,
                    t0, REFINE_ROUNDS, limits)


def refine_and_check(robot: Robot, task_path: Path, dense, grid: np.ndarray, sign_ref: float, scale: float,
             expected_sign: float, branch: int, t0: float, rounds: int,
             limits: JointLimits | None = None) -> JointPathPlan | None:
    """The quintic spline through the integration's samples, refined and checked.

    ``dense(σ)`` gives ``q`` at sorted parameters (``None`` where it has none). Returns
    ``None`` when the refinement needs points ``dense`` does not have.
    """
    samples = np.asarray(grid, float)
    converged = False
    for _ in range(rounds):
        q_samples = dense(samples)
        mid = 0.5 * (samples[:-1] + samples[1:])
        q_mid = dense(mid)
        if q_samples is None or q_mid is None:
            return None
        spline = SplinePath(samples, q_samples, k=5)
        err = np.linalg.norm(spline.evaluate_many(mid)[0] - q_mid, axis=1)
        bad = err > REFINE_TOLERANCE * (1.0 + np.linalg.norm(q_mid, axis=1))
        if not bad.any():
            converged = True
            break
        samples = np.sort(np.concatenate([samples, mid[bad]]))
    q = dense(samples)
    if q is None:
        return None
    spline = SplinePath(samples, q, k=5)
    status, why, residual, sig, crossings = check_joint_path(robot, task_path, spline, _with_midpoints(samples),
                                                             sign_ref, scale, expected_sign, allow_crossing=True,
                                                             limits=limits)
    if not converged:
        why = why.within(suffix=f"; the spline refinement stopped after {rounds} rounds ({samples.size} samples)")
    return JointPathPlan(status, why, branch, spline if status is Status.OK else None, samples, q, residual,
                         sig, time.perf_counter() - t0, crossings)


def joint_path_from_curve(robot: Robot, task_path: Path, curve: Path, branch: int,
                          grid: np.ndarray | None = None, sign_ref: float = 1.0,
                          expected_sign: float = 0.0, limits: JointLimits | None = None) -> JointPathPlan:
    """Stage 2 for paths planned in joint space: sample and check ``q(σ)`` (within ``limits``,
    the request's; ``None``: the robot's)."""
    t0 = time.perf_counter()
    grid = path_grid() if grid is None else grid
    scale = path_size(task_path, grid)
    status, why, residual, sig, _ = check_joint_path(robot, task_path, curve, _with_midpoints(grid),
                                                     sign_ref, scale, expected_sign, limits=limits)
    q = curve.evaluate_many(grid)[0]
    return JointPathPlan(status, why, branch, curve if status is Status.OK else None, grid, q, residual,
                         sig, time.perf_counter() - t0)
