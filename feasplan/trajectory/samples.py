"""What a robot controller takes: joint samples at the plan's nodes or at a fixed rate, as
CSV or as a ROS 2 ``trajectory_msgs/JointTrajectory``.

:func:`sample_times` chooses the times: the plan's own nodes (where its time law changes
piece), or a uniform grid ``t_k = k/rate`` [s], ``k = 0 … ⌈T·rate⌉``: every interval exactly
``1/rate``, the last sample at or just after ``T``, where a planned motion holds its final
configuration at rest and a track (which ends at the reference's speed, not at rest) goes
on at its final speed. :class:`JointSamples` holds ``q``, ``q̇``, ``q̈`` at
those times with the joint names; :meth:`JointSamples.to_csv` and
:meth:`JointSamples.to_joint_trajectory` write them.

``q̈`` is exact for planned motions (``q''σ̇² + q'σ̈``). A jerk-limited plan starts and ends
with ``q̇ = q̈ = 0`` (what Franka's controller requires); a plan timed by toppra ends at
rest but decelerating (``q̈ ≠ 0`` in its last sample).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..util.arrays import as_scalar

__all__ = ["JointSamples", "sample_times", "planned_samples", "simulated_samples", "EXPORT_FORMATS",
           "FRANKA_JOINTS", "MIN_NODES", "MAX_SAMPLES", "CHECK_RATE", "NODE_MERGE_GAP", "END_SNAP", "MIN_RATE",
           "MAX_RATE"]

EXPORT_FORMATS = ("csv", "joint_trajectory", "franka")
"""What ``--export`` writes: ``<name>.csv``, ``<name>.joint_trajectory.json`` and, for a
Franka Panda (locked or not), ``<name>.franka.csv`` (:meth:`JointSamples.to_franka_csv`)."""

FRANKA_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
"""The joints of a Panda, in chain order: a robot with exactly these (after
:meth:`~feasplan.robots.robot.Robot.every_joint`) gets the ``franka`` export."""

MIN_NODES = 200
"""A time law with fewer pieces than this (ruckig's few jerk switches) is sampled at this
many even times as well."""

CHECK_RATE = 1000.0
"""The verification samples a planned motion at this rate [Hz] (Franka's; UR's is 500)
for its exported ``q̈`` and finite-difference jerk."""

MIN_RATE = 1.0
"""The lowest ``--rate`` [Hz] (below it one sample would stand for the whole motion)."""

MAX_RATE = 10_000.0
"""The highest ``--rate`` [Hz]: robot controllers stream at 125 Hz (UR CB3) to 1–4 kHz."""

MAX_SAMPLES = 2_000_000
"""The most samples one export may hold (e.g. 2000 s at 1 kHz)."""


END_SNAP = 1e-9
"""``T·rate`` within this share of an integer counts as that integer (``T = 1 s`` at 500 Hz
ends at ``k = 500``, not 501)."""


def sample_times(duration: float, rate: float | None = None, nodes: np.ndarray | None = None) -> np.ndarray:
    """The export times [s]: ``k/rate`` for ``k = 0 … ⌈T·rate⌉`` (every interval exactly
    ``1/rate``; the last sample at or up to one period after ``T``, where the motion holds
    its final state, see :func:`planned_samples`), or the plan's nodes.

    Args:
        duration: ``T`` [s].
        rate: samples per second [Hz], or ``None`` for the nodes.
        nodes: the plan's own node times (``None``: even times only).

    Raises:
        InvalidInput: ``rate`` is not a positive number, or would give more than
            :data:`MAX_SAMPLES` samples.
    """
    T = float(duration)
    if rate is None:
        base = np.linspace(0.0, T, MIN_NODES + 1)
        if nodes is not None and len(nodes) >= MIN_NODES:
            base = np.asarray(nodes, float)
        elif nodes is not None:
            base = np.concatenate([base, np.asarray(nodes, float)])
        times = np.unique(np.clip(np.concatenate([[0.0, T], base]), 0.0, T))
        return times
    hz = as_scalar(rate, "--rate", positive=True, allowed="a positive number of samples per second [Hz]")
    if not MIN_RATE <= hz <= MAX_RATE:
        raise InvalidInput(f"--rate: {hz:g} Hz is outside what a robot controller streams; allowed: {MIN_RATE:g} … "
                           f"{MAX_RATE:g} Hz (UR 500, Franka 1000)", field="--rate")
    count = math.ceil(T * hz - END_SNAP * max(1.0, T * hz))  # intervals: the last sample at or after T
    if count + 1 > MAX_SAMPLES:
        raise InvalidInput(f"--rate: {hz:g} Hz over {T:.4g} s is {count + 1} samples, more than {MAX_SAMPLES}; "
                           "allowed: a lower rate", field="--rate")
    return np.arange(count + 1) / hz


def planned_samples(trajectory, joint_path, times: np.ndarray, joint_names: tuple[str, ...]) -> JointSamples:
    """A planned motion ``q(σ(t))`` at ``times``: ``q̇ = q'σ̇``, ``q̈ = q''σ̇² + q'σ̈`` (exact);
    after its end ``T`` it holds its final configuration at rest (``q̇ = q̈ = 0``)."""
    times = np.asarray(times, float)
    T = float(trajectory.duration)
    inside = np.minimum(times, T)
    law = trajectory.time_law.evaluate_many(inside)
    q, q1, q2 = joint_path.evaluate_many(law[:, 0])
    sd, sdd = law[:, 1:2], law[:, 2:3]
    qd, qdd = q1 * sd, q2 * sd**2 + q1 * sdd
    after = times > T
    qd[after] = 0.0
    qdd[after] = 0.0
    x, xd, _ = trajectory.sample_many(inside)
    xd[after] = 0.0
    return JointSamples(times, q, qd, qdd, x, xd, tuple(joint_names))


NODE_MERGE_GAP = 1e-9
"""Simulation nodes closer than this [s] are one node (the later kept): the verifying
simulation of a track may land two nodes 1e−16 s apart, and a spline through both divides
by that gap (a q̈ of 1e16 rad/s² in the export)."""


def simulated_samples(t_sim: np.ndarray, q_sim: np.ndarray, qd_sim: np.ndarray, times: np.ndarray | None,
                      trajectory, joint_names: tuple[str, ...]) -> JointSamples:
    """A simulated motion (a track) at ``times`` (``None``: its own nodes).

    ``q`` is the cubic Hermite spline of the nodes' ``(q, q̇)`` (so ``q̇`` is the simulated
    one at every node); ``q̈`` is the derivative of the cubic spline through the nodes' ``q̇``
    (C¹, fourth-order accurate on smooth motions), nodes nearer than
    :data:`NODE_MERGE_GAP` merged first.

    Args:
        t_sim: node times, shape ``(N,)`` [s], non-decreasing.
        q_sim, qd_sim: shape ``(N, n)`` [rad], [rad/s].
        times: the sample times [s] (clipped to the nodes' span).
        trajectory: the task reference (``sample_many(t) → (ξ, ξ̇, ξ̈)``).
        joint_names: ``n`` names.
    """
    from scipy.interpolate import CubicHermiteSpline, CubicSpline  # lazily (start-up)

    t_sim = np.asarray(t_sim, float)
    keep = np.append(np.diff(t_sim) > NODE_MERGE_GAP, True)  # the last of each cluster
    t_n, q_n, qd_n = t_sim[keep], np.asarray(q_sim)[keep], np.asarray(qd_sim)[keep]
    t = t_n if times is None else np.asarray(times, float)
    inside = np.clip(t, t_n[0], t_n[-1])
    x, xd, _ = trajectory.sample_many(inside)
    if t_n.size < 2:
        zeros = np.zeros((t.size, q_n.shape[1]))
        return JointSamples(t, np.repeat(q_n, t.size, axis=0), zeros + qd_n, zeros, x, xd, tuple(joint_names))
    position = CubicHermiteSpline(t_n, q_n, qd_n)
    q, qd, qdd = position(inside), position(inside, 1), CubicSpline(t_n, qd_n).derivative()(inside)
    after = t > t_n[-1]  # a track ends at the reference's speed: it goes on at that speed
    q[after] += (t[after] - t_n[-1])[:, None] * qd_n[-1]
    x[after] += (t[after] - t_n[-1])[:, None] * xd[after]
    qdd[after] = 0.0
    return JointSamples(t, q, qd, qdd, x, xd, tuple(joint_names))


@dataclass(frozen=True)
class JointSamples:
    """Joint positions, velocities and accelerations at sample times.

    Attributes:
        t: times from the start, shape ``(N,)`` [s].
        q, qd, qdd: shape ``(N, n)`` [rad], [rad/s], [rad/s²].
        x, xd: the task reference ``ξ``, ``ξ̇`` at the same times, shape ``(N, m)``.
        joint_names: ``n`` names.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    joint_names: tuple[str, ...]
    joint_units: tuple[str, ...] | None = None

    def columns(self) -> list[str]:
        """The CSV header with units: ``t [s]``, then ``q.<joint> [rad]``, ``qd.<joint> [rad/s]``,
        ``qdd.<joint> [rad/s²]`` (``[m]``, ``[m/s]``, ``[m/s²]`` for a prismatic joint)."""
        units = self.joint_units or ("rad",) * len(self.joint_names)
        kinds = (("q", ""), ("qd", "/s"), ("qdd", "/s²"))
        return ["t [s]", *(f"{kind}.{name} [{unit}{suffix}]" for kind, suffix in kinds
                           for name, unit in zip(self.joint_names, units, strict=True))]

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """A header row (:meth:`columns`), then one row per sample: ``t, q…, q̇…, q̈…`` (full
        precision); the text, also written to ``path`` (whole or not at all) when given."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns())
        for row in np.column_stack([self.t, self.q, self.qd, self.qdd]) + 0.0:  # no -0.0
            writer.writerow([repr(float(v)) for v in row])
        text = buf.getvalue()
        if path is not None:
            from ..util.files import write_atomic

            write_atomic(os.fspath(path), text.encode())
        return text

    def to_joint_trajectory(self) -> dict[str, object]:
        """The ROS 2 ``trajectory_msgs/JointTrajectory`` fields: ``joint_names`` and
        ``points[]`` with ``positions``, ``velocities``, ``accelerations`` and
        ``time_from_start: {sec, nanosec}`` (the header is the sender's to fill)."""
        points = []
        for k, t in enumerate(self.t):
            sec = int(math.floor(t))
            nanosec = int(round((t - sec) * 1e9))
            if nanosec >= 1_000_000_000:
                sec, nanosec = sec + 1, nanosec - 1_000_000_000
            points.append({"positions": (self.q[k] + 0.0).tolist(), "velocities": (self.qd[k] + 0.0).tolist(),
                           "accelerations": (self.qdd[k] + 0.0).tolist(),
                           "time_from_start": {"sec": sec, "nanosec": nanosec}})
        return {"joint_names": list(self.joint_names), "points": points}

    def every_joint(self, robot) -> JointSamples:
        """These samples with every joint of ``robot``, locked ones included (at their constant,
        at rest), in chain order and by their own names — what a robot controller takes
        (ROS 2's joint_trajectory_controller refuses a partial goal by default; libfranka
        wants seven joints)."""
        names, q = robot.every_joint(self.q)
        units = tuple(robot.joint_unit(name) for name in names)
        if names == self.joint_names:
            return JointSamples(self.t, self.q, self.qd, self.qdd, self.x, self.xd, names, units)
        qd = robot.every_joint(self.qd)[1]
        qdd = robot.every_joint(self.qdd)[1]
        moving = np.array([name in self.joint_names for name in names])
        qd[:, ~moving] = 0.0
        qdd[:, ~moving] = 0.0
        return JointSamples(self.t, q, qd, qdd, self.x, self.xd, names, units)

    def to_franka_csv(self, robot) -> bytes | None:
        """libfranka's Cartesian stream of these samples (of ``robot``'s free joints), or
        ``None`` when ``robot`` is not a Panda (:data:`FRANKA_JOINTS`).

        Columns: ``t`` [s]; ``O_T_EE[0] … O_T_EE[15]``, the task frame's pose in the base
        frame as a 4×4 homogeneous matrix in column-major order (libfranka's
        ``CartesianPose``; the flange ``panda_link8`` unless the spec has a ``tool``) [m];
        ``elbow[0]`` = ``q3`` [rad] and ``elbow[1]`` = ``sign q4`` (its "flip direction",
        −1 within the Panda's limits) — the elbow that, with the pose, fixes the seven joints.
        A locked ``panda_joint3`` is its constant."""
        names, q_all = robot.every_joint(self.q)
        if tuple(names) != FRANKA_JOINTS:
            return None
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(["t [s]", *(f"O_T_EE[{i}]" for i in range(16)), "elbow[0] [rad]", "elbow[1]"])
        for t, q, q7 in zip(self.t, self.q, q_all, strict=True):
            p, R = robot.tip_pose(q)
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, p
            row = [float(t), *T.flatten(order="F"), float(q7[2]), 1.0 if q7[3] > 0 else -1.0]
            writer.writerow([repr(float(v) + 0.0) for v in row])
        return buf.getvalue().encode()

    def to_dict(self) -> dict[str, object]:
        """The arrays as lists (the ``trajectory`` of a result document)."""
        return {"joint_names": list(self.joint_names), "t": self.t.tolist(), "q": self.q.tolist(),
                "qd": self.qd.tolist(), "qdd": self.qdd.tolist(), "x": self.x.tolist(), "xd": self.xd.tolist()}
