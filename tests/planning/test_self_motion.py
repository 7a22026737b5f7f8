"""Singularities with a = 0: the self-motion (feasplan.analysis.self_motion) and plans through it
(feasplan.planning.strategies.self_motion), against closed forms and independent kinematics."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from factories import planar2r, planar2r_fk_numpy

from feasplan import analyze, make_robot, plan, plan_approach, plan_exit
from feasplan.analysis.self_motion import trace_self_motion
from feasplan.analysis.third_order import third_order, third_order_rate
from feasplan.reasons import Reason
from feasplan.report.summary import result_document


def _centred(name: str, q_name: str):
    robot = make_robot(name)
    q = robot.named_configurations[q_name]
    robot = robot.centred_at(q)
    return robot, q, analyze(robot, q)


def rest_to_rest(distance: float, v: float, a: float) -> float:
    """Time-optimal rest-to-rest duration of one joint over ``distance`` [rad] under |q̇| ≤ v,
    |q̈| ≤ a: bang-coast-bang, or bang-bang when the cruise speed is not reached."""
    return distance / v + v / a if distance >= v * v / a else 2 * np.sqrt(distance / a)


# -- the self-motion itself --------------------------------------------------------------

def test_folded_2r_self_motion_is_the_base_rotation():
    """l1 = l2 folded: q1 is free with q2 = π; the trace keeps the tip at the base to 1e−15
    (independent numpy kinematics) and finds the link ⟂ d at q1 = ±π/2 for d = +x."""
    robot = planar2r()
    motion = trace_self_motion(robot, "folded")
    assert motion.exists and motion.joints == ("q1",)
    for trace in motion.traces.values():
        np.testing.assert_allclose(trace.q[:, 1], np.pi, atol=1e-12)
        tips = np.array([planar2r_fk_numpy(q) for q in trace.q])
        assert np.max(np.abs(tips)) < 1e-14
        assert trace.length == pytest.approx(2 * np.pi)
    points = motion.points_where(np.array([1.0, 0.0]))
    assert sorted(round(float(p.q[0]), 12) for p in points) == [round(-np.pi / 2, 12), round(np.pi / 2, 12)]
    assert all(abs(p.u_n @ [1.0, 0.0]) < 1e-15 for p in points)


def test_puma_wrist_self_motion_is_a_straight_joint_line():
    """Spherical wrist: the self-motion counter-rotates q4 and q6 along a straight line; the
    lost axis n = z4 × z5 turns by π/2 when q4 does (the rotation about φx lands in Im J)."""
    robot, q0, s = _centred("puma560", "wrist")
    motion = trace_self_motion(robot, q0)
    assert motion.exists and motion.joints == ("wrist_rotation", "flange")
    for trace in motion.traces.values():
        dq = trace.q - q0
        np.testing.assert_allclose(dq[:, 3], -dq[:, 5], atol=1e-12)
        np.testing.assert_allclose(dq[:, [0, 1, 2, 4]], 0.0, atol=1e-12)
        assert np.max(np.linalg.norm(robot.fk_many(trace.q) - s.x, axis=1)) < 1e-12
    points = motion.points_where(s.u_n)
    assert len(points) == 2
    for p in points:
        assert abs(abs(p.q[3] - q0[3]) - np.pi / 2) < 1e-9 and abs(p.q[3] - q0[3] + p.q[5] - q0[5]) < 1e-9


def test_ur5_wrist_self_motion_is_curved():
    """UR5 at q5 = 0: the self-motion moves joints 2, 3, 4 and 6 on a curve (a straight step
    along v_n leaves the pose); the traced samples keep the pose and stay singular."""
    robot, q0, s = _centred("ur5", "wrist")
    motion = trace_self_motion(robot, q0)
    assert motion.exists and motion.joints == ("shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_3_joint")
    trace = motion.traces[1]
    assert np.max(np.linalg.norm(robot.fk_many(trace.q) - s.x, axis=1)) < 1e-12
    sv = np.linalg.svd(robot.jacobian_many(trace.q), compute_uv=False)
    assert np.max(sv[:, -1] / sv[:, 0]) < 1e-8
    straight = q0 + 0.1 * s.v_n
    assert np.linalg.norm(robot.fk(straight) - s.x) > 1e-4  # the chord drifts off the pose


def test_no_self_motion_where_a_is_not_zero():
    robot = planar2r()
    assert not trace_self_motion(robot, "stretched").exists
    unequal = planar2r(1.0, 0.6)
    motion = trace_self_motion(unequal, "folded")
    assert not motion.exists and motion.why.reason is Reason.NO_SELF_MOTION_A_NONZERO and "a ≠ 0" in motion.message


# -- plans through it ------------------------------------------------------------------------

@pytest.mark.parametrize("base, angle", [(0.0, 0.0), (0.0, 0.7), (0.4, 2.0), (-1.0, -0.3)])
def test_folded_2r_exits_along_u_n(base, angle):
    """Folded equal links, base angle q1 = base, exit towards 0.3·(cos angle, sin angle): the
    self-motion phase is the rest-to-rest rotation of q1 to the nearest angle where the link
    is ⟂ d, within 1 % of its closed form, the tip fixed to 1e−12 meanwhile; the exit phase is
    the plan from that configuration; the whole motion verified, task error ≤ 1e−9."""
    robot = planar2r()
    q0 = np.array([base, np.pi])
    goal = 0.3 * np.array([np.cos(angle), np.sin(angle)])
    v, a = 2.0, 20.0
    res = plan_exit(robot, q0, goal, velocity=[v, v], acceleration=[a, a])
    assert res.status == "ok", res.message
    kinds = [p["kind"] for p in res.phases]
    assert kinds == ["self_motion", "exit"]
    turn = ((angle + np.pi / 2 - base) % np.pi)
    turn = min(turn, np.pi - turn)
    first, second = res.phases
    assert first["duration"] == pytest.approx(rest_to_rest(turn, v, a), rel=0.01)
    q_star = np.array(first["q_end"])
    assert abs(abs(q_star[0] - base) - turn) < 1e-9 and abs(q_star[1] - np.pi) < 1e-12
    direct = plan_exit(robot, q_star, goal, velocity=[v, v], acceleration=[a, a])
    assert direct.status == "ok" and second["duration"] == pytest.approx(direct.duration, rel=1e-9)
    assert res.verification.check("self_motion_pose").value < 1e-12
    assert res.verification.simulation.max_task_error < 1e-9
    assert res.duration == pytest.approx(first["duration"] + second["duration"], rel=1e-12)


def test_puma_wrist_exit_and_approach_along_the_lost_axis():
    """Rotate the tool about n = z4 × z5: q4 and q6 counter-rotate by π/2, then q5 alone
    rotates the tool; the approach from where the exit ends arrives at q_s exactly."""
    robot, q0, s = _centred("puma560", "wrist")
    goal = s.x + 0.2 * s.u_n
    v = [2.5, 2.5, 2.5, 5, 5, 5]
    res = plan_exit(robot, q0, goal, velocity=v)
    assert res.status == "ok", res.message
    motion, exit_ = res.phases
    assert motion["joints"] == ["wrist_rotation", "flange"] and exit_["joints"] == ["wrist_bend"]
    assert abs(abs(motion["q_end"][3] - q0[3]) - np.pi / 2) < 1e-9
    assert res.verification.simulation.max_task_error < 1e-9
    q_end = res.joint_reference()["q"][-1]
    back = plan_approach(robot, q0, q_end, velocity=v)
    assert back.status == "ok", back.message
    assert [p["kind"] for p in back.phases] == ["approach", "self_motion"]
    first, second = back.phases  # in time order: from 0 exactly, end to end
    assert first["start"] == 0.0 and second["start"] == first["duration"]
    assert back.duration == pytest.approx(res.duration, rel=1e-6)
    assert back.verification.check("arrival").value < 1e-6
    assert back.verification.simulation.max_task_error < 1e-9


def test_a_short_self_motion_holds_the_pose_between_its_samples():
    """UR5 wrist, an approach from 0.03 rad away: the line arrives 0.05 rad along the
    self-motion (3 traced samples). Its joint path holds the pose to 1e−10 everywhere, not
    only at the samples, and the plan verifies (it failed self_motion_pose at 2e−6)."""
    robot, q0, s = _centred("ur5", "wrist")
    start = [-0.020199, -0.786105, -1.608765, 0.056014, -0.029075, -0.008883]
    res = plan_approach(robot, q0, start, velocity=[2.0] * 6, branch=-1)
    assert res.status == "ok", res.message
    assert [p["kind"] for p in res.phases] == ["approach", "self_motion"]
    assert res.verification.check("self_motion_pose").passed
    motion = trace_self_motion(robot, q0)
    for point in motion.points_where(s.u_n)[:1] + [
            dataclasses.replace(motion.points_where(s.u_n)[0], arc=0.05, q=_on_trace(motion, 0.05))]:
        path = motion.joint_path(point)
        q = path.evaluate_many(np.linspace(0, 1, 401))[0]
        pose = np.array([robot.fk(qk) for qk in q])
        assert np.max(np.linalg.norm(pose - s.x, axis=1)) < 1e-10


def _on_trace(motion, arc: float) -> np.ndarray:
    """The configuration ``arc`` along the first trace that has the lost direction's root."""
    from feasplan.analysis.self_motion import _project

    trace = motion.traces[motion.points_where(motion.analysis.u_n)[0].direction]
    guess = np.array([np.interp(arc, trace.arc, trace.q[:, j]) for j in range(trace.q.shape[1])])
    return _project(motion.analysis.robot, guess, motion.analysis.x, 1e-13)[0]


def test_ur5_wrist_exit_and_approach():
    """The curved UR5 self-motion, then the exit; and the mirror approach; verified with
    task errors ≤ 1e−9 and the pose held during the self-motion."""
    robot, q0, s = _centred("ur5", "wrist")
    goal = s.x + np.r_[0, 0, 0, 0.3, 0, 0]
    v, a = [3.14] * 6, [15.0] * 6
    res = plan_exit(robot, q0, goal, velocity=v, acceleration=a)
    assert res.status == "ok", res.message
    assert res.phases[0]["joints"] == ["shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_3_joint"]
    assert res.verification.simulation.max_task_error < 1e-9
    back = plan_approach(robot, q0, res.joint_reference()["q"][-1], velocity=v, acceleration=a)
    assert back.status == "ok", back.message
    assert back.verification.simulation.max_task_error < 1e-9
    assert back.verification.check("self_motion_pose").passed


def test_the_branch_chooses_the_way_along_the_self_motion():
    robot = planar2r()
    for way in (1, -1):
        res = plan_exit(robot, "folded", [0.3, 0.0], velocity=[2, 2], branch=way)
        assert res.status == "ok" and res.phases[0]["branch"] == way
    assert np.sign(plan_exit(robot, "folded", [0.3, 0.0], velocity=[2, 2], branch=1).phases[0]["q_end"][0]) != \
        np.sign(plan_exit(robot, "folded", [0.3, 0.0], velocity=[2, 2], branch=-1).phases[0]["q_end"][0])


def test_refusals_that_remain_say_why():
    """Joint limits that stop the self-motion before u_n turns far enough."""
    robot = planar2r()
    tight = dataclasses.replace(robot, limits=robot.limits.replace(
        position_lower=[-0.5, -2 * np.pi], position_upper=[0.5, 2 * np.pi]))
    res = plan_exit(tight, "folded", [0.3, 0.0], velocity=[2, 2])
    assert res.status == "infeasible"
    assert "a = 0 (Proposition 3.2" in res.message
    assert "reaches no configuration where the direction [1, 0] can be produced" in res.message
    assert "joint position limits" in res.message


def test_a_direction_whose_every_order_vanishes_moves_along_the_singular_set():
    """The UR5 at its wrist singularity translating its tool along x: ẋ ∈ Im J, a = ẋᵀB = 0
    and the third order is met for every z (once refused as "the third derivative decides").
    It is planned along the singular set: the simulated wrist joint q5 stays at 0."""
    ur5, q0, s = _centred("ur5", "wrist")
    res = plan_exit(ur5, q0, s.x + np.r_[0.1, 0, 0, 0, 0, 0], velocity=[3.14] * 6)
    assert res.status == "ok", res.message
    assert "along the singular set" in res.message
    assert np.max(np.abs(res.verification.simulation.q[:, 4] - q0[4])) < 1e-9


def test_phases_in_the_json_document():
    """The document lists the phases in time order with what they move; it is strict JSON."""
    res = plan_exit(planar2r(), "folded", [0.3, 0.0], velocity=[2, 2])
    doc = json.loads(json.dumps(result_document(res, "memory", "ok"), allow_nan=False))
    assert [p["kind"] for p in doc["phases"]] == ["self_motion", "exit"]
    assert doc["phases"][0]["joints"] == ["q1"] and doc["phases"][1]["start"] == doc["phases"][0]["duration"]
    # "branch" names apart the way along v_n (the candidate) and the exit's root of eq. 7
    assert doc["branch_of"] == "self_motion" and doc["branch"] == doc["phases"][0]["branch"]
    assert f"branch {doc['branch']:+d}: " in doc["message"]
    assert f"root {doc['phases'][1]['branch']:+d} of eq. 7" in doc["message"]
    assert doc["verification"]["checks"]["self_motion_pose"]["passed"]
    assert doc["trajectory"]["t"][-1] == pytest.approx(doc["duration"])


# -- a line through a singular configuration -------------------------------------------------

def test_line_through_the_fold_is_planned_with_the_closed_form_joint_path():
    """2R l1 = l2: the line (2, 0) → (−0.5, 0) passes the folded configuration at the base.
    Its exact joint path is q = (−acos(x/2), 2·acos(x/2)) (branch +1) — smooth, σ_n changing
    sign at x = 0; the plan follows it, verified, in ~1.923 s under v = 2, a = 20."""
    robot = planar2r()
    res = plan_exit(robot, [0, 0], [-0.5, 0.0], velocity=[2, 2], acceleration=[20, 20], branch=1)
    assert res.status == "ok", res.message
    assert "through a singular configuration" in res.message and len(res.joint_plan.crossings) == 1
    ref = res.joint_reference(2001)
    xs = ref["x"][:, 0]
    elbow = np.sign(ref["q"][-1][1])
    c = np.arccos(np.clip(xs / 2, -1, 1))
    closed = np.c_[-elbow * c, 2 * elbow * c]
    assert np.max(np.abs(ref["q"] - closed)) < 1e-6
    assert res.duration == pytest.approx(1.923, abs=2e-3)
    assert res.verification.simulation.max_task_error < 1e-9


def test_where_the_lift_breaks_it_says_which_condition_fails():
    """A line that leaves the reachable disc meets the stretched singularity with a velocity
    along u_n: no finite joint velocity follows it; the reason says so."""
    res = plan_exit(planar2r(), [0, 0], [0.0, 2.5], velocity=[2, 2])
    assert res.status == "infeasible"
    assert "at the singular configuration q = " in res.message
    assert "along the degenerate direction u_n" in res.message and "no finite joint velocity" in res.message


def test_a_lift_that_hovers_at_a_singular_configuration_gives_up(monkeypatch):
    """UR5 shoulder, the goal 5 cm along u_n in the default chart: the line meets another
    singular configuration at σ ≈ 0.526 with a velocity along its u_n. The DOP853 lift used to
    hover there (or pass it by the limit form and hover further on) for 200 000 evaluations;
    it stops after MAX_SINGULAR_EVALUATIONS in the limit form and says where."""
    from feasplan.control.open_loop import OpenLoop
    from feasplan.planning.stages import lift

    calls = {"law": 0, "limit": 0}
    original = OpenLoop.path_velocity

    def counted(self, q, ref):
        w = original(self, q, ref)
        calls["law"] += 1
        calls["limit"] += self.used_limit
        return w

    monkeypatch.setattr(OpenLoop, "path_velocity", counted)
    robot = make_robot("ur5")
    s = analyze(robot, "shoulder")
    res = plan_exit(robot, "shoulder", s.x + 0.05 * s.u_n, velocity=[2.0] * 6, branch=-1)
    assert res.status == "infeasible"
    assert "the lift stops at σ = 0.526" in res.message and "at the singular configuration q = " in res.message
    assert calls["limit"] <= lift.MAX_SINGULAR_EVALUATIONS + 2  # + the start's own w0
    assert calls["law"] <= lift.MAX_LIFT_EVALUATIONS


# -- the third order (a = ẋᵀB = C = 0) ---------------------------------------------------------

@pytest.mark.parametrize("z", [0.3, -1.2])
def test_third_order_rate_against_finite_differences(z):
    """u_nᵀx⃛(0) of q(t) = q_s + w t + r t²/2 with w = J0⁺ẋ + z v_n, r = J0⁺(ẍ − ∂²f[w, w]),
    against a fourth-order finite difference of u_nᵀf(q(t)) (an independent evaluation)."""
    robot = planar2r()
    s = analyze(robot, [0.0, 0.0])
    xd, xdd = 0.7 * s.U[:, 0], np.array([0.4, -1.1])
    w = s.pinv @ xd + z * s.v_n
    _, _, djac = robot.kinematics([0.0, 0.0])
    r = s.pinv @ (xdd - np.einsum("rck,c,k->r", djac, w, w))

    def y_n(t):
        return s.u_n @ planar2r_fk_numpy(w * t + r * t * t / 2)

    h = 1e-3
    fd = (-y_n(3 * h) + 8 * y_n(2 * h) - 13 * y_n(h) + 13 * y_n(-h) - 8 * y_n(-2 * h) + y_n(-3 * h)) / (8 * h**3)
    assert third_order_rate(s, xd, xdd, z) == pytest.approx(fd, rel=1e-6)


def test_ur5_wrist_translation_is_decided_beyond_the_third_order():
    """UR5 at q5 = 0, the tool moving along +x: a = ẋᵀB = ẋᵀCẋ = 0 (the second order says
    nothing) and the third order holds for every z; asking for a third derivative along u_n
    is reached by no z. A track along +x stays on the singular set (z = 0) and is followed
    exactly, q5 = 0 all the way."""
    from feasplan import formula_trajectory, plan_track

    robot, q0, s = _centred("ur5", "wrist")
    d = np.r_[1.0, 0, 0, 0, 0, 0]
    assert s.check(d, np.zeros(6)).reason is Reason.THIRD_ORDER_DECIDES
    assert third_order(s, d, np.zeros(6), np.zeros(6)).reason is Reason.THIRD_ORDER_ANY_Z
    jerk = third_order(s, d, np.zeros(6), s.u_n)
    assert not jerk.feasible and jerk.reason is Reason.THIRD_ORDER_NO_REAL_Z and "reached by no real z" in jerk.message
    x0 = s.x
    formulas = [f"{float(x0[0])!r} + t"] + [repr(float(v)) for v in x0[1:]]
    res = plan_track(robot, q0, formula_trajectory(formulas, 0.2))
    assert res.status == "ok", res.message
    assert "along the singular set" in res.message and res.alternatives == ()
    sim = res.verification.simulation
    assert sim.max_task_error < 1e-9 and np.max(np.abs(sim.q[:, 4])) < 1e-9


def test_jerk_limited_exit_from_the_fold_compares_joints_clear_of_the_singularity():
    """2R folded, jerk-limited: after the self-motion the exit leaves the fold slowly (σ ~ t³),
    and where σ_n/σ₁ ~ 1e−4 the task fixes the joints only to ε/σ_n. The joint comparison
    starts at σ_n/σ₁ = NEAR_SINGULAR_RTOL; the gap in the skipped zone, weighted by σ_n, is a
    task-size error. (With adaptive steps the gap there was ~1e−5 rad; since the fixed steps
    land on ruckig's phase boundaries it is 1.6e−11.)"""
    from feasplan.analysis.svd import NEAR_SINGULAR_RTOL

    robot = planar2r()
    res = plan_exit(robot, "folded", [0.0994629654546339, 0.010349806904977023], velocity=[2.0, 2.0],
                    acceleration=[10.0, 10.0], jerk=[200.0, 200.0], branch=1)
    assert res.status == "ok", res.message
    sim = res.verification.simulation
    law = res.trajectory.time_law.evaluate_many(sim.t)
    gap = np.linalg.norm(sim.q - res.timeline.joint_path.evaluate_many(law[:, 0])[0], axis=1)
    sigma_1 = res.request.analysis.singular_values[0]
    near = (np.abs(sim.sigma_n) < NEAR_SINGULAR_RTOL * sigma_1) & (sim.t > res.phases[1]["start"])
    assert near.any()  # the ill-conditioned zone is really there
    assert np.max(gap[near] * np.abs(sim.sigma_n[near])) < 1e-8
    assert res.verification.check("joint_reference").value < 1e-5


@pytest.mark.parametrize(("bound", "status"), [(1.0, "infeasible"), (2.0, "ok")])
def test_a_problem_can_bound_how_far_the_self_motion_swings_a_joint(tmp_path, bound, status):
    """The PUMA wrist exit turns wrist_rotation and flange by π/2 each while the tool holds
    its pose: `self_motion: {max_joint_travel: 1.0}` refuses both ways, naming the joint and
    its swing; 2.0 lets it plan as without a bound. The bound round-trips through to_dict."""
    from feasplan.io.loader import load_problems

    (tmp_path / "p.yaml").write_text(
        "name: wrist\nrobot: puma560\ntask: exit\nq_singular: wrist\n"
        "goal: [0.3256, -0.1500, 1.4091, 0.2, 0.0, 0.0]\nlimits: {joint_velocity: [2.5, 2.5, 2.5, 5, 5, 5]}\n"
        f"self_motion: {{max_joint_travel: {bound}}}\n")
    (item,) = load_problems([str(tmp_path / "p.yaml")])
    assert item.error is None, item.error
    assert item.request.max_self_motion_travel == bound
    assert item.request.to_dict()["self_motion"] == {"max_joint_travel": bound}
    res = plan(item.request)
    assert res.status == status, res.message
    if status == "infeasible":
        assert res.reason is Reason.SELF_MOTION_TRAVEL, res.message
        assert "swings wrist_rotation 1.57 rad, more than self_motion.max_joint_travel = 1 rad" in res.message
    else:
        assert res.phases[0]["kind"] == "self_motion"


def test_phases_are_objects_and_mappings():
    """result.phases: attributes (phase.kind, phase.joints) and the JSON's keys, the same values."""
    res = plan_exit(planar2r(), "folded", [0.3, 0.0], velocity=[2, 2])
    motion, exit_ = res.phases
    assert motion.kind == motion["kind"] == "self_motion" and exit_.kind == "exit"
    assert motion.joints == ["q1"] and exit_.start == motion.duration
    assert dict(motion) == motion.to_dict() and set(motion) == {"kind", "start", "duration", "branch", "q_start",
                                                                 "q_end", "joints"}
