"""Online control: the per-cycle servo that steps through a singularity (:class:`Servo`),
many arms at once (:class:`ServoBatch`), and what robot interfaces take (:mod:`.adapters`)."""

from .batch import BatchStep, ServoBatch
from .servo import Servo
from .step import ServoStatus, ServoStep

__all__ = ["Servo", "ServoBatch", "BatchStep", "ServoStatus", "ServoStep"]
