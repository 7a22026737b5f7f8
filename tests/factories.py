"""Shared robot factories and numerical helpers for the tests."""

from __future__ import annotations

import casadi as ca
import numpy as np

from feasplan.robots import JointLimits, Robot, make_robot


def planar2r(l1: float = 1.0, l2: float = 1.0) -> Robot:
    """The paper's planar 2R."""
    return make_robot("planar2r", l1=l1, l2=l2)


def planar2r_fk_numpy(q: np.ndarray, l1: float = 1.0, l2: float = 1.0) -> np.ndarray:
    """Independent numpy forward kinematics of the planar 2R."""
    return np.array([l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]),
                     l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1])])


def squares_robot() -> Robot:
    """``x = (q1², q2²)``: rank 0 at the origin (two degenerate directions)."""
    q = ca.SX.sym("q", 2)
    return Robot("squares", q, ca.vertcat(q[0] ** 2, q[1] ** 2), ("q1", "q2"), ("x", "y"),
                 JointLimits.uniform(2, 1.0, 10.0))


def fd_jacobian(fun, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite-difference Jacobian of ``fun`` at ``q``; columns per joint."""
    cols = []
    for k in range(q.size):
        e = np.zeros_like(q)
        e[k] = h
        cols.append((np.asarray(fun(q + e)) - np.asarray(fun(q - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def fd_second_derivative(fun, h: float = 1e-4) -> float:
    """Central second difference of a scalar function of ``t`` at ``t = 0``."""
    return (fun(h) - 2 * fun(0.0) + fun(-h)) / h**2
