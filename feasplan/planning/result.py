"""The one result type of :func:`feasplan.plan`: the request, the stages, the verdict."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from ..analysis.singularity import Singularity
from ..checks import Check
from ..errors import InvalidInput
from ..reasons import DEFAULT_APPROACH_HINT, DEFAULT_HINT, Reason, Why, render_hint
from ..request.base import Request
from ..request.settings import Task
from ..status import Status
from ..trajectory.reference import Trajectory
from ..trajectory.samples import JointSamples, planned_samples, sample_times, simulated_samples
from .stages.lift import JointPathPlan
from .stages.path import TaskPathPlan
from .stages.verify import Verification
from .timeline import PhaseSummary, Timeline
from .timing.toppra import Timing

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
        why: the :class:`~feasplan.reasons.Why` of the outcome: :attr:`reason` is its code,
            :attr:`message` its sentence.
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
    why: Why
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
    def reason(self) -> Reason:
        """The code of the outcome (``"goal_needs_other_side"``): what programs branch on."""
        return self.why.reason

    @property
    def message(self) -> str:
        """One sentence: the reason in the paper's terms when infeasible, in an approach's
        words for an approach, with what to try next (``"; next: …"``) when infeasible."""
        approach = self.request.task is Task.APPROACH
        text = self.why.render(approach)
        if self.status is Status.INFEASIBLE:
            tried = self.request.tried_options
            step = self.why.next_step(approach, tried) or render_hint(
                DEFAULT_APPROACH_HINT if approach else DEFAULT_HINT, tried)
            text = f"{text}; next: {step}"
        return text

    def within(self, prefix: str = "", suffix: str = "") -> PlanResult:
        """This result with more context around its message (the same reason)."""
        return replace(self, why=self.why.within(prefix, suffix))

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
    def phases(self) -> list[PhaseSummary]:
        """The phases in time order (:class:`~feasplan.planning.timeline.PhaseSummary`: kind,
        start, duration, branch, ends, joints moved; attributes, or keys as in the JSON)."""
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
        """The joint reference on ``n_samples`` even times (a track: the verifying
        simulation at its output times): ``t``, ``q``, ``qd``, ``qdd``, ``x``, ``xd`` arrays.

        Raises:
            InvalidInput: the plan has no trajectory (it is infeasible or failed early).
        """
        samples = self._samples(None if self.request.task is Task.TRACK else
                                np.linspace(0.0, self._motion().duration, n_samples))
        return {"t": samples.t, "q": samples.q, "qd": samples.qd, "qdd": samples.qdd, "x": samples.x,
                "xd": samples.xd}

    def sample(self, rate: float | None = None) -> JointSamples:
        """The motion for a robot controller: ``q``, ``q̇``, ``q̈`` with the joint names, at the
        plan's own nodes, or uniformly at ``rate`` [Hz] (``t_k = k/rate`` to the first at or
        after ``T``, where a plan holds its end at rest and a track goes on at its final
        speed). See :mod:`feasplan.trajectory.samples` for CSV and JointTrajectory.

        Raises:
            InvalidInput: no trajectory, or a bad ``rate``.
        """
        trajectory = self._motion()
        if rate is None and self.request.task is Task.TRACK:
            return self._samples(None)
        return self._samples(sample_times(trajectory.duration, rate, trajectory.time_law.breakpoints()))

    def to_joint_trajectory(self, rate: float | None = None) -> dict[str, object]:
        """The ROS 2 ``trajectory_msgs/JointTrajectory`` fields of :meth:`sample`."""
        return self.sample(rate).to_joint_trajectory()

    def _motion(self) -> Trajectory:
        joint_path = self.timeline.joint_path if self.timeline is not None else None
        planned = joint_path is not None and self.joint_plan is not None
        tracked = self.request.task is Task.TRACK and self.verification is not None
        if not (planned or tracked):
            raise InvalidInput(f"no trajectory: the plan is {self.status} ({self.message})")
        return self.timeline.trajectory

    def _samples(self, times: np.ndarray | None) -> JointSamples:
        """``q``, ``q̇``, ``q̈`` at ``times`` (a track with ``None``: at the simulation's nodes)."""
        trajectory = self._motion()
        names = tuple(self.request.robot.joint_names)
        if self.request.task is Task.TRACK:  # no joint path: the simulated motion
            sim = self.verification.simulation
            return simulated_samples(sim.t, sim.q, sim.qd, times, trajectory, names)
        return planned_samples(trajectory, self.timeline.joint_path, times, names)
