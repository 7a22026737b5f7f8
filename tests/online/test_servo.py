"""The online servo: exact through σ_n = 0, infeasible parts reported, limits held every cycle.

Every figure is checked against an independent computation: the robot's own FK against the
servo's integrated reference, the offline plan of the same exit, the Python law against the
compiled cycle, numpy differences of the returned states against the limits.
"""

from __future__ import annotations

import numpy as np
import pytest

import feasplan
from feasplan.errors import InvalidInput
from feasplan.online import Servo, ServoStatus

DT = 0.002
SPEED = 0.05  # [m/s] along sign(a)·u_n


@pytest.fixture(scope="module")
def ur5():
    robot = feasplan.make_robot("ur5")
    q_s = robot.named_configurations["elbow"]
    analysis = feasplan.analyze(robot.centred_at(q_s), q_s)
    return robot, q_s, analysis


def drive(servo: Servo, q0: np.ndarray, twist, cycles: int):
    """Run ``cycles`` cycles from rest at ``q0`` with a constant (or per-cycle) twist; the states
    fed back are the servo's own."""
    servo.reset(q0)
    q, qd = np.asarray(q0, float).copy(), np.zeros(q0.size)
    steps = []
    for k in range(cycles):
        command = twist(k) if callable(twist) else twist
        step = servo.step(q, qd, command)
        steps.append(step)
        q, qd = step.q, step.qd
    return steps


def test_exit_along_the_lost_direction_is_followed_exactly(ur5):
    """The issue's figure: 0.05 m/s along sign(a)·u_n for 1 s from the stretched UR5."""
    robot, q_s, s = ur5
    limits = robot.limits.replace(acceleration=np.full(6, 30.0))
    servo = Servo(robot, limits, dt=DT)
    direction = s.feasible_acceleration_direction
    steps = drive(servo, q_s, SPEED * direction, 500)
    assert steps[0].status is ServoStatus.EXACT_EXIT and steps[0].limit_form
    assert steps[-1].status is ServoStatus.OK and steps[-1].scale == 1.0
    assert all(step.within_limits for step in steps)
    chart = servo.robot
    moved = chart.fk(steps[-1].q) - chart.fk(q_s)
    assert moved @ direction >= 0.9 * SPEED * 1.0
    assert np.linalg.norm(moved - (moved @ direction) * direction) < 1e-9  # on the line
    # own FK against the integrated command, every cycle
    errors = [np.linalg.norm(chart.fk(step.q) - step.x_ref) for step in steps]
    assert max(errors) <= 1e-4 and max(errors) < 1e-8
    # the reference is the integral of the followed twist (trapezoid of a piecewise-linear velocity)
    xd = np.array([np.zeros(6)] + [step.xd_ref for step in steps])
    assert np.allclose(steps[-1].x_ref - chart.fk(q_s), DT * (xd[1:] + xd[:-1]).sum(axis=0) / 2, atol=1e-12)
    # the limits, from the returned states themselves
    qd = np.array([np.zeros(6)] + [step.qd for step in steps])
    assert np.all(np.abs(qd) <= limits.velocity * (1 + 1e-9))
    assert np.all(np.abs(np.diff(qd, axis=0)) / DT <= limits.acceleration * (1 + 2e-3))


def test_the_hold_rule_costs_what_its_closed_form_says(ur5):
    """At 15 rad/s² the ramp out of the singularity is bounded by the hold rule: with the kernel
    speed ``z`` limited to ``ż ≤ α/2`` (holding needs ``z²/ζ ≤ α``), ``ẏ_n = aζz = aα²t³/8``
    reaches the command at ``t1 = (8c/(aα²))^(1/3)`` and the tool has moved ``c(1 − 3t1/4)``."""
    robot, q_s, s = ur5
    servo = Servo(robot, dt=DT)  # the model's 15 rad/s²
    steps = drive(servo, q_s, SPEED * s.feasible_acceleration_direction, 500)
    assert all(step.within_limits for step in steps)
    alpha = 15.0 / float(np.max(np.abs(s.v_n)))  # the kernel speed's acceleration limit
    t1 = (8 * SPEED / (abs(s.a[0]) * alpha**2)) ** (1 / 3)
    moved = (servo.robot.fk(steps[-1].q) - servo.robot.fk(q_s)) @ s.feasible_acceleration_direction
    assert moved == pytest.approx(SPEED * (1 - 0.75 * t1), rel=0.02)


def test_the_infeasible_side_is_reported_not_followed(ur5):
    robot, q_s, s = ur5
    servo = Servo(robot, dt=DT)
    command = -SPEED * s.feasible_acceleration_direction
    steps = drive(servo, q_s, command, 50)
    for step in steps:
        assert step.status is ServoStatus.INFEASIBLE_DIRECTION
        assert step.reason == "from_rest_wrong_side"
        assert np.allclose(step.dropped, command, atol=1e-12) and np.allclose(step.twist, 0, atol=1e-12)
        assert np.array_equal(step.q, q_s) and not np.any(step.qd)
    assert "sign(a)" in steps[0].why.message


def test_a_line_tangent_to_the_boundary_is_refused_but_an_inward_one_is_followed(ur5):
    """At the stretched elbow every straight line in Im J0 leaves the workspace at second order
    (``ÿ_n = 0`` is on the wrong side of ``ÿ*``): the whole command is dropped. With an inward
    part along ``sign(a)·u_n`` the same line is feasible and followed exactly."""
    robot, q_s, s = ur5
    tangent = 0.02 * s.U[:, 0]
    assert not s.check(s.U[:, 0], np.zeros(6)).feasible  # the analysis' own verdict on that line
    refused = drive(Servo(robot, dt=DT), q_s, tangent, 3)
    assert all(step.status is ServoStatus.INFEASIBLE_DIRECTION for step in refused)
    assert refused[0].reason == "wrong_side_of_bound" and np.allclose(refused[0].dropped, tangent, atol=1e-15)
    command = tangent + SPEED * s.feasible_acceleration_direction
    servo = Servo(robot, dt=DT)
    followed = drive(servo, q_s, command, 200)
    assert followed[0].status is ServoStatus.EXACT_EXIT and all(step.within_limits for step in followed)
    moved = servo.robot.fk(followed[-1].q) - servo.robot.fk(q_s)
    assert moved @ s.U[:, 0] > 1e-3 and moved @ s.feasible_acceleration_direction > 1e-3
    unit = command / np.linalg.norm(command)
    assert np.linalg.norm(moved - (moved @ unit) * unit) < 1e-9  # on the commanded line


def test_the_servo_reproduces_the_offline_plan_of_the_same_exit(ur5):
    """Commanded with the plan's own twist (the twist at the end of each cycle), the servo's tool
    follows the plan's to 1e−6 m; the joints agree to 1e−4 rad (the servo's reference velocity
    is piecewise linear: near σ_n = 0 the joints see a task difference of ~1e−10 as its root)."""
    robot, q_s, s = ur5
    chart = robot.centred_at(q_s)
    plan = feasplan.plan_exit(chart, q_s, s.x + 0.02 * s.feasible_acceleration_direction, path="line",
                              velocity=np.full(6, np.pi), acceleration=np.full(6, 15.0))
    assert plan.status == "ok"
    samples = plan.sample(1 / DT)
    # looser limits than the plan's: the command is the plan's, never scaled
    servo = Servo(robot, robot.limits.replace(velocity=np.full(6, 2 * np.pi), acceleration=np.full(6, 200.0)),
                  dt=DT, branch=plan.branch)
    steps = drive(servo, q_s, lambda k: samples.xd[k + 1], samples.t.size - 1)
    assert all(step.scale == 1.0 for step in steps)
    x = np.array([servo.robot.fk(step.q) for step in steps])
    assert np.max(np.linalg.norm(x - samples.x[1:], axis=1)) <= 1e-6
    assert np.max(np.linalg.norm(np.array([step.q for step in steps]) - samples.q[1:], axis=1)) <= 1e-4


@pytest.mark.parametrize("mode", ["vm", "native"])
def test_compiled_cycles_match_the_python_law(ur5, mode):
    """A run that leaves the singularity and decelerates, then turns: the compiled cycles and
    the Python law (the oracle) give the same states."""
    robot, q_s, s = ur5
    d = s.feasible_acceleration_direction
    twist = lambda k: 0.08 * d if k < 120 else 0.05 * s.U[:, 1] + 0.2 * s.U[:, 4]  # noqa: E731
    runs = {m: drive(Servo(robot, dt=DT, compiled=m), q_s, twist, 200) for m in (mode, "python")}
    for a, b in zip(runs[mode], runs["python"]):
        assert a.status is b.status
        assert np.allclose(a.q, b.q, atol=1e-10, rtol=0) and np.allclose(a.qd, b.qd, atol=1e-8, rtol=0)


def test_jerk_limits_hold_every_cycle(ur5):
    robot, q_s, s = ur5
    limits = robot.limits.replace(acceleration=np.full(6, 30.0), jerk=np.full(6, 3000.0))
    steps = drive(Servo(robot, limits, dt=DT), q_s, SPEED * s.feasible_acceleration_direction, 300)
    assert all(step.within_limits for step in steps)
    qdd = np.array([step.qdd for step in steps])
    assert np.all(np.abs(np.diff(qdd, axis=0)) / DT <= limits.jerk * (1 + 2e-3))
    assert np.all(np.abs(qdd) <= limits.acceleration * (1 + 2e-3))
    assert steps[-1].status is ServoStatus.OK


def test_a_position_limit_brakes_the_joint_before_it(ur5):
    """A joint driven towards its position limit stops before it, braking at most ``a``."""
    robot, q_s, _ = ur5
    q0 = q_s + np.array([0.2, 0.1, -0.5, 0.1, 0.2, 0.3])
    upper = np.full(6, 2 * np.pi)
    upper[0] = q0[0] + 0.05
    limits = robot.limits.replace(position_upper=upper)
    servo = Servo(robot, limits, dt=DT)
    chart = robot.centred_at(q0)
    twist = chart.jacobian(q0) @ np.array([1.0, 0, 0, 0, 0, 0])  # the tool's motion of joint 1 alone
    steps = drive(servo, q0, twist, 400)
    q1 = np.array([step.q[0] for step in steps])
    assert q1.max() <= upper[0] + 1e-8  # within rounding of POSITION_TOLERANCE (1e−9)
    assert steps[-1].status in (ServoStatus.HALT, ServoStatus.DECELERATE) and abs(steps[-1].qd[0]) < 1e-6
    # every cycle of the approach keeps the limits; at the limit itself the feedback creeps by ~1e−10
    # rad/s towards a reference 1e−9 past it, which the stopping rule reports as not within limits
    assert all(step.within_limits for step in steps if np.max(np.abs(step.qd)) > 1e-6)
    assert np.max(np.abs(np.diff([s.qd for s in steps], axis=0))) / DT <= 15.0 * (1 + 2e-3)


def test_base_frame_twists_are_the_tip_velocity(ur5):
    """``frame="base"``: the tip's geometric twist (linear and angular velocity, base frame)
    equals the command once it is reached."""
    robot, q_s, _ = ur5
    q0 = q_s + np.array([0.1, 0.2, -0.6, 0.3, 0.2, 0.1])
    command = np.array([0.02, -0.01, 0.03, 0.1, -0.2, 0.15])
    steps = drive(Servo(robot, dt=DT, frame="base"), q0, command, 100)
    assert steps[-1].status is ServoStatus.OK
    twist = robot.geometric_jacobian(steps[-1].q) @ steps[-1].qd
    assert np.allclose(twist, command, atol=1e-8)


def test_step_to_pose_arrives(ur5):
    robot, q_s, _ = ur5
    q0 = q_s + np.array([0.1, 0.2, -0.6, 0.3, 0.2, 0.1])
    chart = robot.centred_at(q0)
    goal_q = q0 + np.array([0.05, -0.05, 0.1, 0.0, 0.05, -0.05])
    p, R = robot.tip_pose(goal_q)
    servo = Servo(robot, dt=DT)
    servo.reset(q0)
    q, qd = q0.copy(), np.zeros(6)
    for _ in range(1500):
        step = servo.step_to_pose(q, qd, (p, R), speed=0.2)
        q, qd = step.q, step.qd
    assert np.linalg.norm(chart.fk(q) - chart.fk(goal_q)) < 1e-6
    assert np.linalg.norm(qd) < 1e-4


def test_rank_three_home_follows_down_and_refuses_along_x():
    """The UR5's upright home (rank 3): down is followed on the vector form's branch; along base
    x is refused by the certificate the offline planner gives for the same line."""
    robot = feasplan.make_robot("ur5")
    home = np.array([0, -np.pi / 2, 0, -np.pi / 2, 0, 0])
    limits = robot.limits.replace(velocity=np.full(6, 3.0), acceleration=np.full(6, 20.0))
    down = drive(Servo(robot, limits, dt=DT), home, np.array([0, 0, -0.05, 0, 0, 0]), 40)
    assert down[0].status is ServoStatus.EXACT_EXIT
    assert all(step.within_limits and step.task_error < 1e-9 for step in down)
    moved = robot.centred_at(home).fk(down[-1].q) - robot.centred_at(home).fk(home)
    assert moved[2] < -1e-4 and np.linalg.norm(moved[[0, 1, 3, 4, 5]]) < 1e-9
    along_x = drive(Servo(robot, limits, dt=DT), home, np.array([0.05, 0, 0, 0, 0, 0]), 3)
    assert {step.status for step in along_x} == {ServoStatus.INFEASIBLE_DIRECTION}
    assert along_x[0].reason == "lost_track_certificate" and np.array_equal(along_x[-1].q, home)


def test_puma_wrist_refuses_the_lost_axis_from_rest_without_its_self_motion():
    """a = 0 at the PUMA's wrist (Proposition 3.2): no rotation about the lost axis from rest."""
    robot = feasplan.make_robot("puma560")
    q_w = robot.named_configurations["wrist"]
    s = feasplan.analyze(robot.centred_at(q_w), q_w)
    steps = drive(Servo(robot, dt=DT, self_motion=False), q_w, 0.3 * s.u_n, 3)
    assert all(step.status is ServoStatus.INFEASIBLE_DIRECTION for step in steps)
    assert steps[0].reason == "a_zero_from_rest"


def test_puma_wrist_turns_along_its_self_motion_then_rotates_about_the_lost_axis():
    """With its self-motion the servo turns joints 4 and 6 against each other at fixed pose
    (docs/method.md §7: Δq4 = −Δq6 = π/2 brings n into Im J), within the limits, then follows the
    rotation about the axis that was lost, exactly on its line."""
    robot = feasplan.make_robot("puma560")
    q_w = robot.named_configurations["wrist"]
    s = feasplan.analyze(robot.centred_at(q_w), q_w)
    servo = Servo(robot, dt=DT)
    steps = drive(servo, q_w, 0.3 * s.u_n, 900)
    turning = [step for step in steps if step.status is ServoStatus.SELF_MOTION]
    assert steps[0].status is ServoStatus.SELF_MOTION and steps[0].reason == "a_zero_from_rest"
    assert all(step.within_limits and step.task_error < 1e-8 for step in turning)  # the pose is held
    end = steps[len(turning) - 1]
    assert not np.any(end.qd)  # at rest where the self-motion ends
    turn = end.q - q_w
    assert abs(abs(turn[3]) - np.pi / 2) < 1e-6 and abs(turn[3] + turn[5]) < 1e-6
    assert np.allclose(turn[[0, 1, 2, 4]], 0, atol=1e-9)
    after = steps[len(turning)]
    assert after.status is ServoStatus.EXACT_EXIT and all(step.within_limits for step in steps)
    moved = servo.robot.fk(steps[-1].q) - servo.robot.fk(q_w)
    assert moved @ s.u_n > 0.05 and np.linalg.norm(moved - (moved @ s.u_n) * s.u_n) < 1e-9


@pytest.mark.parametrize("kwargs, field", [
    ({"dt": 0.0}, "dt"), ({"dt": 1.0}, "dt"), ({"frame": "tool"}, "frame"), ({"gain": -1.0}, "gain"),
    ({"branch": 2}, "branch"), ({"substeps": 0}, "substeps"), ({"compiled": "jit"}, "compiled"),
])
def test_bad_settings_name_the_field(kwargs, field):
    robot = feasplan.make_robot("planar2r")
    with pytest.raises(InvalidInput, match=f"^{field}: .*allowed"):
        Servo(robot, **kwargs)


def test_bad_inputs_name_the_field():
    robot = feasplan.make_robot("planar2r")
    servo = Servo(robot)
    with pytest.raises(InvalidInput, match="twist"):
        servo.step([0.1, 0.2], [0, 0], [1.0, 2.0, 3.0])
    with pytest.raises(InvalidInput, match="q"):
        servo.step([0.1, float("nan")], [0, 0], [0.0, 0.0])
    with pytest.raises(InvalidInput, match="joint_velocity"):
        Servo(robot, robot.limits.replace(velocity=None))


def test_measured_states_with_encoder_noise(ur5):
    """Fed back with 1e−6 rad of noise on q and 1e−5 rad/s on q̇ each cycle (a measured state),
    the servo still leaves σ_n = 0 along the command and its feedback keeps the tool within
    1e−4 of the reference."""
    robot, q_s, s = ur5
    d = s.feasible_acceleration_direction
    servo = Servo(robot, robot.limits.replace(acceleration=np.full(6, 30.0)), dt=DT)
    servo.reset(q_s)
    rng = np.random.default_rng(1)
    q, qd, errors = q_s.copy(), np.zeros(6), []
    for _ in range(500):
        step = servo.step(q, qd, SPEED * d)
        assert step.within_limits
        q = step.q + rng.normal(scale=1e-6, size=6)
        qd = step.qd + rng.normal(scale=1e-5, size=6)
        errors.append(np.linalg.norm(servo.robot.fk(q) - step.x_ref))
    assert max(errors) < 1e-4
    assert (servo.robot.fk(q) - servo.robot.fk(q_s)) @ d > 0.9 * SPEED


def test_two_servos_of_one_chart_in_two_threads_are_independent(ur5):
    """Two servos at the same start share the compiled cycle, not its buffers: run in two threads
    at once, each gives what it gives alone."""
    robot, q_s, s = ur5
    q0 = q_s + np.array([0.1, 0.2, -0.6, 0.3, 0.2, 0.1])
    twists = (np.array([0.02, 0, 0, 0, 0, 0.1]), np.array([0, -0.03, 0.01, 0, 0.2, 0]))
    alone, together = _alone_and_in_two_threads(robot, q0, twists, 300)
    for i in (0, 1):
        assert np.array_equal(together[i], alone[i])


def test_two_servos_near_the_set_in_two_threads_are_independent(ur5):
    """The same through σ_n = 0, where the Python law runs (the robot's own FastCall buffers are
    per thread)."""
    robot, q_s, s = ur5
    d = s.feasible_acceleration_direction
    twists = (SPEED * d, 0.5 * SPEED * d + 0.01 * s.U[:, 0])
    alone, together = _alone_and_in_two_threads(robot, q_s, twists, 60)
    for i in (0, 1):
        assert np.array_equal(together[i], alone[i])


def _alone_and_in_two_threads(robot, q0: np.ndarray, twists, cycles: int) -> tuple[list, dict]:
    """The last ``q`` of a servo driven by each twist alone, and of the two run at once in two
    threads switching every microsecond (so that a shared buffer would be overwritten between
    a call and the read of its result)."""
    import sys
    import threading

    alone = [drive(Servo(robot, dt=DT), q0, twist, cycles)[-1].q for twist in twists]
    together: dict[int, np.ndarray] = {}

    def run(i: int) -> None:
        together[i] = drive(Servo(robot, dt=DT), q0, twists[i], cycles)[-1].q

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=run, args=(i,)) for i in (0, 1)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(interval)
    return alone, together
