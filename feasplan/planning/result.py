"""The one result type of :func:`feasplan.plan`: the request, the stages, the verdict."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..analysis import Singularity
from ..checks import Check
from ..errors import InvalidInput
from ..request import Request, Task
from ..status import Status
from ..trajectory import Trajectory
from .lift import JointPathPlan
from .path import TaskPathPlan
from .retime import Timing
from .timeline import Timeline
from .verify import Verification

__all__ = ["PlanResult", "TIMING_KEYS"]

TIMING_KEYS = ("check", "self_motion", "path", "lift", "retime", "verify", "total")
"""The keys :attr:`PlanResult.timings` may hold [s]: ``check`` (a track's Section 3 test),
``self_motion`` (tracing and timing it), the four stages (summed over the branches tried)
and ``total``."""


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Everything about one plan, and its verdict.

    Attributes:
        request: what was asked.
        status: :class:`~feasplan.status.Status`: ``OK`` only when planned *and* verified
            (an invariant, checked on construction).
        message: one sentence (the reason in the paper's terms when infeasible).
        branch: the branch the motion leaves (exit, track) or arrives (approach) on.
        path_plan, joint_plan, timing: the results of stages 1–3 of the task-law phase
            (``None`` for a track, whose trajectory is given, and where planning stopped
            earlier).
        timeline: the phases of the motion (:class:`~feasplan.planning.timeline.Timeline`):
            one, or a self-motion then an exit (an approach: the reverse); ``None`` when
            nothing was planned.
        verification: stage 4, or ``None`` if planning stopped before it.
        timings: seconds per stage (:data:`TIMING_KEYS`), read-only.
        alternatives: one line per branch tried and not chosen.
    """

    request: Request
    status: Status
    message: str
    branch: int | None = None
    path_plan: TaskPathPlan | None = None
    joint_plan: JointPathPlan | None = None
    timing: Timing | None = None
    timeline: Timeline | None = None
    verification: Verification | None = None
    timings: Mapping[str, float] = field(default_factory=dict)
    alternatives: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))
        object.__setattr__(self, "timings", MappingProxyType(dict(self.timings)))
        verified = self.verification is not None and self.verification.passed
        if (self.status is Status.OK) != verified:
            raise ValueError(f"a PlanResult is ok exactly when its verification passed (status "
                             f"{self.status}, verification {'passed' if verified else 'not passed'})")

    @property
    def task(self) -> Task:
        """The request's task."""
        return self.request.task

    @property
    def analysis(self) -> Singularity:
        """The Section 3 analysis at ``q_singular``."""
        return self.request.analysis

    @property
    def trajectory(self) -> Trajectory | None:
        """``ξ(t)`` of the whole motion: planned, or a track's prescribed one."""
        return self.timeline.trajectory if self.timeline is not None else None

    @property
    def phases(self) -> list[dict[str, object]]:
        """The phases in time order (kind, start, duration, branch, ends, joints moved)."""
        if self.timeline is None:
            return []
        return self.timeline.describe(self.request.robot.joint_names)

    @property
    def ok(self) -> bool:
        """Planned and verified."""
        return self.status is Status.OK

    @property
    def checks(self) -> tuple[Check, ...]:
        """The verification's checks (empty before stage 4)."""
        return self.verification.checks if self.verification is not None else ()

    @property
    def duration(self) -> float:
        """Duration of the motion [s] (``nan`` without a trajectory)."""
        if self.timeline is not None and (self.timing is None or self.timing.ok):
            return self.timeline.duration
        return float("nan")

    def joint_reference(self, n_samples: int = 201) -> dict[str, np.ndarray]:
        """The joint reference ``q(t)``, ``q̇(t)`` and the task ``ξ(t)``, ``ξ̇(t)``.

        A plan is sampled on a uniform grid of ``n_samples`` times from its joint path
        ``q(σ(t))``; a track has no joint path, so its reference is the verifying
        simulation at its output times (``n_samples`` does not apply).

        Returns:
            ``t`` (N,) [s], ``q`` (N, n) [rad], ``qd`` (N, n) [rad/s], ``x`` (N, m),
            ``xd`` (N, m).

        Raises:
            InvalidInput: the plan has no trajectory (it is infeasible or failed early).
        """
        joint_path = self.timeline.joint_path if self.timeline is not None else None
        if joint_path is not None and self.joint_plan is not None:
            trajectory = self.timeline.trajectory
            ts = np.linspace(0.0, trajectory.duration, n_samples)
            law = trajectory.time_law.evaluate_many(ts)
            q, q1, _ = joint_path.evaluate_many(law[:, 0])
            x, xd, _ = trajectory.sample_many(ts)
            return {"t": ts, "q": q, "qd": q1 * law[:, 1:2], "x": x, "xd": xd}
        if self.request.task is Task.TRACK and self.verification is not None:
            sim = self.verification.simulation
            return {"t": sim.t, "q": sim.q, "qd": sim.qd, "x": sim.xi, "xd": sim.xid}
        raise InvalidInput(f"no trajectory: the plan is {self.status} ({self.message})")
