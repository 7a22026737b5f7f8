"""Joint limits: the one limit type of feasplan (robots, requests and planning stages)."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..errors import InvalidInput
from ..util.arrays import as_vector

__all__ = ["JointLimits", "LIMIT_FIELDS", "LIMIT_RANGES"]

LIMIT_FIELDS = {
    "velocity": ("joint_velocity", "rad/s"),
    "acceleration": ("joint_acceleration", "rad/s²"),
    "jerk": ("joint_jerk", "rad/s³"),
}
"""The symmetric limits: attribute → (problem-file key under ``limits:``, unit)."""

LIMIT_RANGES = {
    "velocity": (1e-3, 1e3),
    "acceleration": (1e-3, 1e5),
    "jerk": (1e-2, 1e8),
}
"""What the physics of a robot arm allows each limit to be [rad/s], [rad/s²], [rad/s³] (or
[m/…] for a prismatic joint): beyond it the numbers are typing errors (1e−9, 1e300) and the
timing stages fail or never end. Arms: 0.5–7 rad/s, 5–50 rad/s², 10²–10⁴ rad/s³."""


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Joint limits, one entry per joint (read-only arrays).

    Attributes:
        position_lower: lowest joint position, shape ``(n,)`` [rad] or [m]; ``-inf`` if none.
        position_upper: highest joint position, shape ``(n,)``; ``+inf`` if none.
        velocity: ``|q̇_i| ≤ velocity_i``, shape ``(n,)`` [rad/s], or ``None``: not limited
            (a track is then not checked against a speed limit; an exit or an approach
            needs one).
        acceleration: ``|q̈_i| ≤ acceleration_i``, shape ``(n,)`` [rad/s²].
        jerk: ``|q⃛_i| ≤ jerk_i``, shape ``(n,)`` [rad/s³], or ``None`` (then toppra times the
            motion; with jerk limits ruckig does).

    Raises:
        InvalidInput: a bound is not ``n`` positive finite numbers (the message names it as
            ``limits.joint_velocity`` and so on), or ``position_lower > position_upper``.
    """

    position_lower: np.ndarray
    position_upper: np.ndarray
    velocity: np.ndarray | None
    acceleration: np.ndarray
    jerk: np.ndarray | None = None

    def __post_init__(self) -> None:
        lower = np.array(self.position_lower, dtype=float).reshape(-1)
        upper = np.array(self.position_upper, dtype=float).reshape(-1)
        n = lower.size
        if upper.size != n or np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower > upper):
            raise InvalidInput(f"joint position limits need lower ≤ upper, {n} each; got {lower.tolist()} "
                               f"and {upper.tolist()}", field="limits")
        for arr in (lower, upper):
            arr.setflags(write=False)
        object.__setattr__(self, "position_lower", lower)
        object.__setattr__(self, "position_upper", upper)
        for attr, (key, unit) in LIMIT_FIELDS.items():
            value = getattr(self, attr)
            if value is None and attr == "acceleration":
                raise InvalidInput("limits.joint_acceleration: is required", field="limits.joint_acceleration")
            if value is not None:
                vector = as_vector(value, n, f"limits.{key}", positive=True,
                                   allowed=f"{n} positive finite numbers [{unit}]")
                low, high = LIMIT_RANGES[attr]
                bad = np.flatnonzero((vector < low) | (vector > high))
                if bad.size:
                    raise InvalidInput(f"limits.{key}: {vector[bad[0]]:g} [{unit}] (joint {bad[0] + 1}) is outside "
                                       f"what an arm can have; allowed: {low:g} … {high:g} [{unit}]",
                                       field=f"limits.{key}")
                object.__setattr__(self, attr, vector)

    @property
    def n_joints(self) -> int:
        """Number of joints ``n``."""
        return int(self.position_lower.size)

    @classmethod
    def uniform(cls, n: int, velocity: float, acceleration: float,
                position: tuple[float, float] = (-np.inf, np.inf)) -> JointLimits:
        """The same limits on every joint."""
        return cls(np.full(n, position[0]), np.full(n, position[1]),
                   np.full(n, float(velocity)), np.full(n, float(acceleration)))

    def replace(self, **changes: object) -> JointLimits:
        """A copy with some fields replaced (checked like the constructor's).

        ``velocity=None`` and ``jerk=None`` remove that limit.
        """
        names = [f.name for f in fields(self)]
        unknown = sorted(set(changes) - set(names))
        if unknown:
            raise InvalidInput(f"unknown joint limit {unknown[0]!r}; allowed: {', '.join(names)}")
        data = {name: getattr(self, name) for name in names}
        data.update(changes)
        return JointLimits(**data)  # type: ignore[arg-type]

    def within_position(self, q: np.ndarray, slack: float = 0.0) -> bool:
        """True if every joint of ``q`` (shape ``(..., n)``) lies within the position limits."""
        q = np.asarray(q)
        return bool(np.all(q >= self.position_lower - slack) and np.all(q <= self.position_upper + slack))

    def to_dict(self) -> dict[str, object]:
        """The limits under their problem-file keys (``None`` where not limited); the position
        bounds as ``joint_position: {lower, upper}`` when they are finite."""
        out: dict[str, object] = {key: (None if getattr(self, attr) is None else getattr(self, attr).tolist())
                                  for attr, (key, _) in LIMIT_FIELDS.items()}
        finite = np.all(np.isfinite(self.position_lower)) and np.all(np.isfinite(self.position_upper))
        out["joint_position"] = ({"lower": self.position_lower.tolist(), "upper": self.position_upper.tolist()}
                                 if finite else None)
        return out
