"""The settings of a request: the task and path words, the control law, its gains, how a
plan is verified, and joint limits from plain numbers (the defaults: :mod:`.defaults`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..errors import InvalidInput, did_you_mean
from ..robots.limits import LIMIT_FIELDS, JointLimits
from ..robots.robot import Robot
from ..util.arrays import as_scalar, as_vector, is_number, short_repr
from ..util.values import set_fields
from .defaults import DEFAULT_GAIN_C, DEFAULT_GAIN_K, DEFAULT_GAIN_T, DEFAULT_TOLERANCE

__all__ = ["Task", "PathKind", "Law", "Choice", "Gains", "VerifySettings", "limits_from", "joint_words", "task_words"]


class Choice(str, Enum):
    """A string-valued choice whose constructor names the field and the near miss."""

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    @classmethod
    def parse(cls, value: object, field: str, noun: str) -> Choice:
        """``cls(value)``, or InvalidInput naming ``field`` and the allowed words."""
        if isinstance(value, cls):
            return value
        words = [m.value for m in cls]
        if isinstance(value, str) and value in words:
            return cls(value)
        raise InvalidInput(f"{field}: unknown {noun} {short_repr(value)}{did_you_mean(str(value), words)}; "
                           f"allowed: {', '.join(words)}", field=field)


class Task(Choice):
    """What a request asks for."""

    TRACK = "track"
    EXIT = "exit"
    APPROACH = "approach"


class PathKind(Choice):
    """The shape of an exit's or an approach's task path (docs/method.md §8)."""

    LINE = "line"
    FREE = "free"
    WAYPOINTS = "waypoints"


class Law(Choice):
    """The control law a plan is verified with: Theorem 4.1 or Section 5 (§3, §4)."""

    OPEN_LOOP = "open_loop"
    CLOSED_LOOP = "closed_loop"


def joint_words(robot: Robot) -> str:
    return ", ".join(robot.joint_names)


def task_words(robot: Robot) -> str:
    return ", ".join(robot.task_names)


@dataclass(frozen=True, init=False)
class Gains:
    """The gains of the Section 5 law ``K(t) = U(0) diag(k_1, …, k_{n−1}, c·min(t, T)) U(0)ᵀ``.

    Attributes:
        k: ``k_i ≥ 0`` [1/s]: one number for every joint, or ``n`` numbers (the last is
            replaced by ``k_n(t)``).
        c: slope of ``k_n(t) = c·t`` [1/s²], ≥ 0.
        T: time after which ``k_n = c·T`` [s], > 0.
    """

    k: float | tuple[float, ...]
    c: float
    T: float

    def __init__(self, k: float | Sequence[float] = DEFAULT_GAIN_K, c: float = DEFAULT_GAIN_C,
                 T: float = DEFAULT_GAIN_T) -> None:
        allowed = "one number ≥ 0 or n numbers ≥ 0 [1/s]"
        if is_number(k):
            gains: float | tuple[float, ...] = as_scalar(k, "verify.gains.k", nonnegative=True, allowed=allowed)
        else:
            size = len(k) if isinstance(k, (list, tuple, np.ndarray)) else 0
            gains = tuple(as_vector(k, size, "verify.gains.k", nonnegative=True, allowed=allowed).tolist())
        set_fields(self, k=gains,
                   c=as_scalar(c, "verify.gains.c", nonnegative=True, allowed="a number ≥ 0 [1/s²]"),
                   T=as_scalar(T, "verify.gains.T", positive=True, allowed="a positive number [s]"))

    @classmethod
    def parse(cls, value: object) -> Gains:
        """``value`` as gains: a :class:`Gains`, or ``{k, c, T}`` (the shape of
        :class:`~feasplan.request.sections.GainsModel`)."""
        if isinstance(value, Gains):
            return value
        from .sections import GainsModel, parse_section

        model = parse_section(GainsModel, value, "verify.gains")
        return cls(model.k, model.c, model.T)

    def k_vector(self, robot: Robot) -> np.ndarray:
        """``k`` as ``n`` numbers (a single number broadcast), checked against the robot."""
        n = robot.n_joints
        if isinstance(self.k, tuple):
            return as_vector(self.k, n, "verify.gains.k", nonnegative=True,
                             allowed=f"one number ≥ 0 or {n} numbers ≥ 0 ({joint_words(robot)}) [1/s]")
        return np.full(n, float(self.k))


@dataclass(frozen=True, init=False)
class VerifySettings:
    """How a plan is verified: the control law simulated on it (docs/method.md §8).

    Attributes:
        controller: the :class:`Law`.
        initial_error: joint offset added to the start [rad], ``(n,)``, or ``None``. With
            it the *final* task error is checked (the open loop keeps an initial error).
        gains: the closed-loop :class:`Gains` (``None``: the defaults); only for
            ``closed_loop``.
        tolerance: task-error tolerance relative to the path size, > 0.
    """

    controller: Law
    initial_error: np.ndarray | None
    gains: Gains | None
    tolerance: float

    def __init__(self, controller: Law | str = Law.OPEN_LOOP, initial_error: Sequence[float] | None = None,
                 gains: Gains | Mapping[str, object] | None = None, tolerance: float = DEFAULT_TOLERANCE) -> None:
        law = Law.parse(controller, "verify.controller", "controller")
        if gains is not None:
            if law is not Law.CLOSED_LOOP:
                raise InvalidInput(f"verify.gains: is only used by controller closed_loop (this "
                                   f"problem's controller is {law})", field="verify.gains")
            if not isinstance(gains, (Gains, Mapping)):
                raise InvalidInput(f"verify.gains: must be {{k, c, T}}, got {short_repr(gains)}",
                                   field="verify.gains")
            gains = Gains.parse(gains)
        error = None
        if initial_error is not None:
            size = len(initial_error) if isinstance(initial_error, (list, tuple, np.ndarray)) else 0
            error = as_vector(initial_error, size, "verify.initial_error", allowed="n finite numbers [rad]")
        set_fields(self, controller=law, initial_error=error, gains=gains,
                   tolerance=_tolerance(tolerance))

    @classmethod
    def parse(cls, value: object) -> VerifySettings:
        """``value`` as settings: a :class:`VerifySettings`, ``None`` (the defaults) or a
        mapping of its arguments."""
        if value is None:
            return cls()
        if isinstance(value, VerifySettings):
            return value
        if isinstance(value, Mapping):
            return cls(**dict(value))
        raise InvalidInput(f"verify: must be VerifySettings, got {short_repr(value)}", field="verify")

    def checked(self, robot: Robot) -> VerifySettings:
        """These settings, their lengths checked against ``robot`` (raises InvalidInput)."""
        n = robot.n_joints
        if self.initial_error is not None:
            as_vector(self.initial_error, n, "verify.initial_error",
                      allowed=f"{n} finite numbers ({joint_words(robot)}) [rad]")
        if self.gains is not None:
            self.gains.k_vector(robot)  # the length of k
        return self

    @property
    def effective_gains(self) -> Gains:
        """The gains in use (the defaults when none were given)."""
        return self.gains if self.gains is not None else Gains()


def limits_from(robot: Robot, velocity: object = None, acceleration: object = None,
                jerk: object = None, *, robot_velocity: bool = False, position_lower: object = None,
                position_upper: object = None) -> JointLimits:
    """``robot.limits`` with the given bounds. A single number stands for every joint.

    Args:
        robot: the robot (its limits are the defaults).
        velocity, acceleration, jerk: ``|q̇|``, ``|q̈|``, ``|q⃛|`` bounds, ``(n,)`` or one number
            [rad/s], [rad/s²], [rad/s³]; ``None``: no speed limit (the robot's with
            ``robot_velocity``: a URDF's ``<limit velocity>``, a catalog model's), the
            robot's acceleration limit, no jerk limit.
        position_lower, position_upper: joint position bounds, ``(n,)`` or one number [rad]
            (``None``: the robot's).
    """
    changes: dict[str, object] = {"velocity": velocity, "jerk": jerk}
    if velocity is None and robot_velocity:
        changes["velocity"] = robot.limits.velocity
    if acceleration is not None:
        changes["acceleration"] = acceleration
    n = robot.n_joints
    for attr in ("velocity", "acceleration", "jerk"):  # name the joints in the message
        value = changes.get(attr)
        key, unit = LIMIT_FIELDS[attr]
        if value is not None:
            changes[attr] = _per_joint(value, n, f"limits.{key}", positive=True,
                                       allowed=f"{n} positive finite numbers ({joint_words(robot)}) or one for all "
                                               f"[{unit}]")
    for attr, value in (("position_lower", position_lower), ("position_upper", position_upper)):
        if value is not None:
            changes[attr] = _per_joint(value, n, f"limits.joint_position.{attr.split('_')[1]}",
                                       allowed=f"{n} finite numbers ({joint_words(robot)}) or one for all [rad]")
    return robot.limits.replace(**changes)


MAX_TOLERANCE = 1e-2
"""The loosest ``verify.tolerance``: 1 % of the path size (a looser one verifies motions that
miss the goal, e.g. by 0.5 m with 1e300)."""


def _tolerance(value: object) -> float:
    tol = as_scalar(value, "verify.tolerance", positive=True, allowed="a positive number (relative to the path size)")
    if tol > MAX_TOLERANCE:
        raise InvalidInput(f"verify.tolerance: {tol:g} would accept a motion that misses its path by more than "
                           f"{MAX_TOLERANCE:g} of its size; allowed: 0 < tolerance ≤ {MAX_TOLERANCE:g} (default 1e-06)",
                           field="verify.tolerance")
    return tol


def _per_joint(value: object, n: int, field_name: str, **kw) -> np.ndarray:
    """``value`` as ``(n,)``; one number stands for every joint."""
    if is_number(value):
        value = [float(value)] * n
    return as_vector(value, n, field_name, **kw)


