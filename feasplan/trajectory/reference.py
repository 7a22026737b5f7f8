r"""A task-space trajectory ``ξ(t) = P(s(t))``: a path composed with a time law, with exact
derivatives.

.. math::  \dot ξ = P'(s)\,\dot s, \qquad \ddot ξ = P''(s)\,\dot s^2 + P'(s)\,\ddot s.

A trajectory written as formulas in ``t`` is the special case ``s = t``
(:func:`formula_trajectory`). Keeping the two apart matters at a singularity
(docs/method.md §6): the controllers evaluate the law in the path parameter,
``w(t) = ṡ(t)·w_s(q, s(t))``, which stays regular when the robot starts from rest in joint
space (``ṡ(0) = 0``).

Units: ``t`` [s]; task coordinates in the robot's task units.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..util.arrays import as_scalar
from .paths import FormulaPath, Path
from .time_laws import IdentityTime, ReversedLaw, TimeLaw

__all__ = ["ReferenceSample", "Trajectory", "formula_trajectory"]


@dataclass(frozen=True)
class ReferenceSample:
    """The reference at one time.

    Attributes:
        t: time [s].
        s: path parameter.
        x: ``ξ``, shape ``(m,)``.
        x_s: ``P'(s)``, shape ``(m,)``.
        x_ss: ``P''(s)``, shape ``(m,)``.
        sd: ``ṡ`` [1/s].
        sdd: ``s̈`` [1/s²].
    """

    t: float
    s: float
    x: np.ndarray
    x_s: np.ndarray
    x_ss: np.ndarray
    sd: float
    sdd: float

    @property
    def xd(self) -> np.ndarray:
        """``ξ̇ = P'ṡ``, shape ``(m,)``."""
        return self.x_s * self.sd

    @property
    def xdd(self) -> np.ndarray:
        """``ξ̈ = P''ṡ² + P's̈``, shape ``(m,)``."""
        return self.x_ss * self.sd**2 + self.x_s * self.sdd


@dataclass(frozen=True)
class Trajectory:
    """``ξ(t) = P(s(t))`` on ``[0, duration]``.

    Attributes:
        path: the task-space path ``P(s)``.
        time_law: ``s(t)``.
    """

    path: Path
    time_law: TimeLaw

    @property
    def duration(self) -> float:
        """Length of the time interval [s]."""
        return float(self.time_law.duration)

    @property
    def dim(self) -> int:
        """Number of task coordinates."""
        return self.path.dim

    def sample(self, t: float) -> ReferenceSample:
        """The reference at time ``t`` (clamped to ``[0, duration]``)."""
        s, sd, sdd = self.time_law.evaluate(t)
        x, x_s, x_ss = self.path.evaluate(s)
        return ReferenceSample(float(t), s, x, x_s, x_ss, sd, sdd)

    def __call__(self, t: float) -> np.ndarray:
        """``ξ(t)``, shape ``(m,)``."""
        return self.sample(t).x

    def sample_many(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(ξ, ξ̇, ξ̈)`` at times ``ts``, each shape ``(N, m)``."""
        law = self.time_law.evaluate_many(ts)
        x, x_s, x_ss = self.path.evaluate_many(law[:, 0])
        sd, sdd = law[:, 1:2], law[:, 2:3]
        return x, x_s * sd, x_ss * sd**2 + x_s * sdd

    def reversed(self) -> Trajectory:
        """The same motion run backwards in time, ``ξ_rev(t) = ξ(T − t)`` (an approach is the
        exit it reverses, docs/method.md §6)."""
        return Trajectory(self.path, ReversedLaw(self.time_law))


def formula_trajectory(formulas: Sequence[str | float], duration: float, variable: str = "t") -> Trajectory:
    """``ξ(t)`` from formulas in ``t`` on ``[0, duration]`` (e.g. ``["2 - t^2", "0"]``).

    Raises:
        InvalidFormula: a formula breaks the grammar (``err.field = "trajectory.x[i]"``).
        InvalidInput: ``duration`` is not a positive number of seconds.
    """
    duration = as_scalar(duration, "trajectory.duration", positive=True, allowed="a positive number [s]")
    return Trajectory(FormulaPath(formulas, variable, 0.0, duration), IdentityTime(duration))
