"""Planning problems: the YAML schema, its validation and the loader.

A problem file holds one problem (a mapping) or a list of them under the one top-level
key ``problems:``; a folder stands for all its ``*.yaml`` and ``*.yml`` files, sorted by
name. One problem::

    name: paper-section6            # unique in a batch (default: the file stem; -1, -2, …
                                    # by 1-based index for unnamed items of a list)
    robot: {model: planar2r, l1: 1.0, l2: 1.0}  # or planar2r, or "planar2r:l1=1,l2=0.6"
    task: track                     # track | exit | approach (required)
    q_singular: [0.0, 0.0]          # the singular configuration [rad], or a named one
    trajectory:                     # track only (required there)
      x: ["2 - t^2", "0"]           # one formula in t [s] per task coordinate (or numbers)
      duration: 1.0                 # [s], > 0
    goal: [1.2, 0.6]                # exit only (required there): task-space goal
    path: line                      # exit/approach: line | free | {waypoints: [[...], ...]}
    q_start: [0.4, 1.2]             # approach only (required there): a regular start
    branch: 1                       # +1 | -1 | null (default null: the planner picks)
    limits:
      joint_velocity: [2.0, 2.0]    # [rad/s] (required for exit/approach)
      joint_acceleration: [20, 20]  # [rad/s²] (default: the robot's)
      joint_jerk: [200, 200]        # [rad/s³] (default: none)
    verify:
      controller: open_loop         # open_loop | closed_loop (default open_loop)
      initial_error: [0.0, 1.0e-3]  # joint offset added to the start [rad] (default none)
      gains: {k: [10, 10], c: 50, T: 0.2}  # closed_loop only; k one number or n numbers
      tolerance: 1.0e-6             # > 0, relative to the path size (default 1e-6)
    expect: ok                      # ok | infeasible | failed: the outcome it is meant to show

Semantics worth knowing:

- ``q_singular`` is where a *track* and an *exit* start and where an *approach* ends. It
  must be singular (rank below ``n`` by :func:`feasplan.analysis.analyze`); ``q_start`` of
  an approach must be regular. The problem's robot is always
  ``make_robot(spec).centred_at(q_singular)``, so for 6-DOF arms the orientation part of
  ``goal``, the waypoints and ``trajectory.x`` are coordinates of the chart centred at the
  singular pose (``f(q_singular)`` has orientation coordinates 0).
- A track trajectory must start at ``f(q_singular)`` and be finite, with its first two
  time derivatives, on ``[0, duration]``; formulas go through the whitelist parser
  :mod:`feasplan.formula` (never ``eval``).
- An exit goal must differ from ``f(q_singular)``. Waypoints are intermediate task points
  (shape ``(K, m)``, ``K ≥ 1``) between the start and the end of the path.
- A key whose value is ``null`` counts as not given. YAML is read with a safe loader
  (no tags beyond plain YAML are executed or even accepted) that also rejects duplicate
  keys and reads ``1e-6`` as a number (as YAML 1.2 does; PyYAML alone reads a string).
- Joint configurations must lie within the robot's joint position limits.

Errors. Every rejection is one line that names the problem and its file, the field path,
the bad value and what is allowed::

    problem 'exit-a' (problems/a.yaml#2): limits.joint_velocity: entry 1 is not positive,
    got [-1.0, 2.0]; allowed: 2 positive finite numbers (q1, q2) [rad/s]

(one line in reality). File-level errors start with the file instead:
``problems/a.yaml: malformed YAML at line 3, column 7: …``.

API: :func:`problem_from_mapping` validates one mapping (raises
:class:`~feasplan.errors.InvalidProblem`); :func:`load_problems` loads files and folders
and never raises for a bad problem (each is a :class:`LoadedProblem` with an ``error``).
The allowed keys are module constants (:data:`ALLOWED_KEYS`, :data:`FIELD_HELP`) for the
command-line help.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn

import numpy as np
import yaml

from ._arrays import fmt_vec
from .analysis import analyze
from .errors import FeasplanError, InvalidFormula, InvalidProblem, did_you_mean
from .formula import parse_formula
from .robots.catalog import make_robot, parse_robot_spec
from .robots.robot import JointLimits, Robot
from .trajectory import Trajectory, formula_trajectory

__all__ = [
    "TASKS", "PATH_KINDS", "CONTROLLERS", "BRANCHES", "FILE_KEYS", "PROBLEM_KEYS",
    "TRAJECTORY_KEYS", "PATH_KEYS", "LIMITS_KEYS", "VERIFY_KEYS", "GAINS_KEYS",
    "ALLOWED_KEYS", "TASK_FIELDS", "REQUIRED_FIELDS", "FIELD_HELP", "YAML_SUFFIXES",
    "DEFAULT_CONTROLLER", "DEFAULT_PATH", "DEFAULT_GAIN_K", "DEFAULT_GAIN_C",
    "DEFAULT_GAIN_T", "DEFAULT_TOLERANCE", "START_RTOL", "TRAJECTORY_CHECK_SAMPLES",
    "Limits", "VerifySettings", "Problem", "LoadedProblem",
    "problem_from_mapping", "load_problems",
]

# -- the schema --------------------------------------------------------------------------

TASKS = ("track", "exit", "approach")
"""The planning tasks: follow a prescribed trajectory from, leave, or reach the singularity."""

PATH_KINDS = ("line", "free", "waypoints")
"""``Problem.path_kind`` values (exit and approach)."""

CONTROLLERS = ("open_loop", "closed_loop")
"""``verify.controller`` values: Theorem 4.1's law, or the Section 5 law with gains."""

BRANCHES = (1, -1, None)
"""``branch`` values: the root ``z₊``/``z₋`` of eq. 7, or ``None`` (the planner picks)."""

EXPECTATIONS = ("ok", "infeasible", "failed")
"""``expect`` values: the outcome a problem is shipped to show (default ``ok``)."""

FILE_KEYS = ("problems",)
"""Top-level keys of a file holding a list of problems."""

PROBLEM_KEYS = ("name", "robot", "task", "q_singular", "trajectory", "goal", "path",
                "q_start", "branch", "limits", "verify", "expect")
"""Keys of one problem."""

TRAJECTORY_KEYS = ("x", "duration")
PATH_KEYS = ("waypoints",)
LIMITS_KEYS = ("joint_velocity", "joint_acceleration", "joint_jerk")
VERIFY_KEYS = ("controller", "initial_error", "gains", "tolerance")
GAINS_KEYS = ("k", "c", "T")

ALLOWED_KEYS: Mapping[str, tuple[str, ...]] = {
    "": PROBLEM_KEYS,
    "trajectory": TRAJECTORY_KEYS,
    "path": PATH_KEYS,
    "limits": LIMITS_KEYS,
    "verify": VERIFY_KEYS,
    "verify.gains": GAINS_KEYS,
}
"""The allowed keys by section (``""`` is the problem itself)."""

TASK_FIELDS: Mapping[str, tuple[str, ...]] = {
    "trajectory": ("track",),
    "goal": ("exit",),
    "path": ("exit", "approach"),
    "q_start": ("approach",),
}
"""Fields that only some tasks use; giving them to another task is an error."""

REQUIRED_FIELDS: Mapping[str, tuple[str, ...]] = {
    "track": ("task", "robot", "q_singular", "trajectory", "trajectory.x",
              "trajectory.duration"),
    "exit": ("task", "robot", "q_singular", "goal", "limits.joint_velocity"),
    "approach": ("task", "robot", "q_singular", "q_start", "limits.joint_velocity"),
}
"""The required fields by task."""

DEFAULT_CONTROLLER = "open_loop"
DEFAULT_PATH = "line"
DEFAULT_GAIN_K = 10.0
DEFAULT_GAIN_C = 50.0
DEFAULT_GAIN_T = 0.2
DEFAULT_TOLERANCE = 1e-6

START_RTOL = 1e-6
"""A track trajectory must start within ``START_RTOL·max(1, ‖f(q_singular)‖)`` of
``f(q_singular)``; an exit goal must be farther than that from it."""

TRAJECTORY_CHECK_SAMPLES = 201
"""Number of times in ``[0, duration]`` at which a track trajectory must be finite."""

FIELD_HELP: Mapping[str, str] = {
    "name": "unique name in a batch (default: the file stem, with -1, -2… in lists)",
    "robot": "robot spec: a model name, 'name:k=v,…' or {model: name, param: value…}; "
             "{urdf: FILE, …} for a URDF (relative to the problem file)",
    "task": "track | exit | approach (required)",
    "q_singular": "the singular configuration [rad] (n numbers or a named configuration): "
                  "start of track/exit, end of approach",
    "trajectory": "track only: the prescribed task-space trajectory",
    "trajectory.x": "one formula in t [s] per task coordinate, e.g. ['2 - t^2', '0']",
    "trajectory.duration": "length of the trajectory [s], > 0",
    "goal": "exit only: the task-space goal (m numbers)",
    "path": "exit/approach: line | free | {waypoints: [[…], …]} (default line)",
    "path.waypoints": "intermediate task points, K lists of m numbers",
    "q_start": "approach only: the regular start configuration (n numbers or a name)",
    "branch": "+1 | -1 | null: the root of eq. 7 to leave/arrive on (default: planner picks)",
    "expect": "ok | infeasible | failed: the outcome this problem is meant to show "
              "(default ok); the exit code counts outcomes that differ",
    "limits": "joint limits",
    "limits.joint_velocity": "n positive numbers [rad/s] (required for exit/approach)",
    "limits.joint_acceleration": "n positive numbers [rad/s²] (default: the robot's)",
    "limits.joint_jerk": "n positive numbers [rad/s³] (default: none)",
    "verify": "how the plan is checked in simulation",
    "verify.controller": "open_loop | closed_loop (default open_loop)",
    "verify.initial_error": "joint offset added to the start [rad] (n numbers)",
    "verify.gains": "closed_loop only: {k, c, T}",
    "verify.gains.k": f"gain(s) k_i ≥ 0 [1/s]: one number or n numbers "
                      f"(default {DEFAULT_GAIN_K:g})",
    "verify.gains.c": f"slope of k_n(t) = c·t ≥ 0 [1/s²] (default {DEFAULT_GAIN_C:g})",
    "verify.gains.T": f"time at which k_n stops growing [s], > 0 (default {DEFAULT_GAIN_T:g})",
    "verify.tolerance": f"task error tolerance relative to the path size, > 0 "
                        f"(default {DEFAULT_TOLERANCE:g})",
}
"""One line of help per field path (for ``feasplan … --help``)."""

YAML_SUFFIXES = (".yaml", ".yml")
"""File name endings picked up from a folder."""

_NAME_RE = re.compile(r"^[^\x00-\x1f\x7f/\\]{1,100}$")
_MAX_SPEC_NODES = 10_000


# -- the result types --------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Limits:
    """Joint limits of a problem (symmetric: ``|q̇_i| ≤ velocity_i`` and so on).

    Attributes:
        velocity: ``|q̇|`` bound, shape ``(n,)`` [rad/s]; ``None`` when not given (track).
        acceleration: ``|q̈|`` bound, shape ``(n,)`` [rad/s²]; the robot's default if not given.
        jerk: jerk bound, shape ``(n,)`` [rad/s³], or ``None``.
    """

    velocity: np.ndarray | None
    acceleration: np.ndarray
    jerk: np.ndarray | None

    def joint_limits(self, robot: Robot) -> JointLimits:
        """``robot.limits`` with these velocity, acceleration and jerk bounds applied
        (the robot's velocity limit is kept where ``velocity`` is ``None``)."""
        return robot.limits.replace(velocity=self.velocity, acceleration=self.acceleration,
                                    jerk=self.jerk)


@dataclass(frozen=True, eq=False)
class VerifySettings:
    """How a plan is verified in simulation.

    Attributes:
        controller: ``"open_loop"`` or ``"closed_loop"``.
        initial_error: joint offset added to the start, shape ``(n,)`` [rad], or ``None``.
        k: gains ``k_1 … k_n`` of the Section 5 law, shape ``(n,)`` [1/s] (defaults filled
            in for open loop too).
        c: slope of ``k_n(t) = c·t`` for ``t < T`` [1/s²].
        T: time after which ``k_n = c·T`` [s].
        tolerance: task error tolerance relative to the path size (> 0).
    """

    controller: str
    initial_error: np.ndarray | None
    k: np.ndarray
    c: float
    T: float
    tolerance: float


@dataclass(frozen=True, eq=False)
class Problem:
    """One validated planning problem (arrays are read-only).

    Attributes:
        name: unique name in its batch.
        source: where it came from: ``"file.yaml"`` or ``"file.yaml#3"`` (1-based index
            in the file's ``problems:`` list).
        task: one of :data:`TASKS`.
        robot: the robot, centred at ``q_singular`` (``make_robot(spec).centred_at(q)``).
        robot_spec: the spec as given (JSON-able), except that a relative URDF path is
            resolved against the problem file's folder (a string spec naming a URDF then
            becomes the equivalent mapping), so ``make_robot(robot_spec)`` works anywhere.
        q_singular: the singular configuration, shape ``(n,)`` [rad].
        trajectory: the track trajectory ``ξ(t)`` (track only), else ``None``.
        trajectory_formulas: its formulas, one str per task coordinate (track only).
        duration: its duration [s] (track only).
        goal: the exit goal, shape ``(m,)`` (exit only).
        path_kind: ``"line"``, ``"free"`` or ``"waypoints"`` (``"line"`` for track).
        waypoints: intermediate task points, shape ``(K, m)``, or ``None``.
        q_start: the regular start of an approach, shape ``(n,)`` [rad] (approach only).
        branch: ``1``, ``-1`` or ``None``.
        limits: the joint limits.
        verify: the verification settings.
        expect: the outcome the problem is meant to show (one of :data:`EXPECTATIONS`).
    """

    name: str
    source: str
    task: str
    robot: Robot
    robot_spec: object
    q_singular: np.ndarray
    trajectory: Trajectory | None
    trajectory_formulas: tuple[str, ...] | None
    duration: float | None
    goal: np.ndarray | None
    path_kind: str
    waypoints: np.ndarray | None
    q_start: np.ndarray | None
    branch: int | None
    limits: Limits
    verify: VerifySettings
    expect: str = "ok"

    def to_dict(self) -> dict[str, object]:
        """The problem as a JSON-ready mapping of the schema (defaults filled in).

        It is itself a valid problem: ``problem_from_mapping(p.to_dict(), …)`` rebuilds an
        equal problem (named configurations appear as their joint values).
        """
        out: dict[str, object] = {"name": self.name, "task": self.task,
                                  "robot": _plain_copy(self.robot_spec),
                                  "q_singular": _list(self.q_singular)}
        if self.task == "track":
            out["trajectory"] = {"x": list(self.trajectory_formulas or ()),
                                 "duration": self.duration}
        if self.task == "exit":
            out["goal"] = _list(self.goal)
        if self.task in TASK_FIELDS["path"]:
            out["path"] = ({"waypoints": [_list(w) for w in self.waypoints]}
                           if self.path_kind == "waypoints" else self.path_kind)
        if self.task == "approach":
            out["q_start"] = _list(self.q_start)
        out["branch"] = self.branch
        limits: dict[str, object] = {}
        if self.limits.velocity is not None:
            limits["joint_velocity"] = _list(self.limits.velocity)
        limits["joint_acceleration"] = _list(self.limits.acceleration)
        if self.limits.jerk is not None:
            limits["joint_jerk"] = _list(self.limits.jerk)
        out["limits"] = limits
        verify: dict[str, object] = {"controller": self.verify.controller}
        if self.verify.initial_error is not None:
            verify["initial_error"] = _list(self.verify.initial_error)
        if self.verify.controller == "closed_loop":
            verify["gains"] = {"k": _list(self.verify.k), "c": self.verify.c, "T": self.verify.T}
        verify["tolerance"] = self.verify.tolerance
        out["verify"] = verify
        out["expect"] = self.expect
        return out


@dataclass(frozen=True)
class LoadedProblem:
    """One entry of :func:`load_problems`: a problem or the reason it is invalid.

    Attributes:
        name: the problem's name (for an invalid one: its ``name:`` if usable, else the
            default from the file name).
        source: ``"file.yaml"`` or ``"file.yaml#3"``.
        problem: the problem, or ``None`` if invalid.
        error: the one-line message, or ``None`` if valid. Exactly one of ``problem`` and
            ``error`` is set.
    """

    name: str
    source: str
    problem: Problem | None
    error: str | None

    def __post_init__(self) -> None:
        if (self.problem is None) == (self.error is None):
            raise ValueError("LoadedProblem needs exactly one of problem and error")

    @property
    def ok(self) -> bool:
        """True when the problem is valid."""
        return self.problem is not None


# -- validation helpers ------------------------------------------------------------------

_MISSING = object()


def _show(value: object, width: int = 80) -> str:
    """``repr(value)`` cut to ``width`` characters, built lazily (aliased YAML can be huge)."""
    parts: list[str] = []
    left = [width + 1]

    def emit(text: str) -> None:
        parts.append(text[: max(left[0], 0)])
        left[0] -= len(text)

    def walk(v: object, depth: int) -> None:
        if left[0] <= 0:
            return
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if isinstance(v, (list, tuple)) and depth < 20:
            emit("[")
            for i, item in enumerate(v):
                if left[0] <= 0:
                    return
                if i:
                    emit(", ")
                walk(item, depth + 1)
            emit("]")
        elif isinstance(v, Mapping) and depth < 20:
            emit("{")
            for i, (k, item) in enumerate(v.items()):
                if left[0] <= 0:
                    return
                emit((", " if i else "") + _atom(k) + ": ")
                walk(item, depth + 1)
            emit("}")
        else:
            emit(_atom(v))

    walk(value, 0)
    text = "".join(parts)
    return text if left[0] >= 0 and len(text) <= width else text[: width - 3] + "..."


def _atom(value: object) -> str:
    if isinstance(value, (list, tuple, Mapping)):
        return "[…]" if not isinstance(value, Mapping) else "{…}"
    try:
        text = repr(value)
    except ValueError:  # an int with more digits than Python prints
        return "<a very large integer>"
    return text if len(text) <= 200 else text[:197] + "..."


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _list(arr: np.ndarray | None) -> list[float] | None:
    return None if arr is None else [float(v) for v in np.ravel(arr)]


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


def _is_number(value: object) -> bool:
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


def _to_float(value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except OverflowError:  # an int too large for a float
        return math.inf


class _Context:
    """Names the problem in messages and raises InvalidProblem."""

    def __init__(self, name: str, source: str) -> None:
        self.name = name
        self.source = source

    def fail(self, field: str, reason: str, value: object = _MISSING,
             allowed: str | None = None) -> NoReturn:
        msg = f"problem {self.name!r} ({self.source}): "
        msg += f"{field}: {reason}" if field else reason
        if value is not _MISSING:
            msg += f", got {_show(value)}"
        if allowed:
            msg += f"; allowed: {allowed}"
        err = InvalidProblem(_one_line(msg))
        err.problem_name = self.name  # type: ignore[attr-defined]
        err.source = self.source  # type: ignore[attr-defined]
        err.field = field  # type: ignore[attr-defined]
        raise err

    def wrap(self, field: str, err: Exception) -> NoReturn:
        """Re-raise a feasplan error from a lower layer under ``field``."""
        text = _one_line(getattr(err, "short", None) or str(err).splitlines()[0])
        if field and text.startswith(field + ":"):
            text = text[len(field) + 1:].lstrip()
        if field == "robot":  # "robot planar2r: …" → "robot: planar2r: …"
            text = re.sub(r"^robot (\S+): ", r"\1: ", text)
        self.fail(field, text)


def _get(data: Mapping, key: str) -> object:
    """``data[key]``, with ``null`` counting as not given (``_MISSING``)."""
    value = data.get(key, None)
    return _MISSING if value is None else value


def _check_keys(ctx: _Context, data: Mapping, field: str, keys: Sequence[str]) -> None:
    for key in data:
        if not isinstance(key, str) or key not in keys:
            ctx.fail(field, f"unknown key {key!r}{did_you_mean(str(key), keys)}",
                     allowed=", ".join(keys))


def _section(ctx: _Context, value: object, field: str, keys: Sequence[str]) -> Mapping:
    if not isinstance(value, Mapping):
        ctx.fail(field, "must be a mapping", value, f"a mapping with keys {', '.join(keys)}")
    _check_keys(ctx, value, field, keys)
    return value


def _scalar(ctx: _Context, field: str, value: object, allowed: str, *,
            positive: bool = False, nonnegative: bool = False) -> float:
    if not _is_number(value):
        ctx.fail(field, "must be a number", value, allowed)
    x = _to_float(value)
    if not math.isfinite(x):
        ctx.fail(field, "must be finite", value, allowed)
    if positive and not x > 0:
        ctx.fail(field, "must be positive", value, allowed)
    if nonnegative and not x >= 0:
        ctx.fail(field, "must not be negative", value, allowed)
    return x


def _vector(ctx: _Context, field: str, value: object, size: int, allowed: str, *,
            positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)):
        ctx.fail(field, f"must be a list of {size} numbers", value, allowed)
    if len(value) != size:
        ctx.fail(field, f"has {_entries(len(value))}, needs {size}", value, allowed)
    out = np.empty(size)
    for i, v in enumerate(value):
        if not _is_number(v):
            ctx.fail(field, f"entry {i + 1} is not a number", value, allowed)
        out[i] = _to_float(v)
        if not math.isfinite(out[i]):
            ctx.fail(field, f"entry {i + 1} is not finite", value, allowed)
        if positive and not out[i] > 0:
            ctx.fail(field, f"entry {i + 1} is not positive", value, allowed)
        if nonnegative and not out[i] >= 0:
            ctx.fail(field, f"entry {i + 1} is negative", value, allowed)
    return _frozen(out)


def _entries(count: int) -> str:
    return f"{count} entr{'y' if count == 1 else 'ies'}"


def _joints(robot: Robot) -> str:
    return ", ".join(robot.joint_names)


def _tasks(robot: Robot) -> str:
    return ", ".join(robot.task_names)


def _configuration(ctx: _Context, field: str, value: object, robot: Robot) -> np.ndarray:
    named = robot.named_configurations
    names = ", ".join(sorted(named)) or "none"
    allowed = (f"{robot.n_joints} finite numbers ({_joints(robot)}) [rad] or a named "
               f"configuration of {robot.name} ({names})")
    if isinstance(value, str):
        if value not in named:
            ctx.fail(field, f"{robot.name} has no named configuration {value!r}"
                            f"{did_you_mean(value, named)}", allowed=allowed)
        q = _frozen(named[value])
    else:
        q = _vector(ctx, field, value, robot.n_joints, allowed)
    if not robot.limits.within_position(q):
        ctx.fail(field, f"{fmt_vec(q)} is outside the joint position limits of {robot.name}",
                 allowed=f"{fmt_vec(robot.limits.position_lower)} ≤ q ≤ "
                         f"{fmt_vec(robot.limits.position_upper)}")
    return q


def _describe_q(value: object, q: np.ndarray) -> str:
    return f"{value!r} = {fmt_vec(q)}" if isinstance(value, str) else fmt_vec(q)


def _plain_copy(value: object, budget: list[int] | None = None) -> object:
    """A copy of plain YAML data (mappings become dicts); ``TypeError`` for anything else."""
    budget = budget if budget is not None else [_MAX_SPEC_NODES]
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
    raise TypeError(f"{type(value).__name__} value {_show(value, 40)}")


def _name(value: object) -> str | None:
    """A usable problem name, or None."""
    if isinstance(value, str) and _NAME_RE.match(value) and value.strip() not in ("", ".", ".."):
        return value
    return None


# -- the sections ------------------------------------------------------------------------

def _build_robot(ctx: _Context, spec: object, base_dir: str) -> tuple[Robot, object]:
    allowed = "a model name, 'name:key=value,…' or a mapping {model: name, param: value, …}"
    try:
        given = _plain_copy(spec)
    except TypeError as exc:
        ctx.fail("robot", f"must be plain YAML data ({exc})", allowed=allowed)
    build: object = given
    if isinstance(given, str):
        try:
            model, params = parse_robot_spec(given)
        except FeasplanError as exc:
            ctx.wrap("robot", exc)
        if isinstance(params.get("urdf"), str):
            given = {"model": model, **params}
    if isinstance(given, dict):
        urdf = given.get("urdf")
        if isinstance(urdf, str) and urdf and not os.path.isabs(os.path.expanduser(urdf)):
            given = {**given, "urdf": os.path.normpath(os.path.join(base_dir, urdf))}
        build = given
    elif not isinstance(given, str):
        ctx.fail("robot", "must be a model name or a mapping", spec, allowed)
    try:
        robot = make_robot(build)
    except (FeasplanError, OSError, ValueError) as exc:
        ctx.wrap("robot", exc)
    if robot.n_task != robot.n_joints:
        ctx.fail("robot", f"{robot.name} has {robot.n_joints} joints but {robot.n_task} task "
                          "coordinates", allowed="a non-redundant robot (as many task "
                                                 "coordinates as joints)")
    return robot, given


def _trajectory(ctx: _Context, value: object, robot: Robot, q0: np.ndarray
                ) -> tuple[Trajectory, tuple[str, ...], float]:
    data = _section(ctx, value, "trajectory", TRAJECTORY_KEYS)
    m = robot.n_task
    x = _get(data, "x")
    if x is _MISSING:
        ctx.fail("trajectory.x", "is required",
                 allowed=f"{m} formulas in t ({_tasks(robot)}), e.g. ['2 - t^2', '0']")
    allowed = f"a list of {m} formulas in t or numbers, one per task coordinate ({_tasks(robot)})"
    if isinstance(x, (str, bytes, Mapping)) or not isinstance(x, (list, tuple)):
        ctx.fail("trajectory.x", f"must be a list of {m} formulas", x, allowed)
    if len(x) != m:
        ctx.fail("trajectory.x", f"has {_entries(len(x))}, needs {m}", x, allowed)
    formulas = []
    for i, item in enumerate(x):
        field = f"trajectory.x[{i}]"
        if _is_number(item):
            number = _to_float(item)
            if not math.isfinite(number):
                ctx.fail(field, "must be finite", item, "a formula in t or a finite number")
            item = str(item) if isinstance(item, (int, np.integer)) else repr(number)
        elif not isinstance(item, str):
            ctx.fail(field, "must be a formula (a string) or a number", item,
                     "a formula in t such as '2 - t^2'")
        try:
            parse_formula(item)
        except InvalidFormula as exc:
            ctx.wrap(field, exc)
        formulas.append(item)
    duration_value = _get(data, "duration")
    if duration_value is _MISSING:
        ctx.fail("trajectory.duration", "is required", allowed="a positive number [s]")
    duration = _scalar(ctx, "trajectory.duration", duration_value, "a positive number [s]",
                       positive=True)
    try:
        trajectory = formula_trajectory(formulas, duration)
    except FeasplanError as exc:
        ctx.wrap("trajectory", exc)
    ts = np.linspace(0.0, duration, TRAJECTORY_CHECK_SAMPLES)
    with np.errstate(all="ignore"):
        samples = trajectory.sample_many(ts)
    for arr, what in zip(samples, ("value", "velocity", "acceleration")):
        bad = np.argwhere(~np.isfinite(arr))
        if bad.size:
            i, j = (int(v) for v in bad[0])
            ctx.fail(f"trajectory.x[{j}]", f"its {what} is not finite at t = {ts[i]:.4g} s",
                     formulas[j], "formulas finite, with their first two time derivatives, "
                                  f"on [0, duration] = [0, {duration:g}] s")
    x0, f0 = samples[0][0], robot.fk(q0)
    if np.linalg.norm(x0 - f0) > START_RTOL * max(1.0, float(np.linalg.norm(f0))):
        ctx.fail("trajectory.x", f"starts at {fmt_vec(x0)} (t = 0), not at the singular pose "
                                 f"f(q_singular) = {fmt_vec(f0)}",
                 allowed="a trajectory that starts at f(q_singular)")
    return trajectory, tuple(formulas), duration


def _path(ctx: _Context, value: object, robot: Robot) -> tuple[str, np.ndarray | None]:
    allowed = "line, free or {waypoints: [[…], …]}"
    m = robot.n_task
    if value is _MISSING:
        return DEFAULT_PATH, None
    if isinstance(value, str):
        if value in ("line", "free"):
            return value, None
        if value == "waypoints":
            ctx.fail("path", "'waypoints' needs the points", allowed="path: {waypoints: "
                     f"[[…], …]}} with lists of {m} numbers ({_tasks(robot)})")
        ctx.fail("path", f"unknown path kind {value!r}{did_you_mean(value, PATH_KINDS)}",
                 allowed=allowed)
    if not isinstance(value, Mapping):
        ctx.fail("path", "must be a path kind or a mapping", value, allowed)
    data = _section(ctx, value, "path", PATH_KEYS)
    points = _get(data, "waypoints")
    if points is _MISSING or not isinstance(points, (list, tuple)) or not points:
        ctx.fail("path.waypoints", "must be a non-empty list of task points",
                 None if points is _MISSING else points,
                 f"K ≥ 1 lists of {m} numbers ({_tasks(robot)})")
    rows = [_vector(ctx, f"path.waypoints[{k}]", p, m,
                    f"{m} finite numbers ({_tasks(robot)})") for k, p in enumerate(points)]
    return "waypoints", _frozen(np.stack(rows))


def _limits(ctx: _Context, value: object, robot: Robot, task: str) -> Limits:
    n = robot.n_joints
    data = {} if value is _MISSING else _section(ctx, value, "limits", LIMITS_KEYS)
    units = {"joint_velocity": "[rad/s]", "joint_acceleration": "[rad/s²]",
             "joint_jerk": "[rad/s³]"}
    out: dict[str, np.ndarray | None] = {}
    for key in LIMITS_KEYS:
        allowed = f"{n} positive finite numbers ({_joints(robot)}) {units[key]}"
        given = _get(data, key)
        if given is _MISSING:
            if key == "joint_velocity" and task != "track":
                ctx.fail(f"limits.{key}", f"is required for task {task}", allowed=allowed)
            out[key] = None
        else:
            out[key] = _vector(ctx, f"limits.{key}", given, n, allowed, positive=True)
    acc = out["joint_acceleration"]
    return Limits(out["joint_velocity"],
                  _frozen(robot.limits.acceleration) if acc is None else acc,
                  out["joint_jerk"])


def _verify(ctx: _Context, value: object, robot: Robot) -> VerifySettings:
    n = robot.n_joints
    data = {} if value is _MISSING else _section(ctx, value, "verify", VERIFY_KEYS)
    controller = _get(data, "controller")
    if controller is _MISSING:
        controller = DEFAULT_CONTROLLER
    elif not isinstance(controller, str) or controller not in CONTROLLERS:
        ctx.fail("verify.controller", f"unknown controller {controller!r}"
                 f"{did_you_mean(str(controller), CONTROLLERS)}", allowed=", ".join(CONTROLLERS))
    error = _get(data, "initial_error")
    initial_error = None if error is _MISSING else _vector(
        ctx, "verify.initial_error", error, n, f"{n} finite numbers ({_joints(robot)}) [rad]")
    k = _frozen(np.full(n, DEFAULT_GAIN_K))
    c, T = DEFAULT_GAIN_C, DEFAULT_GAIN_T
    gains = _get(data, "gains")
    if gains is not _MISSING:
        if controller != "closed_loop":
            ctx.fail("verify.gains", f"is only used by controller closed_loop (this problem's "
                                     f"controller is {controller})")
        g = _section(ctx, gains, "verify.gains", GAINS_KEYS)
        k_value = _get(g, "k")
        if k_value is not _MISSING:
            allowed = f"one number ≥ 0 or {n} numbers ≥ 0 ({_joints(robot)}) [1/s]"
            if _is_number(k_value):
                k = _frozen(np.full(n, _scalar(ctx, "verify.gains.k", k_value, allowed,
                                               nonnegative=True)))
            else:
                k = _vector(ctx, "verify.gains.k", k_value, n, allowed, nonnegative=True)
        if _get(g, "c") is not _MISSING:
            c = _scalar(ctx, "verify.gains.c", g["c"], "a number ≥ 0 [1/s²]", nonnegative=True)
        if _get(g, "T") is not _MISSING:
            T = _scalar(ctx, "verify.gains.T", g["T"], "a positive number [s]", positive=True)
    tolerance = DEFAULT_TOLERANCE
    if _get(data, "tolerance") is not _MISSING:
        tolerance = _scalar(ctx, "verify.tolerance", data["tolerance"],
                            "a positive number (relative to the path size)", positive=True)
    return VerifySettings(controller, initial_error, k, c, T, tolerance)  # type: ignore[arg-type]


# -- one problem -------------------------------------------------------------------------

def problem_from_mapping(data: Mapping, *, name: str, source: str,
                         base_dir: str = ".") -> Problem:
    """Validate one problem mapping (the schema of this module's docstring).

    Args:
        data: the problem, e.g. one item of a file's ``problems:`` list.
        name: the name used when ``data`` has no ``name:`` (the file stem in files).
        source: where the mapping came from, for messages and ``Problem.source``
            (``"file.yaml"`` or ``"file.yaml#3"``).
        base_dir: the folder relative URDF paths are resolved against (the file's folder).

    Returns:
        The :class:`Problem`, its robot centred at ``q_singular``.

    Raises:
        InvalidProblem: the first thing wrong, in one line naming the problem, the field
            path, the bad value and what is allowed (also as ``err.problem_name``,
            ``err.source`` and ``err.field``).
    """
    given_name = data.get("name") if isinstance(data, Mapping) else None
    ctx = _Context(_name(given_name) or str(name), str(source))
    if not isinstance(data, Mapping):
        ctx.fail("", "a problem must be a mapping", data,
                 f"a mapping with keys {', '.join(PROBLEM_KEYS)}")
    _check_keys(ctx, data, "", PROBLEM_KEYS)
    if given_name is not None and _name(given_name) is None:
        ctx.fail("name", "must be a non-empty string of at most 100 characters without "
                         "control characters, '/' or '\\'", given_name,
                 "a name such as 'paper-section6' (quote numbers: name: '42')")

    task = _get(data, "task")
    if task is _MISSING:
        ctx.fail("task", "is required", allowed=", ".join(TASKS))
    if not isinstance(task, str) or task not in TASKS:
        ctx.fail("task", f"unknown task {task!r}{did_you_mean(str(task), TASKS)}",
                 allowed=", ".join(TASKS))
    for key, tasks in TASK_FIELDS.items():
        if key in data and data[key] is not None and task not in tasks:
            ctx.fail("", f"{key} is only used by task{'s' if len(tasks) > 1 else ''} "
                         f"{' and '.join(tasks)} (this problem's task is {task})")
    if _get(data, "robot") is _MISSING:
        ctx.fail("robot", f"is required for task {task}", allowed=FIELD_HELP["robot"])
    base, robot_spec = _build_robot(ctx, data["robot"], base_dir)
    n, m = base.n_joints, base.n_task
    expected = {
        "q_singular": f"{n} numbers ({_joints(base)}) [rad] or a named configuration",
        "trajectory": f"{{x: [{m} formulas in t, one per task coordinate ({_tasks(base)})], "
                      "duration: seconds}",
        "goal": f"{m} finite numbers ({_tasks(base)})",
        "q_start": f"{n} numbers ({_joints(base)}) [rad] or a named configuration",
    }
    for key in REQUIRED_FIELDS[task]:
        if key in expected and _get(data, key) is _MISSING:
            ctx.fail(key, f"is required for task {task}", allowed=expected[key])
    q_value = data["q_singular"]
    q0 = _configuration(ctx, "q_singular", q_value, base)
    try:
        robot = base.centred_at(q0)
        singularity = analyze(robot, q0)
    except FeasplanError as exc:
        ctx.wrap("q_singular", exc)
    if not singularity.is_singular:
        ctx.fail("q_singular", f"{_describe_q(q_value, q0)} is not singular: σ_min = "
                               f"{singularity.sigma_min:.3g} > tolerance "
                               f"{singularity.tolerance:.3g}",
                 allowed=f"a singular configuration of {robot.name} (named: "
                         f"{', '.join(sorted(robot.named_configurations)) or 'none'})")

    trajectory = formulas = duration = goal = waypoints = q_start = None
    path_kind = DEFAULT_PATH
    if task == "track":
        trajectory, formulas, duration = _trajectory(ctx, data["trajectory"], robot, q0)
    if task == "exit":
        goal = _vector(ctx, "goal", data["goal"], m, f"{m} finite numbers ({_tasks(robot)})")
        f0 = robot.fk(q0)
        if np.linalg.norm(goal - f0) <= START_RTOL * max(1.0, float(np.linalg.norm(f0))):
            ctx.fail("goal", "is the singular pose f(q_singular) itself", data["goal"],
                     "a goal away from f(q_singular)")
    if task in TASK_FIELDS["path"]:
        path_kind, waypoints = _path(ctx, _get(data, "path"), robot)
    if task == "approach":
        q_value = data["q_start"]
        q_start = _configuration(ctx, "q_start", q_value, base)
        regular = analyze(robot, q_start)
        if regular.is_singular:
            ctx.fail("q_start", f"{_describe_q(q_value, q_start)} is singular: σ_min = "
                                f"{regular.sigma_min:.3g} ≤ tolerance {regular.tolerance:.3g}",
                     allowed="a regular configuration (an approach starts away from the "
                             "singularity)")

    branch_value = data.get("branch")
    branch = None
    if branch_value is not None:
        if not _is_number(branch_value) or _to_float(branch_value) not in (1.0, -1.0):
            ctx.fail("branch", "must be +1, -1 or null", branch_value,
                     "1, -1 or null (the planner picks)")
        branch = int(_to_float(branch_value))

    expect = data.get("expect")
    if expect is None:
        expect = "ok"
    elif expect not in EXPECTATIONS:
        ctx.fail("expect", "is not a known outcome", expect, " | ".join(EXPECTATIONS))
    limits = _limits(ctx, _get(data, "limits"), robot, task)
    verify = _verify(ctx, _get(data, "verify"), robot)
    return Problem(expect=expect, name=ctx.name, source=ctx.source, task=task, robot=robot,
                   robot_spec=robot_spec, q_singular=q0, trajectory=trajectory,
                   trajectory_formulas=formulas, duration=duration, goal=goal,
                   path_kind=path_kind, waypoints=waypoints, q_start=q_start, branch=branch,
                   limits=limits, verify=verify)


# -- files -------------------------------------------------------------------------------

class _SafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects duplicate keys and reads ``1e-6`` as a float."""

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            seen: set = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:  # unhashable: the base class reports it
                    continue
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"duplicate key {key!r}", key_node.start_mark)
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+"
               r"|[-+]?\.[0-9][0-9_]*[eE][-+]?[0-9]+)$"),
    list("-+0123456789."))


def _yaml_message(path: str, exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None)
    if not problem:
        return _one_line(f"{path}: malformed YAML: {exc}")
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    hint = ""
    if "could not determine a constructor" in problem:
        hint = " (tags are not allowed; plain mappings, lists, strings and numbers only)"
    return _one_line(f"{path}: malformed YAML{where}: {problem}{hint}")


def _file_error(path: str, stem: str, message: str) -> LoadedProblem:
    return LoadedProblem(stem, path, None, _one_line(message))


def _load_one(item: object, name: str, source: str, base_dir: str) -> LoadedProblem:
    label = _name(item.get("name")) if isinstance(item, Mapping) else None
    label = label or name
    try:
        problem = problem_from_mapping(item, name=name, source=source, base_dir=base_dir)
    except InvalidProblem as exc:
        return LoadedProblem(label, source, None, _one_line(str(exc)))
    except FeasplanError as exc:  # a lower layer's error not attributed to a field
        return LoadedProblem(label, source, None,
                             _one_line(f"problem {label!r} ({source}): {exc}"))
    return LoadedProblem(problem.name, source, problem, None)


def _load_file(path: str) -> list[LoadedProblem]:
    stem = Path(path).stem
    base_dir = os.path.dirname(path) or "."
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        return [_file_error(path, stem, f"{path}: cannot read the file: {exc}")]
    try:
        data = yaml.load(text, Loader=_SafeLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        return [_file_error(path, stem, _yaml_message(path, exc))]
    except (ValueError, RecursionError) as exc:  # huge integers, absurd nesting
        return [_file_error(path, stem, f"{path}: unreadable YAML: {exc}")]
    allowed = "one problem (a mapping) or a list of problems under the key problems"
    if data is None:
        return [_file_error(path, stem, f"{path}: the file is empty; allowed: {allowed}")]
    if isinstance(data, Mapping) and "problems" in data:
        extra = [k for k in data if k not in FILE_KEYS]
        if extra:
            return [_file_error(path, stem, f"{path}: unknown top-level key {extra[0]!r} next "
                                            "to 'problems'; allowed: problems only (a "
                                            "problem's keys go inside its list item)")]
        items = data["problems"]
        if not isinstance(items, list) or not items:
            return [_file_error(path, stem, f"{path}: problems must be a non-empty list of "
                                            f"problems, got {_show(items)}; allowed: "
                                            f"{allowed}")]
        return [_load_one(item, f"{stem}-{i}", f"{path}#{i}", base_dir)
                for i, item in enumerate(items, start=1)]
    if isinstance(data, Mapping):
        return [_load_one(data, stem, path, base_dir)]
    return [_file_error(path, stem, f"{path}: expected a mapping, got {_show(data)}; "
                                    f"allowed: {allowed}")]


def _expand(paths: Sequence[str | os.PathLike]) -> list[str]:
    files: list[str] = []
    seen: set[str] = set()
    for given in paths:
        path = os.fspath(given)
        if os.path.isdir(path):
            found = [os.path.join(path, f) for f in sorted(os.listdir(path))
                     if f.endswith(YAML_SUFFIXES) and not f.startswith(".")
                     and os.path.isfile(os.path.join(path, f))]
        elif os.path.exists(path):
            found = [path]
        else:
            raise InvalidProblem(f"problem path {path!r} does not exist; give problem files "
                                 f"({', '.join('*' + s for s in YAML_SUFFIXES)}) or folders "
                                 "holding them")
        for f in found:
            key = os.path.realpath(f)
            if key not in seen:
                seen.add(key)
                files.append(f)
    return files


def load_problems(paths: Sequence[str | os.PathLike] | str | os.PathLike) -> list[LoadedProblem]:
    """Load problems from files and folders (a folder: its ``*.yaml``/``*.yml``, sorted).

    Never raises for a bad problem: each invalid one is a :class:`LoadedProblem` with its
    one-line ``error``, and one bad problem never hides the others in the same file (a
    file that is not valid YAML is one error item). Names must be unique in the batch;
    a later problem reusing a name is invalid ("duplicate problem name 'x' (also in
    FILE)", appended to its own error if it has one), so error items may repeat a name
    (their ``source`` tells them apart). A file given twice (also through its folder) is
    loaded once.

    Args:
        paths: problem files and folders (a single path is accepted too).

    Returns:
        One :class:`LoadedProblem` per problem, in file order.

    Raises:
        InvalidProblem: a path does not exist (the message names it), or no problem file
            was found at all.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = list(paths)
    if not paths:
        raise InvalidProblem("no problem paths given; give problem files or folders")
    files = _expand(paths)
    if not files:
        raise InvalidProblem(f"no problem files ({', '.join('*' + s for s in YAML_SUFFIXES)}) "
                             f"found in {', '.join(repr(os.fspath(p)) for p in paths)}")
    items = [item for f in files for item in _load_file(f)]
    first: dict[str, str] = {}
    out = []
    for item in items:
        if item.name in first:
            duplicate = (f"duplicate problem name {item.name!r} (also in {first[item.name]}); "
                         "names must be unique in a batch")
            error = (f"problem {item.name!r} ({item.source}): {duplicate}" if item.ok
                     else f"{item.error}; also: {duplicate}")
            item = LoadedProblem(item.name, item.source, None, error)
        else:
            first[item.name] = item.source
        out.append(item)
    return out
