"""Section 3 of the paper: the SVD at a configuration, the feasibility of an initial motion
(Propositions 3.1/3.2), the self-motion through an ``a = 0`` singularity, and where an exit
starts (singular, near-singular, regular)."""

from .cases import CASES
from .self_motion import SelfMotion, SelfMotionPoint, SelfMotionTrace, trace_self_motion
from .singularity import Feasibility, Singularity, analyze, analyze_in_chart
from .start_state import StartState, classify_start, nearest_singular

__all__ = ["CASES", "Feasibility", "Singularity", "analyze", "analyze_in_chart", "SelfMotion", "SelfMotionPoint",
           "SelfMotionTrace", "trace_self_motion", "StartState", "classify_start", "nearest_singular"]
