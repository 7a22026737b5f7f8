"""Cartesian control laws: the paper's SVD laws and the baselines."""

from .base import Controller, limit_velocity
from .baselines import DampedLeastSquares, PseudoInverse
from .closed_loop import ClosedLoop
from .open_loop import OpenLoop

__all__ = ["Controller", "OpenLoop", "ClosedLoop", "PseudoInverse", "DampedLeastSquares",
           "limit_velocity"]
