"""The robot catalog: every model by name, and :func:`make_robot`.

The models are builder functions marked with
:func:`~feasplan.robots.spec.catalog_model` in :mod:`.models` and :mod:`.urdf`; this module
lists them explicitly (no registration by import side effect). :func:`register` adds a
model of your own.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ..errors import InvalidRobotSpec, did_you_mean
from . import models, urdf
from .robot import Robot
from .spec import CatalogEntry, check_parameter, parse_robot_spec

__all__ = ["catalog", "make_robot", "register"]

_CATALOG: dict[str, CatalogEntry] = {
    build.catalog_entry.name: build.catalog_entry  # type: ignore[attr-defined]
    for build in (models.planar2r, models.planar3r, models.elbow3, models.puma560, models.ur5,
                  models.dh, urdf.urdf_model)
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

    Raises:
        InvalidRobotSpec: unknown model or parameter, or a bad parameter value; the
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
    robot = entry.build(**values)
    robot.spec = {"model": name, **{k: values[k] for k in params}}
    return robot
