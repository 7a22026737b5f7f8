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


# -- independent kinematics (plain numpy, not feasplan's) ----------------------------------

PI = np.pi

UR5_TABLE = dict(d=[0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
                 a=[0, -0.425, -0.39225, 0, 0, 0],
                 alpha=[np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0])
PUMA_TABLE = dict(d=[0.672, 0, 0.15005, 0.4318, 0, 0],
                  a=[0, 0.4318, 0.0203, 0, 0, 0],
                  alpha=[np.pi / 2, 0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0])

def dh_frames(q, d, a, alpha, offset=None, kinds=None):
    """Plain-numpy standard DH: the frames T_0 = I, T_1, …, T_n, each (4, 4)."""
    n = len(d)
    offset = np.zeros(n) if offset is None else offset
    kinds = "R" * n if kinds is None else kinds
    T = np.eye(4)
    frames = [T]
    for i in range(n):
        theta = offset[i] + (q[i] if kinds[i] == "R" else 0.0)
        di = d[i] + (q[i] if kinds[i] == "P" else 0.0)
        ct, st_, ca_, sa = np.cos(theta), np.sin(theta), np.cos(alpha[i]), np.sin(alpha[i])
        A = np.array([[ct, -st_ * ca_, st_ * sa, a[i] * ct],
                      [st_, ct * ca_, -ct * sa, a[i] * st_],
                      [0.0, sa, ca_, di],
                      [0.0, 0.0, 0.0, 1.0]])
        T = T @ A
        frames.append(T)
    return frames


def ur5_pose_numpy(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The UR5's tip position [m] and rotation (UR's DH, plain numpy), at ``q`` (6,)."""
    T = dh_frames(np.asarray(q, float), **UR5_TABLE)[-1]
    return T[:3, 3].copy(), T[:3, :3].copy()


def dh_pose_numpy(table: dict, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tip position [m] and rotation of a DH arm (``UR5_TABLE``, ``PUMA_TABLE``) at ``q``."""
    T = dh_frames(np.asarray(q, float), **table)[-1]
    return T[:3, 3].copy(), T[:3, :3].copy()


def pose_chart_numpy(table: dict, q: np.ndarray, R0: np.ndarray) -> np.ndarray:
    """feasplan's task coordinates ``x = (p, φ)`` computed independently: ``φ = 2 sin(θ/2)·k``
    of ``A = R0ᵀR`` (twice the vector part of its unit quaternion, ``vee(A − Aᵀ)/(2w)``,
    ``w = √(1 + tr A)/2``), shape ``(6,)``."""
    p, R = dh_pose_numpy(table, q)
    A = R0.T @ R
    w = np.sqrt(max(1.0 + np.trace(A), 0.0)) / 2.0
    vee = np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])
    return np.concatenate([p, vee / (2.0 * w)])


def urdf_chain_numpy(path) -> list[dict]:
    """The joints of a serial URDF chain in order, parsed with the standard library alone
    (not feasplan's parser): ``{"name", "type", "xyz", "rpy", "axis"}`` each."""
    import xml.etree.ElementTree as ET

    root = ET.parse(str(path)).getroot()
    joints = {}
    for j in root.findall("joint"):
        origin, axis = j.find("origin"), j.find("axis")

        def numbers(element, key: str, default: str) -> np.ndarray:
            return np.array([float(v) for v in (element.get(key, default) if element is not None else default).split()])

        joints[j.find("parent").get("link")] = {
            "name": j.get("name"), "type": j.get("type"), "child": j.find("child").get("link"),
            "xyz": numbers(origin, "xyz", "0 0 0"), "rpy": numbers(origin, "rpy", "0 0 0"),
            "axis": numbers(axis, "xyz", "1 0 0")}
    children = {j["child"] for j in joints.values()}
    link = next(parent for parent in joints if parent not in children)
    chain = []
    while link in joints:
        chain.append(joints[link])
        link = joints[link]["child"]
    return chain


def urdf_pose_numpy(chain: list[dict], q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tip position [m] and rotation of a URDF chain (:func:`urdf_chain_numpy`) at ``q``
    (one entry per revolute joint): ``T = Π Trans(xyz)·Rot(rpy)·Rot(axis, q_i)``."""
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    k = 0
    for j in chain:
        A = np.eye(4)
        A[:3, :3] = Rotation.from_euler("xyz", j["rpy"]).as_matrix()
        A[:3, 3] = j["xyz"]
        T = T @ A
        if j["type"] in ("revolute", "continuous"):
            R = np.eye(4)
            R[:3, :3] = Rotation.from_rotvec(j["axis"] / np.linalg.norm(j["axis"]) * q[k]).as_matrix()
            T = T @ R
            k += 1
    return T[:3, 3].copy(), T[:3, :3].copy()


def urdf_chart_numpy(chain: list[dict], q: np.ndarray, R0: np.ndarray) -> np.ndarray:
    """feasplan's task coordinates ``(p, φ)`` of a URDF chain at ``q``, computed independently
    (the chart of :func:`pose_chart_numpy`), shape ``(6,)``."""
    p, R = urdf_pose_numpy(chain, q)
    A = R0.T @ R
    w = np.sqrt(max(1.0 + np.trace(A), 0.0)) / 2.0
    vee = np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])
    return np.concatenate([p, vee / (2.0 * w)])
