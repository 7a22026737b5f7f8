"""feasplan: plan Cartesian motions out of and into kinematic singularities.

Built on Chevallereau & Rabah, "The Singular Value Decomposition and the Control of a
Robot in Singular Configuration" (CESA'96); the method is in ``docs/method.md``.

The pipeline: build a request (:class:`TrackRequest`, :class:`ExitRequest`,
:class:`ApproachRequest`; validated against the robot), then :func:`plan` it into a
:class:`PlanResult` (status, stages, checks). :func:`plan_exit`, :func:`plan_approach` and
:func:`plan_track` do both from plain arguments.
"""

import logging

from .analysis.self_motion import SelfMotion, trace_self_motion
from .analysis.singularity import CASES, Feasibility, Singularity, analyze
from .checks import Check
from .errors import (
    FeasplanError,
    InvalidFormula,
    InvalidInput,
    InvalidProblem,
    InvalidRobotSpec,
    NotSingular,
    PlanningError,
)
from .planning import PlanResult, Verification, plan, plan_approach, plan_exit, plan_track
from .request.base import Request
from .request.path_spec import PathSpec
from .request.settings import Gains, Law, PathKind, Task, VerifySettings
from .request.tasks import ApproachRequest, ExitRequest, TrackRequest
from .robots import JointLimits, Robot, catalog, make_robot
from .status import Status
from .trajectory.paths import formula_trajectory

logging.getLogger(__name__).addHandler(logging.NullHandler())

__version__ = "0.1.0"

__all__ = [
    "analyze", "Singularity", "Feasibility", "CASES", "trace_self_motion", "SelfMotion",
    "Request", "TrackRequest", "ExitRequest", "ApproachRequest", "VerifySettings", "Gains", "PathSpec",
    "Task", "PathKind", "Law", "formula_trajectory",
    "plan", "plan_exit", "plan_approach", "plan_track", "PlanResult", "Verification", "Check", "Status",
    "Robot", "JointLimits", "make_robot", "catalog",
    "FeasplanError", "InvalidInput", "InvalidRobotSpec", "InvalidFormula", "InvalidProblem",
    "NotSingular", "PlanningError",
]
