"""The schema of a problem file: one pydantic model per section, one per task.

The sections a Python caller may also pass as mappings (gains, waypoints, escape and
pose goals) are defined once in :mod:`feasplan.request.sections` and used here. The models
are the one place the file format is written down: its keys, their types, the
task each belongs to, the defaults and one line of help each. ``feasplan schema`` prints
them as JSON Schema (:func:`json_schema`), which editors use for completion and checking
while typing (see the README). They check the *shape* of a problem (which keys, of which
types, which words); the values are checked by the request constructors
(:mod:`feasplan.request`).
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictStr,
    TypeAdapter,
    field_validator,
)

from ..request.defaults import DEFAULT_TOLERANCE
from ..request.sections import (
    EscapeGoalModel,
    EscapeModel,
    GainsModel,
    Number,
    PoseGoalModel,
    Section,
    Vector,
    WaypointsModel,
)

__all__ = ["TrackProblem", "ExitProblem", "ApproachProblem", "ProblemModel", "ProblemFile", "PROBLEM", "TASK_MODELS",
           "SECTIONS", "POSE_KEYS", "EXPECTATIONS", "json_schema", "field_help", "problem_keys", "usable_name"]


EXPECTATIONS = ("ok", "infeasible", "failed")
"""``expect`` values: the outcome a problem is shipped to show (default ``ok``)."""


Formula = Annotated[StrictStr, Field(description="a constant formula, e.g. '-pi/4'")]


Configuration = Union[list[Union[Number, Formula]], StrictStr]


_NAME_RE = re.compile(r"^[^\x00-\x1f\x7f/\\]{1,100}$")


class PositionLimitsModel(Section):
    """``limits.joint_position:`` — joint position bounds."""

    lower: Number | Vector | None = Field(None, description="n numbers or one for all [rad] (default: the "
                                                            "robot's)")
    upper: Number | Vector | None = Field(None, description="n numbers or one for all [rad] (default: the "
                                                            "robot's)")


class LimitsModel(Section):
    """``limits:`` — symmetric joint limits, one number per joint, or one number for all."""

    joint_velocity: Number | Vector | None = Field(None, description="n positive numbers or one for all "
                                                   "[rad/s] (default for exit/approach: the robot's — a URDF's "
                                                   "<limit velocity>, a catalog model's)")
    joint_acceleration: Number | Vector | None = Field(None, description="n positive numbers or one for all "
                                                       "[rad/s²] (default: the robot's)")
    joint_jerk: Number | Vector | None = Field(None, description="n positive numbers or one for all [rad/s³] "
                                               "(default: none; selects the jerk-limited timing)")
    joint_position: PositionLimitsModel | None = Field(None, description="{lower, upper} [rad] (default: the "
                                                                         "robot's)")


class VerifyModel(Section):
    """``verify:`` — how the plan is checked in simulation."""

    controller: Literal["open_loop", "closed_loop"] = Field("open_loop", description="open_loop | "
                                                            "closed_loop (default open_loop)")
    initial_error: Vector | None = Field(None, description="joint offset added to the start [rad] "
                                                           "(n numbers)")
    gains: GainsModel | None = Field(None, description="closed_loop only: {k, c, T}")
    tolerance: Number = Field(DEFAULT_TOLERANCE, description=f"task error tolerance relative to the path "
                                                             f"size, > 0 (default {DEFAULT_TOLERANCE:g})")


class SelfMotionModel(Section):
    """``self_motion:`` — bounds on a plan through the self-motion (``a = 0``, docs/method.md §7)."""

    max_joint_travel: Number | None = Field(None, description="exit/approach: the most any joint may swing "
                                                              "during the self-motion [rad] (default: no "
                                                              "bound)")


class TrajectoryModel(Section):
    """``trajectory:`` — a track's prescribed ``ξ(t)``."""

    x: list[StrictStr | Number] = Field(description="one formula in t [s] per task coordinate, e.g. "
                                                    "['2 - t^2', '0']")
    duration: Number = Field(description="length of the trajectory [s], > 0")


Path = Union[Literal["line", "free"], WaypointsModel]


class _ProblemBase(Section):
    name: StrictStr | None = Field(None, description="unique name in a batch (default: the file stem, "
                                                     "with -1, -2… in lists)")
    robot: StrictStr | dict[str, Any] = Field(description="robot spec: a model name, 'name:k=v,…' or "
                                                          "{model: name, param: value…}; {urdf: FILE, …} "
                                                          "for a URDF (relative to the problem file)")
    q_singular: Configuration = Field(description="the singular configuration [rad] (n numbers or a "
                                                  "named configuration): start of track/exit, end of "
                                                  "approach; an exit may start at a measured "
                                                  "configuration near a singularity, or a regular one")
    branch: Number | None = Field(None, description="+1 | -1 | null: the root of eq. 7 to leave/arrive "
                                                    "on (default: the planner picks)")
    unit: Literal["rad", "deg"] = Field("rad", description="rad | deg: the unit of every joint angle and "
                                        "joint limit of this problem (q_singular, q_start, limits [unit/s…], "
                                        "verify.initial_error) and of rpy/rotvec goals (default rad)")
    limits: LimitsModel = Field(default_factory=LimitsModel, description="joint limits")
    verify: VerifyModel = Field(default_factory=VerifyModel, description="how the plan is checked in "
                                                                         "simulation")
    expect: Literal["ok", "infeasible", "failed"] = Field("ok", description="ok | infeasible | failed: the "
                                                          "outcome this problem is meant to show "
                                                          "(default ok); the exit code counts outcomes "
                                                          "that differ")

    @field_validator("name")
    @classmethod
    def _usable_name(cls, value: str | None) -> str | None:
        if value is not None and usable_name(value) is None:
            raise ValueError("must be a non-empty string of at most 100 characters without control "
                             "characters, '/' or '\\'")
        return value


class TrackProblem(_ProblemBase):
    """Follow a prescribed trajectory ``ξ(t)`` from the singular configuration."""

    task: Literal["track"] = Field(description="track | exit | approach (required)")
    trajectory: TrajectoryModel = Field(description="track only: the prescribed task-space trajectory")


class ExitProblem(_ProblemBase):
    """Leave the singular configuration (or a measured one near it) for a task-space goal."""

    task: Literal["exit"] = Field(description="track | exit | approach (required)")
    self_motion: SelfMotionModel = Field(default_factory=SelfMotionModel, description="exit only: bounds on "
                                         "a plan through the self-motion ({max_joint_travel: rad})")
    goal: Vector | EscapeGoalModel | PoseGoalModel = Field(
        description="exit only: a pose {position: [x, y, z], rpy | quaternion | rotvec: […], relative, frame}, "
                    "the task coordinates (m numbers; 6-DOF orientation in the chart centred at q_singular), "
                    "or {escape: {condition_number: 17}}")
    path: Path = Field("line", description="exit/approach: line | free | {waypoints: [[…], …]} "
                                           "(default line)")


class ApproachProblem(_ProblemBase):
    """Arrive at the singular configuration from a regular one."""

    task: Literal["approach"] = Field(description="track | exit | approach (required)")
    q_start: Configuration = Field(description="approach only: the regular start configuration (n "
                                               "numbers or a name)")
    self_motion: SelfMotionModel = Field(default_factory=SelfMotionModel, description="approach only: bounds "
                                         "on a plan through the self-motion ({max_joint_travel: rad})")
    path: Path = Field("line", description="exit/approach: line | free | {waypoints: [[…], …]} "
                                           "(default line)")


ProblemModel = Annotated[Union[TrackProblem, ExitProblem, ApproachProblem], Field(discriminator="task")]
"""One problem: a track, an exit or an approach, told apart by ``task``."""


PROBLEM = TypeAdapter(ProblemModel)


TASK_MODELS = {"track": TrackProblem, "exit": ExitProblem, "approach": ApproachProblem}


class ProblemFile(BaseModel):
    """A file holding a list of problems."""

    model_config = ConfigDict(extra="forbid")
    problems: list[ProblemModel] = Field(min_length=1, description="the problems of this file")


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a problem file: one problem, or ``{problems: [...]}``."""
    one = PROBLEM.json_schema(ref_template="#/$defs/{model}")
    many = ProblemFile.model_json_schema(ref_template="#/$defs/{model}")
    defs = {**one.pop("$defs", {}), **many.pop("$defs", {})}
    many["title"] = "ProblemFile"
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "feasplan problem file",
            "description": "One feasplan problem (track, exit or approach) or a list under problems:.",
            "anyOf": [one, many], "$defs": defs}


def problem_keys() -> tuple[str, ...]:
    """Every key a problem may have, in the order of the README."""
    order = ("name", "robot", "task", "unit", "q_singular", "trajectory", "goal", "path", "q_start", "branch",
             "limits", "self_motion", "verify", "expect")
    known = {k for model in TASK_MODELS.values() for k in model.model_fields}
    return tuple(k for k in order if k in known)


SECTIONS: dict[str, type[BaseModel]] = {"limits": LimitsModel, "verify": VerifyModel,
                                         "limits.joint_position": PositionLimitsModel,
                                         "verify.gains": GainsModel, "trajectory": TrajectoryModel,
                                         "path": WaypointsModel, "goal": EscapeGoalModel,
                                         "goal.escape": EscapeModel, "self_motion": SelfMotionModel}


POSE_KEYS = tuple(PoseGoalModel.model_fields)


def field_help() -> dict[str, str]:
    """One line of help per field path (``"limits.joint_velocity"``), from the model."""
    out: dict[str, str] = {}
    for key in problem_keys():
        model = next(m for m in TASK_MODELS.values() if key in m.model_fields)
        out[key] = model.model_fields[key].description or ""
        if key in SECTIONS:
            for sub, info in SECTIONS[key].model_fields.items():
                out[f"{key}.{sub}"] = info.description or ""
                if f"{key}.{sub}" in SECTIONS:
                    for leaf, leaf_info in SECTIONS[f"{key}.{sub}"].model_fields.items():
                        out[f"{key}.{sub}.{leaf}"] = leaf_info.description or ""
    for sub, info in PoseGoalModel.model_fields.items():  # the other mapping a goal may be
        out[f"goal.{sub}"] = info.description or ""
    return out


def usable_name(value: object) -> str | None:
    """``value`` if it is a usable problem name (also a file name), else ``None``."""
    if isinstance(value, str) and _NAME_RE.match(value) and value.strip() not in ("", ".", ".."):
        return value
    return None
