r"""What one servo cycle returns: :class:`ServoStatus` and :class:`ServoStep`.

The statuses extend MoveIt Servo's ``StatusCode`` (``NO_WARNING``, ``DECELERATE_FOR_…``,
``HALT_FOR_…``) with what the paper's law adds at a singularity:

=============================  =================================================================
``ok``                          the command was followed whole this cycle
``decelerate``                  the joint limits (or the approach to a singular set) scaled the
                                command: the reference velocity moved only part of the way to it
``halt``                        no part of the command could be followed this cycle (the reference
                                velocity was held or braked)
``exact_exit``                  the cycle started on the singular set (σ_n numerically zero) and
                                left it — restored a lost direction — with Theorem 4.1's limit
                                form (a cycle that moves along the set is ``ok``, with
                                :attr:`ServoStep.limit_form` set)
``infeasible_direction``        the lost-direction part of the command is infeasible at this
                                singular configuration (Propositions 3.1/3.2, or the
                                several-lost-directions test): it was dropped, the rest followed;
                                :attr:`ServoStep.why` says why
``self_motion``                 ``a = 0`` refused the command from rest: the arm turns at fixed pose
                                along its self-motion to where the command's direction lies in
                                ``Im J`` (:mod:`feasplan.online.fibre`), then takes the command
=============================  =================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..reasons import Why

__all__ = ["ServoStatus", "ServoStep"]


class ServoStatus(str, Enum):
    """The outcome of one servo cycle (see the module docstring); the value is its code."""

    OK = "ok"
    DECELERATE = "decelerate"
    HALT = "halt"
    EXACT_EXIT = "exact_exit"
    INFEASIBLE_DIRECTION = "infeasible_direction"
    SELF_MOTION = "self_motion"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class ServoStep:
    """The joint command for the next cycle and what happened in this one.

    Attributes:
        q: the joint positions at the end of the cycle, shape ``(n,)`` [rad] — what a
            position interface (``servoJ``, a joint impedance target) is sent.
        qd: the joint velocities at the end of the cycle, shape ``(n,)`` [rad/s].
        qdd: the mean joint acceleration over the cycle, ``(qd − qd_in)/dt``, shape ``(n,)``
            [rad/s²].
        status: :class:`ServoStatus`.
        scale: how far the reference velocity moved towards the command: ``1`` all the way,
            ``0`` held, ``< 0`` braked (``−1``: to rest in one cycle).
        twist: the command as followed (the infeasible part removed), task units/s, ``(m,)``.
        dropped: the part of the command removed as infeasible, ``(m,)`` (zeros if none).
        why: the verdict behind ``infeasible_direction`` (:class:`~feasplan.reasons.Why`), or
            ``None``.
        x_ref: the servo's reference task coordinates at the end of the cycle — the integral
            of the followed twist, ``(m,)``.
        xd_ref: the reference velocity at the end of the cycle, ``(m,)``.
        task_error: ``‖x_ref − f(q)‖`` at the end of the cycle [task units].
        inverse_condition: ``1/κ_F = 1/(‖J‖_F‖J⁺‖_F)`` of the task Jacobian at the start of the
            cycle: 0 on the singular set, and ``1/κ_F ≤ σ_n/σ₁ ≤ n/κ_F`` (computed without an SVD).
        within_limits: every joint limit held this cycle (``False`` only when no admissible
            scale existed, e.g. a measured state already beyond a limit).
        limit_form: the cycle started numerically singular and used the law's limit form.
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    status: ServoStatus
    scale: float
    twist: np.ndarray
    dropped: np.ndarray
    why: Why | None
    x_ref: np.ndarray
    xd_ref: np.ndarray
    task_error: float
    inverse_condition: float
    within_limits: bool
    limit_form: bool

    @property
    def ok(self) -> bool:
        """The command was followed whole (``ok`` or ``exact_exit`` at full scale)."""
        return self.status in (ServoStatus.OK, ServoStatus.EXACT_EXIT) and self.scale >= 1.0

    @property
    def reason(self) -> str:
        """The code of :attr:`why` (``""`` when none)."""
        return "" if self.why is None else self.why.reason.value
