"""Stages 1–3 on one branch: the task path, the joint path and the time law of one motion
leaving a singular configuration (an exit, or the exit an approach reverses)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...analysis.singularity import Singularity
from ...analysis.svd import NEAR_SINGULAR_RTOL, sigma_ratio, signed_sigma_n
from ...reasons import Outcome, Reason, Why
from ...request.tasks import ApproachRequest, ExitRequest
from ...robots.robot import Robot
from ...status import Status
from ...trajectory.paths import Path
from ...util.arrays import fmt_vec
from ...util.stopwatch import Stopwatch
from ..options import DEFAULT_OPTIONS, PlanOptions
from ..timeline import Phase, PhaseKind, Timeline
from ..timing.retime import retime
from ..timing.toppra import Timing
from .continuation import lift_by_continuation
from .lift import JointPathPlan, graded_at_both_ends, joint_path_from_curve, lift_path, path_grid
from .path import TaskPathPlan, plan_free_approach, plan_free_exit
from .verify import ARRIVAL_TOLERANCE

__all__ = ["Candidate", "plan_branch", "inverse_kinematics", "side_text"]


@dataclass(frozen=True)
class Candidate(Outcome):
    """A motion planned through stage 3 (``status`` OK: not yet verified), or where it stopped.

    Attributes:
        branch: the branch the motion (its task-law phase) leaves on.
        status: how far it got.
        why: ``planned`` with the motion's description (``{"motion": "exit along a line path
            on branch +1 …: 0.94 s"}``), or why it stopped.
        path_plan, joint_plan, timing: the stages of the task-law phase.
        timeline: the phases of the motion (one, or a self-motion first), when planned.
        timings: seconds per stage.
    """

    branch: int
    status: Status
    why: Why
    path_plan: TaskPathPlan | None = None
    joint_plan: JointPathPlan | None = None
    timing: Timing | None = None
    timeline: Timeline | None = None
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def motion(self) -> str:
        """The planned motion in words (``""`` when it was not planned)."""
        return str(self.why.details.get("motion", "")) if self.why.reason is Reason.PLANNED else ""

    @property
    def duration(self) -> float:
        """Of the whole motion [s]; ``inf`` when not timed."""
        return self.timeline.duration if self.timeline is not None else float("inf")


def inverse_kinematics(robot: Robot, s: Singularity, x_goal: np.ndarray, branch: int) -> np.ndarray | None:
    """An IK solution for ``x_goal`` on the side of ``branch`` (the sign of ``σ_n``), nearest
    to ``q_s``; ``None`` if there is none from the seeds tried."""
    best = None
    want = s.branch_side(branch)
    rng = np.random.default_rng(0)
    seeds = [s.q + branch * step * s.v_n for step in (0.1, 0.3, 0.8, 1.5)]
    seeds += [s.q + branch * 0.5 * s.v_n + rng.normal(scale=0.5, size=s.n) for _ in range(4)]
    for seed in seeds:
        from scipy.optimize import least_squares  # lazily: 0.3 s of start-up

        sol = least_squares(lambda q: robot.fk(q) - x_goal, seed, jac=robot.jacobian, xtol=1e-14,
                            ftol=1e-14, gtol=1e-14, max_nfev=200)
        if np.linalg.norm(sol.fun) >= 1e-9 * max(1.0, np.linalg.norm(x_goal)):
            continue
        cand = sol.x
        if want and np.sign(signed_sigma_n(robot.jacobian(cand), s.sign_reference)) != want:
            continue  # the other branch: reaching it means crossing the singularity again
        if best is None or np.linalg.norm(cand - s.q) < np.linalg.norm(best - s.q):
            best = cand
    return best


def plan_branch(request: ExitRequest | ApproachRequest, s: Singularity, target: np.ndarray, branch: int,
                shared_path: TaskPathPlan | None, options: PlanOptions = DEFAULT_OPTIONS,
                start_velocity: np.ndarray | None = None, stay_lost: int = 0) -> Candidate:
    """Stages 1–3 of the motion leaving ``s.q`` for ``target`` on ``branch``.

    Args:
        request: the request (robot, limits, path kind; ``q_start`` of an approach).
        s: the analysis at the singular configuration the motion leaves (``request.analysis``,
            or a configuration on its self-motion).
        target: where the task path ends (the goal, or ``f(q_start)`` of an approach).
        branch: ``+1`` or ``−1``.
        shared_path: the task path when it does not depend on the branch (lines,
            waypoints), else ``None`` (a ``free`` path is planned here).
        options: whether the compiled lift may be tried first.
        start_velocity: at rank ``≤ n − 2``: the branch's ``w(0)``; the joint path is then
            found by continuation (:mod:`.continuation`) and the law takes its kernel
            velocity from it.
        stay_lost: with ``start_velocity``: how many lost directions stay lost all the way.
    """
    robot, limits = request.robot, request.limits
    approach = isinstance(request, ApproachRequest)
    kind = request.path.kind
    clock = Stopwatch()
    grid = path_grid()
    near_singular_end = approach and _near_singular(robot, request.q_start)
    if near_singular_end:
        grid = graded_at_both_ends(grid)
    # -- stage 1: the task path (free paths depend on the branch)
    if shared_path is not None:
        pplan = shared_path
        clock.add("path", 0.0)
    else:
        with clock.stage("path"):
            if not approach:
                q_goal = inverse_kinematics(robot, s, target, branch)
                if q_goal is None:
                    return Candidate(branch, Status.INFEASIBLE, Why(Reason.GOAL_OUT_OF_REACH_ON_BRANCH,
                                                                    {"goal": fmt_vec(target), "branch": branch}))
                pplan = plan_free_exit(robot, s, target, branch, limits, q_goal)
            else:
                pplan = plan_free_approach(robot, s, request.q_start, branch, limits)
    if not pplan.ok:
        return Candidate(branch, Status.INFEASIBLE, pplan.why, pplan, timings=clock.stages())
    kind = pplan.kind  # a free request planned as a line (along the singular set) says "line"
    # -- stage 2: the joint path
    with clock.stage("lift"):
        if start_velocity is not None:
            jplan = lift_by_continuation(robot, pplan.path, s.q, start_velocity, stay_lost, grid, branch,
                                         s.sign_reference, limits)
        elif pplan.joint_path is not None:
            jplan = joint_path_from_curve(robot, pplan.path, pplan.joint_path, branch, grid, s.sign_reference,
                                          s.branch_side(branch), limits=limits)
        else:
            jplan = lift_path(robot, pplan.path, s.q, branch, grid, s.sign_reference, s.branch_side(branch),
                              compiled=options.compiled_lift and not near_singular_end, limits=limits,
                              along_singular_set=pplan.along_singular_set)
    if not jplan.ok:
        return Candidate(branch, jplan.status, jplan.why.within(prefix=f"branch {branch:+d}: "), pplan, jplan,
                         timings=clock.stages())
    if approach:
        end = jplan.q[-1]
        gap = float(np.linalg.norm(end - request.q_start))
        if gap > ARRIVAL_TOLERANCE:
            why = Why(Reason.APPROACH_MISSES_START, {"kind": kind, "end": fmt_vec(end), "gap": gap})
            return Candidate(branch, Status.INFEASIBLE, why.within(prefix=f"branch {branch:+d}: "), pplan, jplan,
                             timings=clock.stages())
    # -- stage 3: the time law
    with clock.stage("retime"):
        timing = retime(jplan.path, limits, grid)
    if not timing.ok:
        return Candidate(branch, Status.FAILED, timing.why, pplan, jplan, timing, timings=clock.stages())
    corank = s.n - s.rank if start_velocity is not None else 1  # the kernel's dimension
    phase = Phase(PhaseKind.APPROACH if approach else PhaseKind.EXIT, pplan.path, jplan.path, timing.time_law,
                  s.q, branch, pplan.along_singular_set, corank)
    through = ""
    if jplan.crossings:
        at = ", ".join(f"{c:.3g}" for c in jplan.crossings)
        through = f" (through a singular configuration at σ = {at})"
    if start_velocity is not None:
        unit = start_velocity / np.linalg.norm(start_velocity)
        if approach:  # the exit it reverses leaves along w(0): the approach arrives along −w(0)
            ends = f"into rank {s.rank} ({s.x.size - s.rank} lost directions) on branch {branch:+d}, arriving along " \
                   f"q̇ ∝ {fmt_vec(-unit)}"
            restored = ", every lost direction lost only on arrival"
        else:
            ends = f"from rank {s.rank} ({s.x.size - s.rank} lost directions) on branch {branch:+d}, leaving along " \
                   f"q̇ ∝ {fmt_vec(unit)}"
            restored = ", every lost direction restored as it leaves"
        along = (f", along the singular set of rank {s.x.size - stay_lost} all the way" if stay_lost else restored)
        if not s.is_singular:
            ends = f"from a regular start with a {s.n - s.rank}-dimensional kernel, leaving along q̇ ∝ {fmt_vec(unit)}"
            if approach:
                ends = (f"into a regular configuration with a {s.n - s.rank}-dimensional kernel, arriving along "
                        f"q̇ ∝ {fmt_vec(-unit)}")
            along = ""
        motion = f"{request.task} along a {kind} path {ends}{along}: {timing.duration:.4g} s"
    elif pplan.along_singular_set:
        motion = f"{request.task} along a {kind} path along the singular set (σ_n = 0 all the way): " \
                 f"{timing.duration:.4g} s"
    else:
        side = side_text(s, jplan.path, request.start_state.nearest if s is request.analysis else None)
        motion = f"{request.task} along a {kind} path on branch {branch:+d}{side}{through}: {timing.duration:.4g} s"
    return Candidate(branch, Status.OK, Why(Reason.PLANNED, {"motion": motion}), pplan, jplan, timing,
                     Timeline((phase,), approach), clock.stages())


def _near_singular(robot: Robot, q: np.ndarray) -> bool:
    """``σ_n/σ₁ < NEAR_SINGULAR_RTOL`` at ``q``."""
    return sigma_ratio(robot.jacobian(q)) < NEAR_SINGULAR_RTOL


SIDE_PROBE = 0.02
"""Where along a joint path (its parameter σ) the side of the singular set it leaves to is read."""


def side_text(s: Singularity, joint_path: Path, singular_q: np.ndarray | None = None) -> str:
    """``" (the q3 > 0 side)"``: the side of the singular set at ``s.q`` where ``joint_path``
    (``q(σ)`` leaving ``s.q`` at ``σ = 0``) goes, in one joint's words
    (:meth:`~feasplan.analysis.singularity.Singularity.side_words`; ``singular_q``: where the set is,
    when ``s.q`` is a measured near-singular start); ``""`` when no joint names it."""
    q = joint_path.evaluate(SIDE_PROBE)[0]
    words = s.side_words(np.sign(signed_sigma_n(s.robot.jacobian(q), s.sign_reference)), singular_q)
    return f" (the {words} side)" if words else ""
