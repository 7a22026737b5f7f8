r"""Stage 2 from a configuration of rank ``≤ n − 2``: the joint path by continuation
(docs/method.md §11).

From ``q_s`` with ``q'(0) = w0`` (the branch's witness, :mod:`feasplan.analysis.corank`) the
path ``ξ(σ)`` is followed sample by sample: a prediction (``q_s + σw0`` for the first
sample, then the quadratic through the last three) corrected by Gauss–Newton on

.. math::

    f(q) = ξ(σ),\qquad U_0'^T J(q)\, V_0' = 0,

the second block for the ``k'`` lost directions that stay lost along this branch
(:meth:`~feasplan.analysis.corank.LostDirections.growing`): ``U0'``, ``V0'`` the singular
vectors of the ``k'`` smallest singular values at the current ``q``, the block linearised
as ``Σ_k (u_iᵀ ∂J/∂q_k v_j) dq_k = −u_iᵀJv_j``. Both blocks are solved together in the
minimum-norm least-squares sense. Without the second block the motion along the singular
set would be fixed only to ``√ε``: a kernel error ``e`` changes ``f`` by ``Q(e)`` alone, and
the path would drift off the set where the law cannot follow it.

The DOP853 lift of :mod:`.lift` cannot do this: at rank ``≤ n − 2`` its limit form (the
vector eq. 7) has a double root wherever the motion stays on a singular set (the Jacobian
of ``F`` vanishes there), so the law's kernel velocity is fixed only to ``√ε`` too.

The samples are refined and checked by :func:`~.lift.refine_and_check` like the lift's:
``f(q(σ)) = ξ(σ)`` to :data:`~.lift.LIFT_TOLERANCE`, the joint position limits.
"""

from __future__ import annotations

import time

import numpy as np

from ...reasons import Reason, Why
from ...robots.limits import JointLimits
from ...robots.robot import Robot
from ...status import Status
from ...trajectory.paths import Path, SplinePath
from .lift import REFINE_ROUNDS, JointPathPlan, path_size, refine_and_check

__all__ = ["lift_by_continuation", "CORRECTOR_RTOL", "CORRECTOR_ITERATIONS"]

CORRECTOR_RTOL = 1e-14
"""The corrector stops when ``‖f(q) − ξ(σ)‖`` and the stay-lost block together are below this
times ``1 + ‖ξ(σ)‖``."""

CORRECTOR_ACCEPT_RTOL = 1e-11
"""A corrected sample is accepted with a residual up to this (relative, as above); the
checked spline must still meet :data:`~.lift.LIFT_TOLERANCE`."""

JUMP_RATIO = 0.5
"""On a redundant arm a correction longer than this share of the predicted step is a jump to
another solution (its minimum-norm Newton may slide along the kernel): the step is halved."""

MAX_HALVINGS = 12
"""At most this many halvings of one step of a redundant arm before the continuation gives up."""

MAX_STEPS_PER_SAMPLE = 8
"""A redundant arm's continuation gives up after this many accepted steps per grid sample
(halved steps included): a path that needs more is creeping along a fold of the kernel and
would take minutes (the Panda 1e-3 from its stretched elbow, escaping)."""

NULL_GAIN = 1.0
"""How fast a redundant arm's continuation steers its kernel away from the joint limits
[rad per unit σ per unit normalised gradient] (:func:`_redundant_velocity`)."""

NULL_RAMP = 0.1
"""That steering grows from 0 at ``σ = 0`` to its gain at ``σ = NULL_RAMP``."""

CORRECTOR_ITERATIONS = 30
"""At most this many Gauss–Newton steps a sample."""


def _correct(robot: Robot, x_target: np.ndarray, q: np.ndarray, stay_lost: int) -> tuple[np.ndarray, float]:
    """Gauss–Newton from ``q`` on ``f(q) = x_target`` with ``stay_lost`` singular values held
    at 0; returns ``(q, relative residual)``."""
    n = q.size
    scale = 1.0 + float(np.linalg.norm(x_target))
    residual = np.inf
    for _ in range(CORRECTOR_ITERATIONS):
        if stay_lost:
            x, jac, djac = robot.kinematics(q)
        else:
            x, jac = robot.fk_jacobian_unchecked(q)
        r = x_target - x
        rows, rhs = [jac], [r]
        if stay_lost:
            U, s, Vt = np.linalg.svd(jac)
            U0, V0 = U[:, -stay_lost:], Vt[-stay_lost:].T
            rows.append(np.einsum("ri,rck,cj->ijk", U0, djac, V0).reshape(-1, n))
            rhs.append(-(U0.T @ jac @ V0).ravel())
        b = np.concatenate(rhs)
        residual = float(np.linalg.norm(b)) / scale
        if residual <= CORRECTOR_RTOL:
            return q, residual
        q = q + np.linalg.lstsq(np.vstack(rows), b, rcond=1e-12)[0]
    return q, float(np.linalg.norm(x_target - robot.fk(q))) / scale


def _prediction(sigmas: np.ndarray, qs: np.ndarray, sigma: float, q_s: np.ndarray, w0: np.ndarray) -> np.ndarray:
    """``q`` at ``sigma`` predicted from the accepted samples: ``q_s + σw0`` from the start
    alone, the line through the last two with one more sample, else the quadratic through
    the last three (Lagrange)."""
    if sigmas.size == 1:
        return q_s + sigma * w0
    if sigmas.size == 2:
        return qs[-1] + (sigma - sigmas[-1]) / (sigmas[-1] - sigmas[-2]) * (qs[-1] - qs[-2])
    weights = [np.prod([(sigma - sigmas[b]) / (sigmas[a] - sigmas[b]) for b in range(3) if b != a]) for a in range(3)]
    return np.einsum("a,an->n", weights, qs)


def _redundant_velocity(robot: Robot, task_path: Path, q: np.ndarray, sigma: float, limits: JointLimits) -> np.ndarray:
    """``q'(σ)`` of a redundant arm: ``J⁺ξ'(σ) − NULL_GAIN·ramp(σ)·N∇H`` with ``H =
    ½Σ((q_i − c_i)/r_i)²`` (``c``, ``r``: centre and half-width of each joint's range) and
    ``N = I − J⁺J``; the ramp ``min(1, σ/NULL_RAMP)`` leaves ``q'(0)`` to the analysis."""
    jac = robot.jacobian_unchecked(q)
    pinv = np.linalg.pinv(jac, rcond=1e-12)
    centre = 0.5 * (limits.position_upper + limits.position_lower)
    half = 0.5 * (limits.position_upper - limits.position_lower)
    grad = np.where(np.isfinite(half) & (half > 0), (q - centre) / np.where(half > 0, half, 1.0) ** 2, 0.0)
    null = grad - pinv @ (jac @ grad)
    return pinv @ task_path.evaluate(sigma)[1] - NULL_GAIN * min(1.0, sigma / NULL_RAMP) * null


def lift_by_continuation(robot: Robot, task_path: Path, q_singular: np.ndarray, w0: np.ndarray, stay_lost: int,
                         grid: np.ndarray, branch: int, sign_ref: float = 1.0,
                         limits: JointLimits | None = None) -> JointPathPlan:
    """The joint path of ``task_path`` from ``q_singular`` leaving with ``w0`` (see the module).

    Args:
        robot: the robot.
        task_path: ``ξ(σ)`` on ``[0, 1]``, ``ξ(0) = f(q_singular)``.
        q_singular: the start, rank ``≤ n − 2``, shape ``(n,)``.
        w0: ``q'(0)``, shape ``(n,)`` [rad per unit σ].
        stay_lost: how many lost directions stay lost along the way (``k − growing``).
        grid: the samples, sorted, from 0 to 1, shape ``(N,)``.
        branch: the branch label (reported).
        sign_ref: the sign convention of the signed ``σ_n`` reported.
        limits: the joint position limits to check (``None``: the robot's).
    """
    t0 = time.perf_counter()
    grid = np.asarray(grid, float)
    scale = path_size(task_path, grid)
    q_s = np.asarray(q_singular, float)
    w0 = np.asarray(w0, float)
    redundant = robot.n_task < robot.n_joints and stay_lost == 0
    lim = limits or robot.limits
    sigmas, qs = [0.0], [q_s.copy()]
    pending = list(grid[1:][::-1])  # the next target last
    targets = dict(zip(grid.tolist(), task_path.evaluate_many(grid)[0]))
    halvings = 0
    while pending:
        sigma = float(pending[-1])
        target = targets[sigma] if sigma in targets else task_path.evaluate(sigma)[0]
        if redundant and len(sigmas) > 1:  # the differential law, with the kernel steered from the limits
            guess = qs[-1] + (sigma - sigmas[-1]) * _redundant_velocity(robot, task_path, qs[-1], sigmas[-1], lim)
        else:
            guess = _prediction(np.array(sigmas[-3:]), np.array(qs[-3:]), sigma, q_s, w0)
        q, residual = _correct(robot, target, guess, stay_lost)
        step = float(np.linalg.norm(guess - qs[-1]))
        jumped = robot.n_task < robot.n_joints and (  # a redundant arm's Newton may slide along its kernel
            float(np.linalg.norm(q - guess)) > JUMP_RATIO * step + 1e-9 * (1.0 + float(np.linalg.norm(q))))
        if residual > CORRECTOR_ACCEPT_RTOL or jumped or not np.all(np.isfinite(q)):
            if redundant and halvings < MAX_HALVINGS:  # a shorter step: a better prediction
                pending.append(0.5 * (sigmas[-1] + sigma))
                halvings += 1
                continue
            why = Why(Reason.CONTINUATION_STOPS, {"sigma": sigma, "residual": residual,
                                                  "q": np.round(q if np.all(np.isfinite(q)) else guess, 4).tolist()})
            return JointPathPlan(Status.INFEASIBLE, why, branch, None, grid, np.array(qs), np.inf, np.zeros(0),
                                 time.perf_counter() - t0)
        pending.pop()
        halvings = 0
        sigmas.append(sigma)
        qs.append(q)
        if len(sigmas) > MAX_STEPS_PER_SAMPLE * grid.size:
            why = Why(Reason.CONTINUATION_CREEPS, {"sigma": sigma, "steps": len(sigmas) - 1,
                                                   "q": np.round(q, 4).tolist()})
            return JointPathPlan(Status.INFEASIBLE, why, branch, None, grid, np.array(qs), np.inf, np.zeros(0),
                                 time.perf_counter() - t0)
    grid = np.array(sigmas)
    samples = {float(s): q for s, q in zip(grid, qs)}
    spline = SplinePath(grid, np.array(qs), k=5)

    def dense(points: np.ndarray) -> np.ndarray:
        """``q`` at ``points``: the stored samples, or the spline corrected onto the path."""
        out = []
        for p in np.asarray(points, float):
            if float(p) not in samples:
                guess = q_s + p * w0 if p < grid[1] else spline.evaluate(float(p))[0]
                samples[float(p)] = _correct(robot, task_path.evaluate(float(p))[0], guess, stay_lost)[0]
            out.append(samples[float(p)])
        return np.array(out)

    plan = refine_and_check(robot, task_path, dense, grid, sign_ref, scale, 0.0, branch, t0, REFINE_ROUNDS, limits)
    assert plan is not None  # dense answers at every point
    return plan
