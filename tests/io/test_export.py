"""What a robot controller takes (feasplan.trajectory.samples): samples at a rate or at the plan's
nodes, CSV and ROS 2 JointTrajectory files, parsed back and compared with the plan."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest
from factories import planar2r
from solved_problems import section6_joints

from feasplan import make_robot, plan_exit
from feasplan.cli import main
from feasplan.errors import InvalidInput
from feasplan.robots.models import UR5_JOINT_NAMES
from feasplan.trajectory.samples import sample_times


@pytest.fixture(scope="module")
def jerk_plan():
    res = plan_exit(planar2r(), [0, 0], [1.2, 0.6], velocity=[2, 2], acceleration=[20, 20], jerk=[200, 200],
                    branch=1)
    assert res.status == "ok"
    return res


def plan_at(res, t: np.ndarray) -> np.ndarray:
    """q(σ(t)) from the plan's own joint path and time law, one time at a time (held at q(T)
    after the end)."""
    law, path = res.trajectory.time_law, res.timeline.joint_path
    return np.array([path.evaluate(law.evaluate(min(float(ti), res.duration))[0])[0] for ti in t])


def test_uniform_times_are_k_over_rate_to_the_first_at_or_after_T():
    """Every interval exactly 1/rate (t_k = k/rate, not a float accumulation): ⌈0.9368·500⌉ =
    469 intervals, the last sample 1.2 ms after T; T·rate an integer ends at T itself."""
    t = sample_times(0.9368, 500)
    np.testing.assert_array_equal(t, np.arange(470) / 500)
    assert t[-2] < 0.9368 <= t[-1] < 0.9368 + 1 / 500
    assert sample_times(1.0, 4).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert sample_times(1.0, 500).size == 501
    with pytest.raises(InvalidInput, match="--rate"):
        sample_times(1.0, -5)


def test_samples_at_500_hz_follow_the_plan(jerk_plan):
    """2 ms steps exactly (UR servoj), every one, the last sample at or after T; q̈ is the
    derivative of q̇ (finite differences); the motion starts and ends at rest with q̈ = 0
    (Franka's condition)."""
    s = jerk_plan.sample(rate=500)
    assert s.joint_names == ("q1", "q2")
    np.testing.assert_array_equal(s.t, np.arange(s.t.size) / 500)
    assert s.t[-2] < jerk_plan.duration <= s.t[-1]
    np.testing.assert_allclose(s.q, plan_at(jerk_plan, s.t), atol=1e-12)
    fd = np.gradient(s.qd, s.t, axis=0)
    assert np.max(np.abs(fd[1:-2] - s.qdd[1:-2])) < 1e-2 * np.max(np.abs(s.qdd))
    for k in (0, -1):
        np.testing.assert_allclose(s.qd[k], 0.0, atol=1e-12)
        np.testing.assert_allclose(s.qdd[k], 0.0, atol=1e-9)


def test_csv_parses_back_and_matches_the_plan(jerk_plan, tmp_path):
    """to_csv() is the text (str) and, given a path, writes the same text there."""
    s = jerk_plan.sample(rate=1000)
    text = s.to_csv(tmp_path / "plan.csv")
    assert isinstance(text, str) and (tmp_path / "plan.csv").read_text() == text
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == ["t [s]", "q.q1 [rad]", "q.q2 [rad]", "qd.q1 [rad/s]", "qd.q2 [rad/s]", "qdd.q1 [rad/s²]",
                       "qdd.q2 [rad/s²]"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (s.t.size, 7)
    np.testing.assert_allclose(data[:, 1:3], plan_at(jerk_plan, data[:, 0]), atol=1e-9)
    np.testing.assert_array_equal(data[:, 3:5], s.qd + 0.0)


def test_joint_trajectory_message_fields(jerk_plan):
    """The ROS 2 trajectory_msgs/JointTrajectory fields, time_from_start as sec + nanosec."""
    msg = json.loads(json.dumps(jerk_plan.to_joint_trajectory(rate=125)))
    assert msg["joint_names"] == ["q1", "q2"]
    t = np.array([p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9 for p in msg["points"]])
    assert all(0 <= p["time_from_start"]["nanosec"] < 10**9 for p in msg["points"])
    np.testing.assert_allclose(t[:-1], np.arange(t.size - 1) / 125, atol=1e-9)
    positions = np.array([p["positions"] for p in msg["points"]])
    np.testing.assert_allclose(positions, plan_at(jerk_plan, t), atol=1e-9)
    assert all(len(p["velocities"]) == len(p["accelerations"]) == 2 for p in msg["points"])


def test_jerk_limited_verification_checks_the_exported_motion(jerk_plan):
    names = [c.name for c in jerk_plan.checks]
    assert "joint_acceleration" in names and "joint_jerk" in names
    assert jerk_plan.verification.check("joint_jerk").passed
    toppra = plan_exit(planar2r(), [0, 0], [1.2, 0.6], velocity=[2, 2], acceleration=[20, 20], branch=1)
    assert "joint_acceleration" in [c.name for c in toppra.checks]
    assert "joint_jerk" not in [c.name for c in toppra.checks]


def test_plan_command_writes_the_exports(tmp_path, capsys):
    """--rate and --export: the JSON trajectory carries q̈ and the joint names; the CSV and
    JointTrajectory files parse and agree with it; bad options are one-line errors."""
    problem = tmp_path / "p.yaml"
    problem.write_text("name: e\nrobot: ur5\ntask: exit\nq_singular: elbow\n"
                       "goal: [-0.5847, -0.0414, 0.626, 0.0419, 0.0014, 0.1988]\n"
                       "limits: {joint_velocity: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14]}\n")
    out = tmp_path / "out"
    code = main(["plan", str(problem), "--out", str(out), "--rate", "500", "--export", "csv,joint_trajectory",
                 "--quiet"])
    assert code == 0, capsys.readouterr().err
    doc = json.loads((out / "e.json").read_text())
    traj = doc["trajectory"]
    assert traj["joint_names"] == list(UR5_JOINT_NAMES) and len(traj["qdd"]) == len(traj["t"])
    rows = list(csv.reader(io.StringIO((out / "e.csv").read_text())))
    assert len(rows) - 1 == len(traj["t"]) and rows[0][0] == "t [s]"
    msg = json.loads((out / "e.joint_trajectory.json").read_text())
    np.testing.assert_allclose([p["positions"] for p in msg["points"]], traj["q"], atol=1e-12)
    assert main(["plan", str(problem), "--out", str(out), "--export", "cvs"]) == 2
    assert "did you mean 'csv'" in capsys.readouterr().err
    assert main(["plan", str(problem), "--out", str(out), "--rate", "0"]) == 2
    assert "--rate: must be positive" in capsys.readouterr().err


def test_a_track_exports_its_simulated_motion():
    robot = make_robot("planar2r")
    from feasplan import formula_trajectory, plan_track

    res = plan_track(robot, [0, 0], formula_trajectory(["2 - t^2", "0"], 1.0), branch=1)
    s = res.sample(rate=100)
    exact = section6_joints(s.t)  # docs/method.md §5
    assert np.max(np.abs(s.q - exact)) < 1e-8 and s.t[-1] == 1.0


def test_a_locked_panda_exports_all_seven_joints(tmp_path, capsys):
    """problems/panda-lock.yaml (panda_joint3 locked at 0): --export writes all seven joints in
    the URDF's order and names, the locked one at its constant and at rest, the others as
    planned (the JSON keeps the planned six)."""
    from paths import PROBLEMS

    out = tmp_path / "out"
    code = main(["plan", str(PROBLEMS / "panda-lock.yaml"), "--out", str(out), "--rate", "250", "--export",
                 "csv,joint_trajectory,franka", "--quiet"])
    assert code == 0, capsys.readouterr().err
    (stem,) = [p.name[:-len(".joint_trajectory.json")] for p in out.glob("*.joint_trajectory.json")]
    msg = json.loads((out / f"{stem}.joint_trajectory.json").read_text())
    names = [f"panda_joint{i}" for i in range(1, 8)]
    assert msg["joint_names"] == names
    q = np.array([p["positions"] for p in msg["points"]])
    qd = np.array([p["velocities"] for p in msg["points"]])
    assert q.shape[1] == 7 and np.all(q[:, 2] == 0.0) and np.all(qd[:, 2] == 0.0)
    traj = json.loads((out / f"{stem}.json").read_text())["trajectory"]
    assert "panda_joint3" not in traj["joint_names"]
    free = [names.index(n) for n in traj["joint_names"]]
    np.testing.assert_allclose(q[:, free], traj["q"], atol=1e-12)
    rows = list(csv.reader(io.StringIO((out / f"{stem}.csv").read_text())))
    assert rows[0][1:8] == [f"q.{n} [rad]" for n in names]


def test_a_panda_exports_libfranka_poses_with_its_elbow(tmp_path, capsys):
    """--export franka (problems/panda-lock.yaml): O_T_EE column-major equals the numpy FK of
    the shipped URDF at the seven exported joints, elbow = (q3, sign q4) = (0, −1); a robot
    that is not a Panda gets no such file."""
    from factories import urdf_chain_numpy, urdf_pose_numpy
    from paths import PROBLEMS, ROBOT_DATA

    out = tmp_path / "out"
    code = main(["plan", str(PROBLEMS / "panda-lock.yaml"), str(PROBLEMS / "exit-2r-line.yaml"), "--out",
                 str(out), "--rate", "100", "--export", "joint_trajectory,franka", "--quiet"])
    assert code == 0, capsys.readouterr().err
    (franka,) = out.glob("*.franka.csv")
    stem = franka.name[:-len(".franka.csv")]
    rows = list(csv.reader(io.StringIO(franka.read_text())))
    assert rows[0] == ["t [s]", *(f"O_T_EE[{i}]" for i in range(16)), "elbow[0] [rad]", "elbow[1]"]
    data = np.array(rows[1:], float)
    msg = json.loads((out / f"{stem}.joint_trajectory.json").read_text())
    q = np.array([p["positions"] for p in msg["points"]])
    assert data.shape == (q.shape[0], 19)
    chain = urdf_chain_numpy(ROBOT_DATA / "panda.urdf")
    for row, qk in zip(data, q, strict=True):
        p, R = urdf_pose_numpy(chain, qk)
        T = row[1:17].reshape(4, 4, order="F")
        np.testing.assert_allclose(T[:3, 3], p, atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], R, atol=1e-12)
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(data[:, 17], q[:, 2])
    np.testing.assert_array_equal(data[:, 18], -1.0)
    assert len(list(out.glob("*.joint_trajectory.json"))) > 1  # the 2R plans exported, without franka


def test_a_tracks_exported_acceleration_is_its_closed_form(tmp_path, capsys):
    """problems/paper-section6.yaml at 500 Hz through the real command: t_k = k/500 exactly,
    q and q̈ equal the closed form ±(−2, 4)·asin(t/2) and its second derivative (q̈ ≤ 0.77
    rad/s²; the simulation's two nodes 1e−16 s apart once put 1.5e16 there), and the
    verification reports the exported q̈ against the limits."""
    from paths import PROBLEMS

    out = tmp_path / "out"
    code = main(["plan", str(PROBLEMS / "paper-section6.yaml"), "--out", str(out), "--rate", "500",
                 "--export", "csv", "--quiet"])
    assert code == 0, capsys.readouterr().err
    doc = json.loads((out / "paper-section6.json").read_text())
    assert doc["status"] == "ok" and "joint_acceleration" in doc["verification"]["checks"]
    rows = list(csv.reader(io.StringIO((out / "paper-section6.csv").read_text())))
    data = np.array(rows[1:], float)
    t = data[:, 0]
    np.testing.assert_array_equal(t, np.arange(501) / 500)
    sign = np.sign(data[-1, 2])
    exact_q = section6_joints(t, int(sign))
    exact_qdd = sign * np.c_[-2 * np.ones_like(t), 4 * np.ones_like(t)] * (t / 8 / (1 - t**2 / 4) ** 1.5)[:, None]
    np.testing.assert_allclose(data[:, 1:3], exact_q, atol=1e-8)
    np.testing.assert_allclose(data[:, 5:7], exact_qdd, atol=2e-3)  # the spline's end: 1.2e-3 at t = 0
    assert np.max(np.abs(data[:, 5:7])) <= 0.78


def test_a_prismatic_joint_exports_in_metres():
    """The CSV header carries each joint's unit: a DH arm with a prismatic third joint (RRP)
    writes q.q3 [m], qd.q3 [m/s], qdd.q3 [m/s²] and radians for the others."""
    from feasplan.trajectory.samples import JointSamples

    robot = make_robot({"model": "dh", "d": [0.3, 0, 0], "a": [0, 0.4, 0], "alpha": [1.5708, 0, 0],
                        "joint_types": "RRP", "task": "position"})
    z = np.zeros((2, 3))
    samples = JointSamples(np.array([0.0, 0.1]), z, z, z, z, z, robot.joint_names).every_joint(robot)
    header = samples.columns()
    assert "q.q3 [m]" in header and "qd.q3 [m/s]" in header and "qdd.q3 [m/s²]" in header
    assert "q.q1 [rad]" in header and "qdd.q2 [rad/s²]" in header
