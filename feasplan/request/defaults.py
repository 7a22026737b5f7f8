"""The defaults of a request, once: the verification tolerance, the closed-loop gains, the
escape's condition number."""

from __future__ import annotations

__all__ = ["DEFAULT_TOLERANCE", "DEFAULT_GAIN_K", "DEFAULT_GAIN_C", "DEFAULT_GAIN_T", "SERVO_CONDITION_NUMBER"]


DEFAULT_TOLERANCE = 1e-6
"""Default task-error tolerance of the verification, relative to the path size."""


DEFAULT_GAIN_K = 10.0
"""Default closed-loop gains ``k_1 … k_{n−1}`` [1/s] (docs/method.md §4)."""


DEFAULT_GAIN_C = 50.0
"""Default slope ``c`` of ``k_n(t) = c·min(t, T)`` [1/s²]."""


DEFAULT_GAIN_T = 0.2
"""Default time ``T`` after which ``k_n`` stays at ``c·T`` [s]."""


SERVO_CONDITION_NUMBER = 17.0
"""MoveIt Servo's default ``lower_singularity_threshold``: from this condition number of
the geometric Jacobian it starts slowing down (it halts at 30, the hard stop)."""
