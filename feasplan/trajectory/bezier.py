r"""Bézier curves: the path family the optimiser works in.

A curve of degree ``d`` with control points ``Q_0 … Q_d`` (rows, shape ``(d+1, m)``),

.. math::  P(σ) = \sum_k \binom{d}{k} σ^k (1-σ)^{d-k} Q_k,\qquad σ ∈ [0, 1],

is linear in its control points, and so are its end derivatives
``P'(0) = d(Q_1 − Q_0)``, ``P''(0) = d(d−1)(Q_2 − 2Q_1 + Q_0)`` and the integrals of
squared derivatives used as objectives (:func:`gram`). The convex-hull property makes
``lo ≤ Q_k ≤ hi`` a sufficient linear condition for ``lo ≤ P(σ) ≤ hi``.
"""

from __future__ import annotations

from math import comb

import casadi as ca
import numpy as np

from .paths import Path

__all__ = ["basis", "derivative_operator", "gram", "BezierPath", "casadi_bezier"]


def basis(d: int, s: np.ndarray | float) -> np.ndarray:
    """Bernstein basis ``B[i, k] = C(d,k) s_i^k (1−s_i)^{d−k}``, shape ``(N, d+1)``."""
    s = np.atleast_1d(np.asarray(s, dtype=float))[:, None]
    k = np.arange(d + 1)[None, :]
    coef = np.array([comb(d, j) for j in range(d + 1)], dtype=float)[None, :]
    return coef * s**k * (1 - s) ** (d - k)


def derivative_operator(d: int, r: int) -> np.ndarray:
    """``D`` with ``Q^{(r)} = D Q``: control points of the r-th derivative, shape ``(d−r+1, d+1)``."""
    D = np.eye(d + 1)
    for j in range(r):
        deg = d - j
        step = np.zeros((deg, deg + 1))
        idx = np.arange(deg)
        step[idx, idx] = -deg
        step[idx, idx + 1] = deg
        D = step @ D
    return D


def gram(d: int, r: int) -> np.ndarray:
    """``G`` with ``∫₀¹ P^{(r)}(σ)ᵀ P^{(r)}(σ) dσ = Σ_coords Qᵀ G Q``, shape ``(d+1, d+1)``.

    Uses ``∫ B_i^e B_j^e = C(e,i) C(e,j) / ((2e+1) C(2e, i+j))`` with ``e = d − r``.
    """
    e = d - r
    M = np.array([[comb(e, i) * comb(e, j) / ((2 * e + 1) * comb(2 * e, i + j)) for j in range(e + 1)]
                  for i in range(e + 1)])
    D = derivative_operator(d, r)
    return D.T @ M @ D


class BezierPath(Path):
    """A Bézier curve ``P(σ)`` on ``[0, 1]``.

    Args:
        control_points: shape ``(d+1, m)``.
    """

    def __init__(self, control_points: np.ndarray) -> None:
        self.control_points = np.asarray(control_points, dtype=float)
        if self.control_points.ndim != 2 or self.control_points.shape[0] < 2:
            raise ValueError(f"control points must have shape (d+1, m), got {self.control_points.shape}")
        d = self.degree
        self._ops = [self.control_points] + [derivative_operator(d, r) @ self.control_points
                                             for r in (1, 2, 3) if r <= d]
        # power-basis coefficients (highest power first) for fast scalar evaluation
        coefs = [_bernstein_to_power(cp.shape[0] - 1) @ cp for cp in self._ops[:3]]
        stacked = np.zeros((3, d + 1, self.control_points.shape[1]))
        for r, c in enumerate(coefs):
            stacked[r, :c.shape[0]] = c
        self._power = stacked  # (3, d+1, m): coefficient of s^k of P^(r)
        self._exponents = np.arange(d + 1, dtype=float)
        self.s_start, self.s_end = 0.0, 1.0

    @property
    def degree(self) -> int:
        """The degree ``d``."""
        return self.control_points.shape[0] - 1

    @property
    def dim(self) -> int:
        return self.control_points.shape[1]

    def derivative(self, s: np.ndarray | float, r: int) -> np.ndarray:
        """``P^{(r)}(s)``, shape ``(N, m)``."""
        if r >= len(self._ops):
            return np.zeros((np.atleast_1d(s).size, self.dim))
        cp = self._ops[r]
        return basis(cp.shape[0] - 1, np.clip(s, 0.0, 1.0)) @ cp

    def evaluate(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = min(max(float(s), 0.0), 1.0)
        out = np.power(s, self._exponents) @ self._power  # (3, m)
        return out[0], out[1], out[2]

    def evaluate_many(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.ravel(s)
        return tuple(self.derivative(s, r) for r in range(3))  # type: ignore[return-value]

    def third_derivative_many(self, s: np.ndarray) -> np.ndarray:
        return self.derivative(np.ravel(s), 3)


def _bernstein_to_power(d: int) -> np.ndarray:
    """``C`` mapping control points to power coefficients: ``P(s) = Σ_j s^j (C Q)_j``.

    ``B_k^d(s) = Σ_j C(d,k) C(d−k, j−k) (−1)^{j−k} s^j``, so ``C[j, k]`` is that coefficient.
    """
    M = np.zeros((d + 1, d + 1))
    for k in range(d + 1):
        for j in range(k, d + 1):
            M[k, j] = comb(d, k) * comb(d - k, j - k) * (-1) ** (j - k)
    return M.T


def casadi_bezier(control_points: np.ndarray, s: ca.SX) -> ca.SX:
    """The Bézier curve as a casadi expression of the scalar symbol ``s``, shape ``(m, 1)``."""
    cp = np.asarray(control_points, dtype=float)
    d = cp.shape[0] - 1
    terms = [comb(d, k) * s**k * (1 - s) ** (d - k) for k in range(d + 1)]
    return ca.vertcat(*[sum(float(cp[k, j]) * terms[k] for k in range(d + 1)) for j in range(cp.shape[1])])
