"""The planner: task path (optimised), joint path (lifted), time law (retimed), verification."""

from .options import PlanOptions
from .planner import plan, plan_approach, plan_exit, plan_track
from .result import PlanResult
from .stages.verify import Verification

__all__ = ["plan", "plan_exit", "plan_approach", "plan_track", "PlanOptions", "PlanResult", "Verification"]
