"""Robot specifications: how a catalog model declares its parameters, and spec strings.

A robot *spec* is a catalog name plus parameters, accepted everywhere a robot is:

- in Python: ``make_robot("planar2r", l1=1.0, l2=0.6)`` or
  ``make_robot({"model": "planar2r", "l1": 1.0})``;
- on the command line: ``planar2r:l1=1,l2=0.6``;
- in a problem file: ``robot: planar2r`` or ``robot: {model: planar2r, l2: 0.6}``.

A model is a builder function ``build(**params) -> Robot`` marked with
:func:`catalog_model`, which declares its parameters with their defaults so that unknown
names and bad values are rejected with the allowed set. The catalog itself
(:mod:`feasplan.robots.catalog`) lists the marked builders explicitly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidRobotSpec
from .robot import Robot

__all__ = ["ModelParameter", "CatalogEntry", "catalog_model", "parse_robot_spec",
           "check_parameter"]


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


def catalog_model(name: str, parameters: Mapping[str, ModelParameter], description: str):
    """Mark ``build(**params) -> Robot`` as the catalog model ``name``.

    The builder is returned unchanged, with its :class:`CatalogEntry` as the attribute
    ``catalog_entry``; nothing is registered anywhere (the catalog names its models).
    """

    def mark(build: Callable[..., Robot]) -> Callable[..., Robot]:
        build.catalog_entry = CatalogEntry(name, build, dict(parameters), description)  # type: ignore[attr-defined]
        return build

    return mark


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


def check_parameter(model: str, key: str, value: object, p: ModelParameter) -> object:
    """``value`` checked against the parameters kind (a float for numbers)."""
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
