"""A track enters the pipeline at stage 4: its trajectory ``ξ(t)`` is given.

It is first checked against Section 3 at ``t = 0``
(:meth:`~feasplan.analysis.singularity.Singularity.check`; where eq. 7 leaves ``z`` free at
second order, the third-order verdict is reported too), then verified like a plan on each
feasible branch; the verified branch with the lowest peak joint speed wins.
"""

from __future__ import annotations

import numpy as np

from ..analysis.third_order import third_order
from ..reasons import Reason, Why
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
