"""Bézier curves and the osqp wrapper the path optimiser stands on."""

from __future__ import annotations

import numpy as np
import pytest

from feasplan.planning.stages.qp import solve_qp
from feasplan.trajectory.bezier import BezierPath, basis, derivative_operator, gram


@pytest.mark.parametrize("deg", [2, 5, 8])
def test_bezier_derivatives_and_fast_evaluation(deg):
    """P', P'' against central differences; the power-basis evaluate equals de Casteljau-free basis."""
    rng = np.random.default_rng(deg)
    path = BezierPath(rng.normal(size=(deg + 1, 3)))
    s = np.linspace(0.05, 0.95, 7)
    h = 1e-6
    x, d1, d2 = path.evaluate_many(s)
    np.testing.assert_allclose(d1, (path.evaluate_many(s + h)[0] - path.evaluate_many(s - h)[0]) / (2 * h),
                               atol=1e-6)
    np.testing.assert_allclose(d2, (path.evaluate_many(s + h)[1] - path.evaluate_many(s - h)[1]) / (2 * h),
                               atol=1e-5)
    for si in s:
        for a, b in zip(path.evaluate(si), (x[list(s).index(si)], d1[list(s).index(si)], d2[list(s).index(si)])):
            np.testing.assert_allclose(a, b, atol=1e-10)
    # end derivatives are the classical control-point formulas
    cp = path.control_points
    np.testing.assert_allclose(path.evaluate(0.0)[1], deg * (cp[1] - cp[0]), atol=1e-12)
    np.testing.assert_allclose(path.evaluate(0.0)[2], deg * (deg - 1) * (cp[2] - 2 * cp[1] + cp[0]), atol=1e-10)


def test_gram_matches_quadrature():
    """∫ P^(r)ᵀP^(r) dσ = Σ Qᵀ G Q (exact Bernstein integrals) against Gauss–Legendre."""
    rng = np.random.default_rng(3)
    Q = rng.normal(size=(7, 2))
    path = BezierPath(Q)
    xg, wg = np.polynomial.legendre.leggauss(20)
    s, w = 0.5 * (xg + 1), 0.5 * wg
    for r in (1, 2):
        vals = path.derivative(s, r)
        quad = float(np.sum(w * np.sum(vals**2, axis=1)))
        exact = sum(Q[:, j] @ gram(6, r) @ Q[:, j] for j in range(2))
        assert exact == pytest.approx(quad, rel=1e-12)
    assert np.allclose(basis(4, [0.3]).sum(), 1.0)
    assert derivative_operator(4, 2).shape == (3, 5)


def test_qp_solution_and_infeasibility():
    """osqp wrapper: the minimiser meets the KKT answer; infeasible problems are reported."""
    P = np.diag([2.0, 4.0])
    A = np.array([[1.0, 1.0]])
    sol = solve_qp(P, np.zeros(2), A, np.array([3.0]), np.array([3.0]))
    assert sol.found
    np.testing.assert_allclose(sol.x, [2.0, 1.0], atol=1e-7)  # min x² + 2y² s.t. x + y = 3
    bad = solve_qp(np.eye(1), np.zeros(1), np.array([[1.0], [1.0]]), np.array([1.0, -np.inf]),
                   np.array([np.inf, 0.0]))
    assert not bad.found and bad.x is None and "infeasible" in bad.status
