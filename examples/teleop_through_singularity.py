"""Teleoperate through a singularity: feasplan's online servo against Servo's scaling and DLS.

Two scripted teleoperation sessions at 500 Hz (the twist a space mouse or a visual servo
would send each cycle), the states fed back each cycle:

- the UR5 at its stretched elbow (σ_n = 0): 1 s inwards along sign(a)·u_n, then 1 s back
  outwards along the same line, into the stretched arm again;
- the PUMA 560 at its wrist singularity (q5 = 0, a = 0) for 2 s: a rotation about the lost
  axis plus one about the wrist's own axis. From rest no motion can start it (Proposition
  3.2); the servo first turns joints 4 and 6 against each other at fixed pose (its
  self-motion) until the command's direction lies in Im J, then follows it.

feasplan's servo (the paper's law through σ_n = 0, infeasible parts dropped and reported)
against MoveIt Servo's singularity scaling (halts at κ ≥ 30) and damped least squares
(λ = 0.01), both as velocity commands under the same speed limits. Printed for each: how far
the tool got along the commanded line, and how far it strayed from that line; feasplan's
servo also follows its own reference to ~1e−9.

Run:  python examples/teleop_through_singularity.py [--out DIR]
Prints each session's figures and writes DIR/teleop_through_singularity.png.
"""

from __future__ import annotations

import argparse
import os
from types import SimpleNamespace

import numpy as np

import feasplan
from feasplan.bench.servo import ServoSingularityScaling
from feasplan.online import Servo

DT = 0.002  # [s]


def sessions():
    """(name, robot, q0, twist(k) in the chart centred at q0, cycles)."""
    ur5 = feasplan.make_robot("ur5")
    q_e = ur5.named_configurations["elbow"]
    s = feasplan.analyze(ur5.centred_at(q_e), q_e)
    inward = s.feasible_acceleration_direction

    def ur5_twist(k: int) -> np.ndarray:
        # 1 s inwards, then 1 s back out along the same line: the servo slows into the stretched arm
        return 0.05 * inward if k * DT < 1.0 else -0.05 * inward

    puma = feasplan.make_robot("puma560")
    q_w = puma.named_configurations["wrist"]
    p = feasplan.analyze(puma.centred_at(q_w), q_w)
    lost, wrist = p.u_n, p.U[:, 0]
    return [("UR5 stretched elbow", ur5, q_e, ur5_twist, 1000),
            ("PUMA 560 wrist (a = 0)", puma, q_w, lambda k: 0.3 * lost + 0.3 * wrist, 1000)]


def run_feasplan(robot, q0, twist, cycles):
    servo = Servo(robot, dt=DT)
    servo.reset(q0)
    q, qd = q0.copy(), np.zeros(q0.size)
    path, statuses, errors, rho = [q0.copy()], {}, [], []
    for k in range(cycles):
        step = servo.step(q, qd, twist(k))
        q, qd = step.q, step.qd
        path.append(q.copy())
        statuses[step.status.value] = statuses.get(step.status.value, 0) + 1
        errors.append(step.task_error)
        rho.append(step.inverse_condition)
    return np.array(path), statuses, max(errors), np.array(rho)


def run_velocity_law(robot, q0, twist, cycles, law):
    chart = robot.centred_at(q0)
    q = q0.copy()
    path = [q.copy()]
    for k in range(cycles):
        w = law(chart, q, twist(k))
        ratio = float(np.max(np.abs(w) / robot.limits.velocity))
        q = q + DT * (w / ratio if ratio > 1 else w)
        path.append(q.copy())
    return np.array(path)


def along_and_off(x: np.ndarray, direction: np.ndarray) -> tuple[float, float]:
    """The tool's farthest progress along the commanded line, and its largest distance from
    the line (``x``: displacements from the start, (K, m); ``direction``: unit)."""
    along = x @ direction
    off = np.linalg.norm(x - along[:, None] * direction, axis=1)
    return float(along.max()), float(off.max())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder for the PNG")
    args = parser.parse_args()

    def servo_rule(chart, q, xd):
        return ServoSingularityScaling(chart, k=0.0, velocity_limits=chart.limits.velocity)(
            0.0, q, SimpleNamespace(xd=xd, x=0.0))  # k = 0: no feedback, x unused

    def dls(chart, q, xd):
        J = chart.jacobian_unchecked(q)
        return J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(J.shape[0]), xd)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
    for row, (name, robot, q0, twist, cycles) in enumerate(sessions()):
        chart = robot.centred_at(q0)
        commanded = np.cumsum([np.zeros(robot.n_task)] + [DT * twist(k) for k in range(cycles)], axis=0)
        runs = {"feasplan servo": run_feasplan(robot, q0, twist, cycles)}
        paths = {"feasplan servo": runs["feasplan servo"][0],
                 "MoveIt Servo scaling": run_velocity_law(robot, q0, twist, cycles, servo_rule),
                 "DLS λ = 0.01": run_velocity_law(robot, q0, twist, cycles, dls)}
        t = np.arange(cycles + 1) * DT
        x0 = chart.fk(q0)
        print(f"\n{name}: {cycles} cycles at {1 / DT:g} Hz")
        direction = twist(0) / np.linalg.norm(twist(0))
        print(f"  {'method':<22} {'farthest along':>15} {'off the line, max':>18}")
        for method, path in paths.items():
            x = chart.fk_many(path) - x0
            along, off = along_and_off(x, direction)
            print(f"  {method:<22} {along:15.4f} {off:18.2e}")
            axes[row, 0].plot(t, x @ direction, label=method)
        _, statuses, error, rho = runs["feasplan servo"]
        print(f"  feasplan statuses: {', '.join(f'{v} {k}' for k, v in sorted(statuses.items()))}; "
              f"max ‖x_ref − f(q)‖ = {error:.1e}")
        axes[row, 0].plot(t, commanded @ direction, "k:", label="integral of the command")
        axes[row, 0].set(title=f"{name}: along the commanded line", xlabel="t [s]",
                         ylabel="(x(t) − x(0))·d [m | rad]")
        axes[row, 0].legend(fontsize=8)
        axes[row, 1].semilogy(t[1:], np.maximum(rho, 1e-18))
        axes[row, 1].set(title="feasplan servo: 1/κ_F at each cycle (0 on the singular set)", xlabel="t [s]")
    path = os.path.join(args.out, "teleop_through_singularity.png")
    fig.savefig(path, dpi=90)
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
