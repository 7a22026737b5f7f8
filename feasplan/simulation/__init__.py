"""Simulate a control law on a reference: the integration (DOP853, fixed steps on planned
references, a compiled stepper for the regular interior) and its figures."""

from .simulator import SimulationResult, simulate

__all__ = ["SimulationResult", "simulate"]
