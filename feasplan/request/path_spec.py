"""The task path of an exit or an approach: its kind, and its waypoints."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..robots.robot import Robot
from ..util.arrays import as_vector, short_repr
from .settings import PathKind, task_words

__all__ = ["PathSpec"]


@dataclass(frozen=True)
class PathSpec:
    """The kind of task path of an exit or an approach, and its waypoints.

    Attributes:
        kind: :class:`PathKind`.
        waypoints: intermediate task points between the ends, shape ``(K, m)``, ``K ≥ 1``
            (``waypoints`` only; ``None`` otherwise). For an approach they are listed from
            ``q_start`` towards the singularity.
    """

    kind: PathKind
    waypoints: np.ndarray | None = None

    @classmethod
    def parse(cls, value: object, robot: Robot) -> PathSpec:
        """``"line"``, ``"free"``, ``{"waypoints": [[…], …]}`` or a PathSpec, checked."""
        m = robot.n_task
        allowed = "line, free or {waypoints: [[…], …]}"
        if isinstance(value, PathSpec):
            value = value.kind.value if value.waypoints is None else {"waypoints": value.waypoints}
        if isinstance(value, str):
            if value == PathKind.WAYPOINTS:
                raise InvalidInput(f"path: 'waypoints' needs the points; allowed: path: {{waypoints: "
                                   f"[[…], …]}} with lists of {m} numbers ({task_words(robot)})", field="path")
            kind = PathKind.parse(value, "path", "path kind")
            return cls(kind)
        if not isinstance(value, Mapping) or set(value) != {"waypoints"}:
            raise InvalidInput(f"path: must be a path kind or {{waypoints: …}}, got {short_repr(value)}; "
                               f"allowed: {allowed}", field="path")
        points = value["waypoints"]
        if isinstance(points, np.ndarray):
            points = list(points)
        if not isinstance(points, (list, tuple)) or not points:
            raise InvalidInput(f"path.waypoints: must be a non-empty list of task points, got "
                               f"{short_repr(points)}; allowed: K ≥ 1 lists of {m} numbers ({task_words(robot)})",
                               field="path.waypoints")
        rows = [as_vector(p, m, f"path.waypoints[{k}]", allowed=f"{m} finite numbers ({task_words(robot)})")
                for k, p in enumerate(points)]
        waypoints = np.stack(rows)
        waypoints.setflags(write=False)
        return cls(PathKind.WAYPOINTS, waypoints)

    def to_value(self) -> object:
        """As a problem file writes it."""
        if self.kind is PathKind.WAYPOINTS:
            return {"waypoints": self.waypoints.tolist()}
        return self.kind.value
