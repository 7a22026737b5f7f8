r"""The third-order test of Proposition 3.2: where ``a = ẋᵀB = 0`` eq. 7 holds for every ``z``
and the third derivative of the lost coordinate decides (the paper: "in an analogous way").
"""

from __future__ import annotations

import numpy as np

from ..reasons import Reason, Why
from ..util.arrays import as_vector
from .singularity import COEFF_RTOL, Feasibility, Singularity

__all__ = ["third_order", "third_order_rate", "moves_along_singular_set"]


def third_order_rate(s: Singularity, xd0: object, xdd0: object, z: float) -> float:
    r"""``y⃛_n(0) = u_nᵀx⃛(0)`` of the motion with ``w(0) = J0⁺ẋ(0) + z v_n``.

    With ``w = J0⁺ẋ + z v_n`` and ``q̈(0) = r + δ v_n``, ``r = J0⁺(ẍ − H[w, w])`` (``H`` the
    second derivative of ``f``), differentiating ``ÿ_n = wᵀ∂L w + L q̈`` once more gives

    .. math::  \dddot y_n(0) = T[w, w, w] + 3\,w^T ∂L\, r + 3 δ\, w^T ∂L\, v_n,
               \qquad T = u_n^T ∂^3 f,

    and ``wᵀ∂L v_n = (ẋᵀB)/2 + z a`` vanishes in the third-order case (``a = ẋᵀB = 0``),
    so ``y⃛_n(0)`` is a cubic in ``z`` alone (docs/method.md §7). Only there is the value
    independent of ``δ``; elsewhere the ``δ = 0`` part is returned.
    """
    s._require_corank_one("the third-order term")
    m = s.x.shape[0]
    xd, xdd = as_vector(xd0, m, "xd0"), as_vector(xdd0, m, "xdd0")
    _, _, djac = s.robot.kinematics(s.q)
    d3 = s.robot.third_derivative(s.q)
    u = s.u_n
    w = s.pinv @ xd + float(z) * s.v_n
    H = np.einsum("rck,c,k->r", djac, w, w)  # ∂²f[w, w]
    r = s.pinv @ (xdd - H)
    T = np.einsum("r,rckl->ckl", u, d3)
    return float(np.einsum("ckl,c,k,l->", T, w, w, w) + 3.0 * w @ s.dL[0] @ r)

def _third_order_scale(s: Singularity, xd: np.ndarray, xdd: np.ndarray, z: float) -> float:
    """The natural size of ``y⃛_n(0)`` at ``z``: ``‖T‖‖w‖³ + 3‖∂L‖‖w‖‖r‖``."""
    _, _, djac = s.robot.kinematics(s.q)
    d3 = s.robot.third_derivative(s.q)
    w = s.pinv @ xd + z * s.v_n
    r = s.pinv @ (xdd - np.einsum("rck,c,k->r", djac, w, w))
    return float(np.linalg.norm(d3) * np.linalg.norm(w) ** 3
                 + 3 * np.linalg.norm(s.dL[0]) * np.linalg.norm(w) * np.linalg.norm(r))

def third_order(s: Singularity, xd0: object, xdd0: object, xddd0: object) -> Feasibility:
    """Where ``a = ẋᵀB = 0`` and eq. 7 holds for every ``z``, the third derivative decides:
    the requested ``u_nᵀξ⃛(0)`` must equal the cubic :func:`third_order_rate` for a real
    ``z`` (the paper: "in an analogous way"). The verdict, with the real roots ``z``.

    Theorem 4.1 needs ``σ̇_n(0) ≠ 0``, which fails here (``σ̇_n(0) = (2az + ẋᵀB)/2 = 0``):
    feasplan reports the verdict but does not plan such motions.
    """
    m = s.x.shape[0]
    target = float(s.u_n @ as_vector(xddd0, m, "xddd0"))
    scale = max(float(np.linalg.norm(s.pinv @ as_vector(xd0, m, "xd0"))), 1e-3)
    zs = scale * np.array([-2.0, -1.0, 1.0, 2.0])
    values = np.array([third_order_rate(s, xd0, xdd0, z) for z in zs]) - target
    coeffs = np.polyfit(zs, values, 3)
    xd, xdd = as_vector(xd0, m, "xd0"), as_vector(xdd0, m, "xdd0")
    size = max(abs(target), max(_third_order_scale(s, xd, xdd, z) for z in zs), np.finfo(float).tiny)
    coeffs[np.abs(coeffs) * scale ** np.arange(3, -1, -1) <= COEFF_RTOL * size] = 0.0
    nz = np.nonzero(coeffs)[0]
    if nz.size == 0:
        return Feasibility(True, Why(Reason.THIRD_ORDER_ANY_Z))
    roots = np.roots(coeffs[nz[0]:])
    real = sorted(float(z.real) for z in roots if abs(z.imag) <= 1e-9 * max(1.0, abs(z)))
    if not real:
        return Feasibility(False, Why(Reason.THIRD_ORDER_NO_REAL_Z, {"target": target}))
    roots_by = {1: real[-1], -1: real[0]} if len(real) > 1 else {1: real[0]}
    return Feasibility(True, Why(Reason.THIRD_ORDER_ROOTS, {"target": target,
                                                           "roots": ", ".join(f"{z:.4g}" for z in real)}),
                       roots=roots_by, joint_velocities=s.joint_velocities_of_roots(as_vector(xd0, m, "xd0"), roots_by))


def moves_along_singular_set(s: Singularity, xd0: object) -> bool:
    """A motion that starts with velocity ``ẋ(0)`` (no acceleration along ``u_n``) can stay on
    the singular set: ``ẋ(0) ∈ Im J0``, ``a = ẋᵀB = 0`` and ``ÿ_n(0) = ẋᵀCẋ = 0`` (the
    second order fixes no ``z``) and the third-order cubic vanishes for every ``z``
    (:data:`~feasplan.reasons.Reason.THIRD_ORDER_ANY_Z`). Then ``q̇ = J⁺ẋ + z v_n`` with any
    smooth ``z`` follows the task; ``z = 0`` (the minimum norm) keeps the arm on the set (the
    UR wrist translating its tool, or spinning it by joints 4 and 6, at ``q5 = 0``)."""
    m = s.x.shape[0]
    xd = as_vector(xd0, m, "xd0")
    if not s.is_singular or s.rank != s.n - 1 or float(np.linalg.norm(xd)) == 0.0:
        return False
    if s.check(xd, np.zeros(m)).reason is not Reason.THIRD_ORDER_DECIDES:
        return False
    return third_order(s, xd, np.zeros(m), np.zeros(m)).reason is Reason.THIRD_ORDER_ANY_Z
