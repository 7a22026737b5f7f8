"""The catalog's models (builders marked with :func:`~feasplan.robots.spec.catalog_model`).

=========  ======  ==================  ===================================================
model      joints  task                named configurations (each singular, rank n − 1)
=========  ======  ==================  ===================================================
planar3r   3       (x, y, φ)           stretched, folded
elbow3     3       tip position        elbow (stretched), folded (if l2 ≠ l3), shoulder
puma560    6       pose                wrist, elbow, shoulder
ur5        6       pose                wrist, elbow, shoulder
panda      7       pose (redundant)    elbow (rank 5), ready (regular); :mod:`.arms`
iiwa14     7       pose (redundant)    elbow, aligned (rank 5), ready (regular)
dh         3 or 6  position or pose    none (a DH table given in the spec)
urdf       3 or 6  position or pose    none (see :mod:`feasplan.robots.urdf`)
=========  ======  ==================  ===================================================

(``dh`` and ``urdf``: at least 3 or 6 free joints after any ``lock``; more make the arm
redundant, planned with all of them.)

6-DOF models take the pose task of :mod:`feasplan.robots.orientation` (position plus an
orientation chart centred at ``reference``, default ``q = 0``; ``robot.centred_at(q)``
recentres it). Every model's joint limits are documented on its builder; override them
with ``robot.limits.replace(...)``. Every model also takes ``lock`` (joints held fixed) and
``tool`` (a fixed offset of the tip frame), see :mod:`feasplan.robots.modifiers`.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..errors import InvalidRobotSpec
from .chains import DHLink, dh_chain, skeleton_of
from .limits import JointLimits
from .modifiers import MODIFIER_PARAMETERS, Lock, Tool, chain_robot, elbow3_frame, planar_tool
from .robot import Robot, symbols
from .spec import ModelParameter, catalog_model

__all__ = ["planar2r", "planar3r", "elbow3", "puma560", "ur5", "dh", "PUMA560_DH", "UR5_DH",
           "UR5_JOINT_NAMES", "PUMA560_JOINT_NAMES"]

UR5_JOINT_NAMES = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                   "wrist_2_joint", "wrist_3_joint")
"""Universal Robots' joint names (ur_description, ur_robot_driver), joints 1–6."""

PUMA560_JOINT_NAMES = ("waist", "shoulder", "elbow", "wrist_rotation", "wrist_bend", "flange")
"""The PUMA 560's conventional joint names (Unimation's), joints 1–6."""

_REFERENCE = ModelParameter(None, "where the orientation chart is centred: a named "
                                  "configuration or n joint values [rad] (default q = 0)", "any")


def _centre(reference: object) -> dict[str, object]:
    """``params`` entry of the chart centre (omitted when it is the default ``q = 0``)."""
    return {} if reference is None else {"reference": reference}


def _names(n: int) -> tuple[str, ...]:
    return tuple(f"q{i + 1}" for i in range(n))


# -- planar 2R (the paper's robot) -----------------------------------------------------

@catalog_model("planar2r", {"l1": ModelParameter(1.0, "first link length [m]"),
                            "l2": ModelParameter(1.0, "second link length [m]"),
                            **MODIFIER_PARAMETERS},
               "planar 2R arm, task (x, y); the paper's example (singular at q2 = 0 and q2 = π)")
def planar2r(l1: float = 1.0, l2: float = 1.0, lock: object = None, tool: object = None) -> Robot:
    """Planar 2R arm: ``x = (l1 cos q1 + l2 cos(q1+q2), l1 sin q1 + l2 sin(q1+q2))``.

    Singular where ``sin q2 = 0``: stretched (``q2 = 0``, reach ``l1 + l2``) and folded
    (``q2 = π``, reach ``|l1 − l2|``). ``tool: {xyz: [dx, dy]}`` [m] moves the tip point in the
    second link's frame (``x`` along the link), see :func:`~feasplan.robots.modifiers.planar_tool`.
    """
    q = symbols(2)
    frame = Tool.parse(tool, "planar2r", planar=True)
    x = ca.vertcat(*planar_tool(frame, l1 * ca.cos(q[0]) + l2 * ca.cos(q[0] + q[1]),
                                l1 * ca.sin(q[0]) + l2 * ca.sin(q[0] + q[1]), q[0] + q[1]))
    limits = JointLimits(np.full(2, -2 * np.pi), np.full(2, 2 * np.pi),
                         np.full(2, 2.0), np.full(2, 20.0))
    elbow = (l1 * ca.cos(q[0]), l1 * ca.sin(q[0]))
    bones = ca.horzcat(ca.DM.zeros(3, 1), ca.vertcat(*elbow, 0), ca.vertcat(x[0], x[1], 0))
    return _task_map_robot("planar2r", q, x, ("q1", "q2"), ("x [m]", "y [m]"), limits,
                           {"l1": l1, "l2": l2},
                           {"stretched": [0.0, 0.0], "folded": [0.0, np.pi]}, lock, frame, skeleton=bones)


def _task_map_robot(name: str, q: ca.SX, x: ca.SX, joint_names: tuple[str, ...],
                    task_names: tuple[str, ...], limits: JointLimits, params: dict[str, object],
                    named: dict[str, list[float]], lock: object, frame: Tool | None,
                    tip: tuple[ca.SX, ca.SX] | None = None, skeleton: ca.SX | None = None) -> Robot:
    """A Robot of a task map ``x(q)`` built directly (no chain), with ``lock`` substituted in
    ``x`` (and in the tip frame ``(p (3, 1) [m], R (3, 3))`` when given) and the tool recorded
    in ``params`` (the builder has applied it to ``x``)."""
    locked = Lock.resolve(lock, joint_names, limits, name)
    locked.check_square(x.shape[0])
    reduced = locked.reduce(q, x, limits, named)
    tip_function = None
    if tip is not None:
        tip_function = ca.Function("tip", [reduced.q], [locked.substitute(e, q, reduced.q) for e in tip])
    bones = None
    if skeleton is not None:
        bones = ca.Function("skeleton", [reduced.q], [locked.substitute(skeleton, q, reduced.q)])
    extra = {**locked.params(), **(frame.params() if frame is not None else {})}
    return Robot(name, reduced.q, reduced.expr, reduced.joint_names, task_names, reduced.limits,
                 params={**params, **extra}, named_configurations=reduced.named_configurations,
                 tip=tip_function, skeleton=bones)


# -- planar 3R ----------------------------------------------------------------------------

@catalog_model("planar3r", {"l1": ModelParameter(1.0, "first link length [m]"),
                            "l2": ModelParameter(1.0, "second link length [m]"),
                            "l3": ModelParameter(0.5, "third link length [m]"),
                            **MODIFIER_PARAMETERS},
               "planar 3R arm, task (x, y, φ); singular where sin q2 = 0")
def planar3r(l1: float = 1.0, l2: float = 1.0, l3: float = 0.5, lock: object = None,
             tool: object = None) -> Robot:
    """Planar 3R arm with task ``(x, y, φ)``, ``φ = q1 + q2 + q3`` [rad].

    .. math::

        x = l_1 c_1 + l_2 c_{12} + l_3 c_{123}, \\quad
        y = l_1 s_1 + l_2 s_{12} + l_3 s_{123}, \\quad φ = q_1 + q_2 + q_3

    ``det J = l1 l2 sin q2``: singular at ``q2 = 0`` (``stretched``, named ``(0, 0, 0)``)
    and ``q2 = π`` (``folded``, ``(0, π, 0)``), whatever ``q3``. With ``l1 = l2`` (the
    default) the folded wrist point sits on the base joint, so the null direction there is
    a self-motion and the paper's ``a`` is 0.
    Limits: ``|q| ≤ 2π`` [rad], ``|q̇| ≤ 2`` [rad/s], ``|q̈| ≤ 20`` [rad/s²].
    ``tool: {xyz: [dx, dy], rpy: [0, 0, yaw]}`` moves the tip point by ``(dx, dy)`` [m] in the
    third link's frame and adds ``yaw`` [rad] to ``φ``.
    """
    q = symbols(3)
    a1, a12, a123 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    frame = Tool.parse(tool, "planar3r", planar=True)
    x, y = planar_tool(frame, l1 * ca.cos(a1) + l2 * ca.cos(a12) + l3 * ca.cos(a123),
                       l1 * ca.sin(a1) + l2 * ca.sin(a12) + l3 * ca.sin(a123), a123)
    phi = a123 if frame is None or frame.rpy[2] == 0 else a123 + frame.rpy[2]
    limits = JointLimits.uniform(3, 2.0, 20.0, (-2 * np.pi, 2 * np.pi))
    bones = ca.horzcat(ca.DM.zeros(3, 1), ca.vertcat(l1 * ca.cos(a1), l1 * ca.sin(a1), 0),
                       ca.vertcat(l1 * ca.cos(a1) + l2 * ca.cos(a12), l1 * ca.sin(a1) + l2 * ca.sin(a12), 0),
                       ca.vertcat(x, y, 0))
    return _task_map_robot("planar3r", q, ca.vertcat(x, y, phi), _names(3),
                           ("x [m]", "y [m]", "φ [rad]"), limits, {"l1": l1, "l2": l2, "l3": l3},
                           {"stretched": [0.0, 0.0, 0.0], "folded": [0.0, np.pi, 0.0]}, lock, frame,
                           skeleton=bones)


# -- anthropomorphic 3-DOF arm --------------------------------------------------------------

@catalog_model("elbow3", {"d1": ModelParameter(0.5, "shoulder height above the base [m]", "real"),
                          "l2": ModelParameter(1.0, "upper arm length [m]"),
                          "l3": ModelParameter(0.8, "forearm length [m]"),
                          **MODIFIER_PARAMETERS},
               "3-DOF anthropomorphic arm (yaw, shoulder, elbow), task = tip position")
def elbow3(d1: float = 0.5, l2: float = 1.0, l3: float = 0.8, lock: object = None,
           tool: object = None) -> Robot:
    """Anthropomorphic arm: base yaw ``q1`` about ``z``, shoulder ``q2`` and elbow ``q3``
    pitch joints; task = tip position ``(x, y, z)`` [m].

    .. math::

        r = l_2 c_2 + l_3 c_{23}, \\quad
        (x, y, z) = (r c_1,\\ r s_1,\\ d_1 + l_2 s_2 + l_3 s_{23})

    (``q2 = 0``: upper arm horizontal; positive ``q2``, ``q3`` raise the arm).
    ``det J = −l2 l3 r sin q3``: singular at

    - ``elbow``: arm stretched, ``q = (0, π/6, 0)``;
    - ``folded``: ``q = (0, π/6, π)`` (only when ``l2 ≠ l3``, else the tip is also on the
      base axis);
    - ``shoulder``: tip on the base ``z`` axis (``r = 0``): ``q3 = π/2``,
      ``q2 = atan2(l2, l3)``; ``v_n`` turns ``q1`` alone, an exact self-motion (``a = 0``).

    Limits: ``|q| ≤ 2π`` [rad], ``|q̇| ≤ 2`` [rad/s], ``|q̈| ≤ 20`` [rad/s²].
    The tip frame (``robot.tip``) has ``x`` along the forearm
    (:func:`~feasplan.robots.modifiers.elbow3_frame`); ``tool: {xyz, rpy}`` is an offset in it.
    """
    q = symbols(3)
    r = l2 * ca.cos(q[1]) + l3 * ca.cos(q[1] + q[2])
    x = ca.vertcat(r * ca.cos(q[0]), r * ca.sin(q[0]),
                   d1 + l2 * ca.sin(q[1]) + l3 * ca.sin(q[1] + q[2]))
    R = elbow3_frame(q)
    frame = Tool.parse(tool, "elbow3")
    if frame is not None:
        x = x + ca.mtimes(R, ca.DM(frame.xyz))
        R = ca.mtimes(R, ca.DM(frame.transform()[:3, :3]))
    named = {"elbow": [0.0, np.pi / 6, 0.0],
             "shoulder": [0.0, math.atan2(l2, l3), np.pi / 2]}
    if abs(l2 - l3) > 1e-9 * max(l2, l3):
        named["folded"] = [0.0, np.pi / 6, np.pi]
    limits = JointLimits.uniform(3, 2.0, 20.0, (-2 * np.pi, 2 * np.pi))
    elbow = ca.vertcat(l2 * ca.cos(q[1]) * ca.cos(q[0]), l2 * ca.cos(q[1]) * ca.sin(q[0]), d1 + l2 * ca.sin(q[1]))
    bones = ca.horzcat(ca.DM.zeros(3, 1), ca.DM([0, 0, d1]), elbow, x)
    return _task_map_robot("elbow3", q, x, _names(3), ("x [m]", "y [m]", "z [m]"), limits,
                           {"d1": d1, "l2": l2, "l3": l3}, named, lock, frame, tip=(x, R), skeleton=bones)


# -- PUMA 560 --------------------------------------------------------------------------------

#: Standard DH table of the PUMA 560 (Corke's model, base height 0.672 m).
PUMA560_DH = (DHLink(d=0.672, a=0.0, alpha=np.pi / 2),
              DHLink(d=0.0, a=0.4318, alpha=0.0),
              DHLink(d=0.15005, a=0.0203, alpha=-np.pi / 2),
              DHLink(d=0.4318, a=0.0, alpha=np.pi / 2),
              DHLink(d=0.0, a=0.0, alpha=-np.pi / 2),
              DHLink(d=0.0, a=0.0, alpha=0.0))


def _puma_named() -> dict[str, list[float]]:
    a2, a3, d4 = PUMA560_DH[1].a, PUMA560_DH[2].a, PUMA560_DH[3].d
    q3_stretched = -math.atan2(d4, a3)  # forearm aligned with the upper arm
    return {
        "wrist": [0.0, np.pi / 4, -np.pi / 4, 0.0, 0.0, 0.0],
        "elbow": [0.0, np.pi / 4, q3_stretched, 0.0, np.pi / 4, 0.0],
        # wrist centre in the plane of z0 and the shoulder axis (radial reach 0), q3 = 0
        "shoulder": [0.0, math.atan2(a2 + a3, d4), 0.0, 0.0, np.pi / 4, 0.0],
    }


@catalog_model("puma560", {"reference": _REFERENCE, **MODIFIER_PARAMETERS},
               "Unimation PUMA 560 (standard DH, Corke), task = pose (position + centred chart)")
def puma560(reference: object = None, lock: object = None, tool: object = None) -> Robot:
    """Unimation PUMA 560, standard DH (Corke's Robotics Toolbox model):

    ``d = [0.672, 0, 0.15005, 0.4318, 0, 0]`` [m], ``a = [0, 0.4318, 0.0203, 0, 0, 0]`` [m],
    ``α = [π/2, 0, −π/2, π/2, −π/2, 0]`` [rad]; task = pose (6). Spherical wrist, so
    ``det J`` factors into shoulder, elbow and wrist terms. Named singular configurations:

    - ``wrist``: ``q5 = 0`` (axes 4 and 6 aligned), ``q = (0, π/4, −π/4, 0, 0, 0)``;
      ``v_n = ±(0, 0, 0, 1, 0, −1)/√2`` is an exact self-motion, so ``a = 0``;
    - ``elbow``: forearm aligned with the upper arm (wrist centre at maximal distance from
      the shoulder axis). With the forearm offset ``a3``, that is **not** ``q3 = 0`` but
      ``q3 = −atan2(d4, a3) ≈ −1.52382`` [rad]:
      ``q = (0, π/4, −atan2(d4, a3), 0, π/4, 0)``;
    - ``shoulder``: the wrist centre in the plane of the base axis ``z0`` and the shoulder
      axis (its radial reach ``a2 c2 + a3 c23 − d4 s23`` is 0; with the shoulder offset
      ``d3`` it cannot reach ``z0`` itself): ``q = (0, atan2(a2 + a3, d4), 0, 0, π/4, 0)``.

    Limits: positions Corke's ``qlim`` [deg] ``[−160, 160], [−45, 225], [−225, 45],
    [−110, 170], [−100, 100], [−266, 266]``; nominal (not datasheet) speeds
    ``[2.5, 2.5, 2.5, 5, 5, 5]`` [rad/s] and accelerations ``[10, 10, 10, 20, 20, 20]``
    [rad/s²].
    """
    q = symbols(6)
    deg = np.pi / 180
    lower = np.array([-160, -45, -225, -110, -100, -266]) * deg
    upper = np.array([160, 225, 45, 170, 100, 266]) * deg
    limits = JointLimits(lower, upper, np.array([2.5, 2.5, 2.5, 5.0, 5.0, 5.0]),
                         np.array([10.0, 10.0, 10.0, 20.0, 20.0, 20.0]))
    origins: list = []
    T = dh_chain(q, PUMA560_DH, origins=origins)
    return chain_robot("puma560", q, T, task="pose", model="puma560", skeleton=skeleton_of(origins),
                       joint_names=PUMA560_JOINT_NAMES, limits=limits, params=_centre(reference),
                       named_configurations=_puma_named(), reference=reference, lock=lock, tool=tool)


# -- UR5 -------------------------------------------------------------------------------------

#: Standard DH table of the Universal Robots UR5 (as published by UR).
UR5_DH = (DHLink(d=0.089159, a=0.0, alpha=np.pi / 2),
          DHLink(d=0.0, a=-0.425, alpha=0.0),
          DHLink(d=0.0, a=-0.39225, alpha=0.0),
          DHLink(d=0.10915, a=0.0, alpha=np.pi / 2),
          DHLink(d=0.09465, a=0.0, alpha=-np.pi / 2),
          DHLink(d=0.0823, a=0.0, alpha=0.0))


def _ur5_named() -> dict[str, list[float]]:
    a2, a3, d5 = UR5_DH[1].a, UR5_DH[2].a, UR5_DH[4].d
    # shoulder: a2 c2 + a3 c23 + d5 s234 = 0 with q3 = −π/2, q4 = 0 (c23 = s2, s234 = −c2):
    # (a2 − d5) c2 + a3 s2 = 0 → q2 = atan2(a2 − d5, −a3)
    return {
        "wrist": [0.0, -np.pi / 4, -np.pi / 2, 0.0, 0.0, 0.0],
        "elbow": [0.0, -np.pi / 4, 0.0, -np.pi / 4, np.pi / 2, 0.0],
        "shoulder": [0.0, math.atan2(a2 - d5, -a3), -np.pi / 2, 0.0, np.pi / 2, 0.0],
    }


@catalog_model("ur5", {"reference": _REFERENCE, **MODIFIER_PARAMETERS},
               "Universal Robots UR5 (standard DH), task = pose (position + centred chart)")
def ur5(reference: object = None, lock: object = None, tool: object = None) -> Robot:
    """Universal Robots UR5, standard DH:

    ``d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]`` [m],
    ``a = [0, −0.425, −0.39225, 0, 0, 0]`` [m], ``α = [π/2, 0, 0, π/2, −π/2, 0]`` [rad];
    task = pose (6). ``det J ∝ s3 · s5 · (a2 c2 + a3 c23 + d5 s234)``. Named singular
    configurations (each with exactly one factor zero):

    - ``wrist``: ``q5 = 0`` (axes 4 and 6 parallel), ``q = (0, −π/4, −π/2, 0, 0, 0)``.
      The wrist is not spherical (axes 4 and 6 are ``d5`` apart), so ``v_n`` is not the
      pure counter-rotation of joints 4 and 6: it also moves the parallel joints 2 and 3,
      ``v_n ≈ ±(0, 0.154, −0.154, −0.690, 0, 0.690)``. It is still a self-motion (joints
      2, 3, 4, 6 are four parallel axes for a planar task of dimension 3), so ``a = 0``;
    - ``elbow``: ``q3 = 0`` (arm stretched), ``q = (0, −π/4, 0, −π/4, π/2, 0)``;
    - ``shoulder``: ``a2 c2 + a3 c23 + d5 s234 = 0``: the intersection of axes 5 and 6
      (the frame-5 origin) lies in the plane through axis 1 parallel to axes 2–4 (the
      UR5's "wrist centre on the axis of joint 1", up to the shoulder offset ``d4``):
      ``q = (0, atan2(a2 − d5, −a3), −π/2, 0, π/2, 0)``, ``q2 ≈ −0.92421`` [rad].

    Limits (UR5 datasheet): ``|q| ≤ 2π`` [rad], ``|q̇| ≤ π`` [rad/s]; nominal
    ``|q̈| ≤ 15`` [rad/s²].
    """
    q = symbols(6)
    limits = JointLimits.uniform(6, np.pi, 15.0, (-2 * np.pi, 2 * np.pi))
    origins: list = []
    T = dh_chain(q, UR5_DH, origins=origins)
    return chain_robot("ur5", q, T, task="pose", model="ur5", skeleton=skeleton_of(origins),
                       joint_names=UR5_JOINT_NAMES, limits=limits, params=_centre(reference),
                       named_configurations=_ur5_named(), reference=reference, lock=lock, tool=tool)


# -- a DH table from the spec ----------------------------------------------------------------

@catalog_model("dh", {"d": ModelParameter(None, "link offsets d_i [m] (n numbers)", "any"),
                      "a": ModelParameter(None, "link lengths a_i [m] (n numbers)", "any"),
                      "alpha": ModelParameter(None, "link twists α_i [rad] (n numbers)", "any"),
                      "offset": ModelParameter(None, "joint offsets θ_i at q = 0 [rad] "
                                                     "(n numbers, default 0)", "any"),
                      "joint_types": ModelParameter(None, "one letter a joint, R (revolute) or "
                                                          "P (prismatic); default all R", "any"),
                      "task": ModelParameter(None, "position (3 joints) or pose (6 joints); "
                                                   "default from the joint count", "any"),
                      "reference": _REFERENCE, **MODIFIER_PARAMETERS},
               "serial arm from a standard DH table given in the spec (3 joints + position "
               "or 6 joints + pose, after any lock)")
def dh(d: object = None, a: object = None, alpha: object = None, offset: object = None,
       joint_types: object = None, task: object = None, reference: object = None,
       lock: object = None, tool: object = None) -> Robot:
    """A serial arm from a standard DH table (see :mod:`feasplan.robots.chains`).

    ``d``, ``a``, ``alpha`` (and ``offset``) are lists of ``n`` finite numbers, or strings
    of numbers separated by spaces or ``;`` (for the ``name:key=value`` syntax);
    ``joint_types`` is a string such as ``"RRP"``. The task must be square: 3 joints with
    ``position`` or 6 joints with ``pose``, counting the joints left free by ``lock`` (joint
    names ``q1 … qn``, see :mod:`feasplan.robots.modifiers`); ``reference`` has one value a
    free joint.

    Limits: revolute ``|q| ≤ 2π`` [rad], prismatic ``|q| ≤ 1`` [m]; ``|q̇| ≤ 2`` [rad/s or
    m/s], ``|q̈| ≤ 20`` [rad/s² or m/s²].
    """
    table = {"d": _numbers("d", d), "a": _numbers("a", a), "alpha": _numbers("alpha", alpha)}
    n = len(table["d"])
    for key, values in table.items():
        if len(values) != n:
            raise InvalidRobotSpec(f"robot dh: {key} has {len(values)} entries but d has {n}; "
                                   f"d, a, alpha (and offset) need one entry a joint")
    offsets = [0.0] * n if offset is None else _numbers("offset", offset)
    if len(offsets) != n:
        raise InvalidRobotSpec(f"robot dh: offset has {len(offsets)} entries but d has {n}")
    kinds = "R" * n if joint_types is None else joint_types
    if not isinstance(kinds, str) or len(kinds) != n or set(kinds.upper()) - {"R", "P"}:
        raise InvalidRobotSpec(f"robot dh: joint_types must be a string of {n} letters R "
                               f"(revolute) or P (prismatic), got {joint_types!r}")
    kinds = kinds.upper()
    bound = np.array([1.0 if k == "P" else 2 * np.pi for k in kinds])
    limits = JointLimits(-bound, bound, np.full(n, 2.0), np.full(n, 20.0))
    units = ["m" if k == "P" else "rad" for k in kinds]
    locked = Lock.resolve(lock, _names(n), limits, "dh", units)
    task = locked.task(task, "dh")
    links = [DHLink(table["d"][i], table["a"][i], table["alpha"][i], offsets[i], kinds[i])
             for i in range(n)]
    q = symbols(n)
    params = {"d": table["d"], "a": table["a"], "alpha": table["alpha"], "offset": offsets,
              "joint_types": kinds, "task": task}
    if task == "pose":
        params.update(_centre(reference))
    origins: list = []
    T = dh_chain(q, links, origins=origins)
    return chain_robot("dh", q, T, task=task, model="dh", joint_names=_names(n), skeleton=skeleton_of(origins),
                       limits=limits, params=params, reference=reference, lock=locked, tool=tool, units=units)


MAX_DH_LENGTH = 100.0
"""The longest DH length ``|a|``, ``|d|`` [m] (1e308 made numpy's SVD hang while loading)."""

MAX_DH_ANGLE = 4 * math.pi
"""The largest DH angle ``|α|``, ``|offset|`` [rad]."""


def _numbers(key: str, value: object) -> list[float]:
    """A DH column as finite floats; ``value`` a list or a ``"1 2 3"`` / ``"1;2;3"`` string."""
    if value is None:
        raise InvalidRobotSpec(f"robot dh: {key} is required (a list of numbers, one a joint)")
    items: object = value
    if isinstance(value, str):
        items = value.replace(";", " ").split()
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        items = [value]
    try:
        numbers = [float(v) for v in items]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise InvalidRobotSpec(f"robot dh: {key} must be a list of numbers, "
                               f"got {value!r}") from None
    if any(isinstance(v, bool) for v in (items if isinstance(items, list) else [])):
        raise InvalidRobotSpec(f"robot dh: {key} must be a list of numbers, got {value!r}")
    if not numbers or not all(math.isfinite(v) for v in numbers):
        raise InvalidRobotSpec(f"robot dh: {key} must be a non-empty list of finite numbers, "
                               f"got {value!r}")
    bound = MAX_DH_ANGLE if key in ("alpha", "offset") else MAX_DH_LENGTH
    big = [v for v in numbers if abs(v) > bound]
    if big:
        unit = "rad" if key in ("alpha", "offset") else "m"
        raise InvalidRobotSpec(f"robot dh: {key} holds {big[0]:g} [{unit}]; allowed: |{key}| ≤ {bound:g} [{unit}] "
                               f"(an arm's links are metres, its angles a turn or two)")
    return numbers
