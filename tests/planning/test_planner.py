"""The planner end to end on the planar 2R, against independent time-optimal references."""

from __future__ import annotations

import re

import numpy as np
import pytest
from factories import planar2r
from scipy.integrate import quad
from solved_problems import radial_2r_exit

from feasplan import NotSingular, plan
from feasplan.planning import plan_approach, plan_exit
from feasplan.planning.stages.lift import path_grid
from feasplan.planning.timing.toppra import limit_ratios, retime_toppra
from feasplan.reasons import Reason
from feasplan.trajectory.paths import SplinePath

V = np.array([1.5, 1.5])
A = np.array([10.0, 10.0])


@pytest.fixture(scope="module")
def robot():
    return planar2r()


def ik_2r(x: np.ndarray, elbow: int, l1: float = 1.0, l2: float = 1.0) -> np.ndarray:
    """Closed-form inverse kinematics of the planar 2R (independent of feasplan)."""
    c2 = np.clip((x @ x - l1**2 - l2**2) / (2 * l1 * l2), -1, 1)
    q2 = elbow * np.arccos(c2)
    q1 = np.arctan2(x[1], x[0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.array([q1, q2])


def velocity_only_optimum(x0: np.ndarray, xg: np.ndarray, elbow: int, vmax: np.ndarray) -> float:
    """Time-optimal duration along the line under |q̇| ≤ vmax only: ∫ max_i |dq_i/ds|/v_i ds.

    Substituting s = u² removes the 1/√s singularity of dq/ds at the singular end.
    """
    d = xg - x0

    def integrand(u):
        h = 1e-7
        qa, qb = ik_2r(x0 + (u + h) ** 2 * d, elbow), ik_2r(x0 + max(u - h, 0) ** 2 * d, elbow)
        dq_du = (qa - qb) / ((u + h) - max(u - h, 0))
        return float(np.max(np.abs(dq_du) / vmax))

    return quad(integrand, 0, 1, limit=200, epsabs=1e-10)[0]


def test_radial_exit_matches_bang_bang():
    """(0,0) → (1,0) under |q̇| ≤ 1.5, |q̈| ≤ 10: T* = (2π/3)/1.5 + 1.5/10 (docs/method.md §6)."""
    for branch in (1, -1):
        solved = radial_2r_exit(branch)
        res = plan(solved.request)
        assert res.ok, res.message
        assert res.path_plan.solver == "osqp"
        assert abs(res.duration / solved.answer["duration"] - 1) < 0.02
        np.testing.assert_allclose(res.joint_plan.q[-1], solved.answer["q_end"], atol=1e-8)
        assert res.verification.simulation.max_task_error < 1e-9


@pytest.mark.parametrize("goal", [[1.2, 0.6], [0.3, -1.1], [1.6, 0.2], [-0.4, 0.9]])
def test_line_exits_all_over_the_workspace(robot, goal):
    """Both branches verified; with tiny acceleration effort the duration matches the
    velocity-only optimum computed independently by quadrature."""
    goal = np.array(goal)
    for branch in (1, -1):
        res = plan_exit(robot, [0, 0], goal, velocity=V, acceleration=[1e4, 1e4], branch=branch)
        assert res.ok, res.message
        ref = velocity_only_optimum(np.array([2.0, 0]), goal, branch, V)
        assert abs(res.duration / ref - 1) < 0.02, (res.duration, ref)
        ver = res.verification
        assert ver.simulation.max_task_error < 1e-6 * np.linalg.norm(goal - [2, 0])
        assert ver.simulation.max_velocity_ratio <= 1.001


def test_exit_default_branch_is_the_shorter(robot):
    """Without a branch the planner tries both and keeps the shorter verified plan."""
    res = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=V, acceleration=A)
    durations = {b: plan_exit(robot, [0, 0], [1.2, 0.6], velocity=V, acceleration=A, branch=b).duration
                 for b in (1, -1)}
    assert res.ok and res.duration == pytest.approx(min(durations.values()))


def test_waypoints_exit(robot):
    """A path through a waypoint (osqp QP, ξ'(0) = 0 with the u_n margin) is verified."""
    res = plan_exit(robot, [0, 0], [1.0, 1.0], path={"waypoints": [[1.5, 0.5]]}, velocity=V,
                    acceleration=A, branch=1)
    assert res.ok, res.message
    p = res.path_plan
    assert p.solver == "osqp" and np.allclose(p.start_velocity, 0)
    assert np.sign(p.start_acceleration_n) == np.sign(res.analysis.a[0])  # the feasible side
    xs = p.path.evaluate_many(np.linspace(0, 1, 2001))[0]
    assert np.min(np.linalg.norm(xs - [1.5, 0.5], axis=1)) < 1e-9  # passes through the waypoint


def test_free_exit_uses_ipopt(robot):
    """A free path is optimised in joint space by ipopt and reaches the goal exactly."""
    res = plan_exit(robot, [0, 0], [1.2, 0.6], path="free", velocity=V, acceleration=A, branch=1)
    assert res.ok, res.message
    assert res.path_plan.solver == "ipopt"
    np.testing.assert_allclose(robot.fk(res.joint_plan.q[-1]), [1.2, 0.6], atol=1e-9)
    # not slower than the line (it may bend to share the work between joints)
    line = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=V, acceleration=A, branch=1)
    assert res.duration <= line.duration * 1.02


@pytest.mark.parametrize("q_start", [[0.4, 1.2], [-0.5, -0.9], [1.0, 2.0]])
def test_approach_arrives_exactly(robot, q_start):
    """From regular starts into full extension: q(T) = q_s within 1e−6, limits respected."""
    res = plan_approach(robot, [0, 0], q_start, velocity=V, acceleration=A)
    assert res.ok, res.message
    sim = res.verification.simulation
    assert np.linalg.norm(sim.q[-1]) < 1e-6
    np.testing.assert_allclose(sim.q[0], q_start, atol=1e-12)
    assert sim.max_velocity_ratio <= 1.001
    assert np.all(np.isfinite(sim.qd)) and np.abs(sim.qd[-1]).max() < 1e-6  # arrives at rest


def test_free_approach_is_a_qp(robot):
    """A free approach has both ends fixed: osqp solves it; it arrives on the chosen branch."""
    res = plan_approach(robot, [0, 0], [0.4, 1.2], path="free", velocity=V, acceleration=A, branch=1)
    assert res.ok and res.path_plan.solver == "osqp"


@pytest.mark.parametrize("kwargs,words", [
    (dict(goal=[2.5, 0.0]), ["sign(a)·u_n", "[-1, 0]"]),                 # outward from full reach
    (dict(goal=[0.0, 2.5]), ["workspace"]),                              # out of reach along the line
    (dict(goal=[0.0, 3.0], path="free"), ["out of reach"]),
    (dict(goal=[2.0, 0.5]), ["not in Im J", "wrong side"]),              # tangent line, leaves the disc
])
def test_infeasible_requests_are_explained(robot, kwargs, words):
    """Requests that cannot be met are 'infeasible' with the reason in the paper's terms."""
    res = plan_exit(robot, [0, 0], velocity=V, acceleration=A, **kwargs)
    assert res.status == "infeasible", res.message
    assert any(w in res.message for w in words), res.message
    assert res.trajectory is None or not res.ok


def test_a_zero_exit_goes_through_the_self_motion():
    """Equal links folded (q2 = π): a = 0 (Proposition 3.2) forbids leaving along u_n from
    rest, so the plan turns q1 first with the tip fixed (tests/test_self_motion.py)."""
    robot = planar2r(1.0, 1.0)
    res = plan_exit(robot, [0.0, np.pi], [0.3, 0.0], velocity=V, acceleration=A)
    assert res.status == "ok", res.message
    assert [p["kind"] for p in res.phases] == ["self_motion", "exit"]


def test_regular_q_singular_is_refused_where_it_must_be_singular(robot):
    """A track starts and an approach ends at the singular configuration: a regular one is
    refused there (an exit may start anywhere, tests/test_start_state.py)."""
    with pytest.raises(NotSingular, match="σ_min"):
        plan_approach(robot, [0.2, 1.0], [0.5, 1.5], velocity=V)


def test_jerk_limited_timing(robot):
    """With jerk limits the timing keeps every joint within v, a and j (dense check) and is
    within 1 % of the closed-form jerk-limited optimum of the radial exit, whose joint path
    is the straight line q1 = −q2/2 (q2 binds): D/v + v/a + a/j (docs/method.md §6)."""
    J = np.array([100.0, 100.0])
    solved = radial_2r_exit(1, jerk=True)
    res = plan(solved.request)
    assert res.ok and res.timing.backend == "ipopt"
    r = limit_ratios(res.joint_plan.path, res.timing.time_law, V, A, J, n=6000)
    assert max(r.values()) <= 1.0 + 1e-3
    optimum = solved.answer["duration"]
    assert optimum * (1 - 1e-3) <= res.duration <= optimum * 1.01


def test_closed_loop_verification_with_initial_error(robot):
    """Closed loop removes an initial joint error of 1e−3 along the planned exit."""
    res = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=V, acceleration=A, branch=1,
                    controller="closed_loop", gains={"k": [10, 10], "c": 50, "T": 0.2},
                    initial_error=[0, 1e-3])
    assert res.ok, res.message
    assert res.verification.simulation.final_task_error < 1e-6


class ArcLengthRadialPath(SplinePath):
    """The radial exit by Cartesian arc length s, exact: q2 = 2 acos(1 − s/2), q1 = −q2/2.

    ``q'(s) ~ 1/√s`` is unbounded at the singular end; evaluated there it is clipped at 1e8.
    """

    def __init__(self):
        self.s_start, self.s_end, self._dim = 0.0, 1.0, 2

    def evaluate_many(self, s):
        s = np.clip(np.ravel(s), 0, 1)
        c = 1 - s / 2
        q2 = 2 * np.arccos(c)
        r = np.sqrt(np.maximum(1 - c**2, 1e-16))
        d2 = np.minimum(1 / r, 1e8)
        dd2 = np.minimum(-c / (2 * r**3), 1e8) * -1
        q = np.c_[-q2 / 2, q2]
        return q, np.c_[-d2 / 2, d2], np.c_[-dd2 / 2, dd2]

    def evaluate(self, s):
        return tuple(a[0] for a in self.evaluate_many(np.array([s])))


def test_arc_length_trap(robot):
    """Parameterised by Cartesian arc length, q'(s) is unbounded at the singular end: toppra
    fails or is far slower on the exact path, and a spline through arc-length IK samples
    leaves the Cartesian line. The planner's parameter (y_n ~ σ²) gives the optimum, exactly."""
    planned = plan_exit(robot, [0, 0], [1.0, 0.0], velocity=V, acceleration=A, branch=1)
    assert planned.ok and planned.verification.simulation.max_task_error < 1e-9
    exact = retime_toppra(ArcLengthRadialPath(), V, A, path_grid())
    assert (not exact.ok) or exact.duration > 1.3 * planned.duration
    # a non-radial line, IK at evenly spaced arc lengths (as for a Cartesian path), splined
    x0, xg = np.array([2.0, 0.0]), np.array([1.2, 0.6])
    s = np.linspace(0, 1, 200)
    sampled = SplinePath(s, np.array([ik_2r(x0 + si * (xg - x0), 1) for si in s]), k=3)
    x = robot.fk_many(sampled.evaluate_many(np.linspace(0, 1, 20001))[0])
    normal = np.array([0.6, 0.8])  # unit normal of the line
    assert np.max(np.abs((x - x0) @ normal)) > 1e-4  # the motion leaves the Cartesian line
    line = plan_exit(robot, [0, 0], xg, velocity=V, acceleration=A, branch=1)
    xs = line.verification.simulation.x
    assert np.max(np.abs((xs - x0) @ normal)) < 1e-9


def test_ur5_elbow_exit_and_wrist_exit():
    """6-DOF: the UR5 elbow exit is planned and verified; at its wrist (a = 0) the exit along
    u_n goes through the self-motion first."""
    from feasplan import analyze, make_robot

    robot = make_robot("ur5")
    q = robot.named_configurations["elbow"]
    s = analyze(robot.centred_at(q), q)
    goal = s.x + 0.1 * s.feasible_acceleration_direction + 0.05 * s.U[:, 0]
    res = plan_exit(robot, q, goal, velocity=np.full(6, np.pi), acceleration=np.full(6, 15.0), branch=1)
    assert res.ok, res.message
    assert res.verification.simulation.max_task_error < 1e-9
    qw = robot.named_configurations["wrist"]
    sw = analyze(robot.centred_at(qw), qw)
    wrist = plan_exit(robot, qw, sw.x + 0.2 * sw.u_n, velocity=np.full(6, np.pi))
    assert wrist.status == "ok", wrist.message
    assert wrist.phases[0]["kind"] == "self_motion"
    assert wrist.phases[0]["joints"] == ["shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_3_joint"]


@pytest.mark.parametrize("branch", [1, -1])
def test_free_exit_stays_on_its_branch(robot, branch):
    """A free exit never re-crosses the singularity to reach the other elbow: the signed σ_n
    keeps the sign of its branch along the verified motion."""
    res = plan_exit(robot, [0, 0], [-1.006, 0.472], path="free", velocity=V, acceleration=A,
                    branch=branch)
    assert res.status == "ok", res.message
    sig = res.verification.simulation.sigma_n
    want = branch * np.sign(res.analysis.a[0])
    assert np.all(np.sign(sig[1:]) == want)
    assert np.sign(res.joint_plan.q[-1][1]) == np.sign(res.joint_plan.q[1][1])


def test_nearly_tangent_line_is_planned():
    """A line with a tiny component along u_n (folded unequal links) is still feasible."""
    robot = planar2r(1.0, 0.6)
    for goal in ([0.401, 0.5], [0.400001, 0.5], [0.4, 0.5]):
        res = plan_exit(robot, [0, np.pi], goal, velocity=[2, 2], acceleration=[20, 20])
        assert res.ok, (goal, res.message)


def test_jerk_limit_monotone(robot):
    """A looser jerk limit never makes the timing slower (or fail)."""
    durations = [plan_exit(robot, [0, 0], [1.0, 0.0], velocity=V, acceleration=A, jerk=[j, j],
                           branch=1).duration for j in (100.0, 1e3, 1e4, 1e6)]
    assert all(np.isfinite(durations))
    assert all(b <= a * 1.001 for a, b in zip(durations, durations[1:]))


def test_far_goal_and_slow_track(robot):
    """Absurd goals are out of reach (no overflow); a very slow motion is not 'on the bound'."""
    res = plan_exit(robot, [0, 0], [1e300, 0.0], velocity=V)
    assert res.status == "infeasible" and "out of reach" in res.message
    from feasplan import analyze
    assert analyze(robot, [0, 0]).check([0, 0], [-2e-9, 0]).feasible


def test_joint_reference_is_checked_near_another_singularity():
    """elbow3 line exit ending near another singularity: the exported joint reference is
    checked against the simulated motion (the check exists and passes when 'ok')."""
    from feasplan import make_robot

    robot = make_robot("elbow3")
    q0 = robot.named_configurations["elbow"]
    goal = robot.fk(q0 + np.random.default_rng(5).uniform(-0.7, 0.7, 3))
    res = plan_exit(robot, q0, goal, velocity=[2, 2, 2], acceleration=[20, 20, 20])
    assert res.status == "ok", res.message
    check = res.verification.check("joint_reference")
    assert check.passed and check.value <= check.bound == 1e-5 and check.unit == "rad"
    ref = res.joint_reference(401)  # the exported reference, on a grid of its own
    np.testing.assert_allclose(robot.fk_many(ref["q"]), ref["x"], atol=1e-9)


def test_random_goals_never_give_a_wrong_plan():
    """Property over random goals and path kinds (fixed seed): the planner answers ok,
    infeasible or failed, never raises, and every 'ok' holds up in an independent replay:
    the closed-form inverse kinematics of ξ(t) on the plan's elbow gives the exported joint
    reference, and its finite-difference joint speeds stay within the limits."""
    l1, l2 = 1.0, 0.7
    robot = planar2r(l1, l2)
    rng = np.random.default_rng(11)
    seen = []
    for _ in range(8):
        r = rng.uniform(0.4, 1.65)
        ang = rng.uniform(-np.pi, np.pi)
        goal = r * np.array([np.cos(ang), np.sin(ang)])
        kind = ["line", "free"][int(rng.integers(2))]
        res = plan_exit(robot, [0, 0], goal, path=kind, velocity=[2, 2], acceleration=[20, 20])
        seen.append(res.status)
        assert res.status in ("ok", "infeasible", "failed"), res.message
        if res.status != "ok":
            continue
        ref = res.joint_reference(2001)
        elbow = int(np.sign(ref["q"][-1][1]))
        q_ik = np.array([ik_2r(x, elbow, l1, l2) for x in ref["x"]])
        q_ik[:, 0] = np.unwrap(q_ik[:, 0])
        assert np.max(np.abs(q_ik - ref["q"])) < 1e-6
        np.testing.assert_allclose(ref["x"][-1], goal, atol=1e-9)
        speed = np.abs(np.diff(q_ik, axis=0)) / np.diff(ref["t"])[:, None]
        assert np.max(speed / 2.0) < 1.002
    assert seen.count("ok") >= 4, seen


def test_an_approach_from_the_infeasible_side_says_so_in_approach_words():
    """PUMA 560 shoulder: q_start's pose lies on the −sign(a)·u_n side of the singular pose,
    so the exit the approach reverses is refused by Section 3. The message speaks of
    q_start's pose and the arrival, not of an exit's goal."""
    from feasplan import analyze, make_robot, plan_approach

    base = make_robot("puma560")
    robot = base.centred_at(base.named_configurations["shoulder"])
    start = [-0.05148263094320971, 0.7460327895995787, 0.19483831255174103, -0.09700820725048885,
             0.7543365097048876, -0.03389613787860669]
    s = analyze(robot, "shoulder")
    assert np.sign((robot.fk(start) - s.x) @ s.u_n) == -np.sign(s.a[0])  # the infeasible side, independently
    res = plan_approach(robot, "shoulder", start, velocity=[2.0] * 6)
    assert res.status == "infeasible" and res.reason is Reason.GOAL_NEEDS_OTHER_SIDE  # the exit's code
    assert res.message.startswith("arriving from q_start's pose needs acceleration along")
    assert "next: a q_start whose pose lies on the feasible side sign(a)·u_n" in res.message
    assert "goal" not in res.message


def test_a_track_that_runs_out_of_the_workspace_says_where():
    """elbow3 from its stretched elbow: the cubic term brings the tip back to full reach at
    t ≈ 0.2 s and then past it. The law holds the arm on the singular set and the error
    grows from there; the message names the time and the singular configuration."""
    from feasplan import make_robot, plan_track
    from feasplan.trajectory.reference import formula_trajectory

    forms = ["1.55884572681 + 0.0451626038326*t^2/2 + 0.168910745244*t^3/6",
             "0 + 0.161095726705*t^2/2 + -0.0287387707809*t^3/6",
             "1.4 + -0.109583329264*t^2/2 + 0.157440827884*t^3/6"]
    robot = make_robot("elbow3")
    res = plan_track(robot, "elbow", formula_trajectory(forms, 0.5), branch=1)
    assert res.status == "failed"
    found = re.search(r"it grows from t = ([0-9.]+) s, where the arm is at a singular configuration", res.message)
    assert found, res.message
    t = float(found.group(1))
    x = np.array([float(eval(f.replace("^", "**"), {"t": t})) for f in forms])  # the reference there
    reach = np.hypot(np.hypot(x[0], x[1]), x[2] - 0.5)  # shoulder at z = d1 = 0.5; l2 + l3 = 1.8
    assert 0.15 < t < 0.25 and reach == pytest.approx(1.8, abs=1e-4)


@pytest.mark.parametrize("model,q_name,start", [
    ("elbow3", "elbow", [0.004802276776030223, 0.4594640448555815, -4.7007994355907176e-05]),
    ("planar3r", "stretched", [0.3020238826244692, -0.001791259622079792, -0.14843109103983546]),
    ("puma560", "shoulder", [0.0017224998612709712, 0.8022780448756185, 0.018450157914329048,
                             0.009310427113292469, 0.7749141490044336, 0.03018767237446672]),
])
def test_an_approach_from_next_to_the_singular_set(model, q_name, start):
    """q_start a hair off the stretched elbow (σ_n/σ₁ ~ 1e−5…1e−3): the reversed exit meets
    f(q_start) with a component along its u_n, so q(σ) turns steeply at σ = 1. The grid is
    graded at that end too; the approach verifies, arrives, and really starts at q_start."""
    from feasplan import make_robot, plan_approach
    from feasplan.analysis.svd import NEAR_SINGULAR_RTOL

    robot = make_robot(model)
    if robot.tip is not None:  # a pose task: the chart at q_singular
        robot = robot.centred_at(robot.named_configurations[q_name])
    sv = np.linalg.svd(robot.jacobian(start), compute_uv=False)
    assert sv[-1] < NEAR_SINGULAR_RTOL * sv[0]
    res = plan_approach(robot, q_name, start, velocity=[2.0] * robot.n_joints)
    assert res.status == "ok", res.message
    assert res.verification.check("arrival").value < 1e-6
    np.testing.assert_allclose(res.joint_reference()["q"][0], start, atol=1e-6)


def test_plan_exit_without_velocity_takes_the_robots_speeds():
    """As a problem file without limits.joint_velocity: the UR5's π rad/s, and the plan keeps it."""
    from feasplan import make_robot

    robot = make_robot("ur5")
    res = plan_exit(robot, "elbow", [-0.5847, -0.0414, 0.626, 0.0419, 0.0014, 0.1988])
    assert res.status == "ok", res.message
    np.testing.assert_array_equal(res.request.limits.velocity, robot.limits.velocity)
    assert res.verification.simulation.max_velocity_ratio <= 1 + 1e-3
