r"""Task-space trajectories ``ξ(t)`` with exact derivatives.

Every trajectory is a *path* composed with a *time law*: ``ξ(t) = P(s(t))`` with a path
``P(s)`` given with its derivatives ``P'``, ``P''`` in its own parameter ``s`` and a time
law ``s(t)`` with ``ṡ``, ``s̈``. Then

.. math::  \dot ξ = P'(s)\,\dot s, \qquad \ddot ξ = P''(s)\,\dot s^2 + P'(s)\,\ddot s.

A trajectory written as formulas in ``t`` is the special case ``s = t``. Keeping the two
apart matters at a singularity (docs/method.md §6): the controllers evaluate the law in the path
parameter, ``w(t) = ṡ(t)·w_s(q, s(t))``, which stays regular when the robot starts from rest
in joint space (``ṡ(0) = 0``).

Units: ``t`` [s]; task coordinates in the robot's task units.
"""

from __future__ import annotations

import bisect
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InvalidFormula, InvalidInput
from ..util.arrays import as_scalar, is_number, short_repr
from ..util.fastcall import FastCall

__all__ = [
    "ReferenceSample", "Path", "CasadiPath", "FormulaPath", "SplinePath", "ConstantPath", "ConcatenatedPath",
    "TimeLaw", "ConcatenatedTime",
    "IdentityTime", "ReversedLaw", "TabulatedTime", "Trajectory", "formula_trajectory",
]


@dataclass(frozen=True)
class ReferenceSample:
    """The reference at one time.

    Attributes:
        t: time [s].
        s: path parameter.
        x: ``ξ``, shape ``(m,)``.
        x_s: ``P'(s)``, shape ``(m,)``.
        x_ss: ``P''(s)``, shape ``(m,)``.
        sd: ``ṡ`` [1/s].
        sdd: ``s̈`` [1/s²].
    """

    t: float
    s: float
    x: np.ndarray
    x_s: np.ndarray
    x_ss: np.ndarray
    sd: float
    sdd: float

    @property
    def xd(self) -> np.ndarray:
        """``ξ̇ = P'ṡ``, shape ``(m,)``."""
        return self.x_s * self.sd

    @property
    def xdd(self) -> np.ndarray:
        """``ξ̈ = P''ṡ² + P's̈``, shape ``(m,)``."""
        return self.x_ss * self.sd**2 + self.x_s * self.sdd


class Path(ABC):
    """A task-space path ``P(s)`` on ``[s_start, s_end]`` with derivatives in ``s``."""

    s_start: float = 0.0
    s_end: float = 1.0

    @property
    @abstractmethod
    def dim(self) -> int:
        """Number of task coordinates ``m``."""

    @abstractmethod
    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(P, P', P'')`` at ``s``, each shape ``(m,)``."""

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(P, P', P'')`` at many ``s``, each shape ``(N, m)``."""
        rows = [self.evaluate(float(si)) for si in np.ravel(s)]
        return tuple(np.array([r[k] for r in rows]).reshape(len(rows), self.dim) for k in range(3))

    def third_derivative_many(self, s: np.ndarray) -> np.ndarray:
        """``P'''`` at many ``s``, shape ``(N, m)`` (default: central differences of ``P''``)."""
        s = np.ravel(np.asarray(s, dtype=float))
        h = 1e-5 * (self.s_end - self.s_start)
        lo = np.clip(s - h, self.s_start, self.s_end)
        hi = np.clip(s + h, self.s_start, self.s_end)
        return (self.evaluate_many(hi)[2] - self.evaluate_many(lo)[2]) / (hi - lo)[:, None]


class CasadiPath(Path):
    """A path given as a casadi expression of a scalar symbol; derivatives by AD.

    Args:
        expr: casadi ``SX`` of shape ``(m, 1)``.
        symbol: the scalar parameter symbol.
        s_start, s_end: the parameter interval.
        order: how many derivatives to build (at least 3: ``P'''`` is used for the
            limit forms at a singular end).
    """

    def __init__(self, expr: ca.SX, symbol: ca.SX, s_start: float = 0.0, s_end: float = 1.0,
                 order: int = 3) -> None:
        derivs = [expr]
        for _ in range(order):
            derivs.append(ca.jacobian(derivs[-1], symbol))
        self._fun = ca.Function("path", [symbol], derivs)
        self._fast = FastCall(self._fun)
        self._three = ca.Function("path_to_second", [symbol], derivs[:3])  # what evaluate_many needs
        self._dim = int(expr.shape[0])
        self.s_start, self.s_end = float(s_start), float(s_end)

    @property
    def dim(self) -> int:
        return self._dim

    def derivatives(self, s: float) -> list[np.ndarray]:
        """``[P, P', …, P^(order)]`` at ``s``, each shape ``(m,)``."""
        return [v.ravel() for v in self._fast(float(s))]

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = self.derivatives(s)
        return d[0], d[1], d[2]

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.ravel(np.asarray(s, dtype=float))
        out = self._three.map(s.size)(s.reshape(1, -1))
        return tuple(np.asarray(out[k]).T.reshape(s.size, self._dim) for k in range(3))


class FormulaPath(CasadiPath):
    """A path from user formulas in one variable (whitelist-parsed, never ``eval``).

    Args:
        formulas: one formula string per task coordinate, e.g. ``["2 - t^2", "0"]``.
        variable: the variable name used in the formulas.
        s_start, s_end: the interval.
    """

    def __init__(self, formulas: Sequence[str | float], variable: str = "t", s_start: float = 0.0,
                 s_end: float = 1.0) -> None:
        from .formula import parse_formula

        if isinstance(formulas, str) or not isinstance(formulas, Sequence) or not formulas:
            raise InvalidInput(f"trajectory.x: must be a list of formulas, got {short_repr(formulas)}",
                               field="trajectory.x")
        sym = ca.SX.sym(variable)
        exprs, texts = [], []
        for i, text in enumerate(formulas):
            field = f"trajectory.x[{i}]"
            if is_number(text):
                if not np.isfinite(float(text)):
                    raise InvalidInput(f"{field}: must be finite, got {short_repr(text)}; allowed: a formula "
                                       f"in {variable} or a finite number", field=field)
                text = str(text) if isinstance(text, (int, np.integer)) else repr(float(text))
            if not isinstance(text, str):
                raise InvalidInput(f"{field}: must be a formula (a string) or a number, got "
                                   f"{short_repr(text)}; allowed: a formula in {variable} such as "
                                   "'2 - t^2'", field=field)
            try:
                exprs.append(parse_formula(text, variable=variable, symbol=sym))
            except InvalidFormula as err:
                raise err.under(field) from None
            texts.append(text)
        self.formulas = tuple(texts)
        super().__init__(ca.vertcat(*exprs), sym, s_start, s_end)


class SplinePath(Path):
    """A path through samples: a scipy B-spline ``P(s)`` of degree ``k`` (default 5).

    Args:
        s: increasing parameter samples, shape ``(N,)``.
        x: samples, shape ``(N, m)``.
        k: spline degree (≥ 3 so that ``P''`` is continuous).
    """

    def __init__(self, s: np.ndarray, x: np.ndarray, k: int = 5) -> None:
        from scipy.interpolate import make_interp_spline

        s = np.asarray(s, dtype=float)
        x = np.asarray(x, dtype=float)
        if s.ndim != 1 or x.ndim != 2 or x.shape[0] != s.size or np.any(np.diff(s) <= 0):
            raise InvalidInput(f"spline samples need increasing s (N,) and x (N, m); got {s.shape}, {x.shape}")
        k = min(k, s.size - 1)
        self._spl = make_interp_spline(s, x, k=k)
        self._d1 = self._spl.derivative(1)
        self._d2 = self._spl.derivative(2) if k >= 2 else None
        self._d3 = self._spl.derivative(3) if k >= 3 else None
        self.s_start, self.s_end = float(s[0]), float(s[-1])
        self._dim = x.shape[1]

    @property
    def dim(self) -> int:
        return self._dim

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = min(max(float(s), self.s_start), self.s_end)
        d2 = self._d2(s) if self._d2 is not None else np.zeros(self._dim)
        return np.asarray(self._spl(s)), np.asarray(self._d1(s)), np.asarray(d2)

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.clip(np.ravel(np.asarray(s, dtype=float)), self.s_start, self.s_end)
        d2 = self._d2(s) if self._d2 is not None else np.zeros((s.size, self._dim))
        return np.asarray(self._spl(s)), np.asarray(self._d1(s)), np.asarray(d2)

    def third_derivative_many(self, s: np.ndarray) -> np.ndarray:
        s = np.clip(np.ravel(np.asarray(s, dtype=float)), self.s_start, self.s_end)
        return np.asarray(self._d3(s)) if self._d3 is not None else np.zeros((s.size, self._dim))


class ConstantPath(Path):
    """``P(s) = x`` for ``s ∈ [0, 1]``: the task path of a self-motion (the pose is fixed)."""

    def __init__(self, x: np.ndarray) -> None:
        self._x = np.asarray(x, dtype=float).copy()
        self.s_start, self.s_end = 0.0, 1.0

    @property
    def dim(self) -> int:
        return int(self._x.size)

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        zero = np.zeros_like(self._x)
        return self._x.copy(), zero, zero.copy()

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = np.ravel(s).size
        return np.tile(self._x, (n, 1)), np.zeros((n, self.dim)), np.zeros((n, self.dim))

    def third_derivative_many(self, s: np.ndarray) -> np.ndarray:
        return np.zeros((np.ravel(s).size, self.dim))


def _piece(s: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Piece index and local parameter of a global parameter on ``[0, count]`` (a boundary
    belongs to the piece it starts)."""
    s = np.clip(np.ravel(np.asarray(s, dtype=float)), 0.0, float(count))
    k = np.minimum(np.floor(s).astype(int), count - 1)
    return k, s - k


class ConcatenatedPath(Path):
    """Paths one after the other: piece ``k`` (on ``[0, 1]``) is ``s ∈ [k, k + 1]``.

    Derivatives in ``s`` are the pieces' own (each piece has unit length). Used for plans
    made of phases (a self-motion, then an exit), task paths and joint paths alike.
    """

    def __init__(self, pieces: list[Path]) -> None:
        if not pieces or any((p.s_start, p.s_end) != (0.0, 1.0) for p in pieces):
            raise InvalidInput("ConcatenatedPath needs paths on [0, 1]")
        if len({p.dim for p in pieces}) != 1:
            raise InvalidInput("ConcatenatedPath needs paths of one dimension")
        self.pieces = tuple(pieces)
        self.s_start, self.s_end = 0.0, float(len(pieces))

    @property
    def dim(self) -> int:
        return self.pieces[0].dim

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k, local = _piece(np.array([s]), len(self.pieces))
        return self.pieces[int(k[0])].evaluate(float(local[0]))

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k, local = _piece(s, len(self.pieces))
        out = [np.zeros((k.size, self.dim)) for _ in range(3)]
        for i, piece in enumerate(self.pieces):
            mask = k == i
            if mask.any():
                for arr, value in zip(out, piece.evaluate_many(local[mask])):
                    arr[mask] = value
        return out[0], out[1], out[2]

    def third_derivative_many(self, s: np.ndarray) -> np.ndarray:
        k, local = _piece(s, len(self.pieces))
        out = np.zeros((k.size, self.dim))
        for i, piece in enumerate(self.pieces):
            mask = k == i
            if mask.any():
                out[mask] = piece.third_derivative_many(local[mask])
        return out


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


@dataclass(frozen=True)
class Trajectory:
    """``ξ(t) = P(s(t))`` on ``[0, duration]``.

    Attributes:
        path: the task-space path ``P(s)``.
        time_law: ``s(t)``.
    """

    path: Path
    time_law: TimeLaw

    @property
    def duration(self) -> float:
        """Length of the time interval [s]."""
        return float(self.time_law.duration)

    @property
    def dim(self) -> int:
        """Number of task coordinates."""
        return self.path.dim

    def sample(self, t: float) -> ReferenceSample:
        """The reference at time ``t`` (clamped to ``[0, duration]``)."""
        s, sd, sdd = self.time_law.evaluate(t)
        x, x_s, x_ss = self.path.evaluate(s)
        return ReferenceSample(float(t), s, x, x_s, x_ss, sd, sdd)

    def __call__(self, t: float) -> np.ndarray:
        """``ξ(t)``, shape ``(m,)``."""
        return self.sample(t).x

    def sample_many(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(ξ, ξ̇, ξ̈)`` at times ``ts``, each shape ``(N, m)``."""
        law = self.time_law.evaluate_many(ts)
        x, x_s, x_ss = self.path.evaluate_many(law[:, 0])
        sd, sdd = law[:, 1:2], law[:, 2:3]
        return x, x_s * sd, x_ss * sd**2 + x_s * sdd

    def reversed(self) -> Trajectory:
        """The same motion run backwards in time, ``ξ_rev(t) = ξ(T − t)`` (an approach is the
        exit it reverses, docs/method.md §6)."""
        return Trajectory(self.path, ReversedLaw(self.time_law))


def formula_trajectory(formulas: Sequence[str | float], duration: float, variable: str = "t") -> Trajectory:
    """``ξ(t)`` from formulas in ``t`` on ``[0, duration]`` (e.g. ``["2 - t^2", "0"]``).

    Raises:
        InvalidFormula: a formula breaks the grammar (``err.field = "trajectory.x[i]"``).
        InvalidInput: ``duration`` is not a positive number of seconds.
    """
    duration = as_scalar(duration, "trajectory.duration", positive=True, allowed="a positive number [s]")
    return Trajectory(FormulaPath(formulas, variable, 0.0, duration), IdentityTime(duration))
