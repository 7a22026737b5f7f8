"""One control law per phase of a plan (a self-motion, then an exit, …)."""

from __future__ import annotations

import numpy as np

from ..trajectory.reference import ReferenceSample
from .base import Controller

__all__ = ["PhasedController"]


class PhasedController(Controller):
    """The law of the phase the reference is in: phase ``k`` while ``k ≤ s < k + 1``
    (the parameter of a :class:`~feasplan.trajectory.paths.ConcatenatedPath`; a boundary belongs
    to the phase it starts, where the plan is at rest).

    Args:
        laws: one controller per phase, in the order of the path's pieces.
    """

    def __init__(self, laws: list[Controller]) -> None:
        super().__init__(laws[0].robot)
        self.laws = tuple(laws)
        self.name = "+".join(dict.fromkeys(law.name for law in laws))

    def reset(self) -> None:
        for law in self.laws:
            law.reset()

    def phases(self) -> tuple[Controller, ...]:
        """The phases' laws (the simulator gives each phase's interior to its law's stepper)."""
        return self.laws

    def __call__(self, t: float, q: np.ndarray, ref: ReferenceSample) -> np.ndarray:
        k = min(max(int(np.floor(ref.s)), 0), len(self.laws) - 1)
        return self.laws[k](t, q, ref)
