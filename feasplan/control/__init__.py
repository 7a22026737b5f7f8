"""Cartesian control laws: the paper's SVD laws and the baselines."""

from .base import Controller, limit_velocity
from .baselines import DampedLeastSquares, PseudoInverse
from .closed_loop import ClosedLoop
from .joint_tracking import JointTracking
from .open_loop import OpenLoop
from .phased import PhasedController

__all__ = ["Controller", "OpenLoop", "ClosedLoop", "JointTracking", "PhasedController", "PseudoInverse",
           "DampedLeastSquares", "limit_velocity"]
