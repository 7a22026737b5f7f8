"""A pydantic validation error of a problem, as the one line a person reads: the field path,
the value, what is wrong and what is allowed (with the closest word to a misspelt one)."""

from __future__ import annotations

import re
from collections.abc import Mapping

from pydantic import ValidationError

from ..errors import did_you_mean
from ..util.arrays import short_repr
from .schema import POSE_KEYS, SECTIONS, TASK_MODELS, field_help, problem_keys

__all__ = ["validation_message", "one_line"]


def one_line(text: object) -> str:
    """``text`` with every run of white space (line breaks too) as one space."""
    return " ".join(str(text).split())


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


def _for_the_goal_given(errors: list, data: Mapping) -> list:
    """The errors of the goal form the problem wrote: a goal mapping with ``escape`` is an
    escape, any other mapping a pose (so ``frame: tcp`` is reported as the frame's value,
    not as the escape form's "unknown key 'position'")."""
    goal = data.get("goal") if isinstance(data, Mapping) else None
    if not isinstance(goal, Mapping):
        return errors
    wrong = "PoseGoalModel" if "escape" in goal else "EscapeGoalModel"
    kept = [e for e in errors if wrong not in e["loc"] and not (len(e["loc"]) > 1 and e["loc"][0] == "goal"
                                                                and str(e["loc"][1]).startswith("list["))]
    return kept or errors


def validation_message(error: ValidationError, data: Mapping) -> tuple[str, str]:
    """The first thing wrong as ``(field, one line)``."""
    def rank(e: dict) -> tuple[int, int]:  # unknown keys and missing fields first, then the deepest
        first = _PRIORITY.index(e["type"]) if e["type"] in _PRIORITY else len(_PRIORITY)
        return first, -len(_walk(data, tuple(e["loc"]))[0])

    e = min(_for_the_goal_given(error.errors(), data), key=rank)
    kind, loc = e["type"], tuple(e["loc"])
    tasks = ", ".join(TASK_MODELS)
    if kind == "union_tag_not_found":
        return "task", "task: is required; allowed: " + tasks
    if kind == "union_tag_invalid":
        task = data.get("task")
        return "task", f"task: unknown task {short_repr(task)}{did_you_mean(str(task), TASK_MODELS)}; allowed: {tasks}"
    task = str(data.get("task"))
    if kind == "extra_forbidden":
        path, _, _ = _walk(data, loc[:-1])
        key = loc[-1]
        section = _dotted(path)
        if not section:
            users = [t for t, model in TASK_MODELS.items() if key in model.model_fields]
            if users:
                return "", (f"{key} is only used by task{'s' if len(users) > 1 else ''} {' and '.join(users)} "
                            f"(this problem's task is {task})")
            keys = problem_keys()
        elif _generic(path) == "goal":  # a goal mapping: an escape or a pose
            keys = ("escape", *POSE_KEYS)
        else:
            keys = tuple(SECTIONS[_generic(path)].model_fields)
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
    if generic in SECTIONS and generic not in ("path", "goal"):
        allowed = f"a mapping with keys {', '.join(SECTIONS[generic].model_fields)}"
    return field, f"{field}: must be {expects}, got {short_repr(value)}; allowed: {allowed}"
