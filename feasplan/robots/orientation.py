"""Task coordinates of a tip transform: position, and pose with a centred orientation chart.

A non-redundant 6-DOF arm needs 6 task coordinates. feasplan uses the position ``p(q)``
[m] and three orientation coordinates ``φ(q)`` of a chart **centred** on a reference
rotation ``R0`` (docs/method.md §1). With ``A = R0ᵀ R(q)`` (the rotation relative to ``R0``,
expressed in the ``R0`` frame), ``θ`` its angle and ``k`` its unit axis:

- ``chart="quaternion"`` (the default):

  .. math:: φ = \\frac{\\operatorname{vee}(A - A^T)}{\\sqrt{1 + \\operatorname{tr} A}}
            = 2 \\sin(θ/2)\\, k ,

  twice the vector part of the unit quaternion of ``A`` (scalar part ``≥ 0``). A chart for
  ``θ < π`` (``|φ| < 2``); its derivatives are finite at ``A = I``.
- ``chart="skew"``:

  .. math:: φ = \\tfrac12 \\operatorname{vee}(A - A^T) = \\sin θ\\, k ,

  a chart for ``θ < π/2`` only (``|φ| < 1``).

``vee`` maps a skew matrix ``[w]×`` to ``w``. No ``acos``/``log`` is used: the rotation
vector ``θ k`` through ``acos`` has a NaN derivative at ``A = I``.

Both charts equal the rotation vector ``θ k`` of ``A`` up to third order
(``2 sin(θ/2) = θ − θ³/24 + …``, ``sin θ = θ − θ³/6 + …``), so at the centre
``q_ref`` the value (``0``), the Jacobian and ``∂J/∂q`` — hence the paper's ``a``, ``B``, ``C`` —
are the same for both and for the rotation vector. At the centre the chart velocity is
the angular velocity expressed in the ``R0`` frame:

.. math:: \\dot φ = R_0^T ω , \\qquad J_φ(q_{ref}) = R_0^T J_ω(q_{ref}),

with ``J_ω`` the angular part of the geometric (world-frame) Jacobian.

Task names: ``("x [m]", "y [m]", "z [m]", "φx [rad]", "φy [rad]", "φz [rad]")``; ``φ`` is
in the axes of the chart centre ``R0``. By default ``R0 = R(q = 0)``; ``reference``
chooses another configuration, and :meth:`Robot.centred_at` rebuilds the robot with the
chart centred at any ``q_ref`` (the planner centres it at the singular configuration).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from ..errors import InvalidInput, InvalidRobotSpec
from .limits import JointLimits
from .robot import Robot
from .rotations import checked_rotation

__all__ = ["CHARTS", "TASKS", "POSITION_NAMES", "ORIENTATION_NAMES", "vee",
           "orientation_chart", "chart_coordinates", "chart_rotation", "check_task",
           "task_robot"]

#: Orientation charts (see the module docstring).
CHARTS = ("quaternion", "skew")
#: Task kinds and their dimension.
TASKS = {"position": 3, "pose": 6}
POSITION_NAMES = ("x [m]", "y [m]", "z [m]")
ORIENTATION_NAMES = ("φx [rad]", "φy [rad]", "φz [rad]")


def vee(S: ca.SX | np.ndarray) -> ca.SX | np.ndarray:
    """``(S[2,1] − S[1,2], S[0,2] − S[2,0], S[1,0] − S[0,1]) / 2`` (vee of the skew part).

    Args:
        S: a ``(3, 3)`` matrix, casadi SX or numpy.

    Returns:
        shape ``(3, 1)`` SX or ``(3,)`` numpy.
    """
    if isinstance(S, (ca.SX, ca.MX, ca.DM)):
        return 0.5 * ca.vertcat(S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1])
    S = np.asarray(S, dtype=float)
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


def _check_chart(chart: str) -> None:
    if chart not in CHARTS:
        raise InvalidInput(f"orientation chart {chart!r} is not known; "
                           f"allowed: {', '.join(CHARTS)}")


def orientation_chart(R: ca.SX, R0: np.ndarray, chart: str = "quaternion") -> ca.SX:
    """Chart coordinates ``φ`` of ``R`` centred on ``R0``, casadi SX of shape ``(3, 1)``.

    Args:
        R: rotation, casadi SX of shape ``(3, 3)`` (a function of ``q``).
        R0: the centre, numpy ``(3, 3)`` rotation.
        chart: ``"quaternion"`` (``φ = 2 sin(θ/2) k``) or ``"skew"`` (``φ = sin θ k``).
    """
    _check_chart(chart)
    A = ca.mtimes(ca.DM(checked_rotation(R0, "R0")).T, R)
    w = vee(A)  # sin θ · k
    if chart == "skew":
        return w
    return 2 * w / ca.sqrt(1 + ca.trace(A))


def chart_coordinates(R: object, R0: object, chart: str = "quaternion") -> np.ndarray:
    """Numeric chart coordinates ``φ`` (3,) of a rotation ``R`` (3, 3) about ``R0``."""
    _check_chart(chart)
    A = checked_rotation(R0, "R0").T @ checked_rotation(R, "R")
    w = vee(A)
    if chart == "skew":
        return w
    return 2 * w / np.sqrt(max(1 + np.trace(A), 1e-300))


def chart_rotation(phi: object, R0: object, chart: str = "quaternion") -> np.ndarray:
    """The rotation ``R = R0 · exp([θ k]×)`` with chart coordinates ``φ`` (inverse chart).

    Args:
        phi: chart coordinates, shape ``(3,)``; ``|φ| < 2`` (quaternion) or ``< 1`` (skew).
        R0: the centre, ``(3, 3)``.

    Returns:
        ``R``, shape ``(3, 3)``.
    """
    _check_chart(chart)
    phi = np.asarray(phi, dtype=float).reshape(3)
    size = float(np.linalg.norm(phi))
    limit = 2.0 if chart == "quaternion" else 1.0
    if size >= limit:
        raise InvalidInput(f"chart coordinates φ = {phi.tolist()} have |φ| = {size:.6g}, outside "
                           f"the {chart} chart (|φ| < {limit})")
    theta = 2 * np.arcsin(size / 2) if chart == "quaternion" else np.arcsin(size)
    k = phi / size if size > 0 else np.zeros(3)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return checked_rotation(R0, "R0") @ (np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K)


def check_task(task: object, n_joints: int, model: str,
               joint_names: Sequence[str] | None = None) -> str:
    """Validate a ``task`` spec value against the number of joints; return the task kind.

    ``None`` picks ``"position"`` for 3 to 5 joints and ``"pose"`` for 6 or more. The task may
    have fewer coordinates than the chain has joints (a redundant arm: the kernel is planned
    too, docs/method.md §11), not more.

    Args:
        joint_names: the chain's joint names, named in the hint to ``lock`` joints of a
            redundant chain (:mod:`feasplan.robots.modifiers`).

    Raises:
        InvalidRobotSpec: an unknown task, or a joint count that does not match it (for more
            joints than the task, the message suggests ``lock`` with how many joints).
    """
    allowed = ", ".join(f"{k} ({v} or more joints)" for k, v in TASKS.items())
    names = (f" ({', '.join(joint_names)})"
             if joint_names and not all(name in model for name in joint_names) else "")
    if task is None:
        fitting = [kind for kind, dim in TASKS.items() if dim <= n_joints]
        if fitting:
            return max(fitting, key=lambda kind: TASKS[kind])
        raise InvalidRobotSpec(f"robot {model}: {n_joints} joints, fewer than any task has coordinates; "
                               f"allowed: {allowed}")
    if task not in TASKS:
        raise InvalidRobotSpec(f"robot {model}: task must be one of {', '.join(TASKS)}, "
                               f"got {task!r}")
    if TASKS[task] > n_joints:
        raise InvalidRobotSpec(f"robot {model}: task {task} has {TASKS[task]} coordinates but the "
                               f"chain has {n_joints} joints{names}; feasplan needs at least as many joints as task "
                               f"coordinates; allowed: {allowed}")
    return str(task)


def task_robot(name: str, q: ca.SX, T: ca.SX, *, task: str, joint_names: Sequence[str],
               limits: JointLimits, params: Mapping[str, object] | None = None,
               named_configurations: Mapping[str, object] | None = None,
               reference: object = None, chart: str = "quaternion", skeleton: ca.SX | None = None) -> Robot:
    """A :class:`Robot` whose task is the position or the pose of the tip transform ``T(q)``.

    Args:
        name: robot name.
        q: joint symbol, casadi SX ``(n, 1)``.
        T: tip transform, casadi SX ``(4, 4)``.
        task: ``"position"`` (``x = p``, 3 coordinates) or ``"pose"`` (``x = (p, φ)``, 6).
        joint_names, limits, params, named_configurations: passed to :class:`Robot`.
        reference: for ``"pose"``: where the orientation chart is centred: ``None``
            (``q = 0``), the name of a named configuration, or a joint vector ``(n,)``.
        chart: the orientation chart (see the module docstring).

    Returns:
        the Robot; for ``"pose"`` its ``recentre`` rebuilds it centred at any ``q_ref``.
    """
    if task not in TASKS:
        raise InvalidInput(f"robot {name}: task must be one of {', '.join(TASKS)}, got {task!r}")
    if T.shape != (4, 4):
        raise InvalidInput(f"robot {name}: tip transform must be (4, 4), got {T.shape}")
    _check_chart(chart)
    params = dict(params or {})
    named = {k: np.asarray(v, dtype=float) for k, v in (named_configurations or {}).items()}
    p = T[:3, 3]
    tip = ca.Function("tip", [q], [p, T[:3, :3]])
    bones = None if skeleton is None else ca.Function("skeleton", [q], [skeleton])
    if task == "position":
        return Robot(name, q, p, tuple(joint_names), POSITION_NAMES, limits, params=params,
                     named_configurations=named, tip=tip, skeleton=bones)
    n = q.shape[0]
    q_ref = _reference(reference, n, named, name)
    R_of_q = ca.Function("R", [q], [T[:3, :3]])
    R0 = R_of_q(q_ref).full()
    x = ca.vertcat(p, orientation_chart(T[:3, :3], R0, chart))

    def recentre(q_new: np.ndarray) -> Robot:
        centre = [float(v) for v in np.asarray(q_new, dtype=float).ravel()]
        return task_robot(name, q, T, task=task, joint_names=joint_names, limits=limits,
                          params={**params, "reference": centre}, named_configurations=named,
                          reference=np.asarray(centre), chart=chart, skeleton=skeleton)

    return Robot(name, q, x, tuple(joint_names), POSITION_NAMES + ORIENTATION_NAMES, limits,
                 params=params, named_configurations=named, recentre=recentre, tip=tip,
                 chart_centre=R0, chart=chart, skeleton=bones)


def _reference(reference: object, n: int, named: Mapping[str, np.ndarray],
               model: str) -> np.ndarray:
    if reference is None:
        return np.zeros(n)
    if isinstance(reference, str):
        if reference not in named:
            from ..errors import did_you_mean
            allowed = ", ".join(sorted(named)) or "none"
            raise InvalidRobotSpec(f"robot {model}: reference {reference!r} is not a named "
                                   f"configuration{did_you_mean(reference, named)}; "
                                   f"named: {allowed}")
        return named[reference].copy()
    try:
        arr = np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise InvalidRobotSpec(f"robot {model}: reference must be a named configuration or "
                               f"{n} finite joint values, got {reference!r}")
    return arr
