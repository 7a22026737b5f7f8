"""What to plan: the three requests (track, exit, approach), their settings and goals,
validated once against the robot."""

from .pose_goals import PoseGoal
from .tasks import (
    ApproachRequest,
    EscapeGoal,
    ExitRequest,
    Gains,
    Law,
    PathKind,
    PathSpec,
    Request,
    Task,
    TrackRequest,
    VerifySettings,
    limits_from,
)

__all__ = ["Request", "TrackRequest", "ExitRequest", "ApproachRequest", "Task", "PathKind", "Law", "Gains",
           "VerifySettings", "PathSpec", "EscapeGoal", "PoseGoal", "limits_from"]
