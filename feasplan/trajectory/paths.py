r"""Paths ``P(s)`` with their derivatives ``P'``, ``P''`` in their own parameter ``s``: casadi
expressions (derivatives by AD), formulas in ``t``, quintic splines through samples, a
constant pose, and concatenations (piece ``k`` is ``s ∈ [k, k + 1]``). A path composed
with a time law is a trajectory (:mod:`.reference`).

Units: task coordinates in the robot's task units (joint paths: [rad]).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import casadi as ca
import numpy as np

from ..errors import InvalidFormula, InvalidInput
from ..util.arrays import is_number, short_repr
from ..util.fastcall import FastCall

__all__ = ["Path", "CasadiPath", "FormulaPath", "SplinePath", "ConstantPath", "ConcatenatedPath"]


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
        self._k = k  # the third derivative is built on first use (only the jerk-limited timing asks)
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
        if self._k < 3:
            return np.zeros((s.size, self._dim))
        if "_d3" not in self.__dict__:
            self._d3 = self._spl.derivative(3)
        return np.asarray(self._d3(s))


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


