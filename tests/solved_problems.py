"""Solved problems: each returns a request (or a stage's input) with its exact answer,
known without the planner — closed forms and quadratures (the closed forms of a timing live
in :mod:`feasplan.bench.optimum`, which the bench uses too). Tests take them from here, so
that each answer is written once.

Units: [rad], [m], [s]; the planar 2R has unit links unless said otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from feasplan import ExitRequest, TrackRequest, formula_trajectory, make_robot
from feasplan.bench.optimum import ik_2r, radial_2r_optimum, rest_to_rest_time
from feasplan.request import limits_from

__all__ = ["Solved", "radial_2r_exit", "RADIAL_JOINT_TRAVEL", "section6_track", "section6_joints",
           "stretched_2r_a", "ik_2r", "rest_to_rest_time", "RADIAL_V", "RADIAL_A", "RADIAL_J"]

RADIAL_V, RADIAL_A, RADIAL_J = 1.5, 10.0, 100.0
"""The radial exit's joint limits: |q̇| ≤ 1.5 rad/s, |q̈| ≤ 10 rad/s², |q⃛| ≤ 100 rad/s³."""

RADIAL_JOINT_TRAVEL = np.array([-np.pi / 3, 2 * np.pi / 3])
"""From full extension to ``(1, 0)`` on branch +1: ``q2 = acos(−1/2)``, ``q1 = −q2/2``."""


@dataclass(frozen=True)
class Solved:
    """A request and what its plan must come out as.

    Attributes:
        request: the request.
        answer: the exact figures (keys named by the function that made it).
    """

    request: object
    answer: dict[str, object] = field(default_factory=dict)


def radial_2r_exit(branch: int | None = 1, jerk: bool = False) -> Solved:
    """The 2R exit from full extension ``(2, 0)`` to ``(1, 0)`` (along the lost direction):
    the joint path is the straight line ``q1 = −q2/2`` and ``q2`` binds, so the optimum is
    one axis's rest-to-rest time over ``2π/3`` (bang-coast-bang; seven segments with jerk).

    Answer: ``duration`` [s], ``q_end`` (branch ±1: ``±RADIAL_JOINT_TRAVEL``), ``optimum`` (the
    dict of :func:`~feasplan.bench.optimum.radial_2r_optimum`).
    """
    robot = make_robot("planar2r", l1=1.0, l2=1.0)
    limits = limits_from(robot, [RADIAL_V] * 2, [RADIAL_A] * 2, [RADIAL_J] * 2 if jerk else None)
    request = ExitRequest(robot=robot, q_singular=[0.0, 0.0], goal=[1.0, 0.0], limits=limits, branch=branch)
    optimum = radial_2r_optimum(1.0, RADIAL_V, RADIAL_A, RADIAL_J if jerk else None)
    sign = 1 if branch is None else branch
    return Solved(request, {"duration": optimum["T"], "q_end": sign * RADIAL_JOINT_TRAVEL, "optimum": optimum})


def section6_joints(t: np.ndarray, branch: int = 1) -> np.ndarray:
    """The exact motion of the paper's Section 6: ``ξ = (2 − t², 0)`` from full extension is
    followed by ``q = ±(−2, 4)·asin(t/2)`` (``q2 = 2 acos(1 − t²/2)``), shape ``(N, 2)``."""
    t = np.asarray(t, float)
    return branch * np.c_[-2 * np.arcsin(t / 2), 4 * np.arcsin(t / 2)]


def section6_track(branch: int | None = 1, **kw: object) -> Solved:
    """The Section 6 track ``ξ(t) = (2 − t², 0)``, 1 s, from ``(0, 0)`` (``kw``: more request
    fields, e.g. ``verify``). Answer: ``joints`` (:func:`section6_joints`), ``w0`` (the joint
    velocity at ``t = 0``, ``±(−1, 2)`` [rad/s])."""
    robot = make_robot("planar2r", l1=1.0, l2=1.0)
    request = TrackRequest(robot=robot, q_singular=[0.0, 0.0], trajectory=formula_trajectory(["2 - t^2", "0"], 1.0),
                           branch=branch, **kw)
    sign = 1 if branch is None else branch
    return Solved(request, {"joints": lambda t: section6_joints(t, sign), "w0": sign * np.array([-1.0, 2.0])})


def stretched_2r_a(l1: float, l2: float) -> float:
    """``a`` of eq. 7 at the stretched planar 2R (docs/method.md §5), ``r = l2/l1``:
    ``a = −l1·r(1 + r)/((1 + r)² + r²)`` (its sign follows ``u_n``)."""
    r = l2 / l1
    return -l1 * r * (1 + r) / ((1 + r) ** 2 + r**2)
