"""Stage 4 over the planned candidates, and the choice of the result."""

from __future__ import annotations

import time

from ..request.base import Request
from ..status import Status
from .result import PlanResult
from .stages.branch import Candidate
from .stages.lift import path_size
from .stages.verify import Verification, verify

__all__ = ["verify_shortest_first", "choose", "DURATION_TIE_RTOL"]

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


def verify_shortest_first(request: Request, candidates: list[Candidate],
                          timings: dict[str, float]) -> dict[int, Verification]:
    """Verify the planned candidates, shortest first, until one passes; by candidate index."""
    verdicts: dict[int, Verification] = {}
    order = shortest_first(candidates, [i for i, c in enumerate(candidates) if c.status is Status.OK])
    for i in order:
        c = candidates[i]
        t0 = time.perf_counter()
        size = path_size(c.path_plan.path, c.joint_plan.s)
        verdicts[i] = verify(request, c.timeline, path_size=size)
        timings["verify"] = timings.get("verify", 0.0) + time.perf_counter() - t0
        if verdicts[i].passed:
            break
    return verdicts


def choose(request: Request, candidates: list[Candidate], verdicts: dict[int, Verification],
           timings: dict[str, float], started: float) -> PlanResult:
    """The result: the shortest verified candidate, else the shortest that failed its
    verification, else the first; the others as one line each."""

    def outcome(i: int) -> tuple[Status, str]:
        c, ver = candidates[i], verdicts.get(i)
        if c.status is not Status.OK:
            return c.status, c.message
        if ver is None:
            return Status.OK, "planned, longer (not verified)"
        return (Status.OK, f"{c.message}, verified") if ver.passed else (
            Status.FAILED, f"branch {c.branch:+d}: {ver.message}")

    outcomes = [outcome(i) for i in range(len(candidates))]
    verified = [i for i in verdicts if verdicts[i].passed]
    failed = [i for i, o in enumerate(outcomes) if o[0] is Status.FAILED]
    best = shortest_first(candidates, verified or failed or list(range(len(candidates))))[0]
    others = tuple(f"branch {c.branch:+d}: {_label(c, outcomes[i])}" for i, c in enumerate(candidates) if i != best)
    if not verified and len(candidates) > 1 and all(c.status is Status.INFEASIBLE for c in candidates):
        if len({c.message.split(": ", 1)[-1] for c in candidates}) == 1:
            others = ()  # both branches refused for the same reason: say it once
    status, message = outcomes[best]
    timings["total"] = time.perf_counter() - started
    c = candidates[best]
    return PlanResult(request, status, message, c.branch, c.path_plan, c.joint_plan, c.timing, c.timeline,
                      verdicts.get(best), timings, others)


def _label(c: Candidate, outcome: tuple[Status, str]) -> str:
    status, message = outcome
    if status is Status.OK and message.startswith("planned, longer"):
        return f"{message}: {c.message}"
    return f"{status}: {message}"
