"""feasplan: plan Cartesian motions out of and into kinematic singularities.

Built on Chevallereau & Rabah, "The Singular Value Decomposition and the Control of a
Robot in Singular Configuration" (CESA'96); the method is in ``docs/method.md``.

The pipeline: build a request (:class:`TrackRequest`, :class:`ExitRequest`,
:class:`ApproachRequest`; validated against the robot), then :func:`plan` it into a
:class:`PlanResult` (status, stages, checks). :func:`plan_exit`, :func:`plan_approach` and
:func:`plan_track` do both from plain arguments.
"""

import logging

from ._version import __version__
from .analysis.cases import CASES
from .analysis.self_motion import SelfMotion, trace_self_motion
from .analysis.singularity import Feasibility, Singularity, analyze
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
from .planning import PlanOptions, PlanResult, Verification, plan, plan_approach, plan_exit, plan_track
from .reasons import Reason, Why
from .request.base import Request
from .request.path_spec import PathSpec
from .request.settings import Gains, Law, PathKind, Task, VerifySettings
from .request.tasks import ApproachRequest, ExitRequest, TrackRequest
from .robots import JointLimits, Robot, catalog, make_robot
from .status import Status
from .trajectory.reference import formula_trajectory

logging.getLogger(__name__).addHandler(logging.NullHandler())


__all__ = [
    "__version__",
    "analyze", "Singularity", "Feasibility", "CASES", "trace_self_motion", "SelfMotion",
    "Request", "TrackRequest", "ExitRequest", "ApproachRequest", "VerifySettings", "Gains", "PathSpec",
    "Task", "PathKind", "Law", "formula_trajectory",
    "plan", "plan_exit", "plan_approach", "plan_track", "PlanOptions", "PlanResult", "Verification", "Check", "Status",
    "Reason", "Why",
    "Robot", "JointLimits", "make_robot", "catalog",
    "FeasplanError", "InvalidInput", "InvalidRobotSpec", "InvalidFormula", "InvalidProblem",
    "NotSingular", "PlanningError",
]
