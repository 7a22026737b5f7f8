r"""SVD numerics: the canonical SVD, the signed smallest singular value and its gradient.

Sign conventions. Singular vectors are defined up to a common sign; feasplan makes them
canonical by making the entry of largest magnitude of each ``v_i`` positive (ties: the
first) and flipping ``u_i`` with it (:func:`canonical_svd`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["RANK_RTOL", "canonical_svd", "svd", "sigma_n_gradient", "signed_sigma_n", "signed_sigma_n_many"]

RANK_RTOL = 1e-8
"""Relative rank tolerance: singular values ``σ_i ≤ RANK_RTOL·σ₁`` are zero."""


def canonical_svd(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """SVD ``J = U diag(s) Vᵀ`` with canonical signs.

    Each pair ``(u_i, v_i)`` is flipped so that the entry of largest magnitude of ``v_i``
    is positive (ties: the first such entry).

    Returns:
        ``U`` (m, m), ``s`` (min(m, n),) in decreasing order, ``V`` (n, n) (columns ``v_i``).
    """
    u, s, vt = np.linalg.svd(jac)
    v = vt.T.copy()
    u = u.copy()
    for i in range(v.shape[1]):
        k = int(np.argmax(np.abs(v[:, i]) > np.abs(v[:, i]).max() * (1 - 1e-12)))
        if v[k, i] < 0:
            v[:, i] *= -1
            if i < u.shape[1]:
                u[:, i] *= -1
    return u, s, v


def sigma_n_gradient(djac: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``∇σ_n``: ``g_k = uᵀ (∂J/∂q_k) v`` for a simple smallest singular value with singular
    vectors ``u`` (shape ``(m,)``) and ``v`` (``(n,)``); ``djac[r, c, k] = ∂J_rc/∂q_k``, shape
    ``(m, n, n)`` (:meth:`~feasplan.robots.robot.Robot.kinematics`). Shape ``(n,)``."""
    return np.einsum("r,rck,c->k", u, djac, v)


def signed_sigma_n(jac: np.ndarray, sign_ref: float = 1.0) -> float:
    """``σ_n`` with a sign that is continuous through zero: ``det J / ∏_{i<n} σ_i · sign_ref``.

    ``sign_ref = det U0 · det V0`` of the canonical SVD at the singular reference
    (:attr:`Singularity.sign_reference`) makes it equal to ``u_n(0)ᵀ J v_n(0)`` to first
    order, so its sign tells the branch (docs/method.md §3).
    """
    s = np.linalg.svd(jac, compute_uv=False)
    prod = float(np.prod(s[:-1])) if s.size > 1 else 1.0
    if prod == 0:
        return 0.0
    return float(np.linalg.det(jac)) / prod * sign_ref


def signed_sigma_n_many(jacs: np.ndarray, sign_ref: float = 1.0, *,
                        with_sigma_1: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """:func:`signed_sigma_n` for a stack of Jacobians, shape ``(N, m, n)`` → ``(N,)``;
    with ``with_sigma_1`` also ``σ₁`` of each, ``(N,)`` (from the same SVD)."""
    s = np.linalg.svd(jacs, compute_uv=False)
    prod = np.prod(s[:, :-1], axis=1) if s.shape[1] > 1 else np.ones(s.shape[0])
    det = np.linalg.det(jacs)
    signed = np.where(prod > 0, det / np.where(prod > 0, prod, 1.0), 0.0) * sign_ref
    return (signed, s[:, 0]) if with_sigma_1 else signed


def svd(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``J = U diag(s) Vᵀ``; returns ``U`` (m, m), ``s`` (n,), ``V`` (n, n)."""
    u, s, vt = np.linalg.svd(jac)
    return u, s, vt.T
