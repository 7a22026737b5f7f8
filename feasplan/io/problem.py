"""One problem mapping onto its request: validated by the schema (:mod:`.schema`), then mapped.

A problem file holds one problem (a mapping) or a list of them under ``problems:``
(:mod:`feasplan.io.loader` reads files and folders).

The schema checks the *shape* of a problem (which keys, of which types, which words). The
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

import numpy as np
from pydantic import ValidationError

from ..errors import FeasplanError, InvalidFormula, InvalidInput, InvalidProblem
from ..request.base import Request
from ..request.goals import EscapeGoal, GoalChart
from ..request.pose_goals import PoseGoal
from ..request.settings import Gains, VerifySettings, limits_from
from ..request.tasks import ApproachRequest, ExitRequest, TrackRequest
from ..robots.catalog import make_robot
from ..robots.robot import Robot
from ..robots.spec import parse_robot_spec
from ..trajectory.reference import formula_trajectory
from ..util.arrays import short_repr
from .messages import one_line, validation_message
from .schema import (
    PROBLEM,
    ApproachProblem,
    EscapeGoalModel,
    ExitProblem,
    PoseGoalModel,
    PositionLimitsModel,
    TrackProblem,
    problem_keys,
    usable_name,
)

__all__ = ["problem_from_mapping"]


_MAX_SPEC_NODES = 10_000


# -- from validation errors to one line ---------------------------------------------------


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
        goal = model.goal  # the validated model becomes its typed goal: no second parse of the mapping
        if isinstance(goal, EscapeGoalModel):
            goal = EscapeGoal.from_model(goal.escape)
        elif isinstance(goal, PoseGoalModel):
            goal = PoseGoal.from_model(goal, angle_scale=deg)
        # chart goals in a file are written in the chart centred at q_singular
        return ExitRequest(goal=goal, goal_chart=GoalChart.Q_SINGULAR, path=path,
                           max_self_motion_travel=_scaled(model.self_motion.max_joint_travel, deg), **common)
    return ApproachRequest(q_start=_configuration(model.q_start, "q_start", deg), path=path,
                           max_self_motion_travel=_scaled(model.self_motion.max_joint_travel, deg), **common)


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
        model = PROBLEM.validate_python(clean)
    except ValidationError as exc:
        field, text = validation_message(exc, clean)
        raise fail(field, text) from None
    try:
        request = _request(model, base_dir, model.name or label)
    except InvalidFormula as exc:
        raise fail(exc.field, exc.short or str(exc).splitlines()[0]) from None
    except InvalidInput as exc:
        raise fail(exc.field, str(exc)) from None
    return request, model.expect
