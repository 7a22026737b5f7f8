"""Inputs as a robot user writes them: pose goals, scalars, URDF limits, degrees, formulas,
and one chart convention for the Python API and the command line."""

import json
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from paths import ROBOT_DATA

from feasplan import analyze, make_robot
from feasplan.io.loader import load_problems
from feasplan.planning import plan, plan_exit
from feasplan.robots.rotations import rotation_to_quaternion, rotation_to_rotvec, rpy_to_rotation

PANDA = ROBOT_DATA / "panda.urdf"


def load_one(tmp_path, problem: dict):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(problem, sort_keys=False), encoding="utf-8")
    (item,) = load_problems([path])
    return item


UR5_EXIT = {"name": "u", "robot": "ur5", "task": "exit", "q_singular": "elbow",
            "limits": {"joint_velocity": [2.0] * 6}}


@pytest.mark.parametrize("orientation", ["rpy", "quaternion", "rotvec"])
def test_pose_goals_plan_the_same_motion_as_the_chart_goal(tmp_path, orientation):
    """An absolute pose given as rpy, quaternion or rotvec gives the same request goal and
    the same plan as the equivalent chart goal written by hand."""
    ur5 = make_robot("ur5")
    q_goal = ur5.named_configurations["elbow"] + np.array([0.1, 0.15, -0.3, 0.1, -0.1, 0.2])
    p, R = ur5.tip_pose(q_goal)
    value = {"rpy": None, "quaternion": rotation_to_quaternion(R), "rotvec": rotation_to_rotvec(R)}[orientation]
    if orientation == "rpy":
        from feasplan.robots.rotations import rotation_to_rpy

        value = rotation_to_rpy(R)
        np.testing.assert_allclose(rpy_to_rotation(value), R, atol=1e-12)
    pose = load_one(tmp_path, {**UR5_EXIT, "goal": {"position": p.tolist(), orientation: np.asarray(value).tolist()}})
    assert pose.ok, pose.error
    chart = ur5.centred_at("elbow").fk(q_goal)  # the chart goal, centred at q_singular
    by_hand = load_one(tmp_path, {**UR5_EXIT, "goal": chart.tolist()})
    np.testing.assert_allclose(pose.request.goal, by_hand.request.goal, atol=1e-12)
    a, b = plan(pose.request), plan(by_hand.request)
    assert a.status == b.status == "ok", (a.message, b.message)
    assert a.duration == pytest.approx(b.duration, rel=1e-9)


def test_relative_tool_frame_goal_lands_where_the_kinematics_says(tmp_path):
    """5 cm back along tool z and 10° about tool x from the UR5 elbow singularity: the plan's
    last configuration has the tip pose p_s + R_s d, R_s·Rx(10°) (tip_pose, independent of
    the chart)."""
    item = load_one(tmp_path, {**UR5_EXIT, "goal": {"position": [0, 0, -0.05], "rpy": [10, 0, 0],
                                                    "relative": True, "frame": "tool"}, "unit": "deg"})
    assert item.ok, item.error
    res = plan(item.request)
    assert res.status == "ok", res.message
    ur5 = make_robot("ur5")
    p_s, R_s = ur5.tip_pose(ur5.named_configurations["elbow"])
    p, R = ur5.tip_pose(res.verification.simulation.q[-1])
    np.testing.assert_allclose(p, p_s + R_s @ [0, 0, -0.05], atol=1e-8)
    c, s = np.cos(np.radians(10)), np.sin(np.radians(10))
    np.testing.assert_allclose(R, R_s @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), atol=1e-8)


def test_degrees_typed_into_the_chart_are_invalid_at_once(tmp_path):
    t0 = time.perf_counter()
    item = load_one(tmp_path, {**UR5_EXIT, "goal": [-0.6, -0.1, 0.7, 0, 0, 30]})
    assert not item.ok and "outside the chart" in item.error and "rpy, quaternion or rotvec" in item.error
    assert time.perf_counter() - t0 < 2.0


def test_python_api_goal_from_fk_means_what_it_says():
    """make_robot('ur5') has its chart centred at q = 0; a goal taken from its fk(q) is
    that pose, although the plan re-centres the chart at q_singular."""
    ur5 = make_robot("ur5")
    q_goal = ur5.named_configurations["elbow"] + np.array([0.05, 0.1, -0.2, 0.05, 0.0, 0.1])
    res = plan_exit(ur5, "elbow", ur5.fk(q_goal), velocity=[2.0] * 6)
    assert res.status == "ok", res.message
    p, R = ur5.tip_pose(res.verification.simulation.q[-1])
    p_g, R_g = ur5.tip_pose(q_goal)
    np.testing.assert_allclose(p, p_g, atol=1e-8)
    np.testing.assert_allclose(R, R_g, atol=1e-8)


def test_api_analyze_agrees_with_the_command():
    """feasplan.analyze(make_robot('ur5'), 'elbow') and `feasplan analyze --json` give the
    same a, u_n and case."""
    s = analyze(make_robot("ur5"), "elbow")
    out = subprocess.run([sys.executable, "-m", "feasplan", "analyze", "--robot", "ur5", "--q", "elbow", "--json"],
                         capture_output=True, text=True, check=True)
    doc = json.loads(out.stdout)
    doc = doc[0] if isinstance(doc, list) else doc
    assert doc["case"] == s.case
    assert doc["a"][0] == pytest.approx(float(s.a[0]), rel=1e-9)
    np.testing.assert_allclose(doc["degenerate_directions"][0], s.u_n, atol=1e-12)


def test_a_scalar_limit_equals_the_list(tmp_path):
    base = {"name": "s", "robot": "planar2r", "task": "exit", "q_singular": [0, 0], "goal": [1.2, 0.6]}
    a = load_one(tmp_path, {**base, "limits": {"joint_velocity": 1.5, "joint_acceleration": 10}})
    b = load_one(tmp_path, {**base, "limits": {"joint_velocity": [1.5, 1.5], "joint_acceleration": [10, 10]}})
    np.testing.assert_array_equal(a.request.limits.velocity, b.request.limits.velocity)
    np.testing.assert_array_equal(a.request.limits.acceleration, b.request.limits.acceleration)
    ra, rb = plan(a.request), plan(b.request)
    assert ra.status == rb.status == "ok" and ra.duration == rb.duration


def test_urdf_limits_are_used_when_none_are_given(tmp_path):
    """No joint_velocity: the exit takes the URDF's <limit velocity> (the Panda's 2.175 and
    2.61 rad/s), with joint 3 locked."""
    robot = {"urdf": str(PANDA), "tip": "panda_link8", "lock": {"panda_joint3": 0.0}}
    item = load_one(tmp_path, {"name": "p", "robot": robot, "task": "exit",
                               "q_singular": [0.0, 0.3, -0.46700242365301164, 0.0, 1.8, 0.785],
                               "goal": {"position": [0.0, 0.0, -0.05], "relative": True}})
    assert item.ok, item.error
    np.testing.assert_allclose(item.request.limits.velocity, [2.175, 2.175, 2.175, 2.61, 2.61, 2.61])


def test_degrees_and_formulas_in_configurations(tmp_path):
    """q_singular in degrees, or with formulas like -pi/4, is the same configuration."""
    rad = load_one(tmp_path, {**UR5_EXIT, "q_singular": [0, -np.pi / 4, -np.pi / 2, 0, 0.001, 0],
                              "goal": {"position": [0.02, 0.02, 0.0], "relative": True}})
    formula = load_one(tmp_path, {**UR5_EXIT, "q_singular": [0, "-pi/4", "-pi/2", 0, 0.001, 0],
                                  "goal": {"position": [0.02, 0.02, 0.0], "relative": True}})
    deg = load_one(tmp_path, {**UR5_EXIT, "unit": "deg", "q_singular": [0, -45, -90, 0, float(np.degrees(0.001)), 0],
                              "goal": {"position": [0.02, 0.02, 0.0], "relative": True},
                              "limits": {"joint_velocity": float(np.degrees(2.0))}})
    for item in (rad, formula, deg):
        assert item.ok, item.error
        np.testing.assert_allclose(item.request.q_singular, rad.request.q_singular, atol=1e-12)
    np.testing.assert_allclose(deg.request.limits.velocity, [2.0] * 6, rtol=1e-12)
    bad = load_one(tmp_path, {**UR5_EXIT, "q_singular": [0, "-pi/4*t", 0, 0, 0, 0], "goal": [0] * 6})
    assert not bad.ok and "q_singular[2]" in bad.error and "depends on t" in bad.error


def test_position_limits_in_a_problem_file(tmp_path):
    base = {"name": "s", "robot": "planar2r", "task": "exit", "q_singular": [0, 0], "goal": [1.2, 0.6]}
    item = load_one(tmp_path, {**base, "limits": {"joint_velocity": 1.5,
                                                  "joint_position": {"lower": [-1, -0.1], "upper": [1, 0.1]}}})
    assert item.ok, item.error
    np.testing.assert_array_equal(item.request.limits.position_lower, [-1, -0.1])
    np.testing.assert_array_equal(item.request.limits.position_upper, [1, 0.1])
    res = plan(item.request)
    assert res.status == "infeasible" and "leaves its limits" in res.message  # the elbow must bend past ±0.1


def test_a_name_that_a_tool_makes_regular_is_explained():
    """elbow3's `shoulder` puts the wrist point on the base axis; a 10 cm tool along the
    forearm moves the tip off it (κ ≈ 19). An approach to it is refused, naming the
    configurations still singular and saying why `shoulder` is not."""
    from feasplan.errors import NotSingular
    from feasplan.planning import plan_approach

    robot = make_robot("elbow3", tool={"xyz": [0.1, 0, 0]})
    with pytest.raises(NotSingular) as err:
        plan_approach(robot, "shoulder", [0.1, 0.5, 1.0], velocity=[2.0] * 3)
    text = str(err.value)
    assert err.value.field == "q_singular" and "(named: elbow, folded;" in text
    assert "'shoulder' is named for the bare elbow3 and is not singular with its tool or lock" in text
    assert np.linalg.svd(robot.jacobian(robot.named_configurations["elbow"]), compute_uv=False)[-1] < 1e-12
