"""What every request holds: the robot centred at the singular configuration, the limits,
the verification settings, the branch; validated once, against the robot."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..analysis.singularity import Singularity
from ..analysis.start_state import StartKind, StartState, classify_start
from ..errors import InvalidInput, NotSingular
from ..reasons import TRY_FREE, TRY_LINE
from ..robots.limits import JointLimits
from ..robots.robot import Robot
from ..util.arrays import fmt_vec, is_number, short_repr
from ..util.values import set_fields
from .settings import Law, PathKind, Task, VerifySettings, joint_words

__all__ = ["Request", "checked_configuration", "describe_configuration"]


def checked_configuration(robot: Robot, value: object, field: str) -> np.ndarray:
    """A named or numeric configuration within the joint position limits."""
    q = robot.configuration(value, field)
    q.setflags(write=False)
    if not robot.limits.within_position(q):
        raise InvalidInput(f"{field}: {fmt_vec(q)} is outside the joint position limits of "
                           f"{robot.name}; allowed: {fmt_vec(robot.limits.position_lower)} ≤ q ≤ "
                           f"{fmt_vec(robot.limits.position_upper)}", field=field)
    return q


def _checked_branch(branch: object) -> int | None:
    if branch is None:
        return None
    if not is_number(branch) or float(branch) not in (1.0, -1.0):
        raise InvalidInput(f"branch: must be +1, -1 or null, got {short_repr(branch)}; allowed: 1, -1 or "
                           "null (the planner picks)", field="branch")
    return int(branch)


def describe_configuration(value: object, q: np.ndarray) -> str:
    return f"{value!r} = {fmt_vec(q)}" if isinstance(value, str) else fmt_vec(q)


@dataclass(frozen=True, eq=False, init=False)
class Request:
    """What every request holds (use :class:`TrackRequest`, :class:`ExitRequest` or
    :class:`ApproachRequest`).

    Attributes:
        robot: the robot; stored centred at ``q_singular`` (``robot.centred_at(q_singular)``),
            with its own (model) limits.
        q_singular: the singular configuration, ``n`` numbers [rad] or the name of a named
            configuration; stored as ``(n,)``. It starts a track and an exit and ends an
            approach.
        limits: the :class:`~feasplan.robots.JointLimits` this request is planned and
            verified under — position, velocity, acceleration and jerk, the one place they
            are kept (given ``None``: the robot's, without a speed limit for a track, without
            a jerk limit). Exits and approaches need ``velocity``; a jerk limit selects the
            jerk-limited timing.
        verify: :class:`VerifySettings` (also given as a mapping of its arguments).
        branch: ``+1`` / ``−1`` (the root of eq. 7 to leave or arrive on, docs/method.md
            §2) or ``None``: both are tried, the shorter verified plan wins.
        name: a label for reports.
        analysis: the Section 3 analysis at ``q_singular`` (computed); for an exit from a
            near-singular start, that of the nearest singular configuration, moved to the
            measured start (:mod:`feasplan.analysis.start_state`).
        start_state: where the motion starts: singular, near-singular or regular
            (:class:`~feasplan.analysis.start_state.StartState`; exits only may start off the
            singular set).

    Raises:
        InvalidInput: a value is wrong for this robot (the message names the field).
        NotSingular: ``q_singular`` is regular in a track or an approach.
    """

    task: ClassVar[Task]

    robot: Robot
    q_singular: np.ndarray
    limits: JointLimits
    verify: VerifySettings
    branch: int | None
    name: str
    analysis: Singularity = field(repr=False)
    start_state: StartState = field(repr=False)

    def __init__(self, *, robot: Robot, q_singular: object, limits: JointLimits | None = None,
                 verify: VerifySettings | Mapping[str, object] | None = None, branch: int | None = None,
                 name: str = "") -> None:
        self._store_common(robot, q_singular, limits, verify, branch, name)

    def _store_common(self, base: Robot, given: object, limits: JointLimits | None,
                      verify: VerifySettings | Mapping[str, object] | None, branch: int | None,
                      name: str) -> None:
        """Check and store what every request holds (the robot as given is ``base``)."""
        if type(self) is Request:
            raise TypeError("Request is the common part; build a TrackRequest, ExitRequest or ApproachRequest")
        if not isinstance(base, Robot):
            raise InvalidInput(f"robot: must be a Robot (see feasplan.make_robot), got {short_repr(base)}",
                               field="robot")
        if base.n_task > base.n_joints:
            raise InvalidInput(f"robot: {base.name} has {base.n_joints} joints but {base.n_task} task "
                               "coordinates; allowed: at least as many joints as task coordinates", field="robot")
        q0 = checked_configuration(base, given, "q_singular")
        robot = base.centred_at(q0)
        start = classify_start(robot, q0)
        s = start.analysis
        if start.kind is not StartKind.SINGULAR and self.task is not Task.EXIT:
            singular = [n for n, q in robot.named_configurations.items()
                        if classify_start(robot, q).kind is StartKind.SINGULAR]
            named = ", ".join(sorted(singular)) or "none"
            if isinstance(given, str) and given in robot.named_configurations:
                named += f"; '{given}' is named for the bare {base.name} and is not singular with its tool or lock"
            what = "starts a track" if self.task is Task.TRACK else "ends an approach"
            if start.nearest is not None and start.distance > 0:
                named += (f"; the nearest singular configuration is q* = {fmt_vec(start.nearest, 6)}, "
                          f"{start.distance:.3g} rad away")
            raise NotSingular(f"q_singular: {describe_configuration(given, q0)} is not singular: σ_min = "
                              f"{s.sigma_min:.3g} > tolerance {s.tolerance:.3g} (κ = {start.condition_number:.3g}); "
                              f"it {what}, so it must be singular; allowed: a singular configuration of "
                              f"{robot.name} (named: {named}); an exit may start near one or anywhere",
                              field="q_singular")
        if not isinstance(name, str):
            raise InvalidInput(f"name: must be a string, got {short_repr(name)}", field="name")
        set_fields(self, robot=robot, q_singular=q0, limits=self._checked_limits(robot, limits),
                   verify=VerifySettings.parse(verify).checked(robot), branch=_checked_branch(branch), name=name,
                   analysis=s, start_state=start)

    # -- the shared fields ------------------------------------------------------------
    def _checked_limits(self, robot: Robot, limits: JointLimits | None) -> JointLimits:
        n = robot.n_joints
        if limits is None:  # the robot's, with its speed limit for a motion that needs one
            limits = robot.limits.replace(velocity=None if self.task is Task.TRACK else robot.limits.velocity,
                                          jerk=None)
        elif not isinstance(limits, JointLimits):
            raise InvalidInput(f"limits: must be JointLimits (e.g. robot.limits.replace(velocity=…)), got "
                               f"{short_repr(limits)}", field="limits")
        if limits.n_joints != n:
            raise InvalidInput(f"limits: has {limits.n_joints} joints, needs {n} ({joint_words(robot)})",
                               field="limits")
        if self.task is not Task.TRACK and limits.velocity is None:
            raise InvalidInput(f"limits.joint_velocity: is required for task {self.task}; allowed: {n} "
                               f"positive finite numbers ({joint_words(robot)}) [rad/s]",
                               field="limits.joint_velocity")
        return limits

    def _arguments(self) -> dict[str, object]:
        """The constructor arguments that rebuild this request."""
        return dict(robot=self.robot, q_singular=self.q_singular, limits=self.limits, verify=self.verify,
                    branch=self.branch, name=self.name)

    def replace(self, **changes: object) -> Request:
        """This request with some constructor arguments changed, checked again
        (``request.replace(branch=-1)``)."""
        return type(self)(**{**self._arguments(), **changes})

    # -- derived --------------------------------------------------------------------
    @property
    def tried_options(self) -> tuple[str, ...]:
        """The options of a hint this request has just tried, left out of its next step
        (:meth:`~feasplan.reasons.Why.next_step`): its path kind (a track: none)."""
        path = getattr(self, "path", None)
        if path is None:
            return ()
        return {PathKind.FREE: (TRY_FREE,), PathKind.LINE: (TRY_LINE, "path: line")}.get(path.kind, ())

    @property
    def gains_k(self) -> np.ndarray:
        """The closed-loop ``k_1 … k_n``, shape ``(n,)`` [1/s]."""
        return self.verify.effective_gains.k_vector(self.robot)

    @property
    def start(self) -> np.ndarray:
        """Where the motion starts: ``q_start`` for an approach, else ``q_singular``."""
        return self.q_singular

    def to_dict(self) -> dict[str, object]:
        """The request as a problem-file mapping (defaults filled in, named configurations
        as their joint values); a valid problem that rebuilds an equal request."""
        out: dict[str, object] = {"name": self.name, "task": self.task.value,
                                  "robot": dict(self.robot.spec) if self.robot.spec else self.robot.name,
                                  "q_singular": self.q_singular.tolist()}
        out.update(self._task_fields())
        out["branch"] = self.branch
        limits = {k: v for k, v in self.limits.to_dict().items() if v is not None}
        out["limits"] = limits
        v = self.verify
        verify: dict[str, object] = {"controller": v.controller.value}
        if v.initial_error is not None:
            verify["initial_error"] = v.initial_error.tolist()
        if v.controller is Law.CLOSED_LOOP:
            g = v.effective_gains
            verify["gains"] = {"k": self.gains_k.tolist(), "c": g.c, "T": g.T}
        verify["tolerance"] = v.tolerance
        out["verify"] = verify
        return out

    def _task_fields(self) -> dict[str, object]:
        return {}
