"""A track enters the pipeline at stage 4: its trajectory ``ξ(t)`` is given.

It is first checked against Section 3 at ``t = 0``
(:meth:`~feasplan.analysis.singularity.Singularity.check`; where eq. 7 leaves ``z`` free at
second order, the third-order verdict is reported too), then verified like a plan on each
feasible branch; the verified branch with the lowest peak joint speed wins.
"""

from __future__ import annotations

import numpy as np

from ..analysis.corank import lost_directions
from ..analysis.third_order import third_order
from ..reasons import Reason, Why
from ..request.settings import Law
from ..request.tasks import TRAJECTORY_CHECK_SAMPLES, TrackRequest
from ..status import Status
from ..util.stopwatch import Stopwatch
from .options import PlanOptions
from .result import PlanResult
from .stages.verify import verify
from .timeline import Phase, PhaseKind, Timeline

__all__ = ["plan_track_request"]


def plan_track_request(request: TrackRequest, options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """Check ``request``'s trajectory against Section 3 at ``t = 0`` and verify it."""
    s, traj = request.analysis, request.trajectory
    if s.vector_form:
        return _track_from_lost_directions(request, options, clock)
    with clock.stage("check"):
        ref = traj.sample(0.0)
        verdict = s.check(ref.xd, ref.xdd)

    def timeline(branch: int | None) -> Timeline:
        return Timeline((Phase(PhaseKind.TRACK, traj.path, None, traj.time_law, request.q_singular, branch,
                               along),))

    section3 = verdict.why
    along = False
    if not verdict.feasible:
        cause = verdict.why
        if verdict.reason is Reason.THIRD_ORDER_DECIDES and hasattr(traj.path, "derivatives"):
            xddd = traj.path.derivatives(0.0)[3]  # s = t: the third derivative of the formulas
            third = third_order(s, ref.xd, ref.xdd, xddd)
            along = third.reason is Reason.THIRD_ORDER_ANY_Z  # along the singular set: z = 0
            cause = Why(Reason.THIRD_ORDER_VERDICT, {"second": cause, "third": third.why})
        if not along:
            return PlanResult(request, Status.INFEASIBLE, Why(Reason.TRACK_FAILS_SECTION_3, {"cause": cause}),
                              timeline=timeline(None), timings=clock.timings())
        section3 = Why(Reason.ALONG_SINGULAR_SET)
    branches = [request.branch] if request.branch is not None else [1, -1]
    if along or len(verdict.roots) == 1:  # eq. 7 is linear (a = 0), or nothing decides z: one branch
        branches = branches[:1]
    return _verified_branch(request, branches, timeline, section3, options, clock)


def _track_from_lost_directions(request: TrackRequest, options: PlanOptions, clock: Stopwatch) -> PlanResult:
    """A track from rank ``≤ n − 2``: the vector form of eq. 7 at ``t = 0``
    (:meth:`~feasplan.analysis.corank.LostDirections.check`), then each witness ``w(0)``
    verified as a branch, the open loop's limit form starting from it."""
    s, traj = request.analysis, request.trajectory
    lost = lost_directions(s)
    with clock.stage("check"):
        ref = traj.sample(0.0)
        verdict = lost.check(ref.xd, ref.xdd)
    velocities = verdict.joint_velocities

    def timeline(branch: int | None) -> Timeline:
        w0 = velocities.get(branch) if branch is not None else None
        return Timeline((Phase(PhaseKind.TRACK, traj.path, None, traj.time_law, request.q_singular, branch,
                               corank=lost.k, start_velocity=w0),))

    def refused(why: Why) -> PlanResult:
        return PlanResult(request, Status.INFEASIBLE, why, timeline=timeline(None), timings=clock.timings())

    if request.verify.controller is Law.CLOSED_LOOP:
        return refused(Why(Reason.LOST_CLOSED_LOOP, {"rank": s.rank, "k": lost.k}))
    if not verdict.feasible:
        return refused(Why(Reason.TRACK_FAILS_SECTION_3, {"cause": verdict.why}))
    staying = {b: lost.k - lost.growing(w) for b, w in velocities.items()}
    velocities = {b: w for b, w in velocities.items() if staying[b] == 0}
    if not velocities:  # every witness keeps some directions lost: the law alone cannot follow it
        return refused(Why(Reason.LOST_TRACK_ALONG_SET, {"rank": s.rank, "k": lost.k,
                                                         "stay": min(staying.values())}))
    branches = sorted(velocities, key=lambda b: (abs(b), -b))
    if request.branch is not None:
        if request.branch not in velocities:
            return refused(Why(Reason.LOST_NO_SUCH_BRANCH, {"branch": request.branch,
                                                            "branches": ", ".join(f"{b:+d}" for b in branches)}))
        branches = [request.branch]
    return _verified_branch(request, branches, timeline, verdict.why, options, clock)


def _verified_branch(request: TrackRequest, branches: list[int], timeline, section3: Why, options: PlanOptions,
                     clock: Stopwatch) -> PlanResult:
    """Verify the track on each of ``branches`` (``timeline(b)``: its phase); the verified one
    with the lowest peak joint speed wins."""
    traj = request.trajectory
    x = traj.sample_many(np.linspace(0.0, traj.duration, TRAJECTORY_CHECK_SAMPLES))[0]
    size = float(np.max(np.linalg.norm(x - x[0], axis=1)))
    with clock.stage("verify"):
        tried = [(b, verify(request, timeline(b), path_size=size, options=options)) for b in branches]
    b, ver = min(tried, key=lambda bv: (not bv[1].passed, float(np.max(bv[1].simulation.max_joint_speed))))
    sim = ver.simulation
    others = tuple(f"branch {ob:+d}: {'ok' if ov.passed else 'failed'}: {ov.message}" for ob, ov in tried if ob != b)
    if ver.passed:
        why = Why(Reason.TRACK_VERIFIED, {"controller": sim.controller, "branch": b,
                                          "max_task_error": sim.max_task_error,
                                          "final_task_error": sim.final_task_error, "section3": section3})
        return PlanResult(request, Status.OK, why, b, timeline=timeline(b), verification=ver,
                          timings=clock.timings(), alternatives=others)
    return PlanResult(request, Status.FAILED, ver.why.within(prefix=f"branch {b:+d}: "), b, timeline=timeline(b),
                      verification=ver, timings=clock.timings(), alternatives=others)
