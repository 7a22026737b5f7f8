"""Stage 4 over the planned candidates, and the choice of the result: the one place where
branches (or ways along a self-motion) are verified shortest first and one is chosen."""

from __future__ import annotations

from ..reasons import Reason, Why
from ..request.base import Request
from ..request.tasks import ApproachRequest
from ..status import Status
from ..util.stopwatch import Stopwatch
from .options import PlanOptions
from .result import PlanResult
from .stages.branch import Candidate
from .stages.lift import path_size
from .stages.verify import Verification, verify

__all__ = ["choose_verified", "DURATION_TIE_RTOL"]

DURATION_TIE_RTOL = 1e-6
"""Durations within this relative difference are a tie (symmetric branches: the two lifts
differ by integration round-off only), broken by the candidates' order (branch +1 first),
so the choice does not flip with the integrator."""


def shortest_first(candidates: list[Candidate], indices: list[int]) -> list[int]:
    """``indices`` by increasing duration, ties (:data:`DURATION_TIE_RTOL`) in their order."""
    left, order = sorted(indices), []
    while left:
        d0 = min(candidates[i].duration for i in left)
        pick = next(i for i in left if candidates[i].duration <= d0 * (1.0 + DURATION_TIE_RTOL))
        order.append(pick)
        left.remove(pick)
    return order


def verify_shortest_first(request: Request, candidates: list[Candidate], clock: Stopwatch,
                          options: PlanOptions) -> dict[int, Verification]:
    """Verify the planned candidates, shortest first, until one passes; by candidate index.
    ``request.start`` is where the verifying simulation starts."""
    verdicts: dict[int, Verification] = {}
    order = shortest_first(candidates, [i for i, c in enumerate(candidates) if c.status is Status.OK])
    for i in order:
        c = candidates[i]
        with clock.stage("verify"):
            size = path_size(c.path_plan.path, c.joint_plan.s)
            verdicts[i] = verify(request, c.timeline, path_size=size, options=options)
        if verdicts[i].passed:
            break
    return verdicts


def choose_verified(request: Request, candidates: list[Candidate], clock: Stopwatch,
                    options: PlanOptions, *, verified_as: Request | None = None) -> PlanResult:
    """Verify ``candidates`` shortest first until one passes, and return the result: the
    shortest verified candidate, else the shortest that failed its verification, else the
    first; the others as one line each (:attr:`PlanResult.alternatives`).

    Args:
        request: what the result answers.
        candidates: the motions planned through stage 3 (or where they stopped).
        clock: the plan's stopwatch (``verify`` is counted; the result takes its timings).
        options: how the verification simulates.
        verified_as: the request the verification simulates, when it is not ``request``
            (the plan from ``q*`` that starts at a measured near-singular configuration).
    """
    for c in candidates:
        clock.merge(c.timings)
    verdicts = verify_shortest_first(verified_as or request, candidates, clock, options)
    approach = isinstance(request, ApproachRequest)

    def outcome(i: int) -> tuple[Status, Why]:
        c, ver = candidates[i], verdicts.get(i)
        if c.status is not Status.OK:
            return c.status, c.why
        if ver is None:
            return Status.OK, c.why
        if ver.passed:
            return Status.OK, Why(Reason.PLANNED_AND_VERIFIED, {"motion": c.motion})
        return Status.FAILED, ver.why.within(prefix=f"branch {c.branch:+d}: ")

    outcomes = [outcome(i) for i in range(len(candidates))]
    verified = [i for i in verdicts if verdicts[i].passed]
    failed = [i for i, (status, _) in enumerate(outcomes) if status is Status.FAILED]
    best = shortest_first(candidates, verified or failed or list(range(len(candidates))))[0]

    def label(i: int) -> str:
        c, (status, why) = candidates[i], outcomes[i]
        if status is Status.OK and i not in verdicts:
            return f"branch {c.branch:+d}: planned, longer (not verified): {c.motion}"
        return f"branch {c.branch:+d}: {status}: {why.render(approach)}"

    others = tuple(label(i) for i in range(len(candidates)) if i != best)
    if not verified and len(candidates) > 1 and all(c.status is Status.INFEASIBLE for c in candidates):
        if all(c.why.same_as(candidates[0].why) for c in candidates):
            others = ()  # both branches refused for the same reason: say it once
    status, why = outcomes[best]
    c = candidates[best]
    return PlanResult(request, status, why, c.branch, c.path_plan, c.joint_plan, c.timing, c.timeline,
                      verdicts.get(best), clock.timings(), others)
