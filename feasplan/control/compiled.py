r"""The open-loop law stepped by DOP853 in one compiled casadi call.

Verifying a plan integrates ``q̇ = σ̇·J(q)⁻¹ξ'(σ(t))`` with DOP853's fixed 8th-order steps
(:mod:`feasplan.simulation.simulator`, which asks the law for it: :meth:`OpenLoop.compiled_steps
<feasplan.control.open_loop.OpenLoop.compiled_steps>`): twelve evaluations of the law a step, a few thousand a plan.
From Python each costs ~20 µs (a casadi call, a solve, the glue); here one casadi Function
takes a whole step — the twelve stages with ``J`` from the robot's expression and the solve
by Householder QR (casadi's default symbolic solve loses all accuracy on the UR5 near its
singularity) — and ``mapaccum`` chains the steps into one call.

Only the regular interior of a motion runs here: the steps that touch a singular
configuration, where the law takes its limit form (the root of eq. 7,
:func:`~feasplan.control.base.limit_velocity`), stay with the Python law, which is also
the oracle the tests compare this with. Where ``σ̇ = 0`` (a plan at rest) the stage is 0, as
the Python law gives.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..robots.robot import Robot
from ..util.native import NativeWhenReady

__all__ = ["dop853_open_loop_steps"]

CACHE_SIZE = 32
"""Compiled steppers kept per process (one per robot task map; each with its chains)."""

_CACHE: dict[object, tuple[NativeWhenReady, dict[tuple[bool, int], ca.Function]]] = {}


def _chain(robot: Robot, A: np.ndarray, B: np.ndarray, count: int) -> ca.Function:
    """The stepper of ``robot`` chained over ``count`` steps (built once, then cached): as
    native code once its library is compiled (in the background, on first use), in casadi's
    virtual machine until then — the same numbers either way."""
    key = robot.task_map_key
    if key not in _CACHE:
        if len(_CACHE) >= CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = (NativeWhenReady(_step_function(robot, A, B)), {})
    step, chains = _CACHE[key]
    function = step.current()
    native = function is not step.function
    if (native, count) not in chains:
        chains[(native, count)] = function.mapaccum("dop853_steps", count)
    return chains[(native, count)]


def _step_function(robot: Robot, A: np.ndarray, B: np.ndarray) -> ca.Function:
    """``(q, h, XS (m × stages), SD (1 × stages)) → (q_next, w at the step's start)``."""
    n, m = robot.n_joints, robot.n_task
    ns = A.shape[0]
    jac = ca.Function("J", [robot.q], [ca.jacobian(robot.x, robot.q)])

    def law(q: ca.SX, xs: ca.SX, sd: ca.SX) -> ca.SX:
        J = jac(q) + (sd == 0) * ca.DM.eye(n)  # σ̇ = 0: any regular matrix, the stage is 0
        Q, R = ca.qr(J)
        return sd * ca.solve(R, Q.T @ xs)

    q, h = ca.SX.sym("q", n), ca.SX.sym("h")
    XS, SD = ca.SX.sym("XS", m, ns), ca.SX.sym("SD", 1, ns)
    K: list[ca.SX] = []
    for i in range(ns):
        qi = q
        for j in range(i):
            if A[i, j] != 0:
                qi = qi + h * float(A[i, j]) * K[j]
        K.append(law(qi, XS[:, i], SD[0, i]))
    q_next = q
    for i in range(ns):
        if B[i] != 0:
            q_next = q_next + h * float(B[i]) * K[i]
    return ca.Function("dop853_open_loop", [q, h, XS, SD], [q_next, K[0]])


def dop853_open_loop_steps(robot: Robot, q0: np.ndarray, steps: np.ndarray, x_s: np.ndarray, sd: np.ndarray,
                           A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Integrate ``len(steps)`` DOP853 steps of the open-loop law from ``q0``.

    Args:
        robot: the robot.
        q0: the start, shape ``(n,)``.
        steps: the step sizes, shape ``(N,)`` [s].
        x_s: ``ξ'(σ)`` at every stage, shape ``(N·stages, m)`` (step-major).
        sd: ``σ̇`` at every stage, shape ``(N·stages,)``.
        A, B: DOP853's tableau (its first ``stages`` rows and weights).

    Returns:
        ``(q, w)``: the configurations after each step and the law at each step's start,
        both shape ``(N, n)``.
    """
    chain = _chain(robot, A, B, int(steps.size))
    q_all, w_all = chain(np.asarray(q0, float), steps.reshape(1, -1), x_s.T, sd.reshape(1, -1))
    return np.asarray(q_all).T, np.asarray(w_all).T
