"""The robot catalog and robot specifications.

A robot *spec* is a catalog name plus parameters, accepted everywhere a robot is:

- in Python: ``make_robot("planar2r", l1=1.0, l2=0.6)`` or
  ``make_robot({"model": "planar2r", "l1": 1.0})``;
- on the command line: ``planar2r:l1=1,l2=0.6``;
- in a problem file: ``robot: planar2r`` or ``robot: {model: planar2r, l2: 0.6}``.

Models register themselves with :func:`register`; each declares its parameters with
their defaults so that unknown names and bad values are rejected with the allowed set.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InvalidRobotSpec, did_you_mean
from .robot import JointLimits, Robot, symbols

__all__ = ["ModelParameter", "CatalogEntry", "register", "catalog", "make_robot",
           "parse_robot_spec", "planar2r"]


@dataclass(frozen=True)
class ModelParameter:
    """One parameter of a catalog model.

    Attributes:
        default: the value used when the spec omits it.
        doc: one line, with units in brackets.
        kind: ``"length"`` (finite, > 0), ``"real"`` (finite) or ``"any"`` (checked by
            the model's builder).
    """

    default: object
    doc: str
    kind: str = "length"


@dataclass(frozen=True)
class CatalogEntry:
    """A named model: its builder, parameters and a one-line description."""

    name: str
    build: Callable[..., Robot]
    parameters: Mapping[str, ModelParameter]
    description: str


_CATALOG: dict[str, CatalogEntry] = {}


def register(name: str, parameters: Mapping[str, ModelParameter], description: str):
    """Decorator registering ``build(**params) -> Robot`` under ``name``."""

    def deco(build: Callable[..., Robot]) -> Callable[..., Robot]:
        _CATALOG[name] = CatalogEntry(name, build, dict(parameters), description)
        return build

    return deco


def catalog() -> dict[str, CatalogEntry]:
    """The registered models by name."""
    _load_models()
    return dict(_CATALOG)


def _load_models() -> None:
    # Models in other modules register on import; import them lazily to keep this light.
    from . import models  # noqa: F401


def parse_robot_spec(text: str) -> tuple[str, dict[str, object]]:
    """Parse ``"name:key=value,key=value"`` into ``(name, {key: value})``.

    Values are parsed as floats where they look like numbers, else kept as strings.
    """
    if not isinstance(text, str) or not text.strip():
        raise InvalidRobotSpec(f"robot spec must be a non-empty string like 'planar2r:l1=1,l2=0.6', got {text!r}")
    name, _, rest = text.strip().partition(":")
    params: dict[str, object] = {}
    if rest.strip():
        for item in rest.split(","):
            key, eq, value = item.partition("=")
            if not eq or not key.strip():
                raise InvalidRobotSpec(f"robot spec {text!r}: expected key=value, got {item!r}")
            value = value.strip()
            try:
                params[key.strip()] = float(value)
            except ValueError:
                params[key.strip()] = value
    return name.strip(), params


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
    models = catalog()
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
        values[key] = _check_parameter(name, key, value, entry.parameters[key])
    for key, p in entry.parameters.items():
        values.setdefault(key, p.default)
    return entry.build(**values)


def _check_parameter(model: str, key: str, value: object, p: ModelParameter) -> object:
    if p.kind == "any":
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InvalidRobotSpec(f"robot {model}: parameter {key} must be a number ({p.doc}), got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InvalidRobotSpec(f"robot {model}: parameter {key} must be finite, got {value}")
    if p.kind == "length" and value <= 0:
        raise InvalidRobotSpec(f"robot {model}: parameter {key} must be a positive length [m], got {value}")
    return value


# -- the paper's robot -------------------------------------------------------------------

@register("planar2r", {"l1": ModelParameter(1.0, "first link length [m]"),
                       "l2": ModelParameter(1.0, "second link length [m]")},
          "planar 2R arm, task (x, y); the paper's example (singular at q2 = 0 and q2 = π)")
def planar2r(l1: float = 1.0, l2: float = 1.0) -> Robot:
    """Planar 2R arm: ``x = (l1 cos q1 + l2 cos(q1+q2), l1 sin q1 + l2 sin(q1+q2))``.

    Singular where ``sin q2 = 0``: stretched (``q2 = 0``, reach ``l1 + l2``) and folded
    (``q2 = π``, reach ``|l1 − l2|``).
    """
    q = symbols(2)
    x = ca.vertcat(l1 * ca.cos(q[0]) + l2 * ca.cos(q[0] + q[1]),
                   l1 * ca.sin(q[0]) + l2 * ca.sin(q[0] + q[1]))
    limits = JointLimits(np.full(2, -2 * np.pi), np.full(2, 2 * np.pi),
                         np.full(2, 2.0), np.full(2, 20.0))
    return Robot("planar2r", q, x, ("q1", "q2"), ("x [m]", "y [m]"), limits,
                 params={"l1": l1, "l2": l2},
                 named_configurations={"stretched": [0.0, 0.0], "folded": [0.0, np.pi]})
