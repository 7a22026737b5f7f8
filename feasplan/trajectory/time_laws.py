r"""Time laws ``s(t)`` on ``[0, T]`` with ``ṡ`` and ``s̈``: the identity (formulas in ``t``),
a tabulated law (toppra's constant-acceleration pieces), a reversed law (an approach runs
the exit it reverses backwards) and a concatenation (phases on one time axis).

Units: ``t`` [s]; ``s`` in the path's parameter.
"""

from __future__ import annotations

import bisect
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

__all__ = ["TimeLaw", "IdentityTime", "ReversedLaw", "TabulatedTime", "ConcatenatedTime"]


class TimeLaw(ABC):
    """``s(t)`` on ``[0, duration]`` with ``ṡ``, ``s̈``; clamped outside."""

    duration: float

    @abstractmethod
    def evaluate(self, t: float) -> tuple[float, float, float]:
        """``(s, ṡ, s̈)`` at time ``t`` [s]."""

    def breakpoints(self) -> np.ndarray | None:
        """Times where ``s̈`` jumps (integrators should step onto them), or ``None``."""
        return None

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        """``(s, ṡ, s̈)`` at many times, shape ``(N, 3)``."""
        return np.array([self.evaluate(t) for t in np.ravel(ts)]).reshape(-1, 3)


@dataclass(frozen=True)
class IdentityTime(TimeLaw):
    """``s = t`` on ``[0, duration]``."""

    duration: float

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return min(max(float(t), 0.0), self.duration), 1.0, 0.0


@dataclass(frozen=True)
class ReversedLaw(TimeLaw):
    """``s_rev(t) = s(T − t)``, ``ṡ_rev = −ṡ(T − t)``: a time law played backwards."""

    law: TimeLaw

    @property
    def duration(self) -> float:  # type: ignore[override]
        return self.law.duration

    def evaluate(self, t: float) -> tuple[float, float, float]:
        s, sd, sdd = self.law.evaluate(self.law.duration - float(t))
        return s, -sd, sdd

    def breakpoints(self) -> np.ndarray | None:
        inner = self.law.breakpoints()
        return None if inner is None else (self.law.duration - inner)[::-1]

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        out = self.law.evaluate_many(self.law.duration - np.ravel(np.asarray(ts, float)))
        out[:, 1] *= -1
        return out


class TabulatedTime(TimeLaw):
    """A piecewise-constant-acceleration time law from grid values.

    Between consecutive grid times ``t_i`` the parameter follows
    ``s = s_i + ṡ_i τ + ½ s̈_i τ²`` — the form toppra's ``ParametrizeConstAccel``
    returns, exact for its output.

    Args:
        t: grid times, increasing, shape ``(N,)`` [s] (shifted to start at 0).
        s: parameter at the grid times, shape ``(N,)``.
        sd: ``ṡ`` at the grid times, shape ``(N,)``.
    """

    def __init__(self, t: np.ndarray, s: np.ndarray, sd: np.ndarray) -> None:
        self.t = np.asarray(t, dtype=float) - float(np.asarray(t, dtype=float)[0])  # start at 0
        self.s = np.asarray(s, dtype=float)
        self.sd = np.asarray(sd, dtype=float)
        dt = np.diff(self.t)
        self.sdd = np.where(dt > 0, np.diff(self.sd) / np.where(dt > 0, dt, 1.0), 0.0)
        self.duration = float(self.t[-1] - self.t[0])
        self._tlist = self.t.tolist()
        self._t0, self._t1, self._last = float(self.t[0]), float(self.t[-1]), self.t.size - 2

    def evaluate(self, t: float) -> tuple[float, float, float]:
        t = min(max(float(t), self._t0), self._t1)
        i = min(max(bisect.bisect_right(self._tlist, t) - 1, 0), self._last)
        tau = t - self._tlist[i]
        a = self.sdd[i]
        return (self.s[i] + self.sd[i] * tau + 0.5 * a * tau * tau, self.sd[i] + a * tau, a)

    def breakpoints(self) -> np.ndarray:
        return self.t - self.t[0]

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        t = np.clip(np.ravel(np.asarray(ts, float)), self._t0, self._t1)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self._last)
        tau = t - self.t[i]
        a = self.sdd[i]
        return np.c_[self.s[i] + self.sd[i] * tau + 0.5 * a * tau * tau, self.sd[i] + a * tau, a]


class ConcatenatedTime(TimeLaw):
    """Time laws one after the other, for a :class:`ConcatenatedPath`: during phase ``k``
    (from ``t_k``, the sum of the durations before it) ``s = k + s_k(t − t_k)``.

    Each law must run over ``[0, 1]``; the phases of a plan start and end at rest, so
    ``ṡ`` is continuous across them (``s̈`` may jump: the boundaries are breakpoints).
    """

    def __init__(self, laws: list[TimeLaw]) -> None:
        self.laws = tuple(laws)
        self.starts = np.concatenate([[0.0], np.cumsum([law.duration for law in laws])])
        self.duration = float(self.starts[-1])

    def _phase(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(np.ravel(np.asarray(ts, dtype=float)), 0.0, self.duration)
        k = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.laws) - 1)
        return k, t - self.starts[k]

    def evaluate(self, t: float) -> tuple[float, float, float]:
        row = self.evaluate_many(np.array([t]))[0]
        return float(row[0]), float(row[1]), float(row[2])

    def evaluate_many(self, ts: np.ndarray) -> np.ndarray:
        k, local = self._phase(ts)
        out = np.zeros((k.size, 3))
        for i, law in enumerate(self.laws):
            mask = k == i
            if mask.any():
                out[mask] = law.evaluate_many(local[mask])
                out[mask, 0] += i
        return out

    def breakpoints(self) -> np.ndarray:
        points = [self.starts]
        for start, law in zip(self.starts[:-1], self.laws):
            inner = law.breakpoints()
            if inner is not None:
                points.append(start + np.asarray(inner, dtype=float))
        return np.unique(np.concatenate(points))
