"""The robot catalog: every model by name, and :func:`make_robot`.

The models are builder functions marked with
:func:`~feasplan.robots.spec.catalog_model` in :mod:`.models`, :mod:`.arms` and :mod:`.urdf`; this module
lists them explicitly (no registration by import side effect). :func:`register` adds a
model of your own.

Every built-in model takes two more keys (:mod:`feasplan.robots.modifiers`), in the mapping
form of a spec:

- ``lock: {joint: value, …}``: joints held at constants [rad] or [m], by name or 1-based
  index (``{3: 0.0}`` or ``{"3": 0.0}``); ``q<i>`` always means joint ``i`` (the names of
  planar2r, planar3r, elbow3 and dh; the UR5's are UR's, ``shoulder_pan_joint`` …, the
  PUMA's ``waist`` …, :data:`~feasplan.robots.models.UR5_JOINT_NAMES`).
  They are substituted in the chain before the task map is built; the robot's joints, limits
  and named configurations are the free ones (a named configuration whose locked entries
  differ from the lock is dropped). The free joints must be as many as the task coordinates:
  ``{urdf: panda.urdf, task: pose, lock: {panda_joint3: 0.0}}`` is a square 6×6 Panda.
- ``tool: {xyz: [x, y, z], rpy: [r, p, y]}`` [m], [rad]: the tip frame becomes
  ``T(q) · Trans(xyz) Rot(rpy)`` (URDF rpy); for planar2r/planar3r an offset ``[dx, dy]`` in
  the last link's frame.

``robot.spec`` holds both in canonical JSON-ready form (``lock`` by joint name, ``tool`` with
both keys), so ``make_robot(robot.spec)`` rebuilds the same robot.
"""

from __future__ import annotations

import json
import os
from collections import OrderedDict
from collections.abc import Callable, Mapping

import numpy as np

from ..errors import InvalidRobotSpec, did_you_mean
from . import arms, models, urdf
from .modifiers import MODIFIER_PARAMETERS
from .robot import Robot
from .spec import CatalogEntry, check_parameter, parse_robot_spec

__all__ = ["catalog", "make_robot", "register", "NAMED_CONFIGURATIONS"]

NAMED_CONFIGURATIONS = {
    "planar2r": ("stretched", "folded"),
    "planar3r": ("stretched", "folded"),
    "elbow3": ("elbow", "shoulder", "folded"),
    "puma560": ("wrist", "elbow", "shoulder"),
    "ur5": ("wrist", "elbow", "shoulder"),
    "panda": ("elbow", "ready"),
    "iiwa14": ("elbow", "aligned", "ready"),
}
"""Each built-in model's named configurations (``q_singular: elbow``), for help texts without
building the robots (``tests/robots/test_catalog.py`` checks them against the built ones;
``elbow3`` has ``folded`` only when ``l2 ≠ l3``)."""

_CATALOG: dict[str, CatalogEntry] = {
    build.catalog_entry.name: build.catalog_entry  # type: ignore[attr-defined]
    for build in (models.planar2r, models.planar3r, models.elbow3, models.puma560, models.ur5,
                  arms.panda, arms.iiwa14, models.dh, urdf.urdf_model)
}


def catalog() -> dict[str, CatalogEntry]:
    """The models by name."""
    return dict(_CATALOG)


def register(build: Callable[..., Robot]) -> Callable[..., Robot]:
    """Add a builder marked with :func:`~feasplan.robots.spec.catalog_model` to the catalog
    (for models of your own); returns it."""
    entry = getattr(build, "catalog_entry", None)
    if not isinstance(entry, CatalogEntry):
        raise InvalidRobotSpec("register() needs a builder marked with @catalog_model(name, "
                               "parameters, description)")
    _CATALOG[entry.name] = entry
    return build


def make_robot(spec: object, **overrides: object) -> Robot:
    """Build a robot from a spec (a name, a ``"name:k=v"`` string, a mapping or a Robot).

    A mapping may hold ``lock`` and ``tool`` (see the module docstring).

    Raises:
        InvalidRobotSpec: unknown model or parameter, or a bad parameter value (``lock``,
            ``tool`` included; their messages name ``robot.lock`` and ``robot.tool``); the
            message lists what is allowed.
    """
    if isinstance(spec, Robot):
        if overrides:
            raise InvalidRobotSpec("parameters cannot be applied to an already built Robot")
        return spec
    if isinstance(spec, str):
        name, params = parse_robot_spec(spec)
    elif isinstance(spec, Mapping):
        params = dict(spec)
        if "model" not in params and "urdf" in params:
            name = "urdf"
        else:
            name = params.pop("model", None)
        if not isinstance(name, str):
            raise InvalidRobotSpec(f"robot: 'model' must name a catalog model, got {name!r}; "
                                   f"models: {', '.join(sorted(catalog()))}")
    else:
        raise InvalidRobotSpec(f"robot must be a model name, 'name:key=value,...' or a mapping, got {spec!r}")
    params.update(overrides)
    models = _CATALOG
    if name not in models:
        raise InvalidRobotSpec(f"unknown robot model {name!r}{did_you_mean(name, models)}; "
                               f"models: {', '.join(sorted(models))}")
    entry = models[name]
    values: dict[str, object] = {}
    for key, value in params.items():
        if key not in entry.parameters:
            allowed = ", ".join(entry.parameters) or "none"
            raise InvalidRobotSpec(f"robot {name}: unknown parameter {key!r}"
                                   f"{did_you_mean(key, entry.parameters)}; allowed: {allowed}")
        values[key] = check_parameter(name, key, value, entry.parameters[key])
    for key, p in entry.parameters.items():
        values.setdefault(key, p.default)
    key = _cache_key(name, {k: values[k] for k in params})
    if key is not None and key in _BUILT:
        _BUILT.move_to_end(key)
        return _BUILT[key]
    robot = entry.build(**values)
    spec = {"model": name, **{k: values[k] for k in params}}
    for mod in MODIFIER_PARAMETERS:  # canonical, JSON-ready: lock by joint name, tool in full
        if mod in spec and mod in robot.params:
            spec[mod] = robot.params[mod]
    robot.spec = spec
    if key is not None:
        _BUILT[key] = robot
        while len(_BUILT) > ROBOT_CACHE_SIZE:
            _BUILT.popitem(last=False)
    return robot


ROBOT_CACHE_SIZE = 32
"""Robots kept by :func:`make_robot`, the least recently used dropped first: a batch builds the
same robot for every problem (the loader, the request, a worker each), and a UR5 costs
~36 ms, a 2R 2.4 ms."""

_BUILT: OrderedDict[str, Robot] = OrderedDict()


def _cache_key(name: str, given: Mapping[str, object]) -> str | None:
    """What identifies a build: the model and its given parameters as canonical JSON, with a
    URDF file's size and modification time (an edited file is read again); ``None`` (no
    caching) for values JSON cannot hold."""
    try:
        text = json.dumps({"model": name, **given}, sort_keys=True, default=_plain_value)
    except (TypeError, ValueError):
        return None
    urdf = given.get("urdf")
    if isinstance(urdf, (str, os.PathLike)):
        try:
            info = os.stat(urdf)
        except OSError:
            return None  # the build reports the missing file
        text += f"|{os.path.abspath(urdf)}|{info.st_size}|{info.st_mtime_ns}"
    return text


def _plain_value(value: object) -> object:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(type(value).__name__)
