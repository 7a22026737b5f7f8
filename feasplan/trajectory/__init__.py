"""Task-space paths ``P(s)`` with their derivatives, time laws ``s(t)``, the trajectories they
make together, the whitelist formula parser, and joint samples of a planned motion."""

from .paths import Path
from .reference import ReferenceSample, Trajectory, formula_trajectory
from .time_laws import TimeLaw

__all__ = ["Path", "ReferenceSample", "TimeLaw", "Trajectory", "formula_trajectory"]
