"""The planner: task path (optimised), joint path (lifted), time law (retimed), verification."""

from .planner import PlanLimits, PlanResult, Verification, plan_approach, plan_exit

__all__ = ["plan_exit", "plan_approach", "PlanResult", "PlanLimits", "Verification"]
