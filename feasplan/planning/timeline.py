"""A plan's phases on one time axis: what each is, and the trajectory they make together.

A plan is one or more *phases* (:class:`Phase`): a track; an exit or an approach (the
motion planned by stages 1–3); a self-motion (the pose fixed while the robot moves along
the self-motion of an ``a = 0`` singularity, docs/method.md §7). Each phase has its task
path ``ξ(σ)``, its joint path ``q(σ)`` and its time law ``σ(t)``, all on ``σ ∈ [0, 1]``
(a track: its formulas on ``[0, T]``), and starts and ends at rest.

:class:`Timeline` holds the phases in *path order* — the order of a motion leaving the
singular configuration — and whether the motion runs them backwards (an approach, which
is the exit it reverses). Its :attr:`~Timeline.trajectory` and
:attr:`~Timeline.joint_path` concatenate the pieces (piece ``k`` is ``s ∈ [k, k + 1]``);
one phase is its own trajectory, unchanged.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from enum import Enum

import numpy as np

from ..trajectory.paths import ConcatenatedPath, Path
from ..trajectory.reference import Trajectory
from ..trajectory.time_laws import ConcatenatedTime, ReversedLaw, TimeLaw

__all__ = ["PhaseKind", "Phase", "PhaseSummary", "Timeline", "SingularContact", "MOVED_TOLERANCE"]

MOVED_TOLERANCE = 1e-6
"""A joint whose position changes by more than this [rad] during a phase is reported as moved."""


class PhaseKind(str, Enum):
    """What a phase does."""

    TRACK = "track"
    EXIT = "exit"
    APPROACH = "approach"
    SELF_MOTION = "self_motion"
    JOINT_MOVE = "joint_move"

    def __str__(self) -> str:
        return self.value

    @property
    def task_law(self) -> bool:
        """Followed by the task-space law (open or closed loop), not by joint tracking."""
        return self not in (PhaseKind.SELF_MOTION, PhaseKind.JOINT_MOVE)


@dataclass(frozen=True)
class SingularContact:
    """A time where the motion meets a singular configuration.

    Attributes:
        t: when [s], on the motion's time axis.
        arrives: it arrives there (an approach), else it leaves.
    """

    t: float
    arrives: bool


@dataclass(frozen=True, eq=False)
class Phase:
    """One phase, in path order (an approach's phases are stored as the exit they reverse).

    Attributes:
        kind: :class:`PhaseKind` (as the motion runs: ``approach`` for a reversed exit).
        task_path: ``ξ(σ)`` (constant for a self-motion).
        joint_path: ``q(σ)``, or ``None`` for a track (its joints come from the control law).
        time_law: ``σ(t)`` on ``[0, duration]``, forward (leaving the singular end).
        q_singular: the singular configuration the phase leaves (in path order), ``(n,)``.
        branch: the branch a task-law phase leaves on; the direction along the
            self-motion for a self-motion (``+1``: along the canonical ``v_n`` of ``q_s``).
        along_singular_set: a task-law phase that stays on the singular set (the law takes its
            limit form, ``z = 0``, all the way).
        corank: the number of lost directions at its singular end (``≥ 2``: the law takes
            its kernel velocity from the joint path wherever some stay lost, docs/method.md §11).
        start_velocity: a track from rank ``≤ n − 2``: its branch's ``w(0)`` [rad/s], where the
            law's limit form (the vector eq. 7) starts; else ``None``.
    """

    kind: PhaseKind
    task_path: Path
    joint_path: Path | None
    time_law: TimeLaw
    q_singular: np.ndarray
    branch: int | None = None
    along_singular_set: bool = False
    corank: int = 1
    start_velocity: np.ndarray | None = None

    @property
    def duration(self) -> float:
        """[s]"""
        return float(self.time_law.duration)


@dataclass(frozen=True, eq=False)
class Timeline:
    """The phases of a plan and how they run.

    Attributes:
        pieces: the phases in path order.
        reverse: the motion runs them backwards in time (an approach).
    """

    pieces: tuple[Phase, ...]
    reverse: bool = False

    @property
    def duration(self) -> float:
        """The whole motion [s]."""
        return float(sum(p.duration for p in self.pieces))

    @property
    def trajectory(self) -> Trajectory:
        """``ξ(t)`` of the whole motion."""
        if len(self.pieces) == 1:
            path, law = self.pieces[0].task_path, self.pieces[0].time_law
        else:
            path = ConcatenatedPath([p.task_path for p in self.pieces])
            law = ConcatenatedTime([p.time_law for p in self.pieces])
        return Trajectory(path, ReversedLaw(law) if self.reverse else law)

    @property
    def joint_path(self) -> Path | None:
        """``q(s)`` in the trajectory's path parameter (``None`` for a track)."""
        if any(p.joint_path is None for p in self.pieces):
            return None
        if len(self.pieces) == 1:
            return self.pieces[0].joint_path
        return ConcatenatedPath([p.joint_path for p in self.pieces])

    def piece_starts(self) -> np.ndarray:
        """When each piece starts in path order, on the forward time axis [s]."""
        return np.concatenate([[0.0], np.cumsum([p.duration for p in self.pieces])])[:-1]

    def singular_contacts(self) -> list[SingularContact]:
        """Where a task-law phase meets its singular configuration on the motion's time axis:
        where it leaves it, or (an approach) where it arrives."""
        T = self.duration
        return [SingularContact(T - float(start), True) if self.reverse else SingularContact(float(start), False)
                for start, piece in zip(self.piece_starts(), self.pieces) if piece.kind.task_law]

    def in_time_order(self) -> list[tuple[float, Phase]]:
        """``(start time [s], phase)`` as the motion runs them."""
        ordered = self.pieces[::-1] if self.reverse else self.pieces  # the first run starts at 0 exactly
        run_starts = np.concatenate([[0.0], np.cumsum([p.duration for p in ordered])])[:-1]
        return [(float(t), p) for t, p in zip(run_starts, ordered)]

    def describe(self, joint_names: tuple[str, ...]) -> list[PhaseSummary]:
        """One :class:`PhaseSummary` per phase in time order: ``kind``, ``start``, ``duration``
        [s], ``branch``, ``q_start`` and ``q_end`` [rad] (as the motion runs), ``joints`` moved."""
        out = []
        for start, phase in self.in_time_order():
            ends = []
            for sigma in (0.0, 1.0):
                q = phase.joint_path.evaluate(sigma)[0] if phase.joint_path is not None else None
                ends.append(None if q is None else np.asarray(q, float))
            if self.reverse:
                ends.reverse()
            moved = ()
            if phase.joint_path is not None:
                qs = phase.joint_path.evaluate_many(np.linspace(0.0, 1.0, 101))[0]
                moved = tuple(n for n, m in zip(joint_names, np.ptp(qs, axis=0) > MOVED_TOLERANCE) if m)
            out.append(PhaseSummary(phase.kind.value, float(start), float(phase.duration), phase.branch,
                                    None if ends[0] is None else ends[0].tolist(),
                                    None if ends[1] is None else ends[1].tolist(), list(moved)))
        return out


@dataclass(frozen=True, eq=False)
class PhaseSummary(Mapping):
    """One phase of a plan as :attr:`PlanResult.phases <feasplan.planning.result.PlanResult.phases>`
    lists it: attributes (``phase.kind``), and a read-only mapping of the same fields
    (``phase["kind"]``, ``dict(phase)``, the JSON document's entry).

    Attributes:
        kind: ``"exit"``, ``"approach"``, ``"self_motion"``, … (:class:`PhaseKind` values).
        start: when it starts [s]; duration: how long it lasts [s].
        branch: its branch (a self-motion: the way along ``v_n``; else the root of eq. 7).
        q_start, q_end: the joints where it starts and ends [rad] (``None`` for a track).
        joints: the names of the joints it moves.
    """

    kind: str
    start: float
    duration: float
    branch: int | None
    q_start: list[float] | None
    q_end: list[float] | None
    joints: list[str]

    def __getitem__(self, key: str) -> object:
        if key not in _PHASE_FIELDS:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(_PHASE_FIELDS)

    def __len__(self) -> int:
        return len(_PHASE_FIELDS)

    def to_dict(self) -> dict[str, object]:
        """The JSON-ready entry."""
        return {key: getattr(self, key) for key in _PHASE_FIELDS}


_PHASE_FIELDS = tuple(f.name for f in fields(PhaseSummary))
