"""Stage 3 behind one signature: ``retime(path, limits, grid) -> Timing``, the backend chosen
from a table by the limits given."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...robots.limits import JointLimits
from ...trajectory.paths import Path
from .jerk import retime_jerk
from .toppra import Timing, retime_toppra

__all__ = ["retime", "BACKENDS", "TimingBackend"]

TimingBackend = Callable[[Path, JointLimits, np.ndarray], Timing]
"""``(q(σ) on [0, 1], the joint limits, the grid on [0, 1]) → Timing``, rest to rest."""


def _toppra(path: Path, limits: JointLimits, grid: np.ndarray) -> Timing:
    return retime_toppra(path, limits.velocity, limits.acceleration, grid)


def _jerk(path: Path, limits: JointLimits, grid: np.ndarray) -> Timing:
    return retime_jerk(path, limits.velocity, limits.acceleration, limits.jerk, grid)


BACKENDS: tuple[tuple[str, Callable[[JointLimits], bool], TimingBackend], ...] = (
    ("jerk-limited: ruckig on a straight joint line, else the transcription (ipopt)",
     lambda limits: limits.jerk is not None, _jerk),
    ("velocity and acceleration limits: toppra", lambda limits: True, _toppra),
)
"""``(what, applies to these limits, backend)``: the first that applies times the path."""


def retime(path: Path, limits: JointLimits, grid: np.ndarray) -> Timing:
    """The time law ``σ(t)`` of ``path`` under ``limits`` (velocity required), rest to rest,
    by the first of :data:`BACKENDS` that applies."""
    backend = next(backend for _, applies, backend in BACKENDS if applies(limits))
    return backend(path, limits, grid)
