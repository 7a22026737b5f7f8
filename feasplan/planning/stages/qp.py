"""A thin, checked wrapper around osqp for the convex path QPs.

``min ½ xᵀPx + qᵀx  s.t.  l ≤ Ax ≤ u`` with ``P`` positive semidefinite by construction
(sums of Gram matrices). osqp's defaults are loose (``eps = 1e-3``) and verbose; here the
tolerances are :data:`QP_EPS` and the status is always checked by name (never a raw
integer: they were renumbered in osqp 1.0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["QP_EPS", "QPSolution", "solve_qp"]

QP_EPS = 1e-9
"""Absolute and relative tolerance given to osqp."""


@dataclass(frozen=True)
class QPSolution:
    """Result of :func:`solve_qp`.

    Attributes:
        found: osqp reported ``solved`` (or ``solved inaccurate`` with small residuals).
        x: the minimiser, shape ``(k,)`` (``None`` unless found).
        status: osqp's status text.
        objective: ``½ xᵀPx + qᵀx``.
        primal_residual: ``max(l − Ax, Ax − u, 0)`` at ``x``.
    """

    found: bool
    x: np.ndarray | None
    status: str
    objective: float
    primal_residual: float


def solve_qp(P: np.ndarray, q: np.ndarray, A: np.ndarray, lo: np.ndarray, hi: np.ndarray,
             eps: float = QP_EPS) -> QPSolution:
    """Solve the QP with osqp; the residual is re-checked here."""
    import osqp  # lazily, with scipy.sparse: ~0.3 s of start-up that only QP paths need
    import scipy.sparse as sp

    P = 0.5 * (P + P.T)
    solver = osqp.OSQP()
    solver.setup(sp.csc_matrix(np.triu(P)), np.asarray(q, float), sp.csc_matrix(A),
                 np.asarray(lo, float), np.asarray(hi, float), verbose=False, eps_abs=eps,
                 eps_rel=eps, polishing=True, max_iter=50000)
    res = solver.solve(raise_error=False)
    status = str(res.info.status)
    x = None if res.x is None else np.asarray(res.x, float)
    ok_status = res.info.status_val in (osqp.SolverStatus.OSQP_SOLVED,
                                        osqp.SolverStatus.OSQP_SOLVED_INACCURATE)
    if x is None or not np.all(np.isfinite(x)):
        return QPSolution(False, None, status, float("nan"), float("inf"))
    ax = A @ x
    resid = float(max(np.max(lo - ax, initial=0.0), np.max(ax - hi, initial=0.0)))
    found = bool(ok_status and resid <= 1e-6 * max(1.0, float(np.max(np.abs(ax), initial=0))))
    return QPSolution(found, x if found else None, status, float(0.5 * x @ P @ x + q @ x), resid)
