"""Robots from URDF files: the serial chain between two links, as a catalog model.

Spec: ``{urdf: path/to/robot.urdf, base: link, tip: link, task: position|pose, lock: {…},
tool: {…}}`` (``base`` defaults to the root link, ``tip`` to the only leaf link, ``task`` to
``position`` for 3 free joints and ``pose`` for 6). A redundant chain is made square by
holding joints fixed, by name: a 7-joint Panda with ``lock: {panda_joint3: 0.0}`` [rad] has 6
free joints and the pose task; ``tool: {xyz: [0, 0, 0.1034], rpy: [0, 0, -0.785]}`` [m],
[rad] offsets the tip frame (``T(q) · T_tool``). Both are described in
:mod:`feasplan.robots.modifiers`. Parsed with :mod:`xml.etree`; only the kinematic elements
are read:

- ``<joint type=…>`` with ``revolute``, ``continuous``, ``prismatic`` or ``fixed`` on the
  chain (``floating``, ``planar`` and ``mimic`` joints are rejected there, allowed
  elsewhere in the tree);
- ``<origin xyz rpy>`` (default zero), ``<axis xyz>`` (default ``(1, 0, 0)``);
- ``<limit lower upper velocity>`` (``effort`` is ignored) into :class:`JointLimits`:
  position ``[lower, upper]`` [rad] or [m] (``±inf`` for continuous joints or missing
  bounds), speed ``velocity`` [rad/s] or [m/s] (:data:`DEFAULT_VELOCITY` when missing or
  zero), acceleration :data:`ACCELERATION_PER_VELOCITY` × speed [1/s] (URDF has none).

The task is the tip pose of :mod:`feasplan.robots.orientation` expressed in the ``base``
link frame. Relative paths are resolved against the current directory.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInput, InvalidRobotSpec, did_you_mean
from .chains import JOINT_KINDS, ChainJoint, joint_chain, skeleton_of
from .limits import JointLimits
from .modifiers import MODIFIER_PARAMETERS, Lock, chain_robot
from .robot import Robot, symbols
from .spec import ModelParameter, catalog_model

__all__ = ["UrdfJoint", "UrdfModel", "parse_urdf", "load_urdf", "urdf_model",
           "DEFAULT_VELOCITY", "ACCELERATION_PER_VELOCITY"]

#: Joint speed [rad/s] or [m/s] used when a joint has no ``<limit velocity>`` (or 0).
DEFAULT_VELOCITY = 1.0
#: URDF has no acceleration limits: ``acceleration = 10 × velocity`` [rad/s²] or [m/s²].
ACCELERATION_PER_VELOCITY = 10.0

_ALL_TYPES = JOINT_KINDS + ("floating", "planar")


@dataclass(frozen=True)
class UrdfJoint:
    """A URDF joint: its kinematics, its links and its limits.

    Attributes:
        joint: the kinematic joint (name, kind, origin, axis); ``None`` for joint types
            feasplan cannot put on a chain (``floating``, ``planar``).
        type: the URDF type string.
        parent, child: link names.
        lower, upper: position limits [rad] or [m] (``±inf`` if none).
        velocity: speed limit [rad/s] or [m/s], or ``None`` if missing or zero.
        mimic: name of the joint this one mimics, or ``None``.
    """

    name: str
    type: str
    parent: str
    child: str
    joint: ChainJoint | None
    lower: float = -math.inf
    upper: float = math.inf
    velocity: float | None = None
    mimic: str | None = None


@dataclass(frozen=True)
class UrdfModel:
    """The kinematic tree of a URDF file.

    Attributes:
        name: the ``<robot name>``.
        source: the file it was read from.
        links: link names in file order.
        joints: joints by the name of their child link (a tree has one parent joint a link).
    """

    name: str
    source: str
    links: tuple[str, ...]
    joints: dict[str, UrdfJoint]

    @property
    def root(self) -> str:
        """The link that is no joint's child (there is exactly one in a valid tree)."""
        roots = [link for link in self.links if link not in self.joints]
        return roots[0]

    def leaves(self) -> list[str]:
        """Links that are no joint's parent."""
        parents = {j.parent for j in self.joints.values()}
        return [link for link in self.links if link not in parents]

    def chain(self, base: str, tip: str) -> list[UrdfJoint]:
        """The joints from ``base`` down to ``tip`` (``tip`` must descend from ``base``).

        Raises:
            InvalidRobotSpec: an unknown link, or no serial path from base to tip.
        """
        for field_name, link in (("base", base), ("tip", tip)):
            if link not in self.links:
                raise InvalidRobotSpec(
                    f"robot urdf: {field_name} link {link!r} is not in {self.source}"
                    f"{did_you_mean(link, self.links)}; links: {_list(self.links)}")
        path: list[UrdfJoint] = []
        link = tip
        while link != base:
            joint = self.joints.get(link)
            if joint is None:
                hint = ""
                if tip in self._ancestors(base):
                    hint = f" (tip {tip!r} is above base {base!r}: swap them)"
                raise InvalidRobotSpec(
                    f"robot urdf: no serial path from base {base!r} down to tip {tip!r} in "
                    f"{self.source}{hint}; links below {base!r}: {_list(self._descendants(base))}")
            path.append(joint)
            link = joint.parent
        return path[::-1]

    def _ancestors(self, link: str) -> list[str]:
        """Parent, grand-parent, … of ``link`` up to the root (stops after a cycle)."""
        out: list[str] = []
        while link in self.joints and len(out) <= len(self.links):
            link = self.joints[link].parent
            out.append(link)
        return out

    def _descendants(self, link: str) -> list[str]:
        return [name for name in self.links if link in self._ancestors(name)]


def _list(names: object, limit: int = 20) -> str:
    names = list(names)  # type: ignore[call-overload]
    if not names:
        return "none"
    more = f", … ({len(names)} in all)" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more


# -- parsing ---------------------------------------------------------------------------------

def parse_urdf(path: str | Path) -> UrdfModel:
    """Read the kinematic tree of a URDF file.

    Raises:
        InvalidRobotSpec: a missing file, malformed XML, or a kinematic element that
            breaks the URDF format (unknown joint type, bad numbers, not a tree).
    """
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise InvalidRobotSpec(f"robot urdf: urdf must be the path of a URDF file, got {path!r}")
    file = Path(path).expanduser()
    if not file.is_file():
        raise InvalidRobotSpec(f"robot urdf: urdf file {str(path)!r} does not exist "
                               f"(resolved to {file.resolve()})")
    try:
        root = ET.parse(file).getroot()
    except ET.ParseError as exc:
        raise InvalidRobotSpec(f"robot urdf: {str(path)!r} is not well-formed XML: {exc}") from None
    source = str(path)
    if root.tag != "robot":
        raise InvalidRobotSpec(f"robot urdf: {source!r}: the root element must be <robot>, "
                               f"got <{root.tag}>")
    links: list[str] = []
    known: set[str] = set()  # membership in O(1): a 5,000-link file took a minute with the list
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            raise InvalidRobotSpec(f"robot urdf: {source!r}: a <link> has no name")
        if name in known:
            raise InvalidRobotSpec(f"robot urdf: {source!r}: link {name!r} is defined twice")
        links.append(name)
        known.add(name)
    joints: dict[str, UrdfJoint] = {}
    names: set[str] = set()
    for element in root.findall("joint"):
        joint = _parse_joint(element, source, known)
        if joint.name in names:
            raise InvalidRobotSpec(f"robot urdf: {source!r}: joint {joint.name!r} is defined twice")
        if joint.child in joints:
            raise InvalidRobotSpec(f"robot urdf: {source!r}: link {joint.child!r} is the child of "
                                   f"two joints ({joints[joint.child].name!r}, {joint.name!r}); "
                                   f"URDF kinematics must be a tree")
        names.add(joint.name)
        joints[joint.child] = joint
    model = UrdfModel(root.get("name") or file.stem, source, tuple(links), joints)
    roots = [link for link in links if link not in joints]
    if len(roots) != 1:
        raise InvalidRobotSpec(f"robot urdf: {source!r}: the links must form one tree with one "
                               f"root, found roots: {_list(roots)}")
    children: dict[str, list[str]] = {}
    for child, joint in joints.items():
        children.setdefault(joint.parent, []).append(child)
    reached, stack = {roots[0]}, [roots[0]]
    while stack:  # every link below the one root, in O(links)
        for child in children.get(stack.pop(), ()):
            if child not in reached:
                reached.add(child)
                stack.append(child)
    for link in links:  # with one root, a link off the tree sits on (or below) a cycle
        if link not in reached:
            raise InvalidRobotSpec(f"robot urdf: {source!r}: the joints form a cycle "
                                   f"through {link!r}")
    return model


def _parse_joint(element: ET.Element, source: str, links: set[str]) -> UrdfJoint:
    name = element.get("name")
    where = f"robot urdf: {source!r}: joint {name!r}"
    if not name:
        raise InvalidRobotSpec(f"robot urdf: {source!r}: a <joint> has no name")
    kind = element.get("type")
    if kind not in _ALL_TYPES:
        raise InvalidRobotSpec(f"{where}: type {kind!r}{did_you_mean(str(kind), _ALL_TYPES)} is "
                               f"not a URDF joint type; allowed: {', '.join(_ALL_TYPES)}")
    ends = {}
    for tag in ("parent", "child"):
        sub = element.find(tag)
        link = None if sub is None else sub.get("link")
        if link not in links:
            raise InvalidRobotSpec(f"{where}: <{tag} link={link!r}> is not a link of the file"
                                   f"{did_you_mean(str(link), sorted(links))}")
        ends[tag] = link
    origin = element.find("origin")
    xyz = _triple(origin, "xyz", (0.0, 0.0, 0.0), where + " <origin>")
    rpy = _triple(origin, "rpy", (0.0, 0.0, 0.0), where + " <origin>")
    axis = _triple(element.find("axis"), "xyz", (1.0, 0.0, 0.0), where + " <axis>")
    chain_joint = None
    if kind in JOINT_KINDS:
        try:
            chain_joint = ChainJoint(name, kind, xyz, rpy, axis)
        except InvalidInput as exc:
            raise InvalidRobotSpec(f"{where}: {exc}") from None
    lower, upper, velocity = -math.inf, math.inf, None
    limit = element.find("limit")
    if limit is not None:
        if kind in ("revolute", "prismatic"):
            lower = _number(limit, "lower", -math.inf, where + " <limit>")
            upper = _number(limit, "upper", math.inf, where + " <limit>")
            if lower > upper:
                raise InvalidRobotSpec(f"{where} <limit>: lower {lower} > upper {upper}; "
                                       f"need lower ≤ upper")
        speed = _number(limit, "velocity", 0.0, where + " <limit>")
        if speed < 0:
            raise InvalidRobotSpec(f"{where} <limit>: velocity must be ≥ 0, got {speed}")
        velocity = speed if speed > 0 else None
    mimic = element.find("mimic")
    return UrdfJoint(name, kind, ends["parent"], ends["child"], chain_joint, lower, upper,
                     velocity, None if mimic is None else (mimic.get("joint") or "?"))


def _number(element: ET.Element, key: str, default: float, where: str) -> float:
    text = element.get(key)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        raise InvalidRobotSpec(f"{where}: {key}={text!r} is not a number") from None
    if math.isnan(value):
        raise InvalidRobotSpec(f"{where}: {key}={text!r} is not a number")
    return value


def _triple(element: ET.Element | None, key: str, default: tuple[float, float, float],
            where: str) -> tuple[float, float, float]:
    text = None if element is None else element.get(key)
    if text is None:
        return default
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise InvalidRobotSpec(f"{where}: {key}={text!r} must be 3 finite numbers")
    return values  # type: ignore[return-value]


# -- the robot -------------------------------------------------------------------------------

def load_urdf(urdf: str | Path, base: str | None = None, tip: str | None = None,
              task: str | None = None, reference: object = None, lock: object = None,
              tool: object = None, *, name: str | None = None,
              params: Mapping[str, object] | None = None,
              named_configurations: Mapping[str, object] | None = None,
              acceleration: object = None) -> Robot:
    """Build the Robot of the serial chain ``base → tip`` of a URDF file.

    Args:
        urdf: path of the URDF file.
        base: the base link (default: the root link).
        tip: the tip link (default: the only leaf link).
        task: ``"position"`` (3 free joints) or ``"pose"`` (6); default from the count.
        reference: where the orientation chart is centred (pose task): the free joints'
            values [rad], see :func:`feasplan.robots.orientation.task_robot`.
        lock: ``{joint name or 1-based index: value}`` [rad] or [m], joints held fixed.
        tool: ``{xyz: [m], rpy: [rad]}``, a fixed offset of the tip frame.
        name: the robot's name (default ``urdf:<robot name>``).
        params: the robot's ``params`` (default: the file, links and task).
        named_configurations: named joint vectors ``(n,)`` [rad] of the whole chain.
        acceleration: the joints' acceleration limits ``(n,)`` [rad/s²] (default
            :data:`ACCELERATION_PER_VELOCITY` × the URDF speed).

    Raises:
        InvalidRobotSpec: see the module docstring; each message names the file, the
            field and what is allowed.
    """
    model = parse_urdf(urdf)
    for field_name, link in (("base", base), ("tip", tip)):
        if link is not None and not isinstance(link, str):
            raise InvalidRobotSpec(f"robot urdf: {field_name} must be a link name, got {link!r}")
    base = model.root if base is None else base
    if tip is None:
        leaves = [link for link in model.leaves() if base in model._ancestors(link)]
        if len(leaves) != 1:
            raise InvalidRobotSpec(f"robot urdf: tip is required: {model.source!r} has "
                                   f"{len(leaves)} leaf links below {base!r}: {_list(leaves)}")
        tip = leaves[0]
    path = model.chain(base, tip)
    for joint in path:
        if joint.joint is None:
            raise InvalidRobotSpec(f"robot urdf: joint {joint.name!r} between {base!r} and "
                                   f"{tip!r} has type {joint.type!r}; supported on a chain: "
                                   f"{', '.join(JOINT_KINDS)}")
        if joint.mimic is not None:
            raise InvalidRobotSpec(f"robot urdf: joint {joint.name!r} between {base!r} and "
                                   f"{tip!r} mimics {joint.mimic!r}; mimic joints are not "
                                   f"supported")
    movable = [j for j in path if j.type != "fixed"]
    n = len(movable)
    names = tuple(j.name for j in movable)
    label = (f"urdf ({model.source}, chain {base} → {tip}: "
             f"{', '.join(names) or 'no movable joints'})")
    speed = np.array([j.velocity or DEFAULT_VELOCITY for j in movable])
    limits = JointLimits(np.array([j.lower for j in movable]), np.array([j.upper for j in movable]),
                         speed, ACCELERATION_PER_VELOCITY * speed if acceleration is None
                         else np.asarray(acceleration, dtype=float))
    units = ["m" if j.type == "prismatic" else "rad" for j in movable]
    locked = Lock.resolve(lock, names, limits, f"urdf ({model.source}, chain {base} → {tip})", units)
    task = locked.task(task, label)
    q = symbols(n)
    origins: list = []
    T = joint_chain(q, [j.joint for j in path], origins=origins)  # type: ignore[misc]
    if params is None:
        params = {"urdf": str(urdf), "base": base, "tip": tip, "task": task}
        if task == "pose" and reference is not None:
            params["reference"] = reference
    return chain_robot(name or f"urdf:{model.name}", q, T, task=task, model=label,
                       joint_names=names, skeleton=skeleton_of(origins), limits=limits,
                       params=params, named_configurations=named_configurations,
                       reference=reference, lock=locked, tool=tool, units=units)


@catalog_model("urdf", {"urdf": ModelParameter(None, "path of the URDF file", "any"),
                        "base": ModelParameter(None, "base link (default: the root link)", "any"),
                        "tip": ModelParameter(None, "tip link (default: the only leaf link)", "any"),
                        "task": ModelParameter(None, "position (3 joints) or pose (6 joints); "
                                                     "default from the joint count", "any"),
                        "reference": ModelParameter(None, "where the orientation chart is centred "
                                                          "(n joint values, default q = 0)", "any"),
                        **MODIFIER_PARAMETERS},
               "serial chain between two links of a URDF file")
def urdf_model(urdf: object = None, base: object = None, tip: object = None,
               task: object = None, reference: object = None, lock: object = None,
               tool: object = None) -> Robot:
    """The catalog entry ``urdf``: see :func:`load_urdf`."""
    if urdf is None:
        raise InvalidRobotSpec("robot urdf: urdf is required (the path of a URDF file)")
    return load_urdf(urdf, base, tip, task, reference, lock, tool)  # type: ignore[arg-type]
