"""Reproduce Section 6 of Chevallereau & Rabah (CESA'96) with feasplan.

Planar 2R, l1 = l2 = 1, starting at full extension q(0) = (0, 0), asked to follow
ξ(t) = (2 − t², 0): straight in along the degenerate direction u_n = e1.

1. Without initial error the open-loop SVD law (Theorem 4.1) follows it exactly on both
   branches, leaving with w(0) = ±(−1, 2).
2. With q(0) = (0, 1e−3) the open loop keeps the 1e−3 error, the closed loop (Section 5,
   k = 10, c = 50, T = 0.2) removes it, damped least squares deviates, and from the exact
   singularity the pseudo-inverse and DLS do not move along u_n at all.

Run:  python examples/paper_section6.py [--out DIR]
Prints a table and writes DIR/paper_section6.png (task error against time, log scale).
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import feasplan
from feasplan.control import ClosedLoop, DampedLeastSquares, OpenLoop, PseudoInverse
from feasplan.simulation.simulator import simulate
from feasplan.trajectory.reference import formula_trajectory


def run() -> list[tuple[str, feasplan.simulation.simulator.SimulationResult]]:
    robot = feasplan.make_robot("planar2r", l1=1.0, l2=1.0)
    traj = formula_trajectory(["2 - t^2", "0"], duration=1.0)
    q0 = np.zeros(2)
    err = np.array([0.0, 1e-3])
    cases = [
        ("open loop, branch +1, exact start", OpenLoop(robot, +1), None),
        ("open loop, branch -1, exact start", OpenLoop(robot, -1), None),
        ("pseudo-inverse J+ξ̇, exact start", PseudoInverse(robot), None),
        ("DLS λ=0.01, exact start", DampedLeastSquares(robot, 1e-2), None),
        ("open loop, q(0)=(0,1e-3)", OpenLoop(robot), err),
        ("closed loop k=10 c=50 T=0.2, q(0)=(0,1e-3)", ClosedLoop(robot, q0, k=10, c=50, T=0.2), err),
        ("pseudo-inverse + feedback k=10, q(0)=(0,1e-3)", PseudoInverse(robot, k=10.0), err),
        ("DLS λ=0.01, q(0)=(0,1e-3)", DampedLeastSquares(robot, 1e-2), err),
        ("DLS λ=0.01 + feedback k=10, q(0)=(0,1e-3)", DampedLeastSquares(robot, 1e-2, k=10.0), err),
    ]
    t_eval = np.concatenate([[0.0], np.geomspace(1e-4, 1.0, 400)])
    return [(label, simulate(robot, traj, ctrl, q0, initial_error=e, samples=t_eval, q_singular=q0))
            for label, ctrl, e in cases]


def table(results) -> str:
    head = f"{'case':<48} {'max err':>10} {'final err':>10} {'w(0)':>18} {'max|q̇|':>8}"
    lines = [head, "-" * len(head)]
    for label, r in results:
        w0 = "(" + ", ".join(f"{v:+.3f}" for v in r.qd[0]) + ")"
        lines.append(f"{label:<48} {r.max_task_error:10.2e} {r.final_task_error:10.2e} {w0:>18} "
                     f"{r.max_joint_speed.max():8.3f}")
    return "\n".join(lines)


def plot(results, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for label, r in results:
        ax = ax0 if "exact start" in label else ax1
        ax.semilogy(r.t[1:], np.maximum(r.task_error[1:], 1e-17), label=label.split(",")[0]
                    + ("" if "exact" not in label else label.split(",")[1]))
    for ax, title in ((ax0, "start exactly at the singularity q(0) = (0, 0)"),
                      (ax1, "initial error q(0) = (0, 1e−3)")):
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    ax0.set_ylabel("task error ‖ξ(t) − f(q(t))‖ [m]")
    fig.suptitle("Paper Section 6: planar 2R, ξ(t) = (2 − t², 0)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder for paper_section6.png")
    args = parser.parse_args()
    results = run()
    print(table(results))
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "paper_section6.png")
    plot(results, path)
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
