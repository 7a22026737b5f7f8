"""Pose goals (feasplan.request.pose_goals): rpy / quaternion / rotvec goals, absolute or relative,
turned into the chart goal x = (p, φ); the inverse for reports; every rejection.

Independent oracles: a numpy UR5 forward kinematics from the standard DH table written out
here, scipy.spatial.transform.Rotation for the rotation conversions, and joint motions whose
effect on the tip is known in closed form (joint 1 turns the arm about the base z axis,
joint 6 turns the tool about its own z axis).
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest
from paths import DATA
from scipy.spatial.transform import Rotation

from feasplan.errors import InvalidInput
from feasplan.request.pose_goals import PoseGoal, chart_goal, check_chart_goal, pose_of_chart
from feasplan.robots import JointLimits, make_robot
from feasplan.robots.chains import dh_chain
from feasplan.robots.models import UR5_DH
from feasplan.robots.orientation import task_robot
from feasplan.robots.robot import symbols
from feasplan.robots.rotations import (
    quaternion_to_rotation,
    rotation_angle,
    rotation_to_quaternion,
    rotation_to_rotvec,
    rotation_to_rpy,
    rotvec_to_rotation,
    rpy_to_rotation,
)

CENTRES = ("elbow", "wrist")
ELBOW_URDF = str(DATA / "elbow3.urdf")

# -- independent oracles ---------------------------------------------------------------------

UR5_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
UR5_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
UR5_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)


def ur5_numpy(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """UR5 tip (p (3,) [m], R (3, 3)) by standard DH, T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i)."""
    T = np.eye(4)
    for qi, d, a, alpha in zip(q, UR5_D, UR5_A, UR5_ALPHA):
        ct, st, ca_, sa = np.cos(qi), np.sin(qi), np.cos(alpha), np.sin(alpha)
        T = T @ np.array([[ct, -st * ca_, st * sa, a * ct],
                          [st, ct * ca_, -ct * sa, a * st],
                          [0.0, sa, ca_, d],
                          [0.0, 0.0, 0.0, 1.0]])
    return T[:3, 3], T[:3, :3]


def chart_oracle(R: np.ndarray, R0: np.ndarray) -> np.ndarray:
    """φ = 2 sin(θ/2) k of A = R0ᵀR: twice the vector part of scipy's quaternion (w ≥ 0)."""
    x, y, z, w = Rotation.from_matrix(R0.T @ R).as_quat()
    return 2 * np.sign(w) * np.array([x, y, z])


def rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def random_rotations(seed: int, count: int) -> list[Rotation]:
    return list(Rotation.random(count, random_state=seed))


# -- robots ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ur5():
    return make_robot("ur5")


@pytest.fixture(scope="module")
def centred(ur5):
    return {name: ur5.centred_at(name) for name in CENTRES}


@pytest.fixture(scope="module")
def ur5_skew():
    q = symbols(6)
    return task_robot("ur5-skew", q, dh_chain(q, UR5_DH), task="pose", joint_names=[f"q{i}" for i in range(1, 7)],
                      limits=JointLimits.uniform(6, 1.0, 10.0), chart="skew",
                      named_configurations={"elbow": [0.0, -np.pi / 4, 0.0, -np.pi / 4, np.pi / 2, 0.0]},
                      reference="elbow")


def test_numpy_oracle_matches_the_catalog_ur5(ur5):
    """The DH table written out in this file gives the catalog UR5's tip pose (1e-12) at random q,
    so the UR5 checks below are against an independent forward kinematics."""
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, (20, 6)):
        p, R = ur5.tip_pose(q)
        p_np, R_np = ur5_numpy(q)
        np.testing.assert_allclose(p, p_np, atol=1e-12)
        np.testing.assert_allclose(R, R_np, atol=1e-12)


# -- the same rotation three ways ----------------------------------------------------------------

@pytest.mark.parametrize("centre", CENTRES)
def test_rpy_quaternion_rotvec_of_one_rotation_give_one_chart_goal(centred, centre):
    """scipy writes one rotation as rpy ('xyz' extrinsic), quaternion (both signs, unnormalised)
    and rotvec; all give the same chart goal to 1e-12, equal to φ of scipy's quaternion."""
    robot = centred[centre]
    R0 = robot.chart_centre
    rng = np.random.default_rng(2)
    for rot in random_rotations(3, 25):
        p = rng.uniform(-0.5, 0.5, 3)
        xyzw = rot.as_quat()
        wxyz = np.r_[xyzw[3], xyzw[:3]]
        goals = [PoseGoal(position=p, rpy=rot.as_euler("xyz")), PoseGoal(position=p, quaternion=wxyz),
                 PoseGoal(position=p, quaternion=-3.7 * wxyz), PoseGoal(position=p, rotvec=rot.as_rotvec())]
        xs = [chart_goal(robot, centre, g) for g in goals]
        for x in xs[1:]:
            np.testing.assert_allclose(x, xs[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(xs[0][:3], p, atol=0)
        if rotation_angle(R0.T @ rot.as_matrix()) < math.radians(170):  # the oracle's sign is safe
            np.testing.assert_allclose(xs[0][3:], chart_oracle(rot.as_matrix(), R0), atol=1e-12)


@pytest.mark.parametrize("centre", CENTRES)
def test_chart_goal_of_pose_of_chart_round_trips(centred, centre):
    """x → pose_of_chart → (p, R) → PoseGoal by rpy / quaternion / rotvec → chart_goal gives x back
    (1e-12), for |φ| up to 1.99 (a 168° rotation from the centre)."""
    robot = centred[centre]
    rng = np.random.default_rng(4)
    for _ in range(30):
        axis = rng.normal(size=3)
        phi = axis / np.linalg.norm(axis) * rng.uniform(0.0, 1.99)
        x = np.r_[rng.uniform(-0.8, 0.8, 3), phi]
        p, R = pose_of_chart(robot, x)
        np.testing.assert_allclose(rotation_angle(robot.chart_centre.T @ R), 2 * np.arcsin(np.linalg.norm(phi) / 2),
                                   atol=1e-12)
        for goal in (PoseGoal(position=p, rpy=rotation_to_rpy(R)),
                     PoseGoal(position=p, quaternion=rotation_to_quaternion(R)),
                     PoseGoal(position=p, rotvec=rotation_to_rotvec(R))):
            np.testing.assert_allclose(chart_goal(robot, centre, goal), x, rtol=0, atol=1e-12)


@pytest.mark.parametrize("centre", CENTRES)
def test_absolute_goal_at_the_fk_of_q_is_fk_of_q(centred, centre):
    """The pose of some q (from the independent numpy FK) written as an absolute goal gives the
    robot's own chart value robot.fk(q) (1e-12), whatever the start configuration."""
    robot = centred[centre]
    rng = np.random.default_rng(5)
    q_centre = robot.named_configurations[centre]
    for q in q_centre + rng.uniform(-0.6, 0.6, (20, 6)):
        p, R = ur5_numpy(q)
        q_start = q_centre + rng.uniform(-0.3, 0.3, 6)
        for goal in (PoseGoal(position=p, quaternion=rotation_to_quaternion(R)),
                     PoseGoal(position=p, rpy=rotation_to_rpy(R)), PoseGoal(position=p, rotvec=rotation_to_rotvec(R))):
            np.testing.assert_allclose(chart_goal(robot, q_start, goal), robot.fk(q), rtol=0, atol=1e-12)


def test_a_goal_without_orientation_keeps_the_start_orientation(centred):
    """Absolute or relative, a position-only goal has φ of the start pose; a relative
    orientation-only goal keeps the start position."""
    robot = centred["elbow"]
    q_s = robot.named_configurations["elbow"] + np.array([0.1, -0.2, 0.3, 0.1, 0.2, -0.3])
    x_s = robot.fk(q_s)
    x = chart_goal(robot, q_s, PoseGoal(position=[0.3, 0.2, 0.1]))
    np.testing.assert_allclose(x, np.r_[0.3, 0.2, 0.1, x_s[3:]], atol=1e-12)
    x = chart_goal(robot, q_s, PoseGoal(position=[0.0, 0.0, 0.05], relative=True, frame="tool"))
    np.testing.assert_allclose(x[3:], x_s[3:], atol=1e-12)
    x = chart_goal(robot, q_s, PoseGoal(rpy=[0.2, 0.0, 0.0], relative=True))
    np.testing.assert_allclose(x[:3], x_s[:3], atol=0)


# -- relative goals against independent kinematics ---------------------------------------------

@pytest.mark.parametrize("centre", CENTRES)
def test_relative_tool_goal_lands_where_numpy_fk_says(centred, centre):
    """5 cm along tool z and 10° about tool x, from a start pose off the centre: p = p_s + 0.05 R_s e_z,
    R = R_s Rx(10°), with (p_s, R_s) from the numpy FK and φ from scipy; pose_of_chart gives that pose."""
    robot = centred[centre]
    q_s = robot.named_configurations[centre] + np.array([0.2, -0.1, 0.15, 0.3, -0.2, 0.4])
    p_s, R_s = ur5_numpy(q_s)
    p_expected, R_expected = p_s + 0.05 * R_s[:, 2], R_s @ rx(math.radians(10))
    goals = [PoseGoal(position=[0, 0, 0.05], rotvec=[math.radians(10), 0, 0], relative=True, frame="tool"),
             PoseGoal(position=[0, 0, 0.05], rpy=[math.radians(10), 0, 0], relative=True, frame="tool"),
             PoseGoal(position=[0, 0, 0.05], quaternion=[math.cos(math.radians(5)), math.sin(math.radians(5)), 0, 0],
                      relative=True, frame="tool")]
    for goal in goals:
        x = chart_goal(robot, q_s, goal)
        np.testing.assert_allclose(x[:3], p_expected, atol=1e-12)
        np.testing.assert_allclose(x[3:], chart_oracle(R_expected, robot.chart_centre), atol=1e-12)
        p, R = pose_of_chart(robot, x)
        np.testing.assert_allclose(p, p_expected, atol=1e-12)
        np.testing.assert_allclose(R, R_expected, atol=1e-12)
    # the tool-frame displacement is not the base-frame one (R_s ≠ I here)
    x_base = chart_goal(robot, q_s, PoseGoal(position=[0, 0, 0.05], relative=True))
    np.testing.assert_allclose(x_base[:3], p_s + [0, 0, 0.05], atol=1e-12)
    assert np.linalg.norm(x_base[:3] - p_expected) > 0.01


@pytest.mark.parametrize("centre", CENTRES)
def test_tool_z_rotation_is_turning_joint_6(centred, centre):
    """The UR5 tool frame sits on axis 6 (a6 = 0, α6 = 0): T(q + α e6) = T(q) Rz(α). So a relative
    tool-frame rotvec (0, 0, α) is exactly fk(q + α e6), for α up to ±150°."""
    robot = centred[centre]
    q_s = robot.named_configurations[centre] + np.array([0.1, 0.2, -0.1, 0.2, 0.1, -0.3])
    for alpha in np.radians([-150, -40, 5, 60, 150]):
        goal = PoseGoal(rotvec=[0, 0, alpha], relative=True, frame="tool")
        np.testing.assert_allclose(chart_goal(robot, q_s, goal), robot.fk(q_s + alpha * np.eye(6)[5]), atol=1e-12)


@pytest.mark.parametrize("centre", CENTRES)
def test_base_z_rotation_is_turning_joint_1(centred, centre):
    """Joint 1 turns the whole arm about the base z axis: T(q + β e1) = Rz(β) T(q). A relative
    base-frame goal rpy (0, 0, β) with displacement Rz(β) p_s − p_s is exactly fk(q + β e1)."""
    robot = centred[centre]
    q_s = robot.named_configurations[centre] + np.array([0.3, -0.2, 0.1, 0.0, -0.1, 0.2])
    p_s, _ = ur5_numpy(q_s)
    for beta in np.radians([-120, -10, 30, 90]):
        goal = PoseGoal(position=rz(beta) @ p_s - p_s, rpy=[0, 0, beta], relative=True, frame="base")
        np.testing.assert_allclose(chart_goal(robot, q_s, goal), robot.fk(q_s + beta * np.eye(6)[0]), atol=1e-12)


def test_rotvec_past_a_half_turn_is_the_same_rotation_the_short_way(centred):
    """A goal is a pose, not a path: rotvec 183° about z is the rotation 177° about −z, and gets the
    same chart goal, |φ| = 2 sin(88.5°)."""
    robot = centred["elbow"]
    a = chart_goal(robot, "elbow", PoseGoal(rotvec=[0, 0, math.radians(183)], relative=True, frame="tool"))
    b = chart_goal(robot, "elbow", PoseGoal(rotvec=[0, 0, -math.radians(177)], relative=True, frame="tool"))
    np.testing.assert_allclose(a, b, atol=1e-12)
    assert np.linalg.norm(a[3:]) == pytest.approx(2 * math.sin(math.radians(88.5)), abs=1e-12)


def test_a_goal_near_the_half_turn_is_still_in_the_chart(centred):
    """179.9° from the centre is inside the quaternion chart (|φ| < 2) and round-trips through
    pose_of_chart to 1e-9 (φ loses digits as 1/cos(θ/2) there)."""
    robot = centred["wrist"]
    goal = PoseGoal(rotvec=[0, math.radians(179.9), 0], relative=True)
    x = chart_goal(robot, "wrist", goal)
    assert 1.9999 < np.linalg.norm(x[3:]) < 2
    p_s, R_s = robot.tip_pose(robot.named_configurations["wrist"])
    p, R = pose_of_chart(robot, x)
    np.testing.assert_allclose(R, rotvec_to_rotation([0, math.radians(179.9), 0]) @ R_s, atol=1e-9)


def test_position_robot_takes_position_goals():
    """elbow3.urdf (task = tip position): a relative position goal is p_s + d, x has 3 entries."""
    robot = make_robot({"urdf": ELBOW_URDF, "tip": "tool"})
    q = [0.1, 0.5, 0.4]
    x = chart_goal(robot, q, PoseGoal(position=[0.1, 0.0, -0.2], relative=True))
    np.testing.assert_allclose(x, robot.fk(q) + [0.1, 0.0, -0.2], atol=1e-15)


# -- conversions against scipy ------------------------------------------------------------------

def test_rpy_matches_scipy_extrinsic_xyz():
    """rpy_to_rotation = scipy 'xyz' (extrinsic x, y, z: Rz(y) Ry(p) Rx(r)) and rotation_to_rpy =
    scipy's as_euler('xyz') away from gimbal lock, with p ∈ [−π/2, π/2]."""
    rng = np.random.default_rng(6)
    for rpy in np.c_[rng.uniform(-np.pi, np.pi, 200), rng.uniform(-1.5, 1.5, 200), rng.uniform(-np.pi, np.pi, 200)]:
        np.testing.assert_allclose(rpy_to_rotation(rpy), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-14)
        R = Rotation.from_euler("xyz", rpy).as_matrix()
        np.testing.assert_allclose(rotation_to_rpy(R), Rotation.from_matrix(R).as_euler("xyz"), atol=1e-10)
        np.testing.assert_allclose(rotation_to_rpy(R), rpy, atol=1e-10)
    np.testing.assert_allclose(rpy_to_rotation([0.3, 0, 0]), rx(0.3), atol=0)
    np.testing.assert_allclose(rpy_to_rotation([0, 0, 0.3]), rz(0.3), atol=0)


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-9, -math.pi / 2 + 1e-13])
def test_rpy_at_gimbal_lock_round_trips(pitch):
    """At and near p = ±π/2, rotation_to_rpy gives angles whose rotation is the same (1e-14)."""
    for r, y in [(0.3, -1.2), (2.9, 0.4), (-3.0, 3.0)]:
        R = Rotation.from_euler("xyz", [r, pitch, y]).as_matrix()
        rpy = rotation_to_rpy(R)
        assert abs(rpy[1]) <= math.pi / 2
        np.testing.assert_allclose(rpy_to_rotation(rpy), R, atol=1e-14)


def test_quaternion_matches_scipy():
    """quaternion_to_rotation (w, x, y, z) = scipy from_quat (x, y, z, w); rotation_to_quaternion is
    scipy's quaternion with w ≥ 0, including the half-turns about x, y, z and a diagonal axis, where
    every branch of Shepperd's method is taken."""
    rots = random_rotations(7, 200) + [Rotation.from_rotvec(np.pi * np.array(k) / np.linalg.norm(k))
                                       for k in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -2, 0.5])]
    rots += [Rotation.from_rotvec(v) for v in ([1e-12, 0, 0], [0, 0, 3.1], [-2.9, 0.1, 0.3])]
    for rot in rots:
        x, y, z, w = rot.as_quat()
        np.testing.assert_allclose(quaternion_to_rotation([w, x, y, z]), rot.as_matrix(), atol=1e-14)
        np.testing.assert_allclose(quaternion_to_rotation([-2 * w, -2 * x, -2 * y, -2 * z]), rot.as_matrix(),
                                   atol=1e-14)
        q = rotation_to_quaternion(rot.as_matrix())
        assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1, abs=1e-15)
        expected = np.sign(w) * np.array([w, x, y, z]) if w != 0 else np.array([w, x, y, z])
        if abs(q[0]) < 1e-12:  # half-turn: q and −q both have w = 0
            expected = expected * np.sign(expected @ q)
        np.testing.assert_allclose(q, expected, atol=1e-14)


def test_tiny_and_huge_quaternions_normalise():
    """A quaternion is normalised whatever its scale (1e-300 and 1e300 times a unit one)."""
    unit = np.array([0.5, 0.5, -0.5, 0.5])
    for scale in (1e-300, 1e300):
        np.testing.assert_allclose(quaternion_to_rotation(scale * unit), quaternion_to_rotation(unit), atol=1e-15)
        np.testing.assert_allclose(PoseGoal(quaternion=scale * unit).quaternion, unit, atol=1e-15)


def test_rotvec_matches_scipy():
    """rotvec_to_rotation = scipy from_rotvec, rotation_to_rotvec = scipy as_rotvec (θ < π), for random
    rotations and tiny angles (1e-14 … 1e-6 rad, no 0/0); at θ = π either sign is the same rotation."""
    rng = np.random.default_rng(8)
    vectors = [rot.as_rotvec() for rot in random_rotations(9, 200)]
    vectors += [rng.normal(size=3) * s for s in (1e-14, 1e-10, 1e-8, 1e-6, 1e-3)] + [np.zeros(3)]
    for v in vectors:
        np.testing.assert_allclose(rotvec_to_rotation(v), Rotation.from_rotvec(v).as_matrix(), atol=1e-14)
        R = Rotation.from_rotvec(v).as_matrix()
        np.testing.assert_allclose(rotation_to_rotvec(R), Rotation.from_matrix(R).as_rotvec(), atol=1e-12)
        np.testing.assert_allclose(rotation_angle(R), np.linalg.norm(v), atol=1e-12)
    for k in ([1, 0, 0], [0, 1, 0], [1, 2, 3]):
        R = Rotation.from_rotvec(np.pi * np.array(k) / np.linalg.norm(k)).as_matrix()
        v = rotation_to_rotvec(R)
        assert np.linalg.norm(v) == pytest.approx(np.pi, abs=1e-12)
        np.testing.assert_allclose(rotvec_to_rotation(v), R, atol=1e-14)


def test_rotvec_is_ur_axis_times_angle():
    """UR's rotation vector: 90° about z is (0, 0, π/2), turning x into y."""
    np.testing.assert_allclose(rotvec_to_rotation([0, 0, math.pi / 2]) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rotation_to_rotvec(rz(math.pi / 2)), [0, 0, math.pi / 2], atol=1e-15)


# -- the value object ---------------------------------------------------------------------------

def test_pose_goal_is_a_frozen_value():
    """Fields are stored as float tuples (quaternion normalised), equal goals compare and hash
    equal, and assignment is refused; to_mapping / from_mapping round-trip."""
    g = PoseGoal(position=np.array([1, 2, 3]), quaternion=[2, 0, 0, 0], relative=True, frame="tool")
    assert g.position == (1.0, 2.0, 3.0) and g.quaternion == (1.0, 0.0, 0.0, 0.0)
    assert g == PoseGoal(position=[1.0, 2.0, 3.0], quaternion=[1, 0, 0, 0], relative=True, frame="tool")
    assert hash(g) == hash(PoseGoal(position=[1.0, 2.0, 3.0], quaternion=[1, 0, 0, 0], relative=True, frame="tool"))
    assert g.orientation == "quaternion"
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.frame = "base"  # type: ignore[misc]
    assert PoseGoal.from_mapping(g.to_mapping()) == g
    assert PoseGoal.from_mapping({"position": [0, 0, 1], "rpy": None}) == PoseGoal(position=[0, 0, 1])


# -- rejections ---------------------------------------------------------------------------------

BAD_GOALS = [
    ({"position": [0.1, 0.2]}, "goal.position", ["has 2 entries, needs 3", "[0.1, 0.2]", "[m]"]),
    ({"position": [0.1, float("nan"), 0]}, "goal.position", ["entry 2 is not finite", "nan"]),
    ({"position": [0.1, float("inf"), 0]}, "goal.position", ["entry 2 is not finite"]),
    ({"position": [0.1, "a", 0]}, "goal.position", ["entry 2 is not a number"]),
    ({"position": [True, 0, 0]}, "goal.position", ["entry 1 is not a number"]),
    ({"position": 0.5}, "goal.position", ["must be a list of 3 numbers", "0.5"]),
    ({"rpy": [0, 0, 0, 0]}, "goal.rpy", ["has 4 entries, needs 3", "roll, pitch, yaw", "[rad]"]),
    ({"rpy": [0, float("nan"), 0]}, "goal.rpy", ["entry 2 is not finite"]),
    ({"rpy": [0, 0, 90]}, "goal.rpy", ["entry 3 is 90 [rad]", "more than 2π", "degrees?", "1.571 rad",
                                       "[0, 0, 90]", "allowed:"]),
    ({"quaternion": [0, 0, 0, 0]}, "goal.quaternion",
     ["has zero norm", "[0, 0, 0, 0]", "(w, x, y, z)", "not all zero"]),
    ({"quaternion": [1, 0, 0]}, "goal.quaternion", ["has 3 entries, needs 4", "(w, x, y, z)"]),
    ({"quaternion": [1, 0, float("-inf"), 0]}, "goal.quaternion", ["entry 3 is not finite"]),
    ({"rotvec": [0, 0, 180]}, "goal.rotvec", ["magnitude 180 [rad]", "more than 2π", "degrees?", "3.142 rad"]),
    ({"rotvec": [0, 0]}, "goal.rotvec", ["has 2 entries, needs 3", "axis times the angle [rad]"]),
    ({"rpy": [0, 0, 1], "quaternion": [1, 0, 0, 0]}, "goal.quaternion",
     ["given together with goal.rpy", "at most one orientation (rpy, quaternion or rotvec)"]),
    ({"quaternion": [1, 0, 0, 0], "rotvec": [0, 0, 1]}, "goal.rotvec", ["given together with goal.quaternion"]),
    ({"position": [0, 0, 0], "relative": True, "frame": "tol"}, "goal.frame",
     ["unknown frame 'tol'", "did you mean 'tool'?", "allowed: base, tool"]),
    ({"position": [0, 0, 0], "frame": 3}, "goal.frame", ["unknown frame 3", "allowed: base, tool"]),
    ({"position": [0, 0, 0], "frame": "tool"}, "goal.frame",
     ["'tool' needs relative: true", "absolute goal is in the base frame"]),
    ({"position": [0, 0, 0], "relative": 1}, "goal.relative", ["must be true or false", "got 1"]),
    ({"position": [0, 0, 0], "relative": "yes"}, "goal.relative", ["must be true or false", "'yes'"]),
    ({}, "goal", ["neither a position nor an orientation", "one of rpy, quaternion, rotvec"]),
    ({"relative": True, "frame": "tool"}, "goal", ["neither a position nor an orientation"]),
]


@pytest.mark.parametrize("kwargs, field, words", BAD_GOALS)
def test_bad_pose_goals(kwargs, field, words):
    """Each bad goal is one InvalidInput whose message starts with the field, names the value and
    what is allowed; err.field is that field."""
    with pytest.raises(InvalidInput) as info:
        PoseGoal(**kwargs)
    assert info.value.field == field
    assert str(info.value).startswith(field + ":")
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_from_mapping_rejections_name_their_field():
    """from_mapping: not a mapping, an unknown key (with the closest one), and the constructor's
    rejections re-rooted at the field the mapping sits at."""
    with pytest.raises(InvalidInput, match=r"^goal: must be a mapping, got \[1, 2\]") as info:
        PoseGoal.from_mapping([1, 2])
    assert info.value.field == "goal"
    with pytest.raises(InvalidInput, match="unknown key 'quaterion' \\(did you mean 'quaternion'\\?\\)") as info:
        PoseGoal.from_mapping({"quaterion": [1, 0, 0, 0]})
    assert info.value.field == "goal.quaterion"
    with pytest.raises(InvalidInput, match=r"^exits\[2\]\.goal\.rpy: entry 1 is not finite") as info:
        PoseGoal.from_mapping({"rpy": [float("nan"), 0, 0]}, field="exits[2].goal")
    assert info.value.field == "exits[2].goal.rpy"


def test_half_turn_from_the_centre_is_outside_the_quaternion_chart(centred):
    """A goal 180° from the orientation at the chart centre has no quaternion-chart coordinates:
    InvalidInput naming the angle in degrees and the limit (not the garbage φ of 1/√(1 + tr A))."""
    robot = centred["elbow"]
    for goal in (PoseGoal(rotvec=[math.pi, 0, 0], relative=True, frame="tool"),
                 PoseGoal(rpy=[0, 0, math.pi], relative=True),
                 PoseGoal(quaternion=rotation_to_quaternion(robot.chart_centre @ rx(math.pi)))):
        with pytest.raises(InvalidInput) as info:
            chart_goal(robot, "elbow", goal)
        message = str(info.value)
        assert info.value.field == f"goal.{goal.orientation}"
        assert message.startswith(f"goal.{goal.orientation}: the goal orientation is 180.0° from the orientation")
        assert "outside the quaternion chart; allowed: less than 180°" in message


def test_skew_chart_reaches_90_degrees(ur5_skew):
    """The skew chart (φ = sin θ·k) covers θ < 90°: 89° is accepted (|φ| = sin 89°), 120° is refused
    naming 120.0° and 'less than 90°'; a plain goal with |φ| ≥ 1 is refused naming |φ| < 1."""
    x = chart_goal(ur5_skew, "elbow", PoseGoal(rotvec=[0, 0, math.radians(89)], relative=True, frame="tool"))
    assert np.linalg.norm(x[3:]) == pytest.approx(math.sin(math.radians(89)), abs=1e-12)
    with pytest.raises(InvalidInput, match="is 120.0° from .* outside the skew chart; allowed: less than 90°"):
        chart_goal(ur5_skew, "elbow", PoseGoal(rotvec=[0, 0, math.radians(120)], relative=True, frame="tool"))
    with pytest.raises(InvalidInput, match=r"\|φ\| = 1.2, outside the chart \(allowed: \|φ\| < 1\); φ = sin θ·k"):
        check_chart_goal(ur5_skew, [0, 0, 0, 0, 1.2, 0])


def test_degrees_typed_into_a_chart_goal_are_refused_at_once(centred):
    """A plain goal [..., 0, 0, 30] (degrees typed as chart coordinates) is refused in well under a
    second, saying φ is not an angle and how to write the orientation instead."""
    robot = centred["elbow"]
    start = time.perf_counter()
    with pytest.raises(InvalidInput) as info:
        check_chart_goal(robot, [0.3, -0.1, 0.5, 0, 0, 30])
    assert time.perf_counter() - start < 0.05
    assert info.value.field == "goal"
    assert str(info.value) == ("goal: the orientation coordinates φ = [0, 0, 30] have |φ| = 30, outside the chart "
                               "(allowed: |φ| < 2); φ = 2 sin(θ/2)·k is not an angle: write the orientation as "
                               "rpy, quaternion or rotvec")


def test_check_chart_goal_accepts_goals_inside_the_chart_and_checks_shape(centred):
    """A goal inside the chart comes back as floats; wrong length and NaN are refused naming the
    field and the task coordinates; |φ| = 2 exactly is outside."""
    robot = centred["wrist"]
    np.testing.assert_array_equal(check_chart_goal(robot, [0.1, 0.2, 0.3, 0, 1.99, 0]), [0.1, 0.2, 0.3, 0, 1.99, 0])
    with pytest.raises(InvalidInput, match=r"^goal: has 3 entries, needs 6.*allowed: 6 finite numbers \(x \[m\]"):
        check_chart_goal(robot, [0.1, 0.2, 0.3])
    with pytest.raises(InvalidInput, match=r"^path.waypoints\[1\]: entry 4 is not finite") as info:
        check_chart_goal(robot, [0.1, 0.2, 0.3, float("nan"), 0, 0], field="path.waypoints[1]")
    assert info.value.field == "path.waypoints[1]"
    with pytest.raises(InvalidInput, match=r"\|φ\| = 2, outside the chart"):
        check_chart_goal(robot, [0, 0, 0, 0, 2, 0])
    with pytest.raises(InvalidInput, match=r"^x: the orientation coordinates φ = \[0, 3, 0\]"):
        pose_of_chart(robot, [0, 0, 0, 0, 3, 0])


def test_robots_without_an_orientation_chart():
    """A robot without a tip frame (planar2r) takes no pose goal; a position robot (elbow3,
    elbow3.urdf) takes a position but no orientation and has no pose_of_chart;
    check_chart_goal of a position robot checks the length only."""
    with pytest.raises(InvalidInput, match="^goal: robot planar2r has no spatial tip frame") as info:
        chart_goal(make_robot("planar2r"), [0, 0.5], PoseGoal(position=[1, 0, 0]))
    assert info.value.field == "goal"
    catalog_elbow3 = make_robot("elbow3")
    np.testing.assert_allclose(chart_goal(catalog_elbow3, [0, 0.5, 0.3], PoseGoal(position=[1, 0, 0])), [1, 0, 0])
    elbow3 = make_robot({"urdf": ELBOW_URDF, "tip": "tool"})
    with pytest.raises(InvalidInput, match=r"^goal.rpy: robot \S+ has task x \[m\], y \[m\], z \[m\] "
                                           r"\(no orientation\); allowed: a goal with a position only"):
        chart_goal(elbow3, [0, 0.5, 0.3], PoseGoal(position=[1, 0, 0], rpy=[0, 0, 1]))
    with pytest.raises(InvalidInput, match=r"^x: robot \S+ has no orientation chart"):
        pose_of_chart(elbow3, [1, 0, 0])
    np.testing.assert_array_equal(check_chart_goal(elbow3, [1, 2, 30]), [1, 2, 30])


def test_conversions_reject_bad_input():
    """Conversions name their argument: a non-rotation matrix, a wrong shape, a zero quaternion."""
    with pytest.raises(InvalidInput, match="^R: is not a rotation matrix"):
        rotation_to_rpy(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidInput, match=r"^R: must be a finite \(3, 3\) matrix"):
        rotation_to_quaternion(np.eye(2))
    with pytest.raises(InvalidInput, match="^quaternion: has zero norm"):
        quaternion_to_rotation([0, 0, 0, 0])
    with pytest.raises(InvalidInput, match="^rotvec: has 2 entries"):
        rotvec_to_rotation([0, 1])
    with pytest.raises(InvalidInput, match="^q_start: ur5 has no named configuration 'elbw'"):
        chart_goal(make_robot("ur5"), "elbw", PoseGoal(position=[0, 0, 0.5]))


def test_the_figures_turn_a_half_turn_about_the_right_axis():
    """A half-turn about (1, −1, 0)/√2 (θ = π, where acos-based copies lose the axis sign):
    the one rotation module gives ±π·k with the true axis, as scipy does; the figures use it."""
    from scipy.spatial.transform import Rotation

    k = np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0)
    R = Rotation.from_rotvec(np.pi * k).as_matrix()
    r = rotation_to_rotvec(R)
    assert np.linalg.norm(r) == pytest.approx(np.pi, abs=1e-9)
    assert abs(float(r @ k)) == pytest.approx(np.pi, abs=1e-9)  # along ±k, not along (1, 1, 0)
    np.testing.assert_allclose(Rotation.from_rotvec(r).as_matrix(), R, atol=1e-12)
