"""ServoBatch: N arms at once, the same as N servos."""

from __future__ import annotations

import numpy as np
import pytest

import feasplan
from feasplan.errors import InvalidInput
from feasplan.online import Servo, ServoBatch

DT = 0.002


def test_a_batch_is_its_servos():
    robot = feasplan.make_robot("ur5")
    q_s = robot.named_configurations["elbow"]
    d = feasplan.analyze(robot.centred_at(q_s), q_s).feasible_acceleration_direction
    starts = np.array([q_s, q_s + 0.1, q_s - np.array([0, 0.2, 0.4, 0, 0.1, 0])])  # one at the singularity
    twists = np.array([0.05 * d, [0.02, 0, 0, 0, 0, 0.1], -0.05 * d])
    batch = ServoBatch(robot, 3, dt=DT)
    batch.reset(starts)
    single = [Servo(robot, dt=DT) for _ in range(3)]
    for servo, q0 in zip(single, starts):
        servo.reset(q0)
    q, qd = starts.copy(), np.zeros((3, 6))
    q1, qd1 = starts.copy(), np.zeros((3, 6))
    for _ in range(40):
        out = batch.step(q, qd, twists)
        q, qd = out.q, out.qd
        for i, servo in enumerate(single):
            step = servo.step(q1[i], qd1[i], twists[i])
            q1[i], qd1[i] = step.q, step.qd
            assert out.status[i] == step.status.value
    assert out.q.shape == (3, 6) and out.status.shape == (3,)
    assert np.array_equal(q, q1) and np.array_equal(qd, qd1)
    assert out.status[0] == "ok" or out.status[0] == "decelerate"


def test_batch_inputs_are_checked():
    robot = feasplan.make_robot("planar2r")
    batch = ServoBatch(robot, 2)
    with pytest.raises(InvalidInput, match=r"q: expected a finite array of shape \(2, 2\)"):
        batch.step(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(InvalidInput, match="count"):
        ServoBatch(robot, 0)
