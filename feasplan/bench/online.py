r"""The online servo in ``feasplan bench``: the time of a cycle, and what a teleoperation loop
gets out of an exact singularity.

**Per-cycle time** (:func:`cycle_times`): :meth:`feasplan.online.Servo.step` wall time over
a scripted run of :data:`CYCLES` cycles at ``dt = 2 ms``, one process on one core: the UR5
leaving its stretched elbow along ``sign(a)·u_n`` (the near-singular cycles included) and
the Panda (7 joints) moving from ``ready``. Median, 99th percentile and maximum.

**From σ_n = 0** (:func:`exit_from_singularity`): the UR5 at ``q_singular: elbow``, a constant
twist of 0.05 m/s along ``sign(a)·u_n`` for 1 s at ``dt = 2 ms``, the states fed back each
cycle. feasplan's servo against the per-cycle laws teleoperation stacks run, each stepped
as a velocity command ``q ← q + w·dt`` with Servo's uniform joint-speed scaling:

- MoveIt Servo's singularity scaling (:mod:`feasplan.bench.servo`): ``κ = ∞ ≥ 30`` at the
  start — it halts;
- damped least squares ``λ = 0.01`` (KDL's ``ChainIkSolverVel_wdls``, pink, mink);
- J-PARSE ``γ = 0.1`` (:func:`~feasplan.control.baselines.jparse_inverse`);
- the truncated pseudo-inverse.

Reported: the displacement along the command, its fraction of ``0.05 m``, the distance off
the commanded line and the peak ``|q̇|/limit``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from types import SimpleNamespace

import numpy as np

__all__ = ["online_section", "cycle_times", "exit_from_singularity", "CYCLES", "DT", "SPEED"]

CYCLES = 500
"""Cycles per run (1 s at :data:`DT`)."""

DT = 0.002
"""The control period [s] (ur_rtde ``servoJ`` at 500 Hz)."""

SPEED = 0.05
"""The commanded speed along ``sign(a)·u_n`` [m/s]."""


def _servo_run(servo, q0: np.ndarray, twist: Callable[[int], np.ndarray], cycles: int) -> tuple[list, list]:
    servo.reset(q0)
    q, qd = q0.copy(), np.zeros(q0.size)
    steps, times = [], []
    for k in range(cycles):
        command = twist(k)
        start = time.perf_counter()
        step = servo.step(q, qd, command)
        times.append(time.perf_counter() - start)
        steps.append(step)
        q, qd = step.q, step.qd
    return steps, times


def cycle_times(cycles: int = CYCLES, compiled: str = "native") -> list[dict[str, object]]:
    """Per-cycle wall time of :meth:`Servo.step` on two scripted runs (see the module docstring),
    its regular cycles run as ``compiled`` (:data:`feasplan.online.servo.COMPILED_MODES`)."""
    import feasplan
    from feasplan.online import Servo

    rows = []
    ur5 = feasplan.make_robot("ur5")
    q_s = ur5.named_configurations["elbow"]
    d = feasplan.analyze(ur5.centred_at(q_s), q_s).feasible_acceleration_direction
    panda = feasplan.make_robot("panda")
    q_r = panda.named_configurations["ready"]
    runs = (("ur5: out of the stretched elbow", ur5, q_s, lambda k: SPEED * d),
            ("panda: from ready", panda, q_r,
             lambda k: np.array([0.05, -0.03, 0.02, 0.1, -0.1, 0.2]) * np.cos(2 * np.pi * k * DT)))
    for label, robot, q0, twist in runs:
        servo = Servo(robot, dt=DT, compiled=compiled)
        _servo_run(servo, q0, twist, 20)  # warm: the compiled cycle is built (and compiled) once
        steps, times = _servo_run(servo, q0, twist, cycles)
        ms = np.array(times) * 1e3
        statuses: dict[str, int] = {}
        for step in steps:
            statuses[step.status.value] = statuses.get(step.status.value, 0) + 1
        rows.append({"run": label, "joints": robot.n_joints, "cycles": cycles,
                     "median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)),
                     "max_ms": float(ms.max()), "statuses": statuses,
                     "compiled": servo._compiled is not None and servo._compiled.native})
    return rows


def _velocity_run(robot, q0: np.ndarray, law: Callable[[np.ndarray], np.ndarray], velocity: np.ndarray,
                  cycles: int) -> np.ndarray:
    """``q ← q + w·dt`` with ``w = law(q)`` scaled uniformly into the speed limits; the path ``(cycles+1, n)``."""
    q = q0.copy()
    path = [q.copy()]
    for _ in range(cycles):
        w = law(q)
        ratio = float(np.max(np.abs(w) / velocity))
        if ratio > 1:
            w = w / ratio
        q = q + DT * w
        path.append(q.copy())
    return np.array(path)


def exit_from_singularity(cycles: int = CYCLES, compiled: str = "native") -> list[dict[str, object]]:
    """The UR5 from ``σ_n = 0`` along ``sign(a)·u_n`` by each method (see the module docstring)."""
    import feasplan
    from feasplan.bench.servo import ServoSingularityScaling
    from feasplan.control.baselines import jparse_inverse
    from feasplan.online import Servo

    robot = feasplan.make_robot("ur5")
    q_s = robot.named_configurations["elbow"]
    chart = robot.centred_at(q_s)
    d = feasplan.analyze(chart, q_s).feasible_acceleration_direction
    twist = SPEED * d
    limits = robot.limits
    x0 = chart.fk(q_s)

    def row(method: str, path: np.ndarray, note: str = "") -> dict[str, object]:
        moved = chart.fk(path[-1]) - x0
        along = float(moved @ d)
        speeds = np.abs(np.diff(path, axis=0)) / DT
        return {"method": method, "moved_m": along, "fraction": along / (SPEED * cycles * DT),
                "off_line_m": float(np.linalg.norm(moved - along * d)),
                "peak_velocity_ratio": float(np.max(speeds / limits.velocity)), "note": note}

    rows = []
    for accel in (float(limits.acceleration[0]), 30.0):
        servo = Servo(robot, limits.replace(acceleration=np.full(6, accel)), dt=DT, compiled=compiled)
        steps, _ = _servo_run(servo, q_s, lambda k: twist, cycles)
        path = np.array([q_s] + [s.q for s in steps])
        error = max(s.task_error for s in steps)
        rows.append(row(f"feasplan Servo (a = {accel:g} rad/s²)", path,
                        f"{steps[0].status.value} first; max ‖x_ref − f(q)‖ {error:.1e}"))
    servo_rule = ServoSingularityScaling(robot.centred_at(q_s), k=0.0, velocity_limits=limits.velocity)
    reference = SimpleNamespace(xd=twist, x=x0)
    rows.append(row("MoveIt Servo scaling", _velocity_run(chart, q_s, lambda q: servo_rule(0.0, q, reference),
                                                          limits.velocity, cycles),
                    f"status {servo_rule.scaling(q_s, twist)[1]} at κ = ∞"))

    def dls(q: np.ndarray) -> np.ndarray:
        J = chart.jacobian_unchecked(q)
        return J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(6), twist)

    rows.append(row("damped least squares (λ = 0.01)", _velocity_run(chart, q_s, dls, limits.velocity, cycles)))
    rows.append(row("J-PARSE (γ = 0.1)", _velocity_run(
        chart, q_s, lambda q: jparse_inverse(chart.jacobian_unchecked(q)) @ twist, limits.velocity, cycles)))
    rows.append(row("pseudo-inverse", _velocity_run(
        chart, q_s, lambda q: np.linalg.pinv(chart.jacobian_unchecked(q), rcond=1e-8) @ twist, limits.velocity,
        cycles)))
    return rows


def online_section(progress: Callable[[str], None], cycles: int = CYCLES,
                   compiled: str = "native") -> dict[str, object]:
    """Both measurements, for :func:`feasplan.bench.run.run_bench` (the smoke suite runs the
    regular cycles in casadi's virtual machine: no compile to wait for)."""
    progress("  online servo: per-cycle time")
    timing = cycle_times(cycles, compiled)
    progress("  online servo: from σ_n = 0 against Servo, DLS, J-PARSE")
    return {"dt_s": DT, "speed_m_s": SPEED, "timing": timing, "exit": exit_from_singularity(cycles, compiled)}
