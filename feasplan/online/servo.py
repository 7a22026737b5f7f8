r"""An online servo that steps through a singularity every control cycle.

A teleoperation or visual-servo loop sends a twist each cycle; :meth:`Servo.step` returns the
joint command for the next one. Where MoveIt Servo scales the twist down from ``κ = 17`` and
halts at ``κ = 30`` (:mod:`feasplan.bench.servo`), this servo follows the paper's open-loop
law (Theorem 4.1) through ``σ_n = 0`` (docs/method.md §13).

**The reference.** The servo keeps a task reference ``x_ref(t)`` and its velocity
``ẋ_ref(t)``. Each cycle of length ``dt`` the reference velocity moves linearly from
``ẋ_ref,k`` towards the command ``ẋ_c`` (the twist to reach at the end of the cycle):

.. math:: ẋ_\text{ref}(t_k + τ) = ẋ_{\text{ref},k} + τ\,\ddot x,\qquad
          \ddot x = λ\,(ẋ_c − ẋ_{\text{ref},k})/dt ,

and ``x_ref`` is its integral. ``λ = 1`` reaches the command; the servo takes the largest
``λ ∈ [0, 1]`` whose cycle keeps every joint limit (and, if even ``λ = 0`` does not, the
largest braking ``ẋ_ref,k+1 = (1 + λ)ẋ_ref,k``, ``λ ∈ [−1, 0)``): the twist is scaled, the
path is never left.

**The law.** Over the cycle the joints follow ``x_ref`` with the SVD law plus feedback,

.. math:: w = V\,\mathrm{diag}(1/σ_i)\,U^T\,(ẋ_\text{ref} + k_q\,(x_\text{ref} − f(q))),
          \qquad k_q = k\,\min(1, κ_F^{-1}/\texttt{NEAR\_SINGULAR\_RTOL}),

with ``κ_F = ‖J‖_F‖J⁺‖_F`` (``κ_F⁻¹ ≤ σ_n/σ₁``): the gain vanishes as the singular set is
reached, as the paper's Section 5 ``k_n(t)`` does, so the feedback never divides an error by
a vanishing ``σ_n``. It is integrated by classical Runge–Kutta. Where ``σ_n ≤ RANK_RTOL·σ₁``
the ratio is 0/0 and the law takes its limit form ``w = J0⁺ẋ_ref + z v_n`` with ``z`` a root
of eq. 7 for ``ÿ_n = u_nᵀẍ`` (:func:`~feasplan.control.base.limit_velocity`; at rank
``≤ n − 2`` the vector form), the root nearest the last joint velocity (else ``branch``).
Off the set a cycle is one compiled call (:mod:`.compiled`); near it the Python law runs
(:mod:`.python_cycle`).

**Feasibility.** On the singular set the command is judged by Section 3 (:mod:`.verdict`):
an infeasible lost part is dropped and reported (``infeasible_direction``), the rest of the
command is followed. Where ``a = 0`` refuses it from rest, the arm first turns along its
self-motion (:mod:`.fibre`, ``self_motion``).

**Limits.** A cycle is admissible when, for every joint, ``|q̇| ≤ v`` at each Runge–Kutta
stage and at the end, ``|q̈| = |q̇_{k+1} − q̇_k|/dt ≤ a``, ``|q̈_{k+1} − q̈_k|/dt ≤ j`` (with jerk
limits), the position stays within its limits with room to brake (``q̇²/(2a) + |q̇|·dt``), and
holding the new reference velocity is possible: ``|J⁺J̇q̇| ≤ a`` at the end state. The last
condition is what lets the servo leave a singularity without overshooting: leaving along
``u_n`` the joints must first speed up along ``v_n`` and then slow down as ``σ_n`` grows; a
cycle from which holding the reference speed would need more than the acceleration limit
is refused, so every accepted cycle leaves a feasible next one (holding).

Tolerances: the scale search stops when the binding limit is within
:data:`SCALE_RTOL` of its bound or after :data:`SCALE_ITERATIONS` trials.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.singularity import VELOCITY_RTOL
from ..analysis.svd import RANK_RTOL
from ..errors import InvalidInput
from ..reasons import Reason, Why
from ..robots.limits import JointLimits
from ..robots.orientation import chart_coordinates
from ..robots.robot import Robot
from ..util.arrays import as_vector
from ..util.fastcall import FastCall
from .compiled import COMPILED_RTOL, POSITION_TOLERANCE, RegularCycle
from .fibre import plan_fibre
from .frames import chart_rate
from .python_cycle import PythonCycle, servo_kinematics
from .step import ServoStatus, ServoStep
from .verdict import SetVerdict

__all__ = ["Servo", "DT_RANGE", "SCALE_RTOL", "SCALE_ITERATIONS", "FRAMES", "COMPILED_MODES", "POSITION_TOLERANCE"]

COMPILED_MODES = ("native", "vm", "python")
"""How a servo runs its regular cycles (:class:`Servo`'s ``compiled``)."""

DT_RANGE = (1e-4, 0.1)
"""Allowed control periods ``dt`` [s]: 10 kHz down to 10 Hz."""

SCALE_RTOL = 1e-3
"""The scale search stops once the binding limit is used to within this fraction."""

SCALE_ITERATIONS = 10
"""At most this many trial cycles after the first two in the scale search."""

FRAMES = ("chart", "base")
"""``chart``: the twist is the rate of the task coordinates ``x = (p, φ)`` of the chart
centred at the start (what ``feasplan analyze`` uses); ``base``: ``(v [m/s], ω [rad/s])`` in
the base frame (spatial pose tasks; for every other task the two are the same)."""


@dataclass
class _Trial:
    """One candidate cycle for a scale ``λ``."""

    scale: float
    xd_end: np.ndarray
    xdd: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    x_ref: np.ndarray
    violation: float  # max over the limits of |value|/bound (≤ 1: admissible)
    limit_form: bool
    task_error: float
    start_regularity: float  # 1/κ_F at the cycle's start
    compiled: bool = False  # run by the compiled cycle: 1/κ_F > COMPILED_RTOL all along
    restored: int = 0  # lost directions the cycle restored (numerically zero σ's at the start − at the end)


class Servo:
    """The per-cycle call of a teleoperation loop, exact through a singularity.

    Args:
        robot: the robot (its task chart is re-centred at the configuration the servo starts
            or is reset at).
        limits: joint limits (velocity required; jerk optional); default ``robot.limits``.
        dt: the control period [s], within :data:`DT_RANGE` (ur_rtde ``servoJ``: 0.002 at
            500 Hz, 0.008 at 125 Hz; libfranka 0.001).
        frame: :data:`FRAMES`.
        gain: the feedback gain ``k`` [1/s] on ``x_ref − f(q)`` (0: open loop).
        branch: ``+1`` or ``−1``, the root of eq. 7 taken when leaving the singular set from
            joint rest (canonical signs, see :mod:`feasplan.analysis.singularity`).
        substeps: Runge–Kutta steps per cycle.
        compiled: how the regular cycles run (:data:`COMPILED_MODES`; the cycles near or on the
            singular set always run the Python law): ``native`` — one call of C code compiled
            from the casadi expression (:mod:`feasplan.online.compiled`; casadi's virtual
            machine where there is no C compiler), ``vm`` — the same in casadi's virtual
            machine, ``python`` — the Python law every cycle (the oracle).
        self_motion: where ``a = 0`` refuses a command from rest (the PUMA's wrist), turn the
            arm at fixed pose along its self-motion to where the command can go
            (:mod:`feasplan.online.fibre`; status ``self_motion``); ``False``: report it
            ``infeasible_direction`` and stay.

    Raises:
        InvalidInput: a bad argument (the message names it and what is allowed).
    """

    def __init__(self, robot: Robot, limits: JointLimits | None = None, dt: float = 0.002, *,
                 frame: str = "chart", gain: float = 10.0, branch: int = 1, substeps: int = 1,
                 compiled: str = "native", self_motion: bool = True) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot: expected a feasplan Robot (make_robot(...)), got {type(robot).__name__}")
        limits = robot.limits if limits is None else limits
        if not isinstance(limits, JointLimits) or limits.n_joints != robot.n_joints:
            raise InvalidInput(f"limits: expected JointLimits for {robot.n_joints} joints, got {limits!r}")
        if limits.velocity is None:
            raise InvalidInput("limits.joint_velocity: a servo needs joint speed limits; allowed: "
                               f"{robot.n_joints} positive numbers [rad/s]")
        dt = float(dt)
        if not (DT_RANGE[0] <= dt <= DT_RANGE[1]):
            raise InvalidInput(f"dt: {dt!r} [s] is not a control period; allowed: {DT_RANGE[0]:g} … {DT_RANGE[1]:g} s")
        if frame not in FRAMES:
            raise InvalidInput(f"frame: {frame!r}; allowed: {', '.join(FRAMES)}")
        if not (np.isfinite(gain) and gain >= 0):
            raise InvalidInput(f"gain: {gain!r} [1/s]; allowed: a number ≥ 0")
        if branch not in (1, -1):
            raise InvalidInput(f"branch: {branch!r}; allowed: +1 or −1")
        if compiled not in COMPILED_MODES:
            raise InvalidInput(f"compiled: {compiled!r}; allowed: {', '.join(COMPILED_MODES)}")
        if not (isinstance(substeps, int) and 1 <= substeps <= 16):
            raise InvalidInput(f"substeps: {substeps!r}; allowed: an integer 1 … 16")
        self.base_robot = robot
        self.limits = limits
        self.dt = dt
        self.frame = frame
        self.gain = float(gain)
        self.branch = int(branch)
        self.substeps = substeps
        self.compiled = compiled
        self.self_motion = bool(self_motion)
        self._bounds = (1.0 / limits.velocity, 1.0 / limits.acceleration,
                        None if limits.jerk is None else 1.0 / limits.jerk,
                        limits.position_lower, limits.position_upper)
        n = robot.n_joints
        self._zeros = np.zeros(n)
        inv_j = np.zeros(n) if limits.jerk is None else 1.0 / (limits.jerk * dt)
        self._bounds_vector = np.concatenate([1.0 / limits.velocity, 1.0 / limits.acceleration, inv_j,
                                              limits.position_lower, limits.position_upper])
        self.robot: Robot | None = None
        self.reset()

    # -- state -----------------------------------------------------------------------------
    def reset(self, q: object | None = None, qd: object | None = None) -> None:
        """Forget the reference; the next :meth:`step` (or ``q`` here) starts a new one there,
        with the chart centred at that configuration and the reference velocity ``J q̇``."""
        self.robot = None
        self._fibre = None
        self._x_ref = self._xd_ref = self._qdd = self._previous = None
        self.time = 0.0
        if q is not None:
            self._start(self.base_robot.configuration(q), self._vector(qd, "qd", zero=True))

    def _start(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.robot = self.base_robot.centred_at(q)
        self._compiled = (None if self.compiled == "python" else
                          RegularCycle.of(self.robot, self.dt, self.gain, self.substeps,
                                          self.compiled == "native").evaluator())
        x, jac = self.robot.fk_jacobian_unchecked(q)
        self._x_ref, self._xd_ref = x.copy(), jac @ qd
        self._qdd = None
        self._previous = qd.copy() if np.any(qd) else None
        self._regular_end = None
        self._scale = 1.0
        self._fibre = None
        self._verdict = SetVerdict(self.robot, self.dt)
        self._python = PythonCycle(self.robot, self.gain, self.branch, self.substeps, self.dt, self.limits.velocity,
                                   FastCall(servo_kinematics(self.robot)))
        self.time = 0.0

    @property
    def x_ref(self) -> np.ndarray | None:
        """The reference task coordinates (chart of the start), ``(m,)``, or ``None`` before a start."""
        return None if self._x_ref is None else self._x_ref.copy()

    @property
    def xd_ref(self) -> np.ndarray | None:
        """The reference task velocity, ``(m,)``, or ``None`` before a start."""
        return None if self._xd_ref is None else self._xd_ref.copy()

    def _vector(self, value: object, name: str, zero: bool = False, size: int | None = None,
                allowed: str | None = None) -> np.ndarray:
        """``value`` as a checked float vector of ``size`` (default ``n``); ``None`` is zeros
        where ``zero``."""
        size = self.base_robot.n_joints if size is None else size
        if value is None and zero:
            return np.zeros(size)
        return as_vector(value, size, name, allowed=allowed or f"{size} finite numbers")

    # -- the call ----------------------------------------------------------------------------
    def step(self, q: object, qd: object, twist: object) -> ServoStep:
        """One control cycle: the joint command that follows ``twist`` for ``dt``.

        Args:
            q: the joint positions now, shape ``(n,)`` [rad] (measured, or the last step's ``q``).
            qd: the joint velocities now, shape ``(n,)`` [rad/s].
            twist: the commanded rate, shape ``(m,)``: the task coordinates' rate (``frame``
                ``chart``) or ``(v, ω)`` in the base frame (``frame="base"``).

        Returns:
            The :class:`ServoStep` for the next cycle.
        """
        q, qd, twist = self._inputs(q, qd, twist)
        if self._fibre is not None:
            return self._fibre_step(q, qd, twist)
        xd_before = self._xd_ref
        target, dropped, why = twist, np.zeros_like(twist), None
        if q.tobytes() != self._regular_end:  # not the end of a compiled (hence regular) cycle
            s = np.linalg.svd(self.robot.jacobian_unchecked(q), compute_uv=False)
            if s[-1] <= RANK_RTOL * s[0]:
                target, dropped, why = self._verdict.feasible_part(q, self._xd_ref, twist)
                if why is not None and self._start_fibre(q, qd, twist, why):
                    return self._fibre_step(q, qd, twist)
        if self._compiled is not None:
            self._compiled.prepare(q, qd, self._xd_ref, self._x_ref, self._qdd, self._bounds_vector)
        first = self._trial(q, qd, target, 1.0)
        trial = self._search(q, qd, target, first)
        return self._accept(trial, target, dropped, why, xd_before)

    def _start_fibre(self, q: np.ndarray, qd: np.ndarray, twist: np.ndarray, why: Why) -> bool:
        """Start the self-motion (:mod:`feasplan.online.fibre`) if ``a = 0`` refused the command
        from rest and the arm is at rest; whether it started."""
        if not self.self_motion or why.reason is not Reason.A_ZERO_FROM_REST:
            return False
        size = max(float(np.linalg.norm(twist)), 1.0)
        if np.linalg.norm(self._xd_ref) > VELOCITY_RTOL * size or np.any(qd):
            return False
        fibre = plan_fibre(self.robot, q, twist, self.limits, self.dt)
        if fibre is None:
            return False
        self._fibre, self._fibre_time, self._fibre_why = fibre, 0.0, why
        return True

    def _fibre_step(self, q: np.ndarray, qd: np.ndarray, twist: np.ndarray) -> ServoStep:
        """One cycle along the self-motion (the command waits for its end)."""
        self._fibre_time += self.dt
        q1, qd1 = self._fibre.state(self._fibre_time)
        qdd = (qd1 - qd) / self.dt
        inv_v, inv_a, inv_j, lower, upper = self._bounds
        within = bool(np.all(np.abs(qd1) * inv_v <= 1 + SCALE_RTOL) and np.all(np.abs(qdd) * inv_a <= 1 + SCALE_RTOL))
        if inv_j is not None and self._qdd is not None:
            within &= bool(np.all(np.abs(qdd - self._qdd) * inv_j / self.dt <= 1 + SCALE_RTOL))
        why = self._fibre_why
        if self._fibre_time >= self._fibre.duration:
            self._fibre = None  # arrived at rest: the next cycle takes the command
        self._xd_ref = np.zeros_like(self._xd_ref)
        self._qdd, self.time, self._scale, self._regular_end = qdd, self.time + self.dt, 0.0, None
        self._previous = qd1 if np.any(qd1) else self._previous
        x1 = self.robot.fk_jacobian_unchecked(q1)[0]
        return ServoStep(q=q1, qd=qd1, qdd=qdd, status=ServoStatus.SELF_MOTION, scale=0.0,
                         twist=np.zeros_like(twist), dropped=twist.copy(), why=why, x_ref=self._x_ref.copy(),
                         xd_ref=self._xd_ref.copy(), task_error=float(np.linalg.norm(self._x_ref - x1)),
                         inverse_condition=0.0, within_limits=within, limit_form=False)

    def _inputs(self, q: object, qd: object, twist: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The checked ``q``, ``q̇`` and the twist in the chart (started at ``q`` if need be)."""
        q = self._vector(q, "q")
        qd = self._vector(qd, "qd")
        if self.robot is None:
            self._start(q, qd)
        robot = self.robot
        twist = self._vector(twist, "twist", size=robot.n_task, allowed=f"{robot.n_task} finite numbers "
                             f"({', '.join(robot.task_names)} per second)")
        if self.frame == "base":
            twist = chart_rate(self.robot, q, twist)
        return q, qd, twist

    def _accept(self, trial: _Trial, target: np.ndarray, dropped: np.ndarray, why: Why | None,
                xd_before: np.ndarray) -> ServoStep:
        """Take ``trial`` as this cycle: the servo's state moves on; the step it returns."""
        self._x_ref, self._xd_ref = trial.x_ref, trial.xd_end
        self._regular_end = trial.q.tobytes() if trial.compiled else None
        self._qdd, self.time, self._scale = trial.qdd, self.time + self.dt, trial.scale
        if np.any(trial.qd):
            self._previous = trial.qd
        if why is not None:
            status = ServoStatus.INFEASIBLE_DIRECTION
        elif trial.scale <= 0 and np.linalg.norm(target - xd_before) > 0:
            status = ServoStatus.HALT
        elif trial.limit_form and trial.restored > 0:
            status = ServoStatus.EXACT_EXIT
        elif trial.scale < 1:
            status = ServoStatus.DECELERATE
        else:
            status = ServoStatus.OK
        return ServoStep(q=trial.q, qd=trial.qd, qdd=trial.qdd, status=status, scale=trial.scale,
                         twist=target, dropped=dropped, why=why, x_ref=trial.x_ref.copy(),
                         xd_ref=trial.xd_end.copy(), task_error=trial.task_error,
                         inverse_condition=trial.start_regularity,
                         within_limits=trial.violation <= 1.0 + SCALE_RTOL, limit_form=trial.limit_form)

    def step_to_pose(self, q: object, qd: object, goal: object, *, speed: float, gain: float = 5.0) -> ServoStep:
        """Position mode: one cycle towards the task coordinates ``goal``.

        The twist is ``gain·(goal − x_ref)`` capped at ``speed`` in norm, then :meth:`step`.

        Args:
            goal: task coordinates ``(m,)`` in the servo's chart, or for a pose task a pair
                ``(p (3,) [m], R (3, 3))`` in the base frame.
            speed: the largest twist norm [task units/s].
            gain: the position gain [1/s].
        """
        q = self._vector(q, "q")
        if self.robot is None:
            self._start(q, self._vector(qd, "qd"))
        goal_x = self._goal(goal)
        if not (np.isfinite(speed) and speed > 0) or not (np.isfinite(gain) and gain > 0):
            raise InvalidInput(f"step_to_pose needs speed > 0 and gain > 0, got speed = {speed!r}, gain = {gain!r}")
        twist = float(gain) * (goal_x - self._x_ref)
        size = float(np.linalg.norm(twist))
        if size > speed:
            twist *= speed / size
        if self.frame == "base":  # the goal is in the chart: step in the chart
            frame, self.frame = self.frame, "chart"
            try:
                return self.step(q, qd, twist)
            finally:
                self.frame = frame
        return self.step(q, qd, twist)

    def _goal(self, goal: object) -> np.ndarray:
        robot = self.robot
        if isinstance(goal, tuple) and len(goal) == 2 and robot.chart is not None:
            p = as_vector(goal[0], 3, "goal position", allowed="3 numbers [m]")
            phi = chart_coordinates(np.asarray(goal[1], float), robot.chart_centre, robot.chart)
            return np.concatenate([p, phi])
        return as_vector(goal, robot.n_task, "goal", allowed=f"{robot.n_task} task coordinates "
                         f"({', '.join(robot.task_names)})")

    # -- the scale search ------------------------------------------------------------------------
    def _search(self, q: np.ndarray, qd: np.ndarray, target: np.ndarray, full: _Trial) -> _Trial:
        """The admissible cycle with the largest scale (see the module docstring), given the
        trial at scale 1."""
        if full.violation <= 1.0:
            return full
        hold = self._trial(q, qd, target, 0.0)
        if hold.violation <= 1.0:  # search in μ = √λ: near σ_n = 0 the joints move like √λ
            guess = np.sqrt(self._scale) if 0.0 < self._scale < 1.0 else None
            return self._largest(q, qd, target, hold, full, lambda u: u * u, 0.0, 1.0, guess)
        guess = self._scale if -1.0 < self._scale < 0.0 else None
        brake = self._trial(q, qd, target, -1.0)
        if brake.violation <= 1.0:
            return self._largest(q, qd, target, brake, hold, lambda u: u, -1.0, 0.0, guess)
        # to rest in one cycle is too hard a brake: the hardest within the acceleration limits
        hardest = -min(1.0, 0.999 / max(float(np.max(np.abs(hold.qd) * self._bounds[1])) / self.dt, 1e-300))
        firm = self._trial(q, qd, target, hardest)
        if firm.violation <= 1.0:
            return self._largest(q, qd, target, firm, hold, lambda u: u, hardest, 0.0, guess)
        # none admissible: the least violating, the hardest brake on ties
        return min((brake, firm, hold, full), key=lambda t: (t.violation, t.scale))

    def _largest(self, q, qd, target, good: _Trial, bad: _Trial, scale_of, u_good: float, u_bad: float,
                 guess: float | None) -> _Trial:
        """The largest admissible ``u`` (``λ = scale_of(u)``) between an admissible and an
        inadmissible trial: secant steps on ``violation − 1`` from the last two trials (the
        first from ``guess``, the last cycle's scale), kept inside the bracket, else a
        bisection (geometric while the bracket spans decades). Returns the best admissible."""
        aim = -0.5 * SCALE_RTOL  # land just inside the limits
        g_good, g_bad = good.violation - 1.0, bad.violation - 1.0
        last = [(u_good, g_good), (u_bad, g_bad)]
        candidate = guess if guess is not None and u_good < guess < u_bad else None
        for _ in range(SCALE_ITERATIONS):
            if g_good >= -SCALE_RTOL or abs(u_bad - u_good) <= 1e-4 * max(abs(u_bad), abs(u_good)):
                break
            if candidate is None:
                (u1, g1), (u2, g2) = last
                secant = u2 - (g2 - aim) * (u2 - u1) / (g2 - g1) if np.isfinite(g2 - g1) and g2 != g1 else None
                lo, hi = min(u_good, u_bad), max(u_good, u_bad)
                if secant is not None and lo < secant < hi:
                    candidate = secant
                elif lo >= 0 and hi > 16 * max(lo, 1e-300):
                    candidate = np.sqrt(max(lo, 1e-6 * hi) * hi)
                else:
                    candidate = 0.5 * (lo + hi)
            trial = self._trial(q, qd, target, scale_of(candidate))
            g = trial.violation - 1.0
            if g <= 0:
                good, u_good, g_good = trial, candidate, g
            else:
                u_bad, g_bad = candidate, g
            last = [last[-1], (candidate, g)]
            candidate = None
        return good

    def _trial(self, q: np.ndarray, qd: np.ndarray, target: np.ndarray, scale: float) -> _Trial:
        """The cycle for the scale ``λ``: integrate the law, then measure it against the limits."""
        dt, xd0, x0 = self.dt, self._xd_ref, self._x_ref
        xd1 = xd0 + scale * (target - xd0) if scale >= 0 else (1.0 + scale) * xd0
        xdd = (xd1 - xd0) / dt
        x_ref = x0 + dt * xd0 + 0.5 * dt * dt * xdd
        if self._compiled is not None:
            qc, w1, qdd, violation, error, regularity, start = self._compiled(xdd)
            if regularity > COMPILED_RTOL:
                return _Trial(scale, xd1, xdd, qc, w1, qdd, x_ref, violation, False, error, start, True)
        qc, w1, peak, hold, error, (limit_form, restored), start = self._python(q, xd0, xdd, x0, self._previous)
        trial = self._measured(scale, xd1, xdd, qc, w1, qd, x_ref, peak, hold, limit_form, error, start)
        trial.restored = restored
        return trial

    def _measured(self, scale: float, xd1: np.ndarray, xdd: np.ndarray, qc: np.ndarray, w1: np.ndarray,
                  qd: np.ndarray, x_ref: np.ndarray, peak: float, hold: np.ndarray, limit_form: bool,
                  error: float, start: float) -> _Trial:
        """The trial with its violation: the largest ratio of a limited quantity to its bound.

        The next cycle must have a way within the limits, to first order: holding the reference
        (``|q̈_hold| ≤ a`` and ``|q̇ + dt·q̈_hold| ≤ v``), or braking it by ``(1 + λ*)`` so the fastest
        joint lands on its speed limit (``q̇' = (1 + λ*)(q̇ + dt·q̈_hold)``, ``|q̇' − q̇|/dt ≤ a``) —
        near a second singularity a held reference outruns the speed limit and a brake must
        be possible. The position's: ``(q̇²/(2a) + |q̇|·dt)/room``, ``inf`` past a limit; with
        jerk limits also ``|q̈_hold − q̈|/(j·dt)``."""
        inv_v, inv_a, inv_j, lower, upper = self._bounds
        dt = self.dt
        qdd = (w1 - qd) / dt
        # the next cycle: hold (λ = 0), or brake the fastest joint onto its speed limit (λ*):
        # q̇' ≈ (1 + λ)(q̇ + dt·q̈_hold)
        held = w1 + dt * hold
        brake = min(max(float(np.min(1.0 / np.maximum(np.abs(held) * inv_v, 1e-300))) - 1.0, -1.0), 0.0)
        next_cycle = min(max(float(np.max(np.abs(hold) * inv_a)), float(np.max(np.abs(held) * inv_v))),
                         max(float(np.max(np.abs(brake * w1 + (1 + brake) * dt * hold) * inv_a)) / dt,
                             float(np.max(np.abs((1 + brake) * held) * inv_v))))
        violation = max(peak, float(np.max(np.abs(w1) * inv_v)), float(np.max(np.abs(qdd) * inv_a)), next_cycle)
        if inv_j is not None:  # this cycle's jerk, and the next cycle's to the holding acceleration
            if self._qdd is not None:
                violation = max(violation, float(np.max(np.abs(qdd - self._qdd) * inv_j)) / self.dt)
            violation = max(violation, float(np.max(np.abs(hold - qdd) * inv_j)) / self.dt)
        room = np.where(w1 > 0, upper - qc, qc - lower) + POSITION_TOLERANCE
        if np.any(room < 0):
            violation = float("inf")
        else:  # room to stop: q̇²/(2a) braking, plus a cycle at q̇ before the brake acts
            stop = w1 * w1 * (0.5 * inv_a) + np.abs(w1) * self.dt
            violation = max(violation, float(np.max(stop / np.maximum(room, 1e-300))))
        return _Trial(scale, xd1, xdd, qc, w1, qdd, x_ref, violation, limit_form, error, start)
