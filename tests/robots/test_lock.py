"""``lock`` and ``tool`` in robot specs (feasplan.robots.modifiers): kinematics against
independent numpy models, spec round trips, recentring, every rejection, and the shipped
Panda problem."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest
from paths import ROOT

from feasplan.errors import InvalidInput, InvalidRobotSpec
from feasplan.io.loader import load_problems
from feasplan.io.problem import problem_from_mapping
from feasplan.planning import plan
from feasplan.robots import make_robot
from feasplan.robots.chains import dh_chain
from feasplan.robots.models import UR5_DH, _ur5_named
from feasplan.robots.modifiers import Lock, chain_robot
from feasplan.robots.orientation import chart_coordinates
from feasplan.robots.robot import symbols

DATA = ROOT / "tests" / "data"  # tests/data
PANDA_URDF = str(ROOT / "feasplan" / "robots" / "data" / "panda.urdf")
UR5_URDF = str(DATA / "ur5_dh.urdf")
PANDA_PROBLEM = ROOT / "problems" / "panda-lock.yaml"
PANDA_LOCKED = {"urdf": PANDA_URDF, "task": "pose", "lock": {"panda_joint3": 0.0}}
FREE_PANDA = [0, 1, 3, 4, 5, 6]  # 0-based: every joint but panda_joint3
WRIST_LOCK = {"wrist_1_joint": 0.2, "wrist_2_joint": -0.4, "wrist_3_joint": 0.7}
PI = math.pi


# -- independent numpy models ------------------------------------------------------------------

def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def homogeneous(R: np.ndarray, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


#: The Panda in Craig's modified DH convention as Franka Emika publishes it (a [m], d [m],
#: α [rad]) — a description independent of the shipped panda.urdf; flange d = 0.107 m.
PANDA_MDH = [(0.0, 0.333, 0.0), (0.0, 0.0, -PI / 2), (0.0, 0.316, PI / 2), (0.0825, 0.0, PI / 2),
             (-0.0825, 0.384, -PI / 2), (0.0, 0.0, PI / 2), (0.088, 0.0, PI / 2)]


def panda_frames(q: np.ndarray) -> list[np.ndarray]:
    """The joint frames 1…7 and the flange (8 transforms (4, 4)) of the full 7-joint Panda."""
    T, frames = np.eye(4), []
    for (a, d, alpha), qi in zip(PANDA_MDH, q, strict=True):
        T = T @ homogeneous(rot_x(alpha)) @ homogeneous(np.eye(3), (a, 0, 0)) @ homogeneous(rot_z(qi)) \
            @ homogeneous(np.eye(3), (0, 0, d))
        frames.append(T)
    frames.append(T @ homogeneous(np.eye(3), (0, 0, 0.107)))
    return frames


def panda_geometric_jacobian(q: np.ndarray) -> np.ndarray:
    """The full (6, 7) geometric Jacobian ``[z_i × (p − o_i); z_i]`` of the flange, world frame."""
    frames = panda_frames(q)
    p = frames[-1][:3, 3]
    cols = []
    for T in frames[:7]:
        z, o = T[:3, 2], T[:3, 3]
        cols.append(np.concatenate([np.cross(z, p - o), z]))
    return np.stack(cols, axis=1)


def with_locked(q_free: np.ndarray, free: list[int], locked: dict[int, float], n: int) -> np.ndarray:
    """The full joint vector ``(n,)``: ``q_free`` at ``free``, the lock values elsewhere."""
    q = np.zeros(n)
    q[free] = q_free
    for i, v in locked.items():
        q[i] = v
    return q


def rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF ``R_z(y) R_y(p) R_x(r)``."""
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def panda_sample(rng: np.random.Generator) -> np.ndarray:
    """Free Panda joints (6,) inside the position limits of joints 1, 2, 4, 5, 6, 7."""
    lower = np.array([-2.8973, -1.7628, -3.0718, -2.8973, -0.0175, -2.8973])
    upper = np.array([2.8973, 1.7628, -0.0698, 2.8973, 3.7525, 2.8973])
    return rng.uniform(lower, upper)


# -- kinematics -------------------------------------------------------------------------------

def test_locked_panda_fk_is_the_full_fk_with_the_locked_value():
    """The Panda with panda_joint3 locked at 0.4 has, at 20 random free configurations, the tip
    frame of the full 7-joint Panda (modified DH in numpy) with q3 = 0.4 inserted; its task
    coordinates are that position and the chart of that rotation."""
    robot = make_robot({**PANDA_LOCKED, "lock": {"panda_joint3": 0.4}})
    assert robot.n_joints == robot.n_task == 6
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = panda_sample(rng)
        T = panda_frames(with_locked(q, FREE_PANDA, {2: 0.4}, 7))[-1]
        p, R = robot.tip_pose(q)
        np.testing.assert_allclose(p, T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(R, T[:3, :3], atol=1e-12)
        x = robot.fk(q)
        np.testing.assert_allclose(x[:3], T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(x[3:], chart_coordinates(T[:3, :3], robot.chart_centre), atol=1e-12)


def test_locked_chains_equal_the_full_robot_with_locked_values_inserted():
    """UR5 (URDF) with its three wrist joints locked, task position, is the catalog UR5's tool
    position with the locked values inserted; a DH table likewise against the unlocked table."""
    locked = make_robot({"urdf": UR5_URDF, "tip": "tool0", "task": "position", "lock": WRIST_LOCK})
    full = make_robot("ur5")
    assert locked.joint_names == ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint")
    table = {"model": "dh", "d": [0.3, 0, 0, 0.4, 0, 0.1], "a": [0, 0.4, 0.3, 0, 0, 0],
             "alpha": [PI / 2, 0, 0, PI / 2, -PI / 2, 0]}
    dh_full = make_robot({**table, "task": "pose"})
    dh_locked = make_robot({**table, "task": "position", "lock": {"1": 0.3, "q4": -0.2, 6: 1.1}})
    assert dh_locked.joint_names == ("q2", "q3", "q5")
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-PI, PI, 3)
        qf = with_locked(q, [0, 1, 2], {3: 0.2, 4: -0.4, 5: 0.7}, 6)
        np.testing.assert_allclose(locked.fk(q), full.tip_pose(qf)[0], atol=1e-12)
        qd = with_locked(q, [1, 2, 4], {0: 0.3, 3: -0.2, 5: 1.1}, 6)
        np.testing.assert_allclose(dh_locked.fk(q), dh_full.fk(qd)[:3], atol=1e-12)


def test_locked_jacobian_is_the_full_jacobians_free_columns():
    """J of the locked robot = the columns of the free joints of the full Jacobian: the UR5 wrist
    lock against the catalog UR5's position rows, and the Panda (centred at q, where
    J_φ = R0ᵀ J_ω) against the numpy geometric Jacobian of the 7-joint arm."""
    locked = make_robot({"urdf": UR5_URDF, "tip": "tool0", "task": "position", "lock": WRIST_LOCK})
    full = make_robot("ur5")
    panda = make_robot(PANDA_LOCKED)
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = rng.uniform(-PI, PI, 3)
        qf = with_locked(q, [0, 1, 2], {3: 0.2, 4: -0.4, 5: 0.7}, 6)
        np.testing.assert_allclose(locked.jacobian(q), full.jacobian(qf)[:3, :3], atol=1e-12)
        qp = panda_sample(rng)
        centred = panda.centred_at(qp)
        J = panda_geometric_jacobian(with_locked(qp, FREE_PANDA, {2: 0.0}, 7))[:, FREE_PANDA]
        R0 = centred.chart_centre
        expected = np.vstack([J[:3], R0.T @ J[3:]])
        np.testing.assert_allclose(centred.jacobian(qp), expected, atol=1e-12)


def test_named_configurations_keep_the_free_joints_or_are_dropped():
    """A named configuration whose locked entries equal the lock is reduced to its free joints;
    one that differs there is dropped (documented in feasplan.robots.modifiers)."""
    q = symbols(6)
    names = tuple(f"q{i + 1}" for i in range(6))
    limits = make_robot("ur5").limits
    lock = Lock.resolve({"q4": 0.0, "q5": 0.0, "q6": 0.0}, names, limits, "ur5-chain")
    robot = chain_robot("ur5-chain", q, dh_chain(q, UR5_DH), task="position", model="ur5-chain",
                        joint_names=names, limits=limits, named_configurations=_ur5_named(), lock=lock)
    assert set(robot.named_configurations) == {"wrist"}  # elbow, shoulder have q5 = π/2
    np.testing.assert_array_equal(robot.named_configurations["wrist"], [0.0, -PI / 4, -PI / 2])
    assert robot.limits.n_joints == 3 and robot.joint_names == ("q1", "q2", "q3")


def test_locked_limits_are_the_free_joints_limits():
    """The Panda's limits after the lock are the URDF limits of joints 1, 2, 4, 5, 6, 7."""
    robot = make_robot(PANDA_LOCKED)
    np.testing.assert_array_equal(robot.limits.position_lower, [-2.8973, -1.7628, -3.0718, -2.8973, -0.0175, -2.8973])
    np.testing.assert_array_equal(robot.limits.position_upper, [2.8973, 1.7628, -0.0698, 2.8973, 3.7525, 2.8973])
    np.testing.assert_array_equal(robot.limits.velocity, [2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
    assert "panda_joint3" not in robot.joint_names and len(robot.joint_names) == 6


# -- tool ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("spec", [
    {"model": "ur5"},
    {"model": "puma560"},
    {"urdf": PANDA_URDF, "lock": {"panda_joint3": -0.3}},
])
def test_tool_offset_is_p_plus_R_xyz_and_R_times_R_rpy(spec):
    """With tool {xyz, rpy}: p_tool = p + R·xyz and R_tool = R·R_z(y)R_y(p)R_x(r), computed in
    numpy from the robot without the tool, at random configurations; fk's position is p_tool."""
    xyz, angles = [0.01, -0.02, 0.1034], [0.1, -0.2, -PI / 4]
    bare = make_robot(spec)
    tooled = make_robot({**spec, "tool": {"xyz": xyz, "rpy": angles}})
    R_tool = rpy(*angles)
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = panda_sample(rng) if "urdf" in spec else rng.uniform(-1.5, 1.5, 6)
        p, R = bare.tip_pose(q)
        pt, Rt = tooled.tip_pose(q)
        np.testing.assert_allclose(pt, p + R @ np.array(xyz), atol=1e-12)
        np.testing.assert_allclose(Rt, R @ R_tool, atol=1e-12)
        np.testing.assert_allclose(tooled.fk(q)[:3], pt, atol=1e-12)
        np.testing.assert_allclose(tooled.fk(q)[3:], chart_coordinates(Rt, tooled.chart_centre), atol=1e-12)


def test_tool_on_the_panda_hand_matches_the_full_arm():
    """The Panda hand's TCP as a tool (xyz = (0, 0, 0.1034), yaw = −π/4) on the locked arm equals
    the numpy full arm times that offset."""
    robot = make_robot({**PANDA_LOCKED, "tool": {"xyz": [0, 0, 0.1034], "rpy": [0, 0, -PI / 4]}})
    q = np.array([0.2, -0.5, -2.0, 0.3, 1.9, 0.6])
    T = panda_frames(with_locked(q, FREE_PANDA, {2: 0.0}, 7))[-1] @ homogeneous(rot_z(-PI / 4), (0, 0, 0.1034))
    p, R = robot.tip_pose(q)
    np.testing.assert_allclose(p, T[:3, 3], atol=1e-12)
    np.testing.assert_allclose(R, T[:3, :3], atol=1e-12)


def test_planar_tools_offset_the_last_link():
    """planar2r: x = tip + Rot(q1 + q2)·(dx, dy); planar3r with yaw: the point moves in the third
    link's frame and φ = q1 + q2 + q3 + yaw; [dx, dy] and [dx, dy, 0] are the same tool."""
    r2 = make_robot({"model": "planar2r", "l1": 1.0, "l2": 0.6, "tool": {"xyz": [0.1, 0.05]}})
    r2b = make_robot({"model": "planar2r", "l1": 1.0, "l2": 0.6, "tool": {"xyz": [0.1, 0.05, 0.0]}})
    r3 = make_robot({"model": "planar3r", "tool": {"xyz": [0.2, -0.1], "rpy": [0, 0, 0.3]}})
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = rng.uniform(-PI, PI, 3)
        a = q[0] + q[1]
        tip = np.array([math.cos(q[0]) + 0.6 * math.cos(a), math.sin(q[0]) + 0.6 * math.sin(a)])
        expected = tip + rot_z(a)[:2, :2] @ np.array([0.1, 0.05])
        np.testing.assert_allclose(r2.fk(q[:2]), expected, atol=1e-13)
        np.testing.assert_allclose(r2b.fk(q[:2]), expected, atol=1e-13)
        b = q.sum()
        tip3 = np.array([math.cos(q[0]) + math.cos(a) + 0.5 * math.cos(b),
                         math.sin(q[0]) + math.sin(a) + 0.5 * math.sin(b)])
        np.testing.assert_allclose(r3.fk(q)[:2], tip3 + rot_z(b)[:2, :2] @ np.array([0.2, -0.1]), atol=1e-13)
        assert r3.fk(q)[2] == pytest.approx(b + 0.3, abs=1e-14)


def test_elbow3_tool_lies_in_the_forearm_frame():
    """elbow3's tip frame has x along the forearm (the direction from the elbow to the tip);
    tool xyz = (0.2, 0, 0) lengthens the forearm by 0.2 m, so it equals elbow3 with l3 + 0.2."""
    longer = make_robot({"model": "elbow3", "l3": 1.0})
    tooled = make_robot({"model": "elbow3", "l3": 0.8, "tool": {"xyz": [0.2, 0, 0]}})
    off = make_robot({"model": "elbow3", "tool": {"xyz": [0.0, 0.1, 0.05]}})
    rng = np.random.default_rng(4)
    for _ in range(10):
        q = rng.uniform(-PI, PI, 3)
        np.testing.assert_allclose(tooled.fk(q), longer.fk(q), atol=1e-13)
        R = rot_z(q[0]) @ rot_y(-(q[1] + q[2]))
        np.testing.assert_allclose(off.fk(q), make_robot("elbow3").fk(q) + R @ np.array([0, 0.1, 0.05]),
                                   atol=1e-13)


# -- specs -------------------------------------------------------------------------------------

@pytest.mark.parametrize("spec", [
    {**PANDA_LOCKED, "lock": {3: 0.5}},
    {**PANDA_LOCKED, "lock": {"3": -0.5}, "tool": {"xyz": [0, 0, 0.1]}},
    {"urdf": UR5_URDF, "tip": "tool0", "task": "position", "lock": WRIST_LOCK, "tool": {"rpy": [0.1, 0, 0]}},
    {"model": "ur5", "tool": {"xyz": [0, 0, 0.05], "rpy": [0, PI / 2, 0]}},
    {"model": "planar2r", "l2": 0.6, "tool": {"xyz": [0.1, 0.0]}},
    {"model": "dh", "d": [0.3, 0, 0, 0.4], "a": [0, 0.4, 0.3, 0.1], "alpha": [PI / 2, 0, 0, 0],
     "lock": {4: 0.25}},
])
def test_spec_is_json_ready_and_rebuilds_the_same_robot(spec):
    """robot.spec survives json.dumps/loads (lock by joint name, tool with xyz and rpy) and
    make_robot of it has the same joints, limits, f and J."""
    robot = make_robot(spec)
    text = json.dumps(robot.spec, allow_nan=False)
    again = make_robot(json.loads(text))
    if "lock" in spec:
        assert robot.spec["lock"] == robot.params["lock"]
        assert not set(robot.spec["lock"]) & set(robot.joint_names)  # the locked joints, by name
        assert all(isinstance(k, str) and not k.isdigit() for k in robot.spec["lock"])
    if "tool" in spec:
        assert set(robot.spec["tool"]) == {"xyz", "rpy"}
    assert again.spec == robot.spec and again.joint_names == robot.joint_names
    np.testing.assert_array_equal(again.limits.position_lower, robot.limits.position_lower)
    q = np.linspace(-0.9, -0.2, robot.n_joints)
    np.testing.assert_allclose(again.fk(q), robot.fk(q), atol=1e-15)
    np.testing.assert_allclose(again.jacobian(q), robot.jacobian(q), atol=1e-15)


def test_index_and_name_give_the_same_lock():
    """lock {3: v}, {"3": v} and {panda_joint3: v} build the same robot with the same spec."""
    robots = [make_robot({**PANDA_LOCKED, "lock": {k: 0.25}}) for k in (3, "3", "panda_joint3")]
    q = np.array([0.1, 0.2, -1.0, 0.3, 1.5, 0.4])
    for r in robots[1:]:
        assert r.spec == robots[0].spec
        np.testing.assert_array_equal(r.fk(q), robots[0].fk(q))
    assert robots[0].spec["lock"] == {"panda_joint3": 0.25}


def test_recentre_keeps_lock_and_tool():
    """centred_at(q) of a locked, tooled Panda keeps its 6 free joints, its tool (same tip
    pose everywhere), its spec, and centres the chart at q (φ(q) = 0)."""
    robot = make_robot({**PANDA_LOCKED, "tool": {"xyz": [0, 0, 0.1034], "rpy": [0, 0, -PI / 4]}})
    q = np.array([0.3, -0.4, -1.9, 0.5, 1.7, -0.2])
    centred = robot.centred_at(q)
    assert centred.joint_names == robot.joint_names and centred.spec == robot.spec
    assert centred.params["lock"] == {"panda_joint3": 0.0} and "tool" in centred.params
    np.testing.assert_allclose(centred.fk(q)[3:], 0.0, atol=1e-15)
    np.testing.assert_allclose(centred.chart_centre, robot.tip_pose(q)[1], atol=1e-15)
    for other in (q, q + 0.1, np.zeros(6) + [0, 0, -1, 0, 1, 0]):
        for a, b in zip(centred.tip_pose(other), robot.tip_pose(other), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-15)
    np.testing.assert_allclose(make_robot(centred.spec).fk(q)[:3], centred.fk(q)[:3], atol=1e-15)


def test_problem_with_lock_and_tool_round_trips(tmp_path):
    """A problem file with lock and tool and a relative URDF path loads; Request.to_dict() is
    JSON and loads again (from another folder) into the same robot and request."""
    (tmp_path / "robots").mkdir()
    (tmp_path / "work").mkdir()
    shutil.copy(PANDA_URDF, tmp_path / "robots" / "panda.urdf")
    (tmp_path / "robots" / "p.yaml").write_text(PANDA_PROBLEM.read_text().replace(
        "../feasplan/robots/data/panda.urdf", "panda.urdf").replace(
        "lock: {panda_joint3: 0.0}}", "lock: {'3': 0.0}, tool: {xyz: [0, 0, 0.05]}}"))
    (item,) = load_problems([str(tmp_path / "robots" / "p.yaml")])
    assert item.error is None, item.error
    request = item.request
    assert request.robot.spec["lock"] == {"panda_joint3": 0.0}
    assert request.robot.spec["tool"] == {"xyz": [0.0, 0.0, 0.05], "rpy": [0.0, 0.0, 0.0]}
    data = json.loads(json.dumps(request.to_dict()))
    (tmp_path / "work" / "again.json").write_text(json.dumps(data))
    (again,) = load_problems([str(tmp_path / "work" / "again.json")])
    assert again.error is None, again.error
    assert again.request.to_dict() == data
    q = request.q_singular
    np.testing.assert_allclose(again.request.robot.fk(q), request.robot.fk(q), atol=1e-15)
    assert again.request.robot.joint_names == request.robot.joint_names


# -- rejections ------------------------------------------------------------------------------------

@pytest.mark.parametrize(("spec", "field", "words"), [
    ({**PANDA_LOCKED, "lock": {"panda_jiont3": 0.0}}, "robot.lock",
     ["'panda_jiont3' is not a joint", "did you mean 'panda_joint3'?", "allowed: a joint name (panda_joint1",
      "1-based index 1…7"]),
    ({**PANDA_LOCKED, "lock": {8: 0.0}}, "robot.lock",
     ["joint index 8 is out of range for the 7 joints", "1-based index 1…7"]),
    ({**PANDA_LOCKED, "lock": {"0": 0.0}}, "robot.lock", ["joint index '0' is out of range"]),
    ({**PANDA_LOCKED, "lock": {"panda_joint3": 0.0, "panda_joint5": 0.0}}, "robot.lock",
     ["locking 2 of the 7 joints", "panda_joint3, panda_joint5", "leaves 5 free joints",
      "pose task has 6 coordinates", "lock at most 1 joint"]),
    ({"model": "ur5", "lock": {"q3": 0.0}}, "robot.lock",
     ["leaves 5 free joints", "6 joints for 6 task coordinates: lock none"]),
    ({"model": "planar2r", "lock": {"q1": 0.0}}, "robot.lock", ["leaves 1 free joints", "2 coordinates"]),
    ({**PANDA_LOCKED, "lock": {"panda_joint3": "zero"}}, "robot.lock.panda_joint3",
     ["panda_joint3: the value must be a finite number [rad]", "got 'zero'"]),
    ({**PANDA_LOCKED, "lock": {"panda_joint3": True}}, "robot.lock.panda_joint3", ["got True"]),
    ({**PANDA_LOCKED, "lock": {"panda_joint3": float("nan")}}, "robot.lock.panda_joint3", ["got nan"]),
    ({**PANDA_LOCKED, "lock": {"panda_joint4": 0.0}}, "robot.lock.panda_joint4",
     ["panda_joint4 = 0 [rad] is outside the joint's position limits", "allowed: [-3.0718, -0.0698] [rad]"]),
    ({**PANDA_LOCKED, "lock": {"panda_joint3": 0.0, 3: 0.1}}, "robot.lock",
     ["joint panda_joint3", "is locked twice (key 3)"]),
    ({**PANDA_LOCKED, "lock": [3]}, "robot.lock", ["must be a mapping {joint: value}", "got [3]"]),
    ({"model": "planar2r", "lock": {1: 0.0, 2: 0.0}}, "robot.lock", ["locks all 2 joints of planar2r"]),
    ({"model": "dh", "d": [0, 0, 0, 0], "a": [1, 1, 1, 1], "alpha": [0, 0, 0, PI / 2],
      "joint_types": "RRRP", "lock": {4: 2.0}}, "robot.lock.4",
     ["q4 = 2 [m] is outside", "allowed: [-1, 1] [m]"]),
    ({"model": "ur5", "tool": {"xzy": [0, 0, 1]}}, "robot.tool",
     ["unknown key 'xzy' (did you mean 'xyz'?)", "allowed: xyz, rpy"]),
    ({"model": "ur5", "tool": {"xyz": [0, 0]}}, "robot.tool.xyz", ["must be 3 finite numbers [m]", "got [0, 0]"]),
    ({"model": "ur5", "tool": {"rpy": [0, "a", 0]}}, "robot.tool.rpy", ["must be 3 finite numbers [rad]"]),
    ({"model": "ur5", "tool": [0, 0, 0.1]}, "robot.tool", ["must be a mapping {xyz: [x, y, z] [m]"]),
    ({"model": "planar2r", "tool": {"xyz": [0.1, 0, 0.2]}}, "robot.tool",
     ["planar2r is planar", "allowed: xyz: [dx, dy] or [dx, dy, 0] [m], rpy: [0, 0, yaw] [rad]"]),
    ({"model": "planar3r", "tool": {"rpy": [0.1, 0, 0]}}, "robot.tool", ["planar3r is planar"]),
])
def test_bad_lock_and_tool_name_the_field_the_value_and_what_is_allowed(spec, field, words):
    """Each bad lock or tool raises InvalidRobotSpec whose field and message name robot.lock or
    robot.tool, the value and what is allowed."""
    with pytest.raises(InvalidRobotSpec) as info:
        make_robot(spec)
    message = str(info.value)
    assert info.value.field == field and message.startswith(field + ":"), message
    for word in words:
        assert word in message, (word, message)


def test_redundant_chains_keep_all_their_joints_and_fewer_are_refused():
    """The 7-joint Panda without lock is a redundant 6-D pose task with 7 joints (the default
    task of a chain is the largest that fits); a 4-joint dh chain is a redundant position
    task; a chain with fewer joints than its task is refused, naming both counts."""
    panda = make_robot({"urdf": PANDA_URDF})
    assert (panda.n_joints, panda.n_task) == (7, 6) and panda.joint_names[-1] == "panda_joint7"
    four = make_robot({"model": "dh", "d": [0] * 4, "a": [1] * 4, "alpha": [0] * 4})
    assert (four.n_joints, four.n_task) == (4, 3)
    with pytest.raises(InvalidRobotSpec, match=r"task pose has 6 coordinates but the chain has 3 joints.*"
                                               r"at least as many joints"):
        make_robot({"model": "dh", "d": [0] * 3, "a": [1] * 3, "alpha": [0] * 3, "task": "pose"})
    locked = make_robot({"urdf": PANDA_URDF, "lock": {"panda_joint3": 0.0, "panda_joint5": 0.0}})
    assert (locked.n_joints, locked.n_task) == (5, 3)


def test_a_bad_lock_in_a_problem_names_robot_lock(tmp_path):
    """Through a problem mapping the message keeps the field robot.lock and the suggestion."""
    problem = {"name": "p", "task": "exit", "robot": {"urdf": PANDA_URDF, "lock": {"panda_joint9": 0}},
               "q_singular": [0] * 6, "goal": [0] * 6, "path": "line",
               "limits": {"joint_velocity": [1] * 6}}
    with pytest.raises(InvalidInput, match=r"robot: robot.lock: 'panda_joint9' is not a joint.*"
                                           r"did you mean 'panda_joint\d'\?.*allowed: a joint name"):
        problem_from_mapping(problem, name="p", source="test", base_dir=str(tmp_path))


# -- the shipped problem --------------------------------------------------------------------------

def test_shipped_panda_problem_plans_ok_and_verifies():
    """problems/panda-lock.yaml: the locked Panda (6 free joints, panda_joint3 gone) at a rank-5
    singular configuration (a ≠ 0) plans an exit that is ok and passes every verification check."""
    (item,) = load_problems([str(PANDA_PROBLEM)])
    assert item.error is None, item.error
    request = item.request
    assert request.robot.n_joints == 6 and "panda_joint3" not in request.robot.joint_names
    analysis = request.analysis
    assert analysis.rank == 5 and analysis.case == "a_nonzero"
    assert analysis.singular_values[-1] < 1e-12 * analysis.singular_values[0]
    result = plan(request)
    assert result.ok and result.status.value == "ok", result.message
    assert result.verification is not None and result.verification.passed
    assert item.expect == "ok"
