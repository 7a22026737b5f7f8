"""Spec keys every catalog model takes: ``lock`` (joints held at constants) and ``tool`` (a fixed
offset of the tip frame).

``lock: {joint: value, …}``
    Holds joints at constant values [rad] (revolute) or [m] (prismatic). A joint is named by its
    name (``panda_joint3``, or ``q3`` for the DH-built catalog models) or by its 1-based index
    in chain order (``3`` or ``"3"``; a key that is a joint name is read as that name). Each
    value must be a finite number within the joint's position limits. The locked joints are
    substituted by constants in the chain ``T(q)`` (or the task map of the planar models)
    **before** the task map is built: a 7-joint Panda with one joint locked has a square 6×6
    pose task map (a redundant arm is planned with all its joints too, docs/method.md §11;
    the lock is an option). The robot's joints are then the free ones, in chain order: joint
    names, limits, the joint vector of ``q_singular`` and every other configuration have
    ``n − k`` entries. A named configuration keeps its free entries if its locked entries equal
    the lock values (within :data:`LOCK_TOLERANCE`); otherwise it is **dropped** (it is not a
    configuration of the locked robot). At least as many joints as task coordinates must stay
    free: locking a joint of a square model (planar2r, planar3r, elbow3, puma560, ur5) is
    refused; ``lock`` is for ``dh`` and ``urdf`` chains with more joints than the task.

``tool: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}``
    A fixed transform ``T_tool = Trans(xyz) · Rot(rpy)`` [m], [rad] after the tip frame (rpy as
    in URDF: ``Rot = R_z(yaw) R_y(pitch) R_x(roll)``; each key optional, default zero): the task
    is the pose of ``T(q) · T_tool``, so the tool point is ``p(q) + R(q) · xyz`` and its
    rotation ``R(q) · Rot(rpy)``. For the planar models (planar2r, planar3r) the offset lies in
    the plane, in the last link's frame (its ``x`` axis along the link): ``xyz: [dx, dy]`` or
    ``[dx, dy, 0]`` and ``rpy: [0, 0, yaw]``; the tool point is
    ``p + Rot(θ) · (dx, dy)`` with ``θ`` the last link's angle, and planar3r's ``φ`` becomes
    ``θ + yaw``. elbow3's last link frame has ``x`` along the forearm and ``y`` along the
    (yawed) base ``y`` axis (see :func:`elbow3_frame`).

Both keys need the mapping form of a spec (``{model: …, lock: {…}}``), not ``name:k=v``.
``robot.spec`` holds them in a canonical JSON-ready form (``lock`` by joint names, ``tool``
with both keys), so ``make_robot(robot.spec)`` rebuilds the same robot;
``robot.centred_at(q)`` keeps both (the chart of the locked, tooled chain is recentred).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InvalidRobotSpec, did_you_mean
from .chains import origin_transform
from .limits import JointLimits
from .orientation import TASKS, check_task, task_robot
from .robot import Robot, symbols
from .spec import ModelParameter

__all__ = ["MODIFIER_PARAMETERS", "LOCK_TOLERANCE", "Lock", "Tool", "Reduced", "chain_robot",
           "planar_tool", "elbow3_frame"]

#: The two spec keys, as catalog parameters (every built-in model declares them).
MODIFIER_PARAMETERS = {
    "lock": ModelParameter(None, "joints held fixed: {joint name or 1-based index: value [rad] or "
                                 "[m]}", "any"),
    "tool": ModelParameter(None, "fixed offset of the tip frame: {xyz: [m], rpy: [rad]}", "any"),
}

#: A named configuration survives a lock when its locked entries are within this of the lock
#: values [rad] or [m].
LOCK_TOLERANCE = 1e-9


def _number(value: object) -> float | None:
    """``value`` as a finite float, or ``None`` if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _names(names: Sequence[str], limit: int = 12) -> str:
    more = f", … ({len(names)} in all)" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more


@dataclass(frozen=True)
class Reduced:
    """A task map (or a chain) with its locked joints substituted.

    Attributes:
        q: the free joint symbol, casadi SX ``(n − k, 1)``.
        expr: the expression of the free joints (a ``(4, 4)`` transform or an ``(m, 1)`` task
            map).
        joint_names: the ``n − k`` free joint names.
        limits: the limits of the free joints.
        named_configurations: the named configurations that agree with the lock, reduced to
            the free joints (``(n − k,)`` each).
    """

    q: ca.SX
    expr: ca.SX
    joint_names: tuple[str, ...]
    limits: JointLimits
    named_configurations: dict[str, np.ndarray]


@dataclass(frozen=True)
class Lock:
    """A resolved ``lock``: which joints (0-based, chain order) are held at which values.

    Attributes:
        joint_names: the names of all ``n`` joints of the chain.
        values: ``{index: value}`` [rad] or [m] of the locked joints (empty: no lock).
        model: the model's label, for messages.
    """

    joint_names: tuple[str, ...]
    values: Mapping[int, float]
    model: str

    @classmethod
    def resolve(cls, lock: object, joint_names: Sequence[str], limits: JointLimits, model: str,
                units: Sequence[str] | None = None) -> Lock:
        """Check a ``lock`` spec value against the chain's joints and limits.

        Args:
            lock: ``None`` or a mapping ``{joint name or 1-based index: value}``.
            joint_names: the ``n`` joint names in chain order.
            limits: the chain's joint limits (position bounds of each joint).
            model: the model's label, for messages.
            units: the unit of each joint (``"rad"`` or ``"m"``), default all ``"rad"``.

        Raises:
            InvalidRobotSpec: (field ``robot.lock``) not a mapping, an unknown joint name (with
                the closest name), an index out of ``1…n``, a joint given twice, a value that is
                not a finite number or lies outside the joint's position limits, or every joint
                locked.
        """
        names = tuple(joint_names)
        n = len(names)
        units = tuple(units or ("rad",) * n)
        allowed = f"a joint name ({_names(names)}) or a 1-based index 1…{n}"
        if lock is None:
            return cls(names, {}, model)
        if not isinstance(lock, Mapping):
            raise _error(f"must be a mapping {{joint: value}} with {allowed}, got {lock!r}")
        values: dict[int, float] = {}
        for key, value in lock.items():
            index = _joint_index(key, names, model, allowed)
            if index in values:
                raise _error(f"joint {names[index]} of {model} is locked twice (key {key!r}); "
                             f"allowed: each joint once")
            number = _number(value)
            unit = units[index]
            if number is None:
                raise _error(f"{names[index]}: the value must be a finite number [{unit}], "
                             f"got {value!r}", f"robot.lock.{key}")
            lower, upper = float(limits.position_lower[index]), float(limits.position_upper[index])
            if not lower <= number <= upper:
                raise _error(f"{names[index]} = {number:g} [{unit}] is outside the joint's position "
                             f"limits; allowed: [{lower:g}, {upper:g}] [{unit}]", f"robot.lock.{key}")
            values[index] = number
        if values and len(values) == n:
            raise _error(f"locks all {n} joints of {model}; at least one joint must stay free "
                         f"(as many free joints as task coordinates, or more)")
        return cls(names, dict(sorted(values.items())), model)

    # -- what is left ---------------------------------------------------------------------
    @property
    def free(self) -> tuple[int, ...]:
        """0-based indices of the free joints, in chain order."""
        return tuple(i for i in range(len(self.joint_names)) if i not in self.values)

    @property
    def free_names(self) -> tuple[str, ...]:
        """The names of the free joints."""
        return tuple(self.joint_names[i] for i in self.free)

    def spec(self) -> dict[str, float]:
        """The lock as a JSON-ready spec value ``{joint name: value}`` (empty: no lock)."""
        return {self.joint_names[i]: v for i, v in self.values.items()}

    def params(self) -> dict[str, object]:
        """The ``Robot.params`` entries of the lock (none when nothing is locked): ``lock`` (its
        spec) and ``all_joints`` (every joint's name in chain order, locked ones included: what
        an export to the robot lists, :meth:`~feasplan.robots.robot.Robot.every_joint`)."""
        return {"lock": self.spec(), "all_joints": list(self.joint_names)} if self.values else {}

    # -- the square check -----------------------------------------------------------------
    def check_square(self, n_task: int, task: str | None = None) -> None:
        """Raise unless at least ``n_task`` joints stay free (a redundant arm keeps more).

        Raises:
            InvalidRobotSpec: (field ``robot.lock``) the lock leaves fewer free joints than task
                coordinates; the message says how many joints may be locked at most.
        """
        n, k = len(self.joint_names), len(self.values)
        if not self.values or n - k >= n_task:
            return
        what = f"the {task} task" if task else "the task"
        fix = (f"lock at most {n - n_task} joint{'s' if n - n_task != 1 else ''}" if n > n_task
               else f"{self.model} has {n} joints for {n_task} task coordinates: lock none")
        raise _error(f"locking {k} of the {n} joints of {self.model} ({', '.join(self.spec())}) "
                     f"leaves {n - k} free joints, but {what} has {n_task} coordinates; {fix}")

    def task(self, task: object, model: str) -> str:
        """The task kind of a chain with selectable task (``None``: from the free joint count).

        Args:
            task: ``None``, ``"position"`` or ``"pose"`` (checked by
                :func:`~feasplan.robots.orientation.check_task`).
            model: the model's label, for messages.

        Raises:
            InvalidRobotSpec: the lock leaves no square task map, or ``task`` is not known.
        """
        n_free = len(self.free)
        if self.values:
            if task is None and n_free < min(TASKS.values()):
                n = len(self.joint_names)
                raise _error(f"locking {len(self.values)} of the {n} joints of {self.model} "
                             f"({', '.join(self.spec())}) leaves {n_free} free joints, fewer than any task "
                             f"({', '.join(f'{k}: {d} joints or more' for k, d in TASKS.items())}); lock fewer")
            if isinstance(task, str) and task in TASKS:
                self.check_square(TASKS[task], task)
        return check_task(task, n_free, model, joint_names=self.free_names)

    # -- substitution ---------------------------------------------------------------------
    def substitute(self, expr: ca.SX, q: ca.SX, q_free: ca.SX) -> ca.SX:
        """``expr(q)`` with ``q`` = the lock values at the locked joints and ``q_free`` (SX
        ``(n − k, 1)``) at the free ones, in chain order."""
        if not self.values:
            return ca.substitute(expr, q, q_free)
        column = iter(range(q_free.shape[0]))
        q_full = ca.vertcat(*[ca.SX(self.values[i]) if i in self.values else q_free[next(column)]
                              for i in range(len(self.joint_names))])
        return ca.substitute(expr, q, q_full)

    def reduce(self, q: ca.SX, expr: ca.SX, limits: JointLimits,
               named_configurations: Mapping[str, object] | None = None) -> Reduced:
        """Substitute the locked joints of ``expr(q)`` by their values.

        Args:
            q: the full joint symbol, casadi SX ``(n, 1)``.
            expr: an expression of ``q`` (a tip transform ``(4, 4)`` or a task map ``(m, 1)``).
            limits: the ``n`` joints' limits.
            named_configurations: named ``(n,)`` joint vectors [rad] or [m].

        Returns:
            the expression of the free joints, their names and limits, and the named
            configurations that agree with the lock (see the module docstring).
        """
        named = {k: np.asarray(v, dtype=float) for k, v in (named_configurations or {}).items()}
        if not self.values:
            return Reduced(q, expr, self.joint_names, limits, named)
        free = list(self.free)
        q_free = symbols(len(free))
        reduced = self.substitute(expr, q, q_free)

        def pick(values: np.ndarray | None) -> np.ndarray | None:
            return None if values is None else np.asarray(values)[free]

        free_limits = JointLimits(pick(limits.position_lower), pick(limits.position_upper),
                                  pick(limits.velocity), pick(limits.acceleration), pick(limits.jerk))
        locked, targets = list(self.values), np.array(list(self.values.values()))
        kept = {name: v[free] for name, v in named.items()
                if np.all(np.abs(v[locked] - targets) <= LOCK_TOLERANCE)}
        return Reduced(q_free, reduced, self.free_names, free_limits, kept)


def _error(message: str, field: str = "robot.lock") -> InvalidRobotSpec:
    return InvalidRobotSpec(f"{field}: {message}", field=field)


def _joint_index(key: object, names: tuple[str, ...], model: str, allowed: str) -> int:
    """The 0-based index of a ``lock`` key (a joint name, a 1-based index, or ``q<i>`` for
    joint ``i`` of a model whose joints have other names, e.g. the UR5's ``q3`` =
    ``elbow_joint``)."""
    if isinstance(key, str) and key in names:
        return names.index(key)
    index: int | None = None
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        index = int(key)
    elif isinstance(key, str) and key.strip().lstrip("+-").isdigit():
        index = int(key.strip())
    elif isinstance(key, str) and key[:1] == "q" and key[1:].isdigit():  # q3: the third joint
        index = int(key[1:])
    if index is None:
        raise _error(f"{key!r} is not a joint of {model}{did_you_mean(str(key), names)}; "
                     f"allowed: {allowed}")
    if not 1 <= index <= len(names):
        raise _error(f"joint index {key!r} is out of range for the {len(names)} joints of {model}; "
                     f"allowed: {allowed}")
    return index - 1


# -- tool ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Tool:
    """A fixed offset of the tip frame.

    Attributes:
        xyz: translation in the tip frame [m], ``(3,)``.
        rpy: roll, pitch, yaw [rad], ``(3,)`` (URDF convention, ``R_z(yaw) R_y(pitch) R_x(roll)``).
    """

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @classmethod
    def parse(cls, tool: object, model: str, planar: bool = False) -> Tool | None:
        """Check a ``tool`` spec value; ``None`` stays ``None``.

        Args:
            tool: ``None`` or a mapping with the optional keys ``xyz`` (3 numbers [m]; in the
                plane: 2, or 3 with ``z = 0``) and ``rpy`` (3 numbers [rad]; in the plane:
                roll = pitch = 0).
            model: the model's label, for messages.
            planar: the model is planar (the offset must lie in its plane).

        Raises:
            InvalidRobotSpec: (field ``robot.tool``, ``robot.tool.xyz``, ``robot.tool.rpy``) not
                a mapping, an unknown key, or not the numbers allowed.
        """
        if tool is None:
            return None
        keys = ("xyz", "rpy")
        if not isinstance(tool, Mapping):
            raise _error(f"must be a mapping {{xyz: [x, y, z] [m], rpy: [roll, pitch, yaw] [rad]}}, "
                         f"got {tool!r}", "robot.tool")
        for key in tool:
            if key not in keys:
                raise _error(f"unknown key {key!r}{did_you_mean(str(key), keys)}; allowed: xyz, rpy",
                             "robot.tool")
        xyz = _triple(tool.get("xyz"), "xyz", "m", model, planar)
        rpy = _triple(tool.get("rpy"), "rpy", "rad", model, planar)
        if planar and (rpy[0] != 0 or rpy[1] != 0 or xyz[2] != 0):
            raise _error(f"{model} is planar: the tool offset must lie in its plane; allowed: "
                         f"xyz: [dx, dy] or [dx, dy, 0] [m], rpy: [0, 0, yaw] [rad], got "
                         f"xyz {list(xyz)}, rpy {list(rpy)}", "robot.tool")
        return cls(xyz, rpy)

    def transform(self) -> np.ndarray:
        """``T_tool = Trans(xyz) · Rot(rpy)``, shape ``(4, 4)``."""
        return origin_transform(self.xyz, self.rpy)

    def apply(self, T: ca.SX) -> ca.SX:
        """``T(q) · T_tool`` for a tip transform ``T`` (casadi SX ``(4, 4)``)."""
        return ca.mtimes(T, ca.DM(self.transform()))

    def spec(self) -> dict[str, list[float]]:
        """The tool as a JSON-ready spec value ``{xyz: [3], rpy: [3]}``."""
        return {"xyz": list(self.xyz), "rpy": list(self.rpy)}

    def params(self) -> dict[str, object]:
        """The ``Robot.params`` entry of the tool."""
        return {"tool": self.spec()}


def _triple(value: object, key: str, unit: str, model: str, planar: bool) -> tuple[float, float, float]:
    if value is None:
        return (0.0, 0.0, 0.0)
    sizes = "2 or 3" if planar and key == "xyz" else "3"
    items = list(value) if isinstance(value, (list, tuple, np.ndarray)) else None
    numbers = None if items is None else [_number(v) for v in items]
    if numbers is None or None in numbers or not (len(numbers) == 3 or (sizes != "3" and len(numbers) == 2)):
        raise _error(f"must be {sizes} finite numbers [{unit}], got {value!r}", f"robot.tool.{key}")
    if len(numbers) == 2:
        numbers.append(0.0)
    return tuple(numbers)  # type: ignore[return-value]


def planar_tool(tool: Tool | None, x: ca.SX, y: ca.SX, angle: ca.SX) -> tuple[ca.SX, ca.SX]:
    """The tool point of a planar arm: ``(x, y) + Rot(angle) · (dx, dy)``.

    Args:
        tool: the tool (``None``: no offset); its ``xyz[:2]`` is ``(dx, dy)`` [m] in the last
            link's frame.
        x, y: the tip of the last link [m], casadi SX scalars.
        angle: the last link's angle [rad] (from the base ``x`` axis), casadi SX scalar.
    """
    if tool is None:
        return x, y
    dx, dy = tool.xyz[0], tool.xyz[1]
    c, s = ca.cos(angle), ca.sin(angle)
    return x + dx * c - dy * s, y + dx * s + dy * c


def elbow3_frame(q: ca.SX) -> ca.SX:
    """elbow3's last link rotation ``R = R_z(q1) R_y(−(q2 + q3))``, casadi SX ``(3, 3)``.

    Its ``x`` axis runs along the forearm (``(c1 c23, s1 c23, s23)``), ``y`` is the base
    ``y`` axis turned by the yaw ``q1`` (the pitch joints turn about ``−y``).
    """
    a = q[1] + q[2]
    c1, s1, ca_, sa = ca.cos(q[0]), ca.sin(q[0]), ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c1 * ca_, -s1, -c1 * sa),
                      ca.horzcat(s1 * ca_, c1, -s1 * sa),
                      ca.horzcat(sa, 0, ca_))


# -- spatial chains ---------------------------------------------------------------------------

def chain_robot(name: str, q: ca.SX, T: ca.SX, *, task: str | None, model: str,
                joint_names: Sequence[str], limits: JointLimits,
                params: Mapping[str, object] | None = None,
                named_configurations: Mapping[str, object] | None = None,
                reference: object = None, lock: Lock | object = None, tool: Tool | object = None,
                units: Sequence[str] | None = None, skeleton: ca.SX | None = None) -> Robot:
    """The Robot of a spatial chain ``T(q)`` with ``lock`` and ``tool`` applied.

    The locked joints are substituted in ``T``, the tool appended (``T · T_tool``), then the task
    map is built by :func:`~feasplan.robots.orientation.task_robot` (so ``recentre`` rebuilds
    the locked, tooled chain).

    Args:
        name: robot name.
        q: the full joint symbol, casadi SX ``(n, 1)``.
        T: tip transform, casadi SX ``(4, 4)``.
        task: ``"position"``, ``"pose"`` or ``None`` (from the free joint count).
        model: the model's label, for messages.
        joint_names, limits, named_configurations: of all ``n`` joints.
        params: the builder's parameters; ``lock`` and ``tool`` are added (canonical form).
        reference: where the orientation chart is centred: a named configuration or the
            ``n − k`` free joint values [rad] (see :func:`~feasplan.robots.orientation.task_robot`).
        lock: a ``lock`` spec value or a resolved :class:`Lock`.
        tool: a ``tool`` spec value or a parsed :class:`Tool`.
        units: each joint's unit (``"rad"`` or ``"m"``), for lock messages.
        skeleton: the chain's frame origins ``(3, k)`` of ``q`` [m], for drawings (the
            locked joints substituted and the tool point appended like ``T``).

    Raises:
        InvalidRobotSpec: a bad ``lock`` or ``tool``, or no square task map.
    """
    locked = lock if isinstance(lock, Lock) else Lock.resolve(lock, joint_names, limits, model, units)
    frame = tool if isinstance(tool, Tool) or tool is None else Tool.parse(tool, model)
    task = locked.task(task, model)
    k = 0 if skeleton is None else skeleton.shape[1]
    packed = ca.vertcat(ca.vec(T), ca.vec(skeleton)) if k else T  # one substitution for both
    reduced = locked.reduce(q, packed, limits, named_configurations)
    T_free = ca.reshape(reduced.expr[:16], 4, 4) if k else reduced.expr
    bones = ca.reshape(reduced.expr[16:], 3, k) if k else None
    T_tool = T_free if frame is None else frame.apply(T_free)
    if bones is not None and frame is not None:
        bones = ca.horzcat(bones, T_tool[:3, 3])
    extra = {**locked.params(), **(frame.params() if frame is not None else {})}
    if units is not None and any(u != "rad" for u in units):  # the exports' column units
        extra["joint_units"] = dict(zip(joint_names, units, strict=True))
    return task_robot(name, reduced.q, T_tool, task=task, joint_names=reduced.joint_names,
                      limits=reduced.limits, params={**(params or {}), **extra},
                      named_configurations=reduced.named_configurations, reference=reference, skeleton=bones)
