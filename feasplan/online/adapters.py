r"""What robot interfaces take, from servo steps: pure Python, no ROS or vendor library.

- :func:`servo_j` — the arguments of ur_rtde's ``RTDEControlInterface.servoJ(q, speed,
  acceleration, time, lookahead_time, gain)``, one call per cycle (the servo's ``dt`` is
  ``time``: 0.002 s for an e-Series at 500 Hz, 0.008 s for a CB3 at 125 Hz). ``speed`` and
  ``acceleration`` are not used by the controller in current ur_rtde versions; they are
  filled with the cycle's peak ``|q̇|`` and ``|q̈|``.
- :func:`to_chunks` — the servo's states at its own period resampled to a faster controller's
  tick (libfranka's 1 kHz joint-position callback) by the cubic Hermite interpolant of
  ``(q, q̇)`` at both ends of each cycle: positions and velocities continuous, exactly the
  servo's states at the cycle boundaries.
- :func:`joint_trajectory_stream` — a ROS 2 ``trajectory_msgs/JointTrajectory`` (as a dict)
  per cycle, one point at ``time_from_start = dt``, every joint by its robot's name (locked
  joints included, at rest), for ``joint_trajectory_controller``'s streaming mode.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..robots.robot import Robot
from ..trajectory.hermite import hermite_basis
from ..trajectory.samples import JointSamples
from .step import ServoStep

__all__ = ["ServoJCommand", "servo_j", "to_chunks", "joint_trajectory_stream", "LOOKAHEAD_RANGE", "GAIN_RANGE"]

LOOKAHEAD_RANGE = (0.03, 0.2)
"""``servoJ``'s ``lookahead_time`` [s], as URScript allows it."""

GAIN_RANGE = (100.0, 2000.0)
"""``servoJ``'s proportional ``gain``, as URScript allows it."""


@dataclass(frozen=True)
class ServoJCommand:
    """The arguments of one ``servoJ`` call, in its order (``tuple(command)`` or ``*command``)."""

    q: list[float]
    speed: float
    acceleration: float
    time: float
    lookahead_time: float
    gain: float

    def __iter__(self) -> Iterator[object]:
        return iter((self.q, self.speed, self.acceleration, self.time, self.lookahead_time, self.gain))


def servo_j(steps: Iterable[ServoStep], dt: float, lookahead_time: float = 0.1,
            gain: float = 300.0) -> Iterator[ServoJCommand]:
    """``servoJ`` arguments for each step (``rtde_c.servoJ(*command)`` once per cycle, with
    ``initPeriod``/``waitPeriod`` around it).

    Args:
        steps: servo steps (e.g. a generator that calls :meth:`Servo.step` each cycle).
        dt: the servo's period [s] (the call's blocking ``time``).
        lookahead_time: in :data:`LOOKAHEAD_RANGE` [s].
        gain: in :data:`GAIN_RANGE`.

    Raises:
        InvalidInput: an argument outside what URScript accepts.
    """
    if not (LOOKAHEAD_RANGE[0] <= lookahead_time <= LOOKAHEAD_RANGE[1]):
        raise InvalidInput(f"lookahead_time: {lookahead_time!r} [s]; allowed: {LOOKAHEAD_RANGE[0]} … "
                           f"{LOOKAHEAD_RANGE[1]} s (URScript servoj)")
    if not (GAIN_RANGE[0] <= gain <= GAIN_RANGE[1]):
        raise InvalidInput(f"gain: {gain!r}; allowed: {GAIN_RANGE[0]:g} … {GAIN_RANGE[1]:g} (URScript servoj)")
    if not (np.isfinite(dt) and dt > 0):
        raise InvalidInput(f"dt: {dt!r} [s]; allowed: the servo's period, > 0")
    for step in steps:
        yield ServoJCommand([float(v) for v in step.q], float(np.max(np.abs(step.qd))),
                            float(np.max(np.abs(step.qdd))), float(dt), float(lookahead_time), float(gain))


def to_chunks(q: object, qd: object, dt: float, tick: float = 0.001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Resample servo states to a faster tick by cubic Hermite interpolation.

    On the cycle ``[t_k, t_k + dt]`` with ``s = (t − t_k)/dt``:
    ``q(s) = h00 q_k + h10 dt q̇_k + h01 q_{k+1} + h11 dt q̇_{k+1}`` (the Hermite basis), so
    ``q`` and ``q̇`` are continuous and equal the servo's at every ``t_k``.

    Args:
        q: the states at ``t_k = k·dt``, shape ``(K + 1, n)`` [rad] (the first is where the
            servo started).
        qd: their velocities, ``(K + 1, n)`` [rad/s].
        dt: the servo's period [s]; a whole multiple of ``tick``.
        tick: the controller's period [s] (libfranka: 0.001).

    Returns:
        ``(t (M,), q (M, n), qd (M, n))`` at ``t = j·tick``, ``j = 0 … K·dt/tick``.

    Raises:
        InvalidInput: shapes that differ, or ``dt`` not a multiple of ``tick``.
    """
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    if q.ndim != 2 or q.shape != qd.shape or q.shape[0] < 2:
        raise InvalidInput(f"to_chunks needs q and qd of one shape (K + 1 ≥ 2, n), got {q.shape} and {qd.shape}")
    ratio = dt / tick
    per = int(round(ratio))
    if not (tick > 0 and per >= 1 and math.isclose(ratio, per, rel_tol=1e-9)):
        raise InvalidInput(f"dt: {dt!r} [s] must be a whole multiple of tick = {tick!r} [s]")
    (h00, h10, h01, h11), (d00, d10, d01, d11) = hermite_basis(np.arange(per) / per)
    a, b, va, vb = q[:-1, None, :], q[1:, None, :], qd[:-1, None, :], qd[1:, None, :]
    col = (slice(None), None)  # broadcast the basis over cycles and joints
    pos = h00[col] * a + h10[col] * dt * va + h01[col] * b + h11[col] * dt * vb
    vel = (d00[col] * a + d10[col] * dt * va + d01[col] * b + d11[col] * dt * vb) / dt
    K, n = q.shape[0] - 1, q.shape[1]
    positions = np.vstack([pos.reshape(K * per, n), q[-1:]])
    velocities = np.vstack([vel.reshape(K * per, n), qd[-1:]])
    return np.arange(K * per + 1) * tick, positions, velocities


def joint_trajectory_stream(robot: Robot, steps: Iterable[ServoStep], dt: float) -> Iterator[dict[str, object]]:
    """A one-point ``trajectory_msgs/JointTrajectory`` (as a dict: ``joint_names``, ``points``
    with ``positions``, ``velocities``, ``accelerations`` and ``time_from_start: {sec,
    nanosec}``; the header is the sender's) for each step, every joint of ``robot`` by name —
    :meth:`JointSamples.every_joint <feasplan.trajectory.samples.JointSamples.every_joint>` and
    :meth:`~feasplan.trajectory.samples.JointSamples.to_joint_trajectory` of that one sample."""
    if not (np.isfinite(dt) and dt > 0):
        raise InvalidInput(f"dt: {dt!r} [s]; allowed: the servo's period, > 0")
    t, empty = np.array([float(dt)]), np.zeros((1, robot.n_task))
    for step in steps:
        sample = JointSamples(t, step.q[None, :], step.qd[None, :], step.qdd[None, :], empty, empty,
                              tuple(robot.joint_names))
        yield sample.every_joint(robot).to_joint_trajectory()
