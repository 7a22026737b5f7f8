r"""The baseline "IK at each Cartesian waypoint, then time-optimal retiming".

What users do with MoveIt's Cartesian paths (``computeCartesianPath``: waypoints every
``eef_step`` of Cartesian distance, IK of each seeded by the previous solution, then a
time parameterisation such as TOTG or toppra):

1. sample the task path at evenly spaced Cartesian **arc length** (``n_samples`` points);
2. solve IK at each sample by least squares on ``f(q) = x_k`` (scipy ``least_squares``
   with the Jacobian), seeded by the previous solution — for an exit the first seed *is*
   the singular configuration, where ``Jᵀr = 0`` for a residual along ``u_n`` (or along any
   lost direction) and the solver stalls at once. Like KDL's and TRAC-IK's random restarts, a failed sample is
   retried from the seed plus a small random perturbation (``retries`` times, fixed seed);
3. spline the joint waypoints in normalised arc length (a not-a-knot cubic, as toppra's
   ``SplineInterpolator``);
4. retime with toppra under the joint velocity and acceleration limits on a uniform grid
   (:func:`feasplan.planning.timing.toppra.retime_toppra`).

Figures: success, duration, the dense peak ``|q̇|/limit`` and ``|q̈|/limit``
(:func:`~feasplan.planning.timing.toppra.limit_ratios`), the largest joint step between waypoints
(MoveIt's ``jump_threshold`` check), and the largest distance of ``f(q_spline(s))`` from
the task path (to the nearest point of a dense polyline), with its part along the lost
directions (``u_n`` at rank ``n − 1``).
Near a singular end ``q(s) − q_s ~ √s`` in arc length, so the spline's derivative is huge
there and toppra must crawl (docs/method.md §6).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..planning.timing.toppra import limit_ratios, retime_toppra
from ..robots.robot import Robot
from ..trajectory.paths import Path, SplinePath

__all__ = ["IKRetimeResult", "ik_then_toppra", "polyline_distance", "IK_RTOL"]

IK_RTOL = 1e-9
"""An IK sample is solved when ``‖f(q) − x_k‖ ≤ IK_RTOL·max(1, ‖x_k‖)``."""

PERTURBATION = 1e-3
"""Size [rad] of the random seed perturbation of an IK retry."""


@dataclass(frozen=True)
class IKRetimeResult:
    """The outcome of the IK-then-toppra baseline.

    Attributes:
        status: ``"ok"``, ``"ik_failed"`` or ``"retime_failed"``.
        reason: one sentence.
        n_samples: Cartesian waypoints.
        ik_retries: perturbed restarts needed over all samples.
        q: joint waypoints, shape ``(n_samples, n)`` (as far as IK got).
        max_joint_step: largest ``‖q_k − q_{k−1}‖_∞`` [rad].
        duration: of the retimed motion [s] (``nan`` if none).
        ratios: dense ``{"velocity": max |q̇|/v, "acceleration": max |q̈|/a}``.
        max_deviation: max distance of ``f(q_spline(s))`` from the path [task units].
        max_deviation_u_n: max size of that deviation along the lost directions (``u_n``).
        elapsed: seconds for ``ik``, ``spline``, ``retime`` and ``total``.
    """

    status: str
    reason: str
    n_samples: int
    ik_retries: int
    q: np.ndarray
    max_joint_step: float = float("nan")
    duration: float = float("nan")
    ratios: dict[str, float] = field(default_factory=dict)
    max_deviation: float = float("nan")
    max_deviation_u_n: float = float("nan")
    elapsed: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def polyline_distance(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Vectors from each of ``points`` (M, m) to the nearest point of the polyline ``line`` (K, m).

    Returns:
        ``(M, m)``: ``nearest − point``.
    """
    keep = np.concatenate([[True], np.any(np.diff(line, axis=0) != 0, axis=1)])
    line = line[keep]  # no zero-length segments
    from scipy.spatial import cKDTree  # lazily: keeps scipy off feasplan's start-up

    tree = cKDTree(line)
    _, idx = tree.query(points)
    best = line[idx] - points
    for a_off, b_off in ((-2, -1), (-1, 0), (0, 1), (1, 2)):
        ia = np.clip(idx + a_off, 0, len(line) - 1)
        ib = np.clip(idx + b_off, 0, len(line) - 1)
        a, b = line[ia], line[ib]
        seg = b - a
        den = np.einsum("ij,ij->i", seg, seg)
        proj = np.einsum("ij,ij->i", points - a, seg)
        tau = np.where(den > 0, proj / np.where(den > 0, den, 1.0), 0.0)
        near = a + np.clip(tau, 0.0, 1.0)[:, None] * seg
        cand = near - points
        better = np.linalg.norm(cand, axis=1) < np.linalg.norm(best, axis=1)
        best[better] = cand[better]
    return best


def _dense_parameters(s0: float, s1: float, n: int = 8001) -> np.ndarray:
    """``[s0, s1]`` uniformly, plus geometric grading at both ends; shape ``(N,)``."""
    span = s1 - s0
    graded = np.geomspace(1e-10, 0.05, 400) * span
    s = np.unique(np.concatenate([np.linspace(s0, s1, n), s0 + graded, s1 - graded]))
    return s[np.concatenate([[True], np.diff(s) > 1e-13 * span])]


def ik_then_toppra(robot: Robot, task_path: Path, q_start: np.ndarray, vmax: np.ndarray,
                   amax: np.ndarray, *, reverse: bool = False, n_samples: int = 100,
                   grid_points: int = 200, lost: np.ndarray | None = None, retries: int = 5,
                   seed: int = 0) -> IKRetimeResult:
    """Run the baseline on ``task_path``, starting the motion at ``q_start``.

    Args:
        robot: the robot (same task chart as the path).
        task_path: ``ξ(σ)`` on ``[s_start, s_end]``.
        q_start: configuration at the start of the motion, shape ``(n,)``.
        vmax, amax: joint limits ``(n,)`` [rad/s], [rad/s²].
        reverse: the motion runs from ``s_end`` to ``s_start`` (an approach planned from its
            singular end).
        n_samples: Cartesian waypoints at even arc length (including both ends).
        grid_points: toppra's uniform grid.
        lost: the lost directions at the singular end as columns (``(m, k)``; ``u_n`` when
            one), for the deviation along them, or ``None``.
        retries: perturbed IK restarts per sample.
        seed: of the perturbations.
    """
    from scipy.optimize import least_squares  # lazily: keeps scipy off feasplan's start-up

    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    vmax, amax = np.asarray(vmax, float), np.asarray(amax, float)
    sig = _dense_parameters(task_path.s_start, task_path.s_end)
    if reverse:
        sig = sig[::-1]
    line = task_path.evaluate_many(sig)[0]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    length = float(arc[-1])
    targets_s = np.interp(np.linspace(0.0, length, n_samples), arc, sig)
    targets = task_path.evaluate_many(targets_s)[0]
    # -- IK, seeded by the previous solution
    qs = [np.asarray(q_start, float)]
    used = 0
    for k in range(1, n_samples):
        x_k = targets[k]
        tol = IK_RTOL * max(1.0, float(np.linalg.norm(x_k)))
        seed_q = qs[-1]
        sol = None
        for attempt in range(retries + 1):
            start = seed_q if attempt == 0 else (
                seed_q + PERTURBATION * rng.standard_normal(seed_q.size))
            sol = least_squares(lambda q, x=x_k: robot.fk(q) - x, start, jac=robot.jacobian,
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100)
            if np.linalg.norm(sol.fun) <= tol:
                used += attempt
                break
        else:
            elapsed = {"ik": time.perf_counter() - t0, "total": time.perf_counter() - t0}
            return IKRetimeResult("ik_failed", f"IK failed at waypoint {k}/{n_samples - 1} "
                                  f"(residual {np.linalg.norm(sol.fun):.2g} after {retries} "
                                  "restarts)", n_samples, used + retries, np.array(qs),
                                  elapsed=elapsed)
        qs.append(sol.x)
    q = np.array(qs)
    t_ik = time.perf_counter()
    step = float(np.max(np.abs(np.diff(q, axis=0))))
    # -- spline in normalised arc length, and its geometric deviation from the path
    u = np.linspace(0.0, 1.0, n_samples)
    spline = SplinePath(u, q, k=3)
    dense_u = np.unique(np.concatenate([np.linspace(0, 1, 4001), np.geomspace(1e-7, 0.05, 200),
                                        1 - np.geomspace(1e-7, 0.05, 200)]))
    x_spline = robot.fk_many(spline.evaluate_many(dense_u)[0])
    dev = polyline_distance(x_spline, line)
    max_dev = float(np.max(np.linalg.norm(dev, axis=1)))
    max_dev_n = float(np.max(np.linalg.norm(dev @ lost, axis=1))) if lost is not None else float("nan")
    t_spline = time.perf_counter()
    # -- toppra
    timing = retime_toppra(spline, vmax, amax, np.linspace(0.0, 1.0, grid_points))
    t_end = time.perf_counter()
    elapsed = {"ik": t_ik - t0, "spline": t_spline - t_ik, "retime": t_end - t_spline,
               "total": t_end - t0}
    common = {"n_samples": n_samples, "ik_retries": used, "q": q, "max_joint_step": step,
              "max_deviation": max_dev, "max_deviation_u_n": max_dev_n, "elapsed": elapsed}
    if not timing.ok:
        return IKRetimeResult("retime_failed", timing.message, **common)
    ratios = limit_ratios(spline, timing.time_law, vmax, amax)
    return IKRetimeResult("ok", f"{n_samples} waypoints, toppra on {grid_points} points: "
                          f"{timing.duration:.4g} s", duration=timing.duration, ratios=ratios,
                          **common)
