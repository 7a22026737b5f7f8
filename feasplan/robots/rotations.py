r"""Rotations: the one home of every conversion feasplan makes, and of the rotation check.

Every rotation ``R`` (3, 3) maps tool-frame vectors to base-frame vectors (its columns are
the tool axes in base coordinates). The conventions:

- ``rpy = (r, p, y)`` [rad], URDF/ROS: ``R = R_z(y) · R_y(p) · R_x(r)`` — rotations about
  the *fixed* axes x, then y, then z (extrinsic X-Y-Z; scipy's ``"xyz"``).
- ``quaternion = (w, x, y, z)``, scalar first (ROS messages put ``w`` last: reorder them):
  ``R = I + 2w [v]× + 2 [v]×²`` with ``v = (x, y, z)``, after normalising; ``q`` and
  ``−q`` are the same rotation.
- ``rotvec = θ k`` [rad], the axis times the angle (Universal Robots' ``rx, ry, rz``):
  ``R = exp([θ k]×) = I + sin θ [k]× + (1 − cos θ) [k]×²`` (Rodrigues).

The tests hold each against ``scipy.spatial.transform.Rotation``; feasplan does not import
scipy here (start-up time).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidInput
from ..util.arrays import as_vector, short_repr

__all__ = ["skew", "elementary_rotation", "checked_rotation", "rpy_to_rotation", "rotation_to_rpy",
           "quaternion_to_rotation", "rotation_to_quaternion", "unit_quaternion", "rotvec_to_rotation",
           "rotation_to_rotvec", "rotation_angle", "ROTATION_ATOL"]

ROTATION_ATOL = 1e-6
"""A matrix is a rotation when ``max |RᵀR − I| ≤ ROTATION_ATOL`` and ``det R > 0``."""


def _vector(value: object, size: int, field: str, allowed: str) -> np.ndarray:
    return np.array(as_vector(value, size, field, allowed=allowed))


def skew(w: np.ndarray) -> np.ndarray:
    """``[w]×`` (3, 3), with ``[w]× v = w × v``."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def checked_rotation(R: object, field: str = "R") -> np.ndarray:
    """``R`` as a float (3, 3) rotation matrix (``RᵀR = I`` to 1e-6, ``det R = +1``)."""
    try:
        arr = np.array(R, dtype=float)
    except (TypeError, ValueError):
        arr = None
    allowed = "a (3, 3) rotation matrix (RᵀR = I, det R = +1)"
    if arr is None or arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
        raise InvalidInput(f"{field}: must be a finite (3, 3) matrix, got {short_repr(R)}; allowed: {allowed}",
                           field=field)
    if np.max(np.abs(arr.T @ arr - np.eye(3))) > ROTATION_ATOL or np.linalg.det(arr) < 0:
        raise InvalidInput(f"{field}: is not a rotation matrix, got {short_repr(arr.tolist())}; "
                           f"allowed: {allowed}", field=field)
    return arr


def elementary_rotation(axis: int, angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about base axis ``axis`` (0 = x, 1 = y, 2 = z)."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def rpy_to_rotation(rpy: object) -> np.ndarray:
    """The rotation of roll-pitch-yaw angles (URDF/ROS): ``R = R_z(y) · R_y(p) · R_x(r)``.

    Rotating about the fixed base axes x by ``r``, then y by ``p``, then z by ``y``
    (extrinsic X-Y-Z; equivalently intrinsic Z-Y'-X'' by ``y, p, r``).

    Args:
        rpy: ``(r, p, y)`` [rad], shape (3,).

    Returns:
        ``R``, shape (3, 3).
    """
    r, p, y = _vector(rpy, 3, "rpy", "3 finite angles (roll, pitch, yaw) [rad]")
    return elementary_rotation(2, y) @ elementary_rotation(1, p) @ elementary_rotation(0, r)


def rotation_to_rpy(R: object) -> np.ndarray:
    """Roll-pitch-yaw ``(r, p, y)`` [rad] (3,) of a rotation: ``R = R_z(y) R_y(p) R_x(r)``.

    ``p = atan2(−R[2,0], √(R[0,0]² + R[1,0]²)) ∈ [−π/2, π/2]``, ``y = atan2(R[1,0], R[0,0])``
    and ``r`` from ``M = R_z(y)ᵀ R = R_y(p) R_x(r)``: ``r = atan2(−M[1,2], M[1,1])``, so ``r``
    stays exact (and consistent with ``y``) near ``p = ±π/2``. At gimbal lock
    (``cos p < 1e-12``) only ``y − r`` or ``y + r`` is defined; ``y = 0`` is taken.
    ``r, y ∈ (−π, π]``.
    """
    R = checked_rotation(R)
    cp = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], cp)
    yaw = math.atan2(R[1, 0], R[0, 0]) if cp > 1e-15 else 0.0
    M = elementary_rotation(2, yaw).T @ R
    roll = math.atan2(-M[1, 2], M[1, 1])
    return np.array([roll, pitch, yaw])


def quaternion_to_rotation(quaternion: object) -> np.ndarray:
    """The rotation of a quaternion ``(w, x, y, z)`` (scalar first), normalised first.

    With the unit quaternion ``(w, v)``: ``R = I + 2w [v]× + 2 [v]×²``. ``q`` and ``−q`` give
    the same ``R``.

    Raises:
        InvalidInput: not 4 finite numbers, or all zero.
    """
    q = unit_quaternion(quaternion, "quaternion")
    w, v = q[0], q[1:]
    V = skew(v)
    return np.eye(3) + 2 * w * V + 2 * V @ V


def unit_quaternion(value: object, field: str) -> np.ndarray:
    allowed = "4 finite numbers (w, x, y, z), not all zero (normalised here; q and −q are the same rotation)"
    q = _vector(value, 4, field, allowed)
    scale = float(np.max(np.abs(q)))
    if scale == 0.0:
        raise InvalidInput(f"{field}: has zero norm, got {short_repr(value)}; allowed: {allowed}", field=field)
    q = q / scale  # no underflow in the norm of a tiny quaternion
    return q / np.linalg.norm(q)


def rotation_to_quaternion(R: object) -> np.ndarray:
    """The unit quaternion ``(w, x, y, z)`` (4,) of a rotation, with ``w ≥ 0``.

    Shepperd's method: the largest of ``w², x², y², z²`` (from the trace and the diagonal)
    is taken by a square root, the other three from the off-diagonal sums and differences,
    so no division by a small number. ``w = cos(θ/2)``, ``(x, y, z) = sin(θ/2)·k``.
    """
    R = checked_rotation(R)
    t = np.trace(R)
    d = np.diag(R)
    i = int(np.argmax([t, *d]))
    if i == 0:
        w = math.sqrt(max(1.0 + t, 0.0)) / 2
        q = np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
                      (R[1, 0] - R[0, 1]) / (4 * w)])
    elif i == 1:
        x = math.sqrt(max(1.0 + R[0, 0] - R[1, 1] - R[2, 2], 0.0)) / 2
        q = np.array([(R[2, 1] - R[1, 2]) / (4 * x), x, (R[0, 1] + R[1, 0]) / (4 * x),
                      (R[0, 2] + R[2, 0]) / (4 * x)])
    elif i == 2:
        y = math.sqrt(max(1.0 - R[0, 0] + R[1, 1] - R[2, 2], 0.0)) / 2
        q = np.array([(R[0, 2] - R[2, 0]) / (4 * y), (R[0, 1] + R[1, 0]) / (4 * y), y,
                      (R[1, 2] + R[2, 1]) / (4 * y)])
    else:
        z = math.sqrt(max(1.0 - R[0, 0] - R[1, 1] + R[2, 2], 0.0)) / 2
        q = np.array([(R[1, 0] - R[0, 1]) / (4 * z), (R[0, 2] + R[2, 0]) / (4 * z),
                      (R[1, 2] + R[2, 1]) / (4 * z), z])
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def rotvec_to_rotation(rotvec: object) -> np.ndarray:
    """The rotation of a rotation vector ``θ k`` [rad] (axis times angle, UR's ``rx, ry, rz``).

    ``R = exp([θ k]×) = I + sin θ [k]× + (1 − cos θ) [k]×²``, computed through the unit
    quaternion ``(cos(θ/2), sin(θ/2)/θ · θk)`` (``sin(θ/2)/θ → 1/2`` at ``θ = 0``, no 0/0).
    """
    r = _vector(rotvec, 3, "rotvec", "3 finite numbers (axis · angle) [rad]")
    theta = float(np.linalg.norm(r))
    half_sinc = 0.5 * float(np.sinc(theta / (2 * math.pi)))  # sin(θ/2)/θ
    return quaternion_to_rotation([math.cos(theta / 2), *(half_sinc * r)])


def rotation_to_rotvec(R: object) -> np.ndarray:
    """The rotation vector ``θ k`` [rad] (3,) of a rotation, ``θ ∈ [0, π]``.

    From the unit quaternion ``(w, v)`` with ``w ≥ 0``: ``θ = 2 atan2(|v|, w)`` and
    ``θ k = θ / sin(θ/2) · v`` (the factor → 2 as ``θ → 0``). At ``θ = π`` the sign of ``k``
    is arbitrary (``±π k`` are the same rotation).
    """
    q = rotation_to_quaternion(R)
    s = float(np.linalg.norm(q[1:]))
    if s < 1e-8:  # θ/sin(θ/2) = 2 (1 + θ²/24 + …), θ²/24 < 1e-16
        return 2.0 * q[1:]
    theta = 2 * math.atan2(s, q[0])
    return theta / s * q[1:]


def rotation_angle(R: object) -> float:
    """The angle ``θ ∈ [0, π]`` [rad] of a rotation: ``2 atan2(|v|, w)`` of its unit quaternion
    (accurate at ``θ = 0`` and ``θ = π``, where ``acos((tr R − 1)/2)`` is not)."""
    q = rotation_to_quaternion(R)
    return 2 * math.atan2(float(np.linalg.norm(q[1:])), q[0])
