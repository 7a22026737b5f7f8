"""Problem files: the schema of one problem (a pydantic model) and its mapping onto a request.

A problem file holds one problem (a mapping) or a list of them under ``problems:``
(:mod:`feasplan.io.loader` reads files and folders). The model below is the one place the
file format is written down: its keys, their types, the task each belongs to, the
defaults and one line of help each. ``feasplan schema`` prints it as JSON Schema, which
editors use for completion and checking while typing (see the README).

The model checks the *shape* of a problem (which keys, of which types, which words). The
*values* — lengths against the robot, signs, ranges, that ``q_singular`` is singular, that
a trajectory starts at the singular pose — are checked once, by the request constructors
(:mod:`feasplan.request.tasks`), for problem files and Python callers alike.

Every rejection is one line naming the problem and its file, the field path, the value and
what is allowed::

    problem 'exit-a' (problems/a.yaml#2): limits.joint_velocity: entry 1 is not positive,
    got [-1, 2]; allowed: 2 positive finite numbers (q1, q2) [rad/s]

Semantics worth knowing: a key whose value is ``null`` counts as not given; relative URDF
paths are resolved against the problem file's folder; the robot is always centred at
``q_singular`` (6-DOF goals and trajectories are written in the orientation chart centred
at the singular pose).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    TypeAdapter,
    ValidationError,
    field_validator,
)

from ..errors import FeasplanError, InvalidFormula, InvalidInput, InvalidProblem, did_you_mean
from ..request.tasks import (
    DEFAULT_GAIN_C,
    DEFAULT_GAIN_K,
    DEFAULT_GAIN_T,
    DEFAULT_TOLERANCE,
    SERVO_CONDITION_NUMBER,
    ApproachRequest,
    ExitRequest,
    Gains,
    Request,
    TrackRequest,
    VerifySettings,
    limits_from,
)
from ..robots.catalog import make_robot
from ..robots.robot import Robot
from ..robots.spec import parse_robot_spec
from ..trajectory.paths import formula_trajectory
from ..util.arrays import short_repr

__all__ = ["TrackProblem", "ExitProblem", "ApproachProblem", "ProblemModel", "ProblemFile",
           "EXPECTATIONS", "problem_from_mapping", "json_schema", "field_help", "problem_keys",
           "one_line"]

EXPECTATIONS = ("ok", "infeasible", "failed")
"""``expect`` values: the outcome a problem is shipped to show (default ``ok``)."""

Number = Annotated[Union[StrictInt, StrictFloat], Field(description="a number")]
Vector = list[Number]
Formula = Annotated[StrictStr, Field(description="a constant formula, e.g. '-pi/4'")]
Configuration = Union[list[Union[Number, Formula]], StrictStr]

_NAME_RE = re.compile(r"^[^\x00-\x1f\x7f/\\]{1,100}$")
_MAX_SPEC_NODES = 10_000


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PositionLimitsModel(_Section):
    """``limits.joint_position:`` — joint position bounds."""

    lower: Number | Vector | None = Field(None, description="n numbers or one for all [rad] (default: the "
                                                            "robot's)")
    upper: Number | Vector | None = Field(None, description="n numbers or one for all [rad] (default: the "
                                                            "robot's)")


class LimitsModel(_Section):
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


class GainsModel(_Section):
    """``verify.gains:`` — the Section 5 gains."""

    k: Number | Vector = Field(DEFAULT_GAIN_K, description=f"gain(s) k_i ≥ 0 [1/s]: one number or n "
                                                           f"numbers (default {DEFAULT_GAIN_K:g})")
    c: Number = Field(DEFAULT_GAIN_C, description=f"slope of k_n(t) = c·t ≥ 0 [1/s²] (default "
                                                  f"{DEFAULT_GAIN_C:g})")
    T: Number = Field(DEFAULT_GAIN_T, description=f"time at which k_n stops growing [s], > 0 (default "
                                                  f"{DEFAULT_GAIN_T:g})")


class VerifyModel(_Section):
    """``verify:`` — how the plan is checked in simulation."""

    controller: Literal["open_loop", "closed_loop"] = Field("open_loop", description="open_loop | "
                                                            "closed_loop (default open_loop)")
    initial_error: Vector | None = Field(None, description="joint offset added to the start [rad] "
                                                           "(n numbers)")
    gains: GainsModel | None = Field(None, description="closed_loop only: {k, c, T}")
    tolerance: Number = Field(DEFAULT_TOLERANCE, description=f"task error tolerance relative to the path "
                                                             f"size, > 0 (default {DEFAULT_TOLERANCE:g})")


class TrajectoryModel(_Section):
    """``trajectory:`` — a track's prescribed ``ξ(t)``."""

    x: list[StrictStr | Number] = Field(description="one formula in t [s] per task coordinate, e.g. "
                                                    "['2 - t^2', '0']")
    duration: Number = Field(description="length of the trajectory [s], > 0")


class WaypointsModel(_Section):
    """``path: {waypoints: …}``."""

    waypoints: list[Vector] = Field(description="intermediate task points, K lists of m numbers")


Path = Union[Literal["line", "free"], WaypointsModel]


class _ProblemBase(_Section):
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


class EscapeModel(_Section):
    """``goal: {escape: …}`` — leave the singular region for ``κ ≤ condition_number``."""

    condition_number: Number = Field(SERVO_CONDITION_NUMBER, description="the largest condition number "
                                     "σ₁/σ_min of the geometric Jacobian at the end, > 1 (default "
                                     f"{SERVO_CONDITION_NUMBER:g}: MoveIt Servo's slow-down threshold)")
    direction: Vector | None = Field(None, description="task direction to move in (m numbers; default: "
                                                       "sign(a)·u_n, or u_n through the self-motion)")
    hold_orientation: StrictBool = Field(False, description="6-DOF: keep the tool orientation (default "
                                                            "false)")


class EscapeGoalModel(_Section):
    """``goal: {escape: {condition_number: 17}}``."""

    escape: EscapeModel = Field(description="leave the singular region by the fastest exact motion that ends "
                                            "at rest where κ ≤ condition_number")


class PoseGoalModel(_Section):
    """``goal: {position: …, rpy | quaternion | rotvec: …}`` — a pose as people write it."""

    position: Vector | None = Field(None, description="tip position [m] in the base frame (3 numbers); with "
                                                      "relative: the displacement (default: keep the start's)")
    rpy: Vector | None = Field(None, description="roll, pitch, yaw [rad] (R = Rz(y) Ry(p) Rx(r), URDF/ROS)")
    quaternion: Vector | None = Field(None, description="unit quaternion [w, x, y, z] (scalar first)")
    rotvec: Vector | None = Field(None, description="rotation vector [rx, ry, rz] = angle·axis [rad] "
                                                    "(Universal Robots)")
    relative: StrictBool = Field(False, description="relative to the start pose (default false: absolute, "
                                                    "in the base frame)")
    frame: Literal["base", "tool"] = Field("base", description="relative goals: base | tool (default base)")


class ExitProblem(_ProblemBase):
    """Leave the singular configuration (or a measured one near it) for a task-space goal."""

    task: Literal["exit"] = Field(description="track | exit | approach (required)")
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
    path: Path = Field("line", description="exit/approach: line | free | {waypoints: [[…], …]} "
                                           "(default line)")


ProblemModel = Annotated[Union[TrackProblem, ExitProblem, ApproachProblem], Field(discriminator="task")]
"""One problem: a track, an exit or an approach, told apart by ``task``."""

_PROBLEM = TypeAdapter(ProblemModel)
_TASK_MODELS = {"track": TrackProblem, "exit": ExitProblem, "approach": ApproachProblem}


class ProblemFile(BaseModel):
    """A file holding a list of problems."""

    model_config = ConfigDict(extra="forbid")
    problems: list[ProblemModel] = Field(min_length=1, description="the problems of this file")


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a problem file: one problem, or ``{problems: [...]}``."""
    one = _PROBLEM.json_schema(ref_template="#/$defs/{model}")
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
             "limits", "verify", "expect")
    known = {k for model in _TASK_MODELS.values() for k in model.model_fields}
    return tuple(k for k in order if k in known)


_SECTIONS: dict[str, type[BaseModel]] = {"limits": LimitsModel, "verify": VerifyModel,
                                         "limits.joint_position": PositionLimitsModel,
                                         "verify.gains": GainsModel, "trajectory": TrajectoryModel,
                                         "path": WaypointsModel, "goal": EscapeGoalModel,
                                         "goal.escape": EscapeModel}
_POSE_KEYS = tuple(PoseGoalModel.model_fields)


def field_help() -> dict[str, str]:
    """One line of help per field path (``"limits.joint_velocity"``), from the model."""
    out: dict[str, str] = {}
    for key in problem_keys():
        model = next(m for m in _TASK_MODELS.values() if key in m.model_fields)
        out[key] = model.model_fields[key].description or ""
        if key in _SECTIONS:
            for sub, info in _SECTIONS[key].model_fields.items():
                out[f"{key}.{sub}"] = info.description or ""
                if f"{key}.{sub}" in _SECTIONS:
                    for leaf, leaf_info in _SECTIONS[f"{key}.{sub}"].model_fields.items():
                        out[f"{key}.{sub}.{leaf}"] = leaf_info.description or ""
    for sub, info in PoseGoalModel.model_fields.items():  # the other mapping a goal may be
        out[f"goal.{sub}"] = info.description or ""
    return out


def usable_name(value: object) -> str | None:
    """``value`` if it is a usable problem name (also a file name), else ``None``."""
    if isinstance(value, str) and _NAME_RE.match(value) and value.strip() not in ("", ".", ".."):
        return value
    return None


def one_line(text: object) -> str:
    """``text`` with every run of white space (line breaks too) as one space."""
    return " ".join(str(text).split())


# -- from validation errors to one line ---------------------------------------------------

_EXPECTS = {
    "name": "a string", "robot": "a model name or a mapping", "q_singular": "a list of numbers or a name",
    "q_start": "a list of numbers or a name", "goal": "a list of numbers", "branch": "+1, -1 or null",
    "trajectory": "a mapping", "trajectory.x": "a list of formulas", "trajectory.duration": "a number",
    "trajectory.x[]": "a formula (a string) or a number", "limits": "a mapping", "verify": "a mapping",
    "verify.gains": "a mapping", "verify.gains.k": "a number or a list of numbers",
    "verify.gains.c": "a number", "verify.gains.T": "a number", "verify.tolerance": "a number",
    "path": "a path kind or a mapping", "path.waypoints": "a list of task points",
    "path.waypoints[]": "a list of numbers",
}
_NOUNS = {"task": "task", "verify.controller": "controller", "path": "path kind", "expect": "outcome"}
_VECTORS = {"q_singular", "q_start", "goal", "goal.escape.direction", "limits.joint_velocity",
            "limits.joint_acceleration", "limits.joint_jerk", "verify.initial_error", "verify.gains.k",
            "path.waypoints[]"}


def _walk(data: object, loc: tuple) -> tuple[list[str | int], object, object]:
    """Follow a pydantic error location through the data: ``(path, value, parent)``.

    Union-member tags in ``loc`` (``'exit'``, ``'list[union[int,float]]'``) are skipped: a
    step is taken only where the data has that key or index.
    """
    path: list[str | int] = []
    value, parent = data, None
    for step in loc:
        if isinstance(value, Mapping) and isinstance(step, str) and step in value:
            parent, value = value, value[step]
        elif isinstance(value, list) and isinstance(step, int) and 0 <= step < len(value):
            parent, value = value, value[step]
        else:
            continue
        path.append(step)
    return path, value, parent


def _dotted(path: list[str | int]) -> str:
    out = ""
    for step in path:
        out += f"[{step}]" if isinstance(step, int) else (f".{step}" if out else step)
    return out


def _generic(path: list[str | int]) -> str:
    return "".join("[]" if isinstance(s, int) else (f".{s}" if i else s) for i, s in enumerate(path))


_PRIORITY = ("union_tag_not_found", "union_tag_invalid", "extra_forbidden", "missing")


def _message(error: ValidationError, data: Mapping) -> tuple[str, str]:
    """The first thing wrong as ``(field, one line)``."""
    def rank(e: dict) -> tuple[int, int]:  # unknown keys and missing fields first, then the deepest
        first = _PRIORITY.index(e["type"]) if e["type"] in _PRIORITY else len(_PRIORITY)
        return first, -len(_walk(data, tuple(e["loc"]))[0])

    e = min(error.errors(), key=rank)
    kind, loc = e["type"], tuple(e["loc"])
    tasks = ", ".join(_TASK_MODELS)
    if kind == "union_tag_not_found":
        return "task", "task: is required; allowed: " + tasks
    if kind == "union_tag_invalid":
        task = data.get("task")
        return "task", f"task: unknown task {short_repr(task)}{did_you_mean(str(task), _TASK_MODELS)}; allowed: {tasks}"
    task = str(data.get("task"))
    if kind == "extra_forbidden":
        path, _, _ = _walk(data, loc[:-1])
        key = loc[-1]
        section = _dotted(path)
        if not section:
            users = [t for t, model in _TASK_MODELS.items() if key in model.model_fields]
            if users:
                return "", (f"{key} is only used by task{'s' if len(users) > 1 else ''} {' and '.join(users)} "
                            f"(this problem's task is {task})")
            keys = problem_keys()
        elif _generic(path) == "goal":  # a goal mapping: an escape or a pose
            keys = ("escape", *_POSE_KEYS)
        else:
            keys = tuple(_SECTIONS[_generic(path)].model_fields)
        where = f"{section}: " if section else ""
        return section, (f"{where}unknown key {short_repr(key)}{did_you_mean(str(key), keys)}; allowed: "
                         f"{', '.join(keys)}")
    path, value, parent = _walk(data, loc)
    known = field_help()

    def help_of(generic: str) -> str:  # "path.waypoints[]" has the help of "path.waypoints"
        while generic and generic not in known:
            generic = generic[:-2] if generic.endswith("[]") else ""
        return known.get(generic, "")

    if kind == "missing":
        path.append(loc[-1])
        field = _dotted(path)
        where = f" for task {task}" if len(path) == 1 else ""
        return field, f"{field}: is required{where}; allowed: {help_of(_generic(path))}"
    field, generic = _dotted(path), _generic(path)
    if kind == "literal_error" and isinstance(value, str):
        if generic == "path" and value == "waypoints":
            return field, "path: 'waypoints' needs the points; allowed: path: {waypoints: [[…], …]}"
        words = re.findall(r"'([^']*)'", e.get("ctx", {}).get("expected", ""))
        noun = _NOUNS.get(generic, "value")
        return field, (f"{field}: unknown {noun} {short_repr(value)}{did_you_mean(str(value), words)}; "
                       f"allowed: {' | '.join(words)}" + (" or {waypoints: [[…], …]}" if generic == "path" else ""))
    if kind == "value_error":
        reason = e["msg"].removeprefix("Value error, ")
        return field, f"{field}: {reason}, got {short_repr(value)}; allowed: {help_of(generic)}"
    if path and isinstance(path[-1], int) and _generic(path[:-1]) in _VECTORS:
        container = _dotted(path[:-1])
        return container, (f"{container}: entry {path[-1] + 1} is not a number, got {short_repr(parent)}; "
                           f"allowed: {help_of(_generic(path[:-1]))}")
    expects = _EXPECTS.get(generic) or ("a list of numbers" if generic in _VECTORS else "of another type")
    allowed = help_of(generic)
    if generic in _SECTIONS and generic not in ("path", "goal"):
        allowed = f"a mapping with keys {', '.join(_SECTIONS[generic].model_fields)}"
    return field, f"{field}: must be {expects}, got {short_repr(value)}; allowed: {allowed}"


# -- onto the request ---------------------------------------------------------------------------

def _drop_nulls(data: object) -> object:
    """Mappings without their ``null`` entries (a ``null`` counts as not given), recursively."""
    if isinstance(data, Mapping):
        return {k: _drop_nulls(v) for k, v in data.items() if v is not None}
    return data


def _plain_copy(value: object, budget: list[int]) -> object:
    """A copy of plain YAML data (mappings become dicts); ``TypeError`` for anything else."""
    budget[0] -= 1
    if budget[0] < 0:
        raise TypeError(f"more than {_MAX_SPEC_NODES} values")
    if value is None or isinstance(value, (str, bool, int, float)):
        return value
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise TypeError(f"key {k!r} is not a string")
            out[k] = _plain_copy(v, budget)
        return out
    if isinstance(value, (list, tuple)):
        return [_plain_copy(v, budget) for v in value]
    raise TypeError(f"{type(value).__name__} value {short_repr(value, 40)}")


def _robot(spec: object, base_dir: str) -> Robot:
    """The robot of a spec, a relative URDF path resolved against ``base_dir``."""
    allowed = "a model name, 'name:key=value,…' or a mapping {model: name, param: value, …}"
    try:
        given = _plain_copy(spec, [_MAX_SPEC_NODES])
    except TypeError as exc:
        raise InvalidInput(f"robot: must be plain YAML data ({exc}); allowed: {allowed}", field="robot") from None
    try:
        if isinstance(given, str):
            model, params = parse_robot_spec(given)
            if isinstance(params.get("urdf"), str):
                given = {"model": model, **params}
        if isinstance(given, dict):
            urdf = given.get("urdf")
            if isinstance(urdf, str) and urdf and not os.path.isabs(os.path.expanduser(urdf)):
                given = {**given, "urdf": os.path.normpath(os.path.join(base_dir, urdf))}
        return make_robot(given)
    except (FeasplanError, OSError, ValueError) as exc:
        text = one_line(getattr(exc, "short", None) or str(exc).splitlines()[0])
        text = re.sub(r"^robot (\S+): ", r"\1: ", text)  # "robot planar2r: …" → "planar2r: …"
        raise InvalidInput(f"robot: {text}", field="robot") from None


def _constant(text: str, field: str) -> float:
    """A constant formula (``"-pi/4"``) as a number."""
    import casadi as ca

    from ..trajectory.formula import parse_formula

    symbol = ca.SX.sym("t")
    try:
        expr = parse_formula(text, "t", symbol)
    except InvalidFormula as exc:
        raise InvalidInput(f"{field}: {exc.short or str(exc).splitlines()[0]}", field=field) from None
    if ca.depends_on(expr, symbol):
        raise InvalidInput(f"{field}: {text!r} depends on t; allowed: a constant formula, e.g. '-pi/4'",
                           field=field)
    return float(ca.Function("c", [symbol], [expr])(0.0))


def _configuration(value: object, field: str, scale: float) -> object:
    """A configuration from a problem: a name, or numbers and constant formulas (× ``scale``)."""
    if isinstance(value, str) or (scale == 1.0 and not any(isinstance(v, str) for v in value)):
        return value
    return [scale * (_constant(v, f"{field}[{i + 1}]") if isinstance(v, str) else float(v))
            for i, v in enumerate(value)]


def _scaled(value: object, scale: float) -> object:
    """A number or a list of numbers, × ``scale`` (``None`` stays)."""
    if value is None or scale == 1.0:
        return value
    return scale * float(value) if not isinstance(value, list) else [scale * float(v) for v in value]


def _request(model: TrackProblem | ExitProblem | ApproachProblem, base_dir: str, name: str) -> Request:
    robot = _robot(model.robot, base_dir)
    deg = np.pi / 180.0 if model.unit == "deg" else 1.0
    lim = model.limits
    position = lim.joint_position or PositionLimitsModel()
    limits = limits_from(robot, _scaled(lim.joint_velocity, deg), _scaled(lim.joint_acceleration, deg),
                         _scaled(lim.joint_jerk, deg), robot_velocity=not isinstance(model, TrackProblem),
                         position_lower=_scaled(position.lower, deg), position_upper=_scaled(position.upper, deg))
    v = model.verify
    gains = None if v.gains is None else Gains(v.gains.k, v.gains.c, v.gains.T)
    q_singular = _configuration(model.q_singular, "q_singular", deg)
    common = dict(robot=robot, q_singular=q_singular, limits=limits, branch=model.branch, name=name,
                  verify=VerifySettings(v.controller, _scaled(v.initial_error, deg), gains, v.tolerance))
    if isinstance(model, TrackProblem):
        trajectory = formula_trajectory(model.trajectory.x, model.trajectory.duration)
        return TrackRequest(trajectory=trajectory, **common)
    path = model.path if isinstance(model.path, str) else {"waypoints": model.path.waypoints}
    if isinstance(model, ExitProblem):
        goal = model.goal
        if isinstance(goal, EscapeGoalModel):
            goal = {"escape": goal.escape.model_dump()}
        elif isinstance(goal, PoseGoalModel):
            goal = goal.model_dump(exclude_none=True)
            for key in ("rpy", "rotvec"):
                if key in goal:
                    goal[key] = _scaled(goal[key], deg)
        # chart goals in a file are written in the chart centred at q_singular
        common["robot"] = robot.centred_at(robot.configuration(q_singular, "q_singular"))
        return ExitRequest(goal=goal, path=path, **common)
    return ApproachRequest(q_start=_configuration(model.q_start, "q_start", deg), path=path, **common)


def problem_from_mapping(data: object, *, name: str, source: str,
                         base_dir: str = ".") -> tuple[Request, str]:
    """Validate one problem mapping and build its request.

    Args:
        data: the problem, e.g. one item of a file's ``problems:`` list.
        name: the name used when ``data`` has no ``name:`` (the file stem in files).
        source: where the mapping came from, for messages (``"file.yaml"`` or ``"file.yaml#3"``).
        base_dir: the folder relative URDF paths are resolved against (the file's folder).

    Returns:
        ``(request, expect)``: the request (named) and the outcome the problem expects.

    Raises:
        InvalidProblem: the first thing wrong, in one line naming the problem, the field
            path, the value and what is allowed (also as ``err.problem_name``, ``err.source``
            and ``err.field``).
    """
    label = usable_name(data.get("name")) if isinstance(data, Mapping) else None
    label = label or str(name)

    def fail(field: str | None, text: str) -> InvalidProblem:
        err = InvalidProblem(one_line(f"problem {label!r} ({source}): {text}"), field=field)
        err.problem_name, err.source = label, source  # type: ignore[attr-defined]
        return err

    if not isinstance(data, Mapping):
        raise fail("", f"a problem must be a mapping, got {short_repr(data)}; allowed: a mapping with keys "
                       f"{', '.join(problem_keys())}")
    clean = _drop_nulls(data)
    try:
        model = _PROBLEM.validate_python(clean)
    except ValidationError as exc:
        field, text = _message(exc, clean)
        raise fail(field, text) from None
    try:
        request = _request(model, base_dir, model.name or label)
    except InvalidFormula as exc:
        raise fail(exc.field, exc.short or str(exc).splitlines()[0]) from None
    except InvalidInput as exc:
        raise fail(exc.field, str(exc)) from None
    return request, model.expect
