"""Leave and reach the UR5's elbow singularity exactly, with feasplan's Python API.

The UR5 at q3 = 0 (arm stretched) cannot move its tool along the arm, outwards or
inwards, with q̇ = J⁺ẋ. feasplan analyses the configuration (Section 3: a ≠ 0, so an
inward acceleration sign(a)·u_n is feasible), plans a straight-line exit towards the
shoulder and an approach back into the stretched arm, retimes both under the UR5's joint
limits with toppra and verifies them by simulating the paper's open-loop SVD law.

Run:  python examples/exit_ur5_elbow.py [--out DIR]
Prints the analysis, a table of the figures and the time per stage, and writes
DIR/exit_ur5_elbow.png (joint velocities against limits and task error).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import feasplan

VMAX = np.full(6, np.pi)  # [rad/s]
AMAX = np.full(6, 15.0)  # [rad/s²]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder for the PNG")
    args = parser.parse_args()

    robot = feasplan.make_robot("ur5")
    q_s = robot.named_configurations["elbow"]
    s = feasplan.analyze(robot.centred_at(q_s), q_s)
    print(s.summary(), "\n")

    # 15 cm towards the shoulder (the feasible side), 5 cm sideways, a small tool rotation
    goal = s.x + 0.15 * s.feasible_acceleration_direction + 0.05 * s.U[:, 0]
    goal[5] += 0.2
    exit_plan = feasplan.plan_exit(robot, q_s, goal, path="line", velocity=VMAX, acceleration=AMAX)
    q_start = q_s + np.array([0.3, 0.35, -0.9, 0.2, 0.1, 0.3])
    approach = feasplan.plan_approach(robot, q_s, q_start, path="free", velocity=VMAX,
                                      acceleration=AMAX)

    print(f"{'plan':<10} {'status':<8} {'T [s]':>7} {'max err':>9} {'|q̇|/lim':>8} "
          f"{'path':>7} {'lift':>7} {'retime':>7} {'verify':>7}  [ms]")
    for label, res in (("exit", exit_plan), ("approach", approach)):
        sim = res.verification.simulation if res.verification else None
        t = {k: 1e3 * v for k, v in res.timings.items()}
        print(f"{label:<10} {res.status:<8} {res.duration:7.3f} "
              f"{sim.max_task_error if sim else float('nan'):9.2e} "
              f"{sim.max_velocity_ratio if sim else float('nan'):8.4f} "
              f"{t.get('path', 0):7.1f} {t.get('lift', 0):7.1f} {t.get('retime', 0):7.1f} "
              f"{t.get('verify', 0):7.1f}")
        print(f"           {res.message}")
    if approach.ok:
        gap = np.linalg.norm(approach.verification.simulation.q[-1] - q_s)
        print(f"\napproach ends {gap:.2e} rad from the singular configuration")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex="col")
    for col, (label, res) in enumerate((("exit", exit_plan), ("approach", approach))):
        if res.verification is None:
            continue
        sim = res.verification.simulation
        for j in range(6):
            axes[0, col].plot(sim.t, sim.qd[:, j] / VMAX[j], label=f"q̇{j + 1}")
        axes[0, col].axhline(1, color="k", ls=":")
        axes[0, col].axhline(-1, color="k", ls=":")
        axes[0, col].set_title(f"{label}: joint velocity / limit")
        axes[0, col].legend(fontsize=7, ncol=3)
        axes[1, col].semilogy(sim.t, np.maximum(sim.task_error, 1e-17))
        axes[1, col].set_title("task error (position [m] and chart [rad])")
        axes[1, col].set_xlabel("t [s]")
    fig.suptitle("UR5 elbow singularity: exit and approach, verified by the open-loop SVD law")
    fig.tight_layout()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "exit_ur5_elbow.png")
    fig.savefig(path, dpi=100)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
