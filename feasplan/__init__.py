"""feasplan: plan Cartesian motions out of and into kinematic singularities.

Built on Chevallereau & Rabah, "The Singular Value Decomposition and the Control of a
Robot in Singular Configuration" (CESA'96).
"""

import logging

from .analysis import CASES, Feasibility, Singularity, analyze
from .errors import (
                     FeasplanError,
                     InvalidFormula,
                     InvalidInput,
                     InvalidProblem,
                     InvalidRobotSpec,
                     NotSingular,
                     PlanningError,
)
from .planning import PlanLimits, PlanResult, plan_approach, plan_exit
from .robots import JointLimits, Robot, catalog, make_robot

logging.getLogger(__name__).addHandler(logging.NullHandler())

__version__ = "0.1.0"

__all__ = [
    "analyze", "Singularity", "Feasibility", "CASES",
    "plan_exit", "plan_approach", "PlanResult", "PlanLimits",
    "Robot", "JointLimits", "make_robot", "catalog",
    "FeasplanError", "InvalidInput", "InvalidRobotSpec", "InvalidFormula", "InvalidProblem",
    "NotSingular", "PlanningError",
]
