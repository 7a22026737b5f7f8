"""Jerk-limited timing (feasplan.planning.timing.jerk) against closed forms and a fine-grid NLP."""

from __future__ import annotations

import numpy as np
import pytest
from factories import planar2r
from solved_problems import RADIAL_JOINT_TRAVEL, rest_to_rest_time

from feasplan import make_robot, plan_approach, plan_exit
from feasplan.planning.stages.lift import path_grid
from feasplan.planning.timing.jerk import NodeTime, retime_jerk, transcribe
from feasplan.planning.timing.toppra import limit_ratios, retime_toppra
from feasplan.trajectory.bezier import BezierPath


def straight(dq) -> BezierPath:
    return BezierPath(np.vstack([np.zeros(len(dq)), dq]))


def test_straight_joint_line_is_exact_with_ruckig():
    """q(σ) = σ·Δq: the binding joint (q2, 2π/3 rad) sets the time, D/v + v/a + a/j."""
    dq = RADIAL_JOINT_TRAVEL
    v, a, j = np.full(2, 1.5), np.full(2, 10.0), np.full(2, 100.0)
    timing = retime_jerk(straight(dq), v, a, j, path_grid())
    assert timing.status == "ok" and timing.backend == "ruckig"
    assert timing.duration == pytest.approx(rest_to_rest_time(2 * np.pi / 3, 1.5, 10.0, 100.0), rel=1e-9)
    assert max(limit_ratios(straight(dq), timing.time_law, v, a, j, n=20_000).values()) <= 1 + 1e-3


def test_transcription_meets_the_closed_form():
    """The NLP itself (not the ruckig shortcut) on the straight line: within 0.2 % of the
    closed form, never below it (by more than the dense-check slack)."""
    dq = RADIAL_JOINT_TRAVEL
    v, a, j = np.full(2, 1.5), np.full(2, 10.0), np.full(2, 100.0)
    path = straight(dq)
    guess = retime_toppra(path, v, a, path_grid()).time_law
    law, _ = transcribe(path, v, a, j, guess, 60)
    optimum = rest_to_rest_time(2 * np.pi / 3, 1.5, 10.0, 100.0)
    assert law is not None and optimum * (1 - 1e-3) <= law.duration <= optimum * 1.002


def test_the_time_law_ends_exactly_at_rest():
    """σ(0) = 0 and σ(T) = 1 exactly, with σ̇ = σ̈ = 0 at both ends; C² at the nodes."""
    res = plan_exit(planar2r(), [0, 0], [1.2, 0.6], velocity=[2, 2], acceleration=[20, 20], jerk=[200, 200],
                    branch=1)
    assert res.status == "ok" and res.timing.backend == "ipopt"
    law = res.timing.time_law
    assert isinstance(law, NodeTime)
    np.testing.assert_array_equal(law.evaluate_many(np.array([0.0, law.duration])), [[0, 0, 0], [1, 0, 0]])
    nodes = law.t[1:-1]
    left, right = law.evaluate_many(nodes - 1e-12), law.evaluate_many(nodes + 1e-12)
    np.testing.assert_allclose(left, right, atol=1e-8)


@pytest.fixture(scope="module")
def line_2r():
    robot = planar2r()
    res = plan_exit(robot, [0, 0], [0.5, -0.8], velocity=[2, 2], acceleration=[20, 20], branch=-1)
    assert res.status == "ok"
    return res.joint_plan.path


def test_within_two_percent_of_a_fine_grid_optimum(line_2r):
    """On a curved joint path (the 2R line to (0.5, −0.8), branch −1, jerk 100) the planner's
    60-node timing is within 2 % of the same transcription on 400 nodes, and not below it."""
    v, a, j = np.full(2, 2.0), np.full(2, 20.0), np.full(2, 100.0)
    planned = retime_jerk(line_2r, v, a, j, path_grid())
    assert planned.status == "ok", planned.message
    fine, _ = transcribe(line_2r, v, a, j, retime_toppra(line_2r, v, a, path_grid()).time_law, 400)
    assert fine is not None
    assert fine.duration * (1 - 1e-3) <= planned.duration <= 1.02 * fine.duration
    assert max(limit_ratios(line_2r, fine, v, a, j, n=20_000).values()) <= 1 + 1e-3  # the reference is sound


def test_jerk_limited_approach_verifies():
    """The approach that used to miss q_s by 3e−4 (the time law ending short of σ = 1):
    2R l1 = 1, l2 = 0.6 into (0.7, 0) with jerk 200 arrives within 1e−6 rad, verified."""
    robot = make_robot("planar2r", l1=1.0, l2=0.6)
    res = plan_approach(robot, [0.7, 0.0], [0.464153781542, 1.823476581937], velocity=[2, 1.5],
                        acceleration=[20, 10], jerk=[200, 200])
    assert res.status == "ok", res.message
    assert res.verification.check("arrival").value < 1e-6


def test_jerk_limits_tighten_the_timing_monotonically():
    """A looser jerk limit is never slower, and with a huge one (a/j far below the node
    spacing) the timing approaches toppra's jerk-free optimum from above, within 3 %."""
    robot = planar2r()
    free = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=[2, 2], acceleration=[20, 20], branch=1).duration
    durations = [plan_exit(robot, [0, 0], [1.2, 0.6], velocity=[2, 2], acceleration=[20, 20], jerk=[J, J],
                           branch=1).duration for J in (100.0, 1e3, 1e5)]
    assert all(b <= a * 1.002 for a, b in zip(durations, durations[1:])), durations
    assert free * (1 - 1e-3) <= durations[-1] <= free * 1.03
