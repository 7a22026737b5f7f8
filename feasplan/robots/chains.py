"""Forward kinematics of serial chains as casadi ``SX`` homogeneous transforms.

Two descriptions of a serial chain are supported; both return the tip transform

.. math::

    T(q) = \\begin{bmatrix} R(q) & p(q) \\\\ 0 & 1 \\end{bmatrix}, \\quad
    R \\in SO(3),\\ p \\in \\mathbb{R}^3\\ [m]

as a ``(4, 4)`` casadi ``SX`` of the joint symbol ``q`` (shape ``(n, 1)``).

- **Standard Denavit–Hartenberg** (:class:`DHLink`, :func:`dh_chain`): link ``i`` is

  .. math:: T_i = R_z(\\theta_i)\\, T_z(d_i)\\, T_x(a_i)\\, R_x(\\alpha_i)

  with ``θ_i = q_i + offset_i``, ``d_i`` constant for a revolute joint (``"R"``) and
  ``d_i = q_i + d_i`` (``θ_i = offset_i``) for a prismatic joint (``"P"``).
- **Generic joints** as in URDF (:class:`ChainJoint`, :func:`joint_chain`): joint ``i``
  is a fixed transform ``Trans(xyz) · Rot(rpy)`` (``Rot = R_z(yaw) R_y(pitch) R_x(roll)``)
  followed by the joint motion: a rotation by ``q_i`` about the unit ``axis``
  (revolute, continuous), a translation by ``q_i`` along it (prismatic), or nothing
  (fixed: it uses no joint coordinate).

Constant transforms are computed in numpy and entries below ``1e-15`` in magnitude
(round-off of ``cos(π/2)``) are set to exactly zero, so that symmetric configurations
are singular to machine precision.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InvalidInput
from .rotations import elementary_rotation, rpy_to_rotation

__all__ = ["DHLink", "ChainJoint", "JOINT_KINDS", "dh_chain", "dh_link_transform", "skeleton_of",
           "joint_chain", "origin_transform", "axis_rotation"]

#: Joint kinds of a generic chain; ``fixed`` joints use no joint coordinate.
JOINT_KINDS = ("revolute", "continuous", "prismatic", "fixed")

_ROUND_OFF = 1e-15


# -- numeric building blocks (constants) ---------------------------------------------------

def _clean(matrix: np.ndarray) -> np.ndarray:
    matrix = np.array(matrix, dtype=float)
    matrix[np.abs(matrix) < _ROUND_OFF] = 0.0
    return matrix


def origin_transform(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    """The homogeneous transform ``Trans(xyz) · Rot(rpy)``, shape ``(4, 4)``.

    Args:
        xyz: translation [m], shape ``(3,)``.
        rpy: roll, pitch, yaw [rad], shape ``(3,)``
            (:func:`~feasplan.robots.rotations.rpy_to_rotation`).
    """
    T = np.eye(4)
    T[:3, :3] = rpy_to_rotation(rpy)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return _clean(T)


def _dh_constant(d: float, a: float, alpha: float) -> np.ndarray:
    """``T_z(d) T_x(a) R_x(α)``, shape ``(4, 4)``."""
    T = np.eye(4)
    T[:3, :3] = elementary_rotation(0, alpha)
    T[:3, 3] = (a, 0.0, d)
    return _clean(T)


# -- symbolic building blocks -------------------------------------------------------------

def _homogeneous(R: ca.SX, p: ca.SX) -> ca.SX:
    return ca.vertcat(ca.horzcat(R, p), ca.DM([[0.0, 0.0, 0.0, 1.0]]))


def _rz_sym(theta: ca.SX) -> ca.SX:
    c, s = ca.cos(theta), ca.sin(theta)
    R = ca.SX.eye(3)
    R[0, 0], R[0, 1], R[1, 0], R[1, 1] = c, -s, s, c
    return R


def axis_rotation(axis: Sequence[float], angle: ca.SX) -> ca.SX:
    """Rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues), ``(3, 3)`` SX.

    .. math:: R = I + \\sin θ\\, [k]_\\times + (1 - \\cos θ)\\, [k]_\\times^2

    Coordinate axes give the plain elementary rotations (no ``0 · sin`` terms).
    """
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return ca.SX.eye(3) + ca.sin(angle) * ca.DM(K) + (1 - ca.cos(angle)) * ca.DM(_clean(K @ K))


def _check_symbol(q: object, n: int, what: str) -> ca.SX:
    if not isinstance(q, ca.SX) or q.shape != (n, 1):
        shape = getattr(q, "shape", None)
        raise InvalidInput(f"{what}: q must be a casadi SX of shape ({n}, 1), got "
                           f"{type(q).__name__} of shape {shape}")
    return q


# -- Denavit–Hartenberg chains --------------------------------------------------------------

@dataclass(frozen=True)
class DHLink:
    """One row of a standard DH table.

    Attributes:
        d: offset along the previous ``z`` [m] (for a prismatic joint: added to ``q_i``).
        a: length along the new ``x`` [m].
        alpha: twist about the new ``x`` [rad].
        offset: joint angle at ``q_i = 0`` [rad] (``θ_i = q_i + offset``).
        kind: ``"R"`` (revolute) or ``"P"`` (prismatic).
    """

    d: float
    a: float
    alpha: float
    offset: float = 0.0
    kind: str = "R"

    def __post_init__(self) -> None:
        if self.kind not in ("R", "P"):
            raise InvalidInput(f"DH link kind must be 'R' (revolute) or 'P' (prismatic), "
                               f"got {self.kind!r}")
        for name in ("d", "a", "alpha", "offset"):
            value = getattr(self, name)
            if not np.isfinite(float(value)):
                raise InvalidInput(f"DH link {name} must be finite, got {value!r}")


def dh_link_transform(link: DHLink, qi: ca.SX) -> ca.SX:
    """The transform ``T_i(q_i)`` of one DH link, ``(4, 4)`` SX (see the module docstring)."""
    if link.kind == "R":
        rot = _homogeneous(_rz_sym(qi + link.offset), ca.DM.zeros(3, 1))
        return ca.mtimes(rot, ca.DM(_dh_constant(link.d, link.a, link.alpha)))
    rot = np.eye(4)
    rot[:3, :3] = elementary_rotation(2, link.offset)
    slide = _homogeneous(ca.SX.eye(3), ca.vertcat(0, 0, qi))
    return ca.mtimes([ca.DM(_clean(rot)), slide,
                      ca.DM(_dh_constant(link.d, link.a, link.alpha))])


def skeleton_of(origins: Sequence[ca.SX]) -> ca.SX:
    """The frame origins ``(3, 1)`` of a chain, side by side: ``(3, k)`` [m]."""
    return ca.horzcat(*origins)


def dh_chain(q: ca.SX, links: Sequence[DHLink], base: np.ndarray | None = None,
             tool: np.ndarray | None = None, origins: list | None = None) -> ca.SX:
    """Tip transform ``base · T_1(q_1) ⋯ T_n(q_n) · tool`` of a standard DH chain.

    Args:
        q: joint symbol, casadi SX of shape ``(n, 1)`` with ``n = len(links)``.
        links: the DH table, one :class:`DHLink` a joint.
        base: optional constant ``(4, 4)`` transform before the first link.
        tool: optional constant ``(4, 4)`` transform after the last link.
        origins: if a list, the frame origins ``(3, 1)`` are appended to it (the base and
            each link's frame): the arm's skeleton.

    Returns:
        ``T(q)``, casadi SX of shape ``(4, 4)``.
    """
    q = _check_symbol(q, len(links), "dh_chain")
    T = ca.SX.eye(4) if base is None else ca.SX(ca.DM(_check_transform(base, "base")))
    if origins is not None:  # the skeleton: every frame origin, base first
        origins.append(T[:3, 3])
    for i, link in enumerate(links):
        T = ca.mtimes(T, dh_link_transform(link, q[i]))
        if origins is not None:
            origins.append(T[:3, 3])
    if tool is not None:
        T = ca.mtimes(T, ca.DM(_check_transform(tool, "tool")))
    return T


def _check_transform(T: object, name: str) -> np.ndarray:
    arr = np.asarray(T, dtype=float)
    if arr.shape != (4, 4) or not np.all(np.isfinite(arr)):
        raise InvalidInput(f"{name} must be a finite (4, 4) homogeneous transform, "
                           f"got shape {arr.shape}")
    return _clean(arr)


# -- generic (URDF-style) chains ------------------------------------------------------------

@dataclass(frozen=True)
class ChainJoint:
    """One joint of a generic serial chain (URDF semantics).

    Attributes:
        name: joint name.
        kind: one of :data:`JOINT_KINDS`.
        xyz: origin translation from the parent frame [m], shape ``(3,)``.
        rpy: origin roll, pitch, yaw [rad], shape ``(3,)``.
        axis: joint axis in the joint frame, shape ``(3,)``; normalised here
            (URDF default ``(1, 0, 0)``).
    """

    name: str
    kind: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise InvalidInput(f"joint {self.name!r}: kind {self.kind!r} is not supported; "
                               f"allowed: {', '.join(JOINT_KINDS)}")
        for field_name in ("xyz", "rpy", "axis"):
            value = np.asarray(getattr(self, field_name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise InvalidInput(f"joint {self.name!r}: {field_name} must be 3 finite numbers, "
                                   f"got {getattr(self, field_name)!r}")
            object.__setattr__(self, field_name, tuple(float(v) for v in value))
        norm = float(np.linalg.norm(self.axis))
        if self.movable and norm < 1e-12:
            raise InvalidInput(f"joint {self.name!r}: axis must be non-zero, got {self.axis!r}")
        if norm > 0:
            object.__setattr__(self, "axis", tuple(v / norm for v in self.axis))

    @property
    def movable(self) -> bool:
        """True if the joint uses a joint coordinate (every kind but ``fixed``)."""
        return self.kind != "fixed"


def _motion(joint: ChainJoint, qi: ca.SX) -> ca.SX:
    if joint.kind == "prismatic":
        return _homogeneous(ca.SX.eye(3), qi * ca.DM(np.asarray(joint.axis).reshape(3, 1)))
    return _homogeneous(axis_rotation(joint.axis, qi), ca.DM.zeros(3, 1))


def joint_chain(q: ca.SX, joints: Sequence[ChainJoint], origins: list | None = None) -> ca.SX:
    """Tip transform of a generic chain: ``Π_i origin_i · motion_i(q_i)``.

    Args:
        q: joint symbol, casadi SX of shape ``(n, 1)``, ``n`` = number of movable joints,
            in chain order.
        joints: the joints from base to tip (fixed ones included).
        origins: if a list, the frame origins ``(3, 1)`` are appended to it (the base, each
            movable joint, the tip): the arm's skeleton.

    Returns:
        ``T(q)``, casadi SX of shape ``(4, 4)``.
    """
    n = sum(joint.movable for joint in joints)
    q = _check_symbol(q, n, "joint_chain")
    T = ca.SX.eye(4)
    if origins is not None:  # the skeleton: the base and every joint's origin
        origins.append(T[:3, 3])
    i = 0
    for joint in joints:
        T = ca.mtimes(T, ca.DM(origin_transform(joint.xyz, joint.rpy)))
        if joint.movable:
            T = ca.mtimes(T, _motion(joint, q[i]))
            i += 1
        if origins is not None and (joint.movable or joint is joints[-1]):
            origins.append(T[:3, 3])
    return T
