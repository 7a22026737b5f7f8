"""Stages 2 and 3 on their own: the lift and the timings, against independent checks."""

from __future__ import annotations

import numpy as np
import pytest
from factories import planar2r
from solved_problems import RADIAL_JOINT_TRAVEL, rest_to_rest_time

from feasplan import analyze
from feasplan.planning.stages.lift import lift_path, path_grid
from feasplan.planning.stages.path import plan_line
from feasplan.planning.timing.toppra import limit_ratios, retime_toppra
from feasplan.reasons import Reason
from feasplan.trajectory.bezier import BezierPath


def straight_joint_path(dq: np.ndarray) -> BezierPath:
    """q(σ) = σ·dq: a straight line in joint space, so the optimum is 1-D bang-bang."""
    return BezierPath(np.vstack([np.zeros_like(dq), dq]))


@pytest.mark.parametrize("v,a", [(1.5, 10.0), (2.0, 3.0)])
def test_toppra_meets_bang_bang(v, a):
    """On a straight joint path toppra's duration matches the analytic bang-bang (or
    triangular) profile of the binding joint, and the dense check stays within limits."""
    dq = RADIAL_JOINT_TRAVEL
    timing = retime_toppra(straight_joint_path(dq), np.full(2, v), np.full(2, a), path_grid())
    T = rest_to_rest_time(np.max(np.abs(dq)), v, a)
    assert timing.ok and timing.duration == pytest.approx(T, rel=2e-3)
    assert max(timing.ratios.values()) <= 1.001


def test_lift_branches_and_residual():
    """The lift reproduces ξ(σ) on each branch; the branches mirror each other (q → −q)."""
    robot = planar2r()
    s = analyze(robot, [0, 0])
    line = plan_line(s, np.array([1.0, 0.0]))
    up = lift_path(robot, line.path, s.q, 1)
    down = lift_path(robot, line.path, s.q, -1)
    assert up.ok and down.ok and up.residual < 1e-9
    np.testing.assert_allclose(up.q, -down.q, atol=1e-9)
    # smooth in σ: the derivative at the singular end is finite, w_σ(0) = z v_n
    q1 = up.path.evaluate(0.0)[1]
    assert np.all(np.isfinite(q1)) and abs(abs(q1 @ s.v_n) - np.linalg.norm(q1)) < 1e-6


def test_lift_reports_leaving_the_workspace():
    """A line that runs out of the reachable disc stops the lift with a reason."""
    robot = planar2r()
    s = analyze(robot, [0, 0])
    line = plan_line(s, np.array([0.0, 2.5]))
    assert line.ok
    lifted = lift_path(robot, line.path, s.q, 1)
    assert lifted.status == "infeasible"
    assert lifted.why.reason is Reason.LIFT_STOPS_AT_SINGULAR  # full reach: the stretched arm
    assert "the lift stops at σ = 0.85" in lifted.message
    # the line leaves the reachable disc (radius 2) at σ where ‖ξ(σ)‖ = 2
    sigma = float(lifted.why.details["sigma"])
    assert np.linalg.norm(line.path.evaluate(sigma)[0]) == pytest.approx(2.0, abs=2e-3)


def test_toppra_from_a_given_path_speed():
    """Starting at a given path speed ṡ(0) > 0 is honoured and shortens the motion."""
    path = straight_joint_path(np.array([1.0, 0.5]))
    v, a = np.full(2, 1.5), np.full(2, 10.0)
    rest = retime_toppra(path, v, a, path_grid())
    moving = retime_toppra(path, v, a, path_grid(), sd_start=1.0)
    assert rest.ok and moving.ok
    assert moving.time_law.evaluate(0.0)[1] == pytest.approx(1.0, rel=1e-6)
    assert moving.duration < rest.duration
    # closed form: the binding joint starts at 1 rad/s, accelerates to 1.5, cruises, brakes
    d, v0 = 1.0, 1.0
    T = (1.5 - v0) / 10 + 1.5 / 10 + (d - (1.5**2 - v0**2) / 20 - 1.5**2 / 20) / 1.5
    assert moving.duration == pytest.approx(T, rel=3e-3)


def test_jerk_limited_timing_checked_at_its_switches():
    """The jerk-limited 'ok' timings respect the joint jerk with the profile's exact σ⃛ on a
    50 000-sample check including both sides of every jerk switch, and a looser jerk limit
    is never slower (goal from the second review)."""
    from feasplan.planning import plan_exit

    robot = planar2r()
    durations = []
    for J in (30.0, 100.0, 1e3, 1e5):
        res = plan_exit(robot, [0, 0], [0.5, 0.3], velocity=[1.5, 1.5], acceleration=[10, 10],
                        jerk=[J, J], branch=1)
        assert res.ok, res.message
        r = limit_ratios(res.joint_plan.path, res.timing.time_law, np.full(2, 1.5), np.full(2, 10.0),
                         np.full(2, J), n=50_000)
        assert max(r.values()) <= 1 + 1e-3, (J, r)
        durations.append(res.duration)
    assert all(b <= a * 1.001 for a, b in zip(durations, durations[1:])), durations


def test_simulation_failing_in_the_first_step_is_reported():
    """A controller that returns NaN at once: success False with a message, no crash."""
    from feasplan.control import Controller
    from feasplan.simulation.simulator import simulate
    from feasplan.trajectory.reference import Trajectory
    from feasplan.trajectory.time_laws import TabulatedTime

    class Broken(Controller):
        name = "broken"

        def __call__(self, t, q, ref):
            return np.array([np.nan, 0.0]) if t > 0.0 else np.zeros(2)

    robot = planar2r()
    path = BezierPath(np.array([[2.0, 0.0], [1.5, 0.0]]))
    law = TabulatedTime(np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.25, 1.0]), np.array([0.0, 1.0, 2.0]))
    res = simulate(robot, Trajectory(path, law), Broken(robot), [0.0, 0.0])
    assert not res.success and "non-finite" in res.message


@pytest.mark.parametrize("length", [3e-3, 1e-4])
def test_toppra_on_a_short_path_in_the_rescaled_parameter(length, monkeypatch):
    """A path slower than TOPPRA_MIN_PATH_SPEED is timed in u = c·σ; the time law, mapped
    back to σ, is the bang-bang optimum (triangular here) and the same as toppra in σ."""
    from feasplan.planning.timing import toppra as retime

    path = BezierPath(np.array([[0.0, 0.0], [0.5 * length, 0.5 * length + 1e-3 * length], [length, 0.7 * length]]))
    v, a = np.full(2, 2.0), np.full(2, 10.0)
    scaled = retime_toppra(path, v, a, path_grid())
    monkeypatch.setattr(retime, "TOPPRA_MIN_PATH_SPEED", 0.0)
    plain = retime_toppra(path, v, a, path_grid())
    assert scaled.ok and plain.ok
    assert scaled.duration == pytest.approx(2 * np.sqrt(length / 10), rel=3e-3)
    assert scaled.duration == pytest.approx(plain.duration, rel=1e-3)
    s, sd, _ = scaled.time_law.evaluate(scaled.duration)
    assert s == pytest.approx(1.0) and abs(sd) < 1e-9
    assert max(scaled.ratios.values()) <= 1.001


def test_an_approach_from_next_to_a_self_motion():
    """2R folded, the start 4 mrad from q_s: the line meets the self-motion 1.8 mrad from q_s;
    the lifted line is a few mrad long (toppra in σ called it 'not controllable')."""
    from feasplan import make_robot, plan_approach

    res = plan_approach(make_robot("planar2r"), "folded", [0.00377191, 3.13762951], velocity=[2, 2])
    assert res.status == "ok", res.message
    assert [p["kind"] for p in res.phases] == ["approach", "self_motion"]
    assert res.verification.check("arrival").value < 1e-6
