"""feasplan: plan Cartesian motions out of and into kinematic singularities.

Built on Chevallereau & Rabah, "The Singular Value Decomposition and the Control of a
Robot in Singular Configuration" (CESA'96); the method is in ``docs/method.md``.

The pipeline: build a request (:class:`TrackRequest`, :class:`ExitRequest`,
:class:`ApproachRequest`; validated against the robot), then :func:`plan` it into a
:class:`PlanResult` (status, stages, checks). :func:`plan_exit`, :func:`plan_approach` and
:func:`plan_track` do both from plain arguments.
"""

import importlib
import logging

from ._version import __version__

_HOMES = {
    ".analysis.cases": ("CASES",),
    ".analysis.self_motion": ("SelfMotion", "trace_self_motion"),
    ".analysis.singularity": ("Feasibility", "Singularity", "analyze"),
    ".checks": ("Check",),
    ".errors": ("FeasplanError", "InvalidFormula", "InvalidInput", "InvalidProblem", "InvalidRobotSpec",
                "NotSingular", "PlanningError"),
    ".online": ("Servo", "ServoBatch", "ServoStatus", "ServoStep"),
    ".planning": ("PlanOptions", "PlanResult", "Verification", "plan", "plan_approach", "plan_exit", "plan_track"),
    ".reasons": ("Reason", "Why"),
    ".request.base": ("Request",),
    ".request.path_spec": ("PathSpec",),
    ".request.settings": ("Gains", "Law", "PathKind", "Task", "VerifySettings"),
    ".request.tasks": ("ApproachRequest", "ExitRequest", "TrackRequest"),
    ".robots": ("JointLimits", "Robot", "catalog", "make_robot"),
    ".status": ("Status",),
    ".trajectory.reference": ("formula_trajectory",),
}
"""Where each public name lives; imported on first use (PEP 562), so ``import feasplan`` and
the command line's start cost what they use (casadi, numpy, pydantic load with the first
name that needs them)."""

_HOME_OF = {name: module for module, names in _HOMES.items() for name in names}

logging.getLogger(__name__).addHandler(logging.NullHandler())


def __getattr__(name: str) -> object:
    module = _HOME_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'feasplan' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "__version__",
    "analyze", "Singularity", "Feasibility", "CASES", "trace_self_motion", "SelfMotion",
    "Request", "TrackRequest", "ExitRequest", "ApproachRequest", "VerifySettings", "Gains", "PathSpec",
    "Task", "PathKind", "Law", "formula_trajectory",
    "plan", "plan_exit", "plan_approach", "plan_track", "PlanOptions", "PlanResult", "Verification", "Check", "Status",
    "Reason", "Why",
    "Servo", "ServoBatch", "ServoStatus", "ServoStep",
    "Robot", "JointLimits", "make_robot", "catalog",
    "FeasplanError", "InvalidInput", "InvalidRobotSpec", "InvalidFormula", "InvalidProblem",
    "NotSingular", "PlanningError",
]
