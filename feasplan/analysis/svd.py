r"""SVD numerics: the canonical SVD, the signed smallest singular value and its gradient, and
the one set of singular-value tolerances.

Every test of how singular a configuration is compares ``σ_n/σ₁`` of the task Jacobian
(:func:`sigma_ratio`) with one of the bands below, relative so that it is unit-free:

================================  ======  ==========================================================
:data:`RANK_RTOL`                 1e-8    numerically singular: the rank drops, the laws take their
                                          limit form, a self-motion's samples are singular
:data:`ON_SINGULAR_SET_RTOL`      1e-6    on the singular set for the lift's crossing test and the
                                          verification's diagnosis of a stalled task error
:data:`NEAR_SINGULAR_RTOL`        1e-3    near-singular: the laws turn from LU to the SVD basis,
                                          compiled steps hand over to the Python law, an approach's
                                          far end gets a graded grid, the joint reference is not
                                          compared, a stopped lift is traced to a singular
                                          configuration
================================  ======  ==========================================================

and, for the searches that land on the singular set, :data:`NEWTON_SIGMA_RTOL` and
:data:`FOUND_SINGULAR_RTOL`; the compiled lift's determinant test is
:data:`SINGULAR_DET_RTOL`.

Sign conventions. Singular vectors are defined up to a common sign; feasplan makes them
canonical by making the entry of largest magnitude of each ``v_i`` positive (ties: the
first) and flipping ``u_i`` with it (:func:`canonical_svd`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["RANK_RTOL", "ON_SINGULAR_SET_RTOL", "NEAR_SINGULAR_RTOL", "NEWTON_SIGMA_RTOL", "FOUND_SINGULAR_RTOL",
           "SINGULAR_DET_RTOL", "sigma_ratio", "sigma_ratios", "canonical_svd", "svd", "sigma_n_gradient",
           "signed_sigma_n", "signed_sigma_n_many"]

RANK_RTOL = 1e-8
"""Relative rank tolerance: singular values ``σ_i ≤ RANK_RTOL·σ₁`` are zero."""

ON_SINGULAR_SET_RTOL = 1e-6
"""``σ_n/σ₁`` below this is on the singular set: an interior crossing of a lifted path, and
where a failed task error is traced to a singular configuration (the law stalls there)."""

NEAR_SINGULAR_RTOL = 1e-3
"""The near-singular band ``σ_n/σ₁ < NEAR_SINGULAR_RTOL``: below it the laws leave LU for the
SVD basis, the compiled verification steps hand over to the Python law (their QR solves
drift ~κ·1e−16 a step, which an arrival amplifies), an approach whose start lies in it gets
a grid graded towards that end, the joint reference is not compared (the task fixes the
joints only to ``ε/σ_n`` there), and a stopped lift is traced to a singular configuration.
Above it every solve is regular and backward stable."""

NEWTON_SIGMA_RTOL = 1e-13
"""Newton's iteration towards the nearest singular configuration stops at ``σ_n/σ₁`` below this."""

FOUND_SINGULAR_RTOL = 1e-10
"""A configuration Newton's iteration ends at is singular when ``σ_n/σ₁`` is below this."""

SINGULAR_DET_RTOL = 1e-10
"""``J`` counts as singular for the compiled lift (its limit form applies) when
``|det J| ≤ SINGULAR_DET_RTOL·‖J‖_F^n`` (no SVD inside a casadi expression)."""


def sigma_ratio(jac: np.ndarray) -> float:
    """``σ_n/σ₁`` of ``jac`` (shape ``(m, n)``), 0 when ``σ₁ = 0``: how singular it is, unit-free."""
    s = np.linalg.svd(jac, compute_uv=False)
    return float(s[-1] / s[0]) if s[0] > 0 else 0.0


def sigma_ratios(jacs: np.ndarray) -> np.ndarray:
    """:func:`sigma_ratio` of a stack of Jacobians, shape ``(N, m, n)`` → ``(N,)``."""
    s = np.linalg.svd(jacs, compute_uv=False)
    return np.where(s[:, 0] > 0, s[:, -1] / np.where(s[:, 0] > 0, s[:, 0], 1.0), 0.0)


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
    magnitude = np.abs(v)
    k = np.argmax(magnitude > magnitude.max(axis=0) * (1 - 1e-12), axis=0)  # first entry of largest magnitude
    flip = v[k, np.arange(v.shape[1])] < 0
    v[:, flip] *= -1
    paired = flip[:u.shape[1]]
    u[:, :paired.size][:, paired] *= -1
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
    order, so its sign tells the branch (docs/method.md §3). A redundant arm's Jacobian
    (``m < n``) has no determinant: there it is ``σ_min`` itself, unsigned.
    """
    s = np.linalg.svd(jac, compute_uv=False)
    if jac.shape[0] != jac.shape[1]:
        return float(s[-1])
    prod = float(np.prod(s[:-1])) if s.size > 1 else 1.0
    if prod == 0:
        return 0.0
    return float(np.linalg.det(jac)) / prod * sign_ref


def signed_sigma_n_many(jacs: np.ndarray, sign_ref: float = 1.0, *,
                        with_sigma_1: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """:func:`signed_sigma_n` for a stack of Jacobians, shape ``(N, m, n)`` → ``(N,)``;
    with ``with_sigma_1`` also ``σ₁`` of each, ``(N,)`` (from the same SVD)."""
    s = np.linalg.svd(jacs, compute_uv=False)
    if jacs.shape[1] != jacs.shape[2]:  # redundant: σ_min, unsigned
        return (s[:, -1].copy(), s[:, 0]) if with_sigma_1 else s[:, -1].copy()
    prod = np.prod(s[:, :-1], axis=1) if s.shape[1] > 1 else np.ones(s.shape[0])
    det = np.linalg.det(jacs)
    signed = np.where(prod > 0, det / np.where(prod > 0, prod, 1.0), 0.0) * sign_ref
    return (signed, s[:, 0]) if with_sigma_1 else signed


def svd(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``J = U diag(s) Vᵀ``; returns ``U`` (m, m), ``s`` (n,), ``V`` (n, n)."""
    u, s, vt = np.linalg.svd(jac)
    return u, s, vt.T
