r"""A servo cycle off the singular set in one compiled casadi call.

Where ``1/κ_F = 1/(‖J‖_F‖J⁺‖_F)`` (a lower bound of ``σ_min/σ₁``) exceeds
:data:`COMPILED_RTOL` at every stage, a cycle of :class:`~feasplan.online.servo.Servo` is
plain arithmetic: four Runge–Kutta stages of ``w = J⁺(ẋ_ref + k_q(x_ref − f(q)))`` per
substep (``k_q = k·min(1, κ_F⁻¹/NEAR_SINGULAR_RTOL)``, the servo's gain), the end velocity
and the hold acceleration ``−J⁺J̇w``. From Python each stage costs a casadi call and an SVD
(~30 µs); here the whole cycle is one call: ~80 µs in casadi's virtual machine for a UR5,
~14 µs as native code (:func:`~feasplan.util.native.native_function`, compiled once and
cached on disk). ``J⁻¹`` comes from Householder QR (casadi's default symbolic solve loses
accuracy near a singularity); a redundant arm (``m < n``) takes the minimum-norm
``J⁺ = Q R⁻ᵀ`` from the QR of ``Jᵀ``.

The Python cycle is the oracle (``tests/online/test_servo.py`` compares the two); a cycle
whose regularity falls below :data:`COMPILED_RTOL` anywhere is redone in Python.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..analysis.svd import NEAR_SINGULAR_RTOL
from ..robots.robot import Robot
from ..util.native import native_function

__all__ = ["RegularCycle", "CycleEvaluator", "COMPILED_RTOL", "POSITION_TOLERANCE", "inverse_condition"]

POSITION_TOLERANCE = 1e-9
"""A joint within this much [rad] (or [m]) of a position limit is at it: the stopping rule
``(q̇²/(2a) + |q̇|·dt) ≤ room`` is applied to ``room + POSITION_TOLERANCE``, so the last cycles
of an approach to the limit (``q̇`` and the room both ~1e−12) are not refused by rounding."""

COMPILED_RTOL = 1e-6
"""A cycle runs compiled when ``1/κ_F`` at its start and its end exceeds this (``σ_n/σ₁`` is
then above it too, 100 × the rank tolerance): the QR solves drift ``~κ·1e−16`` a cycle there,
which the feedback removes. Closer to the singular set the Python law, with its limit form,
takes the cycle."""


def inverse_condition(s: np.ndarray) -> float:
    """``1/κ_F = 1/√(Σσ_i² · Σσ_i⁻²)`` of singular values ``s`` (0 when one vanishes): a lower
    bound of ``σ_min/σ₁`` within a factor ``len(s)``, and what the compiled cycle computes
    from ``J`` and ``J⁺`` without an SVD."""
    if s[-1] <= 0:
        return 0.0
    return float(1.0 / np.sqrt(np.sum(s * s) * np.sum(1.0 / (s * s))))

_CACHE: dict[object, RegularCycle] = {}
CACHE_SIZE = 16
"""Compiled cycles kept per process (one per robot chart, period, gain and substeps)."""


class RegularCycle:
    """One cycle and its measure against the limits (:meth:`Servo._measured
    <feasplan.online.servo.Servo._measured>`, computed here too), for one robot chart, period,
    gain and substep count.
    """

    def __init__(self, robot: Robot, dt: float, gain: float, substeps: int, native: bool = True) -> None:
        n, m = robot.n_joints, robot.n_task
        fj = ca.Function("fJ", [robot.q], [robot.x, ca.jacobian(robot.x, robot.q)])
        sym = ca.SX.sym
        q, qd, xd0, xdd, x0 = sym("q", n), sym("qd", n), sym("xd0", m), sym("xdd", m), sym("x0", m)
        qdd_prev, inv_v, inv_a, inv_j, lower, upper = (sym(name, n) for name in
                                                       ("qdd_prev", "inv_v", "inv_a", "inv_j", "lower", "upper"))
        has_previous = sym("has_previous")
        regularity: list[ca.SX] = []

        def inverse(J: ca.SX) -> ca.SX:
            if m == n:
                Q, R = ca.qr(J)
                return ca.solve(R, Q.T)
            Q, R = ca.qr(J.T)  # Jᵀ = QR: J⁺ = Q R⁻ᵀ
            return ca.mtimes(Q, ca.solve(R.T, ca.DM.eye(m)))

        def law(qi: ca.SX, tau: float | ca.SX, xd_start: ca.SX, x_start: ca.SX) -> tuple[ca.SX, ca.SX]:
            x, J = fj(qi)
            ref = x_start + tau * xd_start + 0.5 * tau * tau * xdd
            J_inv = inverse(J)
            rho = 1.0 / ca.sqrt(ca.sumsqr(J) * ca.sumsqr(J_inv))  # 1/κ_F
            regularity.append(rho)
            k = gain * ca.fmin(1.0, rho / NEAR_SINGULAR_RTOL)
            return ca.mtimes(J_inv, xd_start + tau * xdd + k * (ref - x)), x

        h = dt / substeps
        qc, stages = q, []
        for i in range(substeps):
            tau = i * h
            k1, _ = law(qc, tau, xd0, x0)
            k2, _ = law(qc + 0.5 * h * k1, tau + 0.5 * h, xd0, x0)
            k3, _ = law(qc + 0.5 * h * k2, tau + 0.5 * h, xd0, x0)
            k4, _ = law(qc + h * k3, tau + h, xd0, x0)
            stages += [k1, k2, k3, k4]
            qc = qc + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        xd1 = xd0 + dt * xdd
        x_ref = x0 + dt * xd0 + 0.5 * dt * dt * xdd
        w1, x1 = law(qc, 0.0, xd1, x_ref)
        _, J1 = fj(qc)
        v = sym("v", n)
        jdw = ca.Function("jdw", [robot.q, v], [ca.jtimes(ca.mtimes(ca.jacobian(robot.x, robot.q), v), robot.q, v)])
        hold = -ca.mtimes(inverse(J1), jdw(qc, w1))
        qdd = (w1 - qd) / dt
        # the servo's violation (Servo._measured): the largest |value|/bound; inv_j is 1/(j·dt), 0 without a jerk limit
        ratios = [ca.mmax(ca.fabs(k) * inv_v) for k in stages]
        held = w1 + dt * hold  # the next cycle: hold, or brake the fastest joint onto its limit (Servo._measured)
        brake = ca.fmin(ca.fmax(ca.mmin(1.0 / ca.fmax(ca.fabs(held) * inv_v, 1e-300)) - 1.0, -1.0), 0.0)
        next_cycle = ca.fmin(ca.fmax(ca.mmax(ca.fabs(hold) * inv_a), ca.mmax(ca.fabs(held) * inv_v)),
                             ca.fmax(ca.mmax(ca.fabs(brake * w1 + (1 + brake) * dt * hold) * inv_a) / dt,
                                     ca.mmax(ca.fabs((1 + brake) * held) * inv_v)))
        ratios += [ca.mmax(ca.fabs(w1) * inv_v), ca.mmax(ca.fabs(qdd) * inv_a), next_cycle,
                   ca.mmax(ca.fabs(qdd - qdd_prev) * inv_j * has_previous), ca.mmax(ca.fabs(hold - qdd) * inv_j)]
        room = ca.if_else(w1 > 0, upper - qc, qc - lower) + POSITION_TOLERANCE
        stop = w1 * w1 * (0.5 * inv_a) + ca.fabs(w1) * dt
        position = ca.if_else(ca.mmin(room) < 0, ca.inf, ca.mmax(stop / ca.fmax(room, 1e-300)))
        violation = position
        for r in ratios:
            violation = ca.fmax(violation, r)
        worst = regularity[0]
        for r in regularity[1:]:
            worst = ca.fmin(worst, r)
        inputs = ca.vertcat(q, qd, xd0, xdd, x0, qdd_prev, has_previous, inv_v, inv_a, inv_j, lower, upper)
        outputs = ca.vertcat(qc, w1, qdd, violation, ca.norm_2(x_ref - x1), worst, regularity[0])
        self.function = ca.Function("servo_cycle", [inputs], [outputs])
        compiled = native_function(self.function) if native else None
        self.native = compiled is not None
        self._function = compiled if compiled is not None else self.function
        self.n, self.m = n, m
        self.size_in, self.size_out = inputs.numel(), outputs.numel()

    @staticmethod
    def of(robot: Robot, dt: float, gain: float, substeps: int, native: bool = True) -> RegularCycle:
        """The compiled cycle for this robot chart and settings (built once, then cached)."""
        key = (robot.task_map_key, id(robot) if robot.spec is None else None, dt, gain, substeps, native)
        cycle = _CACHE.get(key)
        if cycle is None:
            if len(_CACHE) >= CACHE_SIZE:
                _CACHE.pop(next(iter(_CACHE)))
            cycle = _CACHE[key] = RegularCycle(robot, dt, gain, substeps, native)
        return cycle

    def evaluator(self) -> CycleEvaluator:
        """A caller's own evaluation memory for this cycle (one per servo: two servos of one
        chart share the compiled Function, not its buffers — safe from two threads)."""
        return CycleEvaluator(self)


class CycleEvaluator:
    """One servo's buffers for a :class:`RegularCycle`: one input and one output vector in
    memory it owns (``Function.buffer``: no numpy ↔ DM conversion). Within a cycle only ``ẍ``
    changes from trial to trial: :meth:`prepare` once, then call per trial."""

    def __init__(self, cycle: RegularCycle) -> None:
        self.native, self.n, self.m = cycle.native, cycle.n, cycle.m
        self._buffer, self._evaluate = cycle._function.buffer()
        self._in = np.zeros(cycle.size_in)
        self._out = np.zeros(cycle.size_out)
        self._buffer.set_arg(0, memoryview(self._in))
        self._buffer.set_res(0, memoryview(self._out))
        self._xdd = slice(2 * cycle.n + cycle.m, 2 * cycle.n + 2 * cycle.m)

    def prepare(self, q: np.ndarray, qd: np.ndarray, xd0: np.ndarray, x0: np.ndarray,
                qdd_prev: np.ndarray | None, bounds: np.ndarray) -> None:
        """Set a cycle's inputs: its start ``q``, ``q̇``, ``ẋ_ref,k``, ``x_ref,k``, the last cycle's
        ``q̈`` (``None``: none yet) and ``bounds`` (``1/v, 1/a, 1/(j·dt)`` — zeros without a jerk
        limit — ``lower, upper``, concatenated ``(5n,)``)."""
        n, m, buf = self.n, self.m, self._in
        buf[:n], buf[n:2 * n], buf[2 * n:2 * n + m] = q, qd, xd0
        buf[2 * n + 2 * m:2 * n + 3 * m] = x0
        start = 2 * n + 3 * m
        if qdd_prev is None:
            buf[start:start + n], buf[start + n] = 0.0, 0.0
        else:
            buf[start:start + n], buf[start + n] = qdd_prev, 1.0
        buf[start + n + 1:] = bounds

    def __call__(self, xdd: np.ndarray) -> tuple:
        """The prepared cycle with acceleration ``ẍ``: ``(q1, w1, qdd, violation, error,
        regularity, regularity at the start)``."""
        self._in[self._xdd] = xdd
        self._evaluate()
        n, out = self.n, self._out
        return (out[:n].copy(), out[n:2 * n].copy(), out[2 * n:3 * n].copy(), float(out[3 * n]),
                float(out[3 * n + 1]), float(out[3 * n + 2]), float(out[3 * n + 3]))
