r"""Simulate a controller: integrate ``q̇ = w(t, q)`` and measure how well it tracks.

Smooth references (formulas in ``t``) are integrated with scipy's ``DOP853`` (8th-order
Runge–Kutta) at the tolerances :data:`INTEGRATION_RTOL` and :data:`INTEGRATION_ATOL` — tight
enough that the paper's Section 6 motion is reproduced to ~1e-12, so that what the figures
show is the law and not the integrator. Planned references have a time law whose ``s̈``
jumps at toppra's grid times; an adaptive solver stalls on every jump (DOP853 at rtol
1e-12 took 35 000 evaluations for 2e-9 on a 2R exit), so they are integrated with
DOP853's 8th-order step at *fixed* sizes that land exactly on those breakpoints (one step
per interval, :data:`SINGULAR_END_SUBSTEPS` near the singular end): ~2 000 evaluations for
a task error ~1e-13. Their time series are reported at the integration nodes (``samples``
is ignored), with a cubic Hermite interpolant in between.

Figures (on :class:`SimulationResult`): max and final task error ``‖ξ(t) − f(q(t))‖``,
max joint speed per joint and against limits, the jump of the joint velocity at
``t = 0⁺``, and min ``|σ_n|`` along the motion.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..analysis.cache import analyze_in_chart_cached
from ..analysis.svd import NEAR_SINGULAR_RTOL, sigma_ratios, signed_sigma_n_many
from ..control.base import CompiledSteps, Controller, StageData
from ..robots.robot import Robot
from ..trajectory.reference import ReferenceSample, Trajectory
from ..util.arrays import as_vector
from .dop853 import dop853_tableau

__all__ = ["INTEGRATION_RTOL", "INTEGRATION_ATOL", "SimulationResult", "SingularContact", "simulate"]

INTEGRATION_RTOL = 1e-12
"""Relative tolerance of the ODE solver."""

INTEGRATION_ATOL = 1e-12
"""Absolute tolerance of the ODE solver [rad]."""

FIXED_MAX_STEP = 1.0 / 100
"""Largest fixed step on a planned reference, as a fraction of the duration."""

SINGULAR_END_ZONE = 0.2
"""Fraction of the duration next to the singular end that gets finer steps."""

SINGULAR_END_SUBSTEPS = 3
"""Steps per breakpoint interval inside that zone: near the fold a task error ``ε`` becomes
a joint error ``~√(ε/|a|)``, so an approach needs ``ε ~ 1e-13`` to arrive within 1e-6 rad."""

ARRIVAL_HALVINGS = 30
"""Knots halving the last interval towards an arrival whose time law ends with ``σ̈ = 0``
(down to ``2⁻³⁰ ≈ 1e−9`` of it), see :func:`_graded_arrival`."""

ARRIVAL_REST_RTOL = 1e-9
"""``|σ̈(t_a)| ≤ ARRIVAL_REST_RTOL·max σ̇/T`` counts as an arrival with zero acceleration."""

START_PROBE = 1e-7
"""The jump at ``t = 0⁺`` compares ``w(0)`` with the linear extrapolation to 0 of
``w(δ)`` and ``w(2δ)``, ``δ = START_PROBE·T`` (so a smooth acceleration is not a jump);
likewise at ``t = T⁻``."""


class SingularContact(Protocol):
    """Where a reference meets a singular configuration (the planner's
    :class:`~feasplan.planning.timeline.SingularContact`)."""

    t: float
    """The time [s]."""
    arrives: bool
    """It arrives there (an approach's end); else it leaves."""


@dataclass(frozen=True)
class SimulationResult:
    """Time series and figures of one simulated motion.

    Attributes:
        controller: the controller's name.
        t: sample times, shape ``(N,)`` [s].
        q: joint positions, shape ``(N, n)``.
        qd: joint velocities ``w(t, q(t))``, shape ``(N, n)``.
        x: task coordinates ``f(q)``, shape ``(N, m)``.
        xi: reference ``ξ(t)``, shape ``(N, m)``.
        xid: reference velocity ``ξ̇(t)``, shape ``(N, m)``.
        sigma_n: smallest singular value (signed when a singular reference was given),
            shape ``(N,)``.
        velocity_limits: joint speed limits, shape ``(n,)``, or ``None``.
        velocity_jump_at_start: ``‖w(0) − w(0⁺)‖`` [rad/s].
        velocity_jump_at_end: ``‖w(T) − w(T⁻)‖`` [rad/s].
        velocity_jumps: ``(t, jump)`` at the requested probe times [s], [rad/s].
        success: the integration reached the end.
        message: what went wrong, if anything.
        elapsed: wall time of the simulation [s].
    """

    controller: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    x: np.ndarray
    xi: np.ndarray
    xid: np.ndarray
    sigma_n: np.ndarray
    velocity_limits: np.ndarray | None
    velocity_jump_at_start: float
    success: bool
    message: str = ""
    elapsed: float = 0.0
    velocity_jump_at_end: float = float("nan")
    velocity_jumps: tuple[tuple[float, float], ...] = ()

    @property
    def task_error(self) -> np.ndarray:
        """``‖ξ(t) − f(q(t))‖``, shape ``(N,)``."""
        return np.linalg.norm(self.xi - self.x, axis=1)

    @property
    def max_task_error(self) -> float:
        """Max over the samples of the task error."""
        return float(np.max(self.task_error)) if self.t.size else float("nan")

    @property
    def final_task_error(self) -> float:
        """Task error at the last sample."""
        return float(self.task_error[-1]) if self.t.size else float("nan")

    @property
    def max_joint_speed(self) -> np.ndarray:
        """Max ``|q̇_i|`` per joint, shape ``(n,)`` [rad/s]."""
        return np.max(np.abs(self.qd), axis=0)

    @property
    def max_velocity_ratio(self) -> float:
        """Max over time and joints of ``|q̇_i|/limit_i`` (``nan`` without limits)."""
        if self.velocity_limits is None:
            return float("nan")
        return float(np.max(self.max_joint_speed / self.velocity_limits))

    @property
    def min_abs_sigma_n(self) -> float:
        """Min ``|σ_n|`` along the motion."""
        return float(np.min(np.abs(self.sigma_n)))


@dataclass
class _Solution:
    t: np.ndarray
    sol: object
    success: bool = True
    message: str = ""
    q: np.ndarray | None = None  # node values (fixed-step integration)
    w: np.ndarray | None = None  # joint velocities at the nodes


def _graded_arrival(trajectory: Trajectory, breaks: np.ndarray, arrival: float | None, T: float) -> np.ndarray:
    """Extra knots halving towards a singular arrival whose time law ends with ``σ̈ = 0``
    (a jerk-limited one: ``s_end − s ∝ (T − t)³``, so the joints approach the fold as
    ``(T − t)^{3/2}``, which fixed steps integrate to only ~1e−5 rad): ``t_a − L·2^{−k}``,
    ``k = 1 … ARRIVAL_HALVINGS``, ``L`` the last breakpoint interval. A toppra law ends
    decelerating (``q − q_s ∝ T − t``, smooth) and keeps its steps."""
    if arrival is None:
        return np.zeros(0)
    sdd = float(trajectory.time_law.evaluate_many(np.array([arrival]))[0, 2])
    sd_scale = max(abs(float(v)) for v in trajectory.time_law.evaluate_many(np.linspace(0.0, T, 9))[:, 1])
    if abs(sdd) > ARRIVAL_REST_RTOL * max(sd_scale, 1e-300) / max(T, 1e-300):
        return np.zeros(0)
    before = breaks[breaks < arrival * (1 - 1e-12)]
    last = float(arrival - (before.max() if before.size else 0.0))
    return arrival - last * 0.5 ** np.arange(1, ARRIVAL_HALVINGS + 1)


def _fixed_step_dop853(controller: Controller, trajectory: Trajectory, breaks: np.ndarray, T: float,
                       q0: np.ndarray, arrival: float | None, compiled: bool) -> _Solution:
    """DOP853's 8th-order steps of fixed size landing on every breakpoint.

    The step sizes are known in advance, so the reference is sampled once, vectorised, at
    every stage time. Returns the nodes, the joint velocities there (the first stage of
    each step, ``w(t_i, q_i)``) and a cubic Hermite dense output between them.
    """
    rk = dop853_tableau()
    from scipy.interpolate import CubicHermiteSpline

    knots = np.unique(np.clip(np.concatenate([[0.0, T], breaks, _graded_arrival(trajectory, breaks, arrival, T)]),
                              0.0, T))
    a, b = knots[:-1], knots[1:]
    per = np.maximum(1, np.ceil((b - a) / (FIXED_MAX_STEP * T))).astype(int)  # steps per interval
    if arrival is not None:
        per = np.where((arrival - SINGULAR_END_ZONE * T < b) & (b <= arrival), per * SINGULAR_END_SUBSTEPS, per)
    owner = np.repeat(np.arange(a.size), per)
    within = np.arange(owner.size) - np.repeat(np.cumsum(per) - per, per)  # step index in its interval
    frac = per[owner].astype(float)
    starts = a[owner] + (b[owner] - a[owner]) * (within / frac)
    ends = np.where(within + 1 == per[owner], b[owner], a[owner] + (b[owner] - a[owner]) * ((within + 1) / frac))
    steps = ends - starts
    ns = rk.N_STAGES
    A, B, C = rk.A[:ns, :ns], rk.B, rk.C[:ns]
    stage_t = np.concatenate([(starts[:, None] + C[None, :] * steps[:, None]).ravel(), [T]])
    law = trajectory.time_law.evaluate_many(stage_t)
    x, x_s, x_ss = trajectory.path.evaluate_many(law[:, 0])

    def ref(k: int) -> ReferenceSample:
        """The reference at stage time ``k`` (built on demand: the compiled block needs none)."""
        lk = law[k]
        return ReferenceSample(float(stage_t[k]), float(lk[0]), x[k], x_s[k], x_ss[k], float(lk[1]), float(lk[2]))

    n = q0.size
    q = np.asarray(q0, float).copy()
    nodes_t, nodes_q, nodes_w = [0.0], [q.copy()], []
    K = np.empty((ns, n))

    def stopped(message: str) -> _Solution:
        """The nodes reached so far, when the integration breaks down."""
        ts, qs, ws = np.array(nodes_t), np.array(nodes_q), np.array(nodes_w)
        dense = _dense(CubicHermiteSpline(ts, qs, ws)) if ts.size > 1 else None
        return _Solution(ts, dense, False, message, qs, ws)

    zone = None if arrival is None else arrival - SINGULAR_END_ZONE * T
    blocks = _compiled_blocks(controller, law[:len(starts) * ns:ns, 0]) if compiled else {}
    k0 = controller(0.0, q, ref(0))
    i = 0
    while i < len(starts):
        if i in blocks:  # the regular interior of a phase in one call
            lo = i
            hi, stepper, solves_the_task = blocks[lo]
            stages = StageData(law[lo * ns:hi * ns, 0], law[lo * ns:hi * ns, 1], x_s[lo * ns:hi * ns])
            q_block, w_block = stepper(q, steps[lo:hi], stages, A, B)
            if zone is not None and solves_the_task:  # an arrival: the Python law from the first near-singular node
                cut = _regular_prefix(controller.robot, q_block)
                if cut == 0:  # singular from the first node on: the Python law takes every step
                    del blocks[lo]
                    continue
                if cut < q_block.shape[0]:
                    q_block, w_block, hi = q_block[:cut], w_block[:cut], lo + cut
            bad = ~np.all(np.isfinite(q_block), axis=1)
            if bad.any():
                k = int(np.argmax(bad))
                nodes_w.extend(w_block[:k])
                nodes_t.extend(starts[lo + 1:lo + k + 1])
                nodes_q.extend(q_block[:k])
                return stopped(f"non-finite state at t = {starts[lo + k] + steps[lo + k]:.4g}")
            nodes_w.extend(w_block)
            nodes_t.extend((starts[lo:hi] + steps[lo:hi]).tolist())
            nodes_q.extend(q_block)
            q = q_block[-1].copy()
            k0 = controller(float(starts[hi]), q, ref(hi * ns))  # the Python law takes over (and its memory)
            i = hi
            continue
        t, h = starts[i], steps[i]
        K[0] = k0
        base = i * ns
        for st in range(1, ns):
            K[st] = controller(float(stage_t[base + st]), q + h * (A[st, :st] @ K[:st]), ref(base + st))
        nodes_w.append(k0.copy())
        q = q + h * (B @ K)
        if not np.all(np.isfinite(q)):
            return stopped(f"non-finite state at t = {t + h:.4g}")
        ref_next = ref(base + ns) if i + 1 < len(starts) else ref(stage_t.size - 1)
        k0 = controller(float(t + h), q, ref_next)
        if not np.all(np.isfinite(k0)):
            return stopped(f"non-finite joint velocity at t = {t + h:.4g}")
        nodes_t.append(float(t + h))
        nodes_q.append(q.copy())
        i += 1
    nodes_w.append(k0.copy())
    ts, qs, ws = np.array(nodes_t), np.array(nodes_q), np.array(nodes_w)
    return _Solution(ts, _dense(CubicHermiteSpline(ts, qs, ws)), True, "", qs, ws)




def _compiled_blocks(controller: Controller, s_starts: np.ndarray) -> dict[int, tuple[int, CompiledSteps, bool]]:
    """The steps ``[lo, hi)`` each phase's compiled stepper is given, by ``lo``: ``(hi, stepper,
    solves the task)``. A phase's steps are those starting at ``k ≤ s < k + 1``
    (:meth:`Controller.phases`; one phase: all); its stepper takes all but its first and last
    step, where a plan meets its singular configuration or turns from one phase to the next
    and the Python law (its limit form, its memory) takes over (near an arrival the block is
    cut further, see :func:`_regular_prefix`); none where fewer than two steps would be left.

    Args:
        controller: the law.
        s_starts: ``s`` at each step's start, shape ``(N,)``.
    """
    laws = controller.phases()
    phase = np.clip(np.floor(s_starts).astype(int), 0, len(laws) - 1) if len(laws) > 1 else np.zeros(s_starts.size, int)
    blocks: dict[int, tuple[int, CompiledSteps, bool]] = {}
    for k, law in enumerate(laws):
        stepper = law.compiled_steps()
        where = np.flatnonzero(phase == k)
        if stepper is None or where.size == 0:
            continue
        first, last = int(where[0]), int(where[-1]) + 1  # the phase's steps [first, last), contiguous
        if last - first - 2 >= 2:
            blocks[first + 1] = (last - 1, stepper, law.solves_the_task)
    return blocks


def _regular_prefix(robot: Robot, q_nodes: np.ndarray) -> int:
    """How many leading nodes to keep: up to the first node with
    ``σ_n/σ₁ < NEAR_SINGULAR_RTOL`` (or a non-finite one).

    On an approach the compiled steps stop there, where the Python law itself turns from LU
    to the SVD basis; the Python law (SVD, and its limit form once ``σ_n/σ₁ ≤ RANK_RTOL``)
    takes the rest, from the start if the first node is already below it. Above it both
    solve a regular system with a backward-stable method (QR, LU) and differ by round-off;
    below it the compiled QR solve drifts ~κ·1e−16 a step, which the last joint figures of
    an approach amplify (docs/method.md §8). Measured: handing over at 1e-6 a PUMA 560
    shoulder approach arrived 1.4e-6 rad off; at 1e-4 (watching only the last stretch) four
    free-path approaches that run near-singular all the way arrived 1.1e-6 to 4.7e-6 rad off
    (task error 1e-13, the Python law: 6e-16); at 1e-3 from the first node, 9e-10 to 2.5e-7
    (bound 1e-6)."""
    ok = np.all(np.isfinite(q_nodes), axis=1)
    ratios = sigma_ratios(robot.jacobian_many(np.where(ok[:, None], q_nodes, 0.0)))
    low = (ratios < NEAR_SINGULAR_RTOL) | ~ok
    return int(np.argmax(low)) if low.any() else q_nodes.shape[0]


def _dense(spline):
    """Dense output with solve_ivp's shape convention: ``(n,)`` or ``(n, N)``."""
    return lambda t: spline(t).T


def simulate(robot: Robot, trajectory: Trajectory, controller: Controller, q0: object, *,
             initial_error: object | None = None, samples: int | np.ndarray = 401,
             velocity_limits: object | None = None, q_singular: object | None = None,
             contacts: Sequence[SingularContact] = (), compiled: bool = True,
             tolerances: tuple[float, float] = (INTEGRATION_RTOL, INTEGRATION_ATOL)) -> SimulationResult:
    """Integrate ``q̇ = controller(t, q, ξ(t))`` from ``q0 (+ initial_error)`` over the trajectory.

    Args:
        robot: the robot.
        trajectory: the reference ``ξ(t)`` on ``[0, T]``.
        controller: the control law.
        q0: start configuration, shape ``(n,)``.
        initial_error: joint offset added to ``q0`` (e.g. ``[0, 1e-3]``), shape ``(n,)``.
        samples: the number of evenly spaced output times, or the sorted times themselves
            (in ``[0, T]``); planned references are reported at their integration nodes.
        velocity_limits: joint speed limits for the figures, shape ``(n,)`` [rad/s].
        q_singular: the singular reference; makes ``sigma_n`` signed.
        contacts: where the reference meets a singular configuration
            (:class:`~feasplan.planning.timeline.SingularContact`-like: ``t`` [s] and
            ``arrives``). Planned references get finer fixed steps before the last arrival
            (the arrival error in joint space is ``~√(task error)``); the jump of ``w`` is
            measured at every contact inside ``(0, T)`` from its side
            (:attr:`SimulationResult.velocity_jumps`).
        compiled: let the law's compiled stepper (:meth:`Controller.compiled_steps`) take
            the regular interior of a planned reference; ``False``: the Python law takes
            every step (the oracle).
        tolerances: ``(rtol, atol)`` of the adaptive solver (formula references).

    Returns:
        A :class:`SimulationResult`; a failed integration has ``success = False`` and the
        samples reached so far.
    """
    n = robot.n_joints
    q_start = robot.check_q(q0, "q0")
    if initial_error is not None:
        q_start = q_start + as_vector(initial_error, n, "initial_error")
    limits = None if velocity_limits is None else as_vector(velocity_limits, n, "velocity_limits", positive=True)
    T = trajectory.duration
    ts = np.linspace(0.0, T, max(int(samples), 2)) if np.ndim(samples) == 0 else np.asarray(samples, float)
    rtol, atol = tolerances
    arrivals = [float(c.t) for c in contacts if c.arrives]
    arrival = max(arrivals) if arrivals else None
    probes = [c for c in contacts if 0.0 < c.t < T]
    sign_ref = 1.0
    if q_singular is not None:
        sign_ref = analyze_in_chart_cached(robot, q_singular).sign_reference

    def rhs(t: float, q: np.ndarray) -> np.ndarray:
        return controller(t, q, trajectory.sample(t))

    started = time.perf_counter()
    controller.reset()
    message, success = "", True
    breaks = trajectory.time_law.breakpoints()
    if breaks is None:
        from scipy.integrate import solve_ivp  # lazily (start-up): formula references only
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            if breaks is None:
                sol = solve_ivp(rhs, (0.0, T), q_start, method="DOP853", rtol=rtol, atol=atol,
                                dense_output=True, max_step=T / 50)
            else:
                sol = _fixed_step_dop853(controller, trajectory, breaks, T, q_start, arrival, compiled)
        success = bool(sol.success)
        message = "" if success else str(sol.message)
        t_end = float(sol.t[-1])
    except (FloatingPointError, np.linalg.LinAlgError, ValueError) as err:
        sol, success, message, t_end = None, False, f"integration failed: {err}", 0.0
    if sol is not None and getattr(sol, "q", None) is not None:  # fixed steps: report at the nodes
        ts, qs = sol.t, sol.q
        qds = sol.w[:len(ts)]
    else:
        ts = ts[ts <= t_end + 1e-15] if sol is not None else ts[:1]
        qs = sol.sol(ts).T if sol is not None else q_start[None, :]
        # joint velocities along the solution, evaluated in time order like the integration
        controller.reset()
        qds = np.array([controller(t, q, trajectory.sample(t)) for t, q in zip(ts, qs)]).reshape(len(ts), n)
    xs = robot.fk_many(qs)
    xi, xid, _ = trajectory.sample_many(ts)
    sig = signed_sigma_n_many(robot.jacobian_many(qs), sign_ref)
    jump = jump_end = float("nan")
    jumps: list[tuple[float, float]] = []
    if sol is not None and sol.sol is not None:
        d = START_PROBE * T

        def w(t: float) -> np.ndarray:
            return controller(t, sol.sol(t), trajectory.sample(t))

        controller.reset()
        w0, w1, w2 = w(0.0), w(d), w(2 * d)
        jump = float(np.linalg.norm(w0 - (2 * w1 - w2)))  # w(0) against the limit from the right
        if success:
            w2, w1, w0 = w(T - 2 * d), w(T - d), w(T)
            jump_end = float(np.linalg.norm(w0 - (2 * w1 - w2)))
        for contact in probes:
            tb = float(contact.t)
            if tb > t_end:
                continue
            controller.reset()
            if not contact.arrives:
                w0, w1, w2 = w(tb), w(tb + d), w(tb + 2 * d)
            else:
                w2, w1, w0 = w(tb - 2 * d), w(tb - d), w(tb)
            jumps.append((float(tb), float(np.linalg.norm(w0 - (2 * w1 - w2)))))
    return SimulationResult(controller.name, ts, qs, qds, xs, xi, xid, sig, limits, jump, success,
                            message, time.perf_counter() - started, velocity_jump_at_end=jump_end,
                            velocity_jumps=tuple(jumps))
