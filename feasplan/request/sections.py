"""The mappings a request takes — gains, waypoints, escape and pose goals — as pydantic
models: the one description of their keys and types, shared by problem files
(:mod:`feasplan.io.schema` builds on them) and the Python API (:func:`parse_section`).

The models check the *shape* (which keys, of which types); the values — lengths against
the robot, signs, ranges — are checked by the typed objects built from them
(:class:`~feasplan.request.settings.Gains`, :class:`~feasplan.request.path_spec.PathSpec`,
:class:`~feasplan.request.goals.EscapeGoal`, :class:`~feasplan.request.pose_goals.PoseGoal`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Literal, TypeVar, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictFloat, StrictInt, ValidationError

from ..errors import InvalidInput, did_you_mean
from ..util.arrays import short_repr
from .defaults import DEFAULT_GAIN_C, DEFAULT_GAIN_K, DEFAULT_GAIN_T, SERVO_CONDITION_NUMBER

__all__ = ["Number", "Vector", "Section", "GainsModel", "WaypointsModel", "EscapeModel", "EscapeGoalModel",
           "PoseGoalModel", "parse_section"]

Number = Annotated[Union[StrictInt, StrictFloat], Field(description="a number")]
Vector = list[Number]


class Section(BaseModel):
    """A mapping with known keys only, read-only once parsed."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class GainsModel(Section):
    """``verify.gains:`` — the Section 5 gains."""

    k: Number | Vector = Field(DEFAULT_GAIN_K, description=f"gain(s) k_i ≥ 0 [1/s]: one number or n "
                                                           f"numbers (default {DEFAULT_GAIN_K:g})")
    c: Number = Field(DEFAULT_GAIN_C, description=f"slope of k_n(t) = c·t ≥ 0 [1/s²] (default "
                                                  f"{DEFAULT_GAIN_C:g})")
    T: Number = Field(DEFAULT_GAIN_T, description=f"time at which k_n stops growing [s], > 0 (default "
                                                  f"{DEFAULT_GAIN_T:g})")


class WaypointsModel(Section):
    """``path: {waypoints: …}``."""

    waypoints: list[Vector] = Field(description="intermediate task points, K lists of m numbers")


class EscapeModel(Section):
    """``goal: {escape: …}`` — leave the singular region for ``κ ≤ condition_number``."""

    condition_number: Number = Field(SERVO_CONDITION_NUMBER, description="the largest condition number "
                                     "σ₁/σ_min of the geometric Jacobian at the end, > 1 (default "
                                     f"{SERVO_CONDITION_NUMBER:g}: MoveIt Servo's slow-down threshold)")
    direction: Vector | None = Field(None, description="task direction to move in (m numbers; default: "
                                                       "sign(a)·u_n, or u_n through the self-motion)")
    hold_orientation: StrictBool = Field(False, description="6-DOF: keep the tool orientation (default "
                                                            "false)")


class EscapeGoalModel(Section):
    """``goal: {escape: {condition_number: 17}}``."""

    escape: EscapeModel = Field(description="leave the singular region by the fastest exact motion that ends "
                                            "at rest where κ ≤ condition_number")


class PoseGoalModel(Section):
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


M = TypeVar("M", bound=Section)


def _plain(value: object) -> object:
    """numpy arrays and scalars as lists and floats; ``None`` entries of mappings dropped."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items() if v is not None}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def parse_section(model: type[M], data: object, field: str) -> M:
    """``data`` (a mapping; ``None`` values count as not given) as ``model``, or InvalidInput
    naming ``field`` (and the key), the value and what is allowed."""
    keys = tuple(model.model_fields)
    if not isinstance(data, Mapping):
        raise InvalidInput(f"{field}: must be a mapping, got {short_repr(data)}; allowed: a mapping with the keys "
                           f"{', '.join(keys)}", field=field)
    clean = _plain(data)
    try:
        return model.model_validate(clean)
    except ValidationError as exc:
        errors = exc.errors()
        e = next((e for e in errors if e["type"] == "extra_forbidden"), None) or errors[0]
        key = str(next((step for step in e["loc"] if isinstance(step, str)), ""))
        if e["type"] == "extra_forbidden":
            raise InvalidInput(f"{field}: unknown key {short_repr(key)}{did_you_mean(key, keys)}; allowed: "
                               f"{', '.join(keys)}", field=f"{field}.{key}") from None
        where = f"{field}.{key}" if key else field
        if e["type"] == "missing":
            raise InvalidInput(f"{where}: is required; allowed: {model.model_fields[key].description}",
                               field=where) from None
        allowed = model.model_fields[key].description if key in model.model_fields else ", ".join(keys)
        raise InvalidInput(f"{where}: {e['msg'].lower()}, got {short_repr(clean.get(key) if key else data)}; "
                           f"allowed: {allowed}", field=where) from None
