"""What to plan: the three requests (track, exit, approach), their settings and goals,
validated once against the robot."""

from .base import Request
from .goals import EscapeGoal
from .path_spec import PathSpec
from .pose_goals import PoseGoal
from .settings import Gains, Law, PathKind, Task, VerifySettings, limits_from
from .tasks import ApproachRequest, ExitRequest, TrackRequest

__all__ = ["Request", "TrackRequest", "ExitRequest", "ApproachRequest", "Task", "PathKind", "Law", "Gains",
           "VerifySettings", "PathSpec", "EscapeGoal", "PoseGoal", "limits_from"]
