"""The adapters: servoJ arguments, 1 kHz chunks and JointTrajectory messages, each parsed back
or checked against an independent computation."""

from __future__ import annotations

import json

import numpy as np
import pytest

import feasplan
from feasplan.errors import InvalidInput
from feasplan.online import Servo
from feasplan.online.adapters import joint_trajectory_stream, servo_j, to_chunks

DT = 0.002


@pytest.fixture(scope="module")
def run():
    robot = feasplan.make_robot("ur5")
    q_s = robot.named_configurations["elbow"]
    d = feasplan.analyze(robot.centred_at(q_s), q_s).feasible_acceleration_direction
    servo = Servo(robot, dt=DT)
    servo.reset(q_s)
    q, qd, steps = q_s.copy(), np.zeros(6), []
    for _ in range(60):
        step = servo.step(q, qd, 0.05 * d)
        steps.append(step)
        q, qd = step.q, step.qd
    return robot, q_s, steps


def test_servo_j_arguments_are_the_steps_in_urscript_order(run):
    _, _, steps = run
    commands = list(servo_j(steps, DT, lookahead_time=0.05, gain=500))
    assert len(commands) == len(steps)
    q, speed, acceleration, time, lookahead, gain = tuple(commands[10])
    assert q == steps[10].q.tolist() and isinstance(q[0], float)
    assert speed == pytest.approx(np.max(np.abs(steps[10].qd))) and acceleration == pytest.approx(
        np.max(np.abs(steps[10].qdd)))
    assert (time, lookahead, gain) == (DT, 0.05, 500.0)
    with pytest.raises(InvalidInput, match="lookahead_time"):
        list(servo_j(steps, DT, lookahead_time=0.5))
    with pytest.raises(InvalidInput, match="gain"):
        list(servo_j(steps, DT, gain=50))


def test_chunks_interpolate_the_states_continuously(run):
    """At 1 kHz from a 500 Hz servo: the chunk equals the servo at every cycle boundary, its
    velocity is the derivative of its position (central differences), and both are continuous."""
    _, q_s, steps = run
    q = np.array([q_s] + [s.q for s in steps])
    qd = np.array([np.zeros(6)] + [s.qd for s in steps])
    t, pos, vel = to_chunks(q, qd, DT, tick=0.001)
    assert t.size == 2 * len(steps) + 1 and t[-1] == pytest.approx(len(steps) * DT)
    assert np.allclose(pos[::2], q, atol=1e-15) and np.allclose(vel[::2], qd, atol=1e-12)
    fine_t, fine_pos, fine_vel = to_chunks(q, qd, DT, tick=DT / 200)
    numeric = np.gradient(fine_pos, fine_t, axis=0)
    assert np.max(np.abs(numeric[1:-1] - fine_vel[1:-1])) < 1e-3 * max(1.0, np.max(np.abs(fine_vel)))
    with pytest.raises(InvalidInput, match="multiple"):
        to_chunks(q, qd, DT, tick=0.0015)


def test_joint_trajectory_messages_parse_back_with_the_robots_names(run):
    robot, _, steps = run
    messages = [json.loads(json.dumps(m)) for m in joint_trajectory_stream(robot, steps[:5], DT)]
    assert messages[0]["joint_names"] == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                          "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    point = messages[3]["points"][0]
    assert point["positions"] == steps[3].q.tolist() and point["velocities"] == steps[3].qd.tolist()
    assert point["time_from_start"] == {"sec": 0, "nanosec": 2_000_000}


def test_joint_trajectory_of_a_locked_arm_names_every_joint():
    """A Panda with joint 3 locked: seven names, the locked joint at its value and at rest."""
    robot = feasplan.make_robot({"model": "panda", "lock": {"panda_joint3": 0.0}})
    q0 = robot.named_configurations["ready"]
    servo = Servo(robot, dt=DT)
    servo.reset(q0)
    step = servo.step(q0, np.zeros(6), np.array([0.02, 0, 0, 0, 0, 0]))
    (message,) = joint_trajectory_stream(robot, [step], DT)
    assert message["joint_names"] == [f"panda_joint{i}" for i in range(1, 8)]
    point = message["points"][0]
    assert point["positions"][2] == 0.0 and point["velocities"][2] == 0.0
    assert np.allclose(np.delete(point["positions"], 2), step.q)
