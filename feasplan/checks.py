"""One named, bounded check of a plan, and the slack every joint-limit check allows.

A :class:`Check` is what the verification (and any other stage that measures a plan)
reports: *what* was measured, its value, the bound it must respect, the unit of both and
whether it passed. A plan's verdict is the list of its checks (:mod:`.planning.verify`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Check", "LIMIT_SLACK"]

LIMIT_SLACK = 1e-3
"""Relative slack on every joint limit check: a velocity, acceleration or jerk passes when
``|value| ≤ (1 + LIMIT_SLACK)·limit``. It covers the discretisation of toppra's grid and of
the dense sampling, not a licence to exceed the limits."""


@dataclass(frozen=True)
class Check:
    """One measured quantity against its bound.

    Attributes:
        name: identifier, ``snake_case`` (``task_error``, ``joint_velocity``, …).
        value: the measured value, in ``unit``.
        bound: the largest allowed value (for ``integration``: the time to reach), in ``unit``.
        unit: e.g. ``"m"``, ``"rad"``, ``"rad/s"``, ``"s"``; ``"×limit"`` for a ratio to a
            limit; ``""`` when unit-free.
        passed: whether the check holds.
        note: what went wrong, when a value and a bound do not say it (e.g. why an
            integration stopped); ``""`` otherwise.
    """

    name: str
    value: float
    bound: float
    unit: str
    passed: bool
    note: str = ""
    subject: str = ""

    @classmethod
    def at_most(cls, name: str, value: float, bound: float, unit: str = "", subject: str = "") -> Check:
        """``value ≤ bound`` (a NaN value fails); ``subject`` names what was measured where
        that helps (``"joint q2"``)."""
        value, bound = float(value), float(bound)
        return cls(name, value, bound, unit, bool(value <= bound), subject=subject)

    @property
    def label(self) -> str:
        """The name in words (``"task error"``)."""
        return self.name.replace("_", " ")

    def describe(self) -> str:
        """One phrase in plain words, with units: ``"task error 2.1e-05 m exceeds the allowed
        1e-06 m"``, ``"joint q2 would need 5.12 × its velocity limit (allowed 1.001 ×)"``,
        ``"the motion ends 1.9e-05 rad from the singular configuration (allowed 1e-06 rad)"``."""
        if not self.passed and self.note:
            return self.note
        value = "nan" if math.isnan(self.value) else f"{self.value:.3g}"
        if self.unit.startswith("×"):
            what = self.label.replace("joint ", "", 1)
            who = self.subject or "a joint"
            verb = "needs" if self.passed else "would need"
            return f"{who} {verb} {value} × its {what} limit (allowed {self.bound:.4g} ×)"
        unit = f" {self.unit}" if self.unit else ""
        if self.name == "arrival":
            return f"the motion ends {value}{unit} from the singular configuration (allowed {self.bound:.3g}{unit})"
        if self.name == "joint_position":
            who = self.subject or "a joint"
            return f"{who} goes {value}{unit} beyond its position limits (allowed {self.bound:.3g}{unit})"
        verb = "is within the allowed" if self.passed else "exceeds the allowed"
        return f"{self.label} {value}{unit} {verb} {self.bound:.3g}{unit}"

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: ``value``, ``bound``, ``unit``, ``passed`` (and ``note`` if any)."""
        out: dict[str, object] = {"value": self.value, "bound": self.bound, "unit": self.unit,
                                  "passed": self.passed}
        if self.note:
            out["note"] = self.note
        return out
